//! Hybrid tasks (`vs_core::hybrid`: `HybridTask`, `Secondary`, the projectors, `JointLimits`) and virtual
//! links (`vs_core::virtual_link::VirtualLink`). Arrays in, arrays out; the task runs in the core.

use crate::control::PyGain;
use crate::conv::{In1, In2, out_flat, vec_any};
use crate::errors::{IntoPyResult, to_py};
use nalgebra::{SMatrix, SVector};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use vs_core::hybrid::{HybridTask, JointLimitStatus, JointLimits, JointZone, Projector, Secondary};
use vs_core::math::Interaction;
use vs_core::virtual_link::{LinkKind, VirtualLink};

/// Largest number of feature rows of a hybrid task.
pub const MAX_ROWS: usize = 32;
/// Largest number of rows of an interaction matrix given to `VirtualLink`.
const MAX_LINK_ROWS: usize = 64;

fn check_len(v: &[f64], n: usize, name: &str) -> PyResult<()> {
    if v.len() != n {
        return Err(to_py(format!("{name}: expected shape ({n},), got ({},)", v.len())));
    }
    Ok(())
}

fn svec<const N: usize>(v: &[f64], name: &str) -> PyResult<SVector<f64, N>> {
    check_len(v, N, name)?;
    Ok(SVector::<f64, N>::from_column_slice(v))
}

/// A row-major `(r, c)` copy of a matrix (or view).
fn row_major<R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> (Vec<f64>, usize, usize) {
    let (r, c) = m.shape();
    let mut out = Vec::with_capacity(r * c);
    for i in 0..r {
        for j in 0..c {
            out.push(m[(i, j)]);
        }
    }
    (out, r, c)
}

// ---------------------------------------------------------------------------------------------------------
// Secondary

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum SecondaryKind {
    None,
    Velocity,
    Gradient,
    Task,
}

/// A secondary task carried out in what the primary task leaves free: `Secondary.velocity(v)` (move with
/// `v` along the free DOF — the chapter's sphere example), `Secondary.gradient(dh_dq, weight)` (descend a
/// cost), `Secondary.task(e2, de2_dt)` (any `e₂` and `∂e₂/∂t`, [6.97]) or `Secondary.none()`.
#[pyclass(module = "visual_servoing", name = "Secondary", frozen)]
#[derive(Debug, Clone)]
pub struct PySecondary {
    kind: SecondaryKind,
    a: Vec<f64>,
    b: Vec<f64>,
    weight: f64,
}

impl PySecondary {
    const NONE: PySecondary = PySecondary { kind: SecondaryKind::None, a: Vec::new(), b: Vec::new(), weight: 0.0 };

    fn to_core<const N: usize>(&self) -> PyResult<Secondary<N>> {
        Ok(match self.kind {
            SecondaryKind::None => Secondary::None,
            SecondaryKind::Velocity => Secondary::Velocity(svec(&self.a, "secondary velocity")?),
            SecondaryKind::Gradient => {
                Secondary::Gradient { gradient: svec(&self.a, "secondary cost gradient")?, weight: self.weight }
            }
            SecondaryKind::Task => Secondary::Task {
                e2: svec(&self.a, "secondary task e2")?,
                de2_dt: svec(&self.b, "secondary task de2_dt")?,
            },
        })
    }

    fn kind_name(&self) -> &'static str {
        match self.kind {
            SecondaryKind::None => "none",
            SecondaryKind::Velocity => "velocity",
            SecondaryKind::Gradient => "gradient",
            SecondaryKind::Task => "task",
        }
    }
}

#[pymethods]
impl PySecondary {
    /// No secondary task.
    #[staticmethod]
    fn none() -> Self {
        Self::NONE
    }

    /// Move with velocity `v` (dof,) along the free degrees of freedom: the law adds `P v`.
    #[staticmethod]
    fn velocity(v: In1<'_>) -> Self {
        Self { kind: SecondaryKind::Velocity, a: vec_any(&v), b: Vec::new(), weight: 0.0 }
    }

    /// Descend a cost `h`: `e₂ = weight · ∂h/∂q`, the law adds `−λ P e₂` (`weight ≥ 0`).
    #[staticmethod]
    #[pyo3(signature = (gradient, weight = 1.0))]
    fn gradient(gradient: In1<'_>, weight: f64) -> Self {
        Self { kind: SecondaryKind::Gradient, a: vec_any(&gradient), b: Vec::new(), weight }
    }

