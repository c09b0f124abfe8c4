//! `visual_servoing.image`: grayscale images as `(H, W)` uint8 arrays, read and written as PGM/PNG, and
//! rendered by vs-sim's renderer (textured planes, polygons, discs, dots).
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::conv::{In2, pose, rows, with_gray_u8};
use crate::errors::{IntoPyResult, shape_error};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vs_core::math::Vec3;
use vs_sim::blob::{Blob, BlobConfig, BlobDetector, BlobTracker, Centroid, Connectivity, TrackerConfig};
use vs_sim::camera::Camera;
use vs_sim::image::GrayImage;
use vs_sim::render as vr;
use vs_sim::render::{Interpolation, RenderOptions, Renderer, Target, TexturedPlane};

/// Reads a `(H, W)` uint8 array named `name` into an image (one copy).
pub(crate) fn gray_in(ob: &Bound<'_, PyAny>, name: &'static str) -> PyResult<GrayImage> {
    with_gray_u8(ob, name, |view| {
        let (Ok(w), Ok(h)) = (u32::try_from(view.width()), u32::try_from(view.height())) else {
            return Err(shape_error(format!("{name}: {} × {} pixels is too large", view.height(), view.width())));
        };
        vs_sim::image::from_pixels(name, w, h, view.rows().flatten().copied().collect()).py()
    })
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

/// A blob detector's settings from `detect_blobs`' arguments; `None` is Rust's default.
#[allow(clippy::too_many_arguments)]
fn blob_config(
    threshold: Option<u8>,
    polarity: Option<&str>,
    min_area: Option<usize>,
    max_area: Option<usize>,
    connectivity: Option<u32>,
    centroid: Option<&str>,
    background: u8,
) -> PyResult<BlobConfig> {
    let d = BlobConfig::default();
    Ok(BlobConfig {
        threshold: threshold.unwrap_or(d.threshold),
        polarity: polarity.map_or(Ok(d.polarity), str::parse).py()?,
        min_area: min_area.unwrap_or(d.min_area),
        max_area: max_area.unwrap_or(d.max_area),
        connectivity: connectivity.map_or(Ok(d.connectivity), Connectivity::from_neighbours).py()?,
        centroid: centroid.map_or(Ok(d.centroid), |c| Centroid::parse(c, background)).py()?,
    })
}

/// Blobs as a dict of arrays: `centroid` (n, 2) `(u, v)`, `area` (n,), `mu` (n, 3) `(μ20, μ11, μ02)`,
/// `bbox` (n, 4) `(u_min, v_min, u_max, v_max)`, `touches_border` (n,).
fn blobs_out<'py>(py: Python<'py>, blobs: &[Blob]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = blobs.len();
    let flat = |f: &dyn Fn(&Blob) -> Vec<f64>, c: usize| {
        Array2::from_shape_vec((n, c), blobs.iter().flat_map(f).collect()).map_err(|e| shape_error(e.to_string()))
    };
    d.set_item("centroid", flat(&|b| b.centroid.to_vec(), 2)?.into_pyarray(py))?;
    d.set_item("mu", flat(&|b| b.mu.to_vec(), 3)?.into_pyarray(py))?;
    d.set_item("area", PyArray1::from_iter(py, blobs.iter().map(|b| b.area)))?;
    let bbox: Vec<usize> = blobs.iter().flat_map(|b| b.bbox).collect();
    d.set_item("bbox", Array2::from_shape_vec((n, 4), bbox).map_err(|e| shape_error(e.to_string()))?.into_pyarray(py))?;
    d.set_item("touches_border", PyArray1::from_iter(py, blobs.iter().map(|b| b.touches_border)))?;
    Ok(d)
}

/// Follows blobs from frame to frame (ViSP's dot trackers): each is searched for within `search_radius`
/// pixels of its last centroid; a lost blob or two that merge raise `TrackingError` and leave the blobs
/// where they were.
#[pyclass(module = "visual_servoing.image", name = "BlobTracker")]
pub struct PyBlobTracker {
    inner: BlobTracker,
}

