//! Feature objects (`visual_servoing.Feature`) and their constructors (`visual_servoing.features`): a
//! feature's value `s`, interaction matrix `L_s` and which components are angles, taken once from the
//! core's feature. Tasks stack them with features defined in Python.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::conv::{In1, In2, out_rows6, row_arrays, vec_any};
use crate::errors::{raise, shape_error, to_py};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use vs_core::error::check_finite;
use vs_core::features::Feature;

/// A feature's value and interaction matrix, copied out of a core feature (or given from Python).
#[pyclass(module = "visual_servoing", name = "Feature", frozen)]
#[derive(Debug, Clone)]
pub struct PyFeature {
    pub name: String,
    pub s: Vec<f64>,
    pub l: Vec<[f64; 6]>,
    pub angles: Vec<bool>,
}

impl PyFeature {
    /// Copies `s`, `L_s` and the angle flags of a core feature.
    pub fn of(f: &dyn Feature) -> PyResult<Self> {
        let dim = f.dim();
        let mut s = vec![0.0; dim];
        let mut l = vec![[0.0; 6]; dim];
        f.write(&mut s, &mut l);
        let angles = (0..dim).map(|i| f.is_angle(i)).collect();
        Self::from_parts(f.name().to_string(), s, l, angles)
    }

    /// Checks and builds a feature from its parts.
    pub fn from_parts(name: String, s: Vec<f64>, l: Vec<[f64; 6]>, angles: Vec<bool>) -> PyResult<Self> {
        if s.is_empty() {
            return Err(shape_error(format!("feature `{name}`: s must have at least one component")));
        }
        if l.len() != s.len() {
            return Err(shape_error(format!(
                "feature `{name}`: L must have shape ({k}, 6) for s of shape ({k},), got ({}, 6)",
                l.len(),
                k = s.len()
            )));
        }
        if angles.len() != s.len() {
            return Err(shape_error(format!(
                "feature `{name}`: {} angle flags for {} components",
                angles.len(),
                s.len()
            )));
        }
        check_finite("feature s", &s).map_err(|e| raise(e.kind(), format!("feature `{name}`: {e}")))?;
        check_finite("feature L", l.as_flattened()).map_err(|e| raise(e.kind(), format!("feature `{name}`: {e}")))?;
        Ok(Self { name, s, l, angles })
    }
}

/// Reads the angle flags: `None` (no angle), a list of component indices, or a boolean mask.
pub fn angle_flags(angles: Option<&Bound<'_, PyAny>>, dim: usize, what: &str) -> PyResult<Vec<bool>> {
    let mut flags = vec![false; dim];
    let Some(a) = angles else { return Ok(flags) };
    if a.is_none() {
        return Ok(flags);
    }
    if let Ok(mask) = a.extract::<Vec<bool>>()
        && !mask.is_empty()
    {
        if mask.len() != dim {
            return Err(shape_error(format!(
                "{what}: angles as a boolean mask must have one entry per component ({dim}), got {}",
                mask.len()
            )));
        }
        return Ok(mask);
    }
    let idx: Vec<usize> = a.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "{what}: angles must be a list of component indices or a boolean mask of length {dim}"
        ))
    })?;
    for i in idx {
        let Some(flag) = flags.get_mut(i) else {
            return Err(shape_error(format!("{what}: angle index {i} out of range for {dim} components")));
        };
        *flag = true;
    }
    Ok(flags)
}

/// Reads a `(k, 6)` matrix into rows.
pub fn l_rows(l: &In2<'_>, k: usize, what: &str) -> PyResult<Vec<[f64; 6]>> {
    let view = l.view(what)?;
    if view.dim() != (k, 6) {
        let (r, c) = view.dim();
        return Err(shape_error(format!("{what}: expected shape ({k}, 6), got ({r}, {c})")));
    }
    Ok(row_arrays(&view))
}

