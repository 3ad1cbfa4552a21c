"""The paper's experiment at any scale: every (scenario, planner, trial), stored in SQLite.

The database follows OMPL's benchmark layout (tables ``experiments``, ``plannerConfigs``,
``runs``, ``enums``, ``progress``; OMPL's column names where the measure is the same:
``time``, ``solved``, ``solution_length``, ``graph_states``, ``status``, ...) so Planner
Arena can open it, plus our own columns (trial, seed, iterations, route, counts, path).
One experiment row per (bench name, scenario).

Trial t of every scenario and planner uses the seed drawn from the t-th child of
``SeedSequence(root)``: seeds do not depend on worker count or order, and planners are
compared on common random numbers. Each chunk of trials is stored in one transaction
under a uniqueness constraint, so an interrupted bench (Ctrl-C or SIGKILL) resumes with
the missing trials only, none stored twice and no half-written row.
"""

from __future__ import annotations

import json
import os
import platform
import socket
import sqlite3
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from . import _kernels as K
from .errors import InputError
from .planners import get_planner
from .scenario import SHIPPED, load_scenario

DEFAULT_PLANNERS = ("rrt-basic", "rrt-goal-bias", "rrt-goal-zoom", "ncrrt", "ncrrt-goal-bias")
STATUS = ("success", "iteration_budget", "sampler_exhausted", "aborted")
ROUTES = ("none", "short", "long")
COUNT_COLUMNS = tuple(K.COUNT_NAMES)
CHUNK = 10  # trials per task: one transaction each

SCHEMA = f"""
CREATE TABLE IF NOT EXISTS experiments (
    id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512), totaltime REAL,
    timelimit REAL, memorylimit REAL, runcount INTEGER, version VARCHAR(128),
    hostname VARCHAR(1024), cpuinfo TEXT, date DATETIME, seed INTEGER, setup TEXT);
CREATE TABLE IF NOT EXISTS plannerConfigs (
    id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) NOT NULL, settings TEXT);
CREATE TABLE IF NOT EXISTS enums (
    name VARCHAR(512), value INTEGER, description TEXT, PRIMARY KEY (name, value));
CREATE TABLE IF NOT EXISTS runs (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    experimentid INTEGER, plannerid INTEGER,
    time REAL, solved BOOLEAN, approximate_solution BOOLEAN, status ENUM,
    solution_length REAL, solution_segments INTEGER, graph_states INTEGER,
    graph_motions INTEGER, iterations INTEGER, collision_checks INTEGER,
    trial INTEGER, seed INTEGER, route ENUM, route_by_length ENUM,
    {", ".join(f"{c} INTEGER" for c in COUNT_COLUMNS)},
    path TEXT,
    UNIQUE (experimentid, plannerid, trial),
    FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,
    FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE);
CREATE TABLE IF NOT EXISTS progress (
    runid INTEGER, time REAL, PRIMARY KEY (runid, time),
    FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE);
"""

RUN_COLUMNS = (
    "experimentid",
    "plannerid",
    "time",
    "solved",
    "approximate_solution",
    "status",
    "solution_length",
    "solution_segments",
    "graph_states",
    "graph_motions",
    "iterations",
    "collision_checks",
    "trial",
    "seed",
    "route",
    "route_by_length",
    *COUNT_COLUMNS,
    "path",
)


def trial_seeds(root: int, trials: int) -> list[int]:
    """Seed of trial t: 63 bits of the t-th child of SeedSequence(root)."""
    children = np.random.SeedSequence(root).spawn(trials)
    return [int(c.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1)) for c in children]


def parse_settings(items: Iterable[str], planners: Sequence[str]) -> dict[str, dict[str, Any]]:
    """``PLANNER.PARAM=VALUE`` items (PLANNER may be ``*``) into per-planner overrides,
    each checked against that planner's parameter table."""
    out: dict[str, dict[str, Any]] = {p: {} for p in planners}
    for item in items:
        key, sep, value = item.partition("=")
        planner, dot, param = key.strip().partition(".")
        if not sep or not dot or not planner or not param or not value.strip():
            raise InputError(f"--set takes PLANNER.PARAM=VALUE (PLANNER may be *), got {item!r}")
        targets = list(planners) if planner == "*" else [planner]
        for t in targets:
            if t not in out:
                raise InputError(f"--set {item}: planner {t!r} is not in this bench")
            if param in out[t]:
                raise InputError(f"--set {item}: {t}.{param} is set twice")
            pl = get_planner(t)
            if param not in pl.parameter_names:
                if planner == "*":
                    continue
                raise InputError(
                    f"--set {item}: planner {t} has no parameter {param!r}; its parameters: "
                    f"{', '.join(pl.parameter_names)}"
                )
            out[t][param] = value.strip()
    return {p: get_planner(p).resolve(kw) for p, kw in out.items()}


@dataclass(frozen=True)
class Task:
    """A chunk of trials of one (scenario, planner), run in any process."""

    scenario: str
    planner: str
    params: Mapping[str, Any]
    trials: tuple[int, ...]
    seeds: tuple[int, ...]


