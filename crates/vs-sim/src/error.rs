//! The error type of vs-sim: every fallible call says which element or input was wrong and why.
//!
//! URDF errors name the element (``joint `elbow` <origin rpy>``, ``<joint name="elbow"> at line 12``) so that a
//! bad file can be fixed from the message alone. Errors of the underlying math ([`vs_core::Error`]) are wrapped, not
//! flattened. Dependency error types (urdf-rs, quick-xml…) never appear in the public API: their message is
//! kept as text.

use std::path::PathBuf;
use vs_core::error::ErrorKind;

/// Result alias used throughout vs-sim.
pub type Result<T, E = Error> = core::result::Result<T, E>;

/// What went wrong in vs-sim. Messages name the offending element or input and the rejected value.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An error of the vs-core math (a pose that is not rigid, a non-finite value…).
    #[error(transparent)]
    Core(#[from] vs_core::Error),

    /// A URDF file that could not be read from disk.
    #[error("cannot read URDF file `{}`: {source}", path.display())]
    Io {
        /// The file that was asked for.
        path: PathBuf,
        /// What the operating system said.
        #[source]
        source: std::io::Error,
    },

    /// A document that is not well-formed XML, or not a URDF `<robot>` urdf-rs can read (an unknown joint
    /// type, a missing required element or attribute, a vector with the wrong number of numbers, a number
    /// that does not parse…).
    #[error("malformed URDF ({origin}){}: {message}", at_element(element))]
    MalformedUrdf {
        /// Where the text came from: a file path, or `"<string>"`.
        origin: String,
        /// The element to blame with its line, e.g. ``<joint name="elbow"> at line 12``, when it could be
        /// found.
        element: Option<String>,
        /// The parser's message.
        message: String,
    },

    /// Two `<link>` elements with the same name.
    #[error("link `{link}` is declared more than once")]
    DuplicateLink {
        /// The repeated link name.
        link: String,
    },

    /// Two `<joint>` elements with the same name.
    #[error("joint `{joint}` is declared more than once")]
    DuplicateJoint {
        /// The repeated joint name.
        joint: String,
    },

    /// A joint whose `<parent link>` or `<child link>` names no declared `<link>`.
    #[error("joint `{joint}`: its {role} link `{link}` is not declared by any <link>")]
    MissingLink {
        /// The joint that refers to the link.
        joint: String,
        /// `"parent"` or `"child"`.
        role: &'static str,
        /// The link name that was not found.
        link: String,
    },

    /// A link that is the child of two joints: the URDF is not a tree.
    #[error("link `{link}` is the child of both joint `{first}` and joint `{second}`: a URDF must be a tree")]
    MultipleParents {
        /// The link with two parents.
        link: String,
        /// The first joint naming it as child.
        first: String,
        /// The second joint naming it as child.
        second: String,
    },

    /// Joints whose parent/child links form a closed loop.
    #[error("the joints form a cycle through links {}: a URDF must be a tree", links.join(" -> "))]
    Cycle {
        /// The links on the cycle, in parent order, the first repeated at the end.
        links: Vec<String>,
    },

    /// A base or tip link that the URDF does not declare.
    #[error("{role} link `{link}` is not declared in robot `{robot}`")]
    LinkNotFound {
        /// `"base"` or `"tip"`.
        role: &'static str,
        /// The link that was asked for.
        link: String,
        /// The URDF robot name.
        robot: String,
    },

    /// A tip link whose ancestors do not include the base link.
    #[error("tip link `{tip}` is not below base link `{base}`: walking parents up from the tip reaches root `{root}`")]
    TipNotBelowBase {
        /// The requested base link.
        base: String,
        /// The requested tip link.
        tip: String,
        /// The root link reached from the tip.
        root: String,
    },

    /// A joint type a serial chain cannot hold (`floating`, `planar`, `spherical`) on the base→tip chain.
    #[error(
        "joint `{joint}` on the chain has type `{joint_type}`; only revolute, continuous, prismatic and fixed are supported"
    )]
    UnsupportedJointType {
        /// The joint.
        joint: String,
        /// Its URDF `type` attribute.
        joint_type: String,
    },

    /// A NaN or infinite number in a URDF element on the chain.
    #[error("{element}: value {value} must be finite")]
    NonFiniteValue {
        /// The element and attribute, e.g. ``joint `elbow` <origin rpy>``.
        element: String,
        /// The first rejected value.
        value: f64,
    },

    /// A movable joint whose `<axis xyz>` is the zero vector.
    #[error("joint `{joint}` <axis xyz>: the axis {axis:?} has zero length")]
    ZeroAxis {
        /// The joint.
        joint: String,
        /// The axis that was given.
        axis: [f64; 3],
    },

    /// A `<limit>` that makes no sense: `upper < lower`, a negative velocity, an unbounded value on the wrong
    /// side.
    #[error("joint `{joint}` <limit {attribute}>: {why} (got {value})")]
    InvalidLimit {
        /// The joint.
        joint: String,
        /// The attribute (`lower`, `upper`, `velocity`).
        attribute: &'static str,
        /// What is wrong.
        why: &'static str,
        /// The rejected value.
        value: f64,
    },

    /// A revolute or prismatic joint on the chain without a `<limit>` element, which the URDF spec requires for
    /// them (urdf-rs would read it as `[0, 0]`, a locked joint).
    #[error(
        "{joint_type} joint `{joint}` has no <limit> (required by the URDF spec for revolute and prismatic joints)"
    )]
    MissingLimit {
        /// The joint.
        joint: String,
        /// `"revolute"` or `"prismatic"`.
        joint_type: &'static str,
    },

    /// A `<mimic>` on the chain that cannot be followed: its joint is not declared, is not one-dimensional
    /// (floating, planar, spherical), or the mimic tags form a cycle.
    #[error("joint `{joint}` <mimic>: {why}")]
    InvalidMimic {
        /// The joint of the chain whose `<mimic>` could not be resolved.
        joint: String,
        /// What is wrong.
        why: String,
    },

    /// A joint vector (or a Jacobian's column count) that does not match the chain's number of joints.
    #[error("{input}: the chain has {expected} degrees of freedom, got {got}")]
    JointCountMismatch {
        /// Which input (`"q"`, `"qdot"`, `"jacobian columns"`…).
        input: &'static str,
        /// The chain's number of degrees of freedom (its movable joints but the mimic ones).
        expected: usize,
        /// The size given.
        got: usize,
    },

    /// A NaN or infinite joint value.
    #[error("{input}[{index}] must be finite, got {value}")]
    NonFiniteJointValue {
        /// Which input (`"q"`, `"qdot"`).
        input: &'static str,
        /// Index of the joint (chain order, base to tip).
        index: usize,
        /// The rejected value.
        value: f64,
    },

    /// A link name that is not on the base→tip chain.
    #[error("link `{link}` is not on the chain from `{base}` to `{tip}`")]
    LinkNotOnChain {
        /// The link that was asked for.
        link: String,
        /// The chain's base link.
        base: String,
        /// The chain's tip link.
        tip: String,
    },

    /// A camera helper called on a chain without a camera.
    #[error("no camera is mounted on this chain: call `set_camera` first")]
    NoCamera,

    /// Fewer inputs than a method needs: point correspondences for a pose, robot/camera poses for a hand-eye
    /// calibration.
    #[error("{input}: at least {needed} are needed, got {got}")]
    TooFewInputs {
        /// Which input (`"point correspondences"`, `"pose pairs"`…).
        input: &'static str,
        /// The minimum number.
        needed: usize,
        /// The number given.
        got: usize,
    },

    /// Two inputs that pair up one to one have different lengths.
    #[error("{first} has {first_len} entries but {second} has {second_len}: they must pair up one to one")]
    LengthMismatch {
        /// The first input.
        first: &'static str,
        /// Its length.
        first_len: usize,
        /// The second input.
        second: &'static str,
        /// Its length.
        second_len: usize,
    },

    /// A NaN or infinite value in an element of an input list (an image point, a 3-D point, a pose).
    #[error("{input}[{index}] must be finite, got {value}")]
    NonFiniteInput {
        /// Which input (`"image points"`, `"object points"`, `"fMe"`…).
        input: &'static str,
        /// Index of the element.
        index: usize,
        /// The first rejected value.
        value: f64,
    },

    /// A pose in an input list whose rotation block is not a rotation.
    #[error("{input}[{index}]: {source}")]
    InvalidPose {
        /// Which input (`"fMe"`, `"cMo"`…).
        input: &'static str,
        /// Index of the pose.
        index: usize,
        /// What vs-core's check found.
        source: vs_core::Error,
    },

    /// A 3-D point on or behind the camera's image plane (depth `Z ≤ 0`) under an initial or estimated pose.
    #[error("{input}[{index}] is not in front of the camera: depth Z = {depth} (must be > 0)")]
    PointBehindCamera {
        /// Which input (`"object points"`).
        input: &'static str,
        /// Index of the point.
        index: usize,
        /// Its depth in the camera frame.
        depth: f64,
    },

    /// A run's start or goal pose that puts a point of the object behind the camera.
    #[error("{pose}: point {index} of the object is behind the camera there (Z = {depth})")]
    PointBehindAt {
        /// The pose (`"cMo"`, `"cdMo"`, `"q_star"`…).
        pose: &'static str,
        /// Index of the point.
        index: usize,
        /// Its depth in the camera frame (`NaN` when unknown).
        depth: f64,
    },

    /// An input whose geometry admits no unique solution (collinear points, rotations all about one axis…).
    #[error("{input} is degenerate: {why}")]
    DegenerateConfiguration {
        /// Which input.
        input: &'static str,
        /// What makes it degenerate.
        why: &'static str,
    },

    /// An iterative refinement that reached its iteration limit before its update became small.
    #[error(
        "{method} did not converge in {iterations} iterations: last update norm {update_norm:.3e} (tolerance {tolerance:.1e}), residual {residual:.3e}"
    )]
    NotConverged {
        /// The method (`"pose refinement (VVS)"`, `"hand-eye refinement"`).
        method: &'static str,
        /// Iterations done.
        iterations: usize,
        /// Norm of the last update.
        update_norm: f64,
        /// The tolerance it had to go below.
        tolerance: f64,
        /// The residual reached.
        residual: f64,
    },

    /// RANSAC found no hypothesis with enough inliers.
    #[error(
        "RANSAC found no pose with at least {needed} inliers among {points} points in {trials} trials (best: {best_inliers}); raise the threshold ({threshold}) or max_trials"
    )]
    RansacFailed {
        /// Trials drawn.
        trials: usize,
        /// Number of correspondences.
        points: usize,
        /// Inliers of the best hypothesis.
        best_inliers: usize,
        /// Inliers required.
        needed: usize,
        /// The inlier threshold used.
        threshold: f64,
    },

    /// An option outside its domain.
    #[error("option `{option}` is out of range: {why} (got {value})")]
    InvalidOption {
        /// The option's name.
        option: &'static str,
        /// Its domain.
        why: &'static str,
        /// The rejected value.
        value: f64,
    },

    /// A run whose record (features, poses, velocities… per iteration) no longer fits in memory: a smaller
    /// `iterations` or a `stop_error` bounds it.
    #[error("iterations: the run's record of {elements} entries at iteration {iteration} does not fit in memory")]
    RecordTooLarge {
        /// The iteration that could not be recorded.
        iteration: usize,
        /// Entries of the record that overflowed.
        elements: usize,
    },

    /// A tracked blob with no blob in its search window.
    #[error("blob {index} is lost: no blob within {radius} pixels of its last position ({u:.2}, {v:.2})")]
    BlobLost {
        /// Which tracked blob.
        index: usize,
        /// Its last column.
        u: f64,
        /// Its last row.
        v: f64,
        /// The search radius (pixels).
        radius: usize,
    },

    /// A tracked blob that became one with another: both found the same blob, or its area jumped.
    #[error("blob {first} merged with {}: area {area} pixels, was {last_area}", second.map_or_else(|| "a neighbour".to_string(), |s| format!("blob {s}")))]
    BlobsMerged {
        /// The tracked blob.
        first: usize,
        /// The other tracked blob it merged with, when it is one of the tracked ones.
        second: Option<usize>,
        /// The area found (pixels).
        area: usize,
        /// The area in the previous frame.
        last_area: usize,
    },

    /// A model point whose predicted pixel no blob matches unambiguously.
    #[error("predicted point {index} at ({u:.2}, {v:.2}) matches no blob: {}", nearest.map_or_else(|| "there is none".to_string(), |d| format!("the nearest is {d:.2} pixels away, beyond max_distance or nearer to another point")))]
    UnmatchedPoint {
        /// Which point.
        index: usize,
        /// Its predicted column.
        u: f64,
        /// Its predicted row.
        v: f64,
        /// The distance to the nearest blob, if any.
        nearest: Option<f64>,
    },

    /// An image file that could not be read or written (missing, unreadable, an unknown or corrupt format,
    /// an extension that names no supported format). The codec's message is kept as text.
    #[error("cannot {operation} image file `{}`: {message}", path.display())]
    ImageFile {
        /// The file.
        path: PathBuf,
        /// `"read"` or `"write"`.
        operation: &'static str,
        /// What went wrong.
        message: String,
    },

    /// A simulator input outside its domain (image size, noise level, run settings...).
    #[error("{input} is invalid: {why}")]
    Invalid {
        /// Which input.
        input: &'static str,
        /// What is wrong with it.
        why: String,
    },
}

