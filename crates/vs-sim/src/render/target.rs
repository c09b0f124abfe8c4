//! What the renderer draws, and where a camera ray meets it: textured planes (ViSP's `vpImageSimulator`
//! targets), filled planar polygons and discs of one grey level, and dots (discs of a fixed radius in
//! pixels round a projected point, whatever the distance).
//!
//! A ray is `r = (x, y, 1)` in the camera frame, through normalized coordinates `(x, y)`; it meets the plane
//! `n·X = d` at `X = t r`, `t = d / (n·r)`, which is also the depth `Z` of the hit. Only hits with `t > 0`
//! count: a target behind the camera draws nothing, one that crosses the image plane draws the part in front
//! of it (clipped exactly, per ray), and a plane seen edge-on (`d = 0`) draws nothing.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use super::RenderPixel;
use super::texture::{Interpolation, Sides, Texels, pad};
use crate::error::{Error, Result};
use crate::image::{GrayImage, check_size};
use crate::projection::{Circle3, Polygon3, check_points, orthogonal};
use nalgebra::Point3;
use vs_core::math::{Pose, Vec3};

/// Relative tolerance of a textured plane's fourth corner: within `1e-9 ×` the plane's diagonal of
/// `top-right + bottom-left − top-left` (the corners must form a parallelogram).
const PARALLELOGRAM_TOLERANCE: f64 = 1e-9;

/// A texture on a planar parallelogram of the object frame (ViSP's `vpImageSimulator::init(I, X)`).
///
/// The corners are the texture's top-left, top-right, bottom-right and bottom-left (ViSP's `X[0..4]`). The
/// texture point at `(u, v) ∈ (0, 1)²` sits at `X0 + u (X1 − X0) + v (X3 − X0)`. As in ViSP the plane has
/// one face: it is drawn only when seen from the side where `X0 → X1 → X2` turns clockwise in the image
/// (the texture is not mirrored); from behind it draws nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct TexturedPlane {
    texture: GrayImage,
    corners: [Vec3; 4],
    interpolation: Interpolation,
    /// Unit normal `(X1 − X0) × (X3 − X0)` and the dual basis of `(X1 − X0, X3 − X0)` (object frame).
    normal: Vec3,
    dual_u: Vec3,
    dual_v: Vec3,
    sides: Sides,
    /// The texels padded for the fetch ([`pad`]).
    padded: Vec<u8>,
}

impl TexturedPlane {
    /// The texture `texture` on `corners` (object frame; top-left, top-right, bottom-right, bottom-left).
    ///
    /// Errors: an empty texture (`Invalid` naming `texture`), a non-finite corner (`NonFiniteInput` naming
    /// it), corners that are not a parallelogram (`Invalid`: the fourth corner off `X1 + X3 − X0`, which
    /// includes corners off one plane), or one of zero area (`DegenerateConfiguration`).
    pub fn new(texture: GrayImage, corners: [Vec3; 4], interpolation: Interpolation) -> Result<Self> {
        check_size("texture", texture.width(), texture.height())?;
        check_points("corners", corners.iter().map(|c| c.as_slice()))?;
        let [x0, x1, x2, x3] = corners;
        let (bu, bv) = (x1 - x0, x3 - x0);
        let diagonal = (x2 - x0).norm().max((x3 - x1).norm());
        let area = bu.cross(&bv);
        if !(area.norm() > 1e-12 * bu.norm_squared().max(bv.norm_squared())) || !area.norm().is_finite() {
            return Err(Error::DegenerateConfiguration {
                input: "corners",
                why: "the corners span no area (two coincide, or all lie on one line)",
            });
        }
        let off = (x2 - (x1 + x3 - x0)).norm();
        if !(off <= PARALLELOGRAM_TOLERANCE * diagonal) {
            return Err(Error::Invalid {
                input: "corners",
                why: format!(
                    "not a planar parallelogram: the bottom-right corner is {off:.3e} m off top-right + bottom-left − \
                     top-left (tolerance {:.1e} m)",
                    PARALLELOGRAM_TOLERANCE * diagonal
                ),
            });
        }
        let (uu, uv, vv) = (bu.dot(&bu), bu.dot(&bv), bv.dot(&bv));
        let det = uu * vv - uv * uv;
        Ok(Self {
            sides: Sides::new(texture.width() as usize, texture.height() as usize),
            padded: pad(texture.as_raw(), texture.width() as usize),
            texture,
            corners,
            interpolation,
            normal: area.normalize(),
            dual_u: (bu * vv - bv * uv) / det,
            dual_v: (bv * uu - bu * uv) / det,
        })
    }

