//! P3P: the up to four poses that project three points exactly, by Grunert's elimination [HAR 94]: the
//! distances `sᵢ` along the bearing vectors obey the law of cosines; with `s₂ = u s₁`, `s₃ = v s₁` it reduces
//! to two conics in `(u, v)` whose resultant in `u` is a quartic in `v`. Each root gives the camera-frame
//! points, and the pose follows by absolute orientation (the polar factor of the cross-covariance [HOR 87]).
//!
//! [HAR 94] Haralick, Lee, Ottenberg & Nölle, *Review and analysis of solutions of the three point perspective
//! pose estimation problem*, IJCV 1994; [HOR 87] Horn, *Closed-form solution of absolute orientation using
//! unit quaternions*, JOSA A 1987.

use super::nearest_rotation;
use nalgebra::Matrix4;
use nalgebra::linalg::Schur;
use vs_core::math::{Mat3, Pose, Vec2, Vec3, pose_from_parts};

/// A polynomial, lowest degree first.
type Poly = [f64; 5];

fn mul(a: &Poly, b: &Poly) -> Poly {
    let mut c = [0.0; 5];
    for (i, a_i) in a.iter().enumerate() {
        // c[i + j] += a[i] b[j] for i + j < 5.
        for (c_ij, b_j) in c.iter_mut().skip(i).zip(b) {
            *c_ij += a_i * b_j;
        }
    }
    c
}

fn sub(a: &Poly, b: &Poly) -> Poly {
    let mut c = *a;
    c.iter_mut().zip(b).for_each(|(c_i, b_i)| *c_i -= b_i);
    c
}

fn add(a: &Poly, b: &Poly) -> Poly {
    let mut c = *a;
    c.iter_mut().zip(b).for_each(|(c_i, b_i)| *c_i += b_i);
    c
}

fn eval(p: &Poly, x: f64) -> f64 {
    p.iter().rev().fold(0.0, |acc, c| acc * x + c)
}

fn eval_derivative(p: &Poly, x: f64) -> f64 {
    p.iter().enumerate().skip(1).rev().fold(0.0, |acc, (i, c)| acc * x + i as f64 * c)
}

/// The real roots of a polynomial of degree ≤ 4 (eigenvalues of the companion matrix, polished by Newton).
fn real_roots(p: &Poly) -> Vec<f64> {
    let scale = p.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    if !(scale > 0.0 && scale.is_finite()) {
        return Vec::new();
    }
    let Some(degree) = p.iter().rposition(|c| c.abs() > 1e-12 * scale).filter(|&d| d > 0) else {
        return Vec::new();
    };
    let Some((lower, &[lead, ..])) = p.split_at_checked(degree) else { return Vec::new() };
    // First row −p[degree − 1 − i]/lead, ones under the diagonal (only the leading degree × degree block is kept).
    let mut companion = Matrix4::zeros();
    companion.row_mut(0).iter_mut().zip(lower.iter().rev()).for_each(|(m, c)| *m = -c / lead);
    companion.fixed_view_mut::<3, 3>(1, 0).fill_diagonal(1.0);
    let companion = companion.view((0, 0), (degree, degree)).clone_owned();
    // A bounded Schur iteration: `complex_eigenvalues` on the matrix itself has no iteration limit.
    let Some(schur) = Schur::try_new(companion, f64::EPSILON, 10_000) else { return Vec::new() };
    let eigenvalues = schur.complex_eigenvalues();
    let mut roots = Vec::with_capacity(degree);
    for z in eigenvalues.iter() {
        if z.im.abs() > 1e-6 * (1.0 + z.re.abs()) {
            continue;
        }
        let mut x = z.re;
        for _ in 0..8 {
            let d = eval_derivative(p, x);
            if d == 0.0 {
                break;
            }
            let step = eval(p, x) / d;
            x -= step;
            if step.abs() <= 1e-15 * (1.0 + x.abs()) {
                break;
            }
        }
        if x.is_finite() {
            roots.push(x);
        }
    }
    roots
}

/// The poses `cMo` placing the three object points `object` on the rays of the normalized image points
/// `image` (at most four; none for a degenerate triangle).
pub(super) fn p3p(image: &[Vec2; 3], object: &[Vec3; 3]) -> Vec<Pose> {
    let f: [Vec3; 3] = image.map(|m| Vec3::new(m.x, m.y, 1.0).normalize());
    let a2 = (object[1] - object[2]).norm_squared();
    let b2 = (object[0] - object[2]).norm_squared();
    let c2 = (object[0] - object[1]).norm_squared();
    if !(a2 > 0.0 && b2 > 0.0 && c2 > 0.0) {
        return Vec::new();
    }
    let (ca, cb, cg) = (f[1].dot(&f[2]), f[0].dot(&f[2]), f[0].dot(&f[1]));
    // w(v) = 1 + v² − 2 v cos β  (so that s₁² w(v) = b²).
    let w: Poly = [1.0, -2.0 * cb, 1.0, 0.0, 0.0];
    // Conic 1: u² + p1 u + q1 = 0; conic 2: u² + p2(v) u + q2(v) = 0.
    let p1: Poly = [-2.0 * cg, 0.0, 0.0, 0.0, 0.0];
    let q1: Poly = sub(&[1.0, 0.0, 0.0, 0.0, 0.0], &w.map(|x| x * c2 / b2));
    let p2: Poly = [0.0, -2.0 * ca, 0.0, 0.0, 0.0];
    let q2: Poly = sub(&[0.0, 0.0, 1.0, 0.0, 0.0], &w.map(|x| x * a2 / b2));
    // Resultant in u of two monic quadratics: (q1 − q2)² + (p1 − p2)(p1 q2 − q1 p2).
    let dq = sub(&q1, &q2);
    let dp = sub(&p1, &p2);
    let quartic = add(&mul(&dq, &dq), &mul(&dp, &sub(&mul(&p1, &q2), &mul(&q1, &p2))));
    let mut poses = Vec::with_capacity(4);
    for v in real_roots(&quartic) {
        let den = eval(&dp, v);
        if den.abs() < 1e-14 {
            continue;
        }
        let u = -eval(&dq, v) / den;
        let wv = eval(&w, v);
        if !(u > 0.0 && v > 0.0 && wv > 0.0) {
            continue;
        }
        let s1 = (b2 / wv).sqrt();
        let q = [f[0] * s1, f[1] * (u * s1), f[2] * (v * s1)];
        if let Some(pose) = absolute_orientation(&q, object) {
            poses.push(pose);
        }
    }
    poses
}

/// The rigid motion `q = R p + t` that best maps the points `p` onto `q` [HOR 87].
fn absolute_orientation(q: &[Vec3; 3], p: &[Vec3; 3]) -> Option<Pose> {
    let qc = (q[0] + q[1] + q[2]) / 3.0;
    let pc = (p[0] + p[1] + p[2]) / 3.0;
    let mut h = Mat3::zeros();
    for (qi, pi) in q.iter().zip(p) {
        h += (qi - qc) * (pi - pc).transpose();
    }
    let r = nearest_rotation(&h)?;
    Some(pose_from_parts(&(qc - r * pc), &r))
}
