"""The paper's report: Tables 6-8 beside the paper's numbers, the findings and Figures
2-11, from the runs of the paper's four scenarios (scenario1..scenario4)."""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import db as D
from ..errors import InputError
from ..planners import PARAMETERS
from ..plot import draw, draw_map, pyplot, save_scenarios
from ..scenario import SHIPPED, load_scenario
from ..stats import bootstrap_mean, fisher_exact, otsu_threshold, wilson
from .replay import replay_run
from .writing import (
    Figure,
    _bench,
    _f,
    _html_figure,
    _html_page,
    _html_table,
    _md_table,
    _route_histograms,
    _slugs,
    anyangle_reference,
    arena_link_html,
    arena_link_md,
    draw_figures,
)

#: the planners of the paper's bench (`ncrrt.bench.PAPER_BENCH_PLANNERS`, which a test keeps
#: equal to this; the report does not import the bench harness)
PAPER_BENCH_PLANNERS = ("rrt-basic", "rrt-goal-bias", "rrt-goal-zoom", "ncrrt", "ncrrt-goal-bias")
ROUTES = D.ROUTES

#: SPEC section 6: the paper's Tables 6-8, scenarios 1-4.
PAPER = {
    "rrt-basic": {
        "length": [(749, 256), (669, 229), (1049, 57), (959, 44)],
        "short": [0.35, 0.79, 0.01, 0.00],
        "time": [0.620, 5.431, 6.832, 0.75],
    },
    "rrt-goal-bias": {
        "length": [(781, 220), (665, 209), (1026, 124), (956, 43)],
        "short": [0.24, 0.80, 0.09, 0.00],
        "time": [0.498, 3.910, 5.775, 0.58],
    },
    "rrt-goal-zoom": {
        "length": [(726, 222), (645, 204), (950, 172), (945, 54)],
        "short": [0.37, 0.84, 0.25, 0.01],
        "time": [0.539, 3.341, 4.304, 0.63],
    },
    "ncrrt": {
        "length": [(483, 247), (592, 95), (861, 213), (860, 187)],
        "short": [0.82, 0.97, 0.48, 0.25],
        "time": [0.985, 3.651, 8.321, 1.12],
    },
}
PAPER_NAMES = {
    "rrt-basic": "RRTBasic",
    "rrt-goal-bias": "RRTGoalBias",
    "rrt-goal-zoom": "RRTGoalZoom",
    "ncrrt": "NCRRT",
}


@dataclass
class Cell:
    """Everything the report says about one (scenario, planner)."""

    scenario: str
    planner: str
    runs: int
    solved: int
    lengths: np.ndarray
    routes: list[str]
    times: np.ndarray
    iterations: np.ndarray
    checks: np.ndarray
    stats: dict[str, Any] = field(default_factory=dict)


def load(
    db: str | Path, name: str | None = None, scenarios: Sequence[str] | None = None
) -> tuple[str, dict[tuple[str, str], Cell]]:
    """The runs of bench `name` (the only one when None), grouped by scenario and planner;
    only those of `scenarios` when given."""
    path = Path(db)
    con = D.open_for_reading(path)
    try:
        name, mine = _bench(con, path, name)
        if scenarios is not None:
            mine = [e for e in mine if e["scenario"] in scenarios]
        cells: dict[tuple[str, str], Cell] = {}
        for e in mine:
            sc = e["scenario"]
            by: dict[str, list] = {}
            for row in D.report_rows(con, e["id"]):
                by.setdefault(row[0], []).append(row)
            for planner, rs in by.items():
                solved = [r for r in rs if r[1]]
                cells[(sc, planner)] = Cell(
                    scenario=sc,
                    planner=planner,
                    runs=len(rs),
                    solved=len(solved),
                    lengths=np.array([r[2] for r in solved], dtype=float),
                    routes=[ROUTES[r[3]] for r in solved],
                    times=np.array([r[4] for r in rs], dtype=float),
                    iterations=np.array([r[5] for r in rs], dtype=float),
                    checks=np.array([r[6] for r in rs], dtype=float),
                )
    finally:
        con.close()
    for c in cells.values():
        _statistics(c)
    # the paper's reading: a length threshold off each scenario's pooled histogram
    for sc in {k[0] for k in cells}:
        group = [c for k, c in cells.items() if k[0] == sc]
        pooled = np.concatenate([c.lengths for c in group])
        edges = np.histogram_bin_edges(pooled, bins=30) if len(pooled) else np.linspace(0, 1, 31)
        t = otsu_threshold(pooled, edges)
        for c in group:
            c.stats["length_threshold"] = t
            k = int(np.sum(c.lengths <= t))
            c.stats["short_by_length"] = k / len(c.lengths) if len(c.lengths) else math.nan
    for (sc, pl), c in cells.items():
        base = cells.get((sc, "rrt-basic"))
        if base is not None and pl != "rrt-basic":
            k1, n1 = c.stats["short_k"], c.stats["short_n"]
            k0, n0 = base.stats["short_k"], base.stats["short_n"]
            c.stats["fisher_p"] = fisher_exact(k1, n1 - k1, k0, n0 - k0)
    return name, cells


