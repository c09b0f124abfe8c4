//! `<mimic>` joints: `q_mimic = multiplier · q_driver + offset`, not a degree of freedom. On the chain with
//! its driver, a mimic joint moves with it (its Jacobian column is added, times the multiplier, to the
//! driver's); with its driver off the chain it is held at `offset` (off-chain joints are at zero). Checked
//! against the same chain with the mimic tags removed (every joint free) and against finite differences.

use nalgebra::Matrix6xX;
use vs_core::math::{Mat3, Pose, Vec3};
use vs_sim::{Error, JacobianFrame, Robot};

/// `base → l1 → … → tip`: `a` revolute (a driver), `b` mimics `a` (revolute, ×−0.5, +0.3), `c` revolute
/// (a driver), `d` prismatic mimics `c` (×0.1, +0.02), `e` mimics `side` (off the chain: held at 0.4), `f`
/// mimics `d` (a mimic of a mimic: follows `c`, ×2·0.1, +2·0.02 − 0.1), then a fixed tip.
const MIMIC: &str = r#"<robot name="mimic">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="l5"/>
  <link name="l6"/><link name="tip"/><link name="s"/>
  <joint name="a" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0.2"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" velocity="1"/></joint>
  <joint name="b" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.2 0 0.1" rpy="0.3 0 0"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" velocity="1"/>
    <mimic joint="a" multiplier="-0.5" offset="0.3"/></joint>
  <joint name="c" type="continuous"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0.15 0.2" rpy="0 0.4 0"/><axis xyz="1 1 0"/></joint>
  <joint name="d" type="prismatic"><parent link="l3"/><child link="l4"/>
    <origin xyz="0.1 0 0" rpy="0 0 0.5"/><axis xyz="0 0 1"/><limit lower="0" upper="0.1" velocity="1"/>
    <mimic joint="c" multiplier="0.1" offset="0.02"/></joint>
  <joint name="e" type="revolute"><parent link="l4"/><child link="l5"/>
    <origin xyz="0 0 0.1"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" velocity="1"/>
    <mimic joint="side" offset="0.4"/></joint>
  <joint name="f" type="revolute"><parent link="l5"/><child link="l6"/>
    <origin xyz="0.05 0.05 0.05" rpy="0.1 0.2 0.3"/><axis xyz="0 -1 0"/><limit lower="-1" upper="1" velocity="1"/>
    <mimic joint="d" multiplier="2" offset="-0.1"/></joint>
  <joint name="t" type="fixed"><parent link="l6"/><child link="tip"/><origin xyz="0 0 0.12"/></joint>
  <joint name="side" type="revolute"><parent link="base"/><child link="s"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/></joint>
</robot>"#;

/// The same chain with every `<mimic>` removed: six free joints.
fn free_chain() -> Robot {
    let mut text = MIMIC.to_owned();
    while let Some(start) = text.find("<mimic") {
        let end = start + text[start..].find("/>").unwrap() + 2;
        text.replace_range(start..end, "");
    }
    Robot::from_urdf_str(&text, "base", "tip").unwrap()
}

/// The six joint values of the free chain for the two of the mimic chain.
fn expand(q: &[f64]) -> Vec<f64> {
    let (qa, qc) = (q[0], q[1]);
    let qd = 0.1 * qc + 0.02;
    vec![qa, -0.5 * qa + 0.3, qc, qd, 0.4, 2.0 * qd - 0.1]
}

fn vee(m: &Mat3) -> Vec3 {
    0.5 * Vec3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)])
}

/// The base-frame Jacobian by central finite differences of `fkine`.
fn fd_base_jacobian(chain: &Robot, q: &[f64]) -> Matrix6xX<f64> {
    let h = 1e-6;
    let r = *chain.fkine(q).unwrap().rotation.matrix();
    let mut j = Matrix6xX::zeros(q.len());
    for k in 0..q.len() {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[k] += h;
        qm[k] -= h;
        let (tp, tm) = (chain.fkine(&qp).unwrap(), chain.fkine(&qm).unwrap());
        let v = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
        let w = vee(&((tp.rotation.matrix() - tm.rotation.matrix()) / (2.0 * h) * r.transpose()));
        j.fixed_view_mut::<3, 1>(0, k).copy_from(&v);
        j.fixed_view_mut::<3, 1>(3, k).copy_from(&w);
    }
    j
}