def run_task(task: Task) -> list[dict[str, Any]]:
    """Plan every trial of `task`; rows without the database ids."""
    from .core import plan

    sc = load_scenario(task.scenario)
    rows = []
    for trial, seed in zip(task.trials, task.seeds, strict=True):
        r = plan(sc.map, sc.start, sc.goal, planner=task.planner, seed=seed, **task.params)
        route = sc.route_of(r.path)
        by_len = sc.route_by_length(r.length) if r.success else None
        c = r.counts
        rows.append(
            {
                "scenario": task.scenario,
                "planner": task.planner,
                "time": r.time_s,
                "solved": int(r.success),
                "approximate_solution": 0,
                "status": STATUS.index(r.status),
                "solution_length": r.length if r.success else None,
                "solution_segments": max(len(r.path) - 1, 0),
                "graph_states": r.tree_size,
                "graph_motions": r.tree_size - 1,
                "iterations": r.iterations,
                "collision_checks": c["point_checks"] + c["motion_checks"],
                "trial": trial,
                "seed": seed,
                "route": ROUTES.index(route or "none"),
                "route_by_length": ROUTES.index(by_len or "none"),
                **{k: c[k] for k in COUNT_COLUMNS},
                "path": json.dumps(r.path.tolist()),
            }
        )
    return rows


def connect(db: str | Path) -> sqlite3.Connection:
    path = Path(db)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"cannot write database {path}: folder {parent} does not exist")
    if path.exists() and not os.access(path, os.W_OK):
        raise InputError(f"cannot write database {path}: the file is not writable")
    if not path.exists() and not os.access(parent, os.W_OK):
        raise InputError(f"cannot write database {path}: folder {parent} is not writable")
    try:
        con = sqlite3.connect(path, timeout=30)
    except sqlite3.Error as e:
        raise InputError(f"cannot write database {path}: {e}") from None
    try:
        con.executescript(SCHEMA)
    except sqlite3.DatabaseError as e:
        con.close()
        if "unable to open" in str(e) or "readonly" in str(e):
            raise InputError(f"cannot write database {path}: {e}") from None
        raise InputError(f"{path} is not a usable SQLite database: {e}") from None
    con.execute("PRAGMA foreign_keys = ON")
    return con


def _setup(name, scenario, planners_params, trials, root) -> str:
    return json.dumps(
        {
            "bench": name,
            "scenario": scenario,
            "planners": {p: planners_params[p] for p in sorted(planners_params)},
            "trials": trials,
            "root_seed": root,
        },
        sort_keys=True,
    )


def _prepare(con, name, scenarios, planners_params, trials, root):
    """Experiment and planner ids, creating rows as needed; refuses other settings."""
    from . import __version__

    exp_ids, pl_ids = {}, {}
    for sc in scenarios:
        ename = f"{name}/{sc}"
        setup = _setup(name, sc, planners_params, trials, root)
        row = con.execute("SELECT id, setup FROM experiments WHERE name = ?", (ename,)).fetchone()
        if row is not None:
            if row[1] != setup:
                raise InputError(
                    f"the database already holds experiment {ename!r} with other settings; "
                    f"use another --name or another --db (nothing was changed)"
                )
            exp_ids[sc] = row[0]
            continue
        cur = con.execute(
            "INSERT INTO experiments (name, totaltime, timelimit, memorylimit, runcount, "
            "version, hostname, cpuinfo, date, seed, setup) VALUES (?,?,?,?,?,?,?,?,?,?,?)",
            (
                ename,
                0.0,
                0.0,
                0.0,
                trials,
                f"ncrrt {__version__}",
                socket.gethostname(),
                platform.processor() or platform.machine(),
                datetime.now(UTC).isoformat(),
                root,
                setup,
            ),
        )
        exp_ids[sc] = cur.lastrowid
    for p, params in planners_params.items():
        settings = json.dumps(params, sort_keys=True)
        row = con.execute(
            "SELECT id FROM plannerConfigs WHERE name = ? AND settings = ?", (p, settings)
        ).fetchone()
        if row is None:
            row = (
                con.execute(
                    "INSERT INTO plannerConfigs (name, settings) VALUES (?, ?)", (p, settings)
                ).lastrowid,
            )
        pl_ids[p] = row[0]
    for ename, values in (("status", STATUS), ("route", ROUTES), ("route_by_length", ROUTES)):
        for i, v in enumerate(values):
            con.execute("INSERT OR IGNORE INTO enums VALUES (?, ?, ?)", (ename, i, v))
    con.commit()
    return exp_ids, pl_ids


def _store(con, rows, exp_ids, pl_ids) -> int:
    values = []
    for r in rows:
        r = dict(r)
        r["experimentid"] = exp_ids[r.pop("scenario")]
        r["plannerid"] = pl_ids[r.pop("planner")]
        values.append(tuple(r[c] for c in RUN_COLUMNS))
    with con:  # one transaction: all rows of the chunk or none
        cur = con.executemany(
            f"INSERT OR IGNORE INTO runs ({', '.join(RUN_COLUMNS)}) "
            f"VALUES ({', '.join('?' * len(RUN_COLUMNS))})",
            values,
        )
    return cur.rowcount


