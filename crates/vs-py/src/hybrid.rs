//! Hybrid tasks (vs-sim's `DynHybridTask`, `DynJointLimits` over `vs_core::hybrid`: `HybridTask`,
//! `Secondary`, the projectors, `JointLimits`) and virtual links (`vs_core::virtual_link::VirtualLink`).
//! Arrays in, arrays out; the task runs in the core.

use crate::control::PyGain;
use crate::conv::{In1, In2, out_flat, vec_any};
use crate::errors::{IntoPyResult, shape_error, to_py};
use crate::parts::{part, reduce, to_parts};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use vs_core::gain::Gain;
use vs_core::hybrid::{
    DEFAULT_RETURN_GAIN, HybridConfig, Projector, VISP_LAMBDA_TUNE, VISP_LARGE_E0, VISP_LARGE_E1, VISP_RHO, VISP_RHO1,
};
use vs_core::math::Interaction;
use vs_core::solve::VISP_RANK_TOLERANCE;
use vs_core::virtual_link::{LinkKind, VirtualLink};
use vs_sim::dynamic::MAX_ROWS;
use vs_sim::dynamic::hybrid::{
    DynHybridState, DynHybridTask, DynJointLimitStatus, DynJointLimits, DynJointLimitsConfig, DynSecondary, JointVector,
};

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

    fn to_dyn(&self) -> DynSecondary<'_> {
        match self.kind {
            SecondaryKind::None => DynSecondary::None,
            SecondaryKind::Velocity => DynSecondary::Velocity(&self.a),
            SecondaryKind::Gradient => DynSecondary::Gradient { gradient: &self.a, weight: self.weight },
            SecondaryKind::Task => DynSecondary::Task { e2: &self.a, de2_dt: &self.b },
        }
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
    fn velocity(v: In1<'_>) -> PyResult<Self> {
        Ok(Self { kind: SecondaryKind::Velocity, a: vec_any(&v, "v")?, b: Vec::new(), weight: 0.0 })
    }

    /// Descend a cost `h`: `e₂ = weight · ∂h/∂q`, the law adds `−λ P e₂` (`weight ≥ 0`).
    #[staticmethod]
    #[pyo3(signature = (gradient, weight = 1.0))]
    fn gradient(gradient: In1<'_>, weight: f64) -> PyResult<Self> {
        Ok(Self { kind: SecondaryKind::Gradient, a: vec_any(&gradient, "gradient")?, b: Vec::new(), weight })
    }

    /// Any `e₂` (dof,) with its time derivative `∂e₂/∂t`: the law adds `−λ P e₂ − P ∂e₂/∂t` [6.97].
    #[staticmethod]
    fn task(e2: In1<'_>, de2_dt: In1<'_>) -> PyResult<Self> {
        Ok(Self { kind: SecondaryKind::Task, a: vec_any(&e2, "e2")?, b: vec_any(&de2_dt, "de2_dt")?, weight: 0.0 })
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
            Err(_) => Err(pyo3::exceptions::PyTypeError::new_err(
                "secondary must be a visual_servoing.Secondary (Secondary.velocity(v), .gradient(g, weight), \
                 .task(e2, de2_dt)) or None",
            )),
        },
    }
}

// ---------------------------------------------------------------------------------------------------------
// JointLimits

/// `(q̇₂, zones, blocked)` as returned to Python.
type LimitPy<'py> = (Bound<'py, PyArray1<f64>>, Vec<&'static str>, Vec<bool>);
/// `(point, direction, pitch)` of a screw axis.
type ScrewPy<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, f64);

fn limit_out<'py>(py: Python<'py>, (v, s): (JointVector, DynJointLimitStatus)) -> LimitPy<'py> {
    (PyArray1::from_slice(py, &v), s.zones().iter().map(|z| z.name()).collect(), s.blocked().to_vec())
}

/// Joint limits `q_min < q_max` and the parameters of their avoidance (Marey & Chaumette 2010, ViSP's
/// `secondaryTaskJointLimitAvoidance`): `rho`, `rho1` set the safe and activation zones, `lambda_tune` how
/// much of the primary motion towards a limit is reversed, `return_gain` (s⁻¹; 0 is ViSP's behaviour) keeps
/// the avoidance active inside the critical zone. 1 to 16 joints.
#[pyclass(module = "visual_servoing", name = "JointLimits", frozen)]
#[derive(Debug, Clone)]
pub struct PyJointLimits {
    inner: DynJointLimits,
}

