//! A serial kinematic chain built from a URDF: forward kinematics, Jacobians, joint limits and a camera.
//!
//! Like pinocchio's model/data split, a [`Robot`] is the constant description of the robot from a base link
//! to a tip link, built once ([`Robot::from_urdf_str`], [`Robot::from_urdf_file`]); each call of the hot path
//! ([`Robot::fkine`], [`Robot::jacobian_into`]) keeps its intermediate transforms on the stack and writes into
//! caller-owned output, so it allocates nothing.
//!
//! Conventions:
//! - `q` holds one value per degree of freedom (revolute, continuous: radians; prismatic: metres), base to
//!   tip: every movable joint of the chain but the `<mimic>` ones. Kinematics never enforces limits;
//!   [`Robot::integrate`] and [`Robot::clamp_to_limits`] are the helpers that do.
//! - A `<mimic>` joint is not a degree of freedom: `q_mimic = multiplier · q_driver + offset`. With its
//!   driver on the chain it moves with it (its Jacobian column, times the multiplier, adds to the driver's);
//!   with its driver off the chain (or fixed) it is held at `offset`, since a chain model holds every joint
//!   off the chain at zero. A mimic of a mimic follows the end driver. Its own `<limit>` is validated but not
//!   enforced (its motion is its driver's).
//! - Poses are `a_from_b` (ViSP's `aMb`); [`Robot::fkine`] returns `base_from_tip`.
//! - Jacobians are `6 × n`, **linear rows first** (`v`, then `ω`, pinocchio's and ViSP's order), in one of
//!   the frames of [`JacobianFrame`].
//! - Fixed joints (and held mimic joints) are folded into the placement of the next moving joint (or into
//!   [`Robot::tip_offset`]).
//! - A chain without any degree of freedom (only fixed joints, or `base == tip`) is legal: its `fkine` is a
//!   constant pose and its Jacobians are `6 × 0`. The robot loop ([`crate::robot_loop`]) refuses it.
//! - The URDF text is bounded before it is parsed: at most [`MAX_URDF_BYTES`] bytes, elements nested at most
//!   [`MAX_URDF_DEPTH`] levels, no `<!ENTITY>` declarations; nothing in parsing or kinematics recurses, so
//!   a chain of any length is fine.
//!
//! ```
//! use vs_sim::robot::{Robot, JacobianFrame};
//! let panda = Robot::panda_like()?;
//! let q = [0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.7];
//! let mut e_j_e = nalgebra::SMatrix::<f64, 6, 7>::zeros(); // caller-owned, on the stack
//! let base_from_tip = panda.jacobian_into(&q, JacobianFrame::Tip, &mut e_j_e)?;
//! assert!((base_from_tip.translation.vector - panda.fkine(&q)?.translation.vector).norm() < 1e-15);
//! # Ok::<(), vs_sim::Error>(())
//! ```

use crate::error::{Error, Result};
use crate::joint::{Joint, JointType, Mimic};
use crate::sincos;
use crate::urdf::{self, ChainSpec};
pub use crate::urdf::{MAX_URDF_BYTES, MAX_URDF_DEPTH};
use nalgebra::{Dim, Matrix, Matrix6xX, RawStorageMut, Rotation3, Translation3, U6, Unit};
use std::collections::HashMap;
use std::path::Path;
use vs_core::math::{Mat3, Pose, Vec3, Vec6, skew};

/// The shipped UR5e-like arm (6 revolute joints, `base_link` → `tool0`), authored from Universal Robots'
/// published DH parameters (see the header of `data/ur5e_like.urdf`).
pub const UR5E_LIKE_URDF: &str = include_str!("../data/ur5e_like.urdf");

/// The shipped Panda-like arm (7 revolute joints, `panda_link0` → `panda_hand`, also `panda_hand_tcp`),
/// authored from Franka's published modified-DH parameters (see the header of `data/panda_like.urdf`).
pub const PANDA_LIKE_URDF: &str = include_str!("../data/panda_like.urdf");

/// The frame of a [`Robot`] Jacobian. The columns map `q̇` to the tip's twist `(v, ω)`, linear first.
///
/// With `R, p` the rotation and translation of `base_from_tip`: `J_base = diag(R, R) · J_tip` and
/// `J_spatial = [[R, [p]×R], [0, R]] · J_tip` (pinocchio's `ReferenceFrame`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JacobianFrame {
    /// Velocity of the tip origin and angular velocity, both in **base** axes: the textbook "geometric
    /// Jacobian" (pinocchio's `LOCAL_WORLD_ALIGNED`, Robotics Toolbox's `jacob0`).
    #[doc(alias = "LOCAL_WORLD_ALIGNED")]
    Base,
    /// The tip's body twist in **tip** axes (pinocchio's `LOCAL`, ViSP's `eJe`).
    #[doc(alias = "LOCAL")]
    Tip,
    /// The spatial twist in the base frame: `ω` in base axes, `v = v_tip − ω × p_tip` the velocity of the
    /// body point at the base origin (pinocchio's `WORLD`).
    #[doc(alias = "WORLD")]
    Spatial,
}

impl JacobianFrame {
    /// The accepted names, in the order of [`JacobianFrame::name`].
    pub const NAMES: &'static str = "\"base\", \"tip\", \"spatial\"";

    /// Every frame, in the order of [`JacobianFrame::NAMES`].
    pub const ALL: [JacobianFrame; 3] = [JacobianFrame::Base, JacobianFrame::Tip, JacobianFrame::Spatial];

    /// The name: `"base"`, `"tip"` or `"spatial"`.
    pub fn name(&self) -> &'static str {
        match self {
            JacobianFrame::Base => "base",
            JacobianFrame::Tip => "tip",
            JacobianFrame::Spatial => "spatial",
        }
    }
}

impl core::str::FromStr for JacobianFrame {
    type Err = Error;
    /// Parses [`JacobianFrame::name`].
    fn from_str(name: &str) -> Result<Self> {
        match name {
            "base" => Ok(JacobianFrame::Base),
            "tip" => Ok(JacobianFrame::Tip),
            "spatial" => Ok(JacobianFrame::Spatial),
            _ => Err(vs_core::Error::UnknownName { input: "Jacobian frame", accepted: Self::NAMES }.into()),
        }
    }
}

