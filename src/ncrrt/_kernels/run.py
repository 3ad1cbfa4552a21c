"""A run: everything one planning call owns, and the entry every family shares.

A `Run` holds the `World`, one or two `Tree`s, the sampler context and the scratch
vectors; its memory is laid out by Python (`records.py`, by `RUN_FIELDS`) and completed
by `entry_kernel` with the arrays `plan()` passes in, so a family's loop only reads
fields of the `Run`. The output arrays (nodes, parents, counters, trace) belong to the
caller.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import types

from .._config import (
    CFUNC_MOVE,
    JIT_INNER,
    JIT_IR_INLINE,
    JIT_MOVE_WORK,
    JIT_PY,
    JIT_RECORD,
)
from .._jit import njit
from ..codes import (
    ABORT,
    C_MOTION_CHECKS,
    C_POINT_CHECKS,
    CRASH,
    EXACT_SOLUTION,
    EXHAUSTED,
    SAMPLER_EXHAUSTED,
    TIMEOUT,
)
from .callee import address_call, call_clock
from .link import MOVES, deref, handle, put_array, stable_cfunc, word_offsets
from .nn import _bits
from .pick import I0, pick
from .rng import _seed_state
from .schedule import schedule_draw
from .tree import (
    GOAL_BALL,
    GOAL_POINT,
    T_BEST,
    TREE_T,
    extend_to_goal,
    goal_region_check,
    goal_step_test,
    scan_goal,
    tree_resume,
    tree_root,
)
from .world import (
    CTX_DATA,
    CTX_WORLD,
    LK_COLD,
    LK_FRAME,
    LK_LOOP_BEGIN,
    LK_NN_INSERT,
    LK_RUN,
    LK_SELF,
    LK_TREE_ADD,
    LK_TWO_BEGIN,
    N_MOVES,
    W_NPER,
    W_PERIOD,
    WORLD_T,
    X_CAP,
    X_GOAL,
    X_INFO,
    X_NODES,
    X_OUT,
    X_RNG,
    context_table,
    fill_from,
    pdist2,
)

#: world: the World; tree, tree2: the trees (tree2 is a one-node stub for one-tree
#: families); start, goal: float64[d]; rng: uint64[4]; ctx: the sampler context;
#: sched_i, sched_f, sfp, sip, sdata: the schedule (see schedule.py); fp, ip: the loop's
#: parameters (L_* below); trace_t, trace_k, trace_c: per-iteration target, (slot,
#: outcome) and sampler info (only with ip[L_RECORD]); target, new, src: d-vector
#: scratch; info: int64[2] what the last sampler kept; out: int64[4] what the loop
#: reports (O_* below); ts: clock scratch; region: float64[1 + 2d], the goal region
#: (squared tolerance, box lo, box hi; see `tree.in_goal`).
Run = namedtuple(
    "Run",
    "world tree tree2 start goal rng ctx sched_i sched_f sfp sip sdata fp ip "
    "trace_t trace_k trace_c target new src info out ts region",
)
# loop parameters
L_STEP = 0  # fp: EXTEND's step
L_MAX_TIME = 1  # fp: seconds of planning, 0 for no limit
L_MAX_ITER = 0  # ip: iteration budget K
L_RECORD = 1  # ip: keep the trace
L_MAX_CHECKS = 2  # ip: collision-check budget (point + motion checks), 0 for no limit
L_CLOCK = 3  # ip: address of clock_gettime (0: none)
L_CLOCK_ID = 4  # ip: its CLOCK_MONOTONIC
L_GOAL_KIND = 5  # ip: GOAL_* of tree.py (0: the exact goal point)
L_GOAL_FN = 6  # ip: address of a goal predicate (GOAL_FN)
L_RESUME = 7  # ip: nodes of a previous run's tree already in nodes/parents (0: none)
L_GOAL_SCAN = 8  # ip: address of the goal scan (GOAL_BOX, GOAL_FN; `goal_scan.py`)
L_SEED = 9  # ip: 1: rng holds the seed in rng[0], the entry makes the state (`seed_words`)
L_LOOP = 10  # ip: address of the family's loop (`families.base.Family.loop_address`)
L_MOVES = 11  # ip: the N_MOVES move addresses (`link.MOVES`), in the world's LK_* order
# ip: the clock (CLOCK_MONOTONIC, ns) when plan() began packing the run: the time budget
# counts from there (0: from `budget_start`, as for a run whose loop was compiled in the call)
L_T0 = L_MOVES + N_MOVES
N_LOOP_F = 2
N_LOOP_I = L_T0 + 1
# a family's own parameters follow the loop's, in the order the family declares them
# (`Family.pack`): its float ones at fp[N_LOOP_F + i], its int and bool ones at
# ip[N_LOOP_I + i]
# flags shared with the caller (int64[4]); the loop reads and writes them while it runs
F_STOP = 1  # set by the caller (Ctrl-C): stop at the next check
F_PROGRESS = 2  # the loop writes the iteration it is at, every CHECK_EVERY iterations
CHECK_EVERY = 64  # iterations between looks at the clock and the stop flag
# why a loop stopped (budget_stop), kept in out[O_STOP]
STOP_NONE = 0
STOP_ITERATIONS = 1
STOP_CHECKS = 2
STOP_TIME = 3
STOP_INTERRUPTED = 4
STOP_CRASH = 5
# what the loop reports in run.out
O_STATUS = 0
O_ITERATIONS = 1
O_GOAL_NODE = 2  # index of the node on the goal in tree, or -1
O_JOIN = 3  # two-tree families: index in tree2 of the node joined to O_GOAL_NODE
O_STOP = 4  # STOP_*: which budget ended the run
O_PATH = 5  # rows of the path the entry wrote (`path_into`)
N_OUT = 6


def _run_type():
    """The numba type of every `Run`: what the moves and loops are compiled for, and what
    the Python packer lays out in memory (`records.py`)."""
    from numba import types as nt

    f8, i8, u8 = nt.float64, nt.int64, nt.uint64
    vec, mat = (lambda t: nt.Array(t, 1, "C")), (lambda t: nt.Array(t, 2, "C"))
    of = {
        "world": WORLD_T, "tree": TREE_T, "tree2": TREE_T, "start": vec(f8),
        "goal": vec(f8), "rng": vec(u8), "ctx": vec(i8), "sched_i": mat(i8),
        "sched_f": vec(f8), "sfp": vec(f8), "sip": vec(i8), "sdata": vec(i8),
        "fp": vec(f8), "ip": vec(i8), "trace_t": mat(f8), "trace_k": mat(i8),
        "trace_c": mat(i8), "target": vec(f8), "new": vec(f8), "src": vec(f8),
        "info": vec(i8), "out": vec(i8), "ts": vec(i8), "region": vec(f8),
    }  # fmt: skip
    return nt.NamedTuple([of[f] for f in Run._fields], Run)


#: the numba type of every run's `Run`
RUN_T = _run_type()
#: where each field of a `Run` lies in its memory (`link.word_offsets`), and its size in
#: words: the Python packer writes the records there, the entry the arrays it is given
RUN_FIELDS, RUN_WORDS = word_offsets(RUN_T)


def _w(*path: str) -> int:
    return RUN_FIELDS[path][0]


# the words the entry writes: the arrays and values plan() passes (RunArgs), and the
# fields made from them (the grid's origin, cell size and spacing, the axis periods)
_W_KIND, _W_BLOCKED, _W_ORG, _W_INV = (_w("world", f) for f in ("kind", "blocked", "org", "inv"))
_W_LO, _W_HI, _W_CHECK, _W_RES = (_w("world", f) for f in ("lo", "hi", "check", "res"))
_W_COUNTS, _W_FLAGS, _W_WF = (_w("world", f) for f in ("counts", "flags", "wf"))
_W_PERIOD, _W_KADDR = _w("world", "period"), _w("world", "kaddr")
_T_NODES, _T_PARENTS, _T_PERIOD = (_w("tree", f) for f in ("nodes", "parents", "period"))
_T2_NODES, _T2_PARENTS, _T2_PERIOD = (_w("tree2", f) for f in ("nodes", "parents", "period"))
_R_START, _R_GOAL, _R_RNG, _R_SCHED_I = (_w(f) for f in ("start", "goal", "rng", "sched_i"))
_R_SCHED_F, _R_SFP, _R_SIP, _R_SDATA = (_w(f) for f in ("sched_f", "sfp", "sip", "sdata"))
_R_FP, _R_IP, _R_REGION = _w("fp"), _w("ip"), _w("region")
_R_TRACE_T, _R_TRACE_K, _R_TRACE_C = (_w(f) for f in ("trace_t", "trace_k", "trace_c"))
#: the sampler context of a run (`world.CTX_WORLD` and the run's own slots), by word
#: of the Run's memory: the entry fills it once its records are written
_RUN_CTX = context_table(
    RUN_FIELDS,
    (
        *((slot, ("world", f), what) for slot, f, what in CTX_WORLD),
        (X_NODES, ("tree", "nodes"), CTX_DATA),
        (X_CAP, ("tree", "nodes"), 0),
        (X_GOAL, ("goal",), CTX_DATA),
        (X_RNG, ("rng",), CTX_DATA),
        (X_OUT, ("target",), CTX_DATA),
        (X_INFO, ("info",), CTX_DATA),
    ),
)


@njit(**JIT_RECORD)
def _put_vec(words, o, addr, n):
    """Write the float64[n] vector at address `addr` at word `o` of a record."""
    words[o] = 0
    words[o + 1] = 0
    words[o + 2] = n
    words[o + 3] = 8
    words[o + 4] = addr
    words[o + 5] = n
    words[o + 6] = 8


@njit(**JIT_RECORD)
def _now_ns(run):
    if run.ip[L_CLOCK] == 0:
        return 0
    call_clock(run.ip[L_CLOCK], np.int32(run.ip[L_CLOCK_ID]), run.ts.ctypes.data)
    return run.ts[0] * 1_000_000_000 + run.ts[1]


@njit(**JIT_RECORD)
def budget_start(run):
    """Set the deadline: `max_time` from plan()'s start (``ip[L_T0]``), or from now when
    that is unset; call once before a family's first iteration."""
    if run.fp[L_MAX_TIME] > 0.0:
        t0 = run.ip[L_T0]
        if t0 <= 0:
            t0 = _now_ns(run)
        run.ts[2] = t0 + np.int64(run.fp[L_MAX_TIME] * 1e9)


