"""The complete grid planner (`ncrrt.gridsearch`): Lazy Theta* and octile A*.

Every returned path is re-checked three ways: with the map's exact `motion_free`, by
sampling each segment at 1/20 of a cell (a sample on a cell edge or corner touches every
cell meeting there), and by intersecting each segment with the closed square of every
cell near it. Success is compared with connectivity found here by a plain BFS with the
same motion rule (straight moves, diagonal ones only when both side cells are free), the
length with the straight distance and with the octile optimum of a plain Dijkstra, and
the whole search with a plain Python Lazy Theta* (same pop order, same length). Every
map is generated in code.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections import deque

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ncrrt import gridsearch
from ncrrt.errors import InputError
from ncrrt.gridsearch import (
    REASON_COMPONENTS,
    REASON_FOUND,
    any_angle_path,
    octile_path,
)
from ncrrt.maps import GridMap
from ncrrt.routes import shortest_route

EPS = 1e-9  # cell units: contact this close counts as touching


# ---------------------------------------------------------------- maps made here
def maze(n: int, width: int, seed: int) -> np.ndarray:
    """A perfect maze of n x n rooms with `width`-cell corridors and 1-cell walls."""
    rng = np.random.default_rng(seed)
    pitch = width + 1
    size = n * pitch + 1
    free = np.zeros((size, size), dtype=bool)
    seen = {(0, 0)}
    stack = [(0, 0)]

    def room(i, j):
        r, c = 1 + i * pitch, 1 + j * pitch
        return slice(r, r + width), slice(c, c + width)

    free[room(0, 0)] = True
    while stack:
        i, j = stack[-1]
        nxt = [
            (i + a, j + b)
            for a, b in ((0, 1), (1, 0), (0, -1), (-1, 0))
            if 0 <= i + a < n and 0 <= j + b < n and (i + a, j + b) not in seen
        ]
        if not nxt:
            stack.pop()
            continue
        a, b = nxt[int(rng.integers(len(nxt)))]
        seen.add((a, b))
        free[room(a, b)] = True
        ri, rj = room(min(i, a), min(j, b))
        if a != i:
            free[ri.stop, rj] = True
        else:
            free[ri, rj.stop] = True
        stack.append((a, b))
    return ~free


def checkerboard(rows: int, cols: int) -> np.ndarray:
    return (np.add.outer(np.arange(rows), np.arange(cols)) % 2).astype(bool)


def diagonal_wall(n: int) -> np.ndarray:
    """Blocked cells on the main diagonal: the two triangles touch only at corners."""
    return np.eye(n, dtype=bool)


def snake(rows: int, cols: int) -> np.ndarray:
    """1-cell corridors: every other row blocked but for one cell, at alternate ends."""
    b = np.zeros((rows, cols), dtype=bool)
    for k, r in enumerate(range(1, rows, 2)):
        b[r, :] = True
        b[r, cols - 1 if k % 2 == 0 else 0] = False
    return b


# ---------------------------------------------------------------- plain references
def cell_units(m: GridMap, p) -> np.ndarray:
    return (np.asarray(p, dtype=float) - m.lo) / m.cell_size


def free_cell(b: np.ndarray, c: int, r: int) -> bool:
    return 0 <= c < b.shape[1] and 0 <= r < b.shape[0] and not b[r, c]


def moves(b: np.ndarray, c: int, r: int, knight: bool = False):
    """The cells one move from free cell (c, r) under the motion rule: straight, diagonal
    when both side cells are free, and with `knight` the moves (2, 1), (1, 2), ... when
    the two cells they cross are free (as `ncrrt.routes` checks them)."""
    for dc, dr in itertools.product((-1, 0, 1), repeat=2):
        if (dc, dr) == (0, 0) or not free_cell(b, c + dc, r + dr):
            continue
        if dc and dr and not (free_cell(b, c + dc, r) and free_cell(b, c, r + dr)):
            continue
        yield c + dc, r + dr
    if knight:
        for dc, dr in itertools.product((-2, -1, 1, 2), repeat=2):
            if abs(dc) == abs(dr) or not free_cell(b, c + dc, r + dr):
                continue
            if abs(dc) == 2:
                crossed = ((c + dc // 2, r), (c + dc // 2, r + dr))
            else:
                crossed = ((c, r + dr // 2), (c + dc, r + dr // 2))
            if all(free_cell(b, *x) for x in crossed):
                yield c + dc, r + dr


def connected(b: np.ndarray, a: tuple[int, int], z: tuple[int, int]) -> bool:
    seen = {a}
    todo = deque([a])
    while todo:
        cur = todo.popleft()
        if cur == z:
            return True
        for nxt in moves(b, *cur):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    return False


def sampled_free(m: GridMap, a, b) -> bool:
    """Samples at most 1/20 of a cell apart, ends included; a sample on an edge or a
    corner touches every cell meeting there, and each touched cell must be free."""
    ua, ub = cell_units(m, a), cell_units(m, b)
    n = max(1, math.ceil(20 * float(np.hypot(*(ub - ua)))))
    for i in range(n + 1):
        p = ua + (ub - ua) * (i / n)
        axes = []
        for v in p:
            k = round(v)
            axes.append((k - 1, k) if abs(v - k) <= EPS else (math.floor(v),))
        for c, r in itertools.product(*axes):
            if not free_cell(m.blocked, c, r):
                return False
    return True


def touches(ua, ub, c: int, r: int) -> bool:
    """The segment ua-ub (cell units) meets the closed square of cell (c, r), grown by
    EPS (slab clipping)."""
    t0, t1 = 0.0, 1.0
    for q, d, lo in ((ua[0], ub[0] - ua[0], c), (ua[1], ub[1] - ua[1], r)):
        lo, hi = lo - EPS, lo + 1 + EPS
        if d == 0.0:
            if q < lo or q > hi:
                return False
            continue
        ta, tb = sorted(((lo - q) / d, (hi - q) / d))
        t0, t1 = max(t0, ta), min(t1, tb)
        if t0 > t1:
            return False
    return True


def exact_free(m: GridMap, a, b) -> bool:
    """No closed square of an obstacle cell or of a cell outside the map meets a-b."""
    ua, ub = cell_units(m, a), cell_units(m, b)
    c0, c1 = math.floor(min(ua[0], ub[0])) - 1, math.floor(max(ua[0], ub[0])) + 1
    r0, r1 = math.floor(min(ua[1], ub[1])) - 1, math.floor(max(ua[1], ub[1])) + 1
    for c in range(c0, c1 + 1):
        for r in range(r0, r1 + 1):
            if not free_cell(m.blocked, c, r) and touches(ua, ub, c, r):
                return False
    return True


def centre(m: GridMap, c: int, r: int) -> tuple[float, float]:
    return m.origin[0] + (c + 0.5) * m.cell_size, m.origin[1] + (r + 0.5) * m.cell_size


def dist(a, b) -> float:
    dx = b[0] - a[0]
    dy = b[1] - a[1]
    return math.sqrt(dx * dx + dy * dy)


class Graph:
    """The search graph of `ncrrt._kernels.anyangle`, built here: free cells as (c, r),
    the start "S" and the goal "G"; straight and diagonal moves; the start joined to the
    centres of the 3 x 3 cells around its cell it can see, those around the goal's to the
    goal, and the start to the goal when the goal's cell is one of those and in sight;
    with `knight`, the 16-connected moves too (the Lazy Theta* graph; without, the octile
    A* one)."""

    def __init__(self, m: GridMap, start, goal, knight: bool):
        self.m, self.start, self.goal = m, tuple(start), tuple(goal)
        self.knight = knight
        self.sc = m.cell_of(start)
        self.gc = m.cell_of(goal)

    def xy(self, n):
        if n == "S":
            return self.start
        if n == "G":
            return self.goal
        return centre(self.m, *n)

    def near(self, cell, other) -> bool:
        return abs(cell[0] - other[0]) <= 1 and abs(cell[1] - other[1]) <= 1

    def around(self, cell):
        for dc, dr in itertools.product((-1, 0, 1), repeat=2):
            c, r = cell[0] + dc, cell[1] + dr
            if free_cell(self.m.blocked, c, r):
                yield c, r

    def nbrs(self, n):
        m = self.m
        if n in ("S", "G"):
            p = self.xy(n)
            for cell in self.around(self.sc if n == "S" else self.gc):
                q = centre(m, *cell)
                if m.motion_free(p, q) if n == "S" else m.motion_free(q, p):
                    yield cell
            if n == "S" and self.near(self.gc, self.sc) and m.motion_free(self.start, self.goal):
                yield "G"
            return
        yield from moves(m.blocked, *n, knight=self.knight)
        here = centre(m, *n)
        if self.near(self.gc, n) and m.motion_free(here, self.goal):
            yield "G"
        if self.near(self.sc, n) and m.motion_free(self.start, here):
            yield "S"


def shortest_reference(m: GridMap, start, goal, knight: bool = False) -> float:
    """The shortest path length over `Graph` by a plain Dijkstra (inf if none): the
    octile optimum, or with `knight` the 16-connected one."""
    gr = Graph(m, start, goal, knight)
    best = {"S": 0.0}
    heap = [(0.0, 0, "S")]
    tick = itertools.count(1)
    done = set()
    while heap:
        d, _, n = heapq.heappop(heap)
        if n in done:
            continue
        if n == "G":
            return d
        done.add(n)
        for k in gr.nbrs(n):
            nd = d + dist(gr.xy(n), gr.xy(k))
            if nd < best.get(k, math.inf):
                best[k] = nd
                heapq.heappush(heap, (nd, next(tick), k))
    return math.inf


def lazy_theta_reference(m: GridMap, start, goal):
    """Lazy Theta* as the kernel runs it, in plain Python: (path, length) or (None, inf).

    Nodes are numbered as in the kernel (cells r * cols + c, start N, goal N + 1) so that
    heap ties break the same way: `heapq` over (key, node), stale entries skipped.
    """
    gr = Graph(m, start, goal, knight=True)
    cols = m.cols
    big = m.rows * cols

    def num(n):
        return big if n == "S" else big + 1 if n == "G" else n[1] * cols + n[0]

    if m.motion_free(start, goal):
        return np.array([start, goal], dtype=float), dist(start, goal)
    g = {"S": 0.0}
    parent = {"S": "S"}
    verified = {"S"}
    closed = set()
    key = {"S": dist(start, goal)}
    heap = [(key["S"], num("S"), "S")]
    while heap:
        k, _, s = heapq.heappop(heap)
        if s in closed or key.get(s) != k:
            continue
        del key[s]
        here = gr.xy(s)
        if s not in verified:
            verified.add(s)
            if not m.motion_free(gr.xy(parent[s]), here):
                best, _, bp = min(
                    (g[n] + dist(gr.xy(n), here), num(n), n) for n in gr.nbrs(s) if n in closed
                )
                g[s], parent[s] = best, bp
                key[s] = best + dist(here, goal)
                heapq.heappush(heap, (key[s], num(s), s))
                continue
        if s == "G":
            path = ["G"]
            while path[-1] != "S":
                path.append(parent[path[-1]])
            pts = np.array([gr.xy(n) for n in reversed(path)], dtype=float)
            return pts, g["G"]
        closed.add(s)
        p = parent[s]
        for n in gr.nbrs(s):
            if n in closed:
                continue
            via = p if p != s else s
            cand = g[via] + dist(gr.xy(via), gr.xy(n))
            if cand < g.get(n, math.inf):
                g[n], parent[n] = cand, via
                if via == s:
                    verified.add(n)
                else:
                    verified.discard(n)
                key[n] = cand + dist(gr.xy(n), goal)
                heapq.heappush(heap, (key[n], num(n), n))
    return None, math.inf


# ---------------------------------------------------------------- checks
def check_path(m: GridMap, res, start, goal) -> None:
    assert res.success and res.reason == REASON_FOUND
    p = res.path
    assert p.ndim == 2 and p.shape[1] == 2 and len(p) >= 2
    assert tuple(p[0]) == tuple(map(float, start)) and tuple(p[-1]) == tuple(map(float, goal))
    for a, b in itertools.pairwise(p):
        assert m.motion_free(a, b), (a, b)
        assert sampled_free(m, a, b), (a, b)
        assert exact_free(m, a, b), (a, b)
    length = float(np.sum(np.hypot(*np.diff(p, axis=0).T)))
    assert res.length == pytest.approx(length, rel=1e-12)
    tol = 1e-9 * m.cell_size * (1 + length / m.cell_size)
    assert res.length >= dist(start, goal) - tol


def point_in(m: GridMap, cell, offset) -> tuple[float, float]:
    c, r = cell
    return m.origin[0] + (c + offset[0]) * m.cell_size, m.origin[1] + (r + offset[1]) * m.cell_size


# ---------------------------------------------------------------- property tests
KINDS = ("random", "checkerboard", "diagonal", "snake", "maze")


@st.composite
def grid_query(draw):
    kind = draw(st.sampled_from(KINDS))
    rows = draw(st.integers(2, 11))
    cols = draw(st.integers(2, 11))
    if kind == "random":
        density = draw(st.sampled_from((0.15, 0.3, 0.45, 0.6)))
        seed = draw(st.integers(0, 2**31))
        b = np.random.default_rng(seed).random((rows, cols)) < density
    elif kind == "checkerboard":
        b = checkerboard(rows, cols)
        r0, c0 = draw(st.integers(0, rows - 1)), draw(st.integers(0, cols - 1))
        b[r0:, c0:] = False  # a free block beside the checkerboard
    elif kind == "diagonal":
        b = diagonal_wall(max(rows, cols))
    elif kind == "snake":
        b = snake(rows, cols)
    else:
        b = maze(draw(st.integers(1, 4)), draw(st.integers(1, 2)), draw(st.integers(0, 99)))
    flips = draw(st.lists(st.tuples(st.integers(0, 50), st.integers(0, 50)), max_size=4))
    for r, c in flips:
        b[r % b.shape[0], c % b.shape[1]] ^= True
    free = [(c, r) for r, c in zip(*np.nonzero(~b), strict=True)]
    if not free:
        b[0, 0] = False
        free = [(0, 0)]
    cell_size = draw(st.sampled_from((1.0, 0.05, 2.5)))
    origin = draw(st.sampled_from(((0.0, 0.0), (-3.2, 7.9), (100.0, -0.35))))
    m = GridMap(b, cell_size=cell_size, origin=origin)
    offset = st.one_of(
        st.just((0.5, 0.5)), st.tuples(st.floats(0.001, 0.999), st.floats(0.001, 0.999))
    )
    sc, gc = draw(st.sampled_from(free)), draw(st.sampled_from(free))
    return m, point_in(m, sc, draw(offset)), point_in(m, gc, draw(offset))


@given(grid_query())
def test_found_exactly_when_connected(q):
    m, start, goal = q
    res = any_angle_path(m, start, goal)
    joined = connected(m.blocked, m.cell_of(start), m.cell_of(goal))
    assert res.success == joined
    if not joined:
        assert res.reason == REASON_COMPONENTS and res.expanded == 0
        assert res.path.shape == (0, 2) and res.length == math.inf
        # the search itself agrees, without the components check
        s, g = np.asarray(start, float), np.asarray(goal, float)
        assert gridsearch._run(m, s, g, True, 10**9)[0] is None
        assert gridsearch._run(m, s, g, False, 10**9)[0] is None
        return
    check_path(m, res, start, goal)
    tol = 1e-9 * (res.length + m.cell_size)
    best = shortest_reference(m, start, goal)
    best16 = shortest_reference(m, start, goal, knight=True)
    assert res.length <= best16 + tol and best16 <= best + tol
    assert res.length <= shortest_route(m, start, goal)[0] + tol
    oct_ = octile_path(m, start, goal)
    check_path(m, oct_, start, goal)
    assert oct_.length == pytest.approx(best, rel=1e-12)


@given(grid_query())
def test_same_as_plain_lazy_theta(q):
    m, start, goal = q
    res = any_angle_path(m, start, goal)
    path, length = lazy_theta_reference(m, start, goal)
    if path is None:
        assert not res.success
        return
    assert res.success
    assert res.length == pytest.approx(length, rel=1e-12)
    np.testing.assert_allclose(res.path, path, rtol=0, atol=1e-12 * (1 + np.abs(path).max()))


# ---------------------------------------------------------------- examples
def test_open_map_is_one_straight_segment():
    m = GridMap(np.zeros((10, 12), dtype=bool))
    res = any_angle_path(m, (0.3, 0.7), (11.6, 9.2))
    check_path(m, res, (0.3, 0.7), (11.6, 9.2))
    assert len(res.path) == 2 and res.length == pytest.approx(math.hypot(11.3, 8.5))


def test_start_equals_goal():
    m = GridMap(snake(5, 5))
    res = any_angle_path(m, (2.5, 0.5), (2.5, 0.5))
    assert res.success and res.length == 0.0 and len(res.path) == 2


def test_wraps_a_wall_corner_without_touching_it():
    b = np.zeros((9, 9), dtype=bool)
    b[0:6, 4] = True  # a wall from the top; the path bends round its end
    m = GridMap(b)
    start, goal = (1.5, 1.5), (7.5, 1.5)
    res = any_angle_path(m, start, goal)
    check_path(m, res, start, goal)
    # it bends round the wall's end at cell centres, never on the wall's corner
    assert len(res.path) >= 3 and res.path[1:-1, 1].max() > 6
    assert np.all((res.path[1:-1] % 1.0) == 0.5)
    assert res.length < octile_path(m, start, goal).length


@pytest.mark.parametrize(
    "start, goal",
    [((3.0, 2.5), (9.5, 6.0)), ((3.0, 2.0), (9.0, 6.0)), ((2.0, 7.3), (9.0, 1.0))],
)
def test_ends_on_cell_edges_and_free_corners(start, goal):
    b = np.zeros((9, 12), dtype=bool)
    b[3:6, 5:7] = True  # a block between them; the ends touch only free cells
    m = GridMap(b)
    res = any_angle_path(m, start, goal)
    check_path(m, res, start, goal)
    assert res.length <= shortest_reference(m, start, goal, knight=True) + 1e-9


def test_diagonal_pinch_is_no_path():
    b = np.ones((4, 4), dtype=bool)
    b[0:2, 0:2] = False
    b[2:4, 2:4] = False
    b[1, 1] = False
    b[2, 2] = False  # cells (1, 1) and (2, 2) touch only at a corner
    m = GridMap(b)
    res = any_angle_path(m, (0.5, 0.5), (3.5, 3.5))
    assert not res.success and res.reason == REASON_COMPONENTS
    assert not m.motion_free((1.5, 1.5), (2.5, 2.5))


def test_snake_of_one_cell_corridors():
    m = GridMap(snake(21, 15))
    start, goal = (0.5, 0.5), (14.5, 20.5)
    res = any_angle_path(m, start, goal)
    check_path(m, res, start, goal)
    assert res.length <= shortest_reference(m, start, goal) + 1e-9


@pytest.mark.parametrize("width", [1, 2, 3])
def test_mazes_against_routes(width):
    m = GridMap(maze(8, width, seed=width))
    rng = np.random.default_rng(width)
    free = np.argwhere(~m.blocked)
    for _ in range(5):
        (r0, c0), (r1, c1) = free[rng.integers(len(free), size=2)]
        start = point_in(m, (c0, r0), rng.uniform(0.01, 0.99, 2))
        goal = point_in(m, (c1, r1), rng.uniform(0.01, 0.99, 2))
        res = any_angle_path(m, start, goal)
        check_path(m, res, start, goal)
        route, _ = shortest_route(m, start, goal)
        assert res.length <= route + 1e-9
        assert res.length <= octile_path(m, start, goal).length + 1e-9


def test_world_units_scale_the_cell_answer():
    b = maze(6, 2, seed=3)
    unit = GridMap(b)
    ros = GridMap(b, cell_size=0.05, origin=(-3.2, 7.9), y_up=True, units="m")
    start, goal = (1.3, 1.6), (16.2, 16.8)
    a = any_angle_path(unit, start, goal)
    w = any_angle_path(ros, *(np.array(p) * 0.05 + ros.lo for p in (start, goal)))
    check_path(ros, w, *(np.array(p) * 0.05 + ros.lo for p in (start, goal)))
    # equal lengths; the paths may differ where rounding breaks a tie the other way
    assert w.length == pytest.approx(0.05 * a.length, rel=1e-9)


def test_movingai_and_image_maps(tmp_path):
    from ncrrt import load_map

    rows = ["." * 12 for _ in range(8)]
    rows[3] = "@@@@@@@@@@.."
    rows[5] = "..@@@@@@@@@@"
    p = tmp_path / "z.map"
    p.write_text(f"type octile\nheight {len(rows)}\nwidth {len(rows[0])}\nmap\n" + "\n".join(rows))
    m = load_map(str(p))
    start, goal = (0.5, 0.5), (0.5, 7.5)
    res = any_angle_path(m, start, goal)
    check_path(m, res, start, goal)
    from PIL import Image

    img = np.full((8, 12), 255, np.uint8)
    img[3, :10] = 0
    Image.fromarray(img).save(tmp_path / "z.png")
    mi = load_map(str(tmp_path / "z.png"))
    res = any_angle_path(mi, (0.5, 0.5), (0.5, 7.5))
    check_path(mi, res, (0.5, 0.5), (0.5, 7.5))


def test_disconnected_512_answered_fast():
    whole = snake(512, 512)  # 1-cell corridors
    b = whole.copy()
    b[:, 256] = True
    m = GridMap(b)
    free = np.argwhere(~b)
    left = free[free[:, 1] < 256]
    right = free[free[:, 1] > 256]
    rng = np.random.default_rng(0)
    for _ in range(5):
        (r0, c0), (r1, c1) = left[rng.integers(len(left))], right[rng.integers(len(right))]
        res = any_angle_path(m, (c0 + 0.5, r0 + 0.5), (c1 + 0.5, r1 + 0.5))
        assert not res.success and res.reason == REASON_COMPONENTS
        assert res.time_s < 0.1
    # before the cut it is one corridor: a query four turns long is solved
    mw = GridMap(whole)
    res = any_angle_path(mw, (3.5, 0.5), (5.5, 8.5))
    check_path(mw, res, (3.5, 0.5), (5.5, 8.5))
    assert res.length > 4 * 511


def test_expansion_budget():
    m = GridMap(snake(21, 15))
    start, goal = (0.5, 0.5), (14.5, 20.5)
    full = any_angle_path(m, start, goal)
    cut = any_angle_path(m, start, goal, max_expanded=full.expanded // 2)
    assert not cut.success and cut.reason == gridsearch.REASON_BUDGET
    assert cut.expanded == full.expanded // 2
    exact = any_angle_path(m, start, goal, max_expanded=full.expanded)
    check_path(m, exact, start, goal)
    assert exact.length == full.length
    assert not any_angle_path(m, start, goal, max_expanded=full.expanded - 1).success
    full8 = octile_path(m, start, goal)
    check_path(m, octile_path(m, start, goal, max_expanded=full8.expanded), start, goal)
    for bad in (0, -3, 2.5, True, "10"):
        with pytest.raises(InputError, match="max_expanded"):
            any_angle_path(m, start, goal, max_expanded=bad)


def test_components_kept_per_map():
    m = GridMap(diagonal_wall(5))
    assert gridsearch.components(m) is gridsearch.components(m)
    assert gridsearch.components(m).max() == 2


@pytest.mark.parametrize(
    "start, message",
    [
        ((1.5, 1.5), "obstacle"),
        ((-0.5, 0.5), "outside"),
        ((float("nan"), 0.5), "not finite"),
        ((0.5,), "coordinates"),
        ("ab", "sequence of numbers"),
        ((1.0, 2.0), "corner"),
    ],
)
def test_bad_input(start, message):
    m = GridMap(np.eye(3, dtype=bool))
    with pytest.raises(InputError, match=message):
        any_angle_path(m, start, (2.5, 0.5))
    with pytest.raises(InputError, match=message):
        octile_path(m, (2.5, 0.5), start)


def test_not_a_grid_map():
    with pytest.raises(InputError, match="GridMap"):
        any_angle_path(np.zeros((3, 3), dtype=bool), (0.5, 0.5), (1.5, 1.5))
