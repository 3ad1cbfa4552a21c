"""Compiled kernels: random numbers, nearest neighbour, collision checks, the RRT loop.

Everything here is private. Kernels take arrays and fill preallocated outputs; the
public modules validate input, allocate, and turn the outputs into a `PlanResult`.
Every kernel is compiled with the options in `_config` (cached to disk): the two that
allocate (`nn_alloc`, `grow`) with numba's reference counting, all others without it
(`JIT_NORC`, or inlined with `JIT_INLINE`). The tests compare each kernel, and the whole
loop, with a plain Python reference (tests/reference.py).

Random numbers come from an explicit xoshiro256++ state (four uint64 words) owned by
the run, never from a global generator. The cluster points of each narrow candidate
come from a SplitMix64 sub-stream seeded by one draw of the main stream, so how many
cluster points are probed never shifts the main stream.
"""

from __future__ import annotations

import ctypes
import math

import numpy as np
from llvmlite import ir
from numba import cfunc, njit, types
from numba.extending import intrinsic

from ._config import JIT, JIT_INLINE, JIT_NORC

# ---------------------------------------------------------------- codes shared with Python
# world kinds
WORLD_GRID = 0  # occupancy grid, checked inline
WORLD_FN = 1  # user function, called one point at a time (compiled callee)
WORLD_FN_BATCH = 2  # user function, called with every point of a motion or cluster at once

# special-iteration samplers (iterations with k % alpha == 0)
SPECIAL_NONE = 0
SPECIAL_NARROW_CLUSTER = 1  # the paper's NARROW_STATE
SPECIAL_NARROW_MAP = 2  # draw from the precomputed narrowness map
SPECIAL_CUSTOM = 3  # a user's compiled sampler

# goal-biased draws
GOAL_POINT = 0  # x_goal itself (RRTGoalBias)
GOAL_ZOOM = 1  # uniform in the zoom box around x_goal (RRTGoalZoom)

# target kinds, as recorded in the trace
T_UNIFORM = 0
T_GOAL = 1
T_ZOOM = 2
T_NARROW = 3
T_NARROW_MISS = 4
T_CUSTOM = 5
T_ZOOM_FALLBACK = 6

# extend outcomes
TRAPPED = 0
ADVANCED = 1
REACHED = 2

# run status
STATUS_BUDGET = 0  # K iterations passed without reaching the goal
STATUS_SUCCESS = 1
STATUS_SAMPLER_EXHAUSTED = 2  # RANDOM_STATE found no free point within MAX_REJECTIONS
STATUS_ABORTED = 3  # a Python validity function raised

# counters
C_POINT_CHECKS = 0
C_MOTION_CHECKS = 1
C_CELLS_CHECKED = 2
C_SAMPLES_DRAWN = 3
C_SAMPLES_REJECTED = 4
C_NARROW_TRIED = 5
C_NARROW_ACCEPTED = 6
C_NARROW_MISSED = 7
C_CLUSTER_POINTS = 8
C_ZOOM_REDRAWS = 9
C_EXTEND_TRAPPED = 10
C_EXTEND_ADVANCED = 11
C_EXTEND_REACHED = 12
C_NN_QUERIES = 13
N_COUNTS = 14
COUNT_NAMES = (
    "point_checks",
    "motion_checks",
    "cells_checked",
    "samples_drawn",
    "samples_rejected",
    "narrow_tried",
    "narrow_accepted",
    "narrow_missed",
    "cluster_points",
    "zoom_redraws",
    "extend_trapped",
    "extend_advanced",
    "extend_reached",
    "nn_queries",
)

# float parameters
F_STEP = 0
F_GOAL_BIAS = 1
F_RADIUS = 2
F_SIGMA = 3
F_RESOLUTION = 4
F_ZOOM_GOAL_PROB = 5
N_FPARAMS = 6
# integer parameters
I_MAX_ITER = 0
I_ALPHA = 1
I_CLUSTER_SIZE = 2
I_NARROW_ATTEMPTS = 3
I_SPECIAL = 4
I_GOAL_KIND = 5
I_WORLD = 6
I_ZOOM_ATTEMPTS = 7
I_RECORD = 8
I_EARLY_STOP = 9
I_ABORT = 10  # set by a Python callee that raised; the loop stops at the next check
N_IPARAMS = 11

MAX_REJECTIONS = 10_000_000  # consecutive infeasible draws before RANDOM_STATE gives up
CORNER_EPS = 1e-9  # crossings this close in segment parameter count as a corner
NN_BUCKET = 16  # points per leaf of the nearest-neighbour k-d tree

# Signature of a user's point-validity function as the loop calls it:
#   check(points: float64*, m: int64, d: int64, free_out: uint8*) -> None
CHECK_SIG = types.void(
    types.CPointer(types.float64), types.int64, types.int64, types.CPointer(types.uint8)
)
# Signature of a user's target sampler:
#   sample(k, nodes*, n_nodes, d, goal*, nearest_goal*, rng_state*, out*) -> int64 (0 / 1)
SAMPLER_SIG = types.int64(
    types.int64,
    types.CPointer(types.float64),
    types.int64,
    types.int64,
    types.CPointer(types.float64),
    types.CPointer(types.float64),
    types.CPointer(types.uint64),
    types.CPointer(types.float64),
)

