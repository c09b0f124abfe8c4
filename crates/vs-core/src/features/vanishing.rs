//! The vanishing point of parallel 3-D lines (ViSP 3.5's `vpFeatureVanishingPoint`): five slots
//! `s = (x, y, 1/ρ, atan(1/ρ), α)` — the image point `(x, y)` and its polar form, `x = cos α / (1/ρ)`,
//! `y = sin α / (1/ρ)`. A point at infinity in the scene, so only the rotation moves it: the translational
//! columns of `L` are zero. Select the slots you servo on with the stack's `Select` (ViSP's select bits
//! 1, 2, 4, 8, 16; its records use all five, `select = 31`).
// `!(x > y)` is used on purpose: it rejects NaN as well.

use super::line::Line;
use super::{Feature, write_rows, write_vec};
use crate::error::{Error, Result, check_finite};
use crate::math::{Interaction, Vec3, wrap_angle};
use core::f64::consts::PI;
use nalgebra::SVector;

/// Smallest distance of the vanishing point from the image centre, where `1/ρ` and `α` are undefined.
const MIN_RHO: f64 = 1e-6;
/// Smallest angle between the two image lines (mod π), ViSP's bound for parallel image lines.
const MIN_ANGLE: f64 = 1e-4;

/// A vanishing point `(x, y, 1/ρ, atan(1/ρ), α)`.
///
/// ```
/// # use vs_core::features::vanishing::VanishingPoint;
/// // The lines x = 0.5 (ρ = 0.5, θ = 0) and y = 0.5 (ρ = 0.5, θ = π/2) meet at (0.5, 0.5).
/// let v = VanishingPoint::from_line_params(0.5, 0.0, 0.5, core::f64::consts::FRAC_PI_2)?;
/// assert!((v.x() - 0.5).abs() < 1e-15 && (v.y() - 0.5).abs() < 1e-15);
/// assert!((v.inv_rho() + 2f64.sqrt()).abs() < 1e-14); // signed: sin(θ1 − θ2) < 0 here
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VanishingPoint {
    x: f64,
    y: f64,
    inv_rho: f64,
    atan_inv_rho: f64,
    alpha: f64,
}

impl VanishingPoint {
    /// The intersection of the image lines `(ρ1, θ1)` and `(ρ2, θ2)`, as ViSP's
    /// `vpFeatureBuilder::create(vpFeatureVanishingPoint, vpFeatureLine, vpFeatureLine, select)` computes it
    /// for `(x, y)` and for `(1/ρ, α)`:
    /// `1/ρ = sin(θ1 − θ2)/√(ρ1² + ρ2² − 2ρ1ρ2 cos(θ1 − θ2))` — **signed**, the sign depends on the order of
    /// the lines — and `α = atan2(ρ1 cos θ2 − ρ2 cos θ1, ρ2 sin θ1 − ρ1 sin θ2)`, so that
    /// `(x, y) = (cos α, sin α)/(1/ρ)` always. ViSP never fills `atan(1/ρ)`; here it is `atan(1/ρ)`.
    ///
    /// Errors: non-finite input, lines parallel in the image (`|θ1 − θ2| mod π < 1e-4`, ViSP's bound), a
    /// vanishing point within 1e-6 of the image centre (`1/ρ` undefined).
    pub fn from_line_params(rho1: f64, theta1: f64, rho2: f64, theta2: f64) -> Result<Self> {
        check_finite("vanishing point lines (ρ1, θ1, ρ2, θ2)", &[rho1, theta1, rho2, theta2])?;
        let diff = theta1 - theta2;
        let dw = wrap_angle(diff).abs();
        if dw < MIN_ANGLE || PI - dw < MIN_ANGLE {
            return Err(Error::Degenerate {
                input: "vanishing point lines",
                why: "parallel in the image (|θ1 − θ2| mod π < 1e-4): no vanishing point",
            });
        }
        let (s1, c1) = libm::sincos(theta1);
        let (s2, c2) = libm::sincos(theta2);
        // vpFeatureBuilder, (x, y) branch (l = line 1, r = line 2).
        let y = (rho2 * c1 - rho1 * c2) / (-s1 * c2 + s2 * c1);
        let x = (rho2 * s1 - rho1 * s2) / (-c1 * s2 + c2 * s1);
        let r = libm::sqrt(x * x + y * y);
        check_rho(r)?;
        // vpFeatureBuilder, (1/ρ, α) branch.
        let denom = libm::sqrt(rho1 * rho1 + rho2 * rho2 - 2.0 * rho1 * rho2 * libm::cos(diff));
        let inv_rho = libm::sin(diff) / denom;
        let alpha = libm::atan2(rho1 * c2 - rho2 * c1, rho2 * s1 - rho1 * s2);
        Self::checked(Self { x, y, inv_rho, atan_inv_rho: libm::atan(inv_rho), alpha })
    }

