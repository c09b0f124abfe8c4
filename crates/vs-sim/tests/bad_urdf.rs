//! Bad URDF never panics: each defect yields its own error variant and a message naming the element.

use nalgebra::Vector3 as Vec3;
use vs_sim::{Error, Robot};

/// A valid chain `base → l1 → tip` (joints `j1` revolute, `j2` continuous) plus `extra` elements, with `j1`'s
/// `<origin>`, `<axis>` and `<limit>` replaceable.
fn robot_with(j1_inner: &str, extra: &str) -> String {
    format!(
        r#"<?xml version="1.0"?>
<robot name="bad">
  <link name="base"/>
  <link name="l1"/>
  <link name="tip"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    {j1_inner}
  </joint>
  <joint name="j2" type="continuous">
    <parent link="l1"/>
    <child link="tip"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  {extra}
</robot>"#
    )
}

const J1: &str = r#"<origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

fn robot(extra: &str) -> String {
    robot_with(J1, extra)
}

fn build(urdf: &str) -> Result<Robot, Error> {
    Robot::from_urdf_str(urdf, "base", "tip")
}

fn message(err: &Error) -> String {
    err.to_string()
}

#[test]
fn the_template_is_valid() {
    let chain = build(&robot("")).unwrap();
    assert_eq!(chain.dof(), 2);
}

#[test]
fn malformed_xml() {
    let err = build("<robot name='x'><link name='a'></robot>").unwrap_err();
    assert!(matches!(err, Error::MalformedUrdf { .. }), "{err:?}");
    let m = message(&err);
    assert!(m.contains("</link>") && m.contains("line 1"), "{m}");

    let err = build("not xml at all").unwrap_err();
    assert!(matches!(err, Error::MalformedUrdf { .. }) && message(&err).contains("<robot>"), "{err}");

    let err = build(&robot("<link name='open'>")).unwrap_err();
    assert!(matches!(err, Error::MalformedUrdf { .. }), "{err:?}");

    let err = build("<link name='base'/>").unwrap_err();
    assert!(matches!(&err, Error::MalformedUrdf { element: Some(e), .. } if e.contains("<link>")), "{err:?}");
    assert!(message(&err).contains("root element must be <robot>"));
}

