//! The photometric law of Collewet & Marchand (2011): `v = −λ (H + μ diag H)⁻¹ Lᵀ e`, `H = LᵀL`, a
//! Levenberg–Marquardt-like step on the cost `‖e‖²` of the luminance error (weighted: `H = LᵀWL`, `LᵀWe`).
//!
//! The rows `L` and the error `e = s − s*` are read from the caller's slices — the luminance of
//! [`crate::features::luminance`], or the coefficients of [`crate::features::eigenspace`] — and `H` and
//! `Lᵀe` are accumulated in one pass ([`crate::solve::normal_rows`]); the 6×6 system is solved by the
//! block factorisation of [`crate::solve::NormalFactor`], with the SVD pseudo-inverse as fallback when
//! `H + μ diag H` is singular (a uniform image: `L = 0`). Optional per-row weights `w ≥ 0` form a
//! weighting mask (`w = 0` drops a pixel). Nothing allocates.
//!
//! ViSP's photometric example (`example/direct-visual-servoing/photometricVisualServoingWithoutVpServo.cpp`,
//! ViSP 3.5.0) uses `H` at the desired image (`Hsd = Lsdᵀ Lsd`, computed once: [`HessianSource::Desired`]),
//! `λ = 30`, `μ = 0.01`, and from its 90th iteration on `μ = 0.0001` ("switch to Gauss–Newton"): the
//! defaults [`VISP_PHOTOMETRIC_GAIN`], [`VISP_PHOTOMETRIC_MU`] and [`MuSwitch::visp`].
//!
//! ```
//! use vs_core::photometric::{HessianSource, PhotometricServo};
//! let l: Vec<[f64; 6]> = (0..100).map(|i| core::array::from_fn(|j| ((i * 7 + j * 3) % 11) as f64 - 5.0)).collect();
//! let e: Vec<f64> = (0..100).map(|i| (i % 5) as f64).collect();
//! let mut servo = PhotometricServo::new(30.0, 0.01, HessianSource::Current)?;
//! let v = servo.step(&l, &e, None)?;
//! assert_eq!((servo.diagnostics().rows, servo.diagnostics().rank), (100, 6));
//! # let _ = v;
//! # Ok::<(), vs_core::Error>(())
//! ```

use crate::error::{Error, Result, check_finite};
use crate::math::{Mat6, Vec6};
use crate::solve::{Method, NormalFactor, VISP_RANK_TOLERANCE, normal_rows, svd_of, weighted_normal_rows};

/// `λ` of ViSP's photometric example.
pub const VISP_PHOTOMETRIC_GAIN: f64 = 30.0;

/// `μ` of ViSP's photometric example (its first 89 iterations).
pub const VISP_PHOTOMETRIC_MU: f64 = 0.01;

/// Which `H = LᵀL` the law uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum HessianSource {
    /// `H` of the rows passed at each step (the current `L`).
    Current,
    /// `H` of the rows (and weights) passed at the first step, kept until [`PhotometricServo::reset`]: pass
    /// the desired `L*` at every step, as ViSP's example does (`Hsd`); then a step only accumulates `Lᵀe`.
    Desired,
}

impl HessianSource {
    /// `"current"` or `"desired"`.
    pub fn name(&self) -> &'static str {
        match self {
            HessianSource::Current => "current",
            HessianSource::Desired => "desired",
        }
    }
}

impl core::str::FromStr for HessianSource {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "current" => Ok(HessianSource::Current),
            "desired" => Ok(HessianSource::Desired),
            _ => Err(Error::UnknownName { input: "photometric H source", accepted: "\"current\", \"desired\"" }),
        }
    }
}

/// A change of `μ` after a number of steps (ViSP's example: `μ = 0.0001` from its 90th iteration on).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MuSwitch {
    /// Steps `1..=after` use the configuration's `μ`, the later ones [`MuSwitch::mu`].
    pub after: u64,
    /// The later `μ`.
    pub mu: f64,
}

