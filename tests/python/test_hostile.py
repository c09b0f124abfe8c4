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


def test_hostile_inputs_get_clear_errors_or_correct_values():
    results = runner.run_all(probes.PROBES, probes.PRELUDE, jobs=2)
    bad = runner.failures(results)
    assert not bad, runner.report(results)
