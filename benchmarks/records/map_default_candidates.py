"""The candidate families of benchmarks/bench_map_defaults.py (issue 9, step 4). None
was chosen, so none is in the library; they are kept here, registered by that script,
so its measurements can be repeated. Compiled without the disk cache (a benchmark's
numba cache would not notice a change in ncrrt's kernels).

They are loops only, on today's kernels: each runs in the entry every family shares
(`ncrrt._kernels.run.entry_kernel`). Ported from their own entries (gone with `make_run`)
without a change to any loop; checked after the port: with dd_radius_steps = 1e9
rrt-dd-connect grows rrt-connect's trees, and on a map without obstacles rrt-connect-stop
does too (4 seeds each, nodes and iterations).

``DD_CONNECT`` (rrt-dd-connect): RRT-Connect with a dynamic domain on each tree
(Yershova, Jaillet, Simeon and LaValle 2005, who give dynamic domains for bidirectional
RRTs too). The rrt-connect loop (``ncrrt/families/connect.py``) with rrt-dd's sampling
domain per node (``ncrrt/families/dd.py``). Each node q has a radius r(q), infinite when
it is added (``tree.val`` holds r(q) squared, in each tree). Each iteration k = 1..K
draws a target for tree A and finds A's node q_near nearest it; when the target is
farther than r(q_near) it is rejected exactly as rrt-dd rejects it: the iteration
counts, nothing is extended or connected, the ``dd_rejected`` counter goes up, and the
turn passes to the other tree (tree A is the start tree on odd iterations, as in
rrt-connect). Otherwise EXTEND runs from q_near; when it adds no node r(q_near) becomes
R = ``dd_radius_steps`` x step, and when it adds one, tree B CONNECTs toward it. CONNECT
neither reads nor sets radii (it is not a sampled extension, as rrt-dd's goal step is
not); the nodes it adds get infinite domains. Arguments beyond the common ones:
``dd_radius_steps`` (rrt-dd's parameter and default 8) and ``tree_capacity``
(rrt-connect's). With an infinite R it grows rrt-connect's trees exactly.

``CONNECT_STOP`` (rrt-connect-stop): RRT-Connect whose EXTEND stops at the obstacle
instead of failing (LaValle 2006, Planning Algorithms, section 5.5: "the edge travels up
to the obstacle boundary, as far as allowed by the collision detection algorithm"; the
stopping configuration). When the motion from q_near to the steered point q (``step``
toward the target, or the target) is free, EXTEND adds q as before. When it is blocked,
the free part of the motion is found by ``STOP_HALVINGS`` (10) halvings of the interval
(motion_free from q_near to each midpoint; exact on grids), and the last free point
found, at a fraction t >= 1/1024 of the motion, is added (outcome ADVANCED); when no
midpoint is free EXTEND is Trapped as before. CONNECT is repeated EXTEND, each stopping
the same way; it ends when a motion was blocked (after adding its stopping
configuration). One iteration is still one target, one EXTEND of one tree, and a
CONNECT of the other when a node was added. Argument: ``tree_capacity``. On a map
without obstacles it grows rrt-connect's trees exactly.

``DD_CONNECT_STOP`` (rrt-dd-connect-stop): the same with dynamic domains: a node whose
sampled EXTEND was blocked (whether or not a stopping configuration was added) takes only
targets within R = ``dd_radius_steps`` x step; a rejected target counts as one iteration.

``BLOSSOM_CONNECT`` (rrt-blossom-connect): RRT-Blossom (Kalisiak and van de Panne 2006)
inside RRT-Connect, for 2-D grid maps. Each iteration draws one target for tree A and
EXTENDs A toward it exactly as rrt-connect does, from q_near, A's node nearest the
target; then q_near blossoms: one motion of length ``step`` in each of the 8 directions
of the grid's 8-neighbourhood, each new node kept when the motion is free and q_near is
its nearest tree node (no regression); tree B then CONNECTs toward every node A gained
this iteration, in order, until one CONNECT reaches its node. Each tree holds up to
10 (K + 2) nodes (``tree_capacity`` overrides it).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ncrrt._config import JIT_UNCACHED
from ncrrt._kernels.run import (
    L_STEP,
    N_LOOP_F,
    STOP_NONE,
    budget_start,
    budget_stop,
    draw_target,
    loop_end,
    record,
    stop_status,
)
from ncrrt._kernels.tree import T_N, connect, extend_from, nearest, tree_add, tree_root
from ncrrt._kernels.world import X_GOAL, lerp, motion_free, pdist2, steer
from ncrrt.codes import (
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
from ncrrt.families.base import Family
from ncrrt.families.connect import TREE_CAPACITY, max_nodes
from ncrrt.families.dd import DD_RADIUS_STEPS

JIT = JIT_UNCACHED
JIT_NORC = {**JIT_UNCACHED, "_nrt": False}
JIT_INLINE = {**JIT_NORC, "inline": "always"}

#: Halvings of a blocked motion to find its stopping configuration (to 1/1024 of it).
STOP_HALVINGS = 10


@njit(**JIT_INLINE)
def _dd_fresh(tree, n0):
    """Infinite domains for the nodes `tree` gained since it held `n0`."""
    inf = float("inf")
    for j in range(n0, tree.meta[T_N]):
        tree.val[j] = inf


@njit(**JIT_INLINE)
def _dd_turn(run, ta, tb, ga, gb, k):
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
    _dd_fresh(tb, n0)
    if rc == REACHED:
        return EXACT_SOLUTION, i, m
    return -1, -1, -1


@njit(**JIT_NORC)
def dd_loop(run):
    """Grow ``run.tree`` from ``run.start`` and ``run.tree2`` from ``run.goal`` toward
    each other with dynamic domains; report as rrt-connect's loop does."""
    tree_root(run.tree, run.start, run.goal)
    tree_root(run.tree2, run.goal, run.start)
    _dd_fresh(run.tree, 0)
    _dd_fresh(run.tree2, 0)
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
            st, i, m = _dd_turn(run, run.tree, run.tree2, run.goal, run.start, k)
        else:
            st, m, i = _dd_turn(run, run.tree2, run.tree, run.start, run.goal, k)
        if st >= 0:
            status = st
            if st == EXACT_SOLUTION:
                joint = i
                join2 = m
            break
    run.ctx[X_GOAL] = run.goal.ctypes.data
    loop_end(run, status, k, joint, join2)


