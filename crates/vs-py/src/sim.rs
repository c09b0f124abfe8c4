//! The simulator side: `Camera` and `simulate_points` (a free-flying camera servoing on object points).
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::control::PyGain;
use crate::conv::{
    In1, In2, out_flat, out_pose, out_poses, points3, pose as read_pose, poses_in, rows, vec_any, vector,
};
use crate::errors::{IntoPyResult, raise, shape_error, to_py};
use crate::interrupt::{Report, signal_cancel, watched};
use crate::projection::PyScene;
use numpy::{PyArray1, PyArray2};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::sync::Arc;
use vs_core::intrinsics::Intrinsics;
use vs_core::math::{Pose, Vec3, Vec6};
use vs_sim::batch::{self, CalibrationStudy, Outcome, Progress};
use vs_sim::camera::{Camera, PixelNoise};
use vs_sim::feature_model::{EllipseModel, FeatureModel, FnModel, Mixed, Points, PolygonLines, PolygonMoments, Rows};
use vs_sim::scenario;
use vs_sim::simulator::{
    Config, ControllerModel, Integration, Law, Occlusion, Run, SecondaryTask, Status, simulate,
    simulate_points as sim_points,
};

/// A pinhole camera with a `width × height` image and optional radial distortion (ViSP's model). The
/// defaults are the scenario's: `px = py = 800`, `(u0, v0) = (320, 240)`, 640 × 480.
#[pyclass(module = "visual_servoing", name = "Camera", frozen)]
#[derive(Debug, Clone, Copy)]
pub struct PyCamera {
    pub inner: Camera,
}

#[pymethods]
impl PyCamera {
    #[new]
    #[pyo3(signature = (
        px = Camera::SCENARIO.intrinsics.px, py = Camera::SCENARIO.intrinsics.py, u0 = Camera::SCENARIO.intrinsics.u0,
        v0 = Camera::SCENARIO.intrinsics.v0, width = Camera::SCENARIO.width, height = Camera::SCENARIO.height,
        k_ud = 0.0, k_du = 0.0
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(px: f64, py: f64, u0: f64, v0: f64, width: u32, height: u32, k_ud: f64, k_du: f64) -> PyResult<Self> {
        let mut cam = Camera::new(px, py, u0, v0, width, height).py()?;
        if k_ud != 0.0 || k_du != 0.0 {
            cam = cam.with_distortion(k_ud, k_du).py()?;
        }
        Ok(Self { inner: cam })
    }

    /// `(px, py, u0, v0)`.
    #[getter]
    fn intrinsics(&self) -> (f64, f64, f64, f64) {
        let i = self.inner.intrinsics;
        (i.px, i.py, i.u0, i.v0)
    }
    #[getter]
    fn px(&self) -> f64 {
        self.inner.intrinsics.px
    }
    #[getter]
    fn py(&self) -> f64 {
        self.inner.intrinsics.py
    }
    #[getter]
    fn u0(&self) -> f64 {
        self.inner.intrinsics.u0
    }
    #[getter]
    fn v0(&self) -> f64 {
        self.inner.intrinsics.v0
    }
    #[getter]
    fn width(&self) -> u32 {
        self.inner.width
    }
    #[getter]
    fn height(&self) -> u32 {
        self.inner.height
    }
    /// `(k_ud, k_du)` of the radial distortion (zeros when there is none).
    #[getter]
    fn distortion(&self) -> (f64, f64) {
        self.inner.distortion.map_or((0.0, 0.0), |d| (d.k_ud, d.k_du))
    }

