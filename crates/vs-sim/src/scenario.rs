//! The canonical task every reference run shares (ViSP 3.5's runs, the chapter's Figure 6.10 kind of task):
//! a 4-point square, scenario A's large-rotation start, the constant gain, the sampling period, the run
//! length and the camera. Tests, benches, examples and the Python `visual_servoing.scenario` read them here.
//!
//! Poses are `(t, θu)` with `θu` in degrees as the scenario writes them, built by vs-core's `θu` rotation
//! ([`vs_core::theta_u::rotation`]) exactly as the Python `pose` does.
//!
//! ```
//! use vs_sim::scenario;
//! use vs_sim::simulator::{Config, simulate_points};
//! let (c_from_o, cd_from_o) = scenario::poses_a();
//! let cfg = Config { iterations: scenario::ITERATIONS, dt: scenario::DT, ..Config::default() };
//! let run = simulate_points(&scenario::square(), &c_from_o, &cd_from_o, &cfg)?;
//! assert!(run.first_below(1e-3).is_some(), "scenario A converges with IBVS");
//! # Ok::<(), vs_sim::Error>(())
//! ```

use crate::camera::Camera;
use vs_core::math::{Pose, Vec3, pose_from_parts};
use vs_core::theta_u::rotation;

/// The square's side (m), in the object plane `Z_o = 0`.
pub const SIDE: f64 = 0.2;

/// The square's corners `P1..P4` in the object frame (m): `(∓0.1, ∓0.1, 0)`, counter-clockwise from `P1`.
pub const SQUARE: [[f64; 3]; 4] = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]];

/// Scenario A's initial pose `cMo` as `(t (m), θu (degrees))`: `(-0.1, -0.1, 1.0, 40°, 10°, 60°)`.
pub const A_START: ([f64; 3], [f64; 3]) = ([-0.1, -0.1, 1.0], [40.0, 10.0, 60.0]);

/// The desired pose `cdMo` as `(t (m), θu (degrees))`: the square 0.5 m in front, parallel to the image.
pub const DESIRED: ([f64; 3], [f64; 3]) = ([0.0, 0.0, 0.5], [0.0, 0.0, 0.0]);

/// The constant gain `λ` of `v = −λ L̂⁺ e` [6.67]: vs-core's default gain.
pub const GAIN: f64 = vs_core::gain::DEFAULT_GAIN;

/// The sampling period (s).
pub const DT: f64 = 0.04;

/// The number of iterations of a run.
pub const ITERATIONS: usize = 400;

/// [`SQUARE`] as points.
pub fn square() -> [Vec3; 4] {
    SQUARE.map(Vec3::from)
}

/// A pose from a translation (m) and `θu` in degrees, as the scenario writes them.
pub fn pose_deg(t: [f64; 3], theta_u_deg: [f64; 3]) -> Pose {
    pose_from_parts(&Vec3::from(t), &rotation(&Vec3::from(theta_u_deg.map(f64::to_radians))))
}

/// Scenario A's `(cMo, cdMo)`: [`A_START`] and [`DESIRED`].
pub fn poses_a() -> (Pose, Pose) {
    (pose_deg(A_START.0, A_START.1), pose_deg(DESIRED.0, DESIRED.1))
}

/// The scenario's camera, [`Camera::scenario`]: `px = py = 800`, `(u0, v0) = (320, 240)`, 640 × 480.
pub fn camera() -> Camera {
    Camera::scenario()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulator::Config;

    #[test]
    fn the_simulator_defaults_are_the_scenario() {
        let cfg = Config::default();
        assert_eq!(cfg.gain, vs_core::gain::Gain::constant(GAIN).unwrap());
        assert_eq!(cfg.dt, DT);
        assert_eq!(cfg.iterations, ITERATIONS);
        assert_eq!(cfg.camera, camera());
        assert_eq!(square()[2] - square()[0], Vec3::new(SIDE, SIDE, 0.0));
    }
}