    /// Any `e₂` (dof,) with its time derivative `∂e₂/∂t`: the law adds `−λ P e₂ − P ∂e₂/∂t` [6.97].
    #[staticmethod]
    fn task(e2: In1<'_>, de2_dt: In1<'_>) -> Self {
        Self { kind: SecondaryKind::Task, a: vec_any(&e2), b: vec_any(&de2_dt), weight: 0.0 }
    }

    /// `"none"`, `"velocity"`, `"gradient"` or `"task"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind_name()
    }

    /// The vector of the task: `v`, `∂h/∂q` or `e₂` (empty for none).
    #[getter]
    fn vector<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.a)
    }

    /// `∂e₂/∂t` of a `task` (empty otherwise).
    #[getter]
    fn rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.b)
    }

    /// The weight `β` of a `gradient` (0 otherwise).
    #[getter]
    fn weight(&self) -> f64 {
        self.weight
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let ty = slf.get_type();
        let a = PyArray1::from_slice(py, &me.a);
        let b = PyArray1::from_slice(py, &me.b);
        Ok(match me.kind {
            SecondaryKind::None => (ty.getattr("none")?, PyTuple::empty(py)),
            SecondaryKind::Velocity => (ty.getattr("velocity")?, (a,).into_pyobject(py)?),
            SecondaryKind::Gradient => (ty.getattr("gradient")?, (a, me.weight).into_pyobject(py)?),
            SecondaryKind::Task => (ty.getattr("task")?, (a, b).into_pyobject(py)?),
        })
    }

    fn __repr__(&self) -> String {
        match self.kind {
            SecondaryKind::None => "Secondary.none()".into(),
            SecondaryKind::Velocity => format!("Secondary.velocity({:?})", self.a),
            SecondaryKind::Gradient => format!("Secondary.gradient({:?}, weight={})", self.a, self.weight),
            SecondaryKind::Task => format!("Secondary.task({:?}, {:?})", self.a, self.b),
        }
    }
}

fn secondary_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<PySecondary> {
    match obj {
        None => Ok(PySecondary::NONE),
        Some(o) if o.is_none() => Ok(PySecondary::NONE),
        Some(o) => match o.cast::<PySecondary>() {
            Ok(s) => Ok(s.get().clone()),
            Err(_) => Err(to_py(
                "secondary must be a visual_servoing.Secondary (Secondary.velocity(v), .gradient(g, weight), \
                 .task(e2, de2_dt)) or None",
            )),
        },
    }
}

// ---------------------------------------------------------------------------------------------------------
// JointLimits

fn zone_name(z: JointZone) -> &'static str {
    match z {
        JointZone::Safe => "safe",
        JointZone::Activation => "activation",
        JointZone::Critical => "critical",
    }
}

type LimitOut = (Vec<f64>, Vec<&'static str>, Vec<bool>);
/// `(q̇₂, zones, blocked)` as returned to Python.
type LimitPy<'py> = (Bound<'py, PyArray1<f64>>, Vec<&'static str>, Vec<bool>);
/// `(point, direction, pitch)` of a screw axis.
type ScrewPy<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, f64);

fn limit_out<const N: usize>(v: SVector<f64, N>, s: JointLimitStatus<N>) -> LimitOut {
    (v.as_slice().to_vec(), s.zones.iter().map(|z| zone_name(*z)).collect(), s.blocked.to_vec())
}

/// Joint limits `q_min < q_max` and the parameters of their avoidance (Marey & Chaumette 2010, ViSP's
/// `secondaryTaskJointLimitAvoidance`): `rho`, `rho1` set the safe and activation zones, `lambda_tune` how
/// much of the primary motion towards a limit is reversed, `return_gain` (s⁻¹; 0 is ViSP's behaviour) keeps
/// the avoidance active inside the critical zone. 6 or 7 joints.
#[pyclass(module = "visual_servoing", name = "JointLimits", frozen)]
#[derive(Debug, Clone)]
pub struct PyJointLimits {
    q_min: Vec<f64>,
    q_max: Vec<f64>,
    rho: f64,
    rho1: f64,
    lambda_tune: f64,
    return_gain: f64,
}

