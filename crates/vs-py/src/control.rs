//! The control side: `Gain`, `Servo` (vs-sim's `DynServo`: the core's `law::Servo` over a `Stack` of up to
//! 64 rows) and its `Diagnostics`. Conversion and error mapping only.

use crate::conv::{In1, In2, out1, rows, vec_any, vector};
use crate::errors::{IntoPyResult, shape_error, to_py};
use crate::features::{angle_flags, l_rows};
use crate::parts::{part, reduce, to_parts};
use numpy::{Complex64, PyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use vs_core::diagnostics::Diagnostics;
use vs_core::gain::{Gain, GainInput};
use vs_core::law::{DEFAULT_KERNEL_THRESHOLD, Inversion, ServoConfig, VISP_MU};
use vs_core::math::Vec6;
use vs_core::solve::VISP_RANK_TOLERANCE;
use vs_sim::dynamic::servo::{DynServo, DynServoState, Rows, StepMode};

// ---------------------------------------------------------------------------------------------------------
// Gain

/// A gain `λ`: constant, or adaptive `λ(x) = (λ0 − λ∞) exp(−λ'0 x / (λ0 − λ∞)) + λ∞` (ViSP's vpAdaptiveGain).
#[pyclass(module = "visual_servoing", name = "Gain", frozen)]
#[derive(Debug, Clone, Copy)]
pub struct PyGain {
    pub inner: Gain,
}

impl PyGain {
    pub(crate) fn build(l0: f64, linf: Option<f64>, slope: Option<f64>, input: &str) -> PyResult<Self> {
        let input: GainInput = input.parse().py()?;
        let inner = match (linf, slope) {
            (None, None) => Gain::constant(l0).py()?,
            (Some(li), Some(sl)) => Gain::adaptive(l0, li, sl).py()?,
            _ => return Err(to_py("an adaptive gain needs lambda_infinity and slope_zero")),
        };
        Ok(Self { inner: inner.with_input(input) })
    }

    /// A gain from a `Gain`, a number (constant) or a `(λ0, λ∞, λ'0)` tuple (adaptive).
    pub fn from_arg(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(g) = obj.cast::<PyGain>() {
            return Ok(*g.get());
        }
        if let Ok(l) = obj.extract::<f64>() {
            return Ok(Self { inner: Gain::constant(l).py()? });
        }
        if let Ok((a, b, c)) = obj.extract::<(f64, f64, f64)>() {
            return Ok(Self { inner: Gain::adaptive(a, b, c).py()? });
        }
        Err(pyo3::exceptions::PyTypeError::new_err(
            "gain must be a number, a visual_servoing.Gain or a (lambda_zero, lambda_infinity, slope_zero) tuple",
        ))
    }

    /// A gain argument, `None` for [`Gain::default`].
    pub fn from_option(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Gain> {
        match obj {
            Some(g) if !g.is_none() => Ok(Self::from_arg(g)?.inner),
            _ => Ok(Gain::default()),
        }
    }

    fn is_plain_constant(&self) -> bool {
        let c = self.inner.config();
        c.lambda_zero == c.lambda_infinity && c.slope_zero == 0.0
    }
}

#[pymethods]
impl PyGain {
    /// `Gain(λ)` is constant; `Gain(λ0, λ∞, λ'0)` adaptive. `input` is what the adaptive gain is evaluated at:
    /// `"velocity"` (`‖L⁺e‖∞`, ViSP's) or `"error"` (`‖e‖`).
    #[new]
    #[pyo3(signature = (lambda_zero, lambda_infinity = None, slope_zero = None, input = "velocity"))]
    fn new(lambda_zero: f64, lambda_infinity: Option<f64>, slope_zero: Option<f64>, input: &str) -> PyResult<Self> {
        Self::build(lambda_zero, lambda_infinity, slope_zero, input)
    }

    /// The adaptive gain with `λ(0) = lambda_zero`, `λ(∞) = lambda_infinity`, slope `−slope_zero` at 0.
    #[staticmethod]
    #[pyo3(signature = (lambda_zero, lambda_infinity, slope_zero, input = "velocity"))]
    fn adaptive(lambda_zero: f64, lambda_infinity: f64, slope_zero: f64, input: &str) -> PyResult<Self> {
        Self::build(lambda_zero, Some(lambda_infinity), Some(slope_zero), input)
    }

    /// ViSP's default adaptive gain `(1.666, 0.1666, 1.666)`.
    #[staticmethod]
    fn visp_default() -> Self {
        Self { inner: Gain::visp_default() }
    }

    /// `λ(x)` for `x ∈ [0, ∞]` (NaN: `NonFiniteError`; `x < 0`: `VisualServoingError`).
    fn __call__(&self, x: f64) -> PyResult<f64> {
        self.inner.value(x).py()
    }

    /// `λ(x)` for `x ∈ [0, ∞]` (NaN: `NonFiniteError`; `x < 0`: `VisualServoingError`).
    fn value(&self, x: f64) -> PyResult<f64> {
        self.inner.value(x).py()
    }

    /// `λ(0)`.
    #[getter]
    fn at_zero(&self) -> f64 {
        self.inner.at_zero()
    }

    /// `λ(∞)`.
    #[getter]
    fn at_infinity(&self) -> f64 {
        self.inner.at_infinity()
    }

    /// Whether the gain is constant.
    #[getter]
    fn is_constant(&self) -> bool {
        self.inner.is_constant()
    }

    /// `"velocity"` or `"error"`.
    #[getter]
    fn input(&self) -> &'static str {
        self.inner.input().name()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let c = slf.get().inner.config();
        let args = (c.lambda_zero, c.lambda_infinity, c.slope_zero, c.input.name()).into_pyobject(slf.py())?;
        Ok((slf.get_type().into_any(), args))
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        if self.is_plain_constant() {
            format!("Gain({})", c.lambda_zero)
        } else {
            format!("Gain({}, {}, {}, input={:?})", c.lambda_zero, c.lambda_infinity, c.slope_zero, c.input.name())
        }
    }
}

// ---------------------------------------------------------------------------------------------------------
// Diagnostics

/// The state of the last iteration of a law (read-only).
#[pyclass(module = "visual_servoing", name = "Diagnostics", frozen, get_all)]
#[derive(Debug, Clone)]
pub struct PyDiagnostics {
    /// Iterations computed so far.
    iteration: u64,
    /// Number of feature rows `k`.
    rows: usize,
    /// `‖s − s*‖`.
    error_norm: f64,
    /// `‖C (s − s*)‖`.
    task_error_norm: f64,
    /// The gain `λ` used.
    gain: f64,
    /// `"normal_equations"`, `"svd"` or `"product"`.
    method: &'static str,
    /// Rank of `L̂`.
    rank: usize,
    /// Condition number of `L̂` (a bound when `condition_is_bound`).
    condition: f64,
    /// Whether `condition` is the fast path's bound.
    condition_is_bound: bool,
    /// Singular values of `L̂` (decreasing), when the SVD ran.
    singular_values: Option<Vec<f64>>,
    /// Rank of `C`.
    c_rank: usize,
    /// Condition number of `C`.
    c_condition: f64,
    /// `‖P (s − s*)‖ / ‖s − s*‖`.
    range_fraction: f64,
    /// `s − s*` is (nearly) in `Ker C`: a local minimum.
    near_kernel: bool,
    /// Rank of `L̂` below `min(k, 6)`.
    rank_deficient: bool,
}

impl From<&Diagnostics> for PyDiagnostics {
    fn from(d: &Diagnostics) -> Self {
        Self {
            iteration: d.iteration,
            rows: d.rows,
            error_norm: d.error_norm,
            task_error_norm: d.task_error_norm,
            gain: d.gain,
            method: d.method.name(),
            rank: d.rank,
            condition: d.condition,
            condition_is_bound: d.condition_is_bound,
            singular_values: d.singular_values.map(|s| s.to_vec()),
            c_rank: d.c_rank,
            c_condition: d.c_condition,
            range_fraction: d.range_fraction,
            near_kernel: d.near_kernel,
            rank_deficient: d.rank_deficient(),
        }
    }
}

#[pymethods]
impl PyDiagnostics {
    /// The fields as a dict.
    fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("iteration", self.iteration)?;
        d.set_item("rows", self.rows)?;
        d.set_item("error_norm", self.error_norm)?;
        d.set_item("task_error_norm", self.task_error_norm)?;
        d.set_item("gain", self.gain)?;
        d.set_item("method", self.method)?;
        d.set_item("rank", self.rank)?;
        d.set_item("condition", self.condition)?;
        d.set_item("condition_is_bound", self.condition_is_bound)?;
        d.set_item("singular_values", self.singular_values.clone())?;
        d.set_item("c_rank", self.c_rank)?;
        d.set_item("c_condition", self.c_condition)?;
        d.set_item("range_fraction", self.range_fraction)?;
        d.set_item("near_kernel", self.near_kernel)?;
        d.set_item("rank_deficient", self.rank_deficient)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!(
            "Diagnostics(iteration={}, rows={}, error_norm={:.3e}, gain={}, rank={}, condition={:.3e}, method={:?}, near_kernel={})",
            self.iteration,
            self.rows,
            self.error_norm,
            self.gain,
            self.rank,
            self.condition,
            self.method,
            self.near_kernel
        )
    }
}

