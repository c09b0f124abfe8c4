//! Interaction matrices from data, in simulation: how far the learnt / estimated `L` is from the true one
//! (printed, and bounded), and IBVS run on depths estimated on line [CHA 96].

use nalgebra::{SMatrix, SVector};
use vs_core::Error;
use vs_core::estimation::{
    DepthEstimator, Difference, OnlineInteraction, UpdateRule, interaction_from_samples, learn_interaction,
};
use vs_core::features::{Select, point::Point};
use vs_core::gain::Gain;
use vs_core::law::{InteractionSource, Servo};
use vs_core::math::{Interaction, Pose, Vec2, Vec3, Vec6, pose_from_parts};
use vs_core::se3::exp_se3;
use vs_core::solve::Solver;
use vs_core::stack::Stack;
use vs_core::theta_u::rotation;

const OBJECT: [[f64; 3]; 4] = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]];
const DT: f64 = 0.04;

fn pose(t: [f64; 3], tu_deg: [f64; 3]) -> Pose {
    let d = std::f64::consts::PI / 180.0;
    pose_from_parts(&Vec3::new(t[0], t[1], t[2]), &rotation(&Vec3::new(tu_deg[0] * d, tu_deg[1] * d, tu_deg[2] * d)))
}

fn camera_points(c_from_o: &Pose) -> [Vec3; 4] {
    OBJECT.map(|p| (c_from_o * nalgebra::Point3::from(Vec3::from(p))).coords)
}

fn image(c_from_o: &Pose) -> [Vec2; 4] {
    camera_points(c_from_o).map(|x| Vec2::new(x.x / x.z, x.y / x.z))
}

fn s_of(c_from_o: &Pose) -> SVector<f64, 8> {
    let im = image(c_from_o);
    SVector::<f64, 8>::from_fn(|i, _| if i % 2 == 0 { im[i / 2].x } else { im[i / 2].y })
}

/// The true `L_s` of the 4 points (true depths).
fn true_l(c_from_o: &Pose) -> Interaction<8> {
    let mut stack = Stack::<8>::new();
    for x in camera_points(c_from_o) {
        let p = Point::from_camera_point(&x).unwrap();
        stack.push(&p, &p, Select::ALL).unwrap();
    }
    stack.interaction_full()
}

