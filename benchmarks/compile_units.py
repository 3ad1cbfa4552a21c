"""What a first plan compiles, unit by unit (issue 17): exclusive CPU and optimised IR size.

Run by hand, in a fresh process with an empty cache:

    NCRRT_CACHE_DIR=$(mktemp -d) python benchmarks/compile_units.py [CLI ARGS ...]

(default CLI arguments: ``plan --planner rrt-basic``). Every compiled unit is listed,
costliest first: its exclusive CPU seconds (compiling it, less the units its typing
compiled in turn), the CPU seconds of those spent in LLVM, its inclusive seconds, how
often it was compiled, the size of its optimised LLVM IR (kilo-characters, the module as
linked: its callees' code included) and its name and argument types. Units are numba
dispatchers (numba's ``numba:compile`` event) and cfuncs (the moves and sampler entries,
which numba compiles without that event: timed here around `CFunc._compile_uncached`).
The header gives the process's CPU since ncrrt was imported and the sum over units; the
rest is Python, numba's set-up and saving to the disk cache. A second header line splits
the process's LLVM work, timed around llvmlite's calls themselves (the per-unit LLVM
column counts numba's LLVM lock only, which misses part of it): machine code emission
(`finalize_object`, once per library, its linked callees' code included), module and
function pass pipelines and IR parsing, and how many libraries and IR characters went
through the module passes. Column `w` marks units compiled with numba's CPython wrapper
(what Python calls: only the entries need one). CPU figures on a shared
machine swing +-20%: compare units and sizes, and whole processes alternated
(`bench_cold.py`), not single totals.
"""

from __future__ import annotations

import contextlib
import sys
import time


def main(argv: list[str]) -> None:
    from numba.core import ccallback
    from numba.core import event as ev

    stack: list[list[float]] = []  # [start, child seconds, llvm seconds]
    rows: dict[tuple[str, str], list] = {}  # key -> [excl, incl, n, llvm, unit, args]

    def start() -> None:
        stack.append([time.process_time(), 0.0, 0.0])

    def end(unit, args) -> None:
        t0, child, llvm = stack.pop()
        el = time.process_time() - t0
        if stack:
            stack[-1][1] += el
        pf = getattr(unit, "_pyfunc", None) or unit.py_func
        key = (f"{pf.__module__}.{pf.__qualname__}", str(args))
        r = rows.setdefault(key, [0.0, 0.0, 0, 0.0, unit, args])
        r[0] += el - child
        r[1] += el
        r[2] += 1
        r[3] += llvm

    class Compiles(ev.Listener):
        def on_start(self, event):
            start()

        def on_end(self, event):
            end(event.data["dispatcher"], tuple(event.data["args"]))

    llvm_at: list[float] = []

    class Llvm(ev.Listener):
        def on_start(self, event):
            llvm_at.append(time.process_time())

        def on_end(self, event):
            t = time.process_time() - llvm_at.pop()
            if stack and not llvm_at:
                stack[-1][2] += t

    import collections

    from llvmlite.binding import newpassmanagers
    from numba.core import codegen

    llvm_parts: collections.Counter = collections.Counter()

    def clocked(cls, name, part):
        plain_fn = getattr(cls, name)

        def run(self, *a, **k):
            t0 = time.process_time()
            try:
                return plain_fn(self, *a, **k)
            finally:
                llvm_parts[part] += time.process_time() - t0

        setattr(cls, name, run)

    clocked(codegen.JitEngine, "finalize_object", "emit")
    clocked(newpassmanagers.ModulePassManager, "run", "module passes")
    clocked(newpassmanagers.FunctionPassManager, "run", "function passes")
    sizes: list[int] = []
    optimise = codegen.CPUCodeLibrary._optimize_final_module

    def counted(self):
        sizes.append(len(str(self._final_module)))
        return optimise(self)

    codegen.CPUCodeLibrary._optimize_final_module = counted

    ev.register("numba:compile", Compiles())
    ev.register("numba:llvm_lock", Llvm())
    plain = ccallback.CFunc._compile_uncached

    def timed(self):
        start()
        try:
            cres = plain(self)
            self._ncrrt_cres = cres
            return cres
        finally:
            end(self, ("cfunc", *self._sig.args))

    ccallback.CFunc._compile_uncached = timed

    import ncrrt  # noqa: F401  (what the CLI imports first)
    from ncrrt.cli import main as cli

    c0 = time.process_time()
    with contextlib.suppress(SystemExit):  # the CLI's exit code
        cli(argv or ["plan", "--planner", "rrt-basic"])
    total = time.process_time() - c0

    out = []
    for (name, args), (excl, incl, n, llvm, unit, targs) in rows.items():
        if targs and targs[0] == "cfunc":
            cres = getattr(unit, "_ncrrt_cres", None)
        else:
            cres = unit.overloads.get(targs)
        size = len(cres.library.get_llvm_str()) if cres is not None else -1
        opts = getattr(unit, "targetoptions", None)
        wrapped = opts is not None and not opts.get("no_cpython_wrapper", False)
        out.append((excl, llvm, incl, n, size, name, args, wrapped))
    out.sort(reverse=True)
    print(
        f"# CPU since import {total:.2f} s; {len(out)} units; exclusive sum "
        f"{sum(o[0] for o in out):.2f} s, of it LLVM {sum(o[1] for o in out):.2f} s"
    )
    parts = ", ".join(f"{k} {v:.2f}" for k, v in llvm_parts.most_common())
    print(
        f"# LLVM {sum(llvm_parts.values()):.2f} s ({parts}); {len(sizes)} libraries, "
        f"{sum(sizes) // 1000} k IR characters into module passes"
    )
    print("#   excl    llvm    incl  n   IR(k) w  unit  argument types")
    for excl, llvm, incl, n, size, name, args, wrapped in out:
        w = "w" if wrapped else " "
        head = f"{excl:8.3f} {llvm:7.3f} {incl:7.3f} {n:2d} {size // 1000:7d} {w}"
        print(f"{head}  {name}  {args[:120]}")


if __name__ == "__main__":
    main(sys.argv[1:])
