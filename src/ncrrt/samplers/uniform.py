"""uniform: RANDOM_STATE (Table 3; SPEC section 2), a uniformly random free configuration:
uniform in the bounds, infeasible draws rejected and counted."""

from __future__ import annotations

from .._config import JIT_RECORD
from .._jit import njit
from .._kernels.world import random_state, sampler_args
from ..codes import EXHAUSTED
from .base import Sampler


@njit(**JIT_RECORD)  # called by its entry alone, and inlined into it
def kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    if random_state(world, rng, out):
        return 0
    return EXHAUSTED


def entry(ctx):  # compiled as a disk-cached cfunc when a planner first uses it
    k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info = sampler_args(ctx)
    return kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info)


SAMPLER = Sampler("uniform", kernel, __doc__.split("\n")[0], entry=entry, module=__name__)
