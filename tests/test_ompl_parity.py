"""What OMPL users expect: goal regions, approximate solutions, path simplification,
RRT* and continue solving, and ports of OMPL's 2-D planner tests (tests/geometric/2d) on
worlds of our own (tests/data/env15.txt; a circle world generated here)."""

from __future__ import annotations

import itertools
import math
import sqlite3
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numba import njit

import ncrrt
from ncrrt.bench import bench, scen_scenario
from ncrrt.goals import Box, Disc, Predicate

from . import reference as ref

DATA = Path(__file__).parent / "data"


def env15() -> tuple[np.ndarray, tuple[float, float], tuple[float, float]]:
    """The 15 x 15 grid of tests/data/env15.txt: (blocked, start, goal), cell centres."""
    rows = [ln for ln in (DATA / "env15.txt").read_text().splitlines() if not ln.startswith("#")]
    grid = np.array([list(r) for r in rows])
    assert grid.shape == (15, 15)
    (sr, sc), (gr, gc) = np.argwhere(grid == "S")[0], np.argwhere(grid == "G")[0]
    return grid == "#", (sc + 0.5, sr + 0.5), (gc + 0.5, gr + 0.5)


def _segments_exact(blocked, path) -> bool:
    return all(ref.segment_free_exact(blocked, a, b) for a, b in itertools.pairwise(path))


def _length(path) -> float:
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())


# ---------------------------------------------------------------- goal regions
def test_zero_tolerance_is_the_exact_goal(demo):
    a = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-goal-bias", seed=3)
    b = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-goal-bias", seed=3, goal_tolerance=0)
    np.testing.assert_array_equal(a.nodes, b.nodes)
    np.testing.assert_array_equal(a.parents, b.parents)
    np.testing.assert_array_equal(a.path[-1], (440, 250))


@pytest.mark.parametrize("planner", ["rrt-basic", "ncrrt", "rrt-dd", "rrt-star"])
def test_tolerance_ends_within_it_and_disc_is_the_same_goal(demo, planner):
    goal, tol = np.array([440.0, 250.0]), 30.0
    r = ncrrt.plan(demo, (60, 250), goal, planner=planner, seed=2, goal_tolerance=tol)
    assert r.success
    end = r.path[-1]
    assert np.linalg.norm(end - goal) <= tol
    np.testing.assert_array_equal(end, r.nodes[r.goal_node])
    assert _segments_exact(demo.blocked, r.path)
    d = ncrrt.plan(demo, (60, 250), Disc(goal, tol), planner=planner, seed=2)
    np.testing.assert_array_equal(d.nodes, r.nodes)
    np.testing.assert_array_equal(d.path, r.path)


def test_tolerance_reaches_sooner_than_the_exact_goal(demo):
    its = []
    for tol in (0.0, 40.0):
        its.append(
            [
                ncrrt.plan(
                    demo, (60, 250), (440, 250), planner="rrt-basic", seed=s, goal_tolerance=tol
                ).iterations
                for s in range(5)
            ]
        )
    assert all(b <= a for a, b in zip(*its, strict=True)) and sum(its[1]) < sum(its[0])


def test_box_goal_ends_inside_the_box(demo):
    box = Box((400, 200), (480, 300))
    r = ncrrt.plan(demo, (60, 250), box, planner="rrt-basic", seed=1)
    assert r.success
    end = r.path[-1]
    assert 400 <= end[0] <= 480 and 200 <= end[1] <= 300
    # the first node inside the box, by index, is the one reported
    inside = np.nonzero(np.all((r.nodes >= (400, 200)) & (r.nodes <= (480, 300)), axis=1))[0]
    assert r.goal_node == inside[0]


@njit
def _right_of_420(q):
    return q[0] > 420.0