# The loop receives both callees as plain integer addresses and calls them through the
# two intrinsics below: an address costs the dispatcher nothing to type, the compiled
# loop stays cacheable (no address is baked in), and one compiled loop serves compiled
# and Python callees alike. Python callees are ctypes callbacks of these types.
CHECK_CTYPE = ctypes.CFUNCTYPE(
    None,
    ctypes.POINTER(ctypes.c_double),
    ctypes.c_int64,
    ctypes.c_int64,
    ctypes.POINTER(ctypes.c_uint8),
)


def address_of(fn) -> int:
    """The integer address of a cfunc or ctypes callback, for the loop."""
    if hasattr(fn, "address"):
        return int(fn.address)
    return int(ctypes.cast(fn, ctypes.c_void_p).value)


@intrinsic
def call_check(typingctx, addr, pts, m, d, out):
    """check(pts, m, d, out) through the function at integer address `addr`."""
    sig = types.void(types.int64, types.uintp, types.int64, types.int64, types.uintp)

    def codegen(context, builder, signature, args):
        f64p = ir.DoubleType().as_pointer()
        u8p = ir.IntType(8).as_pointer()
        i64 = ir.IntType(64)
        fnty = ir.FunctionType(ir.VoidType(), [f64p, i64, i64, u8p])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(
            fn,
            [builder.inttoptr(args[1], f64p), args[2], args[3], builder.inttoptr(args[4], u8p)],
        )
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def call_sampler(typingctx, addr, k, nodes, n, d, goal, near, rng, out):
    """sample(k, nodes, n, d, goal, near, rng, out) through the function at `addr`."""
    sig = types.int64(
        types.int64,
        types.int64,
        types.uintp,
        types.int64,
        types.int64,
        types.uintp,
        types.uintp,
        types.uintp,
        types.uintp,
    )

    def codegen(context, builder, signature, args):
        f64p = ir.DoubleType().as_pointer()
        u64p = ir.IntType(64).as_pointer()
        i64 = ir.IntType(64)
        fnty = ir.FunctionType(i64, [i64, f64p, i64, i64, f64p, f64p, u64p, f64p])
        fn = builder.inttoptr(args[0], fnty.as_pointer())
        return builder.call(
            fn,
            [
                args[1],
                builder.inttoptr(args[2], f64p),
                args[3],
                args[4],
                builder.inttoptr(args[5], f64p),
                builder.inttoptr(args[6], f64p),
                builder.inttoptr(args[7], u64p),
                builder.inttoptr(args[8], f64p),
            ],
        )

    return sig, codegen


@cfunc(CHECK_SIG, cache=True)
def _no_check(points, m, d, free_out):  # pragma: no cover - never called on grids
    for i in range(m):
        free_out[i] = 0


@cfunc(SAMPLER_SIG, cache=True)
def _no_sampler(k, nodes, n_nodes, d, goal, nearest, rng_state, out):  # pragma: no cover
    return 0


NO_CHECK = address_of(_no_check)
NO_SAMPLER = address_of(_no_sampler)


# ---------------------------------------------------------------- random numbers
_U11 = np.uint64(11)
_DOUBLE_UNIT = 1.0 / 9007199254740992.0  # 2**-53
_SM_GAMMA = np.uint64(0x9E3779B97F4A7C15)
_SM_M1 = np.uint64(0xBF58476D1CE4E5B9)
_SM_M2 = np.uint64(0x94D049BB133111EB)


@njit(**JIT_INLINE)
def _rotl(x, k):
    return (x << np.uint64(k)) | (x >> np.uint64(64 - k))


@njit(**JIT_INLINE)
def next_u64(s):
    """xoshiro256++: advance the four-word state `s` in place and return 64 bits."""
    s0 = s[0]
    s1 = s[1]
    s2 = s[2]
    s3 = s[3]
    result = _rotl(s0 + s3, 23) + s0
    t = s1 << np.uint64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = _rotl(s3, 45)
    s[0] = s0
    s[1] = s1
    s[2] = s2
    s[3] = s3
    return result


@njit(**JIT_INLINE)
def next_double(s):
    """Uniform double in [0, 1) from the main stream."""
    return (next_u64(s) >> _U11) * _DOUBLE_UNIT


@njit(**JIT_NORC)
def next_below(s, n):
    """Uniform integer in [0, n) (n >= 1), by Lemire-style rejection on 64 bits."""
    un = np.uint64(n)
    limit = np.uint64(0xFFFFFFFFFFFFFFFF) - (np.uint64(0xFFFFFFFFFFFFFFFF) % un)
    while True:
        x = next_u64(s)
        if x < limit:
            return np.int64(x % un)


