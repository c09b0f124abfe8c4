//! Least-squares solves of `L x = b` for a `K × 6` interaction matrix: the pseudo-inverse with an explicit
//! rank tolerance (ViSP drops `σ ≤ 1e-6·σ_max`), damped least squares, and a fast path through the 6×6
//! normal equations `LᵀL` that falls back to the SVD when it cannot be trusted.
//!
//! * [`svd`] is a one-sided Jacobi SVD (Hestenes) of the `K × 6` matrix, for any `K` (also `K < 6`), on the
//!   stack. It is backward stable and gives the small singular values to high relative accuracy.
//! * [`NormalFactor`] inverts the normal matrix `LᵀL + μ²I` (only the upper triangle of the symmetric Gram
//!   matrix is formed) by 3×3 blocks — a block `LDLᵀ` with adjugates, two divisions and no square root.
//!   It also yields a rigorous condition bound: `κ_F = √(tr(LᵀL) · tr((LᵀL)⁻¹))` satisfies
//!   `cond₂(L) ≤ κ_F ≤ 6 cond₂(L)` (as `λ_max/λ_min ≤ Σλ_i Σ1/λ_i ≤ 36 λ_max/λ_min`).
//! * [`Solver`] uses the normal equations when the factorisation succeeds and `κ_F` is at most the
//!   fast-path limit (so `L` certainly has full rank 6 and the normal equations lose at most
//!   `ε·κ_F²` in relative accuracy), and the SVD otherwise.
//!
//! ```
//! # use vs_core::solve::{Solver, Method};
//! # use vs_core::math::Interaction;
//! # use nalgebra::SVector;
//! let l = Interaction::<8>::from_fn(|i, j| if i % 6 == j { 1.0 + i as f64 } else { 0.1 * (i + j) as f64 });
//! let b = SVector::<f64, 8>::from_fn(|i, _| i as f64);
//! let (x, info) = Solver::new().solve(&l, 8, &b);
//! let (x_svd, info_svd) = Solver::new().svd_only().solve(&l, 8, &b);
//! assert_eq!((info.method, info_svd.method), (Method::NormalEquations, Method::Svd));
//! assert!((x - x_svd).norm() <= 1e-12 * x.norm());
//! ```

use crate::error::{Error, Result, check_tolerance};
use crate::math::{Interaction, Mat6, Vec6};
use nalgebra::{SMatrix, SVector};

/// ViSP's pseudo-inverse threshold: singular values `σ ≤ 1e-6·σ_max` are dropped.
pub const VISP_RANK_TOLERANCE: f64 = 1e-6;

/// Default bound on `κ_F` (≥ `cond₂ L`) under which the normal equations are used. The normal equations
/// lose about `ε κ²` of relative accuracy: at `1e3` the fast path stays within a few `1e-9` of the SVD in
/// the worst case (2e-9 over 3000 random 4-point stacks, `tests/solve_decisions.rs`; typically ~1e-14 on
/// servoing matrices, whose condition numbers are 10–200).
pub const DEFAULT_FAST_CONDITION_LIMIT: f64 = 1e3;

/// Largest number of Jacobi sweeps (convergence is quadratic; 6 columns need about 6–8).
const MAX_SWEEPS: usize = 40;

/// Which algorithm produced a solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Method {
    /// The normal equations `LᵀL x = Lᵀb`, inverted by 3×3 blocks (the fast path).
    NormalEquations,
    /// The singular value decomposition.
    Svd,
    /// No solve: `x = Lᵀ b` (ViSP's `TRANSPOSE` inversion) or a cached matrix product.
    Product,
}

impl Method {
    /// `"normal_equations"`, `"svd"` or `"product"`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::NormalEquations => "normal_equations",
            Method::Svd => "svd",
            Method::Product => "product",
        }
    }
}

/// What a solve reports about `L`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveInfo {
    /// The algorithm used.
    pub method: Method,
    /// Rank of `L`: singular values `σ > tolerance · σ_max` (6 on the fast path, which only runs when this
    /// is certain).
    pub rank: usize,
    /// Condition number `σ_max / σ_min` over the `min(rows, 6)` singular values (`∞` when `σ_min = 0`).
    /// On the fast path this is the bound `κ_F ∈ [cond₂ L, 6 cond₂ L]` (see [`SolveInfo::condition_is_bound`]).
    pub condition: f64,
    /// Whether [`SolveInfo::condition`] is the fast path's upper bound rather than the exact value.
    pub condition_is_bound: bool,
    /// The singular values in decreasing order (zeros past `min(rows, 6)`), when the SVD ran.
    pub singular_values: Option<[f64; 6]>,
}

