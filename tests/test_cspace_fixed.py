"""A C-space's collision data is packed when it is built: its fields are fixed then
(reassigning one is refused rather than planning on a stale world), and a change of its
grid map builds it anew on that map."""

import copy
import math
import pickle

import numpy as np
import pytest

import ncrrt


def _corridor(open_: bool) -> ncrrt.GridMap:
    b = np.zeros((40, 60), dtype=bool)
    b[:, 28:32] = True  # a wall across the map
    if open_:
        b[17:23, 28:32] = False  # with a gap in it
    return ncrrt.GridMap(b)


START, GOAL = (10.0, 20.0, 0.0), (50.0, 20.0, 0.0)


def _same(a: ncrrt.PlanResult, b: ncrrt.PlanResult) -> bool:
    return (a.success, a.iterations) == (b.success, b.iterations) and np.array_equal(
        a.nodes, b.nodes
    )


def test_reassigning_a_field_is_refused_and_suggested_stays_free():
    arm = ncrrt.ArmSpace([1.0, 1.0], obstacles=[ncrrt.DiscObstacle(1.5, 0.0, 0.3)])
    fp = ncrrt.FootprintSpace(_corridor(True), (4.0, 2.0))
    for sp, name, value in [
        (arm, "discs", ()),
        (arm, "links", np.array([2.0, 2.0])),
        (arm, "min_clearance", 0.5),
        (fp, "footprint", np.ones((3, 2))),
        (fp, "map", _corridor(False)),
    ]:
        with pytest.raises(AttributeError, match=rf"{type(sp).__name__}\.{name} is fixed"):
            setattr(sp, name, value)
    arm.suggested = {"max_iterations": 10}  # a scenario's budget: not collision data
    assert arm.suggested_params()["max_iterations"] == 10
    with pytest.raises(AttributeError):
        arm.discs.append(ncrrt.DiscObstacle(0.0, 1.5, 0.2))  # a tuple
    with pytest.raises(ValueError, match="read-only"):
        arm.links[0] = 3.0
    with pytest.raises(ValueError, match="read-only"):
        fp.footprint[0, 0] = 9.0


def test_a_changed_grid_map_builds_its_footprint_space_anew():
    m = _corridor(True)
    sp = ncrrt.FootprintSpace(m, (4.0, 2.0))
    sp.suggested = {"step": 2.0}
    before = ncrrt.plan(sp, START, GOAL, planner="rrt-connect", seed=3)
    assert before.success
    m.blocked = _corridor(False).blocked  # the gap closed: no path now
    assert sp.suggested == {"step": 2.0} and sp.map is m
    after = ncrrt.plan(sp, START, GOAL, planner="rrt-connect", seed=3, max_iterations=300)
    fresh = ncrrt.plan(
        ncrrt.FootprintSpace(_corridor(False), (4.0, 2.0)),
        START,
        GOAL,
        planner="rrt-connect",
        seed=3,
        max_iterations=300,
    )
    assert not after.success and _same(after, fresh)
    assert not sp.is_free((30.0, 20.0, 0.0))
    m.origin = (100.0, 0.0)  # bounds follow the map
    assert sp.lo[0] == 100.0 and sp.hi[0] == 160.0


def test_a_changed_grid_map_builds_its_arm_space_anew():
    cell = 0.05
    b = np.zeros((80, 80), dtype=bool)
    m = ncrrt.GridMap(b, cell_size=cell, origin=(-2.0, -2.0))
    arm = ncrrt.ArmSpace([0.9, 0.8], obstacles=[m])
    s, g = (-math.pi / 2 + 0.3, 0.0), (math.pi / 2 - 0.3, 0.0)
    assert ncrrt.plan(arm, s, g, planner="rrt-connect", seed=1).iterations == 1  # straight
    blocked = b.copy()
    blocked[38:42, 70:74] = True  # a block at x = 1.5-1.7, y = -0.1..0.1: across the sweep
    m.blocked = blocked
    got = ncrrt.plan(arm, s, g, planner="rrt-connect", seed=1)
    m2 = ncrrt.GridMap(blocked, cell_size=cell, origin=(-2.0, -2.0))
    want = ncrrt.plan(
        ncrrt.ArmSpace([0.9, 0.8], obstacles=[m2]), s, g, planner="rrt-connect", seed=1
    )
    assert got.iterations > 1 and _same(got, want)


def test_a_copied_space_is_built_on_its_own_copy_of_the_map():
    m = _corridor(True)
    sp = ncrrt.FootprintSpace(m, (4.0, 2.0))
    for twin in (pickle.loads(pickle.dumps(sp)), copy.deepcopy(sp)):
        # its arrays read-only as the original's (numpy unpickles them writable, and a
        # writable grid is another compiled world type: a bench worker compiled anew)
        flags = {k: v.flags.writeable for k, v in vars(twin).items() if isinstance(v, np.ndarray)}
        assert flags == {
            k: v.flags.writeable for k, v in vars(sp).items() if isinstance(v, np.ndarray)
        }
        assert not flags["_blocked"] and not flags["footprint"]
        assert twin.is_free((30.0, 20.0, 0.0))
        twin.map.blocked = _corridor(False).blocked
        assert not twin.is_free((30.0, 20.0, 0.0))
        assert sp.is_free((30.0, 20.0, 0.0))  # the original and its map untouched


def test_a_copied_arm_keeps_its_arrays_read_only():
    sp = ncrrt.Problem.from_scenario("arm-slot-2").space
    for twin in (pickle.loads(pickle.dumps(sp)), copy.deepcopy(sp)):
        assert not twin._blocked.flags.writeable and not twin.links.flags.writeable
        assert not any(a.flags.writeable for a in twin.polygons)
