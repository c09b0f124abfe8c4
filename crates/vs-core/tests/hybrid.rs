//! Hybrid tasks: the projector leaves the primary task unchanged to first order, the chapter's sphere example
//! (turning round a sphere kept centred in the image), the large projection operator, and joint-limit
//! avoidance in joint space that stays active inside its critical zone.

use nalgebra::{SMatrix, SVector};
use vs_core::Error;
use vs_core::features::ellipse::Ellipse;
use vs_core::features::{Select, point::Point};
use vs_core::gain::Gain;
use vs_core::hybrid::{HybridTask, JointLimits, JointZone, Projector, Secondary, large_projection_switch};
use vs_core::math::{Mat6, Pose, Vec3, Vec6, pose_from_parts};
use vs_core::robot::Configuration;
use vs_core::se3::exp_se3;
use vs_core::stack::Stack;
use vs_core::theta_u::rotation;

const RADIUS: f64 = 0.1;
const DT: f64 = 0.04;
const OBJECT: [[f64; 3]; 4] = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]];

fn pose(t: [f64; 3], tu_deg: [f64; 3]) -> Pose {
    let d = std::f64::consts::PI / 180.0;
    pose_from_parts(&Vec3::new(t[0], t[1], t[2]), &rotation(&Vec3::new(tu_deg[0] * d, tu_deg[1] * d, tu_deg[2] * d)))
}

/// The camera moved by `v` for `dt`: `cMo ← exp(v dt)⁻¹ cMo`.
fn advance(c_from_o: &Pose, v: &Vec6, dt: f64) -> Pose {
    exp_se3(v, dt).inverse() * c_from_o
}

/// The sphere (centre = object origin) seen from `cMo`.
fn sphere_stack(c_from_o: &Pose, desired: &Ellipse) -> Stack<5> {
    let e = Ellipse::from_sphere(&c_from_o.translation.vector, RADIUS).unwrap();
    let mut stack = Stack::<5>::new();
    stack.push(&e, desired, Select::ALL).unwrap();
    stack
}

fn points(c_from_o: &Pose) -> [Point; 4] {
    OBJECT.map(|p| Point::from_camera_point(&(c_from_o * nalgebra::Point3::from(Vec3::from(p))).coords).unwrap())
}

fn point_stack<const K: usize>(c_from_o: &Pose, cd_from_o: &Pose, n: usize) -> Stack<K> {
    let mut stack = Stack::<K>::new();
    for (p, pd) in points(c_from_o).iter().zip(points(cd_from_o).iter()).take(n) {
        stack.push(p, pd, Select::ALL).unwrap();
    }
    stack
}

fn secondaries() -> [Secondary<6>; 3] {
    [
        Secondary::Velocity(Vec6::new(0.1, -0.05, 0.02, 0.3, -0.1, 0.2)),
        Secondary::Gradient { gradient: Vec6::new(-1.0, 0.5, 0.3, 0.2, 0.1, -0.4), weight: 0.3 },
        Secondary::Task {
            e2: Vec6::new(0.2, 0.1, -0.1, 0.0, 0.3, 0.1),
            de2_dt: Vec6::new(0.0, 0.1, 0.0, -0.2, 0.0, 0.1),
        },
    ]
}

/// One primary task with and without its secondary task.
struct Case {
    name: &'static str,
    rank: usize,
    w_is_l: bool,
    v1: Vec6,
    v: Vec6,
    /// `L̂` padded to 5 rows.
    l: SMatrix<f64, 5, 6>,
}