@njit(**JIT_INLINE)
def splitmix_next(st):
    """SplitMix64 on a one-word state: the sub-stream for cluster points."""
    st[0] += _SM_GAMMA
    z = st[0]
    z = (z ^ (z >> np.uint64(30))) * _SM_M1
    z = (z ^ (z >> np.uint64(27))) * _SM_M2
    return z ^ (z >> np.uint64(31))


@njit(**JIT_INLINE)
def splitmix_double(st):
    return (splitmix_next(st) >> _U11) * _DOUBLE_UNIT


@njit(**JIT_INLINE)
def ball_point(st, center, radius, out):
    """A uniform point in the closed ball of `radius` around `center`, from sub-stream `st`.

    d <= 3: rejection from the enclosing cube (accepts 79% in 2-D, 52% in 3-D).
    d >= 4: Gaussian direction (Box-Muller) and radius r * u**(1/d).
    """
    d = center.shape[0]
    if d <= 3:
        while True:
            ss = 0.0
            for j in range(d):
                v = 2.0 * splitmix_double(st) - 1.0
                out[j] = v
                ss += v * v
            if ss <= 1.0:
                break
        for j in range(d):
            out[j] = center[j] + radius * out[j]
        return
    ss = 0.0
    j = 0
    while j < d:
        u1 = 1.0 - splitmix_double(st)  # (0, 1]
        u2 = splitmix_double(st)
        rr = math.sqrt(-2.0 * math.log(u1))
        out[j] = rr * math.cos(2.0 * math.pi * u2)
        if j + 1 < d:
            out[j + 1] = rr * math.sin(2.0 * math.pi * u2)
        j += 2
    for j in range(d):
        ss += out[j] * out[j]
    if ss == 0.0:
        for j in range(d):
            out[j] = center[j]
        return
    scale = radius * splitmix_double(st) ** (1.0 / d) / math.sqrt(ss)
    for j in range(d):
        out[j] = center[j] + scale * out[j]


# ---------------------------------------------------------------- nearest neighbour
@njit(**JIT_INLINE)
def sqdist(a, b):
    s = 0.0
    for j in range(a.shape[0]):
        t = a[j] - b[j]
        s += t * t
    return s


# The index is four arrays, so that a call passes few array structs:
#   nn_i[node] = (split axis or -1 for a leaf, left child, right child, bucket)
#   nn_f[node] = (split value, bounding box lo[0..d), bounding box hi[0..d))
#   leaf_i[bucket] = (count, point indices...)
#   leaf_p[bucket, t] = coordinates of the bucket's t-th point
#   meta = (nodes used, buckets used, fallback to linear scan, points held)
NN_AX = 0
NN_LEFT = 1
NN_RIGHT = 2
NN_LEAF = 3


@njit(**JIT)
def nn_alloc(cap, d):
    """An empty index for up to `cap` points: one leaf (node 0, bucket 0)."""
    n_leaves = cap // (NN_BUCKET // 4) + 2
    n_nn = 2 * n_leaves + 1
    nn_i = np.empty((n_nn, 4), dtype=np.int64)
    nn_f = np.empty((n_nn, 1 + 2 * d))
    leaf_i = np.empty((n_leaves, NN_BUCKET + 1), dtype=np.int64)
    leaf_p = np.empty((n_leaves, NN_BUCKET, d))
    meta = np.zeros(4, dtype=np.int64)
    nn_i[0, NN_AX] = -1
    nn_i[0, NN_LEAF] = 0
    leaf_i[0, 0] = 0
    meta[0] = 1
    meta[1] = 1
    return nn_i, nn_f, leaf_i, leaf_p, meta


