//! The runtime-sized front-ends `DynServo` and `DynHybridTask`: the same numbers as the fixed-size core,
//! capacities chosen once (changed only by `reserve`, keeping the state), `(config, state)` round trips
//! (through JSON with the `serde` feature) that continue bit for bit, and steps that allocate nothing.

#[path = "../../vs-core/tests/counting_alloc/mod.rs"]
mod counting_alloc;
use counting_alloc::allocations;

use nalgebra::{Point3, SMatrix, SVector};
use vs_core::Error;
use vs_core::features::{Select, point::Point};
use vs_core::gain::{Gain, GainConfig};
use vs_core::hybrid::{HybridConfig, HybridTask, JointLimits, Projector, Secondary};
use vs_core::law::{InteractionSource, Servo, ServoConfig};
use vs_core::math::{Pose, Vec6};
use vs_core::se3::exp_se3;
use vs_core::stack::Stack;
use vs_sim::dynamic::hybrid::{DynHybridTask, DynJointLimits, DynJointLimitsConfig, DynSecondary};
use vs_sim::dynamic::servo::{DynServo, DynServoState, Rows, StepMode};

use vs_sim::scenario::{SQUARE, poses_a as poses};

fn points(c: &Pose) -> [[f64; 3]; 4] {
    SQUARE.map(|p| {
        let q = c * Point3::new(p[0], p[1], p[2]);
        [q.x / q.z, q.y / q.z, q.z]
    })
}

fn stack_of(cur: &[[f64; 3]; 4], des: &[[f64; 3]; 4]) -> Stack<8> {
    let mut stack = Stack::<8>::new();
    for (c, d) in cur.iter().zip(des) {
        stack
            .push(&Point::new(c[0], c[1], c[2]).unwrap(), &Point::new(d[0], d[1], d[2]).unwrap(), Select::ALL)
            .unwrap();
    }
    stack
}

/// `s`, `s*`, `L_s`, `L_{s*}` as rows.
type RowData = (Vec<f64>, Vec<f64>, Vec<[f64; 6]>, Vec<[f64; 6]>);

fn rows_of(stack: &Stack<8>) -> RowData {
    let l = |m: &vs_core::math::Interaction<8>| (0..8).map(|i| core::array::from_fn(|j| m[(i, j)])).collect();
    (
        stack.s_full().as_slice().to_vec(),
        stack.s_star_full().as_slice().to_vec(),
        l(&stack.interaction_full()),
        l(&stack.interaction_desired_full()),
    )
}

#[test]
fn dyn_servo_is_the_core_servo() {
    let (mut c, cd) = poses();
    let des = points(&cd);
    for (source, mode) in [
        (InteractionSource::Current, StepMode::Plain),
        (InteractionSource::Desired, StepMode::Sequenced(0.0)),
        (InteractionSource::Mean, StepMode::FeedForward(Vec6::new(0.01, 0.0, 0.0, 0.0, 0.02, 0.0))),
    ] {
        let config = ServoConfig { source, mu: 3.0, ..ServoConfig::default() };
        let mut core = Servo::<8>::from_config(&config).unwrap();
        let mut by_rows = DynServo::new(&config, 8).unwrap();
        let mut by_points = DynServo::new(&config, 8).unwrap();
        for k in 0..50 {
            let mode = match mode {
                StepMode::Sequenced(_) => StepMode::Sequenced(k as f64 * 0.04),
                m => m,
            };
            let cur = points(&c);
            let stack = stack_of(&cur, &des);
            let want = match mode {
                StepMode::Plain => core.step(&stack).unwrap(),
                StepMode::FeedForward(d) => core.step_with_feedforward(&stack, &d).unwrap(),
                StepMode::Sequenced(t) => core.step_sequenced(&stack, t).unwrap(),
                StepMode::SequencedWithRate(..) => unreachable!(),
            };
            let (s, ss, l, ls) = rows_of(&stack);
            let rows = Rows { s: &s, s_star: &ss, l: &l, l_star: Some(&ls), angles: None };
            assert_eq!(by_rows.step(&rows, mode).unwrap(), want, "{source:?} {k}");
            assert_eq!(by_points.step_points(&cur, &des, mode).unwrap(), want, "{source:?} {k}");
            c = exp_se3(&want, 0.04).inverse() * c;
        }
        assert_eq!(by_rows.diagnostics(), *core.diagnostics());
    }
}

