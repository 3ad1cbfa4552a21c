"""The paper's experiment at any scale: every (scenario, planner, trial), stored in SQLite.

The database (`ncrrt.db`, which owns the schema and every query) follows OMPL's benchmark
layout, so Planner Arena can open it, plus our own columns (trial, seed, iterations,
route, counts, path). One experiment row per (bench name, scenario), its name unique.

Trial t of every scenario and planner uses the seed drawn from the t-th child of
``SeedSequence(root)``: seeds do not depend on worker count or order, and planners are
compared on common random numbers. Each chunk of trials is stored in one transaction
under a uniqueness constraint, so an interrupted bench (Ctrl-C or SIGKILL) resumes with
the missing trials only, none stored twice and no half-written row. Two benches of the
same name on one database at once merge cleanly: each trial is stored once, by whichever
process stores it first (the same seed gives the same run).

A query scenario (a map with many start/goal pairs: a MovingAI .scen, a list, random
reachable pairs; see `ncrrt.scenario`) runs every query with `trials` seeds: trial
q * trials + k is query q (in the scenario's order) with the seed of that trial number,
so every planner meets the same (query, seed) pairs. Each run stores its query's index,
bucket and optimal length. On maps with world units or cells (ROS, MovingAI) a planner's
step and radius default to the map's `GridMap.suggested_params`, as in ``ncrrt plan``;
``--set`` overrides them.
"""

from __future__ import annotations

import difflib
import itertools
import json
import math
import os
import platform
import re
import signal
import socket
import sys
import threading
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from contextlib import contextmanager, suppress
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from . import db as D
from . import limits
from .codes import COUNT_NAMES, Status
from .db import ROUTES
from .errors import EnvironmentProblem, InputError
from .gridsearch import reference_length
from .planners import Planner, get_planner
from .problem import Problem
from .scenario import CSPACE, SHIPPED, Scenario, load_scenario

DEFAULT_PLANNERS = ("rrt-basic", "rrt-goal-bias", "rrt-goal-zoom", "ncrrt", "ncrrt-goal-bias")
#: Named planner sets for ``ncrrt bench --suite`` (`suite_planners`), each with what it holds.
SUITES = {
    "paper": "the paper's five",
    "narrow": "every built-in planner: the narrow-passage samplers and ncrrt-bridge beside "
    "the paper's, and the anytime rrt-star and informed-rrt-star at a time budget of "
    "0.5 s per run",
}
#: the anytime planners of the narrow suite, each run to this many seconds
SUITE_ANYTIME = ("rrt-star", "informed-rrt-star")
SUITE_TIME_BUDGET = 0.5
#: what a suite sets on its planners (`suite_settings`), before the user's own settings
SUITE_SETTINGS = {
    "narrow": tuple(
        item
        for p in SUITE_ANYTIME
        for item in (f"{p}.max_time={SUITE_TIME_BUDGET:g}", f"{p}.max_iterations=1000000")
    ),
}
COUNT_COLUMNS = tuple(COUNT_NAMES)
CHUNK = 10  # trials per task: one transaction each


def suite_planners(suite: str) -> tuple[str, ...]:
    """The planners of a named suite (`SUITES`): "paper" the paper's five, "narrow"
    every built-in planner that stops at its first path, then the anytime rrt-star and
    informed-rrt-star (which run their whole budget: a time budget, `suite_settings`)."""
    from .planners import BUILTIN

    if suite == "paper":
        return DEFAULT_PLANNERS
    if suite == "narrow":
        first = tuple(p for p in BUILTIN if get_planner(p).family.name != "rrt-star")
        return first + SUITE_ANYTIME
    raise InputError(f"unknown suite {suite!r}; suites: {', '.join(SUITES)}")


def suite_settings(suite: str) -> tuple[str, ...]:
    """The ``PLANNER.PARAM=VALUE`` items a named suite sets (the user's ``--set`` items go
    after them, so they win): the narrow suite's time budget for its anytime planners."""
    suite_planners(suite)  # an unknown suite is an InputError
    return SUITE_SETTINGS.get(suite, ())


