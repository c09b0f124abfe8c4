//! Interaction matrices from data (section 6.2.4.4): learnt offline by small motions, estimated online
//! during the servo, or the analytic `L_s` with its unknown parameters (the depths of points) estimated
//! from the measured camera and image motions.
//!
//! * [`learn_interaction`]: offline, one small motion per degree of freedom, `L e_j ≈ Δs/h` (forward or
//!   central differences). [`interaction_from_samples`]: any set of small motions, `L = ΔS ΔR⁺` by least
//!   squares (the SVD of [`crate::solve`]), with the rank of the motions.
//! * [`OnlineInteraction`]: `L̂` updated at each iteration from `Δs` and the camera displacement `Δr = v Δt`,
//!   either by Broyden's rule `L̂ ← L̂ + α (Δs − L̂Δr) Δrᵀ / (ΔrᵀΔr)` (Jägersand) or by exponentially
//!   weighted recursive least squares (Hosoda & Asada):
//!   `L̂ ← L̂ + (Δs − L̂Δr) Δrᵀ P / (ρ + ΔrᵀPΔr)`, `P ← (P − PΔrΔrᵀP / (ρ + ΔrᵀPΔr)) / ρ`.
//! * [`DepthEstimator`]: the depths of image points inside the analytic `L_x` [6.16] [CHA 96]. The point's
//!   motion is linear in `ρ = 1/Z`: `ẋ = ρ A(x) v + B(x) ω` with `A = [−1, 0, x; 0, −1, y]`, so each pair of
//!   images and the measured camera twist give the 2 equations `ρ a = b`, `a = A v`, `b = ẋ − B ω`, solved
//!   by least squares per point; the equations of the past iterations are kept (with a forgetting factor)
//!   and `ρ` is propagated between them with `ρ̇ = ρ² v_z + ρ (ω_x y − ω_y x)`. IBVS then runs without
//!   known depths.
//!
//! Both estimators are a public configuration and state (`config()`, `state()`), rebuilt by a checked
//! `from_parts(config, state)` that continues bit for bit.
//!
//! ```
//! use vs_core::estimation::{learn_interaction, Difference};
//! use vs_core::features::point::Point;
//! use vs_core::math::{Vec3, Vec6};
//! use vs_core::se3::exp_se3;
//! use nalgebra::SVector;
//! // One point at (0.1, −0.2, 0.8) in the camera frame: learn its 2 × 6 matrix by 12 small motions.
//! let p = Vec3::new(0.1, -0.2, 0.8);
//! let measure = |d: &Vec6| {
//!     let q = exp_se3(d, 1.0).inverse() * nalgebra::Point3::from(p);
//!     Ok(SVector::<f64, 2>::new(q.x / q.z, q.y / q.z))
//! };
//! let l = learn_interaction(measure, &Vec6::repeat(1e-4), Difference::Central)?;
//! let truth = Point::from_camera_point(&p)?.interaction();
//! assert!((l - truth).norm() < 1e-7 * truth.norm());
//! # Ok::<(), vs_core::Error>(())
//! ```

use crate::error::{Error, Result, check_covariance, check_depth, check_finite, check_tolerance};
use crate::features::point::Point;
use crate::math::{Interaction, Mat6, Vec2, Vec6};
use crate::solve::svd_of;
use nalgebra::{SMatrix, SVector};

/// How [`learn_interaction`] differentiates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Difference {
    /// `(s(h e_j) − s(0)) / h`: 7 measurements, error `O(h)`.
    Forward,
    /// `(s(h e_j) − s(−h e_j)) / 2h`: 12 measurements, error `O(h²)`.
    Central,
}

impl Difference {
    /// The accepted names, in the order of [`Difference::name`].
    pub const NAMES: &'static str = "\"central\", \"forward\"";

    /// `"central"` or `"forward"`.
    pub fn name(&self) -> &'static str {
        match self {
            Difference::Central => "central",
            Difference::Forward => "forward",
        }
    }
}

