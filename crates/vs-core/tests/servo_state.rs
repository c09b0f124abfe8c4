//! `Servo::config`, `Servo::state` and `Servo::from_parts`: a servo rebuilt from its parts at any iteration
//! of scenario A continues bit for bit (current, desired, mean, damped least squares, a user `C`,
//! continuous sequencing); with the `serde` feature the parts also survive JSON. A tampered state is refused
//! with an error naming the field.

mod common;

use common::nums;
use serde_json::Value;
use vs_core::Error;
use vs_core::features::{Select, point::Point};
use vs_core::gain::Gain;
use vs_core::law::{InteractionSource, Inversion, Servo, ServoConfig, ServoState};
use vs_core::math::{Pose, Vec3, Vec6, pose_from_parts};
use vs_core::se3::exp_se3;
use vs_core::stack::Stack;
use vs_core::theta_u::rotation;

fn scenario_a() -> (Pose, Pose) {
    let path = format!("{}/tests/data/visp_run_A_ibvs_current.json", env!("CARGO_MANIFEST_DIR"));
    let r: Value = serde_json::from_str(&std::fs::read_to_string(path).expect("read run")).expect("parse run");
    let p = |v: &Value| {
        let p = nums(v);
        pose_from_parts(&Vec3::new(p[0], p[1], p[2]), &rotation(&Vec3::new(p[3], p[4], p[5])))
    };
    (p(&r["meta"]["cMo_initial"]), p(&r["meta"]["cdMo"]))
}

fn fill(stack: &mut Stack<8>, c_from_o: &Pose, cd_from_o: &Pose) {
    stack.clear();
    for (x, y) in [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)] {
        let p = nalgebra::Point3::new(x, y, 0.0);
        let cur = Point::from_camera_point(&(c_from_o * p).coords).unwrap();
        let des = Point::from_camera_point(&(cd_from_o * p).coords).unwrap();
        stack.push(&cur, &des, Select::ALL).unwrap();
    }
}

#[derive(Clone, Copy)]
enum Step {
    Plain,
    Sequenced,
}

fn step(servo: &mut Servo<8>, stack: &Stack<8>, how: Step, k: usize) -> Vec6 {
    match how {
        Step::Plain => servo.step(stack).unwrap(),
        Step::Sequenced => servo.step_sequenced(stack, k as f64 * 0.04).unwrap(),
    }
}

/// Runs 400 iterations twice: once uninterrupted, once rebuilding the servo from `rebuild(config, state)`
/// before every step; the velocities, outputs and diagnostics must be identical.
fn continues(servo: Servo<8>, how: Step, rebuild: impl Fn(&ServoConfig, &ServoState<8>) -> Servo<8>) {
    let (mut c_from_o, cd_from_o) = scenario_a();
    let mut a = servo.clone();
    let mut b = servo;
    let mut stack = Stack::<8>::new();
    let mut first = 0.0;
    for k in 0..400 {
        fill(&mut stack, &c_from_o, &cd_from_o);
        b = rebuild(&b.config(), &b.state());
        let va = step(&mut a, &stack, how, k);
        let vb = step(&mut b, &stack, how, k);
        assert_eq!(va, vb, "iteration {k}");
        assert_eq!(a.state(), b.state(), "iteration {k}");
        c_from_o = exp_se3(&va, 0.04).inverse() * c_from_o;
        if k == 0 {
            first = a.diagnostics().error_norm;
        }
    }
    assert_eq!(b.diagnostics().iteration, 400);
    let last = b.diagnostics().error_norm;
    assert!(last < 1e-2 * first, "the run converges: ‖e‖ from {first:e} to {last:e}");
}

