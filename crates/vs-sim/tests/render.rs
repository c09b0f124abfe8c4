//! The renderer against ViSP 3.5's `vpImageSimulator` (tests/data/visp_images), and its own properties:
//! depth order, anti-aliased area, distortion, seeded noise, parallel = serial, bad inputs.

use nalgebra::{Matrix3, Rotation3, Translation3};
use serde_json::Value;
use std::path::PathBuf;
use vs_core::math::{Pose, Vec3};
use vs_sim::Error;
use vs_sim::camera::Camera;
use vs_sim::image::{self, GrayImage};
use vs_sim::render::{Disc, Dot, Interpolation, Polygon, RenderOptions, Renderer, Target, TexturedPlane, render_plane};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/visp_images").join(name)
}

fn refs() -> Value {
    serde_json::from_str(&std::fs::read_to_string(data("images.json")).unwrap()).unwrap()
}

fn pose_of(m: &Value) -> Pose {
    let r = |i: usize, j: usize| m[i][j].as_f64().unwrap();
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_fn(r));
    Pose::from_parts(Translation3::new(r(0, 3), r(1, 3), r(2, 3)), rot)
}

fn visp_camera(j: &Value) -> Camera {
    let c = &j["camera"];
    let f = |k: &str| c[k].as_f64().unwrap();
    Camera::new(f("px"), f("py"), f("u0"), f("v0"), f("width") as u32, f("height") as u32).unwrap()
}

fn corners(j: &Value) -> [Vec3; 4] {
    let c = &j["plane_corners"];
    std::array::from_fn(|k| Vec3::new(c[k][0].as_f64().unwrap(), c[k][1].as_f64().unwrap(), c[k][2].as_f64().unwrap()))
}

/// (fraction equal, fraction within 1, max |difference|) over pixels `(i, j)` that `keep` selects.
fn agreement(a: &GrayImage, b: &GrayImage, keep: impl Fn(u32, u32) -> bool) -> (f64, f64, u8) {
    let (mut n, mut eq, mut one, mut max) = (0usize, 0usize, 0usize, 0u8);
    for (j, i, p) in a.enumerate_pixels() {
        if !keep(i, j) {
            continue;
        }
        let d = p.0[0].abs_diff(b.get_pixel(j, i).0[0]);
        n += 1;
        eq += usize::from(d == 0);
        one += usize::from(d <= 1);
        max = max.max(d);
    }
    (eq as f64 / n as f64, one as f64 / n as f64, max)
}

#[test]
fn matches_visp_renders() {
    let j = refs();
    let cam = visp_camera(&j);
    let texture = image::read(data("texture.pgm")).unwrap();
    assert_eq!(texture.dimensions(), (200, 200));
    let (w, h) = (cam.width, cam.height);
    for r in j["renders"].as_array().unwrap() {
        let interp: Interpolation = r["interpolation"].as_str().unwrap().parse().unwrap();
        let plane = TexturedPlane::new(texture.clone(), corners(&j), interp).unwrap();
        let ours = render_plane(&plane, &cam, &pose_of(&r["cMo"])).unwrap();
        let visp = image::read(data(r["image"].as_str().unwrap())).unwrap();
        // ViSP 3.5 never draws its last row and column (see vs_sim::render): compare the rest, and check
        // that strip is ViSP's background while ours is drawn.
        let drawn = |i: u32, jj: u32| i + 1 < h && jj + 1 < w;
        let (eq, one, max) = agreement(&ours, &visp, drawn);
        let (eq_all, one_all, max_all) = agreement(&ours, &visp, |_, _| true);
        println!(
            "{}: drawn region equal {eq:.4}, within 1 {one:.4}, max {max}; whole image equal {eq_all:.4}, within 1 \
             {one_all:.4}, max {max_all}",
            r["name"]
        );
        assert!(one >= 0.99, "{}: {one}", r["name"]);
        // Every difference is ViSP's grey → RGBA → grey truncation, ⌊0.2126 g + 0.7152 g + 0.0722 g⌋
        // (vs_sim::render::texture), which we do not reproduce.
        // In bilinear mode a value within 1e-12 of k + ½ may round the other way than ViSP's (the texture
        // coordinates differ in their last bits): at most 0.5 % of the pixels.
        let unexplained = ours
            .enumerate_pixels()
            .filter(|(x, y, _)| drawn(*y, *x))
            .filter(|(jj, i, p)| {
                let g = f64::from(p.0[0]);
                visp.get_pixel(*jj, *i).0[0] != (0.2126 * g + 0.7152 * g + 0.0722 * g) as u8
            })
            .count();
        println!("  differences not from ViSP's grey truncation: {unexplained}");
        let allowed = if interp == Interpolation::Simple { 0 } else { (w * h) as usize / 200 };
        assert!(unexplained <= allowed, "{}: {unexplained}", r["name"]);
        let strip = |i: u32, jj: u32| !drawn(i, jj);
        assert!(visp.enumerate_pixels().filter(|(x, y, _)| strip(*y, *x)).all(|(_, _, p)| p.0[0] == 0));
        assert!(ours.enumerate_pixels().filter(|(x, y, _)| strip(*y, *x)).any(|(_, _, p)| p.0[0] != 0));
    }
}

