//! Features projected on a linear basis: `c = Uᵀ (s − s̄)` and `L_c = Uᵀ L_s` — the chapter's eigenspace
//! features (6.2.4.4, [NAY 96, DEG 97]) when `U` holds principal components of images around the desired
//! pose, and the DCT coefficients of [`super::dct`] when `U` is the orthonormal DCT basis (`s̄ = 0`).
//!
//! The basis is borrowed: `k` vectors of `n` entries, one after the other (`basis[j·n..(j+1)·n]` is `u_j`),
//! learnt or built at set-up (vs-sim's PCA, [`super::dct::dct_basis`]). Per step, [`Subspace::coefficients`]
//! and [`Subspace::interaction`] write into the caller's buffers and allocate nothing. As `U` is constant,
//! `ċ = Uᵀ ṡ = Uᵀ L_s v`: the interaction matrix of the coefficients is exact, not learnt.
//!
//! ```
//! use vs_core::features::eigenspace::Subspace;
//! let basis = [1.0, 0.0, 0.0, 0.0, 0.6, 0.8]; // two unit vectors of R³
//! let mean = [1.0, 1.0, 1.0];
//! let u = Subspace::new(&basis, Some(&mean), 3)?;
//! let mut c = [0.0; 2];
//! u.coefficients(&[2.0, 1.0, 3.0], &mut c)?;
//! assert_eq!(c, [1.0, 1.6]);
//! # Ok::<(), vs_core::Error>(())
//! ```

use crate::error::{Error, Result, check_finite};

/// A borrowed basis `U` (`k` vectors of length `n`) and an optional mean `s̄` (see the
/// [module documentation](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Subspace<'a> {
    basis: &'a [f64],
    mean: Option<&'a [f64]>,
    n: usize,
    k: usize,
}

impl<'a> Subspace<'a> {
    /// The basis `basis` (`k · n` entries, `k ≥ 1`: vector `j` is `basis[j·n..(j+1)·n]`) with mean `mean`
    /// (`n` entries; `None`: zero). Checks the sizes and that every entry is finite (a set-up pass).
    pub fn new(basis: &'a [f64], mean: Option<&'a [f64]>, n: usize) -> Result<Self> {
        if n == 0 || basis.is_empty() || !basis.len().is_multiple_of(n) {
            return Err(Error::SizeMismatch {
                input: "subspace basis (k vectors of n entries)",
                expected: n.max(1) * (basis.len() / n.max(1)).max(1),
                got: basis.len(),
            });
        }
        check_finite("subspace basis", basis)?;
        if let Some(m) = mean {
            if m.len() != n {
                return Err(Error::SizeMismatch { input: "subspace mean", expected: n, got: m.len() });
            }
            check_finite("subspace mean", m)?;
        }
        Ok(Self { basis, mean, n, k: basis.len() / n })
    }

    /// Number of basis vectors `k` (of coefficients).
    #[inline]
    pub fn dim(&self) -> usize {
        self.k
    }

    /// Length `n` of the projected features.
    #[inline]
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the basis is empty (never: [`Subspace::new`] refuses it).
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.k == 0
    }

    /// Basis vector `j` (`n` entries), `None` past the last.
    #[inline]
    pub fn vector(&self, j: usize) -> Option<&'a [f64]> {
        self.basis.get(j * self.n..(j + 1) * self.n)
    }

    /// The mean, if any.
    #[inline]
    pub fn mean(&self) -> Option<&'a [f64]> {
        self.mean
    }

    fn check(&self, input: &'static str, expected: usize, got: usize) -> Result<()> {
        if expected == got { Ok(()) } else { Err(Error::SizeMismatch { input, expected, got }) }
    }

    /// `c = Uᵀ (s − s̄)` into `c` (`k` entries) from `s` (`n`).
    pub fn coefficients(&self, s: &[f64], c: &mut [f64]) -> Result<()> {
        self.check("subspace s", self.n, s.len())?;
        self.check("subspace coefficients c (output)", self.k, c.len())?;
        for (cj, u) in c.iter_mut().zip(self.basis.chunks_exact(self.n)) {
            *cj = match self.mean {
                Some(m) => u.iter().zip(s).zip(m).map(|((u, s), m)| u * (s - m)).sum(),
                None => u.iter().zip(s).map(|(u, s)| u * s).sum(),
            };
        }
        check_finite("subspace s", c)
    }

    /// `L_c = Uᵀ L_s` into `l_c` (`k` rows) from `l_s` (`n` rows).
    pub fn interaction(&self, l_s: &[[f64; 6]], l_c: &mut [[f64; 6]]) -> Result<()> {
        self.check("subspace L_s rows", self.n, l_s.len())?;
        self.check("subspace L_c rows (output)", self.k, l_c.len())?;
        for (lc, u) in l_c.iter_mut().zip(self.basis.chunks_exact(self.n)) {
            let mut acc = [0.0f64; 6];
            for (ui, li) in u.iter().zip(l_s) {
                for q in 0..6 {
                    acc[q] += ui * li[q];
                }
            }
            *lc = acc;
        }
        check_finite("subspace L_s", l_c.as_flattened())
    }
}