/// The one-sided Jacobi SVD `L = U Σ Vᵀ` of a `K × C` matrix (`C = 6` for interaction matrices; other widths
/// for joint-space Jacobians), sorted by decreasing singular value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Svd<const K: usize, const C: usize = 6> {
    /// Columns `L v_i = σ_i u_i` (the left singular vectors scaled by their singular values).
    lv: SMatrix<f64, K, C>,
    v: SMatrix<f64, C, C>,
    sigma: [f64; C],
}

/// The one-sided Jacobi SVD of a `K × 6` interaction matrix (any `K`, also `K < 6`). Non-finite entries give
/// non-finite singular values; the callers in this crate only pass finite matrices.
#[inline]
pub fn svd<const K: usize>(a: &Interaction<K>) -> Svd<K> {
    svd_of(a)
}

/// The one-sided Jacobi SVD (Hestenes) of any fixed-size `K × C` matrix: plane rotations on pairs of columns
/// until all are orthogonal (to `ε`); then `σ_j = ‖column j‖`.
pub fn svd_of<const K: usize, const C: usize>(a: &SMatrix<f64, K, C>) -> Svd<K, C> {
    let mut u = *a;
    let mut v = SMatrix::<f64, C, C>::identity();
    // Columns below this squared norm are numerically zero: rotating them against each other only shuffles
    // rounding noise (with two or more zero singular values it would never stop before MAX_SWEEPS).
    let negligible = {
        let f = f64::EPSILON * a.norm();
        f * f
    };
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for p in 0..C.saturating_sub(1) {
            for q in (p + 1)..C {
                let (mut alpha, mut beta, mut gamma) = (0.0, 0.0, 0.0);
                for i in 0..K {
                    let (x, y) = (u[(i, p)], u[(i, q)]);
                    alpha += x * x;
                    beta += y * y;
                    gamma += x * y;
                }
                if gamma == 0.0
                    || alpha <= negligible
                    || beta <= negligible
                    || gamma.abs() <= f64::EPSILON * libm::sqrt(alpha) * libm::sqrt(beta)
                {
                    continue;
                }
                rotated = true;
                let zeta = (beta - alpha) / (2.0 * gamma);
                let t = if zeta.abs() > 1e150 {
                    0.5 / zeta
                } else {
                    let t = 1.0 / (zeta.abs() + libm::sqrt(1.0 + zeta * zeta));
                    if zeta < 0.0 { -t } else { t }
                };
                let c = 1.0 / libm::sqrt(1.0 + t * t);
                let s = c * t;
                for i in 0..K {
                    let (x, y) = (u[(i, p)], u[(i, q)]);
                    u[(i, p)] = c * x - s * y;
                    u[(i, q)] = s * x + c * y;
                }
                for i in 0..C {
                    let (x, y) = (v[(i, p)], v[(i, q)]);
                    v[(i, p)] = c * x - s * y;
                    v[(i, q)] = s * x + c * y;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let mut sigma = [0.0; C];
    for (j, s) in sigma.iter_mut().enumerate() {
        *s = u.column(j).norm();
    }
    // Selection sort, descending, moving the columns along.
    for j in 0..C {
        let mut best = j;
        for k in (j + 1)..C {
            if sigma[k] > sigma[best] {
                best = k;
            }
        }
        if best != j {
            sigma.swap(j, best);
            u.swap_columns(j, best);
            v.swap_columns(j, best);
        }
    }
    Svd { lv: u, v, sigma }
}

impl<const K: usize, const C: usize> Svd<K, C> {
    /// The singular values, decreasing (at most `min(K, C)` are non-zero).
    #[inline]
    pub fn singular_values(&self) -> [f64; C] {
        self.sigma
    }

    /// The right singular vectors (columns), in the order of [`Svd::singular_values`].
    #[inline]
    pub fn v(&self) -> &SMatrix<f64, C, C> {
        &self.v
    }

    /// The left singular vector `u_i` (zero when `σ_i = 0`).
    pub fn u(&self, i: usize) -> SVector<f64, K> {
        let s = self.sigma.get(i).copied().unwrap_or(0.0);
        if s > 0.0 && i < C { self.lv.column(i) / s } else { SVector::zeros() }
    }

    /// Number of singular values `σ > tolerance · σ_max` (ViSP's rule; `0` for the zero matrix).
    pub fn rank(&self, tolerance: f64) -> usize {
        let smax = self.sigma.first().copied().unwrap_or(0.0);
        if smax <= 0.0 {
            return 0;
        }
        let threshold = tolerance * smax;
        self.sigma.iter().filter(|&&s| s > threshold).count()
    }

    /// `σ_max / σ_min` over the first `min(rows, C)` singular values (`∞` if that `σ_min` is zero, `0` for an
    /// empty matrix).
    pub fn condition(&self, rows: usize) -> f64 {
        let n = rows.min(C);
        if n == 0 {
            return 0.0;
        }
        let smin = self.sigma[n - 1];
        if smin > 0.0 { self.sigma[0] / smin } else { f64::INFINITY }
    }

    /// `x = L⁺ b`, the minimum-norm least-squares solution keeping the singular values above
    /// `tolerance · σ_max`.
    pub fn solve(&self, b: &SVector<f64, K>, tolerance: f64) -> SVector<f64, C> {
        let r = self.rank(tolerance);
        let mut x = SVector::<f64, C>::zeros();
        for i in 0..r {
            let s2 = self.sigma[i] * self.sigma[i];
            x += self.v.column(i) * (self.lv.column(i).dot(b) / s2);
        }
        x
    }

    /// Damped least squares `x = (LᵀL + μ²I)⁻¹ Lᵀ b = Σ σ_i/(σ_i² + μ²) v_i u_iᵀ b` (`μ = damping`).
    pub fn solve_damped(&self, b: &SVector<f64, K>, damping: f64) -> SVector<f64, C> {
        let mu2 = damping * damping;
        let mut x = SVector::<f64, C>::zeros();
        for i in 0..C {
            let s2 = self.sigma[i] * self.sigma[i];
            if self.sigma[i] > 0.0 {
                x += self.v.column(i) * (self.lv.column(i).dot(b) / (s2 + mu2));
            }
        }
        x
    }

    /// The pseudo-inverse `L⁺ = Σ_{σ_i > tol·σ_max} v_i u_iᵀ / σ_i` (C × K).
    pub fn pseudo_inverse(&self, tolerance: f64) -> SMatrix<f64, C, K> {
        let r = self.rank(tolerance);
        let mut p = SMatrix::<f64, C, K>::zeros();
        for i in 0..r {
            let s2 = self.sigma[i] * self.sigma[i];
            p += self.v.column(i) * (self.lv.column(i).transpose() / s2);
        }
        p
    }

    /// The damped inverse `(LᵀL + μ²I)⁻¹ Lᵀ` (C × K).
    pub fn damped_inverse(&self, damping: f64) -> SMatrix<f64, C, K> {
        let mu2 = damping * damping;
        let mut p = SMatrix::<f64, C, K>::zeros();
        for i in 0..C {
            if self.sigma[i] > 0.0 {
                let s2 = self.sigma[i] * self.sigma[i];
                p += self.v.column(i) * (self.lv.column(i).transpose() / (s2 + mu2));
            }
        }
        p
    }
}

/// The upper triangle (`g[i][j]`, `i ≤ j`) of the Gram matrix `LᵀL` ([`normal_rows`] over the rows of `a`;
/// the three entries below the diagonal that come along are unused).
#[inline]
pub fn gram<const K: usize>(a: &Interaction<K>) -> [[f64; 6]; 6] {
    normal_rows(matrix_rows(a, K, None)).0
}

/// The first `n` rows of `a` with the entries of `b` (zeros without `b`), for [`normal_rows`].
#[inline(always)]
fn matrix_rows<'a, const K: usize>(
    a: &'a Interaction<K>,
    n: usize,
    b: Option<&'a SVector<f64, K>>,
) -> impl Iterator<Item = ([f64; 6], f64)> + 'a {
    (0..n.min(K)).map(move |r| (core::array::from_fn(|j| a[(r, j)]), b.map_or(0.0, |b| b[r])))
}

/// The upper triangle of `LᵀL` and `Lᵀb`, accumulated over the pairs `(r, b_r)` of the rows
/// of `L` (and their number): `LᵀL = Σ r rᵀ`, `Lᵀb = Σ b_r r`, each entry summed in row order. The loops
/// have constant bounds (whole pairs of columns: rows 0–1 of `G` from column 0, 2–3 from column 2, 4–5 from
/// column 4; the three entries below the diagonal that come along are unused) so that they unroll.
#[inline(always)]
pub fn normal_rows(rows: impl Iterator<Item = ([f64; 6], f64)>) -> ([[f64; 6]; 6], Vec6, usize) {
    // `1 · x = x` exactly, and the constant multiplications fold away once inlined.
    weighted_normal_rows(rows.map(|(r, b)| (r, b, 1.0)))
}

/// [`normal_rows`] with a weight per row: the upper triangle of `LᵀWL = Σ w r rᵀ` and `LᵀWb = Σ w b_r r`
/// over the triples `(r, b_r, w_r)` (same loop shape; `w r` is formed once per row).
#[inline(always)]
pub fn weighted_normal_rows(rows: impl Iterator<Item = ([f64; 6], f64, f64)>) -> ([[f64; 6]; 6], Vec6, usize) {
    let mut g = [[0.0f64; 6]; 6];
    let mut lb = [0.0f64; 6];
    let mut n = 0;
    for (r, bi, w) in rows {
        let wr: [f64; 6] = core::array::from_fn(|k| w * r[k]);
        for k in 0..2 {
            for j in 0..6 {
                g[k][j] += wr[k] * r[j];
            }
        }
        for k in 2..4 {
            for j in 2..6 {
                g[k][j] += wr[k] * r[j];
            }
        }
        for k in 4..6 {
            for j in 4..6 {
                g[k][j] += wr[k] * r[j];
            }
        }
        for k in 0..6 {
            lb[k] += bi * wr[k];
        }
        n += 1;
    }
    (g, Vec6::from(lb), n)
}

/// The inverse of a symmetric 3×3 (upper triangle read) by its adjugate; `None` unless
/// `det > (tr/3)·floor² ≥ 0` (a positive definite matrix whose eigenvalues are all `≥ floor` passes:
/// `det ≥ λ_max floor²` and `λ_max ≥ tr/3`).
#[inline(always)]
fn inv3_sym(m: &[[f64; 3]; 3], floor2: f64) -> Option<[[f64; 3]; 3]> {
    let (a, b, c, d, e, f) = (m[0][0], m[0][1], m[0][2], m[1][1], m[1][2], m[2][2]);
    let (ca, cb, cc) = (d * f - e * e, c * e - b * f, b * e - c * d);
    let det = a * ca + b * cb + c * cc;
    if !(det > (a + d + f) / 3.0 * floor2) {
        return None;
    }
    let k = 1.0 / det;
    let (cd, ce, cf) = ((a * f - c * c) * k, (b * c - a * e) * k, (a * d - b * b) * k);
    let (ca, cb, cc) = (ca * k, cb * k, cc * k);
    Some([[ca, cb, cc], [cb, cd, ce], [cc, ce, cf]])
}

/// The inverse of the normal matrix `A = LᵀL + μ²I` of the fast path, with its condition bound.
///
/// `A` is inverted by 3×3 blocks — `A = [P Q; Qᵀ S]` (translational and rotational parts), `P⁻¹` and the
/// inverse of the Schur complement `S − Qᵀ P⁻¹ Q` by their adjugates — which is a block `LDLᵀ` of a
/// symmetric positive definite matrix (stable without pivoting, error `~ ε cond(A)`), with only two
/// divisions and no square root on the critical path (a 6×6 Cholesky is bound by the latency of its six
/// square roots and divisions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalFactor {
    /// `A⁻¹` (symmetric, both triangles filled).
    inv: Mat6,
    /// `κ_F = √(tr(A) tr(A⁻¹))`, with `cond₂(L) ≤ κ_F ≤ 6 cond₂(L)` for `μ = 0`.
    kappa: f64,
}

