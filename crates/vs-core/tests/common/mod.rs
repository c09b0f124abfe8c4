//! Shared helpers of vs-core's integration tests: ViSP reference records, finite differences, conversions
//! to dynamic matrices, 3-D geometry and proptest strategies.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector, SMatrix, SVector, Translation3};
use proptest::prelude::*;
use serde_json::Value;
use std::ops::Range;
use std::sync::OnceLock;
use vs_core::math::{Mat3, Mat4, Pose, Vec3, Vec6, pose_from_matrix, wrap_angle};
use vs_core::se3::exp_se3;
use vs_core::theta_u::rotation;

/// ViSP 3.5's image references (`tests/data/visp_images`, with their origin in its README).
pub const VISP_IMAGES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/visp_images");

/// A binary PGM (P5, maxval 255) of [`VISP_IMAGES`]: `(width, height, pixels)`.
pub fn read_pgm(name: &str) -> (usize, usize, Vec<u8>) {
    let bytes = std::fs::read(format!("{VISP_IMAGES}/{name}")).expect("read PGM");
    // Header: four whitespace-separated tokens ("P5", width, height, maxval), then one whitespace byte.
    let mut tokens = Vec::new();
    let mut k = 0;
    while tokens.len() < 4 {
        while bytes[k].is_ascii_whitespace() {
            k += 1;
        }
        let start = k;
        while !bytes[k].is_ascii_whitespace() {
            k += 1;
        }
        tokens.push(std::str::from_utf8(&bytes[start..k]).expect("ascii header").to_string());
    }
    assert_eq!((tokens[0].as_str(), tokens[3].as_str()), ("P5", "255"));
    let (w, h): (usize, usize) = (tokens[1].parse().expect("width"), tokens[2].parse().expect("height"));
    let pixels = bytes[k + 1..].to_vec();
    assert_eq!(pixels.len(), w * h);
    (w, h, pixels)
}

/// Tolerance on every value of ViSP 3.5's records.
pub const VISP_TOL: f64 = 1e-9;

// ---------------------------------------------------------------------------------------------------------
// Conversions and comparisons.

/// A fixed-size matrix as a dynamic one.
pub fn dm<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> DMatrix<f64> {
    DMatrix::from_column_slice(R, C, m.as_slice())
}

/// A fixed-size vector as a dynamic one.
pub fn dv<const R: usize>(v: &SVector<f64, R>) -> DVector<f64> {
    DVector::from_column_slice(v.as_slice())
}

/// A slice as a 1 × n matrix.
pub fn row(v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(1, v.len(), v)
}

/// `a` equals `b` to 1e-14 relative to `1 + |b|`.
pub fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-14 * (1.0 + b.abs())
}

// ---------------------------------------------------------------------------------------------------------
// ViSP 3.5's records.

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

/// Checks `s` and `L`, as returned by `f`, of every record of `tag` to [`VISP_TOL`]; returns the largest
/// error.
pub fn check(tag: &str, mut f: impl FnMut(&Value) -> (DMatrix<f64>, DMatrix<f64>)) -> f64 {
    let mut worst: f64 = 0.0;
    for c in visp(tag) {
        let (s, l) = f(c);
        let id = &c["id"];
        worst = worst.max(assert_close(&format!("{tag} #{id} s"), &s, &row(&nums(&c["s"])), VISP_TOL));
        worst = worst.max(assert_close(&format!("{tag} #{id} L"), &l, &record_l(c), VISP_TOL));
    }
    println!("{tag}: max |Δ| = {worst:e} over {} records", visp(tag).len());
    worst
}

// ---------------------------------------------------------------------------------------------------------
// Finite differences under camera motion.

/// The object seen from the camera after the camera moved with twist `v` for `h`:
/// `c'Mo = exp(v h)⁻¹ cMo` (SCENARIO.md's integration).
pub fn moved(c_from_o: &Pose, v: &Vec6, h: f64) -> Pose {
    exp_se3(v, h).inverse() * c_from_o
}

/// Central finite difference of `s(cMo)` along the camera twist `v`: `(s(+h) − s(−h)) / 2h`.
pub fn fd_rate(s: impl Fn(&Pose) -> DVector<f64>, c_from_o: &Pose, v: &Vec6, h: f64) -> DVector<f64> {
    fd_rate_wrapped(s, &[], c_from_o, v, h)
}

