//! Target tracking: a target moving with a constant screw, followed by the plain IBVS law and by the laws
//! with the integrator [6.101], the estimate [6.102] and its Kalman-smoothed versions (constant velocity,
//! constant acceleration). The tracking laws must cancel the steady-state error of the plain law.

use nalgebra::{SMatrix, SVector};
use vs_core::Error;
use vs_core::features::{Select, point::Point};
use vs_core::gain::Gain;
use vs_core::law::{InteractionSource, Servo};
use vs_core::math::{Pose, Vec3, Vec6, pose_from_parts};
use vs_core::se3::exp_se3;
use vs_core::solve::Solver;
use vs_core::stack::Stack;
use vs_core::theta_u::rotation;
use vs_core::tracking::{ConstantAcceleration, ConstantVelocity, Integrator, KalmanFilter, RateEstimator, Tracker};
use vs_core::twist::velocity_twist;

const OBJECT: [[f64; 3]; 4] = [[-0.1, -0.1, 0.0], [0.1, -0.1, 0.0], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.0]];
const DT: f64 = 0.04;
const LAMBDA: f64 = 0.5;
const STEPS: usize = 1000;

fn pose(t: [f64; 3], tu_deg: [f64; 3]) -> Pose {
    let d = std::f64::consts::PI / 180.0;
    pose_from_parts(&Vec3::new(t[0], t[1], t[2]), &rotation(&Vec3::new(tu_deg[0] * d, tu_deg[1] * d, tu_deg[2] * d)))
}

/// The object's own screw, in the object frame.
fn target_twist() -> Vec6 {
    Vec6::new(0.02, -0.015, 0.005, 0.02, -0.01, 0.05)
}

/// A deterministic normal sampler (LCG + Box–Muller).
struct Noise(u64);
impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Law {
    Plain,
    Integrator,
    Raw,
    KalmanCv,
    KalmanCa,
}

struct Outcome {
    /// Mean ‖s − s*‖ over the last 200 iterations.
    steady: f64,
    /// RMS of (feed-forward − true L⁺ ∂s/∂t) over the last 200 iterations.
    ff_rms: f64,
    /// RMS of the true feed-forward over the same iterations.
    ff_true_rms: f64,
}

fn run(law: Law, sigma: f64) -> Outcome {
    let cd_from_o = pose([0.0, 0.0, 0.5], [0.0; 3]);
    let desired =
        OBJECT.map(|p| Point::from_camera_point(&(cd_from_o * nalgebra::Point3::from(Vec3::from(p))).coords).unwrap());
    let mut c_from_o = pose([0.05, -0.03, 0.6], [5.0, -5.0, 15.0]);
    let mut servo = Servo::<8>::new(Gain::constant(LAMBDA).unwrap(), InteractionSource::Current);
    let solver = Solver::new();
    let mut integrator = Integrator::<6>::new(0.01).unwrap();
    let mut raw = RateEstimator::<8>::new();
    let mut cv = Tracker::new(ConstantVelocity::<8>::new(1e-6, (sigma * sigma).max(1e-14)).unwrap());
    let mut ca = Tracker::new(ConstantAcceleration::<8>::new(1e-5, (sigma * sigma).max(1e-14)).unwrap());
    let mut noise = Noise(42);
    let mut v_prev = Vec6::zeros();
    let (mut steady, mut ff_err2, mut ff_true2, mut n) = (0.0, 0.0, 0.0, 0);
    let v_o = target_twist();
    for k in 0..STEPS {
        let mut stack = Stack::<8>::new();
        let mut clean = Stack::<8>::new();
        for (p, pd) in OBJECT.iter().zip(&desired) {
            let x = (c_from_o * nalgebra::Point3::from(Vec3::from(*p))).coords;
            let pt = Point::from_camera_point(&x).unwrap();
            let noisy =
                Point::new(pt.x() + sigma * noise.normal(), pt.y() + sigma * noise.normal(), pt.depth()).unwrap();
            stack.push(&noisy, pd, Select::ALL).unwrap();
            clean.push(&pt, pd, Select::ALL).unwrap();
        }
        let l = stack.interaction_full();
        let e = stack.error_full();
        // ∂e/∂t in feature space (K = 8), mapped to the task function with C = L̂⁺.
        let d: Option<SVector<f64, 8>> = match law {
            Law::Plain | Law::Integrator => None,
            Law::Raw => Some(raw.update(&e, &l, &v_prev, DT).unwrap()),
            Law::KalmanCv => Some(cv.update(&e, &l, &v_prev, DT).unwrap()),
            Law::KalmanCa => Some(ca.update(&e, &l, &v_prev, DT).unwrap()),
        };
        let ff = match (law, d) {
            (Law::Integrator, _) => *integrator.value(),
            (_, Some(d)) => solver.solve(&l, 8, &d).0,
            _ => Vec6::zeros(),
        };
        let v = match law {
            Law::Plain => servo.step(&stack).unwrap(),
            _ => servo.step_with_feedforward(&stack, &ff).unwrap(),
        };
        if law == Law::Integrator {
            integrator.update(servo.e1()).unwrap();
        }
        if k >= STEPS - 200 {
            // The target's part of ṡ: the camera moving by −cVo v_o.
            let ds_dt = clean.interaction_full() * (-(velocity_twist(&c_from_o) * v_o));
            let ff_true = solver.solve(&clean.interaction_full(), 8, &ds_dt).0;
            steady += clean.error().norm();
            ff_err2 += (ff - ff_true).norm_squared();
            ff_true2 += ff_true.norm_squared();
            n += 1;
        }
        // The camera moves, then the target.
        c_from_o = exp_se3(&v, DT).inverse() * c_from_o * exp_se3(&v_o, DT);
        v_prev = v;
    }
    let n = n as f64;
    Outcome { steady: steady / n, ff_rms: (ff_err2 / n).sqrt(), ff_true_rms: (ff_true2 / n).sqrt() }
}

