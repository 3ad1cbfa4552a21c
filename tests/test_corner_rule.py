"""The corner rule (SPEC section 1): cells are closed squares, so a motion that touches a
blocked cell anywhere, along an edge or at a corner, is not free, and the outside of the
map counts as blocked. The traversal, the start and goal check, `path_clearance`, the
simplifier, the any-angle search and every built-in planner follow it.

The oracles here are brute force, in exact arithmetic (Fractions) and independent of the
kernels and of `reference.segment_cells`: a slab test of the segment against every
closed square near it, and the segment probed at every grid-line crossing and between
them. The grids are built to hit corners and edges: checkerboards, diagonal pinches,
staircases, and points, steps and queries on a quarter-cell lattice.
"""

from __future__ import annotations

import itertools
import math
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import ncrrt
from ncrrt import InputError
from ncrrt._kernels import collision

from . import reference as ref

F = Fraction


# ---------------------------------------------------------------- brute-force oracles
def _meets_square(a, b, c, r) -> bool:
    """Segment a-b meets the closed square [c, c+1] x [r, r+1] (exact slab test)."""
    t0, t1 = F(0), F(1)
    for p0, p1, lo in ((F(a[0]), F(b[0]), c), (F(a[1]), F(b[1]), r)):
        d = p1 - p0
        if d == 0:
            if p0 < lo or p0 > lo + 1:
                return False
            continue
        ta, tb = (lo - p0) / d, (lo + 1 - p0) / d
        t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
        if t0 > t1:
            return False
    return True


def _padded(blocked):
    """The grid with a ring of blocked cells around it: cell (c, r) at [r + 1, c + 1]."""
    return np.pad(np.asarray(blocked, bool), 1, constant_values=True)


def slab_free(blocked, a, b) -> bool:
    """The corner rule by brute force: no blocked square, and no square of the ring
    outside the map, meets segment a-b (cell size 1, origin 0)."""
    rows, cols = blocked.shape
    if not all(0 <= F(p[0]) <= cols and 0 <= F(p[1]) <= rows for p in (a, b)):
        return False  # an end outside the map
    pad = _padded(blocked)
    # every square that meets the segment's bounding box: [r, r + 1] meets [y0, y1]
    # when r + 1 >= y0 and r <= y1 (no other square can meet the segment)
    for r in range(math.ceil(min(a[1], b[1])) - 1, math.floor(max(a[1], b[1])) + 1):
        for c in range(math.ceil(min(a[0], b[0])) - 1, math.floor(max(a[0], b[0])) + 1):
            if pad[r + 1, c + 1] and _meets_square(a, b, c, r):
                return False
    return True


def probe_free(blocked, a, b) -> bool:
    """The corner rule by probing: the segment at each grid-line crossing, its ends and
    the midpoints between (between crossings it stays inside one open cell or runs along
    one line); a probe on an edge touches the cells on both sides, on a corner all four."""
    rows, cols = blocked.shape
    x0, y0, x1, y1 = (F(v) for v in (*a, *b))
    ts = {F(0), F(1)}
    for p0, p1 in ((x0, x1), (y0, y1)):
        if p1 != p0:
            for g in range(math.ceil(min(p0, p1)), math.floor(max(p0, p1)) + 1):
                ts.add((g - p0) / (p1 - p0))
    ts = sorted(ts)
    ts += [(u + v) / 2 for u, v in itertools.pairwise(ts)]
    for t in ts:
        x, y = x0 + (x1 - x0) * t, y0 + (y1 - y0) * t
        cs = {math.floor(x)} | ({int(x) - 1} if x.denominator == 1 else set())
        rs = {math.floor(y)} | ({int(y) - 1} if y.denominator == 1 else set())
        for c in cs:
            for r in rs:
                if not (0 <= c < cols and 0 <= r < rows) or blocked[r, c]:
                    return False
    return True


def _d2_point_segment(p, a, b):
    px, py, ax, ay, bx, by = (F(v) for v in (*p, *a, *b))
    dx, dy = bx - ax, by - ay
    dd = dx * dx + dy * dy
    t = F(0) if dd == 0 else min(F(1), max(F(0), ((px - ax) * dx + (py - ay) * dy) / dd))
    ex, ey = ax + t * dx - px, ay + t * dy - py
    return ex * ex + ey * ey


