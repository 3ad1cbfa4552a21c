"""Issue 19 (third round of hardening), the command line, database and signal parts, and
issue 18's CLI items: no hang on hostile files, no exit 4 on files a user can have, one
line and exit 130 for a signal at any instant of `main`.

Work that could hang runs in a subprocess with a timeout.
"""

import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import ncrrt
from ncrrt import db as D
from ncrrt import limits
from ncrrt.bench import bench, replay
from ncrrt.cli import main
from ncrrt.errors import InputError
from ncrrt.scenario import CSPACE, SHIPPED, load_scenario

from .conftest import sigint_at_default

SRC = str(Path(ncrrt.__file__).resolve().parent.parent)
ENV = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
SCENARIO1_PNG = Path(ncrrt.__file__).parent / "scenarios" / "scenario1.png"
QUIET = dict(workers=1, progress=False)
SMALL = dict(scenarios=["scenario1"], planners=["rrt-goal-bias"], **QUIET)


def cli(capsys, *argv):
    """(exit code, stdout, stderr) of ``ncrrt ARGV`` run in-process."""
    try:
        code = main([str(a) for a in argv])
    except SystemExit as e:  # argparse's own errors and --help
        code = e.code
    out, err = capsys.readouterr()
    return code, out, err


def one_line(err):
    return len(err.strip().splitlines()) == 1 and "Traceback" not in err


def run(*argv, timeout=120, **kw):
    return subprocess.run(
        [sys.executable, "-m", "ncrrt.cli", *map(str, argv)],
        capture_output="stdout" not in kw and "stderr" not in kw,
        text=True,
        timeout=timeout,
        env=ENV,
        **kw,
    )


# ---------------------------------------------------------------- 1c: the query count
def test_a_huge_random_query_count_is_refused_at_once():
    t0 = time.perf_counter()
    p = run("bench", "--map", SCENARIO1_PNG, "--random-queries", "99999999999", "--trials", 2)
    assert p.returncode == 2 and one_line(p.stderr), p.stderr
    assert "--random-queries must be at most 100_000" in p.stderr
    assert time.perf_counter() - t0 < 60


def test_a_huge_query_count_in_a_scenario_json_is_refused(tmp_path, capsys):
    f = tmp_path / "q.json"
    f.write_text(json.dumps({"map": str(SCENARIO1_PNG), "random_queries": {"count": 10**12}}))
    code, _, err = cli(capsys, "bench", "--scenarios", f, "--db", tmp_path / "x.db")
    assert code == 2 and one_line(err) and "random_queries count must be at most" in err
    assert not (tmp_path / "x.db").exists()


def test_queries_times_trials_is_limited(tmp_path, capsys):
    argv = ["bench", "--map", SCENARIO1_PNG, "--random-queries", 100, "--trials", 100_000]
    code, _, err = cli(capsys, *argv, "--db", tmp_path / "x.db")
    assert code == 2 and one_line(err) and "the limit is 1_000_000" in err
    limits.check_queries(limits.MAX_QUERIES, 10)  # the largest allowed
    with pytest.raises(InputError, match="at most 100_000"):
        limits.check_queries(limits.MAX_QUERIES + 1)


# ---------------------------------------------------------------- 2: damaged databases
@pytest.fixture(scope="module")
def small_db(tmp_path_factory):
    db = tmp_path_factory.mktemp("small") / "small.db"
    bench(db, trials=2, **SMALL)
    return db


def _copy(small_db, tmp_path, name="c.db"):
    out = tmp_path / name
    shutil.copy(small_db, out)
    return out


def _edit(db, sql, *args):
    con = sqlite3.connect(db)
    con.execute(sql, args)
    con.commit()
    con.close()


def _run_id(db):
    con = sqlite3.connect(db)
    rid = con.execute("SELECT MIN(id) FROM runs").fetchone()[0]
    con.close()
    return rid


def test_text_that_is_not_utf8_is_one_line_exit_2(small_db, tmp_path, capsys):
    db = _copy(small_db, tmp_path)
    _edit(db, "UPDATE runs SET path = CAST(X'5B5BFFFE' AS TEXT)")
    code, _, err = cli(capsys, "replay", db, _run_id(db))
    assert code == 2 and one_line(err) and "damaged" in err and "not UTF-8" in err, err
    _edit(db, "UPDATE experiments SET setup = CAST(X'7BFF7D' AS TEXT)")
    bench_argv = ["bench", "--db", db, "--trials", 2, "--scenarios", "scenario1"]
    for argv in (["report", db, "--out", tmp_path / "r"], bench_argv):
        code, _, err = cli(capsys, *argv)
        assert code == 2 and one_line(err) and "damaged" in err, err


