//! The chapter's scenario A run through the simulator: every law against ViSP 3.5's own closed-loop runs
//! (crates/vs-core/tests/data/visp_run_A_*.json), convergence, and the straight-line properties of the
//! position-based laws.

use nalgebra::Point3;
use serde_json::Value;
use visual_servoing::vs_core::law::InteractionSource;
use visual_servoing::vs_core::math::Vec3;
use visual_servoing::vs_sim::scenario::{pose_deg, poses_a, square};
use visual_servoing::vs_sim::simulator::{Config, Integration, Law, Run, Status, simulate_points};

fn visp_run(law: &str) -> Value {
    let path = format!("{}/crates/vs-core/tests/data/visp_run_A_{law}.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn run(law: Law, interaction: InteractionSource) -> Run {
    run_with(law, interaction, Integration::Exponential)
}

fn run_with(law: Law, interaction: InteractionSource, integration: Integration) -> Run {
    let (c, cd) = poses_a();
    let cfg = Config { law, interaction, integration, ..Config::default() };
    simulate_points(&square(), &c, &cd, &cfg).unwrap()
}

/// Largest |Δv| over the 400 iterations against ViSP's run.
fn max_velocity_difference(ours: &Run, visp: &Value) -> f64 {
    let its = visp["iterations"].as_array().unwrap();
    assert_eq!(ours.len(), its.len());
    let mut worst: f64 = 0.0;
    for (k, it) in its.iter().enumerate() {
        for j in 0..6 {
            let want = it["v"][j].as_f64().unwrap();
            worst = worst.max((ours.velocities[k][j] - want).abs());
        }
    }
    worst
}

#[test]
fn every_law_matches_visp_on_poses_a() {
    let cases = [
        ("ibvs_current", Law::Ibvs, InteractionSource::Current),
        ("ibvs_desired", Law::Ibvs, InteractionSource::Desired),
        ("ibvs_mean", Law::Ibvs, InteractionSource::Mean),
        ("pbvs_cdtc_tu", Law::PbvsCdTc, InteractionSource::Current),
        ("pbvs_ctoc_tu", Law::PbvsCTo, InteractionSource::Current),
        ("2half_d", Law::TwoHalfD, InteractionSource::Current),
    ];
    for (name, law, interaction) in cases {
        let ours = run(law, interaction);
        assert_eq!(ours.status, Status::Completed);
        let visp = visp_run(name);
        let dv = max_velocity_difference(&ours, &visp);
        println!("{name}: max |Δv| vs ViSP over 400 iterations = {dv:.3e}");
        assert!(dv < 1e-6, "{name}: {dv:e}");
        let first = ours.first_below(1e-3);
        let want = visp["meta"]["first_iteration_error_norm_below_1e-3"].as_u64().map(|k| k as usize);
        assert_eq!(first, want, "{name}: first iteration with ‖e‖ < 1e-3");
    }
}

#[test]
fn the_second_two_and_a_half_d_law_converges() {
    let r = run(Law::TwoHalfDSecond, InteractionSource::Current);
    assert_eq!(r.status, Status::Completed);
    assert!(r.error_norm(r.len() - 1).unwrap() < 1e-3);
    let (_, cd) = poses_a();
    assert!((r.final_pose.translation.vector - cd.translation.vector).norm() < 1e-3);
}

#[test]
fn pbvs_cto_moves_the_object_origin_on_a_straight_image_line() {
    // The chapter's continuous-time closed loop (a zero-order hold bends the line by O(dt): 1.6e-3 here).
    let r = run_with(Law::PbvsCTo, InteractionSource::Current, Integration::Continuous { substeps: 4 });
    // Image of the object origin per iteration.
    let xy: Vec<_> = r.poses.iter().map(|p| p.translation.vector).map(|t| (t.x / t.z, t.y / t.z)).collect();
    let (a, b) = (xy[0], *xy.last().unwrap());
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len = (dx * dx + dy * dy).sqrt();
    let deviation = xy.iter().map(|p| ((p.0 - a.0) * dy - (p.1 - a.1) * dx).abs() / len).fold(0.0, f64::max);
    println!("c t_o law: largest distance of the origin's image from the line = {deviation:.2e} (length {len:.3})");
    assert!(deviation <= 1e-6 * len);
}

#[test]
fn pbvs_cdtc_moves_the_camera_centre_on_a_straight_line() {
    let r = run_with(Law::PbvsCdTc, InteractionSource::Current, Integration::Continuous { substeps: 4 });
    let (_, cd) = poses_a();
    // Camera centre in the desired camera frame: c*t_c = c*Mo · oMc · 0.
    let centres: Vec<Vec3> = r.poses.iter().map(|p| (cd * p.inverse() * Point3::origin()).coords).collect();
    let (a, b) = (centres[0], *centres.last().unwrap());
    let dir = (b - a).normalize();
    let len = (b - a).norm();
    let deviation = centres.iter().map(|c| (c - a - dir * (c - a).dot(&dir)).norm()).fold(0.0, f64::max);
    println!("c* t_c law: largest distance of the camera centre from the line = {deviation:.2e} (length {len:.3})");
    assert!(deviation <= 1e-6 * len);
}

#[test]
fn a_point_passing_behind_the_camera_stops_the_run_and_says_when() {
    let (c, cd) = poses_a();
    // Behind the camera at the start: an error naming the pose.
    let behind = pose_deg([0.0, 0.0, -0.5], [0.0; 3]);
    let err = simulate_points(&square(), &behind, &cd, &Config::default()).unwrap_err();
    assert!(err.to_string().contains("cMo") && err.to_string().contains("behind the camera"), "{err}");
    // A desired pose 1 cm in front of the plane with a gain that overshoots: IBVS drives the camera through
    // the object plane; the run stops at that iteration and keeps what it recorded.
    let cd_close = pose_deg([0.0, 0.0, 0.01], [0.0; 3]);
    let cfg = Config { gain: visual_servoing::vs_core::gain::Gain::constant(60.0).unwrap(), ..Config::default() };
    let r = simulate_points(&square(), &c, &cd_close, &cfg).unwrap();
    match r.status {
        Status::PointBehindCamera { iteration, .. } => assert_eq!(iteration, r.len()),
        other => panic!("expected a point behind the camera, got {other:?}"),
    }
}
