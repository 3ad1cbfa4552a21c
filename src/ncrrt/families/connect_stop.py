"""rrt-connect-stop (and rrt-dd-connect-stop): RRT-Connect whose EXTEND stops at the
obstacle instead of failing (LaValle 2006, Planning Algorithms, section 5.5: "the edge
travels up to the obstacle boundary, as far as allowed by the collision detection
algorithm"; the stopping configuration).

The rrt-connect loop (``families/connect.py``) with one change to EXTEND. When the
motion from q_near to the steered point q (``step`` toward the target, or the target) is
free, EXTEND adds q as before. When it is blocked, the free part of the motion is found
by ``STOP_HALVINGS`` (10) halvings of the interval (motion_free from q_near to each
midpoint; the motion check is exact on grids), and the last free point found, at a
fraction t >= 1/1024 of the motion, is added (outcome ADVANCED); when no midpoint is
free (t = 0) EXTEND is Trapped as before. CONNECT is repeated EXTEND, each stopping the
same way; it ends when a motion was blocked (after adding its stopping configuration).
What an iteration counts is unchanged: one target, one EXTEND of one tree, a CONNECT
of the other when a node was added.

``rrt-dd-connect-stop`` adds rrt-dd-connect's dynamic domains (Yershova et al. 2005,
whose extensions stop at obstacles in the same way): a node whose sampled EXTEND was
blocked (whether or not a stopping configuration was added) takes only targets within
R = ``dd_radius_steps`` x step; a rejected target counts as one iteration, as in rrt-dd.

Arguments (beyond the common ones): ``tree_capacity`` (rrt-connect's), and for the
dd variant ``dd_radius_steps`` (rrt-dd's).
"""

from __future__ import annotations

from numba import njit

from .._config import JIT, JIT_INLINE, JIT_NORC
from .._kernels.run import (
    L_STEP,
    N_LOOP_F,
    O_GOAL_NODE,
    O_JOIN,
    STOP_NONE,
    budget_start,
    budget_stop,
    joined_path,
    loop_end,
    make_run,
    record,
    stop_status,
)
from .._kernels.schedule import draw_target
from .._kernels.tree import T_N, nearest, tree_add, tree_root
from .._kernels.world import X_GOAL, lerp, motion_free, pdist2, steer
from ..codes import (
    ADVANCED,
    C_DD_REJECTED,
    C_EXTEND_ADVANCED,
    C_EXTEND_REACHED,
    C_EXTEND_TRAPPED,
    EXACT_SOLUTION,
    EXHAUSTED,
    REACHED,
    SAMPLER_EXHAUSTED,
    TIMEOUT,
    TRAPPED,
)
from .base import Family
from .connect import TREE_CAPACITY, max_nodes
from .dd import DD_RADIUS_STEPS

#: Halvings of a blocked motion to find its stopping configuration (to 1/1024 of it).
STOP_HALVINGS = 10


@njit(**JIT_INLINE)
def extend_stop(world, tree, near, target, step, goal, src, new, mid):
    """EXTEND from node `near` toward `target`, stopping at the obstacle. Returns
    (outcome, index of the new node or -1, 1 when the whole steered motion was free)."""
    d = target.shape[0]
    for j in range(d):
        src[j] = tree.nodes[near, j]
    dd = pdist2(tree.period, src, target)
    if dd == 0.0:
        world.counts[C_EXTEND_TRAPPED] += 1
        return TRAPPED, -1, 0
    rc = steer(world, src, target, dd, step, new)
    full = 1
    if not motion_free(world, src, new):
        full = 0
        lo = 0.0
        hi = 1.0
        for _ in range(STOP_HALVINGS):
            t = 0.5 * (lo + hi)
            lerp(world, src, new, t, mid)
            if motion_free(world, src, mid):
                lo = t
            else:
                hi = t
        if lo == 0.0:
            world.counts[C_EXTEND_TRAPPED] += 1
            return TRAPPED, -1, 0
        lerp(world, src, new, lo, mid)
        for j in range(d):
            new[j] = mid[j]
        rc = ADVANCED
    i = tree_add(tree, near, new, goal)
    if i < 0:  # the tree is full
        world.counts[C_EXTEND_TRAPPED] += 1
        return TRAPPED, -1, 0
    if rc == REACHED:
        world.counts[C_EXTEND_REACHED] += 1
    else:
        world.counts[C_EXTEND_ADVANCED] += 1
    return rc, i, full


@njit(**JIT_INLINE)
def connect_stop(world, tree, target, step, goal, src, new, mid):
    """CONNECT with stopping EXTENDs: (REACHED, node on `target`) or (TRAPPED, last node
    added or -1). Ends after the first blocked motion."""
    near = nearest(world, tree, target)
    if pdist2(tree.period, tree.nodes[near], target) == 0.0:
        return REACHED, near
    last = -1
    while True:
        rc, i, full = extend_stop(world, tree, near, target, step, goal, src, new, mid)
        if rc == REACHED:
            return REACHED, i
        if rc == TRAPPED:
            return TRAPPED, last
        last = i
        if full == 0:
            return TRAPPED, last
        near = i


