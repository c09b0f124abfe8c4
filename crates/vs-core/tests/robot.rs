//! The robot side: the five configurations, control in joint space (also with fewer than 6 joints) and
//! velocity limits that keep the direction.

use nalgebra::{DMatrix, DVector, Point3, SMatrix, SVector};
use vs_core::Error;
use vs_core::features::{Select, point::Point};
use vs_core::gain::Gain;
use vs_core::law::{InteractionSource, Servo};
use vs_core::limits::scale_to_limits;
use vs_core::math::{Mat6, Pose, Vec3, Vec6, pose_from_parts};
#[cfg(feature = "serde")]
use vs_core::robot::JointServoState;
use vs_core::robot::{Configuration, JointInversion, JointServo};
use vs_core::stack::Stack;
use vs_core::theta_u::rotation;
use vs_core::twist::velocity_twist;

const SQUARE: [[f64; 3]; 4] = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]];

fn pose(t: [f64; 3], tu: [f64; 3]) -> Pose {
    pose_from_parts(&Vec3::from(t), &rotation(&Vec3::from(tu)))
}

fn stack() -> Stack<8> {
    let (c, cd) = (pose([0.05, -0.03, 0.7], [0.2, -0.1, 0.3]), pose([0.0, 0.0, 0.5], [0.0; 3]));
    let mut s = Stack::<8>::new();
    for p in &SQUARE {
        let q = Point3::new(p[0], p[1], p[2]);
        let cur = Point::from_camera_point(&(c * q).coords).unwrap();
        let des = Point::from_camera_point(&(cd * q).coords).unwrap();
        s.push(&cur, &des, Select::ALL).unwrap();
    }
    s
}

/// A 6-joint Jacobian (invertible) and a 4-joint one (vx, vy, vz, ωz of the end effector, SCARA-like).
fn jacobians() -> (SMatrix<f64, 6, 6>, SMatrix<f64, 6, 4>) {
    let j6 = SMatrix::<f64, 6, 6>::from_fn(
        |i, j| if i == j { 1.0 + 0.1 * i as f64 } else { 0.05 * ((i * 3 + j) % 5) as f64 },
    );
    let mut j4 = SMatrix::<f64, 6, 4>::zeros();
    j4[(0, 0)] = 1.0;
    j4[(1, 1)] = 1.0;
    j4[(2, 2)] = 1.0;
    j4[(5, 3)] = 1.0;
    j4[(0, 3)] = 0.2; // the wrist offset
    (j6, j4)
}

#[test]
fn camera_velocity_configuration_is_the_servo() {
    let s = stack();
    let mut servo = Servo::<8>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current);
    let mut joint = JointServo::<8, 6>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current).unwrap();
    let v = servo.step(&s).unwrap();
    let q = joint.step(&s, &Configuration::CameraVelocity).unwrap();
    assert!((v - q).amax() < 1e-12);
    assert_eq!(joint.rank(), 6);
    let mut bad = JointServo::<8, 4>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current).unwrap();
    assert!(matches!(
        bad.step(&s, &Configuration::CameraVelocity),
        Err(Error::SizeMismatch { expected: 6, got: 4, .. })
    ));
}

