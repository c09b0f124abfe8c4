//! The image point: normalized `(x, y)` [6.16], in pixels [6.17]–[6.19], and the zoom column [6.20].

use super::{Feature, write_rows, write_vec};
use crate::error::{Error, Result, check_depth, check_finite};
use crate::intrinsics::Intrinsics;
use crate::math::{Interaction, Vec2, Vec3};

/// An image point in normalized coordinates `x = X/Z`, `y = Y/Z` with its depth `Z` (ViSP's `vpFeaturePoint`).
///
/// ```
/// # use vs_core::features::point::Point;
/// let p = Point::new(0.1, -0.2, 0.5)?;
/// let l = p.interaction();
/// assert_eq!(l[(0, 0)], -2.0); // −1/Z
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    x: f64,
    y: f64,
    z: f64,
}

impl Point {
    /// A point from its normalized coordinates and depth; `Z` must be finite and > 0.
    #[inline]
    pub fn new(x: f64, y: f64, z: f64) -> Result<Self> {
        check_finite("point (x, y)", &[x, y])?;
        check_depth("Z", z)?;
        // Every entry of L [6.11] is finite: x², xy, 1 + x² and x/Z, 1/Z (a subnormal Z or a huge x overflow).
        let m = x.abs().max(y.abs()).max(1.0);
        if !(m * m).is_finite() {
            return Err(Error::NonFinite { input: "point (x, y): x² in L", value: m * m });
        }
        // `m · (1/Z)` bounds `x/Z`, `y/Z` and `1/Z` as `write` computes them (`x · (1/Z)`).
        if !(m * (1.0 / z)).is_finite() {
            return Err(Error::Degenerate { input: "Z", why: "the point is on the image plane: x/Z overflows in L" });
        }
        Ok(Self { x, y, z })
    }

    /// The image of a 3-D point given in the camera frame.
    #[inline]
    pub fn from_camera_point(p_c: &Vec3) -> Result<Self> {
        check_finite("3-D point", p_c.as_slice())?;
        check_depth("Z", p_c.z)?;
        Self::new(p_c.x / p_c.z, p_c.y / p_c.z, p_c.z)
    }

    /// A point from a pixel measurement, converted with `cam` (ViSP's `vpFeatureBuilder::create` + `set_Z`).
    pub fn from_pixel(u: f64, v: f64, cam: &Intrinsics, z: f64) -> Result<Self> {
        check_finite("pixel (u, v)", &[u, v])?;
        let n = cam.to_normalized(u, v);
        Self::new(n.x, n.y, z)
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
    /// Depth `Z` used by the interaction matrix.
    #[inline]
    pub fn depth(&self) -> f64 {
        self.z
    }

    /// `s = (x, y)`.
    #[inline]
    pub fn s(&self) -> Vec2 {
        Vec2::new(self.x, self.y)
    }

    /// `L_x` [6.16]:
    /// `[−1/Z, 0, x/Z, xy, −(1+x²), y; 0, −1/Z, y/Z, 1+y², −xy, −x]`.
    #[inline]
    pub fn interaction(&self) -> Interaction<2> {
        let rows = self.rows();
        Interaction::<2>::from_fn(|i, j| rows[i][j])
    }

    /// The two rows of [`Point::interaction`] [6.16].
    #[inline]
    fn rows(&self) -> [[f64; 6]; 2] {
        let (x, y) = (self.x, self.y);
        let iz = 1.0 / self.z;
        [[-iz, 0.0, x * iz, x * y, -(1.0 + x * x), y], [0.0, -iz, y * iz, 1.0 + y * y, -x * y, -x]]
    }

    /// `s − s*`.
    #[inline]
    pub fn error(&self, desired: &Point) -> Vec2 {
        self.s() - desired.s()
    }
}

impl Feature for Point {
    #[inline]
    fn name(&self) -> &'static str {
        "point"
    }
    #[inline]
    fn dim(&self) -> usize {
        2
    }
    #[inline]
    fn writes_finite(&self) -> bool {
        // `Point::new` checked x, y, Z and that x², xy, 1 + x² and x/Z (as computed here) are finite.
        true
    }
    #[inline]
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        if let ([sx, sy, ..], [lx, ly, ..]) = (s, l) {
            (*sx, *sy) = (self.x, self.y);
            [*lx, *ly] = self.rows();
        }
    }
}

/// An image point in pixels `(u, v)` [6.17]: `L_u = diag(px, py) L_x` [6.19] (ViSP has no pixel-space
/// point feature; its `vpFeaturePoint` built from pixels stays in normalized coordinates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PixelPoint {
    point: Point,
    cam: Intrinsics,
}

impl PixelPoint {
    /// A pixel point `(u, v)` of depth `Z` seen through `cam`.
    pub fn new(u: f64, v: f64, cam: &Intrinsics, z: f64) -> Result<Self> {
        Ok(Self { point: Point::from_pixel(u, v, cam, z)?, cam: *cam })
    }

    /// The pixel image of a normalized point.
    pub fn from_point(point: &Point, cam: &Intrinsics) -> Self {
        Self { point: *point, cam: *cam }
    }

    /// The same point in normalized coordinates.
    pub fn point(&self) -> &Point {
        &self.point
    }

    /// `s = (u, v)` [6.17].
    #[inline]
    pub fn s(&self) -> Vec2 {
        self.cam.to_pixel(self.point.x, self.point.y)
    }

    /// `L_u = [px 0; 0 py] L_x` [6.19].
    #[inline]
    pub fn interaction(&self) -> Interaction<2> {
        let mut l = self.point.interaction();
        l.row_mut(0).scale_mut(self.cam.px);
        l.row_mut(1).scale_mut(self.cam.py);
        l
    }

    /// The extra column of a zoom [6.20]: `(u̇, v̇)` per unit rate of the focal length `f`, when
    /// `px = f/l_x` and `py = f/l_y` scale together: `((u − u0)/f, (v − v0)/f)`.
    /// `f` must be finite and > 0.
    pub fn zoom_column(&self, focal_length: f64) -> Result<Vec2> {
        if !(focal_length.is_finite() && focal_length > 0.0) {
            return Err(crate::Error::OutOfRange {
                input: "focal length",
                why: "must be finite and > 0",
                value: focal_length,
            });
        }
        let s = self.s();
        Ok(Vec2::new((s.x - self.cam.u0) / focal_length, (s.y - self.cam.v0) / focal_length))
    }

    /// `s − s*` in pixels.
    #[inline]
    pub fn error(&self, desired: &PixelPoint) -> Vec2 {
        self.s() - desired.s()
    }
}

impl Feature for PixelPoint {
    fn name(&self) -> &'static str {
        "pixel point"
    }
    fn dim(&self) -> usize {
        2
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        write_vec(&self.s(), s);
        write_rows(&self.interaction(), l);
    }
}