def test_predicate_goal(demo):
    r = ncrrt.plan(demo, (60, 250), Predicate(_right_of_420, (440, 250)), planner="ncrrt", seed=4)
    assert r.success and r.path[-1][0] > 420.0
    assert not np.any(r.nodes[: r.goal_node, 0] > 420.0)  # the first node that satisfies it


def test_start_inside_the_region_succeeds_at_once(demo):
    r = ncrrt.plan(demo, (60, 250), (65, 250), planner="rrt-basic", goal_tolerance=10)
    assert r.success and r.iterations == 0 and len(r.path) == 1


def test_bad_goal_regions_are_refused(demo):
    with pytest.raises(ncrrt.InputError, match="inside the box"):
        ncrrt.plan(demo, (60, 250), Box((400, 200), (480, 300), point=(300, 250)))
    with pytest.raises(ncrrt.InputError, match="satisfy the predicate"):
        ncrrt.plan(demo, (60, 250), Predicate(_right_of_420, (300, 250)))
    with pytest.raises(ncrrt.InputError, match="goal_tolerance"):
        ncrrt.plan(demo, (60, 250), (440, 250), goal_tolerance=-1)
    # the two-tree families take goal regions too (tests/test_defaults.py)
    assert ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-connect", goal_tolerance=5).success


# ---------------------------------------------------------------- approximate solutions
def test_approximate_solution_is_the_node_nearest_the_goal(demo):
    goal = np.array([440.0, 250.0])
    r = ncrrt.plan(demo, (60, 250), goal, planner="rrt-basic", seed=0, max_iterations=40)
    assert not r.success and r.status == "budget" and len(r.path) == 0  # the paper's default
    dist = np.linalg.norm(r.nodes - goal, axis=1)
    assert r.approx_node == int(np.argmin(dist))
    assert r.approx_goal_distance == pytest.approx(dist.min())
    a = ncrrt.plan(
        demo, (60, 250), goal, planner="rrt-basic", seed=0, max_iterations=40, approximate=True
    )
    assert a.status == "approximate" and not a.success
    assert int(ncrrt.Status.from_label(a.status)) == ncrrt.Status.APPROXIMATE_SOLUTION == 5
    np.testing.assert_array_equal(a.path, r.approx_path)
    np.testing.assert_array_equal(a.path[0], (60, 250))
    assert np.linalg.norm(a.path[-1] - goal) == pytest.approx(a.approx_goal_distance)
    assert a.length == pytest.approx(_length(a.path))
    assert _segments_exact(demo.blocked, a.path)


def test_approximate_never_counts_as_solved_in_the_bench(tmp_path):
    db = tmp_path / "a.db"
    bench(
        db,
        scenarios=["scenario2"],
        planners=["rrt-basic"],
        trials=3,
        workers=1,
        settings=["rrt-basic.max_iterations=20"],
        progress=False,
        approximate=True,
    )
    con = sqlite3.connect(db)
    rows = con.execute(
        "SELECT status, solved, approximate_solution, solution_difference, solution_length, "
        "approx_goal_distance FROM runs"
    ).fetchall()
    assert len(rows) == 3
    for status, solved, approx, diff, length, approx_dist in rows:
        assert (status, solved, approx) == (5, 0, 1)
        assert diff > 0 and length is not None and approx_dist == diff
    best = con.execute("SELECT avg_solved FROM bestPlannerConfigs").fetchall()
    assert best == [(0.0,)]


# ---------------------------------------------------------------- simplification
@st.composite
def random_world(draw):
    rows = draw(st.integers(8, 20))
    cols = draw(st.integers(8, 20))
    seed = draw(st.integers(0, 2**31))
    rng = np.random.default_rng(seed)
    blocked = rng.random((rows, cols)) < draw(st.floats(0.0, 0.3))
    free = np.argwhere(~blocked)
    if len(free) < 2:
        blocked[0, 0] = blocked[-1, -1] = False
        free = np.argwhere(~blocked)
    i, j = rng.choice(len(free), 2, replace=False)
    (r0, c0), (r1, c1) = free[i], free[j]
    start = (c0 + rng.uniform(0.1, 0.9), r0 + rng.uniform(0.1, 0.9))
    goal = (c1 + rng.uniform(0.1, 0.9), r1 + rng.uniform(0.1, 0.9))
    return blocked, start, goal, seed


