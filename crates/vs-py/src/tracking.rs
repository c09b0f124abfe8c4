//! Target tracking (`vs_core::tracking`): `Integrator`, `RateEstimator`, `KalmanFilter` and `Tracker`, the
//! term `∂ê/∂t` of `v = −λ e − ∂ê/∂t` when the target moves. The core types are const-generic in the size of
//! the error; the bindings serve the size 6 (the task function `e = L̂⁺(s − s*)` of the camera twist, or a
//! 6-DOF joint-space task), with a 6 × 6 Jacobian `Ĵ` (identity by default). Pickling replays the inputs
//! since the last `reset()` (the core keeps its state private), so the state comes back bit for bit.

use crate::conv::{In1, In2, matrix, out1, out2, vector};
use crate::errors::{IntoPyResult, to_py};
use nalgebra::{SMatrix, SVector};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use vs_core::tracking::{Integrator, Kalman, RateEstimator, Tracker};

/// The size of the error vectors served here.
const M: usize = 6;
type V6 = SVector<f64, M>;
type J6 = SMatrix<f64, M, M>;

fn v6(v: &[f64], name: &str) -> PyResult<V6> {
    if v.len() != M {
        return Err(to_py(format!("{name}: expected shape ({M},), got ({},)", v.len())));
    }
    Ok(V6::from_column_slice(v))
}

/// A row-major 6 × 6 buffer as a matrix.
fn j6(v: &[f64]) -> PyResult<J6> {
    if v.len() != M * M {
        return Err(to_py(format!("J: expected {} entries, got {}", M * M, v.len())));
    }
    Ok(J6::from_fn(|i, j| v[i * M + j]))
}

/// The Jacobian argument: `None` is the identity.
fn jacobian(j: Option<In2<'_>>) -> PyResult<J6> {
    j.map_or_else(|| Ok(J6::identity()), |j| matrix::<M, M>(&j, "J"))
}

fn row_major(j: &J6) -> Vec<f64> {
    (0..M).flat_map(|i| (0..M).map(move |c| j[(i, c)])).collect()
}

/// One measurement of a rate estimator: `(e, J row-major, v_previous, dt)`.
type RateInput = (Vec<f64>, Vec<f64>, Vec<f64>, f64);

// ---------------------------------------------------------------------------------------------------------
// Integrator

/// The integrator `I_{k+1} = I_k + μ e_k` [6.101] of an error of size 6, used in place of `∂ê/∂t`: with a
/// target moving at constant velocity it cancels the steady-state error of the plain law. `mu ≥ 0` per
/// iteration; `I_0 = 0`.
#[pyclass(module = "visual_servoing", name = "Integrator")]
pub struct PyIntegrator {
    inner: Integrator<M>,
    mu: f64,
    log: Vec<Vec<f64>>,
}

#[pymethods]
impl PyIntegrator {
    #[new]
    fn new(mu: f64) -> PyResult<Self> {
        Ok(Self { inner: Integrator::new(mu).py()?, mu, log: Vec::new() })
    }

    /// `I_{k+1} = I_k + μ e_k` with the error `e` (6,) of iteration `k`; returns `I_{k+1}` (6,).
    fn update<'py>(&mut self, py: Python<'py>, e: In1<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let e: V6 = vector(&e, "e")?;
        let out = out1(py, self.inner.update(&e).py()?);
        self.log.push(e.as_slice().to_vec());
        Ok(out)
    }

    /// `I_k` (6,), the term to use in place of `∂ê/∂t`.
    #[getter]
    fn value<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.inner.value())
    }
    /// The gain `μ`.
    #[getter]
    fn mu(&self) -> f64 {
        self.mu
    }
    /// The size of the error (6).
    #[getter]
    fn dim(&self) -> usize {
        M
    }

    /// `I = 0`.
    fn reset(&mut self) {
        self.inner.reset();
        self.log.clear();
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let me = slf.borrow();
        (slf.get_type(), (me.mu,), me.log.clone()).into_pyobject(slf.py())
    }

    /// Restores the state by replaying the errors integrated since the last reset.
    fn __setstate__(&mut self, state: Vec<Vec<f64>>) -> PyResult<()> {
        self.reset();
        for e in state {
            self.inner.update(&v6(&e, "e")?).py()?;
            self.log.push(e);
        }
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!("Integrator(mu={}, value={:?})", self.mu, self.inner.value().as_slice())
    }
}

