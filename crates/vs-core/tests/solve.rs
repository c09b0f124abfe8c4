//! The least-squares solves: the Jacobi SVD against nalgebra's (dynamic) SVD, the Moore–Penrose
//! conditions, the rank tolerance, damped least squares, and the normal-equation fast path: it agrees with
//! the SVD to 1e-12 on well-conditioned matrices and hands over to the SVD when the rank drops or the
//! condition number is too large.

use nalgebra::{DMatrix, DVector, SVector};
use proptest::prelude::*;
use vs_core::features::point::Point;
use vs_core::math::Interaction;
use vs_core::solve::{Method, NormalFactor, Solver, VISP_RANK_TOLERANCE, svd};

fn dyn_of<const K: usize>(a: &Interaction<K>) -> DMatrix<f64> {
    DMatrix::from_column_slice(K, 6, a.as_slice())
}

/// A deterministic pseudo-random matrix with entries in [−1, 1].
fn random<const K: usize>(seed: u64) -> Interaction<K> {
    let mut x = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    Interaction::<K>::from_fn(|_, _| {
        x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((x >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    })
}

/// `U diag(σ) Vᵀ` with given singular values and random orthogonal factors (from QR of random matrices).
fn with_singular_values<const K: usize>(sigma: [f64; 6], seed: u64) -> Interaction<K> {
    let n = K.min(6);
    let u = dyn_of(&random::<K>(seed)).qr().q(); // K × min(K, 6)
    let v = DMatrix::from_column_slice(6, 6, random::<6>(seed + 1).as_slice()).qr().q();
    let mut s = DMatrix::zeros(n, n);
    for i in 0..n {
        s[(i, i)] = sigma[i];
    }
    let m = u.columns(0, n) * s * v.columns(0, n).transpose();
    Interaction::<K>::from_column_slice(m.as_slice())
}

/// The 4-point IBVS matrix at random depths and image positions.
fn points_l(seed: u64) -> Interaction<8> {
    let r = random::<8>(seed);
    let mut l = Interaction::<8>::zeros();
    for i in 0..4 {
        let p = Point::new(0.3 * r[(i, 0)], 0.3 * r[(i, 1)], 0.75 + 0.4 * r[(i, 2)]).unwrap();
        l.fixed_view_mut::<2, 6>(2 * i, 0).copy_from(&p.interaction());
    }
    l
}

fn rel(a: &SVector<f64, 6>, b: &SVector<f64, 6>) -> f64 {
    (a - b).norm() / b.norm().max(1e-300)
}

#[test]
fn jacobi_svd_matches_nalgebra() {
    fn check<const K: usize>(seed: u64) {
        let a = random::<K>(seed);
        let s = svd(&a);
        let mut want: Vec<f64> = dyn_of(&a).singular_values().iter().copied().collect();
        want.sort_by(|x, y| y.partial_cmp(x).unwrap());
        let got = s.singular_values();
        for (i, w) in want.iter().enumerate() {
            assert!((got[i] - w).abs() <= 1e-13 * want[0], "K = {K}, σ_{i}: {} vs {w}", got[i]);
        }
        for g in got.iter().skip(want.len()) {
            assert!(g.abs() <= 1e-13 * want[0], "K = {K}: extra singular value {g}");
        }
        // V orthogonal, L = Σ σ_i u_i v_iᵀ.
        assert!((s.v().transpose() * s.v() - nalgebra::Matrix6::identity()).amax() < 1e-14);
        let mut rebuilt = Interaction::<K>::zeros();
        for (i, sigma) in got.iter().enumerate() {
            rebuilt += s.u(i) * *sigma * s.v().column(i).transpose();
        }
        assert!((rebuilt - a).amax() < 1e-14, "K = {K}: reconstruction");
    }
    for seed in 0..20 {
        check::<8>(seed);
        check::<6>(seed);
        check::<4>(seed);
        check::<12>(seed);
        check::<1>(seed);
    }
}

#[test]
fn pseudo_inverse_satisfies_moore_penrose() {
    // Rank 4 out of 6 (two zero singular values), 8 rows.
    let a = with_singular_values::<8>([3.0, 2.0, 1.0, 0.5, 0.0, 0.0], 7);
    let (p, info) = Solver::new().pseudo_inverse(&a, 8);
    assert_eq!((info.method, info.rank), (Method::Svd, 4));
    let (a, p) = (dyn_of(&a), DMatrix::from_column_slice(6, 8, p.as_slice()));
    assert!((&a * &p * &a - &a).amax() < 1e-13);
    assert!((&p * &a * &p - &p).amax() < 1e-13);
    assert!((&a * &p - (&a * &p).transpose()).amax() < 1e-13);
    assert!((&p * &a - (&p * &a).transpose()).amax() < 1e-13);
    let want = a.clone().pseudo_inverse(1e-10).unwrap();
    assert!((p - want).amax() < 1e-12);
}

#[test]
fn rank_tolerance_is_visp_s() {
    // σ_6/σ_1 = 2e-6: kept; 5e-7: dropped (σ ≤ 1e-6 σ_max).
    for (smallest, rank) in [(2e-6, 6), (5e-7, 5), (0.0, 5)] {
        let a = with_singular_values::<8>([1.0, 0.9, 0.8, 0.7, 0.6, smallest], 3);
        let b = SVector::<f64, 8>::from_fn(|i, _| (i as f64).sin());
        let (x, info) = Solver::new().solve(&a, 8, &b);
        assert_eq!(info.rank, rank, "σ_min = {smallest}");
        assert_eq!(info.method, Method::Svd, "κ ≥ 5e5 is beyond the fast path");
        assert!(x.iter().all(|v| v.is_finite()));
        let want =
            dyn_of(&a).pseudo_inverse(VISP_RANK_TOLERANCE * 1.0).unwrap() * DVector::from_column_slice(b.as_slice());
        assert!((DVector::from_column_slice(x.as_slice()) - &want).amax() < 1e-8 * x.amax().max(1.0));
    }
    let s = Solver::new().with_tolerance(0.5).unwrap();
    let a = with_singular_values::<8>([1.0, 0.9, 0.8, 0.7, 0.6, 0.4], 3);
    assert_eq!(s.solve(&a, 8, &SVector::zeros()).1.rank, 5);
    assert!(Solver::new().with_tolerance(-1e-3).is_err());
    assert!(Solver::new().with_tolerance(f64::NAN).is_err());
    assert!(Solver::new().with_tolerance(1.0).is_err());
    assert!(Solver::new().with_damping(-1.0).is_err());
    assert!(Solver::new().with_fast_limit(f64::NAN).is_err());
}

#[test]
fn fast_path_agrees_with_svd_on_well_conditioned_matrices() {
    let mut worst = 0.0f64;
    let mut worst_pinv = 0.0f64;
    for seed in 0..200 {
        for a in [points_l(seed), random::<8>(seed + 1000)] {
            let b = SVector::<f64, 8>::from_fn(|i, _| ((i as u64 + seed) as f64).cos());
            let (x, info) = Solver::new().solve(&a, 8, &b);
            let (x_svd, info_svd) = Solver::new().svd_only().solve(&a, 8, &b);
            assert_eq!(info_svd.method, Method::Svd);
            let cond = info_svd.condition;
            if cond > 100.0 {
                continue; // not "well conditioned": covered by the fallback tests
            }
            assert_eq!(info.method, Method::NormalEquations, "seed {seed}: cond {cond} should take the fast path");
            assert_eq!(info.rank, 6);
            // The bound: cond ≤ κ_F ≤ 6 cond.
            assert!(
                info.condition >= cond * (1.0 - 1e-12) && info.condition <= 6.0 * cond,
                "κ_F {} vs cond {cond}",
                info.condition
            );
            let e = rel(&x, &x_svd);
            assert!(e <= 1e-12, "seed {seed}: cond {cond:.1}: |Δx|/|x| = {e:e}");
            worst = worst.max(e);
            let (p, _) = Solver::new().pseudo_inverse(&a, 8);
            let (p_svd, _) = Solver::new().svd_only().pseudo_inverse(&a, 8);
            worst_pinv = worst_pinv.max((p - p_svd).amax() / p_svd.amax());
        }
    }
    assert!(worst_pinv <= 1e-12, "pseudo-inverse: {worst_pinv:e}");
    println!("fast path vs SVD: worst relative |Δx| = {worst:.2e}, worst |ΔL⁺| = {worst_pinv:.2e}");
}

#[test]
fn fast_path_falls_back_when_the_rank_drops() {
    let b = SVector::<f64, 8>::from_fn(|i, _| 1.0 + i as f64);
    // Exact rank drops: 5, 4, 3 (duplicated points give rank 4 with 8 rows).
    for rank in [5usize, 4, 3] {
        let mut sigma = [2.0, 1.5, 1.0, 0.8, 0.6, 0.5];
        for s in sigma.iter_mut().skip(rank) {
            *s = 0.0;
        }
        let a = with_singular_values::<8>(sigma, rank as u64);
        let (x, info) = Solver::new().solve(&a, 8, &b);
        assert_eq!((info.method, info.rank), (Method::Svd, rank));
        assert!(info.condition > 1e12, "condition of a rank-{rank} matrix: {}", info.condition);
        let want = dyn_of(&a).pseudo_inverse(1e-9).unwrap() * DVector::from_column_slice(b.as_slice());
        assert!((DVector::from_column_slice(x.as_slice()) - &want).amax() < 1e-12 * want.amax());
    }
    let l = points_l(3);
    let mut dup = l;
    dup.fixed_view_mut::<4, 6>(4, 0).copy_from(&l.fixed_view::<4, 6>(0, 0));
    let (x, info) = Solver::new().solve(&dup, 8, &b);
    assert_eq!((info.method, info.rank), (Method::Svd, 4));
    assert!(x.iter().all(|v| v.is_finite()));
    // Full rank but beyond the fast-path limit (cond 1e4): SVD, rank 6.
    let a = with_singular_values::<8>([1.0, 0.5, 0.2, 0.1, 0.01, 1e-4], 11);
    let (x, info) = Solver::new().solve(&a, 8, &b);
    assert_eq!((info.method, info.rank), (Method::Svd, 6));
    let want = dyn_of(&a).pseudo_inverse(1e-12).unwrap() * DVector::from_column_slice(b.as_slice());
    assert!((DVector::from_column_slice(x.as_slice()) - &want).amax() < 1e-10 * want.amax());
    // Fewer than 6 rows never take the fast path.
    let a4 = random::<4>(5);
    let (x4, info4) = Solver::new().solve(&a4, 4, &SVector::<f64, 4>::new(1.0, 2.0, 3.0, 4.0));
    assert_eq!((info4.method, info4.rank), (Method::Svd, 4));
    // Minimum-norm solution: x = Lᵀ (L Lᵀ)⁻¹ b.
    let d = dyn_of(&a4);
    let want =
        d.transpose() * (&d * d.transpose()).try_inverse().unwrap() * DVector::from_vec(vec![1.0, 2.0, 3.0, 4.0]);
    assert!((DVector::from_column_slice(x4.as_slice()) - want).amax() < 1e-12);
    // The zero matrix: rank 0, x = 0.
    let (x0, info0) = Solver::new().solve(&Interaction::<8>::zeros(), 8, &b);
    assert_eq!((info0.rank, x0), (0, SVector::<f64, 6>::zeros()));
    // The fast path is never taken on a matrix the SVD calls rank-deficient, whatever its limit.
    let a = with_singular_values::<8>([1.0, 1.0, 1.0, 1.0, 1.0, 1e-7], 2);
    let (_, info) = Solver::new().with_fast_limit(1e30).unwrap().solve(&a, 8, &b);
    assert_eq!((info.method, info.rank), (Method::Svd, 5));
}

#[test]
fn damped_least_squares() {
    let b = SVector::<f64, 8>::from_fn(|i, _| (i as f64 * 0.7).sin());
    for (a, mu) in [(points_l(1), 0.1), (with_singular_values::<8>([2.0, 1.0, 0.5, 0.2, 0.0, 0.0], 9), 0.3)] {
        let d = dyn_of(&a);
        let want = (d.transpose() * &d + DMatrix::identity(6, 6) * (mu * mu)).try_inverse().unwrap()
            * d.transpose()
            * DVector::from_column_slice(b.as_slice());
        let s = Solver::new().with_damping(mu).unwrap();
        for solver in [s, s.svd_only()] {
            let (x, _) = solver.solve(&a, 8, &b);
            assert!((DVector::from_column_slice(x.as_slice()) - &want).amax() < 1e-12 * want.amax().max(1.0));
            let (p, _) = solver.pseudo_inverse(&a, 8);
            assert!((DVector::from_column_slice((p * b).as_slice()) - &want).amax() < 1e-12 * want.amax().max(1.0));
        }
        // Damping bounds the solution: ‖x‖ ≤ ‖b‖ / (2μ).
        let (x, info) = s.solve(&a, 8, &b);
        assert!(x.norm() <= b.norm() / (2.0 * mu) + 1e-12);
        assert_eq!(info.rank, if mu == 0.1 { 6 } else { 4 }, "the rank reported is that of L");
    }
}

#[test]
fn normal_factor_bound_and_inverse() {
    for seed in 0..50 {
        let a = points_l(seed);
        let f = NormalFactor::new(&a, 0.0).expect("full rank");
        let cond = svd(&a).condition(8);
        assert!(f.condition_bound() >= cond * (1.0 - 1e-12) && f.condition_bound() <= 6.0 * cond);
        let g = a.transpose() * a;
        assert!((f.normal_inverse() * g - nalgebra::Matrix6::identity()).amax() < 1e-10);
    }
    // Rank-deficient Gram matrix: no factor.
    let a = with_singular_values::<8>([1.0, 1.0, 1.0, 1.0, 0.0, 0.0], 4);
    let f = NormalFactor::new(&a, 0.0);
    assert!(f.is_none() || f.unwrap().condition_bound() > 1e6);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// Random 4-point IBVS matrices: the fast path (when taken) is the SVD's solution to the forward error of
    /// the normal equations, `O(ε κ²)` (here `4 ε κ²`, at least 1e-12). The former `1e-12 · (κ/100)²` sat
    /// under `ε κ²` for 70 < κ < 100 and failed on a random case (κ = 97.1: 1.14e-12 against ε κ² = 2.09e-12).
    #[test]
    fn fast_path_matches_svd(xs in prop::array::uniform8(-0.4f64..0.4), zs in prop::array::uniform4(0.3f64..2.0),
                            b in prop::array::uniform8(-1.0f64..1.0)) {
        let mut l = Interaction::<8>::zeros();
        for i in 0..4 {
            let p = Point::new(xs[2 * i], xs[2 * i + 1], zs[i]).unwrap();
            l.fixed_view_mut::<2, 6>(2 * i, 0).copy_from(&p.interaction());
        }
        let b = SVector::<f64, 8>::from_column_slice(&b);
        let (x, info) = Solver::new().solve(&l, 8, &b);
        let (x_svd, info_svd) = Solver::new().svd_only().solve(&l, 8, &b);
        prop_assert!(x.iter().all(|v| v.is_finite()));
        if info.method == Method::NormalEquations {
            let cond = info_svd.condition;
            let bound = (4.0 * f64::EPSILON * cond * cond).max(1e-12);
            prop_assert!(rel(&x, &x_svd) <= bound, "cond {}: {} > {}", cond, rel(&x, &x_svd), bound);
        } else {
            prop_assert_eq!(x, x_svd);
        }
    }
}
