//! A scene of targets and obstacles for visibility and range sensing, on parry3d-f64. This is the one file
//! that touches parry and its glam types: everything public here speaks nalgebra (`Vec3`, [`Pose`]), and
//! the conversions live in the private adapter functions at the end of the file.
//!
//! * [`Scene`]: bodies ([`Shape`]: balls, cuboids, cylinders, convex polyhedra, half-spaces) with poses
//!   `wMb` in the world frame, each a [`Role::Target`] or a [`Role::Obstacle`] (both occlude).
//! * [`Scene::visibility`]: a feature point is visible when it is in front of the camera, inside the image
//!   and not occluded — the ray from the optical centre to the point hits no body closer than the point
//!   (less [`Scene::occlusion_tolerance`], so that a point on a target's surface is not hidden by that
//!   surface itself).
//! * [`RangeSensor`]s: rays rigidly attached to the camera (origin and axis in the camera frame) that read
//!   the distance to the first surface and its normal ([`RangeReading`]), which give the
//!   [`Range`] feature of the proximity-sensor tasks [6.103]–[6.106].
//!
//! ```
//! use vs_core::math::{Pose, Vec3};
//! use vs_sim::camera::Camera;
//! use vs_sim::scene::{Role, Scene, Shape, Visibility};
//! let mut scene = Scene::new();
//! // A ball of radius 5 cm half-way between the camera (at the origin, looking along z) and the point.
//! let ball = scene.add("ball", Role::Obstacle, Shape::Ball { radius: 0.05 }, &Pose::translation(0.0, 0.0, 0.5))?;
//! let cam = Camera::scenario();
//! let seen = scene.visibility(&cam, &Pose::identity(), &Vec3::new(0.0, 0.0, 1.0))?;
//! assert!(matches!(seen, Visibility::Occluded { by, .. } if by == ball));
//! assert!(scene.visibility(&cam, &Pose::identity(), &Vec3::new(0.2, 0.0, 1.0))?.is_visible());
//! # Ok::<(), vs_sim::Error>(())
//! ```
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]
// `!(x > y)` is used on purpose: it rejects NaN as well.

use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::projection::{check_points, check_pose, unit};
use nalgebra::{Point3, UnitQuaternion};
use parry3d_f64::math::{Pose as ParryPose, Vector as ParryVector};
use parry3d_f64::query::Ray;
use parry3d_f64::shape::SharedShape;
use vs_core::error::check_finite;
use vs_core::features::range::Range;
use vs_core::math::{Pose, Vec2, Vec3};

/// The default [`Scene::occlusion_tolerance`] (m).
pub const DEFAULT_OCCLUSION_TOLERANCE: f64 = 1e-6;

/// The geometry of a body, in its own frame.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// A ball centred on the body origin.
    Ball {
        /// Radius (m), > 0.
        radius: f64,
    },
    /// A box centred on the body origin, aligned with its axes.
    Cuboid {
        /// Half the side lengths along x, y, z (m), each > 0.
        half_extents: Vec3,
    },
    /// A finite solid cylinder centred on the body origin, its axis along the body's **z** axis.
    Cylinder {
        /// Half the length along z (m), > 0.
        half_height: f64,
        /// Radius (m), > 0.
        radius: f64,
    },
    /// The convex hull of points (body frame); at least 4 of them not coplanar.
    ConvexHull {
        /// The points.
        points: Vec<Vec3>,
    },
    /// The solid half-space `{X : nᵀX ≤ 0}` bounded by the plane through the body origin with outward normal
    /// `n` (a floor, a wall): its surface is the plane `nᵀX = 0`.
    HalfSpace {
        /// The outward normal (any non-zero length, normalised).
        outward_normal: Vec3,
    },
}

/// What a body is for. Both roles occlude.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Role {
    /// An object the features are on.
    Target,
    /// Anything else in the way.
    Obstacle,
}

/// The handle of a body in its [`Scene`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BodyId(usize);

