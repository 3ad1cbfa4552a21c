"""Fuzzing the command line, scenario files and map files (issues 10 and 19).

For every generated command line the exit code is 0, 1, 2 or 3, and codes 2 and 3 print
exactly one line on stderr, never a traceback. Each example runs ``ncrrt.cli.main``
in-process; inputs that would be valid and slow (large budgets, many trials, worker
processes, pictures) are made small, and the memory and work limits are lowered, so the
whole file runs in seconds.

The map loaders are fuzzed on their own (no planning): mutated bytes of valid PGM (binary
and ASCII), PNG (with the chunks' CRCs fixed half the time, so the decoder is reached),
ROS YAML, MovingAI .map and .scen files. Each load either returns a map or raises
`InputError` / `EnvironmentProblem`, and takes less than `LOAD_SECONDS`.

``NCRRT_FUZZ_EXAMPLES`` sets the number of examples of each command-line test (default
120), ``NCRRT_FUZZ_LOADER_EXAMPLES`` that of each loader test (default 500);
``FUZZ_TIMES=1`` prints each command-line example's time, exit code and arguments (run
with -s).
"""

import contextlib
import io
import itertools
import json
import os
import signal
import struct
import sys
import tempfile
import time
import warnings
import zlib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

import ncrrt
from ncrrt.cli import main
from ncrrt.errors import EnvironmentProblem, InputError
from ncrrt.formats.movingai import read_scen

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
    files = {
        "white": str(ROOT / "white.png"),
        "gap": str(ROOT / "gap.png"),
        "notdb": str(ROOT / "notdb.db"),
        "folder": str(ROOT / "folder"),
    }
    # hostile map files (issue 19): a device, a FIFO, nested anchors, a bad PGM maxval
    if hasattr(os, "mkfifo"):
        os.mkfifo(ROOT / "fifo.png")
        (ROOT / "zero.map").symlink_to("/dev/zero")
        files.update(fifo=str(ROOT / "fifo.png"), zero=str(ROOT / "zero.map"))
    anchors = "".join(
        f"{c}: &{c} [" + ", ".join([f"*{p}"] * 9) + "]\n"
        for p, c in itertools.pairwise("abcdefghi")
    )
    (ROOT / "laughs.yaml").write_text(
        "a: &a [1, 2, 3, 4, 5, 6, 7, 8, 9]\n"
        + anchors
        + "image: gap.png\nresolution: 0.1\norigin: *i\n"
    )
    (ROOT / "maxval.pgm").write_bytes(b"P5\n3 3\n70000\n" + bytes(18))
    files.update(laughs=str(ROOT / "laughs.yaml"), maxval=str(ROOT / "maxval.pgm"))
    return files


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
    + [FILES[k] for k in ("fifo", "zero", "laughs", "maxval") if k in FILES]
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
    code, _, err = run(
        ["plan", "--planner", "ncrrt", "--iterations", "10", "--set", "cluster_size=1000000"]
    )
    assert code == 2 and "NCRRT_WORK_LIMIT" in err  # the lowered limits are in force


# ---------------------------------------------------------------- the map loaders
LOADER_EXAMPLES = int(os.environ.get("NCRRT_FUZZ_LOADER_EXAMPLES", "500"))
LOADER_FUZZ = settings(
    max_examples=LOADER_EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    derandomize=True,
)
#: Longest a load of a fuzzed file may take.
LOAD_SECONDS = 10
#: Pixel limit of the fuzzed loads: a mutated header promising a large image is refused
#: from the header, one within it is decoded (and found short) quickly.
LOADER_PIXELS = 20_000
LOADER_ROOT = ROOT / "loaders"
_COUNT = itertools.count()


