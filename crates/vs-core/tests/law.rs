//! The control laws: task function and the choices of `L̂` and `C`, gains, sequencing, feed-forward,
//! position-based and 2½-D laws, diagnostics, and bad input.

use nalgebra::{Point3, SMatrix, SVector};
use vs_core::Error;
use vs_core::diagnostics::DiagnosticsLevel;
use vs_core::features::affine::Affine;
use vs_core::features::generic::Generic;
use vs_core::features::{Select, point::Point};
use vs_core::gain::{Gain, GainInput};
use vs_core::law::{InteractionSource, Inversion, Servo};
use vs_core::math::{Interaction, Mat6, Pose, Vec3, Vec6, pose_from_parts};
use vs_core::pbvs::{PbvsKind, PositionBased, TwoHalfD, TwoHalfDSecond, pbvs_stack, theta_u_feature};
use vs_core::se3::exp_se3;
use vs_core::solve::{Method, Solver};
use vs_core::stack::Stack;
use vs_core::theta_u::{RotationKind, rotation};

const SQUARE: [[f64; 3]; 4] = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]];

fn pose(t: [f64; 3], tu_deg: [f64; 3]) -> Pose {
    let d = std::f64::consts::PI / 180.0;
    pose_from_parts(&Vec3::from(t), &rotation(&Vec3::new(tu_deg[0] * d, tu_deg[1] * d, tu_deg[2] * d)))
}

fn cd_from_o() -> Pose {
    pose([0.0, 0.0, 0.5], [0.0; 3])
}

fn image(c_from_o: &Pose, p: &[f64; 3]) -> Point {
    Point::from_camera_point(&(c_from_o * Point3::new(p[0], p[1], p[2])).coords).unwrap()
}

/// The stack of the points `obj` seen from `c_from_o` (current) and `c*Mo` (desired).
fn point_stack<const K: usize>(obj: &[[f64; 3]], c_from_o: &Pose, stack: &mut Stack<K>) {
    stack.clear();
    for p in obj {
        stack.push(&image(c_from_o, p), &image(&cd_from_o(), p), Select::ALL).unwrap();
    }
}

fn gain(l: f64) -> Gain {
    Gain::constant(l).unwrap()
}

fn pinv<const K: usize>(l: &Interaction<K>) -> SMatrix<f64, 6, K> {
    let d = nalgebra::DMatrix::from_column_slice(K, 6, l.as_slice()).pseudo_inverse(1e-12).unwrap();
    SMatrix::<f64, 6, K>::from_column_slice(d.as_slice())
}

fn start() -> Pose {
    pose([0.05, -0.03, 0.7], [10.0, -5.0, 20.0])
}

#[test]
fn k6_error_decays_by_one_minus_lambda_dt() {
    // Three points (k = 6), true depths, L̂ = L_s: ė = −λ e, so e(k+1) = (1 − λ dt) e(k) + O(dt²).
    let obj = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.05, 0.1, 0.02]];
    let (lambda, dt) = (0.5, 1e-3);
    let mut servo = Servo::<6>::new(gain(lambda), InteractionSource::Current);
    let mut stack = Stack::<6>::new();
    let mut c_from_o = start();
    for _ in 0..20 {
        point_stack(&obj, &c_from_o, &mut stack);
        let e0 = stack.error().into_owned();
        let v = servo.step(&stack).unwrap();
        assert_eq!(servo.diagnostics().rank, 6);
        c_from_o = exp_se3(&v, dt).inverse() * c_from_o;
        point_stack(&obj, &c_from_o, &mut stack);
        let e1 = stack.error().into_owned();
        for i in 0..6 {
            let predicted = (1.0 - lambda * dt) * e0[i];
            assert!((e1[i] - predicted).abs() <= 5.0 * dt * dt * e0.amax(), "component {i}: {} vs {predicted}", e1[i]);
        }
    }
}

#[test]
fn current_desired_mean_are_the_pseudo_inverses_of_their_matrices() {
    let mut stack = Stack::<8>::new();
    point_stack(&SQUARE, &start(), &mut stack);
    let e = stack.error_full();
    let (l, ls) = (stack.interaction_full(), stack.interaction_desired_full());
    for (source, m) in
        [(InteractionSource::Current, l), (InteractionSource::Desired, ls), (InteractionSource::Mean, (l + ls) * 0.5)]
    {
        for solver in [Solver::new(), Solver::new().svd_only()] {
            let mut servo = Servo::<8>::new(gain(0.5), source).with_solver(solver).unwrap();
            let v = servo.step(&stack).unwrap();
            let want = -0.5 * pinv(&m) * e;
            assert!((v - want).amax() < 1e-12, "{source:?}: {v} vs {want}");
            assert!((servo.e1() - pinv(&m) * e).amax() < 1e-12);
            assert_eq!(servo.task_error(), servo.e1());
        }
    }
}