    /// Pixels `(u, v)` (n, 2) of 3-D points in the camera frame (n, 3); ValueError for a point behind it.
    fn project<'py>(&self, py: Python<'py>, points: In2<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let pts = points3(&points, "points")?;
        let mut out = Vec::with_capacity(pts.len().saturating_mul(2));
        for (i, p) in pts.iter().enumerate() {
            let uv = self.inner.project(p).map_err(|e| raise(e.kind(), format!("points[{i}]: {e}")))?;
            out.extend_from_slice(&[uv.x, uv.y]);
        }
        out_flat(py, out, pts.len(), 2)
    }

    /// Pixels (n, 2) of normalized coordinates (n, 2) (distorted if the camera has distortion).
    fn pixel<'py>(&self, py: Python<'py>, xy: In2<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let xy = rows::<2>(&xy, "xy")?;
        let mut out = Vec::new();
        self.inner.pixels("xy", &xy, &mut out).py()?;
        out_flat(py, out, xy.len(), 2)
    }

    /// Normalized coordinates (n, 2) of pixels (n, 2) (undistorted if the camera has distortion).
    fn normalized<'py>(&self, py: Python<'py>, uv: In2<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let uv = rows::<2>(&uv, "uv")?;
        let mut out = Vec::new();
        self.inner.normalized_all("uv", &uv, &mut out).py()?;
        out_flat(py, out, uv.len(), 2)
    }

    /// Whether each 3-D point (n, 3) in the camera frame is in front of the camera and inside the image.
    fn sees(&self, points: In2<'_>) -> PyResult<Vec<bool>> {
        Ok(points3(&points, "points")?.iter().map(|p| self.inner.sees(p)).collect())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let c = slf.get().inner;
        let i = c.intrinsics;
        let (k_ud, k_du) = c.distortion.map_or((0.0, 0.0), |d| (d.k_ud, d.k_du));
        let args = (i.px, i.py, i.u0, i.v0, c.width, c.height, k_ud, k_du).into_pyobject(slf.py())?;
        Ok((slf.get_type().into_any(), args))
    }

    fn __repr__(&self) -> String {
        let i = self.inner.intrinsics;
        format!(
            "Camera(px={}, py={}, u0={}, v0={}, width={}, height={})",
            i.px, i.py, i.u0, i.v0, self.inner.width, self.inner.height
        )
    }
}

/// Sets `status` (the description), `status_kind`, `stop_iteration` and `behind_point` of a run's dict: the
/// one place a `Status` is taken apart for Python.
pub(crate) fn set_status(d: &Bound<'_, PyDict>, s: &Status) -> PyResult<()> {
    let py = d.py();
    let (kind, point) = match s {
        Status::Completed => (intern!(py, "completed"), None),
        Status::Converged { .. } => (intern!(py, "converged"), None),
        Status::PointBehindCamera { point, .. } => (intern!(py, "point_behind_camera"), Some(*point)),
        Status::PointOccluded { point, .. } => (intern!(py, "point_occluded"), Some(*point)),
        Status::Failed { .. } => (intern!(py, "failed"), None),
        Status::Diverged { .. } => (intern!(py, "diverged"), None),
        Status::Cancelled { .. } => (intern!(py, "cancelled"), None),
    };
    d.set_item(intern!(py, "status"), s.describe())?;
    d.set_item(intern!(py, "status_kind"), kind)?;
    d.set_item(intern!(py, "stop_iteration"), s.iteration())?;
    d.set_item(intern!(py, "behind_point"), point)
}

/// The scene argument of a run (`None`: no occlusion).
pub(crate) fn occlusion(scene: Option<PyRef<'_, PyScene>>) -> Option<Occlusion> {
    scene.map(|s| Occlusion(Arc::new(s.inner.clone())))
}

/// The controller's camera model from `model_intrinsics=(px, py, u0, v0)` and `depth_scale`.
pub(crate) fn controller_model(
    intrinsics: Option<(f64, f64, f64, f64)>,
    depth_scale: f64,
) -> PyResult<ControllerModel> {
    Ok(ControllerModel {
        intrinsics: intrinsics.map(|(a, b, c, d)| Intrinsics::new(a, b, c, d)).transpose().py()?,
        depth_scale,
    })
}

/// The options of a run besides the law, gain and time step.
pub struct Options<'py> {
    pub(crate) camera: Option<Bound<'py, PyCamera>>,
    pub(crate) model_intrinsics: Option<(f64, f64, f64, f64)>,
    pub(crate) depth_scale: f64,
    pub(crate) noise: f64,
    pub(crate) quantize: bool,
    pub(crate) seed: u64,
    pub(crate) stop_error: Option<f64>,
    pub(crate) target_twist: Option<In1<'py>>,
    pub(crate) integration: &'py str,
    pub(crate) substeps: usize,
    pub(crate) secondary: Option<SecondaryTask>,
    pub(crate) occlusion: Option<Occlusion>,
}

