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
//! **Where `λ` is defined.** `λ(x)` is defined for `x ∈ [0, +∞]` (`λ(+∞) = λ∞`); a NaN or negative `x` is
//! an error, never a gain: for `x < 0` the exponential would exceed `λ0` (or overflow), and a NaN would
//! stand for an input that does not exist. [`Gain::evaluate`] also rejects a non-finite `e1`, whose
//! `‖e1‖∞` would otherwise skip the NaN entries.
//!
//! ```
//! # use vs_core::gain::Gain;
//! let g = Gain::adaptive(4.0, 0.4, 30.0)?;
//! assert!((g.value(0.0)? - 4.0).abs() < 1e-15);
//! assert!((g.value(1e9)? - 0.4).abs() < 1e-15);
//! // the slope at 0 is −λ'0
//! assert!(((g.value(1e-7)? - g.value(0.0)?) / 1e-7 + 30.0).abs() < 1e-4);
//! assert!(g.value(-1.0).is_err() && g.value(f64::NAN).is_err());
//! # Ok::<(), vs_core::Error>(())
//! ```

use crate::error::{Error, Result, check_finite};
use nalgebra::SVector;

/// ViSP's default adaptive gain at zero, `vpAdaptiveGain::DEFAULT_LAMBDA_ZERO`.
pub const VISP_LAMBDA_ZERO: f64 = 1.666;
/// ViSP's default adaptive gain at infinity, `vpAdaptiveGain::DEFAULT_LAMBDA_INFINITY`.
pub const VISP_LAMBDA_INFINITY: f64 = 0.1666;
/// ViSP's default slope at zero, `vpAdaptiveGain::DEFAULT_LAMBDA_SLOPE`.
pub const VISP_LAMBDA_SLOPE: f64 = 1.666;
/// The default constant gain `λ` of every law (the scenario's `λ = 0.5`).
pub const DEFAULT_GAIN: f64 = 0.5;

/// What the adaptive gain is evaluated at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum GainInput {
    /// `x = ‖L̂⁺ e‖∞` (ViSP's choice, and the default): the infinity norm of the vector the law scales.
    #[default]
    VelocityInfNorm,
    /// `x = ‖s − s*‖₂`.
    ErrorNorm,
}

impl GainInput {
    /// The accepted names, in the order of [`GainInput::name`].
    pub const NAMES: &'static str = "\"velocity\", \"error\"";

    /// `"velocity"` (`‖L̂⁺e‖∞`) or `"error"` (`‖s − s*‖`).
    pub fn name(&self) -> &'static str {
        match self {
            GainInput::VelocityInfNorm => "velocity",
            GainInput::ErrorNorm => "error",
        }
    }
}

impl core::str::FromStr for GainInput {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "velocity" => Ok(GainInput::VelocityInfNorm),
            "error" => Ok(GainInput::ErrorNorm),
            _ => Err(Error::UnknownName { input: "gain input", accepted: Self::NAMES }),
        }
    }
}

/// What a [`Gain`] is built from, as the user gave it: `λ(0)`, `λ(∞)`, the slope `λ'(0)` and the input.
/// A constant gain `λ` is `(λ, λ, 0)`.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GainConfig {
    /// `λ(0)`.
    pub lambda_zero: f64,
    /// `λ(∞)`.
    pub lambda_infinity: f64,
    /// `λ'(0)` (the slope at zero is `−slope_zero`).
    pub slope_zero: f64,
    /// What the gain is evaluated at.
    pub input: GainInput,
}

impl Default for GainConfig {
    /// The constant [`DEFAULT_GAIN`] at ViSP's input.
    fn default() -> Self {
        Self {
            lambda_zero: DEFAULT_GAIN,
            lambda_infinity: DEFAULT_GAIN,
            slope_zero: 0.0,
            input: GainInput::VelocityInfNorm,
        }
    }
}

/// A gain: constant, or adaptive with `λ(x) = a exp(−b x) + c`, `a = λ0 − λ∞`, `b = λ'0 / a`, `c = λ∞`.
/// Always `> 0` and finite (checked on construction). A gain has no state: [`Gain::config`] and
/// [`Gain::from_config`] are all it takes to store and restore it (serde goes through the [`GainConfig`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(into = "GainConfig", try_from = "GainConfig"))]
pub struct Gain {
    a: f64,
    b: f64,
    c: f64,
    config: GainConfig,
}

impl Default for Gain {
    /// The constant [`DEFAULT_GAIN`].
    fn default() -> Self {
        Self { a: 0.0, b: 0.0, c: DEFAULT_GAIN, config: GainConfig::default() }
    }
}

