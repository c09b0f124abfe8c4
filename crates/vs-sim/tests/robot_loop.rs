//! Eye-in-hand on the shipped 6-joint arm and a stereo pair of scene cameras watching the 7-joint arm's tool.

use nalgebra::Vector3;
use vs_core::math::{Pose, Vec3};
use vs_sim::Robot;
use vs_sim::robot_loop::{Goal, RobotConfig, Setup, simulate_robot};
use vs_sim::scenario::square;
use vs_sim::simulator::Status;

#[test]
fn eye_in_hand_on_the_6_joint_arm_reaches_the_goal_within_its_limits() {
    let ur = Robot::ur5e_like().unwrap();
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
    let last = run.len() - 1;
    println!("eye-in-hand: ‖e‖ {:.3e} → {:.3e}", run.error_norm(0).unwrap(), run.error_norm(last).unwrap());
    assert!(run.error_norm(last).unwrap() < 1e-4);
    let dq = run.final_q.iter().zip(q_star).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(dq < 1e-3, "final joint error {dq:e}");
    assert!(run.rank.iter().all(|&r| r == 6));
}

#[test]
fn a_stereo_pair_watching_the_7_joint_arm_stacks_both_views() {
    let panda = Robot::panda_like().unwrap();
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
    let last = run.len() - 1;
    println!("stereo eye-to-hand: ‖e‖ {:.3e} → {:.3e}", run.error_norm(0).unwrap(), run.error_norm(last).unwrap());
    assert!(run.error_norm(last).unwrap() < 1e-4);
    // The tool reaches its goal pose (redundancy may leave the elbow elsewhere).
    let reached = panda.fkine(&run.final_q).unwrap();
    assert!((reached.translation.vector - f_from_tool.translation.vector).norm() < 1e-4);
}

mod law {
    //! The robot loop runs vs-core's JointServo: padding, configurations, goals, failures, occlusion.
    use super::square;
    use nalgebra::{SMatrix, SVector};
    use std::sync::Arc;
    use vs_core::features::Select;
    use vs_core::features::point::Point;
    use vs_core::gain::Gain;
    use vs_core::law::InteractionSource;
    use vs_core::math::{Pose, Vec3};
    use vs_core::robot::{Configuration, JointInversion, JointServo};
    use vs_core::stack::Stack;
    use vs_core::twist::velocity_twist;
    use vs_sim::robot_loop::{Goal, RobotConfig, RobotConfiguration, Setup, simulate_robot};
    use vs_sim::scene::{Scene, Shape};
    use vs_sim::simulator::{Occlusion, Status};
    use vs_sim::{JacobianFrame, Robot};

    const Q_STAR: [f64; 6] = [0.0, -1.2, 1.4, -1.77, -1.57, 0.3];

    fn eye_in_hand(ur: &Robot) -> Setup {
        let f_from_o = ur.fkine(&Q_STAR).unwrap() * Pose::translation(0.0, 0.0, 0.4);
        Setup::EyeInHand { e_from_c: Pose::identity(), f_from_o }
    }

    fn q0() -> Vec<f64> {
        Q_STAR.iter().zip([8.0f64, -6.0, 5.0, 10.0, -8.0, 15.0]).map(|(q, d)| q + d.to_radians()).collect()
    }

