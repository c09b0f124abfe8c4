//! The closed loop for a free-flying camera servoing on the points of an object: image-based (current,
//! desired or mean interaction), both position-based laws and both 2½-D laws, with camera-model errors,
//! pixel noise and a moving target. Frames and integration follow the scenario: `cMo(k+1) =
//! exp(v_c dt)⁻¹ · cMo(k) · exp(v_o dt)` (ViSP's `vpSimulatorCamera`, plus the target's own screw `v_o`).

use crate::camera::{Camera, PixelNoise, add_noise};
use crate::error::{Error, Result};
use nalgebra::Point3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use vs_core::diagnostics::Diagnostics;
use vs_core::features::Select;
use vs_core::features::point::Point;
use vs_core::gain::Gain;
use vs_core::intrinsics::Intrinsics;
use vs_core::law::{InteractionSource, Servo};
use vs_core::math::{Pose, Vec2, Vec3, Vec6};
use vs_core::pbvs::{PbvsKind, TwoHalfD, TwoHalfDSecond, pbvs_stack, theta_u_feature};
use vs_core::se3::exp_se3;
use vs_core::stack::Stack;
use vs_core::theta_u::RotationKind;

/// The control law of a point-based run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Law {
    /// Image-based: `s = (x_i, y_i)` of every point [6.16].
    Ibvs,
    /// Position-based `s = (c* t_c, θu)` [6.71]: the camera centre moves on a straight line.
    PbvsCdTc,
    /// Position-based `s = (c t_o, θu)` [6.70]: the object origin moves on a straight line in the image.
    PbvsCTo,
    /// 2½-D `e = (x − x*, y − y*, log Z/Z*, θu)` of the object origin [6.73]–[6.74].
    TwoHalfD,
    /// The second 2½-D law `e = (c* t_c, x − x*, y − y*, θu_z)` [6.75]–[6.76].
    TwoHalfDSecond,
}

impl Law {
    /// The law's name as the Python API spells it.
    pub fn name(&self) -> &'static str {
        match self {
            Law::Ibvs => "ibvs",
            Law::PbvsCdTc => "pbvs_cdtc",
            Law::PbvsCTo => "pbvs_cto",
            Law::TwoHalfD => "2.5d",
            Law::TwoHalfDSecond => "2.5d_second",
        }
    }

    /// Parses [`Law::name`].
    pub fn parse(name: &str) -> Result<Self> {
        Ok(match name {
            "ibvs" => Law::Ibvs,
            "pbvs_cdtc" => Law::PbvsCdTc,
            "pbvs_cto" => Law::PbvsCTo,
            "2.5d" => Law::TwoHalfD,
            "2.5d_second" => Law::TwoHalfDSecond,
            other => {
                return Err(Error::Invalid {
                    input: "law",
                    why: format!("must be one of ibvs, pbvs_cdtc, pbvs_cto, 2.5d, 2.5d_second; got {other:?}"),
                });
            }
        })
    }
}

/// What the controller believes about the camera, when it differs from the simulated one (a study of
/// robustness to calibration errors).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerModel {
    /// The intrinsics the controller converts pixels with (`None`: the true ones).
    pub intrinsics: Option<Intrinsics>,
    /// Factor applied to every true depth the controller uses (1: exact depths).
    pub depth_scale: f64,
}

impl Default for ControllerModel {
    fn default() -> Self {
        Self { intrinsics: None, depth_scale: 1.0 }
    }
}

/// The configuration of a run: law, gain, time step, camera, errors. `Default` is the scenario's
/// (`λ = 0.5`, `dt = 0.04 s`, 400 iterations, the 640 × 480 camera with `px = py = 800`).
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// The law.
    pub law: Law,
    /// The interaction matrix of IBVS (the other laws use the current one).
    pub interaction: InteractionSource,
    /// The gain.
    pub gain: Gain,
    /// Time step (s).
    pub dt: f64,
    /// Number of iterations.
    pub iterations: usize,
    /// The simulated camera (field of view, distortion, pixels).
    pub camera: Camera,
    /// What the controller believes.
    pub model: ControllerModel,
    /// Pixel noise and quantisation of the measurements.
    pub noise: PixelNoise,
    /// Seed of the noise.
    pub seed: u64,
    /// Stop once `‖s − s*‖` falls below this.
    pub stop_error: Option<f64>,
    /// The screw of the target, in the object frame (a moving target).
    pub target_twist: Option<Vec6>,
    /// How the camera moves between two control instants.
    pub integration: Integration,
}