impl PyJointLimits {
    fn build(
        q_min: Vec<f64>,
        q_max: Vec<f64>,
        rho: f64,
        rho1: f64,
        lambda_tune: f64,
        return_gain: f64,
    ) -> PyResult<Self> {
        let config = DynJointLimitsConfig { q_min, q_max, rho, rho1, lambda_tune, return_gain };
        Ok(Self { inner: DynJointLimits::from_config(&config).py()? })
    }
}

#[pymethods]
impl PyJointLimits {
    #[new]
    #[pyo3(signature = (
        q_min, q_max, *, rho = VISP_RHO, rho1 = VISP_RHO1, lambda_tune = VISP_LAMBDA_TUNE,
        return_gain = DEFAULT_RETURN_GAIN
    ))]
    fn new(q_min: In1<'_>, q_max: In1<'_>, rho: f64, rho1: f64, lambda_tune: f64, return_gain: f64) -> PyResult<Self> {
        Self::build(vec_any(&q_min, "q_min")?, vec_any(&q_max, "q_max")?, rho, rho1, lambda_tune, return_gain)
    }

    /// The limits of a `Robot` (its URDF position limits).
    #[staticmethod]
    #[pyo3(signature = (
        robot, *, rho = VISP_RHO, rho1 = VISP_RHO1, lambda_tune = VISP_LAMBDA_TUNE, return_gain = DEFAULT_RETURN_GAIN
    ))]
    fn from_robot(robot: &Bound<'_, PyAny>, rho: f64, rho1: f64, lambda_tune: f64, return_gain: f64) -> PyResult<Self> {
        let lim: Vec<[f64; 2]> = robot.getattr("joint_limits")?.call_method0("tolist")?.extract()?;
        Self::build(
            lim.iter().map(|l| l[0]).collect(),
            lim.iter().map(|l| l[1]).collect(),
            rho,
            rho1,
            lambda_tune,
            return_gain,
        )
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    #[getter]
    fn q_min<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.config().q_min)
    }
    #[getter]
    fn q_max<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.config().q_max)
    }

    /// The thresholds of joint `i`: `(q_l1_min, q_l0_min, q_l0_max, q_l1_max)`.
    fn thresholds(&self, i: usize) -> PyResult<(f64, f64, f64, f64)> {
        self.inner.thresholds(i).py()?.ok_or_else(|| {
            to_py(vs_core::Error::CapacityExceeded { input: "joint index", needed: i + 1, capacity: self.inner.dof() })
        })
    }

    /// The cost of [MAR 96] `h = ½ Σ (q_i − q̄_i)²/Δq_i` outside the safe zone.
    fn cost(&self, q: In1<'_>) -> PyResult<f64> {
        self.inner.cost(&vec_any(&q, "q")?).py()
    }

    /// `∂h/∂q` (dof,): use it as `Secondary.gradient(limits.cost_gradient(q), weight)`.
    fn cost_gradient<'py>(&self, py: Python<'py>, q: In1<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_slice(py, &self.inner.cost_gradient(&vec_any(&q, "q")?).py()?))
    }

    /// The avoidance velocity `q̇₂` (dof,) at `q` for the primary joint velocity `qdot1` and the projector
    /// `P` (dof, dof) of the hybrid task, with the zone of each joint (`"safe"`, `"activation"`,
    /// `"critical"`) and whether it is blocked (the projector cannot move it).
    #[allow(non_snake_case)]
    fn velocity<'py>(&self, py: Python<'py>, q: In1<'py>, qdot1: In1<'py>, P: In2<'py>) -> PyResult<LimitPy<'py>> {
        let n = self.inner.dof();
        let pv = P.view("P")?;
        if pv.dim() != (n, n) {
            let (r, c) = pv.dim();
            return Err(to_py(format!("P: expected shape ({n}, {n}), got ({r}, {c})")));
        }
        let p: Vec<f64> = pv.iter().copied().collect();
        Ok(limit_out(py, self.inner.velocity(&vec_any(&q, "q")?, &vec_any(&qdot1, "qdot1")?, &p).py()?))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let c = slf.get().inner.config();
        let kwargs = PyDict::new(py);
        kwargs.set_item("rho", c.rho)?;
        kwargs.set_item("rho1", c.rho1)?;
        kwargs.set_item("lambda_tune", c.lambda_tune)?;
        kwargs.set_item("return_gain", c.return_gain)?;
        // functools.partial(JointLimits, **kwargs)(q_min, q_max)
        let partial = py.import("functools")?.getattr("partial")?.call((slf.get_type(),), Some(&kwargs))?;
        Ok((partial, (c.q_min.clone(), c.q_max.clone()).into_pyobject(py)?))
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!(
            "JointLimits(q_min={:?}, q_max={:?}, rho={}, rho1={}, lambda_tune={}, return_gain={})",
            c.q_min, c.q_max, c.rho, c.rho1, c.lambda_tune, c.return_gain
        )
    }
}

