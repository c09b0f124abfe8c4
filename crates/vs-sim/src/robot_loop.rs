//! Closed loops on a URDF robot: a camera on the tip (eye-in-hand, [6.5]) or one or several cameras fixed
//! in the base frame watching points on the tool (eye-to-hand, [6.9]–[6.11]; several cameras stack their
//! features into one task, e.g. a stereo pair).
//!
//! The law is ViSP's in joint space: `q̇ = −λ J⁺ (s − s*)` with `J = L_s · cVe · eJe` eye-in-hand and
//! `J = −L_s · cVe · eJe` eye-to-hand (the tool moves, not the camera), `J⁺` dropping singular values
//! `≤ 1e-6 σ_max`. Joint velocities are scaled as a whole to respect velocity limits and the joints are
//! clamped to their position limits by [`Chain::integrate`].

use crate::camera::Camera;
use crate::chain::{Chain, JacobianFrame};
use crate::error::{Error, Result};
use crate::simulator::Status;
use nalgebra::{DMatrix, DVector, Point3};
use vs_core::features::point::Point;
use vs_core::gain::Gain;
use vs_core::math::{Pose, Vec3};
use vs_core::solve::VISP_RANK_TOLERANCE;
use vs_core::twist::velocity_twist;

/// Where the cameras are.
#[derive(Debug, Clone, PartialEq)]
pub enum Setup {
    /// One camera on the tip (`eMc`), watching points fixed in the base frame at `f_from_o`.
    EyeInHand {
        /// `tip_from_camera`.
        e_from_c: Pose,
        /// The object in the base frame.
        f_from_o: Pose,
    },
    /// Cameras fixed in the base frame (`fMc` each) watching points carried by the tool at `e_from_o`.
    EyeToHand {
        /// `base_from_camera` of every camera.
        f_from_c: Vec<Pose>,
        /// The object on the tool.
        e_from_o: Pose,
    },
}

/// Settings of a robot run.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotConfig {
    /// The gain.
    pub gain: Gain,
    /// Time step (s).
    pub dt: f64,
    /// Number of iterations.
    pub iterations: usize,
    /// The camera model (field of view), shared by every camera.
    pub camera: Camera,
    /// Stop once `‖s − s*‖` falls below this.
    pub stop_error: Option<f64>,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            gain: Gain::constant(0.5).expect("0.5 is a valid gain"),
            dt: 0.04,
            iterations: 400,
            camera: Camera::scenario(),
            stop_error: None,
        }
    }
}

/// What a robot run recorded; row `i` is the state before the `i`-th joint velocity is applied.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotRun {
    /// Components of `s` per row (2 per point and camera).
    pub dim: usize,
    /// `q` per row.
    pub q: Vec<Vec<f64>>,
    /// `q̇` sent per row (after velocity scaling).
    pub qdot: Vec<Vec<f64>>,
    /// `s`, `N × dim` row-major.
    pub features: Vec<f64>,
    /// `s*`.
    pub desired: Vec<f64>,
    /// `s − s*`, `N × dim`.
    pub errors: Vec<f64>,
    /// `cMo` of every camera per row (`N × cameras`).
    pub c_from_o: Vec<Pose>,
    /// Visibility of every point in every camera per row.
    pub visible: Vec<bool>,
    /// Rank of `J` per row.
    pub rank: Vec<usize>,
    /// Whether every joint stayed within its position limits on every row.
    pub limits_kept: bool,
    /// `q` after the last step.
    pub final_q: Vec<f64>,
    /// How the run ended.
    pub status: Status,
}

impl RobotRun {
    /// `‖e‖` of row `i`.
    pub fn error_norm(&self, i: usize) -> f64 {
        self.errors[i * self.dim..(i + 1) * self.dim].iter().map(|e| e * e).sum::<f64>().sqrt()
    }
}

/// The poses `cMo` of the cameras at `q`.
fn camera_views(chain: &Chain, setup: &Setup, q: &[f64]) -> Result<Vec<Pose>> {
    let f_from_e = chain.fkine(q)?;
    Ok(match setup {
        Setup::EyeInHand { e_from_c, f_from_o } => vec![(f_from_e * e_from_c).inverse() * f_from_o],
        Setup::EyeToHand { f_from_c, e_from_o } => f_from_c.iter().map(|c| c.inverse() * f_from_e * e_from_o).collect(),
    })
}

/// The image points of `points_o` in every view, with their depths; `Err(point)` if one is behind a camera.
fn observe(views: &[Pose], points_o: &[Vec3]) -> Result<core::result::Result<Vec<Point>, usize>> {
    let mut out = Vec::with_capacity(views.len() * points_o.len());
    for c_from_o in views {
        for (i, p) in points_o.iter().enumerate() {
            let p_c = (c_from_o * Point3::from(*p)).coords;
            if !(p_c.z > 0.0) {
                return Ok(Err(i));
            }
            out.push(Point::from_camera_point(&p_c)?);
        }
    }
    Ok(Ok(out))
}

