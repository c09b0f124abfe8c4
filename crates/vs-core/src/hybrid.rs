//! Hybrid tasks by the task-function approach: a primary visual task that leaves degrees of freedom free
//! (a virtual link, [`crate::virtual_link`]) and a secondary task carried out in what it leaves free.
//!
//! * The task function is `e = W⁺ e₁ + (I − W⁺W) e₂` [6.92]: `W` is `L̂_s` when it has full rank `m = k`
//!   (then `e₁ = s − s*`), else the `m × n` basis of its row space given by the SVD (then
//!   `e₁ = W L̂_s⁺ (s − s*)`); either way `W⁺ e₁ = L̂_s⁺ (s − s*)` and `W⁺W` is the orthogonal projector on
//!   the row space of `L̂_s`, so `I − W⁺W` projects on `Ker L̂_s`. The rank uses the solver's rule
//!   (ViSP's: `σ ≤ 1e-6 σ_max` dropped), through [`crate::solve::svd_of`].
//! * The law is `v = −λ e − ∂ê/∂t` [6.97] with `∂ê/∂t = W⁺ ∂ê₁/∂t + (I − W⁺W) ∂e₂/∂t` [6.100]:
//!   `v = −λ L̂⁺(s − s*) − L̂⁺ ∂ê₁/∂t − λ P e₂ − P ∂e₂/∂t`.
//! * `P` is the classic projector `I − W⁺W`, or the large projection operator of Marey & Chaumette 2010,
//!   `P = λ̄(‖e‖) P_‖e‖ + (1 − λ̄(‖e‖)) (I − W⁺W)`, `P_‖e‖ = I − Jᵀe eᵀJ / (eᵀJJᵀe)` (it only keeps the
//!   secondary task from changing `‖s − s*‖`, so it leaves `n − 1` directions free even when the primary
//!   task constrains all of them), `λ̄` ViSP's sigmoid switch between `‖e‖ = e0` and `e1` (0.1, 0.7).
//! * Secondary tasks ([`Secondary`]): a velocity along the free degrees of freedom (the chapter's sphere
//!   example), the gradient of a cost `e₂ = β ∂h/∂q`, or any `(e₂, ∂e₂/∂t)`; and joint-limit avoidance in
//!   joint space ([`JointLimits`]): the gradient of the cost of [MAR 96], or the Marey–Chaumette 2010
//!   scheme ViSP implements, which here stays active inside its critical zone.
//!
//! The task is generic over the number `N` of controlled velocities: `N = 6` for the camera twist (the
//! task Jacobian is `L̂_s`), any `N` in joint space (`J = L̂_s M` of a [`Configuration`]).
//!
//! **Differences from ViSP.** ViSP's `secondaryTask(de2dt)` returns `+P de2dt`: its `de2dt` is minus the
//! chapter's `∂e₂/∂t`; here [`Secondary::Task`] follows the chapter ([6.97]) and [`Secondary::Velocity`]
//! takes the velocity itself. ViSP throws when no degree of freedom is free; here the projector is then
//! zero and the secondary task has no effect ([`HybridTask::free_dofs`] says so). ViSP's large projector
//! divides by `eᵀJJᵀe` even when `λ̄ = 0` (NaN at `e = 0`); here `P_‖e‖` is only formed when `λ̄ > 0` and
//! `eᵀJJᵀe > 0`. For joint limits see [`JointLimits::velocity`].
//!
//! ```
//! use vs_core::{features::{ellipse::Ellipse, Select}, gain::Gain, hybrid::{HybridTask, Secondary}};
//! use vs_core::{math::{Vec3, Vec6}, stack::Stack};
//! // Keep a sphere centred in the image at a given size and move sideways: the projector turns the
//! // sideways motion into a rotation about the sphere.
//! let (current, desired) = (Ellipse::from_sphere(&Vec3::new(0.0, 0.0, 1.0), 0.1)?, Ellipse::from_sphere(&Vec3::new(0.0, 0.0, 1.0), 0.1)?);
//! let mut stack = Stack::<5>::new();
//! stack.push(&current, &desired, Select::ALL)?;
//! let mut task = HybridTask::<5, 6>::new(Gain::constant(0.5)?)?;
//! let v = task.step(&stack, &Secondary::Velocity(Vec6::new(0.1, 0.0, 0.0, 0.0, 0.0, 0.0)))?;
//! assert_eq!(task.rank(), 3);
//! assert!((stack.interaction() * v).norm() < 1e-12); // the image does not move
//! assert!(v[4] < 0.0); // a rotation about −y turns the camera round the sphere
//! # Ok::<(), vs_core::Error>(())
//! ```

use crate::error::{Error, Result, check_finite, check_tolerance};
use crate::gain::{Gain, GainConfig};
use crate::robot::Configuration;
use crate::solve::{VISP_RANK_TOLERANCE, svd_of};
use crate::stack::Stack;
use nalgebra::{SMatrix, SVector};

