//! The hot path timed as a user's crate gets it: vs-core and vs-sim as path dependencies of this separate
//! cargo project, built with a plain `cargo build --release`. Each case runs `repeats` batches of `n` calls
//! and reports the median (and min) per call of the thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`, as ViSP's
//! `bench_ibvs.cpp` reports), so time the thread spends descheduled on a shared machine is not counted.
//!
//! The cases mirror the C++ references run beside it by `benches/compare.py`:
//! * `ibvs_step_{current,desired,mean}`: ViSP's `bench_ibvs` "step" — rebuild the 4 points from new
//!   `(x, y, Z)` (cycling through scenario A's 400-iteration trajectory, precomputed), stack them, compute `v`;
//! * `ibvs_law_{current,desired,mean}`: the law alone on a stack that is already filled;
//! * `panda_fk`, `panda_fk_jacobian_{tip,base}`: pinocchio's `bench_panda` on the same Panda URDF (7 joints to
//!   `panda_hand`), over 1024 random configurations within the limits: FK, FK + Jacobian (tip = `LOCAL`,
//!   base = `LOCAL_WORLD_ALIGNED`);
//! * `simulate_points_per_iteration`: scenario A's whole 400-iteration run, divided by 400;
//! * `render_640x480_bilinear`: ViSP's textured plane filling a 640 × 480 image, bilinear, one core.
//! * `convergence_map_iterations_per_s`: 1000 runs × 400 iterations on every core (wall time, a throughput).
//!
//! Usage: `vs-as-dependency [--quick] [--json OUT]`. Prints one line per case: name, median, min (ns).

use nalgebra::{Matrix6xX, Point3, Vector3};
use std::hint::black_box;
use std::time::Instant;
use vs_core::features::{Select, point::Point};
use vs_core::gain::Gain;
use vs_core::law::{InteractionSource, Servo};
use vs_core::math::Pose;
use vs_core::se3::exp_se3;
use vs_core::stack::Stack;
use vs_sim::batch::{Progress, convergence_map};
use vs_sim::camera::Camera;
use vs_sim::render::{Interpolation, RenderOptions, Renderer, Target, TexturedPlane};
use vs_sim::robot::{JacobianFrame, Robot};
use vs_sim::scenario::{self, SQUARE};
use vs_sim::simulator::{Config, simulate_points};

/// The thread's CPU time in nanoseconds.
fn thread_cpu_ns() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec through a valid pointer; CLOCK_THREAD_CPUTIME_ID exists on Linux.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    ts.tv_sec as f64 * 1e9 + ts.tv_nsec as f64
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

struct Timing {
    name: String,
    median: f64,
    min: f64,
    unit: &'static str,
}

/// `--only PREFIX`: the one case to run (for `valgrind --tool=callgrind`).
static ONLY: std::sync::OnceLock<Option<String>> = std::sync::OnceLock::new();

fn wanted(name: &str) -> bool {
    ONLY.get().and_then(|o| o.as_ref()).is_none_or(|o| name.starts_with(o.as_str()))
}

/// Median and min per call (CPU ns) of `repeats` batches of `n` calls of `f(i)`, after a warm-up batch;
/// `None` for a case that `--only` leaves out.
fn time_calls(name: &str, n: usize, repeats: usize, mut f: impl FnMut(usize)) -> Option<Timing> {
    if !wanted(name) {
        return None;
    }
    for i in 0..n / 4 {
        f(i);
    }
    let mut per_call = Vec::with_capacity(repeats);
    let mut i = 0usize;
    for _ in 0..repeats {
        let t0 = thread_cpu_ns();
        for _ in 0..n {
            f(i);
            i = i.wrapping_add(1);
        }
        per_call.push((thread_cpu_ns() - t0) / n as f64);
    }
    let min = per_call.iter().copied().fold(f64::INFINITY, f64::min);
    Some(Timing { name: name.to_owned(), median: median(per_call), min, unit: "ns" })
}

fn project(c_from_o: &Pose, p: &[f64; 3]) -> [f64; 3] {
    let q = c_from_o * Point3::new(p[0], p[1], p[2]);
    [q.x / q.z, q.y / q.z, q.z]
}

