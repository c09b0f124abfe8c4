//! Interaction matrices from data (`vs_core::estimation`): `interaction_from_samples` and
//! `learn_interaction` (offline), `OnlineInteraction` (Broyden / recursive least squares, online) and
//! `DepthEstimator` (the depths of image points inside the analytic `L_x`). The core's fixed sizes are served
//! by padding: up to 16 feature rows (`vs_sim::dynamic::MAX_TRACKED`), 64 samples and 16 points (zero rows,
//! zero samples and idle points do not change the others' results); the two estimators are the front-ends of
//! `vs_sim::dynamic::estimation`, pickled by their (configuration, state) parts.

use crate::conv::{In1, In2, out_flat, out_rows6, rows, vec_any, vector};
use crate::errors::{IntoPyResult, to_py};
use crate::features::PyFeature;
use crate::parts::{part, reduce, to_parts};
use nalgebra::{SMatrix, SVector};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use vs_core::estimation::{
    Difference, UpdateRule, interaction_from_samples as core_from_samples, learn_interaction as core_learn,
};
use vs_core::math::{Interaction, Vec6};
use vs_sim::dynamic::MAX_TRACKED as MAX_ROWS;
use vs_sim::dynamic::estimation::{DynDepthEstimator, DynOnlineInteraction};

/// Largest number of samples of `interaction_from_samples`.
pub const MAX_SAMPLES: usize = 64;

fn first_rows(l: &Interaction<MAX_ROWS>, k: usize) -> Vec<[f64; 6]> {
    (0..k).map(|i| core::array::from_fn(|j| l[(i, j)])).collect()
}

fn check_rows(k: usize, what: &str) -> PyResult<()> {
    if k == 0 || k > MAX_ROWS {
        return Err(to_py(format!("{what}: 1 to {MAX_ROWS} feature rows are supported, got {k}")));
    }
    Ok(())
}

/// `L = ΔS ΔR⁺` (k, 6) by least squares from `m` small motions: column `i` of `dR` (6, m) is a camera
/// displacement `Δr_i = v_i Δt` (a twist in the camera frame) and column `i` of `dS` (k, m) the feature change
/// it produced (`k ≤ 16`, `m ≤ 64`). Returns `(L, rank)`, the rank of the motions (singular values
/// `≤ rank_tolerance · σ_max` count as zero; directions never excited get zero columns).
#[pyfunction]
#[pyo3(signature = (dS, dR, rank_tolerance = vs_core::solve::VISP_RANK_TOLERANCE))]
#[allow(non_snake_case)]
pub fn interaction_from_samples<'py>(
    py: Python<'py>,
    dS: In2<'py>,
    dR: In2<'py>,
    rank_tolerance: f64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, usize)> {
    let (ds, dr) = (dS.view("dS")?, dR.view("dR")?);
    let (k, m) = ds.dim();
    check_rows(k, "dS")?;
    if m == 0 || m > MAX_SAMPLES {
        return Err(to_py(format!("dS: 1 to {MAX_SAMPLES} samples (columns) are supported, got {m}")));
    }
    if dr.dim() != (6, m) {
        let (r, c) = dr.dim();
        return Err(to_py(format!("dR: expected shape (6, {m}) for dS of shape ({k}, {m}), got ({r}, {c})")));
    }
    let dsm = SMatrix::<f64, MAX_ROWS, MAX_SAMPLES>::from_fn(|i, j| if i < k && j < m { ds[(i, j)] } else { 0.0 });
    let drm = SMatrix::<f64, 6, MAX_SAMPLES>::from_fn(|i, j| if j < m { dr[(i, j)] } else { 0.0 });
    let (l, rank) = core_from_samples(&dsm, &drm, rank_tolerance).py()?;
    Ok((out_rows6(py, &first_rows(&l, k)), rank))
}

