//! [`DynHybridTask`] and [`DynJointLimits`]: vs-core's [`HybridTask`] and [`JointLimits`] for a number of
//! controlled velocities `1..=`[`MAX_JOINTS`] and feature rows `≤` [`MAX_ROWS`] known at run time.
//!
//! The task is `HybridTask<MAX_ROWS, dof>` for the exact `dof` (the rows past the step's are ignored by the
//! core); vectors come and go as slices, matrices row-major. A step allocates nothing.
//!
//! ```
//! use vs_core::hybrid::{HybridConfig, Projector};
//! use vs_core::gain::GainConfig;
//! use vs_sim::dynamic::hybrid::{DynHybridTask, DynSecondary};
//! let config = HybridConfig { gain: GainConfig::default(), rank_tolerance: 1e-6, projector: Projector::Classic };
//! let mut task = DynHybridTask::new(&config, 10)?;
//! let j: Vec<f64> = (0..30).map(|i| if i % 11 == 0 { 1.0 } else { 0.0 }).collect();
//! let v = task.step(&[0.1, 0.2, 0.3], &j, None, &DynSecondary::None)?;
//! assert_eq!((v.len(), task.state().rank), (10, 3));
//! # Ok::<(), vs_core::Error>(())
//! ```

use super::{MAX_JOINTS, MAX_ROWS, check_size};
use nalgebra::{SMatrix, SVector};
use vs_core::Error;
use vs_core::hybrid::{HybridConfig, HybridState, HybridTask, JointLimits, JointLimitsConfig, JointZone, Secondary};

type Result<T> = vs_core::Result<T>;

/// A vector of at most [`MAX_JOINTS`] entries, on the stack; derefs to its `len` entries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointVector {
    data: [f64; MAX_JOINTS],
    len: usize,
}

impl JointVector {
    fn of<const N: usize>(v: &SVector<f64, N>) -> Self {
        let mut data = [0.0; MAX_JOINTS];
        data[..N].copy_from_slice(v.as_slice());
        Self { data, len: N }
    }
}

impl core::ops::Deref for JointVector {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.data[..self.len]
    }
}

/// A secondary task with its vectors as slices (see [`Secondary`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DynSecondary<'a> {
    /// None.
    None,
    /// A velocity along the free degrees of freedom (the law adds `P v`).
    Velocity(&'a [f64]),
    /// The gradient of a cost, weighted (the law adds `−λ P β ∂h/∂q`).
    Gradient {
        /// `∂h/∂q`.
        gradient: &'a [f64],
        /// `β ≥ 0`.
        weight: f64,
    },
    /// Any `e₂` with `∂e₂/∂t` (the law adds `−λ P e₂ − P ∂e₂/∂t` [6.97]).
    Task {
        /// `e₂`.
        e2: &'a [f64],
        /// `∂e₂/∂t`.
        de2_dt: &'a [f64],
    },
}

/// The error of a dof outside `1..=MAX_JOINTS`.
fn dof_error(input: &'static str, dof: usize) -> Error {
    check_size(input, dof, MAX_JOINTS).err().unwrap_or(Error::SizeMismatch { input, expected: MAX_JOINTS, got: dof })
}

fn svec<const N: usize>(input: &'static str, v: &[f64]) -> Result<SVector<f64, N>> {
    if v.len() != N {
        return Err(Error::SizeMismatch { input, expected: N, got: v.len() });
    }
    Ok(SVector::from_column_slice(v))
}

fn smat<const N: usize>(input: &'static str, v: &[f64]) -> Result<SMatrix<f64, N, N>> {
    if v.len() != N * N {
        return Err(Error::SizeMismatch { input, expected: N * N, got: v.len() });
    }
    Ok(SMatrix::from_row_slice(v))
}