@njit(**JIT_NORC)
def nn_insert(nn_i, nn_f, leaf_i, leaf_p, meta, i, p):
    """Add point `p` with index `i`.

    Every node keeps the bounding box of its points, so queries far from the tree prune
    whole subtrees. A full bucket splits at the mean of its axis of largest spread, in
    place (no allocation). A bucket of identical points cannot split; the index then
    falls back to linear scans (meta[2]).
    """
    if meta[2] != 0:
        return
    d = p.shape[0]
    B = leaf_p.shape[1]
    node = 0
    first = meta[3] == 0
    meta[3] += 1
    while nn_i[node, NN_AX] >= 0:
        for j in range(d):
            nn_f[node, 1 + j] = min(nn_f[node, 1 + j], p[j])
            nn_f[node, 1 + d + j] = max(nn_f[node, 1 + d + j], p[j])
        if p[nn_i[node, NN_AX]] < nn_f[node, 0]:
            node = nn_i[node, NN_LEFT]
        else:
            node = nn_i[node, NN_RIGHT]
    slot = nn_i[node, NN_LEAF]
    c = leaf_i[slot, 0]
    if c == 0 or first:
        for j in range(d):
            nn_f[node, 1 + j] = p[j]
            nn_f[node, 1 + d + j] = p[j]
    else:
        for j in range(d):
            nn_f[node, 1 + j] = min(nn_f[node, 1 + j], p[j])
            nn_f[node, 1 + d + j] = max(nn_f[node, 1 + d + j], p[j])
    if c < B:
        leaf_i[slot, 1 + c] = i
        for j in range(d):
            leaf_p[slot, c, j] = p[j]
        leaf_i[slot, 0] = c + 1
        return
    nl = meta[0]
    ns = meta[1]
    ax = 0
    spread = -1.0
    for j in range(d):
        w = nn_f[node, 1 + d + j] - nn_f[node, 1 + j]
        if w > spread:
            spread = w
            ax = j
    if not (spread > 0.0) or ns >= leaf_i.shape[0] or nl + 2 > nn_i.shape[0]:
        meta[2] = 1
        return
    split = p[ax]
    for t in range(c):
        split += leaf_p[slot, t, ax]
    split /= c + 1
    if not (split > nn_f[node, 1 + ax]):  # rounding: keep both sides non-empty
        split = nn_f[node, 1 + d + ax]
    ln = nl
    rn = nl + 1
    meta[0] = nl + 2
    meta[1] = ns + 1
    nn_i[node, NN_AX] = ax
    nn_f[node, 0] = split
    nn_i[node, NN_LEFT] = ln
    nn_i[node, NN_RIGHT] = rn
    nn_i[ln, NN_AX] = -1
    nn_i[ln, NN_LEAF] = slot
    nn_i[rn, NN_AX] = -1
    nn_i[rn, NN_LEAF] = ns
    cl = 0
    cr = 0
    for t in range(c + 1):  # in place: entry t is read before entry cl <= t is written
        if t < c:
            idx = leaf_i[slot, 1 + t]
            v = leaf_p[slot, t, ax]
        else:
            idx = i
            v = p[ax]
        if v < split:
            dst = slot
            k = cl
            cl += 1
            tgt = ln
        else:
            dst = ns
            k = cr
            cr += 1
            tgt = rn
        leaf_i[dst, 1 + k] = idx
        for j in range(d):
            x = leaf_p[slot, t, j] if t < c else p[j]
            leaf_p[dst, k, j] = x
            if k == 0:
                nn_f[tgt, 1 + j] = x
                nn_f[tgt, 1 + d + j] = x
            else:
                nn_f[tgt, 1 + j] = min(nn_f[tgt, 1 + j], x)
                nn_f[tgt, 1 + d + j] = max(nn_f[tgt, 1 + d + j], x)
    leaf_i[slot, 0] = cl
    leaf_i[ns, 0] = cr


@njit(**JIT_NORC)
def nn_query(nn_i, nn_f, leaf_i, leaf_p, meta, nodes, n_nodes, q, stack):
    """Index of the point nearest to `q`; ties go to the lowest index, as a linear scan.

    `stack` is scratch space: (capacity, 2) floats holding (node, lower bound).
    """
    d = q.shape[0]
    best = -1
    bestd = np.inf
    if meta[2] != 0:
        for i in range(n_nodes):
            dd = 0.0
            for j in range(d):
                u = nodes[i, j] - q[j]
                dd += u * u
            if dd < bestd:
                bestd = dd
                best = i
        return best
    stack[0, 0] = 0.0
    stack[0, 1] = 0.0
    top = 1
    while top > 0:
        top -= 1
        if stack[top, 1] > bestd:
            continue
        node = int(stack[top, 0])
        while nn_i[node, NN_AX] >= 0:
            a = nn_i[node, NN_LEFT]
            b = nn_i[node, NN_RIGHT]
            da = 0.0
            db = 0.0
            for j in range(d):
                qj = q[j]
                ta = max(nn_f[a, 1 + j] - qj, 0.0, qj - nn_f[a, 1 + d + j])
                tb = max(nn_f[b, 1 + j] - qj, 0.0, qj - nn_f[b, 1 + d + j])
                da += ta * ta
                db += tb * tb
            if db < da:
                a, b = b, a
                da, db = db, da
            if db <= bestd:
                stack[top, 0] = b
                stack[top, 1] = db
                top += 1
            if da > bestd:
                node = -1
                break
            node = a
        if node < 0:
            continue
        slot = nn_i[node, NN_LEAF]
        for t in range(leaf_i[slot, 0]):
            dd = 0.0
            for j in range(d):
                u = leaf_p[slot, t, j] - q[j]
                dd += u * u
            if dd <= bestd:
                idx = leaf_i[slot, 1 + t]
                if dd < bestd or idx < best:
                    bestd = dd
                    best = idx
    return best


# ---------------------------------------------------------------- grid collision
@njit(**JIT_INLINE)
def grid_point_free(blocked, org, inv, x, y):
    """True when (x, y) lies in a free cell; cell (c, r) covers [c, c+1) x [r, r+1)."""
    u = (x - org[0]) * inv
    v = (y - org[1]) * inv
    if not (u >= 0.0 and v >= 0.0):  # also rejects NaN
        return False
    c = int(math.floor(u))
    r = int(math.floor(v))
    if c >= blocked.shape[1] or r >= blocked.shape[0]:
        return False
    return blocked[r, c] == 0