/// How the camera moves between two control instants.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integration {
    /// The twist is held for `dt` in the camera frame: `wMc ← wMc · exp(v dt)` (ViSP's `vpSimulatorCamera`,
    /// a zero-order hold). The default.
    Exponential,
    /// The closed loop in continuous time: the law is evaluated continuously (without noise) and the ODE
    /// integrated by `substeps` Runge–Kutta–Munthe-Kaas steps of order 4 per `dt`. This is the chapter's
    /// idealisation: its straight-line trajectories hold to integration accuracy, whereas a zero-order hold
    /// bends them by `O(dt)`.
    Continuous {
        /// RKMK4 steps per control period.
        substeps: usize,
    },
}

impl Default for Config {
    fn default() -> Self {
        Self {
            law: Law::Ibvs,
            interaction: InteractionSource::Current,
            gain: Gain::constant(0.5).expect("0.5 is a valid gain"),
            dt: 0.04,
            iterations: 400,
            camera: Camera::scenario(),
            model: ControllerModel::default(),
            noise: PixelNoise::default(),
            seed: 0,
            stop_error: None,
            target_twist: None,
            integration: Integration::Exponential,
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Status {
    /// All iterations ran.
    Completed,
    /// `‖s − s*‖` fell below [`Config::stop_error`] at this iteration.
    Converged {
        /// The iteration.
        iteration: usize,
    },
    /// A point passed behind the camera; the run stopped before this iteration.
    PointBehindCamera {
        /// The iteration that could not be computed.
        iteration: usize,
        /// Index of the point.
        point: usize,
    },
    /// The law failed (e.g. a non-finite value); the run stopped before this iteration.
    Failed {
        /// The iteration that could not be computed.
        iteration: usize,
        /// The law's message.
        message: String,
    },
}

impl Status {
    /// A short description (`"completed"`, `"point 2 behind the camera at iteration 31"`...).
    pub fn describe(&self) -> String {
        match self {
            Status::Completed => "completed".into(),
            Status::Converged { iteration } => format!("converged at iteration {iteration}"),
            Status::PointBehindCamera { iteration, point } => {
                format!("point {point} behind the camera at iteration {iteration}")
            }
            Status::Failed { iteration, message } => format!("failed at iteration {iteration}: {message}"),
        }
    }
}

/// What a run recorded. Row `i` of each array is the state **before** the `i`-th velocity is applied.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Components of `s` per row.
    pub dim: usize,
    /// `s`, `N × dim`, row-major.
    pub features: Vec<f64>,
    /// `s*` (`dim`).
    pub desired: Vec<f64>,
    /// `e = s − s*`, `N × dim`.
    pub errors: Vec<f64>,
    /// The camera twist sent, per row.
    pub velocities: Vec<Vec6>,
    /// `cMo` per row.
    pub poses: Vec<Pose>,
    /// Whether each point is in the image, `N × n_points`.
    pub visible: Vec<bool>,
    /// The law's diagnostics per row.
    pub diagnostics: Vec<Diagnostics>,
    /// `cMo` after the last step.
    pub final_pose: Pose,
    /// How the run ended.
    pub status: Status,
}

impl Run {
    /// Number of recorded iterations.
    pub fn len(&self) -> usize {
        self.velocities.len()
    }
    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.velocities.is_empty()
    }
    /// `‖e‖` of row `i`.
    pub fn error_norm(&self, i: usize) -> f64 {
        self.errors[i * self.dim..(i + 1) * self.dim].iter().map(|e| e * e).sum::<f64>().sqrt()
    }
    /// The first iteration with `‖e‖ < tol`.
    pub fn first_below(&self, tol: f64) -> Option<usize> {
        (0..self.len()).find(|&i| self.error_norm(i) < tol)
    }
}

/// The measurements the controller gets of the object's points at pose `c_from_o`.
struct Sensor<'a> {
    cfg: &'a Config,
    model: Intrinsics,
    rng: ChaCha8Rng,
}

impl Sensor<'_> {
    /// The image point of `p_o` as the controller sees it, with its (modelled) depth; `None` behind the camera.
    fn point(&mut self, c_from_o: &Pose, p_o: &Vec3, noisy: bool) -> Result<Option<Point>> {
        let p_c = (c_from_o * Point3::from(*p_o)).coords;
        if !(p_c.z > 0.0) {
            return Ok(None);
        }
        let mut uv = self.cfg.camera.pixel(p_c.x / p_c.z, p_c.y / p_c.z);
        if noisy {
            add_noise(&mut uv, &self.cfg.noise, &mut self.rng)?;
        }
        Ok(Some(modelled_point(self.cfg, self.model, &uv, p_c.z)?))
    }
}

