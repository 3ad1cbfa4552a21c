"""Speed of the planning core (issue 2, item 9). Run by hand: python benchmarks/bench_core.py

Prints, for each planner on a 500 x 500 map with the paper's parameters, the median over
seeded runs of planning time per iteration, and the ratio of NCRRT (both narrow tests),
RRT-Connect and dynamic-domain RRT to rrt-basic measured in the same run (issue 8 asks
RRT-Connect for at most 1.5x). Then a 100,000-iteration run on a 2000 x 2000 map.
The map: a wall with one narrow slit on the short route, as the paper's scenarios have.
Timings are the compiled call alone (PlanResult.time_s); the compile cache is warmed first.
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
    print(f"map 500 x 500 (demo), {args.runs} seeded runs per planner, paper's parameters")
    print(f"{'planner':34s} {'us/iter':>8s} {'iters':>6s} {'tree':>6s} {'success':>8s}")
    medians = {}
    for name, kw in configs:
        per_iter, iters, tree, ok = [], [], [], 0
        for seed in range(args.runs):
            r = ncrrt.plan(m, start, goal, planner=name, seed=seed, **kw)
            per_iter.append(r.time_s / r.iterations)
            iters.append(r.iterations)
            tree.append(r.tree_size)
            ok += r.success
        label = name + "".join(f" ({k}={v})" for k, v in kw.items())
        medians[label] = statistics.median(per_iter) * 1e6
        print(
            f"{label:34s} {medians[label]:8.3f} {statistics.median(iters):6.0f} "
            f"{statistics.median(tree):6.0f} {ok / args.runs:8.2f}"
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
    print(f"ratio rrt-connect / rrt-basic (per iteration): {medians['rrt-connect'] / base:.2f}")
    print(f"ratio rrt-dd / rrt-basic (per iteration):      {medians['rrt-dd'] / base:.2f}")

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
