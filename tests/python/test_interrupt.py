"""Ctrl-C stops long work that runs without the GIL: the loop polls a cancel flag that the calling thread
raises when Python reports the signal, and KeyboardInterrupt comes back within a poll period."""

import signal
import subprocess
import sys
import time

import pytest

CALLS = {
    "simulate_points": "vs.simulate_points(P, cMo, cdMo, 'ibvs', iterations=10**12)",
    "simulate_points continuous": "vs.simulate_points(P, cMo, cdMo, 'ibvs', iterations=10**12, integration='continuous', substeps=10000)",
    "convergence_map": "vs.convergence_map(P, np.stack([cMo] * 4), cdMo, 'ibvs', iterations=10**8, tol=0.0)",
    "simulate_robot": (
        "r = vs.Robot.ur5e_like(); q = [0.3, -1.4, 1.6, -1.8, -1.57, 0.2];"
        "vs.simulate_robot(r, P, [0.45, -1.25, 1.45, -1.65, -1.4, 0.5], q, eMc=np.eye(4),"
        " fMo=r.fkine(q) @ np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.5], [0, 0, 0, 1.0]]), iterations=10**12)"
    ),
}

SCRIPT = """
import sys, time
import numpy as np
import visual_servoing as vs
P, (cMo, cdMo) = vs.scenario.square(), vs.scenario.poses_a()
print("ready", flush=True)
t = time.monotonic()
try:
    {call}
except KeyboardInterrupt:
    print(f"interrupted {{time.monotonic() - t:.3f}}", flush=True)
"""


@pytest.mark.parametrize("name", sorted(CALLS))
def test_ctrl_c_interrupts(name):
    p = subprocess.Popen([sys.executable, "-c", SCRIPT.format(call=CALLS[name])], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(0.5)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    try:
        out, err = p.communicate(timeout=10)
    finally:
        p.kill()
    assert p.returncode == 0, err
    assert out.startswith("interrupted"), (out, err)
    assert time.monotonic() - sent < 5