def _seed_files() -> dict[str, list[bytes]]:
    """Valid files of each format, small, written here."""
    rng = np.random.default_rng(7)
    grey = rng.choice(np.array([0, 100, 205, 254, 255], np.uint8), size=(6, 8))
    out: dict[str, list[bytes]] = {}
    ascii_rows = "\n".join(" ".join(str(v) for v in row) for row in grey)
    out["pgm"] = [
        b"P5\n# a comment\n8 6\n255\n" + grey.tobytes(),
        f"P2\n8 6\n255\n{ascii_rows}\n".encode(),
        b"P5\n8 6\n65535\n" + (grey.astype(">u2") * 257).tobytes(),
    ]
    pngs = []
    for img in (
        Image.fromarray(grey),
        Image.fromarray(grey).convert("P"),
        Image.fromarray(np.stack([grey, grey, grey, grey], axis=2), "RGBA"),
        Image.fromarray(grey > 128),
    ):
        buf = io.BytesIO()
        img.save(buf, format="PNG")
        pngs.append(buf.getvalue())
    out["png"] = pngs
    out["yaml"] = [
        b"image: m.pgm\nresolution: 0.05\norigin: [-1.0, 2.5, 0.0]\nnegate: 0\n"
        b"occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n",
        b"image: m.png\nresolution: 5e-2\norigin: [0, 0, 0]\nmode: scale\nnegate: 1\n",
        b"a: &a [1, 2]\nb: &b [*a, *a]\nimage: m.pgm\nresolution: 1\norigin: [0, 0]\n",
    ]
    rows = "\n".join("".join(".@T"[int(v) % 3] for v in row) for row in grey)
    out["map"] = [
        f"type octile\nheight 6\nwidth 8\nmap\n{rows}\n".encode(),
        f"height 6\r\nwidth 8\r\n{rows}".replace("\n", "\r\n").encode(),
        f"type octile\nheight 6\nwidth 8\nfree _\nobstacle #\nmap\n{rows}\n".encode(),
    ]
    queries = [(b, *(int(v) for v in rng.integers(0, 6, 4)), rng.random() * 9) for b in range(12)]
    out["scen"] = [
        (
            "version 1\n"
            + "".join(
                f"{b}\tm.map\t8\t6\t{x}\t{y}\t{u}\t{v}\t{d:.5f}\n" for b, x, y, u, v, d in queries
            )
        ).encode(),
        (
            "version 1.0\n"
            + "".join(f"{b} m.map 8 6 {x} {y} {u} {v} {d:.2f}\r\n" for b, x, y, u, v, d in queries)
        ).encode(),
    ]
    LOADER_ROOT.mkdir(parents=True, exist_ok=True)
    (LOADER_ROOT / "m.pgm").write_bytes(out["pgm"][0])  # the image the YAML files name
    (LOADER_ROOT / "m.png").write_bytes(out["png"][2])
    return out


SEEDS = _seed_files()
TOKENS = {
    "pgm": [b"0", b"1", b"65535", b"65536", b"70000", b"-1", b"x", b"#", b" ", b"\n", b"9999"],
    "png": [b"\x00", b"\xff", b"\xff\xff\xff\xff", b"IDAT", b"IEND", b"PLTE", b"tRNS"],
    "yaml": [
        b"*a",
        b"&a ",
        b"[",
        b"]",
        b"{",
        b"}",
        b"- ",
        b": ",
        b"'",
        b'"',
        b"!!binary ",
        b"5e-2",
        b"1e400",
        b".nan",
        b"\x00",
        b"\xff",
        b"\t",
        b"<<: *a\n",
        b"? ",
    ],
    "map": [
        b"@",
        b".",
        b"map\n",
        b"height 100000\n",
        b"width 0\n",
        b"\r",
        b"\x00",
        b" ",
        b"\n",
        b"free @\n",
        b"obstacle .\n",
        b"type\n",
    ],
    "scen": [b"\t", b"-1", b"1e400", b"nan", b"version 1\n", b"99999999", b" ", b"\n", b"x"],
}


def _fix_png_crcs(data: bytes) -> bytes:
    """`data` with every whole chunk's CRC recomputed, so a mutation reaches the decoder."""
    out = bytearray(data)
    pos = 8
    while pos + 12 <= len(out):
        (n,) = struct.unpack(">I", out[pos : pos + 4])
        end = pos + 8 + n
        if end + 4 > len(out):
            break
        out[end : end + 4] = struct.pack(">I", zlib.crc32(out[pos + 4 : end]) & 0xFFFFFFFF)
        pos = end + 4
    return bytes(out)


OPS = ("set", "token", "delete", "truncate", "repeat")


