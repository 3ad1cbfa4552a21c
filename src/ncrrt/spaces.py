"""N-dimensional box spaces with a user's point-validity function.

The validity function is either

* a numba-compiled function ``free(q) -> bool`` over one point ``q`` (shape ``(d,)``):
  it runs inside the compiled loop at full speed; or
* a plain Python function ``free(points) -> array of bool`` over an ``(m, d)`` array:
  the loop calls it with every point of a motion or of a cluster at once, through a
  callback (slower, same results).

A motion is free when every point on it at a spacing of at most `resolution` is free,
both ends included (SPEC section 1). The box is closed: ``lo <= q <= hi``. This is the
resolution rule. The default `resolution` is `DEFAULT_RESOLUTION` (0.001) times the
longest side of the box, chosen from benchmarks/bench_box_resolution.py. With an exact
point test and closed obstacles the rule guarantees that:

* every part of a returned motion inside an obstacle is shorter than `resolution`, so
  a wall at least `resolution` thick (measured across it) is never crossed;
* every point of a returned path is within ``resolution / 2`` of a point the validity
  function called free, so obstacles grown by ``resolution / 2`` (as
  examples/boxes_3d.py does, by the whole resolution) make paths exact.

It does not guarantee that a path misses thinner obstacles, nor corners: a motion may
cut a corner by a chord shorter than `resolution` (in that bench, 2.9% of paths at the
default touched an obstacle, none crossed a wall). Nor does it hold for a validity
function that is not exact. For an exact answer give ``motion_free_fn(a, b) -> bool``
(numba or Python), which then decides every motion, `simplify`'s too, as OMPL's
MotionValidator does.

Every answer must be True or False (or 1 or 0, of any numeric type): one per point from
a validity function, as an (m,) or (m, 1) array or sequence, and one from a motion
validator. Any other answer (0.5, nan, 7, a list, a wrong length, a numba function typed
to return an array) stops the run with one InputError naming the function; it is never
read as "free".

Axes may wrap: ``wrap=[False, True, ...]`` makes an axis circular with period
``hi - lo`` (a revolute joint: lo = -pi, hi = pi). Distances, steering, motion
interpolation and nearest neighbours then go the shortest way round, and points are
kept in [lo, hi).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .errors import InputError
from .protocol import space_changed

#: Default motion-check spacing, as a fraction of the box's longest side, chosen by the
#: criterion of benchmarks/bench_box_resolution.py: no candidate kept the share of paths
#: that touch an obstacle at or below 1%, so the criterion takes its finest candidate.
DEFAULT_RESOLUTION = 0.001


def _is_numba_function(fn) -> bool:
    try:
        from numba.core.registry import CPUDispatcher
    except ImportError:  # pragma: no cover
        return False
    return isinstance(fn, CPUDispatcher)


def _verdicts(res, m: int, name: str = "is_free_fn") -> np.ndarray:
    """The answer `res` of the user's `name` for `m` points as m bools, or an InputError:
    one bool (True / False, or 1 / 0 of any numeric type) per point, as an (m,) or
    (m, 1) array or sequence; anything else (0.5, nan, 7, another shape) is refused."""
    from .formats._files import brief

    try:
        a = np.asarray(res)
    except (TypeError, ValueError):  # a ragged sequence
        a = None
    if a is None or a.shape not in ((m,), (m, 1)):
        got = f"shape {a.shape}" if a is not None and a.ndim else f"{brief(res)}"
        raise InputError(
            f"{name} returned {got} for {m} point{'s' if m != 1 else ''}; it must return "
            "one bool per row of its (m, d) argument"
        )
    a = a.reshape(-1)
    if a.dtype == np.bool_:
        return a
    if a.dtype.kind in "iuf":
        ok = (a == 0) | (a == 1)
        if ok.all():
            return a != 0
        raise InputError(
            f"{name} returned {a[~ok][0].item()!r} for a point; it must return True or False "
            "(or 1 or 0) for each point"
        )
    raise InputError(
        f"{name} returned values of type {a.dtype} ({brief(res)}); it must return True or "
        "False (or 1 or 0) for each point"
    )


def _verdict(v, name: str = "motion_free_fn") -> bool:
    """The user's `name` answer for one point or motion as a bool, or an InputError: True
    / False, or 1 / 0 of any numeric type (a 0-d array too); 0.5, nan, 7, a list or any
    other value is refused."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, np.ndarray) and v.shape == () and v.dtype.kind in "biuf":
        v = v.item()
    if isinstance(v, (int, float, np.integer, np.floating)) and (v == 0 or v == 1):
        return bool(v)
    from .formats._files import brief

    raise InputError(f"{name} returned {brief(v)}; it must return True or False (or 1 or 0)")


