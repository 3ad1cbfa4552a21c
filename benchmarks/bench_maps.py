"""Real-map benchmarks: loading a large ROS map with inflation, and how often the
defaults succeed within K = 5000 iterations.

    python benchmarks/bench_maps.py            # both parts (several minutes on 2 cores)
    python benchmarks/bench_maps.py --load     # only the 4000 x 4000 load timing
    python benchmarks/bench_maps.py --no-load --queries 50 --planners ncrrt,rrt-basic
    python benchmarks/bench_maps.py --no-load --maps held-out --planners ""
    python benchmarks/bench_maps.py --no-load --maps fresh --planners rrt-connect

"The defaults" is `ncrrt.plan(map, start, goal, seed=i, max_iterations=5000)` with
nothing else: the planner `ncrrt.defaults.default_planner` picks and the map's
`GridMap.suggested_params`. Each planner of --planners runs beside it with the map's
suggested step and radius. Success is given with its 95% Wilson interval.

Every map is made here from a seed, in three sets. `tuning_maps`, the first: small
MovingAI-style grids (random blocks as the MAPF random-32-32 maps, rooms, a perfect
maze), a warehouse grid of shelves, and a ROS office in metres with a robot radius; the
defaults were first chosen on it. `held_out_maps`, the second: other seeds, sizes,
corridor and door widths, densities, resolutions and robot radii, and
scripts/make_real_map_demos.py's demo maps (its rooms .map is queried by its own .scen).
It was held out at first but has been looked at since, so both sets are tuning maps
now: benchmarks/bench_map_defaults.py chose the default planner on the 18 maps of the
two. `fresh_maps`, the third, was drawn before that choice and run once after it
(`--maps fresh`). Random queries are pairs of cell centres in the largest free
component (4-connected), from a seed. The 4000 x 4000 map_saver-style ROS map (walls,
rooms, unknown outside) is for the load timing.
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
from ncrrt.formats.movingai import read_scen
from ncrrt.stats import wilson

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


def warehouse_grid(
    h: int, w: int, shelf: int = 4, aisle: int = 12, length: int = 200
) -> np.ndarray:
    """Shelf rows `shelf` cells deep and `length` long, aisles `aisle` wide between them,
    cross aisles 40 wide between the blocks of rows."""
    b = np.zeros((h, w), bool)
    b[0, :] = b[-1, :] = b[:, 0] = b[:, -1] = True
    for y in range(40, h - 40, shelf + aisle):
        for x in range(40, w - length - 40, length + 40):
            b[y : y + shelf, x : x + length] = True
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


def tuning_maps(folder: Path) -> dict:
    """The first map set, the one the defaults were first chosen on (`ncrrt.defaults`):
    name -> map."""
    rng = np.random.default_rng(1)
    return {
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


def held_out_maps(folder: Path) -> dict:
    """The second map set: other seeds, sizes, corridor and door widths, densities,
    resolutions and robot radii, and the demo maps of scripts/make_real_map_demos.py (the
    rooms .map with its own .scen queries), as name -> map or (map, queries). Held out at
    first, looked at since: a tuning set for benchmarks/bench_map_defaults.py."""
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "scripts"))
    import make_real_map_demos as demos

    rng = np.random.default_rng(3)
    mai = {
        "random-64-64-15": random_grid(64, 0.15, rng),
        "random-64-64-25": random_grid(64, 0.25, rng),
        "room-48-48-5": rooms_grid(48, 5, rng),
        "room-96-96-15": rooms_grid(96, 15, rng),
        "maze-25-25-1": maze_grid(12, 1, rng),
        "maze-33-33-3": maze_grid(8, 3, rng),
        "maze-31-31-4": maze_grid(6, 4, rng),
        "warehouse-900-600-aisle-8": warehouse_grid(600, 900, shelf=3, aisle=8, length=120),
    }
    out = {f"{k} (.map)": ncrrt.load_map(write_movingai(folder, b, k)) for k, b in mai.items()}
    m, scen = demos.write_movingai(folder)
    qs = [(q.start, q.goal) for q in read_scen(scen)]
    out["demo rooms64 + its .scen (.map)"] = (ncrrt.load_map(m), qs)
    y = demos.write_ros(folder)
    out["demo office, r 0.2 m (.yaml)"] = ncrrt.load_map(y, robot_radius=0.2)
    out["demo office, r 0.3 m (.yaml)"] = ncrrt.load_map(y, robot_radius=0.3)
    big = write_ros(folder, ros_image(400, 600, rng, room=60, door=12), 0.1, "floor")
    out["floor 60 x 40 m at 0.1 m, r 0.25 m (.yaml)"] = ncrrt.load_map(big, robot_radius=0.25)
    return out


def fresh_maps(folder: Path) -> dict:
    """A third set, drawn for issue 9's step 4 (benchmarks/bench_map_defaults.py) after
    both sets above had been looked at: new seeds, sizes, corridor and door widths, another
    density, a larger warehouse with narrower aisles and two more ROS floors. Written
    down before any candidate ran and run once, at the end, with the chosen default."""
    rng = np.random.default_rng(20261214)
    mai = {
        "random-48-48-30": random_grid(48, 0.30, rng),
        "room-80-80-9": rooms_grid(80, 9, rng),
        "room-120-120-19": rooms_grid(120, 19, rng),
        "maze-29-29-1": maze_grid(14, 1, rng),
        "maze-41-41-1": maze_grid(20, 1, rng),
        "maze-37-37-2": maze_grid(12, 2, rng),
        "maze-41-41-3": maze_grid(10, 3, rng),
        "warehouse-1200-800-aisle-6": warehouse_grid(800, 1200, shelf=5, aisle=6, length=150),
    }
    out = {f"{k} (.map)": ncrrt.load_map(write_movingai(folder, b, k)) for k, b in mai.items()}
    y = write_ros(folder, ros_image(500, 700, rng, room=80, door=16), 0.05, "floor2")
    out["floor 35 x 25 m at 0.05 m, r 0.2 m (.yaml)"] = ncrrt.load_map(y, robot_radius=0.2)
    y = write_ros(folder, ros_image(300, 300, rng, room=50, door=10), 0.1, "floor3")
    out["floor 30 x 30 m at 0.1 m, r 0.3 m (.yaml)"] = ncrrt.load_map(y, robot_radius=0.3)
    return out


def fresh2_maps(folder: Path) -> dict:
    """A fourth set, drawn for round 4 of bench_map_defaults.py after the third had been
    looked at (round 3): new seed and sizes. Written down before round 4 ran and run
    once, after its decision."""
    rng = np.random.default_rng(20261215)
    mai = {
        "random-56-56-20": random_grid(56, 0.20, rng),
        "room-72-72-11": rooms_grid(72, 11, rng),
        "room-100-100-23": rooms_grid(100, 23, rng),
        "maze-33-33-1": maze_grid(16, 1, rng),
        "maze-46-46-2": maze_grid(15, 2, rng),
        "maze-45-45-3": maze_grid(11, 3, rng),
        "warehouse-900-600-aisle-4": warehouse_grid(600, 900, shelf=4, aisle=4, length=100),
    }
    out = {f"{k} (.map)": ncrrt.load_map(write_movingai(folder, b, k)) for k, b in mai.items()}
    y = write_ros(folder, ros_image(400, 600, rng, room=60, door=12), 0.05, "floor4")
    out["floor 30 x 20 m at 0.05 m, r 0.15 m (.yaml)"] = ncrrt.load_map(y, robot_radius=0.15)
    y = write_ros(folder, ros_image(250, 350, rng, room=40, door=8), 0.1, "floor5")
    out["floor 35 x 25 m at 0.1 m, r 0.25 m (.yaml)"] = ncrrt.load_map(y, robot_radius=0.25)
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


def _row(name, m, label, runs) -> str:
    ok = sum(r.success for r in runs)
    lo, hi = wilson(ok, len(runs))
    its = statistics.median(r.iterations for r in runs)
    ms = 1000 * statistics.median(r.time_s for r in runs)
    step = runs[0].params.get("step")
    return (
        f"| {name} | {m.cols} x {m.rows} | {label} | {step:g} | {ok}/{len(runs)} = "
        f"{100 * ok / len(runs):.0f}% [{100 * lo:.0f}, {100 * hi:.0f}] | {its:.0f} | {ms:.2f} |"
    )


def bench_success(maps: dict, n_queries: int, planners=PLANNERS) -> None:
    """Per map: the library's defaults (`plan` with no planner and no parameters but
    max_iterations = K), then each of `planners` with the map's suggested step and
    radius. Success with its 95% Wilson interval."""
    print(f"\nsuccess within K = {K} ({n_queries} random queries per map unless a .scen's)")
    print(
        "| map | cells | configuration | step | success [95% Wilson] | median iterations "
        "| median ms |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, m in maps.items():
        m, qs = m if isinstance(m, tuple) else (m, queries(m, n_queries, np.random.default_rng(2)))
        runs = [ncrrt.plan(m, s, g, seed=i, max_iterations=K) for i, (s, g) in enumerate(qs)]
        print(_row(name, m, f"**default: {runs[0].planner}**", runs), flush=True)
        for planner in planners:
            runs = [
                ncrrt.plan(
                    m,
                    s,
                    g,
                    planner=planner,
                    seed=i,
                    max_iterations=K,
                    **m.suggested_params(ncrrt.get_planner(planner).parameters()),
                )
                for i, (s, g) in enumerate(qs)
            ]
            print(_row(name, m, planner, runs), flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--load", action="store_true", help="only the load timing")
    ap.add_argument("--queries", type=int, default=50, help="queries per map (default 50)")
    ap.add_argument("--planners", default=",".join(PLANNERS), help="comma-separated planners")
    ap.add_argument("--no-load", action="store_true", help="skip the load timing")
    ap.add_argument(
        "--maps",
        choices=("tuning", "held-out", "all", "fresh", "fresh2"),
        default="all",
        help="the first two sets (both seen while choosing the defaults), both of them "
        "(default), the fresh set (run once after round 3's choice, seen since) or the "
        "second fresh set (run once after round 4's decision)",
    )
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as d:
        folder = Path(d)
        if not args.no_load:
            bench_load(folder)
        if not args.load:
            planners = [p for p in args.planners.split(",") if p]
            if args.maps in ("tuning", "all"):
                print("\nthe first map set (seen while choosing the defaults)")
                bench_success(tuning_maps(folder), args.queries, planners)
            if args.maps in ("held-out", "all"):
                print("\nthe second map set (held out at first, seen since: a tuning set now)")
                bench_success(held_out_maps(folder), args.queries, planners)
            if args.maps == "fresh":
                print("\nthe fresh maps (drawn before the choice, run once after it)")
                bench_success(fresh_maps(folder), args.queries, planners)
            if args.maps == "fresh2":
                print("\nthe second fresh maps (drawn before round 4, run once after it)")
                bench_success(fresh2_maps(folder), args.queries, planners)
    return 0


if __name__ == "__main__":
    sys.exit(main())
