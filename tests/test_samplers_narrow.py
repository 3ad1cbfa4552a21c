"""The narrow-passage samplers (bridge, gaussian, obstacle-based, bridge-map) and MSL's
goal zoom: their targets satisfy their definitions, their counters add up, their
attempts limits hold, and the paths of their planners pass the exact re-check."""

import itertools
import math

import numpy as np
import pytest

import ncrrt
from ncrrt.samplers.bridge_map import bridge_mask

from . import reference as ref
from .test_kernels import SLIT_GOAL, SLIT_START, slit_map

NEW_PLANNERS = ("bridge-rrt", "gaussian-rrt", "obstacle-rrt", "rrt-goal-zoom-msl", "ncrrt-bridge")
SPECIAL = {"bridge-rrt": "bridge", "gaussian-rrt": "gaussian", "obstacle-rrt": "obstacle"}


def _obstacle_distance(blocked: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest blocked cell or the outside of the map
    (brute force over the cells)."""
    rows, cols = blocked.shape
    r, c = np.nonzero(blocked)
    out = []
    for x, y in pts:
        dx = np.maximum(np.maximum(c - x, x - (c + 1)), 0.0)
        dy = np.maximum(np.maximum(r - y, y - (r + 1)), 0.0)
        d = np.hypot(dx, dy).min() if len(r) else math.inf
        out.append(min(d, x, y, cols - x, rows - y))
    return np.array(out)


def _run(planner, blocked=None, seed=0, **params):
    blocked = slit_map() if blocked is None else blocked
    return ncrrt.plan(
        blocked,
        SLIT_START,
        SLIT_GOAL,
        planner=planner,
        seed=seed,
        step=params.pop("step", 0.5),  # short steps: the run lasts its whole budget
        max_iterations=params.pop("max_iterations", 400),
        record_targets=True,
        **params,
    )


def _kind_targets(r, kind):
    kinds = np.asarray(r.target_kinds)
    return np.asarray(r.targets)[kinds == kind]


@pytest.mark.parametrize(
    "planner,kind,param,bound",
    [
        ("bridge-rrt", "bridge", "bridge_sigma", 2.0),
        ("gaussian-rrt", "gaussian", "gaussian_sigma", 2.0),
    ],
)
def test_pair_targets_are_free_and_beside_an_obstacle(planner, kind, param, bound):
    blocked = slit_map()
    r = _run(planner, **{param: bound})
    pts = _kind_targets(r, kind)
    assert len(pts) > 20
    assert np.all(ncrrt.GridMap(blocked).is_free(pts))
    # both samplers put an infeasible point within a few sigma of the target (the
    # bridge's two ends are at half their distance; the Gaussian partner at its own)
    dist = _obstacle_distance(blocked, pts)
    assert np.all(dist <= 6 * bound * math.sqrt(2))
    # uniform targets of the same map are mostly far from any obstacle
    uni = _kind_targets(r, "uniform")
    assert np.median(_obstacle_distance(blocked, uni)) > 3 * np.median(dist)


def test_bridge_targets_sit_between_obstacles():
    """A bridge midpoint has infeasible points on two opposite sides: on the slit map with
    a small sigma they lie in the slit, at the wall's ends or in the map's corners, never
    beside one straight wall face (where only one side is infeasible)."""
    pts = _kind_targets(_run("bridge-rrt", bridge_sigma=1.5, max_iterations=1000), "bridge")
    assert len(pts) > 20
    x, y = pts[:, 0], pts[:, 1]
    in_slit = (x >= 27) & (x <= 33) & (y >= 19) & (y <= 24)
    near_corner = (np.minimum(x, 60 - x) < 8) & (np.minimum(y, 60 - y) < 8)
    wall_top = (y < 8) & (x > 20) & (x < 40)  # wall meets the top border: two corners
    wall_end = (y > 40) & (y < 50) & (x > 22) & (x < 38)
    assert np.all(in_slit | near_corner | wall_top | wall_end)
    assert in_slit.sum() > 0


def test_obstacle_based_targets_are_the_last_free_point_before_an_obstacle():
    blocked = slit_map()
    res = 0.01
    r = _run("obstacle-rrt", obstacle_resolution=res)
    pts = _kind_targets(r, "obstacle")
    assert len(pts) > 20
    assert np.all(ncrrt.GridMap(blocked).is_free(pts))
    spacing = res * math.hypot(60, 60)
    assert np.all(_obstacle_distance(blocked, pts) <= spacing + 1e-9)


def test_bridge_map_matches_brute_force():
    rng = np.random.default_rng(5)
    for trial in range(6):
        blocked = rng.random((18, 23)) < (0.1 + 0.08 * trial)
        reach = 1.5 + trial
        mask = bridge_mask(blocked, reach)
        got = {tuple(v) for v in np.argwhere(mask)}
        assert got == ref.bridge_cells_brute(blocked, reach)


def test_bridge_map_targets_lie_in_bridge_cells():
    blocked = slit_map()
    r = _run("ncrrt-bridge", bridge_reach=12.0)
    pts = _kind_targets(r, "bridge")
    mask = bridge_mask(blocked, 6.0)  # reach 12 x step 0.5
    cells = mask[pts[:, 1].astype(int), pts[:, 0].astype(int)]
    assert len(pts) > 100 and cells.all()
    # the open middle of the map holds no bridge cell
    assert not mask[5:40, 5:20].any() and mask[20:23, 28:32].all()


def test_bridge_map_runs_the_bridge_test_on_spaces_without_a_grid():
    blocked = slit_map()
    grid = ncrrt.GridMap(blocked)
    # the grid's is_free as one lookup (the space calls it about 170k times, for points
    # within its bounds): a row and a column of outside cells past the map's edges
    free = np.zeros((61, 61), dtype=bool)
    free[:60, :60] = ~blocked

    def is_free(p):
        return free[np.floor(p[:, 1]).astype(np.int64), np.floor(p[:, 0]).astype(np.int64)]

    pts = np.random.default_rng(0).random((20000, 2)) * 60.0
    pts = np.vstack([pts, np.floor(pts[:2000]), [[0, 0], [60, 60], [60, 0], [0, 60]]])
    np.testing.assert_array_equal(is_free(pts), grid.is_free(pts))
    space = ncrrt.BoxSpace([0, 0], [60, 60], is_free)
    kw = dict(step=0.5, max_iterations=200, record_targets=True, bridge_sigma=3.0, goal_bias=0.0)
    a = ncrrt.plan(space, SLIT_START, SLIT_GOAL, planner="ncrrt-bridge", seed=4, **kw)
    b = ncrrt.plan(space, SLIT_START, SLIT_GOAL, planner="bridge-rrt", seed=4, alpha=2, **kw)
    np.testing.assert_array_equal(a.targets, b.targets)
    assert list(a.target_kinds) == list(b.target_kinds)
    assert "bridge" in list(a.target_kinds)


@pytest.mark.parametrize("planner", ["bridge-rrt", "gaussian-rrt", "obstacle-rrt", "ncrrt-bridge"])
def test_counts_add_up(planner):
    r = _run(planner)
    kinds = list(r.target_kinds)
    c = r.counts
    hit = SPECIAL.get(planner, "bridge")
    assert c["special_accepted"] == kinds.count(hit)
    assert c["special_missed"] == kinds.count(hit + "_miss")
    assert c["special_tried"] >= c["special_accepted"] + c["special_missed"]
    slots = np.asarray(r.target_slots)
    k = np.arange(1, r.iterations + 1)
    # the special slot is used on every alpha-th iteration, exactly
    np.testing.assert_array_equal(slots == 0, k % r.params["alpha"] == 0)
    assert c["narrow_tried"] == 0  # the paper's counters stay for NARROW_STATE


@pytest.mark.parametrize(
    "planner,param,extra",
    [
        ("bridge-rrt", "bridge_attempts", {}),
        # a partner off the map would count as infeasible: keep it within 1e-6 of q1
        ("gaussian-rrt", "gaussian_attempts", {"gaussian_sigma": 1e-7}),
    ],
)
def test_attempts_limit_on_a_map_without_obstacles(planner, param, extra):
    """With nothing to find, every special iteration spends exactly its attempts, misses,
    and falls back to a uniform target."""
    blocked = np.zeros((60, 60), dtype=bool)
    r = _run(planner, blocked, max_iterations=60, **{param: 7}, **extra)
    n_special = r.iterations // r.params["alpha"]
    kind = SPECIAL[planner]
    assert list(r.target_kinds).count(kind + "_miss") == n_special
    assert r.counts["special_tried"] == 7 * n_special
    assert r.counts["special_accepted"] == 0


def test_obstacle_based_attempts_limit():
    blocked = np.zeros((60, 60), dtype=bool)
    r = _run("obstacle-rrt", blocked, max_iterations=60, obstacle_attempts=5)
    n_special = r.iterations // r.params["alpha"]
    assert list(r.target_kinds).count("obstacle_miss") == n_special
    assert r.counts["special_tried"] == 5 * n_special  # the first search never ends early


def test_attempts_limit_counts_misses_on_the_slit_map():
    r = _run("bridge-rrt", bridge_attempts=1, bridge_sigma=2.0)
    c = r.counts
    assert c["special_missed"] > 0
    assert c["special_tried"] == c["special_accepted"] + c["special_missed"]


def test_goal_zoom_msl_draws_as_msl_does():
    blocked = np.zeros((400, 400), dtype=bool)
    blocked[0:300, 190:210] = True
    start, goal = np.array([50.0, 100.0]), np.array([350.0, 100.0])
    r = ncrrt.plan(
        blocked,
        start,
        goal,
        planner="rrt-goal-zoom-msl",
        seed=3,
        max_iterations=1500,
        record_targets=True,
        step=5.0,
    )
    kinds = np.asarray(r.target_kinds)
    n = len(kinds)
    for kind, p in (("goal", 0.05), ("zoom", 0.5), ("uniform", 0.45)):
        sd = math.sqrt(p * (1 - p) / n)
        assert abs(np.mean(kinds == kind) - p) < 4 * sd, kind
    z = np.asarray(r.targets)[kinds == "zoom"]
    d0 = np.max(np.abs(goal - start))
    # the box [g - d, g + 3d] with d <= d0: asymmetric, above the goal on average, and
    # not clipped to the map
    assert np.all(z >= goal - d0 - 1e-9) and np.all(z <= goal + 3 * d0 + 1e-9)
    assert np.all(np.mean(z - goal, axis=0) > 0)
    assert np.any(z > 400)
    np.testing.assert_array_equal(
        np.asarray(r.targets)[kinds == "goal"], np.tile(goal, (np.sum(kinds == "goal"), 1))
    )


def test_the_spec_reading_of_goal_zoom_is_unchanged():
    pl = ncrrt.get_planner("rrt-goal-zoom")
    names = [s.name for _, s in pl.slots(pl.parameters())]
    assert names == ["goal-zoom", "uniform"]
    assert pl.parameters()["goal_bias"] == 0.1 and pl.parameters()["zoom_goal_prob"] == 0.0


@pytest.mark.parametrize("planner", NEW_PLANNERS)
def test_paths_pass_the_exact_recheck(planner):
    blocked = slit_map()
    found = 0
    for seed in range(3):
        r = ncrrt.plan(blocked, SLIT_START, SLIT_GOAL, planner=planner, seed=seed, step=6.0)
        if not r.success:
            continue
        found += 1
        np.testing.assert_array_equal(r.path[0], SLIT_START)
        np.testing.assert_array_equal(r.path[-1], SLIT_GOAL)
        for a, b in itertools.pairwise(r.path):
            assert ref.segment_free_exact(blocked, a, b)
        assert r.length == pytest.approx(np.sum(np.linalg.norm(np.diff(r.path, axis=0), axis=1)))
    assert found >= 2


def test_new_planners_are_registered_with_their_samplers():
    for name in NEW_PLANNERS:
        pl = ncrrt.get_planner(name)
        for _, s in pl.slots(pl.parameters()):
            assert s.description and s.name in ref.SAMPLERS
