"""Car spaces (DubinsSpace, ReedsSheppSpace): metric, nearest neighbour, certified curve
checks, every family on them, goal trees grown backwards, and the independent check of
returned paths (tests/car_check.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

import ncrrt
from ncrrt._kernels.car import car_fix, car_tree_add
from ncrrt._kernels.link import ref_of
from ncrrt._kernels.tree import make_tree
from ncrrt._kernels.world import make_world
from ncrrt.car import DubinsSpace, ReedsSheppSpace
from ncrrt.codes import N_COUNTS
from ncrrt.curves import dubins_path, reeds_shepp_path
from ncrrt.errors import InputError

from .car_check import curve_poses, footprint_hits, outline, path_problems
from .conftest import rect_map

MAP = ncrrt.GridMap(rect_map(40, 60, [(28, 0, 32, 14), (28, 26, 32, 40), (10, 8, 14, 12)]))
START = (6.0, 20.0, 0.0)
GOAL = (54.0, 20.0, 0.0)


def spaces():
    return {
        "dubins": DubinsSpace(MAP, (4.0, 2.0), 4.0),
        "rs": ReedsSheppSpace(MAP, (4.0, 2.0), 4.0),
        "rs-weighted": ReedsSheppSpace(MAP, (4.0, 2.0), 4.0, reverse_cost=2.5, cusp_penalty=3.0),
    }


SPACES = spaces()


def random_poses(rng, n, space):
    lo, hi = space.lo, space.hi
    return lo + (hi - lo) * rng.random((n, 3))


# ---------------------------------------------------------------- the metric
@pytest.mark.parametrize("name", sorted(SPACES))
def test_metric_is_the_curve_cost(name):
    sp = SPACES[name]
    rng = np.random.default_rng(1)
    a, b = random_poses(rng, 50, sp), random_poses(rng, 50, sp)
    for p, q in zip(a, b, strict=True):
        if name == "dubins":
            want = dubins_path(p, q, 4.0).cost
        else:
            want = reeds_shepp_path(p, q, 4.0, sp.reverse_cost, sp.cusp_penalty).cost
        assert sp.distance(p, q) == pytest.approx(want, rel=1e-12, abs=1e-12)
        assert sp.curve(p, q).cost == pytest.approx(want, rel=1e-12, abs=1e-12)
        # the nearest neighbour's lower bound holds (`_kernels.car.length_lb`)
        phi = abs((q[2] - p[2] + math.pi) % (2 * math.pi) - math.pi)
        e = math.hypot(*(q[:2] - p[:2]))
        lb = max(4.0 * phi, e + 4.0 * (phi - 2 * math.sin(phi / 2)))
        assert min(1.0, sp.reverse_cost) * lb <= want * (1 + 1e-12)


@pytest.mark.parametrize("kind", ["dubins", "rs"])
def test_length_bound_holds_near_and_far(kind):
    """The bound on many pairs within a few turning radii (where it is tightest)."""
    rng = np.random.default_rng(7)
    for _ in range(3000):
        a = np.r_[rng.uniform(-3, 3, 2), rng.uniform(-math.pi, math.pi)]
        b = np.r_[rng.uniform(-3, 3, 2), rng.uniform(-math.pi, math.pi)]
        c = dubins_path(a, b, 1.0) if kind == "dubins" else reeds_shepp_path(a, b, 1.0)
        phi = abs((b[2] - a[2] + math.pi) % (2 * math.pi) - math.pi)
        e = math.hypot(*(b[:2] - a[:2]))
        assert max(phi, e + phi - 2 * math.sin(phi / 2)) <= c.length * (1 + 1e-12) + 1e-12


def test_weighted_metric_is_asymmetric_and_dubins_too():
    rng = np.random.default_rng(2)
    for sp in (SPACES["dubins"], SPACES["rs-weighted"]):
        a, b = random_poses(rng, 20, sp), random_poses(rng, 20, sp)
        gaps = [abs(sp.distance(p, q) - sp.distance(q, p)) for p, q in zip(a, b, strict=True)]
        assert max(gaps) > 1e-6
    rs = SPACES["rs"]
    for p, q in zip(random_poses(rng, 20, rs), random_poses(rng, 20, rs), strict=True):
        assert rs.distance(p, q) == pytest.approx(rs.distance(q, p), rel=1e-9)


# ---------------------------------------------------------------- nearest neighbour
@pytest.mark.parametrize("name", sorted(SPACES))
@pytest.mark.parametrize("reverse", [False, True])
def test_nearest_is_the_brute_force_scan(name, reverse):
    sp = SPACES[name]
    rng = np.random.default_rng(3)
    nodes = random_poses(rng, 300, sp)
    nodes[150:160] = nodes[10]  # ties: the lowest index wins
    queries = np.concatenate([random_poses(rng, 60, sp), nodes[[10, 42]]])
    got = sp.nearest(nodes, queries, reverse=reverse)
    for k, q in enumerate(queries):
        d = [sp.distance(q, v) if reverse else sp.distance(v, q) for v in nodes]
        assert got[k] == int(np.argmin(d)), (k, got[k], np.argmin(d))
    # a cluster of equal points in one bucket: the index falls back to a linear scan
    same = np.repeat(nodes[:1], 40, axis=0)
    assert list(sp.nearest(same, queries[:5], reverse=reverse)) == [0] * 5


@pytest.mark.xdist_group("car-box-bound")  # both cases on one worker: one compile
@pytest.mark.parametrize("name", ["dubins", "rs-weighted"])
def test_box_bound_holds_for_every_pose_in_the_box(name):
    """`_box_lb` (the k-d boxes' bound in `car_nearest`) is below the cost, either way,
    between the query and poses drawn in the box, boxes near the query and far."""
    from ncrrt._kernels.car import _box_lb

    sp = SPACES[name]
    rng = np.random.default_rng(11)
    r = sp.turning_radius
    lbf = min(1.0, sp.reverse_cost)
    for _ in range(300):
        q = random_poses(rng, 1, sp)[0]
        lo = q[:2] + rng.normal(0, 6, 2)
        hi = lo + rng.uniform(0, 5, 2)
        t0 = rng.uniform(-math.pi, math.pi)
        t1 = min(math.pi, t0 + rng.uniform(0, 3))
        box = np.array([[0.0, lo[0], lo[1], t0, hi[0], hi[1], t1]])
        # the cut given, as `car_nearest` calls it (its default, inf: no cut): the
        # compiled copy the product uses
        b = _box_lb(box, 0, lbf, r, q, math.cos(q[2]), math.sin(q[2]), math.inf)
        pts = np.column_stack([rng.uniform(lo[0], hi[0], 20), rng.uniform(lo[1], hi[1], 20)])
        pts = np.column_stack([pts, rng.uniform(t0, t1, 20)])
        pts[0] = (lo[0], lo[1], t0)  # a corner
        for p in pts:
            assert b <= sp.distance(p, q) * (1 + 1e-12) + 1e-12
            assert b <= sp.distance(q, p) * (1 + 1e-12) + 1e-12


def test_nearest_in_a_grown_tree_is_the_brute_force_scan():
    """Nodes clustered like a tree's (many leaves, boxes of every shape), queries near
    them and far: the heap search gives the scan's answer, ties to the lowest index."""
    sp = SPACES["rs"]
    rng = np.random.default_rng(5)
    walk = np.cumsum(rng.normal(0, 1.5, (600, 2)), axis=0) % (sp.hi[:2] - 1.0)
    nodes = np.column_stack([walk, rng.uniform(-math.pi, math.pi, 600)])
    nodes[300:320] = nodes[7]
    queries = np.concatenate([nodes[rng.integers(0, 600, 30)] + rng.normal(0, 0.5, (30, 3))])
    queries = np.concatenate([queries, random_poses(rng, 30, sp), nodes[[7, 310]]])
    for reverse in (False, True):
        got = sp.nearest(nodes, queries, reverse=reverse)
        for k, q in enumerate(queries):
            d = [sp.distance(q, v) if reverse else sp.distance(v, q) for v in nodes]
            assert got[k] == int(np.argmin(d)), (reverse, k)


def test_nearest_is_not_the_euclidean_nearest():
    """A node just behind the query is Euclidean-nearest but a loop away for Dubins."""
    sp = SPACES["dubins"]
    nodes = np.array([[20.0, 20.0, 0.0], [10.0, 20.0, 0.0]])
    q = np.array([[19.0, 20.0, 0.0]])
    assert sp.nearest(nodes, q)[0] == 1
    assert sp.nearest(nodes, q, reverse=True)[0] == 0


# ---------------------------------------------------------------- motions
@pytest.mark.parametrize("name", sorted(SPACES))
def test_accepted_motions_pass_the_independent_check(name):
    sp = SPACES[name]
    rng = np.random.default_rng(4)
    accepted = 0
    for _ in range(150):
        a = random_poses(rng, 1, sp)[0]
        b = a.copy()
        b[:2] += rng.normal(0, 8, 2)
        b[2] = rng.uniform(-math.pi, math.pi)
        b = sp.canonical(b)
        if not sp.motion_free(a, b):
            continue
        accepted += 1
        assert path_problems(sp, [a, b]) == []
    assert accepted > 10


def test_point_check_shortcuts_give_the_exact_answer():
    """`car_point_free` (what the loops' samplers and the curve checks' end poses run:
    the vertex and bounding-box shortcuts) agrees with the exact footprint test on
    poses everywhere, at walls, at the border and in the open, and with a disc."""
    from ncrrt._kernels.car import car_point_free

    b = np.zeros((30, 40), dtype=bool)
    b[10:12, 10:30] = True
    b[20, 5] = True
    b[0:3, 35:40] = True
    spaces = [*SPACES.values(), ReedsSheppSpace(ncrrt.GridMap(b), (3.0, 1.2), 2.0)]
    spaces.append(DubinsSpace(ncrrt.GridMap(b), 0.7, 2.0))
    rng = np.random.default_rng(9)
    counts = np.zeros(N_COUNTS, dtype=np.int64)
    for sp in spaces:
        qs = sp.canonical(random_poses(rng, 3000, sp))
        want = sp.is_free(qs)
        assert 0 < want.sum() < len(qs)
        for q, w in zip(qs, want, strict=True):
            got = car_point_free(
                sp._data,
                sp._blocked,
                sp._org,
                sp._inv,
                sp.lo,
                sp.hi,
                np.ascontiguousarray(q),
                counts,
            )
            assert got == w, (sp, q)


def test_motion_into_a_wall_is_refused():
    sp = SPACES["rs"]
    assert sp.motion_free((6, 20, 0), (20, 20, 0))
    assert not sp.motion_free((20, 20, 0), (40, 4, 0))  # through the wall at x 28-32
    assert not sp.motion_free((6, 20, 0), (6, 1.5, 0))  # the footprint leaves the map


def test_disc_footprint_is_a_polygon_around_the_disc():
    sp = DubinsSpace(MAP, 1.5, 3.0)
    r = np.hypot(sp.footprint[:, 0], sp.footprint[:, 1])
    assert len(sp.footprint) == 16 and np.all(r >= 1.5) and np.all(r <= 1.5 * 1.02)
    # the polygon's sides touch the disc: its edge midpoints are at the radius
    mid = 0.5 * (sp.footprint + np.roll(sp.footprint, -1, axis=0))
    assert np.allclose(np.hypot(mid[:, 0], mid[:, 1]), 1.5)
    assert sp.is_free((6, 20, 1.0)) and not sp.is_free((27.0, 5.0, 0.0))


# ---------------------------------------------------------------- planning
FAMILIES = ["rrt-goal-bias", "ncrrt-goal-bias", "rrt-dd", "rrt-connect", "rrt-blossom-connect"]


def check_result(sp, r, step, start=START, goal=GOAL):
    assert r.success, r.summary()
    assert np.allclose(r.path[0], sp.canonical(start)) and np.allclose(r.path[-1], goal)
    assert path_problems(sp, r.path) == []
    curves = sp.curves_of(r.path)
    assert r.length == pytest.approx(sum(c.length for c in curves), rel=1e-12)
    assert all(c.length <= step * (1 + 1e-9) for c in curves)


@pytest.mark.parametrize("name", sorted(SPACES))
@pytest.mark.parametrize("planner", FAMILIES)
def test_families_plan_valid_curve_paths(name, planner):
    sp = SPACES[name]
    r = ncrrt.plan(sp, START, GOAL, planner=planner, seed=5, step=4.0, max_iterations=4000)
    check_result(sp, r, 4.0)
    again = ncrrt.plan(sp, START, GOAL, planner=planner, seed=5, step=4.0, max_iterations=4000)
    assert np.array_equal(r.nodes, again.nodes) and np.array_equal(r.path, again.path)


@pytest.mark.parametrize("name", ["dubins", "rs-weighted"])
@pytest.mark.parametrize("planner", ["rrt-connect", "rrt-blossom-connect"])
def test_goal_tree_grows_backwards(name, planner):
    """Each goal-tree edge is a curve the car drives from the child into its parent
    (toward the goal), no longer than step; each start-tree edge, parent to child."""
    sp = SPACES[name]
    step = 4.0
    r = ncrrt.plan(sp, START, GOAL, planner=planner, seed=6, step=step, max_iterations=4000)
    check_result(sp, r, step)
    assert len(r.nodes2) > 5
    back = [sp.curve(r.nodes2[i], r.nodes2[p]).length for i, p in enumerate(r.parents2) if p >= 0]
    fwd = [sp.curve(r.nodes[p], r.nodes[i]).length for i, p in enumerate(r.parents) if p >= 0]
    if planner == "rrt-connect":  # blossom steps are straight in (x, y, heading)
        assert max(back) <= step * (1 + 1e-9)
        assert max(fwd) <= step * (1 + 1e-9)
    if name == "dubins":  # the other way round the edges would be loops
        wrong = [
            sp.curve(r.nodes2[p], r.nodes2[i]).length for i, p in enumerate(r.parents2) if p >= 0
        ]
        assert max(wrong) > 2 * step
    # every goal-tree edge was checked as the curve the path drives
    for i, p in enumerate(r.parents2):
        if p >= 0:
            assert path_problems(sp, [r.nodes2[i], r.nodes2[p]]) == []


def test_goal_step_uses_the_curve_metric():
    """A goal exactly behind the start is within step in the plane but not for Dubins:
    the goal step must not count it as near, and the run still succeeds."""
    sp = SPACES["dubins"]
    s, g = (20.0, 20.0, 0.0), (18.0, 20.0, 0.0)
    r = ncrrt.plan(sp, s, g, planner="rrt-goal-bias", seed=2, step=4.0, max_iterations=4000)
    check_result(sp, r, 4.0, s, g)
    assert r.length > 2 * math.pi * 4.0 * 0.9  # a loop round, not a 2-unit hop


def test_rrt_star_paths_are_valid_curves():
    sp = SPACES["rs"]
    r = ncrrt.plan(sp, START, GOAL, planner="rrt-star", seed=1, step=4.0, max_iterations=600)
    assert r.success
    assert path_problems(sp, r.path) == []
    assert r.length == pytest.approx(sp.path_length(r.path))


def test_start_equals_goal_and_refusals():
    sp = SPACES["rs"]
    r = ncrrt.plan(sp, START, START, planner="rrt-connect", seed=1)
    assert r.success and len(r.path) == 1 and r.length == 0.0
    with pytest.raises(InputError, match="car space"):
        ncrrt.plan(sp, START, GOAL, planner="rrt-goal-bias", goal_tolerance=1.0)
    with pytest.raises(InputError, match="in an obstacle"):
        ncrrt.plan(sp, START, (30.0, 5.0, 0.0), planner="rrt-goal-bias")
    for bad in (dict(turning_radius=0), dict(turning_radius=float("nan"))):
        with pytest.raises(InputError, match="turning radius"):
            DubinsSpace(MAP, (4, 2), **bad)
    with pytest.raises(InputError, match="reverse_cost"):
        ReedsSheppSpace(MAP, (4, 2), 3.0, reverse_cost=0)
    with pytest.raises(InputError, match="cusp_penalty"):
        ReedsSheppSpace(MAP, (4, 2), 3.0, cusp_penalty=-1)
    with pytest.raises(InputError, match="footprint"):
        DubinsSpace(MAP, "wide", 3.0)
    with pytest.raises(InputError, match="radius"):
        DubinsSpace(MAP, -1.0, 3.0)


def test_box_goal_on_a_car_space():
    sp = SPACES["rs"]
    box = ncrrt.goals.Box((50, 16, -0.5), (56, 24, 0.5))
    r = ncrrt.plan(sp, START, box, planner="rrt-goal-bias", seed=3, step=4.0)
    assert r.success and path_problems(sp, r.path) == []
    assert np.all(r.path[-1] >= box.lo) and np.all(r.path[-1] <= box.hi)


def test_cusps_and_samples():
    sp = SPACES["rs"]
    path = np.array([[20.0, 20.0, 0.0], [20.0, 22.0, 0.0]])  # a sideways step: reversing
    c = sp.curve(*path)
    assert sp.cusps(path).shape == (c.cusps, 3) and c.cusps >= 1
    pts = sp.sample(path, 0.1)
    assert np.allclose(pts[0, :3], path[0]) and np.allclose(pts[-1, :2], path[1, :2])
    assert set(np.unique(pts[:, 3])) == {-1.0, 1.0}
    assert SPACES["dubins"].cusps(path).shape == (0, 3)


# ---------------------------------------------------------------- the checker itself
def test_checker_finds_overlaps():
    b = np.zeros((10, 10), dtype=bool)
    b[4, 4] = True
    sq = np.array([[0.5, 0.5], [-0.5, 0.5], [-0.5, -0.5], [0.5, -0.5]])
    assert not footprint_hits(outline(sq, (2.0, 2.0, 0.0)), b)
    assert footprint_hits(outline(sq, (3.5, 4.5, 0.0)), b)  # touches the cell's side
    assert footprint_hits(outline(sq * 3, (4.5, 4.5, 0.3)), b)  # the cell inside it
    assert footprint_hits(outline(sq * 0.2, (4.5, 4.5, 0.0)), b)  # inside the cell
    assert footprint_hits(outline(sq, (0.5, 5.0, 0.0)), b)  # on the map's border
    p = dubins_path((0, 0, 0), (2, 3, 0), 1.0)
    poses = curve_poses((0, 0, 0), p.word, p.segments, 1.0, 0.05)
    assert np.allclose(poses[-1], (2, 3, 0), atol=1e-9)


# ---------------------------------------------------------------- the property test
@st.composite
def car_problems(draw):
    rows, cols = draw(st.integers(16, 28)), draw(st.integers(20, 36))
    b = np.zeros((rows, cols), dtype=bool)
    for _ in range(draw(st.integers(0, 5))):
        r0, c0 = draw(st.integers(0, rows - 2)), draw(st.integers(0, cols - 2))
        b[r0 : r0 + draw(st.integers(1, 6)), c0 : c0 + draw(st.integers(1, 6))] = True
    kind = draw(st.sampled_from(["rect", "poly", "disc"]))
    if kind == "rect":
        fp = (draw(st.floats(0.5, 3.0)), draw(st.floats(0.3, 2.0)))
    elif kind == "disc":
        fp = draw(st.floats(0.2, 1.2))
    else:
        n = draw(st.integers(3, 6))
        ang = np.sort(np.array(draw(st.lists(st.floats(0, 6.2), min_size=n, max_size=n))))
        rad = np.array(draw(st.lists(st.floats(0.3, 1.5), min_size=n, max_size=n)))
        fp = np.stack([rad * np.cos(ang), rad * np.sin(ang)], 1)
    radius = draw(st.floats(0.8, 4.0))
    rs = draw(st.booleans())
    planner = draw(st.sampled_from(["rrt-connect", "rrt-goal-bias", "rrt-blossom-connect"]))
    seed = draw(st.integers(0, 2**31))
    return b, fp, radius, rs, planner, seed


@settings(max_examples=25)
@given(car_problems())
def test_property_returned_paths_never_touch_a_blocked_cell(problem):
    b, fp, radius, rs, planner, seed = problem
    m = ncrrt.GridMap(b)
    try:
        sp = ReedsSheppSpace(m, fp, radius) if rs else DubinsSpace(m, fp, radius)
    except InputError:  # a degenerate polygon
        return
    rng = np.random.default_rng(seed)
    free = []
    for _ in range(400):
        q = sp.canonical(sp.lo + (sp.hi - sp.lo) * rng.random(3))
        if sp.is_free(q):
            free.append(q)
        if len(free) == 2:
            break
    if len(free) < 2:
        return
    r = ncrrt.plan(sp, free[0], free[1], planner=planner, seed=seed, step=2.0, max_iterations=600)
    if r.success:
        assert path_problems(sp, r.path) == []
    # and motions the planner accepted: start-tree edges, parent to child
    edges = [(r.nodes[p], r.nodes[i]) for i, p in enumerate(r.parents) if p >= 0]
    for a, c in edges[:20]:
        assert path_problems(sp, [a, c]) == []


def test_near_clearance_is_the_exact_distance_to_nearby_cells():
    """`near_clearance` (cell units) against the footprint's edges sampled every 0.002
    cells, measured to every blocked cell and the map's border."""
    from ncrrt._kernels.car import NEAR, near_clearance

    sp = SPACES["rs"]
    g = sp.map
    rng = np.random.default_rng(8)
    rr, cc = np.nonzero(g.blocked)
    seen_near = 0
    for _ in range(100):  # about 70 free poses, 30 of them near a cell
        q = sp.lo + (sp.hi - sp.lo) * rng.random(3)
        if not sp.is_free(q):
            continue
        got = near_clearance(sp._data, sp._blocked, sp._org, sp._inv, q)
        poly = outline(sp.footprint, q)
        pts = np.concatenate(
            [
                a + np.linspace(0, 1, 2001)[:, None] * (b - a)
                for a, b in zip(poly, np.roll(poly, -1, 0), strict=True)
            ]
        )
        gx = np.maximum(np.maximum(cc[None, :] - pts[:, :1], 0), pts[:, :1] - cc[None, :] - 1)
        gy = np.maximum(np.maximum(rr[None, :] - pts[:, 1:], 0), pts[:, 1:] - rr[None, :] - 1)
        d = np.sqrt(gx**2 + gy**2).min()
        border = min(
            pts[:, 0].min(), pts[:, 1].min(), g.cols - pts[:, 0].max(), g.rows - pts[:, 1].max()
        )
        want = min(d, border, NEAR)
        assert got <= want + 1e-9 and got >= want - 0.002, (q, got, want)
        seen_near += want < NEAR
    assert seen_near > 10


def _near_clearance_full(sp, q):
    """`near_clearance` without its cuts: every boundary cell within NEAR cells of each
    edge's box measured by the kernel's own `_seg_box`, and the map's border."""
    from ncrrt._kernels.car import NEAR, _seg_box

    g = sp.map
    b = g.blocked
    free = ~np.pad(b, 1, constant_values=True)
    boundary = b & (free[:-2, 1:-1] | free[2:, 1:-1] | free[1:-1, :-2] | free[1:-1, 2:])
    org = sp._org
    inv = sp._inv
    c, s = math.cos(q[2]), math.sin(q[2])
    v = np.asarray(sp.footprint, dtype=float)
    pts = [
        ((q[0] + c * x - s * y - org[0]) * inv, (q[1] + s * x + c * y - org[1]) * inv) for x, y in v
    ]
    best = float(NEAR)
    for (ax, ay), (bx, by) in zip(pts, pts[1:] + pts[:1], strict=True):
        best = min(best, ax, ay, g.cols - ax, g.rows - ay, bx, by, g.cols - bx, g.rows - by)
        c0 = max(0, math.floor(min(ax, bx) - NEAR))
        c1 = min(g.cols - 1, math.floor(max(ax, bx) + NEAR))
        r0 = max(0, math.floor(min(ay, by) - NEAR))
        r1 = min(g.rows - 1, math.floor(max(ay, by) + NEAR))
        for r, cc in zip(*np.nonzero(boundary[r0 : r1 + 1, c0 : c1 + 1]), strict=True):
            best = min(best, _seg_box(ax, ay, bx, by, float(cc + c0), float(r + r0)))
    return max(best, 0.0)


def _near_wall_poses(sp, rng, n):
    """Free poses within a few cells of the walls (where `near_clearance` measures and the
    shortcuts are least sure), some axis-aligned on the cell lattice."""
    out = []
    cell = sp.map.cell_size
    while len(out) < n:
        q = sp.lo + (sp.hi - sp.lo) * rng.random(3)
        if rng.random() < 0.3:
            q[:2] = np.round(q[:2] / cell * 2) * cell / 2
            q[2] = rng.choice([0.0, math.pi / 2, -math.pi / 2, math.pi / 4])
        if sp.is_free(q) and sp.clearance(q) < 3 * cell:
            out.append(q)
    return np.array(out)


def test_near_clearance_cuts_change_nothing():
    """`near_clearance` skips rows and cells whose lower bound shows they are no nearer
    than the best: bit for bit the full scan's value, near walls and at lattice poses."""
    from ncrrt._kernels.car import near_clearance

    b = np.zeros((40, 50), dtype=bool)
    b[10:12, 5:45] = True
    b[25:40, 20:23] = True
    b[30, 5] = True
    b[0:2, :] = True
    spaces = [
        SPACES["rs"],
        ReedsSheppSpace(ncrrt.GridMap(b, cell_size=0.25), (3.0, 1.2), 2.0),
        DubinsSpace(ncrrt.GridMap(b), 1.3, 2.0),
    ]
    rng = np.random.default_rng(12)
    for sp in spaces:
        seen = 0
        for q in _near_wall_poses(sp, rng, 150):
            q = np.ascontiguousarray(sp.canonical(q))
            got = near_clearance(sp._data, sp._blocked, sp._org, sp._inv, q)
            assert got == _near_clearance_full(sp, q), (sp, q)
            seen += got < 2.0
        assert seen > 50


def test_strips_shortcut_agrees_with_the_exact_test_near_walls():
    """`car_hits`' shortcuts (vertex, box, strips) against the exact footprint test on
    poses at the walls, axis-aligned on the cell lattice too, where the strips decide."""
    from ncrrt._kernels.car import car_point_free

    b = np.zeros((40, 50), dtype=bool)
    b[10:12, 5:45] = True
    b[25:40, 20:23] = True
    b[30, 5] = True
    spaces = [
        SPACES["rs"],
        ReedsSheppSpace(ncrrt.GridMap(b, cell_size=0.25), (3.0, 1.2), 2.0),
        ReedsSheppSpace(ncrrt.GridMap(b), [(0, 0), (3, 0), (3, 2), (1.5, 0.6), (0, 2)], 2.0),
        DubinsSpace(ncrrt.GridMap(b), 1.3, 2.0),
    ]
    rng = np.random.default_rng(13)
    counts = np.zeros(N_COUNTS, dtype=np.int64)
    for sp in spaces:
        cell = sp.map.cell_size
        qs = sp.lo + (sp.hi - sp.lo) * rng.random((4000, 3))
        lat = rng.random(4000) < 0.4
        qs[lat, :2] = np.round(qs[lat, :2] / cell * 2) * cell / 2
        qs[lat, 2] = rng.choice([0.0, math.pi / 2, -math.pi / 2, math.pi, math.pi / 4], lat.sum())
        qs = sp.canonical(qs)
        want = sp.is_free(qs)
        assert 0.05 < want.mean() < 0.95
        for q, w in zip(qs, want, strict=True):
            got = car_point_free(
                sp._data,
                sp._blocked,
                sp._org,
                sp._inv,
                sp.lo,
                sp.hi,
                np.ascontiguousarray(q),
                counts,
            )
            assert got == w, (sp, q)


def _extend(sp, a, b, rev, kept=None, kpose=None, krev=None):
    """`car_extend` from a toward b (step 2.5, direction `rev`), with the curve `kept`
    (word, l0..l4, length) kept for poses `kpose` (a, b) and direction `krev`: (outcome,
    new pose)."""
    from ncrrt._kernels import car as K

    blk = np.zeros(K.BLK)
    blk[K.B_A : K.B_A + 3] = a
    blk[K.B_B : K.B_B + 3] = b
    blk[K.B_STEP] = 2.5
    blk[K.B_REV] = rev
    if kept is not None:
        blk[K.K_OK] = 1.0
        blk[K.K_A : K.K_A + 6] = kpose
        blk[K.K_REV] = rev if krev is None else krev
        blk[K.K_W : K.K_W + 7] = kept
    counts = np.zeros(N_COUNTS, dtype=np.int64)
    rc = K.car_extend(
        sp._data, sp._blocked, sp._org, sp._inv, sp.lo, sp.hi, blk, np.empty(3), counts
    )
    return rc, tuple(blk[K.B_OUT : K.B_OUT + 3]) if rc != K.TRAPPED else ()


@pytest.mark.parametrize("name", ["dubins", "rs", "rs-weighted"])
def test_extend_uses_the_kept_curve_only_for_its_own_poses(name):
    """EXTEND (`car_extend`) takes the curve `car_nearest` kept only when its poses and
    direction are EXTEND's exactly: with the right curve kept, or a wrong one kept for
    other poses (one ulp off, or the other direction), it gives what computing the
    curve gives; a wrong curve kept for its very poses shows that it is taken."""
    from ncrrt._kernels import car as K

    sp = SPACES[name]
    rng = np.random.default_rng(14)
    wrong = (float(K.STEER.shape[0] - 1), 0.3, -0.2, 0.1, 0.0, 0.0, 0.6 * sp.turning_radius)
    taken = 0
    for _ in range(300):
        a = sp.canonical(random_poses(rng, 1, sp)[0])
        b = a + np.r_[rng.normal(0, 6, 2), rng.normal(0, 1.0)]
        rev = float(rng.random() < 0.5)
        want = _extend(sp, a, b, rev)
        f, t = (b, a) if rev else (a, b)
        right = K.car_path(sp._data, *f, *t)[:7]
        poses = np.r_[a, b]
        assert _extend(sp, a, b, rev, right, poses) == want
        off = poses.copy()
        i = rng.integers(6)
        off[i] = np.nextafter(off[i], np.inf)
        assert _extend(sp, a, b, rev, wrong, off) == want
        assert _extend(sp, a, b, rev, wrong, poses, 1.0 - rev) == want
        taken += _extend(sp, a, b, rev, wrong, poses) != want
    assert taken > 30


@njit(cache=False)
def _goal_nearest_kept(kind, blocked, wf, lo, hi, kaddr, nodes, goal, rev):
    """Add `nodes` one by one to a car tree of direction `rev` (`car_tree_add`): after
    each, the node it keeps as the nearest the goal and that cost squared."""
    counts = np.zeros(N_COUNTS, dtype=np.int64)
    flags = np.zeros(4, dtype=np.int64)
    world = make_world(kind, blocked, wf, lo, hi, 0, kaddr, counts, flags, 3, 3)
    cap = nodes.shape[0]
    tree = make_tree(np.empty((cap, 3)), np.empty(cap, dtype=np.int64), world.period)
    for j in range(3):
        tree.nodes[0, j] = nodes[0, j]
    tree.meta[0] = 1
    # the moves as a plan calls them, the records by reference: the product's compiled
    # copies (from the disk cache), not ones for records by value that only this test uses
    tref = ref_of(tree)
    car_fix(ref_of(world), tref, rev, goal)
    wa = np.int64(world.wctx.ctypes.data)
    out = np.empty((cap, 2))
    out[0, 0] = tree.meta[1]
    out[0, 1] = tree.fmeta[0]
    for i in range(1, cap):
        car_tree_add(tref, 0, nodes[i], goal, wa)
        out[i, 0] = tree.meta[1]
        out[i, 1] = tree.fmeta[0]
    return out


# one worker for the four cases: the kernel above compiles (it links the moves' cached
# copies) in each worker that runs one, and the next case starts on the other worker
# while the first compiles
@pytest.mark.xdist_group("car-goal-nearest")
@pytest.mark.parametrize("name", ["dubins", "rs-weighted"])
@pytest.mark.parametrize("rev", [0, 1])
def test_tree_keeps_the_node_nearest_the_goal(name, rev):
    """`car_tree_add` skips costing a node whose lower bound shows it no nearer the goal
    than the best: the node it keeps is still the first of the least cost (by the curve
    the tree's direction drives), and its cost squared is that cost's."""
    from ncrrt._kernels.car import entry_address

    sp = SPACES[name]
    rng = np.random.default_rng(15)
    goal = np.ascontiguousarray(sp.canonical(random_poses(rng, 1, sp)[0]))
    nodes = sp.canonical(random_poses(rng, 600, sp))
    nodes[100:] = goal + np.c_[rng.normal(0, 2, (500, 2)), rng.normal(0, 0.5, 500)]
    nodes = np.ascontiguousarray(sp.canonical(nodes))
    got = _goal_nearest_kept(
        sp.kind, sp._blocked, sp._wf, sp.lo, sp.hi, entry_address(), nodes, goal, rev
    )
    cost = np.array([sp.distance(goal, p) if rev else sp.distance(p, goal) for p in nodes])
    for i in range(len(nodes)):
        k = int(np.argmin(cost[: i + 1]))
        assert got[i, 0] == k and got[i, 1] == pytest.approx(cost[k] ** 2, rel=1e-12), i


def test_cli_plans_benches_and_reports_a_car_scenario(tmp_path, capsys):
    from ncrrt.cli import main

    png = tmp_path / "car.png"
    argv = ["plan", "--scenario", "car-map-radius", "--planner", "rrt-connect"]
    assert main([*argv, "--start", "3,4,0", "--plot", str(png)]) == 0
    assert png.stat().st_size > 1000
    assert "path found" in capsys.readouterr().out
    assert main([*argv, "--start", "3,4"]) == 2  # a car's start has a heading
    db = tmp_path / "car.db"
    bench = ["bench", "--db", str(db), "--scenarios", "car-map-radius", "car-doorway-turn"]
    assert main([*bench, "--planners", "rrt-connect", "--trials", "2", "--workers", "1"]) == 0
    assert main(["report", str(db), "--out", str(tmp_path / "rep")]) == 0
    text = (tmp_path / "rep" / "report.md").read_text()
    assert "car-doorway-turn" in text and "dubins car" in text
