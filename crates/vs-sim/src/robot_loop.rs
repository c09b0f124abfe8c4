//! Closed loops on a URDF robot: a camera on the tip (eye-in-hand, [6.5]) or one or several cameras fixed
//! in the base frame watching points on the tool (eye-to-hand, [6.9]–[6.11]; several cameras stack their
//! features into one task, e.g. a stereo pair).
//!
//! The law is vs-core's [`JointServo`]: `q̇ = −λ J⁺ (s − s*)` with `J = L̂ M` for the [`Configuration`]
//! `M` ViSP names — the camera velocity (then `q̇ = (cVe eJe)⁺ v_c`), `cVe eJe` eye-in-hand, `−cVe eJe`,
//! `−cVf fVe eJe` or `−cVf fJe` eye-to-hand — with the current, desired or mean `L̂`, the pseudo-inverse or
//! damped least squares, and `λ` evaluated as every law of vs-core evaluates it ([`Gain::evaluate`]). A
//! failing solve ends the run with [`Status::Failed`], never a zero velocity. Joint velocities are scaled as
//! a whole to the velocity limits and the joints clamped to their position limits by [`Robot::integrate`].
//!
//! **Run-time number of joints.** vs-core's law is fixed-size (`N` joints); the chain's dof is known at run
//! time. Chains of up to 6 joints run with `N = 6`, longer ones (≤ [`MAX_JOINTS`]) are padded to
//! `N = MAX_JOINTS` with zero columns of `M`: the one-sided Jacobi SVD never rotates a zero column, so the
//! padded `J⁺` has exactly zero rows there and the other rows are those of the unpadded solve (checked to
//! 1e-14 in the tests). Two sizes instead of sixteen keep the code size down; the padding costs nothing in
//! accuracy.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::camera::{Camera, PixelNoise};
use crate::cancel::Cancel;
use crate::dynamic::{MAX_JOINTS, check_size, row_capacity};
use crate::error::{Error, Result};
use crate::feature_model::{FeatureModel, Observed, Points, Rows, Sensor};
use crate::robot::{JacobianFrame, Robot};
use crate::simulator::{
    ControllerModel, INITIAL_ROWS, Occlusion, Status, append, check_common, grow, row_norm, stack_rows,
};
use nalgebra::{Matrix6xX, Point3, SMatrix, SVector};
use vs_core::gain::Gain;
use vs_core::law::InteractionSource;
use vs_core::limits::scale_to_limits;
use vs_core::math::{Mat6, Pose, Vec3, Vec6};
use vs_core::robot::{Configuration, JointInversion, JointServo};
use vs_core::solve::{VISP_RANK_TOLERANCE, svd_of};
use vs_core::stack::Stack;
use vs_core::twist::velocity_twist;

/// Where the cameras are.
#[derive(Debug, Clone, PartialEq)]
pub enum Setup {
    /// One camera on the tip (`eMc`), watching points fixed in the base frame at `f_from_o`.
    EyeInHand {
        /// `tip_from_camera`.
        e_from_c: Pose,
        /// The object in the base frame.
        f_from_o: Pose,
    },
    /// Cameras fixed in the base frame (`fMc` each) watching points carried by the tool at `e_from_o`.
    EyeToHand {
        /// `base_from_camera` of every camera.
        f_from_c: Vec<Pose>,
        /// The object on the tool.
        e_from_o: Pose,
    },
}

impl Setup {
    /// `"eye_in_hand"` or `"eye_to_hand"`.
    pub fn name(&self) -> &'static str {
        match self {
            Setup::EyeInHand { .. } => "eye_in_hand",
            Setup::EyeToHand { .. } => "eye_to_hand",
        }
    }

    /// Number of cameras.
    pub fn cameras(&self) -> usize {
        match self {
            Setup::EyeInHand { .. } => 1,
            Setup::EyeToHand { f_from_c, .. } => f_from_c.len(),
        }
    }
}

