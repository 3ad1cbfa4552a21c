"""Sweep a sampler parameter on the shipped scenarios (issue 8: defaults are measured).

    python scripts/sweep_samplers.py --db sweep.db --trials 100 \\
        --planner bridge-rrt --param bridge_sigma --values 5 10 15 20 30

runs one `ncrrt bench` per value (bench name ``sweep-PLANNER-PARAM-VALUE``, the same
seeds for every value) and prints a markdown table: per value, the short-route fraction
of successful runs on each scenario, the worst of them, the lowest success rate and the
median time and collision checks per plan over all scenarios. `--fixed` sets other
parameters of the planner for every value (e.g. ``alpha=2``).
"""

from __future__ import annotations

import argparse
import statistics

import numpy as np

from ncrrt.bench import bench
from ncrrt.report import load
from ncrrt.scenario import SHIPPED


def sweep(db, planner, param, values, trials, fixed=(), workers=-1):
    """One row per value: (value, short per scenario, worst short, worst success,
    median time s, median checks)."""
    rows = []
    for v in values:
        name = f"sweep-{planner}-{param}-{v}" + "".join(f"-{f}" for f in fixed)
        sets = [f"{planner}.{param}={v}", *(f"{planner}.{f}" for f in fixed)]
        bench(
            db,
            planners=[planner],
            trials=trials,
            settings=sets,
            name=name,
            workers=workers,
            progress=False,
        )
        _, cells = load(db, name)
        shorts, succ, times, checks = [], [], [], []
        for sc in SHIPPED:
            c = cells[(sc, planner)]
            shorts.append(c.stats["short"])
            succ.append(c.stats["success_rate"])
            times.extend(c.times)
            checks.extend(c.checks)
        rows.append(
            (v, shorts, min(shorts), min(succ), statistics.median(times), float(np.median(checks)))
        )
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--db", default="sweep.db")
    ap.add_argument("--planner", required=True)
    ap.add_argument("--param", required=True)
    ap.add_argument("--values", nargs="+", required=True)
    ap.add_argument("--fixed", nargs="*", default=[], metavar="PARAM=VALUE")
    ap.add_argument("--trials", type=int, default=100)
    ap.add_argument("--workers", type=int, default=-1)
    args = ap.parse_args()
    rows = sweep(
        args.db, args.planner, args.param, args.values, args.trials, args.fixed, args.workers
    )
    fixed = f" ({', '.join(args.fixed)})" if args.fixed else ""
    print(f"{args.planner}{fixed}, {args.trials} trials per scenario")
    print(
        f"| {args.param} | S1 | S2 | S3 | S4 | worst short | worst success | "
        "median time (ms) | median checks |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for v, shorts, worst, succ, t, ch in rows:
        s = " | ".join(f"{x:.2f}" for x in shorts)
        print(f"| {v} | {s} | {worst:.2f} | {succ:.2f} | {t * 1e3:.2f} | {ch:.0f} |")


if __name__ == "__main__":
    main()
