//! numpy in, numpy out: arrays of any float dtype and layout are converted once into fixed-size nalgebra
//! types (or row slices), and results come back as C-ordered float64 arrays.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::errors::{IntoPyResult, internal, raise, shape_error};
use nalgebra::{SMatrix, SVector};
use numpy::ndarray::{Array2, Array3, ArrayView, ArrayView2, Dimension, Ix1, Ix2, Ix3};
use numpy::{
    AllowTypeChange, BorrowError, Element, IntoPyArray, PyArray, PyArray1, PyArray2, PyArray3, PyArrayDescrMethods,
    PyArrayLike, PyArrayMethods, PyReadonlyArray, PyReadwriteArray2, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use std::borrow::Cow;
use vs_core::image::ImageView;
use vs_core::math::{Mat4, Pose, Vec3, pose_from_matrix};

/// An array-like of float64 of `D` dimensions, any dtype and layout accepted (converted once; a float64
/// array is read in place). Extraction never fails: what cannot be read as one is kept as the reason, and
/// reported when the array is read under its argument's name ([`ArrayIn::view`]), as a `ShapeError` that
/// names the argument and says what was given.
pub struct ArrayIn<'py, D: Dimension>(Result<Read<'py, D>, String>);

/// How an [`ArrayIn`] holds its data.
enum Read<'py, D: Dimension> {
    /// A float64 array of `D` dimensions, borrowed as it is.
    InPlace(PyReadonlyArray<'py, f64, D>),
    /// Anything else numpy could convert (one new float64 array).
    Converted(PyArrayLike<'py, f64, D, AllowTypeChange>),
}

/// A 1-D array-like.
pub type In1<'py> = ArrayIn<'py, Ix1>;
/// A 2-D array-like.
pub type In2<'py> = ArrayIn<'py, Ix2>;

impl<D: Dimension> ArrayIn<'_, D> {
    /// The array's view, or the `ShapeError` of argument `name`.
    pub fn view(&self, name: &str) -> PyResult<ArrayView<'_, f64, D>> {
        match &self.0 {
            Ok(Read::InPlace(a)) => Ok(a.as_array()),
            Ok(Read::Converted(a)) => Ok(a.as_array()),
            Err(what) => Err(shape_error(format!("{name}: {what}"))),
        }
    }

    /// Whether the argument could be read as an array of `D` dimensions.
    pub fn is_readable(&self) -> bool {
        self.0.is_ok()
    }
}

impl<'a, 'py, D: Dimension + 'py> FromPyObject<'a, 'py> for ArrayIn<'py, D> {
    type Error = PyErr;

    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        // The common case first: a float64 array of `D` dimensions is read where it is (what `PyArrayLike`
        // does first too, without the dtype checks below, which a float64 array passes).
        if let Ok(a) = ob.cast::<PyArray<f64, D>>()
            && let Ok(a) = a.try_readonly()
        {
            return Ok(Self(Ok(Read::InPlace(a))));
        }
        // numpy would cast these to float64 silently: a complex array loses its imaginary part, booleans
        // become 0 and 1.
        if let Ok(arr) = ob.cast::<PyUntypedArray>() {
            let dtype = arr.dtype();
            if matches!(dtype.kind(), b'c' | b'b') {
                return Ok(Self(Err(format!("expected an array of real numbers, got dtype {dtype}"))));
            }
        }
        Ok(Self(PyArrayLike::<f64, D, AllowTypeChange>::extract(ob).map(Read::Converted).map_err(|_| {
            let ndim = D::NDIM.unwrap_or(0);
            format!("expected a {ndim}-D array of numbers, got {}", describe(ob))
        })))
    }
}

/// What `ob` is, for a message: `an array of shape (2, 3) and dtype int64`, or its type's name.
fn describe(ob: Borrowed<'_, '_, PyAny>) -> String {
    ob.py()
        .import("numpy")
        .and_then(|np| np.call_method1("asarray", (ob,)))
        .and_then(|a| Ok(format!("an array of shape {} and dtype {}", a.getattr("shape")?, a.getattr("dtype")?)))
        .unwrap_or_else(|e| format!("{} ({e})", ob.get_type().name().map_or_else(|_| "?".into(), |n| n.to_string())))
}

