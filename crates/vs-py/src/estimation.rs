//! Interaction matrices from data (`vs_core::estimation`): `interaction_from_samples` and
//! `learn_interaction` (offline), `OnlineInteraction` (Broyden / recursive least squares, online) and
//! `DepthEstimator` (the depths of image points inside the analytic `L_x`). The core's fixed sizes are served
//! by padding: up to 16 feature rows, 64 samples and 8 points (zero rows, zero samples and idle points do not
//! change the others' results).

use crate::conv::{In1, In2, out_flat, out_rows6, rows, vec_any, vector};
use crate::errors::{IntoPyResult, to_py};
use crate::features::PyFeature;
use nalgebra::{SMatrix, SVector};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use vs_core::estimation::{
    DepthEstimator, Difference, OnlineInteraction, UpdateRule, interaction_from_samples as core_from_samples,
    learn_interaction as core_learn,
};
use vs_core::math::{Interaction, Vec2, Vec6};

/// Largest number of feature rows.
pub const MAX_ROWS: usize = 16;
/// Largest number of samples of `interaction_from_samples`.
pub const MAX_SAMPLES: usize = 64;
/// Largest number of points of `DepthEstimator`.
pub const MAX_POINTS: usize = 8;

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
#[pyo3(signature = (dS, dR, rank_tolerance = 1e-6))]
#[allow(non_snake_case)]
pub fn interaction_from_samples<'py>(
    py: Python<'py>,
    dS: In2<'py>,
    dR: In2<'py>,
    rank_tolerance: f64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, usize)> {
    let (ds, dr) = (dS.as_array(), dR.as_array());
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
    let steps: Vec6 = vector(&steps, "steps")?;
    let difference = match difference {
        "central" => Difference::Central,
        "forward" => Difference::Forward,
        other => return Err(to_py(format!("difference must be \"central\" or \"forward\", got {other:?}"))),
    };
    let mut k: Option<usize> = None;
    let mut failure: Option<PyErr> = None;
    let mut call = |d: &Vec6| -> PyResult<SVector<f64, MAX_ROWS>> {
        let out = measure.call1((PyArray1::from_slice(py, d.as_slice()),))?;
        let s = vec_any(&out.extract::<In1<'py>>()?);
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
    inner: OnlineInteraction<MAX_ROWS>,
    initial: Vec<[f64; 6]>,
    rule: UpdateRule,
    p0: f64,
    min_motion: f64,
    log: Vec<(Vec<f64>, Vec<f64>)>,
}

impl PyOnlineInteraction {
    fn core(initial: &[[f64; 6]], rule: UpdateRule, p0: f64, min_motion: f64) -> PyResult<OnlineInteraction<MAX_ROWS>> {
        let k = initial.len();
        check_rows(k, "L")?;
        let l = Interaction::<MAX_ROWS>::from_fn(|i, j| if i < k { initial[i][j] } else { 0.0 });
        OnlineInteraction::new(&l, k, rule).py()?.with_initial_covariance(p0).py()?.with_min_motion(min_motion).py()
    }

    fn apply(&mut self, ds: &[f64], dr: &[f64]) -> PyResult<bool> {
        let k = self.initial.len();
        if ds.len() != k {
            return Err(to_py(format!("ds: expected shape ({k},), got ({},)", ds.len())));
        }
        if dr.len() != 6 {
            return Err(to_py(format!("dr: expected shape (6,), got ({},)", dr.len())));
        }
        let dsv = SVector::<f64, MAX_ROWS>::from_fn(|i, _| ds.get(i).copied().unwrap_or(0.0));
        let updated = self.inner.update(&dsv, &Vec6::from_column_slice(dr)).py()?;
        self.log.push((ds.to_vec(), dr.to_vec()));
        Ok(updated)
    }

    fn rule_name(&self) -> &'static str {
        match self.rule {
            UpdateRule::Broyden { .. } => "broyden",
            UpdateRule::RecursiveLeastSquares { .. } => "rls",
        }
    }
}

#[pymethods]
impl PyOnlineInteraction {
    #[new]
    #[pyo3(signature = (L, rule = "broyden", *, alpha = 1.0, forgetting = 1.0, initial_covariance = 1e10, min_motion = 1e-9))]
    #[allow(non_snake_case)]
    fn new(
        L: In2<'_>,
        rule: &str,
        alpha: f64,
        forgetting: f64,
        initial_covariance: f64,
        min_motion: f64,
    ) -> PyResult<Self> {
        let rule = match rule {
            "broyden" => UpdateRule::Broyden { alpha },
            "rls" => UpdateRule::RecursiveLeastSquares { forgetting },
            other => return Err(to_py(format!("rule must be \"broyden\" or \"rls\", got {other:?}"))),
        };
        let initial = rows::<6>(&L, "L")?;
        let inner = Self::core(&initial, rule, initial_covariance, min_motion)?;
        Ok(Self { inner, initial, rule, p0: initial_covariance, min_motion, log: Vec::new() })
    }

    /// One update from the feature change `ds` (k,) caused by the camera displacement `dr = v Δt` (6,).
    /// Returns whether `L̂` was updated (False when `‖dr‖ ≤ min_motion`).
    fn update(&mut self, ds: In1<'_>, dr: In1<'_>) -> PyResult<bool> {
        self.apply(&vec_any(&ds), &vec_any(&dr))
    }

    /// The estimate `L̂` (k, 6).
    #[getter]
    #[allow(non_snake_case)]
    fn L<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        out_rows6(py, &first_rows(self.inner.interaction(), self.inner.rows()))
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
        self.rule_name()
    }

    /// Back to the initial matrix.
    fn reset(&mut self) -> PyResult<()> {
        self.inner = Self::core(&self.initial, self.rule, self.p0, self.min_motion)?;
        self.log.clear();
        Ok(())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.borrow();
        let kwargs = PyDict::new(py);
        match me.rule {
            UpdateRule::Broyden { alpha } => kwargs.set_item("alpha", alpha)?,
            UpdateRule::RecursiveLeastSquares { forgetting } => kwargs.set_item("forgetting", forgetting)?,
        }
        kwargs.set_item("initial_covariance", me.p0)?;
        kwargs.set_item("min_motion", me.min_motion)?;
        let partial = py.import("functools")?.getattr("partial")?.call((slf.get_type(),), Some(&kwargs))?;
        (partial, (out_rows6(py, &me.initial), me.rule_name()), me.log.clone()).into_pyobject(py)
    }

    /// Restores the state by replaying the updates since the last reset.
    fn __setstate__(&mut self, state: Vec<(Vec<f64>, Vec<f64>)>) -> PyResult<()> {
        self.reset()?;
        for (ds, dr) in state {
            self.apply(&ds, &dr)?;
        }
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!(
            "OnlineInteraction(rows={}, rule={:?}, updates={})",
            self.inner.rows(),
            self.rule_name(),
            self.inner.updates()
        )
    }
}

