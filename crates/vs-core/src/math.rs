//! Fixed-size aliases, the skew matrix, scalar helpers and the validation of rotations and poses.
//!
//! Poses are [`Pose`] (`nalgebra::IsometryMatrix3<f64>`: a rotation matrix and a translation, as ViSP's
//! `vpHomogeneousMatrix`), named `a_from_b` after ViSP's `aMb`: `X_a = aMb · X_b`.

use crate::error::{Error, Result, check_finite};
use nalgebra::{IsometryMatrix3, Matrix3, Matrix4, Rotation3, SMatrix, Translation3, Vector3, Vector6};

/// A 2-vector.
pub type Vec2 = nalgebra::Vector2<f64>;
/// A 3-vector.
pub type Vec3 = Vector3<f64>;
/// A 6-vector: a twist `(v, ω)`, linear part first.
pub type Vec6 = Vector6<f64>;
/// A 3×3 matrix.
pub type Mat3 = Matrix3<f64>;
/// A 4×4 matrix.
pub type Mat4 = Matrix4<f64>;
/// A 6×6 matrix.
pub type Mat6 = nalgebra::Matrix6<f64>;
/// A `k × 6` interaction matrix.
pub type Interaction<const K: usize> = SMatrix<f64, K, 6>;
/// A rigid transform `a_from_b` (ViSP's `aMb`).
pub type Pose = IsometryMatrix3<f64>;

/// The skew-symmetric matrix `[v]×` with `[v]× w = v × w`.
///
/// ```
/// # use vs_core::math::{skew, Vec3};
/// let (a, b) = (Vec3::new(1.0, 2.0, 3.0), Vec3::new(-1.0, 0.5, 2.0));
/// assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-15);
/// ```
#[inline]
pub fn skew(v: &Vec3) -> Mat3 {
    Mat3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// [`skew`] of a caller's vector `v`, checked finite (a NaN would spread into every product with it).
pub fn try_skew(v: &Vec3) -> Result<Mat3> {
    check_finite("v", v.as_slice())?;
    Ok(skew(v))
}

/// `sin(x)/x`, exact at 0 and accurate to machine precision near it.
#[inline]
pub fn sinc(x: f64) -> f64 {
    sinc_with(x, || libm::sin(x))
}

/// `(1 − cos x)/x²`, accurate near 0.
#[inline]
pub fn one_minus_cos_over_sq(x: f64) -> f64 {
    one_minus_cos_over_sq_with(x, || libm::cos(x))
}

/// `(1 − sinc x)/x²`, accurate near 0.
#[inline]
pub fn one_minus_sinc_over_sq(x: f64) -> f64 {
    one_minus_sinc_over_sq_with(x, || libm::sin(x))
}

/// [`sinc`] with `sin x` given by `sin` (asked only where the series does not apply): a caller that needs
/// several of these coefficients of one angle evaluates `sin x` and `cos x` once (`libm::sincos`, bit for
/// bit `libm::sin` and `libm::cos` away from 0).
#[inline]
pub(crate) fn sinc_with(x: f64, sin: impl FnOnce() -> f64) -> f64 {
    if x.abs() < 1e-4 {
        let x2 = x * x;
        1.0 - x2 / 6.0 * (1.0 - x2 / 20.0)
    } else {
        sin() / x
    }
}

/// [`one_minus_cos_over_sq`] with `cos x` given by `cos` (as [`sinc_with`]).
#[inline]
pub(crate) fn one_minus_cos_over_sq_with(x: f64, cos: impl FnOnce() -> f64) -> f64 {
    if x.abs() < 1e-4 {
        let x2 = x * x;
        0.5 - x2 / 24.0 * (1.0 - x2 / 30.0)
    } else {
        (1.0 - cos()) / (x * x)
    }
}

/// [`one_minus_sinc_over_sq`] with `sin x` given by `sin` (as [`sinc_with`]).
#[inline]
pub(crate) fn one_minus_sinc_over_sq_with(x: f64, sin: impl FnOnce() -> f64) -> f64 {
    if x.abs() < 1e-3 {
        let x2 = x * x;
        1.0 / 6.0 - x2 / 120.0 * (1.0 - x2 / 42.0)
    } else {
        (1.0 - sin() / x) / (x * x)
    }
}

/// Wraps an angle to `(−π, π]`.
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    use core::f64::consts::{PI, TAU};
    if a > -PI && a <= PI {
        return a;
    }
    let r = a - TAU * libm::floor((a + PI) / TAU);
    // r is in [−π, π); move −π to π.
    if r <= -PI { r + TAU } else { r }
}

/// Checks that `r` is a rotation: `‖RᵀR − I‖_F ≤ 1e-6` and `det R > 0`, all entries finite.
pub fn rotation_from_matrix(input: &'static str, r: &Mat3) -> Result<Rotation3<f64>> {
    check_finite(input, r.as_slice())?;
    let orthogonality_error = (r.transpose() * r - Mat3::identity()).norm();
    let det = r.determinant();
    if orthogonality_error > 1e-6 || det <= 0.0 {
        return Err(Error::NotARotation { input, orthogonality_error, det });
    }
    Ok(Rotation3::from_matrix_unchecked(*r))
}

/// Checks that `m` is a rigid transform (rotation block, finite translation, last row `[0 0 0 1]`)
/// and returns it as a [`Pose`].
///
/// ```
/// # use vs_core::math::{pose_from_matrix, Mat4};
/// let mut m = Mat4::identity();
/// m[(3, 0)] = 0.5;
/// assert!(pose_from_matrix("cMo", &m).is_err());
/// ```
pub fn pose_from_matrix(input: &'static str, m: &Mat4) -> Result<Pose> {
    check_finite(input, m.as_slice())?;
    let last_row = [m[(3, 0)], m[(3, 1)], m[(3, 2)], m[(3, 3)]];
    if last_row != [0.0, 0.0, 0.0, 1.0] {
        return Err(Error::NotRigidTransform { input, last_row });
    }
    let r = rotation_from_matrix(input, &m.fixed_view::<3, 3>(0, 0).into_owned())?;
    let t = Vec3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]);
    Ok(pose_from_parts(&t, &r))
}

/// Builds a pose from a translation and a rotation.
#[inline]
pub fn pose_from_parts(t: &Vec3, r: &Rotation3<f64>) -> Pose {
    IsometryMatrix3::from_parts(Translation3::from(*t), *r)
}
