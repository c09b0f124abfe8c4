//! `visual_servoing.interaction.luminance` (through `_vs.luminance`), `visual_servoing.PhotometricServo`
//! and `visual_servoing.LuminanceBasis`: numpy ↔ vs-core's luminance, photometric law and vs-sim's bases.

use crate::conv::{In1, In2, contiguous, out_rows6};
use crate::errors::{IntoPyResult, shape_error};
use crate::parts::{part, reduce, to_parts};
use numpy::ndarray::ArrayView2;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::borrow::Cow;
use vs_core::features::luminance::{DEFAULT_BORDER, Depth, Luminance};
use vs_core::image::ImageView;
use vs_core::intrinsics::Intrinsics;
use vs_core::photometric::{
    MuSwitch, PhotometricConfig, PhotometricServo, PhotometricState, VISP_PHOTOMETRIC_GAIN, VISP_PHOTOMETRIC_MU,
};
use vs_sim::basis::Basis;

/// A 2-D view's pixels row-major (borrowed when C-contiguous) with its `(width, height)`.
fn pixels<'a>(view: &ArrayView2<'a, f64>) -> (Cow<'a, [f64]>, usize, usize) {
    let (h, w) = view.dim();
    (contiguous(*view), w, h)
}

/// A 2-D array named `name` as rows of 6.
fn rows6(a: &In2<'_>, name: &str) -> PyResult<Vec<[f64; 6]>> {
    crate::conv::rows::<6>(a, name)
}

/// `(s, L)` as numpy arrays.
type SAndL<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// `(s, L)` of the luminance of `image` ((h, w), any real dtype, read as float64: integers exactly) inside
/// `border`, with depth `Z` (a float or an (h, w) map) and `intrinsics = (px, py, u0, v0)`.
#[pyfunction]
#[pyo3(signature = (image, Z, intrinsics, border = DEFAULT_BORDER))]
#[allow(non_snake_case)]
pub fn luminance<'py>(
    py: Python<'py>,
    image: In2<'py>,
    Z: &Bound<'py, PyAny>,
    intrinsics: (f64, f64, f64, f64),
    border: usize,
) -> PyResult<SAndL<'py>> {
    let (px, py_, u0, v0) = intrinsics;
    let lum = Luminance::new(Intrinsics::new(px, py_, u0, v0).py()?, border).py()?;
    let view = image.view("image")?;
    let (data, w, h) = pixels(&view);
    let image = ImageView::new(&data, w, h).py()?;
    let n = lum.len(&image).py()?;
    let (mut s, mut l) = (vec![0.0; n], vec![[0.0; 6]; n]);
    if let Ok(z) = Z.extract::<f64>() {
        lum.write(&image, Depth::Constant(z), &mut s, &mut l).py()?;
    } else {
        let map: In2<'_> = Z.extract()?;
        if !map.is_readable() {
            return Err(shape_error("Z: expected a float or an (h, w) depth map"));
        }
        let zv = map.view("Z")?;
        let (zd, zw, zh) = pixels(&zv);
        lum.write(&image, Depth::Map(ImageView::new(&zd, zw, zh).py()?), &mut s, &mut l).py()?;
    }
    Ok((PyArray1::from_vec(py, s), out_rows6(py, &l)))
}

/// The photometric law `v = −λ (H + μ diag H)⁻¹ Lᵀ W e` (Collewet & Marchand).
#[pyclass(module = "visual_servoing", name = "PhotometricServo")]
#[derive(Debug, Clone)]
pub struct PyPhotometricServo {
    inner: PhotometricServo,
}

