#![doc = include_str!("../README.md")]
//!
//! This crate is the facade of the workspace: [`vs_core`] (features, interaction matrices, θu/SE(3) math
//! and control laws, `no_std` and allocation-free) and [`vs_sim`] (camera, scene, URDF robots, pose
//! estimation and the closed-loop simulator). Depend on `vs-core` alone on an embedded controller.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub use vs_core;
pub use vs_sim;