// ---------------------------------------------------------------------------------------------------------
// RateEstimator

/// The estimate `∂ê/∂t_k = (e_k − e_{k−1})/Δt − Ĵ v_{k−1}` [6.102] of the part of `ė` the target's motion
/// produces, for an error of size 6, and its integral, the pseudo-position `p_k` (`p_0 = e_0`).
#[pyclass(module = "visual_servoing", name = "RateEstimator")]
pub struct PyRateEstimator {
    inner: RateEstimator<M>,
    log: Vec<RateInput>,
}

#[pymethods]
impl PyRateEstimator {
    #[new]
    fn new() -> Self {
        Self { inner: RateEstimator::new(), log: Vec::new() }
    }

    /// [6.102] from the error `e` (6,), the velocity `v_previous` (6,) measured between the previous
    /// measurement and this one, `dt` apart, and the Jacobian `J` (6, 6) of `e` (default: the identity, for
    /// the task function of the pseudo-inverse law). Returns `∂ê/∂t` (6,), zero at the first call.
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
        let (e, v): (V6, V6) = (vector(&e, "e")?, vector(&v_previous, "v_previous")?);
        let j = jacobian(J)?;
        let rate = self.inner.update(&e, &j, &v, dt).py()?;
        self.log.push((e.as_slice().to_vec(), row_major(&j), v.as_slice().to_vec(), dt));
        Ok(out1(py, &rate))
    }

    /// The last estimate of `∂e/∂t` (6,).
    #[getter]
    fn rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.inner.rate())
    }
    /// `p_k = e_0 + Σ Δt ∂ê/∂t` (6,): the error the target's motion alone would have produced.
    #[getter]
    fn pseudo_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.inner.pseudo_position())
    }
    /// The size of the error (6).
    #[getter]
    fn dim(&self) -> usize {
        M
    }

    /// Forgets the past measurements.
    fn reset(&mut self) {
        self.inner.reset();
        self.log.clear();
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let me = slf.borrow();
        (slf.get_type(), PyTuple::empty(slf.py()), me.log.clone()).into_pyobject(slf.py())
    }

    /// Restores the state by replaying the measurements since the last reset.
    fn __setstate__(&mut self, state: Vec<RateInput>) -> PyResult<()> {
        self.reset();
        for (e, j, v, dt) in state {
            self.inner.update(&v6(&e, "e")?, &j6(&j)?, &v6(&v, "v_previous")?, dt).py()?;
            self.log.push((e, j, v, dt));
        }
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!("RateEstimator(rate={:?})", self.inner.rate().as_slice())
    }
}

// ---------------------------------------------------------------------------------------------------------
// KalmanFilter and Tracker

/// The settings of a Kalman filter.
#[derive(Debug, Clone, Copy)]
struct KalmanConfig {
    acceleration: bool,
    q: f64,
    r: f64,
    initial_variance: f64,
}

impl KalmanConfig {
    fn parse(model: &str, q: f64, r: f64, initial_variance: f64) -> PyResult<Self> {
        let acceleration = match model {
            "velocity" => false,
            "acceleration" => true,
            other => return Err(to_py(format!("model must be \"velocity\" or \"acceleration\", got {other:?}"))),
        };
        let me = Self { acceleration, q, r, initial_variance };
        me.filter()?;
        Ok(me)
    }

    fn core<const S: usize>(&self) -> PyResult<Kalman<M, S>> {
        Kalman::<M, S>::new(self.q, self.r).py()?.with_initial_variance(self.initial_variance).py()
    }

    fn filter(&self) -> PyResult<Filter> {
        Ok(if self.acceleration { Filter::Ca(self.core()?) } else { Filter::Cv(self.core()?) })
    }

    fn model(&self) -> &'static str {
        if self.acceleration { "acceleration" } else { "velocity" }
    }

    fn kwargs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let kwargs = PyDict::new(py);
        kwargs.set_item("process_noise", self.q)?;
        kwargs.set_item("measurement_noise", self.r)?;
        kwargs.set_item("initial_variance", self.initial_variance)?;
        Ok(kwargs)
    }
}

enum Filter {
    Cv(Kalman<M, 2>),
    Ca(Kalman<M, 3>),
}

