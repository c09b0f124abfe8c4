//! Target tracking (`vs_sim::dynamic::tracking` over `vs_core::tracking`): `Integrator`, `RateEstimator`,
//! `KalmanFilter` and `Tracker`, the term `∂ê/∂t` of `v = −λ e − ∂ê/∂t` when the target moves, for errors
//! of any size `dim ≤ 16` (default 6: the task function of a camera twist). Numpy conversion and error
//! mapping only; pickles carry the (configuration, state) parts as JSON (see `parts`). The signatures'
//! `dim=6` is `DEFAULT_DIM`, spelled out for `help()` (tests/python/test_state_pickle.py checks the two agree).

use crate::conv::{In1, In2, out_flat, vec_any};
use crate::errors::IntoPyResult;
use crate::parts::{part, reduce, to_parts};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use vs_core::tracking::{DEFAULT_INITIAL_VARIANCE, DEFAULT_MEASUREMENT_NOISE, DEFAULT_PROCESS_NOISE, KalmanConfig};
use vs_sim::dynamic::tracking::{
    DEFAULT_DIM, DynIntegrator, DynKalmanConfig, DynKalmanFilter, DynRateEstimator, DynTracker, KalmanModel, RowMajor,
};

fn out<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A 2-D array's entries in row-major order and its shape.
pub(crate) fn row_major(a: &In2<'_>, name: &str) -> PyResult<(Vec<f64>, usize, usize)> {
    let view = a.view(name)?;
    let (rows, cols) = view.dim();
    Ok((view.iter().copied().collect(), rows, cols))
}

/// Runs one rate update of `$x` (a `DynRateEstimator` or `DynTracker`) with the Python arguments.
macro_rules! rate_update {
    ($x:expr, $py:expr, $e:expr, $v:expr, $dt:expr, $j:expr) => {{
        let (e, v) = (vec_any(&$e, stringify!($e))?, vec_any(&$v, stringify!($v))?);
        let j = $j.as_ref().map(|j| row_major(j, stringify!($j))).transpose()?;
        let j = j.as_ref().map(|(data, rows, cols)| RowMajor { data, rows: *rows, cols: *cols });
        Ok(out($py, $x.update(&e, j, &v, $dt).py()?))
    }};
}

// ---------------------------------------------------------------------------------------------------------
// Integrator

/// The integrator `I_{k+1} = I_k + μ e_k` [6.101] of an error of size `dim`, used in place of `∂ê/∂t`: with
/// a target moving at constant velocity it cancels the steady-state error of the plain law. `mu ≥ 0` per
/// iteration; `I_0 = 0`.
#[pyclass(module = "visual_servoing", name = "Integrator")]
pub struct PyIntegrator {
    inner: DynIntegrator,
}

#[pymethods]
impl PyIntegrator {
    #[new]
    #[pyo3(signature = (mu, dim = DEFAULT_DIM), text_signature = "(mu, dim=6)")]
    fn new(mu: f64, dim: usize) -> PyResult<Self> {
        Ok(Self { inner: DynIntegrator::new(dim, mu).py()? })
    }

    /// `I_{k+1} = I_k + μ e_k` with the error `e` (dim,) of iteration `k`; returns `I_{k+1}` (dim,).
    fn update<'py>(&mut self, py: Python<'py>, e: In1<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(out(py, self.inner.update(&vec_any(&e, "e")?).py()?))
    }

    /// `I_k` (dim,), the term to use in place of `∂ê/∂t`.
    #[getter]
    fn value<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out(py, self.inner.value())
    }
    /// The gain `μ`.
    #[getter]
    fn mu(&self) -> f64 {
        self.inner.config().mu
    }
    /// The size of the error.
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    /// `I = 0`.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// `(config_json, state_json)`: what `from_parts` needs to continue exactly as this object.
    fn to_parts(&self) -> PyResult<(String, String)> {
        to_parts(&self.inner.config(), &self.inner.state())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.borrow().to_parts()?)
    }

    /// Rebuilds an integrator from `to_parts()` (checked).
    #[staticmethod]
    fn from_parts(config: &str, state: &str) -> PyResult<Self> {
        Ok(Self { inner: DynIntegrator::from_parts(part(config, "config")?, part(state, "state")?).py()? })
    }

    fn __repr__(&self) -> String {
        format!("Integrator(mu={}, dim={}, value={:?})", self.inner.config().mu, self.inner.dim(), self.inner.value())
    }
}

// ---------------------------------------------------------------------------------------------------------
// RateEstimator

/// The estimate `∂ê/∂t_k = (e_k − e_{k−1})/Δt − Ĵ v_{k−1}` [6.102] of the part of `ė` the target's motion
/// produces, for an error of size `dim`, and its integral, the pseudo-position `p_k` (`p_0 = e_0`).
#[pyclass(module = "visual_servoing", name = "RateEstimator")]
pub struct PyRateEstimator {
    inner: DynRateEstimator,
}

