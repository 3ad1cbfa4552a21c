"""A tree and the moves every family is built from: nearest, EXTEND, the goal step,
CONNECT.

`Tree` holds the nodes, the parent links, the nearest-neighbour index and the node
nearest the goal (kept up to date on every insertion). The kernels take the `World`
(validity, counters) and the tree; none allocates.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import types

from .._config import CFUNC_MOVE, JIT_MOVE_WORK, JIT_RECORD, JIT_RECORD_NRT
from .._jit import njit
from ..codes import (
    C_EXTEND_ADVANCED,
    C_EXTEND_REACHED,
    C_EXTEND_TRAPPED,
    C_NN_QUERIES,
    REACHED,
    TRAPPED,
)
from . import alloc
from .callee import address_call, call_check, call_scan
from .link import MOVES, deref, stable_cfunc, vec
from .nn import _nn_insert, nn_alloc, nn_query_flat, nn_query_wrapped
from .pick import IM1, pick
from .world import (
    LK_CONNECT,
    LK_EXTEND,
    LK_NEAREST,
    LK_NN_INSERT,
    LK_NN_WRAPPED,
    LK_SELF,
    LK_TREE_ADD,
    arc_gap,
    dist2,
    motion_free,
    pdist2,
    steer,
)

#: nodes: float64[cap, d]; parents: int64[cap] (the root's is -1); meta: int64[4] =
#: (nodes used, index of the node nearest the goal, -, -); fmeta: float64[2] = (squared
#: distance of that node to the goal, -); nn_*: the k-d index (see nn.py); stack: its
#: query scratch; val: float64[cap], one number per node that a family owns (the
#: dynamic-domain radius of rrt-dd; a path cost for RRT*). `tree_root` and `tree_add` do
#: not touch `val`: a family that uses it writes ``val[i]`` for each node it adds;
#: period: the space's axis periods (empty: flat; see world.py); hself: int64[3], the
#: tree's handle (`link.handle`) by which moves are given the tree, and the addresses of
#: the `tree_add` and `tree_nn_insert` moves (set by the entry, `run.bind`).
Tree = namedtuple(
    "Tree", "nodes parents meta fmeta nn_i nn_f leaf_i leaf_p nn_meta stack val period hself"
)
T_N = 0
T_BEST = 1


def _tree_type():
    """The numba type of every `Tree` (what the Python packer lays out, `records.py`)."""
    f8, i8 = types.float64, types.int64
    vec, mat = (lambda t: types.Array(t, 1, "C")), (lambda t: types.Array(t, 2, "C"))
    of = {
        "nodes": mat(f8), "parents": vec(i8), "meta": vec(i8), "fmeta": vec(f8),
        "nn_i": mat(i8), "nn_f": mat(f8), "leaf_i": mat(i8), "leaf_p": types.Array(f8, 3, "C"),
        "nn_meta": vec(i8), "stack": mat(f8), "val": vec(f8), "period": vec(f8),
        "hself": vec(i8),
    }  # fmt: skip
    return types.NamedTuple([of[f] for f in Tree._fields], Tree)


#: the numba type of a run's `Tree`
TREE_T = _tree_type()


@njit(**JIT_RECORD_NRT)
def make_tree(nodes, parents, period):
    """A Tree over the output arrays `nodes` and `parents`, with its index allocated, in a
    space with axis periods `period` (``world.period``)."""
    d = nodes.shape[1]
    nn_i, nn_f, leaf_i, leaf_p, nn_meta = nn_alloc(nodes.shape[0], d)
    stack = alloc.f64(nn_i.shape[0] + 1, 2, np.nan)
    meta = alloc.i64(1, 4, 0)[0]
    fmeta = alloc.f64(1, 2, 0.0)[0]
    val = alloc.f64(1, nodes.shape[0], np.nan)[0]
    hself = alloc.i64(1, 3, 0)[0]
    return Tree(
        nodes, parents, meta, fmeta, nn_i, nn_f, leaf_i, leaf_p, nn_meta, stack, val, period, hself
    )


@njit(**JIT_RECORD)
def tree_root(tree, root, goal):
    """Start `tree` with the single node `root`; `goal` is what `T_BEST` tracks."""
    for j in range(root.shape[0]):
        tree.nodes[0, j] = root[j]
    tree.parents[0] = -1
    tree_nn_insert(tree, 0, root)
    tree.meta[T_N] = 1
    tree.meta[T_BEST] = 0
    tree.fmeta[0] = pdist2(tree.period, root, goal)


@njit(**JIT_RECORD)
def _tree_add(tree, parent, p, goal):
    i = tree.meta[T_N]
    if i >= tree.nodes.shape[0]:
        return -1
    for j in range(p.shape[0]):
        tree.nodes[i, j] = p[j]
    tree.parents[i] = parent
    tree_nn_insert(tree, i, p)
    tree.meta[T_N] = i + 1
    gd = pdist2(tree.period, p, goal)
    nearer = gd < tree.fmeta[0]
    tree.meta[T_BEST] = pick(nearer, i, tree.meta[T_BEST])
    tree.fmeta[0] = pick(nearer, gd, tree.fmeta[0])
    return i


@njit(**JIT_MOVE_WORK)
def _nearest(world, tree, q):
    world.counts[C_NN_QUERIES] += 1
    if tree.period.shape[0] != 0:  # circular axes: compiled only for a space that has them
        return _call_nn_wrapped(world.link[LK_NN_WRAPPED], (tree.hself[0], q.ctypes.data, 0))
    return nn_query_flat(
        tree.nn_i,
        tree.nn_f,
        tree.leaf_i,
        tree.leaf_p,
        tree.nn_meta,
        tree.nodes,
        tree.meta[T_N],
        q,
        tree.stack,
    )


@njit(**JIT_MOVE_WORK)
def _extend_from(world, tree, near, target, step, goal, src, new):
    d = target.shape[0]
    for j in range(d):  # no array views on the hot path
        src[j] = tree.nodes[near, j]
    dd = pdist2(tree.period, src, target)
    if dd == 0.0:
        world.counts[C_EXTEND_TRAPPED] += 1
        return TRAPPED, -1
    rc = steer(world, src, target, dd, step, new)
    if not motion_free(world, src, new):
        world.counts[C_EXTEND_TRAPPED] += 1
        return TRAPPED, -1
    i = _tree_add(tree, near, new, goal)
    if i < 0:  # the tree is full
        world.counts[C_EXTEND_TRAPPED] += 1
        return TRAPPED, -1
    world.counts[pick(rc == REACHED, C_EXTEND_REACHED, C_EXTEND_ADVANCED)] += 1
    return rc, i


@njit(**JIT_RECORD)
def extend(world, tree, target, step, goal, src, new):
    """EXTEND toward `target` from its nearest tree node; (outcome, new index or -1)."""
    near = nearest(world, tree, target)
    return extend_from(world, tree, near, target, step, goal, src, new)


@njit(**JIT_RECORD)
def goal_step(world, tree, goal, step, src, new):
    """The goal step after every EXTEND (SPEC section 2): when the node nearest `goal` is
    within `step`, EXTEND toward the goal. Returns the index of the node on the goal (a
    node already on it counts: the run succeeds), or -1."""
    if tree.fmeta[0] == 0.0:
        return tree.meta[T_BEST]
    if tree.fmeta[0] > step * step:
        return -1
    return extend_to_goal(world, tree, goal, step, src, new)


@njit(**JIT_RECORD)
def extend_to_goal(world, tree, goal, step, src, new):
    """The goal step's EXTEND toward `goal` from the node nearest it: the new node's
    index when it reached the goal, else -1. Not inlined: it runs only near the goal."""
    rc, i = extend_from(world, tree, tree.meta[T_BEST], goal, step, goal, src, new)
    if rc == REACHED:
        return i
    return -1


# goal kinds (``run.ip[L_GOAL_KIND]``); the region's numbers are in ``run.region``
GOAL_POINT = 0  # the exact goal point (goal_step as it is)
GOAL_BALL = 1  # within region[0] ** 0.5 of the goal point (goal_tolerance, a disc)
GOAL_BOX = 2  # within region[0] ** 0.5 of the box region[1:1+d] x region[1+d:1+2d]
GOAL_FN = 3  # a compiled predicate of a point, at address ``run.ip[L_GOAL_FN]``
T_CHECKED = 2  # meta: nodes already tested against a box or predicate goal


@njit(**JIT_RECORD)
def in_goal(world, goal, region, kind, fn, p):
    """True when point `p` satisfies the goal: `kind` a GOAL_* code, `goal` the goal
    point, `region` = (squared tolerance, box lo[d], box hi[d]), `fn` the address of a
    predicate (GOAL_FN; called like a validity check, its answer in ``world.okbuf[0]``)."""
    d = p.shape[0]
    if kind == GOAL_POINT:
        return dist2(world, p, goal) == 0.0
    if kind == GOAL_BALL:
        return dist2(world, p, goal) <= region[0]
    if kind == GOAL_BOX:  # on circular axes the box side is an arc (`arc_gap`)
        per = world.period
        s = 0.0
        for j in range(d):
            if per.shape[0] != 0 and per[j] > 0.0:
                t = arc_gap(p[j], region[1 + j], region[1 + d + j], per[j])
            else:
                t = max(region[1 + j] - p[j], 0.0, p[j] - region[1 + d + j])
            s += t * t
        return s <= region[0]
    call_check(fn, p.ctypes.data, 1, d, world.okbuf.ctypes.data)
    return world.okbuf[0] != 0


@njit(**JIT_MOVE_WORK)
def goal_region_check(world, tree, goal, region, kind, fn, scan, step):
    """The goal step for any goal kind up to its EXTEND (`extend_to_goal` makes that).
    GOAL_POINT: `goal_step`'s test. Otherwise, first a node already in the goal region
    (GOAL_BALL: the node nearest the goal point; GOAL_BOX, GOAL_FN: the first node, by
    index, added since the last call, found by the goal scan at address `scan`), then the
    goal step toward the goal point (which lies in the region). Arguments as in `in_goal`
    and `goal_step`. Returns (node, False) when a node satisfies the goal;
    (-1, True) when the goal step EXTENDs from the node nearest the goal
    (``tree.meta[T_BEST]``) toward `goal`, the run succeeding when that is Reached;
    else (-1, False). For a loop that makes that EXTEND at its own EXTEND's call site."""
    if kind == GOAL_BALL:
        if tree.fmeta[0] <= region[0]:
            return tree.meta[T_BEST], False
    elif kind != GOAL_POINT:
        i0 = tree.meta[T_CHECKED]
        tree.meta[T_CHECKED] = tree.meta[T_N]
        i = scan_goal(world, tree, i0, goal, region, fn, scan)
        if i >= 0:
            tree.meta[T_CHECKED] = i + 1
            return i, False
    return goal_step_test(tree, step)