def test_a_schema_page_with_bytes_that_are_not_text(small_db, tmp_path, capsys):
    db = _copy(small_db, tmp_path)
    data = bytearray(db.read_bytes())
    i = data.index(b"CREATE TABLE runs")
    data[i + 14 : i + 18] = b"\xce\xff\xfe\xba"  # SQLite's message then quotes them
    db.write_bytes(bytes(data))
    for argv in (["replay", db, 1], ["report", db, "--out", tmp_path / "r"]):
        code, _, err = cli(capsys, *argv)
        assert code == 2 and one_line(err) and "internal error" not in err, err
    code, _, err = cli(capsys, "bench", "--db", db, "--trials", 2, "--scenarios", "scenario1")
    assert code == 2 and one_line(err) and "not a usable SQLite database" in err, err


@pytest.mark.parametrize("seed", range(6))
def test_randomly_damaged_pages_are_never_an_internal_error(small_db, tmp_path, capsys, seed):
    db = _copy(small_db, tmp_path)
    data = bytearray(db.read_bytes())
    rng = np.random.default_rng(seed)
    for i in rng.integers(4096, len(data), 40):  # the header page stays
        data[i] = rng.integers(256)
    db.write_bytes(bytes(data))
    for argv in (["replay", db, 1], ["report", db, "--out", tmp_path / "r", "--force"]):
        code, _, err = cli(capsys, *argv)
        assert code in (0, 1, 2), err
        assert "internal error" not in err and "Traceback" not in err
        assert code == 0 or one_line(err), err


@pytest.mark.parametrize(
    "sql,argv,message",
    [
        ("UPDATE experiments SET setup = '{\"bench\": '", "report", "experiment 1, column setup"),
        ("UPDATE experiments SET setup = '[1, 2]'", "replay", "column setup: must be a JSON obj"),
        ("UPDATE runs SET route = 7", "report", "column route: must be 0 to 2"),
        ("UPDATE runs SET solved = 'yes'", "report", "column solved: must be 0 or 1"),
        ("UPDATE runs SET time = 'slow'", "report", "column time"),
        ("UPDATE runs SET solution_length = 'long'", "report", "column solution_length"),
        ("UPDATE runs SET solution_length = NULL", "report", "a solved run needs one"),
        ("UPDATE runs SET path = '[[70.0, 30.0], [83.8'", "replay", "column path"),
        ("UPDATE runs SET path = '[[70.0, 30.0], [83.8]]'", "replay", "column path"),
        ("UPDATE runs SET path = '[[70, 30, 1], [83, 31, 1]]'", "replay", "points of 3 coord"),
        ("UPDATE runs SET path = '{\"a\": 1}'", "replay", "must be a JSON list"),
        ("UPDATE runs SET seed = -4", "replay", "column seed"),
        ("UPDATE plannerConfigs SET settings_json = 'x'", "replay", "column settings_json"),
    ],
)
def test_hand_edited_databases_are_one_line_naming_run_and_column(
    small_db, tmp_path, capsys, sql, argv, message
):
    db = _copy(small_db, tmp_path)
    _edit(db, sql)
    args = [db, _run_id(db)] if argv == "replay" else [db, "--out", tmp_path / "r"]
    code, _, err = cli(capsys, argv, *args)
    assert code == 2 and one_line(err) and message in err, err


def test_the_loaders_return_clean_rows(small_db):
    con = D.open_for_reading(small_db)
    try:
        (e,) = D.experiments(con)
        rows = D.report_rows(con, e["id"])
        assert len(rows) == 2 and all(len(r) == 7 for r in rows)
        assert len(D.query_rows(con, e["id"])[0]) == 11  # ... route, anyangle_length
        row = D.run_for_replay(con, D.first_run(con, e["id"], "rrt-goal-bias"))
        assert row["approximate"] is False and len(row["path"][0]) == 2
    finally:
        con.close()


def test_a_device_or_other_non_file_as_db_is_exit_2(tmp_path, capsys):
    code, _, err = cli(capsys, "bench", "--db", os.devnull, "--scenarios", "scenario1")
    assert code == 2 and one_line(err) and "not a regular file" in err
    for argv in (["report", os.devnull], ["replay", os.devnull, 1]):
        code, _, err = cli(capsys, *argv)
        assert code == 2 and one_line(err), err


# ---------------------------------------------------------------- 2: no stderr
def _no_stderr():
    os.close(2)