fn camera() -> Camera {
    Camera::new(400.0, 400.0, 160.0, 120.0, 320, 240).unwrap()
}

fn square(z: f64, half: f64, value: u8) -> Target {
    let v =
        [Vec3::new(-half, -half, z), Vec3::new(half, -half, z), Vec3::new(half, half, z), Vec3::new(-half, half, z)];
    Polygon::new(&v, value).unwrap().into()
}

#[test]
fn nearest_target_wins() {
    let eye = Pose::translation(0.0, 0.0, 1.0);
    let near = square(-0.2, 0.05, 200); // depth 0.8
    let far = square(0.0, 0.1, 100); // depth 1.0, larger
    for targets in [vec![near.clone(), far.clone()], vec![far, near]] {
        let img = Renderer::new(camera(), RenderOptions::VISP).unwrap().render_image(&targets, &eye).unwrap();
        assert_eq!(img.get_pixel(160, 120).0[0], 200, "the near square covers the centre");
        assert_eq!(img.get_pixel(160 + 35, 120).0[0], 100, "the far square shows round it");
        assert_eq!(img.get_pixel(5, 5).0[0], 0, "background");
    }
}

#[test]
fn antialiased_disc_area() {
    // A disc facing the camera: radius 0.05 m at 1 m is 20 px; its grey sum over 255 is its area in pixels.
    let disc: Target = Disc::new(&Vec3::zeros(), &Vec3::z(), 0.05, 255).unwrap().into();
    let eye = Pose::translation(0.013, -0.007, 1.0); // centre off the pixel grid
    let r_px = 400.0 * 0.05;
    let exact = std::f64::consts::PI * r_px * r_px;
    for (samples, bound) in [(4, 5e-4), (8, 1e-4), (16, 1e-4)] {
        let opts = RenderOptions { samples, ..RenderOptions::default() };
        let img = Renderer::new(camera(), opts).unwrap().render_image(std::slice::from_ref(&disc), &eye).unwrap();
        let area: f64 = img.pixels().map(|p| f64::from(p.0[0]) / 255.0).sum();
        let rel = (area - exact).abs() / exact;
        println!("samples {samples}: area {area:.3} px² vs π r² = {exact:.3}, relative error {rel:.2e}");
        assert!(rel < bound, "samples {samples}: {rel}");
        let partial = img.pixels().filter(|p| p.0[0] != 0 && p.0[0] != 255).count();
        assert!(partial > 100, "edge pixels are partly covered");
    }
    // Without anti-aliasing the edges are hard.
    let img = Renderer::new(camera(), RenderOptions::VISP).unwrap().render_image(&[disc], &eye).unwrap();
    assert!(img.pixels().all(|p| p.0[0] == 0 || p.0[0] == 255));
}

#[test]
fn dot_and_distortion() {
    let dot: Target = Dot::new(&Vec3::new(0.1, 0.0, 0.0), 3.0, 255).unwrap().into();
    let eye = Pose::translation(0.0, 0.0, 1.0);
    let plain =
        Renderer::new(camera(), RenderOptions::VISP).unwrap().render_image(std::slice::from_ref(&dot), &eye).unwrap();
    assert_eq!(plain.get_pixel(200, 120).0[0], 255); // u = 160 + 400 · 0.1
    // Barrel distortion moves the dot towards the centre: u = u0 + px x (1 + k_ud x²).
    let cam = camera().with_distortion(-0.5, 0.5).unwrap();
    let bent = Renderer::new(cam, RenderOptions::VISP).unwrap().render_image(&[dot], &eye).unwrap();
    assert_eq!(bent.get_pixel(198, 120).0[0], 255);
    assert_eq!(bent.get_pixel(203, 120).0[0], 0);
    // A plane through the distorted camera: its straight edge bends.
    let sq = square(0.0, 0.25, 255);
    let big = Renderer::new(cam, RenderOptions::VISP).unwrap().render_image(&[sq], &eye).unwrap();
    let first_col = |row: u32| (0..320).find(|&c| big.get_pixel(c, row).0[0] != 0).unwrap();
    assert_ne!(first_col(120), first_col(30), "distortion bends the square's left edge");
}