impl PyJointLimits {
    fn core<const N: usize>(&self) -> PyResult<JointLimits<N>> {
        JointLimits::new(&svec(&self.q_min, "q_min")?, &svec(&self.q_max, "q_max")?)
            .py()?
            .with_thresholds(self.rho, self.rho1)
            .py()?
            .with_lambda_tune(self.lambda_tune)
            .py()?
            .with_return_gain(self.return_gain)
            .py()
    }
}

/// Runs `$body` with `$n` a const generic equal to the number of DOF (6 or 7).
macro_rules! with_dof {
    ($dof:expr, $what:expr, |$n:ident| $body:expr) => {
        match $dof {
            6 => {
                const $n: usize = 6;
                $body
            }
            7 => {
                const $n: usize = 7;
                $body
            }
            other => Err(to_py(format!("{}: 6 or 7 degrees of freedom are supported, got {other}", $what))),
        }
    };
}

#[pymethods]
impl PyJointLimits {
    #[new]
    #[pyo3(signature = (q_min, q_max, *, rho = 0.1, rho1 = 0.3, lambda_tune = 0.7, return_gain = 1.0))]
    fn new(q_min: In1<'_>, q_max: In1<'_>, rho: f64, rho1: f64, lambda_tune: f64, return_gain: f64) -> PyResult<Self> {
        let me = Self { q_min: vec_any(&q_min), q_max: vec_any(&q_max), rho, rho1, lambda_tune, return_gain };
        if me.q_min.len() != me.q_max.len() {
            return Err(to_py(format!(
                "q_min and q_max must have the same length, got {} and {}",
                me.q_min.len(),
                me.q_max.len()
            )));
        }
        with_dof!(me.q_min.len(), "JointLimits", |N| me.core::<N>().map(|_| ()))?;
        Ok(me)
    }

    /// The limits of a `Robot` (its URDF position limits).
    #[staticmethod]
    #[pyo3(signature = (robot, *, rho = 0.1, rho1 = 0.3, lambda_tune = 0.7, return_gain = 1.0))]
    fn from_robot(robot: &Bound<'_, PyAny>, rho: f64, rho1: f64, lambda_tune: f64, return_gain: f64) -> PyResult<Self> {
        let lim: Vec<[f64; 2]> = robot.getattr("joint_limits")?.call_method0("tolist")?.extract()?;
        let q_min: Vec<f64> = lim.iter().map(|l| l[0]).collect();
        let q_max: Vec<f64> = lim.iter().map(|l| l[1]).collect();
        let me = Self { q_min, q_max, rho, rho1, lambda_tune, return_gain };
        with_dof!(me.q_min.len(), "JointLimits", |N| me.core::<N>().map(|_| ()))?;
        Ok(me)
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.q_min.len()
    }
    #[getter]
    fn q_min<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.q_min)
    }
    #[getter]
    fn q_max<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.q_max)
    }

    /// The thresholds of joint `i`: `(q_l1_min, q_l0_min, q_l0_max, q_l1_max)`.
    fn thresholds(&self, i: usize) -> PyResult<(f64, f64, f64, f64)> {
        with_dof!(self.q_min.len(), "JointLimits", |N| self
            .core::<N>()?
            .thresholds(i)
            .ok_or_else(|| to_py(format!("joint index {i} out of range for {N} joints"))))
    }

    /// The cost of [MAR 96] `h = ½ Σ (q_i − q̄_i)²/Δq_i` outside the safe zone.
    fn cost(&self, q: In1<'_>) -> PyResult<f64> {
        let q = vec_any(&q);
        with_dof!(self.q_min.len(), "JointLimits", |N| self.core::<N>()?.cost(&svec(&q, "q")?).py())
    }

    /// `∂h/∂q` (dof,): use it as `Secondary.gradient(limits.cost_gradient(q), weight)`.
    fn cost_gradient<'py>(&self, py: Python<'py>, q: In1<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = vec_any(&q);
        let g: Vec<f64> = with_dof!(self.q_min.len(), "JointLimits", |N| self
            .core::<N>()?
            .cost_gradient(&svec(&q, "q")?)
            .py()
            .map(|g| g.as_slice().to_vec()))?;
        Ok(PyArray1::from_vec(py, g))
    }

    /// The avoidance velocity `q̇₂` (dof,) at `q` for the primary joint velocity `qdot1` and the projector
    /// `P` (dof, dof) of the hybrid task, with the zone of each joint (`"safe"`, `"activation"`,
    /// `"critical"`) and whether it is blocked (the projector cannot move it).
    #[allow(non_snake_case)]
    fn velocity<'py>(&self, py: Python<'py>, q: In1<'py>, qdot1: In1<'py>, P: In2<'py>) -> PyResult<LimitPy<'py>> {
        let (q, qd) = (vec_any(&q), vec_any(&qdot1));
        let pv = P.as_array();
        let (v, zones, blocked) = with_dof!(self.q_min.len(), "JointLimits", |N| {
            if pv.dim() != (N, N) {
                let (r, c) = pv.dim();
                return Err(to_py(format!("P: expected shape ({N}, {N}), got ({r}, {c})")));
            }
            let p = SMatrix::<f64, N, N>::from_fn(|i, j| pv[(i, j)]);
            let (v, s) = self.core::<N>()?.velocity(&svec(&q, "q")?, &svec(&qd, "qdot1")?, &p).py()?;
            Ok(limit_out(v, s))
        })?;
        Ok((PyArray1::from_vec(py, v), zones, blocked))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let kwargs = PyDict::new(py);
        kwargs.set_item("rho", me.rho)?;
        kwargs.set_item("rho1", me.rho1)?;
        kwargs.set_item("lambda_tune", me.lambda_tune)?;
        kwargs.set_item("return_gain", me.return_gain)?;
        // functools.partial(JointLimits, **kwargs)(q_min, q_max)
        let partial = py.import("functools")?.getattr("partial")?.call((slf.get_type(),), Some(&kwargs))?;
        Ok((partial, (me.q_min.clone(), me.q_max.clone()).into_pyobject(py)?))
    }

    fn __repr__(&self) -> String {
        format!(
            "JointLimits(q_min={:?}, q_max={:?}, rho={}, rho1={}, lambda_tune={}, return_gain={})",
            self.q_min, self.q_max, self.rho, self.rho1, self.lambda_tune, self.return_gain
        )
    }
}

