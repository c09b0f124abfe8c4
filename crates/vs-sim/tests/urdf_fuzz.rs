//! The URDF parser under random mutations of a valid file (proptest, 256 cases): elements deleted,
//! duplicated, swapped or renamed, attributes deleted, duplicated or given random values (NaN, ±inf, huge,
//! tiny, negative, not a number), random tags inserted, elements buried under up to 5 000 levels, the text
//! truncated. Every outcome is either a robot
//! whose kinematics answer, or a typed error of the URDF family; never a panic, never a hang.

use proptest::prelude::*;
use proptest::sample::Index;
use vs_core::error::ErrorKind;
use vs_sim::{JacobianFrame, Robot};

/// A small element tree: enough XML to mutate structurally and print back.
#[derive(Debug, Clone)]
struct Element {
    tag: String,
    attributes: Vec<(String, String)>,
    children: Vec<Element>,
    /// Levels of `<a>` printed around the element (kept out of the tree: no deep recursion in the test).
    nest: usize,
}

fn el(tag: &str, attributes: &[(&str, &str)], children: Vec<Element>) -> Element {
    Element {
        tag: tag.to_owned(),
        attributes: attributes.iter().map(|(k, v)| ((*k).to_owned(), (*v).to_owned())).collect(),
        children,
        nest: 0,
    }
}

fn joint(name: &str, ty: &str, parent: &str, child: &str, extra: Vec<Element>) -> Element {
    let mut children = vec![
        el("parent", &[("link", parent)], vec![]),
        el("child", &[("link", child)], vec![]),
        el("origin", &[("xyz", "0.1 0 0.2"), ("rpy", "0 0.3 0")], vec![]),
        el("axis", &[("xyz", "0 0 1")], vec![]),
    ];
    children.extend(extra);
    el("joint", &[("name", name), ("type", ty)], children)
}

fn limit() -> Element {
    el("limit", &[("lower", "-1"), ("upper", "1"), ("effort", "10"), ("velocity", "2")], vec![])
}

/// A valid robot `base → l1 → l2 → l3 → tip` with every kind of chain joint, a mimic, a side branch with
/// a visual, and a link carrying geometry.
fn valid() -> Element {
    let link = |name: &str| el("link", &[("name", name)], vec![]);
    let visual = el(
        "visual",
        &[],
        vec![
            el("origin", &[("xyz", "0 0 0")], vec![]),
            el("geometry", &[], vec![el("box", &[("size", "0.1 0.1 0.1")], vec![])]),
            el("material", &[("name", "grey")], vec![el("color", &[("rgba", "0.5 0.5 0.5 1")], vec![])]),
        ],
    );
    el(
        "robot",
        &[("name", "fuzz")],
        vec![
            link("base"),
            el("link", &[("name", "l1")], vec![visual]),
            link("l2"),
            link("l3"),
            link("tip"),
            link("side"),
            joint("j1", "revolute", "base", "l1", vec![limit()]),
            joint("j2", "continuous", "l1", "l2", vec![]),
            joint("j3", "prismatic", "l2", "l3", vec![limit()]),
            joint(
                "j4",
                "revolute",
                "l3",
                "tip",
                vec![limit(), el("mimic", &[("joint", "j1"), ("multiplier", "0.5"), ("offset", "0.1")], vec![])],
            ),
            joint("s", "fixed", "l1", "side", vec![]),
        ],
    )
}

fn print(e: &Element, out: &mut String) {
    out.push_str(&"<a>".repeat(e.nest));
    print_bare(e, out);
    out.push_str(&"</a>".repeat(e.nest));
}

fn print_bare(e: &Element, out: &mut String) {
    out.push('<');
    out.push_str(&e.tag);
    for (k, v) in &e.attributes {
        out.push_str(&format!(" {k}=\"{v}\""));
    }
    if e.children.is_empty() {
        out.push_str("/>");
        return;
    }
    out.push('>');
    for c in &e.children {
        print(c, out);
    }
    out.push_str(&format!("</{}>", e.tag));
}

