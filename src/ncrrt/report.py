"""The paper's tables and figures from a results database, beside the paper's numbers.

`write_report(db, out)` writes report.md, a self-contained report.html (figures embedded)
and the PNG figures. Every number is computed from the database; the sentences that
compare our results with the paper's claims are computed too.
"""

from __future__ import annotations

import base64
import html
import json
import math
import sqlite3
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .bench import DEFAULT_PLANNERS, ROUTES
from .errors import InputError
from .plot import draw, draw_map, pyplot, save_scenarios
from .scenario import SHIPPED, load_scenario
from .stats import bootstrap_mean, fisher_exact, otsu_threshold, wilson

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


def load(db: str | Path, name: str | None = None) -> tuple[str, dict[tuple[str, str], Cell]]:
    """The runs of bench `name` (the only one when None), grouped by scenario and planner."""
    path = Path(db)
    if not path.exists():
        raise InputError(f"database not found: {path}")
    con = sqlite3.connect(path)
    try:
        exps = con.execute("SELECT id, name, setup FROM experiments").fetchall()
        benches = sorted({json.loads(s).get("bench", n.split("/")[0]) for _, n, s in exps})
        if not benches:
            raise InputError(f"{path} holds no experiments")
        if name is None:
            if len(benches) > 1:
                raise InputError(
                    f"{path} holds several benches ({', '.join(benches)}); choose one with --name"
                )
            name = benches[0]
        elif name not in benches:
            raise InputError(f"{path} has no bench named {name!r}; it has {', '.join(benches)}")
        cells: dict[tuple[str, str], Cell] = {}
        for eid, _, setup in exps:
            meta = json.loads(setup)
            if meta.get("bench") != name:
                continue
            sc = meta["scenario"]
            q = con.execute(
                "SELECT p.name, r.solved, r.solution_length, r.route, r.time, "
                "r.iterations, r.collision_checks FROM runs r "
                "JOIN plannerConfigs p ON p.id = r.plannerid WHERE r.experimentid = ? "
                "ORDER BY r.trial",
                (eid,),
            ).fetchall()
            by: dict[str, list] = {}
            for row in q:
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
    except sqlite3.DatabaseError as e:
        raise InputError(f"{path} is not an ncrrt results database: {e}") from None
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


# ---------------------------------------------------------------- text
def _f(x: float, digits: int = 0) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def _paper(planner: str, scenario: str, what: str):
    if planner not in PAPER or scenario not in SHIPPED:
        return None
    return PAPER[planner][what][SHIPPED.index(scenario)]


def tables(cells, scenarios, planners) -> dict[str, list[list[str]]]:
    """The report's tables as rows of strings (header first)."""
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
    return {"table6": t6, "table7": t7, "table8": t8, "runs": ext, "fisher": fis}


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
    for p in DEFAULT_PLANNERS:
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
    plt = pyplot()
    edges = histogram_edges(cells, scenario, planners)
    fig, axes = plt.subplots(
        len(planners),
        1,
        figsize=(6, 1.6 * len(planners) + 0.6),
        dpi=100,
        sharex=True,
        squeeze=False,
    )
    for ax, p in zip(axes[:, 0], planners, strict=True):
        c = cells.get((scenario, p))
        if c is not None and len(c.lengths):
            short = c.lengths[np.array(c.routes) == "short"]
            long = c.lengths[np.array(c.routes) != "short"]
            ax.hist(
                [short, long],
                bins=edges,
                stacked=True,
                color=["tab:green", "tab:gray"],
                label=["short route", "long route"],
            )
        ax.set_ylabel(p, fontsize=8)
    axes[0, 0].legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("path length (px)")
    fig.suptitle(f"{scenario}: path lengths, 30 common bins", fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return edges


def figure_trees(db: Path, bench_name: str, scenario: str, planners, path: Path) -> None:
    """Figures 2-4 and 6: each planner's tree on one scenario, replayed from trial 0."""
    from .bench import replay

    plt = pyplot()
    con = sqlite3.connect(db)
    ids = {}
    for p in planners:
        row = con.execute(
            "SELECT r.id FROM runs r JOIN experiments e ON e.id = r.experimentid "
            "JOIN plannerConfigs c ON c.id = r.plannerid WHERE e.name = ? AND c.name = ? "
            "ORDER BY r.trial LIMIT 1",
            (f"{bench_name}/{scenario}", p),
        ).fetchone()
        if row:
            ids[p] = row[0]
    con.close()
    fig, axes = plt.subplots(
        1, max(len(ids), 1), figsize=(3.3 * max(len(ids), 1), 3.6), dpi=100, squeeze=False
    )
    for ax, (p, rid) in zip(axes[0], ids.items(), strict=False):
        sc, result, _ = replay(db, rid)
        draw(sc.map, result, ax, title=f"{p} (stored run {rid})")
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def figure_cluster(
    path: Path, scenario: str = "scenario1", radius: float = 20.0, sigma: float = 0.4, n: int = 20
) -> None:
    """Figure 5: the cluster test around a point inside a channel."""
    from . import _kernels as K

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


# ---------------------------------------------------------------- writing
def _md_table(rows) -> str:
    head, *body = rows
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    lines += ["| " + " | ".join(r) + " |" for r in body]
    return "\n".join(lines)


def _html_table(rows) -> str:
    head, *body = rows
    h = "".join(f"<th>{html.escape(c)}</th>" for c in head)
    b = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in body)
    return f"<table><thead><tr>{h}</tr></thead><tbody>{b}</tbody></table>"


