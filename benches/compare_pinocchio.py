"""Robot.jacobian against pinocchio's Python binding on the same Panda URDF, in one run.

Needs `pip install pin`; the Panda URDF is the test copy in crates/vs-sim/tests/data/kinematics.
Prints medians (timeit repeats).
Usage: python benches/compare_pinocchio.py
"""

import statistics
import sys
import timeit
from pathlib import Path

import numpy as np

import visual_servoing as vs

URDF = Path(__file__).resolve().parents[1] / "crates/vs-sim/tests/data/kinematics/urdf/panda.urdf"


def median_us(stmt, number=20000, repeat=7):
    return statistics.median(t / number * 1e6 for t in timeit.repeat(stmt, number=number, repeat=repeat))


def main():
    try:
        import pinocchio as pin
    except ImportError:
        sys.exit("pinocchio is not installed (pip install pin)")
    if not URDF.exists():
        sys.exit(f"{URDF} not found")
    robot = vs.Robot.from_urdf(str(URDF), "panda_link0", "panda_hand")
    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    frame = model.getFrameId("panda_hand")
    q7 = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.7, 0.6])
    q = pin.neutral(model)
    q[:7] = q7
    ours = robot.jacobian(q7, "tip")
    theirs = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL)[:, :7]
    print(f"max |J_ours − J_pinocchio| = {np.abs(ours - theirs).max():.1e}")
    t_ours = median_us(lambda: robot.jacobian(q7, "tip"))
    t_pin = median_us(lambda: pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL))
    print(f"visual_servoing Robot.jacobian(q, 'tip')           {t_ours:6.3f} µs")
    print(f"pinocchio computeFrameJacobian(..., LOCAL) (FK incl.) {t_pin:6.3f} µs   ratio {t_pin / t_ours:.2f}×")


if __name__ == "__main__":
    main()