/// Which task Jacobian the law inverts (vs-core's [`Configuration`], ViSP's names).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RobotConfiguration {
    /// The law gives the camera twist, turned into joint velocities by `(cVe eJe)⁺` (eye-in-hand).
    CameraVelocity,
    /// `J = L̂ cVe eJe` (eye-in-hand) [6.5].
    EyeInHand,
    /// `J = −L̂ cVe eJe`, `cVe` from the fixed camera to the end effector (eye-to-hand) [6.9].
    EyeToHand,
    /// `J = −L̂ cVf fVe eJe` (eye-to-hand through the base frame).
    EyeToHandFixedFrame,
    /// `J = −L̂ cVf fJe`, `fJe` the spatial Jacobian (the twist at the base origin), so `cVf fJe = cVe eJe`.
    EyeToHandBaseJacobian,
}

impl RobotConfiguration {
    /// The name as the Python API spells it.
    pub fn name(&self) -> &'static str {
        match self {
            RobotConfiguration::CameraVelocity => "camera",
            RobotConfiguration::EyeInHand => "eye_in_hand",
            RobotConfiguration::EyeToHand => "eye_to_hand",
            RobotConfiguration::EyeToHandFixedFrame => "eye_to_hand_cVf_fVe_eJe",
            RobotConfiguration::EyeToHandBaseJacobian => "eye_to_hand_cVf_fJe",
        }
    }

    /// Parses [`RobotConfiguration::name`].
    pub fn parse(name: &str) -> Result<Self> {
        Ok(match name {
            "camera" => RobotConfiguration::CameraVelocity,
            "eye_in_hand" => RobotConfiguration::EyeInHand,
            "eye_to_hand" => RobotConfiguration::EyeToHand,
            "eye_to_hand_cVf_fVe_eJe" => RobotConfiguration::EyeToHandFixedFrame,
            "eye_to_hand_cVf_fJe" => RobotConfiguration::EyeToHandBaseJacobian,
            other => {
                return Err(Error::Invalid {
                    input: "configuration",
                    why: format!(
                        "must be one of camera, eye_in_hand, eye_to_hand, eye_to_hand_cVf_fVe_eJe, \
                         eye_to_hand_cVf_fJe; got {other:?}"
                    ),
                });
            }
        })
    }

    /// The setup's usual configuration: [`RobotConfiguration::EyeInHand`] or [`RobotConfiguration::EyeToHand`].
    pub fn default_for(setup: &Setup) -> Self {
        match setup {
            Setup::EyeInHand { .. } => RobotConfiguration::EyeInHand,
            Setup::EyeToHand { .. } => RobotConfiguration::EyeToHand,
        }
    }

    fn is_eye_to_hand(&self) -> bool {
        !matches!(self, RobotConfiguration::CameraVelocity | RobotConfiguration::EyeInHand)
    }
}

/// What the features should look like at the end.
#[derive(Debug, Clone, PartialEq)]
pub enum Goal {
    /// The features seen at these joint positions `q*`.
    Joints(Vec<f64>),
    /// The features seen from this pose of the (first) camera relative to the object, `c*Mo`.
    CameraPose(Pose),
}

/// Settings of a robot run.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotConfig {
    /// The gain (evaluated as vs-core's laws evaluate it: at `‖J⁺e‖∞` by default).
    pub gain: Gain,
    /// Time step (s).
    pub dt: f64,
    /// Number of iterations.
    pub iterations: usize,
    /// The camera model (field of view), shared by every camera.
    pub camera: Camera,
    /// Stop once `‖s − s*‖` falls below this.
    pub stop_error: Option<f64>,
    /// Which `L̂` the law uses (current, desired or mean).
    pub interaction: InteractionSource,
    /// Pseudo-inverse or damped least squares.
    pub inversion: JointInversion,
    /// The task Jacobian (`None`: [`RobotConfiguration::default_for`] the setup).
    pub configuration: Option<RobotConfiguration>,
    /// What the controller believes about the camera.
    pub model: ControllerModel,
    /// Pixel noise and quantisation of the measurements.
    pub noise: PixelNoise,
    /// Seed of the noise.
    pub seed: u64,
    /// Bodies that may hide the points (scene in the base frame).
    pub occlusion: Option<Occlusion>,
    /// Raised by another thread to stop the run before its next iteration ([`Status::Cancelled`]).
    pub cancel: Cancel,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            gain: Gain::default(),
            dt: crate::scenario::DT,
            iterations: crate::scenario::ITERATIONS,
            camera: Camera::scenario(),
            stop_error: None,
            interaction: InteractionSource::Current,
            inversion: JointInversion::PseudoInverse,
            configuration: None,
            model: ControllerModel::default(),
            noise: PixelNoise::default(),
            seed: 0,
            occlusion: None,
            cancel: Cancel::default(),
        }
    }
}