impl NormalFactor {
    /// Inverts `LᵀL + damping²·I`, forming only the upper triangle of the symmetric Gram matrix. `None` when
    /// it is not numerically positive definite (a block determinant `≤ 0`, or a non-finite result): the
    /// caller then needs the SVD.
    pub fn new<const K: usize>(a: &Interaction<K>, damping: f64) -> Option<Self> {
        Self::from_gram(&gram(a), damping * damping)
    }

    /// Inverts `G + μ²I` from the upper triangle of a Gram matrix `G = LᵀL` ([`gram`]).
    pub fn from_gram(g: &[[f64; 6]; 6], mu2: f64) -> Option<Self> {
        let mut inv = Mat6::zeros();
        let kappa = invert_gram(g, mu2, f64::INFINITY, &mut inv)?;
        Some(Self { inv, kappa })
    }

    /// `κ_F = √(tr(A) tr(A⁻¹))` for `A = LᵀL`: `cond₂(L) ≤ κ_F ≤ 6 cond₂(L)` (from [`Solver`], the bound
    /// of the undamped `L` even when the inverse is damped).
    #[inline]
    pub fn condition_bound(&self) -> f64 {
        self.kappa
    }

    /// `(LᵀL + μ²I)⁻¹`.
    #[inline]
    pub fn normal_inverse(&self) -> &Mat6 {
        &self.inv
    }

