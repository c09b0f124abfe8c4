//! Runs pinned bit for bit: scenario A and its variants through every path of the free flyer (the
//! image-based loop on points and on other models, the position-based and 2½-D laws, noise, calibration
//! errors, distortion, a moving target, a scene that is checked but hides nothing, the continuous
//! integration, the early stop), the batches and the robot loop. Each record is folded into a 64-bit
//! FNV-1a of its bits; a few values are also pinned as numbers, so that a change shows where it starts.
//!
//! A change of these values is a change of the results: a faster loop must leave them as they are.
//! Re-pinned by issue 10's law (`LᵀL` accumulated row by row and solved by the block factors): the
//! image-based and position-based runs moved in their last bits (the desired-L̂ run when the matrix API
//! took the same row-by-row Gram) (|Δv| ≤ 1e-12 relative, within the normal
//! equations' ε κ²; ViSP's runs still agree to 1e-13), the loop's own changes left every bit as it was; the robot loop moved with issue 10's kinematics (one
//! pass from the tip, a table sincos within 1 ulp: poses and Jacobians still equal pinocchio's to 1e-15).

use nalgebra::Vector3;
use std::sync::Arc;
use vs_core::hybrid::Projector;
use vs_core::intrinsics::Intrinsics;
use vs_core::law::InteractionSource;
use vs_core::math::{Pose, Vec3, Vec6};
use vs_sim::Robot;
use vs_sim::batch::{CalibrationStudy, Outcome, Progress, calibration_study, convergence_map};
use vs_sim::camera::{Camera, PixelNoise};
use vs_sim::feature_model::{EllipseModel, Mixed, PolygonLines, PolygonMoments};
use vs_sim::robot_loop::{Goal, RobotConfig, Setup, simulate_robot};
use vs_sim::scenario::{self, square};
use vs_sim::scene::{Scene, Shape};
use vs_sim::simulator::{
    Config, ControllerModel, Integration, Law, Occlusion, Run, SecondaryTask, Status, simulate, simulate_points,
};

/// FNV-1a over 64-bit words.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn f64s<'a>(&mut self, xs: impl IntoIterator<Item = &'a f64>) {
        for x in xs {
            self.word(x.to_bits());
        }
    }
    fn usize(&mut self, n: usize) {
        self.word(n as u64);
    }
    fn bools(&mut self, bs: &[bool]) {
        self.usize(bs.len());
        for &b in bs {
            self.word(u64::from(b));
        }
    }
    fn pose(&mut self, p: &Pose) {
        self.f64s(p.rotation.matrix().iter());
        self.f64s(p.translation.vector.iter());
    }
    fn text(&mut self, s: &str) {
        self.usize(s.len());
        for b in s.bytes() {
            self.word(u64::from(b));
        }
    }
}

/// Every recorded bit of a run.
fn run_hash(r: &Run) -> u64 {
    let mut h = Fnv::new();
    h.usize(r.dim);
    for v in [&r.features, &r.desired, &r.errors] {
        h.usize(v.len());
        h.f64s(v);
    }
    for v in [&r.velocities, &r.primary] {
        h.usize(v.len());
        v.iter().for_each(|x| h.f64s(x.iter()));
    }
    h.usize(r.poses.len());
    r.poses.iter().for_each(|p| h.pose(p));
    h.bools(&r.visible);
    h.usize(r.diagnostics.len());
    for d in &r.diagnostics {
        h.word(d.iteration);
        h.usize(d.rows);
        h.f64s(&[d.error_norm, d.task_error_norm, d.gain, d.condition, d.c_condition, d.range_fraction]);
        h.f64s(&[d.velocity_scale]);
        h.text(&format!("{:?}", d.method));
        h.usize(d.rank);
        h.usize(d.c_rank);
        h.bools(&[d.condition_is_bound, d.near_kernel, d.singular_values.is_some()]);
        h.f64s(d.singular_values.iter().flatten());
    }
    h.pose(&r.final_pose);
    h.text(&r.status.describe());
    h.0
}

/// Every bit of a batch's outcomes.
fn outcomes_hash(out: &[Option<Outcome>]) -> u64 {
    let mut h = Fnv::new();
    for o in out {
        match o {
            None => h.text("skipped"),
            Some(o) => {
                h.bools(&[o.converged]);
                h.usize(o.iterations.map_or(usize::MAX, |k| k));
                h.f64s(&[o.final_error, o.final_translation_error]);
                h.text(&o.status.describe());
                h.usize(o.steps);
            }
        }
    }
    h.0
}