/// Every element as a path of child indices, root excluded, in document order.
fn paths(e: &Element, prefix: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
    for (i, c) in e.children.iter().enumerate() {
        prefix.push(i);
        out.push(prefix.clone());
        paths(c, prefix, out);
        prefix.pop();
    }
}

fn at<'a>(e: &'a mut Element, path: &[usize]) -> &'a mut Element {
    path.iter().fold(e, |e, &i| &mut e.children[i])
}

/// Values a number-shaped attribute may take.
const NUMBERS: &[&str] = &[
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e309",
    "1e-320",
    "0",
    "-0",
    "-1",
    "3.5",
    "1 2",
    "1 2 3 4",
    "",
    "abc",
    "0x10",
    "1e",
    "  7  ",
    "1e300 1e300 1e300",
    "nan nan nan",
    "0 0 0",
];

const TAGS: &[&str] = &[
    "robot",
    "link",
    "joint",
    "parent",
    "child",
    "origin",
    "axis",
    "limit",
    "mimic",
    "visual",
    "geometry",
    "box",
    "material",
    "a",
    "xacro:include",
    "inertial",
];

const JOINT_TYPES: &[&str] = &["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical", "x"];

#[derive(Debug, Clone)]
enum Mutation {
    Delete(Index),
    Duplicate(Index),
    SwapWithNext(Index),
    Rename(Index, Index),
    Insert(Index, Index),
    DeleteAttribute(Index, Index),
    DuplicateAttribute(Index, Index),
    SetNumber(Index, Index, Index),
    SetJointType(Index, Index),
    SetName(Index, Index),
    /// Wraps an element in `NESTING[k]` levels of `<a>`.
    Nest(Index, Index),
}

/// How deep [`Mutation::Nest`] buries an element: below, around and far beyond `MAX_URDF_DEPTH`.
const NESTING: &[usize] = &[1, 30, 60, 70, 5_000];

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        1 => any::<Index>().prop_map(Mutation::Delete),
        1 => any::<Index>().prop_map(Mutation::Duplicate),
        1 => any::<Index>().prop_map(Mutation::SwapWithNext),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::Rename(a, b)),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::Insert(a, b)),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::DeleteAttribute(a, b)),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::DuplicateAttribute(a, b)),
        3 => (any::<Index>(), any::<Index>(), any::<Index>()).prop_map(|(a, b, c)| Mutation::SetNumber(a, b, c)),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::SetJointType(a, b)),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::SetName(a, b)),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::Nest(a, b)),
    ]
}