/// How many entries a [`SmallIn1`] copies without converting.
const SMALL: usize = 16;

/// A short 1-D argument of the hot path (a joint vector): a contiguous float64 array of at most 16 entries
/// is copied as it is (no conversion, no borrow flags, nothing allocated); anything else is read as an
/// [`In1`], with the same results and errors.
pub struct SmallIn1<'py>(Small<'py>);

enum Small<'py> {
    Copied { data: [f64; SMALL], len: usize },
    Any(In1<'py>),
}

impl SmallIn1<'_> {
    /// The entries, or the `ShapeError` of argument `name`.
    pub fn slice(&self, name: &str) -> PyResult<Cow<'_, [f64]>> {
        match &self.0 {
            Small::Copied { data, len } => Ok(Cow::Borrowed(data.get(..*len).unwrap_or_default())),
            Small::Any(a) => slice_any(a, name),
        }
    }
}

impl<'a, 'py> FromPyObject<'a, 'py> for SmallIn1<'py> {
    type Error = PyErr;

    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if let Ok(a) = ob.cast::<PyArray1<f64>>()
            && a.len() <= SMALL
        {
            // SAFETY: the slice lives only for the copy on the next line, which runs no other code, so nothing
            // can write the array meanwhile; and vs-py never holds a `&mut` to array data while Python code
            // runs (it takes them by `readwrite`, for a Rust call that calls nothing back). numpy's safe
            // `to_vec` makes the same copy, into a `Vec`.
            #[allow(unsafe_code)]
            let read = unsafe { a.as_slice() };
            if let Ok(from) = read {
                let mut data = [0.0; SMALL];
                data.iter_mut().zip(from).for_each(|(to, from)| *to = *from);
                return Ok(Self(Small::Copied { data, len: from.len() }));
            }
        }
        Ok(Self(Small::Any(ob.extract()?)))
    }
}

/// Reads a length-`N` vector named `name`.
pub fn vector<const N: usize>(a: &In1<'_>, name: &str) -> PyResult<SVector<f64, N>> {
    let view = a.view(name)?;
    if view.len() != N {
        return Err(shape_error(format!("{name}: expected shape ({N},), got ({},)", view.len())));
    }
    let mut v = SVector::<f64, N>::zeros();
    v.iter_mut().zip(view.iter()).for_each(|(to, from)| *to = *from);
    Ok(v)
}

/// Reads a 1-D vector of any length named `name`.
pub fn vec_any(a: &In1<'_>, name: &str) -> PyResult<Vec<f64>> {
    Ok(a.view(name)?.iter().copied().collect())
}

/// Reads a 1-D vector of any length named `name`: in place when it is contiguous (a float64 array given
/// as it is, or any array-like converted), else copied.
pub fn slice_any<'a>(a: &'a In1<'_>, name: &str) -> PyResult<Cow<'a, [f64]>> {
    Ok(contiguous(a.view(name)?))
}

/// A view's elements in row-major order: borrowed when the view is C-contiguous, else copied once.
pub fn contiguous<'a, D: Dimension>(view: ArrayView<'a, f64, D>) -> Cow<'a, [f64]> {
    match view.to_slice() {
        Some(s) => Cow::Borrowed(s),
        None => Cow::Owned(view.iter().copied().collect()),
    }
}

/// Reads an `R × C` matrix named `name`.
pub fn matrix<const R: usize, const C: usize>(a: &In2<'_>, name: &str) -> PyResult<SMatrix<f64, R, C>> {
    let view = a.view(name)?;
    if view.dim() != (R, C) {
        let (r, c) = view.dim();
        return Err(shape_error(format!("{name}: expected shape ({R}, {C}), got ({r}, {c})")));
    }
    Ok(fixed(&view))
}

