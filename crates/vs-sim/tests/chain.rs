//! The chain on its own terms: Jacobians against central finite differences of forward kinematics
//! (proptest, 1e-7), the shipped arms against their published DH parameters, fixed-joint folding, the
//! joint-limit and camera helpers, input errors, and the hot path allocating nothing.

use nalgebra::{Matrix6xX, SMatrix};
use proptest::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use vs_core::math::{Mat3, Pose, Vec3};
use vs_core::twist::velocity_twist;
use vs_sim::{CameraMount, Error, JacobianFrame, JointType, Robot};

// ------------------------------------------------------------------ allocation counter (this thread only)

struct Counting;
thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}
// The one `unsafe` of the crate, test-only: a global allocator must implement the unsafe `GlobalAlloc`.
// SAFETY: every call is forwarded unchanged to the system allocator; the only extra work is bumping a
// const-initialised thread-local counter, which never allocates.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

// ------------------------------------------------------------------ helpers

/// A chain exercising what the shipped arms do not: prismatic and continuous joints, a non-unit and a
/// tilted axis, fixed joints in the middle and at the tip, a base below the root, a side branch, file order
/// different from chain order.
const MIXED: &str = r#"<robot name="mixed">
  <joint name="j3" type="prismatic">
    <parent link="l2"/><child link="l3"/>
    <origin xyz="0.1 0.0 0.2" rpy="0.3 -0.2 0.1"/>
    <axis xyz="0 0 2"/>
    <limit lower="-0.1" upper="0.3" effort="10" velocity="0.5"/>
  </joint>
  <link name="world"/><link name="base"/><link name="l1"/><link name="l1b"/><link name="l2"/>
  <link name="l3"/><link name="l4"/><link name="tip"/><link name="side"/>
  <joint name="world_joint" type="fixed"><parent link="world"/><child link="base"/>
    <origin xyz="1 2 3" rpy="0 0 1"/></joint>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0 0 0.5"/>
    <axis xyz="1 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="2"/>
  </joint>
  <joint name="j1_fixed" type="fixed"><parent link="l1"/><child link="l1b"/>
    <origin xyz="0.05 -0.02 0.1" rpy="0.2 0.4 -0.3"/><axis xyz="0 0 0"/></joint>
  <joint name="j2" type="continuous">
    <parent link="l1b"/><child link="l2"/>
    <origin xyz="0.2 0 0" rpy="-1.0 0.2 0"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="l3"/><child link="l4"/>
    <origin xyz="0 0.15 0.05" rpy="0 1.2 0"/>
    <axis xyz="0.2 -0.3 0.9"/>
    <limit lower="-2" upper="2" effort="10" velocity="1"/>
  </joint>
  <joint name="tip_joint" type="fixed"><parent link="l4"/><child link="tip"/>
    <origin xyz="0 0 0.12" rpy="0.1 0.2 0.3"/></joint>
  <joint name="side_joint" type="floating"><parent link="l2"/><child link="side"/></joint>
</robot>"#;

fn mixed() -> Robot {
    Robot::from_urdf_str(MIXED, "base", "tip").expect("mixed chain")
}

