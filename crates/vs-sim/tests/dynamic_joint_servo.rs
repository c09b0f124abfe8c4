//! vs-sim's runtime-sized joint-space servo (`vs_sim::dynamic::joint_servo`): for every dof tried and each of
//! the five configurations its `q̇` is that of vs-core's unpadded `JointServo<K, dof>` bit for bit,
//! `from_parts(config(), state())` through JSON continues bit for bit, bad sizes are typed errors naming the
//! input, and a step allocates nothing.

// vs-core's counting global allocator (the no-allocation tests' one).
#[path = "../../vs-core/tests/counting_alloc/mod.rs"]
mod counting_alloc;
use counting_alloc::allocations;

use nalgebra::{SMatrix, SVector};
use vs_core::Error;
use vs_core::features::point::Point;
use vs_core::features::{Feature, Select};
use vs_core::gain::Gain;
use vs_core::law::InteractionSource;
use vs_core::math::Mat6;
use vs_core::robot::{Configuration, JointInversion, JointServo};
use vs_core::stack::Stack;
use vs_sim::dynamic::joint_servo::{ConfigurationMatrices, DynConfiguration, DynJointServo};
use vs_sim::dynamic::servo::Rows;
use vs_sim::dynamic::tracking::RowMajor;
use vs_sim::robot_loop::RobotConfiguration;

/// A deterministic sequence in `[-1, 1)` (LCG).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// Four image points `(x, y, Z)`, current and desired, moved by the step `k`.
fn points(k: usize) -> ([[f64; 3]; 4], [[f64; 3]; 4]) {
    let t = 0.01 * k as f64;
    let cur = [[0.1 + t, 0.1, 1.2], [-0.1, 0.12 - t, 1.0], [-0.12, -0.1, 0.9 + t], [0.1, -0.1 + t, 1.1]];
    let des = [[0.1, 0.1, 1.0], [-0.1, 0.1, 1.0], [-0.1, -0.1, 1.0], [0.1, -0.1, 1.0]];
    (cur, des)
}

/// The rows (`s`, `L`) of points.
fn rows_of(p: &[[f64; 3]; 4]) -> (Vec<f64>, Vec<[f64; 6]>) {
    let (mut s, mut l) = (vec![0.0; 8], vec![[0.0; 6]; 8]);
    for (i, q) in p.iter().enumerate() {
        Point::new(q[0], q[1], q[2]).unwrap().write(&mut s[2 * i..], &mut l[2 * i..]);
    }
    (s, l)
}

fn stack_of<const K: usize>(cur: &[[f64; 3]; 4], des: &[[f64; 3]; 4]) -> Stack<K> {
    let mut stack = Stack::<K>::new();
    for (c, d) in cur.iter().zip(des) {
        let (c, d) = (Point::new(c[0], c[1], c[2]).unwrap(), Point::new(d[0], d[1], d[2]).unwrap());
        stack.push(&c, &d, Select::ALL).unwrap();
    }
    stack
}

fn row_major<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

fn rm(data: &[f64], rows: usize) -> RowMajor<'_> {
    RowMajor { data, rows, cols: data.len() / rows }
}

const KINDS: [RobotConfiguration; 5] = [
    RobotConfiguration::CameraVelocity,
    RobotConfiguration::EyeInHand,
    RobotConfiguration::EyeToHand,
    RobotConfiguration::EyeToHandFixedFrame,
    RobotConfiguration::EyeToHandBaseJacobian,
];

