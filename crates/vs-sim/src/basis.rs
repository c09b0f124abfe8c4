//! Owned bases of compressed luminance, built at set-up (they allocate): the principal components of
//! sample images around the desired pose, learnt by an SVD (the chapter's eigenspace features, 6.2.4.4
//! [NAY 96, DEG 97]), and the orthonormal `k × k` DCT block. Per step they are read through vs-core's
//! [`Subspace`] (`c = Uᵀ (s − s̄)`, `L_c = Uᵀ L_s`, nothing allocated).
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::error::Result;
use nalgebra::DMatrix;
use vs_core::Error as CoreError;
use vs_core::features::dct::dct_basis;
use vs_core::features::eigenspace::Subspace;

/// Largest number of entries (`k · n`) a basis may hold (1 GiB of `f64`).
pub const MAX_BASIS_ENTRIES: usize = 1 << 27;

/// `k` basis vectors of length `n` and an optional mean (see the [module documentation](self)).
#[derive(Debug, Clone, PartialEq)]
pub struct Basis {
    n: usize,
    vectors: Vec<f64>,
    mean: Option<Vec<f64>>,
    singular_values: Vec<f64>,
}

fn too_big(input: &'static str, needed: usize) -> crate::error::Error {
    CoreError::CapacityExceeded { input, needed, capacity: MAX_BASIS_ENTRIES }.into()
}

impl Basis {
    /// The `k` principal components of `m` samples of length `n` (`samples`: `m · n` entries, sample `i`
    /// at `samples[i·n..(i+1)·n]`, e.g. the luminance of images around the desired pose): the mean `s̄`,
    /// and the right singular vectors of the centred samples with the `k` largest singular values (signs
    /// as the SVD gives them). Needs `m ≥ 2`, `1 ≤ k ≤ m − 1` and `k` non-zero singular values (samples that
    /// span `k` directions).
    pub fn pca(samples: &[f64], n: usize, k: usize) -> Result<Self> {
        if n == 0 || samples.is_empty() || !samples.len().is_multiple_of(n) {
            return Err(CoreError::SizeMismatch {
                input: "PCA samples (m samples of n entries)",
                expected: n.saturating_mul(samples.len().checked_div(n).unwrap_or(0).max(1)),
                got: samples.len(),
            }
            .into());
        }
        vs_core::error::check_finite("PCA samples", samples)?;
        let m = samples.len().checked_div(n).unwrap_or(0);
        if m < 2 || k == 0 || k >= m || k > n {
            return Err(CoreError::OutOfRange {
                input: "PCA components k",
                why: "must be ≥ 1 and < the number of samples (the centred samples span at most m − 1 directions) and ≤ n",
                value: k as f64,
            }
            .into());
        }
        let entries = k
            .checked_mul(n)
            .filter(|&e| e <= MAX_BASIS_ENTRIES)
            .ok_or_else(|| too_big("PCA basis (k · n)", k.saturating_mul(n)))?;
        let mut mean = vec![0.0; n];
        for sample in samples.chunks_exact(n) {
            for (a, s) in mean.iter_mut().zip(sample) {
                *a += s;
            }
        }
        let inv_m = 1.0 / m as f64;
        mean.iter_mut().for_each(|a| *a *= inv_m);
        let centred = DMatrix::from_fn(m, n, |i, j| {
            samples.get(i.saturating_mul(n).saturating_add(j)).copied().unwrap_or(0.0)
                - mean.get(j).copied().unwrap_or(0.0)
        });
        let svd = centred.svd(false, true);
        let v_t = svd.v_t.ok_or(CoreError::Degenerate { input: "PCA samples", why: "the SVD did not converge" })?;
        // Indices by decreasing singular value.
        let mut order: Vec<(f64, usize)> = svd.singular_values.iter().copied().zip(0..).collect();
        order.sort_by(|a, b| b.0.total_cmp(&a.0));
        let sigma: Vec<f64> = order.iter().map(|p| p.0).collect();
        let largest = sigma.first().copied().unwrap_or(0.0);
        match sigma.get(k.saturating_sub(1)) {
            Some(&s) if s > 1e-12 * largest && s > 0.0 => {}
            _ => {
                return Err(CoreError::Degenerate {
                    input: "PCA samples",
                    why: "they span fewer than k directions around their mean (a zero singular value among the k kept)",
                }
                .into());
            }
        }
        let mut vectors = Vec::with_capacity(entries);
        for &(_, i) in order.iter().take(k) {
            vectors.extend(v_t.row(i).iter());
        }
        Ok(Self { n, vectors, mean: Some(mean), singular_values: sigma })
    }

    /// The orthonormal DCT-II `k × k` low-frequency block of a `rows × cols` region (vs-core's
    /// [`dct_basis`]: coefficient `(p, q)` at index `p k + q`), without mean.
    pub fn dct(rows: usize, cols: usize, k: usize) -> Result<Self> {
        let n = rows.checked_mul(cols).filter(|&n| n > 0).ok_or(CoreError::OutOfRange {
            input: "DCT region",
            why: "rows and columns must be > 0",
            value: rows.min(cols) as f64,
        })?;
        let entries = k
            .checked_mul(k)
            .and_then(|kk| kk.checked_mul(n))
            .filter(|&e| e <= MAX_BASIS_ENTRIES)
            .ok_or_else(|| too_big("DCT basis (k² · rows · cols)", usize::MAX))?;
        let mut vectors = vec![0.0; entries];
        dct_basis(rows, cols, k, &mut vectors)?;
        Ok(Self { n, vectors, mean: None, singular_values: Vec::new() })
    }

    /// A basis given by its vectors (`k · n` entries) and optional mean, checked as vs-core's [`Subspace`].
    pub fn from_parts(vectors: Vec<f64>, mean: Option<Vec<f64>>, n: usize) -> Result<Self> {
        Subspace::new(&vectors, mean.as_deref(), n)?;
        Ok(Self { n, vectors, mean, singular_values: Vec::new() })
    }

    /// The per-step view (`c = Uᵀ (s − s̄)`, `L_c = Uᵀ L_s`).
    pub fn view(&self) -> Result<Subspace<'_>> {
        Ok(Subspace::new(&self.vectors, self.mean.as_deref(), self.n)?)
    }

    /// Length `n` of the projected features.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the basis has no vector (never, once built).
    pub fn is_empty(&self) -> bool {
        self.vectors.is_empty()
    }

    /// Number of vectors `k`.
    pub fn dim(&self) -> usize {
        self.vectors.len().checked_div(self.n).unwrap_or(0)
    }

    /// The vectors, one after the other (`k · n`).
    pub fn vectors(&self) -> &[f64] {
        &self.vectors
    }

    /// The mean (PCA), if any.
    pub fn mean(&self) -> Option<&[f64]> {
        self.mean.as_deref()
    }

    /// All singular values of the centred samples, decreasing (PCA; empty otherwise).
    pub fn singular_values(&self) -> &[f64] {
        &self.singular_values
    }
}