impl BodyId {
    /// The body's index, in the order the bodies were added.
    #[inline]
    pub fn index(self) -> usize {
        self.0
    }
}

/// A body of a [`Scene`]: a named shape with a pose `wMb` (`w_from_b`).
#[derive(Debug, Clone)]
pub struct Body {
    name: String,
    role: Role,
    shape: Shape,
    w_from_b: Pose,
    collider: SharedShape,
    /// `wMb` composed with the shape's own placement in parry (a z-axis cylinder), in parry's types.
    collider_pose: ParryPose,
}

impl Body {
    /// The name given to [`Scene::add`].
    #[inline]
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Target or obstacle.
    #[inline]
    pub fn role(&self) -> Role {
        self.role
    }
    /// The shape, in the body frame.
    #[inline]
    pub fn shape(&self) -> &Shape {
        &self.shape
    }
    /// The pose `wMb` of the body in the world frame.
    #[inline]
    pub fn w_from_b(&self) -> &Pose {
        &self.w_from_b
    }
}

/// The first surface a ray meets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayHit {
    /// The body hit.
    pub body: BodyId,
    /// Distance from the ray origin (m); 0 when the origin is inside a solid body.
    pub distance: f64,
    /// The hit point (world frame).
    pub point_w: Vec3,
    /// The unit outward surface normal at the hit (world frame); zero when the origin is inside a body.
    pub normal_w: Vec3,
}

/// Whether a feature point is seen, and if not, why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Visibility {
    /// In front of the camera, inside the image, not occluded.
    Visible,
    /// On or behind the image plane.
    BehindCamera {
        /// Its depth `Z` in the camera frame (≤ 0).
        depth: f64,
    },
    /// In front of the camera but outside the image.
    OutsideImage {
        /// Its pixel (distorted if the camera is).
        pixel: Vec2,
    },
    /// Hidden by a body: the ray from the optical centre meets it before the point.
    Occluded {
        /// The body in the way.
        by: BodyId,
        /// The distance from the optical centre to the occluding surface (m).
        distance: f64,
    },
}

impl Visibility {
    /// `true` for [`Visibility::Visible`].
    #[inline]
    pub fn is_visible(&self) -> bool {
        matches!(self, Visibility::Visible)
    }
}

/// A range (proximity) sensor rigidly attached to the camera: a ray of origin `origin_c` and unit axis
/// `axis_c` in the camera frame, reading up to `max_range`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeSensor {
    origin_c: Vec3,
    axis_c: Vec3,
    max_range: f64,
}

impl RangeSensor {
    /// A sensor at `origin_c` along `axis_c` (any non-zero length, normalised here), reading up to
    /// `max_range > 0` m (may be `f64::INFINITY`).
    pub fn new(origin_c: &Vec3, axis_c: &Vec3, max_range: f64) -> Result<Self> {
        check_finite("range sensor origin", origin_c.as_slice())?;
        let axis_c = unit("range sensor axis", axis_c)?;
        if !(max_range > 0.0) {
            return Err(Error::InvalidOption {
                option: "range sensor max_range",
                why: "must be > 0",
                value: max_range,
            });
        }
        Ok(Self { origin_c: *origin_c, axis_c, max_range })
    }

    /// A sensor at the optical centre along the optical axis [6.103].
    pub fn optical_axis(max_range: f64) -> Result<Self> {
        Self::new(&Vec3::zeros(), &Vec3::z(), max_range)
    }

