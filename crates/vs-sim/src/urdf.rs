//! URDF parsing and validation: the one file that touches urdf-rs types.
//!
//! The text is parsed with `urdf_rs::read_from_string` (no xacro, no `rospack`, mesh paths ignored), the
//! whole file is checked for being a tree (declared links, one parent per link, no cycle), then the joints
//! on the base→tip chain are extracted in chain order and validated: joint type, finite `<origin>`,
//! `<axis>` and `<limit>`, a non-zero axis. The result is a [`ChainSpec`] in vs-core/nalgebra types, from
//! which [`crate::robot::Robot`] builds its model.
//!
//! Semantics follow the URDF joint spec (<http://wiki.ros.org/urdf/XML/joint>): `<origin>` is the
//! parent-link → joint-frame transform, `rpy` fixed-axis roll-pitch-yaw `R = Rz(yaw)·Ry(pitch)·Rx(roll)`,
//! the `<axis>` is expressed in the joint frame (default `1 0 0`), and the child link frame is the joint
//! frame moved by the joint value.

use crate::error::{Error, Result};
use crate::joint::{JointType, PositionLimits};
use nalgebra::{Rotation3, Translation3, Unit};
use std::collections::HashMap;
use vs_core::math::{Pose, Vec3};

/// Axes shorter than this are rejected as zero.
const MIN_AXIS_NORM: f64 = 1e-12;

/// A joint of the base→tip chain, fixed ones included, validated.
#[derive(Debug, Clone)]
pub(crate) struct JointSpec {
    /// The URDF joint name.
    pub name: String,
    /// `None` for a fixed joint.
    pub joint_type: Option<JointType>,
    /// The child link name.
    pub child: String,
    /// `<origin>`: parent link → joint frame.
    pub origin: Pose,
    /// The unit axis in the joint frame (meaningless for fixed joints, then `x`).
    pub axis: Unit<Vec3>,
    /// Position limits: `None` for continuous (and fixed) joints.
    pub position_limits: Option<PositionLimits>,
    /// Velocity limit, `None` when unspecified (missing `<limit>`, `velocity="0"` or infinite).
    pub velocity_limit: Option<f64>,
}

/// The validated base→tip chain of a URDF.
#[derive(Debug, Clone)]
pub(crate) struct ChainSpec {
    /// `<robot name>`.
    pub robot_name: String,
    /// The base link name.
    pub base_link: String,
    /// The tip link name.
    pub tip_link: String,
    /// Every joint between base and tip, base first, fixed ones included.
    pub joints: Vec<JointSpec>,
}

/// The URDF rotation of `rpy = (roll, pitch, yaw)`: fixed axes, `R = Rz(yaw)·Ry(pitch)·Rx(roll)`
/// (nalgebra's `from_euler_angles(roll, pitch, yaw)` is exactly this product).
pub(crate) fn rotation_from_rpy(rpy: [f64; 3]) -> Rotation3<f64> {
    Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2])
}

/// Parses `text` (a URDF document; `origin` names it in messages) and extracts the chain `base → tip`.
pub(crate) fn parse_chain(text: &str, origin: &str, base: &str, tip: &str) -> Result<ChainSpec> {
    check_root(text).map_err(|(element, message)| Error::MalformedUrdf {
        origin: origin.to_owned(),
        element,
        message,
    })?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| {
        let (element, message) = match locate_failure(text) {
            Some((element, message)) => (element, message),
            None => (None, e.to_string()),
        };
        Error::MalformedUrdf { origin: origin.to_owned(), element, message }
    })?;
    extract_chain(&robot, base, tip)
}

/// Checks that the root element is `<robot>` (urdf-rs accepts any root tag). XML errors are left to urdf-rs.
fn check_root(text: &str) -> core::result::Result<(), (Option<String>, String)> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    loop {
        let before = reader.buffer_position() as usize;
        match reader.read_event() {
            Ok(Event::Start(e) | Event::Empty(e)) => {
                return if e.name().as_ref() == b"robot" {
                    Ok(())
                } else {
                    let tag = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                    let (line, _) = line_col(text, before);
                    Err((Some(format!("<{tag}> at line {line}")), "the root element must be <robot>".to_owned()))
                };
            }
            Ok(Event::Eof) | Err(_) => return Ok(()),
            Ok(_) => {}
        }
    }
}