/// The shipped arms, the mixed chain, and the mixed chain with j2 about −x and about −z (the aligned-axis
/// fast path with a negative sign).
fn arms() -> Vec<Robot> {
    let variant = |axis: &str| {
        let urdf = MIXED.replace(r#"<axis xyz="0 1 0"/>"#, &format!(r#"<axis xyz="{axis}"/>"#));
        let chain = Robot::from_urdf_str(&urdf, "base", "tip").expect("mixed variant");
        assert_ne!(chain.joints()[1].axis().into_inner(), Vec3::y());
        chain
    };
    vec![
        Robot::ur5e_like().expect("ur5e"),
        Robot::panda_like().expect("panda"),
        mixed(),
        variant("-1 0 0"),
        variant("0 0 -3"),
    ]
}

fn vee(m: &Mat3) -> Vec3 {
    // The vector of the antisymmetric part of m.
    0.5 * Vec3::new(m[(2, 1)] - m[(1, 2)], m[(0, 2)] - m[(2, 0)], m[(1, 0)] - m[(0, 1)])
}

/// The Jacobian by central finite differences of `pose_of(q)`, in the given frame.
fn fd_jacobian(n: usize, q: &[f64], frame: JacobianFrame, pose_of: impl Fn(&[f64]) -> Pose) -> Matrix6xX<f64> {
    let h = 1e-6;
    let pose = pose_of(q);
    let (r, p) = (*pose.rotation.matrix(), pose.translation.vector);
    let mut j = Matrix6xX::zeros(n);
    for k in 0..n {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[k] += h;
        qm[k] -= h;
        let (tp, tm) = (pose_of(&qp), pose_of(&qm));
        let dp = (tp.translation.vector - tm.translation.vector) / (2.0 * h);
        let dr = (tp.rotation.matrix() - tm.rotation.matrix()) / (2.0 * h);
        let w_base = vee(&(dr * r.transpose()));
        let (v, w) = match frame {
            JacobianFrame::Base => (dp, w_base),
            JacobianFrame::Tip => (r.transpose() * dp, r.transpose() * w_base),
            JacobianFrame::Spatial => (dp - w_base.cross(&p), w_base),
        };
        j.fixed_view_mut::<3, 1>(0, k).copy_from(&v);
        j.fixed_view_mut::<3, 1>(3, k).copy_from(&w);
    }
    j
}

/// A configuration inside the joint limits from uniform numbers in [0, 1).
fn config(chain: &Robot, u: &[f64]) -> Vec<f64> {
    chain
        .joints()
        .iter()
        .zip(u)
        .map(|(j, &u)| match j.position_limits() {
            Some(l) => l.lower + u * (l.upper - l.lower),
            None => -std::f64::consts::PI + u * std::f64::consts::TAU,
        })
        .collect()
}

fn max_fd_error(chain: &Robot, q: &[f64]) -> f64 {
    let mut worst = 0.0_f64;
    for frame in [JacobianFrame::Base, JacobianFrame::Tip, JacobianFrame::Spatial] {
        let (_, j) = chain.jacobian(q, frame).unwrap();
        let fd = fd_jacobian(chain.dof(), q, frame, |q| chain.fkine(q).unwrap());
        worst = worst.max((j - fd).amax());
    }
    worst
}

// ------------------------------------------------------------------ Jacobians vs finite differences

proptest! {
    #![proptest_config(ProptestConfig {
        failure_persistence: Some(Box::new(proptest::test_runner::FileFailurePersistence::WithSource("regressions"))),
        ..ProptestConfig::default()
    })]

    #[test]
    fn jacobians_match_finite_differences(u in proptest::collection::vec(0.0..1.0_f64, 7)) {
        for chain in arms() {
            let q = config(&chain, &u);
            let e = max_fd_error(&chain, &q);
            prop_assert!(e < 1e-7, "{}: FD error {e:e} at q = {q:?}", chain.robot_name());
        }
    }

    #[test]
    fn camera_jacobian_matches_finite_differences(u in proptest::collection::vec(0.0..1.0_f64, 7)) {
        let e_from_c = Pose::new(Vec3::new(0.03, -0.05, 0.08), Vec3::new(0.1, -0.2, 1.4));
        let chain = Robot::panda_like().unwrap().with_camera(CameraMount::OnTip { e_from_c }).unwrap();
        let q = config(&chain, &u);
        let mut j = SMatrix::<f64, 6, 7>::zeros();
        let base_from_c = chain.camera_jacobian_into(&q, &mut j).unwrap();
        prop_assert!((base_from_c.to_homogeneous() - chain.camera_pose(&q).unwrap().to_homogeneous()).amax() < 1e-15);
        let fd = fd_jacobian(7, &q, JacobianFrame::Tip, |q| chain.camera_pose(q).unwrap());
        prop_assert!((j - fd).amax() < 1e-7);
    }
}

