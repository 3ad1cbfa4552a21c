"""What the suite compiles beyond `ncrrt.warmup`'s grid, arm and footprint spaces: car
spaces (their moves, RRT* on curves, simplify along curves, the curves' own kernels),
validity functions (numba and Python, the batch checks), goal regions, RRT*'s other
near sets, simplify and smoothing on a grid, the route search, a C-space's own checks.
`conftest` runs each group below in one process only, before the xdist workers start,
so no two workers compile the same function at once and every worker loads it from the
shared disk cache instead; the groups share no compiled unit that `ncrrt.warmup` has not
compiled already (simplify's grid and car kernels are both in the car group). Only the
compile matters here: the plans are tiny, and nothing is asserted (the tests check the
results)."""

from __future__ import annotations

import numpy as np


def _car() -> None:
    import ncrrt
    from ncrrt.car import DubinsSpace, ReedsSheppSpace
    from ncrrt.curves import dubins_path, reeds_shepp_path

    b = np.zeros((40, 60), dtype=bool)
    b[0:14, 28:32] = b[26:40, 28:32] = True
    m = ncrrt.GridMap(b)
    start, goal = (6.0, 20.0, 0.0), (54.0, 20.0, 0.0)
    rs_weighted = ReedsSheppSpace(m, (4.0, 2.0), 4.0, reverse_cost=2.5, cusp_penalty=3.0)
    for sp in (DubinsSpace(m, (4.0, 2.0), 4.0), ReedsSheppSpace(m, (4.0, 2.0), 4.0), rs_weighted):
        kw = {"seed": 0, "step": 4.0, "max_iterations": 200}
        r = ncrrt.plan(sp, start, goal, planner="rrt-goal-bias", **kw)
        ncrrt.plan(sp, start, goal, planner="rrt-connect", **kw)
        for extra in ({}, {"rewire": "k"}, {"near": "scan"}):
            ncrrt.plan(sp, start, goal, planner="rrt-star", **kw, **extra)
        ncrrt.plan(sp, start, ncrrt.goals.Box((50, 16, -0.5), (56, 24, 0.5)), **kw)
        if r.success:
            ncrrt.simplify(r)  # along curves
        sp.distance(start, goal)
        sp.curve(start, goal)
        sp.motion_free(start, goal)
        sp.nearest(np.array([start, goal]), np.array([goal]))
    dubins_path(start, goal, 4.0).points(0.5)
    reeds_shepp_path(start, goal, 4.0).points(0.5)
    # simplify on a grid shares simplify's module with the car's: here, not elsewhere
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
    arm = ncrrt.load_scenario("arm-slot-2")
    arm.map.motion_free(arm.start, arm.goal)
    arm.map.clearance(arm.start)


def _spaces() -> None:
    _validity_functions()
    _grid_extras()


GROUPS = (_car, _spaces)


def run(i: int) -> str | None:
    """Run group `i`; a failure is returned as one line (the tests then compile what it
    would have, and fail themselves where the code is wrong)."""
    try:
        GROUPS[i]()
    except Exception as e:
        return f"{type(e).__name__}: {e}"
    return None