/// The point the controller builds from pixel `uv` of a point at true depth `z`: normalized with its
/// intrinsics `model`, depth scaled as it models it.
fn modelled_point(cfg: &Config, model: Intrinsics, uv: &Vec2, z: f64) -> vs_core::Result<Point> {
    let cam = Camera { intrinsics: model, ..cfg.camera };
    let n = cam.normalized(uv.x, uv.y);
    Point::new(n.x, n.y, z * cfg.model.depth_scale)
}

/// Runs one simulation of a free-flying camera servoing on `points_o` (object frame) from `c_from_o`
/// towards `cd_from_o`. Points behind the camera at the start are an error; later, the run stops and says so.
pub fn simulate_points(points_o: &[Vec3], c_from_o: &Pose, cd_from_o: &Pose, cfg: &Config) -> Result<Run> {
    validate(points_o, c_from_o, cd_from_o, cfg)?;
    match (cfg.law, points_o.len()) {
        (Law::Ibvs, n) if n <= 4 => run::<8>(points_o, c_from_o, cd_from_o, cfg),
        (Law::Ibvs, n) if n <= 8 => run::<16>(points_o, c_from_o, cd_from_o, cfg),
        (Law::Ibvs, n) if n <= 32 => run::<64>(points_o, c_from_o, cd_from_o, cfg),
        (Law::Ibvs, n) => Err(Error::Invalid { input: "points", why: format!("at most 32 points, got {n}") }),
        _ => run::<6>(points_o, c_from_o, cd_from_o, cfg),
    }
}

fn validate(points_o: &[Vec3], c_from_o: &Pose, cd_from_o: &Pose, cfg: &Config) -> Result<()> {
    if points_o.is_empty() {
        return Err(Error::Invalid { input: "points", why: "at least one point is needed".into() });
    }
    for p in points_o {
        vs_core::error::check_finite("points", p.as_slice())?;
    }
    if !(cfg.dt.is_finite() && cfg.dt > 0.0) {
        return Err(Error::Invalid { input: "dt", why: format!("must be finite and > 0, got {}", cfg.dt) });
    }
    if !(cfg.model.depth_scale.is_finite() && cfg.model.depth_scale > 0.0) {
        return Err(Error::Invalid {
            input: "depth_scale",
            why: format!("must be > 0, got {}", cfg.model.depth_scale),
        });
    }
    for (name, pose) in [("cMo", c_from_o), ("cdMo", cd_from_o)] {
        for (i, p) in points_o.iter().enumerate() {
            let z = (pose * Point3::from(*p)).z;
            if !(z > 0.0) {
                return Err(Error::Invalid {
                    input: name,
                    why: format!("point {i} is behind the camera (Z = {z}) at the start"),
                });
            }
        }
    }
    Ok(())
}

/// What one evaluation of the law gave.
enum Eval {
    /// The twist and the diagnostics.
    Velocity(Vec6, Diagnostics),
    /// Point `usize` is behind the camera.
    Behind(usize),
}

/// The controller of a run: the sensor, the law and its stacks.
struct Controller<'a, const K: usize> {
    cfg: &'a Config,
    sensor: Sensor<'a>,
    servo: Servo<K>,
    stack: Stack<K>,
    servo6: Servo<6>,
    stack6: Stack<6>,
    points_o: &'a [Vec3],
    cd_from_o: &'a Pose,
    desired: Vec<Point>,
    desired_origin: Option<Point>,
    current: Vec<Point>,
}

impl<'a, const K: usize> Controller<'a, K> {
    fn new(points_o: &'a [Vec3], cd_from_o: &'a Pose, cfg: &'a Config) -> Result<Self> {
        let model = cfg.model.intrinsics.unwrap_or(cfg.camera.intrinsics);
        let mut sensor = Sensor { cfg, model, rng: ChaCha8Rng::seed_from_u64(cfg.seed) };
        let source = if cfg.law == Law::Ibvs { cfg.interaction } else { InteractionSource::Current };
        // Desired image features: the points seen at the desired pose (no noise), with their desired depths.
        let mut desired = Vec::with_capacity(points_o.len());
        for p in points_o {
            desired.push(sensor.point(cd_from_o, p, false)?.ok_or_else(|| behind("cdMo"))?);
        }
        let desired_origin = sensor.point(cd_from_o, &Vec3::zeros(), false)?;
        Ok(Self {
            cfg,
            sensor,
            servo: Servo::new(cfg.gain, source),
            stack: Stack::new(),
            servo6: Servo::new(cfg.gain, InteractionSource::Current),
            stack6: Stack::new(),
            points_o,
            cd_from_o,
            desired,
            desired_origin,
            current: Vec::with_capacity(points_o.len()),
        })
    }