/// Line and column (1-based) of byte `pos` of `text`.
fn line_col(text: &str, pos: usize) -> (usize, usize) {
    let before = &text.as_bytes()[..pos.min(text.len())];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let col = before.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
    (line, col)
}

/// After urdf-rs rejected `text`, finds what to blame (error path only, best effort): an XML error with its
/// position, or the first top-level `<link>`/`<joint>`/`<material>` that urdf-rs rejects on its own.
/// Returns `(element, message)`, or `None` to keep urdf-rs's message.
fn locate_failure(text: &str) -> Option<(Option<String>, String)> {
    use quick_xml::events::{BytesStart, Event};

    fn describe(e: &BytesStart<'_>) -> String {
        let tag = String::from_utf8_lossy(e.name().as_ref()).into_owned();
        match e.try_get_attribute("name") {
            Ok(Some(a)) => format!("<{tag} name=\"{}\">", String::from_utf8_lossy(&a.value)),
            _ => format!("<{tag}>"),
        }
    }

    let mut reader = quick_xml::Reader::from_str(text);
    reader.config_mut().check_end_names = true;
    let mut open: Vec<(String, usize)> = Vec::new(); // (element, start byte)
    let mut root_tag: Option<&str> = None;
    let mut root_name = String::new();
    let mut top: Vec<(String, usize, usize)> = Vec::new(); // (element, start, end) of <robot>'s children
    loop {
        let before = reader.buffer_position() as usize;
        let event = match reader.read_event() {
            Ok(event) => event,
            Err(e) => {
                let (line, col) = line_col(text, reader.error_position() as usize);
                return Some((None, format!("XML error at line {line}, column {col}: {e}")));
            }
        };
        let after = reader.buffer_position() as usize;
        match event {
            Event::Start(e) => {
                if open.is_empty() {
                    root_tag = text.get(before..after);
                    root_name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                }
                open.push((describe(&e), before));
            }
            Event::Empty(e) => {
                if open.is_empty() {
                    root_name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                } else if open.len() == 1 {
                    top.push((describe(&e), before, after));
                }
            }
            Event::End(_) => {
                if let Some((element, start)) = open.pop()
                    && open.len() == 1
                {
                    top.push((element, start, after));
                }
            }
            Event::Eof => {
                if let Some((element, start)) = open.last() {
                    let (line, _) = line_col(text, *start);
                    return Some((Some(format!("{element} at line {line}")), "the element is never closed".into()));
                }
                break;
            }
            _ => {}
        }
    }
    if root_name != "robot" {
        let found = if root_name.is_empty() { "no element".to_owned() } else { format!("<{root_name}>") };
        return Some((None, format!("the root element must be <robot>, found {found}")));
    }
    let root_tag = root_tag?;
    for (element, start, end) in top {
        let is_urdf = ["<link", "<joint", "<material"].iter().any(|t| element.starts_with(t));
        if !is_urdf {
            continue;
        }
        let single = format!("{root_tag}{}</robot>", text.get(start..end)?);
        if let Err(e) = urdf_rs::read_from_string(&single) {
            let (line, _) = line_col(text, start);
            let message = e.to_string();
            let message = message.strip_prefix("custom: ").unwrap_or(&message).to_owned();
            return Some((Some(format!("{element} at line {line}")), message));
        }
    }
    None
}