#[test]
fn the_projector_leaves_the_primary_task_unchanged_to_first_order() {
    let cd_from_o = pose([0.0, 0.0, 0.5], [0.0, 0.0, 0.0]);
    let c_from_o = pose([0.05, -0.03, 0.8], [10.0, -5.0, 20.0]);
    let desired = Ellipse::from_sphere(&Vec3::new(0.0, 0.0, 0.6), RADIUS).unwrap();
    let mut task5 = HybridTask::<5, 6>::new(Gain::constant(0.5).unwrap()).unwrap();
    let mut task4 = HybridTask::<4, 6>::new(Gain::constant(0.5).unwrap()).unwrap();
    let mut task2 = HybridTask::<2, 6>::new(Gain::constant(0.5).unwrap()).unwrap();
    for sec in secondaries() {
        // The sphere (k = 5, rank 3, W a basis of the row space), two points (k = 4 = rank, W = L̂) and one
        // point (k = 2 = rank).
        let s5 = sphere_stack(&c_from_o, &desired);
        let s4: Stack<4> = point_stack(&c_from_o, &cd_from_o, 2);
        let s2: Stack<2> = point_stack(&c_from_o, &cd_from_o, 1);
        let cases: [Case; 3] = [
            {
                let v1 = task5.primary(&s5.error_full(), 5, &s5.interaction_full(), None).unwrap();
                let v = task5.step(&s5, &sec).unwrap();
                Case {
                    name: "sphere",
                    rank: task5.rank(),
                    w_is_l: task5.w_is_interaction(),
                    v1,
                    v,
                    l: s5.interaction_full(),
                }
            },
            {
                let v1 = task4.primary(&s4.error_full(), 4, &s4.interaction_full(), None).unwrap();
                let v = task4.step(&s4, &sec).unwrap();
                let mut l = SMatrix::<f64, 5, 6>::zeros();
                l.fixed_rows_mut::<4>(0).copy_from(&s4.interaction_full());
                Case { name: "two points", rank: task4.rank(), w_is_l: task4.w_is_interaction(), v1, v, l }
            },
            {
                let v1 = task2.primary(&s2.error_full(), 2, &s2.interaction_full(), None).unwrap();
                let v = task2.step(&s2, &sec).unwrap();
                let mut l = SMatrix::<f64, 5, 6>::zeros();
                l.fixed_rows_mut::<2>(0).copy_from(&s2.interaction_full());
                Case { name: "one point", rank: task2.rank(), w_is_l: task2.w_is_interaction(), v1, v, l }
            },
        ];
        for Case { name, rank, w_is_l, v1, v, l } in cases {
            let dv = v - v1;
            // ė₁ = L v: the secondary part is in Ker L̂ (exactly, for L̂ = L).
            let de = (l * dv).norm();
            println!("{name}: rank {rank}, W = L̂: {w_is_l}, |v₂| = {:.3e}, |L v₂| = {de:.3e}", dv.norm());
            assert!(dv.norm() > 1e-3, "{name}: the secondary task did nothing");
            assert!(de <= 1e-13 * dv.norm().max(1.0), "{name}: L v₂ = {de:e}");
            // The primary part is unchanged.
            assert!(((l * v) - (l * v1)).norm() <= 1e-13);
        }
        assert!(!task5.w_is_interaction() && task5.rank() == 3);
        assert!(task4.w_is_interaction() && task4.rank() == 4);
        assert!(task2.w_is_interaction() && task2.rank() == 2);
    }

    // In simulation: one step with and without the secondary task changes s by O(dt²).
    let sec = Secondary::Velocity(Vec6::new(0.1, -0.05, 0.02, 0.3, -0.1, 0.2));
    let mut gaps = Vec::new();
    for dt in [0.04, 0.02, 0.01] {
        let stack = sphere_stack(&c_from_o, &desired);
        let v1 = task5.step(&stack, &Secondary::None).unwrap();
        let v = task5.step(&stack, &sec).unwrap();
        let s1 = sphere_stack(&advance(&c_from_o, &v1, dt), &desired);
        let s2 = sphere_stack(&advance(&c_from_o, &v, dt), &desired);
        let gap = (s1.error() - s2.error()).norm();
        let moved = (s1.error() - stack.error()).norm();
        println!("dt = {dt}: |Δe₁ (with − without secondary)| = {gap:.3e} (e₁ moved by {moved:.3e})");
        gaps.push(gap);
    }
    for w in gaps.windows(2) {
        let ratio = w[0] / w[1];
        assert!((3.5..4.5).contains(&ratio), "not second order: ratio {ratio}");
    }
}

