"""Compile time as a new user meets it (issue 17): CPU seconds of whole processes.

Run by hand: python benchmarks/bench_cold.py [--repeats 3] [--src PATH ...]

Every figure is the CPU time (user + sys) of a fresh process with an empty numba cache
(a new NUMBA_CACHE_DIR and NCRRT_CACHE_DIR), so nothing compiled is on disk; medians of
`--repeats`, the cases alternated so that a shared machine's load falls on all alike:

- proxy: `benchmarks/proxy_rrt.py`, a minimal numba RRT (brute-force nearest neighbour,
  one tree, one sampler, cache=True);
- first plan: `ncrrt plan --planner rrt-basic` on the demo map;
- each built-in planner after rrt-basic in the same process (`--planners` each);
- all built-in planners planned once in one process;
- the same first plan in a second process on the warm cache (what it compiles: nothing);
- docs/EXTENDING.md's user sampler (``my-bridge-rrt``) and user family (``greedy-rrt``),
  each planned once after rrt-basic in one process, written to module files as a user's
  script would be; then the same in a second process on that cache (user code is cached
  like the built-ins).

`--src` takes one or more source folders (``src`` of a checkout) and runs every case
with each of them on PYTHONPATH, alternated, so two versions are measured in one run; their Python
bytecode is compiled first (``compileall``), as `pip install` does for an installed copy.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))

_EACH = """
import resource, sys, time
import ncrrt
m = ncrrt.demo_map()
def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime
ncrrt.plan(m, (60, 250), (440, 250), planner="rrt-basic", seed=0)
for name in sys.argv[1:]:
    c0 = cpu()
    ncrrt.plan(m, (60, 250), (440, 250), planner=name, seed=0)
    print(name, cpu() - c0)
"""


_USER = """
import resource, sys
sys.path.insert(0, sys.argv[1])
import ncrrt
m = ncrrt.demo_map()
def cpu():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime
ncrrt.plan(m, (60, 250), (440, 250), planner="rrt-basic", seed=0)
c0 = cpu()
import docs_sampler
ncrrt.plan(m, (60, 250), (440, 250), planner="my-bridge-rrt", seed=0)
print("sampler", cpu() - c0)
c0 = cpu()
import docs_family  # it registers the family and plans with it once
print("family", cpu() - c0)
"""


def _docs_modules(folder: str) -> None:
    """EXTENDING.md's user sampler (its second example) and user family (its fourth) as
    module files in `folder`, as a user's script holds them."""
    import re

    doc = os.path.join(HERE, os.pardir, "docs", "EXTENDING.md")
    with open(doc, encoding="utf-8") as f:
        blocks = re.findall(r"```python\n(.*?)```", f.read(), flags=re.S)
    for name, block in (("docs_sampler", blocks[1]), ("docs_family", blocks[3])):
        with open(os.path.join(folder, name + ".py"), "w", encoding="utf-8") as f:
            f.write(block)


def _cpu_of(cmd: list[str], env: dict, cwd: str) -> tuple[float, str]:
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True, check=False)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if out.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(cmd)} failed: {out.stderr[-2000:]}")
    return cpu, out.stdout


def _env(src: str | None, cache: str) -> dict:
    env = {**os.environ, "NUMBA_CACHE_DIR": cache, "NCRRT_CACHE_DIR": cache}
    if src:
        env["PYTHONPATH"] = src
    return env


def builtin_planners(src: str | None) -> list[str]:
    code = "import ncrrt; print(' '.join(sorted(ncrrt.planners())))"
    env = {**os.environ, **({"PYTHONPATH": src} if src else {})}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    return out.stdout.split()


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--src", nargs="*", default=[None], help="source folders to compare")
    ap.add_argument("--planners", default="rrt-goal-bias,ncrrt,rrt-connect,rrt-blossom-connect")
    ap.add_argument("--no-all", action="store_true", help="skip 'every planner in one process'")
    args = ap.parse_args()
    tmp = tempfile.mkdtemp()
    results: dict[tuple[str, str], list[float]] = {}
    each = args.planners.split(",")

    for src in args.src:  # its bytecode compiled ahead, as `pip install` does (a machine
        if src:  # with PYTHONDONTWRITEBYTECODE would otherwise compile every module
            subprocess.run([sys.executable, "-m", "compileall", "-q", src], check=False)

    def add(src, case, value):
        results.setdefault((str(src), case), []).append(value)

    for _ in range(args.repeats):
        with tempfile.TemporaryDirectory() as cache:
            cpu, _ = _cpu_of(
                [sys.executable, os.path.join(HERE, "proxy_rrt.py")], _env(None, cache), tmp
            )
            add("-", "proxy (minimal numba RRT)", cpu)
        for src in args.src:
            with tempfile.TemporaryDirectory() as cache:
                env = _env(src, cache)
                plan = [sys.executable, "-m", "ncrrt.cli", "plan", "--planner", "rrt-basic"]
                cpu, _ = _cpu_of(plan, env, tmp)
                add(src, "first plan: ncrrt plan --planner rrt-basic", cpu)
                cpu, _ = _cpu_of(plan, env, tmp)
                add(src, "the same, second process (warm cache)", cpu)
            with tempfile.TemporaryDirectory() as cache:
                _, out = _cpu_of([sys.executable, "-c", _EACH, *each], _env(src, cache), tmp)
                for line in out.splitlines():
                    name, value = line.split()
                    add(src, f"then {name}, same process", float(value))
            with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryDirectory() as mod:
                _docs_modules(mod)
                for when in ("", ", second process"):
                    _, out = _cpu_of([sys.executable, "-c", _USER, mod], _env(src, cache), tmp)
                    for line in out.splitlines():  # the family's example prints too
                        name, *value = line.split()
                        if name in ("sampler", "family") and len(value) == 1:
                            label = f"the docs' user {name} after rrt-basic{when}"
                            add(src, label, float(value[0]))
            if not args.no_all:
                with tempfile.TemporaryDirectory() as cache:
                    names = builtin_planners(src)
                    code = _EACH.replace('planner="rrt-basic"', "planner=sys.argv[1]")
                    cpu, _ = _cpu_of([sys.executable, "-c", code, *names], _env(src, cache), tmp)
                    add(src, f"every built-in planner once ({len(names)}), one process", cpu)
    print(f"CPU seconds (user + sys), median of {args.repeats}; empty numba cache unless said")
    for (src, case), values in results.items():
        med = statistics.median(values)
        spread = f"{min(values):.1f}-{max(values):.1f}"
        print(f"  {src:28s} {case:52s} {med:6.1f}  ({spread})")


if __name__ == "__main__":
    main()
