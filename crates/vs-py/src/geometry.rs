//! θu, rotations, poses, twist transforms and the SE(3) exponential.

use crate::conv::{In1, In2, matrix, out_pose, out1, out2, pose as read_pose, vector};
use crate::errors::IntoPyResult;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use vs_core::error::check_finite;
use vs_core::math::{Mat3, Vec3, Vec6, pose_from_parts, rotation_from_matrix};

/// θu of a 3×3 rotation matrix [6.44]; θ ∈ [0, π].
#[pyfunction]
#[allow(non_snake_case)]
pub fn theta_u<'py>(py: Python<'py>, R: In2<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let m: Mat3 = matrix(&R, "R")?;
    let rot = rotation_from_matrix("R", &m).py()?;
    Ok(out1(py, &vs_core::theta_u::theta_u(&rot)))
}

/// The rotation matrix of a θu vector (Rodrigues).
#[pyfunction]
pub fn rotation<'py>(py: Python<'py>, theta_u: In1<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let tu: Vec3 = vector(&theta_u, "theta_u")?;
    Ok(out2(py, vs_core::theta_u::try_rotation(&tu).py()?.matrix()))
}

/// The 4×4 pose of a translation `t` and a rotation `theta_u`.
#[pyfunction]
pub fn pose<'py>(py: Python<'py>, t: In1<'py>, theta_u: In1<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let t: Vec3 = vector(&t, "t")?;
    let tu: Vec3 = vector(&theta_u, "theta_u")?;
    check_finite("t", t.as_slice()).py()?;
    Ok(out_pose(py, &pose_from_parts(&t, &vs_core::theta_u::try_rotation(&tu).py()?)))
}

/// The skew matrix `[v]×`.
#[pyfunction]
pub fn skew<'py>(py: Python<'py>, v: In1<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let v: Vec3 = vector(&v, "v")?;
    Ok(out2(py, &vs_core::math::try_skew(&v).py()?))
}

/// The 6×6 velocity twist transform `aVb` of a pose `aMb` [6.6] (ViSP's vpVelocityTwistMatrix).
#[pyfunction]
#[allow(non_snake_case)]
pub fn twist_transform<'py>(py: Python<'py>, T: In2<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let p = read_pose(&T, "T")?;
    Ok(out2(py, &vs_core::twist::velocity_twist(&p)))
}

/// The displacement of a frame moving with the constant twist `v` (in that frame) for `dt`
/// (ViSP's vpExponentialMap::direct).
#[pyfunction]
#[pyo3(signature = (v, dt = 1.0))]
pub fn exp_se3<'py>(py: Python<'py>, v: In1<'py>, dt: f64) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let v: Vec6 = vector(&v, "v")?;
    Ok(out_pose(py, &vs_core::se3::try_exp_se3(&v, dt).py()?))
}

/// The twist that moves a frame by `M` in `dt` (principal logarithm; ViSP's vpExponentialMap::inverse).
#[pyfunction]
#[pyo3(signature = (M, dt = 1.0))]
#[allow(non_snake_case)]
pub fn log_se3<'py>(py: Python<'py>, M: In2<'py>, dt: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let p = read_pose(&M, "M")?;
    Ok(out1(py, &vs_core::se3::try_log_se3(&p, dt).py()?))
}
