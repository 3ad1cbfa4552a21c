"""Scenarios, route classification and the bench harness."""

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time

import numpy as np
import pytest

import ncrrt
from ncrrt.bench import DEFAULT_PLANNERS, bench, replay, trial_seeds
from ncrrt.cli import main
from ncrrt.routes import passes_through, shortest_route

# SPEC section 7: typical short / long tree-path lengths per scenario
SPEC_LENGTHS = {
    "scenario1": (380, 950),
    "scenario2": (580, 1000),
    "scenario3": (650, 1050),
    "scenario4": (560, 960),
}


@pytest.mark.parametrize("name", list(SPEC_LENGTHS))
def test_shipped_scenarios_are_valid(name):
    sc = ncrrt.load_scenario(name)
    m = sc.map
    assert m.blocked.shape == (500, 500)
    assert m.is_free(sc.start) and m.is_free(sc.goal)
    assert not m.motion_free(sc.start, sc.goal)  # the straight segment is blocked
    assert sc.channels
    step = ncrrt.PARAMETERS["step"].default
    for x0, y0, x1, y1 in sc.channels:
        cells = m.blocked[int(y0) : int(y1), int(x0) : int(x1)]
        assert cells.size and not cells.any()  # channel regions lie in free space
        width = min(x1 - x0, y1 - y0)
        assert 4 <= width < step  # narrower than the step, at least 4 cells wide
    short, long = SPEC_LENGTHS[name]
    assert sc.short_route_length == pytest.approx(short, rel=0.25)
    assert sc.long_route_length == pytest.approx(long, rel=0.25)
    assert sc.short_route_length < sc.long_route_length


def test_scenario_route_lengths_are_reproduced():
    sc = ncrrt.load_scenario("scenario1")
    short, path = shortest_route(sc.map, sc.start, sc.goal)
    long, _ = shortest_route(sc.map, sc.start, sc.goal, avoid=sc.channels)
    assert short == pytest.approx(sc.short_route_length, abs=0.01)
    assert long == pytest.approx(sc.long_route_length, abs=0.01)
    assert sc.route_of(path) == "short"
    # the straight-line bound: the route can only be longer
    assert short >= np.linalg.norm(np.subtract(sc.goal, sc.start))


def test_passes_through():
    rect = (10, 10, 20, 20)
    assert passes_through(np.array([[0, 15], [30, 15]]), rect)
    assert passes_through(np.array([[0, 0], [10, 10]]), rect)  # touches the corner
    assert not passes_through(np.array([[0, 0], [30, 0], [30, 30]]), rect)
    assert passes_through(np.array([[15, 15]]), rect)
    assert not passes_through(np.array([[0, 25], [25, 25.0]]), rect)


def test_route_classification_of_planned_paths():
    sc = ncrrt.load_scenario("scenario1")
    seen = set()
    for seed in range(30):
        r = ncrrt.plan(sc.map, sc.start, sc.goal, planner="ncrrt", seed=seed)
        route = sc.route_of(r.path)
        seen.add(route)
        if route == "short":
            assert all(passes_through(r.path, c) for c in sc.channels)
        assert sc.route_by_length(r.length) in ("short", "long")
        if r.length < sc.length_threshold:  # shorter than any long-route path can be
            assert route == "short"
    assert seen == {"short", "long"}


