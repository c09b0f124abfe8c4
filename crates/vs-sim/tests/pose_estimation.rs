//! Pose from 2-D/3-D point correspondences: exact recovery without noise (DLT, POSIT, the planar homography and
//! both poses of its ambiguity), typed errors on bad input, RANSAC with outliers, and the chapter's Figure 6.6
//! point that 4 coplanar points give a poorly conditioned pose.

mod common;

use common::{gaussian, pose_error, uniform};
use nalgebra::Point3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vs_core::math::{Pose, Vec2, Vec3};
use vs_core::theta_u::theta_u;
use vs_sim::Error;
use vs_sim::pose_estimation::{
    Correspondences, LinearStart, PoseOptions, RansacOptions, estimate_pose, estimate_pose_ransac, refine_pose,
};
use vs_sim::scenario::{self, square};

fn project(c_from_o: &Pose, object: &[Vec3]) -> Vec<Vec2> {
    object
        .iter()
        .map(|p| {
            let q = c_from_o * Point3::from(*p);
            Vec2::new(q.x / q.z, q.y / q.z)
        })
        .collect()
}

/// A random pose that puts the object origin 0.5–1.5 m in front of the camera, near the optical axis, with a
/// rotation of up to ~70° (so every point of a 0.4 m object stays in front).
fn random_pose(rng: &mut ChaCha8Rng) -> Pose {
    let t = Vec3::new(uniform(rng, -0.15, 0.15), uniform(rng, -0.15, 0.15), uniform(rng, 0.5, 1.5));
    let axis = Vec3::new(uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0), uniform(rng, -1.0, 1.0));
    Pose::new(t, axis.normalize() * uniform(rng, 0.0, 1.2))
}

fn random_cloud(rng: &mut ChaCha8Rng, n: usize) -> Vec<Vec3> {
    (0..n).map(|_| Vec3::new(uniform(rng, -0.2, 0.2), uniform(rng, -0.2, 0.2), uniform(rng, -0.2, 0.2))).collect()
}

/// `n` random points of a plane through the object origin with normal `normal`.
fn random_plane(rng: &mut ChaCha8Rng, n: usize, normal: &Vec3) -> Vec<Vec3> {
    let normal = normal.normalize();
    let a = normal.cross(&Vec3::new(0.3, 0.5, 0.7)).normalize();
    let b = normal.cross(&a);
    (0..n).map(|_| a * uniform(rng, -0.2, 0.2) + b * uniform(rng, -0.2, 0.2)).collect()
}

#[test]
fn dlt_recovers_the_pose_exactly_without_noise() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut worst: f64 = 0.0;
    for trial in 0..100 {
        let n = [6, 7, 10, 30][trial % 4];
        let truth = random_pose(&mut rng);
        let object = random_cloud(&mut rng, n);
        let image = project(&truth, &object);
        let points = Correspondences::normalized(&image, &object).unwrap();
        let solution = estimate_pose(&points, &PoseOptions::default()).unwrap();
        assert!(!solution.coplanar && solution.alternative.is_none());
        assert_eq!(solution.best.start, LinearStart::Dlt);
        let err = pose_error(&solution.best.c_from_o, &truth);
        assert!(err < 1e-9, "trial {trial} (n = {n}): error {err:e}");
        assert!(solution.best.residual < 1e-12);
        worst = worst.max(err);
    }
    println!("DLT + VVS, 100 random poses, n = 6..30: worst pose error {worst:.2e}");
}

#[test]
fn pixels_give_the_same_pose_and_residuals_in_pixels() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let truth = random_pose(&mut rng);
    let object = random_cloud(&mut rng, 12);
    let pixels: Vec<Vec2> =
        project(&truth, &object).iter().map(|x| scenario::camera().intrinsics.to_pixel(x.x, x.y)).collect();
    let points = Correspondences::pixels(&pixels, &object, &scenario::camera().intrinsics).unwrap();
    let solution = estimate_pose(&points, &PoseOptions::default()).unwrap();
    assert!(pose_error(&solution.best.c_from_o, &truth) < 1e-9);
    // Move one pixel by 3 px: the residual is in pixels.
    let mut moved = pixels.clone();
    moved[0].x += 3.0;
    let points = Correspondences::pixels(&moved, &object, &scenario::camera().intrinsics).unwrap();
    let at_truth = points.reprojection_errors(&truth);
    assert!((at_truth[0] - 3.0).abs() < 1e-9 && at_truth[1] < 1e-9);
    let solution = estimate_pose(&points, &PoseOptions::default()).unwrap();
    assert!(solution.best.residual > 0.1 && solution.best.residual < 3.0 / 12f64.sqrt());
}