def _d2_point_square(p, c, r):
    px, py = F(p[0]), F(p[1])
    dx = max(c - px, F(0), px - (c + 1))
    dy = max(r - py, F(0), py - (r + 1))
    return dx * dx + dy * dy


def brute_clearance(blocked, path) -> float:
    """Least distance from the polyline to a blocked square or the outside ring, from the
    exact squared distances (disjoint convex shapes: their nearest points include a
    vertex of one of them)."""
    pad = _padded(blocked)
    best = None
    segs = [(path[0], path[0])] if len(path) == 1 else list(itertools.pairwise(path))
    for a, b in segs:
        for rr, cc in np.argwhere(pad):
            c, r = int(cc) - 1, int(rr) - 1
            if _meets_square(a, b, c, r):
                return 0.0
            d2 = min(_d2_point_square(a, c, r), _d2_point_square(b, c, r))
            for q in ((c, r), (c + 1, r), (c, r + 1), (c + 1, r + 1)):
                d2 = min(d2, _d2_point_segment(q, a, b))
            best = d2 if best is None else min(best, d2)
    return math.sqrt(best)


# ---------------------------------------------------------------- grids and points
def checkerboard(rows, cols, phase=0):
    r, c = np.indices((rows, cols))
    return (r + c) % 2 == phase


def staircase(n):
    """Blocked cells on the diagonal: each pair of neighbours touches only at a corner."""
    return np.eye(n, dtype=bool)


@st.composite
def grids(draw, lo=4, hi=10):
    rows, cols = draw(st.integers(lo, hi)), draw(st.integers(lo, hi))
    kind = draw(st.sampled_from(["random", "checker", "pinches", "stairs", "walls"]))
    if kind == "checker":
        b = checkerboard(rows, cols, draw(st.integers(0, 1)))
        holes = draw(st.lists(st.tuples(st.integers(0, rows - 1), st.integers(0, cols - 1))))
        for r, c in holes:  # free some cells: corridors of touching corners
            b[r, c] = False
    elif kind == "stairs":
        b = np.zeros((rows, cols), bool)
        n = min(rows, cols)
        b[:n, :n] = staircase(n)[:, ::-1] if draw(st.booleans()) else staircase(n)
    else:
        density = draw(st.sampled_from([0.0, 0.15, 0.3]))
        flat = draw(st.lists(st.floats(0, 1), min_size=rows * cols, max_size=rows * cols))
        b = np.array(flat).reshape(rows, cols) < density
        if kind == "pinches":  # 2 x 2 blocks that meet only at their centre
            for _ in range(draw(st.integers(1, 4))):
                r, c = draw(st.integers(0, rows - 2)), draw(st.integers(0, cols - 2))
                d = draw(st.booleans())
                b[r : r + 2, c : c + 2] = [[d, not d], [not d, d]]
        elif kind == "walls":  # a wall along a grid line, as maps drawn on a lattice have
            r = draw(st.integers(1, rows - 1))
            b[r, draw(st.integers(0, cols - 1)) :] = True
    return b


def lattice_points(rows, cols, q=4, inside=False):
    """Points on the 1/q-cell lattice of the closed map (its edge too, unless `inside`)."""
    k0 = 1 if inside else 0
    xs = st.integers(k0, q * cols - k0).map(lambda k: k / q)
    ys = st.integers(k0, q * rows - k0).map(lambda k: k / q)
    return st.tuples(xs, ys)


@st.composite
def lattice_cases(draw):
    b = draw(grids())
    rows, cols = b.shape
    pts = lattice_points(rows, cols)
    a = draw(pts)
    kind = draw(st.sampled_from(["any", "row", "col", "diag", "point"]))
    if kind == "any":
        c = draw(pts)
    elif kind == "point":
        c = a
    else:  # along a grid line or a diagonal through lattice corners
        k = draw(st.integers(-4 * max(rows, cols), 4 * max(rows, cols))) / 4
        c = {"row": (a[0] + k, a[1]), "col": (a[0], a[1] + k), "diag": (a[0] + k, a[1] + k)}[kind]
        c = (min(max(c[0], 0.0), cols), min(max(c[1], 0.0), rows))
    return b, a, c


