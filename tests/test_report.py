"""The report: numbers recomputed from the database, HTML embedding, histogram bins."""

import base64
import html
import json
import math
import sqlite3
import subprocess
import sys
from html.parser import HTMLParser

import numpy as np
import pytest

from ncrrt.bench import bench
from ncrrt.cli import main
from ncrrt.report import load, write_report
from ncrrt.stats import bootstrap_mean, fisher_exact, otsu_threshold, wilson

SCEN = ["scenario1", "scenario4"]
PLAN = ["rrt-basic", "ncrrt", "rrt-goal-bias"]


@pytest.fixture(scope="module")
def small_db(tmp_path_factory):
    db = tmp_path_factory.mktemp("rep") / "small.db"
    bench(db, scenarios=SCEN, planners=PLAN, trials=10, workers=1, progress=False)
    return db


def test_fisher_and_wilson_match_known_values():
    # reference values from scipy.stats (fisher_exact; binomtest(...).proportion_ci wilson)
    assert fisher_exact(3, 1, 1, 3) == pytest.approx(0.48571428571428565, rel=1e-9)
    assert fisher_exact(8, 2, 1, 5) == pytest.approx(0.034965034965034975, rel=1e-9)
    assert fisher_exact(35, 65, 82, 18) == pytest.approx(1.5045669420786668e-11, rel=1e-6)
    assert fisher_exact(10, 0, 0, 10) == pytest.approx(1.082508822446903e-05, rel=1e-9)
    assert wilson(7, 20) == pytest.approx((0.1811918241010821, 0.5671457233147637))
    assert wilson(0, 10) == pytest.approx((0.0, 0.27753279986288926))
    assert wilson(100, 100) == pytest.approx((0.9630065017930143, 1.0))
    lo, hi = bootstrap_mean(np.arange(100.0))
    assert lo < 49.5 < hi and hi - lo < 15
    assert math.isnan(bootstrap_mean([1.0])[0])


def test_otsu_splits_two_groups():
    v = np.r_[np.full(30, 400.0) + np.arange(30), np.full(70, 900.0) + np.arange(70)]
    t = otsu_threshold(v, np.histogram_bin_edges(v, 30))
    assert 430 <= t <= 900


def test_table_values_equal_numbers_recomputed_from_the_db(small_db):
    _, cells = load(small_db)
    con = sqlite3.connect(small_db)
    for sc in SCEN:
        for pl in PLAN:
            rows = con.execute(
                "SELECT r.solved, r.solution_length, r.route, r.time FROM runs r "
                "JOIN experiments e ON e.id = r.experimentid "
                "JOIN plannerConfigs p ON p.id = r.plannerid WHERE e.name = ? AND p.name = ?",
                (f"bench/{sc}", pl),
            ).fetchall()
            assert len(rows) == 10
            lengths = [r[1] for r in rows if r[0]]
            short = sum(1 for r in rows if r[0] and r[2] == 1)
            s = cells[(sc, pl)].stats
            assert s["length_mean"] == pytest.approx(np.mean(lengths))
            assert s["length_sd"] == pytest.approx(np.std(lengths, ddof=1))
            assert s["short"] == pytest.approx(short / len(lengths))
            assert s["short_ci"] == pytest.approx(wilson(short, len(lengths)))
            assert s["time_mean"] == pytest.approx(np.mean([r[3] for r in rows]))
            assert s["success_rate"] == pytest.approx(len(lengths) / 10)
            if pl != "rrt-basic":
                b = cells[(sc, "rrt-basic")].stats
                assert s["fisher_p"] == pytest.approx(
                    fisher_exact(
                        short, len(lengths) - short, b["short_k"], b["short_n"] - b["short_k"]
                    )
                )
    con.close()


class _Imgs(HTMLParser):
    def __init__(self):
        super().__init__()
        self.srcs, self.tables = [], 0

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.srcs.append(dict(attrs)["src"])
        if tag == "table":
            self.tables += 1


