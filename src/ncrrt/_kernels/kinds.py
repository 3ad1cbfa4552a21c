"""The world kinds that are not grids, each behind one compiled entry.

A grid is checked inline in the loops (`ncrrt._kernels.world`). Every other kind (a
validity function, an arm, a footprint) is reached through its entry's address, kept in
``world.kaddr``: ``entry(wctx, op, a, b)`` rebuilds the world from its context ``wctx``
and answers OP_POINT (is point `a` free), OP_MOTION (is the motion a-b free) or
OP_RANDOM (a free uniform point into `a` from the random state at `b`). The entries are
numba cfuncs compiled (and cached on disk) the first time a run uses the kind, so a plan
on a grid compiles none of this code.
"""

from __future__ import annotations

import math

import numpy as np
from numba import carray

from .._config import CFUNC, JIT, JIT_NORC
from .._jit import cfunc, njit
from ..codes import (
    C_POINT_CHECKS,
    C_SAMPLES_DRAWN,
    C_SAMPLES_REJECTED,
    CAR_KINDS,
    WORLD_FN,
    WORLD_FN_BATCH,
    WORLD_GRID,
)
from .callee import KIND_SIG, call_check, call_motion, f64_ptr, u64_ptr
from .cspace import cspace_motion_free, cspace_point_free
from .world import (
    F_ABORT,
    MAX_REJECTIONS,
    OP_MOTION,
    OP_POINT,
    X_LEN,
    X_N,
    X_NODES,
    dist2,
    lerp,
    pdist2,
    psteer,
    uniform_in_bounds,
    world_data,
    world_from_ctx,
)

AHEAD = 32  # candidates whose motions a batch world checks ahead (batch_motion_free)


# ---------------------------------------------------------------- validity functions
@njit(**JIT_NORC)
def fn_point_free(world, p):
    """True when `p` is inside the bounds and the user's validity function accepts it
    (not counted: the caller counts)."""
    for j in range(p.shape[0]):
        if not (p[j] >= world.lo[j] and p[j] <= world.hi[j]):
            return False
    call_check(world.check, p.ctypes.data, 1, p.shape[0], world.okbuf.ctypes.data)
    return world.okbuf[0] != 0


@njit(**JIT_NORC)
def motion_points(world, a, b, buf, r0):
    """Write the check points of motion a-b into rows r0.. of `buf`: a + (b - a) i / n,
    i = 0..n, n = ceil(|b - a| / res) (at least 1), both ends included (b - a the
    shortest way round on wrapped axes, `b` itself last). Returns n + 1, or 0 when they
    do not fit."""
    n = motion_count(world, a, b) - 1
    if r0 + n + 1 > buf.shape[0]:
        return 0
    for i in range(n):
        lerp(world, a, b, i / n, buf[r0 + i])
    for j in range(a.shape[0]):
        buf[r0 + n, j] = b[j]
    return n + 1


@njit(**JIT)
def fn_motion_free(world, a, b):
    """The motion a-b in a function world: the user's own ``motion_free(a, b)`` when the
    world data holds its address, else the points of `motion_points`, every one of them
    free. A batch world checks them in one call (`batch_motion_free`)."""
    d = a.shape[0]
    data = world_data(world)
    if data.shape[0] != 0 and data[0] != 0.0:  # the user's own motion validator
        return call_motion(np.int64(data[0]), a.ctypes.data, b.ctypes.data, d) != 0
    if world.kind == WORLD_FN_BATCH:
        return batch_motion_free(world, a, b)
    return _motion_in_pieces(world, a, b)


@njit(**JIT_NORC)
def _motion_in_pieces(world, a, b):
    """The points of `motion_points` on a-b, checked as many at a time as ``world.buf``
    holds (one at a time for a per-point function): for any motion length."""
    counts = world.counts
    buf = world.buf
    okbuf = world.okbuf
    d = a.shape[0]
    n = motion_count(world, a, b) - 1
    per = buf.shape[0] if world.kind == WORLD_FN_BATCH else 1
    i0 = 0
    while i0 <= n:
        m = min(per, n + 1 - i0)
        for r in range(m):
            i = i0 + r
            if i == n:
                for j in range(d):
                    buf[r, j] = b[j]
            else:
                lerp(world, a, b, i / n, buf[r])
        counts[C_POINT_CHECKS] += m
        call_check(world.check, buf.ctypes.data, m, d, okbuf.ctypes.data)
        if not _all_free(okbuf, 0, m):
            return False
        i0 += m
    return True


