//! Pose `cMo` from `n ≥ 4` 2-D/3-D point correspondences, for position-based and 2½-D servoing [6.41].
//!
//! A linear start is refined by virtual visual servoing (Gauss–Newton on the reprojection error, driven by the
//! point interaction matrix [6.16]) [MAR 02]:
//!
//! | object points | linear start | candidates returned |
//! |---|---|---|
//! | non-coplanar, `n ≥ 6` | DLT of the `3 × 4` projection matrix, Hartley-normalized [HAR 03, §7.1] | one |
//! | non-coplanar, `n = 4, 5` | P3P on the widest triangle [HAR 94], POSIT [DEM 95], the two poses of the best-fit plane | the best, and another local minimum if one was found |
//! | coplanar, `n ≥ 4` | normalized-DLT homography [HAR 03, Alg. 4.2] decomposed by IPPE [COL 14] | both poses of the planar ambiguity [SCH 06], each refined |
//!
//! 4 coplanar points give a poorly conditioned estimate (the chapter's Figure 6.6): the two minima of the planar
//! ambiguity come close in residual as the target is seen from further away, and noise flips between them. Both
//! are returned, best first, so the caller can pick (for instance the one closest to the previous frame's).
//!
//! Correspondences are given in normalized coordinates `x = X/Z` ([`Correspondences::normalized`]) or in
//! pixels with [`Intrinsics`] ([`Correspondences::pixels`]); residuals and RANSAC thresholds are in the same
//! units as the input. [`estimate_pose_ransac`] wraps it all in RANSAC [FIS 81] with a seeded generator.
//!
//! ```
//! use vs_core::math::{Pose, Vec2, Vec3};
//! use vs_sim::pose_estimation::{Correspondences, PoseOptions, estimate_pose};
//! let c_from_o = Pose::new(Vec3::new(0.05, -0.02, 0.6), Vec3::new(0.3, -0.2, 0.1));
//! let object = [(-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)].map(|(x, y)| Vec3::new(x, y, 0.0));
//! let image = object.map(|p| {
//!     let q = c_from_o * nalgebra::Point3::from(p);
//!     Vec2::new(q.x / q.z, q.y / q.z)
//! });
//! let solution = estimate_pose(&Correspondences::normalized(&image, &object)?, &PoseOptions::default())?;
//! assert!(solution.coplanar && solution.alternative.is_some());
//! let error = (solution.best.c_from_o.to_homogeneous() - c_from_o.to_homogeneous()).norm();
//! assert!(error < 1e-9 && solution.best.residual < 1e-12);
//! # Ok::<(), vs_sim::Error>(())
//! ```
//!
//! References: [MAR 02] Marchand & Chaumette, *Virtual visual servoing*, Eurographics 2002;
//! [HAR 03] Hartley & Zisserman, *Multiple View Geometry*, 2nd ed.; [DEM 95] DeMenthon & Davis, *Model-based
//! object pose in 25 lines of code*, IJCV 1995; [COL 14] Collins & Bartoli, *Infinitesimal plane-based pose
//! estimation*, IJCV 2014; [HAR 94] Haralick et al., *Review and analysis of solutions of the three point
//! perspective pose estimation problem*, IJCV 1994; [SCH 06] Schweighofer & Pinz, *Robust pose estimation from a planar target*, PAMI
//! 2006; [FIS 81] Fischler & Bolles, *Random sample consensus*, CACM 1981.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

mod dlt;
mod homography;
mod p3p;
mod posit;
mod ransac;
mod vvs;

pub use ransac::{MAX_TRIALS, RansacEstimate, RansacOptions, estimate_pose_ransac};

use crate::error::{Error, Result};
use crate::projection::{check_points, check_pose};
use nalgebra::{DMatrix, Point3, Rotation3};
use vs_core::intrinsics::Intrinsics;
use vs_core::math::{Mat3, Pose, Vec2, Vec3, pose_from_parts};

/// Singular values of the centred object cloud below this fraction of the largest one count as zero when
/// testing for collinearity.
const COLLINEAR_TOLERANCE: f64 = 1e-9;

/// Two refined candidates closer than this (Frobenius norm of the difference of their `4 × 4` matrices) are
/// the same local minimum.
const SAME_MINIMUM: f64 = 1e-6;