/// Where the camera is: on the tip (eye-in-hand) or fixed in the base frame (eye-to-hand).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CameraMount {
    /// Eye-in-hand: the camera pose in the tip frame, ViSP's `eMc`.
    OnTip {
        /// `tip_from_camera` (`eMc`).
        e_from_c: Pose,
    },
    /// Eye-to-hand: the camera pose in the chain's base frame `f`, ViSP's `fMc`.
    Fixed {
        /// `base_from_camera` (`fMc`).
        f_from_c: Pose,
    },
}

/// The hot path's state: the rows `[R_m0, R_m1, R_m2, t_m]` of a rigid transform `[R | t]` (a row is two
/// SSE2 registers). Rows are picked by index (`u[i & 3]`, hence a fourth row, unused), so a joint's axis
/// costs no branch.
type Rows = [[f64; 4]; 4];
/// A 3-vector, and a 3 × 3 matrix by rows.
type V3 = [f64; 3];
type M3 = [V3; 3];

/// `(i, j, e)` for `e = x, y, z`: cyclic, so that `e_i × e_j = e_e`.
const CYCLIC: [(usize, usize, usize); 3] = [(1, 2, 0), (2, 0, 1), (0, 1, 2)];

/// A rotation `R`, specialised for speed: `u ← R · u` by [`Rot::apply`].
#[derive(Debug, Clone, Copy, PartialEq)]
enum Rot {
    Identity,
    /// `R_e(θ)`, exactly: row and column `e` those of the identity, `[[c, −s], [s, c]]` in rows and columns
    /// `(i, j)`. Two rows of `u` turn ([`turn`]). Never snapped: a URDF `rpy="1.5707963 0 0"` keeps its
    /// `cos θ = 2.7e-8`.
    About {
        i: usize,
        j: usize,
        c: f64,
        s: f64,
    },
    Any(M3),
}

impl Rot {
    fn new(m: &Mat3) -> Self {
        if *m == Mat3::identity() {
            return Rot::Identity;
        }
        for (i, j, e) in CYCLIC {
            let (c, s) = (m[(i, i)], m[(j, i)]);
            let unit = |r: usize, k: usize| if r == k { 1.0 } else { 0.0 };
            let frame_axis = (0..3).all(|k| m[(e, k)] == unit(e, k) && m[(k, e)] == unit(k, e));
            if frame_axis && m[(i, j)] == -s && m[(j, j)] == c {
                return Rot::About { i, j, c, s };
            }
        }
        Rot::Any(core::array::from_fn(|r| core::array::from_fn(|k| m[(r, k)])))
    }

    /// `u ← self · u`.
    #[inline(always)]
    fn apply(&self, u: &mut Rows) {
        match *self {
            Rot::Identity => {}
            Rot::About { i, j, c, s } => turn(u, i, j, c, s),
            Rot::Any(m) => left_mul(u, &m),
        }
    }
}

/// A rigid transform `(R, t)`, specialised for speed ([`Rot`]): `u ← (R, t) · u` by [`Place::apply`].
#[derive(Debug, Clone, Copy, PartialEq)]
struct Place {
    rot: Rot,
    t: V3,
    /// `[0, t_m]`: what the second pair of row `m` gets added ([`Robot::backward_dh`]).
    t_pairs: [[f64; 2]; 3],
}

impl Place {
    fn new(pose: &Pose) -> Self {
        let t: V3 = pose.translation.vector.into();
        Self { rot: Rot::new(pose.rotation.matrix()), t, t_pairs: t.map(|t| [0.0, t]) }
    }

    #[inline(always)]
    fn apply(&self, u: &mut Rows) {
        self.rot.apply(u);
        for (row, t) in u.iter_mut().zip(self.t) {
            row[3] += t;
        }
    }
}

/// How a joint moves its frame, specialised for speed (`q` the joint's value).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Motion {
    /// Rotation about `±e_a` (the common case, `<axis xyz="0 0 1"/>`): rows `i` and `j` turn by `±q`
    /// ([`Kin::sign`]), `(i, j, a)` cyclic.
    Turn { i: usize, j: usize, a: usize },
    /// Rotation about any unit axis `n`: `I + sin q · [n]× + (1 − cos q) · [n]×²` (Rodrigues), `k2 = [n]×²`.
    Rodrigues { n: V3, k2: M3 },
    /// Translation by `q · n`.
    Slide { n: V3 },
}

/// Where a moving joint's value comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Drive {
    /// `q[k]`: the joint is degree of freedom `k`.
    Free(usize),
    /// `multiplier · q[driver] + offset`: a mimic joint of the chain.
    Mimic { driver: usize, multiplier: f64, offset: f64 },
}

/// Per-joint constants of the hot path: the local transform of a moving joint is `placement · motion(q)`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Kin {
    placement: Place,
    motion: Motion,
    drive: Drive,
    /// The Jacobian column the joint's twist goes to: its degree of freedom, or its driver's.
    column: usize,
    /// The factor of the twist there: [`Kin::sign`] times a mimic joint's multiplier.
    scale: f64,
    /// The sign of an axis `±e_a` (`Motion::Turn`), 1 otherwise.
    sign: f64,
}

impl Kin {
    fn new(placement: &Pose, axis: &Unit<Vec3>, joint_type: JointType, drive: Drive) -> Self {
        let n: V3 = axis.into_inner().into();
        let aligned = CYCLIC.into_iter().find(|&(i, j, a)| n[a].abs() == 1.0 && n[i] == 0.0 && n[j] == 0.0);
        let (motion, sign) = match (joint_type, aligned) {
            (JointType::Prismatic, _) => (Motion::Slide { n }, 1.0),
            (_, Some((i, j, a))) => (Motion::Turn { i, j, a }, n[a]),
            (_, None) => {
                let k = skew(axis);
                (Motion::Rodrigues { n, k2: (k * k).transpose().into() }, 1.0)
            }
        };
        let (column, multiplier) = match drive {
            Drive::Free(k) => (k, 1.0),
            Drive::Mimic { driver, multiplier, .. } => (driver, multiplier),
        };
        Self { placement: Place::new(placement), motion, drive, column, scale: sign * multiplier, sign }
    }

