//! Shared helpers of vs-core's integration tests: ViSP reference records and finite differences.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector};
use serde_json::Value;
use std::sync::OnceLock;
use vs_core::math::{Mat3, Mat4, Pose, Vec6, pose_from_matrix};
use vs_core::se3::exp_se3;

/// All ViSP records (`tests/data/visp_interaction.json`).
pub fn visp_cases() -> &'static [Value] {
    static CASES: OnceLock<Vec<Value>> = OnceLock::new();
    CASES.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/visp_interaction.json");
        let text = std::fs::read_to_string(path).expect("read ViSP reference data");
        let v: Value = serde_json::from_str(&text).expect("parse ViSP reference data");
        v["cases"].as_array().expect("cases").clone()
    })
}

/// The ViSP records of one feature tag.
pub fn visp(feature: &str) -> Vec<&'static Value> {
    let out: Vec<_> = visp_cases().iter().filter(|c| c["feature"] == feature).collect();
    assert!(!out.is_empty(), "no ViSP record for {feature}");
    out
}

/// A JSON number array as `Vec<f64>`.
pub fn nums(v: &Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(|x| x.as_f64().expect("number")).collect()
}

/// A JSON number.
pub fn num(v: &Value) -> f64 {
    v.as_f64().expect("number")
}

/// A row-major flat array as a matrix.
pub fn mat(v: &Value, rows: usize, cols: usize) -> DMatrix<f64> {
    let n = nums(v);
    assert_eq!(n.len(), rows * cols);
    DMatrix::from_row_slice(rows, cols, &n)
}

/// The record's `L` with its shape.
pub fn record_l(c: &Value) -> DMatrix<f64> {
    let shape = nums(&c["L_shape"]);
    mat(&c["L"], shape[0] as usize, shape[1] as usize)
}

/// A row-major 3×3.
pub fn mat3(v: &Value) -> Mat3 {
    Mat3::from_row_slice(&nums(v))
}

/// A row-major 4×4 rigid transform.
pub fn pose(v: &Value) -> Pose {
    pose_from_matrix("reference pose", &Mat4::from_row_slice(&nums(v))).expect("rigid transform")
}

/// Largest absolute difference, panicking with context when above `tol`.
pub fn assert_close(what: &str, got: &DMatrix<f64>, want: &DMatrix<f64>, tol: f64) -> f64 {
    assert_eq!(got.shape(), want.shape(), "{what}: shape");
    let err = (got - want).abs().max();
    assert!(err <= tol, "{what}: max |Δ| = {err:e} > {tol:e}\n got {got}\nwant {want}");
    err
}

/// The object seen from the camera after the camera moved with twist `v` for `h`:
/// `c'Mo = exp(v h)⁻¹ cMo` (SCENARIO.md's integration).
pub fn moved(c_from_o: &Pose, v: &Vec6, h: f64) -> Pose {
    exp_se3(v, h).inverse() * c_from_o
}

/// Central finite difference of `s(cMo)` along the camera twist `v`: `(s(+h) − s(−h)) / 2h`.
pub fn fd_rate(s: impl Fn(&Pose) -> DVector<f64>, c_from_o: &Pose, v: &Vec6, h: f64) -> DVector<f64> {
    (s(&moved(c_from_o, v, h)) - s(&moved(c_from_o, v, -h))) / (2.0 * h)
}

/// Checks `L v` against the finite difference of `s` for the twist `v`, relative to the size of `L v`.
pub fn assert_fd(what: &str, s: impl Fn(&Pose) -> DVector<f64>, l: &DMatrix<f64>, c_from_o: &Pose, v: &Vec6, tol: f64) {
    let v_dyn = DVector::from_column_slice(v.as_slice());
    let predicted = l * v_dyn;
    let fd = fd_rate(s, c_from_o, v, 1e-6);
    let scale = 1.0 + predicted.amax();
    let err = (&predicted - &fd).amax() / scale;
    assert!(err <= tol, "{what}: |L v − ds/dt| / (1+|L v|) = {err:e} > {tol:e}\n L v {predicted}\n fd {fd}");
}

/// A random camera twist with components in [-1, 1] from proptest-like seeds (deterministic helper).
pub fn twist(a: [f64; 6]) -> Vec6 {
    Vec6::from_column_slice(&a)
}
