"""The results database: its schema and every query ncrrt makes of it.

The layout is OMPL's benchmark database (the tables ``experiments``, ``plannerConfigs``,
``runs``, ``progress`` and ``enums`` and the views ``bestPlannerConfigs`` and
``bestPlannerConfigsPerExperiment``, with OMPL's column names and its ``PlannerStatus``
numbering), so Planner Arena and OMPL's scripts read it. ncrrt adds columns of its own:
``experiments.bench`` and ``.scenario``; ``plannerConfigs.settings_json`` (the exact,
typed parameters that replay needs, beside OMPL's ``key = value`` text in ``settings``);
and on ``runs`` the trial, seed, iterations, routes, counters and the path, and for a
bench over queries (``ncrrt bench --scen``) the query's index, bucket, optimal length and,
on grid maps, its any-angle reference length (``anyangle_length``).

The reading functions return clean data or raise an `InputError` that names the run (or
experiment) and the column: a database damaged on disk (a page overwritten, text that is
not UTF-8) or edited by hand (a ``setup`` that is not JSON, a ``route`` outside `ROUTES`,
a ``path`` cut short or of the wrong shape) is refused, never passed on.

A file is ours when its header says so: ``PRAGMA application_id`` is `APPLICATION_ID` and
``PRAGMA user_version`` is `SCHEMA_VERSION`, or an older version of `UPGRADES`: such a
file is read as it is and upgraded in place (its missing columns added, NULL in its
stored runs) when a bench writes to it. Any other non-empty SQLite file is refused
before anything is written to it. `bench`, `replay` and the report call the functions
here; nothing else in ncrrt writes SQL.
"""

from __future__ import annotations

import json
import math
import os
import sqlite3
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any

from .codes import COUNT_NAMES, Status
from .errors import EnvironmentProblem, InputError

APPLICATION_ID = 0x6E637274  # "ncrt"
# 2: runs.query_index, query_bucket, optimal_length; 3: progress costs; 4: runs.anyangle_length
SCHEMA_VERSION = 4
#: Older schema versions still read, and upgraded in place when a bench writes to them:
#: version -> the columns (table, column, type) it lacks. A version-3 file read by the
#: report has no any-angle reference lengths (its queries show none).
UPGRADES: dict[int, tuple[tuple[str, str, str], ...]] = {
    3: (("runs", "anyangle_length", "REAL"),),
}
ROUTES = ("none", "short", "long")
LOCK_TIMEOUT_S = 30.0
#: What a damaged file is said to be when SQLite's own message cannot be decoded.
_DAMAGED = "its pages are damaged (SQLite reports bytes that are not text)"

#: OMPL's standard run columns (ompl::tools::Benchmark, geometric planners), in OMPL's
#: types; the ones ncrrt cannot measure stay NULL.
OMPL_RUN_COLUMNS = (
    ("time", "REAL"),
    ("memory", "REAL"),
    ("status", "ENUM"),
    ("solved", "BOOLEAN"),
    ("valid_segment_fraction", "REAL"),
    ("approximate_solution", "BOOLEAN"),
    ("solution_difference", "REAL"),
    ("solution_length", "REAL"),
    ("solution_smoothness", "REAL"),
    ("solution_clearance", "REAL"),
    ("solution_segments", "INTEGER"),
    ("correct_solution", "BOOLEAN"),
    ("correct_solution_strict", "BOOLEAN"),
    ("simplification_time", "REAL"),
    ("simplified_solution_length", "REAL"),
    ("simplified_solution_smoothness", "REAL"),
    ("simplified_solution_clearance", "REAL"),
    ("simplified_solution_segments", "INTEGER"),
    ("simplified_correct_solution", "BOOLEAN"),
    ("simplified_correct_solution_strict", "BOOLEAN"),
    ("graph_states", "INTEGER"),
    ("graph_motions", "INTEGER"),
)
#: ncrrt's own run columns.
NCRRT_RUN_COLUMNS = (
    ("iterations", "INTEGER"),
    ("collision_checks", "INTEGER"),
    ("trial", "INTEGER NOT NULL"),
    ("seed", "INTEGER NOT NULL"),
    ("route", "ENUM"),
    ("route_by_length", "ENUM"),
    *((c, "INTEGER") for c in COUNT_NAMES),
    ("path", "TEXT"),
    ("query_index", "INTEGER"),  # NULL outside query benches
    ("query_bucket", "INTEGER"),
    ("optimal_length", "REAL"),
    # the query's any-angle reference length (Lazy Theta*, `ncrrt.gridsearch.
    # reference_length`) on grid maps; NULL elsewhere, and when no path joins them
    ("anyangle_length", "REAL"),
    # the distance from a failed run's nearest node to the goal, under the name OMPL's
    # users ask for (the same number as OMPL's solution_difference; NULL when solved)
    ("approx_goal_distance", "REAL"),
)
#: The columns a stored run fills (besides its id), in insertion order.
RUN_COLUMNS = (
    "experimentid",
    "plannerid",
    *(c for c, _ in OMPL_RUN_COLUMNS),
    *(c for c, _ in NCRRT_RUN_COLUMNS),
)

