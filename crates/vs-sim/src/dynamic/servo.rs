//! [`DynServo`]: vs-core's [`Servo`] with its [`Stack`], for a number of feature rows known at run time.
//!
//! The stack capacity is chosen from [`ROW_CAPACITIES`] when the servo is set up and changes only when
//! [`DynServo::reserve`] is called (keeping everything the servo has learnt, exactly: a growth is never a
//! silent reset); a step with more rows than the capacity is refused, naming `reserve`. A row count that
//! differs from the one a stored matrix was made for (the desired `L̂` of the first step, a user `L̂` or `C`)
//! is an error that says so, at any capacity. Rows of `s`, `s*`, `L_s`, `L_{s*}` and the angle flags come as slices; a step
//! copies them into the stack and allocates nothing.
//!
//! ```
//! use vs_core::law::{InteractionSource, ServoConfig};
//! use vs_sim::dynamic::servo::{DynServo, Rows, StepMode};
//! let config = ServoConfig { source: InteractionSource::Current, ..ServoConfig::default() };
//! let mut servo = DynServo::new(&config, 2)?;
//! let l = [[-2.0, 0.0, 0.1, 0.0, -1.0, 0.0], [0.0, -2.0, 0.1, 1.0, 0.0, 0.0]];
//! let v = servo.step(&Rows { s: &[0.1, 0.0], s_star: &[0.0, 0.0], l: &l, l_star: None, angles: None }, StepMode::Plain)?;
//! assert!(v[0] > 0.0);
//! assert_eq!(servo.capacity(), 8);
//! # Ok::<(), vs_core::Error>(())
//! ```

use super::{MAX_ROWS, ROW_CAPACITIES, row_capacity};
use vs_core::Error;
use vs_core::diagnostics::{Diagnostics, Positivity};
use vs_core::features::Select;
use vs_core::features::point::Point;
use vs_core::gain::Gain;
use vs_core::law::{InteractionSource, Servo, ServoConfig, ServoState};
use vs_core::math::{Interaction, Vec6};
use vs_core::stack::Stack;

type Result<T> = vs_core::Result<T>;

/// The rows of one step: `s`, `s*` (k each), `L_s` and optionally `L_{s*}` (k × 6; `None`: `L_s`, refused
/// when the servo's source needs `L_{s*}`), and which components are angles (wrapped to `(−π, π]`).
#[derive(Debug, Clone, Copy)]
pub struct Rows<'a> {
    /// `s`.
    pub s: &'a [f64],
    /// `s*`.
    pub s_star: &'a [f64],
    /// `L_s`, one row per component.
    pub l: &'a [[f64; 6]],
    /// `L_{s*}`.
    pub l_star: Option<&'a [[f64; 6]]>,
    /// Angle flags (`None`: no angle).
    pub angles: Option<&'a [bool]>,
}

/// Which law a step computes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepMode {
    /// `v = −λ e1` ([`Servo::step`]).
    Plain,
    /// `v = (C L̂)⁻¹ (−λ e − ∂ê/∂t)` with the task-space `∂ê/∂t` [6.64] ([`Servo::step_with_feedforward`]).
    FeedForward(Vec6),
    /// Continuous sequencing at the time `t` since the task started ([`Servo::step_sequenced`]).
    Sequenced(f64),
    /// Continuous sequencing with `ė(0)` ([`Servo::step_sequenced_with_rate`]).
    SequencedWithRate(f64, Vec6),
}

/// The state of a [`DynServo`]: that of its servo, at its capacity.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum DynServoState {
    /// Capacity 8.
    K8(Box<ServoState<8>>),
    /// Capacity 16.
    K16(Box<ServoState<16>>),
    /// Capacity 32.
    K32(Box<ServoState<32>>),
    /// Capacity 64.
    K64(Box<ServoState<64>>),
}

enum Engine {
    K8(Box<(Servo<8>, Stack<8>)>),
    K16(Box<(Servo<16>, Stack<16>)>),
    K32(Box<(Servo<32>, Stack<32>)>),
    K64(Box<(Servo<64>, Stack<64>)>),
}

/// Runs `$body` with `$servo: Servo<K>` and `$stack: Stack<K>` of the engine, `$k = K`.
macro_rules! with_engine {
    ($engine:expr, |$servo:ident, $stack:ident| $body:expr) => {
        match $engine {
            Engine::K8(b) => {
                let (ref mut $servo, ref mut $stack) = **b;
                $body
            }
            Engine::K16(b) => {
                let (ref mut $servo, ref mut $stack) = **b;
                $body
            }
            Engine::K32(b) => {
                let (ref mut $servo, ref mut $stack) = **b;
                $body
            }
            Engine::K64(b) => {
                let (ref mut $servo, ref mut $stack) = **b;
                $body
            }
        }
    };
}

