"""Runs the hostile-input probes of ``probes.py``, each in its own fresh interpreter, and classifies them.

Each probe runs in ``sys.executable`` (``python runner.py --child``, the probe as JSON on stdin) with an
address-space limit (``RLIMIT_AS``, 4 GiB) so that huge allocations fail fast, under a wall-clock limit
(the probe's ``timeout``), two at a time. The child reports one JSON line on stdout; its outcome is one of

- ``crash``: killed by a signal, an abort, or a non-zero exit without a reported result;
- ``panic``: a ``pyo3_runtime.PanicException`` (a Rust panic that reached Python) or a panicked worker;
- ``hang``: the wall-clock limit passed (or, for an interrupt probe, Ctrl-C was not honoured in time);
- ``silent``: an error was expected but a value came back, or the value's check failed;
- ``unclear``: an exception of the wrong class, one whose message does not name the argument, or an
  exception where a value was expected;
- ``clear``: the expected error, naming the argument;
- ``correct``: the expected value (or an interrupt honoured within its grace).

``python tests/python/hostile/runner.py [--json OUT] [-k SUBSTRING] [--jobs N]`` prints the counts by
outcome and by category and every probe that is neither clear nor correct, with its message.
"""

from __future__ import annotations

import argparse
import ast
import collections
import json
import os
import re
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass
from typing import Any, Dict, Iterable, List, Optional, Sequence

OUTCOMES = ("crash", "panic", "hang", "silent", "unclear", "clear", "correct")
PASSING = ("clear", "correct")
#: The child's address-space limit: huge allocations fail fast instead of swapping.
ADDRESS_SPACE = 4 << 30
#: The marker of the child's result line on stdout.
MARK = "@@HOSTILE-RESULT@@"
#: Threads of the BLAS libraries in the children (two children share two cores).
CHILD_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}


@dataclass
class Outcome:
    """The classified result of one probe."""

    name: str
    category: str
    outcome: str
    message: str
    seconds: float


# ---------------------------------------------------------------------------------------------------------
# The child: runs one probe and prints one JSON line.


def _as_program(code: str) -> Any:
    """The probe's code compiled so that the value of a final expression lands in ``r``."""
    tree = ast.parse(code, mode="exec")
    if tree.body and isinstance(tree.body[-1], ast.Expr):
        last = tree.body[-1]
        tree.body[-1] = ast.copy_location(
            ast.Assign(targets=[ast.Name(id="r", ctx=ast.Store())], value=last.value), last
        )
    ast.fix_missing_locations(tree)
    return compile(tree, "<probe>", "exec")


def _short(x: Any, n: int = 300) -> str:
    try:
        s = repr(x)
    except BaseException as exc:  # a repr that fails is itself worth seeing
        s = f"<repr failed: {type(exc).__name__}: {exc}>"
    return s if len(s) <= n else s[: n - 3] + "..."


def _exc_name(e: BaseException) -> str:
    t = type(e)
    return f"{t.__module__}.{t.__qualname__}" if t.__module__ != "builtins" else t.__qualname__


def _child() -> None:
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (ADDRESS_SPACE, ADDRESS_SPACE))
    import faulthandler

    faulthandler.enable()
    spec = json.loads(sys.stdin.read())
    out = sys.stdout
    report: Dict[str, Any] = {}

    def emit() -> None:
        out.write("\n" + MARK + json.dumps(report) + "\n")
        out.flush()

    ns: Dict[str, Any] = {"__name__": "__probe__"}
    try:
        exec(compile(spec["prelude"], "<prelude>", "exec"), ns)
        program = _as_program(spec["code"])
    except BaseException as exc:  # the probe or its prelude is broken: say so, never classify it as the library's
        report.update(status="broken", exc_type=_exc_name(exc), message=f"{type(exc).__name__}: {exc}")
        emit()
        return
    expect = spec["expect"]
    helper = None
    t0 = time.monotonic()
    if expect["kind"] == "interrupt":
        # An outside process sends Ctrl-C, as a terminal would: it needs neither the GIL nor this process.
        helper = subprocess.Popen(["/bin/sh", "-c", f"sleep {expect['after']}; kill -INT {os.getpid()}"])
    try:
        exec(program, ns)
    except BaseException as exc:
        t1 = time.monotonic()
        # The message as a traceback shows it: str(exc) and its notes (PEP 678; pyo3 notes the argument it
        # was converting, "while processing 'dt'").
        shown = "\n".join([str(exc), *getattr(exc, "__notes__", [])])
        report.update(status="raised", exc_type=_exc_name(exc), message=shown[:2000], seconds=t1 - t0)
        if expect.get("cls"):
            try:
                report["class_ok"] = isinstance(exc, eval(expect["cls"], ns))
            except BaseException as e2:
                report["class_ok"] = False
                report["message"] += f" [expected class unavailable: {e2!r}]"
        report["panicked"] = type(exc).__name__ == "PanicException" or any(
            type(c).__name__ == "PanicException" for c in (exc.__cause__, exc.__context__) if c is not None
        )
    else:
        t1 = time.monotonic()
        r = ns.get("r")
        report.update(status="returned", repr=_short(r), seconds=t1 - t0)
        if expect["kind"] == "value":
            ns["r"] = r
            try:
                ok = eval(expect["check"], ns)
                report["check"] = bool(ok)
            except BaseException as exc:
                report["check"] = False
                report["check_error"] = f"{type(exc).__name__}: {exc}"[:500]
    finally:
        if helper is not None:
            if helper.poll() is None:
                helper.kill()
            helper.wait()
    emit()
    # The result is out: leave without the interpreter's teardown (threads a probe left behind, atexit).
    os._exit(0)


