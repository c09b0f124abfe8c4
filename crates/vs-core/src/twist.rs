//! Velocity and force twist transforms between frames [6.6].

use crate::math::{Mat6, Pose, skew};

/// The velocity twist transform `aVb = [aRb, [atb]× aRb; 0, aRb]` [6.6]: maps a twist `(v, ω)` expressed
/// in frame `b` (at b's origin) to the same motion expressed in frame `a` (ViSP's `vpVelocityTwistMatrix`).
///
/// ```
/// # use vs_core::{twist::velocity_twist, math::{Pose, Vec6}};
/// let a_from_b = Pose::new(nalgebra::Vector3::new(0.1, 0.2, 0.3), nalgebra::Vector3::new(0.0, 0.0, 1.0));
/// let v_b = Vec6::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0);
/// let v_a = velocity_twist(&a_from_b) * v_b;
/// assert!((v_a[5] - 1.0).abs() < 1e-15);
/// ```
pub fn velocity_twist(a_from_b: &Pose) -> Mat6 {
    let r = a_from_b.rotation.matrix();
    let tr = skew(&a_from_b.translation.vector) * r;
    let mut m = Mat6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&tr);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
    m
}

/// The force twist transform `aFb = [aRb, 0; [atb]× aRb, aRb]` (ViSP's `vpForceTwistMatrix`): maps a wrench
/// `(f, τ)` from frame `b` to frame `a`. It is `aVb⁻ᵀ`.
pub fn force_twist(a_from_b: &Pose) -> Mat6 {
    let r = a_from_b.rotation.matrix();
    let tr = skew(&a_from_b.translation.vector) * r;
    let mut m = Mat6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&tr);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
    m
}