@njit(**JIT_RECORD)
def budget_stop(run, k):
    """0 while iteration k + 1 may start; else why not (STOP_*), also kept in
    ``run.out[O_STOP]``. Iterations and collision checks are looked at every iteration,
    the stop flag and the clock every CHECK_EVERY iterations. A move (`_budget_stop`)."""
    return _call_frame(run.world.link[LK_FRAME], (run.world.link[LK_RUN], FR_BUDGET, k, 0))


@njit(**JIT_MOVE_WORK)
def _budget_stop(run, k):
    world = run.world
    why = STOP_NONE
    if world.flags[0] != 0:
        why = STOP_CRASH
    elif k >= run.ip[L_MAX_ITER]:
        why = STOP_ITERATIONS
    elif run.ip[L_MAX_CHECKS] > 0 and (
        world.counts[C_POINT_CHECKS] + world.counts[C_MOTION_CHECKS] >= run.ip[L_MAX_CHECKS]
    ):
        why = STOP_CHECKS
    elif k % CHECK_EVERY == 0:
        world.flags[F_PROGRESS] = k
        if world.flags[F_STOP] != 0:
            why = STOP_INTERRUPTED
        elif run.fp[L_MAX_TIME] > 0.0 and _now_ns(run) >= run.ts[2]:
            why = STOP_TIME
    run.out[O_STOP] = why
    return why