impl<'py> Options<'py> {
    /// The options of a batch run (`convergence_map`, `calibration_study`): no stop on the error, a static
    /// target, exponential integration.
    fn batch(
        camera: Option<Bound<'py, PyCamera>>,
        model_intrinsics: Option<(f64, f64, f64, f64)>,
        depth_scale: f64,
        noise: f64,
        quantize: bool,
        seed: u64,
    ) -> Self {
        Self {
            camera,
            model_intrinsics,
            depth_scale,
            noise,
            quantize,
            seed,
            stop_error: None,
            target_twist: None,
            integration: "exponential",
            substeps: 1,
            secondary: None,
            occlusion: None,
        }
    }
}

/// Builds the configuration of a run (vs-sim validates it).
pub(crate) fn config(
    law: &str,
    interaction: &str,
    gain: Option<&Bound<'_, PyAny>>,
    dt: f64,
    iterations: usize,
    o: Options<'_>,
) -> PyResult<Config> {
    let target_twist: Option<Vec6> = o.target_twist.map(|t| vector(&t, "target_twist")).transpose()?;
    let cfg = Config {
        law: Law::parse(law).py()?,
        interaction: interaction.parse().py()?,
        gain: PyGain::from_option(gain)?,
        dt,
        iterations,
        camera: o.camera.map_or_else(Camera::scenario, |c| c.get().inner),
        model: controller_model(o.model_intrinsics, o.depth_scale)?,
        noise: PixelNoise { sigma: o.noise, quantize: o.quantize },
        seed: o.seed,
        stop_error: o.stop_error,
        target_twist,
        integration: Integration::parse(o.integration, o.substeps).py()?,
        secondary: o.secondary,
        occlusion: o.occlusion,
        cancel: vs_sim::cancel::Cancel::default(),
    };
    cfg.validate().py()?;
    Ok(cfg)
}

/// A run's record as a dict of arrays (wrapped by the Python `Result`): the records are moved into numpy,
/// not copied; the keys are interned (made once per interpreter).
pub(crate) fn run_dict<'py>(
    py: Python<'py>,
    run: Run,
    points: usize,
    interaction: &str,
    dt: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let n = run.len();
    let d = PyDict::new(py);
    let six = |v: &[Vec6]| -> PyResult<Bound<'py, PyArray2<f64>>> {
        let mut flat = Vec::with_capacity(v.len().saturating_mul(6));
        v.iter().for_each(|x| flat.extend_from_slice(x.as_slice()));
        out_flat(py, flat, v.len(), 6)
    };
    d.set_item(intern!(py, "velocity"), six(&run.velocities)?)?;
    d.set_item(intern!(py, "primary"), six(&run.primary)?)?;
    d.set_item(intern!(py, "features"), out_flat(py, run.features, n, run.dim)?)?;
    d.set_item(intern!(py, "error"), out_flat(py, run.errors, n, run.dim)?)?;
    d.set_item(intern!(py, "desired"), PyArray1::from_vec(py, run.desired))?;
    d.set_item(intern!(py, "cMo"), out_poses(py, &run.poses)?)?;
    d.set_item(intern!(py, "final_cMo"), out_pose(py, &run.final_pose))?;
    d.set_item(intern!(py, "visible"), out_flat(py, run.visible, n, points)?)?;
    set_status(&d, &run.status)?;
    let diag = |f: &dyn Fn(&vs_core::diagnostics::Diagnostics) -> f64| -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, run.diagnostics.iter().map(f).collect())
    };
    d.set_item(intern!(py, "rank"), diag(&|x| x.rank as f64))?;
    d.set_item(intern!(py, "condition"), diag(&|x| x.condition))?;
    d.set_item(intern!(py, "lambda"), diag(&|x| x.gain))?;
    d.set_item(intern!(py, "near_kernel"), diag(&|x| f64::from(u8::from(x.near_kernel))))?;
    d.set_item(intern!(py, "interaction"), interaction)?;
    d.set_item(intern!(py, "dt"), dt)?;
    Ok(d)
}

