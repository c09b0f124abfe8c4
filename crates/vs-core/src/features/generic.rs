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

/// A feature computed by a closure `f(s, L)` that writes its `dim` values and rows; the closure is called by
/// [`Feature::write`], so it may read state updated per iteration (through a `Cell` or a reference).
///
/// ```
/// # use vs_core::features::{Feature, Select, generic::FnFeature, point::Point};
/// # use vs_core::stack::Stack;
/// let height = 0.3;
/// // The camera height above a floor, ḣ = −v_y: a datum the library does not know.
/// let f = FnFeature::new("height", 1, |s: &mut [f64], l: &mut [[f64; 6]]| {
///     s[0] = height;
///     l[0] = [0.0, -1.0, 0.0, 0.0, 0.0, 0.0];
/// })?;
/// let goal = FnFeature::new("height", 1, |s: &mut [f64], l: &mut [[f64; 6]]| {
///     s[0] = 0.5;
///     l[0] = [0.0, -1.0, 0.0, 0.0, 0.0, 0.0];
/// })?;
/// let mut stack = Stack::<4>::new();
/// stack.push(&f, &goal, Select::ALL)?;
/// assert!((stack.error()[0] + 0.2).abs() < 1e-15);
/// # Ok::<(), vs_core::Error>(())
/// ```
pub struct FnFeature<F> {
    name: &'static str,
    dim: usize,
    f: F,
}

impl<F: Fn(&mut [f64], &mut [[f64; 6]])> FnFeature<F> {
    /// A feature of `dim` components (1..=16) named `name`, computed by `f`. Non-finite values written by
    /// `f` are rejected when the feature is stacked.
    pub fn new(name: &'static str, dim: usize, f: F) -> Result<Self> {
        if dim == 0 || dim > MAX_FEATURE_DIM {
            return Err(Error::SizeMismatch {
                input: "closure feature size (1..=16)",
                expected: MAX_FEATURE_DIM,
                got: dim,
            });
        }
        Ok(Self { name, dim, f })
    }
}

impl<F: Fn(&mut [f64], &mut [[f64; 6]])> Feature for FnFeature<F> {
    fn name(&self) -> &'static str {
        self.name
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn write(&self, s: &mut [f64], l: &mut [[f64; 6]]) {
        (self.f)(s, l)
    }
}