    /// The joint's value at `q` (`q` has `dof()` entries, checked by every caller, and every index of a drive
    /// is below it).
    #[inline(always)]
    fn value(&self, q: &[f64]) -> f64 {
        match self.drive {
            Drive::Free(k) => q[k],
            Drive::Mimic { driver, multiplier, offset } => multiplier * q[driver] + offset,
        }
    }
}

/// The motion of a joint at value `q`, as a pose (setup only: a held mimic joint folded into a placement).
fn motion_pose(joint_type: JointType, axis: &Unit<Vec3>, q: f64) -> Pose {
    match joint_type {
        JointType::Prismatic => Pose::from_parts(Translation3::from(axis.into_inner() * q), Rotation3::identity()),
        JointType::Revolute | JointType::Continuous => {
            Pose::from_parts(Translation3::identity(), Rotation3::from_axis_angle(axis, q))
        }
    }
}

/// A link of the chain, with where its frame is: `offset` after the first `after` moving joints.
#[derive(Debug, Clone, PartialEq)]
struct ChainLink {
    name: String,
    after: usize,
    offset: Pose,
}

/// A serial chain from a base link to a tip link of a URDF: the constant model, built once.
///
/// The hot path ([`fkine`](Self::fkine), [`jacobian_into`](Self::jacobian_into)) allocates nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct Robot {
    robot_name: String,
    base_link: String,
    tip_link: String,
    /// The degrees of freedom.
    joints: Vec<Joint>,
    /// The mimic joints that move with a degree of freedom.
    mimics: Vec<Joint>,
    /// The moving joints (degrees of freedom and mimic joints), base to tip.
    kin: Vec<Kin>,
    links: Vec<ChainLink>,
    tip_offset: Pose,
    /// The rows of `tip_offset`, where the hot path starts.
    tip: Rows,
    /// Whether the chain is in modified Denavit–Hartenberg form ([`Robot::backward_dh`]).
    dh: bool,
    camera: Option<CameraMount>,
}

impl Robot {
    /// Builds the chain `base_link → tip_link` from URDF text.
    ///
    /// The chain is found by walking parent links up from the tip, so the file order does not matter and the
    /// base need not be the URDF root. Errors name the offending element: malformed XML, a link declared
    /// twice, a joint naming an undeclared link, a cycle, a base or tip not declared or a tip not below the
    /// base, a `floating`/`planar`/`spherical` joint on the chain, a non-finite `<origin>`, `<axis>` or
    /// `<limit>` number (NaN included; only an omitted URDF ≥ 1.2 bound may be infinite) or a zero axis on the
    /// chain, a revolute or prismatic joint without `<limit>` ([`Error::MissingLimit`]), `upper < lower` or a
    /// negative velocity limit, a `<mimic>` that cannot be followed ([`Error::InvalidMimic`]), placements so
    /// large that the chain's reach overflows; and a text over [`MAX_URDF_BYTES`], nested deeper than
    /// [`MAX_URDF_DEPTH`] or declaring entities ([`Error::MalformedUrdf`]). Meshes are ignored (`package://`
    /// paths are never resolved); a `<mimic>` joint follows its driver (see the [module docs](self)).
    ///
    /// ```
    /// # use vs_sim::robot::Robot;
    /// let ur = Robot::from_urdf_str(vs_sim::robot::UR5E_LIKE_URDF, "base_link", "tool0")?;
    /// assert_eq!(ur.dof(), 6);
    /// assert!(Robot::from_urdf_str(vs_sim::robot::UR5E_LIKE_URDF, "tool0", "base_link").is_err());
    /// # Ok::<(), vs_sim::Error>(())
    /// ```
    pub fn from_urdf_str(urdf: &str, base_link: &str, tip_link: &str) -> Result<Self> {
        Self::from_urdf_text(urdf, "<string>", base_link, tip_link)
    }

    /// [`from_urdf_str`](Self::from_urdf_str) with `origin` naming the text in error messages (the path it was
    /// read from, say; [`read_urdf_file`] reads one).
    pub fn from_urdf_text(urdf: &str, origin: &str, base_link: &str, tip_link: &str) -> Result<Self> {
        urdf::parse_chain(urdf, origin, base_link, tip_link).and_then(Self::from_spec)
    }

    /// Builds the chain `base_link → tip_link` from a URDF file (plain URDF: xacro is not run): the file is
    /// read by [`read_urdf_file`]. See [`from_urdf_str`](Self::from_urdf_str).
    pub fn from_urdf_file(path: impl AsRef<Path>, base_link: &str, tip_link: &str) -> Result<Self> {
        let path = path.as_ref();
        Self::from_urdf_text(&read_urdf_file(path)?, &path.display().to_string(), base_link, tip_link)
    }

    /// The shipped UR5e-like arm, `base_link → tool0` ([`UR5E_LIKE_URDF`]).
    pub fn ur5e_like() -> Result<Self> {
        Self::from_urdf_str(UR5E_LIKE_URDF, "base_link", "tool0")
    }

    /// The shipped Panda-like arm, `panda_link0 → panda_hand` ([`PANDA_LIKE_URDF`]).
    pub fn panda_like() -> Result<Self> {
        Self::from_urdf_str(PANDA_LIKE_URDF, "panda_link0", "panda_hand")
    }

