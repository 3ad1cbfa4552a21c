"""The world a loop or a sampler sees, and the kernels of the space.

`World` bundles what defines validity (a grid or a user's validity function, the
bounds), the run's counters and scratch space. Samplers and loops ask it questions only
through the kernels here: `point_free`, `motion_free`, `dist2`, `steer`,
`uniform_in_bounds`, `random_state`. A space with other axes (wrapping joints) changes
these kernels, not the loops or the samplers.

A sampler entry point receives one int64 context array (`ctx`, layout `X_*` below) and
rebuilds the world from it with `sampler_args`.
"""

from __future__ import annotations

import math
from collections import namedtuple

from numba import carray, njit

from .._config import JIT_INLINE
from ..codes import (
    ADVANCED,
    C_MOTION_CHECKS,
    C_POINT_CHECKS,
    C_SAMPLES_DRAWN,
    C_SAMPLES_REJECTED,
    REACHED,
    WORLD_FN_BATCH,
    WORLD_GRID,
)
from .callee import call_check, f64_ptr, i64_ptr, u8_ptr, u64_ptr
from .collision import grid_motion_free, grid_point_free
from .rng import next_double

MAX_REJECTIONS = 10_000_000  # consecutive infeasible draws before RANDOM_STATE gives up

#: kind: WORLD_GRID / WORLD_FN / WORLD_FN_BATCH; blocked: uint8[rows, cols] (grids);
#: org: float64[2] grid origin; inv: 1 / cell size; lo, hi: float64[d] bounds;
#: check: address of the validity function (function worlds); res: motion-check spacing;
#: buf: float64[m, d] and okbuf: uint8[m], scratch for motion and cluster points;
#: counts: int64[N_COUNTS]; flags: int64[2] (flags[0] != 0: a Python callee failed, stop);
#: vecs: float64[4, d] scratch a sampler may use; sub: uint64[4] scratch random state.
#: wf: float64[4] = (org x, org y, inv, res), the array org, inv and res come from.
World = namedtuple(
    "World",
    "kind blocked org inv lo hi check res buf okbuf counts flags vecs sub wf",
)
F_ABORT = 0

# ---------------------------------------------------------------- sampler context layout
X_K = 0  # iteration number
X_KIND = 1
X_D = 2
X_ROWS = 3
X_COLS = 4
X_BLOCKED = 5
X_WF = 6  # float64[4]: org x, org y, inv, res
X_LO = 7
X_HI = 8
X_CHECK = 9
X_BUF = 10
X_BUF_ROWS = 11
X_OKBUF = 12
X_COUNTS = 13
X_FLAGS = 14
X_VECS = 15
X_SUB = 16
X_NODES = 17
X_N = 18  # nodes in the tree
X_NEAR_GOAL = 19  # index of the tree node nearest the goal
X_GOAL = 20
X_RNG = 21
X_FP = 22
X_NFP = 23
X_IP = 24
X_NIP = 25
X_DATA = 26
X_NDATA = 27
X_OUT = 28
X_INFO = 29  # int64[2]: what the trace keeps of the draw
X_NCOUNTS = 30
X_CAP = 31  # rows of the nodes array
X_LEN = 32


@njit(**JIT_INLINE)
def point_free(world, p):
    """True when point `p` is valid in `world` (one point check counted)."""
    world.counts[C_POINT_CHECKS] += 1
    if world.kind == WORLD_GRID:
        return grid_point_free(world.blocked, world.org, world.inv, p[0], p[1])
    for j in range(p.shape[0]):
        if not (p[j] >= world.lo[j] and p[j] <= world.hi[j]):
            return False
    call_check(world.check, p.ctypes.data, 1, p.shape[0], world.okbuf.ctypes.data)
    return world.okbuf[0] != 0


@njit(**JIT_INLINE)
def motion_free(world, a, b):
    """True when the motion a-b is valid: exact traversal on grids; points at spacing
    <= world.res otherwise, every point a + (b - a) i / n, i = 0..n, n = ceil(|b - a| /
    res), both ends included. Batch worlds send all n + 1 points in one call."""
    counts = world.counts
    counts[C_MOTION_CHECKS] += 1
    if world.kind == WORLD_GRID:
        return grid_motion_free(world.blocked, world.org, world.inv, a[0], a[1], b[0], b[1], counts)
    buf = world.buf
    okbuf = world.okbuf
    d = a.shape[0]
    length = math.sqrt(dist2(a, b))
    nseg = int(math.ceil(length / world.res))
    if nseg < 1:
        nseg = 1
    m = nseg + 1
    for i in range(m):
        t = i / nseg
        for j in range(d):
            buf[i, j] = a[j] + (b[j] - a[j]) * t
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


# ---------------------------------------------------------------- the space's metric
@njit(**JIT_INLINE)
def dist2(a, b):
    """Squared distance between points `a` and `b` (Euclidean, flat axes)."""
    s = 0.0
    for j in range(a.shape[0]):
        t = a[j] - b[j]
        s += t * t
    return s


