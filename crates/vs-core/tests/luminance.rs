//! Luminance features against ViSP 3.5's `vpFeatureLuminance` (`tests/data/visp_images`: `s` and `L` of
//! the bilinear renders, border 10, Z = 0.6), the other pixel types and depth maps, the compressed
//! luminance (eigenspace and DCT coefficients: `L_c` by finite differences along `L`), and bad input.

#![allow(clippy::needless_range_loop)] // index loops over the 6 columns read as the maths

mod common;
use nalgebra::DMatrix;
use serde_json::Value;
use vs_core::Error;
use vs_core::features::dct::dct_basis;
use vs_core::features::eigenspace::Subspace;
use vs_core::features::luminance::{DEFAULT_BORDER, Depth, Luminance, error};
use vs_core::image::ImageView;
use vs_core::intrinsics::Intrinsics;

fn camera() -> Intrinsics {
    Intrinsics::new(200.0, 200.0, 40.0, 30.0).expect("intrinsics")
}

struct Reference {
    name: String,
    s: Vec<f64>,
    l: Vec<[f64; 6]>,
}

fn references() -> Vec<Reference> {
    let text = std::fs::read_to_string(format!("{}/images.json", common::VISP_IMAGES)).expect("images.json");
    let json: Value = serde_json::from_str(&text).expect("json");
    let mut out = Vec::new();
    for r in json["renders"].as_array().expect("renders") {
        let Some(lum) = r.get("luminance") else { continue };
        assert_eq!((lum["border"].as_u64(), lum["Z"].as_f64()), (Some(10), Some(0.6)));
        let s = lum["s"].as_array().expect("s").iter().map(|x| x.as_f64().expect("s_i")).collect();
        let l = lum["L"]
            .as_array()
            .expect("L")
            .iter()
            .map(|row| {
                let row = row.as_array().expect("row");
                core::array::from_fn(|j| row[j].as_f64().expect("L_ij"))
            })
            .collect();
        out.push(Reference { name: r["image"].as_str().expect("image").to_string(), s, l });
    }
    out
}

#[test]
fn matches_visp_feature_luminance() {
    let refs = references();
    assert_eq!(refs.len(), 2);
    let lum = Luminance::new(camera(), DEFAULT_BORDER).expect("luminance");
    for r in &refs {
        let (w, h, pixels) = common::read_pgm(&r.name);
        let image = ImageView::new(&pixels, w, h).expect("view");
        let n = lum.len(&image).expect("n");
        assert_eq!(n, r.s.len());
        let (mut s, mut l) = (vec![0.0; n], vec![[0.0; 6]; n]);
        assert_eq!(lum.write(&image, Depth::Constant(0.6), &mut s, &mut l), Ok(n));
        assert_eq!(s, r.s, "{}: s", r.name);
        let mut worst = 0.0f64;
        for (a, b) in l.iter().zip(&r.l) {
            for j in 0..6 {
                worst = worst.max((a[j] - b[j]).abs());
            }
        }
        println!("{}: max |L − L_ViSP| = {worst:e} over {n} × 6 (max |L| = {:.1})", r.name, {
            r.l.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()))
        });
        assert!(worst <= 1e-9, "{}: max |ΔL| = {worst:e}", r.name);
        // The gradient is not trivial: the test can fail.
        assert!(l.iter().any(|row| row[0].abs() > 100.0));
        let mut s_only = vec![0.0; n];
        assert_eq!(lum.write_values(&image, &mut s_only), Ok(n));
        assert_eq!(s_only, s);
    }
}