    fn from_spec(spec: ChainSpec) -> Result<Self> {
        // Degrees of freedom first (a mimic joint may come before its driver).
        let mut dof_index = HashMap::new();
        for js in &spec.joints {
            if js.joint_type.is_some() && js.mimic.is_none() {
                dof_index.insert(js.name.clone(), dof_index.len());
            }
        }
        let mut joints = Vec::new();
        let mut mimics = Vec::new();
        let mut kin = Vec::new();
        let mut links = vec![ChainLink { name: spec.base_link.clone(), after: 0, offset: Pose::identity() }];
        let mut pending = Pose::identity();
        let mut parent_link = spec.base_link.clone();
        // Σ‖placement translation‖ bounds ‖t‖ along the chain: if it is finite, every revolute configuration is.
        let mut reach = 0.0_f64;
        for js in spec.joints {
            let drive = match (js.joint_type, &js.mimic) {
                (None, _) => None,
                (Some(_), None) => Some(Drive::Free(joints.len())),
                (Some(_), Some(m)) => dof_index.get(&m.driver).map(|&driver| Drive::Mimic {
                    driver,
                    multiplier: m.multiplier,
                    offset: m.offset,
                }),
            };
            match (js.joint_type, drive) {
                (Some(joint_type), Some(drive)) => {
                    let placement = pending * js.origin;
                    pending = Pose::identity();
                    reach = check_reach(&js.name, &placement, reach)?;
                    kin.push(Kin::new(&placement, &js.axis, joint_type, drive));
                    let joint = Joint {
                        name: js.name,
                        joint_type,
                        parent_link: parent_link.clone(),
                        child_link: js.child.clone(),
                        placement,
                        axis: js.axis,
                        position_limits: js.position_limits,
                        velocity_limit: js.velocity_limit,
                        mimic: js.mimic.map(|m| Mimic { driver: m.driver, multiplier: m.multiplier, offset: m.offset }),
                    };
                    match drive {
                        Drive::Free(_) => joints.push(joint),
                        Drive::Mimic { .. } => mimics.push(joint),
                    }
                }
                (joint_type, _) => {
                    // A fixed joint, or a mimic joint whose driver is not a degree of freedom of the chain (off
                    // the chain, or fixed): held at its offset.
                    pending *= js.origin;
                    if let (Some(joint_type), Some(m)) = (joint_type, &js.mimic) {
                        pending *= motion_pose(joint_type, &js.axis, m.offset);
                    }
                    check_reach(&js.name, &pending, reach)?;
                }
            }
            links.push(ChainLink { name: js.child.clone(), after: kin.len(), offset: pending });
            parent_link = js.child;
        }
        let dh = kin.iter().all(|k| {
            matches!(k.motion, Motion::Turn { a: 2, .. })
                && matches!(k.placement.rot, Rot::Identity | Rot::About { i: 1, j: 2, .. })
        });
        Ok(Self {
            robot_name: spec.robot_name,
            base_link: spec.base_link,
            tip_link: spec.tip_link,
            joints,
            mimics,
            kin,
            links,
            tip_offset: pending,
            tip: rows_of(&pending),
            dh,
            camera: None,
        })
    }

    /// The URDF `<robot name>`.
    pub fn robot_name(&self) -> &str {
        &self.robot_name
    }

    /// The base link: poses and [`JacobianFrame::Base`] Jacobians are expressed in its frame.
    pub fn base_link(&self) -> &str {
        &self.base_link
    }

    /// The tip link: [`fkine`](Self::fkine) gives its pose.
    pub fn tip_link(&self) -> &str {
        &self.tip_link
    }

    /// The number of degrees of freedom `n` (the length of `q`): the movable joints but the mimic ones.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The degrees of freedom, base to tip (column `k` of a Jacobian belongs to `joints()[k]`).
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The mimic joints of the chain that move with a degree of freedom, base to tip (see [`Joint::mimic`]);
    /// mimic joints whose driver is not on the chain are held still and folded like fixed joints.
    pub fn mimic_joints(&self) -> &[Joint] {
        &self.mimics
    }