/// Runs one closed-loop simulation of a free-flying camera and returns its record as a dict of arrays
/// (wrapped by `visual_servoing.simulate_points` into a `Result`). The loop runs without the GIL.
#[pyfunction]
#[pyo3(signature = (
    points, cMo, cdMo, law, interaction = "current", gain = None, dt = scenario::DT, iterations = scenario::ITERATIONS, *,
    camera = None, model_intrinsics = None, depth_scale = 1.0, noise = 0.0, quantize = false, seed = 0,
    stop_error = None, target_twist = None, integration = "exponential", substeps = 4, scene = None
))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub fn simulate_points<'py>(
    py: Python<'py>,
    points: In2<'py>,
    cMo: In2<'py>,
    cdMo: In2<'py>,
    law: &str,
    interaction: &str,
    gain: Option<&Bound<'py, PyAny>>,
    dt: f64,
    iterations: usize,
    camera: Option<Bound<'py, PyCamera>>,
    model_intrinsics: Option<(f64, f64, f64, f64)>,
    depth_scale: f64,
    noise: f64,
    quantize: bool,
    seed: u64,
    stop_error: Option<f64>,
    target_twist: Option<In1<'py>>,
    integration: &'py str,
    substeps: usize,
    scene: Option<PyRef<'py, PyScene>>,
) -> PyResult<Bound<'py, PyDict>> {
    let pts = points3(&points, "points")?;
    let c_from_o = read_pose(&cMo, "cMo")?;
    let cd_from_o = read_pose(&cdMo, "cdMo")?;
    let opts = Options {
        camera,
        model_intrinsics,
        depth_scale,
        noise,
        quantize,
        seed,
        stop_error,
        target_twist,
        integration,
        substeps,
        secondary: None,
        occlusion: occlusion(scene),
    };
    let mut cfg = config(law, interaction, gain, dt, iterations, opts)?;
    let pending;
    (cfg.cancel, pending) = signal_cancel();
    let run = pending.result(py.detach(|| sim_points(&pts, &c_from_o, &cd_from_o, &cfg)))?.py()?;
    let d = run_dict(py, run, pts.len(), if cfg.law == Law::Ibvs { interaction } else { "current" }, dt)?;
    d.set_item(intern!(py, "law"), cfg.law.name())?;
    Ok(d)
}

/// One feature of `simulate_task`, read from its Python description (no Python object: it can cross
/// threads).
enum Spec {
    Points(Vec<Vec3>),
    Lines(Vec<Vec3>),
    Moments(Vec<Vec3>),
    Sphere(Vec3, f64),
    Circle(Vec3, Vec3, f64),
    /// Index into the callables.
    Callable(usize),
}

/// A Python feature callable and the components of its `s` that are angles.
type Callable<'py> = (Bound<'py, PyAny>, Vec<usize>);

