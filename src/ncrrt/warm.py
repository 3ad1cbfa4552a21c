"""Compile the built-in planners ahead of use: ``ncrrt warmup`` and `warmup`.

Everything a plan runs is compiled once per machine and kept in the per-user cache
(`ncrrt._config.cache_root`), so this only saves the first plan of each planner its
wait. Compiled units are independent (the shared entries and moves, each sampler, each
family's loop), and no unit is ever compiled by two processes at once: this process
compiles the shared entries, the moves and every sampler first, then the families'
loops are shared out, each family to exactly one worker. A grid search (``lazy-theta``,
no tree, no sampler) is compiled here too, on the grid spaces only: it cannot plan on a
C-space, so there it is skipped.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable

__all__ = ["warmup"]


def _plan_once(planner: str, space: str = "grid") -> None:
    from .core import plan

    if space == "grid":
        from .demo import demo_map

        plan(demo_map(), (60.0, 250.0), (440.0, 250.0), planner=planner, seed=0, max_iterations=2)
        return
    from .scenario import load_scenario

    sc = load_scenario(space)
    plan(sc.map, sc.start, sc.goal, planner=planner, seed=0, max_iterations=2)


def _applies(planner: str, space: str) -> bool:
    """Whether `planner` plans on `space` ("grid", or a shipped scenario's name): a grid
    search only on grid maps, every tree planner everywhere."""
    from .planners import get_planner

    if not getattr(get_planner(planner), "search", False) or space == "grid":
        return True
    from .maps import GridMap
    from .scenario import load_scenario

    return isinstance(load_scenario(space).map, GridMap)


def _warm_family(planners: list[str]) -> list[tuple[str, float]]:
    out = []
    for name in planners:
        t0 = time.process_time()
        _plan_once(name)
        out.append((name, time.process_time() - t0))
    return out


def warmup(
    planners: Iterable[str] | None = None,
    workers: int = 1,
    spaces: Iterable[str] = ("grid",),
    progress: Callable[[str, float], None] | None = None,
) -> dict[str, float]:
    """Compile (or load from the disk cache) what `planners` (default: every registered
    planner) need on the `spaces` given ("grid": an image map; or a shipped scenario's
    name, such as "arm-slot-2", for its space kind). Returns CPU seconds per planner
    spent in this process (0 where everything was on disk already; the families given
    to `workers` > 1 other processes are timed there). `progress(name, seconds)` is
    called as each is done. What cannot apply is skipped, without an error: a grid
    search (``lazy-theta``) is warmed on the grid spaces of `spaces` only, and left out
    of the result when there is none."""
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
    report: dict[str, float] = {}

    def done(name: str, seconds: float) -> None:
        report[name] = report.get(name, 0.0) + seconds
        if progress is not None:
            progress(name, seconds)

    # the grid searches, here, on the spaces they plan on (no loop or sampler to share)
    searches = [n for n in names if getattr(get_planner(n), "search", False)]
    for name in searches:
        for space in spaces:
            if _applies(name, space):
                t0 = time.process_time()
                _plan_once(name, space)
                done(name, time.process_time() - t0)
    names = [n for n in names if n not in searches]
    # the shared parts, here: one planner per tree count and family with an entry of
    # its own, every sampler, and each space kind
    first: list[str] = []
    seen: set = set()
    for name in names:
        fam = get_planner(name).family
        key = (fam.trees, fam.entry is not None)
        if key not in seen:
            seen.add(key)
            first.append(name)
    for name in first:
        for space in spaces:
            t0 = time.process_time()
            _plan_once(name, space)
            done(name, time.process_time() - t0)
    for name in names:
        t0 = time.process_time()
        for sampler in get_planner(name)._samplers.values():
            sampler.address()
        done(name, time.process_time() - t0)
    # the families' loops: each family in one process only
    by_family: dict[str, list[str]] = {}
    for name in names:
        if name not in first:
            by_family.setdefault(get_planner(name).family.name, []).append(name)
    groups = list(by_family.values())
    if workers <= 1 or len(groups) <= 1:
        for group in groups:
            for name, seconds in _warm_family(group):
                done(name, seconds)
        return report
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    with ProcessPoolExecutor(min(workers, len(groups)), mp_context=mp.get_context("spawn")) as ex:
        for result in ex.map(_warm_family, groups):
            for name, seconds in result:
                done(name, seconds)
    return report
