//! Configuration/state split of the tracking and estimation types: `from_parts(config(), state())` continues
//! bit for bit, a tampered state is a typed error naming the field, and (with the `serde` feature, enabled
//! for vs-core's own tests through its dev-dependency on itself) states survive a JSON round trip.

use nalgebra::{SMatrix, SVector};
use vs_core::Error;
use vs_core::estimation::{DepthEstimator, DepthEstimatorState, OnlineInteraction, OnlineInteractionState, UpdateRule};
use vs_core::math::{Interaction, Mat6, Vec2, Vec6};
use vs_core::tracking::{
    ConstantAcceleration, ConstantVelocity, Integrator, IntegratorState, KalmanFilter, KalmanState, RateEstimator,
    RateEstimatorState, Tracker, TrackerConfig,
};

const M: usize = 5;
const DT: f64 = 0.04;
const STEPS: usize = 500;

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

/// The error of a target drifting with noise at step `k`.
fn error(k: usize, noise: &mut Lcg) -> SVector<f64, M> {
    SVector::from_fn(|i, _| 0.1 * i as f64 + 0.3 * k as f64 * DT + 1e-3 * noise.next())
}

#[test]
fn integrator_continues_bit_for_bit() {
    let mut noise = Lcg(1);
    let mut a = Integrator::<M>::new(0.05).unwrap();
    for k in 0..STEPS {
        a.update(&error(k, &mut noise)).unwrap();
    }
    let mut b = Integrator::from_parts(*a.config(), *a.state()).unwrap();
    assert_eq!(a, b);
    for k in STEPS..2 * STEPS {
        let e = error(k, &mut noise);
        assert_eq!(bits(a.update(&e).unwrap().as_slice()), bits(b.update(&e).unwrap().as_slice()));
    }
    let bad = IntegratorState { value: SVector::<f64, M>::repeat(f64::NAN) };
    assert!(matches!(
        Integrator::from_parts(*a.config(), bad),
        Err(Error::NonFinite { input: "integrator value I", .. })
    ));
    let mut config = *a.config();
    config.mu = -1.0;
    assert!(matches!(
        Integrator::from_parts(config, *a.state()),
        Err(Error::OutOfRange { input: "integrator gain μ", .. })
    ));
    // An overflow is an error that leaves the state as it was.
    let mut huge = Integrator::<M>::new(1.0).unwrap();
    huge.update(&SVector::repeat(f64::MAX)).unwrap();
    let kept = *huge.state();
    assert!(matches!(huge.update(&SVector::repeat(f64::MAX)), Err(Error::NonFinite { .. })));
    assert_eq!(*huge.state(), kept);
}

fn rate_inputs(k: usize, noise: &mut Lcg) -> (SVector<f64, M>, SMatrix<f64, M, 3>, SVector<f64, 3>) {
    let j = SMatrix::<f64, M, 3>::from_fn(|r, c| 1.0 + 0.1 * r as f64 - 0.2 * c as f64);
    (error(k, noise), j, noise.vector::<3>(0.01))
}

#[test]
fn rate_estimator_continues_bit_for_bit() {
    let mut noise = Lcg(2);
    let mut a = RateEstimator::<M>::new();
    for k in 0..STEPS {
        let (e, j, v) = rate_inputs(k, &mut noise);
        a.update(&e, &j, &v, DT).unwrap();
    }
    let mut b = RateEstimator::from_parts(a.config(), *a.state()).unwrap();
    for k in STEPS..2 * STEPS {
        let (e, j, v) = rate_inputs(k, &mut noise);
        assert_eq!(
            bits(a.update(&e, &j, &v, DT).unwrap().as_slice()),
            bits(b.update(&e, &j, &v, DT).unwrap().as_slice())
        );
    }
    assert_eq!(a, b);
    // A rate without a previous error, and a NaN.
    let mut bad = RateEstimatorState::<M>::new();
    bad.pseudo_position[1] = 0.5;
    assert!(matches!(
        RateEstimator::from_parts(a.config(), bad),
        Err(Error::OutOfRange { input: "pseudo-position p", .. })
    ));
    let mut bad = *a.state();
    bad.rate[0] = f64::NAN;
    assert!(matches!(
        RateEstimator::from_parts(a.config(), bad),
        Err(Error::NonFinite { input: "rate estimate ∂ê/∂t", .. })
    ));
    let mut bad = *a.state();
    bad.previous = Some(SVector::repeat(f64::INFINITY));
    assert!(matches!(
        RateEstimator::from_parts(a.config(), bad),
        Err(Error::NonFinite { input: "previous error e_{k−1}", .. })
    ));
}

