"""obstacle-based: OMPL's ObstacleBasedValidStateSampler (after Amato et al., OBPRM,
WAFR 1998), read from OMPL's documentation and source: draw uniform points in the bounds
until one is infeasible (at most `obstacle_attempts`), then uniform points until one is
free (at most `obstacle_attempts` again), then walk the segment from the free point
toward the infeasible one and return the last free point before the first infeasible
one. The walk checks the points at j / n of the segment, j = 1..n-1, with
n = ceil(length / (obstacle_resolution * extent)) and extent the diagonal of the bounds,
as OMPL's discrete motion validator does with its longest valid segment fraction (0.01
by default). When either search runs out, the miss is counted and the target is
uniform. Every point probed is a counted point check; each uniform draw counts in
``special_tried``."""

from __future__ import annotations

import math

from .._config import JIT_RECORD
from .._jit import njit
from .._kernels.pick import I0
from .._kernels.world import (
    dist2,
    lerp,
    point_free,
    sampler_args,
    uniform_in_bounds,
)
from ..codes import C_SPECIAL_ACCEPTED, C_SPECIAL_MISSED, C_SPECIAL_TRIED, FALLBACK
from ..params import Param, param_slots
from .base import Sampler

OBSTACLE_ATTEMPTS = Param(
    "obstacle_attempts",
    100,
    int,
    "-",
    "Uniform draws for each of the two searches (an infeasible point, then a free one); "
    "OMPL's default number of attempts is 100.",
    low=1,
)
OBSTACLE_RESOLUTION = Param(
    "obstacle_resolution",
    0.01,
    float,
    "-",
    "Spacing of the walk from the free point toward the infeasible one, as a fraction of "
    "the diagonal of the bounds (OMPL's longest valid segment fraction, default 0.01).",
    low=0.0,
    low_open=True,
    high=1.0,
)
OBSTACLE, MISS = 0, 1


#: where the kernel reads each parameter (fp / ip slots, by name)
P = param_slots((OBSTACLE_ATTEMPTS, OBSTACLE_RESOLUTION))


@njit(**JIT_RECORD)  # called by its entry alone, and inlined into it
def kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    d = out.shape[0]
    bad = world.vecs[0]
    good = world.vecs[1]
    counts = world.counts
    attempts = ip[P.obstacle_attempts]
    found = False
    for _ in range(attempts):
        counts[C_SPECIAL_TRIED] += 1
        uniform_in_bounds(world, rng, bad)
        if not point_free(world, bad):
            found = True
            break
    if found:
        found = False
        for _ in range(attempts):
            counts[C_SPECIAL_TRIED] += 1
            uniform_in_bounds(world, rng, good)
            if point_free(world, good):
                found = True
                break
    if not found:
        counts[C_SPECIAL_MISSED] += 1
        return FALLBACK + MISS
    ext = 0.0
    for j in range(d):
        t = world.hi[j] - world.lo[j]
        ext += t * t
    length = dist2(world, bad, good)  # the shortest way round on wrapped axes
    n = int(math.ceil(math.sqrt(length) / (fp[P.obstacle_resolution] * math.sqrt(ext))))
    for j in range(d):
        out[j] = good[j]
    last = I0  # int64 from the first pass of type inference (`pick.I0`)
    p = world.vecs[2]
    for i in range(1, n):
        lerp(world, good, bad, i / n, p)
        if not point_free(world, p):
            break
        last = i
        for j in range(d):
            out[j] = p[j]
    counts[C_SPECIAL_ACCEPTED] += 1
    info[0] = last
    info[1] = n
    return OBSTACLE


def entry(ctx):  # compiled as a disk-cached cfunc when a planner first uses it
    k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info = sampler_args(ctx)
    return kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info)


SAMPLER = Sampler(
    "obstacle-based",
    kernel,
    "Obstacle-based sampling: the last free point on the segment from a free point "
    "toward an infeasible one (OMPL's ObstacleBasedValidStateSampler; Amato et al. 1998).",
    params=(OBSTACLE_ATTEMPTS, OBSTACLE_RESOLUTION),
    outcomes=("obstacle", "obstacle_miss"),
    entry=entry,
    module=__name__,
)
