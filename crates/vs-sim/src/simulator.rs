//! The closed loop of a free-flying camera, generic over what produces `s` and `L_s` (a
//! [`FeatureModel`]: points, the lines of a polygon, a sphere's or a circle's ellipse, polygon moments,
//! rows from a closure, or a mix) — image-based with the current, desired or mean interaction matrix,
//! optionally with a secondary task through vs-core's [`HybridTask`] — and, on points, both position-based
//! and both 2½-D laws; with camera-model errors, pixel noise, a moving target and occlusion by a scene.
//! Frames and integration follow the scenario: `cMo(k+1) = exp(v_c dt)⁻¹ · cMo(k) · exp(v_o dt)` (ViSP's
//! `vpSimulatorCamera`, plus the target's own screw `v_o`). The laws are vs-core's; this module only
//! measures, stacks, records and integrates.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::camera::{Camera, PixelNoise};
use crate::cancel::Cancel;
use crate::dynamic::row_capacity;
use crate::error::{Error, Result};
use crate::feature_model::{FeatureModel, Observed, Points, Rows, Sensor};
use crate::scene::{Scene, Visibility};
use nalgebra::Point3;
use std::sync::Arc;
use vs_core::diagnostics::Diagnostics;
use vs_core::features::Select;
use vs_core::features::point::Point;
use vs_core::gain::Gain;
use vs_core::hybrid::{HybridTask, Projector, Secondary};
use vs_core::intrinsics::Intrinsics;
use vs_core::law::{InteractionSource, Servo};
use vs_core::math::{Pose, Vec3, Vec6};
use vs_core::pbvs::{PbvsKind, TwoHalfD, TwoHalfDSecond, pbvs_stack, theta_u_feature};
use vs_core::se3::exp_se3;
use vs_core::solve::Method;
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

/// A secondary task of the free flyer: a constant velocity carried out through the projector of the
/// primary task [6.92]–[6.97] (vs-core's [`HybridTask`] with [`Secondary::Velocity`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SecondaryTask {
    /// The velocity `v₂` (camera frame) moved along the free degrees of freedom.
    pub velocity: Vec6,
    /// The classic `I − W⁺W` or the large projector.
    pub projector: Projector,
}

/// A scene whose bodies hide feature points: the scene is given in the object frame for the free flyer and
/// in the robot's base frame for the robot loop. A point hidden by a body stops the run
/// ([`Status::PointOccluded`]). Compared by identity.
#[derive(Debug, Clone)]
pub struct Occlusion(pub Arc<Scene>);

impl PartialEq for Occlusion {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Occlusion {
    /// Whether each of `points_w` (scene frame) is seen by `camera` at `w_from_c`; the first occluded one.
    pub(crate) fn check(
        &self,
        camera: &Camera,
        w_from_c: &Pose,
        points_w: impl Iterator<Item = Vec3>,
        visible: &mut Vec<bool>,
    ) -> Result<Option<usize>> {
        let mut hidden = None;
        for (i, p) in points_w.enumerate() {
            let v = self.0.visibility(camera, w_from_c, &p)?;
            if hidden.is_none() && matches!(v, Visibility::Occluded { .. }) {
                hidden = Some(i);
            }
            visible.push(v.is_visible());
        }
        Ok(hidden)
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
    /// A secondary task through the projector of the (image-based) primary task.
    pub secondary: Option<SecondaryTask>,
    /// Bodies that may hide the feature points (scene in the object frame).
    pub occlusion: Option<Occlusion>,
    /// Raised by another thread to stop the run before its next iteration ([`Status::Cancelled`]).
    pub cancel: Cancel,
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
        /// RKMK4 steps per control period, `1..=`[`MAX_SUBSTEPS`].
        substeps: usize,
    },
}

/// Most RKMK4 steps per control period of [`Integration::Continuous`] (beyond, the steps are far below the
/// method's accuracy and a period would take seconds).
pub const MAX_SUBSTEPS: usize = 10_000;

impl Integration {
    /// `"exponential"` or `"continuous"` (with `substeps` RKMK4 steps per `dt`).
    pub fn parse(name: &str, substeps: usize) -> Result<Self> {
        match name {
            "exponential" => Ok(Integration::Exponential),
            "continuous" => Ok(Integration::Continuous { substeps }),
            other => Err(Error::Invalid {
                input: "integration",
                why: format!("must be \"exponential\" or \"continuous\", got {other:?}"),
            }),
        }
    }
}

impl Default for Config {
    fn default() -> Self {
        Self {
            law: Law::Ibvs,
            interaction: InteractionSource::Current,
            gain: Gain::default(),
            dt: crate::scenario::DT,
            iterations: crate::scenario::ITERATIONS,
            camera: Camera::scenario(),
            model: ControllerModel::default(),
            noise: PixelNoise::default(),
            seed: 0,
            stop_error: None,
            target_twist: None,
            integration: Integration::Exponential,
            secondary: None,
            occlusion: None,
            cancel: Cancel::default(),
        }
    }
}

/// `value` finite and `> 0`, or an error naming `input`.
pub(crate) fn check_positive(input: &'static str, value: f64) -> Result<()> {
    vs_core::error::check_finite(input, &[value])?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(Error::Invalid { input, why: format!("must be finite and > 0, got {value}") })
    }
}