@njit(**JIT_INNER)
def _stop_status(why):
    """The run status for a stop reason: TIMEOUT for a budget, ABORT when interrupted,
    CRASH when a Python callee failed. Compiled code calls this; Python and users'
    families `stop_status` (no CPython wrapper compiled where nothing needs it)."""
    if why == STOP_INTERRUPTED:
        return ABORT
    if why == STOP_CRASH:
        return CRASH
    return TIMEOUT


@njit(**JIT_PY)
def stop_status(why):
    """`_stop_status`, for Python and users' families (`ncrrt.kernels`)."""
    return _stop_status(why)


@njit(**JIT_RECORD)
def record(run, k, slot, outcome):
    """Keep iteration `k`'s target, (slot, outcome) and sampler info in the trace (with
    ``ip[L_RECORD]``; the cold move's `_record`)."""
    if run.ip[L_RECORD] == 0:
        return
    link = run.world.link
    _call_cold(link[LK_COLD], (link[LK_RUN], CO_RECORD, k, (slot << _OUTCOME_BITS) | (outcome + 1)))


@njit(**JIT_MOVE_WORK)
def _record(run, k, slot, outcome):
    i = k - 1
    for j in range(run.target.shape[0]):
        run.trace_t[i, j] = run.target[j]
    run.trace_k[i, 0] = slot
    run.trace_k[i, 1] = outcome
    run.trace_c[i, 0] = run.info[0]
    run.trace_c[i, 1] = run.info[1]


