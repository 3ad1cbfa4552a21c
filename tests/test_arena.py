"""The arena page (`ncrrt arena`): one self-contained HTML file per results database.

Four kinds of database, each made once per session by a tiny bench: `reproduce`'s
layout (bench ``paper`` and an equal-check bench on the same scenario, an experiment
parameter to facet by), a MovingAI ``.scen`` bench, a C-space bench and an RRT* bench
with progress and simplified columns. The page's data is checked against the database;
the page itself in a real headless browser (Debian's chromium through playwright:
``pip install '.[arena]'``, ``apt-get install chromium``), and the databases with
Planner Arena's own reader (``plannerarena``, the same extra). Without them those tests
skip and say why. NCRRT_ARENA_SHOTS=DIR keeps the screenshots in DIR.
"""

import base64
import gzip
import json
import math
import os
import re
import shutil
import sqlite3
import time
from pathlib import Path

import numpy as np
import pytest
from scipy import stats as st

from ncrrt.arena import collect, main, write_arena
from ncrrt.bench import bench, scen_scenario
from ncrrt.stats import fisher_exact, wilson

from .test_scen_bench import write_movingai

KINDS = ("reproduce", "scen", "cspace", "rrtstar")

# the databases, the pages and the browser are made once per worker: keep these tests on
# one worker (`conftest.pytest_xdist_make_scheduler`) so they are made once per session
pytestmark = pytest.mark.xdist_group("arena")


def _make(kind: str, folder: Path) -> Path:
    db = folder / f"{kind}.db"
    quiet = dict(workers=1, progress=False)
    two = ["rrt-basic", "ncrrt"]
    if kind == "reproduce":
        bench(db, scenarios=["scenario1"], planners=two, trials=3, name="paper", **quiet)
        bench(
            db,
            scenarios=["scenario1"],
            planners=two,
            trials=3,
            name="checks-scenario1",
            settings=["*.max_checks=4000", "*.max_iterations=100000"],
            **quiet,
        )
    elif kind == "scen":
        key = scen_scenario(write_movingai(folder / "maps"), queries=3)
        bench(db, scenarios=[key], planners=two, trials=2, name="scen", **quiet)
    elif kind == "cspace":
        bench(
            db,
            scenarios=["arm-slot-2"],
            planners=["rrt-connect", "ncrrt"],
            trials=2,
            settings=["*.max_iterations=1500"],
            name="cspace",
            **quiet,
        )
    else:
        bench(
            db,
            scenarios=["scenario2"],
            planners=["ncrrt", "rrt-star"],
            trials=3,
            settings=["rrt-star.max_iterations=600"],
            simplify=True,
            name="star",
            **quiet,
        )
    return db


@pytest.fixture(scope="session")
def dbs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("arena")
    return {k: _make(k, folder) for k in KINDS}


@pytest.fixture(scope="session")
def pages(dbs, tmp_path_factory):
    folder = tmp_path_factory.mktemp("arena-pages")
    return {k: write_arena(db, folder / f"{k}.html") for k, db in dbs.items()}


def payload(html: str) -> dict:
    """The database a page embeds, decoded as the page decodes it."""
    m = re.search(r'<script id="arena-data" type="application/octet-stream">([^<]*)</script>', html)
    assert m, "the page embeds no data"
    return json.loads(gzip.decompress(base64.b64decode(m.group(1))))


def _sql(db, q, *args):
    con = sqlite3.connect(db)
    try:
        return con.execute(q, args).fetchall()
    finally:
        con.close()