impl Gain {
    /// A constant gain `λ > 0`.
    pub fn constant(lambda: f64) -> Result<Self> {
        check_positive("gain λ", lambda)?;
        let config = GainConfig {
            lambda_zero: lambda,
            lambda_infinity: lambda,
            slope_zero: 0.0,
            input: GainInput::VelocityInfNorm,
        };
        Ok(Self { a: 0.0, b: 0.0, c: lambda, config })
    }

    /// The gain of a configuration, checked as [`Gain::adaptive`] checks it (`λ(0) = λ(∞)`, slope 0: the
    /// constant gain, bit for bit).
    pub fn from_config(config: &GainConfig) -> Result<Self> {
        Ok(Self::adaptive(config.lambda_zero, config.lambda_infinity, config.slope_zero)?.with_input(config.input))
    }

    /// What the gain was built from.
    #[inline]
    pub fn config(&self) -> &GainConfig {
        &self.config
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
        let config = GainConfig { lambda_zero, lambda_infinity, slope_zero, input: GainInput::VelocityInfNorm };
        Ok(Self { a, b, c: lambda_infinity, config })
    }

    /// ViSP's default adaptive gain `vpAdaptiveGain()`: `(1.666, 0.1666, 1.666)`.
    pub fn visp_default() -> Self {
        let a = VISP_LAMBDA_ZERO - VISP_LAMBDA_INFINITY;
        let config = GainConfig {
            lambda_zero: VISP_LAMBDA_ZERO,
            lambda_infinity: VISP_LAMBDA_INFINITY,
            slope_zero: VISP_LAMBDA_SLOPE,
            input: GainInput::VelocityInfNorm,
        };
        Self { a, b: VISP_LAMBDA_SLOPE / a, c: VISP_LAMBDA_INFINITY, config }
    }

    /// The same gain evaluated at another input.
    pub fn with_input(mut self, input: GainInput) -> Self {
        self.config.input = input;
        self
    }

    /// What the gain is evaluated at.
    #[inline]
    pub fn input(&self) -> GainInput {
        self.config.input
    }

    /// Whether the gain is constant.
    #[inline]
    pub fn is_constant(&self) -> bool {
        self.a == 0.0 || self.b == 0.0
    }

    /// `λ(x)` for `x ∈ [0, +∞]` (`λ(+∞) = λ∞`). A NaN `x` is [`Error::NonFinite`], a negative one
    /// [`Error::OutOfRange`] (the gain is a function of a norm), both naming `x`.
    #[inline]
    pub fn value(&self, x: f64) -> Result<f64> {
        check_gain_input("gain input x", x)?;
        if self.a == 0.0 || x == f64::INFINITY {
            return Ok(self.c);
        }
        Ok(self.a * libm::exp(-self.b * x) + self.c)
    }

    /// `λ` at this gain's input: `‖e1‖∞` of the vector `e1 = Ĵ⁺ e` the law scales
    /// ([`GainInput::VelocityInfNorm`]), or `error_norm = ‖s − s*‖` ([`GainInput::ErrorNorm`]). Every law
    /// (camera-space, joint-space, hybrid, position-based) evaluates its gain here.
    ///
    /// Errors: the input read is not finite and ≥ 0 (an `e1` with a NaN or ±∞ entry, whose `‖e1‖∞` would
    /// skip the NaN; an `error_norm` that is NaN, ±∞ or negative). The other input is not read.
    #[inline]
    pub fn evaluate<const N: usize>(&self, e1: &SVector<f64, N>, error_norm: f64) -> Result<f64> {
        match self.config.input {
            GainInput::VelocityInfNorm => {
                check_finite("gain input e1 = J⁺e (its ‖·‖∞)", e1.as_slice())?;
                self.value(e1.amax())
            }
            GainInput::ErrorNorm => {
                check_finite("gain input ‖s − s*‖", &[error_norm])?;
                check_gain_input("gain input ‖s − s*‖", error_norm)?;
                self.value(error_norm)
            }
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

impl From<Gain> for GainConfig {
    fn from(gain: Gain) -> Self {
        gain.config
    }
}

impl TryFrom<GainConfig> for Gain {
    type Error = Error;
    /// [`Gain::from_config`].
    fn try_from(config: GainConfig) -> Result<Self> {
        Gain::from_config(&config)
    }
}

/// A gain's input: not NaN and ≥ 0 (`+∞` is allowed: `λ(+∞) = λ∞`).
fn check_gain_input(input: &'static str, x: f64) -> Result<()> {
    if x.is_nan() {
        return Err(Error::NonFinite { input, value: x });
    }
    if !(x >= 0.0) {
        return Err(Error::OutOfRange { input, why: "must be ≥ 0 (the gain is evaluated at a norm)", value: x });
    }
    Ok(())
}

fn check_positive(input: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::OutOfRange { input, why: "must be finite and > 0", value })
    }
}