    /// The texture.
    pub fn texture(&self) -> &GrayImage {
        &self.texture
    }
    /// The corners (object frame): top-left, top-right, bottom-right, bottom-left.
    pub fn corners(&self) -> &[Vec3; 4] {
        &self.corners
    }
    /// How the texture is read.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }
}

/// A filled planar polygon of one grey level (both faces), e.g. a black square on a white plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    polygon: Polygon3,
    value: u8,
    /// The vertices in the orthonormal basis `(e1, e2)` of the polygon's plane, about the first vertex.
    local: Vec<[f64; 2]>,
    e1: Vec3,
}

impl Polygon {
    /// The polygon of `vertices` (object frame, in order; it must not cross itself) of grey level `value`.
    /// Errors: those of [`Polygon3::new`] (fewer than 3 vertices, non-finite, zero area, not coplanar).
    pub fn new(vertices: &[Vec3], value: u8) -> Result<Self> {
        let polygon = Polygon3::new(vertices)?;
        let e1 = orthogonal(&polygon.normal());
        let e2 = polygon.normal().cross(&e1);
        let v0 = vertices.first().copied().unwrap_or_default();
        let local = vertices.iter().map(|v| [(v - v0).dot(&e1), (v - v0).dot(&e2)]).collect();
        Ok(Self { polygon, value, local, e1 })
    }

    /// The polygon's geometry.
    pub fn polygon(&self) -> &Polygon3 {
        &self.polygon
    }
    /// Its grey level.
    pub fn value(&self) -> u8 {
        self.value
    }
}

/// A filled disc of one grey level (both faces): centre, normal and radius in the object frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    circle: Circle3,
    value: u8,
}

impl Disc {
    /// The disc of `centre`, `normal` (any non-zero length) and `radius > 0` (metres), grey level `value`.
    /// Errors: those of [`Circle3::new`].
    pub fn new(centre: &Vec3, normal: &Vec3, radius: f64, value: u8) -> Result<Self> {
        Ok(Self { circle: Circle3::new(centre, normal, radius)?, value })
    }

    /// The disc's circle.
    pub fn circle(&self) -> &Circle3 {
        &self.circle
    }
    /// Its grey level.
    pub fn value(&self) -> u8 {
        self.value
    }
}

/// A dot: a disc of `radius` pixels in the image round the projection of a 3-D point (a marker whose size
/// does not change with distance), at the point's depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dot {
    centre: Vec3,
    radius: f64,
    value: u8,
}

impl Dot {
    /// The dot round `centre` (object frame) of `radius > 0` pixels and grey level `value`.
    pub fn new(centre: &Vec3, radius: f64, value: u8) -> Result<Self> {
        check_points("dot centre", std::iter::once(centre.as_slice()))?;
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(Error::InvalidOption {
                option: "dot radius",
                why: "must be finite and > 0 (pixels)",
                value: radius,
            });
        }
        Ok(Self { centre: *centre, radius, value })
    }

    /// The centre (object frame).
    pub fn centre(&self) -> Vec3 {
        self.centre
    }
    /// The radius (pixels).
    pub fn radius(&self) -> f64 {
        self.radius
    }
    /// Its grey level.
    pub fn value(&self) -> u8 {
        self.value
    }
}

/// Anything the renderer draws.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// A textured plane.
    Plane(TexturedPlane),
    /// A filled polygon.
    Polygon(Polygon),
    /// A filled disc.
    Disc(Disc),
    /// A dot of fixed pixel radius.
    Dot(Dot),
}