/// A `R × C` view (its shape checked by the caller) as a fixed-size matrix.
fn fixed<const R: usize, const C: usize>(view: &ArrayView2<'_, f64>) -> SMatrix<f64, R, C> {
    let mut m = SMatrix::<f64, R, C>::zeros();
    // Column-major order on both sides: the view's transpose iterates the view by columns.
    m.iter_mut().zip(view.t().iter()).for_each(|(to, from)| *to = *from);
    m
}

/// The rows of an `(n, C)` view (its width checked by the caller) as arrays.
pub fn row_arrays<const C: usize>(view: &ArrayView2<'_, f64>) -> Vec<[f64; C]> {
    view.rows()
        .into_iter()
        .map(|row| {
            let mut r = [0.0; C];
            r.iter_mut().zip(row).for_each(|(to, from)| *to = *from);
            r
        })
        .collect()
}

/// Reads an `(n, C)` array of rows named `name` (`n ≥ 0`).
pub fn rows<const C: usize>(a: &In2<'_>, name: &str) -> PyResult<Vec<[f64; C]>> {
    let view = a.view(name)?;
    let (n, c) = view.dim();
    if c != C {
        return Err(shape_error(format!("{name}: expected shape (n, {C}), got ({n}, {c})")));
    }
    Ok(row_arrays(&view))
}

/// Reads an `(n, 3)` array of 3-D points named `name`.
pub fn points3(a: &In2<'_>, name: &str) -> PyResult<Vec<Vec3>> {
    Ok(rows::<3>(a, name)?.into_iter().map(Vec3::from).collect())
}

/// Reads a 4×4 rigid transform named `name` (checked: rotation block, last row `[0 0 0 1]`).
pub fn pose(a: &In2<'_>, name: &'static str) -> PyResult<Pose> {
    let m: Mat4 = matrix(a, name)?;
    pose_from_matrix(name, &m).py()
}

/// Reads poses (N, 4, 4).
pub fn poses_in(a: &Bound<'_, PyAny>, name: &'static str) -> PyResult<Vec<Pose>> {
    let arr: ArrayIn<'_, Ix3> = a.extract()?;
    let v = arr.view(name)?;
    let (n, r, c) = v.dim();
    if (r, c) != (4, 4) {
        return Err(shape_error(format!("{name}: expected shape (N, 4, 4), got ({n}, {r}, {c})")));
    }
    v.outer_iter()
        .enumerate()
        .map(|(k, m)| {
            let m: Mat4 = fixed(&m);
            pose_from_matrix(name, &m).map_err(|e| raise(e.kind(), format!("{name}[{k}]: {e}")))
        })
        .collect()
}

/// A fixed-size matrix as a C-ordered `(R, C)` array (one numpy allocation, one copy).
pub fn out2<'py, const R: usize, const C: usize>(py: Python<'py>, m: &SMatrix<f64, R, C>) -> Bound<'py, PyArray2<f64>> {
    // The transpose's column-major storage is `m` in row-major order.
    let t = m.transpose();
    match ArrayView2::from_shape((R, C), t.as_slice()) {
        Ok(view) => PyArray2::from_array(py, &view),
        Err(_) => {
            let mut a = Array2::zeros((R, C));
            a.iter_mut().zip(t.iter()).for_each(|(to, from)| *to = *from);
            a.into_pyarray(py)
        }
    }
}

/// Rows of 6 as a C-ordered `(k, 6)` array.
pub fn out_rows6<'py>(py: Python<'py>, l: &[[f64; 6]]) -> Bound<'py, PyArray2<f64>> {
    let flat = l.as_flattened();
    match ArrayView2::from_shape((l.len(), 6), flat) {
        Ok(view) => PyArray2::from_array(py, &view),
        Err(_) => {
            let mut a = Array2::zeros((l.len(), 6));
            a.iter_mut().zip(flat).for_each(|(to, from)| *to = *from);
            a.into_pyarray(py)
        }
    }
}

/// A row-major buffer as a C-ordered `(n, c)` array (moved, not copied).
pub fn out_flat<'py, T: Element>(
    py: Python<'py>,
    data: Vec<T>,
    n: usize,
    c: usize,
) -> PyResult<Bound<'py, PyArray2<T>>> {
    Array2::from_shape_vec((n, c), data).map(|a| a.into_pyarray(py)).map_err(internal)
}

