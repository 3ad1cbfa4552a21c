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

The same search is the registered planner ``lazy-theta`` (`SearchPlanner`):
``plan(m, start, goal, planner="lazy-theta")`` returns a `PlanResult` (``iterations`` =
nodes expanded, status "infeasible" from the components), so ``ncrrt bench`` runs it
beside the RRTs, and the default rule (`ncrrt.defaults`) falls back to it on grid maps.

`reference_length(m, start, goal)` is the length of that path, kept per map and query:
the any-angle reference length the bench stores beside each query's optimum and the
report shows (``runs.anyangle_length``).

Guarantees: a path is found whenever one exists; its length is at least the straight
distance and at most both the octile optimum and the 16-connected route of
`ncrrt.routes.shortest_route` (see `ncrrt._kernels.anyangle`). Measured on 512 x 512
mazes, rooms and random maps (benchmarks/bench_anyangle.py): 1-5% shorter than the
octile optimum, 0-2% shorter than the 16-connected route, tens of milliseconds a query.
"""

from __future__ import annotations

import dataclasses
import math
import time
import weakref
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ._kernels.anyangle import (
    CTL_CLOCK,
    CTL_CLOCK_ID,
    CTL_DEADLINE,
    N_CTL,
    STOP_EXPANDED,
    STOP_INTERRUPTED,
    STOP_TIME,
    grid_search,
    path_length,
    write_path,
)
from ._kernels.callee import clock_address
from .codes import C_CELLS_CHECKED, COUNT_NAMES, N_COUNTS
from .errors import InputError
from .maps import GridMap
from .protocol import forget_on_change
from .result import PlanResult

REASON_FOUND = "path found"
REASON_COMPONENTS = "no path: start and goal in different components"
REASON_EXHAUSTED = "no path: search exhausted"
REASON_BUDGET = "no path found within max_expanded"

_LABELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_CLOCK = clock_address()
_NO_FLAGS = np.zeros(4, dtype=np.int64)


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


def reference_length(
    grid_map: GridMap, start: Sequence[float], goal: Sequence[float]
) -> float | None:
    """The any-angle reference length of the query from `start` to `goal` on `grid_map`:
    the length of `any_angle_path`'s path (Lazy Theta*: any-angle, at most the octile
    optimum, not always the true any-angle optimum), or None when there is no path or
    the search cannot run here (a start or goal the planners refuse, a map whose search
    would pass the memory limit). Deterministic, and kept per map and query, so a bench
    and a report compute it once each."""
    if not isinstance(grid_map, GridMap):
        return None
    key = (tuple(map(float, start)), tuple(map(float, goal)))
    got = _REFERENCES.get(grid_map)
    if got is None or got[0] is not grid_map.blocked:
        got = (grid_map.blocked, {})
        _REFERENCES[grid_map] = got
    if key not in got[1]:
        try:
            _check_memory(grid_map)
            r = any_angle_path(grid_map, key[0], key[1])
        except InputError:
            got[1][key] = None
        else:
            got[1][key] = r.length if r.success else None
    return got[1][key]


_REFERENCES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
forget_on_change(_LABELS, _REFERENCES)  # a map changed in place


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
    from .points import check_point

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
    path, expanded, checked, _ = _run(grid_map, s, q, any_angle, budget)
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


def _run(
    grid_map: GridMap,
    s: np.ndarray,
    q: np.ndarray,
    any_angle: bool,
    budget: int,
    deadline_ns: int = 0,
    flags: np.ndarray | None = None,
) -> tuple:
    """The search itself, without the components check: (path or None, nodes expanded,
    cells checked, STOP_* of the kernel). `s` and `q` are checked points; `budget` the
    most nodes expanded; `deadline_ns` a CLOCK_MONOTONIC time in nanoseconds to stop at
    (0: none); `flags` a `RunControl`'s flags (stop when ``flags[1]`` is set)."""
    sc, sr = _cell(grid_map, s)
    gc, gr = _cell(grid_map, q)
    ncell = grid_map.rows * grid_map.cols
    n = ncell + 2
    counts = np.zeros(N_COUNTS, dtype=np.int64)
    parent = np.full(n, -1, dtype=np.int32)
    blocked = grid_map.blocked.view(np.uint8)
    org, cell = grid_map.lo, float(grid_map.cell_size)
    x0, y0, x1, y1 = float(s[0]), float(s[1]), float(q[0]), float(q[1])
    ctl = np.zeros(N_CTL, dtype=np.int64)
    if deadline_ns > 0:
        ctl[CTL_CLOCK], ctl[CTL_CLOCK_ID] = _CLOCK
        ctl[CTL_DEADLINE] = deadline_ns
    found, expanded, why = grid_search(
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
        ctl,
        _NO_FLAGS if flags is None else flags,
    )
    checked = int(counts[C_CELLS_CHECKED])
    if not found:
        return None, int(expanded), checked, int(why)
    path = np.empty((path_length(parent, ncell + 1, ncell), 2))
    write_path(parent, blocked, org, cell, x0, y0, x1, y1, path)
    path.setflags(write=False)
    return path, int(expanded), checked, int(why)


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


