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

use crate::error::{Error, Result, check_depth, check_finite, check_tolerance};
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
    check_finite("feature changes ΔS", ds.as_slice())?;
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

/// How [`OnlineInteraction`] updates `L̂`.
#[derive(Debug, Clone, Copy, PartialEq)]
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

/// `L̂` estimated online from the measured `Δs` and camera displacements `Δr`. See the
/// [module documentation](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnlineInteraction<const K: usize> {
    l: Interaction<K>,
    rows: usize,
    rule: UpdateRule,
    p: Mat6,
    p0: f64,
    min_motion: f64,
    updates: u64,
    residual: f64,
}

impl<const K: usize> OnlineInteraction<K> {
    /// Starts from `initial` (its first `rows` rows; e.g. a learnt matrix or `L_{s*}`) with `rule`. The
    /// covariance of the least-squares rule starts at [`DEFAULT_INITIAL_COVARIANCE`]` · I` and updates are
    /// skipped for `‖Δr‖ ≤ 1e-9`.
    pub fn new(initial: &Interaction<K>, rows: usize, rule: UpdateRule) -> Result<Self> {
        if rows == 0 {
            return Err(Error::EmptyStack);
        }
        if rows > K {
            return Err(Error::CapacityExceeded { input: "online interaction rows", needed: rows, capacity: K });
        }
        check_finite("initial interaction matrix", initial.as_slice())?;
        match rule {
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
        let mut l = *initial;
        for i in rows..K {
            l.row_mut(i).fill(0.0);
        }
        let p0 = DEFAULT_INITIAL_COVARIANCE;
        Ok(Self { l, rows, rule, p: Mat6::identity() * p0, p0, min_motion: 1e-9, updates: 0, residual: 0.0 })
    }

    /// Sets the initial covariance `p0 I` (`p0 > 0`) of the least-squares rule; its trace is also kept below
    /// `6 p0` (no wind-up when the motion does not excite every direction).
    pub fn with_initial_covariance(mut self, p0: f64) -> Result<Self> {
        if !(p0.is_finite() && p0 > 0.0) {
            return Err(Error::OutOfRange { input: "initial covariance p0", why: "must be finite and > 0", value: p0 });
        }
        self.p = Mat6::identity() * p0;
        self.p0 = p0;
        Ok(self)
    }

    /// Sets the smallest `‖Δr‖ ≥ 0` that triggers an update.
    pub fn with_min_motion(mut self, min_motion: f64) -> Result<Self> {
        if !(min_motion.is_finite() && min_motion >= 0.0) {
            return Err(Error::OutOfRange {
                input: "minimum motion ‖Δr‖",
                why: "must be finite and ≥ 0",
                value: min_motion,
            });
        }
        self.min_motion = min_motion;
        Ok(self)
    }

    /// One update from the feature change `Δs` (its first `rows` entries) caused by the camera displacement
    /// `Δr = v Δt`. Returns whether `L̂` was updated (`false` when `‖Δr‖` is below the minimum motion).
    pub fn update(&mut self, ds: &SVector<f64, K>, dr: &Vec6) -> Result<bool> {
        check_finite("feature change Δs", &ds.as_slice()[..self.rows])?;
        check_finite("camera displacement Δr", dr.as_slice())?;
        let mut ds = *ds;
        for i in self.rows..K {
            ds[i] = 0.0;
        }
        let innovation = ds - self.l * dr;
        self.residual = innovation.norm();
        let n2 = dr.norm_squared();
        if !(libm::sqrt(n2) > self.min_motion) || n2 == 0.0 {
            return Ok(false);
        }
        match self.rule {
            UpdateRule::Broyden { alpha } => {
                self.l += innovation * (dr.transpose() * (alpha / n2));
            }
            UpdateRule::RecursiveLeastSquares { forgetting } => {
                let pr: Vec6 = self.p * dr;
                let denom = forgetting + dr.dot(&pr);
                let g = pr / denom;
                self.l += innovation * g.transpose();
                let mut p = (self.p - g * pr.transpose()) / forgetting;
                p = (p + p.transpose()) * 0.5;
                let trace = p.trace();
                if trace > 6.0 * self.p0 {
                    p *= 6.0 * self.p0 / trace;
                }
                check_finite("least-squares covariance", p.as_slice())?;
                self.p = p;
            }
        }
        check_finite("estimated interaction matrix", self.l.as_slice())?;
        self.updates += 1;
        Ok(true)
    }

    /// The estimate `L̂` (rows past `rows` are zero).
    #[inline]
    pub fn interaction(&self) -> &Interaction<K> {
        &self.l
    }

    /// Number of rows in use.
    #[inline]
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Number of updates made.
    #[inline]
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// `‖Δs − L̂Δr‖` of the last call, before its update (the one-step prediction error).
    #[inline]
    pub fn residual(&self) -> f64 {
        self.residual
    }
}

/// The depths of `P` image points estimated from their motion and the measured camera twist [CHA 96], for
/// IBVS without known depths. See the [module documentation](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthEstimator<const P: usize> {
    rho: [f64; P],
    information: [f64; P],
    prior: [f64; P],
    forgetting: f64,
}

