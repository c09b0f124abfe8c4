//! Per-iteration diagnostics of a control law, on the stack: `‖e‖`, rank and condition number of `L̂` and
//! of `C`, the positivity condition on the eigenvalues of `C L_s (C L̂_s)⁻¹` [6.66], [6.68], [6.81] when a
//! true `L_s` is known, and a flag when `s − s*` nears `Ker C`, where the local minima live [6.80], [6.85].

use crate::error::{Error, Result};
use crate::math::Mat6;
use crate::solve::Method;
use nalgebra::Schur;

/// How much a law computes for its diagnostics at each iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum DiagnosticsLevel {
    /// What the solve gives for free: on the fast path, rank 6 and the bound `κ_F ∈ [cond, 6 cond]`; the
    /// exact singular values whenever the SVD ran. The `Ker C` test always runs (one `K × 6` product).
    #[default]
    Basic,
    /// Also the exact singular values of `L̂` (an SVD at every iteration, ~1–3 µs).
    Full,
}

impl DiagnosticsLevel {
    /// The accepted names, in the order of [`DiagnosticsLevel::name`].
    pub const NAMES: &'static str = "\"basic\", \"full\"";

    /// `"basic"` or `"full"`.
    pub fn name(&self) -> &'static str {
        match self {
            DiagnosticsLevel::Basic => "basic",
            DiagnosticsLevel::Full => "full",
        }
    }
}

impl core::str::FromStr for DiagnosticsLevel {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "basic" => Ok(DiagnosticsLevel::Basic),
            "full" => Ok(DiagnosticsLevel::Full),
            _ => Err(Error::UnknownName { input: "diagnostics", accepted: Self::NAMES }),
        }
    }
}

/// The state of the last iteration of a law.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Diagnostics {
    /// Iterations computed so far (this one included).
    pub iteration: u64,
    /// Number of feature rows `k`.
    pub rows: usize,
    /// `‖s − s*‖₂`.
    pub error_norm: f64,
    /// `‖e‖₂` of the task function `e = C (s − s*)` [6.59] (for `C = L̂⁺`: `‖L̂⁺(s − s*)‖`).
    pub task_error_norm: f64,
    /// The gain `λ` used.
    pub gain: f64,
    /// How the law was solved.
    pub method: Method,
    /// Rank of `L̂` (singular values `> tolerance · σ_max`).
    pub rank: usize,
    /// Condition number of `L̂` over its `min(k, 6)` singular values (an upper bound on the fast path, see
    /// [`Diagnostics::condition_is_bound`]); `∞` when the smallest is 0.
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_f64"))]
    pub condition: f64,
    /// Whether [`Diagnostics::condition`] is the fast path's bound `κ_F ≥ cond` (≤ 6 cond).
    pub condition_is_bound: bool,
    /// Singular values of `L̂` (decreasing), when known.
    pub singular_values: Option<[f64; 6]>,
    /// Rank of `C`.
    pub c_rank: usize,
    /// Condition number of `C` over its non-zero singular values when it has full rank `min(k, 6)`, else `∞`
    /// (for `C = L̂⁺` it is that of `L̂`).
    #[cfg_attr(feature = "serde", serde(with = "crate::serde_f64"))]
    pub c_condition: f64,
    /// `‖P (s − s*)‖ / ‖s − s*‖ ∈ [0, 1]`, `P` the orthogonal projector on the row space of `C` (the part of
    /// the error that the law sees); `1` when `s = s*`.
    pub range_fraction: f64,
    /// `s − s*` is (nearly) in `Ker C`: [`Diagnostics::range_fraction`] is below the law's threshold while
    /// `‖s − s*‖` is not negligible. The law then commands (almost) nothing although `s ≠ s*`: a local
    /// minimum [6.80], [6.85].
    pub near_kernel: bool,
    /// The factor the velocity limits applied to the output (1: not limited).
    pub velocity_scale: f64,
}

impl Diagnostics {
    /// The state before any iteration.
    pub const fn empty() -> Self {
        Self {
            iteration: 0,
            rows: 0,
            error_norm: 0.0,
            task_error_norm: 0.0,
            gain: 0.0,
            method: Method::Product,
            rank: 0,
            condition: 0.0,
            condition_is_bound: false,
            singular_values: None,
            c_rank: 0,
            c_condition: 0.0,
            range_fraction: 1.0,
            near_kernel: false,
            velocity_scale: 1.0,
        }
    }

    /// Whether the rank of `L̂` is below `min(k, 6)` (a rank drop: some motions are not observed, or the
    /// features are redundant).
    #[inline]
    pub fn rank_deficient(&self) -> bool {
        self.rank < self.rows.min(6)
    }
}

impl Default for Diagnostics {
    fn default() -> Self {
        Self::empty()
    }
}

/// The eigenvalues of `C L_s (C L̂_s)⁻¹` (`L_s` the true interaction matrix, `L̂_s` the model): the law is
/// locally asymptotically stable when all have a positive real part [6.66], [6.68], [6.81].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Positivity {
    /// The eigenvalues `(re, im)`, in the order the Schur form gives.
    pub eigenvalues: [(f64, f64); 6],
    /// The smallest real part.
    pub min_real: f64,
}

impl Positivity {
    /// Whether every eigenvalue has a real part `> tolerance` (a rank-deficient product has zero
    /// eigenvalues: use a negative tolerance to accept them).
    #[inline]
    pub fn is_positive(&self, tolerance: f64) -> bool {
        self.min_real > tolerance
    }

    /// The eigenvalues of a 6×6 matrix (a real Schur decomposition, no allocation).
    pub fn of(m: &Mat6) -> Result<Self> {
        crate::error::check_finite("C L_s (C L̂_s)⁻¹", m.as_slice())?;
        // nalgebra's shifted QR can stall on tightly clustered spectra (C L_s ≈ I for a good model) at the
        // tightest deflation threshold: relax it step by step (the eigenvalues are then accurate to ~eps ‖M‖).
        let schur =
            [4.0 * f64::EPSILON, 1e-13, 1e-11, 1e-9].iter().find_map(|&eps| Schur::try_new(*m, eps, 2_000)).ok_or(
                Error::Degenerate { input: "C L_s (C L̂_s)⁻¹", why: "its Schur decomposition did not converge" },
            )?;
        let ev = schur.complex_eigenvalues();
        let mut eigenvalues = [(0.0, 0.0); 6];
        let mut min_real = f64::INFINITY;
        for (out, z) in eigenvalues.iter_mut().zip(ev.iter()) {
            *out = (z.re, z.im);
            min_real = min_real.min(z.re);
        }
        Ok(Self { eigenvalues, min_real })
    }
}
