"""The results database: OMPL's layout, our schema marker, no duplicates, refusals."""

import json
import math
import os
import re
import sqlite3
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import ncrrt
from ncrrt import db as D
from ncrrt.bench import bench, path_checks, replay, smoothness
from ncrrt.cli import main
from ncrrt.codes import Status

DATA = Path(__file__).parent / "data"
SRC = Path(__file__).parents[1] / "src"
ONE = dict(scenarios=["scenario4"], planners=["rrt-basic", "ncrrt"], workers=1, progress=False)


@pytest.fixture(scope="module")
def one_db(tmp_path_factory):
    db = tmp_path_factory.mktemp("db") / "one.db"
    bench(db, trials=6, **ONE)
    # a second config of rrt-basic that never succeeds, for the views
    bench(
        db,
        trials=3,
        name="tiny",
        scenarios=["scenario4"],
        planners=["rrt-basic"],
        settings=["rrt-basic.max_iterations=3"],
        workers=1,
        progress=False,
    )
    return db


def _columns(con, table):
    return {r[1]: r[2] for r in con.execute(f"PRAGMA table_info({table})")}


def test_every_ompl_table_column_view_and_enum_exists(one_db):
    spec = json.loads((DATA / "ompl_benchmark_schema.json").read_text())
    con = sqlite3.connect(one_db)
    for table, cols in spec["tables"].items():
        ours = _columns(con, table)
        assert ours, f"table {table} is missing"
        for c, kind in cols.items():
            assert c in ours, f"{table}.{c} is missing"
            assert ours[c].split()[0] == kind.split()[0], f"{table}.{c} is {ours[c]}, not {kind}"
    kinds = dict(con.execute("SELECT name, type FROM sqlite_master"))
    for view, cols in spec["views"].items():
        assert kinds.get(view) == "view", f"view {view} is missing"
        assert list(_columns(con, view)) == cols
    status = spec["enums"]["status"]
    enums = dict(con.execute("SELECT value, description FROM enums WHERE name = 'status'"))
    assert set(status["values"]) <= set(enums)
    for value, text in status["descriptions"].items():
        assert enums[int(value)] == text
    assert con.execute("PRAGMA application_id").fetchone()[0] == D.APPLICATION_ID
    assert con.execute("PRAGMA user_version").fetchone()[0] == D.SCHEMA_VERSION
    con.close()


def test_views_keep_the_best_config_of_each_planner(one_db):
    con = sqlite3.connect(one_db)
    configs = dict(con.execute("SELECT id, name FROM plannerConfigs"))
    assert sorted(configs.values()) == ["ncrrt", "rrt-basic", "rrt-basic"]
    per = {
        pid: (solved, t)
        for pid, solved, t in con.execute(
            "SELECT plannerid, AVG(solved), AVG(time) FROM runs GROUP BY plannerid"
        )
    }
    best = con.execute("SELECT plannerid, avg_solved, avg_total_time FROM bestPlannerConfigs")
    best = {configs[pid]: (pid, s, t) for pid, s, t in best}
    assert set(best) == {"ncrrt", "rrt-basic"}
    basic = [pid for pid, n in configs.items() if n == "rrt-basic"]
    want = max(basic, key=lambda p: (per[p][0], -per[p][1]))
    assert best["rrt-basic"][0] == want and per[want][0] > 0  # the config that solves
    assert best["rrt-basic"][1:] == pytest.approx(per[want])
    rows = con.execute(
        "SELECT plannerid, experimentid FROM bestPlannerConfigsPerExperiment"
    ).fetchall()
    # one row per (planner name, experiment) holding runs of it
    assert len(rows) == 3 and len(set(rows)) == 3
    con.close()


def test_run_columns_are_filled_from_the_exact_recheck(one_db):
    con = sqlite3.connect(one_db)
    con.row_factory = sqlite3.Row
    runs = [dict(r) for r in con.execute("SELECT * FROM runs")]
    con.close()
    sc = ncrrt.load_scenario("scenario4")
    solved = [r for r in runs if r["solved"]]
    failed = [r for r in runs if not r["solved"]]
    assert solved and failed
    has_clearance = getattr(sc.map, "path_clearance", None) is not None
    for r in solved:
        path = np.array(json.loads(r["path"]))
        assert r["status"] == Status.EXACT_SOLUTION == 6
        assert r["correct_solution"] == r["correct_solution_strict"] == 1
        assert r["approximate_solution"] == 0 and r["solution_difference"] == 0
        assert r["solution_segments"] == len(path) - 1
        assert r["solution_smoothness"] == pytest.approx(smoothness(path))
        assert r["solution_smoothness"] > 0  # RRT paths turn
        assert (r["solution_clearance"] is not None) == has_clearance
        assert 0 < r["valid_segment_fraction"] <= 1
        assert r["graph_motions"] == r["graph_states"] - 1
        assert r["simplified_solution_length"] is None and r["memory"] is None
    for r in failed:
        assert r["status"] == Status.TIMEOUT == 4
        assert r["correct_solution"] is None and r["solution_length"] is None


