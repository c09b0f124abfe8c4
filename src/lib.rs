#![doc = include_str!("../README.md")]
//!
//! This crate is the facade of the workspace: [`vs_core`] (features, interaction matrices, θu/SE(3) math
//! and control laws, `no_std` and allocation-free) and [`vs_sim`] (camera, scene, URDF robots, pose
//! estimation and the closed-loop simulator). Depend on `vs-core` alone on an embedded controller.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub use vs_core;
pub use vs_sim;

/// The user guide's pages (`docs/guide/*.md`), included here so that their `rust` blocks run as doctests.
#[cfg(doctest)]
mod guide {
    #[doc = include_str!("../docs/guide/features.md")]
    mod features {}
    #[doc = include_str!("../docs/guide/laws.md")]
    mod laws {}
    #[doc = include_str!("../docs/guide/pbvs.md")]
    mod pbvs {}
    #[doc = include_str!("../docs/guide/hybrid.md")]
    mod hybrid {}
    #[doc = include_str!("../docs/guide/tracking.md")]
    mod tracking {}
    #[doc = include_str!("../docs/guide/robots.md")]
    mod robots {}
    #[doc = include_str!("../docs/guide/simulation.md")]
    mod simulation {}
}
