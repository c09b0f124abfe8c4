//! numpy in, numpy out: arrays of any float dtype and layout are converted once into fixed-size nalgebra
//! types, and results come back as C-ordered float64 arrays.

use crate::errors::to_py;
use nalgebra::{SMatrix, SVector};
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use vs_core::math::{Mat4, Pose, pose_from_matrix};

/// A 1-D array-like of length `N`.
pub type In1<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;
/// A 2-D array-like.
pub type In2<'py> = PyArrayLike2<'py, f64, AllowTypeChange>;

/// Reads a length-`N` vector named `name`.
pub fn vector<const N: usize>(a: &In1<'_>, name: &str) -> PyResult<SVector<f64, N>> {
    let view = a.as_array();
    if view.len() != N {
        return Err(to_py(format!("{name}: expected shape ({N},), got ({},)", view.len())));
    }
    Ok(SVector::<f64, N>::from_fn(|i, _| view[i]))
}

/// Reads an `R × C` matrix named `name`.
pub fn matrix<const R: usize, const C: usize>(a: &In2<'_>, name: &str) -> PyResult<SMatrix<f64, R, C>> {
    let view = a.as_array();
    if view.dim() != (R, C) {
        let (r, c) = view.dim();
        return Err(to_py(format!("{name}: expected shape ({R}, {C}), got ({r}, {c})")));
    }
    Ok(SMatrix::<f64, R, C>::from_fn(|i, j| view[(i, j)]))
}

/// Reads a 4×4 rigid transform named `name` (checked: rotation block, last row `[0 0 0 1]`).
pub fn pose(a: &In2<'_>, name: &'static str) -> PyResult<Pose> {
    let m: Mat4 = matrix(a, name)?;
    pose_from_matrix(name, &m).map_err(to_py)
}

/// A fixed-size matrix as a C-ordered `(R, C)` array.
pub fn out2<'py, const R: usize, const C: usize>(
    py: Python<'py>,
    m: &SMatrix<f64, R, C>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((R, C), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A fixed-size vector as a 1-D array.
pub fn out1<'py, const N: usize>(py: Python<'py>, v: &SVector<f64, N>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// A pose as a C-ordered 4×4 array.
pub fn out_pose<'py>(py: Python<'py>, p: &Pose) -> Bound<'py, PyArray2<f64>> {
    out2(py, &p.to_homogeneous())
}