fn row_major<const N: usize>(m: &SMatrix<f64, N, N>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

impl DynSecondary<'_> {
    fn core<const N: usize>(&self) -> Result<Secondary<N>> {
        Ok(match *self {
            DynSecondary::None => Secondary::None,
            DynSecondary::Velocity(v) => Secondary::Velocity(svec("secondary velocity", v)?),
            DynSecondary::Gradient { gradient, weight } => {
                Secondary::Gradient { gradient: svec("secondary cost gradient", gradient)?, weight }
            }
            DynSecondary::Task { e2, de2_dt } => {
                Secondary::Task { e2: svec("secondary task e2", e2)?, de2_dt: svec("secondary task de2_dt", de2_dt)? }
            }
        })
    }
}

/// The state of a [`DynHybridTask`]: [`HybridState`] with its `dof`-sized vectors and (row-major) matrices.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DynHybridState {
    /// Number of controlled velocities.
    pub dof: usize,
    /// Whether a primary step was made.
    pub ready: bool,
    /// Feature rows of the last step.
    pub rows: usize,
    /// Rank of the task Jacobian.
    pub rank: usize,
    /// Its singular values.
    pub singular_values: Vec<f64>,
    /// The gain `λ` used.
    pub lambda: f64,
    /// `‖s − s*‖`.
    pub error_norm: f64,
    /// The large projector's switch.
    pub switch: f64,
    /// `W⁺ e₁`.
    pub w_pinv_e1: Vec<f64>,
    /// `W⁺ ∂ê₁/∂t`.
    pub w_pinv_de1: Vec<f64>,
    /// `I − W⁺W`, row-major.
    pub classic: Vec<f64>,
    /// The projector used, row-major.
    pub projector: Vec<f64>,
    /// `v₁`.
    pub primary: Vec<f64>,
    /// The task function `e`.
    pub task: Vec<f64>,
    /// `∂ê/∂t`.
    pub task_rate: Vec<f64>,
}

impl DynHybridState {
    fn of<const N: usize>(s: &HybridState<N>) -> Self {
        Self {
            dof: N,
            ready: s.ready,
            rows: s.rows,
            rank: s.rank,
            singular_values: s.singular_values.as_slice().to_vec(),
            lambda: s.lambda,
            error_norm: s.error_norm,
            switch: s.switch,
            w_pinv_e1: s.w_pinv_e1.as_slice().to_vec(),
            w_pinv_de1: s.w_pinv_de1.as_slice().to_vec(),
            classic: row_major(&s.classic),
            projector: row_major(&s.projector),
            primary: s.primary.as_slice().to_vec(),
            task: s.task.as_slice().to_vec(),
            task_rate: s.task_rate.as_slice().to_vec(),
        }
    }

    fn core<const N: usize>(&self) -> Result<HybridState<N>> {
        Ok(HybridState {
            ready: self.ready,
            rows: self.rows,
            rank: self.rank,
            singular_values: svec("HybridState.singular_values", &self.singular_values)?,
            lambda: self.lambda,
            error_norm: self.error_norm,
            switch: self.switch,
            w_pinv_e1: svec("HybridState.w_pinv_e1", &self.w_pinv_e1)?,
            w_pinv_de1: svec("HybridState.w_pinv_de1", &self.w_pinv_de1)?,
            classic: smat("HybridState.classic", &self.classic)?,
            projector: smat("HybridState.projector", &self.projector)?,
            primary: svec("HybridState.primary", &self.primary)?,
            task: svec("HybridState.task", &self.task)?,
            task_rate: svec("HybridState.task_rate", &self.task_rate)?,
        })
    }
}

/// Joint-limit avoidance's zones and blocked joints (see [`vs_core::hybrid::JointLimitStatus`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynJointLimitStatus {
    zones: [JointZone; MAX_JOINTS],
    blocked: [bool; MAX_JOINTS],
    len: usize,
}

impl DynJointLimitStatus {
    /// The zone of each joint.
    pub fn zones(&self) -> &[JointZone] {
        &self.zones[..self.len]
    }
    /// Whether each joint is blocked by the primary task.
    pub fn blocked(&self) -> &[bool] {
        &self.blocked[..self.len]
    }
}