/// A [`Servo`] whose stack capacity is chosen at run time. See the [module documentation](self).
pub struct DynServo {
    engine: Engine,
}

impl core::fmt::Debug for DynServo {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("DynServo").field("capacity", &self.capacity()).field("config", &self.config()).finish()
    }
}

/// Copies the rows of a `ServoState<A>` into a `ServoState<B>` (`B ≥` the rows used).
fn resize<const A: usize, const B: usize>(s: &ServoState<A>) -> Result<ServoState<B>> {
    let rows = s.interaction_rows.max(s.combination_rows).max(s.diagnostics.rows);
    if rows > B {
        return Err(Error::CapacityExceeded { input: "servo capacity (rows in use)", needed: rows, capacity: B });
    }
    Ok(ServoState {
        interaction: s.interaction.map(|l| Interaction::<B>::from_fn(|i, j| if i < A { l[(i, j)] } else { 0.0 })),
        interaction_rows: s.interaction_rows,
        combination: s
            .combination
            .map(|c| nalgebra::SMatrix::<f64, 6, B>::from_fn(|i, j| if j < A { c[(i, j)] } else { 0.0 })),
        combination_rows: s.combination_rows,
        e1_initial: s.e1_initial,
        task_error: s.task_error,
        e1: s.e1,
        diagnostics: s.diagnostics,
    })
}

impl DynServoState {
    /// The stack capacity of this state.
    pub fn capacity(&self) -> usize {
        match self {
            DynServoState::K8(_) => 8,
            DynServoState::K16(_) => 16,
            DynServoState::K32(_) => 32,
            DynServoState::K64(_) => 64,
        }
    }

    fn resized(&self, capacity: usize) -> Result<DynServoState> {
        macro_rules! to {
            ($s:expr) => {
                match capacity {
                    8 => DynServoState::K8(Box::new(resize::<_, 8>($s)?)),
                    16 => DynServoState::K16(Box::new(resize::<_, 16>($s)?)),
                    32 => DynServoState::K32(Box::new(resize::<_, 32>($s)?)),
                    _ => DynServoState::K64(Box::new(resize::<_, MAX_ROWS>($s)?)),
                }
            };
        }
        Ok(match self {
            DynServoState::K8(s) => to!(s),
            DynServoState::K16(s) => to!(s),
            DynServoState::K32(s) => to!(s),
            DynServoState::K64(s) => to!(s),
        })
    }
}

impl<'a> Rows<'a> {
    /// Checks the sizes against `s` and returns `L_{s*}` (`L_s` when not given and `source` does not need it).
    pub(crate) fn l_star_checked(&self, source: InteractionSource) -> Result<&'a [[f64; 6]]> {
        let k = self.s.len();
        check_len("s_star (as s)", k, self.s_star.len())?;
        check_len("L rows (as s)", k, self.l.len())?;
        if let Some(a) = self.angles {
            check_len("angle flags (as s)", k, a.len())?;
        }
        match self.l_star {
            Some(ls) => {
                check_len("L_star rows (as s)", k, ls.len())?;
                Ok(ls)
            }
            None if source.needs_desired() => Err(Error::NotSet {
                input: "L_star",
                why: "interaction \"desired\" or \"mean\" needs L_star, the interaction matrix at the desired features",
            }),
            None => Ok(self.l),
        }
    }
}

/// Fills `stack` with the rows ([`crate::feature_model::push_rows`]).
pub(crate) fn fill<const K: usize>(stack: &mut Stack<K>, rows: &Rows<'_>, l_star: &[[f64; 6]]) -> Result<()> {
    stack.clear();
    crate::feature_model::push_rows(stack, (rows.s, rows.l), (rows.s_star, l_star), rows.angles)
}

fn check_len(input: &'static str, expected: usize, got: usize) -> Result<()> {
    if expected == got { Ok(()) } else { Err(Error::SizeMismatch { input, expected, got }) }
}

fn run<const K: usize>(servo: &mut Servo<K>, stack: &Stack<K>, mode: StepMode) -> Result<Vec6> {
    match mode {
        StepMode::Plain => servo.step(stack),
        StepMode::FeedForward(de_dt) => servo.step_with_feedforward(stack, &de_dt),
        StepMode::Sequenced(t) => servo.step_sequenced(stack, t),
        StepMode::SequencedWithRate(t, e_dot_0) => servo.step_sequenced_with_rate(stack, t, &e_dot_0),
    }
}