    /// `x = (LᵀL + μ²I)⁻¹ g` for a right-hand side `g` already multiplied by `Lᵀ`.
    #[inline]
    pub fn solve_normal(&self, g: &Vec6) -> Vec6 {
        self.inv * g
    }

    /// `x = (LᵀL + μ²I)⁻¹ Lᵀ b`.
    #[inline]
    pub fn solve<const K: usize>(&self, a: &Interaction<K>, b: &SVector<f64, K>) -> Vec6 {
        self.solve_normal(&a.tr_mul(b))
    }

    /// `(LᵀL + μ²I)⁻¹ Lᵀ` (6 × K).
    pub fn inverse<const K: usize>(&self, a: &Interaction<K>) -> SMatrix<f64, 6, K> {
        self.inv * a.transpose()
    }
}

/// The block `LDLᵀ` of `A = G + μ²I = [P Q; Qᵀ S]` (translational and rotational 3×3 blocks): `P⁻¹`,
/// `T = P⁻¹Q`, the inverse of the Schur complement `Sc = S − Qᵀ T`, and `κ_F = √(tr(A) tr(A⁻¹))` with
/// `tr(A⁻¹) = tr(P⁻¹) + tr(Tᵀ T Sc⁻¹) + tr(Sc⁻¹)` (as `A⁻¹ = [P⁻¹ + T Sc⁻¹ Tᵀ, −T Sc⁻¹; ·, Sc⁻¹]`).
struct Blocks {
    pi: [[f64; 3]; 3],
    t: [[f64; 3]; 3],
    si: [[f64; 3]; 3],
    kappa: f64,
}