#[test]
fn desired_interaction_is_computed_once() {
    let mut stack = Stack::<8>::new();
    point_stack(&SQUARE, &start(), &mut stack);
    let first_l_star = stack.interaction_desired_full();
    let mut servo = Servo::<8>::new(gain(0.5), InteractionSource::Desired);
    servo.step(&stack).unwrap();
    // New desired features (a closer desired pose): ViSP keeps the L* of the first iteration.
    let near = pose([0.0, 0.0, 0.3], [0.0; 3]);
    stack.clear();
    for p in &SQUARE {
        stack.push(&image(&start(), p), &image(&near, p), Select::ALL).unwrap();
    }
    let e = stack.error_full();
    let v = servo.step(&stack).unwrap();
    assert!((v + 0.5 * pinv(&first_l_star) * e).amax() < 1e-12);
    assert_eq!(servo.diagnostics().method, Method::Product);
    servo.refresh_desired();
    let v = servo.step(&stack).unwrap();
    assert!((v + 0.5 * pinv(&stack.interaction_desired_full()) * e).amax() < 1e-12);
    // A stack of another size is a typed error, until refreshed.
    let mut small = Stack::<8>::new();
    point_stack(&SQUARE[..3], &start(), &mut small);
    assert!(matches!(servo.step(&small), Err(Error::SizeMismatch { expected: 8, got: 6, .. })));
    servo.refresh_desired();
    assert!(servo.step(&small).is_ok());
}

#[test]
fn transpose_damped_and_user_defined() {
    let mut stack = Stack::<8>::new();
    point_stack(&SQUARE, &start(), &mut stack);
    let (l, e) = (stack.interaction_full(), stack.error_full());
    // ViSP's TRANSPOSE: v = −λ Lᵀ e.
    let mut t = Servo::<8>::new(gain(0.2), InteractionSource::Current).with_inversion(Inversion::Transpose).unwrap();
    assert!((t.step(&stack).unwrap() + 0.2 * l.transpose() * e).amax() < 1e-15);
    assert_eq!(t.diagnostics().rank, 6);
    // Damped least squares.
    let mu = 0.05;
    let mut d = Servo::<8>::new(gain(0.5), InteractionSource::Current)
        .with_inversion(Inversion::DampedLeastSquares { damping: mu })
        .unwrap();
    let want = -0.5 * (l.transpose() * l + Mat6::identity() * mu * mu).try_inverse().unwrap() * l.transpose() * e;
    assert!((d.step(&stack).unwrap() - want).amax() < 1e-12);
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let r = Servo::<8>::new(gain(0.5), InteractionSource::Current)
            .with_inversion(Inversion::DampedLeastSquares { damping: bad });
        assert!(matches!(r, Err(Error::OutOfRange { .. })), "damping {bad}");
    }
    // User-defined L̂ (ViSP's USER_DEFINED): here the current matrix with depths scaled by 2.
    let mut lu = l;
    for i in 0..8 {
        for j in 0..3 {
            lu[(i, j)] *= 0.5;
        }
    }
    let mut u = Servo::<8>::new(gain(0.5), InteractionSource::UserDefined);
    assert!(matches!(u.step(&stack), Err(Error::NotSet { .. })));
    u.set_user_interaction(&lu, 8).unwrap();
    assert!((u.step(&stack).unwrap() + 0.5 * pinv(&lu) * e).amax() < 1e-12);
    let mut small = Stack::<8>::new();
    point_stack(&SQUARE[..3], &start(), &mut small);
    assert!(matches!(u.step(&small), Err(Error::SizeMismatch { .. })));
    let mut nan = lu;
    nan[(3, 3)] = f64::NAN;
    assert!(matches!(u.set_user_interaction(&nan, 8), Err(Error::NonFinite { .. })));
    // User-defined C = L̂⁺ reproduces the pseudo-inverse law; C = any full-rank 6×k: v = −λ (C L̂)⁻¹ C e.
    let mut c = Servo::<8>::new(gain(0.5), InteractionSource::Current).with_inversion(Inversion::UserDefined).unwrap();
    assert!(matches!(c.step(&stack), Err(Error::NotSet { .. })));
    c.set_combination(&pinv(&l), 8).unwrap();
    assert!((c.step(&stack).unwrap() + 0.5 * pinv(&l) * e).amax() < 1e-12);
    let cm = SMatrix::<f64, 6, 8>::from_fn(|i, j| if i == j % 6 { 1.0 } else { 0.1 * (i + j) as f64 });
    c.set_combination(&cm, 8).unwrap();
    let want = -0.5 * (cm * l).try_inverse().unwrap() * cm * e;
    assert!((c.step(&stack).unwrap() - want).amax() < 1e-12);
    assert!((c.task_error() - cm * e).amax() < 1e-15);
    assert!(matches!(c.step(&small), Err(Error::SizeMismatch { .. })));
    // The same with a constant (desired) L̂: the gain matrix is cached, the result the same.
    let mut cd = Servo::<8>::new(gain(0.5), InteractionSource::Desired).with_inversion(Inversion::UserDefined).unwrap();
    cd.set_combination(&cm, 8).unwrap();
    let ls = stack.interaction_desired_full();
    let want = -0.5 * (cm * ls).try_inverse().unwrap() * cm * e;
    assert!((cd.step(&stack).unwrap() - want).amax() < 1e-12);
    assert!((cd.step(&stack).unwrap() - want).amax() < 1e-12);
}