/// `value` finite and `≥ 0`, or an error naming `input`.
pub fn check_non_negative(input: &'static str, value: f64) -> Result<()> {
    vs_core::error::check_finite(input, &[value])?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(Error::Invalid { input, why: format!("must be finite and ≥ 0, got {value}") })
    }
}

/// Checks the settings every closed loop shares: time step, noise, stop error, calibration model.
pub(crate) fn check_common(
    dt: f64,
    noise: &PixelNoise,
    stop_error: Option<f64>,
    model: &ControllerModel,
    interaction: InteractionSource,
) -> Result<()> {
    check_positive("dt", dt)?;
    check_non_negative("noise", noise.sigma)?;
    if let Some(tol) = stop_error {
        check_non_negative("stop_error", tol)?;
    }
    check_positive("depth_scale", model.depth_scale)?;
    if interaction == InteractionSource::UserDefined {
        return Err(Error::Invalid {
            input: "interaction",
            why: "must be current, desired or mean in a simulation".into(),
        });
    }
    Ok(())
}

impl Config {
    /// Checks every setting: `dt > 0`, noise σ ≥ 0, `stop_error ≥ 0`, `depth_scale > 0`, `substeps ≥ 1`, a
    /// finite target screw and secondary velocity, an interaction matrix the simulator can form, a
    /// secondary task only with IBVS on the current `L_s`.
    pub fn validate(&self) -> Result<()> {
        check_common(self.dt, &self.noise, self.stop_error, &self.model, self.interaction)?;
        self.camera.validate()?;
        if let Integration::Continuous { substeps } = self.integration
            && !(1..=MAX_SUBSTEPS).contains(&substeps)
        {
            return Err(Error::Invalid {
                input: "substeps",
                why: format!("must be in 1..={MAX_SUBSTEPS}, got {substeps}"),
            });
        }
        if let Some(t) = &self.target_twist {
            vs_core::error::check_finite("target_twist", t.as_slice())?;
        }
        if let Some(sec) = &self.secondary {
            vs_core::error::check_finite("secondary velocity", sec.velocity.as_slice())?;
            if self.law != Law::Ibvs || self.interaction != InteractionSource::Current {
                return Err(Error::Invalid {
                    input: "secondary",
                    why: "a secondary task needs the image-based law with the current interaction matrix".into(),
                });
            }
        }
        Ok(())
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
    /// A point was hidden by a body of the scene ([`Occlusion`]); the run stopped before this iteration.
    PointOccluded {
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
    /// The loop diverged: the pose (or joint vector) after the velocity of the previous iteration would no
    /// longer be finite; the run stopped before this iteration, on the last finite pose.
    Diverged {
        /// The iteration that could not be computed.
        iteration: usize,
    },
    /// The run's [`Cancel`] flag was raised; it stopped before this iteration.
    Cancelled {
        /// The iteration that was not computed.
        iteration: usize,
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
            Status::PointOccluded { iteration, point } => format!("point {point} occluded at iteration {iteration}"),
            Status::Failed { iteration, message } => format!("failed at iteration {iteration}: {message}"),
            Status::Diverged { iteration } => {
                format!("diverged at iteration {iteration} (the pose is no longer finite)")
            }
            Status::Cancelled { iteration } => format!("cancelled at iteration {iteration}"),
        }
    }

    /// The iteration where the run stopped (`None` when it completed).
    pub fn iteration(&self) -> Option<usize> {
        match self {
            Status::Completed => None,
            Status::Converged { iteration }
            | Status::PointBehindCamera { iteration, .. }
            | Status::PointOccluded { iteration, .. }
            | Status::Failed { iteration, .. }
            | Status::Diverged { iteration }
            | Status::Cancelled { iteration } => Some(*iteration),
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
    /// The primary task's part `v₁` of the twist, per row (with a secondary task; empty otherwise).
    pub primary: Vec<Vec6>,
    /// `cMo` per row.
    pub poses: Vec<Pose>,
    /// Whether each point of the model is seen (in the image, not occluded), `N × n_points`.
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
    /// `‖e‖` of row `i` (`None` past the last row).
    pub fn error_norm(&self, i: usize) -> Option<f64> {
        row_norm(&self.errors, self.dim, i)
    }
    /// The first iteration with `‖e‖ < tol`.
    pub fn first_below(&self, tol: f64) -> Option<usize> {
        (0..self.len()).find(|&i| self.error_norm(i).is_some_and(|n| n < tol))
    }
}

/// Rows reserved when a run starts (at most its iteration bound): one allocation per record for runs up to
/// this long, then amortised doubling.
pub(crate) const INITIAL_ROWS: usize = 4096;

impl Run {
    /// An empty record of a run from `c_from_o`.
    fn empty(c_from_o: &Pose) -> Self {
        Self {
            dim: 0,
            features: Vec::new(),
            desired: Vec::new(),
            errors: Vec::new(),
            velocities: Vec::new(),
            primary: Vec::new(),
            poses: Vec::new(),
            visible: Vec::new(),
            diagnostics: Vec::new(),
            final_pose: *c_from_o,
            status: Status::Completed,
        }
    }
}

/// One iteration of a run, as the loop hands it to its [`Record`]: views of the stack and of the loop's own
/// buffers, nothing copied.
pub(crate) struct Row<'a> {
    /// `s`.
    pub(crate) s: &'a [f64],
    /// `e = s − s*`.
    pub(crate) e: &'a [f64],
    /// `‖e‖`.
    pub(crate) error_norm: f64,
    /// The twist sent.
    pub(crate) v: &'a Vec6,
    /// The primary task's part of it (with a secondary task).
    pub(crate) primary: Option<Vec6>,
    /// `cMo`.
    pub(crate) pose: &'a Pose,
    /// Whether each point is seen (empty when the record does not keep it, [`Record::VISIBILITY`]).
    pub(crate) visible: &'a [bool],
}

/// What a run keeps of its iterations: everything ([`Run`], a single run) or only what a batch reports
/// ([`Summary`]). Both grow nothing they do not keep.
pub(crate) trait Record {
    /// Whether the rows keep the visibility of the points (else it is computed only to test occlusion).
    const VISIBILITY: bool;
    /// Before row 0: `s*`, the rows to reserve and the number of points.
    fn start(&mut self, s_star: &[f64], rows: usize, points: usize) -> Result<()>;
    /// Appends row `k`; `diagnostics` is asked only by a record that keeps them.
    fn row(&mut self, k: usize, row: &Row<'_>, diagnostics: impl FnOnce() -> Diagnostics) -> Result<()>;
}

impl Record for Run {
    const VISIBILITY: bool = true;

    /// Sets `dim` and `s*`, and reserves `rows` rows of every record (`points` visibility flags per row).
    fn start(&mut self, s_star: &[f64], rows: usize, points: usize) -> Result<()> {
        self.dim = s_star.len();
        self.desired = s_star.to_vec();
        let wide = rows.saturating_mul(self.dim);
        grow(&mut self.features, wide, 0)?;
        grow(&mut self.errors, wide, 0)?;
        grow(&mut self.velocities, rows, 0)?;
        grow(&mut self.poses, rows, 0)?;
        grow(&mut self.visible, rows.saturating_mul(points), 0)?;
        grow(&mut self.diagnostics, rows, 0)
    }

    /// Appends iteration `k`'s row to every record, growing them with the run.
    #[inline]
    fn row(&mut self, k: usize, row: &Row<'_>, diagnostics: impl FnOnce() -> Diagnostics) -> Result<()> {
        append(&mut self.features, row.s, k)?;
        append(&mut self.errors, row.e, k)?;
        append(&mut self.velocities, core::slice::from_ref(row.v), k)?;
        if let Some(v1) = &row.primary {
            append(&mut self.primary, core::slice::from_ref(v1), k)?;
        }
        append(&mut self.poses, core::slice::from_ref(row.pose), k)?;
        append(&mut self.visible, row.visible, k)?;
        grow(&mut self.diagnostics, 1, k)?;
        self.diagnostics.push(diagnostics());
        Ok(())
    }
}

/// What a batch keeps of a run ([`crate::batch::Outcome`]): how many rows, the last `‖e‖` and the first
/// row with `‖e‖ < tol`, the same values [`Run::len`], [`Run::error_norm`] and [`Run::first_below`] give.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Summary {
    /// The tolerance of [`Summary::first_below`].
    pub(crate) tol: f64,
    /// Rows recorded.
    pub(crate) rows: usize,
    /// `‖e‖` of the last row.
    pub(crate) last_error: Option<f64>,
    /// The first row with `‖e‖ < tol`.
    pub(crate) first_below: Option<usize>,
}

impl Summary {
    /// Nothing recorded yet.
    pub(crate) fn new(tol: f64) -> Self {
        Self { tol, rows: 0, last_error: None, first_below: None }
    }
}

impl Record for Summary {
    const VISIBILITY: bool = false;

    fn start(&mut self, _: &[f64], _: usize, _: usize) -> Result<()> {
        Ok(())
    }

    #[inline]
    fn row(&mut self, k: usize, row: &Row<'_>, _: impl FnOnce() -> Diagnostics) -> Result<()> {
        self.rows = k.saturating_add(1);
        self.last_error = Some(row.error_norm);
        if self.first_below.is_none() && row.error_norm < self.tol {
            self.first_below = Some(k);
        }
        Ok(())
    }
}

/// Whether every entry of a pose is finite (a diverging loop first shows as an infinite or NaN pose).
#[inline]
pub(crate) fn is_finite_pose(pose: &Pose) -> bool {
    let finite = |xs: &[f64]| xs.iter().fold(true, |all, x| all & x.is_finite());
    finite(pose.translation.vector.as_slice()) & finite(pose.rotation.matrix().as_slice())
}

/// The Euclidean norm of row `i` of a row-major `N × dim` buffer (`None` past its end).
pub(crate) fn row_norm(rows: &[f64], dim: usize, i: usize) -> Option<f64> {
    let start = i.checked_mul(dim)?;
    let row = rows.get(start..start.checked_add(dim)?)?;
    Some(row.iter().map(|e| e * e).sum::<f64>().sqrt())
}

/// Reserves room for `extra` more elements, or [`Error::RecordTooLarge`] (the record of a run grows
/// with it, so that a long `iterations` bound that is never reached costs nothing).
#[inline]
pub(crate) fn grow<T>(v: &mut Vec<T>, extra: usize, iteration: usize) -> Result<()> {
    v.try_reserve(extra).map_err(|_| Error::RecordTooLarge { iteration, elements: v.len().saturating_add(extra) })
}

/// Appends `items` to a record at iteration `iteration`, growing it first ([`grow`]).
#[inline]
pub(crate) fn append<T: Copy>(v: &mut Vec<T>, items: &[T], iteration: usize) -> Result<()> {
    grow(v, items.len(), iteration)?;
    v.extend_from_slice(items);
    Ok(())
}

/// Largest number of object points of an image-based run on points (64 rows).
const MAX_POINTS: usize = 32;

/// Runs one simulation of a free-flying camera servoing on `points_o` (object frame) from `c_from_o`
/// towards `cd_from_o` with any [`Law`]. Points behind the camera at the start are an error; later, the run
/// stops and says so.
pub fn simulate_points(points_o: &[Vec3], c_from_o: &Pose, cd_from_o: &Pose, cfg: &Config) -> Result<Run> {
    let mut out = Run::empty(c_from_o);
    (out.final_pose, out.status) = simulate_points_into(points_o, c_from_o, cd_from_o, cfg, &mut out)?;
    Ok(out)
}

/// [`simulate_points`] into any [`Record`]: the final pose and how the run ended.
pub(crate) fn simulate_points_into<R: Record>(
    points_o: &[Vec3],
    c_from_o: &Pose,
    cd_from_o: &Pose,
    cfg: &Config,
    out: &mut R,
) -> Result<(Pose, Status)> {
    let mut model = Points::new(points_o)?;
    if cfg.law != Law::Ibvs {
        cfg.validate()?;
        check_start(points_o, c_from_o, cd_from_o)?;
        let mut ctl = PositionControl::new(cd_from_o, cfg);
        return run(&mut ctl, &mut model, c_from_o, cfg, out);
    }
    if points_o.len() > MAX_POINTS {
        return Err(Error::Invalid {
            input: "points",
            why: format!("at most {MAX_POINTS} points, got {}", points_o.len()),
        });
    }
    check_task(cfg, c_from_o, cd_from_o, points_o)?;
    let mut sensor = Sensor::new(&cfg.camera, &cfg.model, &cfg.noise, cfg.seed);
    // s* and L_{s*} of every point, measured once (as the points model measures them at c*Mo).
    let mut desired = Vec::with_capacity(points_o.len());
    for (index, p) in points_o.iter().enumerate() {
        match sensor.point_c(&(cd_from_o * Point3::from(*p)).coords, false)? {
            Some(point) => desired.push(point),
            None => return Err(Error::PointBehindAt { pose: "cdMo", index, depth: f64::NAN }),
        }
    }
    let measure = Measure::Points { desired };
    match row_capacity("features", points_o.len().saturating_mul(2))? {
        8 => task_run::<8, _, R>(&mut model, sensor, measure, c_from_o, cfg, out),
        16 => task_run::<16, _, R>(&mut model, sensor, measure, c_from_o, cfg, out),
        32 => task_run::<32, _, R>(&mut model, sensor, measure, c_from_o, cfg, out),
        _ => task_run::<64, _, R>(&mut model, sensor, measure, c_from_o, cfg, out),
    }
}

/// Runs the image-based closed loop of a free-flying camera on the features of `model`, from `c_from_o`
/// towards the features seen at `cd_from_o`: `v = −λ L̂⁺ (s − s*)` (vs-core's [`Servo`], `L̂` current,
/// desired or mean) or, with [`Config::secondary`], the hybrid task's `v = v₁ + P v₂`. `cfg.law` must be
/// [`Law::Ibvs`]; up to 64 rows.
pub fn simulate<M: FeatureModel + ?Sized>(
    model: &mut M,
    c_from_o: &Pose,
    cd_from_o: &Pose,
    cfg: &Config,
) -> Result<Run> {
    check_task(cfg, c_from_o, cd_from_o, model.points())?;
    let mut sensor = Sensor::new(&cfg.camera, &cfg.model, &cfg.noise, cfg.seed);
    let mut desired = Rows::default();
    if let Observed::Behind(i) = model.observe(cd_from_o, &mut sensor, false, &mut desired)? {
        return Err(Error::PointBehindAt { pose: "cdMo", index: i, depth: f64::NAN });
    }
    let rows = row_capacity("features", desired.len())?;
    let measure = Measure::Rows { desired, current: Rows::default() };
    let mut out = Run::empty(c_from_o);
    (out.final_pose, out.status) = match rows {
        8 => task_run::<8, M, Run>(model, sensor, measure, c_from_o, cfg, &mut out),
        16 => task_run::<16, M, Run>(model, sensor, measure, c_from_o, cfg, &mut out),
        32 => task_run::<32, M, Run>(model, sensor, measure, c_from_o, cfg, &mut out),
        _ => task_run::<64, M, Run>(model, sensor, measure, c_from_o, cfg, &mut out),
    }?;
    Ok(out)
}

/// What every image-based run checks before it starts: the settings, a law this loop runs, rigid start and
/// goal poses with every point of the model in front of the camera.
fn check_task(cfg: &Config, c_from_o: &Pose, cd_from_o: &Pose, points_o: &[Vec3]) -> Result<()> {
    cfg.validate()?;
    if cfg.law != Law::Ibvs {
        return Err(Error::Invalid {
            input: "law",
            why: format!("a feature model runs the image-based law; {} needs simulate_points", cfg.law.name()),
        });
    }
    crate::projection::check_pose("cMo", c_from_o)?;
    crate::projection::check_pose("cdMo", cd_from_o)?;
    check_start(points_o, c_from_o, cd_from_o)
}

fn task_run<const K: usize, M: FeatureModel + ?Sized, R: Record>(
    model: &mut M,
    sensor: Sensor,
    measure: Measure,
    c_from_o: &Pose,
    cfg: &Config,
    out: &mut R,
) -> Result<(Pose, Status)> {
    let law = match &cfg.secondary {
        None => TaskLaw::Servo(Servo::new(cfg.gain, cfg.interaction)),
        Some(sec) => TaskLaw::Hybrid(
            HybridTask::new(cfg.gain)?.with_projector(sec.projector)?,
            Secondary::Velocity(sec.velocity),
        ),
    };
    let mut ctl = TaskControl::<K> { sensor, law, stack: Stack::new(), measure };
    run(&mut ctl, model, c_from_o, cfg, out)
}

/// Every point of the model in front of the camera at both poses.
fn check_start(points_o: &[Vec3], c_from_o: &Pose, cd_from_o: &Pose) -> Result<()> {
    for (name, pose) in [("cMo", c_from_o), ("cdMo", cd_from_o)] {
        for (i, p) in points_o.iter().enumerate() {
            let z = (pose * Point3::from(*p)).z;
            if !(z > 0.0) {
                return Err(Error::PointBehindAt { pose: name, index: i, depth: z });
            }
        }
    }
    Ok(())
}

/// What one evaluation of the law gave.
enum Eval {
    /// The twist.
    Velocity(Vec6),
    /// Point `usize` is behind the camera.
    Behind(usize),
}

/// A law of the free flyer: measures through the model, stacks, steps vs-core's law.
trait Control<M: FeatureModel + ?Sized> {
    /// The law's twist at `pose` (measurements noisy or not); `points_c` are the model's
    /// [`FeatureModel::points`] in the camera frame at `pose`.
    fn eval(&mut self, model: &mut M, pose: &Pose, points_c: &[Vec3], noisy: bool) -> Result<Eval>;
    /// `s`, `s*` and `e` of the last evaluation.
    fn rows(&self) -> (&[f64], &[f64], &[f64]);
    /// The diagnostics of the last evaluation.
    fn diagnostics(&self) -> Diagnostics;
    /// The primary task's part of the last twist, when there is a secondary task.
    fn primary(&self) -> Option<Vec6>;
}

/// Stacks `current` against `desired` (the same number of rows; [`crate::feature_model::push_rows`]).
pub(crate) fn stack_rows<const K: usize>(stack: &mut Stack<K>, current: &Rows, desired: &Rows) -> vs_core::Result<()> {
    if current.len() != desired.len() {
        return Err(vs_core::Error::SizeMismatch {
            input: "feature rows vs the desired features' rows",
            expected: desired.len(),
            got: current.len(),
        });
    }
    crate::feature_model::push_rows(stack, (&current.s, &current.l), (&desired.s, &desired.l), Some(&current.angles))
}

/// The law of an image-based run (one per run, built once: the size difference does not matter).
#[allow(clippy::large_enum_variant)]
enum TaskLaw<const K: usize> {
    Servo(Servo<K>),
    Hybrid(HybridTask<K, 6>, Secondary<6>),
}

/// How the features of an image-based run reach the stack.
enum Measure {
    /// Any model: its rows of `s` and `L_s` ([`FeatureModel::observe`]) against those it gave at `c*Mo`.
    Rows { desired: Rows, current: Rows },
    /// A [`Points`] model: each point measured by the sensor from its camera-frame coordinates and pushed
    /// onto the stack with its desired image (the same rows as [`Measure::Rows`], without the copies).
    Points { desired: Vec<Point> },
}

/// The image-based controller on a feature model.
struct TaskControl<const K: usize> {
    sensor: Sensor,
    law: TaskLaw<K>,
    stack: Stack<K>,
    measure: Measure,
}

impl<const K: usize, M: FeatureModel + ?Sized> Control<M> for TaskControl<K> {
    fn eval(&mut self, model: &mut M, pose: &Pose, points_c: &[Vec3], noisy: bool) -> Result<Eval> {
        match &mut self.measure {
            Measure::Rows { desired, current } => {
                current.clear();
                if let Observed::Behind(i) = model.observe(pose, &mut self.sensor, noisy, current)? {
                    return Ok(Eval::Behind(i));
                }
                self.stack.clear();
                stack_rows(&mut self.stack, current, desired)?;
            }
            Measure::Points { desired } => {
                self.stack.clear();
                for (i, (p_c, point_star)) in points_c.iter().zip(desired.iter()).enumerate() {
                    let Some(point) = self.sensor.point_c(p_c, noisy)? else {
                        return Ok(Eval::Behind(i));
                    };
                    self.stack.push(&point, point_star, Select::ALL)?;
                }
            }
        }
        Ok(Eval::Velocity(match &mut self.law {
            TaskLaw::Servo(servo) => servo.step(&self.stack)?,
            TaskLaw::Hybrid(task, secondary) => task.step(&self.stack, secondary)?,
        }))
    }

    fn rows(&self) -> (&[f64], &[f64], &[f64]) {
        used(&self.stack)
    }

    fn diagnostics(&self) -> Diagnostics {
        match &self.law {
            TaskLaw::Servo(servo) => *servo.diagnostics(),
            TaskLaw::Hybrid(task, _) => hybrid_diagnostics(task, self.stack.len()),
        }
    }

    fn primary(&self) -> Option<Vec6> {
        match &self.law {
            TaskLaw::Servo(_) => None,
            TaskLaw::Hybrid(task, _) => Some(*task.primary_velocity()),
        }
    }
}

/// The diagnostics of a hybrid step (rank, singular values and gain of its primary task).
fn hybrid_diagnostics<const K: usize>(task: &HybridTask<K, 6>, rows: usize) -> Diagnostics {
    let sv = *task.singular_values();
    let condition = match (sv.first(), sv.iter().take(rows).next_back()) {
        (Some(first), Some(&last)) if last > 0.0 => first / last,
        _ => f64::INFINITY,
    };
    Diagnostics {
        iteration: 0,
        rows,
        error_norm: task.error_norm(),
        task_error_norm: task.task_error().norm(),
        gain: task.lambda(),
        method: Method::Svd,
        rank: task.rank(),
        condition,
        condition_is_bound: false,
        singular_values: Some(sv),
        c_rank: task.rank(),
        c_condition: condition,
        range_fraction: 1.0,
        near_kernel: false,
        velocity_scale: 1.0,
    }
}

/// `s`, `s*` and `e` of the used rows of a stack.
#[inline]
fn used<const N: usize>(st: &Stack<N>) -> (&[f64], &[f64], &[f64]) {
    (st.s().data.into_slice(), st.s_star().data.into_slice(), st.error().data.into_slice())
}

/// The position-based and 2½-D laws on points: vs-core's stacks, one [`Servo`].
struct PositionControl<'a> {
    cfg: &'a Config,
    sensor: Sensor,
    servo: Servo<6>,
    stack: Stack<6>,
    cd_from_o: &'a Pose,
    desired_origin: Option<Point>,
}

impl<'a> PositionControl<'a> {
    fn new(cd_from_o: &'a Pose, cfg: &'a Config) -> Self {
        let sensor = Sensor::new(&cfg.camera, &cfg.model, &cfg.noise, cfg.seed);
        let p = cd_from_o.translation.vector;
        let desired_origin =
            if p.z > 0.0 { sensor.modelled(&cfg.camera.pixel(p.x / p.z, p.y / p.z), p.z).ok() } else { None };
        Self {
            cfg,
            sensor,
            servo: Servo::new(cfg.gain, InteractionSource::Current),
            stack: Stack::new(),
            cd_from_o,
            desired_origin,
        }
    }
}

impl<M: FeatureModel + ?Sized> Control<M> for PositionControl<'_> {
    fn eval(&mut self, _: &mut M, pose: &Pose, points_c: &[Vec3], noisy: bool) -> Result<Eval> {
        // The points are measured (noise draws, points behind the camera) as in the image-based runs.
        for (i, p_c) in points_c.iter().enumerate() {
            if self.sensor.point_c(p_c, noisy)?.is_none() {
                return Ok(Eval::Behind(i));
            }
        }
        position_stack(
            self.cfg.law,
            pose,
            self.cd_from_o,
            &self.sensor,
            self.desired_origin.as_ref(),
            &mut self.stack,
        )?;
        Ok(Eval::Velocity(self.servo.step(&self.stack)?))
    }

