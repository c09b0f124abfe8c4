//! The simulator's cost: one closed-loop step (project 4 points, control, integrate) measured as a whole
//! 400-iteration run of scenario A divided by 400, and a 1000-run batch (a convergence map) on all cores.
//!
//! `cargo bench --bench simulation -- --warm-up-time 1 --measurement-time 5`

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use std::hint::black_box;
use visual_servoing::vs_core::math::Pose;
use visual_servoing::vs_sim::batch::{Progress, convergence_map};
use visual_servoing::vs_sim::scenario;
use visual_servoing::vs_sim::simulator::{Config, Law, simulate_points};

fn bench_run(c: &mut Criterion) {
    let (c0, cd) = scenario::poses_a();
    let pts = scenario::square();
    let mut g = c.benchmark_group("simulate_points (400 iterations)");
    for law in [Law::Ibvs, Law::PbvsCdTc, Law::TwoHalfD] {
        let cfg = Config { law, ..Config::default() };
        g.bench_function(law.name(), |b| b.iter(|| black_box(simulate_points(&pts, &c0, &cd, &cfg).unwrap())));
    }
    g.finish();
}

fn bench_batch(c: &mut Criterion) {
    let (_, cd) = scenario::poses_a();
    let pts = scenario::square();
    // 1000 initial poses: rotations about the optical axis × tilts, 400 iterations each (no early stop).
    let initial: Vec<Pose> = (0..1000)
        .map(|i| {
            let (a, b) = ((i % 40) as f64 * 9.0 - 180.0, (i / 40) as f64 * 2.5);
            Pose::new(Vector3::new(0.05, -0.05, 0.9), Vector3::new(b.to_radians(), 0.0, a.to_radians()))
        })
        .collect();
    let cfg = Config::default();
    let mut g = c.benchmark_group("batch");
    g.sample_size(10);
    g.bench_function("1000 runs × 400 iterations, IBVS, all cores", |b| {
        b.iter(|| black_box(convergence_map(&pts, &initial, &cd, &cfg, 0.0, &Progress::new())))
    });
    g.finish();
}

criterion_group!(benches, bench_run, bench_batch);
criterion_main!(benches);
