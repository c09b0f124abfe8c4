//! Geometric primitives given in the object frame and their images, seen from a pose `cMo` (`c_from_o`),
//! as the features of vs-core: a 3-D line → [`Line`] (`ρ, θ` and the plane `1/Z = A x + B y + C`), a circle or
//! a sphere → [`Ellipse`], a cylinder → its two limb lines ([`Cylinder`]), a planar polygon → its image
//! polygon ([`ImagePolygon`]: pixels, normalized coordinates, depths) with its [`Moments`] and the
//! [`DepthPlane`] of its plane.
//!
//! The features are in undistorted normalized coordinates (`x = X/Z`, `y = Y/Z`), as vs-core's interaction
//! matrices want them: the intrinsics and the radial distortion of a [`Camera`] only enter the pixels of an
//! [`ImagePolygon`]. Desired values `s*` are the same projections from the desired pose `c*Mo`.
//!
//! ```
//! use vs_core::math::{Pose, Vec3};
//! use vs_sim::projection::{Circle3, Line3};
//! // A line along the object's x axis and a circle of radius 0.1 in the object plane, seen from 1 m.
//! let c_from_o = Pose::translation(0.0, 0.05, 1.0);
//! let line = Line3::new(&Vec3::zeros(), &Vec3::x())?.project(&c_from_o)?;
//! assert!((line.rho().abs() - 0.05).abs() < 1e-15); // the image line y = 0.05
//! let ellipse = Circle3::new(&Vec3::zeros(), &Vec3::z(), 0.1)?.project(&c_from_o)?;
//! assert!((ellipse.moments()[0] - 0.0025).abs() < 1e-15); // n20 = r²/4, r = 0.1/1
//! # Ok::<(), vs_sim::Error>(())
//! ```
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]
// `!(x > y)` is used on purpose: it rejects NaN as well.

use crate::camera::Camera;
use crate::error::{Error, Result};
use nalgebra::Point3;
use vs_core::error::check_finite;
use vs_core::features::cylinder::Cylinder;
use vs_core::features::ellipse::Ellipse;
use vs_core::features::line::Line;
use vs_core::features::moments::{DepthPlane, Moments};
use vs_core::math::{Pose, Vec2, Vec3, rotation_from_matrix};

/// Smallest distance (m) of a 3-D line from the optical centre for its image to be a line (vs-core's bound).
const MIN_LINE_DISTANCE: f64 = 1e-6;

/// Relative out-of-plane tolerance of a planar polygon: every vertex within `1e-9 ×` its diameter of the
/// plane.
const COPLANARITY_TOLERANCE: f64 = 1e-9;

/// Checks that `pose` is a rigid transform with finite entries.
pub(crate) fn check_pose(input: &'static str, pose: &Pose) -> Result<()> {
    rotation_from_matrix(input, pose.rotation.matrix())?;
    check_finite(input, pose.translation.vector.as_slice())?;
    Ok(())
}

/// Checks that every coordinate of every point is finite, naming the point.
pub(crate) fn check_points<'a>(input: &'static str, points: impl Iterator<Item = &'a [f64]>) -> Result<()> {
    for (index, p) in points.enumerate() {
        if let Some(&value) = p.iter().find(|v| !v.is_finite()) {
            return Err(Error::NonFiniteInput { input, index, value });
        }
    }
    Ok(())
}

/// `v` normalised; an error naming `input` if it is not finite or is zero.
pub(crate) fn unit(input: &'static str, v: &Vec3) -> Result<Vec3> {
    check_finite(input, v.as_slice())?;
    let n = v.norm();
    if !(n > 0.0) || !(1.0 / n).is_finite() {
        return Err(vs_core::Error::Degenerate { input, why: "zero vector" }.into());
    }
    Ok(v / n)
}

/// A radius: finite and > 0.
fn check_radius(input: &'static str, r: f64) -> Result<()> {
    check_finite(input, &[r])?;
    if r > 0.0 { Ok(()) } else { Err(vs_core::Error::OutOfRange { input, why: "must be > 0", value: r }.into()) }
}

/// A unit vector orthogonal to the unit vector `n`.
pub(crate) fn orthogonal(n: &Vec3) -> Vec3 {
    let a = if n.x.abs() <= n.y.abs() && n.x.abs() <= n.z.abs() {
        Vec3::x()
    } else if n.y.abs() <= n.z.abs() {
        Vec3::y()
    } else {
        Vec3::z()
    };
    n.cross(&a).normalize()
}

/// A straight line of the object frame, through `point` along `direction` (unit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line3 {
    point: Vec3,
    direction: Vec3,
}

impl Line3 {
    /// The line through `point_o` along `direction_o` (any non-zero length, normalised here).
    pub fn new(point_o: &Vec3, direction_o: &Vec3) -> Result<Self> {
        check_finite("3-D line point", point_o.as_slice())?;
        let direction = unit("3-D line direction", direction_o)?;
        Ok(Self { point: *point_o, direction })
    }

