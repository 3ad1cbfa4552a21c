"""bridge: the bridge test (Hsu, Jiang, Reif, Sun, "The bridge test for sampling narrow
passages with probabilistic roadmap planners", ICRA 2003). Draw q1 uniformly in the
bounds; it must be infeasible. Draw q2 ~ N(q1, bridge_sigma^2 I); it must be infeasible
too (outside the space counts as infeasible). When the midpoint of q1 and q2 is free it
is the target: a free point between two obstacle points, which is what a narrow passage
looks like. Up to `bridge_attempts` pairs are tried; then the miss is counted and the
target is uniform. Every point probed is a counted point check; each pair tried counts
in ``special_tried``."""

from __future__ import annotations

from .._config import JIT_RECORD
from .._jit import njit
from .._kernels.world import (
    gaussian_partner,
    point_free,
    sampler_args,
    uniform_in_bounds,
    wrap_coord,
    wrap_delta,
)
from ..codes import C_SPECIAL_ACCEPTED, C_SPECIAL_MISSED, C_SPECIAL_TRIED, FALLBACK
from ..params import Param, param_slots
from .base import Sampler

BRIDGE_SIGMA = Param(
    "bridge_sigma",
    20.0,
    float,
    "sigma (Hsu et al.)",
    "Standard deviation of q2 around q1 in the bridge test (map units), per axis. "
    "Measured on the shipped scenarios (docs/SAMPLERS.md).",
    low=0,
    low_open=True,
)
BRIDGE_ATTEMPTS = Param(
    "bridge_attempts",
    1000,
    int,
    "-",
    "Pairs (q1, q2) the bridge test tries before the target is uniform and a miss is counted.",
    low=1,
)
BRIDGE, MISS = 0, 1


#: where the kernel reads each parameter (fp / ip slots, by name)
P = param_slots((BRIDGE_SIGMA, BRIDGE_ATTEMPTS))


@njit(**JIT_RECORD)  # called by its entry alone, and inlined into it
def kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    sigma = fp[P.bridge_sigma]
    d = out.shape[0]
    q1 = world.vecs[0]
    q2 = world.vecs[1]
    counts = world.counts
    for a in range(ip[P.bridge_attempts]):
        counts[C_SPECIAL_TRIED] += 1
        uniform_in_bounds(world, rng, q1)
        if point_free(world, q1):
            continue
        gaussian_partner(world, rng, q1, sigma, q2)
        if point_free(world, q2):
            continue
        per = world.period
        for j in range(d):
            if per.shape[0] != 0 and per[j] > 0.0:  # the midpoint the shortest way round
                t = 0.5 * wrap_delta(q2[j] - q1[j], per[j])
                out[j] = wrap_coord(q1[j] + t, world.lo[j], per[j])
            else:
                out[j] = 0.5 * (q1[j] + q2[j])
        if point_free(world, out):
            counts[C_SPECIAL_ACCEPTED] += 1
            info[0] = a + 1
            return BRIDGE
    counts[C_SPECIAL_MISSED] += 1
    info[0] = ip[P.bridge_attempts]
    return FALLBACK + MISS


def entry(ctx):  # compiled as a disk-cached cfunc when a planner first uses it
    k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info = sampler_args(ctx)
    return kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info)


SAMPLER = Sampler(
    "bridge",
    kernel,
    "The bridge test: the free midpoint of two infeasible points, the second Gaussian "
    "around the first (Hsu, Jiang, Reif, Sun 2003).",
    params=(BRIDGE_SIGMA, BRIDGE_ATTEMPTS),
    outcomes=("bridge", "bridge_miss"),
    entry=entry,
    module=__name__,
)
