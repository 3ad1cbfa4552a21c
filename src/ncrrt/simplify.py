"""Path simplification: vertex reduction, random shortcutting and smoothing.

`simplify` shortens a path the way OMPL's ``PathSimplifier`` does, with one guarantee
more: every motion it produces goes through the space's own motion check, the one the
planner uses, so a simplified path is exactly as valid as a raw one. On a grid map that
is the corner rule (cells are closed squares: no motion touches a blocked cell, not even
along an edge or at a corner; SPEC section 1); on a `BoxSpace`, its ``motion_free_fn``
when it has one, else points at the space's `resolution` (or the `resolution` given),
which is what planning guarantees and no more (a corner can be cut by a chord shorter
than `resolution`). The start and the end of the path never move. It is seeded: the
same path, space, options and seed give the same result in any process.

The three moves, in order:

* **vertex reduction**: from each kept vertex, skip ahead to the farthest later vertex
  that a straight free motion reaches (tried from the path's end backward);
* **random shortcutting** (`shortcuts` attempts): two random points along the path,
  each anywhere on a segment; when the straight motion between them is free and shorter
  than the path between them, it replaces that part (the three new motions -- vertex to
  first point, first to second point, second point to vertex -- are all checked);
  shortcuts and vertex reduction repeat, up to `MAX_ROUNDS` times, while the path
  shortens;
* **smoothing** (``smooth=True``, `smooth_rounds` rounds): subdivide every segment at its
  midpoint, then move each interior vertex halfway toward the midpoint of its two
  neighbours when both new motions are free (a B-spline-like averaging; the local
  length never grows, by convexity).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import carray

from . import codes
from ._config import CFUNC, JIT, JIT_INNER, JIT_RECORD_NRT
from ._jit import cfunc, njit
from ._kernels.callee import KIND_SIG, call_kind, f64_ptr
from ._kernels.car import (
    B_A,
    B_B,
    B_RES,
    B_REV,
    B_W,
    BLK,
    OP_CAR_COST,
    P_R,
    car_canon,
    car_off,
)
from ._kernels.collision import _grid_motion_field
from ._kernels.curves import path_point
from ._kernels.kinds import entry_address
from ._kernels.pick import IM1
from ._kernels.rng import _next_double
from ._kernels.world import (
    CTX_DATA,
    CTX_VALUE,
    CTX_WORLD,
    N_FLAGS,
    OP_MOTION,
    W_NPER,
    W_PERIOD,
    X_KADDR,
    X_LEN,
    make_world,
    pdist2,
    world_from_ctx,
    world_scratch,
    wrap_coord,
    wrap_delta,
)
from .codes import C_MOTION_CHECKS, WORLD_GRID
from .errors import InputError
from .run_inputs import as_space, resolve_seed, rng_state

__all__ = ["simplify"]

MAX_ROUNDS = 5  # rounds of `shortcuts` attempts plus vertex reduction, while it helps

# Every motion check goes through the world kind's entry by its address (`_free`): a
# grid's is `_grid_entry` below, compiled once, every other kind's is the one the
# planners call (`ncrrt._kernels.kinds`, the cars' `ncrrt._kernels.car`), so no copy of
# a motion check is compiled into the simplifier's kernels (inlined at each of their
# call sites, the checks were most of a first simplify's compile). The entry rebuilds
# the world from its context `ctx` (int64[X_LEN], `world.CTX_WORLD`), which `_context`
# lays out in Python: the kernels build no `World` (its 25 arrays were part of every
# helper's arguments). The helpers have no Python or C wrappers (only the two kernels
# are called from Python).


def _grid_entry(wctx, op, a, b):
    """A grid world's OP_MOTION (`ncrrt._kernels.kinds`' entries' signature): the check
    `motion_free` makes inline on a grid (the clearance field, then the walk), its
    counters too."""
    w = world_from_ctx(carray(wctx, (X_LEN,)))
    pa = carray(f64_ptr(a), (2,))
    pb = carray(f64_ptr(b), (2,))
    free = _grid_motion_field(
        w.blocked, w.wf, w.org, w.inv, pa[0], pa[1], pb[0], pb[1], IM1, IM1, w.counts
    )
    return 1 if free else 0


_GRID_ENTRY: list = []


def _entry_address(kind: int) -> int:
    """The address of the entry `_free` calls for world kind `kind`, compiled (or loaded
    from the disk cache) on first use."""
    if kind != WORLD_GRID:
        return entry_address(kind)
    if not _GRID_ENTRY:
        _GRID_ENTRY.append(cfunc(KIND_SIG, **CFUNC)(_grid_entry))
    return int(_GRID_ENTRY[0].address)


@njit(**JIT)
def _world(kind, blocked, wf, lo, hi, check, kaddr, buf_rows, counts, flags):
    """The `World` compiled code builds outside a run (`make_world`), for Python: the
    tests' worlds, and what `_context` lays out (tests/test_simplify_context.py)."""
    return make_world(kind, blocked, wf, lo, hi, check, kaddr, counts, flags, buf_rows, lo.shape[0])