// ---------------------------------------------------------------------------------------------------------
// HybridTask

enum Task {
    N6(Box<HybridTask<MAX_ROWS, 6>>),
    N7(Box<HybridTask<MAX_ROWS, 7>>),
}

/// Runs `$body` with `$t: &mut HybridTask<MAX_ROWS, N>` and `$n = N`.
macro_rules! with_task {
    ($task:expr, |$t:ident, $n:ident| $body:expr) => {
        match $task {
            Task::N6($t) => {
                const $n: usize = 6;
                $body
            }
            Task::N7($t) => {
                const $n: usize = 7;
                $body
            }
        }
    };
}

/// The outputs of the last step, read by the getters.
#[derive(Debug, Clone, Default)]
struct Snapshot {
    rank: usize,
    free_dofs: usize,
    w_is_interaction: bool,
    singular_values: Vec<f64>,
    lambda: f64,
    error_norm: f64,
    switch: f64,
    w_pinv_e1: Vec<f64>,
    w_pinv_w: Vec<f64>,
    classic: Vec<f64>,
    projector: Vec<f64>,
    primary: Vec<f64>,
    task: Vec<f64>,
    task_rate: Vec<f64>,
}

fn snapshot<const N: usize>(t: &HybridTask<MAX_ROWS, N>) -> Snapshot {
    Snapshot {
        rank: t.rank(),
        free_dofs: t.free_dofs(),
        w_is_interaction: t.w_is_interaction(),
        singular_values: t.singular_values().to_vec(),
        lambda: t.lambda(),
        error_norm: t.error_norm(),
        switch: t.switch(),
        w_pinv_e1: t.w_pinv_e1().as_slice().to_vec(),
        w_pinv_w: row_major(&t.w_pinv_w()).0,
        classic: row_major(t.classic_projector()).0,
        projector: row_major(t.projector()).0,
        primary: t.primary_velocity().as_slice().to_vec(),
        task: t.task_error().as_slice().to_vec(),
        task_rate: t.task_rate().as_slice().to_vec(),
    }
}

/// The inputs of the last step (replayed after unpickling, so the projector is restored).
#[derive(Debug, Clone)]
struct Last {
    error: Vec<f64>,
    jacobian: Vec<f64>,
    rows: usize,
    de1_dt: Option<Vec<f64>>,
    secondary: PySecondary,
}

