"""The world a loop or a sampler sees, and the kernels of the space.

`World` bundles what defines validity (a grid or a user's validity function, the
bounds), the run's counters and scratch space. Samplers and loops ask it questions only
through the kernels here: `point_free`, `motion_free`, `dist2`, `steer`,
`uniform_in_bounds`, `random_state`. A space with other axes (wrapping joints) changes
these kernels, not the loops or the samplers.

Axes with topology: ``world.period`` is empty for a flat space (every kernel then runs the
flat code, bit for bit as before) or holds one period per axis, 0 for a bounded real
axis and P > 0 for a circular one (SO(2): P = 2 pi), whose canonical range is
[lo, lo + P) with ``hi = lo + P``. Distances and steering take the shortest way round;
`wrap_point` brings any point back into the canonical range.

World data: ``world.wf`` is ``(org x, org y, inv, res, nper, period[nper], data...)``;
``world_data(world)`` is the tail a world kind reads its arrays from (arm links,
footprint polygon, obstacles: see `ncrrt._kernels.cspace`). ``world.blocked`` is the
occupancy grid (grids; arms and footprints on a grid map, stacked with their clearance
field).

A sampler entry point receives one int64 context array (`ctx`, layout `X_*` below) and
takes the run's world (a `link.Ref` to it) and its own arguments from it with
`sampler_args`; a world kind's entry rebuilds the world from the context
(`world_from_ctx`), as it also runs outside a run (simplify's motion checks).
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from .._config import JIT_INNER, JIT_IR_INLINE, JIT_PY, JIT_RECORD, JIT_RECORD_NRT
from .._jit import njit
from ..codes import (
    ADVANCED,
    C_MOTION_CHECKS,
    C_POINT_CHECKS,
    C_SAMPLES_DRAWN,
    C_SAMPLES_REJECTED,
    REACHED,
    WORLD_FN,
    WORLD_FN_BATCH,
    WORLD_GRID,
)
from . import alloc
from .callee import call_kind, f64_ptr, i64_ptr, u8_ptr, u64_ptr
from .collision import _grid_motion_field, _grid_point_free
from .link import deref, handle, readonly, ref_of, view
from .pick import IM1
from .rng import _next_double, next_below, next_normal

MAX_REJECTIONS = 10_000_000  # consecutive infeasible draws before RANDOM_STATE gives up

#: kind: WORLD_GRID / WORLD_FN / WORLD_FN_BATCH; blocked: uint8[rows, cols] (grids);
#: org: float64[2] grid origin; inv: 1 / cell size; lo, hi: float64[d] bounds;
#: check: address of the validity function (function worlds); res: motion-check spacing;
#: buf: float64[m, d] and okbuf: uint8[m], scratch for motion and cluster points;
#: counts: int64[N_COUNTS]; flags: int64[2] (flags[0] != 0: a Python callee failed, stop);
#: vecs: float64[4, d] scratch a sampler may use; sub: uint64[4] scratch random state.
#: wf: float64[5 + nper + ...] = (org x, org y, inv, res, nper, period, data), the array
#: org, inv, res and period come from; period: float64[nper], nper = 0 (flat) or d;
#: pool: float64[POOL, d] and poolok: uint8[POOL], the candidate block of RANDOM_STATE in
#: function worlds; pmeta: int64[2] = (next pool row, rows filled).
#: kaddr: address of the world kind's entry (`ncrrt._kernels.kinds`; 0 for grids, which
#: are checked inline); wctx: int64[X_LEN], the context the entry rebuilds this world from;
#: spec: float64[POOL, 2d] and specok: uint8[POOL], the motions checked ahead for the
#: candidate block (batch worlds, `kinds.fn_motion_free`): per row the motion's ends and
#: its verdict (2: none); ahead: int64[POOL, AHEAD_COLS], per row of the block: the
#: cluster test checked ahead (`samplers.narrow_cluster`: 1 if set, seed, bad, probed)
#: and the nearest-node scan of the motions checked ahead (`kinds`: nearest node, nodes
#: scanned, the tree's address); link: int64[N_LINK], the world's handle and the
#: addresses of the moves (`ncrrt._kernels.link`; LK_* below), set by the entry.
World = namedtuple(
    "World",
    "kind blocked org inv lo hi check res buf okbuf counts flags vecs sub wf period "
    "pool poolok pmeta kaddr wctx spec specok ahead link",
)


def _world_type():
    """The numba type of every `World` (`make_world` and `world_from_ctx` type ``blocked``
    read-only whatever the map's array is, as every space packs it), which a sampler's
    entry takes the run's world by (`sampler_args`)."""
    from numba import types as nt

    f8, i8, u1, u8 = nt.float64, nt.int64, nt.uint8, nt.uint64
    vec, mat = (lambda t: nt.Array(t, 1, "C")), (lambda t: nt.Array(t, 2, "C"))
    grid = nt.Array(u1, 2, "C", readonly=True)
    of = {
        "kind": i8, "blocked": grid, "org": vec(f8), "inv": f8, "lo": vec(f8),
        "hi": vec(f8), "check": i8, "res": f8, "buf": mat(f8), "okbuf": vec(u1),
        "counts": vec(i8), "flags": vec(i8), "vecs": mat(f8), "sub": vec(u8), "wf": vec(f8),
        "period": vec(f8), "pool": mat(f8), "poolok": vec(u1), "pmeta": vec(i8),
        "kaddr": i8, "wctx": vec(i8), "spec": mat(f8), "specok": vec(u1), "ahead": mat(i8),
        "link": vec(i8),
    }  # fmt: skip
    return nt.NamedTuple([of[f] for f in World._fields], World)


#: the numba type of a run's `World`
WORLD_T = _world_type()
# the link table: the world's and the run's handles, then one slot per move
# (`link.MOVES`), N_MOVES of them
LK_SELF = 0
LK_RUN = 1
LK_NEAREST = 2
LK_EXTEND = 3
LK_TREE_ADD = 4
LK_CONNECT = 5
LK_LOOP_BEGIN = 6
LK_TWO_BEGIN = 7
LK_NN_INSERT = 8
LK_NN_WRAPPED = 9  # filled only for a space with circular axes
LK_FRAME = 10  # the frame's per-iteration move, which every family gets (`FRAME_MOVES`)
LK_COLD = 11  # what few runs ask for (resume, the trace, goal regions): filled only for them
N_LINK = 12
N_MOVES = N_LINK - 2
FRAME_MOVES = (LK_FRAME,)
F_ABORT = 0
# a run's flags, int64[N_FLAGS]: F_ABORT here, F_STOP and F_PROGRESS (`run`), one spare
N_FLAGS = 4
W_NPER = 4  # wf[W_NPER]: number of periods (0 or d); wf[W_PERIOD:W_PERIOD + nper] them
W_PERIOD = 5
POOL = 128  # RANDOM_STATE candidates drawn and checked as one block in function worlds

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
X_NWF = 32  # length of wf
X_POOL = 33
X_POOLOK = 34
X_PMETA = 35
X_KADDR = 36  # address of the world kind's entry (0: a grid)
X_SPEC = 37
X_SPECOK = 38
X_AHEAD = 39
X_LINK = 40
X_BEST = 41  # address of a float64[2] an anytime family keeps up to date (`publish_best`), or 0
X_LEN = 42
AHEAD_COLS = 7


def world_scratch(d: int, buf_rows: int) -> list:
    """The scratch arrays a World owns (the field docs above), for Python that lays a
    World out (`records._owned`, a run's; `simplify._context`, outside a run): (field,
    dtype, shape, fill), fill a value for every element or None for none (uninitialised,
    as the kernels expect). ``wctx`` is not among them: its owner places it."""
    f8, i8, u8 = np.float64, np.int64, np.uint8
    return [
        ("buf", f8, (buf_rows, d), None),
        ("okbuf", u8, (buf_rows,), 0),
        ("vecs", f8, (4, d), None),
        ("sub", np.uint64, (4,), 0),
        ("pool", f8, (POOL, d), None),
        ("poolok", u8, (POOL,), 0),
        ("pmeta", i8, (2,), 0),
        ("spec", f8, (POOL, 2 * d), 0),
        ("specok", u8, (POOL,), 2),
        ("ahead", i8, (POOL, AHEAD_COLS), 0),
        ("link", i8, (N_LINK,), 0),
    ]


# what a world kind's entry is asked (`ncrrt._kernels.kinds`)
OP_POINT = 0  # point_free(a)
OP_MOTION = 1  # motion_free(a, b)
OP_RANDOM = 2  # random_state: a free point into a, from the random state at b


@njit(**JIT_RECORD)
def point_free(world, p):
    """True when point `p` is valid in `world` (one point check counted). On wrapped axes
    `p` is first brought into the canonical range, in place (`wrap_point`). Grids are
    checked inline; other kinds through their entry (`ncrrt._kernels.kinds`), compiled
    only when a run uses them."""
    world.counts[C_POINT_CHECKS] += 1
    if world.kind == WORLD_GRID:
        return _grid_point_free(world.blocked, world.org, world.inv, p[0], p[1])
    if world.period.shape[0] != 0:
        wrap_point(world, p)
    return call_kind(world.kaddr, world.wctx.ctypes.data, OP_POINT, p.ctypes.data, 0) != 0


@njit(**JIT_RECORD)
def motion_free(world, a, b):
    """True when the motion a-b is valid: exact traversal on grids (certified at once by
    the clearance field when short enough: `collision._grid_motion_field`); the certified
    clearance rule for arms and footprints (`ncrrt._kernels.cspace`); points at spacing
    <= world.res otherwise (`ncrrt._kernels.kinds.fn_motion_free`), or the user's own
    ``motion_free(a, b)``."""
    return motion_free_known(world, a, b, IM1, IM1)


@njit(**JIT_RECORD)
def motion_free_known(world, a, b, ka, kb):
    """`motion_free`, with the clearances of a's and b's cells on a grid when the caller
    knows them (`collision._cell_clearance` of the same points), else -1: the same answer
    and counts; a known one is not read from the field again."""
    counts = world.counts
    counts[C_MOTION_CHECKS] += 1
    if world.kind == WORLD_GRID:
        return _grid_motion_field(  # with the grid's clearance field, when wf holds one
            world.blocked, world.wf, world.org, world.inv, a[0], a[1], b[0], b[1], ka, kb, counts
        )
    return (
        call_kind(world.kaddr, world.wctx.ctypes.data, OP_MOTION, a.ctypes.data, b.ctypes.data) != 0
    )


# ---------------------------------------------------------------- the space's metric
@njit(**JIT_INNER)  # compiled code alone calls it: no Python wrapper
def wrap_delta(t, per):
    """The difference `t` on a circle of period `per` > 0, taken the shortest way round:
    in [-per / 2, per / 2]."""
    return t - per * math.floor(t / per + 0.5)


@njit(**JIT_INNER)  # compiled code alone calls it: no Python wrapper
def wrap_coord(x, lo, per):
    """Coordinate `x` of a circular axis of period `per` brought into [lo, lo + per]."""
    t = x - lo
    if t >= 0.0 and t < per:
        return x
    return lo + (t - per * math.floor(t / per))


@njit(**JIT_PY)
def arc_gap(x, lo, hi, per):
    """Distance from coordinate `x` of a circular axis of period `per` to the arc that
    runs from `lo` up to `hi` (lo <= hi; the whole circle when hi - lo >= per): 0 on it,
    else the shorter way to its nearer end."""
    w = hi - lo
    if w >= per:
        return 0.0
    u = x - lo
    u = u - per * math.floor(u / per)
    if u <= w:
        return 0.0
    return min(u - w, per - u)


@njit(**JIT_RECORD)
def wrap_point(world, p):
    """Bring `p` into the canonical range on every wrapped axis, in place."""
    per = world.period
    if per.shape[0] == 0:
        return
    for j in range(p.shape[0]):
        if per[j] > 0.0:
            p[j] = wrap_coord(p[j], world.lo[j], per[j])


@njit(**JIT_RECORD)
def pdist2(period, a, b):
    """Squared distance between `a` and `b` with the axis periods `period` (empty: flat,
    Euclidean; else per axis, 0 flat, P > 0 circular: the shortest way round)."""
    s = 0.0
    if period.shape[0] == 0:
        for j in range(a.shape[0]):
            t = a[j] - b[j]
            s += t * t
        return s
    for j in range(a.shape[0]):
        t = a[j] - b[j]
        if period[j] > 0.0:
            t = wrap_delta(t, period[j])
        s += t * t
    return s


@njit(**JIT_RECORD)
def dist2(world, a, b):
    """Squared distance between points `a` and `b` of `world`'s space (Euclidean on flat
    axes, the shortest way round on circular ones)."""
    return pdist2(world.period, a, b)


@njit(**JIT_RECORD)
def psteer(period, lo, src, target, dd, step, out):
    """`steer` with the axis periods `period` and lower bounds `lo` (see `pdist2`)."""
    d = src.shape[0]
    if dd <= step * step:
        for j in range(d):
            out[j] = target[j]
        return REACHED
    f = step / math.sqrt(dd)
    if period.shape[0] == 0:
        for j in range(d):
            out[j] = src[j] + (target[j] - src[j]) * f
        return ADVANCED
    for j in range(d):
        if period[j] > 0.0:
            t = wrap_delta(target[j] - src[j], period[j])
            out[j] = wrap_coord(src[j] + t * f, lo[j], period[j])
        else:
            out[j] = src[j] + (target[j] - src[j]) * f
    return ADVANCED


@njit(**JIT_RECORD)
def steer(world, src, target, dd, step, out):
    """EXTEND's new point: `target` when its squared distance `dd` from `src` is within
    `step`, else the point at distance `step` from `src` toward it (the shortest way round
    on circular axes, the result wrapped into range). Writes `out`; returns REACHED or
    ADVANCED."""
    return psteer(world.period, world.lo, src, target, dd, step, out)


@njit(**JIT_RECORD)
def lerp(world, a, b, t, out):
    """a + (b - a) t into `out`: the shortest way round, wrapped into range, on circular
    axes."""
    per = world.period
    for j in range(a.shape[0]):
        if per.shape[0] != 0 and per[j] > 0.0:
            out[j] = wrap_coord(a[j] + wrap_delta(b[j] - a[j], per[j]) * t, world.lo[j], per[j])
        else:
            out[j] = a[j] + (b[j] - a[j]) * t


@njit(**JIT_RECORD)
def gaussian_partner(world, s, q, sigma, out):
    """`q` plus an isotropic Gaussian offset of standard deviation `sigma` per axis, from
    random state `s`, into `out` (wrapped into range on circular axes): the second point
    of the bridge test and of Gaussian sampling."""
    for j in range(q.shape[0]):
        out[j] = q[j] + sigma * next_normal(s)
    wrap_point(world, out)


@njit(**JIT_RECORD)
def uniform_in_bounds(world, s, out):
    """A uniform point of the bounding box into `out`, from random state `s`."""
    lo = world.lo
    hi = world.hi
    for j in range(lo.shape[0]):
        out[j] = lo[j] + (hi[j] - lo[j]) * _next_double(s)


@njit(**JIT_RECORD)
def uniform_in_cells(world, cells, s, out):
    """A uniform point of one of the grid cells `cells` (flat indices, row-major; one
    drawn uniformly) into `out`, from random state `s`; returns the cell's index."""
    idx = cells[next_below(s, cells.shape[0])]
    ncols = world.blocked.shape[1]
    r = idx // ncols
    c = idx - r * ncols
    cell = 1.0 / world.inv
    out[0] = world.org[0] + (c + _next_double(s)) * cell
    out[1] = world.org[1] + (r + _next_double(s)) * cell
    return idx


@njit(**JIT_RECORD)
def random_state(world, s, out):
    """RANDOM_STATE: uniform in the box, infeasible draws rejected (counted). Writes a
    free point into `out` and returns True; False when MAX_REJECTIONS draws in a row
    were infeasible or a Python callee failed."""
    counts = world.counts
    if world.kind == WORLD_FN or world.kind == WORLD_FN_BATCH:
        return (
            call_kind(
                world.kaddr, world.wctx.ctypes.data, OP_RANDOM, out.ctypes.data, s.ctypes.data
            )
            != 0
        )
    for _ in range(MAX_REJECTIONS):
        uniform_in_bounds(world, s, out)
        counts[C_SAMPLES_DRAWN] += 1
        if point_free(world, out):
            return True
        counts[C_SAMPLES_REJECTED] += 1
        if world.flags[F_ABORT] != 0:
            return False
    return False


# ---------------------------------------------------------------- the run's best cost
# An anytime family (RRT*) publishes its best solution's cost, so a sampler can aim where
# a better path can still exist (`ncrrt.samplers.informed`): ``wctx[X_BEST]`` is the
# address of the family's float64[2] = (best cost so far, inf before the first solution;
# the goal slack: how far from the goal point a solution may end, 0 for the goal point,
# the tolerance for a ball, the farthest point of a box, inf for a predicate). 0 (every
# other family): none.
@njit(**JIT_RECORD)
def publish_best(world, best):
    """Let the samplers read `best` (float64[2], kept alive by the caller until
    `unpublish_best`) through `best_cost` and `goal_slack`."""
    world.wctx[X_BEST] = best.ctypes.data


@njit(**JIT_RECORD)
def unpublish_best(world):
    """Stop publishing a best cost (before the array `publish_best` was given is freed)."""
    world.wctx[X_BEST] = 0


@njit(**JIT_RECORD)
def best_cost(world):
    """The cost of the best solution the run has found so far (RRT*: the length of its best
    path), inf before the first one or when the family keeps none."""
    a = world.wctx[X_BEST]
    if a == 0:
        return np.inf
    return f64_ptr(a)[0]  # a pointer, not an array: callable without reference counting


@njit(**JIT_RECORD)
def goal_slack(world):
    """How far from the goal point a solution may end: 0 for the goal point, the
    tolerance for a ball goal, the farthest point of a box goal (plus the tolerance),
    inf for a predicate goal or without a best cost."""
    a = world.wctx[X_BEST]
    if a == 0:
        return np.inf
    return f64_ptr(a)[1]


# ---------------------------------------------------------------- sampler context
CTX_VALUE, CTX_DATA = -1, -2  # what a context slot holds of its field: the value, the address
#: The world's part of the sampler context: (slot, World field, what of it: the value,
#: the address of an array's data, or its shape along axis k >= 0): what every entry
#: that fills a context writes (the run's, `run.entry_kernel`; `make_world`'s), through
#: `context_table`'s word indices of a record's memory (`link.word_offsets`).
#: `world_from_ctx` reads the same slots back, written out by hand (a World is built
#: field by field in compiled code); tests/test_records.py checks that what it rebuilds
#: is the World, field by field.
CTX_WORLD = (
    (X_KIND, "kind", CTX_VALUE), (X_D, "lo", 0), (X_ROWS, "blocked", 0), (X_COLS, "blocked", 1),
    (X_BLOCKED, "blocked", CTX_DATA), (X_WF, "wf", CTX_DATA), (X_NWF, "wf", 0),
    (X_POOL, "pool", CTX_DATA), (X_POOLOK, "poolok", CTX_DATA), (X_PMETA, "pmeta", CTX_DATA),
    (X_LO, "lo", CTX_DATA), (X_HI, "hi", CTX_DATA), (X_CHECK, "check", CTX_VALUE),
    (X_BUF, "buf", CTX_DATA), (X_BUF_ROWS, "buf", 0), (X_OKBUF, "okbuf", CTX_DATA),
    (X_COUNTS, "counts", CTX_DATA), (X_NCOUNTS, "counts", 0), (X_FLAGS, "flags", CTX_DATA),
    (X_VECS, "vecs", CTX_DATA), (X_SUB, "sub", CTX_DATA), (X_KADDR, "kaddr", CTX_VALUE),
    (X_SPEC, "spec", CTX_DATA), (X_SPECOK, "specok", CTX_DATA), (X_AHEAD, "ahead", CTX_DATA),
    (X_LINK, "link", CTX_DATA),
)  # fmt: skip


def context_table(fields: dict, slots) -> np.ndarray:
    """int64[n, 2] rows (context slot, word): where each slot of `slots` ((slot, field
    path, what) as `CTX_WORLD`) finds its value in a record's memory laid out as
    `fields` (`link.word_offsets`)."""
    rows = []
    for slot, path, what in slots:
        o, _ = fields[path if isinstance(path, tuple) else (path,)]
        rows.append((slot, o + (0 if what == CTX_VALUE else 4 if what == CTX_DATA else 5 + what)))
    return np.array(rows, dtype=np.int64)


def _world_words():
    from .link import word_offsets

    return word_offsets(WORLD_T)


#: the context rows of a `World` (`make_world`), by word of the World's memory
_WORLD_FIELDS, WORLD_WORDS = _world_words()
_WORLD_CTX = context_table(_WORLD_FIELDS, CTX_WORLD)


@njit(**JIT_RECORD)
def fill_from(ctx, words, table):
    """``ctx[slot] = words[word]`` for each row of `table` (`context_table`)."""
    for k in range(table.shape[0]):
        ctx[table[k, 0]] = words[table[k, 1]]


@njit(**JIT_IR_INLINE)
def sampler_args(ctx_ptr):
    """(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info) from a context.

    `world` is a `link.Ref` to the run's World (a sampler runs only inside a run, whose
    `bind` put the world's handle in its link table); `nodes` holds the tree's nodes so
    far (n x d); `near_goal` is the index in `nodes`
    of the node nearest the goal; `fp` and `ip` are the sampler's float and integer
    parameters in the order it declares them; `data` is what its `prepare` computed
    (int64, maybe empty).
    """
    c = view(ctx_ptr, (X_LEN,))
    d = c[X_D]
    world = deref(view(i64_ptr(c[X_LINK]), (N_LINK,))[LK_SELF], WORLD_T)
    nodes = view(f64_ptr(c[X_NODES]), (c[X_N], d))
    near_goal = c[X_NEAR_GOAL]
    goal = view(f64_ptr(c[X_GOAL]), (d,))
    rng = view(u64_ptr(c[X_RNG]), (4,))
    fp = view(f64_ptr(c[X_FP]), (c[X_NFP],))
    ip = view(i64_ptr(c[X_IP]), (c[X_NIP],))
    data = view(i64_ptr(c[X_DATA]), (c[X_NDATA],))
    out = view(f64_ptr(c[X_OUT]), (d,))
    info = view(i64_ptr(c[X_INFO]), (2,))
    return c[X_K], world, nodes, goal, near_goal, rng, fp, ip, data, out, info


@njit(**JIT_IR_INLINE)
def world_from_ctx(c):
    """The `World` whose arrays context `c` (int64[X_LEN], `CTX_WORLD`) points at."""
    d = c[X_D]
    wf = view(f64_ptr(c[X_WF]), (c[X_NWF],))
    nper = int(wf[W_NPER])
    world = World(
        c[X_KIND],
        readonly(view(u8_ptr(c[X_BLOCKED]), (c[X_ROWS], c[X_COLS]))),
        wf[0:2],
        wf[2],
        view(f64_ptr(c[X_LO]), (d,)),
        view(f64_ptr(c[X_HI]), (d,)),
        c[X_CHECK],
        wf[3],
        view(f64_ptr(c[X_BUF]), (c[X_BUF_ROWS], d)),
        view(u8_ptr(c[X_OKBUF]), (c[X_BUF_ROWS],)),
        view(i64_ptr(c[X_COUNTS]), (c[X_NCOUNTS],)),
        view(i64_ptr(c[X_FLAGS]), (N_FLAGS,)),
        view(f64_ptr(c[X_VECS]), (4, d)),
        view(u64_ptr(c[X_SUB]), (4,)),
        wf,
        wf[W_PERIOD : W_PERIOD + nper],
        view(f64_ptr(c[X_POOL]), (POOL, d)),
        view(u8_ptr(c[X_POOLOK]), (POOL,)),
        view(i64_ptr(c[X_PMETA]), (2,)),
        c[X_KADDR],
        c,
        view(f64_ptr(c[X_SPEC]), (POOL, 2 * d)),
        view(u8_ptr(c[X_SPECOK]), (POOL,)),
        view(i64_ptr(c[X_AHEAD]), (POOL, AHEAD_COLS)),
        view(i64_ptr(c[X_LINK]), (N_LINK,)),
    )
    return world


@njit(**JIT_IR_INLINE)
def world_data(world):
    """The world kind's own data: the tail of ``world.wf`` after the periods."""
    return world.wf[W_PERIOD + int(world.wf[W_NPER]) :]


@njit(**JIT_RECORD_NRT)
def make_world(kind, blocked, wf, lo, hi, check, kaddr, counts, flags, buf_rows, d, moves=None):
    """The `World` of a run, its scratch space allocated: `kind`, `blocked`, `wf`, `lo`,
    `hi`, `check` as `plan` packs them, `kaddr` the kind's entry (`kinds.entry_address`),
    `counts` and `flags` the run's, `buf_rows` rows of motion and cluster scratch, `d` the
    dimension, `moves` the move addresses (N_MOVES of them, in LK_* order; None outside a run)."""
    link = alloc.i64(1, N_LINK, 0)[0]
    if moves is not None:  # none outside a run (simplify's motion checks)
        for j in range(N_MOVES):
            link[2 + j] = moves[j]
    nper = int(wf[W_NPER])
    world = World(
        kind,
        readonly(blocked),  # one World type, read-only or writeable map (kernels never write it)
        wf[0:2],
        wf[2],
        lo,
        hi,
        check,
        wf[3],
        alloc.f64(buf_rows, d, np.nan),
        alloc.u8(1, buf_rows, 0)[0],
        counts,
        flags,
        alloc.f64(4, d, np.nan),
        alloc.u64(1, 4, 0)[0],
        wf,
        wf[W_PERIOD : W_PERIOD + nper],
        alloc.f64(POOL, d, np.nan),
        alloc.u8(1, POOL, 0)[0],
        alloc.i64(1, 2, 0)[0],
        kaddr,
        alloc.i64(1, X_LEN, 0)[0],
        alloc.f64(POOL, 2 * d, 0.0),
        alloc.u8(1, POOL, 2)[0],
        alloc.i64(POOL, AHEAD_COLS, 0),
        link,
    )
    fill_from(world.wctx, view(i64_ptr(handle(ref_of(world))), (WORLD_WORDS,)), _WORLD_CTX)
    return world