    fn rows(&self) -> (&[f64], &[f64], &[f64]) {
        used(&self.stack)
    }

    fn diagnostics(&self) -> Diagnostics {
        *self.servo.diagnostics()
    }

    fn primary(&self) -> Option<Vec6> {
        None
    }
}

/// `points_o` in the camera frame at `c_from_o`, into `out`.
#[inline]
fn to_camera(c_from_o: &Pose, points_o: &[Vec3], out: &mut Vec<Vec3>) {
    out.clear();
    out.extend(points_o.iter().map(|p| (c_from_o * Point3::from(*p)).coords));
}

/// The closed loop: measure, step the law, record, integrate. Returns the final pose and how the run ended.
fn run<M: FeatureModel + ?Sized, C: Control<M>, R: Record>(
    ctl: &mut C,
    model: &mut M,
    c_from_o: &Pose,
    cfg: &Config,
    out: &mut R,
) -> Result<(Pose, Status)> {
    let npts = model.points().len();
    let mut pose = *c_from_o;
    let mut status = Status::Completed;
    // The loop's buffers, reused from one iteration to the next.
    let (mut points_c, mut visible, mut scratch) = (Vec::with_capacity(npts), Vec::new(), Vec::new());
    for k in 0..cfg.iterations {
        if cfg.cancel.is_cancelled() {
            status = Status::Cancelled { iteration: k };
            break;
        }
        to_camera(&pose, model.points(), &mut points_c);
        visible.clear();
        match &cfg.occlusion {
            Some(occ) => {
                let o_from_c = pose.inverse();
                if let Some(point) = occ.check(&cfg.camera, &o_from_c, model.points().iter().copied(), &mut visible)? {
                    status = Status::PointOccluded { iteration: k, point };
                    break;
                }
            }
            None if R::VISIBILITY => visible.extend(points_c.iter().map(|p| cfg.camera.sees(p))),
            None => {}
        }
        let v = match ctl.eval(model, &pose, &points_c, true) {
            Ok(Eval::Velocity(v)) => v,
            Ok(Eval::Behind(point)) => {
                status = Status::PointBehindCamera { iteration: k, point };
                break;
            }
            Err(e) => {
                status = Status::Failed { iteration: k, message: e.to_string() };
                break;
            }
        };
        let (s, s_star, e) = ctl.rows();
        if k == 0 {
            out.start(s_star, cfg.iterations.min(INITIAL_ROWS), npts)?;
        }
        let error_norm = e.iter().map(|x| x * x).sum::<f64>().sqrt();
        let row = Row { s, e, error_norm, v: &v, primary: ctl.primary(), pose: &pose, visible: &visible };
        out.row(k, &row, || ctl.diagnostics())?;
        let next = match cfg.integration {
            Integration::Exponential => {
                let mut next = exp_se3(&v, cfg.dt).inverse() * pose;
                if let Some(w) = cfg.target_twist {
                    next *= exp_se3(&w, cfg.dt);
                }
                next
            }
            Integration::Continuous { substeps } => {
                match continuous_step(ctl, model, &pose, cfg, substeps, &mut scratch) {
                    Ok(next) => next,
                    Err(stop) => {
                        status = stop.at(k.saturating_add(1));
                        break;
                    }
                }
            }
        };
        // A velocity too large to integrate: the run stops on the last pose it could reach.
        if !is_finite_pose(&next) {
            status = Status::Diverged { iteration: k.saturating_add(1) };
            break;
        }
        pose = next;
        if cfg.stop_error.is_some_and(|tol| error_norm < tol) {
            status = Status::Converged { iteration: k };
            break;
        }
    }
    Ok((pose, status))
}