/// Validated 2-D/3-D point correspondences ("parse, don't validate": built once, then every estimator takes
/// them as they are).
///
/// Image points are stored in normalized coordinates together with the scale `(px, py)` (or `(1, 1)`) that
/// turns normalized errors into the input's units, so residuals and thresholds read in those units.
#[derive(Debug, Clone)]
pub struct Correspondences {
    image: Vec<Vec2>,
    object: Vec<Vec3>,
    scale: Vec2,
    /// Singular values of the centred `n × 3` object cloud, descending.
    spread: [f64; 3],
    /// The best-fit plane of the object points: origin at their centroid, `z` along the normal.
    o_from_plane: Pose,
}

impl Correspondences {
    /// Correspondences between normalized image points `(x, y) = (X/Z, Y/Z)` and 3-D points in the object frame.
    ///
    /// Errors: fewer than 4 points, different lengths, a non-finite value, all object points collinear.
    pub fn normalized(image: &[Vec2], object: &[Vec3]) -> Result<Self> {
        Self::build(image.to_vec(), object, Vec2::new(1.0, 1.0), "image points")
    }

    /// Correspondences between pixel measurements `(u, v)` seen through `cam` and 3-D points in the object
    /// frame. Residuals and thresholds are then in pixels.
    ///
    /// Errors: as [`Correspondences::normalized`].
    pub fn pixels(pixels: &[Vec2], object: &[Vec3], cam: &Intrinsics) -> Result<Self> {
        check_points("pixels", pixels.iter().map(|p| p.as_slice()))?;
        let image = pixels.iter().map(|p| cam.to_normalized(p.x, p.y)).collect();
        Self::build(image, object, Vec2::new(cam.px, cam.py), "pixels")
    }

    fn build(image: Vec<Vec2>, object: &[Vec3], scale: Vec2, image_name: &'static str) -> Result<Self> {
        if image.len() != object.len() {
            return Err(Error::LengthMismatch {
                first: image_name,
                first_len: image.len(),
                second: "object points",
                second_len: object.len(),
            });
        }
        if image.len() < 4 {
            return Err(Error::TooFewInputs { input: "point correspondences", needed: 4, got: image.len() });
        }
        check_points(image_name, image.iter().map(|p| p.as_slice()))?;
        check_points("object points", object.iter().map(|p| p.as_slice()))?;
        let (spread, o_from_plane) = principal_frame(object)?;
        if spread[0] == 0.0 || spread[1] <= COLLINEAR_TOLERANCE * spread[0] {
            return Err(Error::DegenerateConfiguration {
                input: "object points",
                why: "all points are collinear (or coincide): the rotation about their line is unobservable",
            });
        }
        Ok(Self { image, object: object.to_vec(), scale, spread, o_from_plane })
    }

    /// Number of correspondences.
    pub fn len(&self) -> usize {
        self.image.len()
    }

    /// Always `false` (at least 4 correspondences); for clippy's `len_without_is_empty`.
    pub fn is_empty(&self) -> bool {
        self.image.is_empty()
    }

    /// The image points in normalized coordinates.
    pub fn image(&self) -> &[Vec2] {
        &self.image
    }

    /// The 3-D points in the object frame.
    pub fn object(&self) -> &[Vec3] {
        &self.object
    }

    /// The thickness of the object cloud relative to its extent: the smallest singular value of the centred
    /// points over the largest. Coplanar points give 0 (to rounding).
    pub fn planarity(&self) -> f64 {
        self.spread[2] / self.spread[0]
    }

    /// Per point, the reprojection error under `c_from_o` in the input's units (`∞` for a point behind the
    /// camera).
    pub fn reprojection_errors(&self, c_from_o: &Pose) -> Vec<f64> {
        self.errors(c_from_o).collect()
    }

    /// The reprojection errors of the points in order (see [`Correspondences::reprojection_errors`]).
    fn errors(&self, c_from_o: &Pose) -> impl Iterator<Item = f64> + '_ {
        let c_from_o = *c_from_o;
        self.object.iter().zip(&self.image).map(move |(object, image)| {
            let p = c_from_o * Point3::from(*object);
            if p.z.is_nan() || p.z <= 0.0 {
                return f64::INFINITY;
            }
            let d = Vec2::new(p.x / p.z, p.y / p.z) - image;
            d.component_mul(&self.scale).norm()
        })
    }

    /// The correspondences of the points `indices` (already validated apart from collinearity).
    fn subset(&self, indices: &[usize]) -> Result<Self> {
        let pairs: Option<(Vec<Vec2>, Vec<Vec3>)> =
            indices.iter().map(|&i| self.image.get(i).copied().zip(self.object.get(i).copied())).collect();
        let Some((image, object)) = pairs else {
            return Err(Error::Invalid {
                input: "point indices",
                why: format!("an index of {indices:?} is out of range for {} points", self.len()),
            });
        };
        Self::build(image, &object, self.scale, "image points")
    }
}

