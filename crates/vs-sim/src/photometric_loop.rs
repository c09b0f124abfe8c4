//! Photometric visual servoing of a free-flying camera through rendered images (Collewet & Marchand 2011):
//! the desired image is rendered once at `c*Mo`; each iteration renders the current image, takes its
//! luminance `s = I(x)` inside a border (vs-core's [`Luminance`]), steps vs-core's [`PhotometricServo`]
//! (`v = −λ (H + μ diag H)⁻¹ Lᵀ (s − s*)`) and integrates as the [`crate::simulator`] does,
//! `cMo ← exp(v dt)⁻¹ · cMo`.
//!
//! With [`HessianSource::Desired`] (the default, ViSP's `photometricVisualServoingWithoutVpServo.cpp`) the law
//! uses `L*` of the desired image with a constant depth, computed once, and an iteration only renders and
//! reads `s`; with [`HessianSource::Current`] it forms `L` of each current image. After set-up an iteration
//! allocates nothing but the growth of its record (the image, `s`, `e` and `L` buffers are reused).
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::camera::Camera;
use crate::cancel::Cancel;
use crate::error::{Error, Result};
use crate::image::GrayImage;
use crate::render::{RenderOptions, Renderer, Target, TexturedPlane};
use crate::simulator::{INITIAL_ROWS, Status, check_positive, grow, is_finite_pose};
use vs_core::features::luminance::{DEFAULT_BORDER, Depth, Luminance};
use vs_core::image::ImageView;
use vs_core::math::{Pose, Vec6};
use vs_core::photometric::{HessianSource, PhotometricConfig, PhotometricServo};
use vs_core::se3::exp_se3;

/// Most iterations of a photometric run (each renders an image: beyond, a run would take hours).
pub const MAX_PHOTOMETRIC_ITERATIONS: usize = 1_000_000;

/// The settings of a photometric run. `Default`: ViSP's law (`λ = 30`, `μ = 0.01` then `0.0001` after 89
/// steps, `H` of the desired image), ViSP's border of 10 pixels, `dt = 0.04 s`, 400 iterations, the
/// scenario's camera, ViSP's render (no anti-aliasing, blur or noise) and the depth of the desired pose.
#[derive(Debug, Clone, PartialEq)]
pub struct PhotometricLoopConfig {
    /// The law (vs-core's configuration).
    pub law: PhotometricConfig,
    /// Pixels closer than this to an edge are not features (`≥ 3`).
    pub border: usize,
    /// The constant depth `Z` of the interaction matrix; `None`: the depth of the object origin at the
    /// desired pose (ViSP's example uses the desired distance to the plane).
    pub depth: Option<f64>,
    /// Time step (s).
    pub dt: f64,
    /// Number of iterations, `0..=`[`MAX_PHOTOMETRIC_ITERATIONS`].
    pub iterations: usize,
    /// The simulated camera (intrinsics, image size, distortion).
    pub camera: Camera,
    /// How the images are rendered (anti-aliasing, blur, noise).
    pub render: RenderOptions,
    /// Stop once the mean squared grey-level error `‖e‖² / n` falls below this.
    pub stop_mse: Option<f64>,
    /// Raised by another thread to stop the run before its next iteration ([`Status::Cancelled`]).
    pub cancel: Cancel,
}

impl Default for PhotometricLoopConfig {
    fn default() -> Self {
        Self {
            law: PhotometricConfig::default(),
            border: DEFAULT_BORDER,
            depth: None,
            dt: crate::scenario::DT,
            iterations: crate::scenario::ITERATIONS,
            camera: Camera::scenario(),
            render: RenderOptions::VISP,
            stop_mse: None,
            cancel: Cancel::default(),
        }
    }
}

