//! Runtime-sized target tracking (`vs_core::tracking`, [6.101], [6.102]): [`DynIntegrator`],
//! [`DynRateEstimator`], [`DynKalmanFilter`] (constant velocity or acceleration chosen at run time) and
//! [`DynTracker`], for errors of any size `1 ≤ dim ≤` [`MAX_TRACKED`].
//!
//! Each wraps the vs-core type of capacity [`MAX_TRACKED`]: the components are filtered independently, so
//! the entries past `dim`, kept at zero, leave the first `dim` exactly as the vs-core type of size `dim`
//! computes them. Slices are read at each update into fixed-size buffers: nothing is allocated per update.
//! The configuration is vs-core's; the state is vs-core's padded state with its size, and `from_parts`
//! checks both (the padding too).

use super::{MAX_TRACKED, check_size};
use nalgebra::{SMatrix, SVector};
use vs_core::tracking::{
    IntegratorConfig, IntegratorState, KalmanConfig, KalmanFilter, KalmanState, RateEstimator, RateEstimatorConfig,
    RateEstimatorState, Tracker, TrackerConfig, TrackerState,
};
use vs_core::{Error, Result};

/// The size of a tracked error when none is given: the 6 components of the task function of a camera twist.
pub const DEFAULT_DIM: usize = 6;

type Vector = SVector<f64, MAX_TRACKED>;
type Jacobian = SMatrix<f64, MAX_TRACKED, MAX_TRACKED>;

/// `values` (exactly `n` of them, named `input`) in a zero-padded vector.
fn padded(input: &'static str, values: &[f64], n: usize) -> Result<Vector> {
    if values.len() != n {
        return Err(Error::SizeMismatch { input, expected: n, got: values.len() });
    }
    let mut v = Vector::zeros();
    v.as_mut_slice()[..n].copy_from_slice(values);
    Ok(v)
}

/// Checks that the padding `tail` of a state is zero.
fn check_padding(input: &'static str, tail: &[f64]) -> Result<()> {
    match tail.iter().find(|v| **v != 0.0) {
        Some(&value) => Err(Error::OutOfRange { input, why: "entries past the size must be 0", value }),
        None => Ok(()),
    }
}

fn check_dim(dim: usize) -> Result<()> {
    check_size("tracked error size", dim, MAX_TRACKED)
}

fn check_rate_padding(state: &RateEstimatorState<MAX_TRACKED>, dim: usize) -> Result<()> {
    if let Some(prev) = &state.previous {
        check_padding("previous error e_{k−1}", &prev.as_slice()[dim..])?;
    }
    check_padding("rate estimate ∂ê/∂t", &state.rate.as_slice()[dim..])?;
    check_padding("pseudo-position p", &state.pseudo_position.as_slice()[dim..])
}

// ---------------------------------------------------------------------------------------------------------

/// The state of a [`DynIntegrator`]: its size and vs-core's padded state.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DynIntegratorState {
    /// The size of the error.
    pub dim: usize,
    /// The state (entries past `dim` are 0).
    pub integrator: IntegratorState<MAX_TRACKED>,
}

/// The integrator `I_{k+1} = I_k + μ e_k` [6.101] of an error of size `dim`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynIntegrator {
    dim: usize,
    inner: vs_core::tracking::Integrator<MAX_TRACKED>,
}

impl DynIntegrator {
    /// An integrator of size `dim` with gain `μ ≥ 0` and `I_0 = 0`.
    pub fn new(dim: usize, mu: f64) -> Result<Self> {
        check_dim(dim)?;
        Ok(Self { dim, inner: vs_core::tracking::Integrator::new(mu)? })
    }

    /// The integrator of `config` in `state`, checked as vs-core does, with zero padding.
    pub fn from_parts(config: IntegratorConfig, state: DynIntegratorState) -> Result<Self> {
        check_dim(state.dim)?;
        check_padding("integrator value I", &state.integrator.value.as_slice()[state.dim..])?;
        Ok(Self { dim: state.dim, inner: vs_core::tracking::Integrator::from_parts(config, state.integrator)? })
    }

    /// The configuration.
    pub fn config(&self) -> IntegratorConfig {
        *self.inner.config()
    }

    /// The state.
    pub fn state(&self) -> DynIntegratorState {
        DynIntegratorState { dim: self.dim, integrator: *self.inner.state() }
    }

    /// The size of the error.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// `I_k`.
    pub fn value(&self) -> &[f64] {
        &self.inner.value().as_slice()[..self.dim]
    }

