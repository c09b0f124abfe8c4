//! `visual_servoing.Robot`: a serial chain of a URDF (vs_sim::Robot) — forward kinematics, Jacobians, limits
//! and a camera mount.
//!
//! The Python object is frozen: it holds the model behind an `Arc`, and the one mutation (the camera mount)
//! swaps in a changed copy. A run that released the GIL works on the snapshot it took, so changing the robot
//! from another thread meanwhile neither fails ("Already borrowed") nor changes that run.
#![warn(clippy::indexing_slicing, clippy::arithmetic_side_effects)]

use crate::conv::{In1, In2, SmallIn1, out_buffer, out_flat, out_pose, pose as read_pose, vec_any};
use crate::errors::{IntoPyResult, internal, to_py};
use nalgebra::{Dim, Matrix, Matrix6xX, MatrixViewMut6xX, RawStorageMut, U6};
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyString, PyTuple};
use std::sync::{Arc, Mutex, PoisonError};
use vs_sim::robot::{PANDA_LIKE_URDF, UR5E_LIKE_URDF};
use vs_sim::{CameraMount, JacobianFrame, JointType, Robot};

/// A serial chain from `base_link` to `tip_link` of a URDF robot. Poses are `base_from_tip` (4, 4);
/// Jacobians (6, dof) have the linear rows first.
#[pyclass(module = "visual_servoing", name = "Robot", frozen)]
#[derive(Debug)]
pub struct PyRobot {
    /// The model; replaced (never changed in place while shared) by `set_camera`.
    model: Mutex<Arc<Robot>>,
    urdf: String,
}

/// A Jacobian frame argument, by name. A name Python interned (a literal such as `"tip"`) is recognised by
/// identity, without reading its text; any other string is parsed by Rust, whose error it raises.
struct FrameName(JacobianFrame);

impl<'a, 'py> FromPyObject<'a, 'py> for FrameName {
    type Error = PyErr;

    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        static INTERNED: PyOnceLock<[Py<PyString>; 3]> = PyOnceLock::new();
        let py = ob.py();
        let names = INTERNED.get_or_init(py, || JacobianFrame::ALL.map(|f| PyString::intern(py, f.name()).unbind()));
        if let Some(&f) = names.iter().zip(&JacobianFrame::ALL).find_map(|(n, f)| ob.is(n).then_some(f)) {
            return Ok(Self(f));
        }
        Ok(Self(ob.cast::<PyString>()?.to_cow()?.parse().py()?))
    }
}

/// Reads the joint vector argument `name`.
fn joints(q: &In1<'_>, name: &str) -> PyResult<Vec<f64>> {
    vec_any(q, name)
}

/// The tip Jacobian in `frame`, or the camera Jacobian, into `out`.
fn jacobian_into<C: Dim, S: RawStorageMut<f64, U6, C>>(
    chain: &Robot,
    q: &[f64],
    frame: JacobianFrame,
    camera: bool,
    out: &mut Matrix<f64, U6, C, S>,
) -> PyResult<()> {
    if camera {
        chain.camera_jacobian_into(q, out).py()?;
    } else {
        chain.jacobian_into(q, frame, out).py()?;
    }
    Ok(())
}

impl PyRobot {
    fn new_model(chain: Robot, urdf: String) -> Self {
        Self { model: Mutex::new(Arc::new(chain)), urdf }
    }

    fn build(urdf: String, base_link: &str, tip_link: &str) -> PyResult<Self> {
        let chain = Robot::from_urdf_str(&urdf, base_link, tip_link).py()?;
        Ok(Self::new_model(chain, urdf))
    }

    /// The model as it is now: a snapshot that later `set_camera` calls do not change.
    pub(crate) fn chain(&self) -> Arc<Robot> {
        // The lock is only held to clone or swap the `Arc`, which cannot panic: a poisoned lock is still sound.
        Arc::clone(&self.model.lock().unwrap_or_else(PoisonError::into_inner))
    }

    /// Applies `change` to the model: in place if no run holds it, else on a copy that replaces it.
    fn change(&self, change: impl FnOnce(&mut Robot) -> vs_sim::Result<()>) -> PyResult<()> {
        let mut model = self.model.lock().unwrap_or_else(PoisonError::into_inner);
        change(Arc::make_mut(&mut model)).py()
    }

