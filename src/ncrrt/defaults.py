"""The default: what `plan` runs when no planner is named, and for how long.

On a grid map (images, boolean arrays, ROS and MovingAI maps, the paper's scenarios):

1. when start and goal (a point goal) lie in different 4-connected components of the
   free cells, the answer is "infeasible" at once, with certainty (`ncrrt.gridsearch`:
   the exact cell traversal never passes between cells that touch only at a corner);
2. else `GRID_SAMPLER` (rrt-connect: a tree from the start and one from the goal, each
   EXTEND answered by a CONNECT of the other) runs for `SLICE_ITERATIONS` iterations
   with the map's clearance step (`grid_step`);
3. if it has not found a path, `GRID_FALLBACK` (lazy-theta, complete: Lazy Theta* on
   the exact cell traversal) plans in the time left; it finds a path whenever one
   exists.

On an arm or footprint C-space (`ncrrt.cspace`) the default is `CSPACE_PLANNER`, on a
`BoxSpace` `BOX_PLANNER` (both rrt-connect), each until it finds a path or the time runs
out. Goal regions (a tolerance, `Box`, `Disc`, `Predicate`) keep the same planners: the
two-tree families take them.

The budget: with no budget given, the whole plan may take `DEFAULT_MAX_TIME` seconds
of planning (the stages' compiled calls; iterations open); ``max_time`` replaces it
(0: no time limit), and the stages run inside it. A named iteration or check budget
(``max_iterations``, ``max_checks``) keeps its meaning: the sampling planner of the
rule runs once with exactly that budget, and nothing else. The same seed gives the same
result whenever the plan ends before its time runs out (the slice is counted in
iterations; the fallback draws nothing). A named planner (``planner=...``,
``--planner``) runs with its own defaults (the paper's K = 1500 for its planners),
exactly as without this module; its result's ``chosen_by`` is None.

Why (``benchmarks/bench_defaults.py`` on the maps of ``benchmarks/mapgen.py``, drawn
for this, every set of ``benchmarks/bench_maps.py`` and the paper's four scenarios; 57
maps, benchmarks/records/results_defaults*.txt):

- The sampling planners find most paths in a millisecond or two, but on mazes of 1- to
  3-cell corridors, rooms joined by 1-cell doors and dense random cells they stay far
  below 99% even with a second (0-57% on the 1-cell mazes); the complete search answers
  every connected query, in under a millisecond on small maps and in tens to hundreds of
  milliseconds on 512 x 512 mazes and large open maps (its line-of-sight checks grow
  with the open space).
- The slice (``--choose``, 10 queries a map, round 2): with a failed slice's time
  added to the search's, the pooled mean time per plan was 56 ms for the search alone;
  25.0 ms for rrt-connect with a 2000-iteration slice (median 1.4 ms, 95th percentile
  120 ms, max 549 ms), 26.1 ms with 5000 and 34 ms with 1000; 25.4 ms for
  rrt-blossom-connect with 500 (median 4.6 ms, the same tail). The search alone has the
  longest tail (5.7 s for its slowest query, on a loaded 2-core machine; with the slice
  no query took more than 0.55 s). rrt-connect's iterations cost about
  a quarter of the blossom's, so its slice answers the easy queries sooner; it is also
  the planner of the other spaces.
- The step rule of the two-tree families (``min_step``: a Trapped EXTEND retried at half
  the step, down to one cell) is not used by the default: with rrt-blossom-connect it
  solved fewer of the 580 queries within 250 to 5000 iterations than the plain EXTEND
  (256 against 262 at 250, 335 against 366 at 2000). It helps in small pockets (6 of 10
  queries to 8-9 within 250-500 iterations) and on some rooms maps, and costs on the
  ROS floors and offices (the 35 x 25 m floor at 0.05 m: 9 of 10 within 2000 iterations
  without it, 4 with it).
- C-spaces and boxes (``--cspace``, 20 seeds each): rrt-connect solved 20 of 20 on every
  shipped C-space scenario and two narrow box spaces, at 0.3-16 ms median; the paper's
  ncrrt solved 0 of 20 on arm-gap-7 and 1 of 20 on arm-slot-4.
"""

from __future__ import annotations

import dataclasses
import math
import weakref
from collections.abc import Callable
from typing import Any

from .protocol import forget_on_change