    /// `I_{k+1} = I_k + μ e_k` with the error `e` (`dim` entries); returns `I_{k+1}`.
    pub fn update(&mut self, e: &[f64]) -> Result<&[f64]> {
        let e = padded("e", e, self.dim)?;
        self.inner.update(&e)?;
        Ok(self.value())
    }

    /// `I = 0`.
    pub fn reset(&mut self) {
        self.inner.reset();
    }
}

// ---------------------------------------------------------------------------------------------------------

/// The state of a [`DynRateEstimator`]: its size and vs-core's padded state.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DynRateEstimatorState {
    /// The size of the error.
    pub dim: usize,
    /// The state (entries past `dim` are 0).
    pub estimator: RateEstimatorState<MAX_TRACKED>,
}

/// A matrix given as its entries in row-major order (e.g. a C-ordered array).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowMajor<'a> {
    /// The entries, row after row.
    pub data: &'a [f64],
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
}

/// The inputs of one [6.102] update: the error, the Jacobian (identity by default) and the velocity.
struct RateInput {
    e: Vector,
    jacobian: Jacobian,
    v: Vector,
}

impl RateInput {
    /// `e` (`dim`), `jacobian` (`dim × len(v_previous)`; `None`: the identity, then `v_previous` has `dim`
    /// entries) and `v_previous` (1 to [`MAX_TRACKED`] entries).
    fn read(dim: usize, e: &[f64], jacobian: Option<RowMajor<'_>>, v_previous: &[f64]) -> Result<Self> {
        let e = padded("e", e, dim)?;
        let c = v_previous.len();
        let jacobian = match jacobian {
            None => {
                if c != dim {
                    return Err(Error::SizeMismatch { input: "v_previous (J is the identity)", expected: dim, got: c });
                }
                let mut j = Jacobian::zeros();
                for i in 0..dim {
                    j[(i, i)] = 1.0;
                }
                j
            }
            Some(j) => {
                check_size("v_previous", c, MAX_TRACKED)?;
                if j.rows != dim {
                    return Err(Error::SizeMismatch { input: "J rows (the size of e)", expected: dim, got: j.rows });
                }
                if j.cols != c {
                    return Err(Error::SizeMismatch {
                        input: "J columns (the size of v_previous)",
                        expected: c,
                        got: j.cols,
                    });
                }
                if j.data.len() != dim * c {
                    return Err(Error::SizeMismatch { input: "J entries", expected: dim * c, got: j.data.len() });
                }
                Jacobian::from_fn(|r, k| if r < dim && k < c { j.data[r * c + k] } else { 0.0 })
            }
        };
        Ok(Self { e, jacobian, v: padded("v_previous", v_previous, c)? })
    }
}

/// The estimate [6.102] of `∂e/∂t` for an error of size `dim`, and its pseudo-position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynRateEstimator {
    dim: usize,
    inner: RateEstimator<MAX_TRACKED>,
}

impl DynRateEstimator {
    /// No measurement yet.
    pub fn new(dim: usize) -> Result<Self> {
        check_dim(dim)?;
        Ok(Self { dim, inner: RateEstimator::new() })
    }

    /// The estimator in `state`, checked as vs-core does, with zero padding.
    pub fn from_parts(config: RateEstimatorConfig, state: DynRateEstimatorState) -> Result<Self> {
        check_dim(state.dim)?;
        check_rate_padding(&state.estimator, state.dim)?;
        Ok(Self { dim: state.dim, inner: RateEstimator::from_parts(config, state.estimator)? })
    }

    /// The configuration (empty).
    pub fn config(&self) -> RateEstimatorConfig {
        self.inner.config()
    }

    /// The state.
    pub fn state(&self) -> DynRateEstimatorState {
        DynRateEstimatorState { dim: self.dim, estimator: *self.inner.state() }
    }

    /// The size of the error.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// [6.102] from `e` (`dim`), the Jacobian `jacobian` of `e` (`dim × len(v_previous)`; `None`: the
    /// identity) and the velocity `v_previous` measured since the previous call, `dt` apart. Returns
    /// `∂ê/∂t` (0 at the first call).
    pub fn update(&mut self, e: &[f64], jacobian: Option<RowMajor<'_>>, v_previous: &[f64], dt: f64) -> Result<&[f64]> {
        let input = RateInput::read(self.dim, e, jacobian, v_previous)?;
        self.inner.update(&input.e, &input.jacobian, &input.v, dt)?;
        Ok(self.rate())
    }

    /// The last estimate of `∂e/∂t`.
    pub fn rate(&self) -> &[f64] {
        &self.inner.rate().as_slice()[..self.dim]
    }

