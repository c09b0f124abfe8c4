//! The plane-to-image homography by normalized DLT [HAR 03, Alg. 4.2] and its decomposition into the two poses
//! of the planar ambiguity by IPPE [COL 14].
//!
//! IPPE: with the model plane's origin at the centroid `u₀ = 0`, its image `v` and the Jacobian `J` of the
//! homography at `u₀` satisfy `J = (1/t_z) [I₂ | −v] R_{:,0:2}`. Writing `R = R_v R̃` with `R_v e₃ ∝ (v, 1)`,
//! `J = (1/t_z) B R̃_{0:2,0:2}` with `B = [I₂ | −v] R_v[:, 0:2]`; the upper-left `2 × 2` block of a rotation has
//! largest singular value 1, so `γ = σ_max(B⁻¹J) = 1/t_z` and `R̃_{0:2,0:2} = B⁻¹J/γ`. The third row of `R̃`'s
//! first two columns follows from unit norm and orthogonality up to one common sign: the two candidates.

use super::dlt::{normalize_2d, null_vector};
use super::{Correspondences, nearest_rotation, translation_given_rotation};
use crate::error::{Error, Result};
use nalgebra::{DMatrix, Matrix2, Matrix2x3, Point3, Rotation3};
use vs_core::math::{Mat3, Pose, Vec2, Vec3, pose_from_parts};
use vs_core::theta_u::rotation;

fn collinear_image() -> Error {
    Error::DegenerateConfiguration {
        input: "image points",
        why: "the homography is not unique: the image points are collinear (the camera centre lies in the object plane)",
    }
}

/// The homography `H` (`x ∝ H (a, b, 1)`) from plane coordinates to normalized image points.
fn homography(plane: &[Vec2], image: &[Vec2]) -> Result<Mat3> {
    let t_plane = normalize_2d(plane);
    let t_img = normalize_2d(image);
    // Two rows per point, `(ûᵀ, 0, −x ûᵀ)` and `(0, ûᵀ, −y ûᵀ)`.
    let rows = plane.iter().zip(image).flat_map(|(u, x)| {
        let uh = t_plane * Vec3::new(u.x, u.y, 1.0);
        let xh = t_img * Vec3::new(x.x, x.y, 1.0);
        let (p, q) = (-xh.x * uh, -xh.y * uh);
        #[rustfmt::skip]
        let rows = [
            uh.x, uh.y, uh.z, 0.0, 0.0, 0.0, p.x, p.y, p.z,
            0.0, 0.0, 0.0, uh.x, uh.y, uh.z, q.x, q.y, q.z,
        ];
        rows
    });
    let a = DMatrix::from_row_iterator(plane.len().saturating_mul(2), 9, rows);
    let (h, gap) = null_vector(a, "point correspondences")?;
    if gap < 1e-10 {
        return Err(collinear_image());
    }
    let h_hat = Mat3::from_row_slice(&h);
    let inv_img = t_img.try_inverse().ok_or_else(collinear_image)?;
    Ok(inv_img * h_hat * t_plane)
}

/// The two rotations `cRp` of IPPE from the image `v` of the plane origin and the Jacobian `J` there.
fn ippe_rotations(v: &Vec2, j: &Matrix2<f64>) -> Option<[Rotation3<f64>; 2]> {
    // R_v: the rotation taking e₃ to (v, 1)/‖(v, 1)‖, about e₃ × (v, 1).
    let t = v.norm();
    let r_v = if t > 0.0 { rotation(&(Vec3::new(-v.y, v.x, 0.0) * (t.atan() / t))) } else { Rotation3::identity() };
    let r_v = r_v.matrix();
    let b: Matrix2<f64> = Matrix2x3::new(1.0, 0.0, -v.x, 0.0, 1.0, -v.y) * r_v.fixed_view::<3, 2>(0, 0);
    let a = b.try_inverse()? * j;
    let gamma = a.try_svd(false, false, f64::EPSILON, 1000)?.singular_values.max();
    if !(gamma > 1e-300 && gamma.is_finite()) {
        return None;
    }
    let rt = a / gamma;
    let b0 = (1.0 - rt.m11.powi(2) - rt.m21.powi(2)).max(0.0).sqrt();
    let mut b1 = (1.0 - rt.m12.powi(2) - rt.m22.powi(2)).max(0.0).sqrt();
    if rt.m11 * rt.m12 + rt.m21 * rt.m22 > 0.0 {
        b1 = -b1;
    }
    let candidate = |sign: f64| {
        let c0 = Vec3::new(rt.m11, rt.m21, sign * b0);
        let c1 = Vec3::new(rt.m12, rt.m22, sign * b1);
        let r_tilde = Mat3::from_columns(&[c0, c1, c0.cross(&c1)]);
        nearest_rotation(&(r_v * r_tilde))
    };
    Some([candidate(1.0)?, candidate(-1.0)?])
}

/// The two IPPE poses `cMo` of the correspondences' best-fit plane (exact for coplanar points, a start for
/// nearly coplanar ones).
pub(super) fn planar_poses(points: &Correspondences) -> Result<[Pose; 2]> {
    let p_from_o = points.o_from_plane.inverse();
    let plane: Vec<Vec2> = points
        .object
        .iter()
        .map(|p| {
            let q = p_from_o * Point3::from(*p);
            Vec2::new(q.x, q.y)
        })
        .collect();
    let h = homography(&plane, &points.image)?;
    if h.m33.abs() <= 1e-12 * h.norm() {
        return Err(Error::DegenerateConfiguration {
            input: "image points",
            why: "the plane's centroid projects to infinity (it lies in the camera's focal plane)",
        });
    }
    let h = h / h.m33;
    let v = Vec2::new(h.m13, h.m23);
    let j = Matrix2::new(h.m11 - h.m31 * v.x, h.m12 - h.m32 * v.x, h.m21 - h.m31 * v.y, h.m22 - h.m32 * v.y);
    let rotations = ippe_rotations(&v, &j).ok_or_else(collinear_image)?;
    let plane3: Vec<Vec3> = plane.iter().map(|u| Vec3::new(u.x, u.y, 0.0)).collect();
    let mut poses = [Pose::identity(); 2];
    for (pose, r) in poses.iter_mut().zip(&rotations) {
        let t = translation_given_rotation(&points.image, &plane3, r).ok_or_else(collinear_image)?;
        *pose = pose_from_parts(&t, r) * p_from_o;
    }
    Ok(poses)
}
