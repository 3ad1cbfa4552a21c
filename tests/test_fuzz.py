"""Fuzzing the command line and scenario files (issue 10): for every generated input the
exit code is 0, 1, 2 or 3, and codes 2 and 3 print exactly one line on stderr, never a
traceback. Each example runs ``ncrrt.cli.main`` in-process; inputs that would be valid
and slow (large budgets, many trials, worker processes, pictures) are made small, and
the memory and work limits are lowered, so the whole file runs in seconds.

``NCRRT_FUZZ_EXAMPLES`` sets the number of examples of each test (default 120);
``FUZZ_TIMES=1`` prints each example's time, exit code and arguments (run with -s).
"""

import contextlib
import io
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

import ncrrt
from ncrrt.cli import main

from .conftest import limits_wired

EXAMPLES = int(os.environ.get("NCRRT_FUZZ_EXAMPLES", "120"))
FUZZ = settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    derandomize=True,  # the same examples on every run, so CI failures repeat
)
ROOT = Path(tempfile.mkdtemp(prefix="ncrrt-fuzz-"))
PARAMS = sorted({n for p in ncrrt.planners().values() for n in p.parameter_names})
COUNTS = {"max_iterations", "cluster_size", "narrow_attempts", "zoom_attempts", "alpha"}


def _setup() -> dict[str, str]:
    """Files the generated commands refer to."""
    Image.fromarray(np.full((40, 40), 255, np.uint8)).save(ROOT / "white.png")
    img = np.full((60, 80), 255, np.uint8)
    img[:, 38:42] = 0
    img[25:32, 38:42] = 255
    Image.fromarray(img).save(ROOT / "gap.png")
    (ROOT / "notdb.db").write_text("not a database")
    (ROOT / "folder").mkdir()
    return {
        "white": str(ROOT / "white.png"),
        "gap": str(ROOT / "gap.png"),
        "notdb": str(ROOT / "notdb.db"),
        "folder": str(ROOT / "folder"),
    }


FILES = _setup()

number = st.one_of(
    st.integers(min_value=-(2**80), max_value=2**80).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(
        ["nan", "inf", "-inf", "1e400", "-0", "2**70", "0x10", "1_000", "", " ", "1e8", "३"]
    ),
    st.text(max_size=6),
)
small_number = st.one_of(
    st.integers(min_value=-5, max_value=600).map(str),
    st.floats(min_value=-10, max_value=600, allow_nan=False).map(repr),
)
point = st.one_of(
    st.tuples(small_number, small_number).map(",".join),
    st.tuples(number, number).map(",".join),
    number,
    st.sampled_from(["1,2,3", ",", "0,250", "60,250", "440,250", "20,30"]),
)
param_name = st.one_of(
    st.sampled_from(PARAMS), st.sampled_from(["stpe", "Alpha", "", "radius ", "x.y"])
)
setting = st.tuples(param_name, st.one_of(number, small_number, st.sampled_from(PARAMS))).map(
    lambda nv: f"{nv[0]}={nv[1]}"
)
planner = st.one_of(st.sampled_from(sorted(ncrrt.planners())), st.text(max_size=8))
map_arg = st.sampled_from(
    [FILES["white"], FILES["gap"], FILES["notdb"], FILES["folder"], "missing.png", "x.yaml"]
)


def _flag(name, values):
    return st.tuples(st.just(name), values).map(list)