@njit(**JIT_NORC)
def _same_motion(spec_row, a, b):
    d = a.shape[0]
    for j in range(d):
        if spec_row[j] != a[j] or spec_row[d + j] != b[j]:
            return False
    return True


@njit(**JIT_NORC)
def _all_free(okbuf, r0, m):
    for i in range(r0, r0 + m):
        if okbuf[i] == 0:
            return False
    return True


@njit(**JIT)
def batch_motion_free(world, a, b):
    """The motion a-b in a batch world, checked ahead.

    A Python function costs most per call, not per point, so each call also checks the
    motions the next iterations would make toward the next free candidates of the
    RANDOM_STATE block (up to AHEAD of them): from the tree node nearest each candidate
    now, steered by the run's step. When a later iteration's motion toward that
    candidate is exactly such a motion (its nearest node did not change), its verdict is
    taken from there. A verdict is a pure function of the motion's points, so the tree is
    the one a per-point function gives; the points counted (``point_checks``) are those
    of the motions the run asked, so budgets stop where they would. The function sees
    the motions checked ahead as extra points in the same call."""
    counts = world.counts
    spec = world.spec
    specok = world.specok
    pm = world.pmeta
    row = pm[0] - 1  # the candidate handed out last: this iteration's target, if any
    if row >= 0 and row < pm[1] and specok[row] != 2 and _same_motion(spec[row], a, b):
        counts[C_POINT_CHECKS] += motion_count(world, a, b)
        free = specok[row] == 1
        specok[row] = 2
        return free
    buf = world.buf
    okbuf = world.okbuf
    d = a.shape[0]
    m = motion_points(world, a, b, buf, 0)
    if m == 0:  # longer than the scratch rows (a rewiring motion, a shortcut)
        return _motion_in_pieces(world, a, b)
    rows = _check_ahead(world, m)
    counts[C_POINT_CHECKS] += m
    call_check(world.check, buf.ctypes.data, rows, d, okbuf.ctypes.data)
    r = m
    for j in range(pm[0], min(pm[0] + AHEAD, pm[1])):
        if specok[j] == 3:  # checked ahead in this call: its points follow in order
            mj = motion_count(world, spec[j, :d], spec[j, d:])
            specok[j] = 1 if _all_free(okbuf, r, mj) else 0
            r += mj
    return _all_free(okbuf, 0, m)


@njit(**JIT_NORC)
def motion_count(world, a, b):
    """How many points `motion_points` checks on a-b."""
    n = int(math.ceil(math.sqrt(dist2(world, a, b)) / world.res))
    return (n if n >= 1 else 1) + 1


@njit(**JIT)  # numba reference counting: it views the tree through carray
def _check_ahead(world, m):
    """Write the motions toward the next free candidates of the block (`batch_motion_free`)
    after row `m` of ``world.buf``, mark them (3: in this call) and return the rows used."""
    data = world_data(world)
    step = data[1] if data.shape[0] > 1 else 0.0
    c = world.wctx
    n = c[X_N]
    if step <= 0.0 or n <= 0 or c[X_NODES] == 0:
        return m
    d = world.lo.shape[0]
    nodes = carray(f64_ptr(c[X_NODES]), (n, d))
    pool = world.pool
    ok = world.poolok
    spec = world.spec
    specok = world.specok
    pm = world.pmeta
    rows = m
    for j in range(pm[0], min(pm[0] + AHEAD, pm[1])):
        if ok[j] == 0 or specok[j] != 2:  # a blocked candidate is never a target
            continue
        t = pool[j]
        # the nearest node, scanning only the nodes added since this row's last scan of
        # the same tree (nodes never move; ties keep the lowest index)
        near_memo = world.ahead[j]
        if near_memo[6] != c[X_NODES] or near_memo[5] > n:
            near_memo[4] = 0
            near_memo[5] = 1
            near_memo[6] = c[X_NODES]
        near = near_memo[4]
        best = pdist2(world.period, nodes[near], t)
        for i in range(near_memo[5], n):
            dd = pdist2(world.period, nodes[i], t)
            if dd < best:
                best = dd
                near = i
        near_memo[4] = near
        near_memo[5] = n
        if best == 0.0:
            continue
        for q in range(d):
            spec[j, q] = nodes[near, q]
        psteer(world.period, world.lo, spec[j, :d], t, best, step, spec[j, d:])
        mj = motion_points(world, spec[j, :d], spec[j, d:], world.buf, rows)
        if mj == 0:
            break
        specok[j] = 3
        rows += mj
    return rows