impl RobotConfig {
    /// Checks every setting (as [`crate::simulator::Config::validate`], plus a damping `> 0`).
    pub fn validate(&self) -> Result<()> {
        check_common(self.dt, &self.noise, self.stop_error, &self.model, self.interaction)?;
        self.camera.validate()?;
        if let JointInversion::DampedLeastSquares { damping } = self.inversion {
            crate::simulator::check_positive("damping", damping)?;
        }
        Ok(())
    }
}

/// What a robot run recorded; row `i` is the state before the `i`-th joint velocity is applied.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotRun {
    /// Components of `s` per row (2 per point and camera).
    pub dim: usize,
    /// Movable joints of the chain (the width of `q`, `qdot` and `clamped`).
    pub dof: usize,
    /// `q` per row, `N × dof` row-major.
    pub q: Vec<f64>,
    /// `q̇` sent per row (after velocity scaling), `N × dof`.
    pub qdot: Vec<f64>,
    /// `s`, `N × dim` row-major.
    pub features: Vec<f64>,
    /// `s*`.
    pub desired: Vec<f64>,
    /// `s − s*`, `N × dim`.
    pub errors: Vec<f64>,
    /// `cMo` of every camera per row (`N × cameras`).
    pub c_from_o: Vec<Pose>,
    /// Visibility of every point in every camera per row.
    pub visible: Vec<bool>,
    /// Rank of `J` per row.
    pub rank: Vec<usize>,
    /// `λ` per row.
    pub lambda: Vec<f64>,
    /// The camera twist of [`RobotConfiguration::CameraVelocity`] per row (empty otherwise).
    pub camera_velocity: Vec<Vec6>,
    /// Whether a position limit stopped joint `j` on row `i` (the joint ends the step on its limit while the
    /// law drives it further), `N × dof`.
    pub clamped: Vec<bool>,
    /// No position limit ever stopped a joint (`clamped` is all false): the law's motion was carried out.
    pub limits_kept: bool,
    /// `q` after the last step.
    pub final_q: Vec<f64>,
    /// How the run ended.
    pub status: Status,
}

impl RobotRun {
    /// Number of recorded iterations.
    pub fn len(&self) -> usize {
        self.rank.len()
    }
    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.rank.is_empty()
    }
    /// `‖e‖` of row `i` (`None` past the last row).
    pub fn error_norm(&self, i: usize) -> Option<f64> {
        row_norm(&self.errors, self.dim, i)
    }
}

impl RobotRun {
    /// Reserves `rows` rows of every record.
    fn reserve(&mut self, rows: usize, cameras: usize, points: usize) -> Result<()> {
        let (joints, wide) = (rows.saturating_mul(self.dof), rows.saturating_mul(self.dim));
        grow(&mut self.q, joints, 0)?;
        grow(&mut self.qdot, joints, 0)?;
        grow(&mut self.clamped, joints, 0)?;
        grow(&mut self.features, wide, 0)?;
        grow(&mut self.errors, wide, 0)?;
        grow(&mut self.c_from_o, rows.saturating_mul(cameras), 0)?;
        grow(&mut self.visible, rows.saturating_mul(cameras).saturating_mul(points), 0)?;
        grow(&mut self.rank, rows, 0)?;
        grow(&mut self.lambda, rows, 0)
    }

