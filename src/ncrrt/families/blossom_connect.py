"""rrt-blossom-connect: RRT-Connect whose EXTENDed node also blossoms (RRT-Blossom,
Kalisiak and van de Panne 2006: a chosen node is expanded in every direction the robot
can move, keeping only the new nodes that do not regress, a local flood fill inside
the RRT).

``run.tree`` is rooted at x_start, ``run.tree2`` at x_goal (as in rrt-connect,
``families/connect.py``). Each iteration k = 1..K, for tree A (the start tree on odd
iterations, the goal tree on even ones) and the other tree B:

1. draw one target from the schedule for tree A (its samplers aim at B's root);
2. q_near = A's node nearest the target; EXTEND from q_near toward the target exactly
   as rrt-connect does (one ``step``, all or nothing);
3. the blossom of q_near: one motion of length ``step`` from q_near along each
   direction of the d-dimensional grid neighbourhood (the 3^d - 1 vectors with
   components in {-1, 0, 1}, normalised, in base-3 order: component j of direction r
   is (r // 3^j) % 3 - 1; 8 directions in 2-D) when d <= 3, else along the 2d axis
   directions (+e_0, -e_0, +e_1, ...). A direction's point is skipped when it leaves
   the bounds on an axis that does not wrap (wrapped axes are brought into range), when
   its nearest tree node is not q_near (it would regress into the tree: Kalisiak and
   van de Panne's test), or when the motion is not free; otherwise it is added;
4. tree B CONNECTs toward every node A gained in steps 2-3, in order; success when one
   CONNECT reaches its node (the path joins there); else swap A and B.

The step rule (``min_step`` > 0, off by default) and goal regions are rrt-connect's
(``families/connect.py``): a Trapped EXTEND in step 2 is retried at half the step down
to ``min_step`` (the blossom keeps the full step); a goal region ends the run as soon as
a start-tree node satisfies it.

What an iteration counts is rrt-connect's: one target draw (the blossom and the
CONNECTs are part of that iteration, as CONNECT's many steps are in rrt-connect). An
iteration does more work: up to 3^d - 1 more nearest-node queries and motion checks.

Arguments (beyond the common ones): ``tree_capacity``, the nodes each tree can hold;
0 (the default) gives 10 (K + 2), at most K + 2 + 2,000,000 (one EXTEND, eight blossom
nodes and CONNECTs per iteration). A full tree refuses new nodes.

Measured on 18 ROS and MovingAI maps (benchmarks/bench_maps.py, K = 5000, 50 queries per
map; the README's table): 95% or more on 16 of them, where rrt-connect reaches 95% on
14; not on a perfect maze with 1-cell corridors (66%) and on 15-cell rooms joined by
1-cell doors (86%). On 10 fresh maps, run once, 95% on 4 of them. In one second
(iterations open) on 57 maps, rrt-connect solved 1489 of 1710 queries, this planner
1473 (benchmarks/bench_defaults.py).
"""

from __future__ import annotations

import math

from .._config import JIT_INNER, JIT_RECORD
from .._jit import njit
from .._kernels.pick import I0, YES
from .._kernels.run import (
    L_GOAL_KIND,
    L_STEP,
    STOP_NONE,
    _stop_status,
    budget_stop,
    draw_target,
    record,
    two_tree_end,
)
from .._kernels.tree import GOAL_POINT, T_N, connect, extend_from, nearest, tree_add
from .._kernels.world import (
    LK_CONNECT,
    LK_EXTEND,
    LK_NEAREST,
    LK_NN_INSERT,
    LK_NN_WRAPPED,
    LK_TREE_ADD,
    LK_TWO_BEGIN,
    X_GOAL,
    motion_free,
    wrap_point,
)
from ..codes import EXACT_SOLUTION, EXHAUSTED, REACHED, SAMPLER_EXHAUSTED
from .base import Family
from .connect import (
    MIN_STEP,
    extend_halving,
    min_step,
    start_tree_in_goal,
    tree_capacity,
    two_tree_region_begin,
)

TREE_CAPACITY, max_nodes = tree_capacity(10, 2_000_000, "a blossom and CONNECT")


@njit(**JIT_RECORD)
def _blossom(world, tree, near, step, goal, src, p, u):
    """Step 3 of the module docs: the blossom of node `near` into `tree`. `src`, `p` and
    `u` are d-vector scratch."""
    d = p.shape[0]
    per = world.period
    cube = d <= 3
    n = 3**d if cube else 2 * d
    for r in range(n):
        norm2 = 0.0
        if cube:
            code = r
            for j in range(d):
                u[j] = float(code % 3 - 1)
                code //= 3
                norm2 += u[j] * u[j]
            if norm2 == 0.0:
                continue
        else:
            for j in range(d):
                u[j] = 0.0
            u[r // 2] = 1.0 if r % 2 == 0 else -1.0
            norm2 = 1.0
        f = step / math.sqrt(norm2)
        inside = YES  # a bool from the first pass (`pick.YES`)
        for j in range(d):
            src[j] = tree.nodes[near, j]
            p[j] = src[j] + f * u[j]
            if (per.shape[0] == 0 or per[j] <= 0.0) and (p[j] < world.lo[j] or p[j] > world.hi[j]):
                inside = False
        if not inside:
            continue
        wrap_point(world, p)
        if nearest(world, tree, p) != near:  # it would regress into the tree
            continue
        if not motion_free(world, src, p):
            continue
        if tree_add(tree, near, p, goal) < 0:  # the tree is full
            return


@njit(**JIT_RECORD)
def _turn(run, ta, tb, ga, gb, k):
    """Iteration `k` for tree `ta` (its samplers aim at `ga`, the root of `tb`): steps
    1-4 of the module docs. Returns (status, node of ta, node of tb): EXACT_SOLUTION with
    the joint, SAMPLER_EXHAUSTED, or -1 to go on. Inlined once (as rrt-connect's)."""
    run.ctx[X_GOAL] = ga.ctypes.data
    slot, outcome = draw_target(run, ta, k)
    if outcome == EXHAUSTED:
        return SAMPLER_EXHAUSTED, -1, -1
    record(run, k, slot, outcome)
    world = run.world
    step = run.fp[L_STEP]
    target = run.target
    n0 = ta.meta[T_N]
    near = nearest(world, ta, target)
    _, i = extend_from(world, ta, near, target, step, ga, run.src, run.new)
    if i < 0 and min_step(run) > 0.0:  # the step rule (families/connect.py)
        extend_halving(world, ta, near, target, step, min_step(run), ga, run.src, run.new)
    _blossom(world, ta, near, step, ga, run.src, world.vecs[0], world.vecs[1])
    for i in range(n0, ta.meta[T_N]):
        for j in range(target.shape[0]):  # the target is spent: it holds A's new node
            target[j] = ta.nodes[i, j]
        rc, m = connect(world, tb, target, step, gb, run.src, run.new)
        if rc == REACHED:
            return EXACT_SOLUTION, i, m
    return -1, -1, -1


@njit(**JIT_INNER)
def loop(run):
    """Grow ``run.tree`` from ``run.start`` and ``run.tree2`` from ``run.goal`` toward
    each other, blossoming each EXTENDed node; report as rrt-connect's loop does."""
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
    "rrt-blossom-connect",
    "RRT-Connect whose EXTENDed node also blossoms: one step along each grid-neighbourhood "
    "direction, kept when free and not regressing (Kalisiak and van de Panne 2006).",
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
        LK_TREE_ADD,
        LK_NN_INSERT,
        LK_NN_WRAPPED,
    ),
)