@settings(max_examples=40, deadline=None)
@given(random_world(), st.booleans())
def test_simplified_paths_pass_the_exact_recheck(world, smooth):
    blocked, start, goal, seed = world
    r = ncrrt.plan(
        blocked,
        start,
        goal,
        planner="rrt-goal-bias",
        seed=seed % 1000,
        step=3.0,
        max_iterations=600,
    )
    if not r.success:
        return
    s = ncrrt.simplify(r, seed=seed, smooth=smooth)
    np.testing.assert_array_equal(s[0], r.path[0])
    np.testing.assert_array_equal(s[-1], r.path[-1])
    assert _segments_exact(blocked, s)  # exact rational traversal, independent of the kernel
    assert _length(s) <= r.length + 1e-9
    np.testing.assert_array_equal(s, ncrrt.simplify(r, seed=seed, smooth=smooth))


def test_simplify_in_plan_keeps_the_raw_path(demo):
    r = ncrrt.plan(demo, (60, 250), (440, 250), planner="ncrrt", seed=1)
    s = ncrrt.plan(demo, (60, 250), (440, 250), planner="ncrrt", seed=1, simplify=True)
    np.testing.assert_array_equal(r.path, s.path)
    assert s.simplified_length < s.length and s.simplification_time > 0
    assert s.simplified_length == pytest.approx(_length(s.simplified_path))
    assert _segments_exact(demo.blocked, s.simplified_path)
    other = ncrrt.simplify(r, seed=7, shortcuts=0, vertex_reduction=False)
    np.testing.assert_array_equal(other, r.path)  # nothing asked, nothing changed


def test_simplify_on_a_box_space_uses_its_motion_check():
    sp = ncrrt.BoxSpace((0, 0), (100, 100), _circles_free, resolution=0.25)
    r = ncrrt.plan(sp, (2, 2), (98, 98), planner="rrt-goal-bias", seed=0, step=5.0)
    assert r.success
    s = ncrrt.simplify(r, smooth=True, seed=3)
    assert _length(s) < r.length
    assert all(sp.motion_free(a, b) for a, b in itertools.pairwise(s))


def test_bench_stores_simplified_columns_and_rrt_star_progress(tmp_path):
    db = tmp_path / "s.db"
    bench(
        db,
        scenarios=["scenario2"],
        planners=["ncrrt", "rrt-star"],
        trials=2,
        workers=1,
        settings=["rrt-star.max_iterations=600"],
        progress=False,
        simplify=True,
    )
    con = sqlite3.connect(db)
    rows = con.execute(
        "SELECT p.name, r.solved, r.solution_length, r.simplified_solution_length, "
        "r.simplification_time, r.simplified_correct_solution_strict, r.id FROM runs r "
        "JOIN plannerConfigs p ON p.id = r.plannerid"
    ).fetchall()
    assert len(rows) == 4
    for name, solved, raw, simp, t, ok, rid in rows:
        if solved:
            assert simp <= raw and t > 0 and ok == 1
        prog = con.execute(
            "SELECT time, iterations, best_cost FROM progress WHERE runid = ? ORDER BY time",
            (rid,),
        ).fetchall()
        if name == "rrt-star" and solved:
            costs = [c for _, _, c in prog]
            assert costs == sorted(costs, reverse=True) and costs[-1] == pytest.approx(raw)
        else:
            assert prog == []