/// ViSP's `e0` of the large projection operator's switch (`vpServo::computeProjectionOperators`).
pub const VISP_LARGE_E0: f64 = 0.1;
/// ViSP's `e1` of the large projection operator's switch.
pub const VISP_LARGE_E1: f64 = 0.7;
/// ViSP's default `ρ` of joint-limit avoidance (activation threshold as a fraction of the joint range).
pub const VISP_RHO: f64 = 0.1;
/// ViSP's default `ρ1` of joint-limit avoidance (width of the activation zone as a fraction of `ρ Δq`).
pub const VISP_RHO1: f64 = 0.3;
/// ViSP's default `λ_tune` of joint-limit avoidance.
pub const VISP_LAMBDA_TUNE: f64 = 0.7;
/// Default gain (s⁻¹) of the return term that keeps joint-limit avoidance active inside the critical zone.
pub const DEFAULT_RETURN_GAIN: f64 = 1.0;

/// `(P g)_i` under which joint `i` counts as blocked by the primary task (it cannot move without
/// disturbing it).
const BLOCKED_JOINT: f64 = 1e-9;

/// The projection operator that carries the secondary task.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Projector {
    /// The classic projector `I − W⁺W` on `Ker L̂` (ViSP's `getI_WpW`): the primary task is not disturbed.
    Classic,
    /// The large projection operator `λ̄(‖e‖) P_‖e‖ + (1 − λ̄(‖e‖)) (I − W⁺W)` (Marey & Chaumette 2010, eq. 24;
    /// ViSP's `getLargeP`): only `‖s − s*‖` is protected while `‖e‖ ≥ e1`, the classic projector below `e0`.
    Large {
        /// `‖s − s*‖` at and below which `λ̄ = 0` (the classic projector).
        e0: f64,
        /// `‖s − s*‖` above which `λ̄ = 1` (`P_‖e‖` alone).
        e1: f64,
    },
}

impl Projector {
    /// ViSP's large projection operator (`e0 = 0.1`, `e1 = 0.7`).
    pub const VISP_LARGE: Projector = Projector::Large { e0: VISP_LARGE_E0, e1: VISP_LARGE_E1 };
    /// The accepted names, in the order of [`Projector::name`].
    pub const NAMES: &'static str = "\"classic\", \"large\"";

    /// `"classic"` or `"large"`.
    pub fn name(&self) -> &'static str {
        match self {
            Projector::Classic => "classic",
            Projector::Large { .. } => "large",
        }
    }
}

impl core::str::FromStr for Projector {
    type Err = Error;
    /// `"classic"`, or `"large"` with ViSP's switch ([`Projector::VISP_LARGE`]).
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "classic" => Ok(Projector::Classic),
            "large" => Ok(Projector::VISP_LARGE),
            _ => Err(Error::UnknownName { input: "projector", accepted: Self::NAMES }),
        }
    }
}

/// What a [`HybridTask`] is built from (the same for every `K` and `N`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HybridConfig {
    /// The gain.
    pub gain: GainConfig,
    /// The relative rank tolerance.
    pub rank_tolerance: f64,
    /// The projector.
    pub projector: Projector,
}

/// The outputs of a [`HybridTask`]'s last primary step, which its secondary task and joint-limit avoidance
/// use (a step depends on nothing earlier: this is all the task carries between steps).
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HybridState<const N: usize> {
    /// Whether a primary step was made.
    pub ready: bool,
    /// Feature rows of the last step.
    pub rows: usize,
    /// Rank of the task Jacobian.
    pub rank: usize,
    /// Its singular values (decreasing).
    pub singular_values: SVector<f64, N>,
    /// The gain `λ` used.
    pub lambda: f64,
    /// `‖s − s*‖`.
    pub error_norm: f64,
    /// The large projector's switch `λ̄`.
    pub switch: f64,
    /// `W⁺ e₁`.
    pub w_pinv_e1: SVector<f64, N>,
    /// `W⁺ ∂ê₁/∂t`.
    pub w_pinv_de1: SVector<f64, N>,
    /// `I − W⁺W`.
    pub classic: SMatrix<f64, N, N>,
    /// The projector used.
    pub projector: SMatrix<f64, N, N>,
    /// `v₁`.
    pub primary: SVector<f64, N>,
    /// The task function `e`.
    pub task: SVector<f64, N>,
    /// `∂ê/∂t`.
    pub task_rate: SVector<f64, N>,
}

/// ViSP's switch `λ̄(‖e‖)` of the large projection operator: 0 below `e0`, 1 above `e1`, and
/// `1 / (1 + exp(−12 (‖e‖ − e0)/(e1 − e0) + 6))` between.
///
/// Errors: `e0`, `e1` outside `0 ≤ e0 < e1 < ∞` (as [`HybridTask::with_projector`] checks them: `e0 = e1`
/// gave `0/0` at `‖e‖ = e0`), a norm that is NaN or negative.
#[inline]
pub fn large_projection_switch(norm_e: f64, e0: f64, e1: f64) -> Result<f64> {
    check_large_switch(e0, e1)?;
    if !(norm_e >= 0.0) {
        return Err(Error::OutOfRange {
            input: "‖e‖ of the large projector's switch",
            why: "must be ≥ 0",
            value: norm_e,
        });
    }
    Ok(if norm_e > e1 {
        1.0
    } else if norm_e >= e0 {
        1.0 / (1.0 + libm::exp(-12.0 * ((norm_e - e0) / (e1 - e0)) + 6.0))
    } else {
        0.0
    })
}

