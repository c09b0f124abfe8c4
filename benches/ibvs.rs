//! One complete control-loop iteration, as ViSP's `bench/bench_ibvs.cpp` times it: 4-point IBVS (update 4
//! points from new `(x, y, Z)`, fill a `Stack<8>`, compute `v`) with current, desired and mean interaction;
//! and the position-based and 2½-D iterations. Inputs cycle through the 400-step scenario-A trajectory
//! (precomputed), as in ViSP's bench. ViSP 3.5 takes ≈ 8.4 µs (current), 5.6 µs (desired), 8.7 µs (mean).
//!
//! `cargo bench --bench ibvs -- --warm-up-time 1 --measurement-time 3`

mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use visual_servoing::vs_core::features::point::Point;
use visual_servoing::vs_core::gain::Gain;
use visual_servoing::vs_core::law::{InteractionSource, Servo};
use visual_servoing::vs_core::pbvs::{PbvsKind, PositionBased, TwoHalfD, pbvs_stack, theta_u_feature};
use visual_servoing::vs_core::solve::Solver;
use visual_servoing::vs_core::stack::Stack;
use visual_servoing::vs_core::theta_u::RotationKind;
use visual_servoing::vs_sim::scenario;

fn bench_ibvs(c: &mut Criterion) {
    let sc = common::trajectory();
    let variants: [(&str, InteractionSource, Solver); 4] = [
        ("current", InteractionSource::Current, Solver::new()),
        ("desired", InteractionSource::Desired, Solver::new()),
        ("mean", InteractionSource::Mean, Solver::new()),
        ("current, SVD only", InteractionSource::Current, Solver::new().svd_only()),
    ];
    for (name, source, solver) in variants {
        let mut servo = Servo::<8>::new(Gain::constant(scenario::GAIN).unwrap(), source).with_solver(solver).unwrap();
        let mut stack = Stack::<8>::new();
        let mut k = 0usize;
        c.bench_function(&format!("ibvs 4 points/{name}: 4 points + Stack<8> + v"), |b| {
            b.iter(|| {
                let pts = black_box(&sc.points[k]);
                k = (k + 1) % sc.points.len();
                common::fill(&mut stack, pts, &sc.desired);
                black_box(servo.step(&stack).unwrap())
            })
        });
    }
}

/// The parts of the current-interaction iteration: filling the stack, and the law on a filled stack.
fn bench_parts(c: &mut Criterion) {
    let sc = common::trajectory();
    let mut stack = Stack::<8>::new();
    let mut k = 0usize;
    c.bench_function("ibvs parts/4 points + Stack<8> only", |b| {
        b.iter(|| {
            let pts = black_box(&sc.points[k]);
            k = (k + 1) % sc.points.len();
            common::fill(&mut stack, pts, &sc.desired);
            black_box(&stack.error_full());
        })
    });
    let stacks: Vec<Stack<8>> = sc
        .points
        .iter()
        .map(|pts| {
            let mut s = Stack::<8>::new();
            common::fill(&mut s, pts, &sc.desired);
            s
        })
        .collect();
    for (name, solver) in [("normal equations", Solver::new()), ("SVD", Solver::new().svd_only())] {
        let mut servo = Servo::<8>::new(Gain::constant(scenario::GAIN).unwrap(), InteractionSource::Current)
            .with_solver(solver)
            .unwrap();
        c.bench_function(&format!("ibvs parts/Servo::step only, current, {name}"), |b| {
            b.iter(|| {
                let s = black_box(&stacks[k]);
                k = (k + 1) % stacks.len();
                black_box(servo.step(s).unwrap())
            })
        });
        c.bench_function(&format!("ibvs parts/Solver::solve only, {name}"), |b| {
            b.iter(|| {
                let s = black_box(&stacks[k]);
                k = (k + 1) % stacks.len();
                black_box(solver.solve(&s.interaction_full(), 8, &s.error_full()))
            })
        });
    }
}

fn bench_pbvs(c: &mut Criterion) {
    let sc = common::trajectory();
    for (name, kind) in [("cdtc_tu", PbvsKind::CdTc), ("ctoc_tu", PbvsKind::CTo)] {
        let mut law = PositionBased::new(Gain::constant(scenario::GAIN).unwrap(), kind);
        let mut k = 0usize;
        c.bench_function(&format!("pbvs {name}/closed form from cMo, c*Mo"), |b| {
            b.iter(|| {
                let p = black_box(&sc.poses[k]);
                k = (k + 1) % sc.poses.len();
                black_box(law.step(p, &sc.cd_from_o).unwrap())
            })
        });
        let mut servo = Servo::<6>::new(Gain::constant(scenario::GAIN).unwrap(), InteractionSource::Current);
        let mut stack = Stack::<6>::new();
        c.bench_function(&format!("pbvs {name}/Stack<6> + Servo"), |b| {
            b.iter(|| {
                let p = black_box(&sc.poses[k]);
                k = (k + 1) % sc.poses.len();
                pbvs_stack(kind, p, &sc.cd_from_o, RotationKind::CdRc, &mut stack).unwrap();
                black_box(servo.step(&stack).unwrap())
            })
        });
    }
}

fn bench_2half_d(c: &mut Criterion) {
    let sc = common::trajectory();
    let des = Point::from_camera_point(&sc.cd_from_o.translation.vector).unwrap();
    let mut law = TwoHalfD::new(Gain::constant(scenario::GAIN).unwrap());
    let mut k = 0usize;
    c.bench_function("2half_d/closed form from cMo, c*Mo", |b| {
        b.iter(|| {
            let p = black_box(&sc.poses[k]);
            k = (k + 1) % sc.poses.len();
            let cur = Point::from_camera_point(&p.translation.vector).unwrap();
            let tu = theta_u_feature(p, &sc.cd_from_o, RotationKind::CdRc);
            black_box(law.step(&cur, &des, &tu).unwrap())
        })
    });
    let mut servo = Servo::<6>::new(Gain::constant(scenario::GAIN).unwrap(), InteractionSource::Current);
    let mut stack = Stack::<6>::new();
    c.bench_function("2half_d/Stack<6> + Servo", |b| {
        b.iter(|| {
            let p = black_box(&sc.poses[k]);
            k = (k + 1) % sc.poses.len();
            let cur = Point::from_camera_point(&p.translation.vector).unwrap();
            let tu = theta_u_feature(p, &sc.cd_from_o, RotationKind::CdRc);
            TwoHalfD::stack(&cur, &des, &tu, &mut stack).unwrap();
            black_box(servo.step(&stack).unwrap())
        })
    });
}

criterion_group!(benches, bench_ibvs, bench_parts, bench_pbvs, bench_2half_d);
criterion_main!(benches);