def _context(world: Any, kaddr: int, counts: np.ndarray, flags: np.ndarray) -> tuple:
    """The context of packed world `world` (a `WorldPack`) with entry `kaddr`, the
    counters `counts` and flags `flags`: int64[X_LEN], each slot of `CTX_WORLD` set
    from the World `make_world` would build (its scratch arrays made here, as it makes
    them); and those arrays, which must live as long as the compiled call."""
    fields = {
        "kind": world.kind,
        "check": world.check,
        "kaddr": kaddr,
        "blocked": world.blocked,
        "wf": world.data,
        "lo": world.lo,
        "hi": world.hi,
        "counts": counts,
        "flags": flags,
    }
    # motion-check scratch rows: the longest motion's
    for name, dt, shape, fill in world_scratch(world.lo.shape[0], world.rows + 1):
        fields[name] = np.empty(shape, dt) if fill is None else np.full(shape, fill, dt)
    ctx = np.zeros(X_LEN, np.int64)
    for slot, name, what in CTX_WORLD:
        v = fields[name]
        if what == CTX_VALUE:
            ctx[slot] = v
        else:
            if not v.flags.c_contiguous:  # pragma: no cover - every space packs them so
                raise AssertionError(name)
            ctx[slot] = v.ctypes.data if what == CTX_DATA else v.shape[what]
    return ctx, fields


@njit(**JIT_INNER)
def _free(ctx, counts, a, b):
    """`motion_free(world, a, b)` of the world of context `ctx` (one motion check
    counted in `counts`), through its entry (`_entry_address`)."""
    counts[C_MOTION_CHECKS] += 1
    return call_kind(ctx[X_KADDR], ctx.ctypes.data, OP_MOTION, a.ctypes.data, b.ctypes.data) != 0


@njit(**JIT_INNER)
def _set_row(dst, r, src):
    """``dst[r] = src`` element by element: numba's slice assignment from an array
    compiles its message for mismatched shapes (str, repr, unicode: about 3 CPU-s of
    a first simplify)."""
    for k in range(src.shape[0]):
        dst[r, k] = src[k]


@njit(**JIT_INNER)
def _seg_len(per, a, b):
    """The space's distance between points `a` and `b` (Euclidean; the shortest way
    round on wrapped axes: `per` the axes' periods, empty when none wraps)."""
    return math.sqrt(pdist2(per, a, b))


@njit(**JIT_INNER)
def _lerp(per, lo, a, b, t, out):
    """The point a fraction `t` of the way from `a` to `b` into `out` (the shortest way
    round on wrapped axes, wrapped into range: `per` and `lo` the axes' periods and
    lower bounds)."""
    for k in range(a.shape[0]):
        if per.shape[0] != 0 and per[k] > 0.0:
            out[k] = wrap_coord(a[k] + wrap_delta(b[k] - a[k], per[k]) * t, lo[k], per[k])
        else:
            out[k] = a[k] + (b[k] - a[k]) * t


@njit(**JIT_INNER)
def _average(per, lo, a, b, c, out):
    """(a + 2 b + c) / 4 into `out`; on wrapped axes taken about `b` the shortest way
    round, wrapped into range."""
    for k in range(b.shape[0]):
        if per.shape[0] != 0 and per[k] > 0.0:
            u = wrap_delta(a[k] - b[k], per[k]) + wrap_delta(c[k] - b[k], per[k])
            out[k] = wrap_coord(b[k] + 0.25 * u, lo[k], per[k])
        else:
            out[k] = 0.25 * (a[k] + 2.0 * b[k] + c[k])


