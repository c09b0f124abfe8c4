//! Proves that the per-iteration calls of hybrid tasks, virtual links, target tracking and interaction-matrix
//! estimation allocate nothing: a counting global allocator counts the heap calls made by this thread while
//! the calls run (per thread, so parallel tests do not mix), error paths included.

mod counting_alloc;
use counting_alloc::allocations;

use nalgebra::{Point3, SMatrix, SVector};
use std::hint::black_box;
use vs_core::estimation::{
    DepthEstimator, Difference, OnlineInteraction, UpdateRule, interaction_from_samples, learn_interaction,
};
use vs_core::features::ellipse::Ellipse;
use vs_core::features::{Select, point::Point};
use vs_core::gain::Gain;
use vs_core::hybrid::{HybridTask, JointLimits, Projector, Secondary, norm_projector};
use vs_core::math::{Mat6, Pose, Vec2, Vec3, Vec6, pose_from_parts};
use vs_core::robot::Configuration;
use vs_core::se3::exp_se3;
use vs_core::stack::Stack;
use vs_core::theta_u::rotation;
use vs_core::tracking::{ConstantAcceleration, ConstantVelocity, Integrator, RateEstimator, Tracker};
use vs_core::virtual_link::VirtualLink;

const SQUARE: [[f64; 3]; 4] = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]];

fn poses() -> (Pose, Pose) {
    let d = std::f64::consts::PI / 180.0;
    (
        pose_from_parts(&Vec3::new(-0.1, -0.1, 1.0), &rotation(&Vec3::new(40.0 * d, 10.0 * d, 60.0 * d))),
        pose_from_parts(&Vec3::new(0.0, 0.0, 0.5), &rotation(&Vec3::zeros())),
    )
}

fn fill(c: &Pose, cd: &Pose, stack: &mut Stack<8>) {
    stack.clear();
    for p in SQUARE {
        let cur = Point::from_camera_point(&(c * Point3::new(p[0], p[1], p[2])).coords).unwrap();
        let des = Point::from_camera_point(&(cd * Point3::new(p[0], p[1], p[2])).coords).unwrap();
        stack.push(&cur, &des, Select::ALL).unwrap();
    }
}

#[test]
fn counting_allocator_counts() {
    assert!(allocations(|| drop(black_box(vec![1u8; 16]))) >= 1);
}

#[test]
fn hybrid_iterations_allocate_nothing() {
    let (c, cd) = poses();
    let desired = Ellipse::from_sphere(&Vec3::new(0.0, 0.0, 1.0), 0.1).unwrap();
    let gain = Gain::constant(0.5).unwrap();
    let mut classic = HybridTask::<5, 6>::new(gain).unwrap();
    let mut large = HybridTask::<8, 6>::new(gain).unwrap().with_projector(Projector::VISP_LARGE).unwrap();
    let mut joint = HybridTask::<8, 7>::new(gain).unwrap();
    let mut e_j_e = SMatrix::<f64, 6, 7>::zeros();
    for i in 0..6 {
        e_j_e[(i, i)] = 1.0;
        e_j_e[(i, 6)] = 0.1 * i as f64;
    }
    let configuration = Configuration::EyeInHand { c_v_e: Mat6::identity(), e_j_e };
    let limits = JointLimits::new(&SVector::<f64, 7>::repeat(-1.0), &SVector::<f64, 7>::repeat(1.0)).unwrap();
    let mut q = SVector::<f64, 7>::repeat(0.5);
    q[0] = 0.95;
    let secondaries = [
        Secondary::None,
        Secondary::Velocity(Vec6::new(0.1, 0.0, 0.0, 0.0, 0.0, 0.0)),
        Secondary::Gradient { gradient: Vec6::repeat(0.1), weight: 0.5 },
        Secondary::Task { e2: Vec6::repeat(0.1), de2_dt: Vec6::repeat(0.01) },
    ];
    let mut points = Stack::<8>::new();
    let n = allocations(|| {
        for k in 0..5 {
            let centre = Vec3::new(0.01 * k as f64, -0.02, 1.2);
            let ellipse = Ellipse::from_sphere(&centre, 0.1).unwrap();
            let mut stack = Stack::<5>::new();
            stack.push(&ellipse, &desired, Select::ALL).unwrap();
            for sec in &secondaries {
                black_box(classic.step(&stack, sec).unwrap());
                black_box(classic.secondary(sec).unwrap());
            }
            black_box(classic.step_with_feedforward(&stack, &SVector::repeat(0.01), &secondaries[1]).unwrap());
            black_box(classic.primary(&stack.error_full(), 5, &stack.interaction_full(), None).unwrap());
            black_box(VirtualLink::from_stack(&stack).unwrap());
            black_box(classic.w_pinv_w());
            fill(&c, &cd, &mut points);
            black_box(large.step(&points, &secondaries[1]).unwrap());
            black_box(norm_projector(&points.error_full(), &points.interaction_full()));
            let q_dot = joint.step_joint(&points, &configuration, &Secondary::None).unwrap();
            let (q2, status) = joint.joint_limit_avoidance(&limits, &q).unwrap();
            black_box((q_dot, q2, status.active(), status.critical()));
            let g = limits.cost_gradient(&q).unwrap();
            black_box(
                joint.step_joint(&points, &configuration, &Secondary::Gradient { gradient: g, weight: 1.0 }).unwrap(),
            );
            black_box(limits.cost(&q).unwrap());
            q[1] += 0.01;
            // Error paths.
            black_box(classic.step(&Stack::<5>::new(), &Secondary::None).unwrap_err());
            black_box(classic.step(&stack, &Secondary::Velocity(Vec6::repeat(f64::NAN))).unwrap_err());
            black_box(limits.velocity(&q, &SVector::repeat(f64::NAN), joint.projector()).unwrap_err());
        }
    });
    assert_eq!(n, 0, "{n} heap calls");
}