/// Reads the feature list of `simulate_task`: `("points", P)`, `("lines", P)` (the edges of polygon
/// `P`), `("moments", P)`, `("sphere", centre, radius)`, `("circle", centre, normal, radius)`, a callable
/// `f(cMo) -> (s, L)` or a pair `(f, angles)`.
fn specs<'py>(features: &Bound<'py, PyAny>) -> PyResult<(Vec<Spec>, Vec<Callable<'py>>)> {
    let mut out = Vec::new();
    let mut callables = Vec::new();
    for (i, item) in features.try_iter()?.enumerate() {
        let item = item?;
        if item.is_callable() {
            out.push(Spec::Callable(callables.len()));
            callables.push((item, Vec::new()));
            continue;
        }
        let t: Bound<'py, PyTuple> = item.cast_into().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "features[{i}]: expected a tuple (kind, ...) or a callable f(cMo) -> (s, L)"
            ))
        })?;
        let first = t.get_item(0)?;
        if first.is_callable() {
            let angles: Vec<usize> = if t.len() > 1 { t.get_item(1)?.extract()? } else { Vec::new() };
            out.push(Spec::Callable(callables.len()));
            callables.push((first, angles));
            continue;
        }
        let kind: String = first.extract()?;
        let arg = |k: usize| t.get_item(k);
        let pts = |k: usize| -> PyResult<Vec<Vec3>> { points3(&arg(k)?.extract::<In2<'_>>()?, "features points") };
        let v3 = |k: usize| -> PyResult<Vec3> { vector(&arg(k)?.extract::<In1<'_>>()?, "features vector") };
        out.push(match kind.as_str() {
            "points" => Spec::Points(pts(1)?),
            "lines" => Spec::Lines(pts(1)?),
            "moments" => Spec::Moments(pts(1)?),
            "sphere" => Spec::Sphere(v3(1)?, arg(2)?.extract()?),
            "circle" => Spec::Circle(v3(1)?, v3(2)?, arg(3)?.extract()?),
            other => {
                return Err(to_py(format!(
                    "features[{i}]: kind must be points, lines, moments, sphere or circle, got {other:?}"
                )));
            }
        });
    }
    Ok((out, callables))
}

/// The models of `specs`; `callable(i)` builds the model of callable `i`.
fn mixed<'a>(
    specs: &[Spec],
    mut callable: impl FnMut(usize, &mut Mixed<'a>) -> vs_sim::Result<()>,
) -> vs_sim::Result<Mixed<'a>> {
    let mut m = Mixed::new();
    for s in specs {
        match s {
            Spec::Points(p) => m.push(Points::new(p)?),
            Spec::Lines(p) => m.push(PolygonLines::new(p)?),
            Spec::Moments(p) => m.push(PolygonMoments::new(p)?),
            Spec::Sphere(c, r) => m.push(EllipseModel::sphere(c, *r)?),
            Spec::Circle(c, n, r) => m.push(EllipseModel::circle(c, n, *r)?),
            Spec::Callable(i) => callable(*i, &mut m)?,
        }
    }
    Ok(m)
}

/// Appends what a Python callable `f(cMo) -> (s, L)` returned to `out`.
fn call_feature(f: &Bound<'_, PyAny>, c_from_o: &Pose, out: &mut Rows) -> PyResult<()> {
    let ret = f.call1((out_pose(f.py(), c_from_o),))?;
    let (s, l): (In1<'_>, In2<'_>) =
        ret.extract().map_err(|_| pyo3::exceptions::PyTypeError::new_err("a feature callable must return (s, L)"))?;
    let s = vec_any(&s, "s")?;
    let l = rows::<6>(&l, "L")?;
    vs_core::error::check_finite("s returned by a feature callable", &s).py()?;
    vs_core::error::check_finite("L returned by a feature callable", l.as_flattened()).py()?;
    if l.len() != s.len() {
        return Err(shape_error(format!(
            "L must have shape ({}, 6) for s of shape ({},), got ({}, 6)",
            s.len(),
            s.len(),
            l.len()
        )));
    }
    out.s.extend_from_slice(&s);
    out.l.extend_from_slice(&l);
    Ok(())
}

/// The generic free flyer: IBVS (or the hybrid task with `secondary_velocity`) on a list of features (see
/// `specs`), from `cMo` towards the features seen at `cdMo`. Without callables the loop runs without the
/// GIL; with them, they are called from the loop (in Rust) with `cMo` (4, 4).
#[pyfunction]
#[pyo3(signature = (
    features, cMo, cdMo, interaction = "current", gain = None, dt = scenario::DT, iterations = scenario::ITERATIONS, *,
    camera = None, model_intrinsics = None, depth_scale = 1.0, noise = 0.0, quantize = false, seed = 0,
    stop_error = None, target_twist = None, integration = "exponential", substeps = 4,
    secondary_velocity = None, projector = "classic", scene = None
))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub fn simulate_task<'py>(
    py: Python<'py>,
    features: Bound<'py, PyAny>,
    cMo: In2<'py>,
    cdMo: In2<'py>,
    interaction: &str,
    gain: Option<&Bound<'py, PyAny>>,
    dt: f64,
    iterations: usize,
    camera: Option<Bound<'py, PyCamera>>,
    model_intrinsics: Option<(f64, f64, f64, f64)>,
    depth_scale: f64,
    noise: f64,
    quantize: bool,
    seed: u64,
    stop_error: Option<f64>,
    target_twist: Option<In1<'py>>,
    integration: &'py str,
    substeps: usize,
    secondary_velocity: Option<In1<'py>>,
    projector: &str,
    scene: Option<PyRef<'py, PyScene>>,
) -> PyResult<Bound<'py, PyDict>> {
    let c_from_o = read_pose(&cMo, "cMo")?;
    let cd_from_o = read_pose(&cdMo, "cdMo")?;
    let secondary = match secondary_velocity {
        None => None,
        Some(v) => {
            Some(SecondaryTask { velocity: vector(&v, "secondary_velocity")?, projector: projector.parse().py()? })
        }
    };
    let opts = Options {
        camera,
        model_intrinsics,
        depth_scale,
        noise,
        quantize,
        seed,
        stop_error,
        target_twist,
        integration,
        substeps,
        secondary,
        occlusion: occlusion(scene),
    };
    let mut cfg = config("ibvs", interaction, gain, dt, iterations, opts)?;
    let pending;
    (cfg.cancel, pending) = signal_cancel();
    let (specs, callables) = specs(&features)?;
    let (run, points) = if callables.is_empty() {
        pending
            .result(py.detach(|| {
                let mut m = mixed(&specs, |_, _| Ok(()))?;
                let run = simulate(&mut m, &c_from_o, &cd_from_o, &cfg)?;
                Ok::<_, vs_sim::Error>((run, m.points().to_vec()))
            }))?
            .py()?
    } else {
        let raised: Arc<std::sync::Mutex<Option<PyErr>>> = Arc::default();
        let mut m = mixed(&specs, |i, m| {
            let (f, angles) = callables.get(i).ok_or_else(|| vs_sim::Error::Invalid {
                input: "features",
                why: format!("no feature callable {i} among {}", callables.len()),
            })?;
            let (f, raised) = (f.clone(), raised.clone());
            m.push(FnModel::new(
                move |pose: &Pose, rows: &mut Rows| {
                    call_feature(&f, pose, rows).map_err(|e| {
                        let why = e.to_string();
                        // The callable's own exception is raised again once the run returns.
                        if let Ok(mut slot) = raised.lock()
                            && slot.is_none()
                        {
                            *slot = Some(e);
                        }
                        vs_sim::Error::Invalid { input: "feature callable", why }
                    })
                },
                angles,
            ));
            Ok(())
        })
        .py()?;
        let run = pending.result(simulate(&mut m, &c_from_o, &cd_from_o, &cfg))?;
        if let Some(e) = raised.lock().ok().and_then(|mut slot| slot.take()) {
            return Err(e);
        }
        let run = run.py()?;
        let points = m.points().to_vec();
        (run, points)
    };
    let d = run_dict(py, run, points.len(), interaction, dt)?;
    let flat: Vec<f64> = points.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    d.set_item("points", out_flat(py, flat, points.len(), 3)?)?;
    d.set_item("law", if cfg.secondary.is_some() { "hybrid" } else { "ibvs" })?;
    Ok(d)
}