/// Scenario A's IBVS(current) trajectory: per iteration, `(x, y, Z)` of the 4 points (as ViSP's bench).
fn trajectory() -> (Vec<[[f64; 3]; 4]>, [Point; 4]) {
    let (mut c_from_o, cd_from_o) = scenario::poses_a();
    let desired = SQUARE.map(|p| {
        let [x, y, z] = project(&cd_from_o, &p);
        Point::new(x, y, z).expect("the desired points are in front")
    });
    let mut servo = Servo::<8>::new(Gain::constant(scenario::GAIN).expect("gain"), InteractionSource::Current);
    let mut stack = Stack::<8>::new();
    let mut points = Vec::new();
    for _ in 0..scenario::ITERATIONS {
        let pts = SQUARE.map(|p| project(&c_from_o, &p));
        fill(&mut stack, &pts, &desired);
        points.push(pts);
        let v = servo.step(&stack).expect("scenario A steps");
        c_from_o = exp_se3(&v, scenario::DT).inverse() * c_from_o;
    }
    (points, desired)
}

/// The user's side of one iteration: 4 points from `(x, y, Z)`, stacked with their desired values.
#[inline(never)]
fn fill(stack: &mut Stack<8>, pts: &[[f64; 3]; 4], desired: &[Point; 4]) {
    stack.clear();
    for (p, pd) in pts.iter().zip(desired) {
        stack.push(&Point::new(p[0], p[1], p[2]).expect("in front"), pd, Select::ALL).expect("fits");
    }
}

