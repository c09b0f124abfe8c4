//! `visual_servoing.scenario`: vs-sim's canonical task (`vs_sim::scenario`) as numpy arrays and floats, so
//! that Python figures and examples use the very values the Rust tests and benches use.

use pyo3::prelude::*;

/// The canonical task of every reference run: the 4-point square, scenario A's `(cMo, cdMo)`, gain 0.5,
/// dt = 0.04 s, 400 iterations, the 640 × 480 camera with px = py = 800 (vs-sim's `scenario`).
#[pymodule(submodule)]
pub mod scenario {
    use crate::conv::{out_flat, out_pose};
    use crate::sim::PyCamera;
    use numpy::PyArray2;
    use pyo3::prelude::*;
    use vs_sim::scenario as task;

    /// The constant gain `λ`.
    #[pymodule_export]
    const GAIN: f64 = task::GAIN;
    /// The sampling period (s).
    #[pymodule_export]
    const DT: f64 = task::DT;
    /// The number of iterations of a run.
    #[pymodule_export]
    const ITERATIONS: usize = task::ITERATIONS;
    /// The square's side (m).
    #[pymodule_export]
    const SIDE: f64 = task::SIDE;

    /// The square's corners `P1..P4` in the object frame, `(4, 3)`.
    #[pyfunction]
    fn square(py: Python<'_>) -> PyResult<Bound<'_, PyArray2<f64>>> {
        out_flat(py, task::SQUARE.as_flattened().to_vec(), 4, 3)
    }

    /// Scenario A's `(cMo, cdMo)`, two 4×4 arrays.
    #[pyfunction]
    fn poses_a(py: Python<'_>) -> (Bound<'_, PyArray2<f64>>, Bound<'_, PyArray2<f64>>) {
        let (c_from_o, cd_from_o) = task::poses_a();
        (out_pose(py, &c_from_o), out_pose(py, &cd_from_o))
    }

    /// The scenario's camera (the defaults of `Camera()`).
    #[pyfunction]
    fn camera() -> PyCamera {
        PyCamera { inner: task::camera() }
    }
}