/// Runs a batch on a worker thread, reporting progress to `callback(done, total)`; Ctrl-C cancels it.
fn run_batch<T: Send>(
    py: Python<'_>,
    total: usize,
    callback: Option<&Bound<'_, PyAny>>,
    job: impl FnOnce(&Progress) -> T + Send,
) -> PyResult<T> {
    if let Some(cb) = callback
        && !cb.is_callable()
    {
        let kind = cb.get_type().name().map_or_else(|_| "?".to_string(), |n| n.to_string());
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "progress must be a callable progress(done, total) or None, got {kind}"
        )));
    }
    let progress = Progress::new();
    let done = || progress.done();
    let report = callback.map(|callback| Report { callback, total, done: &done });
    watched(py, progress.cancel_flag(), report, || job(&progress))
}

/// The outcomes of a batch as a dict of arrays.
fn outcomes<'py>(py: Python<'py>, out: &[Option<Outcome>]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let f = |g: &dyn Fn(&Outcome) -> f64| -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, out.iter().map(|o| o.as_ref().map_or(f64::NAN, g)).collect())
    };
    d.set_item("converged", out.iter().map(|o| o.as_ref().is_some_and(|o| o.converged)).collect::<Vec<_>>())?;
    d.set_item("iterations", f(&|o| o.iterations.map_or(f64::NAN, |k| k as f64)))?;
    d.set_item("final_error", f(&|o| o.final_error))?;
    d.set_item("final_translation_error", f(&|o| o.final_translation_error))?;
    d.set_item("steps", f(&|o| o.steps as f64))?;
    let status: Vec<String> =
        out.iter().map(|o| o.as_ref().map_or_else(|| "skipped".to_string(), |o| o.status.describe())).collect();
    d.set_item("status", status)?;
    Ok(d)
}