    /// The pseudo-position `p_k`.
    pub fn pseudo_position(&self) -> &[f64] {
        &self.inner.pseudo_position().as_slice()[..self.dim]
    }

    /// Forgets the past measurements.
    pub fn reset(&mut self) {
        self.inner.reset();
    }
}

// ---------------------------------------------------------------------------------------------------------

/// The motion model of a Kalman filter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum KalmanModel {
    /// State `(p, ṗ)` per component (vs-core's `ConstantVelocity`).
    ConstantVelocity,
    /// State `(p, ṗ, p̈)` per component (vs-core's `ConstantAcceleration`).
    ConstantAcceleration,
}

impl KalmanModel {
    /// The accepted names, in the order of [`KalmanModel::name`].
    pub const NAMES: &'static str = "\"velocity\", \"acceleration\"";

    /// `"velocity"` or `"acceleration"`.
    pub fn name(&self) -> &'static str {
        match self {
            KalmanModel::ConstantVelocity => "velocity",
            KalmanModel::ConstantAcceleration => "acceleration",
        }
    }
}

impl core::str::FromStr for KalmanModel {
    type Err = vs_core::Error;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "velocity" => Ok(KalmanModel::ConstantVelocity),
            "acceleration" => Ok(KalmanModel::ConstantAcceleration),
            _ => Err(vs_core::Error::UnknownName { input: "Kalman model", accepted: Self::NAMES }),
        }
    }
}

/// The configuration of a [`DynKalmanFilter`] or a [`DynTracker`]: the model and vs-core's configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DynKalmanConfig {
    /// The motion model.
    pub model: KalmanModel,
    /// The noises and the initial variance.
    pub filter: KalmanConfig,
}

/// vs-core's padded Kalman state of either model.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum DynKalmanStateOf {
    /// Constant velocity.
    ConstantVelocity(KalmanState<MAX_TRACKED, 2>),
    /// Constant acceleration.
    ConstantAcceleration(KalmanState<MAX_TRACKED, 3>),
}

/// The state of a [`DynKalmanFilter`]: its size and vs-core's padded state.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DynKalmanState {
    /// The size of the measurements.
    pub dim: usize,
    /// The state (columns past `dim` are 0), of the configured model.
    pub filter: DynKalmanStateOf,
}

/// vs-core's filter of either model.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Filter {
    Velocity(KalmanFilter<MAX_TRACKED, 2>),
    Acceleration(KalmanFilter<MAX_TRACKED, 3>),
}

/// Runs `$body` with `$k` the vs-core filter (or tracker) of either model.
macro_rules! either {
    ($e:expr, $ty:ident, |$k:ident| $body:expr) => {
        match $e {
            $ty::Velocity($k) => $body,
            $ty::Acceleration($k) => $body,
        }
    };
}

/// Checks a padded Kalman state against the model and the size; the columns past `dim` must be 0.
fn filter_from_parts(config: &DynKalmanConfig, dim: usize, state: &DynKalmanStateOf) -> Result<Filter> {
    check_dim(dim)?;
    match (config.model, state) {
        (KalmanModel::ConstantVelocity, DynKalmanStateOf::ConstantVelocity(s)) => {
            check_padding("Kalman state", &s.x.as_slice()[2 * dim..])?;
            Ok(Filter::Velocity(KalmanFilter::from_parts(config.filter, *s)?))
        }
        (KalmanModel::ConstantAcceleration, DynKalmanStateOf::ConstantAcceleration(s)) => {
            check_padding("Kalman state", &s.x.as_slice()[3 * dim..])?;
            Ok(Filter::Acceleration(KalmanFilter::from_parts(config.filter, *s)?))
        }
        (_, state) => Err(Error::SizeMismatch {
            input: "Kalman state order (2: constant velocity, 3: constant acceleration) of the configured model",
            expected: if config.model == KalmanModel::ConstantVelocity { 2 } else { 3 },
            got: if matches!(state, DynKalmanStateOf::ConstantVelocity(_)) { 2 } else { 3 },
        }),
    }
}

impl Filter {
    fn new(config: &DynKalmanConfig) -> Result<Self> {
        let state = match config.model {
            KalmanModel::ConstantVelocity => DynKalmanStateOf::ConstantVelocity(KalmanState::new()),
            KalmanModel::ConstantAcceleration => DynKalmanStateOf::ConstantAcceleration(KalmanState::new()),
        };
        filter_from_parts(config, 1, &state)
    }

