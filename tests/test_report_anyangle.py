"""The any-angle reference length (issue 18, item 3): stored by the bench once per query
(``runs.anyangle_length``, schema 4), computed by the report for a scenario with one
start and goal, and shown beside the optimum, labelled; schema-3 files stay readable and
are upgraded in place when a bench writes to them."""

from __future__ import annotations

import json
import sqlite3

import numpy as np
import pytest
from PIL import Image

import ncrrt
from ncrrt import db as D
from ncrrt.bench import bench
from ncrrt.report import generic_tables, load_generic, tables, write_report
from ncrrt.report.generic import ANYANGLE_HEAD
from ncrrt.report.paper import REFERENCE_LABEL

PLANNERS = ["rrt-connect", "lazy-theta"]


def _rooms_png(folder):
    """60 x 40 px: two rooms joined by a 3-pixel gap in a wall."""
    img = np.full((40, 60), 255, np.uint8)
    img[:, 28:31] = 0
    img[18:21, 28:31] = 255
    Image.fromarray(img).save(folder / "rooms.png")
    return folder / "rooms.png"


@pytest.fixture(scope="module")
def query_db(tmp_path_factory):
    folder = tmp_path_factory.mktemp("aa")
    _rooms_png(folder)
    queries = [[5.5, 5.5, 55.5, 35.5], [3.5, 30.5, 50.5, 4.5], [10.5, 10.5, 20.5, 30.5]]
    sc = folder / "rooms.json"
    sc.write_text(json.dumps({"map": "rooms.png", "queries": queries}))
    db = folder / "q.db"
    bench(db, scenarios=[str(sc)], planners=PLANNERS, trials=2, workers=1, progress=False)
    return db, sc, queries


def _stored(db):
    con = sqlite3.connect(db)
    try:
        return con.execute(
            "SELECT p.name, r.query_index, r.solved, r.solution_length, r.optimal_length, "
            "r.anyangle_length FROM runs r JOIN plannerConfigs p ON p.id = r.plannerid"
        ).fetchall()
    finally:
        con.close()


def test_the_bench_stores_each_querys_any_angle_reference(query_db):
    db, sc, queries = query_db
    m = ncrrt.load_scenario(str(sc)).map
    rows = _stored(db)
    assert len(rows) == len(PLANNERS) * 2 * len(queries)
    for planner, qi, solved, length, optimum, anyangle in rows:
        sx, sy, gx, gy = queries[qi]
        want = ncrrt.any_angle_path(m, (sx, sy), (gx, gy)).length
        assert anyangle == pytest.approx(want, rel=1e-12)
        assert anyangle <= optimum * (1 + 1e-9)  # at most the 16-connected route
        if planner == "lazy-theta":  # the reference is the planner's own path
            assert solved and length == pytest.approx(anyangle, rel=1e-12)


def test_the_summary_shows_it_beside_the_optimum_labelled(query_db, tmp_path):
    db, _, _ = query_db
    _, cells, maps = load_generic(db)
    summary = generic_tables(cells, maps)["summary"]
    head = summary[0]
    i = head.index(ANYANGLE_HEAD)
    assert head[i - 1].startswith("length / optimum") and "Lazy Theta*" in head[i]
    rows = _stored(db)
    for row in summary[1:]:
        planner = row[1]
        got = [(r[3], r[5]) for r in rows if r[0] == planner and r[2]]
        ratio = np.array([a / b for a, b in got])
        want = (
            f"{np.median(ratio):.3f} [{np.quantile(ratio, 0.25):.3f}, "
            f"{np.quantile(ratio, 0.75):.3f}], n={len(ratio)}"
        )
        assert row[i] == want
        if planner == "lazy-theta":
            assert row[i].startswith("1.000 [1.000, 1.000]")
    out = write_report(db, tmp_path / "r")
    md = (out / "report.md").read_text()
    assert ANYANGLE_HEAD in md and "any-angle reference length (Lazy Theta*) for 3 queries" in md
    assert "reference / optimum median" in md


def _as_schema_3(src, dst):
    """A copy of database `src` as an ncrrt of schema 3 wrote it (no anyangle_length)."""
    dst.write_bytes(src.read_bytes())
    con = sqlite3.connect(dst)
    con.execute("ALTER TABLE runs DROP COLUMN anyangle_length")
    con.execute("PRAGMA user_version = 3")
    con.commit()
    con.close()


