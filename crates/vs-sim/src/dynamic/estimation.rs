//! Runtime-sized estimation of interaction matrices (`vs_core::estimation`, section 6.2.4.4):
//! [`DynOnlineInteraction`] (`L̂` of `1 ≤ rows ≤` [`MAX_TRACKED`] rows, Broyden or recursive least squares)
//! and [`DynDepthEstimator`] (the depths of `1 ≤ points ≤` [`MAX_TRACKED`] image points).
//!
//! Each wraps the vs-core type of capacity [`MAX_TRACKED`]; rows and points are independent, so the padding
//! (zero rows, idle points) leaves the others exactly as the vs-core type of their size computes them. The
//! size belongs to the configuration (the rows of the initial matrix, the prior depths); `from_parts` checks
//! the configuration, the state and the padding as vs-core does. Nothing is allocated per update.

use super::{MAX_TRACKED, check_size};
use nalgebra::SVector;
use vs_core::estimation::{
    DepthEstimator, DepthEstimatorConfig, DepthEstimatorState, OnlineInteraction, OnlineInteractionConfig,
    OnlineInteractionState, UpdateRule,
};
use vs_core::features::point::Point;
use vs_core::math::{Interaction, Vec2, Vec6};
use vs_core::{Error, Result};

/// Checks that a slice named `input` has `expected` entries.
fn check_len<T>(input: &'static str, values: &[T], expected: usize) -> Result<()> {
    if values.len() == expected { Ok(()) } else { Err(Error::SizeMismatch { input, expected, got: values.len() }) }
}

/// `L̂` (`rows × 6`) estimated online from the measured feature changes and camera displacements
/// (vs-core's `OnlineInteraction`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynOnlineInteraction {
    inner: OnlineInteraction<MAX_TRACKED>,
}

impl DynOnlineInteraction {
    /// Starts from the rows of `initial` with `rule`, the least-squares covariance `initial_covariance · I`,
    /// and updates skipped for `‖Δr‖ ≤ min_motion` (checked as vs-core does).
    pub fn new(initial: &[[f64; 6]], rule: UpdateRule, initial_covariance: f64, min_motion: f64) -> Result<Self> {
        let rows = initial.len();
        let l = Interaction::<MAX_TRACKED>::from_fn(|i, j| initial.get(i).map_or(0.0, |r| r[j]));
        let inner = OnlineInteraction::new(&l, rows, rule)?
            .with_initial_covariance(initial_covariance)?
            .with_min_motion(min_motion)?;
        Ok(Self { inner })
    }

    /// The estimator of `config` in `state`, both checked as vs-core does.
    pub fn from_parts(
        config: OnlineInteractionConfig<MAX_TRACKED>,
        state: OnlineInteractionState<MAX_TRACKED>,
    ) -> Result<Self> {
        Ok(Self { inner: OnlineInteraction::from_parts(config, state)? })
    }

    /// The configuration (with the initial matrix and its number of rows).
    pub fn config(&self) -> &OnlineInteractionConfig<MAX_TRACKED> {
        self.inner.config()
    }

    /// The state.
    pub fn state(&self) -> &OnlineInteractionState<MAX_TRACKED> {
        self.inner.state()
    }

    /// One update from the feature change `ds` (`rows`) caused by the camera displacement `dr = v Δt` (6).
    /// Returns whether `L̂` was updated.
    pub fn update(&mut self, ds: &[f64], dr: &[f64]) -> Result<bool> {
        let rows = self.rows();
        check_len("ds", ds, rows)?;
        check_len("dr", dr, 6)?;
        let ds = SVector::<f64, MAX_TRACKED>::from_fn(|i, _| if i < rows { ds[i] } else { 0.0 });
        self.inner.update(&ds, &Vec6::from_column_slice(dr))
    }

    /// The estimate `L̂`, one row of 6 per feature row.
    pub fn interaction(&self) -> Vec<[f64; 6]> {
        let l = self.inner.interaction();
        (0..self.rows()).map(|i| core::array::from_fn(|j| l[(i, j)])).collect()
    }

    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.inner.rows()
    }

    /// Number of updates made.
    pub fn updates(&self) -> u64 {
        self.inner.updates()
    }

    /// `‖Δs − L̂Δr‖` of the last call, before its update.
    pub fn residual(&self) -> f64 {
        self.inner.residual()
    }

    /// The update rule.
    pub fn rule(&self) -> UpdateRule {
        self.config().rule
    }

    /// Back to the initial matrix and covariance.
    pub fn reset(&mut self) {
        self.inner.reset();
    }
}