impl core::str::FromStr for Difference {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "central" => Ok(Difference::Central),
            "forward" => Ok(Difference::Forward),
            _ => Err(Error::UnknownName { input: "difference", accepted: Self::NAMES }),
        }
    }
}

/// Learns `L_s` offline by small motions along each degree of freedom (section 6.2.4.4).
///
/// `measure(δ)` must move the camera by the displacement `exp(δ)` from the reference pose (`δ` a twist
/// integrated over unit time, in the reference camera frame: `δ = h e_j`), measure `s` there and return it
/// (features with angles: return them unwrapped near the reference value). `steps` holds `h_j > 0` per degree
/// of freedom (metres for translations, radians for rotations). The measurements are returned as given; an
/// error from `measure` is passed on.
pub fn learn_interaction<const K: usize, F>(
    mut measure: F,
    steps: &Vec6,
    difference: Difference,
) -> Result<Interaction<K>>
where
    F: FnMut(&Vec6) -> Result<SVector<f64, K>>,
{
    check_finite("learning steps h", steps.as_slice())?;
    if let Some(&h) = steps.iter().find(|h| !(**h > 0.0)) {
        return Err(Error::OutOfRange { input: "learning step h", why: "must be > 0", value: h });
    }
    let mut l = Interaction::<K>::zeros();
    let reference = match difference {
        Difference::Forward => Some(checked(measure(&Vec6::zeros())?)?),
        Difference::Central => None,
    };
    for j in 0..6 {
        let mut d = Vec6::zeros();
        d[j] = steps[j];
        let plus = checked(measure(&d)?)?;
        let col = match reference {
            Some(s0) => (plus - s0) / steps[j],
            None => (plus - checked(measure(&(-d))?)?) / (2.0 * steps[j]),
        };
        l.set_column(j, &col);
    }
    Ok(l)
}

fn checked<const K: usize>(s: SVector<f64, K>) -> Result<SVector<f64, K>> {
    check_finite("measured features s", s.as_slice())?;
    Ok(s)
}

/// `L = ΔS ΔR⁺` from `M` small motions: column `i` of `dr` is a camera displacement `Δr_i = v_i Δt` (a twist
/// in the camera frame) and column `i` of `ds` the change `Δs_i` it produced. Least squares through the SVD of
/// `ΔRᵀ` with the relative rank tolerance `tolerance`; returns `L` and the rank of the motions (below 6, the
/// directions never excited get zero columns — the minimum-norm solution).
pub fn interaction_from_samples<const K: usize, const M: usize>(
    ds: &SMatrix<f64, K, M>,
    dr: &SMatrix<f64, 6, M>,
    tolerance: f64,
) -> Result<(Interaction<K>, usize)> {
    check_finite("feature changes ΔS (dS)", ds.as_slice())?;
    check_finite("camera displacements ΔR", dr.as_slice())?;
    check_tolerance("rank tolerance", tolerance)?;
    let drt: SMatrix<f64, M, 6> = dr.transpose();
    let s = svd_of(&drt);
    let rank = s.rank(tolerance);
    if rank == 0 {
        return Err(Error::Degenerate { input: "camera displacements ΔR", why: "all zero: nothing to learn from" });
    }
    let mut l = Interaction::<K>::zeros();
    for i in 0..K {
        let row: SVector<f64, M> = ds.row(i).transpose();
        let x = s.solve(&row, tolerance);
        l.set_row(i, &x.transpose());
    }
    Ok((l, rank))
}

/// Default initial covariance `p0` of the least-squares rule: `(ΔrᵀPΔr ≫ ρ)` for displacements `Δr = v Δt` of
/// a millimetre and more, so that the first updates trust the data rather than the initial matrix.
pub const DEFAULT_INITIAL_COVARIANCE: f64 = 1e10;

