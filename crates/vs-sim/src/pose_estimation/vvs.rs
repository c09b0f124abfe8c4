//! Virtual visual servoing [MAR 02]: Gauss–Newton on the reprojection error, driven by the point interaction
//! matrix [6.16], with the SE(3) exponential update `cMo ← exp(δ)⁻¹ cMo` (ViSP's `vpPose::poseVirtualVS`).

use super::{Correspondences, LinearStart, PoseEstimate};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector, Point3};
use vs_core::features::point::Point;
use vs_core::math::{Pose, Vec6};
use vs_core::se3::exp_se3;

/// Singular values of the interaction matrix below this fraction of the largest make it rank-deficient.
const RANK_TOLERANCE: f64 = 1e-12;

/// Halvings of the step before the cost is declared stationary.
const MAX_HALVINGS: usize = 50;

/// The outcome of a refinement, converged or not.
#[derive(Debug, Clone, Copy)]
pub(super) struct Refined {
    pub pose: Pose,
    /// RMS reprojection error in the input's units.
    pub residual: f64,
    pub iterations: usize,
    pub condition: f64,
    pub converged: bool,
    pub last_update: f64,
}

impl Refined {
    /// The estimate, or [`Error::NotConverged`].
    pub(super) fn into_estimate(self, start: LinearStart, tolerance: f64) -> Result<PoseEstimate> {
        if !self.converged {
            return Err(Error::NotConverged {
                method: "pose refinement (virtual visual servoing)",
                iterations: self.iterations,
                update_norm: self.last_update,
                tolerance,
                residual: self.residual,
            });
        }
        Ok(PoseEstimate {
            c_from_o: self.pose,
            residual: self.residual,
            iterations: self.iterations,
            condition: self.condition,
            start,
        })
    }
}

/// The scaled error `e = s(cMo) − s*` (2n) and the scaled interaction matrix `L` (2n × 6).
/// `Err((index, depth))` for the first point not in front of the camera.
fn linearize(
    points: &Correspondences,
    c_from_o: &Pose,
) -> core::result::Result<(DVector<f64>, DMatrix<f64>), (usize, f64)> {
    // Two rows per point (`2 n` does not overflow: the points are in memory).
    let rows = points.len().saturating_mul(2);
    let mut e = DVector::zeros(rows);
    let mut l = DMatrix::zeros(rows, 6);
    let s = points.scale;
    let pairs = points.image.iter().zip(&points.object);
    for (i, ((x_star, p_o), [e_x, e_y])) in pairs.zip(e.as_mut_slice().as_chunks_mut::<2>().0).enumerate() {
        let p_c = c_from_o * Point3::from(*p_o);
        let point = Point::from_camera_point(&p_c.coords).map_err(|_| (i, p_c.z))?;
        *e_x = s.x * (point.x() - x_star.x);
        *e_y = s.y * (point.y() - x_star.y);
        let li = point.interaction();
        let row = i.saturating_mul(2);
        l.fixed_view_mut::<1, 6>(row, 0).copy_from(&(s.x * li.fixed_rows::<1>(0)));
        l.fixed_view_mut::<1, 6>(row.saturating_add(1), 0).copy_from(&(s.y * li.fixed_rows::<1>(1)));
    }
    Ok((e, l))
}

/// The squared norm of the scaled error, `None` when a point is not in front of the camera.
fn cost(points: &Correspondences, c_from_o: &Pose) -> Option<f64> {
    let s = points.scale;
    let mut c = 0.0;
    for (x_star, p_o) in points.image.iter().zip(&points.object) {
        let p_c = c_from_o * Point3::from(*p_o);
        if p_c.z.is_nan() || p_c.z <= 0.0 {
            return None;
        }
        let (dx, dy) = (s.x * (p_c.x / p_c.z - x_star.x), s.y * (p_c.y / p_c.z - x_star.y));
        c += dx * dx + dy * dy;
    }
    c.is_finite().then_some(c)
}

/// Refines `initial` until the update norm is below `tolerance` (or the cost is stationary to rounding), at
/// most `max_iterations` times. Errors only for a point behind the camera at `initial` or a rank-deficient
/// interaction matrix; non-convergence is reported in [`Refined::converged`].
pub(super) fn refine(
    points: &Correspondences,
    initial: &Pose,
    max_iterations: usize,
    tolerance: f64,
) -> Result<Refined> {
    let behind = |(index, depth)| Error::PointBehindCamera { input: "object points", index, depth };
    let n = points.len() as f64;
    let mut pose = *initial;
    let (mut e, mut l) = linearize(points, &pose).map_err(behind)?;
    let mut cost_now = e.norm_squared();
    let mut iterations = 0;
    let mut converged = false;
    let mut last_update = f64::INFINITY;
    let mut condition;
    loop {
        let svd = l.try_svd(true, true, f64::EPSILON, 1000).ok_or_else(degenerate)?;
        let sv = &svd.singular_values;
        let (s_max, s_min) = (sv.max(), sv.min());
        condition = if s_min > 0.0 { s_max / s_min } else { f64::INFINITY };
        if s_min <= RANK_TOLERANCE * s_max {
            return Err(degenerate());
        }
        if converged || iterations >= max_iterations {
            break;
        }
        let delta = svd.solve(&e, 0.0).map_err(|_| degenerate())?;
        let delta = -Vec6::from_iterator(delta.iter().copied());
        // Backtracking: halve the step until the cost does not increase.
        let mut alpha = 1.0;
        let mut accepted = None;
        for _ in 0..MAX_HALVINGS {
            let candidate = exp_se3(&(delta * alpha), 1.0).inverse() * pose;
            if let Some(c) = cost(points, &candidate).filter(|&c| c <= cost_now) {
                accepted = Some((candidate, c));
                break;
            }
            alpha *= 0.5;
        }
        iterations = iterations.saturating_add(1);
        match accepted {
            Some((candidate, c)) => {
                last_update = alpha * delta.norm();
                pose = candidate;
                cost_now = c;
                converged = last_update < tolerance;
            }
            // No step decreases the cost: the gradient vanishes to rounding.
            None => converged = true,
        }
        let (e_new, l_new) = linearize(points, &pose).map_err(behind)?;
        e = e_new;
        l = l_new;
    }
    Ok(Refined { pose, residual: (cost_now / n).sqrt(), iterations, condition, converged, last_update })
}

fn degenerate() -> Error {
    Error::DegenerateConfiguration {
        input: "point correspondences",
        why: "the interaction matrix of the points is rank-deficient at the estimate",
    }
}
