"""Informed RRT* and RRT* against OMPL 2.0.1's RRTstar and InformedRRTstar (issue 22).

Run by hand, one side at a time (each writes its runs to a gzipped JSON file, so the sides can
run at different moments and the report reads both):

    python benchmarks/bench_ompl_star.py --side ompl  [--seeds 50] [--budget 2]
    python benchmarks/bench_ompl_star.py --side ncrrt [--seeds 50] [--budget 0.5]
                                         [--star-budget S]  (rrt-star's, else --budget)
    python benchmarks/bench_ompl_star.py --side report

ncrrt's planners (rrt-star, informed-rrt-star, their defaults) run once per seed with
``max_time`` = the budget; the best cost at each checkpoint is read off the run's
best-cost trace (``PlanResult.progress``), and the time the run first came within 2% of
the best known cost as well. OMPL's (`import ompl`; skipped with a message when it is
absent) run as its Python users would run them: a Python validity checker (the point's
cell free), motions checked at 1 px (OMPL's discrete motion validator; the exact cell
traversal is ncrrt's), range 20 (ncrrt's step), the path length objective, the exact goal
point; ``solve()`` called for each slice between checkpoints with the tree kept between
calls (the intermediate-solution callback, which would give a trace, cannot be set from
OMPL 2.0.1's Python bindings), the best cost read at each checkpoint. OMPL's RNG is seeded
once per process, so its runs are not repeatable one by one.

The report: the median best cost at each checkpoint over the seeds ('-' while fewer than
half the runs have a solution), how far above the best known cost (the any-angle grid
path, ``ncrrt.any_angle_path``, or the best any ncrrt run found, whichever is shorter;
not OMPL's, whose 1 px motion check can clip a blocked cell's corner), and the median
time to within 2% of it (OMPL: the first checkpoint at which it was; '>' the budget
when fewer than half the runs got there).
"""

from __future__ import annotations

import argparse
import gzip
import json
import math
import os
import statistics
import time
from pathlib import Path

import numpy as np

import ncrrt

SCENARIOS = ("scenario1", "scenario2", "scenario3", "scenario4")
CHECKPOINTS = (0.05, 0.1, 0.2, 0.5, 1.0, 2.0)
NCRRT = ("rrt-star", "informed-rrt-star")
OMPL = ("RRTstar", "InformedRRTstar")
RECORDS = Path(__file__).resolve().parent / "records"
WITHIN = 0.02


def record_path(side: str) -> Path:
    return RECORDS / f"ompl_star_{side}.json.gz"


def best_at(progress: np.ndarray, t: float) -> float:
    c = math.inf
    for s, _, cost in progress:
        if s <= t:
            c = float(cost)
    return c


def ncrrt_side(seeds: int, budget: float, star_budget: float) -> dict:
    ncrrt.plan(np.zeros((8, 8), dtype=bool), (1, 1), (6, 6), planner="informed-rrt-star")
    ncrrt.plan(np.zeros((8, 8), dtype=bool), (1, 1), (6, 6), planner="rrt-star")
    out: dict = {"budget": budget, "seeds": seeds, "load": os.getloadavg(), "runs": {}}
    out["budgets"] = {}
    for name in SCENARIOS:
        sc = ncrrt.load_scenario(name)
        for pl in NCRRT:
            b = star_budget if pl == "rrt-star" else budget
            out["budgets"][f"{name}/{pl}"] = b
            runs = []
            for seed in range(seeds):
                r = ncrrt.plan(sc.map, sc.start, sc.goal, planner=pl, seed=seed, max_time=b)
                runs.append([[float(s), float(c)] for s, _, c in r.progress])
            out["runs"][f"{name}/{pl}"] = runs
            print(f"{name} {pl}: done", flush=True)
    return out