#[test]
fn finite_difference_sweep_reports_the_worst_error() {
    let mut seed = 0x9E37_79B9_7F4A_7C15_u64;
    let mut uniform = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut worst = 0.0_f64;
    for chain in arms() {
        for _ in 0..200 {
            let u: Vec<f64> = (0..chain.dof()).map(|_| uniform()).collect();
            worst = worst.max(max_fd_error(&chain, &config(&chain, &u)));
        }
    }
    eprintln!("finite differences: max |J − J_fd| over 1000 configurations and 3 frames = {worst:.1e}");
    assert!(worst < 1e-7);
}

#[test]
fn frames_are_related_by_the_tip_pose() {
    let chain = mixed();
    let q = [0.4, -2.5, 0.12, 0.7];
    let (pose, j_tip) = chain.jacobian(&q, JacobianFrame::Tip).unwrap();
    let (_, j_base) = chain.jacobian(&q, JacobianFrame::Base).unwrap();
    let (_, j_world) = chain.jacobian(&q, JacobianFrame::Spatial).unwrap();
    let r = pose.rotation.matrix();
    let mut diag = nalgebra::Matrix6::zeros();
    diag.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    diag.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
    assert!((diag * &j_tip - &j_base).amax() < 1e-15);
    assert!((velocity_twist(&pose) * &j_tip - &j_world).amax() < 1e-15);
    // A prismatic column has no angular part.
    assert_eq!(chain.joints()[2].joint_type(), JointType::Prismatic);
    assert_eq!(j_base.fixed_view::<3, 1>(3, 2).amax(), 0.0);
}

// ------------------------------------------------------------------ the model

#[test]
fn ur5e_like_matches_its_standard_dh_parameters() {
    use std::f64::consts::FRAC_PI_2;
    let a = [0.0, -0.425, -0.3922, 0.0, 0.0, 0.0];
    let d = [0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996];
    let alpha = [FRAC_PI_2, 0.0, 0.0, FRAC_PI_2, -FRAC_PI_2, 0.0];
    let chain = Robot::ur5e_like().unwrap();
    assert_eq!(chain.dof(), 6);
    for q in [[0.0; 6], [0.3, -1.2, 1.9, -0.4, 2.2, -2.9], [-3.0, 0.5, -2.0, 1.0, -0.1, 6.0]] {
        let mut t = Pose::identity();
        for i in 0..6 {
            t = t
                * Pose::rotation(Vec3::z() * q[i])
                * Pose::translation(a[i], 0.0, d[i])
                * Pose::rotation(Vec3::x() * alpha[i]);
        }
        let fk = chain.fkine(&q).unwrap();
        assert!((fk.to_homogeneous() - t.to_homogeneous()).amax() < 1e-14, "q = {q:?}");
    }
}

#[test]
fn panda_like_matches_its_modified_dh_parameters() {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
    let a = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088, 0.0];
    let d = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0, 0.107];
    let alpha = [0.0, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, 0.0];
    let chain = Robot::panda_like().unwrap();
    assert_eq!(chain.dof(), 7);
    assert_eq!(chain.tip_link(), "panda_hand");
    for q in [[0.0; 7], [0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.7], [2.0, 1.5, -2.5, -0.5, 2.5, 0.2, -2.8]] {
        let mut flange = Pose::identity();
        for i in 0..8 {
            let qi = if i < 7 { q[i] } else { 0.0 };
            flange = flange
                * Pose::rotation(Vec3::x() * alpha[i])
                * Pose::translation(a[i], 0.0, d[i])
                * Pose::rotation(Vec3::z() * qi);
        }
        let link8 = chain.link_pose(&q, "panda_link8").unwrap();
        assert!((link8.to_homogeneous() - flange.to_homogeneous()).amax() < 1e-14);
        let hand = flange * Pose::rotation(Vec3::z() * -FRAC_PI_4);
        assert!((chain.fkine(&q).unwrap().to_homogeneous() - hand.to_homogeneous()).amax() < 1e-14);
        let tcp = hand * Pose::translation(0.0, 0.0, 0.1034);
        assert!(chain.link_pose(&q, "panda_hand_tcp").is_err());
        let to_tcp = Robot::from_urdf_str(vs_sim::robot::PANDA_LIKE_URDF, "panda_link0", "panda_hand_tcp").unwrap();
        assert!((to_tcp.fkine(&q).unwrap().to_homogeneous() - tcp.to_homogeneous()).amax() < 1e-14);
    }
}

