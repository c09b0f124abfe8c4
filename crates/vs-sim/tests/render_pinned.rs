//! Pins the renderer's output bit for bit: FNV-1a hashes of renders of the textured plane (both
//! interpolations, fronto-parallel and tilted, the benchmark's pose), of an anti-aliased scene of every
//! target kind, through a distorted camera, and with blur and noise. The hashes were taken before the
//! renderer was optimised (issue 11, item 7), so a change of arithmetic that moves one pixel fails here;
//! a deliberate change of the renders must update them and say why.

use std::path::PathBuf;
use vs_core::math::{Pose, Vec3};
use vs_sim::camera::Camera;
use vs_sim::image;
use vs_sim::render::{Disc, Dot, Interpolation, Polygon, RenderOptions, Renderer, Target, TexturedPlane};

fn texture() -> image::GrayImage {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/visp_images/texture.pgm");
    image::read(p).unwrap()
}

fn plane(interpolation: Interpolation) -> Target {
    let c =
        [Vec3::new(-0.2, -0.2, 0.0), Vec3::new(0.2, -0.2, 0.0), Vec3::new(0.2, 0.2, 0.0), Vec3::new(-0.2, 0.2, 0.0)];
    TexturedPlane::new(texture(), c, interpolation).unwrap().into()
}

fn fnv1a(bytes: impl IntoIterator<Item = u8>) -> u64 {
    bytes.into_iter().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

fn hash(camera: Camera, options: RenderOptions, targets: &[Target], c_from_o: &Pose) -> u64 {
    let mut out = vec![0u8; camera.width as usize * camera.height as usize];
    Renderer::new(camera, options).unwrap().render(targets, c_from_o, &mut out).unwrap();
    fnv1a(out)
}

/// The renders and their hashes (printed, so that a deliberate change can be pasted back).
fn cases() -> Vec<(&'static str, u64)> {
    let cam = Camera::new(800.0, 800.0, 320.0, 240.0, 640, 480).unwrap();
    let bench = Pose::new(Vec3::new(0.01, -0.02, 0.3), Vec3::new(0.05, -0.03, 0.1));
    let tilted = Pose::new(Vec3::new(-0.03, 0.02, 0.5), Vec3::new(0.4, -0.3, 0.2));
    let front = Pose::translation(0.0, 0.0, 0.8);
    let visp = RenderOptions { parallel: false, ..RenderOptions::VISP };
    let mut out = Vec::new();
    for (name, interp) in [("bilinear", Interpolation::Bilinear), ("simple", Interpolation::Simple)] {
        let t = [plane(interp)];
        out.push((name, hash(cam, visp, &t, &bench)));
        out.push((name, hash(cam, visp, &t, &tilted)));
        out.push((name, hash(cam, visp, &t, &front)));
    }
    let scene = [
        plane(Interpolation::Bilinear),
        Polygon::new(
            &[Vec3::new(-0.05, -0.05, -0.05), Vec3::new(0.06, -0.04, -0.05), Vec3::new(0.0, 0.07, -0.05)],
            250,
        )
        .unwrap()
        .into(),
        Disc::new(&Vec3::new(0.1, 0.1, -0.1), &Vec3::new(0.1, 0.0, 1.0), 0.03, 30).unwrap().into(),
        Dot::new(&Vec3::new(-0.12, 0.1, -0.02), 4.5, 180).unwrap().into(),
    ];
    let aa = RenderOptions { parallel: false, ..RenderOptions::default() };
    out.push(("scene, 4 samples", hash(cam, aa, &scene, &tilted)));
    out.push(("scene, 7 samples", hash(cam, RenderOptions { samples: 7, ..aa }, &scene, &front)));
    let bent = Camera::new(500.0, 500.0, 300.0, 250.0, 640, 480).unwrap().with_distortion(-0.3, 0.3).unwrap();
    out.push(("distorted", hash(bent, aa, &scene, &tilted)));
    out.push(("distorted, ViSP", hash(bent, visp, &scene, &front)));
    let sensor = RenderOptions { blur_sigma: 1.3, noise_sigma: 2.5, seed: 11, ..aa };
    out.push(("blur and noise", hash(cam, sensor, &scene, &tilted)));
    let small = Camera::new(90.0, 80.0, 17.3, 11.9, 37, 23).unwrap();
    out.push(("small, parallel", hash(small, RenderOptions::default(), &scene, &front)));
    for (name, h) in &out {
        println!("{name}: {h:#018x}");
    }
    out
}

#[test]
fn renders_are_pinned() {
    const PINNED: [u64; 12] = [
        0xc7ebcd6b2b5c2260,
        0x91e5047fc84a56cd,
        0x8d3cc32821ffb85b,
        0xcfff5193452482aa,
        0xe54fbbeb55f866d8,
        0x21e393e1aba3d970,
        0xbd740c352e85e1ca,
        0xa24fc848fa72bd0a,
        0xa1495fc011f1b352,
        0xbbb4effb7f8c37d3,
        0x4d9454140efd4b39,
        0x79a5020ada5c264f,
    ];
    let got: Vec<u64> = cases().into_iter().map(|(_, h)| h).collect();
    assert_eq!(got, PINNED, "a render moved (see the printed hashes)");
}

/// A plane alone takes the renderer's own row loop; with a second target (never hit) the general per-pixel
/// path. Both must give the same pixels, `u8` and `f32`, at every pose (a difference in one operation of
/// the row loop fails this).
#[test]
fn the_lone_plane_row_loop_equals_the_general_path() {
    let cam = Camera::new(800.0, 800.0, 320.0, 240.0, 640, 480).unwrap();
    let far: Target = Polygon::new(&[Vec3::new(5.0, 5.0, 0.0), Vec3::new(5.1, 5.0, 0.0), Vec3::new(5.0, 5.1, 0.0)], 99)
        .unwrap()
        .into();
    let visp = RenderOptions { parallel: false, ..RenderOptions::VISP };
    let poses = [
        Pose::new(Vec3::new(0.01, -0.02, 0.3), Vec3::new(0.05, -0.03, 0.1)),
        Pose::new(Vec3::new(-0.03, 0.02, 0.5), Vec3::new(0.4, -0.3, 0.2)),
        Pose::new(Vec3::new(0.1, 0.0, 0.4), Vec3::new(0.0, 1.2, 0.0)),
        Pose::translation(0.0, 0.0, 0.8),
    ];
    for interp in [Interpolation::Bilinear, Interpolation::Simple] {
        let alone = [plane(interp)];
        let with_far = [plane(interp), far.clone()];
        for pose in &poses {
            let mut r = Renderer::new(cam, visp).unwrap();
            let (mut a, mut b) = (vec![0u8; 640 * 480], vec![0u8; 640 * 480]);
            r.render(&alone, pose, &mut a).unwrap();
            r.render(&with_far, pose, &mut b).unwrap();
            assert!(a == b, "u8, {interp:?}, {pose:?}");
            let (mut fa, mut fb) = (vec![0f32; 640 * 480], vec![0f32; 640 * 480]);
            r.render(&alone, pose, &mut fa).unwrap();
            r.render(&with_far, pose, &mut fb).unwrap();
            assert!(fa.iter().zip(&fb).all(|(x, y)| x.to_bits() == y.to_bits()), "f32, {interp:?}, {pose:?}");
            assert!(a.iter().any(|&p| p != 0), "the plane is in view");
        }
    }
}