#[test]
fn eye_in_hand_joint_velocities_produce_the_camera_twist() {
    // With 6 joints and an invertible J: cVe eJe q̇ = v, the camera law's twist.
    let s = stack();
    let (j6, _) = jacobians();
    let c_from_e = pose([0.0, 0.05, 0.1], [0.0, 0.0, 1.2]);
    let cfg = Configuration::EyeInHand { c_v_e: velocity_twist(&c_from_e), e_j_e: j6 };
    let v = Servo::<8>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current).step(&s).unwrap();
    let mut joint = JointServo::<8, 6>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current).unwrap();
    let q = joint.step(&s, &cfg).unwrap();
    assert!((velocity_twist(&c_from_e) * j6 * q - v).amax() < 1e-12);
    // Eye-to-hand: the same matrices with the sign flipped give the opposite joint velocities [6.9]–[6.11].
    let cfg2 = Configuration::EyeToHand { c_v_e: velocity_twist(&c_from_e), e_j_e: j6 };
    assert!(cfg2.is_eye_to_hand() && !cfg.is_eye_to_hand());
    let q2 = joint.step(&s, &cfg2).unwrap();
    assert!((q2 + q).amax() < 1e-12);
    // The three eye-to-hand forms agree when cVe = cVf fVe and fJe = fVe eJe.
    let (c_from_f, f_from_e) = (pose([0.3, 0.0, 1.0], [2.0, 0.1, 0.0]), pose([0.1, 0.2, 0.3], [0.0, 0.4, 0.2]));
    let (c_v_f, f_v_e) = (velocity_twist(&c_from_f), velocity_twist(&f_from_e));
    let a =
        joint.step(&s, &Configuration::EyeToHand { c_v_e: velocity_twist(&(c_from_f * f_from_e)), e_j_e: j6 }).unwrap();
    let b = joint.step(&s, &Configuration::EyeToHandFixedFrame { c_v_f, f_v_e, e_j_e: j6 }).unwrap();
    let c = joint.step(&s, &Configuration::EyeToHandBaseJacobian { c_v_f, f_j_e: f_v_e * j6 }).unwrap();
    assert!((a - b).amax() < 1e-10 && (a - c).amax() < 1e-10);
}

#[test]
fn fewer_than_six_joints() {
    let s = stack();
    let (_, j4) = jacobians();
    let cfg = Configuration::EyeInHand { c_v_e: Mat6::identity(), e_j_e: j4 };
    let mut joint = JointServo::<8, 4>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current).unwrap();
    let q = joint.step(&s, &cfg).unwrap();
    assert_eq!(joint.rank(), 4);
    // q̇ = −λ (L M)⁺ e.
    let j = s.interaction_full() * j4;
    let jd = DMatrix::from_column_slice(8, 4, j.as_slice());
    let want = -0.5 * jd.pseudo_inverse(1e-12).unwrap() * DVector::from_column_slice(s.error_full().as_slice());
    assert!((DVector::from_column_slice(q.as_slice()) - want).amax() < 1e-12);
    // Desired and mean interaction work too.
    for source in [InteractionSource::Desired, InteractionSource::Mean] {
        let mut js = JointServo::<8, 4>::new(Gain::constant(0.5).unwrap(), source).unwrap();
        assert!(js.step(&s, &cfg).unwrap().iter().all(|x| x.is_finite()));
    }
    let mut user = JointServo::<8, 4>::new(Gain::constant(0.5).unwrap(), InteractionSource::UserDefined).unwrap();
    assert!(matches!(user.step(&s, &cfg), Err(Error::NotSet { .. })));
    user.set_user_interaction(&s.interaction_full(), 8).unwrap();
    assert!((user.step(&s, &cfg).unwrap() - q).amax() < 1e-15);
}

#[test]
fn velocity_limits_keep_the_direction() {
    let v = Vec6::new(2.0, -0.5, 0.25, 0.0, 4.0, -1.0);
    let limits = Vec6::new(1.0, 1.0, 1.0, 1.0, 1.0, f64::INFINITY);
    let (w, k) = scale_to_limits(&v, &limits).unwrap();
    assert_eq!(k, 0.25);
    assert!((w - v * 0.25).amax() < 1e-15);
    assert!(w.iter().zip(limits.iter()).all(|(x, l)| x.abs() <= *l));
    let (w, k) = scale_to_limits(&(v * 0.1), &Vec6::repeat(1.0)).unwrap();
    assert_eq!((k, w), (1.0, v * 0.1));
    for bad in [0.0, -1.0, f64::NAN] {
        assert!(scale_to_limits(&v, &Vec6::repeat(bad)).is_err());
    }
    assert!(scale_to_limits(&Vec6::repeat(f64::NAN), &Vec6::repeat(1.0)).is_err());
    // In the servos.
    let s = stack();
    let mut servo = Servo::<8>::new(Gain::constant(5.0).unwrap(), InteractionSource::Current)
        .with_velocity_limits(Vec6::repeat(0.1))
        .unwrap();
    let v = servo.step(&s).unwrap();
    let k = servo.diagnostics().velocity_scale;
    assert!(k < 1.0 && v.amax() <= 0.1 + 1e-15);
    assert!((v - (-5.0 * k) * servo.e1()).amax() < 1e-15);
    let mut joint = JointServo::<8, 4>::new(Gain::constant(5.0).unwrap(), InteractionSource::Current)
        .unwrap()
        .with_limits(SVector::<f64, 4>::repeat(0.05))
        .unwrap();
    let (_, j4) = jacobians();
    let q = joint.step(&s, &Configuration::EyeInHand { c_v_e: Mat6::identity(), e_j_e: j4 }).unwrap();
    assert!(joint.scale() < 1.0 && q.amax() <= 0.05 + 1e-15);
    assert!((q + 5.0 * joint.scale() * joint.e1()).amax() < 1e-15);
}