/// The large projector's switch thresholds: `0 ≤ e0 < e1`, both finite (`e1 − e0` finite and > 0 follows).
fn check_large_switch(e0: f64, e1: f64) -> Result<()> {
    if !(e0.is_finite() && e0 >= 0.0) {
        return Err(Error::OutOfRange { input: "large projector e0", why: "must be finite and ≥ 0", value: e0 });
    }
    if !(e1.is_finite() && e1 > e0) {
        return Err(Error::OutOfRange { input: "large projector e1", why: "must be finite and > e0", value: e1 });
    }
    Ok(())
}

/// The projector `P_‖e‖ = I − Jᵀe eᵀJ / (eᵀJJᵀe)` of Marey & Chaumette 2010 (eq. 21): a motion `q̇` with
/// `P_‖e‖ q̇ = q̇` leaves `‖e‖` unchanged (`d‖e‖²/dt = 2 eᵀJ q̇ = 0`). `None` when `Jᵀe = 0`.
pub fn norm_projector<const K: usize, const N: usize>(
    e: &SVector<f64, K>,
    j: &SMatrix<f64, K, N>,
) -> Option<SMatrix<f64, N, N>> {
    let a: SVector<f64, N> = j.tr_mul(e);
    let aa = a.norm_squared();
    if !(aa > 0.0) || !aa.is_finite() {
        return None;
    }
    let mut p = SMatrix::<f64, N, N>::identity();
    p -= a * (a.transpose() / aa);
    Some(p)
}

/// A secondary task, carried out through the projector `P` of the last primary step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Secondary<const N: usize> {
    /// None: `v = v₁`.
    None,
    /// Move with this velocity along the free degrees of freedom: `e₂ = 0`, `∂e₂/∂t = −v₂`, so the law adds
    /// `P v₂` (the chapter's sphere example; ViSP's `secondaryTask(de2dt)` with `de2dt = v₂`).
    Velocity(SVector<f64, N>),
    /// The gradient of a cost `h`: `e₂ = β ∂h/∂q`, so the law adds `−λ P β ∂h/∂q` (a descent on `h` in
    /// what the primary task leaves free; `β ≥ 0`).
    Gradient {
        /// `∂h/∂q` (one entry per controlled velocity).
        gradient: SVector<f64, N>,
        /// `β ≥ 0`.
        weight: f64,
    },
    /// Any `e₂` with its time derivative: the law adds `−λ P e₂ − P ∂e₂/∂t` [6.97], [6.100].
    Task {
        /// `e₂`.
        e2: SVector<f64, N>,
        /// `∂e₂/∂t`.
        de2_dt: SVector<f64, N>,
    },
}

/// A hybrid task `e = W⁺e₁ + (I − W⁺W) e₂` with the law `v = −λ e − ∂ê/∂t`, for `K` feature rows and `N`
/// controlled velocities. See the [module documentation](self).
#[derive(Debug, Clone)]
pub struct HybridTask<const K: usize, const N: usize> {
    gain: Gain,
    tolerance: f64,
    kind: Projector,
    ready: bool,
    rows: usize,
    rank: usize,
    singular_values: [f64; N],
    lambda: f64,
    error_norm: f64,
    switch: f64,
    /// `W⁺ e₁ = J⁺ (s − s*)`.
    w_pinv_e1: SVector<f64, N>,
    /// `W⁺ ∂ê₁/∂t`.
    w_pinv_de1: SVector<f64, N>,
    /// `I − W⁺W`.
    classic: SMatrix<f64, N, N>,
    /// The projector used (`classic` or the large one).
    projector: SMatrix<f64, N, N>,
    /// `v₁ = −λ W⁺e₁ − W⁺∂ê₁/∂t`.
    primary: SVector<f64, N>,
    /// `e` and `∂ê/∂t` of the last step, secondary task included.
    task: SVector<f64, N>,
    task_rate: SVector<f64, N>,
}

impl<const K: usize, const N: usize> HybridTask<K, N> {
    /// A hybrid task with gain `gain` (evaluated as the gain says: ViSP's `‖W⁺e₁‖∞` by default), ViSP's rank
    /// tolerance and the classic projector. `N ≥ 1`.
    pub fn new(gain: Gain) -> Result<Self> {
        if N == 0 {
            return Err(Error::SizeMismatch {
                input: "HybridTask controlled velocities N (≥ 1)", expected: 1, got: 0
            });
        }
        Ok(Self {
            gain,
            tolerance: VISP_RANK_TOLERANCE,
            kind: Projector::Classic,
            ready: false,
            rows: 0,
            rank: 0,
            singular_values: [0.0; N],
            lambda: 0.0,
            error_norm: 0.0,
            switch: 0.0,
            w_pinv_e1: SVector::zeros(),
            w_pinv_de1: SVector::zeros(),
            classic: SMatrix::identity(),
            projector: SMatrix::identity(),
            primary: SVector::zeros(),
            task: SVector::zeros(),
            task_rate: SVector::zeros(),
        })
    }

    /// Sets the relative rank tolerance (`0 ≤ tol < 1`): singular values `σ ≤ tol σ_max` are dropped.
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self> {
        check_tolerance("hybrid task rank tolerance", tolerance)?;
        self.tolerance = tolerance;
        Ok(self)
    }

    /// Chooses the projector (the large one needs `0 ≤ e0 < e1`, finite).
    pub fn with_projector(mut self, projector: Projector) -> Result<Self> {
        if let Projector::Large { e0, e1 } = projector {
            check_large_switch(e0, e1)?;
        }
        self.kind = projector;
        Ok(self)
    }