def kernel_free(blocked, a, b, cell=1.0, origin=(0.0, 0.0)) -> bool:
    m = ncrrt.GridMap(blocked, cell_size=cell, origin=origin)
    to_world = [tuple(np.array(p) * cell + np.array(origin)) for p in (a, b)]
    return m.motion_free(*to_world)


# ---------------------------------------------------------------- the oracles agree
def test_the_oracles_on_hand_made_cases():
    b = np.zeros((3, 3), bool)
    b[0, 1] = True  # cell col 1, row 0: its bottom edge is the line y = 1, x in [1, 2]
    for free in (slab_free, probe_free):
        assert free(b, (0.5, 1.5), (2.5, 1.5))
        assert not free(b, (0.5, 1.0), (2.5, 1.0))  # along its bottom edge
        assert not free(b, (0.5, 2.0), (1.0, 1.0))  # ends on its corner
        assert not free(b, (0.5, 0.0), (0.5, 2.0))  # an end on the map's edge
        assert not free(b, (0.5, 1.5), (2.0, 0.5))  # enters it
        assert free(b, (0.25, 0.5), (0.75, 2.5))
    pinch = np.array([[True, False], [False, True]])
    assert not slab_free(pinch, (1.5, 0.5), (0.5, 1.5))  # through the shared corner
    assert not probe_free(pinch, (1.5, 0.5), (0.5, 1.5))
    assert brute_clearance(b, [(0.5, 2.5)]) == 0.5
    assert brute_clearance(b, [(0.5, 1.5), (2.5, 1.5)]) == 0.5
    assert brute_clearance(b, [(0.5, 1.0), (0.9, 1.0)]) == pytest.approx(0.1)


def test_the_reference_restates_the_kernels_margin():
    assert ref.EDGE_EPS == collision.EDGE_EPS and ref.TOUCH_REL == collision.TOUCH_REL
    for cols, rows in ((1, 1), (7, 300), (10**6, 3)):
        assert ref.touch_margin(cols, rows) == collision.touch_margin(cols, rows)


# a coordinate: on the quarter-cell lattice (edges, corners), any float, or just off
# a grid line (within a margin of it); the margin: none, the traversal's, any, a Fraction
coords = st.one_of(
    st.integers(-8, 48).map(lambda q: q / 4),
    st.floats(-2, 12, allow_nan=False),
    st.tuples(st.integers(-1, 11), st.sampled_from([-1e-9, -2e-12, 2e-12, 1e-9])).map(sum),
)
margins = st.one_of(
    st.sampled_from([0, ref.touch_margin(15, 15), ref.touch_margin(10**6, 3), 0.5]),
    st.floats(0, 1, allow_nan=False),
    st.fractions(0, 1, max_denominator=1000),
)


@given(st.tuples(coords, coords), st.tuples(coords, coords), margins)
def test_the_integer_segment_cells_are_the_fractions_ones(a, b, margin):
    """`reference.segment_cells` (integers, which the tests use) gives the cells of its
    definition, `segment_cells_fractions`, both ways along the segment."""
    want = ref.segment_cells_fractions(a, b, margin)
    assert ref.segment_cells(a, b, margin) == want
    assert ref.segment_cells(b, a, margin) == want


@given(lattice_cases())
def test_traversal_is_the_corner_rule_on_lattice_segments(case):
    blocked, a, b = case
    want = slab_free(blocked, a, b)
    assert probe_free(blocked, a, b) == want
    assert ref.segment_free_exact(blocked, a, b) == want
    assert kernel_free(blocked, a, b) == want
    assert kernel_free(blocked, b, a) == want


@given(lattice_cases(), st.sampled_from([0.25, 0.5, 2.0, 0.05]), st.sampled_from([-3.0, 0.0, 7.5]))
def test_traversal_in_world_units(case, cell, shift):
    blocked, a, b = case
    if cell == 0.05:  # not a binary fraction: the lattice points round; still sound
        if kernel_free(blocked, a, b, cell, (shift, -shift)):
            assert slab_free(blocked, a, b) or not ref.segment_free_exact(blocked, a, b, 1e-6)
        return
    assert kernel_free(blocked, a, b, cell, (shift, -shift)) == slab_free(blocked, a, b)