def _statistics(c: Cell) -> None:
    s = c.stats
    s["success_rate"] = c.solved / c.runs if c.runs else math.nan
    s["success_ci"] = wilson(c.solved, c.runs)
    s["length_mean"] = float(c.lengths.mean()) if len(c.lengths) else math.nan
    s["length_sd"] = float(c.lengths.std(ddof=1)) if len(c.lengths) > 1 else math.nan
    s["length_ci"] = bootstrap_mean(c.lengths)
    s["short_k"] = sum(r == "short" for r in c.routes)
    s["short_n"] = len(c.routes)
    s["short"] = s["short_k"] / s["short_n"] if s["short_n"] else math.nan
    s["short_ci"] = wilson(s["short_k"], s["short_n"])
    s["time_mean"] = float(c.times.mean()) if len(c.times) else math.nan
    s["time_ci"] = bootstrap_mean(c.times)
    s["median_iterations"] = float(np.median(c.iterations)) if len(c.iterations) else math.nan
    s["median_checks"] = float(np.median(c.checks)) if len(c.checks) else math.nan


def _paper(planner: str, scenario: str, what: str):
    if planner not in PAPER or scenario not in SHIPPED:
        return None
    return PAPER[planner][what][SHIPPED.index(scenario)]


def tables(cells, scenarios, planners) -> dict[str, list[list[str]]]:
    """The report's tables as rows of strings (header first); Table 6 ends with the
    reference lengths of each scenario (`reference_row`)."""
    head = ["planner", *scenarios]
    t6, t7, t8, ext, fis = [head], [head], [head], [head], [head]
    for p in planners:
        r6, r7, r8, rx, rf = [p], [p], [p], [p], [p]
        for sc in scenarios:
            c = cells.get((sc, p))
            if c is None:
                for r in (r6, r7, r8, rx, rf):
                    r.append("no runs")
                continue
            s = c.stats
            pl, ps, pt = (_paper(p, sc, w) for w in ("length", "short", "time"))
            r6.append(
                f"{_f(s['length_mean'])} ± {_f(s['length_sd'])} "
                f"[{_f(s['length_ci'][0])}, {_f(s['length_ci'][1])}] n={len(c.lengths)}"
                + (f"; paper {pl[0]} ± {pl[1]}" if pl else "")
            )
            r7.append(
                f"{_f(s['short'], 2)} [{_f(s['short_ci'][0], 2)}, "
                f"{_f(s['short_ci'][1], 2)}] n={s['short_n']}"
                f"; by length (<= {_f(s['length_threshold'])}) "
                f"{_f(s['short_by_length'], 2)}" + (f"; paper {ps:.2f}" if ps is not None else "")
            )
            r8.append(
                f"{_f(s['time_mean'] * 1e3, 2)} ms [{_f(s['time_ci'][0] * 1e3, 2)}, "
                f"{_f(s['time_ci'][1] * 1e3, 2)}] n={c.runs}"
                + (f"; paper {pt} s" if pt is not None else "")
            )
            rx.append(
                f"success {_f(s['success_rate'], 2)}, median iterations "
                f"{_f(s['median_iterations'])}, median checks {_f(s['median_checks'])}"
            )
            pv = s.get("fisher_p")
            rf.append("-" if pv is None else f"p = {pv:.3g}")
        t6.append(r6)
        t7.append(r7)
        t8.append(r8)
        ext.append(rx)
        fis.append(rf)
    t6.append(reference_row(scenarios))
    return {"table6": t6, "table7": t7, "table8": t8, "runs": ext, "fisher": fis}


#: The label of Table 6's last row: the reference lengths, not a planner's.
REFERENCE_LABEL = "reference lengths (not a planner)"