_COLUMNS_SQL = ",\n    ".join(f"{c} {t}" for c, t in (*OMPL_RUN_COLUMNS, *NCRRT_RUN_COLUMNS))

# One row per (planner config, experiment): the mean of solved and of the total time
# (planning plus simplification). The views keep, per planner name, the config that
# solved most often, the faster one on a tie.
_PER_CONFIG = """
SELECT r.plannerid AS plannerid, p.name AS plannerName, r.experimentid AS experimentid,
       AVG(r.solved) AS avg_solved,
       AVG(r.time + COALESCE(r.simplification_time, 0)) AS avg_total_time
FROM runs r JOIN plannerConfigs p ON p.id = r.plannerid
GROUP BY r.plannerid, r.experimentid"""
_PER_CONFIG_ALL = """
SELECT r.plannerid AS plannerid, p.name AS plannerName,
       AVG(r.solved) AS avg_solved,
       AVG(r.time + COALESCE(r.simplification_time, 0)) AS avg_total_time
FROM runs r JOIN plannerConfigs p ON p.id = r.plannerid
GROUP BY r.plannerid"""

SCHEMA = (
    """CREATE TABLE experiments (
    id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) NOT NULL UNIQUE,
    totaltime REAL, timelimit REAL, memorylimit REAL, runcount INTEGER,
    version VARCHAR(128), hostname VARCHAR(1024), cpuinfo TEXT, date DATETIME,
    seed INTEGER, setup TEXT, bench TEXT NOT NULL, scenario TEXT NOT NULL)""",
    """CREATE TABLE plannerConfigs (
    id INTEGER PRIMARY KEY AUTOINCREMENT, name VARCHAR(512) NOT NULL, settings TEXT,
    settings_json TEXT NOT NULL, UNIQUE (name, settings_json))""",
    """CREATE TABLE enums (
    name VARCHAR(512), value INTEGER, description TEXT, PRIMARY KEY (name, value))""",
    f"""CREATE TABLE runs (
    id INTEGER PRIMARY KEY AUTOINCREMENT, experimentid INTEGER NOT NULL,
    plannerid INTEGER NOT NULL,
    {_COLUMNS_SQL},
    UNIQUE (experimentid, plannerid, trial),
    FOREIGN KEY (experimentid) REFERENCES experiments(id) ON DELETE CASCADE,
    FOREIGN KEY (plannerid) REFERENCES plannerConfigs(id) ON DELETE CASCADE)""",
    """CREATE TABLE progress (
    runid INTEGER, time REAL, iterations INTEGER, best_cost REAL, PRIMARY KEY (runid, time),
    FOREIGN KEY (runid) REFERENCES runs(id) ON DELETE CASCADE)""",
    f"""CREATE VIEW bestPlannerConfigsPerExperiment AS
SELECT plannerid, experimentid, avg_solved, avg_total_time FROM (
  SELECT *, ROW_NUMBER() OVER (PARTITION BY plannerName, experimentid
                               ORDER BY avg_solved DESC, avg_total_time ASC) AS rank
  FROM ({_PER_CONFIG})) WHERE rank = 1""",
    f"""CREATE VIEW bestPlannerConfigs AS
SELECT plannerid, avg_solved, avg_total_time FROM (
  SELECT *, ROW_NUMBER() OVER (PARTITION BY plannerName
                               ORDER BY avg_solved DESC, avg_total_time ASC) AS rank
  FROM ({_PER_CONFIG_ALL})) WHERE rank = 1""",
)


class SettingsConflict(InputError):
    """The database holds an experiment of this name with other settings (`prepare`)."""

    def __init__(self, message: str, experiment: str) -> None:
        super().__init__(message)
        self.experiment = experiment


# ---------------------------------------------------------------- opening
def _environment_error(where: str, e: sqlite3.Error) -> EnvironmentProblem | InputError:
    """One clear line for what SQLite says when the file cannot be written: a problem of
    the environment (locked, read-only, disk full: `EnvironmentProblem`) or, for anything
    else, of the file (`InputError`)."""
    text = " ".join(str(e).split())
    if "locked" in text or "busy" in text:
        return EnvironmentProblem(
            f"database {where} is locked by another process (waited {LOCK_TIMEOUT_S:g} s)"
        )
    if "full" in text:
        return EnvironmentProblem(f"cannot write database {where}: the disk is full")
    if "readonly" in text or "unable to open" in text or "disk I/O" in text:
        return EnvironmentProblem(f"cannot write database {where}: {text}")
    return InputError(f"database {where}: {text}")