def test_user_scenario_file(tmp_path, monkeypatch):
    from PIL import Image

    img = np.full((60, 80), 255, np.uint8)
    img[:, 38:42] = 0
    img[28:33, 38:42] = 255
    Image.fromarray(img).save(tmp_path / "m.png")
    (tmp_path / "s.json").write_text(
        json.dumps(
            {"map": "m.png", "start": [5, 10], "goal": [75, 10], "channels": [[38, 28, 42, 33]]}
        )
    )
    sc = ncrrt.load_scenario(tmp_path / "s.json")
    assert sc.name == "s" and sc.channels == [(38.0, 28.0, 42.0, 33.0)]
    r = ncrrt.plan(sc.map, sc.start, sc.goal, planner="ncrrt", seed=0, step=5)
    assert r.success and sc.route_of(r.path) == "short"
    db = tmp_path / "u.db"
    monkeypatch.chdir(tmp_path)
    out = bench(
        db,
        scenarios=["s.json"],
        planners=["rrt-basic"],
        trials=3,
        workers=1,
        settings=["*.step=5"],
        progress=False,
    )
    assert out["added"] == 3
    monkeypatch.chdir("/")  # replay finds the relative scenario file from anywhere
    _, result, stored = replay(db, 2)
    np.testing.assert_array_equal(result.path, stored)
    (tmp_path / "bad.json").write_text('{"map": "m.png"}')
    with pytest.raises(ncrrt.InputError, match="needs map, start"):
        ncrrt.load_scenario(tmp_path / "bad.json")


def test_trial_seeds_depend_on_root_and_trial_only():
    assert trial_seeds(0, 5) == trial_seeds(0, 10)[:5]
    assert trial_seeds(0, 5) != trial_seeds(1, 5)
    assert all(0 <= s < 2**63 for s in trial_seeds(7, 100))


SMALL = dict(
    scenarios=["scenario1", "scenario4"], planners=["rrt-basic", "ncrrt"], trials=12, progress=False
)


def rows(db):
    con = sqlite3.connect(db)
    con.row_factory = sqlite3.Row
    out = [
        dict(r)
        for r in con.execute(
            "SELECT e.name AS experiment, p.name AS planner, r.* FROM runs r "
            "JOIN experiments e ON e.id = r.experimentid "
            "JOIN plannerConfigs p ON p.id = r.plannerid "
            "ORDER BY e.name, p.name, r.trial"
        )
    ]
    con.close()
    for r in out:
        for k in ("id", "experimentid", "plannerid", "time"):  # ids and timings differ
            r.pop(k)
    return out


def test_workers_do_not_change_results(tmp_path):
    bench(tmp_path / "w1.db", workers=1, **SMALL)
    bench(tmp_path / "w2.db", workers=2, **SMALL)
    a, b = rows(tmp_path / "w1.db"), rows(tmp_path / "w2.db")
    assert len(a) == 2 * 2 * 12
    assert a == b


def test_schema_is_omplish(tmp_path):
    db = tmp_path / "s.db"
    bench(
        db, workers=1, scenarios=["scenario2"], planners=["rrt-goal-zoom"], trials=2, progress=False
    )
    con = sqlite3.connect(db)
    tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    assert {"experiments", "plannerConfigs", "runs", "enums", "progress"} <= tables

    def cols(t):
        return {r[1] for r in con.execute(f"PRAGMA table_info({t})")}

    assert {
        "id",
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
    } <= cols("experiments")
    assert {"id", "name", "settings"} <= cols("plannerConfigs")
    assert {"name", "value", "description"} <= cols("enums")
    assert {"runid", "time"} <= cols("progress")
    assert {
        "id",
        "experimentid",
        "plannerid",
        "time",
        "solved",
        "solution_length",
        "graph_states",
        "status",
        "iterations",
        "trial",
        "seed",
        "route",
        "route_by_length",
        "point_checks",
        "motion_checks",
        "narrow_tried",
        "narrow_accepted",
        "narrow_missed",
        "samples_drawn",
        "samples_rejected",
        "path",
    } <= cols("runs")
    enums = set(con.execute("SELECT name, value, description FROM enums"))
    assert ("status", 6, "Exact solution") in enums and ("status", 4, "Timeout") in enums
    assert ("route", 1, "short") in enums
    text, js = con.execute("SELECT settings, settings_json FROM plannerConfigs").fetchone()
    assert json.loads(js)["goal_bias"] == 0.1
    assert "goal_bias = 0.1\n;" in text and "step = 20.0\n;" in text
    con.close()