# ---------------------------------------------------------------------------------------------------------
# The parent: runs the children and classifies.


def _spec(p: Any, prelude: str) -> str:
    e = p.expect
    return json.dumps({"code": p.code, "prelude": prelude, "expect": e.as_dict()})


#: faulthandler's dump: where a crash happened in Python, not what happened.
_DUMP = re.compile(r"^(Current thread|Thread 0x|Stack \(most recent|  File |  <no Python frame>|"
                   r"Extension modules|\s*$)")


def _stderr_gist(stderr: str) -> str:
    """What the crashed child said (Rust's "memory allocation of N bytes failed", a panic, a stack overflow),
    without faulthandler's traceback."""
    said = [ln.strip() for ln in stderr.splitlines() if not _DUMP.match(ln)]
    return " | ".join(said[:3])[:500] or "(nothing on stderr)"


def _classify(p: Any, rc: Optional[int], stdout: str, stderr: str, timed_out: bool, seconds: float) -> Outcome:
    def out(kind: str, message: str) -> Outcome:
        return Outcome(p.name, p.category, kind, message, round(seconds, 2))

    e = p.expect
    if timed_out:
        return out("hang", f"no result within {p.timeout:g} s")
    lines = [ln for ln in stdout.splitlines() if ln.startswith(MARK)]
    tail = _stderr_gist(stderr)
    if rc is not None and rc < 0:
        name = signal.Signals(-rc).name if -rc in signal.Signals._value2member_map_ else str(-rc)
        return out("crash", f"killed by {name}{' after reporting' if lines else ''}: {tail}")
    if not lines:
        return out("crash", f"exit status {rc} without a result: {tail}")
    rep = json.loads(lines[-1][len(MARK):])
    status = rep["status"]
    if status == "broken":
        # A probe that cannot even be compiled or set up is a bug of the suite, reported as such.
        return out("unclear", f"PROBE BROKEN: {rep['message']}")
    if status == "raised":
        msg = f"{rep['exc_type']}: {rep['message']}"
        if rep["exc_type"] in ("NameError", "UnboundLocalError", "SyntaxError"):
            return out("unclear", f"PROBE BROKEN? {msg}")
        if rep.get("panicked") or re.search(r"\bpanick?ed\b", rep["message"]):
            return out("panic", msg)
        if e.kind == "interrupt":
            if rep["exc_type"] == "KeyboardInterrupt":
                late = rep["seconds"] - e.after
                if late <= e.grace:
                    return out("correct", f"interrupted {max(late, 0):.1f} s after SIGINT")
                return out("hang", f"interrupted only {late:.1f} s after SIGINT (grace {e.grace:g} s)")
            if e.cls and rep.get("class_ok") and re.search(e.names, rep["message"]):
                return out("clear", msg)
            return out("unclear", f"raised {msg} (expected to run until Ctrl-C)")
        if e.kind == "value":
            if e.cls and rep.get("class_ok") and re.search(e.names, rep["message"]):
                return out("clear", msg)
            return out("unclear", f"raised {msg} (expected a value)")
        if not rep.get("class_ok"):
            return out("unclear", f"raised {msg} (expected {e.cls})")
        if not re.search(e.names, rep["message"]):
            return out("unclear", f"raised {msg} (the message does not name /{e.names}/)")
        return out("clear", msg)
    # returned
    if e.kind == "error":
        return out("silent", f"returned {rep['repr']} (expected {e.cls} naming /{e.names}/)")
    if e.kind == "interrupt":
        return out("correct", f"returned in {rep['seconds']:.1f} s, before Ctrl-C: {rep['repr']}")
    if rep.get("check"):
        return out("correct", rep["repr"])
    why = rep.get("check_error") or f"check `{e.check}` is false"
    return out("silent", f"returned {rep['repr']}: {why}")