/// Default `‖Δr‖` at or under which [`OnlineInteraction::update`] skips an update (no information).
pub const DEFAULT_MIN_MOTION: f64 = 1e-9;

/// Default forgetting factor of [`DepthEstimator`].
pub const DEFAULT_DEPTH_FORGETTING: f64 = 0.95;

/// How [`OnlineInteraction`] updates `L̂`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum UpdateRule {
    /// Broyden's rule with step `α ∈ (0, 1]` (Jägersand): `L̂ ← L̂ + α (Δs − L̂Δr) Δrᵀ / (ΔrᵀΔr)`.
    Broyden {
        /// `α`.
        alpha: f64,
    },
    /// Exponentially weighted recursive least squares with forgetting factor `ρ ∈ (0, 1]` (Hosoda & Asada).
    RecursiveLeastSquares {
        /// `ρ`.
        forgetting: f64,
    },
}

impl UpdateRule {
    /// The accepted names, in the order of [`UpdateRule::name`].
    pub const NAMES: &'static str = "\"broyden\", \"rls\"";

    /// The rule named `name` with its parameter: `α` for `"broyden"`, `ρ` for `"rls"` (the other is unused).
    pub fn from_name(name: &str, alpha: f64, forgetting: f64) -> Result<Self> {
        match name {
            "broyden" => Ok(UpdateRule::Broyden { alpha }),
            "rls" => Ok(UpdateRule::RecursiveLeastSquares { forgetting }),
            _ => Err(Error::UnknownName { input: "update rule", accepted: Self::NAMES }),
        }
    }

    /// `"broyden"` or `"rls"`.
    pub fn name(&self) -> &'static str {
        match self {
            UpdateRule::Broyden { .. } => "broyden",
            UpdateRule::RecursiveLeastSquares { .. } => "rls",
        }
    }
}

/// The configuration of an [`OnlineInteraction`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct OnlineInteractionConfig<const K: usize> {
    /// The initial `L̂` (rows past `rows` are zero), to which [`OnlineInteraction::reset`] returns.
    pub initial: Interaction<K>,
    /// Number of rows in use, `1 ≤ rows ≤ K`.
    pub rows: usize,
    /// The update rule.
    pub rule: UpdateRule,
    /// `p0 > 0`: the least-squares covariance starts at `p0 I` and its trace is kept below `6 p0`.
    pub initial_covariance: f64,
    /// The smallest `‖Δr‖ ≥ 0` that triggers an update.
    pub min_motion: f64,
}

/// The state of an [`OnlineInteraction`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct OnlineInteractionState<const K: usize> {
    /// The estimate `L̂` (rows past `rows` are zero).
    pub l: Interaction<K>,
    /// The least-squares covariance `P` (stays `p0 I` under Broyden's rule).
    pub p: Mat6,
    /// Number of updates made.
    pub updates: u64,
    /// `‖Δs − L̂Δr‖` of the last call.
    pub residual: f64,
}

impl<const K: usize> OnlineInteractionState<K> {
    /// The state before any update: `L̂ = initial`, `P = p0 I`.
    pub fn initial(config: &OnlineInteractionConfig<K>) -> Self {
        Self { l: config.initial, p: Mat6::identity() * config.initial_covariance, updates: 0, residual: 0.0 }
    }
}

/// Checks that rows `rows..K` of `l` are zero.
fn check_unused_rows<const K: usize>(input: &'static str, l: &Interaction<K>, rows: usize) -> Result<()> {
    for i in rows..K {
        if let Some(&value) = l.row(i).iter().find(|v| **v != 0.0) {
            return Err(Error::OutOfRange { input, why: "rows past the rows in use must be 0", value });
        }
    }
    Ok(())
}

/// `L̂` estimated online from the measured `Δs` and camera displacements `Δr`. See the
/// [module documentation](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnlineInteraction<const K: usize> {
    config: OnlineInteractionConfig<K>,
    state: OnlineInteractionState<K>,
}

