"""RRT*'s near sets from the k-d index (radius and k-nearest, flat and wrapped axes)
against plain Python brute force, and the trees they grow against the linear scan's;
RRT*'s cost threshold and its time budget."""

import math
import pickle

import numba
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import ncrrt
from ncrrt._kernels import nn
from ncrrt.families.rrt_star import FIRST_SOLUTION, R_COST, R_ELEN, _link, _propagate

from .test_kernels import SLIT_GOAL, SLIT_START, slit_map

TAU = 2.0 * math.pi


# ---------------------------------------------------------------- the query kernels
def scan_d2(p, q, period):
    """The squared distance a linear scan computes (world.pdist2: point minus query,
    circular axes wrapped the shortest way round), in plain Python floats."""
    s = 0.0
    for j in range(len(q)):
        t = float(p[j]) - float(q[j])
        if len(period) and period[j] > 0:
            t = t - period[j] * math.floor(t / period[j] + 0.5)
        s += t * t
    return s


def scan_d2_all(pts, q, period):
    """`scan_d2` of every row of `pts` at once: the same float64 operations in the same
    order (axis by axis, the sum from 0.0), so the same bits
    (`test_scan_d2_all_is_scan_d2_row_by_row`)."""
    s = np.zeros(len(pts))
    for j in range(len(q)):
        t = np.asarray(pts, dtype=float)[:, j] - float(q[j])
        if len(period) and period[j] > 0:
            t = t - period[j] * np.floor(t / period[j] + 0.5)
        s = s + t * t
    return s


def geometric_d2_all(pts, q, period):
    """`geometric_d2` of every row of `pts` at once (the least over the axis' images)."""
    s = np.zeros(len(pts))
    for j in range(len(q)):
        t = np.abs(pts[:, j] - q[j])
        if len(period) and period[j] > 0:
            t = np.min([np.abs(pts[:, j] - q[j] + k * period[j]) for k in (-2, -1, 0, 1, 2)], 0)
        s = s + t * t
    return s


def geometric_d2(p, q, period):
    """The squared distance by its definition: the least over the axis' images."""
    s = 0.0
    for j in range(len(q)):
        t = abs(p[j] - q[j])
        if len(period) and period[j] > 0:
            t = min(abs(p[j] - q[j] + k * period[j]) for k in (-2, -1, 0, 1, 2))
        s += t * t
    return s


def build_index(pts):
    n, d = pts.shape
    index = nn.nn_alloc(n + 2, d)
    for i in range(n):
        nn.nn_insert(*index, i, pts[i].copy())
    stack = np.empty((index[0].shape[0] + 1, 2))
    return index, stack


def random_points(rng, n, d, wrapped, coarse):
    if wrapped:
        period = np.where(rng.random(d) < 0.6, TAU, 0.0)
        lo = np.where(period > 0, -math.pi, 0.0)
        hi = np.where(period > 0, math.pi, 10.0)
    else:
        period = np.zeros(0)
        lo, hi = np.zeros(d), np.full(d, 10.0)
    pts = lo + (hi - lo) * rng.random((n, d))
    if coarse:  # many equal coordinates, exact ties, duplicate points
        pts = lo + np.floor((pts - lo) / 0.5) * 0.5
    return pts, lo, hi, period


@given(
    st.integers(1, 300),
    st.integers(1, 6),
    st.integers(0, 2**32),
    st.booleans(),
    st.booleans(),
)
def test_radius_query_equals_brute_force(n, d, seed, wrapped, coarse):
    rng = np.random.default_rng(seed)
    pts, lo, hi, period = random_points(rng, n, d, wrapped, coarse)
    index, stack = build_index(pts)
    out = np.empty(n, dtype=np.int64)
    out_d = np.empty(n)
    for _ in range(15):
        q = lo + (hi - lo) * rng.random(d)
        if coarse and rng.random() < 0.5:
            q = pts[rng.integers(n)].copy()  # the query on a point: distance 0 ties
        r = float(rng.choice([0.0, 0.3, 1.0, 2.5, 6.0, 40.0]))
        r2 = r * r
        m = nn.nn_radius(*index, pts, n, q, r2, period, stack, out, out_d)
        d2 = scan_d2_all(pts, q, period)
        want = [i for i in range(n) if d2[i] <= r2]
        assert out[:m].tolist() == want  # the scan's set, in the scan's (index) order
        assert out_d[:m].tolist() == [d2[i] for i in want]  # bit for bit
        got = set(want)
        g = geometric_d2_all(pts, q, period)
        for i in range(n):  # and what it means geometrically
            if g[i] < r2 - 1e-9:
                assert i in got
            if i in got:
                assert g[i] <= r2 + 1e-9