TABLE_TITLES = {
    "table6": "Table 6: path length, mean ± sd [95% bootstrap interval of the mean], n paths",
    "table7": "Table 7: fraction of paths taking the short route [95% Wilson interval], "
    "n paths; beside it the paper's reading, by a length threshold read off the "
    "scenario's pooled 30-bin histogram (Otsu's method)",
    "table8": "Table 8: mean planning time [95% bootstrap interval], n runs",
    "runs": "Runs: success rate, median iterations, median collision checks per run",
    "fisher": "Fisher's exact test: short-route fraction against rrt-basic, per scenario",
}


def write_report(
    db: str | Path, out: str | Path, *, name: str | None = None, force: bool = False, log=None
) -> Path:
    """Write report.md, report.html and the figures into folder `out`; returns it."""
    db = Path(db)
    out = Path(out)
    log = log or (lambda msg: print(msg, file=sys.stderr) if sys.stderr.isatty() else None)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} exists and is not a folder")
    bench_name, cells = load(db, name)
    scenarios = [s for s in SHIPPED if any(k[0] == s for k in cells)]
    scenarios += sorted({k[0] for k in cells} - set(scenarios))
    names = [
        "report.md",
        "report.html",
        "fig7_scenarios.png",
        "fig2_4_6_trees.png",
        "fig5_cluster.png",
    ] + [f"fig{8 + i}_hist_{sc}.png" for i, sc in enumerate(scenarios)]
    there = [n for n in names if (out / n).exists()]
    if there and not force:
        what = "a report" if "report.md" in there else ", ".join(there)
        raise InputError(f"{out} already holds {what}; pass --force to overwrite it")
    planners = [p for p in DEFAULT_PLANNERS if any(k[1] == p for k in cells)]
    planners += sorted({k[1] for k in cells} - set(planners))
    out.mkdir(parents=True, exist_ok=True)
    log(f"report: {sum(c.runs for c in cells.values())} runs of bench {bench_name!r}")

    figures: list[tuple[str, str]] = []

    log("report: drawing Figure 7 (scenarios)")
    save_scenarios([load_scenario(s) for s in scenarios], out / "fig7_scenarios.png")
    figures.append(
        (
            "Figure 7: the scenarios, with start (blue), goal (yellow) and channel regions (red)",
            "fig7_scenarios.png",
        )
    )
    for i, sc in enumerate(scenarios):
        log(f"report: drawing the histograms of {sc}")
        fname = names[5 + i]
        figure_histograms(cells, sc, planners, out / fname)
        figures.append((f"Figure {8 + i}: path-length histograms on {sc}", fname))
    if scenarios:
        log("report: replaying stored seeds for Figures 2-4 and 6")
        figure_trees(db, bench_name, scenarios[0], planners, out / "fig2_4_6_trees.png")
        figures.append(
            (
                f"Figures 2-4 and 6: each planner's tree on {scenarios[0]}, "
                "replayed from its first stored trial",
                "fig2_4_6_trees.png",
            )
        )
    figure_cluster(out / "fig5_cluster.png")
    figures.append(
        ("Figure 5: the cluster test around one point at a channel's mouth", "fig5_cluster.png")
    )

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
    md += [f"### {title}\n\n![{title}]({fname})\n" for title, fname in figures]
    (out / "report.md").write_text("\n".join(md))

    parts = [
        f"<h1>NCRRT reproduction report: bench {html.escape(bench_name)}</h1>",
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
    for title, fname in figures:
        data = base64.b64encode((out / fname).read_bytes()).decode()
        parts.append(
            f'<figure><img alt="{html.escape(title)}" '
            f'src="data:image/png;base64,{data}"><figcaption>{html.escape(title)}'
            "</figcaption></figure>"
        )
    style = (
        "body{font-family:sans-serif;max-width:1100px;margin:2em auto}"
        "table{border-collapse:collapse;font-size:12px}td,th{border:1px solid #ccc;"
        "padding:3px 6px}img{max-width:100%}"
    )
    (out / "report.html").write_text(
        '<!DOCTYPE html><html><head><meta charset="utf-8"><title>NCRRT report</title>'
        f"<style>{style}</style></head><body>" + "".join(parts) + "</body></html>"
    )
    log(f"report: wrote {out / 'report.md'} and {out / 'report.html'}")
    return out


__all__ = ["PAPER", "load", "tables", "write_report"]
