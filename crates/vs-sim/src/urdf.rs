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
use std::collections::{HashMap, HashSet};
use std::path::Path;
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
    /// Velocity limit, `None` when unspecified (`velocity="0"` or infinite, or a continuous joint without
    /// `<limit>`).
    pub velocity_limit: Option<f64>,
    /// The `<mimic>` of a movable joint, resolved to its driver.
    pub mimic: Option<MimicSpec>,
}

/// A movable joint's `<mimic>`, resolved: `q = multiplier · q_driver + offset`, `driver` a joint without
/// `<mimic>` (anywhere in the file; if it is not a degree of freedom of the chain, its value is 0).
#[derive(Debug, Clone)]
pub(crate) struct MimicSpec {
    /// The driver's name.
    pub driver: String,
    pub multiplier: f64,
    pub offset: f64,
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

/// The deepest element nesting accepted, the root `<robot>` being level 1. Real URDFs nest fewer than 10
/// levels (`robot › link › visual › geometry › mesh` is 5); the bound keeps the recursive passes of urdf-rs
/// (and of its XML readers) far from the end of the stack, which 20 000 levels overflow.
pub const MAX_URDF_DEPTH: usize = 64;

/// The largest URDF text accepted, in bytes: 64 MiB (real robot descriptions are at most a few MiB; meshes
/// live in their own files). A file is never read past it.
pub const MAX_URDF_BYTES: usize = 64 << 20;

/// What the streaming pre-pass ([`scan`]) learnt of a document before urdf-rs reads it.
#[derive(Debug, Default)]
struct Scan {
    /// The `<joint>` children of `<robot>` that have no `<limit>` child (by name).
    without_limit: HashSet<String>,
    /// The children of `<robot>`: `(description, start byte, end byte)`, to blame one when urdf-rs fails.
    top: Vec<(String, usize, usize)>,
    /// The root start tag's text (`<robot …>`).
    root_tag: (usize, usize),
}

/// `(element, message)` of a [`Error::MalformedUrdf`].
type Malformed = (Option<String>, String);

/// Parses `text` (a URDF document; `origin` names it in messages) and extracts the chain `base → tip`.
pub(crate) fn parse_chain(text: &str, origin: &str, base: &str, tip: &str) -> Result<ChainSpec> {
    let malformed =
        |(element, message): Malformed| Error::MalformedUrdf { origin: origin.to_owned(), element, message };
    let scan = scan(text).map_err(malformed)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| malformed(blame(text, &scan, e.to_string())))?;
    extract_chain(&robot, &scan, base, tip)
}

/// Reads a URDF file, never past [`MAX_URDF_BYTES`] (a huge file, or `/dev/zero`, fails at once).
pub(crate) fn read_file(path: &Path) -> Result<String> {
    use std::io::Read;
    let io = |source| Error::Io { path: path.to_path_buf(), source };
    let too_large = || Error::MalformedUrdf {
        origin: path.display().to_string(),
        element: None,
        message: format!("the file is larger than the limit of {MAX_URDF_BYTES} bytes (64 MiB)"),
    };
    let file = std::fs::File::open(path).map_err(io)?;
    if file.metadata().map_err(io)?.len() > MAX_URDF_BYTES as u64 {
        return Err(too_large());
    }
    let mut text = String::new();
    file.take(MAX_URDF_BYTES as u64 + 1).read_to_string(&mut text).map_err(io)?;
    if text.len() > MAX_URDF_BYTES {
        return Err(too_large());
    }
    Ok(text)
}

