//! A feature whose `s` and `L_s` the user supplies (ViSP's `vpGenericFeature`).

use super::{Feature, MAX_FEATURE_DIM};
use crate::error::{Error, Result, check_finite};
use nalgebra::{SMatrix, SVector};

/// A user-supplied feature of `N` components: its value and interaction matrix are set from outside.
/// Components listed as angles have their error wrapped to `(−π, π]`.
///
/// ```
/// # use vs_core::features::{Feature, generic::Generic};
/// # use nalgebra::{SMatrix, SVector};
/// let f = Generic::<1>::new("my datum", SVector::from([0.3]), SMatrix::<f64, 1, 6>::from_element(0.5))?;
/// assert_eq!(f.dim(), 1);
/// # Ok::<(), vs_core::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Generic<const N: usize> {
    name: &'static str,
    s: SVector<f64, N>,
    l: SMatrix<f64, N, 6>,
    angles: u32,
}

impl<const N: usize> Generic<N> {
    /// A feature named `name` with value `s` and interaction `l` (all finite, `N ≤ 16`).
    pub fn new(name: &'static str, s: SVector<f64, N>, l: SMatrix<f64, N, 6>) -> Result<Self> {
        if N == 0 || N > MAX_FEATURE_DIM {
            return Err(Error::SizeMismatch {
                input: "generic feature size (1..=16)",
                expected: MAX_FEATURE_DIM,
                got: N,
            });
        }
        check_finite("generic feature s", s.as_slice())?;
        check_finite("generic feature L", l.as_slice())?;
        Ok(Self { name, s, l, angles: 0 })
    }

    /// Marks components as angles.
    pub fn with_angles(mut self, components: &[usize]) -> Result<Self> {
        for &c in components {
            if c >= N {
                return Err(Error::SelectionOutOfRange { feature: self.name, component: c, dim: N });
            }
            self.angles |= 1 << c;
        }
        Ok(self)
    }

    /// Replaces `s` and `L_s` (per iteration).
    pub fn set(&mut self, s: SVector<f64, N>, l: SMatrix<f64, N, 6>) -> Result<()> {
        check_finite("generic feature s", s.as_slice())?;
        check_finite("generic feature L", l.as_slice())?;
        self.s = s;
        self.l = l;
        Ok(())
    }

    /// `s`.
    pub fn s(&self) -> SVector<f64, N> {
        self.s
    }
    /// `L_s`.
    pub fn interaction(&self) -> SMatrix<f64, N, 6> {
        self.l
    }
}

impl<const N: usize> Feature for Generic<N> {
    fn name(&self) -> &'static str {
        self.name
    }
    fn dim(&self) -> usize {
        N
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        super::write_vec(&self.s, s);
        super::write_rows(&self.l, l);
    }
    fn is_angle(&self, i: usize) -> bool {
        i < 32 && self.angles & (1 << i) != 0
    }
}