/// A combination matrix `C` only applies to `inversion = user` (`e = C (s − s*)`, `v = −λ (C L̂)⁺ e`): the
/// other laws form `C` from `L̂` themselves, so a `C` given to them was stored and silently ignored. It is
/// refused, and under `user` it changes the result as [6.64] says.
#[test]
fn a_combination_matrix_is_applied_or_refused() {
    let mut stack = Stack::<8>::new();
    point_stack(&SQUARE, &start(), &mut stack);
    let (l, e) = (stack.interaction_full(), stack.error_full());
    // A C that weights the first point ten times more than the others: not L̂⁺, and it changes v.
    let mut cm = l.transpose();
    for i in 0..6 {
        cm[(i, 0)] *= 10.0;
        cm[(i, 1)] *= 10.0;
    }
    let want = -0.5 * (cm * l).try_inverse().unwrap() * cm * e;
    let plain = -0.5 * pinv(&l) * e;
    assert!((want - plain).amax() > 1e-3, "the weighting matters");
    for inversion in [Inversion::PseudoInverse, Inversion::DampedLeastSquares { damping: 0.1 }, Inversion::Transpose] {
        let mut servo = Servo::<8>::new(gain(0.5), InteractionSource::Current).with_inversion(inversion).unwrap();
        let before = servo.step(&stack).unwrap();
        let refused = servo.set_combination(&cm, 8);
        assert!(
            matches!(refused, Err(Error::NotSet { input: "inversion \"user\"", .. })),
            "{inversion:?}: {refused:?}"
        );
        assert_eq!(servo.state().combination, None, "nothing stored");
        assert_eq!(servo.step(&stack).unwrap(), before);
    }
    let mut user =
        Servo::<8>::new(gain(0.5), InteractionSource::Current).with_inversion(Inversion::UserDefined).unwrap();
    user.set_combination(&cm, 8).unwrap();
    assert!((user.step(&stack).unwrap() - want).amax() < 1e-12);
    assert!((user.task_error() - cm * e).amax() < 1e-15, "e = C (s − s*)");
    // Kept across a change of inversion and back, and through (config, state).
    user.set_inversion(Inversion::PseudoInverse).unwrap();
    assert!((user.step(&stack).unwrap() - plain).amax() < 1e-12);
    let restored = Servo::<8>::from_parts(&user.config(), &user.state()).unwrap();
    user.set_inversion(Inversion::UserDefined).unwrap();
    assert!((user.step(&stack).unwrap() - want).amax() < 1e-12);
    assert_eq!(restored.state().combination, user.state().combination);
}

#[test]
fn a_gain_knows_whether_it_is_constant_and_what_it_reads() {
    // Survivors of the mutation check (scripts/mutants.sh): is_constant and input were not asserted.
    assert!(Gain::constant(0.5).unwrap().is_constant());
    assert!(!Gain::adaptive(4.0, 0.4, 30.0).unwrap().is_constant());
    assert!(Gain::adaptive(0.4, 0.4, 30.0).unwrap().is_constant(), "λ(0) = λ(∞): constant");
    assert_eq!(Gain::constant(0.5).unwrap().input(), GainInput::VelocityInfNorm);
    let g = Gain::adaptive(4.0, 0.4, 30.0).unwrap().with_input(GainInput::ErrorNorm);
    assert_eq!(g.input(), GainInput::ErrorNorm);
    assert_ne!(GainInput::ErrorNorm, GainInput::VelocityInfNorm);
}