plan_flags = st.one_of(
    _flag("--start", point),
    _flag("--goal", point),
    _flag("--step", st.one_of(number, small_number)),
    _flag("--iterations", st.one_of(number, small_number)),
    _flag("--seed", number),
    _flag("--planner", planner),
    _flag("--set", setting),
    _flag("--threshold", number),
    _flag("--robot-radius", st.one_of(number, st.sampled_from(["1", "2.5", "0"]))),
    _flag("--scenario", st.sampled_from(["scenario1", "scenario4", "nope", FILES["notdb"]])),
    _flag("--plot", st.sampled_from(["x.txt", "/no/such/dir/p.png", FILES["folder"]])),
    st.sampled_from([["--json"], ["--invert"], ["--unknown-free"], ["--force"], ["--bogus"]]),
)
bench_flags = st.one_of(
    _flag("--trials", st.one_of(number, small_number)),
    _flag("--seed", number),
    _flag("--workers", st.one_of(number, small_number)),
    _flag(
        "--set", st.tuples(st.sampled_from(["*", "ncrrt", "rrt-basic", "x"]), setting).map(".".join)
    ),
    _flag("--scheduler", st.sampled_from(["garbage", "tcp://", "http://h:1", "", "tcp://a b:1"])),
    _flag("--name", st.text(max_size=6)),
    _flag("--db", st.sampled_from([FILES["notdb"], FILES["folder"], "/proc/x.db", "/no/d/x.db"])),
    st.sampled_from([["--force-workers"], ["--scenarios", "nope"], ["--planners", "nope"]]),
)


def _small(argv: list[str]) -> list[str]:
    """`argv` with what would be valid but slow made small: budgets, counts, trials and
    worker numbers that parse as large integers."""
    out = list(argv)
    for i, a in enumerate(out[:-1]):
        v = out[i + 1]
        if a in ("--iterations", "--trials", "--workers"):
            out[i + 1] = _clip(v, {"--iterations": 60, "--trials": 2, "--workers": 1}[a])
        elif a == "--set" and "=" in v:
            key, _, val = v.partition("=")
            if key.split(".")[-1].strip() in COUNTS:
                out[i + 1] = f"{key}={_clip(val, 60)}"
    return out


def _clip(text: str, most: int) -> str:
    try:
        v = float(text.strip().replace("_", ""))
    except ValueError:
        return text
    if v != v or not (most < v < 10**12):
        return text  # invalid or refused at once: keep
    return str(most)


@contextlib.contextmanager
def _small_limits():
    old = {k: os.environ.get(k) for k in ("NCRRT_MEMORY_LIMIT", "NCRRT_WORK_LIMIT")}
    os.environ["NCRRT_MEMORY_LIMIT"] = "64M"
    os.environ["NCRRT_WORK_LIMIT"] = "2e6"
    try:
        with limits_wired():
            yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def run(argv: list[str]) -> tuple[int, str, str]:
    """Exit code, stdout and stderr of ``ncrrt ARGV`` in-process, in a fresh folder."""
    out, err = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    os.chdir(tempfile.mkdtemp(dir=ROOT))
    try:
        with _small_limits(), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as e:  # argparse: errors, --help, --version
                code = 0 if e.code is None else e.code
    finally:
        os.chdir(cwd)
    return code, out.getvalue(), err.getvalue()


def check(argv: list[str]) -> None:
    t = time.perf_counter()
    code, _, err = run(argv)
    if os.environ.get("FUZZ_TIMES"):
        print(f"{time.perf_counter() - t:.3f} {code} {argv}", file=sys.__stderr__)
    assert code in (0, 1, 2, 3), (argv, code, err)
    assert "Traceback" not in err, (argv, err)
    if code in (2, 3):
        assert len(err.strip().splitlines()) == 1, (argv, err)