/// The streaming pre-pass, before urdf-rs sees the text (nothing in it recurses): bounds the size
/// ([`MAX_URDF_BYTES`]) and the nesting depth ([`MAX_URDF_DEPTH`]), rejects a DOCTYPE that declares
/// entities (never expanded: no billion laughs, no external entities), reports XML errors with their
/// position, checks that the root element is `<robot>` (urdf-rs accepts any root tag), and records which
/// joints lack a `<limit>` (urdf-rs reads a missing one as `[0, 0]`).
fn scan(text: &str) -> core::result::Result<Scan, Malformed> {
    use quick_xml::events::{BytesStart, Event};

    fn describe(e: &BytesStart<'_>) -> String {
        let tag = String::from_utf8_lossy(e.name().as_ref()).into_owned();
        match e.try_get_attribute("name") {
            Ok(Some(a)) => format!("<{tag} name=\"{}\">", String::from_utf8_lossy(&a.value)),
            _ => format!("<{tag}>"),
        }
    }

    if text.len() > MAX_URDF_BYTES {
        return Err((
            None,
            format!("the text has {} bytes, over the limit of {MAX_URDF_BYTES} bytes (64 MiB)", text.len()),
        ));
    }
    let mut reader = quick_xml::Reader::from_str(text);
    let mut scan = Scan::default();
    let mut open: Vec<(String, usize)> = Vec::new(); // (element, start byte)
    let mut root: Option<String> = None;
    // The `<joint>` child of `<robot>` being read: (name, has a `<limit>` child).
    let mut joint: Option<(String, bool)> = None;
    loop {
        let before = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| {
            let (line, col) = line_col(text, reader.error_position() as usize);
            (None, format!("XML error at line {line}, column {col}: {e}"))
        })?;
        let after = reader.buffer_position() as usize;
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let depth = open.len() + 1;
                if depth > MAX_URDF_DEPTH {
                    let (line, _) = line_col(text, before);
                    return Err((
                        Some(format!("{} at line {line}", describe(e))),
                        format!("elements nest {depth} levels deep; the limit is {MAX_URDF_DEPTH}"),
                    ));
                }
                let local = e.local_name();
                match depth {
                    1 => {
                        let tag = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                        if tag != "robot" {
                            let (line, _) = line_col(text, before);
                            return Err((
                                Some(format!("<{tag}> at line {line}")),
                                "the root element must be <robot>".into(),
                            ));
                        }
                        scan.root_tag = (before, after);
                        root = Some(tag);
                    }
                    2 if local.as_ref() == b"joint" => {
                        let name = match e.try_get_attribute("name") {
                            Ok(Some(a)) => match a.decode_and_unescape_value(reader.decoder()) {
                                Ok(v) => v.into_owned(),
                                Err(_) => String::from_utf8_lossy(&a.value).into_owned(),
                            },
                            _ => String::new(),
                        };
                        joint = Some((name, false));
                    }
                    3 if local.as_ref() == b"limit" => {
                        if let Some((_, has_limit)) = joint.as_mut() {
                            *has_limit = true;
                        }
                    }
                    _ => {}
                }
                if let Event::Start(_) = event {
                    open.push((describe(e), before));
                } else if depth == 2 {
                    scan.top.push((describe(e), before, after));
                    if let Some((name, false)) = joint.take() {
                        scan.without_limit.insert(name);
                    }
                }
            }
            Event::End(_) => {
                if let Some((element, start)) = open.pop()
                    && open.len() == 1
                {
                    scan.top.push((element, start, after));
                    if let Some((name, false)) = joint.take() {
                        scan.without_limit.insert(name);
                    }
                }
            }
            Event::DocType(e) if e.as_ref().windows(8).any(|w| w == b"<!ENTITY") => {
                let (line, _) = line_col(text, before);
                return Err((
                    Some(format!("<!DOCTYPE> at line {line}")),
                    "<!ENTITY> declarations are not supported (entities are never expanded)".into(),
                ));
            }
            Event::Eof => {
                if let Some((element, start)) = open.last() {
                    let (line, _) = line_col(text, *start);
                    return Err((Some(format!("{element} at line {line}")), "the element is never closed".into()));
                }
                if root.is_none() {
                    return Err((None, "the root element must be <robot>, found no element".into()));
                }
                return Ok(scan);
            }
            _ => {}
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

/// After urdf-rs rejected `text` (which [`scan`] accepted) with `message`, finds what to blame (error path
/// only, best effort): the first top-level `<link>`/`<joint>`/`<material>` that urdf-rs rejects on its own.
fn blame(text: &str, scan: &Scan, message: String) -> Malformed {
    let Some(root_tag) = text.get(scan.root_tag.0..scan.root_tag.1) else { return (None, message) };
    for (element, start, end) in &scan.top {
        let is_urdf = ["<link", "<joint", "<material"].iter().any(|t| element.starts_with(t));
        let Some(body) = text.get(*start..*end).filter(|_| is_urdf) else { continue };
        // A self-closing root has no children to blame, so `root_tag` here is a start tag.
        if let Err(e) = urdf_rs::read_from_string(&format!("{root_tag}{body}</robot>")) {
            let (line, _) = line_col(text, *start);
            let message = e.to_string();
            let message = message.strip_prefix("custom: ").unwrap_or(&message).to_owned();
            return (Some(format!("{element} at line {line}")), message);
        }
    }
    (None, message)
}

