//! Target tracking: the term `∂ê/∂t` of the law `v = −λ e − ∂ê/∂t` [6.64], [6.97] when the target moves.
//!
//! * [`Integrator`]: `I_{k+1} = I_k + μ e_k` [6.101], used in place of `∂ê/∂t`: with a target moving at a
//!   constant velocity it cancels the steady-state error of the plain law (`e → −(∂e/∂t)/λ`).
//! * [`RateEstimator`]: `∂ê/∂t_k = (e_k − e_{k−1})/Δt − Ĵ v_{k−1}` [6.102] from the measured camera velocity
//!   `v_{k−1}` applied between the two measurements (`Ĵ = L̂_s` in feature space, `I` for the task
//!   function `e = L̂⁺(s − s*)` of the pseudo-inverse law). It also integrates the "pseudo-position"
//!   `p_k = p_{k−1} + Δt ∂ê/∂t_k` (`p_0 = e_0`): the part of `e` the target's own motion produced.
//! * [`Kalman`]: the raw estimate differentiates noisy measurements; a Kalman filter on the pseudo-position
//!   with a constant-velocity ([`ConstantVelocity`], state `(p, ṗ)`) or constant-acceleration
//!   ([`ConstantAcceleration`], state `(p, ṗ, p̈)`) model of each component smooths it: `ṗ` is the
//!   estimate of `∂e/∂t`. [`Tracker`] chains the two.
//!
//! All fixed-size, allocation-free; each component of the `M`-vector is filtered independently with the same
//! model, so one `S × S` covariance serves all components.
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

use crate::error::{Error, Result, check_finite};
use nalgebra::{SMatrix, SVector};

/// Checks a time step: finite and `> 0`.
fn check_dt(dt: f64) -> Result<()> {
    if dt.is_finite() && dt > 0.0 {
        Ok(())
    } else {
        Err(Error::OutOfRange { input: "time step Δt", why: "must be finite and > 0", value: dt })
    }
}

/// The integrator `I_{k+1} = I_k + μ e_k` [6.101] of an `M`-vector (the task function, or `s − s*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integrator<const M: usize> {
    mu: f64,
    value: SVector<f64, M>,
}

impl<const M: usize> Integrator<M> {
    /// An integrator with gain `μ ≥ 0` (per iteration) and `I_0 = 0`.
    pub fn new(mu: f64) -> Result<Self> {
        if !(mu.is_finite() && mu >= 0.0) {
            return Err(Error::OutOfRange { input: "integrator gain μ", why: "must be finite and ≥ 0", value: mu });
        }
        Ok(Self { mu, value: SVector::zeros() })
    }

    /// `I_k`, the term to use in place of `∂ê/∂t` at iteration `k`.
    #[inline]
    pub fn value(&self) -> &SVector<f64, M> {
        &self.value
    }

    /// `I_{k+1} = I_k + μ e_k` [6.101]: call it with the error of iteration `k` once `v_k` is computed.
    pub fn update(&mut self, e: &SVector<f64, M>) -> Result<&SVector<f64, M>> {
        check_finite("integrated error e_k", e.as_slice())?;
        self.value += e * self.mu;
        Ok(&self.value)
    }

    /// `I = 0`.
    pub fn reset(&mut self) {
        self.value = SVector::zeros();
    }
}

/// The estimate `∂ê/∂t_k = (e_k − e_{k−1})/Δt − Ĵ v_{k−1}` [6.102] of the part of `ė` the target's motion
/// produces, and its integral, the pseudo-position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RateEstimator<const M: usize> {
    previous: Option<SVector<f64, M>>,
    rate: SVector<f64, M>,
    pseudo_position: SVector<f64, M>,
}

impl<const M: usize> Default for RateEstimator<M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const M: usize> RateEstimator<M> {
    /// No measurement yet.
    pub fn new() -> Self {
        Self { previous: None, rate: SVector::zeros(), pseudo_position: SVector::zeros() }
    }

