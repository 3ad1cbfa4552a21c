"""The grid's clearance field and the motion check it certifies (`_kernels.collision`):
the field against a brute-force chessboard distance, and the certified check against the
exact walk, answer for answer, on random segments and on segments placed to touch, or
nearly touch, a blocked cell where the certificate's bound is tight."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ncrrt
from ncrrt import _kernels as K
from ncrrt._kernels import collision as C
from ncrrt.maps import GridMap


def _brute_field(blocked, cap):
    rows, cols = blocked.shape
    pad = np.pad(blocked, 1, constant_values=True)
    js, is_ = np.nonzero(pad)  # padded (row, col) of the blocked cells and the outside
    out = np.zeros((rows, cols), dtype=np.int64)
    for r in range(rows):
        for c in range(cols):
            out[r, c] = np.max(np.stack([np.abs(is_ - (c + 1)), np.abs(js - (r + 1))]), 0).min()
    return np.minimum(out, cap)


@st.composite
def grids(draw, lo=3, hi=14):
    rows = draw(st.integers(lo, hi))
    cols = draw(st.integers(lo, hi))
    p = draw(st.sampled_from([0.0, 0.03, 0.1, 0.3]))
    seed = draw(st.integers(0, 2**31))
    return np.random.default_rng(seed).random((rows, cols)) < p


@settings(max_examples=60, deadline=None)
@given(grids(), st.sampled_from([1, 2, 3, 32]))
def test_field_is_the_chessboard_distance_to_blocked_cells_and_the_outside(blocked, cap):
    field = C.clearance_field(blocked, cap)
    assert field.dtype == np.uint8
    np.testing.assert_array_equal(field, _brute_field(blocked, cap))
    assert ((field == 0) == blocked).all()


def _world(blocked):
    grid = blocked.view(np.uint8)
    grid.flags.writeable = False
    wf = np.concatenate(([0.0, 0.0, 1.0, 1.0, 0.0], C.field_words(blocked)))
    return grid, wf


def _both(grid, wf, a, b):
    """(walk's answer, its cells; the field check's answer, its cells)."""
    cw = np.zeros(K.N_COUNTS, np.int64)
    cf = np.zeros(K.N_COUNTS, np.int64)
    org = np.zeros(2)
    walk = bool(K.grid_motion_free(grid, org, 1.0, a[0], a[1], b[0], b[1], cw))
    field = bool(C.grid_motion_field(grid, wf, org, 1.0, a[0], a[1], b[0], b[1], cf))
    return walk, int(cw[C.C_CELLS_CHECKED]), field, int(cf[C.C_CELLS_CHECKED])


def _known(grid, wf, a, b):
    """The field check given both ends' clearances (`cell_clearance`, as RRT* keeps one
    per node): (answer, cells counted)."""
    org = np.zeros(2)
    ka = int(C.cell_clearance(grid, wf, org, 1.0, a[0], a[1]))
    kb = int(C.cell_clearance(grid, wf, org, 1.0, b[0], b[1]))
    ck = np.zeros(K.N_COUNTS, np.int64)
    got = bool(C.grid_motion_field(grid, wf, org, 1.0, a[0], a[1], b[0], b[1], ck, ka, kb))
    return got, int(ck[C.C_CELLS_CHECKED])


def _check(grid, wf, a, b):
    walk, n_walk, field, n_field = _both(grid, wf, a, b)
    assert walk == field, (a, b)
    assert n_field in (n_walk, 1)  # the walk's count, or the end cell alone (certified)
    assert _known(grid, wf, a, b) == (field, n_field), (a, b)  # the same, not read again
    return n_field < n_walk


@settings(max_examples=300, deadline=None)
@given(grids(8, 40), st.data())
def test_field_check_gives_the_walks_answer_on_any_segment(blocked, data):
    grid, wf = _world(blocked)
    rows, cols = blocked.shape
    xs = st.floats(-0.5, cols + 0.5, allow_nan=False)
    ys = st.floats(-0.5, rows + 0.5, allow_nan=False)
    for _ in range(20):
        _check(grid, wf, (data.draw(xs), data.draw(ys)), (data.draw(xs), data.draw(ys)))


def _near_touching(blocked, rng, n):
    """Segments from a point just off a blocked cell's corner or side (0 to 3 times e, a
    few ulps either way) to a point whose Chebyshev length L lies within a few e of the
    longest its clearance certifies, on both sides: where the bound is tight."""
    rows, cols = blocked.shape
    e = C.EDGE_EPS + C.TOUCH_REL * max(rows, cols)
    field = C.clearance_field(blocked)
    br, bc = np.nonzero(blocked)
    out = []
    for _ in range(n):
        t = rng.integers(len(br))
        i, j = bc[t], br[t]  # the blocked cell [i, i+1] x [j, j+1]
        f = rng.choice([0.0, 0.5, 1.0, 1.0 - 2**-40, 1.0 + 2**-40, 2.0, 3.0])
        g = e * f
        side = rng.integers(4)
        s = rng.random()
        a = [
            (i - g, j + s),
            (i + 1 + g, j + s),
            (i + s, j - g),
            (i + s, j + 1 + g),
        ][side]
        if rng.random() < 0.5:  # off a corner instead
            a = (i - g if side % 2 == 0 else i + 1 + g, j - g if side < 2 else j + 1 + g)
        ang = rng.random() * 2 * math.pi
        ux, uy = math.cos(ang), math.sin(ang)
        m = max(abs(ux), abs(uy))
        # walk outward and keep the end whose clearance K makes L + 1 + 2e land near K
        for length in np.linspace(0.2, 12.0, 60):
            b = (a[0] + ux * length / m, a[1] + uy * length / m)
            if not (0 < b[0] < cols and 0 < b[1] < rows):
                break
            k = int(field[int(b[1]), int(b[0])])
            lim = k - 1.0 - 2.0 * e  # the certificate holds for L below this
            if k > 1 and abs(length - lim) < 0.25:
                for d in (-4.0, -3.0, -2.0, -1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 3.0):
                    L = lim + d * e + rng.choice([-(2.0**-44), 0.0, 2.0**-44])
                    out.append((a, (a[0] + ux * L / m, a[1] + uy * L / m)))
    return out


@pytest.mark.parametrize("density", [0.02, 0.08])
def test_field_check_gives_the_walks_answer_at_near_touching_segments(density):
    rng = np.random.default_rng(7)
    certified = 0
    cases = 0
    for _ in range(6):
        blocked = rng.random((60, 70)) < density
        grid, wf = _world(blocked)
        for a, b in _near_touching(blocked, rng, 150):
            certified += _check(grid, wf, a, b)
            certified += _check(grid, wf, b, a)
            cases += 2
    assert cases > 1000 and certified > 20  # the tight cases were reached


def test_a_grid_world_without_the_field_is_walked():
    blocked = np.zeros((30, 30), dtype=bool)
    blocked[10, 10] = True
    grid, wf = _world(blocked)
    for tail in (wf[:5], np.concatenate((wf[:5], [0.0], wf[6:])), wf[:-1]):  # none, no tag
        for a, b in (((2.5, 2.5), (4.5, 4.5)), ((2.5, 2.5), (20.5, 20.5))):
            cw = np.zeros(K.N_COUNTS, np.int64)
            cf = np.zeros(K.N_COUNTS, np.int64)
            org = np.zeros(2)
            walk = K.grid_motion_free(grid, org, 1.0, a[0], a[1], b[0], b[1], cw)
            got = C.grid_motion_field(grid, tail, org, 1.0, a[0], a[1], b[0], b[1], cf)
            assert got == walk and cf[C.C_CELLS_CHECKED] == cw[C.C_CELLS_CHECKED]
    # with the field, the short free motion is certified: its end cell alone is counted
    assert _both(grid, wf, (2.5, 2.5), (4.5, 4.5))[2:] == (True, 1)


def test_a_plan_packs_the_field_kept_by_the_grids_content():
    """The packed world carries the field (GridMap.pack_world), kept by the grid's content:
    a plan on an array equal to a GridMap's grid finds the same one."""
    blocked = np.zeros((200, 200), dtype=bool)
    blocked[60:140, 90:110] = True
    m = GridMap(blocked)
    words = m.pack_world(None, [], step=20.0, span=0.0).data
    assert words[C.FIELD_AT - 1] == C.FIELD_TAG
    field = words[C.FIELD_AT :].view(np.uint8)[: blocked.size].reshape(blocked.shape)
    np.testing.assert_array_equal(field, C.clearance_field(blocked))
    other = GridMap(blocked.copy()).pack_world(None, [], step=20.0, span=0.0).data
    np.testing.assert_array_equal(other, words)
    r = ncrrt.plan(m, (10, 100), (190, 100), planner="rrt-star", seed=3, max_iterations=2000)
    # the tree's edges (motions the run accepted) through both checks: the same answer,
    # and most certified at once on this open map
    grid, wf = _world(blocked)
    edges = [(r.nodes[r.parents[i]], r.nodes[i]) for i in range(1, len(r.nodes))]
    certified = sum(_check(grid, wf, a, b) for a, b in edges)
    assert certified > len(r.nodes) // 2