@njit(**JIT_RECORD)
def goal_step_test(tree, step):
    """`goal_step`'s test without its EXTEND, for a loop that makes that EXTEND itself:
    (the node on the goal point, False) when one is; (-1, True) when the node nearest
    the goal (``tree.meta[T_BEST]``) is within `step`; else (-1, False)."""
    if tree.fmeta[0] == 0.0:
        return tree.meta[T_BEST], False
    return -1, tree.fmeta[0] <= step * step


@njit(**JIT_RECORD)
def scan_goal(world, tree, i0, goal, region, fn, scan):
    """The first of the tree's nodes i0, i0 + 1, ... in a box goal (`fn` 0) or a
    predicate goal (`fn` the predicate's address), or -1. The scan is the compiled
    function at address `scan` (`ncrrt._kernels.goal_scan`), compiled only for runs
    with such a goal, so a run toward a point compiles none of it."""
    n = tree.meta[T_N]
    if i0 >= n:
        return -1
    return call_scan(
        scan,
        (
            world.wctx.ctypes.data,
            tree.nodes.ctypes.data,
            i0,
            n,
            goal.ctypes.data,
            region.ctypes.data,
            fn,
        ),
    )


@njit(**JIT_MOVE_WORK)
def tree_resume(tree, n, goal):
    """Take the first `n` rows of ``tree.nodes`` / ``tree.parents`` (a previous run's
    tree, written by the caller) as the tree: index them and find the node nearest
    `goal` (ties: the lowest index, as `tree_add`)."""
    for i in range(n):
        tree_nn_insert(tree, i, tree.nodes[i])
    tree.meta[T_N] = n
    tree.meta[T_BEST] = 0
    tree.fmeta[0] = pdist2(tree.period, tree.nodes[0], goal)
    for i in range(1, n):
        gd = pdist2(tree.period, tree.nodes[i], goal)
        if gd < tree.fmeta[0]:
            tree.fmeta[0] = gd
            tree.meta[T_BEST] = i


