//! The moments of a planar object: raw `m_ij` [6.36] and centred `μ_ij` [6.38] for `i + j ≤ 6`, computed
//! exactly from a polygon (Green's theorem) or from a set of points; area, centroid [6.34], orientation
//! [6.39] (with ViSP's `±π` disambiguation) and the normalized area and centroid of [TAH 03].

use super::MAX_ORDER;
use crate::error::{Error, Result, check_depth, check_finite};
use crate::math::{Vec2, wrap_angle};
use core::f64::consts::PI;

/// `t[i][j]` = a moment of order `i + j ≤ MAX_ORDER` (entries with `i + j > MAX_ORDER` stay 0).
pub(crate) type Table = [[f64; MAX_ORDER + 1]; MAX_ORDER + 1];

pub(super) const ZERO: Table = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];

/// `k!` for `k ≤ MAX_ORDER + 2` (exact in `f64`).
const FACT: [f64; MAX_ORDER + 3] = {
    let mut f = [1.0; MAX_ORDER + 3];
    let mut k = 1;
    while k < MAX_ORDER + 3 {
        f[k] = f[k - 1] * k as f64;
        k += 1;
    }
    f
};

/// The binomial coefficient `C(n, k)`, `k ≤ n ≤ MAX_ORDER` (exact).
#[inline]
pub(crate) fn binom(n: usize, k: usize) -> f64 {
    FACT[n] / (FACT[k] * FACT[n - k])
}

/// `x^k` for `k = 0..=MAX_ORDER`.
#[inline]
fn powers(x: f64) -> [f64; MAX_ORDER + 1] {
    let mut p = [1.0; MAX_ORDER + 1];
    for k in 1..=MAX_ORDER {
        p[k] = p[k - 1] * x;
    }
    p
}

/// `x^n` by repeated multiplication (`core` has no `powi`).
#[inline]
fn powi(x: f64, n: usize) -> f64 {
    (0..n).fold(1.0, |acc, _| acc * x)
}

/// How the moments were obtained; the interaction matrices differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MomentKind {
    /// A dense planar region bounded by a polygon (ViSP's `DENSE_POLYGON`): `m_ij = ∬ x^i y^j dx dy`.
    Dense,
    /// A set of points (ViSP's `DISCRETE`): `m_ij = Σ x^i y^j`.
    Discrete,
}

impl MomentKind {
    /// The accepted names, in the order of [`MomentKind::name`].
    pub const NAMES: &'static str = "\"polygon\" (a region), \"points\" (a point set)";

    /// The name: `"polygon"` ([`MomentKind::Dense`]) or `"points"` ([`MomentKind::Discrete`]).
    pub fn name(&self) -> &'static str {
        match self {
            MomentKind::Dense => "polygon",
            MomentKind::Discrete => "points",
        }
    }
}

impl core::str::FromStr for MomentKind {
    type Err = Error;
    /// Parses [`MomentKind::name`].
    fn from_str(name: &str) -> Result<Self> {
        match name {
            "polygon" => Ok(MomentKind::Dense),
            "points" => Ok(MomentKind::Discrete),
            _ => Err(Error::UnknownName { input: "moments kind", accepted: Self::NAMES }),
        }
    }
}

/// The raw moments `m_ij` [6.36] and centred moments `μ_ij` [6.38] of a planar object in normalized
/// image coordinates, for `i + j ≤` [`MAX_ORDER`] (ViSP's `vpMomentObject`, `vpMomentCentered`).
///
/// Fixed-size storage; built once per image, then read by the features.
///
/// ```
/// # use vs_core::features::moments::Moments;
/// // A unit square from (0, 0), vertices in either order.
/// let sq = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]];
/// let mo = Moments::from_polygon_xy(&sq)?;
/// assert_eq!(mo.area(), 1.0);
/// assert!((mo.mu(2, 0).unwrap() - 1.0 / 12.0).abs() < 1e-15);
/// assert!(mo.m(7, 0).is_none()); // beyond MAX_ORDER
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moments {
    kind: MomentKind,
    order: usize,
    m: Table,
    mu: Table,
    xg: f64,
    yg: f64,
}