@njit(**JIT_RECORD_NRT)
def _reduce(ctx, counts, p):
    """Vertex reduction: from each kept vertex, the farthest later vertex a free motion
    reaches (tried from the end backward); the kept vertices of `p` (m, d)."""
    m = p.shape[0]
    keep = np.zeros(m, dtype=np.bool_)
    keep[0] = True
    i = 0
    while i < m - 1:
        j = m - 1
        while j > i + 1 and not _free(ctx, counts, p[i], p[j]):
            j -= 1
        keep[j] = True
        i = j
    return p[keep].copy()


@njit(**JIT_INNER)
def _path_length(per, p):
    """Sum of the segment lengths of path `p` (m, d)."""
    s = 0.0
    for i in range(1, p.shape[0]):
        s += _seg_len(per, p[i - 1], p[i])
    return s


@njit(**JIT_INNER)
def _cuts(cum, rng):
    """A shortcut's two cut points, drawn from random state `rng` uniformly by arc length
    along a path whose cumulative lengths are `cum` (m >= 3 vertices): (i, j, s1, s2),
    s1 <= s2 the arc lengths and i <= j the segments they fall in."""
    m = cum.shape[0]
    total = cum[m - 1]
    s1 = _next_double(rng) * total
    s2 = _next_double(rng) * total
    if s2 < s1:
        s1, s2 = s2, s1
    i = 0
    while i < m - 2 and cum[i + 1] <= s1:
        i += 1
    j = i
    while j < m - 2 and cum[j + 1] <= s2:
        j += 1
    return i, j, s1, s2


@njit(**JIT_RECORD_NRT)
def _spliced(p, i, a, skip_a, b, skip_b, j):
    """Path `p` with its segments i..j replaced by the shortcut through `a` and `b`:
    p[:i + 1], a (unless `skip_a`: it is p[i]), b (unless `skip_b`: it is p[j + 1]),
    p[j + 1:]."""
    m = p.shape[0]
    n_new = (i + 1) + (0 if skip_a else 1) + (0 if skip_b else 1) + (m - j - 1)
    out = np.empty((n_new, p.shape[1]))
    r = 0
    for t in range(i + 1):
        _set_row(out, r, p[t])
        r += 1
    if not skip_a:
        _set_row(out, r, a)
        r += 1
    if not skip_b:
        _set_row(out, r, b)
        r += 1
    for t in range(j + 1, m):
        _set_row(out, r, p[t])
        r += 1
    return out


@njit(**JIT_RECORD_NRT)
def _shortcut(ctx, counts, per, lo, p, rng, attempts):
    """`attempts` random shortcuts of path `p` (m, d) in the world of `ctx`, the two
    points drawn from random state `rng` (uint64[4]); returns the new path."""
    d = p.shape[1]
    a = np.empty(d)
    b = np.empty(d)
    for _ in range(attempts):
        m = p.shape[0]
        if m < 3:
            break
        cum = np.zeros(m)
        for i in range(1, m):
            cum[i] = cum[i - 1] + _seg_len(per, p[i - 1], p[i])
        i, j, s1, s2 = _cuts(cum, rng)
        if i == j:
            continue
        li = cum[i + 1] - cum[i]
        lj = cum[j + 1] - cum[j]
        ti = (s1 - cum[i]) / li if li > 0.0 else 0.0
        tj = (s2 - cum[j]) / lj if lj > 0.0 else 0.0
        _lerp(per, lo, p[i], p[i + 1], ti, a)
        _lerp(per, lo, p[j], p[j + 1], tj, b)
        if _seg_len(per, a, b) >= (s2 - s1) * (1.0 - 1e-12):
            continue
        # the new motions: p[i] -> a -> b -> p[j + 1]
        if not _free(ctx, counts, p[i], a):
            continue
        if not _free(ctx, counts, a, b):
            continue
        if not _free(ctx, counts, b, p[j + 1]):
            continue
        skip_a = ti == 0.0
        skip_b = tj == 1.0
        p = _spliced(p, i, a, skip_a, b, skip_b, j)
    return p