@njit(**JIT_MOVE_WORK)
def _connect(world, tree, target, step, goal, src, new):
    """CONNECT (Kuffner and LaValle 2000): EXTEND `tree` toward `target` (each step from
    the node nearest `target`) until it is reached or the tree is trapped. `goal` is what
    the tree's `T_BEST` tracks; `src`, `new` are d-vector scratch (neither may be
    `target`). Returns (REACHED, index of the node on `target`) -- a node already on
    `target` counts, with nothing added -- or (TRAPPED, index of the last node added or
    -1): a motion was blocked or the tree is full.

    One nearest-neighbour query, for the first step only: every later step starts from
    the node just added, which is then the nearest to `target` (it lies `step` closer
    than the previous nearest, and every other node is at least as far as that one), so
    the tree is the one repeated EXTENDs would grow. (The body of `connect`.)"""
    near = nearest(world, tree, target)
    if pdist2(tree.period, tree.nodes[near], target) == 0.0:
        return REACHED, near
    last = IM1  # int64 from the first pass of type inference (`pick.I0`)
    while True:
        rc, i = extend_from(world, tree, near, target, step, goal, src, new)
        if rc == REACHED:
            return REACHED, i
        if rc == TRAPPED:
            return TRAPPED, last
        last = i
        near = i


