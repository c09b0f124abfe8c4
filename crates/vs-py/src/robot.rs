//! `visual_servoing.Robot`: a serial chain of a URDF (vs_sim::Robot) — forward kinematics, Jacobians, limits
//! and a camera mount.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::conv::{In1, In2, out_flat, out_pose, pose as read_pose, vec_any};
use crate::errors::{IntoPyResult, to_py};
use nalgebra::MatrixViewMut6xX;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use vs_core::math::Pose;
use vs_sim::robot::{PANDA_LIKE_URDF, UR5E_LIKE_URDF};
use vs_sim::{CameraMount, JacobianFrame, JointType, Robot};

/// A serial chain from `base_link` to `tip_link` of a URDF robot. Poses are `base_from_tip` (4, 4);
/// Jacobians (6, dof) have the linear rows first.
#[pyclass(module = "visual_servoing", name = "Robot")]
#[derive(Debug, Clone)]
pub struct PyRobot {
    pub(crate) chain: Robot,
    urdf: String,
}

fn frame(name: &str) -> PyResult<JacobianFrame> {
    name.parse().py()
}

/// Reads the joint vector argument `name`.
fn joints(q: &In1<'_>, name: &str) -> PyResult<Vec<f64>> {
    vec_any(q, name)
}

impl PyRobot {
    fn build(urdf: String, base_link: &str, tip_link: &str) -> PyResult<Self> {
        let chain = Robot::from_urdf_str(&urdf, base_link, tip_link).py()?;
        Ok(Self { chain, urdf })
    }

    fn jac_into(&self, q: &[f64], f: JacobianFrame, camera: bool) -> PyResult<(Vec<f64>, Pose)> {
        let n = self.chain.dof();
        let mut buf = vec![0.0; n.saturating_mul(6)];
        // A row-major (6, n) view of the buffer: element (i, j) at i·n + j.
        let mut view = MatrixViewMut6xX::from_slice_with_strides_mut(&mut buf, n, n.max(1), 1);
        let pose = if camera {
            self.chain.camera_jacobian_into(q, &mut view).py()?
        } else {
            self.chain.jacobian_into(q, f, &mut view).py()?
        };
        Ok((buf, pose))
    }
}

#[pymethods]
impl PyRobot {
    /// A robot from URDF text (plain URDF; xacro is not run; meshes are ignored).
    #[new]
    fn new(urdf: String, base_link: &str, tip_link: &str) -> PyResult<Self> {
        Self::build(urdf, base_link, tip_link)
    }

    /// A robot from a URDF file.
    #[staticmethod]
    fn from_urdf(path: std::path::PathBuf, base_link: &str, tip_link: &str) -> PyResult<Self> {
        // The file reader's errors name the path; the text is kept for pickling.
        let chain = Robot::from_urdf_file(&path, base_link, tip_link).py()?;
        let urdf = std::fs::read_to_string(&path).map_err(|e| to_py(format!("{}: {e}", path.display())))?;
        Ok(Self { chain, urdf })
    }

    /// A robot from URDF text.
    #[staticmethod]
    fn from_urdf_string(urdf: String, base_link: &str, tip_link: &str) -> PyResult<Self> {
        Self::build(urdf, base_link, tip_link)
    }

    /// The shipped UR5e-like arm (6 revolute joints, `base_link` → `tool0`).
    #[staticmethod]
    #[pyo3(signature = (tip_link = "tool0"))]
    fn ur5e_like(tip_link: &str) -> PyResult<Self> {
        Self::build(UR5E_LIKE_URDF.to_string(), "base_link", tip_link)
    }

    /// The shipped Panda-like arm (7 revolute joints, `panda_link0` → `panda_hand`).
    #[staticmethod]
    #[pyo3(signature = (tip_link = "panda_hand"))]
    fn panda_like(tip_link: &str) -> PyResult<Self> {
        Self::build(PANDA_LIKE_URDF.to_string(), "panda_link0", tip_link)
    }