// ---------------------------------------------------------------------------------------------------------
// HybridTask

/// A hybrid task `e = W⁺e₁ + (I − W⁺W) e₂` with the law `v = −λ e − ∂ê/∂t` [6.92]–[6.100]
/// (ViSP's `vpServo` with `secondaryTask`): a primary task of up to 64 rows and a `Secondary` carried out
/// through the projector — the classic `I − W⁺W` or, with `projector="large"`, the large projection operator
/// of Marey & Chaumette 2010 (ViSP's `getLargeP`, switch between `‖e‖ = e0` and `e1`). `dof` is the number
/// of controlled velocities, 1 to 16: 6 for the camera twist (`J = L_s`), the joints in joint space
/// (`J = L_s cVe eJe`).
#[pyclass(module = "visual_servoing", name = "HybridTask")]
pub struct PyHybridTask {
    inner: DynHybridTask,
}

fn vec_out<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

impl PyHybridTask {
    /// The state of the last step, or an error before the first.
    fn last(&self) -> PyResult<DynHybridState> {
        let s = self.inner.state();
        if !s.ready {
            return Err(to_py("the hybrid task has not made a step yet: call step() first"));
        }
        Ok(s)
    }
}

#[pymethods]
impl PyHybridTask {
    #[new]
    #[pyo3(signature = (
        gain = None, projector = "classic", *, e0 = VISP_LARGE_E0, e1 = VISP_LARGE_E1,
        rank_tolerance = VISP_RANK_TOLERANCE, dof = 6
    ))]
    fn new(
        gain: Option<&Bound<'_, PyAny>>,
        projector: &str,
        e0: f64,
        e1: f64,
        rank_tolerance: f64,
        dof: usize,
    ) -> PyResult<Self> {
        let projector = match projector.parse::<Projector>().py()? {
            Projector::Large { .. } => Projector::Large { e0, e1 },
            classic => classic,
        };
        let config = HybridConfig { gain: *PyGain::from_option(gain)?.config(), rank_tolerance, projector };
        Ok(Self { inner: DynHybridTask::new(&config, dof).py()? })
    }

    /// The task restored from `HybridTask.to_parts()` (JSON of its configuration and state).
    #[staticmethod]
    fn from_parts(config: &str, state: &str) -> PyResult<Self> {
        let (config, state): (HybridConfig, DynHybridState) = (part(config, "config")?, part(state, "state")?);
        Ok(Self { inner: DynHybridTask::from_parts(&config, &state).py()? })
    }

    /// `(config_json, state_json)`: everything `HybridTask.from_parts` needs.
    fn to_parts(&self) -> PyResult<(String, String)> {
        to_parts(&self.inner.config(), &self.inner.state())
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
        let error = vec_any(&error, "error")?;
        let (k, dof) = (error.len(), self.inner.dof());
        let jv = J.view("J")?;
        if jv.dim() != (k, dof) {
            let (r, c) = jv.dim();
            return Err(shape_error(format!(
                "J: expected shape ({k}, {dof}) for an error of shape ({k},), got ({r}, {c})"
            )));
        }
        let jacobian: Vec<f64> = jv.iter().copied().collect();
        let de1_dt = de1_dt.map(|d| vec_any(&d, "de1_dt")).transpose()?;
        let secondary = secondary_arg(secondary)?;
        let v = self.inner.step(&error, &jacobian, de1_dt.as_deref(), &secondary.to_dyn()).py()?;
        Ok(vec_out(py, &v))
    }

    /// The contribution `−λ P e₂ − P ∂e₂/∂t` (dof,) of a secondary task through the last step's projector.
    fn secondary<'py>(&self, py: Python<'py>, task: &PySecondary) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, &self.inner.secondary(&task.to_dyn()).py()?))
    }

    /// Joint-limit avoidance at `q` with the last step's projector and primary velocity: `(q̇₂, zones,
    /// blocked)`; add `q̇₂` to the step's output.
    fn joint_limit_avoidance<'py>(
        &self,
        py: Python<'py>,
        limits: &PyJointLimits,
        q: In1<'py>,
    ) -> PyResult<LimitPy<'py>> {
        Ok(limit_out(py, self.inner.joint_limit_avoidance(&limits.inner, &vec_any(&q, "q")?).py()?))
    }

    /// Number of controlled velocities.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }
    /// `"classic"` or `"large"`.
    #[getter]
    fn projector(&self) -> &'static str {
        self.inner.config().projector.name()
    }
    /// The gain.
    #[getter]
    fn gain(&self) -> PyResult<PyGain> {
        Ok(PyGain { inner: Gain::from_config(&self.inner.config().gain).py()? })
    }
    /// Rank of the task Jacobian at the last step.
    #[getter]
    fn rank(&self) -> PyResult<usize> {
        Ok(self.last()?.rank)
    }
    /// `dof − rank`: the DOF the primary task leaves free (the class of its virtual link).
    #[getter]
    fn free_dofs(&self) -> PyResult<usize> {
        Ok(self.inner.dof() - self.last()?.rank)
    }
    /// Whether `W = L̂_s` (full row rank) rather than a basis of its row space.
    #[getter]
    fn w_is_interaction(&self) -> PyResult<bool> {
        self.last()?;
        Ok(self.inner.w_is_interaction())
    }
    /// Singular values of the task Jacobian (decreasing).
    #[getter]
    fn singular_values<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, &self.last()?.singular_values))
    }
    /// The gain value `λ` used at the last step.
    #[getter]
    fn lambda_(&self) -> PyResult<f64> {
        Ok(self.last()?.lambda)
    }
    /// `‖s − s*‖` at the last step.
    #[getter]
    fn error_norm(&self) -> PyResult<f64> {
        Ok(self.last()?.error_norm)
    }
    /// The large projector's switch `λ̄(‖e‖)` (0 with the classic one).
    #[getter]
    fn switch(&self) -> PyResult<f64> {
        Ok(self.last()?.switch)
    }
    /// `W⁺e₁ = L̂⁺(s − s*)` (dof,).
    #[getter]
    fn w_pinv_e1<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, &self.last()?.w_pinv_e1))
    }
    /// `W⁺W` (dof, dof), the projector on the row space of the task Jacobian.
    #[getter]
    #[allow(non_snake_case)]
    fn WpW<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.last()?;
        out_flat(py, self.inner.w_pinv_w(), self.inner.dof(), self.inner.dof())
    }
    /// `I − W⁺W` (dof, dof), the classic projector (ViSP's `getI_WpW`).
    #[getter]
    #[allow(non_snake_case)]
    fn I_WpW<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_flat(py, self.last()?.classic, self.inner.dof(), self.inner.dof())
    }
    /// The projector `P` (dof, dof) the secondary task went through (classic or large; ViSP's `getLargeP`).
    #[getter]
    #[allow(non_snake_case)]
    fn P<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        out_flat(py, self.last()?.projector, self.inner.dof(), self.inner.dof())
    }
    /// `v₁ = −λ W⁺e₁ − W⁺∂ê₁/∂t` (dof,), the primary task's velocity.
    #[getter]
    fn primary_velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, &self.last()?.primary))
    }
    /// The task function `e = W⁺e₁ + P e₂` (dof,) [6.92].
    #[getter]
    fn task_error<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, &self.last()?.task))
    }
    /// `∂ê/∂t = W⁺∂ê₁/∂t + P ∂e₂/∂t` (dof,) [6.100].
    #[getter]
    fn task_rate<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(vec_out(py, &self.last()?.task_rate))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.borrow().to_parts()?)
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!(
            "HybridTask(gain={:?}, projector={:?}, dof={})",
            c.gain.lambda_zero,
            c.projector.name(),
            self.inner.dof()
        )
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
    #[pyo3(signature = (L, rank_tolerance = vs_core::solve::VISP_RANK_TOLERANCE))]
    #[allow(non_snake_case)]
    fn new(L: In2<'_>, rank_tolerance: f64) -> PyResult<Self> {
        let l = crate::conv::rows::<6>(&L, "L")?;
        if l.len() > MAX_ROWS {
            return Err(to_py(format!("VirtualLink takes at most {MAX_ROWS} rows, got {}", l.len())));
        }
        let m = Interaction::<MAX_ROWS>::from_fn(|i, j| l.get(i).map_or(0.0, |r| r[j]));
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