    fn state(&self) -> DynKalmanStateOf {
        match self {
            Filter::Velocity(k) => DynKalmanStateOf::ConstantVelocity(*k.state()),
            Filter::Acceleration(k) => DynKalmanStateOf::ConstantAcceleration(*k.state()),
        }
    }

    fn config(&self) -> DynKalmanConfig {
        match self {
            Filter::Velocity(k) => DynKalmanConfig { model: KalmanModel::ConstantVelocity, filter: *k.config() },
            Filter::Acceleration(k) => {
                DynKalmanConfig { model: KalmanModel::ConstantAcceleration, filter: *k.config() }
            }
        }
    }

    /// The covariance, row-major `S × S`.
    fn covariance(&self) -> Vec<f64> {
        either!(self, Filter, |k| {
            let p = k.covariance();
            (0..p.nrows()).flat_map(|i| (0..p.ncols()).map(move |j| p[(i, j)])).collect()
        })
    }
}

/// The first `n` entries of a padded vector.
fn first(v: &Vector, n: usize) -> Vec<f64> {
    v.as_slice()[..n].to_vec()
}

/// A Kalman filter of `dim` independent components with a constant-velocity or constant-acceleration model
/// (vs-core's `KalmanFilter`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynKalmanFilter {
    dim: usize,
    filter: Filter,
    /// The last estimate of `ṗ`, padded (what [`DynKalmanFilter::update`] returns a slice of).
    rate: Vector,
}

impl DynKalmanFilter {
    /// A filter of `dim` components configured by `config` (checked as vs-core does).
    pub fn new(dim: usize, config: DynKalmanConfig) -> Result<Self> {
        check_dim(dim)?;
        Ok(Self { dim, filter: Filter::new(&config)?, rate: Vector::zeros() })
    }

    /// The filter of `config` in `state`, checked as vs-core does, the state of the configured model with
    /// zero padding.
    pub fn from_parts(config: DynKalmanConfig, state: DynKalmanState) -> Result<Self> {
        let filter = filter_from_parts(&config, state.dim, &state.filter)?;
        let rate = either!(&filter, Filter, |k| k.rate());
        Ok(Self { dim: state.dim, filter, rate })
    }

    /// The configuration.
    pub fn config(&self) -> DynKalmanConfig {
        self.filter.config()
    }

    /// The state.
    pub fn state(&self) -> DynKalmanState {
        DynKalmanState { dim: self.dim, filter: self.filter.state() }
    }

    /// The size of the measurements.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Predicts over `dt` and corrects with the measurement `z` (`dim`) of `p`; returns the estimate of `ṗ`.
    /// The first call only initialises `p = z`.
    pub fn update(&mut self, z: &[f64], dt: f64) -> Result<&[f64]> {
        let z = padded("z", z, self.dim)?;
        self.rate = either!(&mut self.filter, Filter, |k| k.update(&z, dt)?);
        Ok(&self.rate.as_slice()[..self.dim])
    }

    /// The filtered `p`.
    pub fn position(&self) -> Vec<f64> {
        first(&either!(&self.filter, Filter, |k| k.position()), self.dim)
    }

    /// The filtered `ṗ`.
    pub fn rate(&self) -> &[f64] {
        &self.rate.as_slice()[..self.dim]
    }

    /// The filtered `p̈` (zero for the constant-velocity model).
    pub fn acceleration(&self) -> Vec<f64> {
        first(&either!(&self.filter, Filter, |k| k.acceleration()), self.dim)
    }

    /// The covariance shared by all components, row-major `2 × 2` or `3 × 3` ([`DynKalmanFilter::order`]).
    pub fn covariance(&self) -> Vec<f64> {
        self.filter.covariance()
    }

    /// The number of derivatives per component: 2 (constant velocity) or 3 (constant acceleration).
    pub fn order(&self) -> usize {
        either!(&self.filter, Filter, |k| k.covariance().nrows())
    }

    /// Forgets the state (the next measurement initialises it).
    pub fn reset(&mut self) {
        either!(&mut self.filter, Filter, |k| k.reset());
        self.rate = Vector::zeros();
    }
}

// ---------------------------------------------------------------------------------------------------------

/// vs-core's padded tracker state of either model.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DynTrackerState {
    /// The size of the error.
    pub dim: usize,
    /// The raw estimate's state (entries past `dim` are 0).
    pub raw: RateEstimatorState<MAX_TRACKED>,
    /// The filter's state, of the configured model (columns past `dim` are 0).
    pub filter: DynKalmanStateOf,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Chained {
    Velocity(Tracker<MAX_TRACKED, 2>),
    Acceleration(Tracker<MAX_TRACKED, 3>),
}