/// `ρ̇ = ρ² v_z + ρ (ω_x y − ω_y x)` for a static point seen by a camera moving with `v`.
#[inline]
fn rho_rate(rho: f64, x: &Vec2, v: &Vec6) -> f64 {
    rho * rho * v[2] + rho * (v[3] * x.y - v[4] * x.x)
}

impl<const P: usize> DepthEstimator<P> {
    /// Starts from prior depths (finite, `> 0`; e.g. the desired depth), used until the motion says more,
    /// with the forgetting factor 0.95.
    pub fn new(prior_depths: &[f64; P]) -> Result<Self> {
        for &z in prior_depths {
            check_depth("prior depth Z", z)?;
        }
        Ok(Self { rho: prior_depths.map(|z| 1.0 / z), information: [0.0; P], prior: *prior_depths, forgetting: 0.95 })
    }

    /// Sets the forgetting factor `f ∈ (0, 1]` applied to the past equations at each update.
    pub fn with_forgetting(mut self, forgetting: f64) -> Result<Self> {
        if !(forgetting > 0.0 && forgetting <= 1.0) {
            return Err(Error::OutOfRange {
                input: "depth forgetting factor",
                why: "must be in (0, 1]",
                value: forgetting,
            });
        }
        self.forgetting = forgetting;
        Ok(self)
    }

    /// One update from the normalized image points `previous` and `current` (`Δt` apart) and the camera twist
    /// `v` applied between them (camera frame); returns the depths at `current`.
    ///
    /// Per point, at the midpoint `m` of the two images: `a = A(m) v`, `b = (x_k − x_{k−1})/Δt − B(m) ω`,
    /// and `ρ = (f I ρ̂ + aᵀb) / (f I + aᵀa)` with `I` the information gathered so far and `ρ̂` the previous
    /// estimate propagated to the midpoint; then `ρ` is propagated to `current`. A non-positive `ρ` (noise
    /// while barely translating) resets the point to its prior.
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
        for i in 0..P {
            let (x0, x1) = (previous[i], current[i]);
            let m = (x0 + x1) * 0.5;
            let rho_mid = self.rho[i] + half * rho_rate(self.rho[i], &x0, v);
            let a = Vec2::new(-v[0] + m.x * v[2], -v[1] + m.y * v[2]);
            let b_omega = Vec2::new(
                m.x * m.y * v[3] - (1.0 + m.x * m.x) * v[4] + m.y * v[5],
                (1.0 + m.y * m.y) * v[3] - m.x * m.y * v[4] - m.x * v[5],
            );
            let b = (x1 - x0) / dt - b_omega;
            let prior_info = self.forgetting * self.information[i];
            let info = prior_info + a.norm_squared();
            let rho_mid = if info > 0.0 { (prior_info * rho_mid + a.dot(&b)) / info } else { rho_mid };
            let rho = rho_mid + half * rho_rate(rho_mid, &x1, v);
            if rho > 0.0 && rho.is_finite() {
                self.rho[i] = rho;
                self.information[i] = info;
            } else {
                self.rho[i] = 1.0 / self.prior[i];
                self.information[i] = 0.0;
            }
        }
        Ok(self.depths())
    }

    /// The current depth estimates `Z = 1/ρ`.
    pub fn depths(&self) -> [f64; P] {
        self.rho.map(|r| 1.0 / r)
    }

    /// The information `Σ fⁿ aᵀa` behind each estimate (0: the prior alone).
    pub fn information(&self) -> &[f64; P] {
        &self.information
    }

    /// The points `current` with their estimated depths, ready for a stack (their `L_x` [6.16] uses them).
    pub fn points(&self, current: &[Vec2; P]) -> Result<[Point; P]> {
        let mut out = [Point::new(0.0, 0.0, 1.0)?; P];
        for i in 0..P {
            out[i] = Point::new(current[i].x, current[i].y, 1.0 / self.rho[i])?;
        }
        Ok(out)
    }

    /// Back to the priors.
    pub fn reset(&mut self) {
        self.rho = self.prior.map(|z| 1.0 / z);
        self.information = [0.0; P];
    }
}
