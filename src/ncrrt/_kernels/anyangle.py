"""Complete grid search: Lazy Theta* (any-angle) and A* (octile) over cell centres.

The graph's vertices are the centres of the free cells plus two exact points, the start
and the goal (nodes ``N = rows * cols`` and ``N + 1``; cell (c, r) is node ``r * cols + c``).
Its edges are moves between centres that the exact cell traversal
(`collision.grid_motion_free`) accepts: a straight move when the target cell is free, a
diagonal one when the target and both side cells are free (the move passes the corner
the four cells share, SPEC section 1), and, for Lazy Theta*, the 16-connected moves
(2, 1), (1, 2), ... when the target and the two cells the move crosses are free (it
passes no corner). The start is joined to the centres of the 3 x 3 cells around its cell
that the traversal accepts, those centres to the goal likewise, and the start to the
goal when the goal's cell is among them. Any-angle shortcuts are segments the traversal
accepts too, so every edge of a returned path is free by the same rule as every RRT
motion.

Lazy Theta* (Nash, Koenig and Tovey 2010) gives a node generated from `s` the parent of
`s` and checks that line of sight only when the node is expanded. If it fails, the node
takes the best closed neighbour as its parent (an edge of the graph, free by
construction) and goes back into the heap with that cost instead of being expanded at
once, so no node is expanded with a cost above the one its key promised. With the
Euclidean heuristic this keeps every expanded cost at most the shortest path over the
graph: the returned length is at most the 16-connected optimum (so at most
`ncrrt.routes.shortest_route`'s, whose graph is a part of this one) and the octile one.
With ``any_angle`` False the same loop is plain A* over the 8-connected graph: the
octile optimum itself.

The heap is an indexed binary heap ordered by (key, node): ties go to the lower node, so
a plain Python reference with `heapq` over (key, node) pops the same sequence. All
arrays are allocated by the caller.
"""

from __future__ import annotations

import math

import numpy as np

from .._config import JIT_INNER, JIT_PY
from .._jit import njit
from .callee import call_clock
from .collision import _grid_motion_free
from .pick import I0, I1, IM1

#: The 16-connected moves beyond the 8 neighbours, (dc, dr).
KNIGHT = np.array([(2, 1), (1, 2), (-1, 2), (-2, 1), (-2, -1), (-1, -2), (1, -2), (2, -1)])

UNSEEN = 0
OPEN = 1
CLOSED = 2

# why a search stopped (`grid_search`'s third result)
STOP_DONE = 0  # the goal was reached or every reachable node was expanded
STOP_EXPANDED = 1  # max_expanded nodes were expanded
STOP_TIME = 2  # the deadline passed
STOP_INTERRUPTED = 3  # the caller's stop flag was set
#: expansions between looks at the clock and the stop flag
CHECK_EVERY = 1024
# the layout of `grid_search`'s ``ctl``: clock_gettime's address (0: no clock), its
# clock id, the deadline in nanoseconds of that clock (0: none), and scratch for the
# clock's (seconds, nanoseconds)
CTL_CLOCK = 0
CTL_CLOCK_ID = 1
CTL_DEADLINE = 2
CTL_TS = 3
N_CTL = 5


@njit(**JIT_INNER)
def _before(k1, n1, k2, n2):
    """(k1, n1) sorts before (k2, n2)."""
    return k1 < k2 or (k1 == k2 and n1 < n2)


@njit(**JIT_INNER)
def _sift_up(hnode, hkey, hpos, i):
    n = hnode[i]
    k = hkey[i]
    while i > 0:
        p = (i - 1) >> 1
        if not _before(k, n, hkey[p], hnode[p]):
            break
        hnode[i] = hnode[p]
        hkey[i] = hkey[p]
        hpos[hnode[i]] = i
        i = p
    hnode[i] = n
    hkey[i] = k
    hpos[n] = i


@njit(**JIT_INNER)
def _sift_down(hnode, hkey, hpos, i, size):
    n = hnode[i]
    k = hkey[i]
    while True:
        c = 2 * i + 1
        if c >= size:
            break
        if c + 1 < size and _before(hkey[c + 1], hnode[c + 1], hkey[c], hnode[c]):
            c += 1
        if not _before(hkey[c], hnode[c], k, n):
            break
        hnode[i] = hnode[c]
        hkey[i] = hkey[c]
        hpos[hnode[i]] = i
        i = c
    hnode[i] = n
    hkey[i] = k
    hpos[n] = i


