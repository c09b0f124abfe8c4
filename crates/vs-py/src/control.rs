//! The control side: `Gain`, `Servo` (the core's `law::Servo` over a `Stack` of up to 64 rows) and its
//! `Diagnostics`.

use crate::conv::{In1, In2, out1, vec_any};
use crate::errors::{IntoPyResult, to_py};
use crate::features::{angle_flags, l_rows};
use nalgebra::SMatrix;
use numpy::{Complex64, PyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use vs_core::diagnostics::{Diagnostics, DiagnosticsLevel};
use vs_core::features::point::Point;
use vs_core::features::{Feature, Select};
use vs_core::gain::{Gain, GainInput};
use vs_core::law::{InteractionSource, Inversion, Servo};
use vs_core::math::{Interaction, Vec6};
use vs_core::solve::{Method, Solver};
use vs_core::stack::Stack;

// ---------------------------------------------------------------------------------------------------------
// Gain

/// A gain `λ`: constant, or adaptive `λ(x) = (λ0 − λ∞) exp(−λ'0 x / (λ0 − λ∞)) + λ∞` (ViSP's vpAdaptiveGain).
#[pyclass(module = "visual_servoing", name = "Gain", frozen)]
#[derive(Debug, Clone, Copy)]
pub struct PyGain {
    pub inner: Gain,
    lambda_zero: f64,
    lambda_infinity: Option<f64>,
    slope_zero: Option<f64>,
}

fn gain_input(input: &str) -> PyResult<GainInput> {
    match input {
        "velocity" => Ok(GainInput::VelocityInfNorm),
        "error" => Ok(GainInput::ErrorNorm),
        other => Err(to_py(format!("gain input must be \"velocity\" (‖L⁺e‖∞) or \"error\" (‖e‖), got {other:?}"))),
    }
}

fn gain_input_name(input: GainInput) -> &'static str {
    match input {
        GainInput::VelocityInfNorm => "velocity",
        GainInput::ErrorNorm => "error",
    }
}

impl PyGain {
    pub(crate) fn build(l0: f64, linf: Option<f64>, slope: Option<f64>, input: &str) -> PyResult<Self> {
        let input = gain_input(input)?;
        let inner = match (linf, slope) {
            (None, None) => Gain::constant(l0).py()?,
            (Some(li), Some(sl)) => Gain::adaptive(l0, li, sl).py()?,
            _ => return Err(to_py("an adaptive gain needs lambda_infinity and slope_zero")),
        };
        Ok(Self { inner: inner.with_input(input), lambda_zero: l0, lambda_infinity: linf, slope_zero: slope })
    }

