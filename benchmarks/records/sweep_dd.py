"""Sweep of rrt-dd's dd_radius_steps (R / step) on the shipped scenarios. Run by hand:
python benchmarks/records/sweep_dd.py [--seeds 100]

Prints, per scenario and R / step, success, short-route fraction (of successes), median
iterations and median planning time, at the paper's step (20) and K = 1500, with
rrt-basic (an infinite domain) as the last row.
"""

from __future__ import annotations

import argparse
import statistics

import ncrrt
from ncrrt.scenario import scenarios


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, default=100)
    ap.add_argument("--values", default="1,2,4,8,16")
    args = ap.parse_args()
    values = [float(v) for v in args.values.split(",")]
    print(f"{'scenario':10s} {'R/step':>7s} {'success':>8s} {'short':>6s} {'iters':>6s} {'ms':>6s}")
    for name, sc in scenarios().items():
        for v in [*values, None]:
            kw = {"planner": "rrt-basic"} if v is None else {"planner": "rrt-dd"}
            if v is not None:
                kw["dd_radius_steps"] = v
            rs = [
                ncrrt.plan(sc.map, sc.start, sc.goal, seed=s, step=20.0, max_iterations=1500, **kw)
                for s in range(args.seeds)
            ]
            ok = [r for r in rs if r.success]
            short = sum(sc.route_of(r.path) == "short" for r in ok) / max(1, len(ok))
            print(
                f"{name:10s} {'rrt' if v is None else f'{v:g}':>7s} {len(ok) / len(rs):8.2f} "
                f"{short:6.2f} {statistics.median(r.iterations for r in rs):6.0f} "
                f"{statistics.median(r.time_s for r in rs) * 1e3:6.3f}"
            )


if __name__ == "__main__":
    main()
