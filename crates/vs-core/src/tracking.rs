//! Target tracking: the term `∂ê/∂t` of the law `v = −λ e − ∂ê/∂t` [6.64], [6.97] when the target moves.
//!
//! * [`Integrator`]: `I_{k+1} = I_k + μ e_k` [6.101], used in place of `∂ê/∂t`: with a target moving at a
//!   constant velocity it cancels the steady-state error of the plain law (`e → −(∂e/∂t)/λ`).
//! * [`RateEstimator`]: `∂ê/∂t_k = (e_k − e_{k−1})/Δt − Ĵ v_{k−1}` [6.102] from the measured camera velocity
//!   `v_{k−1}` applied between the two measurements (`Ĵ = L̂_s` in feature space, `I` for the task
//!   function `e = L̂⁺(s − s*)` of the pseudo-inverse law). It also integrates the "pseudo-position"
//!   `p_k = p_{k−1} + Δt ∂ê/∂t_k` (`p_0 = e_0`): the part of `e` the target's own motion produced.
//! * [`KalmanFilter`]: the raw estimate differentiates noisy measurements; a Kalman filter on the pseudo-position
//!   with a constant-velocity ([`ConstantVelocity`], state `(p, ṗ)`) or constant-acceleration
//!   ([`ConstantAcceleration`], state `(p, ṗ, p̈)`) model of each component smooths it: `ṗ` is the
//!   estimate of `∂e/∂t`. [`Tracker`] chains the two.
//!
//! All fixed-size, allocation-free; each component of the `M`-vector is filtered independently with the same
//! model, so one `S × S` covariance serves all components.
//!
//! Each type is a configuration (`…Config`, fixed at construction) and a state (`…State`, what the updates
//! change), both public: `config()` and `state()` read them, `from_parts(config, state)` rebuilds the
//! filter after checking both as the constructors and updates do, so a saved filter continues bit for bit.
//!
//! ```
//! use vs_core::tracking::{ConstantVelocity, RateEstimator};
//! use nalgebra::{SMatrix, SVector};
//! // A 1-D error drifting at 0.3/s while the camera does not move.
//! let (mut raw, mut kf) = (RateEstimator::<1>::new(), ConstantVelocity::<1>::new(1e-4, 1e-6)?);
//! let (j, v, dt) = (SMatrix::<f64, 1, 1>::zeros(), SVector::<f64, 1>::zeros(), 0.04);
//! let mut rate = 0.0;
//! for k in 0..50 {
//!     let e = SVector::<f64, 1>::new(1.0 + 0.3 * dt * k as f64);
//!     let d = raw.update(&e, &j, &v, dt)?;
//!     rate = kf.update(raw.pseudo_position(), dt)?[0];
//!     if k > 0 { assert!((d[0] - 0.3).abs() < 1e-12); }
//! }
//! assert!((rate - 0.3).abs() < 1e-6);
//! # Ok::<(), vs_core::Error>(())
//! ```

use crate::error::{Error, Result, check_covariance, check_finite};
use nalgebra::{SMatrix, SVector};

/// Checks a time step: finite and `> 0`.
fn check_dt(dt: f64) -> Result<()> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(Error::OutOfRange { input: "time step Δt", why: "must be finite and > 0", value: dt })
    }
}

/// Checks that `values` are all zero (the state of a filter that has not been initialised).
fn check_zero(input: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().find(|v| **v != 0.0) {
        Some(&value) => Err(Error::OutOfRange { input, why: "must be 0 before the first measurement", value }),
        None => Ok(()),
    }
}

/// The configuration of an [`Integrator`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct IntegratorConfig {
    /// The gain `μ ≥ 0` (per iteration).
    pub mu: f64,
}

/// The state of an [`Integrator`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct IntegratorState<const M: usize> {
    /// `I_k`.
    pub value: SVector<f64, M>,
}

/// The integrator `I_{k+1} = I_k + μ e_k` [6.101] of an `M`-vector (the task function, or `s − s*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integrator<const M: usize> {
    config: IntegratorConfig,
    state: IntegratorState<M>,
}

impl<const M: usize> Integrator<M> {
    /// An integrator with gain `μ ≥ 0` (per iteration) and `I_0 = 0`.
    pub fn new(mu: f64) -> Result<Self> {
        Self::from_parts(IntegratorConfig { mu }, IntegratorState { value: SVector::zeros() })
    }

