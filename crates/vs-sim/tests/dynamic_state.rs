//! The runtime-sized tracking and estimation front-ends (`vs_sim::dynamic::{tracking, estimation}`): bit for
//! bit the numbers of the vs-core type of the same size, any size from 1 to 16, `from_parts(config(),
//! state())` continuing bit for bit, tampered padding rejected, and the parts surviving JSON (vs-sim's tests
//! run with its `serde` feature), and updates that allocate nothing.

// vs-core's counting global allocator (the no-allocation tests' one).
#[path = "../../vs-core/tests/counting_alloc/mod.rs"]
mod counting_alloc;
use counting_alloc::allocations;

use nalgebra::{SMatrix, SVector};
use vs_core::Error;
use vs_core::estimation::{DepthEstimator, OnlineInteraction, UpdateRule};
use vs_core::math::{Interaction, Vec2, Vec6};
use vs_core::tracking::{ConstantAcceleration, ConstantVelocity, Integrator, KalmanConfig, RateEstimator, Tracker};
use vs_sim::dynamic::MAX_TRACKED;
use vs_sim::dynamic::estimation::{DynDepthEstimator, DynOnlineInteraction};
use vs_sim::dynamic::tracking::{
    DynIntegrator, DynKalmanConfig, DynKalmanFilter, DynKalmanStateOf, DynRateEstimator, DynTracker, KalmanModel,
    RowMajor,
};

const DT: f64 = 0.04;
const STEPS: usize = 300;

/// A deterministic sequence in `[-1, 1)` (LCG).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn vector<const N: usize>(&mut self, scale: f64) -> SVector<f64, N> {
        SVector::from_fn(|_, _| scale * self.next())
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn row_major<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Vec<f64> {
    (0..R).flat_map(|i| (0..C).map(move |j| m[(i, j)])).collect()
}

fn drift<const M: usize>(k: usize, noise: &mut Lcg) -> SVector<f64, M> {
    SVector::from_fn(|i, _| 0.1 * i as f64 + 0.3 * k as f64 * DT + 1e-3 * noise.next())
}

/// Size 5 with a 5 × 3 Jacobian, against the const-generic types.
#[test]
fn tracking_front_ends_match_the_fixed_size_types() {
    const M: usize = 5;
    let config = |model| DynKalmanConfig {
        model,
        filter: KalmanConfig { process_noise: 1e-3, measurement_noise: 1e-5, initial_variance: 2.0 },
    };
    let mut noise = Lcg(1);
    let mut integrator = (Integrator::<M>::new(0.05).unwrap(), DynIntegrator::new(M, 0.05).unwrap());
    let mut raw = (RateEstimator::<M>::new(), DynRateEstimator::new(M).unwrap());
    let cv = ConstantVelocity::<M>::new(1e-3, 1e-5).unwrap().with_initial_variance(2.0).unwrap();
    let ca = ConstantAcceleration::<M>::new(1e-3, 1e-5).unwrap().with_initial_variance(2.0).unwrap();
    let mut kcv = (cv, DynKalmanFilter::new(M, config(KalmanModel::ConstantVelocity)).unwrap());
    let mut kca = (ca, DynKalmanFilter::new(M, config(KalmanModel::ConstantAcceleration)).unwrap());
    let mut tcv = (Tracker::new(cv), DynTracker::new(M, config(KalmanModel::ConstantVelocity)).unwrap());
    let mut tca = (Tracker::new(ca), DynTracker::new(M, config(KalmanModel::ConstantAcceleration)).unwrap());
    for k in 0..STEPS {
        let e = drift::<M>(k, &mut noise);
        let j = SMatrix::<f64, M, 3>::from_fn(|_, _| noise.next());
        let v = noise.vector::<3>(0.01);
        let (js, es, vs) = (row_major(&j), e.as_slice(), v.as_slice());
        assert_eq!(bits(integrator.0.update(&e).unwrap().as_slice()), bits(integrator.1.update(es).unwrap()));
        assert_eq!(
            bits(raw.0.update(&e, &j, &v, DT).unwrap().as_slice()),
            bits(raw.1.update(es, Some(RowMajor { data: &js, rows: M, cols: 3 }), vs, DT).unwrap())
        );
        assert_eq!(bits(raw.0.pseudo_position().as_slice()), bits(raw.1.pseudo_position()));
        assert_eq!(bits(kcv.0.update(&e, DT).unwrap().as_slice()), bits(kcv.1.update(es, DT).unwrap()));
        assert_eq!(bits(kca.0.update(&e, DT).unwrap().as_slice()), bits(kca.1.update(es, DT).unwrap()));
        assert_eq!(
            bits(tcv.0.update(&e, &j, &v, DT).unwrap().as_slice()),
            bits(tcv.1.update(es, Some(RowMajor { data: &js, rows: M, cols: 3 }), vs, DT).unwrap())
        );
        assert_eq!(
            bits(tca.0.update(&e, &j, &v, DT).unwrap().as_slice()),
            bits(tca.1.update(es, Some(RowMajor { data: &js, rows: M, cols: 3 }), vs, DT).unwrap())
        );
    }
    assert_eq!(bits(kca.0.acceleration().as_slice()), bits(&kca.1.acceleration()));
    assert_eq!(bits(kca.0.position().as_slice()), bits(&kca.1.position()));
    assert_eq!(bits(&row_major(kca.0.covariance())), bits(&kca.1.covariance()));
    assert_eq!(bits(&row_major(tcv.0.filter().covariance())), bits(&tcv.1.covariance()));
    assert_eq!(bits(tcv.0.raw().rate().as_slice()), bits(tcv.1.raw_rate()));
    assert_eq!((kcv.1.order(), kca.1.order(), tca.1.order()), (2, 3, 3));
    // The identity Jacobian by default.
    let (mut a, mut b) = (RateEstimator::<M>::new(), DynRateEstimator::new(M).unwrap());
    for k in 0..10 {
        let (e, v) = (drift::<M>(k, &mut noise), noise.vector::<M>(0.01));
        let r = a.update(&e, &SMatrix::<f64, M, M>::identity(), &v, DT).unwrap();
        assert_eq!(bits(r.as_slice()), bits(b.update(e.as_slice(), None, v.as_slice(), DT).unwrap()));
    }
}