#[test]
fn mixed_chain_model() {
    let chain = mixed();
    assert_eq!(chain.robot_name(), "mixed");
    assert_eq!(chain.joint_names().collect::<Vec<_>>(), ["j1", "j2", "j3", "j4"]);
    assert_eq!(chain.link_names().collect::<Vec<_>>(), ["base", "l1", "l1b", "l2", "l3", "l4", "tip"]);
    let j = chain.joints();
    assert_eq!(
        j.iter().map(|j| j.joint_type()).collect::<Vec<_>>(),
        [JointType::Revolute, JointType::Continuous, JointType::Prismatic, JointType::Revolute]
    );
    // Axes are normalised; the continuous joint is unlimited; velocities as written (none for j2).
    assert!((j[0].axis().into_inner() - Vec3::new(1.0, 1.0, 0.0) / 2f64.sqrt()).norm() < 1e-15);
    assert_eq!(j[2].axis().into_inner(), Vec3::z());
    assert_eq!(j[1].position_limits(), None);
    assert_eq!(j[1].velocity_limit(), None);
    assert_eq!(j[2].velocity_limit(), Some(0.5));
    assert_eq!(j[1].parent_link(), "l1b");
    assert_eq!(j[1].child_link(), "l2");
    // The fixed joint j1_fixed is folded into j2's placement.
    let fixed =
        Pose::new(Vec3::new(0.05, -0.02, 0.1), Vec3::zeros()) * nalgebra::Rotation3::from_euler_angles(0.2, 0.4, -0.3);
    let origin =
        Pose::new(Vec3::new(0.2, 0.0, 0.0), Vec3::zeros()) * nalgebra::Rotation3::from_euler_angles(-1.0, 0.2, 0.0);
    assert!((j[1].placement().to_homogeneous() - (fixed * origin).to_homogeneous()).amax() < 1e-15);
    // The base is not the root: poses are in the base frame, whatever `world_joint` says.
    assert!(
        (chain.link_pose(&[0.0; 4], "base").unwrap().to_homogeneous() - Pose::identity().to_homogeneous()).amax()
            == 0.0
    );
    // Link poses along the chain compose to the tip pose.
    let q = [0.3, 1.0, 0.05, -0.4];
    let l4 = chain.link_pose(&q, "l4").unwrap();
    let tip = chain.fkine(&q).unwrap();
    assert!(((l4 * chain.tip_offset()).to_homogeneous() - tip.to_homogeneous()).amax() < 1e-15);
    assert!(matches!(chain.link_pose(&q, "side"), Err(Error::LinkNotOnChain { .. })));
    assert!(matches!(chain.link_pose(&q, "world"), Err(Error::LinkNotOnChain { .. })));
}

#[test]
fn base_equal_to_tip_is_an_empty_chain() {
    let chain = Robot::from_urdf_str(MIXED, "l2", "l2").unwrap();
    assert_eq!(chain.dof(), 0);
    let (pose, j) = chain.jacobian(&[], JacobianFrame::Base).unwrap();
    assert_eq!(pose, Pose::identity());
    assert_eq!(j.ncols(), 0);
    // Only fixed joints: a constant pose.
    let chain = Robot::from_urdf_str(MIXED, "l1", "l1b").unwrap();
    assert_eq!(chain.dof(), 0);
    assert!((chain.fkine(&[]).unwrap().translation.vector - Vec3::new(0.05, -0.02, 0.1)).norm() < 1e-16);
}