def ompl_side(seeds: int, budget: float) -> dict:
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    marks = [c for c in CHECKPOINTS if c <= budget + 1e-9]
    out: dict = {"budget": budget, "seeds": seeds, "load": os.getloadavg(), "runs": {}}
    for name in SCENARIOS:
        sc = ncrrt.load_scenario(name)
        blocked = np.asarray(sc.map.blocked, dtype=bool)
        rows, cols = blocked.shape
        space = ob.RealVectorStateSpace(2)
        bounds = ob.RealVectorBounds(2)
        bounds.setLow(0, 0.0)
        bounds.setHigh(0, float(cols))
        bounds.setLow(1, 0.0)
        bounds.setHigh(1, float(rows))
        space.setBounds(bounds)

        def valid(state, blocked=blocked, rows=rows, cols=cols) -> bool:
            x, y = state[0], state[1]
            return 0.0 <= x < cols and 0.0 <= y < rows and not blocked[int(y), int(x)]

        for pl in OMPL:
            runs = []
            for _ in range(seeds):
                ss = og.SimpleSetup(space)
                ss.setStateValidityChecker(valid)
                start, goal = space.allocState(), space.allocState()
                start[0], start[1] = float(sc.start[0]), float(sc.start[1])
                goal[0], goal[1] = float(sc.goal[0]), float(sc.goal[1])
                ss.setStartAndGoalStates(start, goal)
                si = ss.getSpaceInformation()
                si.setStateValidityCheckingResolution(1.0 / space.getMaximumExtent())
                ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
                planner = getattr(og, pl)(si)
                planner.setRange(20.0)
                ss.setPlanner(planner)
                ss.setup()
                pdef = ss.getProblemDefinition()
                got = []
                t0 = time.perf_counter()
                for m in marks:
                    left = m - (time.perf_counter() - t0)
                    if left > 0:
                        ss.solve(left)
                    ok = pdef.hasExactSolution()
                    got.append([m, ss.getSolutionPath().length() if ok else math.inf])
                runs.append(got)
            out["runs"][f"{name}/OMPL {pl}"] = runs
            print(f"{name} OMPL {pl}: done", flush=True)
    return out


def report() -> None:
    sides = {}
    for side in ("ncrrt", "ompl"):
        p = record_path(side)
        if p.exists():
            sides[side] = json.loads(gzip.decompress(p.read_bytes()))
    if not sides:
        raise SystemExit("no records: run --side ncrrt and --side ompl first")
    for side, rec in sides.items():
        la = ", ".join(f"{v:.2f}" for v in rec["load"])
        print(f"- {side}: {rec['seeds']} seeds, budget {rec['budget']} s, load average {la}")
    budget = max(rec["budget"] for rec in sides.values())
    marks = [c for c in CHECKPOINTS if c <= budget + 1e-9]
    head = " | ".join(f"{m:g} s" for m in marks)
    print(
        f"\n| scenario | best known (any-angle) | planner | {head} | to within 2% "
        "(median s) | within 2% by its budget |"
    )
    print("|---|---|---|" + "---|" * len(marks) + "---|---|")
    for name in SCENARIOS:
        sc = ncrrt.load_scenario(name)
        aa = float(ncrrt.any_angle_path(sc.map, sc.start, sc.goal).length)
        rows: dict[str, tuple[list, float]] = {}
        for rec in sides.values():
            for key, runs in rec["runs"].items():
                if key.startswith(name + "/"):
                    b = rec.get("budgets", {}).get(key, rec["budget"])
                    rows[key.split("/", 1)[1]] = (runs, b)
        # ncrrt's runs only: OMPL checks motions at 1 px and can clip a cell's corner
        found = [
            c
            for pl, (runs, _) in rows.items()
            if not pl.startswith("OMPL")
            for run in runs
            for _, c in run
        ]
        known = min([aa, *found])
        for pl, (runs, b) in rows.items():
            cells = []
            for m in marks:
                if m > b + 1e-9:
                    cells.append("")
                    continue
                col = [best_at(np.array([[s, 0, c] for s, c in run]), m) for run in runs]
                if 2 * sum(math.isfinite(c) for c in col) < len(col):
                    cells.append("-")
                    continue
                med = statistics.median(col)
                cells.append(f"{med:.1f} (+{100 * (med / known - 1):.1f}%)")
            hit = []
            for run in runs:
                t = next((s for s, c in run if c <= (1 + WITHIN) * known), math.inf)
                hit.append(t)
            n_hit = sum(math.isfinite(t) for t in hit)
            med_t = statistics.median(hit)
            t_cell = f"{med_t:.3f}" if math.isfinite(med_t) else f"> {b:g}"
            print(
                f"| {name} | {known:.1f} ({aa:.1f}) | {pl} | {' | '.join(cells)} | {t_cell} "
                f"| {n_hit}/{len(runs)} |"
            )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--side", choices=("ncrrt", "ompl", "report"), required=True)
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--budget", type=float, default=None, help="seconds per run")
    ap.add_argument(
        "--star-budget", type=float, default=None, help="ncrrt side: rrt-star's (else --budget)"
    )
    a = ap.parse_args()
    if a.side == "report":
        report()
        return
    if a.side == "ompl":
        try:
            import ompl  # noqa: F401
        except ImportError:
            raise SystemExit(
                "OMPL is not installed (pip install ompl): nothing to measure"
            ) from None
        rec = ompl_side(a.seeds, a.budget or 2.0)
    else:
        rec = ncrrt_side(a.seeds, a.budget or 0.5, a.star_budget or a.budget or 0.5)
    RECORDS.mkdir(exist_ok=True)
    record_path(a.side).write_bytes(gzip.compress(json.dumps(rec).encode(), mtime=0))
    print(f"wrote {record_path(a.side)}")


if __name__ == "__main__":
    main()