@njit(**JIT_RECORD_NRT)
def _smooth(ctx, counts, per, lo, p, rounds):
    """`rounds` of subdivision and averaging of the interior vertices of path `p` (m, d)
    in the world of `ctx` (every new motion checked); returns the new path."""
    d = p.shape[1]
    t = np.empty(d)
    for _ in range(rounds):
        m = p.shape[0]
        q = np.empty((2 * m - 1, d))
        r = 0
        for i in range(m - 1):
            _set_row(q, r, p[i])
            r += 1
            if per.shape[0] == 0:
                for k in range(d):
                    t[k] = 0.5 * (p[i, k] + p[i + 1, k])
            else:
                _lerp(per, lo, p[i], p[i + 1], 0.5, t)
            if _free(ctx, counts, p[i], t) and _free(ctx, counts, t, p[i + 1]):
                _set_row(q, r, t)
                r += 1
        _set_row(q, r, p[m - 1])
        r += 1
        p = q[:r].copy()
        for i in range(1, p.shape[0] - 1):
            _average(per, lo, p[i - 1], p[i], p[i + 1], t)
            if _free(ctx, counts, p[i - 1], t) and _free(ctx, counts, t, p[i + 1]):
                _set_row(p, i, t)
    return p


@njit(**JIT)
def simplify_kernel(ctx, counts, per, lo, path, rng, attempts, reduce, rounds):
    """Simplify `path` (m, d) in the world of context `ctx` (`_context`), `per` and `lo`
    its axes' periods (empty when none wraps) and lower bounds: vertex reduction when
    `reduce`, `attempts` random shortcuts drawn from `rng` (uint64[4]), `rounds`
    smoothing rounds (0: none). `counts` (int64[N_COUNTS], the context's) gets the
    checks made."""
    p = path.copy()
    if p.shape[0] < 3:
        return p
    if reduce:
        p = _reduce(ctx, counts, p)
    for _ in range(MAX_ROUNDS):  # shortcut and reduce again while the path shortens
        before = _path_length(per, p)
        p = _shortcut(ctx, counts, per, lo, p, rng, attempts)
        if reduce:
            p = _reduce(ctx, counts, p)
        if not _path_length(per, p) < before * (1.0 - 1e-9) or attempts == 0:
            break
    if rounds > 0:
        p = _smooth(ctx, counts, per, lo, p, rounds)
    return p


# ---------------------------------------------------------------- car spaces
# On a DubinsSpace or ReedsSheppSpace (`ncrrt.car`) an edge is the car's cheapest curve
# between its two configurations (`ncrrt._kernels.car.car_path`), so the three moves work
# on curves: shortcut points are drawn by arc length along the curves, a shortcut or a
# skipped vertex is kept when its curves are free (the certified check along the curve,
# `car_motion_free`) and cost less than the curves they replace (the space's metric:
# forward length + reverse_cost x reverse length + cusp_penalty x cusps), and smoothing
# splits each curve at its middle and moves a vertex only when that lowers the cost.
# Both come from the car worlds' entry (its OP_CAR_COST and OP_MOTION), which the car's
# planners compile: the curve of a -> b into `blk` (float64[BLK]), its cost, length and
# segments at B_RES and B_W.., by `_curve`.


@njit(**JIT_INNER)
def _curve(ctx, blk, a, b):
    """The car's curve from pose a to pose b into `blk` (the entry's OP_CAR_COST)."""
    for k in range(3):
        blk[B_A + k] = a[k]
        blk[B_B + k] = b[k]
    blk[B_REV] = 0.0
    call_kind(ctx[X_KADDR], ctx.ctypes.data, OP_CAR_COST, blk.ctypes.data, 0)


@njit(**JIT_INNER)
def _car_cost(ctx, blk, a, b):
    """The cost of the car's curve from pose a to pose b (the space's metric)."""
    _curve(ctx, blk, a, b)
    return blk[B_RES]


@njit(**JIT_INNER)
def _car_len(ctx, blk, a, b):
    """The arc length of the car's curve from pose a to pose b."""
    _curve(ctx, blk, a, b)
    return blk[B_W + 6]