@njit(**JIT_INNER)
def _which(run, tree):
    """A move's tree argument: 0 for ``run.tree``, 1 for ``run.tree2`` (by handle)."""
    return pick(tree.hself[0] == run.tree.hself[0], 0, 1)


@njit(**JIT_RECORD)
def draw_target(run, tree, k):
    """Draw iteration `k`'s target into ``run.target`` for growing `tree`.

    Returns (slot, outcome): the slot that chose the target and the outcome its sampler
    reported (a fallback is reported by the slot that fell back); (slot, EXHAUSTED) when
    a sampler found no free point and the run must stop. ``run.info`` gets what the
    sampler kept for the trace. In the frame's move (`schedule.schedule_draw`).
    """
    which = _which(run, tree)
    r = _call_frame(run.world.link[LK_FRAME], (run.world.link[LK_RUN], FR_DRAW, which, k))
    return r >> _OUTCOME_BITS, (r & ((1 << _OUTCOME_BITS) - 1)) - 1


@njit(**JIT_RECORD)
def next_target(run, tree, k):
    """Begin iteration k + 1 of a loop that grows `tree`: (k + 1, -1) with its target
    drawn into ``run.target`` (and kept in the trace), or (k, status) when the run ends
    here instead: a budget (`budget_stop`) or an exhausted sampler."""
    why = budget_stop(run, k)
    if why != STOP_NONE:
        return k, _stop_status(why)
    k += 1
    slot, outcome = draw_target(run, tree, k)
    if outcome == EXHAUSTED:
        return k, SAMPLER_EXHAUSTED
    record(run, k, slot, outcome)
    return k, -1


@njit(**JIT_RECORD)
def _tree_path_into(tree, node, path):
    """Write the tree path from the root to `node` (start first) into the first rows of
    `path`; the rows written."""
    d = tree.nodes.shape[1]
    m = I0  # int64 from the first pass of type inference (`pick.I0`)
    i = node
    while i >= 0:
        m += 1
        i = tree.parents[i]
    i = node
    for r in range(m - 1, -1, -1):
        for j in range(d):
            path[r, j] = tree.nodes[i, j]
        i = tree.parents[i]
    return m


@njit(**JIT_RECORD)
def path_into(tree, a, tree2, b, path):
    """Write a run's path into `path` (rows enough for both trees) and return (rows, its
    length), the length summed from the start: root of `tree` (the start) to its node
    `a`, then for a two-tree run node `b` of `tree2` (the same point, kept once) up to
    the root of `tree2` (the goal). (0, nan) for a = -1; for b = -1 (one tree, or the
    start tree reached a goal region) the tree path to `a` alone."""
    if a < 0:
        return 0, np.nan
    d = tree.nodes.shape[1]
    m = _tree_path_into(tree, a, path)
    if b >= 0:
        i = tree2.parents[b]
        while i >= 0:
            for j in range(d):
                path[m, j] = tree2.nodes[i, j]
            m += 1
            i = tree2.parents[i]
    length = 0.0
    for r in range(1, m):
        length += math.sqrt(pdist2(tree.period, path[r], path[r - 1]))
    return m, length


