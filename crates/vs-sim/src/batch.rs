//! Many independent simulations in parallel (rayon): convergence-domain maps over initial poses and
//! Monte-Carlo studies of calibration errors. Results come back in input order and, for a given seed, are
//! the same whatever the number of threads: run `i` draws from its own RNG seeded by `(seed, i)`.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::cancel::Cancel;
use crate::error::Result;
use crate::simulator::{Config, ControllerModel, Status, Summary, check_non_negative, simulate_points_into};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use vs_core::intrinsics::Intrinsics;
use vs_core::math::{Pose, Vec3};

/// Progress of a batch, shared with the threads that run it: read it from another thread to report
/// progress, set [`Progress::cancel`] to stop early (runs not yet started are skipped, runs under way stop
/// with [`Status::Cancelled`]).
#[derive(Debug, Default)]
pub struct Progress {
    done: AtomicUsize,
    cancel: Cancel,
}

impl Progress {
    /// A fresh counter.
    pub fn new() -> Self {
        Self { done: AtomicUsize::new(0), cancel: Cancel::new() }
    }
    /// Runs finished so far.
    pub fn done(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }
    /// Asks the batch to stop.
    pub fn cancel(&self) {
        self.cancel.cancel();
    }
    /// Whether the batch was asked to stop.
    pub fn is_cancelled(&self) -> bool {
        self.cancel.is_cancelled()
    }
    /// The flag the runs of the batch watch.
    pub fn cancel_flag(&self) -> &Cancel {
        &self.cancel
    }
}

/// Most runs of one study ([`CalibrationStudy::runs`]): their outcomes take about 100 bytes each.
pub const MAX_RUNS: usize = 10_000_000;

/// Runs `job(i)` for `i in 0..n` on rayon's pool; `None` for the runs skipped after a cancellation.
pub fn run<T: Send>(n: usize, progress: &Progress, job: impl Fn(usize) -> T + Sync) -> Vec<Option<T>> {
    run_each((0..n).into_par_iter(), progress, job)
}

/// Runs `job` on every item of `items` on rayon's pool, in order; `None` for the runs skipped after a
/// cancellation.
fn run_each<I: IndexedParallelIterator, T: Send>(
    items: I,
    progress: &Progress,
    job: impl Fn(I::Item) -> T + Sync,
) -> Vec<Option<T>> {
    items
        .map(|item| {
            if progress.is_cancelled() {
                return None;
            }
            let out = job(item);
            progress.done.fetch_add(1, Ordering::Relaxed);
            Some(out)
        })
        .collect()
}

