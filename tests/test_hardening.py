"""Issue 10: no crash, no hang, no silent wrong answer under bad input and faults.

Every test that could crash or hang the interpreter runs its work in a subprocess with a
timeout, so a segfault fails the test instead of killing pytest.
"""

import os
import signal
import sqlite3
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import ncrrt
import ncrrt.core
from ncrrt import limits
from ncrrt.cli import main
from ncrrt.errors import EnvironmentProblem, InputError

from .conftest import sigint_at_default

SRC = str(Path(ncrrt.__file__).resolve().parent.parent)
ENV = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
SMALL_BENCH = ["--scenarios", "scenario1", "--planners", "rrt-goal-bias"]


def cli(capsys, *argv):
    """(exit code, stdout, stderr) of ``ncrrt ARGV`` run in-process."""
    try:
        code = main(list(argv))
    except SystemExit as e:  # argparse's own errors and --help
        code = e.code
    out, err = capsys.readouterr()
    return code, out, err


def one_line(err):
    return len(err.strip().splitlines()) == 1 and "Traceback" not in err


def python(code, timeout=120, env=None):
    """Run `code` in a fresh interpreter; a crash shows as a negative return code."""
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env or ENV,
    )


def ncrrt_cli(*argv, timeout=120, **kw):
    return subprocess.run(
        [sys.executable, "-m", "ncrrt.cli", *argv],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=ENV,
        **kw,
    )


# ---------------------------------------------------------------- item 1: no segfault
_NO_LIMITS = """
import numpy as np, ncrrt, ncrrt.core, ncrrt.limits
noop = lambda *a, **k: None
ncrrt.limits.check_run = noop  # reach the kernels with what the limits would refuse
if hasattr(ncrrt.core, "check_run"):
    ncrrt.core.check_run = noop
"""


@pytest.mark.parametrize("radius", ["1e19", "1e20", "1e300"])
def test_huge_radius_does_not_crash_the_kernels(radius):
    p = python(
        _NO_LIMITS
        + f"""
r = ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), "ncrrt", seed=0, radius={radius},
               max_iterations=300)
assert r.iterations >= 1 and np.isfinite(r.nodes).all()
print("ok", r.status)
"""
    )
    assert p.returncode == 0, (p.returncode, p.stderr[-2000:])
    assert p.stdout.startswith("ok")


def test_tiny_cell_size_does_not_crash():
    p = python(
        _NO_LIMITS
        + """
b = np.zeros((50, 50), dtype=bool); b[20:30, 10:40] = True
m = ncrrt.load_map(b, cell_size=1e-300)
s, g = (5e-300, 5e-300), (45e-300, 45e-300)
for kw in ({}, {"step": 2e-300, "radius": 2e-300}, {"step": 1e300}):
    r = ncrrt.plan(m, s, g, "ncrrt", seed=1, max_iterations=200, **kw)
    assert np.isfinite(r.nodes).all()
print("ok")
"""
    )
    assert p.returncode == 0, (p.returncode, p.stderr[-2000:])


def test_huge_radius_from_the_command_line_is_one_line_or_a_result():
    p = ncrrt_cli("plan", "--set", "radius=1e20", "--iterations", "300")
    assert p.returncode in (0, 1, 2), (p.returncode, p.stderr[-2000:])
    if p.returncode == 2:
        assert one_line(p.stderr) and "radius" in p.stderr


def test_huge_radius_in_a_multi_chunk_bench_is_refused_before_any_work(tmp_path):
    db = tmp_path / "r.db"
    argv = ["bench", "--db", str(db), "--trials", "20", "--workers", "2", *SMALL_BENCH]
    p = ncrrt_cli(*argv[:-1], "ncrrt", "--set", "ncrrt.radius=1e20")
    assert p.returncode == 2 and one_line(p.stderr), p.stderr
    assert "radius" in p.stderr and "diagonal" in p.stderr
    assert not db.exists()  # no work started


def test_far_cluster_points_in_a_bench_run_without_crashing(tmp_path):
    # a radius the limits allow, with cluster points far outside the map
    p = ncrrt_cli(
        "bench",
        "--db",
        str(tmp_path / "f.db"),
        "--trials",
        "20",
        "--workers",
        "2",
        "--scenarios",
        "scenario1",
        "--planners",
        "ncrrt",
        "--set",
        "ncrrt.radius=5e5",
        "--set",
        "ncrrt.max_iterations=200",
        timeout=300,
    )
    assert p.returncode == 0, (p.returncode, p.stderr[-2000:])
    con = sqlite3.connect(tmp_path / "f.db")
    assert con.execute("SELECT COUNT(*) FROM runs").fetchone()[0] == 20
    con.close()