@njit(**JIT_RECORD)
def tree_start(run, tree, root):
    """Root `tree` at `root`, or, when ``run.ip[L_RESUME]`` > 0, take the previous run's
    tree the caller wrote into its arrays (continue solving)."""
    n0 = run.ip[L_RESUME]
    if n0 > 0:  # in the cold move: a fresh run compiles none of it
        link = run.world.link
        _call_cold(link[LK_COLD], (link[LK_RUN], CO_RESUME, _which(run, tree), n0))
    else:
        tree_root(tree, root, run.goal)


@njit(**JIT_RECORD)
def reach_goal(run, tree):
    """The goal step of ``run``'s goal (a point, a tolerance, a box or a predicate; see
    `tree.goal_region_check`) after an EXTEND of `tree`: the index of the node that
    satisfies the goal, or -1."""
    node, go = reach_goal_check(run, tree)
    if go:
        return extend_to_goal(run.world, tree, run.goal, run.fp[L_STEP], run.src, run.new)
    return node


@njit(**JIT_RECORD)
def reach_goal_check(run, tree):
    """`reach_goal` up to its EXTEND (`tree.goal_region_check`): (node, False) when a node
    satisfies the goal; (-1, True) when the goal step EXTENDs from the node nearest the
    goal (``tree.meta[T_BEST]``) toward ``run.goal``, success when Reached; else
    (-1, False). A move (`_reach_goal_check`)."""
    which = _which(run, tree)
    r = _call_frame(run.world.link[LK_FRAME], (run.world.link[LK_RUN], FR_GOAL_CHECK, which, 0))
    return r // 2 - 1, (r & 1) == 1


@njit(**JIT_MOVE_WORK)
def _reach_goal_check(run, tree):
    if run.ip[L_GOAL_KIND] == GOAL_POINT:  # `goal_region_check` of a point goal
        return goal_step_test(tree, run.fp[L_STEP])
    link = run.world.link  # a goal region: in the cold move
    r = _call_cold(link[LK_COLD], (link[LK_RUN], CO_GOAL_CHECK, _which(run, tree), 0))
    return r // 2 - 1, (r & 1) == 1


@njit(**JIT_MOVE_WORK)
def _goal_region(run, tree):
    return goal_region_check(
        run.world,
        tree,
        run.goal,
        run.region,
        run.ip[L_GOAL_KIND],
        run.ip[L_GOAL_FN],
        run.ip[L_GOAL_SCAN],
        run.fp[L_STEP],
    )


@njit(**JIT_RECORD)
def goal_node_in_tree(run, tree):
    """A node of `tree` that satisfies the goal, without a goal step, or -1: the node on
    the goal point, the nearest one for a ball, the first by index for a box or a
    predicate. Families call it before the first iteration (start == goal, a start inside
    the goal region, a resumed tree that reached it)."""
    if run.ip[L_GOAL_KIND] == GOAL_POINT:
        return pick(tree.fmeta[0] == 0.0, tree.meta[T_BEST], -1)
    link = run.world.link  # a goal region: in the cold move
    return _call_cold(link[LK_COLD], (link[LK_RUN], CO_GOAL_IN_TREE, _which(run, tree), 0))


@njit(**JIT_MOVE_WORK)
def _goal_node_in_region(run, tree):
    kind = run.ip[L_GOAL_KIND]
    if kind == GOAL_BALL:
        return tree.meta[1] if tree.fmeta[0] <= run.region[0] else -1
    fn = run.ip[L_GOAL_FN]
    return scan_goal(run.world, tree, 0, run.goal, run.region, fn, run.ip[L_GOAL_SCAN])


@njit(**JIT_MOVE_WORK)
def _loop_begin(run, tree):
    tree_start(run, tree, run.start)
    budget_start(run)
    goal_node = goal_node_in_tree(run, tree)
    return pick(goal_node >= 0, EXACT_SOLUTION, TIMEOUT), goal_node


