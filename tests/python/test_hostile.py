"""The hostile-input suite of issue 9: every probe of ``hostile/probes.py`` runs in its own interpreter, two at
a time (``hostile/runner.py``), and must end ``clear`` (the expected error, naming the argument) or
``correct`` (the expected value); the test fails with the list of the others. Also: the probes are well
formed and each table's valid call succeeds, so a failing probe fails for the library's reason."""

import ast
import importlib.util
import re
import sys
from pathlib import Path

import pytest

HOSTILE = Path(__file__).resolve().parent / "hostile"


def _load(name):
    spec = importlib.util.spec_from_file_location(f"hostile_{name}", HOSTILE / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


runner = _load("runner")
probes = runner.load_probes()


@pytest.fixture(scope="module")
def prelude():
    ns = {"__name__": "__probe__"}
    exec(compile(probes.PRELUDE, "<prelude>", "exec"), ns)
    return ns


def test_probes_are_well_formed(prelude):
    assert 300 <= len(probes.PROBES) <= 400
    assert len({p.name for p in probes.PROBES}) == len(probes.PROBES)
    for p in probes.PROBES:
        ast.parse(p.code)
        e = p.expect
        assert e.kind in ("error", "value", "interrupt"), p.name
        if e.cls is not None:
            cls = eval(e.cls, prelude)
            for c in cls if isinstance(cls, tuple) else (cls,):
                assert isinstance(c, type) and issubclass(c, BaseException), p.name
            re.compile(e.names)
        if e.kind == "error":
            assert e.cls and e.names, p.name
        if e.kind == "value":
            compile(e.check, "<check>", "eval")


@pytest.mark.parametrize("label,code", probes.valid_calls(), ids=[label for label, _ in probes.valid_calls()])
def test_the_valid_call_of_each_table_succeeds(prelude, label, code):
    exec(code, dict(prelude))


#: Probes known not to end clear or correct yet, each with the reason. The test fails if any other probe
#: fails, and also if one of these starts to pass (then remove it here): the list only shrinks.
KNOWN = {
    "Secondary.gradient.gradient.nan": "a Secondary is checked when the task steps, as in Rust, not when built",
    "Secondary.task.e2.shape": "a Secondary is checked when the task steps, as in Rust, not when built",
    "Camera.k_ud.huge": "k_ud = 1e300 is finite and accepted; pixels then overflow (no bound on distortion yet)",
    "HybridTask.e0.above_e1": "the large projector's e0 < e1 is checked when the projector is used, not built",
    "Servo.step.L.huge": "L ~ 1e300 overflows LᵀL; the solver needs a scaled path to return the 1e-300 answer",
    "Servo.step.t_backwards": "sequencing time going backwards needs the last t in the state (not kept yet)",
    "HybridTask.from_parts.state.projector_not_idempotent": "from_parts checks the state's shape and finiteness,"
    " not that a stored projector is idempotent",
    "features.pixel_point.intrinsics.shape": "pyo3's tuple conversion raises its own ValueError (with a note naming"
    " intrinsics), not a ShapeError",
    "Servo.step_points.current.behind": "the point's depth error says 'depth Z', not the argument current",
    "TwoHalfD.step.cdMo.origin_behind": "the desired origin's depth error does not name cdMo",
    "simulate_task.secondary_velocity.str": "converted by numpy in Python: numpy's ValueError",
    "simulate_sphere_hybrid.centre_star.behind": "the error names cdMo, the pose the Python wrapper builds from"
    " centre_star",
    "simulate_batch.runs.not_dicts": "Python's own TypeError for ** on a non-mapping does not name runs",
    "Servo.from_parts.state.e1_too_long": "serde's message gives the JSON column, not the field",
    "Servo.from_parts.state.overflowing_number": "serde's message gives the JSON column, not the field",
    "Servo.from_parts.state.capacity_renamed": "serde's message gives the JSON column, not the field",
    "TwoHalfD.from_parts.state.error_too_short": "serde's message gives the JSON column, not the field",
}


def test_hostile_inputs_get_clear_errors_or_correct_values():
    results = runner.run_all(probes.PROBES, probes.PRELUDE, jobs=2)
    assert set(KNOWN) <= {p.name for p in probes.PROBES}
    bad = {r.name for r in runner.failures(results)}
    assert bad == set(KNOWN), (
        f"unexpected failures: {sorted(bad - set(KNOWN))}; fixed, remove from KNOWN: {sorted(set(KNOWN) - bad)}\n"
        + runner.report(results)
    )
