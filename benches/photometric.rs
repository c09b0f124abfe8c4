//! Photometric servoing per step: luminance `s` and `L_I` of a 320 × 240 image (issue 11's goal ≤ 1 ms on
//! one core) and one photometric step, `H = LᵀL` and `Lᵀe` accumulated over its 66 000 rows and the 6×6
//! solve (goal ≤ 2 ms); also the step with a kept desired `H` (only `Lᵀe`) and a 4 × 4 DCT projection.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use visual_servoing::vs_core::features::dct::dct_basis;
use visual_servoing::vs_core::features::eigenspace::Subspace;
use visual_servoing::vs_core::features::luminance::{Depth, Luminance, error};
use visual_servoing::vs_core::image::ImageView;
use visual_servoing::vs_core::intrinsics::Intrinsics;
use visual_servoing::vs_core::photometric::{HessianSource, PhotometricServo};

const W: usize = 320;
const H: usize = 240;

fn image(shift: f64) -> Vec<u8> {
    (0..W * H)
        .map(|k| {
            let (i, j) = ((k / W) as f64, (k % W) as f64 + shift);
            (128.0 + 60.0 * (j / 7.0).sin() * (i / 11.0).cos() + 40.0 * ((i + 2.0 * j) / 13.0).sin()) as u8
        })
        .collect()
}

fn bench_photometric(c: &mut Criterion) {
    let (current, desired) = (image(0.7), image(0.0));
    let lum = Luminance::new(Intrinsics::new(400.0, 400.0, 160.0, 120.0).unwrap(), 10).unwrap();
    let view = ImageView::new(&current, W, H).unwrap();
    let n = lum.len(&view).unwrap();
    let (mut s, mut s_star, mut e) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut l = vec![[0.0; 6]; n];
    c.bench_function("luminance 320x240: s and L", |b| {
        b.iter(|| lum.write(black_box(&view), Depth::Constant(0.6), &mut s, &mut l).unwrap())
    });
    lum.write_values(&ImageView::new(&desired, W, H).unwrap(), &mut s_star).unwrap();
    error(&s, &s_star, &mut e).unwrap();
    let mut servo = PhotometricServo::new(30.0, 0.01, HessianSource::Current).unwrap();
    c.bench_function("photometric step 320x240: H, Lᵀe, solve", |b| {
        b.iter(|| servo.step(black_box(&l), black_box(&e), None).unwrap())
    });
    let weights = vec![0.5; n];
    c.bench_function("photometric step 320x240 weighted", |b| {
        b.iter(|| servo.step(black_box(&l), black_box(&e), Some(&weights)).unwrap())
    });
    let mut kept = PhotometricServo::new(30.0, 0.01, HessianSource::Desired).unwrap();
    c.bench_function("photometric step 320x240, kept desired H: Lᵀe, solve", |b| {
        b.iter(|| kept.step(black_box(&l), black_box(&e), None).unwrap())
    });
    let k = 4;
    let mut basis = vec![0.0; k * k * n];
    dct_basis(H - 20, W - 20, k, &mut basis).unwrap();
    let space = Subspace::new(&basis, None, n).unwrap();
    let (mut coef, mut l_c) = (vec![0.0; k * k], vec![[0.0; 6]; k * k]);
    c.bench_function("DCT 4x4 of 320x240: c and L_c", |b| {
        b.iter(|| {
            space.coefficients(black_box(&s), &mut coef).unwrap();
            space.interaction(black_box(&l), &mut l_c).unwrap();
        })
    });
}

criterion_group!(benches, bench_photometric);
criterion_main!(benches);