// ---------------------------------------------------------------------------------------------------------
// DepthEstimator

type PointsInput = (Vec<[f64; 2]>, Vec<[f64; 2]>, Vec<f64>, f64);

/// The depths of `n ≤ 8` image points estimated from their motion and the measured camera twist [CHA 96],
/// for IBVS without known depths: starts from `prior_depths` (n,) (finite, > 0; e.g. the desired depth) and
/// keeps the past equations with the forgetting factor `forgetting ∈ (0, 1]`.
#[pyclass(module = "visual_servoing", name = "DepthEstimator")]
pub struct PyDepthEstimator {
    inner: DepthEstimator<MAX_POINTS>,
    prior: Vec<f64>,
    forgetting: f64,
    log: Vec<PointsInput>,
}

impl PyDepthEstimator {
    fn points(&self, a: &In2<'_>, name: &str) -> PyResult<[Vec2; MAX_POINTS]> {
        let p = rows::<2>(a, name)?;
        let n = self.prior.len();
        if p.len() != n {
            return Err(to_py(format!("{name}: expected shape ({n}, 2), got ({}, 2)", p.len())));
        }
        Ok(core::array::from_fn(|i| p.get(i).map_or_else(Vec2::zeros, |q| Vec2::new(q[0], q[1]))))
    }