    /// A gain from a `Gain`, a number (constant) or a `(λ0, λ∞, λ'0)` tuple (adaptive).
    pub fn from_arg(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(g) = obj.cast::<PyGain>() {
            return Ok(*g.get());
        }
        if let Ok(l) = obj.extract::<f64>() {
            return Self::build(l, None, None, "velocity");
        }
        if let Ok((a, b, c)) = obj.extract::<(f64, f64, f64)>() {
            return Self::build(a, Some(b), Some(c), "velocity");
        }
        Err(to_py(
            "gain must be a number, a visual_servoing.Gain or a (lambda_zero, lambda_infinity, slope_zero) tuple",
        ))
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
    fn visp_default() -> PyResult<Self> {
        use vs_core::gain::{VISP_LAMBDA_INFINITY, VISP_LAMBDA_SLOPE, VISP_LAMBDA_ZERO};
        Self::build(VISP_LAMBDA_ZERO, Some(VISP_LAMBDA_INFINITY), Some(VISP_LAMBDA_SLOPE), "velocity")
    }

    /// `λ(x)`.
    fn __call__(&self, x: f64) -> f64 {
        self.inner.value(x)
    }

    /// `λ(x)`.
    fn value(&self, x: f64) -> f64 {
        self.inner.value(x)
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
        gain_input_name(self.inner.input())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let g = slf.get();
        let args = (g.lambda_zero, g.lambda_infinity, g.slope_zero, g.input()).into_pyobject(slf.py())?;
        Ok((slf.get_type().into_any(), args))
    }

    fn __repr__(&self) -> String {
        match (self.lambda_infinity, self.slope_zero) {
            (Some(li), Some(sl)) => format!("Gain({}, {li}, {sl}, input={:?})", self.lambda_zero, self.input()),
            _ => format!("Gain({})", self.lambda_zero),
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

pub fn method_name(m: Method) -> &'static str {
    match m {
        Method::NormalEquations => "normal_equations",
        Method::Svd => "svd",
        Method::Product => "product",
    }
}

impl From<&Diagnostics> for PyDiagnostics {
    fn from(d: &Diagnostics) -> Self {
        Self {
            iteration: d.iteration,
            rows: d.rows,
            error_norm: d.error_norm,
            task_error_norm: d.task_error_norm,
            gain: d.gain,
            method: method_name(d.method),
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

/// Rows of `s` and `L_s` given from Python, seen by the stack as one feature.
struct Rows<'a> {
    s: &'a [f64],
    l: &'a [[f64; 6]],
    angles: &'a [bool],
}

impl Feature for Rows<'_> {
    fn name(&self) -> &'static str {
        "rows"
    }
    fn dim(&self) -> usize {
        self.s.len()
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        s[..self.s.len()].copy_from_slice(self.s);
        l[..self.l.len()].copy_from_slice(self.l);
    }
    fn is_angle(&self, i: usize) -> bool {
        self.angles.get(i).copied().unwrap_or(false)
    }
}

/// Largest number of feature rows a `Servo` takes.
const MAX_ROWS: usize = 64;

/// The configuration a `Servo` is rebuilt from.
#[derive(Debug, Clone)]
struct Config {
    gain: PyGain,
    source: InteractionSource,
    inversion: Inversion,
    tolerance: f64,
    level: DiagnosticsLevel,
    mu: f64,
    kernel_threshold: f64,
    user_l: Option<Vec<[f64; 6]>>,
    user_c: Option<Vec<[f64; 6]>>,
}

fn make<const K: usize>(c: &Config) -> PyResult<Servo<K>> {
    let solver = Solver::new().with_tolerance(c.tolerance).py()?;
    let mut s = Servo::<K>::new(c.gain.inner, c.source)
        .with_solver(solver)
        .py()?
        .with_inversion(c.inversion)
        .py()?
        .with_mu(c.mu)
        .py()?
        .with_diagnostics(c.level)
        .with_kernel_threshold(c.kernel_threshold)
        .py()?;
    if let Some(l) = &c.user_l {
        let m = Interaction::<K>::from_fn(|i, j| l.get(i).map_or(0.0, |r| r[j]));
        s.set_user_interaction(&m, l.len()).py()?;
    }
    if let Some(ct) = &c.user_c {
        // Stored as Cᵀ rows (k × 6).
        let m = SMatrix::<f64, 6, K>::from_fn(|i, j| ct.get(j).map_or(0.0, |r| r[i]));
        s.set_combination(&m, ct.len()).py()?;
    }
    Ok(s)
}

/// A core servo and its stack, sized for the rows.
enum Engine {
    K8(Box<(Servo<8>, Stack<8>)>),
    K16(Box<(Servo<16>, Stack<16>)>),
    K32(Box<(Servo<32>, Stack<32>)>),
    K64(Box<(Servo<64>, Stack<64>)>),
}

impl Engine {
    fn capacity(&self) -> usize {
        match self {
            Engine::K8(_) => 8,
            Engine::K16(_) => 16,
            Engine::K32(_) => 32,
            Engine::K64(_) => 64,
        }
    }

    fn new(rows: usize, c: &Config) -> PyResult<Self> {
        Ok(match rows {
            0..=8 => Engine::K8(Box::new((make(c)?, Stack::new()))),
            9..=16 => Engine::K16(Box::new((make(c)?, Stack::new()))),
            17..=32 => Engine::K32(Box::new((make(c)?, Stack::new()))),
            33..=MAX_ROWS => Engine::K64(Box::new((make(c)?, Stack::new()))),
            n => return Err(to_py(format!("a Servo takes at most {MAX_ROWS} feature rows, got {n}"))),
        })
    }
}

/// Runs `$body` with `$servo: &mut Servo<K>` and `$stack: &mut Stack<K>` of the engine.
macro_rules! with_engine {
    ($engine:expr, |$servo:ident, $stack:ident| $body:expr) => {
        match $engine {
            Engine::K8(b) => {
                let (ref mut $servo, ref mut $stack) = **b;
                $body
            }
            Engine::K16(b) => {
                let (ref mut $servo, ref mut $stack) = **b;
                $body
            }
            Engine::K32(b) => {
                let (ref mut $servo, ref mut $stack) = **b;
                $body
            }
            Engine::K64(b) => {
                let (ref mut $servo, ref mut $stack) = **b;
                $body
            }
        }
    };
}

/// Fills a stack with rows, in chunks the stack takes.
fn fill<const K: usize>(
    stack: &mut Stack<K>,
    s: &[f64],
    s_star: &[f64],
    l: &[[f64; 6]],
    l_star: &[[f64; 6]],
    angles: &[bool],
) -> vs_core::Result<()> {
    stack.clear();
    let chunk = vs_core::features::MAX_FEATURE_DIM;
    let mut start = 0;
    while start < s.len() {
        let end = (start + chunk).min(s.len());
        let cur = Rows { s: &s[start..end], l: &l[start..end], angles: &angles[start..end] };
        let des = Rows { s: &s_star[start..end], l: &l_star[start..end], angles: &angles[start..end] };
        stack.push(&cur, &des, Select::ALL)?;
        start = end;
    }
    Ok(())
}

/// Fills a stack with image points `(x, y, Z)`.
fn fill_points<const K: usize>(
    stack: &mut Stack<K>,
    current: &[[f64; 3]],
    desired: &[[f64; 3]],
) -> vs_core::Result<()> {
    stack.clear();
    for (c, d) in current.iter().zip(desired) {
        stack.push(&Point::new(c[0], c[1], c[2])?, &Point::new(d[0], d[1], d[2])?, Select::ALL)?;
    }
    Ok(())
}

fn source_name(s: InteractionSource) -> &'static str {
    match s {
        InteractionSource::Current => "current",
        InteractionSource::Desired => "desired",
        InteractionSource::Mean => "mean",
        InteractionSource::UserDefined => "user",
    }
}

/// Parses an interaction-matrix choice.
pub fn parse_source(name: &str) -> PyResult<InteractionSource> {
    match name {
        "current" => Ok(InteractionSource::Current),
        "desired" => Ok(InteractionSource::Desired),
        "mean" => Ok(InteractionSource::Mean),
        "user" => Ok(InteractionSource::UserDefined),
        other => {
            Err(to_py(format!("interaction must be \"current\", \"desired\", \"mean\" or \"user\", got {other:?}")))
        }
    }
}

fn parse_inversion(name: &str, damping: Option<f64>) -> PyResult<Inversion> {
    match (name, damping) {
        ("pinv" | "pseudo_inverse", None) => Ok(Inversion::PseudoInverse),
        ("dls" | "damped_least_squares", Some(d)) => Ok(Inversion::DampedLeastSquares { damping: d }),
        ("dls" | "damped_least_squares", None) => Err(to_py("inversion \"dls\" needs damping=μ > 0")),
        ("transpose", None) => Ok(Inversion::Transpose),
        ("user", None) => Ok(Inversion::UserDefined),
        ("pinv" | "pseudo_inverse" | "transpose" | "user", Some(_)) => {
            Err(to_py(format!("damping only applies to inversion=\"dls\", not {name:?}")))
        }
        (other, _) => {
            Err(to_py(format!("inversion must be \"pinv\", \"dls\", \"transpose\" or \"user\", got {other:?}")))
        }
    }
}

fn inversion_name(i: Inversion) -> (&'static str, Option<f64>) {
    match i {
        Inversion::PseudoInverse => ("pinv", None),
        Inversion::DampedLeastSquares { damping } => ("dls", Some(damping)),
        Inversion::Transpose => ("transpose", None),
        Inversion::UserDefined => ("user", None),
    }
}

/// A visual servo: `v = −λ (C L̂)⁺ C (s − s*)`, configured once, stepped with feature rows.
///
/// `interaction` chooses `L̂`: `"current"` (`L_s`), `"desired"` (`L_{s*}`, computed once at the first step),
/// `"mean"` (`½(L_s + L_{s*})`) or `"user"` (`set_interaction`). `inversion` chooses `C`: `"pinv"` (ViSP's
/// pseudo-inverse), `"dls"` (damped least squares with `damping`), `"transpose"`, or `"user"`
/// (`set_combination`).
#[pyclass(module = "visual_servoing", name = "Servo")]
pub struct PyServo {
    cfg: Config,
    engine: Option<Engine>,
}

impl PyServo {
    fn engine(&mut self, rows: usize) -> PyResult<&mut Engine> {
        let rebuild = match &self.engine {
            None => true,
            Some(e) => e.capacity() < rows,
        };
        if rebuild {
            self.engine = Some(Engine::new(rows, &self.cfg)?);
        }
        self.engine.as_mut().ok_or_else(|| to_py("internal: no engine"))
    }

    /// One step over rows already read.
    pub fn step_rows(
        &mut self,
        s: &[f64],
        s_star: &[f64],
        l: &[[f64; 6]],
        l_star: &[[f64; 6]],
        angles: &[bool],
    ) -> PyResult<Vec6> {
        if s.is_empty() {
            return Err(to_py(vs_core::Error::EmptyStack));
        }
        let engine = self.engine(s.len())?;
        with_engine!(engine, |servo, stack| {
            fill(stack, s, s_star, l, l_star, angles).py()?;
            servo.step(stack).py()
        })
    }
}

#[pymethods]
impl PyServo {
    #[new]
    #[pyo3(signature = (
        gain = None, interaction = "current", inversion = "pinv", damping = None, *,
        rank_tolerance = 1e-6, diagnostics = "basic", mu = 4.0, kernel_threshold = 0.01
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
        let gain = match gain {
            Some(g) if !g.is_none() => PyGain::from_arg(g)?,
            _ => PyGain::build(0.5, None, None, "velocity")?,
        };
        let level = match diagnostics {
            "basic" => DiagnosticsLevel::Basic,
            "full" => DiagnosticsLevel::Full,
            other => return Err(to_py(format!("diagnostics must be \"basic\" or \"full\", got {other:?}"))),
        };
        let cfg = Config {
            gain,
            source: parse_source(interaction)?,
            inversion: parse_inversion(inversion, damping)?,
            tolerance: rank_tolerance,
            level,
            mu,
            kernel_threshold,
            user_l: None,
            user_c: None,
        };
        // Validates every setting now rather than at the first step.
        let engine = Some(Engine::new(1, &cfg)?);
        Ok(Self { cfg, engine })
    }

    /// One iteration `v = −λ e1` from `s` (k,), `s*` (k,), `L_s` (k, 6) and `L_{s*}` (k, 6; needed for
    /// `interaction="desired"` or `"mean"`, defaults to `L_s`). `angles`: indices (or a mask) of the angular
    /// components, whose error is wrapped to (−π, π]. Returns `v = (v, ω)` (6,).
    #[pyo3(signature = (s, s_star, L, L_star = None, angles = None))]
    #[allow(non_snake_case)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        s: In1<'py>,
        s_star: In1<'py>,
        L: In2<'py>,
        L_star: Option<In2<'py>>,
        angles: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = vec_any(&s);
        let s_star = vec_any(&s_star);
        let k = s.len();
        if s_star.len() != k {
            return Err(to_py(format!("s_star: expected shape ({k},) like s, got ({},)", s_star.len())));
        }
        let l = l_rows(&L, k, "L")?;
        let l_star = match L_star {
            Some(ls) => l_rows(&ls, k, "L_star")?,
            None if matches!(self.cfg.source, InteractionSource::Desired | InteractionSource::Mean) => {
                return Err(to_py(format!(
                    "interaction=\"{}\" needs L_star, the interaction matrix at the desired features",
                    source_name(self.cfg.source)
                )));
            }
            None => l.clone(),
        };
        let angles = angle_flags(angles, k, "angles")?;
        let v = self.step_rows(&s, &s_star, &l, &l_star, &angles)?;
        Ok(out1(py, &v))
    }

