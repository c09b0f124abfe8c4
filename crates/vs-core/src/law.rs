//! Task functions and the control laws that regulate them with `ė = −λ e`.
//!
//! The task function is `e = C (s − s*)` [6.59] and the law `v = (C L̂_s)⁻¹ (−λ e − ∂ê/∂t)` [6.64]. With
//! `C = L̂⁺` (ViSP's `PSEUDO_INVERSE`), `C L̂ = I` and the law is ViSP's `v = −λ L̂⁺ (s − s*)`: for `k = 6`
//! it is `v = −λ L̂⁻¹ e` [6.67], for `k > 6` the choice of `L̂` gives
//! * [`InteractionSource::Desired`]: `L̂ = L_{s*}` [6.77]–[6.79], computed **once, at the first iteration**
//!   (as ViSP does), together with its pseudo-inverse; [`Servo::refresh_desired`] forces a recomputation;
//! * [`InteractionSource::Current`]: `L̂ = L_s` recomputed at every iteration [6.82]–[6.83];
//! * [`InteractionSource::Mean`]: `L̂ = ½ (L_s + L_{s*})` [6.86];
//! * [`InteractionSource::UserDefined`]: a matrix set with [`Servo::set_user_interaction`] (ViSP's
//!   `USER_DEFINED`).
//!
//! [`Inversion`] chooses `C`: the pseudo-inverse (rank tolerance and fast path of [`Solver`]), damped least
//! squares, ViSP's `TRANSPOSE` (`v = −λ L̂ᵀ (s − s*)`), or a `6 × k` matrix the user supplies (then
//! `v = −λ (C L̂)⁺ C (s − s*)`, [6.64]).
//!
//! Continuous sequencing (ViSP's `computeControlLaw(t)`): `v = −λ e1 + λ e1(0) exp(−μ t)`, so that a new
//! task starts with zero velocity ([`Servo::step_sequenced`]).
//!
//! Nothing allocates; every per-iteration call returns a typed error instead of panicking.
//!
//! ```
//! use vs_core::{features::{point::Point, Select}, gain::Gain, law::{InteractionSource, Servo}, stack::Stack};
//! let mut servo = Servo::<8>::new(Gain::constant(0.5)?, InteractionSource::Current);
//! let mut stack = Stack::<8>::new();
//! for (x, y) in [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)] {
//!     stack.push(&Point::new(x + 0.01, y, 0.6)?, &Point::new(x, y, 0.5)?, Select::ALL)?;
//! }
//! let v = servo.step(&stack)?;
//! assert!(v[0] > 0.0); // the points are to the right: move right
//! assert_eq!(servo.diagnostics().rank, 6);
//! # Ok::<(), vs_core::Error>(())
//! ```

use crate::diagnostics::{Diagnostics, DiagnosticsLevel, Positivity};
use crate::error::{Error, Result, check_finite};
use crate::gain::{Gain, GainConfig};
use crate::math::{Interaction, Mat6, Vec6};
use crate::solve::{Method, SolveInfo, Solver, svd};
use crate::stack::Stack;
use nalgebra::{SMatrix, SVector};

/// ViSP's default `μ` of continuous sequencing (`vpServo::setMu`).
pub const VISP_MU: f64 = 4.0;

/// Default threshold of [`Diagnostics::range_fraction`] under which `s − s*` is flagged as near `Ker C`.
pub const DEFAULT_KERNEL_THRESHOLD: f64 = 1e-2;

/// `‖s − s*‖` under which the `Ker C` flag is not raised (the task is done).
const KERNEL_ERROR_FLOOR: f64 = 1e-9;

/// Which interaction matrix `L̂` the law uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum InteractionSource {
    /// `L̂ = L_s`, at the current features, every iteration [6.82].
    Current,
    /// `L̂ = L_{s*}`, at the desired features, computed once at the first iteration [6.77].
    Desired,
    /// `L̂ = ½ (L_s + L_{s*})` [6.86].
    Mean,
    /// A matrix supplied with [`Servo::set_user_interaction`].
    UserDefined,
}

impl InteractionSource {
    /// The accepted names, in the order of [`InteractionSource::name`].
    pub const NAMES: &'static str = "\"current\", \"desired\", \"mean\", \"user\"";

    /// `"current"`, `"desired"`, `"mean"` or `"user"`.
    pub fn name(&self) -> &'static str {
        match self {
            InteractionSource::Current => "current",
            InteractionSource::Desired => "desired",
            InteractionSource::Mean => "mean",
            InteractionSource::UserDefined => "user",
        }
    }

    /// Whether the law needs `L_{s*}` at every step (desired: at the first one).
    pub fn needs_desired(&self) -> bool {
        matches!(self, InteractionSource::Desired | InteractionSource::Mean)
    }
}

impl core::str::FromStr for InteractionSource {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "current" => Ok(InteractionSource::Current),
            "desired" => Ok(InteractionSource::Desired),
            "mean" => Ok(InteractionSource::Mean),
            "user" => Ok(InteractionSource::UserDefined),
            _ => Err(Error::UnknownName { input: "interaction", accepted: Self::NAMES }),
        }
    }
}

/// How `C` is formed from `L̂`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Inversion {
    /// `C = L̂⁺` with the solver's rank tolerance (ViSP's `PSEUDO_INVERSE`): `v = −λ L̂⁺ (s − s*)`.
    PseudoInverse,
    /// `C = (L̂ᵀL̂ + μ²I)⁻¹ L̂ᵀ` (damped least squares, `μ = damping > 0`; ViSP has none).
    DampedLeastSquares {
        /// The damping `μ`.
        damping: f64,
    },
    /// `C = L̂ᵀ` with `v = −λ L̂ᵀ (s − s*)` (ViSP's `TRANSPOSE`, a gradient descent on `‖s − s*‖²/2`).
    Transpose,
    /// A `6 × k` matrix supplied with [`Servo::set_combination`]: `v = −λ (C L̂)⁺ C (s − s*)` [6.64].
    UserDefined,
}