/// The array `out` given to be written in place: a C-contiguous, writeable float64 array of shape
/// `(r, c)`, borrowed for writing (so it cannot share memory with an argument being read); else the
/// `ShapeError` of argument `name` saying what was given.
pub fn out_buffer<'py>(
    out: &Bound<'py, PyAny>,
    name: &str,
    r: usize,
    c: usize,
) -> PyResult<PyReadwriteArray2<'py, f64>> {
    let Ok(a) = out.cast::<PyArray2<f64>>() else {
        let what = match out.cast::<PyUntypedArray>() {
            Ok(_) => describe(out.as_borrowed()),
            Err(_) => format!("a {}", out.get_type().name().map_or_else(|_| "?".into(), |n| n.to_string())),
        };
        return Err(shape_error(format!("{name}: expected a float64 array of shape ({r}, {c}), got {what}")));
    };
    if a.shape() != [r, c] {
        let got = a.shape().iter().map(usize::to_string).collect::<Vec<_>>().join(", ");
        return Err(shape_error(format!("{name}: expected shape ({r}, {c}), got ({got})")));
    }
    if !a.is_c_contiguous() {
        return Err(shape_error(format!("{name}: expected a C-contiguous array, got strides {:?}", a.strides())));
    }
    a.try_readwrite().map_err(|e| {
        shape_error(match e {
            BorrowError::NotWriteable => format!("{name}: expected a writeable array, got a read-only one"),
            _ => format!("{name}: the array is in use (it shares memory with another argument)"),
        })
    })
}

/// A fixed-size vector as a 1-D array.
pub fn out1<'py, const N: usize>(py: Python<'py>, v: &SVector<f64, N>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// A pose as a C-ordered 4×4 array.
pub fn out_pose<'py>(py: Python<'py>, p: &Pose) -> Bound<'py, PyArray2<f64>> {
    out2(py, &p.to_homogeneous())
}

/// Poses as a C-ordered `(N, 4, 4)` array.
pub fn out_poses<'py>(py: Python<'py>, poses: &[Pose]) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let mut flat = Vec::with_capacity(poses.len().saturating_mul(16));
    for p in poses {
        // The transpose's column-major storage is the pose's row-major order.
        flat.extend_from_slice(p.to_homogeneous().transpose().as_slice());
    }
    Array3::from_shape_vec((poses.len(), 4, 4), flat).map(|a| a.into_pyarray(py)).map_err(internal)
}

/// Calls `f` with a view of the `(h, w)` uint8 image `ob` named `name`: read in place when C-contiguous,
/// else copied once. Any other dtype or shape is a `ShapeError` naming the argument (no silent cast to
/// 8 bits).
pub fn with_gray_u8<T>(
    ob: &Bound<'_, PyAny>,
    name: &str,
    f: impl FnOnce(&ImageView<'_, u8>) -> PyResult<T>,
) -> PyResult<T> {
    let arr = ob.cast::<PyArray2<u8>>().map_err(|_| {
        let what = ob.cast::<PyUntypedArray>().map_or_else(
            |_| format!("a {}", ob.get_type().name().map_or_else(|_| "?".into(), |n| n.to_string())),
            |a| format!("an array of shape {:?} and dtype {}", a.shape(), a.dtype()),
        );
        shape_error(format!("{name}: expected a (height, width) uint8 array, got {what}"))
    })?;
    let ro = arr.try_readonly().map_err(|e| shape_error(format!("{name}: {e}")))?;
    let a = ro.as_array();
    let (h, w) = a.dim();
    let named = |e: vs_core::Error| raise(e.kind(), format!("{name}: {e}"));
    match a.as_slice() {
        Some(px) => f(&ImageView::new(px, w, h).map_err(named)?),
        None => {
            let px: Vec<u8> = a.iter().copied().collect();
            f(&ImageView::new(&px, w, h).map_err(named)?)
        }
    }
}