fn textured_scene() -> Vec<Target> {
    let tex = image::read(data("texture.pgm")).unwrap();
    let plane = TexturedPlane::new(tex, corners(&refs()), Interpolation::Bilinear).unwrap();
    vec![
        plane.into(),
        square(-0.05, 0.05, 255),
        Disc::new(&Vec3::new(0.1, 0.1, -0.1), &Vec3::z(), 0.03, 30).unwrap().into(),
    ]
}

#[test]
fn parallel_equals_serial_bit_for_bit() {
    let cam = Camera::new(500.0, 500.0, 320.0, 240.0, 640, 480).unwrap();
    let eye = Pose::from_parts(Translation3::new(0.02, -0.01, 0.7), Rotation3::from_euler_angles(0.1, -0.05, 0.3));
    let targets = textured_scene();
    let base = RenderOptions { blur_sigma: 1.2, noise_sigma: 3.0, seed: 7, ..RenderOptions::default() };
    let par = Renderer::new(cam, base).unwrap().render_image(&targets, &eye).unwrap();
    let ser =
        Renderer::new(cam, RenderOptions { parallel: false, ..base }).unwrap().render_image(&targets, &eye).unwrap();
    assert_eq!(par.as_raw(), ser.as_raw());
}

#[test]
fn noise_is_seeded() {
    let eye = Pose::translation(0.0, 0.0, 0.6);
    let targets = textured_scene();
    let render = |seed, noise_sigma| {
        let o = RenderOptions { seed, noise_sigma, ..RenderOptions::default() };
        Renderer::new(camera(), o).unwrap().render_image(&targets, &eye).unwrap()
    };
    let (a, b, c, clean) = (render(3, 4.0), render(3, 4.0), render(4, 4.0), render(3, 0.0));
    assert_eq!(a.as_raw(), b.as_raw());
    assert_ne!(a.as_raw(), c.as_raw());
    let diffs: Vec<f64> = a.as_raw().iter().zip(clean.as_raw()).map(|(&x, &y)| f64::from(x) - f64::from(y)).collect();
    let n = diffs.len() as f64;
    let sd = (diffs.iter().map(|d| d * d).sum::<f64>() / n).sqrt();
    assert!((sd - 4.0).abs() < 0.3, "noise sd {sd}"); // clipped at 0 on the background
}

#[test]
fn renders_into_a_reused_buffer() {
    let mut r = Renderer::new(camera(), RenderOptions::default()).unwrap();
    let targets = textured_scene();
    let mut out = vec![0u8; 320 * 240];
    let eye = Pose::translation(0.0, 0.0, 0.6);
    r.render(&targets, &eye, &mut out).unwrap();
    let first = out.clone();
    r.render(&targets, &eye, &mut out).unwrap();
    assert_eq!(first, out);
    assert!(matches!(r.render(&targets, &eye, &mut out[1..]), Err(Error::LengthMismatch { .. })));
}

#[test]
fn behind_the_camera_draws_nothing() {
    let eye = Pose::translation(0.0, 0.0, -1.0); // the square at Z = −1
    let img = Renderer::new(camera(), RenderOptions::default())
        .unwrap()
        .render_image(&[square(0.0, 0.1, 255)], &eye)
        .unwrap();
    assert!(img.pixels().all(|p| p.0[0] == 0));
    // A plane crossing the image plane draws the part in front.
    let tilted = Pose::from_parts(Translation3::new(0.0, 0.0, 0.1), Rotation3::from_euler_angles(1.4, 0.0, 0.0));
    let img = Renderer::new(camera(), RenderOptions::default())
        .unwrap()
        .render_image(&[square(0.0, 1.0, 255)], &tilted)
        .unwrap();
    let lit = img.pixels().filter(|p| p.0[0] == 255).count();
    assert!(lit > 0 && lit < 320 * 240, "{lit}");
    // A textured plane seen from behind draws nothing (one face, as ViSP).
    let tex = GrayImage::from_pixel(4, 4, image_luma(90));
    let plane = TexturedPlane::new(tex, corners(&refs()), Interpolation::Simple).unwrap();
    let front = render_plane(&plane, &camera(), &Pose::translation(0.0, 0.0, 1.0)).unwrap();
    assert_eq!(front.get_pixel(160, 120).0[0], 90);
    let back = Pose::from_parts(
        Translation3::new(0.0, 0.0, 1.0),
        Rotation3::from_euler_angles(std::f64::consts::PI, 0.0, 0.0),
    );
    assert!(render_plane(&plane, &camera(), &back).unwrap().pixels().all(|p| p.0[0] == 0));
}

