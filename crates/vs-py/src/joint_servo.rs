//! `JointServo`: vs-sim's `DynJointServo` (vs-core's joint-space `JointServo` with ViSP's five
//! configurations, `q̇ = −λ (L̂ M)⁺ (s − s*)`) for any number of joints up to 16. Conversion and error
//! mapping only; pickles carry the (configuration, state) parts as JSON.

use crate::control::PyGain;
use crate::conv::{In1, In2, rows, vec_any};
use crate::errors::IntoPyResult;
use crate::features::{angle_flags, l_rows};
use crate::parts::{part, reduce, to_parts};
use crate::tracking::row_major;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use vs_core::robot::JointInversion;
use vs_core::solve::VISP_RANK_TOLERANCE;
use vs_sim::dynamic::joint_servo::{ConfigurationMatrices, DynConfiguration, DynJointServo};
use vs_sim::dynamic::servo::Rows;
use vs_sim::dynamic::tracking::RowMajor;
use vs_sim::robot_loop::RobotConfiguration;

/// A matrix read by `tracking::row_major`, as vs-sim's view.
fn view(m: &Option<(Vec<f64>, usize, usize)>) -> Option<RowMajor<'_>> {
    m.as_ref().map(|(data, rows, cols)| RowMajor { data, rows: *rows, cols: *cols })
}

/// The joint-space servo `q̇ = −λ J⁺ (s − s*)`, `J = L̂ M` [6.5], [6.9]–[6.11], for `dof` joints (1 to 16,
/// also fewer than 6). `M` is given at each step by its configuration: `"camera"` (`M = I`, `dof = 6`),
/// `"eye_in_hand"` (`cVe eJe`), `"eye_to_hand"` (`−cVe eJe`), `"eye_to_hand_cVf_fVe_eJe"` (`−cVf fVe eJe`)
/// or `"eye_to_hand_cVf_fJe"` (`−cVf fJe`). `interaction`: `"current"`, `"desired"` (computed at the first
/// step), `"mean"` or `"user"` (`set_interaction`); `inversion`: `"pinv"` (with the rank `tolerance`) or
/// `"dls"` (with `damping`); `limits` (dof,): joint-velocity limits (`inf`: none), `q̇` scaled as a whole.
#[pyclass(module = "visual_servoing", name = "JointServo")]
pub struct PyJointServo {
    inner: DynJointServo,
}