/// `J⁺ b` with ViSP's rank rule, and the rank.
fn pinv_solve(j: &DMatrix<f64>, b: &DVector<f64>) -> (DVector<f64>, usize) {
    let svd = j.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let tol = VISP_RANK_TOLERANCE * smax;
    let rank = svd.singular_values.iter().filter(|&&s| s > tol).count();
    let x = svd.solve(b, tol).unwrap_or_else(|_| DVector::zeros(j.ncols()));
    (x, rank)
}

/// Runs the joint-space servo on `chain` from `q0` to the image of the points at `q_star`.
pub fn simulate_robot(
    chain: &Chain,
    setup: &Setup,
    points_o: &[Vec3],
    q0: &[f64],
    q_star: &[f64],
    cfg: &RobotConfig,
) -> Result<RobotRun> {
    if points_o.is_empty() {
        return Err(Error::Invalid { input: "points", why: "at least one point is needed".into() });
    }
    if let Setup::EyeToHand { f_from_c, .. } = setup
        && f_from_c.is_empty()
    {
        return Err(Error::Invalid { input: "cameras", why: "eye-to-hand needs at least one camera".into() });
    }
    if !(cfg.dt.is_finite() && cfg.dt > 0.0) {
        return Err(Error::Invalid { input: "dt", why: format!("must be finite and > 0, got {}", cfg.dt) });
    }
    let desired = match observe(&camera_views(chain, setup, q_star)?, points_o)? {
        Ok(d) => d,
        Err(i) => return Err(Error::Invalid { input: "q_star", why: format!("point {i} is behind a camera") }),
    };
    let s_star: Vec<f64> = desired.iter().flat_map(|p| [p.x(), p.y()]).collect();
    let dim = s_star.len();
    let n = chain.dof();
    let mut q = q0.to_vec();
    if !chain.within_limits(&q)? {
        return Err(Error::Invalid { input: "q0", why: "outside the joint limits".into() });
    }
    let mut out = RobotRun {
        dim,
        q: Vec::new(),
        qdot: Vec::new(),
        features: Vec::new(),
        desired: s_star.clone(),
        errors: Vec::new(),
        c_from_o: Vec::new(),
        visible: Vec::new(),
        rank: Vec::new(),
        limits_kept: true,
        final_q: q.clone(),
        status: Status::Completed,
    };
    let mut tip_j = nalgebra::Matrix6xX::<f64>::zeros(n);
    for k in 0..cfg.iterations {
        let views = camera_views(chain, setup, &q)?;
        let current = match observe(&views, points_o)? {
            Ok(c) => c,
            Err(point) => {
                out.status = Status::PointBehindCamera { iteration: k, point };
                break;
            }
        };
        let f_from_e = chain.jacobian_into(&q, JacobianFrame::Tip, &mut tip_j)?;
        // J = ± L cVe eJe, camera by camera.
        let mut j = DMatrix::<f64>::zeros(dim, n);
        let mut e = DVector::<f64>::zeros(dim);
        let npts = points_o.len();
        for (c, view) in views.iter().enumerate() {
            let (c_from_e, sign) = match setup {
                Setup::EyeInHand { e_from_c, .. } => (e_from_c.inverse(), 1.0),
                Setup::EyeToHand { f_from_c, .. } => (f_from_c[c].inverse() * f_from_e, -1.0),
            };
            let cj = velocity_twist(&c_from_e) * &tip_j;
            for i in 0..npts {
                let r = 2 * (c * npts + i);
                let p = &current[c * npts + i];
                let l = p.interaction();
                j.view_mut((r, 0), (2, n)).copy_from(&(sign * l * &cj));
                e[r] = p.x() - s_star[r];
                e[r + 1] = p.y() - s_star[r + 1];
            }
            for p in points_o {
                out.visible.push(cfg.camera.sees(&(view * Point3::from(*p)).coords));
            }
        }
        let error_norm = e.norm();
        let lambda = cfg.gain.value(error_norm);
        let (x, rank) = pinv_solve(&j, &e);
        let mut qdot: Vec<f64> = (-lambda * x).iter().copied().collect();
        chain.saturate_velocity(&mut qdot)?;
        out.q.push(q.clone());
        out.qdot.push(qdot.clone());
        out.features.extend(current.iter().flat_map(|p| [p.x(), p.y()]));
        out.errors.extend(e.iter());
        out.c_from_o.extend(views);
        out.rank.push(rank);
        chain.integrate(&mut q, &qdot, cfg.dt)?;
        out.limits_kept &= chain.within_limits(&q)?;
        if cfg.stop_error.is_some_and(|tol| error_norm < tol) {
            out.status = Status::Converged { iteration: k };
            break;
        }
    }
    out.final_q = q;
    Ok(out)
}
