"""A minimal numba RRT: the speed and compile-time proxy of issue 17.

Brute-force nearest neighbour, one tree, one uniform sampler, a grid checked at points
along each motion, every function ``cache=True``. `benchmarks/bench_cold.py` runs it in
a fresh process with an empty cache beside a first ``ncrrt plan`` to compare what a
numba RRT costs to compile with what ncrrt costs.

    python benchmarks/proxy_rrt.py      # plan once on the demo map, print the result
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np
from numba import njit


@njit(cache=True)
def _free(grid, x, y):
    c = math.floor(x)
    r = math.floor(y)
    if r < 0 or c < 0 or r >= grid.shape[0] or c >= grid.shape[1]:
        return False
    return grid[r, c] == 0


@njit(cache=True)
def _motion_free(grid, ax, ay, bx, by):
    n = math.ceil(math.hypot(bx - ax, by - ay) / 0.5) + 1
    for i in range(n + 1):
        t = i / n
        if not _free(grid, ax + t * (bx - ax), ay + t * (by - ay)):
            return False
    return True


@njit(cache=True)
def rrt(grid, start, goal, step, iterations, seed):
    """(path as (m, 2), iterations used); an empty path when none was found."""
    np.random.seed(seed)
    nodes = np.empty((iterations + 2, 2))
    parents = np.empty(iterations + 2, dtype=np.int64)
    nodes[0] = start
    parents[0] = -1
    n = 1
    h, w = grid.shape
    goal_node = -1
    k = 0
    while k < iterations and goal_node < 0:
        k += 1
        x = np.random.random() * w
        y = np.random.random() * h
        if not _free(grid, x, y):
            continue
        best = 0
        bd = 1e300
        for i in range(n):
            dd = (nodes[i, 0] - x) ** 2 + (nodes[i, 1] - y) ** 2
            if dd < bd:
                bd = dd
                best = i
        d = math.sqrt(bd)
        if d == 0.0:
            continue
        f = min(1.0, step / d)
        nx = nodes[best, 0] + f * (x - nodes[best, 0])
        ny = nodes[best, 1] + f * (y - nodes[best, 1])
        if not _motion_free(grid, nodes[best, 0], nodes[best, 1], nx, ny):
            continue
        nodes[n, 0] = nx
        nodes[n, 1] = ny
        parents[n] = best
        n += 1
        if math.hypot(goal[0] - nx, goal[1] - ny) <= step and _motion_free(
            grid, nx, ny, goal[0], goal[1]
        ):
            nodes[n] = goal
            parents[n] = n - 1
            goal_node = n
            n += 1
    m = 0
    i = goal_node
    while i >= 0:
        m += 1
        i = parents[i]
    path = np.empty((m, 2))
    i = goal_node
    for r in range(m - 1, -1, -1):
        path[r] = nodes[i]
        i = parents[i]
    return path, k


def demo_grid() -> np.ndarray:
    """A 500 x 500 grid with a wall and a gap (1 = blocked), like ncrrt's demo map."""
    g = np.zeros((500, 500), dtype=np.uint8)
    g[:, 240:260] = 1
    g[230:270, 240:260] = 0
    return g


def main() -> None:
    seed = int(sys.argv[1]) if len(sys.argv) > 1 else 0
    grid = demo_grid()
    t0 = time.perf_counter()
    path, k = rrt(grid, np.array([60.0, 250.0]), np.array([440.0, 250.0]), 20.0, 1500, seed)
    dt = time.perf_counter() - t0
    print(f"proxy rrt: {len(path)} path nodes, {k} iterations, {dt:.3f} s (compile included)")


if __name__ == "__main__":
    main()