floats = st.floats(0, 1, allow_nan=False)


@given(grids(), st.tuples(floats, floats, floats, floats))
def test_traversal_is_sound_and_tight_on_any_segment(blocked, u):
    rows, cols = blocked.shape
    a, b = (u[0] * cols, u[1] * rows), (u[2] * cols, u[3] * rows)
    got = kernel_free(blocked, a, b)
    if got:  # never less careful than the rule
        assert slab_free(blocked, a, b)
    else:  # and more careful only within twice its margin of an obstacle or the edge
        assert not ref.segment_free_exact(blocked, a, b, 2 * ref.touch_margin(cols, rows))
    assert got == ref.segment_free_exact(blocked, a, b)


def test_hand_made_corners_and_edges():
    b = np.zeros((4, 5), bool)
    b[1, 2] = True  # cell col 2, row 1: the square [2, 3] x [1, 2]
    m = ncrrt.GridMap(b)
    refused = [
        ((0.5, 1.0), (4.5, 1.0)),  # along its top edge
        ((0.5, 2.0), (4.5, 2.0)),  # along its bottom edge
        ((2.0, 0.5), (2.0, 3.5)),  # along its left edge
        ((3.0, 3.5), (3.0, 0.5)),  # along its right edge, the other way
        ((1.5, 0.5), (3.5, 2.5)),  # through its corners (2, 1) and (3, 2)
        ((1.0, 3.0), (4.0, 0.0)),  # through its corner (3, 1) only, from lattice points
        ((0.5, 0.5), (2.0, 1.0)),  # ends on its corner
        ((3.5, 3.5), (2.5, 2.0)),  # ends on its edge
        ((2.5, 1.5), (2.5, 1.5)),  # a point inside it
        ((0.5, 0.0), (4.5, 0.5)),  # starts on the map's edge
        ((0.5, 0.5), (5.0, 0.5)),  # ends on it
    ]
    for a, c in refused:
        assert not m.motion_free(a, c), (a, c)
        assert not slab_free(b, a, c)
    allowed = [
        ((0.5, 0.99), (4.5, 0.99)),
        ((1.99, 0.5), (1.99, 3.5)),
        ((1.5, 0.5), (2.5, 0.75)),
        ((0.5, 3.5), (4.5, 3.5)),
        ((1e-6, 1e-6), (4.99, 3.99)),  # near the map's corners, across free cells only
    ]
    for a, c in allowed:
        assert m.motion_free(a, c) == slab_free(b, a, c), (a, c)
    assert m.motion_free((0.5, 0.5), (4.5, 0.5))


def test_long_motions_on_a_long_grid_keep_the_margin():
    b = np.zeros((4, 100_000), bool)
    b[1, 77_777] = True  # the square [77777, 77778] x [1, 2]
    m = ncrrt.GridMap(b)
    e = collision.touch_margin(100_000, 4)
    for y, free in ((2.0, False), (2.0 + e / 2, False), (2.0 + 4 * e, True), (1e-3 + 2, True)):
        assert m.motion_free((0.5, y), (99_999.5, y)) == free, y
        assert m.motion_free((99_999.5, y), (0.5, y + 1e-300)) == free, y  # all but flat
    for dy in (1e-3, 1e-7):  # a slight slope that reaches the square's corner (77778, 2)
        x = 77_778.0
        assert not m.motion_free((x - 50_000, 2.0 + 50_000 * dy), (x + 20_000, 2.0 - 20_000 * dy))
    assert m.motion_free((0.5, 3.5), (99_999.5, 0.5)) == slab_free(b, (0.5, 3.5), (99_999.5, 0.5))


def test_checkerboard_diagonals_touch_every_corner():
    b = checkerboard(8, 8)  # blocked where col + row is even: (0, 0), (1, 1), ...
    m = ncrrt.GridMap(b)
    assert not m.motion_free((1.5, 0.5), (7.5, 6.5))  # free cells joined at corners only
    for k in range(1, 8):  # every grid line of it touches blocked cells
        assert not m.motion_free((0.5, k), (7.5, k))
        assert not m.motion_free((k, 0.5), (k, 7.5))