/// Singular values of the centred cloud (descending) and the frame of its best-fit plane.
fn principal_frame(object: &[Vec3]) -> Result<([f64; 3], Pose)> {
    let n = object.len() as f64;
    let centroid = object.iter().fold(Vec3::zeros(), |a, p| a + p) / n;
    let centred =
        DMatrix::from_row_iterator(object.len(), 3, object.iter().flat_map(|p| <[f64; 3]>::from(p - centroid)));
    let svd = centred.try_svd(false, true, f64::EPSILON, 1000).ok_or(Error::DegenerateConfiguration {
        input: "object points",
        why: "the SVD of the centred points did not converge",
    })?;
    let v_t = svd.v_t.ok_or(Error::DegenerateConfiguration {
        input: "object points",
        why: "the SVD of the centred points did not converge",
    })?;
    let s = &svd.singular_values;
    let mut spread = [0.0; 3];
    spread.iter_mut().zip(s.iter()).for_each(|(to, from)| *to = *from);
    // Rows of Vᵀ are the principal axes; the third is the plane normal (make the frame right-handed).
    let mut axes = Mat3::zeros();
    for k in 0..v_t.nrows().min(3) {
        axes.set_column(k, &v_t.row(k).transpose());
    }
    if v_t.nrows() < 3 {
        // n ≥ 4 points give 3 rows; kept for robustness.
        let z = axes.column(0).cross(&axes.column(1));
        axes.set_column(2, &z);
    }
    if axes.determinant() < 0.0 {
        let z = -axes.column(2);
        axes.set_column(2, &z);
    }
    let r = nearest_rotation(&axes)
        .ok_or(Error::DegenerateConfiguration { input: "object points", why: "their principal axes are not finite" })?;
    Ok((spread, pose_from_parts(&centroid, &r)))
}

/// The rotation nearest to `m` in the Frobenius norm, `U diag(1, 1, det UVᵀ) Vᵀ` [HAR 03, App. A4]; `None`
/// when the SVD fails (non-finite input).
pub(crate) fn nearest_rotation(m: &Mat3) -> Option<Rotation3<f64>> {
    let svd = m.try_svd(true, true, f64::EPSILON, 1000)?;
    let (u, v_t) = (svd.u?, svd.v_t?);
    let mut d = Mat3::identity();
    if (u * v_t).determinant() < 0.0 {
        d.m33 = -1.0;
    }
    let r = u * d * v_t;
    r.iter().all(|x| x.is_finite()).then(|| Rotation3::from_matrix_unchecked(r))
}

/// Most Gauss–Newton iterations an iterative refinement (pose, hand-eye) may be asked for: Gauss–Newton
/// converges in tens; the bound keeps a mistyped count from running for hours.
pub const MAX_ITERATIONS: usize = 100_000;

/// `max_iterations` in `1..=`[`MAX_ITERATIONS`] (`0..=` when `allow_zero`), or an error naming it.
pub(crate) fn check_iterations(max_iterations: usize, allow_zero: bool) -> Result<()> {
    let low = usize::from(!allow_zero);
    if (low..=MAX_ITERATIONS).contains(&max_iterations) {
        return Ok(());
    }
    Err(Error::InvalidOption {
        option: "max_iterations",
        why: if allow_zero { "must be in 0..=100000" } else { "must be in 1..=100000" },
        value: max_iterations as f64,
    })
}

/// Options of the pose estimators.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseOptions {
    /// Largest number of virtual-visual-servoing (Gauss–Newton) iterations per candidate, at most
    /// [`MAX_ITERATIONS`].
    pub max_iterations: usize,
    /// Convergence: the norm of the last update twist `(v, ω)` (metres and radians) is below this.
    pub tolerance: f64,
    /// Object points whose [`Correspondences::planarity`] is at most this are treated as coplanar.
    pub coplanarity_tolerance: f64,
}

impl Default for PoseOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl PoseOptions {
    /// The defaults: 200 iterations, tolerance 1e-12, coplanarity tolerance 1e-6.
    pub const DEFAULT: Self = Self { max_iterations: 200, tolerance: 1e-12, coplanarity_tolerance: 1e-6 };

    fn check(&self) -> Result<()> {
        check_iterations(self.max_iterations, false)?;
        for (option, value) in [("tolerance", self.tolerance), ("coplanarity_tolerance", self.coplanarity_tolerance)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidOption { option, why: "must be finite and ≥ 0", value });
            }
        }
        Ok(())
    }
}

