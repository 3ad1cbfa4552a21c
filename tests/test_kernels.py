"""Compiled kernels against the plain Python references in reference.py."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numba import njit

import ncrrt
from ncrrt import _kernels as K
from ncrrt import codes
from ncrrt._kernels import nn
from ncrrt._kernels.link import ref_of
from ncrrt.run_inputs import rng_state
from ncrrt.samplers.narrow_cluster import cluster_infeasible
from ncrrt.simplify import _world as make_world  # a World from Python

from . import reference as ref


def test_xoshiro_matches_reference():
    s = rng_state(12345)
    r = ref.Xoshiro(s.copy())
    for _ in range(1000):
        assert int(K.next_u64(s)) == r.next_u64()
    for _ in range(200):
        assert K.next_double(s) == r.double()
    for n in (1, 2, 3, 7, 1000, 2**40 + 3):
        assert int(K.next_below(s, n)) == r.below(n)


def test_splitmix_and_ball_points_match_reference():
    for d in (2, 3, 4, 7):
        st_ = np.array([987654321], dtype=np.uint64)
        sm = ref.SplitMix(987654321)
        out = np.empty(d)
        c = np.arange(d, dtype=float)
        for _ in range(50):
            K.ball_point(st_, c, 2.5, out)
            expect = ref.ball_point(sm, list(c), 2.5)
            np.testing.assert_allclose(out, expect, rtol=0, atol=1e-12)
            assert np.linalg.norm(out - c) <= 2.5 + 1e-12


def test_ball_points_are_uniform_in_the_disc():
    st_ = np.array([7], dtype=np.uint64)
    out = np.empty(2)
    r = []
    for _ in range(20000):
        K.ball_point(st_, np.zeros(2), 1.0, out)
        r.append(math.hypot(*out))
    r = np.array(r)
    # uniform in a disc: P(r <= 0.5) = 0.25
    assert abs(np.mean(r <= 0.5) - 0.25) < 0.015


grid_st = st.integers(4, 12)


@st.composite
def grid_and_segment(draw, lattice):
    rows = draw(grid_st)
    cols = draw(grid_st)
    cells = draw(st.lists(st.booleans(), min_size=rows * cols, max_size=rows * cols))
    blocked = np.array(cells, dtype=bool).reshape(rows, cols)
    if lattice:  # exact corners and grid lines happen on a half-cell lattice
        xs = st.integers(0, 2 * cols - 1).map(lambda v: v / 2)
        ys = st.integers(0, 2 * rows - 1).map(lambda v: v / 2)
    else:
        xs = st.floats(0, cols, exclude_max=True, allow_nan=False)
        ys = st.floats(0, rows, exclude_max=True, allow_nan=False)
    a = (draw(xs), draw(ys))
    b = (draw(xs), draw(ys))
    return blocked, a, b


def _kernel_free(blocked, a, b):
    counts = np.zeros(K.N_COUNTS, np.int64)
    grid = blocked.view(np.uint8)
    grid.flags.writeable = False  # read-only as in a plan's world: the compiled type
    return bool(K.grid_motion_free(grid, np.zeros(2), 1.0, a[0], a[1], b[0], b[1], counts))


@given(grid_and_segment(lattice=True))
def test_cell_traversal_equals_exact_reference_on_lattice(case):
    blocked, a, b = case
    assert _kernel_free(blocked, a, b) == ref.segment_free_exact(blocked, a, b)


@given(grid_and_segment(lattice=False))
def test_cell_traversal_is_sound_on_any_segment(case):
    blocked, a, b = case
    # the kernel may only be more careful than the exact corner rule, never less
    if _kernel_free(blocked, a, b):
        assert ref.segment_free_exact(blocked, a, b, margin=0)


def test_cell_traversal_agrees_on_random_segments():
    rng = np.random.default_rng(0)
    disagree = 0
    for _ in range(3000):
        blocked = rng.random((10, 10)) < 0.3
        a, b = rng.random(2) * 10, rng.random(2) * 10
        disagree += _kernel_free(blocked, a, b) != ref.segment_free_exact(blocked, a, b)
    assert disagree == 0


def test_diagonal_between_two_obstacle_cells_is_blocked():
    blocked = np.zeros((2, 2), dtype=bool)
    blocked[0, 1] = blocked[1, 0] = True  # a diagonal gap at the corner (1, 1)
    assert not _kernel_free(blocked, (0.5, 0.5), (1.5, 1.5))
    m = ncrrt.GridMap(blocked)
    assert not m.motion_free((0.5, 0.5), (1.5, 1.5))


def test_corner_clip_that_sampling_misses_is_caught():
    blocked = np.zeros((20, 20), dtype=bool)
    blocked[10, 10] = True
    a, b = (9.1, 11.0), (11.0, 9.1)  # cuts 0.05 deep into the corner of cell (10, 10)
    assert not _kernel_free(blocked, a, b)
    sampled = ref.segment_free_sampled(
        lambda p: ~blocked[np.floor(p[:, 1]).astype(int), np.floor(p[:, 0]).astype(int)], a, b, 1.0
    )
    assert sampled  # a check at spacing 1 clips it


@given(
    st.integers(1, 400),
    st.integers(2, 7),
    st.integers(0, 2**32),
    st.booleans(),
)
def test_nearest_neighbour_index_equals_linear_scan(n, d, seed, grid):
    rng = np.random.default_rng(seed)
    pts = rng.random((n, d)) * 100
    if grid:  # many equal coordinates and exact ties
        pts = np.floor(pts / 25) * 25
    index = nn.nn_alloc(n + 2, d)
    for i in range(n):
        nn.nn_insert(*index, i, pts[i].copy())
    stack = np.empty((index[0].shape[0] + 1, 2))
    for _ in range(20):
        q = rng.random(d) * 100
        if grid:
            q = np.floor(q / 25) * 25
        got = nn.nn_query(*index, pts, n, q, stack, np.zeros(0))
        dd = ((pts - q) ** 2).sum(axis=1)
        assert got == int(np.argmin(dd))  # argmin: the lowest index among ties


def grid_world(blocked: np.ndarray, rows: int):
    """A World over a grid (cell size 1, origin 0) with `rows` scratch rows."""
    wf = np.array([0.0, 0.0, 1.0, 1.0, 0.0])
    h, w = blocked.shape
    grid = blocked.view(np.uint8)
    grid.flags.writeable = False  # read-only as a plan packs it: the World type compiled
    return make_world(
        codes.WORLD_GRID,
        grid,
        wf,
        np.zeros(2),
        np.array([float(w), float(h)]),
        0,
        0,
        rows,
        np.zeros(codes.N_COUNTS, np.int64),
        np.zeros(2, np.int64),
    )


@njit
def _cluster_infeasible(world, seed, x, lam, n, sigma, early):
    """`cluster_infeasible` as the samplers call it in a plan: the World by reference
    (the product's compiled copy, from the disk cache, not one for a World by value)."""
    return cluster_infeasible(ref_of(world), seed, x, lam, n, sigma, early)


@given(st.integers(1, 40), st.floats(0, 0.99), st.integers(0, 2**32))
def test_early_stopping_cluster_test_gives_the_full_verdict(n, sigma, seed):
    rng = np.random.default_rng(seed)
    blocked = rng.random((30, 30)) < rng.random()
    x = rng.random(2) * 30
    out = []
    for early in (True, False):
        world = grid_world(blocked, n + 1)
        bad, probed = _cluster_infeasible(world, np.uint64(seed), x, 4.0, n, sigma, early)
        out.append((bad > sigma * n, bad, probed))
    assert out[0][0] == out[1][0]
    assert out[1][2] == n and out[0][2] <= n
    # the full count matches the reference cluster
    sm = ref.SplitMix(seed)
    full = sum(not ref.grid_point_free(blocked, ref.ball_point(sm, list(x), 4.0)) for _ in range(n))
    assert out[1][1] == full


@given(st.integers(0, 2**64 - 1))
def test_seed_kernel_equals_numpy_seed_sequence(seed):
    st_ = np.empty(4, dtype=np.uint64)
    from ncrrt._kernels.rng import seed_state

    seed_state(np.uint64(seed), st_)
    expect = np.random.SeedSequence(seed).generate_state(4, dtype=np.uint64)
    np.testing.assert_array_equal(st_, expect)


def test_seed_kernel_on_edge_seeds():
    for seed in (0, 1, 2**32 - 1, 2**32, 2**63, 2**64 - 1):
        np.testing.assert_array_equal(
            rng_state(seed), np.random.SeedSequence(seed).generate_state(4, dtype=np.uint64)
        )
    big = 2**70 + 5  # beyond the kernel: numpy seeds it
    np.testing.assert_array_equal(
        rng_state(big), np.random.SeedSequence(big).generate_state(4, dtype=np.uint64)
    )


def test_a_plan_seeded_in_its_entry_runs_as_one_seeded_in_python(monkeypatch):
    """plan() passes a seed below 2**64 to the compiled entry, which makes the state
    (``ip[L_SEED]``); the same runs with the state made in Python are identical."""
    import ncrrt
    from ncrrt import core

    sc = ncrrt.load_scenario("scenario1")
    seeds = (0, 1, 2**32, 2**64 - 1, 2**64 + 7)
    runs = {}
    for where in ("entry", "python"):
        if where == "python":
            monkeypatch.setattr(core, "seed_words", lambda s: (rng_state(s), 0))
        for seed in seeds:
            for planner in ("rrt-basic", "rrt-connect"):
                r = ncrrt.plan(sc.map, sc.start, sc.goal, planner=planner, seed=seed)
                r2 = ncrrt.plan(sc.map, sc.start, sc.goal, planner=planner, seed=seed)  # kept
                for x in (r, r2):
                    runs.setdefault((seed, planner), []).append(
                        (
                            x.iterations,
                            x.nodes.tobytes(),
                            x.parents.tobytes(),
                            x.rng_state.tobytes(),
                        )
                    )
    for got in runs.values():
        assert len(got) == 4 and len(set(got)) == 1


def test_narrowness_map_matches_brute_force():
    rng = np.random.default_rng(3)
    blocked = rng.random((40, 50)) < 0.3
    m = ncrrt.GridMap(blocked)
    frac = m.narrowness(5.0)
    # brute force: supersample the disc around three cell centres
    g = (np.arange(200) + 0.5) / 200 * 10 - 5
    X, Y = np.meshgrid(g, g)
    inside = X**2 + Y**2 <= 25
    for r, c in ((0, 0), (20, 25), (39, 49)):
        px, py = c + 0.5 + X[inside], r + 0.5 + Y[inside]
        expect = 1 - m.is_free(np.stack([px, py], axis=1)).mean()
        assert frac[r, c] == pytest.approx(expect, abs=0.02)


def slit_map() -> np.ndarray:
    """A 60 x 60 map: a wall at x in [28, 32) down to y = 45, a 3-cell slit at y = 20."""
    blocked = np.zeros((60, 60), dtype=bool)
    blocked[0:45, 28:32] = True
    blocked[20:23, 28:32] = False
    return blocked


SLIT_START, SLIT_GOAL = (8.0, 30.0), (52.0, 30.0)


def _variants():
    """(planner, extra parameters) for every registered planner the reference covers,
    and each narrow test for planners that have one."""
    out = []
    for name, pl in sorted(ncrrt.planners().items()):
        extras = [{}]
        if "narrow_test" in pl.parameter_names:
            extras = [{"narrow_test": "cluster"}, {"narrow_test": "map"}]
        for extra in extras:
            if "radius" in pl.parameter_names:
                extra = {**extra, "radius": 6.0}
            p = pl.resolve(extra)
            if pl.family.name in ref.FAMILIES and all(
                s.name in ref.SAMPLERS for _, s in pl.slots(p)
            ):
                out.append((name, extra))
    return out


@pytest.mark.parametrize("planner,extra", _variants(), ids=lambda v: str(v))
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_compiled_loop_equals_python_reference(planner, extra, seed):
    """Every registered planner: the compiled run and the plain Python run give the same
    tree, iterations, verdict and target kinds."""
    blocked = slit_map()
    r = ncrrt.plan(
        blocked,
        SLIT_START,
        SLIT_GOAL,
        planner=planner,
        seed=seed,
        step=6.0,
        max_iterations=300,
        record_targets=True,
        **extra,
    )
    pl = ncrrt.get_planner(planner)
    nodes, parents, iters, success, kinds, *tree2 = ref.reference_plan(
        blocked, SLIT_START, SLIT_GOAL, pl, seed, r.params
    )
    assert r.iterations == iters
    assert r.success == success
    np.testing.assert_array_equal(r.parents, parents)
    np.testing.assert_allclose(r.nodes, nodes, rtol=0, atol=1e-9)
    assert list(r.target_kinds) == kinds
    if tree2:  # two-tree families: the goal tree and the joined path
        nodes2, parents2, path = tree2
        np.testing.assert_array_equal(r.parents2, parents2)
        np.testing.assert_allclose(r.nodes2, nodes2, rtol=0, atol=1e-9)
        np.testing.assert_allclose(r.path, path, rtol=0, atol=1e-9)


def test_every_builtin_planner_is_covered_by_the_reference():
    covered = {name for name, _ in _variants()}
    assert covered >= {"rrt-basic", "rrt-goal-bias", "rrt-goal-zoom", "ncrrt", "ncrrt-goal-bias"}
    assert covered >= {"rrt-connect", "ncrrt-connect", "rrt-dd", "ncrrt-dd"}