fn step_n<const N: usize>(t: &mut HybridTask<MAX_ROWS, N>, last: &Last) -> PyResult<Vec<f64>> {
    let k = last.rows;
    let e = SVector::<f64, MAX_ROWS>::from_fn(|i, _| if i < k { last.error[i] } else { 0.0 });
    let j = SMatrix::<f64, MAX_ROWS, N>::from_fn(|i, c| if i < k { last.jacobian[i * N + c] } else { 0.0 });
    let d = last.de1_dt.as_ref().map(|d| SVector::<f64, MAX_ROWS>::from_fn(|i, _| if i < k { d[i] } else { 0.0 }));
    let sec = last.secondary.to_core::<N>()?;
    let v = t.step_jacobian(&e, k, &j, d.as_ref(), &sec).py()?;
    Ok(v.as_slice().to_vec())
}

/// A hybrid task `e = W⁺e₁ + (I − W⁺W) e₂` with the law `v = −λ e − ∂ê/∂t` [6.92]–[6.100]
/// (ViSP's `vpServo` with `secondaryTask`): a primary task of up to 32 rows and a `Secondary` carried out
/// through the projector — the classic `I − W⁺W` or, with `projector="large"`, the large projection operator
/// of Marey & Chaumette 2010 (ViSP's `getLargeP`, switch between `‖e‖ = e0` and `e1`). `dof` is the number
/// of controlled velocities: 6 for the camera twist (`J = L_s`), 6 or 7 in joint space (`J = L_s cVe eJe`).
#[pyclass(module = "visual_servoing", name = "HybridTask")]
pub struct PyHybridTask {
    task: Task,
    gain: PyGain,
    large: Option<(f64, f64)>,
    tolerance: f64,
    dof: usize,
    last: Option<Last>,
    snap: Option<Snapshot>,
}

impl PyHybridTask {
    fn build(gain: PyGain, large: Option<(f64, f64)>, tolerance: f64, dof: usize) -> PyResult<Self> {
        let projector = match large {
            None => Projector::Classic,
            Some((e0, e1)) => Projector::Large { e0, e1 },
        };
        let task = match dof {
            6 => Task::N6(Box::new(
                HybridTask::new(gain.inner).py()?.with_tolerance(tolerance).py()?.with_projector(projector).py()?,
            )),
            7 => Task::N7(Box::new(
                HybridTask::new(gain.inner).py()?.with_tolerance(tolerance).py()?.with_projector(projector).py()?,
            )),
            other => return Err(to_py(format!("HybridTask: dof must be 6 or 7, got {other}"))),
        };
        Ok(Self { task, gain, large, tolerance, dof, last: None, snap: None })
    }

    fn run(&mut self, last: Last) -> PyResult<Vec<f64>> {
        let (v, snap) = with_task!(&mut self.task, |t, N| {
            let v = step_n::<N>(t, &last)?;
            (v, snapshot::<N>(t))
        });
        self.last = Some(last);
        self.snap = Some(snap);
        Ok(v)
    }

    fn snap(&self) -> PyResult<&Snapshot> {
        self.snap.as_ref().ok_or_else(|| to_py("the hybrid task has not made a step yet: call step() first"))
    }
}

fn vec_out<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

#[pymethods]
impl PyHybridTask {
    #[new]
    #[pyo3(signature = (gain = None, projector = "classic", *, e0 = 0.1, e1 = 0.7, rank_tolerance = 1e-6, dof = 6))]
    fn new(
        gain: Option<&Bound<'_, PyAny>>,
        projector: &str,
        e0: f64,
        e1: f64,
        rank_tolerance: f64,
        dof: usize,
    ) -> PyResult<Self> {
        let gain = match gain {
            Some(g) if !g.is_none() => PyGain::from_arg(g)?,
            _ => PyGain::build(0.5, None, None, "velocity")?,
        };
        let large = match projector {
            "classic" => None,
            "large" => Some((e0, e1)),
            other => return Err(to_py(format!("projector must be \"classic\" or \"large\", got {other:?}"))),
        };
        Self::build(gain, large, rank_tolerance, dof)
    }

