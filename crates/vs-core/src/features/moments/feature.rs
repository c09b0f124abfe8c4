//! The moment features: each is built from a [`Moments`] and the object's [`DepthPlane`], validated
//! once, and then holds its value and interaction matrix (always finite).
//!
//! Every constructor refuses ([`Error::Degenerate`]) a plane that puts the object's centroid on or behind
//! the plane `Z = 0` of the camera (`1/Z = A xg + B yg + C ≤ 0`): no object in front has that image, and
//! the interaction matrices would be those of an object behind the camera. The moments do not hold the
//! vertices, so a tilted plane that cuts the region elsewhere is caught by
//! [`DepthPlane::check_in_front`] on the vertices (Python's `Moments` does it).

use super::object::{AlphaReference, Moments, Normalization};
use super::{DepthPlane, MAX_INTERACTION_ORDER, interaction};
use crate::error::{Error, Result, check_finite};
use crate::features::{Feature, write_rows, write_vec};
use crate::math::{Interaction, Vec2, wrap_angle};

/// `name[i][j]` of the per-order features, for `i + j ≤ MAX_INTERACTION_ORDER` (so that a stack can
/// tell `m21` from `m12`).
const BASIC_NAMES: [[&str; 6]; 6] = [
    ["moment m00", "moment m01", "moment m02", "moment m03", "moment m04", "moment m05"],
    ["moment m10", "moment m11", "moment m12", "moment m13", "moment m14", ""],
    ["moment m20", "moment m21", "moment m22", "moment m23", "", ""],
    ["moment m30", "moment m31", "moment m32", "", "", ""],
    ["moment m40", "moment m41", "", "", "", ""],
    ["moment m50", "", "", "", "", ""],
];
const CENTERED_NAMES: [[&str; 6]; 6] = [
    ["moment mu00", "moment mu01", "moment mu02", "moment mu03", "moment mu04", "moment mu05"],
    ["moment mu10", "moment mu11", "moment mu12", "moment mu13", "moment mu14", ""],
    ["moment mu20", "moment mu21", "moment mu22", "moment mu23", "", ""],
    ["moment mu30", "moment mu31", "moment mu32", "", "", ""],
    ["moment mu40", "moment mu41", "", "", "", ""],
    ["moment mu50", "", "", "", "", ""],
];

fn table_name(table: &[[&'static str; 6]; 6], i: usize, j: usize, fallback: &'static str) -> &'static str {
    table.get(i).and_then(|r| r.get(j)).copied().filter(|s| !s.is_empty()).unwrap_or(fallback)
}

/// Checks that the interaction of order `i + j` is available: it needs the moments of order `i + j + 1`,
/// so `i + j ≤ MAX_INTERACTION_ORDER` and `i + j + 1 ≤` the order the moments were computed to.
fn check_order(moments: &Moments, i: usize, j: usize) -> Result<()> {
    let order = i.saturating_add(j);
    if order > MAX_INTERACTION_ORDER {
        return Err(Error::OutOfRange {
            input: "moment order i + j",
            why: "must be ≤ 5: the interaction of order i + j needs the moments of order i + j + 1 ≤ 6",
            value: order as f64,
        });
    }
    if order + 1 > moments.order() {
        return Err(Error::OutOfRange {
            input: "moment order i + j",
            why: "the interaction of order i + j needs moments of order i + j + 1: compute them to a higher order",
            value: order as f64,
        });
    }
    Ok(())
}

/// The order of the moment whose interaction gives the area's: `m00` (dense) or `μ20 + μ02` (points).
fn area_order(moments: &Moments) -> usize {
    if moments.is_discrete() { 2 } else { 0 }
}

fn finite<const N: usize>(input: &'static str, s: &[f64], l: &Interaction<N>) -> Result<()> {
    check_finite(input, s)?;
    check_finite(input, l.as_slice())
}

/// Implements [`Feature`] and the typed accessors of a one-component feature.
macro_rules! scalar_feature {
    ($ty:ident, $angle:expr) => {
        impl $ty {
            /// `s`.
            #[inline]
            pub fn s(&self) -> f64 {
                self.s
            }
            /// `L_s` (1×6).
            #[inline]
            pub fn interaction(&self) -> Interaction<1> {
                self.l
            }
        }
        impl Feature for $ty {
            fn name(&self) -> &'static str {
                self.name()
            }
            fn dim(&self) -> usize {
                1
            }
            fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
                if let Some(v) = s.first_mut() {
                    *v = self.s;
                }
                write_rows(&self.l, l);
            }
            fn is_angle(&self, i: usize) -> bool {
                $angle && i == 0
            }
        }
    };
}

