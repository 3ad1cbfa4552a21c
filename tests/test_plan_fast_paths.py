"""plan()'s per-call shortcuts (issue 17, call overhead) give what the full path gives."""

import numpy as np
import pytest

import ncrrt
from ncrrt.errors import InputError
from ncrrt.points import check_point


def _map():
    b = np.zeros((20, 30), dtype=bool)
    b[5:15, 10:12] = True
    return ncrrt.GridMap(b)


def test_a_point_found_free_once_is_a_fresh_array_every_time():
    m = _map()
    a = check_point("start", (2.5, 2.5), m)
    b = check_point("start", [2.5, 2.5], m)  # the second: from the map's cache
    assert a.tolist() == b.tolist() == [2.5, 2.5]
    assert a is not b and a.flags.writeable
    a[0] = 99.0
    assert check_point("start", (2.5, 2.5), m).tolist() == [2.5, 2.5]


def test_the_free_point_cache_is_the_maps_own():
    m = _map()
    assert check_point("goal", (10.5, 7.5), ncrrt.GridMap(np.zeros((20, 30), bool))).size == 2
    with pytest.raises(InputError, match="obstacle"):
        check_point("goal", (10.5, 7.5), m)  # free on another map, blocked on this one
    check_point("goal", (9.5, 7.5), m)  # free here, next to the wall
    with pytest.raises(InputError, match="obstacle"):  # the inflated map checks anew
        check_point("goal", (9.5, 7.5), m.inflate(1.0))


def test_a_point_refused_stays_refused():
    m = _map()
    for _ in range(2):
        with pytest.raises(InputError, match=r"cell edge|obstacle"):
            check_point("start", (10.0, 7.5), m)


def test_a_one_tree_result_has_an_empty_read_only_second_tree():
    m = _map()
    r = ncrrt.plan(m, (2.5, 2.5), (27.5, 17.5), planner="rrt-basic", seed=0, step=2.0)
    assert r.nodes2.shape == (0, 2) and r.parents2.shape == (0,)
    assert not r.nodes2.flags.writeable
    two = ncrrt.plan(m, (2.5, 2.5), (27.5, 17.5), planner="rrt-connect", seed=0, step=2.0)
    assert len(two.nodes2) > 0 and two.nodes2.flags.writeable
