"""`ncrrt.Problem`: built from each source in one place, planned by `plan(problem)`."""

import json

import numpy as np
import pytest
from PIL import Image

import ncrrt
from ncrrt import InputError, Problem

from .conftest import rect_map


def _same(a, b):
    assert a.status == b.status and a.iterations == b.iterations
    np.testing.assert_array_equal(a.path, b.path)
    np.testing.assert_array_equal(a.nodes, b.nodes)


def test_a_problem_plans_as_its_space_start_and_goal(demo):
    p = Problem.demo()
    assert (p.start, p.goal, p.name) == ((60.0, 250.0), (440.0, 250.0), "demo")
    got = ncrrt.plan(p, planner="ncrrt", seed=3, max_iterations=300)
    _same(got, ncrrt.plan(demo, p.start, p.goal, planner="ncrrt", seed=3, max_iterations=300))


def test_from_map_reads_a_file_with_its_options(tmp_path):
    img = np.full((40, 60), 255, np.uint8)
    img[10:30, 28:32] = 0
    Image.fromarray(img).save(tmp_path / "m.png")
    p = Problem.from_map(tmp_path / "m.png", (5, 20), (55, 20), robot_radius=2)
    assert p.name == str(tmp_path / "m.png") and p.space.robot_radius == 2
    assert p.space.blocked.sum() > (img == 0).sum()  # inflated
    grid = ncrrt.GridMap(rect_map(20, 20, [(8, 0, 12, 15)]))
    assert Problem.from_map(grid, (2, 2), (18, 2)).space is grid
    box = ncrrt.BoxSpace([0, 0, 0], [1, 1, 1])
    assert Problem.from_map(box, (0.1,) * 3, (0.9,) * 3).space is box
    with pytest.raises(InputError, match="threshold: options of a map file"):
        Problem.from_map(box, (0.1,) * 3, (0.9,) * 3, threshold=0.5)


def test_from_scenario_carries_its_reference_lengths_and_query():
    sc = ncrrt.load_scenario("scenario1")
    p = Problem.from_scenario("scenario1")
    assert p.space is sc.map and (p.start, p.goal) == (sc.start, sc.goal)
    assert p.reference_lengths == {
        "short_route": sc.short_route_length,
        "long_route": sc.long_route_length,
    }
    inflated = Problem.from_scenario(sc, robot_radius=1.0)
    assert inflated.space.robot_radius == 1.0 and inflated.reference_lengths == {}
    with pytest.raises(InputError, match=r"scenario arm-slot-2 plans in a C-space \(ArmSpace\)"):
        Problem.from_scenario("arm-slot-2", robot_radius=1.0)
    moved = p.with_ends(goal=(300.0, 250.0))
    assert moved.start == p.start and moved.reference_lengths == {}
    assert p.with_ends() is p


def _scen_files(tmp_path):
    (tmp_path / "a.map").write_text(
        "type octile\nheight 4\nwidth 6\nmap\n......\n..@@..\n......\n......\n"
    )
    (tmp_path / "a.scen").write_text(
        "version 1\n0\ta.map\t6\t4\t0\t0\t5\t3\t6.2\n1\ta.map\t6\t4\t0\t3\t5\t0\t5.9\n"
    )
    return tmp_path / "a.map", tmp_path / "a.scen"


def test_from_scen_and_a_query_scenario(tmp_path):
    m, scen = _scen_files(tmp_path)
    p = Problem.from_scen(scen, 1, m)
    assert (p.start, p.goal, p.reference_lengths) == ((0.5, 3.5), (5.5, 0.5), {"optimal": 5.9})
    with pytest.raises(InputError, match=r"query 2: .* has queries 0 to 1"):
        Problem.from_scen(scen, 2, m)
    meta = {"scen": "a.scen", "name": "q"}
    (tmp_path / "q.json").write_text(json.dumps(meta))
    q = Problem.from_scenario(tmp_path / "q.json", query=1)
    assert (q.start, q.goal, q.name) == (p.start, p.goal, "q query 1")
    assert q.reference_lengths == {"optimal": 5.9}


def test_a_problem_s_own_parameters_go_under_the_caller_s(tmp_path):
    Image.fromarray(np.full((30, 30), 255, np.uint8)).save(tmp_path / "free.png")
    meta = {"map": "free.png", "start": [2, 2], "goal": [27, 27], "params": {"step": 3.0}}
    (tmp_path / "s.json").write_text(json.dumps(meta))
    p = Problem.from_scenario(tmp_path / "s.json")
    assert p.params == {"step": 3.0}
    assert ncrrt.plan(p, planner="rrt-basic", seed=1).params["step"] == 3.0
    assert ncrrt.plan(p, planner="rrt-basic", seed=1, step=5.0).params["step"] == 5.0


def test_bad_problems_are_refused_with_what_to_give(demo):
    p = Problem.demo()
    with pytest.raises(InputError, match="a Problem holds its start and goal"):
        ncrrt.plan(p, (60, 250))
    with pytest.raises(InputError, match="plan needs a start and a goal"):
        ncrrt.plan(demo, (60, 250))
    with pytest.raises(InputError, match=r"unknown reference length.*optimum"):
        Problem(demo, (60, 250), (440, 250), reference_lengths={"optimum": 1.0})
    with pytest.raises(InputError, match=r"goal is a DiscObstacle.*ncrrt\.goals\.Disc"):
        Problem(demo, (60, 250), ncrrt.DiscObstacle(440.0, 250.0, 5.0))