/// Implements [`Feature`] and the typed accessors of a two-component feature.
macro_rules! pair_feature {
    ($ty:ident, $name:expr) => {
        impl $ty {
            /// `s`.
            #[inline]
            pub fn s(&self) -> Vec2 {
                self.s
            }
            /// `L_s` (2×6).
            #[inline]
            pub fn interaction(&self) -> Interaction<2> {
                self.l
            }
            /// `s − s*`.
            #[inline]
            pub fn error(&self, desired: &$ty) -> Vec2 {
                self.s - desired.s
            }
        }
        impl Feature for $ty {
            fn name(&self) -> &'static str {
                $name
            }
            fn dim(&self) -> usize {
                2
            }
            fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
                write_vec(&self.s, s);
                write_rows(&self.l, l);
            }
        }
    };
}

/// A raw moment `s = m_ij` [6.36] (ViSP's `vpFeatureMomentBasic`, one component), `i + j ≤ 5`.
///
/// ```
/// # use vs_core::features::moments::{DepthPlane, MomentBasic, Moments};
/// let mo = Moments::from_polygon_xy(&[[0.0, 0.0], [0.2, 0.0], [0.2, 0.1], [0.0, 0.1]])?;
/// let f = MomentBasic::new(&mo, 1, 0, &DepthPlane::fronto_parallel(1.0)?)?;
/// assert!((f.s() - 0.002).abs() < 1e-15); // m10 = ∬ x = 0.2²/2 · 0.1
/// assert!(MomentBasic::new(&mo, 3, 3, &DepthPlane::fronto_parallel(1.0)?).is_err());
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentBasic {
    i: usize,
    j: usize,
    s: f64,
    l: Interaction<1>,
}

impl MomentBasic {
    /// `m_ij` of `moments` on `plane`; `i + j ≤` [`MAX_INTERACTION_ORDER`], else [`Error::OutOfRange`].
    pub fn new(moments: &Moments, i: usize, j: usize, plane: &DepthPlane) -> Result<Self> {
        check_order(moments, i, j)?;
        plane.check_centroid_in_front(moments)?;
        let s = moments.m(i, j).unwrap_or(0.0);
        let l = interaction::basic(moments, i, j, plane);
        finite("moment m_ij", &[s], &l)?;
        Ok(Self { i, j, s, l })
    }

    /// `(i, j)`.
    #[inline]
    pub fn order(&self) -> (usize, usize) {
        (self.i, self.j)
    }

    /// `s − s*`.
    #[inline]
    pub fn error(&self, desired: &MomentBasic) -> f64 {
        self.s - desired.s
    }

    fn name(&self) -> &'static str {
        table_name(&BASIC_NAMES, self.i, self.j, "moment m")
    }
}
scalar_feature!(MomentBasic, false);

/// A centred moment `s = μ_ij` [6.38] (ViSP's `vpFeatureMomentCentered`, one component), `i + j ≤ 5`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentCentered {
    i: usize,
    j: usize,
    s: f64,
    l: Interaction<1>,
}

impl MomentCentered {
    /// `μ_ij` of `moments` on `plane`; `i + j ≤` [`MAX_INTERACTION_ORDER`], else [`Error::OutOfRange`].
    pub fn new(moments: &Moments, i: usize, j: usize, plane: &DepthPlane) -> Result<Self> {
        check_order(moments, i, j)?;
        plane.check_centroid_in_front(moments)?;
        let s = moments.mu(i, j).unwrap_or(0.0);
        let l = interaction::centered(moments, i, j, plane);
        finite("moment μ_ij", &[s], &l)?;
        Ok(Self { i, j, s, l })
    }