    /// Changes the gain (from the next step).
    pub fn set_gain(&mut self, gain: Gain) {
        self.gain = gain;
    }

    /// The task of a configuration, checked as [`HybridTask::new`] and the `with_*` builders check it.
    pub fn from_config(config: &HybridConfig) -> Result<Self> {
        Self::new(Gain::from_config(&config.gain)?)?
            .with_tolerance(config.rank_tolerance)?
            .with_projector(config.projector)
    }

    /// The configuration.
    pub fn config(&self) -> HybridConfig {
        HybridConfig { gain: *self.gain.config(), rank_tolerance: self.tolerance, projector: self.kind }
    }

    /// The outputs of the last step (see [`HybridState`]).
    pub fn state(&self) -> HybridState<N> {
        HybridState {
            ready: self.ready,
            rows: self.rows,
            rank: self.rank,
            singular_values: SVector::from_column_slice(&self.singular_values),
            lambda: self.lambda,
            error_norm: self.error_norm,
            switch: self.switch,
            w_pinv_e1: self.w_pinv_e1,
            w_pinv_de1: self.w_pinv_de1,
            classic: self.classic,
            projector: self.projector,
            primary: self.primary,
            task: self.task,
            task_rate: self.task_rate,
        }
    }

    /// A task restored from `(config, state)`, as the one they were taken from. Checks the configuration as
    /// [`HybridTask::from_config`] and the state's fields (finite, `rows ≤ K`, `rank ≤ min(rows, N)`,
    /// `λ ≥ 0`, `λ̄ ∈ [0, 1]`), naming the field that is wrong.
    pub fn from_parts(config: &HybridConfig, state: &HybridState<N>) -> Result<Self> {
        let mut t = Self::from_config(config)?;
        if state.rows > K {
            return Err(Error::CapacityExceeded { input: "HybridState.rows", needed: state.rows, capacity: K });
        }
        if state.rank > state.rows.min(N) {
            return Err(Error::SizeMismatch {
                input: "HybridState.rank (≤ min(rows, N))",
                expected: state.rows.min(N),
                got: state.rank,
            });
        }
        if state.ready && state.rows == 0 {
            return Err(Error::EmptyStack);
        }
        check_finite("HybridState.singular_values", state.singular_values.as_slice())?;
        check_finite("HybridState.w_pinv_e1", state.w_pinv_e1.as_slice())?;
        check_finite("HybridState.w_pinv_de1", state.w_pinv_de1.as_slice())?;
        check_finite("HybridState.classic", state.classic.as_slice())?;
        check_finite("HybridState.projector", state.projector.as_slice())?;
        check_finite("HybridState.primary", state.primary.as_slice())?;
        check_finite("HybridState.task", state.task.as_slice())?;
        check_finite("HybridState.task_rate", state.task_rate.as_slice())?;
        check_finite("HybridState.error_norm", &[state.error_norm])?;
        if !(state.lambda.is_finite() && state.lambda >= 0.0) {
            return Err(Error::OutOfRange {
                input: "HybridState.lambda",
                why: "must be finite and ≥ 0",
                value: state.lambda,
            });
        }
        if !(0.0..=1.0).contains(&state.switch) {
            return Err(Error::OutOfRange {
                input: "HybridState.switch",
                why: "must be in [0, 1]",
                value: state.switch,
            });
        }
        t.ready = state.ready;
        t.rows = state.rows;
        t.rank = state.rank;
        t.singular_values.copy_from_slice(state.singular_values.as_slice());
        t.lambda = state.lambda;
        t.error_norm = state.error_norm;
        t.switch = state.switch;
        t.w_pinv_e1 = state.w_pinv_e1;
        t.w_pinv_de1 = state.w_pinv_de1;
        t.classic = state.classic;
        t.projector = state.projector;
        t.primary = state.primary;
        t.task = state.task;
        t.task_rate = state.task_rate;
        Ok(t)
    }