/// Validates the tree of `robot` and extracts the chain `base → tip`.
fn extract_chain(robot: &urdf_rs::Robot, scan: &Scan, base: &str, tip: &str) -> Result<ChainSpec> {
    let tree = check_tree(robot)?;

    for (role, link) in [("base", base), ("tip", tip)] {
        if !robot.links.iter().any(|l| l.name == link) {
            return Err(Error::LinkNotFound { role, link: link.to_owned(), robot: robot.name.clone() });
        }
    }

    // Walk parents up from the tip until the base. The tree check guarantees termination.
    let mut on_chain: Vec<&urdf_rs::Joint> = Vec::new();
    let mut link = tip;
    while link != base {
        match tree.parent_of.get(link) {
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

    let mut mimics = MimicResolver { robot, joint_index: &tree.joint_index, memo: HashMap::new() };
    let joints = on_chain.into_iter().map(|j| joint_spec(j, scan, &mut mimics)).collect::<Result<Vec<_>>>()?;
    Ok(ChainSpec { robot_name: robot.name.clone(), base_link: base.to_owned(), tip_link: tip.to_owned(), joints })
}

/// The maps [`check_tree`] builds.
struct Tree<'a> {
    /// Child link → index of its parent joint.
    parent_of: HashMap<&'a str, usize>,
    /// Joint name → index.
    joint_index: HashMap<&'a str, usize>,
}

/// Checks the whole file: unique link and joint names, declared parent/child links, one parent per link,
/// no cycle.
fn check_tree(robot: &urdf_rs::Robot) -> Result<Tree<'_>> {
    let mut links: HashSet<&str> = HashSet::with_capacity(robot.links.len());
    for link in &robot.links {
        if !links.insert(&link.name) {
            return Err(Error::DuplicateLink { link: link.name.clone() });
        }
    }
    let mut joint_index: HashMap<&str, usize> = HashMap::with_capacity(robot.joints.len());
    let mut parent_of: HashMap<&str, usize> = HashMap::with_capacity(robot.joints.len());
    for (i, joint) in robot.joints.iter().enumerate() {
        if joint_index.insert(&joint.name, i).is_some() {
            return Err(Error::DuplicateJoint { joint: joint.name.clone() });
        }
        for (role, link) in [("parent", &joint.parent.link), ("child", &joint.child.link)] {
            if !links.contains(link.as_str()) {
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
    Ok(Tree { parent_of, joint_index })
}

/// A joint's value in terms of a joint without `<mimic>`: `q = multiplier · q_root + offset`.
#[derive(Debug, Clone, Copy)]
struct Follows {
    /// Index of the root joint (a joint with no `<mimic>`, or a fixed one: its value is 0).
    root: usize,
    multiplier: f64,
    offset: f64,
}

/// Follows `<mimic>` tags to the joint that drives them, folding the affine maps; memoised, so that every
/// joint of the file is visited at most once however the tags chain.
struct MimicResolver<'a> {
    robot: &'a urdf_rs::Robot,
    joint_index: &'a HashMap<&'a str, usize>,
    memo: HashMap<usize, Follows>,
}

impl MimicResolver<'_> {
    /// The `<mimic>` of a joint that has one and moves (a mimic on a fixed joint is meaningless and ignored,
    /// as TALOS's grippers write it), with its multiplier and offset (defaults 1 and 0) checked finite.
    fn tag(joint: &urdf_rs::Joint) -> Result<Option<(&str, f64, f64)>> {
        let Some(m) = joint.mimic.as_ref().filter(|_| joint.joint_type != urdf_rs::JointType::Fixed) else {
            return Ok(None);
        };
        let (multiplier, offset) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
        check_finite(&joint.name, "<mimic multiplier>", &[multiplier])?;
        check_finite(&joint.name, "<mimic offset>", &[offset])?;
        Ok(Some((m.joint.as_str(), multiplier, offset)))
    }

    /// How the chain joint `start` (which has a `<mimic>`) follows its root driver.
    fn resolve(&mut self, start: &urdf_rs::Joint) -> Result<Follows> {
        let invalid = |why: String| Error::InvalidMimic { joint: start.name.clone(), why };
        // Walk the tags from `start` until a known joint or a root; `path` holds (joint, multiplier, offset).
        let mut path: Vec<(usize, f64, f64)> = Vec::new();
        let mut on_path: HashSet<usize> = HashSet::new();
        let mut j =
            self.joint_index.get(start.name.as_str()).copied().ok_or_else(|| invalid("not in the file".into()))?;
        let mut found = loop {
            if let Some(&f) = self.memo.get(&j) {
                break f;
            }
            let joint = &self.robot.joints[j];
            let Some((driver, multiplier, offset)) = Self::tag(joint)? else {
                if !path.is_empty() && !is_one_dimensional(&joint.joint_type) {
                    return Err(invalid(format!(
                        "follows `{}`, a {} joint ({} -> {}): a mimic joint follows a revolute, continuous, \
                         prismatic or fixed joint",
                        joint.name,
                        type_name(&joint.joint_type),
                        self.names(&path),
                        joint.name
                    )));
                }
                break Follows { root: j, multiplier: 1.0, offset: 0.0 };
            };
            if !on_path.insert(j) {
                return Err(invalid(format!("the mimic tags form a cycle: {} -> {}", self.names(&path), joint.name)));
            }
            path.push((j, multiplier, offset));
            j = *self.joint_index.get(driver).ok_or_else(|| {
                invalid(format!(
                    "follows `{driver}`, which is not declared by any <joint> ({} -> {driver})",
                    self.names(&path)
                ))
            })?;
        };
        // q_k = m_k · q_next + o_k, so q_k = (m_k m) · q_root + (m_k o + o_k), from the root back to `start`.
        for &(k, multiplier, offset) in path.iter().rev() {
            found = Follows {
                root: found.root,
                multiplier: multiplier * found.multiplier,
                offset: multiplier * found.offset + offset,
            };
            self.memo.insert(k, found);
        }
        Ok(found)
    }

    /// The joints of a walk, `a -> b -> c`.
    fn names(&self, path: &[(usize, f64, f64)]) -> String {
        path.iter().map(|&(k, _, _)| self.robot.joints[k].name.as_str()).collect::<Vec<_>>().join(" -> ")
    }
}

/// Revolute, continuous, prismatic or fixed: a joint with (at most) one value.
fn is_one_dimensional(t: &urdf_rs::JointType) -> bool {
    use urdf_rs::JointType as T;
    matches!(t, T::Revolute | T::Continuous | T::Prismatic | T::Fixed)
}

/// The URDF `type` attribute of a joint type.
fn type_name(t: &urdf_rs::JointType) -> &'static str {
    use urdf_rs::JointType as T;
    match t {
        T::Revolute => "revolute",
        T::Continuous => "continuous",
        T::Prismatic => "prismatic",
        T::Fixed => "fixed",
        T::Floating => "floating",
        T::Planar => "planar",
        T::Spherical => "spherical",
    }
}

