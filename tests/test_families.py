"""The rrt-connect and rrt-dd families: paths, trees, budgets and edge cases."""

import math
import time

import numpy as np
import pytest

import ncrrt
from ncrrt.core import RunControl
from ncrrt.planners import Planner, Slot

from . import reference as ref
from .test_kernels import SLIT_GOAL, SLIT_START, slit_map

NEW = ("rrt-connect", "ncrrt-connect", "rrt-dd", "ncrrt-dd")


def closed_map() -> np.ndarray:
    """60 x 60 with a full wall at x in [28, 32): the goal side cannot be reached."""
    blocked = np.zeros((60, 60), dtype=bool)
    blocked[:, 28:32] = True
    return blocked


def check_tree(m: ncrrt.GridMap, nodes, parents, root, step) -> None:
    assert len(nodes) >= 1 and len(nodes) == len(parents)
    np.testing.assert_array_equal(nodes[0], root)
    assert parents[0] == -1
    for i in range(1, len(nodes)):
        p = parents[i]
        assert 0 <= p < i
        assert np.linalg.norm(nodes[i] - nodes[p]) <= step + 1e-9
        assert m.motion_free(nodes[p], nodes[i])


def check_path(m: ncrrt.GridMap, r, step) -> None:
    assert r.success
    np.testing.assert_array_equal(r.path[0], r.start)
    np.testing.assert_array_equal(r.path[-1], r.goal)
    seg = np.linalg.norm(np.diff(r.path, axis=0), axis=1)
    assert np.all(seg <= step + 1e-9)
    assert np.all(seg > 0)  # the joint is kept once
    assert r.length == pytest.approx(seg.sum(), rel=1e-12)
    for a, b in zip(r.path[:-1], r.path[1:], strict=True):
        assert m.motion_free(a, b)  # the exact re-check, segment by segment


@pytest.mark.parametrize("planner", NEW)
def test_paths_are_free_join_start_to_goal_and_respect_the_step(planner):
    m = ncrrt.demo_map()
    ok = 0
    for seed in range(4):
        r = ncrrt.plan(m, (60, 250), (440, 250), planner=planner, seed=seed)
        check_tree(m, r.nodes, r.parents, r.start, 20.0)
        if ncrrt.get_planner(planner).family.trees == 2:
            check_tree(m, r.nodes2, r.parents2, r.goal, 20.0)
        else:
            assert r.nodes2.shape[0] == 0 and r.parents2.shape[0] == 0
        if r.success:
            ok += 1
            check_path(m, r, 20.0)
    assert ok >= 3


def _on_path(tree_nodes, parents, i):
    out = []
    while i >= 0:
        out.append(tree_nodes[i])
        i = parents[i]
    return np.array(out[::-1])


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_connect_path_is_start_tree_then_goal_tree(seed):
    m = ncrrt.GridMap(slit_map())
    r = ncrrt.plan(m, SLIT_START, SLIT_GOAL, planner="rrt-connect", seed=seed, step=6.0)
    check_path(m, r, 6.0)
    # the joint is a node of both trees; before it the start tree, after it the goal tree
    a = [i for i in range(len(r.nodes)) if any((r.nodes[i] == r.path).all(axis=1))]
    joint = max(a, key=lambda i: len(_on_path(r.nodes, r.parents, i)))
    head = _on_path(r.nodes, r.parents, joint)
    j = int(np.flatnonzero((r.nodes2 == r.nodes[joint]).all(axis=1))[0])
    tail = _on_path(r.nodes2, r.parents2, j)[::-1]
    np.testing.assert_array_equal(r.path, np.vstack([head, tail[1:]]))
    assert len(r.nodes2) > 1 and len(r.nodes) > 1  # both trees grew


def test_start_equal_goal_is_a_one_point_path():
    for planner in NEW:
        r = ncrrt.plan(slit_map(), (10, 10), (10, 10), planner=planner, seed=0)
        assert r.success and r.iterations == 0 and r.length == 0.0
        assert r.path.shape == (1, 2) and len(r.nodes) == 1
        assert len(r.nodes2) == (1 if "connect" in planner else 0)


def test_connect_reaching_a_node_already_on_the_target_succeeds():
    # the start tree's first EXTEND lands on the goal tree's root: CONNECT finds the
    # goal tree already there (distance 0) and the run succeeds, adding nothing to it
    pl = Planner(
        "t-connect-goal",
        "test",
        schedule=(Slot("goal", prob_param="goal_bias"), Slot("uniform")),
        family="rrt-connect",
        defaults={"goal_bias": 1.0},
    )
    r = ncrrt.plan(np.zeros((30, 30), bool), (10, 10), (20, 10), planner=pl, seed=0)
    assert r.success and r.iterations == 1
    np.testing.assert_array_equal(r.path, [[10, 10], [20, 10]])
    assert len(r.nodes) == 2 and len(r.nodes2) == 1


