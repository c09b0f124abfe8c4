//! Replays ViSP 3.5's closed-loop runs of scenario A (`tests/data/visp_run_A_*.json`) and matches every
//! iteration's velocity to 1e-6: IBVS with current, desired and mean interaction, the two position-based
//! laws and 2½-D, through the generic `Servo` (and, for the position-based and 2½-D laws, also through
//! their closed forms).
//!
//! Free-flying camera as in SCENARIO.md: `cMo(k+1) = exp_se3(v(k), dt)⁻¹ cMo(k)`, integrated with our own
//! velocities (not ViSP's), so the comparison also covers 400 steps of accumulated drift.

mod common;

use common::{num, nums};
use serde_json::Value;
use vs_core::features::{Select, point::Point};
use vs_core::gain::Gain;
use vs_core::law::{InteractionSource, Servo};
use vs_core::math::{Pose, Vec3, Vec6, pose_from_parts};
use vs_core::pbvs::{PbvsKind, PositionBased, TwoHalfD, pbvs_stack, theta_u_feature};
use vs_core::se3::exp_se3;
use vs_core::solve::{Method, Solver};
use vs_core::stack::Stack;
use vs_core::theta_u::{RotationKind, rotation};

const TOL: f64 = 1e-6;

fn run(law: &str) -> Value {
    let path = format!("{}/tests/data/visp_run_A_{law}.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(&path).expect("read run")).expect("parse run")
}

fn pose6(p: &[f64]) -> Pose {
    pose_from_parts(&Vec3::new(p[0], p[1], p[2]), &rotation(&Vec3::new(p[3], p[4], p[5])))
}

fn object_points() -> [Vec3; 4] {
    [Vec3::new(-0.1, -0.1, 0.0), Vec3::new(0.1, -0.1, 0.0), Vec3::new(0.1, 0.1, 0.0), Vec3::new(-0.1, 0.1, 0.0)]
}

/// Replays a run: `velocity(k, cMo)` gives our v; returns the largest |Δv| and |Δ pose| over all iterations.
fn replay(law: &str, mut velocity: impl FnMut(usize, &Pose, &Pose) -> Vec6) -> (f64, f64) {
    let r = run(law);
    let meta = &r["meta"];
    assert_eq!(meta["law"], law);
    let dt = num(&meta["dt"]);
    let lambda = num(&meta["lambda"]);
    assert_eq!((dt, lambda), (0.04, 0.5));
    let cd_from_o = pose6(&nums(&meta["cdMo"]));
    let mut c_from_o = pose6(&nums(&meta["cMo_initial"]));
    let its = r["iterations"].as_array().expect("iterations");
    assert_eq!(its.len(), 400);
    let (mut max_dv, mut max_dpose) = (0.0f64, 0.0f64);
    for (k, it) in its.iter().enumerate() {
        let rec_pose = nums(&it["cMo"]);
        let ours = [c_from_o.translation.vector.x, c_from_o.translation.vector.y, c_from_o.translation.vector.z];
        for i in 0..3 {
            max_dpose = max_dpose.max((ours[i] - rec_pose[i]).abs());
        }
        let v = velocity(k, &c_from_o, &cd_from_o);
        let want = nums(&it["v"]);
        let dv = (0..6).map(|i| (v[i] - want[i]).abs()).fold(0.0, f64::max);
        assert!(dv <= TOL, "{law}: iteration {k}: |Δv| = {dv:e}\n ours {v:?}\n visp {want:?}");
        max_dv = max_dv.max(dv);
        c_from_o = exp_se3(&v, dt).inverse() * c_from_o;
    }
    let final_pose = nums(&meta["cMo_final_after_last_step"]);
    for (ours, want) in c_from_o.translation.vector.iter().zip(&final_pose) {
        max_dpose = max_dpose.max((ours - want).abs());
    }
    println!("{law}: max |Δv| = {max_dv:.3e}, max |Δt(cMo)| = {max_dpose:.3e} over 400 iterations");
    (max_dv, max_dpose)
}

fn ibvs(law: &str, source: InteractionSource) {
    ibvs_with(law, Servo::<8>::new(Gain::constant(0.5).unwrap(), source));
    // The same run with the SVD only (no normal-equation fast path).
    ibvs_with(
        law,
        Servo::<8>::new(Gain::constant(0.5).unwrap(), source).with_solver(Solver::new().svd_only()).unwrap(),
    );
}

fn ibvs_with(law: &str, mut servo: Servo<8>) {
    let pts = object_points();
    let mut stack = Stack::<8>::new();
    let mut fast = 0;
    let mut cond = (f64::INFINITY, 0.0f64);
    let (_, dpose) = replay(law, |_, c_from_o, cd_from_o| {
        stack.clear();
        for p in &pts {
            let cur = Point::from_camera_point(&(c_from_o * nalgebra::Point3::from(*p)).coords).unwrap();
            let des = Point::from_camera_point(&(cd_from_o * nalgebra::Point3::from(*p)).coords).unwrap();
            stack.push(&cur, &des, Select::ALL).unwrap();
        }
        let v = servo.step(&stack).unwrap();
        let d = servo.diagnostics();
        assert_eq!((d.rows, d.rank), (8, 6));
        if d.method == Method::NormalEquations {
            fast += 1;
        } else if let Some(sv) = d.singular_values {
            cond = (cond.0.min(sv[0] / sv[5]), cond.1.max(sv[0] / sv[5]));
        }
        v
    });
    assert!(dpose < 1e-6, "{law}: trajectory drift {dpose:e}");
    println!("{law}: {fast} of 400 steps on the normal-equation fast path; cond(L̂) in {cond:.1?} on the others");
}

#[test]
fn ibvs_current_matches_visp() {
    ibvs("ibvs_current", InteractionSource::Current);
}

#[test]
fn ibvs_desired_matches_visp() {
    ibvs("ibvs_desired", InteractionSource::Desired);
}

#[test]
fn ibvs_mean_matches_visp() {
    ibvs("ibvs_mean", InteractionSource::Mean);
}

fn pbvs(law: &str, kind: PbvsKind) {
    // Through the generic servo and stack.
    let mut servo = Servo::<6>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current);
    let mut stack = Stack::<6>::new();
    replay(law, |_, c_from_o, cd_from_o| {
        pbvs_stack(kind, c_from_o, cd_from_o, RotationKind::CdRc, &mut stack).unwrap();
        servo.step(&stack).unwrap()
    });
    // In closed form.
    let mut closed = PositionBased::new(Gain::constant(0.5).unwrap(), kind);
    replay(law, |_, c_from_o, cd_from_o| closed.step(c_from_o, cd_from_o).unwrap());
}