# ---------------------------------------------------------------- the file and its data
@pytest.mark.parametrize("kind", KINDS)
def test_page_is_one_file_with_the_database_in_it(kind, dbs, pages):
    html = pages[kind].read_text()
    # nothing is loaded from elsewhere: no script, style, image or frame by address
    assert not re.search(r"<(script|link|img|iframe)[^>]+(src|href)=", html)
    assert "@import" not in html
    data = payload(html)
    runs = _sql(dbs[kind], "SELECT id, time, solved, iterations FROM runs ORDER BY id")
    assert data["runs"]["id"] == [r[0] for r in runs]
    for got, (_, t, solved, iters) in zip(
        zip(data["runs"]["time"], data["runs"]["solved"], data["runs"]["iterations"], strict=True),
        runs,
        strict=True,
    ):
        assert got[0] == pytest.approx(t, rel=5e-4) and got[1] == solved and got[2] == iters
    # every numeric column of runs with a value is an attribute; the identifiers are not
    cols = [r[1] for r in _sql(dbs[kind], "PRAGMA table_info(runs)")]
    offered = {c["name"] for c in data["columns"]}
    for c in cols:
        if c in ("id", "experimentid", "plannerid", "seed", "path"):
            assert c not in offered
            continue
        has = _sql(dbs[kind], f"SELECT COUNT({c}) FROM runs")[0][0]
        assert (c in offered) == bool(has), c
        assert (c in data["empty_columns"]) == (not has), c
    kinds = {c["name"]: c["kind"] for c in data["columns"]}
    assert kinds["status"] == "enum" and kinds["solved"] == "bool" and kinds["time"] == "real"
    assert data["enums"]["status"]["6"] == "Exact solution"
    # the stored paths of solved runs (all fit the page's budget here)
    stored = _sql(dbs[kind], "SELECT id, path FROM runs WHERE solved = 1")
    for rid, path in stored:
        want = json.loads(path)
        got = data["paths"][str(rid)]
        assert len(got) == len(want)
        np.testing.assert_allclose(got, want, atol=1e-3)
    # one tree picture per (experiment, planner config), replayed
    configs = _sql(dbs[kind], "SELECT COUNT(DISTINCT experimentid || '/' || plannerid) FROM runs")
    assert len(data["pictures"]) == configs[0][0]
    for png in data["pictures"].values():
        assert base64.b64decode(png)[:8] == b"\x89PNG\r\n\x1a\n"


def test_progress_is_the_mean_of_each_runs_best_cost(dbs):
    db = dbs["rrtstar"]
    data = collect(db, pictures=0)
    assert data["pictures"] == {}
    (entry,) = data["progress"]  # rrt-star only: ncrrt stores no progress
    rows = _sql(db, "SELECT runid, time, best_cost FROM progress ORDER BY runid, time")
    by: dict[int, list] = {}
    for rid, t, c in rows:
        by.setdefault(rid, []).append((t, c))
    assert entry["runs"] == len(by)
    for j, t in enumerate(entry["time"]):
        now = [min((c for s, c in v if s <= t + 1e-12), default=None) for v in by.values()]
        now = [c for c in now if c is not None]
        assert entry["best_cost"]["n"][j] == len(now)
        if now:
            assert entry["best_cost"]["mean"][j] == pytest.approx(np.mean(now), rel=1e-3)
        if len(now) > 1:
            half = 1.959963984540054 * np.std(now, ddof=1) / math.sqrt(len(now))
            assert entry["best_cost"]["hi"][j] == pytest.approx(np.mean(now) + half, rel=1e-3)
    # the last point: every solved run's final cost, which is its solution's length
    final = _sql(
        db,
        "SELECT r.solution_length FROM runs r JOIN plannerConfigs p ON p.id = r.plannerid "
        "WHERE p.name = 'rrt-star' AND r.solved = 1",
    )
    assert entry["best_cost"]["mean"][-1] == pytest.approx(np.mean(final), rel=1e-3)


def test_the_command(dbs, tmp_path, capsys):
    out = tmp_path / "a.html"
    assert main([str(dbs["scen"]), "--out", str(out), "--pictures", "0"]) == 0
    assert "arena page written to" in capsys.readouterr().out and out.stat().st_size > 700_000
    assert main([str(dbs["scen"]), "--out", str(out)]) == 2  # exists: --force
    assert "--force" in capsys.readouterr().err
    assert main([str(dbs["scen"]), "--out", str(out), "--force", "--pictures", "0"]) == 0
    assert main([str(tmp_path / "none.db"), "--out", str(tmp_path / "b.html")]) == 2
    assert not (tmp_path / "b.html").exists()


# ---------------------------------------------------------------- in a browser
def _chromium() -> str | None:
    for name in (os.environ.get("NCRRT_CHROMIUM"), "chromium", "chromium-browser"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


@pytest.fixture(scope="module")
def browser():
    sync = pytest.importorskip(
        "playwright.sync_api", reason="playwright is not installed: pip install '.[arena]'"
    )
    exe = _chromium()
    if exe is None:
        pytest.skip("no chromium on this machine (apt-get install chromium): browser tests skipped")
    with sync.sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, args=["--no-sandbox"])
        yield b
        b.close()


