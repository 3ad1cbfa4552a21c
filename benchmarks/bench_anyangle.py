"""The complete any-angle grid planner (`ncrrt.gridsearch.any_angle_path`) on 512 x 512 maps.

    python benchmarks/bench_anyangle.py                 # 30 queries a map (about 2 minutes)
    python benchmarks/bench_anyangle.py --queries 10 --size 256

Maps, all made here from a seed: perfect mazes with 1-, 2- and 3-cell corridors (1-cell
walls), rooms of 31 x 31 cells joined by 1-cell doors (a spanning tree of doors plus a
third more), random rectangles and scattered cells, and the rooms again as a ROS-style
map in metres (0.05 m cells, y up, origin off zero). Connected queries join two random
points (uniform inside random cells) of the largest free component. For each: success,
the median and 95th-percentile wall time per query (and CPU time, which other
processes on the machine do not inflate), the length over the octile optimum
(`octile_path`: A* over the same 8-connected graph) and over the 16-connected route of
`ncrrt.routes.shortest_route` (the scenarios' reference length), median and maximum.

Disconnected queries: the same map with one full column blocked at its middle, start
left of it and goal right. The first such query labels the map's components (kept for
the later ones); its time is shown apart from the median and maximum of the rest.
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import time

import numpy as np
from scipy import ndimage

from ncrrt.gridsearch import any_angle_path, octile_path
from ncrrt.maps import GridMap
from ncrrt.routes import shortest_route


# ---------------------------------------------------------------- maps
def maze(size: int, width: int, rng) -> np.ndarray:
    """A perfect maze (depth-first, iterative) with `width`-cell corridors and 1-cell walls."""
    pitch = width + 1
    n = (size - 1) // pitch
    free = np.zeros((size, size), dtype=bool)
    seen = np.zeros((n, n), dtype=bool)

    def carve(i, j):
        free[1 + i * pitch : 1 + i * pitch + width, 1 + j * pitch : 1 + j * pitch + width] = True

    stack = [(0, 0)]
    seen[0, 0] = True
    carve(0, 0)
    while stack:
        i, j = stack[-1]
        nbrs = [
            (i + di, j + dj)
            for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
            if 0 <= i + di < n and 0 <= j + dj < n and not seen[i + di, j + dj]
        ]
        if not nbrs:
            stack.pop()
            continue
        a, b = nbrs[rng.integers(len(nbrs))]
        seen[a, b] = True
        carve(a, b)
        r0 = 1 + min(i, a) * pitch
        c0 = 1 + min(j, b) * pitch
        if a != i:  # open the wall row between the two cells
            free[r0 + width, c0 : c0 + width] = True
        else:
            free[r0 : r0 + width, c0 + width] = True
        stack.append((a, b))
    return ~free


def rooms(size: int, room: int, rng, extra: float = 1 / 3) -> np.ndarray:
    """Rooms of `room` x `room` cells inside 1-cell walls, each wall between two rooms
    with a 1-cell door on a spanning tree (random order, union-find) plus `extra` of the
    other walls."""
    pitch = room + 1
    n = (size - 1) // pitch
    blocked = np.ones((size, size), dtype=bool)
    for i in range(n):
        for j in range(n):
            blocked[1 + i * pitch : 1 + i * pitch + room, 1 + j * pitch : 1 + j * pitch + room] = (
                False
            )
    walls = [((i, j), (i + 1, j)) for i in range(n - 1) for j in range(n)]
    walls += [((i, j), (i, j + 1)) for i in range(n) for j in range(n - 1)]
    order = rng.permutation(len(walls))
    root = list(range(n * n))

    def find(x):
        while root[x] != x:
            root[x] = root[root[x]]
            x = root[x]
        return x

    for k in order:
        (i, j), (a, b) = walls[k]
        ra, rb = find(i * n + j), find(a * n + b)
        if ra == rb and rng.random() >= extra:
            continue
        root[ra] = rb
        d = int(rng.integers(room))
        if a != i:
            blocked[1 + a * pitch - 1, 1 + j * pitch + d] = False
        else:
            blocked[1 + i * pitch + d, 1 + b * pitch - 1] = False
    return blocked


def random_obstacles(size: int, rng) -> np.ndarray:
    """Random rectangles (2 to 24 cells a side) over 20% of the map, and 5% scattered cells."""
    blocked = rng.random((size, size)) < 0.05
    area = 0
    while area < 0.2 * size * size:
        w, h = rng.integers(2, 25, size=2)
        c, r = rng.integers(0, size - w), rng.integers(0, size - h)
        blocked[r : r + h, c : c + w] = True
        area += w * h
    return blocked


def make_maps(size: int, seed: int) -> list[tuple[str, GridMap]]:
    rng = np.random.default_rng(seed)
    out = [(f"maze {w}-cell", GridMap(maze(size, w, rng))) for w in (1, 2, 3)]
    out.append(("rooms, 1-cell doors", GridMap(rooms(size, 31, rng))))
    out.append(("random obstacles", GridMap(random_obstacles(size, rng))))
    ros = rooms(size, 31, rng)
    out.append(
        (
            "rooms, ROS 0.05 m",
            GridMap(ros, cell_size=0.05, origin=(-3.2, -7.9), y_up=True, units="m"),
        )
    )
    return out


# ---------------------------------------------------------------- queries
def random_point(m: GridMap, cells: np.ndarray, rng) -> tuple[float, float]:
    """A uniform point inside a random cell of `cells` (flat indices), off its edges."""
    idx = int(cells[rng.integers(len(cells))])
    r, c = divmod(idx, m.cols)
    u, v = rng.uniform(0.02, 0.98, size=2)
    return (m.origin[0] + (c + u) * m.cell_size, m.origin[1] + (r + v) * m.cell_size)


def connected_queries(m: GridMap, n: int, rng) -> list:
    labels, _ = ndimage.label(~m.blocked)
    sizes = np.bincount(labels.ravel())
    sizes[0] = 0
    cells = np.flatnonzero(labels.ravel() == sizes.argmax())
    return [(random_point(m, cells, rng), random_point(m, cells, rng)) for _ in range(n)]


def split(m: GridMap) -> tuple[GridMap, np.ndarray, np.ndarray]:
    """`m` with its middle column blocked, and the free cells left and right of it."""
    b = m.blocked.copy()
    mid = m.cols // 2
    b[:, mid] = True
    cols = np.arange(m.rows * m.cols) % m.cols
    free = ~b.ravel()
    left = np.flatnonzero(free & (cols < mid))
    right = np.flatnonzero(free & (cols > mid))
    mm = GridMap(b, cell_size=m.cell_size, origin=m.origin, y_up=m.y_up, units=m.units)
    return mm, left, right


def pct(xs, q) -> float:
    return float(np.percentile(np.asarray(xs), q))


def bench_map(name: str, m: GridMap, n: int, rng) -> dict:
    times, cpu, ratio8, ratio16, expanded = [], [], [], [], []
    solved = 0
    for s, g in connected_queries(m, n, rng):
        t0, c0 = time.perf_counter(), time.process_time()
        r = any_angle_path(m, s, g)
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        if not r.success:
            continue
        if not all(m.motion_free(a, b) for a, b in itertools.pairwise(r.path)):
            raise AssertionError(f"{name}: a returned segment is not free")
        solved += 1
        expanded.append(r.expanded)
        ratio8.append(r.length / octile_path(m, s, g).length)
        ratio16.append(r.length / shortest_route(m, s, g)[0])
    mm, left, right = split(m)
    dtimes = []
    for _ in range(n):
        s, g = random_point(mm, left, rng), random_point(mm, right, rng)
        t0 = time.perf_counter()
        r = any_angle_path(mm, s, g)
        dtimes.append(time.perf_counter() - t0)
        if r.success:
            raise AssertionError(f"{name}: a path across a blocked column")
    return {
        "map": name,
        "solved": f"{solved}/{n}",
        "median ms": 1e3 * statistics.median(times),
        "p95 ms": 1e3 * pct(times, 95),
        "cpu med ms": 1e3 * statistics.median(cpu),
        "cpu p95 ms": 1e3 * pct(cpu, 95),
        "expanded": int(statistics.median(expanded)) if expanded else 0,
        "/octile med": statistics.median(ratio8) if ratio8 else float("nan"),
        "/octile max": max(ratio8) if ratio8 else float("nan"),
        "/16-conn med": statistics.median(ratio16) if ratio16 else float("nan"),
        "/16-conn max": max(ratio16) if ratio16 else float("nan"),
        "no path 1st ms": 1e3 * dtimes[0],
        "no path med ms": 1e3 * statistics.median(dtimes[1:]),
        "no path max ms": 1e3 * max(dtimes[1:]),
    }


def table(rows: list[dict]) -> str:
    """Rows of dicts as an aligned text table (the first column left, the others right)."""

    def fmt(k, v):
        if k.startswith("/"):
            return f"{v:.4f}"
        if k.startswith("no path"):
            return f"{v:.3f}"
        return f"{v:.1f}" if isinstance(v, float) else str(v)

    cells = [list(rows[0])] + [[fmt(k, v) for k, v in row.items()] for row in rows]
    widths = [max(len(line[i]) for line in cells) for i in range(len(cells[0]))]

    def join(line):
        pairs = enumerate(zip(line, widths, strict=True))
        return " | ".join(x.ljust(w) if i == 0 else x.rjust(w) for i, (x, w) in pairs)

    out = [join(line) for line in cells]
    out.insert(1, "-" * len(out[0]))
    return "\n".join(out)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--queries", type=int, default=30)
    ap.add_argument("--seed", type=int, default=18)
    a = ap.parse_args(argv)
    if a.queries < 2:
        ap.error("--queries must be at least 2")
    t0 = time.perf_counter()
    tiny = GridMap(np.zeros((3, 3), dtype=bool))
    any_angle_path(tiny, (0.5, 0.5), (2.5, 1.5))
    octile_path(tiny, (0.5, 0.5), (2.5, 1.5))
    print(f"first call (load or compile the kernels): {time.perf_counter() - t0:.2f} s")
    rng = np.random.default_rng(a.seed + 1)
    rows = []
    for name, m in make_maps(a.size, a.seed):
        rows.append(bench_map(name, m, a.queries, rng))
        print(f"  {name}: done", flush=True)
    print(f"\n{a.size} x {a.size}, {a.queries} queries a map, seed {a.seed}\n")
    print(table(rows))


if __name__ == "__main__":
    main()