    /// The primary task alone, from the feature error `s − s*` (its first `rows` entries), the task Jacobian
    /// `J` (`K × N`, its first `rows` rows; `J = L̂_s` for the camera twist) and optionally the feed-forward
    /// `∂ê₁/∂t` in feature space: returns `v₁ = −λ J⁺(s − s*) − J⁺ ∂ê₁/∂t` and prepares the projectors.
    /// Rows past `rows` are ignored.
    pub fn primary(
        &mut self,
        error: &SVector<f64, K>,
        rows: usize,
        jacobian: &SMatrix<f64, K, N>,
        de1_dt: Option<&SVector<f64, K>>,
    ) -> Result<SVector<f64, N>> {
        if rows == 0 {
            return Err(Error::EmptyStack);
        }
        if rows > K {
            return Err(Error::CapacityExceeded { input: "hybrid task rows", needed: rows, capacity: K });
        }
        let mut e = *error;
        let mut j = *jacobian;
        let mut d = de1_dt.copied().unwrap_or_else(SVector::zeros);
        if rows < K {
            for i in rows..K {
                e[i] = 0.0;
                d[i] = 0.0;
                j.row_mut(i).fill(0.0);
            }
        }
        check_finite("feature error s − s*", e.as_slice())?;
        check_finite("task Jacobian J", j.as_slice())?;
        check_finite("feed-forward ∂e₁/∂t", d.as_slice())?;
        let s = svd_of(&j);
        let rank = s.rank(self.tolerance);
        let w_pinv_e1 = s.solve(&e, self.tolerance);
        let w_pinv_de1 = if de1_dt.is_some() { s.solve(&d, self.tolerance) } else { SVector::zeros() };
        // I − W⁺W, W⁺W = Σ_{i < rank} v_i v_iᵀ.
        let mut classic = SMatrix::<f64, N, N>::identity();
        for i in 0..rank {
            let vi = s.v().column(i);
            classic -= vi * vi.transpose();
        }
        let error_norm = e.norm();
        let (projector, switch) = match self.kind {
            Projector::Classic => (classic, 0.0),
            Projector::Large { e0, e1 } => {
                let sig = large_projection_switch(error_norm, e0, e1)?;
                match norm_projector(&e, &j) {
                    Some(pn) if sig > 0.0 => (pn * sig + classic * (1.0 - sig), sig),
                    _ => (classic, 0.0),
                }
            }
        };
        let lambda = self.gain.evaluate(&w_pinv_e1, error_norm)?;
        let primary = -lambda * w_pinv_e1 - w_pinv_de1;
        check_finite("primary velocity", primary.as_slice())?;

        self.ready = true;
        self.rows = rows;
        self.rank = rank;
        self.singular_values = s.singular_values();
        self.lambda = lambda;
        self.error_norm = error_norm;
        self.switch = switch;
        self.w_pinv_e1 = w_pinv_e1;
        self.w_pinv_de1 = w_pinv_de1;
        self.classic = classic;
        self.projector = projector;
        self.primary = primary;
        self.task = w_pinv_e1;
        self.task_rate = w_pinv_de1;
        Ok(primary)
    }

    /// The contribution of a secondary task through the projector of the last primary step:
    /// `−λ P e₂ − P ∂e₂/∂t` (see [`Secondary`]). Errors before the first primary step.
    pub fn secondary(&self, task: &Secondary<N>) -> Result<SVector<f64, N>> {
        let (e2, de2) = self.secondary_terms(task)?;
        Ok(-(self.projector * (e2 * self.lambda + de2)))
    }

    fn secondary_terms(&self, task: &Secondary<N>) -> Result<(SVector<f64, N>, SVector<f64, N>)> {
        if !self.ready {
            return Err(Error::NotSet {
                input: "hybrid task projector",
                why: "step the task first: the secondary task goes through the projector of the last step",
            });
        }
        Ok(match task {
            Secondary::None => (SVector::zeros(), SVector::zeros()),
            Secondary::Velocity(v) => {
                check_finite("secondary velocity", v.as_slice())?;
                (SVector::zeros(), -v)
            }
            Secondary::Gradient { gradient, weight } => {
                check_finite("secondary cost gradient", gradient.as_slice())?;
                if !(weight.is_finite() && *weight >= 0.0) {
                    return Err(Error::OutOfRange {
                        input: "secondary cost weight β",
                        why: "must be finite and ≥ 0",
                        value: *weight,
                    });
                }
                (gradient * *weight, SVector::zeros())
            }
            Secondary::Task { e2, de2_dt } => {
                check_finite("secondary task e₂", e2.as_slice())?;
                check_finite("secondary task ∂e₂/∂t", de2_dt.as_slice())?;
                (*e2, *de2_dt)
            }
        })
    }

    /// One iteration from an explicit task Jacobian: `v = v₁ − λ P e₂ − P ∂e₂/∂t` [6.97].
    pub fn step_jacobian(
        &mut self,
        error: &SVector<f64, K>,
        rows: usize,
        jacobian: &SMatrix<f64, K, N>,
        de1_dt: Option<&SVector<f64, K>>,
        secondary: &Secondary<N>,
    ) -> Result<SVector<f64, N>> {
        let v1 = self.primary(error, rows, jacobian, de1_dt)?;
        let (e2, de2) = self.secondary_terms(secondary)?;
        let pe2 = self.projector * e2;
        let pde2 = self.projector * de2;
        self.task = self.w_pinv_e1 + pe2;
        self.task_rate = self.w_pinv_de1 + pde2;
        let v = v1 - pe2 * self.lambda - pde2;
        check_finite("hybrid task velocity", v.as_slice())?;
        Ok(v)
    }

    /// One iteration in joint space: `J = L̂_s M` with the current `L̂_s` of `stack` and `M` of the
    /// configuration (`q̇ = −λ J⁺(s − s*) + secondary`).
    pub fn step_joint(
        &mut self,
        stack: &Stack<K>,
        configuration: &Configuration<N>,
        secondary: &Secondary<N>,
    ) -> Result<SVector<f64, N>> {
        let m = configuration.velocity_map()?;
        let j: SMatrix<f64, K, N> = stack.interaction_full() * m;
        self.step_jacobian(&stack.error_full(), stack.len(), &j, None, secondary)
    }

    /// The joint velocity of joint-limit avoidance for the current joint positions `q`, with this task's
    /// projector and primary velocity ([`JointLimits::velocity`]); add it to the step's output.
    pub fn joint_limit_avoidance(
        &self,
        limits: &JointLimits<N>,
        q: &SVector<f64, N>,
    ) -> Result<(SVector<f64, N>, JointLimitStatus<N>)> {
        if !self.ready {
            return Err(Error::NotSet {
                input: "hybrid task projector",
                why: "step the task first: joint-limit avoidance uses the projector of the last step",
            });
        }
        limits.velocity(q, &self.primary, &self.projector)
    }