/// The padded servo against `JointServo<8, N>` over 15 steps, for every configuration (the camera one when
/// `N = 6`), interaction source and inversion (with the adaptive or a constant gain), with limits.
fn padded_is_unpadded<const N: usize>() {
    let mut rng = Lcg(N as u64);
    let mut mat6 = || Mat6::from_fn(|i, j| if i == j { 1.0 } else { 0.0 } + 0.3 * rng.next());
    let (c_v_e, c_v_f, f_v_e) = (mat6(), mat6(), mat6());
    let mut rng = Lcg(100 + N as u64);
    let j = SMatrix::<f64, 6, N>::from_fn(|_, _| rng.next());
    let (cve, cvf, fve, jm) = (row_major(&c_v_e), row_major(&c_v_f), row_major(&f_v_e), row_major(&j));
    let limits = SVector::<f64, N>::from_fn(|i, _| if i % 3 == 1 { f64::INFINITY } else { 0.05 + 0.01 * i as f64 });
    for kind in KINDS {
        if kind == RobotConfiguration::CameraVelocity && N != 6 {
            continue;
        }
        let (core_config, dyn_config) = match kind {
            RobotConfiguration::CameraVelocity => (Configuration::CameraVelocity, DynConfiguration::CameraVelocity),
            RobotConfiguration::EyeInHand => (
                Configuration::EyeInHand { c_v_e, e_j_e: j },
                DynConfiguration::EyeInHand { c_v_e: rm(&cve, 6), e_j_e: rm(&jm, 6) },
            ),
            RobotConfiguration::EyeToHand => (
                Configuration::EyeToHand { c_v_e, e_j_e: j },
                DynConfiguration::EyeToHand { c_v_e: rm(&cve, 6), e_j_e: rm(&jm, 6) },
            ),
            RobotConfiguration::EyeToHandFixedFrame => (
                Configuration::EyeToHandFixedFrame { c_v_f, f_v_e, e_j_e: j },
                DynConfiguration::EyeToHandFixedFrame { c_v_f: rm(&cvf, 6), f_v_e: rm(&fve, 6), e_j_e: rm(&jm, 6) },
            ),
            RobotConfiguration::EyeToHandBaseJacobian => (
                Configuration::EyeToHandBaseJacobian { c_v_f, f_j_e: j },
                DynConfiguration::EyeToHandBaseJacobian { c_v_f: rm(&cvf, 6), f_j_e: rm(&jm, 6) },
            ),
        };
        for source in [InteractionSource::Current, InteractionSource::Desired, InteractionSource::Mean] {
            let dls = JointInversion::DampedLeastSquares { damping: 0.1 };
            for (inversion, gain) in
                [(JointInversion::PseudoInverse, Gain::visp_default()), (dls, Gain::constant(0.7).unwrap())]
            {
                {
                    let mut core = JointServo::<8, N>::new(gain, source).unwrap().with_inversion(inversion).unwrap();
                    let mut dynamic = DynJointServo::new(N, gain, source).unwrap().with_inversion(inversion).unwrap();
                    if kind != RobotConfiguration::CameraVelocity {
                        core = core.with_limits(limits).unwrap();
                        dynamic = dynamic.with_limits(limits.as_slice()).unwrap();
                    }
                    for k in 0..15 {
                        let (cur, des) = points(k);
                        let expected = core.step(&stack_of::<8>(&cur, &des), &core_config).unwrap();
                        let ((s, l), (s_star, l_star)) = (rows_of(&cur), rows_of(&des));
                        let rows = Rows { s: &s, s_star: &s_star, l: &l, l_star: Some(&l_star), angles: None };
                        let got = dynamic.step(&rows, &dyn_config).unwrap();
                        let what = format!("{kind:?} {source:?} {inversion:?} N = {N}, step {k}");
                        assert_eq!(got, expected.as_slice(), "{what}");
                        assert_eq!(dynamic.e1(), core.e1().as_slice(), "{what}");
                        assert_eq!(dynamic.singular_values(), core.singular_values().as_slice(), "{what}");
                        assert_eq!(
                            (dynamic.rank(), dynamic.lambda(), dynamic.scale()),
                            (core.rank(), core.lambda(), core.scale())
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn the_padded_law_is_the_unpadded_one_bit_for_bit() {
    padded_is_unpadded::<1>();
    padded_is_unpadded::<4>();
    padded_is_unpadded::<6>();
    padded_is_unpadded::<7>();
    padded_is_unpadded::<9>();
    padded_is_unpadded::<16>();
}

fn eye_in_hand_servo(dof: usize) -> (DynJointServo, Vec<f64>, Vec<f64>) {
    let servo = DynJointServo::new(dof, Gain::visp_default(), InteractionSource::Desired)
        .unwrap()
        .with_inversion(JointInversion::DampedLeastSquares { damping: 0.05 })
        .unwrap()
        .with_limits(&vec![0.2; dof])
        .unwrap();
    let mut rng = Lcg(7);
    let j: Vec<f64> = (0..6 * dof).map(|_| rng.next()).collect();
    (servo, row_major(&Mat6::identity()), j)
}

#[test]
fn from_parts_continues_bit_for_bit_through_json() {
    let (mut a, cve, j) = eye_in_hand_servo(7);
    let configuration = DynConfiguration::EyeInHand { c_v_e: rm(&cve, 6), e_j_e: rm(&j, 6) };
    let step = |servo: &mut DynJointServo, k: usize| {
        let (cur, des) = points(k);
        let ((s, l), (s_star, l_star)) = (rows_of(&cur), rows_of(&des));
        let rows = Rows { s: &s, s_star: &s_star, l: &l, l_star: Some(&l_star), angles: None };
        servo.step(&rows, &configuration).unwrap().to_vec()
    };
    for k in 0..10 {
        step(&mut a, k);
    }
    let (c, s) = (serde_json::to_string(&a.config()).unwrap(), serde_json::to_string(a.state()).unwrap());
    assert!(c.contains("\"inf\""), "the limits past dof are +∞: {c}");
    let mut b =
        DynJointServo::from_parts(&serde_json::from_str(&c).unwrap(), &serde_json::from_str(&s).unwrap()).unwrap();
    assert_eq!((b.config(), b.state()), (a.config(), a.state()));
    for k in 10..30 {
        assert_eq!(step(&mut b, k), step(&mut a, k));
    }
    // Tampered padding is refused.
    let mut config = a.config();
    config.dof = 6;
    assert!(matches!(DynJointServo::from_parts(&config, a.state()), Err(Error::OutOfRange { .. })));
    let mut state = a.state().clone();
    state.e1[12] = 1.0;
    assert!(matches!(DynJointServo::from_parts(&a.config(), &state), Err(Error::OutOfRange { .. })));
    config = a.config();
    config.dof = 17;
    assert!(matches!(DynJointServo::from_parts(&config, a.state()), Err(Error::CapacityExceeded { .. })));
}

#[test]
fn bad_sizes_are_typed_errors_naming_the_input() {
    let (mut servo, cve, j) = eye_in_hand_servo(4);
    let (cur, des) = points(0);
    let ((s, l), (s_star, l_star)) = (rows_of(&cur), rows_of(&des));
    let rows = Rows { s: &s, s_star: &s_star, l: &l, l_star: Some(&l_star), angles: None };
    let input = |r: Result<&[f64], Error>| match r {
        Err(Error::SizeMismatch { input, .. }) => input,
        other => panic!("{other:?}"),
    };
    let transposed = RowMajor { data: &j, rows: 4, cols: 6 };
    let c = DynConfiguration::EyeInHand { c_v_e: rm(&cve, 6), e_j_e: transposed };
    assert_eq!(input(servo.step(&rows, &c)), "eJe rows (6 × dof)");
    let c = DynConfiguration::EyeToHandBaseJacobian { c_v_f: rm(&cve[..30], 5), f_j_e: rm(&j, 6) };
    assert_eq!(input(servo.step(&rows, &c)), "cVf rows (6 × 6)");
    let c = DynConfiguration::EyeToHand { c_v_e: rm(&cve, 6), e_j_e: rm(&j[..18], 6) };
    assert_eq!(input(servo.step(&rows, &c)), "eJe columns (the dof)");
    let c = DynConfiguration::EyeToHand { c_v_e: RowMajor { data: &cve[..35], rows: 6, cols: 6 }, e_j_e: rm(&j, 6) };
    assert_eq!(input(servo.step(&rows, &c)), "cVe entries");
    assert_eq!(
        input(servo.step(&rows, &DynConfiguration::CameraVelocity)),
        "configuration camera (q̇ is the camera twist): dof"
    );
    let c = DynConfiguration::EyeInHand { c_v_e: rm(&cve, 6), e_j_e: rm(&j, 6) };
    let short = Rows { s_star: &s_star[..7], ..rows };
    assert_eq!(input(servo.step(&short, &c)), "s_star (as s)");
    assert!(matches!(servo.step(&Rows { l_star: None, ..rows }, &c), Err(Error::NotSet { input: "L_star", .. })));
    assert!(matches!(
        DynJointServo::new(0, Gain::default(), InteractionSource::Current),
        Err(Error::SizeMismatch { .. })
    ));
    assert!(matches!(
        DynJointServo::new(17, Gain::default(), InteractionSource::Current),
        Err(Error::CapacityExceeded { input: "JointServo dof", .. })
    ));
    let (servo, _, _) = eye_in_hand_servo(4);
    assert!(matches!(
        servo.with_limits(&[1.0; 3]),
        Err(Error::SizeMismatch { input: "joint velocity limits (dof)", .. })
    ));
    // By name: exactly the matrices the configuration takes.
    let m = ConfigurationMatrices { c_v_e: Some(rm(&cve, 6)), e_j_e: Some(rm(&j, 6)), ..Default::default() };
    assert!(DynConfiguration::from_matrices(RobotConfiguration::EyeInHand, &m).is_ok());
    let e = DynConfiguration::from_matrices(RobotConfiguration::EyeToHandBaseJacobian, &m).unwrap_err();
    assert!(e.to_string().contains("cVe"), "{e}");
    let m = ConfigurationMatrices { c_v_f: Some(rm(&cve, 6)), ..Default::default() };
    let e = DynConfiguration::from_matrices(RobotConfiguration::EyeToHandBaseJacobian, &m).unwrap_err();
    assert!(matches!(e, vs_sim::Error::Core(Error::NotSet { input: "fJe", .. })), "{e}");
}

#[test]
fn steps_allocate_nothing() {
    let (mut servo, cve, j) = eye_in_hand_servo(7);
    let configuration = DynConfiguration::EyeToHand { c_v_e: rm(&cve, 6), e_j_e: rm(&j, 6) };
    let data: Vec<_> = (0..20)
        .map(|k| {
            let (cur, des) = points(k);
            (rows_of(&cur), rows_of(&des))
        })
        .collect();
    let n = allocations(|| {
        for ((s, l), (s_star, l_star)) in &data {
            let rows = Rows { s, s_star, l, l_star: Some(l_star), angles: None };
            servo.step(&rows, &configuration).unwrap();
            assert!(servo.step(&Rows { s_star: &s_star[..3], ..rows }, &configuration).is_err());
        }
    });
    assert_eq!(n, 0);
}
