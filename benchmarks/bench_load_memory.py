"""Peak memory of loading a map, per format, in bytes per cell.

Each case writes its map once (into a temporary folder), then loads it in a fresh Python
process that reports its resident set before the load and its peak during it (Linux:
/proc/self/status, the peak reset through /proc/self/clear_refs after the imports); the
difference, divided by the number of cells, is the cost of the load. The boolean
grid itself is 1 byte per cell, the decoded image 1 (grey), 2 (16-bit) or 4 (colour).

    PYTHONPATH=src python3 benchmarks/bench_load_memory.py            # 4000 x 4000
    PYTHONPATH=src python3 benchmarks/bench_load_memory.py --side 8000
    PYTHONPATH=src python3 benchmarks/bench_load_memory.py --bomb     # + 20000 x 20000 "1" PNG
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import textwrap
from pathlib import Path

import numpy as np
from PIL import Image

CHILD = textwrap.dedent(
    """
    import sys, time
    import numpy, PIL.Image, yaml, ncrrt
    from ncrrt.formats import load_map

    def status(key):
        with open("/proc/self/status") as f:
            return next(int(ln.split()[1]) * 1024 for ln in f if ln.startswith(key))

    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")  # the peak (VmHWM) starts again from the current resident set
    before = status("VmRSS:")
    t = time.perf_counter()
    m = load_map(sys.argv[1], max_pixels=10**10)
    t = time.perf_counter() - t
    print(before, status("VmHWM:"), m.rows * m.cols, t)
    """
)


def write_cases(folder: Path, side: int, bomb: bool) -> dict[str, Path]:
    rng = np.random.default_rng(0)
    grey = np.full((side, side), 254, np.uint8)
    grey[rng.random((side, side)) < 0.2] = 0
    grey[: side // 4] = 205  # a band of map_saver's unknown grey
    cases = {}
    Image.fromarray(grey).save(folder / "grey.png")
    cases["grey PNG (L)"] = folder / "grey.png"
    Image.fromarray(np.stack([grey, grey, grey], axis=2)).save(folder / "rgb.png")
    cases["colour PNG (RGB)"] = folder / "rgb.png"
    Image.fromarray(grey).save(folder / "ros.pgm")
    (folder / "ros.yaml").write_text("image: ros.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    cases["ROS YAML + PGM"] = folder / "ros.yaml"
    rows = np.where(grey == 0, ord("@"), ord(".")).astype(np.uint8)
    body = np.concatenate([rows, np.full((side, 1), 10, np.uint8)], axis=1).tobytes()
    head = f"type octile\nheight {side}\nwidth {side}\nmap\n".encode()
    (folder / "m.map").write_bytes(head + body)
    cases["MovingAI .map"] = folder / "m.map"
    if bomb:
        Image.new("1", (20000, 20000), 1).save(folder / "bomb.png")
        cases["20000 x 20000 PNG (1)"] = folder / "bomb.png"
    return cases


def measure(path: Path) -> tuple[float, float, float]:
    """(peak bytes added by the load, peak bytes of the process, seconds)."""
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(path)], capture_output=True, text=True, check=True
    ).stdout.split()
    before, after, cells, seconds = int(out[0]), int(out[1]), int(out[2]), float(out[3])
    return (after - before) / cells, after, seconds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--side", type=int, default=4000, help="maps are SIDE x SIDE cells")
    ap.add_argument("--bomb", action="store_true", help="also a 20000 x 20000 1-bit PNG")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        cases = write_cases(Path(tmp), args.side, args.bomb)
        print(f"{'map':24} {'bytes/cell':>10} {'peak RSS':>10} {'seconds':>8}")
        for name, path in cases.items():
            per_cell, peak, seconds = measure(path)
            print(f"{name:24} {per_cell:10.2f} {peak / 2**20:8.0f} MiB {seconds:8.2f}")


if __name__ == "__main__":
    main()