/// The independent seed of run `i` of a batch seeded with `seed` (SplitMix64 of both).
pub fn run_seed(seed: u64, i: usize) -> u64 {
    let mut z = seed ^ (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The outcome of one run of a study, small enough to keep thousands.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// `‖e‖` fell below the tolerance.
    pub converged: bool,
    /// The first iteration with `‖e‖ <` tolerance.
    pub iterations: Option<usize>,
    /// `‖e‖` of the last recorded iteration.
    pub final_error: f64,
    /// Distance between the final and the desired camera centres (m).
    pub final_translation_error: f64,
    /// How the run ended (`Failed` holds the error of a run that could not start).
    pub status: Status,
    /// Iterations simulated.
    pub steps: usize,
}

/// The outcome of one run of a batch: [`simulate_points`](crate::simulator::simulate_points) keeping only
/// what an [`Outcome`] reports (no record grows with the run).
/// A run whose configuration could not be built (`cfg` an error) fails with that error.
fn outcome(points_o: &[Vec3], c_from_o: &Pose, cd_from_o: &Pose, cfg: Result<Config>, tol: f64) -> Outcome {
    let mut summary = Summary::new(tol);
    let run = cfg.and_then(|cfg| simulate_points_into(points_o, c_from_o, cd_from_o, &cfg, &mut summary));
    match run {
        Ok((final_pose, status)) => {
            let iterations = summary.first_below;
            let dt = (final_pose.inverse().translation.vector - cd_from_o.inverse().translation.vector).norm();
            Outcome {
                converged: iterations.is_some()
                    && matches!(status, Status::Completed | Status::Converged { .. } | Status::PointOccluded { .. }),
                iterations,
                final_error: summary.last_error.unwrap_or(f64::INFINITY),
                final_translation_error: dt,
                steps: summary.rows,
                status,
            }
        }
        Err(e) => Outcome {
            converged: false,
            iterations: None,
            final_error: f64::INFINITY,
            final_translation_error: f64::INFINITY,
            status: Status::Failed { iteration: 0, message: e.to_string() },
            steps: 0,
        },
    }
}

/// A convergence-domain map: one run from every initial pose, stopped once `‖e‖ < tol`.
pub fn convergence_map(
    points_o: &[Vec3],
    initial: &[Pose],
    cd_from_o: &Pose,
    cfg: &Config,
    tol: f64,
    progress: &Progress,
) -> Result<Vec<Option<Outcome>>> {
    check_non_negative("tol", tol)?;
    let cfg = Config { stop_error: Some(tol), cancel: progress.cancel_flag().clone(), ..cfg.clone() };
    cfg.validate()?;
    Ok(run_each(initial.par_iter().enumerate(), progress, |(i, c_from_o)| {
        let cfg = Config { seed: run_seed(cfg.seed, i), ..cfg.clone() };
        outcome(points_o, c_from_o, cd_from_o, Ok(cfg), tol)
    }))
}

/// A Monte-Carlo study of calibration errors: how many runs, the standard deviations of the errors, and
/// the convergence tolerance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationStudy {
    /// Number of runs, at most [`MAX_RUNS`].
    pub runs: usize,
    /// `‖e‖` under which a run has converged.
    pub tol: f64,
    /// Relative error of `px` and `py` (e.g. 0.05 for 5 %).
    pub focal: f64,
    /// Error of `u0` and `v0`, in pixels.
    pub principal_point: f64,
    /// Relative error of the depths the controller uses.
    pub depth: f64,
}

/// A Monte-Carlo study of calibration errors: `n` runs from `c_from_o`, each with the controller's
/// intrinsics and depth scale drawn around the true ones.
pub fn calibration_study(
    points_o: &[Vec3],
    c_from_o: &Pose,
    cd_from_o: &Pose,
    cfg: &Config,
    study: &CalibrationStudy,
    progress: &Progress,
) -> Result<Vec<Option<Outcome>>> {
    let (errors, n, tol) = (study, study.runs, study.tol);
    if n > MAX_RUNS {
        return Err(crate::Error::Invalid { input: "runs", why: format!("must be at most {MAX_RUNS}, got {n}") });
    }
    for (name, v) in
        [("focal", study.focal), ("principal_point", study.principal_point), ("depth", study.depth), ("tol", tol)]
    {
        check_non_negative(name, v)?;
    }
    let cfg = Config { stop_error: Some(tol), cancel: progress.cancel_flag().clone(), ..cfg.clone() };
    let gauss = |sigma: f64| {
        Normal::new(0.0, sigma).map_err(|e| crate::Error::Invalid { input: "calibration error", why: e.to_string() })
    };
    let (nf, nc, nd) = (gauss(errors.focal)?, gauss(errors.principal_point)?, gauss(errors.depth)?);
    let truth = cfg.camera.intrinsics;
    Ok(run(n, progress, |i| {
        let mut rng = ChaCha8Rng::seed_from_u64(run_seed(cfg.seed, i));
        let model = Intrinsics::new(
            truth.px * (1.0 + nf.sample(&mut rng)),
            truth.py * (1.0 + nf.sample(&mut rng)),
            truth.u0 + nc.sample(&mut rng),
            truth.v0 + nc.sample(&mut rng),
        );
        let depth_scale = (1.0 + nd.sample(&mut rng)).max(0.05);
        let cfg = model.map_err(crate::Error::from).map(|m| Config {
            model: ControllerModel { intrinsics: Some(m), depth_scale },
            seed: run_seed(cfg.seed, i),
            ..cfg.clone()
        });
        outcome(points_o, c_from_o, cd_from_o, cfg, tol)
    }))
}
