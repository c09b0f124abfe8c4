//! The hybrid task against ViSP's `vpServo::secondaryTask` (`tests/data/visp_hybrid_secondary.json`), with
//! the sign mapping of [6.97]: ViSP adds `+P de2dt`, the chapter (and `Secondary::Task`) `−P ∂e₂/∂t`, so
//! ViSP's `de2dt` is our `−∂e₂/∂t`; and `HybridTask` / `JointLimits` rebuilt from their parts.

mod common;

use common::nums;
use serde_json::Value;
use vs_core::Error;
use vs_core::features::{Select, point::Point};
use vs_core::gain::Gain;
use vs_core::hybrid::{HybridTask, JointLimits, Projector, Secondary};
use vs_core::math::Vec6;
use vs_core::stack::Stack;

fn cases() -> Vec<Value> {
    let path = format!("{}/tests/data/visp_hybrid_secondary.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(path).expect("read")).expect("parse")
}

fn vec6(v: &Value) -> Vec6 {
    Vec6::from_column_slice(&nums(v))
}

fn max_diff(a: &Vec6, b: &Vec6) -> f64 {
    (a - b).amax()
}

#[test]
fn secondary_tasks_match_visp_with_the_sign_of_6_97() {
    let mut worst = 0.0f64;
    let cases = cases();
    assert_eq!(cases.len(), 12);
    for (n, c) in cases.iter().enumerate() {
        let mut stack = Stack::<4>::new();
        for p in c["points"].as_array().unwrap() {
            let p = nums(p);
            stack
                .push(&Point::new(p[0], p[1], p[2]).unwrap(), &Point::new(p[3], p[4], p[5]).unwrap(), Select::ALL)
                .unwrap();
        }
        let de2dt_visp = vec6(&c["de2dt"]);
        let e2 = vec6(&c["e2"]);
        for (projector, suffix) in [(Projector::Classic, "classic"), (Projector::VISP_LARGE, "large")] {
            let mut task =
                HybridTask::<4, 6>::new(Gain::constant(0.5).unwrap()).unwrap().with_projector(projector).unwrap();
            let v1 = task.step(&stack, &Secondary::None).unwrap();
            worst = worst.max(max_diff(&v1, &vec6(&c["v_primary"])));
            let velocity = task.secondary(&Secondary::Velocity(de2dt_visp)).unwrap();
            worst = worst.max(max_diff(&velocity, &vec6(&c[format!("secondary_{suffix}").as_str()])));
            let t = task.secondary(&Secondary::Task { e2, de2_dt: -de2dt_visp }).unwrap();
            let want = vec6(&c[format!("secondary_task_{suffix}").as_str()]);
            let d = max_diff(&t, &want);
            assert!(d < 1e-12, "case {n} {suffix}: |Δ| = {d:e}");
            // ViSP's sign taken literally would add −P de2dt: that is not ViSP's number.
            let literal = task.secondary(&Secondary::Task { e2, de2_dt: de2dt_visp }).unwrap();
            assert!(max_diff(&literal, &want) > 1e-3, "case {n} {suffix}: the sign is not tested");
            worst = worst.max(d);
        }
    }
    println!("hybrid secondary tasks vs ViSP: max |Δ| = {worst:.3e}");
    assert!(worst < 1e-12);
}

#[test]
fn hybrid_task_restored_from_its_parts() {
    let mut stack = Stack::<4>::new();
    stack.push(&Point::new(0.1, 0.2, 0.8).unwrap(), &Point::new(0.12, 0.18, 0.7).unwrap(), Select::ALL).unwrap();
    let mut task = HybridTask::<4, 6>::new(Gain::adaptive(2.0, 0.4, 5.0).unwrap())
        .unwrap()
        .with_projector(Projector::VISP_LARGE)
        .unwrap();
    let sec = Secondary::Velocity(Vec6::new(0.1, 0.0, 0.2, 0.0, 0.0, 0.1));
    task.step(&stack, &sec).unwrap();
    let (config, state) = (task.config(), task.state());
    let mut back = HybridTask::<4, 6>::from_parts(&config, &state).unwrap();
    assert_eq!(back.state(), state);
    assert_eq!(back.secondary(&sec).unwrap(), task.secondary(&sec).unwrap());
    assert_eq!(back.step(&stack, &sec).unwrap(), task.step(&stack, &sec).unwrap());

    let mut s = state.clone();
    s.projector[(2, 3)] = f64::NAN;
    assert!(matches!(
        HybridTask::<4, 6>::from_parts(&config, &s),
        Err(Error::NonFinite { input: "HybridState.projector", .. })
    ));
    let mut s = state.clone();
    s.rows = 5;
    assert!(matches!(
        HybridTask::<4, 6>::from_parts(&config, &s),
        Err(Error::CapacityExceeded { input: "HybridState.rows", .. })
    ));
    let mut s = state.clone();
    s.rank = 3;
    assert!(matches!(HybridTask::<4, 6>::from_parts(&config, &s), Err(Error::SizeMismatch { .. })));
    let mut s = state;
    s.switch = 2.0;
    assert!(matches!(
        HybridTask::<4, 6>::from_parts(&config, &s),
        Err(Error::OutOfRange { input: "HybridState.switch", .. })
    ));
    let mut c = config;
    c.projector = Projector::Large { e0: 0.5, e1: 0.1 };
    assert!(matches!(HybridTask::<4, 6>::from_config(&c), Err(Error::OutOfRange { input: "large projector e1", .. })));
    assert_eq!("large".parse::<Projector>().unwrap(), Projector::VISP_LARGE);
    assert_eq!(Projector::VISP_LARGE.name(), "large");
    assert!(matches!("big".parse::<Projector>(), Err(Error::UnknownName { input: "projector", .. })));
}

#[test]
fn joint_limits_restored_from_their_config() {
    let q_min = nalgebra::SVector::<f64, 3>::new(-1.0, -2.0, 0.0);
    let q_max = nalgebra::SVector::<f64, 3>::new(1.0, 2.0, 3.0);
    let limits = JointLimits::new(&q_min, &q_max).unwrap().with_thresholds(0.2, 0.5).unwrap();
    let config = limits.config();
    assert_eq!(JointLimits::from_config(&config).unwrap(), limits);
    let mut bad = config;
    bad.q_max[1] = -3.0;
    assert!(matches!(
        JointLimits::from_config(&bad),
        Err(Error::OutOfRange { input: "joint range q_max − q_min", .. })
    ));
    let mut bad = config;
    bad.rho = 0.7;
    assert!(matches!(JointLimits::from_config(&bad), Err(Error::OutOfRange { input: "joint-limit ρ (rho)", .. })));
}

#[cfg(feature = "serde")]
#[test]
fn hybrid_parts_survive_json() {
    let mut stack = Stack::<4>::new();
    stack.push(&Point::new(0.1, 0.2, 0.8).unwrap(), &Point::new(0.12, 0.18, 0.7).unwrap(), Select::ALL).unwrap();
    let mut task = HybridTask::<4, 6>::new(Gain::constant(0.5).unwrap()).unwrap();
    task.step(&stack, &Secondary::None).unwrap();
    let config: vs_core::hybrid::HybridConfig =
        serde_json::from_str(&serde_json::to_string(&task.config()).unwrap()).unwrap();
    let state: vs_core::hybrid::HybridState<6> =
        serde_json::from_str(&serde_json::to_string(&task.state()).unwrap()).unwrap();
    assert_eq!((config, &state), (task.config(), &task.state()));
}
