//! The one error type of vs-core: every fallible call says which input was wrong and why.

use nalgebra::{SMatrix, SVector};

/// Result alias used throughout vs-core.
pub type Result<T, E = Error> = core::result::Result<T, E>;

/// What was wrong with an input. Messages name the input and the value that was rejected.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A depth (`Z`) that is zero, negative or not finite: the point is not in front of the camera.
    #[error("depth {input} must be finite and > 0, got {value}")]
    NonPositiveDepth {
        /// Which depth (e.g. `"Z"`, `"Z*"`, `"point 2 Z"`).
        input: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A NaN or ±∞ where a finite number is required.
    #[error("{input} must be finite, got {value}")]
    NonFinite {
        /// Which input.
        input: &'static str,
        /// The first non-finite value found.
        value: f64,
    },
    /// A value outside its admissible domain (e.g. a negative radius, a zero focal length).
    #[error("{input} is out of range: {why} (got {value})")]
    OutOfRange {
        /// Which input.
        input: &'static str,
        /// What the domain is.
        why: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A 3×3 block that is not a rotation matrix.
    #[error(
        "{input} is not a rotation matrix: ‖RᵀR − I‖ = {orthogonality_error:.3e} (must be ≤ 1e-6), det R = {det} (must be > 0)"
    )]
    NotARotation {
        /// Which input.
        input: &'static str,
        /// Frobenius norm of `RᵀR − I`.
        orthogonality_error: f64,
        /// Determinant.
        det: f64,
    },
    /// A 4×4 matrix whose last row is not `[0 0 0 1]`.
    #[error("{input} is not a rigid transform: last row must be [0, 0, 0, 1], got {last_row:?}")]
    NotRigidTransform {
        /// Which input.
        input: &'static str,
        /// The last row that was found.
        last_row: [f64; 4],
    },
    /// A polygon with fewer than three vertices.
    #[error("a polygon needs at least 3 vertices, got {count}")]
    TooFewVertices {
        /// Number of vertices given.
        count: usize,
    },
    /// A degenerate object: zero area (polygon) or zero moment `m00`.
    #[error("{input} is degenerate: {why}")]
    Degenerate {
        /// Which input.
        input: &'static str,
        /// What makes it degenerate.
        why: &'static str,
    },
    /// A polygon two of whose edges cross, touch or overlap: it is not simple, and its Green's-theorem
    /// moments are not those of a region. Edge `k` joins vertex `k` to vertex `k + 1` (the last to vertex 0).
    #[error(
        "{input} is degenerate: edges {} and {} intersect, so it is not a simple polygon (edge k joins vertex k \
         to vertex k + 1, the last edge to vertex 0)",
        .edges[0], .edges[1]
    )]
    SelfIntersecting {
        /// Which polygon.
        input: &'static str,
        /// The two edges (the lower index first).
        edges: [usize; 2],
    },
    /// A polygon with a vertex given twice (the contour is closed automatically: the first vertex is not
    /// repeated at the end).
    #[error(
        "{input} is degenerate: vertices {} and {} coincide, so it is not a simple polygon (give each vertex \
         once: the contour is closed automatically)",
        .vertices[0], .vertices[1]
    )]
    RepeatedVertex {
        /// Which polygon.
        input: &'static str,
        /// The two vertices (the lower index first).
        vertices: [usize; 2],
    },
    /// More rows or elements than a fixed-capacity buffer holds.
    #[error("{input} needs {needed} entries but its capacity is {capacity}")]
    CapacityExceeded {
        /// Which buffer.
        input: &'static str,
        /// Entries needed.
        needed: usize,
        /// Capacity.
        capacity: usize,
    },
    /// A stack with no row selected.
    #[error("the feature stack is empty: add at least one feature with at least one selected component")]
    EmptyStack,
    /// A current and a desired feature that cannot be compared.
    #[error(
        "stack entry {index}: current feature `{current}` ({current_dim} components) does not match desired feature `{desired}` ({desired_dim} components)"
    )]
    InconsistentStack {
        /// Index of the entry in the stack.
        index: usize,
        /// Name of the current feature.
        current: &'static str,
        /// Its size.
        current_dim: usize,
        /// Name of the desired feature.
        desired: &'static str,
        /// Its size.
        desired_dim: usize,
    },
    /// A selection naming a component the feature does not have.
    #[error("selection of `{feature}` names component {component}, but the feature has {dim} components")]
    SelectionOutOfRange {
        /// Name of the feature.
        feature: &'static str,
        /// The component asked for.
        component: usize,
        /// The feature's size.
        dim: usize,
    },
    /// Two sizes that must agree do not.
    #[error("{input}: expected {expected} entries, got {got}")]
    SizeMismatch {
        /// Which input.
        input: &'static str,
        /// Size required.
        expected: usize,
        /// Size given.
        got: usize,
    },
    /// A name (of an enum variant: an interaction source, an inversion…) that is not one of the accepted ones.
    #[error("{input} must be one of {accepted}")]
    UnknownName {
        /// What was being named.
        input: &'static str,
        /// The accepted names.
        accepted: &'static str,
    },
    /// A configuration asks for an input that was never supplied (e.g. a user-defined interaction matrix).
    #[error("{input} is required but was not set: {why}")]
    NotSet {
        /// Which input.
        input: &'static str,
        /// How to supply it.
        why: &'static str,
    },
}