#[test]
fn gains_constant_and_adaptive() {
    for bad in [0.0, -0.5, f64::NAN, f64::INFINITY] {
        assert!(matches!(Gain::constant(bad), Err(Error::OutOfRange { .. })), "λ = {bad}");
    }
    assert!(Gain::adaptive(0.1, 1.0, 1.0).is_err(), "λ(0) < λ(∞)");
    assert!(Gain::adaptive(1.0, 0.0, 1.0).is_err());
    assert!(Gain::adaptive(1.0, 0.1, -1.0).is_err());
    let g = Gain::adaptive(4.0, 0.4, 30.0).unwrap();
    for x in [0.0, 0.01, 0.1, 1.0, 10.0] {
        let want = (4.0 - 0.4) * (-30.0 * x / (4.0 - 0.4f64)).exp() + 0.4;
        assert!((g.value(x).unwrap() - want).abs() < 1e-15);
    }
    let visp = Gain::visp_default();
    assert!((visp.at_zero() - 1.666).abs() < 1e-15 && (visp.at_infinity() - 0.1666).abs() < 1e-15);
    assert!(Gain::adaptive(0.7, 0.7, 5.0).unwrap().is_constant());
    // ViSP evaluates λ at ‖L̂⁺e‖∞ (the default); the alternative is ‖s − s*‖.
    let mut stack = Stack::<8>::new();
    point_stack(&SQUARE, &start(), &mut stack);
    let mut servo = Servo::<8>::new(g, InteractionSource::Current);
    let v = servo.step(&stack).unwrap();
    let x = servo.e1().amax();
    assert_eq!(servo.diagnostics().gain, g.value(x).unwrap());
    assert!((v + g.value(x).unwrap() * servo.e1()).amax() < 1e-15);
    let mut servo = Servo::<8>::new(g.with_input(GainInput::ErrorNorm), InteractionSource::Current);
    servo.step(&stack).unwrap();
    assert_eq!(servo.diagnostics().gain, g.value(stack.error().norm()).unwrap());
}

