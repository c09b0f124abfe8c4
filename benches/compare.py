"""Ours against ViSP's and pinocchio's C++ (and pinocchio's Python binding), in one run, with the ratios.

    .venv/bin/python benches/compare.py [--runs 3] [--quick] [--out target/compare]

What runs, each `--runs` times, interleaved (medians of the per-run medians are reported):
- ViSP 3.5's `bench_ibvs` (benches/reference/visp, built with CMake when `libvisp-dev` is installed):
  the 4-point IBVS step, current / desired / mean, thread CPU time;
- pinocchio 4.1's `bench_panda` (benches/reference/pinocchio, built against the `pin` wheel's
  `cmeel.prefix` when `pin` is importable): `computeFrameJacobian` (LOCAL, LOCAL_WORLD_ALIGNED) and FK
  on the 7-joint Panda arm;
- ours as a dependency: `benches/dependent`, a separate cargo project depending on vs-core and vs-sim
  by path, built with a plain `cargo build --release` (none of this repo's profile settings apply);
- from Python (the installed `visual_servoing`): `Robot.jacobian` (with and without `out=`) against
  pinocchio's `computeFrameJacobian(..., LOCAL)`, and `simulate_points` per iteration against the Rust
  loop of the same run.

Writes `OUT.json` (every number of every run) and `OUT.md` (the table of the README).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import timeit
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PANDA = ROOT / "crates/vs-sim/tests/data/kinematics/urdf/panda.urdf"


def sh(cmd: list[str], **kw) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, check=True, text=True, capture_output=True, **kw)


def build_visp(build: Path) -> Path | None:
    if shutil.which("cmake") is None:
        print("ViSP: skipped (no cmake)")
        return None
    try:
        sh(["cmake", "-S", str(ROOT / "benches/reference/visp"), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release"])
        sh(["cmake", "--build", str(build), "-j2"])
    except subprocess.CalledProcessError as e:
        print(f"ViSP: skipped (not installed? apt-get install libvisp-dev): {e.stderr.strip().splitlines()[-1:]}")
        return None
    return build / "bench_ibvs"


def pin_prefix() -> Path | None:
    try:
        import pinocchio  # noqa: F401
    except ImportError:
        return None
    for p in map(Path, sys.path):
        if (p / "cmeel.prefix" / "lib").is_dir():
            return p / "cmeel.prefix"
    return None


def build_pinocchio(build: Path, prefix: Path | None) -> Path | None:
    if prefix is None or shutil.which("cmake") is None:
        print("pinocchio C++: skipped (pip install pin==4.1.0 cmeel-urdfdom-headers==3.0.0 cmeel-eigen==3.4.1, and cmake)")
        return None
    try:
        sh(["cmake", "-S", str(ROOT / "benches/reference/pinocchio"), "-B", str(build),
            "-DCMAKE_BUILD_TYPE=Release", f"-DCMAKE_PREFIX_PATH={prefix}"])
        sh(["cmake", "--build", str(build), "--target", "bench_panda", "-j2"])
    except subprocess.CalledProcessError as e:
        print(f"pinocchio C++: skipped (build failed: {e.stderr.strip().splitlines()[-1:]})")
        return None
    return build / "bench_panda"


def build_ours(target: Path) -> Path:
    env = dict(os.environ, CARGO_TARGET_DIR=str(target))
    env.pop("RUSTFLAGS", None)
    sh(["cargo", "build", "--release", "--quiet"], cwd=ROOT / "benches/dependent", env=env)
    return target / "release/vs-as-dependency"


def run_visp(exe: Path, out: Path, quick: bool) -> dict[str, float]:
    sh([str(exe), "20000" if quick else "100000", "5", str(out)])
    res = json.loads(out.read_text())["results"]
    names = {"step_current": "ibvs_step_current", "step_desired": "ibvs_step_desired", "step_mean": "ibvs_step_mean",
             "law_only_current": "ibvs_law_current", "law_only_desired": "ibvs_law_desired", "law_only_mean": "ibvs_law_mean"}
    got = {}
    for r in res:
        key = names.get(r["name"].split(" ")[0])
        if key:
            got[key] = r["median_thread_cpu_ns_per_iter"]
            got[key + "_allocations"] = r["allocations_per_iter"]
    return got


def run_pinocchio(exe: Path, prefix: Path) -> dict[str, float]:
    env = dict(os.environ, LD_LIBRARY_PATH=f"{prefix}/lib:{prefix}/lib64")
    text = sh([str(exe), str(PANDA)], env=env).stdout
    want = {"computeFrameJacobian(LOCAL)": "panda_fk_jacobian_tip",
            "computeFrameJacobian(LOCAL_WORLD_ALIGNED)": "panda_fk_jacobian_base",
            "forwardKinematics+updateFramePlacement (tip pose)": "panda_fk"}
    got = {}
    for line in text.splitlines():
        m = re.match(r"panda_arm_nq7\s+(.*?)\s+median\s+([0-9.]+) ns", line)
        if m and m.group(1).strip() in want:
            got[want[m.group(1).strip()]] = float(m.group(2))
    return got


def run_ours(exe: Path, out: Path, quick: bool) -> dict[str, float]:
    sh([str(exe), "--json", str(out)] + (["--quick"] if quick else []))
    return {k: v["median"] for k, v in json.loads(out.read_text()).items()}


def median_ns(fn, number: int, repeat: int) -> float:
    return statistics.median(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e9


def run_python(quick: bool) -> dict[str, float]:
    import numpy as np

    import visual_servoing as vs
    from visual_servoing.simulation import scenario_a, square

    got: dict[str, float] = {}
    number, repeat = (5000, 5) if quick else (20000, 9)
    robot = vs.Robot.from_urdf(str(PANDA), "panda_link0", "panda_hand")
    q = np.array([0.1, -0.4, 0.2, -2.0, 0.1, 1.7, 0.6])
    got["py_robot_jacobian_tip"] = median_ns(lambda: robot.jacobian(q, "tip"), number, repeat)
    try:
        out = np.zeros((6, 7))
        robot.jacobian(q, "tip", out=out)
        got["py_robot_jacobian_tip_out"] = median_ns(lambda: robot.jacobian(q, "tip", out=out), number, repeat)
        got["py_robot_jacobian_tip_out_positional"] = median_ns(lambda: robot.jacobian(q, "tip", out), number, repeat)
    except TypeError:
        pass
    try:
        import pinocchio as pin

        model = pin.buildModelFromUrdf(str(PANDA))
        data = model.createData()
        frame = model.getFrameId("panda_hand")
        qp = pin.neutral(model)
        qp[:7] = q
        ours = robot.jacobian(q, "tip")
        theirs = pin.computeFrameJacobian(model, data, qp, frame, pin.LOCAL)[:, :7]
        got["py_jacobian_max_difference"] = float(np.abs(ours - theirs).max())
        got["py_pinocchio_jacobian_local"] = median_ns(
            lambda: pin.computeFrameJacobian(model, data, qp, frame, pin.LOCAL), number, repeat)
    except ImportError:
        pass
    cMo, cdMo = scenario_a()
    P = square()
    t1 = median_ns(lambda: vs.simulate_points(P, cMo, cdMo, "ibvs", iterations=1), number // 20, repeat)
    t400 = median_ns(lambda: vs.simulate_points(P, cMo, cdMo, "ibvs"), max(5, number // 1000), repeat)
    # Per iteration: the fixed cost of a call (conversions, the result) cancels in (T(400) − T(1)) / 399.
    got["py_simulate_points_per_iteration"] = (t400 - t1) / 399
    got["py_simulate_points_fixed"] = t1
    return got


ROWS = [
    # (label, our key, reference key, reference name, higher is better)
    ("4-point IBVS step (4 points, stack, v), current L_s", "ibvs_step_current", "visp:ibvs_step_current", "ViSP 3.5", False),
    ("same, desired L_s*", "ibvs_step_desired", "visp:ibvs_step_desired", "ViSP 3.5", False),
    ("same, mean", "ibvs_step_mean", "visp:ibvs_step_mean", "ViSP 3.5", False),
    ("the law alone (stack filled), current", "ibvs_law_current", "visp:ibvs_law_current", "ViSP 3.5", False),
    ("Panda (7 joints) FK + tip Jacobian", "panda_fk_jacobian_tip", "pin:panda_fk_jacobian_tip",
     "pinocchio 4.1 computeFrameJacobian(LOCAL)", False),
    ("Panda FK + base Jacobian", "panda_fk_jacobian_base", "pin:panda_fk_jacobian_base",
     "pinocchio 4.1 computeFrameJacobian(LOCAL_WORLD_ALIGNED)", False),
    ("Panda FK (tip pose)", "panda_fk", "pin:panda_fk", "pinocchio 4.1 forwardKinematics + updateFramePlacement", False),
    ("Robot.jacobian(q, 'tip') from Python", "py:py_robot_jacobian_tip", "py:py_pinocchio_jacobian_local",
     "pinocchio Python computeFrameJacobian(LOCAL)", False),
    ("same, with out=", "py:py_robot_jacobian_tip_out", "py:py_pinocchio_jacobian_local",
     "pinocchio Python computeFrameJacobian(LOCAL)", False),
    ("same, out given by position", "py:py_robot_jacobian_tip_out_positional", "py:py_pinocchio_jacobian_local",
     "pinocchio Python computeFrameJacobian(LOCAL)", False),
    ("simulate_points per iteration from Python, (T(400) − T(1)) / 399", "py:py_simulate_points_per_iteration",
     "simulate_points_per_iteration", "the Rust loop, same run (ratio: Python / Rust)", False),
    ("convergence_map, iterations/s on every core", "convergence_map_iterations_per_s", None, "", True),
]


def fmt(x: float | None, per_s: bool = False) -> str:
    if x is None:
        return "—"
    if per_s:
        return f"{x / 1e6:.2f} M/s"
    return f"{x / 1000:.2f} µs" if x >= 1000 else f"{x:.0f} ns"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="fewer calls per measurement")
    ap.add_argument("--out", default=str(ROOT / "target/compare"))
    ap.add_argument("--no-python", action="store_true", help="skip the Python rows")
    args = ap.parse_args()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    build = ROOT / "target/compare-build"
    visp = build_visp(build / "visp")
    prefix = pin_prefix()
    pin = build_pinocchio(build / "pinocchio", prefix)
    ours = build_ours(ROOT / "target/dependent")
    print(f"built: ours {ours}; ViSP {visp or 'skipped'}; pinocchio {pin or 'skipped'}")
    runs = []
    for k in range(args.runs):
        r: dict[str, float] = {}
        if visp:
            r.update({f"visp:{a}": b for a, b in run_visp(visp, out.with_suffix(f".visp{k}.json"), args.quick).items()})
        if pin and prefix:
            r.update({f"pin:{a}": b for a, b in run_pinocchio(pin, prefix).items()})
        r.update(run_ours(ours, out.with_suffix(f".ours{k}.json"), args.quick))
        if not args.no_python:
            r.update({f"py:{a}": b for a, b in run_python(args.quick).items()})
        runs.append(r)
        print(f"run {k + 1}/{args.runs} done")
    keys = sorted({key for r in runs for key in r})
    med = {key: statistics.median([r[key] for r in runs if key in r]) for key in keys}
    lines = [
        f"Medians of {args.runs} runs (each itself a median), one session; ours as a dependency of "
        "`benches/dependent` (plain `cargo build --release`: opt-level 3, 16 codegen units, no LTO, x86-64 "
        "baseline target); times are thread CPU time per call.",
        "",
        "| per call | ours | reference, same run | reference | ratio |",
        "| --- | --- | --- | --- | --- |",
    ]
    for label, ours_key, ref_key, ref_name, per_s in ROWS:
        a = med.get(ours_key)
        b = med.get(ref_key) if ref_key else None
        ratio = f"{b / a:.2f}×" if a and b else ""
        if a and b and "Python / Rust" in ref_name:
            ratio = f"{a / b:.2f}×"
        if a is None:
            continue
        lines.append(f"| {label} | {fmt(a, per_s)} | {fmt(b)} | {ref_name} | {ratio} |")
    if "py:py_jacobian_max_difference" in med:
        lines += ["", f"Robot.jacobian equals pinocchio's LOCAL Jacobian to {med['py:py_jacobian_max_difference']:.1e}."]
    allocs = [f"{k.split(':')[1].replace('_allocations', '')} {med[k]:.0f}" for k in keys if k.endswith("_allocations")]
    if allocs:
        lines += ["", "ViSP heap allocations per iteration: " + ", ".join(allocs) + "; ours: 0 (tests/no_alloc*.rs)."]
    table = "\n".join(lines)
    print("\n" + table)
    out.with_suffix(".md").write_text(table + "\n")
    out.with_suffix(".json").write_text(json.dumps({"runs": runs, "medians": med}, indent=1))


if __name__ == "__main__":
    main()