/// Which linear method gave the start of a refined pose.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LinearStart {
    /// The DLT of the projection matrix (non-coplanar, `n ≥ 6`).
    Dlt,
    /// One of the P3P solutions of the widest triangle (non-coplanar, `n = 4, 5`).
    P3p,
    /// POSIT (non-coplanar, `n = 4, 5`, or `n ≥ 6` when the DLT start fails).
    Posit,
    /// Candidate `0` or `1` of the IPPE decomposition of the plane's homography.
    Homography(u8),
    /// A pose given by the caller ([`refine_pose`]).
    Given,
}

/// A refined pose and how well it explains the measurements.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseEstimate {
    /// The pose `cMo`: `X_c = cMo · X_o`.
    pub c_from_o: Pose,
    /// RMS reprojection error `√(Σ‖x̂ᵢ − xᵢ‖² / n)` in the input's units (normalized or pixels).
    pub residual: f64,
    /// Gauss–Newton iterations done.
    pub iterations: usize,
    /// Condition number `σ_max/σ_min` of the `2n × 6` interaction matrix at the estimate (in the input's
    /// units): large values flag a poorly conditioned pose.
    pub condition: f64,
    /// The linear start the refinement began from.
    pub start: LinearStart,
}

/// The result of [`estimate_pose`]: the best estimate and, where the geometry has one, a second local minimum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseSolution {
    /// The estimate with the smallest residual.
    pub best: PoseEstimate,
    /// Coplanar points: the other pose of the planar ambiguity, refined (it may coincide with `best` when the
    /// ambiguity vanishes, e.g. in a fronto-parallel view; `None` only if its refinement failed, such as
    /// points behind the camera). Non-coplanar `n = 4, 5`: another local minimum if one was found. `None`
    /// for non-coplanar `n ≥ 6`.
    pub alternative: Option<PoseEstimate>,
    /// Whether the object points were treated as coplanar.
    pub coplanar: bool,
}

impl PoseSolution {
    /// The candidates, best first.
    pub fn candidates(&self) -> impl Iterator<Item = &PoseEstimate> {
        core::iter::once(&self.best).chain(self.alternative.as_ref())
    }
}

/// Refines `initial` by virtual visual servoing [MAR 02]: Gauss–Newton on the reprojection error with the
/// point interaction matrix [6.16], `cMo ← exp(δ)⁻¹ cMo` with `δ = −L⁺e` and a backtracking step.
///
/// Errors: a point behind the camera at `initial`, a rank-deficient interaction matrix, no convergence in
/// `options.max_iterations`.
pub fn refine_pose(points: &Correspondences, initial: &Pose, options: &PoseOptions) -> Result<PoseEstimate> {
    options.check()?;
    check_pose("initial cMo", initial)?;
    let refined = vvs::refine(points, initial, options.max_iterations, options.tolerance)?;
    refined.into_estimate(LinearStart::Given, options.tolerance)
}

