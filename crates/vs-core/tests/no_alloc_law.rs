//! Proves that the per-iteration calls of the control laws allocate nothing: a counting global allocator
//! counts the heap calls made by this thread while the calls run (fast path and SVD fallback, every
//! interaction source and inversion, sequencing, feed-forward, diagnostics, positivity, position-based and
//! 2½-D laws, and their error paths).

mod counting_alloc;
use counting_alloc::allocations;

use nalgebra::{Point3, SMatrix, SVector};
use std::hint::black_box;
use vs_core::diagnostics::DiagnosticsLevel;
use vs_core::features::{Select, point::Point};
use vs_core::gain::{Gain, GainInput};
use vs_core::law::{InteractionSource, Inversion, Servo};
use vs_core::limits::scale_to_limits;
use vs_core::math::{Mat6, Pose, Vec3, Vec6, pose_from_parts};
use vs_core::pbvs::{PbvsKind, PositionBased, TwoHalfD, TwoHalfDSecond, pbvs_stack, theta_u_feature};
use vs_core::robot::{Configuration, JointServo};
use vs_core::solve::{Solver, svd};
use vs_core::stack::Stack;
use vs_core::theta_u::{RotationKind, rotation};

const SQUARE: [[f64; 3]; 4] = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]];

fn poses() -> (Pose, Pose) {
    let d = std::f64::consts::PI / 180.0;
    (
        pose_from_parts(&Vec3::new(-0.1, -0.1, 1.0), &rotation(&Vec3::new(40.0 * d, 10.0 * d, 60.0 * d))),
        pose_from_parts(&Vec3::new(0.0, 0.0, 0.5), &rotation(&Vec3::zeros())),
    )
}

fn fill<const K: usize>(obj: &[[f64; 3]], c: &Pose, cd: &Pose, stack: &mut Stack<K>) {
    stack.clear();
    for p in obj {
        let cur = Point::from_camera_point(&(c * Point3::new(p[0], p[1], p[2])).coords).unwrap();
        let des = Point::from_camera_point(&(cd * Point3::new(p[0], p[1], p[2])).coords).unwrap();
        stack.push(&cur, &des, Select::ALL).unwrap();
    }
}

#[test]
fn ibvs_iterations_allocate_nothing() {
    let (c, cd) = poses();
    let mut stack = Stack::<8>::new();
    let gains =
        [Gain::constant(0.5).unwrap(), Gain::adaptive(4.0, 0.4, 30.0).unwrap().with_input(GainInput::ErrorNorm)];
    let sources = [InteractionSource::Current, InteractionSource::Desired, InteractionSource::Mean];
    let inversions = [Inversion::PseudoInverse, Inversion::Transpose, Inversion::DampedLeastSquares { damping: 0.05 }];
    for g in gains {
        for source in sources {
            for inversion in inversions {
                for solver in [Solver::new(), Solver::new().svd_only()] {
                    for level in [DiagnosticsLevel::Basic, DiagnosticsLevel::Full] {
                        let mut servo = Servo::<8>::new(g, source)
                            .with_solver(solver)
                            .unwrap()
                            .with_inversion(inversion)
                            .unwrap()
                            .with_diagnostics(level);
                        let n = allocations(|| {
                            for k in 0..5 {
                                fill(&SQUARE, &c, &cd, &mut stack);
                                black_box(servo.step(&stack).unwrap());
                                black_box(servo.step_sequenced(&stack, 0.04 * k as f64).unwrap());
                                black_box(servo.step_with_feedforward(&stack, &Vec6::repeat(0.01)).unwrap());
                                black_box(servo.diagnostics());
                                black_box(servo.positivity(&stack, &stack.interaction_full()).unwrap());
                            }
                        });
                        assert_eq!(n, 0, "{source:?} {inversion:?} {level:?}: {n} heap calls");
                    }
                }
            }
        }
    }
}