@FUZZ
@given(
    st.one_of(
        st.tuples(
            st.just(["plan"]),
            st.lists(map_arg, max_size=1),
            st.lists(plan_flags, max_size=5),
        ),
        st.tuples(
            st.just(["bench", "--scenarios", "scenario4", "--planners", "rrt-basic"]),
            st.just([]),
            st.lists(bench_flags, max_size=4),
        ),
        st.tuples(
            st.sampled_from([["replay"], ["report"], ["info"], ["reproduce"]]),
            st.lists(st.one_of(map_arg, number), max_size=2),
            st.lists(
                st.one_of(
                    _flag("--out", st.sampled_from([FILES["notdb"], "/proc/r"])),
                    _flag("--trials", number),
                    _flag("--robot-radius", number),
                    st.sampled_from([["--json"], ["--force"], ["--plot", "x.txt"]]),
                ),
                max_size=3,
            ),
        ),
        st.tuples(
            st.lists(st.text(max_size=8), min_size=1, max_size=3),
            st.just([]),
            st.just([]),
        ),
    )
)
def test_command_line_grammar(parts):
    head, positional, flags = parts
    argv = [*head, *positional, *(a for f in flags for a in f)]
    if argv[0] == "bench":
        argv += ["--db", str(Path(tempfile.mkdtemp(dir=ROOT)) / "b.db")]
        if not any(a.endswith("max_iterations") or "max_iterations=" in a for a in argv):
            argv += ["--set", "*.max_iterations=60"]
        if "--trials" not in argv:
            argv += ["--trials", "2"]
    if argv[0] == "reproduce" and "--out" not in argv:
        argv += ["--out", FILES["notdb"]]  # never the full experiment
    if argv[0] == "plan" and "--iterations" not in argv:
        argv += ["--iterations", "60"]
    check(_small(argv))


json_value = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        st.integers(min_value=-(2**70), max_value=2**70),
        st.floats(allow_nan=True, allow_infinity=True),
        st.text(max_size=5),
    ),
    lambda inner: st.one_of(
        st.lists(inner, max_size=5), st.dictionaries(st.text(max_size=4), inner, max_size=3)
    ),
    max_leaves=12,
)
good_point = st.tuples(st.integers(1, 39), st.integers(1, 39)).map(
    lambda p: [p[0] + 0.5, p[1] + 0.5]
)


@FUZZ
@given(
    st.one_of(
        st.fixed_dictionaries(
            {},
            optional={
                "map": st.one_of(st.just("white.png"), st.just("gap.png"), json_value),
                "start": st.one_of(good_point, json_value),
                "goal": st.one_of(good_point, json_value),
                "channels": st.one_of(
                    st.lists(st.lists(st.floats(0, 40), min_size=4, max_size=4), max_size=2),
                    json_value,
                ),
                "long_route_length": st.one_of(st.floats(1, 100), json_value),
                "short_route_length": json_value,
                "name": json_value,
                "description": json_value,
            },
        ).map(lambda d: json.dumps(d).encode()),
        json_value.map(lambda v: json.dumps(v).encode()),
        st.binary(max_size=40),
    ),
    st.sampled_from(["plan", "bench"]),
)
def test_scenario_files(content, command):
    folder = Path(tempfile.mkdtemp(dir=ROOT))
    for name in ("white.png", "gap.png"):
        (folder / name).symlink_to(FILES[name.split(".")[0]])
    f = folder / "s.json"
    f.write_bytes(content)
    if command == "plan":
        check(["plan", "--scenario", str(f), "--iterations", "40"])
    else:
        argv = ["bench", "--scenarios", str(f), "--planners", "rrt-basic", "--trials", "1"]
        argv += ["--workers", "1", "--db", str(folder / "b.db"), "--set", "*.max_iterations=40"]
        check(argv)


def test_the_fuzz_helpers_keep_runs_small():
    assert _clip("1e9", 60) == "60" and _clip("50", 60) == "50" and _clip("1e400", 60) == "1e400"
    assert _small(["--set", "*.cluster_size=500000"]) == ["--set", "*.cluster_size=60"]
    code, _, err = run(["plan", "--iterations", "10", "--set", "cluster_size=1000000"])
    assert code == 2 and "NCRRT_WORK_LIMIT" in err  # the lowered limits are in force


@pytest.fixture(scope="module", autouse=True)
def _cleanup():
    yield
    import shutil

    shutil.rmtree(ROOT, ignore_errors=True)
