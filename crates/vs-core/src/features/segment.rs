//! An image segment between two points: `(xc, yc, l, α)` and its normalized variant `(xc/l, yc/l, 1/l, α)`
//! (ViSP's `vpFeatureSegment`, after Chaumette's segment features).
// `!(x > y)` is used on purpose: it rejects NaN as well.

use super::{Feature, write_rows, write_vec};
use crate::error::{Error, Result, check_depth, check_finite};
use crate::math::{Interaction, Vec3, wrap_angle};
use nalgebra::Vector4;

/// Shortest segment accepted: below it `α` is undefined and `1/l` blows up.
const MIN_LENGTH: f64 = 1e-12;

/// A segment from image point 1 `(x1, y1)` at depth `Z1` to image point 2 `(x2, y2)` at depth `Z2`:
/// `s = (xc, yc, l, α)` with the midpoint `(xc, yc)`, the length `l` and `α = atan2(y1 − y2, x1 − x2)`
/// (the direction from point 2 to point 1, ViSP's convention).
///
/// ```
/// # use vs_core::features::segment::Segment;
/// let s = Segment::new(0.1, 0.0, 1.0, -0.1, 0.0, 1.0)?;
/// assert_eq!(s.s().as_slice(), &[0.0, 0.0, 0.2, 0.0]);
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    xc: f64,
    yc: f64,
    l: f64,
    alpha: f64,
    z1: f64,
    z2: f64,
}

impl Segment {
    /// From the two end points in normalized coordinates and their depths (ViSP's
    /// `vpFeatureSegment::buildFrom(x1, y1, Z1, x2, y2, Z2)`). Depths must be finite and > 0 and the
    /// points at least 1e-12 apart.
    pub fn new(x1: f64, y1: f64, z1: f64, x2: f64, y2: f64, z2: f64) -> Result<Self> {
        check_finite("segment end points (x1, y1, x2, y2)", &[x1, y1, x2, y2])?;
        check_depth("segment Z1", z1)?;
        check_depth("segment Z2", z2)?;
        let (dx, dy) = (x1 - x2, y1 - y2);
        let l = libm::sqrt(dx * dx + dy * dy);
        if !(l >= MIN_LENGTH) {
            return Err(Error::Degenerate {
                input: "segment end points",
                why: "they must be ≥ 1e-12 apart in the image (the orientation α is undefined otherwise)",
            });
        }
        let seg = Self { xc: (x1 + x2) / 2.0, yc: (y1 + y2) / 2.0, l, alpha: libm::atan2(dy, dx), z1, z2 };
        check_finite("segment s", seg.s().as_slice())?;
        check_finite("segment interaction matrix", seg.interaction().as_slice())?;
        Ok(seg)
    }

    /// The image of the 3-D segment between two points given in the camera frame.
    pub fn from_camera_points(p1_c: &Vec3, p2_c: &Vec3) -> Result<Self> {
        check_finite("segment 3-D point 1", p1_c.as_slice())?;
        check_finite("segment 3-D point 2", p2_c.as_slice())?;
        check_depth("segment Z1", p1_c.z)?;
        check_depth("segment Z2", p2_c.z)?;
        Self::new(p1_c.x / p1_c.z, p1_c.y / p1_c.z, p1_c.z, p2_c.x / p2_c.z, p2_c.y / p2_c.z, p2_c.z)
    }

    /// The midpoint `xc`.
    #[inline]
    pub fn xc(&self) -> f64 {
        self.xc
    }
    /// The midpoint `yc`.
    #[inline]
    pub fn yc(&self) -> f64 {
        self.yc
    }
    /// The length `l`.
    #[inline]
    pub fn length(&self) -> f64 {
        self.l
    }
    /// The orientation `α` (from point 2 to point 1).
    #[inline]
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
    /// The depths `(Z1, Z2)` of the end points.
    #[inline]
    pub fn depths(&self) -> (f64, f64) {
        (self.z1, self.z2)
    }

