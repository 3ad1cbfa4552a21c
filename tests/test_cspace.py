"""Axes with topology, the arm and footprint worlds, certified motion checks, batch
Python validity: each against a plain Python reference or brute force."""

import itertools
import math

import numba
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ncrrt
from ncrrt._kernels import nn
from ncrrt._kernels import world as W

TAU = 2.0 * math.pi


@numba.njit
def pdist2(period, a, b):  # the kernels' own have no Python entry
    return W.pdist2(period, a, b)


@numba.njit
def psteer(period, lo, src, target, dd, step, out):
    return W.psteer(period, lo, src, target, dd, step, out)


TAU = 2.0 * math.pi


# ---------------------------------------------------------------- wrapped axes
def brute_d2(a, b, period):
    s = 0.0
    for x, y, p in zip(a, b, period, strict=True):
        t = abs(x - y)
        if p > 0:
            t = min(abs(x - y + k * p) for k in (-2, -1, 0, 1, 2))
        s += t * t
    return s


def brute_d2_all(pts, q, period):
    """brute_d2(p, q, period) for every row p of `pts`: the same float64 operations in
    the same order, axis by axis (held equal bit for bit below)."""
    s = np.zeros(len(pts))
    for j in range(pts.shape[1]):
        t = np.abs(pts[:, j] - q[j])
        if period[j] > 0:
            t = np.min(
                [np.abs(pts[:, j] - q[j] + k * period[j]) for k in (-2, -1, 0, 1, 2)], axis=0
            )
        s += t * t
    return s


def random_space(rng, d):
    period = np.where(rng.random(d) < 0.6, TAU, 0.0)
    lo = np.where(period > 0, -math.pi, 0.0)
    hi = np.where(period > 0, math.pi, 10.0)
    return lo, hi, period


@given(st.integers(1, 6), st.integers(0, 2**32))
def test_wrapped_distance_equals_brute_force(d, seed):
    rng = np.random.default_rng(seed)
    lo, hi, period = random_space(rng, d)
    for _ in range(20):
        a = lo + (hi - lo) * rng.random(d)
        b = lo + (hi - lo) * rng.random(d)
        assert pdist2(period, a, b) == pytest.approx(brute_d2(a, b, period), abs=1e-12)


@given(st.integers(1, 6), st.integers(0, 2**32), st.floats(0.01, 3.0))
def test_wrapped_steering_goes_the_shortest_way_round(d, seed, step):
    rng = np.random.default_rng(seed)
    lo, hi, period = random_space(rng, d)
    a = lo + (hi - lo) * rng.random(d)
    b = lo + (hi - lo) * rng.random(d)
    out = np.empty(d)
    dd = pdist2(period, a, b)
    psteer(period, lo, a, b, dd, step, out)
    assert np.all(out >= lo) and np.all(out <= hi)  # wrapped back into range
    total = math.sqrt(brute_d2(a, b, period))
    if total <= step:
        assert np.array_equal(out, b)
    else:  # on the shortest path: step from a and the rest to b
        assert math.sqrt(brute_d2(a, out, period)) == pytest.approx(step, rel=1e-9)
        assert math.sqrt(brute_d2(out, b, period)) == pytest.approx(total - step, abs=1e-9)


@given(st.integers(1, 300), st.integers(1, 7), st.integers(0, 2**32), st.booleans())
def test_wrapped_nearest_neighbour_equals_brute_force(n, d, seed, coarse):
    rng = np.random.default_rng(seed)
    lo, hi, period = random_space(rng, d)
    pts = lo + (hi - lo) * rng.random((n, d))
    if coarse:  # exact ties
        pts = lo + np.floor((pts - lo) / 0.5) * 0.5
    index = nn.nn_alloc(n + 2, d)
    for i in range(n):
        nn.nn_insert(*index, i, pts[i].copy())
    stack = np.empty((index[0].shape[0] + 1, 2))
    for _ in range(20):
        q = lo + (hi - lo) * rng.random(d)
        got = nn.nn_query(*index, pts, n, q, stack, period)
        dd = brute_d2_all(pts, q, period)
        best = dd.min()
        assert dd[got] == pytest.approx(best, abs=1e-12)
        assert got == np.flatnonzero(dd <= best + 1e-12)[0]