    /// One iteration: `error = s − s*` (k,), the task Jacobian `J` (k, dof) (`L_s` for the camera twist),
    /// a `Secondary` (or None) and optionally the feed-forward `∂ê₁/∂t` (k,) [6.100]. Returns `v` (dof,).
    #[pyo3(signature = (error, J, secondary = None, de1_dt = None))]
    #[allow(non_snake_case)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        error: In1<'py>,
        J: In2<'py>,
        secondary: Option<&Bound<'py, PyAny>>,
        de1_dt: Option<In1<'py>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let error = vec_any(&error);
        let k = error.len();
        if k > MAX_ROWS {
            return Err(to_py(format!("a HybridTask takes at most {MAX_ROWS} feature rows, got {k}")));
        }
        let jv = J.as_array();
        if jv.dim() != (k, self.dof) {
            let (r, c) = jv.dim();
            return Err(to_py(format!(
                "J: expected shape ({k}, {}) for an error of shape ({k},), got ({r}, {c})",
                self.dof
            )));
        }
        let jacobian: Vec<f64> = jv.iter().copied().collect();
        let de1_dt = de1_dt.map(|d| vec_any(&d));
        if let Some(d) = &de1_dt {
            check_len(d, k, "de1_dt")?;
        }
        let secondary = secondary_arg(secondary)?;
        let v = self.run(Last { error, jacobian, rows: k, de1_dt, secondary })?;
        Ok(PyArray1::from_vec(py, v))
    }

    /// The contribution `−λ P e₂ − P ∂e₂/∂t` (dof,) of a secondary task through the last step's projector.
    fn secondary<'py>(&self, py: Python<'py>, task: &PySecondary) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let v: Vec<f64> =
            with_task!(&self.task, |t, N| t.secondary(&task.to_core::<N>()?).py().map(|v| v.as_slice().to_vec()))?;
        Ok(PyArray1::from_vec(py, v))
    }

    /// Joint-limit avoidance at `q` with the last step's projector and primary velocity: `(q̇₂, zones,
    /// blocked)`; add `q̇₂` to the step's output.
    fn joint_limit_avoidance<'py>(
        &self,
        py: Python<'py>,
        limits: &PyJointLimits,
        q: In1<'py>,
    ) -> PyResult<LimitPy<'py>> {
        if limits.dof() != self.dof {
            return Err(to_py(format!("limits have {} joints, the task controls {}", limits.dof(), self.dof)));
        }
        let q = vec_any(&q);
        let (v, zones, blocked) = with_task!(&self.task, |t, N| {
            let (v, s) = t.joint_limit_avoidance(&limits.core::<N>()?, &svec(&q, "q")?).py()?;
            limit_out(v, s)
        });
        Ok((PyArray1::from_vec(py, v), zones, blocked))
    }

    /// Number of controlled velocities.
    #[getter]
    fn dof(&self) -> usize {
        self.dof
    }
    /// `"classic"` or `"large"`.
    #[getter]
    fn projector(&self) -> &'static str {
        if self.large.is_some() { "large" } else { "classic" }
    }
    /// The gain.
    #[getter]
    fn gain(&self) -> PyGain {
        self.gain
    }
    /// Rank of the task Jacobian at the last step.
    #[getter]
    fn rank(&self) -> PyResult<usize> {
        Ok(self.snap()?.rank)
    }
    /// `dof − rank`: the DOF the primary task leaves free (the class of its virtual link).
    #[getter]
    fn free_dofs(&self) -> PyResult<usize> {
        Ok(self.snap()?.free_dofs)
    }
    /// Whether `W = L̂_s` (full row rank) rather than a basis of its row space.
    #[getter]
    fn w_is_interaction(&self) -> PyResult<bool> {
        Ok(self.snap()?.w_is_interaction)
    }
    /// Singular values of the task Jacobian (decreasing).
    #[getter]
    fn singular_values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, &self.snap()?.singular_values))
    }
    /// The gain value `λ` used at the last step.
    #[getter]
    fn lambda_(&self) -> PyResult<f64> {
        Ok(self.snap()?.lambda)
    }
    /// `‖s − s*‖` at the last step.
    #[getter]
    fn error_norm(&self) -> PyResult<f64> {
        Ok(self.snap()?.error_norm)
    }
    /// The large projector's switch `λ̄(‖e‖)` (0 with the classic one).
    #[getter]
    fn switch(&self) -> PyResult<f64> {
        Ok(self.snap()?.switch)
    }
    /// `W⁺e₁ = L̂⁺(s − s*)` (dof,).
    #[getter]
    fn w_pinv_e1<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, &self.snap()?.w_pinv_e1))
    }
    /// `W⁺W` (dof, dof), the projector on the row space of the task Jacobian.
    #[getter]
    #[allow(non_snake_case)]
    fn WpW<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_flat(py, self.snap()?.w_pinv_w.clone(), self.dof, self.dof)
    }
    /// `I − W⁺W` (dof, dof), the classic projector (ViSP's `getI_WpW`).
    #[getter]
    #[allow(non_snake_case)]
    fn I_WpW<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_flat(py, self.snap()?.classic.clone(), self.dof, self.dof)
    }
    /// The projector `P` (dof, dof) the secondary task went through (classic or large; ViSP's `getLargeP`).
    #[getter]
    #[allow(non_snake_case)]
    fn P<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_flat(py, self.snap()?.projector.clone(), self.dof, self.dof)
    }
    /// `v₁ = −λ W⁺e₁ − W⁺∂ê₁/∂t` (dof,), the primary task's velocity.
    #[getter]
    fn primary_velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, &self.snap()?.primary))
    }
    /// The task function `e = W⁺e₁ + P e₂` (dof,) [6.92].
    #[getter]
    fn task_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, &self.snap()?.task))
    }
    /// `∂ê/∂t = W⁺∂ê₁/∂t + P ∂e₂/∂t` (dof,) [6.100].
    #[getter]
    fn task_rate<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, &self.snap()?.task_rate))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.borrow();
        let (e0, e1) = me.large.unwrap_or((0.1, 0.7));
        let kwargs = PyDict::new(py);
        kwargs.set_item("e0", e0)?;
        kwargs.set_item("e1", e1)?;
        kwargs.set_item("rank_tolerance", me.tolerance)?;
        kwargs.set_item("dof", me.dof)?;
        let partial = py.import("functools")?.getattr("partial")?.call((slf.get_type(),), Some(&kwargs))?;
        let args = (Py::new(py, me.gain)?, me.projector()).into_pyobject(py)?;
        let state = me
            .last
            .as_ref()
            .map(|l| (l.error.clone(), l.jacobian.clone(), l.rows, l.de1_dt.clone(), Py::new(py, l.secondary.clone())));
        let state = match state {
            Some((a, b, c, d, s)) => Some((a, b, c, d, s?)),
            None => None,
        };
        (partial, args, state).into_pyobject(py)
    }

    /// Restores the last step (replayed, so the projector and the outputs come back).
    #[allow(clippy::type_complexity)]
    fn __setstate__(
        &mut self,
        py: Python<'_>,
        state: Option<(Vec<f64>, Vec<f64>, usize, Option<Vec<f64>>, Py<PySecondary>)>,
    ) -> PyResult<()> {
        if let Some((error, jacobian, rows, de1_dt, secondary)) = state {
            let secondary = secondary.bind(py).get().clone();
            self.run(Last { error, jacobian, rows, de1_dt, secondary })?;
        }
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!("HybridTask(gain={:?}, projector={:?}, dof={})", self.gain.inner.at_zero(), self.projector(), self.dof)
    }
}

