"""`ncrrt.smoothing.smooth_path`: a B-spline of the simplified path that the exact
check accepts (re-checked here independently), sharp corners where the spline would
clip an obstacle, the shortcut path when nothing else passes, curvature."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import ncrrt
from ncrrt.smoothing import _basis, _control, _curve, smooth_path

from . import reference as ref
from .conftest import rect_map


def exact_ok(blocked, path) -> bool:
    """The independent exact re-check (tests/reference.py: Fraction cell traversal)."""
    return all(ref.segment_free_exact(blocked, a, b) for a, b in itertools.pairwise(path))


@pytest.mark.parametrize("name", ["scenario1", "scenario2", "scenario3", "scenario4"])
def test_smoothed_paths_pass_the_exact_recheck_on_the_scenarios(name):
    sc = ncrrt.load_scenario(name)
    blocked = np.asarray(sc.map.blocked, dtype=bool)
    for planner, seed in (("ncrrt", 0), ("rrt-basic", 1), ("rrt-star", 2)):
        r = ncrrt.plan(sc.map, sc.start, sc.goal, planner=planner, seed=seed)
        if not r.success:
            continue
        s = smooth_path(r, seed=seed)
        np.testing.assert_array_equal(s.path[0], r.path[0])
        np.testing.assert_array_equal(s.path[-1], r.path[-1])
        assert exact_ok(blocked, s.path)
        assert all(sc.map.motion_free(a, b) for a, b in itertools.pairwise(s.path))
        if s.smoothed and s.corners == 0:
            assert math.isfinite(s.max_curvature)
        assert s.length == pytest.approx(ncrrt.core.path_length(s.path), rel=1e-12)
        again = smooth_path(r, seed=seed)  # deterministic
        np.testing.assert_array_equal(again.path, s.path)


def test_a_spline_that_would_clip_a_corner_keeps_it_sharp():
    # an L-shaped corridor, 4 cells wide: the spline of the corner's three vertices
    # cuts into the inner block; the corner stays sharp, the rest is smooth
    blocked = rect_map(60, 60, [(0, 0, 60, 60)])
    blocked[5:9, 5:55] = False  # along the top
    blocked[5:55, 51:55] = False  # down the right
    m = ncrrt.GridMap(blocked)
    path = np.array([[6.0, 7.0], [53.0, 7.0], [53.0, 53.0]])
    assert all(m.motion_free(a, b) for a, b in itertools.pairwise(path))
    s = smooth_path(path, m, simplify=False)
    assert s.smoothed and s.corners == 1 and s.max_curvature == math.inf
    assert exact_ok(blocked, s.path)
    # with room to cut the corner the same path is smoothed without a corner
    open_m = ncrrt.GridMap(np.zeros((60, 60), dtype=bool))
    t = smooth_path(path, open_m, simplify=False)
    assert t.smoothed and t.corners == 0 and 0 < t.max_curvature < math.inf
    assert t.length < 47 + 46  # the corner cut


def test_falls_back_to_the_shortcut_path_and_says_so():
    # a motion check that accepts only the path's own segments: no spline sample passes,
    # nor do the sub-segments of the sharp corners
    allowed = {((0.1, 0.1), (0.5, 0.9)), ((0.5, 0.9), (0.9, 0.1))}

    def motion(a, b):
        key = (tuple(np.round(a, 12)), tuple(np.round(b, 12)))
        return key in allowed or key[::-1] in allowed

    sp = ncrrt.BoxSpace([0.0, 0.0], [1.0, 1.0], None, motion_free_fn=motion)
    path = np.array([[0.1, 0.1], [0.5, 0.9], [0.9, 0.1]])
    s = smooth_path(path, sp, simplify=False, spacing=0.05)
    assert not s.smoothed and "shortcut path" in s.reason
    np.testing.assert_array_equal(s.path, path)
    assert s.max_curvature == math.inf
    bad = np.array([[0.1, 0.1], [0.9, 0.9], [0.9, 0.1]])
    with pytest.raises(ncrrt.InputError, match="fails the space's motion check"):
        smooth_path(bad, sp, simplify=False)


@given(st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3), st.floats(-3, 3))
def test_curvature_equals_the_curves_own(ax, ay, bx, by):
    """The formula's curvature against the circle through three close samples."""
    ctrl = np.array([[0.0, 0.0], [ax, ay], [bx, by], [5.0, 1.0]])
    t = np.array([0.3, 0.5, 0.7])
    _, d1, d2 = _basis(t)
    v, a = d1 @ ctrl, d2 @ ctrl
    speed = np.linalg.norm(v[1])
    if speed < 1e-2:
        return
    k = abs(v[1, 0] * a[1, 1] - v[1, 1] * a[1, 0]) / speed**3
    h = 1e-4
    pts = np.array([_basis(np.array([0.5 + e]))[0][0] @ ctrl for e in (-h, 0.0, h)])
    p, q, r = pts
    area2 = abs((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))
    menger = 2 * area2 / (np.linalg.norm(q - p) * np.linalg.norm(r - q) * np.linalg.norm(r - p))
    assert k == pytest.approx(menger, rel=1e-3, abs=1e-6)


def test_the_ends_are_clamped_and_sharp_vertices_are_passed():
    verts = np.array([[0.0, 0.0], [4.0, 3.0], [8.0, 0.0], [12.0, 5.0]])
    sharp = np.array([False, True, False, False])
    ctrl, owner = _control(verts, sharp)
    assert owner.tolist() == [0, 0, 0, 1, 1, 1, 2, 3, 3, 3]
    pts, _, _ = _curve(ctrl, 0.1)
    np.testing.assert_allclose(pts[0], verts[0], atol=1e-12)
    np.testing.assert_allclose(pts[-1], verts[-1], atol=1e-12)
    assert np.min(np.linalg.norm(pts - verts[1], axis=1)) < 1e-12  # through the sharp one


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
    one = smooth_path([[60.0, 250.0]], m)
    assert one.smoothed and len(one.path) == 1 and one.length == 0.0