def trial_seeds(root: int, trials: int) -> list[int]:
    """Seed of trial t: 63 bits of the t-th child of SeedSequence(root)."""
    children = np.random.SeedSequence(root).spawn(trials)
    return [int(c.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1)) for c in children]


def _nearest(word: str, choices: Iterable[str]) -> str:
    """ ", did you mean 'x'?" for the closest of `choices`, or nothing."""
    close = difflib.get_close_matches(word, sorted(set(choices)), n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def parse_settings(items: Iterable[str], planners: Sequence[str]) -> dict[str, dict[str, Any]]:
    """``PLANNER.PARAM=VALUE`` items into per-planner parameters, each checked against that
    planner's parameter table. ``*.PARAM`` sets PARAM on every planner of the bench that
    takes it; a name that no planner of the bench takes is an error, as is a misspelt one
    (the message names the nearest valid parameter)."""
    out = user_settings(items, planners)
    return {p: get_planner(p).resolve(kw) for p, kw in out.items()}


def user_settings(items: Iterable[str], planners: Sequence[str]) -> dict[str, dict[str, str]]:
    """What `parse_settings` checks, before the defaults are filled in: per planner, only
    the parameters the items set (values as the text gave them)."""
    out: dict[str, dict[str, Any]] = {p: {} for p in planners}
    table = {p: get_planner(p).parameter_names for p in planners}
    for item in items:
        key, sep, value = item.partition("=")
        planner, dot, param = key.strip().partition(".")
        if not sep or not dot or not planner or not param or not value.strip():
            raise InputError(f"--set takes PLANNER.PARAM=VALUE (PLANNER may be *), got {item!r}")
        if planner == "*":
            targets = [p for p in planners if param in table[p]]
            if not targets:
                every = [n for names in table.values() for n in names]
                raise InputError(
                    f"--set {item}: no planner in this bench ({', '.join(planners)}) takes a "
                    f"parameter {param!r}{_nearest(param, every)}"
                )
        else:
            if planner not in out:
                raise InputError(
                    f"--set {item}: planner {planner!r} is not in this bench"
                    f"{_nearest(planner, planners)}"
                )
            if param not in table[planner]:
                raise InputError(
                    f"--set {item}: planner {planner} has no parameter {param!r}"
                    f"{_nearest(param, table[planner])}; its parameters: "
                    f"{', '.join(table[planner])}"
                )
            targets = [planner]
        for t in targets:
            if param in out[t]:
                raise InputError(f"--set {item}: {t}.{param} is set twice")
            out[t][param] = value.strip()
    return out


@dataclass(frozen=True)
class Task:
    """A chunk of trials of one (scenario, planner), run in any process.

    `planner` is the `Planner` itself, not its name, so a planner registered at run time
    (inside ``main()``, say) plans in spawned worker processes and on Dask workers too.
    """

    scenario: str
    planner: Planner
    params: Mapping[str, Any]
    trials: tuple[int, ...]
    seeds: tuple[int, ...]
    #: query index of each trial, for a query scenario; empty otherwise
    queries: tuple[int, ...] = ()
    #: also simplify each found path (`ncrrt.simplify`, seeded by the trial's seed)
    simplify: bool = False
    #: report the path to the node nearest the goal of a failed run (never solved)
    approximate: bool = False


def path_checks(
    sc: Scenario, path: np.ndarray, start=None, goal=None, tolerance: float = 0.0
) -> bool:
    """Exact re-check of a stored path: it starts at the start, ends at the goal (the
    scenario's unless given; within `tolerance` of it for a goal tolerance), every point
    is free and every segment passes ``sc.map.motion_free``."""
    if len(path) == 0:
        return False
    start = sc.start if start is None else start
    goal = sc.goal if goal is None else goal
    if not np.array_equal(path[0], start):
        return False
    end = np.asarray(path[-1], dtype=float)
    if tolerance > 0:
        if float(np.sqrt(((end - np.asarray(goal, dtype=float)) ** 2).sum())) > tolerance:
            return False
    elif not np.array_equal(end, goal):
        return False
    if not np.all(sc.map.is_free(path)):
        return False
    return all(sc.map.motion_free(a, b) for a, b in itertools.pairwise(path))


def smoothness(path: np.ndarray) -> float:
    """OMPL's path smoothness: over each interior vertex, the turning angle (pi less the
    angle between the two segments) divided by the mean length of the two segments,
    squared and summed. 0 for a straight path or fewer than three points; a vertex
    whose two segments are collinear (or of zero length) adds nothing."""
    if len(path) < 3:
        return 0.0
    seg = np.diff(path, axis=0)
    a = np.linalg.norm(seg[:-1], axis=1)
    b = np.linalg.norm(seg[1:], axis=1)
    c = np.linalg.norm(path[2:] - path[:-2], axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        cos = (a * a + b * b - c * c) / (2.0 * a * b)
        turn = math.pi - np.arccos(np.clip(cos, -1.0, 1.0))
        k = 2.0 * turn / (a + b)
    keep = (cos > -1.0) & (cos < 1.0)
    return float(np.sum(k[keep] ** 2))


def run_task(task: Task) -> list[dict[str, Any]]:
    """Plan every trial of `task`; rows of `ncrrt.db.RUN_COLUMNS` without the database
    ids, keyed by scenario and planner name instead."""
    from .core import plan

    sc = load_scenario(task.scenario)
    clearance = getattr(sc.map, "path_clearance", None)
    rows = []
    queries = task.queries or (None,) * len(task.trials)
    for trial, seed, qi in zip(task.trials, task.seeds, queries, strict=True):
        problem = Problem.from_scenario(sc, qi)
        start, goal = problem.start, problem.goal
        r = plan(
            problem,
            planner=task.planner,
            seed=seed,
            approximate=task.approximate,
            simplify={"seed": seed} if task.simplify else False,
            **task.params,
        )
        c = r.counts
        solved = bool(r.success)
        approx = r.status == Status.APPROXIMATE_SOLUTION  # never counted as solved
        route = sc.route_of(r.path) if solved else None
        by_len = sc.route_by_length(r.length) if solved else None
        tol = float(task.params.get("goal_tolerance", 0.0) or 0.0)
        correct = path_checks(sc, r.path, start, goal, tol) if solved else None
        simp = r.simplified_path if solved else None
        s_correct = path_checks(sc, simp, start, goal, tol) if simp is not None else None
        motions = c["motion_checks"]
        rows.append(
            {
                "scenario": task.scenario,
                "planner": task.planner.name,
                "time": r.time_s,
                "memory": None,
                "status": int(r.status),
                "solved": int(solved),
                # every tree edge is one motion check that passed
                "valid_segment_fraction": (
                    min(1.0, (r.tree_size - 1) / motions) if motions else None
                ),
                "approximate_solution": int(approx),
                # OMPL's distance from the solution's end to the goal: 0 for an exact one,
                # the nearest node's distance for a failed run (approximate or not)
                "solution_difference": 0.0 if solved else _finite(r.approx_goal_distance),
                "approx_goal_distance": None if solved else _finite(r.approx_goal_distance),
                "solution_length": r.length if solved or approx else None,
                "solution_smoothness": smoothness(r.path) if solved else None,
                "solution_clearance": (
                    float(clearance(r.path)) if solved and clearance is not None else None
                ),
                "solution_segments": len(r.path) - 1 if solved else None,
                "correct_solution": None if correct is None else int(correct),
                "correct_solution_strict": None if correct is None else int(correct),
                "simplification_time": r.simplification_time if simp is not None else None,
                "simplified_solution_length": r.simplified_length if simp is not None else None,
                "simplified_solution_smoothness": smoothness(simp) if simp is not None else None,
                "simplified_solution_clearance": (
                    float(clearance(simp)) if simp is not None and clearance is not None else None
                ),
                "simplified_solution_segments": len(simp) - 1 if simp is not None else None,
                "simplified_correct_solution": None if s_correct is None else int(s_correct),
                "simplified_correct_solution_strict": (
                    None if s_correct is None else int(s_correct)
                ),
                "graph_states": r.tree_size,
                "graph_motions": r.tree_size - 1,
                "iterations": r.iterations,
                "collision_checks": c["point_checks"] + c["motion_checks"],
                "trial": trial,
                "seed": seed,
                "route": ROUTES.index(route or "none"),
                "route_by_length": ROUTES.index(by_len or "none"),
                **{k: c.get(k) for k in COUNT_COLUMNS},  # NULL: a counter this core lacks
                "path": json.dumps(r.path.tolist()),
                "query_index": qi,
                "progress": None if r.progress is None else r.progress.tolist(),
            }
        )
    return rows


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def scen_scenario(
    scen: str | Path,
    *,
    map: str | Path | None = None,
    queries: int | None = None,
    buckets: Sequence[int] | None = None,
    robot_radius: float = 0.0,
) -> str:
    """The scenario key (an inline JSON scenario, paths absolute) of the queries of
    MovingAI file `scen`: every query, those of `buckets`, and of those `queries` evenly
    spread through the file. The map is the one the .scen names (relative to its folder)
    unless `map` is given. Checked here: a bad file is an `InputError` now."""
    meta: dict[str, Any] = {"scen": str(Path(scen).resolve())}
    if map is not None:
        meta["map"] = str(Path(map).resolve())
    if queries is not None:
        meta["max_queries"] = queries
    if buckets is not None:
        meta["buckets"] = sorted(set(buckets))
    if robot_radius:
        meta["robot_radius"] = robot_radius
    key = json.dumps(meta, sort_keys=True)
    load_scenario(key)
    return key


def random_scenario(
    map: str | Path, count: int, seed: int = 0, *, robot_radius: float = 0.0
) -> str:
    """The scenario key of `count` random reachable start/goal pairs on `map`, drawn
    from `seed` (`ncrrt.scenario.random_queries`)."""
    meta: dict[str, Any] = {
        "map": str(Path(map).resolve()),
        "random_queries": {"count": count, "seed": seed},
    }
    if robot_radius:
        meta["robot_radius"] = robot_radius
    key = json.dumps(meta, sort_keys=True)
    load_scenario(key)
    return key


def _setup(name, scenario, planners_params, trials, root, queries=0, extra=None) -> str:
    setup = {
        "bench": name,
        "scenario": scenario,
        "planners": {p: planners_params[p] for p in sorted(planners_params)},
        "trials": trials,
        "root_seed": root,
    }
    if queries:  # a query bench: `trials` seeds for each of `queries` queries
        setup["queries"] = queries
    setup.update(extra or {})  # simplify / approximate, only when on
    return json.dumps(setup, sort_keys=True)


def _experiments(
    name, scenarios, planners_params, trials, root, extra=None
) -> list[dict[str, Any]]:
    """One experiment row per scenario; `planners_params` maps each scenario to its
    planners' parameters."""
    from . import __version__

    return [
        {
            "name": f"{name}/{sc}",
            "bench": name,
            "scenario": sc,
            "setup": _setup(
                name,
                sc,
                planners_params[sc],
                trials,
                root,
                len(load_scenario(sc).queries),
                extra,
            ),
            "totaltime": 0.0,
            "timelimit": 0.0,
            "memorylimit": 0.0,
            "runcount": trials * max(1, len(load_scenario(sc).queries)),
            "version": f"ncrrt {__version__}",
            "hostname": socket.gethostname(),
            "cpuinfo": platform.processor() or platform.machine(),
            "date": datetime.now(UTC).isoformat(),
            "seed": root,
        }
        for sc in scenarios
    ]


def _with_ids(rows, exp_ids, pl_ids) -> list[dict[str, Any]]:
    """Rows keyed by database ids; a query run also gets its query's bucket and optimum,
    and on a grid map its any-angle reference length (`ncrrt.gridsearch.
    reference_length`; each computed here, in the bench's process, once per query)."""
    out = []
    for r in rows:
        r = dict(r)
        sc = r.pop("scenario")
        r["experimentid"] = exp_ids[sc]
        r["plannerid"] = pl_ids[(sc, r.pop("planner"))]
        if r.get("query_index") is not None:
            s = load_scenario(sc)
            q = s.query(r["query_index"])
            r["query_bucket"], r["optimal_length"] = s.optimum(q)
            r["anyangle_length"] = reference_length(s.map, q.start, q.goal)
        out.append(r)
    return out


def scenario_params(sc: str, planners: Sequence[str], user: Mapping[str, Mapping]) -> dict:
    """Each planner's parameters on scenario `sc`: its defaults, then the map's suggested
    step and radius (maps in world units or cells), then the scenario's own ``params``
    that the planner takes, then what the user set."""
    s = load_scenario(sc)
    out = {}
    for p in planners:
        takes = get_planner(p).parameters()
        own = {k: v for k, v in s.params.items() if k in takes}
        out[p] = get_planner(p).resolve({**s.map.suggested_params(takes), **own, **user.get(p, {})})
    return out


class Progress:
    """A progress bar with rate and ETA on a terminal; silent otherwise."""

    def __init__(self, total: int, done: int = 0, stream=None) -> None:
        self.stream = stream or sys.stderr
        try:  # None, or closed, when the caller closed stderr (``2>&-``)
            self.on = bool(self.stream.isatty())
        except (AttributeError, ValueError, OSError):
            self.on = False
        self.total, self.done, self.t0, self.new = total, done, time.perf_counter(), 0
        self.draw()

    def add(self, n: int) -> None:
        self.done += n
        self.new += n
        self.draw()

    def draw(self) -> None:
        if not self.on:
            return
        el = time.perf_counter() - self.t0
        rate = self.new / el if el > 0 else 0.0
        left = (self.total - self.done) / rate if rate > 0 else float("nan")
        frac = self.done / self.total if self.total else 1.0
        bar = "#" * int(30 * frac)
        eta = f"{left:5.0f} s" if left == left else "    ?"
        self.stream.write(
            f"\r[{bar:30s}] {self.done}/{self.total} runs  {rate:6.1f} runs/s  ETA {eta}"
        )
        self.stream.flush()

    def close(self) -> None:
        if self.on:
            self.stream.write("\n")


def bench(
    db: str | Path = "results.db",
    *,
    scenarios: Sequence[str] = SHIPPED,
    planners: Sequence[str] = DEFAULT_PLANNERS,
    trials: int = 100,
    seed: int = 0,
    workers: int = -1,
    settings: Iterable[str] = (),
    name: str = "bench",
    scheduler: str | None = None,
    progress: bool = True,
    on_chunk: Callable[[int], None] | None = None,
    force_workers: bool = False,
    simplify: bool = False,
    approximate: bool = False,
) -> dict[str, int]:
    """Run every missing (scenario, planner, trial) into `db`. Returns counts of runs
    wanted, already stored and added. `workers`: 1 serial, -1 all cores, n processes
    (at most the number of cores unless `force_workers`); `scheduler`: a
    dask.distributed address instead of local processes. Every run is checked against
    `ncrrt.limits` before the first one starts. `simplify`: also simplify each found
    path (OMPL's simplified_* columns beside the raw ones); `approximate`: store a failed
    run's path to the node nearest the goal, flagged ``approximate_solution`` (status 5,
    never solved)."""
    _check_arguments(trials, seed, workers, scheduler, scenarios, planners)
    scenarios = _scenario_keys(scenarios, trials)
    planners = list(dict.fromkeys(planners))
    for p in planners:
        get_planner(p)
    user = user_settings(settings, planners)
    params = {sc: scenario_params(sc, planners, user) for sc in scenarios}
    for sc in scenarios:
        for p in planners:
            try:
                limits.check_run(load_scenario(sc).map, get_planner(p), params[sc][p])
            except InputError as e:
                raise InputError(f"{p} on {Path(sc).name}: {e}") from None
    workers = limits.effective_workers(workers, force_workers)
    con = D.open_for_writing(db)
    try:
        extra = {k: True for k, v in (("simplify", simplify), ("approximate", approximate)) if v}
        exps = _experiments(name, scenarios, params, trials, seed, extra)
        exp_ids: dict[str, int] = {}
        pl_ids: dict[tuple[str, str], int] = {}
        for sc, e in zip(scenarios, exps, strict=True):
            ids, pls = D.prepare(con, [e], params[sc])
            exp_ids.update(ids)
            pl_ids.update({(sc, p): i for p, i in pls.items()})
        tasks, stored, total = [], 0, 0
        for sc in scenarios:
            for p in planners:
                ids = (exp_ids[sc], pl_ids[(sc, p)])
                flags = (bool(simplify), bool(approximate))
                got, have, n = _missing(con, ids, sc, p, params[sc][p], trials, seed, flags)
                tasks += got
                stored += have
                total += n
        bar = Progress(total, stored) if progress else None
        added = 0
        t0 = time.perf_counter()
        chunks = _execute(tasks, workers, scheduler)
        try:
            for rows in chunks:
                added += D.store_runs(con, _with_ids(rows, exp_ids, pl_ids))
                if bar:
                    bar.add(len(rows))
                if on_chunk:
                    on_chunk(added)
        finally:
            chunks.close()  # workers end now, on an error too
            if bar:
                bar.close()
        elapsed = time.perf_counter() - t0
        D.add_total_time(con, exp_ids.values(), elapsed / len(scenarios))
        # a trial another bench of the same name stored meanwhile is kept, not doubled
        return {"wanted": total, "stored_before": stored, "added": added}
    finally:
        con.close()


def _check_arguments(trials, seed, workers, scheduler, scenarios, planners) -> None:
    """`bench`'s arguments, refused before any work with what is wrong."""
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise InputError(f"trials must be a positive integer, got {trials!r}")
    if trials > limits.MAX_TRIALS:
        raise InputError(f"trials must be at most {limits.MAX_TRIALS:_}, got {trials:_}")
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
        raise InputError(f"seed must be an integer from 0 to 2**63 - 1, got {seed!r}")
    if isinstance(workers, bool) or not isinstance(workers, int) or workers == 0 or workers < -1:
        raise InputError(f"workers must be -1 (all cores) or a positive integer, got {workers}")
    if scheduler is not None:
        _check_scheduler(scheduler)
    if not scenarios or not planners:
        raise InputError("a bench needs at least one scenario and one planner")


def _scenario_keys(scenarios: Sequence[str], trials: int) -> list[str]:
    """The scenarios as stored keys, each once, every one loaded and its queries within
    the limits: a user's scenario file by its absolute path, so replay works from
    anywhere."""
    for sc in scenarios:
        load_scenario(sc)  # unknown names and bad files fail here, before any work
    keys = list(
        dict.fromkeys(
            s if s in SHIPPED or s in CSPACE or s.startswith("{") else str(Path(s).resolve())
            for s in map(str, scenarios)
        )
    )
    for sc in keys:
        n = len(load_scenario(sc).queries)
        if n:
            try:
                limits.check_queries(n, trials)
            except InputError as e:
                raise InputError(f"scenario {load_scenario(sc).name}: {e}") from None
    return keys


def _missing(con, ids, sc: str, p: str, params, trials: int, seed: int, flags) -> tuple:
    """(tasks, trials stored, trials wanted) of planner `p` on scenario `sc`: the trials
    the database (experiment and planner ids `ids`) lacks, in chunks of `CHUNK`. Trial
    q * trials + k is query q with seed k of a query scenario."""
    queries = [q.index for q in load_scenario(sc).queries]
    n = trials * max(1, len(queries))
    seeds = trial_seeds(seed, n)
    have = D.stored_trials(con, *ids)
    missing = [t for t in range(n) if t not in have]
    tasks = []
    for i in range(0, len(missing), CHUNK):
        part = tuple(missing[i : i + CHUNK])
        qs = tuple(queries[t // trials] for t in part) if queries else ()
        seeds_of = tuple(seeds[t] for t in part)
        tasks.append(Task(sc, get_planner(p), params, part, seeds_of, qs, *flags))
    return tasks, len(have), n


_SCHEDULER = re.compile(r"(tcp|tls|ucx|ws|wss|inproc)://[^\s/:]+(:[0-9]{1,5})?/?")


def _check_scheduler(scheduler: str) -> None:
    """A dask scheduler address of the form PROTOCOL://HOST[:PORT], with dask installed."""
    if not isinstance(scheduler, str) or not _SCHEDULER.fullmatch(scheduler.strip()):
        raise InputError(
            f"--scheduler must be an address such as tcp://HOST:PORT, got {scheduler!r}"
        )
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise InputError("--scheduler needs dask: pip install 'ncrrt[dask]'") from None


def _worker_init(parent: int) -> None:
    """Set up a worker process: the parent handles Ctrl-C (the worker ignores SIGINT), and
    the worker exits as soon as its parent is gone, however the parent died: the kernel
    kills it (Linux, PR_SET_PDEATHSIG), and a thread checks the parent twice a second
    (elsewhere, and between compiled calls)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):  # pragma: no cover - no prctl
            pass
    if os.getppid() != parent:  # the parent died before the line above
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def _watch_parent(parent: int) -> None:
    while True:
        time.sleep(0.5)
        if os.getppid() != parent:
            os._exit(1)


def warm_in_parent(tasks: list[Task]) -> None:
    """Compile (or load from the disk cache) here what the tasks' workers will run: one
    two-iteration plan per distinct (scenario, planner, parameters). Workers then load
    every kernel from disk, and no two processes compile the same code at once."""
    from .core import plan

    seen = set()
    for t in tasks:
        key = (t.scenario, t.planner.name, repr(sorted(t.params.items())), t.simplify)
        if key in seen:
            continue
        seen.add(key)
        problem = Problem.from_scenario(t.scenario, t.queries[0] if t.queries else None)
        params = {**t.params, "max_iterations": 2}
        params.pop("max_time", None)
        params.pop("max_checks", None)
        try:
            plan(problem.space, problem.start, problem.goal, planner=t.planner, seed=0, **params)
        except Exception:
            continue


#: seconds `bench --scheduler` waits for the dask scheduler to answer
SCHEDULER_TIMEOUT = 10


def _execute(tasks: list[Task], workers: int, scheduler: str | None):
    if not tasks:
        return
    if scheduler:
        from distributed import Client, as_completed

        try:
            client = Client(scheduler, timeout=SCHEDULER_TIMEOUT)
        except (OSError, ValueError, TypeError) as e:
            raise InputError(f"cannot reach the dask scheduler at {scheduler}: {e}") from None
        try:
            futures = client.map(run_task, tasks, pure=False)
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            client.close()
        return
    n = limits.effective_workers(workers, force=True)
    if n == 1 or len(tasks) == 1:
        for t in tasks:
            yield run_task(t)
        return
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    warm_in_parent(tasks)
    ctx = mp.get_context("spawn")
    _quiet_resource_tracker()
    ex = ProcessPoolExecutor(
        max_workers=min(n, len(tasks)),
        mp_context=ctx,
        initializer=_worker_init,
        initargs=(os.getpid(),),
    )
    try:
        # workers start while the submits run: with SIGINT blocked here they inherit
        # that, so a Ctrl-C even while they start up reaches the parent alone, and the
        # parent takes it as soon as the submits are done (where signals cannot be
        # blocked, SIGINT is ignored meanwhile instead, and a Ctrl-C then is lost)
        with _sigint_held():
            futures = [ex.submit(run_task, t) for t in tasks]
        for fut in as_completed(futures):
            yield fut.result()
    except BrokenProcessPool:
        _stop(ex)
        raise EnvironmentProblem(
            "a worker process died (killed, or out of memory); the runs stored so far are "
            "kept, rerun the same command to resume"
        ) from None
    except BaseException:  # Ctrl-C, SIGTERM, an error storing a chunk
        _stop(ex)
        raise
    ex.shutdown(wait=True)


@contextmanager
def _sigint_held():
    """SIGINT blocked (else ignored) in the main thread for the block, so that processes
    started in it inherit that; a SIGINT that came meanwhile is delivered at its end."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    if hasattr(signal, "pthread_sigmask"):
        # the mask is what the workers inherit; the handler is for this process, where
        # another thread (which does not block SIGINT) may take the signal and have the
        # handler run here meanwhile, in the middle of starting a worker
        seen: list[int] = []
        old = signal.signal(signal.SIGINT, lambda signum, frame: seen.append(signum))
        old_mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            yield
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old_mask)
            signal.signal(signal.SIGINT, old)
        if seen:
            signal.raise_signal(signal.SIGINT)  # now, through the caller's handler
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)  # pragma: no cover - Windows
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def _quiet_resource_tracker() -> None:
    """Start multiprocessing's resource tracker with its stderr on the null device. When
    the bench is killed (SIGKILL), the tracker still removes the pool's semaphores, but
    its "leaked semaphore" warnings would reach the caller's stderr; nothing is lost, as
    nothing is left to clean up by hand."""
    from multiprocessing import resource_tracker

    tracker = resource_tracker._resource_tracker
    if getattr(tracker, "_fd", None) is not None:
        return  # running already (a bench before this one in this process)
    with suppress(AttributeError, ValueError, OSError):
        sys.stderr.flush()
    try:
        saved = os.dup(2)
    except OSError:  # no stderr at all: the tracker has nowhere to write anyway
        tracker.ensure_running()
        return
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(null, 2)
        finally:
            os.close(null)
        tracker.ensure_running()
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def _stop(ex) -> None:
    """Shut the pool down at once: pending chunks cancelled, running workers ended (a
    chunk in flight is simply run again on resume)."""
    procs = list(getattr(ex, "_processes", {}).values())  # no public way to end them
    # end the workers before the pool closes its queues: a worker still starting up
    # that found its queue closed first would print an EOFError traceback
    for proc in procs:
        if proc.is_alive():
            proc.terminate()
    for proc in procs:
        proc.join(5)
    # the pool's manager thread (taken before shutdown, which drops the reference) is let
    # finish closing its wake-up pipe now: left running, it can close that pipe just as
    # the interpreter's exit hook writes to it, and Python then prints an "Exception
    # ignored ... Bad file descriptor" traceback after our one line
    manager = getattr(ex, "_executor_manager_thread", None)
    ex.shutdown(wait=False, cancel_futures=True)
    if manager is not None:
        manager.join(5)


def replay(db: str | Path, run_id: int):
    """Plan stored run `run_id` again; returns (scenario, result, stored path)."""
    from .stored import plan_again, stored_run

    sc, row, problem = stored_run(db, run_id)
    stored = np.asarray(row["path"], dtype=float)
    dim = int(sc.map.dim)
    if len(stored) == 0:
        stored = stored.reshape(0, dim)
    elif stored.shape[1] != dim:
        raise InputError(
            f"run {run_id} in {db}: its stored path has points of {stored.shape[1]} "
            f"coordinates, but scenario {sc.name} has {dim}"
        )
    return sc, plan_again(problem, row), stored
