//! Eye-in-hand on the shipped 6-joint arm and a stereo pair of scene cameras watching the 7-joint arm's tool.

use nalgebra::Vector3;
use vs_core::math::{Pose, Vec3};
use vs_sim::Chain;
use vs_sim::robot_loop::{Goal, RobotConfig, Setup, simulate_robot};
use vs_sim::simulator::Status;

fn square() -> Vec<Vec3> {
    vec![Vec3::new(-0.1, -0.1, 0.0), Vec3::new(0.1, -0.1, 0.0), Vec3::new(0.1, 0.1, 0.0), Vec3::new(-0.1, 0.1, 0.0)]
}

#[test]
fn eye_in_hand_on_the_6_joint_arm_reaches_the_goal_within_its_limits() {
    let ur = Chain::ur5e_like().unwrap();
    let q_star = [0.3, -1.4, 1.6, -1.8, -1.57, 0.2];
    let e_from_c = Pose::identity();
    // The object 0.5 m in front of the camera at the goal.
    let f_from_o = ur.fkine(&q_star).unwrap() * e_from_c * Pose::translation(0.0, 0.0, 0.5);
    let setup = Setup::EyeInHand { e_from_c, f_from_o };
    let q0 = [0.45, -1.25, 1.45, -1.65, -1.4, 0.5];
    let run = simulate_robot(
        &ur,
        &setup,
        &square(),
        &q0,
        &Goal::Joints(q_star.to_vec()),
        &RobotConfig { iterations: 800, ..RobotConfig::default() },
    )
    .unwrap();
    assert_eq!(run.status, Status::Completed);
    assert!(run.limits_kept);
    let last = run.q.len() - 1;
    println!("eye-in-hand: ‖e‖ {:.3e} → {:.3e}", run.error_norm(0), run.error_norm(last));
    assert!(run.error_norm(last) < 1e-4);
    let dq = run.final_q.iter().zip(q_star).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(dq < 1e-3, "final joint error {dq:e}");
    assert!(run.rank.iter().all(|&r| r == 6));
}

#[test]
fn a_stereo_pair_watching_the_7_joint_arm_stacks_both_views() {
    let panda = Chain::panda_like().unwrap();
    let q_star = [0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8];
    let f_from_tool = panda.fkine(&q_star).unwrap();
    let e_from_o = Pose::translation(0.0, 0.0, 0.05);
    let target = (f_from_tool * e_from_o).translation.vector;
    // Two cameras 1 m away, 0.3 m apart, looking at the tool (optical axis towards the target).
    let look_at = |eye: Vec3| {
        let z = (target - eye).normalize();
        let x = z.cross(&Vector3::z()).normalize();
        let y = z.cross(&x);
        let r = nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[x, y, z]));
        Pose::from_parts(nalgebra::Translation3::from(eye), r)
    };
    let cams = vec![look_at(target + Vec3::new(1.0, -0.15, 0.3)), look_at(target + Vec3::new(1.0, 0.15, 0.3))];
    let setup = Setup::EyeToHand { f_from_c: cams, e_from_o };
    let q0 = [0.15, -0.2, 0.1, -2.0, 0.1, 2.15, 0.6];
    let small = vec![
        Vec3::new(-0.04, -0.04, 0.0),
        Vec3::new(0.04, -0.04, 0.0),
        Vec3::new(0.04, 0.04, 0.0),
        Vec3::new(-0.04, 0.04, 0.0),
    ];
    let run = simulate_robot(
        &panda,
        &setup,
        &small,
        &q0,
        &Goal::Joints(q_star.to_vec()),
        &RobotConfig { iterations: 800, ..RobotConfig::default() },
    )
    .unwrap();
    assert_eq!(run.status, Status::Completed);
    assert_eq!(run.dim, 16, "2 cameras × 4 points × 2");
    assert!(run.limits_kept);
    let last = run.q.len() - 1;
    println!("stereo eye-to-hand: ‖e‖ {:.3e} → {:.3e}", run.error_norm(0), run.error_norm(last));
    assert!(run.error_norm(last) < 1e-4);
    // The tool reaches its goal pose (redundancy may leave the elbow elsewhere).
    let reached = panda.fkine(&run.final_q).unwrap();
    assert!((reached.translation.vector - f_from_tool.translation.vector).norm() < 1e-4);
}