#[pymethods]
impl PyRateEstimator {
    #[new]
    #[pyo3(signature = (dim = DEFAULT_DIM), text_signature = "(dim=6)")]
    fn new(dim: usize) -> PyResult<Self> {
        Ok(Self { inner: DynRateEstimator::new(dim).py()? })
    }

    /// [6.102] from the error `e` (dim,), the velocity `v_previous` (c,) measured between the previous
    /// measurement and this one, `dt` apart, and the Jacobian `J` (dim, c) of `e` (default: the identity, for
    /// the task function of the pseudo-inverse law; then c = dim). Returns `∂ê/∂t` (dim,), zero at the first
    /// call.
    #[pyo3(signature = (e, v_previous, dt, J = None))]
    #[allow(non_snake_case)]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        e: In1<'py>,
        v_previous: In1<'py>,
        dt: f64,
        J: Option<In2<'py>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        rate_update!(self.inner, py, e, v_previous, dt, J)
    }

    /// The last estimate of `∂e/∂t` (dim,).
    #[getter]
    fn rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out(py, self.inner.rate())
    }
    /// `p_k = e_0 + Σ Δt ∂ê/∂t` (dim,): the error the target's motion alone would have produced.
    #[getter]
    fn pseudo_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out(py, self.inner.pseudo_position())
    }
    /// The size of the error.
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    /// Forgets the past measurements.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// `(config_json, state_json)`: what `from_parts` needs to continue exactly as this object.
    fn to_parts(&self) -> PyResult<(String, String)> {
        to_parts(&self.inner.config(), &self.inner.state())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.borrow().to_parts()?)
    }

    /// Rebuilds an estimator from `to_parts()` (checked).
    #[staticmethod]
    fn from_parts(config: &str, state: &str) -> PyResult<Self> {
        Ok(Self { inner: DynRateEstimator::from_parts(part(config, "config")?, part(state, "state")?).py()? })
    }

    fn __repr__(&self) -> String {
        format!("RateEstimator(dim={}, rate={:?})", self.inner.dim(), self.inner.rate())
    }
}

// ---------------------------------------------------------------------------------------------------------
// KalmanFilter and Tracker

/// The configuration of a filter from the Python arguments.
fn kalman_config(model: &str, q: f64, r: f64, initial_variance: f64) -> PyResult<DynKalmanConfig> {
    let model: KalmanModel = model.parse().py()?;
    Ok(DynKalmanConfig { model, filter: KalmanConfig { process_noise: q, measurement_noise: r, initial_variance } })
}

/// A Kalman filter of the `dim` components of an error, each independently with the state `(p, ṗ)`
/// (`model="velocity"`, constant velocity) or `(p, ṗ, p̈)` (`"acceleration"`), driven by a white noise of
/// spectral density `process_noise ≥ 0` on its highest derivative and measured as `z = p + noise` of variance
/// `measurement_noise > 0`; the derivatives start at 0 with variance `initial_variance > 0`. Fed with the
/// pseudo-position of a `RateEstimator`, `rate` is the smoothed estimate of `∂e/∂t` (`Tracker` does both).
#[pyclass(module = "visual_servoing", name = "KalmanFilter")]
pub struct PyKalmanFilter {
    inner: DynKalmanFilter,
}

