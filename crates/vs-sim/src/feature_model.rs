//! What a closed loop servoes on: a [`FeatureModel`] turns a pose `cMo` into the rows of `s` and `L_s`
//! [6.2]–[6.4] (and, at the desired pose `c*Mo`, into `s*` and `L_{s*}`). The free-flying simulator
//! ([`crate::simulator::simulate`]) and the robot loop ([`crate::robot_loop`]) stack these rows and hand them
//! to vs-core's laws; no law is written here.
//!
//! Models: object [`Points`] (measured through the [`Sensor`]: pixel noise, the controller's intrinsics and
//! depth errors), the image lines `(ρ, θ)` of a polygon's edges ([`PolygonLines`]), the ellipse of a
//! sphere or a circle ([`EllipseModel`]), the normalized moments of a polygon ([`PolygonMoments`]), rows
//! computed by a closure ([`FnModel`]) and any list of these ([`Mixed`]). Only point measurements carry
//! noise and calibration errors; the other models are exact projections.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::camera::{Camera, PixelNoise, add_noise};
use crate::error::{Error, Result};
use crate::projection::{Circle3, Polygon3, Sphere};
use crate::simulator::ControllerModel;
use nalgebra::Point3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use vs_core::features::Feature;
use vs_core::features::line::Line;
use vs_core::features::moments::{
    AlphaReference, MomentAlpha, MomentAreaNormalized, MomentCentroidNormalized, Moments, Normalization,
};
use vs_core::features::point::Point;
use vs_core::intrinsics::Intrinsics;
use vs_core::math::{Pose, Vec2, Vec3};

/// The measurement chain of the controller: the true camera (pixels), pixel noise from a seeded generator,
/// and the intrinsics and depth scale the controller believes ([`ControllerModel`]).
#[derive(Debug, Clone)]
pub struct Sensor {
    camera: Camera,
    model: Intrinsics,
    depth_scale: f64,
    noise: PixelNoise,
    rng: ChaCha8Rng,
}