# ---------------------------------------------------------------- item 2: corner points
def test_start_on_a_corner_touching_an_obstacle_is_refused(tmp_path, capsys):
    img = np.full((500, 500), 255, np.uint8)
    img[249, 59] = 0  # one black pixel: col 59, row 249
    Image.fromarray(img).save(tmp_path / "dot.png")
    code, out, err = cli(
        capsys, "plan", str(tmp_path / "dot.png"), "--start", "60,250", "--goal", "440,250"
    )
    assert code == 2 and one_line(err) and out == ""
    assert "start (60, 250) lies on a cell corner" in err
    assert "obstacle (cell col 59, row 249)" in err
    # just off the corner is fine
    code, _, err = cli(
        capsys, "plan", str(tmp_path / "dot.png"), "--start", "60.5,250", "--goal", "440,250"
    )
    assert code in (0, 1) and err == ""


def test_start_on_the_map_edge_corner_is_refused(tmp_path, capsys):
    Image.fromarray(np.full((500, 500), 255, np.uint8)).save(tmp_path / "white.png")
    code, _, err = cli(
        capsys, "plan", str(tmp_path / "white.png"), "--start", "0,250", "--goal", "440,250"
    )
    assert code == 2 and one_line(err)
    assert "outside the map (cell col -1, row 249)" in err
    code, _, err = cli(
        capsys, "plan", str(tmp_path / "white.png"), "--start", "440,250", "--goal", "250,0"
    )
    assert code == 2 and "goal (250, 0) lies on a cell corner" in err


# ---------------------------------------------------------------- limits (items 1, 6)
@pytest.mark.parametrize(
    "params,message",
    [
        ({"radius": 1e9, "narrow_test": "map"}, "radius = 1e+09 is more than 1000 times"),
        ({"radius": 1e20}, "radius = 1e+20 is more than 1000 times the diagonal"),
        ({"step": 1e7}, "step = 1e+07 is more than 1000 times"),
        ({"max_iterations": 50_000_000}, "mostly for the tree of max_iterations = 50000000"),
        ({"radius": 5000, "narrow_test": "map"}, "mostly for the narrowness map"),
        ({"cluster_size": 1_000_000}, "point checks in its target draws"),
    ],
)
def test_check_run_refuses_with_the_cause(demo, params, message):
    pl = ncrrt.get_planner("ncrrt")
    with pytest.raises(InputError) as e:
        limits.check_run(demo, pl, pl.resolve(params))
    assert message in str(e.value)


def test_check_run_accepts_ordinary_runs(demo):
    for name in ncrrt.planners():
        pl = ncrrt.get_planner(name)
        limits.check_run(demo, pl, pl.resolve({}))
    pl = ncrrt.get_planner("ncrrt")
    limits.check_run(demo, pl, pl.resolve({"radius": 40, "narrow_test": "map"}))
    limits.check_run(demo, pl, pl.resolve({"max_iterations": 2_000_000}))
    box = ncrrt.BoxSpace([0, 0, 0], [1, 1, 1], lambda x: np.ones(len(x), bool))
    limits.check_run(box, pl, pl.resolve({"step": 0.1, "radius": 0.1}))


def test_limits_follow_the_environment(demo, monkeypatch):
    pl = ncrrt.get_planner("rrt-basic")
    p = pl.resolve({"max_iterations": 20_000_000})
    with pytest.raises(InputError, match="NCRRT_MEMORY_LIMIT"):
        limits.check_run(demo, pl, p)
    monkeypatch.setenv("NCRRT_MEMORY_LIMIT", "8G")
    limits.check_run(demo, pl, p)
    pl = ncrrt.get_planner("ncrrt")
    monkeypatch.setenv("NCRRT_MEMORY_LIMIT", "100K")
    with pytest.raises(InputError, match="limit is 100 KiB"):
        limits.check_run(demo, pl, pl.resolve({}))
    monkeypatch.setenv("NCRRT_MEMORY_LIMIT", "lots")
    with pytest.raises(InputError, match="NCRRT_MEMORY_LIMIT='lots' must be a number"):
        limits.check_run(demo, pl, pl.resolve({}))
    monkeypatch.setenv("NCRRT_MEMORY_LIMIT", "none")
    monkeypatch.setenv("NCRRT_WORK_LIMIT", "none")
    limits.check_run(demo, pl, pl.resolve({"cluster_size": 1_000_000, **p}))
    monkeypatch.setenv("NCRRT_WORK_LIMIT", "1e3")
    with pytest.raises(InputError, match="NCRRT_WORK_LIMIT"):
        limits.check_run(demo, pl, pl.resolve({}))