fn pose_error(a: &Pose, b: &Pose) -> f64 {
    (a.to_homogeneous() - b.to_homogeneous()).amax()
}

#[test]
fn mimic_joints_are_not_degrees_of_freedom() {
    let chain = Robot::from_urdf_str(MIMIC, "base", "tip").unwrap();
    assert_eq!(chain.dof(), 2);
    assert_eq!(chain.joint_names().collect::<Vec<_>>(), ["a", "c"]);
    let mimics: Vec<_> = chain
        .mimic_joints()
        .iter()
        .map(|j| (j.name(), j.mimic().map(|m| (m.driver(), m.multiplier(), m.offset()))))
        .collect();
    // `e` follows a joint off the chain: held at its offset, folded like a fixed joint.
    assert_eq!(
        mimics,
        [("b", Some(("a", -0.5, 0.3))), ("d", Some(("c", 0.1, 0.02))), ("f", Some(("c", 0.2, 2.0 * 0.02 - 0.1))),]
    );
    assert!(chain.joints().iter().all(|j| j.mimic().is_none()));
    assert_eq!(chain.link_names().count(), 8);
}

#[test]
fn kinematics_follow_the_drivers() {
    let chain = Robot::from_urdf_str(MIMIC, "base", "tip").unwrap();
    let free = free_chain();
    for q in [[0.0, 0.0], [0.7, -1.3], [-1.9, 2.5], [1.2, 40.0]] {
        let full = expand(&q);
        assert!(pose_error(&chain.fkine(&q).unwrap(), &free.fkine(&full).unwrap()) < 1e-14, "{q:?}");
        for link in ["l2", "l4", "l5", "l6"] {
            let e = pose_error(&chain.link_pose(&q, link).unwrap(), &free.link_pose(&full, link).unwrap());
            assert!(e < 1e-14, "{link} at {q:?}: {e:e}");
        }
        // The chain rule: a mimic's column, times its multiplier, adds to its driver's.
        for frame in [JacobianFrame::Base, JacobianFrame::Tip, JacobianFrame::Spatial] {
            let (pose, j) = chain.jacobian(&q, frame).unwrap();
            let (_, jf) = free.jacobian(&full, frame).unwrap();
            assert!(pose_error(&pose, &chain.fkine(&q).unwrap()) == 0.0);
            let a = jf.column(0) - 0.5 * jf.column(1);
            let c = jf.column(2) + 0.1 * jf.column(3) + 0.2 * jf.column(5);
            assert!((j.column(0) - a).amax() < 1e-14 && (j.column(1) - c).amax() < 1e-14, "{frame:?} at {q:?}");
        }
        let (_, j) = chain.jacobian(&q, JacobianFrame::Base).unwrap();
        let e = (j - fd_base_jacobian(&chain, &q)).amax();
        assert!(e < 1e-8, "finite differences at {q:?}: {e:e}");
    }
}

