"""Call overhead per world kind, two versions side by side (issue 17, "call overhead").

Run by hand: python benchmarks/bench_overhead_kinds.py --src OLD/src NEW/src [--rounds 2]
[--seeds 100]

For each round and each source folder (on PYTHONPATH, alternated so that the machine's
load falls on both), rrt-basic is planned on each world kind (the grid scenario1, a box
with a numba validity function, the arm of arm-slot-2, the footprint of piano-door) with
the same start, goal (tuples) and parameters for seeds 0..N-1, as a seed sweep calls it;
it prints per kind the median time spent outside the compiled call (wall of
``ncrrt.plan`` minus ``PlanResult.time_s``) and the median of wall / time_s.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys

_ONE = r"""
import statistics, sys, time
import ncrrt
from numba import njit

@njit(cache=False)  # a -c script has no file to cache by
def free(p):
    return not (4.0 <= p[0] <= 6.0 and p[1] <= 7.0)

seeds = int(sys.argv[1])
cases = {"grid": ("scenario1", {}), "box-numba": (None, {"step": 0.5}),
         "arm": ("arm-slot-2", {}), "footprint": ("piano-door", {})}
out = []
for kind, (name, kw) in cases.items():
    if name is None:
        sp, s, g = ncrrt.BoxSpace([0, 0], [10, 10], is_free_fn=free), (1.0, 1.0), (9.0, 1.0)
    else:
        sc = ncrrt.load_scenario(name)
        sp, s, g = sc.map, tuple(map(float, sc.start)), tuple(map(float, sc.goal))
    ncrrt.plan(sp, s, g, planner="rrt-basic", seed=0, **kw)
    extra, ratio = [], []
    for seed in range(seeds):
        t0 = time.perf_counter()
        r = ncrrt.plan(sp, s, g, planner="rrt-basic", seed=seed, **kw)
        w = time.perf_counter() - t0
        extra.append(w - r.time_s)
        ratio.append(w / r.time_s)
    out.append(f"{kind} {statistics.median(extra) * 1e6:.1f} us outside, "
               f"wall/time_s {statistics.median(ratio):.3f}")
print(" | ".join(out))
"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--src", nargs="+", required=True, help="source folders to compare")
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--seeds", type=int, default=100)
    args = ap.parse_args()
    for _ in range(args.rounds):
        for src in args.src:
            env = {**os.environ, "PYTHONPATH": src}
            out = subprocess.run(
                [sys.executable, "-c", _ONE, str(args.seeds)],
                env=env,
                capture_output=True,
                text=True,
                check=True,
            )
            print(f"{src}: {out.stdout.strip()}")


if __name__ == "__main__":
    main()
