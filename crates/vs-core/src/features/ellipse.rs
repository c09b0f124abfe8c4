//! An image ellipse as `s = (xc, yc, n20, n11, n02)`: its centre and its centred second-order moments
//! normalised by the area, `n_ij = μ_ij / a` (ViSP 3.5's `vpFeatureEllipse`), with the interaction matrix of
//! Chaumette 2004 (T-RO, "Image moments: a general and useful set of features for visual servoing",
//! eqs. 14 and 26).
//!
//! The ellipse is built exactly from the 3-D geometry — the image of a circle ([`Ellipse::from_circle`]) or
//! of a sphere ([`Ellipse::from_sphere`]) — through the conic of its projection cone. Convention: the
//! `n_ij` are ¼ of the parameters of Chaumette's 1990 thesis, and ViSP's deprecated `getMu20`... names
//! mean these same `n_ij`.
// `!(x > y)` is used on purpose: it rejects NaN as well.

use super::{Feature, write_rows, write_vec};
use crate::error::{Error, Result, check_finite};
use crate::math::{Interaction, Mat3, Vec2, Vec3};
use nalgebra::SVector;

/// An image ellipse `(xc, yc, n20, n11, n02)` with the plane `1/Z = A x + B y + C` of the 3-D contour it is
/// the image of (for a sphere, the plane of its limb circle).
///
/// ```
/// # use vs_core::features::ellipse::Ellipse;
/// # use vs_core::math::Vec3;
/// // A circle of radius 0.1 facing the camera at 1 m: a circle of radius 0.1, n20 = n02 = r²/4.
/// let e = Ellipse::from_circle(&Vec3::new(0.0, 0.0, 1.0), &Vec3::z(), 0.1)?;
/// assert!((e.s()[2] - 0.0025).abs() < 1e-15 && e.s()[3].abs() < 1e-15);
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipse {
    xc: f64,
    yc: f64,
    n20: f64,
    n11: f64,
    n02: f64,
    a: f64,
    b: f64,
    c: f64,
}

impl Ellipse {
    /// From its centre, normalized centred moments and the plane `(A, B, C)` of `1/Z = A x + B y + C`
    /// (ViSP's `vpFeatureEllipse::buildFrom(x, y, n20, n11, n02, A, B, C)`).
    ///
    /// The moments must be those of a (possibly flat) ellipse: `n20 ≥ 0`, `n02 ≥ 0`, `n20 n02 ≥ n11²`; the
    /// centre must be in front of the camera: `A xc + B yc + C > 0` (ViSP checks neither).
    pub fn new(xc: f64, yc: f64, n20: f64, n11: f64, n02: f64, plane_inv_depth: &Vec3) -> Result<Self> {
        check_finite("ellipse (xc, yc, n20, n11, n02)", &[xc, yc, n20, n11, n02])?;
        check_finite("ellipse plane (A, B, C) of 1/Z = Ax + By + C", plane_inv_depth.as_slice())?;
        if !(n20 >= 0.0 && n02 >= 0.0 && n20 * n02 >= n11 * n11) {
            return Err(Error::OutOfRange {
                input: "ellipse moments (n20, n11, n02)",
                why: "must be the moments of an ellipse: n20 ≥ 0, n02 ≥ 0, n20 n02 − n11² ≥ 0 (the value shown)",
                value: n20 * n02 - n11 * n11,
            });
        }
        let (a, b, c) = (plane_inv_depth.x, plane_inv_depth.y, plane_inv_depth.z);
        let z_inv = a * xc + b * yc + c;
        if !(z_inv > 0.0) {
            return Err(Error::NonPositiveDepth {
                input: "Z at the ellipse centre, 1/(A xc + B yc + C)",
                value: 1.0 / z_inv,
            });
        }
        let e = Self { xc, yc, n20, n11, n02, a, b, c };
        check_finite("ellipse interaction matrix", e.interaction().as_slice())?;
        Ok(e)
    }

