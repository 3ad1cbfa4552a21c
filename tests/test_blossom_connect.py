"""rrt-blossom-connect (RRT-Blossom in RRT-Connect), the default on ROS and MovingAI
maps: the reference on cluttered maps and a full tree, the blossom's rules, paths
re-checked finer, N-D and wrapped spaces."""

import math

import numpy as np
import pytest

import ncrrt

from . import reference as ref
from .test_families import check_path, check_tree

PL = "rrt-blossom-connect"


def _query(blocked, rng):
    """Two free points off the cell centres: the blossom's diagonals from a cell centre
    pass within rounding of a cell corner, where the compiled traversal counts the
    corner as passed and the exact (Fraction) reference may not."""
    free = np.argwhere(~blocked)
    (r0, c0), (r1, c1) = free[rng.choice(len(free), 2, replace=False)]
    f = rng.uniform(0.05, 0.95, 4)
    return (c0 + f[0], r0 + f[1]), (c1 + f[2], r1 + f[3])


def _same_as_reference(blocked, start, goal, seed, **kw):
    pl = ncrrt.get_planner(PL)
    r = ncrrt.plan(blocked, start, goal, planner=pl, seed=seed, record_targets=True, **kw)
    got = ref.reference_plan(blocked, start, goal, pl, seed, r.params)
    assert (r.iterations, r.success, list(r.target_kinds)) == (got[2], got[3], got[4])
    np.testing.assert_array_equal(r.parents, got[1])
    np.testing.assert_allclose(r.nodes, got[0], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(r.parents2, got[6])
    np.testing.assert_allclose(r.nodes2, got[5], rtol=0, atol=1e-9)
    np.testing.assert_allclose(r.path, got[7], rtol=0, atol=1e-9)
    return r


def test_cluttered_maps_and_a_maze_equal_the_reference():
    rng = np.random.default_rng(11)
    for trial in range(4):
        blocked = rng.random((40, 40)) < 0.3
        start, goal = _query(blocked, rng)
        _same_as_reference(blocked, start, goal, trial, step=2.0, max_iterations=150)
    maze = np.ones((21, 21), bool)  # a comb: one corridor with dead-end teeth
    maze[1, 1:20] = False
    maze[1:20, 1:20:2] = False
    r = _same_as_reference(maze, (1.37, 19.61), (19.42, 19.27), 0, step=1.5, max_iterations=400)
    assert r.success


def test_a_full_tree_stops_growing_as_in_the_reference():
    blocked = np.zeros((30, 30), bool)
    blocked[:, 14:16] = True  # closed: no path
    r = _same_as_reference(
        blocked, (3.37, 3.61), (26.42, 26.27), 1, step=2.0, max_iterations=60, tree_capacity=25
    )
    assert not r.success and len(r.nodes) == 25 and len(r.nodes2) == 25


def test_capacity_and_what_an_iteration_counts():
    fam = ncrrt.get_family(PL)
    assert fam.capacity({"max_iterations": 5000}) == 10 * 5002
    assert fam.capacity({"max_iterations": 10**6}) == 10**6 + 2 + 2_000_000
    assert fam.capacity({"max_iterations": 5000, "tree_capacity": 40}) == 40
    r = ncrrt.plan(
        np.zeros((20, 20), bool),
        (1.5, 1.5),
        (18.5, 1.5),
        planner=PL,
        seed=0,
        step=1.0,
        max_iterations=3,
        max_checks=0,
    )
    assert r.iterations <= 3  # one target draw per iteration; the blossom does not count


def test_the_blossom_adds_only_free_non_regressing_nodes():
    m = ncrrt.GridMap(np.zeros((40, 40), bool))
    r = ncrrt.plan(
        m,
        (20.5, 20.5),
        (20.5, 38.3),
        planner=PL,
        seed=3,
        step=2.0,
        max_iterations=1,
    )
    # iteration 1: the EXTEND's node, then the root's blossom: in open space the axis
    # neighbours the EXTEND's node is not nearer to; each diagonal one is nearer an axis
    # neighbour (1.53) than the root (2)
    d = np.linalg.norm(r.nodes[1:] - r.nodes[0], axis=1)
    assert len(r.nodes) == 5 and np.allclose(d, 2.0) and set(r.parents[1:]) == {0}
    for i in range(1, len(r.nodes)):  # no node is nearer another node than its parent
        near = np.argmin(np.linalg.norm(r.nodes[:i] - r.nodes[i], axis=1))
        assert near == r.parents[i]


@pytest.mark.parametrize("seed", range(4))
def test_paths_on_mazes_are_valid_rechecked_finer(seed):
    rng = np.random.default_rng(seed)
    b = np.ones((25, 25), bool)  # a perfect maze, 1-cell corridors (bench_maps' builder)
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "benchmarks"))
    import bench_maps

    b = bench_maps.maze_grid(12, 1, rng)
    m = ncrrt.GridMap(b)
    start, goal = _query(b, rng)
    r = ncrrt.plan(m, start, goal, planner=PL, seed=seed, step=1.77, max_iterations=20000)
    check_tree(m, r.nodes, r.parents, r.start, 1.77)
    check_tree(m, r.nodes2, r.parents2, r.goal, 1.77)
    check_path(m, r, 1.77)
    for a, c in zip(r.path[:-1], r.path[1:], strict=True):  # finer: exact cells, 0.01 points
        assert ref.segment_free_exact(b, a, c)
        assert ref.segment_free_sampled(m.is_free, a, c, 0.01)


def test_nd_and_wrapped_spaces():
    box = ncrrt.BoxSpace([0, 0, 0], [1, 1, 1], lambda p: np.ones(len(p), bool))
    r = ncrrt.plan(box, (0.1, 0.1, 0.1), (0.9, 0.9, 0.9), planner=PL, seed=0, step=0.1)
    assert r.success and np.all(np.linalg.norm(np.diff(r.path, axis=0), axis=1) <= 0.1 + 1e-12)
    four = ncrrt.BoxSpace(
        [0] * 4, [1] * 4, lambda p: np.ones(len(p), bool)
    )  # d > 3: the 2d axis directions
    r = ncrrt.plan(four, [0.1] * 4, [0.9] * 4, planner=PL, seed=0, step=0.1, max_iterations=1)
    assert len(r.nodes) <= 1 + 1 + 8
    ring = ncrrt.BoxSpace([0, 0], [1, 1], lambda p: np.ones(len(p), bool), wrap=[True, False])
    r = ncrrt.plan(ring, (0.05, 0.5), (0.95, 0.5), planner=PL, seed=0, step=0.05)
    assert r.success and np.all((r.nodes[:, 0] >= 0) & (r.nodes[:, 0] < 1))
    assert r.length < 0.5  # the short way round (0.1), not the long one (0.9)
    assert not math.isnan(r.length)