    /// [6.102] from the error `e_k`, the Jacobian `Ĵ` of `e` (`M × C`: `L̂_s` for `e = s − s*`, the identity
    /// for the task function of the pseudo-inverse law, `L̂ M` in joint space) and the velocity `v_{k−1}`
    /// (C components) measured between `e_{k−1}` and `e_k`, `Δt` apart. Returns 0 at the first call.
    pub fn update<const C: usize>(
        &mut self,
        e: &SVector<f64, M>,
        jacobian: &SMatrix<f64, M, C>,
        v_previous: &SVector<f64, C>,
        dt: f64,
    ) -> Result<SVector<f64, M>> {
        check_finite("error e_k", e.as_slice())?;
        check_finite("Jacobian Ĵ of e", jacobian.as_slice())?;
        check_finite("measured velocity v_{k−1}", v_previous.as_slice())?;
        check_dt(dt)?;
        match self.previous {
            None => {
                self.rate = SVector::zeros();
                self.pseudo_position = *e;
            }
            Some(prev) => {
                self.rate = (e - prev) / dt - jacobian * v_previous;
                self.pseudo_position += self.rate * dt;
            }
        }
        self.previous = Some(*e);
        Ok(self.rate)
    }

    /// The last estimate of `∂e/∂t`.
    #[inline]
    pub fn rate(&self) -> &SVector<f64, M> {
        &self.rate
    }

    /// `p_k = e_0 + Σ Δt ∂ê/∂t`: the error the target's motion alone would have produced.
    #[inline]
    pub fn pseudo_position(&self) -> &SVector<f64, M> {
        &self.pseudo_position
    }

    /// Forgets the past measurements.
    pub fn reset(&mut self) {
        *self = Self::new();
    }
}

/// A Kalman filter of `M` independent components, each with the state `(p, ṗ, …)` of `S` derivatives
/// (`S = 2`: constant velocity, `S = 3`: constant acceleration) driven by a white noise on the highest one
/// of spectral density `q`, and measured as `z = p + noise` of variance `r`.
///
/// Transition `F_ij = Δt^{j−i}/(j−i)!`, process noise `Q_ij = q Δt^{2S−1−i−j} / ((2S−1−i−j)(S−1−i)!(S−1−j)!)`
/// (the discretised continuous white-noise model), update in Joseph form.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kalman<const M: usize, const S: usize> {
    x: SMatrix<f64, S, M>,
    p: SMatrix<f64, S, S>,
    q: f64,
    r: f64,
    initial_variance: f64,
    initialized: bool,
}

/// A constant-velocity Kalman filter: the state of each component is `(p, ṗ)`.
pub type ConstantVelocity<const M: usize> = Kalman<M, 2>;
/// A constant-acceleration Kalman filter: the state of each component is `(p, ṗ, p̈)`.
pub type ConstantAcceleration<const M: usize> = Kalman<M, 3>;

impl<const M: usize, const S: usize> Kalman<M, S> {
    /// A filter with process-noise density `q ≥ 0` and measurement variance `r > 0`; the derivatives
    /// start at 0 with variance 1 (see [`Kalman::with_initial_variance`]). `S` must be 2 or 3.
    pub fn new(process_noise: f64, measurement_noise: f64) -> Result<Self> {
        if S != 2 && S != 3 {
            return Err(Error::SizeMismatch {
                input: "Kalman state order S (2: constant velocity, 3: constant acceleration)",
                expected: 2,
                got: S,
            });
        }
        if !(process_noise.is_finite() && process_noise >= 0.0) {
            return Err(Error::OutOfRange {
                input: "Kalman process noise q",
                why: "must be finite and ≥ 0",
                value: process_noise,
            });
        }
        if !(measurement_noise.is_finite() && measurement_noise > 0.0) {
            return Err(Error::OutOfRange {
                input: "Kalman measurement variance r",
                why: "must be finite and > 0",
                value: measurement_noise,
            });
        }
        Ok(Self {
            x: SMatrix::zeros(),
            p: SMatrix::zeros(),
            q: process_noise,
            r: measurement_noise,
            initial_variance: 1.0,
            initialized: false,
        })
    }

    /// Sets the initial variance `> 0` of the derivatives (the first measurement gives `p`).
    pub fn with_initial_variance(mut self, variance: f64) -> Result<Self> {
        if !(variance.is_finite() && variance > 0.0) {
            return Err(Error::OutOfRange {
                input: "Kalman initial variance",
                why: "must be finite and > 0",
                value: variance,
            });
        }
        self.initial_variance = variance;
        Ok(self)
    }

