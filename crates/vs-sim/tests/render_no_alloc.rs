//! Proves that `Renderer::render` into a caller's buffer allocates nothing once it has rendered a frame
//! (issue 11): `u8` and `f32` outputs, anti-aliasing, blur and noise, a distorted camera, and its error
//! paths. Rows in parallel are left out: rayon's pool may allocate on its own threads, which this
//! per-thread count does not see anyway; the serial path is the same code.
//!
//! It fails if the renderer allocates per frame (e.g. a scratch `Vec` in `render`, or `placed` rebuilt).

#[path = "../../vs-core/tests/counting_alloc/mod.rs"]
mod counting_alloc;
use counting_alloc::allocations;

use vs_core::math::{Pose, Vec3};
use vs_sim::camera::Camera;
use vs_sim::render::{Disc, Interpolation, Polygon, RenderOptions, Renderer, Target, TexturedPlane};

#[test]
fn render_allocates_nothing_after_the_first_frame() {
    let texture = vs_sim::image::GrayImage::from_fn(64, 48, |a, b| ::image::Luma([((a * 3 + b * 5) % 256) as u8]));
    let c =
        [Vec3::new(-0.2, -0.2, 0.0), Vec3::new(0.2, -0.2, 0.0), Vec3::new(0.2, 0.2, 0.0), Vec3::new(-0.2, 0.2, 0.0)];
    let targets: Vec<Target> = vec![
        TexturedPlane::new(texture, c, Interpolation::Bilinear).unwrap().into(),
        Polygon::new(&[Vec3::new(0.0, 0.0, -0.1), Vec3::new(0.1, 0.0, -0.1), Vec3::new(0.0, 0.1, -0.1)], 200)
            .unwrap()
            .into(),
        Disc::new(&Vec3::new(-0.05, 0.05, -0.05), &Vec3::z(), 0.03, 50).unwrap().into(),
    ];
    let plain = Camera::new(300.0, 300.0, 80.0, 60.0, 160, 120).unwrap();
    let bent = plain.with_distortion(-0.2, 0.2).unwrap();
    let serial = RenderOptions { parallel: false, ..RenderOptions::default() };
    let poses = [Pose::translation(0.0, 0.0, 0.7), Pose::new(Vec3::new(0.01, 0.02, 0.6), Vec3::new(0.1, -0.2, 0.3))];
    for camera in [plain, bent] {
        for options in [
            RenderOptions { samples: 1, ..serial },
            serial,
            RenderOptions { blur_sigma: 1.5, noise_sigma: 2.0, seed: 3, ..serial },
        ] {
            let mut r = Renderer::new(camera, options).unwrap();
            let mut grey = vec![0u8; 160 * 120];
            let mut float = vec![0f32; 160 * 120];
            r.render(&targets, &poses[0], &mut grey).unwrap();
            let count = allocations(|| {
                for pose in &poses {
                    r.render(&targets, pose, &mut grey).unwrap();
                    r.render(&targets, pose, &mut float).unwrap();
                    assert!(r.render(&targets, pose, &mut grey[1..]).is_err());
                    let mut bad = *pose;
                    bad.translation.vector.x = f64::NAN;
                    assert!(r.render(&targets, &bad, &mut float).is_err());
                }
            });
            assert_eq!(count, 0, "{options:?}, distortion {:?}", camera.distortion);
        }
    }
}
