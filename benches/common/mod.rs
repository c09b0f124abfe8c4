//! Inputs shared by the benches (`mod common;`): scenario A's IBVS trajectory, precomputed as ViSP's
//! `bench_ibvs.cpp` does, and the stack filling of one 4-point iteration.
#![allow(dead_code)] // each bench uses its own subset

use visual_servoing::vs_core::features::{Select, point::Point};
use visual_servoing::vs_core::gain::Gain;
use visual_servoing::vs_core::law::{InteractionSource, Servo};
use visual_servoing::vs_core::math::Pose;
use visual_servoing::vs_core::se3::exp_se3;
use visual_servoing::vs_core::stack::Stack;
use visual_servoing::vs_sim::scenario::{self, SQUARE};

/// `(x, y, Z)` of the object point `p` seen from `c_from_o`.
pub fn project(c_from_o: &Pose, p: &[f64; 3]) -> [f64; 3] {
    let q = c_from_o * nalgebra::Point3::new(p[0], p[1], p[2]);
    [q.x / q.z, q.y / q.z, q.z]
}

/// Scenario A's IBVS(current) trajectory, one entry per iteration.
pub struct Trajectory {
    /// Per iteration, `(x, y, Z)` of the 4 points.
    pub points: Vec<[[f64; 3]; 4]>,
    /// The desired points.
    pub desired: [Point; 4],
    /// Per iteration, `cMo`.
    pub poses: Vec<Pose>,
    /// `c*Mo`.
    pub cd_from_o: Pose,
}

/// Runs scenario A's IBVS with the current interaction for the scenario's iterations.
pub fn trajectory() -> Trajectory {
    let (mut c_from_o, cd_from_o) = scenario::poses_a();
    let desired = SQUARE.map(|p| {
        let [x, y, z] = project(&cd_from_o, &p);
        Point::new(x, y, z).unwrap()
    });
    let mut servo = Servo::<8>::new(Gain::constant(scenario::GAIN).unwrap(), InteractionSource::Current);
    let mut stack = Stack::<8>::new();
    let (mut points, mut poses) = (Vec::new(), Vec::new());
    for _ in 0..scenario::ITERATIONS {
        let pts = SQUARE.map(|p| project(&c_from_o, &p));
        fill(&mut stack, &pts, &desired);
        points.push(pts);
        poses.push(c_from_o);
        let v = servo.step(&stack).unwrap();
        c_from_o = exp_se3(&v, scenario::DT).inverse() * c_from_o;
    }
    Trajectory { points, desired, poses, cd_from_o }
}

/// Refills `stack` with the 4 points `pts` and their desired values.
pub fn fill(stack: &mut Stack<8>, pts: &[[f64; 3]; 4], desired: &[Point; 4]) {
    stack.clear();
    for (p, pd) in pts.iter().zip(desired) {
        stack.push(&Point::new(p[0], p[1], p[2]).unwrap(), pd, Select::ALL).unwrap();
    }
}