#[test]
fn tracking_laws_cancel_the_steady_state_error() {
    let plain = run(Law::Plain, 0.0);
    // The plain law lags: in steady state v = −λ e1 must equal the target's motion, so e1 ≈ −(∂e/∂t)/λ.
    println!(
        "no noise, target screw {:?} (object frame), λ = {LAMBDA}, dt = {DT}, {STEPS} steps; \
         mean ‖s − s*‖ over the last 200:",
        target_twist().as_slice()
    );
    println!("  plain law                        {:.3e}", plain.steady);
    let expected = plain.ff_true_rms / LAMBDA;
    println!("  (‖L⁺ ∂s/∂t‖/λ = {expected:.3e})");
    assert!(plain.steady > 1e-3);
    for law in [Law::Integrator, Law::Raw, Law::KalmanCv, Law::KalmanCa] {
        let o = run(law, 0.0);
        println!(
            "  {:<32} {:.3e}  (×{:.1e} of the plain law; feed-forward error rms {:.2e} of {:.2e})",
            format!("{law:?}"),
            o.steady,
            o.steady / plain.steady,
            o.ff_rms,
            o.ff_true_rms
        );
        assert!(o.steady < 1e-2 * plain.steady, "{law:?}: {} vs plain {}", o.steady, plain.steady);
    }
}

#[test]
fn kalman_smoothing_with_image_noise() {
    let sigma = 2e-4; // normalized coordinates: 0.16 px at 800 px
    let plain = run(Law::Plain, sigma);
    println!("image noise σ = {sigma}: mean ‖s − s*‖ over the last 200 (noise-free features):");
    println!("  plain law {:.3e}", plain.steady);
    let mut rms = Vec::new();
    for law in [Law::Integrator, Law::Raw, Law::KalmanCv, Law::KalmanCa] {
        let o = run(law, sigma);
        println!(
            "  {:<12} {:.3e}  feed-forward error rms {:.3e} (true {:.3e})",
            format!("{law:?}"),
            o.steady,
            o.ff_rms,
            o.ff_true_rms
        );
        assert!(o.steady < 0.2 * plain.steady, "{law:?}");
        rms.push(o.ff_rms);
    }
    // Differentiating the noise: the raw [6.102] estimate is the noisiest; both filters smooth it.
    assert!(rms[2] < 0.5 * rms[1] && rms[3] < 0.5 * rms[1], "{rms:?}");
}