#[test]
fn float_views_and_depth_maps_agree_with_u8() {
    let (w, h, pixels) = common::read_pgm("render_1_bilinear.pgm");
    let lum = Luminance::new(camera(), 10).expect("luminance");
    let n = 40 * 60;
    type Write<'a> = &'a dyn Fn(&mut [f64], &mut [[f64; 6]]) -> vs_core::Result<usize>;
    let run = |f: Write<'_>| {
        let (mut s, mut l) = (vec![0.0; n], vec![[0.0; 6]; n]);
        assert_eq!(f(&mut s, &mut l), Ok(n));
        (s, l)
    };
    let base = run(&|s, l| lum.write(&ImageView::new(&pixels, w, h)?, Depth::Constant(0.6), s, l));
    let f32s: Vec<f32> = pixels.iter().map(|&p| f32::from(p)).collect();
    let f64s: Vec<f64> = pixels.iter().map(|&p| f64::from(p)).collect();
    assert_eq!(run(&|s, l| lum.write(&ImageView::new(&f32s, w, h)?, Depth::Constant(0.6), s, l)), base);
    assert_eq!(run(&|s, l| lum.write(&ImageView::new(&f64s, w, h)?, Depth::Constant(0.6), s, l)), base);
    let flat = vec![0.6; w * h];
    assert_eq!(
        run(&|s, l| lum.write(&ImageView::new(&pixels, w, h)?, Depth::Map(ImageView::new(&flat, w, h)?), s, l)),
        base
    );
    // A depth map: the translational columns scale with 1/Z, the rotational ones do not depend on it.
    let ramp: Vec<f64> = (0..w * h).map(|k| 0.5 + 0.001 * k as f64).collect();
    let (_, l) =
        run(&|s, l| lum.write(&ImageView::new(&pixels, w, h)?, Depth::Map(ImageView::new(&ramp, w, h)?), s, l));
    let (i, j) = (10 + 7, 10 + 11);
    let m = (i - 10) * 60 + (j - 10);
    let z = ramp[i * w + j];
    for c in 0..3 {
        assert!((l[m][c] - base.1[m][c] * 0.6 / z).abs() <= 1e-9 * base.1[m][c].abs().max(1.0));
    }
    for c in 3..6 {
        assert_eq!(l[m][c], base.1[m][c]);
    }
    // A strided sub-view is the same image.
    let mut padded = vec![7u8; (w + 5) * h];
    for (i, row) in pixels.chunks(w).enumerate() {
        padded[i * (w + 5)..i * (w + 5) + w].copy_from_slice(row);
    }
    let padded = &padded[..(h - 1) * (w + 5) + w];
    assert_eq!(run(&|s, l| lum.write(&ImageView::with_stride(padded, w, h, w + 5)?, Depth::Constant(0.6), s, l)), base);
}

#[test]
fn error_is_s_minus_s_star() {
    let mut e = [0.0; 3];
    assert_eq!(error(&[3.0, 2.0, 1.0], &[1.0, 1.0, 1.0], &mut e), Ok(()));
    assert_eq!(e, [2.0, 1.0, 0.0]);
    assert!(matches!(
        error(&[1.0; 3], &[1.0; 2], &mut e),
        Err(Error::SizeMismatch { input: "luminance s* (desired)", .. })
    ));
    assert!(matches!(
        error(&[1.0; 2], &[1.0; 2], &mut e),
        Err(Error::SizeMismatch { input: "luminance e (output)", .. })
    ));
}

