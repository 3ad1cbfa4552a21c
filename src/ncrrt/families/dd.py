"""rrt-dd: dynamic-domain RRT (Yershova, Jaillet, Simeon and LaValle 2005).

The rrt loop with a sampling domain per node. Each node q has a radius r(q), infinite
when it is added (``tree.val`` holds r(q) squared). Each iteration k = 1..K draws a target from the
schedule and finds its nearest node q_near; when the target is farther than r(q_near)
it is rejected: the iteration counts, nothing is extended, and the ``dd_rejected``
counter goes up. Otherwise EXTEND runs from q_near, and when it adds no node (the motion
is blocked) r(q_near) becomes R = ``dd_radius_steps`` x step. The goal step then runs as
in rrt; it neither reads nor sets radii (it is not a sampled extension).

So nodes that have hit an obstacle stop pulling far-away targets (the Voronoi bias
toward walls), while nodes at the frontier of free space keep an unbounded domain.

The default R = 8 steps was measured with ``python benchmarks/records/sweep_dd.py --seeds 200
--values 4,6,8,12`` (and ``--seeds 100`` over 1, 2, 4, 8, 16) on the shipped scenarios
at the paper's step and K = 1500: at R = 8 success is within 0.01 of rrt-basic's or
above on all four, and the median plan time no higher; R <= 2 loses success on
scenario 4 (0.74-0.83 against 0.93) and R >= 12 hardly differs from rrt-basic on maps of
this size (a few hundred pixels). On these maps dynamic domains change little, and on
scenario 3 they lower the short-route fraction (0.00-0.01 against 0.09).
"""

from __future__ import annotations

from .._config import JIT_INNER
from .._jit import njit
from .._kernels.pick import I0
from .._kernels.run import (
    L_STEP,
    loop_begin,
    loop_end,
    next_target,
    reach_goal,
)
from .._kernels.tree import T_N, extend_from, nearest
from .._kernels.world import (
    LK_EXTEND,
    LK_LOOP_BEGIN,
    LK_NEAREST,
    LK_NN_INSERT,
    LK_NN_WRAPPED,
    pdist2,
)
from ..codes import C_DD_REJECTED, EXACT_SOLUTION
from ..params import Param
from .base import Family, loop_slots

DD_RADIUS_STEPS = Param(
    "dd_radius_steps",
    8.0,
    float,
    "R / epsilon",
    "Dynamic-domain radius R as a multiple of step: a node whose EXTEND was blocked only "
    "takes targets within R of it (Yershova et al. 2005).",
    low=0,
    low_open=True,
)


#: where the kernel reads each parameter (fp / ip slots, by name)
P = loop_slots((DD_RADIUS_STEPS,))


@njit(**JIT_INNER)
def loop(run):
    """Grow ``run.tree`` from ``run.start`` with dynamic domains; report in ``run.out``.
    Reads R / step at ``run.fp[P.dd_radius_steps]``; per-node radii live in ``run.tree.val``."""
    world = run.world
    tree = run.tree
    goal = run.goal
    step = run.fp[L_STEP]
    big_r = run.fp[P.dd_radius_steps] * step
    r2 = tree.val  # squared radius of each node's domain (inf: unbounded)
    inf = float("inf")
    cap = tree.nodes.shape[0]
    status, goal_node = loop_begin(run, tree)  # start == goal, or the start in the region
    r2[0] = inf
    k = I0  # int64 from the first pass of type inference (`pick.I0`)
    target = run.target
    while goal_node < 0:
        k, stop = next_target(run, tree, k)
        if stop >= 0:
            status = stop
            break
        near = nearest(world, tree, target)
        dd = pdist2(tree.period, tree.nodes[near], target)
        if dd > r2[near]:
            world.counts[C_DD_REJECTED] += 1
        else:
            _, i = extend_from(world, tree, near, target, step, goal, run.src, run.new)
            if i >= 0:
                r2[i] = inf
            else:
                r2[near] = big_r * big_r
        n0 = tree.meta[T_N]
        goal_node = reach_goal(run, tree)
        if tree.meta[T_N] > n0:
            r2[n0] = inf
        if goal_node >= 0:
            status = EXACT_SOLUTION
        elif tree.meta[T_N] + 2 > cap:  # cannot happen with cap = K + 2; guard anyway
            break
    loop_end(run, status, k, goal_node, -1)


FAMILY = Family(
    "rrt-dd",
    "One tree from the start; a target farther than its nearest node's dynamic domain "
    "is rejected (Yershova et al. 2005); a goal step after every EXTEND.",
    loop=loop,
    params=(DD_RADIUS_STEPS,),
    module=__name__,
    moves=(LK_NEAREST, LK_EXTEND, LK_LOOP_BEGIN, LK_NN_INSERT, LK_NN_WRAPPED),
)
