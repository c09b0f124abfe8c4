//! The direct linear transform of the `3 × 4` projection matrix `P ∝ [R | t]` from `n ≥ 6` non-coplanar points,
//! with Hartley's normalization [HAR 03, §7.1, §4.4.4], and Hartley normalization shared with the homography.

use super::{Correspondences, nearest_rotation};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, Matrix3x4, Matrix4};
use vs_core::math::{Mat3, Pose, Vec2, Vec3, pose_from_parts};

/// The smallest singular vector of `a` (rows padded with zeros to a square system when `a` is wide), and the
/// ratio of the second smallest singular value to the largest (`0` for a null space of dimension > 1).
pub(super) fn null_vector(mut a: DMatrix<f64>, input: &'static str) -> Result<(Vec<f64>, f64)> {
    let cols = a.ncols();
    if a.nrows() < cols {
        a = a.resize_vertically(cols, 0.0);
    }
    let failed = || Error::DegenerateConfiguration { input, why: "the SVD of the linear system did not converge" };
    let svd = a.try_svd(false, true, f64::EPSILON, 1000).ok_or_else(failed)?;
    let v_t = svd.v_t.ok_or_else(failed)?;
    let s = svd.singular_values.as_slice(); // descending
    let second_smallest = cols.checked_sub(2).and_then(|k| s.get(k));
    let gap = match (s.first(), second_smallest) {
        (Some(&largest), Some(&second_smallest)) if largest > 0.0 => second_smallest / largest,
        _ => 0.0,
    };
    let smallest = v_t.row_iter().last().ok_or_else(failed)?;
    Ok((smallest.iter().copied().collect(), gap))
}

/// Hartley's similarity for 2-D points: centroid to the origin, mean distance `√2` [HAR 03, §4.4.4].
pub(super) fn normalize_2d(points: &[Vec2]) -> Mat3 {
    let n = points.len() as f64;
    let c = points.iter().fold(Vec2::zeros(), |a, p| a + p) / n;
    let d = points.iter().map(|p| (p - c).norm()).sum::<f64>() / n;
    let s = if d > 0.0 { core::f64::consts::SQRT_2 / d } else { 1.0 };
    Mat3::new(s, 0.0, -s * c.x, 0.0, s, -s * c.y, 0.0, 0.0, 1.0)
}

/// Hartley's similarity for 3-D points: centroid to the origin, mean distance `√3`.
fn normalize_3d(points: &[Vec3]) -> Matrix4<f64> {
    let n = points.len() as f64;
    let c = points.iter().fold(Vec3::zeros(), |a, p| a + p) / n;
    let d = points.iter().map(|p| (p - c).norm()).sum::<f64>() / n;
    let s = if d > 0.0 { 3f64.sqrt() / d } else { 1.0 };
    let mut m = Matrix4::identity() * s;
    m.m44 = 1.0;
    m.fixed_view_mut::<3, 1>(0, 3).copy_from(&(-s * c));
    m
}

/// `cMo` from the DLT of `P = [R | t]` (normalized coordinates: `K = I`), its left block projected on SO(3).
pub(super) fn dlt(points: &Correspondences) -> Result<Pose> {
    let (image, object) = (&points.image, &points.object);
    let t_img = normalize_2d(image);
    let t_obj = normalize_3d(object);
    // Two rows per point, `(P̂ᵀ, 0, −x P̂ᵀ)` and `(0, P̂ᵀ, −y P̂ᵀ)`.
    let rows = image.iter().zip(object).flat_map(|(x, p)| {
        let xh = t_img * Vec3::new(x.x, x.y, 1.0);
        let ph = t_obj * nalgebra::Vector4::new(p.x, p.y, p.z, 1.0);
        let (u, w) = (-xh.x * ph, -xh.y * ph);
        #[rustfmt::skip]
        let rows = [
            ph.x, ph.y, ph.z, ph.w, 0.0, 0.0, 0.0, 0.0, u.x, u.y, u.z, u.w,
            0.0, 0.0, 0.0, 0.0, ph.x, ph.y, ph.z, ph.w, w.x, w.y, w.z, w.w,
        ];
        rows
    });
    let a = DMatrix::from_row_iterator(image.len().saturating_mul(2), 12, rows);
    let (v, gap) = null_vector(a, "point correspondences")?;
    if gap < 1e-10 {
        return Err(Error::DegenerateConfiguration {
            input: "point correspondences",
            why: "the DLT system has more than one solution (points and camera centre on a critical surface)",
        });
    }
    let p_hat = Matrix3x4::from_row_slice(&v);
    let inv_img = t_img
        .try_inverse()
        .ok_or(Error::DegenerateConfiguration { input: "image points", why: "they all coincide" })?;
    let mut p = inv_img * p_hat * t_obj;
    let mut m: Mat3 = p.fixed_view::<3, 3>(0, 0).into_owned();
    if m.determinant() < 0.0 {
        p = -p;
        m = -m;
    }
    let not_a_pose = || Error::DegenerateConfiguration {
        input: "point correspondences",
        why: "the DLT projection matrix has a singular left 3 × 3 block",
    };
    let sv = m.try_svd(false, false, f64::EPSILON, 1000).ok_or_else(not_a_pose)?.singular_values;
    let scale = sv.sum() / 3.0;
    if sv.min() <= 1e-12 * sv.max() || !scale.is_finite() {
        return Err(not_a_pose());
    }
    let r = nearest_rotation(&m).ok_or_else(not_a_pose)?;
    let t: Vec3 = p.column(3) / scale;
    Ok(pose_from_parts(&t, &r))
}