@njit(**JIT_INLINE)
def steer(src, target, dd, step, out):
    """EXTEND's new point: `target` when its squared distance `dd` from `src` is within
    `step`, else the point at distance `step` from `src` toward it. Writes `out`;
    returns REACHED or ADVANCED."""
    d = src.shape[0]
    if dd <= step * step:
        for j in range(d):
            out[j] = target[j]
        return REACHED
    f = step / math.sqrt(dd)
    for j in range(d):
        out[j] = src[j] + (target[j] - src[j]) * f
    return ADVANCED


@njit(**JIT_INLINE)
def uniform_in_bounds(world, s, out):
    """A uniform point of the bounding box into `out`, from random state `s`."""
    lo = world.lo
    hi = world.hi
    for j in range(lo.shape[0]):
        out[j] = lo[j] + (hi[j] - lo[j]) * next_double(s)


@njit(**JIT_INLINE)
def random_state(world, s, out):
    """RANDOM_STATE: uniform in the box, infeasible draws rejected (counted). Writes a
    free point into `out` and returns True; False when MAX_REJECTIONS draws in a row
    were infeasible or a Python callee failed."""
    counts = world.counts
    for _ in range(MAX_REJECTIONS):
        uniform_in_bounds(world, s, out)
        counts[C_SAMPLES_DRAWN] += 1
        if point_free(world, out):
            return True
        counts[C_SAMPLES_REJECTED] += 1
        if world.flags[F_ABORT] != 0:
            return False
    return False


# ---------------------------------------------------------------- sampler context
@njit(**JIT_INLINE)
def fill_context(ctx, world, nodes, goal, rng, out, info):
    """Write the addresses and sizes of the run's arrays into `ctx` (once per run)."""
    d = world.lo.shape[0]
    ctx[X_KIND] = world.kind
    ctx[X_D] = d
    ctx[X_ROWS] = world.blocked.shape[0]
    ctx[X_COLS] = world.blocked.shape[1]
    ctx[X_BLOCKED] = world.blocked.ctypes.data
    ctx[X_WF] = world.wf.ctypes.data
    ctx[X_LO] = world.lo.ctypes.data
    ctx[X_HI] = world.hi.ctypes.data
    ctx[X_CHECK] = world.check
    ctx[X_BUF] = world.buf.ctypes.data
    ctx[X_BUF_ROWS] = world.buf.shape[0]
    ctx[X_OKBUF] = world.okbuf.ctypes.data
    ctx[X_COUNTS] = world.counts.ctypes.data
    ctx[X_NCOUNTS] = world.counts.shape[0]
    ctx[X_FLAGS] = world.flags.ctypes.data
    ctx[X_VECS] = world.vecs.ctypes.data
    ctx[X_SUB] = world.sub.ctypes.data
    ctx[X_NODES] = nodes.ctypes.data
    ctx[X_CAP] = nodes.shape[0]
    ctx[X_GOAL] = goal.ctypes.data
    ctx[X_RNG] = rng.ctypes.data
    ctx[X_OUT] = out.ctypes.data
    ctx[X_INFO] = info.ctypes.data


@njit(**JIT_INLINE)
def sampler_args(ctx_ptr):
    """(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info) from a context.

    `nodes` holds the tree's nodes so far (n x d); `near_goal` is the index in `nodes`
    of the node nearest the goal; `fp` and `ip` are the sampler's float and integer
    parameters in the order it declares them; `data` is what its `prepare` computed
    (int64, maybe empty).
    """
    c = carray(ctx_ptr, (X_LEN,))
    d = c[X_D]
    wf = carray(f64_ptr(c[X_WF]), (4,))
    world = World(
        c[X_KIND],
        carray(u8_ptr(c[X_BLOCKED]), (c[X_ROWS], c[X_COLS])),
        wf[0:2],
        wf[2],
        carray(f64_ptr(c[X_LO]), (d,)),
        carray(f64_ptr(c[X_HI]), (d,)),
        c[X_CHECK],
        wf[3],
        carray(f64_ptr(c[X_BUF]), (c[X_BUF_ROWS], d)),
        carray(u8_ptr(c[X_OKBUF]), (c[X_BUF_ROWS],)),
        carray(i64_ptr(c[X_COUNTS]), (c[X_NCOUNTS],)),
        carray(i64_ptr(c[X_FLAGS]), (2,)),
        carray(f64_ptr(c[X_VECS]), (4, d)),
        carray(u64_ptr(c[X_SUB]), (4,)),
        wf,
    )
    nodes = carray(f64_ptr(c[X_NODES]), (c[X_N], d))
    near_goal = c[X_NEAR_GOAL]
    goal = carray(f64_ptr(c[X_GOAL]), (d,))
    rng = carray(u64_ptr(c[X_RNG]), (4,))
    fp = carray(f64_ptr(c[X_FP]), (c[X_NFP],))
    ip = carray(i64_ptr(c[X_IP]), (c[X_NIP],))
    data = carray(i64_ptr(c[X_DATA]), (c[X_NDATA],))
    out = carray(f64_ptr(c[X_OUT]), (d,))
    info = carray(i64_ptr(c[X_INFO]), (2,))
    return c[X_K], world, nodes, goal, near_goal, rng, fp, ip, data, out, info
