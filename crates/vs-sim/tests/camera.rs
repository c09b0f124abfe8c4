//! The projective camera: projection, the field of view, ViSP's distortion model, seeded noise.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use vs_core::math::{Pose, Vec2, Vec3};
use vs_sim::camera::{Camera, PixelNoise};

#[test]
fn projection_and_field_of_view() {
    let cam = Camera::scenario();
    assert_eq!(cam.project(&Vec3::new(0.0, 0.0, 1.0)).unwrap(), Vec2::new(320.0, 240.0));
    assert!(cam.sees(&Vec3::new(0.39, 0.29, 1.0)));
    assert!(!cam.sees(&Vec3::new(0.41, 0.0, 1.0)), "u = 648 is outside a 640-wide image");
    assert!(!cam.sees(&Vec3::new(0.0, 0.0, -1.0)), "behind the camera");
    let err = cam.project(&Vec3::new(0.0, 0.0, -1.0)).unwrap_err();
    assert!(err.to_string().contains("depth Z must be finite and > 0"), "{err}");
    assert!(Camera::new(0.0, 800.0, 320.0, 240.0, 640, 480).is_err());
    assert!(Camera::new(800.0, 800.0, 320.0, 240.0, 0, 480).is_err());
}

#[test]
fn distortion_follows_visp_and_inverts_to_first_order() {
    let cam = Camera::scenario().with_distortion(-0.1, 0.1).unwrap();
    let (x, y) = (0.2, -0.1);
    let r2 = x * x + y * y;
    let uv = cam.pixel(x, y);
    assert!((uv.x - (320.0 + 800.0 * x * (1.0 - 0.1 * r2))).abs() < 1e-12);
    let back = cam.normalized(uv.x, uv.y);
    // k_du = −k_ud inverts to O(k² r⁴).
    assert!((back - Vec2::new(x, y)).norm() < 3.0 * 0.01 * r2 * r2);
    let plain = Camera::scenario();
    let n = plain.normalized(400.0, 200.0);
    assert_eq!(plain.pixel(n.x, n.y), Vec2::new(400.0, 200.0));
}

#[test]
fn noise_is_seeded_and_quantized() {
    let cam = Camera::scenario();
    let p = Vec3::new(0.05, 0.02, 0.8);
    let noise = PixelNoise { sigma: 0.5, quantize: false };
    let a = cam.measure(&p, &noise, &mut ChaCha8Rng::seed_from_u64(7)).unwrap();
    let b = cam.measure(&p, &noise, &mut ChaCha8Rng::seed_from_u64(7)).unwrap();
    let c = cam.measure(&p, &noise, &mut ChaCha8Rng::seed_from_u64(8)).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    let exact = cam.project(&p).unwrap();
    assert!((a - exact).norm() < 5.0);
    let q = cam.measure(&p, &PixelNoise { sigma: 0.0, quantize: true }, &mut ChaCha8Rng::seed_from_u64(0)).unwrap();
    assert_eq!(q, Vec2::new(exact.x.round(), exact.y.round()));
    let bad = PixelNoise { sigma: -1.0, quantize: false };
    assert!(cam.measure(&p, &bad, &mut ChaCha8Rng::seed_from_u64(0)).is_err());
    // The spread matches σ over many draws.
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let n = 20_000;
    let var = (0..n).map(|_| (cam.measure(&p, &noise, &mut rng).unwrap() - exact).x.powi(2)).sum::<f64>() / n as f64;
    assert!((var.sqrt() - 0.5).abs() < 0.02, "σ = {}", var.sqrt());
}

#[test]
fn project_all_uses_the_pose() {
    let cam = Camera::scenario();
    let c_from_o = Pose::translation(0.0, 0.0, 0.5);
    let square = [Vec3::new(-0.1, -0.1, 0.0), Vec3::new(0.1, 0.1, 0.0)];
    let uv = cam.project_all(&c_from_o, &square).unwrap();
    assert_eq!(uv, vec![Vec2::new(160.0, 80.0), Vec2::new(480.0, 400.0)]);
}

#[test]
fn non_finite_coordinates_and_tampered_fields_are_errors_that_name_them() {
    let cam = vs_sim::camera::Camera::scenario();
    let mut out = Vec::new();
    let err = cam.pixels("xy", &[[0.1, 0.2], [f64::NAN, 0.0]], &mut out).unwrap_err();
    assert_eq!(err.to_string(), "xy[1] must be finite, got NaN");
    assert_eq!(err.kind(), vs_core::error::ErrorKind::NonFinite);
    let err = cam.normalized_all("uv", &[[f64::INFINITY, 0.0]], &mut out).unwrap_err();
    assert_eq!(err.to_string(), "uv[0] must be finite, got inf");
    // The fields are public: a loop checks its camera again.
    let mut bad = cam;
    bad.intrinsics.px = -800.0;
    let (c_from_o, cd_from_o) = vs_sim::scenario::poses_a();
    let cfg = vs_sim::simulator::Config { camera: bad, ..Default::default() };
    let err = vs_sim::simulator::simulate_points(&vs_sim::scenario::square(), &c_from_o, &cd_from_o, &cfg).unwrap_err();
    assert!(err.to_string().contains("px"), "{err}");
    bad = cam;
    bad.width = 0;
    assert!(bad.validate().unwrap_err().to_string().contains("image size"));
}