    /// The line through two distinct points `a_o`, `b_o`, directed from `a` to `b`.
    pub fn through(a_o: &Vec3, b_o: &Vec3) -> Result<Self> {
        check_finite("3-D line point a", a_o.as_slice())?;
        check_finite("3-D line point b", b_o.as_slice())?;
        Self::new(a_o, &(b_o - a_o))
    }

    /// A point of the line (object frame).
    #[inline]
    pub fn point(&self) -> Vec3 {
        self.point
    }
    /// The unit direction (object frame).
    #[inline]
    pub fn direction(&self) -> Vec3 {
        self.direction
    }
    /// The point `point + t · direction` (object frame).
    #[inline]
    pub fn point_at(&self, t: f64) -> Vec3 {
        self.point + self.direction * t
    }

    /// The line's two canonical planes `A X + B Y + C Z + D = 0` in the camera frame (unit normals): the
    /// interpretation plane through the optical centre, of normal `X × u` (`X` a point, `u` the direction,
    /// so the image line keeps the line's orientation as the pose varies), and the plane containing the line
    /// orthogonal to it, with `D < 0` (`−D` is the distance of the line from the optical centre).
    ///
    /// Errors: a pose that is not rigid, a line within 1e-6 m of the optical centre.
    pub fn planes(&self, c_from_o: &Pose) -> Result<[[f64; 4]; 2]> {
        check_pose("cMo", c_from_o)?;
        let p = (c_from_o * Point3::from(self.point)).coords;
        let u = c_from_o.rotation * self.direction;
        // |p × u| is the distance of the line from the optical centre (u is unit).
        let n1 = p.cross(&u);
        let distance = n1.norm();
        if !(distance >= MIN_LINE_DISTANCE) {
            return Err(vs_core::Error::Degenerate {
                input: "3-D line",
                why: "passes within 1e-6 m of the optical centre: its image is a point",
            }
            .into());
        }
        let n1 = n1 / distance;
        let n2 = u.cross(&n1);
        Ok([[n1.x, n1.y, n1.z, 0.0], [n2.x, n2.y, n2.z, -n2.dot(&p)]])
    }

    /// The image line `x cos θ + y sin θ = ρ` and the plane `1/Z = A x + B y + C` of the 3-D line seen from
    /// `c_from_o` ([`Line::from_planes`] of [`Line3::planes`], ViSP's `vpLine` + `vpFeatureBuilder`).
    ///
    /// Errors: a pose that is not rigid, a line within 1e-6 m of the optical centre, a line in the plane
    /// `Z = 0` (its image is at infinity), a line parallel to the image plane and behind the camera
    /// (`NonPositiveDepth`).
    pub fn project(&self, c_from_o: &Pose) -> Result<Line> {
        let planes = self.planes(c_from_o)?;
        let u = c_from_o.rotation * self.direction;
        let z = (c_from_o * Point3::from(self.point)).z;
        if u.z.abs() < 1e-12 && !(z > 0.0) {
            return Err(vs_core::Error::NonPositiveDepth {
                input: "Z of the 3-D line (parallel to the image plane)",
                value: z,
            }
            .into());
        }
        Ok(Line::from_planes(&planes[0], &planes[1])?)
    }
}

/// A circle of the object frame: centre, unit normal, radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle3 {
    centre: Vec3,
    normal: Vec3,
    radius: f64,
}

impl Circle3 {
    /// The circle of centre `centre_o`, normal `normal_o` (any non-zero length, normalised here) and radius
    /// `radius > 0`.
    pub fn new(centre_o: &Vec3, normal_o: &Vec3, radius: f64) -> Result<Self> {
        check_finite("circle centre", centre_o.as_slice())?;
        let normal = unit("circle normal", normal_o)?;
        check_radius("circle radius", radius)?;
        Ok(Self { centre: *centre_o, normal, radius })
    }

    /// The centre (object frame).
    #[inline]
    pub fn centre(&self) -> Vec3 {
        self.centre
    }
    /// The unit normal (object frame).
    #[inline]
    pub fn normal(&self) -> Vec3 {
        self.normal
    }
    /// The radius.
    #[inline]
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The contour point at angle `t` (object frame), `centre + R (cos t e1 + sin t e2)` for a fixed
    /// orthonormal basis `(e1, e2)` of the circle's plane.
    pub fn point_at(&self, t: f64) -> Vec3 {
        let e1 = orthogonal(&self.normal);
        let e2 = self.normal.cross(&e1);
        let (s, c) = libm::sincos(t);
        self.centre + (e1 * c + e2 * s) * self.radius
    }