#: Seconds of planning the default may take when no budget is given.
DEFAULT_MAX_TIME = 1.0
#: The sampling planner of the default on grid maps, and its iterations before the
#: fallback.
GRID_SAMPLER = "rrt-connect"
SLICE_ITERATIONS = 2000
#: The complete planner the default falls back to on grid maps.
GRID_FALLBACK = "lazy-theta"
#: The default on arm and footprint C-spaces, and on a `BoxSpace`.
CSPACE_PLANNER = "rrt-connect"
BOX_PLANNER = "rrt-connect"
#: The budget parameters: naming one of the first two runs one planner with it.
NAMED_BUDGETS = ("max_iterations", "max_checks")

_STEPS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
forget_on_change(_STEPS)  # a map changed in place


def grid_step(grid_map: Any) -> float:
    """The default's step on a grid map, in its units: `GridMap.suggested_params`'s rule
    (2 x the median clearance of the free cells, clipped to [2 cells, diagonal / 20]),
    on pixel maps too."""
    got = _STEPS.get(grid_map)
    if got is not None and got[0] is grid_map.blocked:
        return got[1]
    if grid_map.units != "px":
        step = float(grid_map.suggested_params().get("step", 2.0 * grid_map.cell_size))
    else:
        import numpy as np
        from scipy import ndimage

        free = ~grid_map.blocked
        step = 2.0 * grid_map.cell_size
        if free.any():
            dist = ndimage.distance_transform_edt(np.pad(free, 1, constant_values=False))
            clear = float(np.median(dist[1:-1, 1:-1][free])) * grid_map.cell_size
            diag = math.hypot(*(grid_map.hi - grid_map.lo))
            step = float(f"{min(max(2.0 * clear, step), diag / 20.0):.3g}")
    _STEPS[grid_map] = (grid_map.blocked, step)
    return step


def _region(goal: Any, goal_tolerance: Any) -> bool:
    from .goals import Box, Disc, Predicate

    try:
        tolerance = float(goal_tolerance or 0.0)
    except (TypeError, ValueError):  # refused with its message when the run resolves it
        tolerance = 0.0
    return isinstance(goal, (Box, Disc, Predicate)) or tolerance != 0.0


def _kind(space: Any) -> str:
    from .cspace import ArmSpace, FootprintSpace
    from .maps import GridMap

    if isinstance(space, GridMap):
        return "grid"
    if isinstance(space, (ArmSpace, FootprintSpace)):
        return "cspace"
    return "box"


def default_planner(space: Any, goal: Any = None, goal_tolerance: float = 0.0) -> str:
    """The sampling planner the default runs first on `space` (module docs):
    `GRID_SAMPLER` on grid maps, `CSPACE_PLANNER` on C-spaces, `BOX_PLANNER` on boxes.
    Goal regions do not change it (the two-tree families take them)."""
    return {"grid": GRID_SAMPLER, "cspace": CSPACE_PLANNER, "box": BOX_PLANNER}[_kind(space)]


def describe_default(space: Any, goal: Any = None, goal_tolerance: float = 0.0) -> dict:
    """What the default runs on `space` with no budget given: ``rule``, ``planners`` (in
    order), ``params`` (the first planner's, as the rule sets them), ``max_time`` and
    ``why`` (what `ncrrt info` prints)."""
    kind = _kind(space)
    if kind == "grid":
        return {
            "rule": "grid map",
            "planners": [GRID_SAMPLER, GRID_FALLBACK],
            "params": _grid_params(space),
            "max_time": DEFAULT_MAX_TIME,
            "why": _WHY["grid"],
        }
    name = default_planner(space)
    return {
        "rule": "C-space" if kind == "cspace" else "box space",
        "planners": [name],
        "params": {},
        "max_time": DEFAULT_MAX_TIME,
        "why": _WHY[kind],
    }


_WHY = {
    "grid": (
        f"{GRID_SAMPLER} for {SLICE_ITERATIONS} iterations (fast where sampling is), then "
        f"{GRID_FALLBACK} (complete: a path whenever one exists); start and goal in "
        "different components: infeasible at once (benchmarks/bench_defaults.py)"
    ),
    "cspace": (
        f"{CSPACE_PLANNER}: a two-tree planner; measured on the shipped C-space scenarios "
        "(benchmarks/bench_defaults.py --cspace)"
    ),
    "box": f"{BOX_PLANNER}: a two-tree planner, as on C-spaces",
}


def _grid_params(grid_map: Any) -> dict:
    return {"step": grid_step(grid_map), "max_iterations": SLICE_ITERATIONS}