@given(
    st.integers(1, 300),
    st.integers(1, 6),
    st.integers(0, 2**32),
    st.booleans(),
    st.booleans(),
)
def test_k_nearest_query_equals_brute_force(n, d, seed, wrapped, coarse):
    rng = np.random.default_rng(seed)
    pts, lo, hi, period = random_points(rng, n, d, wrapped, coarse)
    index, stack = build_index(pts)
    for _ in range(15):
        q = lo + (hi - lo) * rng.random(d)
        if coarse and rng.random() < 0.5:
            q = pts[rng.integers(n)].copy()
        kk = int(rng.integers(1, 40))
        out = np.empty(kk, dtype=np.int64)
        out_d = np.empty(kk)
        m = nn.nn_knearest(*index, pts, n, q, kk, period, stack, out, out_d)
        d2 = scan_d2_all(pts, q, period)
        ranked = sorted(range(n), key=lambda i: (d2[i], i))
        assert m == min(kk, n)
        assert out[:m].tolist() == sorted(ranked[:kk])  # ties: the lower index
        assert out_d[:m].tolist() == [d2[i] for i in out[:m]]
        g = geometric_d2_all(pts, q, period)
        far = max(g[i] for i in out[:m])
        for i in set(range(n)) - set(out[:m].tolist()):
            assert g[i] >= far - 1e-9


@given(
    st.integers(1, 50),
    st.integers(1, 6),
    st.integers(0, 2**32),
    st.booleans(),
    st.booleans(),
)
def test_scan_d2_all_is_scan_d2_row_by_row(n, d, seed, wrapped, coarse):
    """The vectorised references the query tests use are the plain ones, bit for bit
    (the geometric one too)."""
    rng = np.random.default_rng(seed)
    pts, lo, hi, period = random_points(rng, n, d, wrapped, coarse)
    for q in (lo + (hi - lo) * rng.random(d), pts[rng.integers(n)].copy()):
        assert scan_d2_all(pts, q, period).tolist() == [scan_d2(p, q, period) for p in pts]
        want = [geometric_d2(p, q, period) for p in pts]
        assert geometric_d2_all(pts, q, period).tolist() == want


def test_queries_after_the_index_fell_back_to_scans():
    """A bucket of identical points cannot split: the index then scans; the queries
    still give the scan's answer."""
    pts = np.vstack([np.ones((40, 2)), np.random.default_rng(1).random((30, 2)) * 3])
    index, stack = build_index(pts)
    assert index[4][2] != 0  # the fallback flag
    q = np.array([1.0, 1.2])
    out = np.empty(len(pts), dtype=np.int64)
    out_d = np.empty(len(pts))
    m = nn.nn_radius(*index, pts, len(pts), q, 0.25, np.zeros(0), stack, out, out_d)
    assert out[:m].tolist() == [i for i in range(len(pts)) if scan_d2(pts[i], q, ()) <= 0.25]
    m = nn.nn_knearest(*index, pts, len(pts), q, 45, np.zeros(0), stack, out, out_d)
    ranked = sorted(range(len(pts)), key=lambda i: (scan_d2(pts[i], q, ()), i))
    assert out[:m].tolist() == sorted(ranked[:45])


@numba.njit
def _rrt_star_query(index, pts, n, q, r2, stack, out, out_d, which):
    """The flat-axis queries rrt-star's insertion calls directly (`_make_radius`): the
    fallback scan (0), two axes (1), any number (2); helpers only compiled code calls."""
    nn_i, nn_f, leaf_i, leaf_p, _ = index
    if which == 0:
        return nn.within_scan(pts, n, q, r2, out, out_d)
    if which == 1:
        return nn.within_2d(nn_i, nn_f, leaf_i, leaf_p, q[0], q[1], r2, stack, out, out_d)
    return nn.within_flat(nn_i, nn_f, leaf_i, leaf_p, q, r2, stack, out, out_d)


