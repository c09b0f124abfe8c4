//! The gain `λ` of `ė = −λ e`: constant, or adaptive `λ(x) = (λ0 − λ∞) exp(−λ'0 x / (λ0 − λ∞)) + λ∞`
//! (ViSP's `vpAdaptiveGain`), large near convergence and small far from it.
//!
//! **What `x` is.** ViSP evaluates the adaptive gain at `x = ‖L̂⁺e‖∞`, the largest component of the
//! velocity-like vector `e1 = L̂⁺ (s − s*)` that the law multiplies by `−λ` — not at `‖s − s*‖`. That is the
//! default here too ([`GainInput::VelocityInfNorm`]): it reproduces ViSP's runs, it is independent of the
//! units and number of the features (pixels, metres, radians, 4 or 40 points), so gains tuned on one task
//! carry over to another, and `λ(x) x` — the commanded speed — is what the slope at zero is meant to shape.
//! [`GainInput::ErrorNorm`] (`x = ‖s − s*‖₂`, the chapter's reading) is offered as an option.
//!
//! ```
//! # use vs_core::gain::Gain;
//! let g = Gain::adaptive(4.0, 0.4, 30.0)?;
//! assert!((g.value(0.0) - 4.0).abs() < 1e-15);
//! assert!((g.value(1e9) - 0.4).abs() < 1e-15);
//! // the slope at 0 is −λ'0
//! assert!(((g.value(1e-7) - g.value(0.0)) / 1e-7 + 30.0).abs() < 1e-4);
//! # Ok::<(), vs_core::Error>(())
//! ```

use crate::error::{Error, Result};
use nalgebra::SVector;

/// ViSP's default adaptive gain at zero, `vpAdaptiveGain::DEFAULT_LAMBDA_ZERO`.
pub const VISP_LAMBDA_ZERO: f64 = 1.666;
/// ViSP's default adaptive gain at infinity, `vpAdaptiveGain::DEFAULT_LAMBDA_INFINITY`.
pub const VISP_LAMBDA_INFINITY: f64 = 0.1666;
/// ViSP's default slope at zero, `vpAdaptiveGain::DEFAULT_LAMBDA_SLOPE`.
pub const VISP_LAMBDA_SLOPE: f64 = 1.666;

/// What the adaptive gain is evaluated at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum GainInput {
    /// `x = ‖L̂⁺ e‖∞` (ViSP's choice, and the default): the infinity norm of the vector the law scales.
    #[default]
    VelocityInfNorm,
    /// `x = ‖s − s*‖₂`.
    ErrorNorm,
}

/// A gain: constant, or adaptive with `λ(x) = a exp(−b x) + c`, `a = λ0 − λ∞`, `b = λ'0 / a`, `c = λ∞`.
/// Always `> 0` and finite (checked on construction).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gain {
    a: f64,
    b: f64,
    c: f64,
    input: GainInput,
}

impl Gain {
    /// A constant gain `λ > 0`.
    pub fn constant(lambda: f64) -> Result<Self> {
        check_positive("gain λ", lambda)?;
        Ok(Self { a: 0.0, b: 0.0, c: lambda, input: GainInput::VelocityInfNorm })
    }

    /// The adaptive gain with `λ(0) = lambda_zero`, `λ(∞) = lambda_infinity` and slope `−slope_zero` at 0
    /// (ViSP's `vpAdaptiveGain(λ0, λ∞, λ'0)`). Needs `λ0 ≥ λ∞ > 0` and `λ'0 ≥ 0`; `λ0 = λ∞` is a constant.
    pub fn adaptive(lambda_zero: f64, lambda_infinity: f64, slope_zero: f64) -> Result<Self> {
        check_positive("adaptive gain λ(0)", lambda_zero)?;
        check_positive("adaptive gain λ(∞)", lambda_infinity)?;
        if lambda_zero < lambda_infinity {
            return Err(Error::OutOfRange {
                input: "adaptive gain λ(0)",
                why: "must be ≥ λ(∞) (a gain growing with the error is not bounded)",
                value: lambda_zero,
            });
        }
        if !(slope_zero.is_finite() && slope_zero >= 0.0) {
            return Err(Error::OutOfRange {
                input: "adaptive gain slope λ'(0)",
                why: "must be finite and ≥ 0",
                value: slope_zero,
            });
        }
        let a = lambda_zero - lambda_infinity;
        // ViSP: b = 0 when |a| ≤ ε (then λ is the constant λ∞ + a).
        let b = if a.abs() <= f64::EPSILON { 0.0 } else { slope_zero / a };
        Ok(Self { a, b, c: lambda_infinity, input: GainInput::VelocityInfNorm })
    }

    /// ViSP's default adaptive gain `vpAdaptiveGain()`: `(1.666, 0.1666, 1.666)`.
    pub fn visp_adaptive_default() -> Self {
        let a = VISP_LAMBDA_ZERO - VISP_LAMBDA_INFINITY;
        Self { a, b: VISP_LAMBDA_SLOPE / a, c: VISP_LAMBDA_INFINITY, input: GainInput::VelocityInfNorm }
    }

    /// The same gain evaluated at another input.
    pub fn with_input(mut self, input: GainInput) -> Self {
        self.input = input;
        self
    }

    /// What the gain is evaluated at.
    #[inline]
    pub fn input(&self) -> GainInput {
        self.input
    }

    /// Whether the gain is constant.
    #[inline]
    pub fn is_constant(&self) -> bool {
        self.a == 0.0 || self.b == 0.0
    }

    /// `λ(x)` (for `x ≥ 0`; a non-finite `x` gives `λ(∞)`).
    #[inline]
    pub fn value(&self, x: f64) -> f64 {
        if self.a == 0.0 {
            return self.c;
        }
        if !x.is_finite() {
            return self.c;
        }
        self.a * libm::exp(-self.b * x) + self.c
    }

    /// `λ` at this gain's input: `‖e1‖∞` of the vector `e1 = Ĵ⁺ e` the law scales
    /// ([`GainInput::VelocityInfNorm`]), or `error_norm = ‖s − s*‖` ([`GainInput::ErrorNorm`]). Every law
    /// (camera-space, joint-space, hybrid, position-based) evaluates its gain here.
    #[inline]
    pub fn evaluate<const N: usize>(&self, e1: &SVector<f64, N>, error_norm: f64) -> f64 {
        match self.input {
            GainInput::VelocityInfNorm => self.value(e1.amax()),
            GainInput::ErrorNorm => self.value(error_norm),
        }
    }

    /// `λ(0)`.
    #[inline]
    pub fn at_zero(&self) -> f64 {
        self.a + self.c
    }

    /// `λ(∞)`.
    #[inline]
    pub fn at_infinity(&self) -> f64 {
        self.c
    }
}

fn check_positive(input: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::OutOfRange { input, why: "must be finite and > 0", value })
    }
}