DD_CONNECT = Family(
    "rrt-dd-connect",
    "RRT-Connect with a dynamic domain per node in each tree: a target farther than its "
    "nearest node's domain is rejected (Yershova et al. 2005).",
    loop=dd_loop,
    params=(DD_RADIUS_STEPS, TREE_CAPACITY),
    trees=2,
    max_nodes=max_nodes,
)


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


CONNECT_STOP = Family(
    "rrt-connect-stop",
    "RRT-Connect whose EXTEND stops at the obstacle (the stopping configuration, LaValle "
    "2006) instead of failing.",
    loop=loop,
    params=(TREE_CAPACITY,),
    trees=2,
    max_nodes=max_nodes,
)

DD_CONNECT_STOP = Family(
    "rrt-dd-connect-stop",
    "RRT-Connect with stopping EXTENDs and a dynamic domain per node (Yershova et al. 2005).",
    loop=loop_dd,
    params=(DD_RADIUS_STEPS, TREE_CAPACITY),
    trees=2,
    max_nodes=max_nodes,
)


# ---------------------------------------------------------------- RRT-Blossom in RRT-Connect
#: The 8 directions of the grid's 8-neighbourhood (unit vectors, 0, 45, ..., 315 degrees).
BLOSSOM_DIRS = np.array(
    [[math.cos(a * math.pi / 4), math.sin(a * math.pi / 4)] for a in range(8)], np.float64
)


def _blossom_nodes(params: dict) -> int:
    cap = int(params.get("tree_capacity", 0))
    return cap if cap > 0 else 10 * (int(params["max_iterations"]) + 2)


@njit(**JIT_INLINE)
def _blossom_turn(run, ta, tb, ga, gb, k):
    """Iteration `k`: rrt-connect's EXTEND of `ta`, then the blossom of its q_near (one
    `step` in each of BLOSSOM_DIRS, kept when free and not regressing), then CONNECTs of
    `tb` toward every node `ta` gained. Returns (status, node of ta, node of tb)."""
    run.ctx[X_GOAL] = ga.ctypes.data
    slot, outcome = draw_target(run, ta, k)
    if outcome == EXHAUSTED:
        return SAMPLER_EXHAUSTED, -1, -1
    record(run, k, slot, outcome)
    world = run.world
    step = run.fp[L_STEP]
    target = run.target
    src = run.src
    p = world.vecs[0]
    n0 = ta.meta[T_N]
    near = nearest(world, ta, target)
    extend_from(world, ta, near, target, step, ga, src, run.new)
    for r in range(BLOSSOM_DIRS.shape[0]):
        for j in range(2):
            src[j] = ta.nodes[near, j]
            p[j] = src[j] + step * BLOSSOM_DIRS[r, j]
        if nearest(world, ta, p) != near:  # regression: p is nearer another node
            continue
        if not motion_free(world, src, p):
            continue
        if tree_add(ta, near, p, ga) < 0:  # the tree is full
            break
    for i in range(n0, ta.meta[T_N]):
        for j in range(target.shape[0]):
            target[j] = ta.nodes[i, j]
        rc, m = connect(world, tb, target, step, gb, src, run.new)
        if rc == REACHED:
            return EXACT_SOLUTION, i, m
    return -1, -1, -1


@njit(**JIT_NORC)
def blossom_loop(run):
    """rrt-connect's loop with RRT-Blossom's expansion of each q_near."""
    tree_root(run.tree, run.start, run.goal)
    tree_root(run.tree2, run.goal, run.start)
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
            st, i, m = _blossom_turn(run, run.tree, run.tree2, run.goal, run.start, k)
        else:
            st, m, i = _blossom_turn(run, run.tree2, run.tree, run.start, run.goal, k)
        if st >= 0:
            status = st
            if st == EXACT_SOLUTION:
                joint = i
                join2 = m
            break
    run.ctx[X_GOAL] = run.goal.ctypes.data
    loop_end(run, status, k, joint, join2)


BLOSSOM_CONNECT = Family(
    "rrt-blossom-connect",
    "RRT-Connect whose q_near also blossoms: one step in each of 8 directions, kept when "
    "free and not regressing (Kalisiak and van de Panne 2006); grid maps (2-D) only.",
    loop=blossom_loop,
    params=(TREE_CAPACITY,),
    trees=2,
    max_nodes=_blossom_nodes,
)
