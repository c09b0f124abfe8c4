//! Virtual links: the camera motions a visual task leaves free, `Ker L_s`, whose dimension is the class of
//! the link between the camera and the scene, and the link's name from the chapter's table, classified
//! from the kernel's translational and rotational parts [6.87]–[6.89].
//!
//! A twist `(v, ω)` is in `Ker L_s` when it leaves `s` unchanged (`ṡ = L_s v = 0`). With `t` the dimension
//! of the pure translations in the kernel (`ω = 0`) and `r` that of its rotational part (the `ω` of its
//! twists), `class = t + r` and
//!
//! | class | `(t, r)` | link |
//! |---|---|---|
//! | 0 | (0, 0) | rigid |
//! | 1 | (1, 0) | prismatic |
//! | 1 | (0, 1) | rotoid (helical when the twist has a pitch; not in the chapter's table) |
//! | 2 | (1, 1) | sliding pivot |
//! | 3 | (2, 1) | planar rest |
//! | 3 | (0, 3) | pivot ball |
//! | 4 | (2, 2) | rectilinear |
//! | 4 | (1, 3) | annular linear |
//! | 5 | (2, 3) | punctual |
//! | 6 | (3, 3) | free (no constraint) |
//!
//! Other combinations (two translations alone, three translations...) are [`LinkKind::Other`]. The
//! classification uses the counts only; the geometry (axes, centre) is given by
//! [`VirtualLink::screw_axis`] and [`VirtualLink::rotation_centre`].
//!
//! ```
//! use vs_core::{features::ellipse::Ellipse, math::{Interaction, Vec3}, virtual_link::{LinkKind, VirtualLink}};
//! // A sphere centred in the image at a given size: the camera may turn about the sphere's centre [6.88].
//! let e = Ellipse::from_sphere(&Vec3::new(0.0, 0.0, 1.0), 0.1)?;
//! let link = VirtualLink::of(&e.interaction())?;
//! assert_eq!((link.class(), link.kind()), (3, LinkKind::PivotBall));
//! assert!((link.rotation_centre().unwrap() - Vec3::new(0.0, 0.0, 1.0)).norm() < 1e-9);
//! # Ok::<(), vs_core::Error>(())
//! ```

use crate::error::{Error, Result, check_finite, check_tolerance};
use crate::math::{Interaction, Mat3, Mat6, Vec3, Vec6, skew};
use crate::solve::{VISP_RANK_TOLERANCE, svd, svd_of};
use crate::stack::Stack;
use nalgebra::{Dyn, MatrixView, SMatrix, SVector, U1, U6};

/// Tolerance of the geometric tests on orthonormal bases (sines and cosines of angles between subspaces).
pub const GEOMETRY_TOLERANCE: f64 = 1e-6;

/// The name of a virtual link (the chapter's table, plus the helical link, the free case and the rest).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LinkKind {
    /// Class 0: every motion changes `s`.
    Rigid,
    /// Class 1: one translation.
    Prismatic,
    /// Class 1: one rotation about a fixed axis (zero pitch).
    Rotoid,
    /// Class 1: one screw motion with a non-zero pitch (not in the chapter's table).
    Helical,
    /// Class 2: a translation and a rotation.
    SlidingPivot,
    /// Class 3: two translations and a rotation.
    PlanarRest,
    /// Class 3: three rotations (about one point).
    PivotBall,
    /// Class 4: two translations and two rotations.
    Rectilinear,
    /// Class 4: one translation and three rotations.
    AnnularLinear,
    /// Class 5: two translations and three rotations.
    Punctual,
    /// Class 6: no constraint (`L_s = 0`).
    Free,
    /// A combination of `t` translations and `r` rotations that has no name in the table.
    Other {
        /// Dimension of the pure translations in the kernel.
        translations: usize,
        /// Dimension of the rotational part of the kernel.
        rotations: usize,
    },
}

impl LinkKind {
    /// The link of `translations` pure translations and `rotations` rotations (the table above).
    pub fn from_counts(translations: usize, rotations: usize) -> Self {
        match (translations, rotations) {
            (0, 0) => LinkKind::Rigid,
            (1, 0) => LinkKind::Prismatic,
            (0, 1) => LinkKind::Rotoid,
            (1, 1) => LinkKind::SlidingPivot,
            (2, 1) => LinkKind::PlanarRest,
            (0, 3) => LinkKind::PivotBall,
            (2, 2) => LinkKind::Rectilinear,
            (1, 3) => LinkKind::AnnularLinear,
            (2, 3) => LinkKind::Punctual,
            (3, 3) => LinkKind::Free,
            (translations, rotations) => LinkKind::Other { translations, rotations },
        }
    }

    /// The link's name as in the chapter's table (`"pivot ball"`...).
    pub fn name(&self) -> &'static str {
        match self {
            LinkKind::Rigid => "rigid",
            LinkKind::Prismatic => "prismatic",
            LinkKind::Rotoid => "rotoid",
            LinkKind::Helical => "helical",
            LinkKind::SlidingPivot => "sliding pivot",
            LinkKind::PlanarRest => "planar rest",
            LinkKind::PivotBall => "pivot ball",
            LinkKind::Rectilinear => "rectilinear",
            LinkKind::AnnularLinear => "annular linear",
            LinkKind::Punctual => "punctual",
            LinkKind::Free => "free",
            LinkKind::Other { .. } => "unnamed link",
        }
    }
}

