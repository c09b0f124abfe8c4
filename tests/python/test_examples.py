"""The scripts of examples/ run and say what they should."""

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def run(name: str) -> str:
    out = subprocess.run([sys.executable, str(EXAMPLES / name)], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_there_are_examples():
    assert {p.name for p in EXAMPLES.glob("*.py")} >= {"first_ibvs.py", "eye_in_hand.py", "calibration_study.py"}


def test_first_ibvs():
    out = run("first_ibvs.py")
    assert "completed, ‖e‖ < 1e-3 at iteration 314" in out
    assert "final poses agree to" in out


def test_eye_in_hand():
    out = run("eye_in_hand.py")
    final = float(out.split("→ ")[1].split(";")[0])
    assert final < 1e-3


def test_calibration_study():
    out = run("calibration_study.py")
    lines = [ln for ln in out.splitlines() if ln.startswith(("current", "desired"))]
    assert len(lines) == 24
    exact = [ln for ln in lines if ln.split()[1:3] == ["1.00", "1.00"]]
    assert [ln.split()[3] for ln in exact] == ["314", "348"]


@pytest.mark.parametrize("script", sorted(p.name for p in EXAMPLES.glob("*.py")))
def test_every_example_runs(script):
    run(script)