fn servos() -> Vec<(&'static str, Servo<8>, Step)> {
    let g = Gain::constant(0.5).unwrap();
    let (c0, cd) = scenario_a();
    let mut stack = Stack::<8>::new();
    fill(&mut stack, &c0, &cd);
    let mut user_c = Servo::<8>::new(g, InteractionSource::Current).with_inversion(Inversion::UserDefined).unwrap();
    user_c.set_combination(&stack.interaction_desired_full().transpose(), 8).unwrap();
    let mut user_l = Servo::<8>::new(Gain::visp_default(), InteractionSource::UserDefined);
    user_l.set_user_interaction(&stack.interaction_desired_full(), 8).unwrap();
    vec![
        ("current", Servo::new(g, InteractionSource::Current), Step::Plain),
        ("desired", Servo::new(g, InteractionSource::Desired), Step::Plain),
        ("mean", Servo::new(g, InteractionSource::Mean), Step::Plain),
        (
            "dls",
            Servo::new(g, InteractionSource::Current)
                .with_inversion(Inversion::DampedLeastSquares { damping: 0.05 })
                .unwrap(),
            Step::Plain,
        ),
        ("user C", user_c, Step::Plain),
        ("user L", user_l, Step::Plain),
        ("sequenced", Servo::new(g, InteractionSource::Desired).with_mu(2.0).unwrap(), Step::Sequenced),
    ]
}

#[test]
fn rebuilt_servo_continues_bit_identically() {
    for (name, servo, how) in servos() {
        println!("{name}");
        continues(servo, how, |c, s| Servo::from_parts(c, s).unwrap());
    }
}

#[cfg(feature = "serde")]
#[test]
fn rebuilt_servo_continues_bit_identically_through_json() {
    for (name, servo, how) in servos() {
        println!("{name}");
        continues(servo, how, |c, s| {
            let c: ServoConfig = serde_json::from_str(&serde_json::to_string(c).unwrap()).unwrap();
            let s: ServoState<8> = serde_json::from_str(&serde_json::to_string(s).unwrap()).unwrap();
            Servo::from_parts(&c, &s).unwrap()
        });
    }
}

#[test]
fn config_round_trips_and_is_checked() {
    let servo = Servo::<8>::new(Gain::adaptive(4.0, 0.4, 30.0).unwrap(), InteractionSource::Mean)
        .with_mu(1.5)
        .unwrap()
        .with_velocity_limits(Vec6::new(0.1, 0.1, 0.1, f64::INFINITY, 1.0, 1.0))
        .unwrap();
    let config = servo.config();
    assert_eq!(Servo::<8>::from_config(&config).unwrap().config(), config);
    let mut bad = config;
    bad.mu = -1.0;
    assert!(matches!(Servo::<8>::from_config(&bad), Err(Error::OutOfRange { input: "sequencing μ", .. })));
    let mut bad = config;
    bad.gain.lambda_infinity = 5.0;
    assert!(matches!(Servo::<8>::from_config(&bad), Err(Error::OutOfRange { input: "adaptive gain λ(0)", .. })));
    assert_eq!(ServoConfig::default().gain.lambda_zero, vs_core::gain::DEFAULT_GAIN);
}

#[test]
fn tampered_state_names_the_field() {
    let (c0, cd) = scenario_a();
    let mut stack = Stack::<8>::new();
    fill(&mut stack, &c0, &cd);
    let mut servo = Servo::<8>::new(Gain::constant(0.5).unwrap(), InteractionSource::Desired);
    servo.step_sequenced(&stack, 0.0).unwrap();
    let (config, state) = (servo.config(), servo.state());

    let mut s = state.clone();
    s.e1[2] = f64::NAN;
    assert!(matches!(Servo::from_parts(&config, &s), Err(Error::NonFinite { input: "ServoState.e1", .. })));
    let mut s = state.clone();
    s.interaction_rows = 9;
    assert!(matches!(
        Servo::from_parts(&config, &s),
        Err(Error::CapacityExceeded { input: "ServoState.interaction_rows", needed: 9, capacity: 8 })
    ));
    let mut s = state.clone();
    s.interaction_rows = 6; // rows 6 and 7 of L̂ are not zero
    assert!(matches!(Servo::from_parts(&config, &s), Err(Error::OutOfRange { input: "ServoState.interaction", .. })));
    let mut s = state.clone();
    s.e1_initial = Some(Vec6::repeat(f64::INFINITY));
    assert!(matches!(Servo::from_parts(&config, &s), Err(Error::NonFinite { input: "ServoState.e1_initial", .. })));
    let mut s = state.clone();
    s.diagnostics.rows = 64;
    assert!(matches!(
        Servo::from_parts(&config, &s),
        Err(Error::CapacityExceeded { input: "ServoState.diagnostics.rows", .. })
    ));
    // An L̂ for a servo that recomputes it at every step.
    let mut current = config;
    current.source = InteractionSource::Current;
    assert!(matches!(Servo::from_parts(&current, &state), Err(Error::NotSet { input: "ServoState.interaction", .. })));
    // A C whose unused columns are not zero is stored with them zeroed, as set_combination does.
    let mut s = state.clone();
    let mut c = nalgebra::SMatrix::<f64, 6, 8>::zeros();
    c[(0, 7)] = f64::NAN;
    s.combination = Some(c);
    s.combination_rows = 8;
    assert!(matches!(Servo::from_parts(&config, &s), Err(Error::NonFinite { input: "ServoState.combination", .. })));
    assert!(Servo::from_parts(&config, &state).is_ok());
    // A restored iteration count at its maximum: the next step saturates it (it overflowed, a panic in a
    // debug build).
    let mut s = state.clone();
    s.diagnostics.iteration = u64::MAX;
    let mut at_max = Servo::from_parts(&config, &s).unwrap();
    at_max.step(&stack).unwrap();
    assert_eq!(at_max.diagnostics().iteration, u64::MAX);
}

