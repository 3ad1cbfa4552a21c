"""rrt-connect: two trees, one from the start and one from the goal, grown toward each
other (Kuffner and LaValle 2000, "RRT-Connect"; MSL's RRTConCon).

``run.tree`` is rooted at x_start, ``run.tree2`` at x_goal. Each iteration k = 1..K:

1. draw a target from the schedule for tree A (the tree whose turn it is);
2. EXTEND tree A toward it (one step, from its nearest node);
3. if a node q_new was added, CONNECT tree B toward q_new: EXTEND from B's node nearest
   q_new again and again until q_new is reached or B is trapped;
4. success when CONNECT reaches q_new (a node of B already on q_new counts); else swap
   A and B.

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

from dataclasses import dataclass

from numba import njit

from .._config import JIT_INNER, JIT_RECORD
from .._kernels.run import (
    L_STEP,
    STOP_NONE,
    budget_stop,
    record,
    stop_status,
    two_tree_begin,
    two_tree_end,
)
from .._kernels.schedule import draw_target
from .._kernels.tree import connect, extend
from .._kernels.world import (
    LK_CONNECT,
    LK_EXTEND,
    LK_NEAREST,
    LK_NN_INSERT,
    LK_NN_WRAPPED,
    LK_TWO_BEGIN,
    X_GOAL,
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
    _, i = extend(run.world, ta, run.target, step, ga, run.src, run.new)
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
    tree, ``run.out[O_JOIN]`` in tree2). Odd iterations extend the start tree."""
    status, joint, join2 = two_tree_begin(run)
    k = 0
    while joint < 0:
        why = budget_stop(run, k)
        if why != STOP_NONE:
            status = stop_status(why)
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
    two_tree_end(run, status, k, joint, join2)


FAMILY = Family(
    "rrt-connect",
    "Two trees, from start and goal: EXTEND one toward the target, CONNECT the other "
    "toward the new node, swap (Kuffner and LaValle 2000).",
    loop=loop,
    params=(TREE_CAPACITY,),
    trees=2,
    max_nodes=max_nodes,
    module=__name__,
    moves=(LK_NEAREST, LK_EXTEND, LK_CONNECT, LK_TWO_BEGIN, LK_NN_INSERT, LK_NN_WRAPPED),
    goal_regions=False,
)