@njit(**JIT_INLINE)
def _cell_free(blocked, c, r):
    if c < 0 or r < 0 or c >= blocked.shape[1] or r >= blocked.shape[0]:
        return False
    return blocked[r, c] == 0


@njit(**JIT_INLINE)
def _corner_free(blocked, c, r, counts):
    """The four cells touching corner (c, r) are free."""
    counts[C_CELLS_CHECKED] += 4
    return (
        _cell_free(blocked, c - 1, r - 1)
        and _cell_free(blocked, c, r - 1)
        and _cell_free(blocked, c - 1, r)
        and _cell_free(blocked, c, r)
    )


@njit(**JIT_NORC)
def grid_motion_free(blocked, org, inv, ax, ay, bx, by, counts):
    """Exact cell traversal: True when every cell the segment a-b passes through is free.

    Where the segment passes through a cell corner while moving along both axes (its
    ends included; inside it, crossings within CORNER_EPS in segment parameter count as
    a corner), every cell touching that corner counts as passed, so a path never slips
    diagonally between two obstacle cells (SPEC section 1).
    """
    x0 = (ax - org[0]) * inv
    y0 = (ay - org[1]) * inv
    x1 = (bx - org[0]) * inv
    y1 = (by - org[1]) * inv
    cx = int(math.floor(x0))
    cy = int(math.floor(y0))
    ex = int(math.floor(x1))
    ey = int(math.floor(y1))
    counts[C_CELLS_CHECKED] += 2
    # both end cells inside the grid (and free) keep every cell of the walk inside it
    if not _cell_free(blocked, cx, cy) or not _cell_free(blocked, ex, ey):
        return False
    dx = x1 - x0
    dy = y1 - y0
    if dx > 0.0:
        sx = 1
        tdx = 1.0 / dx
        tmx = (cx + 1.0 - x0) * tdx
    elif dx < 0.0:
        sx = -1
        tdx = -1.0 / dx
        tmx = (x0 - cx) * tdx
    else:
        sx = 0
        tdx = np.inf
        tmx = np.inf
    if dy > 0.0:
        sy = 1
        tdy = 1.0 / dy
        tmy = (cy + 1.0 - y0) * tdy
    elif dy < 0.0:
        sy = -1
        tdy = -1.0 / dy
        tmy = (y0 - cy) * tdy
    else:
        sy = 0
        tdy = np.inf
        tmy = np.inf
    if sx != 0 and sy != 0:  # an end exactly on a corner: all four cells touch it
        if x0 == cx and y0 == cy and not _corner_free(blocked, cx, cy, counts):
            return False
        if x1 == ex and y1 == ey and not _corner_free(blocked, ex, ey, counts):
            return False
    nx = abs(ex - cx)  # the walk ends in the end point's cell: these many steps per axis
    ny = abs(ey - cy)
    walked = 0
    while nx > 0 or ny > 0:
        if ny == 0 or (nx > 0 and tmx < tmy - CORNER_EPS):
            cx += sx
            tmx += tdx
            nx -= 1
        elif nx == 0 or tmy < tmx - CORNER_EPS:
            cy += sy
            tmy += tdy
            ny -= 1
        else:  # through a corner: both side cells touch it
            counts[C_CELLS_CHECKED] += 2
            if not _cell_free(blocked, cx + sx, cy) or not _cell_free(blocked, cx, cy + sy):
                return False
            cx += sx
            cy += sy
            tmx += tdx
            tmy += tdy
            nx -= 1
            ny -= 1
        walked += 1
        if blocked[cy, cx] != 0:  # inside the grid: between the two end cells
            counts[C_CELLS_CHECKED] += walked
            return False
    counts[C_CELLS_CHECKED] += walked
    return True


# ---------------------------------------------------------------- generic validity
@njit(**JIT_INLINE)
def point_free(world, blocked, org, inv, lo, hi, check, p, okbuf, counts):
    """Point validity for any world kind."""
    counts[C_POINT_CHECKS] += 1
    if world == WORLD_GRID:
        return grid_point_free(blocked, org, inv, p[0], p[1])
    for j in range(p.shape[0]):
        if not (p[j] >= lo[j] and p[j] <= hi[j]):
            return False
    call_check(check, p.ctypes.data, 1, p.shape[0], okbuf.ctypes.data)
    return okbuf[0] != 0


@njit(**JIT_NORC)
def motion_free(world, blocked, org, inv, lo, hi, check, res, a, b, buf, okbuf, counts):
    """Motion validity: exact traversal on grids, points at spacing <= res otherwise.

    For a function world every point a + (b - a) i / n, i = 0..n, n = ceil(|b - a| / res)
    is checked, both ends included. Batch worlds send all n + 1 points in one call.
    """
    counts[C_MOTION_CHECKS] += 1
    if world == WORLD_GRID:
        return grid_motion_free(blocked, org, inv, a[0], a[1], b[0], b[1], counts)
    d = a.shape[0]
    length = math.sqrt(sqdist(a, b))
    nseg = int(math.ceil(length / res))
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
    if world == WORLD_FN_BATCH:
        counts[C_POINT_CHECKS] += m
        call_check(check, buf.ctypes.data, m, d, okbuf.ctypes.data)
        for i in range(m):
            if okbuf[i] == 0:
                return False
        return True
    for i in range(m):
        counts[C_POINT_CHECKS] += 1
        call_check(check, buf[i].ctypes.data, 1, d, okbuf.ctypes.data)
        if okbuf[0] == 0:
            return False
    return True