// ------------------------------------------------------------------ input errors

#[test]
fn wrong_joint_vectors_are_typed_errors() {
    let chain = Robot::panda_like().unwrap();
    let err = chain.fkine(&[0.0; 6]).unwrap_err();
    assert!(matches!(err, Error::JointCountMismatch { input: "q", expected: 7, got: 6 }), "{err}");
    assert_eq!(err.to_string(), "q: the chain has 7 degrees of freedom, got 6");
    let mut q = [0.0; 7];
    q[3] = f64::NAN;
    let err = chain.fkine(&q).unwrap_err();
    assert!(matches!(err, Error::NonFiniteJointValue { input: "q", index: 3, .. }), "{err}");
    q[3] = f64::INFINITY;
    assert!(matches!(chain.jacobian(&q, JacobianFrame::Tip), Err(Error::NonFiniteJointValue { index: 3, .. })));
    let mut j = Matrix6xX::zeros(6);
    let err = chain.jacobian_into(&[0.0; 7], JacobianFrame::Base, &mut j).unwrap_err();
    assert!(matches!(err, Error::JointCountMismatch { input: "jacobian columns", expected: 7, got: 6 }));
    // Limits are not enforced by kinematics: q = 0 is outside panda_joint4's range and still fine.
    assert!(!chain.within_limits(&[0.0; 7]).unwrap());
    assert!(chain.fkine(&[0.0; 7]).is_ok());
    assert!(chain.fkine(&[100.0; 7]).is_ok());
}

// ------------------------------------------------------------------ limits

#[test]
fn clamp_and_within_limits() {
    let chain = mixed();
    let mut q = [2.0, 50.0, -0.5, 1.0];
    assert!(!chain.within_limits(&q).unwrap());
    chain.clamp_to_limits(&mut q).unwrap();
    assert_eq!(q, [1.5, 50.0, -0.1, 1.0], "the continuous joint is not clamped nor wrapped");
    assert!(chain.within_limits(&q).unwrap());
    assert!(matches!(chain.clamp_to_limits(&mut [0.0; 3]), Err(Error::JointCountMismatch { .. })));
}

#[test]
fn velocity_saturation_keeps_the_direction() {
    let chain = mixed(); // velocity limits 2, none, 0.5, 1
    let mut qdot = [1.0, 100.0, 1.0, -0.5];
    let s = chain.saturate_velocity(&mut qdot).unwrap();
    assert_eq!(s, 0.5);
    assert_eq!(qdot, [0.5, 50.0, 0.5, -0.25]);
    let mut slow = [0.1, 0.1, 0.1, 0.1];
    assert_eq!(chain.saturate_velocity(&mut slow).unwrap(), 1.0);
    assert_eq!(slow, [0.1; 4]);
}

#[test]
fn integration_respects_velocity_and_position_limits() {
    let chain = mixed();
    let mut q = [1.4, 3.0, 0.0, 0.0];
    let s = chain.integrate(&mut q, &[4.0, 10.0, 0.25, 0.5], 0.1).unwrap();
    assert_eq!(s, 0.5); // j1 at 4 rad/s > 2 rad/s
    assert!((q[0] - 1.5).abs() < 1e-15, "clamped at the upper limit, got {}", q[0]);
    assert!((q[1] - 3.5).abs() < 1e-15, "continuous joint moves freely past π, got {}", q[1]);
    assert!((q[2] - 0.0125).abs() < 1e-15);
    assert!((q[3] - 0.025).abs() < 1e-15);
    let err = chain.integrate(&mut q, &[0.0; 4], -0.1).unwrap_err();
    assert!(matches!(err, Error::Core(vs_core::Error::OutOfRange { input: "dt", .. })), "{err}");
    assert!(matches!(
        chain.integrate(&mut q, &[f64::NAN, 0.0, 0.0, 0.0], 0.1),
        Err(Error::NonFiniteJointValue { input: "qdot", .. })
    ));
}