#[test]
fn tracking_and_estimation_iterations_allocate_nothing() {
    let (c, cd) = poses();
    let mut stack = Stack::<8>::new();
    let mut integrator = Integrator::<6>::new(0.01).unwrap();
    let mut raw = RateEstimator::<8>::new();
    let mut cv = Tracker::new(ConstantVelocity::<8>::new(1e-6, 1e-8).unwrap());
    let mut ca = Tracker::new(ConstantAcceleration::<8>::new(1e-6, 1e-8).unwrap());
    let mut broyden =
        OnlineInteraction::new(&SMatrix::<f64, 8, 6>::zeros(), 8, UpdateRule::Broyden { alpha: 0.5 }).unwrap();
    let mut rls = OnlineInteraction::new(
        &SMatrix::<f64, 8, 6>::zeros(),
        8,
        UpdateRule::RecursiveLeastSquares { forgetting: 0.9 },
    )
    .unwrap();
    let mut depths = DepthEstimator::<4>::new(&[0.5; 4]).unwrap();
    let v = Vec6::new(0.05, -0.02, 0.03, 0.1, -0.05, 0.2);
    let image = |m: &Pose| {
        SQUARE.map(|p| {
            let x = (m * Point3::new(p[0], p[1], p[2])).coords;
            Vec2::new(x.x / x.z, x.y / x.z)
        })
    };
    let n = allocations(|| {
        let mut pose = c;
        for _ in 0..5 {
            fill(&pose, &cd, &mut stack);
            let e = stack.error_full();
            let l = stack.interaction_full();
            black_box(integrator.update(&Vec6::repeat(0.1)).unwrap());
            black_box(raw.update(&e, &l, &v, 0.04).unwrap());
            black_box(cv.update(&e, &l, &v, 0.04).unwrap());
            black_box(ca.update(&e, &l, &v, 0.04).unwrap());
            let before = image(&pose);
            let s0 = e;
            pose = exp_se3(&v, 0.04).inverse() * pose;
            fill(&pose, &cd, &mut stack);
            black_box(broyden.update(&(stack.error_full() - s0), &(v * 0.04)).unwrap());
            black_box(rls.update(&(stack.error_full() - s0), &(v * 0.04)).unwrap());
            let after = image(&pose);
            black_box(depths.update(&before, &after, &v, 0.04).unwrap());
            black_box(depths.points(&after).unwrap());
            black_box(cv.filter().rate());
            // Error paths.
            black_box(raw.update(&e, &l, &v, -1.0).unwrap_err());
            black_box(depths.update(&before, &after, &v, 0.0).unwrap_err());
        }
        let measure = |d: &Vec6| {
            let m = exp_se3(d, 1.0).inverse() * c;
            let mut s = SVector::<f64, 8>::zeros();
            for (i, p) in SQUARE.iter().enumerate() {
                let x = (m * Point3::new(p[0], p[1], p[2])).coords;
                s[2 * i] = x.x / x.z;
                s[2 * i + 1] = x.y / x.z;
            }
            Ok(s)
        };
        black_box(learn_interaction(measure, &Vec6::repeat(1e-4), Difference::Central).unwrap());
        let dr = SMatrix::<f64, 6, 12>::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
        let ds = SMatrix::<f64, 8, 12>::from_fn(|i, j| (i + j) as f64);
        black_box(interaction_from_samples(&ds, &dr, 1e-9).unwrap());
    });
    assert_eq!(n, 0, "{n} heap calls");
}