    /// Rank of the task Jacobian (`m`, the number of rows of `W`).
    #[inline]
    pub fn rank(&self) -> usize {
        self.rank
    }
    /// `N − rank`: the degrees of freedom the primary task leaves free (the class of its virtual link).
    #[inline]
    pub fn free_dofs(&self) -> usize {
        N - self.rank
    }
    /// Whether `W = L̂_s` (full rank `m = k`) rather than a basis of its row space.
    #[inline]
    pub fn w_is_interaction(&self) -> bool {
        self.ready && self.rank == self.rows
    }
    /// The singular values of the task Jacobian at the last step (decreasing).
    #[inline]
    pub fn singular_values(&self) -> &[f64; N] {
        &self.singular_values
    }
    /// The gain `λ` of the last step.
    #[inline]
    pub fn lambda(&self) -> f64 {
        self.lambda
    }
    /// `‖s − s*‖` at the last step.
    #[inline]
    pub fn error_norm(&self) -> f64 {
        self.error_norm
    }
    /// The switch `λ̄(‖e‖)` of the large projector at the last step (0 with the classic one).
    #[inline]
    pub fn switch(&self) -> f64 {
        self.switch
    }
    /// `W⁺ e₁ = L̂⁺ (s − s*)`.
    #[inline]
    pub fn w_pinv_e1(&self) -> &SVector<f64, N> {
        &self.w_pinv_e1
    }
    /// `W⁺W`, the projector on the row space of the task Jacobian.
    pub fn w_pinv_w(&self) -> SMatrix<f64, N, N> {
        SMatrix::<f64, N, N>::identity() - self.classic
    }
    /// `I − W⁺W` (ViSP's `getI_WpW`).
    #[inline]
    pub fn classic_projector(&self) -> &SMatrix<f64, N, N> {
        &self.classic
    }
    /// The projector the secondary task goes through (classic or large; ViSP's `getLargeP`).
    #[inline]
    pub fn projector(&self) -> &SMatrix<f64, N, N> {
        &self.projector
    }
    /// `v₁ = −λ W⁺e₁ − W⁺∂ê₁/∂t` of the last step.
    #[inline]
    pub fn primary_velocity(&self) -> &SVector<f64, N> {
        &self.primary
    }
    /// The task function `e = W⁺e₁ + P e₂` of the last step [6.92].
    #[inline]
    pub fn task_error(&self) -> &SVector<f64, N> {
        &self.task
    }
    /// `∂ê/∂t = W⁺ ∂ê₁/∂t + P ∂e₂/∂t` of the last step [6.100].
    #[inline]
    pub fn task_rate(&self) -> &SVector<f64, N> {
        &self.task_rate
    }
}

impl<const K: usize> HybridTask<K, 6> {
    /// One iteration controlling the camera twist, with `J = L̂_s` the current interaction matrix of the
    /// stack: `v = −λ L̂⁺(s − s*) − λ P e₂ − P ∂e₂/∂t` [6.97].
    pub fn step(&mut self, stack: &Stack<K>, secondary: &Secondary<6>) -> Result<SVector<f64, 6>> {
        self.step_jacobian(&stack.error_full(), stack.len(), &stack.interaction_full(), None, secondary)
    }

    /// [`HybridTask::step`] with the feed-forward `∂ê₁/∂t` of the primary task in feature space (e.g. from
    /// [`crate::tracking`]) [6.100].
    pub fn step_with_feedforward(
        &mut self,
        stack: &Stack<K>,
        de1_dt: &SVector<f64, K>,
        secondary: &Secondary<6>,
    ) -> Result<SVector<f64, 6>> {
        self.step_jacobian(&stack.error_full(), stack.len(), &stack.interaction_full(), Some(de1_dt), secondary)
    }
}

/// Where a joint is relative to its limits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum JointZone {
    /// In `[q_l0_min, q_l0_max]`: avoidance off.
    #[default]
    Safe,
    /// Between `q_l0` and `q_l1`: avoidance switched on gradually (ViSP's sigmoid).
    Activation,
    /// Beyond `q_l1` (up to and past the limit): avoidance fully on.
    Critical,
}

impl JointZone {
    /// `"safe"`, `"activation"` or `"critical"`.
    pub fn name(&self) -> &'static str {
        match self {
            JointZone::Safe => "safe",
            JointZone::Activation => "activation",
            JointZone::Critical => "critical",
        }
    }
}

/// What joint-limit avoidance did at one call.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimitStatus<const N: usize> {
    /// The zone of each joint.
    pub zones: [JointZone; N],
    /// Joints outside the safe zone that the projector cannot move (`(P g_i)_i ≈ 0`: the primary task
    /// constrains them): no avoidance is possible for them.
    pub blocked: [bool; N],
}

impl<const N: usize> JointLimitStatus<N> {
    /// Number of joints outside the safe zone.
    pub fn active(&self) -> usize {
        self.zones.iter().filter(|z| **z != JointZone::Safe).count()
    }
    /// Number of joints in the critical zone.
    pub fn critical(&self) -> usize {
        self.zones.iter().filter(|z| **z == JointZone::Critical).count()
    }
}

