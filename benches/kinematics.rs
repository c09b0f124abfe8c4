//! Per-call cost of the URDF chain: forward kinematics and FK + Jacobian of the Panda-like arm (7 joints),
//! the anchor being pinocchio 4.1 (C++): ≈ 600 ns for FK + frame Jacobian on this kind of machine.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::SMatrix;
use std::hint::black_box;
use visual_servoing::vs_sim::{JacobianFrame, Robot};

fn bench_panda(c: &mut Criterion) {
    let panda = Robot::panda_like().expect("shipped panda_like.urdf");
    let q = [0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.7];
    c.bench_function("panda_like/fkine", |b| b.iter(|| black_box(panda.fkine(black_box(&q)).unwrap())));
    for (name, frame) in [("tip", JacobianFrame::Tip), ("base", JacobianFrame::Base)] {
        let mut j = SMatrix::<f64, 6, 7>::zeros();
        c.bench_function(&format!("panda_like/fkine + jacobian ({name} frame)"), |b| {
            b.iter(|| {
                let pose = panda.jacobian_into(black_box(&q), frame, &mut j).unwrap();
                black_box((pose, &j));
            })
        });
    }
}

fn bench_ur5e(c: &mut Criterion) {
    let ur = Robot::ur5e_like().expect("shipped ur5e_like.urdf");
    let q = [0.2, -1.0, 1.3, -0.7, 1.2, 0.4];
    let mut j = SMatrix::<f64, 6, 6>::zeros();
    c.bench_function("ur5e_like/fkine + jacobian (tip frame)", |b| {
        b.iter(|| {
            let pose = ur.jacobian_into(black_box(&q), JacobianFrame::Tip, &mut j).unwrap();
            black_box((pose, &j));
        })
    });
}

criterion_group!(benches, bench_panda, bench_ur5e);
criterion_main!(benches);
