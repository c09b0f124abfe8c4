//! The SE(3) exponential of a constant twist and its inverse (ViSP's `vpExponentialMap`).

use crate::error::{Error, Result, check_finite};
use crate::math::{
    Mat3, Pose, Vec3, Vec6, one_minus_cos_over_sq, one_minus_cos_over_sq_with, one_minus_sinc_over_sq_with,
    pose_from_parts, sinc, sinc_with, skew,
};
use crate::theta_u::{rodrigues, theta_u, try_rotation};

/// The displacement `c(t)Mc(t+dt)` of a frame moving for `dt` with the constant twist `v = (v, ω)`
/// expressed in that frame (ViSP's `vpExponentialMap::direct`). A camera integrates as
/// `wMc ← wMc · exp_se3(v, dt)`.
///
/// ```
/// # use vs_core::se3::{exp_se3, log_se3};
/// # use vs_core::math::Vec6;
/// let v = Vec6::new(0.1, -0.2, 0.3, 0.4, 0.5, -0.6);
/// assert!((log_se3(&exp_se3(&v, 0.5), 0.5) - v).norm() < 1e-14);
/// ```
pub fn exp_se3(v: &Vec6, dt: f64) -> Pose {
    let u: Vec3 = v.fixed_rows::<3>(3) * dt;
    let p: Vec3 = v.fixed_rows::<3>(0) * dt;
    let theta = u.norm();
    let k = skew(&u);
    // sin θ and cos θ once for the three coefficients (each is bit for bit the one of its own function).
    let (sin, cos) = libm::sincos(theta);
    let (a, b, c) = (
        sinc_with(theta, || sin),
        one_minus_cos_over_sq_with(theta, || cos),
        one_minus_sinc_over_sq_with(theta, || sin),
    );
    // t = (I + (1 − cos θ)/θ² [u]× + (1 − sinc θ)/θ² [u]×²) v dt  (V of the exponential).
    let t = p + b * (k * p) + c * (k * (k * p));
    pose_from_parts(&t, &rodrigues(&k, a, b))
}

/// [`exp_se3`] of a user's twist: `v` and `dt` finite, and a finite displacement (a huge `v dt` overflows).
pub fn try_exp_se3(v: &Vec6, dt: f64) -> Result<Pose> {
    check_finite("twist v", v.as_slice())?;
    check_finite("dt", &[dt])?;
    let u: Vec3 = v.fixed_rows::<3>(3) * dt;
    check_finite("twist v (ω dt overflows)", u.as_slice())?;
    if try_rotation(&u).is_err() {
        return Err(Error::OutOfRange { input: "twist v", why: "‖ω dt‖ must be ≤ 1e15 rad", value: u.norm() });
    }
    let m = exp_se3(v, dt);
    check_finite("exp_se3(v, dt) (overflow: v dt too large)", m.to_homogeneous().as_slice())?;
    Ok(m)
}

/// [`log_se3`] with `dt` checked: finite and `> 0`.
pub fn try_log_se3(m: &Pose, dt: f64) -> Result<Vec6> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::OutOfRange { input: "dt", why: "must be finite and > 0", value: dt });
    }
    Ok(log_se3(m, dt))
}

/// The twist `v` that moves a frame by `m` in `dt` (the principal logarithm: rotation angle ≤ π),
/// ViSP's `vpExponentialMap::inverse`.
pub fn log_se3(m: &Pose, dt: f64) -> Vec6 {
    let u = theta_u(&m.rotation);
    let theta = u.norm();
    let k = skew(&u);
    // V⁻¹ = I − ½[u]× + (1 − (θ/2) cot(θ/2))/θ² [u]×²  ;  with sinc: (1 − sinc θ / (2 (1−cos θ)/θ²))/θ².
    let c = if theta < 1e-3 {
        1.0 / 12.0 + theta * theta / 720.0
    } else {
        (1.0 - sinc(theta) / (2.0 * one_minus_cos_over_sq(theta))) / (theta * theta)
    };
    let v_inv = Mat3::identity() - 0.5 * k + c * k * k;
    let p = v_inv * m.translation.vector;
    let mut out = Vec6::zeros();
    out.fixed_rows_mut::<3>(0).copy_from(&(p / dt));
    out.fixed_rows_mut::<3>(3).copy_from(&(u / dt));
    out
}