def as_environment_problem(e: BaseException) -> EnvironmentProblem | None:
    """An SQLite error that escaped the functions here (a query of a locked database,
    say) as an `EnvironmentProblem` when it is one, else None."""
    if isinstance(e, sqlite3.OperationalError):
        got = _environment_error("(results database)", e)
        return got if isinstance(got, EnvironmentProblem) else None
    return None


def as_input_error(e: BaseException) -> InputError | None:
    """An SQLite error that escaped the functions here and says the file itself is bad
    (damaged, not a database) as an `InputError`, else None."""
    if isinstance(e, sqlite3.DatabaseError) and not isinstance(e, sqlite3.OperationalError):
        return InputError(f"the results database is damaged: {' '.join(str(e).split())}")
    return None


def _decoder(path: Path):
    """SQLite's text_factory for `path`: UTF-8, and an `InputError` naming the file for
    text that is not (a damaged page), instead of a UnicodeDecodeError."""

    def decode(raw: bytes) -> str:
        try:
            return raw.decode("utf-8")
        except UnicodeDecodeError:
            raise InputError(
                f"database {path} is damaged: it holds text that is not UTF-8 "
                f"({raw[:24]!r}...); restore it from a copy or bench into a new --db"
            ) from None

    return decode


@contextmanager
def _reading(con: sqlite3.Connection, what: str) -> Iterator[None]:
    """SQLite errors of a query that reads `what` as one-line errors: a locked or
    unreadable file an `EnvironmentProblem`, a damaged one an `InputError`."""
    try:
        yield
    except sqlite3.OperationalError as e:
        raise _environment_error(_name(con), e) from None
    except sqlite3.DatabaseError as e:
        text = " ".join(str(e).split())
        raise InputError(f"database {_name(con)} is damaged ({text}), in {what}") from None
    except UnicodeDecodeError:
        raise InputError(f"database {_name(con)} is damaged ({_DAMAGED}), in {what}") from None


def _name(con: sqlite3.Connection) -> str:
    try:
        return str(con.execute("PRAGMA database_list").fetchone()[2])
    except sqlite3.Error:
        return "?"


@contextmanager
def _transaction(con: sqlite3.Connection) -> Iterator[None]:
    """BEGIN IMMEDIATE ... COMMIT (ROLLBACK on any error), SQLite's environment errors
    (locked, read-only, disk full) as one-line `EnvironmentProblem`s."""
    try:
        con.execute("BEGIN IMMEDIATE")
    except sqlite3.OperationalError as e:
        raise _environment_error(_name(con), e) from None
    try:
        yield
        con.execute("COMMIT")
    except BaseException as e:
        with suppress(sqlite3.Error):  # SQLite may have rolled back already (disk full)
            con.execute("ROLLBACK")
        if isinstance(e, sqlite3.OperationalError):
            raise _environment_error(_name(con), e) from None
        if isinstance(e, sqlite3.DatabaseError):
            text = " ".join(str(e).split())
            raise InputError(f"database {_name(con)} is damaged ({text})") from None
        if isinstance(e, UnicodeDecodeError):
            raise InputError(f"database {_name(con)} is damaged ({_DAMAGED})") from None
        raise


def _check_file(path: Path) -> None:
    if path.is_dir():
        raise InputError(f"{path} is a folder, not a results database")
    if path.exists() and not path.is_file():
        raise InputError(f"{path} is not a regular file, so it cannot be a results database")


def _state(con: sqlite3.Connection) -> tuple[int, int, int]:
    """(application_id, user_version, number of schema objects) of an open file."""
    app = con.execute("PRAGMA application_id").fetchone()[0]
    ver = con.execute("PRAGMA user_version").fetchone()[0]
    n = con.execute("SELECT COUNT(*) FROM sqlite_master").fetchone()[0]
    return int(app), int(ver), int(n)


def _refuse_foreign(path: Path, app: int, ver: int, n: int, *, writing: bool = False) -> None:
    untouched = " (nothing was changed)" if writing else ""
    if app == APPLICATION_ID and ver != SCHEMA_VERSION and ver not in UPGRADES:
        raise InputError(
            f"{path} is an ncrrt results database of schema version {ver}; this ncrrt "
            f"reads versions {', '.join(map(str, sorted(UPGRADES)))} and {SCHEMA_VERSION} only"
            + (" (made by an older ncrrt: bench into a new --db)" if ver < SCHEMA_VERSION else "")
            + untouched
        )
    if app != APPLICATION_ID and (n or app or ver):
        raise InputError(
            f"{path} is an SQLite database that ncrrt did not make (it lacks ncrrt's "
            f"schema marker, as do databases of ncrrt before schema {SCHEMA_VERSION}); "
            f"{'use another --db' if writing else 'give a database made by ncrrt bench'}"
            f"{untouched}"
        )