/// Joint limits of `1..=`[`MAX_JOINTS`] joints: their configuration (they have no state).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DynJointLimitsConfig {
    /// Lower limits.
    pub q_min: Vec<f64>,
    /// Upper limits.
    pub q_max: Vec<f64>,
    /// `ρ`.
    pub rho: f64,
    /// `ρ1`.
    pub rho1: f64,
    /// `λ_tune`.
    pub lambda_tune: f64,
    /// The return gain.
    pub return_gain: f64,
}

impl DynJointLimitsConfig {
    /// Limits with ViSP's parameters and the default return gain ([`JointLimits::new`]).
    pub fn new(q_min: &[f64], q_max: &[f64]) -> Self {
        use vs_core::hybrid::{DEFAULT_RETURN_GAIN, VISP_LAMBDA_TUNE, VISP_RHO, VISP_RHO1};
        Self {
            q_min: q_min.to_vec(),
            q_max: q_max.to_vec(),
            rho: VISP_RHO,
            rho1: VISP_RHO1,
            lambda_tune: VISP_LAMBDA_TUNE,
            return_gain: DEFAULT_RETURN_GAIN,
        }
    }

    fn core<const N: usize>(&self) -> Result<JointLimits<N>> {
        JointLimits::from_config(&JointLimitsConfig {
            q_min: svec("joint lower limits q_min", &self.q_min)?,
            q_max: svec("joint upper limits q_max", &self.q_max)?,
            rho: self.rho,
            rho1: self.rho1,
            lambda_tune: self.lambda_tune,
            return_gain: self.return_gain,
        })
    }
}

/// Runs `$body` with `const $n: usize` equal to `$dof` (`1..=16`), else an error naming `$what`.
macro_rules! with_dof {
    ($dof:expr, $what:expr, |$n:ident| $body:expr) => {
        with_dof!(@arms $dof, $what, $n, $body, 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
    };
    (@arms $dof:expr, $what:expr, $n:ident, $body:expr, $($k:literal)*) => {
        match $dof {
            $($k => {
                const $n: usize = $k;
                $body
            })*
            other => {
                return Err(dof_error($what, other))
            }
        }
    };
}

/// Joint limits of any size up to [`MAX_JOINTS`], checked once ([`JointLimits::from_config`]).
#[derive(Debug, Clone, PartialEq)]
pub struct DynJointLimits {
    config: DynJointLimitsConfig,
}

impl DynJointLimits {
    /// The limits of a configuration (checked as [`JointLimits::from_config`]; `q_min`, `q_max` of the same
    /// length `1..=16`).
    pub fn from_config(config: &DynJointLimitsConfig) -> Result<Self> {
        with_dof!(config.q_min.len(), "joint limits (joints)", |N| config.core::<N>().map(|_| ()))?;
        Ok(Self { config: config.clone() })
    }
    /// The configuration.
    pub fn config(&self) -> &DynJointLimitsConfig {
        &self.config
    }
    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.config.q_min.len()
    }
    /// [`JointLimits::thresholds`] (`None` past the last joint).
    pub fn thresholds(&self, i: usize) -> Result<Option<(f64, f64, f64, f64)>> {
        with_dof!(self.dof(), "joint limits (joints)", |N| Ok(self.config.core::<N>()?.thresholds(i)))
    }
    /// [`JointLimits::cost`].
    pub fn cost(&self, q: &[f64]) -> Result<f64> {
        with_dof!(self.dof(), "joint limits (joints)", |N| self.config.core::<N>()?.cost(&svec("q", q)?))
    }
    /// [`JointLimits::cost_gradient`].
    pub fn cost_gradient(&self, q: &[f64]) -> Result<JointVector> {
        with_dof!(self.dof(), "joint limits (joints)", |N| {
            Ok(JointVector::of(&self.config.core::<N>()?.cost_gradient(&svec("q", q)?)?))
        })
    }
    /// [`JointLimits::velocity`] (`projector` row-major, dof × dof).
    pub fn velocity(&self, q: &[f64], q_dot: &[f64], projector: &[f64]) -> Result<(JointVector, DynJointLimitStatus)> {
        with_dof!(self.dof(), "joint limits (joints)", |N| {
            let p = smat::<N>("projector P", projector)?;
            let (v, s) = self.config.core::<N>()?.velocity(&svec("q", q)?, &svec("qdot1", q_dot)?, &p)?;
            Ok((JointVector::of(&v), status(&s)))
        })
    }
}

