//! The loops through rendered images: `simulate_photometric` (photometric servoing on a textured plane) and
//! `simulate_points_rendered` (IBVS on discs found as blobs). Conversion and error mapping only: the loops,
//! their checks and defaults are vs-sim's.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::conv::{In1, In2, out_flat, out_pose, out_poses, points3, pose as read_pose};
use crate::errors::IntoPyResult;
use crate::image::{camera, corners_in, gray_in, gray_out};
use crate::interrupt::signal_cancel;
use crate::sim::{Options, PyCamera, config, run_dict, set_status};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vs_core::features::luminance::DEFAULT_BORDER;
use vs_core::math::Vec6;
use vs_core::photometric::{MuSwitch, PhotometricConfig, VISP_PHOTOMETRIC_GAIN, VISP_PHOTOMETRIC_MU};
use vs_sim::photometric_loop::{PhotometricLoopConfig, simulate_photometric as sim_photometric};
use vs_sim::render::{DEFAULT_SAMPLES, RenderOptions, TexturedPlane};
use vs_sim::rendered_points::{
    DEFAULT_MATCH_DISTANCE, DEFAULT_RADIUS, DEFAULT_SEARCH_RADIUS, DotConfig, simulate_rendered_points,
};
use vs_sim::scenario;

/// ViSP's later `μ` as `(after, mu)` (the default of `mu_switch`).
fn visp_switch() -> Option<(u64, f64)> {
    let s = MuSwitch::visp();
    Some((s.after, s.mu))
}

/// Photometric servoing of a free-flying camera on a textured plane through rendered images (vs-sim's
/// `photometric_loop`); the loop runs without the GIL. Returns a dict of arrays (wrapped by
/// `visual_servoing.simulate_photometric`).
#[pyfunction]
#[pyo3(signature = (
    texture, corners, cMo, cdMo, intrinsics = None, size = None, *, interpolation = "bilinear",
    gain = VISP_PHOTOMETRIC_GAIN, mu = VISP_PHOTOMETRIC_MU, mu_switch = visp_switch(), hessian = "desired",
    border = DEFAULT_BORDER, depth = None, dt = scenario::DT, iterations = scenario::ITERATIONS, samples = 1,
    blur = 0.0, noise = 0.0, seed = 0, stop_mse = None
))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub fn simulate_photometric<'py>(
    py: Python<'py>,
    texture: &Bound<'py, PyAny>,
    corners: In2<'py>,
    cMo: In2<'py>,
    cdMo: In2<'py>,
    intrinsics: Option<(f64, f64, f64, f64)>,
    size: Option<(u32, u32)>,
    interpolation: &str,
    gain: f64,
    mu: f64,
    mu_switch: Option<(u64, f64)>,
    hessian: &str,
    border: usize,
    depth: Option<f64>,
    dt: f64,
    iterations: usize,
    samples: u32,
    blur: f64,
    noise: f64,
    seed: u64,
    stop_mse: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let plane =
        TexturedPlane::new(gray_in(texture, "texture")?, corners_in(&corners)?, interpolation.parse().py()?).py()?;
    let c_from_o = read_pose(&cMo, "cMo")?;
    let cd_from_o = read_pose(&cdMo, "cdMo")?;
    let sc = vs_sim::camera::Camera::scenario();
    let i = sc.intrinsics;
    let cam = camera(intrinsics.unwrap_or((i.px, i.py, i.u0, i.v0)), size.unwrap_or((sc.height, sc.width)), None)?;
    let (cancel, pending) = signal_cancel();
    let cfg = PhotometricLoopConfig {
        law: PhotometricConfig {
            gain,
            mu,
            source: hessian.parse().py()?,
            switch: mu_switch.map(|(after, mu)| MuSwitch { after, mu }),
        },
        border,
        depth,
        dt,
        iterations,
        camera: cam,
        render: RenderOptions { samples, blur_sigma: blur, noise_sigma: noise, seed, parallel: true },
        stop_mse,
        cancel,
    };
    let run = pending.result(py.detach(|| sim_photometric(&plane, &c_from_o, &cd_from_o, &cfg)))?.py()?;
    let d = PyDict::new(py);
    let n = run.len();
    let mut flat = Vec::with_capacity(n.saturating_mul(6));
    run.velocities.iter().for_each(|v: &Vec6| flat.extend_from_slice(v.as_slice()));
    d.set_item(intern!(py, "velocity"), out_flat(py, flat, n, 6)?)?;
    d.set_item(intern!(py, "error_norm"), PyArray1::from_vec(py, run.error_norm))?;
    d.set_item(intern!(py, "mse"), PyArray1::from_vec(py, run.mse))?;
    d.set_item(intern!(py, "cMo"), out_poses(py, &run.poses)?)?;
    d.set_item(intern!(py, "final_cMo"), out_pose(py, &run.final_pose))?;
    d.set_item(intern!(py, "initial_image"), gray_out(py, run.initial_image)?)?;
    d.set_item(intern!(py, "desired_image"), gray_out(py, run.desired_image)?)?;
    d.set_item(intern!(py, "final_image"), gray_out(py, run.final_image)?)?;
    d.set_item(intern!(py, "pixels"), run.pixels)?;
    d.set_item(intern!(py, "dt"), dt)?;
    set_status(&d, &run.status)?;
    Ok(d)
}