@given(st.integers(1, 50), st.integers(1, 7), st.integers(0, 2**32), st.booleans())
def test_the_vectorised_brute_force_distance_is_the_plain_one(n, d, seed, coarse):
    rng = np.random.default_rng(seed)
    lo, hi, period = random_space(rng, d)
    pts = lo + (hi - lo) * rng.random((n, d))
    q = lo + (hi - lo) * rng.random(d)
    if coarse:  # on the lattice of the ties above, and the query on a point
        pts = lo + np.floor((pts - lo) / 0.5) * 0.5
        q = pts[rng.integers(n)]
    assert brute_d2_all(pts, q, period).tolist() == [brute_d2(p, q, period) for p in pts]


def test_boxspace_plans_across_the_wrap():
    import numba

    # a wall at x0 in (1, 5) blocks the way from 0.5 to 5.5 except by wrapping round
    @numba.njit
    def free(q):
        return not (1.0 < q[0] < 5.0)

    sp = ncrrt.BoxSpace([0.0, 0.0], [TAU, 1.0], free, resolution=0.01, wrap=[True, False])
    r = ncrrt.plan(sp, (0.5, 0.5), (5.5, 0.5), planner="rrt-basic", seed=3, step=0.3)
    assert r.success
    assert np.all(sp.is_free(r.path))
    assert r.length < 2.0  # the short way, through the wrap (the direct one is blocked)
    assert all(sp.motion_free(a, b) for a, b in itertools.pairwise(r.path))


def test_user_motion_validator_numba_and_python_agree():
    import numba

    @numba.njit
    def free(q):
        return True

    @numba.njit
    def seg_free(a, b):  # a thin wall at x = 0.5 that point checks would miss
        return not ((a[0] - 0.5) * (b[0] - 0.5) <= 0.0 and 0.0 <= a[1] <= 0.8)

    def seg_free_py(a, b):
        return bool(seg_free(a, b))

    fast = ncrrt.BoxSpace([0, 0], [1, 1], free, motion_free_fn=seg_free)
    slow = ncrrt.BoxSpace([0, 0], [1, 1], free, motion_free_fn=seg_free_py)
    a = ncrrt.plan(fast, (0.1, 0.1), (0.9, 0.1), planner="rrt-basic", seed=2, step=0.1)
    b = ncrrt.plan(slow, (0.1, 0.1), (0.9, 0.1), planner="rrt-basic", seed=2, step=0.1)
    assert a.success and np.array_equal(a.nodes, b.nodes)
    assert all(seg_free(p, q) for p, q in itertools.pairwise(a.path))


def test_user_motion_validator_error_is_raised():
    def boom(a, b):
        raise RuntimeError("no")

    sp = ncrrt.BoxSpace([0, 0], [1, 1], None, motion_free_fn=boom)
    with pytest.raises(RuntimeError, match="no"):
        ncrrt.plan(sp, (0.1, 0.1), (0.9, 0.1), planner="rrt-basic", seed=2, step=0.1)


# ---------------------------------------------------------------- plain Python references
def seg_pts(a, b, n=400):
    t = np.linspace(0, 1, n)[:, None]
    return a[None, :] + t * (b - a)[None, :]