def plan_default(
    plan: Callable[..., Any],
    space: Any,
    start: Any,
    goal: Any,
    seed: int | None = 0,
    *,
    record_targets: bool = False,
    control: Any = None,
    approximate: bool = False,
    simplify: bool | dict = False,
    resume: Any = None,
    **params: Any,
) -> Any:
    """`ncrrt.plan` with no planner named: the rule of the module docs. Returns the
    `PlanResult` of the planner that ended the plan, with ``chosen_by`` (what ran, its
    budget and why) and ``time_s`` the stages' planning times summed."""
    from .points import check_point
    from .run_inputs import resolve_seed

    common = {"record_targets": record_targets, "control": control, "simplify": simplify}
    if resume is not None:  # continue the planner that grew the tree
        return plan(space, start, goal, resume.planner, seed, resume=resume, **common, **params)
    kind = _kind(space)
    region = _region(goal, params.get("goal_tolerance", 0.0))
    named = [k for k in NAMED_BUDGETS if k in params]
    seed = resolve_seed(seed)
    first = default_planner(space)
    rule = {"grid": "grid map", "cspace": "C-space", "box": "box space"}[kind]
    if region:
        rule += ", goal region"
    if kind == "grid":
        from .gridsearch import _warm_search

        _warm_search(True)  # compiled in the caller's thread (the CLI's warm-up call)
    if named:
        stage = {"step": grid_step(space)} if kind == "grid" else {}
        why = f"{first}, the default's sampling planner, with the budget given ({', '.join(named)})"
        stages = [(first, {**stage, **params}, approximate)]
        max_time = float(params.get("max_time", 0.0))
        return _run_stages(plan, space, start, goal, seed, stages, max_time, rule, why, common)
    max_time = float(params.pop("max_time", DEFAULT_MAX_TIME))
    if kind != "grid":
        stages = [(first, params, approximate)]
        return _run_stages(
            plan, space, start, goal, seed, stages, max_time, rule, _WHY[kind], common
        )
    if not region:
        from .gridsearch import _cell, components

        s0 = check_point("start", start, space)
        g0 = check_point("goal", goal, space)
        labels = components(space)
        (sc, sr), (gc, gr) = _cell(space, s0), _cell(space, g0)
        if labels[sr, sc] != labels[gr, gc] and labels[sr, sc] and labels[gr, gc]:
            why = "start and goal in different components of the free cells: no path"
            stages = [(GRID_FALLBACK, {}, False)]
            return _run_stages(plan, space, start, goal, seed, stages, max_time, rule, why, common)
    tol = {"goal_tolerance": params["goal_tolerance"]} if "goal_tolerance" in params else {}
    stages = [(first, {**_grid_params(space), **params}, False), (GRID_FALLBACK, tol, approximate)]
    return _run_stages(plan, space, start, goal, seed, stages, max_time, rule, _WHY["grid"], common)


def _run_stages(plan, space, start, goal, seed, stages, max_time, rule, why, common) -> Any:
    """Run `stages` ((planner, params, approximate) each) in order until one finds a
    path, is interrupted or fails otherwise than by its budget, or `max_time` seconds of
    planning are spent (0: no limit); the last result, with ``chosen_by``."""
    from .errors import InputError

    spent = 0.0
    done = []
    result = None
    for i, (name, stage, approximate) in enumerate(stages):
        p = dict(stage)
        if max_time > 0:
            left = max_time - spent
            if left <= 0.0:
                break
            p["max_time"] = left
        opts = dict(common)
        if i < len(stages) - 1:
            opts["simplify"] = False  # only a found path is simplified
        try:
            result = plan(space, start, goal, name, seed, approximate=approximate, **opts, **p)
        except InputError as e:
            if hasattr(e, "add_note") and i == 0:
                e.add_note(f"ncrrt: {name} is the default here (ncrrt.defaults); name a planner")
            raise
        spent += result.time_s
        done.append(
            {
                "planner": name,
                "params": {k: result.params.get(k) for k in _BUDGET_KEYS if k in result.params},
                "status": str(result.status),
                "iterations": result.iterations,
                "time_s": result.time_s,
            }
        )
        if result.success or result.status not in ("budget", "approximate"):
            break
    chosen = {"rule": rule, "why": why, "max_time": max_time, "stages": done}
    return dataclasses.replace(result, time_s=spent, chosen_by=chosen)


_BUDGET_KEYS = ("max_iterations", "max_time", "max_checks", "step", "min_step", "goal_tolerance")