fn apply(root: &mut Element, m: &Mutation) {
    let mut all = Vec::new();
    paths(root, &mut Vec::new(), &mut all);
    if all.is_empty() {
        return;
    }
    let pick = |i: &Index| all[i.index(all.len())].clone();
    match m {
        Mutation::Delete(i) => {
            let p = pick(i);
            at(root, &p[..p.len() - 1]).children.remove(p[p.len() - 1]);
        }
        Mutation::Duplicate(i) => {
            let p = pick(i);
            let parent = at(root, &p[..p.len() - 1]);
            let copy = parent.children[p[p.len() - 1]].clone();
            parent.children.insert(p[p.len() - 1], copy);
        }
        Mutation::SwapWithNext(i) => {
            let p = pick(i);
            let parent = at(root, &p[..p.len() - 1]);
            let k = p[p.len() - 1];
            if k + 1 < parent.children.len() {
                parent.children.swap(k, k + 1);
            }
        }
        Mutation::Rename(i, t) => at(root, &pick(i)).tag = TAGS[t.index(TAGS.len())].to_owned(),
        Mutation::Insert(i, t) => {
            let tag = TAGS[t.index(TAGS.len())];
            at(root, &pick(i)).children.push(el(tag, &[("name", "new"), ("xyz", "1 2 3")], vec![]));
        }
        Mutation::DeleteAttribute(i, a) => {
            let e = at(root, &pick(i));
            if !e.attributes.is_empty() {
                let k = a.index(e.attributes.len());
                e.attributes.remove(k);
            }
        }
        Mutation::DuplicateAttribute(i, a) => {
            let e = at(root, &pick(i));
            if !e.attributes.is_empty() {
                let copy = e.attributes[a.index(e.attributes.len())].clone();
                e.attributes.push(copy);
            }
        }
        Mutation::SetNumber(i, a, v) => {
            let e = at(root, &pick(i));
            if !e.attributes.is_empty() {
                let k = a.index(e.attributes.len());
                e.attributes[k].1 = NUMBERS[v.index(NUMBERS.len())].to_owned();
            }
        }
        Mutation::SetJointType(i, t) => {
            let e = at(root, &pick(i));
            if let Some(a) = e.attributes.iter_mut().find(|(k, _)| k == "type") {
                a.1 = JOINT_TYPES[t.index(JOINT_TYPES.len())].to_owned();
            }
        }
        Mutation::Nest(i, k) => at(root, &pick(i)).nest = NESTING[k.index(NESTING.len())],
        Mutation::SetName(i, j) => {
            // Point a name or link reference at another existing name: cycles, duplicates, two parents.
            let names: Vec<String> = all
                .iter()
                .filter_map(|p| {
                    let e = at(root, p);
                    e.attributes.iter().find(|(k, _)| k == "name" || k == "link").map(|(_, v)| v.clone())
                })
                .collect();
            let e = at(root, &pick(i));
            if let (false, Some(attr)) =
                (names.is_empty(), e.attributes.iter_mut().find(|(k, _)| k == "name" || k == "link" || k == "joint"))
            {
                attr.1 = names[j.index(names.len())].clone();
            }
        }
    }
}

/// What a parsed robot must still do: answer kinematics at a few configurations without panicking.
fn exercise(robot: &Robot) {
    let n = robot.dof();
    for q in [vec![0.0; n], vec![0.3; n], vec![-1e3; n]] {
        let _ = robot.fkine(&q);
        if let Ok((_, j)) = robot.jacobian(&q, JacobianFrame::Tip) {
            assert_eq!(j.ncols(), n);
        }
        let names: Vec<String> = robot.link_names().map(str::to_owned).collect();
        for link in names {
            robot.link_pose(&q, &link).expect("a link of the chain");
        }
        let _ = robot.within_limits(&q);
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        failure_persistence: Some(Box::new(proptest::test_runner::FileFailurePersistence::WithSource("regressions"))),
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_urdfs_parse_or_give_a_typed_error(
        mutations in proptest::collection::vec(mutation(), 1..6),
        truncate in proptest::option::weighted(0.2, any::<Index>()),
    ) {
        let mut root = valid();
        for m in &mutations {
            apply(&mut root, m);
        }
        let mut text = String::from("<?xml version=\"1.0\"?>\n");
        print(&root, &mut text);
        if let Some(at) = truncate {
            let mut cut = at.index(text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text.truncate(cut);
        }
        let started = std::time::Instant::now();
        let outcome = Robot::from_urdf_str(&text, "base", "tip");
        prop_assert!(started.elapsed().as_secs_f64() < 5.0, "slow: {:?} for {text}", started.elapsed());
        match outcome {
            Ok(robot) => exercise(&robot),
            Err(e) => prop_assert_eq!(e.kind(), ErrorKind::Urdf, "{} for {}", e, text),
        }
    }
}

#[test]
fn the_unmutated_file_is_valid() {
    let mut text = String::new();
    print(&valid(), &mut text);
    let robot = Robot::from_urdf_str(&text, "base", "tip").unwrap();
    assert_eq!(robot.dof(), 3);
    assert_eq!(robot.mimic_joints().len(), 1);
    exercise(&robot);
}