impl Error {
    /// The family of this error (see [`vs_core::error::ErrorKind`]); errors of the core keep theirs.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Core(e) | Error::InvalidPose { source: e, .. } => e.kind(),
            Error::Io { .. }
            | Error::MalformedUrdf { .. }
            | Error::DuplicateLink { .. }
            | Error::DuplicateJoint { .. }
            | Error::MissingLink { .. }
            | Error::MultipleParents { .. }
            | Error::Cycle { .. }
            | Error::LinkNotFound { .. }
            | Error::TipNotBelowBase { .. }
            | Error::UnsupportedJointType { .. }
            | Error::NonFiniteValue { .. }
            | Error::ZeroAxis { .. }
            | Error::InvalidLimit { .. }
            | Error::MissingLimit { .. }
            | Error::InvalidMimic { .. } => ErrorKind::Urdf,
            Error::NonFiniteJointValue { .. } | Error::NonFiniteInput { .. } => ErrorKind::NonFinite,
            Error::InvalidOption { value, .. } if !value.is_finite() => ErrorKind::NonFinite,
            Error::JointCountMismatch { .. }
            | Error::TooFewInputs { .. }
            | Error::LengthMismatch { .. }
            | Error::RecordTooLarge { .. } => ErrorKind::Shape,
            Error::PointBehindCamera { .. } | Error::PointBehindAt { .. } | Error::DegenerateConfiguration { .. } => {
                ErrorKind::Degenerate
            }
            Error::NotConverged { .. } | Error::RansacFailed { .. } => ErrorKind::Solver,
            Error::BlobLost { .. } | Error::BlobsMerged { .. } | Error::UnmatchedPoint { .. } => ErrorKind::Tracking,
            Error::LinkNotOnChain { .. }
            | Error::NoCamera
            | Error::InvalidOption { .. }
            | Error::Invalid { .. }
            | Error::ImageFile { .. } => ErrorKind::Invalid,
        }
    }
}

fn at_element(element: &Option<String>) -> String {
    element.as_ref().map(|e| format!(", in {e}")).unwrap_or_default()
}