impl Moments {
    /// The moments of the region bounded by a polygon (vertices in normalized coordinates, the contour
    /// closed automatically), by Green's theorem: the sum over the edges `(P_k, P_k+1)` of the exact
    /// moments of the triangles `(0, P_k, P_k+1)`.
    ///
    /// Either vertex order gives the same moments with a positive area (ViSP's are signed: `m00 < 0`
    /// for the other order). The polygon must be simple for the moments to be those of a region: a vertex
    /// given twice, or two edges that cross, touch or fold back on each other, are refused (checked in
    /// `O(n²)` without allocating; ViSP does not check). Collinear consecutive vertices are allowed.
    ///
    /// Errors: fewer than 3 vertices ([`Error::TooFewVertices`]), a non-finite coordinate
    /// ([`Error::NonFinite`]), a repeated vertex ([`Error::RepeatedVertex`]), intersecting edges
    /// ([`Error::SelfIntersecting`]), zero area ([`Error::Degenerate`]).
    pub fn from_polygon(vertices: &[Vec2]) -> Result<Self> {
        Self::polygon(vertices.len(), MAX_ORDER, |k| vertices.get(k).map_or((0.0, 0.0), |v| (v.x, v.y)))
    }

    /// [`Moments::from_polygon`] with vertices given as `[x, y]` arrays.
    pub fn from_polygon_xy(vertices: &[[f64; 2]]) -> Result<Self> {
        Self::polygon(vertices.len(), MAX_ORDER, |k| vertices.get(k).map_or((0.0, 0.0), |v| (v[0], v[1])))
    }

    /// [`Moments::from_polygon_xy`] computing only the moments of order `i + j ≤ order` (`1..=6`): the cost
    /// grows as `(order + 1)⁴`, so order 3 — enough for the area, centroid and orientation features — is
    /// about 6× cheaper than order 6.
    pub fn from_polygon_xy_to_order(vertices: &[[f64; 2]], order: usize) -> Result<Self> {
        Self::polygon(vertices.len(), check_order_arg(order)?, |k| vertices.get(k).map_or((0.0, 0.0), |v| (v[0], v[1])))
    }

    /// The moments of a set of points, `m_ij = Σ x^i y^j` ([`MomentKind::Discrete`]).
    ///
    /// Errors: no point, or points that all coincide ([`Error::Degenerate`]: the area `μ20 + μ02` is 0),
    /// a non-finite coordinate ([`Error::NonFinite`]).
    pub fn from_points(points: &[Vec2]) -> Result<Self> {
        Self::discrete(points.len(), |k| points.get(k).map_or((0.0, 0.0), |v| (v.x, v.y)))
    }

    /// [`Moments::from_points`] with points given as `[x, y]` arrays.
    pub fn from_points_xy(points: &[[f64; 2]]) -> Result<Self> {
        Self::discrete(points.len(), |k| points.get(k).map_or((0.0, 0.0), |v| (v[0], v[1])))
    }

    /// The moments of `vertices` as `kind` says: a polygon's region or a point set.
    pub fn from_xy(kind: MomentKind, vertices: &[[f64; 2]]) -> Result<Self> {
        match kind {
            MomentKind::Dense => Self::from_polygon_xy(vertices),
            MomentKind::Discrete => Self::from_points_xy(vertices),
        }
    }

    /// The highest order `i + j` of the stored moments ([`MAX_ORDER`] unless built with `..._to_order`).
    #[inline]
    pub fn order(&self) -> usize {
        self.order
    }

    fn polygon(n: usize, order: usize, vertex: impl Fn(usize) -> (f64, f64)) -> Result<Self> {
        if n < 3 {
            return Err(Error::TooFewVertices { count: n });
        }
        for k in 0..n {
            let (x, y) = vertex(k);
            check_finite("polygon vertex", &[x, y])?;
        }
        check_simple("polygon", n, &vertex)?;
        // Signed doubled area about the first vertex (well conditioned), and the rounding scale.
        let (x0, y0) = vertex(0);
        let (mut twice_area, mut scale) = (0.0, 0.0);
        for k in 0..n {
            let (xa, ya) = vertex(k);
            let (xb, yb) = vertex((k + 1) % n);
            let c = (xa - x0) * (yb - y0) - (xb - x0) * (ya - y0);
            twice_area += c;
            scale += c.abs();
        }
        check_finite("polygon area", &[twice_area, scale])?;
        let degenerate = Error::Degenerate { input: "polygon", why: "its area is zero" };
        let has_area = twice_area.abs() > 8.0 * n as f64 * f64::EPSILON * scale;
        if !has_area {
            return Err(degenerate);
        }
        // Walk a negatively oriented polygon backwards: a reversed input then visits exactly the same
        // edges in the same order, so both orders give bit-identical moments.
        let reverse = twice_area < 0.0;
        let seq = |k: usize| vertex(if reverse { n - 1 - k } else { k });
        let m = green(n, &seq, 0.0, 0.0, order);
        let positive = m[0][0] > 0.0;
        if !positive {
            return Err(degenerate);
        }
        let (xg, yg) = (m[1][0] / m[0][0], m[0][1] / m[0][0]);
        let mut mu = green(n, &seq, xg, yg, order);
        (mu[1][0], mu[0][1]) = (0.0, 0.0);
        Self::checked(MomentKind::Dense, order, m, mu, xg, yg, "polygon moments")
    }

