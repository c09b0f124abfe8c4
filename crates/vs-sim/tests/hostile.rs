//! Runs fed what a careless caller gives: an iteration bound far beyond memory, a gain that blows the loop
//! up, a cancellation from another thread, a goal beyond the joint limits. Each ends with a typed status
//! or error, never an abort, a hang or a false report.

use vs_core::gain::Gain;
use vs_core::math::Pose;
use vs_sim::Robot;
use vs_sim::cancel::Cancel;
use vs_sim::robot_loop::{Goal, RobotConfig, Setup, simulate_robot};
use vs_sim::scenario::{poses_a, square};
use vs_sim::simulator::{Config, Integration, MAX_SUBSTEPS, Status, simulate_points};

#[test]
fn an_iteration_bound_beyond_memory_costs_nothing_when_the_run_stops_early() {
    let (c_from_o, cd_from_o) = poses_a();
    // The record grows with the run: a bound of usize::MAX would be 10²⁰ rows if reserved up front.
    let cfg = Config { iterations: usize::MAX, stop_error: Some(1e-3), ..Config::default() };
    let run = simulate_points(&square(), &c_from_o, &cd_from_o, &cfg).unwrap();
    let Status::Converged { iteration } = run.status else { panic!("{:?}", run.status) };
    assert_eq!(run.len(), iteration + 1);
    assert!(run.error_norm(iteration).unwrap() < 1e-3 && run.error_norm(iteration + 1).is_none());
    // At most 4096 rows are reserved up front, whatever the bound.
    assert!(run.velocities.capacity() <= 4096, "reserved {} rows", run.velocities.capacity());
}

#[test]
fn a_loop_that_overflows_is_reported_as_diverged_not_as_a_point_behind_the_camera() {
    let (c_from_o, cd_from_o) = poses_a();
    let cfg = Config { gain: Gain::constant(1e300).unwrap(), ..Config::default() };
    let run = simulate_points(&square(), &c_from_o, &cd_from_o, &cfg).unwrap();
    assert!(matches!(run.status, Status::Diverged { iteration: 1 }), "{:?}", run.status);
    assert_eq!(run.len(), 1);
}

#[test]
fn a_cancelled_run_stops_and_keeps_its_record() {
    let (c_from_o, cd_from_o) = poses_a();
    let cancel = Cancel::new();
    let cfg = Config { iterations: usize::MAX, cancel: cancel.clone(), ..Config::default() };
    let run = std::thread::scope(|s| {
        let worker = s.spawn(|| simulate_points(&square(), &c_from_o, &cd_from_o, &cfg));
        std::thread::sleep(std::time::Duration::from_millis(50));
        cancel.cancel();
        worker.join().unwrap().unwrap()
    });
    let Status::Cancelled { iteration } = run.status else { panic!("{:?}", run.status) };
    assert!(iteration > 0 && run.len() == iteration, "stopped at {iteration} with {} rows", run.len());
    // Raised before the start: nothing runs.
    let run = simulate_points(&square(), &c_from_o, &cd_from_o, &cfg).unwrap();
    assert_eq!((&run.status, run.len()), (&Status::Cancelled { iteration: 0 }, 0));
}

#[test]
fn substeps_are_bounded() {
    let (c_from_o, cd_from_o) = poses_a();
    for substeps in [0, MAX_SUBSTEPS + 1, usize::MAX] {
        let cfg = Config { integration: Integration::Continuous { substeps }, ..Config::default() };
        let err = simulate_points(&square(), &c_from_o, &cd_from_o, &cfg).unwrap_err().to_string();
        assert!(err.starts_with("substeps is invalid: must be in 1..=10000"), "{err}");
    }
}

#[test]
fn a_goal_beyond_a_joint_limit_is_reported_as_clamped() {
    let panda = Robot::panda_like().unwrap();
    // Joint 6 (index 5) is limited to [−0.0175, 3.7525]: the goal asks for −0.3.
    let q_star = [0.0, -0.3, 0.0, -2.2, 0.0, -0.3, 0.8];
    let q0 = [0.0, -0.3, 0.0, -2.2, 0.0, 0.15, 0.8];
    let f_from_o = panda.fkine(&q_star).unwrap() * Pose::translation(0.0, 0.0, 0.5);
    let setup = Setup::EyeInHand { e_from_c: Pose::identity(), f_from_o };
    let cfg = RobotConfig { iterations: 200, ..RobotConfig::default() };
    let run = simulate_robot(&panda, &setup, &square(), &q0, &Goal::Joints(q_star.to_vec()), &cfg).unwrap();
    let lower = panda.joints()[5].position_limits().unwrap().lower;
    let first = (0..run.len()).find(|&i| run.clamped[i * run.dof + 5]).expect("joint 6 reaches its limit");
    assert!(!run.limits_kept);
    assert_eq!(run.q[(first + 1) * run.dof + 5], lower, "held on the limit after the clamp");
    assert!(run.q.chunks(run.dof).all(|q| panda.within_limits(q).unwrap()));
    // The joints that were never driven into a limit are never reported.
    assert!((0..run.len()).all(|i| (0..run.dof).all(|j| j == 5 || !run.clamped[i * run.dof + j])));
}
