"""Benchmarks over many queries: MovingAI .scen files, query lists, random ROS pairs, and
the generic report. Every map here is written by the test, small, in its own format."""

import json
import re
import sqlite3

import numpy as np
import pytest
from PIL import Image

import ncrrt
from ncrrt import db as D
from ncrrt.bench import bench, random_scenario, replay, scen_scenario, trial_seeds
from ncrrt.cli import main
from ncrrt.report import load_generic, write_report
from ncrrt.routes import shortest_route
from ncrrt.scenario import load_scenario, random_queries

# a 16 x 10 room pair joined by a door; '@' walls
ROOMS = [
    "................",
    "................",
    "................",
    ".......@........",
    ".......@........",
    ".......@........",
    ".......@........",
    "................",
    "................",
    "................",
]
# bucket, map, w, h, sx, sy, gx, gy, optimal (octile lengths, 8-connected)
QUERIES = [
    (0, 1, 1, 4, 1, 3.0),
    (0, 2, 8, 2, 5, 3.0),
    (1, 1, 5, 12, 5, 11.0),
    (1, 0, 9, 6, 4, 7.65685425),
    (2, 0, 0, 15, 9, 18.72792206),
    (2, 15, 0, 0, 9, 18.72792206),
]


def write_movingai(folder, name="rooms.map", rows=ROOMS, queries=QUERIES, scen_map=None):
    """A .map and its .scen (tab-separated, as MovingAI writes them); returns the .scen."""
    folder.mkdir(parents=True, exist_ok=True)
    h, w = len(rows), len(rows[0])
    (folder / name).write_text(f"type octile\nheight {h}\nwidth {w}\nmap\n" + "\n".join(rows))
    lines = ["version 1"]
    for b, sx, sy, gx, gy, opt in queries:
        lines.append("\t".join(map(str, (b, scen_map or name, w, h, sx, sy, gx, gy, opt))))
    scen = folder / f"{name}.scen"
    scen.write_text("\n".join(lines) + "\n")
    return scen