    /// Appends iteration `k`'s row to every record, growing them with the run.
    #[allow(clippy::too_many_arguments)]
    fn record(
        &mut self,
        k: usize,
        q: &[f64],
        qdot: &[f64],
        s: &[f64],
        e: &[f64],
        views: &[Pose],
        rank: usize,
        lambda: f64,
        camera_velocity: Option<Vec6>,
    ) -> Result<()> {
        append(&mut self.q, q, k)?;
        append(&mut self.qdot, qdot, k)?;
        append(&mut self.features, s, k)?;
        append(&mut self.errors, e, k)?;
        append(&mut self.c_from_o, views, k)?;
        append(&mut self.rank, &[rank], k)?;
        append(&mut self.lambda, &[lambda], k)?;
        if let Some(v) = camera_velocity {
            append(&mut self.camera_velocity, &[v], k)?;
        }
        Ok(())
    }
}

/// The poses `cMo` of the cameras when the tool is at `fMe`.
fn camera_views(setup: &Setup, f_from_e: &Pose, out: &mut Vec<Pose>) {
    out.clear();
    match setup {
        Setup::EyeInHand { e_from_c, f_from_o } => out.push((f_from_e * e_from_c).inverse() * f_from_o),
        Setup::EyeToHand { f_from_c, e_from_o } => {
            out.extend(f_from_c.iter().map(|c| c.inverse() * f_from_e * e_from_o));
        }
    }
}

/// Runs the joint-space servo on `chain` from `q0` to the image of `points_o` at `goal`.
pub fn simulate_robot(
    chain: &Robot,
    setup: &Setup,
    points_o: &[Vec3],
    q0: &[f64],
    goal: &Goal,
    cfg: &RobotConfig,
) -> Result<RobotRun> {
    cfg.validate()?;
    let mut model = Points::new(points_o)?;
    let cameras = setup.cameras();
    // The constant twist transform of camera 0.
    let c_v_fixed = match setup {
        Setup::EyeInHand { e_from_c, .. } => velocity_twist(&e_from_c.inverse()),
        Setup::EyeToHand { f_from_c, .. } => match f_from_c.first() {
            Some(f_from_c0) => velocity_twist(&f_from_c0.inverse()),
            None => {
                return Err(Error::Invalid { input: "fMc", why: "eye-to-hand needs at least one camera".into() });
            }
        },
    };
    let configuration = cfg.configuration.unwrap_or(RobotConfiguration::default_for(setup));
    if configuration.is_eye_to_hand() != matches!(setup, Setup::EyeToHand { .. }) {
        return Err(Error::Invalid {
            input: "configuration",
            why: format!("{} does not fit a {} setup", configuration.name(), setup.name()),
        });
    }
    let dof = chain.dof();
    check_size("robot joints", dof, MAX_JOINTS)?;
    if !chain.within_limits(q0)? {
        return Err(Error::Invalid { input: "q0", why: "outside the joint limits".into() });
    }
    // The desired views.
    let mut views = Vec::with_capacity(cameras);
    match goal {
        Goal::Joints(q_star) => {
            camera_views(setup, &chain.fkine(q_star).map_err(|e| rename(e, "q_star"))?, &mut views);
        }
        Goal::CameraPose(cd_from_o) => {
            crate::projection::check_pose("cdMo", cd_from_o)?;
            views.push(*cd_from_o);
            if let Setup::EyeToHand { f_from_c, .. } = setup
                && let Some((f_from_c0, others)) = f_from_c.split_first()
            {
                views.extend(others.iter().map(|c| c.inverse() * f_from_c0 * cd_from_o));
            }
        }
    }
    let goal_input = if matches!(goal, Goal::Joints(_)) { "q_star" } else { "cdMo" };
    let mut sensor = Sensor::new(&cfg.camera, &cfg.model, &cfg.noise, cfg.seed);
    let mut desired = Rows::default();
    for view in &views {
        if let Observed::Behind(i) = model.observe(view, &mut sensor, false, &mut desired)? {
            return Err(Error::PointBehindAt { pose: goal_input, index: i, depth: f64::NAN });
        }
    }
    let loop_ = Loop { chain, setup, cfg, configuration, sensor, desired, c_v_fixed };
    let rows = row_capacity("robot features", loop_.desired.len())?;
    match (rows, dof <= 6) {
        (8, true) => loop_.run::<8, 6>(&mut model, q0),
        (16, true) => loop_.run::<16, 6>(&mut model, q0),
        (32, true) => loop_.run::<32, 6>(&mut model, q0),
        (_, true) => loop_.run::<64, 6>(&mut model, q0),
        (8, false) => loop_.run::<8, MAX_JOINTS>(&mut model, q0),
        (16, false) => loop_.run::<16, MAX_JOINTS>(&mut model, q0),
        (32, false) => loop_.run::<32, MAX_JOINTS>(&mut model, q0),
        (_, false) => loop_.run::<64, MAX_JOINTS>(&mut model, q0),
    }
}

