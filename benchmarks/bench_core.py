"""Speed of the planning core (issue 2, item 9). Run by hand: python benchmarks/bench_core.py

Prints, for each planner on a 500 x 500 map with the paper's parameters, the median over
seeded runs of planning time per iteration, and the ratio of NCRRT (both narrow tests),
RRT-Connect and dynamic-domain RRT to rrt-basic measured in the same run (issue 8 asks
RRT-Connect for at most 1.5x). Then a 100,000-iteration run on a 2000 x 2000 map.
The map: a wall with one narrow slit on the short route, as the paper's scenarios have.
Timings are the compiled call alone (PlanResult.time_s), the least of --repeat runs of
each seed; the compile cache is warmed first.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import ncrrt


def bench_map() -> tuple[np.ndarray, tuple, tuple]:
    m = ncrrt.demo_map()
    return m, (60.0, 250.0), (440.0, 250.0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=200, help="seeded runs per planner (>= 100)")
    ap.add_argument(
        "--repeat", type=int, default=3, help="timed runs per seed; the least counts (>= 1)"
    )
    args = ap.parse_args()
    m, start, goal = bench_map()
    configs = [
        ("rrt-basic", {}),
        ("rrt-goal-bias", {}),
        ("rrt-goal-zoom", {}),
        ("ncrrt", {}),
        ("ncrrt", {"early_stop": False}),
        ("ncrrt", {"narrow_test": "map"}),
        ("ncrrt-goal-bias", {}),
        ("ncrrt-goal-bias", {"narrow_test": "map"}),
        ("rrt-connect", {}),
        ("ncrrt-connect", {}),
        ("rrt-dd", {}),
        ("ncrrt-dd", {}),
    ]
    m.narrowness(20.0)  # computed once per map, outside the timed calls
    for name, kw in configs:  # warm the compile cache
        ncrrt.plan(m, start, goal, planner=name, seed=0, **kw)
    print(
        f"map 500 x 500 (demo), {args.runs} seeded runs per planner (least of {args.repeat} "
        f"per seed), paper's parameters"
    )
    print(
        f"{'planner':34s} {'us/iter':>8s} {'us/plan':>8s} {'iters':>6s} {'tree':>6s} "
        f"{'success':>8s}"
    )
    # the planners take turns on each seed, so load from other processes on a shared
    # machine falls on all of them alike; each seed's time is the least of --repeat
    # identical runs (the same seed gives the same tree), which filters out that load
    runs: dict[int, list] = {i: [] for i in range(len(configs))}
    times: dict[int, list] = {i: [] for i in range(len(configs))}
    for seed in range(args.runs):
        for i, (name, kw) in enumerate(configs):
            rs = [
                ncrrt.plan(m, start, goal, planner=name, seed=seed, **kw)
                for _ in range(args.repeat)
            ]
            runs[i].append(rs[0])
            times[i].append(min(r.time_s for r in rs))
    medians = {}
    per_plan = {}
    for i, (name, kw) in enumerate(configs):
        rs = runs[i]
        label = name + "".join(f" ({k}={v})" for k, v in kw.items())
        medians[label] = (
            statistics.median(t / r.iterations for t, r in zip(times[i], rs, strict=True)) * 1e6
        )
        per_plan[label] = statistics.median(times[i]) * 1e6
        print(
            f"{label:34s} {medians[label]:8.3f} {per_plan[label]:8.1f} "
            f"{statistics.median(r.iterations for r in rs):6.0f} "
            f"{statistics.median(r.tree_size for r in rs):6.0f} "
            f"{sum(r.success for r in rs) / args.runs:8.2f}"
        )
    base = medians["rrt-basic"]
    print(
        f"ratio ncrrt (narrowness map) / rrt-basic:     "
        f"{medians['ncrrt (narrow_test=map)'] / base:.2f}"
    )
    print(f"ratio ncrrt (paper's cluster test) / rrt-basic: {medians['ncrrt'] / base:.2f}")
    print(
        f"ratio ncrrt (cluster test, no early stop) / rrt-basic: "
        f"{medians['ncrrt (early_stop=False)'] / base:.2f}"
    )
    # one iteration of rrt-connect is one EXTEND plus a whole CONNECT (target: <= 1.5x)
    pb = per_plan["rrt-basic"]
    # the per-call cost (a plan with start == goal: no iteration) weighs more on the
    # per-iteration figure of a planner that needs fewer iterations; net of it, the ratio
    # is that of the loops alone
    net = {}
    for name in ("rrt-basic", "rrt-connect", "rrt-dd"):
        i = next(j for j, (n, kw) in enumerate(configs) if n == name and not kw)
        fixed = statistics.median(
            min(
                ncrrt.plan(m, start, start, planner=name, seed=seed).time_s
                for _ in range(args.repeat)
            )
            for seed in range(50)
        )
        net[name] = statistics.median(
            (t - fixed) / r.iterations for t, r in zip(times[i], runs[i], strict=True)
        )
        print(f"{name}: per call (start == goal) {fixed * 1e6:.2f} us")
    for name in ("rrt-connect", "rrt-dd"):
        print(
            f"ratio {name} / rrt-basic: per iteration {medians[name] / base:.2f}, "
            f"net of the per-call cost {net[name] / net['rrt-basic']:.2f}, "
            f"per plan {per_plan[name] / pb:.2f}"
        )

    big = np.zeros((2000, 2000), dtype=bool)
    big[0:1800, 990:1010] = True
    t0 = time.perf_counter()
    r = ncrrt.plan(
        big, (10, 10), (1990, 10), planner="rrt-basic", seed=0, step=5.0, max_iterations=100_000
    )
    wall = time.perf_counter() - t0
    print(
        f"2000 x 2000 map, 100,000 iterations budget: {r.iterations} iterations, tree "
        f"{r.tree_size} nodes, planning {r.time_s:.2f} s (wall {wall:.2f} s), {r.status}"
    )


if __name__ == "__main__":
    main()