def _edit(code: int) -> tuple[str, float, int]:
    """(operation, where as a fraction of the length, argument) from one integer, so a
    case is a short list of integers (cheap to draw, and it shrinks toward small edits)."""
    return OPS[code % 5], ((code // 5) % 4096) / 4095, (code // 20480) % 256


def _mutate(data: bytes, edits, tokens: list[bytes]) -> bytes:
    b = bytearray(data)
    for op, where, arg in edits:
        i = int(where * len(b)) if b else 0
        if op == "set" and b:
            b[min(i, len(b) - 1)] = arg % 256
        elif op == "token":
            b[i:i] = tokens[arg % len(tokens)]
        elif op == "delete":
            del b[i : i + 1 + arg % 16]
        elif op == "truncate":
            del b[i:]
        elif op == "repeat":  # a slice repeated: long lines, many rows, big numbers
            b[i:i] = bytes(b[i : i + 1 + arg % 8]) * (1 + arg % 50)
    return bytes(b)


edits = st.lists(st.integers(0, 5 * 4096 * 256 - 1).map(_edit), min_size=1, max_size=6)


@contextlib.contextmanager
def _time_limit(seconds: float):
    """A TimeoutError in this thread after `seconds` (a load that hangs fails the test)."""

    def fire(signum, frame):
        raise TimeoutError(f"a load took more than {seconds} s")

    old = signal.signal(signal.SIGALRM, fire)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def load_fuzzed(kind: str, data: bytes) -> None:
    """Load `data` as a `kind` file; fail unless it loads or is refused as bad input."""
    suffix = {"pgm": ".pgm", "png": ".png", "yaml": ".yaml", "map": ".map", "scen": ".scen"}
    path = LOADER_ROOT / f"fuzzed{next(_COUNT)}{suffix[kind]}"  # a new file: truncating
    path.write_bytes(data)  # one in place is slow on some file systems (ext4: a flush)
    t = time.perf_counter()
    try:
        with _time_limit(LOAD_SECONDS), warnings.catch_warnings():
            warnings.simplefilter("ignore")  # MidGreyWarning, Pillow's own
            if kind == "scen":
                read_scen(path)
            else:
                m = ncrrt.load_map(path, max_pixels=LOADER_PIXELS)
                assert m.blocked.dtype == np.bool_ and m.blocked.size <= LOADER_PIXELS
    except (InputError, EnvironmentProblem) as e:
        msg = str(e)
        assert msg and "\n" not in msg and len(msg) < 1000, (kind, data, msg)
    except Exception as e:
        raise AssertionError(f"{kind} {data!r}: {type(e).__name__}: {e}") from e
    finally:
        path.unlink()
    assert time.perf_counter() - t < LOAD_SECONDS, (kind, data)


def _fuzz_case(kind: str):
    seeds = SEEDS[kind]
    return st.tuples(st.integers(0, len(seeds) - 1), edits, st.booleans())


@pytest.mark.parametrize("kind", sorted(SEEDS))
def test_seed_files_load(kind):
    for data in SEEDS[kind]:
        path = LOADER_ROOT / f"seed.{kind}"
        path.write_bytes(data)
        if kind == "scen":
            assert len(read_scen(path)) >= 1
        else:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                assert ncrrt.load_map(path).blocked.shape == (6, 8), data


def _loader_test(kind: str):
    @LOADER_FUZZ
    @given(_fuzz_case(kind))
    def test(case):
        which, changes, fix_crc = case
        data = _mutate(SEEDS[kind][which], changes, TOKENS[kind])
        if kind == "png" and fix_crc:
            data = _fix_png_crcs(data)
        load_fuzzed(kind, data)

    test.__name__ = f"test_fuzzed_{kind}_files_load_or_are_bad_input"
    return test


test_fuzzed_pgm_files_load_or_are_bad_input = _loader_test("pgm")
test_fuzzed_png_files_load_or_are_bad_input = _loader_test("png")
test_fuzzed_yaml_files_load_or_are_bad_input = _loader_test("yaml")
test_fuzzed_map_files_load_or_are_bad_input = _loader_test("map")
test_fuzzed_scen_files_load_or_are_bad_input = _loader_test("scen")


def test_the_loader_fuzz_can_fail(monkeypatch):
    import ncrrt.formats.image as fimage

    def broken(*a, **k):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(fimage, "load_image", broken)
    with pytest.raises(AssertionError, match="ZeroDivisionError"):
        load_fuzzed("pgm", SEEDS["pgm"][0])
    with pytest.raises(TimeoutError), _time_limit(0.05):
        time.sleep(1)
    assert _mutate(b"abcdef", [("truncate", 0.5, 0)], []) == b"abc"
    png = SEEDS["png"][0]
    broken_crc = png[:-1] + bytes([png[-1] ^ 1])
    assert broken_crc != png and _fix_png_crcs(broken_crc) == png


@pytest.fixture(scope="module", autouse=True)
def _cleanup():
    yield
    import shutil

    shutil.rmtree(ROOT, ignore_errors=True)