    /// The four-sensor rig of the planar rest [6.104]–[6.106]: four sensors parallel to the optical axis at
    /// `(±h, ±h, 0)` in the camera frame (`h > 0`), in the order `(+h, +h)`, `(−h, +h)`, `(−h, −h)`,
    /// `(+h, −h)`. On a plane their stacked `4 × 6` interaction matrix has rank 3; its kernel is the motions
    /// that keep the plane in place, `(vx, vy, ωz)` for a plane facing the camera.
    pub fn planar_rest_rig(half_side: f64, max_range: f64) -> Result<[Self; 4]> {
        if !(half_side > 0.0 && half_side.is_finite()) {
            return Err(Error::InvalidOption {
                option: "planar rest rig half_side",
                why: "must be finite and > 0",
                value: half_side,
            });
        }
        let h = half_side;
        let at = |x: f64, y: f64| Self::new(&Vec3::new(x, y, 0.0), &Vec3::z(), max_range);
        Ok([at(h, h)?, at(-h, h)?, at(-h, -h)?, at(h, -h)?])
    }

    /// The origin (camera frame).
    #[inline]
    pub fn origin_c(&self) -> Vec3 {
        self.origin_c
    }
    /// The unit axis (camera frame).
    #[inline]
    pub fn axis_c(&self) -> Vec3 {
        self.axis_c
    }
    /// The largest distance read.
    #[inline]
    pub fn max_range(&self) -> f64 {
        self.max_range
    }
}

/// What a [`RangeSensor`] reads: the distance to the first surface along its axis and that surface's normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeReading {
    /// The distance `d` along the axis (m).
    pub distance: f64,
    /// The hit point `X = p + d a` (camera frame).
    pub point_c: Vec3,
    /// The unit outward surface normal at the hit (camera frame).
    pub normal_c: Vec3,
    /// The body hit.
    pub body: BodyId,
    /// The sensor's origin `p` (camera frame).
    pub origin_c: Vec3,
    /// The sensor's unit axis `a` (camera frame).
    pub axis_c: Vec3,
}

impl RangeReading {
    /// The range feature `s = d` with its interaction matrix `−(nᵀ, (X × n)ᵀ)/(nᵀa)` ([`Range::new`]).
    /// Errors: an axis parallel to the surface.
    pub fn feature(&self) -> Result<Range> {
        Ok(Range::new(self.distance, &self.origin_c, &self.axis_c, &self.normal_c)?)
    }
}

/// Targets and obstacles with poses in the world frame.
#[derive(Debug, Clone)]
pub struct Scene {
    bodies: Vec<Body>,
    occlusion_tolerance: f64,
}

impl Default for Scene {
    fn default() -> Self {
        Self::new()
    }
}

impl Scene {
    /// An empty scene with the [`DEFAULT_OCCLUSION_TOLERANCE`].
    pub fn new() -> Self {
        Self { bodies: Vec::new(), occlusion_tolerance: DEFAULT_OCCLUSION_TOLERANCE }
    }

    /// The same scene with another occlusion tolerance (m, finite, ≥ 0): a surface closer to the optical
    /// centre than the point by less than this does not occlude it.
    pub fn with_occlusion_tolerance(mut self, tolerance: f64) -> Result<Self> {
        if !(tolerance >= 0.0 && tolerance.is_finite()) {
            return Err(Error::InvalidOption {
                option: "occlusion_tolerance",
                why: "must be finite and ≥ 0",
                value: tolerance,
            });
        }
        self.occlusion_tolerance = tolerance;
        Ok(self)
    }

    /// The occlusion tolerance (m).
    #[inline]
    pub fn occlusion_tolerance(&self) -> f64 {
        self.occlusion_tolerance
    }

    /// Adds a body of `shape` at `w_from_b` and returns its handle.
    ///
    /// Errors: a pose that is not rigid, a non-finite or non-positive size, a convex hull of fewer than 4
    /// non-coplanar points, a zero half-space normal.
    pub fn add(&mut self, name: impl Into<String>, role: Role, shape: Shape, w_from_b: &Pose) -> Result<BodyId> {
        check_pose("wMb", w_from_b)?;
        let collider = collider(&shape)?;
        let collider_pose = collider_pose(&shape, w_from_b);
        let id = BodyId(self.bodies.len());
        self.bodies.push(Body { name: name.into(), role, shape, w_from_b: *w_from_b, collider, collider_pose });
        Ok(id)
    }