def reference_row(scenarios) -> list[str]:
    """Table 6's last row, `REFERENCE_LABEL`: per scenario its any-angle reference length
    (Lazy Theta*'s path from start to goal, `anyangle_reference`) and the scenario's own
    short- and long-route reference lengths."""
    row = [REFERENCE_LABEL]
    for sc in scenarios:
        aa = anyangle_reference(sc)
        parts = [f"any-angle (Lazy Theta*) {_f(aa)}"]
        try:
            s = load_scenario(sc)
        except InputError:
            s = None
        if s is not None and s.short_route_length is not None:
            parts.append(f"short route {_f(s.short_route_length)}")
        if s is not None and s.long_route_length is not None:
            parts.append(f"long route {_f(s.long_route_length)}")
        row.append("; ".join(parts))
    return row


def findings(cells, scenarios) -> list[str]:
    """Plain-words comparison with the paper's claims, computed from the data."""
    out = []
    have = [sc for sc in scenarios if (sc, "ncrrt") in cells and (sc, "rrt-basic") in cells]
    if not have:
        return [
            "The database lacks ncrrt or rrt-basic runs, so the paper's central claim "
            "(NCRRT finds the short route more often than RRTBasic) cannot be checked."
        ]
    more = [
        sc
        for sc in have
        if cells[(sc, "ncrrt")].stats["short"] > cells[(sc, "rrt-basic")].stats["short"]
    ]
    sig = [sc for sc in more if cells[(sc, "ncrrt")].stats.get("fisher_p", 1.0) < 0.05]
    out.append(
        f"NCRRT took the short route more often than RRTBasic on {len(more)} of {len(have)} "
        f"scenarios, significantly (Fisher's exact test, p < 0.05) on {len(sig)}"
        + (f" ({', '.join(sig)})" if sig else "")
        + ". The paper reports a higher fraction on all four (Table 7)."
    )
    shorter = [
        sc
        for sc in have
        if cells[(sc, "ncrrt")].stats["length_mean"] < cells[(sc, "rrt-basic")].stats["length_mean"]
    ]
    out.append(
        f"NCRRT's mean path length was below RRTBasic's on {len(shorter)} of {len(have)} "
        f"scenarios; the paper reports it below on all four (Table 6)."
    )
    ratios = [
        cells[(sc, "ncrrt")].stats["time_mean"] / cells[(sc, "rrt-basic")].stats["time_mean"]
        for sc in have
    ]
    paper_ratios = [
        PAPER["ncrrt"]["time"][SHIPPED.index(sc)] / PAPER["rrt-basic"]["time"][SHIPPED.index(sc)]
        for sc in have
        if sc in SHIPPED
    ]
    out.append(
        "NCRRT's mean planning time was "
        + ", ".join(f"{r:.2f}x" for r in ratios)
        + " RRTBasic's ("
        + ", ".join(have)
        + ")"
        + (f"; in the paper {', '.join(f'{r:.2f}x' for r in paper_ratios)}" if paper_ratios else "")
        + ". Absolute times are not comparable: the paper's were seconds per run in an "
        "interpreted implementation."
    )
    return out


def missing(cells, scenarios, planners) -> list[str]:
    out = []
    for sc in SHIPPED:
        if sc not in scenarios:
            out.append(f"scenario {sc} has no runs in this database")
    for p in PAPER_BENCH_PLANNERS:
        if p not in planners:
            out.append(f"planner {p} has no runs in this database")
    for sc in scenarios:
        for p in planners:
            if (sc, p) not in cells:
                out.append(f"no runs of {p} on {sc}")
    return out


# ---------------------------------------------------------------- figures
def histogram_edges(cells, scenario, planners, bins: int = 30) -> np.ndarray:
    """Common bin edges for every planner's histogram of one scenario."""
    allv = np.concatenate(
        [cells[(scenario, p)].lengths for p in planners if (scenario, p) in cells] or [np.zeros(0)]
    )
    if len(allv) == 0:
        return np.linspace(0, 1, bins + 1)
    return np.histogram_bin_edges(allv, bins=bins)


def figure_histograms(cells, scenario, planners, path: Path) -> np.ndarray:
    """Figures 8-11: each planner's path lengths on one scenario, 30 bins common to every
    planner, stacked by route; returns the bin edges."""
    edges = histogram_edges(cells, scenario, planners)
    series = {}
    for p in planners:
        c = cells.get((scenario, p))
        series[p] = (c.lengths, list(c.routes)) if c is not None else (np.zeros(0), [])
    _route_histograms(
        series, edges, f"{scenario}: path lengths, 30 common bins", "path length (px)", path
    )
    return edges