    /// The integrator of `config` in `state`, both checked (`μ` finite and `≥ 0`, `I` finite).
    pub fn from_parts(config: IntegratorConfig, state: IntegratorState<M>) -> Result<Self> {
        let mu = config.mu;
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(Error::OutOfRange { input: "integrator gain μ", why: "must be finite and ≥ 0", value: mu });
        }
        check_finite("integrator value I", state.value.as_slice())?;
        Ok(Self { config, state })
    }

    /// The configuration.
    #[inline]
    pub fn config(&self) -> &IntegratorConfig {
        &self.config
    }

    /// The state.
    #[inline]
    pub fn state(&self) -> &IntegratorState<M> {
        &self.state
    }

    /// `I_k`, the term to use in place of `∂ê/∂t` at iteration `k`.
    #[inline]
    pub fn value(&self) -> &SVector<f64, M> {
        &self.state.value
    }

    /// `I_{k+1} = I_k + μ e_k` [6.101]: call it with the error of iteration `k` once `v_k` is computed. An
    /// overflow leaves the state unchanged.
    pub fn update(&mut self, e: &SVector<f64, M>) -> Result<&SVector<f64, M>> {
        check_finite("integrated error e_k", e.as_slice())?;
        let value = self.state.value + e * self.config.mu;
        check_finite("integrator value I", value.as_slice())?;
        self.state.value = value;
        Ok(&self.state.value)
    }

    /// `I = 0`.
    pub fn reset(&mut self) {
        self.state.value = SVector::zeros();
    }
}

/// The configuration of a [`RateEstimator`]: it has no parameter.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RateEstimatorConfig {}

/// The state of a [`RateEstimator`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RateEstimatorState<const M: usize> {
    /// The previous error `e_{k−1}` (`None` before the first measurement; then `rate` and
    /// `pseudo_position` are 0).
    pub previous: Option<SVector<f64, M>>,
    /// The last estimate of `∂e/∂t`.
    pub rate: SVector<f64, M>,
    /// The pseudo-position `p_k`.
    pub pseudo_position: SVector<f64, M>,
}

impl<const M: usize> RateEstimatorState<M> {
    /// No measurement yet.
    pub fn new() -> Self {
        Self { previous: None, rate: SVector::zeros(), pseudo_position: SVector::zeros() }
    }
}

impl<const M: usize> Default for RateEstimatorState<M> {
    fn default() -> Self {
        Self::new()
    }
}

/// The estimate `∂ê/∂t_k = (e_k − e_{k−1})/Δt − Ĵ v_{k−1}` [6.102] of the part of `ė` the target's motion
/// produces, and its integral, the pseudo-position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateEstimator<const M: usize> {
    state: RateEstimatorState<M>,
}

impl<const M: usize> Default for RateEstimator<M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const M: usize> RateEstimator<M> {
    /// No measurement yet.
    pub fn new() -> Self {
        Self { state: RateEstimatorState::new() }
    }

    /// The estimator in `state`, checked: finite, and `rate = pseudo_position = 0` without a previous error.
    pub fn from_parts(_config: RateEstimatorConfig, state: RateEstimatorState<M>) -> Result<Self> {
        check_finite("rate estimate ∂ê/∂t", state.rate.as_slice())?;
        check_finite("pseudo-position p", state.pseudo_position.as_slice())?;
        match &state.previous {
            Some(prev) => check_finite("previous error e_{k−1}", prev.as_slice())?,
            None => {
                check_zero("rate estimate ∂ê/∂t", state.rate.as_slice())?;
                check_zero("pseudo-position p", state.pseudo_position.as_slice())?;
            }
        }
        Ok(Self { state })
    }

    /// The configuration (empty).
    #[inline]
    pub fn config(&self) -> RateEstimatorConfig {
        RateEstimatorConfig {}
    }

    /// The state.
    #[inline]
    pub fn state(&self) -> &RateEstimatorState<M> {
        &self.state
    }