def open_for_writing(db: str | Path) -> sqlite3.Connection:
    """A connection to results database `db`, created with our schema when new or empty.

    A file that is not ours (another program's SQLite file, an older layout, not SQLite
    at all) is refused with an `InputError` before anything is written to it.
    """
    path = Path(db)
    _check_file(path)
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"cannot write database {path}: folder {parent} does not exist")
    if path.exists() and not os.access(path, os.W_OK):
        raise EnvironmentProblem(f"cannot write database {path}: the file is not writable")
    if not os.access(parent, os.W_OK):  # SQLite writes its journal beside the file
        raise EnvironmentProblem(f"cannot write database {path}: folder {parent} is not writable")
    try:
        con = sqlite3.connect(path, timeout=LOCK_TIMEOUT_S, isolation_level=None)
    except sqlite3.Error as e:
        raise EnvironmentProblem(f"cannot write database {path}: {e}") from None
    con.text_factory = _decoder(path)
    try:
        _refuse_foreign(path, *_state(con), writing=True)
        if _state(con)[0] != APPLICATION_ID:
            with _transaction(con):
                app, ver, n = _state(con)  # another process may have created it meanwhile
                _refuse_foreign(path, app, ver, n, writing=True)
                if app != APPLICATION_ID:
                    for stmt in SCHEMA:
                        con.execute(stmt)
                    _fill_enums(con)
                    con.execute(f"PRAGMA application_id = {APPLICATION_ID}")
                    con.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
        if _state(con)[1] in UPGRADES:
            _upgrade(con)
        con.execute("PRAGMA foreign_keys = ON")
    except (InputError, EnvironmentProblem):
        con.close()
        raise
    except sqlite3.DatabaseError as e:
        con.close()
        if isinstance(e, sqlite3.OperationalError):
            raise _environment_error(str(path), e) from None
        raise InputError(f"{path} is not a usable SQLite database: {e}") from None
    except UnicodeDecodeError:  # SQLite's own message quotes the damaged bytes
        con.close()
        raise InputError(f"{path} is not a usable SQLite database: {_DAMAGED}") from None
    return con


def _upgrade(con: sqlite3.Connection) -> None:
    """Bring a file of an older schema version (`UPGRADES`) to `SCHEMA_VERSION` in one
    transaction: the columns it lacks are added (NULL in its stored runs)."""
    with _transaction(con):
        ver = _state(con)[1]  # another process may have upgraded it meanwhile
        if ver not in UPGRADES:
            return
        for old in sorted(v for v in UPGRADES if v >= ver):
            for table, column, kind in UPGRADES[old]:
                if not _has_column(con, table, column):
                    con.execute(f"ALTER TABLE {table} ADD COLUMN {column} {kind}")
        con.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")


def _has_column(con: sqlite3.Connection, table: str, column: str) -> bool:
    return any(row[1] == column for row in con.execute(f"PRAGMA table_info({table})"))


def open_for_reading(db: str | Path) -> sqlite3.Connection:
    """A connection to results database `db` that makes no writes of its own
    (``query_only``); `InputError` unless the file is ours. (Not SQLite's read-only mode:
    that cannot read a database whose last writer was killed mid-transaction, since
    SQLite must first roll its journal back.)"""
    path = Path(db)
    if not path.exists():
        raise InputError(f"database not found: {path}")
    _check_file(path)
    try:
        con = sqlite3.connect(path, timeout=LOCK_TIMEOUT_S)
        con.execute("PRAGMA query_only = ON")
    except sqlite3.Error as e:
        raise EnvironmentProblem(f"cannot read database {path}: {e}") from None
    con.text_factory = _decoder(path)
    try:
        app, ver, n = _state(con)
        _refuse_foreign(path, app, ver, n)
        if app != APPLICATION_ID:
            raise InputError(f"{path} is empty: it holds no ncrrt results")
    except (InputError, EnvironmentProblem):
        con.close()
        raise
    except sqlite3.OperationalError as e:
        con.close()
        raise _environment_error(str(path), e) from None
    except sqlite3.DatabaseError as e:
        con.close()
        raise InputError(f"{path} is not an ncrrt results database: {e}") from None
    except UnicodeDecodeError:  # SQLite's own message quotes the damaged bytes
        con.close()
        raise InputError(f"{path} is not an ncrrt results database: {_DAMAGED}") from None
    return con


