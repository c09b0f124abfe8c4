//! Hand-eye calibration: the camera pose on the tool `eMc` (eye-in-hand) or in the robot base `fMc`
//! (eye-to-hand) from pairs of robot poses `fMe` and camera poses `cMo` of a fixed calibration target.
//!
//! 1. Rotation of `AX = XB` by Park–Martin [PAR 94]: the `θu` vectors obey `α_k = R_X β_k`, solved as the
//!    orthogonal Procrustes problem `R_X = argmin Σ ‖α_k − R β_k‖²` (the polar factor of `Σ α_k β_kᵀ`).
//! 2. Translation by linear least squares on `(R_A − I) t_X = R_X t_B − t_A` [TSA 89].
//! 3. Refinement of `X` together with the target pose `Y` by Gauss–Newton on `Σ ‖(t, θu)(cMo_i · ĉMo_i⁻¹)‖²`,
//!    the discrepancy between each measured camera pose and the one predicted, `ĉMo_i = (fMe_i X)⁻¹ Y`, in
//!    the camera frame (each measurement used once; the simultaneous nonlinear refinement of [HOR 95], in the
//!    `AX = ZB` form of Dornaika–Horaud), with analytic Jacobians from [`velocity_twist`] and [`l_omega`].
//!    It is the maximum-likelihood estimate when `cMo_i` carries isotropic noise in the camera frame of equal
//!    standard deviation in metres and radians.
//!
//! Motions `A = fMe_i⁻¹ fMe_j`, `B = cMo_i cMo_j⁻¹` are formed over all pairs `i < j`. Translations are in
//! metres and rotations in radians, weighted equally in the refinement.
//!
//! ```
//! use vs_core::math::{Pose, Vec3};
//! use vs_sim::hand_eye::{HandEyeOptions, calibrate_eye_in_hand};
//! let e_from_c = Pose::new(Vec3::new(0.02, -0.01, 0.1), Vec3::new(0.1, 0.2, -1.5));
//! let f_from_o = Pose::new(Vec3::new(0.6, 0.1, 0.0), Vec3::new(3.1, 0.0, 0.0));
//! let f_from_e: Vec<Pose> = (0..6)
//!     .map(|k| {
//!         let k = k as f64;
//!         Pose::new(Vec3::new(0.5 + 0.05 * k, 0.1 * k.sin(), 0.5), Vec3::new(3.0 + 0.1 * k, 0.2 * k.cos(), 0.3 * k))
//!     })
//!     .collect();
//! let c_from_o: Vec<Pose> = f_from_e.iter().map(|f_e| (f_e * e_from_c).inverse() * f_from_o).collect();
//! let calibration = calibrate_eye_in_hand(&f_from_e, &c_from_o, &HandEyeOptions::default())?;
//! assert!((calibration.e_from_c.to_homogeneous() - e_from_c.to_homogeneous()).norm() < 1e-9);
//! # Ok::<(), vs_sim::Error>(())
//! ```
//!
//! References: [TSA 89] Tsai & Lenz, *A new technique for fully autonomous and efficient 3D robotics hand/eye
//! calibration*, IEEE T-RA 1989; [PAR 94] Park & Martin, *Robot sensor calibration: solving AX = XB on the
//! Euclidean group*, IEEE T-RA 1994; [HOR 95] Horaud & Dornaika, *Hand-eye calibration*, IJRR 1995.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::error::{Error, Result};
use crate::pose_estimation::nearest_rotation;
use nalgebra::{DMatrix, DVector};
use vs_core::math::{Mat3, Pose, Vec3, Vec6, pose_from_parts, rotation_from_matrix, skew};
use vs_core::se3::exp_se3;
use vs_core::theta_u::{RotationKind, l_omega, theta_u};
use vs_core::twist::velocity_twist;

/// Motions rotating more than this (radians) are left out of the linear rotation step: near `π` the sign of
/// the `θu` axis is ill-defined.
const MAX_LINEAR_ANGLE: f64 = core::f64::consts::PI - 0.05;

/// Halvings of the Gauss–Newton step before the cost is declared stationary.
const MAX_HALVINGS: usize = 50;

/// Options of the hand-eye calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandEyeOptions {
    /// Largest number of Gauss–Newton iterations of the refinement (`0`: linear solution only).
    pub max_iterations: usize,
    /// Convergence: the norm of the last 12-vector update (metres and radians) is below this.
    pub tolerance: f64,
    /// The motions are degenerate when the second singular value of `Σ α_k β_kᵀ` (or the third of the
    /// stacked `R_A − I`) is below this fraction of the first: their rotation axes are (nearly) parallel.
    pub degeneracy_tolerance: f64,
}