// ---------------------------------------------------------------------------------------------------------
// VirtualLink

/// The virtual link of an interaction matrix `L_s` (k, 6) [6.87]–[6.89]: its class `dim Ker L_s`
/// (`class_`), its name from the chapter's table (`"pivot ball"`...), an orthonormal basis of the kernel
/// (the camera motions that leave `s` unchanged), its translations and rotations and their geometry.
#[pyclass(module = "visual_servoing", name = "VirtualLink", frozen)]
#[derive(Debug, Clone)]
pub struct PyVirtualLink {
    inner: VirtualLink,
    l: Vec<[f64; 6]>,
    tolerance: f64,
}

#[pymethods]
impl PyVirtualLink {
    /// The virtual link of `L` (k, 6), `k ≤ 64`; singular values `≤ rank_tolerance · σ_max` count as zero.
    #[new]
    #[pyo3(signature = (L, rank_tolerance = 1e-6))]
    #[allow(non_snake_case)]
    fn new(L: In2<'_>, rank_tolerance: f64) -> PyResult<Self> {
        let l = crate::conv::rows::<6>(&L, "L")?;
        if l.len() > MAX_LINK_ROWS {
            return Err(to_py(format!("VirtualLink takes at most {MAX_LINK_ROWS} rows, got {}", l.len())));
        }
        let m = Interaction::<MAX_LINK_ROWS>::from_fn(|i, j| l.get(i).map_or(0.0, |r| r[j]));
        let inner = VirtualLink::with_tolerance(&m, rank_tolerance).py()?;
        Ok(Self { inner, l, tolerance: rank_tolerance })
    }