impl Inversion {
    /// The accepted names, in the order of [`Inversion::name`].
    pub const NAMES: &'static str = "\"pinv\", \"dls\", \"transpose\", \"user\"";

    /// `"pinv"`, `"dls"`, `"transpose"` or `"user"`.
    pub fn name(&self) -> &'static str {
        match self {
            Inversion::PseudoInverse => "pinv",
            Inversion::DampedLeastSquares { .. } => "dls",
            Inversion::Transpose => "transpose",
            Inversion::UserDefined => "user",
        }
    }

    /// The damping of [`Inversion::DampedLeastSquares`] (`None` for the others).
    pub fn damping(&self) -> Option<f64> {
        match self {
            Inversion::DampedLeastSquares { damping } => Some(*damping),
            _ => None,
        }
    }

    /// The inversion named `name` ([`Inversion::NAMES`]); `damping` is required by `"dls"` and refused by
    /// the others. The damping's value is checked by [`Servo::with_inversion`].
    pub fn from_name(name: &str, damping: Option<f64>) -> Result<Self> {
        let inversion = match name {
            "pinv" => Inversion::PseudoInverse,
            "dls" => match damping {
                Some(damping) => Inversion::DampedLeastSquares { damping },
                None => {
                    return Err(Error::NotSet { input: "damping", why: "inversion \"dls\" needs damping μ > 0" });
                }
            },
            "transpose" => Inversion::Transpose,
            "user" => Inversion::UserDefined,
            _ => return Err(Error::UnknownName { input: "inversion", accepted: Self::NAMES }),
        };
        match damping {
            Some(value) if !matches!(inversion, Inversion::DampedLeastSquares { .. }) => {
                Err(Error::OutOfRange { input: "damping", why: "only applies to inversion \"dls\"", value })
            }
            _ => Ok(inversion),
        }
    }
}

impl core::str::FromStr for Inversion {
    type Err = Error;
    /// [`Inversion::from_name`] without a damping (so `"dls"` is refused).
    fn from_str(s: &str) -> Result<Self> {
        Inversion::from_name(s, None)
    }
}

/// What a [`Servo`] is built from (no feature-sized data: the same for every capacity `K`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ServoConfig {
    /// The gain.
    pub gain: GainConfig,
    /// Which `L̂`.
    pub source: InteractionSource,
    /// How `C` is formed.
    pub inversion: Inversion,
    /// The solver's relative rank tolerance.
    pub rank_tolerance: f64,
    /// The solver's fast-path limit on `κ_F` (0: SVD only).
    pub fast_limit: f64,
    /// `μ` of continuous sequencing.
    pub mu: f64,
    /// The `Ker C` flag's threshold on [`Diagnostics::range_fraction`].
    pub kernel_threshold: f64,
    /// How much the diagnostics compute.
    pub diagnostics: DiagnosticsLevel,
    /// Velocity limits (`+∞`: none), if any.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_f64::option_vector"))]
    pub velocity_limits: Option<Vec6>,
}

impl Default for ServoConfig {
    /// [`Servo::new`] with [`crate::gain::DEFAULT_GAIN`] and [`InteractionSource::Current`].
    fn default() -> Self {
        Servo::<1>::new(Gain::default(), InteractionSource::Current).config()
    }
}

/// What a [`Servo`] has learnt while running, enough to continue bit for bit: the iteration count (in the
/// diagnostics), the constant `L̂` (desired, computed at the first iteration, or user-defined) and its rows,
/// the user `C` and its rows, `e1(0)` of sequencing and the outputs of the last step.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ServoState<const K: usize> {
    /// The constant `L̂` (rows past `interaction_rows` are zero), `None` until it is known.
    pub interaction: Option<Interaction<K>>,
    /// Its rows.
    pub interaction_rows: usize,
    /// The user `C` (columns past `combination_rows` are zero), if set.
    pub combination: Option<SMatrix<f64, 6, K>>,
    /// Its columns (the rows of the stacks it applies to).
    pub combination_rows: usize,
    /// `e1(0)` of continuous sequencing, once stored.
    pub e1_initial: Option<Vec6>,
    /// The task function `e` of the last step.
    pub task_error: Vec6,
    /// `e1` of the last step.
    pub e1: Vec6,
    /// The diagnostics of the last step (its `iteration` is the iteration count).
    pub diagnostics: Diagnostics,
}

/// A matrix set by the user, or computed once.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Cache {
    /// Nothing stored.
    Empty,
    /// `l_const` is set (user matrix) but the gain matrix is not computed.
    Matrix,
    /// `l_const` and `g_const` are ready.
    Ready,
}