    fn discrete(n: usize, point: impl Fn(usize) -> (f64, f64)) -> Result<Self> {
        if n == 0 {
            return Err(Error::Degenerate { input: "point set", why: "it is empty" });
        }
        let mut m = ZERO;
        for k in 0..n {
            let (x, y) = point(k);
            check_finite("point set point", &[x, y])?;
            accumulate_point(&mut m, x, y);
        }
        let (xg, yg) = (m[1][0] / m[0][0], m[0][1] / m[0][0]);
        let mut mu = ZERO;
        for k in 0..n {
            let (x, y) = point(k);
            accumulate_point(&mut mu, x - xg, y - yg);
        }
        (mu[1][0], mu[0][1]) = (0.0, 0.0);
        // All points equal (to rounding): no spread, no area.
        let spread = mu[2][0] + mu[0][2];
        let tiny = 16.0 * f64::EPSILON;
        let spread_out = spread > tiny * tiny * (m[2][0] + m[0][2]);
        if !spread_out {
            return Err(Error::Degenerate { input: "point set", why: "all points coincide (μ20 + μ02 = 0)" });
        }
        Self::checked(MomentKind::Discrete, MAX_ORDER, m, mu, xg, yg, "point set moments")
    }

    pub(super) fn checked(
        kind: MomentKind,
        order: usize,
        m: Table,
        mu: Table,
        xg: f64,
        yg: f64,
        input: &'static str,
    ) -> Result<Self> {
        check_finite(input, m.as_flattened())?;
        check_finite(input, mu.as_flattened())?;
        check_finite(input, &[xg, yg])?;
        Ok(Self { kind, order, m, mu, xg, yg })
    }

    /// Dense region or point set.
    #[inline]
    pub fn kind(&self) -> MomentKind {
        self.kind
    }

    /// Whether the moments are those of a point set ([`MomentKind::Discrete`]).
    #[inline]
    pub fn is_discrete(&self) -> bool {
        self.kind == MomentKind::Discrete
    }

    /// The raw moment `m_ij` [6.36], `None` when `i + j >` [`MAX_ORDER`].
    #[inline]
    pub fn m(&self, i: usize, j: usize) -> Option<f64> {
        get(&self.m, i, j, self.order)
    }

    /// The centred moment `μ_ij = Σ/∬ (x − xg)^i (y − yg)^j` [6.38] (`μ10 = μ01 = 0` exactly),
    /// `None` when `i + j >` [`MAX_ORDER`].
    #[inline]
    pub fn mu(&self, i: usize, j: usize) -> Option<f64> {
        get(&self.mu, i, j, self.order)
    }

    /// [`Moments::m`], or [`Error::OutOfRange`] when `i + j` exceeds the stored order.
    pub fn moment(&self, i: usize, j: usize) -> Result<f64> {
        self.m(i, j).ok_or(self.order_error(i, j))
    }

    /// [`Moments::mu`], or [`Error::OutOfRange`] when `i + j` exceeds the stored order.
    pub fn centered_moment(&self, i: usize, j: usize) -> Result<f64> {
        self.mu(i, j).ok_or(self.order_error(i, j))
    }

    fn order_error(&self, i: usize, j: usize) -> Error {
        Error::OutOfRange {
            input: "moment order i + j",
            why: "must be ≤ 6, the highest order stored (less if the moments were built to a lower order)",
            value: i.saturating_add(j) as f64,
        }
    }

    pub(crate) fn raw_table(&self) -> &Table {
        &self.m
    }

    pub(crate) fn centred_table(&self) -> &Table {
        &self.mu
    }

    /// The third-order centred moments `(μ30, μ21, μ12, μ03)`, as an [`AlphaReference`] wants them.
    #[inline]
    pub fn mu3(&self) -> [f64; 4] {
        [self.mu[3][0], self.mu[2][1], self.mu[1][2], self.mu[0][3]]
    }