#[pymethods]
impl PyJointServo {
    #[new]
    #[pyo3(signature = (
        dof, gain = None, interaction = "current", inversion = "pinv", damping = None,
        tolerance = VISP_RANK_TOLERANCE, limits = None
    ))]
    fn new(
        dof: usize,
        gain: Option<&Bound<'_, PyAny>>,
        interaction: &str,
        inversion: &str,
        damping: Option<f64>,
        tolerance: f64,
        limits: Option<In1<'_>>,
    ) -> PyResult<Self> {
        let mut inner = DynJointServo::new(dof, PyGain::from_option(gain)?, interaction.parse().py()?)
            .py()?
            .with_inversion(JointInversion::from_name(inversion, damping).py()?)
            .py()?
            .with_tolerance(tolerance)
            .py()?;
        if let Some(l) = limits {
            inner = inner.with_limits(&vec_any(&l, "l")?).py()?;
        }
        Ok(Self { inner })
    }

    /// The servo that continues from `JointServo.to_parts()` (JSON of its configuration and state).
    #[staticmethod]
    fn from_parts(config: &str, state: &str) -> PyResult<Self> {
        Ok(Self { inner: DynJointServo::from_parts(&part(config, "config")?, &part(state, "state")?).py()? })
    }

    /// `(config_json, state_json)`: everything `JointServo.from_parts` needs to continue exactly as this servo.
    fn to_parts(&self) -> PyResult<(String, String)> {
        to_parts(&self.inner.config(), self.inner.state())
    }

    /// One iteration from `s` (k,), `s*` (k,), `L_s` (k, 6) and `L_{s*}` (k, 6; needed for
    /// `interaction="desired"` or `"mean"`, defaults to `L_s`), `angles` as in `Servo.step`, and the matrices
    /// of `configuration`: `cVe`, `cVf`, `fVe` (6, 6), `eJe`, `fJe` (6, dof) — exactly those it takes.
    /// Returns `q̇` (dof,).
    #[pyo3(signature = (
        s, s_star, L, L_star = None, angles = None, *, configuration = "eye_in_hand", cVe = None, eJe = None,
        cVf = None, fVe = None, fJe = None
    ))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        s: In1<'py>,
        s_star: In1<'py>,
        L: In2<'py>,
        L_star: Option<In2<'py>>,
        angles: Option<&Bound<'py, PyAny>>,
        configuration: &str,
        cVe: Option<In2<'py>>,
        eJe: Option<In2<'py>>,
        cVf: Option<In2<'py>>,
        fVe: Option<In2<'py>>,
        fJe: Option<In2<'py>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = vec_any(&s, "s")?;
        let s_star = vec_any(&s_star, "s_star")?;
        let k = s.len();
        let l = l_rows(&L, k, "L")?;
        let l_star = L_star.map(|ls| l_rows(&ls, k, "L_star")).transpose()?;
        let angles = angle_flags(angles, k, "angles")?;
        let rows = Rows { s: &s, s_star: &s_star, l: &l, l_star: l_star.as_deref(), angles: Some(&angles) };
        let [c_v_e, e_j_e, c_v_f, f_v_e, f_j_e] =
            [(cVe, "cVe"), (eJe, "eJe"), (cVf, "cVf"), (fVe, "fVe"), (fJe, "fJe")]
                .map(|(m, name)| m.as_ref().map(|m| row_major(m, name)).transpose());
        let [c_v_e, e_j_e, c_v_f, f_v_e, f_j_e] = [c_v_e?, e_j_e?, c_v_f?, f_v_e?, f_j_e?];
        let matrices = ConfigurationMatrices {
            c_v_e: view(&c_v_e),
            e_j_e: view(&e_j_e),
            c_v_f: view(&c_v_f),
            f_v_e: view(&f_v_e),
            f_j_e: view(&f_j_e),
        };
        let kind = RobotConfiguration::parse(configuration).py()?;
        let configuration = DynConfiguration::from_matrices(kind, &matrices).py()?;
        Ok(PyArray1::from_slice(py, self.inner.step(&rows, &configuration).py()?))
    }

    /// Sets `L̂` of `interaction="user"`, shape (k, 6).
    #[allow(non_snake_case)]
    fn set_interaction(&mut self, L: In2<'_>) -> PyResult<()> {
        self.inner.set_user_interaction(&rows::<6>(&L, "L")?).py()
    }

    /// Forces `L_{s*}` to be recomputed at the next step (after the desired features changed).
    fn refresh_desired(&mut self) {
        self.inner.refresh_desired();
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }

    /// The gain.
    #[getter]
    fn gain(&self) -> PyGain {
        PyGain { inner: self.inner.config().servo.gain }
    }

    /// Rank of `J = L̂ M` at the last step.
    #[getter]
    fn rank(&self) -> usize {
        self.inner.rank()
    }

    /// Singular values of `J` at the last step (dof,), decreasing.
    #[getter]
    fn singular_values<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.singular_values())
    }

    /// The factor the velocity limits applied at the last step (1: none).
    #[getter]
    fn scale(&self) -> f64 {
        self.inner.scale()
    }

    /// `e1 = J⁺ (s − s*)` of the last step (dof,) (`q̇ = −λ e1` before the limits).
    #[getter]
    fn e1<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.e1())
    }

    /// `λ` of the last step (evaluated at `‖e1‖∞` by default).
    #[getter]
    fn lambda_(&self) -> f64 {
        self.inner.lambda()
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.borrow().to_parts()?)
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!("JointServo(dof={}, interaction={:?})", c.dof, c.servo.source.name())
    }
}