@njit(**JIT_INNER)
def heap_set(hnode, hkey, hpos, size, n, key):
    """Insert node `n` with `key`, or move it to `key` if it is in the heap; the new size."""
    i = np.int64(hpos[n])
    if i < 0:
        hnode[size] = n
        hkey[size] = key
        hpos[n] = size
        _sift_up(hnode, hkey, hpos, size)
        return size + 1
    old = hkey[i]
    hkey[i] = key
    if key < old:
        _sift_up(hnode, hkey, hpos, i)
    else:
        _sift_down(hnode, hkey, hpos, i, size)
    return size


@njit(**JIT_INNER)
def heap_pop(hnode, hkey, hpos, size):
    """Remove the first node; returns it, as int64 like every node index the search
    passes on (the caller passes size > 0)."""
    n = np.int64(hnode[0])
    hpos[n] = -1
    last = size - 1
    if last > 0:
        hnode[0] = hnode[last]
        hkey[0] = hkey[last]
        hpos[hnode[0]] = 0
        _sift_down(hnode, hkey, hpos, 0, last)
    return n


@njit(**JIT_INNER)
def _node_x(n, cols, ncell, org, cell, sx, gx):
    if n < ncell:
        return org[0] + (n % cols + 0.5) * cell
    return sx if n == ncell else gx