#[test]
fn pbvs_cdtc_tu_matches_visp() {
    pbvs("pbvs_cdtc_tu", PbvsKind::CdTc);
}

#[test]
fn pbvs_ctoc_tu_matches_visp() {
    pbvs("pbvs_ctoc_tu", PbvsKind::CTo);
}

/// The features of ViSP's `2half_d` run: the image of the object origin with its depth, `log(Z/Z*)` with
/// `Z* = 0.5`, `θu(c*Rc)`.
fn two_half_d_features(c_from_o: &Pose, cd_from_o: &Pose) -> (Point, Point, vs_core::features::pose3d::ThetaU) {
    let cur = Point::from_camera_point(&c_from_o.translation.vector).unwrap();
    let des = Point::from_camera_point(&cd_from_o.translation.vector).unwrap();
    (cur, des, theta_u_feature(c_from_o, cd_from_o, RotationKind::CdRc))
}

#[test]
fn two_half_d_matches_visp() {
    let mut servo = Servo::<6>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current);
    let mut stack = Stack::<6>::new();
    replay("2half_d", |k, c_from_o, cd_from_o| {
        let (cur, des, tu) = two_half_d_features(c_from_o, cd_from_o);
        TwoHalfD::stack(&cur, &des, &tu, &mut stack).unwrap();
        let v = servo.step(&stack).unwrap();
        if k == 0 {
            let e = stack.error();
            assert!((e[2] - 2f64.ln()).abs() < 1e-12, "log(Z/Z*) at k = 0 is log 2");
        }
        v
    });
    let mut closed = TwoHalfD::new(Gain::constant(0.5).unwrap());
    replay("2half_d", |_, c_from_o, cd_from_o| {
        let (cur, des, tu) = two_half_d_features(c_from_o, cd_from_o);
        closed.step(&cur, &des, &tu).unwrap()
    });
}

/// The recorded `s` and `e` of the first iteration are ours too (the features, not only the law).
#[test]
fn first_iteration_features_match_visp() {
    let r = run("ibvs_current");
    let it0 = &r["iterations"][0];
    let c_from_o = pose6(&nums(&r["meta"]["cMo_initial"]));
    let want_s = nums(&it0["s"]);
    for (i, p) in object_points().iter().enumerate() {
        let cur = Point::from_camera_point(&(c_from_o * nalgebra::Point3::from(*p)).coords).unwrap();
        assert!((cur.x() - want_s[2 * i]).abs() < 1e-13 && (cur.y() - want_s[2 * i + 1]).abs() < 1e-13);
    }
    let r = run("pbvs_cdtc_tu");
    let want = nums(&r["iterations"][0]["s"]);
    let mut stack = Stack::<6>::new();
    let cd = pose6(&nums(&r["meta"]["cdMo"]));
    pbvs_stack(PbvsKind::CdTc, &c_from_o, &cd, RotationKind::CdRc, &mut stack).unwrap();
    for (i, w) in want.iter().enumerate() {
        assert!((stack.s()[i] - w).abs() < 1e-13, "pbvs s[{i}]");
    }
}
