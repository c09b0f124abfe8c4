//! The six parameters of the affine motion model between the desired and the current image of a planar
//! object [6.32] [COLO 99, DRU 99]: a point at `(x*, y*)` in the desired image is at
//!
//! ```text
//! x = a x* + b y* + c,    y = d x* + e y* + f
//! ```
//!
//! in the current one; `s = (a, b, c, d, e, f)`, and `s* = (1, 0, 0, 0, 1, 0)` (the identity) when the two
//! images coincide. With the object plane `1/Z = A x + B y + C` (current camera frame), the motion field
//! of the plane linearised at the image centre is affine, `ṗ = J p + k` with
//! `J = [−A vx + C vz, −B vx + ωz; −A vy − ωz, −B vy + C vz]`, `k = (−C vx − ωy, −C vy + ωx)`, and the
//! parameters move as `(ȧ b; ḋ ė) = J (a b; d e)`, `(ċ, ḟ) = J (c, f) + k` ([`Affine::interaction`]).
//! This first-order model cannot tell `vx` from `ωy` nor `vy` from `ωx` for a plane parallel to the image
//! (`A = B = 0`): the 6×6 matrix then has rank 4, and rank 6 for a tilted plane.
//!
//! The affine model is an approximation of the perspective image motion (a homography). Taking the
//! parameters as the first-order expansion of the homography at the desired image centre
//! ([`Affine::from_homography`]) makes their exact rate [`Affine::interaction_perspective`], which equals
//! [`Affine::interaction`] when that centre is seen at the current image centre (`c = f = 0`).
// `!(x > y)` is used on purpose: it rejects NaN as well.

use super::{Feature, write_rows, write_vec};
use crate::error::{Error, Result, check_finite};
use crate::math::{Interaction, Mat3, Vec3};
use nalgebra::SVector;

/// The affine parameters `(a, b, c, d, e, f)` with the plane `1/Z = A x + B y + C` of the object.
///
/// ```
/// # use vs_core::features::affine::Affine;
/// # use vs_core::math::Vec3;
/// let s = Affine::identity(&Vec3::new(0.0, 0.0, 2.0))?; // fronto-parallel plane at Z = 0.5
/// let l = s.interaction();
/// assert_eq!(l[(0, 2)], 2.0); // ȧ = C vz: a zoom-like motion
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Affine {
    p: SVector<f64, 6>,
    plane: Vec3,
}

impl Affine {
    /// From the parameters `[a, b, c, d, e, f]` and the plane `(A, B, C)` of `1/Z = A x + B y + C`, all
    /// finite.
    pub fn new(params: &[f64; 6], plane_inv_depth: &Vec3) -> Result<Self> {
        check_finite("affine parameters (a, b, c, d, e, f)", params)?;
        check_finite("affine plane (A, B, C) of 1/Z = Ax + By + C", plane_inv_depth.as_slice())?;
        let s = Self { p: SVector::<f64, 6>::from_column_slice(params), plane: *plane_inv_depth };
        check_finite("affine interaction matrix", s.interaction().as_slice())?;
        check_finite("affine interaction matrix", s.interaction_perspective().as_slice())?;
        Ok(s)
    }