impl<const K: usize> OnlineInteraction<K> {
    /// Starts from `initial` (its first `rows` rows; e.g. a learnt matrix or `L_{s*}`) with `rule`. The
    /// covariance of the least-squares rule starts at [`DEFAULT_INITIAL_COVARIANCE`]` · I` and updates are
    /// skipped for `‖Δr‖ ≤` [`DEFAULT_MIN_MOTION`].
    pub fn new(initial: &Interaction<K>, rows: usize, rule: UpdateRule) -> Result<Self> {
        let mut initial = *initial;
        for i in rows.min(K)..K {
            initial.row_mut(i).fill(0.0);
        }
        Self::with_config(OnlineInteractionConfig {
            initial,
            rows,
            rule,
            initial_covariance: DEFAULT_INITIAL_COVARIANCE,
            min_motion: DEFAULT_MIN_MOTION,
        })
    }

    /// Sets the initial covariance `p0 I` (`p0 > 0`) of the least-squares rule; its trace is also kept below
    /// `6 p0` (no wind-up when the motion does not excite every direction).
    pub fn with_initial_covariance(self, p0: f64) -> Result<Self> {
        Self::with_config(OnlineInteractionConfig { initial_covariance: p0, ..self.config })
    }

    /// Sets the smallest `‖Δr‖ ≥ 0` that triggers an update.
    pub fn with_min_motion(self, min_motion: f64) -> Result<Self> {
        Self::with_config(OnlineInteractionConfig { min_motion, ..self.config })
    }

    /// The estimator of `config` before any update.
    fn with_config(config: OnlineInteractionConfig<K>) -> Result<Self> {
        Self::from_parts(config, OnlineInteractionState::initial(&config))
    }

    fn check_config(config: &OnlineInteractionConfig<K>) -> Result<()> {
        let rows = config.rows;
        if rows == 0 {
            return Err(Error::EmptyStack);
        }
        if rows > K {
            return Err(Error::CapacityExceeded { input: "online interaction rows", needed: rows, capacity: K });
        }
        check_finite("initial interaction matrix", config.initial.as_slice())?;
        check_unused_rows("initial interaction matrix", &config.initial, rows)?;
        match config.rule {
            UpdateRule::Broyden { alpha } if !(alpha > 0.0 && alpha <= 1.0) => {
                return Err(Error::OutOfRange { input: "Broyden step α", why: "must be in (0, 1]", value: alpha });
            }
            UpdateRule::RecursiveLeastSquares { forgetting } if !(forgetting > 0.0 && forgetting <= 1.0) => {
                return Err(Error::OutOfRange {
                    input: "least-squares forgetting factor ρ",
                    why: "must be in (0, 1]",
                    value: forgetting,
                });
            }
            _ => {}
        }
        let p0 = config.initial_covariance;
        if !(p0.is_finite() && p0 > 0.0) {
            return Err(Error::OutOfRange { input: "initial covariance p0", why: "must be finite and > 0", value: p0 });
        }
        let min_motion = config.min_motion;
        if !(min_motion.is_finite() && min_motion >= 0.0) {
            return Err(Error::OutOfRange {
                input: "minimum motion ‖Δr‖",
                why: "must be finite and ≥ 0",
                value: min_motion,
            });
        }
        Ok(())
    }