impl Sensor {
    /// The sensor of `camera` with the controller's `model`, pixel `noise` seeded by `seed`.
    pub fn new(camera: &Camera, model: &ControllerModel, noise: &PixelNoise, seed: u64) -> Self {
        Self {
            camera: *camera,
            model: model.intrinsics.unwrap_or(camera.intrinsics),
            depth_scale: model.depth_scale,
            noise: *noise,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// The simulated camera.
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The image point of `p_o` seen from `c_from_o` as the controller builds it (noisy or not), with its
    /// modelled depth; `None` behind the camera.
    pub fn point(&mut self, c_from_o: &Pose, p_o: &Vec3, noisy: bool) -> Result<Option<Point>> {
        self.point_c(&(c_from_o * Point3::from(*p_o)).coords, noisy)
    }

    /// [`Sensor::point`] of a point already in the camera frame, `p_c` (the loops move each object point
    /// into the camera frame once per iteration, for this and for the field-of-view test).
    #[inline(always)]
    pub fn point_c(&mut self, p_c: &Vec3, noisy: bool) -> Result<Option<Point>> {
        if !(p_c.z > 0.0) {
            return Ok(None);
        }
        let mut uv = self.camera.pixel(p_c.x / p_c.z, p_c.y / p_c.z);
        // σ = 0 without rounding leaves the pixel as it is: no call (a NaN or negative σ still goes on to
        // be refused there).
        if noisy && (self.noise.sigma != 0.0 || self.noise.quantize) {
            add_noise(&mut uv, &self.noise, &mut self.rng)?;
        }
        Ok(Some(self.modelled(&uv, p_c.z)?))
    }

    /// The point the controller builds from pixel `uv` of a point at true depth `z`: normalized with its
    /// intrinsics, depth scaled as it models it.
    #[inline]
    pub fn modelled(&self, uv: &Vec2, z: f64) -> vs_core::Result<Point> {
        let cam = Camera { intrinsics: self.model, ..self.camera };
        let n = cam.normalized(uv.x, uv.y);
        Point::new(n.x, n.y, z * self.depth_scale)
    }
}

/// Rows of `s`, `L_s` and their angle flags, appended by the models (reused from one iteration to the next).
#[derive(Debug, Clone, Default)]
pub struct Rows {
    /// `s`.
    pub s: Vec<f64>,
    /// The rows of `L_s`.
    pub l: Vec<[f64; 6]>,
    /// Whether each component is an angle (its error is wrapped to `(−π, π]`).
    pub angles: Vec<bool>,
}

impl Rows {
    /// Empties the rows.
    pub fn clear(&mut self) {
        self.s.clear();
        self.l.clear();
        self.angles.clear();
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.s.len()
    }

    /// Whether there is no row.
    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
    }

    /// Appends every component of a vs-core feature.
    ///
    /// Errors: a feature of more than [`MAX_FEATURE_DIM`](vs_core::features::MAX_FEATURE_DIM) components
    /// (`CapacityExceeded`).
    pub fn push_feature<F: Feature + ?Sized>(&mut self, f: &F) -> vs_core::Result<()> {
        const MAX: usize = vs_core::features::MAX_FEATURE_DIM;
        let dim = f.dim();
        let mut s = [0.0; MAX];
        let mut l = [[0.0; 6]; MAX];
        let (Some(s), Some(l)) = (s.get_mut(..dim), l.get_mut(..dim)) else {
            return Err(vs_core::Error::CapacityExceeded { input: f.name(), needed: dim, capacity: MAX });
        };
        f.write(s, l);
        self.s.extend_from_slice(s);
        self.l.extend_from_slice(l);
        self.angles.extend((0..dim).map(|i| f.is_angle(i)));
        Ok(())
    }
}

/// Pushes the rows `s`, `L_s` against `s*`, `L_{s*}` onto `stack` in chunks of at most
/// [`MAX_FEATURE_DIM`](vs_core::features::MAX_FEATURE_DIM) rows (one chunk is one stack entry); `angles`
/// flags the components whose error is wrapped. The one way runtime-sized rows reach a vs-core stack.
///
/// Errors: fewer rows of `L_s`, `s*`, `L_{s*}` or angle flags than of `s` (`SizeMismatch`).
pub(crate) fn push_rows<const K: usize>(
    stack: &mut vs_core::stack::Stack<K>,
    current: (&[f64], &[[f64; 6]]),
    desired: (&[f64], &[[f64; 6]]),
    angles: Option<&[bool]>,
) -> vs_core::Result<()> {
    const MAX: usize = vs_core::features::MAX_FEATURE_DIM;
    let n = current.0.len();
    let l = first_rows("rows of L_s", current.1, n)?;
    let s_star = first_rows("s*", desired.0, n)?;
    let l_star = first_rows("rows of L_s*", desired.1, n)?;
    let mut angles = angles.map(|a| first_rows("angle flags", a, n)).transpose()?.map(|a| a.chunks(MAX));
    let chunks = current.0.chunks(MAX).zip(l.chunks(MAX)).zip(s_star.chunks(MAX).zip(l_star.chunks(MAX)));
    for ((s, l), (s_star, l_star)) in chunks {
        let angles = angles.as_mut().and_then(Iterator::next);
        let c = Chunk { s, l, angles };
        let d = Chunk { s: s_star, l: l_star, angles };
        stack.push(&c, &d, vs_core::features::Select::ALL)?;
    }
    Ok(())
}

/// The first `n` of `rows`; `SizeMismatch` naming `input` if there are fewer.
fn first_rows<'a, T>(input: &'static str, rows: &'a [T], n: usize) -> vs_core::Result<&'a [T]> {
    rows.get(..n).ok_or(vs_core::Error::SizeMismatch { input, expected: n, got: rows.len() })
}

/// Rows `s`, `L_s` of one chunk of rows, as a vs-core feature.
struct Chunk<'a> {
    s: &'a [f64],
    l: &'a [[f64; 6]],
    angles: Option<&'a [bool]>,
}

impl Feature for Chunk<'_> {
    fn name(&self) -> &'static str {
        "rows"
    }
    fn dim(&self) -> usize {
        self.s.len()
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        s.iter_mut().zip(self.s).for_each(|(to, from)| *to = *from);
        l.iter_mut().zip(self.l).for_each(|(to, from)| *to = *from);
    }
    fn is_angle(&self, i: usize) -> bool {
        self.angles.and_then(|a| a.get(i).copied()).unwrap_or(false)
    }
}

