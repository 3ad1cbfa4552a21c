"""Car spaces, part two: RRT* costs are curve costs, simplify works along curves, and the
nearest-neighbour bounds (the lateral one) never exceed the curve cost."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

import ncrrt
from ncrrt._kernels.car import lateral_lb
from ncrrt.curves import dubins_path, reeds_shepp_path

from .car_check import path_problems
from .test_car import GOAL, SPACES, START

# a goal that needs turning: facing back, above the gap's line
TURN_GOAL = (50.0, 30.0, -math.pi)  # headings are kept in [-pi, pi)


def tree_edges(r):
    return [(r.nodes[p], r.nodes[i]) for i, p in enumerate(r.parents) if p >= 0]


# ---------------------------------------------------------------- RRT* on car spaces
@pytest.mark.parametrize("name", sorted(SPACES))
@pytest.mark.parametrize("planner", ["rrt-star", "ncrrt-star"])
def test_rrt_star_cost_is_the_curve_cost(name, planner):
    """Valid curves; the reported best cost is the sum of the path's curve costs (its
    arc length when unweighted); every tree edge, rewired ones too, a free curve parent
    -> child no longer than step (steering and the near radius are curve costs)."""
    sp = SPACES[name]
    step = 4.0
    r = ncrrt.plan(sp, START, TURN_GOAL, planner=planner, seed=3, step=step, max_iterations=1200)
    assert r.success
    assert path_problems(sp, r.path) == []
    assert np.allclose(r.path[0], START) and np.allclose(r.path[-1], TURN_GOAL)
    best = r.best_cost[-1, 2]
    assert best == pytest.approx(sp.path_cost(r.path), rel=1e-9)
    assert r.length == pytest.approx(sp.path_length(r.path), rel=1e-12)
    if name != "rs-weighted":
        assert best == pytest.approx(r.length, rel=1e-9)
    # the costs only fall, and each is a curve cost of the path it had then
    assert np.all(np.diff(r.best_cost[:, 2]) < 0)
    # steering drives step (arc length); a rewired edge costs at most r_n <= step
    lengths = [sp.curve(a, b).length for a, b in tree_edges(r)]
    assert max(lengths) <= step * (1 + 1e-9)
    for a, b in tree_edges(r)[::7]:
        assert sp.motion_free(a, b)


def test_rrt_star_rewires_by_curve_cost():
    """Rewiring happens (some node's parent is a later node) and the same seed gives the
    same tree; the k-nearest near set and the linear scan work too."""
    sp = SPACES["rs"]
    kw = {"planner": "rrt-star", "seed": 4, "step": 4.0, "max_iterations": 1500}
    r = ncrrt.plan(sp, START, TURN_GOAL, **kw)
    assert any(p > i for i, p in enumerate(r.parents))
    again = ncrrt.plan(sp, START, TURN_GOAL, **kw)
    assert np.array_equal(r.nodes, again.nodes) and np.array_equal(r.parents, again.parents)
    scan = ncrrt.plan(sp, START, TURN_GOAL, near="scan", **kw)
    assert np.array_equal(r.nodes, scan.nodes) and np.array_equal(r.parents, scan.parents)
    k = ncrrt.plan(sp, START, TURN_GOAL, rewire="k", **kw)
    assert k.success and path_problems(sp, k.path) == []
    assert k.best_cost[-1, 2] == pytest.approx(sp.path_cost(k.path), rel=1e-9)


def test_rrt_star_improves_on_its_first_car_path():
    sp = SPACES["dubins"]
    r = ncrrt.plan(sp, START, GOAL, planner="rrt-star", seed=1, step=4.0, max_iterations=1500)
    assert r.success
    assert r.best_cost[-1, 2] <= r.best_cost[0, 2]
    # a Dubins path from start to goal is at least their distance (48)
    assert r.best_cost[-1, 2] >= 48.0 - 1e-9


# ---------------------------------------------------------------- simplify on car spaces
@pytest.mark.parametrize("name", sorted(SPACES))
@pytest.mark.parametrize("smooth", [False, True])
def test_simplify_shortens_car_paths_along_curves(name, smooth):
    """The simplified path keeps its ends, every curve between its configurations passes
    the independent check, and its cost (the metric, summed over those curves) is not
    above the raw path's, and below it for a wandering path."""
    sp = SPACES[name]
    r = ncrrt.plan(sp, START, TURN_GOAL, planner="rrt-connect", seed=2, step=4.0)
    assert r.success and len(r.path) > 4
    q = ncrrt.simplify(r, seed=0, smooth=smooth)
    assert np.array_equal(q[0], r.path[0]) and np.array_equal(q[-1], r.path[-1])
    assert path_problems(sp, q) == []
    assert all(sp.motion_free(a, b) for a, b in itertools.pairwise(q))
    raw, new = sp.path_cost(r.path), sp.path_cost(q)
    assert new < raw * (1 - 1e-3)
    # the same seed, the same path
    assert np.array_equal(q, ncrrt.simplify(r, seed=0, smooth=smooth))


def test_simplify_on_a_car_space_is_not_chords():
    """A Dubins U-turn cannot be cut short by a chord: the car must go round. Simplify
    keeps a path whose curves are valid and whose length is the curves' (a chord-based
    length would be shorter than any Dubins path can be)."""
    sp = SPACES["dubins"]
    s, g = (20.0, 20.0, 0.0), (20.0, 28.0, math.pi)
    r = ncrrt.plan(sp, s, g, planner="rrt-connect", seed=1, step=4.0)
    assert r.success
    q = ncrrt.simplify(r, seed=3)
    assert path_problems(sp, q) == []
    assert sp.path_length(q) >= dubins_path(s, g, 4.0).length - 1e-9
    res = ncrrt.plan(sp, s, g, planner="rrt-connect", seed=1, step=4.0, simplify=True)
    assert res.simplified_length == pytest.approx(sp.path_length(res.simplified_path))
    assert res.simplified_length <= res.length + 1e-9


# ---------------------------------------------------------------- the lateral bound
@pytest.mark.parametrize("kind", ["dubins", "rs"])
def test_lateral_bound_holds(kind):
    """The lateral bound, from either end's heading line, never exceeds the shortest
    path's length (pairs within a few turning radii, where it is tightest), and it is
    within 3% of a single arc's length (asin's series cut after two terms)."""
    rng = np.random.default_rng(11)
    for _ in range(3000):
        a = np.r_[rng.uniform(-3, 3, 2), rng.uniform(-math.pi, math.pi)]
        b = np.r_[rng.uniform(-3, 3, 2), rng.uniform(-math.pi, math.pi)]
        c = dubins_path(a, b, 1.0) if kind == "dubins" else reeds_shepp_path(a, b, 1.0)
        d = b[:2] - a[:2]
        for th in (a[2], b[2]):
            h = abs(math.cos(th) * d[1] - math.sin(th) * d[0])
            assert lateral_lb(h, 1.0) <= c.length * (1 + 1e-12) + 1e-12
    for ang in (1e-9, 1e-4, 0.3, 1.0, math.pi / 2):  # a left arc of angle `ang`
        b = (math.sin(ang), 1.0 - math.cos(ang), ang)
        h = 2.0 * math.sin(0.5 * ang) ** 2  # 1 - cos(ang), without cancellation
        assert ang * 0.97 <= lateral_lb(h, 1.0) <= ang * (1 + 1e-12)
        c = reeds_shepp_path((0, 0, 0), b, 1.0)
        assert lateral_lb(h, 1.0) <= c.length * (1 + 1e-12) + 1e-12
