"""How far a timed run goes past its ``max_time`` (issue 22, item 4: within 2%).

Run by hand:  python benchmarks/bench_max_time.py [--seeds 20] [--budgets 0.05 0.14 1]
                  [--planner rrt-star] [--against OTHER/src]

For each budget, `seeds` runs (seed i on scenario S1-S4 in turn, i = 0..seeds-1) of
the planner with only a time budget (``max_time``; max_iterations then unlimited). Per
run, three figures against the budget:

- ``time_s``: `PlanResult.time_s`, the compiled call as `plan` times it (the family's
  entry, its allocation and its path extraction included);
- ``wall``: the whole ``plan()`` call (the result built, the tree copied out).

Printed per budget: median and largest overshoot in percent of the budget, for
``time_s`` and for ``wall``, and how many runs were more than 2% over. The machine's
load shows in these figures (a process descheduled for a few milliseconds past its
deadline overshoots by that much whatever the loop does): the CPU time of the call
(``cpu``, the process's CPU seconds over the call) is printed beside, and a run whose
wall overshoot is much larger than its CPU overshoot was waiting for a core.
``--against SRC`` runs each run a second time right after, with the source tree SRC
(a worker process of this script), and prints its rows beside: a before/after measured
in one run.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import ncrrt

SCENARIOS = ("scenario1", "scenario2", "scenario3", "scenario4")


def one(sc, planner: str, seed: int, budget: float) -> tuple[float, float, float]:
    """(time_s, wall, cpu) seconds of one timed run."""
    c0 = time.process_time()
    t0 = time.perf_counter()
    r = ncrrt.plan(sc.map, sc.start, sc.goal, planner=planner, seed=seed, max_time=budget)
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    assert r.stop_reason in (None, "time"), r.stop_reason
    return r.time_s, wall, cpu


class Against:
    """The same runs with another source tree (``--against SRC``): a worker process of
    this script with SRC first on the path and a compile cache of its own, one run at a
    time, so that its runs and this process's alternate and see the same load."""

    def __init__(self, src: str, planner: str) -> None:
        env = dict(os.environ, PYTHONPATH=os.path.abspath(src))
        env["NCRRT_CACHE_DIR"] = os.path.join(
            os.environ.get("NCRRT_CACHE_DIR") or tempfile.mkdtemp(), "against"
        )
        self.proc = subprocess.Popen(
            [sys.executable, os.path.abspath(__file__), "--worker", "--planner", planner],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env=env,
        )

    def run(self, si: int, seed: int, budget: float) -> tuple[float, float, float]:
        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(json.dumps([si, seed, budget]) + "\n")
        self.proc.stdin.flush()
        return tuple(json.loads(self.proc.stdout.readline()))

    def close(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait()


def worker(planner: str, scs) -> None:
    """``--worker``: read [scenario index, seed, budget] lines, answer [time_s, wall, cpu]."""
    for line in sys.stdin:
        si, seed, budget = json.loads(line)
        print(json.dumps(one(scs[si], planner, seed, budget)), flush=True)


def measure(planner: str, budget: float, seeds: int, scs, against) -> dict:
    """Overshoots (percent of `budget`) of `seeds` runs: {side: {time_s, wall, cpu}}."""
    sides = ("this", "against") if against else ("this",)
    out = {side: {"time_s": [], "wall": [], "cpu": []} for side in sides}
    for seed in range(seeds):
        si = seed % len(scs)
        got = {"this": one(scs[si], planner, seed, budget)}
        if against:
            got["against"] = against.run(si, seed, budget)
        for side, vals in got.items():
            for key, v in zip(("time_s", "wall", "cpu"), vals, strict=True):
                out[side][key].append(100.0 * (v / budget - 1.0))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--budgets", type=float, nargs="+", default=[0.05, 0.14, 1.0])
    ap.add_argument("--planner", default="rrt-star")
    ap.add_argument(
        "--against",
        metavar="SRC",
        default=None,
        help="alternate every run with the same run of another source tree (its src folder)",
    )
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    scs = [ncrrt.load_scenario(n) for n in SCENARIOS]
    for sc in scs:  # compiled (and the scenario's first call made) before any timing
        ncrrt.plan(sc.map, sc.start, sc.goal, planner=a.planner, seed=0, max_time=0.01)
    if a.worker:
        worker(a.planner, scs)
        return
    against = Against(a.against, a.planner) if a.against else None
    print(f"## {a.planner}: overshoot of max_time, {a.seeds} runs per budget (S1-S4 in turn)\n")
    if against:
        print(f"Each run alternated with the same run of {a.against} (rows 'against').\n")
    print(
        "| max_time (s) | source | time_s median | time_s max | > 2% | wall median | wall max "
        "| > 2% | cpu median | cpu max |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for budget in a.budgets:
        for side, o in measure(a.planner, budget, a.seeds, scs, against).items():
            cells = []
            for key in ("time_s", "wall", "cpu"):
                v = o[key]
                cells += [f"{statistics.median(v):+.2f}%", f"{max(v):+.2f}%"]
                if key != "cpu":
                    cells.append(str(sum(1 for x in v if x > 2.0)))
            print(f"| {budget:g} | {side} | " + " | ".join(cells) + " |")
    if against:
        against.close()
    print(
        "\ncpu: the process's CPU time over the plan() call; a wall overshoot well above "
        "it is time spent waiting for a core (the machine's load), not the loop's."
    )


if __name__ == "__main__":
    main()