/// [`Blocks`] of `G + μ²I` from the upper triangle of `G`; `None` when a block determinant is below
/// `(tr/3)·m²` of its block, `m = tr(A) / (6 limit²)` ([`inv3_sym`]), or `κ_F` is not finite (the caller
/// then needs the SVD).
///
/// The floor only refuses what `κ_F ≤ limit` would refuse: if `cond₂ L ≤ limit`, every eigenvalue of `A`,
/// of `P` and of `Sc` (interlacing; `Sc⁻¹` is a block of `A⁻¹`) is at least `λ_max(A) / limit² ≥ m`. Without it a numerically singular block (two zero singular values in
/// one block make its adjugate and determinant both rounding noise) can pass `det > 0` with a garbage
/// inverse whose trace is small, and `κ_F` is then no bound at all. `limit = ∞` keeps `det > 0` alone.
#[inline(always)]
fn block_factor(g: &[[f64; 6]; 6], mu2: f64, limit: f64) -> Option<Blocks> {
    let mut p = [[0.0; 3]; 3];
    let mut q = [[0.0; 3]; 3];
    let mut sm = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            // p, sm: upper triangles; q: the full off-diagonal block.
            p[i][j] = g[i.min(j)][i.max(j)];
            sm[i][j] = g[3 + i.min(j)][3 + i.max(j)];
            q[i][j] = g[i][3 + j];
        }
        p[i][i] += mu2;
        sm[i][i] += mu2;
    }
    let trace = p[0][0] + p[1][1] + p[2][2] + sm[0][0] + sm[1][1] + sm[2][2];
    let m = trace / (6.0 * limit * limit);
    let floor2 = if m > 0.0 { m * m } else { 0.0 };
    let pi = inv3_sym(&p, floor2)?;
    // T = P⁻¹ Q.
    let mut t = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            t[i][j] = pi[i][0] * q[0][j] + pi[i][1] * q[1][j] + pi[i][2] * q[2][j];
        }
    }
    // Schur complement S − Qᵀ T (symmetric: the upper triangle is read).
    let mut sc = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in i..3 {
            sc[i][j] = sm[i][j] - (q[0][i] * t[0][j] + q[1][i] * t[1][j] + q[2][i] * t[2][j]);
        }
    }
    let si = inv3_sym(&sc, floor2)?;
    // tr(Tᵀ T Sc⁻¹) = Σ_ij (TᵀT)_ij (Sc⁻¹)_ij, both symmetric.
    let mut cross = 0.0;
    for i in 0..3 {
        for j in 0..3 {
            cross += (t[0][i] * t[0][j] + t[1][i] * t[1][j] + t[2][i] * t[2][j]) * si[i][j];
        }
    }
    let trace_inv = (pi[0][0] + pi[1][1] + pi[2][2]) + cross + (si[0][0] + si[1][1] + si[2][2]);
    let kappa = libm::sqrt(trace * trace_inv);
    // A NaN κ (a garbage inverse with a negative trace) fails this test too. Every entry of the factors
    // enters κ, A⁻¹ b and A⁻¹, so a non-finite factor makes them non-finite: the callers check those.
    if !(kappa.is_finite() && kappa >= 1.0) {
        return None;
    }
    Some(Blocks { pi, t, si, kappa })
}