def test_narrowness_estimate_bounds_what_it_allocates(demo):
    import tracemalloc

    from ncrrt.maps import _narrowness

    for r in (5.0, 60.0, 200.0):
        tracemalloc.start()
        _narrowness(demo.blocked, r)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        est = limits.narrowness_bytes(demo.rows, demo.cols, r)
        assert peak <= est <= 4 * peak, (r, peak, est)


def test_grid_cell_size_limits():
    pl = ncrrt.get_planner("rrt-basic")
    b = np.zeros((10, 10), dtype=bool)
    tiny = ncrrt.load_map(b, cell_size=1e-300)
    with pytest.raises(InputError, match="step = 20 is more than 1000 times the diagonal"):
        limits.check_run(tiny, pl, pl.resolve({}))
    limits.check_run(tiny, pl, pl.resolve({"step": 1e-299}))
    far = ncrrt.load_map(b, cell_size=1e-6, origin=(1e9, 0.0))
    with pytest.raises(InputError, match="cells could not be told apart"):
        limits.check_run(far, pl, pl.resolve({"step": 1e-6}))
    with pytest.raises(InputError, match="not finite"):
        limits.check_run(ncrrt.load_map(b, cell_size=1e308), pl, pl.resolve({}))


def test_plan_refuses_before_allocating(demo):
    # 10**8 iterations would allocate about 20 GB: refused at once, through plan() (numpy
    # reports its allocations to tracemalloc, touched or not: the peak is what was asked)
    import tracemalloc

    ncrrt.core.plan(demo, (60, 250), (440, 250), max_iterations=10)  # loaded beforehand
    tracemalloc.start()
    try:
        with pytest.raises(InputError, match="of memory"):
            ncrrt.core.plan(demo, (60, 250), (440, 250), max_iterations=10**8)
        with pytest.raises(InputError, match="narrowness map"):
            ncrrt.core.plan(demo, (60, 250), (440, 250), "ncrrt", radius=20_000, narrow_test="map")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 256 * 2**20, peak


NCRRT = ["plan", "--planner", "ncrrt"]  # the paper's planner, whose parameters these are


def _interrupted_bench(db, monkeypatch):
    """What a Ctrl-C before the first stored chunk leaves: experiments, no runs."""
    import ncrrt.bench as B

    real = B._execute

    def stop(*a):
        raise KeyboardInterrupt
        yield

    monkeypatch.setattr(B, "_execute", stop)
    with pytest.raises(KeyboardInterrupt):
        B.bench(db, scenarios=["scenario1"], planners=["rrt-basic"], trials=1, progress=False)
    monkeypatch.setattr(B, "_execute", real)