#[test]
fn tracking_front_ends_continue_bit_for_bit_and_check_their_parts() {
    let mut noise = Lcg(2);
    let config = DynKalmanConfig {
        model: KalmanModel::ConstantAcceleration,
        filter: KalmanConfig { process_noise: 1e-2, measurement_noise: 1e-6, initial_variance: 1.0 },
    };
    for dim in [1, 3, MAX_TRACKED] {
        let mut i = DynIntegrator::new(dim, 0.1).unwrap();
        let mut r = DynRateEstimator::new(dim).unwrap();
        let mut k = DynKalmanFilter::new(dim, config).unwrap();
        let mut t = DynTracker::new(dim, config).unwrap();
        let step = |noise: &mut Lcg, n: usize| -> (Vec<f64>, Vec<f64>) {
            ((0..n).map(|_| noise.next()).collect(), (0..n).map(|_| 0.01 * noise.next()).collect())
        };
        for _ in 0..STEPS {
            let (e, v) = step(&mut noise, dim);
            i.update(&e).unwrap();
            r.update(&e, None, &v, DT).unwrap();
            k.update(&e, DT).unwrap();
            t.update(&e, None, &v, DT).unwrap();
        }
        let mut i2 = DynIntegrator::from_parts(i.config(), i.state()).unwrap();
        let mut r2 = DynRateEstimator::from_parts(r.config(), r.state()).unwrap();
        let mut k2 = DynKalmanFilter::from_parts(k.config(), k.state()).unwrap();
        let mut t2 = DynTracker::from_parts(t.config(), t.state()).unwrap();
        assert_eq!((i2, r2, k2, t2), (i, r, k, t));
        for _ in 0..STEPS {
            let (e, v) = step(&mut noise, dim);
            assert_eq!(bits(i.update(&e).unwrap()), bits(i2.update(&e).unwrap()));
            assert_eq!(bits(r.update(&e, None, &v, DT).unwrap()), bits(r2.update(&e, None, &v, DT).unwrap()));
            assert_eq!(bits(k.update(&e, DT).unwrap()), bits(k2.update(&e, DT).unwrap()));
            assert_eq!(bits(t.update(&e, None, &v, DT).unwrap()), bits(t2.update(&e, None, &v, DT).unwrap()));
        }
        // Wrong lengths are typed errors naming the argument.
        assert!(matches!(i.update(&vec![0.0; dim + 1]), Err(Error::SizeMismatch { input: "e", .. })));
        let e = vec![0.0; dim];
        assert!(matches!(
            r.update(&e, Some(RowMajor { data: &[0.0; 2], rows: dim, cols: 3 }), &[0.0; 3], DT),
            Err(Error::SizeMismatch { .. })
        ));
        assert!(matches!(k.update(&vec![0.0; dim + 1], DT), Err(Error::SizeMismatch { input: "z", .. })));
        // Tampered parts: padding, model, size.
        if dim < MAX_TRACKED {
            let mut s = i.state();
            s.integrator.value[dim] = 1.0;
            assert!(matches!(
                DynIntegrator::from_parts(i.config(), s),
                Err(Error::OutOfRange { input: "integrator value I", .. })
            ));
            let mut s = t.state();
            s.raw.pseudo_position[dim] = 1.0;
            assert!(matches!(
                DynTracker::from_parts(t.config(), s),
                Err(Error::OutOfRange { input: "pseudo-position p", .. })
            ));
            let mut s = k.state();
            if let DynKalmanStateOf::ConstantAcceleration(x) = &mut s.filter {
                x.x[(0, dim)] = 1.0;
            }
            assert!(matches!(
                DynKalmanFilter::from_parts(k.config(), s),
                Err(Error::OutOfRange { input: "Kalman state", .. })
            ));
        }
        let mut c = k.config();
        c.model = KalmanModel::ConstantVelocity;
        assert!(matches!(
            DynKalmanFilter::from_parts(c, k.state()),
            Err(Error::SizeMismatch { expected: 2, got: 3, .. })
        ));
        let mut s = r.state();
        s.dim = MAX_TRACKED + 1;
        assert!(matches!(DynRateEstimator::from_parts(r.config(), s), Err(Error::CapacityExceeded { .. })));
    }
    assert!(matches!(
        DynIntegrator::new(MAX_TRACKED + 1, 0.1),
        Err(Error::CapacityExceeded { needed: 17, capacity: 16, .. })
    ));
    assert!(matches!(DynTracker::new(0, config), Err(Error::SizeMismatch { .. })));
}

