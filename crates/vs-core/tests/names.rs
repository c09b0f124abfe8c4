//! Every enum spelled in text parses in vs-core, round-trips through its name, and a bad name is a typed
//! error listing the accepted ones; every error knows its family.

use vs_core::Error;
use vs_core::error::ErrorKind;
use vs_core::features::moments::MomentKind;
use vs_core::features::point::Point;
use vs_core::features::pose3d::TranslationKind;
use vs_core::theta_u::RotationKind;

#[test]
fn names_round_trip_and_bad_names_are_typed_errors() {
    for k in [RotationKind::CdRc, RotationKind::CRcd] {
        assert_eq!(k.name().parse::<RotationKind>().unwrap(), k);
    }
    for k in [TranslationKind::CdTc, TranslationKind::CTo, TranslationKind::CTcd, TranslationKind::OTc] {
        assert_eq!(k.name().parse::<TranslationKind>().unwrap(), k);
    }
    for k in [MomentKind::Dense, MomentKind::Discrete] {
        assert_eq!(k.name().parse::<MomentKind>().unwrap(), k);
    }
    let e = "cdrc".parse::<RotationKind>().unwrap_err();
    assert!(matches!(e, Error::UnknownName { input: "rotation kind", .. }));
    assert_eq!(e.to_string(), "rotation kind must be one of \"cdRc\", \"cRcd\"");
    assert_eq!(e.kind(), ErrorKind::Invalid);
    assert!("blob".parse::<MomentKind>().unwrap_err().to_string().contains("\"polygon\""));
}

#[test]
fn errors_know_their_family() {
    assert_eq!(Point::new(0.0, 0.0, 0.0).unwrap_err().kind(), ErrorKind::Degenerate);
    assert_eq!(Point::new(f64::NAN, 0.0, 1.0).unwrap_err().kind(), ErrorKind::NonFinite);
    assert_eq!(Error::EmptyStack.kind(), ErrorKind::Shape);
    assert_eq!(Error::SizeMismatch { input: "x", expected: 2, got: 3 }.kind(), ErrorKind::Shape);
    assert_eq!(Error::OutOfRange { input: "gain", why: "> 0", value: -1.0 }.kind(), ErrorKind::Invalid);
}

/// Messages a Python user can see speak of the calls they make (`set_interaction`, `set_combination`,
/// `refresh_desired()`, the `"user"` and `"camera"` names), never of Rust paths (`Servo::refresh_desired`,
/// `InteractionSource::UserDefined`, `HybridTask::primary`).
#[test]
fn messages_name_the_calls_not_rust_paths() {
    use nalgebra::{SMatrix, SVector};
    use vs_core::features::Select;
    use vs_core::gain::Gain;
    use vs_core::hybrid::{HybridTask, JointLimits, Secondary};
    use vs_core::law::{InteractionSource, Inversion, Servo};
    use vs_core::math::Interaction;
    use vs_core::robot::{Configuration, JointServo};
    use vs_core::stack::Stack;

    let g = Gain::constant(0.5).unwrap();
    let stack_of = |n: usize| {
        let mut stack = Stack::<8>::new();
        for k in 0..n {
            let x = 0.1 * k as f64;
            stack.push(&Point::new(x, 0.05, 1.0).unwrap(), &Point::new(x, 0.0, 1.0).unwrap(), Select::ALL).unwrap();
        }
        stack
    };
    let (four, three) = (stack_of(4), stack_of(3));
    let mut messages = Vec::new();
    let mut user_l = Servo::<8>::new(g, InteractionSource::UserDefined);
    messages.push((user_l.step(&four).unwrap_err(), "set_interaction(L)"));
    let mut user_c = Servo::<8>::new(g, InteractionSource::Current).with_inversion(Inversion::UserDefined).unwrap();
    messages.push((user_c.step(&four).unwrap_err(), "set_combination(C)"));
    let mut desired = Servo::<8>::new(g, InteractionSource::Desired);
    desired.step(&four).unwrap();
    messages.push((desired.step(&three).unwrap_err(), "refresh_desired()"));
    let mut current = Servo::<8>::new(g, InteractionSource::Current);
    messages.push((current.set_user_interaction(&Interaction::<8>::zeros(), 8).unwrap_err(), "interaction \"user\""));
    messages.push((current.set_combination(&SMatrix::zeros(), 8).unwrap_err(), "inversion \"user\""));
    let mut joint = JointServo::<8, 7>::new(g, InteractionSource::UserDefined).unwrap();
    let eye = Configuration::EyeInHand { c_v_e: SMatrix::identity(), e_j_e: SMatrix::<f64, 6, 7>::identity() };
    messages.push((joint.step(&four, &eye).unwrap_err(), "set_interaction(L)"));
    let mut joint = JointServo::<8, 7>::new(g, InteractionSource::Current).unwrap();
    messages.push((joint.step(&four, &Configuration::CameraVelocity).unwrap_err(), "configuration camera"));
    let hybrid = HybridTask::<8, 6>::new(g).unwrap();
    messages.push((hybrid.secondary(&Secondary::None).unwrap_err(), "step the task first"));
    let limits = JointLimits::<6>::new(&SVector::repeat(-1.0), &SVector::repeat(1.0)).unwrap();
    messages.push((hybrid.joint_limit_avoidance(&limits, &SVector::zeros()).unwrap_err(), "step the task first"));
    for (e, call) in messages {
        let m = e.to_string();
        assert!(!m.contains("::"), "a Rust path in {m:?}");
        assert!(m.contains(call), "{m:?} should name {call}");
    }
}