/// The family of an [`Error`] (and of vs-sim's), for callers that branch on what went wrong rather than on
/// the message; the Python exception classes map one to one onto it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ErrorKind {
    /// A value outside its domain: a gain ≤ 0, a tolerance ≥ 1, a matrix that is not a rotation, an
    /// unknown name, a setting that was never given.
    Invalid,
    /// Sizes that do not fit: a wrong length, a capacity exceeded, an empty stack, mismatched rows.
    Shape,
    /// A NaN or infinite input.
    NonFinite,
    /// Geometry that admits no answer: a point on or behind the image plane, too few or collinear
    /// points, a degenerate polygon, an isotropic object's orientation.
    Degenerate,
    /// A robot description (URDF) that cannot be read or is not a valid tree (vs-sim).
    Urdf,
    /// A numerical method that failed on valid input: no convergence, a rank loss the law cannot
    /// handle, RANSAC without a consensus.
    Solver,
    /// Measurement that lost what it followed: a blob lost or merged with another, a model point that no
    /// blob matches unambiguously (vs-sim).
    Tracking,
}

impl Error {
    /// The family of this error. A value refused for being outside its domain is `NonFinite` when it is
    /// NaN or ±∞: the caller's problem is the non-finite number, whatever the domain.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::NonFinite { .. } => ErrorKind::NonFinite,
            Error::OutOfRange { value, .. } | Error::NonPositiveDepth { value, .. } if !value.is_finite() => {
                ErrorKind::NonFinite
            }
            Error::NonPositiveDepth { .. }
            | Error::TooFewVertices { .. }
            | Error::Degenerate { .. }
            | Error::SelfIntersecting { .. }
            | Error::RepeatedVertex { .. } => ErrorKind::Degenerate,
            Error::CapacityExceeded { .. }
            | Error::EmptyStack
            | Error::InconsistentStack { .. }
            | Error::SelectionOutOfRange { .. }
            | Error::SizeMismatch { .. } => ErrorKind::Shape,
            Error::OutOfRange { .. }
            | Error::NotARotation { .. }
            | Error::NotRigidTransform { .. }
            | Error::NotSet { .. }
            | Error::UnknownName { .. } => ErrorKind::Invalid,
        }
    }
}

/// Checks that every value is finite, naming `input` otherwise.
#[inline]
pub fn check_finite(input: &'static str, values: &[f64]) -> Result<()> {
    // `v · 0` is ±0 for a finite `v` and NaN for ±∞ or NaN: one multiply-add per value and no branch; the
    // slow search only runs on failure.
    let mut acc = 0.0f64;
    for v in values {
        acc += v * 0.0;
    }
    if acc == 0.0 {
        return Ok(());
    }
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(Error::NonFinite { input, value }),
        None => Ok(()),
    }
}

/// Checks a depth: finite and strictly positive.
#[inline]
pub fn check_depth(input: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 { Ok(()) } else { Err(Error::NonPositiveDepth { input, value }) }
}

/// Checks a relative rank tolerance: finite and in `[0, 1)`.
#[inline]
pub(crate) fn check_tolerance(input: &'static str, tolerance: f64) -> Result<()> {
    if tolerance.is_finite() && (0.0..1.0).contains(&tolerance) {
        Ok(())
    } else {
        Err(Error::OutOfRange { input, why: "must be finite and in [0, 1)", value: tolerance })
    }
}

/// Checks a covariance matrix: finite, exactly symmetric (the filters symmetrise it at every update),
/// non-negative variances and positive semi-definite up to rounding (its correlation matrix `+ 1e-9 I` has a
/// Cholesky factor; a zero variance must have a zero row).
pub(crate) fn check_covariance<const N: usize>(input: &'static str, p: &SMatrix<f64, N, N>) -> Result<()> {
    check_finite(input, p.as_slice())?;
    for i in 0..N {
        for j in 0..i {
            if p[(i, j)] != p[(j, i)] {
                return Err(Error::OutOfRange { input, why: "must be symmetric", value: p[(i, j)] - p[(j, i)] });
            }
        }
        if !(p[(i, i)] >= 0.0) {
            return Err(Error::OutOfRange { input, why: "variances (diagonal) must be ≥ 0", value: p[(i, i)] });
        }
    }
    let scale = SVector::<f64, N>::from_fn(|i, _| if p[(i, i)] > 0.0 { 1.0 / libm::sqrt(p[(i, i)]) } else { 0.0 });
    let mut c = SMatrix::<f64, N, N>::from_fn(|i, j| p[(i, j)] * scale[i] * scale[j]);
    for i in 0..N {
        if p[(i, i)] == 0.0 {
            if let Some(&value) = p.row(i).iter().find(|v| **v != 0.0) {
                return Err(Error::OutOfRange { input, why: "a zero variance needs a zero row", value });
            }
            c[(i, i)] = 1.0;
        }
        c[(i, i)] += 1e-9;
    }
    // nalgebra's Cholesky factor exists iff the (regularised) correlation matrix is positive definite; the
    // reported value is its smallest diagonal entry.
    if c.cholesky().is_none() {
        let value = (0..N).map(|i| c[(i, i)] - 1e-9).fold(f64::INFINITY, f64::min);
        return Err(Error::OutOfRange { input, why: "must be positive semi-definite", value });
    }
    Ok(())
}
