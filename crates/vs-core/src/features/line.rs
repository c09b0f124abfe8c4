//! The image of a 3-D straight line, `x cos θ + y sin θ − ρ = 0`, as `s = (ρ, θ)` [6.31] (ViSP's
//! `vpFeatureLine`).
//!
//! The interaction matrix needs a plane through the 3-D line that does not contain the optical centre,
//! written here as Chaumette does, `1/Z = A x + B y + C`. ViSP writes the same plane
//! `A' X + B' Y + C' Z + D' = 0`, i.e. `(A, B, C) = −(A', B', C')/D'`; [`Line::from_plane`] takes that form
//! and [`Line::from_planes`] reproduces ViSP's `vpLine` + `vpFeatureBuilder::create` from two planes.
// `!(x > y)` is used on purpose: it rejects NaN as well.

use super::{Feature, write_rows, write_vec};
use crate::error::{Error, Result, check_finite};
use crate::math::{Interaction, Vec2, Vec3, wrap_angle};

/// Smallest distance (m, for a unit normal) of a plane from the optical centre for `1/Z` to be taken from
/// it; ViSP's `vpFeatureLine::interaction` throws below the same bound (`|D| < 1e-6`).
const MIN_PLANE_DISTANCE: f64 = 1e-6;

/// How far (in normalized image units, from the point of the image line nearest the principal point) the
/// line is searched for a point in front of the camera; the image of a point farther out is at infinity to
/// every camera (89.99994° off axis). The same bound limits `|ρ|` in [`Line::from_planes`].
const FAR_IMAGE: f64 = 1e6;

/// Why a plane that puts the whole 3-D line behind the camera is refused.
const BEHIND_WHY: &str =
    "puts the 3-D line behind the camera: 1/Z ≤ 0 all along the image line (within 1e6 of its foot)";

/// The error of a plane `1/Z = A x + B y + C` that puts the whole 3-D line behind the camera.
const BEHIND_CAMERA: Error = Error::Degenerate { input: "line plane (A, B, C) of 1/Z = Ax + By + C", why: BEHIND_WHY };

/// An image line `x cos θ + y sin θ − ρ = 0` (`ρ` signed, `θ` any finite angle) with the plane
/// `1/Z = A x + B y + C` of a 3-D line it is the image of.
///
/// ```
/// # use vs_core::features::line::Line;
/// // The 3-D line X = 0.2, Z = 1 (planes X − 0.2 = 0 and Z − 1 = 0): its image is x = 0.2, i.e. (ρ, θ) = (0.2, 0).
/// let l = Line::from_planes(&[1.0, 0.0, 0.0, -0.2], &[0.0, 0.0, 1.0, -1.0])?;
/// assert!((l.rho() - 0.2).abs() < 1e-15 && l.theta().abs() < 1e-15);
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    rho: f64,
    theta: f64,
    a: f64,
    b: f64,
    c: f64,
}

impl Line {
    /// From `(ρ, θ)` and the plane `1/Z = A x + B y + C` of the 3-D line (Chaumette's [6.31] form).
    /// Every input must be finite; `θ` is kept as given (errors are wrapped, not `θ`).
    ///
    /// The plane must put some of the 3-D line in front of the camera: along the image line, at the signed
    /// distance `t` from its foot `ρ (cos θ, sin θ)`, `1/Z = −λρ + t λθ` ([`Line::interaction`]), which must be
    /// `> 0` for some `|t| ≤ 1e6`; else [`Error::Degenerate`] (e.g. `A = B = 0`, `C ≤ 0`: the line would be
    /// at `Z = 1/C ≤ 0`; ViSP does not check).
    pub fn new(rho: f64, theta: f64, a: f64, b: f64, c: f64) -> Result<Self> {
        check_finite("line (ρ, θ)", &[rho, theta])?;
        check_finite("line plane (A, B, C) of 1/Z = Ax + By + C", &[a, b, c])?;
        let line = Self { rho, theta, a, b, c };
        if line.behind_camera() {
            return Err(BEHIND_CAMERA);
        }
        line.checked()
    }

    /// From `(ρ, θ)` and a plane `A' X + B' Y + C' Z + D' = 0` containing the 3-D line, in the camera frame
    /// (ViSP's `vpFeatureLine::buildFrom(ρ, θ, A, B, C, D)`).
    ///
    /// The plane must not pass through the optical centre: `|D'|/‖(A', B', C')‖ ≥ 1e-6` m (ViSP checks
    /// `|D'| ≥ 1e-6` without normalising, the same for the unit normals [`Line::from_planes`] uses).
    pub fn from_plane(rho: f64, theta: f64, plane: &[f64; 4]) -> Result<Self> {
        Self::from_plane_or(rho, theta, plane, Error::Degenerate { input: "line plane (A, B, C, D)", why: BEHIND_WHY })
    }

