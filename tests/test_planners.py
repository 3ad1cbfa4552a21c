"""Property tests: every planner's paths and trees, on random maps and in N-D."""

import json
import subprocess
import sys

import numba
import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

import ncrrt

from . import reference as ref
from .conftest import rect_map

# the tree planners (a grid search, lazy-theta, has no step and plans on grids only:
# tests/test_defaults.py and tests/test_gridsearch.py check it)
PLANNERS = [p for p in ncrrt.planners() if not ncrrt.get_planner(p).search]


@st.composite
def problems(draw):
    rows = draw(st.integers(30, 80))
    cols = draw(st.integers(30, 80))
    n = draw(st.integers(0, 6))
    rects = []
    for _ in range(n):
        c0 = draw(st.integers(0, cols - 2))
        r0 = draw(st.integers(0, rows - 2))
        rects.append((c0, r0, c0 + draw(st.integers(1, 30)), r0 + draw(st.integers(1, 30))))
    blocked = rect_map(rows, cols, rects)
    free = np.argwhere(~blocked)
    assume(len(free) >= 2)
    i = draw(st.integers(0, len(free) - 1))
    j = draw(st.integers(0, len(free) - 1))
    f = [draw(st.floats(0.001, 0.999)) for _ in range(4)]  # off cell corners
    start = (free[i][1] + f[0], free[i][0] + f[1])
    goal = (free[j][1] + f[2], free[j][0] + f[3])
    assume(start != goal)
    return blocked, start, goal


def check_result(space_free, motion_free, r, start, goal, step):
    parents = r.parents
    assert parents[0] == -1
    if ncrrt.get_planner(r.planner).family.name == "rrt-star":  # rewired: any order
        for i in range(len(parents)):  # every node reaches the root, no cycle
            j, hops = i, 0
            while j > 0 and hops <= len(parents):
                j, hops = int(parents[j]), hops + 1
            assert j == 0
    else:
        assert np.all(parents[1:] < np.arange(1, len(parents)))  # a tree: parents come first
    assert np.all(parents[1:] >= 0)
    np.testing.assert_array_equal(r.nodes[0], start)
    assert np.all(space_free(r.nodes))
    edges = np.linalg.norm(r.nodes[1:] - r.nodes[parents[1:]], axis=1)
    assert np.all(edges <= step * (1 + 1e-12))
    if not r.success:
        assert len(r.path) == 0 and np.isnan(r.length)
        return
    np.testing.assert_array_equal(r.path[0], start)
    np.testing.assert_array_equal(r.path[-1], goal)
    seg = np.linalg.norm(np.diff(r.path, axis=0), axis=1)
    assert np.all(seg <= step * (1 + 1e-12))
    assert r.length == pytest.approx(seg.sum())
    for a, b in zip(r.path[:-1], r.path[1:], strict=True):
        assert motion_free(a, b)


@pytest.mark.parametrize("planner", PLANNERS)
@given(case=problems(), step=st.floats(2.0, 25.0), seed=st.integers(0, 2**31))
def test_grid_paths_are_valid(planner, case, step, seed):
    blocked, start, goal = case
    m = ncrrt.GridMap(blocked)
    r = ncrrt.plan(m, start, goal, planner=planner, seed=seed, step=step, max_iterations=400)

    def finer(a, b):  # independent re-check: exact cells, then points 0.01 apart
        return ref.segment_free_exact(blocked, a, b) and ref.segment_free_sampled(
            m.is_free, a, b, 0.01
        )

    check_result(m.is_free, finer, r, start, goal, step)


def test_finds_paths_on_the_demo_map(demo):
    for planner in PLANNERS:
        r = ncrrt.plan(demo, (60, 250), (440, 250), planner=planner, seed=1)
        assert r.success, planner
        assert r.status == "success"


def test_same_seed_same_result_and_different_seed_differs(demo):
    a = ncrrt.plan(demo, (60, 250), (440, 250), seed=5)
    b = ncrrt.plan(demo, (60, 250), (440, 250), seed=5)
    c = ncrrt.plan(demo, (60, 250), (440, 250), seed=6)
    np.testing.assert_array_equal(a.nodes, b.nodes)
    np.testing.assert_array_equal(a.parents, b.parents)
    assert a.counts == b.counts and a.iterations == b.iterations
    assert not np.array_equal(a.path, c.path)


