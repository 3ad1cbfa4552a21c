"""Complete planning on grid maps: any-angle Lazy Theta* and octile A*.

`any_angle_path(m, start, goal)` returns an any-angle path (Lazy Theta*), or says with
certainty that none exists. Its vertices are the exact start and goal and cell centres,
and each of its segments is accepted by the same exact cell traversal every RRT motion
is checked with (`GridMap.motion_free`, SPEC section 1), so it is valid by the same
rule. `octile_path` gives the 8-connected optimum (A* over moves between neighbouring
cell centres, a diagonal only where both side cells are free).

Two free cells can be joined by a path exactly when they lie in the same 4-connected
component of the free cells (`GridMap.info` counts the same components): the traversal
never passes between two cells that touch only at a corner, and within a component the
straight and diagonal moves join every cell. So a query whose start and goal lie in
different components is answered "no path" without a search; the labels are computed
once per map and kept.

Guarantees: a path is found whenever one exists; its length is at least the straight
distance and at most both the octile optimum and the 16-connected route of
`ncrrt.routes.shortest_route` (see `ncrrt._kernels.anyangle`). Measured on 512 x 512
mazes, rooms and random maps (benchmarks/bench_anyangle.py): 1-5% shorter than the
octile optimum, 0-2% shorter than the 16-connected route, tens of milliseconds a query.
"""

from __future__ import annotations

import math
import time
import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ._kernels.anyangle import grid_search, path_length, write_path
from .codes import C_CELLS_CHECKED, N_COUNTS
from .errors import InputError
from .maps import GridMap

REASON_FOUND = "path found"
REASON_COMPONENTS = "no path: start and goal in different components"
REASON_EXHAUSTED = "no path: search exhausted"
REASON_BUDGET = "no path found within max_expanded"

_LABELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


@dataclass(frozen=True, eq=False)
class AnyAngleResult:
    """The answer of `any_angle_path` or `octile_path`.

    success : a path was found.
    path : (m, 2) vertices in the map's world units, from the start to the goal (m >= 2);
        (0, 2) without a path. Read-only.
    length : the path's length in world units; inf without a path.
    expanded : nodes the search expanded (0 when the components answered).
    cells_checked : cells the exact traversal looked at (line-of-sight checks).
    time_s : wall time of the call, validation and component labels included.
    reason : `REASON_FOUND`, `REASON_COMPONENTS` ("no path: start and goal in different
        components", certain, no search), `REASON_BUDGET` (stopped at `max_expanded`
        nodes; a path exists) or `REASON_EXHAUSTED` (the search ran out of nodes; not
        expected, since the components agreed).
    method : "lazy-theta*" or "octile-a*".
    """

    success: bool
    path: np.ndarray
    length: float
    expanded: int
    cells_checked: int
    time_s: float
    reason: str
    method: str


def components(grid_map: GridMap) -> np.ndarray:
    """Labels of the 4-connected components of the free cells (int32[rows, cols], 0 on
    obstacles), computed once per map (its `blocked` array is read-only) and kept."""
    got = _LABELS.get(grid_map)
    if got is not None and got[0] is grid_map.blocked:
        return got[1]
    from scipy import ndimage

    labels, _ = ndimage.label(~grid_map.blocked)  # 4-connected, as GridMap.info
    labels.setflags(write=False)
    _LABELS[grid_map] = (grid_map.blocked, labels)
    return labels


def any_angle_path(
    grid_map: GridMap,
    start: Sequence[float],
    goal: Sequence[float],
    max_expanded: int | None = None,
) -> AnyAngleResult:
    """Any-angle path from `start` to `goal` (world units, anywhere in free cells) on
    `grid_map` by Lazy Theta* over the cell centres; an `AnyAngleResult`.

    Start and goal are checked as every planner checks them (`ncrrt.core.check_point`):
    inside the map, in a free cell, touching no obstacle cell or the map's edge.
    `max_expanded` (None: no limit) bounds the nodes the search may expand, for a caller
    with a time budget (under a microsecond each where measured); the components
    answer comes first and needs none.
    """
    return _search(grid_map, start, goal, max_expanded, any_angle=True)


def octile_path(
    grid_map: GridMap,
    start: Sequence[float],
    goal: Sequence[float],
    max_expanded: int | None = None,
) -> AnyAngleResult:
    """The shortest 8-connected path from `start` to `goal` by A* over moves between
    neighbouring cell centres (a diagonal only where both side cells are free), the
    start and goal joined to the centres around them as in `any_angle_path`; an
    `AnyAngleResult`."""
    return _search(grid_map, start, goal, max_expanded, any_angle=False)