    /// `s = (xc, yc, l, α)`.
    #[inline]
    pub fn s(&self) -> Vector4<f64> {
        Vector4::new(self.xc, self.yc, self.l, self.alpha)
    }

    /// `λ1 = (Z1 − Z2)/(Z1 Z2)` and `λ2 = (Z1 + Z2)/(2 Z1 Z2)`, as ViSP.
    #[inline]
    fn lambdas(&self) -> (f64, f64) {
        let (z1, z2) = (self.z1, self.z2);
        ((z1 - z2) / (z1 * z2), (z1 + z2) / (2.0 * z1 * z2))
    }

    /// `L` as `vpFeatureSegment::interaction` codes it (`λ1`, `λ2` above; `c = cos α`, `s = sin α`):
    /// `L_xc = [−λ2, 0, λ2 xc − λ1 l c/4, xc yc + l² c s/4, −(1 + xc² + l² c²/4), yc]`,
    /// `L_yc = [0, −λ2, λ2 yc − λ1 l s/4, 1 + yc² + l² s²/4, −xc yc − l² c s/4, −xc]`,
    /// `L_l = [λ1 c, λ1 s, λ2 l − λ1 (xc c + yc s), l (xc c s + yc (1 + s²)), −l (xc (1 + c²) + yc c s), 0]`,
    /// `L_α = [−λ1 s/l, λ1 c/l, λ1 (xc s − yc c)/l, −xc s² + yc c s, xc c s − yc c², −1]`.
    #[rustfmt::skip]
    pub fn interaction(&self) -> Interaction<4> {
        let (l1, l2) = self.lambdas();
        let (xc, yc, l) = (self.xc, self.yc, self.l);
        let (s, c) = libm::sincos(self.alpha);
        Interaction::<4>::new(
            -l2, 0.0, l2 * xc - l1 * l * c / 4.0, xc * yc + l * l * c * s / 4.0, -(1.0 + xc * xc + l * l * c * c / 4.0), yc,
            0.0, -l2, l2 * yc - l1 * l * s / 4.0, 1.0 + yc * yc + l * l * s * s / 4.0, -xc * yc - l * l * c * s / 4.0, -xc,
            l1 * c, l1 * s, l2 * l - l1 * (xc * c + yc * s), l * (xc * c * s + yc * (1.0 + s * s)),
            -l * (xc * (1.0 + c * c) + yc * c * s), 0.0,
            -l1 * s / l, l1 * c / l, l1 * (xc * s - yc * c) / l, -xc * s * s + yc * c * s, xc * c * s - yc * c * c, -1.0,
        )
    }

    /// `s − s*`, the `α` error wrapped to `(−π, π]` (ViSP wraps to `[−π, π]`).
    #[inline]
    pub fn error(&self, desired: &Segment) -> Vector4<f64> {
        let mut e = self.s() - desired.s();
        e[3] = wrap_angle(e[3]);
        e
    }
}

impl Feature for Segment {
    fn name(&self) -> &'static str {
        "segment"
    }
    fn dim(&self) -> usize {
        4
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        write_vec(&self.s(), s);
        write_rows(&self.interaction(), l);
    }
    fn is_angle(&self, i: usize) -> bool {
        i == 3
    }
}

/// The normalized segment `s = (xn, yn, ln, α) = (xc/l, yc/l, 1/l, α)` (ViSP's
/// `vpFeatureSegment(true)`), better decoupled than [`Segment`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalizedSegment {
    seg: Segment,
}

impl NormalizedSegment {
    /// From the two end points and their depths, as [`Segment::new`].
    pub fn new(x1: f64, y1: f64, z1: f64, x2: f64, y2: f64, z2: f64) -> Result<Self> {
        Self::from_segment(&Segment::new(x1, y1, z1, x2, y2, z2)?)
    }

    /// The image of the 3-D segment between two points given in the camera frame.
    pub fn from_camera_points(p1_c: &Vec3, p2_c: &Vec3) -> Result<Self> {
        Self::from_segment(&Segment::from_camera_points(p1_c, p2_c)?)
    }

