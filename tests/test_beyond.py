"""`bench --suite` and the "beyond the paper" section of `ncrrt reproduce`."""

import json
import sqlite3
from types import SimpleNamespace

import numpy as np
import pytest

import ncrrt
from ncrrt.bench import DEFAULT_PLANNERS, suite_planners, suite_settings
from ncrrt.beyond_paper import (
    _inside,
    check_budgets,
    extra_planners,
    special_targets,
    tree_planners,
)
from ncrrt.cli import main
from ncrrt.planners import BUILTIN


def test_suites():
    assert suite_planners("paper") == DEFAULT_PLANNERS
    narrow = suite_planners("narrow")
    assert set(narrow) <= set(BUILTIN) and set(DEFAULT_PLANNERS) < set(narrow)
    # every built-in planner that stops at its first path, then RRT* and Informed RRT*
    assert set(BUILTIN) - set(narrow) == {"ncrrt-star"}
    assert narrow[-2:] == ("rrt-star", "informed-rrt-star")
    assert "rrt-star.max_time=0.5" in suite_settings("narrow") and not suite_settings("paper")
    for p in ("bridge-rrt", "gaussian-rrt", "obstacle-rrt", "rrt-goal-zoom-msl", "ncrrt-bridge"):
        assert p in narrow and p in extra_planners()
    assert not set(extra_planners()) & set(DEFAULT_PLANNERS)
    # reproduce's section compares finding a path: the anytime planners are left out
    assert tree_planners() == narrow[:-2] and set(extra_planners()) <= set(tree_planners())
    with pytest.raises(ncrrt.InputError, match="unknown suite"):
        suite_planners("nope")


def test_bench_suite_narrow_runs_every_builtin_planner(tmp_path, capsys):
    db = tmp_path / "s.db"
    argv = ["bench", "--suite", "narrow", "--scenarios", "scenario1", "--trials", "1"]
    assert main([*argv, "--workers", "1", "--db", str(db)]) == 0
    names = {r[0] for r in sqlite3.connect(db).execute("SELECT name FROM plannerConfigs")}
    assert names == set(suite_planners("narrow"))
    bad = ["bench", "--suite", "narrow", "--planners", "ncrrt", "--db", str(db)]
    with pytest.raises(SystemExit) as e:
        main(bad)
    assert e.value.code == 2
    assert "not allowed with" in capsys.readouterr().err


def test_special_targets_drop_uniform_goal_and_misses():
    r = SimpleNamespace(
        target_kinds=np.array(["uniform", "bridge", "goal", "bridge_miss", "narrow", "zoom"]),
        targets=np.arange(12.0).reshape(6, 2),
    )
    np.testing.assert_array_equal(special_targets(r), [[2, 3], [8, 9], [10, 11]])
    pts = np.array([[1.0, 1.0], [5.0, 5.0], [2.0, 0.0]])
    assert list(_inside(pts, [(0, 0, 2, 2)])) == [True, False, True]


def test_reproduce_writes_the_section(tmp_path, capsys, monkeypatch):
    """The suite's one run of ``ncrrt reproduce`` (it is the slowest command there is):
    into ./reproduce by default, which here already holds a report of the user's, kept:
    the run goes to ./reproduce-2. Then the section past the paper in what it wrote."""
    monkeypatch.chdir(tmp_path)
    kept = tmp_path / "reproduce" / "report.md"
    kept.parent.mkdir()
    kept.write_text("my own report\n")
    assert main(["reproduce", "--trials", "2", "--workers", "1"]) == 0
    assert "reproduce-2" in capsys.readouterr().out
    assert kept.read_text() == "my own report\n"
    assert sorted(p.name for p in kept.parent.iterdir()) == ["report.md"]
    out = tmp_path / "reproduce-2"
    md = (out / "report.md").read_text()
    assert "## Beyond the paper" in md and md.index("## Beyond") > md.index("Table 6")
    for sc in ("scenario1", "scenario2", "scenario3", "scenario4"):
        assert f"### {sc}, K = 1500" in md and f"### {sc}, equal budget of" in md
    for p in tree_planners():
        assert f"| {p} |" in md
    assert "| rrt-star |" not in md and "| informed-rrt-star |" not in md
    assert "Fisher p vs NCRRT" in md and "Where NCRRT loses: at K = 1500" in md
    for fig in ("beyond_targets.png", "beyond_table7.png"):
        assert (out / fig).stat().st_size > 1000
    assert (out / "report.html").read_text().count("data:image/png;base64") >= 7
    # the arena page beside the report covers the section's benches too
    from .test_arena import payload

    benches = {e["bench"] for e in payload((out / "arena.html").read_text())["experiments"]}
    assert {"paper", "narrow"} <= benches and any(b.startswith("checks-") for b in benches)
    # the budget is the most checks any NCRRT run used, per scenario, and the checks
    # benches ran every planner with it
    db = out / "results.db"
    con = sqlite3.connect(db)
    rows = con.execute(
        "SELECT e.name, MAX(r.collision_checks) FROM runs r JOIN experiments e ON "
        "e.id = r.experimentid JOIN plannerConfigs p ON p.id = r.plannerid "
        "WHERE p.name = 'ncrrt' AND e.name LIKE 'paper/%' GROUP BY e.name"
    ).fetchall()
    budgets = check_budgets(db)
    assert {n.split("/")[1]: v for n, v in rows} == budgets
    for sc, n in budgets.items():
        assert f"{sc}, equal budget of {n} collision checks" in md
        setup = json.loads(
            con.execute(
                "SELECT setup FROM experiments WHERE name = ?", (f"checks-{sc}/{sc}",)
            ).fetchone()[0]
        )
        assert {v["max_checks"] for v in setup["planners"].values()} == {n}
        assert {v["max_iterations"] for v in setup["planners"].values()} == {10**6}
        assert set(setup["planners"]) == set(tree_planners())
    setup = json.loads(con.execute("SELECT setup FROM experiments LIMIT 1").fetchone()[0])
    assert setup["planners"]["ncrrt"]["sigma"] == 0.4 and setup["trials"] == 2