#[test]
fn task_function_and_its_derivative() {
    // e = W⁺e₁ + (I − W⁺W) e₂ [6.92], ∂ê/∂t = W⁺ ∂ê₁/∂t + (I − W⁺W) ∂e₂/∂t [6.100], v = −λ e − ∂ê/∂t [6.97].
    let desired = Ellipse::from_sphere(&Vec3::new(0.0, 0.0, 0.6), RADIUS).unwrap();
    let stack = sphere_stack(&pose([0.05, -0.03, 0.8], [0.0; 3]), &desired);
    let lambda = 0.7;
    let mut task = HybridTask::<5, 6>::new(Gain::constant(lambda).unwrap()).unwrap();
    let (e2, de2) = (Vec6::new(0.2, 0.1, -0.1, 0.0, 0.3, 0.1), Vec6::new(0.0, 0.1, 0.0, -0.2, 0.0, 0.1));
    let de1 = SVector::<f64, 5>::new(0.01, -0.02, 0.001, 0.0, 0.002);
    let v = task.step_with_feedforward(&stack, &de1, &Secondary::Task { e2, de2_dt: de2 }).unwrap();
    let l = stack.interaction_full();
    let lp = l.pseudo_inverse(1e-9).unwrap();
    let p = Mat6::identity() - lp * l;
    let e = lp * stack.error_full() + p * e2;
    let de = lp * de1 + p * de2;
    assert!((task.task_error() - e).norm() < 1e-12);
    assert!((task.task_rate() - de).norm() < 1e-12);
    assert!((v - (-lambda * e - de)).norm() < 1e-12);
    assert!((task.classic_projector() - p).norm() < 1e-12);
    assert!((task.w_pinv_w() - lp * l).norm() < 1e-12);
    assert_eq!(task.free_dofs(), 3);
}

/// Servoes on the sphere for 24 s with time step `dt` and the free velocity `(vx, 0, …)`: the final
/// `‖s − s*‖` and the final camera origin in the sphere's frame.
fn orbit(dt: f64, vx: f64) -> (f64, Vec3) {
    let desired = Ellipse::from_sphere(&Vec3::new(0.0, 0.0, 1.0), RADIUS).unwrap();
    let mut c_from_o = pose([0.15, -0.1, 1.3], [0.0, 0.0, 0.0]);
    let mut task = HybridTask::<5, 6>::new(Gain::constant(0.5).unwrap()).unwrap();
    let sec = Secondary::Velocity(Vec6::new(vx, 0.0, 0.0, 0.0, 0.0, 0.0));
    let n = (24.0 / dt).round() as usize;
    let mut last = 0.0;
    for _ in 0..n {
        let stack = sphere_stack(&c_from_o, &desired);
        let v = task.step(&stack, &sec).unwrap();
        assert_eq!(task.rank(), 3);
        last = stack.error().norm();
        c_from_o = advance(&c_from_o, &v, dt);
    }
    (last, c_from_o.inverse().translation.vector)
}

#[test]
fn sphere_example_turns_round_the_sphere() {
    // The chapter's example: centre the sphere at a given size (3 constraints: a pivot-ball link) and move
    // at a constant velocity along x in what is free: the camera turns round the sphere while the image
    // converges as it would without the secondary task (e^{−λt}: 0.14 → ~1e-6 in 24 s).
    for dt in [DT, DT / 2.0] {
        let (still, at_still) = orbit(dt, 0.0);
        let (error, at) = orbit(dt, 0.2);
        let (distance, angle) = (at.norm(), at.angle(&at_still));
        println!(
            "sphere, dt = {dt}: after 24 s ‖s − s*‖ = {error:.3e} (without the secondary task {still:.3e}), \
             distance to the centre {distance:.7} m, turned {:.1}° round it (vs without)",
            angle.to_degrees()
        );
        assert!(error < 5e-6 && (error / still - 1.0).abs() < 0.1, "{error:e} vs {still:e}");
        assert!((distance - 1.0).abs() < 1e-5, "distance {distance}");
        // At the distance 1 m, P (0.2, 0, …) = (0.1, 0, 0, 0, −0.1, 0): 0.1 rad/s.
        assert!(angle > 1.8, "turned only {angle} rad");
    }
}