/// An error about the joint vector renamed after the input it came from.
fn rename(e: Error, input: &'static str) -> Error {
    match e {
        Error::JointCountMismatch { expected, got, .. } => Error::JointCountMismatch { input, expected, got },
        other => Error::Invalid { input, why: other.to_string() },
    }
}

/// The law of a robot run: joint space, or the camera twist then the camera Jacobian's inverse (one per
/// run, built once).
#[allow(clippy::large_enum_variant)]
enum RobotLaw<const K: usize, const N: usize> {
    Joint(JointServo<K, N>),
    Camera(JointServo<K, 6>),
}

/// A robot run being set up.
struct Loop<'a> {
    chain: &'a Robot,
    setup: &'a Setup,
    cfg: &'a RobotConfig,
    configuration: RobotConfiguration,
    sensor: Sensor,
    desired: Rows,
    /// The constant twist transform of camera 0: `cVe` eye-in-hand, `cVf` eye-to-hand (computed once).
    c_v_fixed: Mat6,
}

/// `a` (6 × dof) copied into the first columns of a `6 × N` matrix (the others zero).
fn padded<const N: usize>(a: &Matrix6xX<f64>) -> SMatrix<f64, 6, N> {
    SMatrix::<f64, 6, N>::from_fn(|r, c| a.get((r, c)).copied().unwrap_or(0.0))
}

/// `L ← L · cᵢVc₀` on the rows of every camera `i > 0` (`per_camera` rows each, in camera order; `to_first`
/// holds `cᵢVc₀` of every camera), so that every row is expressed for camera 0.
fn rows_to_first_camera(l: &mut [[f64; 6]], per_camera: usize, to_first: &[Mat6]) {
    // `max(1)` only keeps `chunks_exact_mut` defined: a camera sees at least one point, two rows.
    for (rows, v) in l.chunks_exact_mut(per_camera.max(1)).zip(to_first).skip(1) {
        for row in rows {
            let r = nalgebra::RowVector6::from_row_slice(row) * v;
            row.copy_from_slice(r.as_slice());
        }
    }
}