/// A convergence-domain map: one run from each initial pose of `initial` (N, 4, 4) to `cdMo`, stopped at
/// `‖e‖ < tol`, in parallel (rayon) without the GIL. `progress(done, total)` is called as runs finish;
/// Ctrl-C cancels. Returns a dict of arrays (N,): converged, iterations (NaN when not reached),
/// final_error, final_translation_error (m), steps, status.
#[pyfunction]
#[pyo3(signature = (
    points, initial, cdMo, law, interaction = "current", gain = None, dt = scenario::DT, iterations = scenario::ITERATIONS, *,
    tol = 1e-3, camera = None, model_intrinsics = None, depth_scale = 1.0, noise = 0.0, quantize = false,
    seed = 0, progress = None
))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub fn convergence_map<'py>(
    py: Python<'py>,
    points: In2<'py>,
    initial: Bound<'py, PyAny>,
    cdMo: In2<'py>,
    law: &str,
    interaction: &str,
    gain: Option<&Bound<'py, PyAny>>,
    dt: f64,
    iterations: usize,
    tol: f64,
    camera: Option<Bound<'py, PyCamera>>,
    model_intrinsics: Option<(f64, f64, f64, f64)>,
    depth_scale: f64,
    noise: f64,
    quantize: bool,
    seed: u64,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let pts = points3(&points, "points")?;
    let cd_from_o = read_pose(&cdMo, "cdMo")?;
    let poses = poses_in(&initial, "initial")?;
    let opts = Options::batch(camera, model_intrinsics, depth_scale, noise, quantize, seed);
    let cfg = config(law, interaction, gain, dt, iterations, opts)?;
    let out = run_batch(py, poses.len(), progress.as_ref(), |p| {
        batch::convergence_map(&pts, &poses, &cd_from_o, &cfg, tol, p)
    })?
    .py()?;
    outcomes(py, &out)
}

/// A Monte-Carlo study of calibration errors: `runs` runs from `cMo`, the controller's `px, py` off by a
/// relative error of σ `focal`, `u0, v0` by σ `principal_point` pixels and its depths by σ `depth`
/// (relative), in parallel without the GIL. Same outputs as `convergence_map`.
#[pyfunction]
#[pyo3(signature = (
    points, cMo, cdMo, law, interaction = "current", gain = None, dt = scenario::DT, iterations = scenario::ITERATIONS, *,
    runs = 100, focal = 0.0, principal_point = 0.0, depth = 0.0, tol = 1e-3, camera = None, noise = 0.0,
    quantize = false, seed = 0, progress = None
))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub fn calibration_study<'py>(
    py: Python<'py>,
    points: In2<'py>,
    cMo: In2<'py>,
    cdMo: In2<'py>,
    law: &str,
    interaction: &str,
    gain: Option<&Bound<'py, PyAny>>,
    dt: f64,
    iterations: usize,
    runs: usize,
    focal: f64,
    principal_point: f64,
    depth: f64,
    tol: f64,
    camera: Option<Bound<'py, PyCamera>>,
    noise: f64,
    quantize: bool,
    seed: u64,
    progress: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let pts = points3(&points, "points")?;
    let c_from_o = read_pose(&cMo, "cMo")?;
    let cd_from_o = read_pose(&cdMo, "cdMo")?;
    let opts = Options::batch(camera, None, 1.0, noise, quantize, seed);
    let cfg = config(law, interaction, gain, dt, iterations, opts)?;
    let study = CalibrationStudy { runs, tol, focal, principal_point, depth };
    let out = run_batch(py, runs, progress.as_ref(), |p| {
        batch::calibration_study(&pts, &c_from_o, &cd_from_o, &cfg, &study, p)
    })?
    .py()?;
    outcomes(py, &out)
}
