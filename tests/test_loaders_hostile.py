"""Hostile and damaged map files (issue 19): each is refused with one line (exit 2 from the
command line, `InputError` in Python) within seconds and without growing memory.

Cases that could hang (a device or FIFO named as a map, a "billion laughs" YAML) run the
command line in a subprocess with a timeout (one process for a group of cases, each
timed). Every file is written here, small.
"""

import itertools
import os
import struct
import subprocess
import sys
import textwrap
import time
import zlib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import ncrrt
from ncrrt import limits
from ncrrt.cli import main
from ncrrt.formats.movingai import read_scen

SRC = str(Path(ncrrt.__file__).resolve().parent.parent)
CHILD_ENV = {**os.environ, "PYTHONPATH": SRC}


CLI_RUNS = textwrap.dedent(
    """
    import contextlib, io, json, sys, time
    from ncrrt.cli import main

    for args in json.loads(sys.argv[1]):
        err = io.StringIO()
        t = time.perf_counter()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            code = main(args)
        print(json.dumps([code, err.getvalue(), time.perf_counter() - t]), flush=True)
    """
)


def cli_children(runs: list[list[str]], timeout: float) -> list[tuple[int, str, float]]:
    """(exit code, stderr, seconds) of ``ncrrt ARGS`` for each ARGS of `runs`, one after
    the other in one fresh process (which must finish within `timeout`)."""
    import json

    p = subprocess.run(
        [sys.executable, "-c", CLI_RUNS, json.dumps(runs)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=CHILD_ENV,
    )
    assert p.returncode == 0, p.stderr
    return [tuple(json.loads(line)) for line in p.stdout.splitlines()]


def one_line(err: str) -> bool:
    return err.count("\n") == 1 and "Traceback" not in err


# ---------------------------------------------------------------- ROS YAML: billion laughs
def laughs(levels: int = 9) -> str:
    """Anchors &a .. &i, each a list of nine of the one before: 9**9 strings if expanded."""
    names = "abcdefghijklmnopqrstuvwxyz"[:levels]
    lines = [f"{names[0]}: &{names[0]} [" + ", ".join(['"lol"'] * 9) + "]"]
    for prev, cur in itertools.pairwise(names):
        lines.append(f"{cur}: &{cur} [" + ", ".join([f"*{prev}"] * 9) + "]")
    return "\n".join(lines) + "\n"


ROS_KEYS = {
    "image": "m.pgm",
    "resolution": "0.1",
    "origin": "[0, 0, 0]",
    "mode": "trinary",
    "negate": "0",
    "free_thresh": "0.196",
    "occupied_thresh": "0.65",
}


def test_billion_laughs_in_a_used_key_is_one_short_line(tmp_path):
    Image.fromarray(np.full((3, 3), 254, np.uint8)).save(tmp_path / "m.pgm")
    runs = []
    for key in sorted(ROS_KEYS):
        body = "".join(f"{k}: {'*i' if k == key else v}\n" for k, v in ROS_KEYS.items())
        (tmp_path / f"{key}.yaml").write_text(laughs() + body)
        runs.append(["info", str(tmp_path / f"{key}.yaml")])
    results = cli_children(runs, timeout=60)
    assert len(results) == len(ROS_KEYS)
    for key, (code, err, seconds) in zip(sorted(ROS_KEYS), results, strict=True):
        assert code == 2 and one_line(err), (key, err)
        assert key in err and len(err) < len(str(tmp_path)) + 300 and seconds < 10, (key, err)


@pytest.mark.parametrize(
    "text",
    [
        "image: " + "[" * 5000 + "]" * 5000 + "\n",  # refused before parsing
        "image: " + "{a: " * 3000 + "}" * 3000 + "\n",
        "image:\n" + "- " * 5000 + "x\n",  # block sequences: the parser's recursion
    ],
    ids=["lists", "mappings", "block-sequences"],
)
def test_deeply_nested_yaml_is_refused(tmp_path, text):
    (tmp_path / "x.yaml").write_text(text)
    t = time.perf_counter()
    with pytest.raises(ncrrt.InputError, match="nested too deeply"):
        ncrrt.load_map(tmp_path / "x.yaml")
    assert time.perf_counter() - t < 10


def test_the_largest_yaml_allowed_is_parsed_in_seconds(tmp_path):
    # short items are the slowest to parse per byte (pure-Python PyYAML): the size cap
    # keeps the worst file under the cap within a few seconds. The work is counted, not
    # timed (a loaded machine took 14.5 s wall for 1.2 CPU-s): the load makes 3.8 million
    # Python calls (PyYAML 6), linear in the file's size; 8 million: about 2.5 CPU-s here
    import sys

    Image.fromarray(np.full((3, 3), 254, np.uint8)).save(tmp_path / "m.pgm")
    head = "image: m.pgm\nresolution: 1\norigin: [0, 0]\nx: ["
    n = (limits.MAX_YAML_BYTES - len(head) - 3) // 2
    (tmp_path / "x.yaml").write_text(head + "1," * n + "1]\n")
    assert (tmp_path / "x.yaml").stat().st_size <= limits.MAX_YAML_BYTES
    calls = 0

    def count(frame, event, arg):
        nonlocal calls
        calls += event == "call"

    sys.setprofile(count)
    try:
        m = ncrrt.load_map(tmp_path / "x.yaml")
    finally:
        sys.setprofile(None)
    assert m.blocked.shape == (3, 3)
    assert calls < 8_000_000, calls


def test_long_values_in_map_and_scen_files_are_shown_short(tmp_path):
    long = "x" * 1_000_000
    cases = [
        ("a.scen", f"version 1\n0\ta.map\t6\t4\t0\t0\t5\t{long}\t1\n", "must be numbers"),
        ("b.scen", f"version {long}\n", "is not 1 or 1.0"),
        ("a.map", f"height {long}\nwidth 3\nmap\n...\n", "must be a positive integer"),
        ("b.map", f"height 1\nwidth 3\nfree x\n{long} y\n", "not a MovingAI header"),
    ]
    for name, text, message in cases:
        path = tmp_path / name
        path.write_text(text)
        with pytest.raises(ncrrt.InputError, match=message) as e:
            read_scen(path) if name.endswith(".scen") else ncrrt.load_map(path)
        assert len(str(e.value)) < len(str(tmp_path)) + 200, str(e.value)[:300]


# ---------------------------------------------------------------- not regular files
@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_devices_and_fifos_named_as_maps_are_refused_at_once(tmp_path):
    names = ["z.map", "z.yaml", "z.png", "z.pgm"]
    for n in names:
        (tmp_path / n).symlink_to("/dev/zero")
        os.mkfifo(tmp_path / f"f{n}")
    Image.fromarray(np.full((3, 3), 254, np.uint8)).save(tmp_path / "m.pgm")
    for img in ("z.pgm", "fz.pgm"):  # a ROS map whose image is a device or a FIFO
        (tmp_path / f"r{img}.yaml").write_text(f"image: {img}\nresolution: 1\norigin: [0, 0]\n")
    (tmp_path / "a.map").write_text("height 1\nwidth 1\nmap\n.\n")
    os.mkfifo(tmp_path / "f.scen")
    (tmp_path / "z.scen").symlink_to("/dev/zero")
    dev, fifo = "a character device", "a FIFO (named pipe)"
    cases = [(["info", str(tmp_path / n)], dev) for n in names]
    cases += [(["info", str(tmp_path / f"f{n}")], fifo) for n in names]
    cases += [(["info", str(tmp_path / "rz.pgm.yaml")], dev)]
    cases += [(["info", str(tmp_path / "rfz.pgm.yaml")], fifo)]
    for scen, kind in (("f.scen", fifo), ("z.scen", dev)):
        args = ["plan", str(tmp_path / "a.map"), "--scen", str(tmp_path / scen), "--query", "0"]
        cases.append((args, kind))
    results = cli_children([args for args, _ in cases], timeout=60)
    assert len(results) == len(cases)
    for (args, kind), (code, err, seconds) in zip(cases, results, strict=True):
        assert code == 2 and one_line(err), (args, err)
        assert f"is {kind}, not a regular file" in err and seconds < 10, (args, seconds, err)


def test_oversized_files_are_refused_before_reading(tmp_path):
    for name, size in [
        ("big.yaml", limits.MAX_YAML_BYTES + 1),
        ("big.scen", limits.MAX_SCEN_BYTES + 1),
        ("big.map", limits.map_file_bytes(100) + 1),
        ("big.png", limits.image_file_bytes(100) + 1),
    ]:
        with open(tmp_path / name, "wb") as f:
            f.truncate(size)  # sparse: no disk is written and nothing must be read
        with pytest.raises(ncrrt.InputError, match="over the limit of"):
            if name.endswith(".scen"):
                read_scen(tmp_path / name)
            else:
                ncrrt.load_map(tmp_path / name, max_pixels=100)


def test_missing_folder_and_unreadable_paths(tmp_path):
    (tmp_path / "d.map").mkdir()
    (tmp_path / "d.yaml").mkdir()
    for name in ("d.map", "d.yaml"):
        with pytest.raises(ncrrt.InputError, match="is a folder"):
            ncrrt.load_map(tmp_path / name)
    (tmp_path / "dangling.png").symlink_to(tmp_path / "nowhere.png")
    with pytest.raises(ncrrt.InputError, match="not found"):
        ncrrt.load_map(tmp_path / "dangling.png")
    with pytest.raises(ncrrt.InputError, match="not found"):
        read_scen(tmp_path / "none.scen")
    for bad in ("a\0.png", "x" * 5000 + ".map", "x" * 5000 + ".png"):
        with pytest.raises(ncrrt.InputError, match=r"not a valid path|File name too long"):
            ncrrt.load_map(tmp_path / bad)
    # a ROS map naming an image by a path the system refuses
    for image in ('"m\\0.pgm"', "x" * 5000 + ".pgm"):
        (tmp_path / "r.yaml").write_text(f"image: {image}\nresolution: 1\norigin: [0, 0]\n")
        with pytest.raises(ncrrt.InputError, match=r"not a valid path|File name too long"):
            ncrrt.load_map(tmp_path / "r.yaml")


# ---------------------------------------------------------------- damaged images
PGMS = {
    "maxval0.pgm": (b"P5\n3 3\n0\n" + bytes(9), "maxval"),
    "maxval70000.pgm": (b"P5\n3 3\n70000\n" + bytes(18), "maxval"),
    "ascii_token.pgm": (b"P2\n3 3\n255\n1 2 x 4 5 6 7 8 9\n", "as PPM"),
    "ascii_short.pgm": (b"P2\n3 3\n255\n1 2 3\n", "as PPM"),
    "truncated.pgm": (b"P5\n30 30\n255\n" + bytes(10), "truncated"),
    "no_size.pgm": (b"P5\n", "cannot read map image|not an image"),
    "zero_size.pgm": (b"P5\n0 3\n255\n", "cannot read map image|not an image|empty"),
}


@pytest.mark.parametrize("name", sorted(PGMS))
def test_damaged_pgm_is_bad_input(tmp_path, capsys, name):
    data, message = PGMS[name]
    (tmp_path / name).write_bytes(data)
    with pytest.raises(ncrrt.InputError, match=message):
        ncrrt.load_map(tmp_path / name)
    assert main(["info", str(tmp_path / name)]) == 2
    err = capsys.readouterr().err
    assert one_line(err) and name in err, err


def png(width: int, height: int, mode_bytes: bytes = b"\x08\x00", idat: bytes = b"") -> bytes:
    """A PNG with the given header (bit depth, colour type) and IDAT data (none: a file
    whose header promises pixels it does not hold)."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = zlib.crc32(kind + data) & 0xFFFFFFFF
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)

    ihdr = struct.pack(">II", width, height) + mode_bytes + b"\x00\x00\x00"
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")


def test_bomb_header_is_refused_before_decoding(tmp_path, monkeypatch):
    # a 100000 x 100000 PNG header and no pixels: refused from the header, at no cost
    # (Pillow's decoding is made to fail: a refusal after it would name that failure)
    from PIL import ImageFile

    (tmp_path / "bomb.png").write_bytes(png(100_000, 100_000, idat=zlib.compress(b"")))
    with monkeypatch.context() as mp:

        def no_decoding(self):
            raise OSError("the pixels were decoded")

        mp.setattr(ImageFile.ImageFile, "load", no_decoding)
        with pytest.raises(ncrrt.InputError, match="over the limit of 100,000,000"):
            ncrrt.load_map(tmp_path / "bomb.png")
        with pytest.raises(ncrrt.InputError, match="over the limit of 99,999"):
            ncrrt.load_map(tmp_path / "bomb.png", max_pixels=99_999)
    # within the limit, a header that promises more than the file holds is damaged
    (tmp_path / "short.png").write_bytes(png(300, 300))
    with pytest.raises(ncrrt.InputError, match="cannot read map image"):
        ncrrt.load_map(tmp_path / "short.png")


def test_unconvertible_and_non_finite_images_are_bad_input(tmp_path):
    Image.fromarray(np.array([[0.5, np.nan]], np.float32)).save(tmp_path / "nan.tiff")
    with pytest.raises(ncrrt.InputError, match="not finite"):
        ncrrt.load_map(tmp_path / "nan.tiff")
    Image.new("CMYK", (3, 2)).save(tmp_path / "c.tiff")
    m = ncrrt.load_map(tmp_path / "c.tiff")  # a mode Pillow converts: read as grey
    assert m.blocked.shape == (2, 3)


# ---------------------------------------------------------------- memory
MEMORY_CHILD = textwrap.dedent(
    """
    import sys
    import ncrrt

    def status(key):
        with open("/proc/self/status") as f:
            return next(int(ln.split()[1]) * 1024 for ln in f if ln.startswith(key))

    ncrrt.load_map(sys.argv[2])  # a small map of the same kind: the imports are done
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")
    before = status("VmRSS:")
    m = ncrrt.load_map(sys.argv[1])
    print((status("VmHWM:") - before) / (m.rows * m.cols))
    """
)


def write_kind(folder: Path, kind: str, grey: np.ndarray, name: str) -> Path:
    """`grey` (0 = obstacle) saved as a map of `kind`: an L or RGB PNG, a ROS map, a .map."""
    h, w = grey.shape
    if kind == "map":
        rows = np.where(grey == 0, ord("@"), ord(".")).astype(np.uint8)
        text = np.concatenate([rows, np.full((h, 1), 10, np.uint8)], axis=1).tobytes()
        (folder / f"{name}.map").write_bytes(f"height {h}\nwidth {w}\nmap\n".encode() + text)
        return folder / f"{name}.map"
    if kind == "ros":
        Image.fromarray(grey).save(folder / f"{name}.pgm")
        text = f"image: {name}.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"
        (folder / f"{name}.yaml").write_text(text)
        return folder / f"{name}.yaml"
    Image.fromarray(grey).convert(kind).save(folder / f"{name}.png")
    return folder / f"{name}.png"


@pytest.mark.skipif(not Path("/proc/self/clear_refs").exists(), reason="Linux /proc")
@pytest.mark.parametrize("kind,most", [("L", 3.0), ("RGB", 6.5), ("ros", 3.0), ("map", 3.5)])
def test_a_load_peaks_near_the_image_plus_the_grid(tmp_path, kind, most):
    # 2000 x 2000 cells: 4 MB a byte per cell; the old loaders took 11 (L) and 14 (RGB)
    rng = np.random.default_rng(0)
    grey = np.where(rng.random((2000, 2000)) < 0.3, 0, 254).astype(np.uint8)
    paths = [write_kind(tmp_path, kind, grey, "m"), write_kind(tmp_path, kind, grey[:5], "s")]
    p = subprocess.run(
        [sys.executable, "-c", MEMORY_CHILD, *map(str, paths)],
        capture_output=True,
        text=True,
        timeout=60,
        env=CHILD_ENV,
    )
    assert p.returncode == 0, p.stderr
    assert float(p.stdout) < most, (kind, p.stdout)