    /// `(i, j)`.
    #[inline]
    pub fn order(&self) -> (usize, usize) {
        (self.i, self.j)
    }

    /// `s − s*`.
    #[inline]
    pub fn error(&self, desired: &MomentCentered) -> f64 {
        self.s - desired.s
    }

    fn name(&self) -> &'static str {
        table_name(&CENTERED_NAMES, self.i, self.j, "moment mu")
    }
}
scalar_feature!(MomentCentered, false);

/// The area `s = a` (ViSP's `vpFeatureMomentArea`): `m00` for a dense object, `μ20 + μ02` for a point
/// set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentArea {
    s: f64,
    l: Interaction<1>,
}

impl MomentArea {
    /// The area of `moments` on `plane`.
    pub fn new(moments: &Moments, plane: &DepthPlane) -> Result<Self> {
        check_order(moments, area_order(moments), 0)?;
        plane.check_centroid_in_front(moments)?;
        let s = moments.area();
        let l = interaction::area(moments, plane);
        finite("moment area", &[s], &l)?;
        Ok(Self { s, l })
    }

    /// `s − s*`.
    #[inline]
    pub fn error(&self, desired: &MomentArea) -> f64 {
        self.s - desired.s
    }

    fn name(&self) -> &'static str {
        "moment area"
    }
}
scalar_feature!(MomentArea, false);

/// The centroid `s = (xg, yg)` [6.34] (ViSP's `vpFeatureMomentGravityCenter`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentCentroid {
    s: Vec2,
    l: Interaction<2>,
}

impl MomentCentroid {
    /// The centroid of `moments` on `plane`.
    pub fn new(moments: &Moments, plane: &DepthPlane) -> Result<Self> {
        check_order(moments, 1, 0)?;
        plane.check_centroid_in_front(moments)?;
        let s = moments.centroid();
        let l = interaction::centroid(moments, plane);
        finite("moment centroid", s.as_slice(), &l)?;
        Ok(Self { s, l })
    }
}
pair_feature!(MomentCentroid, "moment centroid");

/// The orientation `s = α` [6.39] of the principal axis (ViSP's `vpFeatureMomentAlpha`), an angle: its
/// error is wrapped to `(−π, π]`. `L_α` [6.40] has `ωz = −1`.
///
/// Without reference `α ∈ (−π/2, π/2]`; with a non-symmetric [`AlphaReference`], `α ∈ (−π, π]`
/// ([`Moments::alpha_with_reference`]). For a point set `L_α` has the exact weights `β = 2, γ = 1` on
/// its ω columns, where ViSP 3.5 has `β = 4, γ = 2` (twice `∂α/∂ωx`, `∂α/∂ωy`).
///
/// ```
/// # use vs_core::features::moments::{DepthPlane, MomentAlpha, Moments};
/// # use vs_core::features::Feature;
/// let mo = Moments::from_polygon_xy(&[[0.0, 0.0], [0.3, 0.0], [0.3, 0.1], [0.0, 0.1]])?;
/// let alpha = MomentAlpha::new(&mo, &DepthPlane::fronto_parallel(1.0)?)?;
/// assert!(alpha.s().abs() < 1e-15); // the long axis is x
/// assert!((alpha.interaction()[(0, 5)] + 1.0).abs() < 1e-15); // α̇ = −ωz
/// assert!(alpha.is_angle(0));
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentAlpha {
    s: f64,
    l: Interaction<1>,
}

impl MomentAlpha {
    /// `α = ½ atan2(2μ11, μ20 − μ02)` of `moments` on `plane`. An isotropic object (`μ20 = μ02` and
    /// `μ11 = 0` to rounding, e.g. a square or a disc facing the camera) has no orientation:
    /// [`Error::Degenerate`].
    pub fn new(moments: &Moments, plane: &DepthPlane) -> Result<Self> {
        Self::build(moments, plane, moments.alpha())
    }

