//! Helpers shared by vs-sim's integration tests (`mod common;` in each test that needs them). The
//! scenario itself (square, poses, camera) is `vs_sim::scenario`.
#![allow(dead_code)] // each test binary uses its own subset

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use vs_core::math::{Pose, Vec3};

/// A draw of `N(0, σ²)`.
pub fn gaussian(rng: &mut ChaCha8Rng, sigma: f64) -> f64 {
    let z: f64 = rng.sample(StandardNormal);
    sigma * z
}

/// A draw of `U[a, b)`.
pub fn uniform(rng: &mut ChaCha8Rng, a: f64, b: f64) -> f64 {
    rng.random_range(a..b)
}

/// A random unit vector (rejection sampling in the unit ball's shell `0.1 < ‖v‖ < 1`).
pub fn random_unit(rng: &mut ChaCha8Rng) -> Vec3 {
    loop {
        let v = Vec3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        if v.norm() > 0.1 && v.norm() < 1.0 {
            return v.normalize();
        }
    }
}

/// `‖A − B‖_F` of the two homogeneous matrices.
pub fn pose_error(a: &Pose, b: &Pose) -> f64 {
    (a.to_homogeneous() - b.to_homogeneous()).norm()
}
