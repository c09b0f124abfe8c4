//! # vs-sim
//!
//! The simulator side of visual servoing: the projective camera, the scene, robots as URDF kinematic chains,
//! pose estimation, hand-eye calibration and the closed-loop servo simulator. It uses `std`; the
//! per-iteration math lives in allocation-free vs-core.
//!
//! - [`camera`]: pinhole intrinsics, image size, ViSP's radial distortion, the field of view, seeded pixel
//!   noise and quantisation.
//! - [`robot`]: a serial [`Robot`] from a base link to a tip link of a URDF — forward kinematics, `6 × n`
//!   Jacobians (linear rows first) in the base, tip or spatial frame, joint-limit helpers, and a camera on
//!   the tip (`eMc`) or fixed in the base frame (`fMc`). Built once; the hot path allocates nothing.
//! - [`dynamic`]: the one capacity ladder: runtime-sized front-ends of vs-core's fixed-size servos, tasks
//!   and filters, for callers (Python) that learn their sizes at run time.
//! - [`error`]: the crate's [`Error`], which names the offending URDF element or input.
//! - [`joint`]: a chain's movable [`Joint`] — type, placement, axis, position and velocity limits — shared by
//!   the URDF parser and [`Robot`].
//! - [`pose_estimation`]: `cMo` from `n ≥ 4` point correspondences (DLT, P3P/POSIT or the planar homography,
//!   refined by virtual visual servoing), both poses of the planar ambiguity, and RANSAC.
//! - [`projection`]: 3-D lines, circles, spheres, cylinders and planar polygons of the object frame, projected
//!   from `cMo` into vs-core's line, ellipse, cylinder-limb and moment features.
//! - [`image`]: grayscale images (the `image` crate's `GrayImage`), lent to vs-core as `ImageView`s, read
//!   and written as PGM or PNG; [`render`]: ray-cast images of textured planes (ViSP's `vpImageSimulator`),
//!   polygons, discs and dots, anti-aliased, depth-ordered, through the camera's distortion, with blur and
//!   seeded noise, into a caller-owned buffer.
//! - [`scenario`]: the canonical task of every reference run — the 4-point square, scenario A's `cMo` and
//!   `cdMo`, gain 0.5, `dt` = 0.04 s, 400 iterations and the 640 × 480 camera.
//! - [`scene`]: targets and obstacles (on parry3d): visibility of feature points (field of view and
//!   occlusion) and range sensors for the proximity tasks.
//! - [`feature_model`]: what a loop servoes on — a [`feature_model::FeatureModel`] turns `cMo` into rows of
//!   `s`, `L_s`: points through the noisy, miscalibrated sensor, a polygon's edge lines, a sphere's or a
//!   circle's ellipse, polygon moments, closures, mixes.
//! - [`simulator`]: the one free-flying loop, generic over the feature model (IBVS current/desired/mean, a
//!   secondary task through the hybrid task; on points also both PBVS and both 2½-D laws) with ViSP's
//!   exponential integration or the continuous closed loop (RKMK4), camera-model errors, noise, moving
//!   targets and occlusion; [`robot_loop`]: the joint-space loop on a URDF robot through vs-core's
//!   `JointServo` (five configurations), eye-in-hand or with one or several fixed cameras; [`batch`]: many
//!   runs in parallel, deterministic for a seed.
//! - [`hand_eye`]: hand-eye calibration of `eMc` (or `fMc`) from robot and camera poses (Park–Martin, least
//!   squares, then a joint Gauss–Newton refinement).
//!
//! ```
//! use vs_sim::{Robot, JacobianFrame};
//! let ur = Robot::ur5e_like()?;
//! let q = [0.0, -1.2, 1.4, -1.7, -1.57, 0.3];
//! let (base_from_tool, j) = ur.jacobian(&q, JacobianFrame::Base)?;
//! assert_eq!((j.nrows(), j.ncols()), (6, 6));
//! assert!(base_from_tool.translation.vector.norm() < 1.2);
//! # Ok::<(), vs_sim::Error>(())
//! ```
#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::todo, clippy::unimplemented)]

pub mod basis;
pub mod batch;
pub mod blob;
pub mod camera;
pub mod cancel;
pub mod dynamic;
pub mod error;
pub mod feature_model;
pub mod hand_eye;
pub mod image;
pub mod joint;
pub mod photometric_loop;
pub mod pose_estimation;
pub mod projection;
pub mod render;
pub mod rendered_points;
pub mod robot;
pub mod robot_loop;
pub mod scenario;
pub mod scene;
pub mod simulator;
mod sincos;
mod urdf;

pub use error::{Error, Result};
pub use joint::{Joint, JointType, Mimic, PositionLimits};
pub use robot::{CameraMount, JacobianFrame, Robot};