impl MuSwitch {
    /// ViSP's example: 89 steps at `μ`, then `μ = 0.0001`.
    pub const fn visp() -> Self {
        Self { after: 89, mu: 1e-4 }
    }
}

/// What a [`PhotometricServo`] is built from.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PhotometricConfig {
    /// `λ > 0`.
    pub gain: f64,
    /// `μ ≥ 0` (0: Gauss–Newton).
    pub mu: f64,
    /// Which `H`.
    pub source: HessianSource,
    /// An optional later `μ`.
    pub switch: Option<MuSwitch>,
}

impl Default for PhotometricConfig {
    /// ViSP's example: `λ = 30`, `μ = 0.01` then `0.0001` after 89 steps, `H` at the desired image.
    fn default() -> Self {
        Self {
            gain: VISP_PHOTOMETRIC_GAIN,
            mu: VISP_PHOTOMETRIC_MU,
            source: HessianSource::Desired,
            switch: Some(MuSwitch::visp()),
        }
    }
}

/// What one step found.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PhotometricDiagnostics {
    /// Steps computed so far (this one included).
    pub iteration: u64,
    /// Rows `n` of `L` and `e`.
    pub rows: usize,
    /// The cost `Σ w e²` (ViSP's `error.sumSquare()` without weights).
    pub cost: f64,
    /// The `μ` used.
    pub mu: f64,
    /// How `(H + μ diag H) x = Lᵀe` was solved (block factors, or the SVD fallback).
    pub method: Method,
    /// Rank of `H + μ diag H` (6 on the block path; eigenvalues `> 1e-6 λ_max` on the SVD path).
    pub rank: usize,
    /// `√cond₂(H + μ diag H)`, the condition of the step's least-squares problem: on the block path the
    /// bound `κ_F = √(tr A tr A⁻¹) ∈ [√cond₂ A, 6 √cond₂ A]`, on the SVD path exact (`∞` when singular).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_f64"))]
    pub condition: f64,
    /// The velocity of the step.
    pub velocity: Vec6,
}

impl PhotometricDiagnostics {
    /// Before any step.
    pub const fn empty() -> Self {
        Self {
            iteration: 0,
            rows: 0,
            cost: 0.0,
            mu: 0.0,
            method: Method::Product,
            rank: 0,
            condition: 0.0,
            velocity: Vec6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        }
    }
}

/// What a [`PhotometricServo`] has learnt: the kept `H` (full, symmetric) of [`HessianSource::Desired`] and
/// the last diagnostics (their `iteration` is the step count).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PhotometricState {
    /// `H` kept from the first step (`Desired` only).
    pub hessian: Option<[[f64; 6]; 6]>,
    /// The last step's diagnostics.
    pub diagnostics: PhotometricDiagnostics,
}

/// The photometric law (see the [module documentation](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhotometricServo {
    config: PhotometricConfig,
    state: PhotometricState,
}

fn check_gain_mu(gain: f64, mu: f64, switch: Option<MuSwitch>) -> Result<()> {
    if !(gain.is_finite() && gain > 0.0) {
        return Err(Error::OutOfRange { input: "photometric gain λ", why: "must be finite and > 0", value: gain });
    }
    for (input, m) in [("photometric μ", Some(mu)), ("photometric later μ (switch)", switch.map(|s| s.mu))] {
        if let Some(m) = m
            && !(m.is_finite() && m >= 0.0)
        {
            return Err(Error::OutOfRange { input, why: "must be finite and ≥ 0", value: m });
        }
    }
    Ok(())
}

/// Whether a full 6×6 matrix is symmetric and finite with a non-negative diagonal (a Gram matrix).
fn check_hessian(h: &[[f64; 6]; 6]) -> Result<()> {
    check_finite("PhotometricState.hessian", h.as_flattened())?;
    for (i, row) in h.iter().enumerate() {
        if !(row[i] >= 0.0) {
            return Err(Error::OutOfRange {
                input: "PhotometricState.hessian",
                why: "diagonal (a Gram matrix LᵀL) must be ≥ 0",
                value: row[i],
            });
        }
        for (hij, hji) in row.iter().zip(h.iter().map(|r| r[i])).take(i) {
            if *hij != hji {
                return Err(Error::OutOfRange {
                    input: "PhotometricState.hessian",
                    why: "must be symmetric",
                    value: hij - hji,
                });
            }
        }
    }
    Ok(())
}

