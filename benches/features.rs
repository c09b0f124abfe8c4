//! Per-call cost of feature values and interaction matrices (criterion medians go in the README).

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use visual_servoing::vs_core::features::line::Line;
use visual_servoing::vs_core::features::moments::{DepthPlane, MomentAlpha, MomentArea, MomentCentroid, Moments};
use visual_servoing::vs_core::features::point::Point;
use visual_servoing::vs_core::features::{Feature, Select};
use visual_servoing::vs_core::math::Vec3;
use visual_servoing::vs_core::stack::Stack;
use visual_servoing::vs_core::theta_u::{RotationKind, l_omega, rotation, theta_u};

fn points(n: usize) -> Vec<(f64, f64, f64)> {
    (0..n).map(|i| (0.1 * (i as f64).cos(), 0.1 * (i as f64).sin(), 0.5 + 0.01 * i as f64)).collect()
}

fn bench_points(c: &mut Criterion) {
    for n in [4usize, 8] {
        let pts = points(n);
        c.bench_function(&format!("points/{n}: s and L_s"), |b| {
            b.iter(|| {
                let mut s = [[0.0; 2]; 8];
                let mut l = [[[0.0; 6]; 2]; 8];
                for (i, &(x, y, z)) in black_box(&pts).iter().enumerate() {
                    let p = Point::new(x, y, z).unwrap();
                    let mut row = [0.0; 2];
                    p.write(&mut row, &mut l[i]);
                    s[i] = row;
                }
                black_box((s, l))
            })
        });
        c.bench_function(&format!("points/{n}: stacked into Stack<8>"), |b| {
            let desired = Point::new(0.0, 0.0, 0.5).unwrap();
            let mut stack = Stack::<16>::new();
            b.iter(|| {
                stack.clear();
                for &(x, y, z) in black_box(&pts) {
                    stack.push(&Point::new(x, y, z).unwrap(), &desired, Select::ALL).unwrap();
                }
                black_box(&stack.error_full());
            })
        });
    }
}

fn bench_lines(c: &mut Criterion) {
    let lines = [(0.1, 0.0), (0.1, 1.5), (-0.1, 0.2), (-0.1, 1.8)];
    c.bench_function("lines/4: s and L_s", |b| {
        b.iter(|| {
            let mut out = [(0.0, [[0.0; 6]; 2]); 4];
            for (i, &(rho, theta)) in black_box(&lines).iter().enumerate() {
                let l = Line::new(rho, theta, 0.0, 0.0, 2.0).unwrap();
                out[i] = (l.s()[0], l.interaction().transpose().into());
            }
            black_box(out)
        })
    });
}

fn bench_moments(c: &mut Criterion) {
    let square = [[-0.1, -0.12], [0.11, -0.1], [0.1, 0.1], [-0.1, 0.1]];
    let plane = DepthPlane::new(0.05, -0.02, 2.0).unwrap();
    for order in [3usize, 6] {
        let name = format!("moments: 4-vertex polygon to order {order}, area + centroid + α with their L");
        c.bench_function(&name, |b| {
            b.iter(|| {
                let m = Moments::from_polygon_xy_to_order(black_box(&square), order).unwrap();
                let a = MomentArea::new(&m, &plane).unwrap();
                let g = MomentCentroid::new(&m, &plane).unwrap();
                let al = MomentAlpha::new(&m, &plane).unwrap();
                black_box((a.interaction(), g.interaction(), al.interaction()))
            })
        });
    }
}

fn bench_theta_u(c: &mut Criterion) {
    let r = rotation(&Vec3::new(0.4, -0.3, 1.1));
    c.bench_function("theta-u: θu(R) and L_ω", |b| {
        b.iter(|| {
            let tu = theta_u(black_box(&r));
            black_box(l_omega(&tu, RotationKind::CdRc))
        })
    });
}

criterion_group!(benches, bench_points, bench_lines, bench_moments, bench_theta_u);
criterion_main!(benches);
