//! The joint description shared by the URDF parser and the chain: a movable [`Joint`], its [`JointType`],
//! its [`PositionLimits`] and, for a joint that follows another, its [`Mimic`] (URDF `<joint>`,
//! <http://wiki.ros.org/urdf/XML/joint>).
//!
//! `urdf` produces these, `chain` consumes them; neither needs the other for them.

use nalgebra::Unit;
use vs_core::math::{Pose, Vec3};

/// The type of a movable joint (URDF `<joint type>`, <http://wiki.ros.org/urdf/XML/joint>).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointType {
    /// A hinge with position limits; `q` in radians.
    Revolute,
    /// A hinge without position limits (any `<limit lower/upper>` is ignored); `q` in radians, never wrapped.
    Continuous,
    /// A slider along the axis; `q` in metres.
    Prismatic,
}

/// Position limits `lower ≤ q ≤ upper` as written in the URDF `<limit>` (an omitted bound of a URDF ≥ 1.2
/// file is infinite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionLimits {
    /// Lower bound (rad or m).
    pub lower: f64,
    /// Upper bound (rad or m).
    pub upper: f64,
}

impl PositionLimits {
    /// Whether `lower ≤ x ≤ upper`.
    #[inline]
    pub fn contains(&self, x: f64) -> bool {
        self.lower <= x && x <= self.upper
    }

    /// `x` moved into `[lower, upper]` (never panics, unlike `f64::clamp`, even if the bounds were edited
    /// into disorder).
    #[inline]
    pub fn clamp(&self, x: f64) -> f64 {
        x.max(self.lower).min(self.upper)
    }
}

/// How a mimic joint follows its driver: `q = multiplier · q_driver + offset` (URDF `<mimic>`).
///
/// The driver is the first joint without a `<mimic>` reached by following the tags, so a mimic of a mimic
/// is folded into one affine map (as MoveIt does).
#[derive(Debug, Clone, PartialEq)]
pub struct Mimic {
    pub(crate) driver: String,
    pub(crate) multiplier: f64,
    pub(crate) offset: f64,
}

impl Mimic {
    /// The driving joint: a degree of freedom of the same chain.
    pub fn driver(&self) -> &str {
        &self.driver
    }

    /// The multiplier (URDF default 1).
    pub fn multiplier(&self) -> f64 {
        self.multiplier
    }

    /// The offset (rad or m; URDF default 0).
    pub fn offset(&self) -> f64 {
        self.offset
    }
}

/// A movable joint of a [`Robot`](crate::robot::Robot): a degree of freedom, or a mimic joint that moves with
/// one ([`Joint::mimic`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    pub(crate) name: String,
    pub(crate) joint_type: JointType,
    pub(crate) parent_link: String,
    pub(crate) child_link: String,
    pub(crate) placement: Pose,
    pub(crate) axis: Unit<Vec3>,
    pub(crate) position_limits: Option<PositionLimits>,
    pub(crate) velocity_limit: Option<f64>,
    pub(crate) mimic: Option<Mimic>,
}

impl Joint {
    /// The URDF joint name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Revolute, continuous or prismatic.
    pub fn joint_type(&self) -> JointType {
        self.joint_type
    }

    /// The URDF `<parent link>`.
    pub fn parent_link(&self) -> &str {
        &self.parent_link
    }

    /// The URDF `<child link>`: its frame is the joint frame moved by `q`.
    pub fn child_link(&self) -> &str {
        &self.child_link
    }

    /// The joint frame at `q = 0` in the frame of the previous moving joint's child link (or the base): the
    /// URDF `<origin>` with the fixed joints in between folded in (and mimic joints held still, whose driver
    /// is off the chain).
    pub fn placement(&self) -> &Pose {
        &self.placement
    }

    /// The unit axis in the joint frame (URDF `<axis xyz>`, normalised).
    pub fn axis(&self) -> &Unit<Vec3> {
        &self.axis
    }

    /// Position limits: `None` for a continuous joint.
    pub fn position_limits(&self) -> Option<PositionLimits> {
        self.position_limits
    }

    /// Velocity limit `|q̇| ≤ v` (rad/s or m/s): `None` when the URDF gives none (no `<limit>`, `velocity="0"`
    /// as urdf-rs reports a missing tag, or infinite).
    pub fn velocity_limit(&self) -> Option<f64> {
        self.velocity_limit
    }

    /// `Some` for a mimic joint ([`Robot::mimic_joints`](crate::robot::Robot::mimic_joints)), `None` for a
    /// degree of freedom ([`Robot::joints`](crate::robot::Robot::joints)).
    pub fn mimic(&self) -> Option<&Mimic> {
        self.mimic.as_ref()
    }
}