def test_plan_with_stderr_closed_prints_its_result():
    p = run("plan", "--iterations", 2000, stdout=subprocess.PIPE, preexec_fn=_no_stderr)
    assert p.returncode == 0 and "path found" in p.stdout, p.stdout
    p = run("plan", "--step", "-1", stdout=subprocess.PIPE, preexec_fn=_no_stderr)
    assert p.returncode == 2 and p.stdout == ""  # its line had nowhere to go


def test_bench_with_stderr_closed(tmp_path):
    db = tmp_path / "b.db"
    argv = ["bench", "--db", db, "--trials", 2, "--scenarios", "scenario1", "--workers", 1]
    p = run(*argv, "--planners", "rrt-goal-bias", stdout=subprocess.PIPE, preexec_fn=_no_stderr)
    assert p.returncode == 0 and "2 runs added" in p.stdout


def test_stderr_none_in_process(monkeypatch, capsys):
    monkeypatch.setattr(sys, "stderr", None)
    assert main(["plan", "--iterations", "2000"]) == 0
    assert main(["plan", "--set", "step=-1"]) == 2
    assert main(["bench", "--workers", "2", "--force-workers", "--db", os.devnull]) == 2
    out = capsys.readouterr().out
    assert out.count("\n") == 1 and "path found" in out  # no error line went to stdout


# ---------------------------------------------------------------- 3: signals
_SELF_SIGNAL = """
import os, signal, sys
import ncrrt.cli as c

real = c._build_parser

def first():  # the first thing main does after installing its handlers
    os.kill(os.getpid(), signal.{sig})
    return real()

c._build_parser = first
sys.exit(c.main(["plan"]))
"""


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM", "SIGHUP"])
def test_a_signal_at_the_first_instant_of_main_is_130_and_one_line(sig):
    p = subprocess.run(
        [sys.executable, "-c", _SELF_SIGNAL.format(sig=sig)],
        capture_output=True,
        text=True,
        timeout=60,
        env=ENV,
        preexec_fn=sigint_at_default,
    )
    assert p.returncode == 130, p.stderr
    assert p.stderr.strip() == "ncrrt: interrupted"


_MAIN_AFTER_IMPORT = """
import sys
import ncrrt.cli
print("imported", flush=True)
sys.exit(ncrrt.cli.main(sys.argv[1:]))
"""


@pytest.fixture(scope="module")
def walled_goal(tmp_path_factory):
    """A map whose goal is walled in: a plan runs its whole (time) budget."""
    img = np.full((100, 100), 255, np.uint8)
    img[40:60, 40:60] = 0
    img[45:55, 45:55] = 255
    f = tmp_path_factory.mktemp("walled") / "walled.png"
    Image.fromarray(img).save(f)
    return f


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
@pytest.mark.parametrize("delay", [0.1, 0.5, 2.0])
def test_a_signal_during_a_command_is_130_and_one_line(walled_goal, sig, delay):
    argv = [walled_goal, "--start", "5,5", "--goal", "50,50", "--planner", "rrt-basic"]
    argv += ["--iterations", 1_000_000, "--max-time", 60]
    p = subprocess.Popen(
        [sys.executable, "-c", _MAIN_AFTER_IMPORT, "plan", *map(str, argv)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
        preexec_fn=sigint_at_default,
    )
    try:
        assert p.stdout.readline() == "imported\n"
        time.sleep(delay)
        p.send_signal(sig)
        _, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, err
    assert one_line(err) and "interrupted" in err, err


_DURING_IMPORT = """
import builtins, os, signal, sys
import _ncrrt_entry

real = builtins.__import__

def imp(name, *a, **k):  # the signal arrives as `import ncrrt` starts importing numba
    if name == "numba" and not imp.sent:
        imp.sent = True
        os.kill(os.getpid(), signal.{sig})
        for _ in range(1000):  # the handler runs here
            pass
    return real(name, *a, **k)

imp.sent = False
builtins.__import__ = imp
sys.argv = ["ncrrt", "planners"]
sys.exit(_ncrrt_entry.main())
"""


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM", "SIGHUP"])
def test_a_signal_while_ncrrt_imports_is_130_and_one_line(sig):
    p = subprocess.run(
        [sys.executable, "-c", _DURING_IMPORT.format(sig=sig)],
        capture_output=True,
        text=True,
        timeout=60,
        env=ENV,
        preexec_fn=sigint_at_default,
    )
    assert (p.returncode, p.stderr, p.stdout) == (130, "ncrrt: interrupted\n", "")


def _catches(pid: int, sig: int) -> bool:
    """The process has a handler for `sig` (Linux: the SigCgt mask of /proc/PID/status)."""
    with open(f"/proc/{pid}/status") as f:
        mask = next(int(ln.split()[1], 16) for ln in f if ln.startswith("SigCgt:"))
    return bool(mask >> (sig - 1) & 1)


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="Linux /proc")
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
@pytest.mark.parametrize("delay", [0.0, 0.3])
def test_the_console_script_is_130_from_its_first_instant(walled_goal, sig, delay):
    """The entry point ``ncrrt`` runs (`_ncrrt_entry.main`), as the installed script
    calls it: a signal as soon as its handlers are in place (while numpy and numba
    import), or a moment later, ends it with 130 and one line."""
    argv = [walled_goal, "--start", "5,5", "--goal", "50,50", "--planner", "rrt-basic"]
    argv += ["--iterations", 1_000_000, "--max-time", 60]
    code = "import sys, _ncrrt_entry; sys.argv[0] = 'ncrrt'; sys.exit(_ncrrt_entry.main())"
    p = subprocess.Popen(
        [sys.executable, "-c", code, "plan", *map(str, argv)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
        preexec_fn=sigint_at_default,
    )
    try:
        t0 = time.perf_counter()
        while not _catches(p.pid, signal.SIGHUP) and time.perf_counter() - t0 < 30:
            time.sleep(0.001)
        time.sleep(delay)
        p.send_signal(sig)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
    assert p.returncode == 130, err
    assert one_line(err) and err.endswith("interrupted\n") and out == "", err


def test_the_console_script_is_the_entry_module():
    import importlib.util
    import tomllib

    spec = importlib.util.spec_from_file_location("_ncrrt_entry", Path(SRC) / "_ncrrt_entry.py")
    _ncrrt_entry = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(_ncrrt_entry)
    meta = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml").read_text())
    assert meta["project"]["scripts"]["ncrrt"] == "_ncrrt_entry:main"
    assert "_ncrrt_entry" in meta["tool"]["setuptools"]["py-modules"]
    from ncrrt.cli._signals import STOP_SIGNALS

    assert _ncrrt_entry.STOP_SIGNALS == STOP_SIGNALS
    assert _ncrrt_entry.EXIT_INTERRUPTED == ncrrt.cli.EXIT_INTERRUPTED
    code = "import sys, _ncrrt_entry; print(sorted(m for m in sys.modules if 'ncrrt' in m))"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV)
    assert p.stdout.strip() == "['_ncrrt_entry']"  # the standard library only, before main


