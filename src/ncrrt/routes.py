"""Shortest routes on a grid map, for scenario reference lengths and route classification.

`shortest_route` runs Dijkstra over cell centres with 16 moves ((1,0), (1,1), (2,1) and
their mirror images), each move checked with the exact cell traversal. The length it
returns is an upper bound on the any-angle shortest length: 16-connected paths are at
most 2.7% longer than the straight line they approximate (no correction is applied).
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Sequence

import numpy as np

from . import _kernels as K
from ._config import JIT
from ._jit import njit
from .errors import InputError
from .maps import GridMap

_MOVES = np.array(
    [
        (dx, dy)
        for dx in (-2, -1, 0, 1, 2)
        for dy in (-2, -1, 0, 1, 2)
        if (dx, dy) != (0, 0) and max(abs(dx), abs(dy)) <= 2 and (abs(dx) == 1 or abs(dy) == 1)
    ],
    dtype=np.int64,
)


@njit(**JIT)
def _dijkstra(blocked, sc, sr, moves, dist, prev):
    rows, cols = blocked.shape
    counts = np.zeros(K.N_COUNTS, dtype=np.int64)
    org = np.zeros(2)
    dist[sr, sc] = 0.0
    heap = [(0.0, sr * cols + sc)]
    while len(heap) > 0:
        d0, idx = heapq.heappop(heap)
        r = idx // cols
        c = idx - r * cols
        if d0 > dist[r, c]:
            continue
        for m in range(moves.shape[0]):
            nc = c + moves[m, 0]
            nr = r + moves[m, 1]
            if nc < 0 or nr < 0 or nc >= cols or nr >= rows or blocked[nr, nc]:
                continue
            step = np.sqrt(moves[m, 0] ** 2.0 + moves[m, 1] ** 2.0)
            nd = d0 + step
            if nd < dist[nr, nc] and K.grid_motion_free(
                blocked, org, 1.0, c + 0.5, r + 0.5, nc + 0.5, nr + 0.5, counts
            ):
                dist[nr, nc] = nd
                prev[nr, nc] = idx
                heapq.heappush(heap, (nd, nr * cols + nc))


def shortest_route(
    m: GridMap,
    start: Sequence[float],
    goal: Sequence[float],
    avoid: Sequence[Sequence[float]] = (),
) -> tuple[float, np.ndarray]:
    """(length, path) of the shortest 16-connected route from start to goal on `m`
    (in the map's units), optionally treating the rectangles in `avoid`
    (x0, y0, x1, y1, in map units) as obstacles. Length is inf when none exists."""
    blocked = m.blocked.copy()
    s = m.cell_size
    ox, oy = m.origin
    for x0, y0, x1, y1 in avoid:
        c0, c1 = int(np.floor((x0 - ox) / s)), int(np.ceil((x1 - ox) / s))
        r0, r1 = int(np.floor((y0 - oy) / s)), int(np.ceil((y1 - oy) / s))
        blocked[max(r0, 0) : max(r1, 0), max(c0, 0) : max(c1, 0)] = True
    sc, sr = m.cell_of(start)
    gc, gr = m.cell_of(goal)
    for name, (c, r) in (("start", (sc, sr)), ("goal", (gc, gr))):
        if not (0 <= c < m.cols and 0 <= r < m.rows) or blocked[r, c]:
            raise InputError(f"{name} is not in a free cell of the map")
    dist = np.full(blocked.shape, np.inf)
    prev = np.full(blocked.shape, -1, dtype=np.int64)
    _dijkstra(blocked.view(np.uint8), sc, sr, _MOVES, dist, prev)
    if not np.isfinite(dist[gr, gc]):
        return float("inf"), np.empty((0, 2))
    cells = []
    idx = gr * m.cols + gc
    while idx >= 0:
        r, c = divmod(int(idx), m.cols)
        cells.append((c, r))
        idx = prev[r, c]
    cells.reverse()
    centres = (np.array(cells, dtype=float) + 0.5) * s + np.array([ox, oy])
    path = np.vstack([np.asarray(start, float), centres, np.asarray(goal, float)])
    length = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
    return length, path


def passes_through(path: np.ndarray, rect: Sequence[float]) -> bool:
    """True when the polyline `path` has a point inside the closed rectangle
    (x0, y0, x1, y1): some segment meets it (Liang-Barsky clipping)."""
    x0, y0, x1, y1 = (float(v) for v in rect)
    p = np.asarray(path, dtype=float)
    for a, b in itertools.pairwise(p):
        t0, t1 = 0.0, 1.0
        d = b - a
        ok = True
        for q, dq, lo, hi in ((a[0], d[0], x0, x1), (a[1], d[1], y0, y1)):
            if dq == 0.0:
                if q < lo or q > hi:
                    ok = False
                    break
                continue
            ta, tb = (lo - q) / dq, (hi - q) / dq
            if ta > tb:
                ta, tb = tb, ta
            t0, t1 = max(t0, ta), min(t1, tb)
            if t0 > t1:
                ok = False
                break
        if ok:
            return True
    if len(p) == 1:
        return x0 <= p[0, 0] <= x1 and y0 <= p[0, 1] <= y1
    return False
