//! The axis-angle vector `θu` of a rotation [6.44], the rotation of a `θu`, and the Jacobian `L_ω` of
//! `θu` under camera rotation [6.45]–[6.49] with its closed-form inverse.
//!
//! `θ ∈ [0, π]`. At `θ = π` the axis is defined up to sign: the component of `u` largest in magnitude
//! is made positive (ViSP's choice), so `θu(R)` is a function of `R` over the whole range.

use crate::math::{Mat3, Vec3, one_minus_cos_over_sq, sinc, skew};
use nalgebra::Rotation3;

/// Which rotation the `θu` feature describes; it fixes the sign of `L_ω`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum RotationKind {
    /// `θu` of `c*Rc`, the current camera frame seen from the desired one (ViSP's `cdRc`) [6.45].
    CdRc,
    /// `θu` of `cRc*`, the desired camera frame seen from the current one (ViSP's `cRcd`) [6.49].
    CRcd,
}

impl RotationKind {
    /// The accepted names, in the order of [`RotationKind::name`].
    pub const NAMES: &'static str = "\"cdRc\", \"cRcd\"";

    /// `"cdRc"` or `"cRcd"` (ViSP's names).
    pub fn name(&self) -> &'static str {
        match self {
            RotationKind::CdRc => "cdRc",
            RotationKind::CRcd => "cRcd",
        }
    }
}

impl core::str::FromStr for RotationKind {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        match s {
            "cdRc" => Ok(RotationKind::CdRc),
            "cRcd" => Ok(RotationKind::CRcd),
            _ => Err(crate::Error::UnknownName { input: "rotation kind", accepted: Self::NAMES }),
        }
    }
}

/// `θu` of a rotation matrix [6.44], valid over the whole range `θ ∈ [0, π]`.
///
/// Below `θ = 2π/3` it is `vee(R − Rᵀ) / (2 sinc θ)`; above, the axis is the eigenvector of eigenvalue 1
/// taken from the symmetric part and signed by the antisymmetric one. (ViSP 3.5 switches later, at
/// `1 + cos θ = 1e-4`, and takes the axis magnitudes from `sqrt((R_ii − c)/(1 − c))`, which loses half the
/// digits of small components; both agree to 1e-9 on ViSP's records.)
///
/// ```
/// # use vs_core::theta_u::{theta_u, rotation};
/// # use vs_core::math::Vec3;
/// let tu = Vec3::new(0.3, -1.2, 2.0);
/// assert!((theta_u(&rotation(&tu)) - tu).norm() < 1e-14);
/// ```
pub fn theta_u(r: &Rotation3<f64>) -> Vec3 {
    let m = r.matrix();
    let w = Vec3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)]);
    let s = 0.5 * w.norm();
    let c = 0.5 * (m.trace() - 1.0);
    let theta = libm::atan2(s, c);
    if c > -0.5 {
        // θ < 2π/3: sin θ ≥ 0.87·θ/θ, the antisymmetric part is well conditioned.
        return w / (2.0 * sinc(theta));
    }
    // θ ≥ 2π/3: the axis is the eigenvector of eigenvalue 1, read from the symmetric part
    // (R + Rᵀ)/2 − c I = (1 − c) u uᵀ through its largest diagonal entry, which is accurate to the last
    // digit up to θ = π. Its sign is that of the antisymmetric part (sin θ u); at θ = π exactly that part
    // vanishes and the largest component of u is made positive.
    let mut b = Mat3::zeros();
    for i in 0..3 {
        for j in 0..3 {
            b[(i, j)] = 0.5 * (m[(i, j)] + m[(j, i)]);
        }
        b[(i, i)] -= c;
    }
    let k = b.diagonal().imax();
    let mut u: Vec3 = b.column(k).into_owned() / libm::sqrt(b[(k, k)] * (1.0 - c));
    u /= u.norm();
    let side = u.dot(&w);
    if side < 0.0 || (side == 0.0 && u[u.iamax()] < 0.0) {
        u = -u;
    }
    u * theta
}

