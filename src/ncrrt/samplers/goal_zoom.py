"""goal-zoom: RRTGoalZoom's biased draw (SPEC section 3), uniform in the box centred at
x_goal whose half-width is the largest per-axis distance from x_goal to the tree node
nearest it, so the box shrinks as the tree approaches (after LaValle's Motion Strategy
Library). Draws outside the space or infeasible are redrawn up to `zoom_attempts` times,
then the target is uniform. With probability `zoom_goal_prob` the target is x_goal.

On a circular axis the distance is taken the shortest way round and a draw past the
axis's end wraps into range (the box is an arc around x_goal), so it is never rejected
for lying outside."""

from __future__ import annotations

from .._config import JIT_NORC, JIT_RECORD
from .._jit import njit
from .._kernels.pick import YES
from .._kernels.rng import _next_double
from .._kernels.world import point_free, sampler_args, wrap_coord, wrap_delta
from ..codes import C_SAMPLES_DRAWN, C_SAMPLES_REJECTED, C_ZOOM_REDRAWS, FALLBACK
from ..limits import MAX_ATTEMPTS
from ..params import Param, param_slots
from .base import Sampler

ZOOM_ATTEMPTS = Param(
    "zoom_attempts",
    100,
    int,
    "-",
    "Redraws of an infeasible zoom-box sample before a uniform target is used.",
    low=1,
    high=MAX_ATTEMPTS,
)
ZOOM_GOAL_PROB = Param(
    "zoom_goal_prob",
    0.0,
    float,
    "-",
    "Probability that a zoom draw returns x_goal itself (LaValle's Motion Strategy Library "
    "uses 0.05; the project's reading is 0).",
    low=0.0,
    high=1.0,
)
ZOOM, GOAL, MISS = 0, 1, 2


#: where the kernel reads each parameter (fp / ip slots, by name)
P = param_slots((ZOOM_ATTEMPTS, ZOOM_GOAL_PROB))


@njit(**JIT_RECORD)  # called by its entry alone, and inlined into it
def kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    d = goal.shape[0]
    info[0] = near_goal  # the node that set the zoom box
    if fp[P.zoom_goal_prob] > 0.0 and _next_double(rng) < fp[P.zoom_goal_prob]:
        for j in range(d):
            out[j] = goal[j]
        return GOAL
    per = world.period
    h = zoom_half_width(per, goal, nodes, near_goal)
    lo = world.lo
    hi = world.hi
    counts = world.counts
    for _ in range(ip[P.zoom_attempts]):
        inside = YES  # a bool from the first pass (`pick.YES`)
        for j in range(d):
            out[j] = goal[j] - h + 2.0 * h * _next_double(rng)
            if per.shape[0] != 0 and per[j] > 0.0:
                out[j] = wrap_coord(out[j], lo[j], per[j])
            elif not (out[j] >= lo[j] and out[j] <= hi[j]):
                inside = False
        counts[C_SAMPLES_DRAWN] += 1
        if inside and point_free(world, out):
            return ZOOM
        counts[C_SAMPLES_REJECTED] += 1
        counts[C_ZOOM_REDRAWS] += 1
    return FALLBACK + MISS


@njit(**JIT_NORC)
def zoom_half_width(period, goal, nodes, near):
    """The zoom box's half-width: the largest per-axis distance from `goal` to node
    `near`, the shortest way round on circular axes (`period`: empty or per axis)."""
    h = 0.0
    for j in range(goal.shape[0]):
        t = goal[j] - nodes[near, j]
        if period.shape[0] != 0 and period[j] > 0.0:
            t = wrap_delta(t, period[j])
        t = abs(t)
        if t > h:
            h = t
    return h


def entry(ctx):  # compiled as a disk-cached cfunc when a planner first uses it
    k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info = sampler_args(ctx)
    return kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info)


SAMPLER = Sampler(
    "goal-zoom",
    kernel,
    "RRTGoalZoom's zoom box around x_goal (SPEC section 3; after LaValle's MSL).",
    params=(ZOOM_ATTEMPTS, ZOOM_GOAL_PROB),
    outcomes=("zoom", "goal", "zoom_fallback"),
    entry=entry,
    module=__name__,
)