    /// [`Scene::add`] with [`Role::Target`].
    pub fn add_target(&mut self, name: impl Into<String>, shape: Shape, w_from_b: &Pose) -> Result<BodyId> {
        self.add(name, Role::Target, shape, w_from_b)
    }

    /// [`Scene::add`] with [`Role::Obstacle`].
    pub fn add_obstacle(&mut self, name: impl Into<String>, shape: Shape, w_from_b: &Pose) -> Result<BodyId> {
        self.add(name, Role::Obstacle, shape, w_from_b)
    }

    /// Moves a body (a moving target). Errors: an unknown handle, a pose that is not rigid.
    pub fn set_pose(&mut self, id: BodyId, w_from_b: &Pose) -> Result<()> {
        check_pose("wMb", w_from_b)?;
        let n = self.bodies.len();
        let body = self.bodies.get_mut(id.0).ok_or_else(|| unknown_body(id, n))?;
        body.w_from_b = *w_from_b;
        body.collider_pose = collider_pose(&body.shape, w_from_b);
        Ok(())
    }

    /// The body of handle `id`, if it is one of this scene's.
    #[inline]
    pub fn body(&self, id: BodyId) -> Option<&Body> {
        self.bodies.get(id.0)
    }

    /// The bodies with their handles, in the order they were added.
    pub fn bodies(&self) -> impl Iterator<Item = (BodyId, &Body)> {
        self.bodies.iter().enumerate().map(|(i, b)| (BodyId(i), b))
    }

    /// The number of bodies.
    #[inline]
    pub fn len(&self) -> usize {
        self.bodies.len()
    }

    /// Whether the scene has no body.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// The first surface met by the ray from `origin_w` along `direction_w` (any non-zero length) within
    /// `max_distance` (m, > 0, may be infinite), all in the world frame. Bodies are solid: from inside one the
    /// hit is at distance 0.
    pub fn cast_ray(&self, origin_w: &Vec3, direction_w: &Vec3, max_distance: f64) -> Result<Option<RayHit>> {
        check_finite("ray origin", origin_w.as_slice())?;
        let direction_w = unit("ray direction", direction_w)?;
        if !(max_distance > 0.0) {
            return Err(Error::InvalidOption { option: "ray max_distance", why: "must be > 0", value: max_distance });
        }
        Ok(self.first_hit(origin_w, &direction_w, max_distance))
    }

    /// Whether the point `point_w` (world frame) is seen by `camera` at pose `w_from_c` (`wMc`): in front of
    /// the camera, inside the image, and not occluded by any body (targets included) closer to the optical
    /// centre than the point less [`Scene::occlusion_tolerance`].
    ///
    /// Errors: a pose that is not rigid, a non-finite point.
    pub fn visibility(&self, camera: &Camera, w_from_c: &Pose, point_w: &Vec3) -> Result<Visibility> {
        check_pose("wMc", w_from_c)?;
        check_finite("feature point", point_w.as_slice())?;
        Ok(self.visibility_unchecked(camera, w_from_c, point_w))
    }

    /// [`Scene::visibility`] of each point of `points_w` (world frame).
    ///
    /// Errors: a pose that is not rigid, a non-finite point (`NonFiniteInput` naming it).
    pub fn visibility_all(&self, camera: &Camera, w_from_c: &Pose, points_w: &[Vec3]) -> Result<Vec<Visibility>> {
        check_pose("wMc", w_from_c)?;
        check_points("feature points", points_w.iter().map(|p| p.as_slice()))?;
        Ok(points_w.iter().map(|p| self.visibility_unchecked(camera, w_from_c, p)).collect())
    }

