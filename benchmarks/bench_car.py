"""Car scenarios: ncrrt against OMPL 2.0.1, and the cost of one Reeds-Shepp iteration.

Run by hand: python benchmarks/bench_car.py [--trials 30] [--time 5] [--part both]
[--planners rrt-connect,bridge-connect]

1. Equal time budget on each car scenario (src/ncrrt/scenarios/car-*.json): ncrrt's car
   planners (``--planners``, default rrt-connect and bridge-connect) against OMPL's RRT
   and RRTConnect on OMPL's DubinsStateSpace / ReedsSheppStateSpace (same turning radius,
   bounds, start, goal (headings in [-pi, pi)) and range = the scenario's step), with a
   Python validity checker, the way a Python user runs OMPL: ``checker(state)`` calls
   the same exact footprint test (`space.is_free`, compiled), and OMPL checks motions at
   states one cell apart in arc length (``setStateValidityCheckingResolution``).
   ncrrt's motion checks are certified (`ncrrt._kernels.car`); OMPL's are discrete, so
   its paths may clip a corner between two checked states. Each trial of each planner
   gets the same budget `--time` seconds;
   success is an exact solution within it, time the wall time of the planning call as a
   user waits for it (`ncrrt.plan(...)` whole: its Python set-up, the compiled loop and
   the result; OMPL's ``SimpleSetup.solve``, its ``setup()`` included, which
   `getLastPlanComputationTime` leaves out), length the path's arc length (OMPL:
   `PathGeometric.length`, its metric: the same curves). Medians over the trials that
   succeeded. OMPL needs ``pip install ompl`` (the `ompl` extra); without
   it part 1 prints ncrrt's rows only.
2. One RRT iteration: rrt-basic (uniform targets) on the car-parallel-park map, its gap
   walled off so that no run ends early, with the car's footprint as a `ReedsSheppSpace`
   and as a plain `FootprintSpace` (straight motions in (x, y, heading)), same step, same
   seeds (so the same targets), seeds interleaved; the median over seeds of the ratio of
   the per-iteration times.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time

import numpy as np

import ncrrt
from ncrrt.car import DubinsSpace, ReedsSheppSpace
from ncrrt.scenario import CAR, load_scenario


def ompl_run(sc, planner: str, budget: float) -> tuple[bool, float, float]:
    """One OMPL run: (exact solution, wall seconds of ``solve``, path length). OMPL's random
    stream is seeded once per process (`versus_ompl`) and runs on from run to run."""
    from ompl import base as ob
    from ompl import geometric as og

    sp = sc.map
    r = sp.turning_radius
    space = ob.DubinsStateSpace(r) if isinstance(sp, DubinsSpace) else ob.ReedsSheppStateSpace(r)
    b = ob.RealVectorBounds(2)
    b.setLow(0, float(sp.lo[0]))
    b.setLow(1, float(sp.lo[1]))
    b.setHigh(0, float(sp.hi[0]))
    b.setHigh(1, float(sp.hi[1]))
    space.setBounds(b)
    ss = og.SimpleSetup(space)
    is_free = sp.is_free
    q = np.empty(3)

    def checker(s) -> bool:
        q[0] = s.getX()
        q[1] = s.getY()
        q[2] = s.getYaw()
        return bool(is_free(q))

    ss.setStateValidityChecker(checker)
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(sp.map.cell_size / si.getMaximumExtent())
    start, goal = space.allocState(), space.allocState()
    for st, v in ((start, sc.start), (goal, sc.goal)):
        # the heading in [-pi, pi), OMPL's SO(2) bounds: a goal heading of +pi is
        # "invalid bounds" to OMPL's RRTConnect, which then has no goal tree
        v = sp.canonical(np.asarray(v, dtype=float))
        st.setXY(float(v[0]), float(v[1]))
        st.setYaw(float(v[2]))
    ss.setStartAndGoalStates(start, goal)
    pl = og.RRT(si) if planner == "RRT" else og.RRTConnect(si)
    pl.setRange(float(sc.params.get("step", sp.suggested_params()["step"])))
    ss.setPlanner(pl)
    t0 = time.perf_counter()
    ss.solve(budget)
    t = time.perf_counter() - t0
    ok = bool(ss.haveExactSolutionPath())
    length = float(ss.getSolutionPath().length()) if ok else math.nan
    return ok, t, length


def ncrrt_run(sc, planner: str, budget: float, seed: int) -> tuple[bool, float, float]:
    """One ncrrt run: (success, wall seconds of the `ncrrt.plan` call, path length)."""
    t0 = time.perf_counter()
    r = ncrrt.plan(
        sc.map,
        sc.start,
        sc.goal,
        planner=planner,
        seed=seed,
        max_time=budget,
        max_iterations=200_000,
    )
    return r.success, time.perf_counter() - t0, r.length


def row(name: str, who: str, runs: list[tuple[bool, float, float]]) -> str:
    ok = [x for x in runs if x[0]]
    t = f"{statistics.median(x[1] for x in ok) * 1e3:.1f}" if ok else "-"
    length = f"{statistics.median(x[2] for x in ok):.2f}" if ok else "-"
    return f"| {name} | {who} | {len(ok)}/{len(runs)} | {t} | {length} |"


def versus_ompl(trials: int, budget: float, planners: list[str], names=CAR) -> None:
    try:
        from ompl import util as ou

        ou.setLogLevel(ou.LOG_WARN)
        ou.RNG.setSeed(1)
        peers = ["RRT", "RRTConnect"]
    except ImportError:
        print("OMPL is not installed (pip install ompl): ncrrt's rows only\n")
        peers = []
    print(f"## Equal time budget: {budget:g} s per run, {trials} seeds\n")
    print("| scenario | planner | success | median time (ms) | median length |")
    print("|---|---|---|---|---|")
    for name in names:
        sc = load_scenario(name)
        for pl in planners:  # warm the compiled code first
            ncrrt.plan(sc.map, sc.start, sc.goal, planner=pl, seed=10**6, max_iterations=20)
        for pl in planners:
            runs = [ncrrt_run(sc, pl, budget, s) for s in range(trials)]
            print(row(name, f"ncrrt {pl}", runs), flush=True)
        for pl in peers:
            runs = [ompl_run(sc, pl, budget) for _ in range(trials)]
            print(row(name, f"OMPL {pl}", runs), flush=True)


def iteration_cost(seeds: int, k: int) -> None:
    sc = load_scenario("car-parallel-park")
    rs = sc.map
    # the gap walled off from the street (y 6.0-6.3): the goal is free but out of reach,
    # so both spaces run all k iterations over the same free street, with the same
    # uniform targets (same seeds, same stream)
    m = rs.map
    b = np.array(m.blocked, dtype=bool)
    cell = m.cell_size
    b[round(6.0 / cell) : round(6.3 / cell), round(8.0 / cell) : round(16.8 / cell)] = True
    walled = ncrrt.GridMap(b, cell_size=cell, origin=m.origin, units=m.units)
    fp = ncrrt.FootprintSpace(walled, rs.footprint)
    car = ReedsSheppSpace(walled, rs.footprint, rs.turning_radius)
    step = float(sc.params["step"])
    per = {"rs": [], "fp": []}
    for s in range(-1, seeds):  # the first round warms both
        for key, sp in (("rs", car), ("fp", fp)):
            r = ncrrt.plan(
                sp,
                sc.start,
                sc.goal,
                planner="rrt-basic",
                seed=s % 10**6,
                step=step,
                max_iterations=k,
            )
            if s >= 0:
                per[key].append(r.time_s / max(1, r.iterations) * 1e6)
    ratio = statistics.median(a / b for a, b in zip(per["rs"], per["fp"], strict=True))
    print(
        f"\n## One rrt-basic iteration, car-parallel-park map (gap walled off), step {step:g}, "
        f"K = {k} (every run uses all K)\n"
    )
    print("| space | us per iteration (median) |")
    print("|---|---|")
    print(f"| ReedsSheppSpace (curves) | {statistics.median(per['rs']):.1f} |")
    print(f"| FootprintSpace (straight in x, y, heading) | {statistics.median(per['fp']):.1f} |")
    print(f"\nratio (median over {seeds} interleaved seeds): {ratio:.2f}x")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--trials", type=int, default=30)
    ap.add_argument("--time", type=float, default=5.0, help="seconds per run")
    ap.add_argument(
        "--planners",
        default="rrt-connect,bridge-connect",
        help="ncrrt planners, comma-separated (rrt-connect: the default on car spaces)",
    )
    ap.add_argument("--scenarios", default=",".join(CAR), help="car scenarios, comma-separated")
    ap.add_argument("--part", choices=("ompl", "iteration", "both"), default="both")
    ap.add_argument("--seeds", type=int, default=20, help="seeds of the iteration-cost part")
    ap.add_argument("--iterations", type=int, default=3000)
    args = ap.parse_args()
    t0 = time.perf_counter()
    if args.part in ("ompl", "both"):
        versus_ompl(args.trials, args.time, args.planners.split(","), args.scenarios.split(","))
    if args.part in ("iteration", "both"):
        iteration_cost(args.seeds, args.iterations)
    print(f"\n(bench took {time.perf_counter() - t0:.0f} s)", file=sys.stderr)


if __name__ == "__main__":
    main()