@njit(**JIT_INNER)
def _car_free(ctx, a, b):
    """The certified check of the car's curve from pose a to pose b (the entry's
    OP_MOTION; not counted as a motion check, as the planners' car moves count)."""
    return call_kind(ctx[X_KADDR], ctx.ctypes.data, OP_MOTION, a.ctypes.data, b.ctypes.data) != 0


@njit(**JIT_INNER)
def _car_at(ctx, blk, radius, th_lo, a, b, s, out):
    """The pose at arc length `s` along the curve a -> b into `out` (heading in range
    from `th_lo`; `radius` the turning radius)."""
    _curve(ctx, blk, a, b)
    length = blk[B_W + 6]
    w = np.int64(blk[B_W])
    l0, l1, l2, l3, l4 = blk[B_W + 1], blk[B_W + 2], blk[B_W + 3], blk[B_W + 4], blk[B_W + 5]
    x, y, th, _ = path_point(a[0], a[1], a[2], radius, w, l0, l1, l2, l3, l4, min(s, length))
    out[0] = x
    out[1] = y
    out[2] = car_canon(th, th_lo)


@njit(**JIT_RECORD_NRT)
def _car_reduce(ctx, blk, p):
    """Vertex reduction along curves: from each kept vertex, the farthest later vertex
    whose curve from it is free and costs no more than the curves it replaces."""
    m = p.shape[0]
    cum = np.zeros(m)  # the path's cost up to each vertex
    for t in range(1, m):
        cum[t] = cum[t - 1] + _car_cost(ctx, blk, p[t - 1], p[t])
    keep = np.zeros(m, dtype=np.bool_)
    keep[0] = True
    i = 0
    while i < m - 1:
        j = m - 1
        while j > i + 1:
            cheaper = _car_cost(ctx, blk, p[i], p[j]) <= cum[j] - cum[i]
            if cheaper and _car_free(ctx, p[i], p[j]):
                break
            j -= 1
        keep[j] = True
        i = j
    return p[keep].copy()


@njit(**JIT_INNER)
def _car_total(ctx, blk, p):
    s = 0.0
    for i in range(1, p.shape[0]):
        s += _car_cost(ctx, blk, p[i - 1], p[i])
    return s


@njit(**JIT_RECORD_NRT)
def _car_shortcut(ctx, blk, radius, th_lo, p, rng, attempts):
    """`attempts` random shortcuts along the curves of `p`: two points drawn by arc
    length, the curve between them kept when it and the two curves joining it to the
    path are free and cost less than the part of the path they replace."""
    a = np.empty(3)
    b = np.empty(3)
    for _ in range(attempts):
        m = p.shape[0]
        if m < 3:
            break
        cum = np.zeros(m)
        for i in range(1, m):
            cum[i] = cum[i - 1] + _car_len(ctx, blk, p[i - 1], p[i])
        i, j, s1, s2 = _cuts(cum, rng)
        if i == j:
            continue
        skip_a = s1 - cum[i] <= 0.0
        skip_b = s2 >= cum[j + 1]
        _car_at(ctx, blk, radius, th_lo, p[i], p[i + 1], s1 - cum[i], a)
        _car_at(ctx, blk, radius, th_lo, p[j], p[j + 1], s2 - cum[j], b)
        for k in range(3):
            if skip_a:
                a[k] = p[i, k]
            if skip_b:
                b[k] = p[j + 1, k]
        old = 0.0
        for t in range(i, j + 1):
            old += _car_cost(ctx, blk, p[t], p[t + 1])
        new = _car_cost(ctx, blk, a, b)
        if not skip_a:
            new += _car_cost(ctx, blk, p[i], a)
        if not skip_b:
            new += _car_cost(ctx, blk, b, p[j + 1])
        if new >= old * (1.0 - 1e-12):
            continue
        if not skip_a and not _car_free(ctx, p[i], a):
            continue
        if not _car_free(ctx, a, b):
            continue
        if not skip_b and not _car_free(ctx, b, p[j + 1]):
            continue
        p = _spliced(p, i, a, skip_a, b, skip_b, j)
    return p


