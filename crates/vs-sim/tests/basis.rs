//! Compressed-luminance bases: PCA learnt from samples around a desired luminance (orthonormal, mean,
//! spans the samples, `L_c = Uᵀ L_s` against finite differences of the coefficients along `L`), the DCT
//! block, and bad input.

use vs_core::features::luminance::{Depth, Luminance};
use vs_core::image::ImageView;
use vs_core::intrinsics::Intrinsics;
use vs_sim::basis::Basis;

/// `(s, L)` of a smooth 64 × 48 image.
fn luminance() -> (Vec<f64>, Vec<[f64; 6]>) {
    let (w, h) = (64, 48);
    let pixels: Vec<u8> = (0..w * h)
        .map(|k| {
            let (i, j) = ((k / w) as f64, (k % w) as f64);
            (128.0 + 60.0 * (j / 6.0).sin() * (i / 9.0).cos() + 30.0 * ((i + 2.0 * j) / 11.0).sin()) as u8
        })
        .collect();
    let lum = Luminance::new(Intrinsics::new(300.0, 300.0, 32.0, 24.0).unwrap(), 10).unwrap();
    let image = ImageView::new(&pixels, w, h).unwrap();
    let n = lum.len(&image).unwrap();
    let (mut s, mut l) = (vec![0.0; n], vec![[0.0; 6]; n]);
    lum.write(&image, Depth::Constant(0.8), &mut s, &mut l).unwrap();
    (s, l)
}

/// `s + L v` (first order in the motion `v`).
fn moved(s: &[f64], l: &[[f64; 6]], v: &[f64; 6]) -> Vec<f64> {
    s.iter().zip(l).map(|(s, r)| s + (0..6).map(|j| r[j] * v[j]).sum::<f64>()).collect()
}

#[test]
fn pca_learns_the_span_of_the_samples_and_its_interaction_is_exact() {
    let (s, l) = luminance();
    let n = s.len();
    // Samples around the desired pose: motions along three twists, two amplitudes each, and s itself.
    let twists = [[1e-3, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 2e-3, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0, 1e-3]];
    let mut samples = s.clone();
    for v in &twists {
        for a in [1.0, -0.5] {
            samples.extend(moved(&s, &l, &v.map(|x| a * x)));
        }
    }
    let basis = Basis::pca(&samples, n, 3).unwrap();
    assert_eq!((basis.dim(), basis.len()), (3, n));
    let sigma = basis.singular_values();
    assert!(sigma.windows(2).all(|p| p[0] >= p[1]));
    assert!(sigma[3] < 1e-9 * sigma[0], "three directions only: {sigma:?}");
    let mean = basis.mean().unwrap();
    for (i, m) in mean.iter().enumerate() {
        let want = samples.chunks(n).map(|c| c[i]).sum::<f64>() / 7.0;
        assert!((m - want).abs() < 1e-9);
    }
    let u = basis.view().unwrap();
    for a in 0..3 {
        for b in 0..3 {
            let dot: f64 = u.vector(a).unwrap().iter().zip(u.vector(b).unwrap()).map(|(x, y)| x * y).sum();
            assert!((dot - f64::from(u8::from(a == b))).abs() < 1e-10);
        }
    }
    // Every sample is mean + U c.
    let mut c = [0.0; 3];
    for sample in samples.chunks(n) {
        u.coefficients(sample, &mut c).unwrap();
        let worst = (0..n)
            .map(|i| (mean[i] + (0..3).map(|j| u.vector(j).unwrap()[i] * c[j]).sum::<f64>() - sample[i]).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "{worst}");
    }
    // L_c against central differences of c(s + t L e_axis).
    let mut l_c = [[0.0; 6]; 3];
    u.interaction(&l, &mut l_c).unwrap();
    let h = 1e-4;
    let mut worst = 0.0f64;
    for axis in 0..6 {
        let mut e = [0.0; 6];
        e[axis] = h;
        let (mut cp, mut cm) = ([0.0; 3], [0.0; 3]);
        u.coefficients(&moved(&s, &l, &e), &mut cp).unwrap();
        u.coefficients(&moved(&s, &l, &e.map(|x| -x)), &mut cm).unwrap();
        for j in 0..3 {
            worst = worst.max(((cp[j] - cm[j]) / (2.0 * h) - l_c[j][axis]).abs() / l_c[j][axis].abs().max(1.0));
        }
    }
    println!("PCA: max relative |L_c − FD| = {worst:e}");
    assert!(worst < 1e-7, "{worst:e}");
    // The coefficients of the learnt twists' samples are not zero: the basis sees the motions.
    u.coefficients(&moved(&s, &l, &twists[0]), &mut c).unwrap();
    assert!(c.iter().any(|x| x.abs() > 1.0));
}

#[test]
fn dct_and_parts() {
    let b = Basis::dct(28, 44, 3).unwrap();
    assert_eq!((b.dim(), b.len(), b.mean()), (9, 28 * 44, None));
    let again = Basis::from_parts(b.vectors().to_vec(), None, b.len()).unwrap();
    assert_eq!(again.view().unwrap().vector(4), b.view().unwrap().vector(4));
}

#[test]
fn bad_input_is_a_typed_error() {
    let (s, _) = luminance();
    let n = s.len();
    let err = |r: vs_sim::error::Result<Basis>| r.unwrap_err().to_string();
    assert!(err(Basis::pca(&s, n, 1)).contains("PCA components k"), "one sample");
    let two: Vec<f64> = s.iter().chain(&s).copied().collect();
    assert!(err(Basis::pca(&two, n, 1)).contains("PCA samples"), "identical samples span nothing");
    assert!(err(Basis::pca(&two[1..], n, 1)).contains("PCA samples"));
    assert!(err(Basis::pca(&two, 0, 1)).contains("PCA samples"));
    let mut bad = two.clone();
    bad[5] = f64::NAN;
    assert!(err(Basis::pca(&bad, n, 1)).contains("PCA samples must be finite"));
    assert!(err(Basis::dct(0, 10, 1)).contains("DCT region"));
    assert!(err(Basis::dct(10, 10, 11)).contains("DCT size k"));
    assert!(err(Basis::dct(1 << 20, 1 << 20, 2)).contains("capacity"));
    assert!(err(Basis::from_parts(vec![1.0; 5], None, 2)).contains("subspace basis"));
}