@pytest.mark.parametrize(
    "argv,code,message",
    [
        (["plan", "--iterations", "1e12"], 2, "max_iterations <= 100_000_000"),
        (["plan", "--iterations", "50000000"], 2, "of memory"),
        ([*NCRRT, "--set", "alpha=1e20"], 2, "alpha must be an integer"),
        ([*NCRRT, "--set", "alpha=100000000000000000000"], 2, "at most 2**62"),
        ([*NCRRT, "--set", "cluster_size=100000000"], 2, "cluster_size <= 1_000_000"),
        ([*NCRRT, "--set", "radius=1e9", "--set", "narrow_test=map"], 2, "radius = 1e+09"),
        ([*NCRRT, "--set", "radius=1e20"], 2, "radius = 1e+20 is more than 1000 times"),
        ([*NCRRT, "--set", "radius=inf"], 2, "must be finite"),
        (["plan", "--set", "stpe=10"], 2, "no parameter 'stpe'; did you mean 'step'?"),
        (["plan", "--step", "nan"], 2, "must be finite"),
        (["plan", "--seed", "2**70"], 2, "invalid int value"),
        (["plan", "--seed", "-1"], 2, "seed must be non-negative"),
        (["bench", "--trials", "1e8"], 2, "trials must be at most 100_000"),
        (["bench", "--trials", "-3"], 2, "trials must be a positive integer"),
        (["bench", "--seed", "2**70"], 2, "invalid int value"),
        (["bench", "--seed", str(2**70)], 2, "seed must be an integer from 0 to 2**63 - 1"),
        (["bench", "--scheduler", "garbage"], 2, "--scheduler must be an address"),
        (["bench", "--iterations", "5"], 2, "unrecognized arguments"),
        (["bench", "--set", "ncrrt.cluster_size=100000000"], 2, "cluster_size <= 1_000_000"),
        (["bench", "--set", "*.max_iterations=1e12"], 2, "must be an integer"),
        (["bench", "--workers", "-5"], 2, "workers must be"),
        (["replay", "DB", "99999999999999999999"], 2, "no run with id 99999999999999999999"),
        (["replay", "DB", "-1"], 2, "no run with id -1"),
        (["replay", "DB", "1e400"], 2, "invalid int value"),
        (["report", "FOLDER"], 2, "is a folder, not a results database"),
        (["replay", "FOLDER", "1"], 2, "is a folder, not a results database"),
        (["report", "DB", "--out", "OUT"], 2, "holds no runs yet"),
    ],
)
def test_bad_input_is_one_line_and_no_work(tmp_path, capsys, monkeypatch, argv, code, message):
    empty = tmp_path / "empty.db"
    if "DB" in argv:
        _interrupted_bench(empty, monkeypatch)
    subst = {"DB": str(empty), "FOLDER": str(tmp_path), "OUT": str(tmp_path / "rep")}
    argv = [subst.get(a, a) for a in argv]
    if argv[0] == "bench":
        argv = [*argv, "--db", str(tmp_path / "b.db")]
    t = time.perf_counter()
    got, _out, err = cli(capsys, *argv)
    assert got == code, err
    assert message in err and one_line(err), err
    assert time.perf_counter() - t < 20
    assert not (tmp_path / "b.db").exists()  # refused before the database was made
    assert not (tmp_path / "rep").exists()