class Progress:
    """A progress bar with rate and ETA on a terminal; silent otherwise."""

    def __init__(self, total: int, done: int = 0, stream=None) -> None:
        self.stream = stream or sys.stderr
        self.on = self.stream.isatty()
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
) -> dict[str, int]:
    """Run every missing (scenario, planner, trial) into `db`. Returns counts of runs
    wanted, already stored and added. `workers`: 1 serial, -1 all cores, n processes;
    `scheduler`: a dask.distributed address instead of local processes."""
    if not isinstance(trials, int) or trials < 1:
        raise InputError(f"trials must be a positive integer, got {trials!r}")
    if not isinstance(seed, int) or seed < 0:
        raise InputError(f"seed must be a non-negative integer, got {seed!r}")
    if not scenarios or not planners:
        raise InputError("a bench needs at least one scenario and one planner")
    for sc in scenarios:
        load_scenario(sc)  # unknown names and bad files fail here, before any work
    # a user's scenario file is recorded by its absolute path, so replay works from anywhere
    scenarios = [s if s in SHIPPED else str(Path(s).resolve()) for s in map(str, scenarios)]
    planners = list(dict.fromkeys(planners))
    for p in planners:
        get_planner(p)
    params = parse_settings(settings, planners)
    con = connect(db)
    try:
        exp_ids, pl_ids = _prepare(con, name, scenarios, params, trials, seed)
        seeds = trial_seeds(seed, trials)
        tasks, stored = [], 0
        for sc in scenarios:
            for p in planners:
                have = {
                    t
                    for (t,) in con.execute(
                        "SELECT trial FROM runs WHERE experimentid = ? AND plannerid = ?",
                        (exp_ids[sc], pl_ids[p]),
                    )
                }
                stored += len(have)
                missing = [t for t in range(trials) if t not in have]
                for i in range(0, len(missing), CHUNK):
                    part = tuple(missing[i : i + CHUNK])
                    tasks.append(Task(sc, p, params[p], part, tuple(seeds[t] for t in part)))
        total = len(scenarios) * len(planners) * trials
        bar = Progress(total, stored) if progress else None
        added = 0
        t0 = time.perf_counter()
        for rows in _execute(tasks, workers, scheduler):
            added += _store(con, rows, exp_ids, pl_ids)
            if bar:
                bar.add(len(rows))
            if on_chunk:
                on_chunk(added)
        if bar:
            bar.close()
        elapsed = time.perf_counter() - t0
        with con:
            for sc in scenarios:
                con.execute(
                    "UPDATE experiments SET totaltime = totaltime + ? WHERE id = ?",
                    (elapsed / len(scenarios), exp_ids[sc]),
                )
        return {"wanted": total, "stored_before": stored, "added": added}
    finally:
        con.close()


def _execute(tasks: list[Task], workers: int, scheduler: str | None):
    if not tasks:
        return
    if scheduler:
        try:
            from distributed import Client, as_completed
        except ImportError:
            raise InputError("--scheduler needs dask: pip install 'ncrrt[dask]'") from None
        try:
            client = Client(scheduler, timeout=10)
        except OSError as e:
            raise InputError(f"cannot reach the dask scheduler at {scheduler}: {e}") from None
        try:
            futures = client.map(run_task, tasks, pure=False)
            for fut in as_completed(futures):
                yield fut.result()
        finally:
            client.close()
        return
    if workers == 0 or workers < -1:
        raise InputError(f"workers must be -1 (all cores) or a positive integer, got {workers}")
    n = (os.cpu_count() or 1) if workers == -1 else workers
    if n == 1 or len(tasks) == 1:
        for t in tasks:
            yield run_task(t)
        return
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    ctx = mp.get_context("spawn")
    with ProcessPoolExecutor(max_workers=n, mp_context=ctx) as ex:
        futures = [ex.submit(run_task, t) for t in tasks]
        try:
            for fut in as_completed(futures):
                yield fut.result()
        except BaseException:
            for f in futures:
                f.cancel()
            raise


def replay(db: str | Path, run_id: int):
    """Plan stored run `run_id` again; returns (scenario, result, stored path)."""
    from .core import plan

    path = Path(db)
    if not path.exists():
        raise InputError(f"database not found: {path}")
    con = sqlite3.connect(path)
    try:
        row = con.execute(
            "SELECT r.seed, r.path, e.setup, p.name, p.settings FROM runs r "
            "JOIN experiments e ON e.id = r.experimentid "
            "JOIN plannerConfigs p ON p.id = r.plannerid WHERE r.id = ?",
            (run_id,),
        ).fetchone()
    except sqlite3.DatabaseError as e:
        raise InputError(f"{path} is not an ncrrt results database: {e}") from None
    finally:
        con.close()
    if row is None:
        raise InputError(f"no run with id {run_id} in {path}")
    seed, stored_path, setup, planner, settings = row
    sc = load_scenario(json.loads(setup)["scenario"])
    params = json.loads(settings)
    result = plan(sc.map, sc.start, sc.goal, planner=planner, seed=seed, **params)
    return sc, result, np.array(json.loads(stored_path), dtype=float).reshape(-1, 2)
