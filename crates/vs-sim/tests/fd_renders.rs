//! The interaction matrices of the image features checked by finite differences of renders (issue 11):
//! render at `exp(±h v)` (the camera moved by the twist `±h e_k`, `c_from_o' = exp_se3(±h e_k)⁻¹ c_from_o`,
//! as the simulator integrates), into `f32` so that the rounding to grey levels does not enter, and compare
//! the central difference `(s(+h) − s(−h)) / 2h` with column `k` of `L`:
//!
//! - the luminance `L_I` (ViSP's `vpFeatureLuminance`: constant depth or a depth map, and its 7-tap
//!   gradient of the render) on a smooth textured plane, fronto-parallel and tilted;
//! - the compressed luminance `L_c = Uᵀ L_I` (DCT and PCA bases), through the same renders;
//! - the dense moment features (area, centroid, orientation) of an anti-aliased polygon, weighed by its
//!   grey level over a black background.
//!
//! The figures are relative errors per column, `‖FD_k − L_k‖ / ‖L_k‖`, printed (`--nocapture`). What makes
//! them differ from 0, and so what the tolerances allow for, is said at each assertion.

#![allow(clippy::needless_range_loop)] // index loops over the 6 columns read as the maths

use vs_core::features::Feature;
use vs_core::features::eigenspace::Subspace;
use vs_core::features::luminance::{Depth, Luminance};
use vs_core::features::moments::{DepthPlane, MomentAlpha, MomentArea, MomentCentroid, Moments, Region};
use vs_core::image::ImageView;
use vs_core::math::{Pose, Vec3, Vec6, wrap_angle};
use vs_core::se3::exp_se3;
use vs_sim::basis::Basis;
use vs_sim::camera::Camera;
use vs_sim::image::GrayImage;
use vs_sim::render::{Interpolation, Polygon, RenderOptions, Renderer, Target, TexturedPlane};

const BORDER: usize = 10;

fn camera() -> Camera {
    Camera::new(200.0, 200.0, 80.0, 60.0, 160, 120).unwrap()
}

/// A smooth texture: two slow sinusoids of 100 grey levels of amplitude in all, wavelengths ≈ 110 and 140
/// texels (≈ 100 and 130 pixels on the image), so that the 7-tap gradient of `L_I` and a central
/// difference over ±1–2 pixels see the same slope, and the texture's rounding to grey levels (±½) is small
/// against the slopes.
fn smooth_texture() -> GrayImage {
    let tau = std::f64::consts::TAU;
    GrayImage::from_fn(256, 256, |a, b| {
        let (a, b) = (f64::from(a), f64::from(b));
        let g = 128.0
            + 60.0 * (tau * a / 110.0 + 0.3).sin() * (tau * b / 140.0 - 0.2).cos()
            + 40.0 * (tau * (a + b) / 150.0).sin();
        ::image::Luma([g.round() as u8])
    })
}

/// A texture without rounding: `I = a + b` on 128 × 128 texels, linear, so that its bilinear reading is
/// exact and both the 7-tap gradient and a central difference of it are exact but for the perspective's
/// curvature.
fn ramp_texture() -> GrayImage {
    GrayImage::from_fn(128, 128, |a, b| ::image::Luma([(a + b) as u8]))
}

/// The plane of half side 0.35 m at `Z = 0` of the object frame (it fills the image from ≈ 0.6 m).
fn plane(texture: &GrayImage) -> Target {
    let s = 0.35;
    let c = [Vec3::new(-s, -s, 0.0), Vec3::new(s, -s, 0.0), Vec3::new(s, s, 0.0), Vec3::new(-s, s, 0.0)];
    TexturedPlane::new(texture.clone(), c, Interpolation::Bilinear).unwrap().into()
}

/// `c_from_o` after the camera moves by the twist `v_c` for unit time.
fn moved(c_from_o: &Pose, v_c: &Vec6) -> Pose {
    exp_se3(v_c, 1.0).inverse() * c_from_o
}

fn render_f32(r: &mut Renderer, targets: &[Target], c_from_o: &Pose) -> Vec<f32> {
    let cam = r.camera();
    let mut out = vec![0f32; cam.width as usize * cam.height as usize];
    r.render(targets, c_from_o, &mut out).unwrap();
    out
}