#[pymethods]
impl PyPhotometricServo {
    /// `gain` λ, `mu` μ, `source` `"desired"` (H of the first step's rows, kept: pass `L*` every step, as
    /// ViSP's example) or `"current"`, `mu_switch` `(after, mu)`: steps after `after` use that μ (`None`:
    /// never). The defaults are ViSP's photometric example: λ = 30, μ = 0.01, then 0.0001 after 89 steps.
    #[new]
    #[pyo3(signature = (gain = VISP_PHOTOMETRIC_GAIN, mu = VISP_PHOTOMETRIC_MU, source = "desired",
                        mu_switch = Some((MuSwitch::visp().after, MuSwitch::visp().mu))))]
    fn new(gain: f64, mu: f64, source: &str, mu_switch: Option<(u64, f64)>) -> PyResult<Self> {
        let config = PhotometricConfig {
            gain,
            mu,
            source: source.parse().py()?,
            switch: mu_switch.map(|(after, mu)| MuSwitch { after, mu }),
        };
        Ok(Self { inner: PhotometricServo::from_config(&config).py()? })
    }

    /// One step from `L` (n, 6), `e = s − s*` (n,) and optional `weights` (n,, ≥ 0): `v` (6,).
    #[pyo3(signature = (L, e, weights = None))]
    #[allow(non_snake_case)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        L: In2<'py>,
        e: In1<'py>,
        weights: Option<In1<'py>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let l = rows6(&L, "L")?;
        let e = crate::conv::vec_any(&e, "e")?;
        let w = weights.map(|w| crate::conv::vec_any(&w, "weights")).transpose()?;
        let v = self.inner.step(&l, &e, w.as_deref()).py()?;
        Ok(PyArray1::from_slice(py, v.as_slice()))
    }

    /// The last step: `iteration`, `rows`, `cost` (Σ w e²), `mu`, `method`, `rank`, `condition`, `velocity`.
    #[getter]
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = self.inner.diagnostics();
        let out = PyDict::new(py);
        out.set_item("iteration", d.iteration)?;
        out.set_item("rows", d.rows)?;
        out.set_item("cost", d.cost)?;
        out.set_item("mu", d.mu)?;
        out.set_item("method", d.method.name())?;
        out.set_item("rank", d.rank)?;
        out.set_item("condition", d.condition)?;
        out.set_item("velocity", PyArray1::from_slice(py, d.velocity.as_slice()))?;
        Ok(out)
    }

    /// Forgets the kept H and the step count.
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// The servo that continues from `PhotometricServo.to_parts()`.
    #[staticmethod]
    fn from_parts(config: &str, state: &str) -> PyResult<Self> {
        let (config, state): (PhotometricConfig, PhotometricState) = (part(config, "config")?, part(state, "state")?);
        Ok(Self { inner: PhotometricServo::from_parts(&config, &state).py()? })
    }

    /// `(config_json, state_json)`.
    fn to_parts(&self) -> PyResult<(String, String)> {
        to_parts(&self.inner.config(), &self.inner.state())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        reduce(slf.as_any(), slf.borrow().to_parts()?)
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        let switch = c.switch.map_or("None".to_string(), |s| format!("({}, {})", s.after, s.mu));
        format!("PhotometricServo(gain={}, mu={}, source={:?}, mu_switch={switch})", c.gain, c.mu, c.source.name())
    }
}

/// A linear basis of compressed luminance: PCA of samples, or the DCT block.
#[pyclass(module = "visual_servoing", name = "LuminanceBasis", frozen)]
#[derive(Debug, Clone)]
pub struct PyLuminanceBasis {
    inner: Basis,
}

#[pymethods]
impl PyLuminanceBasis {
    /// The `k` principal components of `samples` (m, n): each row the luminance `s` of an image around
    /// the desired pose.
    #[staticmethod]
    fn pca(samples: In2<'_>, k: usize) -> PyResult<Self> {
        let v = samples.view("samples")?;
        let n = v.ncols();
        let (data, _, _) = pixels(&v);
        Ok(Self { inner: Basis::pca(&data, n, k).py()? })
    }

    /// The orthonormal DCT-II `k × k` low-frequency block of a `rows × cols` region (coefficient `(p, q)`,
    /// `p` vertical, at index `p k + q`).
    #[staticmethod]
    fn dct(rows: usize, cols: usize, k: usize) -> PyResult<Self> {
        Ok(Self { inner: Basis::dct(rows, cols, k).py()? })
    }

    /// `c = Uᵀ (s − s̄)` (k,) of `s` (n,).
    fn coefficients<'py>(&self, py: Python<'py>, s: In1<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let s = crate::conv::vec_any(&s, "s")?;
        let mut c = vec![0.0; self.inner.dim()];
        self.inner.view().py()?.coefficients(&s, &mut c).py()?;
        Ok(PyArray1::from_vec(py, c))
    }

    /// `L_c = Uᵀ L_s` (k, 6) of `L` (n, 6).
    #[allow(non_snake_case)]
    fn interaction<'py>(&self, py: Python<'py>, L: In2<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let l = rows6(&L, "L")?;
        let mut l_c = vec![[0.0; 6]; self.inner.dim()];
        self.inner.view().py()?.interaction(&l, &mut l_c).py()?;
        Ok(out_rows6(py, &l_c))
    }

    /// The basis vectors as rows (k, n).
    #[getter]
    fn vectors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        crate::conv::out_flat(py, self.inner.vectors().to_vec(), self.inner.dim(), self.inner.len())
    }

    /// The mean (n,) (zeros for the DCT).
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        match self.inner.mean() {
            Some(m) => PyArray1::from_slice(py, m),
            None => PyArray1::from_vec(py, vec![0.0; self.inner.len()]),
        }
    }

    /// The singular values of the centred samples, decreasing (PCA; empty for the DCT).
    #[getter]
    fn singular_values<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.singular_values())
    }

    fn __len__(&self) -> usize {
        self.inner.dim()
    }

    fn __repr__(&self) -> String {
        format!("LuminanceBasis(k={}, n={})", self.inner.dim(), self.inner.len())
    }
}
