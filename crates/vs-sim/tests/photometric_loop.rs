//! Photometric servoing through rendered images (`vs_sim::photometric_loop`): convergence on ViSP's
//! textured plane from a displaced start, the records, and bad input.

use std::path::PathBuf;
use vs_core::math::{Pose, Vec3};
use vs_core::photometric::HessianSource;
use vs_sim::camera::Camera;
use vs_sim::image;
use vs_sim::photometric_loop::{PhotometricLoopConfig, pose_error, simulate_photometric};
use vs_sim::render::{Interpolation, TexturedPlane};
use vs_sim::scenario::pose_deg;
use vs_sim::simulator::Status;

fn plane() -> TexturedPlane {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/visp_images/texture.pgm");
    let corners = [[-0.2, -0.2, 0.0], [0.2, -0.2, 0.0], [0.2, 0.2, 0.0], [-0.2, 0.2, 0.0]].map(Vec3::from);
    TexturedPlane::new(image::read(path).unwrap(), corners, Interpolation::Bilinear).unwrap()
}

/// 160 × 120 pixels, `px = py = 300`: the 0.4 m plane fills the image at 0.6 m.
fn config() -> PhotometricLoopConfig {
    PhotometricLoopConfig {
        camera: Camera::new(300.0, 300.0, 80.0, 60.0, 160, 120).unwrap(),
        iterations: 150,
        ..PhotometricLoopConfig::default()
    }
}

fn desired() -> Pose {
    pose_deg([0.0, 0.0, 0.6], [0.0, 0.0, 0.0])
}

/// A start a few centimetres and degrees off, as in Collewet & Marchand's experiments.
fn start() -> Pose {
    pose_deg([0.03, -0.02, 0.65], [3.0, -2.0, 4.0])
}

#[test]
fn converges_from_a_displaced_start_to_a_tenth_of_a_millimetre() {
    let run = simulate_photometric(&plane(), &start(), &desired(), &config()).unwrap();
    assert_eq!(run.status, Status::Completed);
    let (t0, r0) = pose_error(&start(), &desired());
    let (t, r) = pose_error(&run.final_pose, &desired());
    let first_below = run.mse.iter().position(|&m| m < 1e-3);
    eprintln!(
        "photometric: start {:.1} mm / {:.2}°, final {:.2e} mm / {:.2e}° after {} iterations; MSE {:.3e} → {:.3e}, \
         first MSE < 1e-3 at {first_below:?}",
        t0 * 1e3,
        r0.to_degrees(),
        t * 1e3,
        r.to_degrees(),
        run.len(),
        run.mse[0],
        run.mse.last().unwrap()
    );
    assert!(t0 > 0.05 && r0.to_degrees() > 5.0);
    assert!(t < 1e-4 && r.to_degrees() < 0.01, "final error {t} m, {}°", r.to_degrees());
    // The error falls by orders of magnitude, and the last velocities vanish.
    assert!(run.error_norm.last().unwrap() < &(run.error_norm[0] * 1e-3));
    assert!(run.velocities.last().unwrap().norm() < run.velocities[0].norm() * 1e-2);
    // Records: one row per iteration, the images kept at start, goal and end.
    assert_eq!((run.mse.len(), run.poses.len(), run.error_norm.len()), (150, 150, 150));
    assert_eq!(run.poses[0], start());
    assert_eq!(run.pixels, 140 * 100);
    let (w, h) = (160, 120);
    for im in [&run.initial_image, &run.desired_image, &run.final_image] {
        assert_eq!((im.width(), im.height()), (w, h));
    }
    assert_ne!(run.initial_image, run.desired_image);
    let diff = |a: &image::GrayImage, b: &image::GrayImage| {
        a.as_raw().iter().zip(b.as_raw()).map(|(x, y)| (*x as i32 - *y as i32).abs()).max().unwrap()
    };
    assert!(diff(&run.final_image, &run.desired_image) <= 1);
    assert!(diff(&run.initial_image, &run.desired_image) > 50);
    let e = run.error_norm[0];
    assert!((e * e / run.pixels as f64 - run.mse[0]).abs() < 1e-9 * run.mse[0]);
}

#[test]
fn the_current_hessian_also_converges_and_stop_mse_stops() {
    let cfg = PhotometricLoopConfig {
        law: vs_core::photometric::PhotometricConfig { source: HessianSource::Current, ..Default::default() },
        stop_mse: Some(1e-2),
        ..config()
    };
    let run = simulate_photometric(&plane(), &start(), &desired(), &cfg).unwrap();
    let Status::Converged { iteration } = run.status else { panic!("{:?}", run.status) };
    assert_eq!(iteration + 1, run.len());
    assert!(run.mse[iteration] < 1e-2 && run.mse[iteration - 1] >= 1e-2);
    let (t, _) = pose_error(&run.final_pose, &desired());
    assert!(t < 1e-3, "{t}");
}

#[test]
fn cancellation_and_zero_iterations() {
    let cfg = PhotometricLoopConfig { cancel: vs_sim::cancel::Cancel::new(), ..config() };
    cfg.cancel.cancel();
    let run = simulate_photometric(&plane(), &start(), &desired(), &cfg).unwrap();
    assert_eq!(run.status, Status::Cancelled { iteration: 0 });
    assert!(run.is_empty() && run.final_pose == start());
    let run =
        simulate_photometric(&plane(), &start(), &desired(), &PhotometricLoopConfig { iterations: 0, ..config() })
            .unwrap();
    assert_eq!(run.initial_image, run.final_image);
}

#[test]
fn bad_input_is_a_typed_error_naming_it() {
    let p = plane();
    let err = |cfg: PhotometricLoopConfig, start: Pose, goal: Pose| {
        simulate_photometric(&p, &start, &goal, &cfg).unwrap_err().to_string()
    };
    assert!(err(PhotometricLoopConfig { dt: 0.0, ..config() }, start(), desired()).contains("dt"));
    assert!(err(PhotometricLoopConfig { depth: Some(f64::NAN), ..config() }, start(), desired()).contains("depth"));
    assert!(err(PhotometricLoopConfig { border: 70, ..config() }, start(), desired()).contains("border"));
    assert!(err(PhotometricLoopConfig { border: 1, ..config() }, start(), desired()).contains("border"));
    let law = vs_core::photometric::PhotometricConfig { gain: -1.0, ..Default::default() };
    assert!(err(PhotometricLoopConfig { law, ..config() }, start(), desired()).contains("gain"));
    assert!(
        err(PhotometricLoopConfig { iterations: usize::MAX, ..config() }, start(), desired()).contains("iterations")
    );
    let mut bad = start();
    bad.translation.vector.x = f64::INFINITY;
    assert!(err(config(), bad, desired()).contains("cMo"));
    // A desired pose from which the plane is out of view.
    assert!(err(config(), start(), pose_deg([5.0, 0.0, 0.6], [0.0, 0.0, 0.0])).contains("not in view"));
    assert!(err(config(), start(), pose_deg([0.0, 0.0, -0.6], [0.0, 0.0, 0.0])).contains("cdMo"));
}
