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


def test_what_other_modules_keep_per_map_goes_with_a_reassigned_field():
    """The suggested step, the bridge cells and the reference lengths are worked out
    from a map's cell size and origin and kept beside it: a reassigned field drops them
    (`protocol.forget_on_change`), so each answers for the map as it is now."""
    from ncrrt import defaults, gridsearch
    from ncrrt.samplers import bridge_map

    m = _open_map()
    s, g = (3.5, 3.5), (35.5, 35.5)
    step, cells = defaults.grid_step(m), bridge_map.bridge_cells(m, 3.0)
    ref = gridsearch.reference_length(m, s, g)
    m.cell_size = 2.0  # the same cells, twice as large
    fresh = ncrrt.GridMap(m.blocked, cell_size=2.0)
    assert defaults.grid_step(m) == defaults.grid_step(fresh) != step
    got = bridge_map.bridge_cells(m, 3.0)
    assert np.array_equal(got, bridge_map.bridge_cells(fresh, 3.0))
    assert not np.array_equal(got, cells)  # a reach of 1.5 cells now, not 3
    m.origin = (100.0, 100.0)
    s2, g2 = (103.5, 103.5), (135.5, 135.5)  # world units now; the old query is off the map
    assert gridsearch.reference_length(m, s, g) is None
    assert gridsearch.reference_length(m, s2, g2) == pytest.approx(
        gridsearch.reference_length(
            ncrrt.GridMap(m.blocked, cell_size=2.0, origin=(100.0, 100.0)), s2, g2
        )
    )
    assert ref is not None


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


# ---------------------------------------------------------------- the other fixed worlds
_NUMBA: dict = {}


def _numba_fns():
    """The compiled validity functions, made once (each new one compiles)."""
    if not _NUMBA:
        from numba import njit

        @njit(cache=False)
        def free(p):
            return not (4.0 <= p[0] <= 6.0 and p[1] <= 7.0)

        @njit(cache=False)
        def wall(p):
            return not (4.0 <= p[0] <= 6.0)  # a wall across the box: no path

        _NUMBA.update(free=free, wall=wall)
    return _NUMBA


def _box_numba(fn: str = "free") -> ncrrt.BoxSpace:
    return ncrrt.BoxSpace([0.0, 0.0], [10.0, 10.0], is_free_fn=_numba_fns()[fn])


def _space(kind: str):
    if kind == "box-numba":
        return _NUMBA.setdefault("box", _box_numba()), (1.0, 1.0), (9.0, 1.0), {"step": 0.5}
    sc = ncrrt.load_scenario({"arm": "arm-slot-2", "footprint": "piano-door"}[kind])
    return sc.map, sc.start, sc.goal, {}


@pytest.mark.parametrize("kind", ["box-numba", "arm", "footprint"])
def test_a_fixed_world_keeps_its_call_and_gives_the_first_calls_result(kind):
    from ncrrt.protocol import fixed_world

    sp, s, g, kw = _space(kind)
    kw = {"planner": "rrt-basic", "seed": 5, "max_iterations": 150, **kw}
    s, g = tuple(map(float, s)), tuple(map(float, g))
    assert fixed_world(sp)
    first = ncrrt.plan(sp, s, g, **kw)
    assert any(k[0] == id(sp) for k in core._READY)
    again = ncrrt.plan(sp, s, g, **kw)  # the kept call
    slow = ncrrt.plan(sp, list(s), list(g), **kw)  # lists: not the kept call
    for r in (again, slow):
        _same_run(first, r)
        assert np.array_equal(r.start, first.start) and np.array_equal(r.goal, first.goal)
    assert not np.shares_memory(first.nodes, again.nodes)
    assert not np.shares_memory(first.start, again.start)


def test_a_python_validity_function_is_never_kept():
    calls = []

    def free(p):
        calls.append(1)
        return np.ones(len(p), dtype=bool)

    box = ncrrt.BoxSpace([0.0, 0.0], [10.0, 10.0], is_free_fn=free)
    from ncrrt.protocol import fixed_world

    assert not fixed_world(box) and fixed_world(_space("box-numba")[0])
    for _ in range(2):
        r = ncrrt.plan(box, (1.0, 1.0), (9.0, 9.0), planner="rrt-basic", seed=0, step=0.5)
        assert r.success
    assert not any(k[0] == id(box) for k in core._READY)


def test_a_box_field_reassigned_after_a_plan_is_planned_anew():
    box = _box_numba()
    s, g = (1.0, 1.0), (9.0, 1.0)
    kw = {"planner": "rrt-basic", "seed": 2, "step": 0.5, "max_iterations": 300}
    for _ in range(2):
        assert ncrrt.plan(box, s, g, **kw).success
    box.is_free_fn = _numba_fns()["wall"]
    assert not any(k[0] == id(box) for k in core._READY)
    r = ncrrt.plan(box, s, g, **kw)
    _same_run(r, ncrrt.plan(_box_numba("wall"), s, g, **kw))
    assert not r.success
    with pytest.raises(InputError, match="resolution"):
        box.resolution = -1.0
    assert box.resolution > 0
    box.hi = [20.0, 10.0]  # checked and stored as the constructor stores them
    assert isinstance(box.hi, np.ndarray) and box.hi.tolist() == [20.0, 10.0]
    with pytest.raises(InputError, match="outside"):
        ncrrt.plan(box, (1.0, 1.0), (9.0, 15.0), **kw)