#[test]
fn p3p_and_posit_starts_recover_four_and_five_non_coplanar_points() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut recovered = 0;
    let trials = 100;
    for trial in 0..trials {
        let n = 4 + trial % 2;
        let truth = random_pose(&mut rng);
        let object = random_cloud(&mut rng, n);
        let image = project(&truth, &object);
        let points = Correspondences::normalized(&image, &object).unwrap();
        let solution = estimate_pose(&points, &PoseOptions::default()).unwrap();
        assert!(!solution.coplanar);
        // P4P/P5P may have several exact solutions: the truth must be one of the candidates.
        assert!(solution.best.residual < 1e-12, "trial {trial}: residual {:e}", solution.best.residual);
        if solution.candidates().any(|c| pose_error(&c.c_from_o, &truth) < 1e-9) {
            recovered += 1;
        }
    }
    println!("P3P/POSIT + VVS, n = 4, 5: truth among the candidates in {recovered}/{trials}");
    assert!(recovered >= 95, "{recovered}/{trials}");
}

#[test]
fn homography_recovers_coplanar_points_with_both_candidates() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut worst: f64 = 0.0;
    for trial in 0..100 {
        let n = [4, 5, 8, 25][trial % 4];
        let truth = random_pose(&mut rng);
        let normal = if trial % 2 == 0 {
            Vec3::z()
        } else {
            Vec3::new(uniform(&mut rng, -1.0, 1.0), uniform(&mut rng, -1.0, 1.0), 1.0)
        };
        let object = random_plane(&mut rng, n, &normal);
        let image = project(&truth, &object);
        let points = Correspondences::normalized(&image, &object).unwrap();
        let solution = estimate_pose(&points, &PoseOptions::default()).unwrap();
        assert!(solution.coplanar);
        assert!(matches!(solution.best.start, LinearStart::Homography(_)));
        let err = pose_error(&solution.best.c_from_o, &truth);
        assert!(err < 1e-9, "trial {trial} (n = {n}): error {err:e}");
        let alternative = solution.alternative.expect("both candidates of the planar ambiguity");
        assert!(alternative.residual >= solution.best.residual);
        worst = worst.max(err);
    }
    println!("homography (IPPE) + VVS, 100 random poses, n = 4..25: worst pose error {worst:.2e}");
}

#[test]
fn the_planar_ambiguity_gives_two_minima_from_afar() {
    // The scenario's square seen obliquely from 2 m: the two candidates are distinct local minima whose
    // residuals are close; under noise-free data the true one is exact and best.
    let truth = Pose::new(Vec3::new(0.05, -0.03, 2.0), Vec3::new(0.5, 0.2, 0.1));
    let object = square();
    let points = Correspondences::normalized(&project(&truth, &object), &object).unwrap();
    let solution = estimate_pose(&points, &PoseOptions::default()).unwrap();
    let alternative = solution.alternative.unwrap();
    assert!(pose_error(&solution.best.c_from_o, &truth) < 1e-9);
    let gap = pose_error(&alternative.c_from_o, &solution.best.c_from_o);
    let tilt = theta_u(&(alternative.c_from_o.rotation * solution.best.c_from_o.rotation.inverse())).norm();
    println!(
        "planar ambiguity at 2 m: residuals {:.2e} / {:.2e} (normalized units), candidates {:.1}° apart, conditions {:.0} / {:.0}",
        solution.best.residual,
        alternative.residual,
        tilt.to_degrees(),
        solution.best.condition,
        alternative.condition
    );
    assert!(gap > 1e-3 && tilt > 0.2, "the second minimum is a different pose");
    // A residual of the order of a pixel: indistinguishable from the truth under 1 px noise.
    assert!(alternative.residual * 800.0 < 2.0, "residual {} px", alternative.residual * 800.0);
}