#[test]
fn large_projection_operator() {
    // A 4-point task constrains all 6 DOF: the classic projector is zero, the large one is not while ‖e‖ is
    // large, and what it lets through keeps ‖e‖ unchanged to first order.
    let cd_from_o = pose([0.0, 0.0, 0.5], [0.0; 3]);
    let c_from_o = pose([0.3, -0.2, 1.2], [20.0, -10.0, 60.0]);
    let stack: Stack<8> = point_stack(&c_from_o, &cd_from_o, 4);
    let sec = Secondary::Velocity(Vec6::new(0.1, -0.05, 0.02, 0.3, -0.1, 0.2));
    let mut classic = HybridTask::<8, 6>::new(Gain::constant(0.5).unwrap()).unwrap();
    let mut large =
        HybridTask::<8, 6>::new(Gain::constant(0.5).unwrap()).unwrap().with_projector(Projector::VISP_LARGE).unwrap();
    let v_classic = classic.step(&stack, &sec).unwrap();
    let v1 = classic.primary_velocity().to_owned();
    assert_eq!(classic.free_dofs(), 0);
    assert!(classic.classic_projector().norm() < 1e-9);
    assert!((v_classic - v1).norm() < 1e-9);
    let v_large = large.step(&stack, &sec).unwrap();
    let e = stack.error_full();
    let norm_e = e.norm();
    println!(
        "‖e‖ = {norm_e:.3}, switch λ̄ = {:.3}, |P| = {:.3}, |v₂| = {:.3e}",
        large.switch(),
        large.projector().norm(),
        (v_large - v1).norm()
    );
    assert!(norm_e > 0.7 && large.switch() == 1.0);
    let dv = v_large - v1;
    assert!(dv.norm() > 1e-2);
    // d‖e‖²/dt = 2 eᵀ L v: unchanged by the secondary part.
    let l = stack.interaction_full();
    assert!((e.transpose() * l * dv)[0].abs() < 1e-12 * dv.norm() * (l.transpose() * e).norm());
    // Near the goal the switch falls to 0 and the large projector is the classic one.
    assert_eq!(large_projection_switch(0.05, 0.1, 0.7).unwrap(), 0.0);
    assert!((large_projection_switch(0.4, 0.1, 0.7).unwrap() - 0.5).abs() < 1e-15);
    let near = point_stack::<8>(&pose([0.001, 0.0, 0.5], [0.0; 3]), &cd_from_o, 4);
    large.step(&near, &sec).unwrap();
    assert_eq!(large.switch(), 0.0);
    assert!((large.projector() - large.classic_projector()).norm() < 1e-15);
    // At e = 0 exactly ViSP divides 0 by 0; here the projector is the classic one.
    let at_goal = point_stack::<8>(&cd_from_o, &cd_from_o, 4);
    let v = large.step(&at_goal, &sec).unwrap();
    assert!(v.iter().all(|x| x.is_finite()) && v.norm() < 1e-9);
}

/// A toy 7-joint arm with a constant Jacobian `eJe = [I₆ | c]` (one redundant joint) and `cVe = I`.
fn arm() -> Configuration<7> {
    let mut e_j_e = SMatrix::<f64, 6, 7>::zeros();
    for i in 0..6 {
        e_j_e[(i, i)] = 1.0;
    }
    for (i, c) in [0.5, 0.2, 0.0, 0.0, 0.0, 0.3].iter().enumerate() {
        e_j_e[(i, 6)] = *c;
    }
    Configuration::EyeInHand { c_v_e: Mat6::identity(), e_j_e }
}