# ---------------------------------------------------------------- target samplers
@njit(**JIT_INLINE)
def uniform_in_box(s, lo, hi, out):
    for j in range(lo.shape[0]):
        out[j] = lo[j] + (hi[j] - lo[j]) * next_double(s)


@njit(**JIT_INLINE)
def random_state(s, ip, world, blocked, org, inv, lo, hi, check, out, okbuf, counts):
    """RANDOM_STATE: uniform in the box, infeasible draws rejected. False if it gives up."""
    for _ in range(MAX_REJECTIONS):
        uniform_in_box(s, lo, hi, out)
        counts[C_SAMPLES_DRAWN] += 1
        if point_free(world, blocked, org, inv, lo, hi, check, out, okbuf, counts):
            return True
        counts[C_SAMPLES_REJECTED] += 1
        if ip[I_ABORT] != 0:
            return False
    return False


@njit(**JIT_INLINE)
def cluster_infeasible(
    sub,
    seed,
    x,
    radius,
    n,
    sigma,
    early,
    world,
    blocked,
    org,
    inv,
    lo,
    hi,
    check,
    cbuf,
    okbuf,
    counts,
):
    """The cluster test of Figure 5 around `x`.

    Draws `n` points uniformly in the radius ball around x (SplitMix64 sub-stream in
    `sub`, seeded by `seed`) and counts the infeasible ones (outside the space counts as
    infeasible). With `early`, probing stops as soon as the verdict `count > sigma * n`
    is certain. Returns (infeasible count, points probed). The points drawn are the same
    whether or not probing stops early, so the verdict is too.
    """
    d = x.shape[0]
    sub[0] = seed
    bound = sigma * n
    if world == WORLD_FN_BATCH:
        for i in range(n):
            ball_point(sub, x, radius, cbuf[i])
        counts[C_POINT_CHECKS] += n
        call_check(check, cbuf.ctypes.data, n, d, okbuf.ctypes.data)
        bad = 0
        probed = 0
        for i in range(n):
            probed += 1
            ok = okbuf[i] != 0
            for j in range(d):
                if not (cbuf[i, j] >= lo[j] and cbuf[i, j] <= hi[j]):
                    ok = False
            if not ok:
                bad += 1
            if early and (bad > bound or bad + (n - probed) <= bound):
                break
        counts[C_CLUSTER_POINTS] += probed
        return bad, probed
    bad = 0
    probed = 0
    p = cbuf[0]
    for i in range(n):
        ball_point(sub, x, radius, p)
        probed += 1
        if not point_free(world, blocked, org, inv, lo, hi, check, p, okbuf, counts):
            bad += 1
        if early and (bad > bound or bad + (n - probed) <= bound):
            break
    counts[C_CLUSTER_POINTS] += probed
    return bad, probed


@njit(**JIT_NORC)
def narrow_state(
    s, sub, fp, ip, world, blocked, org, inv, lo, hi, check, out, cbuf, okbuf, counts, trace_bad
):
    """NARROW_STATE: the first of up to `narrow_attempts` free candidates that is narrow.

    Returns 1 when a narrow candidate was found (it is in `out`); 0 when the attempts
    ran out (the last candidate is in `out`, to be used as a uniform target); -1 when
    RANDOM_STATE gave up. `trace_bad` receives (infeasible count, points probed) of
    the candidate left in `out`.
    """
    n = ip[I_CLUSTER_SIZE]
    sigma = fp[F_SIGMA]
    radius = fp[F_RADIUS]
    early = ip[I_EARLY_STOP] != 0
    for _ in range(ip[I_NARROW_ATTEMPTS]):
        if not random_state(s, ip, world, blocked, org, inv, lo, hi, check, out, okbuf, counts):
            return -1
        seed = next_u64(s)
        counts[C_NARROW_TRIED] += 1
        bad, probed = cluster_infeasible(
            sub,
            seed,
            out,
            radius,
            n,
            sigma,
            early,
            world,
            blocked,
            org,
            inv,
            lo,
            hi,
            check,
            cbuf,
            okbuf,
            counts,
        )
        trace_bad[0] = bad
        trace_bad[1] = probed
        if bad > sigma * n:
            counts[C_NARROW_ACCEPTED] += 1
            return 1
    counts[C_NARROW_MISSED] += 1
    return 0


@njit(**JIT_NORC)
def narrow_from_map(s, narrow_cells, ncols, org, cell, out):
    """Uniform point in a uniformly drawn cell of the narrowness map's narrow set."""
    idx = narrow_cells[next_below(s, narrow_cells.shape[0])]
    r = idx // ncols
    c = idx - r * ncols
    out[0] = org[0] + (c + next_double(s)) * cell
    out[1] = org[1] + (r + next_double(s)) * cell