    /// Zero columns of `M` give zero rows of `J⁺`: the 6-joint law padded to 16 joints is the unpadded one.
    #[test]
    fn padding_the_joints_to_16_leaves_the_law_unchanged() {
        let ur = Robot::ur5e_like().unwrap();
        let q = q0();
        let (_, j) = ur.jacobian(&q, JacobianFrame::Tip).unwrap();
        let c_v_e = velocity_twist(&Pose::translation(0.01, -0.02, 0.05));
        let mut stack = Stack::<8>::new();
        for (k, p) in square().iter().enumerate() {
            let c = Point::from_camera_point(&(p + Vec3::new(0.02 * k as f64, -0.01, 0.6))).unwrap();
            let d = Point::from_camera_point(&(p + Vec3::new(0.0, 0.0, 0.5))).unwrap();
            stack.push(&c, &d, Select::ALL).unwrap();
        }
        for gain in [Gain::constant(0.7).unwrap(), Gain::adaptive(4.0, 0.4, 30.0).unwrap()] {
            for inversion in [JointInversion::PseudoInverse, JointInversion::DampedLeastSquares { damping: 0.05 }] {
                let mut six = JointServo::<8, 6>::new(gain, InteractionSource::Current).unwrap();
                six = six.with_inversion(inversion).unwrap();
                let mut sixteen = JointServo::<8, 16>::new(gain, InteractionSource::Current).unwrap();
                sixteen = sixteen.with_inversion(inversion).unwrap();
                let e_j_e6 = SMatrix::<f64, 6, 6>::from_fn(|r, c| j[(r, c)]);
                let e_j_e16 = SMatrix::<f64, 6, 16>::from_fn(|r, c| if c < 6 { j[(r, c)] } else { 0.0 });
                let a = six.step(&stack, &Configuration::EyeInHand { c_v_e, e_j_e: e_j_e6 }).unwrap();
                let b = sixteen.step(&stack, &Configuration::EyeInHand { c_v_e, e_j_e: e_j_e16 }).unwrap();
                let scale = a.amax();
                let diff = (0..6).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max) / scale;
                println!("padded vs unpadded ({inversion:?}): {diff:.1e} relative");
                assert!(diff <= 1e-14, "{diff:e}");
                assert!(b.rows(6, 10).iter().all(|&x| x == 0.0));
                assert_eq!(six.rank(), sixteen.rank());
                assert_eq!(SVector::<f64, 6>::from_fn(|i, _| sixteen.singular_values()[i]), *six.singular_values());
            }
        }
    }

    #[test]
    fn the_goal_as_a_camera_pose_is_the_goal_in_joints() {
        let ur = Robot::ur5e_like().unwrap();
        let setup = eye_in_hand(&ur);
        let cfg = RobotConfig { iterations: 50, ..RobotConfig::default() };
        let a = simulate_robot(&ur, &setup, &square(), &q0(), &Goal::Joints(Q_STAR.to_vec()), &cfg).unwrap();
        let cd = Goal::CameraPose(Pose::translation(0.0, 0.0, 0.4));
        let b = simulate_robot(&ur, &setup, &square(), &q0(), &cd, &cfg).unwrap();
        let d = a.qdot.iter().zip(&b.qdot).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        assert!(d < 1e-12, "{d:e}");
    }

    #[test]
    fn every_interaction_matrix_and_inversion_converges() {
        let ur = Robot::ur5e_like().unwrap();
        let setup = eye_in_hand(&ur);
        for interaction in [InteractionSource::Current, InteractionSource::Desired, InteractionSource::Mean] {
            for inversion in [JointInversion::PseudoInverse, JointInversion::DampedLeastSquares { damping: 1e-3 }] {
                for configuration in [RobotConfiguration::EyeInHand, RobotConfiguration::CameraVelocity] {
                    let cfg = RobotConfig {
                        iterations: 400,
                        gain: Gain::constant(0.8).unwrap(),
                        interaction,
                        inversion,
                        configuration: Some(configuration),
                        ..RobotConfig::default()
                    };
                    let run =
                        simulate_robot(&ur, &setup, &square(), &q0(), &Goal::Joints(Q_STAR.to_vec()), &cfg).unwrap();
                    let last = run.len() - 1;
                    assert_eq!(run.status, Status::Completed, "{interaction:?} {inversion:?} {configuration:?}");
                    assert!(run.error_norm(last).unwrap() < 1e-4, "{interaction:?} {inversion:?} {configuration:?}");
                }
            }
        }
    }

    #[test]
    fn the_four_eye_to_hand_configurations_agree() {
        let ur = Robot::ur5e_like().unwrap();
        let e_from_o =
            Pose::new(nalgebra::Vector3::new(0.0, 0.0, 0.05), nalgebra::Vector3::new(std::f64::consts::PI, 0.0, 0.0));
        let target = ur.fkine(&Q_STAR).unwrap() * e_from_o;
        let f_from_c = target
            * Pose::new(nalgebra::Vector3::new(0.0, 0.0, 0.6), nalgebra::Vector3::new(0.0, std::f64::consts::PI, 0.0));
        let f2 = f_from_c * Pose::new(nalgebra::Vector3::new(0.1, 0.0, 0.0), nalgebra::Vector3::new(0.0, -0.15, 0.0));
        let setup = Setup::EyeToHand { f_from_c: vec![f_from_c, f2], e_from_o };
        let q0: Vec<f64> =
            Q_STAR.iter().zip([4.0f64, -3.0, 3.0, 5.0, -4.0, 6.0]).map(|(q, d)| q + d.to_radians()).collect();
        let runs: Vec<_> = [
            RobotConfiguration::EyeToHand,
            RobotConfiguration::EyeToHandFixedFrame,
            RobotConfiguration::EyeToHandBaseJacobian,
        ]
        .iter()
        .map(|&c| {
            let cfg = RobotConfig {
                iterations: 300,
                gain: Gain::constant(0.8).unwrap(),
                configuration: Some(c),
                ..RobotConfig::default()
            };
            simulate_robot(&ur, &setup, &square(), &q0, &Goal::Joints(Q_STAR.to_vec()), &cfg).unwrap()
        })
        .collect();
        for r in &runs[1..] {
            let d = r.qdot.iter().zip(&runs[0].qdot).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
            assert!(d < 1e-10, "{d:e}");
        }
        assert_eq!(runs[0].dim, 16);
        assert!(runs[0].error_norm(runs[0].len() - 1).unwrap() < 1e-4);
        // An eye-in-hand configuration does not fit the setup.
        let cfg = RobotConfig { configuration: Some(RobotConfiguration::EyeInHand), ..RobotConfig::default() };
        let err = simulate_robot(&ur, &setup, &square(), &q0, &Goal::Joints(Q_STAR.to_vec()), &cfg).unwrap_err();
        assert!(err.to_string().contains("configuration"), "{err}");
    }

    /// At the wrist singularity (q5 = 0) the camera Jacobian has rank 5: the camera-velocity law cannot be
    /// followed, and the run says so instead of commanding a zero velocity.
    #[test]
    fn a_failing_solve_ends_the_run_with_a_failed_status() {
        let ur = Robot::ur5e_like().unwrap();
        let q0 = [0.0, -1.2, 1.4, -1.7, 0.0, 0.3];
        let f_from_o = ur.fkine(&q0).unwrap() * Pose::translation(0.02, 0.0, 0.5);
        let setup = Setup::EyeInHand { e_from_c: Pose::identity(), f_from_o };
        let cfg = RobotConfig { configuration: Some(RobotConfiguration::CameraVelocity), ..RobotConfig::default() };
        let goal = Goal::CameraPose(Pose::translation(0.0, 0.0, 0.5));
        let run = simulate_robot(&ur, &setup, &square(), &q0, &goal, &cfg).unwrap();
        assert!(
            matches!(&run.status, Status::Failed { iteration: 0, message } if message.contains("rank")),
            "{:?}",
            run.status
        );
        assert!(run.qdot.is_empty());
    }

    #[test]
    fn an_obstacle_between_the_camera_and_the_target_stops_the_run() {
        let ur = Robot::ur5e_like().unwrap();
        let setup = eye_in_hand(&ur);
        let mut scene = Scene::new();
        // A ball halfway between the goal camera and the object's centre: it hides the points from the start.
        let between = ur.fkine(&Q_STAR).unwrap() * Pose::translation(0.0, 0.0, 0.2);
        scene.add_obstacle("ball", Shape::Ball { radius: 0.15 }, &between).unwrap();
        let cfg = RobotConfig { occlusion: Some(Occlusion(Arc::new(scene))), ..RobotConfig::default() };
        let run = simulate_robot(&ur, &setup, &square(), &q0(), &Goal::Joints(Q_STAR.to_vec()), &cfg).unwrap();
        assert!(matches!(run.status, Status::PointOccluded { iteration: 0, .. }), "{:?}", run.status);
    }
}