fn status<const N: usize>(s: &vs_core::hybrid::JointLimitStatus<N>) -> DynJointLimitStatus {
    let mut out = DynJointLimitStatus { zones: [JointZone::Safe; MAX_JOINTS], blocked: [false; MAX_JOINTS], len: N };
    out.zones[..N].copy_from_slice(&s.zones);
    out.blocked[..N].copy_from_slice(&s.blocked);
    out
}

macro_rules! task_enum {
    ($($v:ident $k:literal)*) => {
        enum Task {
            $($v(Box<HybridTask<MAX_ROWS, $k>>),)*
        }
        /// Runs `$body` with `$t: HybridTask<MAX_ROWS, N>` of the task.
        macro_rules! with_task {
            ($task:expr, |$t:ident| $body:expr) => {
                match $task {
                    $(Task::$v($t) => $body,)*
                }
            };
        }
        fn new_task(config: &HybridConfig, dof: usize) -> Result<Task> {
            Ok(match dof {
                $($k => Task::$v(Box::new(HybridTask::from_config(config)?)),)*
                other => {
                    return Err(dof_error("hybrid task dof", other))
                }
            })
        }
        fn task_from_parts(config: &HybridConfig, state: &DynHybridState) -> Result<Task> {
            Ok(match state.dof {
                $($k => Task::$v(Box::new(HybridTask::from_parts(config, &state.core::<$k>()?)?)),)*
                other => {
                    return Err(dof_error("HybridState.dof", other))
                }
            })
        }
    };
}

task_enum!(N1 1 N2 2 N3 3 N4 4 N5 5 N6 6 N7 7 N8 8 N9 9 N10 10 N11 11 N12 12 N13 13 N14 14 N15 15 N16 16);

/// A [`HybridTask`] of `dof ∈ 1..=16` controlled velocities and up to [`MAX_ROWS`] feature rows.
pub struct DynHybridTask {
    task: Task,
}

impl core::fmt::Debug for DynHybridTask {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("DynHybridTask").field("dof", &self.dof()).field("config", &self.config()).finish()
    }
}

/// The error, Jacobian and feed-forward of a step at the task's capacity.
type Loaded<const N: usize> = (SVector<f64, MAX_ROWS>, SMatrix<f64, MAX_ROWS, N>, Option<SVector<f64, MAX_ROWS>>);

/// Copies `rows × N` row-major entries into the `MAX_ROWS × N` Jacobian and `rows` into the error.
fn load<const N: usize>(error: &[f64], jacobian: &[f64], de1_dt: Option<&[f64]>) -> Result<Loaded<N>> {
    let rows = error.len();
    if rows == 0 {
        return Err(Error::EmptyStack);
    }
    if rows > MAX_ROWS {
        return Err(Error::CapacityExceeded { input: "hybrid task rows", needed: rows, capacity: MAX_ROWS });
    }
    if jacobian.len() != rows * N {
        return Err(Error::SizeMismatch {
            input: "task Jacobian J entries (rows × dof)",
            expected: rows * N,
            got: jacobian.len(),
        });
    }
    let e = SVector::<f64, MAX_ROWS>::from_fn(|i, _| error.get(i).copied().unwrap_or(0.0));
    let j = SMatrix::<f64, MAX_ROWS, N>::from_fn(|i, c| if i < rows { jacobian[i * N + c] } else { 0.0 });
    let d = match de1_dt {
        None => None,
        Some(d) if d.len() == rows => Some(SVector::<f64, MAX_ROWS>::from_fn(|i, _| d.get(i).copied().unwrap_or(0.0))),
        Some(d) => {
            return Err(Error::SizeMismatch {
                input: "feed-forward de1_dt (as the error)",
                expected: rows,
                got: d.len(),
            });
        }
    };
    Ok((e, j, d))
}