def test_a_schema_3_file_is_read_and_upgraded_when_benched_into(query_db, tmp_path):
    db, sc, queries = query_db
    old = tmp_path / "old.db"
    _as_schema_3(db, old)
    before = old.read_bytes()
    _, cells, maps = load_generic(old)  # read as it is, nothing written
    assert old.read_bytes() == before
    assert all(np.isnan(c.anyangle).all() for c in cells.values())
    summary = generic_tables(cells, maps)["summary"]
    assert ANYANGLE_HEAD not in summary[0] and len(summary) == 1 + len(PLANNERS)
    out = write_report(old, tmp_path / "r")
    assert "no any-angle reference lengths stored" in (out / "report.md").read_text()
    # a bench into it adds the column (the old runs NULL) and stores its runs' references
    bench(
        old,
        scenarios=[str(sc)],
        planners=PLANNERS,
        trials=2,
        workers=1,
        name="new",
        progress=False,
    )
    con = sqlite3.connect(old)
    assert con.execute("PRAGMA user_version").fetchone()[0] == D.SCHEMA_VERSION == 4
    got = con.execute(
        "SELECT e.bench, r.anyangle_length FROM runs r JOIN experiments e ON e.id = r.experimentid"
    ).fetchall()
    con.close()
    assert {b for b, a in got if a is None} == {"bench"}
    assert {b for b, a in got if a is not None} == {"new"}
    assert len(got) == 2 * 2 * len(PLANNERS) * len(queries)
    # a version it never made, or one older than 3, is still refused
    con = sqlite3.connect(old)
    con.execute("PRAGMA user_version = 2")
    con.commit()
    con.close()
    with pytest.raises(ncrrt.InputError, match=r"schema version 2.*reads versions 3 and 4"):
        load_generic(old)


def test_a_single_grid_scenario_gets_the_report_s_any_angle_reference(tmp_path):
    _rooms_png(tmp_path)
    sc = tmp_path / "one.json"
    sc.write_text(json.dumps({"map": "rooms.png", "start": [5.5, 5.5], "goal": [55.5, 35.5]}))
    db = tmp_path / "s.db"
    bench(db, scenarios=[str(sc)], planners=PLANNERS, trials=2, workers=1, progress=False)
    ref = ncrrt.any_angle_path(ncrrt.load_scenario(str(sc)).map, (5.5, 5.5), (55.5, 35.5))
    _, cells, maps = load_generic(db)
    table = generic_tables(cells, maps)["scenarios"]
    i = table[0].index(ANYANGLE_HEAD)
    row = next(r for r in table[1:] if r[1] == "lazy-theta")
    assert row[i] == "1.000 [1.000, 1.000], n=2"
    out = write_report(db, tmp_path / "r")
    md = (out / "report.md").read_text()
    assert f"any-angle reference length (Lazy Theta*) {ref.length:#.4g}" in md


def test_table6_ends_with_the_labelled_reference_lengths(tmp_path):
    db = tmp_path / "p.db"
    bench(
        db, scenarios=["scenario2"], planners=["rrt-connect"], trials=1, workers=1, progress=False
    )
    from ncrrt.report import load

    _, cells = load(db)
    t6 = tables(cells, ["scenario2"], ["rrt-connect"])["table6"]
    assert [r[0] for r in t6] == ["planner", "rrt-connect", REFERENCE_LABEL]
    s = ncrrt.load_scenario("scenario2")
    aa = ncrrt.any_angle_path(s.map, s.start, s.goal).length
    assert aa <= s.short_route_length
    assert t6[-1][1] == (
        f"any-angle (Lazy Theta*) {aa:.0f}; short route {s.short_route_length:.0f}; "
        f"long route {s.long_route_length:.0f}"
    )
    md = (write_report(db, tmp_path / "r") / "report.md").read_text()
    assert f"| {REFERENCE_LABEL} | any-angle (Lazy Theta*) {aa:.0f};" in md


def test_with_simplified_lengths_the_reference_follows_them(query_db, tmp_path):
    _, sc, _ = query_db
    db = tmp_path / "s.db"
    bench(
        db,
        scenarios=[str(sc)],
        planners=["rrt-connect"],
        trials=1,
        workers=1,
        progress=False,
        simplify=True,
    )
    _, cells, maps = load_generic(db)
    head = generic_tables(cells, maps)["summary"][0]
    assert head[4].startswith("length / optimum") and head[5].startswith("simplified / optimum")
    assert head[6] == ANYANGLE_HEAD
