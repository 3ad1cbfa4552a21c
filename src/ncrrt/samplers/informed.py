"""informed: Informed RRT*'s draw (Gammell, Srinivasa and Barfoot, "Informed RRT*: Optimal
sampling-based path planning focused via direct sampling of an admissible ellipsoidal
heuristic", IROS 2014). Once the run has a solution of cost c, only points x with
|x_start - x| + |x - x_goal| <= c can lie on a better path: the prolate hyperspheroid
with foci x_start and x_goal and transverse diameter c. Targets are then drawn uniformly
in that set intersected with the space (and free: infeasible draws are rejected and
counted, as RANDOM_STATE does); before the first solution, uniformly in the space.

How: with r1 = c / 2 and r2 = sqrt(c^2 - c_min^2) / 2 (c_min = |x_start - x_goal|), a
point z uniform in the unit ball is mapped to centre + r1 (z . a) a + r2 (z - (z . a) a),
a = the unit vector from start to goal (the paper's rotation C and scaling L, without
forming C: z's distribution does not change under rotation). A draw outside the bounds is
rejected. When the spheroid's volume is at least the box's (early on, c large) the
draw is instead uniform in the box, rejected outside the spheroid, as OMPL's
PathLengthDirectInfSampler does; both are uniform in the intersection. After
`informed_attempts` rejected draws the target is uniform (outcome informed_miss).

c is the family's best cost (`ncrrt.kernels.best_cost`; rrt-star publishes it) plus the
goal slack (`goal_slack`): the tolerance of a ball goal, the farthest point of a box
goal, unbounded (so uniform targets) for a predicate goal, so every point of a better
path stays inside. Under a family that keeps no best cost the draw is uniform.

Wrapped (circular) axes: the distances are the shortest way round, so the informed set
is not one ellipsoid of the coordinates (it is the union of the ellipsoids of the foci's
images). There the draw is always uniform in the box, rejected where
dist(x_start, x) + dist(x, x_goal) > c in the wrapped metric: still exactly uniform in
the informed set, never outside it; it costs more rejections as c shrinks (bounded by
`informed_attempts`). No tree pruning: this is Informed RRT*'s sampling, with RRT*'s
tree kept whole (OMPL's InformedRRTstar also prunes)."""

from __future__ import annotations

import math

import numpy as np

from .._config import JIT_NORC
from .._jit import njit
from .._kernels.rng import _next_double, next_normal
from .._kernels.world import (
    best_cost,
    goal_slack,
    pdist2,
    point_free,
    random_state,
    sampler_args,
    uniform_in_bounds,
)
from ..codes import C_SAMPLES_DRAWN, C_SAMPLES_REJECTED, EXHAUSTED
from ..families.rrt_star import unit_ball
from ..limits import MAX_ATTEMPTS
from ..params import Param
from .base import Sampler

INFORMED_ATTEMPTS = Param(
    "informed_attempts",
    1000,
    int,
    "-",
    "Rejected draws in the informed set (outside the space, infeasible, or outside the "
    "set on wrapped axes) before the target is uniform.",
    lambda v: 1 <= v <= MAX_ATTEMPTS,
    f"1 <= informed_attempts <= {MAX_ATTEMPTS:_}",
)
INFORMED, UNIFORM, MISS = 0, 1, 2


@njit(**JIT_NORC)
def unit_ball_point(rng, z):
    """A point uniform in the unit ball into `z` (d normal draws for the direction, then
    a uniform draw u for the radius u^(1/d))."""
    d = z.shape[0]
    s = 0.0
    while s == 0.0:
        s = 0.0
        for j in range(d):
            z[j] = next_normal(rng)
            s += z[j] * z[j]
    f = math.pow(_next_double(rng), 1.0 / d) / math.sqrt(s)
    for j in range(d):
        z[j] = z[j] * f


@njit(**JIT_NORC, forceinline=True)  # inlined into its entry; the tests call it too
def kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    c = best_cost(world) + goal_slack(world)
    if not c < np.inf:  # no solution yet (or an unbounded goal): RANDOM_STATE
        return UNIFORM if random_state(world, rng, out) else EXHAUSTED
    per = world.period
    d = goal.shape[0]
    start = nodes[0]  # the root of the tree
    c_min = math.sqrt(pdist2(per, start, goal))
    if not c > c_min:  # the straight line: nothing shorter exists
        return MISS if random_state(world, rng, out) else EXHAUSTED
    lo = world.lo
    hi = world.hi
    counts = world.counts
    r1 = 0.5 * c
    r2 = 0.5 * math.sqrt(c * c - c_min * c_min)
    box = per.shape[0] != 0
    if not box:
        v_box = 1.0
        for j in range(d):
            v_box *= hi[j] - lo[j]
        box = unit_ball(d) * r1 * r2 ** (d - 1) >= v_box
    info[1] = 1 if box else 0
    z = world.vecs[0]
    for attempt in range(ip[0]):
        counts[C_SAMPLES_DRAWN] += 1
        if box:
            uniform_in_bounds(world, rng, out)
            h = math.sqrt(pdist2(per, start, out)) + math.sqrt(pdist2(per, out, goal))
            inside = h <= c
        else:
            unit_ball_point(rng, z)
            t = 0.0
            if c_min > 0.0:
                for j in range(d):
                    t += z[j] * ((goal[j] - start[j]) / c_min)
            inside = True
            for j in range(d):
                a = (goal[j] - start[j]) / c_min if c_min > 0.0 else 0.0
                out[j] = 0.5 * (start[j] + goal[j]) + r1 * t * a + r2 * (z[j] - t * a)
                if not (out[j] >= lo[j] and out[j] <= hi[j]):
                    inside = False
        if inside and point_free(world, out):
            info[0] = attempt
            return INFORMED
        counts[C_SAMPLES_REJECTED] += 1
    info[0] = ip[0]
    return MISS if random_state(world, rng, out) else EXHAUSTED


def entry(ctx):  # compiled as a disk-cached cfunc when a planner first uses it
    k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info = sampler_args(ctx)
    return kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info)


SAMPLER = Sampler(
    "informed",
    kernel,
    "Informed RRT* (Gammell et al. 2014): uniform in the prolate hyperspheroid of the "
    "best cost once a solution exists, else uniform.",
    params=(INFORMED_ATTEMPTS,),
    outcomes=("informed", "uniform", "informed_miss"),
    entry=entry,
    module=__name__,
)