/// What a model saw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Observed {
    /// Every row was written.
    Seen,
    /// Point `usize` of [`FeatureModel::points`] is behind the camera: no row is usable.
    Behind(usize),
}

/// What produces `s` and `L_s` from a pose `cMo`.
pub trait FeatureModel {
    /// Appends the rows of `s` and `L_s` seen from `c_from_o` through `sensor` (with pixel noise when
    /// `noisy`) to `rows`; [`Observed::Behind`] when a point of the model is behind the camera.
    fn observe(&mut self, c_from_o: &Pose, sensor: &mut Sensor, noisy: bool, rows: &mut Rows) -> Result<Observed>;

    /// The object points whose visibility the loops record (and test for occlusion), object frame.
    fn points(&self) -> &[Vec3];
}

/// Object points, `s = (x_i, y_i)` measured through the [`Sensor`] [6.11]–[6.13].
#[derive(Debug, Clone, PartialEq)]
pub struct Points {
    points_o: Vec<Vec3>,
}

impl Points {
    /// The points `points_o` (object frame; at least one, finite).
    pub fn new(points_o: &[Vec3]) -> Result<Self> {
        if points_o.is_empty() {
            return Err(Error::Invalid { input: "points", why: "at least one point is needed".into() });
        }
        for p in points_o {
            vs_core::error::check_finite("points", p.as_slice())?;
        }
        Ok(Self { points_o: points_o.to_vec() })
    }
}

impl FeatureModel for Points {
    fn observe(&mut self, c_from_o: &Pose, sensor: &mut Sensor, noisy: bool, rows: &mut Rows) -> Result<Observed> {
        for (i, p) in self.points_o.iter().enumerate() {
            match sensor.point(c_from_o, p, noisy)? {
                Some(pt) => rows.push_feature(&pt)?,
                None => return Ok(Observed::Behind(i)),
            }
        }
        Ok(Observed::Seen)
    }

    fn points(&self) -> &[Vec3] {
        &self.points_o
    }
}

/// A plane `n·X + d = 0` moved from the object frame into the camera frame.
fn plane_in_camera(plane: &[f64; 4], c_from_o: &Pose) -> [f64; 4] {
    let n = c_from_o.rotation * Vec3::new(plane[0], plane[1], plane[2]);
    [n.x, n.y, n.z, plane[3] - n.dot(&c_from_o.translation.vector)]
}

/// `(ρ, θ)` of the image lines of the edges of a planar polygon [6.17]–[6.18]: each edge is the intersection
/// of the polygon's plane with the plane through the edge orthogonal to it, and the line's `1/Z` comes from
/// the polygon's plane ([`Line::from_planes`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PolygonLines {
    vertices: Vec<Vec3>,
    planes: Vec<[[f64; 4]; 2]>,
}

impl PolygonLines {
    /// The closed polygon `vertices_o` (at least 3; its first three not collinear).
    pub fn new(vertices_o: &[Vec3]) -> Result<Self> {
        let &[v0, v1, v2, ..] = vertices_o else {
            return Err(Error::Invalid {
                input: "polygon",
                why: format!("a polygon of at least 3 points is needed, got {}", vertices_o.len()),
            });
        };
        for p in vertices_o {
            vs_core::error::check_finite("polygon", p.as_slice())?;
        }
        let normal = (v1 - v0).cross(&(v2 - v0));
        if !(normal.norm() > 0.0) {
            return Err(Error::DegenerateConfiguration {
                input: "polygon",
                why: "its first three points are collinear",
            });
        }
        let n1 = normal / normal.norm();
        // One pair of planes per edge (v_i, v_{i+1 mod n}).
        let planes = (vertices_o.iter().zip(vertices_o.iter().cycle().skip(1)))
            .map(|(&p, &q)| {
                let n2 = (q - p).cross(&n1);
                let n2 = n2 / n2.norm();
                [[n1.x, n1.y, n1.z, -n1.dot(&p)], [n2.x, n2.y, n2.z, -n2.dot(&p)]]
            })
            .collect();
        Ok(Self { vertices: vertices_o.to_vec(), planes })
    }
}