_WARM: list = []


def _warm_search(any_angle: bool) -> None:
    """Compile (or load) the search kernel before a timed call: one search on a 2 x 2
    map of the same array types."""
    if any_angle in _WARM:
        return
    m = GridMap(np.zeros((2, 2), dtype=bool))
    _run(m, np.array([0.5, 0.5]), np.array([1.5, 1.5]), any_angle, 10, 1, None)
    _WARM.append(any_angle)


def _article(word: str) -> str:
    return "an" if word[:1].lower() in "aeiou" else "a"


def _region_target(grid_map: GridMap, labels: np.ndarray, label: int, rg) -> tuple:
    """Where the search for goal region `rg` goes when its goal point lies in another
    component than the start (component `label` of `labels`): (the centre of the cell of
    the start's component nearest the goal point whose centre lies in the region, False).
    (None, True) when no cell of that component meets the region (a closed square
    touching it): no path, with certainty. (None, False) when the region meets the
    component but no cell centre in it lies in the region, or the region is a predicate
    (it is not searched for then)."""
    from .goals import GOAL_BALL, GOAL_BOX

    if rg.kind not in (GOAL_BALL, GOAL_BOX):
        return None, False
    if rg.kind == GOAL_BALL:
        blo = bhi = np.asarray(rg.point, dtype=float)
    else:
        blo, bhi = rg.region[1:3], rg.region[3:5]
    tol2 = float(rg.region[0])
    tol = math.sqrt(tol2)
    size, org = float(grid_map.cell_size), grid_map.lo
    lo = np.floor((blo - tol - org) / size).astype(int) - 1
    hi = np.floor((bhi + tol - org) / size).astype(int) + 1
    c0, r0 = max(int(lo[0]), 0), max(int(lo[1]), 0)
    c1, r1 = min(int(hi[0]), grid_map.cols - 1), min(int(hi[1]), grid_map.rows - 1)
    if c0 > c1 or r0 > r1:
        return None, True
    rr, cc = np.nonzero(labels[r0 : r1 + 1, c0 : c1 + 1] == label)
    if len(rr) == 0:
        return None, True
    cells = np.stack([cc + c0, rr + r0], axis=1).astype(float)
    sq_lo = org + cells * size  # each cell a closed square [sq_lo, sq_lo + size]
    gap = np.maximum(np.maximum(sq_lo - bhi, blo - (sq_lo + size)), 0.0)
    meets = (gap * gap).sum(axis=1) <= tol2
    if not meets.any():
        return None, True
    centres = sq_lo[meets] + 0.5 * size
    gap = np.maximum(np.maximum(blo - centres, centres - bhi), 0.0)
    inside = centres[(gap * gap).sum(axis=1) <= tol2]
    inside = np.array([c for c in inside if rg.satisfied(c)])  # the region's own test
    if len(inside) == 0:
        return None, False
    near = int(np.argmin(np.linalg.norm(inside - np.asarray(rg.point), axis=1)))
    return inside[near], False


def _check_memory(grid_map: GridMap) -> None:
    from .limits import _size, memory_limit

    need = 30.0 * (grid_map.rows * grid_map.cols + 2)  # g, heap key: 8 B; 4 int32, 2 uint8
    limit = memory_limit()
    if limit is not None and need > limit:
        raise InputError(
            f"a grid search of this {grid_map.cols} x {grid_map.rows} map would need about "
            f"{_size(need)} of memory; the limit is {_size(limit)} (set NCRRT_MEMORY_LIMIT "
            "to change it)"
        )


