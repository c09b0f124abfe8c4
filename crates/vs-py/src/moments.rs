//! `visual_servoing.Moments` and `visual_servoing.moments`: image moments of a polygon or a point set.

use crate::conv::{In2, rows};
use crate::errors::IntoPyResult;
use numpy::IntoPyArray;
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use vs_core::features::moments::{AlphaReference, Moments};

/// The raw and centred moments (order ≤ 6) of a polygon (dense region) or of a set of points.
#[pyclass(module = "visual_servoing", name = "Moments", frozen)]
#[derive(Debug, Clone)]
pub struct PyMoments {
    pub inner: Moments,
    pub(crate) vertices: Vec<[f64; 2]>,
}

impl PyMoments {
    /// Moments of `vertices` (`kind` `"polygon"` or `"points"`).
    pub fn build(vertices: Vec<[f64; 2]>, kind: &str) -> PyResult<Self> {
        let inner = Moments::from_xy(kind.parse().py()?, &vertices).py()?;
        Ok(Self { inner, vertices })
    }
}

#[pymethods]
impl PyMoments {
    /// The moments of a polygon's region (`kind="polygon"`, vertices (n, 2) in normalized coordinates, either
    /// order) or of a set of points (`kind="points"`).
    #[new]
    #[pyo3(signature = (vertices, kind = "polygon"))]
    fn new(vertices: In2<'_>, kind: &str) -> PyResult<Self> {
        Self::build(rows::<2>(&vertices, "vertices")?, kind)
    }

    /// The raw moment `m_ij` [6.36] (`i + j ≤ 6`).
    fn m(&self, i: usize, j: usize) -> PyResult<f64> {
        self.inner.moment(i, j).py()
    }

    /// The centred moment `μ_ij` [6.38] (`i + j ≤ 6`).
    fn mu(&self, i: usize, j: usize) -> PyResult<f64> {
        self.inner.centered_moment(i, j).py()
    }

    /// The area: `m00` for a polygon, `μ20 + μ02` for points (ViSP's convention).
    #[getter]
    fn area(&self) -> f64 {
        self.inner.area()
    }

    /// The centroid `(xg, yg)`, shape (2,).
    #[getter]
    fn centroid<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let c = self.inner.centroid();
        PyArray1::from_slice(py, &[c.x, c.y])
    }

    /// The orientation `α = ½ atan2(2μ11, μ20 − μ02) ∈ (−π/2, π/2]` [6.39].
    #[getter]
    fn alpha(&self) -> f64 {
        self.inner.alpha()
    }

    /// `α` in (−π, π], its ±π ambiguity resolved against a reference object (ViSP's `vpMomentAlpha`).
    fn alpha_with_reference(&self, reference: &PyMoments) -> f64 {
        self.inner.alpha_with_reference(&AlphaReference::from_moments(&reference.inner))
    }

    /// `"polygon"` or `"points"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind().name()
    }

    /// The vertices (or points) the moments were computed from, shape (n, 2).
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        Array2::from_shape_fn((self.vertices.len(), 2), |(i, j)| self.vertices[i][j]).into_pyarray(py)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let args = (me.vertices(py), me.kind()).into_pyobject(py)?;
        Ok((slf.get_type().into_any(), args))
    }

    fn __repr__(&self) -> String {
        let c = self.inner.centroid();
        format!("Moments(kind={:?}, area={}, centroid=({}, {}))", self.kind(), self.inner.area(), c.x, c.y)
    }
}

/// Image moments of polygons and point sets.
#[pymodule(submodule)]
pub mod moments {
    use super::PyMoments;
    use crate::conv::{In2, rows};
    use pyo3::prelude::*;

    /// The moments of the region bounded by a polygon, vertices (n, 2) in normalized coordinates.
    #[pyfunction]
    fn polygon(vertices: In2<'_>) -> PyResult<PyMoments> {
        PyMoments::build(rows::<2>(&vertices, "vertices")?, "polygon")
    }

    /// The moments of a set of points (n, 2): `m_ij = Σ x^i y^j`.
    #[pyfunction]
    fn points(points: In2<'_>) -> PyResult<PyMoments> {
        PyMoments::build(rows::<2>(&points, "points")?, "points")
    }
}