def figure_trees(db: Path, bench_name: str, scenario: str, planners, path: Path) -> None:
    """Figures 2-4 and 6: each planner's tree on one scenario, replayed from trial 0."""
    plt = pyplot()
    con = D.open_for_reading(db)
    try:
        exp = [e for e in D.experiments(con) if e["name"] == f"{bench_name}/{scenario}"]
        ids = {}
        for p in planners:
            rid = D.first_run(con, exp[0]["id"], p) if exp else None
            if rid is not None:
                ids[p] = rid
    finally:
        con.close()
    fig, axes = plt.subplots(
        1, max(len(ids), 1), figsize=(3.3 * max(len(ids), 1), 3.6), dpi=100, squeeze=False
    )
    for ax, (p, rid) in zip(axes[0], ids.items(), strict=False):
        sc, result = replay_run(db, rid)
        draw(sc.map, result, ax, title=f"{p} (stored run {rid})")
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def cluster_settings(db: str | Path, bench_name: str) -> dict[str, Any]:
    """Radius, sigma and cluster size the bench's NCRRT ran with (from the stored planner
    settings: ``ncrrt`` first, else another planner that runs the cluster test, else the
    defaults), and which planner they came from."""
    con = D.open_for_reading(db)
    try:
        ids = [e["id"] for e in D.experiments(con) if e["bench"] == bench_name]
        stored = D.planner_settings(con, ids)
    finally:
        con.close()
    keys = ("radius", "sigma", "cluster_size")
    order = ["ncrrt", *sorted(p for p in stored if p != "ncrrt")]
    for p in order:
        s = stored.get(p, {})
        if all(k in s for k in keys):
            return {**{k: s[k] for k in keys}, "planner": p}
    return {**{k: PARAMETERS[k].default for k in keys}, "planner": None}


def figure_cluster(
    path: Path, scenario: str = "scenario1", radius: float = 20.0, sigma: float = 0.4, n: int = 20
) -> None:
    """Figure 5: the cluster test around a point inside a channel."""
    from .. import _kernels as K

    plt = pyplot()
    sc = load_scenario(scenario)
    x0, y0, x1, y1 = sc.channels[0]
    centre = np.array([0.5 * (x0 + x1), 0.5 * (y0 + y1)])  # inside the channel
    sub = np.zeros(1, dtype=np.uint64)
    pts = np.empty((n, 2))
    for seed in range(1, 1000):  # the first cluster (by sub-stream seed) that says narrow
        sub[0] = np.uint64(seed)
        for i in range(n):
            K.ball_point(sub, centre, radius, pts[i])
        free = sc.map.is_free(pts)
        frac = 1 - free.mean()
        if frac > sigma:
            break
    fig, ax = plt.subplots(figsize=(4.2, 4.2), dpi=110)
    lo = centre - 2 * radius
    draw_map(ax, sc.map)
    ax.add_patch(plt.Circle(centre, radius, fill=False, color="tab:blue"))
    ax.plot(*pts[free].T, "o", color="tab:green", markersize=5, label="free")
    ax.plot(*pts[~free].T, "o", color="gold", markeredgecolor="k", markersize=5, label="infeasible")
    ax.plot(*centre, "o", color="tab:red", markersize=6, label="candidate")
    ax.set_xlim(lo[0], lo[0] + 4 * radius)
    ax.set_ylim(lo[1] + 4 * radius, lo[1])
    verdict = "narrow" if frac > sigma else "not narrow"
    ax.set_title(
        f"cluster of {n}: {frac:.0%} infeasible > sigma {sigma:.0%}? {verdict}", fontsize=8
    )
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


TABLE_TITLES = {
    "table6": "Table 6: path length, mean ± sd [95% bootstrap interval of the mean], n paths; "
    "the last row the reference lengths: the any-angle one (Lazy Theta*'s path, "
    "ncrrt.gridsearch) and the scenario's short- and long-route references",
    "table7": "Table 7: fraction of paths taking the short route [95% Wilson interval], "
    "n paths; beside it the paper's reading, by a length threshold read off the "
    "scenario's pooled 30-bin histogram (Otsu's method)",
    "table8": "Table 8: mean planning time [95% bootstrap interval], n runs",
    "runs": "Runs: success rate, median iterations, median collision checks per run",
    "fisher": "Fisher's exact test: short-route fraction against rrt-basic, per scenario",
}


