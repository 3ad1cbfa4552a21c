"""The goal scan: which tree node first lies in a box or predicate goal.

Only runs toward a goal region that is a box (`ncrrt.goals.Box`) or a predicate
(`ncrrt.goals.Predicate`) need it, so it is a numba cfunc compiled (and cached on disk)
the first time such a run asks for its address; the loops call it by that address
(`tree.scan_goal`), and a run toward a point or a disc compiles none of it.
"""

from __future__ import annotations

from numba import carray

from .._config import CFUNC
from .._jit import cfunc
from .callee import SCAN_SIG
from .tree import GOAL_BOX, GOAL_FN, in_goal
from .world import X_LEN, world_from_ctx


def _scan_entry(wctx, nodes_p, i0, n, goal_p, region_p, fn):
    """The first of nodes i0..n-1 that satisfies the goal, or -1. `wctx`: the run's
    world context (`world.fill_world`); `nodes_p`: the tree's nodes (n x d, C order);
    `goal_p`, `region_p`: the goal point and the region (as `tree.in_goal`); `fn`: the
    predicate's address, 0 for a box."""
    world = world_from_ctx(carray(wctx, (X_LEN,)))
    d = world.lo.shape[0]
    nodes = carray(nodes_p, (n, d))
    goal = carray(goal_p, (d,))
    region = carray(region_p, (1 + 2 * d,))
    kind = GOAL_FN if fn != 0 else GOAL_BOX
    for i in range(i0, n):
        if in_goal(world, goal, region, kind, fn, nodes[i]):
            return i
    return -1


_COMPILED: list = []


def scan_address() -> int:
    """The goal scan's address, compiled on first use."""
    if not _COMPILED:
        _COMPILED.append(cfunc(SCAN_SIG, **CFUNC)(_scan_entry))
    return int(_COMPILED[0].address)


__all__ = ["scan_address"]
