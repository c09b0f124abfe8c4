//! `visual_servoing.interaction`: interaction matrices `L_s` of the features, as `(k, 6)` arrays.

use pyo3::prelude::*;

/// Interaction matrices `L_s` (`ṡ = L_s v`, `v = (v, ω)` the camera twist in the camera frame).
#[pymodule(submodule)]
pub mod interaction {
    use crate::conv::{In1, out2, vector};
    use crate::errors::{IntoPyResult, to_py};
    use numpy::PyArray2;
    use pyo3::prelude::*;
    use vs_core::features::point::Point;
    use vs_core::features::pose3d::{Point3d, ThetaU};
    use vs_core::math::Vec3;
    use vs_core::theta_u::RotationKind;

    /// `L` of a normalized image point `(x, y)` of depth `Z` [6.16], shape (2, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn point<'py>(py: Python<'py>, x: f64, y: f64, Z: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(out2(py, &Point::new(x, y, Z).py()?.interaction()))
    }

    /// `L` of `θu` [6.45]/[6.49], shape (3, 6); `kind` is `"cdRc"` (θu of c*Rc) or `"cRcd"` (θu of cRc*).
    #[pyfunction]
    #[pyo3(signature = (theta_u, kind = "cdRc"))]
    pub fn theta_u<'py>(py: Python<'py>, theta_u: In1<'py>, kind: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let kind = match kind {
            "cdRc" => RotationKind::CdRc,
            "cRcd" => RotationKind::CRcd,
            other => return Err(to_py(format!("kind must be \"cdRc\" or \"cRcd\", got {other:?}"))),
        };
        let tu: Vec3 = vector(&theta_u, "theta_u")?;
        Ok(out2(py, &ThetaU::from_theta_u(&tu, kind).py()?.interaction()))
    }

    /// `L` of a 3-D point `X` in the camera frame [6.51], shape (3, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn point_3d<'py>(py: Python<'py>, X: In1<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let p: Vec3 = vector(&X, "X")?;
        Ok(out2(py, &Point3d::new(&p).py()?.interaction()))
    }
}