/// A visual servo: a control law configured once (gain, interaction matrix, inversion, rank tolerance),
/// stepped with a [`Stack`] of up to `K` feature rows. See the [module documentation](self).
#[derive(Debug, Clone)]
pub struct Servo<const K: usize> {
    gain: Gain,
    source: InteractionSource,
    inversion: Inversion,
    solver: Solver,
    damped: Solver,
    mu: f64,
    kernel_threshold: f64,
    level: DiagnosticsLevel,
    limits: Option<Vec6>,
    // A constant L̂ (desired or user-defined) and its gain matrix G with e1 = G (s − s*).
    cache: Cache,
    l_const: Interaction<K>,
    l_const_rows: usize,
    g_const: SMatrix<f64, 6, K>,
    /// `L̂⁺` of the constant matrix (for the `Ker C` test of the damped and transpose laws).
    p_const: SMatrix<f64, 6, K>,
    info_const: SolveInfo,
    // A user-defined C.
    c_user: Option<UserC<K>>,
    // Continuous sequencing.
    e1_initial: Option<Vec6>,
    // Outputs.
    task_error: Vec6,
    e1: Vec6,
    diagnostics: Diagnostics,
}

#[derive(Debug, Clone, Copy)]
struct UserC<const K: usize> {
    c: SMatrix<f64, 6, K>,
    /// `C⁺` (K × 6), for the projector `C⁺C` on the row space of `C`.
    c_pinv: Interaction<K>,
    rows: usize,
    rank: usize,
    condition: f64,
}

/// The result of combining `L̂` and `s − s*`.
struct Combined {
    e_task: Vec6,
    e1: Vec6,
    info: SolveInfo,
    c_rank: usize,
    c_condition: f64,
    /// `‖P (s − s*)‖`, `P` the projector on the row space of `C`.
    projected_norm: f64,
}

impl<const K: usize> Servo<K> {
    /// A servo with gain `gain` and interaction matrix `source`, ViSP's pseudo-inverse (tolerance 1e-6,
    /// normal-equation fast path), `μ = 4` for sequencing and [`DiagnosticsLevel::Basic`].
    pub fn new(gain: Gain, source: InteractionSource) -> Self {
        let info = SolveInfo {
            method: Method::Product,
            rank: 0,
            condition: 0.0,
            condition_is_bound: false,
            singular_values: None,
        };
        Self {
            gain,
            source,
            inversion: Inversion::PseudoInverse,
            solver: Solver::new(),
            damped: Solver::new(),
            mu: VISP_MU,
            kernel_threshold: DEFAULT_KERNEL_THRESHOLD,
            level: DiagnosticsLevel::Basic,
            limits: None,
            cache: Cache::Empty,
            l_const: Interaction::zeros(),
            l_const_rows: 0,
            g_const: SMatrix::zeros(),
            p_const: SMatrix::zeros(),
            info_const: info,
            c_user: None,
            e1_initial: None,
            task_error: Vec6::zeros(),
            e1: Vec6::zeros(),
            diagnostics: Diagnostics::empty(),
        }
    }

    /// The servo of a configuration, checked as the `with_*` builders check it.
    pub fn from_config(config: &ServoConfig) -> Result<Self> {
        let solver = Solver::new().with_tolerance(config.rank_tolerance)?.with_fast_limit(config.fast_limit)?;
        let mut servo = Self::new(Gain::from_config(&config.gain)?, config.source)
            .with_solver(solver)?
            .with_inversion(config.inversion)?
            .with_mu(config.mu)?
            .with_kernel_threshold(config.kernel_threshold)?
            .with_diagnostics(config.diagnostics);
        if let Some(limits) = config.velocity_limits {
            servo = servo.with_velocity_limits(limits)?;
        }
        Ok(servo)
    }

    /// The configuration: `Servo::from_config(&s.config())` is a fresh servo set up as `s`.
    pub fn config(&self) -> ServoConfig {
        ServoConfig {
            gain: *self.gain.config(),
            source: self.source,
            inversion: self.inversion,
            rank_tolerance: self.solver.tolerance(),
            fast_limit: self.solver.fast_limit(),
            mu: self.mu,
            kernel_threshold: self.kernel_threshold,
            diagnostics: self.level,
            velocity_limits: self.limits,
        }
    }

    /// What the servo has learnt (see [`ServoState`]).
    pub fn state(&self) -> ServoState<K> {
        let c = self.c_user.as_ref();
        ServoState {
            interaction: (self.cache != Cache::Empty).then_some(self.l_const),
            interaction_rows: if self.cache == Cache::Empty { 0 } else { self.l_const_rows },
            combination: c.map(|c| c.c),
            combination_rows: c.map_or(0, |c| c.rows),
            e1_initial: self.e1_initial,
            task_error: self.task_error,
            e1: self.e1,
            diagnostics: self.diagnostics,
        }
    }