    /// The (6, dof) Jacobian (the tip's in frame `f`, or the camera's) at `q`, written into `out` when it is
    /// given (a C-contiguous writeable float64 (6, dof) array, returned), else into a new array.
    fn jacobian_out<'py>(
        &self,
        py: Python<'py>,
        q: &SmallIn1<'py>,
        f: JacobianFrame,
        camera: bool,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = q.slice("q")?;
        let chain = self.chain();
        let n = chain.dof();
        match out {
            Some(out) => {
                let mut w = out_buffer(out, "out", 6, n)?;
                fill(&chain, &q, f, camera, w.as_slice_mut().map_err(internal)?)?;
                Ok(Bound::clone(&w))
            }
            None => {
                let a = PyArray2::<f64>::zeros(py, [6, n], false);
                // SAFETY: `a` was created above and has not been shared: nothing else can read or write its
                // data while this slice lives (numpy's borrow flags would only check that, at a cost per call).
                #[allow(unsafe_code)]
                let buf = unsafe { a.as_slice_mut() }.map_err(internal)?;
                fill(&chain, &q, f, camera, buf)?;
                Ok(a)
            }
        }
    }
}

/// The (6, dof) Jacobian into `buf`, row-major (`6 · dof` entries).
fn fill(chain: &Robot, q: &[f64], f: JacobianFrame, camera: bool, buf: &mut [f64]) -> PyResult<()> {
    let n = chain.dof();
    if n == 0 {
        // nalgebra's strided view needs a non-empty buffer; a 6 × 0 matrix checks `q` the same way.
        jacobian_into(chain, q, f, camera, &mut Matrix6xX::zeros(0))
    } else if buf.len() == n.saturating_mul(6) {
        // A row-major (6, n) view of the buffer: element (i, j) at i·n + j.
        jacobian_into(chain, q, f, camera, &mut MatrixViewMut6xX::from_slice_with_strides_mut(buf, n, n, 1))
    } else {
        Err(internal(format!("a buffer of {} for a (6, {n}) Jacobian", buf.len())))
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
        // Read once (bounded by MAX_URDF_BYTES): the text kept for pickling is the text of the model.
        let urdf = vs_sim::robot::read_urdf_file(&path).py()?;
        let chain = Robot::from_urdf_text(&urdf, &path.display().to_string(), base_link, tip_link).py()?;
        Ok(Self::new_model(chain, urdf))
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

    /// Number of degrees of freedom (movable joints but the mimic ones).
    #[getter]
    fn dof(&self) -> usize {
        self.chain().dof()
    }
    /// Names of the degrees of freedom, base to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.chain().joint_names().map(str::to_string).collect()
    }
    /// Types of the degrees of freedom (`"revolute"`, `"continuous"`, `"prismatic"`).
    #[getter]
    fn joint_types(&self) -> Vec<&'static str> {
        self.chain()
            .joints()
            .iter()
            .map(|j| match j.joint_type() {
                JointType::Revolute => "revolute",
                JointType::Continuous => "continuous",
                JointType::Prismatic => "prismatic",
            })
            .collect()
    }
    /// The mimic joints of the chain that move with a degree of freedom, base to tip:
    /// `(name, driver, multiplier, offset)` with `q = multiplier · q[driver] + offset`.
    #[getter]
    fn mimic_joints(&self) -> Vec<(String, String, f64, f64)> {
        let chain = self.chain();
        chain
            .mimic_joints()
            .iter()
            .filter_map(|j| j.mimic().map(|m| (j.name().to_owned(), m.driver().to_owned(), m.multiplier(), m.offset())))
            .collect()
    }
    /// Links of the chain, base to tip.
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.chain().link_names().map(str::to_string).collect()
    }
    #[getter]
    fn base_link(&self) -> String {
        self.chain().base_link().to_owned()
    }
    #[getter]
    fn tip_link(&self) -> String {
        self.chain().tip_link().to_owned()
    }
    /// The URDF `<robot name>`.
    #[getter]
    fn name(&self) -> String {
        self.chain().robot_name().to_owned()
    }
    /// The URDF text the robot was built from.
    #[getter]
    fn urdf(&self) -> &str {
        &self.urdf
    }
    /// Position limits (dof, 2) `[lower, upper]` (±inf for continuous joints).
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let chain = self.chain();
        let j = chain.joints();
        let v: Vec<f64> = j
            .iter()
            .flat_map(|j| j.position_limits().map_or([f64::NEG_INFINITY, f64::INFINITY], |l| [l.lower, l.upper]))
            .collect();
        out_flat(py, v, j.len(), 2)
    }
    /// Velocity limits (dof,) (inf where the URDF gives none).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.chain().joints().iter().map(|j| j.velocity_limit().unwrap_or(f64::INFINITY)).collect();
        PyArray1::from_vec(py, v)
    }

    /// Forward kinematics `base_from_tip` (4, 4) at `q` (dof,).
    fn fkine<'py>(&self, py: Python<'py>, q: In1<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints(&q, "q")?;
        Ok(out_pose(py, &self.chain().fkine(&q).py()?))
    }

    /// The pose `base_from_link` (4, 4) of any link of the chain at `q`.
    fn link_pose<'py>(&self, py: Python<'py>, q: In1<'py>, link: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let q = joints(&q, "q")?;
        Ok(out_pose(py, &self.chain().link_pose(&q, link).py()?))
    }

    /// The (6, dof) Jacobian of the tip: `frame="base"` (tip origin's velocity and ω in base axes, the
    /// geometric Jacobian), `"tip"` (body twist in tip axes, ViSP's eJe) or `"spatial"`; linear rows first.
    ///
    /// `out`: a C-contiguous writeable float64 (6, dof) array to write the Jacobian into; it is returned.
    #[pyo3(
        signature = (q, frame = FrameName(JacobianFrame::Base), out = None),
        text_signature = "($self, q, frame=\"base\", out=None)"
    )]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        q: SmallIn1<'py>,
        frame: FrameName,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.jacobian_out(py, &q, frame.0, false, out)
    }

    /// Whether every joint is within its position limits.
    fn within_limits(&self, q: In1<'_>) -> PyResult<bool> {
        self.chain().within_limits(&joints(&q, "q")?).py()
    }

    /// `q` moved into the position limits.
    fn clamp<'py>(&self, py: Python<'py>, q: In1<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut q = joints(&q, "q")?;
        self.chain().clamp_to_limits(&mut q).py()?;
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
        let s = self.chain().integrate(&mut q, &joints(&qdot, "qdot")?, dt).py()?;
        Ok((PyArray1::from_vec(py, q), s))
    }

    /// Mounts a camera: `eMc` (4, 4) on the tip (eye-in-hand) or `fMc` fixed in the base frame
    /// (eye-to-hand); exactly one. `None` for both removes it. A run already going on (another thread) keeps
    /// the mount it started with.
    #[pyo3(signature = (eMc = None, fMc = None))]
    #[allow(non_snake_case)]
    fn set_camera(&self, eMc: Option<In2<'_>>, fMc: Option<In2<'_>>) -> PyResult<()> {
        let mount = match (eMc, fMc) {
            (Some(e), None) => Some(CameraMount::OnTip { e_from_c: read_pose(&e, "eMc")? }),
            (None, Some(f)) => Some(CameraMount::Fixed { f_from_c: read_pose(&f, "fMc")? }),
            (None, None) => None,
            (Some(_), Some(_)) => return Err(to_py("give eMc (eye-in-hand) or fMc (eye-to-hand), not both")),
        };
        self.change(|chain| match mount {
            Some(mount) => chain.set_camera(mount),
            None => {
                chain.clear_camera();
                Ok(())
            }
        })
    }

    /// `"eye_in_hand"`, `"eye_to_hand"` or None, and the mount pose (eMc or fMc).
    #[getter]
    fn camera<'py>(&self, py: Python<'py>) -> Option<(&'static str, Bound<'py, PyArray2<f64>>)> {
        let chain = self.chain();
        chain.camera().map(|m| match m {
            CameraMount::OnTip { e_from_c } => ("eye_in_hand", out_pose(py, e_from_c)),
            CameraMount::Fixed { f_from_c } => ("eye_to_hand", out_pose(py, f_from_c)),
        })
    }

    /// The camera pose `base_from_camera` (4, 4) at `q`.
    fn camera_pose<'py>(&self, py: Python<'py>, q: In1<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(out_pose(py, &self.chain().camera_pose(&joints(&q, "q")?).py()?))
    }

    /// `cVe · eJe` (6, dof): eye-in-hand, `J q̇` is the camera twist in the camera frame (the `v` of the
    /// interaction matrices); eye-to-hand, the tip's twist in the camera frame. `out` as for `jacobian`.
    #[pyo3(signature = (q, out = None))]
    fn camera_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: SmallIn1<'py>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.jacobian_out(py, &q, JacobianFrame::Tip, true, out)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let me = slf.get();
        let args = (me.urdf.clone(), me.base_link(), me.tip_link());
        let state = me.camera(py);
        (slf.get_type(), args, state).into_pyobject(py)
    }

    /// Restores the camera mount after unpickling.
    fn __setstate__(&self, state: Option<(String, In2<'_>)>) -> PyResult<()> {
        match state {
            None => self.set_camera(None, None),
            Some((kind, m)) if kind == "eye_in_hand" => self.set_camera(Some(m), None),
            Some((_, m)) => self.set_camera(None, Some(m)),
        }
    }

    fn __repr__(&self) -> String {
        let chain = self.chain();
        format!(
            "Robot({:?}, base_link={:?}, tip_link={:?}, dof={})",
            chain.robot_name(),
            chain.base_link(),
            chain.tip_link(),
            chain.dof()
        )
    }
}