/// [`rotation`] of a user's `θu`: finite, and small enough that the rotation is (`‖θu‖` beyond 1e15
/// leaves no digit of the angle modulo 2π: an error rather than a matrix of rounding noise).
pub fn try_rotation(theta_u: &Vec3) -> crate::Result<Rotation3<f64>> {
    crate::error::check_finite("θu", theta_u.as_slice())?;
    let theta = theta_u.norm();
    if !(theta <= MAX_ANGLE) {
        return Err(crate::Error::OutOfRange { input: "‖θu‖", why: "must be ≤ 1e15 rad", value: theta });
    }
    let r = rotation(theta_u);
    crate::error::check_finite("rotation of θu", r.matrix().as_slice())?;
    Ok(r)
}

/// The largest angle [`try_rotation`] accepts (rad).
pub const MAX_ANGLE: f64 = 1e15;

/// The rotation of a `θu` vector (Rodrigues' formula), accurate for small `θ`.
pub fn rotation(theta_u: &Vec3) -> Rotation3<f64> {
    let theta = theta_u.norm();
    rodrigues(&skew(theta_u), sinc(theta), one_minus_cos_over_sq(theta))
}

/// Rodrigues' formula `I + sinc θ [θu]× + (1 − cos θ)/θ² [θu]×²` from `k = [θu]×` and the two coefficients
/// (shared with `exp_se3`, which has them already).
#[inline]
pub(crate) fn rodrigues(k: &Mat3, sinc: f64, one_minus_cos_over_sq: f64) -> Rotation3<f64> {
    let k = *k;
    Rotation3::from_matrix_unchecked(Mat3::identity() + sinc * k + one_minus_cos_over_sq * k * k)
}

/// `1 − sinc θ / sinc²(θ/2)`, the coefficient of `[u]×²` in `L_ω`, written for `[θu]×²` (divided by θ²).
#[inline]
fn lw_coefficient(theta: f64) -> f64 {
    if theta < 1e-3 {
        // (1 − sinc θ / sinc²(θ/2)) / θ² = 1/12 + θ²/720 + O(θ⁴)
        1.0 / 12.0 + theta * theta / 720.0
    } else {
        let h = sinc(0.5 * theta);
        (1.0 - sinc(theta) / (h * h)) / (theta * theta)
    }
}

/// `L_ω`, the 3×3 rotational block of the interaction matrix of `θu`:
/// `d(θu)/dt = L_ω ω` with `ω` the camera's angular velocity in the current frame.
///
/// `CdRc`: `L_ω = I + [θu/2]× + (1 − sinc θ / sinc²(θ/2)) [u]×²`;
/// `CRcd`: `L_ω = −I + [θu/2]× − (1 − sinc θ / sinc²(θ/2)) [u]×²`.
/// The chapter prints [6.46] with `− (θ/2)[u]×`; that sign belongs to `θu` of `c*Rc` differentiated with the
/// velocity of the desired frame; with the camera velocity, the derivative (and ViSP) give `+`.
pub fn l_omega(theta_u: &Vec3, kind: RotationKind) -> Mat3 {
    let theta = theta_u.norm();
    let k = skew(theta_u);
    let sym = Mat3::identity() + lw_coefficient(theta) * k * k;
    match kind {
        RotationKind::CdRc => 0.5 * k + sym,
        RotationKind::CRcd => 0.5 * k - sym,
    }
}

/// The closed-form inverse of [`l_omega`] [6.47]:
/// `CdRc`: `L_ω⁻¹ = I − (θ/2) sinc²(θ/2) [u]× + (1 − sinc θ) [u]×²`; `CRcd` its negative with the sign of the
/// `[u]×` term flipped. `L_ω⁻¹ θu = ±θu` [6.48]. Defined for `θ < 2π` (always, for `θ ∈ [0, π]`).
pub fn l_omega_inverse(theta_u: &Vec3, kind: RotationKind) -> Mat3 {
    let theta = theta_u.norm();
    let k = skew(theta_u);
    // (θ/2) sinc²(θ/2) / θ = (1 − cos θ)/θ²;  (1 − sinc θ)/θ².
    let a = one_minus_cos_over_sq(theta);
    let b = crate::math::one_minus_sinc_over_sq(theta);
    match kind {
        RotationKind::CdRc => Mat3::identity() - a * k + b * k * k,
        RotationKind::CRcd => -(Mat3::identity() + a * k + b * k * k),
    }
}