class Opened:
    """A page opened from disk, with every console message, page error and request."""

    def __init__(self, browser, path: Path):
        self.page = browser.new_page(viewport={"width": 1400, "height": 1000})
        self.messages, self.requests = [], []
        self.page.on("console", lambda m: self.messages.append((m.type, m.text)))
        self.page.on("pageerror", lambda e: self.messages.append(("pageerror", str(e))))
        self.page.on("request", lambda r: self.requests.append(r.url))
        t = time.perf_counter()
        self.page.goto(path.as_uri())
        self.page.wait_for_selector("body[data-ready='1']", timeout=60_000)
        self.seconds = time.perf_counter() - t
        self.url = path.as_uri()

    def errors(self):
        return [m for m in self.messages if m[0] in ("error", "pageerror")]

    def redraws(self) -> int:
        return int(self.page.evaluate("arena.redraws"))

    def after(self, action, before: int) -> None:
        action()
        self.page.wait_for_function(f"arena.redraws > {before}", timeout=30_000)

    def shot(self, folder: Path, name: str) -> Path:
        keep = os.environ.get("NCRRT_ARENA_SHOTS")
        path = (Path(keep) if keep else folder) / f"{name}.png"
        path.parent.mkdir(parents=True, exist_ok=True)
        self.page.screenshot(path=str(path), full_page=True)
        assert path.stat().st_size > 10_000
        return path


def _axis_titles(page, plot: str) -> list[str]:
    return page.eval_on_selector_all(
        f"#{plot} svg g.role-axis-title text", "els => els.map(e => e.textContent)"
    )


def _labels(page, plot: str) -> list[str]:
    return page.eval_on_selector_all(
        f"#{plot} svg g.role-axis-label text", "els => els.map(e => e.textContent)"
    )


@pytest.mark.parametrize("kind", KINDS)
def test_page_renders_and_redraws_in_a_browser(kind, browser, pages, dbs, tmp_path):
    o = Opened(browser, pages[kind])
    print(f"{kind}: {pages[kind].stat().st_size / 1e6:.2f} MB, opened in {o.seconds:.2f} s")
    assert o.requests == [o.url]  # the file itself, nothing else
    assert "time" in _axis_titles(o.page, "plot-box")
    planners = [r[0] for r in _sql(dbs[kind], "SELECT DISTINCT name FROM plannerConfigs")]
    assert set(planners) <= set(_labels(o.page, "plot-box"))
    o.shot(tmp_path, f"{kind}-performance")
    # another attribute: the box plot is drawn again, over that column
    n = o.redraws()
    o.after(lambda: o.page.select_option("#attribute", "iterations"), n)
    assert "iterations" in _axis_titles(o.page, "plot-box")
    assert "time" not in _axis_titles(o.page, "plot-box")
    # one planner fewer: it leaves the plot
    gone = planners[0]
    n = o.redraws()
    o.after(lambda: o.page.uncheck(f"#planners input[data-planner='{gone}']"), n)
    labels = _labels(o.page, "plot-box")
    assert gone not in labels and set(planners[1:]) <= set(labels)
    n = o.redraws()
    o.after(lambda: o.page.check(f"#planners input[data-planner='{gone}']"), n)
    # an enum column is drawn as stacked bars
    n = o.redraws()
    o.after(lambda: o.page.select_option("#attribute", "status"), n)
    assert o.page.locator("#plot-box svg g.mark-rect path").count() >= 1
    for tab in ("success", "tests", "progress", "regression", "runs", "setup"):
        n = o.redraws()
        o.after(lambda tab=tab: o.page.click(f"#tabbtn-{tab}"), n)
        o.shot(tmp_path, f"{kind}-{tab}")
    # a run on its map: its stored path drawn point by point
    rid, path = _sql(dbs[kind], "SELECT id, path FROM runs WHERE solved = 1 ORDER BY id LIMIT 1")[0]
    n = o.redraws()
    o.after(lambda: o.page.click("#tabbtn-runs"), n)
    o.page.click(f"#runs tr.run:has(td:text-is('{rid}'))")
    pts = o.page.get_attribute("#run-map polyline", "points").split()
    assert len(pts) == len(json.loads(path))
    assert o.page.locator("#run-picture").count() == 1  # trial 0: replayed at export
    o.shot(tmp_path, f"{kind}-run")
    assert o.errors() == [], o.errors()
    o.page.close()


