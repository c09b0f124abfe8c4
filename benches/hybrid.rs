//! One hybrid-task iteration (the task-function approach of `vs_core::hybrid`): the chapter's sphere example —
//! build the ellipse of the sphere from its centre, fill a `Stack<5>`, compute `v` with a velocity along the
//! free degrees of freedom (classic and large projector) — and the 4-point task with the large projector,
//! and a 7-joint arm with joint-limit avoidance. Inputs cycle through a precomputed 400-step trajectory.
//! The plain 4-point IBVS step is timed in the same run for comparison.
//!
//! `cargo bench --bench hybrid -- --warm-up-time 1 --measurement-time 3`

mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{SMatrix, SVector};
use std::hint::black_box;
use visual_servoing::vs_core::features::{Select, ellipse::Ellipse};
use visual_servoing::vs_core::gain::Gain;
use visual_servoing::vs_core::hybrid::{HybridTask, JointLimits, Projector, Secondary};
use visual_servoing::vs_core::law::{InteractionSource, Servo};
use visual_servoing::vs_core::math::{Mat6, Vec3, Vec6, pose_from_parts};
use visual_servoing::vs_core::robot::Configuration;
use visual_servoing::vs_core::se3::exp_se3;
use visual_servoing::vs_core::stack::Stack;
use visual_servoing::vs_core::theta_u::rotation;

const RADIUS: f64 = 0.1;

/// The sphere's centre in the camera frame along 400 steps of the orbit of the chapter's example.
fn sphere_trajectory(desired: &Ellipse) -> Vec<Vec3> {
    let mut c_from_o = pose_from_parts(&Vec3::new(0.15, -0.1, 1.3), &rotation(&Vec3::zeros()));
    let mut task = HybridTask::<5, 6>::new(Gain::constant(0.5).unwrap()).unwrap();
    let sec = Secondary::Velocity(Vec6::new(0.2, 0.0, 0.0, 0.0, 0.0, 0.0));
    let mut out = Vec::new();
    for _ in 0..400 {
        let centre = c_from_o.translation.vector;
        out.push(centre);
        let mut stack = Stack::<5>::new();
        stack.push(&Ellipse::from_sphere(&centre, RADIUS).unwrap(), desired, Select::ALL).unwrap();
        let v = task.step(&stack, &sec).unwrap();
        c_from_o = exp_se3(&v, 0.04).inverse() * c_from_o;
    }
    out
}

fn bench_sphere(c: &mut Criterion) {
    let desired = Ellipse::from_sphere(&Vec3::new(0.0, 0.0, 1.0), RADIUS).unwrap();
    let centres = sphere_trajectory(&desired);
    let sec = Secondary::Velocity(Vec6::new(0.2, 0.0, 0.0, 0.0, 0.0, 0.0));
    for (name, projector) in [("classic projector", Projector::Classic), ("large projector", Projector::VISP_LARGE)] {
        let mut task =
            HybridTask::<5, 6>::new(Gain::constant(0.5).unwrap()).unwrap().with_projector(projector).unwrap();
        let mut k = 0usize;
        c.bench_function(&format!("hybrid sphere/ellipse + Stack<5> + HybridTask, {name}"), |b| {
            b.iter(|| {
                let centre = black_box(&centres[k]);
                k = (k + 1) % centres.len();
                let mut stack = Stack::<5>::new();
                stack.push(&Ellipse::from_sphere(centre, RADIUS).unwrap(), &desired, Select::ALL).unwrap();
                black_box(task.step(&stack, &sec).unwrap())
            })
        });
    }
}

fn bench_points(c: &mut Criterion) {
    let common::Trajectory { points, desired, .. } = common::trajectory();
    let mut stack = Stack::<8>::new();
    let mut k = 0usize;
    let mut servo = Servo::<8>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current);
    c.bench_function("hybrid 4 points/reference: plain Servo::step (no secondary task)", |b| {
        b.iter(|| {
            common::fill(&mut stack, black_box(&points[k]), &desired);
            k = (k + 1) % points.len();
            black_box(servo.step(&stack).unwrap())
        })
    });
    let mut large =
        HybridTask::<8, 6>::new(Gain::constant(0.5).unwrap()).unwrap().with_projector(Projector::VISP_LARGE).unwrap();
    let sec = Secondary::Velocity(Vec6::new(0.1, 0.0, 0.0, 0.0, 0.0, 0.0));
    c.bench_function("hybrid 4 points/4 points + Stack<8> + HybridTask, large projector", |b| {
        b.iter(|| {
            common::fill(&mut stack, black_box(&points[k]), &desired);
            k = (k + 1) % points.len();
            black_box(large.step(&stack, &sec).unwrap())
        })
    });
    let mut e_j_e = SMatrix::<f64, 6, 7>::zeros();
    for i in 0..6 {
        e_j_e[(i, i)] = 1.0;
    }
    for (i, x) in [0.5, 0.2, 0.0, 0.0, 0.0, 0.3].iter().enumerate() {
        e_j_e[(i, 6)] = *x;
    }
    let configuration = Configuration::EyeInHand { c_v_e: Mat6::identity(), e_j_e };
    let limits = JointLimits::new(&SVector::<f64, 7>::repeat(-1.0), &SVector::<f64, 7>::repeat(1.0)).unwrap();
    let mut q = SVector::<f64, 7>::repeat(0.3);
    q[0] = 0.9;
    let mut joint = HybridTask::<8, 7>::new(Gain::constant(0.5).unwrap()).unwrap();
    c.bench_function("hybrid 4 points/7 joints: Stack<8> + J = L cVe eJe + HybridTask + joint limits", |b| {
        b.iter(|| {
            common::fill(&mut stack, black_box(&points[k]), &desired);
            k = (k + 1) % points.len();
            let q_dot = joint.step_joint(&stack, &configuration, &Secondary::None).unwrap();
            let (q2, _) = joint.joint_limit_avoidance(&limits, black_box(&q)).unwrap();
            black_box(q_dot + q2)
        })
    });
}

criterion_group!(benches, bench_sphere, bench_points);
criterion_main!(benches);
