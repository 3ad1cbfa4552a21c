"""gaussian: Gaussian sampling (Boor, Overmars, van der Stappen, "The Gaussian sampling
strategy for probabilistic roadmap planners", ICRA 1999). Draw q1 uniformly in the
bounds and q2 ~ N(q1, gaussian_sigma^2 I); when exactly one of the pair is free (outside
the space counts as infeasible), that one is the target: a free point near an obstacle
boundary. Up to `gaussian_attempts` pairs are tried; then the miss is counted and the
target is uniform. Both points of every pair are counted point checks; each pair
counts in ``special_tried``."""

from __future__ import annotations

from .._config import JIT_RECORD
from .._jit import njit
from .._kernels.world import gaussian_partner, point_free, sampler_args, uniform_in_bounds
from ..codes import C_SPECIAL_ACCEPTED, C_SPECIAL_MISSED, C_SPECIAL_TRIED, FALLBACK
from ..params import Param, param_slots
from .base import Sampler

GAUSSIAN_SIGMA = Param(
    "gaussian_sigma",
    10.0,
    float,
    "sigma (Boor et al.)",
    "Standard deviation of q2 around q1 in Gaussian sampling (map units), per axis. "
    "Measured on the shipped scenarios (docs/SAMPLERS.md).",
    low=0,
    low_open=True,
)
GAUSSIAN_ATTEMPTS = Param(
    "gaussian_attempts",
    1000,
    int,
    "-",
    "Pairs (q1, q2) Gaussian sampling tries before the target is uniform and a miss is counted.",
    low=1,
)
GAUSSIAN, MISS = 0, 1


#: where the kernel reads each parameter (fp / ip slots, by name)
P = param_slots((GAUSSIAN_SIGMA, GAUSSIAN_ATTEMPTS))


@njit(**JIT_RECORD)  # called by its entry alone, and inlined into it
def kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    sigma = fp[P.gaussian_sigma]
    d = out.shape[0]
    q1 = world.vecs[0]
    q2 = world.vecs[1]
    counts = world.counts
    for a in range(ip[P.gaussian_attempts]):
        counts[C_SPECIAL_TRIED] += 1
        uniform_in_bounds(world, rng, q1)
        gaussian_partner(world, rng, q1, sigma, q2)
        f1 = point_free(world, q1)
        f2 = point_free(world, q2)
        if f1 != f2:
            src = q1 if f1 else q2
            for j in range(d):
                out[j] = src[j]
            counts[C_SPECIAL_ACCEPTED] += 1
            info[0] = a + 1
            info[1] = 1 if f1 else 2
            return GAUSSIAN
    counts[C_SPECIAL_MISSED] += 1
    info[0] = ip[P.gaussian_attempts]
    return FALLBACK + MISS


def entry(ctx):  # compiled as a disk-cached cfunc when a planner first uses it
    k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info = sampler_args(ctx)
    return kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info)


SAMPLER = Sampler(
    "gaussian",
    kernel,
    "Gaussian sampling: of a uniform point and a Gaussian partner, the free one when "
    "exactly one is free (Boor, Overmars, van der Stappen 1999).",
    params=(GAUSSIAN_SIGMA, GAUSSIAN_ATTEMPTS),
    outcomes=("gaussian", "gaussian_miss"),
    entry=entry,
    module=__name__,
)