def test_report_files_html_and_markdown(small_db, tmp_path):
    out = write_report(small_db, tmp_path / "r")
    pngs = sorted(p.name for p in out.glob("*.png"))
    assert {
        "fig7_scenarios.png",
        "fig8_hist_scenario1.png",
        "fig9_hist_scenario4.png",
        "fig2_4_6_trees.png",
        "fig5_cluster.png",
    } <= set(pngs)
    parser = _Imgs()
    parser.feed((out / "report.html").read_text())
    assert parser.tables == 5
    assert len(parser.srcs) == len(pngs)  # every figure embedded
    embedded = set()
    for src in parser.srcs:
        assert src.startswith("data:image/png;base64,")
        data = base64.b64decode(src.split(",", 1)[1])
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        embedded.add(data)
    assert embedded == {(out / p).read_bytes() for p in pngs}
    # the figures are the report's list of (title, file, draw), in its order
    from ncrrt.report import paper_figures

    _, cells = load(small_db)
    figures = paper_figures(small_db, "bench", cells, SCEN, PLAN)
    assert [f.file for f in figures] == [
        "fig7_scenarios.png",
        "fig8_hist_scenario1.png",
        "fig9_hist_scenario4.png",
        "fig2_4_6_trees.png",
        "fig5_cluster.png",
    ]
    assert set(pngs) == {f.file for f in figures}
    page = (out / "report.html").read_text()
    for f in figures:  # each title captions its own picture
        data = base64.b64encode((out / f.file).read_bytes()).decode()
        assert f'{data}"><figcaption>{html.escape(f.title)}</figcaption>' in page
    # the arena page beside it, linked from both
    assert '<a href="arena.html">' in page and "](arena.html)" in (out / "report.md").read_text()
    assert (out / "arena.html").stat().st_size > 700_000
    md = (out / "report.md").read_text()
    # a bench of the paper's scenarios only: the paper's layout, no generic section
    assert "## Table 6" in md and "## Table 7" in md and "## Table 8" in md
    assert "generic report" not in md and not [p for p in pngs if p.startswith("fig_")]
    _, cells = load(small_db)
    s = cells[("scenario1", "rrt-basic")].stats
    assert f"{s['length_mean']:.0f} ± {s['length_sd']:.0f}" in md
    assert "paper 749 ± 256" in md and "paper 0.35" in md and "paper 0.62 s" in md
    assert "NCRRT took the short route more often than RRTBasic on" in md
    # what is missing is said, not failed on
    assert "planner rrt-goal-zoom has no runs in this database" in md
    assert "scenario scenario2 has no runs in this database" in md
    with pytest.raises(Exception, match="already holds a report"):
        write_report(small_db, tmp_path / "r")
    write_report(small_db, tmp_path / "r", force=True)
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "fig5_cluster.png").write_bytes(b"mine")
    with pytest.raises(Exception, match=r"already holds fig5_cluster\.png"):
        write_report(small_db, tmp_path / "other")
    assert (tmp_path / "other" / "fig5_cluster.png").read_bytes() == b"mine"


def test_report_does_not_import_the_bench_harness():
    from ncrrt.bench import DEFAULT_PLANNERS
    from ncrrt.report import PAPER_BENCH_PLANNERS

    assert PAPER_BENCH_PLANNERS == DEFAULT_PLANNERS
    # (ncrrt.beyond_paper runs benches, so it imports the harness; the report alone does not)
    code = "import sys, ncrrt.report; print('ncrrt.bench' in sys.modules)"
    got = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert got.stdout.strip() == "False"