// ---------------------------------------------------------------------------------------------------------
// Servo

/// Reads `t`, `e_dot_0` and `de_dt` into the law a step computes.
fn step_mode(de_dt: Option<In1<'_>>, t: Option<f64>, e_dot_0: Option<In1<'_>>) -> PyResult<StepMode> {
    let de_dt = de_dt.map(|d| vector::<6>(&d, "de_dt")).transpose()?;
    let e_dot_0 = e_dot_0.map(|d| vector::<6>(&d, "e_dot_0")).transpose()?;
    match (de_dt, t, e_dot_0) {
        (None, None, None) => Ok(StepMode::Plain),
        (Some(d), None, None) => Ok(StepMode::FeedForward(d)),
        (None, Some(t), None) => Ok(StepMode::Sequenced(t)),
        (None, Some(t), Some(e)) => Ok(StepMode::SequencedWithRate(t, e)),
        (None, None, Some(_)) => Err(to_py("e_dot_0 is the initial task derivative of sequencing: give t too")),
        (Some(_), _, _) => Err(to_py("de_dt (feed-forward) and t (sequencing) are two different laws: give one")),
    }
}

/// A visual servo: `v = −λ (C L̂)⁺ C (s − s*)`, configured once, stepped with feature rows.
///
/// `interaction` chooses `L̂`: `"current"` (`L_s`), `"desired"` (`L_{s*}`, computed once at the first step),
/// `"mean"` (`½(L_s + L_{s*})`) or `"user"` (`set_interaction`). `inversion` chooses `C`: `"pinv"` (ViSP's
/// pseudo-inverse), `"dls"` (damped least squares with `damping`), `"transpose"`, or `"user"`
/// (`set_combination`). The stack capacity (8, 16, 32 or 64 rows) grows to the rows given, keeping
/// everything the servo has learnt.
#[pyclass(module = "visual_servoing", name = "Servo")]
pub struct PyServo {
    inner: DynServo,
}