/// Whether every value is finite (`x · 0` is 0 for finite `x`, NaN otherwise).
#[inline(always)]
fn all_finite(values: &[f64]) -> bool {
    values.iter().fold(0.0, |acc, x| acc + x * 0.0) == 0.0
}

impl Blocks {
    /// `A⁻¹ b` by the blocks: `y = Sc⁻¹ (b₂ − Tᵀ b₁)`, `x = (P⁻¹ b₁ − T y, y)`.
    #[inline(always)]
    fn solve(&self, b: &Vec6) -> Vec6 {
        let (pi, t, si) = (&self.pi, &self.t, &self.si);
        let r: [f64; 3] = core::array::from_fn(|j| b[3 + j] - (t[0][j] * b[0] + t[1][j] * b[1] + t[2][j] * b[2]));
        let y: [f64; 3] = core::array::from_fn(|i| si[i][0] * r[0] + si[i][1] * r[1] + si[i][2] * r[2]);
        let x: [f64; 3] = core::array::from_fn(|i| {
            (pi[i][0] * b[0] + pi[i][1] * b[1] + pi[i][2] * b[2]) - (t[i][0] * y[0] + t[i][1] * y[1] + t[i][2] * y[2])
        });
        Vec6::new(x[0], x[1], x[2], y[0], y[1], y[2])
    }

    /// `A⁻¹` (symmetric, both triangles).
    fn inverse(&self, inv: &mut Mat6) {
        let (pi, t, si) = (&self.pi, &self.t, &self.si);
        // U = T Sc⁻¹; A⁻¹ = [P⁻¹ + U Tᵀ, −U; −Uᵀ, Sc⁻¹].
        let mut u = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                u[i][j] = t[i][0] * si[0][j] + t[i][1] * si[1][j] + t[i][2] * si[2][j];
            }
        }
        for i in 0..3 {
            for j in i..3 {
                let v = pi[i][j] + u[i][0] * t[j][0] + u[i][1] * t[j][1] + u[i][2] * t[j][2];
                inv[(i, j)] = v;
                inv[(j, i)] = v;
                inv[(3 + i, 3 + j)] = si[i][j];
                inv[(3 + j, 3 + i)] = si[i][j];
            }
            for j in 0..3 {
                inv[(i, 3 + j)] = -u[i][j];
                inv[(3 + j, i)] = -u[i][j];
            }
        }
    }
}

/// Writes `(G + μ²I)⁻¹` into `inv` (see [`NormalFactor`]) and returns `κ_F = √(tr(A) tr(A⁻¹))`, or `None`
/// when a block determinant is `≤ 0` or the result is not finite.
#[inline(always)]
fn invert_gram(g: &[[f64; 6]; 6], mu2: f64, limit: f64, inv: &mut Mat6) -> Option<f64> {
    let blocks = block_factor(g, mu2, limit)?;
    blocks.inverse(inv);
    all_finite(inv.as_slice()).then_some(blocks.kappa)
}

/// How `L x = b` is solved: rank tolerance, optional damping and the fast-path limit.
///
/// The default is ViSP's pseudo-inverse (tolerance `1e-6`, no damping) with the normal-equation fast path
/// below `κ_F ≤ 1e3`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solver {
    tolerance: f64,
    damping: f64,
    fast_limit: f64,
}

impl Default for Solver {
    fn default() -> Self {
        Self::new()
    }
}

