//! A range (proximity) sensor measuring the distance to a surface along its axis [6.103]–[6.105].

use super::{Feature, write_rows};
use crate::error::{Error, Result, check_finite};
use crate::math::{Interaction, Vec3};

/// The distance `d` read by a range sensor rigidly attached to the camera frame: origin `p`, unit axis `a`
/// (both in the camera frame), hitting a surface of unit normal `n` at `X = p + d a`.
///
/// With the surface locally its tangent plane, `ḋ = −(nᵀv + (X × n)ᵀω) / (nᵀa)`. For a sensor at the
/// camera origin along `z` this is [6.103]; an offset origin gives [6.104]–[6.105].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    d: f64,
    l: Interaction<1>,
}

impl Range {
    /// A reading `d ≥ 0` of a sensor at `origin_c` along `axis_c` (normalised here) on a surface of normal
    /// `normal_c` (normalised here). The axis must not be parallel to the surface (`|nᵀa| > 1e-9`).
    pub fn new(d: f64, origin_c: &Vec3, axis_c: &Vec3, normal_c: &Vec3) -> Result<Self> {
        check_finite("range d", &[d])?;
        check_finite("sensor origin", origin_c.as_slice())?;
        check_finite("sensor axis", axis_c.as_slice())?;
        check_finite("surface normal", normal_c.as_slice())?;
        if d < 0.0 {
            return Err(Error::OutOfRange { input: "range d", why: "must be ≥ 0", value: d });
        }
        let (na, nn) = (axis_c.norm(), normal_c.norm());
        if na < 1e-12 {
            return Err(Error::Degenerate { input: "sensor axis", why: "zero vector" });
        }
        if nn < 1e-12 {
            return Err(Error::Degenerate { input: "surface normal", why: "zero vector" });
        }
        let (a, n) = (axis_c / na, normal_c / nn);
        let cos = n.dot(&a);
        if cos.abs() <= 1e-9 {
            return Err(Error::Degenerate { input: "range sensor", why: "axis parallel to the surface" });
        }
        let x = origin_c + d * a;
        let w = x.cross(&n);
        let k = -1.0 / cos;
        let l = Interaction::<1>::new(k * n.x, k * n.y, k * n.z, k * w.x, k * w.y, k * w.z);
        Ok(Self { d, l })
    }

    /// A sensor at the camera origin along the optical axis [6.103].
    pub fn along_optical_axis(d: f64, normal_c: &Vec3) -> Result<Self> {
        Self::new(d, &Vec3::zeros(), &Vec3::z(), normal_c)
    }

    /// The desired reading `d*`.
    pub fn desired(d: f64) -> Result<Self> {
        check_finite("desired range d*", &[d])?;
        Ok(Self { d, l: Interaction::<1>::zeros() })
    }

    /// `s = d`.
    #[inline]
    pub fn s(&self) -> f64 {
        self.d
    }
    /// `L_d` (1×6).
    #[inline]
    pub fn interaction(&self) -> Interaction<1> {
        self.l
    }
    /// `s − s*`.
    #[inline]
    pub fn error(&self, desired: &Range) -> f64 {
        self.d - desired.d
    }
}

impl Feature for Range {
    fn name(&self) -> &'static str {
        "range"
    }
    fn dim(&self) -> usize {
        1
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        s[0] = self.d;
        write_rows(&self.l, l);
    }
}