    /// The image of a circle of centre `X0`, normal `n` (any non-zero length) and radius `R > 0`, all in the
    /// camera frame (ViSP's `vpCircle` + `vpFeatureBuilder::create`), with the plane of the circle
    /// `(A, B, C) = n / (n·X0)`.
    ///
    /// The image is computed exactly from the cone through the circle, `d²|m|² − 2d (X0·m)(n·m) +
    /// (|X0|² − R²)(n·m)² = 0` for `m = (x, y, 1)`, `d = n·X0`, `n` unit.
    ///
    /// Errors: non-finite input, `R ≤ 0`, a zero normal, a circle not entirely in front of the camera
    /// (`NonPositiveDepth` with its lowest depth), a circle whose plane contains the optical centre (its image
    /// is a segment).
    pub fn from_circle(centre_c: &Vec3, normal_c: &Vec3, radius: f64) -> Result<Self> {
        check_finite("circle centre", centre_c.as_slice())?;
        check_finite("circle normal", normal_c.as_slice())?;
        check_radius("circle radius", radius)?;
        let norm = normal_c.norm();
        if !(norm > 0.0) {
            return Err(Error::Degenerate { input: "circle normal", why: "zero vector" });
        }
        let n = normal_c / norm;
        let lowest = centre_c.z - radius * libm::sqrt((1.0 - n.z * n.z).max(0.0));
        if !(lowest > 0.0) {
            return Err(Error::NonPositiveDepth { input: "lowest depth of the circle", value: lowest });
        }
        let d = n.dot(centre_c);
        if !(d.abs() > 1e-12 * centre_c.norm()) {
            return Err(Error::Degenerate {
                input: "circle",
                why: "its plane passes through the optical centre: its image is a segment",
            });
        }
        let k = centre_c.norm_squared() - radius * radius;
        let q = Mat3::identity() * (d * d) - (centre_c * n.transpose() + n * centre_c.transpose()) * d
            + n * n.transpose() * k;
        Self::from_conic(&q, &(n / d), "circle")
    }

    /// The image of a sphere of centre `X0` and radius `R > 0` in the camera frame (ViSP's `vpSphere` +
    /// `vpFeatureBuilder::create`), with the plane of its limb circle `(A, B, C) = X0 / (|X0|² − R²)`.
    ///
    /// The image is computed exactly from the tangent cone `(X0·m)² = (|X0|² − R²)|m|²`.
    ///
    /// Errors: non-finite input, `R ≤ 0`, a sphere not entirely in front of the camera (`Z0 − R ≤ 0`,
    /// which also covers a camera inside it).
    pub fn from_sphere(centre_c: &Vec3, radius: f64) -> Result<Self> {
        check_finite("sphere centre", centre_c.as_slice())?;
        check_radius("sphere radius", radius)?;
        let lowest = centre_c.z - radius;
        if !(lowest > 0.0) {
            return Err(Error::NonPositiveDepth { input: "lowest depth of the sphere, Z0 − R", value: lowest });
        }
        let k = centre_c.norm_squared() - radius * radius;
        let q = Mat3::identity() * k - centre_c * centre_c.transpose();
        Self::from_conic(&q, &(centre_c / k), "sphere")
    }

    /// The ellipse `mᵀ Q m = 0`, `m = (x, y, 1)`, `Q` symmetric.
    fn from_conic(q: &Mat3, plane: &Vec3, input: &'static str) -> Result<Self> {
        let not_ellipse = Error::Degenerate { input, why: "its image is not a proper ellipse" };
        let scale = q.amax();
        if !(scale > 0.0) || !scale.is_finite() {
            return Err(not_ellipse);
        }
        let mut q = q / scale;
        let (m00, m01, m11) = (q[(0, 0)], q[(0, 1)], q[(1, 1)]);
        let det = m00 * m11 - m01 * m01;
        if !(det > 1e-24 * (m00 * m00 + m11 * m11 + 2.0 * m01 * m01)) {
            return Err(not_ellipse);
        }
        if m00 < 0.0 {
            q = -q;
        }
        let (m00, m01, m11) = (q[(0, 0)], q[(0, 1)], q[(1, 1)]);
        let (q0, q1, f) = (q[(0, 2)], q[(1, 2)], q[(2, 2)]);
        // Centre: M c = −q.
        let xc = -(m11 * q0 - m01 * q1) / det;
        let yc = -(m00 * q1 - m01 * q0) / det;
        // (u − c)ᵀ M (u − c) = k, k = −(f + qᵀc); the moments of {uᵀ P u ≤ 1} are P⁻¹/4 per unit area.
        let k = -(f + q0 * xc + q1 * yc);
        if !(k > 0.0) {
            return Err(not_ellipse);
        }
        let g = k / (4.0 * det);
        Self::new(xc, yc, g * m11, -g * m01, g * m00, plane)
    }