    /// The names of the degrees of freedom, base to tip.
    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().map(|j| j.name.as_str())
    }

    /// The links of the chain, base to tip (links reached through fixed joints included).
    pub fn link_names(&self) -> impl Iterator<Item = &str> {
        self.links.iter().map(|l| l.name.as_str())
    }

    /// The fixed transform from the last movable joint's child link (or the base) to the tip: the fixed
    /// joints at the end of the chain folded together.
    pub fn tip_offset(&self) -> &Pose {
        &self.tip_offset
    }

    /// Checks a joint vector: `n` entries, all finite.
    #[inline]
    fn check_joint_vector(&self, input: &'static str, x: &[f64]) -> Result<()> {
        if x.len() != self.joints.len() {
            return Err(Error::JointCountMismatch { input, expected: self.joints.len(), got: x.len() });
        }
        // `0 · v` is ±0 for a finite `v` and NaN otherwise: one branch-free sweep, the position only on failure.
        if x.iter().fold(0.0, |acc, v| acc + 0.0 * v) == 0.0 {
            return Ok(());
        }
        match x.iter().position(|v| !v.is_finite()) {
            Some(index) => Err(Error::NonFiniteJointValue { input, index, value: x[index] }),
            None => Ok(()),
        }
    }

    /// The pass from the tip down to the base over `kin`: `u` starts as `last_from_tip` (`last` the child
    /// link of the last joint of `kin`) and ends as `base_from_tip`, each joint left-multiplying it by
    /// `placement · motion(q)`, so that one pass gives the pose and the columns. On the way `u` is
    /// `joint_from_tip = (A, b)`, and `column(kin, v, ω)` gets the joint's twist per unit `q̇` in tip axes
    /// (pinocchio's LOCAL), before [`Kin::scale`]: `Ad(tip_from_joint)` of `(0, n)` (a rotation about `n`)
    /// is `ω = Aᵀ n`, `v = −Aᵀ (b × n)`; of `(n, 0)` (a translation) `v = Aᵀ n` (`Aᵀ x = Σ x_m A_m`, the rows
    /// of `A` weighted).
    #[inline(always)]
    fn backward<F: FnMut(&Kin, &[f64; 4], &[f64; 4])>(&self, q: &[f64], kin: &[Kin], u: Rows, column: F) -> Rows {
        if self.dh { Self::backward_dh(q, kin, u, column) } else { Self::backward_any(q, kin, u, column) }
    }

    /// [`backward`](Self::backward) for any chain: rows picked by index, in memory.
    #[inline(always)]
    fn backward_any(q: &[f64], kin: &[Kin], mut u: Rows, mut column: impl FnMut(&Kin, &[f64; 4], &[f64; 4])) -> Rows {
        // Sines and cosines `LANES` joints at a time, from the tip.
        let mut end = kin.len();
        while end > 0 {
            let start = end.saturating_sub(sincos::LANES);
            let group = &kin[start..end];
            let mut x = [0.0; sincos::LANES];
            for (x, kin) in x.iter_mut().zip(group) {
                *x = kin.value(q);
            }
            let (sin, cos) = sincos::sin_cos(&x);
            for l in (0..group.len()).rev() {
                let (kin, l) = (&group[l], l % sincos::LANES);
                match kin.motion {
                    Motion::Turn { i, j, a } => {
                        turn(&mut u, i, j, cos[l], kin.sign * sin[l]);
                        let (ui, uj) = (u[i & 3], u[j & 3]);
                        // `b × e_a = b_j e_i − b_i e_j`.
                        let v = core::array::from_fn(|k| ui[3] * uj[k] - uj[3] * ui[k]);
                        column(kin, &v, &u[a & 3]);
                    }
                    Motion::Rodrigues { n, k2 } => {
                        let (s, vers) = (sin[l], 1.0 - cos[l]);
                        let k = skew(&Vec3::from(n));
                        let g = core::array::from_fn(|r| {
                            core::array::from_fn(|c| if r == c { 1.0 } else { 0.0 } + s * k[(r, c)] + vers * k2[r][c])
                        });
                        left_mul(&mut u, &g);
                        let b: V3 = core::array::from_fn(|m| u[m][3]);
                        let n_b: V3 = Vec3::from(n).cross(&Vec3::from(b)).into();
                        column(kin, &weighted(&u, &n_b), &weighted(&u, &n));
                    }
                    Motion::Slide { n } => {
                        for (row, n) in u.iter_mut().zip(n) {
                            row[3] += x[l] * n;
                        }
                        column(kin, &weighted(&u, &n), &[0.0; 4]);
                    }
                }
                kin.placement.apply(&mut u);
            }
            end = start;
        }
        u
    }

    /// [`backward`](Self::backward) for a chain in modified Denavit–Hartenberg form (Craig: every moving
    /// joint turns about `±z`, every placement rotation is the identity or about `x`): rows by constant
    /// index, in registers (a row is two pairs). The column is taken in the joint's child frame, before its
    /// turn (the same twist: the turn keeps the axis and the origin): `ω = A_2`, `v = b_0 A_1 − b_1 A_0`.
    #[inline(always)]
    fn backward_dh(q: &[f64], kin: &[Kin], u: Rows, mut column: impl FnMut(&Kin, &[f64; 4], &[f64; 4])) -> Rows {
        type Pair = [f64; 2];
        let turn = |a: [Pair; 2], b: [Pair; 2], c: f64, s: f64| -> ([Pair; 2], [Pair; 2]) {
            let a2 = core::array::from_fn(|h| core::array::from_fn(|k| c * a[h][k] - s * b[h][k]));
            let b2 = core::array::from_fn(|h| core::array::from_fn(|k| s * a[h][k] + c * b[h][k]));
            (a2, b2)
        };
        let mut r: [[Pair; 2]; 3] = core::array::from_fn(|m| [[u[m][0], u[m][1]], [u[m][2], u[m][3]]]);
        let mut end = kin.len();
        while end > 0 {
            let start = end.saturating_sub(sincos::LANES);
            let group = &kin[start..end];
            let mut x = [0.0; sincos::LANES];
            for (x, kin) in x.iter_mut().zip(group) {
                *x = kin.value(q);
            }
            let (sin, cos) = sincos::sin_cos(&x);
            for l in (0..group.len()).rev() {
                let (kin, l) = (&group[l], l % sincos::LANES);
                let (b0, b1) = (r[0][1][1], r[1][1][1]);
                let v = core::array::from_fn(|k| b0 * r[1][k / 2][k % 2] - b1 * r[0][k / 2][k % 2]);
                column(kin, &v, &[r[2][0][0], r[2][0][1], r[2][1][0], r[2][1][1]]);
                (r[0], r[1]) = turn(r[0], r[1], cos[l], kin.sign * sin[l]);
                if let Rot::About { c, s, .. } = kin.placement.rot {
                    (r[1], r[2]) = turn(r[1], r[2], c, s);
                }
                for (row, t) in r.iter_mut().zip(&kin.placement.t_pairs) {
                    row[1] = [row[1][0] + t[0], row[1][1] + t[1]];
                }
            }
            end = start;
        }
        core::array::from_fn(|m| if m < 3 { [r[m][0][0], r[m][0][1], r[m][1][0], r[m][1][1]] } else { [0.0; 4] })
    }

    /// Forward kinematics: `base_from_tip` at `q` (URDF: each joint moves its child link by
    /// `origin · motion(q)`). Allocation-free.
    ///
    /// Errors: `q.len() != dof()` ([`Error::JointCountMismatch`]), a non-finite entry
    /// ([`Error::NonFiniteJointValue`]). Limits are not enforced.
    pub fn fkine(&self, q: &[f64]) -> Result<Pose> {
        self.check_joint_vector("q", q)?;
        Ok(pose_of(&self.backward(q, &self.kin, self.tip, |_, _, _| {})))
    }

    /// The pose `base_from_link` of any link of the chain (see [`link_names`](Self::link_names)) at `q`.
    ///
    /// Errors: as [`fkine`](Self::fkine), and [`Error::LinkNotOnChain`].
    pub fn link_pose(&self, q: &[f64], link: &str) -> Result<Pose> {
        self.check_joint_vector("q", q)?;
        let l = self.links.iter().find(|l| l.name == link).ok_or_else(|| Error::LinkNotOnChain {
            link: link.to_owned(),
            base: self.base_link.clone(),
            tip: self.tip_link.clone(),
        })?;
        Ok(pose_of(&self.backward(q, &self.kin[..l.after], rows_of(&l.offset), |_, _, _| {})))
    }

    /// The `6 × n` Jacobian of the tip in `frame`, written into `out` (any `6 × n` nalgebra matrix or view:
    /// `SMatrix<f64, 6, N>` on the stack, a reused `Matrix6xX`, a view of a `[[f64; 6]]` buffer…); returns
    /// `base_from_tip` (forward kinematics comes for free). Allocation-free.
    ///
    /// Rows 0–2 are the linear velocity, rows 3–5 the angular velocity; column `k` is joint `k`. For a
    /// revolute joint with unit axis `z_k` through `o_k` (base frame) the [`JacobianFrame::Base`] column is
    /// `(z_k × (p_tip − o_k), z_k)`, for a prismatic one `(z_k, 0)` (Siciliano et al., *Robotics*, §3.1);
    /// a mimic joint's column, times its multiplier, is added to its driver's (the chain rule). The columns
    /// are computed in the tip frame, in the one pass that gives the pose (see `backward`), then rotated.
    ///
    /// Errors: as [`fkine`](Self::fkine), and [`Error::JointCountMismatch`] if `out` has not `n` columns.
    pub fn jacobian_into<C: Dim, S: RawStorageMut<f64, U6, C>>(
        &self,
        q: &[f64],
        frame: JacobianFrame,
        out: &mut Matrix<f64, U6, C, S>,
    ) -> Result<Pose> {
        self.check_joint_vector("q", q)?;
        let n = self.joints.len();
        if out.ncols() != n {
            return Err(Error::JointCountMismatch { input: "jacobian columns", expected: n, got: out.ncols() });
        }
        // A mimic joint adds to its driver's column.
        let add = !self.mimics.is_empty();
        if add {
            out.fill(0.0);
        }
        let u = self.backward(q, &self.kin, self.tip, |kin, v, w| {
            let k = kin.column;
            let scaled = |x: &[f64; 4]| -> [f64; 4] { core::array::from_fn(|i| kin.scale * x[i]) };
            let (v, w) = if kin.scale == 1.0 { (*v, *w) } else { (scaled(v), scaled(w)) };
            for i in 0..3 {
                if add {
                    out[(i, k)] += v[i];
                    out[(i + 3, k)] += w[i];
                } else {
                    out[(i, k)] = v[i];
                    out[(i + 3, k)] = w[i];
                }
            }
        });
        if frame != JacobianFrame::Tip {
            rotate_columns(out, &u, frame == JacobianFrame::Spatial);
        }
        Ok(pose_of(&u))
    }

    /// [`jacobian_into`](Self::jacobian_into) into a new `6 × n` matrix (allocates; for setup code and tests).
    pub fn jacobian(&self, q: &[f64], frame: JacobianFrame) -> Result<(Pose, Matrix6xX<f64>)> {
        let mut j = Matrix6xX::zeros(self.joints.len());
        let pose = self.jacobian_into(q, frame, &mut j)?;
        Ok((pose, j))
    }

    // ---------------------------------------------------------------- joint limits

    /// Whether every revolute and prismatic joint is within its position limits (continuous joints always
    /// are). Errors on a wrong-sized or non-finite `q`.
    pub fn within_limits(&self, q: &[f64]) -> Result<bool> {
        self.check_joint_vector("q", q)?;
        Ok(self.joints.iter().zip(q).all(|(j, &x)| j.position_limits.is_none_or(|l| l.contains(x))))
    }

    /// Moves every revolute and prismatic joint into its position limits (continuous joints are untouched).
    pub fn clamp_to_limits(&self, q: &mut [f64]) -> Result<()> {
        self.check_joint_vector("q", q)?;
        for (j, x) in self.joints.iter().zip(q.iter_mut()) {
            if let Some(l) = j.position_limits {
                *x = l.clamp(*x);
            }
        }
        Ok(())
    }

    /// The largest `s ∈ (0, 1]` with `|s q̇_k| ≤ v_k` for every joint with a velocity limit.
    fn velocity_scale(&self, qdot: &[f64]) -> f64 {
        self.joints.iter().zip(qdot).fold(1.0_f64, |s, (j, &v)| match j.velocity_limit {
            Some(vmax) if v.abs() > vmax => s.min(vmax / v.abs()),
            _ => s,
        })
    }

    /// Scales `qdot` by one factor so that every joint respects its velocity limit, keeping the direction of
    /// the motion (as ViSP's `vpRobot::saturateVelocities`); returns the factor (1 if nothing was saturated).
    pub fn saturate_velocity(&self, qdot: &mut [f64]) -> Result<f64> {
        self.check_joint_vector("qdot", qdot)?;
        let s = self.velocity_scale(qdot);
        if s < 1.0 {
            qdot.iter_mut().for_each(|v| *v *= s);
        }
        Ok(s)
    }

    /// One Euler step `q ← clamp(q + s · q̇ · dt)` that respects the limits: `q̇` is first scaled by the
    /// factor `s` of [`saturate_velocity`](Self::saturate_velocity) (returned), then revolute and prismatic
    /// joints are clamped to their position limits. Continuous joints are not wrapped.
    ///
    /// Errors: wrong-sized or non-finite `q`/`qdot`; `dt` negative or not finite
    /// ([`vs_core::Error::OutOfRange`]); a step that overflows an unbounded joint
    /// ([`Error::NonFiniteJointValue`] on `"q + s·qdot·dt"`, `q` left unchanged).
    pub fn integrate(&self, q: &mut [f64], qdot: &[f64], dt: f64) -> Result<f64> {
        self.check_joint_vector("q", q)?;
        self.check_joint_vector("qdot", qdot)?;
        if !(dt.is_finite() && dt >= 0.0) {
            return Err(vs_core::Error::OutOfRange { input: "dt", why: "must be finite and ≥ 0", value: dt }.into());
        }
        let s = self.velocity_scale(qdot);
        let step = |j: &Joint, x: f64, v: f64| {
            let next = x + s * v * dt;
            match j.position_limits {
                Some(l) => l.clamp(next),
                None => next,
            }
        };
        let mut overflow = self.joints.iter().zip(q.iter()).zip(qdot).map(|((j, &x), &v)| step(j, x, v)).enumerate();
        if let Some((index, value)) = overflow.find(|(_, x)| !x.is_finite()) {
            return Err(Error::NonFiniteJointValue { input: "q + s·qdot·dt", index, value });
        }
        for ((j, x), &v) in self.joints.iter().zip(q.iter_mut()).zip(qdot) {
            *x = step(j, *x, v);
        }
        Ok(s)
    }

    // ---------------------------------------------------------------- camera

    /// Mounts a camera (replacing any previous one). The pose must be rigid (finite, a rotation block);
    /// otherwise [`Error::Core`] names `eMc` or `fMc`.
    pub fn set_camera(&mut self, mount: CameraMount) -> Result<()> {
        let (input, pose) = match &mount {
            CameraMount::OnTip { e_from_c } => ("eMc", e_from_c),
            CameraMount::Fixed { f_from_c } => ("fMc", f_from_c),
        };
        vs_core::math::pose_from_matrix(input, &pose.to_homogeneous())?;
        self.camera = Some(mount);
        Ok(())
    }

    /// [`set_camera`](Self::set_camera) in builder style.
    pub fn with_camera(mut self, mount: CameraMount) -> Result<Self> {
        self.set_camera(mount)?;
        Ok(self)
    }

    /// Removes the camera.
    pub fn clear_camera(&mut self) {
        self.camera = None;
    }

    /// The mounted camera, if any.
    pub fn camera(&self) -> Option<&CameraMount> {
        self.camera.as_ref()
    }

    fn mount(&self) -> Result<&CameraMount> {
        self.camera.as_ref().ok_or(Error::NoCamera)
    }

    /// The camera pose `base_from_camera` at `q`: `fMe(q) · eMc` on the tip, `fMc` when fixed.
    pub fn camera_pose(&self, q: &[f64]) -> Result<Pose> {
        match *self.mount()? {
            CameraMount::OnTip { e_from_c } => Ok(self.fkine(q)? * e_from_c),
            CameraMount::Fixed { f_from_c } => {
                self.check_joint_vector("q", q)?;
                Ok(f_from_c)
            }
        }
    }

    /// `cVe · eJe`: the tip Jacobian ([`JacobianFrame::Tip`]) mapped by the velocity twist transform of
    /// `c_from_e`, written into `out`; returns `base_from_camera`. Allocation-free.
    ///
    /// Eye-in-hand (`c_from_e = eMc⁻¹`), `out · q̇` is the camera twist `(v, ω)` in the camera frame, the
    /// velocity a feature's interaction matrix takes. Eye-to-hand (`c_from_e = fMc⁻¹ · fMe(q)`), it is the
    /// tip's twist expressed in the camera frame (ViSP's `cVf · fVe · eJe`).
    pub fn camera_jacobian_into<C: Dim, S: RawStorageMut<f64, U6, C>>(
        &self,
        q: &[f64],
        out: &mut Matrix<f64, U6, C, S>,
    ) -> Result<Pose> {
        let mount = *self.mount()?;
        let base_from_tip = self.jacobian_into(q, JacobianFrame::Tip, out)?;
        let (c_from_e, base_from_c) = match mount {
            CameraMount::OnTip { e_from_c } => (e_from_c.inverse(), base_from_tip * e_from_c),
            CameraMount::Fixed { f_from_c } => (f_from_c.inverse() * base_from_tip, f_from_c),
        };
        let r = c_from_e.rotation.matrix();
        let p = c_from_e.translation.vector;
        for mut col in out.column_iter_mut() {
            let w = r * Vec3::new(col[3], col[4], col[5]);
            let v = r * Vec3::new(col[0], col[1], col[2]) + p.cross(&w);
            col.copy_from(&Vec6::new(v.x, v.y, v.z, w.x, w.y, w.z));
        }
        Ok(base_from_c)
    }
}

