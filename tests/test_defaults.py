"""Issue 18: the default rule (`ncrrt.defaults`), the complete grid planner in the
registry (``lazy-theta``), goal regions for the two-tree families and their step rule.

Maps are drawn here; paths are re-checked with the map's exact motion check and, for
goal regions, against the region itself. The step rule is compared with the plain
Python reference (tests/reference.py) tree for tree."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ncrrt
from ncrrt import defaults
from ncrrt.cli import main
from ncrrt.errors import InputError
from ncrrt.goals import Box, Disc

from . import reference as ref

TWO_TREE = ("rrt-connect", "rrt-blossom-connect")


def maze(rooms: int, seed: int) -> np.ndarray:
    """A perfect maze of 1-cell corridors and 1-cell walls (depth-first)."""
    rng = np.random.default_rng(seed)
    size = 2 * rooms + 1
    b = np.ones((size, size), dtype=bool)
    seen = {(0, 0)}
    stack = [(0, 0)]
    b[1, 1] = False
    while stack:
        i, j = stack[-1]
        nxt = [
            (i + a, j + c)
            for a, c in ((0, 1), (1, 0), (0, -1), (-1, 0))
            if 0 <= i + a < rooms and 0 <= j + c < rooms and (i + a, j + c) not in seen
        ]
        if not nxt:
            stack.pop()
            continue
        ni, nj = nxt[int(rng.integers(len(nxt)))]
        seen.add((ni, nj))
        b[1 + i + ni, 1 + j + nj] = False  # the wall between the two rooms
        b[1 + 2 * ni, 1 + 2 * nj] = False
        stack.append((ni, nj))
    return b


def split_map() -> np.ndarray:
    """40 x 40, a wall down the middle: two components."""
    b = np.zeros((40, 40), dtype=bool)
    b[:, 19:21] = True
    return b


def valid(m: ncrrt.GridMap, path: np.ndarray) -> bool:
    return all(m.motion_free(a, b) for a, b in itertools.pairwise(path))


# ---------------------------------------------------------------- lazy-theta in plan()
def test_lazy_theta_is_a_registered_planner_with_a_plan_result():
    m = ncrrt.GridMap(maze(8, 1))
    s, g = (1.5, 1.5), (15.5, 15.5)
    r = ncrrt.plan(m, s, g, planner="lazy-theta")
    ref_path = ncrrt.any_angle_path(m, s, g)
    assert r.success and r.status == "success" and r.planner == "lazy-theta"
    np.testing.assert_array_equal(r.path, ref_path.path)
    assert r.length == pytest.approx(ref_path.length)
    assert r.iterations == ref_path.expanded > 0
    assert r.counts["cells_checked"] == ref_path.cells_checked
    np.testing.assert_array_equal(r.nodes, r.path)  # the path as a chain from the start
    np.testing.assert_array_equal(r.parents, np.arange(-1, len(r.path) - 1))
    assert valid(m, r.path) and r.chosen_by is None
    assert "lazy-theta" in ncrrt.planners() and ncrrt.get_planner("lazy-theta").search


def test_lazy_theta_answers_infeasible_from_the_components():
    m = ncrrt.GridMap(split_map())
    r = ncrrt.plan(m, (5.5, 5.5), (35.5, 30.5), planner="lazy-theta")
    assert not r.success and r.status == "infeasible" and r.stop_reason == "infeasible"
    assert r.iterations == 0 and len(r.path) == 0 and np.isnan(r.length)
    assert r.to_dict()["status"] == "infeasible"
    assert ncrrt.Status.from_label("infeasible") == ncrrt.Status.INFEASIBLE


def test_lazy_theta_budgets_and_refusals():
    m = ncrrt.GridMap(maze(10, 2))
    r = ncrrt.plan(m, (1.5, 1.5), (19.5, 19.5), planner="lazy-theta", max_iterations=5)
    assert not r.success and r.status == "budget" and r.stop_reason == "iterations"
    assert r.iterations == 5
    with pytest.raises(InputError, match="no parameter 'step'"):
        ncrrt.plan(m, (1.5, 1.5), (19.5, 19.5), planner="lazy-theta", step=3)
    box = ncrrt.BoxSpace([0, 0], [1, 1], lambda p: np.ones(len(p), bool))
    with pytest.raises(InputError, match="grid maps only"):
        ncrrt.plan(box, (0.1, 0.1), (0.9, 0.9), planner="lazy-theta")
    first = ncrrt.plan(m, (1.5, 1.5), (19.5, 19.5), planner="rrt-basic")
    with pytest.raises(InputError, match="cannot resume"):
        ncrrt.plan(m, (1.5, 1.5), (19.5, 19.5), planner="lazy-theta", resume=first)
    one = ncrrt.plan(m, (1.5, 1.5), (1.5, 1.5), planner="lazy-theta")
    assert one.success and one.length == 0.0 and one.iterations == 0 and len(one.path) == 1


def test_lazy_theta_goal_region_ends_at_its_first_vertex_inside():
    m = ncrrt.GridMap(maze(8, 3))
    disc = Disc((15.5, 15.5), 3.0)
    r = ncrrt.plan(m, (1.5, 1.5), disc, planner="lazy-theta")
    assert r.success and valid(m, r.path)
    inside = np.linalg.norm(r.path - (15.5, 15.5), axis=1) <= 3.0
    assert inside[-1] and not inside[:-1].any()


def test_lazy_theta_pickles_and_is_benched_beside_an_rrt(tmp_path):
    import pickle

    pl = pickle.loads(pickle.dumps(ncrrt.get_planner("lazy-theta")))
    assert pl.search and pl.any_angle and pl.name == "lazy-theta"
    from ncrrt.bench import bench

    db = tmp_path / "b.db"
    out = bench(
        db,
        scenarios=["scenario1"],
        planners=["lazy-theta", "rrt-connect"],
        trials=2,
        workers=1,
        progress=False,
    )
    assert out["added"] == 4
    import sqlite3

    con = sqlite3.connect(db)
    got = dict(
        con.execute(
            "SELECT p.name, SUM(r.solved) FROM runs r JOIN plannerConfigs p "
            "ON p.id = r.plannerid GROUP BY p.name"
        ).fetchall()
    )
    con.close()
    assert got["lazy-theta"] == 2


# ---------------------------------------------------------------- the default rule
def test_default_on_an_open_grid_is_the_sampling_planner_with_its_reasons():
    m = ncrrt.GridMap(np.zeros((60, 60), dtype=bool))
    r = ncrrt.plan(m, (5.5, 5.5), (50.5, 40.5))
    assert r.success and r.planner == defaults.GRID_SAMPLER
    cb = r.chosen_by
    assert cb["rule"] == "grid map" and cb["max_time"] == defaults.DEFAULT_MAX_TIME
    (stage,) = cb["stages"]
    assert stage["planner"] == defaults.GRID_SAMPLER and stage["status"] == "success"
    assert stage["params"]["max_iterations"] == defaults.SLICE_ITERATIONS
    assert json.loads(json.dumps(r.to_dict()))["chosen_by"]["stages"][0]["planner"]
    again = ncrrt.plan(m, (5.5, 5.5), (50.5, 40.5))
    np.testing.assert_array_equal(again.nodes, r.nodes)  # same seed, same tree


def test_default_falls_back_to_the_complete_planner_on_a_maze():
    m = ncrrt.GridMap(maze(40, 4))
    s, g = (1.5, 1.5), (79.5, 79.5)
    r = ncrrt.plan(m, s, g)
    assert r.success and valid(m, r.path)
    np.testing.assert_array_equal(r.path[0], s)
    np.testing.assert_array_equal(r.path[-1], g)
    names = [st_["planner"] for st_ in r.chosen_by["stages"]]
    if r.planner == "lazy-theta":  # the slice did not find it: both stages ran
        assert names == [defaults.GRID_SAMPLER, "lazy-theta"]
        assert r.chosen_by["stages"][0]["status"] == "budget"
    assert r.time_s == pytest.approx(sum(x["time_s"] for x in r.chosen_by["stages"]))


def test_default_says_no_path_at_once_for_different_components():
    m = ncrrt.GridMap(split_map())
    r = ncrrt.plan(m, (5.5, 5.5), (35.5, 30.5))
    assert r.status == "infeasible" and not r.success
    assert [x["planner"] for x in r.chosen_by["stages"]] == ["lazy-theta"]
    assert "components" in r.chosen_by["why"]


def test_a_named_budget_runs_the_sampling_planner_once_with_it():
    m = ncrrt.GridMap(maze(40, 5))
    r = ncrrt.plan(m, (1.5, 1.5), (79.5, 79.5), max_iterations=30)
    assert r.planner == defaults.GRID_SAMPLER and r.iterations <= 30
    assert len(r.chosen_by["stages"]) == 1 and "budget given" in r.chosen_by["why"]


def test_a_named_planner_keeps_its_defaults():
    r = ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), planner="ncrrt", seed=1)
    assert r.chosen_by is None and r.params["max_iterations"] == 1500
    assert r.params["step"] == 20.0 and r.params["max_time"] == 0.0


def test_default_on_boxes_and_c_spaces():
    box = ncrrt.BoxSpace([0, 0], [1, 1], lambda p: np.ones(len(p), bool))
    r = ncrrt.plan(box, (0.1, 0.1), (0.9, 0.9), step=0.1)
    assert r.success and r.planner == defaults.BOX_PLANNER
    assert r.chosen_by["rule"] == "box space"
    assert defaults.default_planner(ncrrt.load_scenario("arm-slot-2").map) == (
        defaults.CSPACE_PLANNER
    )
    d = defaults.describe_default(ncrrt.demo_map())
    assert d["planners"] == [defaults.GRID_SAMPLER, defaults.GRID_FALLBACK]


def test_cli_plan_arm_gap_7_succeeds_and_json_names_what_ran(capsys):
    assert main(["plan", "--scenario", "arm-gap-7", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["success"] and d["planner"] == defaults.CSPACE_PLANNER
    assert d["chosen_by"]["rule"] == "C-space" and d["chosen_by"]["stages"]


def test_cli_info_names_the_default(tmp_path, capsys):
    from PIL import Image

    Image.fromarray(np.full((30, 40), 255, np.uint8)).save(tmp_path / "w.png")
    assert main(["info", str(tmp_path / "w.png"), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["default"]["planners"] == [defaults.GRID_SAMPLER, defaults.GRID_FALLBACK]
    assert d["default"]["max_time"] == defaults.DEFAULT_MAX_TIME
    assert main(["info", str(tmp_path / "w.png")]) == 0
    assert f"default planner: {defaults.GRID_SAMPLER}, then lazy-theta" in capsys.readouterr().out


# ---------------------------------------------------------------- goal regions, two trees
@st.composite
def region_cases(draw):
    rng = np.random.default_rng(draw(st.integers(0, 2**16)))
    b = rng.random((30, 30)) < draw(st.sampled_from([0.0, 0.1, 0.2]))
    from scipy import ndimage

    labels, _ = ndimage.label(~b)
    big = np.argmax(np.bincount(labels.ravel())[1:]) + 1
    cells = np.argwhere(labels == big)
    (r0, c0), (r1, c1) = cells[rng.choice(len(cells), 2, replace=False)]
    return b, (c0 + 0.5, r0 + 0.5), (c1 + 0.5, r1 + 0.5)


@pytest.mark.parametrize("planner", TWO_TREE)
@settings(max_examples=15)
@given(case=region_cases(), kind=st.sampled_from(["tol", "disc", "box"]), seed=st.integers(0, 99))
def test_two_tree_paths_end_inside_the_goal_region(planner, case, kind, seed):
    b, s, g = case
    m = ncrrt.GridMap(b)
    kw: dict = {"goal_tolerance": 2.5} if kind == "tol" else {}
    goal = {"tol": g, "disc": Disc(g, 3.0), "box": Box(np.subtract(g, 2.5), np.add(g, 2.5), g)}
    r = ncrrt.plan(
        m, s, goal[kind], planner=planner, seed=seed, step=3.0, max_iterations=3000, **kw
    )
    if not r.success:
        return
    np.testing.assert_array_equal(r.path[0], s)
    assert valid(m, r.path)
    gap = np.abs(r.path - g)
    # the regions' own rule: squared distance against the squared radius (a node exactly
    # one step from the goal root is 9.000000000000002 from it, which hypot rounds to 3)
    inside = (gap * gap).sum(axis=1) <= {"tol": 2.5, "disc": 3.0}.get(kind, np.inf) ** 2
    if kind == "box":
        inside = np.all(gap <= 2.5, axis=1)
    assert inside[-1] and not inside[:-1].any()  # it ends where it first enters
    assert r.length == pytest.approx(np.sum(np.hypot(*np.diff(r.path, axis=0).T)))


@pytest.mark.parametrize("planner", TWO_TREE)
def test_two_tree_start_inside_the_region_is_a_one_point_path(planner):
    m = ncrrt.GridMap(np.zeros((20, 20), dtype=bool))
    r = ncrrt.plan(m, (5.5, 5.5), Disc((6.5, 5.5), 2.0), planner=planner)
    assert r.success and r.iterations == 0 and len(r.path) == 1


@pytest.mark.parametrize("planner", TWO_TREE)
def test_point_goals_grow_the_reference_tree(planner):
    """Trees for point goals are the plain Python reference's (goal regions and the step
    rule are off), and a disc of radius 0 is the point goal."""
    b = np.zeros((40, 40), dtype=bool)
    b[0:30, 18:22] = True
    s, g = (5.0, 10.0), (35.0, 10.0)
    for seed in range(3):
        r = ncrrt.plan(b, s, g, planner=planner, seed=seed, step=5.0, max_iterations=300)
        z = ncrrt.plan(b, s, Disc(g, 0.0), planner=planner, seed=seed, step=5.0)
        np.testing.assert_array_equal(r.nodes, z.nodes)
        nodes, _, its, ok, _, _, parents2, path = ref.reference_plan(
            b, s, g, ncrrt.get_planner(planner), seed, r.params
        )
        assert r.iterations == its and r.success == ok
        np.testing.assert_allclose(r.nodes, nodes, atol=1e-9)
        np.testing.assert_array_equal(r.parents2, parents2)
        np.testing.assert_allclose(r.path, path, atol=1e-9)


# ---------------------------------------------------------------- the step rule
def pocket_map() -> tuple[np.ndarray, tuple, tuple]:
    """A 6 x 5-cell pocket with a 1-cell opening in an open 60 x 60 map."""
    b = np.zeros((60, 60), dtype=bool)
    b[9:16, 9:17] = True
    b[10:15, 10:16] = False
    b[15, 12] = False  # the opening, in the bottom wall
    return b, (11.5, 11.5), (50.5, 50.5)


@pytest.mark.parametrize("planner", TWO_TREE)
def test_step_rule_equals_the_reference_and_leaves_a_pocket(planner):
    b, s, g = pocket_map()
    kw = {"step": 12.0, "max_iterations": 200}
    off = ncrrt.plan(b, s, g, planner=planner, seed=2, **kw)
    on = ncrrt.plan(b, s, g, planner=planner, seed=2, min_step=1.0, **kw)
    assert on.counts["extend_trapped"] > 0
    for r in (off, on):
        nodes, parents, its, ok, _, nodes2, _, _ = ref.reference_plan(
            b, s, g, ncrrt.get_planner(planner), 2, r.params
        )
        assert r.iterations == its and r.success == ok
        np.testing.assert_allclose(r.nodes, nodes, atol=1e-9)
        np.testing.assert_array_equal(r.parents, parents)
        np.testing.assert_allclose(r.nodes2, nodes2, atol=1e-9)
    assert len(on.nodes) > len(off.nodes)  # the start tree got out of its pocket
    m = ncrrt.GridMap(b)
    edges = np.linalg.norm(on.nodes[1:] - on.nodes[on.parents[1:]], axis=1)
    assert np.all(edges <= 12.0 + 1e-9)
    if on.success:
        assert valid(m, on.path)


@pytest.mark.parametrize("planner", TWO_TREE)
def test_step_rule_changes_nothing_where_no_extend_is_trapped(planner):
    b = np.zeros((50, 50), dtype=bool)
    kw = {"step": 4.0, "max_iterations": 100, "seed": 5}
    a = ncrrt.plan(b, (2.5, 2.5), (47.5, 47.5), planner=planner, **kw)
    c = ncrrt.plan(b, (2.5, 2.5), (47.5, 47.5), planner=planner, min_step=0.5, **kw)
    np.testing.assert_array_equal(a.nodes, c.nodes)
    np.testing.assert_array_equal(a.nodes2, c.nodes2)
    assert a.counts == c.counts


# ---------------------------------------------------------------- listing and warm-up
def test_planners_says_what_the_grid_search_is(capsys):
    assert main(["planners", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    lt = d["lazy-theta"]
    assert lt["kind"] == "search" and lt["schedule"] == []
    assert lt["search"]["complete"] is True and lt["search"]["sampler"] is None
    assert lt["search"]["method"] == "Lazy Theta*" and lt["search"]["spaces"] == ["grid"]
    assert d["rrt-connect"]["kind"] == "tree" and "search" not in d["rrt-connect"]
    assert main(["planners"]) == 0
    text = capsys.readouterr().out
    block = text.split("\nlazy-theta\n", 1)[1].split("\n  ", 3)
    assert "targets" not in block[1] and "a complete any-angle grid search" in block[1]
    assert "no sampler, no tree" in block[1]
    assert "max_iterations = 0: Most nodes the search expands" in text
    assert "every 1024 expansions" in text  # its own max_time, not the tree loop's


def test_warmup_skips_the_grid_search_where_it_cannot_plan(capsys):
    assert ncrrt.warmup(["lazy-theta"], spaces=("arm-slot-2", "piano-door")) == {}
    got = ncrrt.warmup(["lazy-theta", "rrt-connect"], spaces=("grid", "arm-slot-2"))
    assert set(got) == {"lazy-theta", "rrt-connect"}
    seen = []
    ncrrt.warmup(
        ["lazy-theta"], spaces=("scenario1", "arm-slot-2"), progress=lambda n, s: seen.append(n)
    )
    assert seen == ["lazy-theta"]  # on the grid scenario only
    with pytest.raises(InputError, match="unknown scenario"):
        ncrrt.warmup(["lazy-theta"], spaces=("no-such-space",))
    assert main(["warmup", "--planners", "lazy-theta"]) == 0
    assert "1 planners ready" in capsys.readouterr().out


# ---------------------------------------------------------------- loaders on the command line
def _grey_png(tmp_path):
    from PIL import Image

    g = np.full((40, 40), 255, np.uint8)
    g[:, :25] = 205  # map_saver's unknown grey
    Image.fromarray(g).save(tmp_path / "grey.png")
    return str(tmp_path / "grey.png")


def test_cli_trinary_option_and_the_mid_grey_warning_in_one_line(tmp_path, capsys):
    png = _grey_png(tmp_path)
    assert main(["info", png, "--json"]) == 0
    out = capsys.readouterr()
    assert json.loads(out.out)["free_fraction"] == 1.0
    (line,) = out.err.splitlines()
    assert line.startswith("ncrrt info: warning: ") and "62% of the pixels are mid-grey" in line
    assert "--trinary" in line
    assert main(["info", png, "--json", "--trinary"]) == 0
    out = capsys.readouterr()
    assert json.loads(out.out)["free_fraction"] == pytest.approx(15 / 40) and out.err == ""
    assert main(["plan", png, "--start", "5,5", "--goal", "35,35", "--trinary"]) == 2
    assert "start (5, 5) is in an obstacle (cell col 5, row 5)" in capsys.readouterr().err
    assert main(["plan", png, "--start", "30,5", "--goal", "35,35", "--trinary"]) == 0
    assert main(["plan", "--trinary"]) == 2  # the demo map takes no map options
    assert "need a MAP" in capsys.readouterr().err


def test_a_ros_map_error_names_the_image_row(tmp_path, capsys):
    from PIL import Image

    img = np.full((20, 30), 254, np.uint8)
    img[12, 8] = 0  # image row 12 from the top: stored row 7 of the flipped map
    Image.fromarray(img).save(tmp_path / "m.pgm")
    (tmp_path / "m.yaml").write_text(
        "image: m.pgm\nresolution: 5e-2\norigin: [-1e1, 0, 0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    m = ncrrt.load_map(tmp_path / "m.yaml")
    x, y = m.pixel_center(8, 12)
    with pytest.raises(InputError, match="image pixel col 8, row 12 counted from the top"):
        ncrrt.plan(m, (x, y), (-9.0, 0.5))
    edge = (x + 0.025, y)  # on the blocked pixel's right edge
    with pytest.raises(InputError, match=r"touches an obstacle \(image pixel col 8, row 12 "):
        ncrrt.plan(m, edge, (-9.0, 0.5))
    assert main(["plan", str(tmp_path / "m.yaml"), "--start", f"{x},{y}", "--goal", "-9,0.5"]) == 2
    assert "row 12 counted from the top" in capsys.readouterr().err


def test_the_summary_names_the_budget_that_ran():
    m = ncrrt.GridMap(np.zeros((30, 30), dtype=bool))
    assert "; budget 1 s)" in ncrrt.plan(m, (2.5, 2.5), (27.5, 27.5)).summary()
    r = ncrrt.plan(m, (2.5, 2.5), (27.5, 27.5), max_iterations=700)
    assert r.summary().endswith("; budget 700 iterations)")
    r = ncrrt.plan(m, (2.5, 2.5), (27.5, 27.5), max_time=0.5)
    assert "; budget 0.5 s)" in r.summary()


def test_ncrrt_scenarios_lists_every_scenario_file_the_package_ships(capsys):
    from pathlib import Path

    folder = Path(ncrrt.__file__).parent / "scenarios"
    files = {p.stem for p in folder.glob("*.json")}
    assert main(["scenarios", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert set(d) == files and len(files) >= 12
    for name, entry in d.items():
        space = ncrrt.load_scenario(name).map
        if hasattr(space, "turning_radius"):  # a car: its curves, not a bare footprint
            assert entry["space"]["kind"] == "car"
            assert entry["space"]["turning_radius"] == space.turning_radius
            assert entry["space"]["curves"] in ("dubins", "reeds-shepp")
    assert main(["scenarios"]) == 0
    out = capsys.readouterr().out
    assert "car-parallel-park (car (x, y, heading) on reeds-shepp curves of turning radius" in out


# ---------------------------------------------------------------- regions cut off at their point
def test_lazy_theta_reaches_a_region_whose_point_is_cut_off():
    m = ncrrt.GridMap(split_map())  # the wall: columns 19 and 20
    s, g = (5.5, 20.5), (22.5, 20.5)  # the goal point right of the wall
    for goal, kw in ((Disc(g, 5.0), {}), (g, {"goal_tolerance": 5.0})):
        r = ncrrt.plan(m, s, goal, planner="lazy-theta", **kw)
        assert r.success and r.status == "success" and valid(m, r.path)
        assert np.hypot(*(r.path[-1] - g)) <= 5.0  # ends inside the region
        assert np.all(r.path[:, 0] < 19.0)  # on the start's side of the wall
        d = ncrrt.plan(m, s, goal, **kw)  # the default answers as well
        assert d.success and valid(m, d.path) and np.hypot(*(d.path[-1] - g)) <= 5.0
    box = Box((16.2, 18.0), (24.0, 23.0), g)
    r = ncrrt.plan(m, s, box, planner="lazy-theta")
    assert r.success and 16.2 <= r.path[-1][0] < 19.0 and valid(m, r.path)


def test_a_region_wholly_across_the_wall_is_no_path_with_certainty():
    m = ncrrt.GridMap(split_map())
    s, g = (5.5, 20.5), (30.5, 20.5)
    for goal, kw in (
        (Disc(g, 4.0), {}),
        (g, {"goal_tolerance": 4.0}),
        (Box((26.0, 15.0), (35.0, 25.0), g), {}),
    ):
        r = ncrrt.plan(m, s, goal, planner="lazy-theta", **kw)
        assert r.status == "infeasible" and r.stop_reason == "infeasible" and r.iterations == 0
        d = ncrrt.plan(m, s, goal, **kw)
        assert d.status == "infeasible" and d.chosen_by["stages"][-1]["planner"] == "lazy-theta"
    # a region that only touches the wall's far face: still no cell of the start's side
    r = ncrrt.plan(m, s, Disc((22.5, 20.5), 1.5), planner="lazy-theta")
    assert r.status == "infeasible"
