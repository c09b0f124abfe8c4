//! Pickling by parts: `__reduce__` returns the class's `_from_parts` and the object's (configuration, state)
//! as JSON (a few kB whatever the history); unpickling goes through the Rust `from_parts`, which checks both.

use crate::errors::IntoPyResult;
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
    let parts = (serde_json::to_string(config).py()?, serde_json::to_string(state).py()?);
    (from_parts, parts).into_pyobject(obj.py())
}

/// Reads one part from its JSON.
pub fn part<T: DeserializeOwned>(json: &str) -> PyResult<T> {
    serde_json::from_str(json).py()
}