fn rel(a: &Interaction<8>, b: &Interaction<8>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn offline_learning_by_small_motions() {
    let c_from_o = pose([0.03, -0.02, 0.6], [10.0, -5.0, 20.0]);
    let truth = true_l(&c_from_o);
    let measure = |d: &Vec6| Ok(s_of(&(exp_se3(d, 1.0).inverse() * c_from_o)));
    println!("offline learning, 4 points at Z ≈ 0.6 m: ‖L̂ − L‖_F / ‖L‖_F");
    let mut errors = Vec::new();
    for (difference, h) in [
        (Difference::Central, 1e-2),
        (Difference::Central, 1e-3),
        (Difference::Central, 1e-4),
        (Difference::Forward, 1e-3),
        (Difference::Forward, 1e-5),
    ] {
        let l = learn_interaction(measure, &Vec6::repeat(h), difference).unwrap();
        let err = rel(&l, &truth);
        println!("  {difference:?}, h = {h:e}: {err:.3e}");
        errors.push(err);
    }
    assert!(errors[0] < 1e-3 && errors[1] < 1e-5 && errors[2] < 1e-7, "{errors:?}");
    // Central differences are second order, forward ones first order.
    assert!((50.0..200.0).contains(&(errors[0] / errors[1])));
    assert!(errors[3] < 1e-2 && errors[4] < 1e-4);

    // Least squares from 12 arbitrary small motions.
    let mut dr = SMatrix::<f64, 6, 12>::zeros();
    let mut ds = SMatrix::<f64, 8, 12>::zeros();
    let s0 = s_of(&c_from_o);
    for i in 0..12 {
        let d = Vec6::from_fn(|j, _| 1e-4 * (((i * 7 + j * 3) % 11) as f64 - 5.0));
        dr.set_column(i, &d);
        ds.set_column(i, &(s_of(&(exp_se3(&d, 1.0).inverse() * c_from_o)) - s0));
    }
    let (l, rank) = interaction_from_samples(&ds, &dr, 1e-9).unwrap();
    let err = rel(&l, &truth);
    println!("  least squares, 12 motions of ~5e-4: {err:.3e} (rank {rank})");
    assert_eq!(rank, 6);
    assert!(err < 1e-3);
    // Motions exciting only the translations: rank 3, the rotation columns are not learnt (zero).
    let mut dr3 = dr;
    dr3.fixed_rows_mut::<3>(3).fill(0.0);
    let mut ds3 = ds;
    for i in 0..12 {
        let d: Vec6 = dr3.column(i).into_owned();
        ds3.set_column(i, &(s_of(&(exp_se3(&d, 1.0).inverse() * c_from_o)) - s0));
    }
    let (l3, rank3) = interaction_from_samples(&ds3, &dr3, 1e-9).unwrap();
    assert_eq!(rank3, 3);
    assert!(l3.fixed_columns::<3>(3).norm() < 1e-12);
    let err3 = (l3.fixed_columns::<3>(0) - truth.fixed_columns::<3>(0)).norm() / truth.fixed_columns::<3>(0).norm();
    assert!(err3 < 1e-3, "{err3}");
}

/// IBVS with an online-estimated `L̂`: returns the final `‖s − s*‖`, the estimation errors at some
/// iterations and the mean one-step prediction errors `‖Δs − L̂Δr‖/‖Δs‖` of `L̂` and of the initial matrix.
fn servo_online(rule: UpdateRule, l0: &Interaction<8>) -> (f64, Vec<(usize, f64)>, f64, f64) {
    let cd_from_o = pose([0.0, 0.0, 0.5], [0.0; 3]);
    let s_star = s_of(&cd_from_o);
    let mut c_from_o = pose([0.05, -0.04, 0.7], [8.0, -6.0, 25.0]);
    let mut online = OnlineInteraction::new(l0, 8, rule).unwrap();
    let solver = Solver::new();
    let mut report = Vec::new();
    let (mut pred, mut pred0, mut n) = (0.0, 0.0, 0);
    let mut s = s_of(&c_from_o);
    for k in 0..400 {
        if [0, 10, 50, 100, 399].contains(&k) {
            report.push((k, rel(online.interaction(), &true_l(&c_from_o))));
        }
        let v = -0.5 * solver.solve(online.interaction(), 8, &(s - s_star)).0;
        let dr = v * DT;
        c_from_o = exp_se3(&v, DT).inverse() * c_from_o;
        let s_next = s_of(&c_from_o);
        let ds = s_next - s;
        if online.update(&ds, &dr).unwrap() && ds.norm() > 1e-9 {
            pred += online.residual() / ds.norm();
            pred0 += (ds - l0 * dr).norm() / ds.norm();
            n += 1;
        }
        s = s_next;
    }
    ((s - s_star).norm(), report, pred / n as f64, pred0 / n as f64)
}

/// Persistent excitation at a fixed pose: pairs of opposite random small motions (the camera dithers round
/// the pose); returns ‖L̂ − L‖_F/‖L‖_F after 25, 100 and 400 updates.
fn dithering(rule: UpdateRule, l0: &Interaction<8>) -> [f64; 3] {
    let c_ref = pose([0.05, -0.04, 0.7], [8.0, -6.0, 25.0]);
    let truth = true_l(&c_ref);
    let mut online = OnlineInteraction::new(l0, 8, rule).unwrap();
    let mut c_from_o = c_ref;
    let mut state = 12345u64;
    let mut rand = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let mut out = [0.0; 3];
    let mut v = Vec6::zeros();
    for k in 0..400 {
        v = if k % 2 == 0 { Vec6::from_fn(|_, _| 0.05 * rand()) } else { -v };
        let s = s_of(&c_from_o);
        c_from_o = exp_se3(&v, DT).inverse() * c_from_o;
        online.update(&(s_of(&c_from_o) - s), &(v * DT)).unwrap();
        match k {
            24 => out[0] = rel(online.interaction(), &truth),
            99 => out[1] = rel(online.interaction(), &truth),
            399 => out[2] = rel(online.interaction(), &truth),
            _ => {}
        }
    }
    out
}

#[test]
fn online_estimation_during_the_servo() {
    // Start from L_{s*} computed with a wrong depth (1 m instead of 0.5 m) at the desired image.
    let cd_from_o = pose([0.0, 0.0, 0.5], [0.0; 3]);
    let mut l0 = Stack::<8>::new();
    for x in image(&cd_from_o) {
        let p = Point::new(x.x, x.y, 1.0).unwrap();
        l0.push(&p, &p, Select::ALL).unwrap();
    }
    let l0 = l0.interaction_full();
    println!("online estimation (start: L(s*) with Z = 1 m instead of 0.5 m):");
    for rule in [UpdateRule::Broyden { alpha: 0.5 }, UpdateRule::RecursiveLeastSquares { forgetting: 0.9 }] {
        let (final_error, report, pred, pred0) = servo_online(rule, &l0);
        let figures: Vec<String> = report.iter().map(|(k, e)| format!("k={k}: {e:.3e}")).collect();
        println!("  {rule:?} during IBVS: ‖L̂ − L‖_F/‖L‖_F {}", figures.join(", "));
        println!(
            "    mean one-step prediction error ‖Δs − L̂Δr‖/‖Δs‖ {pred:.3e} (the initial matrix: {pred0:.3e}); \
             final ‖s − s*‖ {final_error:.3e}"
        );
        assert!(final_error < 1e-3, "{rule:?}: did not converge ({final_error:e})");
        // Along the motion the servo makes, L̂ predicts Δs far better than the initial matrix; the whole of L
        // is not observable from one straight-line approach (the full-matrix error does not fall).
        assert!(pred < 0.1 * pred0, "{rule:?}: prediction error {pred} vs {pred0}");
        // With persistent excitation the whole matrix converges.
        let dither = dithering(rule, &l0);
        println!(
            "  {rule:?} dithering round one pose: ‖L̂ − L‖_F/‖L‖_F after 25 / 100 / 400 updates: {:.3e} / {:.3e} / {:.3e}",
            dither[0], dither[1], dither[2]
        );
        assert!(dither[2] < 1e-2 && dither[2] < 0.05 * report[0].1, "{rule:?}: {dither:?}");
    }
}

/// IBVS on estimated depths from `c_from_o`: returns per iteration (max relative depth error,
/// ‖L̂ − L‖_F/‖L‖_F) and the final ‖s − s*‖.
fn servo_estimated_depths(mut c_from_o: Pose, prior: f64, steps: usize) -> (Vec<(f64, f64)>, f64) {
    let cd_from_o = pose([0.0, 0.0, 0.5], [0.0; 3]);
    let desired = camera_points(&cd_from_o).map(|x| Point::from_camera_point(&x).unwrap());
    let mut servo = Servo::<8>::new(Gain::constant(0.5).unwrap(), InteractionSource::Current);
    let mut depths = DepthEstimator::<4>::new(&[prior; 4]).unwrap();
    let mut history = Vec::new();
    let mut error = 0.0;
    for _ in 0..steps {
        let current = image(&c_from_o);
        let truth = camera_points(&c_from_o);
        let mut stack = Stack::<8>::new();
        for (p, pd) in depths.points(&current).unwrap().iter().zip(&desired) {
            stack.push(p, pd, Select::ALL).unwrap();
        }
        let depth_err = depths.depths().iter().zip(&truth).map(|(z, x)| ((z - x.z) / x.z).abs()).fold(0.0, f64::max);
        history.push((depth_err, rel(&stack.interaction_full(), &true_l(&c_from_o))));
        error = stack.error().norm();
        let v = servo.step(&stack).unwrap();
        c_from_o = exp_se3(&v, DT).inverse() * c_from_o;
        let next = image(&c_from_o);
        depths.update(&current, &next, &v, DT).unwrap();
    }
    (history, error)
}

#[test]
fn ibvs_without_known_depths() {
    let start = pose([0.05, -0.05, 0.8], [10.0, -10.0, 30.0]);
    let (history, final_error) = servo_estimated_depths(start, 0.5, 400);
    println!("IBVS on depths estimated on line (prior Z = 0.5 m for all 4 points, true 0.66–0.94 m):");
    for k in [0, 1, 2, 3, 5, 10, 50, 100, 200, 399] {
        let (dz, dl) = history[k];
        println!("  k = {k:>3}: max |Ẑ − Z|/Z = {dz:.3e}, ‖L̂ − L‖_F/‖L‖_F = {dl:.3e}");
    }
    println!("  final ‖s − s*‖ = {final_error:.3e}");
    assert!(history[0].0 > 0.2, "the prior is wrong");
    let worst_after: f64 = history[5..].iter().map(|h| h.1).fold(0.0, f64::max);
    println!("  worst ‖L̂ − L‖_F/‖L‖_F from k = 5 on: {worst_after:.3e}");
    assert!(worst_after < 1e-3, "{worst_after}");
    assert!(history[5..].iter().all(|h| h.0 < 1e-3));
    assert!(final_error < 1e-3);

    // Scenario A (large rotation), with the prior at the desired depth.
    let a = pose([-0.1, -0.1, 1.0], [40.0, 10.0, 60.0]);
    let (history, final_error) = servo_estimated_depths(a, 0.5, 400);
    let worst_after: f64 = history[5..].iter().map(|h| h.1).fold(0.0, f64::max);
    println!(
        "scenario A: ‖L̂ − L‖/‖L‖ {:.3e} at k = 0, worst from k = 5 on {worst_after:.3e}, final ‖s − s*‖ {final_error:.3e}",
        history[0].1
    );
    assert!(worst_after < 1e-2 && final_error < 1e-3);
}

#[test]
fn bad_input_is_a_typed_error() {
    let l = Interaction::<8>::zeros();
    assert!(matches!(OnlineInteraction::new(&l, 0, UpdateRule::Broyden { alpha: 0.5 }), Err(Error::EmptyStack)));
    assert!(matches!(
        OnlineInteraction::new(&l, 9, UpdateRule::Broyden { alpha: 0.5 }),
        Err(Error::CapacityExceeded { .. })
    ));
    assert!(matches!(OnlineInteraction::new(&l, 8, UpdateRule::Broyden { alpha: 1.5 }), Err(Error::OutOfRange { .. })));
    assert!(OnlineInteraction::new(&l, 8, UpdateRule::RecursiveLeastSquares { forgetting: 0.0 }).is_err());
    let mut o = OnlineInteraction::new(&l, 8, UpdateRule::Broyden { alpha: 0.5 }).unwrap();
    // A restored update count at its maximum saturates (it overflowed, a panic in a debug build).
    let mut state = *o.state();
    state.updates = u64::MAX;
    let mut at_max = OnlineInteraction::from_parts(*o.config(), state).unwrap();
    assert!(at_max.update(&SVector::repeat(0.01), &Vec6::repeat(0.1)).unwrap());
    assert_eq!(at_max.updates(), u64::MAX);
    assert!(!o.update(&SVector::zeros(), &Vec6::zeros()).unwrap());
    assert!(matches!(o.update(&SVector::repeat(f64::NAN), &Vec6::repeat(0.1)), Err(Error::NonFinite { .. })));
    assert!(learn_interaction(|_| Ok(SVector::<f64, 2>::zeros()), &Vec6::repeat(-1e-3), Difference::Central).is_err());
    assert!(matches!(
        learn_interaction(|_| Ok(SVector::<f64, 2>::repeat(f64::NAN)), &Vec6::repeat(1e-3), Difference::Forward),
        Err(Error::NonFinite { .. })
    ));
    let failing = learn_interaction(
        |_| Err::<SVector<f64, 2>, _>(Error::Degenerate { input: "robot", why: "moved out of the workspace" }),
        &Vec6::repeat(1e-3),
        Difference::Central,
    );
    assert!(matches!(failing, Err(Error::Degenerate { input: "robot", .. })));
    assert!(matches!(
        interaction_from_samples(&SMatrix::<f64, 2, 3>::zeros(), &SMatrix::<f64, 6, 3>::zeros(), 1e-6),
        Err(Error::Degenerate { .. })
    ));
    assert!(matches!(DepthEstimator::<2>::new(&[0.5, -1.0]), Err(Error::NonPositiveDepth { .. })));
    assert!(DepthEstimator::<2>::new(&[0.5, 1.0]).unwrap().with_forgetting(0.0).is_err());
    let mut d = DepthEstimator::<1>::new(&[0.5]).unwrap();
    let p = [Vec2::new(0.1, 0.0)];
    assert!(d.update(&p, &p, &Vec6::zeros(), 0.0).is_err());
    assert!(d.update(&p, &[Vec2::new(f64::NAN, 0.0)], &Vec6::zeros(), 0.04).is_err());
    // No translation: nothing is learnt, the prior stays.
    let z = d.update(&p, &p, &Vec6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.1), 0.04).unwrap();
    assert!((z[0] - 0.5).abs() < 1e-12 && d.information()[0] == 0.0);
}