_IN_A_C_CALLBACK = """
import ctypes, os, signal, sys, time
import ncrrt.cli as c

def compare(a, b):  # runs inside libc's qsort, as numba's callbacks run inside LLVM
    os.kill(os.getpid(), signal.{sig})
    for _ in range(1000):  # the handler runs here: C drops the KeyboardInterrupt
        pass
    return 0

def command(args):
    CMP = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p)
    values = (ctypes.c_int * 4)(4, 3, 2, 1)
    ctypes.CDLL(None).qsort(values, 4, ctypes.sizeof(ctypes.c_int), CMP(compare))
    time.sleep(20)  # the signal must still end the command
    return 0

c._cmd_planners = command
sys.exit(c.main(["planners"]))
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="libc qsort via ctypes")
@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_signal_dropped_by_a_c_callback_still_ends_the_command(sig):
    t0 = time.perf_counter()
    p = subprocess.run(
        [sys.executable, "-c", _IN_A_C_CALLBACK.format(sig=sig)],
        capture_output=True,
        text=True,
        timeout=60,
        env=ENV,
        preexec_fn=sigint_at_default,
    )
    assert p.returncode == 130, p.stderr
    assert p.stderr.strip() == "ncrrt planners: interrupted"
    assert time.perf_counter() - t0 < 15  # not after the 20 s sleep


_CTRL_C_WHILE_WORKERS_START = """
import os, signal, sys
from concurrent.futures import ProcessPoolExecutor
import ncrrt.cli

real = ProcessPoolExecutor.submit

def submit(self, *a, **k):  # Ctrl-C while the pool starts its workers
    if not getattr(submit, "sent", False):
        submit.sent = True
        os.kill(os.getpid(), signal.SIGINT)
    return real(self, *a, **k)

ProcessPoolExecutor.submit = submit
sys.exit(ncrrt.cli.main(sys.argv[1:]))
"""


def test_ctrl_c_while_the_workers_start_is_not_lost(tmp_path):
    argv = ["bench", "--db", tmp_path / "w.db", "--trials", 40, "--workers", 2]
    argv += ["--force-workers", "--scenarios", "scenario1", "--planners", "rrt-goal-bias"]
    p = subprocess.run(
        [sys.executable, "-c", _CTRL_C_WHILE_WORKERS_START, *map(str, argv)],
        capture_output=True,
        text=True,
        timeout=120,
        env=ENV,
        preexec_fn=sigint_at_default,
    )
    assert p.returncode == 130, p.stdout + p.stderr
    assert one_line(p.stderr) and "interrupted" in p.stderr


def test_handlers_are_restored_after_main(capsys):
    before = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGHUP)}
    assert main(["planners", "--json"]) == 0
    assert {s: signal.getsignal(s) for s in before} == before
    capsys.readouterr()


def test_an_ignored_signal_stays_ignored():
    code = """
