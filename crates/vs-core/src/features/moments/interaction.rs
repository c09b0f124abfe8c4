//! Interaction matrices of the moment features on the plane `1/Z = A x + B y + C`: raw moments (Chaumette
//! 2004 eq. 13), centred moments (eq. 15), area, centroid, orientation [6.40] and the normalized area and
//! centroid of [TAH 03], for dense objects and for point sets.
//!
//! With `κ = 1` for a dense object and `κ = 0` for a point set, the image flow `(ẋ, ẏ)` of the object's
//! points gives `ṁ_ij = ∬ (i x^(i−1) y^j ẋ + j x^i y^(j−1) ẏ + κ x^i y^j div(ẋ, ẏ))` (the surface element
//! of a dense object moves too): every weight `i + j + 3` of the paper is `i + j + 3κ` here.

use super::DepthPlane;
use super::MAX_ORDER;
use super::object::{Moments, Table};
use crate::math::Interaction;

/// `t[i][j]`, 0 for a negative index (callers keep `i + j ≤ MAX_ORDER`).
#[inline]
fn at(t: &Table, i: isize, j: isize) -> f64 {
    if i < 0 || j < 0 || i + j > MAX_ORDER as isize {
        return 0.0;
    }
    t.get(i as usize).and_then(|r| r.get(j as usize)).copied().unwrap_or(0.0)
}

#[inline]
fn kappa(mo: &Moments) -> f64 {
    if mo.is_discrete() { 0.0 } else { 1.0 }
}

#[inline]
fn row(v: [f64; 6]) -> Interaction<1> {
    Interaction::<1>::from_row_slice(&v)
}

/// `L_mij` (Chaumette 2004, eq. 13; needs `i + j + 1 ≤ MAX_ORDER`):
/// `vx = −i(A m_ij + B m_(i−1,j+1) + C m_(i−1,j)) − κA m_ij`,
/// `vy = −j(A m_(i+1,j−1) + B m_ij + C m_(i,j−1)) − κB m_ij`,
/// `vz = w(A m_(i+1,j) + B m_(i,j+1) + C m_ij) − κC m_ij`, `ωx = w m_(i,j+1) + j m_(i,j−1)`,
/// `ωy = −w m_(i+1,j) − i m_(i−1,j)`, `ωz = i m_(i−1,j+1) − j m_(i+1,j−1)`, with `w = i + j + 3κ`.
pub(crate) fn basic(mo: &Moments, i: usize, j: usize, plane: &DepthPlane) -> Interaction<1> {
    let t = mo.raw_table();
    let (a, b, c, k) = (plane.a(), plane.b(), plane.c(), kappa(mo));
    let (fi, fj) = (i as f64, j as f64);
    let (i, j) = (i as isize, j as isize);
    let m = |p: isize, q: isize| at(t, p, q);
    let w = fi + fj + 3.0 * k;
    let mij = m(i, j);
    row([
        -fi * (a * mij + b * m(i - 1, j + 1) + c * m(i - 1, j)) - k * a * mij,
        -fj * (a * m(i + 1, j - 1) + b * mij + c * m(i, j - 1)) - k * b * mij,
        w * (a * m(i + 1, j) + b * m(i, j + 1) + c * mij) - k * c * mij,
        w * m(i, j + 1) + fj * m(i, j - 1),
        -w * m(i + 1, j) - fi * m(i - 1, j),
        fi * m(i - 1, j + 1) - fj * m(i + 1, j - 1),
    ])
}

/// `L_μij` (Chaumette 2004, eq. 15, exact for any plane; needs `i + j + 1 ≤ MAX_ORDER`), with
/// `n_kl = μ_kl / m00`, `g = 1 + 3κ`:
/// `vx = −(i+κ)A μ_ij − iB μ_(i−1,j+1)`, `vy = −jA μ_(i+1,j−1) − (j+κ)B μ_ij`,
/// `ωx = (i+j+3κ) μ_(i,j+1) + i xg μ_(i−1,j+1) + (i+2j+3κ) yg μ_ij − i g n11 μ_(i−1,j) − j g n02 μ_(i,j−1)`,
/// `ωy = −(i+j+3κ) μ_(i+1,j) − (2i+j+3κ) xg μ_ij − j yg μ_(i+1,j−1) + i g n20 μ_(i−1,j) + j g n11 μ_(i,j−1)`,
/// `ωz = i μ_(i−1,j+1) − j μ_(i+1,j−1)`, `vz = −A ωy + B ωx + (i+j+2κ) C μ_ij`.
pub(crate) fn centered(mo: &Moments, i: usize, j: usize, plane: &DepthPlane) -> Interaction<1> {
    let t = mo.centred_table();
    let (a, b, c, k) = (plane.a(), plane.b(), plane.c(), kappa(mo));
    let g = mo.centroid();
    let (xg, yg) = (g.x, g.y);
    let m00 = mo.raw_table()[0][0];
    let (fi, fj) = (i as f64, j as f64);
    let (i, j) = (i as isize, j as isize);
    let mu = |p: isize, q: isize| at(t, p, q);
    let (n20, n11, n02) = (mu(2, 0) / m00, mu(1, 1) / m00, mu(0, 2) / m00);
    let gk = 1.0 + 3.0 * k;
    let w = fi + fj + 3.0 * k;
    let muij = mu(i, j);
    let wx = w * mu(i, j + 1) + fi * xg * mu(i - 1, j + 1) + (fi + 2.0 * fj + 3.0 * k) * yg * muij
        - fi * gk * n11 * mu(i - 1, j)
        - fj * gk * n02 * mu(i, j - 1);
    let wy = -w * mu(i + 1, j) - (2.0 * fi + fj + 3.0 * k) * xg * muij - fj * yg * mu(i + 1, j - 1)
        + fi * gk * n20 * mu(i - 1, j)
        + fj * gk * n11 * mu(i, j - 1);
    row([
        -(fi + k) * a * muij - fi * b * mu(i - 1, j + 1),
        -fj * a * mu(i + 1, j - 1) - (fj + k) * b * muij,
        -a * wy + b * wx + (fi + fj + 2.0 * k) * c * muij,
        wx,
        wy,
        fi * mu(i - 1, j + 1) - fj * mu(i + 1, j - 1),
    ])
}

