"""Memory of the stateful objects (laws, tracking and estimation): for each class, N updates (default
300 000), then the size of ``pickle.dumps(obj)`` and the growth of the process's resident set (``VmRSS`` of
/proc/self/status, or the peak of ``resource.getrusage`` elsewhere) over the updates. Since the objects are
their (configuration, state) parts, both must stay a few kB whatever N.

    .venv/bin/python benches/state_memory.py [--updates N]
"""

from __future__ import annotations

import argparse
import gc
import pickle
import resource
import sys
from pathlib import Path
from typing import Callable, Tuple

import numpy as np

import visual_servoing as vs


def rss_kb() -> int:
    status = Path("/proc/self/status")
    if status.exists():
        for line in status.read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak // 1024 if sys.platform == "darwin" else peak


def cases(rng: np.random.Generator) -> list[Tuple[str, Callable[[], object], Callable[[object, int], object]]]:
    e = rng.standard_normal((64, 6))
    v = 1e-2 * rng.standard_normal((64, 6))
    x0 = 0.2 * rng.standard_normal((64, 4, 2))
    L0 = rng.standard_normal((8, 6))
    dt = 0.04
    square = vs.scenario.square()
    cMo, cdMo = vs.scenario.poses_a()
    # 64 slightly different poses around scenario A's start, and the square seen from them (x, y, Z rows)
    poses = [cMo @ vs.exp_se3(0.05 * rng.standard_normal(6)) for _ in range(64)]

    def seen(M):
        X = square @ M[:3, :3].T + M[:3, 3]
        return np.column_stack([X[:, :2] / X[:, 2:], X[:, 2]])

    current = [seen(M) for M in poses]
    desired = seen(cdMo)
    s5 = 0.01 * rng.standard_normal((64, 5))
    J5 = rng.standard_normal((5, 6))
    sec = vs.Secondary.velocity([0.2, 0, 0, 0, 0, 0])
    return [
        ("Servo (desired)", lambda: vs.Servo(0.5, "desired"), lambda o, k: o.step_points(current[k % 64], desired)),
        ("Servo (sequenced)", lambda: vs.Servo(0.5, "mean", mu=4.0),
         lambda o, k: o.step_points(current[k % 64], desired, t=dt * (k % 100))),
        ("HybridTask", lambda: vs.HybridTask(0.5), lambda o, k: o.step(s5[k % 64], J5, sec)),
        ("PBVS", lambda: vs.PBVS("cdtc", 0.5), lambda o, k: o.step(poses[k % 64], cdMo)),
        ("TwoHalfD", lambda: vs.TwoHalfD(0.5), lambda o, k: o.step(poses[k % 64], cdMo)),
        ("Integrator", lambda: vs.Integrator(0.01), lambda o, k: o.update(e[k % 64])),
        ("RateEstimator", vs.RateEstimator, lambda o, k: o.update(e[k % 64], v[k % 64], dt)),
        ("KalmanFilter", lambda: vs.KalmanFilter("acceleration"), lambda o, k: o.update(e[k % 64], dt)),
        ("Tracker", vs.Tracker, lambda o, k: o.update(e[k % 64], v[k % 64], dt)),
        (
            "OnlineInteraction",
            lambda: vs.OnlineInteraction(L0, "rls", forgetting=0.99),
            lambda o, k: o.update(L0 @ v[k % 64], v[k % 64]),
        ),
        (
            "DepthEstimator",
            lambda: vs.DepthEstimator(np.full(4, 0.5)),
            lambda o, k: o.update(x0[k % 64], x0[(k + 1) % 64] * 0.01 + x0[k % 64], v[k % 64], dt),
        ),
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=300_000)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print(f"{args.updates} updates per object")
    print(f"{'class':<18} {'pickle bytes':>12} {'RSS growth kB':>14}")
    for name, make, update in cases(rng):
        gc.collect()
        obj = make()
        before = rss_kb()
        for k in range(args.updates):
            update(obj, k)
        gc.collect()
        grown = rss_kb() - before
        size = len(pickle.dumps(obj))
        print(f"{name:<18} {size:>12} {grown:>14}")


if __name__ == "__main__":
    main()
