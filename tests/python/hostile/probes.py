"""The hostile-input probes of the Python API (issue 9): each a snippet of Python with the outcome a
demanding user should get — not what the code does today.

A probe runs after :data:`PRELUDE` (``numpy as np``, ``visual_servoing as vs`` and the shared fixtures) in a
fresh interpreter (see ``runner.py``); the value of its last expression, or its variable ``r``, is the
result. Its expectation is one of

- :func:`error` ``(cls, names)``: raises ``cls`` (an expression: a class or a tuple of classes, in the
  probe's namespace) whose message matches the regex ``names`` — the offending argument is named;
- :func:`value` ``(check)``: returns, and the expression ``check`` (on ``r`` and the probe's variables)
  holds; with ``unless=(cls, names)`` the clear error is as good (input where either answer is right);
- :func:`interrupt`: a long call that Ctrl-C (SIGINT after ``after`` s) interrupts within ``grace`` s, or
  that returns first, or (``cls``/``names``) refuses the input upfront with a clear error.

Most probes come from tables: one :class:`Fn` per public function or method with a valid call, whose array
(:class:`Arr`) and number (:class:`Num`) arguments are each replaced in turn by hostile variants (NaN, a
wrong shape, a str, a complex or boolean array, float32, Fortran order, a read-only array...); the rest
(degenerate geometry, URDF, call orders, threads, tampered pickles, hangs) are written out below.

Classes follow the exception tree's documentation: ``ShapeError`` for wrong sizes or an array that cannot be
read as one of the right ndim, ``NonFiniteError`` for NaN/inf, ``DegenerateGeometryError`` for geometry
without an answer, ``UrdfError``, ``SolverError``, ``VisualServoingError`` for values outside their domain,
``TypeError`` for an argument of a wrong Python type.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import asdict, dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

# ---------------------------------------------------------------------------------------------------------
# Expectations and probes


@dataclass(frozen=True)
class Expect:
    """What a probe should give (see the module documentation)."""

    kind: str  #: "error", "value" or "interrupt"
    cls: Optional[str] = None  #: the exception class(es), an expression evaluated in the probe's namespace
    names: Optional[str] = None  #: a regex the message must match: the offending argument named
    check: Optional[str] = None  #: for "value": an expression on ``r`` that must hold
    after: float = 1.0  #: for "interrupt": SIGINT after this many seconds
    grace: float = 5.0  #: for "interrupt": KeyboardInterrupt at most this long after SIGINT

    def as_dict(self) -> dict:
        return asdict(self)

    def describe(self) -> str:
        if self.kind == "error":
            return f"error {self.cls} /{self.names}/"
        if self.kind == "value":
            alt = f" or error {self.cls} /{self.names}/" if self.cls else ""
            return f"value `{self.check}`{alt}"
        alt = f" or error {self.cls} /{self.names}/" if self.cls else ""
        return f"interrupt after {self.after:g} s (grace {self.grace:g} s){alt}"


def error(cls: str, names: str) -> Expect:
    """Raises ``cls`` with a message matching ``names``."""
    return Expect("error", cls=cls, names=names)


def value(check: str = "True", unless: Optional[Tuple[str, str]] = None) -> Expect:
    """Returns and ``check`` holds (or, with ``unless=(cls, names)``, raises that clear error)."""
    cls, names = unless if unless else (None, None)
    return Expect("value", cls=cls, names=names, check=check)


def interrupt(after: float = 1.0, grace: float = 8.0, unless: Optional[Tuple[str, str]] = None) -> Expect:
    """Interrupted by Ctrl-C within ``grace`` s (or returns first, or raises the clear error ``unless``)."""
    cls, names = unless if unless else (None, None)
    return Expect("interrupt", cls=cls, names=names, after=after, grace=grace)


@dataclass(frozen=True)
class Probe:
    """One hostile call: its name, category, code and expectation."""

    name: str
    category: str
    code: str
    expect: Expect
    timeout: float = 15.0


def N(*names: str) -> str:
    """A regex matching any of ``names`` as a whole word (``s`` neither in ``task's`` nor in ``s*``)."""
    return "|".join(r"(?<!\w)(?<![A-Za-z]')" + re.escape(n) + r"(?![\w*])" for n in names)


#: The documented symbols of arguments, as good as their names in a message ("line (ρ, θ) must be finite").
ALIASES: Dict[str, Tuple[str, ...]] = {
    "rho": ("ρ",), "theta": ("θ",), "rho1": ("ρ1", "ρ₁"), "rho2": ("ρ2", "ρ₂"), "theta1": ("θ1", "θ₁"),
    "theta2": ("θ2", "θ₂"), "Z_star": ("Z*",), "dt": ("Δt",), "dS": ("ΔS",), "dR": ("ΔR",), "mu": ("μ",),
    "alpha": ("α",), "params": ("parameters",), "J": ("Ĵ",),
}


def named(arg: str) -> str:
    """The regex naming ``arg`` by its name or its documented symbol."""
    return N(arg, *ALIASES.get(arg, ()))


# Exception classes, as expressions in the probe's namespace.
SHAPE = "vs.ShapeError"
FINITE = "vs.NonFiniteError"
DEGEN = "vs.DegenerateGeometryError"
URDF = "vs.UrdfError"
SOLVER = "vs.SolverError"
DOMAIN = "vs.VisualServoingError"
TYPE = "TypeError"
#: Not an array of numbers at all (a str, a dict, None where an array is required): ShapeError or TypeError.
NOT_ARRAY = "(vs.ShapeError, TypeError)"
#: A negative count or an integer beyond 64 bits: the domain error, or Python's own OverflowError (naming the
#: argument in its note).
BIG_INT = "(vs.VisualServoingError, OverflowError)"

# ---------------------------------------------------------------------------------------------------------
# The shared fixtures

PRELUDE = r'''
import dataclasses, json, math, os, pickle, sys, tempfile, threading, time
import numpy as np
import visual_servoing as vs

P = vs.scenario.square()                       # (4, 3) planar square, object frame
cMo, cdMo = vs.scenario.poses_a()              # scenario A
cam = vs.Camera()
CMO = vs.pose([0.05, -0.02, 1.2], np.radians([10.0, -15.0, 30.0]))   # a generic view of the object
BEHIND = vs.pose([0.0, 0.0, -1.0], [0.0, 0.0, 0.0])                  # the object 1 m behind the camera

def xyz(points, M):
    """(x, y, Z) of object points seen from pose M."""
    X = np.asarray(points, dtype=float) @ M[:3, :3].T + M[:3, 3]
    return np.column_stack([X[:, :2] / X[:, 2:], X[:, 2]])

CUR, DES = xyz(P, cMo), xyz(P, cdMo)            # (4, 3) current and desired (x, y, Z)
S, S_STAR = CUR[:, :2].ravel(), DES[:, :2].ravel()
LS = np.vstack([vs.interaction.point(*p) for p in CUR])
LS_STAR = np.vstack([vs.interaction.point(*p) for p in DES])
TRAPEZOID = np.array([[0.1, 0.0], [0.3, 0.02], [0.25, 0.15], [0.12, 0.12]])   # normalized image polygon
MO = vs.moments.polygon(TRAPEZOID)
BOWTIE = np.array([[0.0, 0.0], [0.3, 0.3], [0.3, 0.0], [0.0, 0.1]])           # self-intersecting, area ≠ 0
COLLINEAR3 = np.array([[-0.1, 0.0, 0.0], [0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [0.2, 0.0, 0.0]])

def joint(name, kind, parent, child, xyz="0 0 0", axis="0 0 1", limit=True, extra=""):
    lim = '<limit lower="-2.5" upper="2.5" velocity="2" effort="10"/>' if limit and kind in ("revolute", "prismatic") else ""
    ax = f'<axis xyz="{axis}"/>' if kind != "fixed" else ""
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}" rpy="0 0 0"/>{ax}{lim}{extra}</joint>')

def urdf(*joints, links=("base", "l1", "l2", "tool")):
    return '<robot name="probe">' + "".join(f'<link name="{l}"/>' for l in links) + "".join(joints) + "</robot>"

URDF = urdf(joint("j1", "revolute", "base", "l1", "0 0 0.3"),
            joint("j2", "revolute", "l1", "l2", "0.4 0 0", axis="0 1 0"),
            joint("jt", "fixed", "l2", "tool", "0.3 0 0"))
ROBOT = vs.Robot(URDF, "base", "tool")          # 2 revolute joints
Q = np.array([0.3, -0.4])
Q_UR = np.array([0.0, -1.2, 1.4, -1.77, -1.57, 0.3])

def ur_setup():
    """An eye-in-hand UR5e-like arm: (robot, fMo, q0, q_star), the arrangement of tests/python."""
    robot = vs.Robot.ur5e_like()
    robot.set_camera(eMc=np.eye(4))
    fMo = robot.camera_pose(Q_UR) @ vs.pose([0, 0, 0.4], [0, 0, 0])
    return robot, fMo, Q_UR + np.radians([8, -6, 5, 10, -8, 15]), Q_UR.copy()

PE3 = np.array([[-0.1, -0.1, 0.0], [0.1, -0.1, 0.05], [0.1, 0.1, 0.0], [-0.1, 0.1, 0.03],
                [0.0, 0.05, 0.1], [0.05, -0.02, -0.04]])                     # non-coplanar object points
PE_M = vs.pose([0.02, -0.01, 0.8], [0.1, -0.2, 0.3])
PE2 = xyz(PE3, PE_M)[:, :2]                                                  # their normalized images
K = np.array([[800.0, 0.0, 320.0], [0.0, 810.0, 240.0], [0.0, 0.0, 1.0]])
PE2_PX = PE2 @ K[:2, :2].T + K[:2, 2]

def handeye(n=6, seed=1):
    """n robot poses fMe and the camera poses cMo of a target fixed in the base (eye-in-hand)."""
    rng = np.random.default_rng(seed)
    eMc = vs.pose([0.05, 0.02, 0.1], [0.1, -0.2, 0.3])
    fMo = vs.pose([0.5, 0.1, 0.0], [0.0, 0.0, 0.4])
    fMe = np.stack([vs.pose(0.3 * rng.normal(size=3), 0.6 * rng.normal(size=3)) for _ in range(n)])
    return fMe, np.stack([np.linalg.inv(eMc) @ np.linalg.inv(F) @ fMo for F in fMe])

def _parts(x):
    if isinstance(x, vs.Feature):
        return (x.name, x.s, x.L, x.angles)
    if type(x).__module__ == "visual_servoing" and hasattr(x, "__reduce__") and not isinstance(x, BaseException):
        red = x.__reduce__()
        return red[1:] if isinstance(red, tuple) else red
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return tuple(getattr(x, f.name) for f in dataclasses.fields(x))
    return None

def same(a, b, tol=0.0):
    """Equal results (arrays, Features, dataclasses, containers; NaN equals NaN), to ``tol`` if given."""
    pa, pb = _parts(a), _parts(b)
    if pa is not None or pb is not None:
        return type(a) is type(b) and same(pa, pb, tol)
    if isinstance(a, dict) or isinstance(b, dict):
        return isinstance(a, dict) and isinstance(b, dict) and a.keys() == b.keys() and all(same(a[k], b[k], tol) for k in a)
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        a, b = np.asarray(a), np.asarray(b)
        if a.shape != b.shape:
            return False
        if a.dtype.kind in "fc" or b.dtype.kind in "fc":
            return bool(np.allclose(a, b, rtol=tol, atol=tol, equal_nan=True))
        return bool(np.array_equal(a, b))
    if isinstance(a, (list, tuple)) or isinstance(b, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(same(x, y, tol) for x, y in zip(a, b))
    if isinstance(a, float) or isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b)) or abs(a - b) <= tol * max(1.0, abs(a))
    return a == b

def finite(x):
    """Every number in the result is finite."""
    if isinstance(x, vs.Feature):
        return finite(x.s) and finite(x.L)
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return all(finite(getattr(x, f.name)) for f in dataclasses.fields(x))
    if isinstance(x, dict):
        return all(finite(v) for v in x.values())
    if isinstance(x, (list, tuple)):
        return all(finite(v) for v in x)
    if isinstance(x, np.ndarray):
        return x.dtype.kind not in "fc" or bool(np.all(np.isfinite(x)))
    if isinstance(x, float):
        return math.isfinite(x)
    return True
'''

# ---------------------------------------------------------------------------------------------------------
# Tables: a valid call per function, its array and number arguments replaced in turn by hostile variants


@dataclass
class Arr:
    """An array argument: its valid value (an expression), the regex naming it, where to put a NaN, a wrong
    shape (an expression on the valid ``x``), and the variants to skip or add."""

    good: str
    names: Optional[str] = None
    at: int = 0
    bad_shape: Optional[str] = None
    optional: bool = False
    skip: Tuple[str, ...] = ()
    extra: Tuple[Tuple[str, str, Expect, str], ...] = ()  #: (suffix, value expression, expectation, category)
    n_extra: int = 2
    as_tuple: bool = False  #: a tuple argument (``intrinsics``): the hostile numbers are given as a tuple


@dataclass
class Num:
    """A number argument: its valid value, the regex naming it, whether NaN/inf are outside its domain."""

    good: str
    names: Optional[str] = None
    optional: bool = False
    finite: bool = True
    skip: Tuple[str, ...] = ()
    extra: Tuple[Tuple[str, str, Expect, str], ...] = ()
    n_extra: int = 1
    sample: Optional[str] = None  #: a valid number for the variants when ``good`` is None


@dataclass
class Fn:
    """A public function or method: a valid call (``{arg}`` placeholders) after ``setup`` statements."""

    label: str
    call: str
    args: Dict[str, object] = field(default_factory=dict)
    setup: str = ""


# The hostile variants of an array argument beyond NaN and a wrong shape, dealt in turn to the arguments.
ARRAY_POOL = ("str", "f32", "complex", "fortran", "none", "readonly", "bool", "zero_d", "strided", "empty",
              "objdtype", "inf", "dict", "ragged", "list")
NUMBER_POOL = ("str", "none", "complex", "np0d", "inf", "arr1")


def _vals(fn: Fn) -> Dict[str, str]:
    return {k: (v.good if isinstance(v, (Arr, Num)) else v) for k, v in fn.args.items()}


def _code(fn: Fn, arg: str, value: str, pre: str = "") -> str:
    """``fn``'s setup, then ``pre``, then its call with ``arg`` set to ``value`` (the others valid) into ``r``."""
    vals = {**_vals(fn), arg: value}
    lines = [fn.setup.format(**vals)] if fn.setup else []
    if pre:
        lines.append(pre)
    lines.append("r = " + fn.call.format(**vals))
    return "\n".join(lines)


def _same_code(fn: Fn, arg: str, ref_value: str, value: str, pre: str) -> str:
    """``ref`` from the valid (converted) value, then ``r`` from the hostile layout of the same numbers, each
    after its own setup (the objects of a method call start afresh)."""
    ref = _code(fn, arg, ref_value, pre).rsplit("\nr = ", 1)
    if len(ref) == 1:
        ref = ["", ref[0][len("r = "):]]
    return "\n".join(filter(None, [ref[0], "ref = " + ref[1], _code(fn, arg, value)]))


def _array_variant(fn: Fn, arg: str, a: Arr, v: str) -> Optional[Probe]:
    names = a.names or named(arg)
    x0 = f"x0 = np.array({a.good}, dtype=float)"
    name = f"{fn.label}.{arg}.{v}"
    two_d = "x0.ndim >= 2"
    x = "tuple(x.tolist())" if a.as_tuple else "x"
    if v in ("nan", "inf"):
        bad = "np.nan" if v == "nan" else "-np.inf"
        return Probe(name, "nonfinite", _code(fn, arg, x, f"{x0}\nx = x0.copy()\nx.flat[{a.at}] = {bad}"),
                     error(FINITE, names))
    if v == "shape":
        shape = a.bad_shape or "np.concatenate([x0, x0[..., :1]], axis=-1)"
        return Probe(name, "shape", _code(fn, arg, x, f"{x0}\nx = np.asarray({shape})"), error(SHAPE, names))
    if v in ("str", "dict", "none", "ragged"):
        if v == "none" and a.optional:
            return None
        lit = {"str": "'abc'", "dict": "{'a': 1.0}", "none": "None", "ragged": "[[0.1, 0.2], [0.3]]"}[v]
        return Probe(name, "type", _code(fn, arg, lit), error(NOT_ARRAY, names))
    if v == "complex":
        return Probe(name, "dtype", _code(fn, arg, "x", f"{x0}\nx = x0 + 1e-3j"), error(NOT_ARRAY, names))
    if v == "bool":
        return Probe(name, "dtype", _code(fn, arg, "x", f"{x0}\nx = x0 != 0"), error(NOT_ARRAY, names))
    if v == "zero_d":
        return Probe(name, "shape", _code(fn, arg, "np.array(0.5)"), error(SHAPE, names))
    if v == "empty":
        return Probe(name, "shape", _code(fn, arg, "np.zeros((0,) + x0.shape[1:])", x0), error(SHAPE, names))
    layouts = {
        "f32": ("x0.astype(np.float32).astype(np.float64)", "x0.astype(np.float32)", "dtype"),
        "objdtype": ("x0", "x0.astype(object)", "dtype"),
        "fortran": ("x0", "np.asfortranarray(x0)" if True else "", "layout"),
        "strided": ("x0", "np.repeat(x0, 2, axis=-1)[..., ::2]", "layout"),
        "readonly": ("x0", "xr", "layout"),
        "list": ("x0", "x0.tolist()", "layout"),
    }
    if v in layouts:
        ref, val, cat = layouts[v]
        pre = x0 + ("\nxr = x0.copy()\nxr.setflags(write=False)" if v == "readonly" else "")
        if v == "fortran":
            pre += f"\nassert {two_d}, 'a 1-D array has no Fortran order'"
        return Probe(name, cat, _same_code(fn, arg, ref, val, pre), value("same(r, ref)"))
    raise ValueError(v)


def _number_variant(fn: Fn, arg: str, n: Num, v: str) -> Optional[Probe]:
    names = n.names or named(arg)
    name = f"{fn.label}.{arg}.{v}"
    sample = n.sample or n.good
    if v in ("nan", "inf"):
        return Probe(name, "nonfinite", _code(fn, arg, "float('nan')" if v == "nan" else "float('inf')"),
                     error(FINITE, names))
    if v in ("complex", "arr1", "np0d") and sample == "None":
        return None
    if v in ("str", "none", "complex", "arr1"):
        lit = {"str": "'0.5'", "none": "None", "complex": f"complex({sample}, 1e-3)", "arr1": f"np.array([{sample}])"}[v]
        return Probe(name, "type", _code(fn, arg, lit), error(TYPE, names))
    if v == "np0d":
        return Probe(name, "dtype", _same_code(fn, arg, sample, f"np.array({sample})", ""), value("same(r, ref)"))
    raise ValueError(v)


def table_probes(fns: Sequence[Fn]) -> List[Probe]:
    """Every function's written-out variants, and its generic ones: one hostile variant (NaN, a wrong shape,
    or the next of :data:`ARRAY_POOL` / :data:`NUMBER_POOL`, in turn) of one argument after the other (the
    arrays first), one for a function of up to two array arguments, two beyond — so that each kind of input
    reaches many functions and the suite stays within its budget (300–400 probes, ~90 s on two cores)."""
    out: List[Probe] = []
    pool_a = itertools.cycle(ARRAY_POOL)
    pool_n = itertools.cycle(NUMBER_POOL)
    turn_a = itertools.cycle(("nan", "shape", "pool"))
    turn_n = itertools.cycle(("nan", "pool", "nan", "pool", "inf"))
    rot = itertools.count()
    for fn in fns:
        arrays = [(a, s) for a, s in fn.args.items() if isinstance(s, Arr)]
        numbers = [(a, s) for a, s in fn.args.items() if isinstance(s, Num) and s.finite and "generic" not in s.skip]
        budget = 1 if len(arrays) < 3 else 2
        k = next(rot)
        eligible = arrays or numbers
        for arg, spec in [eligible[(k + i) % len(eligible)] for i in range(min(budget, len(eligible)))]:
            p = None
            if isinstance(spec, Arr):
                turn = next(turn_a)
                if turn != "pool" and turn not in spec.skip:
                    p = _array_variant(fn, arg, spec, turn)
                for _ in range(2 * len(ARRAY_POOL)):
                    if p is not None:
                        break
                    v = next(pool_a)
                    if v in spec.skip or (v == "fortran" and not _is_2d(spec.good)):
                        continue
                    p = _array_variant(fn, arg, spec, v)
            else:
                turn = next(turn_n)
                if turn != "pool" and turn not in spec.skip:
                    p = _number_variant(fn, arg, spec, turn)
                for _ in range(2 * len(NUMBER_POOL)):
                    if p is not None:
                        break
                    v = next(pool_n)
                    if v in spec.skip or (v == "none" and spec.optional):
                        continue
                    p = _number_variant(fn, arg, spec, v)
            if p is not None:
                out.append(p)
        for arg, spec in fn.args.items():
            for suffix, val, exp, cat in getattr(spec, "extra", ()):
                out.append(Probe(f"{fn.label}.{arg}.{suffix}", cat, _code(fn, arg, val), exp))
    return out


_TWO_D = ("cMo", "cdMo", "CMO", "np.eye", "LS", "P", "CUR", "DES", "TRAPEZOID", "vs.rotation", "PE3", "PE2",
          "K", "np.ones((", "np.zeros((", "fMo", "np.full((")


def _is_2d(good: str) -> bool:
    g = good.strip()
    return g.startswith("[[") or any(g.startswith(p) for p in _TWO_D)


# Shorthands for the tables.
def dom(names: str) -> Expect:
    return error(DOMAIN, names)


def degen(names: str) -> Expect:
    return error(DEGEN, names)


NEG = "-0.5"
#: The variants that make no sense for a tuple argument (its layouts, dtypes and sizes are the tuple's).
_TUPLE_SKIP = ("fortran", "strided", "readonly", "f32", "objdtype", "list", "bool", "complex", "zero_d", "empty")
POSE_RIGID = ("not_rigid", "np.diag([2.0, 1.0, 1.0, 1.0])")


def pose_arr(good: str, name: str, rigid: bool = True, **kw) -> Arr:
    """A pose argument: NaN in its translation, a wrong shape (3, 4), and (``rigid``) a non-rigid matrix."""
    extra = (("not_rigid", "np.diag([2.0, 1.0, 1.0, 1.0]) @ " + good, dom(N(name)), "domain"),) if rigid else ()
    return Arr(good, N(name), at=3, bad_shape="x0[:3]", extra=extra + tuple(kw.pop("extra", ())), **kw)


GEOMETRY = [
    Fn("theta_u", "vs.theta_u({R})", dict(R=Arr("vs.rotation([0.1, -0.2, 0.3])", N("R"), extra=(
        ("not_rotation", "2 * np.eye(3)", dom(N("R")), "domain"),)))),
    Fn("rotation", "vs.rotation({theta_u})", dict(theta_u=Arr("[0.1, -0.2, 0.3]", N("theta_u", "θu"), extra=(
        ("huge", "[1e308, 0.0, 0.0]", value("finite(r)", unless=(DOMAIN, N("theta_u", "θu"))), "huge"),
        ("tiny", "[1e-320, 0.0, 0.0]", value("np.allclose(r, np.eye(3))"), "huge"),)))),
    Fn("pose", "vs.pose({t}, {theta_u})", dict(t=Arr("[0.1, 0.2, 1.0]"), theta_u=Arr("[0.1, -0.2, 0.3]", N("theta_u", "θu")))),
    Fn("skew", "vs.skew({v})", dict(v=Arr("[1.0, 2.0, 3.0]"))),
    Fn("twist_transform", "vs.twist_transform({T})", dict(T=pose_arr("cMo", "T"))),
    Fn("exp_se3", "vs.exp_se3({v}, {dt})", dict(v=Arr("[0.1, 0.0, 0.0, 0.0, 0.2, 0.0]", extra=(
        ("huge", "np.full(6, 1e308)", error(f"({FINITE}, {DOMAIN})", N("v")), "huge"),)),
        dt=Num("0.5"))),
    Fn("log_se3", "vs.log_se3({M}, {dt})", dict(M=pose_arr("cMo", "M"), dt=Num("0.5", extra=(("zero", "0.0", dom(N("dt")), "domain"),)))),
]

# Image-plane features from numbers; the depth arguments must be > 0.
Z_BAD = lambda arg: (  # noqa: E731
    ("zero", "0.0", degen(N(arg)), "geometry"),
    ("tiny", "1e-320", error(f"({DEGEN}, {FINITE})", N(arg)), "huge"),
)
FEATURES = [
    Fn("features.point", "vs.features.point({x}, {y}, {Z})", dict(x=Num("0.1"), y=Num("-0.2", n_extra=0),
       Z=Num("0.5", extra=Z_BAD("Z")[1:]))),
    Fn("features.pixel_point", "vs.features.pixel_point({u}, {v}, {Z}, {intrinsics})", dict(
        u=Num("400.0", n_extra=0), v=Num("200.0", n_extra=0), Z=Num("0.7", n_extra=0),
        intrinsics=Arr("(800.0, 800.0, 320.0, 240.0)", N("intrinsics", "px"), bad_shape="x0[:3]", as_tuple=True, skip=_TUPLE_SKIP,
                       extra=(("zero_px", "(0.0, 800.0, 320.0, 240.0)", dom(N("intrinsics", "px")), "domain"),)))),
    Fn("features.zoom_column", "vs.features.zoom_column({u}, {v}, {Z}, {intrinsics}, {focal_length})", dict(
        u=Num("400.0", n_extra=0), v=Num("200.0", n_extra=0), Z=Num("0.7", n_extra=0), intrinsics="(800.0, 800.0, 320.0, 240.0)",
        focal_length=Num("0.008"))),
    Fn("features.line", "vs.features.line({rho}, {theta}, {A}, {B}, {C})", dict(
        rho=Num("0.1"), theta=Num("0.3"), A=Num("0.0", n_extra=0), B=Num("0.0", n_extra=0),
        C=Num("1.0", extra=(("behind", "-1.0", degen(N("A", "B", "C", "plane")), "geometry"),)))),
    Fn("features.segment", "vs.features.segment({x1}, {y1}, {Z1}, {x2}, {y2}, {Z2})", dict(
        x1=Num("-0.1"), y1=Num("0.0", n_extra=0), Z1=Num("1.0"), x2=Num("0.1", n_extra=0),
        y2=Num("0.05", n_extra=0), Z2=Num("1.2", n_extra=0, extra=(("negative", NEG, degen(N("Z2")), "geometry"),)))),
    Fn("features.ellipse", "vs.features.ellipse({xc}, {yc}, {n20}, {n11}, {n02}, {A}, {B}, {C})", dict(
        xc=Num("0.05"), yc=Num("0.0", n_extra=0), n20=Num("0.002", n_extra=0, extra=(
            ("not_an_ellipse", "-0.002", dom(N("n20", "n02", "n11")), "domain"),)),
        n11=Num("0.0", n_extra=0),
        n02=Num("0.003", n_extra=0), A=Num("0.0", n_extra=0), B=Num("0.0", n_extra=0),
        C=Num("1.0"))),
    Fn("features.point_polar", "vs.features.point_polar({rho}, {theta}, {Z})", dict(
        rho=Num("0.2"), theta=Num("0.4", n_extra=0), Z=Num("0.8"))),
    Fn("features.vanishing_point", "vs.features.vanishing_point({x}, {y})", dict(x=Num("0.1"), y=Num("0.2"))),
    Fn("features.vanishing_point_from_lines", "vs.features.vanishing_point_from_lines({rho1}, {theta1}, {rho2}, {theta2})", dict(
        rho1=Num("0.1"), theta1=Num("0.2", n_extra=0), rho2=Num("0.3", n_extra=0),
        theta2=Num("1.2", extra=(("parallel", "0.2", degen(N("theta1", "theta2", "θ1", "θ2")), "geometry"),)))),
    Fn("features.log_depth", "vs.features.log_depth({x}, {y}, {Z}, {Z_star})", dict(
        x=Num("0.1", n_extra=0), y=Num("0.0", n_extra=0), Z=Num("0.6"), Z_star=Num("0.5"))),
]

# Features from arrays (camera frame).
FEATURES_ARRAYS = [
    Fn("features.line_from_planes", "vs.features.line_from_planes({plane1}, {plane2})", dict(
        plane1=Arr("[0.0, 1.0, 0.0, -0.1]"), plane2=Arr("[0.0, 0.2, 1.0, -1.0]", extra=(
            ("parallel", "[0.0, 1.0, 0.0, -0.3]", degen(N("plane1", "plane2", "planes")), "geometry"),)))),
    Fn("features.theta_u", "vs.features.theta_u({theta_u}, {kind})", dict(theta_u=Arr("[0.1, -0.2, 0.3]", N("theta_u", "θu")),
       kind=Num("'cdRc'", finite=False, n_extra=0, extra=(("unknown", "'cRo'", dom(N("kind")), "domain"),)))),
    Fn("features.point_3d", "vs.features.point_3d({X})", dict(X=Arr("[0.1, 0.2, 1.0]"))),
    Fn("features.translation", "vs.features.translation({pose}, {kind})", dict(pose=pose_arr("cMo", "pose", rigid=False),
       kind=Num("'cto'", finite=False, n_extra=0, extra=(("none", "None", error(TYPE, N("kind")), "type"),)))),
    Fn("features.circle", "vs.features.circle({centre}, {normal}, {radius})", dict(
        centre=Arr("[0.05, 0.0, 1.0]"),
        normal=Arr("[0.1, 0.2, 1.0]", extra=(("zero", "[0.0, 0.0, 0.0]", degen(N("normal")), "geometry"),)),
        radius=Num("0.1", extra=(("negative", NEG, dom(N("radius")), "domain"),)))),
    Fn("features.sphere", "vs.features.sphere({centre}, {radius})", dict(
        centre=Arr("[0.05, 0.0, 1.0]", extra=(("behind", "[0.0, 0.0, -1.0]", degen(N("centre", "sphere")), "geometry"),)),
        radius=Num("0.1"))),
    Fn("features.cylinder", "vs.features.cylinder({point}, {direction}, {radius})", dict(
        point=Arr("[0.0, 0.0, 1.0]", extra=(("behind", "[0.0, 0.0, -1.0]", degen(N("point", "cylinder")), "geometry"),)),
        direction=Arr("[1.0, 0.0, 0.0]"),
        radius=Num("0.05", extra=(("inside", "2.0", degen(N("radius", "cylinder")), "geometry"),)))),
    Fn("features.plane", "vs.features.plane({normal}, {D})", dict(
        normal=Arr("[0.0, 0.0, 1.0]"),
        D=Num("1.0"))),
    Fn("features.range", "vs.features.range({d}, {normal}, {origin}, {axis})", dict(
        d=Num("0.8"), normal=Arr("[0.0, 0.0, -1.0]"),
        origin=Arr("[0.0, 0.0, 0.0]", optional=True), axis=Arr("[0.0, 0.0, 1.0]", optional=True, extra=(
            )))),
    Fn("features.affine", "vs.features.affine({params}, {A}, {B}, {C})", dict(
        params=Arr("[0.01, 0.0, 0.0, 0.0, 0.01, 0.0]"), A=Num("0.0", n_extra=0), B=Num("0.0", n_extra=0),
        C=Num("1.0"))),
]

# Moment features of MO (a trapezoid) on a plane 1/Z = A x + B y + C.
_BEHIND_PLANE = degen(N("A", "B", "C", "plane"))
MOMENT_FEATURES = [
    Fn("features.moment", "vs.features.moment({moments}, {i}, {j}, {A}, {B}, {C})", dict(
        moments=Num("MO", finite=False, n_extra=0, extra=(("not_moments", "TRAPEZOID", error(TYPE, N("moments")), "type"),)),
        i=Num("2", finite=False, n_extra=0, extra=(("order_7", "7", dom(N("i")), "count"),)),
        j=Num("1", finite=False, n_extra=0),
        A=Num("0.0", n_extra=0), B=Num("0.0", n_extra=0), C=Num("2.0"))),
    Fn("features.centered_moment", "vs.features.centered_moment({moments}, {i}, {j}, {A}, {B}, {C})", dict(
        moments=Num("MO", finite=False, n_extra=0),
        i=Num("1", finite=False, n_extra=0, extra=(("huge", "2**70", error(BIG_INT, N("i")), "count"),)),
        j=Num("1", finite=False, n_extra=0), A=Num("0.0", n_extra=0), B=Num("0.0", n_extra=0),
        C=Num("2.0", n_extra=0))),
    Fn("features.area", "vs.features.area({moments}, {A}, {B}, {C})", dict(
        moments=Num("MO", finite=False, n_extra=0), A=Num("0.0"), B=Num("0.0", n_extra=0),
        C=Num("2.0", extra=(("behind", "-2.0", _BEHIND_PLANE, "geometry"),)))),
    Fn("features.centroid", "vs.features.centroid({moments}, {A}, {B}, {C})", dict(
        moments=Num("MO", finite=False, n_extra=0), A=Num("0.0", n_extra=0), B=Num("0.0"),
        C=Num("2.0", extra=(("behind", "-2.0", _BEHIND_PLANE, "geometry"),)))),
    Fn("features.orientation", "vs.features.orientation({moments}, {A}, {B}, {C})", dict(
        moments=Num("MO", finite=False, n_extra=0, extra=(("disc", "vs.moments.polygon([[0.1*np.cos(a), 0.1*np.sin(a)] for a in np.linspace(0, 2*np.pi, 64, endpoint=False)])",
                                                          degen(N("moments", "orientation", "alpha", "α")), "geometry"),)),
        A=Num("0.0", n_extra=0), B=Num("0.0", n_extra=0), C=Num("2.0", n_extra=0))),
    Fn("features.area_normalized", "vs.features.area_normalized({moments}, {A}, {B}, {C}, {Z_star}, {a_star})", dict(
        moments=Num("MO", finite=False, n_extra=0), A=Num("0.0", n_extra=0), B=Num("0.0", n_extra=0), C=Num("2.0", n_extra=0),
        Z_star=Num("0.5", extra=(("zero", "0.0", error(f"({DEGEN}, {DOMAIN})", N("Z_star")), "domain"),)),
        a_star=Num("0.02", optional=True))),
    Fn("features.centroid_normalized", "vs.features.centroid_normalized({moments}, {A}, {B}, {C}, {Z_star}, {a_star})", dict(
        moments=Num("MO", finite=False, n_extra=0), A=Num("0.0", n_extra=0), B=Num("0.0", n_extra=0), C=Num("2.0", n_extra=0),
        Z_star=Num("0.5"),
        a_star=Num("0.02", optional=True))),
]

MOMENTS = [
    Fn("Moments", "vs.Moments({vertices}, {kind})", dict(
        vertices=Arr("TRAPEZOID", N("vertices"), bad_shape="np.column_stack([x0, x0[:, :1]])", extra=(
            ("self_intersecting", "BOWTIE", degen(N("vertices", "polygon")), "geometry"),
            ("zero_area", "[[0.0, 0.0], [0.1, 0.1], [0.2, 0.2]]", degen(N("vertices", "polygon")), "geometry"),
            ("two_vertices", "[[0.0, 0.0], [0.1, 0.1]]", error(f"({SHAPE}, {DEGEN})", N("vertices", "polygon")), "shape"))),
        kind=Num("'polygon'", finite=False, n_extra=0))),
    Fn("moments.points", "vs.moments.points({points})", dict(points=Arr("TRAPEZOID", N("points"), bad_shape="x0[:, :1]"))),
    Fn("Moments.m", "MO.m({i}, {j})", dict(
        i=Num("1", finite=False, n_extra=0, extra=(("negative", "-1", error(BIG_INT, N("i")), "count"),)),
        j=Num("0", finite=False, n_extra=0))),
    Fn("Moments.mu", "MO.mu({i}, {j})", dict(
        i=Num("2", finite=False, n_extra=0, extra=(("order_7", "7", dom(N("i")), "count"),)),
        j=Num("0", finite=False, n_extra=0))),
    Fn("Moments.alpha_with_reference", "MO.alpha_with_reference({reference})", dict(
        reference=Num("MO", finite=False, n_extra=0))),
]

FEATURE_CLASS = [
    Fn("Feature", "vs.Feature({name}, {s}, {L}, {angles})", dict(
        name=Num("'f'", finite=False, n_extra=0),
        s=Arr("[0.1, 0.2]", N("s")), L=Arr("np.ones((2, 6))", N("L")),
        angles=Num("[1]", finite=False, optional=True, n_extra=0, extra=(
            ("out_of_range", "[5]", error(f"({SHAPE}, {DOMAIN})", N("angles", "angle index")), "domain"),
            ("mask_wrong_length", "[True, False, True]", error(SHAPE, N("angles")), "shape"))))),
    Fn("Feature.error", "vs.features.point(0.1, 0.2, 1.0).error({desired})", dict(desired=Num(
        "vs.features.point(0.0, 0.0, 1.0)", finite=False, n_extra=0, extra=(
            ("other_feature", "vs.features.line(0.1, 0.2, 0.0, 0.0, 1.0)", error(f"({SHAPE}, {DOMAIN})", N("desired")), "domain"),)))),
]

GAIN = [
    Fn("Gain", "vs.Gain({lambda_zero})", dict(lambda_zero=Num("0.5", N("lambda_zero", "λ", "gain"), extra=(
        ), n_extra=2))),
    Fn("Gain.adaptive", "vs.Gain.adaptive({lambda_zero}, {lambda_infinity}, {slope_zero}, {input})", dict(
        lambda_zero=Num("4.0", N("lambda_zero", "λ(0)", "λ0")), lambda_infinity=Num("0.4", N("lambda_infinity", "λ(∞)", "λ∞"), n_extra=0),
        slope_zero=Num("30.0", N("slope_zero", "λ'(0)", "λ'0")),
        input=Num("'velocity'", finite=False, n_extra=0, extra=(("unknown", "'speed'", dom(N("input")), "domain"),)))),
    Fn("Gain.__call__", "vs.Gain.adaptive(4.0, 0.4, 30.0)({x})", dict(x=Num("0.2", skip=("inf",), extra=(
        ("negative", NEG, dom(N("x")), "domain"),)))),
    Fn("Gain.value", "vs.Gain.adaptive(4.0, 0.4, 30.0).value({x})", dict(x=Num("0.2", n_extra=2, skip=("inf",)))),
]

_SERVO_NAMES = {"gain": N("gain", "λ")}
SERVO = [
    Fn("Servo", "vs.Servo({gain}, {interaction}, {inversion}, {damping})", dict(
        gain=Num("0.5", N("gain", "λ"), extra=(("bad_tuple", "(1.0, 2.0)", error(f"({TYPE}, {SHAPE}, {DOMAIN})", N("gain")), "type"),)),
        interaction=Num("'current'", finite=False, n_extra=0, extra=(("unknown", "'future'", dom(N("interaction")), "domain"),)),
        inversion=Num("'dls'", finite=False, n_extra=0),
        damping=Num("0.1", N("damping", "μ"), extra=(("negative", NEG, dom(N("damping", "μ")), "domain"),)))),
    Fn("Servo.options", "vs.Servo(0.5, rank_tolerance={rank_tolerance}, diagnostics={diagnostics}, mu={mu}, kernel_threshold={kernel_threshold})", dict(
        rank_tolerance=Num("1e-6", N("rank_tolerance", "rank tolerance"), extra=(("negative", "-1e-6", dom(N("rank_tolerance", "rank tolerance")), "domain"),)),
        diagnostics=Num("'basic'", finite=False, n_extra=0),
        mu=Num("4.0", N("mu", "μ")),
        kernel_threshold=Num("0.01", N("kernel_threshold", "kernel threshold"), n_extra=0))),
    Fn("Servo.step", "servo.step({s}, {s_star}, {L}, {L_star})", setup="servo = vs.Servo(0.5, 'mean')", args=dict(
        s=Arr("S", N("s", "L", "s_star"), n_extra=3, extra=(("huge", "np.full(8, 1e308)", value("finite(r)", unless=(FINITE, N("s", "e"))), "huge"),)),
        s_star=Arr("S_STAR", N("s_star", "s*"), n_extra=3), L=Arr("LS", N("L", "L_s"), n_extra=3, bad_shape="x0[:, :5]"),
        L_star=Arr("LS_STAR", N("L_star", "L*", "L_s*"), n_extra=3, bad_shape="x0[:6]"))),
    Fn("Servo.step.angles", "servo.step(S, S_STAR, LS, None, {angles})", setup="servo = vs.Servo(0.5)", args=dict(
        angles=Num("[1]", finite=False, n_extra=0, extra=(
            ("mask_wrong_length", "np.array([True, False, True])", error(SHAPE, N("angles")), "shape"),
            ("index_out_of_range", "[8]", error(f"({SHAPE}, {DOMAIN})", N("angles")), "domain"),
            ("float_mask", "np.full(8, 0.5)", error(f"({TYPE}, {SHAPE})", N("angles")), "type"))))),
    Fn("Servo.step.de_dt", "servo.step(S, S_STAR, LS, de_dt={de_dt})", setup="servo = vs.Servo(0.5)", args=dict(
        de_dt=Arr("np.full(6, 0.01)", N("de_dt", "∂e/∂t"), optional=True))),
    Fn("Servo.step.t", "servo.step(S, S_STAR, LS, t={t}, e_dot_0={e_dot_0})", setup="servo = vs.Servo(0.5)", args=dict(
        t=Num("0.0", optional=True, extra=(("negative", "-1.0", dom(N("t")), "domain"),)),
        e_dot_0=Arr("np.full(6, 0.01)", N("e_dot_0", "ė(0)"), optional=True))),
    Fn("Servo.step_points", "servo.step_points({current}, {desired})", setup="servo = vs.Servo(0.5)", args=dict(
        current=Arr("CUR", N("current"), bad_shape="x0[:, :2]", extra=(("behind", "CUR * [1, 1, -1]", degen(N("current")), "geometry"),)),
        desired=Arr("DES", N("desired"), bad_shape="x0[:3]"))),
    Fn("Servo.positivity", "servo.positivity({L_true})", setup="servo = vs.Servo(0.5, 'desired')\nservo.step(S, S_STAR, LS, LS_STAR)", args=dict(
        L_true=Arr("LS", N("L_true", "true interaction matrix"), bad_shape="x0[:6]"))),
    Fn("Servo.set_interaction", "servo.set_interaction({L})", setup="servo = vs.Servo(0.5, 'user')", args=dict(L=Arr("LS_STAR", N("L"), bad_shape="x0[:, :5]"))),
    Fn("Servo.set_combination", "servo.set_combination({C})", setup="servo = vs.Servo(0.5, 'current', 'user')", args=dict(
        C=Arr("np.linalg.pinv(LS_STAR)", N("C"), bad_shape="x0[:5]"))),
    Fn("Servo.gain.setter", "setattr(servo, 'gain', {gain})", setup="servo = vs.Servo(0.5)", args=dict(
        gain=Num("0.7", N("gain", "λ"), extra=(("negative", NEG, dom(N("gain", "λ")), "domain"),)))),
]

JOINT_SERVO = [
    Fn("JointServo", "vs.JointServo({dof}, {gain}, limits={limits})", dict(
        dof=Num("2", finite=False, n_extra=0, extra=(("zero", "0", error(f"({SHAPE}, {DOMAIN})", N("dof")), "count"),
                                                     ("float", "2.5", error(TYPE, N("dof")), "type"))),
        gain=Num("0.5", N("gain", "λ"), n_extra=0),
        limits=Arr("[1.0, 1.0]", N("limits", "joint velocity limits"), optional=True, extra=(
            )))),
    Fn("JointServo.step", "servo.step({s}, S_STAR, LS, cVe={cVe}, eJe={eJe})", setup="servo = vs.JointServo(2, 0.5)", args=dict(
        s=Arr("S", N("s", "L", "s_star"), n_extra=1), cVe=Arr("np.eye(6)", N("cVe"), optional=True, bad_shape="x0[:5]"),
        eJe=Arr("ROBOT.jacobian(Q, 'tip')", N("eJe"), optional=True, bad_shape="x0[:, :1]"))),
    Fn("JointServo.step.configuration", "servo.step(S, S_STAR, LS, configuration={configuration}, cVf=np.eye(6), fJe={fJe})",
       setup="servo = vs.JointServo(2, 0.5)", args=dict(
           configuration=Num("'eye_to_hand_cVf_fJe'", finite=False, n_extra=0),
           fJe=Arr("ROBOT.jacobian(Q)", N("fJe"), bad_shape="x0[:5]", n_extra=1))),
    Fn("JointServo.set_interaction", "servo.set_interaction({L})", setup="servo = vs.JointServo(2, 0.5, 'user')", args=dict(
        L=Arr("LS", N("L"), bad_shape="x0[:, :5]", n_extra=1))),
]

CLOSED_FORM = [
    Fn("PBVS", "vs.PBVS({kind}, {gain}, rotation={rotation})", dict(
        kind=Num("'cdtc'", finite=False, n_extra=0),
        gain=Num("0.5", N("gain", "λ"), n_extra=0, extra=(("zero", "0.0", dom(N("gain", "λ")), "domain"),)),
        rotation=Num("'cdRc'", finite=False, n_extra=0))),
    Fn("PBVS.step", "vs.PBVS().step({cMo}, {cdMo})", dict(cMo=pose_arr("cMo", "cMo"), cdMo=pose_arr("cdMo", "cdMo", rigid=False))),
    Fn("TwoHalfD.step", "vs.TwoHalfD(0.5).step({cMo}, {cdMo}, {origin}, {origin_star})", dict(
        cMo=pose_arr("cMo", "cMo", rigid=False, n_extra=1), cdMo=Arr("cdMo", N("cdMo"), at=3, bad_shape="x0[:3]", n_extra=1),
        origin=Arr("xyz(np.zeros((1, 3)), cMo)[0]", N("origin"), optional=True, extra=(("behind", "[0.0, 0.0, -1.0]", degen(N("origin")), "geometry"),)),
        origin_star=Arr("xyz(np.zeros((1, 3)), cdMo)[0]", N("origin_star"), optional=True, n_extra=1))),
    Fn("TwoHalfDSecond.step", "vs.TwoHalfDSecond(0.5).step({cMo}, {cdMo}, {origin})", dict(
        cMo=Arr("cMo", N("cMo"), at=3, bad_shape="x0[:3]", n_extra=1), cdMo=pose_arr("cdMo", "cdMo", rigid=False, n_extra=1),
        origin=Arr("xyz(np.zeros((1, 3)), cMo)[0]", N("origin"), optional=True, n_extra=1))),
]

CAMERA = [
    Fn("Camera", "vs.Camera({px}, 800.0, {u0}, 240.0, {width}, {height}, {k_ud})", dict(
        px=Num("800.0"), u0=Num("320.0", n_extra=0),
        width=Num("640", finite=False, n_extra=0, extra=(("negative", "-640", error(BIG_INT, N("width")), "count"),
                                                         ("huge", "2**70", error(BIG_INT, N("width")), "count"),
                                                         ("float", "640.5", error(TYPE, N("width")), "type"))),
        height=Num("480", finite=False, n_extra=0),
        k_ud=Num("0.0", n_extra=1, extra=(("huge", "1e308", dom(N("k_ud", "distortion")), "huge"),)))),
    Fn("Camera.project", "cam.project({points})", dict(points=Arr("[[0.1, 0.0, 1.0], [0.0, -0.1, 2.0]]", N("points"), skip=("empty",), extra=(
        ("empty", "np.zeros((0, 3))", value("r.shape == (0, 2)"), "shape"),
        ("behind", "[[0.1, 0.0, -1.0]]", degen(N("points")), "geometry"))))),
    Fn("Camera.pixel", "cam.pixel({xy})", dict(xy=Arr("[[0.1, 0.0], [0.0, -0.1]]", N("xy"), bad_shape="np.column_stack([x0, x0])"))),
    Fn("Camera.normalized", "cam.normalized({uv})", dict(uv=Arr("[[400.0, 200.0], [10.0, 470.0]]", N("uv")))),
    Fn("Camera.sees", "cam.sees({points})", dict(points=Arr("[[0.1, 0.0, 1.0], [0.0, -0.1, 2.0]]", N("points")))),
]

_SIM = "vs.simulate_points({points}, {cMo}, {cdMo}, {law}, gain={gain}, dt={dt}, iterations={iterations}, stop_error={stop_error})"
SIMULATE = [
    Fn("simulate_points", _SIM, dict(
        points=Arr("P", N("points"), n_extra=3, extra=(("behind", "P - [0, 0, 5.0]", degen(N("cMo", "points")), "geometry"),)),
        cMo=pose_arr("cMo", "cMo", n_extra=3), cdMo=pose_arr("cdMo", "cdMo", rigid=False),
        law=Num("'ibvs'", finite=False, n_extra=0, extra=(("none", "None", error(TYPE, N("law")), "type"),)),
        gain=Num("0.5", N("gain", "λ"), extra=(("negative", NEG, dom(N("gain", "λ")), "domain"),)),
        dt=Num("0.04", n_extra=2, extra=(("negative", "-0.04", dom(N("dt")), "domain"),)),
        iterations=Num("20", finite=False, n_extra=0, extra=(
            ("negative", "-1", error(BIG_INT, N("iterations")), "count"),
            ("float", "20.5", error(TYPE, N("iterations")), "type"),
            ("huge_int", "2**70", error(BIG_INT, N("iterations")), "count"))),
        stop_error=Num("None", optional=True, extra=(("negative", "-1.0", dom(N("stop_error")), "domain"),)))),
    Fn("simulate_points.options", "vs.simulate_points(P, cMo, cdMo, 'ibvs', iterations=10, model_intrinsics={model_intrinsics}, depth_scale={depth_scale}, noise={noise}, seed={seed}, target_twist={target_twist}, integration={integration}, substeps={substeps}, camera={camera}, quantize={quantize})", dict(
        model_intrinsics=Arr("(800.0, 800.0, 320.0, 240.0)", N("model_intrinsics"), optional=True, bad_shape="x0[:3]",
                             as_tuple=True, skip=_TUPLE_SKIP, extra=(("zero", "(0.0, 0.0, 0.0, 0.0)", dom(N("model_intrinsics", "px")), "domain"),)),
        depth_scale=Num("1.0", extra=(("negative", "-1.0", dom(N("depth_scale")), "domain"),)),
        noise=Num("0.0"),
        seed=Num("0", finite=False, n_extra=0, extra=(("huge", "2**64", error(BIG_INT, N("seed")), "count"),)),
        target_twist=Arr("np.zeros(6)", N("target_twist"), optional=True),
        integration=Num("'exponential'", finite=False, n_extra=0),
        substeps=Num("4", finite=False, n_extra=0, extra=(("negative", "-4", error(BIG_INT, N("substeps")), "count"),)),
        camera=Num("cam", finite=False, optional=True, n_extra=0, extra=(("not_camera", "'camera'", error(TYPE, N("camera")), "type"),)),
        quantize=Num("False", finite=False, n_extra=0, extra=(("str", "'yes'", error(TYPE, N("quantize")), "type"),)))),
    Fn("simulate_task", "vs.simulate_task({features}, cMo, cdMo, iterations=10, secondary_velocity={secondary_velocity}, projector={projector})", dict(
        features=Num("[('points', P)]", finite=False, n_extra=0, extra=(
            ("empty", "[]", error(SHAPE, N("features", "feature stack")), "shape"),
            ("nan_points", "[('points', np.full((4, 3), np.nan))]", error(FINITE, N("features", "points")), "nonfinite"),
            ("sphere_negative_radius", "[('sphere', [0, 0, 0], -0.1)]", dom(N("radius")), "domain"),
            ("circle_zero_normal", "[('circle', [0, 0, 0], [0, 0, 0], 0.05)]", degen(N("normal")), "geometry"),
            ("moments_bowtie", "[('moments', np.column_stack([BOWTIE, np.zeros(4)]))]", degen(N("moments", "polygon")), "geometry"),
            ("lines_collinear", "[('lines', COLLINEAR3)]", degen(N("lines", "polygon")), "geometry"),
            ("str", "'points'", error(TYPE, N("features")), "type"),
            ("callable_nan", "[lambda M: (np.full(2, np.nan), np.ones((2, 6)))]", error(FINITE, N("features", "feature", "s")), "nonfinite"),
            ("callable_raises", "[lambda M: 1 / 0]", error("ZeroDivisionError", "division"), "type"),
            ("callable_not_pair", "[lambda M: 'abc']", error(f"({TYPE}, {SHAPE})", N("features", "feature")), "type"))),
        secondary_velocity=Arr("np.zeros(6)", N("secondary_velocity"), optional=True),
        projector=Num("'classic'", finite=False, n_extra=0))),
    Fn("simulate_lines", "vs.simulate_lines({points}, cMo, cdMo, iterations=10)", dict(points=Arr("P", N("points", "polygon"), extra=(
        ("collinear", "COLLINEAR3", degen(N("points", "polygon", "lines")), "geometry"),)))),
    Fn("simulate_sphere_hybrid", "vs.simulate_sphere_hybrid(None, {centre_star}, {radius}, {secondary_velocity}, iterations=10, dt={dt})", dict(
        centre_star=Arr("(0.0, 0.0, 1.0)", N("centre_star"), skip=("fortran", "empty"), extra=(("behind", "(0.0, 0.0, -1.0)", degen(N("centre_star")), "geometry"),)),
        radius=Num("0.1", extra=(("negative", "-0.1", dom(N("radius")), "domain"),)),
        secondary_velocity=Arr("(0.2, 0.0, 0.0, 0.0, 0.0, 0.0)", N("secondary_velocity"), skip=("fortran",)),
        dt=Num("0.04", n_extra=0))),
    Fn("simulate_batch", "vs.simulate_batch({runs}, workers={workers}, keep_going={keep_going})", dict(
        runs=Num("[dict(points=P, cMo=cMo, cdMo=cdMo, law='ibvs', iterations=5)]", finite=False, n_extra=0, extra=(
            ("unknown_option", "[dict(points=P, cMo=cMo, cdMo=cdMo, law='ibvs', bogus=1)]", error(TYPE, N("bogus")), "type"),
            ("not_dicts", "[1, 2]", error(TYPE, N("runs")), "type"))),
        workers=Num("2", finite=False, n_extra=0, extra=(("zero", "0", dom(N("workers")), "count"),)),
        keep_going=Num("False", finite=False, n_extra=0))),
    Fn("convergence_map", "vs.convergence_map(P, {initial}, {cdMo}, 'ibvs', iterations=30, tol={tol}, progress={progress})", dict(
        initial=Arr("np.stack([cMo, CMO])", N("initial"), at=3, bad_shape="x0[0]", skip=("empty",), extra=(
            ("empty", "np.zeros((0, 4, 4))", value("len(r) == 0"), "shape"),)),
        cdMo=pose_arr("cdMo", "cdMo", rigid=False, n_extra=1), tol=Num("1e-3", extra=(("negative", "-1.0", dom(N("tol")), "domain"),)),
        progress=Num("False", finite=False, n_extra=0, extra=(("not_callable", "'yes'", error(TYPE, N("progress")), "type"),)))),
    Fn("calibration_study", "vs.calibration_study(P, cMo, cdMo, 'ibvs', iterations=20, runs={runs}, focal={focal}, principal_point={principal_point}, depth={depth}, seed={seed})", dict(
        runs=Num("4", finite=False, n_extra=0, extra=(("zero", "0", value("len(r) == 0"), "count"), ("huge", "10**12", error(f"({DOMAIN}, MemoryError)", N("runs")), "count"))),
        focal=Num("0.05", extra=(("negative", "-0.05", dom(N("focal")), "domain"),)),
        principal_point=Num("5.0", n_extra=0),
        depth=Num("0.1", n_extra=0), seed=Num("0", finite=False, n_extra=0))),
]

_NO_LIMIT = "urdf(joint('j1', 'revolute', 'base', 'l1', limit=False), links=('base', 'l1'))"
ROBOT_FNS = [
    Fn("Robot", "vs.Robot({urdf}, {base_link}, {tip_link})", dict(
        urdf=Num("URDF", finite=False, n_extra=0),
        base_link=Num("'base'", finite=False, n_extra=0, extra=(("unknown", "'nope'", error(URDF, N("nope", "base_link", "base")), "urdf"),)),
        tip_link=Num("'tool'", finite=False, n_extra=0, extra=(("equals_base", "'base'", value("r.dof == 0", unless=(URDF, N("tip_link", "tip", "base"))), "urdf"),
                                                               ("bytes", "b'tool'", error(TYPE, N("tip_link")), "type"))))),
    Fn("Robot.fkine", "ROBOT.fkine({q})", dict(q=Arr("Q", N("q"), n_extra=3, bad_shape="x0[:1]", extra=(
        )))),
    Fn("Robot.link_pose", "ROBOT.link_pose({q}, {link})", dict(q=Arr("Q", N("q"), bad_shape="x0[:1]"), link=Num(
        "'l1'", finite=False, n_extra=0, extra=(("unknown", "'nope'", dom(N("link", "nope")), "domain"),)))),
    Fn("Robot.jacobian", "ROBOT.jacobian({q}, {frame})", dict(q=Arr("Q", N("q"), bad_shape="np.zeros(3)"), frame=Num(
        "'base'", finite=False, n_extra=0))),
    Fn("Robot.within_limits", "ROBOT.within_limits({q})", dict(q=Arr("Q", N("q"), bad_shape="x0[:1]"))),
    Fn("Robot.clamp", "ROBOT.clamp({q})", dict(q=Arr("Q", N("q"), bad_shape="x0[:1]"))),
    Fn("Robot.integrate", "ROBOT.integrate({q}, {qdot}, {dt})", dict(q=Arr("Q", N("q"), bad_shape="x0[:1]", n_extra=1),
       qdot=Arr("[0.1, -0.2]", N("qdot", "q̇"), bad_shape="x0[:1]"),
       dt=Num("0.04", extra=(("negative", "-0.04", dom(N("dt")), "domain"),)))),
    Fn("Robot.set_camera", "ROBOT.set_camera(eMc={eMc})", dict(eMc=pose_arr("vs.pose([0.0, 0.05, 0.1], [0.0, 0.0, 1.5])", "eMc"))),
    Fn("Robot.camera_pose", "ROBOT.camera_pose({q})", dict(q=Arr("Q", N("q"), bad_shape="x0[:1]")), setup="ROBOT.set_camera(eMc=np.eye(4))"),
    Fn("Robot.camera_jacobian", "ROBOT.camera_jacobian({q})", dict(q=Arr("Q", N("q"), bad_shape="x0[:1]")), setup="ROBOT.set_camera(fMc=CMO)"),
    Fn("Robot.from_urdf", "vs.Robot.from_urdf({path}, 'base', 'tool')", dict(path=Num("path", finite=False, n_extra=0, extra=(
        ("none", "None", error(TYPE, N("path")), "type"),
        ("directory", "tempfile.gettempdir()", error(URDF, re.escape("/tmp") + "|" + N("path")), "urdf"),
        ("binary", "sys.executable", error(URDF, N("path", "UTF-8", "utf-8") + "|" + re.escape("python")), "urdf"))))),
    Fn("Robot.ur5e_like", "vs.Robot.ur5e_like({tip_link})", dict(tip_link=Num("'tool0'", finite=False, n_extra=0, extra=(
        ("unknown", "'nope'", error(URDF, N("nope", "tip_link")), "urdf"),)))),
]
# Robot.from_urdf reads a file written first.
ROBOT_FNS[-2].setup = ("path = os.path.join(tempfile.mkdtemp(), 'probe.urdf')\n"
                       "with open(path, 'w') as f:\n    f.write(URDF)")

_UR = "robot, fMo, q0, q_star = ur_setup()"
SIMULATE_ROBOT = [
    Fn("simulate_robot", "vs.simulate_robot({robot}, P, {q0}, {q_star}, fMo={fMo}, dt={dt}, iterations={iterations}, stop_error={stop_error}, configuration={configuration}, inversion={inversion})", setup=_UR, args=dict(
        robot=Num("robot", finite=False, n_extra=0, extra=(("str", "'ur5e'", error(TYPE, N("robot")), "type"),)),
        q0=Arr("q0", N("q0"), bad_shape="x0[:5]", n_extra=3),
        q_star=Arr("q_star", N("q_star"), bad_shape="x0[:5]", optional=True),
        fMo=pose_arr("fMo", "fMo", rigid=False, n_extra=1),
        dt=Num("0.04", extra=(("negative", "-0.04", dom(N("dt")), "domain"),)),
        iterations=Num("20", finite=False, n_extra=0),
        stop_error=Num("None", optional=True, n_extra=0),
        configuration=Num("None", finite=False, optional=True, n_extra=0, extra=(("unknown", "'eye_on_hand'", dom(N("configuration")), "domain"),)),
        inversion=Num("'pinv'", finite=False, n_extra=0, extra=(("dls_without_damping", "'dls'", dom(N("damping")), "domain"),)))),
]

HYBRID = [
    Fn("Secondary.velocity", "vs.Secondary.velocity({v})", dict(v=Arr("np.full(6, 0.1)", N("v"), bad_shape="np.zeros(17)", extra=(
        )))),
    Fn("Secondary.gradient", "vs.Secondary.gradient({gradient}, {weight})", dict(gradient=Arr("np.full(7, 0.1)", N("gradient"), bad_shape="np.zeros(17)"),
       weight=Num("1.0"))),
    Fn("Secondary.task", "vs.Secondary.task({e2}, {de2_dt})", dict(e2=Arr("np.full(6, 0.1)", N("e2"), n_extra=1),
       de2_dt=Arr("np.zeros(6)", N("de2_dt"), bad_shape="np.zeros(5)"))),
    Fn("JointLimits", "vs.JointLimits({q_min}, {q_max}, rho={rho}, rho1={rho1}, lambda_tune={lambda_tune})", dict(
        q_min=Arr("-np.ones(3)", N("q_min"), bad_shape="np.ones(2)", extra=(("above_max", "np.full(3, 2.0)", dom(N("q_min", "q_max")), "domain"),)),
        q_max=Arr("np.ones(3)", N("q_max"), bad_shape="np.ones(17)", n_extra=1),
        rho=Num("0.1", N("rho", "ρ"), extra=(("above_half", "0.6", dom(N("rho", "ρ")), "domain"),)),
        rho1=Num("0.3", N("rho1", "ρ1", "ρ₁")),
        lambda_tune=Num("0.7", N("lambda_tune", "λ_tune"), n_extra=0))),
    Fn("JointLimits.from_robot", "vs.JointLimits.from_robot({robot})", dict(robot=Num("ROBOT", finite=False, n_extra=0, extra=(
        )))),
    Fn("JointLimits.thresholds", "vs.JointLimits(-np.ones(3), np.ones(3)).thresholds({i})", dict(i=Num("0", finite=False, n_extra=0, extra=(
        ("out_of_range", "3", error(f"({DOMAIN}, IndexError)", N("i", "joint index")), "count"),)))),
    Fn("JointLimits.cost", "vs.JointLimits(-np.ones(3), np.ones(3)).cost({q})", dict(q=Arr("[0.95, 0.0, 0.1]", N("q"), bad_shape="np.zeros(4)"))),
    Fn("JointLimits.cost_gradient", "vs.JointLimits(-np.ones(3), np.ones(3)).cost_gradient({q})", dict(q=Arr("[0.95, 0.0, 0.1]", N("q")))),
    Fn("JointLimits.velocity", "vs.JointLimits(-np.ones(3), np.ones(3)).velocity({q}, {qdot1}, {P})", dict(
        q=Arr("[0.95, 0.0, 0.1]", N("q"), n_extra=1), qdot1=Arr("[0.1, 0.0, 0.0]", N("qdot1", "q̇1", "q̇₁"), n_extra=1),
        P=Arr("np.eye(3)", N("P"), bad_shape="np.eye(4)"))),
    Fn("HybridTask", "vs.HybridTask({gain}, {projector}, e0={e0}, e1={e1}, dof={dof})", dict(
        gain=Num("0.5", N("gain", "λ"), n_extra=0),
        projector=Num("'classic'", finite=False, n_extra=0),
        e0=Num("0.1", N("e0", "e₀"), extra=(("above_e1", "0.9", dom(N("e0", "e1", "e₀", "e₁")), "domain"),)),
        e1=Num("0.7", N("e1", "e₁"), n_extra=0),
        dof=Num("6", finite=False, n_extra=0))),
    Fn("HybridTask.step", "vs.HybridTask(0.5).step({error}, {J}, {secondary}, {de1_dt})", dict(
        error=Arr("S - S_STAR", N("error"), n_extra=1), J=Arr("LS", N("J"), bad_shape="x0[:, :5]"),
        secondary=Num("vs.Secondary.velocity(np.full(6, 0.1))", finite=False, optional=True, n_extra=0, extra=(
            ("wrong_dof", "vs.Secondary.velocity(np.full(5, 0.1))", error(SHAPE, N("secondary")), "shape"),
            ("array", "np.full(6, 0.1)", error(TYPE, N("secondary")), "type"))),
        de1_dt=Arr("np.zeros(8)", N("de1_dt"), optional=True, bad_shape="np.zeros(7)", n_extra=1))),
    Fn("HybridTask.joint_limit_avoidance", "task.joint_limit_avoidance({limits}, {q})", setup="task = vs.HybridTask(0.5)\ntask.step(S - S_STAR, LS)", args=dict(
        limits=Num("vs.JointLimits(-np.ones(6), np.ones(6))", finite=False, n_extra=0, extra=(
            ("wrong_dof", "vs.JointLimits(-np.ones(3), np.ones(3))", error(SHAPE, N("limits", "q")), "shape"),)),
        q=Arr("np.full(6, 0.5)", N("q"), bad_shape="np.zeros(5)", n_extra=1))),
    Fn("VirtualLink", "vs.VirtualLink({L}, {rank_tolerance})", dict(L=Arr("vs.features.sphere([0.0, 0.0, 1.0], 0.1).L", N("L"), bad_shape="x0[:, :5]"),
       rank_tolerance=Num("1e-6", N("rank_tolerance", "rank tolerance")))),
    Fn("VirtualLink.contains", "vs.VirtualLink(vs.features.sphere([0.0, 0.0, 1.0], 0.1).L).contains({twist}, {tolerance})", dict(
        twist=Arr("[0.0, 0.0, 0.0, 0.1, 0.0, 0.0]", N("twist")), tolerance=Num("1e-9"))),
]

ESTIMATION = [
    Fn("estimate_pose", "vs.estimate_pose({points_2d}, {points_3d})", dict(
        points_2d=Arr("PE2", N("points_2d", "image points"), n_extra=3, bad_shape="x0[:5]"),
        points_3d=Arr("PE3", N("points_3d", "object points"), n_extra=3, bad_shape="x0[:, :2]", extra=(
            ("collinear", "np.column_stack([np.linspace(-0.1, 0.1, 6), np.zeros(6), np.zeros(6)])", degen(N("points_3d", "object points")), "geometry"),
            ("coincident", "np.zeros((6, 3))", degen(N("points_3d", "object points")), "geometry"))))),
    Fn("estimate_pose.K", "vs.estimate_pose(PE2_PX, PE3, {K})", dict(K=Arr("K", N("K"), at=2, bad_shape="x0[:2]", extra=(
        ("transposed", "K.T", dom(N("K")), "domain"),)))),
    Fn("estimate_pose.options", "vs.estimate_pose(PE2_PX, PE3, intrinsics={intrinsics}, ransac={ransac}, max_trials={max_trials}, confidence={confidence}, min_inliers={min_inliers}, max_iterations={max_iterations}, tolerance={tolerance})", dict(
        intrinsics=Arr("(800.0, 810.0, 320.0, 240.0)", N("intrinsics"), bad_shape="x0[:3]", as_tuple=True, skip=_TUPLE_SKIP),
        ransac=Num("2.0", extra=(("negative", "-2.0", dom(N("ransac")), "domain"),)),
        max_trials=Num("200", finite=False, n_extra=0),
        confidence=Num("0.99", extra=(("above_one", "1.5", dom(N("confidence")), "domain"),)),
        min_inliers=Num("4", finite=False, n_extra=0, extra=(("too_many", "1000", error(f"({DOMAIN})", N("min_inliers")), "count"),)),
        max_iterations=Num("50", finite=False, n_extra=0),
        tolerance=Num("1e-10"))),
    Fn("refine_pose", "vs.refine_pose({points_2d}, {points_3d}, {cMo})", dict(
        points_2d=Arr("PE2", N("points_2d", "image points"), n_extra=1), points_3d=Arr("PE3", N("points_3d", "object points"), n_extra=1, bad_shape="x0[:4]"),
        cMo=pose_arr("PE_M @ vs.pose([0.01, 0.0, 0.02], [0.02, 0.0, 0.0])", "cMo", rigid=False, extra=(
            ("behind", "BEHIND", degen(N("cMo", "object points")), "geometry"),)))),
    Fn("calibrate_eye_in_hand", "vs.calibrate_eye_in_hand({fMe}, {cMo})", setup="fMe, cMo_ = handeye()", args=dict(
        fMe=Arr("fMe", N("fMe"), at=3, bad_shape="x0[:4]", n_extra=3, extra=(
            ("two_poses", "fMe[:2]", error(f"({SHAPE}, {DEGEN})", N("fMe")), "shape"),
            ("one_axis", "np.stack([vs.pose([0.1 * k, 0, 0], [0, 0, 0.3 * k]) for k in range(6)])",
             error(f"({DEGEN}, {SOLVER})", N("fMe", "cMo", "robot motions")), "geometry"))),
        cMo=Arr("cMo_", N("cMo"), at=3, bad_shape="x0[:, :3]", n_extra=2))),
    Fn("calibrate_eye_to_hand", "vs.calibrate_eye_to_hand({fMe}, {cMo}, max_iterations={max_iterations}, degeneracy_tolerance={degeneracy_tolerance})", setup="fMe, cMo_ = handeye()", args=dict(
        fMe=Arr("fMe", N("fMe"), at=3, bad_shape="x0[..., :3]", n_extra=1), cMo=Arr("cMo_", N("cMo"), at=3, n_extra=1),
        max_iterations=Num("50", finite=False, n_extra=0),
        degeneracy_tolerance=Num("1e-3", N("degeneracy_tolerance")))),
]

TRACKING = [
    Fn("Integrator", "vs.Integrator({mu}, {dim})", dict(mu=Num("0.1", N("mu", "μ"), n_extra=1),
       dim=Num("6", finite=False, n_extra=0, extra=(("negative", "-1", error(BIG_INT, N("dim") + "|size"), "count"),)))),
    Fn("Integrator.update", "vs.Integrator(0.1).update({e})", dict(e=Arr("np.full(6, 0.1)", N("e")))),
    Fn("RateEstimator.update", "est.update({e}, {v_previous}, {dt}, {J})", setup="est = vs.RateEstimator()\nest.update(np.zeros(6), np.zeros(6), 0.04)", args=dict(
        e=Arr("np.full(6, 0.1)", N("e"), n_extra=1), v_previous=Arr("np.zeros(6)", N("v_previous"), n_extra=1),
        dt=Num("0.04", N("dt", "Δt"), extra=(("negative", "-0.04", dom(N("dt", "Δt")), "domain"),)),
        J=Arr("np.eye(6)", N("J"), optional=True, bad_shape="np.eye(5)"))),
    Fn("KalmanFilter", "vs.KalmanFilter({model}, {process_noise}, {measurement_noise}, initial_variance={initial_variance}, dim={dim})", dict(
        model=Num("'velocity'", finite=False, n_extra=0),
        process_noise=Num("1e-4", N("process_noise", "q")),
        measurement_noise=Num("1e-6", N("measurement_noise", "r") + "|measurement variance", n_extra=1),
        initial_variance=Num("1.0", N("initial_variance") + "|initial variance", n_extra=0),
        dim=Num("6", finite=False, n_extra=0))),
    Fn("KalmanFilter.update", "vs.KalmanFilter().update({z}, {dt})", dict(z=Arr("np.full(6, 0.1)", N("z")),
       dt=Num("0.04", N("dt", "Δt"), extra=(("zero", "0.0", dom(N("dt", "Δt")), "domain"),)))),
    Fn("Tracker.update", "vs.Tracker('acceleration').update({e}, {v_previous}, {dt})", dict(e=Arr("np.full(6, 0.1)", N("e")),
       v_previous=Arr("np.zeros(6)", N("v_previous"), bad_shape="np.zeros(17)", n_extra=1), dt=Num("0.04", N("dt", "Δt"), n_extra=0))),
    Fn("interaction_from_samples", "vs.interaction_from_samples({dS}, {dR}, {rank_tolerance})", setup="rng = np.random.default_rng(0)\ndR0 = 1e-3 * rng.standard_normal((6, 10))", args=dict(
        dS=Arr("LS @ dR0", N("dS"), bad_shape="x0[:, :9]"), dR=Arr("dR0", N("dR")),
        rank_tolerance=Num("1e-6", N("rank_tolerance", "rank tolerance")))),
    Fn("learn_interaction", "vs.learn_interaction({measure}, {steps}, {difference})", dict(
        measure=Num("lambda d: LS @ d", finite=False, n_extra=0, extra=(
            ("not_callable", "3", error(TYPE, N("measure")), "type"),
            ("returns_str", "lambda d: 'abc'", error(f"({TYPE}, {SHAPE})", N("measure")), "type"),
            ("returns_2d", "lambda d: np.outer(d, d)", error(SHAPE, N("measure")), "shape"))),
        steps=Arr("np.full(6, 1e-4)", N("steps", "h"), bad_shape="np.full(5, 1e-4)"),
        difference=Num("'central'", finite=False, n_extra=0))),
    Fn("OnlineInteraction", "vs.OnlineInteraction({L}, {rule}, alpha={alpha}, forgetting={forgetting}, min_motion={min_motion})", dict(
        L=Arr("LS", N("L"), bad_shape="x0[:, :5]"), rule=Num("'broyden'", finite=False, n_extra=0),
        alpha=Num("1.0", N("alpha", "α")),
        forgetting=Num("1.0", N("forgetting", "ρ") + "|forgetting factor", n_extra=0),
        min_motion=Num("1e-9", N("min_motion") + "|minimum motion"))),
    Fn("OnlineInteraction.update", "vs.OnlineInteraction(LS).update({ds}, {dr})", dict(
        ds=Arr("np.full(8, 1e-3)", N("ds", "Δs")), dr=Arr("np.full(6, 1e-3)", N("dr", "Δr"), bad_shape="np.zeros(5)"))),
    Fn("DepthEstimator", "vs.DepthEstimator({prior_depths}, {forgetting})", dict(
        prior_depths=Arr("np.full(4, 0.5)", N("prior_depths") + "|prior depth", bad_shape="x0[None]", extra=(("negative", "np.full(4, -0.5)", error(f"({DEGEN}, {DOMAIN})", N("prior_depths") + "|prior depth"), "domain"),)),
        forgetting=Num("0.95", N("forgetting") + "|forgetting factor", n_extra=1))),
    Fn("DepthEstimator.update", "vs.DepthEstimator(np.full(4, 0.5)).update({previous}, {current}, {v}, {dt})", dict(
        previous=Arr("CUR[:, :2]", N("previous"), n_extra=1), current=Arr("CUR[:, :2] + 1e-3", N("current"), bad_shape="x0[:3]", n_extra=1),
        v=Arr("[0.1, 0.0, 0.0, 0.0, 0.0, 0.0]", N("v"), bad_shape="np.zeros(5)"),
        dt=Num("0.04", N("dt", "Δt"), n_extra=0))),
    Fn("DepthEstimator.features", "vs.DepthEstimator(np.full(4, 0.5)).features({current})", dict(current=Arr("CUR[:, :2]", N("current"), bad_shape="x0[:3]"))),
    Fn("DepthEstimator.xyz", "vs.DepthEstimator(np.full(4, 0.5)).xyz({current})", dict(current=Arr("CUR[:, :2]", N("current"), bad_shape="x0[:, :1]"))),
]

PROJECTION = [
    Fn("project_line", "vs.project_line({point}, {direction}, {cMo})", dict(point=Arr("[0.1, 0.2, 0.0]", N("point")),
       direction=Arr("[0.3, -1.0, 0.2]", N("direction")), cMo=pose_arr("CMO", "cMo", rigid=False, n_extra=1))),
    Fn("project_circle", "vs.project_circle({centre}, {normal}, {radius}, {cMo})", dict(centre=Arr("[0.02, -0.01, 0.0]", N("centre")),
       normal=Arr("[0.1, 0.2, 1.0]", N("normal")),
       radius=Num("0.1"),
       cMo=Arr("CMO", N("cMo"), at=3, n_extra=1, extra=(("behind", "BEHIND", degen(N("cMo", "circle")), "geometry"),)))),
    Fn("project_sphere", "vs.project_sphere({centre}, {radius}, {cMo})", dict(centre=Arr("[0.02, -0.01, 0.0]", N("centre")),
       radius=Num("0.05", n_extra=1), cMo=Arr("CMO", N("cMo"), at=3, n_extra=1, extra=(("behind", "BEHIND", degen(N("cMo", "sphere")), "geometry"),)))),
    Fn("project_cylinder", "vs.project_cylinder({point}, {direction}, {radius}, {cMo})", dict(point=Arr("[0.02, -0.01, 0.0]", N("point"), n_extra=1),
       direction=Arr("[0.0, 1.0, 0.1]", N("direction")),
       radius=Num("0.03", extra=(("zero", "0.0", dom(N("radius")), "domain"),)),
       cMo=Arr("CMO", N("cMo"), at=3, n_extra=1))),
    Fn("project_polygon", "vs.project_polygon({vertices}, {cMo}, {camera})", dict(
        vertices=Arr("P", N("vertices"), extra=(
            ("self_intersecting", "np.column_stack([BOWTIE, np.zeros(4)])", degen(N("vertices", "polygon")), "geometry"),
            ("zero_area", "COLLINEAR3", degen(N("vertices", "polygon")), "geometry"))),
        cMo=Arr("CMO", N("cMo"), at=3, n_extra=1), camera=Num("cam", finite=False, optional=True, n_extra=0, extra=(
            ("not_camera", "(800.0, 800.0, 320.0, 240.0)", error(TYPE, N("camera")), "type"),)))),
]

SCENE = [
    Fn("Scene", "vs.Scene({occlusion_tolerance})", dict(occlusion_tolerance=Num("1e-6"))),
    Fn("Scene.add_target", "vs.Scene().add_target({name}, {shape}, {wMb})", dict(
        name=Num("'box'", finite=False, n_extra=0),
        shape=Num("('cuboid', [0.1, 0.1, 0.1])", finite=False, n_extra=0, extra=(
            ("unknown", "('cube', 0.1)", dom(N("shape", "cube")), "domain"),
            ("negative_radius", "('ball', -0.1)", dom(N("radius", "ball")), "domain"),
            ("nan_extent", "('cuboid', [np.nan, 0.1, 0.1])", error(FINITE, N("shape", "cuboid", "half_extents")), "nonfinite"),
            ("not_tuple", "'ball'", error(f"({TYPE}, {DOMAIN})", N("shape")), "type"),
            ("hull_coplanar", "('convex_hull', np.column_stack([TRAPEZOID, np.zeros(4)]))", degen(N("convex_hull", "points")), "geometry"),
            ("zero_normal", "('half_space', [0.0, 0.0, 0.0])", degen(N("half_space", "normal", "outward_normal")), "geometry"))),
        wMb=pose_arr("vs.pose([0, 0, 1.0], [0, 0, 0])", "wMb", rigid=False))),
    Fn("Scene.set_pose", "scene.set_pose({body}, {wMb})", setup="scene = vs.Scene()\nscene.add_obstacle('ball', ('ball', 0.05))", args=dict(
        body=Num("0", finite=False, n_extra=0, extra=(("out_of_range", "5", error(f"({DOMAIN}, IndexError)", N("body")), "count"),)),
        wMb=Arr("vs.pose([0, 0, 1.0], [0, 0, 0])", N("wMb"), at=3, bad_shape="x0[:3]"))),
    Fn("Scene.visibility", "scene.visibility({camera}, {wMc}, {points})", setup="scene = vs.Scene()\nscene.add_obstacle('ball', ('ball', 0.05), vs.pose([0, 0, 0.5], [0, 0, 0]))", args=dict(
        camera=Num("cam", finite=False, n_extra=0),
        wMc=Arr("np.eye(4)", N("wMc"), at=3, bad_shape="x0[:3]"), points=Arr("[[0.0, 0.0, 1.0], [0.2, 0.0, 1.0]]", N("points")))),
    Fn("Scene.occluders", "scene.occluders(cam, {wMc}, {points})", setup="scene = vs.Scene()\nscene.add_obstacle('ball', ('ball', 0.05), vs.pose([0, 0, 0.5], [0, 0, 0]))", args=dict(
        wMc=Arr("np.eye(4)", N("wMc"), at=3, n_extra=1), points=Arr("[[0.0, 0.0, 1.0], [0.2, 0.0, 1.0]]", N("points"), n_extra=1))),
    Fn("Scene.range", "scene.range({wMc}, {origin}, {axis}, {max_range})", setup="scene = vs.Scene()\nscene.add_target('floor', ('half_space', [0, 0, -1]), vs.pose([0, 0, 2.0], [0, 0, 0]))", args=dict(
        wMc=Arr("np.eye(4)", N("wMc"), at=3, n_extra=1), origin=Arr("np.zeros(3)", N("origin"), optional=True, n_extra=1),
        axis=Arr("[0.0, 0.0, 1.0]", N("axis"), optional=True, extra=(("zero", "np.zeros(3)", degen(N("axis")), "geometry"),)),
        max_range=Num("10.0", N("max_range"), extra=(("negative", "-1.0", dom(N("max_range")), "domain"),)))),
]

TASK = [
    Fn("Task.add", "vs.Task(gain=0.5).add({current}, {desired}, select={select}, angles={angles})", dict(
        current=Num("vs.features.point(0.1, 0.2, 1.0)", finite=False, n_extra=0, extra=(
            ("number", "3.0", error(TYPE, N("current")), "type"),)),
        desired=Num("None", finite=False, optional=True, n_extra=0),
        select=Num("None", finite=False, optional=True, n_extra=0),
        angles=Num("None", finite=False, optional=True, n_extra=0))),
    Fn("Task.step", "task.step()", setup="task = vs.Task(gain=0.5)\ntask.add({current}, vs.features.point(0.0, 0.0, 1.0))", args=dict(
        current=Num("lambda: vs.features.point(0.1, 0.2, 1.0)", finite=False, n_extra=0, extra=(
            ("callable_nan", "lambda: (np.full(2, np.nan), np.ones((2, 6)))", error(FINITE, N("s") + "|task feature 0"), "nonfinite"),
            ("callable_bad_L", "lambda: (np.zeros(2), np.ones((3, 6)))", error(SHAPE, N("L") + "|task feature 0"), "shape"),
            ("callable_str", "lambda: 'abc'", error(TYPE, "task feature 0"), "type"),
            ("other_feature", "lambda: vs.features.line(0.1, 0.2, 0.0, 0.0, 1.0)", error(f"({SHAPE}, {DOMAIN})", "task feature 0"), "domain"))))),
]

SCENARIO = [
    Fn("simulation.square", "vs.simulation.square({side})", dict(side=Num("0.2", extra=(("negative", "-0.2", dom(N("side")), "domain"),)))),
    Fn("interaction.point", "vs.interaction.point({x}, 0.0, {Z})", dict(x=Num("0.1", n_extra=0), Z=Num("1.0", n_extra=0, extra=(
        ("zero", "0.0", degen(N("Z")), "geometry"),)))),
    Fn("interaction.circle", "vs.interaction.circle({centre}, [0.0, 0.0, 1.0], 0.1)", dict(centre=Arr("[0.0, 0.0, 1.0]", N("centre"), n_extra=0))),
]

TABLES = (GEOMETRY + FEATURES + FEATURES_ARRAYS + MOMENT_FEATURES + MOMENTS + FEATURE_CLASS + GAIN + SERVO + JOINT_SERVO
          + CLOSED_FORM + CAMERA + SIMULATE + ROBOT_FNS + SIMULATE_ROBOT + HYBRID + ESTIMATION + TRACKING + PROJECTION
          + SCENE + TASK + SCENARIO)

# ---------------------------------------------------------------------------------------------------------
# Written out: values at the edges, degenerate geometry, URDF, call orders, threads, pickles, hangs


def P_(name: str, category: str, code: str, expect: Expect, timeout: float = 15.0) -> Probe:
    return Probe(name, category, code.strip("\n"), expect, timeout)


EDGE_VALUES = [
    P_("rotation.theta_u.int_dtype", "dtype", "ref = vs.rotation([0.0, 0.0, 1.0])\nr = vs.rotation(np.array([0, 0, 1], dtype=np.int64))", value("same(r, ref)")),
    P_("rotation.theta_u.object_with_str", "dtype", "r = vs.rotation(np.array([0.1, 'a', 0.2], dtype=object))", error(NOT_ARRAY, N("theta_u", "θu"))),
    P_("Camera.project.points.int_dtype", "dtype", "ref = cam.project([[0.0, 0.0, 1.0], [1.0, 1.0, 2.0]])\nr = cam.project(np.array([[0, 0, 1], [1, 1, 2]]))", value("same(r, ref)")),
    P_("simulate_points.points.float32_fortran", "layout", "ref = vs.simulate_points(P.astype(np.float32).astype(np.float64), cMo, cdMo, 'ibvs', iterations=10)\nr = vs.simulate_points(np.asfortranarray(P.astype(np.float32)), cMo.tolist(), np.asfortranarray(cdMo), 'ibvs', iterations=10)", value("same(r, ref)")),
    P_("theta_u.R.rotation_by_pi", "geometry", "r = vs.theta_u(vs.rotation([np.pi, 0.0, 0.0]))", value("abs(np.linalg.norm(r) - np.pi) < 1e-9 and abs(abs(r[0]) - np.pi) < 1e-9")),
    P_("log_se3.M.round_trip_near_pi", "geometry", "v = np.array([0.1, -0.2, 0.3, 0.0, 0.0, np.pi - 1e-7])\nr = vs.exp_se3(vs.log_se3(vs.exp_se3(v)))", value("np.allclose(r, vs.exp_se3(v), atol=1e-9)")),
    P_("features.point.x.huge", "huge", "r = vs.features.point(1e308, 0.0, 1.0)", error(FINITE, N("x"))),
    P_("Camera.pixel.xy.nan", "nonfinite", "r = cam.pixel([[np.nan, 0.0], [0.1, 0.2]])", error(FINITE, N("xy"))),
    P_("Gain.__call__.x.nan", "nonfinite", "r = vs.Gain.adaptive(4.0, 0.4, 30.0)(float('nan'))", error(FINITE, N("x"))),
    P_("Camera.project.points.huge", "huge", "r = cam.project([[1e308, 0.0, 1.0]])", error(FINITE, N("points"))),
    P_("Gain.value.x.huge", "huge", "r = vs.Gain.adaptive(4.0, 0.4, 30.0).value(1e308)", value("abs(r - 0.4) < 1e-12")),
    P_("Gain.value.x.inf", "huge", "r = vs.Gain.adaptive(4.0, 0.4, 30.0).value(float('inf'))", value("abs(r - 0.4) < 1e-12", unless=(FINITE, N("x")))),
    P_("simulate_points.gain.huge", "huge", "r = vs.simulate_points(P, cMo, cdMo, 'ibvs', gain=1e300, iterations=20)",
       value("finite(r.cMo) and finite(r.velocity) and finite(r.final_cMo)", unless=(DOMAIN, N("gain", "λ")))),
    P_("Servo.step.L.huge", "huge", "r = vs.Servo(0.5).step(S, S_STAR, LS * 1e300)",
       value("np.allclose(r * 1e300, vs.Servo(0.5).step(S, S_STAR, LS), rtol=1e-9, atol=0)", unless=(FINITE, N("L")))),
    P_("Moments.vertices.clockwise", "geometry", "r = vs.moments.polygon(TRAPEZOID[::-1]).area", value("abs(r - MO.area) < 1e-15")),
]

GEOMETRY_CASES = [
    P_("features.theta_u.theta_u.two_pi", "geometry", "r = vs.features.theta_u([0.0, 0.0, 2 * np.pi])", error(f"({DEGEN}, {FINITE}, {DOMAIN})", N("theta_u", "θu", "θ"))),
    P_("features.circle.normal.edge_on", "geometry", "r = vs.features.circle([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], 0.1)", degen(N("normal", "circle"))),
    P_("features.segment.x2.coincident", "geometry", "r = vs.features.segment(0.1, 0.2, 1.0, 0.1, 0.2, 1.0)", degen(N("x1", "x2", "segment"))),
    P_("Camera.project.points.on_camera_plane", "geometry", "r = cam.project([[0.1, 0.0, 0.0]])", degen(N("points"))),
    P_("project_line.cMo.behind", "geometry", "r = vs.project_line([0.1, 0.2, 0.0], [1.0, -0.5, 0.0], BEHIND)", degen(N("cMo", "line"))),
    P_("project_cylinder.cMo.behind", "geometry", "r = vs.project_cylinder([0.0, 0.1, 0.0], [1.0, 0.0, 0.0], 0.03, BEHIND)", degen(N("cMo", "cylinder"))),
    P_("project_sphere.radius.camera_inside", "geometry", "r = vs.project_sphere([0.0, 0.0, 0.0], 2.0, CMO)", degen(N("radius", "sphere"))),
    P_("project_circle.normal.edge_on", "geometry",
       "c = -CMO[:3, :3].T @ CMO[:3, 3]\nr = vs.project_circle([0.0, 0.0, 0.0], np.cross(c, [1.0, 0.0, 0.0]), 0.05, CMO)", degen(N("normal", "circle"))),
    P_("TwoHalfD.step.cdMo.origin_behind", "geometry", "r = vs.TwoHalfD(0.5).step(cMo, BEHIND)", degen(N("cdMo", "origin_star"))),
    P_("simulate_points.cdMo.behind", "geometry", "r = vs.simulate_points(P, cMo, BEHIND, 'ibvs', iterations=10)", degen(N("cdMo"))),
    P_("estimate_pose.points_2d.coincident", "geometry", "r = vs.estimate_pose(np.zeros((6, 2)), PE3)", degen(N("points_2d", "image points", "point correspondences"))),
    P_("calibrate_eye_in_hand.fMe.identical_poses", "geometry",
       "fMe, cMo_ = handeye()\nr = vs.calibrate_eye_in_hand(np.repeat(fMe[:1], 6, axis=0), np.repeat(cMo_[:1], 6, axis=0))",
       error(f"({DEGEN}, {SOLVER})", N("fMe", "cMo", "robot motions"))),
]


_LOL = ("'<?xml version=\"1.0\"?><!DOCTYPE robot [<!ENTITY lol \"lol\">' + ''.join("
        "'<!ENTITY lol%d \"%s\">' % (i, ('&lol;' if i == 1 else '&lol%d;' % (i - 1)) * 10) for i in range(1, 10))"
        " + ']><robot name=\"&lol9;\"><link name=\"base\"/></robot>'")
_FIXED_ONLY = "vs.Robot(urdf(joint('jt', 'fixed', 'base', 'tool'), links=('base', 'tool')), 'base', 'tool')"
URDF_CASES = [
    P_("Robot.urdf.not_xml", "urdf", "r = vs.Robot('this is not a robot', 'base', 'tool')", error(URDF, r"(?i)xml|urdf|parse")),
    P_("Robot.urdf.deep_nesting", "urdf",
       "r = vs.Robot('<robot name=\"r\">' + '<a>' * 20000 + '</a>' * 20000 + '<link name=\"base\"/></robot>', 'base', 'base')",
       value("r.dof == 0", unless=(URDF, r"(?i)depth|nest|deep"))),
    P_("Robot.urdf.billion_laughs", "urdf", f"r = vs.Robot({_LOL}, 'base', 'base')", error(URDF, r"(?i)entit|dtd|doctype")),
    P_("Robot.urdf.external_entity", "urdf",
       "r = vs.Robot('<?xml version=\"1.0\"?><!DOCTYPE r [<!ENTITY x SYSTEM \"file:///etc/passwd\">]><robot name=\"&x;\"><link name=\"base\"/></robot>', 'base', 'base')",
       error(URDF, r"(?i)entit|dtd|doctype")),
    P_("Robot.urdf.revolute_without_limit", "urdf",
       "r = vs.Robot(urdf(joint('j1', 'revolute', 'base', 'l1', limit=False), links=('base', 'l1')), 'base', 'l1')",
       error(URDF, r"limit")),
    P_("Robot.urdf.mimic", "urdf",
       "m = '<mimic joint=\"j1\" multiplier=\"2\"/>'\n"
       "r = vs.Robot(urdf(joint('j1', 'revolute', 'base', 'l1', '0 0 0.3'), joint('j2', 'revolute', 'l1', 'l2', '0.4 0 0', axis='0 1 0', extra=m), "
       "joint('jt', 'fixed', 'l2', 'tool', '0.3 0 0')), 'base', 'tool')",
       value("r.dof == 1 and r.joint_names == ['j1'] and len(r.mimic_joints) == 1")),
    P_("Robot.urdf.cycle", "urdf",
       "r = vs.Robot(urdf(joint('a', 'revolute', 'l1', 'l2'), joint('b', 'revolute', 'l2', 'l1'), joint('c', 'fixed', 'base', 'tool'), links=('base', 'l1', 'l2', 'tool')), 'l1', 'l2')",
       error(URDF, r"(?i)cycle|loop|two parents|more than one parent")),
    P_("Robot.urdf.duplicate_link", "urdf", "r = vs.Robot(urdf(joint('j1', 'revolute', 'base', 'l1'), links=('base', 'l1', 'l1')), 'base', 'l1')",
       error(URDF, r"l1")),
    P_("Robot.urdf.duplicate_joint", "urdf",
       "r = vs.Robot(urdf(joint('j1', 'revolute', 'base', 'l1'), joint('j1', 'revolute', 'l1', 'l2'), links=('base', 'l1', 'l2')), 'base', 'l2')",
       error(URDF, r"j1")),
    P_("Robot.urdf.missing_parent", "urdf",
       "r = vs.Robot(urdf(joint('j1', 'revolute', 'ghost', 'l1'), links=('base', 'l1')), 'base', 'l1')", error(URDF, r"ghost")),
    P_("Robot.urdf.two_parents", "urdf",
       "r = vs.Robot(urdf(joint('j1', 'revolute', 'base', 'l2'), joint('j2', 'revolute', 'l1', 'l2'), links=('base', 'l1', 'l2')), 'base', 'l2')",
       error(URDF, r"l2")),
    P_("Robot.urdf.upper_below_lower", "urdf",
       "r = vs.Robot(urdf(joint('j1', 'revolute', 'base', 'l1', limit=False, extra='<limit lower=\"1\" upper=\"-1\" velocity=\"1\" effort=\"1\"/>'), links=('base', 'l1')), 'base', 'l1')",
       error(URDF, r"upper|lower")),
    P_("Robot.urdf.tip_above_base", "urdf", "r = vs.Robot(URDF, 'l2', 'l1')", error(URDF, N("l1", "l2", "tip_link", "base_link"))),
    P_("Robot.urdf.disconnected_tip", "urdf", "r = vs.Robot(urdf(joint('j1', 'revolute', 'base', 'l1'), links=('base', 'l1', 'island')), 'base', 'island')",
       error(URDF, r"island")),
    P_("Robot.urdf.no_movable_joint.jacobian", "urdf", f"robot = {_FIXED_ONLY}\nr = robot.jacobian(np.zeros(0))",
       value("r.shape == (6, 0)", unless=(DOMAIN, r"(?i)movable|joint|dof"))),
    P_("Robot.urdf.no_movable_joint.camera_jacobian", "urdf", f"robot = {_FIXED_ONLY}\nrobot.set_camera(eMc=np.eye(4))\nr = robot.camera_jacobian(np.zeros(0))",
       value("r.shape == (6, 0)", unless=(DOMAIN, r"(?i)movable|joint|dof"))),
    P_("Robot.urdf.no_movable_joint.simulate_robot", "urdf",
       f"robot = {_FIXED_ONLY}\nrobot.set_camera(eMc=np.eye(4))\nfMo = robot.camera_pose(np.zeros(0)) @ vs.pose([0, 0, 0.5], [0, 0, 0])\n"
       "r = vs.simulate_robot(robot, P, np.zeros(0), np.zeros(0), fMo=fMo, iterations=10)",
       error(DOMAIN, r"(?i)movable|joint|dof")),
    P_("Robot.urdf.no_movable_joint.JointLimits", "urdf", f"r = vs.JointLimits.from_robot({_FIXED_ONLY})",
       error(f"({SHAPE}, {DOMAIN})", r"(?i)movable|joint|dof|robot")),
]

CALL_ORDERS = [
    P_("Servo.step.user_interaction_not_set", "order", "r = vs.Servo(0.5, 'user').step(S, S_STAR, LS)", dom(r"set_interaction|user")),
    P_("Servo.step.user_combination_not_set", "order", "r = vs.Servo(0.5, 'current', 'user').step(S, S_STAR, LS)", dom(r"set_combination|combination")),
    P_("Servo.set_combination.pinv_servo", "order", "servo = vs.Servo(0.5)\nr = servo.set_combination(np.linalg.pinv(LS))", dom(r"inversion|user|pinv")),
    P_("Servo.set_interaction.current_servo", "order", "servo = vs.Servo(0.5)\nr = servo.set_interaction(LS)", dom(r"interaction|user")),
    P_("Servo.positivity.before_step", "order", "r = vs.Servo(0.5, 'desired').positivity(LS)", dom(r"step")),
    P_("Servo.diagnostics.before_step", "order", "r = vs.Servo(0.5).diagnostics", value("r.iteration == 0 and r.rows == 0")),
    P_("Servo.step.rows_change", "order",
       "servo = vs.Servo(0.5, 'desired')\nservo.step(S, S_STAR, LS, LS_STAR)\nr = servo.step(S[:6], S_STAR[:6], LS[:6], LS_STAR[:6])",
       value("r.shape == (6,) and finite(r) and same(r, vs.Servo(0.5, 'desired').step(S[:6], S_STAR[:6], LS[:6], LS_STAR[:6]))",
             unless=(SHAPE, N("L_star", "s", "refresh_desired")))),
    P_("Servo.step.t_backwards", "order", "servo = vs.Servo(0.5)\nservo.step(S, S_STAR, LS, t=1.0)\nr = servo.step(S, S_STAR, LS, t=0.5)", dom(N("t"))),
    P_("HybridTask.secondary.before_step", "order", "r = vs.HybridTask(0.5).secondary(vs.Secondary.velocity(np.full(6, 0.1)))", dom(r"step")),
    P_("HybridTask.joint_limit_avoidance.before_step", "order",
       "r = vs.HybridTask(0.5).joint_limit_avoidance(vs.JointLimits(-np.ones(6), np.ones(6)), np.full(6, 0.5))", dom(r"step")),
    P_("Task.step.empty", "order", "r = vs.Task(gain=0.5).step()", error(SHAPE, r"(?i)empty")),
    P_("Task.step.desired_interaction_without_L_star", "order",
       "task = vs.Task(gain=0.5, interaction='desired').add(vs.features.point(0.1, 0.0, 1.0), np.zeros(2))\nr = task.step()", dom(N("L_star", "L*", "desired"))),
    P_("RateEstimator.update.J_columns_change", "order",
       "est = vs.RateEstimator()\nest.update(np.zeros(6), np.zeros(4), 0.04, np.ones((6, 4)))\nr = est.update(np.zeros(6), np.zeros(3), 0.04, np.ones((6, 3)))",
       value("r.shape == (6,) and finite(r)", unless=(SHAPE, N("v_previous", "J")))),
]

_RUN = """
robot, fMo, q0, q_star = ur_setup()
out = {}
def run():
    try:
        out['run'] = vs.simulate_robot(robot, P, q0, q_star, fMo=fMo, iterations=20000)
    except BaseException as exc:
        out['err'] = exc
t = threading.Thread(target=run)
t.start()
time.sleep(0.05)
"""
CONCURRENCY = [
    P_("Servo.step.two_threads", "concurrency", """
servo = vs.Servo(0.5)
errs = []
def work():
    try:
        for _ in range(2000):
            servo.step(S, S_STAR, LS)
    except BaseException as exc:
        errs.append(repr(exc))
ts = [threading.Thread(target=work) for _ in range(2)]
[t.start() for t in ts]
[t.join() for t in ts]
r = (errs, servo.diagnostics.iteration)
""", value("r == ([], 4000)")),
    P_("Robot.fkine.during_simulate_robot", "concurrency", _RUN + """
T0 = robot.fkine(q0)
reads = []
while t.is_alive():
    reads.append(same(robot.fkine(q0), T0))
t.join()
if 'err' in out:
    raise out['err']
r = (len(out['run']), all(reads), len(reads))
""", value("r[0] == 20000 and r[1]")),
    P_("Robot.set_camera.during_simulate_robot", "concurrency", _RUN + """
try:
    robot.set_camera(eMc=vs.pose([0, 0, 0.1], [0, 0, 0]))
finally:
    t.join()
if 'err' in out:
    raise out['err']
r = out['run']
""", value("len(r) == 20000 and np.allclose(r.cMo[0, 0], np.linalg.inv(vs.Robot.ur5e_like().fkine(r.q[0])) @ fMo)",
           unless=(DOMAIN, r"(?i)in use|running|busy|simulat|borrow"))),
    P_("Scene.add_obstacle.during_simulate_points", "concurrency", """
scene = vs.Scene()
scene.add_obstacle('far', ('ball', 0.01), vs.pose([5, 5, 5], [0, 0, 0]))
out = {}
def run():
    try:
        out['run'] = vs.simulate_points(P, cMo, cdMo, 'ibvs', iterations=20000, scene=scene)
    except BaseException as exc:
        out['err'] = exc
t = threading.Thread(target=run)
t.start()
time.sleep(0.05)
try:
    scene.add_obstacle('farther', ('ball', 0.01), vs.pose([6, 6, 6], [0, 0, 0]))
finally:
    t.join()
if 'err' in out:
    raise out['err']
r = out['run']
""", value("len(r) == 20000", unless=(DOMAIN, r"(?i)in use|running|busy|simulat|borrow"))),
    P_("convergence_map.two_threads", "concurrency", """
res = [None, None]
def go(i):
    res[i] = vs.convergence_map(P, np.repeat(cMo[None], 40, axis=0), cdMo, 'ibvs', iterations=100, camera=cam)
ts = [threading.Thread(target=go, args=(i,)) for i in range(2)]
[t.start() for t in ts]
[t.join() for t in ts]
r = res
""", value("r[0] is not None and r[1] is not None and len(r[0]) == 40 and same(r[0], r[1])")),
    P_("simulate_batch.shared_camera", "concurrency",
       "runs = [dict(points=P, cMo=cMo, cdMo=cdMo, law=law, iterations=50, camera=cam) for law in ('ibvs', 'pbvs_cdtc', '2.5d') * 4]\n"
       "r = vs.simulate_batch(runs, workers=2)\nref = [vs.simulate_points(**kw) for kw in runs]",
       value("all(same(a, b) for a, b in zip(r, ref))")),
]

_T = """
import json as _json
class Tampered:
    def __init__(self, obj, edit_config=None, edit_state=None):
        rebuild, (config, state) = obj.__reduce__()
        c, s = _json.loads(config), _json.loads(state)
        if edit_config: edit_config(c)
        if edit_state: edit_state(s)
        self.reduced = (rebuild, (_json.dumps(c), _json.dumps(s)))
    def __reduce__(self):
        return self.reduced
def tampered(obj, edit_config=None, edit_state=None):
    return pickle.loads(pickle.dumps(Tampered(obj, edit_config, edit_state)))
servo = vs.Servo(0.5, 'desired')
servo.step(S, S_STAR, LS, LS_STAR)
"""
PICKLES = [
    P_("Servo.from_parts.config.unknown_inversion", "pickle", _T + "r = tampered(servo, lambda c: c.update(inversion='Bogus'))", dom(r"inversion|Bogus")),
    P_("Servo.from_parts.config.negative_gain", "pickle", _T + "r = tampered(servo, lambda c: c['gain'].update(lambda_zero=-1.0, lambda_infinity=-1.0))", dom(r"gain|λ|lambda_zero")),
    P_("Servo.from_parts.config.not_json", "pickle", "config, state = vs.Servo().to_parts()\nr = vs.Servo.from_parts('not json', state)", dom(N("config"))),
    P_("Servo.from_parts.state.not_an_object", "pickle", "config, state = vs.Servo().to_parts()\nr = vs.Servo.from_parts(config, '[]')", dom(r"(?<!configuration or )\bstate\b")),
    P_("Servo.from_parts.state.e1_too_long", "pickle", _T + "r = tampered(servo, edit_state=lambda s: s['K8']['e1'].append(0.0))", dom(N("e1"))),
    P_("Servo.from_parts.state.overflowing_number", "pickle",
       "config, state = servo.to_parts()\nr = vs.Servo.from_parts(config, state.replace('\"error_norm\":', '\"error_norm\":1e999,\"x\":', 1))".replace("servo.to_parts", "vs.Servo(0.5).to_parts"),
       error(f"({FINITE}, {DOMAIN})", N("error_norm"))),
    P_("Servo.from_parts.state.capacity_renamed", "pickle", _T + "r = tampered(servo, edit_state=lambda s: s.update(K16=s.pop('K8')))", dom(r"K16|capacity")),
    P_("Servo.from_parts.state.then_step", "pickle", _T + "b = tampered(servo)\nr = b.step(S, S_STAR, LS, LS_STAR)\nref = servo.step(S, S_STAR, LS, LS_STAR)",
       value("same(r, ref)")),
    P_("JointServo.from_parts.config.dof_17", "pickle", "s = vs.JointServo(2)\nconfig, state = s.to_parts()\nc = json.loads(config)\nc['dof'] = 17\nr = vs.JointServo.from_parts(json.dumps(c), state)",
       error(f"({SHAPE}, {DOMAIN})", r"dof|17")),
    P_("JointServo.from_parts.servo_parts", "pickle", "r = vs.JointServo.from_parts(*vs.Servo().to_parts())", dom(N("dof", "JointServo"))),
    P_("PBVS.from_parts.config.unknown_kind", "pickle", "config, state = vs.PBVS().to_parts()\nc = json.loads(config)\nc['kind'] = 'Bogus'\nr = vs.PBVS.from_parts(json.dumps(c), state)", dom(r"kind|Bogus")),
    P_("TwoHalfD.from_parts.state.error_too_short", "pickle", "config, state = vs.TwoHalfD().to_parts()\ns = json.loads(state)\ns['error'] = s['error'][:5]\nr = vs.TwoHalfD.from_parts(config, json.dumps(s))",
       dom(N("error"))),
    P_("HybridTask.from_parts.state.projector_not_idempotent", "pickle",
       "t = vs.HybridTask()\nt.step(np.ones(2), np.ones((2, 6)))\nconfig, state = t.to_parts()\ns = json.loads(state)\ns['classic'] = [3.0] * len(s['classic'])\nr = vs.HybridTask.from_parts(config, json.dumps(s))",
       dom(r"(?i)classic|projector")),
    P_("KalmanFilter.from_parts.state.dim_zero", "pickle", "config, state = vs.KalmanFilter(dim=2).to_parts()\ns = json.loads(state)\ns['dim'] = 0\nr = vs.KalmanFilter.from_parts(config, json.dumps(s))",
       error(f"({SHAPE}, {DOMAIN})", r"dim|size")),
    P_("DepthEstimator.from_parts.config.forgetting_2", "pickle", "config, state = vs.DepthEstimator([1.0]).to_parts()\nc = json.loads(config)\nc['estimator']['forgetting'] = 2.0\nr = vs.DepthEstimator.from_parts(json.dumps(c), state)",
       dom(r"forgetting")),
    P_("Robot.reduce.tampered_urdf", "pickle",
       "class T:\n    def __reduce__(self):\n        return (vs.Robot, ('not xml', 'base', 'tool'), None)\nr = pickle.loads(pickle.dumps(T()))", error(URDF, r"(?i)xml|urdf")),
    P_("Robot.setstate.nan_mount", "pickle", "robot = vs.Robot(URDF, 'base', 'tool')\nr = robot.__setstate__(('eye_in_hand', np.full((4, 4), np.nan)))", error(FINITE, r"eMc|mount|camera")),
    P_("Scene.setstate.negative_radius", "pickle", "scene = vs.Scene()\nr = scene.__setstate__([('b', 'target', ('ball', -0.1), np.eye(4))])", dom(r"radius|ball")),
    P_("Scene.setstate.not_rigid", "pickle", "scene = vs.Scene()\nr = scene.__setstate__([('b', 'obstacle', ('ball', 0.1), np.diag([2.0, 1.0, 1.0, 1.0]))])", dom(N("wMb"))),
]

HANGS = [
    P_("simulate_points.substeps.huge", "hang", "r = vs.simulate_points(P, cMo, cdMo, 'ibvs', iterations=200, integration='continuous', substeps=10**9)",
       interrupt(unless=(DOMAIN, N("substeps")))),
    P_("estimate_pose.max_iterations.huge", "count", "r = vs.estimate_pose(PE2, PE3, max_iterations=10**9)", value("r.residual < 1e-9 and np.allclose(r.cMo, PE_M, atol=1e-6)", unless=(DOMAIN, N("max_iterations")))),
    P_("refine_pose.max_iterations.huge_tolerance_zero", "hang", "r = vs.refine_pose(PE2 + 1e-4, PE3, PE_M, max_iterations=10**9, tolerance=0.0)",
       interrupt(unless=(DOMAIN, N("tolerance", "max_iterations")))),
    P_("estimate_pose.ransac.confidence_one", "hang", "r = vs.estimate_pose(PE2_PX, PE3, K, ransac=2.0, confidence=1.0, max_trials=10**9)",
       interrupt(unless=(DOMAIN, N("confidence", "max_trials")))),
    P_("calibrate_eye_in_hand.max_iterations.huge_tolerance_zero", "hang",
       "fMe, cMo_ = handeye()\nr = vs.calibrate_eye_in_hand(fMe, cMo_ @ vs.pose([1e-4, 0, 0], [0, 0, 0]), max_iterations=10**9, tolerance=0.0)",
       interrupt(unless=(DOMAIN, N("tolerance", "max_iterations")))),
    P_("simulate_points.iterations.1e9_stop_error", "count", "r = vs.simulate_points(P, cMo, cdMo, 'ibvs', iterations=10**9, stop_error=1e-3)",
       value("r.status_kind == 'converged' and len(r) < 1000")),
    P_("simulate_points.iterations.2pow61_stop_error", "count", "r = vs.simulate_points(P, cMo, cdMo, 'ibvs', iterations=2**61, stop_error=1e-3)",
       value("r.status_kind == 'converged' and len(r) < 1000")),
    P_("simulate_task.iterations.1e9_stop_error", "count", "r = vs.simulate_task([('points', P)], cMo, cdMo, iterations=10**9, stop_error=1e-3)",
       value("r.status_kind == 'converged' and len(r) < 1000")),
    P_("simulate_robot.iterations.1e9_stop_error", "count", "robot, fMo, q0, q_star = ur_setup()\nr = vs.simulate_robot(robot, P, q0, q_star, fMo=fMo, gain=0.8, iterations=10**9, stop_error=1e-3)",
       value("r.status_kind == 'converged' and len(r) < 1000")),
    P_("convergence_map.iterations.1e9_tol", "count", "r = vs.convergence_map(P, np.stack([cMo, CMO]), cdMo, 'ibvs', iterations=10**9, tol=1e-3)",
       value("bool(r.converged.all()) and int(r.steps.max()) < 1000")),
    P_("simulate_lines.iterations.2pow40", "count", "r = vs.simulate_lines(P, cMo, cdMo, iterations=2**40)",
       interrupt(unless=(f"({DOMAIN}, MemoryError)", N("iterations")))),
]

INTERRUPTS = [
    P_("simulate_points.interrupt", "interrupt", "r = vs.simulate_points(P, cMo, cdMo, 'ibvs', iterations=10**9)", interrupt(unless=(f"({DOMAIN}, MemoryError)", N("iterations")))),
    P_("convergence_map.interrupt", "interrupt", "r = vs.convergence_map(P, np.repeat(cMo[None], 200000, axis=0), cdMo, 'ibvs', tol=0.0, progress=False)", interrupt()),
    P_("calibration_study.interrupt", "interrupt", "r = vs.calibration_study(P, cMo, cdMo, 'ibvs', runs=10**7, tol=0.0, focal=0.05)", interrupt()),
    P_("simulate_robot.interrupt", "interrupt", "robot, fMo, q0, q_star = ur_setup()\nr = vs.simulate_robot(robot, P, q0, q_star, fMo=fMo, iterations=10**9)",
       interrupt(unless=(f"({DOMAIN}, MemoryError)", N("iterations")))),
    P_("simulate_task.callable.interrupt", "interrupt",
       "def f(M):\n    x = xyz(P, M)\n    return x[:, :2].ravel(), np.vstack([vs.interaction.point(*p) for p in x])\nr = vs.simulate_task([f], cMo, cdMo, iterations=10**9)",
       interrupt(unless=(f"({DOMAIN}, MemoryError)", N("iterations")))),
    P_("simulate_sphere_hybrid.interrupt", "interrupt", "r = vs.simulate_sphere_hybrid(iterations=10**9)", interrupt(unless=(f"({DOMAIN}, MemoryError)", N("iterations")))),
    P_("simulate_batch.interrupt", "interrupt", "r = vs.simulate_batch([dict(points=P, cMo=cMo, cdMo=cdMo, law='ibvs', iterations=10**6)] * 1000, workers=2, progress=False)", interrupt()),
]

SPECIAL = EDGE_VALUES + GEOMETRY_CASES + URDF_CASES + CALL_ORDERS + CONCURRENCY + PICKLES + HANGS + INTERRUPTS

PROBES: List[Probe] = table_probes(TABLES) + SPECIAL


def _check_unique(probes: Sequence[Probe]) -> None:
    seen: Dict[str, int] = {}
    for p in probes:
        seen[p.name] = seen.get(p.name, 0) + 1
    dup = [n for n, c in seen.items() if c > 1]
    if dup:
        raise ValueError(f"duplicate probe names: {dup}")


_check_unique(PROBES)


def valid_calls() -> List[Tuple[str, str]]:
    """``(label, code)`` of each table's valid call: the baseline each variant departs from (it must succeed
    on any build, or the variants test nothing)."""
    return [(fn.label, _code(fn, next(iter(fn.args)), _vals(fn)[next(iter(fn.args))])) for fn in TABLES]