/// The axis of a rotational generator of the kernel: the twist `(v, ω)` with unit `ω` is the screw
/// `v = p × ω + h ω` about the line through `point` along `direction`, with pitch `h`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScrewAxis {
    /// The point of the axis closest to the camera origin, `p = ω × v` (camera frame, metres).
    pub point: Vec3,
    /// The unit direction `ω` of the axis.
    pub direction: Vec3,
    /// The pitch `h = ω·v` (metres per radian; 0 for a pure rotation).
    pub pitch: f64,
}

/// The kernel of an interaction matrix and the virtual link it defines. See the [module documentation](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VirtualLink {
    class: usize,
    translations: usize,
    rotations: usize,
    kind: LinkKind,
    /// Orthonormal basis of `Ker L_s` in the first `class` columns (the others zero).
    kernel: Mat6,
    /// Orthonormal basis of the pure translations in the first `translations` columns.
    translation_dirs: Mat3,
    /// For each of the first `rotations` columns: the kernel twist with unit `ω` (orthonormal across
    /// columns) and `v` orthogonal to the pure translations.
    generators: SMatrix<f64, 6, 3>,
    /// Singular values of `L_s`.
    singular_values: [f64; 6],
}

impl VirtualLink {
    /// The virtual link of `L_s` with ViSP's rank tolerance (`σ ≤ 1e-6 σ_max` counts as zero). Rows of
    /// zeros (unused rows of a stack) add nothing.
    pub fn of<const K: usize>(l: &Interaction<K>) -> Result<Self> {
        Self::with_tolerance(l, VISP_RANK_TOLERANCE)
    }

    /// The virtual link of the current interaction matrix of a stack.
    pub fn from_stack<const K: usize>(stack: &Stack<K>) -> Result<Self> {
        if stack.is_empty() {
            return Err(Error::EmptyStack);
        }
        Self::of(&stack.interaction_full())
    }

    /// The virtual link of `L_s`, singular values `σ ≤ tolerance · σ_max` counting as zero
    /// (`0 ≤ tolerance < 1`).
    pub fn with_tolerance<const K: usize>(l: &Interaction<K>, tolerance: f64) -> Result<Self> {
        check_finite("interaction matrix L_s", l.as_slice())?;
        check_tolerance("virtual link rank tolerance", tolerance)?;
        let s = svd(l);
        let rank = s.rank(tolerance);
        let class = 6 - rank;
        // Ker L_s: the right singular vectors of the dropped singular values.
        let mut kernel = Mat6::zeros();
        for j in 0..class {
            kernel.set_column(j, &s.v().column(rank + j));
        }
        let projector: Mat6 = kernel * kernel.transpose();

        // Pure translations: (u, 0) ∈ Ker ⇔ (I − N Nᵀ)(u, 0) = 0.
        let mut m = SMatrix::<f64, 6, 3>::zeros();
        for j in 0..3 {
            let mut col = -projector.column(j);
            col[j] += 1.0;
            m.set_column(j, &col);
        }
        let st = svd_of(&m);
        let sig_t = st.singular_values();
        let translations = sig_t.iter().filter(|&&x| x <= GEOMETRY_TOLERANCE).count().min(class);
        let mut translation_dirs = Mat3::zeros();
        for j in 0..translations {
            translation_dirs.set_column(j, &st.v().column(3 - translations + j));
        }
        let rotations = (class - translations).min(3);

        // Rotational part: Ω = ω-rows of the kernel basis; its right singular vectors are the rotation
        // directions, and a_j = u_j / σ_j gives the kernel twist N a_j whose ω is v_j.
        let omega_t: SMatrix<f64, 6, 3> = kernel.fixed_rows::<3>(3).transpose();
        let sr = svd_of(&omega_t);
        let sig_r = sr.singular_values();
        let t_proj: Mat3 = translation_dirs * translation_dirs.transpose();
        let mut generators = SMatrix::<f64, 6, 3>::zeros();
        for (j, &sigma) in sig_r.iter().enumerate().take(rotations) {
            if !(sigma > 0.0) {
                continue;
            }
            let a: SVector<f64, 6> = sr.u(j) / sigma;
            let twist: Vec6 = kernel * a;
            let w: Vec3 = sr.v().column(j).into_owned();
            let v: Vec3 = twist.fixed_rows::<3>(0) - t_proj * twist.fixed_rows::<3>(0);
            generators.fixed_view_mut::<3, 1>(0, j).copy_from(&v);
            generators.fixed_view_mut::<3, 1>(3, j).copy_from(&w);
        }

        let mut kind = LinkKind::from_counts(translations, rotations);
        if kind == LinkKind::Rotoid {
            let axis = screw_of(&generators.column(0).into_owned());
            let v: Vec3 = generators.fixed_view::<3, 1>(0, 0).into_owned();
            if axis.pitch.abs() > GEOMETRY_TOLERANCE * v.norm() {
                kind = LinkKind::Helical;
            }
        }
        Ok(Self {
            class,
            translations,
            rotations,
            kind,
            kernel,
            translation_dirs,
            generators,
            singular_values: s.singular_values(),
        })
    }