/// Validates the tree of `robot` and extracts the chain `base → tip`.
fn extract_chain(robot: &urdf_rs::Robot, base: &str, tip: &str) -> Result<ChainSpec> {
    let parent_of = check_tree(robot)?;

    for (role, link) in [("base", base), ("tip", tip)] {
        if !robot.links.iter().any(|l| l.name == link) {
            return Err(Error::LinkNotFound { role, link: link.to_owned(), robot: robot.name.clone() });
        }
    }

    // Walk parents up from the tip until the base. The tree check guarantees termination.
    let mut on_chain: Vec<&urdf_rs::Joint> = Vec::new();
    let mut link = tip;
    while link != base {
        match parent_of.get(link) {
            Some(&j) => {
                let joint = &robot.joints[j];
                on_chain.push(joint);
                link = &joint.parent.link;
            }
            None => {
                return Err(Error::TipNotBelowBase {
                    base: base.to_owned(),
                    tip: tip.to_owned(),
                    root: link.to_owned(),
                });
            }
        }
    }
    on_chain.reverse();

    let joints = on_chain.into_iter().map(joint_spec).collect::<Result<Vec<_>>>()?;
    Ok(ChainSpec { robot_name: robot.name.clone(), base_link: base.to_owned(), tip_link: tip.to_owned(), joints })
}

/// Checks the whole file: unique link and joint names, declared parent/child links, one parent per link,
/// no cycle. Returns the map child link → index of its parent joint.
fn check_tree(robot: &urdf_rs::Robot) -> Result<HashMap<&str, usize>> {
    let mut links: HashMap<&str, ()> = HashMap::with_capacity(robot.links.len());
    for link in &robot.links {
        if links.insert(&link.name, ()).is_some() {
            return Err(Error::DuplicateLink { link: link.name.clone() });
        }
    }
    let mut joint_names: HashMap<&str, ()> = HashMap::with_capacity(robot.joints.len());
    let mut parent_of: HashMap<&str, usize> = HashMap::with_capacity(robot.joints.len());
    for (i, joint) in robot.joints.iter().enumerate() {
        if joint_names.insert(&joint.name, ()).is_some() {
            return Err(Error::DuplicateJoint { joint: joint.name.clone() });
        }
        for (role, link) in [("parent", &joint.parent.link), ("child", &joint.child.link)] {
            if !links.contains_key(link.as_str()) {
                return Err(Error::MissingLink { joint: joint.name.clone(), role, link: link.clone() });
            }
        }
        if let Some(&first) = parent_of.get(joint.child.link.as_str()) {
            return Err(Error::MultipleParents {
                link: joint.child.link.clone(),
                first: robot.joints[first].name.clone(),
                second: joint.name.clone(),
            });
        }
        parent_of.insert(&joint.child.link, i);
    }

    // Cycle detection: with one parent per link, the parent relation is a function; follow it from every
    // link, marking links done once their ancestry is known to end at a root.
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        OnPath,
        Done,
    }
    let mut mark: HashMap<&str, Mark> = HashMap::with_capacity(robot.links.len());
    let mut path: Vec<&str> = Vec::new();
    for start in &robot.links {
        path.clear();
        let mut link: &str = &start.name;
        loop {
            match mark.get(link) {
                Some(Mark::Done) => break,
                Some(Mark::OnPath) => {
                    // `path` goes child → parent; the cycle is the part from `link` on.
                    let from = path.iter().position(|l| *l == link).unwrap_or(0);
                    let mut cycle: Vec<String> = path[from..].iter().rev().map(|l| (*l).to_owned()).collect();
                    cycle.push(cycle.first().cloned().unwrap_or_default());
                    return Err(Error::Cycle { links: cycle });
                }
                None => {}
            }
            mark.insert(link, Mark::OnPath);
            path.push(link);
            match parent_of.get(link) {
                Some(&j) => link = &robot.joints[j].parent.link,
                None => break,
            }
        }
        for l in &path {
            mark.insert(l, Mark::Done);
        }
    }
    Ok(parent_of)
}

/// Checks that every value is finite, naming the element otherwise.
fn check_finite(joint: &str, element: &str, values: &[f64]) -> Result<()> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(Error::NonFiniteValue { element: format!("joint `{joint}` {element}"), value }),
        None => Ok(()),
    }
}

