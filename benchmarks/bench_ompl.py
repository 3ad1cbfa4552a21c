"""Simplification and RRT* on the four shipped scenarios (issue 12, the closing note).

Run by hand: python benchmarks/bench_ompl.py [--trials 100] [--star-trials 10] [--time 0.3]

1. Simplification: for each paper planner, `trials` seeded runs per scenario; the mean
   raw length, the mean simplified length (`ncrrt.simplify` defaults: vertex reduction
   and 100 shortcuts; then with smoothing), how much shorter (mean of per-path ratios),
   the median simplification time, and how many simplified paths pass an exact re-check
   (every segment through the map's motion check).
2. RRT* against the RRT variants: rrt-star and ncrrt-star run `--time` seconds each,
   `star-trials` seeds; the median best cost at fixed times (from the progress trace;
   '-' while under half the runs have a solution), beside the RRT variants' median
   planning time and raw and simplified lengths (same seeds).
Timings are PlanResult.time_s (the compiled call); the machine's load shows in them.
"""

from __future__ import annotations

import argparse
import itertools
import statistics

import numpy as np

import ncrrt

SCENARIOS = ("scenario1", "scenario2", "scenario3", "scenario4")
PAPER = ("rrt-basic", "rrt-goal-bias", "rrt-goal-zoom", "ncrrt", "ncrrt-goal-bias")
TIMES = (0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3)


def exact(m, path) -> bool:
    return all(m.motion_free(a, b) for a, b in itertools.pairwise(path))


def length(p) -> float:
    return float(np.linalg.norm(np.diff(p, axis=0), axis=1).sum())


def simplification(trials: int) -> None:
    print("## Simplified against raw path lengths (mean over solved runs)\n")
    print(
        "| scenario | planner | solved | raw | simplified | shorter by | smoothed | "
        "shorter by | time (ms, median) | exact re-check |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for name in SCENARIOS:
        sc = ncrrt.load_scenario(name)
        for pl in PAPER:
            raw, simp, smo, t, ok = [], [], [], [], 0
            for seed in range(trials):
                r = ncrrt.plan(
                    sc.map, sc.start, sc.goal, planner=pl, seed=seed, simplify={"seed": seed}
                )
                if not r.success:
                    continue
                raw.append(r.length)
                simp.append(r.simplified_length)
                t.append(r.simplification_time)
                s2 = ncrrt.simplify(r, seed=seed, smooth=True)
                smo.append(length(s2))
                ok += exact(sc.map, r.simplified_path) and exact(sc.map, s2)
            if not raw:
                print(f"| {name} | {pl} | 0 | - | - | - | - | - | - | - |")
                continue
            raw_a, simp_a, smo_a = map(np.array, (raw, simp, smo))
            print(
                f"| {name} | {pl} | {len(raw)} | {raw_a.mean():.1f} | {simp_a.mean():.1f} | "
                f"{100 * (1 - simp_a / raw_a).mean():.1f}% | {smo_a.mean():.1f} | "
                f"{100 * (1 - smo_a / raw_a).mean():.1f}% | "
                f"{1e3 * statistics.median(t):.3f} | {ok}/{len(raw)} |"
            )


def star(trials: int, budget: float) -> None:
    print(f"\n## RRT* best cost against time ({trials} seeds, max_time {budget} s)\n")
    head = " | ".join(f"{t:g} s" for t in TIMES)
    print(f"| scenario | planner | {head} | iterations (median) |")
    print("|---|---|" + "---|" * len(TIMES) + "---|")
    for name in SCENARIOS:
        sc = ncrrt.load_scenario(name)
        for pl in ("rrt-star", "ncrrt-star"):
            curves, its = [], []
            for seed in range(trials):
                r = ncrrt.plan(sc.map, sc.start, sc.goal, planner=pl, seed=seed, max_time=budget)
                its.append(r.iterations)
                curves.append(r.best_cost)
            cells = []
            for t in TIMES:
                at = []
                for c in curves:
                    sel = c[c[:, 0] <= t]
                    at.append(sel[-1, 2] if len(sel) else np.inf)
                cells.append(f"{np.median(at):.1f}" if np.isfinite(np.median(at)) else "-")
            print(f"| {name} | {pl} | {' | '.join(cells)} | {int(np.median(its))} |")
        print(
            "\n| scenario | RRT variant | solved | time (ms, median) | length (median) | "
            "simplified (median) |"
        )
        print("|---|---|---|---|---|---|")
        for pl in PAPER:
            rs = [
                ncrrt.plan(sc.map, sc.start, sc.goal, planner=pl, seed=s, simplify={"seed": s})
                for s in range(trials)
            ]
            ok = [r for r in rs if r.success]
            if not ok:
                print(f"| {name} | {pl} | 0/{trials} | - | - | - |")
                continue
            print(
                f"| {name} | {pl} | {len(ok)}/{trials} | "
                f"{1e3 * statistics.median(r.time_s for r in ok):.2f} | "
                f"{statistics.median(r.length for r in ok):.1f} | "
                f"{statistics.median(r.simplified_length for r in ok):.1f} |"
            )
        print()


def scan_cost() -> None:
    print("\n## RRT* per-iteration time against tree size (linear near-set scan), S1\n")
    sc = ncrrt.load_scenario("scenario1")
    print("| iterations K | nodes | time (ms) | us per iteration |")
    print("|---|---|---|---|")
    for k in (1000, 2000, 5000):
        r = ncrrt.plan(sc.map, sc.start, sc.goal, planner="rrt-star", seed=0, max_iterations=k)
        b = ncrrt.plan(sc.map, sc.start, sc.goal, planner="rrt-basic", seed=0, max_iterations=k)
        print(
            f"| {k} | {r.tree_size} | {1e3 * r.time_s:.1f} | {1e6 * r.time_s / k:.1f} "
            f"(rrt-basic, stopping at its path: {1e6 * b.time_s / max(b.iterations, 1):.2f}) |"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--star-trials", type=int, default=10)
    ap.add_argument("--time", type=float, default=0.3)
    args = ap.parse_args()
    sc = ncrrt.load_scenario("scenario1")  # warm every entry first
    for pl in (*PAPER, "rrt-star", "ncrrt-star"):
        r = ncrrt.plan(sc.map, sc.start, sc.goal, planner=pl, seed=0, max_iterations=50)
        ncrrt.simplify(r.nodes[:3], sc.map)
    simplification(args.trials)
    star(args.star_trials, args.time)
    scan_cost()


if __name__ == "__main__":
    main()
