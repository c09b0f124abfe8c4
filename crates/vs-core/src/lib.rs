//! # vs-core
//!
//! Visual features and their interaction matrices, `θu` and SE(3) math, and the control laws of visual
//! servoing: everything a control loop calls per iteration, on fixed-size types, allocating nothing.
//! `#![no_std]` (with `libm`); the `std` feature (default) only adds `std::error::Error` plumbing.
//!
//! Conventions (ViSP's): `ṡ = L_s v` with `v = (v, ω)` the camera twist in the current camera frame;
//! `e = s − s*`; poses `a_from_b` (ViSP's `aMb`) map frame-`b` coordinates into frame `a`.
//!
//! ```
//! use vs_core::{features::{point::Point, Select}, stack::Stack};
//! let mut stack = Stack::<8>::new();
//! for (x, y) in [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)] {
//!     let current = Point::new(x + 0.01, y, 0.6)?;
//!     let desired = Point::new(x, y, 0.5)?;
//!     stack.push(&current, &desired, Select::ALL)?;
//! }
//! assert_eq!(stack.interaction().nrows(), 8);
//! # Ok::<(), vs_core::Error>(())
//! ```
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::todo, clippy::unimplemented)]

#[cfg(feature = "std")]
extern crate std;

pub mod diagnostics;
pub mod error;
pub mod estimation;
pub mod features;
pub mod gain;
pub mod hybrid;
pub mod image;
pub mod intrinsics;
pub mod law;
pub mod limits;
pub mod math;
pub mod pbvs;
pub mod photometric;
pub mod robot;
pub mod se3;
#[cfg(feature = "serde")]
pub mod serde_f64;
pub mod solve;
pub mod stack;
pub mod theta_u;
pub mod tracking;
pub mod twist;
pub mod virtual_link;

pub use error::{Error, Result};
