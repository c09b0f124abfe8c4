//! The photometric law `v = −λ (H + μ diag H)⁻¹ Lᵀ W e` against a dense solve, its `H` sources, `μ`
//! switch, SVD fallback, state round trip and bad input.

use nalgebra::{DMatrix, DVector};
use vs_core::Error;
use vs_core::math::Vec6;
use vs_core::photometric::{HessianSource, MuSwitch, PhotometricConfig, PhotometricServo};
use vs_core::solve::Method;

fn rows(n: usize, seed: usize) -> (Vec<[f64; 6]>, Vec<f64>) {
    let l = (0..n)
        .map(|i| core::array::from_fn(|j| (((i * 37 + j * 11 + seed * 5) % 101) as f64 - 50.0) * (1.0 + j as f64)))
        .collect();
    let e = (0..n).map(|i| ((i * 13 + seed) % 29) as f64 - 14.0).collect();
    (l, e)
}

/// `−λ (H + μ diag H)⁻¹ Lᵀ W e` by nalgebra's LU on dense matrices.
fn dense(l: &[[f64; 6]], e: &[f64], w: Option<&[f64]>, gain: f64, mu: f64) -> Vec6 {
    let n = l.len();
    let lm = DMatrix::from_fn(n, 6, |i, j| l[i][j]);
    let wv = DVector::from_fn(n, |i, _| w.map_or(1.0, |w| w[i]));
    let wl = DMatrix::from_fn(n, 6, |i, j| wv[i] * l[i][j]);
    let h = lm.transpose() * &wl;
    let a = &h + DMatrix::from_diagonal(&h.diagonal()) * mu;
    let g = wl.transpose() * DVector::from_column_slice(e);
    let x = a.lu().solve(&g).expect("invertible");
    Vec6::from_iterator(x.iter().map(|v| -gain * v))
}

fn close(a: &Vec6, b: &Vec6) -> f64 {
    (a - b).amax() / b.amax().max(1e-300)
}

#[test]
fn matches_a_dense_solve() {
    let (l, e) = rows(500, 1);
    let w: Vec<f64> = (0..500).map(|i| if i % 9 == 0 { 0.0 } else { 0.5 + (i % 4) as f64 * 0.25 }).collect();
    for mu in [0.0, 0.01, 1.0] {
        for weights in [None, Some(w.as_slice())] {
            let mut servo = PhotometricServo::new(30.0, mu, HessianSource::Current).expect("servo");
            let v = servo.step(&l, &e, weights).expect("step");
            let want = dense(&l, &e, weights, 30.0, mu);
            assert!(close(&v, &want) < 1e-10, "μ = {mu}, weights {}: {v} vs {want}", weights.is_some());
            let d = servo.diagnostics();
            assert_eq!((d.iteration, d.rows, d.rank, d.method, d.mu), (1, 500, 6, Method::NormalEquations, mu));
            let cost: f64 = e.iter().enumerate().map(|(i, x)| weights.map_or(1.0, |w| w[i]) * x * x).sum();
            assert!((d.cost - cost).abs() <= 1e-12 * cost);
            assert!(d.condition >= 1.0 && d.condition.is_finite());
            assert_eq!(d.velocity, v);
        }
    }
}

#[test]
fn the_desired_source_keeps_h_of_the_first_step() {
    let (ld, e0) = rows(300, 2);
    let (_, e1) = rows(300, 3);
    let mut servo = PhotometricServo::new(2.0, 0.01, HessianSource::Desired).expect("servo");
    let v0 = servo.step(&ld, &e0, None).expect("step 0");
    assert!(close(&v0, &dense(&ld, &e0, None, 2.0, 0.01)) < 1e-10);
    let h = servo.state().hessian.expect("kept H");
    assert!((0..6).all(|i| (0..6).all(|j| h[i][j] == h[j][i])));
    // The second step: H from the first, Lᵀe from the second.
    let v1 = servo.step(&ld, &e1, None).expect("step 1");
    assert!(close(&v1, &dense(&ld, &e1, None, 2.0, 0.01)) < 1e-10);
    // Rows passed later do not change H (only Lᵀ e): a scaled L gives a scaled velocity.
    let scaled: Vec<[f64; 6]> = ld.iter().map(|r| r.map(|x| 2.0 * x)).collect();
    let v2 = servo.step(&scaled, &e1, None).expect("step 2");
    assert!(close(&v2, &(v1 * 2.0)) < 1e-12);
    servo.reset();
    assert_eq!(servo.state().hessian, None);
    assert_eq!(servo.diagnostics().iteration, 0);
}

#[test]
fn mu_switches_after_the_given_steps() {
    let (l, e) = rows(100, 4);
    let config = PhotometricConfig {
        gain: 1.0,
        mu: 0.5,
        source: HessianSource::Current,
        switch: Some(MuSwitch { after: 2, mu: 1e-4 }),
    };
    let mut servo = PhotometricServo::from_config(&config).expect("servo");
    let mus: Vec<f64> =
        (0..4).map(|_| servo.step(&l, &e, None).map(|_| servo.diagnostics().mu).expect("step")).collect();
    assert_eq!(mus, [0.5, 0.5, 1e-4, 1e-4]);
    assert!(close(&servo.diagnostics().velocity, &dense(&l, &e, None, 1.0, 1e-4)) < 1e-10);
    // ViSP's example: 89 steps at μ = 0.01, then 0.0001 (its `iter > iterGN` from the 90th iteration).
    let visp = PhotometricServo::from_config(&PhotometricConfig::default()).expect("servo");
    assert_eq!((visp.mu_at(89), visp.mu_at(90)), (0.01, 1e-4));
    assert_eq!((visp.config().gain, visp.config().source), (30.0, HessianSource::Desired));
}

