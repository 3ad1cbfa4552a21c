"""A BoxSpace without a validity function: its compiled box check (`spaces._always_free`)
is compiled once per bounds and answers by the bounds it was made for."""

import ctypes

import numpy as np

import ncrrt
from ncrrt import spaces


def _ask(check_addr, points):
    pts = np.ascontiguousarray(points, dtype=np.float64)
    out = np.zeros(len(pts), dtype=np.uint8)
    fn = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_int64, ctypes.c_int64, ctypes.c_void_p)
    fn(check_addr)(pts.ctypes.data, len(pts), pts.shape[1], out.ctypes.data)
    return out.tolist()


def test_equal_bounds_share_one_check_and_each_check_keeps_its_bounds():
    a = spaces._always_free(np.array([0.0, 0.0]), np.array([10.0, 10.0]))
    b = spaces._always_free(np.array([0.0, 0.0]), np.array([10.0, 10.0]))
    c = spaces._always_free(np.array([0.0, 0.0]), np.array([10.0, 11.0]))
    assert a is b and a is not c
    pts = [(5.0, 5.0), (5.0, 10.5), (-0.1, 5.0), (10.0, 10.0)]
    assert _ask(a[1], pts) == [1, 0, 0, 1]
    assert _ask(c[1], pts) == [1, 1, 0, 1]
    for k in range(spaces._ALWAYS_FREE_MAX + 2):  # the oldest go; a check in use stays valid
        spaces._always_free(np.array([0.0, 0.0]), np.array([20.0 + k, 20.0]))
    assert len(spaces._ALWAYS_FREE) == spaces._ALWAYS_FREE_MAX
    assert _ask(a[1], pts) == [1, 0, 0, 1]


def test_boxes_without_a_validity_function_plan_in_their_own_bounds():
    for hi in ((10.0, 10.0), (10.0, 10.0), (12.0, 10.0)):
        sp = ncrrt.BoxSpace([0.0, 0.0], list(hi))
        r = ncrrt.plan(sp, (1.0, 1.0), (hi[0] - 1.0, 9.0), planner="rrt-connect", seed=1)
        assert r.success
        assert (r.nodes >= 0.0).all() and (r.nodes <= np.array(hi)).all()