    /// The estimator of `config` in `state`, both checked: the configuration as the constructor and the
    /// `with_…` methods do; `L̂` finite with zero unused rows; `P` symmetric positive semi-definite with a
    /// trace `≤ 6 p0` (exactly `p0 I` under Broyden's rule); the residual finite and `≥ 0`.
    pub fn from_parts(config: OnlineInteractionConfig<K>, state: OnlineInteractionState<K>) -> Result<Self> {
        Self::check_config(&config)?;
        check_finite("estimated interaction matrix", state.l.as_slice())?;
        check_unused_rows("estimated interaction matrix", &state.l, config.rows)?;
        let p0 = config.initial_covariance;
        match config.rule {
            UpdateRule::Broyden { .. } => {
                if state.p != Mat6::identity() * p0 {
                    return Err(Error::Degenerate {
                        input: "least-squares covariance",
                        why: "must stay p0 I under Broyden's rule",
                    });
                }
            }
            UpdateRule::RecursiveLeastSquares { .. } => {
                check_covariance("least-squares covariance", &state.p)?;
                let trace = state.p.trace();
                if !(trace <= 6.0 * p0 * (1.0 + 1e-12)) {
                    return Err(Error::OutOfRange {
                        input: "least-squares covariance trace",
                        why: "must be ≤ 6 p0",
                        value: trace,
                    });
                }
            }
        }
        if !(state.residual.is_finite() && state.residual >= 0.0) {
            return Err(Error::OutOfRange {
                input: "prediction error ‖Δs − L̂Δr‖",
                why: "must be finite and ≥ 0",
                value: state.residual,
            });
        }
        Ok(Self { config, state })
    }

    /// The configuration.
    #[inline]
    pub fn config(&self) -> &OnlineInteractionConfig<K> {
        &self.config
    }

    /// The state.
    #[inline]
    pub fn state(&self) -> &OnlineInteractionState<K> {
        &self.state
    }

    /// One update from the feature change `Δs` (its first `rows` entries) caused by the camera displacement
    /// `Δr = v Δt`. Returns whether `L̂` was updated (`false` when `‖Δr‖` is below the minimum motion). A
    /// failure leaves the state unchanged.
    pub fn update(&mut self, ds: &SVector<f64, K>, dr: &Vec6) -> Result<bool> {
        let rows = self.config.rows;
        check_finite("feature change Δs", &ds.as_slice()[..rows])?;
        check_finite("camera displacement Δr", dr.as_slice())?;
        let mut ds = *ds;
        for i in rows..K {
            ds[i] = 0.0;
        }
        let innovation = ds - self.state.l * dr;
        // Summed in order over the rows in use: the capacity `K` does not change the result.
        let residual = libm::sqrt(innovation.as_slice()[..rows].iter().map(|x| x * x).sum::<f64>());
        if !residual.is_finite() {
            return Err(Error::NonFinite { input: "prediction error ‖Δs − L̂Δr‖", value: residual });
        }
        let n2 = dr.norm_squared();
        if !(libm::sqrt(n2) > self.config.min_motion) || n2 == 0.0 {
            self.state.residual = residual;
            return Ok(false);
        }
        let (l, p) = match self.config.rule {
            UpdateRule::Broyden { alpha } => {
                (self.state.l + innovation * (dr.transpose() * (alpha / n2)), self.state.p)
            }
            UpdateRule::RecursiveLeastSquares { forgetting } => {
                let pr: Vec6 = self.state.p * dr;
                let denom = forgetting + dr.dot(&pr);
                let g = pr / denom;
                let l = self.state.l + innovation * g.transpose();
                let mut p = (self.state.p - g * pr.transpose()) / forgetting;
                p = (p + p.transpose()) * 0.5;
                let trace = p.trace();
                let p0 = self.config.initial_covariance;
                if trace > 6.0 * p0 {
                    p *= 6.0 * p0 / trace;
                }
                check_finite("least-squares covariance", p.as_slice())?;
                (l, p)
            }
        };
        check_finite("estimated interaction matrix", l.as_slice())?;
        self.state = OnlineInteractionState { l, p, updates: self.state.updates.saturating_add(1), residual };
        Ok(true)
    }

    /// The estimate `L̂` (rows past `rows` are zero).
    #[inline]
    pub fn interaction(&self) -> &Interaction<K> {
        &self.state.l
    }

    /// Number of rows in use.
    #[inline]
    pub fn rows(&self) -> usize {
        self.config.rows
    }

    /// Number of updates made.
    #[inline]
    pub fn updates(&self) -> u64 {
        self.state.updates
    }

