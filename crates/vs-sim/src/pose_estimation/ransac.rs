//! RANSAC [FIS 81] around the pose estimators: minimal samples of 4 correspondences, hypotheses scored by their
//! inlier count (ties broken by the inliers' squared error), the trial count adapted to the inlier ratio, and
//! a final estimate on the consensus set, re-estimated until the set is stable. Seeded: the same seed gives
//! the same answer.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use super::{Correspondences, PoseEstimate, PoseOptions, estimate_pose, few_point_starts, homography, vvs};
use crate::error::{Error, Result};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use vs_core::math::Pose;

/// Size of a minimal sample.
const SAMPLE: usize = 4;

/// Gauss–Newton iterations spent on a hypothesis from a minimal sample.
const HYPOTHESIS_ITERATIONS: usize = 20;

/// Rounds of re-estimation on the consensus set.
const MAX_ROUNDS: usize = 10;

/// Most minimal samples RANSAC may be asked to draw (10⁵ draws an all-inlier sample of 4 with
/// probability 0.999 down to an inlier ratio of 9 %).
pub const MAX_TRIALS: usize = 100_000;

/// Options of [`estimate_pose_ransac`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RansacOptions {
    /// A correspondence is an inlier when its reprojection error is at most this, in the input's units
    /// (pixels for [`Correspondences::pixels`]).
    pub threshold: f64,
    /// Largest number of minimal samples drawn, at most [`MAX_TRIALS`].
    pub max_trials: usize,
    /// Stop early once an all-inlier sample has been drawn with this probability (given the best inlier
    /// ratio so far); `1` never stops early.
    pub confidence: f64,
    /// Fewest inliers for an answer (at least 4).
    pub min_inliers: usize,
    /// Seed of the sampler (ChaCha8): the same seed gives the same samples and result.
    pub seed: u64,
}

impl RansacOptions {
    /// The defaults of every option but the threshold (here 0): 1000 trials, confidence 0.999, a minimal
    /// sample of inliers, seed 0.
    pub const DEFAULT: Self =
        Self { threshold: 0.0, max_trials: 1000, confidence: 0.999, min_inliers: SAMPLE, seed: 0 };

    /// Options with this inlier `threshold`, 1000 trials, confidence 0.999, at least 4 inliers and seed 0.
    pub fn new(threshold: f64) -> Self {
        Self { threshold, ..Self::DEFAULT }
    }

    /// The same options with another seed.
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    fn check(&self) -> Result<()> {
        if !(self.threshold.is_finite() && self.threshold > 0.0) {
            return Err(Error::InvalidOption {
                option: "threshold (ransac)",
                why: "must be finite and > 0",
                value: self.threshold,
            });
        }
        if !(1..=MAX_TRIALS).contains(&self.max_trials) {
            return Err(Error::InvalidOption {
                option: "max_trials",
                why: "must be in 1..=100000",
                value: self.max_trials as f64,
            });
        }
        if !(self.confidence > 0.0 && self.confidence <= 1.0) {
            return Err(Error::InvalidOption {
                option: "confidence",
                why: "must be in (0, 1]",
                value: self.confidence,
            });
        }
        if self.min_inliers < SAMPLE {
            return Err(Error::InvalidOption {
                option: "min_inliers",
                why: "must be ≥ 4",
                value: self.min_inliers as f64,
            });
        }
        Ok(())
    }
}

/// The result of [`estimate_pose_ransac`].
#[derive(Debug, Clone, PartialEq)]
pub struct RansacEstimate {
    /// The pose refined on the inliers; its residual is the inliers' RMS reprojection error.
    pub estimate: PoseEstimate,
    /// Per correspondence, whether it is an inlier of `estimate`.
    pub inliers: Vec<bool>,
    /// Number of inliers.
    pub inlier_count: usize,
    /// Minimal samples drawn.
    pub trials: usize,
}

