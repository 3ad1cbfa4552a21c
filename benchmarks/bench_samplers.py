"""Per-iteration cost of the narrow-passage samplers' planners against rrt-basic (issue 8).
Run by hand: python benchmarks/bench_samplers.py [--runs 100] [--scenario scenario1]

For each planner: the median over seeded runs of planning time per iteration (the
compiled call alone, PlanResult.time_s / iterations) and of collision checks per
iteration, with the paper's parameters and each planner's defaults; then each planner's
ratio to rrt-basic, all measured in this one run. The compile cache and each map's
prepared data (narrowness map, bridge map) are warmed before timing. Planners from
other branches (rrt-connect and friends) are included when they are registered.
"""

from __future__ import annotations

import argparse
import statistics

import ncrrt
from ncrrt.scenario import load_scenario

PLANNERS = (
    "rrt-basic",
    "ncrrt",
    "bridge-rrt",
    "gaussian-rrt",
    "obstacle-rrt",
    "rrt-goal-zoom-msl",
    "ncrrt-bridge",
    "rrt-connect",
    "ncrrt-connect",
    "bridge-connect",
    "ncrrt-bridge-connect",
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=100, help="seeded runs per planner")
    ap.add_argument("--scenario", default="scenario1", help="shipped scenario or JSON file")
    args = ap.parse_args()
    sc = load_scenario(args.scenario)
    names = [p for p in PLANNERS if p in ncrrt.planners()]
    for p in names:  # warm the compile cache and the map's prepared data
        ncrrt.plan(sc.map, sc.start, sc.goal, planner=p, seed=0)
    print(f"{sc.name}, {args.runs} seeded runs per planner, each planner's defaults")
    print(f"{'planner':20s} {'us/iter':>9s} {'checks/iter':>12s} {'iters':>6s} {'success':>8s}")
    per = {}
    for p in names:
        t, c, iters, ok = [], [], [], 0
        for seed in range(args.runs):
            r = ncrrt.plan(sc.map, sc.start, sc.goal, planner=p, seed=seed)
            n = max(r.iterations, 1)
            t.append(r.time_s / n)
            c.append((r.counts["point_checks"] + r.counts["motion_checks"]) / n)
            iters.append(r.iterations)
            ok += r.success
        per[p] = statistics.median(t) * 1e6
        print(
            f"{p:20s} {per[p]:9.3f} {statistics.median(c):12.1f} "
            f"{statistics.median(iters):6.0f} {ok / args.runs:8.2f}"
        )
    base = per["rrt-basic"]
    for p in names[1:]:
        print(f"ratio {p} / rrt-basic (time per iteration): {per[p] / base:.2f}")


if __name__ == "__main__":
    main()