@njit(**JIT_INNER)
def _node_y(n, cols, ncell, org, cell, sy, gy):
    if n < ncell:
        return org[1] + (n // cols + 0.5) * cell
    return sy if n == ncell else gy


@njit(**JIT_INNER)
def _dist(ax, ay, bx, by):
    dx = bx - ax
    dy = by - ay
    return math.sqrt(dx * dx + dy * dy)


@njit(**JIT_INNER)
def neighbours(blocked, org, cell, inv, sx, sy, gx, gy, cells, s, knight, with_start, out, counts):
    """The graph neighbours of node `s` (module docstring) into `out` (room for 18);
    returns how many. `knight` adds the 16-connected moves.

    `cells` holds (start col, start row, goal col, goal row). The start is listed only
    when `with_start` (it is closed first, so only the fallback parent search needs it).

    The neighbours whose edge needs the exact traversal (the start's and the goal's,
    and those two among a cell's) go into ``out[k0:]`` as candidates, then are checked
    in their order at one call site of `collision.grid_motion_free` (walked from the
    start's side, as always: start to cell, cell to goal, start to goal) and the free
    ones kept: the same checks and the same list, with one copy of the traversal in the
    compiled code instead of five (each copy, inlined by LLVM, was optimised again in
    this function and in `grid_search`).
    """
    rows = blocked.shape[0]
    cols = blocked.shape[1]
    ncell = rows * cols
    start = ncell
    goal = ncell + 1
    k = I0  # int64 from the first pass of type inference (`pick.I0`)
    if s >= ncell:  # the start or the goal: the centres around its cell it can see
        pc = cells[0] if s == start else cells[2]
        pr = cells[1] if s == start else cells[3]
        for dr in range(-1, 2):
            for dc in range(-1, 2):
                c = pc + dc
                r = pr + dr
                if c < 0 or r < 0 or c >= cols or r >= rows or blocked[r, c] != 0:
                    continue
                out[k] = r * cols + c
                k += 1
        if s == start and abs(cells[2] - pc) <= 1 and abs(cells[3] - pr) <= 1:
            out[k] = goal
            k += 1
        k0 = I0
    else:
        r = s // cols
        c = s - r * cols
        for dr in range(-1, 2):
            nr = r + dr
            if nr < 0 or nr >= rows:
                continue
            for dc in range(-1, 2):
                nc = c + dc
                if (dc == 0 and dr == 0) or nc < 0 or nc >= cols or blocked[nr, nc] != 0:
                    continue
                if dc != 0 and dr != 0 and (blocked[r, nc] != 0 or blocked[nr, c] != 0):
                    continue  # a diagonal move passes the corner of both side cells
                out[k] = nr * cols + nc
                k += 1
        if knight:
            for j in range(8):
                dc = KNIGHT[j, 0]
                dr = KNIGHT[j, 1]
                nc = c + dc
                nr = r + dr
                if nc < 0 or nr < 0 or nc >= cols or nr >= rows or blocked[nr, nc] != 0:
                    continue
                # the two cells the move crosses between its end cells (no corner on the way)
                if abs(dc) == 2:
                    ac = c + (1 if dc > 0 else -1)
                    if blocked[r, ac] != 0 or blocked[nr, ac] != 0:
                        continue
                else:
                    ar = r + (1 if dr > 0 else -1)
                    if blocked[ar, c] != 0 or blocked[ar, nc] != 0:
                        continue
                out[k] = nr * cols + nc
                k += 1
        k0 = k
        if abs(cells[2] - c) <= 1 and abs(cells[3] - r) <= 1:
            out[k] = goal
            k += 1
        if with_start and abs(cells[0] - c) <= 1 and abs(cells[1] - r) <= 1:
            out[k] = start
            k += 1
    if k == k0:
        return k
    x = _node_x(s, cols, ncell, org, cell, sx, gx)
    y = _node_y(s, cols, ncell, org, cell, sy, gy)
    w = k0
    for j in range(k0, k):
        n = out[j]
        nx = _node_x(n, cols, ncell, org, cell, sx, gx)
        ny = _node_y(n, cols, ncell, org, cell, sy, gy)
        if n == start or s == goal:  # from the start, or to the goal: n -> s
            ax, ay, bx, by = nx, ny, x, y
        else:
            ax, ay, bx, by = x, y, nx, ny
        if _grid_motion_free(blocked, org, inv, ax, ay, bx, by, counts):
            out[w] = n
            w += 1
    return w


@njit(**JIT_PY)
def grid_search(
    blocked,
    org,
    cell,
    inv,
    sx,
    sy,
    gx,
    gy,
    any_angle,
    max_expanded,
    g,
    parent,
    state,
    verified,
    hnode,
    hkey,
    hpos,
    cells,
    nbr,
    counts,
    ctl,
    flags,
):
    """Search from (sx, sy) to (gx, gy) on `blocked` (uint8[rows, cols], 1 = obstacle) with
    origin `org`, cell size `cell` and its inverse `inv`, all in world units.

    Lazy Theta* over the 16-connected graph when `any_angle`, else A* over the
    8-connected one; it gives up once `max_expanded` nodes were expanded. The caller
    allocates, for rows * cols + 2 nodes: `g` (float64, inf), `parent` (int32, -1),
    `state` and `verified` (uint8, 0), `hnode` (int32), `hkey` (float64), `hpos` (int32,
    -1); `cells` (int64[4]: start col, start row, goal col, goal row), `nbr` (int64[18])
    and `counts` (the run counters, cells checked added); `ctl` (int64[N_CTL], the
    clock and deadline, CTL_* above) and `flags` (int64[2 or more]; the search stops
    when ``flags[1]`` is set, as a `ncrrt.RunControl`'s), both looked at every
    CHECK_EVERY expansions. Both points must lie in free cells. Returns (found, nodes
    expanded, STOP_*); the path is then `parent`'s chain from the goal (`path_length`,
    `write_path`).

    One function on purpose: the expansion loop, its lazy line-of-sight repair and the
    heap are the search's inner loop, and numba compiles them best as one frame (no
    record passed between helpers per expansion).
    """
    rows = blocked.shape[0]
    cols = blocked.shape[1]
    ncell = rows * cols
    start = ncell
    goal = ncell + 1
    size = 0
    expanded = I0  # int64 from the first pass of type inference (`pick.I0`)
    found = False
    why = STOP_DONE
    if any_angle and _grid_motion_free(blocked, org, inv, sx, sy, gx, gy, counts):
        parent[goal] = start
        g[goal] = _dist(sx, sy, gx, gy)
        found = True
    else:
        g[start] = 0.0
        parent[start] = start
        verified[start] = 1
        state[start] = OPEN
        size = heap_set(hnode, hkey, hpos, size, start, _dist(sx, sy, gx, gy))
    while size > 0:
        s = heap_pop(hnode, hkey, hpos, size)
        size -= 1
        x = _node_x(s, cols, ncell, org, cell, sx, gx)
        y = _node_y(s, cols, ncell, org, cell, sy, gy)
        if verified[s] == 0:  # Lazy Theta*: is the assumed parent really in sight?
            p = np.int64(parent[s])
            px = _node_x(p, cols, ncell, org, cell, sx, gx)
            py = _node_y(p, cols, ncell, org, cell, sy, gy)
            verified[s] = 1
            if not _grid_motion_free(blocked, org, inv, px, py, x, y, counts):
                best = math.inf
                bp = IM1
                k = neighbours(
                    blocked, org, cell, inv, sx, sy, gx, gy, cells, s, any_angle, True, nbr, counts
                )
                for j in range(k):
                    n = nbr[j]
                    if state[n] != CLOSED:
                        continue
                    d = g[n] + _dist(
                        _node_x(n, cols, ncell, org, cell, sx, gx),
                        _node_y(n, cols, ncell, org, cell, sy, gy),
                        x,
                        y,
                    )
                    if _before(d, n, best, bp):
                        best = d
                        bp = n
                if bp < 0:  # not reached: the node that generated s is a closed neighbour
                    continue
                g[s] = best
                parent[s] = bp
                size = heap_set(hnode, hkey, hpos, size, s, best + _dist(x, y, gx, gy))
                continue
        if s == goal:
            found = True
            break
        if expanded >= max_expanded:
            why = STOP_EXPANDED
            break
        if expanded % CHECK_EVERY == 0 and expanded > 0:
            if flags[1] != 0:
                why = STOP_INTERRUPTED
                break
            if ctl[CTL_CLOCK] != 0 and ctl[CTL_DEADLINE] > 0:
                call_clock(ctl[CTL_CLOCK], np.int32(ctl[CTL_CLOCK_ID]), ctl[CTL_TS:].ctypes.data)
                if ctl[CTL_TS] * 1_000_000_000 + ctl[CTL_TS + 1] >= ctl[CTL_DEADLINE]:
                    why = STOP_TIME
                    break
        state[s] = CLOSED
        expanded += 1
        p = np.int64(parent[s])
        px = _node_x(p, cols, ncell, org, cell, sx, gx)
        py = _node_y(p, cols, ncell, org, cell, sy, gy)
        k = neighbours(
            blocked, org, cell, inv, sx, sy, gx, gy, cells, s, any_angle, False, nbr, counts
        )
        for j in range(k):
            n = nbr[j]
            if state[n] == CLOSED:
                continue
            nx = _node_x(n, cols, ncell, org, cell, sx, gx)
            ny = _node_y(n, cols, ncell, org, cell, sy, gy)
            if any_angle and p != s:  # path 2: through the parent, checked when n is expanded
                cand = g[p] + _dist(px, py, nx, ny)
                via = p
            else:
                cand = g[s] + _dist(x, y, nx, ny)
                via = s
            if cand < g[n]:
                g[n] = cand
                parent[n] = via
                verified[n] = 1 if via == s else 0
                state[n] = OPEN
                size = heap_set(hnode, hkey, hpos, size, n, cand + _dist(nx, ny, gx, gy))
    return found, expanded, why


@njit(**JIT_PY)
def path_length(parent, goal, start):
    """Vertices on the chain of `parent` from `goal` back to `start`, both included."""
    m = I1  # int64 from the first pass of type inference (`pick.I0`)
    n = goal
    while n != start:
        n = parent[n]
        m += 1
    return m


@njit(**JIT_PY)
def write_path(parent, blocked, org, cell, sx, sy, gx, gy, path):
    """The world points of the chain of `parent` from the start to the goal into `path`
    (float64[path_length, 2]), each exactly as the search computed it."""
    cols = blocked.shape[1]
    ncell = blocked.shape[0] * cols
    n = ncell + 1
    for i in range(path.shape[0] - 1, -1, -1):
        path[i, 0] = _node_x(n, cols, ncell, org, cell, sx, gx)
        path[i, 1] = _node_y(n, cols, ncell, org, cell, sy, gy)
        n = parent[n]