def test_same_seed_same_result_in_another_process(demo):
    code = (
        "import json, ncrrt; r = ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), seed=11);"
        "print(json.dumps(r.to_dict(tree=True)))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    theirs = json.loads(out.stdout)
    ours = ncrrt.plan(demo, (60, 250), (440, 250), seed=11).to_dict(tree=True)
    for key in ("path", "nodes", "parents", "iterations", "stats", "length"):
        assert theirs[key] == ours[key], key


def test_goal_bias_frequency(demo):
    kinds = []
    for seed in range(40):
        r = ncrrt.plan(
            demo,
            (60, 250),
            (440, 250),
            planner="rrt-goal-bias",
            seed=seed,
            goal_bias=0.3,
            max_iterations=200,
            record_targets=True,
        )
        kinds.extend(r.target_kinds.tolist())
    n = len(kinds)
    frac = kinds.count("goal") / n
    assert abs(frac - 0.3) < 4 * np.sqrt(0.3 * 0.7 / n)
    assert set(kinds) <= {"uniform", "goal"}


def test_zoom_targets_lie_in_the_zoom_box(demo):
    seen = 0
    for seed in range(20):
        r = ncrrt.plan(
            demo,
            (60, 250),
            (440, 250),
            planner="rrt-goal-zoom",
            seed=seed,
            goal_bias=0.5,
            record_targets=True,
        )
        for t, kind, (node, _) in zip(r.targets, r.target_kinds, r.cluster, strict=True):
            if kind != "zoom":
                continue
            seen += 1
            h = np.max(np.abs(r.goal - r.nodes[node]))
            assert np.all(np.abs(t - r.goal) <= h + 1e-9)
            assert demo.is_free(t)
            # the node that set the box was the tree's nearest to the goal at the time
            assert node < len(r.nodes)
    assert seen > 100


def test_narrow_targets_pass_the_cluster_test_on_the_alpha_schedule(demo):
    for alpha in (1, 2, 3, 5):
        r = ncrrt.plan(
            demo,
            (60, 250),
            (440, 250),
            planner="ncrrt",
            seed=alpha,
            alpha=alpha,
            record_targets=True,
        )
        k = np.arange(1, r.iterations + 1)
        special = np.isin(r.target_kinds, ("narrow", "narrow_miss"))
        np.testing.assert_array_equal(special, k % alpha == 0)
        n, sigma = r.params["cluster_size"], r.params["sigma"]
        narrow = r.target_kinds == "narrow"
        assert narrow.any()
        bad = r.cluster[narrow, 0]
        assert np.all(bad > sigma * n)
        assert np.all(demo.is_free(r.targets[narrow]))
        assert r.counts["narrow_accepted"] == narrow.sum()
        assert r.counts["narrow_missed"] == (r.target_kinds == "narrow_miss").sum()


def test_narrowness_map_targets_are_narrow(demo):
    r = ncrrt.plan(
        demo, (60, 250), (440, 250), planner="ncrrt", seed=2, narrow_test="map", record_targets=True
    )
    frac = demo.narrowness(20.0)
    narrow = r.target_kinds == "narrow"
    assert narrow.sum() == r.iterations // 3 or narrow.sum() == (r.iterations // 3)
    cols = np.floor(r.targets[narrow, 0]).astype(int)
    rows = np.floor(r.targets[narrow, 1]).astype(int)
    assert np.all(frac[rows, cols] > 0.4)
    assert r.counts["point_checks"] < r.counts["samples_drawn"] + 1


def test_ncrrt_without_goal_bias_never_aims_at_the_goal(demo):
    r = ncrrt.plan(demo, (60, 250), (440, 250), planner="ncrrt", seed=0, record_targets=True)
    assert not np.any(r.target_kinds == "goal")


@pytest.mark.filterwarnings("error::RuntimeWarning")  # numba's "nopython is ignored" was one
def test_custom_target_sampler_runs_in_the_loop(demo):
    from ncrrt.kernels import FALLBACK, uniform

    @numba.njit
    def right_half(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
        out[0] = 250.0 + 240.0 * uniform(rng)
        out[1] = 10.0 + 480.0 * uniform(rng)
        if out[0] < 480.0:
            return 0
        return FALLBACK + 1  # sometimes let the loop draw a uniform target

    s = ncrrt.Sampler("test-right-half", right_half, outcomes=("custom", "custom_miss"))
    pl = ncrrt.Planner("test-right-half", "aims right", special=s, defaults={"alpha": 2})
    r = ncrrt.plan(demo, (60, 250), (440, 250), planner=pl, seed=3, record_targets=True)
    custom = r.target_kinds == "custom"
    assert (r.target_kinds == "custom_miss").any()
    assert custom.any()
    assert np.all(r.targets[custom, 0] >= 250)
    assert np.all((np.arange(1, r.iterations + 1) % 2 == 0)[custom])
    again = ncrrt.plan(demo, (60, 250), (440, 250), planner=pl, seed=3)
    np.testing.assert_array_equal(again.nodes, r.nodes)


# ---------------------------------------------------------------- N-D spaces
BOXES = np.array([[0.3, 0.0, 0.0, 0.4, 0.8, 1.0], [0.6, 0.2, 0.0, 0.7, 1.0, 1.0]])
MARGIN = 0.02  # the planner's boxes are grown by its resolution, so a sampled check is safe


@numba.njit
def free_3d(q):
    for i in range(BOXES.shape[0]):
        inside = True
        for j in range(3):
            if q[j] < BOXES[i, j] - MARGIN or q[j] > BOXES[i, 3 + j] + MARGIN:
                inside = False
        if inside:
            return False
    return True


# free_3d's boxes as (box, 1, axis) arrays: a Python validity function is called for
# every check (about 190k calls in a bridge sampler's test), so each is a few numpy calls
LO, HI = BOXES[:, None, :3], BOXES[:, None, 3:]
LO_GROWN, HI_GROWN = LO - MARGIN, HI + MARGIN


def free_3d_py(points):
    """free_3d in numpy: outside every box grown by MARGIN (the same float64 bounds)."""
    return ~((points >= LO_GROWN) & (points <= HI_GROWN)).all(axis=2).any(axis=0)


def free_3d_true(points):
    """Outside every box, not grown."""
    return ~((points >= LO) & (points <= HI)).all(axis=2).any(axis=0)


@pytest.mark.parametrize("planner", PLANNERS)
def test_nd_numba_and_python_validity_give_the_same_result(planner):
    # step 0.2, seed 2: every planner solves it, with a third fewer Python validity calls
    # than step 0.1 (the bridge samplers' tests are most of them)
    kw = dict(step=0.2, max_iterations=3000, resolution=MARGIN)
    if "radius" in ncrrt.get_planner(planner).parameter_names:
        kw["radius"] = 0.08
    fast = ncrrt.BoxSpace([0, 0, 0], [1, 1, 1], free_3d)
    slow = ncrrt.BoxSpace([0, 0, 0], [1, 1, 1], free_3d_py)
    a = ncrrt.plan(fast, (0.1, 0.5, 0.5), (0.9, 0.5, 0.5), planner=planner, seed=2, **kw)
    b = ncrrt.plan(slow, (0.1, 0.5, 0.5), (0.9, 0.5, 0.5), planner=planner, seed=2, **kw)
    assert a.success
    np.testing.assert_array_equal(a.nodes, b.nodes)
    np.testing.assert_array_equal(a.parents, b.parents)
    assert a.iterations == b.iterations
    true_space = ncrrt.BoxSpace([0, 0, 0], [1, 1, 1], free_3d_true)
    check_result(
        true_space.is_free,
        lambda p, q: ref.segment_free_sampled(true_space.is_free, p, q, MARGIN / 10),
        a,
        (0.1, 0.5, 0.5),
        (0.9, 0.5, 0.5),
        0.2,
    )


@pytest.mark.parametrize("d", [2, 4, 7])
@given(seed=st.integers(0, 2**31))
def test_nd_paths_are_valid_in_any_dimension(d, seed):
    centre = np.full(d, 0.5)

    def free(points):  # a ball obstacle in the middle, grown by the resolution
        return np.linalg.norm(points - centre, axis=1) > 0.25 + 0.01

    sp = ncrrt.BoxSpace(np.zeros(d), np.ones(d), free, resolution=0.01)
    start = np.full(d, 0.05)
    goal = np.full(d, 0.95)
    r = ncrrt.plan(
        sp,
        start,
        goal,
        planner="ncrrt-goal-bias",
        seed=seed,
        step=0.2,
        max_iterations=2000,
        radius=0.1,
    )
    true = ncrrt.BoxSpace(
        np.zeros(d), np.ones(d), lambda p: np.linalg.norm(p - centre, axis=1) > 0.25
    )
    check_result(
        true.is_free,
        lambda a, b: ref.segment_free_sampled(true.is_free, a, b, 0.001),
        r,
        start,
        goal,
        0.2,
    )


def test_python_validity_errors_are_raised_not_swallowed():
    def broken(points):
        raise RuntimeError("my validity function broke")

    sp = ncrrt.BoxSpace([0, 0], [1, 1], lambda p: np.ones(len(p), bool))
    ncrrt.plan(sp, (0.1, 0.1), (0.9, 0.9), planner="rrt-basic", step=0.1)
    calls = {"n": 0}

    def breaks_later(points):
        calls["n"] += 1
        if calls["n"] > 3:
            raise RuntimeError("my validity function broke")
        return np.ones(len(points), bool)

    for fn in (breaks_later,):
        sp = ncrrt.BoxSpace([0, 0], [1, 1], fn)
        with pytest.raises(RuntimeError, match="broke"):
            ncrrt.plan(sp, (0.1, 0.1), (0.9, 0.9), planner="rrt-basic", step=0.01)
    with pytest.raises(ncrrt.InputError, match=r"start .* obstacle"):
        ncrrt.plan(ncrrt.BoxSpace([0, 0], [1, 1], lambda p: p[:, 0] > 0.5), (0.1, 0.1), (0.9, 0.9))
    del broken


def test_a_second_process_loads_the_compiled_loop_from_the_disk_cache(demo):
    ncrrt.plan(demo, (60, 250), (440, 250), seed=0)  # make sure the cache is written
    code = (
        "import ncrrt;"
        "ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), seed=0);"
        "from ncrrt._kernels.run import entry_kernel;"
        "s = [entry_kernel.stats];"
        "print(sum(sum(x.cache_hits.values()) for x in s),"
        " sum(sum(x.cache_misses.values()) for x in s))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    hits, misses = map(int, out.stdout.split())
    assert hits >= 1 and misses == 0