/// Learns `L_s` (k, 6) offline by small motions along each degree of freedom (section 6.2.4.4).
/// `measure(delta)` must move the camera by `exp(delta)` from the reference pose (`delta` (6,) a twist over
/// unit time, `h_j e_j`), measure `s` (k,) there (`k ≤ 16`, the same at every call) and return it; an
/// exception it raises is passed on. `steps` (6,) holds `h_j > 0`; `difference` is `"central"` (12 calls,
/// error `O(h²)`) or `"forward"` (7 calls, `O(h)`).
#[pyfunction]
#[pyo3(signature = (measure, steps, difference = "central"))]
pub fn learn_interaction<'py>(
    py: Python<'py>,
    measure: &Bound<'py, PyAny>,
    steps: In1<'py>,
    difference: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    if !measure.is_callable() {
        return Err(pyo3::exceptions::PyTypeError::new_err("measure must be a callable measure(v) -> s"));
    }
    let steps: Vec6 = vector(&steps, "steps")?;
    let difference: Difference = difference.parse().py()?;
    let mut k: Option<usize> = None;
    let mut failure: Option<PyErr> = None;
    let mut call = |d: &Vec6| -> PyResult<SVector<f64, MAX_ROWS>> {
        let out = measure.call1((PyArray1::from_slice(py, d.as_slice()),))?;
        let s = vec_any(&out.extract::<In1<'py>>()?, "measure's return value")?;
        match k {
            None => {
                check_rows(s.len(), "measure")?;
                k = Some(s.len());
            }
            Some(n) if n != s.len() => {
                return Err(to_py(format!(
                    "measure returned an array of shape ({},) after one of shape ({n},)",
                    s.len()
                )));
            }
            Some(_) => {}
        }
        Ok(SVector::<f64, MAX_ROWS>::from_fn(|i, _| s.get(i).copied().unwrap_or(0.0)))
    };
    let result = core_learn::<MAX_ROWS, _>(
        |d| {
            call(d).map_err(|e| {
                failure = Some(e);
                vs_core::Error::Degenerate { input: "measure", why: "the Python callable failed" }
            })
        },
        &steps,
        difference,
    );
    if let Some(e) = failure {
        return Err(e);
    }
    let l = result.py()?;
    Ok(out_rows6(py, &first_rows(&l, k.unwrap_or(0))))
}

// ---------------------------------------------------------------------------------------------------------
// OnlineInteraction

/// `L̂` (k, 6), `k ≤ 16`, estimated online from the measured feature changes `Δs` and camera displacements
/// `Δr = v Δt`, starting from `L` (e.g. a learnt matrix or `L_{s*}`): `rule="broyden"`,
/// `L̂ ← L̂ + α (Δs − L̂Δr) Δrᵀ / (ΔrᵀΔr)` with `alpha ∈ (0, 1]` (Jägersand), or `rule="rls"`, recursive least
/// squares with forgetting factor `forgetting ∈ (0, 1]` and initial covariance `initial_covariance · I`
/// (Hosoda & Asada). Updates are skipped for `‖Δr‖ ≤ min_motion`.
#[pyclass(module = "visual_servoing", name = "OnlineInteraction")]
pub struct PyOnlineInteraction {
    inner: DynOnlineInteraction,
}

#[pymethods]
impl PyOnlineInteraction {
    #[new]
    #[pyo3(signature = (L, rule = "broyden", *, alpha = 1.0, forgetting = 1.0, initial_covariance = vs_core::estimation::DEFAULT_INITIAL_COVARIANCE,
        min_motion = vs_core::estimation::DEFAULT_MIN_MOTION))]
    #[allow(non_snake_case)]
    fn new(
        L: In2<'_>,
        rule: &str,
        alpha: f64,
        forgetting: f64,
        initial_covariance: f64,
        min_motion: f64,
    ) -> PyResult<Self> {
        let rule = UpdateRule::from_name(rule, alpha, forgetting).py()?;
        let initial = rows::<6>(&L, "L")?;
        Ok(Self { inner: DynOnlineInteraction::new(&initial, rule, initial_covariance, min_motion).py()? })
    }

    /// One update from the feature change `ds` (k,) caused by the camera displacement `dr = v Δt` (6,).
    /// Returns whether `L̂` was updated (False when `‖dr‖ ≤ min_motion`).
    fn update(&mut self, ds: In1<'_>, dr: In1<'_>) -> PyResult<bool> {
        self.inner.update(&vec_any(&ds, "ds")?, &vec_any(&dr, "dr")?).py()
    }

    /// The estimate `L̂` (k, 6).
    #[getter]
    #[allow(non_snake_case)]
    fn L<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        out_rows6(py, &self.inner.interaction())
    }
    /// Number of rows `k`.
    #[getter]
    fn rows(&self) -> usize {
        self.inner.rows()
    }
    /// Number of updates made.
    #[getter]
    fn updates(&self) -> u64 {
        self.inner.updates()
    }
    /// `‖Δs − L̂Δr‖` of the last call, before its update (the one-step prediction error).
    #[getter]
    fn residual(&self) -> f64 {
        self.inner.residual()
    }
    /// `"broyden"` or `"rls"`.
    #[getter]
    fn rule(&self) -> &'static str {
        self.inner.rule().name()
    }

    /// Back to the initial matrix.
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
        Ok(Self { inner: DynOnlineInteraction::from_parts(part(config, "config")?, part(state, "state")?).py()? })
    }

    fn __repr__(&self) -> String {
        format!(
            "OnlineInteraction(rows={}, rule={:?}, updates={})",
            self.inner.rows(),
            self.rule(),
            self.inner.updates()
        )
    }
}