/// A gain is a function of a norm: a negative or NaN input is an error, not a value (it was `λ > λ(0)` for
/// `x < 0` and `λ(∞)` for NaN), and `evaluate` does not let `‖e1‖∞` skip a NaN entry of `e1`.
#[test]
fn gains_refuse_negative_and_nan_inputs() {
    let g = Gain::adaptive(4.0, 0.4, 30.0).unwrap();
    assert_eq!(g.value(f64::INFINITY).unwrap(), 0.4, "λ(+∞) = λ∞");
    assert!(matches!(g.value(-1e-3), Err(Error::OutOfRange { input: "gain input x", .. })));
    assert!(matches!(g.value(f64::NAN), Err(Error::NonFinite { input: "gain input x", .. })));
    assert!(matches!(g.value(f64::NEG_INFINITY), Err(Error::OutOfRange { .. })));
    let constant = Gain::constant(0.5).unwrap();
    assert!(constant.value(-1.0).is_err() && constant.value(f64::NAN).is_err(), "constant gains too");
    let e1 = SVector::<f64, 3>::new(f64::NAN, 0.2, -0.1);
    assert!(matches!(g.evaluate(&e1, 0.0), Err(Error::NonFinite { .. })), "‖e1‖∞ would skip the NaN");
    let ok = SVector::<f64, 3>::new(0.3, 0.2, -0.1);
    assert_eq!(g.evaluate(&ok, f64::NAN).unwrap(), g.value(0.3).unwrap(), "the unread input is not checked");
    let by_error = g.with_input(GainInput::ErrorNorm);
    assert!(matches!(by_error.evaluate(&ok, -1.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(by_error.evaluate(&ok, f64::NAN), Err(Error::NonFinite { .. })));
    assert!(matches!(by_error.evaluate(&e1, f64::INFINITY), Err(Error::NonFinite { .. })));
    assert_eq!(by_error.evaluate(&e1, 0.1).unwrap(), g.value(0.1).unwrap(), "e1 is not read");
}

#[test]
fn continuous_sequencing_starts_at_zero_velocity() {
    let mut stack = Stack::<8>::new();
    point_stack(&SQUARE, &start(), &mut stack);
    let mut servo = Servo::<8>::new(gain(0.5), InteractionSource::Current).with_mu(4.0).unwrap();
    let v0 = servo.step_sequenced(&stack, 0.0).unwrap();
    assert!(v0.amax() < 1e-15, "v(0) = {v0}");
    let e1_0 = *servo.e1();
    // Later, with another error: v = −λ e1 + λ e1(0) exp(−μ t).
    let c = exp_se3(&Vec6::new(0.01, 0.0, 0.02, 0.0, 0.05, 0.0), 1.0).inverse() * start();
    point_stack(&SQUARE, &c, &mut stack);
    let t = 0.3;
    let v = servo.step_sequenced(&stack, t).unwrap();
    let want = -0.5 * servo.e1() + 0.5 * e1_0 * (-4.0 * t).exp();
    assert!((v - want).amax() < 1e-15);
    // Long after, the plain law.
    let v = servo.step_sequenced(&stack, 100.0).unwrap();
    assert!((v + 0.5 * servo.e1()).amax() < 1e-15);
    // t = 0 restarts the sequence.
    assert!(servo.step_sequenced(&stack, 0.0).unwrap().amax() < 1e-15);
    // With an initial task derivative (ViSP's computeControlLaw(t, ė(0))).
    let ed = Vec6::new(0.1, 0.0, 0.0, 0.0, 0.0, -0.2);
    let v = servo.step_sequenced_with_rate(&stack, 0.0, &ed).unwrap();
    assert!((v - ed).amax() < 1e-15);
    assert!(matches!(servo.step_sequenced(&stack, f64::NAN), Err(Error::NonFinite { .. })));
    assert!(Servo::<8>::new(gain(0.5), InteractionSource::Current).with_mu(-1.0).is_err());
}

#[test]
fn feed_forward_term() {
    let mut stack = Stack::<8>::new();
    point_stack(&SQUARE, &start(), &mut stack);
    let de = Vec6::new(0.01, -0.02, 0.0, 0.003, 0.0, 0.01);
    let mut servo = Servo::<8>::new(gain(0.5), InteractionSource::Current);
    let v = servo.step_with_feedforward(&stack, &de).unwrap();
    assert!((v - (-0.5 * servo.e1() - de)).amax() < 1e-15);
    // With a user C: v = (C L̂)⁻¹ (−λ e − ∂e/∂t) [6.64].
    let l = stack.interaction_full();
    let cm = SMatrix::<f64, 6, 8>::from_fn(|i, j| if i == j % 6 { 1.0 } else { 0.05 * (i + 2 * j) as f64 });
    let mut c = Servo::<8>::new(gain(0.5), InteractionSource::Current).with_inversion(Inversion::UserDefined).unwrap();
    c.set_combination(&cm, 8).unwrap();
    let v = c.step_with_feedforward(&stack, &de).unwrap();
    let want = (cm * l).try_inverse().unwrap() * (-0.5 * cm * stack.error_full() - de);
    assert!((v - want).amax() < 1e-12);
    let bad = Vec6::new(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0);
    assert!(matches!(servo.step_with_feedforward(&stack, &bad), Err(Error::NonFinite { .. })));
}

/// `−λ L⁺ e` with an independent pseudo-inverse (nalgebra's dynamic SVD, ViSP's `σ ≤ 1e-6 σ_max` dropped) or,
/// with `damping = μ`, `−λ (LᵀL + μ²I)⁻¹ Lᵀ e`.
fn reference_velocity<const K: usize>(stack: &Stack<K>, lambda: f64, damping: Option<f64>) -> Vec6 {
    let n = stack.len();
    let l = nalgebra::DMatrix::from_fn(n, 6, |i, j| stack.interaction_full()[(i, j)]);
    let e = nalgebra::DVector::from_fn(n, |i, _| stack.error_full()[i]);
    let x = match damping {
        None => {
            let svd = l.clone().svd(true, true);
            let tol = 1e-6 * svd.singular_values.max();
            svd.pseudo_inverse(tol).unwrap() * e
        }
        Some(mu) => {
            let lt = l.transpose();
            (&lt * &l + nalgebra::DMatrix::identity(6, 6) * (mu * mu)).try_inverse().unwrap() * lt * e
        }
    };
    Vec6::from_fn(|i, _| -lambda * x[i])
}

#[test]
fn rank_drops_give_the_truncated_pseudo_inverse_velocity() {
    // Three aligned points: L (6×6) loses rank.
    let obj = [[-0.1, 0.0, 0.0], [0.0, 0.0, 0.0], [0.1, 0.0, 0.0]];
    let mut stack = Stack::<6>::new();
    point_stack(&obj, &start(), &mut stack);
    for solver in [Solver::new(), Solver::new().svd_only()] {
        let mut servo = Servo::<6>::new(gain(0.5), InteractionSource::Current)
            .with_solver(solver)
            .unwrap()
            .with_diagnostics(DiagnosticsLevel::Full);
        let v = servo.step(&stack).unwrap();
        let d = *servo.diagnostics();
        let want = reference_velocity(&stack, 0.5, None);
        assert!((v - want).amax() < 1e-12 && v.norm() > 1e-3, "v = {v}, want {want}");
        assert!(d.rank < 6 && d.rank_deficient(), "rank {}", d.rank);
        assert_eq!(d.method, Method::Svd);
        assert!(d.condition > 1e6);
        assert_eq!(d.c_condition, f64::INFINITY);
    }
    // The affine features of a plane parallel to the image: rank 4.
    let cur = Affine::new(&[1.05, 0.02, 0.01, -0.02, 1.05, -0.01], &Vec3::new(0.0, 0.0, 2.0)).unwrap();
    let des = Affine::identity(&Vec3::new(0.0, 0.0, 2.0)).unwrap();
    let mut stack = Stack::<6>::new();
    stack.push(&cur, &des, Select::ALL).unwrap();
    let mut servo = Servo::<6>::new(gain(0.5), InteractionSource::Current);
    let v = servo.step(&stack).unwrap();
    let want = reference_velocity(&stack, 0.5, None);
    assert!((v - want).amax() < 1e-12 && v.norm() > 1e-3, "v = {v}, want {want}");
    assert_eq!(servo.diagnostics().rank, 4);
    // Damped: also bounded, rank still reported.
    let mut servo = Servo::<6>::new(gain(0.5), InteractionSource::Current)
        .with_inversion(Inversion::DampedLeastSquares { damping: 0.1 })
        .unwrap();
    let v = servo.step(&stack).unwrap();
    let want = reference_velocity(&stack, 0.5, Some(0.1));
    assert!((v - want).amax() < 1e-12, "v = {v}, want {want}");
    assert_eq!(servo.diagnostics().rank, 4);
    // k < 6: two points in a Stack<4>, rank 4.
    let mut stack = Stack::<4>::new();
    point_stack(&SQUARE[..2], &start(), &mut stack);
    let mut servo = Servo::<4>::new(gain(0.5), InteractionSource::Current);
    let v = servo.step(&stack).unwrap();
    assert!(v.iter().all(|x| x.is_finite()));
    let d = servo.diagnostics();
    assert_eq!((d.rows, d.rank, d.rank_deficient()), (4, 4, false));
    // ė = L v = −λ e exactly when L has full row rank.
    assert!((stack.interaction_full() * v + 0.5 * stack.error_full()).amax() < 1e-12);
}

#[test]
fn typed_errors_for_bad_input() {
    let mut servo = Servo::<8>::new(gain(0.5), InteractionSource::Current);
    assert!(matches!(servo.step(&Stack::<8>::new()), Err(Error::EmptyStack)));
    // A non-finite error cannot enter a stack.
    let mut stack = Stack::<8>::new();
    let f = Generic::<1>::new("datum", SVector::from([0.3]), SMatrix::<f64, 1, 6>::from_element(0.5)).unwrap();
    let bad = Generic::<1>::new("datum", SVector::from([f64::NAN]), SMatrix::<f64, 1, 6>::zeros());
    assert!(matches!(bad, Err(Error::NonFinite { .. })));
    stack.push(&f, &f, Select::ALL).unwrap();
    assert!(servo.step(&stack).is_ok());
    let mut c = Servo::<8>::new(gain(0.5), InteractionSource::Current).with_inversion(Inversion::UserDefined).unwrap();
    assert!(matches!(c.set_combination(&SMatrix::zeros(), 9), Err(Error::CapacityExceeded { .. })));
    assert!(matches!(c.set_combination(&SMatrix::zeros(), 0), Err(Error::EmptyStack)));
    let mut nan = SMatrix::<f64, 6, 8>::zeros();
    nan[(0, 0)] = f64::INFINITY;
    assert!(matches!(c.set_combination(&nan, 8), Err(Error::NonFinite { .. })));
    assert!(servo.clone().with_kernel_threshold(2.0).is_err());
}

#[test]
fn diagnostics_condition_and_singular_values() {
    let mut stack = Stack::<8>::new();
    point_stack(&SQUARE, &start(), &mut stack);
    let mut basic = Servo::<8>::new(gain(0.5), InteractionSource::Current);
    let mut full = Servo::<8>::new(gain(0.5), InteractionSource::Current).with_diagnostics(DiagnosticsLevel::Full);
    basic.step(&stack).unwrap();
    full.step(&stack).unwrap();
    let (b, f) = (basic.diagnostics(), full.diagnostics());
    assert_eq!((b.method, f.method), (Method::NormalEquations, Method::NormalEquations));
    assert!(b.condition_is_bound && !f.condition_is_bound);
    assert!(b.singular_values.is_none());
    let sv = f.singular_values.unwrap();
    assert!((f.condition - sv[0] / sv[5]).abs() < 1e-12 * f.condition);
    assert!(b.condition >= f.condition && b.condition <= 6.0 * f.condition);
    assert_eq!((f.rank, f.c_rank, f.rows, f.iteration), (6, 6, 8, 1));
    assert!((f.error_norm - stack.error().norm()).abs() < 1e-15);
    assert!((f.task_error_norm - full.e1().norm()).abs() < 1e-15);
    assert!(!f.near_kernel && f.range_fraction > 0.1);
}

#[test]
fn positivity_of_the_closed_loop() {
    let mut stack = Stack::<8>::new();
    point_stack(&SQUARE, &start(), &mut stack);
    let l = stack.interaction_full();
    // Perfect model: L̂⁺ L = I, all eigenvalues 1 [6.81].
    let servo = Servo::<8>::new(gain(0.5), InteractionSource::Current);
    let p = servo.positivity(&stack, &l).unwrap();
    for (re, im) in p.eigenvalues {
        assert!((re - 1.0).abs() < 1e-10 && im.abs() < 1e-10);
    }
    assert!(p.is_positive(0.5));
    // Desired interaction far from the start: still positive here, but not 1.
    let servo = Servo::<8>::new(gain(0.5), InteractionSource::Desired);
    let p = servo.positivity(&stack, &l).unwrap();
    assert!(p.is_positive(0.0) && p.eigenvalues.iter().any(|(re, _)| (re - 1.0).abs() > 0.05));
    // A model with the rotation columns negated: not positive.
    let mut wrong = l;
    for i in 0..8 {
        for j in 3..6 {
            wrong[(i, j)] = -wrong[(i, j)];
        }
    }
    let mut servo = Servo::<8>::new(gain(0.5), InteractionSource::UserDefined);
    servo.set_user_interaction(&wrong, 8).unwrap();
    assert!(!servo.positivity(&stack, &l).unwrap().is_positive(0.0));
    // k = 6 [6.66]: eigenvalues of L_s L̂⁻¹ (similar to L̂⁻¹ L_s) with depths off by 30 %.
    let obj = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.05, 0.1, 0.02]];
    let mut s6 = Stack::<6>::new();
    point_stack(&obj, &start(), &mut s6);
    let mut l_hat = s6.interaction_full();
    for i in 0..6 {
        for j in 0..3 {
            l_hat[(i, j)] /= 1.3;
        }
    }
    let mut servo = Servo::<6>::new(gain(0.5), InteractionSource::UserDefined);
    servo.set_user_interaction(&l_hat, 6).unwrap();
    let p = servo.positivity(&s6, &s6.interaction_full()).unwrap();
    let m = s6.interaction_full() * l_hat.try_inverse().unwrap();
    let mut want: Vec<f64> = m.complex_eigenvalues().iter().map(|z| z.re).collect();
    let mut got: Vec<f64> = p.eigenvalues.iter().map(|z| z.0).collect();
    want.sort_by(f64::total_cmp);
    got.sort_by(f64::total_cmp);
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() < 1e-9, "{got:?} vs {want:?}");
    }
}