/// Steps per velocity direction that move the image by ≈ 1.5 px at most (0.6 m, 200 px per unit of `x`):
/// large enough to average the bilinear texture's kinks and its grey-level rounding like the 7-tap
/// gradient does, small enough for the third-order term of the central difference (≈ 0.1 %).
const STEPS: [f64; 6] = [4.5e-3, 4.5e-3, 1.2e-2, 7.5e-3, 7.5e-3, 1.8e-2];

fn unit(k: usize, h: f64) -> Vec6 {
    let mut v = Vec6::zeros();
    v[k] = h;
    v
}

/// `‖a − b‖ / ‖b‖`.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    let d: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let n: f64 = b.iter().map(|y| y * y).sum();
    (d / n).sqrt()
}

/// The luminance `s` of the pixels inside the border, of a float render.
fn luminance_s(lum: &Luminance, image: &[f32]) -> Vec<f64> {
    let cam = camera();
    let view = ImageView::new(image, cam.width as usize, cam.height as usize).unwrap();
    let mut s = vec![0.0; lum.len(&view).unwrap()];
    lum.write_values(&view, &mut s).unwrap();
    s
}

/// The depth of the object plane `Z = 0` at every pixel, seen from `c_from_o`.
fn depth_map(c_from_o: &Pose) -> Vec<f64> {
    let cam = camera();
    let n = c_from_o.rotation * Vec3::z();
    let d = n.dot(&c_from_o.translation.vector);
    let k = cam.intrinsics;
    let mut z = Vec::new();
    for i in 0..cam.height {
        for j in 0..cam.width {
            let r = Vec3::new((f64::from(j) - k.u0) / k.px, (f64::from(i) - k.v0) / k.py, 1.0);
            z.push(d / n.dot(&r));
        }
    }
    z
}

/// Per column: the central differences of `s` (the luminance of the renders at `exp(±h e_k)`), and the
/// luminance samples of those renders (for a PCA basis).
struct Differences {
    fd: [Vec<f64>; 6],
    samples: Vec<f64>,
}

fn luminance_differences(lum: &Luminance, targets: &[Target], c_from_o: &Pose) -> Differences {
    let mut r = Renderer::new(camera(), RenderOptions { parallel: false, ..RenderOptions::VISP }).unwrap();
    let mut samples = Vec::new();
    let fd = std::array::from_fn(|k| {
        let h = STEPS[k];
        let plus = luminance_s(lum, &render_f32(&mut r, targets, &moved(c_from_o, &unit(k, h))));
        let minus = luminance_s(lum, &render_f32(&mut r, targets, &moved(c_from_o, &unit(k, -h))));
        samples.extend(&plus);
        samples.extend(&minus);
        plus.iter().zip(&minus).map(|(p, m)| (p - m) / (2.0 * h)).collect()
    });
    Differences { fd, samples }
}

/// `L` at `c_from_o` (from the float render there) with `depth`, as 6 columns.
fn luminance_l(lum: &Luminance, targets: &[Target], c_from_o: &Pose, depth: Depth<'_>) -> [Vec<f64>; 6] {
    let cam = camera();
    let mut r = Renderer::new(cam, RenderOptions { parallel: false, ..RenderOptions::VISP }).unwrap();
    let image = render_f32(&mut r, targets, c_from_o);
    let view = ImageView::new(&image, cam.width as usize, cam.height as usize).unwrap();
    let n = lum.len(&view).unwrap();
    let (mut s, mut l) = (vec![0.0; n], vec![[0.0; 6]; n]);
    lum.write(&view, depth, &mut s, &mut l).unwrap();
    std::array::from_fn(|k| l.iter().map(|row| row[k]).collect())
}

fn columns_relative(fd: &[Vec<f64>; 6], l: &[Vec<f64>; 6]) -> [f64; 6] {
    std::array::from_fn(|k| relative(&fd[k], &l[k]))
}

fn show(name: &str, e: &[f64; 6]) {
    let cells: Vec<String> = e.iter().map(|x| format!("{:.2} %", 100.0 * x)).collect();
    println!("{name}: (vx, vy, vz, ωx, ωy, ωz) {}", cells.join(", "));
}