/// The configuration of a [`DynDepthEstimator`]: its number of points and vs-core's padded configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct DynDepthEstimatorConfig {
    /// The number of points.
    pub points: usize,
    /// The priors (entries past `points` are 1) and the forgetting factor.
    pub estimator: DepthEstimatorConfig<MAX_TRACKED>,
}

/// The depths of `points` image points estimated from their motion and the measured camera twist
/// (vs-core's `DepthEstimator`); the idle points past `points` sit at the origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynDepthEstimator {
    points: usize,
    inner: DepthEstimator<MAX_TRACKED>,
    /// The last depths, padded (what [`DynDepthEstimator::update`] returns a slice of).
    depths: [f64; MAX_TRACKED],
}

impl DynDepthEstimator {
    /// Starts from `prior_depths` (1 to [`MAX_TRACKED`], finite, `> 0`) with the forgetting factor
    /// `forgetting ∈ (0, 1]`.
    pub fn new(prior_depths: &[f64], forgetting: f64) -> Result<Self> {
        let points = prior_depths.len();
        check_size("depth estimator points", points, MAX_TRACKED)?;
        let prior: [f64; MAX_TRACKED] = core::array::from_fn(|i| prior_depths.get(i).copied().unwrap_or(1.0));
        let inner = DepthEstimator::new(&prior)?.with_forgetting(forgetting)?;
        Ok(Self { points, inner, depths: inner.depths() })
    }

    /// The estimator of `config` in `state`, both checked as vs-core does (and the padded priors 1).
    pub fn from_parts(config: DynDepthEstimatorConfig, state: DepthEstimatorState<MAX_TRACKED>) -> Result<Self> {
        let points = config.points;
        check_size("depth estimator points", points, MAX_TRACKED)?;
        if let Some(&value) = config.estimator.prior.as_slice()[points..].iter().find(|z| **z != 1.0) {
            return Err(Error::OutOfRange { input: "prior depth Z past the points", why: "must be 1", value });
        }
        let inner = DepthEstimator::from_parts(config.estimator, state)?;
        Ok(Self { points, inner, depths: inner.depths() })
    }

    /// The configuration.
    pub fn config(&self) -> DynDepthEstimatorConfig {
        DynDepthEstimatorConfig { points: self.points, estimator: *self.inner.config() }
    }

    /// The state (of all [`MAX_TRACKED`] points; the idle ones do not affect the others).
    pub fn state(&self) -> &DepthEstimatorState<MAX_TRACKED> {
        self.inner.state()
    }

    /// Reads `points` normalized image points named `input`, padded with the origin.
    fn read(&self, input: &'static str, p: &[[f64; 2]]) -> Result<[Vec2; MAX_TRACKED]> {
        check_len(input, p, self.points)?;
        Ok(core::array::from_fn(|i| p.get(i).map_or_else(Vec2::zeros, |q| Vec2::new(q[0], q[1]))))
    }

    /// One update from the normalized image points `previous` and `current` (`points` each), `dt` apart, and
    /// the camera twist `v` (6) applied between them; returns the depths at `current`.
    pub fn update(&mut self, previous: &[[f64; 2]], current: &[[f64; 2]], v: &[f64], dt: f64) -> Result<&[f64]> {
        let (a, b) = (self.read("previous", previous)?, self.read("current", current)?);
        check_len("v", v, 6)?;
        self.depths = self.inner.update(&a, &b, &Vec6::from_column_slice(v), dt)?;
        Ok(self.depths())
    }

    /// The depth estimates `Z = 1/ρ`.
    pub fn depths(&self) -> &[f64] {
        &self.depths[..self.points]
    }

    /// The information behind each estimate (0: the prior alone).
    pub fn information(&self) -> &[f64] {
        &self.inner.information()[..self.points]
    }

    /// The prior depths.
    pub fn prior_depths(&self) -> &[f64] {
        &self.inner.config().prior.as_slice()[..self.points]
    }

    /// The forgetting factor.
    pub fn forgetting(&self) -> f64 {
        self.inner.config().forgetting
    }

    /// The number of points.
    pub fn points(&self) -> usize {
        self.points
    }

    /// The points `current` (`points`) with their estimated depths, as point features.
    pub fn point_features(&self, current: &[[f64; 2]]) -> Result<Vec<Point>> {
        let c = self.read("current", current)?;
        Ok(self.inner.points(&c)?[..self.points].to_vec())
    }

    /// Back to the priors.
    pub fn reset(&mut self) {
        self.inner.reset();
        self.depths = self.inner.depths();
    }
}