import signal, sys
signal.signal(signal.SIGHUP, signal.SIG_IGN)  # nohup
import ncrrt.cli as c
seen = []
real = c._build_parser
def first():
    seen.append(signal.getsignal(signal.SIGHUP))
    return real()
c._build_parser = first
c.main(["planners", "--json"])
print(seen[0] == signal.SIG_IGN)
"""
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=ENV)
    assert p.stdout.strip().endswith("True"), p.stderr


# ---------------------------------------------------------------- 4: replay, params, points
def test_replay_of_an_approximate_bench_matches(tmp_path, capsys):
    db = tmp_path / "a.db"
    settings = ["rrt-basic.max_iterations=20"]
    kw = dict(scenarios=["scenario1"], workers=1, progress=False)
    bench(db, trials=2, planners=["rrt-basic"], settings=settings, approximate=True, **kw)
    con = D.open_for_reading(db)
    ids = [r[0] for r in con.execute("SELECT id FROM runs WHERE approximate_solution = 1")]
    con.close()
    assert ids  # 20 iterations do not reach the goal
    for rid in ids:
        code, out, err = cli(capsys, "replay", db, rid)
        assert code == 0 and "replay matches" in out, out + err


def test_replay_of_a_4d_arm_run_matches(tmp_path, capsys):
    db = tmp_path / "arm.db"
    bench(
        db,
        trials=1,
        scenarios=["arm-slot-4"],
        planners=["rrt-connect"],
        settings=["rrt-connect.max_iterations=300"],
        approximate=True,
        workers=1,
        progress=False,
    )
    _, result, stored = replay(db, 1)
    assert stored.shape[1] == 4 and stored.shape == result.path.shape
    code, out, _ = cli(capsys, "replay", db, 1)
    assert code == 0 and "replay matches" in out


def _scenario(tmp_path, params, name="s.json"):
    f = tmp_path / name
    meta = {"map": str(SCENARIO1_PNG), "start": [70, 30], "goal": [430, 30], "params": params}
    f.write_text(json.dumps(meta))
    return f


@pytest.mark.parametrize(
    "params,message",
    [
        ({"step": "abc"}, "parameter step must be a number"),
        ({"bogus": 1}, "no planner takes 'bogus'"),
        ([1, 2], "params must be an object"),
        ({"step": -1}, "step must satisfy step > 0"),
        ({"max_iterations": 10**9}, "max_iterations must satisfy"),
        ({"alpha": [3]}, "parameter alpha must be an integer"),
    ],
)
def test_bad_scenario_params_are_refused(tmp_path, capsys, params, message):
    f = _scenario(tmp_path, params)
    for argv in (["plan", "--scenario", f], ["bench", "--scenarios", f, "--db", tmp_path / "x"]):
        code, _, err = cli(capsys, *argv)
        assert code == 2 and one_line(err) and message in err, err


def test_scenario_params_apply_to_image_maps_under_the_users(tmp_path, capsys):
    f = _scenario(tmp_path, {"max_iterations": 7, "alpha": 5})
    assert load_scenario(str(f)).params == {"max_iterations": 7, "alpha": 5}
    code, out, _ = cli(capsys, "plan", "--scenario", f, "--planner", "rrt-basic", "--json")
    assert code == 1 and json.loads(out)["iterations"] <= 7  # alpha: rrt-basic lacks it
    code, out, _ = cli(
        capsys, "plan", "--scenario", f, "--planner", "ncrrt", "--json", "--iterations", 9
    )
    assert code == 1 and 7 < json.loads(out)["iterations"] <= 9
    db = tmp_path / "p.db"
    planners = ["rrt-basic", "ncrrt"]
    settings = ["ncrrt.max_iterations=11"]
    bench(db, trials=2, scenarios=[str(f)], planners=planners, settings=settings, **QUIET)
    con = D.open_for_reading(db)
    stored = D.planner_settings(con, [e["id"] for e in D.experiments(con)])
    con.close()
    assert stored["rrt-basic"]["max_iterations"] == 7 and "alpha" not in stored["rrt-basic"]
    assert stored["ncrrt"]["max_iterations"] == 11 and stored["ncrrt"]["alpha"] == 5


def test_empty_points_are_bad_input(capsys):
    for argv in (["--start", "", "--goal", "440,250"], ["--goal", ""], ["--start", " "]):
        code, _, err = cli(capsys, "plan", *argv)
        assert code == 2 and one_line(err) and "must be X,Y" in err, err


@pytest.fixture(scope="module")
def centred_ros_map(tmp_path_factory):
    """A 20 x 20 m free ROS map centred on the origin: coordinates from -10 to 10."""
    d = tmp_path_factory.mktemp("ros")
    Image.fromarray(np.full((20, 20), 254, np.uint8)).save(d / "free.pgm")
    (d / "free.yaml").write_text(
        "image: free.pgm\nresolution: 1.0\norigin: [-10.0, -10.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return d / "free.yaml"


@pytest.mark.parametrize(
    "start,expected",
    [
        (["--start", "-9,-9"], [-9, -9]),
        (["--start=-9,-9"], [-9, -9]),
        (["--start", "-9, -9"], [-9, -9]),
        (["--start", "-9.5,0"], [-9.5, 0]),
    ],
)
def test_negative_coordinates_as_users_type_them(centred_ros_map, capsys, start, expected):
    code, out, err = cli(capsys, "plan", centred_ros_map, *start, "--goal", "-2,-8.5", "--json")
    assert code == 0, err
    assert json.loads(out)["start"] == expected


def test_a_negative_goal_outside_the_map_is_named(capsys):
    code, _, err = cli(capsys, "plan", "--start", "60,250", "--goal", "-5,-7")
    assert code == 2 and one_line(err) and "goal (-5, -7) is outside the map" in err


# ---------------------------------------------------------------- 6: smaller items
def test_no_command_is_one_line_on_stderr(capsys):
    code, out, err = cli(capsys)
    assert code == 2 and out == "" and one_line(err) and "a command is required" in err


def test_a_scenario_named_twice_is_benched_once(tmp_path, capsys):
    argv = ["bench", "--scenarios", "scenario1", "scenario1", "--planners", "rrt-goal-bias"]
    code, out, _ = cli(capsys, *argv, "--trials", 2, "--workers", 1, "--db", tmp_path / "d.db")
    assert code == 0 and "2 runs added, 0 already stored, 2 wanted" in out


def test_reproduce_over_another_reproduce_names_its_own_options(tmp_path, capsys):
    out = tmp_path / "rep"
    out.mkdir()
    bench(out / "results.db", trials=2, name="paper", **SMALL)  # another paper bench
    code, _, err = cli(capsys, "reproduce", "--out", out, "--trials", 2, "--force", "--workers", 1)
    assert code == 2 and one_line(err), err
    assert "--out" in err and "--name" not in err and "--db" not in err


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_killed_bench_leaves_no_resource_tracker_warning(tmp_path):
    db = tmp_path / "k.db"
    argv = ["bench", "--db", db, "--trials", 400, "--workers", 2, "--force-workers"]
    p = subprocess.Popen(
        [sys.executable, "-m", "ncrrt.cli", *map(str, argv), "--scenarios", "scenario3"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
        start_new_session=True,
    )
    try:
        deadline = time.time() + 90
        while time.time() < deadline and _workers(p.pid) < 2 and p.poll() is None:
            time.sleep(0.05)
        assert _workers(p.pid) >= 2, p.poll()
        time.sleep(1.0)
        os.kill(p.pid, signal.SIGKILL)
        _, err = p.communicate(timeout=60)  # EOF once the tracker and workers are gone
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    assert p.returncode == -signal.SIGKILL
    assert "resource_tracker" not in err and "leaked" not in err, err


def _workers(pid):
    n = 0
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
            cmd = (d / "cmdline").read_bytes()
        except OSError:
            continue
        if int(stat.rsplit(")", 1)[1].split()[1]) == pid and b"spawn_main" in cmd:
            n += 1
    return n


# ---------------------------------------------------------------- issue 18: scenarios
def test_every_shipped_scenario_is_listed_with_its_space(capsys):
    code, out, _ = cli(capsys, "scenarios", "--json")
    d = json.loads(out)
    assert code == 0 and set(d) == set(SHIPPED + CSPACE)
    assert d["scenario1"]["space"] == {
        "kind": "grid",
        "dim": 2,
        "cols": 500,
        "rows": 500,
        "units": "px",
    }
    assert d["arm-slot-4"]["space"] == {"kind": "arm", "dim": 4, "links": 4}
    assert d["arm-slot-4"]["params"] == {"max_iterations": 5000}
    assert d["piano-door"]["space"]["kind"] == "footprint" and len(d["piano-door"]["start"]) == 3
    code, out, _ = cli(capsys, "scenarios")
    names = [line.split(" ")[0] for line in out.splitlines() if not line.startswith(" ")]
    assert code == 0 and names == list(SHIPPED + CSPACE)
    assert "arm-gap-7 (arm of 7 links, 7-D joint space)" in out


def test_the_guarantees_say_what_holds_for_each_class_of_input():
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = readme.split("## Guarantees", 1)[1].split("\n## ", 1)[0]
    for word in ("SIGHUP", "damaged", "not UTF-8", "100,000 queries", "stderr is closed"):
        assert word in section, word


def test_what_an_interrupt_leaves_behind_stays_off_stderr():
    """An exception C code drops after the stop signal was raised (a destructor of an
    object the KeyboardInterrupt left half made, as llvmlite's during a compile) is not
    printed; before any signal, such an exception reaches the usual hook."""
    from types import SimpleNamespace

    from ncrrt.cli._signals import Stopper

    seen = []
    before = sys.unraisablehook
    st = Stopper()
    st.install()
    try:
        st.old_hook = seen.append
        broken = SimpleNamespace(exc_value=AttributeError("_as_parameter_"), object=None)
        st.unraisable(broken)
        assert seen == [broken]  # no signal yet: the usual report
        with pytest.raises(KeyboardInterrupt):
            st.handle(signal.SIGINT, None)
        st.unraisable(broken)
        assert seen == [broken]  # after the interrupt: kept off stderr
    finally:
        st.restore()
        sys.unraisablehook = before


def test_a_hook_installed_during_a_command_outlives_it():
    """A hook put on top of the command's (ncrrt's own run hook, when the command's plan
    imports it first) stays after the command: the compiled callees' exceptions still
    reach their run in later plans of the same process."""
    import sys

    from ncrrt.cli._signals import Stopper

    before = sys.unraisablehook
    st = Stopper()
    st.install()
    seen = []
    under = sys.unraisablehook

    def top(u):
        seen.append(u)
        under(u)

    sys.unraisablehook = top
    try:
        st.restore()
        assert sys.unraisablehook is top  # not clobbered by the command's restore
    finally:
        sys.unraisablehook = before
    st2 = Stopper()
    st2.install()
    st2.restore()
    assert sys.unraisablehook is before  # with nothing on top, the old hook is back


def test_an_error_after_a_signal_is_the_interrupt(monkeypatch, capsys):
    # a signal dropped inside numba's compiler or cache loader (a callback from C) can
    # leave a half-made library whose next use raises something else before the signal
    # is delivered again: the command still ends as interrupted, 130 and one line
    import ncrrt.cli as cli_mod

    seen = []

    class Seen(cli_mod.Stopper):
        def install(self):
            seen.append(self)
            super().install()

    def interrupted_then_broken(args):
        seen[-1].interrupted = True  # as `Stopper.handle` marks a signal
        raise RuntimeError("no compiled object yet for <Library 'entry_kernel'>")

    monkeypatch.setattr(cli_mod, "Stopper", Seen)
    monkeypatch.setattr(cli_mod, "_run", interrupted_then_broken)
    assert main(["planners"]) == 130
    assert capsys.readouterr().err.strip() == "ncrrt planners: interrupted"
    # without a signal the same error is an internal error, as before
    monkeypatch.setattr(cli_mod, "_run", lambda args: (_ for _ in ()).throw(RuntimeError("x")))
    assert main(["planners"]) == 4
    assert "internal error: RuntimeError: x" in capsys.readouterr().err


def test_a_signal_while_kernels_compile_is_raised_as_the_compile_ends():
    """A stop signal while the main thread compiles or loads kernels (inside
    `ncrrt._config.compiling`) does not raise there: numba runs Python callbacks from
    LLVM's C code then, and C drops an exception raised in one, leaving a half-made
    library. It is raised as the outermost block ends, once; outside a block, or a
    second signal while one is held, at once."""
    from ncrrt._config import compiling
    from ncrrt.cli._signals import Stopper

    st = Stopper()
    st.install()
    steps = []
    try:
        with pytest.raises(KeyboardInterrupt), compiling:
            with compiling:
                st.handle(signal.SIGTERM, None)  # held: the compile goes on
                steps.append("inner")
            steps.append("outer")  # not raised by the inner block's end
        assert steps == ["inner", "outer"] and not compiling.busy()
        with compiling:
            pass  # the held signal was raised once: a later block ends quietly
        with pytest.raises(KeyboardInterrupt):
            st.handle(signal.SIGTERM, None)  # no compile: at once
        st.at_once = lambda: steps.append("at once")
        with pytest.raises(KeyboardInterrupt), compiling:
            st.handle(signal.SIGINT, None)
            steps.append("compiled")
        assert steps[2:] == ["at once", "compiled"]  # the script's exit runs at once
        st.at_once = None
        with pytest.raises(KeyboardInterrupt), compiling:
            st.handle(signal.SIGINT, None)
            steps.append("held")
            st.handle(signal.SIGINT, None)  # a second one: the user insists
            steps.append("not reached")
        assert steps[4:] == ["held"]
    finally:
        st.restore()


def test_a_signal_as_the_first_handler_goes_in_is_the_commands(monkeypatch):
    """A signal the instant `install` has put its first handler in place raises (it
    ended in nothing when the stopper became active after its handlers)."""
    from ncrrt.cli._signals import Stopper

    st = Stopper()
    real = signal.signal
    raised = []

    def first(sig, handler):
        old = real(sig, handler)
        if not raised:
            try:
                handler(sig, None)  # the signal arrives right now
            except KeyboardInterrupt:
                raised.append(sig)
            else:
                raised.append(None)
        return old

    monkeypatch.setattr(signal, "signal", first)
    st.install()
    st.restore()
    assert raised == [signal.SIGINT]


_IN_NUMBAS_CALLBACK = """
import os, signal, sys
import ncrrt.cli as c
from numba.core.registry import cpu_target