#[test]
fn bad_input_is_a_typed_error() {
    let pixels = [100u8; 30 * 20];
    let image = ImageView::new(&pixels, 30, 20).expect("view");
    assert!(matches!(Luminance::new(camera(), 2), Err(Error::OutOfRange { input: "luminance border", .. })));
    let big = Luminance::new(camera(), 10).expect("luminance");
    assert!(matches!(big.len(&image), Err(Error::Degenerate { input: "luminance image", .. })));
    assert!(matches!(big.write(&image, Depth::Constant(1.0), &mut [], &mut []), Err(Error::Degenerate { .. })));
    let lum = Luminance::new(camera(), 5).expect("luminance");
    let n = lum.len(&image).expect("n");
    assert_eq!(n, 10 * 20);
    let (mut s, mut l) = (vec![0.0; n], vec![[0.0; 6]; n]);
    for z in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let r = lum.write(&image, Depth::Constant(z), &mut s, &mut l);
        assert!(matches!(r, Err(Error::NonPositiveDepth { input: "luminance Z", .. })), "{z}: {r:?}");
    }
    let mut map = vec![1.0; 30 * 20];
    map[7 * 30 + 9] = f64::NAN; // inside the border
    let r = lum.write(&image, Depth::Map(ImageView::new(&map, 30, 20).expect("map")), &mut s, &mut l);
    assert!(matches!(r, Err(Error::NonPositiveDepth { input: "luminance depth map", .. })), "{r:?}");
    assert!(s.iter().all(|x| *x == 0.0), "nothing written from a bad depth");
    map[7 * 30 + 9] = 1.0;
    map[0] = -1.0; // outside the border: not read
    assert_eq!(lum.write(&image, Depth::Map(ImageView::new(&map, 30, 20).expect("map")), &mut s, &mut l), Ok(n));
    let small = vec![1.0; 29 * 20];
    let r = lum.write(&image, Depth::Map(ImageView::new(&small, 29, 20).expect("map")), &mut s, &mut l);
    assert!(matches!(r, Err(Error::SizeMismatch { .. })));
    let r = lum.write(&image, Depth::Constant(1.0), &mut s[1..], &mut l);
    assert!(matches!(r, Err(Error::SizeMismatch { input: "luminance s", expected: 200, got: 199 })));
    let r = lum.write(&image, Depth::Constant(1.0), &mut s, &mut l[1..]);
    assert!(matches!(r, Err(Error::SizeMismatch { input: "luminance L rows", expected: 200, got: 199 })));
    assert!(matches!(lum.write_values(&image, &mut s[2..]), Err(Error::SizeMismatch { .. })));
    // A uniform image has a zero gradient: L = 0.
    assert_eq!(lum.write(&image, Depth::Constant(1.0), &mut s, &mut l), Ok(n));
    assert!(l.iter().flatten().all(|x| *x == 0.0) && s.iter().all(|x| *x == 100.0));
}

/// `(s, L)` of the first bilinear render.
fn render_features() -> (Vec<f64>, Vec<[f64; 6]>) {
    let (w, h, pixels) = common::read_pgm("render_0_bilinear.pgm");
    let lum = Luminance::new(camera(), 10).expect("luminance");
    let image = ImageView::new(&pixels, w, h).expect("view");
    let n = lum.len(&image).expect("n");
    let (mut s, mut l) = (vec![0.0; n], vec![[0.0; 6]; n]);
    lum.write(&image, Depth::Constant(0.6), &mut s, &mut l).expect("write");
    (s, l)
}

/// Checks `L_c v` against the central difference of `c(s + t L v)` for each axis of `v`.
fn check_fd(space: &Subspace<'_>, s: &[f64], l: &[[f64; 6]]) -> f64 {
    let k = space.dim();
    let mut l_c = vec![[0.0; 6]; k];
    space.interaction(l, &mut l_c).expect("L_c");
    let h = 1e-3;
    let mut worst = 0.0f64;
    for axis in 0..6 {
        let moved = |t: f64| -> Vec<f64> {
            let st: Vec<f64> = s.iter().zip(l).map(|(s, r)| s + t * r[axis]).collect();
            let mut c = vec![0.0; k];
            space.coefficients(&st, &mut c).expect("c");
            c
        };
        let (cp, cm) = (moved(h), moved(-h));
        for j in 0..k {
            let fd = (cp[j] - cm[j]) / (2.0 * h);
            worst = worst.max((fd - l_c[j][axis]).abs() / l_c[j][axis].abs().max(1.0));
        }
    }
    worst
}

#[test]
fn eigenspace_interaction_is_the_derivative_of_the_coefficients() {
    let (s, l) = render_features();
    let n = s.len();
    // An orthonormal basis of 5 directions (QR of a deterministic matrix) and a mean.
    let m = DMatrix::from_fn(n, 5, |i, j| ((i * 31 + j * 17) % 97) as f64 - 48.0 + if i % 7 == j { 20.0 } else { 0.0 });
    let q = m.qr().q();
    let basis: Vec<f64> = (0..5).flat_map(|j| q.column(j).iter().copied().collect::<Vec<_>>()).collect();
    let mean: Vec<f64> = (0..n).map(|i| 100.0 + (i % 13) as f64).collect();
    let space = Subspace::new(&basis, Some(&mean), n).expect("subspace");
    assert_eq!((space.dim(), space.len()), (5, n));
    let worst = check_fd(&space, &s, &l);
    println!("eigenspace: max relative |L_c v − FD| = {worst:e}");
    assert!(worst < 1e-8, "{worst:e}");
    // c = Uᵀ (s − s̄) against a dense product.
    let mut c = vec![0.0; 5];
    space.coefficients(&s, &mut c).expect("c");
    let centred = nalgebra::DVector::from_iterator(n, s.iter().zip(&mean).map(|(a, b)| a - b));
    let dense = q.columns(0, 5).transpose() * centred;
    for j in 0..5 {
        assert!((c[j] - dense[j]).abs() <= 1e-9 * dense[j].abs().max(1.0));
    }
}