    /// The centre `(xc, yc)`.
    #[inline]
    pub fn centre(&self) -> Vec2 {
        Vec2::new(self.xc, self.yc)
    }
    /// The normalized centred moments `(n20, n11, n02)`.
    #[inline]
    pub fn moments(&self) -> Vec3 {
        Vec3::new(self.n20, self.n11, self.n02)
    }
    /// The plane `(A, B, C)` with `1/Z = A x + B y + C`.
    #[inline]
    pub fn plane_inv_depth(&self) -> Vec3 {
        Vec3::new(self.a, self.b, self.c)
    }

    /// `s = (xc, yc, n20, n11, n02)`.
    #[inline]
    pub fn s(&self) -> SVector<f64, 5> {
        SVector::<f64, 5>::new(self.xc, self.yc, self.n20, self.n11, self.n02)
    }

    /// `L` (Chaumette 2004 eqs. 14, 26; ViSP 3.5's `vpFeatureEllipse::interaction`), `1/Zc = A xc + B yc + C`:
    /// `L_xc = [−1/Zc, 0, xc/Zc + 4(A n20 + B n11), xc yc + 4 n11, −(1 + xc² + 4 n20), yc]`,
    /// `L_yc = [0, −1/Zc, yc/Zc + 4(A n11 + B n02), 1 + yc² + 4 n02, −xc yc − 4 n11, −xc]`,
    /// `L_n20 = [−2(A n20 + B n11), 0, 2((1/Zc + A xc) n20 + B xc n11), 2(yc n20 + xc n11), −4 xc n20, 2 n11]`,
    /// `L_n11 = [−A n11 − B n02, −A n20 − B n11, A yc n20 + (3/Zc − C) n11 + B xc n02, 3 yc n11 + xc n02,
    /// −yc n20 − 3 xc n11, n02 − n20]`,
    /// `L_n02 = [0, −2(A n11 + B n02), 2((1/Zc + B yc) n02 + A yc n11), 4 yc n02, −2(yc n11 + xc n02), −2 n11]`.
    #[rustfmt::skip]
    pub fn interaction(&self) -> Interaction<5> {
        let (xc, yc, n20, n11, n02) = (self.xc, self.yc, self.n20, self.n11, self.n02);
        let (a, b, c) = (self.a, self.b, self.c);
        let zi = a * xc + b * yc + c;
        Interaction::<5>::new(
            -zi, 0.0, xc * zi + 4.0 * (a * n20 + b * n11), xc * yc + 4.0 * n11, -(1.0 + xc * xc + 4.0 * n20), yc,
            0.0, -zi, yc * zi + 4.0 * (a * n11 + b * n02), 1.0 + yc * yc + 4.0 * n02, -xc * yc - 4.0 * n11, -xc,
            -2.0 * (a * n20 + b * n11), 0.0, 2.0 * ((zi + a * xc) * n20 + b * xc * n11),
            2.0 * (yc * n20 + xc * n11), -4.0 * n20 * xc, 2.0 * n11,
            -a * n11 - b * n02, -a * n20 - b * n11, a * yc * n20 + (3.0 * zi - c) * n11 + b * xc * n02,
            3.0 * yc * n11 + xc * n02, -yc * n20 - 3.0 * xc * n11, n02 - n20,
            0.0, -2.0 * (a * n11 + b * n02), 2.0 * ((zi + b * yc) * n02 + a * yc * n11),
            4.0 * yc * n02, -2.0 * (yc * n11 + xc * n02), -2.0 * n11,
        )
    }

    /// `s − s*`.
    #[inline]
    pub fn error(&self, desired: &Ellipse) -> SVector<f64, 5> {
        self.s() - desired.s()
    }
}

impl Feature for Ellipse {
    fn name(&self) -> &'static str {
        "ellipse"
    }
    fn dim(&self) -> usize {
        5
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        write_vec(&self.s(), s);
        write_rows(&self.interaction(), l);
    }
}

/// A radius: finite and > 0.
fn check_radius(input: &'static str, r: f64) -> Result<()> {
    check_finite(input, &[r])?;
    if r > 0.0 { Ok(()) } else { Err(Error::OutOfRange { input, why: "must be > 0", value: r }) }
}