def test_reproduce_page_facets_by_bench_and_tests_against_the_baseline(browser, pages, dbs):
    o = Opened(browser, pages["reproduce"])
    # two benches of one problem: one panel each
    heads = o.page.eval_on_selector_all(
        "#plot-box svg g.role-column-header text", "els => els.map(e => e.textContent)"
    )
    assert set(heads) == {"paper", "checks-scenario1"}
    n = o.redraws()
    o.after(lambda: o.page.click("#tabbtn-tests"), n)
    rows = o.page.eval_on_selector_all(
        "#tests tr", "trs => trs.map(t => [...t.children].map(c => c.textContent))"
    )
    head, body = rows[0], rows[1:]
    assert len(body) == 2  # rrt-basic against ncrrt, on each bench
    for row in body:
        got = dict(zip(head, row, strict=True))
        q = (
            "SELECT r.solved, r.time FROM runs r JOIN experiments e ON e.id = r.experimentid "
            "JOIN plannerConfigs p ON p.id = r.plannerid WHERE e.bench = ? AND p.name = ?"
        )
        me = _sql(dbs["reproduce"], q, got["bench"], "rrt-basic")
        base = _sql(dbs["reproduce"], q, got["bench"], "ncrrt")
        k1, k0 = sum(r[0] for r in me), sum(r[0] for r in base)
        p = fisher_exact(k1, len(me) - k1, k0, len(base) - k0)
        shown = float(got["success: Fisher p [Holm]"].split(" [")[0])
        assert shown == pytest.approx(p, rel=0.05)
        assert got["success (solved/runs) vs baseline"] == f"{k1}/{len(me)} vs {k0}/{len(base)}"
    assert o.errors() == []
    o.page.close()


def test_the_pages_statistics_equal_scipys(browser, pages):
    o = Opened(browser, pages["scen"])
    ev = o.page.evaluate
    for a, b, c, d in [(3, 1, 1, 3), (8, 2, 1, 5), (35, 65, 82, 18), (10, 0, 0, 10), (0, 5, 0, 7)]:
        assert ev(f"arena.stats.fisher({a},{b},{c},{d})") == pytest.approx(
            fisher_exact(a, b, c, d), rel=1e-6
        )
    for k, n in [(7, 20), (0, 10), (100, 100), (3, 3)]:
        assert ev(f"arena.stats.wilson({k},{n})") == pytest.approx(wilson(k, n), abs=1e-9)
    rng = np.random.default_rng(3)
    for x, y in [
        (rng.normal(0, 1, 30), rng.normal(0.5, 1, 25)),
        (np.round(rng.exponential(1, 40), 1), np.round(rng.exponential(2, 12), 1)),  # ties
    ]:
        got = ev("([x, y]) => arena.stats.mannWhitney(x, y)", [x.tolist(), y.tolist()])
        ref = st.mannwhitneyu(x, y, method="asymptotic", use_continuity=True)
        assert got["p"] == pytest.approx(ref.pvalue, rel=1e-5)
        assert got["u"] == pytest.approx(ref.statistic)
        assert got["delta"] == pytest.approx(2 * ref.statistic / (len(x) * len(y)) - 1)
    # Kaplan-Meier against the product-limit estimate written out here
    times = [1.0, 2.0, 2.0, 3.0, 4.0, 4.0, 5.0, 6.0]
    events = [True, False, True, True, False, True, True, False]
    got = ev(f"arena.stats.kaplanMeier({times}, {json.dumps(events)})")
    s, at, want = 1.0, len(times), []
    for t in sorted(set(times)):
        d = sum(1 for u, e in zip(times, events, strict=True) if u == t and e)
        if d:
            s *= 1 - d / at
            want.append((t, 1 - s))
        at -= sum(1 for u in times if u == t)
    assert [(p["t"], pytest.approx(p["F"])) for p in got["steps"][1:]] == want
    assert [c["t"] for c in got["censored"]] == [2.0, 4.0, 6.0]
    assert got["median"] == next(t for t, f in want if f >= 0.5)
    assert o.errors() == []
    o.page.close()