    /// One IBVS iteration on image points: `current` and `desired` are (n, 3) arrays of `(x, y, Z)`
    /// (normalized coordinates and depth). Returns `v` (6,).
    fn step_points<'py>(
        &mut self,
        py: Python<'py>,
        current: In2<'py>,
        desired: In2<'py>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (c, d) = (current.as_array(), desired.as_array());
        let (n, cols) = c.dim();
        if cols != 3 {
            return Err(to_py(format!("current: expected shape (n, 3) of (x, y, Z), got ({n}, {cols})")));
        }
        if d.dim() != (n, 3) {
            let (r, cc) = d.dim();
            return Err(to_py(format!("desired: expected shape ({n}, 3) like current, got ({r}, {cc})")));
        }
        if n == 0 {
            return Err(to_py(vs_core::Error::EmptyStack));
        }
        if 2 * n > MAX_ROWS {
            return Err(to_py(format!("a Servo takes at most {} points, got {n}", MAX_ROWS / 2)));
        }
        // Small stack buffers: no allocation for up to 32 points.
        let mut cb = [[0.0; 3]; MAX_ROWS / 2];
        let mut db = [[0.0; 3]; MAX_ROWS / 2];
        for i in 0..n {
            for j in 0..3 {
                cb[i][j] = c[(i, j)];
                db[i][j] = d[(i, j)];
            }
        }
        let engine = self.engine(2 * n)?;
        let v = with_engine!(engine, |servo, stack| {
            fill_points(stack, &cb[..n], &db[..n]).py()?;
            servo.step(stack).py()?
        });
        Ok(out1(py, &v))
    }

    /// The diagnostics of the last step.
    #[getter]
    fn diagnostics(&mut self) -> PyResult<PyDiagnostics> {
        let engine = self.engine(0)?;
        Ok(with_engine!(engine, |servo, _stack| PyDiagnostics::from(servo.diagnostics())))
    }

    /// `e1 = (C L̂)⁺ C (s − s*)` of the last step (`v = −λ e1`).
    #[getter]
    fn e1<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let engine = self.engine(0)?;
        let e1 = with_engine!(engine, |servo, _stack| *servo.e1());
        Ok(out1(py, &e1))
    }

    /// The task function `e = C (s − s*)` of the last step [6.59].
    #[getter]
    fn task_error<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let engine = self.engine(0)?;
        let e = with_engine!(engine, |servo, _stack| *servo.task_error());
        Ok(out1(py, &e))
    }

    /// The eigenvalues of `C L_s (C L̂)⁻¹` for the true interaction matrix `L_true` (k, 6) at the last step's
    /// features [6.66], [6.81]: the law is locally stable when all have a positive real part. Returns
    /// `(eigenvalues (6,) complex, min_real)`.
    #[allow(non_snake_case)]
    fn positivity<'py>(
        &mut self,
        py: Python<'py>,
        L_true: In2<'py>,
    ) -> PyResult<(Bound<'py, PyArray1<Complex64>>, f64)> {
        let engine = self.engine(0)?;
        let p = with_engine!(engine, |servo, stack| {
            let k = stack.len();
            if k == 0 {
                return Err(to_py("positivity needs a step first"));
            }
            let rows = l_rows(&L_true, k, "L_true")?;
            let m = Interaction::from_fn(|i, j| rows.get(i).map_or(0.0, |r| r[j]));
            servo.positivity(stack, &m).py()?
        });
        let ev: Vec<Complex64> = p.eigenvalues.iter().map(|&(re, im)| Complex64::new(re, im)).collect();
        Ok((PyArray1::from_vec(py, ev), p.min_real))
    }

    /// Sets `L̂` of `interaction="user"`, shape (k, 6).
    #[allow(non_snake_case)]
    fn set_interaction(&mut self, L: In2<'_>) -> PyResult<()> {
        let k = L.as_array().dim().0;
        let rows = l_rows(&L, k, "L")?;
        let mut cfg = self.cfg.clone();
        cfg.user_l = Some(rows);
        self.engine = Some(Engine::new(k, &cfg)?);
        self.cfg = cfg;
        Ok(())
    }

    /// Sets the combination matrix `C` (6, k) of `inversion="user"`: `v = −λ (C L̂)⁺ C (s − s*)` [6.64].
    #[allow(non_snake_case)]
    fn set_combination(&mut self, C: In2<'_>) -> PyResult<()> {
        let view = C.as_array();
        let (r, k) = view.dim();
        if r != 6 {
            return Err(to_py(format!("C: expected shape (6, k), got ({r}, {k})")));
        }
        let ct: Vec<[f64; 6]> = (0..k).map(|j| core::array::from_fn(|i| view[(i, j)])).collect();
        let mut cfg = self.cfg.clone();
        cfg.user_c = Some(ct);
        self.engine = Some(Engine::new(k, &cfg)?);
        self.cfg = cfg;
        Ok(())
    }

    /// Forces `L_{s*}` to be recomputed at the next step (after the desired features changed).
    fn refresh_desired(&mut self) -> PyResult<()> {
        let engine = self.engine(0)?;
        with_engine!(engine, |servo, _stack| servo.refresh_desired());
        Ok(())
    }

    /// Forgets the iteration count and the desired matrix computed at the first step.
    fn reset(&mut self) -> PyResult<()> {
        let engine = self.engine(0)?;
        with_engine!(engine, |servo, _stack| servo.reset());
        Ok(())
    }

    /// The gain.
    #[getter]
    fn gain(&self) -> PyGain {
        self.cfg.gain
    }

    /// Changes the gain (next step).
    #[setter]
    fn set_gain(&mut self, gain: &Bound<'_, PyAny>) -> PyResult<()> {
        let g = PyGain::from_arg(gain)?;
        self.cfg.gain = g;
        if let Some(engine) = self.engine.as_mut() {
            with_engine!(engine, |servo, _stack| servo.set_gain(g.inner));
        }
        Ok(())
    }

    /// `"current"`, `"desired"`, `"mean"` or `"user"`.
    #[getter]
    fn interaction(&self) -> &'static str {
        source_name(self.cfg.source)
    }

    /// `"pinv"`, `"dls"`, `"transpose"` or `"user"`.
    #[getter]
    fn inversion(&self) -> &'static str {
        inversion_name(self.cfg.inversion).0
    }

    /// The damping of `"dls"` (None otherwise).
    #[getter]
    fn damping(&self) -> Option<f64> {
        inversion_name(self.cfg.inversion).1
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.borrow();
        let c = &me.cfg;
        let (inv, damping) = inversion_name(c.inversion);
        let args = (Py::new(py, c.gain)?, source_name(c.source), inv, damping).into_pyobject(py)?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("rank_tolerance", c.tolerance)?;
        kwargs.set_item("diagnostics", if c.level == DiagnosticsLevel::Full { "full" } else { "basic" })?;
        kwargs.set_item("mu", c.mu)?;
        kwargs.set_item("kernel_threshold", c.kernel_threshold)?;
        let state = (c.user_l.clone(), c.user_c.clone(), kwargs).into_pyobject(py)?;
        (slf.get_type(), args, state).into_pyobject(py)
    }

    fn __repr__(&self) -> String {
        let (inv, damping) = inversion_name(self.cfg.inversion);
        let d = damping.map(|d| format!(", damping={d}")).unwrap_or_default();
        format!("Servo(gain={}, interaction={:?}, inversion={inv:?}{d})", self.cfg.gain.__repr__(), self.interaction())
    }

    /// Restores the user matrices and options after unpickling.
    #[allow(clippy::type_complexity)]
    fn __setstate__(
        &mut self,
        state: (Option<Vec<[f64; 6]>>, Option<Vec<[f64; 6]>>, Bound<'_, PyDict>),
    ) -> PyResult<()> {
        let (user_l, user_c, options) = state;
        let mut cfg = self.cfg.clone();
        if let Some(v) = options.get_item("rank_tolerance")? {
            cfg.tolerance = v.extract()?;
        }
        if let Some(v) = options.get_item("diagnostics")? {
            cfg.level = if v.extract::<String>()? == "full" { DiagnosticsLevel::Full } else { DiagnosticsLevel::Basic };
        }
        if let Some(v) = options.get_item("mu")? {
            cfg.mu = v.extract()?;
        }
        if let Some(v) = options.get_item("kernel_threshold")? {
            cfg.kernel_threshold = v.extract()?;
        }
        cfg.user_l = user_l;
        cfg.user_c = user_c;
        let rows = cfg.user_l.as_ref().map(Vec::len).max(cfg.user_c.as_ref().map(Vec::len)).unwrap_or(1);
        self.engine = Some(Engine::new(rows, &cfg)?);
        self.cfg = cfg;
        Ok(())
    }
}