def test_histogram_bins_are_common_across_planners(small_db, tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.axes import Axes

    from ncrrt.report import figure_histograms

    seen = []
    real = Axes.hist

    def spy(self, x, bins=None, **kw):
        seen.append(np.asarray(bins))
        return real(self, x, bins=bins, **kw)

    monkeypatch.setattr(Axes, "hist", spy)
    _, cells = load(small_db)
    edges = figure_histograms(cells, "scenario1", PLAN, tmp_path / "h.png")
    assert len(seen) == len(PLAN) and len(edges) == 31
    for b in seen:
        np.testing.assert_array_equal(b, edges)
    pooled = np.concatenate([cells[("scenario1", p)].lengths for p in PLAN])
    assert edges[0] == pooled.min() and edges[-1] == pooled.max()


def test_report_cli(small_db, tmp_path, capsys):
    # reproduce runs once in the suite, with its checks: tests/test_beyond.py
    assert main(["report", str(small_db), "--out", str(tmp_path / "c")]) == 0
    assert main(["report", str(small_db), "--out", str(tmp_path / "c")]) == 2
    assert "--force" in capsys.readouterr().err
    assert main(["report", str(tmp_path / "none.db")]) == 2


def _user_scenario(folder):
    from PIL import Image

    img = np.full((60, 80), 255, np.uint8)
    img[:, 38:42] = 0
    img[28:33, 38:42] = 255
    Image.fromarray(img).save(folder / "m.png")
    path = folder / "my scenario.v2.json"  # spaces and dots: nothing a file name may not hold
    path.write_text(
        json.dumps(
            {
                "map": "m.png",
                "start": [5, 10],
                "goal": [75, 10],
                "channels": [[38, 28, 42, 33]],
                "short_route_length": USER_REFERENCE,
            }
        )
    )
    return path.resolve()


USER_REFERENCE = 80.6  # (5, 10) -> the gap (40, 30) -> (75, 10)


def _runs(db, scenario_key):
    """(planner, solved, solution_length, route) of every run on one scenario, straight
    from the database."""
    con = sqlite3.connect(db)
    try:
        return con.execute(
            "SELECT p.name, r.solved, r.solution_length, r.route FROM runs r "
            "JOIN experiments e ON e.id = r.experimentid "
            "JOIN plannerConfigs p ON p.id = r.plannerid WHERE e.scenario = ?",
            (scenario_key,),
        ).fetchall()
    finally:
        con.close()


def _row(md, scenario, planner):
    """The cells of the generic scenario table's row of (scenario, planner)."""
    line = next(x for x in md.splitlines() if x.startswith(f"| {scenario} | {planner} |"))
    return [c.strip() for c in line.strip("|").split("|")]


def test_report_of_a_user_scenario_given_by_absolute_path(tmp_path, capsys):
    sc = _user_scenario(tmp_path)
    db = tmp_path / "u.db"
    bench(
        db,
        scenarios=[str(sc), "scenario4"],
        planners=["rrt-basic", "ncrrt"],
        trials=3,
        workers=1,
        settings=["*.step=5", "*.max_iterations=400"],
        progress=False,
    )
    assert main(["report", str(db), "--out", str(tmp_path / "rep")]) == 0
    names = {p.name for p in (tmp_path / "rep").iterdir()}
    # a mixed bench: the paper's tables over scenario4, the generic section over the rest
    assert {"fig8_hist_scenario4.png", "fig_lengths_my_scenario_v2.png", "report.md"} <= names
    assert "fig9_hist_my_scenario_v2.png" not in names
    md = (tmp_path / "rep" / "report.md").read_text()
    assert "](fig_lengths_my_scenario_v2.png)" in md and "](fig_success_route.png)" in md
    table6 = md.split("## Table 6", 1)[1].split("\n\n", 2)[1]
    assert table6.splitlines()[0] == "| planner | scenario4 |"
    assert "## Other scenarios: the generic report" in md
    generic = md.split("## Other scenarios: the generic report", 1)[1]
    assert "length / short-route reference" in generic
    for planner in ("rrt-basic", "ncrrt"):
        rows = [r for r in _runs(db, str(sc)) if r[0] == planner]
        lengths = [r[2] for r in rows if r[1]]
        cells = _row(generic, "my scenario.v2", planner)
        k = len(lengths)
        assert cells[2] == "3" and cells[3].endswith(f"({k}/3)")
        if lengths:  # the median over the scenario's reference length
            r = np.array(lengths) / USER_REFERENCE
            assert cells[6].startswith(f"{np.median(r):.3f} [{np.quantile(r, 0.25):.3f}, ")
        else:
            assert cells[6] == "no paths"
    html = (tmp_path / "rep" / "report.html").read_text()
    parser = _Imgs()
    parser.feed(html)
    assert parser.tables == 6  # the paper's five and the generic scenario table
    assert len(parser.srcs) == len([n for n in names if n.endswith(".png")])
    assert not [p for p in tmp_path.iterdir() if ".partial-" in p.name]


def test_a_failed_report_leaves_nothing_behind(small_db, tmp_path, monkeypatch):
    import ncrrt.report.paper as R

    def boom(*a, **k):
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(R, "figure_trees", boom)
    out = tmp_path / "deep" / "r"
    with pytest.raises(RuntimeError, match="disk on fire"):
        write_report(small_db, out)
    assert list(tmp_path.iterdir()) == []  # not even the folders it would have made
    (tmp_path / "kept").mkdir()
    (tmp_path / "kept" / "notes.txt").write_text("mine")
    with pytest.raises(RuntimeError):
        write_report(small_db, tmp_path / "kept", force=True)
    assert [p.name for p in (tmp_path / "kept").iterdir()] == ["notes.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["kept"]
    monkeypatch.undo()
    # the rerun needs no --force, in the folder a forced run failed in, beside the
    # user's file, which stays (the failed run into `out` left nothing: checked above)
    kept = tmp_path / "kept"
    write_report(small_db, kept)
    assert (kept / "notes.txt").read_text() == "mine"
    assert (kept / "report.md").exists() and (kept / "report.html").exists()
    assert (kept / "fig5_cluster.png").exists()


def test_figure5_uses_the_bench_settings(tmp_path, monkeypatch):
    import ncrrt.report.paper as R

    db = tmp_path / "f5.db"
    bench(
        db,
        scenarios=["scenario1"],
        planners=["rrt-basic", "ncrrt"],
        trials=2,
        workers=1,
        settings=["ncrrt.radius=15", "ncrrt.sigma=0.3", "ncrrt.cluster_size=12"],
        progress=False,
    )
    seen = {}
    real = R.figure_cluster

    def spy(path, **kw):
        seen.update(kw)
        return real(path, **kw)

    monkeypatch.setattr(R, "figure_cluster", spy)
    out = write_report(db, tmp_path / "r")
    assert seen == {"radius": 15.0, "sigma": 0.3, "n": 12}
    md = (out / "report.md").read_text()
    assert "radius 15, sigma 0.3, cluster of 12, as ncrrt ran in this bench" in md
    assert R.cluster_settings(db, "bench")["planner"] == "ncrrt"


CSPACE_SCEN = ["arm-slot-2", "piano-door"]
CSPACE_PLAN = ["rrt-connect", "ncrrt"]


@pytest.fixture(scope="module")
def cspace_db(tmp_path_factory):
    db = tmp_path_factory.mktemp("cs") / "cspace.db"
    bench(
        db,
        scenarios=CSPACE_SCEN,
        planners=CSPACE_PLAN,
        trials=3,
        workers=1,
        settings=["*.max_iterations=1500"],
        progress=False,
    )
    return db


def test_cspace_bench_gets_the_generic_report(cspace_db, tmp_path):
    from ncrrt.report import load_generic, scenario_table

    assert main(["report", str(cspace_db), "--out", str(tmp_path / "r")]) == 0
    out = tmp_path / "r"
    md = (out / "report.md").read_text()
    assert "Table 6" not in md and "has no runs in this database" not in md
    assert "scenario1" not in md
    head = next(x for x in md.splitlines() if x.startswith("| scenario | planner |"))
    assert "success [95% Wilson]" in head and "short route [95% Wilson]" in head
    assert "reference" not in head  # no C-space scenario gives a reference length
    pngs = {p.name for p in out.glob("*.png")}
    assert pngs == {
        "fig_success_route.png",
        "fig_lengths_arm-slot-2.png",
        "fig_lengths_piano-door.png",
    }
    parser = _Imgs()
    parser.feed((out / "report.html").read_text())
    assert parser.tables == 1 and len(parser.srcs) == 3
    short_code = 1  # ncrrt.db.ROUTES.index("short")
    for sc in CSPACE_SCEN:
        for planner in CSPACE_PLAN:
            rows = [r for r in _runs(cspace_db, sc) if r[0] == planner]
            n = len(rows)
            k = sum(1 for r in rows if r[1])
            classified = sum(1 for r in rows if r[1] and r[3] in (1, 2))
            short = sum(1 for r in rows if r[1] and r[3] == short_code)
            assert n == 3 and classified == k  # every solved path is classified
            cells = _row(md, sc, planner)
            assert cells[2] == str(n)
            lo, hi = wilson(k, n)
            assert cells[3] == f"{k / n:.3f} [{lo:.3f}, {hi:.3f}] ({k}/{n})"
            if k:
                lo, hi = wilson(short, k)
                assert cells[4] == f"{short / k:.3f} [{lo:.3f}, {hi:.3f}] ({short}/{k})"
                med = np.median([r[2] for r in rows if r[1]])
                assert cells[5].startswith(f"{med:#.4g} [") and cells[5].endswith(f"n={k}")
            else:
                assert cells[4] == "no paths" and cells[5] == "no paths"
    # the table of the API is the one in the file
    _, cells, maps = load_generic(cspace_db)
    assert list(maps) == CSPACE_SCEN
    table = scenario_table(cells, maps)
    assert len(table) == 1 + len(CSPACE_SCEN) * len(CSPACE_PLAN)
    assert all("| " + " | ".join(r) + " |" in md for r in table[1:])


def test_scenario_table_counts_short_routes_of_solved_runs_only():
    from ncrrt.report import QueryCell, scenario_table

    def cell(solved, route):
        n = len(solved)
        return QueryCell(
            scenario="s",
            planner="p",
            solved=np.array(solved, dtype=bool),
            lengths=np.where(solved, np.arange(1.0, n + 1), np.nan),
            times=np.full(n, 0.002),
            clearance=np.full(n, np.nan),
            query=np.full(n, -1),
            bucket=np.full(n, -1),
            optimum=np.full(n, np.nan),
            route=np.array(route),
        )

    # 5 runs, 4 solved: 3 short, 1 long
    row = scenario_table({("s", "p"): cell([1, 1, 1, 1, 0], [1, 1, 2, 1, 0])}, {"s": "s"})[1]
    lo, hi = wilson(3, 4)
    assert row[3].endswith("(4/5)") and row[4] == f"0.750 [{lo:.3f}, {hi:.3f}] (3/4)"
    assert row[5] == "2.500 [1.750, 3.250], n=4" and row[-1] == "2.00"
    # solved but no route classification (a scenario without channels)
    row = scenario_table({("s", "p"): cell([1, 0], [0, 0])}, {"s": "s"})[1]
    assert row[4] == "no route classification"
    row = scenario_table({("s", "p"): cell([0, 0], [0, 0])}, {"s": "s"})[1]
    assert row[4] == "no paths" and row[5] == "no paths"
