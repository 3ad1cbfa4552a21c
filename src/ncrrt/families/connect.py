"""rrt-connect: two trees, one from the start and one from the goal, grown toward each
other (Kuffner and LaValle 2000, "RRT-Connect"; MSL's RRTConCon).

``run.tree`` is rooted at x_start, ``run.tree2`` at x_goal. Each iteration k = 1..K:

1. draw a target from the schedule for tree A (the tree whose turn it is);
2. EXTEND tree A toward it (one step, from its nearest node);
3. if a node q_new was added, CONNECT tree B toward q_new: EXTEND from B's node nearest
   q_new again and again until q_new is reached or B is trapped;
4. success when CONNECT reaches q_new (a node of B already on q_new counts); else swap
   A and B.

The step rule (``min_step`` > 0, off by default): an EXTEND in step 2 that is Trapped is
retried from the same node toward the same target at half the step (of the step or the
distance to the target, whichever is shorter), and half again, while the step is at
least ``min_step``; the first free one adds its node. Where no EXTEND is Trapped the
tree is the one grown without the rule; with ``min_step`` 0 it is always that tree.
It lets a tree leave a pocket or a strip narrower than the step without shrinking the
step everywhere (``ncrrt.defaults`` turns it on, at one cell, for the default).

Goal regions (``goal_tolerance``, `ncrrt.goals.Box`, `Disc`, `Predicate`): the goal tree
is rooted at the region's goal point. The run also succeeds as soon as a node of the
start tree satisfies the goal (checked after every iteration: the node nearest the goal
point for a tolerance or a disc, the first new node by index for a box or a predicate;
the start itself before the first), the path then ending at that node; when the trees
join first, `plan` ends the joined path at its first vertex inside the region. A point
goal runs exactly as without regions.

Tree A is the start tree on odd iterations, the goal tree on even ones. Budgets are
rrt's (`budget_stop` before every iteration): a collision-check budget may be overrun by
the checks of the last iteration's CONNECT.

What the samplers see: when growing a tree, its "goal" is the other tree's root (x_goal
for the start tree, x_start for the goal tree) and ``near_goal`` is the node of the tree
being grown nearest that root, so goal-bias and goal-zoom slots aim each tree at the
other one's root. There is no goal step: CONNECT replaces it. ``start == goal``
succeeds before any iteration with a one-point path (each tree holds its root).

The result: ``nodes``/``parents`` is the start tree, ``nodes2``/``parents2`` the goal
tree; the path runs start ... joint (a node of both trees, kept once) ... goal.

Node capacity: one iteration may add many nodes (CONNECT), so each tree holds
``tree_capacity`` nodes, by default 2 (K + 2) (at most K + 2 + 250,000): each tree is
EXTENDed on every other iteration, so that leaves room for three CONNECT nodes per EXTEND
on average. Measured with the paper's step and K = 1500 on the shipped scenarios (40
seeds each): the fullest tree for its run's length held 1.83 (k + 2) nodes (22 nodes
after k = 10 iterations); the largest held 327 nodes, a ninth of the default 3004. A
larger capacity costs
allocation time on every plan (the index of each tree is allocated for it). A full tree
refuses new nodes: its EXTENDs and CONNECTs are Trapped, and the run goes on to its
budget; raise ``tree_capacity`` then.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._config import JIT_INNER, JIT_RECORD
from .._jit import njit
from .._kernels.pick import I0
from .._kernels.run import (
    L_GOAL_FN,
    L_GOAL_KIND,
    L_GOAL_SCAN,
    L_STEP,
    N_LOOP_F,
    STOP_NONE,
    _stop_status,
    budget_stop,
    draw_target,
    goal_node_in_tree,
    record,
    two_tree_begin,
    two_tree_end,
)
from .._kernels.tree import (
    GOAL_BALL,
    GOAL_POINT,
    T_BEST,
    T_CHECKED,
    T_N,
    connect,
    extend_from,
    nearest,
    scan_goal,
)
from .._kernels.world import (
    LK_CONNECT,
    LK_EXTEND,
    LK_NEAREST,
    LK_NN_INSERT,
    LK_NN_WRAPPED,
    LK_TWO_BEGIN,
    X_GOAL,
    pdist2,
)
from ..codes import EXACT_SOLUTION, EXHAUSTED, REACHED, SAMPLER_EXHAUSTED
from ..params import Param
from .base import Family


@dataclass(frozen=True)
class MaxNodes:
    """A two-tree family's ``max_nodes``: ``tree_capacity`` when set, else `factor`
    (max_iterations + 2) nodes per tree, at most max_iterations + 2 + `most`. (A class,
    not a closure, so a family that uses it pickles to bench workers.)"""

    factor: int
    most: int

    def __call__(self, params: dict) -> int:
        cap = int(params.get("tree_capacity", 0))
        if cap > 0:
            return cap
        k2 = int(params["max_iterations"]) + 2
        return min(self.factor * k2, k2 + self.most)


def tree_capacity(factor: int, most: int, why: str) -> tuple[Param, MaxNodes]:
    """A two-tree family's ``tree_capacity`` parameter and its ``max_nodes`` (`MaxNodes`);
    `why` says what adds several nodes per iteration."""
    param = Param(
        "tree_capacity",
        0,
        int,
        "-",
        f"Nodes each tree can hold ({why} add many per iteration); 0: {factor} "
        f"(max_iterations + 2), at most max_iterations + {most + 2:,}. A full tree stops "
        "growing.",
        lambda v: v == 0 or v >= 2,
        "tree_capacity == 0 or tree_capacity >= 2",
    )
    return param, MaxNodes(factor, most)


TREE_CAPACITY, max_nodes = tree_capacity(2, 250_000, "CONNECT's steps")

#: The step rule of the two-tree families (module docs); read at ``run.fp[N_LOOP_F]``.
MIN_STEP = Param(
    "min_step",
    0.0,
    float,
    "-",
    "Step rule: a Trapped EXTEND is retried from the same node at half the step, and half "
    "again, down to min_step (in the space's units); 0 (the default): no retry.",
    lambda v: v >= 0.0,
    "min_step >= 0",
)


@njit(**JIT_RECORD)
def min_step(run):
    """The step rule's ``min_step`` (``run.fp[N_LOOP_F]``); 0 for a family that runs this
    loop without declaring the parameter."""
    return run.fp[N_LOOP_F] if run.fp.shape[0] > N_LOOP_F else 0.0


@njit(**JIT_RECORD)
def extend_halving(world, tree, near, target, step, min_step, goal, src, new):
    """The step rule after a Trapped EXTEND from node `near` toward `target`: EXTEND
    again at half of min(step, distance to the target), halving while the step is at
    least `min_step`. Returns (index of the node added or -1, the step that added it, or
    `step` when none did)."""
    s = 0.5 * min(step, math.sqrt(pdist2(tree.period, tree.nodes[near], target)))
    while s >= min_step:
        _, i = extend_from(world, tree, near, target, s, goal, src, new)
        if i >= 0:
            return i, s
        s *= 0.5
    return -1, step


@njit(**JIT_RECORD)
def start_tree_in_goal(run):
    """A node of the start tree (``run.tree``) that satisfies a goal region, or -1: for a
    ball, the node nearest the goal point when it is within the tolerance; for a box or
    a predicate, the first node by index among those added since the last call."""
    tree = run.tree
    if run.ip[L_GOAL_KIND] == GOAL_BALL:
        return tree.meta[T_BEST] if tree.fmeta[0] <= run.region[0] else -1
    i0 = tree.meta[T_CHECKED]
    tree.meta[T_CHECKED] = tree.meta[T_N]
    fn = run.ip[L_GOAL_FN]
    return scan_goal(run.world, tree, i0, run.goal, run.region, fn, run.ip[L_GOAL_SCAN])


@njit(**JIT_RECORD)
def two_tree_region_begin(run):
    """`two_tree_begin`, then, for a goal region, the start itself in the region: the
    (status, joint, join2) a two-tree loop starts from (join2 -1: the path ends in the
    start tree)."""
    status, joint, join2 = two_tree_begin(run)
    if joint < 0 and run.ip[L_GOAL_KIND] != GOAL_POINT:
        j = goal_node_in_tree(run, run.tree)
        if j >= 0:
            return EXACT_SOLUTION, j, -1
    return status, joint, join2


@njit(**JIT_RECORD)
def _turn(run, ta, tb, ga, gb, k):
    """Iteration `k` with tree `ta` EXTENDed (its samplers aim at `ga`, the root of `tb`)
    and `tb` CONNECTed toward the new node. Returns (status, node of ta, node of tb):
    EXACT_SOLUTION with the joint, SAMPLER_EXHAUSTED, or -1 to go on. Inlined once: the
    loop picks the trees' roles each iteration, so one copy is compiled rather than one
    per role (benchmarks/bench_cold.py measures what that saves)."""
    run.ctx[X_GOAL] = ga.ctypes.data
    slot, outcome = draw_target(run, ta, k)
    if outcome == EXHAUSTED:
        return SAMPLER_EXHAUSTED, -1, -1
    record(run, k, slot, outcome)
    step = run.fp[L_STEP]
    near = nearest(run.world, ta, run.target)
    _, i = extend_from(run.world, ta, near, run.target, step, ga, run.src, run.new)
    if i < 0 and min_step(run) > 0.0:  # the step rule (module docs)
        i, _ = extend_halving(
            run.world, ta, near, run.target, step, min_step(run), ga, run.src, run.new
        )
    if i >= 0:
        q = run.target  # the target is spent: it now holds q_new, CONNECT's goal
        for j in range(q.shape[0]):
            q[j] = ta.nodes[i, j]
        rc, m = connect(run.world, tb, q, step, gb, run.src, run.new)
        if rc == REACHED:
            return EXACT_SOLUTION, i, m
    return -1, -1, -1


@njit(**JIT_INNER)
def loop(run):
    """Grow ``run.tree`` from ``run.start`` and ``run.tree2`` from ``run.goal`` toward
    each other; report status, iterations and the joint (``run.out[O_GOAL_NODE]`` in
    tree, ``run.out[O_JOIN]`` in tree2; -1 when the start tree reached a goal region).
    Odd iterations extend the start tree."""
    status, joint, join2 = two_tree_region_begin(run)
    region = run.ip[L_GOAL_KIND] != GOAL_POINT
    k = I0  # int64 from the first pass of type inference (`pick.I0`)
    while joint < 0:
        why = budget_stop(run, k)
        if why != STOP_NONE:
            status = _stop_status(why)
            break
        k += 1
        odd = k % 2 == 1  # odd iterations extend the start tree
        ta, tb = (run.tree, run.tree2) if odd else (run.tree2, run.tree)
        ga, gb = (run.goal, run.start) if odd else (run.start, run.goal)
        st, a, b = _turn(run, ta, tb, ga, gb, k)  # one copy of the turn for both roles
        i, m = (a, b) if odd else (b, a)
        if st >= 0:
            status = st
            if st == EXACT_SOLUTION:
                joint = i
                join2 = m
            break
        if region:
            j = start_tree_in_goal(run)
            if j >= 0:
                status = EXACT_SOLUTION
                joint = j
                break
    two_tree_end(run, status, k, joint, join2)


FAMILY = Family(
    "rrt-connect",
    "Two trees, from start and goal: EXTEND one toward the target, CONNECT the other "
    "toward the new node, swap (Kuffner and LaValle 2000).",
    loop=loop,
    params=(TREE_CAPACITY, MIN_STEP),
    trees=2,
    max_nodes=max_nodes,
    module=__name__,
    moves=(
        LK_NEAREST,
        LK_EXTEND,
        LK_CONNECT,
        LK_TWO_BEGIN,
        LK_NN_INSERT,
        LK_NN_WRAPPED,
    ),
)