# ---------------------------------------------------------------- the moves, by address
# Each move below is compiled once per run type as a cfunc (`link.MOVES`), and the public
# function of its name calls it through the address in ``world.link``: a loop that
# EXTENDs compiles the call, not EXTEND. Outcomes and indices come back packed in one
# int64, ``(index + 1) * 4 + outcome``.
_F64P = types.int64  # a float64 vector's address (`link.vec`)
NEAREST_SIG = types.int64(types.int64, types.int64, _F64P)
EXTEND_SIG = types.int64(
    types.int64, types.int64, types.int64, _F64P, types.float64, _F64P, _F64P, _F64P
)
TREE_ADD_SIG = types.int64(types.int64, types.int64, _F64P, _F64P)
NN_SIG = types.int64(types.int64, types.int64, _F64P)
_call_nearest = address_call(NEAREST_SIG)
_call_extend = address_call(EXTEND_SIG)
_call_tree_add = address_call(TREE_ADD_SIG)
_call_nn = address_call(NN_SIG)
_call_nn_wrapped = address_call(NEAREST_SIG)


def _record_types(run_type):
    """(World type, Tree type) of a run type."""
    fields = dict(zip(run_type.fields, run_type.types, strict=True))
    return fields["world"], fields["tree"]


def _nearest_move(run_type):
    world_t, tree_t = _record_types(run_type)

    @stable_cfunc(NEAREST_SIG, "_nearest_move|" + str(run_type), CFUNC_MOVE)
    def nearest_move(wh, th, q_p):
        tree = deref(th, tree_t)
        return _nearest(deref(wh, world_t), tree, vec(q_p, tree.nodes.shape[1]))

    return nearest_move


def _extend_move(run_type):
    world_t, tree_t = _record_types(run_type)

    @stable_cfunc(EXTEND_SIG, "_extend_move|" + str(run_type), CFUNC_MOVE)
    def extend_move(wh, th, near, target_p, step, goal_p, src_p, new_p):
        tree = deref(th, tree_t)
        d = tree.nodes.shape[1]
        rc, i = _extend_from(
            deref(wh, world_t),
            tree,
            near,
            vec(target_p, d),
            step,
            vec(goal_p, d),
            vec(src_p, d),
            vec(new_p, d),
        )
        return (i + 1) * 4 + rc

    return extend_move


def _tree_add_move(run_type):
    _, tree_t = _record_types(run_type)

    @stable_cfunc(TREE_ADD_SIG, "_tree_add_move|" + str(run_type), CFUNC_MOVE)
    def tree_add_move(th, parent, p_p, goal_p):
        tree = deref(th, tree_t)
        d = tree.nodes.shape[1]
        return _tree_add(tree, parent, vec(p_p, d), vec(goal_p, d))

    return tree_add_move


