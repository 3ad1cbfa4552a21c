"""Batch Python validity: a plain-Python `is_free` called on blocks of points (candidate
blocks, every point of a motion, whole clusters, and the motions of the next candidates
checked ahead) gives the tree a numba function gives, in far fewer calls."""

import numpy as np

import ncrrt

BOXES = np.array([[0.3, 0.0, 0.0, 0.35, 0.8, 1.0], [0.6, 0.2, 0.0, 0.65, 1.0, 1.0]])


def boxes_free_py(p):
    out = np.ones(len(p), bool)
    for bx in BOXES:
        out &= ~np.all((p >= bx[:3]) & (p <= bx[3:]), axis=1)
    return out


def boxes_spaces():
    """(the boxes with a numba validity function, with a counting Python one, the sizes
    of the Python function's calls)."""
    import numba

    boxes = BOXES

    @numba.njit
    def free(q):
        for i in range(boxes.shape[0]):
            if np.all(q >= boxes[i, :3]) and np.all(q <= boxes[i, 3:]):
                return False
        return True

    calls: list[int] = []

    def counted(p):
        calls.append(len(p))
        return boxes_free_py(p)

    fast = ncrrt.BoxSpace([0, 0, 0], [1, 1, 1], free, resolution=0.01)
    slow = ncrrt.BoxSpace([0, 0, 0], [1, 1, 1], counted, resolution=0.01)
    return fast, slow, calls


START, GOAL = (0.1, 0.5, 0.5), (0.9, 0.5, 0.5)


def test_python_batch_validity_gives_the_numba_tree():
    fast, slow, calls = boxes_spaces()
    for planner, extra in (("rrt-basic", {}), ("ncrrt", {"radius": 0.05})):
        kw = {"planner": planner, "seed": 4, "step": 0.05, "max_iterations": 20000, **extra}
        a = ncrrt.plan(fast, START, GOAL, **kw)
        b = ncrrt.plan(slow, START, GOAL, **kw)
        assert a.success and np.array_equal(a.nodes, b.nodes)
        assert np.array_equal(a.path, b.path)
    assert max(calls) >= 128  # whole blocks of candidates in one call
    c = ncrrt.plan(slow, START, GOAL, planner="rrt-basic", seed=4, step=0.05)
    d = ncrrt.plan(slow, START, GOAL, planner="rrt-basic", seed=4, step=0.05)
    assert np.array_equal(c.nodes, d.nodes)


def test_motions_checked_ahead_cut_the_calls_and_keep_the_tree():
    fast, slow, calls = boxes_spaces()
    for planner in ("rrt-basic", "rrt-goal-bias", "rrt-connect", "rrt-dd"):
        for seed in (1, 2):
            kw = {"planner": planner, "seed": seed, "step": 0.05, "max_iterations": 20000}
            a = ncrrt.plan(fast, START, GOAL, **kw)
            calls.clear()
            b = ncrrt.plan(slow, START, GOAL, **kw)
            assert a.success and np.array_equal(a.nodes, b.nodes), (planner, seed)
            assert np.array_equal(a.nodes2, b.nodes2)
            if planner in ("rrt-basic", "rrt-goal-bias"):
                # one tree: most motions were checked ahead, in the call of an earlier one
                assert len(calls) < 0.4 * b.iterations, (planner, len(calls), b.iterations)


def test_clusters_checked_ahead_keep_the_tree_and_the_counts():
    fast, slow, calls = boxes_spaces()
    for early in (True, False):
        kw = {"planner": "ncrrt", "seed": 5, "step": 0.05, "radius": 0.05}
        kw.update(max_iterations=20000, early_stop=early)
        a = ncrrt.plan(fast, START, GOAL, **kw)
        calls.clear()
        b = ncrrt.plan(slow, START, GOAL, **kw, record_targets=True)
        assert a.success and np.array_equal(a.nodes, b.nodes)
        for name in ("narrow_tried", "narrow_accepted", "narrow_missed", "cluster_points"):
            assert a.counts[name] == b.counts[name], name
        # without the clusters checked ahead, every candidate would cost a call of its own
        assert len(calls) < b.counts["narrow_tried"] / 2, (len(calls), b.counts["narrow_tried"])


def test_a_motion_longer_than_the_scratch_is_checked_whole():
    """rrt-star rewires over motions longer than a step: a batch world checks them in
    pieces, every point, so a thin wall is never crossed."""
    wall = np.array([0.495, 0.505])

    def free(p):
        return ~((p[:, 0] >= wall[0]) & (p[:, 0] <= wall[1]) & (p[:, 1] < 0.9))

    sp = ncrrt.BoxSpace([0, 0], [1, 1], free, resolution=0.002)
    r = ncrrt.plan(
        sp, (0.1, 0.1), (0.9, 0.1), planner="rrt-star", seed=3, step=0.05, max_iterations=3000
    )
    assert r.success
    for a, b in zip(r.path[:-1], r.path[1:], strict=True):
        t = np.linspace(0.0, 1.0, 2001)[:, None]
        assert free(a + (b - a) * t).all()