fn image_luma(v: u8) -> ::image::Luma<u8> {
    ::image::Luma([v])
}

#[test]
fn bad_inputs_are_typed_errors() {
    let c = corners(&refs());
    let empty = GrayImage::new(0, 5);
    let err = TexturedPlane::new(empty, c, Interpolation::Bilinear).unwrap_err();
    assert!(matches!(err, Error::Invalid { input: "texture", .. }), "{err}");
    let tex = GrayImage::new(2, 2);
    let mut nan = c;
    nan[2].x = f64::NAN;
    assert!(matches!(
        TexturedPlane::new(tex.clone(), nan, Interpolation::Simple),
        Err(Error::NonFiniteInput { input: "corners", index: 2, .. })
    ));
    let mut bent = c;
    bent[2].z = 0.01;
    assert!(matches!(
        TexturedPlane::new(tex.clone(), bent, Interpolation::Simple),
        Err(Error::Invalid { input: "corners", .. })
    ));
    let line = [Vec3::zeros(), Vec3::x(), Vec3::x() * 2.0, Vec3::x()];
    assert!(matches!(
        TexturedPlane::new(tex.clone(), line, Interpolation::Simple),
        Err(Error::DegenerateConfiguration { input: "corners", .. })
    ));
    assert!(matches!("cubic".parse::<Interpolation>(), Err(Error::Invalid { input: "interpolation", .. })));
    let plane = TexturedPlane::new(tex, c, Interpolation::Simple).unwrap();
    let mut bad_pose = Pose::translation(0.0, 0.0, 1.0);
    bad_pose.translation.vector.z = f64::INFINITY;
    let err = render_plane(&plane, &camera(), &bad_pose).unwrap_err();
    assert!(err.to_string().contains("cMo"), "{err}");
    let huge = Camera { width: 1 << 15, height: 1 << 15, ..camera() };
    assert!(matches!(Renderer::new(huge, RenderOptions::VISP), Err(Error::Invalid { input: "image size", .. })));
    for o in [
        RenderOptions { samples: 0, ..RenderOptions::default() },
        RenderOptions { samples: 17, ..RenderOptions::default() },
        RenderOptions { blur_sigma: f64::NAN, ..RenderOptions::default() },
        RenderOptions { noise_sigma: -1.0, ..RenderOptions::default() },
    ] {
        assert!(matches!(Renderer::new(camera(), o), Err(Error::InvalidOption { .. })), "{o:?}");
    }
    assert!(Dot::new(&Vec3::zeros(), 0.0, 1).is_err());
    assert!(Disc::new(&Vec3::zeros(), &Vec3::zeros(), 0.1, 1).is_err());
    assert!(Polygon::new(&[Vec3::zeros(), Vec3::x()], 1).is_err());
}

#[test]
fn image_files_round_trip() {
    let dir = std::env::temp_dir().join(format!("vs-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let img = GrayImage::from_fn(7, 5, |x, y| image_luma((x * 30 + y) as u8));
    for name in ["a.pgm", "a.png"] {
        let p = dir.join(name);
        image::write(&p, &img).unwrap();
        assert_eq!(image::read(&p).unwrap(), img);
    }
    assert_eq!(image::view(&img).unwrap().get(2, 3), Some(92));
    assert!(matches!(image::write(dir.join("a.jpg"), &img), Err(Error::ImageFile { operation: "write", .. })));
    assert!(matches!(image::read(dir.join("missing.pgm")), Err(Error::ImageFile { operation: "read", .. })));
    std::fs::write(dir.join("junk.pgm"), b"P5 junk").unwrap();
    assert!(matches!(image::read(dir.join("junk.pgm")), Err(Error::ImageFile { .. })));
    std::fs::remove_dir_all(&dir).unwrap();
}