    /// [6.102] from the error `e_k`, the Jacobian `Ĵ` of `e` (`M × C`: `L̂_s` for `e = s − s*`, the identity
    /// for the task function of the pseudo-inverse law, `L̂ M` in joint space) and the velocity `v_{k−1}`
    /// (C components) measured between `e_{k−1}` and `e_k`, `Δt` apart. Returns 0 at the first call. An
    /// overflow leaves the state unchanged.
    pub fn update<const C: usize>(
        &mut self,
        e: &SVector<f64, M>,
        jacobian: &SMatrix<f64, M, C>,
        v_previous: &SVector<f64, C>,
        dt: f64,
    ) -> Result<SVector<f64, M>> {
        check_finite("error e_k", e.as_slice())?;
        check_finite("Jacobian Ĵ of e (J)", jacobian.as_slice())?;
        check_finite("measured velocity v_{k−1}", v_previous.as_slice())?;
        check_dt(dt)?;
        let (rate, pseudo_position) = match self.state.previous {
            None => (SVector::zeros(), *e),
            Some(prev) => {
                let rate = (e - prev) / dt - jacobian * v_previous;
                (rate, self.state.pseudo_position + rate * dt)
            }
        };
        check_finite("rate estimate ∂ê/∂t", rate.as_slice())?;
        check_finite("pseudo-position p", pseudo_position.as_slice())?;
        self.state = RateEstimatorState { previous: Some(*e), rate, pseudo_position };
        Ok(rate)
    }

    /// The last estimate of `∂e/∂t`.
    #[inline]
    pub fn rate(&self) -> &SVector<f64, M> {
        &self.state.rate
    }

    /// `p_k = e_0 + Σ Δt ∂ê/∂t`: the error the target's motion alone would have produced.
    #[inline]
    pub fn pseudo_position(&self) -> &SVector<f64, M> {
        &self.state.pseudo_position
    }

    /// Forgets the past measurements.
    pub fn reset(&mut self) {
        *self = Self::new();
    }
}

/// The configuration of a [`KalmanFilter`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct KalmanConfig {
    /// The spectral density `q ≥ 0` of the white noise on the highest derivative.
    pub process_noise: f64,
    /// The measurement variance `r > 0`.
    pub measurement_noise: f64,
    /// The initial variance `> 0` of the derivatives.
    pub initial_variance: f64,
}

/// The state of a [`KalmanFilter`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct KalmanState<const M: usize, const S: usize> {
    /// Column `i`: `(p, ṗ, …)` of component `i`.
    pub x: SMatrix<f64, S, M>,
    /// The covariance shared by all components (symmetric, positive semi-definite).
    pub p: SMatrix<f64, S, S>,
    /// Whether the first measurement was received (before it, `x` and `p` are 0).
    pub initialized: bool,
}

impl<const M: usize, const S: usize> KalmanState<M, S> {
    /// Before the first measurement.
    pub fn new() -> Self {
        Self { x: SMatrix::zeros(), p: SMatrix::zeros(), initialized: false }
    }
}

impl<const M: usize, const S: usize> Default for KalmanState<M, S> {
    fn default() -> Self {
        Self::new()
    }
}

/// A Kalman filter of `M` independent components, each with the state `(p, ṗ, …)` of `S` derivatives
/// (`S = 2`: constant velocity, `S = 3`: constant acceleration) driven by a white noise on the highest one
/// of spectral density `q`, and measured as `z = p + noise` of variance `r`.
///
/// Transition `F_ij = Δt^{j−i}/(j−i)!`, process noise `Q_ij = q Δt^{2S−1−i−j} / ((2S−1−i−j)(S−1−i)!(S−1−j)!)`
/// (the discretised continuous white-noise model), update in Joseph form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KalmanFilter<const M: usize, const S: usize> {
    config: KalmanConfig,
    state: KalmanState<M, S>,
}

/// Default process-noise density `q` of a Kalman filter (the Python default).
pub const DEFAULT_PROCESS_NOISE: f64 = 1e-4;
/// Default measurement variance `r` of a Kalman filter (the Python default).
pub const DEFAULT_MEASUREMENT_NOISE: f64 = 1e-6;
/// Default initial variance of the derivatives of a Kalman filter.
pub const DEFAULT_INITIAL_VARIANCE: f64 = 1.0;

/// A constant-velocity Kalman filter: the state of each component is `(p, ṗ)`.
pub type ConstantVelocity<const M: usize> = KalmanFilter<M, 2>;
/// A constant-acceleration Kalman filter: the state of each component is `(p, ṗ, p̈)`.
pub type ConstantAcceleration<const M: usize> = KalmanFilter<M, 3>;

impl<const M: usize, const S: usize> KalmanFilter<M, S> {
    /// A filter with process-noise density `q ≥ 0` and measurement variance `r > 0`; the derivatives
    /// start at 0 with variance 1 (see [`KalmanFilter::with_initial_variance`]). `S` must be 2 or 3.
    pub fn new(process_noise: f64, measurement_noise: f64) -> Result<Self> {
        let config = KalmanConfig { process_noise, measurement_noise, initial_variance: DEFAULT_INITIAL_VARIANCE };
        Self::from_parts(config, KalmanState::new())
    }

