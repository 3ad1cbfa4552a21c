"""Speed of the C-space worlds (issue 11). Run by hand: python benchmarks/bench_cspace.py

1. Per-iteration time (PlanResult.time_s / iterations) of rrt-basic on each C-space
   scenario against rrt-basic on scenario1, in one process with the runs interleaved
   (seed r of every problem back to back). The figure reported, and bounded by the issue
   (7-link arm: at most 10x), is the median over seeds of the per-seed ratio, so a change
   in the machine's load falls on both sides of each ratio.
2. Batch Python validity on examples/boxes_3d.py: per-iteration time of a plain-Python
   validity function over (m, 3) arrays against the numba one (same trees), for
   rrt-basic and ncrrt.

Timings are the compiled call alone; the compile cache is warmed first by one plan.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
from pathlib import Path

import ncrrt
from ncrrt.scenario import CSPACE


def boxes_example():
    path = Path(__file__).resolve().parent.parent / "examples" / "boxes_3d.py"
    spec = importlib.util.spec_from_file_location("boxes_3d", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--runs", type=int, default=20, help="seeded runs per measurement")
    ap.add_argument("--iterations", type=int, default=5000, help="iteration budget per run")
    args = ap.parse_args()
    k = args.iterations
    # interleaved: run r of every problem back to back, so a change in the machine's load
    # falls on all of them alike
    problems = [("scenario1", ncrrt.load_scenario("scenario1"))]
    problems += [(n, ncrrt.load_scenario(n)) for n in CSPACE]
    per: dict[str, list[float]] = {n: [] for n, _ in problems}
    ok: dict[str, int] = dict.fromkeys(per, 0)
    for _, sc in problems:  # warm
        ncrrt.plan(sc.map, sc.start, sc.goal, planner="rrt-basic", seed=10_000, max_iterations=k)
    for seed in range(args.runs):
        for n, sc in problems:
            r = ncrrt.plan(
                sc.map, sc.start, sc.goal, planner="rrt-basic", seed=seed, max_iterations=k
            )
            per[n].append(r.time_s / max(1, r.iterations) * 1e6)
            ok[n] += r.success
    base = per["scenario1"]
    print(f"rrt-basic, {args.runs} interleaved runs each, K={k}")
    print(f"{'scenario':<12} {'us/iteration':>12} {'x scenario1':>12} {'success':>8}")
    for n, _ in problems:
        ratio = statistics.median(a / b for a, b in zip(per[n], base, strict=True))
        t = statistics.median(per[n])
        print(f"{n:<12} {t:12.3f} {ratio:12.1f} {ok[n] / args.runs:8.2f}")
    print("x scenario1: the median over seeds of the interleaved per-seed ratio")

    mod = boxes_example()
    start, goal = (0.1, 0.5, 0.5), (0.9, 0.5, 0.5)
    fast = ncrrt.BoxSpace([0, 0, 0], [1, 1, 1], mod.free, resolution=mod.RES)
    slow = ncrrt.BoxSpace([0, 0, 0], [1, 1, 1], mod.free_python, resolution=mod.RES)
    print("batch Python validity, examples/boxes_3d.py (step 0.05, K=20000), interleaved:")
    for planner, extra in (("rrt-basic", {}), ("ncrrt", {"radius": 0.05})):
        p = {"step": 0.05, "max_iterations": 20000, **extra}
        for sp in (fast, slow):  # warm
            ncrrt.plan(sp, start, goal, planner=planner, seed=10_000, **p)
        tf, ts = [], []
        for seed in range(args.runs):
            a = ncrrt.plan(fast, start, goal, planner=planner, seed=seed, **p)
            b = ncrrt.plan(slow, start, goal, planner=planner, seed=seed, **p)
            tf.append(a.time_s / max(1, a.iterations) * 1e6)
            ts.append(b.time_s / max(1, b.iterations) * 1e6)
        ratio = statistics.median(y / x for x, y in zip(tf, ts, strict=True))
        print(
            f"  {planner:<10} numba {statistics.median(tf):8.2f} us/it, python "
            f"{statistics.median(ts):8.2f} us/it: {ratio:6.1f}x (median per-seed ratio)"
        )


if __name__ == "__main__":
    main()
