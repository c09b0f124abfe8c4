//! Visual features: each gives its value `s`, its interaction matrix `L_s` (`ṡ = L_s v`, `v = (v, ω)`
//! the camera twist in the current camera frame) and its error `s − s*`.
//!
//! Every feature has typed methods (`s()`, `interaction()`, `error(&desired)`) with fixed-size results, and
//! implements [`Feature`] so that features of different kinds stack into one task ([`crate::stack::Stack`]).
//! Constructors validate their inputs and return [`crate::Error`]; once built, a feature's value and
//! matrix are always finite.

pub mod affine;
pub mod cylinder;
pub mod dct;
pub mod eigenspace;
pub mod ellipse;
pub mod generic;
pub mod line;
pub mod luminance;
pub mod moments;
pub mod point;
pub mod polar;
pub mod pose3d;
pub mod range;
pub mod segment;
pub mod vanishing;

/// Largest number of components one feature may have (the stack's scratch size).
pub const MAX_FEATURE_DIM: usize = 16;

/// A visual feature seen through a uniform, object-safe interface.
///
/// Implement it to servo on data the library does not know; [`generic::Generic`] covers the case where
/// `s` and `L_s` are computed elsewhere.
pub trait Feature {
    /// A short name of the kind of feature (`"point"`, `"line"`...), used to check stacks and in errors.
    fn name(&self) -> &'static str;
    /// Number of components of `s` (at most [`MAX_FEATURE_DIM`]).
    fn dim(&self) -> usize;
    /// Writes `s` into `s[..dim]` and the rows of `L_s` into `l[..dim]`.
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]);
    /// Whether [`Feature::write`] only ever writes finite values, because the constructor proved it: the
    /// stack then skips its own finiteness check of `s` and `L_s`. `false` unless the implementation
    /// guarantees it (a user feature is checked at every push).
    fn writes_finite(&self) -> bool {
        false
    }
    /// Whether component `i` is an angle, whose error is wrapped to `(−π, π]`.
    fn is_angle(&self, i: usize) -> bool {
        let _ = i;
        false
    }
}

/// Copies a fixed-size `N × 6` matrix into rows.
#[inline]
pub(crate) fn write_rows<const N: usize>(m: &nalgebra::SMatrix<f64, N, 6>, out: &mut [[f64; 6]]) {
    for (i, row) in out.iter_mut().take(N).enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = m[(i, j)];
        }
    }
}

/// Copies a fixed-size vector into a slice.
#[inline]
pub(crate) fn write_vec<const N: usize>(v: &nalgebra::SVector<f64, N>, out: &mut [f64]) {
    out[..N].copy_from_slice(v.as_slice());
}

/// A selection of components of a feature (ViSP's `select`), at most 32 components.
///
/// ```
/// # use vs_core::features::Select;
/// let only_x = Select::components(&[0]);
/// assert!(only_x.contains(0) && !only_x.contains(1));
/// assert!(Select::ALL.contains(5));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Select {
    mask: u32,
    /// A requested component that cannot be represented (≥ 32), reported when the selection is used.
    invalid: Option<usize>,
}

impl Select {
    /// Every component.
    pub const ALL: Select = Select { mask: u32::MAX, invalid: None };

    /// The listed components (0-based).
    pub fn components(components: &[usize]) -> Select {
        let mut sel = Select { mask: 0, invalid: None };
        for &c in components {
            if c < 32 {
                sel.mask |= 1 << c;
            } else if sel.invalid.is_none() {
                sel.invalid = Some(c);
            }
        }
        sel
    }

    /// Whether component `i` is selected.
    #[inline]
    pub fn contains(&self, i: usize) -> bool {
        i < 32 && self.mask & (1 << i) != 0
    }

    /// Checks the selection against a feature of `dim` components.
    pub(crate) fn check(&self, feature: &'static str, dim: usize) -> crate::Result<usize> {
        if let Some(component) = self.invalid {
            return Err(crate::Error::SelectionOutOfRange { feature, component, dim });
        }
        if *self != Select::ALL {
            let high = 32 - self.mask.leading_zeros() as usize;
            if high > dim {
                return Err(crate::Error::SelectionOutOfRange { feature, component: high - 1, dim });
            }
        }
        Ok((0..dim).filter(|&i| self.contains(i)).count())
    }
}

impl Default for Select {
    fn default() -> Self {
        Select::ALL
    }
}
