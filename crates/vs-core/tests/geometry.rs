//! θu over its whole range, L_ω and its closed-form inverse, the SE(3) exponential and logarithm, and the
//! validation of rotations and poses.

mod common;
use common::*;
use core::f64::consts::PI;
use proptest::prelude::*;
use vs_core::Error;
use vs_core::math::{Mat3, Mat4, Pose, Vec3, Vec6, pose_from_matrix, rotation_from_matrix, skew, wrap_angle};
use vs_core::se3::{exp_se3, log_se3};
use vs_core::theta_u::{RotationKind, l_omega, l_omega_inverse, rotation, theta_u};

fn axis() -> impl Strategy<Value = Vec3> {
    dir_strategy(1e-3).prop_map(|u| u.normalize())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn theta_u_round_trip_over_the_whole_range(u in axis(), theta in 0.0..(PI - 1e-6)) {
        let tu = u * theta;
        let r = rotation(&tu);
        let back = theta_u(&r);
        prop_assert!((rotation(&back).matrix() - r.matrix()).abs().max() < 1e-14);
        prop_assert!((back - tu).norm() < 1e-9, "θ = {theta}: |Δθu| = {:e}", (back - tu).norm());
    }

    #[test]
    fn theta_u_near_zero(u in axis(), e in -14.0..-2.0f64) {
        let tu = u * 10f64.powf(e);
        let back = theta_u(&rotation(&tu));
        prop_assert!((back - tu).norm() <= 1e-15 + 1e-12 * tu.norm());
    }

    #[test]
    fn theta_u_near_pi(u in axis(), e in -9.0..-1.0f64) {
        let tu = u * (PI - 10f64.powf(e));
        let r = rotation(&tu);
        let back = theta_u(&r);
        prop_assert!((rotation(&back).matrix() - r.matrix()).abs().max() < 1e-14);
        prop_assert!((back.norm() - tu.norm()).abs() < 1e-9);
    }

    #[test]
    fn l_omega_inverse_is_the_inverse(u in axis(), theta in 0.0..3.1f64) {
        let tu = u * theta;
        for kind in [RotationKind::CdRc, RotationKind::CRcd] {
            let prod = l_omega(&tu, kind) * l_omega_inverse(&tu, kind);
            prop_assert!((prod - Mat3::identity()).abs().max() < 1e-12);
        }
        // [6.48]: L_ω⁻¹ θu = θu (the sign follows the kind).
        prop_assert!((l_omega_inverse(&tu, RotationKind::CdRc) * tu - tu).norm() < 1e-14);
        prop_assert!((l_omega_inverse(&tu, RotationKind::CRcd) * tu + tu).norm() < 1e-14);
        prop_assert!((l_omega(&tu, RotationKind::CdRc) * tu - tu).norm() < 1e-14);
    }

    #[test]
    fn exp_log_round_trip(v in twist_strategy(2.0), dt in 0.01..1.0f64) {
        prop_assume!(v.fixed_rows::<3>(3).norm() * dt < PI - 1e-3);
        let m = exp_se3(&v, dt);
        prop_assert!((log_se3(&m, dt) - v).norm() < 1e-10 * (1.0 + v.norm()));
        // exp(v, dt) = exp(v dt, 1) and exp(−v) = exp(v)⁻¹.
        prop_assert!((exp_se3(&(v * dt), 1.0).to_homogeneous() - m.to_homogeneous()).abs().max() < 1e-14);
        prop_assert!(((exp_se3(&-v, dt) * m).to_homogeneous() - Mat4::identity()).abs().max() < 1e-14);
    }

    #[test]
    fn wrap_angle_lands_in_half_open_interval(a in -100.0..100.0f64) {
        let w = wrap_angle(a);
        prop_assert!(w > -PI && w <= PI);
        prop_assert!((libm::sin(w) - libm::sin(a)).abs() < 1e-12 && (libm::cos(w) - libm::cos(a)).abs() < 1e-12);
    }
}

#[test]
fn theta_exactly_pi_has_an_answer_with_the_largest_component_positive() {
    for u in [Vec3::x(), Vec3::y(), Vec3::z(), Vec3::new(-1.0, 2.0, -0.5).normalize()] {
        // R = 2uuᵀ − I exactly.
        let r = rotation_from_matrix("R", &(2.0 * u * u.transpose() - Mat3::identity())).unwrap();
        let tu = theta_u(&r);
        let k = tu.iamax();
        assert!(tu[k] > 0.0);
        assert!((tu.norm() - PI).abs() < 1e-12);
        assert!((tu.normalize().dot(&u).abs() - 1.0).abs() < 1e-12);
        assert!((rotation(&tu).matrix() - r.matrix()).abs().max() < 1e-14);
    }
}