fn kalman_round_trip<const S: usize>(a: &mut KalmanFilter<M, S>) {
    let mut noise = Lcg(3);
    for k in 0..STEPS {
        a.update(&error(k, &mut noise), DT).unwrap();
    }
    let mut b = KalmanFilter::from_parts(*a.config(), *a.state()).unwrap();
    for k in STEPS..2 * STEPS {
        let z = error(k, &mut noise);
        assert_eq!(bits(a.update(&z, DT).unwrap().as_slice()), bits(b.update(&z, DT).unwrap().as_slice()));
    }
    assert_eq!(bits(a.covariance().as_slice()), bits(b.covariance().as_slice()));
    assert_eq!(a, &b);
}

#[test]
fn kalman_filters_continue_bit_for_bit() {
    kalman_round_trip(&mut ConstantVelocity::<M>::new(1e-3, 1e-6).unwrap().with_initial_variance(2.0).unwrap());
    kalman_round_trip(&mut ConstantAcceleration::<M>::new(1e-2, 1e-8).unwrap());
    // Before the first measurement the state round-trips too.
    let fresh = ConstantVelocity::<M>::new(1e-3, 1e-6).unwrap();
    assert_eq!(KalmanFilter::from_parts(*fresh.config(), *fresh.state()).unwrap(), fresh);
}

#[test]
fn tampered_kalman_states_are_rejected() {
    let mut kf = ConstantAcceleration::<M>::new(1e-2, 1e-8).unwrap();
    let mut noise = Lcg(4);
    for k in 0..50 {
        kf.update(&error(k, &mut noise), DT).unwrap();
    }
    let (config, state) = (*kf.config(), *kf.state());
    let reject = |s: KalmanState<M, 3>| KalmanFilter::from_parts(config, s).unwrap_err();
    let mut s = state;
    s.p[(1, 1)] = -1e-3;
    assert!(matches!(reject(s), Error::OutOfRange { input: "Kalman covariance", why, .. } if why.contains("≥ 0")));
    let mut s = state;
    s.p[(0, 1)] += 1e-12;
    assert!(matches!(reject(s), Error::OutOfRange { input: "Kalman covariance", why: "must be symmetric", .. }));
    // Symmetric, positive diagonal, but a correlation above 1.
    let mut s = state;
    let c = 2.0 * (s.p[(0, 0)] * s.p[(1, 1)]).sqrt();
    s.p[(0, 1)] = c;
    s.p[(1, 0)] = c;
    assert!(matches!(
        reject(s),
        Error::OutOfRange { input: "Kalman covariance", why: "must be positive semi-definite", .. }
    ));
    let mut s = state;
    s.x[(1, 2)] = f64::NAN;
    assert!(matches!(reject(s), Error::NonFinite { input: "Kalman state", .. }));
    // The flag says "not initialised" but the state has values.
    let mut s = state;
    s.initialized = false;
    assert!(matches!(reject(s), Error::OutOfRange { input: "Kalman state", .. }));
    let mut c = config;
    c.measurement_noise = 0.0;
    assert!(matches!(
        KalmanFilter::from_parts(c, state),
        Err(Error::OutOfRange { input: "Kalman measurement variance r", .. })
    ));
}

