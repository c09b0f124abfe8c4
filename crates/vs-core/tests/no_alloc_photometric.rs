//! Proves that the per-step calls of photometric servoing allocate nothing: luminance `s` and `L` (u8 and
//! float views, constant depth and depth map), `e = s − s*`, the eigenspace and DCT projections, the
//! photometric law (both `H` sources, weights, SVD fallback), and their error paths.

mod counting_alloc;
use counting_alloc::allocations;

use std::hint::black_box;
use vs_core::features::dct::dct_basis;
use vs_core::features::eigenspace::Subspace;
use vs_core::features::luminance::{Depth, Luminance, error};
use vs_core::image::ImageView;
use vs_core::intrinsics::Intrinsics;
use vs_core::photometric::{HessianSource, PhotometricServo};

#[test]
fn photometric_steps_allocate_nothing() {
    let (w, h) = (64usize, 48usize);
    let pixels: Vec<u8> = (0..w * h).map(|k| ((k * 7 + (k / w) * 13) % 251) as u8).collect();
    let floats: Vec<f32> = pixels.iter().map(|&p| f32::from(p)).collect();
    let depth = vec![0.7; w * h];
    let lum = Luminance::new(Intrinsics::new(300.0, 300.0, 32.0, 24.0).unwrap(), 10).unwrap();
    let n = (h - 20) * (w - 20);
    let (mut s, mut s_star, mut e) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut l = vec![[0.0; 6]; n];
    let weights = vec![0.5; n];
    let k = 3;
    let mut basis = vec![0.0; k * k * n];
    dct_basis(h - 20, w - 20, k, &mut basis).unwrap();
    let mean = vec![100.0; n];
    let (mut c, mut c_star, mut l_c) = (vec![0.0; k * k], vec![0.0; k * k], vec![[0.0; 6]; k * k]);
    let mut e_c = vec![0.0; k * k];
    let mut current = PhotometricServo::new(30.0, 0.01, HessianSource::Current).unwrap();
    let mut desired = PhotometricServo::new(30.0, 0.01, HessianSource::Desired).unwrap();
    let count = allocations(|| {
        let image = ImageView::new(&pixels, w, h).unwrap();
        let fimage = ImageView::new(&floats, w, h).unwrap();
        let map = ImageView::new(&depth, w, h).unwrap();
        lum.write_values(&image, &mut s_star).unwrap();
        lum.write(&fimage, Depth::Constant(0.7), &mut s, &mut l).unwrap();
        lum.write(&image, Depth::Map(map), &mut s, &mut l).unwrap();
        error(&s, &s_star, &mut e).unwrap();
        for _ in 0..3 {
            black_box(current.step(&l, &e, None).unwrap());
            black_box(current.step(&l, &e, Some(&weights)).unwrap());
            black_box(desired.step(&l, &e, None).unwrap());
            black_box(desired.step(&l, &e, Some(&weights)).unwrap());
        }
        for m in [None, Some(mean.as_slice())] {
            let space = Subspace::new(&basis, m, n).unwrap();
            space.coefficients(&s, &mut c).unwrap();
            space.coefficients(&s_star, &mut c_star).unwrap();
            space.interaction(&l, &mut l_c).unwrap();
            error(&c, &c_star, &mut e_c).unwrap();
            black_box(current.step(&l_c, &e_c, None).unwrap());
        }
        // The SVD fallback and the error paths.
        black_box(current.step(&[[0.0; 6]; 8], &[1.0; 8], None).unwrap());
        black_box(current.step(&l, &e[1..], None).unwrap_err());
        black_box(current.step(&l, &e, Some(&weights[1..])).unwrap_err());
        black_box(lum.write(&image, Depth::Constant(f64::NAN), &mut s, &mut l).unwrap_err());
        black_box(lum.write(&image, Depth::Constant(1.0), &mut s[1..], &mut l).unwrap_err());
        black_box(Subspace::new(&basis, None, n + 1).unwrap_err());
    });
    assert_eq!(count, 0, "photometric per-step calls allocated {count} times");
    assert!(black_box(l.iter().any(|r| r[0] != 0.0)));
}