def test_resume_and_refusal(tmp_path):
    db = tmp_path / "r.db"
    first = bench(db, workers=1, **{**SMALL, "trials": 4})
    assert first["added"] == 16
    again = bench(db, workers=1, **{**SMALL, "trials": 4})
    assert again == {"wanted": 16, "stored_before": 16, "added": 0}
    before = rows(db)
    with pytest.raises(ncrrt.InputError, match="other settings"):
        bench(db, workers=1, **{**SMALL, "trials": 5})
    with pytest.raises(ncrrt.InputError, match="other settings"):
        bench(db, workers=1, settings=["ncrrt.alpha=2"], **{**SMALL, "trials": 4})
    assert rows(db) == before  # nothing mixed in
    other = bench(db, workers=1, name="other", **{**SMALL, "trials": 4})
    assert other["added"] == 16


def test_replay_matches(tmp_path, capsys):
    db = tmp_path / "p.db"
    bench(
        db,
        workers=1,
        scenarios=["scenario3"],
        planners=["ncrrt-goal-bias"],
        trials=3,
        progress=False,
    )
    for run_id in (1, 2, 3):
        _sc, result, stored = replay(db, run_id)
        np.testing.assert_array_equal(result.path, stored)
    assert main(["replay", str(db), "2", "--plot", str(tmp_path / "r.png")]) == 0
    assert "matches" in capsys.readouterr().out
    assert (tmp_path / "r.png").exists()
    assert main(["replay", str(db), "99"]) == 2