impl PhotometricLoopConfig {
    /// Checks every setting: the law's `λ` and `μ`, the border, a depth finite and `> 0`, `dt > 0`, the
    /// iteration bound, the camera, the render options, `stop_mse ≥ 0`.
    pub fn validate(&self) -> Result<()> {
        PhotometricServo::from_config(&self.law)?;
        Luminance::new(self.camera.intrinsics, self.border)?
            .region(self.camera.width as usize, self.camera.height as usize)?;
        if let Some(z) = self.depth {
            check_positive("depth", z)?;
        }
        check_positive("dt", self.dt)?;
        if self.iterations > MAX_PHOTOMETRIC_ITERATIONS {
            return Err(Error::Invalid {
                input: "iterations",
                why: format!("at most {MAX_PHOTOMETRIC_ITERATIONS}, got {}", self.iterations),
            });
        }
        self.camera.validate()?;
        self.render.validate()?;
        if let Some(tol) = self.stop_mse {
            crate::simulator::check_non_negative("stop_mse", tol)?;
        }
        Ok(())
    }
}

/// What a photometric run recorded. Row `i` is the state **before** the `i`-th velocity is applied.
#[derive(Debug, Clone, PartialEq)]
pub struct PhotometricRun {
    /// Luminance features `n` (pixels inside the border).
    pub pixels: usize,
    /// `‖e‖ = ‖s − s*‖` (grey levels) per row.
    pub error_norm: Vec<f64>,
    /// The mean squared grey-level error `‖e‖² / n` per row.
    pub mse: Vec<f64>,
    /// The camera twist sent, per row.
    pub velocities: Vec<Vec6>,
    /// `cMo` per row.
    pub poses: Vec<Pose>,
    /// The image at the start pose.
    pub initial_image: GrayImage,
    /// The image at `c*Mo`.
    pub desired_image: GrayImage,
    /// The image at the final pose.
    pub final_image: GrayImage,
    /// `cMo` after the last step.
    pub final_pose: Pose,
    /// How the run ended ([`Status::Converged`] when `stop_mse` was reached; [`Status::Failed`] with the
    /// law's message).
    pub status: Status,
}

impl PhotometricRun {
    /// Number of recorded iterations.
    pub fn len(&self) -> usize {
        self.velocities.len()
    }
    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.velocities.is_empty()
    }
}

/// The translation (m) and rotation (rad) between two poses: `‖t‖` and `θ` of `a · b⁻¹`.
pub fn pose_error(a: &Pose, b: &Pose) -> (f64, f64) {
    let d = a * b.inverse();
    (d.translation.vector.norm(), d.rotation.angle())
}