#[test]
fn capacity_changes_only_by_reserve_and_keeps_the_state() {
    let (c, cd) = poses();
    let (cur, des) = (points(&c), points(&cd));
    let config = ServoConfig { source: InteractionSource::Desired, ..ServoConfig::default() };
    let mut servo = DynServo::new(&config, 2).unwrap();
    assert_eq!(servo.capacity(), 8);
    let v = servo.step_points(&cur, &des, StepMode::Sequenced(0.0)).unwrap();
    let nine = vec![0.0; 9];
    let l9 = vec![[1.0; 6]; 9];
    let rows = Rows { s: &nine, s_star: &nine, l: &l9, l_star: Some(&l9), angles: None };
    assert!(matches!(servo.step(&rows, StepMode::Plain), Err(Error::CapacityExceeded { needed: 9, capacity: 8, .. })));
    assert_eq!(servo.capacity(), 8);
    let before = servo.state();
    servo.reserve(9).unwrap();
    assert_eq!(servo.capacity(), 16);
    let DynServoState::K16(s16) = servo.state() else { panic!("capacity 16") };
    let DynServoState::K8(s8) = before else { panic!("capacity 8") };
    assert_eq!((s16.e1_initial, s16.interaction_rows, s16.diagnostics), (s8.e1_initial, 8, s8.diagnostics));
    // The desired L̂ of the first step is kept: the next step is the same at either capacity.
    let mut small = DynServo::from_parts(&config, &DynServoState::K8(s8)).unwrap();
    assert_eq!(
        servo.step_points(&cur, &des, StepMode::Sequenced(0.04)).unwrap(),
        small.step_points(&cur, &des, StepMode::Sequenced(0.04)).unwrap()
    );
    assert!(v.norm() == 0.0, "sequencing starts at rest");
    assert!(matches!(servo.reserve(65), Err(Error::CapacityExceeded { needed: 65, capacity: 64, .. })));
    servo.reserve(3).unwrap();
    assert_eq!(servo.capacity(), 16, "never shrinks");
}

/// A servo whose row count grows mid-run (as Python's `Servo.step` does: it reserves the rows first) keeps
/// everything it learnt: the sequencing `e1(0)`, the iteration count, a user `C`, the desired `L̂` of the first
/// step (whose rows then no longer match: an error saying so, until `refresh_desired`). Every step is bit for
/// bit that of a servo built at the larger capacity from the start.
#[test]
fn growing_rows_keep_the_state_exactly() {
    let (mut c, cd) = poses();
    let five = |m: &Pose| {
        let p = points(m);
        let q = m * Point3::new(0.05, 0.02, 0.0);
        [p[0], p[1], p[2], p[3], [q.x / q.z, q.y / q.z, q.z]]
    };
    let modes = |k: usize| match k % 3 {
        0 => StepMode::Sequenced(k as f64 * 0.04),
        1 => StepMode::SequencedWithRate(k as f64 * 0.04, Vec6::new(0.0, 0.01, 0.0, 0.0, 0.0, -0.02)),
        _ => StepMode::FeedForward(Vec6::new(0.01, 0.0, 0.0, 0.0, 0.02, 0.0)),
    };
    for source in [InteractionSource::Current, InteractionSource::Mean, InteractionSource::Desired] {
        let config = ServoConfig { source, mu: 3.0, ..ServoConfig::default() };
        let mut grown = DynServo::new(&config, 8).unwrap();
        let mut big = DynServo::new(&config, 16).unwrap();
        for k in 0..40 {
            let (cur, des): (Vec<[f64; 3]>, Vec<[f64; 3]>) = if k < 15 {
                (points(&c).to_vec(), points(&cd).to_vec())
            } else {
                (five(&c).to_vec(), five(&cd).to_vec())
            };
            grown.reserve(2 * cur.len()).unwrap();
            let (a, b) = (grown.step_points(&cur, &des, modes(k)), big.step_points(&cur, &des, modes(k)));
            if source == InteractionSource::Desired && k == 15 {
                // L̂ = L_{s*} of the first step has 8 rows: both say so, and continue once it is refreshed.
                for r in [&a, &b] {
                    assert!(matches!(r, Err(Error::SizeMismatch { expected: 8, got: 10, .. })), "{r:?}");
                }
                assert!(a.unwrap_err().to_string().contains("refresh_desired()"));
                grown.refresh_desired();
                big.refresh_desired();
                continue;
            }
            let v = a.unwrap();
            assert_eq!(v, b.unwrap(), "{source:?} step {k}");
            assert_eq!(grown.diagnostics(), big.diagnostics(), "{source:?} step {k}");
            c = exp_se3(&v, 0.04).inverse() * c;
        }
        assert_eq!(grown.capacity(), 16);
        assert_eq!(grown.diagnostics().iteration, 39 + u64::from(source != InteractionSource::Desired));
    }
    // The last step's features survive the growth: its positivity reads them (it said "needs a step").
    let config = ServoConfig::default();
    let mut servo = DynServo::new(&config, 8).unwrap();
    let (cur, des) = (points(&poses().0), points(&poses().1));
    servo.step_points(&cur, &des, StepMode::Plain).unwrap();
    let stack = stack_of(&cur, &des);
    let l = rows_of(&stack).2;
    let before = servo.positivity(&l).unwrap();
    servo.reserve(10).unwrap();
    assert_eq!(servo.capacity(), 16);
    assert_eq!(servo.positivity(&l).unwrap(), before);
    // A user C of 10 columns set after the growth.
    let config = ServoConfig { inversion: vs_core::law::Inversion::UserDefined, ..ServoConfig::default() };
    let (cur, des) = (five(&c).to_vec(), five(&poses().1).to_vec());
    let ct: Vec<[f64; 6]> = (0..10).map(|i| core::array::from_fn(|j| if j == i % 6 { 1.0 } else { 0.05 })).collect();
    let mut grown = DynServo::new(&config, 8).unwrap();
    let mut big = DynServo::new(&config, 16).unwrap();
    grown.reserve(10).unwrap();
    grown.set_combination(&ct).unwrap();
    big.set_combination(&ct).unwrap();
    assert_eq!(
        grown.step_points(&cur, &des, StepMode::Plain).unwrap(),
        big.step_points(&cur, &des, StepMode::Plain).unwrap()
    );
}