impl Solver {
    /// ViSP's pseudo-inverse (`σ ≤ 1e-6 σ_max` dropped) with the fast path at [`DEFAULT_FAST_CONDITION_LIMIT`].
    pub const fn new() -> Self {
        Self { tolerance: VISP_RANK_TOLERANCE, damping: 0.0, fast_limit: DEFAULT_FAST_CONDITION_LIMIT }
    }

    /// Sets the relative rank tolerance (`0 ≤ tol < 1`, finite).
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self> {
        check_tolerance("rank tolerance", tolerance)?;
        self.tolerance = tolerance;
        Ok(self)
    }

    /// Damped least squares with damping `μ > 0`: `x = (LᵀL + μ²I)⁻¹ Lᵀ b` (`μ = 0`: plain pseudo-inverse).
    pub fn with_damping(mut self, damping: f64) -> Result<Self> {
        if !(damping.is_finite() && damping >= 0.0) {
            return Err(Error::OutOfRange { input: "damping", why: "must be finite and ≥ 0", value: damping });
        }
        self.damping = damping;
        Ok(self)
    }

    /// Sets the fast-path limit on `κ_F` (`0` disables the fast path; values above `0.5/tolerance` are
    /// clamped there so that the fast path never runs on a matrix the SVD would call rank-deficient).
    pub fn with_fast_limit(mut self, limit: f64) -> Result<Self> {
        if !(limit >= 0.0) || limit.is_nan() {
            return Err(Error::OutOfRange { input: "fast-path condition limit", why: "must be ≥ 0", value: limit });
        }
        self.fast_limit = limit;
        Ok(self)
    }

    /// Always use the SVD.
    pub const fn svd_only(mut self) -> Self {
        self.fast_limit = 0.0;
        self
    }