def test_each_tree_aims_at_the_other_root():
    pl = Planner(
        "t-connect-aim",
        "test",
        schedule=(Slot("goal", prob_param="goal_bias"), Slot("uniform")),
        family="rrt-connect",
        defaults={"goal_bias": 1.0},
    )
    r = ncrrt.plan(
        closed_map(), (8, 30), (52, 30), planner=pl, seed=0, max_iterations=20, record_targets=True
    )
    assert not r.success and r.iterations == 20
    np.testing.assert_array_equal(r.targets[0::2], np.tile([52.0, 30.0], (10, 1)))
    np.testing.assert_array_equal(r.targets[1::2], np.tile([8.0, 30.0], (10, 1)))


@pytest.mark.parametrize("seed", [0, 1])
def test_any_schedule_works_with_connect(seed):
    """A schedule with goal-zoom, goal and narrow-map slots, against the reference."""
    pl = Planner(
        "t-connect-mixed",
        "test",
        schedule=(
            Slot("narrow-map", every="alpha"),
            Slot("goal-zoom", prob_param="goal_bias"),
            Slot("uniform"),
        ),
        family="rrt-connect",
        defaults={"goal_bias": 0.2, "radius": 6.0},
    )
    blocked = slit_map()
    r = ncrrt.plan(
        blocked, SLIT_START, SLIT_GOAL, planner=pl, seed=seed, step=6.0, record_targets=True
    )
    nodes, parents, iters, success, kinds, nodes2, parents2, path = ref.reference_plan(
        blocked, SLIT_START, SLIT_GOAL, pl, seed, r.params
    )
    assert (r.iterations, r.success, list(r.target_kinds)) == (iters, success, kinds)
    np.testing.assert_array_equal(r.parents, parents)
    np.testing.assert_allclose(r.nodes, nodes, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(r.parents2, parents2)
    np.testing.assert_allclose(r.nodes2, nodes2, rtol=0, atol=1e-9)
    np.testing.assert_allclose(r.path, path, rtol=0, atol=1e-9)
    assert {"narrow", "zoom", "uniform"} <= set(kinds)
    check_path(ncrrt.GridMap(blocked), r, 6.0)


def test_budgets_stop_connect():
    blocked = closed_map()
    kw = {"planner": "rrt-connect", "seed": 0}
    r = ncrrt.plan(blocked, (8, 30), (52, 30), max_iterations=300, **kw)
    assert (r.status, r.stop_reason, r.iterations) == ("budget", "iterations", 300)
    r = ncrrt.plan(blocked, (8, 30), (52, 30), max_checks=500, **kw)
    checks = r.counts["point_checks"] + r.counts["motion_checks"]
    assert r.stop_reason == "collision_checks" and 500 <= checks < 500 + 200
    t0 = time.perf_counter()
    r = ncrrt.plan(blocked, (8, 30), (52, 30), max_time=0.05, **kw)
    # the budget counts from plan()'s packing of the run, time_s from the compiled call
    # after it: the whole call, not time_s, holds the 0.05 s (tests/test_deadline.py)
    assert r.stop_reason == "time" and time.perf_counter() - t0 >= 0.05 and r.time_s < 2.0
    c = RunControl()
    c.stop()
    r = ncrrt.plan(blocked, (8, 30), (52, 30), control=c, **kw)
    assert r.status == "interrupted" and r.iterations == 0


def test_full_trees_stop_growing_safely():
    r = ncrrt.plan(
        closed_map(),
        (8, 30),
        (52, 30),
        planner="rrt-connect",
        seed=0,
        step=4.0,
        max_iterations=400,
        tree_capacity=12,
    )
    assert not r.success and r.stop_reason == "iterations" and r.iterations == 400
    assert len(r.nodes) == 12 and len(r.nodes2) == 12
    assert ncrrt.get_family("rrt-connect").capacity({"max_iterations": 1500}) == 3004


def test_dd_with_an_unbounded_domain_is_rrt():
    for seed in range(3):
        a = ncrrt.plan(slit_map(), SLIT_START, SLIT_GOAL, planner="rrt-basic", seed=seed, step=6.0)
        b = ncrrt.plan(
            slit_map(),
            SLIT_START,
            SLIT_GOAL,
            planner="rrt-dd",
            seed=seed,
            step=6.0,
            dd_radius_steps=1e9,
        )
        np.testing.assert_array_equal(a.nodes, b.nodes)
        assert a.iterations == b.iterations and b.counts["dd_rejected"] == 0


def test_dd_rejects_targets_outside_blocked_domains():
    m = ncrrt.demo_map()
    rejected = 0
    for seed in range(4):
        r = ncrrt.plan(m, (60, 250), (440, 250), planner="rrt-dd", seed=seed)
        rejected += r.counts["dd_rejected"]
        # a rejected target adds nothing: nodes = 1 + EXTENDs that added + goal step
        assert r.tree_size <= r.iterations + 2 - r.counts["dd_rejected"]
    assert rejected > 0
    with pytest.raises(ncrrt.InputError):
        ncrrt.plan(m, (60, 250), (440, 250), planner="rrt-dd", dd_radius_steps=0)


def test_result_dict_and_plot_carry_both_trees(tmp_path):
    m = ncrrt.GridMap(slit_map())
    r = ncrrt.plan(m, SLIT_START, SLIT_GOAL, planner="rrt-connect", seed=0, step=6.0)
    d = r.to_dict(tree=True)
    assert len(d["nodes2"]) == len(r.nodes2) > 1 and d["parents2"][0] == -1
    assert d["tree_size"] == len(r.nodes) + len(r.nodes2)
    assert r.tree_motions == len(r.nodes) + len(r.nodes2) - 2
    assert (
        ncrrt.plan(m, SLIT_START, SLIT_GOAL, planner="rrt-basic").to_dict(tree=True)["nodes2"] == []
    )
    from matplotlib.collections import LineCollection

    from ncrrt.plot import draw, pyplot

    fig, ax = pyplot().subplots()
    draw(m, r, ax)
    trees = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(trees) == 2
    assert sum(len(c.get_segments()) for c in trees) == len(r.nodes) + len(r.nodes2) - 2
    pyplot().close(fig)
    assert math.isfinite(r.length)


@pytest.mark.parametrize("planner", ["rrt-dd", "ncrrt-dd"])
def test_dd_with_a_small_domain_equals_the_reference(planner):
    """R = 2 steps on the slit map: many rejections, the same tree as the reference."""
    blocked = slit_map()
    pl = ncrrt.get_planner(planner)
    rejected = 0
    for seed in range(3):
        r = ncrrt.plan(
            blocked,
            SLIT_START,
            SLIT_GOAL,
            planner=pl,
            seed=seed,
            step=6.0,
            dd_radius_steps=2.0,
            record_targets=True,
        )
        nodes, parents, iters, success, kinds = ref.reference_plan(
            blocked, SLIT_START, SLIT_GOAL, pl, seed, r.params
        )
        assert (r.iterations, r.success, list(r.target_kinds)) == (iters, success, kinds)
        np.testing.assert_array_equal(r.parents, parents)
        np.testing.assert_allclose(r.nodes, nodes, rtol=0, atol=1e-9)
        rejected += r.counts["dd_rejected"]
    assert rejected > 0


def test_a_users_two_tree_family_gets_the_joined_path():
    """A Family with trees=2 and no entry of its own: plan() sizes tree2 and the generic
    entry joins the two trees' paths, as the built-in rrt-connect entry does."""
    from ncrrt.families import connect

    fam = ncrrt.Family("t-two-trees", "test", loop=connect.loop, trees=2, max_nodes=lambda p: 900)
    pl = Planner("t-two-trees", "test", family=fam)
    m = ncrrt.GridMap(slit_map())
    a = ncrrt.plan(m, SLIT_START, SLIT_GOAL, planner=pl, seed=3, step=6.0)
    b = ncrrt.plan(m, SLIT_START, SLIT_GOAL, planner="rrt-connect", seed=3, step=6.0)
    np.testing.assert_array_equal(a.path, b.path)
    np.testing.assert_array_equal(a.nodes2, b.nodes2)
    assert a.length == b.length
    check_path(m, a, 6.0)


@pytest.mark.parametrize("planner", ["rrt-connect", "rrt-dd"])
def test_random_maps_equal_the_reference(planner):
    """Cluttered random maps (many Trapped EXTENDs and short CONNECTs): the compiled
    trees are the reference's, seed for seed."""
    rng = np.random.default_rng(5)
    pl = ncrrt.get_planner(planner)
    for trial in range(6):
        blocked = rng.random((40, 40)) < 0.25
        free = np.argwhere(~blocked)
        (r0, c0), (r1, c1) = free[rng.choice(len(free), 2, replace=False)]
        start, goal = (c0 + 0.5, r0 + 0.5), (c1 + 0.5, r1 + 0.5)
        kw = {"step": 3.0, "max_iterations": 200}
        if planner == "rrt-dd":
            kw["dd_radius_steps"] = 2.0
        r = ncrrt.plan(blocked, start, goal, planner=pl, seed=trial, record_targets=True, **kw)
        got = ref.reference_plan(blocked, start, goal, pl, trial, r.params)
        assert (r.iterations, r.success) == (got[2], got[3])
        np.testing.assert_array_equal(r.parents, got[1])
        np.testing.assert_allclose(r.nodes, got[0], rtol=0, atol=1e-9)
        if pl.family.trees == 2:
            np.testing.assert_array_equal(r.parents2, got[6])
            np.testing.assert_allclose(r.nodes2, got[5], rtol=0, atol=1e-9)
            np.testing.assert_allclose(r.path, got[7], rtol=0, atol=1e-9)