// ---------------------------------------------------------------------------------------------------------
// DepthEstimator

/// The depths of `n ≤ 16` image points estimated from their motion and the measured camera twist [CHA 96],
/// for IBVS without known depths: starts from `prior_depths` (n,) (finite, > 0; e.g. the desired depth) and
/// keeps the past equations with the forgetting factor `forgetting ∈ (0, 1]`.
#[pyclass(module = "visual_servoing", name = "DepthEstimator")]
pub struct PyDepthEstimator {
    inner: DynDepthEstimator,
}

#[pymethods]
impl PyDepthEstimator {
    #[new]
    #[pyo3(signature = (prior_depths, forgetting = vs_core::estimation::DEFAULT_DEPTH_FORGETTING))]
    fn new(prior_depths: In1<'_>, forgetting: f64) -> PyResult<Self> {
        Ok(Self { inner: DynDepthEstimator::new(&vec_any(&prior_depths, "prior_depths")?, forgetting).py()? })
    }

    /// One update from the normalized image points `previous` and `current` (n, 2), `dt` apart, and the
    /// camera twist `v` (6,) applied between them (camera frame); returns the depths (n,) at `current`.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        previous: In2<'py>,
        current: In2<'py>,
        v: In1<'py>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (a, b) = (rows::<2>(&previous, "previous")?, rows::<2>(&current, "current")?);
        Ok(PyArray1::from_slice(py, self.inner.update(&a, &b, &vec_any(&v, "v")?, dt).py()?))
    }

    /// The current depth estimates `Z = 1/ρ` (n,).
    #[getter]
    fn depths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.depths())
    }
    /// The information `Σ fⁿ aᵀa` behind each estimate (n,) (0: the prior alone).
    #[getter]
    fn information<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.information())
    }
    /// The prior depths (n,).
    #[getter]
    fn prior_depths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.prior_depths())
    }
    /// The forgetting factor.
    #[getter]
    fn forgetting(&self) -> f64 {
        self.inner.forgetting()
    }
    /// Number of points.
    #[getter]
    fn n(&self) -> usize {
        self.inner.points()
    }

    /// The points `current` (n, 2) with their estimated depths, as point features (their `L_x` [6.16] uses
    /// them).
    fn features(&self, current: In2<'_>) -> PyResult<Vec<PyFeature>> {
        let pts = self.inner.point_features(&rows::<2>(&current, "current")?).py()?;
        pts.iter().map(|p| PyFeature::of(p)).collect()
    }

    /// The points `current` (n, 2) with their estimated depths as rows `(x, y, Z)` (n, 3).
    fn xyz<'py>(&self, py: Python<'py>, current: In2<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let pts = self.inner.point_features(&rows::<2>(&current, "current")?).py()?;
        let out: Vec<f64> = pts.iter().flat_map(|p| [p.x(), p.y(), p.depth()]).collect();
        out_flat(py, out, pts.len(), 3)
    }

    /// Back to the priors.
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
        Ok(Self { inner: DynDepthEstimator::from_parts(part(config, "config")?, part(state, "state")?).py()? })
    }

    fn __repr__(&self) -> String {
        format!("DepthEstimator(depths={:?}, forgetting={})", self.inner.depths(), self.inner.forgetting())
    }
}
