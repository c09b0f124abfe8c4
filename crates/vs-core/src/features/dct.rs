//! The orthonormal 2-D DCT-II of the luminance region (Ahmed, Natarajan & Rao 1974), kept to its `k × k`
//! lowest frequencies: a fixed linear map `D`, so that `c = D s` and `L_c = D L_s` ([`super::eigenspace`]).
//!
//! Coefficient `(p, q)` (`p` vertical, `q` horizontal frequency, `0 ≤ p, q < k`) of an `R × C` region `s`
//! (row by row, as [`super::luminance`] writes it) is
//! `c_pq = a_p(R) a_q(C) Σ_ij s_ij cos(π (2i + 1) p / 2R) cos(π (2j + 1) q / 2C)`,
//! `a_0(N) = √(1/N)`, `a_p(N) = √(2/N)`. The coefficients are kept as the `k × k` block of low
//! frequencies, ordered `p`-major (`(0,0), (0,1), …, (0,k−1), (1,0), …`), not in zig-zag order: the block
//! keeps the horizontal and vertical resolutions equal.
//!
//! ```
//! use vs_core::features::{dct::dct_basis, eigenspace::Subspace};
//! let (rows, cols, k) = (4, 6, 2);
//! let mut basis = [0.0; 2 * 2 * 4 * 6];
//! dct_basis(rows, cols, k, &mut basis)?;
//! let d = Subspace::new(&basis, None, rows * cols)?;
//! let mut c = [0.0; 4];
//! d.coefficients(&[1.0; 24], &mut c)?; // a constant image has only the DC coefficient √(R C)
//! assert!((c[0] - 24f64.sqrt()).abs() < 1e-12 && c[1..].iter().all(|x| x.abs() < 1e-12));
//! # Ok::<(), vs_core::Error>(())
//! ```

use crate::error::{Error, Result};

/// `a_p(N) cos(π (2i + 1) p / 2N)`: entry `i` of the `p`-th orthonormal 1-D DCT-II vector of length `N`.
#[inline]
fn dct_1d(p: usize, i: usize, n: usize) -> f64 {
    let a = if p == 0 { libm::sqrt(1.0 / n as f64) } else { libm::sqrt(2.0 / n as f64) };
    a * libm::cos(core::f64::consts::PI * (2 * i + 1) as f64 * p as f64 / (2 * n) as f64)
}

/// Writes the `k²` basis vectors of the `k × k` low-frequency block (see the [module documentation](self))
/// of an `rows × cols` region into `out` (`k² · rows · cols` entries, vector `p k + q` at
/// `out[(p k + q) · rows · cols ..]`). A set-up call; `1 ≤ k ≤ min(rows, cols)`.
pub fn dct_basis(rows: usize, cols: usize, k: usize, out: &mut [f64]) -> Result<()> {
    if k == 0 || k > rows.min(cols) {
        return Err(Error::OutOfRange {
            input: "DCT size k",
            why: "must be ≥ 1 and ≤ the region's rows and columns",
            value: k as f64,
        });
    }
    let n = rows * cols;
    let expected = k * k * n;
    if out.len() != expected {
        return Err(Error::SizeMismatch { input: "DCT basis (output, k² · rows · cols)", expected, got: out.len() });
    }
    for (pq, v) in out.chunks_exact_mut(n).enumerate() {
        let (p, q) = (pq / k, pq % k);
        for (i, row) in v.chunks_exact_mut(cols).enumerate() {
            let a = dct_1d(p, i, rows);
            for (j, x) in row.iter_mut().enumerate() {
                *x = a * dct_1d(q, j, cols);
            }
        }
    }
    Ok(())
}
