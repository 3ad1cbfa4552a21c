"""What a first `ncrrt.simplify` compiles: CPU seconds, whole and unit by unit.

Run by hand from the repository's root:

    python benchmarks/bench_simplify_compile.py [--repeats 3] [--src PATH ...]
    python benchmarks/bench_simplify_compile.py --units grid|car [--src PATH]
    python benchmarks/bench_simplify_compile.py --suite [--repeats 3] [--src PATH ...]

Two cases, each in a fresh process with an empty cache (new NCRRT_CACHE_DIR and
NUMBA_CACHE_DIR): grid, a first ``simplify(result, smooth=True)`` of an rrt-basic path on
the demo map (what the suite's warm-up task "grid-simplify" runs); car, a first
``simplify`` of the paths of rrt-goal-bias on the three car spaces of `tests/_warm.py`
(its "car-simplify"). The plans run first and are not counted: the figure is the CPU
(user + sys) of the simplify calls alone. Each case then runs again in a second process
on the cache the first left (what loading costs). With several `--src` folders the
cases are alternated (the order reversed every other round), medians of `--repeats`.

`--suite` runs the test suite's warm-up tasks "grid-simplify" and "car-simplify"
(`tests/_warm.py` beside each `--src`) as the suite's session start does, in one fresh
process on an empty cache, after every task they follow (in the schedule's order, one
at a time here): the CPU seconds of each of the two, medians of `--repeats`.

`--units` lists the units the first simplify compiles (numba's ``numba:compile``
events; cfuncs timed around `CFunc._compile_uncached`): exclusive CPU seconds
(compiling it, less the units its typing compiled in turn), how often, its name.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))

_CHILD = r"""
import resource, sys, time
import numpy as np
import ncrrt

def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime

case, units = sys.argv[1], sys.argv[2] == "1"
if case == "grid":
    r = ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), planner="rrt-basic", seed=0)
    todo = [lambda: ncrrt.simplify(r, smooth=True)]
else:
    from ncrrt.car import DubinsSpace, ReedsSheppSpace
    b = np.zeros((40, 60), dtype=bool)
    b[0:14, 28:32] = b[26:40, 28:32] = True
    m = ncrrt.GridMap(b)
    spaces = (DubinsSpace(m, (4.0, 2.0), 4.0), ReedsSheppSpace(m, (4.0, 2.0), 4.0),
              ReedsSheppSpace(m, (4.0, 2.0), 4.0, reverse_cost=2.5, cusp_penalty=3.0))
    kw = {"seed": 0, "step": 4.0, "max_iterations": 200}
    rs = [ncrrt.plan(sp, (6.0, 20.0, 0.0), (54.0, 20.0, 0.0), planner="rrt-goal-bias", **kw)
          for sp in spaces]
    todo = [(lambda r=r: ncrrt.simplify(r)) for r in rs if r.success]
rows = {}
if units:
    from numba.core import ccallback
    from numba.core import event as ev
    stack = []
    def start():
        stack.append([time.process_time(), 0.0])
    def end(unit, args):
        t0, child = stack.pop()
        el = time.process_time() - t0
        if stack:
            stack[-1][1] += el
        pf = getattr(unit, "_pyfunc", None) or unit.py_func
        r = rows.setdefault(f"{pf.__module__}.{pf.__qualname__}", [0.0, 0])
        r[0] += el - child
        r[1] += 1
    class Compiles(ev.Listener):
        def on_start(self, event):
            start()
        def on_end(self, event):
            end(event.data["dispatcher"], event.data["args"])
    ev.register("numba:compile", Compiles())
    plain = ccallback.CFunc._compile_uncached
    def timed(self):
        start()
        try:
            return plain(self)
        finally:
            end(self, ())
    ccallback.CFunc._compile_uncached = timed
c0 = cpu()
for fn in todo:
    fn()
print(f"{cpu() - c0:.3f}")
for name, (s, n) in sorted(rows.items(), key=lambda kv: -kv[1][0]):
    print(f"{s:8.3f} {n:3d}  {name}")