def test_smoothness_is_ompls():
    assert smoothness(np.array([[0.0, 0], [1, 0], [2, 0]])) == 0.0
    assert smoothness(np.array([[0.0, 0], [5, 0]])) == 0.0
    # a right-angle turn between unit segments: (2 * (pi/2) / 2) ** 2
    assert smoothness(np.array([[0.0, 0], [1, 0], [1, 1]])) == pytest.approx((math.pi / 2) ** 2)
    # segments of lengths 1 and 3 turning by 60 degrees
    p = np.array([[0.0, 0], [1, 0], [1 + 3 * math.cos(math.pi / 3), 3 * math.sin(math.pi / 3)]])
    assert smoothness(p) == pytest.approx((2 * (math.pi / 3) / 4) ** 2)
    # a full reversal has cos = 1 exactly and adds nothing, as in OMPL
    assert smoothness(np.array([[0.0, 0], [1, 0], [0, 0]])) == 0.0
    both = np.array([[0.0, 0], [1, 0], [1, 1], [2, 1]])
    assert smoothness(both) == pytest.approx(2 * (math.pi / 2) ** 2)


def test_path_recheck_catches_bad_paths():
    sc = ncrrt.load_scenario("scenario1")
    r = ncrrt.plan(sc.map, sc.start, sc.goal, planner="ncrrt", seed=0)
    assert r.success and path_checks(sc, r.path)
    assert not path_checks(sc, r.path[:-1])  # does not end at the goal
    assert not path_checks(sc, r.path[1:])  # does not begin at the start
    assert not path_checks(sc, np.array([sc.start, sc.goal]))  # through the wall
    assert not path_checks(sc, np.empty((0, 2)))


def test_ompl_settings_text_and_exact_json(one_db):
    con = sqlite3.connect(one_db)
    text, js = con.execute(
        "SELECT settings, settings_json FROM plannerConfigs WHERE name = 'ncrrt'"
    ).fetchone()
    con.close()
    params = json.loads(js)
    lines = text.split("\n;")
    assert lines[-1] == "" and len(lines) - 1 == len(params)
    parsed = dict(line.split(" = ", 1) for line in lines[:-1])
    assert parsed["radius"] == "20.0" and parsed["early_stop"] == "1"
    assert params["early_stop"] is True and params["cluster_size"] == 20


def _foreign(path: Path) -> bytes:
    con = sqlite3.connect(path)
    con.execute("CREATE TABLE runs (id INTEGER PRIMARY KEY, what TEXT)")
    con.execute("INSERT INTO runs (what) VALUES ('mine')")
    con.commit()
    con.close()
    return path.read_bytes()


def test_a_foreign_sqlite_file_is_refused_untouched(tmp_path, capsys):
    db = tmp_path / "theirs.db"
    before = _foreign(db)
    with pytest.raises(ncrrt.InputError, match="ncrrt did not make"):
        bench(db, trials=1, **ONE)
    assert db.read_bytes() == before
    assert main(["bench", "--db", str(db), "--trials", "1", "--scenarios", "scenario4"]) == 2
    err = capsys.readouterr().err
    assert "did not make" in err and len(err.strip().splitlines()) == 1
    assert main(["report", str(db), "--out", str(tmp_path / "r")]) == 2
    assert main(["replay", str(db), "1"]) == 2
    assert "did not make" in capsys.readouterr().err
    assert db.read_bytes() == before and not (tmp_path / "r").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["theirs.db"]  # no journal left
    # our marker with another schema version is refused too, named as such
    other = tmp_path / "v99.db"
    con = sqlite3.connect(other)
    con.execute(f"PRAGMA application_id = {D.APPLICATION_ID}")
    con.execute("PRAGMA user_version = 99")
    con.close()
    before = other.read_bytes()
    with pytest.raises(ncrrt.InputError, match="schema version 99"):
        bench(other, trials=1, **ONE)
    assert other.read_bytes() == before