/// [`fd_rate`] with the components `angles` of `s(+h) − s(−h)` wrapped to (−π, π].
pub fn fd_rate_wrapped(
    s: impl Fn(&Pose) -> DVector<f64>,
    angles: &[usize],
    c_from_o: &Pose,
    v: &Vec6,
    h: f64,
) -> DVector<f64> {
    let mut diff = s(&moved(c_from_o, v, h)) - s(&moved(c_from_o, v, -h));
    for &i in angles {
        diff[i] = wrap_angle(diff[i]);
    }
    diff / (2.0 * h)
}

/// Checks `L v` against the finite difference of `s` for the twist `v`, relative to the size of `L v`.
pub fn assert_fd(what: &str, s: impl Fn(&Pose) -> DVector<f64>, l: &DMatrix<f64>, c_from_o: &Pose, v: &Vec6, tol: f64) {
    assert_fd_wrapped(what, s, &[], l, c_from_o, v, tol);
}

/// [`assert_fd`] with the components `angles` of `s` (angles) wrapped in the difference:
/// `L v` against `(s(+h) − s(−h))/2h`, relative to `1 + |L v|`.
pub fn assert_fd_wrapped(
    what: &str,
    s: impl Fn(&Pose) -> DVector<f64>,
    angles: &[usize],
    l: &DMatrix<f64>,
    c_from_o: &Pose,
    v: &Vec6,
    tol: f64,
) {
    let predicted = l * DVector::from_column_slice(v.as_slice());
    let fd = fd_rate_wrapped(s, angles, c_from_o, v, 1e-6);
    let err = (&predicted - &fd).amax() / (1.0 + predicted.amax());
    assert!(err <= tol, "{what}: |L v − ds/dt| / (1+|L v|) = {err:e} > {tol:e}\n L v {predicted}\n fd {fd}");
}

/// A random camera twist with components in [-1, 1] from proptest-like seeds (deterministic helper).
pub fn twist(a: [f64; 6]) -> Vec6 {
    Vec6::from_column_slice(&a)
}

// ---------------------------------------------------------------------------------------------------------
// 3-D geometry.

/// A plane `[n, D]` (`nᵀX + D = 0`) of the object frame in the camera frame (ViSP's `vpLine::changeFrame`).
pub fn plane_to_camera(c_from_o: &Pose, p: &[f64; 4]) -> [f64; 4] {
    let n = c_from_o.rotation * Vec3::new(p[0], p[1], p[2]);
    let d = p[3] - c_from_o.translation.vector.dot(&n);
    [n.x, n.y, n.z, d]
}

/// Two planes through the 3-D line `p + λ u`.
pub fn line_planes(p: &Vec3, u: &Vec3) -> ([f64; 4], [f64; 4]) {
    let u = u.normalize();
    let helper = if u.x.abs() < 0.6 { Vec3::x() } else { Vec3::y() };
    let n1 = u.cross(&helper).normalize();
    let n2 = u.cross(&n1);
    ([n1.x, n1.y, n1.z, -n1.dot(p)], [n2.x, n2.y, n2.z, -n2.dot(p)])
}

// ---------------------------------------------------------------------------------------------------------
// Proptest strategies.

/// A camera pose `cMo` with the object origin at x, y ∈ [−xy, xy], z ∈ `z`, and θu components in [−rot, rot].
pub fn pose_strategy_in(xy: f64, z: Range<f64>, rot: f64) -> impl Strategy<Value = Pose> {
    (prop::array::uniform2(-xy..xy), z, prop::array::uniform3(-rot..rot))
        .prop_map(|(t, z, r)| Pose::from_parts(Translation3::new(t[0], t[1], z), rotation(&Vec3::from(r))))
}

/// A camera pose looking at the object origin from 0.6–2 m, off-axis by up to 0.3 m, tilted up to ~1 rad.
pub fn pose_strategy() -> impl Strategy<Value = Pose> {
    pose_strategy_in(0.3, 0.6..2.0, 0.6)
}

/// A camera twist with components in [−r, r].
pub fn twist_strategy(r: f64) -> impl Strategy<Value = Vec6> {
    prop::array::uniform6(-r..r).prop_map(|a| Vec6::from_column_slice(&a))
}

/// A 3-D vector with components in [−r, r].
pub fn vec_strategy(r: f64) -> impl Strategy<Value = Vec3> {
    prop::array::uniform3(-r..r).prop_map(Vec3::from)
}

/// A (not normalized) direction with components in [−1, 1] and norm above `min_norm`.
pub fn dir_strategy(min_norm: f64) -> impl Strategy<Value = Vec3> {
    prop::array::uniform3(-1.0..1.0f64)
        .prop_filter("non-zero", move |a| Vec3::from(*a).norm() > min_norm)
        .prop_map(Vec3::from)
}