/// Robust `cMo` by RANSAC [FIS 81]: hypotheses from random minimal samples of 4 correspondences (the linear
/// starts of [`estimate_pose`], briefly refined), the one with most inliers kept, then [`estimate_pose`] and
/// a refinement from the hypothesis on its inliers, repeated until the inlier set is stable.
///
/// Errors: invalid options; no hypothesis with `min_inliers` inliers ([`Error::RansacFailed`]); the final
/// estimate's errors (see [`estimate_pose`]).
pub fn estimate_pose_ransac(
    points: &Correspondences,
    options: &PoseOptions,
    ransac: &RansacOptions,
) -> Result<RansacEstimate> {
    options.check()?;
    ransac.check()?;
    let n = points.len();
    if ransac.min_inliers > n {
        return Err(Error::InvalidOption {
            option: "min_inliers",
            why: "must be at most the number of correspondences",
            value: ransac.min_inliers as f64,
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(ransac.seed);
    let mut best: Option<(usize, f64, Pose)> = None;
    let mut needed_trials = ransac.max_trials;
    let mut trials = 0;
    let mut sample = [0usize; SAMPLE];
    while trials < needed_trials {
        trials = trials.saturating_add(1);
        for k in 0..SAMPLE {
            // Slot k, drawn distinct from the slots before it.
            let Some((drawn, [slot, ..])) = sample.split_at_mut_checked(k) else { break };
            *slot = loop {
                let i = rng.random_range(0..n);
                if !drawn.contains(&i) {
                    break i;
                }
            };
        }
        let Ok(subset) = points.subset(&sample) else { continue };
        for pose in hypotheses(&subset, options) {
            let (count, score) = consensus(points, &pose, ransac.threshold);
            let better = match best {
                None => true,
                Some((c, s, _)) => count > c || (count == c && score < s),
            };
            if better {
                best = Some((count, score, pose));
                needed_trials = needed_trials.min(trials_for(count as f64 / n as f64, ransac.confidence));
                needed_trials = needed_trials.max(trials);
            }
        }
    }
    let failed = |best_inliers| Error::RansacFailed {
        trials,
        points: n,
        best_inliers,
        needed: ransac.min_inliers,
        threshold: ransac.threshold,
    };
    let Some((count, _, mut pose)) = best else { return Err(failed(0)) };
    if count < ransac.min_inliers {
        return Err(failed(count));
    }
    let mut inliers = inlier_mask(points, &pose, ransac.threshold);
    let mut estimate = None;
    for _ in 0..MAX_ROUNDS {
        let indices: Vec<usize> = inliers.iter().enumerate().filter(|&(_, &inlier)| inlier).map(|(i, _)| i).collect();
        if indices.len() < ransac.min_inliers {
            return Err(failed(indices.len()));
        }
        let subset = points.subset(&indices)?;
        let mut candidates: Vec<PoseEstimate> = Vec::with_capacity(3);
        if let Ok(r) = vvs::refine(&subset, &pose, options.max_iterations, options.tolerance)
            .and_then(|r| r.into_estimate(super::LinearStart::Given, options.tolerance))
        {
            candidates.push(r);
        }
        let fresh = estimate_pose(&subset, options);
        match fresh {
            Ok(solution) => candidates.extend(solution.candidates().copied()),
            Err(e) if candidates.is_empty() => return Err(e),
            Err(_) => {}
        }
        let Some(e) = candidates.into_iter().min_by(|a, b| a.residual.total_cmp(&b.residual)) else {
            return Err(failed(indices.len()));
        };
        pose = e.c_from_o;
        estimate = Some(e);
        let new_inliers = inlier_mask(points, &pose, ransac.threshold);
        if new_inliers == inliers {
            break;
        }
        if new_inliers.iter().filter(|&&b| b).count() < ransac.min_inliers {
            break;
        }
        inliers = new_inliers;
    }
    let estimate = estimate.ok_or_else(|| failed(count))?;
    let inlier_count = inliers.iter().filter(|&&b| b).count();
    Ok(RansacEstimate { estimate, inliers, inlier_count, trials })
}

/// The poses a minimal sample suggests: its linear starts, each refined briefly (converged or not).
fn hypotheses(sample: &Correspondences, options: &PoseOptions) -> Vec<Pose> {
    let starts: Vec<Pose> = if sample.planarity() > options.coplanarity_tolerance {
        few_point_starts(sample).0.into_iter().map(|(p, _)| p).collect()
    } else {
        homography::planar_poses(sample).map(Vec::from).unwrap_or_default()
    };
    starts
        .iter()
        .filter_map(|s| vvs::refine(sample, s, HYPOTHESIS_ITERATIONS, options.tolerance).ok().map(|r| r.pose))
        .collect()
}

/// Inlier count of `pose` and the truncated squared error `Σ min(eᵢ², τ²)` (MSAC's score) used to break ties.
fn consensus(points: &Correspondences, pose: &Pose, threshold: f64) -> (usize, f64) {
    let mut count: usize = 0;
    let mut score = 0.0;
    for e in points.errors(pose) {
        if e <= threshold {
            count = count.saturating_add(1);
            score += e * e;
        } else {
            score += threshold * threshold;
        }
    }
    (count, score)
}

fn inlier_mask(points: &Correspondences, pose: &Pose, threshold: f64) -> Vec<bool> {
    points.errors(pose).map(|e| e <= threshold).collect()
}

/// Trials needed to draw an all-inlier minimal sample with probability `confidence` at inlier ratio `w`.
fn trials_for(w: f64, confidence: f64) -> usize {
    let p_good = w.powi(SAMPLE as i32);
    if confidence >= 1.0 || p_good <= 0.0 {
        return usize::MAX;
    }
    if p_good >= 1.0 {
        return 1;
    }
    let k = (1.0 - confidence).ln() / (1.0 - p_good).ln();
    if k.is_finite() { k.ceil().max(1.0) as usize } else { usize::MAX }
}