/// Reads a URDF file, never past [`MAX_URDF_BYTES`] (a larger file, or an endless one such as `/dev/zero`,
/// fails at once with [`Error::MalformedUrdf`]); [`Error::Io`] if it cannot be read or is not UTF-8.
pub fn read_urdf_file(path: impl AsRef<Path>) -> Result<String> {
    urdf::read_file(path.as_ref())
}

/// Checks that a folded placement is finite and that the chain's reach (Σ of the L1 norms of the placement
/// translations, a bound of ‖t‖ along the chain whatever the rotations) stays finite; returns the new reach.
fn check_reach(joint: &str, placement: &Pose, reach: f64) -> Result<f64> {
    let t = placement.translation.vector;
    let total = reach + t.iter().map(|v| v.abs()).sum::<f64>();
    if total.is_finite() {
        Ok(total)
    } else {
        let value = t.iter().copied().find(|v| !v.is_finite()).unwrap_or(total);
        Err(Error::NonFiniteValue {
            element: format!("joint `{joint}` <origin xyz> (with the placements before it along the chain)"),
            value,
        })
    }
}

/// `J ← diag(R, R) · J` for `(R, p)` the rows of `u` (tip-frame columns to base axes), and then if `spatial`
/// `v ← v + p × ω`; two columns at a time (a lane each).
#[inline(never)]
fn rotate_columns<C: Dim, S: RawStorageMut<f64, U6, C>>(out: &mut Matrix<f64, U6, C, S>, u: &Rows, spatial: bool) {
    #[inline(always)]
    fn lanes<const L: usize>(x: [[f64; L]; 6], u: &Rows, spatial: bool) -> [[f64; L]; 6] {
        let rot = |o: usize| -> [[f64; L]; 3] {
            core::array::from_fn(|m| {
                core::array::from_fn(|h| u[m][0] * x[o][h] + u[m][1] * x[o + 1][h] + u[m][2] * x[o + 2][h])
            })
        };
        let (mut v, w) = (rot(0), rot(3));
        if spatial {
            v = core::array::from_fn(|i| {
                let (a, b) = ((i + 1) % 3, (i + 2) % 3);
                core::array::from_fn(|h| v[i][h] + (u[a][3] * w[b][h] - u[b][3] * w[a][h]))
            });
        }
        [v[0], v[1], v[2], w[0], w[1], w[2]]
    }
    let n = out.ncols();
    let mut k = 0;
    while k + 1 < n {
        let x = lanes::<2>(core::array::from_fn(|i| [out[(i, k)], out[(i, k + 1)]]), u, spatial);
        for (i, x) in x.iter().enumerate() {
            (out[(i, k)], out[(i, k + 1)]) = (x[0], x[1]);
        }
        k += 2;
    }
    if k < n {
        let x = lanes::<1>(core::array::from_fn(|i| [out[(i, k)]]), u, spatial);
        for (i, x) in x.iter().enumerate() {
            out[(i, k)] = x[0];
        }
    }
}