/// 1024 configurations uniform within the joint limits (xorshift64*, fixed seed).
fn configurations(robot: &Robot) -> Vec<Vec<f64>> {
    let mut state = 0x9E37_79B9_7F4A_7C15_u64;
    let mut uniform = move || {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..1024)
        .map(|_| {
            robot
                .joints()
                .iter()
                .map(|j| {
                    let (lo, hi) = j.position_limits().map_or((-3.0, 3.0), |l| (l.lower, l.upper));
                    lo + (hi - lo) * uniform()
                })
                .collect()
        })
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let quick = args.iter().any(|a| a == "--quick");
    let json = args.iter().position(|a| a == "--json").and_then(|i| args.get(i + 1)).cloned();
    let only = args.iter().position(|a| a == "--only").and_then(|i| args.get(i + 1)).cloned();
    let (n, repeats) = match (quick, &only) {
        (_, Some(_)) => (2_000, 3),
        (true, None) => (20_000, 7),
        (false, None) => (200_000, 21),
    };
    ONLY.set(only).expect("set once");
    let mut out: Vec<Timing> = Vec::new();
    let mut report = |t: Option<Timing>| {
        if let Some(t) = t {
            println!("{:40} median {:10.1} {}  min {:10.1}", t.name, t.median, t.unit, t.min);
            out.push(t);
        }
    };

    // 4-point IBVS, as ViSP's bench_ibvs.
    let (traj, desired) = trajectory();
    let gain = Gain::constant(scenario::GAIN).expect("gain");
    for source in [InteractionSource::Current, InteractionSource::Desired, InteractionSource::Mean] {
        let mut servo = Servo::<8>::new(gain, source);
        let mut stack = Stack::<8>::new();
        report(time_calls(&format!("ibvs_step_{}", source.name()), n, repeats, |i| {
            fill(&mut stack, black_box(&traj[i % traj.len()]), &desired);
            black_box(servo.step(&stack).expect("steps"));
        }));
        let stacks: Vec<Stack<8>> = traj
            .iter()
            .map(|pts| {
                let mut s = Stack::<8>::new();
                fill(&mut s, pts, &desired);
                s
            })
            .collect();
        let mut servo = Servo::<8>::new(gain, source);
        report(time_calls(&format!("ibvs_law_{}", source.name()), n, repeats, |i| {
            black_box(servo.step(black_box(&stacks[i % stacks.len()])).expect("steps"));
        }));
    }

    // Panda FK and FK + Jacobian, pinocchio's bench_panda.
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../crates/vs-sim/tests/data/kinematics/urdf/panda.urdf");
    let panda = Robot::from_urdf_file(urdf, "panda_link0", "panda_hand").expect("the Panda URDF");
    let qs = configurations(&panda);
    report(time_calls("panda_fk", n, repeats, |i| {
        black_box(panda.fkine(black_box(&qs[i & 1023])).expect("fk"));
    }));
    let mut j = nalgebra::SMatrix::<f64, 6, 7>::zeros();
    for (name, frame) in
        [("panda_fk_jacobian_tip", JacobianFrame::Tip), ("panda_fk_jacobian_base", JacobianFrame::Base)]
    {
        report(time_calls(name, n, repeats, |i| {
            black_box(panda.jacobian_into(black_box(&qs[i & 1023]), frame, &mut j).expect("jacobian"));
        }));
    }
    let mut jd = Matrix6xX::zeros(7);
    report(time_calls("panda_fk_jacobian_tip_dynamic", n, repeats, |i| {
        black_box(panda.jacobian_into(black_box(&qs[i & 1023]), JacobianFrame::Tip, &mut jd).expect("jacobian"));
    }));

    // The free-flying loop, per iteration.
    let (c0, cd) = scenario::poses_a();
    let pts = scenario::square();
    let cfg = Config::default();
    let t = time_calls("simulate_points_per_iteration", n / 1000 + 1, repeats, |_| {
        black_box(simulate_points(&pts, black_box(&c0), &cd, &cfg).expect("runs"));
    });
    report(t.map(|t| Timing { median: t.median / cfg.iterations as f64, min: t.min / cfg.iterations as f64, ..t }));

    // The renderer: a 640 × 480 bilinear render of ViSP's textured plane filling the image, one core.
    let texture = vs_sim::image::read(concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/visp_images/texture.pgm"))
        .expect("texture");
    let corners =
        [Vector3::new(-0.2, -0.2, 0.0), Vector3::new(0.2, -0.2, 0.0), Vector3::new(0.2, 0.2, 0.0), Vector3::new(-0.2, 0.2, 0.0)];
    let plane = TexturedPlane::new(texture, corners, Interpolation::Bilinear).expect("plane");
    let targets = [Target::from(plane)];
    let cam = Camera::new(800.0, 800.0, 320.0, 240.0, 640, 480).expect("camera");
    let c_from_o = Pose::new(Vector3::new(0.01, -0.02, 0.3), Vector3::new(0.05, -0.03, 0.1));
    let mut renderer = Renderer::new(cam, RenderOptions { parallel: false, ..RenderOptions::VISP }).expect("renderer");
    let mut image = vec![0u8; 640 * 480];
    report(time_calls("render_640x480_bilinear", n / 2000 + 1, repeats, |_| {
        renderer.render(black_box(&targets), &c_from_o, &mut image).expect("render");
    }));

    // The batch engine: iterations per second on every core (wall clock).
    let initial: Vec<Pose> = (0..1000)
        .map(|i| {
            let (a, b) = ((i % 40) as f64 * 9.0 - 180.0, (i / 40) as f64 * 2.5);
            Pose::new(Vector3::new(0.05, -0.05, 0.9), Vector3::new(b.to_radians(), 0.0, a.to_radians()))
        })
        .collect();
    let mut rates = Vec::new();
    for _ in 0..if !wanted("convergence_map") {
        0
    } else if quick {
        3
    } else {
        7
    } {
        let t0 = Instant::now();
        let _ = black_box(convergence_map(&pts, &initial, &cd, &cfg, 0.0, &Progress::new()));
        rates.push((initial.len() * cfg.iterations) as f64 / t0.elapsed().as_secs_f64());
    }
    if !rates.is_empty() {
        let max = rates.iter().copied().fold(0.0, f64::max);
        report(Some(Timing {
            name: "convergence_map_iterations_per_s".into(),
            median: median(rates),
            min: max,
            unit: "/s",
        }));
    }

    if let Some(path) = json {
        let body: Vec<String> = out
            .iter()
            .map(|t| {
                format!("  \"{}\": {{\"median\": {}, \"min\": {}, \"unit\": \"{}\"}}", t.name, t.median, t.min, t.unit)
            })
            .collect();
        std::fs::write(&path, format!("{{\n{}\n}}\n", body.join(",\n"))).expect("writes the JSON");
    }
}
