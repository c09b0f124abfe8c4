//! A fixed-capacity stack of features of different kinds: one `s`, `s*`, `e = s − s*` and `L_s` (and the
//! desired `L_{s*}`), with a per-feature selection of components. Nothing is allocated.
//!
//! [`Stack::clear`] only forgets the rows (nothing is zeroed): the law reads the used rows only, and the
//! `*_full` accessors return copies with zeros past them.

use crate::error::{Error, Result, check_finite};
use crate::features::{Feature, MAX_FEATURE_DIM, Select};
use crate::math::{Interaction, wrap_angle};
use nalgebra::{Const, Dyn, MatrixView, SVector, U1, U6, VectorView};

/// Up to `K` rows of stacked features. Only the first [`Stack::len`] rows are in use; the `*_full`
/// accessors return fixed-size copies with zeros past them (zero rows add nothing to `LᵀL` or `Lᵀe`).
///
/// ```
/// # use vs_core::{stack::Stack, features::{Select, point::Point}};
/// let mut stack = Stack::<8>::new();
/// let (p, pd) = (Point::new(0.1, 0.2, 1.0)?, Point::new(0.0, 0.0, 0.5)?);
/// stack.push(&p, &pd, Select::ALL)?;
/// stack.push(&p, &pd, Select::components(&[1]))?;
/// assert_eq!(stack.len(), 3);
/// assert_eq!(stack.error()[2], 0.2);
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Stack<const K: usize> {
    len: usize,
    // Rows past `len` hold what earlier pushes left (or zeros): never read.
    s: SVector<f64, K>,
    s_star: SVector<f64, K>,
    e: SVector<f64, K>,
    l: Interaction<K>,
    l_star: Interaction<K>,
}

impl<const K: usize> Default for Stack<K> {
    fn default() -> Self {
        Self::new()
    }
}

/// A view of the used rows of a stacked vector.
pub type StackVector<'a, const K: usize> = VectorView<'a, f64, Dyn, U1, Const<K>>;
/// A view of the used rows of a stacked interaction matrix.
pub type StackMatrix<'a, const K: usize> = MatrixView<'a, f64, Dyn, U6, U1, Const<K>>;

/// A copy of `v` with zeros past the first `n` rows.
#[inline]
fn padded<const K: usize, const C: usize>(v: &nalgebra::SMatrix<f64, K, C>, n: usize) -> nalgebra::SMatrix<f64, K, C> {
    nalgebra::SMatrix::from_fn(|i, j| if i < n { v[(i, j)] } else { 0.0 })
}

impl<const K: usize> Stack<K> {
    /// An empty stack.
    pub fn new() -> Self {
        Self {
            len: 0,
            s: SVector::zeros(),
            s_star: SVector::zeros(),
            e: SVector::zeros(),
            l: Interaction::zeros(),
            l_star: Interaction::zeros(),
        }
    }

    /// Empties the stack (the rows are forgotten, not zeroed).
    #[inline]
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// Appends the selected components of `current` with their desired values from `desired` (same kind
    /// and size). Returns the number of rows added. On error the stack is unchanged.
    ///
    /// Generic (and inlined) so that a concrete feature's `write` is specialised in place; `&dyn Feature`
    /// arguments work as well. With [`Select::ALL`] both features write straight into the stack's rows.
    #[inline]
    pub fn push<C: Feature + ?Sized, D: Feature + ?Sized>(
        &mut self,
        current: &C,
        desired: &D,
        select: Select,
    ) -> Result<usize> {
        let (dim, dim_star) = (current.dim(), desired.dim());
        if current.name() != desired.name() || dim != dim_star {
            return Err(Error::InconsistentStack {
                index: self.len,
                current: current.name(),
                current_dim: dim,
                desired: desired.name(),
                desired_dim: dim_star,
            });
        }
        if dim > MAX_FEATURE_DIM {
            return Err(Error::CapacityExceeded { input: current.name(), needed: dim, capacity: MAX_FEATURE_DIM });
        }
        let rows = if select == Select::ALL { dim } else { select.check(current.name(), dim)? };
        let end = self.len + rows;
        if end > K {
            return Err(Error::CapacityExceeded { input: "stack", needed: end, capacity: K });
        }
        // A scratch sized for the feature (zeroing the largest one, 1.8 KB, for a 2-row feature would cost
        // more than the rows it keeps); inlined, a feature that writes every entry (a point) writes its
        // values straight into the columns of the stack.
        match dim {
            0..=2 => self.push_rows::<2, C, D>(current, desired, select, dim)?,
            3..=4 => self.push_rows::<4, C, D>(current, desired, select, dim)?,
            5..=8 => self.push_rows::<8, C, D>(current, desired, select, dim)?,
            _ => self.push_rows::<MAX_FEATURE_DIM, C, D>(current, desired, select, dim)?,
        }
        self.len = end;
        Ok(rows)
    }