#[test]
fn dyn_servo_errors_name_the_input() {
    let mut servo =
        DynServo::new(&ServoConfig { source: InteractionSource::Mean, ..ServoConfig::default() }, 2).unwrap();
    let l = [[1.0; 6]; 2];
    let rows = Rows { s: &[0.0, 0.0], s_star: &[0.0], l: &l, l_star: Some(&l), angles: None };
    assert!(matches!(servo.step(&rows, StepMode::Plain), Err(Error::SizeMismatch { input: "s_star (as s)", .. })));
    let rows = Rows { s: &[0.0, 0.0], s_star: &[0.0, 0.0], l: &l, l_star: None, angles: None };
    assert!(matches!(servo.step(&rows, StepMode::Plain), Err(Error::NotSet { input: "L_star", .. })));
    assert!(matches!(DynServo::new(&ServoConfig::default(), 0), Err(Error::EmptyStack)));
    assert!(matches!(servo.positivity(&l), Err(Error::NotSet { .. })));
}

#[cfg(feature = "serde")]
#[test]
fn dyn_servo_parts_survive_json() {
    let (mut c, cd) = poses();
    let des = points(&cd);
    let config = ServoConfig {
        source: InteractionSource::Desired,
        gain: Gain::visp_default().config().to_owned(),
        ..ServoConfig::default()
    };
    let mut a = DynServo::new(&config, 8).unwrap();
    let mut b = DynServo::new(&config, 8).unwrap();
    for k in 0..100 {
        let cfg: ServoConfig = serde_json::from_str(&serde_json::to_string(&b.config()).unwrap()).unwrap();
        let st: DynServoState = serde_json::from_str(&serde_json::to_string(&b.state()).unwrap()).unwrap();
        b = DynServo::from_parts(&cfg, &st).unwrap();
        let cur = points(&c);
        let mode = StepMode::Sequenced(k as f64 * 0.04);
        let va = a.step_points(&cur, &des, mode).unwrap();
        assert_eq!(va, b.step_points(&cur, &des, mode).unwrap(), "{k}");
        c = exp_se3(&va, 0.04).inverse() * c;
    }
}

fn hybrid_config() -> HybridConfig {
    HybridConfig { gain: GainConfig::default(), rank_tolerance: 1e-6, projector: Projector::VISP_LARGE }
}