/// Runs `$body` with `$k` the filter of either model.
macro_rules! with_filter {
    ($f:expr, |$k:ident| $body:expr) => {
        match $f {
            Filter::Cv($k) => $body,
            Filter::Ca($k) => $body,
        }
    };
}

fn kalman_covariance<'py>(py: Python<'py>, f: &Filter) -> Bound<'py, PyArray2<f64>> {
    with_filter!(f, |k| out2(py, k.covariance()))
}

/// A Kalman filter of the 6 components of an error, each independently with the state `(p, ṗ)`
/// (`model="velocity"`, constant velocity) or `(p, ṗ, p̈)` (`"acceleration"`), driven by a white noise of
/// spectral density `process_noise ≥ 0` on its highest derivative and measured as `z = p + noise` of variance
/// `measurement_noise > 0`; the derivatives start at 0 with variance `initial_variance > 0`. Fed with the
/// pseudo-position of a `RateEstimator`, `rate` is the smoothed estimate of `∂e/∂t` (`Tracker` does both).
#[pyclass(module = "visual_servoing", name = "KalmanFilter")]
pub struct PyKalmanFilter {
    filter: Filter,
    config: KalmanConfig,
    log: Vec<(Vec<f64>, f64)>,
}

#[pymethods]
impl PyKalmanFilter {
    #[new]
    #[pyo3(signature = (model = "velocity", process_noise = 1e-4, measurement_noise = 1e-6, *, initial_variance = 1.0))]
    fn new(model: &str, process_noise: f64, measurement_noise: f64, initial_variance: f64) -> PyResult<Self> {
        let config = KalmanConfig::parse(model, process_noise, measurement_noise, initial_variance)?;
        Ok(Self { filter: config.filter()?, config, log: Vec::new() })
    }

    /// Predicts over `dt` and corrects with the measurement `z` (6,) of `p`; returns the estimate of `ṗ`
    /// (6,). The first call only initialises `p = z` (and returns zeros).
    fn update<'py>(&mut self, py: Python<'py>, z: In1<'py>, dt: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let z: V6 = vector(&z, "z")?;
        let rate = with_filter!(&mut self.filter, |k| k.update(&z, dt).py()?);
        self.log.push((z.as_slice().to_vec(), dt));
        Ok(out1(py, &rate))
    }

    /// The filtered `p` (6,).
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, &with_filter!(&self.filter, |k| k.position()))
    }
    /// The filtered `ṗ` (6,).
    #[getter]
    fn rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, &with_filter!(&self.filter, |k| k.rate()))
    }
    /// The filtered `p̈` (6,) (zero for the constant-velocity model).
    #[getter]
    fn acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, &with_filter!(&self.filter, |k| k.acceleration()))
    }
    /// The state covariance shared by all components, (2, 2) or (3, 3).
    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        kalman_covariance(py, &self.filter)
    }
    /// `"velocity"` or `"acceleration"`.
    #[getter]
    fn model(&self) -> &'static str {
        self.config.model()
    }
    #[getter]
    fn process_noise(&self) -> f64 {
        self.config.q
    }
    #[getter]
    fn measurement_noise(&self) -> f64 {
        self.config.r
    }
    #[getter]
    fn initial_variance(&self) -> f64 {
        self.config.initial_variance
    }
    /// The size of the measurements (6).
    #[getter]
    fn dim(&self) -> usize {
        M
    }

    /// Forgets the state (the next measurement initialises it).
    fn reset(&mut self) {
        with_filter!(&mut self.filter, |k| k.reset());
        self.log.clear();
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.borrow();
        let partial =
            py.import("functools")?.getattr("partial")?.call((slf.get_type(),), Some(&me.config.kwargs(py)?))?;
        (partial, (me.config.model(),), me.log.clone()).into_pyobject(py)
    }

    /// Restores the state by replaying the measurements since the last reset.
    fn __setstate__(&mut self, state: Vec<(Vec<f64>, f64)>) -> PyResult<()> {
        self.reset();
        for (z, dt) in state {
            let zv = v6(&z, "z")?;
            with_filter!(&mut self.filter, |k| k.update(&zv, dt).py()?);
            self.log.push((z, dt));
        }
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "KalmanFilter(model={:?}, process_noise={}, measurement_noise={}, initial_variance={})",
            self.config.model(),
            self.config.q,
            self.config.r,
            self.config.initial_variance
        )
    }
}

