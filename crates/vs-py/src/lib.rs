//! Python bindings of visual-servoing: the `visual_servoing._vs` extension module. A thin layer: it converts
//! numpy arrays and maps errors; the logic stays in vs-core and vs-sim.
#![deny(clippy::unwrap_used, clippy::expect_used, clippy::panic, clippy::todo, clippy::unimplemented)]

mod control;
mod conv;
mod errors;
mod estimation;
mod features;
mod geometry;
mod hybrid;
mod image;
mod interrupt;
mod joint_servo;
mod moments;
mod parts;
mod pbvs;
mod photometric;
mod pixel_loop;
mod pose;
mod projection;
mod robot;
mod robot_loop;
mod scenario;
mod sim;
mod tracking;

use pyo3::prelude::*;

/// visual_servoing's compiled core.
#[pymodule]
mod _vs {
    #[pymodule_export]
    use crate::control::{PyDiagnostics, PyGain, PyServo};
    #[pymodule_export]
    use crate::errors::{
        DegenerateGeometryError, NonFiniteError, ShapeError, SolverError, TrackingError, UrdfError, VisualServoingError,
    };
    #[pymodule_export]
    use crate::estimation::{PyDepthEstimator, PyOnlineInteraction, interaction_from_samples, learn_interaction};
    #[pymodule_export]
    use crate::features::{PyFeature, features};
    #[pymodule_export]
    use crate::geometry::{exp_se3, log_se3, pose, rotation, skew, theta_u, twist_transform};
    #[pymodule_export]
    use crate::hybrid::{PyHybridTask, PyJointLimits, PySecondary, PyVirtualLink};
    #[pymodule_export]
    use crate::image::image;
    #[pymodule_export]
    use crate::joint_servo::PyJointServo;
    #[pymodule_export]
    use crate::moments::{PyMoments, moments};
    #[pymodule_export]
    use crate::pbvs::{PyPbvs, PyTwoHalfD, PyTwoHalfDSecond};
    #[pymodule_export]
    use crate::photometric::{PyLuminanceBasis, PyPhotometricServo, luminance};
    #[pymodule_export]
    use crate::pixel_loop::{simulate_photometric, simulate_points_rendered};
    #[pymodule_export]
    use crate::pose::{calibrate_eye_in_hand, calibrate_eye_to_hand, estimate_pose, refine_pose};
    #[pymodule_export]
    use crate::projection::{PyScene, project_circle, project_cylinder, project_line, project_polygon, project_sphere};
    #[pymodule_export]
    use crate::robot::PyRobot;
    #[pymodule_export]
    use crate::robot_loop::simulate_robot;
    #[pymodule_export]
    use crate::scenario::scenario;
    #[pymodule_export]
    use crate::sim::{PyCamera, calibration_study, convergence_map, simulate_points, simulate_task};
    #[pymodule_export]
    use crate::tracking::{PyIntegrator, PyKalmanFilter, PyRateEstimator, PyTracker};

    /// ViSP's luminance border, the default of `interaction.luminance`.
    #[pymodule_export]
    const DEFAULT_LUMINANCE_BORDER: usize = vs_core::features::luminance::DEFAULT_BORDER;

    #[pymodule_export]
    #[allow(non_upper_case_globals)]
    const __version__: &str = env!("CARGO_PKG_VERSION");
}
