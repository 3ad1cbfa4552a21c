"""Loop speed and call overhead of two versions side by side (issue 17's speed targets).

Run by hand: python benchmarks/bench_speed_ab.py --src OLD/src NEW/src [--rounds 2]

For each round and each source folder (on PYTHONPATH, alternated so that the machine's
load falls on both): the median over 150 seeds of the planning time per iteration (best of
3 runs per seed; `PlanResult.time_s`) for rrt-basic, rrt-connect and ncrrt on the demo
map, then, for rrt-basic on scenario1 at K = 1500 over 300 seeds, the median time spent
outside the compiled loop (wall - time_s) and the median of wall / time_s.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys

_ONE = r"""
import statistics, time
import ncrrt
m = ncrrt.demo_map()
s, g = (60.0, 250.0), (440.0, 250.0)
out = []
for name in ("rrt-basic", "rrt-connect", "ncrrt"):
    ncrrt.plan(m, s, g, planner=name, seed=0)
    per = []
    for seed in range(150):
        best = min(ncrrt.plan(m, s, g, planner=name, seed=seed).time_s for _ in range(3))
        r = ncrrt.plan(m, s, g, planner=name, seed=seed)
        per.append(best / max(1, r.iterations))
    out.append(f"{name} {statistics.median(per) * 1e6:.3f} us/iteration")
sc = ncrrt.load_scenario("scenario1")
ncrrt.plan(sc.map, sc.start, sc.goal, planner="rrt-basic", seed=0)
extra, ratio = [], []
for seed in range(300):
    t0 = time.perf_counter()
    r = ncrrt.plan(sc.map, sc.start, sc.goal, planner="rrt-basic", seed=seed)
    w = time.perf_counter() - t0
    extra.append(w - r.time_s)
    ratio.append(w / r.time_s)
out.append(f"scenario1 rrt-basic: {statistics.median(extra) * 1e6:.1f} us outside the loop")
out.append(f"wall/time_s {statistics.median(ratio):.3f}")
print(" | ".join(out))
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--src", nargs="+", required=True, help="source folders to compare")
    ap.add_argument("--rounds", type=int, default=2)
    args = ap.parse_args()
    for _ in range(args.rounds):
        for src in args.src:
            env = {**os.environ, "PYTHONPATH": src}
            out = subprocess.run(
                [sys.executable, "-c", _ONE], env=env, capture_output=True, text=True, check=True
            )
            print(f"{src}: {out.stdout.strip()}")


if __name__ == "__main__":
    main()
