//! The URDF chain against pinocchio 4.1: for every case of `kinematics_public.json` (all samples and
//! `zero_config`) the tip pose, the intermediate link pose and the LOCAL, LOCAL_WORLD_ALIGNED and WORLD
//! Jacobians agree to 1e-10 absolute. The data (URDFs and pinocchio's values) is the repo's copy in
//! `tests/data/kinematics` (see its README); the test fails if it is missing.

use nalgebra::Matrix6xX;
use serde_json::Value;
use std::path::PathBuf;
use vs_core::math::{Mat4, Pose};
use vs_sim::{JacobianFrame, JointType, Robot};

const TOL: f64 = 1e-10;

fn reference_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/kinematics")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(|x| x.as_f64().expect("number")).collect()
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().expect("rows").iter().map(floats).collect()
}

fn pose_error(pose: &Pose, reference: &Value) -> f64 {
    let m: Mat4 = pose.to_homogeneous();
    let r = matrix(reference);
    let mut e = 0.0_f64;
    for (i, row) in r.iter().enumerate() {
        for (j, &x) in row.iter().enumerate() {
            e = e.max((m[(i, j)] - x).abs());
        }
    }
    e
}

fn jacobian_error(j: &Matrix6xX<f64>, reference: &Value) -> f64 {
    let r = matrix(reference);
    assert_eq!(r.len(), 6);
    let mut e = 0.0_f64;
    for (i, row) in r.iter().enumerate() {
        assert_eq!(row.len(), j.ncols());
        for (k, &x) in row.iter().enumerate() {
            e = e.max((j[(i, k)] - x).abs());
        }
    }
    e
}

#[test]
fn matches_pinocchio_on_every_public_case() {
    let dir = reference_dir();
    let json = dir.join("kinematics_public.json");
    let text = std::fs::read_to_string(&json).unwrap_or_else(|e| panic!("{}: {e}", json.display()));
    let data: Value = serde_json::from_str(&text).expect("parse json");
    let cases = data["cases"].as_array().expect("cases");
    assert_eq!(cases.len(), 9, "the nine public chains");

    let mut worst = [0.0_f64; 5]; // tip pose, intermediate pose, local, lwa, world
    let mut checked = 0;
    for case in cases {
        let id = case["id"].as_str().expect("id");
        let urdf = dir.join("urdf").join(case["urdf"].as_str().expect("urdf"));
        let base = case["base_link"].as_str().expect("base");
        let tip = case["tip_link"].as_str().expect("tip");
        let chain = Robot::from_urdf_file(&urdf, base, tip).unwrap_or_else(|e| panic!("{id}: {e}"));

        // The model: joint order, types, limits, links.
        let n = case["n_joints"].as_u64().expect("n") as usize;
        assert_eq!(chain.dof(), n, "{id}");
        let names: Vec<&str> = case["joint_names"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
        assert_eq!(chain.joint_names().collect::<Vec<_>>(), names, "{id}");
        let links: Vec<&str> = case["chain_links"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
        assert_eq!(chain.link_names().collect::<Vec<_>>(), links, "{id}");
        for (k, joint) in chain.joints().iter().enumerate() {
            let ty = case["joint_types"][k].as_str().unwrap();
            let expected = match ty {
                "revolute" => JointType::Revolute,
                "continuous" => JointType::Continuous,
                "prismatic" => JointType::Prismatic,
                other => panic!("{id}: unexpected type {other}"),
            };
            assert_eq!(joint.joint_type(), expected, "{id} joint {k}");
            let limits = joint.position_limits();
            if expected == JointType::Continuous {
                assert_eq!(limits, None, "{id}: continuous joints are unlimited");
            } else {
                let l = limits.expect("limits");
                assert_eq!(l.lower, case["joint_lower"][k].as_f64().unwrap(), "{id} joint {k}");
                assert_eq!(l.upper, case["joint_upper"][k].as_f64().unwrap(), "{id} joint {k}");
            }
        }

        let intermediate = case["intermediate_link"].as_str().expect("intermediate");
        let samples = case["samples"].as_array().expect("samples").iter().chain(std::iter::once(&case["zero_config"]));
        for sample in samples {
            let q = floats(&sample["q"]);
            let pose = chain.fkine(&q).expect("fkine");
            let mid = chain.link_pose(&q, intermediate).expect("link pose");
            let (pose_l, j_l) = chain.jacobian(&q, JacobianFrame::Tip).expect("local");
            let (_, j_b) = chain.jacobian(&q, JacobianFrame::Base).expect("lwa");
            let (_, j_w) = chain.jacobian(&q, JacobianFrame::Spatial).expect("world");
            assert_eq!(pose_l, pose, "{id}: the Jacobian's pose is fkine's");
            let errors = [
                pose_error(&pose, &sample["tip_pose"]),
                pose_error(&mid, &sample["intermediate_pose"]),
                jacobian_error(&j_l, &sample["jacobian_local"]),
                jacobian_error(&j_b, &sample["jacobian_local_world_aligned"]),
                jacobian_error(&j_w, &sample["jacobian_world"]),
            ];
            for (w, e) in worst.iter_mut().zip(errors) {
                assert!(e <= TOL, "{id} q={q:?}: error {e:e} > {TOL:e} ({errors:?})");
                *w = w.max(e);
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 9 * 11, "10 samples and zero_config per chain");
    eprintln!(
        "pinocchio: {checked} configurations; max abs error tip pose {:.1e}, intermediate pose {:.1e}, \
         J_local {:.1e}, J_lwa {:.1e}, J_world {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4]
    );
}