/// The adaptive gain is evaluated as `Servo` evaluates it (at `‖J⁺e‖∞`): with `CameraVelocity` the joint
/// law is the camera law for an adaptive gain too.
#[test]
fn the_adaptive_gain_is_evaluated_like_the_servo() {
    let s = stack();
    let g = Gain::adaptive(4.0, 0.4, 30.0).unwrap();
    let mut servo = Servo::<8>::new(g, InteractionSource::Current);
    let mut joint = JointServo::<8, 6>::new(g, InteractionSource::Current).unwrap();
    let v = servo.step(&s).unwrap();
    let q = joint.step(&s, &Configuration::CameraVelocity).unwrap();
    assert!((v - q).amax() < 1e-12 * v.amax(), "{:e}", (v - q).amax());
    assert!((joint.lambda() - g.value(joint.e1().amax()).unwrap()).abs() < 1e-15);
}

#[test]
fn damped_least_squares_is_the_damped_normal_equations() {
    let s = stack();
    let (j6, _) = jacobians();
    let cfg = Configuration::EyeInHand { c_v_e: Mat6::identity(), e_j_e: j6 };
    let mu = 0.3;
    let mut joint = JointServo::<8, 6>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current)
        .unwrap()
        .with_inversion(JointInversion::DampedLeastSquares { damping: mu })
        .unwrap();
    let q = joint.step(&s, &cfg).unwrap();
    let j = DMatrix::from_fn(8, 6, |r, c| (s.interaction_full() * j6)[(r, c)]);
    let e = DVector::from_fn(8, |r, _| s.error_full()[r]);
    let jtj = j.transpose() * &j + DMatrix::identity(6, 6) * (mu * mu);
    let expected = -0.5 * jtj.lu().solve(&(j.transpose() * e)).unwrap();
    assert!((DVector::from_column_slice(q.as_slice()) - &expected).amax() < 1e-13 * expected.amax());
    for bad in [0.0, -1.0, f64::NAN] {
        assert!(joint.clone().with_inversion(JointInversion::DampedLeastSquares { damping: bad }).is_err());
    }
}

/// A servo rebuilt from its configuration and state steps exactly as the original; `from_parts` validates.
#[test]
fn config_and_state_rebuild_the_servo() {
    let s = stack();
    let (j6, _) = jacobians();
    let cfg = Configuration::EyeInHand { c_v_e: Mat6::identity(), e_j_e: j6 };
    let mut a = JointServo::<8, 6>::new(Gain::adaptive(2.0, 0.5, 5.0).unwrap(), InteractionSource::Desired).unwrap();
    a.step(&s, &cfg).unwrap();
    let mut b = JointServo::from_parts(a.config().clone(), a.state().clone()).unwrap();
    assert_eq!(a.step(&s, &cfg).unwrap(), b.step(&s, &cfg).unwrap());
    let mut bad = a.config().clone();
    bad.tolerance = 2.0;
    assert!(matches!(JointServo::from_parts(bad, a.state().clone()), Err(Error::OutOfRange { value: 2.0, .. })));
    let mut bad = a.state().clone();
    bad.e1[0] = f64::NAN;
    assert!(matches!(JointServo::from_parts(a.config().clone(), bad), Err(Error::NonFinite { .. })));
    #[cfg(feature = "serde")]
    {
        let json = serde_json::to_string(a.state()).unwrap();
        let back: JointServoState<8, 6> = serde_json::from_str(&json).unwrap();
        // serde_json reads every f64 back exactly (`float_roundtrip`): the state is bit for bit the same.
        assert_eq!(back, *a.state());
        assert_eq!(back.desired_interaction.unwrap().1, 8);
    }
}