    /// `‖Δs − L̂Δr‖` of the last call, before its update (the one-step prediction error).
    #[inline]
    pub fn residual(&self) -> f64 {
        self.state.residual
    }

    /// Back to the initial matrix and covariance.
    pub fn reset(&mut self) {
        self.state = OnlineInteractionState::initial(&self.config);
    }
}

/// The configuration of a [`DepthEstimator`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DepthEstimatorConfig<const P: usize> {
    /// The prior depths (finite, `> 0`), used until the motion says more.
    pub prior: SVector<f64, P>,
    /// The forgetting factor `f ∈ (0, 1]` applied to the past equations at each update.
    pub forgetting: f64,
}

/// The state of a [`DepthEstimator`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DepthEstimatorState<const P: usize> {
    /// The inverse depths `ρ = 1/Z` (finite, `> 0`).
    pub rho: SVector<f64, P>,
    /// The information `Σ fⁿ aᵀa` behind each estimate (finite, `≥ 0`).
    pub information: SVector<f64, P>,
}

impl<const P: usize> DepthEstimatorState<P> {
    /// The priors alone.
    pub fn initial(config: &DepthEstimatorConfig<P>) -> Self {
        Self { rho: config.prior.map(|z| 1.0 / z), information: SVector::zeros() }
    }
}

/// The depths of `P` image points estimated from their motion and the measured camera twist [CHA 96], for
/// IBVS without known depths. See the [module documentation](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthEstimator<const P: usize> {
    config: DepthEstimatorConfig<P>,
    state: DepthEstimatorState<P>,
}

/// `ρ̇ = ρ² v_z + ρ (ω_x y − ω_y x)` for a static point seen by a camera moving with `v`.
#[inline]
fn rho_rate(rho: f64, x: &Vec2, v: &Vec6) -> f64 {
    rho * rho * v[2] + rho * (v[3] * x.y - v[4] * x.x)
}

impl<const P: usize> DepthEstimator<P> {
    /// Starts from prior depths (finite, `> 0`; e.g. the desired depth), used until the motion says more,
    /// with the forgetting factor [`DEFAULT_DEPTH_FORGETTING`].
    pub fn new(prior_depths: &[f64; P]) -> Result<Self> {
        let config = DepthEstimatorConfig { prior: SVector::from(*prior_depths), forgetting: DEFAULT_DEPTH_FORGETTING };
        Self::check_config(&config)?;
        Ok(Self { config, state: DepthEstimatorState::initial(&config) })
    }

    /// Sets the forgetting factor `f ∈ (0, 1]` applied to the past equations at each update.
    pub fn with_forgetting(mut self, forgetting: f64) -> Result<Self> {
        self.config.forgetting = forgetting;
        Self::check_config(&self.config)?;
        Ok(self)
    }

    fn check_config(config: &DepthEstimatorConfig<P>) -> Result<()> {
        for &z in config.prior.iter() {
            check_depth("prior depth Z", z)?;
        }
        let forgetting = config.forgetting;
        if !(forgetting > 0.0 && forgetting <= 1.0) {
            return Err(Error::OutOfRange {
                input: "depth forgetting factor",
                why: "must be in (0, 1]",
                value: forgetting,
            });
        }
        Ok(())
    }

    /// The estimator of `config` in `state`, both checked: the configuration as the constructor and
    /// [`DepthEstimator::with_forgetting`] do, `ρ` finite and `> 0`, the information finite and `≥ 0`.
    pub fn from_parts(config: DepthEstimatorConfig<P>, state: DepthEstimatorState<P>) -> Result<Self> {
        Self::check_config(&config)?;
        if let Some(&rho) = state.rho.iter().find(|r| !(r.is_finite() && **r > 0.0)) {
            return Err(Error::OutOfRange { input: "inverse depth ρ", why: "must be finite and > 0", value: rho });
        }
        if let Some(&info) = state.information.iter().find(|i| !(i.is_finite() && **i >= 0.0)) {
            return Err(Error::OutOfRange { input: "depth information", why: "must be finite and ≥ 0", value: info });
        }
        Ok(Self { config, state })
    }