    /// The law's twist at `pose` (measurements noisy or not).
    fn eval(&mut self, pose: &Pose, noisy: bool) -> Result<vs_core::Result<Eval>> {
        self.current.clear();
        for (i, p) in self.points_o.iter().enumerate() {
            match self.sensor.point(pose, p, noisy)? {
                Some(pt) => self.current.push(pt),
                None => return Ok(Ok(Eval::Behind(i))),
            }
        }
        Ok(if self.cfg.law == Law::Ibvs {
            ibvs_stack(&self.current, &self.desired, &mut self.stack)
                .and_then(|()| self.servo.step(&self.stack))
                .map(|v| Eval::Velocity(v, *self.servo.diagnostics()))
        } else {
            let model = self.sensor.model;
            position_stack(self.cfg, pose, self.cd_from_o, model, self.desired_origin.as_ref(), &mut self.stack6)
                .and_then(|()| self.servo6.step(&self.stack6))
                .map(|v| Eval::Velocity(v, *self.servo6.diagnostics()))
        })
    }

    /// `s`, `s*` and `e` of the last evaluation.
    fn rows(&self) -> (&[f64], &[f64], &[f64]) {
        fn used<const N: usize>(st: &Stack<N>) -> (&[f64], &[f64], &[f64]) {
            let n = st.len();
            (&st.s_full().as_slice()[..n], &st.s_star_full().as_slice()[..n], &st.error_full().as_slice()[..n])
        }
        if self.cfg.law == Law::Ibvs { used(&self.stack) } else { used(&self.stack6) }
    }
}

fn run<const K: usize>(points_o: &[Vec3], c_from_o: &Pose, cd_from_o: &Pose, cfg: &Config) -> Result<Run> {
    let mut ctl = Controller::<K>::new(points_o, cd_from_o, cfg)?;
    let n = cfg.iterations;
    let mut out = Run {
        dim: 0,
        features: Vec::with_capacity(n * 2 * points_o.len()),
        desired: Vec::new(),
        errors: Vec::with_capacity(n * 2 * points_o.len()),
        velocities: Vec::with_capacity(n),
        poses: Vec::with_capacity(n),
        visible: Vec::with_capacity(n * points_o.len()),
        diagnostics: Vec::with_capacity(n),
        final_pose: *c_from_o,
        status: Status::Completed,
    };
    let mut pose = *c_from_o;
    for k in 0..n {
        let (v, diag) = match ctl.eval(&pose, true)? {
            Ok(Eval::Velocity(v, d)) => (v, d),
            Ok(Eval::Behind(point)) => {
                out.status = Status::PointBehindCamera { iteration: k, point };
                break;
            }
            Err(e) => {
                out.status = Status::Failed { iteration: k, message: e.to_string() };
                break;
            }
        };
        let (s, s_star, e) = ctl.rows();
        if k == 0 {
            out.dim = s.len();
            out.desired = s_star.to_vec();
        }
        out.features.extend_from_slice(s);
        out.errors.extend_from_slice(e);
        out.velocities.push(v);
        out.poses.push(pose);
        for p in points_o {
            out.visible.push(cfg.camera.sees(&(pose * Point3::from(*p)).coords));
        }
        out.diagnostics.push(diag);
        let error_norm = out.error_norm(k);
        pose = match cfg.integration {
            Integration::Exponential => {
                let mut next = exp_se3(&v, cfg.dt).inverse() * pose;
                if let Some(w) = cfg.target_twist {
                    next *= exp_se3(&w, cfg.dt);
                }
                next
            }
            Integration::Continuous { substeps } => match continuous_step(&mut ctl, &pose, cfg, substeps)? {
                Ok(next) => next,
                Err(status) => {
                    out.status = status.at(k + 1);
                    break;
                }
            },
        };
        if cfg.stop_error.is_some_and(|tol| error_norm < tol) {
            out.status = Status::Converged { iteration: k };
            break;
        }
    }
    out.final_pose = pose;
    Ok(out)
}

/// Why the continuous integration stopped.
enum Stop {
    Behind(usize),
    Failed(String),
}

impl Stop {
    fn at(self, iteration: usize) -> Status {
        match self {
            Stop::Behind(point) => Status::PointBehindCamera { iteration, point },
            Stop::Failed(message) => Status::Failed { iteration, message },
        }
    }
}