#[test]
fn error_in_the_kernel_of_c_is_flagged() {
    // A model L̂ = (I − e eᵀ/‖e‖²) L whose range is orthogonal to e: C e = L̂⁺ e = 0, a local minimum.
    let mut stack = Stack::<8>::new();
    point_stack(&SQUARE, &start(), &mut stack);
    let (l, e) = (stack.interaction_full(), stack.error_full());
    let proj = SMatrix::<f64, 8, 8>::identity() - e * e.transpose() / e.norm_squared();
    let l_hat = proj * l;
    let mut servo = Servo::<8>::new(gain(0.5), InteractionSource::UserDefined);
    servo.set_user_interaction(&l_hat, 8).unwrap();
    let v = servo.step(&stack).unwrap();
    let d = servo.diagnostics();
    assert!(d.near_kernel && d.range_fraction < 1e-10, "range fraction {}", d.range_fraction);
    assert!(v.amax() < 1e-12, "no motion although s ≠ s*: {v}");
    // The ordinary law on the same stack: not flagged.
    let mut servo = Servo::<8>::new(gain(0.5), InteractionSource::Current);
    servo.step(&stack).unwrap();
    assert!(!servo.diagnostics().near_kernel);
    // Transpose: Ker C = Ker L̂ᵀ as well.
    let mut t =
        Servo::<8>::new(gain(0.5), InteractionSource::UserDefined).with_inversion(Inversion::Transpose).unwrap();
    t.set_user_interaction(&l_hat, 8).unwrap();
    t.step(&stack).unwrap();
    assert!(t.diagnostics().near_kernel);
}

