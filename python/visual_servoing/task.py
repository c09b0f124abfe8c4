"""A task that stacks built-in features with features defined in Python.

A feature of a :class:`Task` is a :class:`~visual_servoing.Feature` (a fixed value, e.g. a desired one) or a
callable that returns a ``Feature`` or a pair ``(s, L)`` — ``s`` of shape ``(k,)`` and ``L`` of shape
``(k, 6)``. Callables are called at every :meth:`Task.step` with the arguments given to ``step``, so a
feature can be computed from the current pose, an image, a robot state... Rows are stacked in the order
the features were added and regulated by one :class:`~visual_servoing.Servo`.

>>> import numpy as np, visual_servoing as vs
>>> task = vs.Task(gain=0.5)
>>> task.add(lambda x, y, Z: vs.features.point(x, y, Z), vs.features.point(0.0, 0.0, 0.5))
Task(1 feature, Servo(gain=Gain(0.5), interaction='current', inversion='pinv'))
>>> def depth(x, y, Z):  # a feature written in Python: log Z, with its interaction row
...     return np.array([np.log(Z / 0.5)]), np.array([[0, 0, -1 / Z, -y, x, 0]])
>>> task.add(depth)
Task(2 features, Servo(gain=Gain(0.5), interaction='current', inversion='pinv'))
>>> v = task.step(0.1, 0.0, 0.6)
>>> v.shape
(6,)
"""

from __future__ import annotations

from typing import Any, Callable, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._vs import Feature, NonFiniteError, Servo, ShapeError, VisualServoingError

FeatureLike = Union[Feature, Callable[..., Any]]
DesiredLike = Union[Feature, Callable[..., Any], Sequence[float], np.ndarray, Tuple[Any, Any], None]

__all__ = ["Task", "FeatureLike", "DesiredLike"]


class _Rows:
    """One evaluated feature: name, s, L (or None), angle mask."""

    __slots__ = ("name", "s", "L", "angles")

    def __init__(self, name: Optional[str], s: np.ndarray, L: Optional[np.ndarray], angles: np.ndarray):
        self.name, self.s, self.L, self.angles = name, s, L, angles


def _label(index: int, obj: Any, name: Optional[str]) -> str:
    if name:
        return f"task feature {index} ({name})"
    n = getattr(obj, "__name__", None) or getattr(obj, "name", None)
    return f"task feature {index} ({n})" if isinstance(n, str) else f"task feature {index}"


