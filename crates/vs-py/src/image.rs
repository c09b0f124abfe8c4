//! `visual_servoing.image`: grayscale images as `(H, W)` uint8 arrays, read and written as PGM/PNG, and
//! rendered by vs-sim's renderer (textured planes, polygons, discs, dots).
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::conv::{In2, pose, rows};
use crate::errors::{IntoPyResult, shape_error};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray2, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use vs_core::math::Vec3;
use vs_sim::camera::Camera;
use vs_sim::image::GrayImage;
use vs_sim::render as vr;
use vs_sim::render::{Interpolation, RenderOptions, Renderer, Target, TexturedPlane};

/// Reads a `(H, W)` uint8 array named `name` into an image (one copy).
pub(crate) fn gray_in(ob: &Bound<'_, PyAny>, name: &'static str) -> PyResult<GrayImage> {
    let Ok(a) = ob.extract::<PyReadonlyArray2<'_, u8>>() else {
        let what = match ob.cast::<PyUntypedArray>() {
            Ok(arr) => format!("an array of shape {:?} and dtype {}", arr.shape(), arr.dtype()),
            Err(_) => format!("a {}", ob.get_type().name().map_or_else(|_| "?".into(), |n| n.to_string())),
        };
        return Err(shape_error(format!("{name}: expected a (height, width) uint8 array, got {what}")));
    };
    let view = a.as_array();
    let (h, w) = view.dim();
    let (Ok(w32), Ok(h32)) = (u32::try_from(w), u32::try_from(h)) else {
        return Err(shape_error(format!("{name}: {h} × {w} pixels is too large")));
    };
    vs_sim::image::from_pixels(name, w32, h32, view.iter().copied().collect()).py()
}

/// The image as a `(H, W)` uint8 array (no copy of the pixels).
pub(crate) fn gray_out<'py>(py: Python<'py>, image: GrayImage) -> PyResult<Bound<'py, PyArray2<u8>>> {
    let (w, h) = (image.width() as usize, image.height() as usize);
    let a = Array2::from_shape_vec((h, w), image.into_raw()).map_err(|e| shape_error(e.to_string()))?;
    Ok(a.into_pyarray(py))
}

/// The camera of `intrinsics = (px, py, u0, v0)` and `size = (height, width)`, with `distortion = (k_ud,
/// k_du)` if given.
pub(crate) fn camera(
    intrinsics: (f64, f64, f64, f64),
    size: (u32, u32),
    distortion: Option<(f64, f64)>,
) -> PyResult<Camera> {
    let (px, py, u0, v0) = intrinsics;
    let cam = Camera::new(px, py, u0, v0, size.1, size.0).py()?;
    match distortion {
        Some((k_ud, k_du)) => cam.with_distortion(k_ud, k_du).py(),
        None => Ok(cam),
    }
}

pub(crate) fn corners_in(corners: &In2<'_>) -> PyResult<[Vec3; 4]> {
    let c = rows::<3>(corners, "corners")?;
    <[[f64; 3]; 4]>::try_from(c.as_slice())
        .map(|a| a.map(Vec3::from))
        .map_err(|_| shape_error(format!("corners: expected shape (4, 3), got ({}, 3)", c.len())))
}

/// A target of `visual_servoing.image.render`: a textured plane, a polygon, a disc or a dot.
#[pyclass(module = "visual_servoing.image", name = "Target", frozen)]
#[derive(Debug, Clone)]
pub struct PyTarget {
    inner: Target,
}

#[pymethods]
impl PyTarget {
    /// `"plane"`, `"polygon"`, `"disc"` or `"dot"`.
    #[getter]
    fn kind(&self) -> &'static str {
        match self.inner {
            Target::Plane(_) => "plane",
            Target::Polygon(_) => "polygon",
            Target::Disc(_) => "disc",
            Target::Dot(_) => "dot",
        }
    }

    fn __repr__(&self) -> String {
        format!("Target({:?})", self.kind())
    }
}

/// Grayscale images: reading, writing and rendering.
#[pymodule(submodule)]
pub mod image {
    use super::*;

    #[pymodule_export]
    use super::PyTarget;

    /// Samples per side of an edge pixel by default.
    #[pymodule_export]
    const DEFAULT_SAMPLES: u32 = vr::DEFAULT_SAMPLES;

