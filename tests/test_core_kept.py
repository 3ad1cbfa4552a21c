"""plan()'s kept calls (issue 17, call overhead) stay correct when the key could mislead
them: a start or goal given as -0.0, and a map whose fields are reassigned after a plan."""

from __future__ import annotations

import numpy as np
import pytest

import ncrrt
from ncrrt import core
from ncrrt.errors import InputError

KW = {"planner": "rrt-basic", "seed": 3, "step": 3.0, "max_iterations": 200}


def _open_map(**kw) -> ncrrt.GridMap:
    b = np.zeros((40, 40), dtype=bool)
    b[10:30, 18:22] = True
    return ncrrt.GridMap(b, **kw)


def _same_run(a, b) -> None:
    assert a.status == b.status and a.iterations == b.iterations
    assert np.array_equal(a.nodes, b.nodes) and np.array_equal(a.parents, b.parents)
    assert np.array_equal(a.path, b.path) and a.counts == b.counts


def test_a_negative_zero_start_is_not_the_kept_zero_start():
    m = _open_map(origin=(-10.0, -10.0))
    s, g = (0.0, 0.5), (25.5, 25.5)
    for _ in range(2):  # the second call would be a kept one, were zeros kept
        pos = ncrrt.plan(m, s, g, **KW)
    assert not np.signbit(pos.start[0]) and not np.signbit(pos.nodes[0, 0])
    neg = ncrrt.plan(m, (-0.0, 0.5), g, **KW)
    assert np.signbit(neg.start[0]) and np.signbit(neg.nodes[0, 0])
    as_array = ncrrt.plan(m, np.array([-0.0, 0.5]), np.array(g), **KW)  # never kept
    assert np.signbit(as_array.nodes[0, 0])
    _same_run(neg, as_array)
    again = ncrrt.plan(m, [0.0, 0.5], list(g), **KW)  # a list: its own checked query
    assert not np.signbit(again.start[0]) and not np.signbit(again.nodes[0, 0])
    neg_goal = ncrrt.plan(m, (25.5, 25.5), (-0.0, 0.5), **KW)
    assert np.signbit(neg_goal.goal[0])
    assert not any(0.0 in k[2] or 0.0 in k[3] for k in core._READY if k[0] == id(m))


def test_a_map_field_reassigned_after_a_plan_is_planned_anew():
    m = _open_map()
    s, g = (5.5, 5.5), (30.5, 30.5)
    for _ in range(2):
        ncrrt.plan(m, s, g, **KW)
    assert any(k[0] == id(m) for k in core._READY)
    m.origin = (100.0, 100.0)  # the start is now outside the map
    assert not any(k[0] == id(m) for k in core._READY)
    with pytest.raises(InputError, match="outside"):
        ncrrt.plan(m, s, g, **KW)
    m.origin = (0.0, 0.0)
    m.cell_size = 0.5  # a 20 x 20 map: the goal is outside
    with pytest.raises(InputError, match="outside"):
        ncrrt.plan(m, s, g, **KW)
    m.cell_size = 1.0
    walled = m.blocked.copy()
    walled[:, 18:22] = True  # a wall across the map: no path any more
    m.blocked = walled
    assert not m.blocked.flags.writeable and m.blocked is not walled
    r = ncrrt.plan(m, s, g, **KW)
    fresh = ncrrt.plan(ncrrt.GridMap(walled), s, g, **KW)
    _same_run(r, fresh)
    assert not r.success and np.all(r.nodes[:, 0] < 18.0)


def test_a_bad_field_is_refused_and_the_map_stays_as_it_was():
    m = _open_map()
    ncrrt.plan(m, (5.5, 5.5), (30.5, 30.5), **KW)
    with pytest.raises(InputError, match="cell_size"):
        m.cell_size = -1.0
    with pytest.raises(InputError, match="boolean"):
        m.blocked = np.zeros((4, 4), dtype=np.uint8)
    assert m.cell_size == 1.0 and m.blocked.shape == (40, 40)
    m.origin = [1, 2]  # stored as the constructor stores it
    assert m.origin == (1.0, 2.0)
    r = ncrrt.plan(m, (6.5, 7.5), (31.5, 32.5), **KW)
    _same_run(r, ncrrt.plan(_open_map(origin=(1.0, 2.0)), (6.5, 7.5), (31.5, 32.5), **KW))