#[test]
fn enums_parse_their_names() {
    use vs_core::diagnostics::DiagnosticsLevel;
    use vs_core::gain::GainInput;
    for s in [
        InteractionSource::Current,
        InteractionSource::Desired,
        InteractionSource::Mean,
        InteractionSource::UserDefined,
    ] {
        assert_eq!(s.name().parse::<InteractionSource>().unwrap(), s);
    }
    for i in [
        Inversion::PseudoInverse,
        Inversion::DampedLeastSquares { damping: 0.1 },
        Inversion::Transpose,
        Inversion::UserDefined,
    ] {
        assert_eq!(Inversion::from_name(i.name(), i.damping()).unwrap(), i);
    }
    for g in [GainInput::VelocityInfNorm, GainInput::ErrorNorm] {
        assert_eq!(g.name().parse::<GainInput>().unwrap(), g);
    }
    for d in [DiagnosticsLevel::Basic, DiagnosticsLevel::Full] {
        assert_eq!(d.name().parse::<DiagnosticsLevel>().unwrap(), d);
    }
    let e = "pseudo".parse::<Inversion>().unwrap_err();
    assert_eq!(e.to_string(), "inversion must be one of \"pinv\", \"dls\", \"transpose\", \"user\"");
    assert!(matches!(Inversion::from_name("dls", None), Err(Error::NotSet { input: "damping", .. })));
    assert!(matches!(Inversion::from_name("pinv", Some(0.1)), Err(Error::OutOfRange { input: "damping", .. })));
    assert!(matches!("x".parse::<InteractionSource>(), Err(Error::UnknownName { input: "interaction", .. })));
}

#[test]
fn closed_form_laws_restored_from_their_parts() {
    use vs_core::pbvs::{PbvsKind, PositionBased, TwoHalfD, origin_point};
    let (c0, cd) = scenario_a();
    let mut pbvs = PositionBased::new(Gain::adaptive(1.0, 0.2, 3.0).unwrap(), PbvsKind::CTo);
    pbvs.step(&c0, &cd).unwrap();
    let mut back = PositionBased::from_parts(&pbvs.config(), &pbvs.state()).unwrap();
    assert_eq!(back, pbvs);
    assert_eq!(back.step(&cd, &c0).unwrap(), pbvs.step(&cd, &c0).unwrap());
    let mut s = pbvs.state();
    s.lambda = -1.0;
    assert!(matches!(
        PositionBased::from_parts(&pbvs.config(), &s),
        Err(Error::OutOfRange { input: "ClosedFormState.lambda", .. })
    ));
    // 2½-D from poses: the object origin is the reference point.
    let mut law = TwoHalfD::new(Gain::constant(0.5).unwrap());
    let v = law.step_poses(&c0, &cd, None, None).unwrap();
    let tu = vs_core::pbvs::theta_u_feature(&c0, &cd, vs_core::theta_u::RotationKind::CdRc);
    let mut again = TwoHalfD::new(Gain::constant(0.5).unwrap());
    assert_eq!(again.step(&origin_point(&c0).unwrap(), &origin_point(&cd).unwrap(), &tu).unwrap(), v);
    assert_eq!(TwoHalfD::from_parts(&law.config(), &law.state()).unwrap(), law);
}
