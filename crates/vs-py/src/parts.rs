//! Pickling by parts: `__reduce__` returns the class's `_from_parts` and the object's (configuration, state)
//! as JSON (a few kB whatever the history); unpickling goes through the Rust `from_parts`, which checks both.

use crate::errors::to_py;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// `(type(obj)._from_parts, (config_json, state_json))`.
pub fn reduce<'py, C: Serialize, S: Serialize>(
    obj: &Bound<'py, PyAny>,
    config: &C,
    state: &S,
) -> PyResult<Bound<'py, PyTuple>> {
    let from_parts = obj.get_type().getattr("_from_parts")?;
    // A configuration or state always serializes: a failure here is a bug, not bad input.
    let json = |v: Result<String, serde_json::Error>| v.map_err(|e| PyRuntimeError::new_err(format!("internal: {e}")));
    let parts = (json(serde_json::to_string(config))?, json(serde_json::to_string(state))?);
    (from_parts, parts).into_pyobject(obj.py())
}

/// Reads one part from its JSON.
pub fn part<T: DeserializeOwned>(json: &str) -> PyResult<T> {
    serde_json::from_str(json).map_err(|e| to_py(format!("pickled parts are not a valid configuration or state: {e}")))
}