enum Chain {
    Cv(Tracker<M, 2>),
    Ca(Tracker<M, 3>),
}

macro_rules! with_tracker {
    ($t:expr, |$k:ident| $body:expr) => {
        match $t {
            Chain::Cv($k) => $body,
            Chain::Ca($k) => $body,
        }
    };
}

/// [6.102] smoothed by a Kalman filter, for an error of size 6: a `RateEstimator` whose pseudo-position is
/// filtered by a `KalmanFilter` of the same arguments; the filtered rate is the estimate of `∂e/∂t`.
#[pyclass(module = "visual_servoing", name = "Tracker")]
pub struct PyTracker {
    chain: Chain,
    config: KalmanConfig,
    log: Vec<RateInput>,
}

impl PyTracker {
    fn fresh(config: &KalmanConfig) -> PyResult<Chain> {
        Ok(match config.filter()? {
            Filter::Cv(k) => Chain::Cv(Tracker::new(k)),
            Filter::Ca(k) => Chain::Ca(Tracker::new(k)),
        })
    }
}

#[pymethods]
impl PyTracker {
    #[new]
    #[pyo3(signature = (model = "velocity", process_noise = 1e-4, measurement_noise = 1e-6, *, initial_variance = 1.0))]
    fn new(model: &str, process_noise: f64, measurement_noise: f64, initial_variance: f64) -> PyResult<Self> {
        let config = KalmanConfig::parse(model, process_noise, measurement_noise, initial_variance)?;
        Ok(Self { chain: Self::fresh(&config)?, config, log: Vec::new() })
    }

    /// One measurement (see `RateEstimator.update`); returns the filtered `∂ê/∂t` (6,), zero at the first call.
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
        let (e, v): (V6, V6) = (vector(&e, "e")?, vector(&v_previous, "v_previous")?);
        let j = jacobian(J)?;
        let rate = with_tracker!(&mut self.chain, |t| t.update(&e, &j, &v, dt).py()?);
        self.log.push((e.as_slice().to_vec(), row_major(&j), v.as_slice().to_vec(), dt));
        Ok(out1(py, &rate))
    }

    /// The filtered `∂ê/∂t` (6,).
    #[getter]
    fn rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, &with_tracker!(&self.chain, |t| t.filter().rate()))
    }
    /// The raw estimate [6.102] of the last update (6,).
    #[getter]
    fn raw_rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, with_tracker!(&self.chain, |t| t.raw().rate()))
    }
    /// The raw pseudo-position (6,), the filter's measurement.
    #[getter]
    fn pseudo_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, with_tracker!(&self.chain, |t| t.raw().pseudo_position()))
    }
    /// The filtered pseudo-position (6,).
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, &with_tracker!(&self.chain, |t| t.filter().position()))
    }
    /// The filter's state covariance, (2, 2) or (3, 3).
    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        with_tracker!(&self.chain, |t| out2(py, t.filter().covariance()))
    }
    /// `"velocity"` or `"acceleration"`.
    #[getter]
    fn model(&self) -> &'static str {
        self.config.model()
    }
    /// The size of the error (6).
    #[getter]
    fn dim(&self) -> usize {
        M
    }

    /// Forgets everything.
    fn reset(&mut self) {
        with_tracker!(&mut self.chain, |t| t.reset());
        self.log.clear();
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.borrow();
        let partial =
            py.import("functools")?.getattr("partial")?.call((slf.get_type(),), Some(&me.config.kwargs(py)?))?;
        (partial, (me.config.model(),), me.log.clone()).into_pyobject(py)
    }

    /// Restores the state by replaying the measurements since the last reset.
    fn __setstate__(&mut self, state: Vec<RateInput>) -> PyResult<()> {
        self.reset();
        for (e, j, v, dt) in state {
            let (ev, jm, vv) = (v6(&e, "e")?, j6(&j)?, v6(&v, "v_previous")?);
            with_tracker!(&mut self.chain, |t| t.update(&ev, &jm, &vv, dt).py()?);
            self.log.push((e, j, v, dt));
        }
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "Tracker(model={:?}, process_noise={}, measurement_noise={})",
            self.config.model(),
            self.config.q,
            self.config.r
        )
    }
}