#[test]
fn position_based_closed_forms_equal_the_generic_servo() {
    let cd = cd_from_o();
    for (i, c) in [start(), pose([-0.1, -0.1, 1.0], [40.0, 10.0, 60.0]), pose([0.2, 0.1, 0.4], [-70.0, 30.0, 100.0])]
        .iter()
        .enumerate()
    {
        for kind in [PbvsKind::CTo, PbvsKind::CdTc] {
            for rot in [RotationKind::CdRc, RotationKind::CRcd] {
                let mut closed = PositionBased::new(gain(0.5), kind).with_rotation(rot);
                let mut stack = Stack::<6>::new();
                pbvs_stack(kind, c, &cd, rot, &mut stack).unwrap();
                let mut servo = Servo::<6>::new(gain(0.5), InteractionSource::Current);
                let (a, b) = (closed.step(c, &cd).unwrap(), servo.step(&stack).unwrap());
                assert!((a - b).amax() < 1e-12, "pose {i} {kind:?} {rot:?}: {a} vs {b}");
                // ω = −λ θu for c*Rc (+λ θu for cRc*).
                let tu = theta_u_feature(c, &cd, rot).s();
                let sign = if rot == RotationKind::CdRc { -1.0 } else { 1.0 };
                assert!((a.fixed_rows::<3>(3) - sign * 0.5 * tu).amax() < 1e-12);
            }
        }
        // 2½-D [6.74] and the second 2½-D law [6.75]–[6.76].
        let (cur, des) = (Point::from_camera_point(&c.translation.vector).unwrap(), Point::new(0.0, 0.0, 0.5).unwrap());
        let tu = theta_u_feature(c, &cd, RotationKind::CdRc);
        let mut stack = Stack::<6>::new();
        TwoHalfD::stack(&cur, &des, &tu, &mut stack).unwrap();
        let mut servo = Servo::<6>::new(gain(0.5), InteractionSource::Current);
        let a = TwoHalfD::new(gain(0.5)).step(&cur, &des, &tu).unwrap();
        assert!((a - servo.step(&stack).unwrap()).amax() < 1e-12, "2½-D, pose {i}");
        let cd_from_c = cd * c.inverse();
        TwoHalfDSecond::stack(&cd_from_c, &cur, &des, &tu, &mut stack).unwrap();
        let a = TwoHalfDSecond::new(gain(0.5)).step(&cd_from_c, &cur, &des, &tu).unwrap();
        let b = servo.step(&stack).unwrap();
        assert!((a - b).amax() < 1e-12, "second 2½-D, pose {i}: {a} vs {b}");
        // Its translation is that of [6.71]: v = −λ cRc* c*t_c.
        let vt = -0.5 * cd_from_c.rotation.matrix().transpose() * cd_from_c.translation.vector;
        assert!((a.fixed_rows::<3>(0) - vt).amax() < 1e-12);
    }
}