"""


_SUITE = r"""
import sys
sys.path.insert(0, sys.argv[1])  # the checkout: its tests/_warm.py
from ncrrt import warm
from tests import _warm

tasks = _warm.schedule(warm.warmup_tasks(spaces=("grid", "arm-slot-2", "piano-door")))
names = {t.name: t for t in tasks}
want = {"tests:grid-simplify", "tests:car-simplify"}
need, todo = set(), list(want)
while todo:  # the tasks these follow, and theirs
    n = todo.pop()
    if n in names and n not in need:
        need.add(n)
        todo.extend(names[n].after)
for t in warm._order([t for t in tasks if t.name in need]):
    got = sum(s for _, s in t.fn(*t.args))
    if t.name in want:
        print(t.name, f"{got:.3f}")
"""


def _suite(src: str, cache: str) -> dict[str, float]:
    env = dict(os.environ, PYTHONPATH=os.path.abspath(src), PYTHONDONTWRITEBYTECODE="1")
    env["NCRRT_CACHE_DIR"] = cache
    env["NUMBA_CACHE_DIR"] = os.path.join(cache, "numba")
    root = os.path.dirname(os.path.abspath(src))
    out = subprocess.run(
        [sys.executable, "-c", _SUITE, root], env=env, check=True, capture_output=True, text=True
    ).stdout
    return {line.split()[0]: float(line.split()[1]) for line in out.splitlines()}


def _run(src: str, case: str, cache: str, units: bool = False) -> list[str]:
    env = dict(os.environ, PYTHONPATH=os.path.abspath(src), PYTHONDONTWRITEBYTECODE="1")
    env["NCRRT_CACHE_DIR"] = cache
    env["NUMBA_CACHE_DIR"] = os.path.join(cache, "numba")
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, case, "1" if units else "0"],
        env=env,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return out.splitlines()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", nargs="+", default=[os.path.join(HERE, os.pardir, "src")])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--units", choices=("grid", "car"))
    ap.add_argument("--suite", action="store_true")
    args = ap.parse_args()
    if args.suite:
        runs: dict[tuple, list[float]] = {}
        for r in range(args.repeats):
            for src in list(args.src) if r % 2 == 0 else list(reversed(args.src)):
                with tempfile.TemporaryDirectory() as cache:
                    got = _suite(src, cache)
                for name, v in got.items():
                    runs.setdefault((name, src), []).append(v)
                print(f"# round {r}: {src}: {got}", flush=True)
        print("task                  median CPU-s  runs  src")
        for (name, src), v in runs.items():
            each = " ".join(f"{x:.3f}" for x in v)
            print(f"{name:20s}  {statistics.median(v):12.3f}  {each}  {src}")
        return
    if args.units:
        with tempfile.TemporaryDirectory() as cache:
            lines = _run(args.src[0], args.units, cache, units=True)
        print(f"# first {args.units} simplify: {lines[0]} CPU-s; exclusive CPU-s, compiles, unit")
        print("\n".join(lines[1:]))
        return
    got: dict[tuple, list[float]] = {}
    for r in range(args.repeats):
        order = list(args.src) if r % 2 == 0 else list(reversed(args.src))
        for case in ("grid", "car"):
            for src in order:
                with tempfile.TemporaryDirectory() as cache:
                    cold = float(_run(src, case, cache)[0])
                    warm = float(_run(src, case, cache)[0])
                got.setdefault((src, case, "empty cache"), []).append(cold)
                got.setdefault((src, case, "warm cache"), []).append(warm)
                print(f"# round {r}: {case} {src}: {cold:.2f} / {warm:.3f}", flush=True)
    print("case        cache        median CPU-s  runs  src")
    for (src, case, cache), v in got.items():
        runs = " ".join(f"{x:.3f}" for x in v)
        print(f"{case:10s}  {cache:11s}  {statistics.median(v):12.3f}  {runs}  {src}")


if __name__ == "__main__":
    main()
