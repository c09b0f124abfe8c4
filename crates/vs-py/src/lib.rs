//! Python bindings of visual-servoing: the `visual_servoing._vs` extension module. A thin layer: it converts
//! numpy arrays and maps errors; the logic stays in vs-core and vs-sim.

mod conv;
mod errors;
mod geometry;
mod interaction;

use pyo3::prelude::*;

/// visual_servoing's compiled core.
#[pymodule]
mod _vs {
    #[pymodule_export]
    use crate::errors::VisualServoingError;
    #[pymodule_export]
    use crate::geometry::{exp_se3, log_se3, pose, rotation, skew, theta_u, twist_transform};
    #[pymodule_export]
    use crate::interaction::interaction;

    #[pymodule_export]
    #[allow(non_upper_case_globals)]
    const __version__: &str = env!("CARGO_PKG_VERSION");
}

