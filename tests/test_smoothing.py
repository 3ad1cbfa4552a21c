"""`ncrrt.smoothing.smooth_path`: a B-spline through the simplified path that the exact
check accepts (re-checked here independently), pulled onto the path where it would
clip an obstacle, the shortcut path when nothing else passes, curvature."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import ncrrt
from ncrrt.smoothing import smooth_path

from . import reference as ref
from .conftest import rect_map


def exact_ok(blocked, path) -> bool:
    """The independent exact re-check (tests/reference.py: Fraction cell traversal)."""
    return all(ref.segment_free_exact(blocked, a, b) for a, b in itertools.pairwise(path))


@pytest.mark.parametrize("name", ["scenario1", "scenario2", "scenario3", "scenario4"])
def test_smoothed_paths_pass_the_exact_recheck_on_the_scenarios(name):
    sc = ncrrt.load_scenario(name)
    blocked = np.asarray(sc.map.blocked, dtype=bool)
    smoothed = 0
    for planner, seed in (("ncrrt", 0), ("rrt-basic", 1), ("ncrrt-bridge", 2)):
        r = ncrrt.plan(sc.map, sc.start, sc.goal, planner=planner, seed=seed)
        if not r.success:
            continue
        s = smooth_path(r, seed=seed)
        np.testing.assert_array_equal(s.path[0], r.path[0])
        np.testing.assert_array_equal(s.path[-1], r.path[-1])
        assert exact_ok(blocked, s.path)
        assert all(sc.map.motion_free(a, b) for a, b in itertools.pairwise(s.path))
        assert s.length == pytest.approx(ncrrt.core.path_length(s.path), rel=1e-12)
        if s.smoothed:
            smoothed += 1
            assert 0 < s.max_curvature < math.inf
            assert np.isfinite(s.curvature).all()
        else:
            np.testing.assert_array_equal(s.path, s.simplified)
        again = smooth_path(r, seed=seed)  # deterministic
        np.testing.assert_array_equal(again.path, s.path)
    assert smoothed >= 1  # the curves are not all given up


def test_a_spline_that_would_leave_a_corridor_is_pulled_onto_the_path():
    # an L-shaped corridor, 4 cells wide: the spline through the corner overshoots it
    blocked = rect_map(60, 60, [(0, 0, 60, 60)])
    blocked[5:9, 5:55] = False  # along the top
    blocked[5:55, 51:55] = False  # down the right
    m = ncrrt.GridMap(blocked)
    path = np.array([[6.0, 7.0], [53.0, 7.0], [53.0, 53.0]])
    assert all(m.motion_free(a, b) for a, b in itertools.pairwise(path))
    open_m = ncrrt.GridMap(np.zeros((60, 60), dtype=bool))
    free_fit = smooth_path(path, open_m, simplify=False)
    assert free_fit.smoothed and free_fit.rounds == 1 and len(free_fit.through) == 3
    assert not exact_ok(blocked, free_fit.path)  # it would leave the corridor
    s = smooth_path(path, m, simplify=False)
    assert s.smoothed and s.rounds > 1 and len(s.through) > 3
    assert exact_ok(blocked, s.path)
    assert 0 < s.max_curvature < math.inf


def test_falls_back_to_the_shortcut_path_and_says_so():
    # a motion check that accepts only the path's own segments: no spline sample passes
    allowed = {((0.1, 0.1), (0.5, 0.9)), ((0.5, 0.9), (0.9, 0.1))}

    def motion(a, b):
        key = (tuple(np.round(a, 12)), tuple(np.round(b, 12)))
        return key in allowed or key[::-1] in allowed

    sp = ncrrt.BoxSpace([0.0, 0.0], [1.0, 1.0], None, motion_free_fn=motion)
    path = np.array([[0.1, 0.1], [0.5, 0.9], [0.9, 0.1]])
    s = smooth_path(path, sp, simplify=False, spacing=0.05, max_rounds=5)
    assert not s.smoothed and "shortcut path" in s.reason and s.rounds == 5
    np.testing.assert_array_equal(s.path, path)
    assert s.max_curvature == math.inf
    s = smooth_path(path, sp, simplify=False, spacing=0.05)  # the point cap ends it
    assert not s.smoothed and "pulled onto the path" in s.reason
    bad = np.array([[0.1, 0.1], [0.9, 0.9], [0.9, 0.1]])
    with pytest.raises(ncrrt.InputError, match="fails the space's motion check"):
        smooth_path(bad, sp, simplify=False, max_rounds=2)


def test_curvature_is_the_curves_own():
    """The spline's curvature at each sample against the circle through the samples
    beside it."""
    m = ncrrt.GridMap(np.zeros((100, 100), dtype=bool))
    path = np.array([[5.0, 5.0], [40.0, 20.0], [60.0, 70.0], [95.0, 90.0]])
    s = smooth_path(path, m, simplify=False, spacing=0.05)
    assert s.smoothed
    p = s.path
    a, b, c = p[:-2], p[1:-1], p[2:]
    area2 = np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    ab, bc, ca = (np.linalg.norm(x, axis=1) for x in (b - a, c - b, a - c))
    menger = 2 * area2 / (ab * bc * ca)
    np.testing.assert_allclose(s.curvature[1:-1], menger, rtol=2e-2, atol=1e-4)
    assert s.max_curvature == pytest.approx(np.max(s.curvature), rel=1e-12)


def test_wrapped_axes():
    import numba

    @numba.njit
    def free(q):
        return not (1.0 < q[0] < 5.0 and q[1] < 0.8)

    sp = ncrrt.BoxSpace([0.0, 0.0], [2 * math.pi, 1.0], free, resolution=0.01, wrap=[True, False])
    r = ncrrt.plan(sp, (0.5, 0.5), (5.5, 0.5), planner="rrt-basic", seed=3, step=0.3)
    assert r.success
    s = smooth_path(r)
    assert all(sp.motion_free(a, b) for a, b in itertools.pairwise(s.path))
    assert np.all((s.path[:, 0] >= 0) & (s.path[:, 0] < 2 * math.pi))
    assert s.length < 2.0  # still the short way, through the wrap


def test_bad_input():
    m = ncrrt.demo_map()
    with pytest.raises(ncrrt.InputError, match="needs the space"):
        smooth_path(np.zeros((3, 2)))
    with pytest.raises(ncrrt.InputError, match=r"\(m, 2\) array"):
        smooth_path(np.zeros((3, 3)), m)
    with pytest.raises(ncrrt.InputError, match="non-finite"):
        smooth_path([[1.0, 1.0], [np.nan, 2.0]], m)
    with pytest.raises(ncrrt.InputError, match="spacing"):
        smooth_path([[60.0, 250.0], [70.0, 250.0], [80.0, 255.0]], m, spacing=-1.0)
    with pytest.raises(ncrrt.InputError, match="max_rounds"):
        smooth_path([[60.0, 250.0], [70.0, 250.0], [80.0, 255.0]], m, max_rounds=0)
    one = smooth_path([[60.0, 250.0]], m)
    assert one.smoothed and len(one.path) == 1 and one.length == 0.0


@given(st.integers(0, 2**32), st.integers(3, 7), st.floats(0.0, 0.15))
def test_random_free_paths_stay_free(seed, m, density):
    """Any free polyline on a random map: the result passes the exact re-check and keeps
    the ends, smoothed or not."""
    rng = np.random.default_rng(seed)
    blocked = rng.random((40, 40)) < density
    gm = ncrrt.GridMap(blocked)
    pts = [rng.random(2) * 40]
    for _ in range(200):
        if len(pts) == m:
            break
        q = rng.random(2) * 40
        if gm.is_free(q) and gm.motion_free(pts[-1], q):
            pts.append(q)
    if len(pts) < 3 or not gm.is_free(pts[0]):
        return
    path = np.array(pts)
    s = smooth_path(path, gm, simplify=False, max_rounds=8)
    np.testing.assert_array_equal(s.path[0], path[0])
    np.testing.assert_array_equal(s.path[-1], path[-1])
    assert exact_ok(blocked, s.path)
    if not s.smoothed:
        np.testing.assert_array_equal(s.path, path)
