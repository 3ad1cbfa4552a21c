"""The informed sampler (Informed RRT*, Gammell et al. 2014) and informed-rrt-star:
its draws lie in the prolate hyperspheroid and the space, uniformly; before a solution
it is RRT*'s uniform draw, so the two planners grow the same tree up to then."""

import math

import numba
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import ncrrt
from ncrrt import codes
from ncrrt._kernels.link import ref_of
from ncrrt._kernels.world import X_BEST, random_state
from ncrrt.samplers.informed import INFORMED, MISS, UNIFORM, kernel
from ncrrt.simplify import _world as make_world  # a World from Python

from . import reference as ref
from .test_kernels import SLIT_GOAL, SLIT_START, slit_map


@numba.njit
def _random_state(world, rng, q):
    """`world.random_state`, a helper only compiled code calls, called from here as a
    plan calls it: the World by reference (the product's compiled copy, from the disk
    cache, instead of one for a World by value that only the tests would use)."""
    return random_state(ref_of(world), rng, q)


@numba.njit
def _kernel(k, world, nodes, goal, rng, fp, ip, data, out, info):
    """The sampler's kernel called as its entry calls it in a plan: the World by
    reference (so the product's compiled kernel is the one tested)."""
    return kernel(k, ref_of(world), nodes, goal, 0, rng, fp, ip, data, out, info)


# The tests that call the sampler's kernel from Python (`draws`) compile the two small
# wrappers above: on one worker, so that only one process compiles them
ON_ONE_WORKER = pytest.mark.xdist_group("informed-kernel")


def world_of(blocked, periods=()):
    """A grid World (cell size 1) with the axis periods `periods` (empty: flat)."""
    wf = np.array([0.0, 0.0, 1.0, 1.0, float(len(periods)), *periods])
    h, w = blocked.shape
    grid = np.ascontiguousarray(blocked).view(np.uint8)
    grid.flags.writeable = False  # read-only as a plan packs it: the World type compiled
    return make_world(
        codes.WORLD_GRID,
        grid,
        wf,
        np.zeros(2),
        np.array([float(w), float(h)]),
        0,
        0,
        4,
        np.zeros(codes.N_COUNTS, np.int64),
        np.zeros(4, np.int64),
    )


def draws(world, start, goal, best, n, seed, attempts=1000, slack=0.0):
    """n draws of the kernel with the published best cost `best`: (points, outcomes)."""
    sol = np.array([best, slack])
    world.wctx[X_BEST] = sol.ctypes.data
    nodes = np.array([start], dtype=float)
    g = np.array(goal, dtype=float)
    rng = ncrrt.run_inputs.rng_state(seed)
    fp, ip = np.zeros(1), np.array([attempts], dtype=np.int64)
    data = np.zeros(1, dtype=np.int64)
    info = np.zeros(2, dtype=np.int64)
    pts, outs = np.empty((n, 2)), np.empty(n, dtype=np.int64)
    for i in range(n):
        out = np.empty(2)
        outs[i] = _kernel(i + 1, world, nodes, g, rng, fp, ip, data, out, info)
        pts[i] = out
    world.wctx[X_BEST] = 0
    del sol
    return pts, outs


def heuristic(p, start, goal, periods=()):
    def dist(a, b):
        s = 0.0
        for j in range(2):
            t = abs(a[j] - b[j])
            if j < len(periods) and periods[j] > 0:
                t = min(t, periods[j] - t)
            s += t * t
        return math.sqrt(s)

    return dist(start, p) + dist(p, goal)


@ON_ONE_WORKER
@given(
    st.floats(5, 95),
    st.floats(5, 95),
    st.floats(5, 95),
    st.floats(5, 95),
    st.floats(1.0001, 3.0),
    st.integers(0, 2**32),
    st.booleans(),
)
def test_draws_lie_in_the_spheroid_and_the_space(sx, sy, gx, gy, ratio, seed, wrapped):
    blocked = np.zeros((100, 100), dtype=bool)
    blocked[40:60, 40:60] = True
    start, goal = (sx, sy), (gx, gy)
    if blocked[int(sy), int(sx)] or blocked[int(gy), int(gx)]:
        return
    periods = (100.0, 0.0) if wrapped else ()
    c_min = heuristic(start, start, goal, periods)  # |start - goal|
    if c_min < 1e-6:
        return
    c = c_min * ratio
    world = world_of(blocked, periods)
    pts, outs = draws(world, start, goal, c, 60, seed)
    for p, o in zip(pts, outs, strict=True):
        assert o in (INFORMED, MISS)
        assert 0 <= p[0] <= 100 and 0 <= p[1] <= 100
        assert not blocked[int(p[1]), int(p[0])]  # free: a valid target
        if o == INFORMED:
            assert heuristic(p, start, goal, periods) <= c * (1 + 1e-9)


@ON_ONE_WORKER
def test_before_a_solution_it_is_uniform():
    world = world_of(np.zeros((50, 50), dtype=bool))
    pts, outs = draws(world, (5.0, 5.0), (45.0, 45.0), math.inf, 50, 3)
    assert set(outs.tolist()) == {UNIFORM}
    world2 = world_of(np.zeros((50, 50), dtype=bool))  # the same draws as RANDOM_STATE
    rng = ncrrt.run_inputs.rng_state(3)
    for p in pts:
        q = np.empty(2)
        assert _random_state(world2, rng, q)
        np.testing.assert_array_equal(p, q)
    # an unbounded goal slack (a predicate goal) keeps it uniform after a solution too
    _, outs = draws(world, (5.0, 5.0), (45.0, 45.0), 80.0, 20, 3, slack=math.inf)
    assert set(outs.tolist()) == {UNIFORM}