impl FeatureModel for PolygonLines {
    fn observe(&mut self, c_from_o: &Pose, _: &mut Sensor, _: bool, rows: &mut Rows) -> Result<Observed> {
        if let Some(i) = behind(&self.vertices, c_from_o) {
            return Ok(Observed::Behind(i));
        }
        for [p1, p2] in &self.planes {
            let line = Line::from_planes(&plane_in_camera(p1, c_from_o), &plane_in_camera(p2, c_from_o))?;
            rows.push_feature(&line)?;
        }
        Ok(Observed::Seen)
    }

    fn points(&self) -> &[Vec3] {
        &self.vertices
    }
}

/// The first of `points_o` behind the camera at `c_from_o`.
fn behind(points_o: &[Vec3], c_from_o: &Pose) -> Option<usize> {
    points_o.iter().position(|p| !((c_from_o * Point3::from(*p)).z > 0.0))
}

/// The image ellipse `(xc, yc, n20, n11, n02)` of a sphere's limb or of a circle [6.19].
#[derive(Debug, Clone, PartialEq)]
pub struct EllipseModel {
    shape: Round,
    centre: [Vec3; 1],
}

/// What projects to an ellipse.
#[derive(Debug, Clone, PartialEq)]
enum Round {
    Sphere(Sphere),
    Circle(Circle3),
}

impl EllipseModel {
    /// The sphere of centre `centre_o` (object frame) and radius `radius`.
    pub fn sphere(centre_o: &Vec3, radius: f64) -> Result<Self> {
        Ok(Self { shape: Round::Sphere(Sphere::new(centre_o, radius)?), centre: [*centre_o] })
    }

    /// The circle of centre `centre_o`, normal `normal_o` (object frame) and radius `radius`.
    pub fn circle(centre_o: &Vec3, normal_o: &Vec3, radius: f64) -> Result<Self> {
        Ok(Self { shape: Round::Circle(Circle3::new(centre_o, normal_o, radius)?), centre: [*centre_o] })
    }
}

impl FeatureModel for EllipseModel {
    fn observe(&mut self, c_from_o: &Pose, _: &mut Sensor, _: bool, rows: &mut Rows) -> Result<Observed> {
        if behind(&self.centre, c_from_o).is_some() {
            return Ok(Observed::Behind(0));
        }
        match &self.shape {
            Round::Sphere(sphere) => rows.push_feature(&sphere.project(c_from_o)?)?,
            Round::Circle(circle) => rows.push_feature(&circle.project(c_from_o)?)?,
        }
        Ok(Observed::Seen)
    }

    fn points(&self) -> &[Vec3] {
        &self.centre
    }
}

/// The moments of a planar polygon's image of Tahri & Chaumette: `(x_n, y_n, a_n, α)` [6.40]–[6.41], the
/// normalisation (`Z*`, `a*`) and the reference of `α` taken from the desired pose (set by the first
/// [`FeatureModel::observe`] call, which the loops make at `c*Mo`).
#[derive(Debug, Clone, PartialEq)]
pub struct PolygonMoments {
    polygon: Polygon3,
    reference: Option<(Normalization, AlphaReference)>,
}

impl PolygonMoments {
    /// The polygon `vertices_o` (object frame, planar).
    pub fn new(vertices_o: &[Vec3]) -> Result<Self> {
        Ok(Self { polygon: Polygon3::new(vertices_o)?, reference: None })
    }

    /// The moments of the polygon's image at `c_from_o`.
    fn moments(
        &self,
        camera: &Camera,
        c_from_o: &Pose,
    ) -> Result<(Moments, vs_core::features::moments::DepthPlane, f64)> {
        let img = self.polygon.project(camera, c_from_o)?;
        let depth = img.depths().iter().sum::<f64>() / img.depths().len() as f64;
        Ok((*img.moments(), *img.plane(), depth))
    }
}

