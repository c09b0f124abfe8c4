//! Projections of object-frame primitives (`vs_sim::projection`) and the scene of targets and obstacles
//! (`vs_sim::scene`): `project_line`, `project_circle`, `project_sphere`, `project_cylinder` (→ `Feature`),
//! `project_polygon` (→ pixels, normalized coordinates, `Moments`, plane), and `Scene` (visibility of points,
//! range sensors).

use crate::conv::{In1, In2, out_flat, out_pose, points3, pose, vector};
use crate::errors::{IntoPyResult, to_py};
use crate::features::PyFeature;
use crate::moments::PyMoments;
use crate::sim::PyCamera;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use vs_core::math::{Pose, Vec3};
use vs_sim::camera::Camera;
use vs_sim::projection::{Circle3, Cylinder3, Line3, Polygon3, Sphere};
use vs_sim::scene::{RangeSensor, Role, Scene, Shape, Visibility};

/// The image line `(ρ, θ)` (a `Feature` named `"line"`, with its `L` on the line's plane) of the 3-D line
/// through `point` along `direction` (object frame, (3,)) seen from `cMo`.
#[pyfunction]
#[allow(non_snake_case)]
pub fn project_line(point: In1<'_>, direction: In1<'_>, cMo: In2<'_>) -> PyResult<PyFeature> {
    let line = Line3::new(&vector(&point, "point")?, &vector(&direction, "direction")?).py()?;
    PyFeature::of(&line.project(&pose(&cMo, "cMo")?).py()?)
}

/// The image ellipse `(xc, yc, n20, n11, n02)` (a `Feature`) of the circle of `centre`, `normal` (object
/// frame, (3,)) and `radius` seen from `cMo`.
#[pyfunction]
#[allow(non_snake_case)]
pub fn project_circle(centre: In1<'_>, normal: In1<'_>, radius: f64, cMo: In2<'_>) -> PyResult<PyFeature> {
    let c = Circle3::new(&vector(&centre, "centre")?, &vector(&normal, "normal")?, radius).py()?;
    PyFeature::of(&c.project(&pose(&cMo, "cMo")?).py()?)
}

/// The image ellipse (a `Feature`) of the limb of the sphere of `centre` (object frame, (3,)) and `radius`
/// seen from `cMo`.
#[pyfunction]
#[allow(non_snake_case)]
pub fn project_sphere(centre: In1<'_>, radius: f64, cMo: In2<'_>) -> PyResult<PyFeature> {
    let s = Sphere::new(&vector(&centre, "centre")?, radius).py()?;
    PyFeature::of(&s.project(&pose(&cMo, "cMo")?).py()?)
}

/// The two limb lines `(ρ1, θ1, ρ2, θ2)` (a `Feature`) of the infinite cylinder of axis through `point` along
/// `direction` (object frame, (3,)) and `radius`, seen from `cMo`.
#[pyfunction]
#[allow(non_snake_case)]
pub fn project_cylinder(point: In1<'_>, direction: In1<'_>, radius: f64, cMo: In2<'_>) -> PyResult<PyFeature> {
    let c = Cylinder3::new(&vector(&point, "point")?, &vector(&direction, "direction")?, radius).py()?;
    PyFeature::of(&c.project(&pose(&cMo, "cMo")?).py()?)
}

/// `(pixels, normalized, moments, plane)` of the image of the planar polygon `vertices` (n, 3) (object
/// frame, in order) seen by `camera` (default: the scenario's) from `cMo`: the vertices' pixels (n, 2)
/// (distorted if the camera is), normalized coordinates (n, 2), the dense `Moments` of the image region and
/// the polygon's plane `(A, B, C)`, `1/Z = A x + B y + C`, for the moments' features.
#[pyfunction]
#[pyo3(signature = (vertices, cMo, camera = None))]
#[allow(non_snake_case, clippy::type_complexity)]
pub fn project_polygon<'py>(
    py: Python<'py>,
    vertices: In2<'py>,
    cMo: In2<'py>,
    camera: Option<PyRef<'py, PyCamera>>,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>, PyMoments, (f64, f64, f64))> {
    let poly = Polygon3::new(&points3(&vertices, "vertices")?).py()?;
    let cam = camera.map_or_else(Camera::scenario, |c| c.inner);
    let img = poly.project(&cam, &pose(&cMo, "cMo")?).py()?;
    let n = img.pixels().len();
    let pixels = out_flat(py, img.pixels().iter().flat_map(|p| [p.x, p.y]).collect(), n, 2)?;
    let xy: Vec<[f64; 2]> = img.normalized().iter().map(|p| [p.x, p.y]).collect();
    let normalized = out_flat(py, xy.as_flattened().to_vec(), n, 2)?;
    let moments = PyMoments::build(xy, "polygon")?;
    let plane = img.plane();
    Ok((pixels, normalized, moments, (plane.a(), plane.b(), plane.c())))
}

// ---------------------------------------------------------------------------------------------------------
// Scene

const SHAPES: &str = "a shape must be (\"ball\", radius), (\"cuboid\", half_extents), (\"cylinder\", \
                      half_height, radius), (\"convex_hull\", points) or (\"half_space\", outward_normal)";