    /// The class of the link: `dim Ker L_s = 6 − rank L_s`.
    #[inline]
    pub fn class(&self) -> usize {
        self.class
    }

    /// The rank of `L_s` (`6 − class`).
    #[inline]
    pub fn rank(&self) -> usize {
        6 - self.class
    }

    /// The link's kind.
    #[inline]
    pub fn kind(&self) -> LinkKind {
        self.kind
    }

    /// The link's name (`"pivot ball"`...).
    #[inline]
    pub fn name(&self) -> &'static str {
        self.kind.name()
    }

    /// Dimension of the pure translations of the kernel.
    #[inline]
    pub fn translations(&self) -> usize {
        self.translations
    }

    /// Dimension of the rotational part of the kernel.
    #[inline]
    pub fn rotations(&self) -> usize {
        self.rotations
    }

    /// The singular values of `L_s`, decreasing.
    #[inline]
    pub fn singular_values(&self) -> [f64; 6] {
        self.singular_values
    }

    /// An orthonormal basis of `Ker L_s` (6 × class).
    pub fn kernel(&self) -> MatrixView<'_, f64, U6, Dyn, U1, U6> {
        self.kernel.columns(0, self.class)
    }

    /// The orthogonal projector `N Nᵀ` on `Ker L_s` (`= I − L_s⁺ L_s`).
    pub fn kernel_projector(&self) -> Mat6 {
        self.kernel * self.kernel.transpose()
    }

    /// An orthonormal basis (columns) of the translations `u` with `(u, 0) ∈ Ker L_s`.
    pub fn translation_directions(&self) -> MatrixView<'_, f64, nalgebra::U3, Dyn, U1, nalgebra::U3> {
        self.translation_dirs.columns(0, self.translations)
    }

    /// The `i`-th rotational generator: the kernel twist `(v, ω)` with unit `ω` (orthonormal to the other
    /// generators' `ω`) and `v` orthogonal to the pure translations; `None` for `i ≥ rotations`.
    pub fn rotation_generator(&self, i: usize) -> Option<Vec6> {
        (i < self.rotations).then(|| self.generators.column(i).into_owned())
    }

    /// The screw axis of the `i`-th rotational generator (`None` for `i ≥ rotations`).
    pub fn screw_axis(&self, i: usize) -> Option<ScrewAxis> {
        self.rotation_generator(i).map(|g| screw_of(&g))
    }

    /// For a kernel with three rotations (pivot ball, annular linear, punctual, free): the point `p` such
    /// that the rotations about `p` are free (modulo the free translations), the one closest to the camera
    /// origin. `None` with fewer than three rotations, or when the rotations are not about one point.
    pub fn rotation_centre(&self) -> Option<Vec3> {
        if self.rotations < 3 {
            return None;
        }
        // v_j = (I − T Tᵀ)(p × ω_j) = −(I − T Tᵀ)[ω_j]× p, for the three generators.
        let q: Mat3 = Mat3::identity() - self.translation_dirs * self.translation_dirs.transpose();
        let mut a = SMatrix::<f64, 9, 3>::zeros();
        let mut b = SVector::<f64, 9>::zeros();
        for j in 0..3 {
            let w: Vec3 = self.generators.fixed_view::<3, 1>(3, j).into_owned();
            let v: Vec3 = self.generators.fixed_view::<3, 1>(0, j).into_owned();
            a.fixed_view_mut::<3, 3>(3 * j, 0).copy_from(&(-(q * skew(&w))));
            b.fixed_rows_mut::<3>(3 * j).copy_from(&v);
        }
        let p: Vec3 = svd_of(&a).solve(&b, VISP_RANK_TOLERANCE);
        let residual = (a * p - b).norm();
        (residual <= GEOMETRY_TOLERANCE * b.norm().max(1.0)).then_some(p)
    }

    /// Whether the twist is (to `tolerance`, relative to its norm) a free motion: `‖(I − N Nᵀ) v‖ ≤ tol ‖v‖`.
    pub fn contains(&self, twist: &Vec6, tolerance: f64) -> bool {
        let inside = self.kernel * (self.kernel.transpose() * twist);
        (twist - inside).norm() <= tolerance * twist.norm()
    }
}

/// The screw of a twist with unit `ω`: `p = ω × v`, `h = ω·v`.
fn screw_of(g: &Vec6) -> ScrewAxis {
    let v: Vec3 = g.fixed_rows::<3>(0).into_owned();
    let w: Vec3 = g.fixed_rows::<3>(3).into_owned();
    ScrewAxis { point: w.cross(&v), direction: w, pitch: w.dot(&v) }
}