#[test]
fn joint_limit_avoidance_stays_active_in_the_critical_zone() {
    let cd_from_o = pose([0.0, 0.0, 0.5], [0.0; 3]);
    let configuration = arm();
    let limits7 = SVector::<f64, 7>::repeat(1.0);
    let q_max = limits7;
    let q_min = -limits7;
    let ours = JointLimits::new(&q_min, &q_max).unwrap();
    let visp = JointLimits::new(&q_min, &q_max).unwrap().with_return_gain(0.0).unwrap();
    let (l1_min, l0_min, l0_max, l1_max) = ours.thresholds(0).unwrap();
    assert!((l0_max - 0.8).abs() < 1e-15 && (l1_max - 0.86).abs() < 1e-12);
    assert!((l0_min + 0.8).abs() < 1e-15 && (l1_min + 0.86).abs() < 1e-12);

    // The primary task is done (s = s*), so it commands nothing; joint 0 sits past q_l1 (critical zone).
    let stack: Stack<8> = point_stack(&cd_from_o, &cd_from_o, 4);
    let mut task = HybridTask::<8, 7>::new(Gain::constant(0.5).unwrap()).unwrap();
    let mut q_ours = SVector::<f64, 7>::zeros();
    q_ours[0] = 0.95;
    let mut q_visp = q_ours;
    let m = configuration.velocity_map().unwrap();
    let j = stack.interaction_full() * m;
    for _ in 0..250 {
        let q_dot1 = task.step_joint(&stack, &configuration, &Secondary::None).unwrap();
        assert_eq!(task.free_dofs(), 1);
        let (q2, status) = task.joint_limit_avoidance(&ours, &q_ours).unwrap();
        // The avoidance never disturbs the primary task.
        assert!((j * q2).norm() < 1e-12);
        q_ours += (q_dot1 + q2) * DT;
        let (q2v, status_v) = task.joint_limit_avoidance(&visp, &q_visp).unwrap();
        q_visp += (q_dot1 + q2v) * DT;
        assert!(!status.blocked[0] && !status_v.blocked[0]);
    }
    let (_, status) = ours.velocity(&q_ours, &SVector::zeros(), task.projector()).unwrap();
    let (_, status_v) = visp.velocity(&q_visp, &SVector::zeros(), task.projector()).unwrap();
    println!(
        "joint 0 from 0.95 (critical zone past {l1_max:.2}) after 10 s with the primary task at rest: \
         ours {:.4} ({:?}), without the return term (ViSP) {:.4} ({:?})",
        q_ours[0], status.zones[0], q_visp[0], status_v.zones[0]
    );
    assert_eq!(status_v.zones[0], JointZone::Critical);
    assert!((q_visp[0] - 0.95).abs() < 1e-12, "ViSP's scheme does nothing when q̇₁ = 0");
    assert!(q_ours[0] < l1_max, "ours left the critical zone: q0 = {}", q_ours[0]);

    // With the primary task driving joint 0 towards its limit, the avoidance reverses it (net −λ_tune q̇₁).
    let mut q = SVector::<f64, 7>::zeros();
    q[0] = 0.9;
    let mut q_dot1 = SVector::<f64, 7>::zeros();
    q_dot1[0] = 0.2;
    let p = task.projector();
    let (q2, _) = visp.velocity(&q, &q_dot1, p).unwrap();
    assert!(((q_dot1 + q2)[0] + 0.7 * 0.2).abs() < 1e-12, "net {}", (q_dot1 + q2)[0]);
    // Fast towards the limit (|q̇₁| > |P_00|), where ViSP switches the avoidance off: still on here.
    q_dot1[0] = 5.0;
    let (q2, _) = visp.velocity(&q, &q_dot1, p).unwrap();
    assert!((q_dot1 + q2)[0] < 0.0);
    // The lower limit, symmetrically.
    q[0] = -0.9;
    q_dot1[0] = -0.2;
    let (q2, _) = visp.velocity(&q, &q_dot1, p).unwrap();
    assert!(((q_dot1 + q2)[0] - 0.7 * 0.2).abs() < 1e-12);

    // The cost of [MAR 96]: 0 in the safe zone, its gradient grows with the intrusion.
    assert_eq!(ours.cost(&SVector::zeros()).unwrap(), 0.0);
    q[0] = 0.9;
    let g = ours.cost_gradient(&q).unwrap();
    assert!((g[0] - 0.1 / 2.0).abs() < 1e-15 && g.iter().skip(1).all(|x| *x == 0.0));
    assert!((ours.cost(&q).unwrap() - 0.5 * 0.01 / 2.0).abs() < 1e-15);
    // As a secondary task it drives the joint back, without disturbing the primary task.
    let mut q = SVector::<f64, 7>::zeros();
    q[0] = 0.95;
    let h0 = ours.cost(&q).unwrap();
    for _ in 0..100 {
        let gradient = ours.cost_gradient(&q).unwrap();
        let q_dot = task.step_joint(&stack, &configuration, &Secondary::Gradient { gradient, weight: 5.0 }).unwrap();
        assert!((j * q_dot).norm() < 1e-12);
        q += q_dot * DT;
    }
    println!("[MAR 96] gradient: cost {h0:.3e} -> {:.3e}, q0 = {:.4}", ours.cost(&q).unwrap(), q[0]);
    assert!(ours.cost(&q).unwrap() < 0.5 * h0);

    // A joint the projector cannot move is reported as blocked: 6 joints, a 6-DOF task.
    let mut e_j_e = SMatrix::<f64, 6, 6>::identity();
    e_j_e[(0, 1)] = 0.1;
    let mut task6 = HybridTask::<8, 6>::new(Gain::constant(0.5).unwrap()).unwrap();
    task6.step_joint(&stack, &Configuration::EyeInHand { c_v_e: Mat6::identity(), e_j_e }, &Secondary::None).unwrap();
    let lim6 = JointLimits::new(&-SVector::<f64, 6>::repeat(1.0), &SVector::<f64, 6>::repeat(1.0)).unwrap();
    let mut q6 = SVector::<f64, 6>::zeros();
    q6[2] = 0.99;
    let (q2, status) = task6.joint_limit_avoidance(&lim6, &q6).unwrap();
    assert!(status.blocked[2] && status.critical() == 1 && status.active() == 1 && q2.norm() == 0.0);
}