#[test]
fn bad_input_is_a_typed_error() {
    let object = square();
    let truth = Pose::new(Vec3::new(0.0, 0.0, 1.0), Vec3::zeros());
    let image = project(&truth, &object);
    let err = Correspondences::normalized(&image[..3], &object[..3]).unwrap_err();
    assert!(matches!(err, Error::TooFewInputs { needed: 4, got: 3, .. }), "{err}");
    let err = Correspondences::normalized(&image[..3], &object).unwrap_err();
    assert!(matches!(err, Error::LengthMismatch { first_len: 3, second_len: 4, .. }), "{err}");
    let mut nan = image.clone();
    nan[2].y = f64::NAN;
    let err = Correspondences::normalized(&nan, &object).unwrap_err();
    assert!(matches!(err, Error::NonFiniteInput { input: "image points", index: 2, .. }), "{err}");
    let mut inf = object;
    inf[1].z = f64::INFINITY;
    let err = Correspondences::normalized(&image, &inf).unwrap_err();
    assert!(matches!(err, Error::NonFiniteInput { input: "object points", index: 1, .. }), "{err}");
    let mut pixels = image.clone();
    pixels[0].x = f64::NAN;
    let err = Correspondences::pixels(&pixels, &object, &scenario::camera().intrinsics).unwrap_err();
    assert!(matches!(err, Error::NonFiniteInput { input: "pixels", index: 0, .. }), "{err}");
    let line: Vec<Vec3> = (0..6).map(|k| Vec3::new(0.1 * k as f64, 0.05 * k as f64, 0.0)).collect();
    let err = Correspondences::normalized(&project(&truth, &line), &line).unwrap_err();
    assert!(matches!(err, Error::DegenerateConfiguration { input: "object points", .. }), "{err}");
    assert!(err.to_string().contains("collinear"), "{err}");
    let same = vec![Vec3::new(0.1, 0.0, 0.0); 5];
    assert!(Correspondences::normalized(&project(&truth, &same), &same).is_err());

    // The camera centre in the target's plane: the image points are collinear.
    let edge_on = Pose::new(Vec3::new(0.0, 0.0, 1.0), Vec3::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0));
    let points = Correspondences::normalized(&project(&edge_on, &object), &object).unwrap();
    let err = estimate_pose(&points, &PoseOptions::default()).unwrap_err();
    assert!(matches!(err, Error::DegenerateConfiguration { .. }), "{err}");

    // A measured point that can only be explained by a 3-D point behind the camera.
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let c_from_o = random_pose(&mut rng);
    let mut cloud = random_cloud(&mut rng, 8);
    let camera_point = c_from_o * Point3::new(0.05, 0.02, -0.3);
    cloud[5] = (c_from_o.inverse() * Point3::new(camera_point.x, camera_point.y, -camera_point.z.abs())).coords;
    let err = estimate_pose(
        &Correspondences::normalized(&project(&c_from_o, &cloud), &cloud).unwrap(),
        &PoseOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::PointBehindCamera { index: 5, .. }), "{err}");

    // Behind the camera at the initial pose.
    let points = Correspondences::normalized(&image, &object).unwrap();
    let behind = Pose::new(Vec3::new(0.0, 0.0, -1.0), Vec3::zeros());
    let err = refine_pose(&points, &behind, &PoseOptions::default()).unwrap_err();
    assert!(matches!(err, Error::PointBehindCamera { index: 0, .. }), "{err}");
    assert!(err.to_string().contains("object points[0] is not in front of the camera"), "{err}");

    // Non-convergence is reported as such.
    let far = Pose::new(Vec3::new(0.2, -0.1, 1.6), Vec3::new(0.4, 0.3, 0.2));
    let short = PoseOptions { max_iterations: 2, ..PoseOptions::default() };
    let err = refine_pose(&points, &far, &short).unwrap_err();
    assert!(matches!(err, Error::NotConverged { iterations: 2, .. }), "{err}");
    let ok = refine_pose(&points, &far, &PoseOptions::default()).unwrap();
    assert!(pose_error(&ok.c_from_o, &truth) < 1e-9 && ok.start == LinearStart::Given);

    // Options out of range.
    let zero = PoseOptions { max_iterations: 0, ..PoseOptions::default() };
    assert!(matches!(estimate_pose(&points, &zero), Err(Error::InvalidOption { option: "max_iterations", .. })));
    let nan_tol = PoseOptions { tolerance: f64::NAN, ..PoseOptions::default() };
    assert!(matches!(refine_pose(&points, &truth, &nan_tol), Err(Error::InvalidOption { option: "tolerance", .. })));
    let ransac = RansacOptions::new(-1.0);
    let err = estimate_pose_ransac(&points, &PoseOptions::default(), &ransac).unwrap_err();
    assert!(matches!(err, Error::InvalidOption { option: "threshold (ransac)", .. }), "{err}");
    let mut bad_rotation = truth;
    bad_rotation.rotation = nalgebra::Rotation3::from_matrix_unchecked(vs_core::math::Mat3::identity() * 2.0);
    assert!(matches!(refine_pose(&points, &bad_rotation, &PoseOptions::default()), Err(Error::Core(_))));
}