def test_a_folder_or_an_empty_database(tmp_path, capsys):
    folder = tmp_path / "adir"
    folder.mkdir()
    for argv in (["report", str(folder)], ["replay", str(folder), "1"]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert "is a folder, not a results database" in err and len(err.splitlines()) == 1
    # a bench stopped before its first chunk leaves experiments without runs
    db = tmp_path / "early.db"
    con = D.open_for_writing(db)
    D.prepare(
        con,
        [{"name": "bench/scenario1", "bench": "bench", "scenario": "scenario1", "setup": "{}"}],
        {"ncrrt": {"step": 20.0}},
    )
    con.close()
    assert main(["report", str(db), "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert "holds no runs" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "r").exists()
    assert main(["replay", str(db), "99999999999999999999"]) == 2
    assert "no run with id" in capsys.readouterr().err


def test_two_connections_store_each_trial_once(tmp_path):
    db = tmp_path / "two.db"
    exp = [{"name": "same/scenario1", "bench": "same", "scenario": "scenario1", "setup": "{}"}]
    a, b = D.open_for_writing(db), D.open_for_writing(db)
    ea, pa = D.prepare(a, exp, {"rrt-basic": {"step": 20.0}})
    eb, pb = D.prepare(b, exp, {"rrt-basic": {"step": 20.0}})
    assert (ea, pa) == (eb, pb)
    rows = [
        {"experimentid": ea["scenario1"], "plannerid": pa["rrt-basic"], "trial": t, "seed": t}
        for t in range(4)
    ]
    assert D.store_runs(a, rows[:3]) == 3
    assert D.store_runs(b, rows) == 1  # trials 0-2 were stored by the other connection
    with pytest.raises(ncrrt.InputError, match="other settings"):
        D.prepare(b, [{**exp[0], "setup": '{"other": 1}'}], {})
    a.close()
    b.close()
    con = sqlite3.connect(db)
    assert con.execute("SELECT COUNT(*) FROM experiments").fetchone()[0] == 1
    assert con.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 4
    con.close()


def test_two_concurrent_benches_of_one_name_store_no_duplicates(tmp_path):
    db = tmp_path / "c.db"
    cmd = [
        sys.executable,
        "-m",
        "ncrrt.cli",
        "bench",
        "--db",
        str(db),
        "--name",
        "same",
        "--trials",
        "40",
        "--workers",
        "1",
        "--scenarios",
        "scenario3",
        "scenario1",
        "--planners",
        "ncrrt",
        "rrt-basic",
    ]
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    procs = [
        subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
        for _ in range(2)
    ]
    outs = [p.communicate(timeout=300) for p in procs]
    for p, (_, err) in zip(procs, outs, strict=True):
        assert p.returncode == 0, err
    added = [int(re.search(r"(\d+) runs added", out).group(1)) for out, _ in outs]
    assert sum(added) == 160  # 40 trials x 2 scenarios x 2 planners, each stored once
    con = sqlite3.connect(db)
    assert con.execute("SELECT COUNT(*) FROM experiments").fetchone()[0] == 2
    total, distinct = con.execute(
        "SELECT COUNT(*), COUNT(DISTINCT experimentid || '/' || plannerid || '/' || trial) "
        "FROM runs"
    ).fetchone()
    con.close()
    assert total == distinct == 160


def test_no_sql_outside_db_module():
    pkg = SRC / "ncrrt"
    for f in pkg.rglob("*.py"):
        if f.name == "db.py":
            continue
        text = f.read_text()
        assert not re.search(r"\.execute(many|script)?\(", text), f"SQL in {f.name}"
        assert "import sqlite3" not in text, f"sqlite3 in {f.name}"


@pytest.mark.parametrize(
    "planners,item,message",
    [
        (["rrt-basic", "ncrrt"], "*.stpe=10", "did you mean 'step'?"),
        (["ncrrt"], "ncrrt.radiuss=3", "did you mean 'radius'?"),
        (["rrt-basic"], "*.alpha=2", "no planner in this bench (rrt-basic) takes"),
        (["ncrrt"], "ncrt.alpha=2", "did you mean 'ncrrt'?"),
    ],
)
def test_set_typos_are_errors_naming_the_nearest(tmp_path, planners, item, message):
    db = tmp_path / "t.db"
    with pytest.raises(ncrrt.InputError, match=re.escape(message)):
        bench(db, scenarios=["scenario4"], planners=planners, trials=1, settings=[item])
    assert not db.exists()


def test_set_star_applies_to_the_planners_that_take_it(tmp_path):
    db = tmp_path / "s.db"
    bench(db, trials=1, settings=["*.alpha=2", "*.max_iterations=50"], **ONE)
    con = D.open_for_reading(db)
    stored = D.planner_settings(con, [e["id"] for e in D.experiments(con)])
    con.close()
    assert stored["ncrrt"]["alpha"] == 2 and "alpha" not in stored["rrt-basic"]
    assert stored["ncrrt"]["max_iterations"] == stored["rrt-basic"]["max_iterations"] == 50


SCRIPT = """
import sqlite3, sys
import ncrrt
from ncrrt.bench import bench, replay

def main(db_pool, db_dask, db_builtin):
    # registered here, not at import: a spawned worker does not run main()
    ncrrt.register_planner(
        ncrrt.Planner("my-goal-bias-2", "goal bias 0.2", goal_draw="point",
                      defaults={"goal_bias": 0.2})
    )
    kw = dict(scenarios=["scenario4"], planners=["my-goal-bias-2"], trials=12,
              settings=["*.max_iterations=400"], progress=False)
    print("pool", bench(db_pool, workers=2, **kw)["added"])
    import distributed
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        print("dask", bench(db_dask, scheduler=cluster.scheduler_address, **kw)["added"])
        # built-in planners on the same cluster (the test compares them to one process)
        bench(db_builtin, scheduler=cluster.scheduler_address, **SMALL)
    for db in (db_pool, db_dask):
        con = sqlite3.connect(db)
        ids = [i for (i,) in con.execute("SELECT id FROM runs ORDER BY id")]
        for i in ids[:3]:
            _, result, stored = replay(db, i)
            assert (result.path == stored).all() and result.params["goal_bias"] == 0.2
    print("replayed")

if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3])
"""


def test_a_planner_registered_in_main_reaches_pool_and_dask_workers(tmp_path):
    """A planner registered in the user's main module runs in pool and dask workers with
    the same results; on the same dask cluster (one cluster for the suite), built-in
    planners give the rows one process gives, every column but ids and timings."""
    pytest.importorskip("distributed")
    from .test_bench import SMALL
    from .test_bench import rows as all_rows

    script = tmp_path / "user_script.py"
    script.write_text(textwrap.dedent(SCRIPT).replace("**SMALL", "**" + repr(SMALL)))
    a, b, builtin = tmp_path / "pool.db", tmp_path / "dask.db", tmp_path / "builtin.db"
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    out = subprocess.run(
        [sys.executable, str(script), str(a), str(b), str(builtin)],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
        cwd=tmp_path,
    )
    assert out.returncode == 0, out.stderr[-3000:]
    assert "pool 12" in out.stdout and "dask 12" in out.stdout and "replayed" in out.stdout
    for db in (a, b):
        con = sqlite3.connect(db)
        name, js = con.execute("SELECT name, settings_json FROM plannerConfigs").fetchone()
        n = con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        con.close()
        assert name == "my-goal-bias-2" and json.loads(js)["goal_bias"] == 0.2 and n == 12
    # the same seeds give the same runs however they were spread over workers
    rows = []
    for db in (a, b):
        con = sqlite3.connect(db)
        rows.append(con.execute("SELECT trial, seed, path FROM runs ORDER BY trial").fetchall())
        con.close()
    assert rows[0] == rows[1]
    bench(tmp_path / "local.db", workers=1, **SMALL)
    assert all_rows(builtin) == all_rows(tmp_path / "local.db")


def test_replay_of_a_run_reads_exact_settings(one_db):
    con = D.open_for_reading(one_db)
    rid = D.first_run(con, D.experiments(con)[0]["id"], "ncrrt")
    con.close()
    _, result, stored = replay(one_db, rid)
    np.testing.assert_array_equal(result.path, stored)
    assert isinstance(result.params["cluster_size"], int)


def test_a_locked_database_is_one_clear_line(tmp_path, monkeypatch, capsys):
    db = tmp_path / "l.db"
    bench(db, trials=1, **ONE)
    before = db.read_bytes()
    holder = sqlite3.connect(db, isolation_level=None)
    holder.execute("BEGIN EXCLUSIVE")
    monkeypatch.setattr(D, "LOCK_TIMEOUT_S", 0.2)
    try:
        with pytest.raises(ncrrt.EnvironmentProblem, match=r"l\.db is locked by another process"):
            bench(db, trials=2, name="more", **ONE)
        argv = ["bench", "--db", str(db), "--trials", "1", "--scenarios", "scenario4"]
        assert main(argv) == 3  # the environment, not the input
        assert len(capsys.readouterr().err.strip().splitlines()) == 1
    finally:
        holder.execute("ROLLBACK")
        holder.close()
    assert db.read_bytes() == before


def test_reading_a_database_whose_writer_died_mid_transaction(tmp_path):
    from ncrrt.report import load

    db = tmp_path / "k.db"
    bench(db, trials=6, **ONE)
    kill = (
        "import os, sqlite3\n"
        f"c = sqlite3.connect({str(db)!r}, isolation_level=None)\n"
        "c.execute('PRAGMA cache_size = 1')\n"
        "c.execute('BEGIN')\n"
        "c.execute('UPDATE runs SET path = zeroblob(20000)')\n"
        "os._exit(9)\n"
    )
    subprocess.run([sys.executable, "-c", kill], check=False, timeout=60)
    assert (tmp_path / "k.db-journal").exists()  # a hot journal, as SIGKILL leaves it
    _, cells = load(db)
    assert sum(c.runs for c in cells.values()) == 12
    _, result, stored = replay(db, 1)
    np.testing.assert_array_equal(result.path, stored)
