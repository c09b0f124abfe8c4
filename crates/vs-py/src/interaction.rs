//! `visual_servoing.interaction`: interaction matrices `L_s` of the features, as `(k, 6)` arrays.

use pyo3::prelude::*;

/// Interaction matrices `L_s` (`ṡ = L_s v`, `v = (v, ω)` the camera twist in the camera frame).
#[pymodule(submodule)]
pub mod interaction {
    use crate::conv::{In1, In2, out2};
    use crate::errors::IntoPyResult;
    use crate::features::build;
    use crate::moments::PyMoments;
    use numpy::PyArray2;
    use pyo3::prelude::*;
    use vs_core::features::affine::Affine;
    use vs_core::features::ellipse::Ellipse;
    use vs_core::features::line::Line;
    use vs_core::features::moments::{
        MomentAlpha, MomentArea, MomentAreaNormalized, MomentBasic, MomentCentered, MomentCentroid,
        MomentCentroidNormalized,
    };
    use vs_core::features::point::{PixelPoint, Point};
    use vs_core::features::pose3d::LogDepth;
    use vs_core::features::segment::{NormalizedSegment, Segment};
    use vs_core::features::vanishing::VanishingPoint;
    use vs_core::intrinsics::Intrinsics;
    use vs_core::math::Vec3;

    type Out<'py> = PyResult<Bound<'py, PyArray2<f64>>>;

