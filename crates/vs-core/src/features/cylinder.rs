//! The two limb lines of a cylinder, `s = (ρ1, θ1, ρ2, θ2)` [CHA 93a] (Chaumette, Rives, Espiau 1993;
//! ViSP's `vpCylinder` + `vpFeatureBuilder::create(vpFeatureLine, vpCylinder, line)`).
//!
//! Each limb is the image of a generator of the cylinder along which the viewing rays are tangent to it.
//! Both generators lie in the polar plane of the optical centre, `X⊥ᵀX = |X⊥|² − R²` (`X⊥` the point of the
//! axis nearest to the optical centre), which gives each line's `1/Z` and so its interaction matrix [6.31].
// `!(x > y)` is used on purpose: it rejects NaN as well.

use super::line::Line;
use super::{Feature, write_rows, write_vec};
use crate::error::{Error, Result, check_finite};
use crate::math::{Interaction, Vec3, wrap_angle};
use nalgebra::Vector4;

/// The limbs of a cylinder (infinite, circular) seen from outside.
///
/// ```
/// # use vs_core::features::cylinder::Cylinder;
/// # use vs_core::math::Vec3;
/// // A vertical cylinder of radius 0.1 whose axis passes 1 m in front of the camera.
/// let c = Cylinder::new(&Vec3::new(0.0, 0.0, 1.0), &Vec3::y(), 0.1)?;
/// let [l1, l2] = c.limbs();
/// assert!((l1.rho().abs() - l2.rho().abs()).abs() < 1e-15); // symmetric limbs
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    lines: [Line; 2],
}

impl Cylinder {
    /// A cylinder of axis through `point_c` along `direction_c` (any non-zero length) and radius `R > 0`, in
    /// the camera frame. The limbs are numbered as ViSP's `vpCylinder::projection`: with `X⊥` the axis point
    /// nearest to the optical centre, `u` the unit direction and `k = R/√(|X⊥|² − R²)`, limb 1 lies in the
    /// plane through the optical centre of normal `k X⊥ − X⊥ × u`, limb 2 in that of normal `k X⊥ + X⊥ × u`;
    /// `θi = atan2(Ni_y, Ni_x)`, `ρi = −Ni_z / √(Ni_x² + Ni_y²)`.
    ///
    /// Errors: non-finite input, `R ≤ 0`, a zero direction, a camera inside or on the cylinder, a limb through
    /// or too close to the optical centre, a limb whose image is at infinity, a limb behind the camera
    /// ([`Error::Degenerate`] naming `"cylinder"`: the generator it is the image of has `Z ≤ 0` all along, as
    /// for an axis parallel to the image plane behind it; ViSP does not check).
    pub fn new(point_c: &Vec3, direction_c: &Vec3, radius: f64) -> Result<Self> {
        check_finite("cylinder axis point", point_c.as_slice())?;
        check_finite("cylinder axis direction", direction_c.as_slice())?;
        check_finite("cylinder radius", &[radius])?;
        if !(radius > 0.0) {
            return Err(Error::OutOfRange { input: "cylinder radius", why: "must be > 0", value: radius });
        }
        let norm = direction_c.norm();
        if !(norm > 0.0) {
            return Err(Error::Degenerate { input: "cylinder axis direction", why: "zero vector" });
        }
        let u = direction_c / norm;
        // vpCylinder::changeFrame: the axis point nearest to the origin, (I − uuᵀ) X.
        let x0 = point_c - u * u.dot(point_c);
        // vpCylinder::projection.
        let zero = u.dot(&x0);
        let s = x0.norm_squared() - radius * radius - zero * zero;
        if !(s > 0.0) {
            return Err(Error::Degenerate {
                input: "cylinder (point, radius)",
                why: "the camera must be outside the cylinder (|X⊥|² − R² > 0): no limb is seen from inside",
            });
        }
        let k = radius / libm::sqrt(s);
        let p = x0 - u * zero;
        let w = x0.cross(&u);
        // The plane of both limbs, A X + B Y + C Z + D = 0 as vpFeatureBuilder gives it: (−X⊥, s).
        let plane = [-p.x, -p.y, -p.z, s];
        let limb = |n: Vec3| -> Result<Line> {
            let e = libm::sqrt(n.x * n.x + n.y * n.y);
            if !(e > 1e-6 * n.norm()) {
                return Err(Error::Degenerate {
                    input: "cylinder",
                    why: "a limb lies in the plane Z = 0 through the optical centre: its image is at infinity",
                });
            }
            let behind = Error::Degenerate {
                input: "cylinder",
                why: "a limb is behind the camera: its generator has Z ≤ 0 all along (1/Z ≤ 0 along its image line)",
            };
            Line::from_plane_or(-n.z / e, libm::atan2(n.y, n.x), &plane, behind)
        };
        Ok(Self { lines: [limb(p * k - w)?, limb(p * k + w)?] })
    }

    /// The two limb lines (each with its own `s`, `L`).
    #[inline]
    pub fn limbs(&self) -> [Line; 2] {
        self.lines
    }

    /// `s = (ρ1, θ1, ρ2, θ2)`.
    #[inline]
    pub fn s(&self) -> Vector4<f64> {
        let [a, b] = &self.lines;
        Vector4::new(a.rho(), a.theta(), b.rho(), b.theta())
    }

    /// The two lines' matrices [6.31] stacked, `1/Z` from the plane of the limbs,
    /// `(A, B, C) = X⊥ / (|X⊥|² − R²)`.
    #[inline]
    pub fn interaction(&self) -> Interaction<4> {
        let mut l = Interaction::<4>::zeros();
        l.fixed_rows_mut::<2>(0).copy_from(&self.lines[0].interaction());
        l.fixed_rows_mut::<2>(2).copy_from(&self.lines[1].interaction());
        l
    }

    /// `s − s*`, both `θ` errors wrapped to `(−π, π]`.
    #[inline]
    pub fn error(&self, desired: &Cylinder) -> Vector4<f64> {
        let mut e = self.s() - desired.s();
        e[1] = wrap_angle(e[1]);
        e[3] = wrap_angle(e[3]);
        e
    }
}

impl Feature for Cylinder {
    fn name(&self) -> &'static str {
        "cylinder"
    }
    fn dim(&self) -> usize {
        4
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        write_vec(&self.s(), s);
        write_rows(&self.interaction(), l);
    }
    fn is_angle(&self, i: usize) -> bool {
        i == 1 || i == 3
    }
}