# ---------------------------------------------------------------- RRT* and continue solving
def test_rrt_star_k_nearest_equals_the_reference():
    from .test_kernels import SLIT_GOAL, SLIT_START, slit_map

    blocked = slit_map()
    r = ncrrt.plan(
        blocked,
        SLIT_START,
        SLIT_GOAL,
        planner="rrt-star",
        seed=5,
        step=6.0,
        max_iterations=300,
        rewire="k",
        record_targets=True,
    )
    nodes, parents, iters, success, _ = ref.reference_plan(
        blocked, SLIT_START, SLIT_GOAL, ncrrt.get_planner("rrt-star"), 5, r.params
    )
    assert (r.iterations, r.success) == (iters, success)
    np.testing.assert_array_equal(r.parents, parents)
    np.testing.assert_allclose(r.nodes, nodes, rtol=0, atol=1e-9)


def test_rrt_star_keeps_improving_and_traces_its_best_cost(demo):
    r = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-star", seed=1, max_iterations=1500)
    assert r.success and r.iterations == 1500  # anytime: it runs its whole budget
    t, _, c = r.best_cost.T
    assert len(c) >= 2 and np.all(np.diff(c) < 0) and np.all(np.diff(t) >= 0)
    assert c[-1] == pytest.approx(r.length)
    assert _segments_exact(demo.blocked, r.path)
    rrt = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-goal-bias", seed=1)
    assert r.length < rrt.length


def test_three_successive_solves_never_get_longer(demo):
    s = ncrrt.Session(demo, (60, 250), (440, 250), "rrt-star", seed=1)
    lengths = [s.solve(max_iterations=600).length for _ in range(3)]
    assert all(math.isfinite(v) for v in lengths)
    assert lengths[0] >= lengths[1] >= lengths[2] and lengths[2] < lengths[0]
    # the same chain through plan(resume=...) gives the same trees
    a = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-star", seed=1, max_iterations=600)
    b = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-star", max_iterations=600, resume=a)
    c = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-star", max_iterations=600, resume=b)
    assert [a.length, b.length, c.length] == lengths
    np.testing.assert_array_equal(c.nodes, s.last.nodes)


def test_resume_continues_a_failed_rrt_run(demo):
    a = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-basic", seed=0, max_iterations=40)
    assert not a.success
    b = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-basic", max_iterations=3000, resume=a)
    assert b.success and b.tree_size > a.tree_size
    np.testing.assert_array_equal(b.nodes[: a.tree_size], a.nodes)
    with pytest.raises(ncrrt.InputError, match="cannot resume"):
        ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-connect", resume=a)


# ---------------------------------------------------------------- OMPL's 2-D tests, ported
def test_env15_every_planner_reaches_the_goal_cell():
    """OMPL's grid test: >= 95% success over 100 runs, a goal tolerance of one cell
    (two-tree planners, which need the exact goal point, plan to the goal cell's centre)."""
    blocked, start, goal = env15()
    for name, pl in sorted(ncrrt.planners().items()):
        if pl.search:  # a grid search has no step (tests/test_defaults.py)
            continue
        tol = 1.0 if pl.family.trees == 1 else 0.0
        extra = {"radius": 2.0} if "radius" in pl.parameter_names else {}
        wins = 0
        for seed in range(100):
            r = ncrrt.plan(
                blocked,
                start,
                goal,
                planner=name,
                seed=seed,
                step=2.0,
                max_iterations=1000,
                goal_tolerance=tol,
                **extra,
            )
            if r.success:
                wins += 1
                assert np.linalg.norm(r.path[-1] - goal) <= max(tol, 0.0) + 1e-12
                assert _segments_exact(blocked, r.path)
        assert wins >= 95, (name, wins)


def _circles() -> np.ndarray:
    """30 circles (x, y, r) in [0, 100]^2 on a jittered 6 x 5 lattice: every gap between
    two circles is at least 3 wide, so the free space is connected."""
    rng = np.random.default_rng(2026)
    out = []
    for i in range(6):
        for j in range(5):
            cx = 10 + 16 * i + rng.uniform(-2, 2)
            cy = 12 + 19 * j + rng.uniform(-2, 2)
            out.append((cx, cy, rng.uniform(3.0, 6.0)))
    return np.array(out)