impl PyServo {
    /// One step over rows already read.
    pub fn step_rows(&mut self, rows: &Rows<'_>, mode: StepMode) -> PyResult<Vec6> {
        self.inner.reserve(rows.s.len()).py()?;
        self.inner.step(rows, mode).py()
    }
}

#[pymethods]
impl PyServo {
    #[new]
    #[pyo3(signature = (
        gain = None, interaction = "current", inversion = "pinv", damping = None, *,
        rank_tolerance = VISP_RANK_TOLERANCE, diagnostics = "basic", mu = VISP_MU,
        kernel_threshold = DEFAULT_KERNEL_THRESHOLD
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        gain: Option<&Bound<'_, PyAny>>,
        interaction: &str,
        inversion: &str,
        damping: Option<f64>,
        rank_tolerance: f64,
        diagnostics: &str,
        mu: f64,
        kernel_threshold: f64,
    ) -> PyResult<Self> {
        let config = ServoConfig {
            gain: *PyGain::from_option(gain)?.config(),
            source: interaction.parse().py()?,
            inversion: Inversion::from_name(inversion, damping).py()?,
            rank_tolerance,
            mu,
            kernel_threshold,
            diagnostics: diagnostics.parse().py()?,
            ..ServoConfig::default()
        };
        Ok(Self { inner: DynServo::new(&config, 1).py()? })
    }

    /// The servo that continues from `Servo.to_parts()` (JSON of its configuration and state).
    #[staticmethod]
    fn from_parts(config: &str, state: &str) -> PyResult<Self> {
        let (config, state): (ServoConfig, DynServoState) = (part(config)?, part(state)?);
        Ok(Self { inner: DynServo::from_parts(&config, &state).py()? })
    }

    /// `(config_json, state_json)`: everything `Servo.from_parts` needs to continue exactly as this servo.
    fn to_parts(&self) -> PyResult<(String, String)> {
        to_parts(&self.inner.config(), &self.inner.state())
    }

    /// One iteration from `s` (k,), `s*` (k,), `L_s` (k, 6) and `L_{s*}` (k, 6; needed for
    /// `interaction="desired"` or `"mean"`, defaults to `L_s`). `angles`: indices (or a mask) of the angular
    /// components, whose error is wrapped to (−π, π]. The law: `v = −λ e1`; with `de_dt` (6,) the
    /// feed-forward law `v = −λ e1 − (C L̂)⁺ ∂ê/∂t` [6.64]; with `t` (the time since the task started)
    /// ViSP's continuous sequencing `v = −λ e1 + λ e1(0) exp(−μ t)`, and with `e_dot_0` (6,) too
    /// `v = −λ e1 + (ė(0) + λ e1(0)) exp(−μ t)`. Returns `v = (v, ω)` (6,).
    #[pyo3(signature = (s, s_star, L, L_star = None, angles = None, *, de_dt = None, t = None, e_dot_0 = None))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        s: In1<'py>,
        s_star: In1<'py>,
        L: In2<'py>,
        L_star: Option<In2<'py>>,
        angles: Option<&Bound<'py, PyAny>>,
        de_dt: Option<In1<'py>>,
        t: Option<f64>,
        e_dot_0: Option<In1<'py>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mode = step_mode(de_dt, t, e_dot_0)?;
        let s = vec_any(&s, "s")?;
        let s_star = vec_any(&s_star, "s_star")?;
        let k = s.len();
        let l = l_rows(&L, k, "L")?;
        let l_star = L_star.map(|ls| l_rows(&ls, k, "L_star")).transpose()?;
        let angles = angle_flags(angles, k, "angles")?;
        let rows = Rows { s: &s, s_star: &s_star, l: &l, l_star: l_star.as_deref(), angles: Some(&angles) };
        Ok(out1(py, &self.step_rows(&rows, mode)?))
    }

    /// One IBVS iteration on image points: `current` and `desired` are (n, 3) arrays of `(x, y, Z)`
    /// (normalized coordinates and depth). `de_dt`, `t`, `e_dot_0` as in `step`. Returns `v` (6,).
    #[pyo3(signature = (current, desired, *, de_dt = None, t = None, e_dot_0 = None))]
    fn step_points<'py>(
        &mut self,
        py: Python<'py>,
        current: In2<'py>,
        desired: In2<'py>,
        de_dt: Option<In1<'py>>,
        t: Option<f64>,
        e_dot_0: Option<In1<'py>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mode = step_mode(de_dt, t, e_dot_0)?;
        let c = rows::<3>(&current, "current")?;
        let d = rows::<3>(&desired, "desired")?;
        self.inner.reserve(2 * c.len()).py()?;
        Ok(out1(py, &self.inner.step_points(&c, &d, mode).py()?))
    }

    /// The diagnostics of the last step.
    #[getter]
    fn diagnostics(&self) -> PyDiagnostics {
        PyDiagnostics::from(&self.inner.diagnostics())
    }

    /// `e1 = (C L̂)⁺ C (s − s*)` of the last step (`v = −λ e1`).
    #[getter]
    fn e1<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, &self.inner.e1())
    }

    /// The task function `e = C (s − s*)` of the last step [6.59].
    #[getter]
    fn task_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, &self.inner.task_error())
    }

    /// The eigenvalues of `C L_s (C L̂)⁻¹` for the true interaction matrix `L_true` (k, 6) at the last step's
    /// features [6.66], [6.81]: the law is locally stable when all have a positive real part. Returns
    /// `(eigenvalues (6,) complex, min_real)`.
    #[allow(non_snake_case)]
    fn positivity<'py>(&self, py: Python<'py>, L_true: In2<'py>) -> PyResult<(Bound<'py, PyArray1<Complex64>>, f64)> {
        let p = self.inner.positivity(&rows::<6>(&L_true, "L_true")?).py()?;
        let ev: Vec<Complex64> = p.eigenvalues.iter().map(|&(re, im)| Complex64::new(re, im)).collect();
        Ok((PyArray1::from_vec(py, ev), p.min_real))
    }

    /// Sets `L̂` of `interaction="user"`, shape (k, 6).
    #[allow(non_snake_case)]
    fn set_interaction(&mut self, L: In2<'_>) -> PyResult<()> {
        let l = rows::<6>(&L, "L")?;
        self.inner.reserve(l.len()).py()?;
        self.inner.set_user_interaction(&l).py()
    }

    /// Sets the combination matrix `C` (6, k) of `inversion="user"`: `v = −λ (C L̂)⁺ C (s − s*)` [6.64].
    #[allow(non_snake_case)]
    fn set_combination(&mut self, C: In2<'_>) -> PyResult<()> {
        let view = C.view("C")?;
        let (r, k) = view.dim();
        if r != 6 {
            return Err(shape_error(format!("C: expected shape (6, k), got ({r}, {k})")));
        }
        let ct: Vec<[f64; 6]> = (0..k).map(|j| core::array::from_fn(|i| view[(i, j)])).collect();
        self.inner.reserve(k).py()?;
        self.inner.set_combination(&ct).py()
    }

    /// Forces `L_{s*}` to be recomputed at the next step (after the desired features changed).
    fn refresh_desired(&mut self) {
        self.inner.refresh_desired();
    }

    /// Forgets the iteration count, `e1(0)` of sequencing and the desired matrix computed at the first step.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// Forgets `e1(0)`: the next sequenced step (`t=…`) starts a new task.
    fn reset_sequencing(&mut self) {
        self.inner.reset_sequencing();
    }

    /// The gain.
    #[getter]
    fn gain(&self) -> PyResult<PyGain> {
        Ok(PyGain { inner: Gain::from_config(&self.inner.config().gain).py()? })
    }

    /// Changes the gain (next step).
    #[setter]
    fn set_gain(&mut self, gain: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner.set_gain(PyGain::from_arg(gain)?.inner);
        Ok(())
    }

    /// `"current"`, `"desired"`, `"mean"` or `"user"`.
    #[getter]
    fn interaction(&self) -> &'static str {
        self.inner.config().source.name()
    }

    /// `"pinv"`, `"dls"`, `"transpose"` or `"user"`.
    #[getter]
    fn inversion(&self) -> &'static str {
        self.inner.config().inversion.name()
    }

    /// The damping of `"dls"` (None otherwise).
    #[getter]
    fn damping(&self) -> Option<f64> {
        self.inner.config().inversion.damping()
    }

    /// `μ` of continuous sequencing.
    #[getter]
    fn mu(&self) -> f64 {
        self.inner.config().mu
    }

    /// The stack capacity in rows (8, 16, 32 or 64).
    #[getter]
    fn capacity(&self) -> usize {
        self.inner.capacity()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.borrow().to_parts()?)
    }

    fn __repr__(&self) -> PyResult<String> {
        let c = self.inner.config();
        let d = c.inversion.damping().map(|d| format!(", damping={d}")).unwrap_or_default();
        Ok(format!(
            "Servo(gain={}, interaction={:?}, inversion={:?}{d})",
            self.gain()?.__repr__(),
            c.source.name(),
            c.inversion.name()
        ))
    }
}