def _check_numba_result(fn, name: str) -> None:
    """Refuse a compiled `name` whose result numba typed as other than a bool or a number
    (an array, a tuple, ...): it cannot be read as free or blocked."""
    from numba import types

    for sig in fn.nopython_signatures:
        rt = sig.return_type
        if not isinstance(rt, (types.Boolean, types.Integer, types.Float)):
            raise InputError(
                f"{name} must return a bool (True = free); numba typed its result as {rt}"
            )


@dataclass(eq=False)
class BoxSpace:
    """The box ``[lo, hi]`` in d dimensions (d >= 2) with validity function `is_free_fn`.

    Parameters
    ----------
    lo, hi : sequences of d floats, ``lo < hi`` on every axis.
    is_free_fn : the point-validity function (see the module docs), or None for an
        obstacle-free box.
    resolution : largest spacing of the points a motion is checked at; default
        ``DEFAULT_RESOLUTION`` (0.001) times the longest side of the box. A wall at least
        this thick is never crossed; corners can be cut by a chord shorter than it, and
        thinner obstacles crossed (see the module docs).
    wrap : per axis, True for a circular axis of period ``hi - lo``; default all flat.
    motion_free_fn : an exact motion check ``motion_free_fn(a, b) -> bool`` (a
        ``numba.njit`` function, or plain Python, called once per motion); it replaces the
        resolution rule for every motion of a run.
    """

    lo: Sequence[float]
    hi: Sequence[float]
    is_free_fn: Callable | None = None
    resolution: float | None = None
    wrap: Sequence[bool] | None = None
    motion_free_fn: Callable | None = None
    _compiled: object = field(default=None, init=False, repr=False)
    _compiled_motion: object = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        lo = np.asarray(self.lo, dtype=float).reshape(-1)
        hi = np.asarray(self.hi, dtype=float).reshape(-1)
        if lo.shape != hi.shape:
            raise InputError(f"lo and hi differ in length: {lo.size} and {hi.size}")
        if lo.size < 2:
            raise InputError(f"a space needs at least 2 dimensions, got {lo.size}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise InputError("the bounds lo and hi must be finite")
        if np.any(hi <= lo):
            axis = int(np.argmax(hi <= lo))
            raise InputError(
                f"hi must exceed lo on every axis; axis {axis}: [{lo[axis]}, {hi[axis]}]"
            )
        self.lo = lo
        self.hi = hi
        if self.resolution is None:
            self.resolution = DEFAULT_RESOLUTION * float(np.max(hi - lo))
        if not (math.isfinite(self.resolution) and self.resolution > 0):
            raise InputError(f"resolution must be a positive number, got {self.resolution}")
        self.resolution = float(self.resolution)
        if self.is_free_fn is not None and not callable(self.is_free_fn):
            raise InputError("is_free_fn must be callable")
        if self.motion_free_fn is not None and not callable(self.motion_free_fn):
            raise InputError("motion_free_fn must be callable")
        wrap = [False] * lo.size if self.wrap is None else [bool(w) for w in self.wrap]
        if len(wrap) != lo.size:
            raise InputError(f"wrap has {len(wrap)} entries; the space has {lo.size} axes")
        self.wrap = tuple(wrap)
        self.period = np.where(np.array(wrap, dtype=bool), hi - lo, 0.0)

    def __setattr__(self, name: str, value: Any) -> None:
        """A field reassigned on a built box (``box.is_free_fn = f``) is checked as the
        constructor checks it, and what was worked out from the box goes: its compiled
        wrappers and every call plan() kept for it (`protocol.space_changed`)."""
        d = self.__dict__
        old = d.get(name)
        object.__setattr__(self, name, value)
        if "period" not in d or d.get("_checking") or name.startswith("_"):
            return  # the constructor's own stores, or a cache
        object.__setattr__(self, "_checking", True)
        try:
            self.__post_init__()
        except InputError:
            object.__setattr__(self, name, old)  # refused: the box stays as it was
            raise
        finally:
            object.__setattr__(self, "_checking", False)
        object.__setattr__(self, "_compiled", None)
        object.__setattr__(self, "_compiled_motion", None)
        space_changed(self)

    def _periods(self) -> list[float]:
        """[nper, period..., motion address] as `plan` packs them into the world's wf
        (nper = 0 for a flat space, else d)."""
        head = [0.0] if not any(self.wrap) else [float(self.dim), *self.period.tolist()]
        return head

    def canonical(self, points) -> np.ndarray:
        """`points` with wrapped axes brought into [lo, hi)."""
        p = np.array(points, dtype=float)
        if any(self.wrap):
            w = self.period > 0
            x, lo, hi = p[..., w], self.lo[w], self.hi[w]
            inside = (x >= lo) & (x < hi)  # in range already: kept bit for bit
            p[..., w] = np.where(inside, x, lo + np.mod(x - lo, self.period[w]))
        return p

    def delta(self, a, b) -> np.ndarray:
        """b - a, the shortest way round on wrapped axes."""
        t = np.asarray(b, dtype=float) - np.asarray(a, dtype=float)
        if any(self.wrap):
            w = self.period > 0
            t[..., w] -= self.period[w] * np.floor(t[..., w] / self.period[w] + 0.5)
        return t

    def distance(self, a, b) -> float:
        """The space's distance (Euclidean, the shortest way round on wrapped axes)."""
        return float(np.linalg.norm(self.delta(a, b)))

    @property
    def dim(self) -> int:
        return int(self.lo.size)

    @property
    def compiled(self) -> bool:
        """True when the validity function runs inside the compiled loop."""
        return self.is_free_fn is None or _is_numba_function(self.is_free_fn)

    @property
    def fixed_world(self) -> bool:
        """True when the validity and motion functions are compiled (or absent): the
        checks are then pure and the packed world calls no Python (`protocol.Space`)."""
        fn = self.motion_free_fn
        return self.compiled and (fn is None or _is_numba_function(fn))

    def describe_bounds(self) -> str:
        return " x ".join(f"[{a:g}, {b:g}]" for a, b in zip(self.lo, self.hi, strict=True))

    def contains(self, point) -> bool:
        p = self.canonical(point)
        return bool(np.all(p >= self.lo) and np.all(p <= self.hi))

    def is_free(self, points) -> np.ndarray | bool:
        """Point validity of one point (bool) or of an (m, d) array ((m,) bool)."""
        p = self.canonical(points)
        single = p.ndim == 1
        p = np.atleast_2d(p)
        inside = np.all((p >= self.lo) & (p <= self.hi), axis=1)
        out = np.zeros(len(p), dtype=bool)
        fn = self.is_free_fn
        if fn is None:
            out = inside
        elif _is_numba_function(fn):
            for i in np.nonzero(inside)[0]:
                out[i] = _verdict(fn(np.ascontiguousarray(p[i])), "is_free_fn")
        else:
            if inside.any():
                sub = p[inside].copy()
                out[inside] = _verdicts(fn(sub), len(sub))
        return bool(out[0]) if single else out

    def motion_free(self, a, b) -> bool:
        """The user's `motion_free_fn` when given, else: every point on a-b at spacing <=
        resolution is free, both ends included (the shortest way round on wrapped axes)."""
        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        if self.motion_free_fn is not None:
            return _verdict(self.motion_free_fn(np.ascontiguousarray(a), np.ascontiguousarray(b)))
        u = self.delta(a, b)
        n = max(1, math.ceil(float(np.linalg.norm(u)) / self.resolution))
        t = np.arange(n + 1) / n
        pts = self.canonical(a[None, :] + u[None, :] * t[:, None])
        pts[-1] = b
        return bool(np.all(self.is_free(pts)))

    # ---- what the compiled loop calls
    def suggested_params(self, takes=None) -> dict:
        """{}: a box's step and radius are the planner's defaults or the user's."""
        return {}

    def pack_world(self, flags, errors, *, step, span, resolution=None, ahead=False):
        """The compiled world (`ncrrt.protocol.Space`): the validity callee (a compiled
        function, or a Python one behind a batch callback bound to this call's `flags`
        and `errors`), the motion validator, the periods and EXTEND's `step`. A motion
        is checked every `resolution` (default: the space's), so the scratch rows grow
        with `span`; checked `ahead` in batches, they hold the motions ahead too."""
        from . import codes
        from ._kernels.kinds import AHEAD
        from .protocol import NO_GRID, WorldPack

        res = float(resolution or self.resolution)
        kind, check, keep = self._callee(flags, errors)
        data = np.array([0.0, 0.0, 1.0, res, *self._periods(), float(keep[1][0]), step])
        rows = math.ceil(span / res) + 2
        if ahead and kind == codes.WORLD_FN_BATCH:
            rows *= AHEAD + 1
        return WorldPack(kind, NO_GRID, data, self.lo, self.hi, check, rows, keep)

    def _callee(self, flags: np.ndarray, errors: list):
        """(world kind, callee address, object to keep alive during the call).

        A compiled validity function is wrapped once and shared (it holds no state); a
        Python one gets a new callback per run, bound to that run's `flags` and `errors`,
        so concurrent runs on one space never share per-run state.
        """
        from . import codes
        from ._kernels.callee import address_of

        if self.is_free_fn is None or _is_numba_function(self.is_free_fn):
            if self._compiled is None:
                fn = self.is_free_fn
                self._compiled = (
                    _always_free(self.lo, self.hi)
                    if fn is None
                    else _wrap_numba(fn, self.lo, self.hi)
                )
            kind, addr, keep = codes.WORLD_FN, self._compiled[1], self._compiled
        else:
            cb = _wrap_python(self.is_free_fn, self.lo, self.hi, flags, errors)
            kind, addr, keep = codes.WORLD_FN_BATCH, address_of(cb), cb
        return kind, addr, (keep, self._motion_callee(flags, errors))

    def _motion_callee(self, flags: np.ndarray, errors: list):
        """(address of the user's motion validator or 0, object to keep alive)."""
        fn = self.motion_free_fn
        if fn is None:
            return 0, None
        from ._kernels.callee import address_of

        if _is_numba_function(fn):
            if self._compiled_motion is None:
                self._compiled_motion = _wrap_numba_motion(fn)
            return self._compiled_motion[1], self._compiled_motion
        cb = _wrap_python_motion(fn, flags, errors)
        return address_of(cb), cb


#: `_always_free`'s checks by their bounds' bytes, the last few (each a compile of about
#: 0.2 CPU-s: a script or a test suite makes many boxes with the same bounds)
_ALWAYS_FREE: dict = {}
_ALWAYS_FREE_MAX = 32


def _always_free(lo: np.ndarray, hi: np.ndarray):
    """Every point of the box is free; points outside it are not (a motion toward a
    target outside the box, e.g. MSL's unclipped zoom box, must stop at its edge). The
    check is compiled once per bounds (kept for the last `_ALWAYS_FREE_MAX`)."""
    lo = np.array(lo, dtype=np.float64)
    hi = np.array(hi, dtype=np.float64)
    key = (lo.shape, lo.tobytes(), hi.tobytes())
    got = _ALWAYS_FREE.pop(key, None)
    if got is None:
        got = _box_check(lo, hi)
    _ALWAYS_FREE[key] = got  # the most recent last
    while len(_ALWAYS_FREE) > _ALWAYS_FREE_MAX:
        del _ALWAYS_FREE[next(iter(_ALWAYS_FREE))]
    return got


def _box_check(lo: np.ndarray, hi: np.ndarray):
    """`_always_free`'s check, compiled for the bounds `lo`, `hi` (its own copies)."""
    from numba import carray, cfunc

    from ._kernels.callee import CHECK_SIG, address_of

    @cfunc(CHECK_SIG)
    def check(points, m, d, out):
        pts = carray(points, (m, d))
        for i in range(m):
            ok = 1
            for j in range(d):
                if not (pts[i, j] >= lo[j] and pts[i, j] <= hi[j]):
                    ok = 0
            out[i] = ok

    return check, address_of(check)


def _wrap_numba(fn, lo: np.ndarray, hi: np.ndarray):
    """A C-callable wrapper around the user's compiled ``free(q) -> bool``. As for a
    Python function, only points inside the box reach it; the others are infeasible."""
    from numba import carray, cfunc
    from numba.core.errors import TypingError

    from ._kernels.callee import CHECK_SIG, address_of

    lo = lo.copy()
    hi = hi.copy()

    def check(points, m, d, out):
        pts = carray(points, (m, d))
        for i in range(m):
            out[i] = 0
            inside = True
            for j in range(d):
                if not (pts[i, j] >= lo[j] and pts[i, j] <= hi[j]):
                    inside = False
            if inside:
                v = fn(pts[i])
                if v == 1:
                    out[i] = 1
                elif v != 0:  # 0.5, nan, 7: the run stops and plan() raises this
                    raise InputError(
                        "is_free_fn returned a value other than True or False (1 or 0)"
                    )

    try:
        check = cfunc(CHECK_SIG)(check)
    except TypingError as e:
        raise InputError(
            f"is_free_fn must return a bool (True = free) for a point (d,): {_first_line(e)}"
        ) from None
    _check_numba_result(fn, "is_free_fn")
    return check, address_of(check)


def _first_line(e: BaseException) -> str:
    """The first line of numba's message, without its terminal colour codes."""
    import re

    text = re.sub(r"\x1b\[[0-9;]*m", "", str(e))
    lines = [t.strip() for t in text.splitlines() if t.strip()]
    return lines[1] if len(lines) > 1 else (lines[0] if lines else type(e).__name__)


def _wrap_python(fn, lo: np.ndarray, hi: np.ndarray, flags: np.ndarray, errors: list):
    """A ctypes callback around the user's Python ``free(points) -> bools``.

    Only points inside the box reach the user's function; the others are infeasible.
    An exception in the user's function is kept, every point is reported infeasible,
    and the loop is told to stop; `plan` then raises it. The loop passes a few fixed
    buffers (motion points, cluster, candidate block), so the numpy views of each are
    made once per run (at the most rows asked so far) and sliced.
    """
    import ctypes

    from ._kernels.callee import CHECK_CTYPE_ADDR

    views: dict = {}
    f64p = ctypes.POINTER(ctypes.c_double)
    u8p = ctypes.POINTER(ctypes.c_uint8)

    def check(points, m, d, out):
        got = views.get((points, out))
        if got is None or len(got[1]) < m:  # the widest view of each buffer so far
            got = (
                np.ctypeslib.as_array(ctypes.cast(points, f64p), shape=(m, d)),
                np.ctypeslib.as_array(ctypes.cast(out, u8p), shape=(m,)),
            )
            views[(points, out)] = got
        pts, o = got[0][:m], got[1][:m]
        if flags[0]:
            o[:] = 0
            return
        try:
            if (pts >= lo).all() and (pts <= hi).all():
                o[:] = _verdicts(fn(pts.copy()), m)
                return
            inside = np.all((pts >= lo) & (pts <= hi), axis=1)
            o[:] = 0
            if inside.any():
                sub = pts[inside].copy()
                o[inside] = _verdicts(fn(sub), len(sub))
        except BaseException as e:
            errors.append(e)
            flags[0] = 1  # the loop stops at its next check
            o[:] = 0

    return CHECK_CTYPE_ADDR(check)  # kept alive by plan() during the call


def _wrap_numba_motion(fn):
    """A C-callable wrapper around the user's compiled ``motion_free(a, b) -> bool``."""
    from numba import carray, cfunc
    from numba.core.errors import TypingError

    from ._kernels.callee import MOTION_SIG, address_of

    def motion(a, b, d):
        v = fn(carray(a, (d,)), carray(b, (d,)))
        if v == 1:
            return 1
        if v != 0:  # 0.5, nan, 7: the run stops and plan() raises this
            raise InputError("motion_free_fn returned a value other than True or False (1 or 0)")
        return 0

    try:
        motion = cfunc(MOTION_SIG)(motion)
    except TypingError as e:
        raise InputError(
            f"motion_free_fn must return a bool (True = free) for two points: {_first_line(e)}"
        ) from None
    _check_numba_result(fn, "motion_free_fn")
    return motion, address_of(motion)


def _wrap_python_motion(fn, flags: np.ndarray, errors: list):
    """A ctypes callback around the user's Python ``motion_free(a, b) -> bool``; an
    exception is kept, the motion reported blocked and the loop told to stop."""
    from ._kernels.callee import MOTION_CTYPE

    def motion(a, b, d):
        if flags[0]:
            return 0
        try:
            pa = np.ctypeslib.as_array(a, shape=(d,)).copy()
            pb = np.ctypeslib.as_array(b, shape=(d,)).copy()
            return 1 if _verdict(fn(pa, pb)) else 0
        except BaseException as e:
            errors.append(e)
            flags[0] = 1
            return 0

    return MOTION_CTYPE(motion)
