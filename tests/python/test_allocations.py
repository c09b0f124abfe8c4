"""Heap allocations of a loop driven from Python: a run's record is converted per call, not per element, so
extra iterations cost (almost) no allocation. Every malloc-family call of the interpreter is counted by a
preloaded shim (data/count_allocations.c, built here with the C compiler CI has)."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

SHIM = Path(__file__).parent / "data" / "count_allocations.c"

SCRIPT = r"""
import ctypes, json, sys
import visual_servoing as vs
count = ctypes.CDLL(sys.argv[1]).vs_allocations
count.restype = ctypes.c_ulong
P, (cMo, cdMo) = vs.scenario.square(), vs.scenario.poses_a()

def allocations(call):
    call()  # warm caches (numpy, the thread that runs the loop)
    before = count()
    call()
    return count() - before

out = {}
for name, call in {
    "simulate_points": lambda n: vs.simulate_points(P, cMo, cdMo, "ibvs", iterations=n),
    "simulate_points_pbvs": lambda n: vs.simulate_points(P, cMo, cdMo, "pbvs_cdtc", iterations=n),
    "simulate_robot": lambda n: vs.simulate_robot(vs.Robot.ur5e_like(), P, [0.45, -1.25, 1.45, -1.65, -1.4, 0.5],
                                                   [0.3, -1.4, 1.6, -1.8, -1.57, 0.2], eMc=__import__("numpy").eye(4),
                                                   fMo=ROBOT_FMO, iterations=n),
}.items():
    out[name] = [allocations(lambda: call(n)) for n in (1000, 3000)]
print(json.dumps(out))
"""


def test_extra_iterations_allocate_almost_nothing(tmp_path):
    cc = shutil.which("cc") or shutil.which("gcc")
    assert cc, "a C compiler is needed to build the allocation counter"
    lib = tmp_path / "count_allocations.so"
    subprocess.run([cc, "-O2", "-shared", "-fPIC", "-o", str(lib), str(SHIM)], check=True)
    import numpy as np

    import visual_servoing as vs

    ur = vs.Robot.ur5e_like()
    f_mo = ur.fkine([0.3, -1.4, 1.6, -1.8, -1.57, 0.2]) @ np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.5],
                                                                     [0, 0, 0, 1.0]])
    script = SCRIPT.replace("ROBOT_FMO", repr(f_mo.tolist()))
    env = dict(os.environ, LD_PRELOAD=str(lib))
    out = subprocess.run([sys.executable, "-c", script, str(lib)], capture_output=True, text=True, env=env,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    import json

    counts = json.loads(out.stdout)
    for name, (short, long) in counts.items():
        per_iteration = (long - short) / 2000
        print(f"{name}: {short} allocations for 1000 iterations, {long} for 3000: {per_iteration:.4f} per extra iteration")
        assert short > 0, "the counter sees the calls"
        assert per_iteration < 0.01, (name, short, long)