@njit(**JIT_INLINE)
def _fresh(tree, n0):
    inf = float("inf")
    for j in range(n0, tree.meta[T_N]):
        tree.val[j] = inf


@njit(**JIT_INLINE)
def _turn(run, ta, tb, ga, gb, k, dd):
    """Iteration `k`: tree `ta` EXTENDs (with dynamic domains when `dd`), `tb` CONNECTs
    toward a new node. Returns (status, node of ta, node of tb)."""
    run.ctx[X_GOAL] = ga.ctypes.data
    slot, outcome = draw_target(run, ta, k)
    if outcome == EXHAUSTED:
        return SAMPLER_EXHAUSTED, -1, -1
    record(run, k, slot, outcome)
    world = run.world
    step = run.fp[L_STEP]
    target = run.target
    mid = world.vecs[0]
    near = nearest(world, ta, target)
    if dd and pdist2(ta.period, ta.nodes[near], target) > ta.val[near]:
        world.counts[C_DD_REJECTED] += 1
        return -1, -1, -1
    _, i, full = extend_stop(world, ta, near, target, step, ga, run.src, run.new, mid)
    if dd:
        if full == 0:
            big_r = run.fp[N_LOOP_F] * step
            ta.val[near] = big_r * big_r
        if i >= 0:
            ta.val[i] = float("inf")
    if i >= 0:
        for j in range(target.shape[0]):  # the target is spent: it now holds q_new
            target[j] = ta.nodes[i, j]
        n0 = tb.meta[T_N]
        rc, m = connect_stop(world, tb, target, step, gb, run.src, run.new, mid)
        if dd:
            _fresh(tb, n0)
        if rc == REACHED:
            return EXACT_SOLUTION, i, m
    return -1, -1, -1


@njit(**JIT_INLINE)
def _loop(run, dd):
    tree_root(run.tree, run.start, run.goal)
    tree_root(run.tree2, run.goal, run.start)
    if dd:
        _fresh(run.tree, 0)
        _fresh(run.tree2, 0)
    status = TIMEOUT
    joint = -1
    join2 = -1
    k = 0
    budget_start(run)
    if run.tree.fmeta[0] == 0.0:  # start == goal: one point, before any iteration
        joint = 0
        join2 = 0
        status = EXACT_SOLUTION
    while joint < 0:
        why = budget_stop(run, k)
        if why != STOP_NONE:
            status = stop_status(why)
            break
        k += 1
        if k % 2 == 1:
            st, i, m = _turn(run, run.tree, run.tree2, run.goal, run.start, k, dd)
        else:
            st, m, i = _turn(run, run.tree2, run.tree, run.start, run.goal, k, dd)
        if st >= 0:
            status = st
            if st == EXACT_SOLUTION:
                joint = i
                join2 = m
            break
    run.ctx[X_GOAL] = run.goal.ctypes.data
    loop_end(run, status, k, joint, join2)


@njit(**JIT_NORC)
def loop(run):
    """rrt-connect's loop with stopping EXTENDs."""
    _loop(run, False)


@njit(**JIT_NORC)
def loop_dd(run):
    """rrt-connect's loop with stopping EXTENDs and dynamic domains."""
    _loop(run, True)


@njit(**JIT)
def entry(*args):
    """make_run(*args), the loop and the joined path."""
    run = make_run(*args)
    loop(run)
    path, length = joined_path(run.tree, run.out[O_GOAL_NODE], run.tree2, run.out[O_JOIN])
    return run.out, path, length, run.tree.meta[T_N], run.tree2.meta[T_N]


@njit(**JIT)
def entry_dd(*args):
    """make_run(*args), the dd loop and the joined path."""
    run = make_run(*args)
    loop_dd(run)
    path, length = joined_path(run.tree, run.out[O_GOAL_NODE], run.tree2, run.out[O_JOIN])
    return run.out, path, length, run.tree.meta[T_N], run.tree2.meta[T_N]


FAMILY = Family(
    "rrt-connect-stop",
    "RRT-Connect whose EXTEND stops at the obstacle (the stopping configuration, LaValle "
    "2006) instead of failing.",
    loop=loop,
    entry=entry,
    params=(TREE_CAPACITY,),
    trees=2,
    max_nodes=max_nodes,
    module=__name__,
)

#: The dynamic-domain variant (benchmarks/bench_map_defaults.py registers it).
FAMILY_DD = Family(
    "rrt-dd-connect-stop",
    "RRT-Connect with stopping EXTENDs and a dynamic domain per node (Yershova et al. 2005).",
    loop=loop_dd,
    entry=entry_dd,
    params=(DD_RADIUS_STEPS, TREE_CAPACITY),
    trees=2,
    max_nodes=max_nodes,
)
