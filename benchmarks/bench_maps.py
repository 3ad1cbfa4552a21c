"""Real-map benchmarks: loading a large ROS map with inflation, and how often the
suggested defaults (`GridMap.suggested_params`) succeed within K = 5000 iterations.

    python benchmarks/bench_maps.py            # both parts (a few minutes on 2 cores)
    python benchmarks/bench_maps.py --load     # only the 4000 x 4000 load timing
    python benchmarks/bench_maps.py --queries 20

Every map is made here from a seed: a 4000 x 4000 map_saver-style ROS map (walls,
rooms, unknown outside), small MovingAI-style grids (random blocks as the MAPF
random-32-32 maps, rooms, a perfect maze), a warehouse grid of shelves, and a ROS office
in metres with a robot radius. Queries are random pairs of cell centres in the largest
free component (4-connected), from a seed.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image
from scipy import ndimage

import ncrrt

K = 5000
PLANNERS = ("rrt-basic", "rrt-goal-bias", "ncrrt")


# ---------------------------------------------------------------- maps
def ros_image(h: int, w: int, rng, room: int = 100, door: int = 20) -> np.ndarray:
    """A map_saver-style grey image: unknown (205) outside, free (254) inside, walls (0)
    on a grid of `room`-pixel rooms with a `door`-pixel door in every wall, and scattered
    furniture. At 0.05 m a pixel: 5 m rooms, 1 m doors."""
    img = np.full((h, w), 205, np.uint8)
    m = max(4, h // 40)
    img[m:-m, m:-m] = 254
    for y in range(m, h - m, room):
        img[y : y + 2, m:-m] = 0
        for x in range(m + room // 2 - door // 2, w - m, room):
            img[y : y + 2, x : x + door] = 254  # a door in every room's wall
    for x in range(m, w - m, room):
        img[m:-m, x : x + 2] = 0
        for y in range(m + room // 2 - door // 2, h - m, room):
            img[y : y + door, x : x + 2] = 254
    for _ in range((h * w) // 20000):
        y, x = rng.integers(m, h - m - 10), rng.integers(m, w - m - 10)
        img[y : y + rng.integers(2, 10), x : x + rng.integers(2, 10)] = 0
    img[:m] = img[-m:] = 0
    img[:, :m] = img[:, -m:] = 0
    return img


def write_ros(folder: Path, img: np.ndarray, res: float, name: str) -> Path:
    Image.fromarray(img).save(folder / f"{name}.pgm")
    y = folder / f"{name}.yaml"
    y.write_text(
        f"image: {name}.pgm\nresolution: {res}\norigin: [-1.5, -2.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return y


def write_movingai(folder: Path, blocked: np.ndarray, name: str) -> Path:
    rows = ["".join("@" if v else "." for v in r) for r in blocked]
    p = folder / f"{name}.map"
    p.write_text(f"type octile\nheight {len(rows)}\nwidth {len(rows[0])}\nmap\n" + "\n".join(rows))
    return p


def random_grid(n: int, density: float, rng) -> np.ndarray:
    return rng.random((n, n)) < density


def rooms_grid(n: int, room: int, rng) -> np.ndarray:
    """Rooms of `room` cells with one-cell walls and a random door in each wall."""
    b = np.zeros((n, n), bool)
    for k in range(room, n, room + 1):
        b[k, :] = True
        b[:, k] = True
    for k in range(room, n, room + 1):
        for s in range(0, n, room + 1):
            d = min(n - 1, s + int(rng.integers(0, room)))
            b[k, d] = False
            b[d, k] = False
    return b


def maze_grid(rooms: int, width: int, rng) -> np.ndarray:
    """A perfect maze (random depth-first search), corridors `width` wide."""
    size = rooms * (width + 1) + 1
    b = np.ones((size, size), bool)
    seen = np.zeros((rooms, rooms), bool)

    def corner(i, j):
        return 1 + i * (width + 1), 1 + j * (width + 1)

    stack = [(0, 0)]
    seen[0, 0] = True
    b[1 : 1 + width, 1 : 1 + width] = False
    while stack:
        i, j = stack[-1]
        nb = [
            (i + a, j + c)
            for a, c in ((0, 1), (1, 0), (0, -1), (-1, 0))
            if 0 <= i + a < rooms and 0 <= j + c < rooms and not seen[i + a, j + c]
        ]
        if not nb:
            stack.pop()
            continue
        ni, nj = nb[rng.integers(len(nb))]
        seen[ni, nj] = True
        (y0, x0), (y1, x1) = corner(i, j), corner(ni, nj)
        b[min(y0, y1) : max(y0, y1) + width, min(x0, x1) : max(x0, x1) + width] = False
        stack.append((ni, nj))
    return b


def warehouse_grid(h: int, w: int) -> np.ndarray:
    """Shelf rows 4 cells deep and 200 long, aisles 12 wide between them, cross aisles
    40 wide between the blocks of rows."""
    b = np.zeros((h, w), bool)
    b[0, :] = b[-1, :] = b[:, 0] = b[:, -1] = True
    for y in range(40, h - 40, 16):
        for x in range(40, w - 240, 240):
            b[y : y + 4, x : x + 200] = True
    return b


def queries(m: ncrrt.GridMap, n: int, rng):
    labels, _ = ndimage.label(~m.blocked)
    big = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    cells = np.argwhere(labels == big)
    out = []
    for _ in range(n):
        (r0, c0), (r1, c1) = cells[rng.choice(len(cells), 2, replace=False)]
        out.append((m.cell_center(c0, r0), m.cell_center(c1, r1)))
    return out


# ---------------------------------------------------------------- the two measurements
FIRST_LOAD = """
import time, ncrrt
t = time.perf_counter()
ncrrt.load_map({path!r}, robot_radius=0.2)
print(time.perf_counter() - t)
"""


def bench_load(folder: Path, repeats: int = 5) -> None:
    rng = np.random.default_rng(0)
    y = write_ros(folder, ros_image(4000, 4000, rng), 0.05, "big")
    first = []
    for _ in range(3):  # the first load in a fresh process (imports not counted)
        out = subprocess.run(
            [sys.executable, "-c", FIRST_LOAD.format(path=str(y))],
            capture_output=True,
            text=True,
            check=True,
        )
        first.append(float(out.stdout.strip()))
    print(
        f"4000 x 4000 ROS map (0.05 m), robot_radius 0.2 m, first load in a fresh process: "
        f"median {statistics.median(first):.3f} s over {len(first)} processes"
    )
    for r in (0.0, 0.2, 0.5):
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            m = ncrrt.load_map(y, robot_radius=r)
            times.append(time.perf_counter() - t)
        print(
            f"4000 x 4000 ROS map (0.05 m), robot_radius {r} m ({r / 0.05:.0f} cells): "
            f"median {statistics.median(times):.3f} s over {repeats} loads "
            f"(min {min(times):.3f}); free {m.free_fraction:.3f}"
        )


def bench_success(folder: Path, n_queries: int, planners=PLANNERS) -> None:
    rng = np.random.default_rng(1)
    maps = {
        "random-32-32-10 (.map)": ncrrt.load_map(
            write_movingai(folder, random_grid(32, 0.10, rng), "r10")
        ),
        "random-32-32-20 (.map)": ncrrt.load_map(
            write_movingai(folder, random_grid(32, 0.20, rng), "r20")
        ),
        "room-64-64-8 (.map)": ncrrt.load_map(
            write_movingai(folder, rooms_grid(64, 8, rng), "room")
        ),
        "maze-32-32-2 (.map)": ncrrt.load_map(write_movingai(folder, maze_grid(10, 2, rng), "mz")),
        "warehouse-1674-1006 (.map)": ncrrt.load_map(
            write_movingai(folder, warehouse_grid(1006, 1674), "wh")
        ),
        "office 20 x 15 m, r 0.2 m (.yaml)": ncrrt.load_map(
            write_ros(folder, ros_image(300, 400, rng), 0.05, "office"), robot_radius=0.2
        ),
    }
    print(f"\nsuccess within K = {K} with the suggested step and radius ({n_queries} queries)")
    print("| map | cells | suggested | planner | success | median iterations | median ms |")
    print("|---|---|---|---|---|---|---|")
    for name, m in maps.items():
        qs = queries(m, n_queries, np.random.default_rng(2))
        sug = m.suggested_params()
        for planner in planners:
            runs = [
                ncrrt.plan(
                    m,
                    s,
                    g,
                    planner=planner,
                    seed=i,
                    max_iterations=K,
                    **m.suggested_params(planner),
                )
                for i, (s, g) in enumerate(qs)
            ]
            ok = sum(r.success for r in runs)
            its = statistics.median(r.iterations for r in runs)
            ms = 1000 * statistics.median(r.time_s for r in runs)
            print(
                f"| {name} | {m.cols} x {m.rows} | step {sug['step']:g} | {planner} | "
                f"{100 * ok / len(runs):.0f}% | {its:.0f} | {ms:.2f} |"
            )
        base = [
            ncrrt.plan(m, s, g, planner="rrt-basic", seed=i, step=20).success
            for i, (s, g) in enumerate(qs)
        ]
        print(
            f"| {name} | | paper: step 20, K 1500 | rrt-basic | "
            f"{100 * sum(base) / len(base):.0f}% | | |"
        )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--load", action="store_true", help="only the load timing")
    ap.add_argument("--queries", type=int, default=50, help="queries per map (default 50)")
    ap.add_argument("--planners", default=",".join(PLANNERS), help="comma-separated planners")
    ap.add_argument("--no-load", action="store_true", help="skip the load timing")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as d:
        folder = Path(d)
        if not args.no_load:
            bench_load(folder)
        if not args.load:
            bench_success(folder, args.queries, args.planners.split(","))
    return 0


if __name__ == "__main__":
    sys.exit(main())