fn shape_arg(spec: &Bound<'_, PyAny>) -> PyResult<Shape> {
    let bad = || to_py(format!("{SHAPES}, got {}", spec.repr().map_or_else(|_| "?".into(), |r| r.to_string())));
    let t = spec.cast::<PyTuple>().map_err(|_| bad())?;
    if t.is_empty() {
        return Err(bad());
    }
    let kind: String = t.get_item(0)?.extract().map_err(|_| bad())?;
    let arg = |i: usize| t.get_item(i).map_err(|_| bad());
    let want = |n: usize| if t.len() == n { Ok(()) } else { Err(bad()) };
    Ok(match kind.as_str() {
        "ball" => {
            want(2)?;
            Shape::Ball { radius: arg(1)?.extract().map_err(|_| bad())? }
        }
        "cuboid" => {
            want(2)?;
            Shape::Cuboid { half_extents: vector(&arg(1)?.extract::<In1<'_>>()?, "cuboid half_extents")? }
        }
        "cylinder" => {
            want(3)?;
            Shape::Cylinder {
                half_height: arg(1)?.extract().map_err(|_| bad())?,
                radius: arg(2)?.extract().map_err(|_| bad())?,
            }
        }
        "convex_hull" => {
            want(2)?;
            Shape::ConvexHull { points: points3(&arg(1)?.extract::<In2<'_>>()?, "convex_hull points")? }
        }
        "half_space" => {
            want(2)?;
            Shape::HalfSpace { outward_normal: vector(&arg(1)?.extract::<In1<'_>>()?, "half_space outward_normal")? }
        }
        _ => return Err(bad()),
    })
}

fn shape_spec<'py>(py: Python<'py>, shape: &Shape) -> PyResult<Bound<'py, PyTuple>> {
    let v3 = |v: &Vec3| PyArray1::from_slice(py, v.as_slice());
    Ok(match shape {
        Shape::Ball { radius } => ("ball", *radius).into_pyobject(py)?,
        Shape::Cuboid { half_extents } => ("cuboid", v3(half_extents)).into_pyobject(py)?,
        Shape::Cylinder { half_height, radius } => ("cylinder", *half_height, *radius).into_pyobject(py)?,
        Shape::ConvexHull { points } => {
            let flat: Vec<f64> = points.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
            ("convex_hull", out_flat(py, flat, points.len(), 3)?).into_pyobject(py)?
        }
        Shape::HalfSpace { outward_normal } => ("half_space", v3(outward_normal)).into_pyobject(py)?,
    })
}

fn role_name(r: Role) -> &'static str {
    match r {
        Role::Target => "target",
        Role::Obstacle => "obstacle",
    }
}

fn visibility_name(v: &Visibility) -> &'static str {
    match v {
        Visibility::Visible => "visible",
        Visibility::BehindCamera { .. } => "behind_camera",
        Visibility::OutsideImage { .. } => "outside_image",
        Visibility::Occluded { .. } => "occluded",
    }
}

fn pose_or_identity(p: Option<In2<'_>>, name: &'static str) -> PyResult<Pose> {
    p.map_or_else(|| Ok(Pose::identity()), |p| pose(&p, name))
}

/// Targets and obstacles with poses `wMb` in the world frame (parry3d): the visibility of feature points
/// (field of view and occlusion by any body) and range sensors attached to the camera. A shape is a tuple:
/// `("ball", radius)`, `("cuboid", half_extents (3,))`, `("cylinder", half_height, radius)` (axis along the
/// body's z), `("convex_hull", points (n, 3))` or `("half_space", outward_normal (3,))` (the solid
/// `nᵀX ≤ 0`). A surface closer to the optical centre than a point by less than `occlusion_tolerance` (m)
/// does not occlude it.
#[pyclass(module = "visual_servoing", name = "Scene")]
pub struct PyScene {
    pub(crate) inner: Scene,
}

impl PyScene {
    fn add(
        &mut self,
        name: String,
        role: Role,
        shape: &Bound<'_, PyAny>,
        w_from_b: Option<In2<'_>>,
    ) -> PyResult<usize> {
        let shape = shape_arg(shape)?;
        let w_from_b = pose_or_identity(w_from_b, "wMb")?;
        Ok(self.inner.add(name, role, shape, &w_from_b).py()?.index())
    }

    fn id(&self, body: usize) -> PyResult<vs_sim::scene::BodyId> {
        self.inner
            .bodies()
            .nth(body)
            .map(|(id, _)| id)
            .ok_or_else(|| to_py(format!("body {body} is not a body of this scene ({} bodies)", self.inner.len())))
    }
}

#[pymethods]
impl PyScene {
    #[new]
    #[pyo3(signature = (occlusion_tolerance = vs_sim::scene::DEFAULT_OCCLUSION_TOLERANCE))]
    fn new(occlusion_tolerance: f64) -> PyResult<Self> {
        Ok(Self { inner: Scene::new().with_occlusion_tolerance(occlusion_tolerance).py()? })
    }

    /// Adds a target (an object the features are on) of `shape` at `wMb` (default: identity); returns its
    /// index.
    #[pyo3(signature = (name, shape, wMb = None))]
    #[allow(non_snake_case)]
    fn add_target(&mut self, name: String, shape: &Bound<'_, PyAny>, wMb: Option<In2<'_>>) -> PyResult<usize> {
        self.add(name, Role::Target, shape, wMb)
    }

    /// Adds an obstacle of `shape` at `wMb` (default: identity); returns its index.
    #[pyo3(signature = (name, shape, wMb = None))]
    #[allow(non_snake_case)]
    fn add_obstacle(&mut self, name: String, shape: &Bound<'_, PyAny>, wMb: Option<In2<'_>>) -> PyResult<usize> {
        self.add(name, Role::Obstacle, shape, wMb)
    }

    /// Moves body `body` (its index) to `wMb` (a moving target).
    #[allow(non_snake_case)]
    fn set_pose(&mut self, body: usize, wMb: In2<'_>) -> PyResult<()> {
        let id = self.id(body)?;
        self.inner.set_pose(id, &pose(&wMb, "wMb")?).py()
    }

    /// The bodies, in the order they were added: `(name, role, shape, wMb)` with `role` `"target"` or
    /// `"obstacle"`.
    #[getter]
    fn bodies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let list = PyList::empty(py);
        for (_, b) in self.inner.bodies() {
            list.append((b.name(), role_name(b.role()), shape_spec(py, b.shape())?, out_pose(py, b.w_from_b())))?;
        }
        Ok(list)
    }

    /// The occlusion tolerance (m).
    #[getter]
    fn occlusion_tolerance(&self) -> f64 {
        self.inner.occlusion_tolerance()
    }

    /// Whether each point of `points` (n, 3) (world frame) is seen by `camera` at pose `wMc`: `"visible"`,
    /// `"behind_camera"`, `"outside_image"` or `"occluded"` (by a body closer to the optical centre).
    #[allow(non_snake_case)]
    fn visibility(&self, camera: &PyCamera, wMc: In2<'_>, points: In2<'_>) -> PyResult<Vec<&'static str>> {
        let pts = points3(&points, "points")?;
        let v = self.inner.visibility_all(&camera.inner, &pose(&wMc, "wMc")?, &pts).py()?;
        Ok(v.iter().map(visibility_name).collect())
    }

    /// The index of the body hiding each point of `points` (n, 3), or None (same arguments as `visibility`).
    #[allow(non_snake_case)]
    fn occluders(&self, camera: &PyCamera, wMc: In2<'_>, points: In2<'_>) -> PyResult<Vec<Option<usize>>> {
        let pts = points3(&points, "points")?;
        let v = self.inner.visibility_all(&camera.inner, &pose(&wMc, "wMc")?, &pts).py()?;
        Ok(v.iter().map(|v| if let Visibility::Occluded { by, .. } = v { Some(by.index()) } else { None }).collect())
    }

    /// What a range sensor at `origin` along `axis` (camera frame; default: the optical centre and axis)
    /// reads from the camera at `wMc`, up to `max_range` (m): `(distance, normal (3,))` with the unit outward
    /// normal of the surface hit in the camera frame, or None when no surface is in range. Feed them to
    /// `features.range(distance, normal, origin, axis)`.
    #[pyo3(signature = (wMc, origin = None, axis = None, max_range = f64::INFINITY))]
    #[allow(non_snake_case)]
    fn range<'py>(
        &self,
        py: Python<'py>,
        wMc: In2<'py>,
        origin: Option<In1<'py>>,
        axis: Option<In1<'py>>,
        max_range: f64,
    ) -> PyResult<Option<(f64, Bound<'py, PyArray1<f64>>)>> {
        let o: Vec3 = origin.map(|o| vector(&o, "origin")).transpose()?.unwrap_or_else(Vec3::zeros);
        let a: Vec3 = axis.map(|a| vector(&a, "axis")).transpose()?.unwrap_or_else(Vec3::z);
        let sensor = RangeSensor::new(&o, &a, max_range).py()?;
        let reading = self.inner.range(&pose(&wMc, "wMc")?, &sensor).py()?;
        Ok(reading.map(|r| (r.distance, PyArray1::from_slice(py, r.normal_c.as_slice()))))
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.borrow();
        (slf.get_type(), (me.inner.occlusion_tolerance(),), me.bodies(py)?).into_pyobject(py)
    }

    /// Restores the bodies.
    fn __setstate__(&mut self, state: Vec<(String, String, Bound<'_, PyAny>, Bound<'_, PyAny>)>) -> PyResult<()> {
        for (name, role, shape, w_from_b) in state {
            let role = match role.as_str() {
                "target" => Role::Target,
                _ => Role::Obstacle,
            };
            self.add(name, role, &shape, Some(w_from_b.extract()?))?;
        }
        Ok(())
    }

    fn __repr__(&self) -> String {
        let names: Vec<&str> = self.inner.bodies().map(|(_, b)| b.name()).collect();
        format!("Scene(bodies={names:?})")
    }
}