def write_ros_office(folder, res=0.1):
    """A 3 m x 2 m ROS map (30 x 20 px): two rooms joined by a door, and a closed
    room (a component of its own) in the top-right corner; returns the YAML."""
    folder.mkdir(parents=True, exist_ok=True)
    img = np.full((20, 30), 254, np.uint8)  # free
    img[[0, -1], :] = 0
    img[:, [0, -1]] = 0
    img[:, 12] = 0
    img[8:12, 12] = 254  # the door
    img[0:7, 22] = 0  # the closed room: columns 23-28, rows 1-5
    img[6, 22:] = 0
    img[1, 3] = 205  # one unknown pixel (blocked by default)
    Image.fromarray(img).save(folder / "office.pgm")
    y = folder / "office.yaml"
    y.write_text(
        f"image: office.pgm\nresolution: {res}\norigin: [0.0, 0.0, 0.0]\n"
        "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return y


def runs(db, *cols):
    con = sqlite3.connect(db)
    try:
        return con.execute(
            f"SELECT p.name, {', '.join('r.' + c for c in cols)} FROM runs r "
            "JOIN plannerConfigs p ON p.id = r.plannerid ORDER BY p.name, r.trial"
        ).fetchall()
    finally:
        con.close()


# ---------------------------------------------------------------- .scen benches
def test_scen_bench_stores_query_bucket_and_optimum(tmp_path, capsys):
    scen = write_movingai(tmp_path / "maps")
    db = tmp_path / "s.db"
    argv = ["bench", "--scen", str(scen), "--planners", "rrt-basic", "ncrrt"]
    argv += ["--trials", "2", "--seed", "5", "--db", str(db), "--workers", "1", "--name", "s"]
    assert main(argv) == 0
    assert "24 runs added" in capsys.readouterr().out  # 6 queries x 2 seeds x 2 planners
    got = runs(db, "trial", "seed", "query_index", "query_bucket", "optimal_length", "path")
    seeds = trial_seeds(5, 12)
    for planner in ("ncrrt", "rrt-basic"):
        mine = [r for r in got if r[0] == planner]
        assert [r[1] for r in mine] == list(range(12))
        assert [r[2] for r in mine] == seeds  # common (query, seed) pairs across planners
        for _, trial, _, qi, bucket, opt, path in mine:
            b, sx, sy, gx, gy, want = QUERIES[trial // 2]
            assert (qi, bucket, opt) == (trial // 2, b, pytest.approx(want))
            p = json.loads(path)
            if p:  # from cell centres to cell centres
                assert p[0] == [sx + 0.5, sy + 0.5] and p[-1] == [gx + 0.5, gy + 0.5]
    # step and radius are the map's suggested ones, as in `ncrrt plan`
    m = ncrrt.load_map(tmp_path / "maps" / "rooms.map")
    con = D.open_for_reading(db)
    try:
        settings = D.planner_settings(con, [e["id"] for e in D.experiments(con)])
    finally:
        con.close()
    assert settings["ncrrt"]["step"] == m.suggested_params()["step"]
    assert settings["ncrrt"]["radius"] == m.suggested_params()["radius"]
    assert settings["rrt-basic"]["step"] == m.suggested_params()["step"]


def test_user_settings_override_the_suggested_step(tmp_path):
    scen = write_movingai(tmp_path)
    db = tmp_path / "o.db"
    key = scen_scenario(scen, queries=2)
    bench(
        db,
        scenarios=[key],
        planners=["ncrrt"],
        trials=1,
        workers=1,
        progress=False,
        settings=["ncrrt.step=3.5"],
    )
    con = D.open_for_reading(db)
    try:
        s = D.planner_settings(con, [e["id"] for e in D.experiments(con)])["ncrrt"]
    finally:
        con.close()
    assert s["step"] == 3.5
    assert s["radius"] == ncrrt.load_map(tmp_path / "rooms.map").suggested_params()["radius"]


def test_query_selection_by_count_and_bucket(tmp_path):
    scen = write_movingai(tmp_path)
    assert [q.index for q in load_scenario(scen_scenario(scen, queries=3)).queries] == [0, 2, 5]
    picked = load_scenario(scen_scenario(scen, buckets=[2, 0])).queries
    assert [q.index for q in picked] == [0, 1, 4, 5]
    assert [q.bucket for q in picked] == [0, 0, 2, 2]
    both = load_scenario(scen_scenario(scen, buckets=[1, 2], queries=2)).queries
    assert [q.index for q in both] == [2, 5]
    with pytest.raises(ncrrt.InputError, match=r"no queries in bucket\(s\) 7"):
        scen_scenario(scen, buckets=[7])


def test_resume_runs_only_the_missing_trials(tmp_path):
    scen = write_movingai(tmp_path)
    db = tmp_path / "r.db"
    kw = dict(planners=["rrt-basic", "ncrrt"], trials=2, workers=1, progress=False, name="r")
    key = scen_scenario(scen, buckets=[0, 1])
    first = bench(db, scenarios=[key], **kw)
    assert first == {"wanted": 16, "stored_before": 0, "added": 16}
    before = runs(db, "trial", "seed", "query_index", "solution_length", "path")
    con = sqlite3.connect(db)
    con.execute("DELETE FROM runs WHERE trial IN (1, 6)")
    con.commit()
    con.close()
    again = bench(db, scenarios=[key], **kw)
    assert again == {"wanted": 16, "stored_before": 12, "added": 4}
    assert runs(db, "trial", "seed", "query_index", "solution_length", "path") == before
    assert bench(db, scenarios=[key], **kw)["added"] == 0
    # the same queries with another number of seeds is another setup: refused
    with pytest.raises(ncrrt.InputError, match="other settings"):
        bench(db, scenarios=[key], **{**kw, "trials": 3})


def test_map_override_and_replay(tmp_path, capsys):
    scen = write_movingai(tmp_path / "q", scen_map="elsewhere/rooms.map")
    write_movingai(tmp_path / "m")
    db = tmp_path / "m.db"
    argv = ["bench", "--scen", str(scen), "--queries", "2", "--planners", "ncrrt"]
    argv += ["--trials", "2", "--db", str(db), "--workers", "1"]
    assert main(argv) == 2  # the map the .scen names is not there
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "map file not found" in err
    assert main([*argv, "--map", str(tmp_path / "m" / "rooms.map")]) == 0
    capsys.readouterr()
    (rid,) = sqlite3.connect(db).execute("SELECT id FROM runs WHERE query_index = 5").fetchone()
    _, result, stored = replay(db, rid)
    assert tuple(result.path[0]) == (15.5, 0.5) and tuple(result.path[-1]) == (0.5, 9.5)
    np.testing.assert_array_equal(result.path, stored)
    assert main(["replay", str(db), str(rid)]) == 0
    assert "replay matches" in capsys.readouterr().out


BAD_SCEN = [
    ("vers 1\n", "starts with 'version 1'"),
    ("version 2\n0\trooms.map\t16\t10\t1\t1\t4\t1\t3\n", "version '2'"),
    ("version 1\n0\trooms.map\t16\t10\t1\t1\t4\t1\n", "9 fields, this line 8"),
    ("version 1\n0\trooms.map\t16\t10\t1\tx\t4\t1\t3\n", "fields must be numbers"),
    ("version 1\n0\trooms.map\t16\t10\t1\t1\t40\t1\t3\n", "outside the 16 x 10 map"),
    ("version 1\n0\trooms.map\t8\t10\t1\t1\t4\t1\t3\n", "is for a 8 x 10 map"),
    ("version 1\n", "no queries"),
    ("version 1\n0\trooms.map\t16\t10\t7\t3\t4\t1\t3\n", "query 0: start cell (7, 3) is blocked"),
]


@pytest.mark.parametrize(("text", "message"), BAD_SCEN)
def test_bad_scen_files_give_one_line_and_exit_2(tmp_path, capsys, text, message):
    write_movingai(tmp_path)
    (tmp_path / "bad.scen").write_text(text)
    argv = ["bench", "--scen", str(tmp_path / "bad.scen"), "--db", str(tmp_path / "b.db")]
    assert main([*argv, "--planners", "ncrrt", "--trials", "1", "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err and err.startswith("ncrrt bench: error")
    assert not (tmp_path / "b.db").exists()  # refused before the database is made


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--buckets", "0,x"], "--buckets takes B1,B2"),
        (["--buckets", "9"], "no queries in bucket(s) 9"),
        (["--queries", "0"], "--queries must be a positive integer"),
        (["--random-queries", "3"], "either --scen or --random-queries"),
    ],
)
def test_bad_query_options(tmp_path, capsys, extra, message):
    scen = write_movingai(tmp_path)
    argv = ["bench", "--scen", str(scen), "--db", str(tmp_path / "b.db"), *extra]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err
    assert main(["bench", "--queries", "3", "--db", str(tmp_path / "b.db")]) == 2
    assert "select queries of --scen" in capsys.readouterr().err
    assert main(["bench", "--scen", str(tmp_path / "none.scen")]) == 2
    assert "not found" in capsys.readouterr().err


# ---------------------------------------------------------------- ROS maps, query lists
def test_random_ros_pairs_are_reachable_and_reproducible(tmp_path):
    m = ncrrt.load_map(write_ros_office(tmp_path))
    a = random_queries(m, 200, seed=3)
    assert a == random_queries(m, 200, seed=3)
    assert a != random_queries(m, 200, seed=4)
    from scipy import ndimage

    labels, n = ndimage.label(~m.blocked)
    assert n == 2  # the two joined rooms, and the closed one
    for q in a:
        (c0, r0), (c1, r1) = m.cell_of(q.start), m.cell_of(q.goal)
        assert labels[r0, c0] and labels[r0, c0] == labels[r1, c1]
        assert np.hypot(*np.subtract(q.start, q.goal)) >= 0.1 * np.hypot(3.0, 2.0)
        # cell centres, in metres
        assert np.allclose(np.array(q.start) / 0.1 % 1, 0.5)
    closed = {labels[m.cell_of(q.start)[1], m.cell_of(q.start)[0]] for q in a}
    assert len(closed) == 2  # both components are drawn from (by their size)


def test_ros_random_bench_stores_optimum_and_clearance(tmp_path, capsys):
    y = write_ros_office(tmp_path)
    db = tmp_path / "ros.db"
    argv = ["bench", "--map", str(y), "--random-queries", "4", "--seed", "2"]
    argv += ["--planners", "rrt-basic", "ncrrt", "--trials", "2", "--db", str(db)]
    assert main([*argv, "--workers", "1", "--robot-radius", "0.05"]) == 0
    assert "16 runs added" in capsys.readouterr().out
    sc = load_scenario(random_scenario(y, 4, 2, robot_radius=0.05))
    got = runs(db, "query_index", "query_bucket", "optimal_length", "solved", "solution_clearance")
    assert {r[1] for r in got} == {0, 1, 2, 3}
    for _, qi, bucket, opt, solved, clear in got:
        want_len, _ = shortest_route(sc.map, sc.query(qi).start, sc.query(qi).goal)
        assert opt == pytest.approx(want_len)
        assert bucket == int(10 * want_len / np.hypot(3.0, 2.0))
        if solved:
            assert clear >= 0.05 - 1e-9  # the robot's radius is kept
    # a second bench of the same command resumes with nothing to do
    assert main([*argv, "--workers", "1", "--robot-radius", "0.05"]) == 0
    assert "0 runs added, 16 already stored" in capsys.readouterr().out


def test_scenario_json_with_a_query_list(tmp_path):
    write_ros_office(tmp_path)
    (tmp_path / "q.json").write_text(
        json.dumps(
            {"map": "office.yaml", "queries": [[0.5, 0.5, 2.5, 0.5], [0.45, 1.85, 1.0, 1.0]]}
        )
    )
    sc = load_scenario(tmp_path / "q.json")
    assert sc.is_query_scenario and sc.name == "office"
    assert [q.goal for q in sc.queries] == [(2.5, 0.5), (1.0, 1.0)]
    bucket, opt = sc.optimum(sc.queries[0])
    assert bucket == int(10 * opt / np.hypot(3.0, 2.0))
    assert opt == pytest.approx(shortest_route(sc.map, (0.5, 0.5), (2.5, 0.5))[0])
    db = tmp_path / "j.db"
    out = bench(
        db, scenarios=[tmp_path / "q.json"], planners=["ncrrt"], trials=3, workers=1, progress=False
    )
    assert out["added"] == 6
    assert [r[1] for r in runs(db, "query_index")] == [0, 0, 0, 1, 1, 1]
    for bad, message in [
        ({"map": "office.yaml", "queries": [[0.5, 0.5, 2.5]]}, "must be [sx, sy, gx, gy]"),
        # the unknown pixel (image row 1, column 3) is blocked
        ({"map": "office.yaml", "queries": [[0.35, 1.85, 2.5, 1.5]]}, "start (0.35, 1.85) is"),
        ({"queries": [[1, 1, 2, 2]]}, "needs its map"),
        ({"map": "office.yaml", "queries": [], "start": [1, 1]}, "replaces start"),
        ({"map": "office.yaml", "random_queries": {"count": 0}}, "random_queries must be"),
        ({"map": "office.yaml", "queries": [[1, 1, 2, 1]], "buckets": [1]}, "select .scen"),
    ]:
        (tmp_path / "bad.json").write_text(json.dumps(bad))
        load_scenario.__globals__["_CACHE"].clear()
        with pytest.raises(ncrrt.InputError, match=re.escape(message)):
            load_scenario(tmp_path / "bad.json")


# ---------------------------------------------------------------- the generic report
def test_generic_report_is_written_with_its_tables(tmp_path, capsys):
    scen = write_movingai(tmp_path)
    db = tmp_path / "g.db"
    key = scen_scenario(scen)
    bench(
        db,
        scenarios=[key],
        planners=["rrt-basic", "ncrrt"],
        trials=2,
        workers=1,
        progress=False,
        name="g",
    )
    assert main(["report", str(db), "--out", str(tmp_path / "rep")]) == 0
    md = (tmp_path / "rep" / "report.md").read_text()
    html = (tmp_path / "rep" / "report.html").read_text()
    assert "| map | planner | runs | success [95% Wilson]" in md
    assert "Table 6" not in md and "<table>" in html and "data:image/png;base64," in html
    assert (tmp_path / "rep" / "fig_length_by_bucket_rooms.png").stat().st_size > 1000
    # the numbers of the table are the database's
    got = runs(db, "solved", "solution_length", "optimal_length")
    for planner in ("rrt-basic", "ncrrt"):
        mine = [r for r in got if r[0] == planner]
        k = sum(r[1] for r in mine)
        ratio = np.median([r[2] / r[3] for r in mine if r[1]])
        lo, hi = ncrrt.stats.wilson(k, len(mine))
        line = next(x for x in md.splitlines() if x.startswith(f"| rooms | {planner} |"))
        assert f"| 12 | {k / 12:.3f} [{lo:.3f}, {hi:.3f}] | {ratio:.3f} [" in line
    _, cells, maps = load_generic(db)
    assert list(maps.values()) == ["rooms"]
    assert sorted(set(cells[(key, "ncrrt")].bucket.tolist())) == [0, 1, 2]
    bucket_rows = [x for x in md.splitlines() if x.startswith("| rooms | ") and "solved)" in x]
    assert len(bucket_rows) == 3
    # a report already there is refused without --force, and written with it
    assert main(["report", str(db), "--out", str(tmp_path / "rep")]) == 2
    assert "pass --force" in capsys.readouterr().err
    assert write_report(db, tmp_path / "rep", force=True) == tmp_path / "rep"


def test_paper_bench_keeps_the_paper_report(tmp_path):
    db = tmp_path / "p.db"
    bench(
        db,
        scenarios=["scenario4"],
        planners=["rrt-basic"],
        trials=2,
        workers=1,
        progress=False,
        settings=["*.max_iterations=300"],
    )
    assert load_generic(db) is None


def test_an_older_schema_is_refused_clearly(tmp_path):
    db = tmp_path / "old.db"
    con = sqlite3.connect(db)
    con.execute(f"PRAGMA application_id = {D.APPLICATION_ID}")
    con.execute("PRAGMA user_version = 1")
    con.execute("CREATE TABLE runs (id INTEGER)")
    con.commit()
    con.close()
    for opener in (D.open_for_writing, D.open_for_reading):
        with pytest.raises(ncrrt.InputError, match=r"schema version 1.*older ncrrt"):
            opener(db)