#[pymethods]
impl PyFeature {
    /// A feature from its value `s` (k,), interaction matrix `L` (k, 6) and the indices of its angular
    /// components (their errors are wrapped to (−π, π]).
    #[new]
    #[pyo3(signature = (name, s, L, angles = None))]
    #[allow(non_snake_case)]
    fn new(name: String, s: In1<'_>, L: In2<'_>, angles: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let s = vec_any(&s, "s")?;
        let l = l_rows(&L, s.len(), &format!("feature `{name}`: L"))?;
        let angles = angle_flags(angles, s.len(), &format!("feature `{name}`"))?;
        Self::from_parts(name, s, l, angles)
    }

    /// The kind of feature (`"point"`, `"line"`...): a task only compares features of the same kind.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }
    /// Number of components.
    #[getter]
    fn dim(&self) -> usize {
        self.s.len()
    }
    /// `s`, shape (k,).
    #[getter]
    fn s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.s)
    }
    /// `L_s`, shape (k, 6).
    #[getter]
    #[allow(non_snake_case)]
    fn L<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        out_rows6(py, &self.l)
    }
    /// Indices of the angular components.
    #[getter]
    fn angles(&self) -> Vec<usize> {
        self.angles.iter().enumerate().filter(|(_, a)| **a).map(|(i, _)| i).collect()
    }

    /// `s − s*`, angular components wrapped to (−π, π].
    fn error<'py>(&self, py: Python<'py>, desired: &PyFeature) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if desired.name != self.name || desired.s.len() != self.s.len() {
            return Err(to_py(format!(
                "current feature `{}` ({} components) does not match desired feature `{}` ({} components)",
                self.name,
                self.s.len(),
                desired.name,
                desired.s.len()
            )));
        }
        let e: Vec<f64> = self
            .s
            .iter()
            .zip(&desired.s)
            .zip(&self.angles)
            .map(|((a, b), ang)| if *ang { vs_core::math::wrap_angle(a - b) } else { a - b })
            .collect();
        Ok(PyArray1::from_vec(py, e))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let args = (me.name.clone(), me.s(py), me.L(py), me.angles()).into_pyobject(py)?;
        Ok((slf.get_type().into_any(), args))
    }

    fn __len__(&self) -> usize {
        self.s.len()
    }

    fn __repr__(&self) -> String {
        format!("Feature({:?}, s={:?})", self.name, self.s)
    }
}

/// Feature objects (`visual_servoing.Feature`) of every kind: `.s`, `.L`, `.name`, `.angles`. The functions
/// of `visual_servoing.interaction` with the same names return their `.L`.
#[pymodule(submodule)]
pub mod features {
    use super::PyFeature;
    use crate::conv::{In1, In2, pose, vector};
    use crate::errors::IntoPyResult;
    use crate::moments::PyMoments;
    use pyo3::prelude::*;
    use vs_core::features::affine::Affine;
    use vs_core::features::cylinder::Cylinder;
    use vs_core::features::ellipse::Ellipse;
    use vs_core::features::line::Line;
    use vs_core::features::moments::{
        DepthPlane, MomentAlpha, MomentArea, MomentAreaNormalized, MomentBasic, MomentCentered, MomentCentroid,
        MomentCentroidNormalized, Normalization,
    };
    use vs_core::features::point::{PixelPoint, Point};
    use vs_core::features::polar::PointPolar;
    use vs_core::features::pose3d::{LogDepth, Plane, Point3d, ThetaU, Translation, TranslationKind};
    use vs_core::features::range::Range;
    use vs_core::features::segment::{NormalizedSegment, Segment};
    use vs_core::features::vanishing::VanishingPoint;
    use vs_core::intrinsics::Intrinsics;
    use vs_core::math::{Vec3, Vec6};

    type Out = PyResult<PyFeature>;

    fn intrinsics((px, py, u0, v0): (f64, f64, f64, f64)) -> PyResult<Intrinsics> {
        Intrinsics::new(px, py, u0, v0).py()
    }

    /// The plane of `m`'s object, checked to put each of its vertices in front of the camera (an image
    /// region has none: the moment features check its centroid).
    fn depth_plane(m: &PyMoments, a: f64, b: f64, c: f64) -> PyResult<DepthPlane> {
        let plane = DepthPlane::new(a, b, c).py()?;
        plane.check_in_front(m.vertex_rows()).py()?;
        Ok(plane)
    }