    /// A servo that continues from `(config, state)` exactly as the one they were taken from. Checks the
    /// configuration as [`Servo::from_config`], the matrices as [`Servo::set_user_interaction`] and
    /// [`Servo::set_combination`], and the state's fields (finite, sizes within `K`, an `L̂` only for a
    /// desired or user-defined source), naming the field that is wrong.
    pub fn from_parts(config: &ServoConfig, state: &ServoState<K>) -> Result<Self> {
        let mut servo = Self::from_config(config)?;
        if let Some(c) = &state.combination {
            servo.store_combination(c, state.combination_rows).map_err(|e| state_error(e, "ServoState.combination"))?;
        } else if state.combination_rows != 0 {
            return Err(Error::SizeMismatch {
                input: "ServoState.combination_rows (no C)",
                expected: 0,
                got: state.combination_rows,
            });
        }
        match (&state.interaction, config.source) {
            (None, _) if state.interaction_rows != 0 => {
                return Err(Error::SizeMismatch {
                    input: "ServoState.interaction_rows (no L̂)",
                    expected: 0,
                    got: state.interaction_rows,
                });
            }
            (None, _) => {}
            (Some(l), InteractionSource::Desired | InteractionSource::UserDefined) => {
                check_rows("ServoState.interaction_rows", state.interaction_rows, K)?;
                check_finite("ServoState.interaction", l.as_slice())?;
                if l.rows(state.interaction_rows, K - state.interaction_rows).iter().any(|x| *x != 0.0) {
                    return Err(Error::OutOfRange {
                        input: "ServoState.interaction",
                        why: "rows past interaction_rows must be zero",
                        value: l.rows(state.interaction_rows, K - state.interaction_rows).amax(),
                    });
                }
                servo.l_const = *l;
                servo.l_const_rows = state.interaction_rows;
                servo.cache = Cache::Matrix;
            }
            (Some(_), _) => {
                return Err(Error::NotSet {
                    input: "ServoState.interaction",
                    why: "a constant L̂ is only stored for interaction \"desired\" or \"user\"",
                });
            }
        }
        if let Some(e) = &state.e1_initial {
            check_finite("ServoState.e1_initial", e.as_slice())?;
        }
        check_finite("ServoState.task_error", state.task_error.as_slice())?;
        check_finite("ServoState.e1", state.e1.as_slice())?;
        let d = &state.diagnostics;
        if d.rows > K {
            return Err(Error::CapacityExceeded { input: "ServoState.diagnostics.rows", needed: d.rows, capacity: K });
        }
        if d.iteration > 0 && d.rows == 0 {
            return Err(Error::SizeMismatch {
                input: "ServoState.diagnostics.rows (after a step)",
                expected: 1,
                got: 0,
            });
        }
        check_finite(
            "ServoState.diagnostics",
            &[d.error_norm, d.task_error_norm, d.gain, d.range_fraction, d.velocity_scale],
        )?;
        servo.e1_initial = state.e1_initial;
        servo.task_error = state.task_error;
        servo.e1 = state.e1;
        servo.diagnostics = *d;
        Ok(servo)
    }

    /// Chooses how `C` is formed (checks the damping of [`Inversion::DampedLeastSquares`]: finite, > 0).
    pub fn with_inversion(mut self, inversion: Inversion) -> Result<Self> {
        self.set_inversion(inversion)?;
        Ok(self)
    }

    /// Sets the solver (rank tolerance, fast-path limit); its damping is ignored (use
    /// [`Inversion::DampedLeastSquares`]).
    pub fn with_solver(mut self, solver: Solver) -> Result<Self> {
        self.solver = solver.with_damping(0.0)?;
        let inversion = self.inversion;
        self.set_inversion(inversion)?;
        self.invalidate_cache();
        Ok(self)
    }