fn fronto() -> Pose {
    Pose::translation(0.0, 0.0, 0.6)
}

fn tilted() -> Pose {
    Pose::new(Vec3::new(0.02, -0.01, 0.62), Vec3::new(0.25, -0.2, 0.15))
}

/// Projects each column through `space` (`c = Uᵀ s`: the mean cancels in a difference).
fn project(space: &Subspace<'_>, columns: &[Vec<f64>; 6]) -> [Vec<f64>; 6] {
    let l_s: Vec<[f64; 6]> = (0..columns[0].len()).map(|i| std::array::from_fn(|k| columns[k][i])).collect();
    let mut l_c = vec![[0.0; 6]; space.dim()];
    space.interaction(&l_s, &mut l_c).unwrap();
    std::array::from_fn(|k| l_c.iter().map(|row| row[k]).collect())
}

#[test]
fn luminance_and_compressed_luminance_by_finite_differences() {
    let lum = Luminance::new(camera().intrinsics, BORDER).unwrap();
    let (rows, cols) = lum.region(160, 120).unwrap();
    // The smooth texture is the realistic case; the ramp removes the texture's rounding and kinks, so
    // that what is left is L_I's own approximation.
    let textures = [("sinusoids", smooth_texture(), 0.10, 0.02), ("ramp", ramp_texture(), 0.01, 0.01)];
    for (texture_name, texture, tolerance, compressed_tolerance) in &textures {
        let targets = [plane(texture)];
        for (pose_name, pose) in [("fronto-parallel", fronto()), ("tilted", tilted())] {
            let name = format!("{texture_name}, {pose_name}");
            let diff = luminance_differences(&lum, &targets, &pose);
            let z_centre = pose.translation.vector.z;
            let constant = columns_relative(&diff.fd, &luminance_l(&lum, &targets, &pose, Depth::Constant(z_centre)));
            let map = depth_map(&pose);
            let view = ImageView::new(&map, 160, 120).unwrap();
            let l_map = luminance_l(&lum, &targets, &pose, Depth::Map(view));
            let exact = columns_relative(&diff.fd, &l_map);
            show(&format!("{name}, L_I with Z = {z_centre}"), &constant);
            show(&format!("{name}, L_I with the depth map"), &exact);
            // With the true depth of every pixel what is left is the gradient: L_I takes it from the 7-tap
            // filter of the render, the difference from the texture's motion. On the sinusoids both see the
            // bilinear texture's kinks and its rounding to grey levels (±½ against slopes of ≈ 4 levels per
            // pixel: ≈ 7 % per pixel where the motion is too small to average it, near the centre for vz
            // and ωz): 10 %. On the ramp only the perspective's curvature is left: 1 %. A wrong sign, a
            // swapped column or a missing term (e.g. the x y terms of L_x) gives ≥ 30 %.
            for (k, e) in exact.iter().enumerate() {
                assert!(*e < *tolerance, "{name}: column {k} of L_I off by {e}");
            }
            if pose_name == "fronto-parallel" {
                // Fronto-parallel, the constant Z is the true depth: the same check.
                assert_eq!(constant, exact);
            } else {
                // Tilted, the constant Z is wrong off the centre: the translation columns err by the
                // spread of 1/Z over the image; the rotation columns, which do not depend on Z, do not.
                for k in 3..6 {
                    assert_eq!(constant[k], exact[k], "{name}: column {k}");
                }
            }

            // Compressed luminance: DCT (4 × 4 lowest frequencies) and PCA (5 components of the renders
            // round the pose), L_c = Uᵀ L_I against Uᵀ of the differences. Low frequencies average the
            // per-pixel gradient errors; a basis applied to the wrong pixels (e.g. columns for rows) breaks
            // it.
            let dct = Basis::dct(rows, cols, 4).unwrap();
            let pca = Basis::pca(&diff.samples, rows * cols, 5).unwrap();
            for (basis_name, basis) in [("DCT 4×4", &dct), ("PCA 5", &pca)] {
                let space = basis.view().unwrap();
                let fd_c = project(&space, &diff.fd);
                let l_c = project(&space, &l_map);
                let e = columns_relative(&fd_c, &l_c);
                show(&format!("{name}, L_c {basis_name}"), &e);
                for (k, e) in e.iter().enumerate() {
                    assert!(*e < *compressed_tolerance, "{name}, {basis_name}: column {k} of L_c off by {e}");
                }
            }
        }
    }
}