@njit(**JIT_MOVE_WORK)
def _two_tree_begin(run):
    tree_root(run.tree, run.start, run.goal)
    tree_root(run.tree2, run.goal, run.start)
    budget_start(run)
    if run.tree.fmeta[0] == 0.0:
        return EXACT_SOLUTION, 0, 0
    return TIMEOUT, -1, -1


@njit(**JIT_RECORD)
def two_tree_end(run, status, k, joint, join2):
    """A two-tree loop's end: the samplers' goal back to x_goal, then `loop_end` with
    the joint (the node of ``run.tree``) and join2 (the node of ``run.tree2``)."""
    run.ctx[X_GOAL] = run.goal.ctypes.data
    loop_end(run, status, k, joint, join2)


@njit(**JIT_RECORD)
def loop_end(run, status, k, goal_node, join):
    """Report a loop's end in ``run.out``: `status` (EXACT_SOLUTION whenever there is a
    goal node), `k` iterations, the goal node and, for two-tree families, the `join` node
    of tree2 (-1 otherwise). A failed Python callee turns any status into CRASH, with no
    path."""
    if goal_node >= 0:
        status = EXACT_SOLUTION
    if run.world.flags[0] != 0:  # F_ABORT: a Python callee failed
        status = CRASH
        goal_node = -1
        join = -1
    run.out[O_STATUS] = status
    run.out[O_ITERATIONS] = k
    run.out[O_GOAL_NODE] = goal_node
    run.out[O_JOIN] = join


# ---------------------------------------------------------------- the frame's moves
_BEGIN_SIG = types.int64(types.int64, types.int64)
_call_begin = address_call(_BEGIN_SIG)
#: The frame's per-iteration move: frame(run handle, op, a, b) -> int64, one cfunc for
#: what every family's loop calls each iteration (FR_* ops: the budget with a = k; a
#: target draw for tree a (0 ``run.tree``, 1 ``run.tree2``) at iteration b; the goal
#: check of tree a), compiled once per run type rather than inlined into each loop.
_FRAME_SIG = types.int64(types.int64, types.int64, types.int64, types.int64)
_call_frame = address_call(_FRAME_SIG)
FR_BUDGET = 0
FR_DRAW = 1
FR_GOAL_CHECK = 2
_OUTCOME_BITS = 20  # a draw's outcome + 1 in the low bits (outcomes < FALLBACK = 2**16)
#: A family's compiled loop, as `Family.loop_address` makes it: loop(run handle).
LOOP_SIG = types.void(types.int64)
_call_loop = address_call(LOOP_SIG)


def _loop_begin_move(run_type):
    @stable_cfunc(_BEGIN_SIG, "_loop_begin_move|" + str(run_type), CFUNC_MOVE)
    def loop_begin_move(rh, which):
        run = deref(rh, run_type)
        status, node = _loop_begin(run, pick(which == 0, run.tree, run.tree2))
        return (node + 1) * 16 + status

    return loop_begin_move


def _two_tree_begin_move(run_type):
    @stable_cfunc(_BEGIN_SIG, "_two_tree_begin_move|" + str(run_type), CFUNC_MOVE)
    def two_tree_begin_move(rh, _unused):
        status, _, _ = _two_tree_begin(deref(rh, run_type))
        return status

    return two_tree_begin_move


def _frame_move(run_type):
    @stable_cfunc(_FRAME_SIG, "_frame_move|" + str(run_type), CFUNC_MOVE)
    def frame_move(rh, op, a, b):
        run = deref(rh, run_type)
        if op == FR_BUDGET:
            return _budget_stop(run, a)
        tree = pick(a == 0, run.tree, run.tree2)
        if op == FR_DRAW:
            slot, outcome = schedule_draw(run, tree, b)
            return (slot << _OUTCOME_BITS) | (outcome + 1)
        node, go = _reach_goal_check(run, tree)
        return (node + 1) * 2 + pick(go, 1, 0)

    return frame_move