engine = cpu_target.target_context.codegen()._engine._ee
seen = {{"sent": False, "whole": False}}

def sending(real):
    def hook(*a):  # LLVM's C code calls it as it compiles a library or loads one
        if not seen["sent"]:
            seen["sent"] = True
            os.kill(os.getpid(), signal.{sig})
            for _ in range(1000):  # the handler runs here if it may raise here
                pass
            seen["whole"] = True
        return real(*a)
    return hook

engine._object_cache_notify = sending(engine._object_cache_notify)
engine._object_cache_getbuffer = sending(engine._object_cache_getbuffer)
code = c.main(sys.argv[1:])
print(seen["sent"], seen["whole"])
sys.exit(code)
"""


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_signal_inside_numbas_callback_from_llvm_leaves_it_whole(walled_goal, sig):
    """The flake of the signal tests, made certain: a signal as LLVM calls numba back
    (an object compiled, or asked for from the disk cache) is held until the compile or
    load ends, so the callback finishes (before, the KeyboardInterrupt raised in it was
    dropped by C and left the library half made: exit 4, or SIGSEGV at exit)."""
    argv = [walled_goal, "--start", "5,5", "--goal", "50,50", "--planner", "rrt-basic"]
    argv += ["--iterations", 1_000_000, "--max-time", 60]
    p = subprocess.run(
        [sys.executable, "-c", _IN_NUMBAS_CALLBACK.format(sig=sig), "plan", *map(str, argv)],
        capture_output=True,
        text=True,
        timeout=120,
        env=ENV,
        preexec_fn=sigint_at_default,
    )
    assert (p.returncode, p.stderr) == (130, "ncrrt plan: interrupted\n"), p.stderr
    assert p.stdout == "True True\n"  # sent from the callback, which then ran to its end


def test_a_signal_in_a_destructor_is_delivered_again_later():
    """A signal handled in a destructor (llvmlite's free LLVM objects, then mark them
    freed) does not raise there, where it would be dropped and leave the object half
    closed: it is delivered again a moment later, in ordinary code."""
    from ncrrt.cli._signals import Stopper

    st = Stopper()
    steps = []
    st.later = lambda: steps.append("again later")  # no thread sending a real signal

    class Held:
        def __del__(self):
            st.handle(signal.SIGTERM, sys._getframe())
            steps.append("whole")  # reached: the destructor was not cut short

    st.install()
    try:
        Held()  # its destructor runs at once (the last reference is gone)
        assert steps == ["again later", "whole"]
    finally:
        st.restore()


def test_a_kernel_compiled_from_python_compiles_inside_compiling(monkeypatch):
    """A kernel that Python calls first (not from a plan's compile block, as the bench's
    path checks call `maps.motion_free`) compiles inside `_config.compiling`, where a
    stop signal is held to the block's end."""
    from numba.core.registry import CPUDispatcher

    from ncrrt import _jit
    from ncrrt._config import compiling

    seen = []
    orig = CPUDispatcher.compile

    def spy(self, sig):
        seen.append(compiling.busy())
        return orig(self, sig)

    monkeypatch.setattr(CPUDispatcher, "compile", spy)

    @_jit.njit
    def plus_one(x):
        return x + 1

    assert plus_one(41) == 42
    assert seen and all(seen) and not compiling.busy()