    /// Predicts over `Δt` and corrects with the measurement `z` of `p`; returns the estimate of `ṗ`. The
    /// first call only initialises `p = z`.
    pub fn update(&mut self, z: &SVector<f64, M>, dt: f64) -> Result<SVector<f64, M>> {
        check_finite("Kalman measurement z", z.as_slice())?;
        check_dt(dt)?;
        if !self.initialized {
            self.x = SMatrix::zeros();
            self.x.row_mut(0).copy_from(&z.transpose());
            self.p = SMatrix::identity() * self.initial_variance;
            self.p[(0, 0)] = self.r;
            self.initialized = true;
            return Ok(self.rate());
        }
        let (f, q) = self.model(dt);
        // Predict.
        let x = f * self.x;
        let p = f * self.p * f.transpose() + q;
        // Correct (H = [1 0 …]).
        let s = p[(0, 0)] + self.r;
        let k: SVector<f64, S> = p.column(0) / s;
        let innovation = z.transpose() - x.row(0);
        let x = x + k * innovation;
        let mut ikh = SMatrix::<f64, S, S>::identity();
        for i in 0..S {
            ikh[(i, 0)] -= k[i];
        }
        let p = ikh * p * ikh.transpose() + k * k.transpose() * self.r;
        let p = (p + p.transpose()) * 0.5;
        check_finite("Kalman state", x.as_slice())?;
        check_finite("Kalman covariance", p.as_slice())?;
        self.x = x;
        self.p = p;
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
                q[(i, j)] = self.q * libm::pow(dt, n as f64) / (n as f64 * FACT[S - 1 - i] * FACT[S - 1 - j]);
            }
        }
        (f, q)
    }

    /// The filtered `p`.
    pub fn position(&self) -> SVector<f64, M> {
        self.x.row(0).transpose()
    }

    /// The filtered `ṗ` (the estimate of `∂e/∂t` when `p` is the pseudo-position).
    pub fn rate(&self) -> SVector<f64, M> {
        self.x.row(1).transpose()
    }

    /// The filtered `p̈` (zero for the constant-velocity model).
    pub fn acceleration(&self) -> SVector<f64, M> {
        if S > 2 { self.x.row(2).transpose() } else { SVector::zeros() }
    }

    /// The state covariance shared by all components.
    pub fn covariance(&self) -> &SMatrix<f64, S, S> {
        &self.p
    }

    /// Forgets the state (the next measurement initialises it).
    pub fn reset(&mut self) {
        self.initialized = false;
        self.x = SMatrix::zeros();
        self.p = SMatrix::zeros();
    }
}

/// [6.102] smoothed by a Kalman filter: the raw estimate's pseudo-position is filtered and the filtered
/// rate is the estimate of `∂e/∂t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracker<const M: usize, const S: usize> {
    raw: RateEstimator<M>,
    filter: Kalman<M, S>,
}

impl<const M: usize, const S: usize> Tracker<M, S> {
    /// A tracker with the given filter.
    pub fn new(filter: Kalman<M, S>) -> Self {
        Self { raw: RateEstimator::new(), filter }
    }

    /// One measurement (see [`RateEstimator::update`]); returns the filtered `∂ê/∂t` (0 at the first call).
    pub fn update<const C: usize>(
        &mut self,
        e: &SVector<f64, M>,
        jacobian: &SMatrix<f64, M, C>,
        v_previous: &SVector<f64, C>,
        dt: f64,
    ) -> Result<SVector<f64, M>> {
        self.raw.update(e, jacobian, v_previous, dt)?;
        self.filter.update(self.raw.pseudo_position(), dt)
    }

    /// The raw estimate [6.102] of the last update.
    pub fn raw(&self) -> &RateEstimator<M> {
        &self.raw
    }

    /// The filter.
    pub fn filter(&self) -> &Kalman<M, S> {
        &self.filter
    }

    /// Forgets everything.
    pub fn reset(&mut self) {
        self.raw.reset();
        self.filter.reset();
    }
}
