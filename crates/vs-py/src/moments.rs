//! `visual_servoing.Moments` and `visual_servoing.moments`: image moments of a polygon or a point set.

use crate::conv::{In2, rows, with_gray_u8};
use crate::errors::IntoPyResult;
use numpy::IntoPyArray;
use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use vs_core::features::moments::{AlphaReference, Moments, Region};
use vs_core::intrinsics::Intrinsics;

/// The raw and centred moments (order ≤ 6) of a polygon (dense region) or of a set of points.
#[pyclass(module = "visual_servoing", name = "Moments", frozen)]
#[derive(Debug, Clone)]
pub struct PyMoments {
    pub inner: Moments,
    /// What the moments were computed from (for `vertices` and pickling).
    pub(crate) source: Source,
}

/// The input of a [`PyMoments`].
#[derive(Debug, Clone)]
pub(crate) enum Source {
    /// A polygon's vertices or a point set.
    Vertices(Vec<[f64; 2]>),
    /// An image region: the arguments of `moments.image`, pixels row by row.
    Image {
        pixels: Vec<u8>,
        height: usize,
        width: usize,
        threshold: Option<u8>,
        background: String,
        intrinsics: (f64, f64, f64, f64),
    },
}

impl PyMoments {
    /// Moments of `vertices` (`kind` `"polygon"` or `"points"`).
    pub fn build(vertices: Vec<[f64; 2]>, kind: &str) -> PyResult<Self> {
        let inner = Moments::from_xy(kind.parse().py()?, &vertices).py()?;
        Ok(Self { inner, source: Source::Vertices(vertices) })
    }

    /// `moments.image`'s moments (documented there).
    pub(crate) fn from_image(
        image: &Bound<'_, PyAny>,
        threshold: Option<u8>,
        intrinsics: (f64, f64, f64, f64),
        order: usize,
        background: &str,
    ) -> PyResult<Self> {
        let region = match threshold {
            Some(t) => Region::Threshold(t),
            None => Region::weighted(background).py()?,
        };
        let (px, py, u0, v0) = intrinsics;
        let cam = Intrinsics::new(px, py, u0, v0).py()?;
        with_gray_u8(image, "image", |view| {
            let inner = Moments::from_image(view, region, &cam, order).py()?;
            let pixels = view.rows().flatten().copied().collect();
            let (height, width) = (view.height(), view.width());
            let background = background.to_owned();
            Ok(Self { inner, source: Source::Image { pixels, height, width, threshold, background, intrinsics } })
        })
    }

    /// The vertices or points, none for an image region.
    pub(crate) fn vertex_rows(&self) -> &[[f64; 2]] {
        match &self.source {
            Source::Vertices(v) => v,
            Source::Image { .. } => &[],
        }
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

    /// Unpickles image moments (`moments.image`'s arguments).
    #[classmethod]
    #[pyo3(signature = (image, threshold, intrinsics, order, background))]
    fn _from_image(
        _cls: &Bound<'_, pyo3::types::PyType>,
        image: &Bound<'_, PyAny>,
        threshold: Option<u8>,
        intrinsics: (f64, f64, f64, f64),
        order: usize,
        background: &str,
    ) -> PyResult<Self> {
        Self::from_image(image, threshold, intrinsics, order, background)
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

    /// The vertices (or points) the moments were computed from, shape (n, 2); (0, 2) for an image region.
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let v = self.vertex_rows();
        Array2::from_shape_fn((v.len(), 2), |(i, j)| v[i][j]).into_pyarray(py)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        match &me.source {
            Source::Vertices(_) => {
                let args = (me.vertices(py), me.kind()).into_pyobject(py)?;
                Ok((slf.get_type().into_any(), args))
            }
            Source::Image { pixels, height, width, threshold, background, intrinsics } => {
                let image = numpy::PyArray1::from_slice(py, pixels).reshape([*height, *width])?;
                let args = (image, *threshold, *intrinsics, me.inner.order(), background.as_str()).into_pyobject(py)?;
                // A method bound to the class pickles by reference (`getattr(Moments, "_from_image")`).
                Ok((slf.get_type().getattr("_from_image")?, args))
            }
        }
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
    use vs_core::features::moments::{IMAGE_MOMENTS_ORDER, Region};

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

    /// The dense moments (`i + j ≤ order`) of a region of a `(h, w)` uint8 image, ViSP's
    /// `DENSE_FULL_OBJECT`: with a `threshold` the pixels brighter than it, each of weight 1; with
    /// `threshold=None` every pixel weighted by its intensity, `I/255` on a `"black"` background or
    /// `1 − I/255` on a `"white"` one. Each pixel is a sample of area `1/(px·py)` at its normalized
    /// coordinates; `intrinsics = (px, py, u0, v0)`.
    #[pyfunction]
    #[pyo3(signature = (image, threshold, intrinsics, order = IMAGE_MOMENTS_ORDER, background = Region::DEFAULT_BACKGROUND))]
    fn image(
        image: &Bound<'_, PyAny>,
        threshold: Option<u8>,
        intrinsics: (f64, f64, f64, f64),
        order: usize,
        background: &str,
    ) -> PyResult<PyMoments> {
        PyMoments::from_image(image, threshold, intrinsics, order, background)
    }
}