/// A quadrilateral target of grey level 255 (object frame, `Z = 0`), not symmetric (its orientation is
/// defined), on the black background.
fn quad() -> Target {
    let v = [
        Vec3::new(-0.08, -0.05, 0.0),
        Vec3::new(0.09, -0.03, 0.0),
        Vec3::new(0.05, 0.06, 0.0),
        Vec3::new(-0.06, 0.04, 0.0),
    ];
    Polygon::new(&v, 255).unwrap().into()
}

/// Area, centroid and orientation of the grayscale-weighted moments of a float render, with their
/// interaction matrices (4 rows) on `plane`.
fn moment_features(image: &[f32], plane: &DepthPlane) -> ([f64; 4], [[f64; 6]; 4]) {
    let cam = camera();
    let view = ImageView::new(image, cam.width as usize, cam.height as usize).unwrap();
    let m = Moments::from_image(&view, Region::BrightOnDark, &cam.intrinsics, 3).unwrap();
    let (area, centroid, alpha) = (
        MomentArea::new(&m, plane).unwrap(),
        MomentCentroid::new(&m, plane).unwrap(),
        MomentAlpha::new(&m, plane).unwrap(),
    );
    let (mut s, mut l) = ([0.0; 4], [[0.0; 6]; 4]);
    area.write(&mut s[..1], &mut l[..1]);
    centroid.write(&mut s[1..3], &mut l[1..3]);
    alpha.write(&mut s[3..], &mut l[3..]);
    (s, l)
}

#[test]
fn dense_moments_by_finite_differences() {
    // 16 × 16 samples on edge pixels: the weight I/255 of a pixel is its covered area to 1/256.
    let options = RenderOptions { samples: 16, parallel: false, ..RenderOptions::VISP };
    let mut r = Renderer::new(camera(), options).unwrap();
    let targets = [quad()];
    for (name, pose) in [("fronto-parallel", Pose::translation(0.01, -0.005, 0.6)), ("tilted", tilted())] {
        let n = pose.rotation * Vec3::z();
        let plane = DepthPlane::from_point_normal(&pose.translation.vector, &n).unwrap();
        let (_, l) = moment_features(&render_f32(&mut r, &targets, &pose), &plane);
        let mut fd = [[0.0; 6]; 4];
        for k in 0..6 {
            let h = STEPS[k] / 3.0; // the quad is small: ≈ ½ px of motion
            let plus = moment_features(&render_f32(&mut r, &targets, &moved(&pose, &unit(k, h))), &plane).0;
            let minus = moment_features(&render_f32(&mut r, &targets, &moved(&pose, &unit(k, -h))), &plane).0;
            for f in 0..4 {
                let d = if f == 3 { wrap_angle(plus[f] - minus[f]) } else { plus[f] - minus[f] };
                fd[f][k] = d / (2.0 * h);
            }
        }
        let names = ["area a", "centroid xg", "centroid yg", "orientation α"];
        let mut worst: f64 = 0.0;
        for f in 0..4 {
            let e = relative(&fd[f], &l[f]);
            println!("{name}, {}: L {:?}\n    FD {:?}\n    relative error {:.3} %", names[f], l[f], fd[f], 100.0 * e);
            worst = worst.max(e);
            // The moments are sums over pixels of covered area (to 1/256 per edge pixel), the features
            // exact functions of them: what is left is the sampling of the area (the centroid of a pixel's
            // coverage is not its centre) and the central difference's third-order term. 1 % allows for
            // those; the depth plane taken at the wrong side of the camera would exceed it. α measures
            // 1.5 %: its ωx, ωy entries are small against ωz = −1 and carry the sampling error of μ11,
            // μ20 − μ02 (a few 1e-2 absolute): 3 %, still far below L_α of a point set (β = 4 as ViSP,
            // twice the ωx, ωy entries).
            let tolerance = if f == 3 { 0.03 } else { 0.01 };
            assert!(e < tolerance, "{name}, {}: relative error {e}", names[f]);
        }
        println!("{name}: worst {:.3} %", 100.0 * worst);
    }
}
