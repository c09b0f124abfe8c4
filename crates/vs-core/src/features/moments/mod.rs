//! Image moments of a planar object and the features built on them (ViSP's `vpMomentObject`,
//! `vpMoment*` and `vpFeatureMoment*`): raw moments `m_ij` [6.36], centred moments `μ_ij` [6.38], the
//! area, the centroid [6.34], the orientation `α` [6.39]–[6.40] and the normalized area and centroid of
//! the decoupled set of Tahri & Chaumette (IEEE T-RO 21(6), 2005, [TAH 03]).
//!
//! * [`Moments`] holds `m_ij` and `μ_ij` for `i + j ≤` [`MAX_ORDER`], computed exactly from a polygon in
//!   normalized image coordinates (Green's theorem, [`MomentKind::Dense`]) or from a set of points
//!   (`m_ij = Σ xᵏ^i yᵏ^j`, [`MomentKind::Discrete`]), or sampled from an image region
//!   ([`Moments::from_image`], ViSP's `DENSE_FULL_OBJECT`). Nothing is allocated.
//! * The interaction matrices are the closed forms of Chaumette (IEEE T-RO 20(4), 2004) for an object
//!   lying on the plane `1/Z = A x + B y + C` ([`DepthPlane`]): dense objects have weights `i + j + 3`
//!   (the surface element also moves), discrete point sets `i + j`. They need moments of order
//!   `i + j + 1`, so features of order up to [`MAX_INTERACTION_ORDER`] are available.
//! * The features ([`MomentBasic`], [`MomentCentered`], [`MomentArea`], [`MomentCentroid`],
//!   [`MomentAlpha`], [`MomentAreaNormalized`], [`MomentCentroidNormalized`]) implement
//!   [`Feature`](super::Feature) and stack with the other features.
//!
//! Differences from ViSP 3.5, all deliberate:
//! * ViSP's polygon moments are **signed**: vertices in the other order give `m00 < 0` and broken
//!   normalized features. Here either order gives the same, positive-area moments.
//! * ViSP's `vpFeatureMomentGravityCenterNormalized` has `∂xn/∂vx = −an·C − A·xn − B·yn` for dense
//!   objects; the exact derivative (used here, and checked by finite differences) is
//!   `−an·C − A·xn/2 − B·yn`. The two differ by `−A·xn/2`, zero for fronto-parallel objects.
//! * `α` is `½ atan2(2μ11, μ20 − μ02)` with `μ11 = −0` read as `+0`, so that `α ∈ (−π/2, π/2]` holds
//!   exactly (ViSP returns `−π/2` in that signed-zero case), and after the `±π` move of a non-symmetric
//!   reference the angle is wrapped to `(−π, π]` (ViSP returns `−π` for `α = 0` moved by `π`). Both are
//!   the same orientations as ViSP's.
//! * For point sets ViSP's `vpFeatureMomentAlpha` weights the ω columns with `β = 4, γ = 2`, twice
//!   the exact `∂α/∂ωx`, `∂α/∂ωy` (`β = 2, γ = 1`, used here; dense objects agree: `β = 5, γ = 1`).
//! * An isotropic object (`μ20 = μ02`, `μ11 = 0`, e.g. a square facing the camera) has no orientation:
//!   [`MomentAlpha::new`] returns [`Error::Degenerate`] where ViSP divides by 0.
//!
//! ```
//! use vs_core::features::moments::{DepthPlane, MomentArea, MomentCentroid, Moments};
//! // A 0.2 × 0.1 rectangle seen fronto-parallel at Z = 0.5 (either vertex order).
//! let rect = [[0.1, 0.0], [0.3, 0.0], [0.3, 0.1], [0.1, 0.1]];
//! let mo = Moments::from_polygon_xy(&rect)?;
//! assert!((mo.area() - 0.02).abs() < 1e-15);
//! assert!((mo.centroid() - nalgebra::Vector2::new(0.2, 0.05)).norm() < 1e-15);
//! let plane = DepthPlane::fronto_parallel(0.5)?;
//! let area = MomentArea::new(&mo, &plane)?;
//! assert!((area.interaction()[(0, 2)] - 2.0 * 0.02 / 0.5).abs() < 1e-15); // ȧ = 2a/Z vz
//! let centroid = MomentCentroid::new(&mo, &plane)?;
//! assert_eq!(centroid.interaction()[(0, 0)], -2.0); // −1/Z
//! # Ok::<(), vs_core::Error>(())
//! ```

mod feature;
mod image;
mod interaction;
mod object;

pub use feature::{
    MomentAlpha, MomentArea, MomentAreaNormalized, MomentBasic, MomentCentered, MomentCentroid,
    MomentCentroidNormalized,
};
pub use image::{IMAGE_MOMENTS_ORDER, Region};
pub use object::{ALPHA_SYMMETRY_THRESHOLD, AlphaReference, MomentKind, Moments, Normalization};

use crate::error::{Error, Result, check_depth, check_finite};
use crate::math::Vec3;

/// Highest order `i + j` of the stored moments (ViSP's `vpMomentObject(6)`).
pub const MAX_ORDER: usize = 6;