@pytest.mark.parametrize("d", [2, 3])
def test_rrt_stars_flat_queries_equal_brute_force(d):
    """rrt-star's own radius queries on flat axes (`within_2d` on a grid's two axes,
    `within_flat` else, `within_scan` once the index fell back to scans) find the scan's
    set with its squared distances, bit for bit (in the index's order)."""
    rng = np.random.default_rng(d)
    for fallback in (False, True):
        pts = np.floor(rng.random((300, d)) * 20.0) * 0.5  # ties and duplicates
        if fallback:  # a bucket of 40 identical points cannot split
            pts = np.vstack([np.ones((40, d)), pts])
        n = len(pts)
        index, stack = build_index(pts)
        assert (index[4][2] != 0) == fallback
        out = np.empty(n, dtype=np.int64)
        out_d = np.empty(n)
        for _ in range(40):
            q = rng.random(d) * 10.0
            if rng.random() < 0.3:
                q = pts[rng.integers(n)].copy()
            r2 = float(rng.choice([0.0, 0.25, 1.0, 4.0, 200.0]))
            which = 0 if fallback else (1 if d == 2 else 2)
            m = _rrt_star_query(index, pts, n, q, r2, stack, out, out_d, which)
            got = dict(zip(out[:m].tolist(), out_d[:m].tolist(), strict=True))
            d2 = scan_d2_all(pts, q, ())
            want = {i: d2[i] for i in range(n) if d2[i] <= r2}
            assert got == want


@numba.njit
def _grow_with_rows(pts, rows, r2s, qs, stack, out, out_d, out2, out2_d, got):
    """Insert `pts` one by one into a fresh index, keeping the descent's rows in step as
    rrt-star's insertion does (`nn.rows_leaf` before `nn_insert`, `nn.rows_sync`
    after); after each insertion, query qs[i] with radius r2s[i] by `within_2d_rows`
    and by `within_2d`: got[i] = (count, count of the other, 1 when both give the same
    indices and distances in the same order, 1 when the rows equal `rows_build`'s)."""
    n = pts.shape[0]
    nn_i, nn_f, leaf_i, leaf_p, meta = nn.nn_alloc(n + 2, 2)
    nn.rows_build(rows, nn_i, meta)
    fresh = np.zeros_like(rows)
    for i in range(n):
        leaf = nn.rows_leaf(rows, nn_i, nn_f, pts[i, 0], pts[i, 1])
        before = meta[0]
        nn.nn_insert(nn_i, nn_f, leaf_i, leaf_p, meta, i, pts[i].copy())
        if meta[2] != 0:  # fell back to scans: rrt-star stops using the rows
            return i
        nn.rows_sync(rows, nn_i, meta, before, leaf)
        q0, q1, r2 = qs[i, 0], qs[i, 1], r2s[i]
        a = nn.within_2d_rows(rows, leaf_i, leaf_p, q0, q1, r2, stack, out, out_d)
        b = nn.within_2d(nn_i, nn_f, leaf_i, leaf_p, q0, q1, r2, stack, out2, out2_d)
        same = a == b
        for k in range(min(a, b)):
            if out[k] != out2[k] or out_d[k] != out2_d[k]:
                same = False
        nn.rows_build(fresh, nn_i, meta)
        rows_same = True
        for node in range(meta[0]):
            if fresh[node, 0] != rows[node, 0] or fresh[node, 1] != rows[node, 1]:
                rows_same = False
        got[i, 0] = a
        got[i, 1] = b
        got[i, 2] = 1 if same else 0
        got[i, 3] = 1 if rows_same else 0
    return n