impl DynServo {
    /// A servo of `config` with the smallest capacity of [`ROW_CAPACITIES`] that holds `rows`.
    pub fn new(config: &ServoConfig, rows: usize) -> Result<Self> {
        let engine = match row_capacity("Servo feature rows", rows)? {
            8 => Engine::K8(Box::new((Servo::from_config(config)?, Stack::new()))),
            16 => Engine::K16(Box::new((Servo::from_config(config)?, Stack::new()))),
            32 => Engine::K32(Box::new((Servo::from_config(config)?, Stack::new()))),
            _ => Engine::K64(Box::new((Servo::from_config(config)?, Stack::new()))),
        };
        Ok(Self { engine })
    }

    /// The servo that continues from `(config, state)` ([`Servo::from_parts`]), at the state's capacity.
    pub fn from_parts(config: &ServoConfig, state: &DynServoState) -> Result<Self> {
        let engine = match state {
            DynServoState::K8(s) => Engine::K8(Box::new((Servo::from_parts(config, s)?, Stack::new()))),
            DynServoState::K16(s) => Engine::K16(Box::new((Servo::from_parts(config, s)?, Stack::new()))),
            DynServoState::K32(s) => Engine::K32(Box::new((Servo::from_parts(config, s)?, Stack::new()))),
            DynServoState::K64(s) => Engine::K64(Box::new((Servo::from_parts(config, s)?, Stack::new()))),
        };
        Ok(Self { engine })
    }

    /// The configuration.
    pub fn config(&self) -> ServoConfig {
        match &self.engine {
            Engine::K8(b) => b.0.config(),
            Engine::K16(b) => b.0.config(),
            Engine::K32(b) => b.0.config(),
            Engine::K64(b) => b.0.config(),
        }
    }

    /// The state, at the current capacity.
    pub fn state(&self) -> DynServoState {
        match &self.engine {
            Engine::K8(b) => DynServoState::K8(Box::new(b.0.state())),
            Engine::K16(b) => DynServoState::K16(Box::new(b.0.state())),
            Engine::K32(b) => DynServoState::K32(Box::new(b.0.state())),
            Engine::K64(b) => DynServoState::K64(Box::new(b.0.state())),
        }
    }

    /// The stack capacity (one of [`ROW_CAPACITIES`]).
    pub fn capacity(&self) -> usize {
        match &self.engine {
            Engine::K8(_) => ROW_CAPACITIES[0],
            Engine::K16(_) => ROW_CAPACITIES[1],
            Engine::K32(_) => ROW_CAPACITIES[2],
            Engine::K64(_) => ROW_CAPACITIES[3],
        }
    }

    /// Makes room for `rows` feature rows: when they exceed the capacity, re-chooses it from the ladder and
    /// carries everything over exactly (the capacity never shrinks): the servo's state (sequencing `e1(0)`,
    /// the desired or user `L̂`, a user `C`, the iteration count and last outputs) and the last step's
    /// features, so that [`DynServo::positivity`] still reads them. Every later step is bit for bit that of a
    /// servo built at the larger capacity. Errors past [`MAX_ROWS`].
    pub fn reserve(&mut self, rows: usize) -> Result<()> {
        let capacity = row_capacity("Servo feature rows", rows)?;
        if capacity <= self.capacity() {
            return Ok(());
        }
        let state = self.state().resized(capacity)?;
        let mut grown = Self::from_parts(&self.config(), &state)?;
        with_engine!(&mut grown.engine, |_servo, stack| copy_stack(stack, &self.engine))?;
        *self = grown;
        Ok(())
    }

    fn check_rows(&self, rows: usize) -> Result<()> {
        if rows == 0 {
            return Err(Error::EmptyStack);
        }
        let capacity = self.capacity();
        if rows > capacity {
            return Err(Error::CapacityExceeded {
                input: "Servo feature rows (reserve(rows) raises the capacity)",
                needed: rows,
                capacity,
            });
        }
        Ok(())
    }

    /// One step over `rows` (checks their sizes against `s`).
    pub fn step(&mut self, rows: &Rows<'_>, mode: StepMode) -> Result<Vec6> {
        let k = rows.s.len();
        self.check_rows(k)?;
        let l_star = rows.l_star_checked(self.config().source)?;
        with_engine!(&mut self.engine, |servo, stack| {
            fill(stack, rows, l_star)?;
            run(servo, stack, mode)
        })
    }