#[test]
fn estimation_front_ends_match_the_fixed_size_types() {
    const K: usize = 4;
    let truth = Interaction::<K>::from_fn(|i, j| ((i * 6 + j) as f64 * 0.37).sin());
    let rows: Vec<[f64; 6]> = (0..K).map(|i| core::array::from_fn(|j| 1.2 * truth[(i, j)])).collect();
    for rule in [UpdateRule::Broyden { alpha: 0.5 }, UpdateRule::RecursiveLeastSquares { forgetting: 0.98 }] {
        let mut noise = Lcg(3);
        let mut a = OnlineInteraction::new(&(truth * 1.2), K, rule).unwrap().with_initial_covariance(1e6).unwrap();
        let mut b = DynOnlineInteraction::new(&rows, rule, 1e6, 1e-9).unwrap();
        for _ in 0..STEPS {
            let dr: Vec6 = noise.vector(1e-2);
            let ds = truth * dr + noise.vector::<K>(1e-6);
            assert_eq!(a.update(&ds, &dr).unwrap(), b.update(ds.as_slice(), dr.as_slice()).unwrap());
            assert_eq!(a.residual().to_bits(), b.residual().to_bits());
        }
        let l: Vec<f64> = b.interaction().concat();
        assert_eq!(bits(&row_major(a.interaction())), bits(&l));
        let mut c = DynOnlineInteraction::from_parts(*b.config(), *b.state()).unwrap();
        for _ in 0..STEPS {
            let (dr, ds): (Vec6, SVector<f64, K>) = (noise.vector(1e-2), noise.vector(1e-4));
            assert_eq!(
                b.update(ds.as_slice(), dr.as_slice()).unwrap(),
                c.update(ds.as_slice(), dr.as_slice()).unwrap()
            );
        }
        assert_eq!(b, c);
        c.reset();
        assert_eq!(c.interaction(), rows);
        assert!(matches!(
            b.update(&[0.0; 3], &[0.0; 6]),
            Err(Error::SizeMismatch { input: "ds", expected: 4, got: 3 })
        ));
    }
    assert!(matches!(
        DynOnlineInteraction::new(&[[0.0; 6]; 17], UpdateRule::Broyden { alpha: 1.0 }, 1e10, 1e-9),
        Err(Error::CapacityExceeded { needed: 17, capacity: 16, .. })
    ));

    const P: usize = 3;
    let prior = [0.5, 0.8, 1.2];
    let mut noise = Lcg(4);
    let mut a = DepthEstimator::<P>::new(&prior).unwrap().with_forgetting(0.9).unwrap();
    let mut b = DynDepthEstimator::new(&prior, 0.9).unwrap();
    let mut step = |a: &mut DepthEstimator<P>, b: &mut DynDepthEstimator| {
        let x0: [Vec2; P] = core::array::from_fn(|_| noise.vector(0.3));
        let x1: [Vec2; P] = core::array::from_fn(|i| x0[i] + noise.vector::<2>(1e-3));
        let v: Vec6 = noise.vector(0.1);
        let (p0, p1): (Vec<[f64; 2]>, Vec<[f64; 2]>) =
            (x0.iter().map(|p| [p.x, p.y]).collect(), x1.iter().map(|p| [p.x, p.y]).collect());
        let za = a.update(&x0, &x1, &v, DT).unwrap();
        assert_eq!(bits(&za), bits(b.update(&p0, &p1, v.as_slice(), DT).unwrap()));
    };
    for _ in 0..STEPS {
        step(&mut a, &mut b);
    }
    assert_eq!(bits(a.information()), bits(b.information()));
    let mut a2 = DepthEstimator::from_parts(*a.config(), *a.state()).unwrap();
    let mut b2 = DynDepthEstimator::from_parts(b.config(), *b.state()).unwrap();
    for _ in 0..STEPS {
        step(&mut a2, &mut b2);
    }
    let mut c = b.config();
    c.estimator.prior[P] = 2.0;
    assert!(matches!(DynDepthEstimator::from_parts(c, *b.state()), Err(Error::OutOfRange { .. })));
    assert!(matches!(
        DynDepthEstimator::new(&[1.0; 17], 0.95),
        Err(Error::CapacityExceeded { needed: 17, capacity: 16, .. })
    ));
    assert_eq!(DynDepthEstimator::new(&[1.0; 16], 0.95).unwrap().points(), 16);
}