    fn normalization(m: &PyMoments, z_star: f64, a_star: Option<f64>) -> PyResult<Normalization> {
        match a_star {
            Some(a) => Normalization::new(z_star, a).py(),
            None => Normalization::from_desired(&m.inner, z_star).py(),
        }
    }

    /// An image point `(x, y)` (normalized) of depth `Z` [6.16].
    #[pyfunction]
    #[allow(non_snake_case)]
    fn point(x: f64, y: f64, Z: f64) -> Out {
        PyFeature::of(&Point::new(x, y, Z).py()?)
    }

    /// An image point in pixels `(u, v)` of depth `Z` seen with intrinsics `(px, py, u0, v0)` [6.17]–[6.19].
    #[pyfunction]
    #[allow(non_snake_case)]
    fn pixel_point(u: f64, v: f64, Z: f64, intrinsics: (f64, f64, f64, f64)) -> Out {
        PyFeature::of(&PixelPoint::new(u, v, &self::intrinsics(intrinsics)?, Z).py()?)
    }

    /// The extra column of `L` for a zoom [6.20]: `(∂u/∂f, ∂v/∂f) = ((u − u0)/f, (v − v0)/f)` of the pixel
    /// point `(u, v)` (depth `Z`, intrinsics `(px, py, u0, v0)`) when the focal length `f` changes with
    /// `px`, `py` in proportion; shape (2,). Append it to `pixel_point(...).L` for a 7-DOF `(v, ω, ḟ)` law.
    #[pyfunction]
    #[allow(non_snake_case)]
    fn zoom_column<'py>(
        py: Python<'py>,
        u: f64,
        v: f64,
        Z: f64,
        intrinsics: (f64, f64, f64, f64),
        focal_length: f64,
    ) -> PyResult<Bound<'py, numpy::PyArray1<f64>>> {
        let p = PixelPoint::new(u, v, &self::intrinsics(intrinsics)?, Z).py()?;
        Ok(numpy::PyArray1::from_slice(py, p.zoom_column(focal_length).py()?.as_slice()))
    }

    /// An image line `(ρ, θ)` of a 3-D line on the plane `1/Z = A x + B y + C` [6.31].
    #[pyfunction]
    #[allow(non_snake_case)]
    fn line(rho: f64, theta: f64, A: f64, B: f64, C: f64) -> Out {
        PyFeature::of(&Line::new(rho, theta, A, B, C).py()?)
    }

    /// The image line of the 3-D line `plane1 ∩ plane2` (planes `(A, B, C, D)`, `AX + BY + CZ + D = 0`, in
    /// the camera frame; ViSP's `vpLine` projection).
    #[pyfunction]
    fn line_from_planes(plane1: In1<'_>, plane2: In1<'_>) -> Out {
        let a: nalgebra::SVector<f64, 4> = vector(&plane1, "plane1")?;
        let b: nalgebra::SVector<f64, 4> = vector(&plane2, "plane2")?;
        PyFeature::of(&Line::from_planes(&a.into(), &b.into()).py()?)
    }

    /// `θu` of `c*Rc` (`kind="cdRc"`) or `cRc*` (`"cRcd"`) [6.45]/[6.49].
    #[pyfunction]
    #[pyo3(signature = (theta_u, kind = "cdRc"))]
    fn theta_u(theta_u: In1<'_>, kind: &str) -> Out {
        PyFeature::of(&ThetaU::from_theta_u(&vector(&theta_u, "theta_u")?, kind.parse().py()?).py()?)
    }

    /// A 3-D point `X` in the camera frame [6.51].
    #[pyfunction]
    #[allow(non_snake_case)]
    fn point_3d(X: In1<'_>) -> Out {
        PyFeature::of(&Point3d::new(&vector(&X, "X")?).py()?)
    }

    /// A 3-D translation: `kind` `"cdtc"` from `cdMc` [6.54], `"cto"` from `cMo` [6.55], `"ctcd"` from
    /// `cMcd`, `"otc"` from `oMc` [6.53].
    #[pyfunction]
    fn translation(pose: In2<'_>, kind: &str) -> Out {
        let kind: TranslationKind = kind.parse().py()?;
        PyFeature::of(&Translation::of(kind, &self::pose(&pose, kind.pose_name())?))
    }

    /// A segment `(xc, yc, l, α)` between two image points of depths `Z1`, `Z2` (normalized: `(xc/l, yc/l,
    /// 1/l, α)`).
    #[pyfunction]
    #[pyo3(signature = (x1, y1, Z1, x2, y2, Z2, normalized = false))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn segment(x1: f64, y1: f64, Z1: f64, x2: f64, y2: f64, Z2: f64, normalized: bool) -> Out {
        if normalized {
            PyFeature::of(&NormalizedSegment::new(x1, y1, Z1, x2, y2, Z2).py()?)
        } else {
            PyFeature::of(&Segment::new(x1, y1, Z1, x2, y2, Z2).py()?)
        }
    }

    /// An ellipse `(xc, yc, n20, n11, n02)` on the plane `1/Z = A x + B y + C`.
    #[pyfunction]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn ellipse(xc: f64, yc: f64, n20: f64, n11: f64, n02: f64, A: f64, B: f64, C: f64) -> Out {
        PyFeature::of(&Ellipse::new(xc, yc, n20, n11, n02, &Vec3::new(A, B, C)).py()?)
    }

    /// The ellipse image of a 3-D circle (centre, normal, radius in the camera frame).
    #[pyfunction]
    fn circle(centre: In1<'_>, normal: In1<'_>, radius: f64) -> Out {
        PyFeature::of(&Ellipse::from_circle(&vector(&centre, "centre")?, &vector(&normal, "normal")?, radius).py()?)
    }

    /// The ellipse image of a sphere (centre in the camera frame, radius).
    #[pyfunction]
    fn sphere(centre: In1<'_>, radius: f64) -> Out {
        PyFeature::of(&Ellipse::from_sphere(&vector(&centre, "centre")?, radius).py()?)
    }

    /// The two limb lines `(ρ1, θ1, ρ2, θ2)` of a cylinder (a point on its axis, direction, radius).
    #[pyfunction]
    fn cylinder(point: In1<'_>, direction: In1<'_>, radius: f64) -> Out {
        PyFeature::of(&Cylinder::new(&vector(&point, "point")?, &vector(&direction, "direction")?, radius).py()?)
    }

    /// A point in polar coordinates `(ρ, θ)` of depth `Z`.
    #[pyfunction]
    #[allow(non_snake_case)]
    fn point_polar(rho: f64, theta: f64, Z: f64) -> Out {
        PyFeature::of(&PointPolar::new(rho, theta, Z).py()?)
    }

    /// A vanishing point `(x, y, 1/ρ, atan(1/ρ), α)` from its image `(x, y)`.
    #[pyfunction]
    fn vanishing_point(x: f64, y: f64) -> Out {
        PyFeature::of(&VanishingPoint::from_image_point(x, y).py()?)
    }

    /// The vanishing point of two image lines `(ρ1, θ1)`, `(ρ2, θ2)`.
    #[pyfunction]
    fn vanishing_point_from_lines(rho1: f64, theta1: f64, rho2: f64, theta2: f64) -> Out {
        PyFeature::of(&VanishingPoint::from_line_params(rho1, theta1, rho2, theta2).py()?)
    }

    /// `log(Z/Z*)` of a point `(x, y)` at depth `Z` [6.73].
    #[pyfunction]
    #[allow(non_snake_case)]
    fn log_depth(x: f64, y: f64, Z: f64, Z_star: f64) -> Out {
        PyFeature::of(&LogDepth::new(x, y, Z, Z_star).py()?)
    }

    /// A plane `(u, D)` with `uᵀX = D` in the camera frame [6.58].
    #[pyfunction]
    #[allow(non_snake_case)]
    fn plane(normal: In1<'_>, D: f64) -> Out {
        PyFeature::of(&Plane::new(&vector(&normal, "normal")?, D).py()?)
    }

    /// A range reading `d` on a surface of `normal` from a sensor at `origin` along `axis` (camera frame;
    /// default: the optical axis) [6.103]–[6.105].
    #[pyfunction]
    #[pyo3(signature = (d, normal, origin = None, axis = None))]
    fn range(d: f64, normal: In1<'_>, origin: Option<In1<'_>>, axis: Option<In1<'_>>) -> Out {
        let n: Vec3 = vector(&normal, "normal")?;
        let o: Vec3 = origin.map(|o| vector(&o, "origin")).transpose()?.unwrap_or_else(Vec3::zeros);
        let a: Vec3 = axis.map(|a| vector(&a, "axis")).transpose()?.unwrap_or_else(|| Vec3::new(0.0, 0.0, 1.0));
        PyFeature::of(&Range::new(d, &o, &a, &n).py()?)
    }

    /// The affine parameters `(a, b, c, d, e, f)` of a planar patch on `1/Z = A x + B y + C`.
    #[pyfunction]
    #[allow(non_snake_case)]
    fn affine(params: In1<'_>, A: f64, B: f64, C: f64) -> Out {
        let p: Vec6 = vector(&params, "params")?;
        PyFeature::of(&Affine::new(&p.into(), &Vec3::new(A, B, C)).py()?)
    }

    /// The raw moment `m_ij` [6.36] of an object on the plane `1/Z = A x + B y + C`.
    #[pyfunction]
    #[allow(non_snake_case)]
    fn moment(moments: &PyMoments, i: usize, j: usize, A: f64, B: f64, C: f64) -> Out {
        PyFeature::of(&MomentBasic::new(&moments.inner, i, j, &depth_plane(moments, A, B, C)?).py()?)
    }

    /// The centred moment `μ_ij` [6.38].
    #[pyfunction]
    #[allow(non_snake_case)]
    fn centered_moment(moments: &PyMoments, i: usize, j: usize, A: f64, B: f64, C: f64) -> Out {
        PyFeature::of(&MomentCentered::new(&moments.inner, i, j, &depth_plane(moments, A, B, C)?).py()?)
    }

    /// The area `a` [6.34].
    #[pyfunction]
    #[allow(non_snake_case)]
    fn area(moments: &PyMoments, A: f64, B: f64, C: f64) -> Out {
        PyFeature::of(&MomentArea::new(&moments.inner, &depth_plane(moments, A, B, C)?).py()?)
    }

    /// The centroid `(xg, yg)` [6.34].
    #[pyfunction]
    #[allow(non_snake_case)]
    fn centroid(moments: &PyMoments, A: f64, B: f64, C: f64) -> Out {
        PyFeature::of(&MomentCentroid::new(&moments.inner, &depth_plane(moments, A, B, C)?).py()?)
    }

    /// The orientation `α` [6.39]–[6.40] (an isotropic object has none: ValueError).
    #[pyfunction]
    #[allow(non_snake_case)]
    fn orientation(moments: &PyMoments, A: f64, B: f64, C: f64) -> Out {
        PyFeature::of(&MomentAlpha::new(&moments.inner, &depth_plane(moments, A, B, C)?).py()?)
    }

    /// The normalized area `an = Z*·√(a*/a)` (Tahri & Chaumette); `a_star` defaults to this object's area.
    #[pyfunction]
    #[pyo3(signature = (moments, A, B, C, Z_star, a_star = None))]
    #[allow(non_snake_case)]
    fn area_normalized(moments: &PyMoments, A: f64, B: f64, C: f64, Z_star: f64, a_star: Option<f64>) -> Out {
        let norm = normalization(moments, Z_star, a_star)?;
        PyFeature::of(&MomentAreaNormalized::new(&moments.inner, &depth_plane(moments, A, B, C)?, &norm).py()?)
    }

    /// The normalized centroid `(xn, yn) = an·(xg, yg)`.
    #[pyfunction]
    #[pyo3(signature = (moments, A, B, C, Z_star, a_star = None))]
    #[allow(non_snake_case)]
    fn centroid_normalized(moments: &PyMoments, A: f64, B: f64, C: f64, Z_star: f64, a_star: Option<f64>) -> Out {
        let norm = normalization(moments, Z_star, a_star)?;
        PyFeature::of(&MomentCentroidNormalized::new(&moments.inner, &depth_plane(moments, A, B, C)?, &norm).py()?)
    }
}