/// Why the continuous integration stopped.
enum Stop {
    Behind(usize),
    Failed(String),
    Cancelled,
}

impl Stop {
    fn at(self, iteration: usize) -> Status {
        match self {
            Stop::Behind(point) => Status::PointBehindCamera { iteration, point },
            Stop::Failed(message) => Status::Failed { iteration, message },
            Stop::Cancelled => Status::Cancelled { iteration },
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
/// `oMc ← oMc · exp(u)` with `u' = dexp⁻¹_{−u}(ξ)` truncated after the double bracket. `points_c` is a
/// scratch buffer (the model's points in the camera frame at each stage).
fn continuous_step<M: FeatureModel + ?Sized, C: Control<M>>(
    ctl: &mut C,
    model: &mut M,
    c_from_o: &Pose,
    cfg: &Config,
    substeps: usize,
    points_c: &mut Vec<Vec3>,
) -> core::result::Result<Pose, Stop> {
    let h = cfg.dt / substeps as f64;
    let mut o_from_c = c_from_o.inverse();
    for _ in 0..substeps {
        if cfg.cancel.is_cancelled() {
            return Err(Stop::Cancelled);
        }
        let mut k = [Vec6::zeros(); 4];
        let mut u = Vec6::zeros();
        for (stage, k_stage) in k.iter_mut().enumerate() {
            let pose = (o_from_c * exp_se3(&u, 1.0)).inverse();
            to_camera(&pose, model.points(), points_c);
            let v = match ctl.eval(model, &pose, points_c, false) {
                Ok(Eval::Velocity(v)) => v,
                Ok(Eval::Behind(p)) => return Err(Stop::Behind(p)),
                Err(e) => return Err(Stop::Failed(e.to_string())),
            };
            // Body twist of the camera relative to a target moving with screw w (object frame).
            let xi = match cfg.target_twist {
                Some(w) => v - vs_core::twist::velocity_twist(&pose) * w,
                None => v,
            };
            let b = bracket(&u, &xi);
            *k_stage = xi + 0.5 * b + bracket(&u, &b) / 12.0;
            u = h * if stage < 2 { 0.5 * *k_stage } else { *k_stage };
        }
        let [k1, k2, k3, k4] = k;
        o_from_c *= exp_se3(&(h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)), 1.0);
    }
    Ok(o_from_c.inverse())
}

/// The stack of the position-based and 2½-D laws (θu of `c*Rc`, as ViSP's runs).
fn position_stack(
    law: Law,
    pose: &Pose,
    cd_from_o: &Pose,
    sensor: &Sensor,
    desired_origin: Option<&Point>,
    stack: &mut Stack<6>,
) -> vs_core::Result<()> {
    let r = RotationKind::CdRc;
    match law {
        Law::PbvsCdTc => pbvs_stack(PbvsKind::CdTc, pose, cd_from_o, r, stack),
        Law::PbvsCTo => pbvs_stack(PbvsKind::CTo, pose, cd_from_o, r, stack),
        _ => {
            let tu = theta_u_feature(pose, cd_from_o, r);
            // The image of the object origin, true depth scaled as the controller models it.
            let p_c = pose.translation.vector;
            let o = sensor.modelled(&sensor.camera().pixel(p_c.x / p_c.z, p_c.y / p_c.z), p_c.z)?;
            let od = desired_origin.copied().unwrap_or(o);
            if law == Law::TwoHalfD {
                TwoHalfD::stack(&o, &od, &tu, stack)
            } else {
                TwoHalfDSecond::stack(&(cd_from_o * pose.inverse()), &o, &od, &tu, stack)
            }
        }
    }
}