#[test]
fn parts_survive_json() {
    let config = DynKalmanConfig {
        model: KalmanModel::ConstantVelocity,
        filter: KalmanConfig { process_noise: 1e-3, measurement_noise: 1e-6, initial_variance: 1.0 },
    };
    let mut t = DynTracker::new(6, config).unwrap();
    let mut noise = Lcg(5);
    for _ in 0..100 {
        let e: Vec<f64> = (0..6).map(|_| noise.next()).collect();
        t.update(&e, None, &[0.0; 6], DT).unwrap();
    }
    let (c, s) = (serde_json::to_string(&t.config()).unwrap(), serde_json::to_string(&t.state()).unwrap());
    let back = DynTracker::from_parts(serde_json::from_str(&c).unwrap(), serde_json::from_str(&s).unwrap()).unwrap();
    assert_eq!(back, t);
    assert!(s.len() < 4000, "{} bytes", s.len());
}

#[test]
fn updates_allocate_nothing() {
    let config = DynKalmanConfig {
        model: KalmanModel::ConstantAcceleration,
        filter: KalmanConfig { process_noise: 1e-3, measurement_noise: 1e-6, initial_variance: 1.0 },
    };
    let (mut i, mut r) = (DynIntegrator::new(6, 0.1).unwrap(), DynRateEstimator::new(6).unwrap());
    let (mut k, mut t) = (DynKalmanFilter::new(6, config).unwrap(), DynTracker::new(6, config).unwrap());
    let mut o =
        DynOnlineInteraction::new(&[[1.0; 6]; 4], UpdateRule::RecursiveLeastSquares { forgetting: 0.99 }, 1e6, 1e-9)
            .unwrap();
    let mut d = DynDepthEstimator::new(&[0.5; 4], 0.95).unwrap();
    let (e, v, j) = ([0.1, 0.2, 0.3, 0.4, 0.5, 0.6], [0.01; 6], [0.5; 36]);
    let (x0, x1) = ([[0.1, 0.2]; 4], [[0.11, 0.19]; 4]);
    let n = allocations(|| {
        for step in 0..20 {
            let dt = DT * (1.0 + step as f64);
            i.update(&e).unwrap();
            r.update(&e, Some(RowMajor { data: &j, rows: 6, cols: 6 }), &v, dt).unwrap();
            k.update(&e, dt).unwrap();
            t.update(&e, None, &v, dt).unwrap();
            o.update(&e[..4], &v).unwrap();
            d.update(&x0, &x1, &v, dt).unwrap();
            // Error paths too.
            assert!(i.update(&e[..5]).is_err() && k.update(&e, -1.0).is_err() && o.update(&e, &v).is_err());
        }
    });
    assert_eq!(n, 0);
}