    fn visibility_unchecked(&self, camera: &Camera, w_from_c: &Pose, point_w: &Vec3) -> Visibility {
        let p_c = w_from_c.inverse_transform_point(&Point3::from(*point_w));
        if !(p_c.z > 0.0) {
            return Visibility::BehindCamera { depth: p_c.z };
        }
        let pixel = camera.pixel(p_c.x / p_c.z, p_c.y / p_c.z);
        if !camera.in_image(&pixel) {
            return Visibility::OutsideImage { pixel };
        }
        let centre_w = w_from_c.translation.vector;
        let to_point = point_w - centre_w;
        let distance = to_point.norm();
        let reach = distance - self.occlusion_tolerance;
        if !(reach > 0.0) {
            return Visibility::Visible;
        }
        match self.first_hit(&centre_w, &(to_point / distance), reach) {
            Some(hit) => Visibility::Occluded { by: hit.body, distance: hit.distance },
            None => Visibility::Visible,
        }
    }

    /// What `sensor` reads from the camera at `w_from_c` (`wMc`): `None` when no surface is within its range.
    ///
    /// Errors: a pose that is not rigid, a sensor whose origin is inside a body.
    pub fn range(&self, w_from_c: &Pose, sensor: &RangeSensor) -> Result<Option<RangeReading>> {
        check_pose("wMc", w_from_c)?;
        let origin_w = (w_from_c * Point3::from(sensor.origin_c)).coords;
        let axis_w = w_from_c.rotation * sensor.axis_c;
        let Some(hit) = self.first_hit(&origin_w, &axis_w, sensor.max_range) else {
            return Ok(None);
        };
        if !(hit.normal_w.norm() > 0.5) {
            return Err(Error::Invalid {
                input: "range sensor",
                why: format!(
                    "its origin {:?} (camera frame) is inside body `{}`",
                    sensor.origin_c.as_slice(),
                    self.body(hit.body).map_or("", Body::name)
                ),
            });
        }
        Ok(Some(RangeReading {
            distance: hit.distance,
            point_c: sensor.origin_c + sensor.axis_c * hit.distance,
            normal_c: w_from_c.rotation.inverse() * hit.normal_w,
            body: hit.body,
            origin_c: sensor.origin_c,
            axis_c: sensor.axis_c,
        }))
    }

    /// The [`Range`] features of `sensors` from the camera at `w_from_c`, in order (to stack them, e.g. the
    /// four of [`RangeSensor::planar_rest_rig`]).
    ///
    /// Errors: those of [`Scene::range`] and [`RangeReading::feature`], and a sensor that reads nothing.
    pub fn range_features(&self, w_from_c: &Pose, sensors: &[RangeSensor]) -> Result<Vec<Range>> {
        sensors
            .iter()
            .enumerate()
            .map(|(i, s)| {
                self.range(w_from_c, s)?
                    .ok_or_else(|| Error::Invalid {
                        input: "range sensor",
                        why: format!("sensor {i} meets no surface within its range {} m", s.max_range),
                    })?
                    .feature()
            })
            .collect()
    }

    /// The nearest hit over all bodies; `direction_w` is unit, so parry's time of impact is a distance.
    fn first_hit(&self, origin_w: &Vec3, direction_w: &Vec3, max_distance: f64) -> Option<RayHit> {
        let ray = Ray::new(to_parry(origin_w), to_parry(direction_w));
        let mut best: Option<RayHit> = None;
        for (i, body) in self.bodies.iter().enumerate() {
            let reach = best.map_or(max_distance, |b| b.distance);
            let Some(hit) = body.collider.cast_ray_and_get_normal(&body.collider_pose, &ray, reach, true) else {
                continue;
            };
            if best.is_some_and(|b| hit.time_of_impact >= b.distance) {
                continue;
            }
            let normal = from_parry(hit.normal);
            let norm = normal.norm();
            let normal_w = if norm > 0.0 { normal / norm } else { Vec3::zeros() };
            best = Some(RayHit {
                body: BodyId(i),
                distance: hit.time_of_impact,
                point_w: origin_w + direction_w * hit.time_of_impact,
                normal_w,
            });
        }
        best
    }
}