    /// Sets `μ` of continuous sequencing (finite, ≥ 0).
    pub fn with_mu(mut self, mu: f64) -> Result<Self> {
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(Error::OutOfRange { input: "sequencing μ", why: "must be finite and ≥ 0", value: mu });
        }
        self.mu = mu;
        Ok(self)
    }

    /// Velocity limits `|v_i| ≤ limit_i` (`> 0`, `+∞`: none) applied by scaling the whole twist, so its
    /// direction is kept (ViSP applies them in the robot, `vpRobot::saturateVelocities`; off by default).
    pub fn with_velocity_limits(mut self, limits: Vec6) -> Result<Self> {
        crate::limits::check_limits(&limits)?;
        self.limits = Some(limits);
        Ok(self)
    }

    /// Sets the diagnostics level.
    pub fn with_diagnostics(mut self, level: DiagnosticsLevel) -> Self {
        self.level = level;
        self
    }

    /// Sets the [`Diagnostics::range_fraction`] threshold of the `Ker C` flag (in `[0, 1]`).
    pub fn with_kernel_threshold(mut self, threshold: f64) -> Result<Self> {
        if !(0.0..=1.0).contains(&threshold) {
            return Err(Error::OutOfRange { input: "Ker C threshold", why: "must be in [0, 1]", value: threshold });
        }
        self.kernel_threshold = threshold;
        Ok(self)
    }

    /// Changes how `C` is formed; a cached constant gain matrix is recomputed at the next step.
    pub fn set_inversion(&mut self, inversion: Inversion) -> Result<()> {
        if let Inversion::DampedLeastSquares { damping } = inversion {
            if !(damping.is_finite() && damping > 0.0) {
                return Err(Error::OutOfRange {
                    input: "damped least squares μ",
                    why: "must be finite and > 0",
                    value: damping,
                });
            }
            self.damped = self.solver.with_damping(damping)?;
        }
        self.inversion = inversion;
        self.invalidate_cache();
        Ok(())
    }

    /// Changes the gain (takes effect at the next step).
    pub fn set_gain(&mut self, gain: Gain) {
        self.gain = gain;
    }

    /// The gain.
    pub fn gain(&self) -> &Gain {
        &self.gain
    }

    /// Sets the matrix of [`InteractionSource::UserDefined`]: its first `rows` rows (the others are ignored and
    /// stored as zero). It must be finite and have as many rows as the stacks it will be used with; a servo
    /// built with another source rejects it.
    pub fn set_user_interaction(&mut self, l: &Interaction<K>, rows: usize) -> Result<()> {
        if self.source != InteractionSource::UserDefined {
            return Err(Error::NotSet {
                input: "interaction \"user\"",
                why: "a user interaction matrix L̂ applies only to a servo built with interaction \"user\"",
            });
        }
        check_rows("user interaction matrix rows", rows, K)?;
        check_finite("user interaction matrix", l.as_slice())?;
        let mut m = *l;
        for i in rows..K {
            m.row_mut(i).fill(0.0);
        }
        self.l_const = m;
        self.l_const_rows = rows;
        self.cache = Cache::Matrix;
        Ok(())
    }

    /// Sets the `6 × k` combination matrix `C` of [`Inversion::UserDefined`] (its first `rows` columns; the
    /// others are ignored and stored as zero). Finite; `rows` must match the stacks.
    ///
    /// Only a servo built with [`Inversion::UserDefined`] takes a `C`: the other inversions form `C` from
    /// `L̂` themselves (`L̂⁺`, `(L̂ᵀL̂ + μ²I)⁻¹L̂ᵀ`, `L̂ᵀ`), so a `C` given to them would be ignored; it is
    /// refused with [`Error::NotSet`] instead (ViSP's `vpServo` has no user `C` at all: its laws are
    /// these built-in ones). A `C` set under `"user"` is kept if [`Servo::set_inversion`] changes the
    /// inversion, and used again when it changes back.
    pub fn set_combination(&mut self, c: &SMatrix<f64, 6, K>, rows: usize) -> Result<()> {
        if self.inversion != Inversion::UserDefined {
            return Err(Error::NotSet {
                input: "inversion \"user\"",
                why: "a combination matrix C applies only to it: inversions \"pinv\", \"dls\" and \"transpose\" \
                      form C from L̂ themselves (build the servo with inversion \"user\" to use this C)",
            });
        }
        self.store_combination(c, rows)
    }

    /// Stores `C` whatever the inversion (a restored state may hold one set before the inversion changed).
    fn store_combination(&mut self, c: &SMatrix<f64, 6, K>, rows: usize) -> Result<()> {
        check_rows("combination matrix C columns", rows, K)?;
        check_finite("combination matrix C", c.as_slice())?;
        let mut m = *c;
        for j in rows..K {
            m.column_mut(j).fill(0.0);
        }
        // C's singular values are those of Cᵀ (K × 6).
        let ct: Interaction<K> = m.transpose();
        let s = svd(&ct);
        let rank = s.rank(self.solver.tolerance());
        let n = rows.min(6);
        let sv = s.singular_values();
        let condition = if rank == n && n > 0 { sv[0] / sv[n - 1] } else { f64::INFINITY };
        let c_pinv: Interaction<K> = s.pseudo_inverse(self.solver.tolerance()).transpose();
        self.c_user = Some(UserC { c: m, c_pinv, rows, rank, condition });
        self.invalidate_cache();
        Ok(())
    }

    /// Forces `L_{s*}` (and its pseudo-inverse) to be recomputed at the next step (ViSP's
    /// `setForceInteractionMatrixComputation` for one iteration), e.g. after the desired features changed.
    pub fn refresh_desired(&mut self) {
        if self.source == InteractionSource::Desired {
            self.cache = Cache::Empty;
        }
    }

    /// Forgets the iteration count, `e1(0)` of sequencing and the desired matrix computed at the first
    /// iteration (a user-defined matrix is kept).
    pub fn reset(&mut self) {
        self.invalidate_cache();
        if self.source == InteractionSource::Desired {
            self.cache = Cache::Empty;
        }
        self.e1_initial = None;
        self.diagnostics = Diagnostics::empty();
        self.task_error = Vec6::zeros();
        self.e1 = Vec6::zeros();
    }

    /// Forgets `e1(0)`: the next [`Servo::step_sequenced`] starts a new task.
    pub fn reset_sequencing(&mut self) {
        self.e1_initial = None;
    }

    /// Drops the gain matrix of a constant `L̂` (recomputed at the next step), keeping `L̂` itself: the
    /// desired matrix stays the one of the first iteration.
    fn invalidate_cache(&mut self) {
        if self.cache == Cache::Ready {
            self.cache = Cache::Matrix;
        }
    }

    /// The diagnostics of the last step.
    #[inline]
    pub fn diagnostics(&self) -> &Diagnostics {
        &self.diagnostics
    }

    /// The task function `e = C (s − s*)` of the last step [6.59].
    #[inline]
    pub fn task_error(&self) -> &Vec6 {
        &self.task_error
    }

    /// `e1 = (C L̂)⁺ C (s − s*)` of the last step (ViSP's `e1`; `= L̂⁺(s − s*)` for the pseudo-inverse),
    /// so that `v = −λ e1`.
    #[inline]
    pub fn e1(&self) -> &Vec6 {
        &self.e1
    }

    /// One iteration: `v = −λ e1` (ViSP's `computeControlLaw()`).
    pub fn step(&mut self, stack: &Stack<K>) -> Result<Vec6> {
        let (e1, lambda) = self.compute(stack)?;
        self.output(-lambda * e1)
    }

    /// One iteration of the general law with its feed-forward term [6.64]:
    /// `v = (C L̂)⁻¹ (−λ e − ∂ê/∂t)`, with `de_dt = ∂ê/∂t` in task space (6 components, `C ∂(s − s*)/∂t`).
    /// For the pseudo-inverse, damped and transpose laws `C L̂` is taken as `I` (as ViSP does), so
    /// `v = −λ e1 − ∂ê/∂t`; for a user-defined `C`, `v = −λ e1 − (C L̂)⁺ ∂ê/∂t`.
    pub fn step_with_feedforward(&mut self, stack: &Stack<K>, de_dt: &Vec6) -> Result<Vec6> {
        check_finite("feed-forward ∂e/∂t", de_dt.as_slice())?;
        let (e1, lambda) = self.compute(stack)?;
        let ff = match self.inversion {
            Inversion::UserDefined => self.j_pinv(stack)? * de_dt,
            _ => *de_dt,
        };
        self.output(-lambda * e1 - ff)
    }

    /// Continuous sequencing (ViSP's `computeControlLaw(t)`): `v = −λ e1 + λ e1(0) exp(−μ t)`. `e1(0)` is
    /// stored at the first sequenced call and whenever `|t| < ε`; `t` is the time since the task started.
    pub fn step_sequenced(&mut self, stack: &Stack<K>, t: f64) -> Result<Vec6> {
        check_sequencing_time(t)?;
        let (e1, lambda) = self.compute(stack)?;
        let e1_0 = self.initial_e1(&e1, t);
        self.output(-lambda * e1 + lambda * e1_0 * libm::exp(-self.mu * t))
    }

    /// Continuous sequencing with the initial task derivative (ViSP's `computeControlLaw(t, ė(0))`):
    /// `v = −λ e1 + (ė(0) + λ e1(0)) exp(−μ t)`.
    pub fn step_sequenced_with_rate(&mut self, stack: &Stack<K>, t: f64, e_dot_0: &Vec6) -> Result<Vec6> {
        check_sequencing_time(t)?;
        check_finite("initial task derivative ė(0)", e_dot_0.as_slice())?;
        let (e1, lambda) = self.compute(stack)?;
        let e1_0 = self.initial_e1(&e1, t);
        self.output(-lambda * e1 + (e_dot_0 + lambda * e1_0) * libm::exp(-self.mu * t))
    }

    /// Checks the velocity and scales it to the limits, if any.
    #[inline]
    fn output(&mut self, v: Vec6) -> Result<Vec6> {
        check_finite("computed velocity", v.as_slice())?;
        match &self.limits {
            None => Ok(v),
            Some(limits) => {
                let (v, k) = crate::limits::scale_to_limits(&v, limits)?;
                self.diagnostics.velocity_scale = k;
                Ok(v)
            }
        }
    }

    fn initial_e1(&mut self, e1: &Vec6, t: f64) -> Vec6 {
        match self.e1_initial {
            Some(e) if t.abs() >= f64::EPSILON => e,
            _ => {
                self.e1_initial = Some(*e1);
                *e1
            }
        }
    }

    /// The eigenvalues of `C L_s Ĵ⁺` for the true interaction matrix `true_l` (simulation), at the matrix
    /// `L̂` this servo uses for `stack`: `Ĵ = C L̂` for a user-defined `C` [6.68], `Ĵ = I` for the
    /// pseudo-inverse ([6.66] for `k = 6`, `L̂⁺ L_s` [6.81] for `k > 6`), damped and transpose laws, whose
    /// closed loop is `ė = −λ C L_s e`. Call it after [`Servo::step`] with the same stack.
    pub fn positivity(&self, stack: &Stack<K>, true_l: &Interaction<K>) -> Result<Positivity> {
        check_finite("true interaction matrix", true_l.as_slice())?;
        let rows = stack.len();
        let l = self.l_hat(stack)?;
        let c: SMatrix<f64, 6, K> = match self.inversion {
            // Off the hot path: the SVD, for C L̂ = I to the last digits.
            Inversion::PseudoInverse => self.solver.svd_only().pseudo_inverse(&l, rows).0,
            Inversion::DampedLeastSquares { .. } => self.damped.svd_only().pseudo_inverse(&l, rows).0,
            Inversion::Transpose => l.transpose(),
            Inversion::UserDefined => self.user_c(rows)?.c,
        };
        let m: Mat6 = match self.inversion {
            Inversion::UserDefined => {
                let j: Mat6 = c * l;
                let jp: Mat6 = self.solver.svd_only().pseudo_inverse(&j, 6).0;
                c * true_l * jp
            }
            _ => c * true_l,
        };
        Positivity::of(&m)
    }

    fn j_pinv(&self, stack: &Stack<K>) -> Result<Mat6> {
        let c = self.user_c(stack.len())?.c;
        let l = self.l_hat(stack)?;
        let j: Mat6 = c * l;
        Ok(self.solver.pseudo_inverse(&j, 6).0)
    }

    fn user_c(&self, rows: usize) -> Result<&UserC<K>> {
        let c = self.c_user.as_ref().ok_or(Error::NotSet {
            input: "combination matrix C",
            why: "inversion \"user\" needs C: call set_combination(C) before stepping",
        })?;
        if c.rows != rows {
            return Err(Error::SizeMismatch {
                input: "combination matrix C columns vs stack rows",
                expected: rows,
                got: c.rows,
            });
        }
        Ok(c)
    }

    /// The matrix `L̂` for `stack` (a copy; used off the hot path).
    fn l_hat(&self, stack: &Stack<K>) -> Result<Interaction<K>> {
        match self.source {
            InteractionSource::Current => Ok(stack.interaction_full()),
            InteractionSource::Mean => Ok(mean(stack)),
            InteractionSource::Desired | InteractionSource::UserDefined => match self.cache {
                Cache::Empty if self.source == InteractionSource::Desired => Ok(stack.interaction_desired_full()),
                Cache::Empty => Err(user_l_missing()),
                _ => {
                    self.check_const_rows(stack.len())?;
                    Ok(self.l_const)
                }
            },
        }
    }

    fn check_const_rows(&self, rows: usize) -> Result<()> {
        if self.l_const_rows == rows {
            return Ok(());
        }
        Err(Error::SizeMismatch {
            input: match self.source {
                InteractionSource::Desired => {
                    "stack rows vs the rows of L_s* taken at the first step (call refresh_desired() after changing \
                     the features)"
                }
                _ => "stack rows vs the user-defined interaction matrix rows",
            },
            expected: self.l_const_rows,
            got: rows,
        })
    }

    /// Computes `e1` and `λ`, fills the outputs and diagnostics.
    fn compute(&mut self, stack: &Stack<K>) -> Result<(Vec6, f64)> {
        let rows = stack.len();
        if rows == 0 {
            return Err(Error::EmptyStack);
        }
        check_finite("feature error s − s*", stack.error_slice())?;
        let e = &stack.error_full();

        let combined = match (self.source, self.inversion) {
            // The hot path: LᵀL and Lᵀe accumulated from the stack's rows in place.
            (InteractionSource::Current, Inversion::PseudoInverse) => {
                self.combine_rows(|| stack.rows_with_error(), rows)
            }
            (InteractionSource::Mean, Inversion::PseudoInverse) => {
                self.combine_rows(|| stack.mean_rows_with_error(), rows)
            }
            (InteractionSource::Current, _) => self.combine(&stack.interaction_full(), rows, e)?,
            (InteractionSource::Mean, _) => self.combine(&mean(stack), rows, e)?,
            (InteractionSource::Desired | InteractionSource::UserDefined, _) => {
                match (self.source, self.cache) {
                    (InteractionSource::Desired, Cache::Empty) => {
                        self.l_const = stack.interaction_desired_full();
                        self.l_const_rows = rows;
                        self.cache = Cache::Matrix;
                    }
                    (_, Cache::Empty) => return Err(user_l_missing()),
                    _ => {}
                }
                self.check_const_rows(rows)?;
                if self.cache == Cache::Matrix {
                    self.prepare_const()?;
                }
                self.combine_const(rows, e)?
            }
        };

        let error_norm = e.norm();
        let mut info = combined.info;
        if self.level == DiagnosticsLevel::Full && info.singular_values.is_none() {
            let s = match self.source {
                InteractionSource::Current => svd(&stack.interaction_full()),
                InteractionSource::Mean => svd(&mean(stack)),
                _ => svd(&self.l_const),
            };
            info.rank = s.rank(self.solver.tolerance());
            info.condition = s.condition(rows);
            info.condition_is_bound = false;
            info.singular_values = Some(s.singular_values());
        }
        let range_fraction = if error_norm > 0.0 { (combined.projected_norm / error_norm).min(1.0) } else { 1.0 };

        let lambda = self.gain.evaluate(&combined.e1, error_norm)?;

        self.task_error = combined.e_task;
        self.e1 = combined.e1;
        self.diagnostics = Diagnostics {
            iteration: self.diagnostics.iteration.saturating_add(1),
            rows,
            error_norm,
            task_error_norm: combined.e_task.norm(),
            gain: lambda,
            method: info.method,
            rank: info.rank,
            condition: info.condition,
            condition_is_bound: info.condition_is_bound,
            singular_values: info.singular_values,
            c_rank: combined.c_rank,
            c_condition: combined.c_condition,
            range_fraction,
            near_kernel: error_norm > KERNEL_ERROR_FLOOR && range_fraction < self.kernel_threshold,
            velocity_scale: 1.0,
        };
        Ok((combined.e1, lambda))
    }

    /// `L̂`'s rank and condition (fast factor when it applies, else the SVD).
    fn l_info(&self, l: &Interaction<K>, rows: usize) -> SolveInfo {
        match self.solver.fast_factor(l, rows) {
            Some(f) => SolveInfo {
                method: Method::NormalEquations,
                rank: 6,
                condition: f.condition_bound(),
                condition_is_bound: true,
                singular_values: None,
            },
            None => {
                let s = svd(l);
                SolveInfo {
                    method: Method::Svd,
                    rank: s.rank(self.solver.tolerance()),
                    condition: s.condition(rows),
                    condition_is_bound: false,
                    singular_values: Some(s.singular_values()),
                }
            }
        }
    }

    /// Rank and condition of `C` from those of `L̂` for the built-in combinations.
    fn c_stats(&self, info: &SolveInfo, rows: usize) -> (usize, f64) {
        let n = rows.min(6);
        let full = info.rank == n;
        match (self.inversion, info.singular_values) {
            (Inversion::DampedLeastSquares { damping }, Some(sv)) => {
                // σ_i(C) = σ_i / (σ_i² + μ²) for σ_i > 0.
                let mu2 = damping * damping;
                let (mut hi, mut lo, mut count) = (0.0f64, f64::INFINITY, 0);
                for &s in sv.iter().take(n) {
                    if s > 0.0 {
                        let c = s / (s * s + mu2);
                        hi = hi.max(c);
                        lo = lo.min(c);
                        count += 1;
                    }
                }
                (count, if count == n && count > 0 { hi / lo } else { f64::INFINITY })
            }
            // cond(C_dls) ≤ cond(L̂): the fast path's bound on L̂ also bounds C.
            _ => (info.rank, if full { info.condition } else { f64::INFINITY }),
        }
    }

    /// The pseudo-inverse law on `L̂` given row by row with `e` ([`Solver::solve_rows`]).
    #[inline(always)]
    fn combine_rows<I: Iterator<Item = ([f64; 6], f64)>>(&self, rows_of: impl Fn() -> I, rows: usize) -> Combined {
        // ‖P e‖² = ‖L̂ L̂⁺ e‖² = (L̂ᵀe)·e1 (P an orthogonal projector).
        let (e1, info, pe2) = self.solver.solve_rows::<K, I>(rows_of);
        let (c_rank, c_condition) = self.c_stats(&info, rows);
        Combined { e_task: e1, e1, info, c_rank, c_condition, projected_norm: libm::sqrt(pe2.max(0.0)) }
    }

    fn combine(&self, l: &Interaction<K>, rows: usize, e: &SVector<f64, K>) -> Result<Combined> {
        match self.inversion {
            Inversion::PseudoInverse => {
                // ‖P e‖² = ‖L̂ L̂⁺ e‖² = (L̂ᵀe)·e1 (P an orthogonal projector).
                let (e1, info, pe2) = self.solver.solve_projected(l, rows, e);
                let (c_rank, c_condition) = self.c_stats(&info, rows);
                Ok(Combined { e_task: e1, e1, info, c_rank, c_condition, projected_norm: libm::sqrt(pe2.max(0.0)) })
            }
            Inversion::DampedLeastSquares { .. } => {
                let (e1, info) = self.damped.solve(l, rows, e);
                let (c_rank, c_condition) = self.c_stats(&info, rows);
                // Ker C = Ker L̂ᵀ: project with the undamped pseudo-inverse.
                let (x, _) = self.solver.solve(l, rows, e);
                Ok(Combined { e_task: e1, e1, info, c_rank, c_condition, projected_norm: (l * x).norm() })
            }
            Inversion::Transpose => {
                let e1 = l.tr_mul(e);
                let info = self.l_info(l, rows);
                let (c_rank, c_condition) = self.c_stats(&info, rows);
                let (x, _) = self.solver.solve(l, rows, e);
                Ok(Combined { e_task: e1, e1, info, c_rank, c_condition, projected_norm: (l * x).norm() })
            }
            Inversion::UserDefined => {
                let uc = *self.user_c(rows)?;
                let e_task = uc.c * e;
                let j: Mat6 = uc.c * l;
                let (e1, _) = self.solver.solve(&j, 6, &e_task);
                let info = self.l_info(l, rows);
                let pe = uc.c_pinv * e_task;
                Ok(Combined { e_task, e1, info, c_rank: uc.rank, c_condition: uc.condition, projected_norm: pe.norm() })
            }
        }
    }

    /// Computes the gain matrix `G` of a constant `L̂` (`e1 = G (s − s*)`), once.
    fn prepare_const(&mut self) -> Result<()> {
        let rows = self.l_const_rows;
        let l = self.l_const;
        let (p, pinfo) = self.solver.pseudo_inverse(&l, rows);
        let (g, info) = match self.inversion {
            Inversion::PseudoInverse => (p, pinfo),
            Inversion::DampedLeastSquares { .. } => self.damped.pseudo_inverse(&l, rows),
            Inversion::Transpose => (l.transpose(), pinfo),
            Inversion::UserDefined => {
                let uc = *self.user_c(rows)?;
                let j: Mat6 = uc.c * l;
                let jp: Mat6 = self.solver.pseudo_inverse(&j, 6).0;
                (jp * uc.c, pinfo)
            }
        };
        self.g_const = g;
        self.p_const = p;
        self.info_const = info;
        self.cache = Cache::Ready;
        Ok(())
    }

    fn combine_const(&self, rows: usize, e: &SVector<f64, K>) -> Result<Combined> {
        let e1 = self.g_const * e;
        let mut info = self.info_const;
        let (c_rank, c_condition) = match self.inversion {
            Inversion::UserDefined => {
                let uc = self.user_c(rows)?;
                (uc.rank, uc.condition)
            }
            _ => self.c_stats(&info, rows),
        };
        info.method = Method::Product;
        let (e_task, projected_norm) = match self.inversion {
            Inversion::UserDefined => {
                let uc = self.user_c(rows)?;
                let et = uc.c * e;
                (et, (uc.c_pinv * et).norm())
            }
            Inversion::PseudoInverse => (e1, (self.l_const * e1).norm()),
            _ => (e1, (self.l_const * (self.p_const * e)).norm()),
        };
        Ok(Combined { e_task, e1, info, c_rank, c_condition, projected_norm })
    }
}