#: The cold move: cold(run handle, op, a, b) -> int64, what only some runs ask for (CO_*
#: ops: a resumed tree's start, tree a, b nodes; the trace of iteration a, b its slot and
#: outcome packed as a draw's; a goal region's check and its node already in tree a),
#: compiled (or loaded) only for runs that need it (`families.base`), so that a first
#: plan toward a point compiles none of it.
_COLD_SIG = types.int64(types.int64, types.int64, types.int64, types.int64)
_call_cold = address_call(_COLD_SIG)
CO_RESUME = 0
CO_RECORD = 1
CO_GOAL_IN_TREE = 2
CO_GOAL_CHECK = 3


def _cold_move(run_type):
    @stable_cfunc(_COLD_SIG, "_cold_move|" + str(run_type), CFUNC_MOVE)
    def cold_move(rh, op, a, b):
        run = deref(rh, run_type)
        if op == CO_RECORD:
            _record(run, a, b >> _OUTCOME_BITS, (b & ((1 << _OUTCOME_BITS) - 1)) - 1)
            return 0
        tree = pick(a == 0, run.tree, run.tree2)
        if op == CO_RESUME:
            tree_resume(tree, b, run.goal)
            return 0
        if op == CO_GOAL_IN_TREE:
            return _goal_node_in_region(run, tree)
        node, go = _goal_region(run, tree)
        return (node + 1) * 2 + pick(go, 1, 0)

    return cold_move


MOVES.register(LK_COLD, _cold_move)
MOVES.register(LK_LOOP_BEGIN, _loop_begin_move)
MOVES.register(LK_FRAME, _frame_move)
MOVES.register(LK_TWO_BEGIN, _two_tree_begin_move)


@njit(**JIT_RECORD)
def loop_begin(run, tree):
    """A one-tree loop's start: root `tree` (``run.tree``) at ``run.start`` (or resume,
    `tree_start`), start the clock, and return (status, goal node): (EXACT_SOLUTION, its
    index) when a node already satisfies the goal (start == goal, a start inside the
    goal region), else (TIMEOUT, -1)."""
    which = _which(run, tree)
    r = _call_begin(run.world.link[LK_LOOP_BEGIN], (run.world.link[LK_RUN], which))
    return r & 15, (r >> 4) - 1


@njit(**JIT_RECORD)
def two_tree_begin(run):
    """A two-tree loop's start: root ``run.tree`` at the start and ``run.tree2`` at the
    goal, start the clock, and return (status, joint, join2): (EXACT_SOLUTION, 0, 0)
    when start == goal (one point, before any iteration), else (TIMEOUT, -1, -1)."""
    status = _call_begin(run.world.link[LK_TWO_BEGIN], (run.world.link[LK_RUN], 0))
    if status == EXACT_SOLUTION:
        return status, 0, 0
    return status, -1, -1


@njit(**JIT_IR_INLINE)
def bind(run):
    """Give the moves the run's records (`run` a Ref): the handles of the world, the run
    and both trees, and each tree the address of `tree_add`. The handles point into the
    entry's frame, which keeps the Run while the loop runs."""
    link = run.world.link
    link[LK_SELF] = handle(run.world)
    link[LK_RUN] = handle(run)
    run.tree.hself[0] = handle(run.tree)
    run.tree.hself[1] = link[LK_TREE_ADD]
    run.tree.hself[2] = link[LK_NN_INSERT]
    run.tree2.hself[0] = handle(run.tree2)
    run.tree2.hself[1] = link[LK_TREE_ADD]
    run.tree2.hself[2] = link[LK_NN_INSERT]


@njit(**JIT_INNER)
def run_loop(run):
    """Bind the run's records (`bind`) and run the family's loop at ``ip[L_LOOP]``; the
    handles point into the calling entry's frame, which outlasts the loop. Compiled
    without reference counting: the entry owns every array."""
    bind(run)
    _call_loop(run.ip[L_LOOP], (run.world.link[LK_RUN],))


