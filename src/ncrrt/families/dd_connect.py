"""rrt-dd-connect: RRT-Connect with a dynamic domain on each tree (Yershova, Jaillet,
Simeon and LaValle 2005, who give dynamic domains for bidirectional RRTs too).

The rrt-connect loop (``families/connect.py``: a start tree and a goal tree, one
EXTENDed toward each iteration's target, the other CONNECTed toward the new node, then
swapped) with rrt-dd's sampling domain per node (``families/dd.py``). Each node q has a
radius r(q), infinite when it is added (``tree.val`` holds r(q) squared, in each tree).
Each iteration k = 1..K draws a target for tree A and finds A's node q_near nearest it;
when the target is farther than r(q_near) it is rejected exactly as rrt-dd rejects it:
the iteration counts, nothing is extended or connected, the ``dd_rejected`` counter
goes up, and the turn passes to the other tree (tree A is the start tree on odd
iterations, as in rrt-connect). Otherwise EXTEND runs from q_near; when it adds no node
r(q_near) becomes R = ``dd_radius_steps`` x step, and when it adds one, tree B
CONNECTs toward it. CONNECT neither reads nor sets radii (it is not a sampled
extension, as rrt-dd's goal step is not); the nodes it adds get infinite domains.

Arguments (beyond the common ones): ``dd_radius_steps`` (R / step, rrt-dd's parameter
and default) and ``tree_capacity`` (rrt-connect's).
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
from .._kernels.tree import T_N, connect, extend_from, nearest, tree_root
from .._kernels.world import X_GOAL, pdist2
from ..codes import (
    C_DD_REJECTED,
    EXACT_SOLUTION,
    EXHAUSTED,
    REACHED,
    SAMPLER_EXHAUSTED,
    TIMEOUT,
)
from .base import Family
from .connect import TREE_CAPACITY, max_nodes
from .dd import DD_RADIUS_STEPS


@njit(**JIT_INLINE)
def _fresh(tree, n0):
    """Infinite domains for the nodes `tree` gained since it held `n0`."""
    inf = float("inf")
    for j in range(n0, tree.meta[T_N]):
        tree.val[j] = inf


@njit(**JIT_INLINE)
def _turn(run, ta, tb, ga, gb, k):
    """Iteration `k`: tree `ta` takes the target (or rejects it), `tb` CONNECTs toward a
    new node. Returns (status, node of ta, node of tb) as rrt-connect's turn does."""
    run.ctx[X_GOAL] = ga.ctypes.data
    slot, outcome = draw_target(run, ta, k)
    if outcome == EXHAUSTED:
        return SAMPLER_EXHAUSTED, -1, -1
    record(run, k, slot, outcome)
    world = run.world
    step = run.fp[L_STEP]
    big_r = run.fp[N_LOOP_F] * step
    target = run.target
    near = nearest(world, ta, target)
    if pdist2(ta.period, ta.nodes[near], target) > ta.val[near]:
        world.counts[C_DD_REJECTED] += 1
        return -1, -1, -1
    _, i = extend_from(world, ta, near, target, step, ga, run.src, run.new)
    if i < 0:
        ta.val[near] = big_r * big_r
        return -1, -1, -1
    ta.val[i] = float("inf")
    for j in range(target.shape[0]):  # the target is spent: it now holds q_new
        target[j] = ta.nodes[i, j]
    n0 = tb.meta[T_N]
    rc, m = connect(world, tb, target, step, gb, run.src, run.new)
    _fresh(tb, n0)
    if rc == REACHED:
        return EXACT_SOLUTION, i, m
    return -1, -1, -1


@njit(**JIT_NORC)
def loop(run):
    """Grow ``run.tree`` from ``run.start`` and ``run.tree2`` from ``run.goal`` toward
    each other with dynamic domains; report as rrt-connect's loop does."""
    tree_root(run.tree, run.start, run.goal)
    tree_root(run.tree2, run.goal, run.start)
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
            st, i, m = _turn(run, run.tree, run.tree2, run.goal, run.start, k)
        else:
            st, m, i = _turn(run, run.tree2, run.tree, run.start, run.goal, k)
        if st >= 0:
            status = st
            if st == EXACT_SOLUTION:
                joint = i
                join2 = m
            break
    run.ctx[X_GOAL] = run.goal.ctypes.data
    loop_end(run, status, k, joint, join2)


@njit(**JIT)
def entry(*args):
    """make_run(*args), the loop and the joined path: (out, path, length, tree size,
    tree2 size)."""
    run = make_run(*args)
    loop(run)
    path, length = joined_path(run.tree, run.out[O_GOAL_NODE], run.tree2, run.out[O_JOIN])
    return run.out, path, length, run.tree.meta[T_N], run.tree2.meta[T_N]


FAMILY = Family(
    "rrt-dd-connect",
    "RRT-Connect with a dynamic domain per node in each tree: a target farther than its "
    "nearest node's domain is rejected (Yershova et al. 2005).",
    loop=loop,
    entry=entry,
    params=(DD_RADIUS_STEPS, TREE_CAPACITY),
    trees=2,
    max_nodes=max_nodes,
    module=__name__,
)