    /// One IBVS step on image points `(x, y, Z)` (current and desired, as many of each), the fast entry of
    /// the four-point task: `2 n` rows.
    pub fn step_points(&mut self, current: &[[f64; 3]], desired: &[[f64; 3]], mode: StepMode) -> Result<Vec6> {
        check_len("desired points (as current)", current.len(), desired.len())?;
        self.check_rows(2 * current.len())?;
        with_engine!(&mut self.engine, |servo, stack| {
            stack.clear();
            for (c, d) in current.iter().zip(desired) {
                stack.push(&Point::new(c[0], c[1], c[2])?, &Point::new(d[0], d[1], d[2])?, Select::ALL)?;
            }
            run(servo, stack, mode)
        })
    }

    /// Sets `L̂` of [`vs_core::law::InteractionSource::UserDefined`] (k rows; the capacity must hold them).
    pub fn set_user_interaction(&mut self, l: &[[f64; 6]]) -> Result<()> {
        self.check_rows(l.len())?;
        with_engine!(&mut self.engine, |servo, _stack| {
            servo.set_user_interaction(&Interaction::from_fn(|i, j| l.get(i).map_or(0.0, |r| r[j])), l.len())
        })
    }

    /// Sets the user `C` (6 × k) from its transpose's rows `c_t` (k rows of 6).
    pub fn set_combination(&mut self, c_t: &[[f64; 6]]) -> Result<()> {
        self.check_rows(c_t.len())?;
        with_engine!(&mut self.engine, |servo, _stack| {
            servo.set_combination(&nalgebra::SMatrix::from_fn(|i, j| c_t.get(j).map_or(0.0, |r| r[i])), c_t.len())
        })
    }

    /// The eigenvalues of `C L_s Ĵ⁺` for the true `L_s` (rows as the last step's) ([`Servo::positivity`]).
    pub fn positivity(&self, true_l: &[[f64; 6]]) -> Result<Positivity> {
        match &self.engine {
            Engine::K8(b) => positivity(&b.0, &b.1, true_l),
            Engine::K16(b) => positivity(&b.0, &b.1, true_l),
            Engine::K32(b) => positivity(&b.0, &b.1, true_l),
            Engine::K64(b) => positivity(&b.0, &b.1, true_l),
        }
    }

    /// [`Servo::refresh_desired`].
    pub fn refresh_desired(&mut self) {
        with_engine!(&mut self.engine, |servo, _stack| servo.refresh_desired())
    }
    /// [`Servo::reset`].
    pub fn reset(&mut self) {
        with_engine!(&mut self.engine, |servo, _stack| servo.reset())
    }
    /// [`Servo::reset_sequencing`].
    pub fn reset_sequencing(&mut self) {
        with_engine!(&mut self.engine, |servo, _stack| servo.reset_sequencing())
    }
    /// [`Servo::set_gain`].
    pub fn set_gain(&mut self, gain: Gain) {
        with_engine!(&mut self.engine, |servo, _stack| servo.set_gain(gain))
    }
    /// The diagnostics of the last step.
    pub fn diagnostics(&self) -> Diagnostics {
        self.read(|d, _, _| *d)
    }
    /// `e1` of the last step.
    pub fn e1(&self) -> Vec6 {
        self.read(|_, e1, _| *e1)
    }
    /// The task function `e` of the last step.
    pub fn task_error(&self) -> Vec6 {
        self.read(|_, _, e| *e)
    }

    fn read<T>(&self, f: impl Fn(&Diagnostics, &Vec6, &Vec6) -> T) -> T {
        match &self.engine {
            Engine::K8(b) => f(b.0.diagnostics(), b.0.e1(), b.0.task_error()),
            Engine::K16(b) => f(b.0.diagnostics(), b.0.e1(), b.0.task_error()),
            Engine::K32(b) => f(b.0.diagnostics(), b.0.e1(), b.0.task_error()),
            Engine::K64(b) => f(b.0.diagnostics(), b.0.e1(), b.0.task_error()),
        }
    }
}

/// Copies the last step's features of `engine` into `stack`.
fn copy_stack<const K: usize>(stack: &mut Stack<K>, engine: &Engine) -> Result<()> {
    match engine {
        Engine::K8(b) => stack.copy_from(&b.1),
        Engine::K16(b) => stack.copy_from(&b.1),
        Engine::K32(b) => stack.copy_from(&b.1),
        Engine::K64(b) => stack.copy_from(&b.1),
    }
}

fn positivity<const K: usize>(servo: &Servo<K>, stack: &Stack<K>, true_l: &[[f64; 6]]) -> Result<Positivity> {
    if stack.is_empty() {
        return Err(Error::NotSet { input: "the last step's features", why: "positivity needs a step first" });
    }
    check_len("true L rows (as the last step's)", stack.len(), true_l.len())?;
    servo.positivity(stack, &Interaction::from_fn(|i, j| true_l.get(i).map_or(0.0, |r| r[j])))
}
