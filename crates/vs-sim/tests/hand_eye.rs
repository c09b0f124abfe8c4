//! Hand-eye calibration on simulated pairs of robot and camera poses: exact recovery without noise, a sensible
//! error under noise, and typed errors for too few poses and degenerate motions.

mod common;

use common::{gaussian, pose_error, uniform};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use vs_core::math::{Pose, Vec3, Vec6};
use vs_core::se3::exp_se3;
use vs_core::theta_u::theta_u;
use vs_sim::Error;
use vs_sim::hand_eye::{HandEyeOptions, calibrate_eye_in_hand, calibrate_eye_to_hand, solve_ax_xb};

fn random_vec(rng: &mut ChaCha8Rng, half: f64) -> Vec3 {
    Vec3::new(uniform(rng, -half, half), uniform(rng, -half, half), uniform(rng, -half, half))
}

/// Rotation (rad) and translation (m) errors.
fn errors(estimate: &Pose, truth: &Pose) -> (f64, f64) {
    let r = theta_u(&(estimate.rotation * truth.rotation.inverse())).norm();
    (r, (estimate.translation.vector - truth.translation.vector).norm())
}

/// A scene: a camera on the tool, a target in the base frame, and `n` tool poses around a nominal one
/// (rotations up to ~0.8 rad about random axes, 0.2 m of translation), all looking at the target.
struct Scene {
    e_from_c: Pose,
    f_from_o: Pose,
    f_from_e: Vec<Pose>,
}

impl Scene {
    fn random(rng: &mut ChaCha8Rng, n: usize) -> Self {
        let e_from_c = Pose::new(Vec3::new(0.05, -0.03, 0.12) + random_vec(rng, 0.02), random_vec(rng, 1.5));
        let f_from_o = Pose::new(Vec3::new(0.6, 0.0, 0.0) + random_vec(rng, 0.1), random_vec(rng, 1.0));
        let nominal = Pose::new(Vec3::new(0.5, 0.0, 0.5), Vec3::new(3.0, 0.0, 0.0));
        let f_from_e = (0..n).map(|_| nominal * Pose::new(random_vec(rng, 0.1), random_vec(rng, 0.45))).collect();
        Self { e_from_c, f_from_o, f_from_e }
    }

    fn c_from_o(&self) -> Vec<Pose> {
        self.f_from_e.iter().map(|f_e| (f_e * self.e_from_c).inverse() * self.f_from_o).collect()
    }
}

/// `cMo` measured with `sigma_t` (m) and `sigma_r` (rad) of Gaussian noise per axis.
fn noisy(rng: &mut ChaCha8Rng, poses: &[Pose], sigma_t: f64, sigma_r: f64) -> Vec<Pose> {
    poses
        .iter()
        .map(|p| {
            let mut v = Vec6::zeros();
            for k in 0..3 {
                v[k] = gaussian(rng, sigma_t);
                v[3 + k] = gaussian(rng, sigma_r);
            }
            exp_se3(&v, 1.0) * p
        })
        .collect()
}

#[test]
fn eye_in_hand_is_exact_without_noise() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut worst: f64 = 0.0;
    let mut worst_linear: f64 = 0.0;
    for trial in 0..20 {
        let scene = Scene::random(&mut rng, 10 + trial % 6);
        let calibration =
            calibrate_eye_in_hand(&scene.f_from_e, &scene.c_from_o(), &HandEyeOptions::default()).unwrap();
        let err = pose_error(&calibration.e_from_c, &scene.e_from_c);
        let err_linear = pose_error(&calibration.linear_e_from_c, &scene.e_from_c);
        assert!(err < 1e-9, "trial {trial}: error {err:e}");
        assert!(pose_error(&calibration.f_from_o, &scene.f_from_o) < 1e-9);
        assert!(calibration.residuals.translation_rms < 1e-12 && calibration.residuals.rotation_rms < 1e-12);
        worst = worst.max(err);
        worst_linear = worst_linear.max(err_linear);
    }
    println!(
        "hand-eye without noise, 20 scenes of 10–15 poses: worst eMc error {worst:.1e} (linear step {worst_linear:.1e})"
    );
    assert!(worst_linear < 1e-9);
}

#[test]
fn eye_to_hand_is_exact_without_noise() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let scene = Scene::random(&mut rng, 12);
    // Reinterpret: the camera fixed in the base (fMc), the target on the tool (eMo).
    let (f_from_c, e_from_o) = (scene.f_from_o.inverse(), scene.e_from_c);
    let c_from_o: Vec<Pose> = scene.f_from_e.iter().map(|f_e| f_from_c.inverse() * f_e * e_from_o).collect();
    let calibration = calibrate_eye_to_hand(&scene.f_from_e, &c_from_o, &HandEyeOptions::default()).unwrap();
    assert!(pose_error(&calibration.f_from_c, &f_from_c) < 1e-9);
    assert!(pose_error(&calibration.e_from_o, &e_from_o) < 1e-9);
}