/// Correspondences with `fraction` of the pixels replaced by uniform random pixels (the outliers), and 0.5 px
/// noise on the rest; returns the truth mask.
fn with_outliers(rng: &mut ChaCha8Rng, truth: &Pose, object: &[Vec3], fraction: f64) -> (Vec<Vec2>, Vec<bool>) {
    let n = object.len();
    let outliers = (fraction * n as f64).round() as usize;
    let mut pixels: Vec<Vec2> = project(truth, object)
        .iter()
        .map(|x| scenario::camera().intrinsics.to_pixel(x.x, x.y) + Vec2::new(gaussian(rng, 0.5), gaussian(rng, 0.5)))
        .collect();
    let mut inlier = vec![true; n];
    let mut placed = 0;
    while placed < outliers {
        let i = rng.random_range(0..n);
        if inlier[i] {
            inlier[i] = false;
            // At least 20 px away from the true projection.
            loop {
                let p = Vec2::new(uniform(rng, 0.0, 640.0), uniform(rng, 0.0, 480.0));
                if (p - pixels[i]).norm() > 20.0 {
                    pixels[i] = p;
                    break;
                }
            }
            placed += 1;
        }
    }
    (pixels, inlier)
}

#[test]
fn ransac_recovers_the_pose_with_thirty_percent_outliers() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let options = PoseOptions::default();
    for (case, planar) in [(0, false), (1, true), (2, false), (3, true)] {
        let truth = random_pose(&mut rng);
        let object = if planar { random_plane(&mut rng, 40, &Vec3::z()) } else { random_cloud(&mut rng, 40) };
        let (pixels, inlier) = with_outliers(&mut rng, &truth, &object, 0.3);
        let points = Correspondences::pixels(&pixels, &object, &scenario::camera().intrinsics).unwrap();
        // Without RANSAC the outliers wreck the estimate.
        let plain = estimate_pose(&points, &options).map(|s| pose_error(&s.best.c_from_o, &truth));
        let ransac = RansacOptions::new(2.0).with_seed(case);
        let robust = estimate_pose_ransac(&points, &options, &ransac).unwrap();
        let err = pose_error(&robust.estimate.c_from_o, &truth);
        let wrong = robust.inliers.iter().zip(&inlier).filter(|(a, b)| a != b).count();
        println!(
            "RANSAC case {case} (planar: {planar}): {} trials, {} inliers (truth 28), {wrong} misclassified, residual {:.2} px, pose error {err:.1e} (plain: {plain:?})",
            robust.trials, robust.inlier_count, robust.estimate.residual
        );
        assert_eq!(wrong, 0, "case {case}");
        assert!(err < 0.02, "case {case}: pose error {err}");
        assert!(robust.estimate.residual < 1.0);
        // Deterministic for a seed.
        let again = estimate_pose_ransac(&points, &options, &ransac).unwrap();
        assert_eq!(again, robust);
    }
}

#[test]
fn ransac_fails_cleanly_on_pure_noise() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let object = random_cloud(&mut rng, 12);
    let pixels: Vec<Vec2> =
        (0..12).map(|_| Vec2::new(uniform(&mut rng, 0.0, 640.0), uniform(&mut rng, 0.0, 480.0))).collect();
    let points = Correspondences::pixels(&pixels, &object, &scenario::camera().intrinsics).unwrap();
    let ransac = RansacOptions { min_inliers: 10, max_trials: 200, ..RansacOptions::new(0.5) };
    let err = estimate_pose_ransac(&points, &PoseOptions::default(), &ransac).unwrap_err();
    assert!(matches!(err, Error::RansacFailed { needed: 10, .. }), "{err}");
}