    /// [`Line::from_plane`] that returns `behind` when the plane puts the 3-D line behind the camera (so
    /// that the error names what the caller gave).
    pub(crate) fn from_plane_or(rho: f64, theta: f64, plane: &[f64; 4], behind: Error) -> Result<Self> {
        check_finite("line (ρ, θ)", &[rho, theta])?;
        let (n, d) = plane_parts("line plane (A, B, C, D)", plane)?;
        if d.abs() < MIN_PLANE_DISTANCE * n.norm() {
            return Err(Error::Degenerate {
                input: "line plane (A, B, C, D)",
                why: "passes through the optical centre (|D|/‖(A, B, C)‖ < 1e-6 m): 1/Z is not defined from it",
            });
        }
        let abc = -n / d;
        match Self::new(rho, theta, abc.x, abc.y, abc.z) {
            Err(e) if e == BEHIND_CAMERA => Err(behind),
            other => other,
        }
    }

    /// The image of the 3-D line `P1 ∩ P2`, planes `A X + B Y + C Z + D = 0` given in the camera frame,
    /// exactly as ViSP's `vpLine::changeFrame` (with `cMo = I`), `vpLine::projection` and
    /// `vpFeatureBuilder::create(vpFeatureLine, vpLine)`: the planes are first made canonical
    /// ([`canonical_planes`]), then `θ = atan2(B1, A1)`, `ρ = −C1/√(A1² + B1²)`, and the canonical plane with
    /// the larger `|D|` (always the second) gives `1/Z`.
    ///
    /// Errors: non-finite input, a zero normal, parallel planes, a line through (or within 1e-6 m of) the
    /// optical centre, a line whose image is at infinity (it lies in the plane `Z = 0`).
    pub fn from_planes(p1: &[f64; 4], p2: &[f64; 4]) -> Result<Self> {
        let [q1, q2] = canonical_planes(p1, p2)?;
        // vpLine::projection, with the canonical planes (D1 = 0).
        let a = q2[0] * q1[3] - q1[0] * q2[3];
        let b = q2[1] * q1[3] - q1[1] * q2[3];
        let c = q2[2] * q1[3] - q1[2] * q2[3];
        let s = a * a + b * b;
        // s = D2² (A1² + B1²); ViSP throws for s ≤ 1e-8, we for A1² + B1² ≤ 1e-12 (|ρ| ≤ 1e6).
        if !(q1[0] * q1[0] + q1[1] * q1[1] > 1.0 / (FAR_IMAGE * FAR_IMAGE)) {
            return Err(Error::Degenerate {
                input: "3-D line (two planes)",
                why: "lies in the plane Z = 0 through the optical centre: its image is at infinity",
            });
        }
        let rho = -c / libm::sqrt(s);
        let theta = libm::atan2(b, a);
        // vpFeatureBuilder::create: the plane with the larger |D| (|D1| > |D2| strictly picks P1).
        let plane = if q1[3].abs() > q2[3].abs() { q1 } else { q2 };
        let behind = Error::Degenerate {
            input: "3-D line (two planes)",
            why: "is behind the camera: Z ≤ 0 all along it (1/Z ≤ 0 along its image line, within 1e6 of its foot)",
        };
        Self::from_plane_or(rho, theta, &plane, behind)
    }

    /// `ρ`.
    #[inline]
    pub fn rho(&self) -> f64 {
        self.rho
    }
    /// `θ`.
    #[inline]
    pub fn theta(&self) -> f64 {
        self.theta
    }
    /// The plane `(A, B, C)` with `1/Z = A x + B y + C`.
    #[inline]
    pub fn plane_inv_depth(&self) -> Vec3 {
        Vec3::new(self.a, self.b, self.c)
    }

    /// `s = (ρ, θ)`.
    #[inline]
    pub fn s(&self) -> Vec2 {
        Vec2::new(self.rho, self.theta)
    }

    /// `L` [6.31], with `λρ = −Aρ cos θ − Bρ sin θ − C` and `λθ = −A sin θ + B cos θ`:
    /// `Lρ = [λρ cos θ, λρ sin θ, −λρ ρ, (1+ρ²) sin θ, −(1+ρ²) cos θ, 0]`,
    /// `Lθ = [λθ cos θ, λθ sin θ, −λθ ρ, −ρ cos θ, −ρ sin θ, −1]`.
    #[inline]
    pub fn interaction(&self) -> Interaction<2> {
        let (rho, (si, co)) = (self.rho, libm::sincos(self.theta));
        let l_rho = -self.a * rho * co - self.b * rho * si - self.c;
        let l_theta = -self.a * si + self.b * co;
        let r2 = 1.0 + rho * rho;
        Interaction::<2>::new(
            l_rho * co,
            l_rho * si,
            -l_rho * rho,
            r2 * si,
            -r2 * co,
            0.0,
            l_theta * co,
            l_theta * si,
            -l_theta * rho,
            -rho * co,
            -rho * si,
            -1.0,
        )
    }

    /// `s − s*`, the `θ` error wrapped to `(−π, π]` (ViSP wraps to `[−π, π]`).
    #[inline]
    pub fn error(&self, desired: &Line) -> Vec2 {
        Vec2::new(self.rho - desired.rho, wrap_angle(self.theta - desired.theta))
    }