    /// The configuration.
    #[inline]
    pub fn config(&self) -> &DepthEstimatorConfig<P> {
        &self.config
    }

    /// The state.
    #[inline]
    pub fn state(&self) -> &DepthEstimatorState<P> {
        &self.state
    }

    /// One update from the normalized image points `previous` and `current` (`Δt` apart) and the camera twist
    /// `v` applied between them (camera frame); returns the depths at `current`.
    ///
    /// Per point, at the midpoint `m` of the two images: `a = A(m) v`, `b = (x_k − x_{k−1})/Δt − B(m) ω`,
    /// and `ρ = (f I ρ̂ + aᵀb) / (f I + aᵀa)` with `I` the information gathered so far and `ρ̂` the previous
    /// estimate propagated to the midpoint; then `ρ` is propagated to `current`. A non-positive `ρ` (noise
    /// while barely translating) or an overflow resets the point to its prior.
    pub fn update(&mut self, previous: &[Vec2; P], current: &[Vec2; P], v: &Vec6, dt: f64) -> Result<[f64; P]> {
        for (a, b) in previous.iter().zip(current) {
            check_finite("previous image point", a.as_slice())?;
            check_finite("current image point", b.as_slice())?;
        }
        check_finite("camera twist v", v.as_slice())?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(Error::OutOfRange { input: "time step Δt", why: "must be finite and > 0", value: dt });
        }
        let half = 0.5 * dt;
        let DepthEstimatorState { rho, information } = &mut self.state;
        for i in 0..P {
            let (x0, x1) = (previous[i], current[i]);
            let m = (x0 + x1) * 0.5;
            let rho_mid = rho[i] + half * rho_rate(rho[i], &x0, v);
            let a = Vec2::new(-v[0] + m.x * v[2], -v[1] + m.y * v[2]);
            let b_omega = Vec2::new(
                m.x * m.y * v[3] - (1.0 + m.x * m.x) * v[4] + m.y * v[5],
                (1.0 + m.y * m.y) * v[3] - m.x * m.y * v[4] - m.x * v[5],
            );
            let b = (x1 - x0) / dt - b_omega;
            let prior_info = self.config.forgetting * information[i];
            let info = prior_info + a.norm_squared();
            let rho_mid = if info > 0.0 { (prior_info * rho_mid + a.dot(&b)) / info } else { rho_mid };
            let new_rho = rho_mid + half * rho_rate(rho_mid, &x1, v);
            if new_rho > 0.0 && new_rho.is_finite() && info.is_finite() {
                rho[i] = new_rho;
                information[i] = info;
            } else {
                rho[i] = 1.0 / self.config.prior[i];
                information[i] = 0.0;
            }
        }
        Ok(self.depths())
    }

    /// The current depth estimates `Z = 1/ρ`.
    pub fn depths(&self) -> [f64; P] {
        self.state.rho.map(|r| 1.0 / r).into()
    }

    /// The information `Σ fⁿ aᵀa` behind each estimate (0: the prior alone).
    pub fn information(&self) -> &[f64; P] {
        &self.state.information.data.0[0]
    }

    /// The points `current` with their estimated depths, ready for a stack (their `L_x` [6.16] uses them).
    pub fn points(&self, current: &[Vec2; P]) -> Result<[Point; P]> {
        let mut out = [Point::new(0.0, 0.0, 1.0)?; P];
        for i in 0..P {
            out[i] = Point::new(current[i].x, current[i].y, 1.0 / self.state.rho[i])?;
        }
        Ok(out)
    }

    /// Back to the priors.
    pub fn reset(&mut self) {
        self.state = DepthEstimatorState::initial(&self.config);
    }
}