#[test]
fn a_singular_h_falls_back_to_the_svd() {
    // Rows that only move along x and ωz: H has rank 2.
    let l: Vec<[f64; 6]> = (0..50).map(|i| [1.0 + i as f64, 0.0, 0.0, 0.0, 0.0, (i % 7) as f64]).collect();
    let e: Vec<f64> = (0..50).map(|i| (i % 5) as f64).collect();
    let mut servo = PhotometricServo::new(1.0, 0.0, HessianSource::Current).expect("servo");
    let v = servo.step(&l, &e, None).expect("step");
    let d = *servo.diagnostics();
    assert_eq!((d.method, d.rank), (Method::Svd, 2));
    assert!(d.condition.is_infinite());
    assert!(v[1] == 0.0 && v[2] == 0.0 && v[3] == 0.0 && v[4] == 0.0);
    // On the observed axes, the 2 × 2 normal equations.
    let l2 = DMatrix::from_fn(50, 2, |i, j| l[i][if j == 0 { 0 } else { 5 }]);
    let x = (l2.transpose() * &l2).lu().solve(&(l2.transpose() * DVector::from_column_slice(&e))).expect("2×2");
    assert!((v[0] + x[0]).abs() < 1e-9 * x[0].abs() && (v[5] + x[1]).abs() < 1e-9 * x[1].abs());
    // A uniform image: L = 0, no motion.
    let v = servo.step(&[[0.0; 6]; 10], &[1.0; 10], None).expect("step");
    assert_eq!((v, servo.diagnostics().rank), (Vec6::zeros(), 0));
}

#[test]
fn parts_continue_bit_for_bit() {
    let (l, e) = rows(200, 5);
    let config = PhotometricConfig { switch: Some(MuSwitch { after: 3, mu: 1e-3 }), ..PhotometricConfig::default() };
    let mut a = PhotometricServo::from_config(&config).expect("servo");
    for _ in 0..2 {
        a.step(&l, &e, None).expect("step");
    }
    let json = serde_json::to_string(&(a.config(), a.state())).expect("serialize");
    let (c, s): (PhotometricConfig, vs_core::photometric::PhotometricState) =
        serde_json::from_str(&json).expect("parse");
    let mut b = PhotometricServo::from_parts(&c, &s).expect("from_parts");
    for k in 0..4 {
        let (_, ek) = rows(200, 6 + k);
        assert_eq!(a.step(&l, &ek, None), b.step(&l, &ek, None));
        assert_eq!(a.state(), b.state());
    }
    // Bad parts name the field.
    let mut bad = a.state();
    bad.hessian.as_mut().expect("H")[0][1] += 1.0;
    assert!(matches!(
        PhotometricServo::from_parts(&a.config(), &bad),
        Err(Error::OutOfRange { input: "PhotometricState.hessian", .. })
    ));
    let current = PhotometricConfig { source: HessianSource::Current, ..a.config() };
    assert!(matches!(PhotometricServo::from_parts(&current, &a.state()), Err(Error::NotSet { .. })));
}

#[test]
fn bad_input_is_a_typed_error_and_changes_nothing() {
    for (gain, mu) in [(0.0, 0.1), (-1.0, 0.1), (f64::NAN, 0.1), (1.0, -0.1), (1.0, f64::INFINITY)] {
        assert!(matches!(PhotometricServo::new(gain, mu, HessianSource::Current), Err(Error::OutOfRange { .. })));
    }
    let bad_switch =
        PhotometricConfig { switch: Some(MuSwitch { after: 1, mu: -1.0 }), ..PhotometricConfig::default() };
    assert!(matches!(
        PhotometricServo::from_config(&bad_switch),
        Err(Error::OutOfRange { input: "photometric later μ (switch)", .. })
    ));
    let (l, e) = rows(20, 7);
    let mut servo = PhotometricServo::new(1.0, 0.01, HessianSource::Desired).expect("servo");
    let before = servo.state();
    let check = |r: vs_core::Result<Vec6>, want: &str| match r {
        Err(Error::SizeMismatch { input, .. } | Error::NonFinite { input, .. } | Error::OutOfRange { input, .. }) => {
            assert!(input.starts_with(want), "{input} vs {want}")
        }
        other => panic!("{want}: {other:?}"),
    };
    check(servo.step(&[], &[], None), "photometric L rows");
    check(servo.step(&l, &e[1..], None), "photometric e");
    check(servo.step(&l, &e, Some(&[1.0; 19])), "photometric weights");
    let mut w = vec![1.0; 20];
    w[3] = -0.5;
    check(servo.step(&l, &e, Some(&w)), "photometric weights");
    w[3] = f64::NAN;
    check(servo.step(&l, &e, Some(&w)), "photometric weights");
    let mut e_bad = e.clone();
    e_bad[5] = f64::INFINITY;
    check(servo.step(&l, &e_bad, None), "photometric e");
    let mut l_bad = l.clone();
    l_bad[2][4] = f64::NAN;
    check(servo.step(&l_bad, &e, None), "photometric L");
    assert_eq!(servo.state(), before, "a failed step changes nothing");
}