def test_workers_are_capped_at_the_cores(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(limits, "effective_workers", lambda n, force=False: n if force else 2)
    seen = []
    import ncrrt.bench as B

    real = B._execute

    def spy(tasks, workers, scheduler):
        seen.append(workers)
        return real(tasks, 1, scheduler)

    monkeypatch.setattr(B, "_execute", spy)
    argv = ["bench", "--db", str(tmp_path / "w.db"), "--trials", "1", *SMALL_BENCH]
    code, _, err = cli(capsys, *argv, "--workers", "32")
    assert code == 0 and "--workers 32 capped at the 2 cores" in err
    code, _, err = cli(capsys, *argv, "--workers", "32", "--force-workers", "--name", "f")
    assert code == 0 and "capped" not in err
    assert seen == [2, 32]


def test_effective_workers():
    cores = limits.effective_workers(-1)
    assert cores >= 1
    assert limits.effective_workers(cores + 30) == cores
    assert limits.effective_workers(cores + 30, force=True) == cores + 30
    assert limits.effective_workers(1) == 1


# ---------------------------------------------------------------- scenario files (item 11)
@pytest.mark.parametrize(
    "content,message",
    [
        ('{"map": "m.png", "start": [5, 5], "goal": [50, 50], "channels": 5}', "channels must"),
        ('{"map": "m.png", "start": [5, 5], "goal": [50, 50], "channels": [5]}', "a channel"),
        (
            '{"map": "m.png", "start": [5, 5], "goal": [50, 50], "channels": [[1, 2, "a", 4]]}',
            "a channel [x0, y0, x1, y1] must be 4 finite numbers",
        ),
        ('{"map": "m.png", "start": [5, 5], "goal": [50, 50], "channels": [[1, 2, 3]]}', "4 fin"),
        (
            '{"map": "m.png", "start": [5, 5], "goal": [50, 50], "long_route_length": "long"}',
            "long_route_length must be 1 finite numbers",
        ),
        ('{"map": "m.png", "start": [5, NaN], "goal": [50, 50]}', "start [x, y] must be 2"),
        ('{"map": "m.png", "start": [5, 1e999], "goal": [50, 50]}', "start [x, y] must be 2"),
        ('{"map": "m.png", "start": [5, true], "goal": [50, 50]}', "start [x, y] must be 2"),
        ('{"map": 7, "start": [5, 5], "goal": [50, 50]}', "needs map"),
        ('{"map": "nope.png", "start": [5, 5], "goal": [50, 50]}', "not found"),
        ('{"map": "m.png", "start": [5, 5]}', "needs map, start [x, y] and goal"),
        ("[1, 2]", "must hold a JSON object"),
        ('{"map": "m.png", ', "cannot read scenario file"),
        ("[" * 100_000, "cannot read scenario file"),
        (b'{"map": "m\xff.png"}', "is not UTF-8 text"),
    ],
)
def test_malformed_scenario_files(tmp_path, capsys, content, message):
    Image.fromarray(np.full((60, 60), 255, np.uint8)).save(tmp_path / "m.png")
    f = tmp_path / "s.json"
    if isinstance(content, bytes):
        f.write_bytes(content)
    else:
        f.write_text(content)
    for argv in (
        ["plan", "--scenario", str(f), "--iterations", "5"],
        ["bench", "--scenarios", str(f), "--db", str(tmp_path / "b.db"), "--trials", "1"],
    ):
        code, _, err = cli(capsys, *argv)
        assert code == 2 and message in err and one_line(err), err
    assert not (tmp_path / "b.db").exists()


# ---------------------------------------------------------------- environment (item 11)
def test_locked_database_is_exit_3(tmp_path, capsys, monkeypatch):
    from ncrrt import db as D

    db = tmp_path / "l.db"
    D.open_for_writing(db).close()
    monkeypatch.setattr(D, "LOCK_TIMEOUT_S", 0.2)
    holder = sqlite3.connect(db, isolation_level=None)
    holder.execute("BEGIN EXCLUSIVE")
    try:
        code, _, err = cli(capsys, "bench", "--db", str(db), "--trials", "1", *SMALL_BENCH)
    finally:
        holder.execute("ROLLBACK")
        holder.close()
    assert code == 3 and "is locked by another process" in err and one_line(err)


def test_read_only_places_are_exit_3(tmp_path, capsys, monkeypatch):
    import ncrrt.db as D
    import ncrrt.report as R

    db = tmp_path / "r.db"
    assert main(["bench", "--db", str(db), "--trials", "1", *SMALL_BENCH]) == 0
    capsys.readouterr()
    # root may write anywhere, so the checks are made to see a read-only folder
    real_access = os.access
    monkeypatch.setattr(D.os, "access", lambda p, m: False if m == os.W_OK else real_access(p, m))
    code, _, err = cli(capsys, "bench", "--db", str(db), "--trials", "2", *SMALL_BENCH)
    assert code == 3 and "is not writable" in err and one_line(err)
    monkeypatch.undo()

    def refuse(*a, **k):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(R.tempfile, "mkdtemp", refuse)
    code, _, err = cli(capsys, "report", str(db), "--out", str(tmp_path / "ro" / "rep"))
    assert code == 3 and "cannot write report into" in err and one_line(err)
    assert not (tmp_path / "ro").exists()  # the folders it made are gone again
    code, _, err = cli(capsys, "reproduce", "--out", "/proc/ncrrt-here", "--trials", "1")
    assert code == 3 and "cannot make folder" in err and one_line(err)


def _limited(cmd, kib, timeout=240):
    """Run ``ncrrt CMD`` with files limited to `kib` KiB (a full disk, as seen by it)."""
    line = " ".join(f"'{a}'" for a in cmd)
    return subprocess.run(
        ["bash", "-c", f"ulimit -f {kib} && exec '{sys.executable}' -m ncrrt.cli {line}"],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=ENV,
    )


def test_full_disk_for_bench_is_exit_3_and_keeps_what_was_stored(tmp_path, capsys):
    db = tmp_path / "full.db"
    argv = ["bench", "--db", str(db), "--trials", "400", "--workers", "1", *SMALL_BENCH]
    # compiled code cached on disk before the limit: here, in-process (the same disk
    # cache; a process of its own would cost an import of numba and ncrrt for nothing)
    warm = ["bench", "--db", str(tmp_path / "w.db"), "--trials", "1", "--workers", "1"]
    code, _, err = cli(capsys, *warm, *SMALL_BENCH)
    assert code == 0, err
    p = _limited(argv, 96)
    assert p.returncode == 3, (p.returncode, p.stderr[-2000:])
    assert one_line(p.stderr) and "cannot write database" in p.stderr
    con = sqlite3.connect(db)
    n = con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
    con.close()
    assert 0 < n < 400 and n % 10 == 0  # whole chunks, readable after the failure


def test_full_disk_for_plot_is_exit_3_and_leaves_no_file(tmp_path, capsys):
    # caches filled before the limit (compiled code, matplotlib's fonts), in-process: the
    # same caches on disk as a process of its own would fill
    code, _, err = cli(capsys, "plan", "--iterations", "300", "--plot", str(tmp_path / "w.png"))
    assert code in (0, 1), err
    (tmp_path / "w.png").unlink()
    plot = tmp_path / "p.png"
    p = _limited(["plan", "--iterations", "300", "--plot", str(plot)], 4)
    assert p.returncode == 3, (p.returncode, p.stderr[-2000:])
    assert one_line(p.stderr) and "File too large" in p.stderr
    assert list(tmp_path.iterdir()) == []  # no partial picture


def test_internal_errors_are_one_line_and_debug_shows_the_traceback(capsys, monkeypatch):
    import ncrrt.cli as C

    def boom(args):
        raise RuntimeError("unexpected\nstate")

    monkeypatch.setattr(C, "_cmd_planners", boom)
    code, _, err = cli(capsys, "planners")
    assert code == 4 and one_line(err)
    assert "internal error: RuntimeError: unexpected state" in err and "--debug" in err
    for argv in (["--debug", "planners"], ["planners", "--debug"]):
        code, _, err = cli(capsys, *argv)
        assert code == 4 and "Traceback" in err and "RuntimeError" in err

    def oom(args):
        raise MemoryError

    monkeypatch.setattr(C, "_cmd_planners", oom)
    code, _, err = cli(capsys, "planners")
    assert code == 3 and "out of memory" in err and one_line(err)


def test_environment_problem_is_an_os_error():
    e = EnvironmentProblem("disk full")
    assert isinstance(e, OSError) and str(e) == "disk full"


# ---------------------------------------------------------------- items 7, 11: signals
def _children(pid):
    """Pids of the processes whose parent is `pid`."""
    out = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text()
        except OSError:
            continue
        fields = stat.rsplit(")", 1)[1].split()
        if int(fields[1]) == pid:
            out.append(int(d.name))
    return out


def _alive(pid):
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] not in ("Z", "X")