#[test]
fn tracker_continues_bit_for_bit() {
    let mut noise = Lcg(5);
    let mut a = Tracker::new(ConstantVelocity::<M>::new(1e-3, 1e-5).unwrap());
    for k in 0..STEPS {
        let (e, j, v) = rate_inputs(k, &mut noise);
        a.update(&e, &j, &v, DT).unwrap();
    }
    let mut b = Tracker::from_parts(a.config(), a.state()).unwrap();
    for k in STEPS..2 * STEPS {
        let (e, j, v) = rate_inputs(k, &mut noise);
        assert_eq!(
            bits(a.update(&e, &j, &v, DT).unwrap().as_slice()),
            bits(b.update(&e, &j, &v, DT).unwrap().as_slice())
        );
    }
    assert_eq!(a.state(), b.state());
    // The filter initialised without a raw measurement.
    let mut s = a.state();
    s.raw = RateEstimatorState::new();
    assert!(matches!(Tracker::from_parts(a.config(), s), Err(Error::Degenerate { input: "tracker state", .. })));
    let bad = TrackerConfig { filter: vs_core::tracking::KalmanConfig { process_noise: -1.0, ..a.config().filter } };
    assert!(matches!(
        Tracker::from_parts(bad, a.state()),
        Err(Error::OutOfRange { input: "Kalman process noise q", .. })
    ));
    // A failed filter update leaves the raw estimate as it was, so the parts stay consistent.
    let mut t = Tracker::new(ConstantVelocity::<M>::new(1e-3, 1e-5).unwrap());
    let (e, j, v) = rate_inputs(0, &mut noise);
    t.update(&e, &j, &v, DT).unwrap();
    let before = t.state();
    let (e, j, v) = rate_inputs(1, &mut noise);
    // Δt = 1e200: the raw estimate is fine, the filter's predicted covariance overflows.
    assert!(matches!(
        t.update(&e, &j, &v, 1e200),
        Err(Error::NonFinite { input: "Kalman state" | "Kalman covariance", .. })
    ));
    assert_eq!(t.state(), before);
}

fn online_inputs(noise: &mut Lcg, l: &Interaction<M>) -> (SVector<f64, M>, Vec6) {
    let dr = noise.vector::<6>(1e-2);
    (l * dr + noise.vector::<M>(1e-6), dr)
}

#[test]
fn online_interaction_continues_bit_for_bit() {
    let truth = Interaction::<M>::from_fn(|i, j| ((i * 6 + j) as f64 * 0.37).sin());
    for rule in [UpdateRule::Broyden { alpha: 0.5 }, UpdateRule::RecursiveLeastSquares { forgetting: 0.98 }] {
        let mut noise = Lcg(6);
        let mut a = OnlineInteraction::new(&(truth * 1.2), 4, rule).unwrap().with_initial_covariance(1e6).unwrap();
        for _ in 0..STEPS {
            let (ds, dr) = online_inputs(&mut noise, &truth);
            a.update(&ds, &dr).unwrap();
        }
        let mut b = OnlineInteraction::from_parts(*a.config(), *a.state()).unwrap();
        for _ in 0..STEPS {
            let (ds, dr) = online_inputs(&mut noise, &truth);
            assert_eq!(a.update(&ds, &dr).unwrap(), b.update(&ds, &dr).unwrap());
            assert_eq!(bits(a.interaction().as_slice()), bits(b.interaction().as_slice()));
            assert_eq!(a.residual().to_bits(), b.residual().to_bits());
        }
        assert_eq!(a, b);
        b.reset();
        assert_eq!(*b.state(), OnlineInteractionState::initial(b.config()));
        let (config, state) = (*a.config(), *a.state());
        let mut s = state;
        s.l[(4, 0)] = 1.0; // a row past the rows in use
        assert!(matches!(
            OnlineInteraction::from_parts(config, s),
            Err(Error::OutOfRange { input: "estimated interaction matrix", .. })
        ));
        let mut s = state;
        s.residual = -1.0;
        assert!(OnlineInteraction::from_parts(config, s).is_err());
        let mut s = state;
        s.p = Mat6::identity() * -1.0;
        assert!(matches!(
            OnlineInteraction::from_parts(config, s),
            Err(Error::OutOfRange { input: "least-squares covariance", .. } | Error::Degenerate { .. })
        ));
        let mut s = state;
        s.p = Mat6::identity() * 1e6; // trace 6e6: fine for least squares, but Broyden keeps p0 I exactly
        s.p[(2, 2)] = 2e6;
        assert!(matches!(
            OnlineInteraction::from_parts(config, s),
            Err(Error::OutOfRange { input: "least-squares covariance trace", .. } | Error::Degenerate { .. })
        ));
    }
}

