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
from numba import carray, cfunc, njit

from .._config import CFUNC, JIT_NORC
from ..codes import (
    C_POINT_CHECKS,
    C_SAMPLES_DRAWN,
    C_SAMPLES_REJECTED,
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
    dist2,
    lerp,
    uniform_in_bounds,
    world_data,
    world_from_ctx,
)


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
def fn_motion_free(world, a, b):
    """The motion a-b in a function world: the user's own ``motion_free(a, b)`` when the
    world data holds its address, else points at spacing <= world.res, every point
    a + (b - a) i / n, i = 0..n, n = ceil(|b - a| / res), both ends included (b - a the
    shortest way round on wrapped axes). Batch worlds send all n + 1 points in one
    call."""
    counts = world.counts
    d = a.shape[0]
    data = world_data(world)
    if data.shape[0] != 0 and data[0] != 0.0:  # the user's own motion validator
        return call_motion(np.int64(data[0]), a.ctypes.data, b.ctypes.data, d) != 0
    buf = world.buf
    okbuf = world.okbuf
    length = math.sqrt(dist2(world, a, b))
    nseg = int(math.ceil(length / world.res))
    if nseg < 1:
        nseg = 1
    m = nseg + 1
    for i in range(m):
        lerp(world, a, b, i / nseg, buf[i])
        if i == nseg:
            for j in range(d):
                buf[i, j] = b[j]
    if world.kind == WORLD_FN_BATCH:
        counts[C_POINT_CHECKS] += m
        call_check(world.check, buf.ctypes.data, m, d, okbuf.ctypes.data)
        for i in range(m):
            if okbuf[i] == 0:
                return False
        return True
    for i in range(m):
        counts[C_POINT_CHECKS] += 1
        call_check(world.check, buf[i].ctypes.data, 1, d, okbuf.ctypes.data)
        if okbuf[0] == 0:
            return False
    return True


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
    key = "fn" if kind in (WORLD_FN, WORLD_FN_BATCH) else "cspace"
    got = _ENTRIES.get(key)
    if got is None:
        got = cfunc(KIND_SIG, **CFUNC)(_fn_entry if key == "fn" else _cspace_entry)
        _ENTRIES[key] = got
    return int(got.address)