#[test]
fn dct_basis_is_orthonormal_and_its_interaction_is_exact() {
    let (s, l) = render_features();
    let (rows, cols, k) = (40, 60, 4);
    let mut basis = vec![0.0; k * k * rows * cols];
    dct_basis(rows, cols, k, &mut basis).expect("basis");
    let n = rows * cols;
    for a in 0..k * k {
        for b in 0..k * k {
            let dot: f64 = basis[a * n..(a + 1) * n].iter().zip(&basis[b * n..(b + 1) * n]).map(|(x, y)| x * y).sum();
            assert!((dot - if a == b { 1.0 } else { 0.0 }).abs() < 1e-12, "({a}, {b}): {dot}");
        }
    }
    let space = Subspace::new(&basis, None, n).expect("subspace");
    let worst = check_fd(&space, &s, &l);
    println!("DCT: max relative |L_c v − FD| = {worst:e}");
    assert!(worst < 1e-8, "{worst:e}");
    // Coefficient (0, 1) is the first horizontal cosine.
    let mut c = vec![0.0; k * k];
    space.coefficients(&s, &mut c).expect("c");
    let direct: f64 = (0..rows)
        .flat_map(|i| (0..cols).map(move |j| (i, j)))
        .map(|(i, j)| {
            s[i * cols + j]
                * (1.0 / rows as f64).sqrt()
                * (2.0 / cols as f64).sqrt()
                * (std::f64::consts::PI * (2 * j + 1) as f64 / (2 * cols) as f64).cos()
        })
        .sum();
    assert!((c[1] - direct).abs() < 1e-9 * direct.abs().max(1.0));
    assert!(matches!(dct_basis(rows, cols, 0, &mut basis), Err(Error::OutOfRange { input: "DCT size k", .. })));
    assert!(matches!(dct_basis(rows, cols, 41, &mut basis), Err(Error::OutOfRange { .. })));
    assert!(matches!(dct_basis(rows, cols, 3, &mut basis), Err(Error::SizeMismatch { .. })));
}

#[test]
fn subspace_bad_input_is_a_typed_error() {
    let basis = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    assert!(matches!(Subspace::new(&basis, None, 4), Err(Error::SizeMismatch { .. })));
    assert!(matches!(Subspace::new(&[], None, 3), Err(Error::SizeMismatch { .. })));
    assert!(matches!(Subspace::new(&basis, None, 0), Err(Error::SizeMismatch { .. })));
    assert!(matches!(
        Subspace::new(&[f64::NAN, 0.0, 0.0], None, 3),
        Err(Error::NonFinite { input: "subspace basis", .. })
    ));
    assert!(matches!(
        Subspace::new(&basis, Some(&[0.0; 2]), 3),
        Err(Error::SizeMismatch { input: "subspace mean", .. })
    ));
    let u = Subspace::new(&basis, None, 3).expect("subspace");
    let mut c = [0.0; 2];
    assert!(matches!(u.coefficients(&[1.0; 2], &mut c), Err(Error::SizeMismatch { input: "subspace s", .. })));
    assert!(matches!(u.coefficients(&[1.0; 3], &mut c[..1]), Err(Error::SizeMismatch { .. })));
    assert!(matches!(u.coefficients(&[f64::NAN; 3], &mut c), Err(Error::NonFinite { input: "subspace s", .. })));
    let mut lc = [[0.0; 6]; 2];
    assert!(matches!(
        u.interaction(&[[0.0; 6]; 2], &mut lc),
        Err(Error::SizeMismatch { input: "subspace L_s rows", .. })
    ));
    assert!(matches!(u.interaction(&[[f64::INFINITY; 6]; 3], &mut lc), Err(Error::NonFinite { .. })));
}
