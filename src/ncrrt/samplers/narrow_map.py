"""narrow-map: narrow targets drawn directly from the exact narrowness map (grid maps):
a uniform point of a uniformly drawn free cell whose radius-`radius` disc is more than
`sigma` infeasible. This is the cluster test's limit for an infinitely large cluster,
computed once per map (`GridMap.narrow_cells`), and costs no more than a uniform draw.
When the map has no narrow cell the miss is counted and the target is uniform."""

from __future__ import annotations

from .._config import JIT_RECORD
from .._jit import njit
from .._kernels.world import sampler_args, uniform_in_cells
from ..codes import C_NARROW_ACCEPTED, C_NARROW_MISSED, FALLBACK
from ..errors import InputError
from .base import Sampler
from .narrow_cluster import RADIUS, SIGMA

NARROW, MISS = 0, 1


@njit(**JIT_RECORD)  # called by its entry alone, and inlined into it
def kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    if data.shape[0] == 0:
        world.counts[C_NARROW_MISSED] += 1
        return FALLBACK + MISS
    uniform_in_cells(world, data, rng, out)
    world.counts[C_NARROW_ACCEPTED] += 1
    return NARROW


def entry(ctx):  # compiled as a disk-cached cfunc when a planner first uses it
    k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info = sampler_args(ctx)
    return kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info)


def prepare(space, params):
    from ..maps import GridMap

    if not isinstance(space, GridMap):
        raise InputError("narrow_test='map' needs a grid map; use 'cluster' for spaces")
    return space.narrow_cells(params["radius"], params["sigma"])


SAMPLER = Sampler(
    "narrow-map",
    kernel,
    "Narrow targets from the exact narrowness map of a grid (the cluster test's limit).",
    params=(RADIUS, SIGMA),
    outcomes=("narrow", "narrow_miss"),
    prepare=prepare,
    entry=entry,
    module=__name__,
)