impl From<TexturedPlane> for Target {
    fn from(t: TexturedPlane) -> Self {
        Target::Plane(t)
    }
}
impl From<Polygon> for Target {
    fn from(t: Polygon) -> Self {
        Target::Polygon(t)
    }
}
impl From<Disc> for Target {
    fn from(t: Disc) -> Self {
        Target::Disc(t)
    }
}
impl From<Dot> for Target {
    fn from(t: Dot) -> Self {
        Target::Dot(t)
    }
}

/// A target placed in the camera frame for one frame: what a ray test needs, precomputed (no heap).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Placed {
    /// Plane `n·X = d`; texture coordinates `u = t (r·du) − cu`, `v = t (r·dv) − cv`.
    Plane { n: Vec3, d: f64, du: Vec3, cu: f64, dv: Vec3, cv: f64 },
    /// Plane `n·X = d`; local coordinates `a = t (r·e1) − c1`, `b = t (r·e2) − c2`.
    Polygon { n: Vec3, d: f64, e1: Vec3, c1: f64, e2: Vec3, c2: f64 },
    /// Plane `n·X = d`, centre `c`, squared radius.
    Disc { n: Vec3, d: f64, c: Vec3, r2: f64 },
    /// Pixel centre `(uc, vc)`, squared pixel radius, depth.
    Dot { uc: f64, vc: f64, r2: f64, z: f64 },
    /// Nothing to draw this frame (a plane seen from behind or edge-on, a dot behind the camera).
    Hidden,
}

impl Target {
    /// This target seen from `c_from_o` (checked rigid and finite by the caller); `pixel` maps normalized
    /// coordinates to pixels (the camera's, distortion included).
    pub(crate) fn place(&self, c_from_o: &Pose, pixel: impl Fn(f64, f64) -> (f64, f64)) -> Placed {
        let r = c_from_o.rotation;
        let at = |p: &Vec3| (c_from_o * Point3::from(*p)).coords;
        match self {
            Target::Plane(p) => {
                let n = r * p.normal;
                let x0 = at(&p.corners[0]);
                let d = n.dot(&x0);
                if !(d > 0.0) {
                    return Placed::Hidden;
                }
                let (du, dv) = (r * p.dual_u, r * p.dual_v);
                Placed::Plane { n, d, du, cu: x0.dot(&du), dv, cv: x0.dot(&dv) }
            }
            Target::Polygon(p) => {
                let n = r * p.polygon.normal();
                let o = at(p.polygon.vertices().first().unwrap_or(&Vec3::zeros()));
                let e1 = r * p.e1;
                let e2 = n.cross(&e1);
                Placed::Polygon { n, d: n.dot(&o), e1, c1: o.dot(&e1), e2, c2: o.dot(&e2) }
            }
            Target::Disc(disc) => {
                let n = r * disc.circle.normal();
                let c = at(&disc.circle.centre());
                let radius = disc.circle.radius();
                Placed::Disc { n, d: n.dot(&c), c, r2: radius * radius }
            }
            Target::Dot(dot) => {
                let c = at(&dot.centre);
                if !(c.z > 0.0) {
                    return Placed::Hidden;
                }
                let (uc, vc) = pixel(c.x / c.z, c.y / c.z);
                Placed::Dot { uc, vc, r2: dot.radius * dot.radius, z: c.z }
            }
        }
    }
}

/// The depth `t > 0` at which ray `r` meets the plane `n·X = d`, if it does in front of the camera.
#[inline]
fn depth(n: &Vec3, d: f64, r: &Vec3) -> Option<f64> {
    let t = d / n.dot(r);
    // `0 < t < ∞` (false for NaN): `is_finite` compiles to integer bit tests on the baseline target.
    (t > 0.0 && t < f64::INFINITY).then_some(t)
}