def test_start_and_goal_follow_the_rule_on_the_lattice():
    b = np.zeros((5, 6), bool)
    b[2, 3] = True
    b[0, 0] = True
    m = ncrrt.GridMap(b)
    for k, j in itertools.product(range(0, 4 * 6 + 1), range(0, 4 * 5 + 1)):
        p = (k / 4, j / 4)
        ok = slab_free(b, p, p)
        assert (m.touched_cell(p) is None) == ok, p
        if ok:
            ncrrt.core.check_point("start", p, m)
        else:
            with pytest.raises(InputError, match="start"):
                ncrrt.core.check_point("start", p, m)
    with pytest.raises(InputError, match=r"lies on a cell edge that touches an obstacle"):
        ncrrt.plan(m, (3.5, 3.0), (5.5, 4.5), planner="rrt-basic")
    with pytest.raises(InputError, match=r"goal \(4, 2\) lies on a cell corner"):
        ncrrt.plan(m, (5.5, 4.5), (4, 2), planner="rrt-basic")
    with pytest.raises(InputError, match=r"goal \(2.5, 0\) lies on a cell edge that touches outs"):
        ncrrt.core.check_point("goal", (2.5, 0.0), m)


@given(grids(), st.data())
def test_path_clearance_is_the_brute_force_distance(blocked, data):
    rows, cols = blocked.shape
    n = data.draw(st.integers(1, 4))
    path = [data.draw(lattice_points(rows, cols)) for _ in range(n)]
    got = ncrrt.GridMap(blocked).path_clearance(path)
    want = brute_clearance(blocked, path)
    assert got == pytest.approx(want, rel=1e-9, abs=1e-12)
    assert (got == 0.0) == (want == 0.0)
    segs = [(path[0], path[0])] if n == 1 else list(itertools.pairwise(path))
    assert (want > 0) == all(slab_free(blocked, a, c) for a, c in segs)


def test_path_clearance_in_world_units_and_inflated():
    b = np.zeros((6, 6), bool)
    b[2, 2] = True
    m = ncrrt.GridMap(b, cell_size=0.5, origin=(-1.0, 2.0))
    w = lambda x, y: (-1.0 + 0.5 * x, 2.0 + 0.5 * y)  # noqa: E731 - cell to world
    assert m.path_clearance([w(0.5, 2.0), w(5.5, 2.0)]) == 0.0  # along its top edge
    assert m.path_clearance([w(0.5, 1.5), w(5.5, 1.5)]) == pytest.approx(0.25)
    assert m.inflate(0.1).path_clearance([w(0.5, 1.5), w(5.5, 1.5)]) == pytest.approx(0.25)


# ---------------------------------------------------------------- the simplifier
def test_simplify_does_not_cut_along_an_edge_or_through_a_pinch():
    b = np.zeros((4, 6), bool)
    b[1, 2:4] = True  # a block whose bottom edge lies on y = 2
    m = ncrrt.GridMap(b)
    raw = np.array([(0.5, 2.0), (1.5, 2.5), (4.5, 2.5), (5.5, 2.0)])  # around, below it
    assert not m.motion_free(raw[0], raw[-1])  # the straight line runs along the edge
    for seed in range(5):
        s = ncrrt.simplify(raw, m, seed=seed, smooth=bool(seed % 2))
        assert all(slab_free(b, p, q) for p, q in itertools.pairwise(s)), s
        assert m.path_clearance(s) > 0
    pinch = np.zeros((4, 4), bool)
    pinch[1, 2] = pinch[2, 1] = True  # cells (2, 1) and (1, 2) meet at the corner (2, 2)
    m = ncrrt.GridMap(pinch)
    raw = np.array([(1.5, 1.5), (1.5, 0.5), (3.5, 0.5), (3.5, 2.5), (2.5, 2.5)])
    assert all(slab_free(pinch, p, q) for p, q in itertools.pairwise(raw))
    for seed in range(5):
        s = ncrrt.simplify(raw, m, seed=seed, shortcuts=200, smooth=bool(seed % 2))
        assert all(slab_free(pinch, p, q) for p, q in itertools.pairwise(s)), s
        np.testing.assert_array_equal(s[[0, -1]], raw[[0, -1]])