def test_sigkill_then_resume(tmp_path):
    db = tmp_path / "k.db"
    # trials x scenarios x planners: 20 chunks of 10, killed after the second is stored
    TOTAL = 20 * 2 * len(DEFAULT_PLANNERS)
    cmd = [
        sys.executable,
        "-m",
        "ncrrt.cli",
        "bench",
        "--db",
        str(db),
        "--trials",
        "20",
        "--workers",
        "2",
        "--scenarios",
        "scenario3",
        "scenario4",
    ]
    p = subprocess.Popen(
        cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.time() + 120
    n = 0
    while time.time() < deadline:
        time.sleep(0.05)
        if db.exists():
            try:
                con = sqlite3.connect(db, timeout=1)
                n = con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
                con.close()
            except sqlite3.OperationalError:
                continue
            if n >= 20:
                break
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    assert 20 <= n < TOTAL, "the bench finished before it could be killed"
    con = sqlite3.connect(db)
    killed_at = con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    assert killed_at % 10 == 0  # whole chunks only: no half-written chunk
    con.close()
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert f"{TOTAL - killed_at} runs added, {killed_at} already stored" in out.stdout
    con = sqlite3.connect(db)
    total, distinct = con.execute(
        "SELECT COUNT(*), COUNT(DISTINCT experimentid || '/' || plannerid || '/' || trial) "
        "FROM runs"
    ).fetchone()
    nulls = con.execute(
        "SELECT COUNT(*) FROM runs WHERE path IS NULL OR seed IS NULL OR iterations IS NULL"
    ).fetchone()[0]
    con.close()
    assert total == distinct == TOTAL and nulls == 0


# dask workers give the rows one process gives: on the suite's one dask cluster, in
# test_db.test_a_planner_registered_in_main_reaches_pool_and_dask_workers


@pytest.mark.parametrize(
    "argv,message",
    [
        (["bench", "--scenarios", "nope"], "unknown scenario 'nope'"),
        (["bench", "--planners", "nope"], "unknown planner 'nope'"),
        (["bench", "--set", "alpha=2"], "PLANNER.PARAM=VALUE"),
        (["bench", "--set", "ncrrt.alpha=0"], "alpha >= 1"),
        (["bench", "--set", "rrt-basic.alpha=2"], "has no parameter 'alpha'"),
        (["bench", "--set", "foo.step=2"], "not in this bench"),
        (["bench", "--db", "/no/such/folder/r.db"], "does not exist"),
        (["bench", "--trials", "0"], "trials must be a positive integer"),
        (["bench", "--workers", "0"], "workers must be"),
        (["bench", "--scheduler", "tcp://127.0.0.1:1", "--trials", "1"], "dask scheduler"),
        (["plan", "--scenario", "nope"], "unknown scenario"),
        (["replay", "/no/such.db", "1"], "database not found"),
    ],
)
def test_bench_bad_input(tmp_path, capsys, monkeypatch, argv, message):
    if "--db" not in argv and argv[0] == "bench":
        argv = [*argv, "--db", str(tmp_path / "b.db")]
    # nothing listens on port 1: the same refusal after 1 s of retries instead of 10
    monkeypatch.setattr("ncrrt.bench.SCHEDULER_TIMEOUT", 1)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


def test_unwritable_database(tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        # a folder nobody may write (root included: /proc), then a read-only folder
        for target in ("/proc/self/r.db", str(ro / "r.db")):
            if target.startswith(str(ro)) and os.access(ro, os.W_OK):
                continue  # root writes anywhere on a normal file system
            assert main(["bench", "--db", target, "--trials", "1"]) == 3
            err = capsys.readouterr().err
            assert "cannot write database" in err and len(err.strip().splitlines()) == 1
    finally:
        ro.chmod(0o700)


def test_not_a_database(tmp_path, capsys):
    (tmp_path / "x.db").write_text("not sqlite at all" * 100)
    assert main(["bench", "--db", str(tmp_path / "x.db"), "--trials", "1"]) == 2
    assert "not a usable SQLite database" in capsys.readouterr().err


def test_progress_bar_only_on_a_terminal():
    import io

    from ncrrt.bench import Progress

    class Tty(io.StringIO):
        def isatty(self):
            return True

    tty = Tty()
    p = Progress(100, 10, stream=tty)
    p.add(30)
    p.close()
    text = tty.getvalue()
    assert "40/100 runs" in text and "runs/s" in text and "ETA" in text
    plain = io.StringIO()
    q = Progress(100, stream=plain)
    q.add(50)
    q.close()
    assert plain.getvalue() == ""


def test_scenarios_command_and_plan_on_a_scenario(tmp_path, capsys):
    assert main(["scenarios", "--json", "--picture", str(tmp_path / "s.png")]) == 0
    d = json.loads(capsys.readouterr().out)
    assert set(SPEC_LENGTHS) <= set(d) and d["scenario1"]["channels"]
    assert (tmp_path / "s.png").stat().st_size > 1000
    assert main(["scenarios", "--picture", str(tmp_path / "s.png")]) == 2  # no overwrite
    capsys.readouterr()
    assert main(["plan", "--scenario", "scenario2", "--json", "--seed", "4"]) in (0, 1)
    d = json.loads(capsys.readouterr().out)
    assert d["start"] == [60.0, 40.0] and d["goal"] == [440.0, 40.0]
    assert main(["plan", "x.png", "--scenario", "scenario2"]) == 2


def test_stopping_the_pool_joins_its_manager_thread():
    """`bench._stop` (Ctrl-C, SIGTERM, a worker lost) ends the workers and waits for the
    pool's manager thread: left running, it can close its wake-up pipe while the
    interpreter's exit hook writes to it, and a "Bad file descriptor" traceback follows
    the one line the user gets (seen in CI)."""
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    from ncrrt.bench import _stop

    ex = ProcessPoolExecutor(1, mp_context=mp.get_context("spawn"))
    ex.submit(time.sleep, 30)  # a chunk in flight
    manager, workers = ex._executor_manager_thread, list(ex._processes.values())
    assert manager is not None and manager.is_alive() and workers
    _stop(ex)
    assert not manager.is_alive()
    assert not any(w.is_alive() for w in workers)  # the chunk was ended, not waited for