impl Loop<'_> {
    fn run<const K: usize, const N: usize>(mut self, model: &mut Points, q0: &[f64]) -> Result<RobotRun> {
        let (chain, setup, cfg) = (self.chain, self.setup, self.cfg);
        let dof = chain.dof();
        let cameras = setup.cameras();
        let per_camera = self.desired.len().checked_div(cameras).unwrap_or(0);
        // Joint-velocity limits, padded with +∞.
        let limits = SVector::<f64, N>::from_fn(|i, _| {
            chain.joints().get(i).and_then(|j| j.velocity_limit()).unwrap_or(f64::INFINITY)
        });
        let mut law: RobotLaw<K, N> = match self.configuration {
            RobotConfiguration::CameraVelocity => {
                RobotLaw::Camera(JointServo::<K, 6>::new(cfg.gain, cfg.interaction)?.with_inversion(cfg.inversion)?)
            }
            _ => RobotLaw::Joint(
                JointServo::<K, N>::new(cfg.gain, cfg.interaction)?
                    .with_inversion(cfg.inversion)?
                    .with_limits(limits)?,
            ),
        };
        // Eye-to-hand with several cameras: the rows of camera i are expressed for camera 0,
        // `L_i M_i = L_i c_iVc_0 M_0` (the cameras are fixed).
        let to_first: Vec<Mat6> = match setup {
            Setup::EyeToHand { f_from_c, .. } => f_from_c.first().map_or_else(Vec::new, |f_from_c0| {
                f_from_c.iter().map(|c| velocity_twist(&(c.inverse() * f_from_c0))).collect()
            }),
            Setup::EyeInHand { .. } => vec![Mat6::identity()],
        };
        rows_to_first_camera(&mut self.desired.l, per_camera, &to_first);
        let mut q = q0.to_vec();
        let mut out = RobotRun {
            dim: self.desired.len(),
            dof,
            q: Vec::new(),
            qdot: Vec::new(),
            features: Vec::new(),
            desired: self.desired.s.clone(),
            errors: Vec::new(),
            c_from_o: Vec::new(),
            visible: Vec::new(),
            rank: Vec::new(),
            lambda: Vec::new(),
            camera_velocity: Vec::new(),
            clamped: Vec::new(),
            limits_kept: true,
            final_q: q.clone(),
            status: Status::Completed,
        };
        let mut tip_j = Matrix6xX::<f64>::zeros(dof);
        let mut base_j = Matrix6xX::<f64>::zeros(dof);
        let mut views = Vec::with_capacity(cameras);
        let mut current = Rows::default();
        let mut stack = Stack::<K>::new();
        let points = model.points().to_vec();
        out.reserve(cfg.iterations.min(INITIAL_ROWS), cameras, points.len())?;
        for k in 0..cfg.iterations {
            if cfg.cancel.is_cancelled() {
                out.status = Status::Cancelled { iteration: k };
                break;
            }
            if !q.iter().all(|x| x.is_finite()) {
                out.status = Status::Diverged { iteration: k };
                break;
            }
            // One pass through the chain gives the tool pose and eJe.
            let f_from_e = chain.jacobian_into(&q, JacobianFrame::Tip, &mut tip_j)?;
            camera_views(setup, &f_from_e, &mut views);
            // Visibility (field of view, occlusion by the scene in the base frame).
            grow(&mut out.visible, views.len().saturating_mul(points.len()), k)?;
            let start = out.visible.len();
            for (c, view) in views.iter().enumerate() {
                match &cfg.occlusion {
                    Some(occ) => {
                        let f_from_o = match setup {
                            Setup::EyeInHand { f_from_o, .. } => *f_from_o,
                            Setup::EyeToHand { e_from_o, .. } => f_from_e * e_from_o,
                        };
                        let f_from_c = f_from_o * view.inverse();
                        let pts = points.iter().map(|p| (f_from_o * Point3::from(*p)).coords);
                        if let Some(point) = occ.check(&cfg.camera, &f_from_c, pts, &mut out.visible)? {
                            out.visible.truncate(start);
                            let point = c.saturating_mul(points.len()).saturating_add(point);
                            out.status = Status::PointOccluded { iteration: k, point };
                            break;
                        }
                    }
                    None => {
                        out.visible.extend(points.iter().map(|p| cfg.camera.sees(&(view * Point3::from(*p)).coords)))
                    }
                }
            }
            if out.status != Status::Completed {
                break;
            }
            // The features of every camera.
            current.clear();
            let mut hidden = None;
            for (c, view) in views.iter().enumerate() {
                if let Observed::Behind(i) = model.observe(view, &mut self.sensor, true, &mut current)? {
                    hidden = Some(c.saturating_mul(points.len()).saturating_add(i));
                    break;
                }
            }
            if let Some(point) = hidden {
                out.visible.truncate(start);
                out.status = Status::PointBehindCamera { iteration: k, point };
                break;
            }
            rows_to_first_camera(&mut current.l, per_camera, &to_first);
            stack.clear();
            let step = stack_rows(&mut stack, &current, &self.desired)
                .map_err(Error::from)
                .and_then(|()| self.step(&mut law, &stack, &f_from_e, &tip_j, &mut base_j, &q, &limits))
                .map_err(|e| e.to_string());
            let (qdot, rank, lambda, v_c) = match step {
                Ok(x) => x,
                Err(message) => {
                    out.visible.truncate(start);
                    out.status = Status::Failed { iteration: k, message };
                    break;
                }
            };
            // dof ≤ N (N = 6 for dof ≤ 6, else MAX_JOINTS ≥ dof): `q̇` is the first dof rows.
            let Some(qdot) = qdot.as_slice().get(..dof) else {
                return Err(vs_core::Error::CapacityExceeded { input: "robot joints", needed: dof, capacity: N }.into());
            };
            let e = stack.error().data.into_slice();
            out.record(k, &q, qdot, &current.s, e, &views, rank, lambda, v_c)?;
            let error_norm = stack.error_full().norm();
            // A step too large to integrate ends the run on the last joint vector it could reach.
            match chain.integrate(&mut q, qdot, cfg.dt) {
                Err(e) if e.kind() == vs_core::error::ErrorKind::NonFinite => {
                    grow(&mut out.clamped, dof, k)?;
                    out.clamped.resize(out.clamped.len().saturating_add(dof), false);
                    out.status = Status::Diverged { iteration: k.saturating_add(1) };
                    break;
                }
                other => other.map(|_| ())?,
            }
            grow(&mut out.clamped, dof, k)?;
            for ((joint, &x), &v) in chain.joints().iter().zip(&q).zip(qdot) {
                let stopped =
                    joint.position_limits().is_some_and(|l| (x >= l.upper && v > 0.0) || (x <= l.lower && v < 0.0));
                out.limits_kept &= !stopped;
                out.clamped.push(stopped);
            }
            if cfg.stop_error.is_some_and(|tol| error_norm < tol) {
                out.status = Status::Converged { iteration: k };
                break;
            }
        }
        out.final_q = q;
        Ok(out)
    }

    /// One step of the law: `q̇` (padded to `N`), the rank of `J`, `λ` and the camera twist of
    /// [`RobotConfiguration::CameraVelocity`].
    #[allow(clippy::too_many_arguments)]
    fn step<const K: usize, const N: usize>(
        &self,
        law: &mut RobotLaw<K, N>,
        stack: &Stack<K>,
        f_from_e: &Pose,
        tip_j: &Matrix6xX<f64>,
        base_j: &mut Matrix6xX<f64>,
        q: &[f64],
        limits: &SVector<f64, N>,
    ) -> Result<(SVector<f64, N>, usize, f64, Option<Vec6>)> {
        let e_j_e = padded::<N>(tip_j);
        // cVe of camera 0: constant eye-in-hand, cVf fVe eye-to-hand.
        let c_v_e = match self.setup {
            Setup::EyeInHand { .. } => self.c_v_fixed,
            Setup::EyeToHand { .. } => self.c_v_fixed * velocity_twist(f_from_e),
        };
        let configuration = match self.configuration {
            RobotConfiguration::CameraVelocity | RobotConfiguration::EyeInHand => {
                Configuration::EyeInHand { c_v_e, e_j_e }
            }
            RobotConfiguration::EyeToHand => Configuration::EyeToHand { c_v_e, e_j_e },
            RobotConfiguration::EyeToHandFixedFrame => {
                Configuration::EyeToHandFixedFrame { c_v_f: self.c_v_fixed, f_v_e: velocity_twist(f_from_e), e_j_e }
            }
            RobotConfiguration::EyeToHandBaseJacobian => {
                self.chain.jacobian_into(q, JacobianFrame::Spatial, base_j)?;
                Configuration::EyeToHandBaseJacobian { c_v_f: self.c_v_fixed, f_j_e: padded::<N>(base_j) }
            }
        };
        match law {
            RobotLaw::Joint(servo) => {
                let qdot = servo.step(stack, &configuration)?;
                Ok((qdot, servo.rank(), servo.lambda(), None))
            }
            RobotLaw::Camera(servo) => {
                let v = servo.step(stack, &Configuration::CameraVelocity)?;
                // q̇ = (cVe eJe)⁺ v_c.
                let m = configuration.velocity_map()?;
                let svd = svd_of(&m);
                if svd.rank(VISP_RANK_TOLERANCE) < 6 {
                    return Err(vs_core::Error::Degenerate {
                        input: "camera Jacobian cVe eJe",
                        why: "rank < 6: the camera twist cannot be followed",
                    }
                    .into());
                }
                let qdot = svd.solve(&v, VISP_RANK_TOLERANCE);
                let (qdot, _) = scale_to_limits(&qdot, limits)?;
                Ok((qdot, servo.rank(), servo.lambda(), Some(v)))
            }
        }
    }
}