#[test]
fn exp_of_a_pure_translation_and_a_pure_rotation() {
    let m = exp_se3(&Vec6::new(1.0, 2.0, 3.0, 0.0, 0.0, 0.0), 0.5);
    assert_eq!(m.translation.vector, Vec3::new(0.5, 1.0, 1.5));
    // A rotation about z at a point: the screw (v = −ω × p, ω) leaves p fixed.
    let p = Vec3::new(0.3, -0.2, 0.1);
    let w = Vec3::new(0.0, 0.0, 1.0);
    let v = -w.cross(&p);
    let m = exp_se3(&Vec6::new(v.x, v.y, v.z, w.x, w.y, w.z), 1.3);
    assert!((m * nalgebra::Point3::from(p) - nalgebra::Point3::from(p)).norm() < 1e-15);
}

#[test]
fn skew_is_the_cross_product() {
    let a = Vec3::new(0.3, -1.0, 2.0);
    let s = skew(&a);
    assert_eq!(s, -s.transpose());
    assert!((s * Vec3::new(1.0, 2.0, 3.0) - a.cross(&Vec3::new(1.0, 2.0, 3.0))).norm() < 1e-15);
}

#[test]
fn bad_rotations_and_poses_are_typed_errors() {
    let mut r = Mat3::identity();
    r[(0, 0)] = 1.01;
    assert!(matches!(rotation_from_matrix("R", &r), Err(Error::NotARotation { .. })));
    let reflection = Mat3::from_diagonal(&Vec3::new(1.0, 1.0, -1.0));
    let err = rotation_from_matrix("cRo", &reflection).unwrap_err();
    assert!(err.to_string().contains("cRo") && err.to_string().contains("det"), "{err}");
    let mut m = Mat4::identity();
    m[(1, 3)] = f64::NAN;
    assert!(matches!(pose_from_matrix("cMo", &m), Err(Error::NonFinite { input: "cMo", .. })));
    let mut m = Mat4::identity();
    m[(3, 2)] = 1e-3;
    let err = pose_from_matrix("cMo", &m).unwrap_err();
    assert!(matches!(err, Error::NotRigidTransform { .. }));
    assert!(err.to_string().contains("[0, 0, 0, 1]"), "{err}");
    let ok = pose_from_matrix("cMo", &Pose::identity().to_homogeneous());
    assert!(ok.is_ok());
}

/// `exp_se3` evaluates `sin θ` and `cos θ` once; it stays bit for bit the composition of the public pieces
/// (`rotation`, the coefficient functions, each with its own `sin`/`cos`), over angles from 0 through the
/// series thresholds (1e-4, 1e-3), π/4 and far beyond (argument reduction).
#[test]
fn exp_se3_is_bit_for_bit_its_composition() {
    use vs_core::math::{one_minus_cos_over_sq, one_minus_sinc_over_sq, pose_from_parts};
    let reference = |v: &Vec6, dt: f64| {
        let u: Vec3 = v.fixed_rows::<3>(3) * dt;
        let p: Vec3 = v.fixed_rows::<3>(0) * dt;
        let (theta, k) = (u.norm(), skew(&u));
        let t = p + one_minus_cos_over_sq(theta) * (k * p) + one_minus_sinc_over_sq(theta) * (k * (k * p));
        pose_from_parts(&t, &rotation(&u))
    };
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut uniform = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut angles = vec![0.0, 1e-4, 1e-3, std::f64::consts::FRAC_PI_4, PI, 1e6];
    angles.extend((0..400).map(|i| 10f64.powf(-6.0 + 12.0 * i as f64 / 400.0)));
    for (i, &theta) in angles.iter().enumerate() {
        let axis = Vec3::new(uniform(), uniform(), uniform()).normalize();
        let scale = if i % 3 == 0 { 1.0 } else { 1.0 + 1e-12 * uniform() };
        let w = axis * theta * scale;
        let v = Vec6::new(uniform(), uniform(), uniform(), w.x, w.y, w.z);
        let (a, b) = (exp_se3(&v, 1.0).to_homogeneous(), reference(&v, 1.0).to_homogeneous());
        let bits = |m: &nalgebra::Matrix4<f64>| m.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a), bits(&b), "θ = {theta:e}");
    }
}