/// What [`JointLimits`] are built from (they have no state: this is all there is to store).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct JointLimitsConfig<const N: usize> {
    /// Lower limits.
    pub q_min: SVector<f64, N>,
    /// Upper limits.
    pub q_max: SVector<f64, N>,
    /// `ρ`.
    pub rho: f64,
    /// `ρ1`.
    pub rho1: f64,
    /// `λ_tune`.
    pub lambda_tune: f64,
    /// The return gain.
    pub return_gain: f64,
}

/// Joint limits `q_min < q_max` of `N` joints and the parameters of their avoidance.
///
/// Thresholds (Marey & Chaumette 2010, ViSP's `secondaryTaskJointLimitAvoidance`): with `Δq = q_max − q_min`,
/// `q_l0 = [q_min + ρ Δq, q_max − ρ Δq]` bounds the safe zone and `q_l1 = q_l0 ∓ ρ ρ1 Δq` the activation
/// zone; beyond `q_l1` is the critical zone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits<const N: usize> {
    q_min: SVector<f64, N>,
    q_max: SVector<f64, N>,
    rho: f64,
    rho1: f64,
    lambda_tune: f64,
    return_gain: f64,
}

impl<const N: usize> JointLimits<N> {
    /// Limits with ViSP's parameters `ρ = 0.1`, `ρ1 = 0.3`, `λ_tune = 0.7` and the return gain
    /// [`DEFAULT_RETURN_GAIN`]. Every `q_min_i < q_max_i`, finite, with a finite range `q_max_i − q_min_i`
    /// (the thresholds are fractions of it).
    pub fn new(q_min: &SVector<f64, N>, q_max: &SVector<f64, N>) -> Result<Self> {
        check_finite("joint lower limits q_min", q_min.as_slice())?;
        check_finite("joint upper limits q_max", q_max.as_slice())?;
        for i in 0..N {
            let range = q_max[i] - q_min[i];
            if !(range > 0.0) {
                return Err(Error::OutOfRange {
                    input: "joint range q_max − q_min",
                    why: "must be > 0 for every joint",
                    value: range,
                });
            }
            if !range.is_finite() {
                return Err(Error::OutOfRange {
                    input: "joint range q_max − q_min",
                    why: "must be finite for every joint (the limits are too far apart to subtract)",
                    value: range,
                });
            }
        }
        Ok(Self {
            q_min: *q_min,
            q_max: *q_max,
            rho: VISP_RHO,
            rho1: VISP_RHO1,
            lambda_tune: VISP_LAMBDA_TUNE,
            return_gain: DEFAULT_RETURN_GAIN,
        })
    }

    /// The limits of a configuration, checked as [`JointLimits::new`] and the `with_*` builders check them.
    pub fn from_config(config: &JointLimitsConfig<N>) -> Result<Self> {
        Self::new(&config.q_min, &config.q_max)?
            .with_thresholds(config.rho, config.rho1)?
            .with_lambda_tune(config.lambda_tune)?
            .with_return_gain(config.return_gain)
    }

    /// The configuration.
    pub fn config(&self) -> JointLimitsConfig<N> {
        JointLimitsConfig {
            q_min: self.q_min,
            q_max: self.q_max,
            rho: self.rho,
            rho1: self.rho1,
            lambda_tune: self.lambda_tune,
            return_gain: self.return_gain,
        }
    }

    /// Sets `ρ ∈ (0, ½)` (so that the safe zone `[q_min + ρΔq, q_max − ρΔq]` is not empty) and
    /// `ρ1 ∈ (0, 1]` (so that the activation zone ends at the limit at the latest).
    pub fn with_thresholds(mut self, rho: f64, rho1: f64) -> Result<Self> {
        if !(rho > 0.0 && rho < 0.5) {
            return Err(Error::OutOfRange { input: "joint-limit ρ (rho)", why: "must be in (0, 0.5)", value: rho });
        }
        if !(rho1 > 0.0 && rho1 <= 1.0) {
            return Err(Error::OutOfRange { input: "joint-limit ρ1 (rho1)", why: "must be in (0, 1]", value: rho1 });
        }
        self.rho = rho;
        self.rho1 = rho1;
        Ok(self)
    }

    /// Sets `λ_tune ∈ [0, 1]`.
    pub fn with_lambda_tune(mut self, lambda_tune: f64) -> Result<Self> {
        if !(0.0..=1.0).contains(&lambda_tune) {
            return Err(Error::OutOfRange {
                input: "joint-limit λ_tune (lambda_tune)",
                why: "must be in [0, 1]",
                value: lambda_tune,
            });
        }
        self.lambda_tune = lambda_tune;
        Ok(self)
    }

    /// Sets the return gain `k ≥ 0` (s⁻¹) of [`JointLimits::velocity`] (`0`: ViSP's behaviour).
    pub fn with_return_gain(mut self, gain: f64) -> Result<Self> {
        if !(gain.is_finite() && gain >= 0.0) {
            return Err(Error::OutOfRange {
                input: "joint-limit return gain (return_gain)",
                why: "must be finite and ≥ 0",
                value: gain,
            });
        }
        self.return_gain = gain;
        Ok(self)
    }