# ---------------------------------------------------------------- Planner Arena reads them
@pytest.mark.parametrize("kind", KINDS)
def test_planner_arena_loads_and_plots_every_kind(kind, dbs, tmp_path):
    pytest.importorskip(
        "plannerarena", reason="plannerarena is not installed: pip install '.[arena]'"
    )
    import plotnine as p9
    import polars as pl
    from plannerarena.database import load_database
    from plannerarena.performance import boxplot, ecdf_plot, enums_plot

    data = load_database(dbs[kind])
    n = _sql(dbs[kind], "SELECT COUNT(*) FROM runs")[0][0]
    assert data["runs"].height == n
    assert {"time", "solution length", "status"} <= set(data["attributes"])
    for problem in data["problem_names"]:
        df = data["runs"].filter(pl.col("experiment") == problem)
        assert df.height > 0
        enum = data["enums"].filter(pl.col("name") == "status").select("value", "description")
        for i, plot in enumerate(
            (
                boxplot(df, "time", "", "", True),
                ecdf_plot(df, "time", ""),
                enums_plot(df, enum, ""),
            )
        ):
            out = tmp_path / f"{i}.png"
            plot.save(out, verbose=False)
            assert out.stat().st_size > 1000
    progress = data["progress"]
    if kind == "rrtstar":
        assert progress.height > 0
        df = progress.join(data["runs"].select("id", "planner"), left_on="runid", right_on="id")
        plot = (
            p9.ggplot(df, p9.aes(x="time", y="best cost", color="planner"))
            + p9.geom_point()
            + p9.geom_line()
        )
        plot.save(tmp_path / "progress.png", verbose=False)
        assert (tmp_path / "progress.png").stat().st_size > 1000
    else:
        assert progress.height == 0


def test_raw_and_simplified_side_by_side_log_scale_and_outliers(browser, pages, dbs):
    o = Opened(browser, pages["rrtstar"])
    n = o.redraws()
    o.after(lambda: o.page.select_option("#attribute", "solution_length"), n)
    assert o.page.evaluate("arena.views['plot-box'].scale('y').type") == "linear"
    legend = o.page.eval_on_selector_all(
        "#plot-box svg g.role-legend-label text", "els => els.map(e => e.textContent)"
    )
    assert legend == ["raw", "simplified"]
    boxes = o.page.evaluate("arena.boxes")
    q = (
        "SELECT r.solution_length, r.simplified_solution_length FROM runs r "
        "JOIN plannerConfigs p ON p.id = r.plannerid WHERE p.name = ? AND r.solved = 1"
    )
    for b in boxes:
        got = _sql(dbs["rrtstar"], q, b["planner"])
        values = [r[0] if b["key"] == "raw" else r[1] for r in got]
        assert b["n"] == len(values)
        assert b["median"] == pytest.approx(np.median(values), rel=1e-3)
        assert b["q1"] == pytest.approx(np.quantile(values, 0.25), rel=1e-3)
    n = o.redraws()
    o.after(lambda: o.page.uncheck("#simplified"), n)
    assert o.page.locator("#plot-box svg g.role-legend-label").count() == 0
    n = o.redraws()
    o.after(lambda: o.page.check("#logscale"), n)
    assert o.page.evaluate("arena.views['plot-box'].scale('y').type") == "log"
    n = o.redraws()
    o.after(lambda: o.page.check("#outliers"), n)
    assert o.errors() == []
    o.page.close()


def test_across_versions(browser, dbs, tmp_path):
    db = tmp_path / "versions.db"
    shutil.copy(dbs["reproduce"], db)
    con = sqlite3.connect(db)
    con.execute("UPDATE experiments SET version = 'ncrrt 0.10.0' WHERE bench = 'paper'")
    con.execute("UPDATE experiments SET version = 'ncrrt 0.9.1' WHERE bench != 'paper'")
    con.commit()
    con.close()
    o = Opened(browser, write_arena(db, tmp_path / "v.html", pictures=0))
    # the newest version is chosen first (0.10 after 0.9: compared as numbers)
    assert o.page.input_value("#version") == "ncrrt 0.10.0"
    n = o.redraws()
    o.after(lambda: o.page.click("#tabbtn-regression"), n)
    assert _labels(o.page, "plot-regression")[:2] == ["ncrrt 0.9.1", "ncrrt 0.10.0"]
    assert "holds 2 versions" in o.page.inner_text("#regression-note")
    assert o.errors() == []
    o.page.close()