    /// The rank tolerance.
    #[inline]
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }
    /// The damping `μ` (0: none).
    #[inline]
    pub fn damping(&self) -> f64 {
        self.damping
    }
    /// The fast-path limit on `κ_F` as set (0: the fast path is off).
    #[inline]
    pub fn fast_limit(&self) -> f64 {
        self.fast_limit
    }

    fn effective_fast_limit(&self) -> f64 {
        let cap = if self.tolerance > 0.0 { 0.5 / self.tolerance } else { f64::INFINITY };
        self.fast_limit.min(cap)
    }

    /// The fast-path factor, when it applies (`rows ≥ 6`, inversion succeeded, `κ_F ≤ limit`).
    pub fn fast_factor<const K: usize>(&self, a: &Interaction<K>, rows: usize) -> Option<NormalFactor> {
        let mut inv = Mat6::zeros();
        let kappa = self.fast_inverse(a, rows, &mut inv)?;
        Some(NormalFactor { inv, kappa })
    }

    /// Writes `(LᵀL + μ²I)⁻¹` into `inv` and returns the condition bound `κ_F` of `L`, when the fast path
    /// applies. The undamped inverse certifies full rank and bounds `cond(L)`; with damping the damped
    /// (better conditioned) inverse is then computed from the same Gram matrix.
    #[inline]
    fn fast_inverse<const K: usize>(&self, a: &Interaction<K>, rows: usize, inv: &mut Mat6) -> Option<f64> {
        if !self.fast_applies::<K>(rows) {
            return None;
        }
        self.fast_inverse_of_gram(&gram(a), inv)
    }

    #[inline(always)]
    fn fast_applies<const K: usize>(&self, rows: usize) -> bool {
        rows >= 6 && K >= 6 && self.effective_fast_limit() > 0.0
    }

    /// `(G + μ²I)⁻¹ b` and `κ_F` when the fast path applies to `G` ([`Solver::fast_inverse_of_gram`]'s
    /// decisions, by the same block factors), without forming the inverse.
    #[inline(always)]
    fn fast_solve_of_gram(&self, g: &[[f64; 6]; 6], b: &Vec6) -> Option<(Vec6, f64)> {
        let limit = self.effective_fast_limit();
        let blocks = block_factor(g, 0.0, limit)?;
        if blocks.kappa > limit {
            return None;
        }
        let x = if self.damping > 0.0 {
            block_factor(g, self.damping * self.damping, f64::INFINITY)?.solve(b)
        } else {
            blocks.solve(b)
        };
        all_finite(x.as_slice()).then_some((x, blocks.kappa))
    }

    /// [`Solver::fast_inverse`] from the Gram matrix.
    #[inline(always)]
    fn fast_inverse_of_gram(&self, g: &[[f64; 6]; 6], inv: &mut Mat6) -> Option<f64> {
        let limit = self.effective_fast_limit();
        let kappa = invert_gram(g, 0.0, limit, inv)?;
        if kappa > limit {
            return None;
        }
        if self.damping > 0.0 {
            invert_gram(g, self.damping * self.damping, f64::INFINITY, inv)?;
        }
        Some(kappa)
    }

    #[inline]
    fn fast_info(kappa: f64) -> SolveInfo {
        SolveInfo {
            method: Method::NormalEquations,
            rank: 6,
            condition: kappa,
            condition_is_bound: true,
            singular_values: None,
        }
    }

    fn svd_info<const K: usize>(&self, s: &Svd<K>, rows: usize) -> SolveInfo {
        SolveInfo {
            method: Method::Svd,
            rank: s.rank(self.tolerance),
            condition: s.condition(rows),
            condition_is_bound: false,
            singular_values: Some(s.singular_values()),
        }
    }

    /// `x = L⁺ b` (or the damped solution), with what the solve found. `rows` is the number of rows in use
    /// (the others must be zero). Never NaN for finite inputs: dropped singular values bound `‖x‖` by
    /// `‖b‖ / (tolerance σ_max)`.
    #[inline]
    pub fn solve<const K: usize>(&self, a: &Interaction<K>, rows: usize, b: &SVector<f64, K>) -> (Vec6, SolveInfo) {
        let (x, info, _) = self.solve_projected(a, rows, b);
        (x, info)
    }

    /// [`Solver::solve`], also returning `(Lᵀb)·x`: for the pseudo-inverse that is `‖L L⁺ b‖²`, the squared
    /// norm of the projection of `b` on the range of `L` (6 products, where forming `L x` takes `6K`).
    #[inline]
    pub fn solve_projected<const K: usize>(
        &self,
        a: &Interaction<K>,
        rows: usize,
        b: &SVector<f64, K>,
    ) -> (Vec6, SolveInfo, f64) {
        self.solve_rows::<K, _>(|| matrix_rows(a, rows, Some(b)))
    }

    /// [`Solver::solve_projected`] for `L` and `b` given as the pairs `(row r of L, b_r)` of its used rows
    /// (at most `K`; a stack's rows read in place, or the mean of two): `LᵀL` and `Lᵀb` are accumulated row
    /// by row ([`normal_rows`]); the SVD fallback sees the same rows in a `K × 6` matrix.
    #[inline]
    pub fn solve_rows<const K: usize, I: Iterator<Item = ([f64; 6], f64)>>(
        &self,
        rows: impl Fn() -> I,
    ) -> (Vec6, SolveInfo, f64) {
        let (g, lb, n) = normal_rows(rows());
        if self.fast_applies::<K>(n)
            && let Some((x, kappa)) = self.fast_solve_of_gram(&g, &lb)
        {
            return (x, Self::fast_info(kappa), lb.dot(&x));
        }
        let mut a = Interaction::<K>::zeros();
        let mut b = SVector::<f64, K>::zeros();
        for (i, (r, bi)) in rows().take(K).enumerate() {
            a.row_mut(i).copy_from_slice(&r);
            b[i] = bi;
        }
        let (x, info) = self.solve_svd(&a, n, &b);
        (x, info, lb.dot(&x))
    }

    /// [`Solver::solve`] through the SVD.
    #[inline(never)]
    pub fn solve_svd<const K: usize>(&self, a: &Interaction<K>, rows: usize, b: &SVector<f64, K>) -> (Vec6, SolveInfo) {
        let s = svd(a);
        let x = if self.damping > 0.0 { s.solve_damped(b, self.damping) } else { s.solve(b, self.tolerance) };
        (x, self.svd_info(&s, rows))
    }

    /// The (damped) pseudo-inverse `L⁺` (6 × K) with what the solve found.
    pub fn pseudo_inverse<const K: usize>(&self, a: &Interaction<K>, rows: usize) -> (SMatrix<f64, 6, K>, SolveInfo) {
        let mut inv = Mat6::zeros();
        if let Some(kappa) = self.fast_inverse(a, rows, &mut inv) {
            return (inv * a.transpose(), Self::fast_info(kappa));
        }
        let s = svd(a);
        let p = if self.damping > 0.0 { s.damped_inverse(self.damping) } else { s.pseudo_inverse(self.tolerance) };
        (p, self.svd_info(&s, rows))
    }
}