    /// The normalized form of a segment.
    pub fn from_segment(seg: &Segment) -> Result<Self> {
        let n = Self { seg: *seg };
        check_finite("normalized segment s", n.s().as_slice())?;
        check_finite("normalized segment interaction matrix", n.interaction().as_slice())?;
        Ok(n)
    }

    /// The underlying segment `(xc, yc, l, α)`.
    #[inline]
    pub fn segment(&self) -> &Segment {
        &self.seg
    }

    /// `s = (xc/l, yc/l, 1/l, α)`.
    #[inline]
    pub fn s(&self) -> Vector4<f64> {
        let g = &self.seg;
        Vector4::new(g.xc / g.l, g.yc / g.l, 1.0 / g.l, g.alpha)
    }

    /// `L` as `vpFeatureSegment::interaction` codes it for `normalized = true` (`λ = −λ1 ln`,
    /// `1/Zn = λ2 ln`, `xα = xn c + yn s`):
    /// `L_xn = [−1/Zn + λ xn c, λ xn s, λ1 (xn xα − c/4), c s/(4 ln) − xn xα s/ln, −ln (1 + c²/(4 ln²)) + xn xα c/ln, yn]`,
    /// `L_yn = [λ yn c, −1/Zn + λ yn s, λ1 (yn xα − s/4), ln (1 + s²/(4 ln²)) − yn xα s/ln, −c s/(4 ln) + yn xα c/ln, −xn]`,
    /// `L_ln = [λ ln c, λ ln s, −(1/Zn + λ xα), −yn − xα s, xn + xα c, 0]`,
    /// `L_α = [−λ1 s ln, λ1 c ln, λ1 (xn s − yn c), (−xn s² + yn c s)/ln, (xn c s − yn c²)/ln, −1]`.
    #[rustfmt::skip]
    pub fn interaction(&self) -> Interaction<4> {
        let (l1, l2) = self.seg.lambdas();
        let sv = self.s();
        let (xn, yn, ln) = (sv[0], sv[1], sv[2]);
        let (s, c) = libm::sincos(self.seg.alpha);
        let lambda = -l1 * ln;
        let zn_inv = l2 * ln;
        let (lc, ls) = (c / ln, s / ln);
        let xa = xn * c + yn * s;
        let (lnc, lns) = (c * ln, s * ln);
        Interaction::<4>::new(
            -zn_inv + lambda * xn * c, lambda * xn * s, l1 * (xn * xa - c / 4.0),
            s * c / 4.0 / ln - xn * xa * s / ln, -ln * (1.0 + lc * lc / 4.0) + xn * xa * c / ln, yn,
            lambda * yn * c, -zn_inv + lambda * yn * s, l1 * (yn * xa - s / 4.0),
            ln * (1.0 + ls * ls / 4.0) - yn * xa * s / ln, -s * c / 4.0 / ln + yn * xa * c / ln, -xn,
            lambda * lnc, lambda * lns, -(zn_inv + lambda * xa), -yn - xa * s, xn + xa * c, 0.0,
            -l1 * s * ln, l1 * c * ln, l1 * (xn * s - yn * c),
            (-xn * s * s + yn * c * s) / ln, (xn * c * s - yn * c * c) / ln, -1.0,
        )
    }

    /// `s − s*`, the `α` error wrapped to `(−π, π]`.
    #[inline]
    pub fn error(&self, desired: &NormalizedSegment) -> Vector4<f64> {
        let mut e = self.s() - desired.s();
        e[3] = wrap_angle(e[3]);
        e
    }
}

impl Feature for NormalizedSegment {
    fn name(&self) -> &'static str {
        "normalized segment"
    }
    fn dim(&self) -> usize {
        4
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        write_vec(&self.s(), s);
        write_rows(&self.interaction(), l);
    }
    fn is_angle(&self, i: usize) -> bool {
        i == 3
    }
}