#[test]
fn dyn_hybrid_task_is_the_core_task_for_any_dof() {
    // 3 rows, dof 1, 7 and 16: the same numbers as HybridTask<64, N>.
    fn check<const N: usize>() {
        let error = [0.1, -0.2, 0.05];
        let j: Vec<f64> = (0..3 * N).map(|i| ((i * 7 + 3) % 11) as f64 / 11.0 - 0.4).collect();
        let v2: Vec<f64> = (0..N).map(|i| 0.01 * i as f64).collect();
        let mut core = HybridTask::<64, N>::from_config(&hybrid_config()).unwrap();
        let e = SVector::<f64, 64>::from_fn(|i, _| error.get(i).copied().unwrap_or(0.0));
        let jm = SMatrix::<f64, 64, N>::from_fn(|i, c| if i < 3 { j[i * N + c] } else { 0.0 });
        let want = core.step_jacobian(&e, 3, &jm, None, &Secondary::Velocity(SVector::from_column_slice(&v2))).unwrap();
        let mut t = DynHybridTask::new(&hybrid_config(), N).unwrap();
        let got = t.step(&error, &j, None, &DynSecondary::Velocity(&v2)).unwrap();
        assert_eq!(&*got, want.as_slice());
        assert_eq!(t.state().rank, core.rank());
        let back = DynHybridTask::from_parts(&t.config(), &t.state()).unwrap();
        assert_eq!(back.state(), t.state());
        let q_min = vec![-1.0; N];
        let q_max = vec![1.0; N];
        let mut q = vec![0.0; N];
        q[0] = 0.95;
        let limits = DynJointLimits::from_config(&DynJointLimitsConfig::new(&q_min, &q_max)).unwrap();
        let core_limits =
            JointLimits::<N>::new(&SVector::from_column_slice(&q_min), &SVector::from_column_slice(&q_max)).unwrap();
        let (v, s) = t.joint_limit_avoidance(&limits, &q).unwrap();
        let (cv, cs) = core.joint_limit_avoidance(&core_limits, &SVector::from_column_slice(&q)).unwrap();
        assert_eq!((&*v, s.zones()), (cv.as_slice(), &cs.zones[..]));
    }
    check::<1>();
    check::<7>();
    check::<10>();
    check::<16>();
    assert!(matches!(
        DynHybridTask::new(&hybrid_config(), 17),
        Err(Error::CapacityExceeded { needed: 17, capacity: 16, .. })
    ));
    assert!(matches!(DynHybridTask::new(&hybrid_config(), 0), Err(Error::SizeMismatch { .. })));
    let mut t = DynHybridTask::new(&hybrid_config(), 6).unwrap();
    assert!(matches!(
        t.step(&[0.0; 65], &[0.0; 390], None, &DynSecondary::None),
        Err(Error::CapacityExceeded { needed: 65, .. })
    ));
    assert!(matches!(
        t.step(&[0.1], &[1.0; 6], None, &DynSecondary::Velocity(&[0.0; 5])),
        Err(Error::SizeMismatch { input: "secondary velocity", expected: 6, got: 5 })
    ));
    let mut s = t.state();
    s.projector.pop();
    assert!(matches!(
        DynHybridTask::from_parts(&t.config(), &s),
        Err(Error::SizeMismatch { input: "HybridState.projector", .. })
    ));
}

#[test]
fn steps_allocate_nothing() {
    let (c, cd) = poses();
    let (cur, des) = (points(&c), points(&cd));
    let stack = stack_of(&cur, &des);
    let (s, ss, l, ls) = rows_of(&stack);
    let mut servo =
        DynServo::new(&ServoConfig { source: InteractionSource::Mean, ..ServoConfig::default() }, 8).unwrap();
    let rows = Rows { s: &s, s_star: &ss, l: &l, l_star: Some(&ls), angles: None };
    let mut t = DynHybridTask::new(&hybrid_config(), 10).unwrap();
    let j = vec![0.3; 30];
    let n = allocations(|| {
        for k in 0..10 {
            std::hint::black_box(servo.step(&rows, StepMode::Sequenced(k as f64)).unwrap());
            std::hint::black_box(servo.step_points(&cur, &des, StepMode::Plain).unwrap());
            std::hint::black_box(
                t.step(&[0.1, 0.2, 0.3], &j, None, &DynSecondary::Gradient { gradient: &[0.1; 10], weight: 1.0 })
                    .unwrap(),
            );
        }
    });
    assert_eq!(n, 0);
}