impl PhotometricServo {
    /// A law with gain `λ > 0`, `μ ≥ 0` and no later `μ`.
    pub fn new(gain: f64, mu: f64, source: HessianSource) -> Result<Self> {
        Self::from_config(&PhotometricConfig { gain, mu, source, switch: None })
    }

    /// The law of a configuration (checked: `λ` finite and `> 0`, every `μ` finite and `≥ 0`).
    pub fn from_config(config: &PhotometricConfig) -> Result<Self> {
        check_gain_mu(config.gain, config.mu, config.switch)?;
        Ok(Self {
            config: *config,
            state: PhotometricState { hessian: None, diagnostics: PhotometricDiagnostics::empty() },
        })
    }

    /// A law that continues from `(config, state)` bit for bit (the state checked: a kept `H` only for
    /// `Desired`, symmetric, finite, non-negative diagonal).
    pub fn from_parts(config: &PhotometricConfig, state: &PhotometricState) -> Result<Self> {
        let mut servo = Self::from_config(config)?;
        if let Some(h) = &state.hessian {
            if config.source != HessianSource::Desired {
                return Err(Error::NotSet {
                    input: "PhotometricState.hessian",
                    why: "a kept H is only stored for the \"desired\" source",
                });
            }
            check_hessian(h)?;
        }
        let d = &state.diagnostics;
        check_finite("PhotometricState.diagnostics", &[d.cost, d.mu])?;
        check_finite("PhotometricState.diagnostics.velocity", d.velocity.as_slice())?;
        servo.state = *state;
        Ok(servo)
    }

    /// The configuration.
    #[inline]
    pub fn config(&self) -> PhotometricConfig {
        self.config
    }

    /// The state.
    #[inline]
    pub fn state(&self) -> PhotometricState {
        self.state
    }

    /// The last step's diagnostics.
    #[inline]
    pub fn diagnostics(&self) -> &PhotometricDiagnostics {
        &self.state.diagnostics
    }

    /// Forgets the kept `H` and the step count.
    pub fn reset(&mut self) {
        self.state = PhotometricState { hessian: None, diagnostics: PhotometricDiagnostics::empty() };
    }

    /// The `μ` step `t` (1-based) uses.
    #[inline]
    pub fn mu_at(&self, t: u64) -> f64 {
        match self.config.switch {
            Some(s) if t > s.after => s.mu,
            _ => self.config.mu,
        }
    }