/// Runs photometric servoing of a free-flying camera on the textured `plane` from `c_from_o` towards the
/// image seen at `cd_from_o` (see the [module documentation](self)).
///
/// Errors, before anything runs: the settings ([`PhotometricLoopConfig::validate`]), poses that are not rigid
/// or not finite, a desired pose whose origin is not in front of the camera (with `depth: None`), a desired
/// image that is uniform inside the border (the plane is not in view: no gradient to servo on).
pub fn simulate_photometric(
    plane: &TexturedPlane,
    c_from_o: &Pose,
    cd_from_o: &Pose,
    cfg: &PhotometricLoopConfig,
) -> Result<PhotometricRun> {
    cfg.validate()?;
    crate::projection::check_pose("cMo", c_from_o)?;
    crate::projection::check_pose("cdMo", cd_from_o)?;
    let z = match cfg.depth {
        Some(z) => z,
        None => {
            let z = cd_from_o.translation.vector.z;
            if !(z > 0.0) {
                return Err(Error::Invalid {
                    input: "cdMo",
                    why: format!("the object origin must be in front of the desired camera (Z = {z}); or give depth"),
                });
            }
            z
        }
    };
    let (w, h) = (cfg.camera.width as usize, cfg.camera.height as usize);
    let lum = Luminance::new(cfg.camera.intrinsics, cfg.border)?;
    let targets = [Target::Plane(plane.clone())];
    let mut renderer = Renderer::new(cfg.camera, cfg.render)?;
    let n = w.saturating_mul(h);
    let mut desired_px = vec![0u8; n];
    renderer.render(&targets, cd_from_o, &mut desired_px)?;
    let desired_view = ImageView::new(&desired_px, w, h)?;
    let features = lum.len(&desired_view)?;
    let (mut s_star, mut l_star) = (vec![0.0; features], vec![[0.0; 6]; features]);
    lum.write(&desired_view, Depth::Constant(z), &mut s_star, &mut l_star)?;
    if l_star.iter().all(|r| r.iter().take(2).all(|x| *x == 0.0)) {
        return Err(Error::Invalid {
            input: "cdMo",
            why: "the desired image is uniform inside the border: the plane is not in view".into(),
        });
    }
    let mut servo = PhotometricServo::from_config(&cfg.law)?;
    let current_l = cfg.law.source == HessianSource::Current;
    let (mut s, mut e) = (vec![0.0; features], vec![0.0; features]);
    let mut l = if current_l { vec![[0.0; 6]; features] } else { Vec::new() };
    let mut image = vec![0u8; n];
    let rows = cfg.iterations.min(INITIAL_ROWS);
    let mut out = PhotometricRun {
        pixels: features,
        error_norm: Vec::new(),
        mse: Vec::new(),
        velocities: Vec::new(),
        poses: Vec::new(),
        initial_image: GrayImage::new(0, 0),
        desired_image: crate::image::from_pixels("desired image", cfg.camera.width, cfg.camera.height, desired_px)?,
        final_image: GrayImage::new(0, 0),
        final_pose: *c_from_o,
        status: Status::Completed,
    };
    grow(&mut out.error_norm, rows, 0)?;
    grow(&mut out.mse, rows, 0)?;
    grow(&mut out.velocities, rows, 0)?;
    grow(&mut out.poses, rows, 0)?;
    let mut pose = *c_from_o;
    for k in 0..cfg.iterations {
        if cfg.cancel.is_cancelled() {
            out.status = Status::Cancelled { iteration: k };
            break;
        }
        renderer.render(&targets, &pose, &mut image)?;
        if k == 0 {
            out.initial_image =
                crate::image::from_pixels("initial image", cfg.camera.width, cfg.camera.height, image.clone())?;
        }
        let view = ImageView::new(&image, w, h)?;
        let step = if current_l {
            lum.write(&view, Depth::Constant(z), &mut s, &mut l)
                .and_then(|_| vs_core::features::luminance::error(&s, &s_star, &mut e))
                .and_then(|_| servo.step(&l, &e, None))
        } else {
            lum.write_values(&view, &mut s)
                .and_then(|_| vs_core::features::luminance::error(&s, &s_star, &mut e))
                .and_then(|_| servo.step(&l_star, &e, None))
        };
        let v = match step {
            Ok(v) => v,
            Err(err) => {
                out.status = Status::Failed { iteration: k, message: err.to_string() };
                break;
            }
        };
        let sq = servo.diagnostics().cost;
        let mse = sq / features as f64;
        grow(&mut out.error_norm, 1, k)?;
        out.error_norm.push(sq.sqrt());
        grow(&mut out.mse, 1, k)?;
        out.mse.push(mse);
        grow(&mut out.velocities, 1, k)?;
        out.velocities.push(v);
        grow(&mut out.poses, 1, k)?;
        out.poses.push(pose);
        let next = exp_se3(&v, cfg.dt).inverse() * pose;
        if !is_finite_pose(&next) {
            out.status = Status::Diverged { iteration: k.saturating_add(1) };
            break;
        }
        pose = next;
        if cfg.stop_mse.is_some_and(|tol| mse < tol) {
            out.status = Status::Converged { iteration: k };
            break;
        }
    }
    renderer.render(&targets, &pose, &mut image)?;
    if out.velocities.is_empty() {
        out.initial_image =
            crate::image::from_pixels("initial image", cfg.camera.width, cfg.camera.height, image.clone())?;
    }
    out.final_image = crate::image::from_pixels("final image", cfg.camera.width, cfg.camera.height, image)?;
    out.final_pose = pose;
    Ok(out)
}
