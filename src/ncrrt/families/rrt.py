"""rrt: one tree from the start (Tables 1 and 4; SPEC section 2).

Each iteration k = 1..K draws one target from the schedule, EXTENDs the tree toward it,
then runs the goal step: when the node nearest x_goal is within `step`, EXTEND toward
x_goal; success on Reached, or as soon as any node lies on x_goal.
"""

from __future__ import annotations

from .._config import JIT_INNER
from .._jit import njit
from .._kernels.pick import I0, NO, pick
from .._kernels.run import (
    L_STEP,
    loop_begin,
    loop_end,
    next_target,
    reach_goal_check,
)
from .._kernels.tree import T_BEST, T_N, extend_from, nearest
from .._kernels.world import LK_EXTEND, LK_LOOP_BEGIN, LK_NEAREST, LK_NN_INSERT, LK_NN_WRAPPED
from ..codes import EXACT_SOLUTION, REACHED
from .base import Family


@njit(**JIT_INNER)
def loop(run):
    """Grow ``run.tree`` from ``run.start``; report in ``run.out``."""
    world = run.world
    tree = run.tree
    goal = run.goal
    step = run.fp[L_STEP]
    cap = tree.nodes.shape[0]
    status, goal_node = loop_begin(run, tree)  # start == goal, or the start in the region
    k = I0  # int64 from the first pass of type inference (`pick.I0`)
    while goal_node < 0:
        k, stop = next_target(run, tree, k)
        if stop >= 0:
            status = stop
            break
        # EXTEND toward the target, then the goal step (`reach_goal`), whose EXTEND
        # toward x_goal runs at the same call site: one compiled copy of EXTEND
        target = run.target
        near = nearest(world, tree, target)
        goal_phase = NO  # a bool from the first pass (`pick.NO`)
        while True:
            rc, i = extend_from(world, tree, near, target, step, goal, run.src, run.new)
            if goal_phase:
                goal_node = pick(rc == REACHED, i, -1)
                break
            goal_node, goal_phase = reach_goal_check(run, tree)
            if not goal_phase:
                break
            near = tree.meta[T_BEST]
            target = goal
        if goal_node >= 0:
            status = EXACT_SOLUTION
        elif tree.meta[T_N] + 2 > cap:  # cannot happen with cap = K + 2; guard anyway
            break
    loop_end(run, status, k, goal_node, -1)


FAMILY = Family(
    "rrt",
    "One tree grown from the start; a goal step after every EXTEND (the paper's loop).",
    loop=loop,
    module=__name__,
    moves=(LK_NEAREST, LK_EXTEND, LK_LOOP_BEGIN, LK_NN_INSERT, LK_NN_WRAPPED),
    resumable=True,
)