# ---------------------------------------------------------------- any-angle search
@settings(max_examples=30)
@given(grids(), st.data())
def test_any_angle_paths_follow_the_rule(blocked, data):
    rows, cols = blocked.shape
    pts = lattice_points(rows, cols, q=2, inside=True)
    s, g = data.draw(pts), data.draw(pts)
    m = ncrrt.GridMap(blocked)
    assume(slab_free(blocked, s, s) and slab_free(blocked, g, g))
    for search in (ncrrt.any_angle_path, ncrrt.octile_path):
        res = search(m, s, g)
        if res.success:
            assert all(slab_free(blocked, p, q) for p, q in itertools.pairwise(res.path))


# ---------------------------------------------------------------- every planner
GRID_PLANNERS = list(ncrrt.planners())


@st.composite
def lattice_queries(draw):
    """A grid, a start and goal on the half-cell lattice (cell centres, edges, corners;
    often in one row, one column or on one diagonal, where motions run along grid lines
    and through corners) and a lattice step."""
    b = draw(grids(6, 12))
    rows, cols = b.shape
    pts = lattice_points(rows, cols, q=2, inside=True)
    s = draw(pts)
    line = draw(st.sampled_from(["any", "row", "col", "diag"]))
    g = draw(pts)
    if line == "row":
        g = (g[0], s[1])
    elif line == "col":
        g = (s[0], g[1])
    elif line == "diag":
        k = min(cols - s[0], rows - s[1]) - 0.5
        g = (s[0] + k, s[1] + k) if k > 0 else g
    step = draw(st.sampled_from([0.5, 1.0, 1.5, 2.0, 3.0]))
    return b, s, g, step


def _tree_edges(nodes, parents):
    return [(nodes[int(p)], nodes[i]) for i, p in enumerate(parents) if p >= 0]


@pytest.mark.parametrize("planner", GRID_PLANNERS)
@settings(max_examples=6)
@given(case=lattice_queries(), seed=st.integers(0, 2**31))
def test_every_planner_follows_the_rule_on_lattice_queries(planner, case, seed):
    blocked, start, goal, step = case
    m = ncrrt.GridMap(blocked)
    ends_ok = slab_free(blocked, start, start) and slab_free(blocked, goal, goal)
    search = ncrrt.get_planner(planner).search  # lazy-theta: no step, its "tree" is the path
    kw = {"max_iterations": 300} if search else {"step": step, "max_iterations": 300}
    if not ends_ok:
        with pytest.raises(InputError, match=r"start|goal"):
            ncrrt.plan(m, start, goal, planner=planner, seed=seed, **kw)
        return
    r = ncrrt.plan(m, start, goal, planner=planner, seed=seed, simplify=True, **kw)
    for nodes, parents in ((r.nodes, r.parents), (r.nodes2, r.parents2)):
        for a, b in _tree_edges(nodes, parents):
            assert search or np.linalg.norm(b - a) <= step * (1 + 1e-12)
            assert slab_free(blocked, a, b), (planner, a.tolist(), b.tolist())
    if not r.success:
        return
    np.testing.assert_array_equal(r.path[0], start)
    np.testing.assert_array_equal(r.path[-1], goal)
    for path in (r.path, r.simplified_path):
        np.testing.assert_array_equal(path[[0, -1]], r.path[[0, -1]])
        assert all(slab_free(blocked, a, b) for a, b in itertools.pairwise(path)), planner
        assert m.path_clearance(path) > 0


@pytest.mark.parametrize("planner", ["rrt-goal-bias", "rrt-blossom-connect", "rrt-connect"])
def test_goal_steps_along_a_wall_edge_are_refused(planner):
    """The goal lies on the line of a wall's edge: goal-directed EXTENDs and CONNECTs run
    along that edge, and every one of them is refused; the path goes round."""
    b = np.zeros((8, 12), bool)
    b[2, 3:9] = True  # row 2, cols 3..8: its bottom edge is y = 3
    m = ncrrt.GridMap(b)
    for seed in range(3):
        r = ncrrt.plan(m, (1.5, 3.0), (10.5, 3.0), planner=planner, seed=seed, step=1.0)
        assert r.success
        assert len(r.path) > 2 and not m.motion_free(r.path[0], r.path[-1])
        assert all(slab_free(b, p, q) for p, q in itertools.pairwise(r.path))