def in_poly(pts, poly):
    x, y = pts[:, 0], pts[:, 1]
    inside = np.zeros(len(pts), bool)
    for i in range(len(poly)):
        (x0, y0), (x1, y1) = poly[i], poly[(i + 1) % len(poly)]
        cross = (y0 > y) != (y1 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
        inside ^= cross & (x < xc)
    return inside


def _edge_dist(pts, poly):
    """Least distance from each point to the polygon's boundary."""
    best = np.full(len(pts), np.inf)
    for i in range(len(poly)):
        a, b = np.asarray(poly[i], float), np.asarray(poly[(i + 1) % len(poly)], float)
        ab = b - a
        t = np.clip(((pts - a) @ ab) / (ab @ ab), 0.0, 1.0)
        best = np.minimum(best, np.hypot(*(pts - (a + t[:, None] * ab)).T))
    return best


def arm_ref_free(space, q, grow=0.0):
    """Dense points along every link against the obstacles offset by `grow` (an
    absolute margin: > 0 grows every obstacle outward by it, < 0 shrinks it; a true
    offset, so a concave polygon's notch shrinks as well)."""
    pts = space.joint_points(q)
    dense = np.concatenate([seg_pts(pts[i], pts[i + 1]) for i in range(len(pts) - 1)])
    for poly in space.polygons:
        inside = in_poly(dense, poly)
        near = _edge_dist(dense, poly) <= abs(grow)
        hit = (inside | near) if grow >= 0 else (inside & ~near)
        if hit.any():
            return False
    for d in space.discs:
        if (np.hypot(dense[:, 0] - d.x, dense[:, 1] - d.y) <= d.r + grow).any():
            return False
    return True


POLYS = [
    [(1.0, 0.2), (1.6, 0.2), (1.6, 1.4), (1.0, 1.4)],
    [(-1.5, -1.2), (-0.6, -1.6), (-0.4, -0.7)],
    [(0.3, -1.8), (1.8, -1.8), (1.8, -1.2), (0.9, -1.5), (0.3, -1.2)],  # not convex
]


@settings(max_examples=25)  # each example runs a dense Python reference
@given(st.integers(2, 7), st.integers(0, 2**32))
def test_arm_collision_equals_python_reference(n, seed):
    rng = np.random.default_rng(seed)
    links = rng.uniform(0.2, 2.4 / n, n)
    sp = ncrrt.ArmSpace(links, (0.0, 0.0), "wrap", [*POLYS, ncrrt.DiscObstacle(-1.0, 1.0, 0.3)])
    qs = rng.uniform(-math.pi, math.pi, (40, n))
    got = sp.is_free(qs)
    for q, g in zip(qs, got, strict=True):
        if g:  # exact free: even the grown obstacles' dense points are clear of nothing
            assert arm_ref_free(sp, q, grow=-1e-3)
        else:  # exact collision: the obstacles grown by 0.02 catch it densely
            assert not arm_ref_free(sp, q, grow=2e-2)


def footprint_ref_cells(space, q):
    """Cells the footprint at q touches: dense points of its area and boundary."""
    out = space.outline(q)
    lo, hi = out.min(axis=0), out.max(axis=0)
    xs, ys = np.meshgrid(np.linspace(lo[0], hi[0], 160), np.linspace(lo[1], hi[1], 160))
    pts = np.stack([xs.ravel(), ys.ravel()], 1)
    pts = pts[in_poly(pts, out)]
    edge = np.concatenate([seg_pts(out[i], out[(i + 1) % len(out)], 800) for i in range(len(out))])
    return np.concatenate([pts, edge])


def footprint_ref_free(space, q, scale):
    """The footprint scaled by `scale` about its reference point touches no blocked cell
    (dense points) and stays on the map."""
    tmp = ncrrt.FootprintSpace(space.map, space.footprint * scale)
    return bool(np.all(space.map.is_free(footprint_ref_cells(tmp, q))))


@settings(max_examples=25)  # each example runs a dense Python reference
@given(st.integers(0, 2**32))
def test_footprint_collision_equals_python_reference(seed):
    rng = np.random.default_rng(seed)
    b = rng.random((24, 30)) < 0.06
    m = ncrrt.GridMap(b)
    sp = ncrrt.FootprintSpace(m, (5.0, 2.0))
    for _ in range(15):
        q = np.array([rng.uniform(3, 27), rng.uniform(3, 21), rng.uniform(-math.pi, math.pi)])
        got = sp.is_free(q)
        if got:
            assert footprint_ref_free(sp, q, 0.97)
        else:
            assert not footprint_ref_free(sp, q, 1.03)


def test_footprint_with_a_blocked_cell_wholly_inside_collides():
    b = np.zeros((20, 20), bool)
    b[10, 10] = True
    sp = ncrrt.FootprintSpace(ncrrt.GridMap(b), (6.0, 4.0))
    assert not sp.is_free((10.5, 10.5, 0.3))  # the cell is inside, no edge meets it
    assert sp.is_free((4.5, 4.5, 0.3))


# ---------------------------------------------------------------- certified motion checks
def fine_recheck(space, a, b):
    """Configurations along a-b spaced so no robot point moves more than 1/100 of the
    clearance bound at a between two of them; every one exactly point-checked."""
    c0 = max(space.clearance(a), 1e-3)
    u = space.delta(a, b)
    if isinstance(space, ncrrt.ArmSpace):
        reach = np.cumsum(space.links[::-1])[::-1]
        rate = float(np.sum(np.abs(u) * reach))
    else:
        rate = math.hypot(u[0], u[1]) + space.radius * abs(u[2])
    n = min(20000, max(2, math.ceil(rate / (0.01 * c0))))
    return bool(np.all(space.is_free(space.interpolate(a, b, n))))


def test_certified_arm_motions_never_accept_what_a_fine_recheck_rejects():
    rng = np.random.default_rng(7)
    sp = ncrrt.ArmSpace([0.8, 0.7, 0.5, 0.4], (0.0, 0.0), "wrap", POLYS)
    accepted = rejected = 0
    while accepted < 150:
        a = rng.uniform(-math.pi, math.pi, 4)
        if not sp.is_free(a):
            continue
        b = sp.canonical(a + rng.normal(0, 0.5, 4))
        if sp.motion_free(a, b):
            accepted += 1
            assert fine_recheck(sp, a, b)
        else:
            rejected += 1
    assert rejected > 10  # the motions tried do meet obstacles


def test_certified_footprint_motions_never_accept_what_a_fine_recheck_rejects():
    rng = np.random.default_rng(8)
    b = rng.random((40, 40)) < 0.04
    sp = ncrrt.FootprintSpace(ncrrt.GridMap(b), (4.0, 1.5))
    accepted = rejected = 0
    while accepted < 80:
        a = np.array([rng.uniform(3, 37), rng.uniform(3, 37), rng.uniform(-3, 3)])
        if not sp.is_free(a):
            continue
        q = sp.canonical(a + np.array([*rng.normal(0, 2.0, 2), rng.normal(0, 0.6)]))
        if sp.motion_free(a, q):
            accepted += 1
            assert fine_recheck(sp, a, q)
        else:
            rejected += 1
    assert rejected > 5


def test_arm_plan_path_is_free_by_the_fine_recheck():
    sc = ncrrt.load_scenario("arm-slot-2")
    r = ncrrt.plan(sc.map, sc.start, sc.goal, planner="rrt-basic", seed=1, max_iterations=20000)
    assert r.success
    pts = r.path
    assert all(fine_recheck(sc.map, a, b) for a, b in itertools.pairwise(pts))
    assert sc.route_of(r.path) in ("short", "long")


def test_arm_grid_obstacles_match_polygon_obstacles():
    # a grid of 0.05 cells and the same square as a polygon: the same verdicts away from
    # the boundary
    b = np.zeros((80, 80), bool)
    b[50:60, 50:60] = True  # x, y in [0.5, 1.0] with origin (-2, -2) and cell 0.05
    m = ncrrt.GridMap(b, cell_size=0.05, origin=(-2.0, -2.0))
    grid = ncrrt.ArmSpace([0.9, 0.8], (0.0, 0.0), "wrap", m)
    poly = ncrrt.ArmSpace(
        [0.9, 0.8], (0.0, 0.0), "wrap", [[(0.5, 0.5), (1.0, 0.5), (1.0, 1.0), (0.5, 1.0)]]
    )
    rng = np.random.default_rng(1)
    qs = rng.uniform(-math.pi, math.pi, (300, 2))
    g, p = grid.is_free(qs), poly.is_free(qs)
    assert np.mean(g == p) > 0.97 and (~p).sum() > 10


# ---------------------------------------------------------------- scenarios, CLI, bench
def test_cli_plans_a_cspace_scenario_and_draws_the_strobe(tmp_path, capsys):
    from ncrrt.cli import main

    out = tmp_path / "arm.png"
    assert main(["plan", "--scenario", "arm-slot-2", "--plot", str(out), "--seed", "1"]) == 0
    assert out.stat().st_size > 10_000
    assert "path found" in capsys.readouterr().out


def test_bench_runs_cspace_scenarios_and_rechecks_paths(tmp_path):
    import sqlite3

    from ncrrt.bench import bench

    db = tmp_path / "c.db"
    bench(
        db,
        scenarios=["arm-slot-2", "piano-door"],
        planners=["rrt-goal-zoom"],
        trials=2,
        workers=1,
        progress=False,
    )
    con = sqlite3.connect(db)
    rows = con.execute("select solved, correct_solution_strict, route from runs").fetchall()
    assert len(rows) == 4
    assert all(s == 0 or (c == 1 and r in (1, 2)) for s, c, r in rows)


@pytest.mark.parametrize("name", ["arm-slot-2", "arm-slot-4", "arm-gap-7", "piano-door"])
def test_shipped_cspace_scenarios_load_with_free_ends(name):
    sc = ncrrt.load_scenario(name)
    assert sc.map.is_free(sc.start) and sc.map.is_free(sc.goal)
    assert sc.channels and sc.route_of(np.array([sc.start, sc.start])) == "long"


@pytest.mark.parametrize(
    "planner", ["rrt-connect", "rrt-dd", "rrt-star", "bridge-rrt", "gaussian-rrt", "obstacle-rrt"]
)
def test_main_families_and_samplers_on_wrapped_axes(planner):
    """The two-tree, dynamic-domain and RRT* families and the bridge, Gaussian and
    obstacle-based samplers on a torus: nodes in range, every motion free, and the
    simplified path too."""

    @numba.njit
    def free(q):
        return not (abs(q[0]) < 0.2 and abs(q[1]) > 0.3)

    sp = ncrrt.BoxSpace([-math.pi, -math.pi], [math.pi, math.pi], free, wrap=[True, True])
    kw = {"bridge_sigma": 0.3} if planner == "bridge-rrt" else {}
    kw.update({"gaussian_sigma": 0.3} if planner == "gaussian-rrt" else {})
    r = ncrrt.plan(sp, (-1.5, 2.0), (1.5, 2.0), planner=planner, seed=3, step=0.3, **kw)
    assert r.success
    assert np.all(r.nodes >= sp.lo) and np.all(r.nodes < sp.hi)
    for a, b in itertools.pairwise(r.path):
        assert sp.motion_free(a, b)
    assert r.length == pytest.approx(sum(sp.distance(a, b) for a, b in itertools.pairwise(r.path)))
    simp = ncrrt.simplify(r)
    for a, b in itertools.pairwise(simp):
        assert sp.motion_free(a, b)


# ---------------------------------------------------------------- goals and zoom on wrapped axes
def _brute_box_distance(p, lo, hi, period):
    """Distance to the box, trying every copy of it shifted by a period on circular axes."""
    shifts = [(-1, 0, 1) if w > 0 else (0,) for w in period]
    best = np.inf
    for k in itertools.product(*shifts):
        off = np.array(k) * period
        gap = np.maximum(np.maximum(lo + off - p, 0.0), p - hi - off)
        best = min(best, float(np.sqrt((gap * gap).sum())))
    return best


@pytest.mark.parametrize("seed", range(5))
def test_box_goal_distance_on_wrapped_axes_equals_brute_force(seed):
    from ncrrt.goals import Box, resolve_goal

    rng = np.random.default_rng(seed)
    period = np.array([2 * math.pi, 0.0, 2 * math.pi])
    lo = np.array([rng.uniform(-math.pi, math.pi), -0.5, rng.uniform(-math.pi, math.pi)])
    hi = lo + np.array([rng.uniform(0, 2.5), 1.0, rng.uniform(0, 2.5)])  # may pass pi
    point = lo + (hi - lo) / 2
    point[[0, 2]] = (point[[0, 2]] + math.pi) % (2 * math.pi) - math.pi
    rg = resolve_goal(Box(lo, hi, point), 3, 0.0, lambda n, q: np.asarray(q, float), period)
    pts = rng.uniform([-math.pi, -2, -math.pi], [math.pi, 2, math.pi], (400, 3))
    want = np.array([_brute_box_distance(p, lo, hi, period) for p in pts])
    assert np.allclose(rg.distance(pts), want)
    assert all(rg.satisfied(p) == (w == 0.0) for p, w in zip(pts, want, strict=True))


def test_box_goal_across_the_wrap_stops_at_the_first_node_inside():
    """A goal box on the far side of +-pi: the run ends at the first node (by index) that
    the brute-force distance puts inside it, and the approximate distance is wrapped."""

    @numba.njit
    def free(q):
        return True

    sp = ncrrt.BoxSpace([-math.pi, -1.0], [math.pi, 1.0], free, wrap=[True, False])
    box = ncrrt.goals.Box([2.9, -0.2], [3.4, 0.2], [3.0, 0.0])  # the arc 2.9 .. -2.88
    r = ncrrt.plan(sp, (-2.5, 0.0), box, planner="rrt-basic", seed=2, step=0.2)
    assert r.success
    period = np.array([2 * math.pi, 0.0])
    inside = [
        _brute_box_distance(q, np.array([2.9, -0.2]), np.array([3.4, 0.2]), period) == 0
        for q in r.nodes
    ]
    assert np.any(inside) and int(np.argmax(inside)) == r.goal_node
    assert r.nodes[r.goal_node][0] < 0 or r.nodes[r.goal_node][0] >= 2.9
    f = ncrrt.plan(
        sp, (-2.5, 0.0), (3.0, 0.0), planner="rrt-basic", seed=2, step=0.01, max_iterations=3
    )
    assert not f.success
    want = min(
        np.linalg.norm(ncrrt.goals.wrapped_delta(q, np.array([3.0, 0.0]), period)) for q in f.nodes
    )
    assert f.approx_goal_distance == pytest.approx(want)
    assert f.approx_goal_distance < 1.0  # the flat distance would be 5.5


@pytest.mark.parametrize("planner", ["rrt-goal-zoom", "rrt-goal-zoom-msl"])
def test_goal_zoom_box_is_wrap_aware(planner):
    """Every zoom draw lies within the half-width the brute-force wrapped distance gives
    (goal to the node that set the box), measured the shortest way round."""

    @numba.njit
    def free(q):
        return not (abs(q[0]) < 0.3 and abs(q[1]) < 2.0)

    sp = ncrrt.BoxSpace([-math.pi, -math.pi], [math.pi, math.pi], free, wrap=[True, True])
    goal = np.array([3.0, 0.0])
    r = ncrrt.plan(
        sp,
        (-3.0, 1.0),
        goal,
        planner=planner,
        seed=5,
        step=0.05,
        max_iterations=400,
        record_targets=True,
    )
    zoom = [i for i, k in enumerate(r.target_kinds) if k == "zoom"]
    assert len(zoom) >= 3
    per = np.array([2 * math.pi, 2 * math.pi])
    factor = 2.0 if planner.endswith("msl") else 1.0
    for i in zoom:
        node = r.nodes[r.cluster[i][0]]
        h = max(abs(t) for t in ncrrt.goals.wrapped_delta(goal, node, per))
        assert h < 1.0  # the tree starts 0.28 away across the wrap
        t = r.targets[i]
        assert np.all(t >= sp.lo) and np.all(t < sp.hi)
        if factor == 1.0:
            assert np.all(np.abs(ncrrt.goals.wrapped_delta(t, goal, per)) <= h + 1e-9)