impl Default for HandEyeOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

impl HandEyeOptions {
    /// The defaults: 100 iterations, tolerance 1e-12, degeneracy tolerance 1e-3.
    pub const DEFAULT: Self = Self { max_iterations: 100, tolerance: 1e-12, degeneracy_tolerance: 1e-3 };

    fn check(&self) -> Result<()> {
        crate::pose_estimation::check_iterations(self.max_iterations, true)?;
        for (option, value) in [("tolerance", self.tolerance), ("degeneracy_tolerance", self.degeneracy_tolerance)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidOption { option, why: "must be finite and ≥ 0", value });
            }
        }
        Ok(())
    }
}

/// How well a calibration explains the measurements: the discrepancy `cMo_i · ĉMo_i⁻¹` between each measured
/// camera pose and the one predicted by the calibration, in the camera frame (identity for perfect data).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandEyeResiduals {
    /// RMS of its translation (metres).
    pub translation_rms: f64,
    /// RMS of its rotation angle (radians).
    pub rotation_rms: f64,
    /// Gauss–Newton iterations of the refinement.
    pub iterations: usize,
}

/// An eye-in-hand calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EyeInHandCalibration {
    /// The camera on the tool, `eMc`, refined.
    pub e_from_c: Pose,
    /// The calibration target in the robot base frame, `fMo`, refined with it.
    pub f_from_o: Pose,
    /// `eMc` of the linear Park–Martin / least-squares step, before refinement.
    pub linear_e_from_c: Pose,
    /// Residuals of the refined solution.
    pub residuals: HandEyeResiduals,
}

/// An eye-to-hand calibration (camera fixed in the base frame, target on the tool).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EyeToHandCalibration {
    /// The camera in the robot base frame, `fMc`, refined.
    pub f_from_c: Pose,
    /// The calibration target on the tool, `eMo`, refined with it.
    pub e_from_o: Pose,
    /// `fMc` of the linear step, before refinement.
    pub linear_f_from_c: Pose,
    /// Residuals of the refined solution.
    pub residuals: HandEyeResiduals,
}

/// Checks that every pose is finite with a rotation block that is a rotation.
fn check_poses(input: &'static str, poses: &[Pose]) -> Result<()> {
    for (index, pose) in poses.iter().enumerate() {
        if let Some(&value) =
            pose.translation.vector.iter().chain(pose.rotation.matrix().iter()).find(|v| !v.is_finite())
        {
            return Err(Error::NonFiniteInput { input, index, value });
        }
        rotation_from_matrix(input, pose.rotation.matrix()).map_err(|source| Error::InvalidPose {
            input,
            index,
            source,
        })?;
    }
    Ok(())
}

fn check_pairs(first: &'static str, a: &[Pose], second: &'static str, b: &[Pose], needed: usize) -> Result<()> {
    if a.len() != b.len() {
        return Err(Error::LengthMismatch { first, first_len: a.len(), second, second_len: b.len() });
    }
    if a.len() < needed {
        return Err(Error::TooFewInputs { input: first, needed, got: a.len() });
    }
    check_poses(first, a)?;
    check_poses(second, b)
}

fn parallel_axes() -> Error {
    Error::DegenerateConfiguration {
        input: "robot motions",
        why: "their rotation axes are all parallel (or the motions are pure translations): the hand-eye rotation about that axis and the translation along it are unobservable; rotate about at least two non-parallel axes",
    }
}