    /// Reads a PGM or PNG file as a (H, W) uint8 array (colour converted to luma).
    #[pyfunction]
    fn read<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Bound<'py, PyArray2<u8>>> {
        gray_out(py, vs_sim::image::read(path).py()?)
    }

    /// Writes a (H, W) uint8 array as binary PGM (`.pgm`) or PNG (`.png`).
    #[pyfunction]
    fn write(path: std::path::PathBuf, image: &Bound<'_, PyAny>) -> PyResult<()> {
        vs_sim::image::write(path, &gray_in(image, "image")?).py()
    }

    /// A textured plane: `texture` (H, W) uint8 on `corners` (4, 3), the texture's top-left, top-right,
    /// bottom-right and bottom-left in the object frame (a parallelogram).
    #[pyfunction]
    #[pyo3(signature = (texture, corners, interpolation = Interpolation::DEFAULT.name()))]
    fn plane(texture: &Bound<'_, PyAny>, corners: In2<'_>, interpolation: &str) -> PyResult<PyTarget> {
        let p = TexturedPlane::new(gray_in(texture, "texture")?, corners_in(&corners)?, interpolation.parse().py()?)
            .py()?;
        Ok(PyTarget { inner: p.into() })
    }

    /// A filled planar polygon, `vertices` (n, 3) in the object frame, of grey level `value`.
    #[pyfunction]
    fn polygon(vertices: In2<'_>, value: u8) -> PyResult<PyTarget> {
        let v: Vec<Vec3> = rows::<3>(&vertices, "vertices")?.into_iter().map(Vec3::from).collect();
        Ok(PyTarget { inner: vr::Polygon::new(&v, value).py()?.into() })
    }

    /// A filled disc of `centre` (3,), `normal` (3,) and `radius` (metres), grey level `value`.
    #[pyfunction]
    fn disc(centre: [f64; 3], normal: [f64; 3], radius: f64, value: u8) -> PyResult<PyTarget> {
        let d = vr::Disc::new(&Vec3::from(centre), &Vec3::from(normal), radius, value).py()?;
        Ok(PyTarget { inner: d.into() })
    }

    /// A dot: a disc of `radius` pixels round the image of `centre` (3,), grey level `value`.
    #[pyfunction]
    fn dot(centre: [f64; 3], radius: f64, value: u8) -> PyResult<PyTarget> {
        Ok(PyTarget { inner: vr::Dot::new(&Vec3::from(centre), radius, value).py()?.into() })
    }

    /// One textured plane as ViSP's `vpImageSimulator` renders it (no anti-aliasing, background 0):
    /// a (height, width) uint8 array.
    #[pyfunction]
    #[pyo3(signature = (texture, corners, cMo, intrinsics, size, interpolation = Interpolation::DEFAULT.name()))]
    #[allow(non_snake_case)]
    fn render_plane<'py>(
        py: Python<'py>,
        texture: &Bound<'py, PyAny>,
        corners: In2<'py>,
        cMo: In2<'py>,
        intrinsics: (f64, f64, f64, f64),
        size: (u32, u32),
        interpolation: &str,
    ) -> PyResult<Bound<'py, PyArray2<u8>>> {
        let p = TexturedPlane::new(gray_in(texture, "texture")?, corners_in(&corners)?, interpolation.parse().py()?)
            .py()?;
        let c_from_o = pose(&cMo, "cMo")?;
        let cam = camera(intrinsics, size, None)?;
        let img = py.detach(|| vr::render_plane(&p, &cam, &c_from_o)).py()?;
        gray_out(py, img)
    }

    /// Renders `targets` (object frame) seen from `cMo`: nearest target per pixel, anti-aliased edges
    /// (`samples` per side, 1 for none), optional blur (σ pixels), seeded noise (σ grey levels) and radial
    /// distortion `(k_ud, k_du)`. A (height, width) uint8 array.
    #[pyfunction]
    #[pyo3(signature = (targets, cMo, intrinsics, size, *, samples = vr::DEFAULT_SAMPLES, blur = 0.0,
                        noise = 0.0, seed = 0, distortion = None))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn render<'py>(
        py: Python<'py>,
        targets: Vec<PyRef<'py, PyTarget>>,
        cMo: In2<'py>,
        intrinsics: (f64, f64, f64, f64),
        size: (u32, u32),
        samples: u32,
        blur: f64,
        noise: f64,
        seed: u64,
        distortion: Option<(f64, f64)>,
    ) -> PyResult<Bound<'py, PyArray2<u8>>> {
        let c_from_o = pose(&cMo, "cMo")?;
        let cam = camera(intrinsics, size, distortion)?;
        let options = RenderOptions { samples, blur_sigma: blur, noise_sigma: noise, seed, parallel: true };
        let targets: Vec<Target> = targets.iter().map(|t| t.inner.clone()).collect();
        let img = py.detach(|| Renderer::new(cam, options)?.render_image(&targets, &c_from_o)).py()?;
        gray_out(py, img)
    }
}