@settings(max_examples=100, deadline=None)
@given(grids(3, 30), st.data())
def test_cell_clearance_is_the_fields_value_at_the_points_cell(blocked, data):
    """`cell_clearance`: the field's value of the cell a point floors to, and -1 for a
    point not more than e inside the grid (the motion checks refuse it first) or a world
    without the field."""
    grid, wf = _world(blocked)
    rows, cols = blocked.shape
    e = C.EDGE_EPS + C.TOUCH_REL * max(rows, cols)
    field = C.clearance_field(blocked)
    org = np.zeros(2)
    for _ in range(20):
        x = data.draw(st.floats(-1.0, cols + 1.0, allow_nan=False))
        y = data.draw(st.floats(-1.0, rows + 1.0, allow_nan=False))
        inside = e < x < cols - e and e < y < rows - e
        want = int(field[int(y), int(x)]) if inside else -1
        assert C.cell_clearance(grid, wf, org, 1.0, x, y) == want, (x, y)
        assert C.cell_clearance(grid, wf[:5], org, 1.0, x, y) == -1  # no field


@pytest.mark.parametrize("rewire", ["radius", "k"])
def test_rrt_stars_kept_clearances_grow_the_reference_tree(rewire):
    """rrt-star keeps each node's cell clearance for its motion checks (its insertion
    reads no node's cell in the field): on cluttered grids, where many motions are
    refused and many certified from either end, its tree is the plain-Python RRT*'s
    (tests/reference.py, which walks every motion exactly), seed for seed."""
    from . import reference as ref

    rng = np.random.default_rng(11)
    pl = ncrrt.get_planner("rrt-star")
    for trial in range(3):
        blocked = rng.random((60, 70)) < 0.15
        free = np.argwhere(~blocked)
        (r0, c0), (r1, c1) = free[rng.choice(len(free), 2, replace=False)]
        start, goal = (c0 + 0.5, r0 + 0.5), (c1 + 0.5, r1 + 0.5)
        r = ncrrt.plan(
            blocked,
            start,
            goal,
            planner=pl,
            seed=trial,
            step=8.0,
            max_iterations=400,
            rewire=rewire,
            record_targets=True,
        )
        got = ref.reference_plan(blocked, start, goal, pl, trial, r.params)
        assert (r.iterations, r.success) == (got[2], got[3])
        np.testing.assert_array_equal(r.parents, got[1])
        np.testing.assert_allclose(r.nodes, got[0], rtol=0, atol=1e-9)
        assert r.counts["extend_trapped"] > 20  # refused motions were exercised