    /// The copy of [`Stack::push`] with a scratch of `N ≥ dim` rows.
    #[inline(always)]
    fn push_rows<const N: usize, C: Feature + ?Sized, D: Feature + ?Sized>(
        &mut self,
        current: &C,
        desired: &D,
        select: Select,
        dim: usize,
    ) -> Result<()> {
        let mut s = [0.0; N];
        let mut l = [[0.0; 6]; N];
        let mut s_star = [0.0; N];
        let mut l_star = [[0.0; 6]; N];
        current.write(&mut s[..dim], &mut l[..dim]);
        desired.write(&mut s_star[..dim], &mut l_star[..dim]);
        if !current.writes_finite() {
            check_finite("feature s", &s[..dim])?;
        }
        if !desired.writes_finite() {
            check_finite("feature s*", &s_star[..dim])?;
        }
        if !current.writes_finite() {
            check_finite("feature L", l[..dim].as_flattened())?;
        }
        if !desired.writes_finite() {
            check_finite("feature L*", l_star[..dim].as_flattened())?;
        }
        for (r, i) in (self.len..).zip((0..dim).filter(|&i| select == Select::ALL || select.contains(i))) {
            self.s[r] = s[i];
            self.s_star[r] = s_star[i];
            let diff = s[i] - s_star[i];
            self.e[r] = if current.is_angle(i) { wrap_angle(diff) } else { diff };
            for j in 0..6 {
                self.l[(r, j)] = l[i][j];
                self.l_star[(r, j)] = l_star[i][j];
            }
        }
        Ok(())
    }

    /// Makes this stack a copy of `other`'s rows (of any capacity `A`): `s`, `s*`, `e` (angles already
    /// wrapped), `L_s`, `L_{s*}`, bit for bit. Errors when `other` holds more than `K` rows (this stack is
    /// then unchanged).
    pub fn copy_from<const A: usize>(&mut self, other: &Stack<A>) -> Result<()> {
        let n = other.len;
        if n > K {
            return Err(Error::CapacityExceeded { input: "stack", needed: n, capacity: K });
        }
        for r in 0..n {
            self.s[r] = other.s[r];
            self.s_star[r] = other.s_star[r];
            self.e[r] = other.e[r];
            for j in 0..6 {
                self.l[(r, j)] = other.l[(r, j)];
                self.l_star[(r, j)] = other.l_star[(r, j)];
            }
        }
        self.len = n;
        Ok(())
    }

    /// Number of rows in use.
    #[inline]
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no row is in use.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// `s` (used rows).
    pub fn s(&self) -> StackVector<'_, K> {
        self.s.rows(0, self.len)
    }
    /// `s*` (used rows).
    pub fn s_star(&self) -> StackVector<'_, K> {
        self.s_star.rows(0, self.len)
    }
    /// `e = s − s*`, angles wrapped (used rows).
    pub fn error(&self) -> StackVector<'_, K> {
        self.e.rows(0, self.len)
    }
    /// `L_s` at the current features (used rows).
    pub fn interaction(&self) -> StackMatrix<'_, K> {
        self.l.rows(0, self.len)
    }
    /// `L_{s*}` at the desired features (used rows).
    pub fn interaction_desired(&self) -> StackMatrix<'_, K> {
        self.l_star.rows(0, self.len)
    }
    /// `e = s − s*` of the used rows, as a slice (the law's input).
    #[inline]
    pub fn error_slice(&self) -> &[f64] {
        &self.e.as_slice()[..self.len]
    }
    /// The used rows of `L_s` with their entry of `e`, read in place.
    #[inline(always)]
    pub(crate) fn rows_with_error(&self) -> impl Iterator<Item = ([f64; 6], f64)> + '_ {
        (0..self.len.min(K)).map(|r| (core::array::from_fn(|j| self.l[(r, j)]), self.e[r]))
    }
    /// The used rows of `½ (L_s + L_{s*})` [6.86] with their entry of `e`.
    #[inline(always)]
    pub(crate) fn mean_rows_with_error(&self) -> impl Iterator<Item = ([f64; 6], f64)> + '_ {
        (0..self.len.min(K))
            .map(|r| (core::array::from_fn(|j| 0.5 * (self.l[(r, j)] + self.l_star[(r, j)])), self.e[r]))
    }
    /// The whole `K`-row `s`, zeros past `len` (a copy).
    #[inline]
    pub fn s_full(&self) -> SVector<f64, K> {
        padded(&self.s, self.len)
    }
    /// The whole `K`-row `s*`, zeros past `len` (a copy).
    #[inline]
    pub fn s_star_full(&self) -> SVector<f64, K> {
        padded(&self.s_star, self.len)
    }
    /// The whole `K`-row error vector, zeros past `len` (a copy).
    #[inline]
    pub fn error_full(&self) -> SVector<f64, K> {
        padded(&self.e, self.len)
    }
    /// The whole `K × 6` current interaction matrix, zeros past `len` (a copy).
    #[inline]
    pub fn interaction_full(&self) -> Interaction<K> {
        padded(&self.l, self.len)
    }
    /// The whole `K × 6` desired interaction matrix, zeros past `len` (a copy).
    #[inline]
    pub fn interaction_desired_full(&self) -> Interaction<K> {
        padded(&self.l_star, self.len)
    }
}