def run_probe(p: Any, prelude: str, python: str = sys.executable) -> Outcome:
    """Runs one probe in a fresh interpreter and classifies its outcome."""
    env = dict(os.environ, **CHILD_ENV)
    t0 = time.monotonic()
    proc = subprocess.Popen(
        [python, os.path.abspath(__file__), "--child"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        start_new_session=True,
    )
    timed_out = False
    try:
        stdout, stderr = proc.communicate(_spec(p, prelude), timeout=p.timeout)
    except subprocess.TimeoutExpired:
        timed_out = True
        try:
            os.killpg(proc.pid, signal.SIGKILL)  # the child's own session: it and any helper it started
        except ProcessLookupError:
            pass
        stdout, stderr = proc.communicate()
    return _classify(p, proc.returncode, stdout, stderr, timed_out, time.monotonic() - t0)


def run_all(probes: Sequence[Any], prelude: str, jobs: int = 2) -> List[Outcome]:
    """Runs the probes, ``jobs`` at a time (the slow ones first), in their input order."""
    order = sorted(range(len(probes)), key=lambda i: -probes[i].timeout)
    results: List[Optional[Outcome]] = [None] * len(probes)
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(run_probe, probes[i], prelude): i for i in order}
        for f, i in futures.items():
            results[i] = f.result()
    return [r for r in results if r is not None]


def failures(results: Iterable[Outcome]) -> List[Outcome]:
    """The probes whose outcome is neither clear nor correct."""
    return [r for r in results if r.outcome not in PASSING]


def report(results: Sequence[Outcome]) -> str:
    """The counts by outcome and by category, then every failing probe with its message."""
    lines = []
    total = collections.Counter(r.outcome for r in results)
    lines.append(f"{len(results)} probes: " + ", ".join(f"{k} {total.get(k, 0)}" for k in OUTCOMES))
    cats = sorted({r.category for r in results})
    width = max([len(c) for c in cats] + [8])
    lines.append("")
    lines.append(f"{'category':<{width}} " + " ".join(f"{k:>7}" for k in OUTCOMES) + "   total")
    for c in cats:
        n = collections.Counter(r.outcome for r in results if r.category == c)
        lines.append(f"{c:<{width}} " + " ".join(f"{n.get(k, 0):>7}" for k in OUTCOMES) + f" {sum(n.values()):>7}")
    bad = failures(results)
    if bad:
        lines.append("")
        lines.append(f"{len(bad)} probes neither clear nor correct:")
        for kind in OUTCOMES:
            for r in bad:
                if r.outcome == kind:
                    lines.append(f"  [{r.outcome}] {r.name} ({r.category}, {r.seconds:g} s): {r.message}")
    return "\n".join(lines)


def select(probes: Sequence[Any], substrings: Sequence[str]) -> List[Any]:
    """The probes whose name or category contains one of ``substrings`` (all when there are none)."""
    if not substrings:
        return list(probes)
    return [p for p in probes if any(s in p.name or s == p.category for s in substrings)]


def load_probes() -> Any:
    """The module ``probes.py`` next to this file (the suite: ``PROBES``, ``PRELUDE``)."""
    import importlib.util

    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "probes.py")
    spec = importlib.util.spec_from_file_location("hostile_probes", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", metavar="OUT", help="write every probe's outcome to OUT as JSON")
    ap.add_argument("-k", action="append", default=[], metavar="SUBSTRING",
                    help="only the probes whose name contains SUBSTRING (or whose category is SUBSTRING)")
    ap.add_argument("--jobs", type=int, default=2, help="probes run at a time (default 2)")
    ap.add_argument("--list", action="store_true", help="list the probes and exit")
    args = ap.parse_args(argv)
    suite = load_probes()
    chosen = select(suite.PROBES, args.k)
    if args.list:
        for p in chosen:
            print(f"{p.name:<50} {p.category:<12} {p.expect.describe()}")
        return 0
    t0 = time.monotonic()
    results = run_all(chosen, suite.PRELUDE, args.jobs)
    print(report(results))
    print(f"\n{time.monotonic() - t0:.1f} s wall")
    if args.json:
        with open(args.json, "w") as f:
            json.dump([asdict(r) for r in results], f, indent=1, ensure_ascii=False)
    return 1 if failures(results) else 0


if __name__ == "__main__":
    if sys.argv[1:] == ["--child"]:
        _child()
    else:
        sys.exit(main())