#[test]
fn user_defined_rank_deficient_and_error_paths_allocate_nothing() {
    let (c, cd) = poses();
    let mut stack = Stack::<8>::new();
    fill(&SQUARE, &c, &cd, &mut stack);
    let l = stack.interaction_full();
    let cm = SMatrix::<f64, 6, 8>::from_fn(|i, j| if i == j % 6 { 1.0 } else { 0.1 });
    let mut aligned = Stack::<6>::new();
    fill(&[[-0.1, 0.0, 0.0], [0.0, 0.0, 0.0], [0.1, 0.0, 0.0]], &c, &cd, &mut aligned);
    let mut small = Stack::<8>::new();
    fill(&SQUARE[..3], &c, &cd, &mut small);
    let mut user_l = Servo::<8>::new(Gain::constant(0.5).unwrap(), InteractionSource::UserDefined);
    let mut user_c = Servo::<8>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current)
        .with_inversion(Inversion::UserDefined)
        .unwrap();
    let mut k6 = Servo::<6>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current);
    let mut k4 = Servo::<4>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current);
    let mut two = Stack::<4>::new();
    fill(&SQUARE[..2], &c, &cd, &mut two);
    let n = allocations(|| {
        // Not set yet, then set: typed errors and results, no allocation.
        black_box(user_l.step(&stack).unwrap_err());
        black_box(user_c.step(&stack).unwrap_err());
        user_l.set_user_interaction(&l, 8).unwrap();
        user_c.set_combination(&cm, 8).unwrap();
        for _ in 0..3 {
            black_box(user_l.step(&stack).unwrap());
            black_box(user_c.step(&stack).unwrap());
            black_box(user_c.step_with_feedforward(&stack, &Vec6::repeat(0.01)).unwrap());
            black_box(user_c.positivity(&stack, &l).unwrap());
            black_box(user_l.step(&small).unwrap_err());
            black_box(k6.step(&aligned).unwrap());
            black_box(k4.step(&two).unwrap());
            black_box(k6.step(&Stack::<6>::new()).unwrap_err());
            black_box(user_c.step_sequenced(&stack, f64::NAN).unwrap_err());
        }
        black_box(svd(&l));
        black_box(Solver::new().pseudo_inverse(&l, 8));
    });
    assert_eq!(n, 0, "{n} heap calls");
}

#[test]
fn position_based_iterations_allocate_nothing() {
    let (c, cd) = poses();
    let mut servo = Servo::<6>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current);
    let mut stack = Stack::<6>::new();
    let mut laws = [
        PositionBased::new(Gain::constant(0.5).unwrap(), PbvsKind::CTo),
        PositionBased::new(Gain::constant(0.5).unwrap(), PbvsKind::CdTc),
    ];
    let mut two = TwoHalfD::new(Gain::constant(0.5).unwrap());
    let mut second = TwoHalfDSecond::new(Gain::constant(0.5).unwrap());
    let n = allocations(|| {
        for _ in 0..5 {
            for (law, kind) in laws.iter_mut().zip([PbvsKind::CTo, PbvsKind::CdTc]) {
                black_box(law.step(&c, &cd).unwrap());
                pbvs_stack(kind, &c, &cd, RotationKind::CdRc, &mut stack).unwrap();
                black_box(servo.step(&stack).unwrap());
            }
            let cur = Point::from_camera_point(&c.translation.vector).unwrap();
            let des = Point::new(0.0, 0.0, 0.5).unwrap();
            let tu = theta_u_feature(&c, &cd, RotationKind::CdRc);
            black_box(two.step(&cur, &des, &tu).unwrap());
            TwoHalfD::stack(&cur, &des, &tu, &mut stack).unwrap();
            black_box(servo.step(&stack).unwrap());
            let cd_from_c = cd * c.inverse();
            black_box(second.step(&cd_from_c, &cur, &des, &tu).unwrap());
            TwoHalfDSecond::stack(&cd_from_c, &cur, &des, &tu, &mut stack).unwrap();
            black_box(servo.step(&stack).unwrap());
        }
    });
    assert_eq!(n, 0, "{n} heap calls");
}

#[test]
fn joint_space_iterations_allocate_nothing() {
    let (c, cd) = poses();
    let mut stack = Stack::<8>::new();
    fill(&SQUARE, &c, &cd, &mut stack);
    let mut j4 = SMatrix::<f64, 6, 4>::zeros();
    for (i, j) in [(0, 0), (1, 1), (2, 2), (5, 3)] {
        j4[(i, j)] = 1.0;
    }
    let configs = [
        Configuration::EyeInHand { c_v_e: Mat6::identity(), e_j_e: j4 },
        Configuration::EyeToHand { c_v_e: Mat6::identity(), e_j_e: j4 },
        Configuration::EyeToHandFixedFrame { c_v_f: Mat6::identity(), f_v_e: Mat6::identity(), e_j_e: j4 },
        Configuration::EyeToHandBaseJacobian { c_v_f: Mat6::identity(), f_j_e: j4 },
    ];
    let mut joint = JointServo::<8, 4>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current)
        .unwrap()
        .with_limits(SVector::<f64, 4>::repeat(0.1))
        .unwrap();
    let mut servo = Servo::<8>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current)
        .with_velocity_limits(Vec6::repeat(0.1))
        .unwrap();
    let n = allocations(|| {
        for cfg in &configs {
            black_box(joint.step(&stack, cfg).unwrap());
        }
        black_box(joint.step(&stack, &Configuration::CameraVelocity).unwrap_err());
        black_box(servo.step(&stack).unwrap());
        black_box(scale_to_limits(&Vec6::repeat(2.0), &Vec6::repeat(1.0)).unwrap());
    });
    assert_eq!(n, 0, "{n} heap calls");
}