    /// The identity `(1, 0, 0, 0, 1, 0)`: the desired value, with the plane of the desired view.
    pub fn identity(plane_inv_depth: &Vec3) -> Result<Self> {
        Self::new(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0], plane_inv_depth)
    }

    /// The first-order expansion at the desired image centre of the homography `p ~ H p*` from desired to
    /// current normalized coordinates (for the plane `n*ᵀX* = d*` of the desired frame and
    /// `cMc* = (R, t)`, `H ∝ R + t n*ᵀ/d*`): with `w = H33`, `(c, f) = (H13, H23)/w` and
    /// `a = (H11 w − H13 H31)/w²`, `b = (H12 w − H13 H32)/w²`, `d = (H21 w − H23 H31)/w²`,
    /// `e = (H22 w − H23 H32)/w²`. `H` may have any scale; `H33` must not vanish (`|H33| > 1e-12 max|Hij|`:
    /// otherwise the desired centre is at infinity in the current image).
    pub fn from_homography(h: &Mat3, plane_inv_depth: &Vec3) -> Result<Self> {
        check_finite("homography", h.as_slice())?;
        let w = h[(2, 2)];
        if !(w.abs() > 1e-12 * h.amax()) {
            return Err(Error::Degenerate {
                input: "homography",
                why: "H33 ≈ 0: the desired image centre is at infinity in the current image",
            });
        }
        let (c, f) = (h[(0, 2)] / w, h[(1, 2)] / w);
        let a = (h[(0, 0)] - c * h[(2, 0)]) / w;
        let b = (h[(0, 1)] - c * h[(2, 1)]) / w;
        let d = (h[(1, 0)] - f * h[(2, 0)]) / w;
        let e = (h[(1, 1)] - f * h[(2, 1)]) / w;
        Self::new(&[a, b, c, d, e, f], plane_inv_depth)
    }

    /// `[a, b, c, d, e, f]`.
    #[inline]
    pub fn params(&self) -> [f64; 6] {
        [self.p[0], self.p[1], self.p[2], self.p[3], self.p[4], self.p[5]]
    }
    /// The plane `(A, B, C)` with `1/Z = A x + B y + C`.
    #[inline]
    pub fn plane_inv_depth(&self) -> Vec3 {
        self.plane
    }

    /// `s = (a, b, c, d, e, f)`.
    #[inline]
    pub fn s(&self) -> SVector<f64, 6> {
        self.p
    }

    /// `L` of the affine model [6.32] (see the module documentation):
    /// `L_a = [−Aa − Bd, 0, Ca, 0, 0, d]`, `L_b = [−Ab − Be, 0, Cb, 0, 0, e]`,
    /// `L_c = [−Ac − Bf − C, 0, Cc, 0, −1, f]`, `L_d = [0, −Aa − Bd, Cd, 0, 0, −a]`,
    /// `L_e = [0, −Ab − Be, Ce, 0, 0, −b]`, `L_f = [0, −Ac − Bf − C, Cf, 1, 0, −c]`.
    #[rustfmt::skip]
    pub fn interaction(&self) -> Interaction<6> {
        let [a, b, c, d, e, f] = self.params();
        let (pa, pb, pc) = (self.plane.x, self.plane.y, self.plane.z);
        Interaction::<6>::new(
            -pa * a - pb * d, 0.0, pc * a, 0.0, 0.0, d,
            -pa * b - pb * e, 0.0, pc * b, 0.0, 0.0, e,
            -pa * c - pb * f - pc, 0.0, pc * c, 0.0, -1.0, f,
            0.0, -pa * a - pb * d, pc * d, 0.0, 0.0, -a,
            0.0, -pa * b - pb * e, pc * e, 0.0, 0.0, -b,
            0.0, -pa * c - pb * f - pc, pc * f, 1.0, 0.0, -c,
        )
    }

    /// The exact rate of the parameters when they are the first-order expansion of the perspective image
    /// motion at the desired image centre ([`Affine::from_homography`]): with `(x, y) = (c, f)` the current
    /// image of that centre, `ṗ = F(p)` the perspective motion field of the plane (the point's `L` [6.16]
    /// at `1/Z = A x + B y + C`) and `DF` its Jacobian at `(x, y)`: `(ȧ b; ḋ ė) = DF (a b; d e)`,
    /// `(ċ, ḟ) = F(x, y)`. Equal to [`Affine::interaction`] at `c = f = 0`; unlike it, of rank 6 off-centre
    /// even for a fronto-parallel plane.
    #[rustfmt::skip]
    pub fn interaction_perspective(&self) -> Interaction<6> {
        let [a, b, x, d, e, y] = self.params();
        let (pa, pb, pc) = (self.plane.x, self.plane.y, self.plane.z);
        let zi = pa * x + pb * y + pc;
        // Rows of ∂ẋ/∂x, ∂ẋ/∂y, ∂ẏ/∂x, ∂ẏ/∂y (as functions of v) and of ẋ, ẏ at (x, y).
        let j11 = [-pa, 0.0, zi + pa * x, y, -2.0 * x, 0.0];
        let j12 = [-pb, 0.0, pb * x, x, 0.0, 1.0];
        let j21 = [0.0, -pa, pa * y, 0.0, -y, -1.0];
        let j22 = [0.0, -pb, zi + pb * y, 2.0 * y, -x, 0.0];
        let k1 = [-zi, 0.0, x * zi, x * y, -(1.0 + x * x), y];
        let k2 = [0.0, -zi, y * zi, 1.0 + y * y, -x * y, -x];
        let mut l = Interaction::<6>::zeros();
        for j in 0..6 {
            l[(0, j)] = a * j11[j] + d * j12[j];
            l[(1, j)] = b * j11[j] + e * j12[j];
            l[(2, j)] = k1[j];
            l[(3, j)] = a * j21[j] + d * j22[j];
            l[(4, j)] = b * j21[j] + e * j22[j];
            l[(5, j)] = k2[j];
        }
        l
    }

    /// `s − s*`.
    #[inline]
    pub fn error(&self, desired: &Affine) -> SVector<f64, 6> {
        self.p - desired.p
    }
}

impl Feature for Affine {
    fn name(&self) -> &'static str {
        "affine"
    }
    fn dim(&self) -> usize {
        6
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        write_vec(&self.s(), s);
        write_rows(&self.interaction(), l);
    }
}