/// Checks that every value is finite, naming the element otherwise.
fn check_finite(joint: &str, element: &str, values: &[f64]) -> Result<()> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(Error::NonFiniteValue { element: format!("joint `{joint}` {element}"), value }),
        None => Ok(()),
    }
}

/// Validates one joint of the chain and converts it.
fn joint_spec(joint: &urdf_rs::Joint, scan: &Scan, mimics: &mut MimicResolver<'_>) -> Result<JointSpec> {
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
    let axis = match joint_type {
        // A fixed joint's axis is unused (exporters often write `0 0 0`).
        None => Vec3::x_axis(),
        Some(_) => unit_axis(axis_xyz).ok_or_else(|| Error::ZeroAxis { joint: name.to_owned(), axis: axis_xyz })?,
    };

    if let Some(t @ (JointType::Revolute | JointType::Prismatic)) = joint_type
        && scan.without_limit.contains(name)
    {
        let joint_type = if t == JointType::Revolute { "revolute" } else { "prismatic" };
        return Err(Error::MissingLimit { joint: name.to_owned(), joint_type });
    }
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
            // 0 (also what urdf-rs reports for a continuous joint without <limit>) and +inf: no bound, as
            // MoveIt reads them.
            (limit.velocity > 0.0 && limit.velocity.is_finite()).then_some(limit.velocity)
        }
    };
    let mimic = match joint_type {
        Some(_) if joint.mimic.is_some() => {
            let follows = mimics.resolve(joint)?;
            Some(MimicSpec {
                driver: mimics.robot.joints[follows.root].name.clone(),
                multiplier: follows.multiplier,
                offset: follows.offset,
            })
        }
        _ => None,
    };

    Ok(JointSpec {
        name: name.to_owned(),
        joint_type,
        child: joint.child.link.clone(),
        origin,
        axis,
        position_limits,
        velocity_limit,
        mimic,
    })
}

/// The unit vector along `xyz`, or `None` if it is shorter than [`MIN_AXIS_NORM`]. Scaled by its largest
/// component first, so that neither `1e300 1e300 0` (whose squared norm overflows) nor `1e-200 0 0` (whose
/// squared norm underflows) is mistaken for a zero axis.
fn unit_axis(xyz: [f64; 3]) -> Option<Unit<Vec3>> {
    let v = Vec3::new(xyz[0], xyz[1], xyz[2]);
    let scale = v.amax();
    if !(scale > 0.0) {
        return None;
    }
    let w = v / scale;
    (scale * w.norm() >= MIN_AXIS_NORM).then(|| Unit::new_normalize(w))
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