// ------------------------------------------------------------------ camera

#[test]
fn camera_mounts() {
    let mut chain = Robot::ur5e_like().unwrap();
    let q = [0.2, -1.0, 1.3, -0.7, 1.2, 0.4];
    assert!(matches!(chain.camera_pose(&q), Err(Error::NoCamera)));

    let e_from_c = Pose::new(Vec3::new(0.0, 0.05, 0.02), Vec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
    chain.set_camera(CameraMount::OnTip { e_from_c }).unwrap();
    let fk = chain.fkine(&q).unwrap();
    assert_eq!(chain.camera_pose(&q).unwrap(), fk * e_from_c);
    let mut j = SMatrix::<f64, 6, 6>::zeros();
    chain.camera_jacobian_into(&q, &mut j).unwrap();
    let (_, j_tip) = chain.jacobian(&q, JacobianFrame::Tip).unwrap();
    assert!((j - velocity_twist(&e_from_c.inverse()) * j_tip).amax() < 1e-15);

    let f_from_c = Pose::new(Vec3::new(1.0, 0.2, 0.8), Vec3::new(0.3, 2.0, -0.1));
    chain.set_camera(CameraMount::Fixed { f_from_c }).unwrap();
    assert_eq!(chain.camera(), Some(&CameraMount::Fixed { f_from_c }));
    assert_eq!(chain.camera_pose(&q).unwrap(), f_from_c);
    let base_from_c = chain.camera_jacobian_into(&q, &mut j).unwrap();
    assert_eq!(base_from_c, f_from_c);
    let (_, j_world) = chain.jacobian(&q, JacobianFrame::Spatial).unwrap();
    assert!((j - velocity_twist(&f_from_c.inverse()) * j_world).amax() < 1e-14);

    // A non-rigid pose is rejected by vs-core's check, naming the input.
    let bad = Pose::from_parts(
        nalgebra::Translation3::new(0.0, 0.0, 0.0),
        nalgebra::Rotation3::from_matrix_unchecked(Mat3::identity() * 2.0),
    );
    let err = chain.set_camera(CameraMount::OnTip { e_from_c: bad }).unwrap_err();
    assert!(matches!(err, Error::Core(vs_core::Error::NotARotation { input: "eMc", .. })), "{err}");
    chain.clear_camera();
    assert_eq!(chain.camera(), None);
}

// ------------------------------------------------------------------ the hot path allocates nothing

#[test]
fn hot_path_allocates_nothing() {
    let panda = Robot::panda_like().unwrap().with_camera(CameraMount::OnTip { e_from_c: Pose::identity() }).unwrap();
    let q = [0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.7];
    let mut j = SMatrix::<f64, 6, 7>::zeros();
    let mut j_dyn = Matrix6xX::zeros(7);
    let mut qv = q;
    let before = allocations();
    for frame in [JacobianFrame::Base, JacobianFrame::Tip, JacobianFrame::Spatial] {
        std::hint::black_box(panda.fkine(std::hint::black_box(&q)).unwrap());
        std::hint::black_box(panda.jacobian_into(&q, frame, &mut j).unwrap());
        std::hint::black_box(panda.jacobian_into(&q, frame, &mut j_dyn).unwrap());
        std::hint::black_box(panda.link_pose(&q, "panda_link4").unwrap());
        std::hint::black_box(panda.camera_jacobian_into(&q, &mut j).unwrap());
        std::hint::black_box(panda.integrate(&mut qv, &[0.1; 7], 0.01).unwrap());
    }
    assert_eq!(allocations() - before, 0);
}