    /// The area `a` as ViSP defines it: `m00` for a dense object, `μ20 + μ02` for a point set
    /// (always > 0).
    #[inline]
    pub fn area(&self) -> f64 {
        match self.kind {
            MomentKind::Dense => self.m[0][0],
            MomentKind::Discrete => self.mu[2][0] + self.mu[0][2],
        }
    }

    /// The centroid `(xg, yg) = (m10/m00, m01/m00)` [6.34].
    #[inline]
    pub fn centroid(&self) -> Vec2 {
        Vec2::new(self.xg, self.yg)
    }

    /// The orientation of the principal axis, `α = ½ atan2(2μ11, μ20 − μ02) ∈ (−π/2, π/2]` [6.39]
    /// (ViSP's `vpMomentAlpha` without reference; 0 for an isotropic object).
    #[inline]
    pub fn alpha(&self) -> f64 {
        // `+ 0.0` turns −0 into +0: atan2(−0, x < 0) = −π would give α = −π/2.
        0.5 * libm::atan2(2.0 * self.mu[1][1] + 0.0, (self.mu[2][0] - self.mu[0][2]) + 0.0)
    }

    /// The orientation in `(−π, π]`, the `±π` ambiguity of [`Moments::alpha`] resolved against a
    /// reference object exactly as ViSP's `vpMomentAlpha(mu3_ref, alpha_ref)`: when the reference is not
    /// symmetric, the object's third-order centred moments are rotated by `α − α_ref`; if one of them
    /// (above the threshold) has the opposite sign of the reference's, `α` moves by `π` (towards 0).
    pub fn alpha_with_reference(&self, reference: &AlphaReference) -> f64 {
        let alpha = self.alpha();
        if reference.is_symmetric() {
            return alpha;
        }
        let (r11, r12) = (libm::cos(alpha - reference.alpha), libm::sin(alpha - reference.alpha));
        let (r21, r22) = (-r12, r11);
        let mut rot_mu = [0.0; 4];
        // (i, j) = (3, 0), (2, 1), (1, 2), (0, 3) in ViSP's loop order.
        for (idx, r) in rot_mu.iter_mut().enumerate() {
            let (i, j) = (3 - idx, idx);
            for k in 0..=i {
                for l in 0..=j {
                    *r += binom(i, k)
                        * binom(j, l)
                        * powi(r11, k)
                        * powi(r21, l)
                        * powi(r12, i - k)
                        * powi(r22, j - l)
                        * self.mu[k + l][i + j - k - l];
                }
            }
        }
        let t = reference.threshold;
        let mut sign_change = false;
        let mut sum = 0.0;
        for (r, m) in rot_mu.iter().zip(reference.mu3.iter()) {
            if r.abs() > t && m.abs() > t && r * m < 0.0 {
                sign_change = true;
            }
            sum += (r * m).abs();
        }
        if sum < f64::EPSILON {
            sign_change = false;
        }
        if !sign_change {
            alpha
        } else if alpha < 0.0 {
            alpha + PI
        } else {
            wrap_angle(alpha - PI)
        }
    }

    /// The normalized area `an = Z*·√(a*/a)` [TAH 03].
    #[inline]
    pub fn area_normalized(&self, norm: &Normalization) -> f64 {
        norm.z_star * libm::sqrt(norm.a_star / self.area())
    }

    /// The normalized centroid `(xn, yn) = an·(xg, yg)` [TAH 03].
    #[inline]
    pub fn centroid_normalized(&self, norm: &Normalization) -> Vec2 {
        self.centroid() * self.area_normalized(norm)
    }
}

/// `t[i][j]` if `i + j ≤ order`.
#[inline]
fn get(t: &Table, i: usize, j: usize, order: usize) -> Option<f64> {
    if i.checked_add(j)? > order { None } else { t.get(i)?.get(j).copied() }
}

/// An order `1..=MAX_ORDER`.
pub(super) fn check_order_arg(order: usize) -> Result<usize> {
    if (1..=MAX_ORDER).contains(&order) {
        Ok(order)
    } else {
        Err(Error::OutOfRange { input: "moment order", why: "must be in 1..=6", value: order as f64 })
    }
}

/// `t[i][j] += x^i y^j` for `i + j ≤ MAX_ORDER`.
#[inline]
fn accumulate_point(t: &mut Table, x: f64, y: f64) {
    accumulate_weighted(t, x, y, 1.0, MAX_ORDER);
}