    /// One step: `v = −λ (H + μ diag H)⁻¹ Lᵀ W e` from the rows `l` of `L`, the error `e = s − s*` and
    /// optional weights (`n` each, `w` finite and `≥ 0`). Errors name the input: sizes, an empty `L`,
    /// non-finite rows or errors, bad weights. The state changes only when the step succeeds.
    pub fn step(&mut self, l: &[[f64; 6]], e: &[f64], weights: Option<&[f64]>) -> Result<Vec6> {
        let n = l.len();
        if n == 0 {
            return Err(Error::SizeMismatch { input: "photometric L rows (at least 1)", expected: 1, got: 0 });
        }
        if e.len() != n {
            return Err(Error::SizeMismatch { input: "photometric e (one per row of L)", expected: n, got: e.len() });
        }
        if let Some(w) = weights {
            if w.len() != n {
                return Err(Error::SizeMismatch {
                    input: "photometric weights (one per row of L)",
                    expected: n,
                    got: w.len(),
                });
            }
            // One pass: the smallest weight and a finiteness sum.
            let (min, sum) = w.iter().fold((f64::INFINITY, 0.0), |(m, s), &x| (m.min(x), s + x * 0.0));
            if !(sum == 0.0 && min >= 0.0) {
                let value = w.iter().copied().find(|x| !(x.is_finite() && *x >= 0.0)).unwrap_or(min);
                return Err(Error::OutOfRange { input: "photometric weights", why: "must be finite and ≥ 0", value });
            }
        }
        let t = self.state.diagnostics.iteration + 1;
        let mu = self.mu_at(t);
        let kept = match (self.config.source, &self.state.hessian) {
            (HessianSource::Desired, Some(h)) => Some(*h),
            _ => None,
        };
        // H (upper triangle) and Lᵀ W e in one pass over the rows; only Lᵀ W e with a kept H.
        let (g, lte) = match (kept, weights) {
            (Some(h), None) => (h, lt_times(l.iter().zip(e).map(|(r, &ei)| (r, ei)))),
            (Some(h), Some(w)) => (h, lt_times(l.iter().zip(e).zip(w).map(|((r, &ei), &wi)| (r, ei * wi)))),
            (None, None) => {
                let (g, lb, _) = normal_rows(l.iter().zip(e).map(|(r, &ei)| (*r, ei)));
                (g, lb)
            }
            (None, Some(w)) => {
                let (g, lb, _) = weighted_normal_rows(l.iter().zip(e).zip(w).map(|((r, &ei), &wi)| (*r, ei, wi)));
                (g, lb)
            }
        };
        let cost = match weights {
            None => e.iter().map(|x| x * x).sum::<f64>(),
            Some(w) => e.iter().zip(w).map(|(x, w)| w * x * x).sum::<f64>(),
        };
        if !(cost.is_finite() && lte.iter().all(|x| x.is_finite()) && g.as_flattened().iter().all(|x| x.is_finite())) {
            check_finite("photometric e", e)?;
            check_finite("photometric L", l.as_flattened())?;
            return Err(Error::NonFinite { input: "photometric H or Lᵀe (overflow)", value: cost });
        }
        // A = H + μ diag H, in ViSP's order (`mu * diagHsd + Hsd`).
        let mut a = g;
        for (k, row) in a.iter_mut().enumerate() {
            row[k] += mu * g[k][k];
        }
        let (x, method, rank, condition) = match NormalFactor::from_gram(&a, 0.0) {
            Some(f) => (f.solve_normal(&lte), Method::NormalEquations, 6, f.condition_bound()),
            None => {
                let full = Mat6::from_fn(|i, j| a[i.min(j)][i.max(j)]);
                let s = svd_of(&full);
                let sigma = s.singular_values();
                let rank = s.rank(VISP_RANK_TOLERANCE);
                let condition = if sigma[5] > 0.0 { libm::sqrt(sigma[0] / sigma[5]) } else { f64::INFINITY };
                (s.solve(&lte, VISP_RANK_TOLERANCE), Method::Svd, rank, condition)
            }
        };
        let v = x * -self.config.gain;
        if !v.iter().all(|x| x.is_finite()) {
            return Err(Error::NonFinite {
                input: "photometric velocity (H + μ diag H too ill-conditioned)",
                value: v.amax(),
            });
        }
        if self.config.source == HessianSource::Desired && kept.is_none() {
            self.state.hessian = Some(core::array::from_fn(|i| core::array::from_fn(|j| g[i.min(j)][i.max(j)])));
        }
        self.state.diagnostics =
            PhotometricDiagnostics { iteration: t, rows: n, cost, mu, method, rank, condition, velocity: v };
        Ok(v)
    }
}

/// `Lᵀ b = Σ b_r r` over the pairs `(r, b_r)`.
#[inline(always)]
fn lt_times<'a>(rows: impl Iterator<Item = (&'a [f64; 6], f64)>) -> Vec6 {
    let mut lb = [0.0f64; 6];
    for (r, b) in rows {
        for k in 0..6 {
            lb[k] += b * r[k];
        }
    }
    Vec6::from(lb)
}