def _fill_enums(con: sqlite3.Connection) -> None:
    rows = [("status", int(s), s.description) for s in Status]
    for name in ("route", "route_by_length"):
        rows += [(name, i, v) for i, v in enumerate(ROUTES)]
    con.executemany("INSERT OR IGNORE INTO enums (name, value, description) VALUES (?,?,?)", rows)


# ---------------------------------------------------------------- settings
def ompl_settings(params: Mapping[str, Any]) -> str:
    """Planner settings as OMPL's text: one ``key = value`` line per parameter, each line
    closed by ``;``, the way ompl_benchmark_statistics stores a planner's properties."""
    return "".join(f"{k} = {_text(params[k])}\n;" for k in sorted(params))


def _text(v: Any) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    if v is None:
        return ""
    return str(v)


# ---------------------------------------------------------------- writing a bench
_EXPERIMENT_COLUMNS = (
    "name",
    "totaltime",
    "timelimit",
    "memorylimit",
    "runcount",
    "version",
    "hostname",
    "cpuinfo",
    "date",
    "seed",
    "setup",
    "bench",
    "scenario",
)


def prepare(
    con: sqlite3.Connection,
    experiments: Sequence[Mapping[str, Any]],
    planners: Mapping[str, Mapping[str, Any]],
) -> tuple[dict[str, int], dict[str, int]]:
    """Experiment ids by scenario and planner-config ids by planner name, creating rows as
    needed, in one transaction. Each experiment is a mapping with ``name`` (unique in the
    database), ``scenario``, ``bench``, ``setup`` (JSON) and OMPL's other experiment
    fields. An experiment of that name with another setup is refused, nothing changed."""
    exp_ids: dict[str, int] = {}
    pl_ids: dict[str, int] = {}
    with _transaction(con):  # one writer at a time: no two rows of one name
        for e in experiments:
            row = con.execute(
                "SELECT id, setup FROM experiments WHERE name = ?", (e["name"],)
            ).fetchone()
            if row is not None:
                if row[1] != e["setup"]:
                    raise SettingsConflict(
                        f"the database already holds experiment {e['name']!r} with other "
                        "settings; use another --name or another --db (nothing was changed)",
                        e["name"],
                    )
                exp_ids[e["scenario"]] = int(row[0])
                continue
            cur = con.execute(
                f"INSERT INTO experiments ({', '.join(_EXPERIMENT_COLUMNS)}) "
                f"VALUES ({', '.join('?' * len(_EXPERIMENT_COLUMNS))})",
                tuple(e.get(c) for c in _EXPERIMENT_COLUMNS),
            )
            exp_ids[e["scenario"]] = int(cur.lastrowid)
        for name, params in planners.items():
            js = json.dumps(dict(params), sort_keys=True)
            con.execute(
                "INSERT OR IGNORE INTO plannerConfigs (name, settings, settings_json) "
                "VALUES (?, ?, ?)",
                (name, ompl_settings(params), js),
            )
            pl_ids[name] = int(
                con.execute(
                    "SELECT id FROM plannerConfigs WHERE name = ? AND settings_json = ?",
                    (name, js),
                ).fetchone()[0]
            )
    return exp_ids, pl_ids


def stored_trials(con: sqlite3.Connection, experiment_id: int, planner_id: int) -> set[int]:
    """The trials of one (experiment, planner config) already stored."""
    with _reading(con, "its runs"):
        rows = con.execute(
            "SELECT id, trial FROM runs WHERE experimentid = ? AND plannerid = ?",
            (experiment_id, planner_id),
        ).fetchall()
    for rid, t in rows:
        if not (isinstance(t, int) and t >= 0):
            raise _bad(con, f"run {rid}", "trial", t, "must be an integer >= 0")
    return {t for _, t in rows}


def store_runs(con: sqlite3.Connection, rows: Iterable[Mapping[str, Any]]) -> int:
    """Store runs (mappings of `RUN_COLUMNS`) in one transaction: all or none. A trial
    already stored, by this process or another one, is kept and the new copy dropped
    (the same seed gives the same run). A row's optional ``progress`` (rows of (time,
    iterations, best cost): an anytime planner's improvements) goes to the ``progress``
    table under the new run's id, as OMPL's benchmark stores planner progress properties.
    Returns how many runs were added."""
    rows = list(rows)
    insert = (
        f"INSERT OR IGNORE INTO runs ({', '.join(RUN_COLUMNS)}) "
        f"VALUES ({', '.join('?' * len(RUN_COLUMNS))})"
    )
    with _transaction(con):
        if not any(r.get("progress") for r in rows):
            before = con.total_changes
            con.executemany(insert, [tuple(r.get(c) for c in RUN_COLUMNS) for r in rows])
            return con.total_changes - before
        added = 0
        for r in rows:
            cur = con.execute(insert, tuple(r.get(c) for c in RUN_COLUMNS))
            if cur.rowcount != 1:
                continue
            added += 1
            prog = r.get("progress") or ()
            con.executemany(
                "INSERT OR REPLACE INTO progress (runid, time, iterations, best_cost) "
                "VALUES (?, ?, ?, ?)",
                [(cur.lastrowid, float(t), int(k), float(c)) for t, k, c in prog],
            )
    return added