    /// Number of movable joints.
    #[getter]
    fn dof(&self) -> usize {
        self.chain.dof()
    }
    /// Names of the movable joints, base to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.chain.joint_names().map(str::to_string).collect()
    }
    /// Types of the movable joints (`"revolute"`, `"continuous"`, `"prismatic"`).
    #[getter]
    fn joint_types(&self) -> Vec<&'static str> {
        self.chain
            .joints()
            .iter()
            .map(|j| match j.joint_type() {
                JointType::Revolute => "revolute",
                JointType::Continuous => "continuous",
                JointType::Prismatic => "prismatic",
            })
            .collect()
    }
    /// Links of the chain, base to tip.
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.chain.link_names().map(str::to_string).collect()
    }
    #[getter]
    fn base_link(&self) -> &str {
        self.chain.base_link()
    }
    #[getter]
    fn tip_link(&self) -> &str {
        self.chain.tip_link()
    }
    /// The URDF `<robot name>`.
    #[getter]
    fn name(&self) -> &str {
        self.chain.robot_name()
    }
    /// The URDF text the robot was built from.
    #[getter]
    fn urdf(&self) -> &str {
        &self.urdf
    }
    /// Position limits (dof, 2) `[lower, upper]` (±inf for continuous joints).
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let j = self.chain.joints();
        let v: Vec<f64> = j
            .iter()
            .flat_map(|j| j.position_limits().map_or([f64::NEG_INFINITY, f64::INFINITY], |l| [l.lower, l.upper]))
            .collect();
        out_flat(py, v, j.len(), 2)
    }
    /// Velocity limits (dof,) (inf where the URDF gives none).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.chain.joints().iter().map(|j| j.velocity_limit().unwrap_or(f64::INFINITY)).collect();
        PyArray1::from_vec(py, v)
    }

    /// Forward kinematics `base_from_tip` (4, 4) at `q` (dof,).
    fn fkine<'py>(&self, py: Python<'py>, q: In1<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints(&q, "q")?;
        Ok(out_pose(py, &self.chain.fkine(&q).py()?))
    }

    /// The pose `base_from_link` (4, 4) of any link of the chain at `q`.
    fn link_pose<'py>(&self, py: Python<'py>, q: In1<'py>, link: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints(&q, "q")?;
        Ok(out_pose(py, &self.chain.link_pose(&q, link).py()?))
    }

    /// The (6, dof) Jacobian of the tip: `frame="base"` (tip origin's velocity and ω in base axes, the
    /// geometric Jacobian), `"tip"` (body twist in tip axes, ViSP's eJe) or `"spatial"`; linear rows first.
    #[pyo3(signature = (q, frame = "base"))]
    fn jacobian<'py>(&self, py: Python<'py>, q: In1<'py>, frame: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let f = self::frame(frame)?;
        let q = joints(&q, "q")?;
        let (buf, _) = self.jac_into(&q, f, false)?;
        out_flat(py, buf, 6, self.chain.dof())
    }

    /// Whether every joint is within its position limits.
    fn within_limits(&self, q: In1<'_>) -> PyResult<bool> {
        self.chain.within_limits(&joints(&q, "q")?).py()
    }

    /// `q` moved into the position limits.
    fn clamp<'py>(&self, py: Python<'py>, q: In1<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut q = joints(&q, "q")?;
        self.chain.clamp_to_limits(&mut q).py()?;
        Ok(PyArray1::from_vec(py, q))
    }

    /// One limited Euler step: returns `(q + s·q̇·dt clamped to the limits, s)` with `s ≤ 1` the factor that
    /// keeps every joint within its velocity limit.
    fn integrate<'py>(
        &self,
        py: Python<'py>,
        q: In1<'py>,
        qdot: In1<'py>,
        dt: f64,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64)> {
        let mut q = joints(&q, "q")?;
        let s = self.chain.integrate(&mut q, &joints(&qdot, "qdot")?, dt).py()?;
        Ok((PyArray1::from_vec(py, q), s))
    }

    /// Mounts a camera: `eMc` (4, 4) on the tip (eye-in-hand) or `fMc` fixed in the base frame
    /// (eye-to-hand); exactly one. `None` for both removes it.
    #[pyo3(signature = (eMc = None, fMc = None))]
    #[allow(non_snake_case)]
    fn set_camera(&mut self, eMc: Option<In2<'_>>, fMc: Option<In2<'_>>) -> PyResult<()> {
        match (eMc, fMc) {
            (Some(e), None) => self.chain.set_camera(CameraMount::OnTip { e_from_c: read_pose(&e, "eMc")? }).py(),
            (None, Some(f)) => self.chain.set_camera(CameraMount::Fixed { f_from_c: read_pose(&f, "fMc")? }).py(),
            (None, None) => {
                self.chain.clear_camera();
                Ok(())
            }
            (Some(_), Some(_)) => Err(to_py("give eMc (eye-in-hand) or fMc (eye-to-hand), not both")),
        }
    }

    /// `"eye_in_hand"`, `"eye_to_hand"` or None, and the mount pose (eMc or fMc).
    #[getter]
    fn camera<'py>(&self, py: Python<'py>) -> Option<(&'static str, Bound<'py, PyArray2<f64>>)> {
        self.chain.camera().map(|m| match m {
            CameraMount::OnTip { e_from_c } => ("eye_in_hand", out_pose(py, e_from_c)),
            CameraMount::Fixed { f_from_c } => ("eye_to_hand", out_pose(py, f_from_c)),
        })
    }

    /// The camera pose `base_from_camera` (4, 4) at `q`.
    fn camera_pose<'py>(&self, py: Python<'py>, q: In1<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(out_pose(py, &self.chain.camera_pose(&joints(&q, "q")?).py()?))
    }

    /// `cVe · eJe` (6, dof): eye-in-hand, `J q̇` is the camera twist in the camera frame (the `v` of the
    /// interaction matrices); eye-to-hand, the tip's twist in the camera frame.
    fn camera_jacobian<'py>(&self, py: Python<'py>, q: In1<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints(&q, "q")?;
        let (buf, _) = self.jac_into(&q, JacobianFrame::Tip, true)?;
        out_flat(py, buf, 6, self.chain.dof())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.borrow();
        let args = (me.urdf.clone(), me.chain.base_link().to_string(), me.chain.tip_link().to_string());
        let state = me.camera(py);
        (slf.get_type(), args, state).into_pyobject(py)
    }

    /// Restores the camera mount after unpickling.
    fn __setstate__(&mut self, state: Option<(String, In2<'_>)>) -> PyResult<()> {
        match state {
            None => {
                self.chain.clear_camera();
                Ok(())
            }
            Some((kind, m)) if kind == "eye_in_hand" => self.set_camera(Some(m), None),
            Some((_, m)) => self.set_camera(None, Some(m)),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot({:?}, base_link={:?}, tip_link={:?}, dof={})",
            self.chain.robot_name(),
            self.chain.base_link(),
            self.chain.tip_link(),
            self.chain.dof()
        )
    }
}