def _connect_move(run_type):
    world_t, tree_t = _record_types(run_type)

    @stable_cfunc(EXTEND_SIG, "_connect_move|" + str(run_type), CFUNC_MOVE)
    def connect_move(wh, th, _near, target_p, step, goal_p, src_p, new_p):
        tree = deref(th, tree_t)
        d = tree.nodes.shape[1]
        rc, i = _connect(
            deref(wh, world_t),
            tree,
            vec(target_p, d),
            step,
            vec(goal_p, d),
            vec(src_p, d),
            vec(new_p, d),
        )
        return (i + 1) * 4 + rc

    return connect_move


def _nn_insert_move(run_type):
    _, tree_t = _record_types(run_type)

    @stable_cfunc(NN_SIG, "_nn_insert_move|" + str(run_type), CFUNC_MOVE)
    def nn_insert_move(th, i, p_p):
        t = deref(th, tree_t)
        p = vec(p_p, t.nodes.shape[1])
        _nn_insert(t.nn_i, t.nn_f, t.leaf_i, t.leaf_p, t.nn_meta, i, p)
        return 0

    return nn_insert_move


def _nn_wrapped_move(run_type):
    _, tree_t = _record_types(run_type)

    @stable_cfunc(NEAREST_SIG, "_nn_wrapped_move|" + str(run_type), CFUNC_MOVE)
    def nn_wrapped_move(th, q_p, _unused):
        t = deref(th, tree_t)
        q = vec(q_p, t.nodes.shape[1])
        n = t.meta[T_N]
        return nn_query_wrapped(
            t.nn_i, t.nn_f, t.leaf_i, t.leaf_p, t.nn_meta, t.nodes, n, q, t.stack, t.period
        )

    return nn_wrapped_move


MOVES.register(LK_NN_INSERT, _nn_insert_move)
MOVES.register(LK_NN_WRAPPED, _nn_wrapped_move)
MOVES.register(LK_NEAREST, _nearest_move)
MOVES.register(LK_EXTEND, _extend_move)
MOVES.register(LK_TREE_ADD, _tree_add_move)
MOVES.register(LK_CONNECT, _connect_move)


@njit(**JIT_RECORD)
def tree_nn_insert(tree, i, p):
    """Index point `p` as node `i` of `tree` (the k-d index; `nn.nn_insert`)."""
    _call_nn(tree.hself[2], (tree.hself[0], i, p.ctypes.data))


@njit(**JIT_RECORD)
def nearest(world, tree, q):
    """Index of the tree node nearest to `q` (ties: the lowest index); one query counted."""
    return _call_nearest(
        world.link[LK_NEAREST], (world.link[LK_SELF], tree.hself[0], q.ctypes.data)
    )


@njit(**JIT_RECORD)
def extend_from(world, tree, near, target, step, goal, src, new):
    """EXTEND from node `near` toward `target` (SPEC section 2): steer by `step`, check the
    motion, add the node. `src` and `new` are d-vector scratch. Returns (outcome, index of
    the new node or -1). A target at distance 0 from `near` is TRAPPED (no duplicate)."""
    r = _call_extend(
        world.link[LK_EXTEND],
        (
            world.link[LK_SELF],
            tree.hself[0],
            near,
            target.ctypes.data,
            step,
            goal.ctypes.data,
            src.ctypes.data,
            new.ctypes.data,
        ),
    )
    return r & 3, (r >> 2) - 1


@njit(**JIT_RECORD)
def tree_add(tree, parent, p, goal):
    """Append node `p` with parent index `parent`; returns its index, or -1 (nothing
    added) when the tree is full."""
    return _call_tree_add(tree.hself[1], (tree.hself[0], parent, p.ctypes.data, goal.ctypes.data))


@njit(**JIT_RECORD)
def connect(world, tree, target, step, goal, src, new):
    """CONNECT (Kuffner and LaValle 2000): EXTEND `tree` toward `target` until it is
    reached or the tree is trapped (`_connect`). Returns (REACHED, index of the node on
    `target`) or (TRAPPED, index of the last node added or -1)."""
    r = _call_connect(
        world.link[LK_CONNECT],
        (
            world.link[LK_SELF],
            tree.hself[0],
            0,
            target.ctypes.data,
            step,
            goal.ctypes.data,
            src.ctypes.data,
            new.ctypes.data,
        ),
    )
    return r & 3, (r >> 2) - 1


_call_connect = _call_extend