#[test]
fn rank_deficient_and_bad_input() {
    // Three aligned points: a rank drop, a bounded velocity.
    let mut stack = Stack::<6>::new();
    for x in [-0.1, 0.0, 0.1] {
        stack.push(&Point::new(x + 0.01, 0.0, 0.6).unwrap(), &Point::new(x, 0.0, 0.5).unwrap(), Select::ALL).unwrap();
    }
    let mut task = HybridTask::<6, 6>::new(Gain::constant(0.5).unwrap()).unwrap();
    let v2 = Vec6::repeat(0.1);
    let v = task.step(&stack, &Secondary::Velocity(v2)).unwrap();
    // v = −λ W⁺ e + (I − W⁺W) v₂ with an independent truncated pseudo-inverse (σ ≤ 1e-6 σ_max dropped).
    let n = stack.len();
    let w = nalgebra::DMatrix::from_fn(n, 6, |i, j| stack.interaction_full()[(i, j)]);
    let e = nalgebra::DVector::from_fn(n, |i, _| stack.error_full()[i]);
    let svd = w.clone().svd(true, true);
    let tol = 1e-6 * svd.singular_values.max();
    let w_pinv = svd.pseudo_inverse(tol).unwrap();
    let p = nalgebra::DMatrix::<f64>::identity(6, 6) - &w_pinv * &w;
    let want = -0.5 * &w_pinv * e + p * nalgebra::DVector::from_column_slice(v2.as_slice());
    assert!((0..6).all(|i| (v[i] - want[i]).abs() < 1e-12), "v = {v}, want {want}");
    assert!(task.rank() < 6);

    let fresh = HybridTask::<6, 6>::new(Gain::constant(0.5).unwrap()).unwrap();
    assert!(matches!(fresh.secondary(&Secondary::None), Err(Error::NotSet { .. })));
    assert!(matches!(task.step(&Stack::<6>::new(), &Secondary::None), Err(Error::EmptyStack)));
    let mut e = stack.error_full();
    e[0] = f64::NAN;
    assert!(matches!(
        task.primary(&e, 6, &stack.interaction_full(), None),
        Err(Error::NonFinite { input: "feature error s − s*", .. })
    ));
    assert!(matches!(
        task.primary(&stack.error_full(), 7, &stack.interaction_full(), None),
        Err(Error::CapacityExceeded { .. })
    ));
    assert!(matches!(
        task.step(&stack, &Secondary::Gradient { gradient: Vec6::zeros(), weight: -1.0 }),
        Err(Error::OutOfRange { .. })
    ));
    assert!(matches!(
        task.step(&stack, &Secondary::Velocity(Vec6::repeat(f64::INFINITY))),
        Err(Error::NonFinite { .. })
    ));
    let g = Gain::constant(0.5).unwrap();
    assert!(HybridTask::<6, 6>::new(g).unwrap().with_tolerance(-1.0).is_err());
    assert!(HybridTask::<6, 6>::new(g).unwrap().with_projector(Projector::Large { e0: 0.5, e1: 0.1 }).is_err());
    assert!(HybridTask::<6, 0>::new(g).is_err());
    let one = SVector::<f64, 2>::repeat(1.0);
    assert!(matches!(JointLimits::new(&one, &one), Err(Error::OutOfRange { .. })));
    assert!(JointLimits::new(&-one, &one).unwrap().with_thresholds(0.6, 0.3).is_err());
    assert!(JointLimits::new(&-one, &one).unwrap().with_lambda_tune(2.0).is_err());
    assert!(JointLimits::new(&-one, &one).unwrap().with_return_gain(f64::NAN).is_err());
    assert!(JointLimits::new(&-one, &one).unwrap().cost_gradient(&SVector::<f64, 2>::repeat(f64::NAN)).is_err());
}

