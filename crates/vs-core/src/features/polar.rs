//! An image point in polar coordinates, `s = (ρ, θ)` with `x = ρ cos θ`, `y = ρ sin θ` (ViSP's
//! `vpFeaturePointPolar`; Iwatsuki & Okiyama 2002).
// `!(x > y)` is used on purpose: it rejects NaN as well.

use super::{Feature, write_rows, write_vec};
use crate::error::{Error, Result, check_depth, check_finite};
use crate::math::{Interaction, Vec2, Vec3, wrap_angle};

/// Smallest `ρ`: `θ` is undefined at the image centre and `L_θ` has `1/ρ` terms (ViSP's bound).
const MIN_RHO: f64 = 1e-6;

/// A point `(ρ, θ)` of depth `Z`.
///
/// ```
/// # use vs_core::features::polar::PointPolar;
/// let p = PointPolar::from_point(0.0, 0.2, 1.0)?;
/// assert!((p.rho() - 0.2).abs() < 1e-15 && (p.theta() - core::f64::consts::FRAC_PI_2).abs() < 1e-15);
/// assert!(PointPolar::from_point(0.0, 0.0, 1.0).is_err()); // θ undefined at the centre
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointPolar {
    rho: f64,
    theta: f64,
    z: f64,
}

impl PointPolar {
    /// From `(ρ, θ)` and the depth `Z` (ViSP's `buildFrom(ρ, θ, Z)`): `ρ ≥ 1e-6` (ViSP also accepts a
    /// negative `ρ ≤ −1e-6`; write it as `(−ρ, θ + π)` here), `θ` finite (kept as given), `Z > 0`.
    pub fn new(rho: f64, theta: f64, z: f64) -> Result<Self> {
        check_finite("polar point (ρ, θ)", &[rho, theta])?;
        check_depth("Z", z)?;
        if !(rho >= MIN_RHO) {
            return Err(Error::OutOfRange {
                input: "polar point ρ",
                why: "must be ≥ 1e-6 (θ is undefined at the image centre)",
                value: rho,
            });
        }
        let p = Self { rho, theta, z };
        check_finite("polar point interaction matrix", p.interaction().as_slice())?;
        Ok(p)
    }

    /// From normalized coordinates `(x, y)` and the depth (as ViSP's `vpFeatureBuilder` from a `vpPoint`):
    /// `ρ = √(x² + y²)`, `θ = atan2(y, x)`.
    pub fn from_point(x: f64, y: f64, z: f64) -> Result<Self> {
        check_finite("point (x, y)", &[x, y])?;
        Self::new(libm::sqrt(x * x + y * y), libm::atan2(y, x), z)
    }

    /// The image of a 3-D point in the camera frame.
    pub fn from_camera_point(p_c: &Vec3) -> Result<Self> {
        check_finite("3-D point", p_c.as_slice())?;
        check_depth("Z", p_c.z)?;
        Self::from_point(p_c.x / p_c.z, p_c.y / p_c.z, p_c.z)
    }

    /// `ρ`.
    #[inline]
    pub fn rho(&self) -> f64 {
        self.rho
    }
    /// `θ`.
    #[inline]
    pub fn theta(&self) -> f64 {
        self.theta
    }
    /// The depth `Z`.
    #[inline]
    pub fn depth(&self) -> f64 {
        self.z
    }

    /// `s = (ρ, θ)`.
    #[inline]
    pub fn s(&self) -> Vec2 {
        Vec2::new(self.rho, self.theta)
    }

    /// `Lρ = [−c/Z, −s/Z, ρ/Z, (1+ρ²) s, −(1+ρ²) c, 0]`,
    /// `Lθ = [s/(ρZ), −c/(ρZ), 0, c/ρ, s/ρ, −1]` (`c = cos θ`, `s = sin θ`).
    #[inline]
    pub fn interaction(&self) -> Interaction<2> {
        let (rho, z) = (self.rho, self.z);
        let (s, c) = libm::sincos(self.theta);
        let r2 = 1.0 + rho * rho;
        let rz = rho * z;
        Interaction::<2>::new(
            -c / z,
            -s / z,
            rho / z,
            r2 * s,
            -r2 * c,
            0.0,
            s / rz,
            -c / rz,
            0.0,
            c / rho,
            s / rho,
            -1.0,
        )
    }

    /// `s − s*`, the `θ` error wrapped to `(−π, π]` (ViSP wraps to `[−π, π]`).
    #[inline]
    pub fn error(&self, desired: &PointPolar) -> Vec2 {
        Vec2::new(self.rho - desired.rho, wrap_angle(self.theta - desired.theta))
    }
}

impl Feature for PointPolar {
    fn name(&self) -> &'static str {
        "polar point"
    }
    fn dim(&self) -> usize {
        2
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        write_vec(&self.s(), s);
        write_rows(&self.interaction(), l);
    }
    fn is_angle(&self, i: usize) -> bool {
        i == 1
    }
}
