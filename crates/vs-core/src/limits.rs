//! Velocity limits that scale the whole vector so its direction is kept (ViSP's
//! `vpRobot::saturateVelocities`), for camera twists and joint velocities alike.
//!
//! ```
//! # use vs_core::limits::scale_to_limits;
//! # use vs_core::math::Vec6;
//! let v = Vec6::new(2.0, 0.5, 0.0, 0.0, 0.0, 3.0);
//! let (scaled, k) = scale_to_limits(&v, &Vec6::repeat(1.0))?;
//! assert_eq!(k, 1.0 / 3.0); // the worst axis (ω_z) sets the factor
//! assert!((scaled - v / 3.0).norm() < 1e-15);
//! # Ok::<(), vs_core::Error>(())
//! ```

use crate::error::{Error, Result, check_finite};
use nalgebra::SVector;

/// Scales `v` by `k = min(1, min_i limit_i / |v_i|)` so that every `|v_i| ≤ limit_i` while the direction is
/// kept (ViSP's `vpRobot::saturateVelocities`). Limits must be `> 0` (`+∞`: no limit); `v` finite.
pub fn scale_to_limits<const N: usize>(
    v: &SVector<f64, N>,
    limits: &SVector<f64, N>,
) -> Result<(SVector<f64, N>, f64)> {
    check_finite("velocity to scale", v.as_slice())?;
    check_limits(limits)?;
    let mut k = 1.0f64;
    for (x, l) in v.iter().zip(limits.iter()) {
        if x.abs() > *l {
            k = k.min(l / x.abs());
        }
    }
    Ok((v * k, k))
}

/// Checks velocity limits: every entry `> 0` (`+∞`: no limit).
pub fn check_limits<const N: usize>(limits: &SVector<f64, N>) -> Result<()> {
    match limits.iter().find(|l| !(**l > 0.0)) {
        Some(&value) => {
            Err(Error::OutOfRange { input: "velocity limit (limits)", why: "must be > 0 (+∞: none)", value })
        }
        None => Ok(()),
    }
}