    /// The image ellipse and the plane `1/Z = A x + B y + C` of the circle, seen from `c_from_o`
    /// ([`Ellipse::from_circle`]).
    ///
    /// Errors: a pose that is not rigid, a circle not entirely in front of the camera (`NonPositiveDepth`
    /// with its lowest depth), a circle whose plane contains the optical centre (its image is a segment).
    pub fn project(&self, c_from_o: &Pose) -> Result<Ellipse> {
        check_pose("cMo", c_from_o)?;
        let centre = (c_from_o * Point3::from(self.centre)).coords;
        Ok(Ellipse::from_circle(&centre, &(c_from_o.rotation * self.normal), self.radius)?)
    }
}

/// A sphere of the object frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    centre: Vec3,
    radius: f64,
}

impl Sphere {
    /// The sphere of centre `centre_o` and radius `radius > 0`.
    pub fn new(centre_o: &Vec3, radius: f64) -> Result<Self> {
        check_finite("sphere centre", centre_o.as_slice())?;
        check_radius("sphere radius", radius)?;
        Ok(Self { centre: *centre_o, radius })
    }

    /// The centre (object frame).
    #[inline]
    pub fn centre(&self) -> Vec3 {
        self.centre
    }
    /// The radius.
    #[inline]
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The image ellipse of the sphere's limb, with the plane `1/Z = A x + B y + C` of its limb circle, seen
    /// from `c_from_o` ([`Ellipse::from_sphere`]).
    ///
    /// Errors: a pose that is not rigid, a sphere not entirely in front of the camera (`Z0 − R ≤ 0`, which
    /// covers a camera inside it).
    pub fn project(&self, c_from_o: &Pose) -> Result<Ellipse> {
        check_pose("cMo", c_from_o)?;
        let centre = (c_from_o * Point3::from(self.centre)).coords;
        Ok(Ellipse::from_sphere(&centre, self.radius)?)
    }
}

/// An infinite circular cylinder of the object frame: a point of its axis, the unit axis direction, the
/// radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder3 {
    point: Vec3,
    direction: Vec3,
    radius: f64,
}

impl Cylinder3 {
    /// The cylinder of axis through `point_o` along `direction_o` (any non-zero length, normalised here) and
    /// radius `radius > 0`.
    pub fn new(point_o: &Vec3, direction_o: &Vec3, radius: f64) -> Result<Self> {
        check_finite("cylinder axis point", point_o.as_slice())?;
        let direction = unit("cylinder axis direction", direction_o)?;
        check_radius("cylinder radius", radius)?;
        Ok(Self { point: *point_o, direction, radius })
    }

    /// A point of the axis (object frame).
    #[inline]
    pub fn point(&self) -> Vec3 {
        self.point
    }
    /// The unit axis direction (object frame).
    #[inline]
    pub fn direction(&self) -> Vec3 {
        self.direction
    }
    /// The radius.
    #[inline]
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The two limb lines seen from `c_from_o` ([`Cylinder::new`], numbered as ViSP's `vpCylinder`), each
    /// with the plane of the limbs for its `1/Z`.
    ///
    /// Errors: a pose that is not rigid, a camera inside or on the cylinder, a limb through the optical
    /// centre or whose image is at infinity.
    pub fn project(&self, c_from_o: &Pose) -> Result<Cylinder> {
        check_pose("cMo", c_from_o)?;
        let point = (c_from_o * Point3::from(self.point)).coords;
        Ok(Cylinder::new(&point, &(c_from_o.rotation * self.direction), self.radius)?)
    }
}

/// A planar polygon of the object frame, by its vertices in order (the contour is closed automatically;
/// it must not cross itself).
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon3 {
    vertices: Vec<Vec3>,
    normal: Vec3,
}

impl Polygon3 {
    /// The polygon of `vertices_o` (object frame).
    ///
    /// Errors: fewer than 3 vertices, a non-finite coordinate (`NonFiniteInput` naming the vertex), zero
    /// area, a vertex farther than `1e-9 ×` the polygon's diameter from its plane.
    pub fn new(vertices_o: &[Vec3]) -> Result<Self> {
        let n = vertices_o.len();
        let &[v0, _, _, ..] = vertices_o else {
            return Err(vs_core::Error::TooFewVertices { count: n }.into());
        };
        check_points("polygon vertices", vertices_o.iter().map(|v| v.as_slice()))?;
        // Newell's area vector about the first vertex, over the edges (v_k, v_{k+1 mod n}).
        let edges = vertices_o.iter().zip(vertices_o.iter().cycle().skip(1));
        let area_vector = edges.fold(Vec3::zeros(), |acc, (a, b)| acc + (a - v0).cross(&(b - v0)));
        let diameter =
            vertices_o.iter().flat_map(|a| vertices_o.iter().map(move |b| (a - b).norm())).fold(0.0, f64::max);
        let twice_area = area_vector.norm();
        if !(twice_area > 1e-12 * diameter * diameter) || !twice_area.is_finite() {
            return Err(vs_core::Error::Degenerate { input: "polygon", why: "its area is zero" }.into());
        }
        let normal = area_vector / twice_area;
        let centroid = vertices_o.iter().sum::<Vec3>() / n as f64;
        for (index, v) in vertices_o.iter().enumerate() {
            let off = normal.dot(&(v - centroid));
            if !(off.abs() <= COPLANARITY_TOLERANCE * diameter) {
                return Err(Error::Invalid {
                    input: "polygon vertices",
                    why: format!(
                        "not coplanar: vertex {index} is {off:.3e} m off the polygon's plane (tolerance {:.1e} m)",
                        COPLANARITY_TOLERANCE * diameter
                    ),
                });
            }
        }
        Ok(Self { vertices: vertices_o.to_vec(), normal })
    }

