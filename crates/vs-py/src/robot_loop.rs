//! `simulate_robot`: vs_sim's closed loop on a URDF robot, eye-in-hand or eye-to-hand with one or several
//! cameras. The loop runs without the GIL.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::conv::{In1, In2, out_flat, out_poses, points3, pose as read_pose, poses_in, vec_any};
use crate::errors::{IntoPyResult, to_py};
use crate::interrupt::signal_cancel;
use crate::projection::PyScene;
use crate::robot::PyRobot;
use crate::sim::{PyCamera, controller_model, occlusion, set_status};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use vs_core::math::Pose;
use vs_core::robot::JointInversion;
use vs_sim::CameraMount;
use vs_sim::camera::PixelNoise;
use vs_sim::robot_loop::{Goal, RobotConfig, RobotConfiguration, Setup, simulate_robot as sim_robot};
use vs_sim::scenario;

/// Reads one pose (4, 4) or several (n, 4, 4) / a list of 4×4.
fn one_or_many(a: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Vec<Pose>> {
    if let Ok(m) = a.extract::<In2<'_>>()
        && m.is_readable()
    {
        return Ok(vec![read_pose(&m, name)?]);
    }
    poses_in(a, name)
}

/// The joint-space servo `q̇ = −λ J⁺(s − s*)` (vs-core's `JointServo`) on `robot` from `q0` to the image of
/// `points` (n, 3) at `q_star` (or seen from `cdMo`): eye-in-hand with `eMc` (default: the robot's camera
/// mount) and the object at `fMo` in the base frame, or eye-to-hand with `fMc` (one (4, 4) pose or several
/// (m, 4, 4), their features stacked) and the object at `eMo` on the tool. Returns a dict of arrays
/// (wrapped by `visual_servoing.simulate_robot`).
#[pyfunction]
#[pyo3(signature = (
    robot, points, q0, q_star = None, *, eMc = None, fMc = None, eMo = None, fMo = None, gain = None,
    dt = scenario::DT, iterations = scenario::ITERATIONS, camera = None, stop_error = None, interaction = "current",
    inversion = "pinv", damping = None, configuration = None, cdMo = None, noise = 0.0, quantize = false,
    seed = 0, model_intrinsics = None, depth_scale = 1.0, scene = None
))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub fn simulate_robot<'py>(
    py: Python<'py>,
    robot: PyRef<'py, PyRobot>,
    points: In2<'py>,
    q0: In1<'py>,
    q_star: Option<In1<'py>>,
    eMc: Option<In2<'py>>,
    fMc: Option<Bound<'py, PyAny>>,
    eMo: Option<In2<'py>>,
    fMo: Option<In2<'py>>,
    gain: Option<&Bound<'py, PyAny>>,
    dt: f64,
    iterations: usize,
    camera: Option<Bound<'py, PyCamera>>,
    stop_error: Option<f64>,
    interaction: &str,
    inversion: &str,
    damping: Option<f64>,
    configuration: Option<&str>,
    cdMo: Option<In2<'py>>,
    noise: f64,
    quantize: bool,
    seed: u64,
    model_intrinsics: Option<(f64, f64, f64, f64)>,
    depth_scale: f64,
    scene: Option<PyRef<'py, PyScene>>,
) -> PyResult<Bound<'py, PyDict>> {
    let pts = points3(&points, "points")?;
    let q0 = vec_any(&q0, "q0")?;
    // A snapshot of the model: another thread may change the robot (its camera) while this run is detached.
    let chain = robot.chain();
    let dof = chain.dof();
    let goal = match (q_star, cdMo) {
        (Some(q), None) => Goal::Joints(vec_any(&q, "q")?),
        (None, Some(m)) => Goal::CameraPose(read_pose(&m, "cdMo")?),
        (Some(_), Some(_)) => return Err(to_py("give q_star or cdMo, not both")),
        (None, None) => return Err(to_py("give the goal: q_star (joint positions) or cdMo (the desired camera pose)")),
    };
    for (name, q) in [("q0", Some(&q0)), ("q_star", if let Goal::Joints(q) = &goal { Some(q) } else { None })] {
        if let Some(q) = q
            && q.len() != dof
        {
            return Err(crate::errors::shape_error(format!(
                "{name}: expected shape ({dof},) for a robot of {dof} joints, got ({},)",
                q.len()
            )));
        }
    }
    let setup = match (eMc, fMc) {
        (Some(_), Some(_)) => return Err(to_py("give eMc (eye-in-hand) or fMc (eye-to-hand), not both")),
        (Some(e), None) => eye_in_hand(read_pose(&e, "eMc")?, fMo, eMo.is_some())?,
        (None, Some(f)) => eye_to_hand(one_or_many(&f, "fMc")?, eMo, fMo.is_some())?,
        (None, None) => match chain.camera() {
            Some(CameraMount::OnTip { e_from_c }) => eye_in_hand(*e_from_c, fMo, eMo.is_some())?,
            Some(CameraMount::Fixed { f_from_c }) => eye_to_hand(vec![*f_from_c], eMo, fMo.is_some())?,
            None => return Err(to_py("give eMc (eye-in-hand) or fMc (eye-to-hand), or mount a camera on the robot")),
        },
    };
    let (cancel, pending) = signal_cancel();
    let cfg = RobotConfig {
        gain: crate::control::PyGain::from_option(gain)?,
        dt,
        iterations,
        camera: camera.map_or_else(vs_sim::camera::Camera::scenario, |c| c.get().inner),
        stop_error,
        interaction: interaction.parse().py()?,
        inversion: JointInversion::from_name(inversion, damping).py()?,
        configuration: configuration.map(RobotConfiguration::parse).transpose().py()?,
        model: controller_model(model_intrinsics, depth_scale)?,
        noise: PixelNoise { sigma: noise, quantize },
        seed,
        occlusion: occlusion(scene),
        cancel,
    };
    let cameras = setup.cameras();
    drop(robot);
    let run = pending.result(py.detach(|| sim_robot(&chain, &setup, &pts, &q0, &goal, &cfg)))?.py()?;

    let n = run.len();
    let d = PyDict::new(py);
    d.set_item("q", out_flat(py, run.q.clone(), n, dof)?)?;
    d.set_item("qdot", out_flat(py, run.qdot.clone(), n, dof)?)?;
    d.set_item("clamped", out_flat(py, run.clamped.clone(), n, dof)?)?;
    d.set_item("features", out_flat(py, run.features.clone(), n, run.dim)?)?;
    d.set_item("error", out_flat(py, run.errors.clone(), n, run.dim)?)?;
    d.set_item("desired", PyArray1::from_slice(py, &run.desired))?;
    let poses = out_poses(py, &run.c_from_o)?;
    d.set_item("cMo", poses.reshape([n, cameras, 4, 4])?)?;
    let visible = out_flat(py, run.visible.clone(), n, pts.len().saturating_mul(cameras))?;
    d.set_item("visible", visible.reshape([n, cameras, pts.len()])?)?;
    d.set_item("rank", PyArray1::from_vec(py, run.rank.iter().map(|&r| r as i64).collect()))?;
    d.set_item("gain", PyArray1::from_slice(py, &run.lambda))?;
    let v: Vec<f64> = run.camera_velocity.iter().flat_map(|v| v.iter().copied()).collect();
    d.set_item("camera_velocity", out_flat(py, v, run.camera_velocity.len(), 6)?)?;
    d.set_item("limits_kept", run.limits_kept)?;
    d.set_item("final_q", PyArray1::from_slice(py, &run.final_q))?;
    set_status(&d, &run.status)?;
    d.set_item("setup", setup.name())?;
    d.set_item("configuration", cfg.configuration.unwrap_or(RobotConfiguration::default_for(&setup)).name())?;
    d.set_item("cameras", cameras)?;
    d.set_item("dt", dt)?;
    Ok(d)
}

fn eye_in_hand(e_from_c: Pose, f_mo: Option<In2<'_>>, has_e_mo: bool) -> PyResult<Setup> {
    if has_e_mo {
        return Err(to_py("eye-in-hand: the object is fixed in the base frame, give fMo (not eMo)"));
    }
    let f = f_mo.ok_or_else(|| to_py("eye-in-hand needs fMo, the object's pose in the base frame"))?;
    Ok(Setup::EyeInHand { e_from_c, f_from_o: read_pose(&f, "fMo")? })
}

fn eye_to_hand(f_from_c: Vec<Pose>, e_mo: Option<In2<'_>>, has_f_mo: bool) -> PyResult<Setup> {
    if has_f_mo {
        return Err(to_py("eye-to-hand: the object is carried by the tool, give eMo (not fMo)"));
    }
    let e = e_mo.ok_or_else(|| to_py("eye-to-hand needs eMo, the object's pose on the tool"))?;
    Ok(Setup::EyeToHand { f_from_c, e_from_o: read_pose(&e, "eMo")? })
}