/// `L_a`: dense `a = m00`, `L = [−aA, −aB, a(3/Zg − C), 3a yg, −3a xg, 0]`; point set
/// `a = μ20 + μ02`, `L = L_μ20 + L_μ02`.
pub(crate) fn area(mo: &Moments, plane: &DepthPlane) -> Interaction<1> {
    if mo.is_discrete() { centered(mo, 2, 0, plane) + centered(mo, 0, 2, plane) } else { basic(mo, 0, 0, plane) }
}

/// `L_(xg, yg)` [6.34] (Chaumette 2004, eq. 19 for `f = 4`), with `1/Zg = A xg + B yg + C`,
/// `n_kl = μ_kl / m00` and `f = 1 + 3κ` (4 dense, 1 for a point set):
/// `[−1/Zg, 0, xg/Zg + f(A n20 + B n11), xg yg + f n11, −(1 + xg² + f n20), yg;`
/// ` 0, −1/Zg, yg/Zg + f(A n11 + B n02), 1 + yg² + f n02, −xg yg − f n11, −xg]`.
pub(crate) fn centroid(mo: &Moments, plane: &DepthPlane) -> Interaction<2> {
    let t = mo.centred_table();
    let m00 = mo.raw_table()[0][0];
    let (a, b) = (plane.a(), plane.b());
    let g = mo.centroid();
    let (xg, yg) = (g.x, g.y);
    let izg = plane.inverse_depth(xg, yg);
    let f = 1.0 + 3.0 * kappa(mo);
    let (n20, n11, n02) = (t[2][0] / m00, t[1][1] / m00, t[0][2] / m00);
    #[rustfmt::skip]
    let l = Interaction::<2>::new(
        -izg, 0.0, xg * izg + f * (a * n20 + b * n11), xg * yg + f * n11, -(1.0 + xg * xg + f * n20), yg,
        0.0, -izg, yg * izg + f * (a * n11 + b * n02), 1.0 + yg * yg + f * n02, -xg * yg - f * n11, -xg,
    );
    l
}

/// `L_α` [6.40], from `α = ½ atan2(2μ11, μ20 − μ02)`: with `d = μ20 − μ02`, `D = d² + 4μ11²`,
/// `L_α = (d L_μ11 − μ11 (L_μ20 − L_μ02)) / D`. Expanded (μ of order ≤ 3 only):
/// `ωx = (β(μ12 d + μ11(μ03 − μ21)) + γ xg(μ02 d − 2μ11²) + γ yg μ11(μ20 + μ02)) / D`,
/// `ωy = (β(−μ21 d + μ11(μ30 − μ12)) + γ xg μ11(μ20 + μ02) − γ yg(μ20 d + 2μ11²)) / D`, `ωz = −1`,
/// `vz = B ωx − A ωy`, and `vx`, `vy` free of `C` and of the weights, with `γ = 1` and `β = 2 + 3κ`:
/// 5 for a dense object (the chapter's form, ViSP's), 2 for a point set (ViSP 3.5 uses `β = 4, γ = 2`,
/// twice the exact `ωx`, `ωy`). Infinite for an isotropic object (`D = 0`); the caller checks.
pub(crate) fn alpha(mo: &Moments, plane: &DepthPlane) -> Interaction<1> {
    let t = mo.centred_table();
    let (mu20, mu11, mu02) = (t[2][0], t[1][1], t[0][2]);
    let d = mu20 - mu02;
    let den = d * d + 4.0 * mu11 * mu11;
    (centered(mo, 1, 1, plane) * d - (centered(mo, 2, 0, plane) - centered(mo, 0, 2, plane)) * mu11) / den
}

/// `L_an = −an/(2a) L_a` for `an = Z*·√(a*/a)` [TAH 03].
pub(crate) fn area_normalized(mo: &Moments, plane: &DepthPlane, an: f64) -> Interaction<1> {
    area(mo, plane) * (-an / (2.0 * mo.area()))
}

/// `L_(xn, yn) = an L_(xg, yg) + (xg, yg) L_an` for `(xn, yn) = an (xg, yg)` [TAH 03] (exact; ViSP's
/// dense `∂xn/∂vx` has `−A·xn` where this has `−A·xn/2`).
pub(crate) fn centroid_normalized(mo: &Moments, plane: &DepthPlane, an: f64) -> Interaction<2> {
    let l_an = area_normalized(mo, plane, an);
    let g = mo.centroid();
    let mut l = centroid(mo, plane) * an;
    let (rx, ry) = (l.row(0) + l_an * g.x, l.row(1) + l_an * g.y);
    l.set_row(0, &rx);
    l.set_row(1, &ry);
    l
}
