//! Pose estimation (vs_sim::pose_estimation) and hand-eye calibration (vs_sim::hand_eye): arrays in, dicts
//! of arrays out (wrapped by `visual_servoing.estimate_pose` & co. into small results).

use crate::conv::{In2, out_pose, pose as read_pose, poses_in, rows};
use crate::errors::{IntoPyResult, to_py};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vs_core::intrinsics::Intrinsics;
use vs_core::math::{Pose, Vec2, Vec3};
use vs_sim::hand_eye::{
    HandEyeOptions, HandEyeResiduals, calibrate_eye_in_hand as cal_in, calibrate_eye_to_hand as cal_to,
};
use vs_sim::pose_estimation::{
    Correspondences, LinearStart, PoseEstimate, PoseOptions, RansacOptions, estimate_pose_ransac, refine_pose as refine,
};

fn intrinsics(k: Option<In2<'_>>, intr: Option<(f64, f64, f64, f64)>) -> PyResult<Option<Intrinsics>> {
    match (k, intr) {
        (Some(_), Some(_)) => Err(to_py("give K or intrinsics, not both")),
        (Some(k), None) => Intrinsics::from_matrix(&crate::conv::matrix(&k, "K")?).py().map(Some),
        (None, Some((px, py, u0, v0))) => Intrinsics::new(px, py, u0, v0).py().map(Some),
        (None, None) => Ok(None),
    }
}

fn correspondences(p2: &In2<'_>, p3: &In2<'_>, cam: Option<Intrinsics>) -> PyResult<Correspondences> {
    let image: Vec<Vec2> = rows::<2>(p2, "points_2d")?.into_iter().map(Vec2::from).collect();
    let object: Vec<Vec3> = rows::<3>(p3, "points_3d")?.into_iter().map(Vec3::from).collect();
    match cam {
        Some(c) => Correspondences::pixels(&image, &object, &c).py(),
        None => Correspondences::normalized(&image, &object).py(),
    }
}

fn start_name(s: LinearStart) -> String {
    match s {
        LinearStart::Dlt => "dlt".into(),
        LinearStart::P3p => "p3p".into(),
        LinearStart::Posit => "posit".into(),
        LinearStart::Homography(i) => format!("homography{i}"),
        LinearStart::Given => "given".into(),
    }
}

fn estimate_dict<'py>(py: Python<'py>, e: &PoseEstimate) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("cMo", out_pose(py, &e.c_from_o))?;
    d.set_item("residual", e.residual)?;
    d.set_item("iterations", e.iterations)?;
    d.set_item("condition", e.condition)?;
    d.set_item("start", start_name(e.start))?;
    Ok(d)
}

/// `cMo` from n ≥ 4 correspondences `points_2d` (n, 2) ↔ `points_3d` (n, 3) (object frame): normalized
/// coordinates, or pixels with `K` (3, 3) or `intrinsics=(px, py, u0, v0)`. A linear start (DLT, P3P/POSIT,
/// or the plane's homography) refined by virtual visual servoing; coplanar points give both poses of the
/// planar ambiguity (`alternative`). With `ransac=threshold` (input units), RANSAC around it (seeded).
/// Releases the GIL.
#[pyfunction]
#[pyo3(signature = (
    points_2d, points_3d, K = None, *, intrinsics = None, ransac = None, seed = RansacOptions::DEFAULT.seed,
    max_trials = RansacOptions::DEFAULT.max_trials, confidence = RansacOptions::DEFAULT.confidence,
    min_inliers = RansacOptions::DEFAULT.min_inliers, max_iterations = PoseOptions::DEFAULT.max_iterations,
    tolerance = PoseOptions::DEFAULT.tolerance, coplanarity_tolerance = PoseOptions::DEFAULT.coplanarity_tolerance
))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub fn estimate_pose<'py>(
    py: Python<'py>,
    points_2d: In2<'py>,
    points_3d: In2<'py>,
    K: Option<In2<'py>>,
    intrinsics: Option<(f64, f64, f64, f64)>,
    ransac: Option<f64>,
    seed: u64,
    max_trials: usize,
    confidence: f64,
    min_inliers: usize,
    max_iterations: usize,
    tolerance: f64,
    coplanarity_tolerance: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let cam = self::intrinsics(K, intrinsics)?;
    let c = correspondences(&points_2d, &points_3d, cam)?;
    let opts = PoseOptions { max_iterations, tolerance, coplanarity_tolerance };
    match ransac {
        None => {
            let sol = py.detach(|| vs_sim::pose_estimation::estimate_pose(&c, &opts)).py()?;
            let d = estimate_dict(py, &sol.best)?;
            d.set_item("alternative", sol.alternative.as_ref().map(|a| estimate_dict(py, a)).transpose()?)?;
            d.set_item("coplanar", sol.coplanar)?;
            d.set_item("inliers", py.None())?;
            d.set_item("trials", py.None())?;
            Ok(d)
        }
        Some(threshold) => {
            let r = RansacOptions { threshold, max_trials, confidence, min_inliers, seed };
            let est = py.detach(|| estimate_pose_ransac(&c, &opts, &r)).py()?;
            let d = estimate_dict(py, &est.estimate)?;
            d.set_item("alternative", py.None())?;
            d.set_item("coplanar", c.planarity() <= coplanarity_tolerance)?;
            d.set_item("inliers", est.inliers.clone())?;
            d.set_item("trials", est.trials)?;
            Ok(d)
        }
    }
}