def _search(grid_map, start, goal, max_expanded, *, any_angle: bool) -> AnyAngleResult:
    t0 = time.perf_counter()
    from .core import check_point

    if not isinstance(grid_map, GridMap):
        raise InputError(f"a grid search needs a GridMap, got {type(grid_map).__name__}")
    if max_expanded is None:
        budget = np.iinfo(np.int64).max
    elif isinstance(max_expanded, (int, np.integer)) and not isinstance(max_expanded, bool):
        budget = int(max_expanded)
        if budget < 1:
            raise InputError(f"max_expanded must be a positive integer, got {max_expanded}")
    else:
        raise InputError(f"max_expanded must be a positive integer or None, got {max_expanded!r}")
    s = check_point("start", start, grid_map)
    q = check_point("goal", goal, grid_map)
    method = "lazy-theta*" if any_angle else "octile-a*"
    sc, sr = _cell(grid_map, s)
    gc, gr = _cell(grid_map, q)
    labels = components(grid_map)
    ls, lg = labels[sr, sc], labels[gr, gc]
    if ls != lg and ls != 0 and lg != 0:  # 0: a point the traversal puts in an obstacle
        return AnyAngleResult(
            False, _EMPTY, float("inf"), 0, 0, time.perf_counter() - t0, REASON_COMPONENTS, method
        )
    path, expanded, checked = _run(grid_map, s, q, any_angle, budget)
    if path is None:
        return AnyAngleResult(
            False,
            _EMPTY,
            float("inf"),
            expanded,
            checked,
            time.perf_counter() - t0,
            REASON_BUDGET if expanded >= budget else REASON_EXHAUSTED,
            method,
        )
    length = float(np.sum(np.hypot(*np.diff(path, axis=0).T)))
    return AnyAngleResult(
        True, path, length, expanded, checked, time.perf_counter() - t0, REASON_FOUND, method
    )


def _run(grid_map: GridMap, s: np.ndarray, q: np.ndarray, any_angle: bool, budget: int) -> tuple:
    """The search itself, without the components check: (path or None, nodes expanded,
    cells checked). `s` and `q` are checked points; `budget` the most nodes expanded."""
    sc, sr = _cell(grid_map, s)
    gc, gr = _cell(grid_map, q)
    ncell = grid_map.rows * grid_map.cols
    n = ncell + 2
    counts = np.zeros(N_COUNTS, dtype=np.int64)
    parent = np.full(n, -1, dtype=np.int32)
    blocked = grid_map.blocked.view(np.uint8)
    org, cell = grid_map.lo, float(grid_map.cell_size)
    x0, y0, x1, y1 = float(s[0]), float(s[1]), float(q[0]), float(q[1])
    found, expanded = grid_search(
        blocked,
        org,
        cell,
        1.0 / cell,
        x0,
        y0,
        x1,
        y1,
        any_angle,
        budget,
        np.full(n, np.inf),
        parent,
        np.zeros(n, dtype=np.uint8),
        np.zeros(n, dtype=np.uint8),
        np.empty(n, dtype=np.int32),
        np.empty(n),
        np.full(n, -1, dtype=np.int32),
        np.array([sc, sr, gc, gr], dtype=np.int64),
        np.empty(18, dtype=np.int64),
        counts,
    )
    checked = int(counts[C_CELLS_CHECKED])
    if not found:
        return None, int(expanded), checked
    path = np.empty((path_length(parent, ncell + 1, ncell), 2))
    write_path(parent, blocked, org, cell, x0, y0, x1, y1, path)
    path.setflags(write=False)
    return path, int(expanded), checked


def _cell(grid_map: GridMap, p: np.ndarray) -> tuple[int, int]:
    """(col, row) of the cell holding `p` as the exact traversal computes it (times the
    inverse cell size, which may differ from `GridMap.cell_of` by one cell exactly on an
    edge), kept inside the grid."""
    inv = 1.0 / grid_map.cell_size
    c = math.floor((float(p[0]) - grid_map.origin[0]) * inv)
    r = math.floor((float(p[1]) - grid_map.origin[1]) * inv)
    return min(max(c, 0), grid_map.cols - 1), min(max(r, 0), grid_map.rows - 1)


_EMPTY = np.empty((0, 2))
_EMPTY.setflags(write=False)