/// The pinned free-flyer runs, by name.
fn free_flyer_runs() -> Vec<(&'static str, Run)> {
    let (c, cd) = scenario::poses_a();
    let pts = square();
    let base = Config::default();
    let points = |cfg: Config| simulate_points(&pts, &c, &cd, &cfg).unwrap();
    let mut scene = Scene::new();
    // A ball behind the object plane: every iteration asks the scene, nothing is hidden.
    scene.add_obstacle("ball", Shape::Ball { radius: 0.05 }, &Pose::translation(0.0, 0.0, 0.3)).unwrap();
    let occlusion = Some(Occlusion(Arc::new(scene)));
    let trapezoid =
        [Vec3::new(-0.1, -0.1, 0.0), Vec3::new(0.12, -0.08, 0.0), Vec3::new(0.1, 0.1, 0.0), Vec3::new(-0.06, 0.1, 0.0)];
    let mut mixed = Mixed::new();
    mixed.push(PolygonLines::new(&pts).unwrap());
    mixed.push(PolygonMoments::new(&trapezoid).unwrap());
    let mut sphere = EllipseModel::sphere(&Vec3::zeros(), 0.1).unwrap();
    let hybrid = Config {
        secondary: Some(SecondaryTask {
            velocity: Vec6::new(0.2, 0.0, 0.0, 0.0, 0.0, 0.0),
            projector: Projector::Classic,
        }),
        ..base.clone()
    };
    vec![
        ("ibvs current", points(base.clone())),
        ("ibvs desired", points(Config { interaction: InteractionSource::Desired, ..base.clone() })),
        ("ibvs mean", points(Config { interaction: InteractionSource::Mean, ..base.clone() })),
        (
            "ibvs noise quantized",
            points(Config { noise: PixelNoise { sigma: 0.7, quantize: true }, seed: 11, ..base.clone() }),
        ),
        (
            "ibvs calibration errors",
            points(Config {
                model: ControllerModel {
                    intrinsics: Some(Intrinsics::new(760.0, 830.0, 331.0, 228.0).unwrap()),
                    depth_scale: 1.3,
                },
                ..base.clone()
            }),
        ),
        (
            "ibvs distortion",
            points(Config { camera: Camera::scenario().with_distortion(-0.2, 0.2).unwrap(), ..base.clone() }),
        ),
        (
            "ibvs moving target",
            points(Config { target_twist: Some(Vec6::new(0.01, 0.0, -0.005, 0.0, 0.02, 0.0)), ..base.clone() }),
        ),
        ("ibvs scene", points(Config { occlusion: occlusion.clone(), iterations: 60, ..base.clone() })),
        ("ibvs stop", points(Config { stop_error: Some(1e-3), ..base.clone() })),
        (
            "ibvs continuous",
            points(Config { integration: Integration::Continuous { substeps: 2 }, iterations: 100, ..base.clone() }),
        ),
        ("pbvs_cdtc", points(Config { law: Law::PbvsCdTc, ..base.clone() })),
        ("pbvs_cto", points(Config { law: Law::PbvsCTo, ..base.clone() })),
        (
            "2.5d",
            points(Config { law: Law::TwoHalfD, noise: PixelNoise { sigma: 0.3, quantize: false }, ..base.clone() }),
        ),
        ("2.5d_second", points(Config { law: Law::TwoHalfDSecond, ..base.clone() })),
        ("mixed lines moments", simulate(&mut mixed, &c, &cd, &Config { iterations: 150, ..base.clone() }).unwrap()),
        (
            "sphere hybrid",
            simulate(&mut sphere, &Pose::translation(0.15, -0.1, 1.3), &Pose::translation(0.0, 0.0, 1.0), &hybrid)
                .unwrap(),
        ),
    ]
}

#[test]
fn the_free_flyer_runs_are_pinned() {
    let expected: [(&str, u64, usize); 16] = [
        ("ibvs current", 0x9a2c_4d86_fc2d_e564, 400),
        ("ibvs desired", 0x8e6e_b484_39af_b3c2, 400),
        ("ibvs mean", 0x1520_d401_d4f9_6a46, 400),
        ("ibvs noise quantized", 0x5aad_5a99_238a_9ebb, 400),
        ("ibvs calibration errors", 0x751b_b5df_7645_631b, 400),
        ("ibvs distortion", 0x85c8_8669_9400_cd6c, 400),
        ("ibvs moving target", 0x63b1_9a82_3d6e_7318, 400),
        ("ibvs scene", 0xadd2_a9b1_be1d_2d2c, 60),
        ("ibvs stop", 0x8b0b_7cf1_be3c_94b3, 315),
        ("ibvs continuous", 0xaeac_f4f0_117a_b3cb, 100),
        ("pbvs_cdtc", 0x4a07_b3f2_7a4c_e4ae, 400),
        ("pbvs_cto", 0x7571_9f76_4b87_c341, 400),
        ("2.5d", 0xbd0c_7c2f_17ed_a955, 400),
        ("2.5d_second", 0xd36a_70ec_18de_e9a5, 400),
        ("mixed lines moments", 0x7cd4_5f9c_924f_aa97, 150),
        ("sphere hybrid", 0x2f19_ca51_a13c_fc0f, 400),
    ];
    let runs = free_flyer_runs();
    let got: Vec<(&str, u64, usize)> = runs.iter().map(|(name, r)| (*name, run_hash(r), r.len())).collect();
    assert_eq!(got, expected);
}

