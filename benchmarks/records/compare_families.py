"""The two-tree and dynamic-domain planners beside the paper's, on the shipped scenarios.
Run by hand: python benchmarks/records/compare_families.py [--seeds 100]

Per scenario and planner: success, short-route fraction of the successes, and median
planning time, at the paper's step (20) and K = 1500.
"""

from __future__ import annotations

import argparse
import statistics

import ncrrt
from ncrrt.scenario import scenarios

PLANNERS = ("rrt-basic", "rrt-connect", "ncrrt", "ncrrt-connect", "rrt-dd", "ncrrt-dd")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=100)
    args = ap.parse_args()
    print(f"{'scenario':10s} {'planner':14s} {'success':>8s} {'short':>6s} {'ms':>7s}")
    for name, sc in scenarios().items():
        for pl in PLANNERS:
            rs = [
                ncrrt.plan(sc.map, sc.start, sc.goal, planner=pl, seed=s, step=20.0)
                for s in range(args.seeds)
            ]
            ok = [r for r in rs if r.success]
            short = sum(sc.route_of(r.path) == "short" for r in ok) / max(1, len(ok))
            print(
                f"{name:10s} {pl:14s} {len(ok) / len(rs):8.2f} {short:6.2f} "
                f"{statistics.median(r.time_s for r in rs) * 1e3:7.3f}"
            )


if __name__ == "__main__":
    main()