impl DynHybridTask {
    /// A task of `config` controlling `dof` velocities.
    pub fn new(config: &HybridConfig, dof: usize) -> Result<Self> {
        Ok(Self { task: new_task(config, dof)? })
    }

    /// The task restored from `(config, state)` ([`HybridTask::from_parts`]).
    pub fn from_parts(config: &HybridConfig, state: &DynHybridState) -> Result<Self> {
        Ok(Self { task: task_from_parts(config, state)? })
    }

    /// The configuration.
    pub fn config(&self) -> HybridConfig {
        with_task!(&self.task, |t| t.config())
    }

    /// The state (the outputs of the last step).
    pub fn state(&self) -> DynHybridState {
        with_task!(&self.task, |t| DynHybridState::of(&t.state()))
    }

    /// Number of controlled velocities.
    pub fn dof(&self) -> usize {
        with_task!(&self.task, |t| t.w_pinv_e1().len())
    }

    /// Whether `W = L̂_s` ([`HybridTask::w_is_interaction`]).
    pub fn w_is_interaction(&self) -> bool {
        with_task!(&self.task, |t| t.w_is_interaction())
    }

    /// `W⁺W`, row-major ([`HybridTask::w_pinv_w`]).
    pub fn w_pinv_w(&self) -> Vec<f64> {
        with_task!(&self.task, |t| row_major(&t.w_pinv_w()))
    }

    /// Changes the gain (from the next step).
    pub fn set_gain(&mut self, gain: vs_core::gain::Gain) {
        with_task!(&mut self.task, |t| t.set_gain(gain))
    }

    /// One step ([`HybridTask::step_jacobian`]): the error `s − s*` (k), the task Jacobian (k × dof,
    /// row-major), optionally `∂ê₁/∂t` (k) and the secondary task.
    pub fn step(
        &mut self,
        error: &[f64],
        jacobian: &[f64],
        de1_dt: Option<&[f64]>,
        secondary: &DynSecondary<'_>,
    ) -> Result<JointVector> {
        with_task!(&mut self.task, |t| step(t, error, jacobian, de1_dt, secondary))
    }

    /// The contribution of a secondary task through the last step's projector ([`HybridTask::secondary`]).
    pub fn secondary(&self, secondary: &DynSecondary<'_>) -> Result<JointVector> {
        with_task!(&self.task, |t| secondary_of(t, secondary))
    }

    /// Joint-limit avoidance at `q` ([`HybridTask::joint_limit_avoidance`]).
    pub fn joint_limit_avoidance(
        &self,
        limits: &DynJointLimits,
        q: &[f64],
    ) -> Result<(JointVector, DynJointLimitStatus)> {
        if limits.dof() != self.dof() {
            return Err(Error::SizeMismatch {
                input: "joint limits (joints, as the task's dof)",
                expected: self.dof(),
                got: limits.dof(),
            });
        }
        with_task!(&self.task, |t| limit_avoidance(t, limits, q))
    }
}

fn step<const N: usize>(
    t: &mut HybridTask<MAX_ROWS, N>,
    error: &[f64],
    jacobian: &[f64],
    de1_dt: Option<&[f64]>,
    secondary: &DynSecondary<'_>,
) -> Result<JointVector> {
    let (e, j, d) = load::<N>(error, jacobian, de1_dt)?;
    let secondary = secondary.core::<N>()?;
    Ok(JointVector::of(&t.step_jacobian(&e, error.len(), &j, d.as_ref(), &secondary)?))
}

fn secondary_of<const N: usize>(t: &HybridTask<MAX_ROWS, N>, secondary: &DynSecondary<'_>) -> Result<JointVector> {
    Ok(JointVector::of(&t.secondary(&secondary.core::<N>()?)?))
}

fn limit_avoidance<const N: usize>(
    t: &HybridTask<MAX_ROWS, N>,
    limits: &DynJointLimits,
    q: &[f64],
) -> Result<(JointVector, DynJointLimitStatus)> {
    let (v, s) = t.joint_limit_avoidance(&limits.config.core::<N>()?, &svec("q", q)?)?;
    Ok((JointVector::of(&v), status(&s)))
}