#[test]
fn eye_in_hand_under_noise_has_a_sensible_error() {
    // 1 mm and 1 mrad (0.057°) of noise per axis on every cMo, 15 stations, 50 Monte-Carlo scenes.
    let (sigma_t, sigma_r) = (1e-3, 1e-3);
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let runs = 50;
    let (mut lin_r, mut lin_t, mut ref_r, mut ref_t) = (0.0, 0.0, 0.0, 0.0);
    let (mut max_r, mut max_t): (f64, f64) = (0.0, 0.0);
    for _ in 0..runs {
        let scene = Scene::random(&mut rng, 15);
        let measured = noisy(&mut rng, &scene.c_from_o(), sigma_t, sigma_r);
        let calibration = calibrate_eye_in_hand(&scene.f_from_e, &measured, &HandEyeOptions::default()).unwrap();
        let (lr, lt) = errors(&calibration.linear_e_from_c, &scene.e_from_c);
        let (rr, rt) = errors(&calibration.e_from_c, &scene.e_from_c);
        lin_r += lr * lr / runs as f64;
        lin_t += lt * lt / runs as f64;
        ref_r += rr * rr / runs as f64;
        ref_t += rt * rt / runs as f64;
        max_r = max_r.max(rr);
        max_t = max_t.max(rt);
        // The residuals reflect the noise level.
        assert!(calibration.residuals.rotation_rms < 5.0 * sigma_r * 3f64.sqrt());
    }
    let (lin_r, lin_t, ref_r, ref_t) = (lin_r.sqrt(), lin_t.sqrt(), ref_r.sqrt(), ref_t.sqrt());
    println!(
        "hand-eye, 15 poses, noise 1 mm / 1 mrad per axis, {runs} scenes: RMS eMc error linear {:.3} mrad / {:.2} mm, refined {:.3} mrad / {:.2} mm (worst refined {:.3} mrad / {:.2} mm)",
        lin_r * 1e3,
        lin_t * 1e3,
        ref_r * 1e3,
        ref_t * 1e3,
        max_r * 1e3,
        max_t * 1e3
    );
    assert!(ref_r < 2e-3 && ref_t < 3e-3, "refined error {ref_r} rad, {ref_t} m");
    assert!(max_r < 5e-3 && max_t < 1e-2);
    // The refinement (the maximum-likelihood estimate for this noise) is at least as good as the pairwise
    // linear solution, which is already close to efficient here.
    assert!(ref_r < 1.1 * lin_r && ref_t < 1.1 * lin_t);
}

#[test]
fn too_few_or_degenerate_poses_are_errors() {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let scene = Scene::random(&mut rng, 12);
    let c_from_o = scene.c_from_o();
    let options = HandEyeOptions::default();
    let err = calibrate_eye_in_hand(&scene.f_from_e[..2], &c_from_o[..2], &options).unwrap_err();
    assert!(matches!(err, Error::TooFewInputs { needed: 3, got: 2, .. }), "{err}");
    let err = calibrate_eye_in_hand(&scene.f_from_e, &c_from_o[..5], &options).unwrap_err();
    assert!(
        matches!(err, Error::LengthMismatch { first: "fMe", first_len: 12, second: "cMo", second_len: 5 }),
        "{err}"
    );

    // Every motion a rotation about the tool's z axis (with translations): rotation about z and the
    // translation along it are unobservable.
    let nominal = scene.f_from_e[0];
    let about_z: Vec<Pose> = (0..10)
        .map(|k| nominal * Pose::new(random_vec(&mut rng, 0.1), Vec3::new(0.0, 0.0, 0.1 + 0.15 * k as f64)))
        .collect();
    let c_z: Vec<Pose> = about_z.iter().map(|f_e| (f_e * scene.e_from_c).inverse() * scene.f_from_o).collect();
    let err = calibrate_eye_in_hand(&about_z, &c_z, &options).unwrap_err();
    assert!(matches!(err, Error::DegenerateConfiguration { input: "robot motions", .. }), "{err}");
    assert!(err.to_string().contains("parallel"), "{err}");
    // Pure translations too.
    let translations: Vec<Pose> =
        (0..5).map(|_| nominal * Pose::new(random_vec(&mut rng, 0.1), Vec3::zeros())).collect();
    let c_t: Vec<Pose> = translations.iter().map(|f_e| (f_e * scene.e_from_c).inverse() * scene.f_from_o).collect();
    assert!(matches!(calibrate_eye_in_hand(&translations, &c_t, &options), Err(Error::DegenerateConfiguration { .. })));

    // Non-finite and non-rigid poses name the pose.
    let mut bad = c_from_o.clone();
    bad[4].translation.vector.y = f64::NAN;
    let err = calibrate_eye_in_hand(&scene.f_from_e, &bad, &options).unwrap_err();
    assert!(matches!(err, Error::NonFiniteInput { input: "cMo", index: 4, .. }), "{err}");
    let mut skewed = scene.f_from_e.clone();
    skewed[7].rotation = nalgebra::Rotation3::from_matrix_unchecked(skewed[7].rotation.matrix() * 1.1);
    let err = calibrate_eye_in_hand(&skewed, &c_from_o, &options).unwrap_err();
    assert!(matches!(err, Error::InvalidPose { input: "fMe", index: 7, .. }), "{err}");
    assert!(err.to_string().starts_with("fMe[7]: fMe is not a rotation matrix"), "{err}");
    let nan_options = HandEyeOptions { tolerance: f64::NAN, ..options };
    assert!(matches!(
        calibrate_eye_in_hand(&scene.f_from_e, &c_from_o, &nan_options),
        Err(Error::InvalidOption { option: "tolerance", .. })
    ));
}

#[test]
fn ax_xb_from_motion_pairs() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let x = Pose::new(random_vec(&mut rng, 0.2), random_vec(&mut rng, 1.5));
    let a: Vec<Pose> = (0..4).map(|_| Pose::new(random_vec(&mut rng, 0.3), random_vec(&mut rng, 1.0))).collect();
    let b: Vec<Pose> = a.iter().map(|a_k| x.inverse() * a_k * x).collect();
    let solved = solve_ax_xb(&a, &b, 1e-3).unwrap();
    assert!(pose_error(&solved, &x) < 1e-10);
    assert!(matches!(solve_ax_xb(&a[..1], &b[..1], 1e-3), Err(Error::TooFewInputs { needed: 2, .. })));
}