/// Refines `cMo` (4, 4) by virtual visual servoing on the correspondences (as `estimate_pose`).
#[pyfunction]
#[pyo3(signature = (
    points_2d, points_3d, cMo, K = None, *, intrinsics = None, max_iterations = PoseOptions::DEFAULT.max_iterations,
    tolerance = PoseOptions::DEFAULT.tolerance
))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub fn refine_pose<'py>(
    py: Python<'py>,
    points_2d: In2<'py>,
    points_3d: In2<'py>,
    cMo: In2<'py>,
    K: Option<In2<'py>>,
    intrinsics: Option<(f64, f64, f64, f64)>,
    max_iterations: usize,
    tolerance: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let cam = self::intrinsics(K, intrinsics)?;
    let c = correspondences(&points_2d, &points_3d, cam)?;
    let initial = read_pose(&cMo, "cMo")?;
    let opts = PoseOptions { max_iterations, tolerance, ..PoseOptions::default() };
    let e = py.detach(|| refine(&c, &initial, &opts)).py()?;
    estimate_dict(py, &e)
}

/// Reads the poses of a hand-eye calibration, runs `solve` without the GIL and returns its residuals and
/// the three named poses it gives as a dict.
fn hand_eye<'py, R: Send, E: crate::errors::Classified + Send>(
    py: Python<'py>,
    f_me: &Bound<'py, PyAny>,
    c_mo: &Bound<'py, PyAny>,
    o: HandEyeOptions,
    solve: impl FnOnce(&[Pose], &[Pose], &HandEyeOptions) -> Result<R, E> + Send,
    parts: impl FnOnce(&R) -> (&HandEyeResiduals, [(&'static str, &Pose); 3]),
) -> PyResult<Bound<'py, PyDict>> {
    let (f, c) = (poses_in(f_me, "fMe")?, poses_in(c_mo, "cMo")?);
    let r = py.detach(|| solve(&f, &c, &o)).py()?;
    let (res, poses) = parts(&r);
    let d = PyDict::new(py);
    d.set_item("translation_rms", res.translation_rms)?;
    d.set_item("rotation_rms", res.rotation_rms)?;
    d.set_item("iterations", res.iterations)?;
    for (name, p) in poses {
        d.set_item(name, out_pose(py, p))?;
    }
    Ok(d)
}

/// Eye-in-hand calibration: `eMc` and the target's `fMo` from robot poses `fMe` (N, 4, 4) and camera poses
/// `cMo` (N, 4, 4), N ≥ 3 with non-parallel rotation axes (Park–Martin, Tsai–Lenz, then Gauss–Newton).
#[pyfunction]
#[pyo3(signature = (
    fMe, cMo, *, max_iterations = HandEyeOptions::DEFAULT.max_iterations, tolerance = HandEyeOptions::DEFAULT.tolerance,
    degeneracy_tolerance = HandEyeOptions::DEFAULT.degeneracy_tolerance
))]
#[allow(non_snake_case)]
pub fn calibrate_eye_in_hand<'py>(
    py: Python<'py>,
    fMe: Bound<'py, PyAny>,
    cMo: Bound<'py, PyAny>,
    max_iterations: usize,
    tolerance: f64,
    degeneracy_tolerance: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let o = HandEyeOptions { max_iterations, tolerance, degeneracy_tolerance };
    hand_eye(py, &fMe, &cMo, o, cal_in, |r| {
        (&r.residuals, [("eMc", &r.e_from_c), ("fMo", &r.f_from_o), ("linear", &r.linear_e_from_c)])
    })
}

/// Eye-to-hand calibration: `fMc` (camera in the base) and the target's `eMo` on the tool from `fMe` and
/// `cMo` (N, 4, 4).
#[pyfunction]
#[pyo3(signature = (
    fMe, cMo, *, max_iterations = HandEyeOptions::DEFAULT.max_iterations, tolerance = HandEyeOptions::DEFAULT.tolerance,
    degeneracy_tolerance = HandEyeOptions::DEFAULT.degeneracy_tolerance
))]
#[allow(non_snake_case)]
pub fn calibrate_eye_to_hand<'py>(
    py: Python<'py>,
    fMe: Bound<'py, PyAny>,
    cMo: Bound<'py, PyAny>,
    max_iterations: usize,
    tolerance: f64,
    degeneracy_tolerance: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let o = HandEyeOptions { max_iterations, tolerance, degeneracy_tolerance };
    hand_eye(py, &fMe, &cMo, o, cal_to, |r| {
        (&r.residuals, [("fMc", &r.f_from_c), ("eMo", &r.e_from_o), ("linear", &r.linear_f_from_c)])
    })
}
