"""Compile the built-in planners ahead of use: ``ncrrt warmup`` and `warmup`.

Everything a plan runs is compiled once per machine and kept in the per-user cache
(`ncrrt._config.cache_root`), so this only saves the first plan of each planner its
wait. The work is a list of `Task`\\ s, each naming the tasks it must follow: a task
never runs beside one that would compile the same unit (the disk cache is shared, and
two processes compiling one function at once both do the whole work), and tasks that
share nothing run side by side on `workers` processes. (This module names no compiler
word, so that `ncrrt._config.fresh_cache` does not count it as a kernel source: an edit
here keeps the cache.)

- ``base``: the first tree planner on the first space: the shared entry, the run's
  records and the moves, compiled once for every family;
- ``search``: the grid searches (``lazy-theta``: no tree, no sampler), on the grid
  spaces only (a grid search cannot plan on a C-space), beside ``base`` from the start;
- ``spaces``: the base planner on each further space (its kind's checks and moves);
- ``loop:FAMILY``: one planner of each further tree count, or of a family with an entry
  of its own, on the first space (and ``loop:FAMILY@spaces`` on the others);
- ``samplers``: every sampler of the planners (compiled entry points, in one process:
  they share the world's helpers);
- ``family:FAMILY``: the other families' loops, each family in one process.

`run_tasks` runs such a list; the test suite adds its own tasks to the same list
(tests/_warm.py), so one schedule keeps both cores busy.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

__all__ = ["warmup"]


@dataclass(frozen=True)
class Task:
    """One piece of warm-up work: ``fn(*args)`` returns ``[(name, cpu_seconds)]``. It
    starts once every task named in `after` is done (a name not in the list run is
    taken as done: what it would compile is not asked for). `fn` is a module-level
    function (it is sent to a worker process by reference)."""

    name: str
    fn: Callable[..., list[tuple[str, float]]]
    args: tuple = ()
    after: tuple[str, ...] = ()


def _plan_once(planner: str, space: str = "grid", region: bool = False) -> None:
    """Plan once on `space`; with `region`, once more toward a small box around the goal:
    the part of a run that only goal regions, resumed trees and the trace use (one
    compiled move for every family, about half a CPU-second), which a first plan toward
    a goal region would otherwise compile."""
    import numpy as np

    from .core import plan
    from .goals import Box

    if space == "grid":
        from .demo import demo_map

        where = (demo_map(), (60.0, 250.0), (440.0, 250.0))
    else:
        from .scenario import load_scenario

        sc = load_scenario(space)
        where = (sc.map, sc.start, sc.goal)
    plan(*where, planner=planner, seed=0, max_iterations=2)
    if region:
        g = np.asarray(where[2], dtype=float)
        box = Box(g - 1e-6, g + 1e-6, point=g)
        plan(where[0], where[1], box, planner=planner, seed=0, max_iterations=2)


def _applies(planner: str, space: str) -> bool:
    """Whether `planner` plans on `space` ("grid", or a shipped scenario's name): a grid
    search only on grid maps, every tree planner everywhere."""
    from .planners import get_planner

    if not getattr(get_planner(planner), "search", False) or space == "grid":
        return True
    from .maps import GridMap
    from .scenario import load_scenario

    return isinstance(load_scenario(space).map, GridMap)


def _plans(pairs: Sequence[tuple[str, str]], region: bool = False) -> list[tuple[str, float]]:
    """Plan each (planner, space) of `pairs` once (`_plan_once`); CPU seconds per pair."""
    out = []
    for name, space in pairs:
        t0 = time.process_time()
        _plan_once(name, space, region)
        out.append((name, time.process_time() - t0))
    return out


def _warm_samplers(planners: Sequence[str]) -> list[tuple[str, float]]:
    from .planners import get_planner

    out = []
    for name in planners:
        t0 = time.process_time()
        for sampler in get_planner(name)._samplers.values():
            sampler.address()
        out.append((name, time.process_time() - t0))
    return out


def warmup_tasks(
    planners: Iterable[str] | None = None, spaces: Iterable[str] = ("grid",)
) -> list[Task]:
    """The tasks that compile what `planners` (default: every registered planner) need on
    `spaces`, in the order they are best started (see the module's docstring). Unknown
    planners and spaces are refused here, before anything compiles."""
    from .planners import get_planner
    from .planners import planners as registered

    names = list(planners) if planners is not None else sorted(registered())
    spaces = list(spaces)
    for name in names:
        get_planner(name)  # an unknown name is refused before anything compiles
    for space in spaces:
        if space != "grid":
            from .scenario import load_scenario

            load_scenario(space)  # so is an unknown space
    tasks: list[Task] = []
    searches = [n for n in names if getattr(get_planner(n), "search", False)]
    pairs = tuple((n, s) for n in searches for s in spaces if _applies(n, s))
    if pairs:
        tasks.append(Task("search", _plans, (pairs,)))
    trees = [n for n in names if n not in searches]
    if not trees or not spaces:
        return tasks
    # one planner per tree count and family with an entry of its own: the first is the
    # base (the shared entry and moves), the others compile their loop (or entry)
    first: list[str] = []
    seen: set = set()
    for name in trees:
        fam = get_planner(name).family
        key = (fam.trees, fam.entry is not None)
        if key not in seen:
            seen.add(key)
            first.append(name)
    head, rest = spaces[0], spaces[1:]
    base = first[0]
    tasks.insert(0, Task("base", _plans, (((base, head),), True)))
    if rest:
        tasks.append(Task("spaces", _plans, (tuple((base, s) for s in rest),), ("base",)))
    # the samplers early: the families' tasks wait on them
    tasks.append(Task("samplers", _warm_samplers, (tuple(trees),), ("base",)))
    loops = {}
    for name in first[1:]:
        loop = f"loop:{get_planner(name).family.name}"
        loops[get_planner(name).family.name] = loop
        tasks.append(Task(loop, _plans, (((name, head),),), ("base",)))
        if rest:
            on_rest = tuple((name, s) for s in rest)
            tasks.append(Task(f"{loop}@spaces", _plans, (on_rest,), (loop, "spaces")))
    # the other families' loops, each family in one task; after the samplers, which their
    # plans would otherwise compile again
    by_family: dict[str, list[str]] = {}
    for name in trees:
        if name not in first:
            by_family.setdefault(get_planner(name).family.name, []).append(name)
    for fam, group in by_family.items():
        after = ("base", "samplers") + ((loops[fam],) if fam in loops else ())
        tasks.append(Task(f"family:{fam}", _plans, (tuple((n, "grid") for n in group),), after))
    return tasks


def _order(tasks: Sequence[Task]) -> list[Task]:
    """`tasks` in an order that runs each after what it follows (stable: the list's own
    order where it allows); a cycle is refused."""
    names = {t.name for t in tasks}
    done: set[str] = set()
    out: list[Task] = []
    pending = list(tasks)
    while pending:
        ready = next(
            (t for t in pending if all(a in done or a not in names for a in t.after)), None
        )
        if ready is None:
            raise ValueError(f"warm-up tasks wait on each other: {[t.name for t in pending]}")
        pending.remove(ready)
        done.add(ready.name)
        out.append(ready)
    return out


def _call(fn: Callable, args: tuple) -> list[tuple[str, float]]:
    return fn(*args)


def run_tasks(
    tasks: Sequence[Task], workers: int = 1, done: Callable[[str, float], None] | None = None
) -> None:
    """Run `tasks`, each after those it follows: in this process, in order, when
    `workers` <= 1; else on up to `workers` spawned processes, the first ready task in
    the list's order starting whenever a process is free (so the list's order is the
    priority). `done(name, seconds)` is called with each result as its task ends; a
    task's exception is raised here, once the tasks running beside it have ended."""
    ordered = _order(tasks)
    report = done if done is not None else (lambda name, seconds: None)
    n = min(workers, len(ordered))
    if n <= 1:
        for t in ordered:
            for name, seconds in t.fn(*t.args):
                report(name, seconds)
        return
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    names = {t.name for t in tasks}
    pending = list(tasks)  # the caller's order: the priority
    finished: set[str] = set()
    running: dict = {}
    ex = ProcessPoolExecutor(n, mp_context=mp.get_context("spawn"))
    try:
        while pending or running:
            for t in list(pending):
                if len(running) >= n:
                    break
                if all(a in finished or a not in names for a in t.after):
                    pending.remove(t)
                    running[ex.submit(_call, t.fn, t.args)] = t
            ended, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in ended:
                t = running.pop(fut)
                for name, seconds in fut.result():
                    report(name, seconds)
                finished.add(t.name)
    finally:
        ex.shutdown(wait=True, cancel_futures=True)


def warmup(
    planners: Iterable[str] | None = None,
    workers: int = 1,
    spaces: Iterable[str] = ("grid",),
    progress: Callable[[str, float], None] | None = None,
) -> dict[str, float]:
    """Compile (or load from the disk cache) what `planners` (default: every registered
    planner) need on the `spaces` given ("grid": an image map; or a shipped scenario's
    name, such as "arm-slot-2", for its space kind), spread over `workers` processes
    with no unit compiled by two at once. Returns CPU seconds per planner, in whichever
    process they were spent (0 where everything was on disk already). `progress(name,
    seconds)` is called as each is done. What cannot apply is skipped, without an
    error: a grid search (``lazy-theta``) is warmed on the grid spaces of `spaces` only,
    and left out of the result when there is none."""
    report: dict[str, float] = {}

    def done(name: str, seconds: float) -> None:
        report[name] = report.get(name, 0.0) + seconds
        if progress is not None:
            progress(name, seconds)

    run_tasks(warmup_tasks(planners, spaces), workers, done)
    return report