#[test]
fn a_mimic_driver_after_its_follower_and_a_driver_that_is_fixed() {
    // `b` mimics `c`, which comes later on the chain; `d` mimics a fixed joint (q ≡ 0): held at its offset.
    let urdf = MIMIC
        .replace(r#"<mimic joint="a" multiplier="-0.5" offset="0.3"/>"#, r#"<mimic joint="c" multiplier="3"/>"#)
        .replace(r#"<mimic joint="c" multiplier="0.1" offset="0.02"/>"#, r#"<mimic joint="t" offset="0.05"/>"#);
    let chain = Robot::from_urdf_str(&urdf, "base", "tip").unwrap();
    assert_eq!(chain.joint_names().collect::<Vec<_>>(), ["a", "c"]);
    let free = free_chain();
    let q = [0.4, -0.8];
    let full = [q[0], 3.0 * q[1], q[1], 0.05, 0.4, 2.0 * 0.05 - 0.1];
    assert!(pose_error(&chain.fkine(&q).unwrap(), &free.fkine(&full).unwrap()) < 1e-14);
    let (_, j) = chain.jacobian(&q, JacobianFrame::Base).unwrap();
    assert!((j - fd_base_jacobian(&chain, &q)).amax() < 1e-8);
}

#[test]
fn the_panda_fingers_keep_working() {
    // franka_description: panda_finger_joint2 mimics panda_finger_joint1, a sibling off the chain.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/kinematics/urdf/panda.urdf");
    let right = Robot::from_urdf_file(path, "panda_link0", "panda_rightfinger").unwrap();
    let left = Robot::from_urdf_file(path, "panda_link0", "panda_leftfinger").unwrap();
    assert_eq!((right.dof(), left.dof()), (7, 8));
    assert!(right.mimic_joints().is_empty());
    // Held at its offset 0: the right finger is where the free finger joint at 0 puts it.
    let text = std::fs::read_to_string(path).unwrap().replace(r#"<mimic joint="panda_finger_joint1"/>"#, "");
    let unmimicked = Robot::from_urdf_str(&text, "panda_link0", "panda_rightfinger").unwrap();
    let q = [0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.7];
    let q8 = [q.as_slice(), &[0.0]].concat();
    assert!(pose_error(&right.fkine(&q).unwrap(), &unmimicked.fkine(&q8).unwrap()) < 1e-15);
}

#[test]
fn bad_mimic_tags_are_typed_errors() {
    let cases = [
        (r#"<mimic joint="a" multiplier="-0.5" offset="0.3"/>"#, r#"<mimic joint="ghost"/>"#, "b", "not declared"),
        (r#"<mimic joint="a" multiplier="-0.5" offset="0.3"/>"#, r#"<mimic joint="b"/>"#, "b", "cycle"),
        (r#"<mimic joint="c" multiplier="0.1" offset="0.02"/>"#, r#"<mimic joint="f"/>"#, "d", "cycle"),
    ];
    for (from, to, joint, why) in cases {
        let err = Robot::from_urdf_str(&MIMIC.replace(from, to), "base", "tip").unwrap_err();
        assert!(matches!(&err, Error::InvalidMimic { joint: j, .. } if j == joint), "{to}: {err:?}");
        assert!(
            err.to_string().contains(&format!("joint `{joint}` <mimic>")) && err.to_string().contains(why),
            "{err}"
        );
        assert_eq!(err.kind(), vs_core::error::ErrorKind::Urdf);
    }
    // A driver that is not one-dimensional.
    let urdf = MIMIC.replace(r#"name="side" type="revolute""#, r#"name="side" type="floating""#);
    let err = Robot::from_urdf_str(&urdf, "base", "tip").unwrap_err();
    assert!(matches!(&err, Error::InvalidMimic { joint, .. } if joint == "e") && err.to_string().contains("floating"));
    // Non-finite numbers.
    for (tag, attribute) in [
        (r#"<mimic joint="a" multiplier="inf" offset="0.3"/>"#, "<mimic multiplier>"),
        (r#"<mimic joint="a" multiplier="-0.5" offset="nan"/>"#, "<mimic offset>"),
    ] {
        let urdf = MIMIC.replace(r#"<mimic joint="a" multiplier="-0.5" offset="0.3"/>"#, tag);
        let err = Robot::from_urdf_str(&urdf, "base", "tip").unwrap_err();
        assert!(
            matches!(&err, Error::NonFiniteValue { element, .. } if element == &format!("joint `b` {attribute}")),
            "{err}"
        );
    }
    // Off the chain a broken mimic does not matter (as other off-chain values), nor does a mimic on a fixed
    // joint (TALOS's grippers).
    let urdf = MIMIC.replace(r#"<mimic joint="side" offset="0.4"/>"#, "").replace(
        r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/></joint>
</robot>"#,
        r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1"/><mimic joint="ghost"/></joint>
</robot>"#,
    );
    assert!(urdf.contains(r#"<mimic joint="ghost"/>"#));
    assert_eq!(Robot::from_urdf_str(&urdf, "base", "tip").unwrap().dof(), 3);
    let urdf =
        MIMIC.replace(r#"<origin xyz="0 0 0.12"/></joint>"#, r#"<origin xyz="0 0 0.12"/><mimic joint="a"/></joint>"#);
    assert_eq!(Robot::from_urdf_str(&urdf, "base", "tip").unwrap().mimic_joints().len(), 3);
}