/// Highest order `i + j` of a moment whose interaction matrix is available: it needs the moments of
/// order `i + j + 1`.
pub const MAX_INTERACTION_ORDER: usize = MAX_ORDER - 1;

/// The plane of the object in the camera frame as its inverse depth, `1/Z = A x + B y + C` in
/// normalized image coordinates (ViSP's `vpFeatureMoment::update(A, B, C)`).
///
/// ```
/// # use vs_core::features::moments::DepthPlane;
/// # use vs_core::math::Vec3;
/// // The plane Z = 2 − X: normal (1, 0, 1), through (0, 0, 2).
/// let p = DepthPlane::from_point_normal(&Vec3::new(0.0, 0.0, 2.0), &Vec3::new(1.0, 0.0, 1.0))?;
/// assert_eq!((p.a(), p.b(), p.c()), (0.5, 0.0, 0.5));
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthPlane {
    a: f64,
    b: f64,
    c: f64,
}

impl DepthPlane {
    /// The plane `1/Z = A x + B y + C`; `A`, `B`, `C` must be finite.
    pub fn new(a: f64, b: f64, c: f64) -> Result<Self> {
        check_finite("plane (A, B, C)", &[a, b, c])?;
        Ok(Self { a, b, c })
    }

    /// The plane `Z = z` facing the camera: `(A, B, C) = (0, 0, 1/z)`; `z` must be finite and > 0.
    pub fn fronto_parallel(z: f64) -> Result<Self> {
        check_depth("Z", z)?;
        Self::new(0.0, 0.0, 1.0 / z)
    }

    /// The plane through `point_c` with normal `normal_c` (camera frame): `nᵀX = nᵀp` gives
    /// `1/Z = (n_x x + n_y y + n_z) / nᵀp`. The plane must not pass through the camera centre.
    pub fn from_point_normal(point_c: &Vec3, normal_c: &Vec3) -> Result<Self> {
        check_finite("plane point", point_c.as_slice())?;
        check_finite("plane normal", normal_c.as_slice())?;
        if normal_c.norm() == 0.0 {
            return Err(Error::Degenerate { input: "plane normal", why: "zero vector" });
        }
        let d = normal_c.dot(point_c);
        if d == 0.0 {
            return Err(Error::OutOfRange {
                input: "plane",
                why: "must not pass through the camera centre (nᵀp ≠ 0)",
                value: d,
            });
        }
        Self::new(normal_c.x / d, normal_c.y / d, normal_c.z / d)
    }

    /// `A`.
    #[inline]
    pub fn a(&self) -> f64 {
        self.a
    }
    /// `B`.
    #[inline]
    pub fn b(&self) -> f64 {
        self.b
    }
    /// `C`.
    #[inline]
    pub fn c(&self) -> f64 {
        self.c
    }

    /// `1/Z` at the normalized image point `(x, y)`.
    #[inline]
    pub fn inverse_depth(&self, x: f64, y: f64) -> f64 {
        self.a * x + self.b * y + self.c
    }

    /// Checks that the plane puts every vertex of a polygon (or point of a point set) in front of the
    /// camera, `1/Z = A x + B y + C > 0`: `1/Z` is affine, so the whole region then is. The moment features
    /// only see the moments and check the centroid ([`MomentArea::new`] and the others), which is exact for a
    /// plane facing the camera (`A = B = 0`) but not for a tilted plane that cuts the region; a caller that
    /// holds the vertices checks them here.
    ///
    /// Errors: [`Error::Degenerate`] naming the plane when some `1/Z ≤ 0`.
    ///
    /// ```
    /// # use vs_core::features::moments::DepthPlane;
    /// let tri = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    /// assert!(DepthPlane::new(0.0, 0.0, 2.0)?.check_in_front(&tri).is_ok());
    /// assert!(DepthPlane::new(-1.0, 0.0, 0.5)?.check_in_front(&tri).is_err()); // 1/Z = −0.5 at (1, 0)
    /// # Ok::<(), vs_core::Error>(())
    /// ```
    pub fn check_in_front(&self, vertices: &[[f64; 2]]) -> Result<()> {
        if vertices.iter().all(|v| self.inverse_depth(v[0], v[1]) > 0.0) {
            Ok(())
        } else {
            Err(Error::Degenerate {
                input: "plane (A, B, C)",
                why: "puts a vertex of the object on or behind the camera's plane Z = 0 (1/Z = A x + B y + C ≤ 0 there)",
            })
        }
    }

    /// Checks that the plane puts the centroid of `moments` in front of the camera (a necessary condition
    /// for the whole object to be: the centroid is inside its convex hull).
    pub(crate) fn check_centroid_in_front(&self, moments: &Moments) -> Result<()> {
        let g = moments.centroid();
        if self.inverse_depth(g.x, g.y) > 0.0 {
            Ok(())
        } else {
            Err(Error::Degenerate {
                input: "plane (A, B, C)",
                why: "puts the object's centroid on or behind the camera's plane Z = 0 (1/Z = A xg + B yg + C ≤ 0)",
            })
        }
    }
}
