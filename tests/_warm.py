"""What the suite compiles beyond `ncrrt.warmup`'s grid, arm and footprint spaces: car
spaces (their moves, RRT* on curves, simplify along curves, the curves' own kernels),
validity functions (numba and Python, the batch checks), goal regions, RRT*'s other
near sets, simplify and smoothing on a grid, the route search, a C-space's own checks.

`conftest` runs these tasks in the same schedule as `ncrrt.warmup`'s
(`ncrrt.warm.run_tasks`), before the xdist workers start, so no two workers compile the
same function at once and every worker loads it from the shared disk cache instead.
Each task names what it must follow: the warm-up's tasks that compile what it calls
(the shared entry and moves, "base"; the wrapped nearest-neighbour move of the arm's
space, "spaces"; a family's loop; the samplers), and the tasks of its own that share a
compiled unit with it (simplify on a grid and along curves share simplify's helpers;
the car's plans call the curves' and the car space's own kernels). Only the compile
matters here: the plans are tiny, and nothing is asserted (the tests check the
results); a task that fails prints one line and the tests compile what it would have.
"""

from __future__ import annotations

import sys
import time

import numpy as np

START, GOAL = (6.0, 20.0, 0.0), (54.0, 20.0, 0.0)
KW = {"seed": 0, "step": 4.0, "max_iterations": 200}


def _car_spaces():
    import ncrrt
    from ncrrt.car import DubinsSpace, ReedsSheppSpace

    b = np.zeros((40, 60), dtype=bool)
    b[0:14, 28:32] = b[26:40, 28:32] = True
    m = ncrrt.GridMap(b)
    rs_weighted = ReedsSheppSpace(m, (4.0, 2.0), 4.0, reverse_cost=2.5, cusp_penalty=3.0)
    return (DubinsSpace(m, (4.0, 2.0), 4.0), ReedsSheppSpace(m, (4.0, 2.0), 4.0), rs_weighted)


def _curves() -> None:
    from ncrrt.curves import dubins_path, reeds_shepp_path

    dubins_path(START, GOAL, 4.0).points(0.5)
    reeds_shepp_path(START, GOAL, 4.0).points(0.5)
    reeds_shepp_path(START, GOAL, 4.0, reverse_cost=2.5, cusp_penalty=3.0).points(0.5)


def _car_space_calls() -> None:
    for sp in _car_spaces():
        sp.distance(START, GOAL)
        sp.curve(START, GOAL)
        sp.motion_free(START, GOAL)


def _car_nearest() -> None:
    for sp in _car_spaces():
        sp.nearest(np.array([START, GOAL]), np.array([GOAL]))


def _car_plans():
    import ncrrt

    found = []
    for sp in _car_spaces():
        r = ncrrt.plan(sp, START, GOAL, planner="rrt-goal-bias", **KW)
        ncrrt.plan(sp, START, GOAL, planner="rrt-connect", **KW)
        found.append(r)
    return found


def _car() -> None:
    _car_plans()


def _car_star() -> None:
    import ncrrt

    for sp in _car_spaces():
        for extra in ({}, {"rewire": "k"}, {"near": "scan"}):
            ncrrt.plan(sp, START, GOAL, planner="rrt-star", **KW, **extra)
        ncrrt.plan(sp, START, ncrrt.goals.Box((50, 16, -0.5), (56, 24, 0.5)), **KW)


def _car_simplify() -> None:
    import ncrrt

    for r in _car_plans():  # loaded: compiled by _car
        if r.success:
            ncrrt.simplify(r)  # along curves


def _grid_simplify() -> None:
    import ncrrt

    r = ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), planner="rrt-basic", seed=0)
    ncrrt.simplify(r, smooth=True)