/// Every parameter of the projectors and of joint-limit avoidance is checked where it is given, naming it:
/// limits whose range overflows gave NaN thresholds (every joint "safe"), and the public switch of the large
/// projector returned NaN for `e0 = e1` or a NaN norm.
#[test]
fn projector_and_joint_limit_parameters_are_checked() {
    let range_err = |r: Result<JointLimits<2>, Error>| {
        matches!(r, Err(Error::OutOfRange { input: "joint range q_max − q_min", .. }))
    };
    let huge = SVector::<f64, 2>::repeat(1e308);
    assert!(range_err(JointLimits::new(&-huge, &huge)), "a range of 2e308 overflows");
    let one = SVector::<f64, 2>::repeat(1.0);
    assert!(range_err(JointLimits::new(&one, &-one)));
    let ok = JointLimits::new(&-one, &one).unwrap();
    for (rho, rho1, name) in [
        (0.0, 0.3, "joint-limit ρ (rho)"),
        (0.5, 0.3, "joint-limit ρ (rho)"),
        (f64::NAN, 0.3, "joint-limit ρ (rho)"),
        (0.1, 0.0, "joint-limit ρ1 (rho1)"),
        (0.1, 1.5, "joint-limit ρ1 (rho1)"),
        (0.1, f64::NAN, "joint-limit ρ1 (rho1)"),
    ] {
        let r = ok.with_thresholds(rho, rho1);
        assert!(matches!(r, Err(Error::OutOfRange { input, .. }) if input == name), "ρ = {rho}, ρ1 = {rho1}: {r:?}");
    }
    assert!(ok.with_thresholds(0.49, 1.0).is_ok());
    for bad in [-0.1, 1.1, f64::NAN] {
        let r = ok.with_lambda_tune(bad);
        assert!(matches!(r, Err(Error::OutOfRange { input: "joint-limit λ_tune (lambda_tune)", .. })), "{bad}");
    }
    for bad in [-1.0, f64::INFINITY, f64::NAN] {
        let r = ok.with_return_gain(bad);
        assert!(matches!(r, Err(Error::OutOfRange { input: "joint-limit return gain (return_gain)", .. })), "{bad}");
    }
    // The large projector's switch: its thresholds as with_projector checks them, and its norm.
    for (e0, e1) in [(0.1, 0.1), (0.5, 0.1), (-0.1, 0.7), (0.1, f64::INFINITY), (f64::NAN, 0.7)] {
        assert!(matches!(large_projection_switch(0.1, e0, e1), Err(Error::OutOfRange { .. })), "({e0}, {e1})");
        let task = HybridTask::<6, 6>::new(Gain::constant(0.5).unwrap()).unwrap();
        assert!(task.with_projector(Projector::Large { e0, e1 }).is_err(), "({e0}, {e1})");
    }
    for bad in [f64::NAN, -1.0] {
        assert!(matches!(large_projection_switch(bad, 0.1, 0.7), Err(Error::OutOfRange { .. })), "‖e‖ = {bad}");
    }
    assert_eq!(large_projection_switch(f64::INFINITY, 0.1, 0.7).unwrap(), 1.0);
}
