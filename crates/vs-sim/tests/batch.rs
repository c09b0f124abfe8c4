//! Batches: deterministic whatever the number of threads, in order, cancellable; a convergence map and a
//! calibration study on the scenario.

use nalgebra::Vector3;
use vs_core::law::InteractionSource;
use vs_core::math::Pose;
use vs_sim::batch::{CalibrationStudy, Progress, calibration_study, convergence_map, run, run_seed};
use vs_sim::camera::PixelNoise;
use vs_sim::scenario::{self, square};
use vs_sim::simulator::Config;

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap()
}

#[test]
fn results_do_not_depend_on_the_number_of_threads() {
    let cd = Pose::translation(0.0, 0.0, 0.5);
    let initial: Vec<Pose> = (0..24)
        .map(|i| Pose::new(Vector3::new(0.0, 0.0, 0.9), Vector3::new(0.0, 0.0, (i as f64 * 7.5).to_radians())))
        .collect();
    let cfg =
        Config { noise: PixelNoise { sigma: 0.3, quantize: false }, seed: 42, iterations: 400, ..Config::default() };
    let map = |threads: usize| {
        pool(threads).install(|| convergence_map(&square(), &initial, &cd, &cfg, 1e-2, &Progress::new()).unwrap())
    };
    let (one, two) = (map(1), map(2));
    assert_eq!(one, two);
    // Rotations about the optical axis from 0 to 172.5°, with pixel noise.
    let converged: Vec<bool> = one.iter().map(|o| o.as_ref().is_some_and(|o| o.converged)).collect();
    let count = converged.iter().filter(|&&c| c).count();
    println!("convergence map: {count}/24 initial rotations about z converge");
    // With the current interaction (the camera retreats, then comes back) every one of them converges.
    assert_eq!(count, 24, "IBVS with the current interaction converges from every rotation about z below 180°");
    assert_ne!(run_seed(42, 0), run_seed(42, 1));
}

#[test]
fn cancellation_skips_the_remaining_runs() {
    let progress = Progress::new();
    let out = pool(1).install(|| {
        run(100, &progress, |i| {
            if i == 9 {
                progress.cancel();
            }
            i
        })
    });
    assert_eq!(out.iter().flatten().count(), 10);
    assert_eq!(out[..10].iter().flatten().copied().collect::<Vec<_>>(), (0..10).collect::<Vec<_>>());
    assert_eq!(progress.done(), 10);
}

#[test]
fn ibvs_converges_under_calibration_errors() {
    let (c, cd) = scenario::poses_a();
    let study = CalibrationStudy { runs: 64, tol: 1e-3, focal: 0.1, principal_point: 20.0, depth: 0.3 };
    let cfg = Config { interaction: InteractionSource::Current, iterations: 600, seed: 3, ..Config::default() };
    let ibvs = calibration_study(&square(), &c, &cd, &cfg, &study, &Progress::new()).unwrap();
    let ok = ibvs.iter().flatten().filter(|o| o.converged).count();
    let worst = ibvs.iter().flatten().filter(|o| o.converged).map(|o| o.final_translation_error).fold(0.0, f64::max);
    println!(
        "IBVS under 10 % focal, 20 px, 30 % depth errors: {ok}/64 converge, worst final position error of those {worst:.2e} m"
    );
    assert!(ok >= 60);
    // Image-based: s* is taught through the same (wrong) model, so the camera still reaches the pose; the
    // residual is that of stopping at ‖e‖ < 1e-3.
    assert!(worst < 5e-3);
}