@njit(**JIT_NORC)
def zoom_state(
    s, fp, ip, goal, near_goal, world, blocked, org, inv, lo, hi, check, out, okbuf, counts
):
    """RRTGoalZoom's biased draw: uniform in the box centred at x_goal whose half-width is
    the largest per-axis distance from x_goal to its nearest tree node. Draws outside the
    space or infeasible are redrawn up to `zoom_attempts` times. Returns the target kind."""
    d = goal.shape[0]
    if fp[F_ZOOM_GOAL_PROB] > 0.0 and next_double(s) < fp[F_ZOOM_GOAL_PROB]:
        for j in range(d):
            out[j] = goal[j]
        return T_GOAL
    h = 0.0
    for j in range(d):
        t = abs(goal[j] - near_goal[j])
        if t > h:
            h = t
    for _ in range(ip[I_ZOOM_ATTEMPTS]):
        inside = True
        for j in range(d):
            out[j] = goal[j] - h + 2.0 * h * next_double(s)
            if not (out[j] >= lo[j] and out[j] <= hi[j]):
                inside = False
        counts[C_SAMPLES_DRAWN] += 1
        if inside and point_free(world, blocked, org, inv, lo, hi, check, out, okbuf, counts):
            return T_ZOOM
        counts[C_SAMPLES_REJECTED] += 1
        counts[C_ZOOM_REDRAWS] += 1
    return T_ZOOM_FALLBACK


# ---------------------------------------------------------------- the loop
@njit(**JIT)
def grow(
    world,
    blocked,
    org,
    inv,
    lo,
    hi,
    check,
    sampler,
    narrow_cells,
    start,
    goal,
    fp,
    ip,
    s,
    nodes,
    parents,
    counts,
    trace_t,
    trace_k,
    trace_c,
):
    """The RRT loop of Tables 1 and 4 with a pluggable target draw.

    Each iteration k = 1..K draws one target (special draw when alpha > 0 and
    k % alpha == 0; else the goal-biased draw with probability goal_bias; else
    RANDOM_STATE), EXTENDs toward it, then runs the goal step: when the tree node
    nearest to x_goal is within `step`, EXTEND toward x_goal; success on Reached.

    Fills `nodes`/`parents` (root 0 has parent -1) and `counts`; with I_RECORD set, the
    trace arrays get each iteration's target, its kind and its cluster counts.
    Returns (number of nodes, iterations run, status, index of the goal node or -1).

    This wrapper allocates the scratch space; the loop itself (`_grow_loop`) runs
    without reference counting.
    """
    d = start.shape[0]
    ncl = max(ip[I_CLUSTER_SIZE], 1)
    nbuf = 2
    if world != WORLD_GRID:
        nbuf = int(math.ceil(fp[F_STEP] / fp[F_RESOLUTION])) + 2
    mb = max(nbuf, ncl) + 1
    buf = np.empty((mb, d))
    okbuf = np.zeros(mb, dtype=np.uint8)
    vecs = np.empty((3, d))
    nn_i, nn_f, leaf_i, leaf_p, meta = nn_alloc(nodes.shape[0], d)
    stack = np.empty((nn_i.shape[0] + 1, 2))
    ibuf = np.zeros(2, dtype=np.int64)
    sub = np.zeros(1, dtype=np.uint64)
    return _grow_loop(
        world,
        blocked,
        org,
        inv,
        lo,
        hi,
        check,
        sampler,
        narrow_cells,
        start,
        goal,
        fp,
        ip,
        s,
        nodes,
        parents,
        counts,
        trace_t,
        trace_k,
        trace_c,
        buf,
        okbuf,
        vecs,
        nn_i,
        nn_f,
        leaf_i,
        leaf_p,
        meta,
        stack,
        ibuf,
        sub,
    )