    /// Whether `1/Z = A x + B y + C ≤ 0` all along the image line within [`FAR_IMAGE`] of its foot: the
    /// plane's inverse depth is `−λρ + t λθ` at the distance `t`, largest at `|t| = FAR_IMAGE`. An overflow
    /// (NaN) is left to [`Line::checked`].
    fn behind_camera(&self) -> bool {
        let (si, co) = libm::sincos(self.theta);
        let at_foot = self.a * self.rho * co + self.b * self.rho * si + self.c;
        let slope = -self.a * si + self.b * co;
        at_foot + FAR_IMAGE * slope.abs() <= 0.0
    }

    /// Checks that `s` and `L` are finite (they may overflow for huge finite inputs).
    fn checked(self) -> Result<Self> {
        check_finite("line s", self.s().as_slice())?;
        check_finite("line interaction matrix", self.interaction().as_slice())?;
        Ok(self)
    }
}

impl Feature for Line {
    fn name(&self) -> &'static str {
        "line"
    }
    fn dim(&self) -> usize {
        2
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        write_vec(&self.s(), s);
        write_rows(&self.interaction(), l);
    }
    fn is_angle(&self, i: usize) -> bool {
        i == 1
    }
}

/// Splits a plane `[A, B, C, D]` into its normal and `D`, checking it is finite with a non-zero normal.
pub(crate) fn plane_parts(input: &'static str, p: &[f64; 4]) -> Result<(Vec3, f64)> {
    check_finite(input, p)?;
    let n = Vec3::new(p[0], p[1], p[2]);
    if !(n.norm() > 0.0) {
        return Err(Error::Degenerate { input, why: "zero normal (A, B, C)" });
    }
    Ok((n, p[3]))
}

/// ViSP's canonical pair of planes for the 3-D line `P1 ∩ P2` (`vpLine::changeFrame` with `cMo = I`),
/// planes `[A, B, C, D]` with `A X + B Y + C Z + D = 0` in the camera frame.
///
/// The result has `P1` through the optical centre (`D1 = 0`) with a unit normal, and `P2` orthogonal to `P1`
/// with a unit normal and `D2 < 0` (`−D2` is then the distance of the line from the optical centre). The
/// arithmetic follows ViSP's step by step, so the signs (of `P1`'s normal in particular, which depends on
/// the input planes) are ViSP's.
///
/// Errors: non-finite input, a zero normal, parallel planes, a line within 1e-6 m of the optical centre.
pub fn canonical_planes(p1: &[f64; 4], p2: &[f64; 4]) -> Result<[[f64; 4]; 2]> {
    let (n1, d1) = plane_parts("line plane 1 (A, B, C, D)", p1)?;
    let (n2, d2) = plane_parts("line plane 2 (A, B, C, D)", p2)?;
    let dir = n1.cross(&n2);
    if !(dir.norm() > 1e-12 * n1.norm() * n2.norm()) {
        return Err(Error::Degenerate { input: "3-D line (two planes)", why: "the planes are parallel" });
    }
    let through_centre = Error::Degenerate {
        input: "3-D line (two planes)",
        why: "passes within 1e-6 m of the optical centre: its image is a point",
    };
    let (a1, b1, c1, dd1) = (n1.x, n1.y, n1.z, d1);
    let (mut a2, mut b2, mut c2, mut dd2) = (n2.x, n2.y, n2.z, d2);
    // Direction of the line: N1 × N2.
    let (da, db, dc) = (b1 * c2 - c1 * b2, c1 * a2 - a1 * c2, a1 * b2 - b1 * a2);
    // P1 through the origin: D1 N2 − D2 N1.
    let (pa, pb, pc) = (a2 * dd1 - a1 * dd2, b2 * dd1 - b1 * dd2, c2 * dd1 - c1 * dd2);
    if dd2.abs() < dd1.abs() {
        (a2, b2, c2, dd2) = (a1, b1, c1, dd1);
    }
    let norm1 = libm::sqrt(pa * pa + pb * pb + pc * pc);
    if !(norm1 > 0.0) || !(1.0 / norm1).is_finite() {
        return Err(through_centre);
    }
    let k1 = 1.0 / norm1;
    let (q1a, q1b, q1c) = (pa * k1, pb * k1, pc * k1);
    // N2_new = (N1 × N2) × N1_new, unit.
    let (ua, ub, uc) = (db * q1c - dc * q1b, dc * q1a - da * q1c, da * q1b - db * q1a);
    let k2 = 1.0 / libm::sqrt(ua * ua + ub * ub + uc * uc);
    let (ua, ub, uc) = (ua * k2, ub * k2, uc * k2);
    dd2 /= a2 * ua + b2 * ub + c2 * uc;
    let (mut q2a, mut q2b, mut q2c) = (ua, ub, uc);
    if dd2 > 0.0 {
        (q2a, q2b, q2c, dd2) = (-q2a, -q2b, -q2c, -dd2);
    }
    let out = [[q1a, q1b, q1c, 0.0], [q2a, q2b, q2c, dd2]];
    if !out.as_flattened().iter().all(|v| v.is_finite()) || !(dd2.abs() >= MIN_PLANE_DISTANCE) {
        return Err(through_centre);
    }
    Ok(out)
}