/// Estimates `cMo` from the correspondences: a linear start (DLT, POSIT or the plane's homography, see the
/// [module](self) table) refined by virtual visual servoing [MAR 02]. Coplanar points give both poses of
/// the planar ambiguity [COL 14, SCH 06], best first.
///
/// Errors: a degenerate configuration (image points collinear for a planar target, a rank-deficient
/// system), the estimate puts points behind the camera, the refinement does not converge.
pub fn estimate_pose(points: &Correspondences, options: &PoseOptions) -> Result<PoseSolution> {
    options.check()?;
    let coplanar = points.planarity() <= options.coplanarity_tolerance;
    let (max_iterations, tolerance) = (options.max_iterations, options.tolerance);
    if coplanar {
        let starts = homography::planar_poses(points)?;
        let mut refined = Vec::with_capacity(2);
        let mut first_error = None;
        for (k, start) in starts.iter().enumerate() {
            match vvs::refine(points, start, max_iterations, tolerance)
                .and_then(|r| r.into_estimate(LinearStart::Homography(k as u8), tolerance))
            {
                Ok(e) => refined.push(e),
                Err(e) => first_error = first_error.or(Some(e)),
            }
        }
        refined.sort_by(|a, b| a.residual.total_cmp(&b.residual));
        let mut it = refined.into_iter();
        return match it.next() {
            Some(best) => Ok(PoseSolution { best, alternative: it.next(), coplanar }),
            None => Err(first_error.unwrap_or(Error::DegenerateConfiguration {
                input: "point correspondences",
                why: "no candidate pose of the planar target could be refined",
            })),
        };
    }
    if points.len() >= 6 {
        // DLT first; POSIT only if the DLT start cannot be refined (e.g. nearly coplanar points).
        let dlt = dlt::dlt(points)
            .and_then(|p| vvs::refine(points, &p, max_iterations, tolerance))
            .and_then(|r| r.into_estimate(LinearStart::Dlt, tolerance));
        return match dlt {
            Ok(best) => Ok(PoseSolution { best, alternative: None, coplanar }),
            Err(dlt_error) => posit::posit(points)
                .and_then(|p| vvs::refine(points, &p, max_iterations, tolerance))
                .and_then(|r| r.into_estimate(LinearStart::Posit, tolerance))
                .map(|best| PoseSolution { best, alternative: None, coplanar })
                .map_err(|_| dlt_error),
        };
    }
    // n = 4, 5 non-coplanar: P3P, POSIT and the two poses of the best-fit plane; keep the distinct minima.
    let (starts, mut first_error) = few_point_starts(points);
    let mut refined: Vec<PoseEstimate> = Vec::with_capacity(starts.len());
    for (start, kind) in starts {
        match vvs::refine(points, &start, max_iterations, tolerance).and_then(|r| r.into_estimate(kind, tolerance)) {
            Ok(e) => refined.push(e),
            Err(e) => first_error = first_error.or(Some(e)),
        }
    }
    refined.sort_by(|a, b| a.residual.total_cmp(&b.residual));
    let mut it = refined.into_iter();
    match it.next() {
        Some(best) => {
            let alternative = it.find(|e| pose_distance(&e.c_from_o, &best.c_from_o) > SAME_MINIMUM);
            Ok(PoseSolution { best, alternative, coplanar })
        }
        None => Err(first_error.unwrap_or(Error::DegenerateConfiguration {
            input: "point correspondences",
            why: "no linear start could be refined",
        })),
    }
}

/// The linear starts for non-coplanar `n = 4, 5`: the P3P solutions of the widest triangle, POSIT, and the
/// two IPPE poses of the best-fit plane; with the first error met, if any.
fn few_point_starts(points: &Correspondences) -> (Vec<(Pose, LinearStart)>, Option<Error>) {
    let mut starts: Vec<(Pose, LinearStart)> = Vec::with_capacity(7);
    let mut first_error = None;
    let mut widest = None;
    let mut widest_area = 0.0;
    // Every triangle i < j < k.
    let mut first = points.object.iter().zip(&points.image);
    while let Some((o_i, im_i)) = first.next() {
        let mut second = first.clone();
        while let Some((o_j, im_j)) = second.next() {
            for (o_k, im_k) in second.clone() {
                let area = (o_j - o_i).cross(&(o_k - o_i)).norm();
                let image_area = (im_j - im_i).perp(&(im_k - im_i)).abs();
                if area > widest_area && image_area > 0.0 {
                    widest_area = area;
                    widest = Some(([*im_i, *im_j, *im_k], [*o_i, *o_j, *o_k]));
                }
            }
        }
    }
    if let Some((image, object)) = widest {
        starts.extend(p3p::p3p(&image, &object).into_iter().map(|p| (p, LinearStart::P3p)));
    }
    match posit::posit(points) {
        Ok(p) => starts.push((p, LinearStart::Posit)),
        Err(e) => first_error = Some(e),
    }
    match homography::planar_poses(points) {
        Ok(ps) => starts.extend(ps.iter().enumerate().map(|(k, p)| (*p, LinearStart::Homography(k as u8)))),
        Err(e) => first_error = first_error.or(Some(e)),
    }
    (starts, first_error)
}

/// Frobenius norm of the difference of two poses' `4 × 4` matrices.
fn pose_distance(a: &Pose, b: &Pose) -> f64 {
    (a.to_homogeneous() - b.to_homogeneous()).norm()
}

/// The translation `t` minimizing the algebraic image error `Σ ‖[1 0 −x; 0 1 −y] (R Xᵢ + t)‖²` for a known
/// rotation (linear: the depth-weighted image residual; [COL 14, §4]).
fn translation_given_rotation(image: &[Vec2], object: &[Vec3], r: &Rotation3<f64>) -> Option<Vec3> {
    let mut a = Mat3::zeros();
    let mut b = Vec3::zeros();
    for (x, p) in image.iter().zip(object) {
        let q = nalgebra::Matrix2x3::new(1.0, 0.0, -x.x, 0.0, 1.0, -x.y);
        let qtq = q.transpose() * q;
        a += qtq;
        b -= qtq * (r * p);
    }
    a.cholesky().map(|c| c.solve(&b)).filter(|t| t.iter().all(|v| v.is_finite()))
}