fn depth_inputs(noise: &mut Lcg) -> ([Vec2; 3], [Vec2; 3], Vec6) {
    let x0: [Vec2; 3] = core::array::from_fn(|_| noise.vector::<2>(0.3));
    let v = noise.vector::<6>(0.1);
    let x1: [Vec2; 3] = core::array::from_fn(|i| x0[i] + noise.vector::<2>(1e-3));
    (x0, x1, v)
}

#[test]
fn depth_estimator_continues_bit_for_bit() {
    let mut noise = Lcg(7);
    let mut a = DepthEstimator::<3>::new(&[0.5, 0.8, 1.2]).unwrap().with_forgetting(0.9).unwrap();
    for _ in 0..STEPS {
        let (x0, x1, v) = depth_inputs(&mut noise);
        a.update(&x0, &x1, &v, DT).unwrap();
    }
    let mut b = DepthEstimator::from_parts(*a.config(), *a.state()).unwrap();
    for _ in 0..STEPS {
        let (x0, x1, v) = depth_inputs(&mut noise);
        assert_eq!(bits(&a.update(&x0, &x1, &v, DT).unwrap()), bits(&b.update(&x0, &x1, &v, DT).unwrap()));
    }
    assert_eq!(a, b);
    let mut s = *a.state();
    s.rho[1] = -2.0;
    assert!(matches!(
        DepthEstimator::from_parts(*a.config(), s),
        Err(Error::OutOfRange { input: "inverse depth ρ", .. })
    ));
    let mut s = *a.state();
    s.information[0] = f64::NAN;
    assert!(matches!(
        DepthEstimator::from_parts(*a.config(), s),
        Err(Error::OutOfRange { input: "depth information", .. })
    ));
    let mut c = *a.config();
    c.prior[2] = 0.0;
    assert!(matches!(DepthEstimator::from_parts(c, *a.state()), Err(Error::NonPositiveDepth { .. })));
}

#[cfg(feature = "serde")]
mod serde_round_trip {
    use super::*;
    use serde::{Serialize, de::DeserializeOwned};

    fn json<T: Serialize + DeserializeOwned + PartialEq + core::fmt::Debug>(x: &T) {
        let text = serde_json::to_string(x).unwrap();
        let back: T = serde_json::from_str(&text).unwrap();
        assert_eq!(&back, x, "{text}");
    }

    #[test]
    fn configurations_and_states_survive_json() {
        let mut noise = Lcg(8);
        let mut integrator = Integrator::<M>::new(0.05).unwrap();
        let mut tracker = Tracker::new(ConstantAcceleration::<M>::new(1e-3, 1e-5).unwrap());
        let truth = Interaction::<M>::from_fn(|i, j| ((i * 6 + j) as f64 * 0.37).sin());
        let mut online =
            OnlineInteraction::new(&truth, M, UpdateRule::RecursiveLeastSquares { forgetting: 0.99 }).unwrap();
        let mut depths = DepthEstimator::<3>::new(&[0.5, 0.8, 1.2]).unwrap();
        for k in 0..100 {
            let (e, j, v) = rate_inputs(k, &mut noise);
            integrator.update(&e).unwrap();
            tracker.update(&e, &j, &v, DT).unwrap();
            let (ds, dr) = online_inputs(&mut noise, &truth);
            online.update(&ds, &dr).unwrap();
            let (x0, x1, v) = depth_inputs(&mut noise);
            depths.update(&x0, &x1, &v, DT).unwrap();
        }
        json(integrator.config());
        json(integrator.state());
        json(&tracker.config());
        json(&tracker.state());
        json(&tracker.raw().config());
        json(tracker.raw().state());
        json(tracker.filter().state());
        json(online.config());
        json(online.state());
        json(depths.config());
        json(depths.state());
        // A JSON state goes through the same checks.
        let mut text = serde_json::to_string(depths.state()).unwrap();
        text = text.replacen('[', "[-", 1);
        let tampered: DepthEstimatorState<3> = serde_json::from_str(&text).unwrap();
        assert!(DepthEstimator::from_parts(*depths.config(), tampered).is_err());
    }
}