def _start_bench(tmp_path, trials="400"):
    db = tmp_path / "k.db"
    cmd = [sys.executable, "-m", "ncrrt.cli", "bench", "--db", str(db), "--trials", trials]
    cmd += ["--workers", "2", "--force-workers", "--scenarios", "scenario3"]
    p = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=ENV,
        start_new_session=True,
        preexec_fn=sigint_at_default,  # Ctrl-C as a terminal sends it
    )
    return p, db


def _wait_workers(p, n=2, timeout=90):
    deadline = time.time() + timeout
    while time.time() < deadline:
        kids = _children(p.pid)
        workers = [k for k in kids if "spawn_main" in _cmdline(k)]
        if len(workers) >= n:
            return kids
        if p.poll() is not None:
            break
        time.sleep(0.05)
    raise AssertionError(f"the bench did not start {n} workers: {p.poll()}")


def _cmdline(pid):
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_killed_bench_leaves_no_worker_behind(tmp_path):
    p, _ = _start_bench(tmp_path)
    kids = []
    try:
        kids = _wait_workers(p)
        time.sleep(1.0)  # the workers are planning now
        os.kill(p.pid, signal.SIGKILL)
        p.wait(timeout=10)
        deadline = time.time() + 10
        while time.time() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.1)
        survivors = [k for k in kids if _alive(k)]
        assert not survivors, f"processes outlived the killed bench: {survivors}"
        p.stdout.close()
        p.stderr.close()  # a caller reading the pipes is not left hanging
    finally:
        for k in kids:
            if _alive(k):
                os.kill(k, signal.SIGKILL)
        if p.poll() is None:
            os.kill(p.pid, signal.SIGKILL)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize(
    "sig,delay", [(signal.SIGTERM, 0.5), (signal.SIGINT, 0.0), (signal.SIGINT, 0.7)]
)
def test_sigterm_and_ctrl_c_stop_a_bench_cleanly(tmp_path, sig, delay):
    p, db = _start_bench(tmp_path)
    kids = []
    try:
        kids = _wait_workers(p)  # Ctrl-C while the workers start up, or plan
        time.sleep(delay)
        os.killpg(p.pid, sig) if sig == signal.SIGINT else os.kill(p.pid, sig)
        _out, err = p.communicate(timeout=60)
        assert p.returncode == 130, err
        assert one_line(err) and "interrupted" in err and "rerun the same command" in err, err
        deadline = time.time() + 10
        while time.time() < deadline and any(_alive(k) for k in kids):
            time.sleep(0.1)
        assert not [k for k in kids if _alive(k)]
        con = sqlite3.connect(db)  # what was stored is kept, in whole chunks
        n = con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        con.close()
        assert n % 10 == 0 and n < 400
    finally:
        for k in kids:
            if _alive(k):
                os.kill(k, signal.SIGKILL)
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)