#[test]
fn filters_on_known_signals() {
    let dt = 0.04;
    // A ramp: both models converge to its slope (CV exactly, once the transient is gone).
    let mut cv = ConstantVelocity::<2>::new(1e-6, 1e-8).unwrap();
    let mut ca = ConstantAcceleration::<2>::new(1e-6, 1e-8).unwrap();
    for k in 0..300 {
        let t = k as f64 * dt;
        let z = SVector::<f64, 2>::new(0.5 * t, -0.2 * t + 1.0);
        cv.update(&z, dt).unwrap();
        ca.update(&z, dt).unwrap();
    }
    assert!((cv.rate() - SVector::<f64, 2>::new(0.5, -0.2)).norm() < 1e-6);
    assert!((ca.rate() - SVector::<f64, 2>::new(0.5, -0.2)).norm() < 1e-5);
    assert!(cv.acceleration().norm() == 0.0);
    // A parabola: the constant-acceleration model follows it, the constant-velocity one lags.
    let (mut cv, mut ca) =
        (ConstantVelocity::<1>::new(1e-6, 1e-8).unwrap(), ConstantAcceleration::<1>::new(1e-6, 1e-8).unwrap());
    let a = 0.3;
    let mut t = 0.0;
    for k in 0..400 {
        t = k as f64 * dt;
        let z = SVector::<f64, 1>::new(0.5 * a * t * t);
        cv.update(&z, dt).unwrap();
        ca.update(&z, dt).unwrap();
    }
    let (e_cv, e_ca) = ((cv.rate()[0] - a * t).abs(), (ca.rate()[0] - a * t).abs());
    println!("parabola: rate error CV {e_cv:.3e}, CA {e_ca:.3e}; CA acceleration {:.6}", ca.acceleration()[0]);
    assert!(e_ca < 1e-5 && e_cv > 100.0 * e_ca);
    assert!((ca.acceleration()[0] - a).abs() < 1e-4);
    assert_eq!(ca.covariance().nrows(), 3);

    // The integrator sums μ e.
    let mut i = Integrator::<2>::new(0.1).unwrap();
    i.update(&SVector::<f64, 2>::new(1.0, -2.0)).unwrap();
    i.update(&SVector::<f64, 2>::new(1.0, 0.0)).unwrap();
    assert!((i.value() - SVector::<f64, 2>::new(0.2, -0.2)).norm() < 1e-15);
    i.reset();
    assert_eq!(i.value().norm(), 0.0);

    // [6.102] removes the camera's own contribution.
    let mut r = RateEstimator::<2>::new();
    let j = SMatrix::<f64, 2, 6>::from_fn(|i, k| (i + k) as f64 * 0.1);
    let v = Vec6::new(0.1, 0.0, -0.2, 0.0, 0.3, 0.0);
    let e0 = SVector::<f64, 2>::new(0.1, 0.2);
    assert_eq!(r.update(&e0, &j, &v, dt).unwrap().norm(), 0.0);
    let target = SVector::<f64, 2>::new(0.05, -0.01);
    let e1 = e0 + (j * v + target) * dt;
    assert!((r.update(&e1, &j, &v, dt).unwrap() - target).norm() < 1e-14);
    assert!((r.pseudo_position() - (e0 + target * dt)).norm() < 1e-15);
}

#[test]
fn bad_input_is_a_typed_error() {
    assert!(matches!(Integrator::<2>::new(-1.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(ConstantVelocity::<2>::new(1e-6, 0.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(ConstantVelocity::<2>::new(f64::NAN, 1.0), Err(Error::OutOfRange { .. })));
    assert!(matches!(KalmanFilter::<2, 4>::new(1e-6, 1.0), Err(Error::SizeMismatch { .. })));
    assert!(ConstantVelocity::<2>::new(1e-6, 1.0).unwrap().with_initial_variance(0.0).is_err());
    let mut kf = ConstantAcceleration::<2>::new(1e-6, 1e-6).unwrap();
    assert!(matches!(
        kf.update(&SVector::<f64, 2>::zeros(), 0.0),
        Err(Error::OutOfRange { input: "time step Δt", .. })
    ));
    assert!(matches!(kf.update(&SVector::<f64, 2>::repeat(f64::NAN), 0.04), Err(Error::NonFinite { .. })));
    let mut r = RateEstimator::<2>::new();
    let j = SMatrix::<f64, 2, 6>::zeros();
    assert!(r.update(&SVector::<f64, 2>::zeros(), &j, &Vec6::repeat(f64::INFINITY), 0.04).is_err());
    assert!(r.update(&SVector::<f64, 2>::zeros(), &j, &Vec6::zeros(), -0.04).is_err());
    let mut i = Integrator::<2>::new(0.1).unwrap();
    assert!(i.update(&SVector::<f64, 2>::new(f64::NAN, 0.0)).is_err());
    assert_eq!(i.value().norm(), 0.0);
}