def _validity_functions() -> None:
    import numba

    import ncrrt

    @numba.njit
    def free_nb(q):
        return not (0.4 < q[0] < 0.6 and q[1] < 0.7)

    def free_py(p):
        p = np.atleast_2d(p)
        return ~((p[:, 0] > 0.4) & (p[:, 0] < 0.6) & (p[:, 1] < 0.7))

    kw = {"seed": 0, "step": 0.1, "max_iterations": 200}
    for fn in (free_nb, free_py):
        sp = ncrrt.BoxSpace([0, 0], [1, 1], fn)
        for planner in ("rrt-basic", "ncrrt", "rrt-connect"):
            ncrrt.plan(sp, (0.1, 0.1), (0.9, 0.1), planner=planner, **kw)


def _grid_extras() -> None:
    import ncrrt
    from ncrrt.routes import shortest_route

    demo = ncrrt.demo_map()
    r = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-basic", seed=0)
    ncrrt.smooth_path(r)
    for goal in (ncrrt.goals.Box((400, 200), (480, 300)), ncrrt.goals.Disc((440, 250), 20)):
        ncrrt.plan(demo, (60, 250), goal, planner="ncrrt", seed=0, max_iterations=200)
    for extra in ({"rewire": "k"}, {"near": "scan"}):
        ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-star", seed=0, **extra)
    sc = ncrrt.load_scenario("scenario1")
    shortest_route(sc.map, sc.start, sc.goal)


def _cspace_checks() -> None:
    import ncrrt

    for name in ("arm-slot-2", "piano-door"):  # an arm, a footprint: the C-space kernels
        sc = ncrrt.load_scenario(name)
        sc.map.is_free(sc.start)
        sc.map.motion_free(sc.start, sc.goal)
        sc.map.clearance(sc.start)


def run(fn) -> list[tuple[str, float]]:
    """Run warm-up step `fn`; a failure is printed as one line (the tests then compile
    what it would have, and fail themselves where the code is wrong)."""
    t0 = time.process_time()
    try:
        fn()
    except Exception as e:
        print(f"conftest: warm-up {fn.__name__} failed: {type(e).__name__}: {e}", file=sys.stderr)
    return [(f"tests/_warm.py:{fn.__name__}", time.process_time() - t0)]


# (name, step, the tasks it follows): the warm-up's task names are `ncrrt.warm`'s
STEPS = (
    ("cspace", _cspace_checks, ()),
    ("curves", _curves, ()),
    ("car-space", _car_space_calls, ("curves", "base", "spaces")),
    ("car-nearest", _car_nearest, ("car-space",)),
    ("car", _car, ("base", "spaces", "loop:rrt", "car-nearest")),
    ("grid-simplify", _grid_simplify, ("base", "loop:rrt", "car-nearest")),
    ("car-simplify", _car_simplify, ("car", "grid-simplify")),
    ("validity", _validity_functions, ("base", "loop:rrt", "samplers")),
    ("grid-extras", _grid_extras, ("validity", "loop:rrt-star", "grid-simplify")),
    ("car-star", _car_star, ("car", "loop:rrt-star", "samplers", "grid-extras")),
)


OWN = {name for name, _fn, _after in STEPS}


def schedule(warm_tasks: list) -> list:
    """`ncrrt.warm`'s tasks with the suite's: each of the suite's right after the last
    task it follows, so the list's order (the schedule's priority) starts the long chain
    of the car's compiles as soon as it can."""
    import dataclasses

    from ncrrt.warm import Task

    out = list(warm_tasks)
    for i, t in enumerate(out):  # the C-space's own checks first, then its plans
        if t.name == "spaces":
            out[i] = dataclasses.replace(t, after=(*t.after, "tests:cspace"))
    anchor: dict[str, str] = {}  # each of the suite's tasks: the task it went after
    for name, fn, after in STEPS:
        after = tuple(f"tests:{a}" if a in OWN else a for a in after)
        # after the last task it follows (those that follow none: after the first, the
        # shared base); after those put there before it, so STEPS' order is kept
        at = max((i for i, t in enumerate(out) if t.name in after), default=0)
        here = out[at].name
        at += 1
        while at < len(out) and anchor.get(out[at].name) == here:
            at += 1
        anchor[f"tests:{name}"] = here
        out.insert(at, Task(f"tests:{name}", run, (fn,), after))
    return out