#[test]
fn scenario_a_values_are_pinned() {
    let (c, cd) = scenario::poses_a();
    let run = simulate_points(&square(), &c, &cd, &Config::default()).unwrap();
    assert_eq!(run.status, Status::Completed);
    assert_eq!(run.len(), 400);
    let bits = |xs: &[f64]| xs.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    // v(0) ≈ (−0.00941, 0.354, 0.0413, 0.317, −0.129, 0.889); the final camera centre ≈ (0, 0, 0.5001).
    let v0 = [
        0xbf83436c936235d4,
        0x3fd6a2348d86b7f8,
        0x3fa523125e575d41,
        0x3fd45130cf0cdeb8,
        0xbfc089b19789d550,
        0x3fec7473b7f092bc,
    ];
    let v100 = [
        0xbf833f79fc0106d6,
        0x3f9bd56b4bee11ed,
        0x3f9ecaa0aaf83c89,
        0x3fac1ba6b6837817,
        0x3f8300c64d30b130,
        0x3fa04b361aeb1c33,
    ];
    let e399 = [
        0x3f02833688e49000,
        0xbee3228671c2c000,
        0xbf08b2c822695000,
        0x3f03fbcf364d5000,
        0xbf1cca237b21a000,
        0xbf0f1eb6c951a000,
        0x3eca2ecebf8c0000,
        0xbf1c0e5a2f5d4800,
    ];
    let t = [0xbeee8ff2d67eb6e2, 0xbeeb75c6e3d68d31, 0x3fe000faffe11b97];
    assert_eq!(bits(run.velocities[0].as_slice()), v0);
    assert_eq!(bits(run.velocities[100].as_slice()), v100);
    assert_eq!(bits(&run.errors[399 * 8..]), e399);
    assert_eq!(bits(run.final_pose.translation.vector.as_slice()), t);
}

#[test]
fn the_batches_are_pinned() {
    let (c, cd) = scenario::poses_a();
    let initial: Vec<Pose> = (0..24)
        .map(|i| {
            let (a, b) = ((i % 6) as f64 * 60.0 - 180.0, (i / 6) as f64 * 10.0);
            Pose::new(Vector3::new(0.05, -0.05, 0.9), Vector3::new(b.to_radians(), 0.0, a.to_radians()))
        })
        .collect();
    let cfg = Config { noise: PixelNoise { sigma: 0.2, quantize: false }, seed: 5, ..Config::default() };
    let map = convergence_map(&square(), &initial, &cd, &cfg, 1e-3, &Progress::new()).unwrap();
    let full = convergence_map(&square(), &initial, &cd, &Config::default(), 0.0, &Progress::new()).unwrap();
    let study = CalibrationStudy { runs: 16, tol: 1e-3, focal: 0.1, principal_point: 20.0, depth: 0.3 };
    let cal = calibration_study(&square(), &c, &cd, &Config { seed: 3, ..Config::default() }, &study, &Progress::new())
        .unwrap();
    let got = [outcomes_hash(&map), outcomes_hash(&full), outcomes_hash(&cal)];
    assert_eq!(got, [0x12be_1230_1a29_deca, 0x70d9_567e_2b20_1a70, 0xc87a_c087_240c_c64f]);
}

#[test]
fn the_robot_loop_is_pinned() {
    let ur = Robot::ur5e_like().unwrap();
    let q_star = [0.3, -1.4, 1.6, -1.8, -1.57, 0.2];
    let f_from_o = ur.fkine(&q_star).unwrap() * Pose::translation(0.0, 0.0, 0.5);
    let setup = Setup::EyeInHand { e_from_c: Pose::identity(), f_from_o };
    let q0 = [0.45, -1.25, 1.45, -1.65, -1.4, 0.5];
    let cfg = RobotConfig { noise: PixelNoise { sigma: 0.3, quantize: false }, seed: 2, ..RobotConfig::default() };
    let run = simulate_robot(&ur, &setup, &square(), &q0, &Goal::Joints(q_star.to_vec()), &cfg).unwrap();
    let mut h = Fnv::new();
    for v in [&run.q, &run.qdot, &run.features, &run.desired, &run.errors, &run.lambda, &run.final_q] {
        h.usize(v.len());
        h.f64s(v);
    }
    run.c_from_o.iter().for_each(|p| h.pose(p));
    h.bools(&run.visible);
    h.bools(&run.clamped);
    run.rank.iter().for_each(|&r| h.usize(r));
    h.text(&run.status.describe());
    assert_eq!((h.0, run.len()), (0x76d5_fc2c_2932_c965, 400));
}
