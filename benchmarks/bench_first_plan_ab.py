"""The first plan's compile, source trees side by side, alternated (issue 17).

Run by hand:  python benchmarks/bench_first_plan_ab.py [--rounds 4] SRC [SRC ...]

Per round and source folder: one fresh process of ``ncrrt plan --planner rrt-basic`` on
an empty compile cache, its CPU seconds (user + sys, rusage of the child). The order of
the sources is reversed every other round, so that a slow phase of a shared machine
falls on each side alike (`bench_cold.py` runs its sources in one fixed order). Prints
each round and the median, range and values per source.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile


def first_plan_cpu(src: str) -> float:
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as cwd:
        env = {**os.environ, "PYTHONPATH": src, "NUMBA_CACHE_DIR": cache, "NCRRT_CACHE_DIR": cache}
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        cmd = [sys.executable, "-m", "ncrrt.cli", "plan", "--planner", "rrt-basic"]
        out = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode not in (0, 1):
        raise SystemExit(f"{src}: {out.stderr[-2000:]}")
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("src", nargs="+", help="source folders (their src/)")
    ap.add_argument("--rounds", type=int, default=4)
    args = ap.parse_args()
    for src in args.src:  # bytecode compiled ahead, as `pip install` does
        subprocess.run([sys.executable, "-m", "compileall", "-q", src], capture_output=True)
    got: dict[str, list[float]] = {s: [] for s in args.src}
    for r in range(args.rounds):
        for src in args.src if r % 2 == 0 else args.src[::-1]:
            got[src].append(first_plan_cpu(src))
        row = " ".join(f"{v[-1]:.2f}" for v in got.values())
        print(f"round {r}: {row}  (load {os.getloadavg()[0]:.1f})", flush=True)
    for src, v in got.items():
        values = " ".join(f"{x:.2f}" for x in v)
        print(f"{src}: median {statistics.median(v):.2f} ({min(v):.2f}-{max(v):.2f}): {values}")


if __name__ == "__main__":
    main()
