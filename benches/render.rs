//! The renderer's cost: a 640 × 480 bilinear render of ViSP's textured plane (tests/data/visp_images) into a
//! reused buffer, on one core (rows in parallel off) and with rayon.
//!
//! `cargo bench --bench render -- --warm-up-time 1 --measurement-time 5`

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use visual_servoing::vs_core::math::{Pose, Vec3};
use visual_servoing::vs_sim::camera::Camera;
use visual_servoing::vs_sim::image;
use visual_servoing::vs_sim::render::{Interpolation, RenderOptions, Renderer, Target, TexturedPlane};

fn bench_render(c: &mut Criterion) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/visp_images/texture.pgm");
    let texture = image::read(path).unwrap();
    let corners =
        [Vec3::new(-0.2, -0.2, 0.0), Vec3::new(0.2, -0.2, 0.0), Vec3::new(0.2, 0.2, 0.0), Vec3::new(-0.2, 0.2, 0.0)];
    let plane = TexturedPlane::new(texture, corners, Interpolation::Bilinear).unwrap();
    let targets = [Target::from(plane)];
    let cam = Camera::new(800.0, 800.0, 320.0, 240.0, 640, 480).unwrap();
    // The plane fills the image.
    let c_from_o = Pose::new(Vec3::new(0.01, -0.02, 0.3), Vec3::new(0.05, -0.03, 0.1));
    let mut out = vec![0u8; 640 * 480];
    let mut g = c.benchmark_group("render 640×480 textured plane, bilinear");
    for (name, parallel) in [("one core", false), ("rayon", true)] {
        let mut r = Renderer::new(cam, RenderOptions { parallel, ..RenderOptions::VISP }).unwrap();
        g.bench_function(name, |b| b.iter(|| r.render(black_box(&targets), &c_from_o, &mut out).unwrap()));
    }
    g.finish();
}

criterion_group!(benches, bench_render);
criterion_main!(benches);