@given(st.integers(1, 300), st.integers(0, 2**32), st.booleans())
def test_descent_rows_kept_in_step_give_within_2ds_set_in_its_order(n, seed, coarse):
    """rrt-star's radius query from the descent's rows (`nn.within_2d_rows`), the rows
    kept in step insertion by insertion as rrt-star keeps them: after every insertion
    the rows are those `rows_build` makes from the index, and the query finds the set of
    `within_2d` (and of brute force) with the same distances, in the same order."""
    rng = np.random.default_rng(seed)
    pts, _, _, _ = random_points(rng, n, 2, False, coarse)
    if coarse and n > 40:  # identical points: the index falls back to scans at some point
        pts[n // 2 :] = pts[0]
    assert nn.nn_rows(n + 2) == nn.nn_alloc(n + 2, 2)[0].shape[0]
    rows = np.zeros((nn.nn_rows(n + 2), 2), dtype=np.int64)
    qs = rng.random((n, 2)) * 10.0
    qs[::3] = pts[::3]  # queries on points
    r2s = rng.choice([0.0, 0.25, 1.0, 4.0, 200.0], size=n)
    stack = np.empty((rows.shape[0] + 1, 2))
    out, out_d = np.empty(n, dtype=np.int64), np.empty(n)
    out2, out2_d = np.empty(n, dtype=np.int64), np.empty(n)
    got = np.zeros((n, 4), dtype=np.int64)
    done = _grow_with_rows(pts, rows, r2s, qs, stack, out, out_d, out2, out2_d, got)
    for i in range(done):
        want = np.flatnonzero(scan_d2_all(pts[: i + 1], qs[i], ()) <= r2s[i])
        assert got[i, 0] == got[i, 1] == len(want)
        assert got[i, 2] == 1 and got[i, 3] == 1


@given(st.integers(1, 400), st.integers(1, 4), st.integers(0, 2**32), st.booleans())
def test_index_rows_hold_the_bucket_counts_and_split_values(n, d, seed, coarse):
    """What the radius query reads from a row of nn_i: a leaf's count (NN_COUNT) is its
    bucket's, an inner node's split value (NN_SPLIT, float64 bits) is nn_f's, after every
    insertion (splits included)."""
    rng = np.random.default_rng(seed)
    pts, _, _, _ = random_points(rng, n, d, False, coarse)
    nn_i, nn_f, leaf_i, leaf_p, meta = nn.nn_alloc(n + 2, d)
    split = nn_i.view(np.float64)
    for i in range(n):
        nn.nn_insert(nn_i, nn_f, leaf_i, leaf_p, meta, i, pts[i].copy())
        if meta[2] != 0:  # fell back to scans: the rows are no longer read
            break
        for node in range(meta[0]):
            if nn_i[node, nn.NN_AX] < 0:
                assert nn_i[node, nn.NN_COUNT] == leaf_i[nn_i[node, nn.NN_LEAF], 0]
            else:
                assert split[node, nn.NN_SPLIT] == nn_f[node, 0]
    held = sorted(
        int(leaf_i[nn_i[v, nn.NN_LEAF], 1 + t])
        for v in range(meta[0])
        if nn_i[v, nn.NN_AX] < 0
        for t in range(nn_i[v, nn.NN_COUNT])
    )
    if meta[2] == 0:
        assert held == list(range(n))  # every point in exactly one leaf


@numba.njit
def _link_node(rec, i, parent):
    """rrt-star's `_link`, a helper only compiled code calls, called from here."""
    _link(rec, i, parent)


@numba.njit
def _propagate_from(rec, rf, chain, chain_c, root):
    _propagate(rec, rf, chain, chain_c, root)


@given(st.integers(2, 300), st.integers(0, 2**32), st.floats(0.0, 1.0))
def test_cost_propagation_equals_a_plain_walk(n, seed, bushy):
    """rrt-star's subtree cost update (lists walked side by side) gives each node below
    the root its parent's cost plus its edge, bit for bit as a walk parents-first."""
    rng = np.random.default_rng(seed)
    parents = [-1] + [
        int(rng.integers(0, i)) if rng.random() < bushy else i - 1 for i in range(1, n)
    ]
    rec = np.full((n, 4), -1, dtype=np.int64)
    rf = rec.view(np.float64)
    order = rng.permutation(np.arange(1, n))  # children lists in any order
    for i in order:
        _link_node(rec, int(i), parents[i])
    rf[:, R_ELEN] = rng.random(n) * 3.0
    rf[:, R_COST] = np.nan
    root = int(rng.integers(0, n))
    rf[root, R_COST] = rng.random()
    chain, chain_c = np.empty(n, dtype=np.int64), np.empty(n)
    _propagate_from(rec, rf, chain, chain_c, root)
    want = {root: rf[root, R_COST]}
    for i in range(n):  # parents have lower indices: one pass in index order
        if parents[i] in want and i != root:
            want[i] = want[parents[i]] + rf[i, R_ELEN]
    for i in range(n):
        if i in want:
            assert rf[i, R_COST] == want[i]
        else:
            assert math.isnan(rf[i, R_COST])  # not below root: untouched


def test_sort_indices():
    rng = np.random.default_rng(3)
    for m in (0, 1, 2, 5, 17, 200):
        a = rng.permutation(1000)[: m + 3].astype(np.int64)
        b = a * 0.5
        want = sorted(a[:m].tolist()) + a[m:].tolist()
        nn.sort_indices(a, b, m)
        assert a.tolist() == want
        assert (b == a * 0.5).all()  # carried along


# ---------------------------------------------------------------- the trees
def two_runs(space, start, goal, planner="rrt-star", **kw):
    a = ncrrt.plan(space, start, goal, planner=planner, near="scan", **kw)
    b = ncrrt.plan(space, start, goal, planner=planner, near="kd", **kw)
    return a, b


def same_tree(a, b):
    np.testing.assert_array_equal(a.nodes, b.nodes)
    np.testing.assert_array_equal(a.parents, b.parents)
    np.testing.assert_array_equal(a.path, b.path)
    assert a.iterations == b.iterations and a.success == b.success
    assert a.counts == b.counts
    np.testing.assert_array_equal(a.progress[:, 1:], b.progress[:, 1:])  # not the times


def test_kd_is_the_default():
    assert ncrrt.get_planner("rrt-star").parameters()["near"] == "kd"
    assert ncrrt.get_planner("ncrrt-star").parameters()["near"] == "kd"


@pytest.mark.parametrize("rewire", ["radius", "k"])
@pytest.mark.parametrize("planner", ["rrt-star", "ncrrt-star"])
def test_kd_near_sets_grow_the_scans_tree_on_the_slit_map(planner, rewire):
    for seed in (0, 1, 2):
        a, b = two_runs(
            slit_map(),
            SLIT_START,
            SLIT_GOAL,
            planner,
            seed=seed,
            step=6.0,
            max_iterations=1200,
            rewire=rewire,
        )
        same_tree(a, b)


def test_kd_near_sets_grow_the_scans_tree_on_a_cluttered_map():
    rng = np.random.default_rng(11)
    for trial in range(3):
        blocked = rng.random((60, 60)) < 0.2
        free = np.argwhere(~blocked)
        (r0, c0), (r1, c1) = free[rng.choice(len(free), 2, replace=False)]
        for rewire in ("radius", "k"):
            a, b = two_runs(
                blocked,
                (c0 + 0.5, r0 + 0.5),
                (c1 + 0.5, r1 + 0.5),
                seed=trial,
                step=4.0,
                max_iterations=1500,
                rewire=rewire,
                gamma=30.0 if rewire == "radius" else 0.0,
            )
            same_tree(a, b)


def test_kd_near_sets_grow_the_scans_tree_on_wrapped_axes():
    import numba

    @numba.njit
    def free(q):  # a wall at x0 in (1, 5): the way from 0.5 to 5.5 goes round the wrap
        return not (1.0 < q[0] < 5.0 and q[1] < 0.8)

    sp = ncrrt.BoxSpace([0.0, 0.0], [TAU, 1.0], free, resolution=0.01, wrap=[True, False])
    for rewire in ("radius", "k"):
        a, b = two_runs(
            sp, (0.5, 0.5), (5.5, 0.5), seed=4, step=0.3, max_iterations=800, rewire=rewire
        )
        same_tree(a, b)
        assert a.success and a.length < 2.0  # the short way, through the wrap


def test_kd_near_sets_grow_the_scans_tree_in_higher_dimensions():
    import numba

    @numba.njit
    def free(q):
        return (q[0] - 0.5) ** 2 + (q[1] - 0.5) ** 2 + (q[2] - 0.5) ** 2 > 0.06

    sp = ncrrt.BoxSpace([0.0] * 4, [1.0] * 4, free, resolution=0.01)
    for rewire in ("radius", "k"):
        a, b = two_runs(
            sp,
            (0.1, 0.1, 0.1, 0.5),
            (0.9, 0.9, 0.9, 0.5),
            seed=2,
            step=0.2,
            max_iterations=600,
            rewire=rewire,
        )
        same_tree(a, b)


# ---------------------------------------------------------------- stop at a cost
def test_cost_threshold_inf_stops_at_the_first_solution(demo):
    full = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-star", seed=1, max_iterations=1500)
    assert full.iterations == 1500  # the default runs the whole budget
    first = ncrrt.plan(
        demo,
        (60, 250),
        (440, 250),
        planner="rrt-star",
        seed=1,
        max_iterations=1500,
        cost_threshold=math.inf,
    )
    assert first.success and first.status == "success" and first.stop_reason is None
    k1 = int(full.progress[0, 1])  # the iteration the first solution appeared after
    assert first.iterations == k1 < 1500
    assert first.length == pytest.approx(full.progress[0, 2], rel=0, abs=0)
    # the same tree as a run that was given exactly those iterations
    cut = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-star", seed=1, max_iterations=k1)
    np.testing.assert_array_equal(first.parents, cut.parents)
    assert first.params["cost_threshold"] == FIRST_SOLUTION


def test_cost_threshold_stops_once_the_best_cost_is_below_it(demo):
    full = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-star", seed=1, max_iterations=1500)
    costs = full.progress[:, 2]
    assert len(costs) >= 2
    c = float(costs[1]) + 1e-9  # met by the second improvement, not by the first
    r = ncrrt.plan(
        demo,
        (60, 250),
        (440, 250),
        planner="rrt-star",
        seed=1,
        max_iterations=1500,
        cost_threshold=c,
    )
    assert r.success and r.length < c and r.iterations == int(full.progress[1, 1])
    unmet = ncrrt.plan(
        demo,
        (60, 250),
        (440, 250),
        planner="rrt-star",
        seed=1,
        max_iterations=1500,
        cost_threshold=1.0,  # below the straight line: never met
    )
    assert unmet.iterations == 1500 and unmet.success


def test_cost_threshold_is_checked_and_travels():
    pl = ncrrt.get_planner("rrt-star")
    assert pl.resolve({"cost_threshold": "inf"})["cost_threshold"] > 1e300
    assert pl.resolve({"cost_threshold": "12.5"})["cost_threshold"] == 12.5
    with pytest.raises(ncrrt.InputError, match="cost_threshold"):
        pl.resolve({"cost_threshold": -1.0})
    with pytest.raises(ncrrt.InputError, match="cost_threshold"):
        pl.resolve({"cost_threshold": float("nan")})
    p = pl.parameter_table["cost_threshold"]
    back = pickle.loads(pickle.dumps(p))  # to bench workers
    assert back.coerce("inf") == p.coerce("inf") and back.coerce(3) == 3.0


def test_cost_threshold_on_the_command_line(capsys):
    import json

    from ncrrt.cli import main

    argv = ["plan", "--scenario", "scenario1", "--planner", "rrt-star", "--json"]
    code = main([*argv, "--iterations", "3000", "--set", "cost_threshold=inf"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["success"] and out["iterations"] < 3000


def test_time_budget_stops_rrt_star(demo):
    # the demo is solved in a few milliseconds, then improved until the budget ends the
    # run; how far it got depends on the machine's load, what it grew does not: the tree
    # of a run given exactly its iterations, with a path once it had the iterations the
    # first solution takes (the budget's overshoot: benchmarks/bench_max_time.py)
    r = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-star", seed=0, max_time=0.3)
    assert 0 < r.iterations < 10**6
    cut = ncrrt.plan(
        demo, (60, 250), (440, 250), planner="rrt-star", seed=0, max_iterations=r.iterations
    )
    np.testing.assert_array_equal(r.parents, cut.parents)
    np.testing.assert_array_equal(r.nodes, cut.nodes)
    first = ncrrt.plan(
        demo, (60, 250), (440, 250), planner="rrt-star", seed=0, cost_threshold=math.inf
    )
    assert first.success and r.success == (r.iterations >= first.iterations)


def test_time_budget_counts_from_the_entrys_start(demo, monkeypatch):
    """max_time counts from the start of rrt-star's entry (what PlanResult.time_s times),
    not from its loop's: set-up that outlasts the budget leaves the loop no iteration.
    (The set-up is made to last 0.2 s with a 0.05 s budget: no timing is asserted.)"""
    import importlib
    import time

    star = importlib.import_module("ncrrt.families.rrt_star")
    ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-star", seed=0, max_iterations=5)
    slow = star._constants

    def constants(args):
        time.sleep(0.2)
        return slow(args)

    monkeypatch.setattr(star, "_constants", constants)
    r = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-star", seed=0, max_time=0.05)
    assert r.iterations == 0 and r.stop_reason == "time" and not r.success
    assert len(r.nodes) == 1 and r.time_s >= 0.2
