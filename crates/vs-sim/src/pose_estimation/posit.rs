//! POSIT [DEM 95]: pose from scaled orthographic projection, iterated, for `n ≥ 4` non-coplanar points
//! (ViSP's `vpPose::DEMENTHON`). A start for the refinement: it needs no minimum of 6 points.

use super::{Correspondences, nearest_rotation};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};
use vs_core::math::{Mat3, Pose, Vec3, pose_from_parts};

/// POSIT iterations (it converges in a few when it converges; otherwise the last iterate is still a start).
const MAX_ITERATIONS: usize = 100;

fn degenerate() -> Error {
    Error::DegenerateConfiguration {
        input: "object points",
        why: "POSIT needs non-coplanar points (the object vectors from point 0 have rank < 3)",
    }
}

/// `cMo` by POSIT with point 0 as the reference point.
pub(super) fn posit(points: &Correspondences) -> Result<Pose> {
    let (image, object) = (&points.image, &points.object);
    let n = image.len();
    let (m0, x0) = (object[0], image[0]);
    let a = DMatrix::from_fn(n - 1, 3, |i, j| object[i + 1][j] - m0[j]);
    let svd = a.try_svd(true, true, f64::EPSILON, 1000).ok_or_else(degenerate)?;
    let sv = &svd.singular_values;
    if sv.min() <= 1e-9 * sv.max() {
        return Err(degenerate());
    }
    let b = svd.pseudo_inverse(0.0).map_err(|_| degenerate())?; // 3 × (n − 1)
    let mut eps = vec![0.0; n - 1];
    let (mut r_rows, mut z0) = (Mat3::identity(), 1.0);
    for _ in 0..MAX_ITERATIONS {
        let xp = DVector::from_fn(n - 1, |i, _| image[i + 1].x * (1.0 + eps[i]) - x0.x);
        let yp = DVector::from_fn(n - 1, |i, _| image[i + 1].y * (1.0 + eps[i]) - x0.y);
        let (i_vec, j_vec) = (&b * xp, &b * yp);
        let (i_vec, j_vec) = (Vec3::new(i_vec[0], i_vec[1], i_vec[2]), Vec3::new(j_vec[0], j_vec[1], j_vec[2]));
        let (ni, nj) = (i_vec.norm(), j_vec.norm());
        if !(ni > 0.0 && nj > 0.0 && ni.is_finite() && nj.is_finite()) {
            return Err(degenerate());
        }
        let (iu, ju) = (i_vec / ni, j_vec / nj);
        let k = iu.cross(&ju);
        let nk = k.norm();
        if nk == 0.0 || !nk.is_finite() {
            return Err(degenerate());
        }
        let k = k / nk;
        z0 = 1.0 / (ni * nj).sqrt();
        r_rows = Mat3::from_rows(&[iu.transpose(), ju.transpose(), k.transpose()]);
        let mut change: f64 = 0.0;
        for (i, e) in eps.iter_mut().enumerate() {
            let new = (object[i + 1] - m0).dot(&k) / z0;
            change = change.max((new - *e).abs());
            *e = new;
        }
        if change < 1e-12 {
            break;
        }
    }
    let r = nearest_rotation(&r_rows).ok_or_else(degenerate)?;
    let t = Vec3::new(x0.x, x0.y, 1.0) * z0 - r * m0;
    Ok(pose_from_parts(&t, &r))
}