def test_worker_init_ignores_sigint_and_watches_its_parent():
    p = python(
        """
import os, signal, sys, time
from ncrrt.bench import _worker_init
pid = os.fork()
if pid == 0:  # the middle process: the "worker" below is its child
    mid = os.fork()
    if mid == 0:
        _worker_init(os.getppid())
        assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN
        print(os.getpid(), flush=True)
        time.sleep(300)  # holds stdout open: subprocess.run times out unless it dies
        os._exit(0)
    time.sleep(1.0)
    os._exit(0)  # the parent dies; its child must follow
time.sleep(3)
os.waitpid(pid, 0)
""",
        timeout=30,
    )
    assert p.returncode == 0, p.stderr
    child = int(p.stdout.split()[0])
    assert not _alive(child)


def test_guarantees_are_documented():
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    section = readme.split("## Guarantees", 1)[1].split("\n## ", 1)[0]
    for word in ("130", "NCRRT_MEMORY_LIMIT", "--force-workers", "--debug", "corner", "SIGKILL"):
        assert word in section, word


def test_large_maps_are_reduced_before_drawing_and_keep_every_obstacle():
    from ncrrt.plot import MAX_PICTURE_CELLS, _reduce, draw_map, pyplot

    shade = np.full((3000, 7000), 255, np.uint8)
    shade[1234, 5678] = 0  # one obstacle cell
    shade[10:20, 10:20] = 153  # inflated cells
    small = _reduce(shade, MAX_PICTURE_CELLS)
    assert max(small.shape) <= MAX_PICTURE_CELLS
    k = -(-7000 // MAX_PICTURE_CELLS)
    assert small[1234 // k, 5678 // k] == 0 and (small == 0).sum() == 1
    assert small[10 // k, 10 // k] == 153
    assert _reduce(shade[:100, :100], MAX_PICTURE_CELLS) is not None
    assert _reduce(shade[:100, :100], MAX_PICTURE_CELLS).shape == (100, 100)
    b = np.zeros((3000, 7000), dtype=bool)
    b[1234, 5678] = True
    fig, ax = pyplot().subplots()
    draw_map(ax, ncrrt.load_map(b))
    img = ax.get_images()[0]
    assert max(img.get_array().shape) <= MAX_PICTURE_CELLS
    assert img.get_extent()[1] >= 7000 and ax.get_xlim() == (0.0, 7000.0)
    pyplot().close(fig)


def test_plot_into_a_read_only_folder_is_exit_3(tmp_path, capsys, monkeypatch):
    import ncrrt.cli as C

    real_access = os.access
    monkeypatch.setattr(C.os, "access", lambda p, m: False if m == os.W_OK else real_access(p, m))
    code, out, err = cli(capsys, "plan", "--plot", str(tmp_path / "p.png"))
    assert code == 3 and "is not writable" in err and one_line(err) and out == ""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_worker_killed_by_the_system_is_one_line_and_exit_3(tmp_path):
    p, db = _start_bench(tmp_path)
    kids = []
    try:
        kids = _wait_workers(p)
        time.sleep(0.5)
        worker = next(k for k in kids if "spawn_main" in _cmdline(k))
        os.kill(worker, signal.SIGKILL)  # as the out-of-memory killer would
        _, err = p.communicate(timeout=60)
        assert p.returncode == 3, err
        assert one_line(err) and "a worker process died" in err, err
        con = sqlite3.connect(db)
        n = con.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
        con.close()
        assert n % 10 == 0 and n < 400
    finally:
        for k in kids:
            if _alive(k):
                os.kill(k, signal.SIGKILL)
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