    /// The thresholds of joint `i`: `(q_l1_min, q_l0_min, q_l0_max, q_l1_max)` (`None` for `i ≥ N`).
    pub fn thresholds(&self, i: usize) -> Option<(f64, f64, f64, f64)> {
        if i >= N {
            return None;
        }
        let range = self.q_max[i] - self.q_min[i];
        let l0_min = self.q_min[i] + self.rho * range;
        let l0_max = self.q_max[i] - self.rho * range;
        Some((l0_min - self.rho * self.rho1 * range, l0_min, l0_max, l0_max + self.rho * self.rho1 * range))
    }

    /// The zone of joint `i` at position `qi`.
    fn zone(&self, i: usize, qi: f64) -> (JointZone, f64, f64, f64) {
        let (l1_min, l0_min, l0_max, l1_max) = self.thresholds(i).unwrap_or((0.0, 0.0, 0.0, 0.0));
        if qi > l0_max {
            let zone = if qi > l1_max { JointZone::Critical } else { JointZone::Activation };
            let s = 1.0 / (1.0 + libm::exp(-12.0 * ((qi - l0_max) / (l1_max - l0_max)) + 6.0));
            (zone, 1.0, qi - l0_max, if zone == JointZone::Critical { 1.0 } else { s })
        } else if qi < l0_min {
            let zone = if qi < l1_min { JointZone::Critical } else { JointZone::Activation };
            let s = 1.0 / (1.0 + libm::exp(-12.0 * ((qi - l0_min) / (l1_min - l0_min)) + 6.0));
            (zone, -1.0, l0_min - qi, if zone == JointZone::Critical { 1.0 } else { s })
        } else {
            (JointZone::Safe, 0.0, 0.0, 0.0)
        }
    }

    /// The cost of [MAR 96], `h = ½ Σ_i (q_i − q̄_i)² / Δq_i` over the joints outside the safe zone
    /// `[q̄_min, q̄_max] = [q_l0_min, q_l0_max]` (0 inside).
    pub fn cost(&self, q: &SVector<f64, N>) -> Result<f64> {
        let g = self.cost_gradient(q)?;
        let mut h = 0.0;
        for i in 0..N {
            h += 0.5 * g[i] * g[i] * (self.q_max[i] - self.q_min[i]);
        }
        Ok(h)
    }

    /// `∂h/∂q` of the cost of [MAR 96]: `(q_i − q̄_i)/Δq_i` outside the safe zone, 0 inside. Use it as
    /// `Secondary::Gradient { gradient, weight: β }`: the descent grows with the intrusion, so it stays
    /// active (and grows) inside the critical zone.
    pub fn cost_gradient(&self, q: &SVector<f64, N>) -> Result<SVector<f64, N>> {
        check_finite("joint positions q", q.as_slice())?;
        let mut g = SVector::<f64, N>::zeros();
        for i in 0..N {
            let (_, sign, depth, _) = self.zone(i, q[i]);
            g[i] = sign * depth / (self.q_max[i] - self.q_min[i]);
        }
        Ok(g)
    }

    /// The joint velocity of avoidance (Marey & Chaumette 2010, eqs. 17–27; ViSP's
    /// `secondaryTaskJointLimitAvoidance`): `q̇₂ = Σ_i −λ_l(q_i) κ_i P g_i / |(P g_i)_i|` over the joints
    /// outside the safe zone, `g_i = ±e_i` (towards the limit crossed), `λ_l` ViSP's sigmoid in the
    /// activation zone and 1 in the critical zone, and
    /// `κ_i = (1 + λ_tune) |q̇₁_i| + k · d_i`, `d_i` the distance past `q_l0`.
    ///
    /// The first term cancels the primary task's motion of joint `i` and reverses it (by `λ_tune`); the
    /// second, the return term, keeps the avoidance active when the primary task does not move the joint.
    /// ViSP has no return term, so with `q̇₁_i = 0` a joint stays deep in its critical zone, and it switches
    /// the avoidance of joint `i` off whenever `|q̇₁_i| ≥ |(P g_i)_i|` (a velocity compared with a
    /// dimensionless number — when the primary task drives the joint fast towards its limit); that test is
    /// not made here. `q_dot` is the primary task's joint velocity (ViSP's `dq`), `projector` the
    /// projector of the hybrid task. A joint that the projector cannot move is reported as blocked.
    pub fn velocity(
        &self,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
        projector: &SMatrix<f64, N, N>,
    ) -> Result<(SVector<f64, N>, JointLimitStatus<N>)> {
        check_finite("joint positions q", q.as_slice())?;
        check_finite("primary joint velocity q̇₁", q_dot.as_slice())?;
        check_finite("projector P", projector.as_slice())?;
        let mut out = SVector::<f64, N>::zeros();
        let mut status = JointLimitStatus { zones: [JointZone::Safe; N], blocked: [false; N] };
        for i in 0..N {
            let (zone, sign, depth, lambda_l) = self.zone(i, q[i]);
            status.zones[i] = zone;
            if zone == JointZone::Safe {
                continue;
            }
            // P g_i = sign · (column i of P).
            let pii = projector[(i, i)].abs();
            if !(pii > BLOCKED_JOINT) {
                status.blocked[i] = true;
                continue;
            }
            let kappa = (1.0 + self.lambda_tune) * q_dot[i].abs() + self.return_gain * depth;
            let k = -lambda_l * kappa * sign / pii;
            out += projector.column(i) * k;
        }
        check_finite("joint-limit avoidance velocity", out.as_slice())?;
        Ok((out, status))
    }
}