/// Solves `A_k X = X B_k` for `X` from motion pairs: the rotation by Park–Martin [PAR 94], then the translation
/// by least squares [TSA 89]. For eye-in-hand, `A_k = fMe_i⁻¹ fMe_j` (tool motion) and `B_k = cMo_i cMo_j⁻¹`
/// (camera motion), and `X = eMc`.
///
/// Errors: different lengths, fewer than 2 motions, a non-rigid pose, motions whose rotation axes are all
/// parallel (relative to `degeneracy_tolerance`).
pub fn solve_ax_xb(a: &[Pose], b: &[Pose], degeneracy_tolerance: f64) -> Result<Pose> {
    check_pairs("A motions", a, "B motions", b, 2)?;
    if !(degeneracy_tolerance.is_finite() && degeneracy_tolerance >= 0.0) {
        return Err(Error::InvalidOption {
            option: "degeneracy_tolerance",
            why: "must be finite and ≥ 0",
            value: degeneracy_tolerance,
        });
    }
    let mut m = Mat3::zeros();
    for (a_k, b_k) in a.iter().zip(b) {
        let (alpha, beta) = (theta_u(&a_k.rotation), theta_u(&b_k.rotation));
        if alpha.norm() < MAX_LINEAR_ANGLE && beta.norm() < MAX_LINEAR_ANGLE {
            m += alpha * beta.transpose();
        }
    }
    let s = m.try_svd(false, false, f64::EPSILON, 1000).ok_or_else(parallel_axes)?.singular_values; // descending
    if !(s.x > 0.0 && s.y > degeneracy_tolerance * s.x) {
        return Err(parallel_axes());
    }
    let r_x = nearest_rotation(&m).ok_or_else(parallel_axes)?;
    // 3 rows per motion (`3 × len` does not overflow: the motions are in memory).
    let rows = a.len().saturating_mul(3);
    let mut c = DMatrix::zeros(rows, 3);
    let mut d = DVector::zeros(rows);
    for (i, (a_k, b_k)) in a.iter().zip(b).enumerate() {
        let block = a_k.rotation.matrix() - Mat3::identity();
        c.fixed_view_mut::<3, 3>(i.saturating_mul(3), 0).copy_from(&block);
        let rhs = r_x * b_k.translation.vector - a_k.translation.vector;
        d.fixed_rows_mut::<3>(i.saturating_mul(3)).copy_from(&rhs);
    }
    let svd = c.try_svd(true, true, f64::EPSILON, 1000).ok_or_else(parallel_axes)?;
    let &[s0, _, s2] = svd.singular_values.as_slice() else {
        return Err(parallel_axes());
    };
    if s2 <= degeneracy_tolerance * s0 {
        return Err(parallel_axes());
    }
    let t = svd.solve(&d, 0.0).map_err(|_| parallel_axes())?;
    let &[tx, ty, tz] = t.as_slice() else {
        return Err(parallel_axes());
    };
    Ok(pose_from_parts(&Vec3::new(tx, ty, tz), &r_x))
}

/// Eye-in-hand calibration of `eMc` from robot poses `fMe_i` (or `bMe_i`) and camera poses `cMo_i` of a target
/// fixed in the robot's base frame, `n ≥ 3` stations with rotations about at least two non-parallel axes:
/// Park–Martin [PAR 94] and least squares [TSA 89], then a joint Gauss–Newton refinement of `eMc` and `fMo`
/// [HOR 95].
///
/// Errors: different lengths, fewer than 3 poses, a non-rigid pose, degenerate motions, no convergence.
pub fn calibrate_eye_in_hand(
    f_from_e: &[Pose],
    c_from_o: &[Pose],
    options: &HandEyeOptions,
) -> Result<EyeInHandCalibration> {
    check_pairs("fMe", f_from_e, "cMo", c_from_o, 3)?;
    let (linear, x, y, residuals) = calibrate(f_from_e, c_from_o, options)?;
    Ok(EyeInHandCalibration { e_from_c: x, f_from_o: y, linear_e_from_c: linear, residuals })
}

/// Eye-to-hand calibration of `fMc` (a camera fixed in the robot's base frame) from robot poses `fMe_i` and
/// camera poses `cMo_i` of a target carried by the tool. The same problem as [`calibrate_eye_in_hand`] with
/// `eMf_i = fMe_i⁻¹` in place of `fMe_i`: `eMf_i · fMc · cMo_i = eMo` for every `i`.
///
/// Errors: as [`calibrate_eye_in_hand`].
pub fn calibrate_eye_to_hand(
    f_from_e: &[Pose],
    c_from_o: &[Pose],
    options: &HandEyeOptions,
) -> Result<EyeToHandCalibration> {
    check_pairs("fMe", f_from_e, "cMo", c_from_o, 3)?;
    let e_from_f: Vec<Pose> = f_from_e.iter().map(|p| p.inverse()).collect();
    let (linear, x, y, residuals) = calibrate(&e_from_f, c_from_o, options)?;
    Ok(EyeToHandCalibration { f_from_c: x, e_from_o: y, linear_f_from_c: linear, residuals })
}