/// Even-odd test of point `(a, b)` against the closed polygon `local`.
#[inline]
fn inside(local: &[[f64; 2]], a: f64, b: f64) -> bool {
    let mut odd = false;
    let mut prev = local.last().copied().unwrap_or_default();
    for &p in local {
        if (p[1] > b) != (prev[1] > b) && a < (prev[0] - p[0]) * (b - p[1]) / (prev[1] - p[1]) + p[0] {
            odd = !odd;
        }
        prev = p;
    }
    odd
}

/// Where ray `(x, y, 1)` meets a placed textured plane: `(t, tu, tv)` with depth `t > 0` and texture
/// coordinates in `(0, 1)²`, given `y`'s products `yn = y·n_y`, `ydu = y·du_y`, `ydv = y·dv_y` (so that a
/// row forms them once). Each dot product is `(x·a_x + y·a_y) + a_z`, as `Vec3::dot` of `(x, y, 1)`. An
/// infinite `t` makes `tu`, `tv` infinite or NaN, which the bounds refuse.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn plane_uv(
    n: &Vec3,
    d: f64,
    du: &Vec3,
    cu: f64,
    dv: &Vec3,
    cv: f64,
    x: f64,
    [yn, ydu, ydv]: [f64; 3],
) -> Option<(f64, f64, f64)> {
    let t = d / ((x * n.x + yn) + n.z);
    if !(t > 0.0) {
        return None;
    }
    let (tu, tv) = (t * ((x * du.x + ydu) + du.z) - cu, t * ((x * dv.x + ydv) + dv.z) - cv);
    (tu > 0.0 && tv > 0.0 && tu < 1.0 && tv < 1.0).then_some((t, tu, tv))
}

/// Row `y` of a frame that holds one textured plane and nothing else, into `row` (the columns' `xs`): the
/// pixels [`hit`] gives, without its per-pixel dispatch over targets. `false` (nothing written) unless
/// `placed` is a visible plane.
pub(crate) fn plane_row<P: RenderPixel>(
    placed: &Placed,
    plane: &TexturedPlane,
    xs: &[f64],
    y: f64,
    row: &mut [P],
) -> bool {
    let Placed::Plane { n, d, du, cu, dv, cv } = placed else { return false };
    let texels = Texels::with_sides(&plane.padded, plane.sides);
    let ys = [y * n.y, y * du.y, y * dv.y];
    for (px, &x) in row.iter_mut().zip(xs) {
        let value = plane_uv(n, *d, du, *cu, dv, *cv, x, ys)
            .map_or(0.0, |(_, tu, tv)| texels.fetch(plane.interpolation, tu, tv));
        *px = P::level(value);
    }
    true
}

/// Where ray `(x, y, 1)` through pixel `(u, v)` meets `placed` (built from `target`): the depth and the grey
/// level there before rounding (see [`Texels::fetch`]), if it does.
#[inline]
pub(crate) fn hit(placed: &Placed, target: &Target, x: f64, y: f64, u: f64, v: f64) -> Option<(f64, f64)> {
    let r = Vec3::new(x, y, 1.0);
    match (placed, target) {
        (Placed::Plane { n, d, du, cu, dv, cv }, Target::Plane(p)) => {
            let (t, tu, tv) = plane_uv(n, *d, du, *cu, dv, *cv, x, [y * n.y, y * du.y, y * dv.y])?;
            Some((t, Texels::with_sides(&p.padded, p.sides).fetch(p.interpolation, tu, tv)))
        }
        (Placed::Polygon { n, d, e1, c1, e2, c2 }, Target::Polygon(p)) => {
            let t = depth(n, *d, &r)?;
            inside(&p.local, t * r.dot(e1) - c1, t * r.dot(e2) - c2).then_some((t, f64::from(p.value)))
        }
        (Placed::Disc { n, d, c, r2 }, Target::Disc(disc)) => {
            let t = depth(n, *d, &r)?;
            ((r * t - c).norm_squared() < *r2).then_some((t, f64::from(disc.value)))
        }
        (Placed::Dot { uc, vc, r2, z }, Target::Dot(dot)) => {
            let (du, dv) = (u - uc, v - vc);
            (du * du + dv * dv < *r2).then_some((*z, f64::from(dot.value)))
        }
        _ => None,
    }
}