/// `½ (L_s + L_{s*})` [6.86].
#[inline]
fn mean<const K: usize>(stack: &Stack<K>) -> Interaction<K> {
    let mut m = stack.interaction_full();
    for (a, b) in m.as_mut_slice().iter_mut().zip(stack.interaction_desired_full().as_slice()) {
        *a = 0.5 * (*a + b);
    }
    m
}

fn user_l_missing() -> Error {
    Error::NotSet {
        input: "user-defined interaction matrix",
        why: "interaction \"user\" needs L̂: call set_interaction(L) (Rust: set_user_interaction) before stepping",
    }
}

/// An error of a setter, renamed after the state field it was called with.
fn state_error(e: Error, field: &'static str) -> Error {
    match e {
        Error::NonFinite { value, .. } => Error::NonFinite { input: field, value },
        Error::CapacityExceeded { needed, capacity, .. } => Error::CapacityExceeded { input: field, needed, capacity },
        other => other,
    }
}

fn check_rows(input: &'static str, rows: usize, capacity: usize) -> Result<()> {
    if rows == 0 {
        return Err(Error::EmptyStack);
    }
    if rows > capacity {
        return Err(Error::CapacityExceeded { input, needed: rows, capacity });
    }
    Ok(())
}

/// The time since the task started, for sequencing: finite and `≥ 0` (`exp(−μ t)` grows without bound
/// before the start).
fn check_sequencing_time(t: f64) -> Result<()> {
    check_finite("sequencing time t", &[t])?;
    if t < 0.0 {
        return Err(Error::OutOfRange {
            input: "sequencing time t",
            why: "must be ≥ 0 (the time since the task started)",
            value: t,
        });
    }
    Ok(())
}