    /// Sets the initial variance `> 0` of the derivatives (the first measurement gives `p`).
    pub fn with_initial_variance(mut self, variance: f64) -> Result<Self> {
        self.config.initial_variance = variance;
        Self::check_config(&self.config)?;
        Ok(self)
    }

    fn check_config(config: &KalmanConfig) -> Result<()> {
        if S != 2 && S != 3 {
            return Err(Error::SizeMismatch {
                input: "Kalman state order S (2: constant velocity, 3: constant acceleration)",
                expected: 2,
                got: S,
            });
        }
        let KalmanConfig { process_noise: q, measurement_noise: r, initial_variance: var } = *config;
        if !(q.is_finite() && q >= 0.0) {
            return Err(Error::OutOfRange {
                input: "Kalman process noise q", why: "must be finite and ≥ 0", value: q
            });
        }
        if !(r.is_finite() && r > 0.0) {
            return Err(Error::OutOfRange {
                input: "Kalman measurement variance r",
                why: "must be finite and > 0",
                value: r,
            });
        }
        if !(var.is_finite() && var > 0.0) {
            return Err(Error::OutOfRange {
                input: "Kalman initial variance",
                why: "must be finite and > 0",
                value: var,
            });
        }
        Ok(())
    }

    /// The filter of `config` in `state`, both checked: the configuration as [`KalmanFilter::new`] and
    /// [`KalmanFilter::with_initial_variance`] do, the state finite with a symmetric positive semi-definite
    /// covariance, and all zero before the first measurement.
    pub fn from_parts(config: KalmanConfig, state: KalmanState<M, S>) -> Result<Self> {
        Self::check_config(&config)?;
        check_finite("Kalman state", state.x.as_slice())?;
        check_covariance("Kalman covariance", &state.p)?;
        if !state.initialized {
            check_zero("Kalman state", state.x.as_slice())?;
            check_zero("Kalman covariance", state.p.as_slice())?;
        }
        Ok(Self { config, state })
    }

    /// The configuration.
    #[inline]
    pub fn config(&self) -> &KalmanConfig {
        &self.config
    }

    /// The state.
    #[inline]
    pub fn state(&self) -> &KalmanState<M, S> {
        &self.state
    }

    /// Predicts over `Δt` and corrects with the measurement `z` of `p`; returns the estimate of `ṗ`. The
    /// first call only initialises `p = z`.
    pub fn update(&mut self, z: &SVector<f64, M>, dt: f64) -> Result<SVector<f64, M>> {
        check_finite("Kalman measurement z", z.as_slice())?;
        check_dt(dt)?;
        let r = self.config.measurement_noise;
        if !self.state.initialized {
            let mut x = SMatrix::<f64, S, M>::zeros();
            x.row_mut(0).copy_from(&z.transpose());
            let mut p = SMatrix::identity() * self.config.initial_variance;
            p[(0, 0)] = r;
            self.state = KalmanState { x, p, initialized: true };
            return Ok(self.rate());
        }
        let (f, q) = self.model(dt);
        // Predict.
        let x = f * self.state.x;
        let p = f * self.state.p * f.transpose() + q;
        // Correct (H = [1 0 …]).
        let s = p[(0, 0)] + r;
        let k: SVector<f64, S> = p.column(0) / s;
        let innovation = z.transpose() - x.row(0);
        let x = x + k * innovation;
        let mut ikh = SMatrix::<f64, S, S>::identity();
        for i in 0..S {
            ikh[(i, 0)] -= k[i];
        }
        let p = ikh * p * ikh.transpose() + k * k.transpose() * r;
        let p = (p + p.transpose()) * 0.5;
        check_finite("Kalman state", x.as_slice())?;
        check_finite("Kalman covariance", p.as_slice())?;
        self.state.x = x;
        self.state.p = p;
        Ok(self.rate())
    }