/// `t[i][j] += w x^i y^j` for `i + j ≤ order` (`w = 1` adds `x^i y^j` exactly).
#[inline]
pub(super) fn accumulate_weighted(t: &mut Table, x: f64, y: f64, w: f64, order: usize) {
    let (px, py) = (powers(x), powers(y));
    for i in 0..=order.min(MAX_ORDER) {
        for j in 0..=order.min(MAX_ORDER) - i {
            t[i][j] += w * px[i] * py[j];
        }
    }
}

/// Checks that the polygon `vertex(0), …, vertex(n − 1)` is simple: no vertex repeats, no two non-adjacent
/// edges meet (cross, or touch at a point), and no two adjacent edges overlap beyond their shared vertex.
/// Edge `k` joins vertex `k` to vertex `(k + 1) mod n`. `O(n²)` orientation tests, nothing allocated.
fn check_simple(input: &'static str, n: usize, vertex: &impl Fn(usize) -> (f64, f64)) -> Result<()> {
    for i in 0..n {
        for j in i + 1..n {
            if vertex(i) == vertex(j) {
                return Err(Error::RepeatedVertex { input, vertices: [i, j] });
            }
        }
    }
    for i in 0..n {
        let (a, b) = (vertex(i), vertex((i + 1) % n));
        for j in i + 1..n {
            let (c, d) = (vertex(j), vertex((j + 1) % n));
            let meet = if j == i + 1 {
                folds_back(a, b, d)
            } else if i == 0 && j == n - 1 {
                folds_back(c, a, b)
            } else {
                segments_meet(a, b, c, d)
            };
            if meet {
                return Err(Error::SelfIntersecting { input, edges: [i, j] });
            }
        }
    }
    Ok(())
}

/// `(q − p) × (r − p)`: > 0 when `p, q, r` turn counter-clockwise, 0 when collinear.
#[inline]
fn orient(p: (f64, f64), q: (f64, f64), r: (f64, f64)) -> f64 {
    (q.0 - p.0) * (r.1 - p.1) - (q.1 - p.1) * (r.0 - p.0)
}

/// Whether `r`, collinear with `p` and `q`, lies on the segment `[p, q]`.
#[inline]
fn within(p: (f64, f64), q: (f64, f64), r: (f64, f64)) -> bool {
    p.0.min(q.0) <= r.0 && r.0 <= p.0.max(q.0) && p.1.min(q.1) <= r.1 && r.1 <= p.1.max(q.1)
}

/// Whether the segments `[a, b]` and `[c, d]` have a point in common.
fn segments_meet(a: (f64, f64), b: (f64, f64), c: (f64, f64), d: (f64, f64)) -> bool {
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    let opposite = |u: f64, v: f64| (u > 0.0 && v < 0.0) || (u < 0.0 && v > 0.0);
    (opposite(d1, d2) && opposite(d3, d4))
        || (d1 == 0.0 && within(c, d, a))
        || (d2 == 0.0 && within(c, d, b))
        || (d3 == 0.0 && within(a, b, c))
        || (d4 == 0.0 && within(a, b, d))
}

/// Whether the adjacent edges `[p, q]` and `[q, r]` overlap: collinear with `r` going back towards `p`.
#[inline]
fn folds_back(p: (f64, f64), q: (f64, f64), r: (f64, f64)) -> bool {
    orient(p, q, r) == 0.0 && (q.0 - p.0) * (r.0 - q.0) + (q.1 - p.1) * (r.1 - q.1) < 0.0
}

/// Moments of the polygon `seq(0), …, seq(n − 1)` about `(ox, oy)` by Green's theorem: each edge
/// `(P0, P1)` adds the triangle `(0, P0, P1)`, `∬ x^p y^q = D Σ_ab C(p,a) C(q,b) x0^a x1^(p−a) y0^b
/// y1^(q−b) (a+b)! (p+q−a−b)! / (p+q+2)!` with `D = x0 y1 − x1 y0` (signed).
fn green(n: usize, seq: &impl Fn(usize) -> (f64, f64), ox: f64, oy: f64, order: usize) -> Table {
    let mut t = ZERO;
    for k in 0..n {
        let (x0, y0) = seq(k);
        let (x1, y1) = seq((k + 1) % n);
        let (x0, y0, x1, y1) = (x0 - ox, y0 - oy, x1 - ox, y1 - oy);
        let d = x0 * y1 - x1 * y0;
        let (px0, px1, py0, py1) = (powers(x0), powers(x1), powers(y0), powers(y1));
        for p in 0..=order {
            for q in 0..=order - p {
                let mut s = 0.0;
                for a in 0..=p {
                    let xa = binom(p, a) * px0[a] * px1[p - a];
                    for b in 0..=q {
                        s += xa * binom(q, b) * py0[b] * py1[q - b] * FACT[a + b] * FACT[p + q - a - b];
                    }
                }
                t[p][q] += d * s;
            }
        }
    }
    for (p, row) in t.iter_mut().enumerate() {
        for (q, v) in row.iter_mut().enumerate().take((order + 1).saturating_sub(p)) {
            *v /= FACT[p + q + 2];
        }
    }
    t
}