CIRCLES = _circles()


@njit
def _circles_free(q):
    for i in range(CIRCLES.shape[0]):
        dx = q[0] - CIRCLES[i, 0]
        dy = q[1] - CIRCLES[i, 1]
        if dx * dx + dy * dy <= CIRCLES[i, 2] * CIRCLES[i, 2]:
            return False
    return True


def test_circles_world_rrt_variants_solve_100_queries():
    """OMPL's circles test on a BoxSpace with a numba validity function over 30 circles
    (not a rasterisation): 100 random free queries, >= 95% success for each RRT variant,
    every path re-checked against the circles at a finer spacing than the planner's."""
    sp = ncrrt.BoxSpace((0, 0), (100, 100), _circles_free, resolution=0.25)
    rng = np.random.default_rng(7)
    queries = []
    while len(queries) < 100:
        a, b = rng.uniform(0, 100, 2), rng.uniform(0, 100, 2)
        if sp.is_free(a) and sp.is_free(b):
            queries.append((a, b))
    for name in ("rrt-basic", "rrt-goal-bias", "rrt-connect", "rrt-star"):
        wins = 0
        for i, (a, b) in enumerate(queries):
            r = ncrrt.plan(sp, a, b, planner=name, seed=i, step=10.0, max_iterations=1500)
            if r.success:
                wins += 1
                for p, q in itertools.pairwise(r.path):
                    assert ref.segment_free_sampled(_outside_circles, p, q, 0.05)
        assert wins >= 95, (name, wins)


def _outside_circles(pts: np.ndarray) -> np.ndarray:
    """The circles' own test in numpy (not the planner's function): rows outside all."""
    d2 = ((pts[:, None, :] - CIRCLES[None, :, :2]) ** 2).sum(axis=2)
    return np.all(d2 > CIRCLES[None, :, 2] ** 2, axis=1)


# ---------------------------------------------------------------- budgets, CLI, report
def test_rrt_star_stops_on_time_and_on_checks(demo):
    r = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-star", seed=0, max_time=0.05)
    assert r.iterations < 10**6 and r.time_s < 2.0  # loaded machines: generous
    c = ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-star", seed=0, max_checks=3000)
    checks = c.counts["point_checks"] + c.counts["motion_checks"]
    assert checks >= 3000 and c.iterations < 10**6


def test_cli_plan_simplify_goal_tolerance_and_approximate(capsys):
    import json

    from ncrrt.cli import main

    code = main(
        ["plan", "--planner", "rrt-goal-bias", "--simplify", "--goal-tolerance", "5", "--json"]
    )
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and d["params"]["goal_tolerance"] == 5.0
    assert d["simplified_length"] < d["length"] and d["simplified_path"][0] == d["path"][0]
    code = main(["plan", "--planner", "rrt-basic", "--iterations", "20", "--approximate"])
    out = capsys.readouterr().out
    assert code == 1 and "approximate" in out and "from the goal" in out


def test_generic_report_shows_simplified_lengths(tmp_path):
    from ncrrt.report import generic_tables, load_generic

    from .test_scen_bench import write_movingai

    scen = write_movingai(tmp_path / "maps")
    db = tmp_path / "g.db"
    key = scen_scenario(scen)
    bench(
        db,
        scenarios=[key],
        planners=["rrt-basic"],
        trials=1,
        workers=1,
        progress=False,
        simplify=True,
        name="g",
    )
    _, cells, maps = load_generic(db, "g")
    tab = generic_tables(cells, maps)["summary"]
    assert tab[0][5].startswith("simplified / optimum")
    assert tab[1][5] != "-"
    raw = float(tab[1][4].split()[0])
    assert float(tab[1][5].split()[0]) <= raw
