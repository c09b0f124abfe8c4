//! Position-based and 2½-D laws stepped from poses (`vs_core::pbvs`: `PositionBased` [6.70]/[6.71],
//! `TwoHalfD` [6.73]–[6.74], `TwoHalfDSecond` [6.75]–[6.76]), in closed form. Conversion only.

use crate::control::PyGain;
use crate::conv::{In1, In2, out1, pose, vector};
use crate::errors::{IntoPyResult, raise};
use crate::parts::{part, reduce, to_parts};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use vs_core::features::point::Point;
use vs_core::gain::{Gain, GainConfig};
use vs_core::pbvs::{ClosedFormState, PbvsConfig, PositionBased, TwoHalfD, TwoHalfDSecond};

fn point(p: Option<In1<'_>>, name: &str) -> PyResult<Option<Point>> {
    p.map(|p| {
        let v = vector::<3>(&p, name)?;
        Point::new(v[0], v[1], v[2]).map_err(|e| raise(e.kind(), format!("{name}: {e}")))
    })
    .transpose()
}

/// Position-based servoing [6.70]–[6.71] in closed form, from `cMo` and `c*Mo` (4×4): `kind="cdtc"`
/// (`s = (c* t_c, θu)`, the camera centre on a straight line) or `"cto"` (`s = (c t_o, θu)`, the object
/// origin on a straight line in the image); `rotation`: θu of `"cdRc"` (ViSP's runs) or `"cRcd"`.
#[pyclass(module = "visual_servoing", name = "PBVS")]
pub struct PyPbvs {
    inner: PositionBased,
}

#[pymethods]
impl PyPbvs {
    #[new]
    #[pyo3(signature = (kind = "cdtc", gain = None, *, rotation = "cdRc"))]
    fn new(kind: &str, gain: Option<&Bound<'_, PyAny>>, rotation: &str) -> PyResult<Self> {
        let inner =
            PositionBased::new(PyGain::from_option(gain)?, kind.parse().py()?).with_rotation(rotation.parse().py()?);
        Ok(Self { inner })
    }

    /// One iteration `v = −λ L⁻¹ (s − s*)` from `cMo` and `cdMo`; returns the twist `(v, ω)` (6,).
    #[allow(non_snake_case)]
    fn step<'py>(&mut self, py: Python<'py>, cMo: In2<'py>, cdMo: In2<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let v = self.inner.step(&pose(&cMo, "cMo")?, &pose(&cdMo, "cdMo")?).py()?;
        Ok(out1(py, &v))
    }

    /// The law restored from `PBVS.to_parts()`.
    #[staticmethod]
    fn from_parts(config: &str, state: &str) -> PyResult<Self> {
        let config: PbvsConfig = part(config, "config")?;
        let state: ClosedFormState = part(state, "state")?;
        Ok(Self { inner: PositionBased::from_parts(&config, &state).py()? })
    }

    /// `(config_json, state_json)`.
    fn to_parts(&self) -> PyResult<(String, String)> {
        to_parts(&self.inner.config(), &self.inner.state())
    }

    /// `s − s*` of the last step (6,).
    #[getter]
    fn error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.inner.error())
    }
    /// `e1 = L⁻¹ (s − s*)` of the last step (6,): `v = −λ e1`.
    #[getter]
    fn e1<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        out1(py, self.inner.e1())
    }
    /// The gain value `λ` of the last step.
    #[getter]
    fn lambda_(&self) -> f64 {
        self.inner.lambda()
    }
    /// `"cdtc"` or `"cto"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.config().kind.name()
    }
    /// `"cdRc"` or `"cRcd"`.
    #[getter]
    fn rotation(&self) -> &'static str {
        self.inner.config().rotation.name()
    }
    /// The gain.
    #[getter]
    fn gain(&self) -> PyResult<PyGain> {
        Ok(PyGain { inner: Gain::from_config(&self.inner.config().gain).py()? })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.borrow().to_parts()?)
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!("PBVS(kind={:?}, gain={}, rotation={:?})", c.kind.name(), c.gain.lambda_zero, c.rotation.name())
    }
}

macro_rules! two_half_d {
    ($py:ident, $name:literal, $law:ty, $doc:literal) => {
        #[doc = $doc]
        #[pyclass(module = "visual_servoing", name = $name)]
        pub struct $py {
            inner: $law,
        }

        #[pymethods]
        impl $py {
            #[new]
            #[pyo3(signature = (gain = None))]
            fn new(gain: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
                Ok(Self { inner: <$law>::new(PyGain::from_option(gain)?) })
            }

            /// One iteration from `cMo` and `cdMo` (4×4), the object origin as the reference point:
            /// `origin` / `origin_star` are its image `(x, y, Z)` (3,) in the current / desired view
            /// (default: projected from the poses). Returns the twist `(v, ω)` (6,).
            #[pyo3(signature = (cMo, cdMo, origin = None, origin_star = None))]
            #[allow(non_snake_case)]
            fn step<'py>(
                &mut self,
                py: Python<'py>,
                cMo: In2<'py>,
                cdMo: In2<'py>,
                origin: Option<In1<'py>>,
                origin_star: Option<In1<'py>>,
            ) -> PyResult<Bound<'py, PyArray1<f64>>> {
                let (o, od) = (point(origin, "origin")?, point(origin_star, "origin_star")?);
                let v =
                    self.inner.step_poses(&pose(&cMo, "cMo")?, &pose(&cdMo, "cdMo")?, o.as_ref(), od.as_ref()).py()?;
                Ok(out1(py, &v))
            }

            /// The law restored from `to_parts()`.
            #[staticmethod]
            fn from_parts(config: &str, state: &str) -> PyResult<Self> {
                let config: GainConfig = part(config, "config")?;
                let state: ClosedFormState = part(state, "state")?;
                Ok(Self { inner: <$law>::from_parts(&config, &state).py()? })
            }

            /// `(config_json, state_json)`.
            fn to_parts(&self) -> PyResult<(String, String)> {
                to_parts(&self.inner.config(), &self.inner.state())
            }

            /// `s − s*` of the last step (6,).
            #[getter]
            fn error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                out1(py, self.inner.error())
            }
            /// `e1 = L⁻¹ (s − s*)` of the last step (6,): `v = −λ e1`.
            #[getter]
            fn e1<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                out1(py, &self.inner.state().e1)
            }
            /// The gain value `λ` of the last step.
            #[getter]
            fn lambda_(&self) -> f64 {
                self.inner.lambda()
            }
            /// The gain.
            #[getter]
            fn gain(&self) -> PyResult<PyGain> {
                Ok(PyGain { inner: Gain::from_config(&self.inner.config()).py()? })
            }

            fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
                reduce(slf.as_any(), slf.borrow().to_parts()?)
            }

            fn __repr__(&self) -> String {
                format!("{}(gain={})", $name, self.inner.config().lambda_zero)
            }
        }
    };
}

two_half_d!(
    PyTwoHalfD,
    "TwoHalfD",
    TwoHalfD,
    "2½-D servoing [6.73]–[6.74] in closed form: `e = (x − x*, y − y*, log Z/Z*, θu)` of the object origin."
);
two_half_d!(
    PyTwoHalfDSecond,
    "TwoHalfDSecond",
    TwoHalfDSecond,
    "The second 2½-D law [6.75]–[6.76] in closed form: `e = (c* t_c, x − x*, y − y*, θu_z)`."
);