    /// The vertices (object frame).
    #[inline]
    pub fn vertices(&self) -> &[Vec3] {
        &self.vertices
    }
    /// The unit normal of the polygon's plane (object frame), counter-clockwise vertices seen from its tip.
    #[inline]
    pub fn normal(&self) -> Vec3 {
        self.normal
    }

    /// The image polygon seen by `camera` from `c_from_o`: its vertices' pixels (distorted if the camera is),
    /// normalized coordinates and depths, the dense [`Moments`] of the region (exact: a planar polygon
    /// projects to a polygon) and the [`DepthPlane`] of the polygon's plane.
    ///
    /// Errors: a pose that is not rigid, a vertex on or behind the image plane (`PointBehindCamera` naming
    /// it), a plane through the optical centre (the image has no area).
    pub fn project(&self, camera: &Camera, c_from_o: &Pose) -> Result<ImagePolygon> {
        check_pose("cMo", c_from_o)?;
        let mut normalized = Vec::with_capacity(self.vertices.len());
        let mut depths = Vec::with_capacity(self.vertices.len());
        for (index, v) in self.vertices.iter().enumerate() {
            let p = c_from_o * Point3::from(*v);
            if !(p.z > 0.0) {
                return Err(Error::PointBehindCamera { input: "polygon vertices", index, depth: p.z });
            }
            normalized.push(Vec2::new(p.x / p.z, p.y / p.z));
            depths.push(p.z);
        }
        let pixels: Vec<Vec2> = normalized.iter().map(|m| camera.pixel(m.x, m.y)).collect();
        let moments = Moments::from_polygon(&normalized)?;
        let Some(v0) = self.vertices.first() else {
            return Err(vs_core::Error::TooFewVertices { count: 0 }.into());
        };
        let point = (c_from_o * Point3::from(*v0)).coords;
        let normal = c_from_o.rotation * self.normal;
        if !(normal.dot(&point).abs() > 1e-12 * point.norm()) {
            return Err(vs_core::Error::Degenerate {
                input: "polygon",
                why: "its plane passes through the optical centre: its image is a segment",
            }
            .into());
        }
        let plane = DepthPlane::from_point_normal(&point, &normal)?;
        let inside_image = pixels.iter().all(|uv| camera.in_image(uv));
        Ok(ImagePolygon { pixels, normalized, depths, moments, plane, inside_image })
    }
}

/// The image of a [`Polygon3`]: per vertex its pixel, normalized coordinates and depth, and the region's
/// moments with the plane they move with.
#[derive(Debug, Clone, PartialEq)]
pub struct ImagePolygon {
    pixels: Vec<Vec2>,
    normalized: Vec<Vec2>,
    depths: Vec<f64>,
    moments: Moments,
    plane: DepthPlane,
    inside_image: bool,
}

impl ImagePolygon {
    /// The vertices' pixels `(u, v)`, distorted if the camera has distortion.
    #[inline]
    pub fn pixels(&self) -> &[Vec2] {
        &self.pixels
    }
    /// The vertices' undistorted normalized coordinates `(x, y)`.
    #[inline]
    pub fn normalized(&self) -> &[Vec2] {
        &self.normalized
    }
    /// The vertices' depths `Z` (camera frame).
    #[inline]
    pub fn depths(&self) -> &[f64] {
        &self.depths
    }
    /// The dense moments of the image region, in normalized coordinates ([`Moments::from_polygon`]).
    #[inline]
    pub fn moments(&self) -> &Moments {
        &self.moments
    }
    /// The polygon's plane `1/Z = A x + B y + C`, for the moments' interaction matrices.
    #[inline]
    pub fn plane(&self) -> &DepthPlane {
        &self.plane
    }
    /// Whether every vertex, hence the whole polygon, is inside the image.
    #[inline]
    pub fn inside_image(&self) -> bool {
        self.inside_image
    }
}