/// The rows of `pose`.
fn rows_of(pose: &Pose) -> Rows {
    let (r, t) = (pose.rotation.matrix(), &pose.translation.vector);
    core::array::from_fn(|m| if m < 3 { [r[(m, 0)], r[(m, 1)], r[(m, 2)], t[m]] } else { [0.0; 4] })
}

/// The pose of `u`.
fn pose_of(u: &Rows) -> Pose {
    let r = Mat3::from_fn(|m, k| u[m][k]);
    Pose::from_parts(Translation3::new(u[0][3], u[1][3], u[2][3]), Rotation3::from_matrix_unchecked(r))
}

/// `u ← R_e(θ) · u` for the rotation about the frame axis `e`, `(i, j, e)` cyclic: rows `i` and `j` turn,
/// `u_i ← cos θ · u_i − sin θ · u_j`, `u_j ← sin θ · u_i + cos θ · u_j`.
#[inline(always)]
fn turn(u: &mut Rows, i: usize, j: usize, c: f64, s: f64) {
    let (a, b) = (u[i & 3], u[j & 3]);
    u[i & 3] = core::array::from_fn(|k| c * a[k] - s * b[k]);
    u[j & 3] = core::array::from_fn(|k| s * a[k] + c * b[k]);
}

/// `u ← m · u`.
#[inline(always)]
fn left_mul(u: &mut Rows, m: &M3) {
    let v = *u;
    for (row, m) in u.iter_mut().zip(m) {
        *row = core::array::from_fn(|k| m[0] * v[0][k] + m[1] * v[1][k] + m[2] * v[2][k]);
    }
}