@njit(**JIT_RECORD_NRT)
def _car_smooth(ctx, blk, radius, th_lo, period, p, rounds):
    """`rounds` of: split each curve at its middle (the halves are the same curve), then
    move each interior vertex to (a + 2 b + c) / 4 of its neighbours (headings the
    shortest way round, `period` apart) when both new curves are free and cost less."""
    t = np.empty(3)
    for _ in range(rounds):
        m = p.shape[0]
        out = np.empty((2 * m - 1, 3))
        r = 0
        for i in range(m - 1):
            _set_row(out, r, p[i])
            r += 1
            _car_at(
                ctx, blk, radius, th_lo, p[i], p[i + 1], 0.5 * _car_len(ctx, blk, p[i], p[i + 1]), t
            )
            old = _car_cost(ctx, blk, p[i], p[i + 1])
            half = _car_cost(ctx, blk, p[i], t) + _car_cost(ctx, blk, t, p[i + 1])
            if half <= old * (1.0 + 1e-12):
                _set_row(out, r, t)
                r += 1
        _set_row(out, r, p[m - 1])
        r += 1
        p = out[:r].copy()
        for i in range(1, p.shape[0] - 1):
            for k in range(3):
                if k == 2:
                    u = wrap_delta(p[i - 1, k] - p[i, k], period) + wrap_delta(
                        p[i + 1, k] - p[i, k], period
                    )
                    t[k] = wrap_coord(p[i, k] + 0.25 * u, th_lo, period)
                else:
                    t[k] = 0.25 * (p[i - 1, k] + 2.0 * p[i, k] + p[i + 1, k])
            old = _car_cost(ctx, blk, p[i - 1], p[i]) + _car_cost(ctx, blk, p[i], p[i + 1])
            if _car_cost(ctx, blk, p[i - 1], t) + _car_cost(ctx, blk, t, p[i + 1]) >= old:
                continue
            if _car_free(ctx, p[i - 1], t) and _car_free(ctx, t, p[i + 1]):
                _set_row(p, i, t)
    return p


@njit(**JIT)
def car_simplify_kernel(ctx, data, lo, hi, path, rng, attempts, reduce, rounds):
    """`simplify_kernel` for a car space's path (m, 3), `data` the car world's data
    (`world_data`), `lo` and `hi` its bounds: the same three moves on curves (the
    comment above)."""
    blk = np.zeros(BLK)
    radius = data[car_off(data) + P_R]
    th_lo = lo[2]
    p = path.copy()
    if p.shape[0] < 3:
        return p
    if reduce:
        p = _car_reduce(ctx, blk, p)
    for _ in range(MAX_ROUNDS):
        before = _car_total(ctx, blk, p)
        p = _car_shortcut(ctx, blk, radius, th_lo, p, rng, attempts)
        if reduce:
            p = _car_reduce(ctx, blk, p)
        if not _car_total(ctx, blk, p) < before * (1.0 - 1e-9) or attempts == 0:
            break
    if rounds > 0:
        p = _car_smooth(ctx, blk, radius, th_lo, hi[2] - lo[2], p, rounds)
    return p


#: simplify's options, as ``plan(simplify={...})`` may give them.
OPTIONS = ("seed", "shortcuts", "vertex_reduction", "smooth", "smooth_rounds", "resolution")


def check_options(opts: Any) -> dict:
    """``plan(simplify=opts)``'s options, checked before the planning runs: True / False,
    or a dict of `simplify`'s keyword options (`OPTIONS`); an InputError names what is
    wrong. Returns the dict (empty for True)."""
    import difflib

    from .formats._files import brief

    if isinstance(opts, (bool, np.bool_)):
        return {}
    if not isinstance(opts, dict):
        raise InputError(
            f"simplify takes True, False or a dict of ncrrt.simplify's options "
            f"({', '.join(OPTIONS)}), got {brief(opts)}"
        )
    for k in opts:
        if k not in OPTIONS:
            near = difflib.get_close_matches(str(k), OPTIONS, n=1)
            hint = f" (did you mean {near[0]!r}?)" if near else ""
            raise InputError(
                f"simplify: unknown option {brief(k)}{hint}; the options are {', '.join(OPTIONS)}"
            )
    given = {
        "seed": 0,
        "shortcuts": 100,
        "vertex_reduction": True,
        "smooth": False,
        "smooth_rounds": 3,
        "resolution": None,
        **opts,
    }
    _check_values(*(given[k] for k in OPTIONS))
    return dict(opts)