/// The bracket `[a, b]` of two twists of se(3) (matrix commutator).
fn bracket(a: &Vec6, b: &Vec6) -> Vec6 {
    let (va, wa) = (a.fixed_rows::<3>(0), a.fixed_rows::<3>(3));
    let (vb, wb) = (b.fixed_rows::<3>(0), b.fixed_rows::<3>(3));
    let v = wa.cross(&vb) - wb.cross(&va);
    let w = wa.cross(&wb);
    Vec6::new(v.x, v.y, v.z, w.x, w.y, w.z)
}

/// One control period of the closed loop as an ODE, `d(oMc)/dt = oMc · ξ(oMc)`, with the law evaluated
/// continuously (noise-free): `substeps` steps of the Runge–Kutta–Munthe-Kaas method of order 4 on SE(3),
/// `oMc ← oMc · exp(u)` with `u' = dexp⁻¹_{−u}(ξ)` truncated after the double bracket.
fn continuous_step<const K: usize>(
    ctl: &mut Controller<'_, K>,
    c_from_o: &Pose,
    cfg: &Config,
    substeps: usize,
) -> Result<core::result::Result<Pose, Stop>> {
    let h = cfg.dt / substeps.max(1) as f64;
    let mut o_from_c = c_from_o.inverse();
    for _ in 0..substeps.max(1) {
        let mut k = [Vec6::zeros(); 4];
        let mut u = Vec6::zeros();
        for stage in 0..4 {
            let pose = (o_from_c * exp_se3(&u, 1.0)).inverse();
            let v = match ctl.eval(&pose, false)? {
                Ok(Eval::Velocity(v, _)) => v,
                Ok(Eval::Behind(p)) => return Ok(Err(Stop::Behind(p))),
                Err(e) => return Ok(Err(Stop::Failed(e.to_string()))),
            };
            // Body twist of the camera relative to a target moving with screw w (object frame).
            let xi = match cfg.target_twist {
                Some(w) => v - vs_core::twist::velocity_twist(&pose) * w,
                None => v,
            };
            let b = bracket(&u, &xi);
            k[stage] = xi + 0.5 * b + bracket(&u, &b) / 12.0;
            u = h * if stage < 2 { 0.5 * k[stage] } else { k[stage] };
            if stage == 3 {
                u = h / 6.0 * (k[0] + 2.0 * k[1] + 2.0 * k[2] + k[3]);
            }
        }
        o_from_c *= exp_se3(&u, 1.0);
    }
    Ok(Ok(o_from_c.inverse()))
}

fn ibvs_stack<const K: usize>(current: &[Point], desired: &[Point], stack: &mut Stack<K>) -> vs_core::Result<()> {
    stack.clear();
    for (c, d) in current.iter().zip(desired) {
        stack.push(c, d, Select::ALL)?;
    }
    Ok(())
}

/// The stack of the position-based and 2½-D laws (θu of `c*Rc`, as ViSP's runs).
fn position_stack(
    cfg: &Config,
    pose: &Pose,
    cd_from_o: &Pose,
    model: Intrinsics,
    desired_origin: Option<&Point>,
    stack: &mut Stack<6>,
) -> vs_core::Result<()> {
    let r = RotationKind::CdRc;
    match cfg.law {
        Law::PbvsCdTc => pbvs_stack(PbvsKind::CdTc, pose, cd_from_o, r, stack),
        Law::PbvsCTo => pbvs_stack(PbvsKind::CTo, pose, cd_from_o, r, stack),
        _ => {
            let tu = theta_u_feature(pose, cd_from_o, r);
            let o = sensor_origin(pose, cfg, model)?;
            let od = desired_origin.copied().unwrap_or(o);
            if cfg.law == Law::TwoHalfD {
                TwoHalfD::stack(&o, &od, &tu, stack)
            } else {
                TwoHalfDSecond::stack(&(cd_from_o * pose.inverse()), &o, &od, &tu, stack)
            }
        }
    }
}

/// The image of the object origin (2½-D laws), true depth scaled as the controller models it.
fn sensor_origin(pose: &Pose, cfg: &Config, model: Intrinsics) -> vs_core::Result<Point> {
    let p_c = pose.translation.vector;
    let uv = cfg.camera.pixel(p_c.x / p_c.z, p_c.y / p_c.z);
    modelled_point(cfg, model, &uv, p_c.z)
}

fn behind(input: &'static str) -> Error {
    Error::Invalid { input, why: "a point is behind the camera".into() }
}