/// Validates one joint of the chain and converts it.
fn joint_spec(joint: &urdf_rs::Joint) -> Result<JointSpec> {
    let name = joint.name.as_str();
    let joint_type = match joint.joint_type {
        urdf_rs::JointType::Fixed => None,
        urdf_rs::JointType::Revolute => Some(JointType::Revolute),
        urdf_rs::JointType::Continuous => Some(JointType::Continuous),
        urdf_rs::JointType::Prismatic => Some(JointType::Prismatic),
        urdf_rs::JointType::Floating => return Err(unsupported(name, "floating")),
        urdf_rs::JointType::Planar => return Err(unsupported(name, "planar")),
        urdf_rs::JointType::Spherical => return Err(unsupported(name, "spherical")),
    };

    let xyz = joint.origin.xyz.0;
    let rpy = joint.origin.rpy.0;
    check_finite(name, "<origin xyz>", &xyz)?;
    check_finite(name, "<origin rpy>", &rpy)?;
    let origin = Pose::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), rotation_from_rpy(rpy));

    let axis_xyz = joint.axis.xyz.0;
    check_finite(name, "<axis xyz>", &axis_xyz)?;
    let axis_v = Vec3::new(axis_xyz[0], axis_xyz[1], axis_xyz[2]);
    let axis = match joint_type {
        // A fixed joint's axis is unused (exporters often write `0 0 0`).
        None => Vec3::x_axis(),
        Some(_) => Unit::try_new(axis_v, MIN_AXIS_NORM)
            .ok_or_else(|| Error::ZeroAxis { joint: name.to_owned(), axis: axis_xyz })?,
    };

    let limit = &joint.limit;
    for (attribute, value) in
        [("lower", limit.lower), ("upper", limit.upper), ("velocity", limit.velocity), ("effort", limit.effort)]
    {
        if value.is_nan() {
            return Err(Error::NonFiniteValue { element: format!("joint `{name}` <limit {attribute}>"), value });
        }
    }
    let position_limits = match joint_type {
        Some(JointType::Revolute | JointType::Prismatic) => {
            // URDF 1.2: an omitted bound is infinite (no limit); only the unbounded side may be infinite.
            if limit.lower == f64::INFINITY {
                return Err(invalid_limit(name, "lower", "must be below +inf", limit.lower));
            }
            if limit.upper == f64::NEG_INFINITY {
                return Err(invalid_limit(name, "upper", "must be above -inf", limit.upper));
            }
            if limit.upper < limit.lower {
                return Err(invalid_limit(name, "upper", "must not be below lower", limit.upper));
            }
            Some(PositionLimits { lower: limit.lower, upper: limit.upper })
        }
        // Continuous joints are unlimited whatever the tag says (urdf-rs reports 0/0 for a missing tag).
        Some(JointType::Continuous) | None => None,
    };
    let velocity_limit = match joint_type {
        None => None,
        Some(_) => {
            if limit.velocity < 0.0 {
                return Err(invalid_limit(name, "velocity", "must be ≥ 0", limit.velocity));
            }
            // 0 is what urdf-rs reports for a missing <limit>; like MoveIt, read 0 (and +inf) as "no bound".
            (limit.velocity > 0.0 && limit.velocity.is_finite()).then_some(limit.velocity)
        }
    };

    Ok(JointSpec {
        name: name.to_owned(),
        joint_type,
        child: joint.child.link.clone(),
        origin,
        axis,
        position_limits,
        velocity_limit,
    })
}

fn unsupported(joint: &str, joint_type: &str) -> Error {
    Error::UnsupportedJointType { joint: joint.to_owned(), joint_type: joint_type.to_owned() }
}

fn invalid_limit(joint: &str, attribute: &'static str, why: &'static str, value: f64) -> Error {
    Error::InvalidLimit { joint: joint.to_owned(), attribute, why, value }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rpy_is_fixed_axis_zyx() {
        let (r, p, y) = (0.3, -0.7, 1.9);
        let expected = Rotation3::from_axis_angle(&Vec3::z_axis(), y)
            * Rotation3::from_axis_angle(&Vec3::y_axis(), p)
            * Rotation3::from_axis_angle(&Vec3::x_axis(), r);
        let got = rotation_from_rpy([r, p, y]);
        assert!((got.matrix() - expected.matrix()).norm() < 1e-15);
    }
}