@ON_ONE_WORKER
@pytest.mark.parametrize("c", [50.0, 70.0, 200.0])
def test_draws_are_uniform_in_the_informed_set(c):
    """Fixed seeds: the fraction of draws in the inner quarter of the set and in each
    half along the axis matches its area share within a few binomial deviations; c = 200
    is past the box, so the box-rejection mode is the one tested there."""
    start, goal = (30.0, 40.0), (70.0, 60.0)  # |start - goal| = 44.7
    world = world_of(np.zeros((100, 100), dtype=bool))
    n = 4000
    pts, outs = draws(world, start, goal, c, n, 7)
    assert (outs == INFORMED).all()
    # a Monte Carlo estimate of the set (box-clipped) from numpy's own generator
    g = np.random.default_rng(0).random((400_000, 2)) * 100
    h = np.hypot(*(g - start).T) + np.hypot(*(g - goal).T)
    ref_pts = g[h <= c]

    def shares(p):
        hp = np.hypot(*(p - start).T) + np.hypot(*(p - goal).T)
        axis = np.array(goal) - np.array(start)
        side = (p - (np.array(start) + np.array(goal)) / 2) @ axis > 0
        return np.array([np.mean(hp <= (c + math.dist(start, goal)) / 2), np.mean(side)])

    got, want = shares(pts), shares(ref_pts)
    sd = np.sqrt(want * (1 - want) / n)
    assert np.all(np.abs(got - want) < 4 * sd + 1e-3), (got, want)


@ON_ONE_WORKER
def test_a_blocked_informed_set_falls_back_to_uniform():
    blocked = np.ones((60, 60), dtype=bool)
    blocked[:, 50:] = False  # free only far from the foci's thin spheroid (x in 1.6..8.4)
    world = world_of(blocked)
    pts, outs = draws(world, (5.0, 5.0), (5.0, 50.0), 45.5, 5, 1, attempts=30)
    assert set(outs.tolist()) == {MISS}
    assert all(not blocked[int(p[1]), int(p[0])] for p in pts)
    assert world.counts[codes.C_SAMPLES_REJECTED] >= 5 * 30


# ---------------------------------------------------------------- the planner
def test_informed_rrt_star_is_rrt_star_until_its_first_solution(demo):
    s, g = (60, 250), (440, 250)
    star = ncrrt.plan(demo, s, g, planner="rrt-star", seed=2, max_iterations=1500)
    k1 = int(star.progress[0, 1])
    a = ncrrt.plan(demo, s, g, planner="rrt-star", seed=2, max_iterations=k1)
    b = ncrrt.plan(demo, s, g, planner="informed-rrt-star", seed=2, max_iterations=k1)
    np.testing.assert_array_equal(a.nodes, b.nodes)
    np.testing.assert_array_equal(a.parents, b.parents)
    c = ncrrt.plan(
        demo, s, g, planner="informed-rrt-star", seed=2, max_iterations=1500, record_targets=True
    )
    kinds = list(c.target_kinds)
    assert "informed" in kinds[k1:] and "informed" not in kinds[:k1]
    # its targets after the first solution lie in the spheroid of the cost then known
    best = {int(k): cost for _, k, cost in c.progress}
    cost, start, goal = math.inf, np.array(s, float), np.array(g, float)
    for k, (t, kind) in enumerate(zip(c.targets, kinds, strict=True)):
        cost = best.get(k, cost)
        if kind == "informed":
            assert np.linalg.norm(t - start) + np.linalg.norm(t - goal) <= cost * (1 + 1e-9)


def test_informed_rrt_star_equals_the_python_reference():
    blocked = slit_map()
    pl = ncrrt.get_planner("informed-rrt-star")
    for seed in (0, 1, 2, 3):
        r = ncrrt.plan(
            blocked,
            SLIT_START,
            SLIT_GOAL,
            planner=pl,
            seed=seed,
            step=6.0,
            max_iterations=500,
            record_targets=True,
        )
        got = ref.reference_plan(blocked, SLIT_START, SLIT_GOAL, pl, seed, r.params)
        assert (r.iterations, r.success) == (got[2], got[3])
        np.testing.assert_array_equal(r.parents, got[1])
        np.testing.assert_allclose(r.nodes, got[0], rtol=0, atol=1e-9)
        assert list(r.target_kinds) == got[4]
        assert "informed" in got[4]  # the informed draws were exercised


def test_informed_rrt_star_on_wrapped_axes_and_with_a_goal_tolerance():
    import numba

    @numba.njit
    def free(q):
        return not (1.0 < q[0] < 5.0 and q[1] < 0.8)

    sp = ncrrt.BoxSpace([0.0, 0.0], [2 * math.pi, 1.0], free, resolution=0.01, wrap=[True, False])
    r = ncrrt.plan(
        sp,
        (0.5, 0.5),
        (5.5, 0.5),
        planner="informed-rrt-star",
        seed=1,
        step=0.3,
        max_iterations=1500,
        goal_tolerance=0.05,
        record_targets=True,
    )
    assert r.success and r.length < 2.0  # through the wrap
    assert "informed" in list(r.target_kinds)
    assert np.all(sp.is_free(r.path))