/// `Σ x_m u_m` over the first three lanes of the rows of `u` (`Aᵀ x` for the rotation `A` of `u`).
#[inline(always)]
fn weighted(u: &Rows, x: &V3) -> [f64; 4] {
    core::array::from_fn(|k| x[0] * u[0][k] + x[1] * u[1][k] + x[2] * u[2][k])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Modified Denavit–Hartenberg form, with an axis `−z`, a mimic joint and a continuous joint.
    const DH: &str = r#"<robot name="dh">
      <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="tip"/>
      <joint name="a" type="revolute"><parent link="base"/><child link="l1"/>
        <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1"/></joint>
      <joint name="b" type="revolute"><parent link="l1"/><child link="l2"/>
        <origin xyz="0.1 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 -1"/><limit lower="-3" upper="3" velocity="1"/></joint>
      <joint name="c" type="revolute"><parent link="l2"/><child link="l3"/>
        <origin xyz="0 -0.2 0.05" rpy="-0.7 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1"/>
        <mimic joint="a" multiplier="-0.5" offset="0.3"/></joint>
      <joint name="d" type="continuous"><parent link="l3"/><child link="l4"/>
        <origin xyz="0.05 0.1 0.2" rpy="1.5707963 0 0"/><axis xyz="0 0 1"/></joint>
      <joint name="t" type="fixed"><parent link="l4"/><child link="tip"/><origin xyz="0 0 0.1" rpy="0.1 0.2 0.3"/></joint>
    </robot>"#;

    fn pose_error(a: &Pose, b: &Pose) -> f64 {
        (a.to_homogeneous() - b.to_homogeneous()).amax()
    }

    #[test]
    fn every_frame_parses_from_its_name_in_the_order_of_names() {
        let names: Vec<String> = JacobianFrame::ALL.iter().map(|f| format!("{:?}", f.name())).collect();
        assert_eq!(names.join(", "), JacobianFrame::NAMES);
        for f in JacobianFrame::ALL {
            assert_eq!(f.name().parse::<JacobianFrame>().unwrap(), f);
        }
        assert!("world".parse::<JacobianFrame>().is_err());
    }

    #[test]
    fn the_dh_pass_agrees_with_the_generic_one() {
        for (urdf, base, tip) in [(DH, "base", "tip"), (PANDA_LIKE_URDF, "panda_link0", "panda_hand")] {
            let dh = Robot::from_urdf_str(urdf, base, tip).unwrap();
            assert!(dh.dh, "{base} → {tip} is in DH form");
            let any = Robot { dh: false, ..dh.clone() };
            let n = dh.dof();
            for s in 0..50 {
                let q: Vec<f64> = (0..n).map(|k| ((s * 7 + k * 3) % 17) as f64 * 0.37 - 3.0).collect();
                assert!(pose_error(&dh.fkine(&q).unwrap(), &any.fkine(&q).unwrap()) < 1e-15);
                for link in dh.link_names().map(str::to_owned).collect::<Vec<_>>() {
                    let e = pose_error(&dh.link_pose(&q, &link).unwrap(), &any.link_pose(&q, &link).unwrap());
                    assert!(e < 1e-15, "{link}: {e:e}");
                }
                for frame in JacobianFrame::ALL {
                    let ((p_dh, j_dh), (p_any, j_any)) =
                        (dh.jacobian(&q, frame).unwrap(), any.jacobian(&q, frame).unwrap());
                    assert!(pose_error(&p_dh, &p_any) < 1e-15);
                    assert!((j_dh - j_any).amax() < 1e-15, "{frame:?} at {q:?}");
                }
            }
        }
        assert!(Robot::ur5e_like().unwrap().dh);
        let about_y = Robot::from_urdf_str(&DH.replace(r#"xyz="0 0 -1""#, r#"xyz="0 1 0""#), "base", "tip").unwrap();
        assert!(!about_y.dh, "an axis y is not DH form");
    }
}