    /// `L` as an array, checked finite (a huge finite input can overflow a formula).
    fn out<'py, const R: usize>(py: Python<'py>, l: &nalgebra::SMatrix<f64, R, 6>) -> Out<'py> {
        vs_core::error::check_finite("interaction matrix (overflow: input too large)", l.as_slice()).py()?;
        Ok(out2(py, l))
    }

    /// `L` of a normalized image point `(x, y)` of depth `Z` [6.16], shape (2, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn point<'py>(py: Python<'py>, x: f64, y: f64, Z: f64) -> Out<'py> {
        out(py, &Point::new(x, y, Z).py()?.interaction())
    }

    /// `L` of a pixel point `(u, v)` of depth `Z` with intrinsics `(px, py, u0, v0)` [6.19], shape (2, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn pixel_point<'py>(py: Python<'py>, u: f64, v: f64, Z: f64, intrinsics: (f64, f64, f64, f64)) -> Out<'py> {
        let (px, pyy, u0, v0) = intrinsics;
        let cam = Intrinsics::new(px, pyy, u0, v0).py()?;
        out(py, &PixelPoint::new(u, v, &cam, Z).py()?.interaction())
    }

    /// `L` of an image line `(ρ, θ)` with `1/Z = A x + B y + C` on the 3-D line [6.31], shape (2, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn line<'py>(py: Python<'py>, rho: f64, theta: f64, A: f64, B: f64, C: f64) -> Out<'py> {
        out(py, &Line::new(rho, theta, A, B, C).py()?.interaction())
    }

    /// `L` of the image line of the 3-D line `plane1 ∩ plane2` (camera frame), shape (2, 6).
    #[pyfunction]
    pub fn line_from_planes<'py>(py: Python<'py>, plane1: In1<'py>, plane2: In1<'py>) -> Out<'py> {
        out(py, &build::line_from_planes(&plane1, &plane2)?.interaction())
    }

    /// `L` of `θu` [6.45]/[6.49], shape (3, 6); `kind` is `"cdRc"` (θu of c*Rc) or `"cRcd"` (θu of cRc*).
    #[pyfunction]
    #[pyo3(signature = (theta_u, kind = "cdRc"))]
    pub fn theta_u<'py>(py: Python<'py>, theta_u: In1<'py>, kind: &str) -> Out<'py> {
        out(py, &build::theta_u(&theta_u, kind)?.interaction())
    }

    /// `L` of a 3-D point `X` in the camera frame [6.51], shape (3, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn point_3d<'py>(py: Python<'py>, X: In1<'py>) -> Out<'py> {
        out(py, &build::point_3d(&X)?.interaction())
    }

    /// `L` of a 3-D translation, shape (3, 6): `kind` `"cdtc"` (pose `cdMc`) [6.54], `"cto"` (`cMo`) [6.55],
    /// `"ctcd"` (`cMcd`), `"otc"` (`oMc`) [6.53].
    #[pyfunction]
    pub fn translation<'py>(py: Python<'py>, pose: In2<'py>, kind: &str) -> Out<'py> {
        out(py, &build::translation(&pose, kind)?.interaction())
    }

    /// `L` of a segment `(xc, yc, l, α)` (or `(xc/l, yc/l, 1/l, α)` if `normalized`), shape (4, 6).
    #[pyfunction]
    #[pyo3(signature = (x1, y1, Z1, x2, y2, Z2, normalized = false))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    pub fn segment<'py>(
        py: Python<'py>,
        x1: f64,
        y1: f64,
        Z1: f64,
        x2: f64,
        y2: f64,
        Z2: f64,
        normalized: bool,
    ) -> Out<'py> {
        Ok(if normalized {
            out2(py, &NormalizedSegment::new(x1, y1, Z1, x2, y2, Z2).py()?.interaction())
        } else {
            out2(py, &Segment::new(x1, y1, Z1, x2, y2, Z2).py()?.interaction())
        })
    }

    /// `L` of an ellipse `(xc, yc, n20, n11, n02)` on `1/Z = A x + B y + C`, shape (5, 6).
    #[pyfunction]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    pub fn ellipse<'py>(
        py: Python<'py>,
        xc: f64,
        yc: f64,
        n20: f64,
        n11: f64,
        n02: f64,
        A: f64,
        B: f64,
        C: f64,
    ) -> Out<'py> {
        out(py, &Ellipse::new(xc, yc, n20, n11, n02, &Vec3::new(A, B, C)).py()?.interaction())
    }

    /// `L` of the ellipse image of a 3-D circle (centre, normal, radius; camera frame), shape (5, 6).
    #[pyfunction]
    pub fn circle<'py>(py: Python<'py>, centre: In1<'py>, normal: In1<'py>, radius: f64) -> Out<'py> {
        out(py, &build::circle(&centre, &normal, radius)?.interaction())
    }

    /// `L` of the ellipse image of a sphere (centre in the camera frame, radius), shape (5, 6).
    #[pyfunction]
    pub fn sphere<'py>(py: Python<'py>, centre: In1<'py>, radius: f64) -> Out<'py> {
        out(py, &build::sphere(&centre, radius)?.interaction())
    }

    /// `L` of the two limb lines `(ρ1, θ1, ρ2, θ2)` of a cylinder, shape (4, 6).
    #[pyfunction]
    pub fn cylinder<'py>(py: Python<'py>, point: In1<'py>, direction: In1<'py>, radius: f64) -> Out<'py> {
        out(py, &build::cylinder(&point, &direction, radius)?.interaction())
    }

    /// `L` of a point in polar coordinates `(ρ, θ)` of depth `Z`, shape (2, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn point_polar<'py>(py: Python<'py>, rho: f64, theta: f64, Z: f64) -> Out<'py> {
        out(py, &build::point_polar(rho, theta, Z)?.interaction())
    }

    /// `L` of a vanishing point `(x, y, 1/ρ, atan(1/ρ), α)` from its image `(x, y)`, shape (5, 6).
    #[pyfunction]
    pub fn vanishing_point<'py>(py: Python<'py>, x: f64, y: f64) -> Out<'py> {
        out(py, &build::vanishing_point(x, y)?.interaction())
    }

    /// `L` of the vanishing point of two image lines, shape (5, 6).
    #[pyfunction]
    pub fn vanishing_point_from_lines<'py>(
        py: Python<'py>,
        rho1: f64,
        theta1: f64,
        rho2: f64,
        theta2: f64,
    ) -> Out<'py> {
        out(py, &VanishingPoint::from_line_params(rho1, theta1, rho2, theta2).py()?.interaction())
    }

    /// `L` of `log(Z/Z*)` of a point `(x, y)` at depth `Z` [6.73], shape (1, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn log_depth<'py>(py: Python<'py>, x: f64, y: f64, Z: f64, Z_star: f64) -> Out<'py> {
        out(py, &LogDepth::new(x, y, Z, Z_star).py()?.interaction())
    }

    /// `L` of a plane `(u, D)`, `uᵀX = D` in the camera frame [6.58], shape (4, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn plane<'py>(py: Python<'py>, normal: In1<'py>, D: f64) -> Out<'py> {
        out(py, &build::plane(&normal, D)?.interaction())
    }

    /// `L` of a range reading `d` [6.103]–[6.105], shape (1, 6).
    #[pyfunction]
    #[pyo3(signature = (d, normal, origin = None, axis = None))]
    pub fn range<'py>(
        py: Python<'py>,
        d: f64,
        normal: In1<'py>,
        origin: Option<In1<'py>>,
        axis: Option<In1<'py>>,
    ) -> Out<'py> {
        out(py, &build::range(d, &normal, origin, axis)?.interaction())
    }

    /// `L` of the affine parameters `(a, b, c, d, e, f)` on `1/Z = A x + B y + C`, shape (6, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn affine<'py>(py: Python<'py>, params: In1<'py>, A: f64, B: f64, C: f64) -> Out<'py> {
        let p = build::affine_params(&params)?;
        out(py, &Affine::new(&p, &Vec3::new(A, B, C)).py()?.interaction())
    }

    /// `L` of the raw moment `m_ij` [6.36] (`i + j ≤ 5`) on `1/Z = A x + B y + C`, shape (1, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn moment<'py>(py: Python<'py>, moments: &PyMoments, i: usize, j: usize, A: f64, B: f64, C: f64) -> Out<'py> {
        let plane = build::depth_plane(A, B, C)?;
        out(py, &MomentBasic::new(&moments.inner, i, j, &plane).py()?.interaction())
    }

    /// `L` of the centred moment `μ_ij` [6.38] (`i + j ≤ 5`), shape (1, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn centered_moment<'py>(
        py: Python<'py>,
        moments: &PyMoments,
        i: usize,
        j: usize,
        A: f64,
        B: f64,
        C: f64,
    ) -> Out<'py> {
        let plane = build::depth_plane(A, B, C)?;
        out(py, &MomentCentered::new(&moments.inner, i, j, &plane).py()?.interaction())
    }

    /// `L` of the area `a`, shape (1, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn area<'py>(py: Python<'py>, moments: &PyMoments, A: f64, B: f64, C: f64) -> Out<'py> {
        let plane = build::depth_plane(A, B, C)?;
        out(py, &MomentArea::new(&moments.inner, &plane).py()?.interaction())
    }

    /// `L` of the centroid `(xg, yg)` [6.34], shape (2, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn centroid<'py>(py: Python<'py>, moments: &PyMoments, A: f64, B: f64, C: f64) -> Out<'py> {
        let plane = build::depth_plane(A, B, C)?;
        out(py, &MomentCentroid::new(&moments.inner, &plane).py()?.interaction())
    }

    /// `L` of the orientation `α` [6.40], shape (1, 6).
    #[pyfunction]
    #[allow(non_snake_case)]
    pub fn orientation<'py>(py: Python<'py>, moments: &PyMoments, A: f64, B: f64, C: f64) -> Out<'py> {
        let plane = build::depth_plane(A, B, C)?;
        out(py, &MomentAlpha::new(&moments.inner, &plane).py()?.interaction())
    }

    /// `L` of the normalized area `an = Z*·√(a*/a)`, shape (1, 6).
    #[pyfunction]
    #[pyo3(signature = (moments, A, B, C, Z_star, a_star = None))]
    #[allow(non_snake_case)]
    pub fn area_normalized<'py>(
        py: Python<'py>,
        moments: &PyMoments,
        A: f64,
        B: f64,
        C: f64,
        Z_star: f64,
        a_star: Option<f64>,
    ) -> Out<'py> {
        let norm = build::normalization(moments, Z_star, a_star)?;
        let plane = build::depth_plane(A, B, C)?;
        out(py, &MomentAreaNormalized::new(&moments.inner, &plane, &norm).py()?.interaction())
    }

    /// `L` of the normalized centroid `(xn, yn)`, shape (2, 6).
    #[pyfunction]
    #[pyo3(signature = (moments, A, B, C, Z_star, a_star = None))]
    #[allow(non_snake_case)]
    pub fn centroid_normalized<'py>(
        py: Python<'py>,
        moments: &PyMoments,
        A: f64,
        B: f64,
        C: f64,
        Z_star: f64,
        a_star: Option<f64>,
    ) -> Out<'py> {
        let norm = build::normalization(moments, Z_star, a_star)?;
        let plane = build::depth_plane(A, B, C)?;
        out(py, &MomentCentroidNormalized::new(&moments.inner, &plane, &norm).py()?.interaction())
    }
}