def _plan_search(pl, space, start, goal, seed, control, resume, simplify, params) -> PlanResult:
    from .goals import Box, Disc, Predicate, resolve_goal
    from .points import check_point, path_length
    from .run_inputs import as_space, resolve_seed

    sp = as_space(space)
    if not isinstance(sp, GridMap):
        kind = type(sp).__name__
        raise InputError(
            f"planner {pl.name} plans on grid maps only (got {_article(kind)} {kind}); "
            "for other spaces name a sampling planner (see `ncrrt planners`)"
        )
    if resume is not None:
        raise InputError(f"planner {pl.name}: a grid search cannot resume a tree")
    p = pl.resolve(params)
    _check_memory(sp)
    s0 = check_point("start", start, sp)
    tol = float(p["goal_tolerance"])
    rg = None
    if tol == 0.0 and not isinstance(goal, (Box, Disc, Predicate)):
        g0 = check_point("goal", goal, sp)
    else:
        rg = resolve_goal(goal, 2, tol, lambda n, q: check_point(n, q, sp))
        g0 = rg.point
    seed = resolve_seed(seed)
    _warm_search(pl.any_angle)
    flags = control.flags if control is not None else None
    if flags is not None:
        flags[0] = flags[2] = 0
    t0 = time.perf_counter()
    deadline = 0
    if p["max_time"] > 0:
        deadline = time.clock_gettime_ns(time.CLOCK_MONOTONIC) + int(p["max_time"] * 1e9)
    budget = p["max_iterations"] or np.iinfo(np.int64).max
    counts = dict.fromkeys(COUNT_NAMES, 0)
    path, expanded, stop = None, 0, "infeasible"
    if np.array_equal(s0, g0) or (rg is not None and rg.satisfied(s0)):
        path = s0[None, :].copy()
    else:
        sc, sr = _cell(sp, s0)
        gc, gr = _cell(sp, g0)
        labels = components(sp)
        ls, lg = labels[sr, sc], labels[gr, gc]
        target, stop = g0, "infeasible"
        if ls != lg and ls != 0 and lg != 0:
            target = None
            if rg is not None:  # the goal point is cut off; part of the region may not be
                target, certain = _region_target(sp, labels, ls, rg)
                stop = "infeasible" if certain else "goal_point_unreachable"
        if target is not None:
            path, expanded, checked, why = _run(
                sp, s0, target, pl.any_angle, budget, deadline, flags
            )
            counts["cells_checked"] = checked
            stop = {STOP_EXPANDED: "iterations", STOP_TIME: "time"}.get(why, "infeasible")
            if why == STOP_INTERRUPTED:
                stop = "interrupted"
    elapsed = time.perf_counter() - t0
    if path is not None and rg is not None:
        path = rg.cut(path)
    success = path is not None
    if success:
        path = np.array(path)
        nodes = path.copy()
        status = "success"
    else:
        path = np.empty((0, 2))
        nodes = s0[None, :].copy()
        status = {"infeasible": "infeasible", "interrupted": "interrupted"}.get(stop, "budget")
    result = PlanResult(
        success=success,
        status=status,
        path=path,
        length=(0.0 if len(path) == 1 else path_length(path)) if success else math.nan,
        iterations=expanded,
        nodes=nodes,
        parents=np.arange(-1, len(nodes) - 1, dtype=np.int64),
        time_s=elapsed,
        counts=counts,
        seed=seed,
        planner=pl.name,
        params=p,
        start=s0,
        goal=g0,
        stop_reason=None if success else stop,
        space=sp,
        goal_node=len(nodes) - 1 if success else -1,
        goal_region=rg,
    )
    if simplify and success:
        from .simplify import simplify as _simplify

        opts = simplify if isinstance(simplify, dict) else {}
        t1 = time.perf_counter()
        simple = _simplify(result.path, sp, **opts)
        result = dataclasses.replace(
            result,
            simplified_path=simple,
            simplification_time=time.perf_counter() - t1,
            simplified_length=path_length(simple),
        )
    return result