#[test]
fn unparsable_elements_are_located() {
    // A misspelt joint type fails in urdf-rs for the whole file; the message names the joint and the line.
    let err = build(&robot(
        r#"<link name="x"/><joint name="typo" type="revolut"><parent link="tip"/><child link="x"/></joint>"#,
    ))
    .unwrap_err();
    match &err {
        Error::MalformedUrdf { element: Some(e), message, .. } => {
            assert!(e.contains(r#"<joint name="typo">"#) && e.contains("line 18"), "{e}");
            assert!(message.contains("revolut"), "{message}");
        }
        other => panic!("{other:?}"),
    }
    assert!(message(&err).contains("typo"));

    let err = build(&robot_with(r#"<origin xyz="1 2"/>"#, "")).unwrap_err();
    assert!(matches!(&err, Error::MalformedUrdf { element: Some(e), .. } if e.contains("j1")), "{err}");
    let err = build(&robot_with(r#"<limit lower="0" upper="abc" velocity="1"/>"#, "")).unwrap_err();
    assert!(matches!(&err, Error::MalformedUrdf { element: Some(e), .. } if e.contains("j1")), "{err}");
    let err = build(&robot(r#"<joint name="orphan" type="fixed"><parent link="tip"/></joint>"#)).unwrap_err();
    assert!(
        matches!(&err, Error::MalformedUrdf { element: Some(e), message, .. }
        if e.contains("orphan") && message.contains("child")),
        "{err}"
    );
}

#[test]
fn floating_and_planar_joints_on_the_chain_are_errors() {
    for ty in ["floating", "planar", "spherical"] {
        let urdf = robot("").replace(r#"name="j2" type="continuous""#, &format!(r#"name="j2" type="{ty}""#));
        let err = build(&urdf).unwrap_err();
        assert!(matches!(&err, Error::UnsupportedJointType { joint, joint_type } if joint == "j2" && joint_type == ty));
        let m = message(&err);
        assert!(m.contains("`j2`") && m.contains(ty), "{m}");
    }
}

#[test]
fn floating_and_planar_joints_off_the_chain_are_fine() {
    let urdf = robot(
        r#"<link name="free"/><link name="slide"/>
        <joint name="f" type="floating"><parent link="base"/><child link="free"/></joint>
        <joint name="p" type="planar"><parent link="l1"/><child link="slide"/><axis xyz="0 0 1"/></joint>"#,
    );
    assert_eq!(build(&urdf).unwrap().dof(), 2);
}

#[test]
fn missing_parent_or_child_link() {
    let err = build(&robot(
        r#"<link name="x"/><joint name="dangling" type="fixed"><parent link="ghost"/><child link="x"/></joint>"#,
    ))
    .unwrap_err();
    assert!(
        matches!(&err, Error::MissingLink { joint, role: "parent", link } if joint == "dangling" && link == "ghost")
    );
    let m = message(&err);
    assert!(m.contains("`dangling`") && m.contains("`ghost`") && m.contains("parent"), "{m}");

    let err =
        build(&robot(r#"<joint name="to_nowhere" type="fixed"><parent link="tip"/><child link="ghost"/></joint>"#))
            .unwrap_err();
    assert!(matches!(&err, Error::MissingLink { role: "child", .. }), "{err}");
}

#[test]
fn cycles_anywhere_in_the_file() {
    // A loop a → b → c → a off the chain.
    let err = build(&robot(
        r#"<link name="a"/><link name="b"/><link name="c"/>
        <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
        <joint name="bc" type="fixed"><parent link="b"/><child link="c"/></joint>
        <joint name="ca" type="fixed"><parent link="c"/><child link="a"/></joint>"#,
    ))
    .unwrap_err();
    match &err {
        Error::Cycle { links } => {
            assert_eq!(links.len(), 4);
            assert_eq!(links.first(), links.last());
            for l in ["a", "b", "c"] {
                assert!(links.iter().any(|x| x == l), "{links:?}");
            }
        }
        other => panic!("{other:?}"),
    }
    assert!(message(&err).contains("cycle"), "{err}");

    // A link that is its own parent.
    let err =
        build(&robot(r#"<link name="a"/><joint name="aa" type="fixed"><parent link="a"/><child link="a"/></joint>"#))
            .unwrap_err();
    assert!(matches!(&err, Error::Cycle { links } if links == &["a", "a"]), "{err:?}");

    // A loop closing back onto the chain: the base gets a second parent.
    let err = build(&robot(r#"<joint name="back" type="fixed"><parent link="tip"/><child link="base"/></joint>"#))
        .unwrap_err();
    assert!(matches!(&err, Error::Cycle { .. }), "{err:?}");

    // Closing onto a link that already has a parent is reported as not a tree.
    let err = build(&robot(r#"<joint name="again" type="fixed"><parent link="tip"/><child link="l1"/></joint>"#))
        .unwrap_err();
    assert!(
        matches!(&err, Error::MultipleParents { link, first, second } if link == "l1" && first == "j1" && second == "again")
    );
}

#[test]
fn duplicate_names() {
    let err = build(&robot(r#"<link name="l1"/>"#)).unwrap_err();
    assert!(matches!(&err, Error::DuplicateLink { link } if link == "l1") && message(&err).contains("`l1`"));
    let err =
        build(&robot(r#"<link name="x"/><joint name="j2" type="fixed"><parent link="tip"/><child link="x"/></joint>"#))
            .unwrap_err();
    assert!(matches!(&err, Error::DuplicateJoint { joint } if joint == "j2"), "{err}");
}

#[test]
fn base_or_tip_not_found() {
    let urdf = robot("");
    let err = Robot::from_urdf_str(&urdf, "nope", "tip").unwrap_err();
    assert!(matches!(&err, Error::LinkNotFound { role: "base", link, .. } if link == "nope"));
    assert!(message(&err).contains("base link `nope`"), "{err}");
    let err = Robot::from_urdf_str(&urdf, "base", "nope").unwrap_err();
    assert!(matches!(&err, Error::LinkNotFound { role: "tip", .. }), "{err}");
    assert!(message(&err).contains("tip link `nope`"), "{err}");
}

#[test]
fn tip_not_below_base() {
    let urdf =
        robot(r#"<link name="side"/><joint name="s" type="fixed"><parent link="base"/><child link="side"/></joint>"#);
    // Reversed.
    let err = Robot::from_urdf_str(&urdf, "tip", "base").unwrap_err();
    assert!(
        matches!(&err, Error::TipNotBelowBase { base, tip, root } if base == "tip" && tip == "base" && root == "base")
    );
    assert!(message(&err).contains("`base` is not below base link `tip`"), "{err}");
    // A sibling branch.
    let err = Robot::from_urdf_str(&urdf, "side", "tip").unwrap_err();
    assert!(matches!(&err, Error::TipNotBelowBase { .. }), "{err}");
    // But a base below the root is fine.
    assert_eq!(Robot::from_urdf_str(&urdf, "l1", "tip").unwrap().dof(), 1);
}

#[test]
fn non_finite_numbers_on_the_chain() {
    let cases = [
        (r#"<origin xyz="0 nan 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/>"#, "<origin xyz>"),
        (r#"<origin xyz="0 inf 0.1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/>"#, "<origin xyz>"),
        (r#"<origin rpy="0 0 NaN"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/>"#, "<origin rpy>"),
        (r#"<origin rpy="-inf 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/>"#, "<origin rpy>"),
        (r#"<axis xyz="0 nan 1"/><limit lower="-1" upper="1" velocity="1"/>"#, "<axis xyz>"),
        (r#"<axis xyz="0 0 1"/><limit lower="nan" upper="1" velocity="1"/>"#, "<limit lower>"),
        (r#"<axis xyz="0 0 1"/><limit lower="-1" upper="nan" velocity="1"/>"#, "<limit upper>"),
        (r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="nan"/>"#, "<limit velocity>"),
        (r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="nan"/>"#, "<limit effort>"),
    ];
    for (inner, element) in cases {
        let err = build(&robot_with(inner, "")).unwrap_err();
        match &err {
            Error::NonFiniteValue { element: e, value } => {
                assert_eq!(e, &format!("joint `j1` {element}"));
                assert!(!value.is_finite());
            }
            other => panic!("{inner}: {other:?}"),
        }
        assert!(message(&err).contains("joint `j1`") && message(&err).contains(element), "{err}");
    }
    // A NaN in a fixed joint of the chain is also caught.
    let urdf = robot(
        r#"<link name="t2"/><joint name="fx" type="fixed"><parent link="tip"/><child link="t2"/><origin xyz="nan 0 0"/></joint>"#,
    );
    let err = Robot::from_urdf_str(&urdf, "base", "t2").unwrap_err();
    assert!(matches!(&err, Error::NonFiniteValue { element, .. } if element == "joint `fx` <origin xyz>"), "{err}");
    // Off the chain it does not matter.
    assert!(build(&urdf).is_ok());
}

#[test]
fn zero_axis_on_a_movable_joint() {
    let err = build(&robot_with(r#"<axis xyz="0 0 0"/><limit lower="-1" upper="1" velocity="1"/>"#, "")).unwrap_err();
    assert!(matches!(&err, Error::ZeroAxis { joint, .. } if joint == "j1"), "{err}");
    assert!(message(&err).contains("joint `j1` <axis xyz>"), "{err}");
    // On a fixed joint a zero axis is common and harmless.
    let urdf = robot(
        r#"<link name="t2"/><joint name="fx" type="fixed"><parent link="tip"/><child link="t2"/><axis xyz="0 0 0"/></joint>"#,
    );
    assert!(Robot::from_urdf_str(&urdf, "base", "t2").is_ok());
}

#[test]
fn inconsistent_limits() {
    let err = build(&robot_with(r#"<axis xyz="0 0 1"/><limit lower="1" upper="-1" velocity="1"/>"#, "")).unwrap_err();
    assert!(matches!(&err, Error::InvalidLimit { joint, attribute: "upper", .. } if joint == "j1"), "{err}");
    assert!(message(&err).contains("joint `j1` <limit upper>"), "{err}");
    let err = build(&robot_with(r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="-2"/>"#, "")).unwrap_err();
    assert!(matches!(&err, Error::InvalidLimit { attribute: "velocity", .. }), "{err}");
    let err =
        build(&robot_with(r#"<axis xyz="0 0 1"/><limit lower="inf" upper="inf" velocity="1"/>"#, "")).unwrap_err();
    assert!(matches!(&err, Error::InvalidLimit { attribute: "lower", .. }), "{err}");
}

#[test]
fn urdf_1_2_omitted_limits_are_infinite() {
    // URDF ≥ 1.2 reads an omitted bound as no bound (urdf-rs gives ±inf): accepted on the unbounded side.
    let urdf = robot_with(r#"<axis xyz="0 0 1"/><limit upper="1" effort="1" velocity="1"/>"#, "")
        .replace(r#"<robot name="bad">"#, r#"<robot name="bad" version="1.2">"#);
    let chain = build(&urdf).unwrap();
    let l = chain.joints()[0].position_limits().unwrap();
    assert_eq!((l.lower, l.upper), (f64::NEG_INFINITY, 1.0));
    // A `velocity="0"` reads as no velocity bound (as MoveIt does).
    let chain = build(&robot_with(r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="0"/>"#, "")).unwrap();
    assert_eq!(chain.joints()[0].velocity_limit(), None);
}

#[test]
fn missing_file() {
    let err = Robot::from_urdf_file("/definitely/not/here.urdf", "base", "tip").unwrap_err();
    assert!(matches!(&err, Error::Io { .. }), "{err:?}");
    assert!(message(&err).contains("/definitely/not/here.urdf"), "{err}");
}

#[test]
fn package_meshes_are_ignored() {
    let urdf = robot(
        r#"<link name="meshy"><visual><geometry><mesh filename="package://no-such-package/m.stl"/></geometry></visual></link>
        <joint name="m" type="fixed"><parent link="tip"/><child link="meshy"/></joint>"#,
    );
    assert_eq!(Robot::from_urdf_str(&urdf, "base", "meshy").unwrap().dof(), 2);
}

#[test]
fn mutated_documents_never_panic() {
    // Truncations and byte edits of a valid file: any outcome but a panic.
    let text = vs_sim::robot::PANDA_LIKE_URDF;
    let chars: Vec<char> = text.chars().collect();
    let mut seed = 0x2545_F491_4F6C_DD1D_u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for i in 0..400 {
        let mut s = chars.clone();
        if i % 2 == 0 {
            s.truncate(next() as usize % s.len());
        } else {
            for _ in 0..1 + next() % 4 {
                let p = next() as usize % s.len();
                let c = b"<>/=\" a0.-nNe&;!?"[(next() % 17) as usize] as char;
                match next() % 3 {
                    0 => {
                        s.remove(p);
                    }
                    1 => s.insert(p, c),
                    _ => s[p] = c,
                }
            }
        }
        let s: String = s.into_iter().collect();
        let _ = Robot::from_urdf_str(&s, "panda_link0", "panda_hand");
    }
}

// ------------------------------------------------------------------ resource bounds

/// The geometry a `<visual>` needs.
const GEOMETRY: &str = r#"<geometry><box size="1 1 1"/></geometry>"#;

/// `depth` nested `<a>` elements.
fn nested(depth: usize) -> String {
    format!("{}{}", "<a>".repeat(depth), "</a>".repeat(depth))
}

#[test]
fn deep_nesting_is_a_typed_error_not_a_stack_overflow() {
    use vs_sim::robot::MAX_URDF_DEPTH;
    // 20 000 levels overflowed the stack of urdf-rs's recursive passes (a segfault, not an error).
    for urdf in [
        robot(&nested(20_000)),
        robot(&format!(r#"<link name="deep"><visual>{GEOMETRY}{}</visual></link>"#, nested(20_000))),
        // Unclosed: the bound comes before any well-formedness check.
        robot(&"<a>".repeat(20_000)),
    ] {
        let err = build(&urdf).unwrap_err();
        match &err {
            Error::MalformedUrdf { element: Some(e), message, .. } => {
                assert!(e.starts_with("<a> at line"), "{e}");
                let depth = MAX_URDF_DEPTH + 1;
                assert!(message.contains(&format!("{depth} levels")), "{message}");
                assert!(message.contains(&format!("limit is {MAX_URDF_DEPTH}")), "{message}");
            }
            other => panic!("{other:?}"),
        }
    }
    // At the limit (the root <robot> is level 1) the file is read, nesting inside a link included.
    assert_eq!(build(&robot(&nested(MAX_URDF_DEPTH - 1))).unwrap().dof(), 2);
    let deep_link = format!(r#"<link name="deep"><visual>{GEOMETRY}{}</visual></link>"#, nested(MAX_URDF_DEPTH - 3));
    assert_eq!(build(&robot(&deep_link)).unwrap().dof(), 2);
    assert!(build(&robot(&nested(MAX_URDF_DEPTH))).is_err());
}

#[test]
fn oversized_text_is_rejected_before_parsing() {
    use vs_sim::robot::MAX_URDF_BYTES;
    let mut urdf = robot("");
    let pad = MAX_URDF_BYTES + 1 - urdf.len() - "<!---->".len();
    urdf.push_str(&format!("<!--{}-->", " ".repeat(pad)));
    assert_eq!(urdf.len(), MAX_URDF_BYTES + 1);
    let t = std::time::Instant::now();
    let err = build(&urdf).unwrap_err();
    assert!(t.elapsed().as_secs_f64() < 1.0, "{:?}", t.elapsed());
    match &err {
        Error::MalformedUrdf { element: None, message, .. } => {
            assert!(message.contains(&format!("limit of {MAX_URDF_BYTES} bytes")), "{message}");
        }
        other => panic!("{other:?}"),
    }

    // A file that large is not read into memory: a sparse file of 4 GiB fails at once.
    let path = std::env::temp_dir().join(format!("vs-sim-oversized-{}.urdf", std::process::id()));
    let file = std::fs::File::create(&path).unwrap();
    file.set_len(4 << 30).unwrap();
    drop(file);
    let t = std::time::Instant::now();
    let err = Robot::from_urdf_file(&path, "base", "tip").unwrap_err();
    let elapsed = t.elapsed();
    std::fs::remove_file(&path).unwrap();
    assert!(elapsed.as_secs_f64() < 1.0, "{elapsed:?}");
    assert!(
        matches!(&err, Error::MalformedUrdf { origin, message, .. }
            if origin.contains("vs-sim-oversized") && message.contains(&format!("limit of {MAX_URDF_BYTES} bytes"))),
        "{err}"
    );
}

#[test]
fn entity_declarations_are_rejected_not_expanded() {
    // The billion laughs: ten levels of ten references expand to 10⁹ copies.
    let mut dtd = String::from("<!ENTITY lol0 \"lol\">\n");
    for i in 1..10 {
        let refs = format!("&lol{};", i - 1).repeat(10);
        dtd.push_str(&format!("<!ENTITY lol{i} \"{refs}\">\n"));
    }
    let bomb = format!("<?xml version=\"1.0\"?>\n<!DOCTYPE robot [\n{dtd}]>\n")
        + &robot("").replace("<?xml version=\"1.0\"?>\n", "").replace(r#"name="l1""#, r#"name="&lol9;""#);
    let t = std::time::Instant::now();
    let err = build(&bomb).unwrap_err();
    assert!(t.elapsed().as_secs_f64() < 1.0, "{:?}", t.elapsed());
    assert!(matches!(&err, Error::MalformedUrdf { message, .. } if message.contains("<!ENTITY")), "{err}");
    // An external entity (XXE) is rejected the same way, whatever it points at.
    let xxe = robot("").replace(
        "<?xml version=\"1.0\"?>\n",
        "<?xml version=\"1.0\"?>\n<!DOCTYPE robot [<!ENTITY x SYSTEM \"file:///etc/passwd\">]>\n",
    );
    assert!(matches!(build(&xxe), Err(Error::MalformedUrdf { .. })));
    // A DOCTYPE without declarations is harmless and read as before.
    let plain = robot("").replace("<?xml version=\"1.0\"?>\n", "<?xml version=\"1.0\"?>\n<!DOCTYPE robot>\n");
    assert_eq!(build(&plain).unwrap().dof(), 2);
}

#[test]
fn a_long_chain_is_read_and_evaluated_without_deep_recursion() {
    // 10 000 joints in a line, in reverse file order; runs on a test thread's 2 MiB stack.
    let n = 10_000;
    let mut urdf = String::from(r#"<robot name="snake"><link name="l0"/>"#);
    for i in (1..=n).rev() {
        let ty = if i % 2 == 0 { "revolute" } else { "fixed" };
        urdf.push_str(&format!(
            r#"<link name="l{i}"/><joint name="j{i}" type="{ty}"><parent link="l{}"/><child link="l{i}"/>
            <origin xyz="0 0 0.001"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" velocity="1"/></joint>"#,
            i - 1
        ));
    }
    urdf.push_str("</robot>");
    let chain = Robot::from_urdf_str(&urdf, "l0", &format!("l{n}")).unwrap();
    assert_eq!(chain.dof(), n / 2);
    let q = vec![0.0; n / 2];
    assert!((chain.fkine(&q).unwrap().translation.z - n as f64 * 0.001).abs() < 1e-9);
    let (_, j) = chain.jacobian(&q, vs_sim::JacobianFrame::Base).unwrap();
    assert_eq!(j.ncols(), n / 2);
    assert!((chain.link_pose(&q, "l5000").unwrap().translation.z - 5.0).abs() < 1e-9);
    // A long cycle is found without recursion too.
    let cyclic = urdf.replace(r#"<robot name="snake"><link name="l0"/>"#, r#"<robot name="snake"><link name="l0"/><joint name="back" type="fixed"><parent link="l10000"/><child link="l0"/></joint>"#);
    assert!(matches!(Robot::from_urdf_str(&cyclic, "l0", "l10000"), Err(Error::Cycle { .. })));
}

// ------------------------------------------------------------------ joint semantics

#[test]
fn revolute_and_prismatic_joints_need_a_limit() {
    for version in ["", r#" version="1.2""#] {
        for ty in ["revolute", "prismatic"] {
            let urdf = robot_with(r#"<axis xyz="0 0 1"/>"#, "")
                .replace(r#"name="j1" type="revolute""#, &format!(r#"name="j1" type="{ty}""#))
                .replace(r#"<robot name="bad">"#, &format!(r#"<robot name="bad"{version}>"#));
            let err = build(&urdf).unwrap_err();
            assert!(matches!(&err, Error::MissingLimit { joint, joint_type } if joint == "j1" && *joint_type == ty));
            assert_eq!(
                message(&err),
                format!("{ty} joint `j1` has no <limit> (required by the URDF spec for revolute and prismatic joints)")
            );
            assert_eq!(err.kind(), vs_core::error::ErrorKind::Urdf);
        }
    }
    // A <limit> that is not the joint's own child does not count.
    let urdf = robot_with(r#"<axis xyz="0 0 1"/><!-- <limit lower="-1" upper="1" velocity="1"/> -->"#, "");
    assert!(matches!(build(&urdf), Err(Error::MissingLimit { .. })));
    // An explicit lower == upper stays legal (a joint locked on purpose), and continuous joints need none.
    let urdf = robot_with(r#"<axis xyz="0 0 1"/><limit lower="0.2" upper="0.2" velocity="1"/>"#, "");
    let chain = build(&urdf).unwrap();
    let l = chain.joints()[0].position_limits().unwrap();
    assert_eq!((l.lower, l.upper), (0.2, 0.2));
    assert_eq!(chain.joints()[1].joint_type(), vs_sim::JointType::Continuous);
    // Off the chain a missing <limit> does not matter.
    let urdf = robot(
        r#"<link name="x"/><joint name="loose" type="revolute"><parent link="tip"/><child link="x"/><axis xyz="0 0 1"/></joint>"#,
    );
    assert_eq!(build(&urdf).unwrap().dof(), 2);
}

#[test]
fn huge_axes_are_normalised_not_zeroed() {
    // ‖(1e300, 1e300, 0)‖² overflows: the axis must still come out as (1, 1, 0)/√2, not as (0, 0, 0).
    let with_axis =
        |axis: &str| robot_with(&format!(r#"<axis xyz="{axis}"/><limit lower="-1" upper="1" velocity="1"/>"#), "");
    for (axis, expected) in [("1e300 1e300 0", Vec3::new(1.0, 1.0, 0.0)), ("0 -1e308 1e308", Vec3::new(0.0, -1.0, 1.0))]
    {
        let chain = build(&with_axis(axis)).unwrap();
        let a = chain.joints()[0].axis().into_inner();
        assert!((a - expected.normalize()).norm() < 1e-15, "{axis}: {a:?}");
        assert!(chain.jacobian(&[0.3, 0.0], vs_sim::JacobianFrame::Base).unwrap().1.column(0).norm() > 0.5);
    }
    // Tiny axes stay zero axes (below 1e-12), whatever the rounding of their squares.
    assert!(matches!(build(&with_axis("1e-200 0 0")), Err(Error::ZeroAxis { .. })));
}

#[test]
fn placements_that_overflow_when_folded_are_errors() {
    // Two finite offsets of 1e308 along x add up to +inf once the fixed joints are folded.
    let urdf = robot(
        r#"<link name="f1"/><link name="f2"/>
        <joint name="fa" type="fixed"><parent link="tip"/><child link="f1"/><origin xyz="1e308 0 0"/></joint>
        <joint name="fb" type="fixed"><parent link="f1"/><child link="f2"/><origin xyz="1e308 0 0"/></joint>"#,
    );
    let err = Robot::from_urdf_str(&urdf, "base", "f2").unwrap_err();
    assert!(matches!(&err, Error::NonFiniteValue { element, .. } if element.contains("`fb`")), "{err}");
}