#[test]
fn position_based_laws_converge_and_cdtc_moves_on_a_line() {
    let cd = cd_from_o();
    let dt = 0.01;
    for kind in [PbvsKind::CTo, PbvsKind::CdTc] {
        let mut law = PositionBased::new(gain(1.0), kind);
        let mut c = pose([-0.1, -0.1, 1.0], [40.0, 10.0, 60.0]);
        let t0 = (cd * c.inverse()).translation.vector;
        let mut max_off_line = 0.0f64;
        for _ in 0..1500 {
            let v = law.step(&c, &cd).unwrap();
            c = exp_se3(&v, dt).inverse() * c;
            let t = (cd * c.inverse()).translation.vector;
            max_off_line = max_off_line.max(t.cross(&t0).norm() / t0.norm());
        }
        assert!(law.error().norm() < 1e-5, "{kind:?}: {}", law.error().norm());
        if kind == PbvsKind::CdTc {
            // c*t_c follows ṫ = −λ t: a straight line to the goal (up to the O(dt) of the discretisation).
            assert!(max_off_line < 5e-3, "off the line by {max_off_line}");
        }
    }
}

#[test]
fn the_scene_camera_law_is_the_c_t_o_law_seen_from_the_object_origin() {
    use vs_core::math::{Pose, Vec3};
    use vs_core::pbvs::{PbvsKind, PositionBased, camera_twist_from_scene, scene_camera_law, theta_u_feature};
    use vs_core::se3::exp_se3;
    use vs_core::theta_u::RotationKind;
    let cd_from_o = Pose::translation(0.0, 0.0, 0.5);
    let c_from_o = Pose::new(nalgebra::Vector3::new(-0.1, -0.1, 1.0), nalgebra::Vector3::new(0.7, 0.17, 1.05));
    let tu = theta_u_feature(&c_from_o, &cd_from_o, RotationKind::CdRc);
    let (t, t_star) = (c_from_o.translation.vector, cd_from_o.translation.vector);
    let scene = scene_camera_law(0.5, &t, &t_star, &tu);
    let v = camera_twist_from_scene(&t, &scene);
    let mut pbvs = PositionBased::new(vs_core::gain::Gain::constant(0.5).unwrap(), PbvsKind::CTo);
    let want = pbvs.step(&c_from_o, &cd_from_o).unwrap();
    assert!((v - want).amax() < 1e-15, "{v} vs {want}");
    // [6.56]: with the scene twist, d(c t_o)/dt = −v_o (finite difference of the camera motion).
    let h = 1e-6;
    let moved = |s: f64| (exp_se3(&(v * s), h).inverse() * c_from_o).translation.vector;
    let rate: Vec3 = (moved(1.0) - moved(-1.0)) / (2.0 * h);
    let v_o = Vec3::new(scene[0], scene[1], scene[2]);
    assert!((rate + v_o).amax() < 1e-8, "{rate} vs {}", -v_o);
}
