//! A fixed-capacity stack of features of different kinds: one `s`, `s*`, `e = s − s*` and `L_s` (and the
//! desired `L_{s*}`), with a per-feature selection of components. Nothing is allocated.

use crate::error::{Error, Result, check_finite};
use crate::features::{Feature, MAX_FEATURE_DIM, Select};
use crate::math::{Interaction, wrap_angle};
use nalgebra::{Const, Dyn, MatrixView, SVector, U1, U6, VectorView};

/// Up to `K` rows of stacked features. Rows past [`Stack::len`] are kept at zero, so the full fixed-size
/// matrices can be used directly (zero rows add nothing to `LᵀL` or `Lᵀe`).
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

    /// Empties the stack (zeroes the rows that were used).
    #[inline]
    pub fn clear(&mut self) {
        let n = self.len.min(K);
        if 2 * n >= K {
            // Mostly full: zero the whole fixed-size storage (inline vector stores, no memset calls).
            self.s.as_mut_slice().fill(0.0);
            self.s_star.as_mut_slice().fill(0.0);
            self.e.as_mut_slice().fill(0.0);
            self.l.as_mut_slice().fill(0.0);
            self.l_star.as_mut_slice().fill(0.0);
        } else if K > 0 {
            // Column by column (contiguous in the column-major storage).
            self.s.as_mut_slice()[..n].fill(0.0);
            self.s_star.as_mut_slice()[..n].fill(0.0);
            self.e.as_mut_slice()[..n].fill(0.0);
            for m in [&mut self.l, &mut self.l_star] {
                for col in m.as_mut_slice().chunks_exact_mut(K) {
                    col[..n].fill(0.0);
                }
            }
        }
        self.len = 0;
    }

    /// Appends the selected components of `current` with their desired values from `desired` (same kind
    /// and size). Returns the number of rows added. On error the stack is unchanged.
    ///
    /// Generic (and inlined) so that a concrete feature's `write` is specialised in place; `&dyn Feature`
    /// arguments work as well.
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
        if self.len + rows > K {
            return Err(Error::CapacityExceeded { input: "stack", needed: self.len + rows, capacity: K });
        }
        // A scratch sized for the feature: zeroing the largest one (1.8 KB) for every 2-row point would
        // dominate the cost of a 4-point IBVS iteration.
        match dim {
            0..=2 => self.push_rows::<2, C, D>(current, desired, select, dim)?,
            3..=4 => self.push_rows::<4, C, D>(current, desired, select, dim)?,
            5..=8 => self.push_rows::<8, C, D>(current, desired, select, dim)?,
            _ => self.push_rows::<MAX_FEATURE_DIM, C, D>(current, desired, select, dim)?,
        }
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
        check_finite("feature s", &s[..dim])?;
        check_finite("feature s*", &s_star[..dim])?;
        check_finite("feature L", l[..dim].as_flattened())?;
        check_finite("feature L*", l_star[..dim].as_flattened())?;
        let mut r = self.len;
        for i in (0..dim).filter(|&i| select.contains(i)) {
            self.s[r] = s[i];
            self.s_star[r] = s_star[i];
            let diff = s[i] - s_star[i];
            self.e[r] = if current.is_angle(i) { wrap_angle(diff) } else { diff };
            for j in 0..6 {
                self.l[(r, j)] = l[i][j];
                self.l_star[(r, j)] = l_star[i][j];
            }
            r += 1;
        }
        self.len = r;
        Ok(())
    }

    /// Makes this stack a copy of `other`'s rows (of any capacity `A`): `s`, `s*`, `e` (angles already
    /// wrapped), `L_s`, `L_{s*}`, bit for bit, the rows past them zero. Errors when `other` holds more than
    /// `K` rows (this stack is then unchanged).
    pub fn copy_from<const A: usize>(&mut self, other: &Stack<A>) -> Result<()> {
        let n = other.len;
        if n > K {
            return Err(Error::CapacityExceeded { input: "stack", needed: n, capacity: K });
        }
        self.clear();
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
    /// The whole `K`-row `s` (rows past `len` are zero).
    #[inline]
    pub fn s_full(&self) -> &SVector<f64, K> {
        &self.s
    }
    /// The whole `K`-row `s*` (rows past `len` are zero).
    #[inline]
    pub fn s_star_full(&self) -> &SVector<f64, K> {
        &self.s_star
    }
    /// The whole `K`-row error vector (rows past `len` are zero).
    #[inline]
    pub fn error_full(&self) -> &SVector<f64, K> {
        &self.e
    }
    /// The whole `K × 6` current interaction matrix (rows past `len` are zero).
    #[inline]
    pub fn interaction_full(&self) -> &Interaction<K> {
        &self.l
    }
    /// The whole `K × 6` desired interaction matrix (rows past `len` are zero).
    #[inline]
    pub fn interaction_desired_full(&self) -> &Interaction<K> {
        &self.l_star
    }
}
