//! The exception tree: every error of the library is a `VisualServoingError`, a subclass of `ValueError`,
//! carrying the core's message.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(visual_servoing, VisualServoingError, PyValueError, "Bad input to the visual-servoing library.");

/// Converts a core error into the Python exception with the same message.
pub fn to_py(err: impl std::fmt::Display) -> PyErr {
    VisualServoingError::new_err(err.to_string())
}

/// Maps a core `Result` into a `PyResult`.
pub trait IntoPyResult<T> {
    /// The same value, or the Python exception with the error's message.
    fn py(self) -> PyResult<T>;
}

impl<T, E: std::fmt::Display> IntoPyResult<T> for Result<T, E> {
    fn py(self) -> PyResult<T> {
        self.map_err(to_py)
    }
}