#[pymethods]
impl PyBlobTracker {
    /// Tracks every blob of `image` (the detector's arguments as `detect_blobs`'); `search_radius` and
    /// `max_growth` (the area factor beyond which a blob has merged) default to Rust's.
    #[new]
    #[pyo3(signature = (image, threshold = None, polarity = None, min_area = None, max_area = None, connectivity = None, centroid = None, background = Centroid::DEFAULT_BACKGROUND, search_radius = None, max_growth = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        image: &Bound<'_, PyAny>,
        threshold: Option<u8>,
        polarity: Option<&str>,
        min_area: Option<usize>,
        max_area: Option<usize>,
        connectivity: Option<u32>,
        centroid: Option<&str>,
        background: u8,
        search_radius: Option<usize>,
        max_growth: Option<f64>,
    ) -> PyResult<Self> {
        let blob = blob_config(threshold, polarity, min_area, max_area, connectivity, centroid, background)?;
        let d = TrackerConfig::default();
        let config = TrackerConfig {
            blob,
            search_radius: search_radius.unwrap_or(d.search_radius),
            max_growth: max_growth.unwrap_or(d.max_growth),
        };
        let blobs = with_gray_u8(image, "image", |view| BlobDetector::new(blob).and_then(|mut d| d.detect(view)).py())?;
        Ok(Self { inner: BlobTracker::new(config, blobs).py()? })
    }

    /// Finds the blobs in the next `image`; returns them as `detect_blobs` does, in the tracker's order.
    fn track<'py>(&mut self, py: Python<'py>, image: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let inner = &mut self.inner;
        with_gray_u8(image, "image", |view| inner.track(view).map(|_| ()).py())?;
        blobs_out(py, &self.inner.blobs)
    }

    /// The blobs as last seen.
    #[getter]
    fn blobs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        blobs_out(py, &self.inner.blobs)
    }

    fn __len__(&self) -> usize {
        self.inner.blobs.len()
    }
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

    #[pymodule_export]
    use super::PyBlobTracker;

    /// The blobs of a `(H, W)` uint8 image: connected regions brighter than `threshold` (`polarity="dark"`:
    /// darker), of `min_area` to `max_area` pixels, 4- or 8-`connectivity`, with `centroid="binary"`
    /// (every pixel weighs 1, ViSP's `vpDot`) or `"intensity"` (weighted by the contrast to `background`,
    /// the component and its one-pixel ring: sub-pixel and unbiased on anti-aliased dots). Unset arguments
    /// take Rust's defaults (`BlobConfig::default()`). Returns a dict: `centroid` (n, 2) `(u, v)`, `area`
    /// (n,), `mu` (n, 3) `(μ20, μ11, μ02)` in pixels², `bbox` (n, 4), `touches_border` (n,).
    #[pyfunction]
    #[pyo3(signature = (image, threshold = None, polarity = None, min_area = None, max_area = None, connectivity = None, centroid = None, background = Centroid::DEFAULT_BACKGROUND))]
    #[allow(clippy::too_many_arguments)]
    fn detect_blobs<'py>(
        py: Python<'py>,
        image: &Bound<'py, PyAny>,
        threshold: Option<u8>,
        polarity: Option<&str>,
        min_area: Option<usize>,
        max_area: Option<usize>,
        connectivity: Option<u32>,
        centroid: Option<&str>,
        background: u8,
    ) -> PyResult<Bound<'py, PyDict>> {
        let config = blob_config(threshold, polarity, min_area, max_area, connectivity, centroid, background)?;
        let blobs =
            with_gray_u8(image, "image", |view| BlobDetector::new(config).and_then(|mut d| d.detect(view)).py())?;
        blobs_out(py, &blobs)
    }

    /// For each predicted pixel (m, 2) of a model point, the index of its blob among `centroids` (n, 2):
    /// each must be the other's nearest, within `max_distance` pixels, else `TrackingError` (no guess).
    #[pyfunction]
    fn match_blobs<'py>(
        py: Python<'py>,
        centroids: In2<'py>,
        predicted: In2<'py>,
        max_distance: f64,
    ) -> PyResult<Bound<'py, PyArray1<usize>>> {
        let (c, p) = (rows::<2>(&centroids, "centroids")?, rows::<2>(&predicted, "predicted")?);
        Ok(PyArray1::from_vec(py, vs_sim::blob::match_blobs(&c, &p, max_distance).py()?))
    }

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