/// `(N·n)` pixel pairs as an `(N, n, 2)` array.
fn uv3<'py>(py: Python<'py>, uv: &[[f64; 2]], n: usize) -> PyResult<Bound<'py, PyAny>> {
    let rows = uv.len().checked_div(n).unwrap_or(0);
    let flat: Vec<f64> = uv.iter().flatten().copied().collect();
    Ok(out_flat(py, flat, rows, n.saturating_mul(2))?.reshape([rows, n, 2])?.into_any())
}

/// Image-based servoing on discs round `points` measured as blobs in rendered frames (vs-sim's
/// `rendered_points`); the loop runs without the GIL. Returns `simulate_points`'s dict plus the centroids,
/// the discs' ellipse centres and the images of their centres per iteration (wrapped by
/// `visual_servoing.simulate_points_rendered`).
#[pyfunction]
#[pyo3(signature = (
    points, cMo, cdMo, interaction = "current", gain = None, dt = scenario::DT, iterations = scenario::ITERATIONS, *,
    camera = None, model_intrinsics = None, depth_scale = 1.0, radius = DEFAULT_RADIUS, samples = DEFAULT_SAMPLES,
    blur = 0.0, noise = 0.0, seed = 0, search_radius = DEFAULT_SEARCH_RADIUS, match_distance = DEFAULT_MATCH_DISTANCE,
    stop_error = None, target_twist = None
))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub fn simulate_points_rendered<'py>(
    py: Python<'py>,
    points: In2<'py>,
    cMo: In2<'py>,
    cdMo: In2<'py>,
    interaction: &str,
    gain: Option<&Bound<'py, PyAny>>,
    dt: f64,
    iterations: usize,
    camera: Option<Bound<'py, PyCamera>>,
    model_intrinsics: Option<(f64, f64, f64, f64)>,
    depth_scale: f64,
    radius: f64,
    samples: u32,
    blur: f64,
    noise: f64,
    seed: u64,
    search_radius: usize,
    match_distance: f64,
    stop_error: Option<f64>,
    target_twist: Option<In1<'py>>,
) -> PyResult<Bound<'py, PyDict>> {
    let pts = points3(&points, "points")?;
    let c_from_o = read_pose(&cMo, "cMo")?;
    let cd_from_o = read_pose(&cdMo, "cdMo")?;
    let opts = Options {
        camera,
        model_intrinsics,
        depth_scale,
        noise: 0.0,
        quantize: false,
        seed,
        stop_error,
        target_twist,
        integration: "exponential",
        substeps: 1,
        secondary: None,
        occlusion: None,
    };
    let mut cfg = config("ibvs", interaction, gain, dt, iterations, opts)?;
    let defaults = DotConfig::default();
    let dots = DotConfig {
        radius,
        render: RenderOptions { samples, blur_sigma: blur, noise_sigma: noise, seed, parallel: true },
        search_radius,
        match_distance,
        ..defaults
    };
    let pending;
    (cfg.cancel, pending) = signal_cancel();
    let r = pending.result(py.detach(|| simulate_rendered_points(&pts, &c_from_o, &cd_from_o, &cfg, &dots)))?.py()?;
    let n = pts.len();
    let d = run_dict(py, r.run, n, interaction, dt)?;
    d.set_item(intern!(py, "law"), "ibvs")?;
    d.set_item(intern!(py, "centroids"), uv3(py, &r.centroids, n)?)?;
    d.set_item(intern!(py, "ellipse_centres"), uv3(py, &r.ellipse_centres, n)?)?;
    d.set_item(intern!(py, "centre_images"), uv3(py, &r.centre_images, n)?)?;
    let flat: Vec<f64> = r.desired_centroids.iter().flatten().copied().collect();
    d.set_item(intern!(py, "desired_centroids"), out_flat(py, flat, r.desired_centroids.len(), 2)?)?;
    Ok(d)
}