@njit(**JIT_NORC)
def _grow_loop(
    world,
    blocked,
    org,
    inv,
    lo,
    hi,
    check,
    sampler,
    narrow_cells,
    start,
    goal,
    fp,
    ip,
    s,
    nodes,
    parents,
    counts,
    trace_t,
    trace_k,
    trace_c,
    buf,
    okbuf,
    vecs,
    nn_i,
    nn_f,
    leaf_i,
    leaf_p,
    meta,
    stack,
    tb,
    sub,
):
    d = start.shape[0]
    step = fp[F_STEP]
    goal_bias = fp[F_GOAL_BIAS]
    res = fp[F_RESOLUTION]
    K = ip[I_MAX_ITER]
    alpha = ip[I_ALPHA]
    special = ip[I_SPECIAL]
    goal_kind = ip[I_GOAL_KIND]
    record = ip[I_RECORD] != 0
    cell = 1.0 / inv
    cap = nodes.shape[0]
    cbuf = buf  # cluster points and motion points never need the buffer at once
    target = vecs[0]
    new = vecs[1]
    src = vecs[2]

    for j in range(d):
        nodes[0, j] = start[j]
    parents[0] = -1
    nn_insert(nn_i, nn_f, leaf_i, leaf_p, meta, 0, start)
    n_nodes = 1
    best_goal = 0
    best_goal_d = sqdist(start, goal)
    step2 = step * step

    k = 0
    status = STATUS_BUDGET
    goal_node = -1
    while k < K:
        if ip[I_ABORT] != 0:
            break
        k += 1
        # ---- draw the target
        kind = T_UNIFORM
        need_uniform = True
        tb[0] = -1
        tb[1] = -1
        if special != SPECIAL_NONE and alpha > 0 and k % alpha == 0:
            if special == SPECIAL_NARROW_CLUSTER:
                got = narrow_state(
                    s,
                    sub,
                    fp,
                    ip,
                    world,
                    blocked,
                    org,
                    inv,
                    lo,
                    hi,
                    check,
                    target,
                    cbuf,
                    okbuf,
                    counts,
                    tb,
                )
                if got < 0:
                    status = STATUS_SAMPLER_EXHAUSTED
                    break
                kind = T_NARROW if got == 1 else T_NARROW_MISS
                need_uniform = False  # a miss uses the last (free) candidate
            elif special == SPECIAL_NARROW_MAP:
                if narrow_cells.shape[0] > 0:
                    narrow_from_map(s, narrow_cells, blocked.shape[1], org, cell, target)
                    counts[C_NARROW_ACCEPTED] += 1
                    kind = T_NARROW
                    need_uniform = False
                else:
                    counts[C_NARROW_MISSED] += 1
                    kind = T_NARROW_MISS
            elif call_sampler(
                sampler,
                k,
                nodes.ctypes.data,
                n_nodes,
                d,
                goal.ctypes.data,
                nodes[best_goal].ctypes.data,
                s.ctypes.data,
                target.ctypes.data,
            ):
                kind = T_CUSTOM
                need_uniform = False
        elif goal_bias > 0.0 and next_double(s) < goal_bias:
            if goal_kind == GOAL_POINT:
                for j in range(d):
                    target[j] = goal[j]
                kind = T_GOAL
            else:
                kind = zoom_state(
                    s,
                    fp,
                    ip,
                    goal,
                    nodes[best_goal],
                    world,
                    blocked,
                    org,
                    inv,
                    lo,
                    hi,
                    check,
                    target,
                    okbuf,
                    counts,
                )
                tb[0] = best_goal  # the trace keeps which node set the zoom box
            need_uniform = kind == T_ZOOM_FALLBACK
        if need_uniform:
            if not random_state(
                s, ip, world, blocked, org, inv, lo, hi, check, target, okbuf, counts
            ):
                status = STATUS_SAMPLER_EXHAUSTED
                break
        if record:
            for j in range(d):
                trace_t[k - 1, j] = target[j]
            trace_k[k - 1] = kind
            trace_c[k - 1, 0] = tb[0]
            trace_c[k - 1, 1] = tb[1]

        # ---- EXTEND toward the target, then the goal step
        for phase in range(2):
            if phase == 1:
                if best_goal_d > step2:
                    break
                for j in range(d):
                    target[j] = goal[j]
            if phase == 0:
                counts[C_NN_QUERIES] += 1
                near = nn_query(nn_i, nn_f, leaf_i, leaf_p, meta, nodes, n_nodes, target, stack)
            else:
                near = best_goal  # kept up to date on every insertion
            dd = 0.0
            for j in range(d):  # no array views on the hot path: each costs a refcount
                src[j] = nodes[near, j]
                dd += (src[j] - target[j]) ** 2
            if dd == 0.0:
                counts[C_EXTEND_TRAPPED] += 1
                continue
            if dd <= step2:
                for j in range(d):
                    new[j] = target[j]
                rc = REACHED
            else:
                f = step / math.sqrt(dd)
                for j in range(d):
                    new[j] = src[j] + (target[j] - src[j]) * f
                rc = ADVANCED
            if not motion_free(
                world, blocked, org, inv, lo, hi, check, res, src, new, buf, okbuf, counts
            ):
                counts[C_EXTEND_TRAPPED] += 1
                continue
            if rc == REACHED:
                counts[C_EXTEND_REACHED] += 1
            else:
                counts[C_EXTEND_ADVANCED] += 1
            i = n_nodes
            for j in range(d):
                nodes[i, j] = new[j]
            parents[i] = near
            nn_insert(nn_i, nn_f, leaf_i, leaf_p, meta, i, new)
            n_nodes += 1
            gd = sqdist(new, goal)
            if gd < best_goal_d:
                best_goal_d = gd
                best_goal = i
            if phase == 1 and rc == REACHED:
                status = STATUS_SUCCESS
                goal_node = i
        if status == STATUS_SUCCESS:
            break
        if n_nodes + 2 > cap:  # cannot happen with cap = K + 2; guard anyway
            break
    if ip[I_ABORT] != 0:
        status = STATUS_ABORTED
        goal_node = -1
    return n_nodes, k, status, goal_node