/// `E_i X C_i = Y` for all `i`: the linear `X`, the refined `X` and `Y`, and the residuals.
fn calibrate(e: &[Pose], c: &[Pose], options: &HandEyeOptions) -> Result<(Pose, Pose, Pose, HandEyeResiduals)> {
    options.check()?;
    let n = e.len();
    let pairs = n.saturating_mul(n.saturating_sub(1)) / 2;
    let mut a = Vec::with_capacity(pairs);
    let mut b = Vec::with_capacity(pairs);
    // Every pair of stations i < j.
    let mut stations = e.iter().zip(c);
    while let Some((e_i, c_i)) = stations.next() {
        for (e_j, c_j) in stations.clone() {
            a.push(e_i.inverse() * e_j);
            b.push(c_i * c_j.inverse());
        }
    }
    let linear = solve_ax_xb(&a, &b, options.degeneracy_tolerance)?;
    // Y from the chordal mean of the stations' E_i X C_i.
    let stations: Vec<Pose> = e.iter().zip(c).map(|(e_i, c_i)| e_i * linear * c_i).collect();
    let r_sum = stations.iter().fold(Mat3::zeros(), |s, p| s + p.rotation.matrix());
    let t_mean = stations.iter().fold(Vec3::zeros(), |s, p| s + p.translation.vector) / n as f64;
    let r_mean = nearest_rotation(&r_sum).ok_or_else(parallel_axes)?;
    let (mut x, mut y) = (linear, pose_from_parts(&t_mean, &r_mean));
    let mut cost = total_cost(e, c, &x, &y);
    let mut iterations = 0;
    let mut last_update = f64::INFINITY;
    let mut converged = options.max_iterations == 0;
    while !converged && iterations < options.max_iterations {
        let (r, jac) = linearize(e, c, &x, &y);
        let svd = jac.try_svd(true, true, f64::EPSILON, 1000).ok_or_else(parallel_axes)?;
        let sv = &svd.singular_values;
        if sv.min() <= 1e-12 * sv.max() {
            return Err(parallel_axes());
        }
        let delta = -svd.solve(&r, 0.0).map_err(|_| parallel_axes())?;
        let dx = Vec6::from_iterator(delta.rows(0, 6).iter().copied());
        let dy = Vec6::from_iterator(delta.rows(6, 6).iter().copied());
        let mut alpha = 1.0;
        let mut accepted = None;
        for _ in 0..MAX_HALVINGS {
            let (x_c, y_c) = (x * exp_se3(&dx, alpha), y * exp_se3(&dy, alpha));
            let c_c = total_cost(e, c, &x_c, &y_c);
            if c_c <= cost {
                accepted = Some((x_c, y_c, c_c));
                break;
            }
            alpha *= 0.5;
        }
        iterations = iterations.saturating_add(1);
        match accepted {
            Some((x_c, y_c, c_c)) => {
                last_update = alpha * delta.norm();
                (x, y, cost) = (x_c, y_c, c_c);
                converged = last_update < options.tolerance;
            }
            None => converged = true,
        }
    }
    let (translation_rms, rotation_rms) = rms(e, c, &x, &y);
    if !converged {
        return Err(Error::NotConverged {
            method: "hand-eye refinement (Gauss–Newton)",
            iterations,
            update_norm: last_update,
            tolerance: options.tolerance,
            residual: cost.sqrt(),
        });
    }
    Ok((linear, x, y, HandEyeResiduals { translation_rms, rotation_rms, iterations }))
}

/// The discrepancy `C_i Y⁻¹ E_i X` of station `i`: the measured camera pose `cMo_i` times the inverse of the
/// one predicted by `X` and `Y`, in the camera frame (identity for perfect data).
fn discrepancy(e_i: &Pose, c_i: &Pose, x: &Pose, y: &Pose) -> Pose {
    c_i * y.inverse() * e_i * x
}

fn residual(t: &Pose) -> Vec6 {
    let mut r = Vec6::zeros();
    r.fixed_rows_mut::<3>(0).copy_from(&t.translation.vector);
    r.fixed_rows_mut::<3>(3).copy_from(&theta_u(&t.rotation));
    r
}

fn total_cost(e: &[Pose], c: &[Pose], x: &Pose, y: &Pose) -> f64 {
    e.iter().zip(c).map(|(e_i, c_i)| residual(&discrepancy(e_i, c_i, x, y)).norm_squared()).sum()
}