#[pymethods]
impl PyKalmanFilter {
    #[new]
    #[pyo3(
        signature = (model = "velocity", process_noise = DEFAULT_PROCESS_NOISE, measurement_noise = DEFAULT_MEASUREMENT_NOISE, *,
        initial_variance = DEFAULT_INITIAL_VARIANCE, dim = DEFAULT_DIM),
        text_signature = "(model='velocity', process_noise=0.0001, measurement_noise=1e-06, *, initial_variance=1.0, dim=6)"
    )]
    fn new(
        model: &str,
        process_noise: f64,
        measurement_noise: f64,
        initial_variance: f64,
        dim: usize,
    ) -> PyResult<Self> {
        let config = kalman_config(model, process_noise, measurement_noise, initial_variance)?;
        Ok(Self { inner: DynKalmanFilter::new(dim, config).py()? })
    }

    /// Predicts over `dt` and corrects with the measurement `z` (dim,) of `p`; returns the estimate of `ṗ`
    /// (dim,). The first call only initialises `p = z` (and returns zeros).
    fn update<'py>(&mut self, py: Python<'py>, z: In1<'py>, dt: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(out(py, self.inner.update(&vec_any(&z, "z")?, dt).py()?))
    }

    /// The filtered `p` (dim,).
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.position())
    }
    /// The filtered `ṗ` (dim,).
    #[getter]
    fn rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out(py, self.inner.rate())
    }
    /// The filtered `p̈` (dim,) (zero for the constant-velocity model).
    #[getter]
    fn acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.acceleration())
    }
    /// The state covariance shared by all components, (2, 2) or (3, 3).
    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.order();
        out_flat(py, self.inner.covariance(), n, n)
    }
    /// `"velocity"` or `"acceleration"`.
    #[getter]
    fn model(&self) -> &'static str {
        self.inner.config().model.name()
    }
    #[getter]
    fn process_noise(&self) -> f64 {
        self.inner.config().filter.process_noise
    }
    #[getter]
    fn measurement_noise(&self) -> f64 {
        self.inner.config().filter.measurement_noise
    }
    #[getter]
    fn initial_variance(&self) -> f64 {
        self.inner.config().filter.initial_variance
    }
    /// The size of the measurements.
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    /// Forgets the state (the next measurement initialises it).
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// `(config_json, state_json)`: what `from_parts` needs to continue exactly as this object.
    fn to_parts(&self) -> PyResult<(String, String)> {
        to_parts(&self.inner.config(), &self.inner.state())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.borrow().to_parts()?)
    }

    /// Rebuilds a filter from `to_parts()` (checked).
    #[staticmethod]
    fn from_parts(config: &str, state: &str) -> PyResult<Self> {
        Ok(Self { inner: DynKalmanFilter::from_parts(part(config, "config")?, part(state, "state")?).py()? })
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!(
            "KalmanFilter(model={:?}, process_noise={}, measurement_noise={}, initial_variance={}, dim={})",
            c.model.name(),
            c.filter.process_noise,
            c.filter.measurement_noise,
            c.filter.initial_variance,
            self.inner.dim()
        )
    }
}

/// [6.102] smoothed by a Kalman filter, for an error of size `dim`: a `RateEstimator` whose pseudo-position
/// is filtered by a `KalmanFilter` of the same arguments; the filtered rate is the estimate of `∂e/∂t`.
#[pyclass(module = "visual_servoing", name = "Tracker")]
pub struct PyTracker {
    inner: DynTracker,
}

#[pymethods]
impl PyTracker {
    #[new]
    #[pyo3(
        signature = (model = "velocity", process_noise = DEFAULT_PROCESS_NOISE, measurement_noise = DEFAULT_MEASUREMENT_NOISE, *,
        initial_variance = DEFAULT_INITIAL_VARIANCE, dim = DEFAULT_DIM),
        text_signature = "(model='velocity', process_noise=0.0001, measurement_noise=1e-06, *, initial_variance=1.0, dim=6)"
    )]
    fn new(
        model: &str,
        process_noise: f64,
        measurement_noise: f64,
        initial_variance: f64,
        dim: usize,
    ) -> PyResult<Self> {
        let config = kalman_config(model, process_noise, measurement_noise, initial_variance)?;
        Ok(Self { inner: DynTracker::new(dim, config).py()? })
    }

    /// One measurement (see `RateEstimator.update`); returns the filtered `∂ê/∂t` (dim,), zero at the first
    /// call.
    #[pyo3(signature = (e, v_previous, dt, J = None))]
    #[allow(non_snake_case)]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        e: In1<'py>,
        v_previous: In1<'py>,
        dt: f64,
        J: Option<In2<'py>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        rate_update!(self.inner, py, e, v_previous, dt, J)
    }

    /// The filtered `∂ê/∂t` (dim,).
    #[getter]
    fn rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out(py, self.inner.rate())
    }
    /// The raw estimate [6.102] of the last update (dim,).
    #[getter]
    fn raw_rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out(py, self.inner.raw_rate())
    }
    /// The raw pseudo-position (dim,), the filter's measurement.
    #[getter]
    fn pseudo_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out(py, self.inner.pseudo_position())
    }
    /// The filtered pseudo-position (dim,).
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.position())
    }
    /// The filter's state covariance, (2, 2) or (3, 3).
    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.inner.order();
        out_flat(py, self.inner.covariance(), n, n)
    }
    /// `"velocity"` or `"acceleration"`.
    #[getter]
    fn model(&self) -> &'static str {
        self.inner.config().model.name()
    }
    /// The size of the error.
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    /// Forgets everything.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// `(config_json, state_json)`: what `from_parts` needs to continue exactly as this object.
    fn to_parts(&self) -> PyResult<(String, String)> {
        to_parts(&self.inner.config(), &self.inner.state())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.borrow().to_parts()?)
    }

    /// Rebuilds a tracker from `to_parts()` (checked).
    #[staticmethod]
    fn from_parts(config: &str, state: &str) -> PyResult<Self> {
        Ok(Self { inner: DynTracker::from_parts(part(config, "config")?, part(state, "state")?).py()? })
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!(
            "Tracker(model={:?}, process_noise={}, measurement_noise={}, dim={})",
            c.model.name(),
            c.filter.process_noise,
            c.filter.measurement_noise,
            self.inner.dim()
        )
    }
}