fn unknown_body(id: BodyId, count: usize) -> Error {
    Error::Invalid { input: "body id", why: format!("{} is not a body of this scene ({count} bodies)", id.0) }
}

/// A size: finite and > 0.
fn positive(input: &'static str, value: f64) -> Result<f64> {
    crate::simulator::check_positive(input, value).map(|()| value)
}

/// Whether `points` span a volume: a point off the plane of three spread-out ones by more than `1e-9 ×` the
/// spread.
fn has_volume(points: &[Vec3]) -> bool {
    let Some(p0) = points.first() else { return false };
    let farthest = |f: &dyn Fn(&Vec3) -> f64| {
        points.iter().map(|p| (f(p), *p)).fold((0.0, *p0), |a, b| if b.0 > a.0 { b } else { a })
    };
    let (spread, p1) = farthest(&|p| (p - p0).norm());
    if !(spread > 0.0) {
        return false;
    }
    let u = (p1 - p0) / spread;
    let (off_line, p2) = farthest(&|p| (p - p0).cross(&u).norm());
    if !(off_line > 1e-9 * spread) {
        return false;
    }
    let n = (p2 - p0).cross(&u).normalize();
    let (off_plane, _) = farthest(&|p| n.dot(&(p - p0)).abs());
    off_plane > 1e-9 * spread
}

// ---- The parry / glam adapter: the only place where their types appear. ----

/// nalgebra → glam.
#[inline]
fn to_parry(v: &Vec3) -> ParryVector {
    (*v).into()
}

/// glam → nalgebra.
#[inline]
fn from_parry(v: ParryVector) -> Vec3 {
    v.into()
}

/// `wMb` (nalgebra) → parry's pose, composed with the placement of parry's primitive in the body frame:
/// parry's cylinders are along y, ours along z (`Rx(π/2)` maps y to z).
fn collider_pose(shape: &Shape, w_from_b: &Pose) -> ParryPose {
    let mut rotation = UnitQuaternion::from_rotation_matrix(&w_from_b.rotation);
    if matches!(shape, Shape::Cylinder { .. }) {
        rotation *= UnitQuaternion::from_axis_angle(&Vec3::x_axis(), core::f64::consts::FRAC_PI_2);
    }
    ParryPose::from_parts(to_parry(&w_from_b.translation.vector), rotation.into())
}

/// The parry shape of a [`Shape`], validated.
fn collider(shape: &Shape) -> Result<SharedShape> {
    Ok(match shape {
        Shape::Ball { radius } => SharedShape::ball(positive("ball radius", *radius)?),
        Shape::Cuboid { half_extents: h } => SharedShape::cuboid(
            positive("cuboid half extent x", h.x)?,
            positive("cuboid half extent y", h.y)?,
            positive("cuboid half extent z", h.z)?,
        ),
        Shape::Cylinder { half_height, radius } => SharedShape::cylinder(
            positive("cylinder half height", *half_height)?,
            positive("cylinder radius", *radius)?,
        ),
        Shape::ConvexHull { points } => {
            check_points("convex hull points", points.iter().map(|p| p.as_slice()))?;
            if points.len() < 4 {
                return Err(Error::TooFewInputs { input: "convex hull points", needed: 4, got: points.len() });
            }
            if !has_volume(points) {
                return Err(Error::DegenerateConfiguration {
                    input: "convex hull points",
                    why: "their convex hull has no volume (all points coplanar to 1e-9 of their spread)",
                });
            }
            let pts: Vec<ParryVector> = points.iter().map(to_parry).collect();
            SharedShape::convex_hull(&pts).ok_or(Error::DegenerateConfiguration {
                input: "convex hull points",
                why: "parry could not build their convex hull",
            })?
        }
        Shape::HalfSpace { outward_normal } => {
            SharedShape::halfspace(to_parry(&unit("half-space normal", outward_normal)?))
        }
    })
}