impl FeatureModel for PolygonMoments {
    fn observe(&mut self, c_from_o: &Pose, sensor: &mut Sensor, _: bool, rows: &mut Rows) -> Result<Observed> {
        if let Some(i) = behind(self.polygon.vertices(), c_from_o) {
            return Ok(Observed::Behind(i));
        }
        let (m, plane, depth) = self.moments(sensor.camera(), c_from_o)?;
        let (norm, reference) = match self.reference {
            Some(r) => r,
            None => *self.reference.insert((Normalization::from_desired(&m, depth)?, AlphaReference::from_moments(&m))),
        };
        rows.push_feature(&MomentCentroidNormalized::new(&m, &plane, &norm)?)?;
        rows.push_feature(&MomentAreaNormalized::new(&m, &plane, &norm)?)?;
        rows.push_feature(&MomentAlpha::with_reference(&m, &plane, &reference)?)?;
        Ok(Observed::Seen)
    }

    fn points(&self) -> &[Vec3] {
        self.polygon.vertices()
    }
}

/// Rows computed by a closure `f(cMo, rows)` that appends `s` and `L_s` (e.g. a Python callable
/// `f(cMo) -> (s, L)`); `angles` lists the components whose error is wrapped.
pub struct FnModel<F> {
    f: F,
    angles: Vec<usize>,
}

impl<F: FnMut(&Pose, &mut Rows) -> Result<()>> FnModel<F> {
    /// The model of closure `f`, with the angle components `angles`.
    pub fn new(f: F, angles: &[usize]) -> Self {
        Self { f, angles: angles.to_vec() }
    }
}

impl<F: FnMut(&Pose, &mut Rows) -> Result<()>> FeatureModel for FnModel<F> {
    fn observe(&mut self, c_from_o: &Pose, _: &mut Sensor, _: bool, rows: &mut Rows) -> Result<Observed> {
        let start = rows.len();
        (self.f)(c_from_o, rows)?;
        if rows.l.len() != rows.s.len() || rows.angles.len() > rows.s.len() {
            return Err(Error::Invalid {
                input: "feature closure",
                why: format!(
                    "wrote {} values of s but {} rows of L",
                    rows.s.len().saturating_sub(start),
                    rows.l.len().saturating_sub(start)
                ),
            });
        }
        rows.angles.resize(rows.len(), false);
        // The flags of the components the closure added.
        let added = rows.angles.get_mut(start..).unwrap_or_default();
        for &a in &self.angles {
            let count = added.len();
            let Some(flag) = added.get_mut(a) else {
                return Err(Error::Invalid {
                    input: "feature closure angles",
                    why: format!("component {a} is out of range for {count} components"),
                });
            };
            *flag = true;
        }
        Ok(Observed::Seen)
    }

    fn points(&self) -> &[Vec3] {
        &[]
    }
}

/// Several models stacked in order; a point behind the camera is numbered over all their points.
#[derive(Default)]
pub struct Mixed<'a> {
    parts: Vec<Box<dyn FeatureModel + 'a>>,
    points: Vec<Vec3>,
}

impl<'a> Mixed<'a> {
    /// An empty task.
    pub fn new() -> Self {
        Self { parts: Vec::new(), points: Vec::new() }
    }

    /// Appends a model.
    pub fn push(&mut self, model: impl FeatureModel + 'a) {
        self.points.extend_from_slice(model.points());
        self.parts.push(Box::new(model));
    }

    /// Number of models.
    pub fn len(&self) -> usize {
        self.parts.len()
    }

    /// Whether there is no model.
    pub fn is_empty(&self) -> bool {
        self.parts.is_empty()
    }
}

impl FeatureModel for Mixed<'_> {
    fn observe(&mut self, c_from_o: &Pose, sensor: &mut Sensor, noisy: bool, rows: &mut Rows) -> Result<Observed> {
        let mut offset: usize = 0;
        for part in &mut self.parts {
            if let Observed::Behind(i) = part.observe(c_from_o, sensor, noisy, rows)? {
                return Ok(Observed::Behind(offset.saturating_add(i)));
            }
            offset = offset.saturating_add(part.points().len());
        }
        Ok(Observed::Seen)
    }

    fn points(&self) -> &[Vec3] {
        &self.points
    }
}