    /// `F` and `Q` for `Δt`.
    fn model(&self, dt: f64) -> (SMatrix<f64, S, S>, SMatrix<f64, S, S>) {
        const FACT: [f64; 6] = [1.0, 1.0, 2.0, 6.0, 24.0, 120.0];
        let mut f = SMatrix::<f64, S, S>::zeros();
        let mut q = SMatrix::<f64, S, S>::zeros();
        for i in 0..S {
            for j in 0..S {
                if j >= i {
                    f[(i, j)] = libm::pow(dt, (j - i) as f64) / FACT[j - i];
                }
                let n = 2 * S - 1 - i - j;
                q[(i, j)] = self.config.process_noise * libm::pow(dt, n as f64)
                    / (n as f64 * FACT[S - 1 - i] * FACT[S - 1 - j]);
            }
        }
        (f, q)
    }

    /// The filtered `p`.
    pub fn position(&self) -> SVector<f64, M> {
        self.state.x.row(0).transpose()
    }

    /// The filtered `ṗ` (the estimate of `∂e/∂t` when `p` is the pseudo-position).
    pub fn rate(&self) -> SVector<f64, M> {
        self.state.x.row(1).transpose()
    }

    /// The filtered `p̈` (zero for the constant-velocity model).
    pub fn acceleration(&self) -> SVector<f64, M> {
        if S > 2 { self.state.x.row(2).transpose() } else { SVector::zeros() }
    }

    /// The state covariance shared by all components.
    pub fn covariance(&self) -> &SMatrix<f64, S, S> {
        &self.state.p
    }

    /// Forgets the state (the next measurement initialises it).
    pub fn reset(&mut self) {
        self.state = KalmanState::new();
    }
}

/// The configuration of a [`Tracker`]: its filter's.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TrackerConfig {
    /// The Kalman filter's configuration.
    pub filter: KalmanConfig,
}

/// The state of a [`Tracker`]: the raw estimate's and the filter's (initialised together).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TrackerState<const M: usize, const S: usize> {
    /// The raw estimate [6.102].
    pub raw: RateEstimatorState<M>,
    /// The filter of its pseudo-position.
    pub filter: KalmanState<M, S>,
}

/// [6.102] smoothed by a Kalman filter: the raw estimate's pseudo-position is filtered and the filtered
/// rate is the estimate of `∂e/∂t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracker<const M: usize, const S: usize> {
    raw: RateEstimator<M>,
    filter: KalmanFilter<M, S>,
}

impl<const M: usize, const S: usize> Tracker<M, S> {
    /// A tracker with the given filter.
    pub fn new(filter: KalmanFilter<M, S>) -> Self {
        Self { raw: RateEstimator::new(), filter }
    }

    /// The tracker of `config` in `state`, each part checked as [`RateEstimator::from_parts`] and
    /// [`KalmanFilter::from_parts`] do, and the filter initialised exactly when the raw estimate has had a
    /// measurement.
    pub fn from_parts(config: TrackerConfig, state: TrackerState<M, S>) -> Result<Self> {
        let raw = RateEstimator::from_parts(RateEstimatorConfig {}, state.raw)?;
        let filter = KalmanFilter::from_parts(config.filter, state.filter)?;
        if state.raw.previous.is_some() != state.filter.initialized {
            return Err(Error::Degenerate {
                input: "tracker state",
                why: "the filter must be initialised exactly when the raw estimate has a previous error",
            });
        }
        Ok(Self { raw, filter })
    }

    /// The configuration.
    #[inline]
    pub fn config(&self) -> TrackerConfig {
        TrackerConfig { filter: self.filter.config }
    }

    /// The state.
    #[inline]
    pub fn state(&self) -> TrackerState<M, S> {
        TrackerState { raw: self.raw.state, filter: self.filter.state }
    }

    /// One measurement (see [`RateEstimator::update`]); returns the filtered `∂ê/∂t` (0 at the first call).
    /// A failure leaves the state unchanged.
    pub fn update<const C: usize>(
        &mut self,
        e: &SVector<f64, M>,
        jacobian: &SMatrix<f64, M, C>,
        v_previous: &SVector<f64, C>,
        dt: f64,
    ) -> Result<SVector<f64, M>> {
        let before = self.raw;
        self.raw.update(e, jacobian, v_previous, dt)?;
        self.filter.update(self.raw.pseudo_position(), dt).inspect_err(|_| self.raw = before)
    }

    /// The raw estimate [6.102] of the last update.
    pub fn raw(&self) -> &RateEstimator<M> {
        &self.raw
    }

    /// The filter.
    pub fn filter(&self) -> &KalmanFilter<M, S> {
        &self.filter
    }

    /// Forgets everything.
    pub fn reset(&mut self) {
        self.raw.reset();
        self.filter.reset();
    }
}