/// Default threshold on the reference's `|μ3|` below which it counts as symmetric (ViSP's 1e-6,
/// absolute: a 0.2 m square at 1 m has `|μ3| ~ 1e-7` in normalized coordinates).
pub const ALPHA_SYMMETRY_THRESHOLD: f64 = 1e-6;

/// The reference of the orientation feature (ViSP's `vpMomentAlpha(mu3_ref, alpha_ref)`): its
/// orientation `α_ref` and third-order centred moments `(μ30, μ21, μ12, μ03)`. A reference whose `|μ3|`
/// are all ≤ the threshold is symmetric and leaves `α` in `(−π/2, π/2]`.
///
/// ```
/// # use vs_core::features::moments::{AlphaReference, Moments};
/// let tri = [[0.0, 0.0], [0.3, 0.0], [0.0, 0.1]];
/// let reference = AlphaReference::from_moments(&Moments::from_polygon_xy(&tri)?);
/// assert!(!reference.is_symmetric());
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AlphaReference {
    alpha: f64,
    mu3: [f64; 4],
    threshold: f64,
}

impl AlphaReference {
    /// A reference from its `(μ30, μ21, μ12, μ03)` and `α_ref` (finite), threshold
    /// [`ALPHA_SYMMETRY_THRESHOLD`].
    pub fn new(mu3: [f64; 4], alpha: f64) -> Result<Self> {
        check_finite("reference μ3", &mu3)?;
        check_finite("reference α", &[alpha])?;
        Ok(Self { alpha, mu3, threshold: ALPHA_SYMMETRY_THRESHOLD })
    }

    /// The reference object's own `μ3` and `α` ([`Moments::alpha`]), as ViSP's reference alpha.
    pub fn from_moments(reference: &Moments) -> Self {
        Self { alpha: reference.alpha(), mu3: reference.mu3(), threshold: ALPHA_SYMMETRY_THRESHOLD }
    }

    /// Replaces the symmetry threshold (finite, ≥ 0; ViSP's `threshold` argument).
    pub fn with_threshold(mut self, threshold: f64) -> Result<Self> {
        if !(threshold.is_finite() && threshold >= 0.0) {
            return Err(Error::OutOfRange {
                input: "α symmetry threshold",
                why: "must be finite and ≥ 0",
                value: threshold,
            });
        }
        self.threshold = threshold;
        Ok(self)
    }

    /// Whether every `|μ3|` of the reference is ≤ the threshold.
    #[inline]
    pub fn is_symmetric(&self) -> bool {
        self.mu3.iter().all(|m| m.abs() <= self.threshold)
    }

    /// `α_ref`.
    #[inline]
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// `(μ30, μ21, μ12, μ03)` of the reference.
    #[inline]
    pub fn mu3(&self) -> [f64; 4] {
        self.mu3
    }
}

/// The desired depth `Z*` and desired area `a*` that normalize the area and centroid [TAH 03]:
/// `an = Z*·√(a*/a)`, so that `an = Z*` at the desired pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normalization {
    z_star: f64,
    a_star: f64,
}

impl Normalization {
    /// From `Z*` and `a*`, both finite and > 0.
    pub fn new(z_star: f64, a_star: f64) -> Result<Self> {
        check_depth("Z* (Z_star)", z_star)?;
        if !(a_star.is_finite() && a_star > 0.0) {
            return Err(Error::OutOfRange { input: "a*", why: "must be finite and > 0", value: a_star });
        }
        Ok(Self { z_star, a_star })
    }

    /// `a*` taken from the desired object's moments ([`Moments::area`]).
    pub fn from_desired(desired: &Moments, z_star: f64) -> Result<Self> {
        Self::new(z_star, desired.area())
    }

    /// `Z*`.
    #[inline]
    pub fn z_star(&self) -> f64 {
        self.z_star
    }

    /// `a*`.
    #[inline]
    pub fn a_star(&self) -> f64 {
        self.a_star
    }
}
