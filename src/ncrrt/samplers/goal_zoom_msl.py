"""goal-zoom-msl: RRTGoalZoom's draw exactly as LaValle's Motion Strategy Library writes
it (MSL, src/msl/rrt.cpp, RRTGoalZoom::ChooseState; SPEC section 3, the option). One
uniform draw rv decides: rv < GoalProb (0.05) gives x_goal; rv < GoalProb + ZoomProb
(0.5) gives the zoom point, every coordinate z_i = lo_i + g_i - d + 2 r ZoomFactor d with
r ~ U[0, 1], ZoomFactor 2 and d = max_i |g_i - best_i| (best = the tree node nearest the
goal; the shortest way round on circular axes): with lo = 0 the box [g - d, g + 3d],
asymmetric, shifted by the lower bound and neither clipped nor checked (MSL does not
check it; EXTEND toward it checks the motion);
otherwise the target is uniform (the project's RANDOM_STATE, drawn here: the sampler is a
whole schedule on its own)."""

from __future__ import annotations

from .._config import JIT_RECORD
from .._jit import njit
from .._kernels.rng import _next_double
from .._kernels.world import random_state, sampler_args, wrap_point
from ..codes import EXHAUSTED
from ..params import Param, param_slots
from .base import Sampler
from .goal_zoom import zoom_half_width

MSL_GOAL_PROB = Param(
    "msl_goal_prob",
    0.05,
    float,
    "GoalProb",
    "MSL RRTGoalZoom: probability that the target is x_goal.",
    low=0.0,
    high=1.0,
)
MSL_ZOOM_PROB = Param(
    "msl_zoom_prob",
    0.5,
    float,
    "ZoomProb",
    "MSL RRTGoalZoom: probability that the target is drawn from the zoom box.",
    low=0.0,
    high=1.0,
)
MSL_ZOOM_FACTOR = Param(
    "msl_zoom_factor",
    2.0,
    float,
    "ZoomFactor",
    "MSL RRTGoalZoom: the zoom box spans [g - d, g + (2 ZoomFactor - 1) d] per axis.",
    low=0.0,
    low_open=True,
)
GOAL, ZOOM, UNIFORM = 0, 1, 2


#: where the kernel reads each parameter (fp / ip slots, by name)
P = param_slots((MSL_GOAL_PROB, MSL_ZOOM_PROB, MSL_ZOOM_FACTOR))


@njit(**JIT_RECORD)  # called by its entry alone, and inlined into it
def kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    d = goal.shape[0]
    info[0] = near_goal
    rv = _next_double(rng)
    if rv < fp[P.msl_goal_prob]:
        for j in range(d):
            out[j] = goal[j]
        return GOAL
    if rv < fp[P.msl_goal_prob] + fp[P.msl_zoom_prob]:
        h = zoom_half_width(world.period, goal, nodes, near_goal)  # shortest way round
        for j in range(d):
            r = _next_double(rng)
            out[j] = world.lo[j] + goal[j] - h + 2.0 * r * fp[P.msl_zoom_factor] * h
        wrap_point(world, out)  # wrapped axes: back into range (flat: no-op)
        return ZOOM
    if random_state(world, rng, out):
        return UNIFORM
    return EXHAUSTED


def entry(ctx):  # compiled as a disk-cached cfunc when a planner first uses it
    k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info = sampler_args(ctx)
    return kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info)


SAMPLER = Sampler(
    "goal-zoom-msl",
    kernel,
    "RRTGoalZoom as MSL's source writes it: goal 0.05, zoom box [g - d, g + 3d] 0.5, "
    "else uniform (LaValle's Motion Strategy Library).",
    params=(MSL_GOAL_PROB, MSL_ZOOM_PROB, MSL_ZOOM_FACTOR),
    outcomes=("goal", "zoom", "uniform"),
    entry=entry,
    module=__name__,
)