def progress_rows(con: sqlite3.Connection, run_id: int) -> list[tuple[float, int, float]]:
    """(time, iterations, best cost) of one run's progress, by time."""
    with _reading(con, f"the progress of run {run_id}"):
        return con.execute(
            "SELECT time, iterations, best_cost FROM progress WHERE runid = ? ORDER BY time",
            (run_id,),
        ).fetchall()


def progress_of(con: sqlite3.Connection, experiment_ids: Iterable[int]) -> list[tuple]:
    """(experiment id, planner, run id, time, best cost) of every run of the experiments,
    by planner, trial and time: one row per progress entry, and one with time and cost
    NULL for a run without progress (what the report's best-cost figure reads)."""
    ids = tuple(int(i) for i in experiment_ids)
    if not ids:
        return []
    marks = ",".join("?" * len(ids))
    with _reading(con, "the progress of its runs"):
        return con.execute(
            "SELECT r.experimentid, p.name, r.id, g.time, g.best_cost FROM runs r "
            "JOIN plannerConfigs p ON p.id = r.plannerid "
            "LEFT JOIN progress g ON g.runid = r.id "
            f"WHERE r.experimentid IN ({marks}) ORDER BY p.name, r.trial, g.time",
            ids,
        ).fetchall()


def add_total_time(con: sqlite3.Connection, experiment_ids: Iterable[int], seconds: float) -> None:
    """Add `seconds` to the ``totaltime`` of each experiment."""
    with _transaction(con):
        con.executemany(
            "UPDATE experiments SET totaltime = totaltime + ? WHERE id = ?",
            [(seconds, i) for i in experiment_ids],
        )


# ---------------------------------------------------------------- reading
def _bad(con: sqlite3.Connection, where: str, column: str, value: Any, want: str) -> InputError:
    shown = repr(value)
    shown = shown if len(shown) <= 40 else shown[:37] + "..."
    return InputError(
        f"database {_name(con)}: {where}, column {column}: {want}, got {shown} "
        "(edited or damaged; bench into a new --db)"
    )


def _json(con, where: str, column: str, text: Any, kind: type) -> Any:
    """`text` parsed as JSON of `kind` (dict or list), or an InputError naming the cell."""
    try:
        value = json.loads(text) if isinstance(text, str) else None
    except (ValueError, RecursionError):
        value = None
    if not isinstance(value, kind):
        what = "a JSON object" if kind is dict else "a JSON list"
        raise _bad(con, where, column, text, f"must be {what}")
    return value


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


#: What each column the reading functions return may hold: (test, the rule in words).
_RULES: dict[str, tuple[Any, str]] = {
    "name": (lambda v: isinstance(v, str), "must be text"),
    "solved": (lambda v: v in (0, 1) and not isinstance(v, float), "must be 0 or 1"),
    "route": (
        lambda v: isinstance(v, int) and 0 <= v < len(ROUTES),
        f"must be 0 to {len(ROUTES) - 1} ({', '.join(ROUTES)})",
    ),
    "number": (  # a stored clearance may be infinite (a space without obstacles)
        lambda v: v is None or (isinstance(v, (int, float)) and not isinstance(v, bool)),
        "must be a number or NULL",
    ),
    "time": (lambda v: _number(v) and v >= 0, "must be a number >= 0"),
    "count": (lambda v: v is None or (isinstance(v, int) and v >= 0), "must be an integer >= 0"),
    "bucket": (lambda v: v is None or isinstance(v, int), "must be an integer or NULL"),
}


def _checked(con, rows: list[tuple], columns: Sequence[tuple[str, str]]) -> list[tuple]:
    """Rows (run id first, then `columns`' values) checked against `_RULES`, without the
    id; a solved run needs its solution_length."""
    out = []
    for rid, *values in rows:
        row = dict(zip((c for c, _ in columns), values, strict=True))
        for (column, rule), v in zip(columns, values, strict=True):
            test, want = _RULES[rule]
            if not test(v):
                raise _bad(con, f"run {rid}", column, v, want)
        if row.get("solved") == 1 and "solution_length" in row and row["solution_length"] is None:
            raise _bad(con, f"run {rid}", "solution_length", None, "a solved run needs one")
        out.append(tuple(values))
    return out