    /// The class of the link, `dim Ker L_s = 6 − rank L_s` (`class` is a Python keyword).
    #[getter]
    fn class_(&self) -> usize {
        self.inner.class()
    }
    /// `rank L_s`.
    #[getter]
    fn rank(&self) -> usize {
        self.inner.rank()
    }
    /// The link's name: `"rigid"`, `"prismatic"`, `"rotoid"`, `"helical"`, `"sliding pivot"`,
    /// `"planar rest"`, `"pivot ball"`, `"rectilinear"`, `"annular linear"`, `"punctual"`, `"free"` or
    /// `"unnamed link"`.
    #[getter]
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    /// Whether the link has a name in the chapter's table (or is helical/free).
    #[getter]
    fn named(&self) -> bool {
        !matches!(self.inner.kind(), LinkKind::Other { .. })
    }
    /// Dimension of the pure translations in the kernel.
    #[getter]
    fn translations(&self) -> usize {
        self.inner.translations()
    }
    /// Dimension of the rotational part of the kernel.
    #[getter]
    fn rotations(&self) -> usize {
        self.inner.rotations()
    }
    /// Singular values of `L_s` (6,), decreasing.
    #[getter]
    fn singular_values<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.singular_values())
    }
    /// An orthonormal basis of `Ker L_s`, as columns (6, class).
    #[getter]
    fn kernel<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (v, r, c) = row_major(&self.inner.kernel());
        out_flat(py, v, r, c)
    }
    /// The orthogonal projector `N Nᵀ = I − L⁺L` (6, 6) on the kernel.
    #[getter]
    fn kernel_projector<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (v, r, c) = row_major(&self.inner.kernel_projector());
        out_flat(py, v, r, c)
    }
    /// An orthonormal basis of the free translations, as columns (3, translations).
    #[getter]
    fn translation_directions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (v, r, c) = row_major(&self.inner.translation_directions());
        out_flat(py, v, r, c)
    }
    /// The rotational generators as columns (6, rotations): kernel twists `(v, ω)` with unit `ω`.
    #[getter]
    fn rotation_generators<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let r = self.inner.rotations();
        let mut out = vec![0.0; 6 * r];
        for j in 0..r {
            if let Some(g) = self.inner.rotation_generator(j) {
                for i in 0..6 {
                    out[i * r + j] = g[i];
                }
            }
        }
        out_flat(py, out, 6, r)
    }
    /// The screw axis `(point (3,), direction (3,), pitch)` of each rotational generator (camera frame).
    #[getter]
    fn screw_axes<'py>(&self, py: Python<'py>) -> Vec<ScrewPy<'py>> {
        (0..self.inner.rotations())
            .filter_map(|i| self.inner.screw_axis(i))
            .map(|a| {
                (
                    PyArray1::from_slice(py, a.point.as_slice()),
                    PyArray1::from_slice(py, a.direction.as_slice()),
                    a.pitch,
                )
            })
            .collect()
    }
    /// With three free rotations: the point (3,) they are about (closest to the camera origin), else None.
    #[getter]
    fn rotation_centre<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner.rotation_centre().map(|p| PyArray1::from_slice(py, p.as_slice()))
    }
    /// Whether `twist` (6,) is a free motion: `‖(I − N Nᵀ) v‖ ≤ tolerance ‖v‖`.
    #[pyo3(signature = (twist, tolerance = 1e-9))]
    fn contains(&self, twist: In1<'_>, tolerance: f64) -> PyResult<bool> {
        Ok(self.inner.contains(&crate::conv::vector::<6>(&twist, "twist")?, tolerance))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let l = crate::conv::out_rows6(py, &me.l);
        Ok((slf.get_type().into_any(), (l, me.tolerance).into_pyobject(py)?))
    }

    fn __repr__(&self) -> String {
        format!("VirtualLink(class_={}, name={:?})", self.inner.class(), self.inner.name())
    }
}