/// Spread of the estimated pose over `trials` noisy images: the RMS over trials of the translation error (m)
/// and of the rotation error angle (rad), and the mean condition number of the interaction matrix.
fn spread(truth: &Pose, object: &[Vec3], sigma_px: f64, trials: usize, seed: u64) -> (f64, f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let clean: Vec<Vec2> =
        project(truth, object).iter().map(|x| scenario::camera().intrinsics.to_pixel(x.x, x.y)).collect();
    let (mut t2, mut r2, mut cond) = (0.0, 0.0, 0.0);
    for _ in 0..trials {
        let noisy: Vec<Vec2> =
            clean.iter().map(|p| p + Vec2::new(gaussian(&mut rng, sigma_px), gaussian(&mut rng, sigma_px))).collect();
        let points = Correspondences::pixels(&noisy, object, &scenario::camera().intrinsics).unwrap();
        let estimate = estimate_pose(&points, &PoseOptions::default()).unwrap().best;
        let best = estimate.c_from_o;
        cond += estimate.condition / trials as f64;
        t2 += (best.translation.vector - truth.translation.vector).norm_squared();
        r2 += theta_u(&(best.rotation * truth.rotation.inverse())).norm_squared();
    }
    ((t2 / trials as f64).sqrt(), (r2 / trials as f64).sqrt(), cond)
}

#[test]
fn four_coplanar_points_give_a_poorly_conditioned_pose() {
    // Figure 6.6: the same 0.2 m square seen under 0.5 px noise. 8 non-coplanar points (the square and a
    // second square 0.2 m behind it, a cube) pin the pose down; the 4 coplanar points do not, and less so
    // the further away they are seen.
    let cube: Vec<Vec3> = square().iter().flat_map(|p| [*p, p + Vec3::new(0.0, 0.0, 0.2)]).collect();
    let tilt = Vec3::new(20f64.to_radians(), 10f64.to_radians(), 0.0);
    let trials = 200;
    let mut rows = Vec::new();
    for distance in [0.5, 1.0, 2.0] {
        let truth = Pose::new(Vec3::new(0.0, 0.0, distance), tilt);
        let (t4, r4, c4) = spread(&truth, &square(), 0.5, trials, 7);
        let (t8, r8, c8) = spread(&truth, &cube, 0.5, trials, 7);
        println!(
            "Z = {distance} m, 0.5 px noise, {trials} trials: 4 coplanar: {:.2} mm, {:.3}° (cond {c4:.0});  8 non-coplanar: {:.2} mm, {:.3}° (cond {c8:.0});  ratios {:.1} / {:.1}",
            t4 * 1e3,
            r4.to_degrees(),
            t8 * 1e3,
            r8.to_degrees(),
            t4 / t8,
            r4 / r8
        );
        rows.push((t4, r4, t8, r8));
    }
    // The rotation is what 4 coplanar points lose: at every distance its spread is several times the cube's,
    // and an order of magnitude at 2 m; the translation spread is larger too (less so: depth dominates it).
    for (k, &(t4, r4, t8, r8)) in rows.iter().enumerate() {
        assert!(t4 > t8 && r4 > 2.5 * r8, "distance #{k}: 4 coplanar spread must exceed the cube's");
    }
    assert!(rows[2].1 > 8.0 * rows[2].3, "at 2 m: rotation spread ratio {}", rows[2].1 / rows[2].3);
    // From 0.5 m to 2 m the coplanar rotation spread grows much faster than the cube's.
    let growth = rows[2].1 / rows[0].1;
    let cube_growth = rows[2].3 / rows[0].3;
    println!("rotation spread from 0.5 m to 2 m: 4 coplanar ×{growth:.1}, 8 non-coplanar ×{cube_growth:.1}");
    assert!(growth > 8.0 && growth > 2.0 * cube_growth, "growth {growth}, cube {cube_growth}");
}
