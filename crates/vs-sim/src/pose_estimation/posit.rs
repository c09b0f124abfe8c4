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
    let (Some((&m0, object)), Some((&x0, image))) = (object.split_first(), image.split_first()) else {
        return Err(degenerate());
    };
    // The object vectors from point 0 (rows) and the image points after point 0.
    let a = DMatrix::from_row_iterator(object.len(), 3, object.iter().flat_map(|p| <[f64; 3]>::from(p - m0)));
    let svd = a.try_svd(true, true, f64::EPSILON, 1000).ok_or_else(degenerate)?;
    let sv = &svd.singular_values;
    if sv.min() <= 1e-9 * sv.max() {
        return Err(degenerate());
    }
    let b = svd.pseudo_inverse(0.0).map_err(|_| degenerate())?; // 3 × (n − 1)
    let mut eps = vec![0.0; object.len()];
    let (mut r_rows, mut z0) = (Mat3::identity(), 1.0);
    for _ in 0..MAX_ITERATIONS {
        let xp = DVector::from_iterator(eps.len(), image.iter().zip(&eps).map(|(m, e)| m.x * (1.0 + e) - x0.x));
        let yp = DVector::from_iterator(eps.len(), image.iter().zip(&eps).map(|(m, e)| m.y * (1.0 + e) - x0.y));
        let (i_vec, j_vec) = (&b * xp, &b * yp);
        let (&[i0, i1, i2], &[j0, j1, j2]) = (i_vec.as_slice(), j_vec.as_slice()) else {
            return Err(degenerate());
        };
        let (i_vec, j_vec) = (Vec3::new(i0, i1, i2), Vec3::new(j0, j1, j2));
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
        for (e, p) in eps.iter_mut().zip(object) {
            let new = (p - m0).dot(&k) / z0;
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
