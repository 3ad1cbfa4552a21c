"""Call overhead and cold start of `plan()` (issue 7, items 9 and 10).

Run by hand: python benchmarks/bench_overhead.py [--calls 1000] [--no-cold]

1. Call overhead: the wall time of a `plan()` call minus the compiled call's own time
   (`PlanResult.time_s`), median over `--calls` calls, for a one-iteration plan on the demo
   map (grid) with rrt-basic, ncrrt and ncrrt with the narrowness map; then the ratio of
   wall time to `time_s` for typical plans on the shipped scenarios (paper's parameters).
2. Cold start: `ncrrt plan` in a fresh process with an empty numba cache (a new
   NUMBA_CACHE_DIR, so nothing compiled is on disk), once per planner, and once warm.
   Wall time and the process's CPU time (the steadier figure when the machine is shared).
3. Ctrl-C: how long `ncrrt plan` takes to exit (code 130) after SIGINT in a long plan.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

import ncrrt


def overhead(calls: int) -> None:
    m = ncrrt.demo_map()
    start, goal = (60.0, 250.0), (440.0, 250.0)
    print(f"call overhead: wall - time_s, median of {calls} calls (demo map, 1 iteration)")
    for name, kw in (("rrt-basic", {}), ("ncrrt", {}), ("ncrrt", {"narrow_test": "map"})):
        ncrrt.plan(m, start, goal, planner=name, seed=0, max_iterations=1, **kw)  # warm
        extra = []
        for seed in range(calls):
            t0 = time.perf_counter()
            r = ncrrt.plan(m, start, goal, planner=name, seed=seed, max_iterations=1, **kw)
            extra.append(time.perf_counter() - t0 - r.time_s)
        label = name + "".join(f" ({k}={v})" for k, v in kw.items())
        print(f"  {label:28s} {statistics.median(extra) * 1e6:8.1f} us outside the loop")
    print("wall / time_s on the shipped scenarios, median of 200 plans (paper's parameters)")
    for sc_name in ("scenario1", "scenario2", "scenario3", "scenario4"):
        sc = ncrrt.load_scenario(sc_name)
        for name in ("rrt-basic", "ncrrt"):
            ratios = []
            for seed in range(200):
                t0 = time.perf_counter()
                r = ncrrt.plan(sc.map, sc.start, sc.goal, planner=name, seed=seed)
                ratios.append((time.perf_counter() - t0) / r.time_s)
            print(f"  {sc_name} {name:10s} {statistics.median(ratios):6.2f}")


def cold(planners: list[str]) -> None:
    print("cold start: `ncrrt plan --planner P` in a fresh process, empty numba cache")
    for name in planners:
        with tempfile.TemporaryDirectory() as cache:
            env = {**os.environ, "NUMBA_CACHE_DIR": cache}
            cmd = [sys.executable, "-m", "ncrrt.cli", "plan", "--planner", name]
            c0, t0 = _child_cpu(), time.perf_counter()
            subprocess.run(cmd, env=env, check=False, capture_output=True)
            first, first_cpu = time.perf_counter() - t0, _child_cpu() - c0
            t0 = time.perf_counter()
            subprocess.run(cmd, env=env, check=False, capture_output=True)
            warm = time.perf_counter() - t0
        print(f"  {name:18s} cold {first:6.1f} s (cpu {first_cpu:5.1f} s)   warm {warm:5.2f} s")


def _child_cpu() -> float:
    """CPU seconds (user + system) of the finished child processes: steadier than wall
    time on a shared machine."""
    import resource

    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def interrupt_latency(repeats: int = 3) -> None:
    import signal

    import numpy as np
    from PIL import Image

    print("Ctrl-C: seconds from SIGINT to exit 130 in a long plan (50M-iteration budget)")
    with tempfile.TemporaryDirectory() as tmp:
        walled = np.full((400, 400), 255, np.uint8)
        walled[:, 200] = 0
        png = os.path.join(tmp, "wall.png")
        Image.fromarray(walled).save(png)
        cmd = [
            sys.executable,
            "-m",
            "ncrrt.cli",
            "plan",
            png,
            "--start",
            "10.5,200.5",
            "--goal",
            "390.5,200.5",
            "--planner",
            "rrt-basic",
            "--iterations",
            "50000000",
            "--step",
            "2",
        ]
        env = {**os.environ, "NCRRT_MEMORY_LIMIT": "none"}
        waits = []
        for _ in range(repeats):
            proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
            time.sleep(5.0)
            t0 = time.perf_counter()
            proc.send_signal(signal.SIGINT)
            proc.communicate(timeout=60)
            waits.append(time.perf_counter() - t0)
            assert proc.returncode == 130
        print(f"  median {statistics.median(waits):.2f} s over {repeats} (process exit included)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--calls", type=int, default=1000)
    ap.add_argument("--no-cold", action="store_true", help="skip the cold-start runs")
    ap.add_argument("--planners", default="rrt-basic,ncrrt,rrt-goal-zoom")
    args = ap.parse_args()
    overhead(args.calls)
    interrupt_latency()
    if not args.no_cold:
        cold(args.planners.split(","))


if __name__ == "__main__":
    main()