/// [6.102] smoothed by a Kalman filter, for an error of size `dim` (vs-core's `Tracker`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynTracker {
    dim: usize,
    chain: Chained,
    /// The last filtered rate, padded.
    rate: Vector,
}

impl DynTracker {
    /// A tracker of size `dim` whose filter is configured by `config`.
    pub fn new(dim: usize, config: DynKalmanConfig) -> Result<Self> {
        check_dim(dim)?;
        let chain = match Filter::new(&config)? {
            Filter::Velocity(k) => Chained::Velocity(Tracker::new(k)),
            Filter::Acceleration(k) => Chained::Acceleration(Tracker::new(k)),
        };
        Ok(Self { dim, chain, rate: Vector::zeros() })
    }

    /// The tracker of `config` in `state`, checked as vs-core does, with zero padding.
    pub fn from_parts(config: DynKalmanConfig, state: DynTrackerState) -> Result<Self> {
        check_dim(state.dim)?;
        check_rate_padding(&state.raw, state.dim)?;
        let core = TrackerConfig { filter: config.filter };
        let chain = match filter_from_parts(&config, state.dim, &state.filter)? {
            Filter::Velocity(k) => {
                Chained::Velocity(Tracker::from_parts(core, TrackerState { raw: state.raw, filter: *k.state() })?)
            }
            Filter::Acceleration(k) => {
                Chained::Acceleration(Tracker::from_parts(core, TrackerState { raw: state.raw, filter: *k.state() })?)
            }
        };
        let rate = either!(&chain, Chained, |t| t.filter().rate());
        Ok(Self { dim: state.dim, chain, rate })
    }

    /// The configuration (its filter's).
    pub fn config(&self) -> DynKalmanConfig {
        match &self.chain {
            Chained::Velocity(t) => Filter::Velocity(*t.filter()).config(),
            Chained::Acceleration(t) => Filter::Acceleration(*t.filter()).config(),
        }
    }

    /// The state.
    pub fn state(&self) -> DynTrackerState {
        let (raw, filter) = match &self.chain {
            Chained::Velocity(t) => (*t.raw().state(), DynKalmanStateOf::ConstantVelocity(*t.filter().state())),
            Chained::Acceleration(t) => (*t.raw().state(), DynKalmanStateOf::ConstantAcceleration(*t.filter().state())),
        };
        DynTrackerState { dim: self.dim, raw, filter }
    }

    /// The size of the error.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// One measurement (see [`DynRateEstimator::update`]); returns the filtered `∂ê/∂t` (0 at the first call).
    pub fn update(&mut self, e: &[f64], jacobian: Option<RowMajor<'_>>, v_previous: &[f64], dt: f64) -> Result<&[f64]> {
        let input = RateInput::read(self.dim, e, jacobian, v_previous)?;
        self.rate = either!(&mut self.chain, Chained, |t| t.update(&input.e, &input.jacobian, &input.v, dt)?);
        Ok(&self.rate.as_slice()[..self.dim])
    }

    /// The filtered `∂ê/∂t`.
    pub fn rate(&self) -> &[f64] {
        &self.rate.as_slice()[..self.dim]
    }

    /// The raw estimate [6.102] of the last update.
    pub fn raw_rate(&self) -> &[f64] {
        either!(&self.chain, Chained, |t| &t.raw().rate().as_slice()[..self.dim])
    }

    /// The raw pseudo-position, the filter's measurement.
    pub fn pseudo_position(&self) -> &[f64] {
        either!(&self.chain, Chained, |t| &t.raw().pseudo_position().as_slice()[..self.dim])
    }

    /// The filtered pseudo-position.
    pub fn position(&self) -> Vec<f64> {
        first(&either!(&self.chain, Chained, |t| t.filter().position()), self.dim)
    }

    /// The filter's covariance, row-major `2 × 2` or `3 × 3` ([`DynTracker::order`]).
    pub fn covariance(&self) -> Vec<f64> {
        match &self.chain {
            Chained::Velocity(t) => Filter::Velocity(*t.filter()).covariance(),
            Chained::Acceleration(t) => Filter::Acceleration(*t.filter()).covariance(),
        }
    }

    /// The number of derivatives per component of the filter: 2 or 3.
    pub fn order(&self) -> usize {
        either!(&self.chain, Chained, |t| t.filter().covariance().nrows())
    }

    /// Forgets everything.
    pub fn reset(&mut self) {
        either!(&mut self.chain, Chained, |t| t.reset());
        self.rate = Vector::zeros();
    }
}
