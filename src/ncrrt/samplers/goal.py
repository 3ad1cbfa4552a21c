"""goal: the target is x_goal itself (RRTGoalBias, SPEC section 3)."""

from __future__ import annotations

from .._config import JIT_RECORD
from .._jit import njit
from .._kernels.world import sampler_args
from .base import Sampler


@njit(**JIT_RECORD)  # called by its entry alone, and inlined into it
def kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    for j in range(goal.shape[0]):
        out[j] = goal[j]
    return 0


def entry(ctx):  # compiled as a disk-cached cfunc when a planner first uses it
    k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info = sampler_args(ctx)
    return kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info)


SAMPLER = Sampler("goal", kernel, __doc__.split("\n")[0], entry=entry, module=__name__)