def experiments(con: sqlite3.Connection) -> list[dict[str, Any]]:
    """Every experiment: id, name, bench, scenario, setup (parsed)."""
    with _reading(con, "its experiments"):
        rows = con.execute(
            "SELECT id, name, bench, scenario, setup FROM experiments ORDER BY id"
        ).fetchall()
    out = []
    for i, n, b, sc, setup in rows:
        where = f"experiment {i}"
        for column, v in (("name", n), ("bench", b), ("scenario", sc)):
            if not isinstance(v, str):
                raise _bad(con, where, column, v, "must be text")
        out.append(
            {
                "id": i,
                "name": n,
                "bench": b,
                "scenario": sc,
                "setup": _json(con, where, "setup", setup, dict),
            }
        )
    return out


def count_runs(con: sqlite3.Connection, experiment_ids: Iterable[int]) -> int:
    """How many runs the experiments hold."""
    ids = list(experiment_ids)
    if not ids:
        return 0
    with _reading(con, "its runs"):
        return int(
            con.execute(
                f"SELECT COUNT(*) FROM runs WHERE experimentid IN ({', '.join('?' * len(ids))})",
                ids,
            ).fetchone()[0]
        )


_REPORT_COLUMNS = (
    ("planner", "name"),
    ("solved", "solved"),
    ("solution_length", "number"),
    ("route", "route"),
    ("time", "time"),
    ("iterations", "count"),
    ("collision_checks", "count"),
)


def report_rows(con: sqlite3.Connection, experiment_id: int) -> list[tuple]:
    """(planner, solved, solution_length, route, time, iterations, collision_checks) of
    every run of one experiment, by trial; each value checked (an `InputError` naming
    the run and column otherwise)."""
    with _reading(con, "its runs"):
        rows = con.execute(
            "SELECT r.id, p.name, r.solved, r.solution_length, r.route, r.time, "
            "r.iterations, r.collision_checks FROM runs r "
            "JOIN plannerConfigs p ON p.id = r.plannerid WHERE r.experimentid = ? "
            "ORDER BY p.name, r.trial",
            (experiment_id,),
        ).fetchall()
    return _checked(con, rows, _REPORT_COLUMNS)


_QUERY_COLUMNS = (
    ("planner", "name"),
    ("solved", "solved"),
    ("solution_length", "number"),
    ("time", "time"),
    ("solution_clearance", "number"),
    ("query_index", "count"),
    ("query_bucket", "bucket"),
    ("optimal_length", "number"),
    ("simplified_solution_length", "number"),
    ("route", "route"),
    ("anyangle_length", "number"),
)


def query_rows(con: sqlite3.Connection, experiment_id: int) -> list[tuple]:
    """(planner, solved, solution_length, time, solution_clearance, query_index,
    query_bucket, optimal_length, simplified_solution_length, route, anyangle_length) of
    every run of one experiment, by planner and trial: what the generic report reads
    (query_index, bucket, optimum and any-angle reference are NULL outside query benches,
    the reference also on a file of schema version 3; route is the `ROUTES` index, 0 for
    an unsolved run or a scenario without a route classification). Each value is checked
    (an `InputError` naming the run and column otherwise)."""
    with _reading(con, "its runs"):
        anyangle = "r.anyangle_length" if _has_column(con, "runs", "anyangle_length") else "NULL"
        rows = con.execute(
            "SELECT r.id, p.name, r.solved, r.solution_length, r.time, r.solution_clearance, "
            "r.query_index, r.query_bucket, r.optimal_length, r.simplified_solution_length, "
            f"r.route, {anyangle} FROM runs r "
            "JOIN plannerConfigs p ON p.id = r.plannerid WHERE r.experimentid = ? "
            "ORDER BY p.name, r.trial",
            (experiment_id,),
        ).fetchall()
    return _checked(con, rows, _QUERY_COLUMNS)


def first_run(con: sqlite3.Connection, experiment_id: int, planner: str) -> int | None:
    """Id of the lowest stored trial of `planner` in one experiment."""
    with _reading(con, "its runs"):
        row = con.execute(
            "SELECT r.id FROM runs r JOIN plannerConfigs c ON c.id = r.plannerid "
            "WHERE r.experimentid = ? AND c.name = ? ORDER BY r.trial LIMIT 1",
            (experiment_id, planner),
        ).fetchone()
    return None if row is None else int(row[0])