fn rms(e: &[Pose], c: &[Pose], x: &Pose, y: &Pose) -> (f64, f64) {
    let n = e.len() as f64;
    let (mut t2, mut r2) = (0.0, 0.0);
    for (e_i, c_i) in e.iter().zip(c) {
        let r = residual(&discrepancy(e_i, c_i, x, y));
        t2 += r.fixed_rows::<3>(0).norm_squared();
        r2 += r.fixed_rows::<3>(3).norm_squared();
    }
    ((t2 / n).sqrt(), (r2 / n).sqrt())
}

/// The residuals `r_i = (t, θu)(T_i)`, `T_i = C_i Y⁻¹ E_i X`, and their Jacobian for `X ← X exp(δx)`,
/// `Y ← Y exp(δy)`: `T_i(δ) = exp(−Ad_{C_i} δy) T_i exp(δx)`, so
/// `∂t/∂δx = [R, 0]`, `∂θu/∂δx = [0, L_ω]`, `∂t/∂δy = −[I, −[t]×] Ad_{C_i}`, `∂θu/∂δy = −L_ω Rᵀ Ad_{C_i}[3:6]`,
/// with `L_ω` the inverse right Jacobian of SO(3) ([`l_omega`] of `c*Rc`).
fn linearize(e: &[Pose], c: &[Pose], x: &Pose, y: &Pose) -> (DVector<f64>, DMatrix<f64>) {
    // 6 rows per station (`6 × len` does not overflow: the stations are in memory).
    let rows = e.len().saturating_mul(6);
    let mut r = DVector::zeros(rows);
    let mut jac = DMatrix::zeros(rows, 12);
    for (i, (e_i, c_i)) in e.iter().zip(c).enumerate() {
        let t_i = discrepancy(e_i, c_i, x, y);
        let r_i = residual(&t_i);
        let row = i.saturating_mul(6);
        r.fixed_rows_mut::<6>(row).copy_from(&r_i);
        let rot = t_i.rotation.matrix();
        let tu: Vec3 = r_i.fixed_rows::<3>(3).into_owned();
        let lw = l_omega(&tu, RotationKind::CdRc);
        let ad = velocity_twist(c_i);
        let mut left = nalgebra::Matrix3x6::zeros(); // [I, −[t]×]
        left.fixed_view_mut::<3, 3>(0, 0).copy_from(&Mat3::identity());
        left.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-skew(&t_i.translation.vector)));
        jac.view_mut((row, 0), (3, 3)).copy_from(rot);
        jac.view_mut((row.saturating_add(3), 3), (3, 3)).copy_from(&lw);
        jac.view_mut((row, 6), (3, 6)).copy_from(&(-left * ad));
        jac.view_mut((row.saturating_add(3), 6), (3, 6))
            .copy_from(&(-lw * rot.transpose() * ad.fixed_view::<3, 6>(3, 0)));
    }
    (r, jac)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jacobian_matches_finite_differences() {
        let x = Pose::new(Vec3::new(0.05, -0.02, 0.1), Vec3::new(0.3, -1.2, 0.4));
        let y = Pose::new(Vec3::new(0.6, 0.1, -0.05), Vec3::new(2.9, 0.2, -0.1));
        let e: Vec<Pose> = (0..3)
            .map(|k| Pose::new(Vec3::new(0.5, 0.1 * k as f64, 0.4), Vec3::new(3.0, 0.3 * k as f64, -0.2 * k as f64)))
            .collect();
        // Measurements far from consistent, so the residuals are large and the log's Jacobian matters.
        let c: Vec<Pose> = e
            .iter()
            .enumerate()
            .map(|(k, e_k)| {
                Pose::new(Vec3::new(0.02, -0.01, 0.03 * k as f64), Vec3::new(0.2, 0.1, 0.3)) * (e_k * x).inverse() * y
            })
            .collect();
        let (r0, jac) = linearize(&e, &c, &x, &y);
        let h = 1e-6;
        for k in 0..12 {
            let mut d = Vec6::zeros();
            d[k % 6] = h;
            let (xp, yp, xm, ym) = if k < 6 {
                (x * exp_se3(&d, 1.0), y, x * exp_se3(&(-d), 1.0), y)
            } else {
                (x, y * exp_se3(&d, 1.0), x, y * exp_se3(&(-d), 1.0))
            };
            let (rp, _) = linearize(&e, &c, &xp, &yp);
            let (rm, _) = linearize(&e, &c, &xm, &ym);
            let fd = (rp - rm) / (2.0 * h);
            let err = (fd - jac.column(k)).norm();
            assert!(err < 1e-7, "column {k}: {err:e} (residual norm {})", r0.norm());
        }
    }
}