    /// The intersection of two image lines (only their `(ρ, θ)` are used), see
    /// [`VanishingPoint::from_line_params`].
    pub fn from_lines(l1: &Line, l2: &Line) -> Result<Self> {
        Self::from_line_params(l1.rho(), l1.theta(), l2.rho(), l2.theta())
    }

    /// From the image point `(x, y)` (ViSP's `vpFeatureBuilder::create(vpFeatureVanishingPoint, vpPoint)`):
    /// `1/ρ = 1/√(x² + y²) > 0`, `α = atan2(y, x)`. The point must be ≥ 1e-6 from the image centre.
    pub fn from_image_point(x: f64, y: f64) -> Result<Self> {
        check_finite("vanishing point (x, y)", &[x, y])?;
        let r = libm::sqrt(x * x + y * y);
        check_rho(r)?;
        let inv_rho = 1.0 / r;
        Self::checked(Self { x, y, inv_rho, atan_inv_rho: libm::atan(inv_rho), alpha: libm::atan2(y, x) })
    }

    /// The vanishing point of the 3-D direction `d` (camera frame; `d` and `−d` give the same point):
    /// `(x, y) = (d_x, d_y)/d_z`, then as [`VanishingPoint::from_image_point`]. `d` must not be parallel to
    /// the image plane (`|d_z| > 1e-12 ‖d‖`).
    pub fn from_direction(d_c: &Vec3) -> Result<Self> {
        check_finite("vanishing direction", d_c.as_slice())?;
        if !(d_c.z.abs() > 1e-12 * d_c.norm()) {
            return Err(Error::Degenerate {
                input: "vanishing direction",
                why: "parallel to the image plane: its vanishing point is at infinity",
            });
        }
        Self::from_image_point(d_c.x / d_c.z, d_c.y / d_c.z)
    }

    fn checked(self) -> Result<Self> {
        check_finite("vanishing point s", self.s().as_slice())?;
        check_finite("vanishing point interaction matrix", self.interaction().as_slice())?;
        Ok(self)
    }

    /// `x`.
    #[inline]
    pub fn x(&self) -> f64 {
        self.x
    }
    /// `y`.
    #[inline]
    pub fn y(&self) -> f64 {
        self.y
    }
    /// `1/ρ` (signed when built from two lines).
    #[inline]
    pub fn inv_rho(&self) -> f64 {
        self.inv_rho
    }
    /// `atan(1/ρ)`.
    #[inline]
    pub fn atan_inv_rho(&self) -> f64 {
        self.atan_inv_rho
    }
    /// `α`.
    #[inline]
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// `s = (x, y, 1/ρ, atan(1/ρ), α)`.
    #[inline]
    pub fn s(&self) -> SVector<f64, 5> {
        SVector::<f64, 5>::new(self.x, self.y, self.inv_rho, self.atan_inv_rho, self.alpha)
    }

    /// `L` (ViSP 3.5's `vpFeatureVanishingPoint::interaction`), zero translational columns; with
    /// `c = cos α`, `s = sin α`, `u = 1/ρ`:
    /// `L_x = [0, 0, 0, x y, −(1 + x²), y]`, `L_y = [0, 0, 0, 1 + y², −x y, −x]`,
    /// `L_u = [0, 0, 0, −(1 + u²) s, (1 + u²) c, 0]`, `L_atan u = [0, 0, 0, −s, c, 0]`,
    /// `L_α = [0, 0, 0, u c, u s, −1]`.
    #[rustfmt::skip]
    pub fn interaction(&self) -> Interaction<5> {
        let (x, y, u) = (self.x, self.y, self.inv_rho);
        let (s, c) = libm::sincos(self.alpha);
        let u2 = 1.0 + u * u;
        Interaction::<5>::new(
            0.0, 0.0, 0.0, x * y, -(1.0 + x * x), y,
            0.0, 0.0, 0.0, 1.0 + y * y, -x * y, -x,
            0.0, 0.0, 0.0, -u2 * s, u2 * c, 0.0,
            0.0, 0.0, 0.0, -s, c, 0.0,
            0.0, 0.0, 0.0, c * u, s * u, -1.0,
        )
    }

    /// `s − s*`, the `α` error wrapped to `(−π, π]` (ViSP adds or subtracts 2π once).
    #[inline]
    pub fn error(&self, desired: &VanishingPoint) -> SVector<f64, 5> {
        let mut e = self.s() - desired.s();
        e[4] = wrap_angle(e[4]);
        e
    }
}

impl Feature for VanishingPoint {
    fn name(&self) -> &'static str {
        "vanishing point"
    }
    fn dim(&self) -> usize {
        5
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        write_vec(&self.s(), s);
        write_rows(&self.interaction(), l);
    }
    fn is_angle(&self, i: usize) -> bool {
        i == 4
    }
}

fn check_rho(r: f64) -> Result<()> {
    if r >= MIN_RHO {
        Ok(())
    } else {
        Err(Error::OutOfRange {
            input: "vanishing point distance to the image centre ρ",
            why: "must be ≥ 1e-6 (1/ρ and α are undefined at the centre)",
            value: r,
        })
    }
}