def _check_values(seed, shortcuts, vertex_reduction, smooth, smooth_rounds, resolution) -> None:
    """simplify's options, each of its type, or an InputError naming it."""
    resolve_seed(seed)
    for name, v in (("shortcuts", shortcuts), ("smooth_rounds", smooth_rounds)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
            raise InputError(f"simplify: {name} must be a non-negative integer, got {v!r}")
    for name, v in (("vertex_reduction", vertex_reduction), ("smooth", smooth)):
        if not isinstance(v, (bool, np.bool_)):
            raise InputError(f"simplify: {name} must be True or False, got {v!r}")
    if resolution is not None:
        number = isinstance(resolution, (int, float, np.integer, np.floating))
        number = number and not isinstance(resolution, bool)
        if not (number and math.isfinite(resolution) and resolution > 0):
            raise InputError(
                f"simplify: resolution must be a positive number or None, got {resolution!r}"
            )


def simplify(
    result_or_path: Any,
    space: Any = None,
    *,
    seed: int = 0,
    shortcuts: int = 100,
    vertex_reduction: bool = True,
    smooth: bool = False,
    smooth_rounds: int = 3,
    resolution: float | None = None,
) -> np.ndarray:
    """A shorter path with the same ends, every new motion checked by the space's own
    motion check (module docs).

    result_or_path : a `PlanResult` (its path; its space unless `space` is given) or an
        (m, d) array of points.
    space : a `GridMap` or `BoxSpace` (needed with a bare path).
    seed : seeds the shortcut draws; the same seed gives the same path.
    shortcuts : random shortcut attempts (0: none).
    vertex_reduction : drop vertices that a straight free motion can skip.
    smooth : also smooth (subdivide, then average interior vertices), `smooth_rounds`
        times.
    resolution : motion-check spacing for a `BoxSpace` without a ``motion_free_fn``
        (default: the space's own).

    Every option is checked first (`check_options`, which ``plan(simplify={...})`` also
    calls before it plans); a wrong one is an InputError naming it.
    """
    from .result import PlanResult

    if isinstance(result_or_path, PlanResult):
        path = result_or_path.path
        space = result_or_path.space if space is None else space
    else:
        path = result_or_path
    if space is None:
        raise InputError("simplify needs the space the path lives in")
    sp = as_space(space)
    try:
        p = np.ascontiguousarray(path, dtype=float)
    except (TypeError, ValueError):
        raise InputError("simplify takes a PlanResult or an (m, d) array of points") from None
    if p.ndim != 2 or (len(p) and p.shape[1] != sp.dim):
        raise InputError(f"the path must be an (m, {sp.dim}) array, got shape {p.shape}")
    _check_values(seed, shortcuts, vertex_reduction, smooth, smooth_rounds, resolution)
    if len(p) < 3:
        return p.copy()
    opts = (int(shortcuts), bool(vertex_reduction), int(smooth_rounds) if smooth else 0)
    state = rng_state(resolve_seed(seed))
    car = getattr(sp, "kind", None) in codes.CAR_KINDS  # shortcuts along curves, by cost
    if car:
        p = np.ascontiguousarray(sp.canonical(p), dtype=float)
    counts = np.zeros(codes.N_COUNTS, dtype=np.int64)
    flags = np.zeros(N_FLAGS, dtype=np.int64)
    errors: list[BaseException] = []
    total = float(np.sqrt((np.diff(p, axis=0) ** 2).sum(axis=1)).sum())
    world = sp.pack_world(flags, errors, step=0.0, span=total, resolution=resolution)
    ctx, keep = _context(world, _entry_address(world.kind), counts, flags)
    from .run_inputs import RAISED

    RAISED.run = (flags, errors)  # an exception of a compiled callee: kept, then raised
    try:
        if car:
            data = world.data[W_PERIOD + int(world.data[W_NPER]) :]  # `world_data`
            out = car_simplify_kernel(ctx, data, world.lo, world.hi, p, state, *opts)
        else:
            per = world.data[W_PERIOD : W_PERIOD + int(world.data[W_NPER])]
            out = simplify_kernel(ctx, counts, per, world.lo, p, state, *opts)
    finally:
        RAISED.run = None
    del world, keep  # its callbacks and arrays live exactly as long as the compiled call
    if errors:
        raise errors[0]
    return out