def _as_rows(value: Any, where: str, need_l: bool) -> _Rows:
    """Checks what a feature (or a callable) gave: a Feature, a pair (s, L), or (for a desired value) s."""
    if isinstance(value, Feature):
        angles = np.zeros(value.dim, dtype=bool)
        angles[value.angles] = True
        return _Rows(value.name, value.s, value.L, angles)
    if isinstance(value, tuple) and len(value) == 2:
        s_raw, l_raw = value
    elif need_l:
        raise TypeError(f"{where}: expected a visual_servoing.Feature or a pair (s, L), got {type(value).__name__}")
    else:
        s_raw, l_raw = value, None
    try:
        s = np.asarray(s_raw, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise VisualServoingError(f"{where}: s is not an array of numbers ({exc})") from None
    if s.ndim == 0:
        s = s.reshape(1)
    if s.ndim != 1 or s.size == 0:
        raise ShapeError(f"{where}: s must have shape (k,) with k ≥ 1, got {s.shape}")
    if not np.all(np.isfinite(s)):
        raise NonFiniteError(f"{where}: s must be finite, got {s.tolist()}")
    L: Optional[np.ndarray] = None
    if l_raw is not None:
        try:
            L = np.asarray(l_raw, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise VisualServoingError(f"{where}: L is not an array of numbers ({exc})") from None
        if L.ndim == 1 and s.size == 1 and L.size == 6:
            L = L.reshape(1, 6)
        if L.shape != (s.size, 6):
            raise ShapeError(f"{where}: L must have shape ({s.size}, 6) for s of shape ({s.size},), got {L.shape}")
        if not np.all(np.isfinite(L)):
            raise NonFiniteError(f"{where}: L must be finite (it has NaN or inf entries)")
    return _Rows(None, s, L, np.zeros(s.size, dtype=bool))


class _Entry:
    __slots__ = ("current", "desired", "select", "angles", "name")

    def __init__(self, current, desired, select, angles, name):
        self.current, self.desired, self.select, self.angles, self.name = current, desired, select, angles, name


class Task:
    """Features stacked into ``s``, ``s*``, ``L_s`` (and ``L_{s*}``) and regulated by a :class:`Servo`.

    ``Task(servo)`` uses that servo; otherwise the keyword arguments build one
    (``Task(gain=0.5, interaction="current", inversion="pinv", ...)``).
    """

    def __init__(self, servo: Optional[Servo] = None, **servo_options: Any) -> None:
        if servo is not None and servo_options:
            raise VisualServoingError("give a Servo or its options, not both")
        self.servo: Servo = servo if servo is not None else Servo(**servo_options)
        self._entries: List[_Entry] = []
        self._last: Optional[Tuple[np.ndarray, np.ndarray, np.ndarray, Optional[np.ndarray], np.ndarray]] = None

    def add(
        self,
        current: FeatureLike,
        desired: DesiredLike = None,
        *,
        select: Optional[Sequence[int]] = None,
        angles: Optional[Sequence[int]] = None,
        name: Optional[str] = None,
    ) -> "Task":
        """Adds a feature and its desired value; returns the task.

        ``current``: a :class:`Feature` or a callable giving one or a pair ``(s, L)``.
        ``desired``: a ``Feature``, a callable, an array ``s*`` (then ``L_{s*}`` is unknown: fine for the
        ``"current"`` interaction matrix), a pair ``(s*, L*)``, or ``None`` for ``s* = 0``.
        ``select``: the components to keep (ViSP's ``select``); ``angles``: the components whose error is
        wrapped to (−π, π] (built-in features already say which of theirs are angles).
        """
        if not (isinstance(current, Feature) or callable(current)):
            raise TypeError(
                f"task feature {len(self._entries)}: current must be a Feature or a callable, "
                f"got {type(current).__name__}"
            )
        sel = None if select is None else [int(i) for i in select]
        ang = None if angles is None else [int(i) for i in angles]
        self._entries.append(_Entry(current, desired, sel, ang, name))
        return self

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        n = len(self._entries)
        return f"Task({n} feature{'s' if n != 1 else ''}, {self.servo!r})"

    def _evaluate(self, args: tuple, kwargs: dict) -> Tuple[np.ndarray, np.ndarray, np.ndarray, Optional[np.ndarray], np.ndarray]:
        if not self._entries:
            raise VisualServoingError("the task is empty: add at least one feature")
        needs_l_star = self.servo.interaction in ("desired", "mean")
        s_parts, s_star_parts, l_parts, l_star_parts, angle_parts = [], [], [], [], []
        for i, e in enumerate(self._entries):
            where = _label(i, e.current, e.name)
            cur_value = e.current(*args, **kwargs) if callable(e.current) and not isinstance(e.current, Feature) else e.current
            cur = _as_rows(cur_value, where, need_l=True)
            k = cur.s.size
            if e.desired is None:
                des = _Rows(cur.name, np.zeros(k), None, cur.angles)
            else:
                d = e.desired
                d_value = d(*args, **kwargs) if callable(d) and not isinstance(d, Feature) else d
                des = _as_rows(d_value, f"{where}, desired", need_l=False)
            if des.s.size != k:
                raise VisualServoingError(
                    f"{where}: current has {k} components but desired has {des.s.size}"
                )
            if cur.name is not None and des.name is not None and cur.name != des.name:
                raise VisualServoingError(
                    f"{where}: current feature `{cur.name}` does not match desired feature `{des.name}`"
                )
            angles = cur.angles.copy()
            if e.angles is not None:
                for a in e.angles:
                    if not 0 <= a < k:
                        raise VisualServoingError(f"{where}: angle index {a} out of range for {k} components")
                    angles[a] = True
            rows = np.arange(k)
            if e.select is not None:
                bad = [j for j in e.select if not 0 <= j < k]
                if bad:
                    raise VisualServoingError(
                        f"{where}: selection names component {bad[0]}, but the feature has {k} components"
                    )
                rows = np.array(sorted(set(e.select)), dtype=int)
            if needs_l_star and des.L is None:
                raise VisualServoingError(
                    f"{where}: interaction={self.servo.interaction!r} needs L at the desired feature: give "
                    "desired as a Feature, a callable returning one, or a pair (s*, L*)"
                )
            assert cur.L is not None
            s_parts.append(cur.s[rows])
            s_star_parts.append(des.s[rows])
            l_parts.append(cur.L[rows])
            l_star_parts.append(des.L[rows] if des.L is not None else None)
            angle_parts.append(angles[rows])
        s = np.concatenate(s_parts)
        s_star = np.concatenate(s_star_parts)
        L = np.vstack(l_parts)
        L_star = None if any(p is None for p in l_star_parts) else np.vstack(l_star_parts)  # type: ignore[arg-type]
        return s, s_star, L, L_star, np.concatenate(angle_parts)

    def step(self, *args: Any, **kwargs: Any) -> np.ndarray:
        """Evaluates the features (callables get ``*args, **kwargs``), stacks them and returns the camera
        twist ``v = (v, ω)`` (6,) of the servo's law."""
        s, s_star, L, L_star, angles = self._evaluate(args, kwargs)
        self._last = (s, s_star, L, L_star, angles)
        return self.servo.step(s, s_star, L, L_star, angles)

    def _need(self) -> Tuple[np.ndarray, np.ndarray, np.ndarray, Optional[np.ndarray], np.ndarray]:
        if self._last is None:
            raise VisualServoingError("the task has not been stepped yet")
        return self._last

    @property
    def s(self) -> np.ndarray:
        """``s`` of the last step."""
        return self._need()[0]

    @property
    def s_star(self) -> np.ndarray:
        """``s*`` of the last step."""
        return self._need()[1]

    @property
    def error(self) -> np.ndarray:
        """``e = s − s*`` of the last step, angles wrapped to (−π, π]."""
        s, s_star, _, _, angles = self._need()
        e = s - s_star
        e[angles] = np.pi - (np.pi - e[angles]) % (2 * np.pi)  # (−π, π], as the core wraps
        return e

    @property
    def L(self) -> np.ndarray:
        """``L_s`` of the last step."""
        return self._need()[2]

    @property
    def L_star(self) -> Optional[np.ndarray]:
        """``L_{s*}`` of the last step (None when a desired value had no matrix)."""
        return self._need()[3]

    @property
    def diagnostics(self):
        """The servo's diagnostics of the last step."""
        return self.servo.diagnostics