    /// `α` in `(−π, π]`, its `±π` ambiguity resolved against `reference` as ViSP's `vpMomentAlpha`.
    pub fn with_reference(moments: &Moments, plane: &DepthPlane, reference: &AlphaReference) -> Result<Self> {
        Self::build(moments, plane, moments.alpha_with_reference(reference))
    }

    fn build(moments: &Moments, plane: &DepthPlane, s: f64) -> Result<Self> {
        check_order(moments, 2, 0)?;
        plane.check_centroid_in_front(moments)?;
        let (mu20, mu11, mu02) =
            (moments.mu(2, 0).unwrap_or(0.0), moments.mu(1, 1).unwrap_or(0.0), moments.mu(0, 2).unwrap_or(0.0));
        let anisotropy = libm::hypot(mu20 - mu02, 2.0 * mu11);
        let defined = anisotropy > 64.0 * f64::EPSILON * (mu20 + mu02).abs();
        if !defined {
            return Err(Error::Degenerate {
                input: "moments",
                why: "the orientation α is undefined: μ20 = μ02 and μ11 = 0 (isotropic object)",
            });
        }
        let l = interaction::alpha(moments, plane);
        finite("moment α", &[s], &l)?;
        Ok(Self { s, l })
    }

    /// `s − s*` wrapped to `(−π, π]`.
    #[inline]
    pub fn error(&self, desired: &MomentAlpha) -> f64 {
        wrap_angle(self.s - desired.s)
    }

    fn name(&self) -> &'static str {
        "moment alpha"
    }
}
scalar_feature!(MomentAlpha, true);

/// The normalized area `s = an = Z*·√(a*/a)` [TAH 03] (ViSP's `vpFeatureMomentAreaNormalized`):
/// `an = Z*` at the desired pose, and `L_an ≈ [0, 0, −1, ·, ·, 0]` there for a fronto-parallel object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentAreaNormalized {
    s: f64,
    l: Interaction<1>,
}

impl MomentAreaNormalized {
    /// `an` of `moments` on `plane`, normalized by `norm` (`Z*`, `a*`).
    pub fn new(moments: &Moments, plane: &DepthPlane, norm: &Normalization) -> Result<Self> {
        check_order(moments, area_order(moments), 0)?;
        plane.check_centroid_in_front(moments)?;
        let s = moments.area_normalized(norm);
        let l = interaction::area_normalized(moments, plane, s);
        finite("moment an", &[s], &l)?;
        Ok(Self { s, l })
    }

    /// `s − s*`.
    #[inline]
    pub fn error(&self, desired: &MomentAreaNormalized) -> f64 {
        self.s - desired.s
    }

    fn name(&self) -> &'static str {
        "moment area normalized"
    }
}
scalar_feature!(MomentAreaNormalized, false);

/// The normalized centroid `s = (xn, yn) = an·(xg, yg)` [TAH 03] (ViSP's
/// `vpFeatureMomentGravityCenterNormalized`).
///
/// `L` is the exact derivative `an L_(xg, yg) + (xg, yg) L_an`. ViSP 3.5 (and master) differs in one
/// entry for dense objects: its `∂xn/∂vx` is `−an·C − A·xn − B·yn`, where the exact value (and the
/// symmetric `∂yn/∂vy`) has `−A·xn/2`; ViSP's is off by `−A·xn/2`, zero for fronto-parallel objects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MomentCentroidNormalized {
    s: Vec2,
    l: Interaction<2>,
}

impl MomentCentroidNormalized {
    /// `(xn, yn)` of `moments` on `plane`, normalized by `norm` (`Z*`, `a*`).
    pub fn new(moments: &Moments, plane: &DepthPlane, norm: &Normalization) -> Result<Self> {
        check_order(moments, area_order(moments).max(1), 0)?;
        plane.check_centroid_in_front(moments)?;
        let an = moments.area_normalized(norm);
        let s = moments.centroid() * an;
        let l = interaction::centroid_normalized(moments, plane, an);
        finite("moment (xn, yn)", s.as_slice(), &l)?;
        Ok(Self { s, l })
    }
}
pair_feature!(MomentCentroidNormalized, "moment centroid normalized");