def planner_settings(con: sqlite3.Connection, experiment_ids: Iterable[int]) -> dict[str, dict]:
    """Exact settings (typed, from ``settings_json``) of each planner with runs in the
    experiments, by planner name."""
    ids = list(experiment_ids)
    if not ids:
        return {}
    with _reading(con, "its planner settings"):
        rows = con.execute(
            "SELECT DISTINCT p.id, p.name, p.settings_json FROM plannerConfigs p "
            "JOIN runs r ON r.plannerid = p.id "
            f"WHERE r.experimentid IN ({', '.join('?' * len(ids))}) ORDER BY p.id",
            ids,
        ).fetchall()
    out = {}
    for pid, name, js in rows:
        if not isinstance(name, str):
            raise _bad(con, f"planner config {pid}", "name", name, "must be text")
        out[name] = _json(con, f"planner config {pid}", "settings_json", js, dict)
    return out


def _path(con, run_id: int, text: Any) -> list[list[float]]:
    """A stored path: a JSON list of points, each a list of the same number (at least
    one) of finite numbers; [] for a run without a path."""
    pts = _json(con, f"run {run_id}", "path", text, list)
    dims = {len(p) if isinstance(p, list) else -1 for p in pts}
    ok = len(dims) <= 1 and all(d >= 1 for d in dims)
    ok = ok and all(_number(v) for p in pts for v in p)
    if not ok:
        raise _bad(
            con, f"run {run_id}", "path", text, "must be a list of points of equal dimension"
        )
    return pts


def run_for_replay(con: sqlite3.Connection, run_id: int) -> dict[str, Any] | None:
    """Seed, stored path, scenario, planner name, exact settings, query index (None
    outside query benches) and whether the bench stored approximate paths, of one run;
    each checked (an `InputError` naming the run and column otherwise)."""
    if not 0 <= run_id < 2**63:
        return None
    with _reading(con, f"run {run_id}"):
        row = con.execute(
            "SELECT r.seed, r.path, e.scenario, p.name, p.settings_json, r.query_index, "
            "e.setup, e.id, p.id FROM runs r "
            "JOIN experiments e ON e.id = r.experimentid "
            "JOIN plannerConfigs p ON p.id = r.plannerid WHERE r.id = ?",
            (run_id,),
        ).fetchone()
    if row is None:
        return None
    seed, path, scenario, planner, js, query, setup, eid, pid = row
    where = f"run {run_id}"
    if not (isinstance(seed, int) and 0 <= seed < 2**63):
        raise _bad(con, where, "seed", seed, "must be an integer from 0 to 2**63 - 1")
    if not (query is None or (isinstance(query, int) and query >= 0)):
        raise _bad(con, where, "query_index", query, "must be an integer >= 0 or NULL")
    if not isinstance(scenario, str):
        raise _bad(con, f"experiment {eid}", "scenario", scenario, "must be text")
    if not isinstance(planner, str):
        raise _bad(con, f"planner config {pid}", "name", planner, "must be text")
    flags = _json(con, f"experiment {eid}", "setup", setup, dict)
    return {
        "seed": seed,
        "path": _path(con, run_id, path),
        "scenario": scenario,
        "planner": planner,
        "settings": _json(con, f"planner config {pid}", "settings_json", js, dict),
        "query": query,
        "approximate": flags.get("approximate") is True,
    }


__all__ = [
    "APPLICATION_ID",
    "RUN_COLUMNS",
    "SCHEMA_VERSION",
    "open_for_reading",
    "open_for_writing",
    "prepare",
    "progress_rows",
    "store_runs",
]


def arena_tables(con: sqlite3.Connection) -> dict[str, Any]:
    """Every table the arena page (`ncrrt.arena`) shows, as plain Python values: (columns,
    rows) of experiments, plannerConfigs, enums, runs and progress, and the SQL type of
    each runs column."""

    def rows(sql: str) -> tuple[list[str], list[tuple]]:
        cur = con.execute(sql)
        return [d[0] for d in cur.description], cur.fetchall()

    kinds = {
        name: (typ or "").upper() for _, name, typ, *_ in con.execute("PRAGMA table_info(runs)")
    }
    return {
        "experiments": rows("SELECT * FROM experiments ORDER BY id"),
        "planners": rows(
            "SELECT id, name, settings, settings_json FROM plannerConfigs ORDER BY id"
        ),
        "enums": rows("SELECT name, value, description FROM enums ORDER BY name, value"),
        "runs": rows("SELECT * FROM runs ORDER BY id"),
        "progress": rows(
            "SELECT runid, time, iterations, best_cost FROM progress ORDER BY runid, time"
        ),
        "kinds": kinds,
    }