    fn pad(p: &[[f64; 2]]) -> [Vec2; MAX_POINTS] {
        core::array::from_fn(|i| p.get(i).map_or_else(Vec2::zeros, |q| Vec2::new(q[0], q[1])))
    }

    fn depths_vec(&self) -> Vec<f64> {
        self.inner.depths()[..self.prior.len()].to_vec()
    }
}

#[pymethods]
impl PyDepthEstimator {
    #[new]
    #[pyo3(signature = (prior_depths, forgetting = 0.95))]
    fn new(prior_depths: In1<'_>, forgetting: f64) -> PyResult<Self> {
        let prior = vec_any(&prior_depths);
        if prior.is_empty() || prior.len() > MAX_POINTS {
            return Err(to_py(format!("DepthEstimator: 1 to {MAX_POINTS} points are supported, got {}", prior.len())));
        }
        let padded: [f64; MAX_POINTS] = core::array::from_fn(|i| prior.get(i).copied().unwrap_or(1.0));
        let inner = DepthEstimator::new(&padded).py()?.with_forgetting(forgetting).py()?;
        Ok(Self { inner, prior, forgetting, log: Vec::new() })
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
        let (a, b) = (self.points(&previous, "previous")?, self.points(&current, "current")?);
        let v: Vec6 = vector(&v, "v")?;
        self.inner.update(&a, &b, &v, dt).py()?;
        let n = self.prior.len();
        let keep = |p: &[Vec2; MAX_POINTS]| p[..n].iter().map(|q| [q.x, q.y]).collect::<Vec<_>>();
        self.log.push((keep(&a), keep(&b), v.as_slice().to_vec(), dt));
        Ok(PyArray1::from_vec(py, self.depths_vec()))
    }

    /// The current depth estimates `Z = 1/ρ` (n,).
    #[getter]
    fn depths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.depths_vec())
    }
    /// The information `Σ fⁿ aᵀa` behind each estimate (n,) (0: the prior alone).
    #[getter]
    fn information<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.information()[..self.prior.len()])
    }
    /// The prior depths (n,).
    #[getter]
    fn prior_depths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.prior)
    }
    /// The forgetting factor.
    #[getter]
    fn forgetting(&self) -> f64 {
        self.forgetting
    }
    /// Number of points.
    #[getter]
    fn n(&self) -> usize {
        self.prior.len()
    }

    /// The points `current` (n, 2) with their estimated depths, as point features (their `L_x` [6.16] uses
    /// them).
    fn features(&self, current: In2<'_>) -> PyResult<Vec<PyFeature>> {
        let c = self.points(&current, "current")?;
        let pts = self.inner.points(&c).py()?;
        pts[..self.prior.len()].iter().map(|p| PyFeature::of(p)).collect()
    }

    /// The points `current` (n, 2) with their estimated depths as rows `(x, y, Z)` (n, 3).
    fn xyz<'py>(&self, py: Python<'py>, current: In2<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let c = self.points(&current, "current")?;
        let z = self.inner.depths();
        let n = self.prior.len();
        let out: Vec<f64> = (0..n).flat_map(|i| [c[i].x, c[i].y, z[i]]).collect();
        out_flat(py, out, n, 3)
    }

    /// Back to the priors.
    fn reset(&mut self) {
        self.inner.reset();
        self.log.clear();
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.borrow();
        (slf.get_type(), (me.prior.clone(), me.forgetting), me.log.clone()).into_pyobject(py)
    }

    /// Restores the state by replaying the updates since the last reset.
    fn __setstate__(&mut self, state: Vec<PointsInput>) -> PyResult<()> {
        self.reset();
        let n = self.prior.len();
        for (a, b, v, dt) in state {
            if a.len() != n || b.len() != n || v.len() != 6 {
                return Err(to_py("DepthEstimator state: inconsistent sizes"));
            }
            self.inner.update(&Self::pad(&a), &Self::pad(&b), &Vec6::from_column_slice(&v), dt).py()?;
            self.log.push((a, b, v, dt));
        }
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!("DepthEstimator(depths={:?}, forgetting={})", self.depths_vec(), self.forgetting)
    }
}
