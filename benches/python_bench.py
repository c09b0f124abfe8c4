"""Per-call cost of the Python API (medians of timeit repeats; no assertions: compare within one run).

    .venv/bin/python benches/python_bench.py [--quick]

- ``vs.interaction.point(x, y, Z)`` (aim ≤ 1.5 µs);
- one 4-point IBVS control iteration ``Servo.step_points`` (aim ≤ 3 µs), and the general
  ``Servo.step(s, s*, L, L*)`` with the same 8 rows;
- ``Robot.jacobian`` of the UR5e-like and Panda-like arms;
- ``simulate_points`` per iteration (scenario A, 400 iterations) against the Rust loop alone, estimated in
  the same run as ``(T(400) − T(1)) / 399`` (the fixed cost of the call — conversions, the ``Result`` —
  cancels out), and the per-iteration cost of ``simulate_batch``;
- the criterion medians of the Rust benches of this checkout, when ``cargo bench`` has been run.
"""

from __future__ import annotations

import argparse
import json
import timeit
from pathlib import Path
from typing import Callable, Optional

import numpy as np

import visual_servoing as vs
from visual_servoing.simulation import scenario_a, square


def median_us(fn: Callable[[], object], number: int, repeat: int) -> float:
    times = timeit.repeat(fn, number=number, repeat=repeat)
    return float(np.median(times)) / number * 1e6


def criterion_median_us(name: str) -> Optional[float]:
    """The median of a criterion benchmark of this checkout, if it was run (target/criterion)."""
    root = Path(__file__).resolve().parents[1] / "target" / "criterion" / name / "new" / "estimates.json"
    try:
        return json.loads(root.read_text())["median"]["point_estimate"] / 1000.0
    except (OSError, KeyError, ValueError):
        return None


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer repeats")
    args = ap.parse_args()
    repeat = 5 if args.quick else 15
    rows = []

    def report(name: str, us: float, note: str = "") -> None:
        rows.append((name, us, note))
        print(f"{name:58s} {us:10.3f} µs  {note}")

    # interaction.point
    point = vs.interaction.point
    report("interaction.point(x, y, Z)", median_us(lambda: point(0.1, -0.2, 0.5), 20000, repeat), "aim ≤ 1.5 µs")
    line = vs.interaction.line
    report("interaction.line(ρ, θ, A, B, C)", median_us(lambda: line(0.1, 0.3, 0.0, 0.0, 2.0), 20000, repeat))

    # one 4-point control iteration
    cMo, cdMo = scenario_a()
    P = square()

    def xyz(M: np.ndarray) -> np.ndarray:
        X = P @ M[:3, :3].T + M[:3, 3]
        return np.column_stack([X[:, :2] / X[:, 2:], X[:, 2]])

    cur, des = xyz(cMo), xyz(cdMo)
    for interaction in ("current", "desired", "mean"):
        servo = vs.Servo(0.5, interaction)
        step_points = servo.step_points
        report(
            f"Servo.step_points, 4 points, {interaction}",
            median_us(lambda: step_points(cur, des), 20000, repeat),
            "aim ≤ 3 µs" if interaction == "current" else "",
        )
    Ls = np.vstack([vs.interaction.point(*p) for p in cur])
    Lss = np.vstack([vs.interaction.point(*p) for p in des])
    s, ss = cur[:, :2].ravel(), des[:, :2].ravel()
    servo = vs.Servo(0.5, "current")
    step = servo.step
    report("Servo.step(s, s*, L, L*), 8 rows", median_us(lambda: step(s, ss, Ls, Lss), 20000, repeat))
    full = vs.Servo(0.5, "current")

    def full_iteration() -> np.ndarray:  # features from a pose, the law, the SE(3) step — all from Python
        v = full.step_points(xyz(cMo), des)
        return np.linalg.inv(vs.exp_se3(v, 0.04)) @ cMo

    report("4-point iteration incl. numpy projection and exp/inv", median_us(full_iteration, 2000, repeat))

    # Robot.jacobian
    for robot, q in (
        (vs.Robot.ur5e_like(), np.array([0.0, -1.2, 1.4, -1.7, -1.57, 0.3])),
        (vs.Robot.panda_like(), np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.6, 0.7])),
    ):
        jac, fk = robot.jacobian, robot.fkine
        report(f"Robot.jacobian(q, 'base'), {robot.name} ({robot.dof} dof)", median_us(lambda: jac(q, "base"), 20000, repeat))
        report(f"Robot.jacobian(q, 'tip'), {robot.name}", median_us(lambda: jac(q, "tip"), 20000, repeat))
        report(f"Robot.fkine(q), {robot.name}", median_us(lambda: fk(q), 20000, repeat))

    # simulate_points per iteration
    for law, interaction in (("ibvs", "current"), ("ibvs", "desired"), ("pbvs_cdtc", "current"), ("2.5d", "current")):
        us = median_us(lambda: vs.simulate_points(P, cMo, cdMo, law, interaction), 20, repeat) / 400
        report(f"simulate_points per iteration ({law}, {interaction})", us)
    one = median_us(lambda: vs.simulate_points(P, cMo, cdMo, "ibvs", iterations=1), 2000, repeat)
    report("simulate_points fixed cost (1 iteration)", one, "conversion + Result")
    t400 = median_us(lambda: vs.simulate_points(P, cMo, cdMo, "ibvs"), 20, repeat)
    rust_it = (t400 - one) / 399
    report("  Rust loop alone per iteration (ibvs, current), estimated", rust_it,
           f"Python/Rust per iteration = {t400 / 400 / rust_it:.3f}")
    runs = [dict(points=P, cMo=cMo, cdMo=cdMo, law="ibvs") for _ in range(64)]
    for workers in (1, 2):
        us = median_us(lambda: vs.simulate_batch(runs, workers=workers, progress=False), 1, max(3, repeat // 3))
        report(f"simulate_batch, 64 runs × 400 iterations, {workers} worker(s), per iteration", us / (64 * 400))

    initial = np.repeat(cMo[None], 256, axis=0)
    us = median_us(lambda: vs.convergence_map(P, initial, cdMo, "ibvs", tol=0.0, progress=False), 1, max(3, repeat // 3))
    report("convergence_map (Rust batch, rayon), 256 runs × 400 iterations, per iteration", us / (256 * 400),
           "all cores")

    rust = {
        "ibvs current": criterion_median_us("ibvs 4 points_current_ 4 points + Stack_8_ + v"),
        "ibvs desired": criterion_median_us("ibvs 4 points_desired_ 4 points + Stack_8_ + v"),
        "panda jacobian (base)": criterion_median_us("panda_like_fkine + jacobian (base frame)"),
        "ur5e jacobian (tip)": criterion_median_us("ur5e_like_fkine + jacobian (tip frame)"),
    }
    known = {k: v for k, v in rust.items() if v is not None}
    if known:
        print("\nRust (criterion, target/criterion of this checkout):")
        for k, v in known.items():
            print(f"  {k:56s} {v:10.3f} µs")


if __name__ == "__main__":
    main()
