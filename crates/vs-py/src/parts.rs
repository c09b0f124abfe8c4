//! Objects by parts: every stateful class has `to_parts()` → `(config_json, state_json)` and a static
//! `from_parts(config, state)` that goes through the Rust `from_parts` (which checks both), and pickles as
//! `(Class.from_parts, to_parts())` — a few hundred bytes whatever the history.

use crate::errors::{internal, to_py};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use serde::Serialize;
use serde::de::DeserializeOwned;

/// `(config_json, state_json)`.
pub fn to_parts<C: Serialize, S: Serialize>(config: &C, state: &S) -> PyResult<(String, String)> {
    // A configuration or state always serializes: a failure here is a bug, not bad input.
    let json = |v: Result<String, serde_json::Error>| v.map_err(internal);
    Ok((json(serde_json::to_string(config))?, json(serde_json::to_string(state))?))
}

/// The part named `name` (`"config"` or `"state"`, the arguments of `from_parts`) read back from its JSON.
pub fn part<T: DeserializeOwned>(json: &str, name: &str) -> PyResult<T> {
    serde_json::from_str(json).map_err(|e| to_py(format!("{name}: not a valid part of this class ({e})")))
}

/// `(type(obj).from_parts, parts)`, what `__reduce__` returns.
pub fn reduce<'py>(obj: &Bound<'py, PyAny>, parts: (String, String)) -> PyResult<Bound<'py, PyTuple>> {
    (obj.get_type().getattr("from_parts")?, parts).into_pyobject(obj.py())
}