@njit(**JIT_NORC)
def pool_state(world, s, out):
    """RANDOM_STATE of function worlds: candidates are drawn from `s` POOL at a time (the
    block's points in order, axis by axis) and handed out in that order, so a batch
    validity function checks a whole block in one call and a per-point one (checked as
    each candidate is reached) sees exactly the same points: the same tree either way."""
    counts = world.counts
    pool = world.pool
    ok = world.poolok
    pm = world.pmeta
    d = out.shape[0]
    for _ in range(MAX_REJECTIONS):
        if pm[0] >= pm[1]:
            m = pool.shape[0]
            for i in range(m):
                uniform_in_bounds(world, s, pool[i])
            if world.kind == WORLD_FN_BATCH:
                counts[C_POINT_CHECKS] += m
                call_check(world.check, pool.ctypes.data, m, d, ok.ctypes.data)
            else:
                for i in range(m):
                    ok[i] = 2  # not checked yet
            pm[0] = 0
            pm[1] = m
            for i in range(m):
                world.specok[i] = 2  # a new block: nothing checked ahead
                world.ahead[i, 0] = 0
                world.ahead[i, 6] = 0  # and no nearest-node scan
        i = pm[0]
        pm[0] = i + 1
        for j in range(d):
            out[j] = pool[i, j]
        counts[C_SAMPLES_DRAWN] += 1
        if ok[i] == 2:
            counts[C_POINT_CHECKS] += 1
            free = fn_point_free(world, out)
        else:
            free = ok[i] != 0
        if free:
            return True
        counts[C_SAMPLES_REJECTED] += 1
        if world.flags[F_ABORT] != 0:
            return False
    return False


def _fn_entry(wctx, op, a, b):
    c = carray(wctx, (X_LEN,))
    world = world_from_ctx(c)
    d = world.lo.shape[0]
    pa = carray(f64_ptr(a), (d,))
    if op == OP_POINT:
        return 1 if fn_point_free(world, pa) else 0
    if op == OP_MOTION:
        return 1 if fn_motion_free(world, pa, carray(f64_ptr(b), (d,))) else 0
    return 1 if pool_state(world, carray(u64_ptr(b), (4,)), pa) else 0


# ---------------------------------------------------------------- arms and footprints
def _cspace_entry(wctx, op, a, b):
    c = carray(wctx, (X_LEN,))
    w = world_from_ctx(c)
    d = w.lo.shape[0]
    pa = carray(f64_ptr(a), (d,))
    data = world_data(w)
    if op == OP_POINT:
        free = cspace_point_free(
            w.kind, data, w.blocked, w.org, w.inv, w.lo, w.hi, w.period, pa, w.counts
        )
        return 1 if free else 0
    if op == OP_MOTION:
        pb = carray(f64_ptr(b), (d,))
        q = w.buf[w.buf.shape[0] - 1]
        free = cspace_motion_free(
            w.kind, data, w.blocked, w.org, w.inv, w.lo, w.hi, w.period, pa, pb, q, w.counts
        )
        return 1 if free else 0
    return 0  # OP_RANDOM: the loops' rejection sampling serves these kinds


_ENTRIES: dict[str, object] = {}


def entry_address(kind: int) -> int:
    """The address of world kind `kind`'s entry (0 for a grid), compiled on first use."""
    if kind == WORLD_GRID:
        return 0
    if kind in CAR_KINDS:  # Dubins and Reeds-Shepp cars: their own entry
        from .car import entry_address as car_entry

        return car_entry()
    key = "fn" if kind in (WORLD_FN, WORLD_FN_BATCH) else "cspace"
    got = _ENTRIES.get(key)
    if got is None:
        got = cfunc(KIND_SIG, **CFUNC)(_fn_entry if key == "fn" else _cspace_entry)
        _ENTRIES[key] = got
    return int(got.address)