def paper_figures(db: Path, bench_name: str, cells, scenarios, planners) -> list[Figure]:
    """The paper's report's figures, in the order they appear: Figure 7 (the scenarios),
    Figures 8-11 (each scenario's path-length histograms), Figures 2-4 and 6 (each
    planner's tree, replayed) and Figure 5 (the cluster test, with the bench's
    settings)."""
    figures = [
        Figure(
            "Figure 7: the scenarios, with start (blue), goal (yellow) and channel regions (red)",
            "fig7_scenarios.png",
            lambda path: save_scenarios([load_scenario(s) for s in scenarios], path),
        )
    ]
    for i, (sc, slug) in enumerate(zip(scenarios, _slugs(scenarios), strict=True)):
        figures.append(
            Figure(
                f"Figure {8 + i}: path-length histograms on {sc}",
                f"fig{8 + i}_hist_{slug}.png",
                lambda path, sc=sc: figure_histograms(cells, sc, planners, path),
            )
        )
    if scenarios:
        figures.append(
            Figure(
                f"Figures 2-4 and 6: each planner's tree on {scenarios[0]}, "
                "replayed from its first stored trial",
                "fig2_4_6_trees.png",
                lambda path: figure_trees(db, bench_name, scenarios[0], planners, path),
            )
        )
    cl = cluster_settings(db, bench_name)
    figures.append(
        Figure(
            "Figure 5: the cluster test around one point at a channel's mouth "
            f"(radius {cl['radius']:g}, sigma {cl['sigma']:g}, cluster of {cl['cluster_size']}"
            + (f", as {cl['planner']} ran in this bench)" if cl["planner"] else ", defaults)"),
            "fig5_cluster.png",
            lambda path: figure_cluster(
                path, radius=cl["radius"], sigma=cl["sigma"], n=cl["cluster_size"]
            ),
        )
    )
    return figures


def _write(work, db, bench_name, cells, scenarios, planners, figures, log, extra=None) -> None:
    """Draw `figures` (`paper_figures`) and write report.md and report.html into folder
    `work`; `extra` (markdown lines, HTML parts) is the generic section of a mixed bench's
    other scenarios, appended at the end."""
    log(f"report: {sum(c.runs for c in cells.values())} runs of bench {bench_name!r}")
    draw_figures(work, figures, log)

    tabs = tables(cells, scenarios, planners)
    words = findings(cells, scenarios)
    gaps = missing(cells, scenarios, planners)
    md = [
        f"# NCRRT reproduction report: bench `{bench_name}`",
        "",
        f"Database `{db}`; {sum(c.runs for c in cells.values())} runs. Path statistics are "
        "over successful runs; times over all runs. A path takes the short route when it "
        "passes through every channel region of its scenario (SPEC section 5).",
        "",
        arena_link_md(),
        "",
        "## Findings",
        "",
        *[f"- {w}" for w in words],
        "",
    ]
    if gaps:
        md += ["## Missing from this database", "", *[f"- {g}" for g in gaps], ""]
    for key in ("table6", "table7", "table8", "runs", "fisher"):
        md += [f"## {TABLE_TITLES[key]}", "", _md_table(tabs[key]), ""]
    md += ["## Figures", ""]
    md += [f"### {f.title}\n\n![{f.title}]({f.file})\n" for f in figures]
    other = (
        "## Other scenarios: the generic report\n\nThis bench also holds scenarios other "
        "than the paper's four; the tables and figures above cover the paper's scenarios "
        "only, the generic report's below the rest."
    )
    if extra is not None:
        md += [other, "", *extra[0]]
    (work / "report.md").write_text("\n".join(md))

    parts = [
        f"<h1>NCRRT reproduction report: bench {html.escape(bench_name)}</h1>",
        arena_link_html(),
        "<h2>Findings</h2><ul>" + "".join(f"<li>{html.escape(w)}</li>" for w in words) + "</ul>",
    ]
    if gaps:
        parts.append(
            "<h2>Missing from this database</h2><ul>"
            + "".join(f"<li>{html.escape(g)}</li>" for g in gaps)
            + "</ul>"
        )
    for key in ("table6", "table7", "table8", "runs", "fisher"):
        parts.append(f"<h2>{html.escape(TABLE_TITLES[key])}</h2>{_html_table(tabs[key])}")
    parts.append("<h2>Figures</h2>")
    parts += [_html_figure(work, f.title, f.file) for f in figures]
    if extra is not None:
        head, text = other.split("\n\n", 1)
        parts += [f"<h2>{html.escape(head[3:])}</h2><p>{html.escape(text)}</p>", *extra[1]]
    (work / "report.html").write_text(_html_page("NCRRT report", parts))
