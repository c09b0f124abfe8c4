//! The exception tree: every error of the library is a `VisualServoingError` (a `ValueError`) carrying the
//! core's message, raised as the subclass of its [`ErrorKind`]: `ShapeError`, `NonFiniteError`,
//! `DegenerateGeometryError`, `UrdfError`, `SolverError` or `TrackingError` (values out of their domain raise the base
//! class). An internal bug is a `RuntimeError`, never one of these.

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use vs_core::error::ErrorKind;

create_exception!(visual_servoing, VisualServoingError, PyValueError, "Bad input to the visual-servoing library.");
create_exception!(
    visual_servoing,
    ShapeError,
    VisualServoingError,
    "Sizes that do not fit: a wrong array shape or length, a capacity exceeded, an empty task."
);
create_exception!(visual_servoing, NonFiniteError, VisualServoingError, "A NaN or infinite input.");
create_exception!(
    visual_servoing,
    DegenerateGeometryError,
    VisualServoingError,
    "Geometry that admits no answer: a point on or behind the image plane, collinear points, a degenerate polygon."
);
create_exception!(
    visual_servoing,
    UrdfError,
    VisualServoingError,
    "A URDF file or string that cannot be read or is not a valid kinematic tree."
);
create_exception!(
    visual_servoing,
    TrackingError,
    VisualServoingError,
    "Measurement that lost what it followed: a blob lost or merged with another, a model point matched by no blob."
);
create_exception!(
    visual_servoing,
    SolverError,
    VisualServoingError,
    "A numerical method that failed on valid input: no convergence, a rank loss, RANSAC without consensus."
);

/// The exception of `kind` with message `message`.
pub fn raise(kind: ErrorKind, message: impl Into<String>) -> PyErr {
    let m = message.into();
    match kind {
        ErrorKind::Invalid => VisualServoingError::new_err(m),
        ErrorKind::Shape => ShapeError::new_err(m),
        ErrorKind::NonFinite => NonFiniteError::new_err(m),
        ErrorKind::Degenerate => DegenerateGeometryError::new_err(m),
        ErrorKind::Urdf => UrdfError::new_err(m),
        ErrorKind::Solver => SolverError::new_err(m),
        ErrorKind::Tracking => TrackingError::new_err(m),
    }
}

/// A `VisualServoingError` with this message (an input outside its domain).
pub fn to_py(err: impl std::fmt::Display) -> PyErr {
    raise(ErrorKind::Invalid, err.to_string())
}

/// A `ShapeError` with this message (numpy conversion: an array of the wrong shape or length).
pub fn shape_error(err: impl std::fmt::Display) -> PyErr {
    raise(ErrorKind::Shape, err.to_string())
}

/// An internal error (a bug, never bad input), as a `RuntimeError`.
pub fn internal(err: impl std::fmt::Display) -> PyErr {
    pyo3::exceptions::PyRuntimeError::new_err(format!("internal: {err}"))
}

/// An error that knows its family.
pub trait Classified: std::fmt::Display {
    /// The family, which picks the exception class.
    fn kind(&self) -> ErrorKind;
}

impl Classified for vs_core::Error {
    fn kind(&self) -> ErrorKind {
        vs_core::Error::kind(self)
    }
}

impl Classified for vs_sim::Error {
    fn kind(&self) -> ErrorKind {
        vs_sim::Error::kind(self)
    }
}

/// Maps a core `Result` into a `PyResult`.
pub trait IntoPyResult<T> {
    /// The same value, or the Python exception of the error's family with its message.
    fn py(self) -> PyResult<T>;
}

impl<T, E: Classified> IntoPyResult<T> for Result<T, E> {
    fn py(self) -> PyResult<T> {
        self.map_err(|e| raise(e.kind(), e.to_string()))
    }
}