@njit(**JIT_PY)
def entry_kernel(
    words,
    blk,
    rel,
    fills,
    path,
    kind,
    blocked,
    wf,
    lo,
    hi,
    check,
    kaddr,
    start,
    goal,
    sched_i,
    sched_f,
    sfp,
    sip,
    sdata,
    fp,
    ip,
    rng,
    nodes,
    parents,
    nodes2,
    parents2,
    counts,
    flags,
    trace_t,
    trace_k,
    trace_c,
    buf_rows,
    region,
):
    """The compiled entry of every family. `words` is the run's records as the Python
    packer laid them out (`records.Layout`: the arrays the run owns are in `blk`, at the
    byte offsets `words` holds at the indices `rel`, first set to their `fills`); the
    entry writes the arrays and values plan() passes (the rest of the arguments, named
    as `core.RunArgs`) into it, the sampler context and the move addresses, binds the
    records (`bind`), runs the family's loop (at ``ip[L_LOOP]``) and writes the path
    into `path` (its rows in ``out[O_PATH]``). Returns (the path's length, the words
    `blk` was shifted by to align its arrays, the tree sizes). Compiled without
    reference counting, once: every family, world kind and layout calls this code."""
    at = np.int64(blk.ctypes.data)  # addresses as int64 (numba adds uint64 and int64 as floats)
    base = at + (-at) % 64
    shift = (base - at) // 8
    for i in range(rel.shape[0]):
        words[rel[i]] += base
    for t in range(fills.shape[0]):
        w0 = shift + fills[t, 0]
        for i in range(w0, w0 + fills[t, 1]):
            blk[i] = fills[t, 2]
    words[_W_KIND] = kind
    put_array(words, _W_BLOCKED, blocked)
    wfa = np.int64(wf.ctypes.data)
    _put_vec(words, _W_ORG, wfa, 2)
    words[_W_INV] = _bits(wf[2])
    put_array(words, _W_LO, lo)
    put_array(words, _W_HI, hi)
    words[_W_CHECK] = check
    words[_W_RES] = _bits(wf[3])
    put_array(words, _W_COUNTS, counts)
    put_array(words, _W_FLAGS, flags)
    put_array(words, _W_WF, wf)
    periods = wfa + 8 * W_PERIOD
    nper = np.int64(wf[W_NPER])  # int(): a unit of its own (collision.py)
    _put_vec(words, _W_PERIOD, periods, nper)
    words[_W_KADDR] = kaddr
    put_array(words, _T_NODES, nodes)
    put_array(words, _T_PARENTS, parents)
    _put_vec(words, _T_PERIOD, periods, nper)
    put_array(words, _T2_NODES, nodes2)
    put_array(words, _T2_PARENTS, parents2)
    _put_vec(words, _T2_PERIOD, periods, nper)
    put_array(words, _R_START, start)
    put_array(words, _R_GOAL, goal)
    if ip[L_SEED] != 0:  # the state from the seed here, not in a call of its own
        _seed_state(rng[0], rng)
    put_array(words, _R_RNG, rng)
    put_array(words, _R_SCHED_I, sched_i)
    put_array(words, _R_SCHED_F, sched_f)
    put_array(words, _R_SFP, sfp)
    put_array(words, _R_SIP, sip)
    put_array(words, _R_SDATA, sdata)
    put_array(words, _R_FP, fp)
    put_array(words, _R_IP, ip)
    put_array(words, _R_TRACE_T, trace_t)
    put_array(words, _R_TRACE_K, trace_k)
    put_array(words, _R_TRACE_C, trace_c)
    put_array(words, _R_REGION, region)
    run = deref(np.int64(words.ctypes.data), RUN_T)
    link = run.world.link
    for j in range(N_MOVES):
        link[2 + j] = ip[L_MOVES + j]
    fill_from(run.ctx, words, _RUN_CTX)
    run_loop(run)
    out = run.out
    join = pick(nodes2.shape[0] > 1, out[O_JOIN], -1)
    m, length = path_into(run.tree, out[O_GOAL_NODE], run.tree2, join, path)
    out[O_PATH] = m
    return length, shift, run.tree.meta[0], run.tree2.meta[0]
