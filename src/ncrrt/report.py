"""The paper's tables and figures from a results database, beside the paper's numbers;
or, for any other bench, a generic report.

`write_report(db, out)` writes report.md, a self-contained report.html (figures embedded)
and the PNG figures. Every number is computed from the database; the sentences that
compare our results with the paper's claims are computed too.

Which report is chosen by what the bench holds, experiment by experiment:

- the paper's four shipped scenarios (scenario1..scenario4) get the paper's layout:
  Tables 6-8 beside the paper's numbers, findings, Figures 2-9 (`load`, `tables`);
- every other experiment gets the generic report (`load_generic`, `generic_tables`):
  a bench over queries (``ncrrt bench --scen``, ``--random-queries``, a scenario JSON
  with queries): per map and planner the success rate (95% Wilson interval), path
  length over the optimum (median and quartiles, 5% and 95% quantiles), time (median)
  and clearance where stored, a table and a plot of length over the optimum by bucket;
  a scenario with one start and goal (the C-space scenarios arm-slot-2, arm-slot-4,
  arm-gap-7, piano-door, or a user's scenario JSON): per scenario and planner the
  runs, success (95% Wilson interval), the fraction of solved runs that took the short
  (narrow) route (95% Wilson interval) where the scenario classifies routes, path
  length median and quartiles (and over the scenario's short-route reference length
  where it gives one), median time; a bar chart of success and short-route fraction
  and each scenario's path-length histograms, stacked by route.

A bench of only paper scenarios gets the paper's report, a bench without them the
generic one, and a mixed bench the paper's report over the paper's scenarios followed by
the generic report's section over the rest.
"""

from __future__ import annotations

import base64
import html
import math
import os
import re
import shutil
import sys
import tempfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import db as D
from .bench import DEFAULT_PLANNERS, ROUTES
from .errors import EnvironmentProblem, InputError
from .maps import GridMap
from .planners import PARAMETERS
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


def _bench(con, path: Path, name: str | None) -> tuple[str, list[dict[str, Any]]]:
    """The bench to report (`name`, or the only one) and its experiments; an InputError
    when there is none, several and no name, or no runs."""
    exps = D.experiments(con)
    benches = sorted({e["bench"] for e in exps})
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
    mine = [e for e in exps if e["bench"] == name]
    if D.count_runs(con, [e["id"] for e in mine]) == 0:
        raise InputError(
            f"bench {name!r} in {path} holds no runs yet (was it stopped early?); "
            "run `ncrrt bench` again to add them"
        )
    return name, mine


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


def _route_histograms(
    series: dict[str, tuple[np.ndarray, list[str]]],
    edges: np.ndarray,
    title: str,
    xlabel: str,
    path: Path,
    reference: float | None = None,
) -> None:
    """One panel per planner (`series`: planner -> (path lengths, their routes "short",
    "long" or "none")), histograms on `edges` stacked by route; a dotted line at the
    `reference` length when given."""
    plt = pyplot()
    fig, axes = plt.subplots(
        len(series),
        1,
        figsize=(6, 1.6 * len(series) + 0.6),
        dpi=100,
        sharex=True,
        squeeze=False,
    )
    unclassified = any(r not in ("short", "long") for _, rs in series.values() for r in rs)
    for ax, (p, (lengths, routes)) in zip(axes[:, 0], series.items(), strict=True):
        if len(lengths):
            r = np.array(routes)
            parts = [lengths[r == "short"], lengths[r == "long"]]
            colours, labels = ["tab:green", "tab:gray"], ["short route", "long route"]
            if unclassified:
                parts.append(lengths[(r != "short") & (r != "long")])
                colours.append("tab:blue")
                labels.append("no route classification")
            ax.hist(parts, bins=edges, stacked=True, color=colours, label=labels)
        if reference is not None:
            ax.axvline(reference, color="k", lw=0.8, ls=":")
        ax.set_ylabel(p, fontsize=8)
    for ax in axes[:, 0]:  # the legend on the first panel that has bars
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="upper right")
            break
    axes[-1, 0].set_xlabel(xlabel)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def figure_trees(db: Path, bench_name: str, scenario: str, planners, path: Path) -> None:
    """Figures 2-4 and 6: each planner's tree on one scenario, replayed from trial 0."""
    from .bench import replay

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
        sc, result, _ = replay(db, rid)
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
    """Write report.md, report.html and the figures into folder `out`; returns it.

    The report is written into a temporary folder beside `out` and moved into place when
    complete, so a failure leaves nothing behind. Files of `out` that the report does not
    write are left alone; the ones it writes are refused unless `force`.
    """
    db = Path(db)
    out = Path(out)
    log = log or (lambda msg: print(msg, file=sys.stderr) if sys.stderr.isatty() else None)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} exists and is not a folder")
    generic = load_generic(db, name)  # the experiments outside the paper's scenarios
    bench_name, cells = load(db, name, scenarios=SHIPPED)
    gfigures: list[tuple[str, str, Callable[[Path], None]]] = []
    if generic is not None:
        bench_name, gcells, maps = generic
        gfigures = _generic_figures(gcells, maps)
    if not cells:  # no paper scenario: the generic report alone
        assert generic is not None  # _bench: the bench holds runs
        names = ["report.md", "report.html", *(f for f, _, _ in gfigures)]

        def draw(work: Path) -> None:
            _write_generic(work, db, bench_name, gcells, maps, gfigures, log)

        return _write_into(out, names, force, draw, log)
    scenarios = [s for s in SHIPPED if any(k[0] == s for k in cells)]
    names = [
        "report.md",
        "report.html",
        "fig7_scenarios.png",
        "fig2_4_6_trees.png",
        "fig5_cluster.png",
    ] + [f"fig{8 + i}_hist_{slug}.png" for i, slug in enumerate(_slugs(scenarios))]
    names += [f for f, _, _ in gfigures]
    planners = [p for p in DEFAULT_PLANNERS if any(k[1] == p for k in cells)]
    planners += sorted({k[1] for k in cells} - set(planners))

    def draw(work: Path) -> None:
        extra = None
        if generic is not None:  # a mixed bench: the generic section for the rest
            extra = _generic_sections(work, db, gcells, maps, gfigures, log)
        _write(work, db, bench_name, cells, scenarios, planners, names, log, extra)

    return _write_into(out, names, force, draw, log)


def _write_into(out: Path, names: list[str], force: bool, draw, log) -> Path:
    """Run `draw(work)` on a temporary folder beside `out`, then move files `names` into
    `out`; on any failure nothing is left behind. Refuses to overwrite unless `force`."""
    there = [n for n in names if (out / n).exists()]
    if there and not force:
        what = "a report" if "report.md" in there else ", ".join(there)
        raise InputError(f"{out} already holds {what}; pass --force to overwrite it")
    parent = out.parent if str(out.parent) else Path(".")
    made = [d for d in (parent, *parent.parents) if not d.exists()]  # folders we create
    try:
        parent.mkdir(parents=True, exist_ok=True)
        work = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=parent))
        mask = os.umask(0)
        os.umask(mask)
        work.chmod(0o777 & ~mask)  # the permissions a plain mkdir would give
    except OSError as e:
        _remove_empty(made)
        raise EnvironmentProblem(f"cannot write report into {out}: {e.strerror or e}") from None
    try:
        draw(work)
        _move_into_place(work, out, names)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        _remove_empty(made)
        raise
    log(f"report: wrote {out / 'report.md'} and {out / 'report.html'}")
    return out


def _slugs(scenarios: list[str]) -> list[str]:
    """A safe, distinct file-name part for each scenario: its name, or a user file's stem,
    reduced to letters, digits, ``-`` and ``_``."""
    out: list[str] = []
    for sc in scenarios:
        base = re.sub(r"[^A-Za-z0-9_-]+", "_", Path(sc).stem if sc not in SHIPPED else sc)
        base = base.strip("_") or "scenario"
        slug, k = base, 1
        while slug in out:
            k += 1
            slug = f"{base}-{k}"
        out.append(slug)
    return out


def _remove_empty(folders: list[Path]) -> None:
    for d in folders:  # innermost first; a folder that holds anything stays
        try:
            d.rmdir()
        except OSError:
            return


def _move_into_place(work: Path, out: Path, names: list[str]) -> None:
    """Move the finished report from `work` to `out`: a rename when `out` does not exist,
    else file by file (each an atomic replace), then remove `work`."""
    if not out.exists():
        try:
            os.rename(work, out)
            return
        except OSError:
            out.mkdir(parents=True, exist_ok=True)  # lost a race, or another file system
    for n in names:
        os.replace(work / n, out / n)
    work.rmdir()


def _write(work, db, bench_name, cells, scenarios, planners, names, log, extra=None) -> None:
    """Draw every figure and write report.md and report.html into folder `work`; `extra`
    (markdown lines, HTML parts) is the generic section of a mixed bench's other
    scenarios, appended at the end."""
    log(f"report: {sum(c.runs for c in cells.values())} runs of bench {bench_name!r}")

    figures: list[tuple[str, str]] = []

    log("report: drawing Figure 7 (scenarios)")
    save_scenarios([load_scenario(s) for s in scenarios], work / "fig7_scenarios.png")
    figures.append(
        (
            "Figure 7: the scenarios, with start (blue), goal (yellow) and channel regions (red)",
            "fig7_scenarios.png",
        )
    )
    for i, sc in enumerate(scenarios):
        log(f"report: drawing the histograms of {sc}")
        fname = names[5 + i]
        figure_histograms(cells, sc, planners, work / fname)
        figures.append((f"Figure {8 + i}: path-length histograms on {sc}", fname))
    if scenarios:
        log("report: replaying stored seeds for Figures 2-4 and 6")
        figure_trees(db, bench_name, scenarios[0], planners, work / "fig2_4_6_trees.png")
        figures.append(
            (
                f"Figures 2-4 and 6: each planner's tree on {scenarios[0]}, "
                "replayed from its first stored trial",
                "fig2_4_6_trees.png",
            )
        )
    cl = cluster_settings(db, bench_name)
    figure_cluster(
        work / "fig5_cluster.png", radius=cl["radius"], sigma=cl["sigma"], n=cl["cluster_size"]
    )
    figures.append(
        (
            "Figure 5: the cluster test around one point at a channel's mouth "
            f"(radius {cl['radius']:g}, sigma {cl['sigma']:g}, cluster of {cl['cluster_size']}"
            + (f", as {cl['planner']} ran in this bench)" if cl["planner"] else ", defaults)"),
            "fig5_cluster.png",
        )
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
        parts.append(_html_figure(work, title, fname))
    if extra is not None:
        head, text = other.split("\n\n", 1)
        parts += [f"<h2>{html.escape(head[3:])}</h2><p>{html.escape(text)}</p>", *extra[1]]
    (work / "report.html").write_text(_html_page("NCRRT report", parts))


def _html_figure(work: Path, title: str, fname: str) -> str:
    """A figure of folder `work` as an <figure> with the PNG embedded."""
    data = base64.b64encode((work / fname).read_bytes()).decode()
    return (
        f'<figure><img alt="{html.escape(title)}" '
        f'src="data:image/png;base64,{data}"><figcaption>{html.escape(title)}'
        "</figcaption></figure>"
    )


def _html_page(title: str, parts: list[str]) -> str:
    """A self-contained HTML page of `parts`."""
    style = (
        "body{font-family:sans-serif;max-width:1100px;margin:2em auto}"
        "table{border-collapse:collapse;font-size:12px}td,th{border:1px solid #ccc;"
        "padding:3px 6px}img{max-width:100%}"
    )
    return (
        f'<!DOCTYPE html><html><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
        f"<style>{style}</style></head><body>" + "".join(parts) + "</body></html>"
    )


# ---------------------------------------------------------------- the generic report
@dataclass
class QueryCell:
    """The runs of one (scenario, planner) of a query bench, one entry per run."""

    scenario: str
    planner: str
    solved: np.ndarray  # bool
    lengths: np.ndarray  # nan when not solved
    times: np.ndarray
    clearance: np.ndarray  # nan when not solved or not stored
    query: np.ndarray  # -1 outside query scenarios
    bucket: np.ndarray  # -1 when unknown
    optimum: np.ndarray  # nan when unknown
    #: simplified path length (``bench --simplify``); nan when not simplified
    simplified: np.ndarray = field(default_factory=lambda: np.empty(0))
    #: route as the `ncrrt.db.ROUTES` index: 1 short, 2 long, 0 unsolved or unclassified
    route: np.ndarray = field(default_factory=lambda: np.empty(0, dtype=int))

    @property
    def is_query(self) -> bool:
        """True for the runs of a bench over queries (else one start and goal)."""
        return bool((self.query >= 0).any())

    @property
    def short_route(self) -> tuple[int, int]:
        """(solved runs that took the short route, solved runs with a route
        classification)."""
        if len(self.route) != len(self.solved):
            return 0, 0
        classified = self.solved & (self.route > 0)
        short = classified & (self.route == ROUTES.index("short"))
        return int(short.sum()), int(classified.sum())

    @property
    def ratio(self) -> np.ndarray:
        """Path length over the optimum, for solved runs with a known optimum."""
        keep = self.solved & np.isfinite(self.optimum) & (self.optimum > 0)
        return self.lengths[keep] / self.optimum[keep]

    @property
    def simplified_ratio(self) -> np.ndarray:
        """Simplified path length over the optimum, where both are known."""
        if len(self.simplified) != len(self.solved):
            return np.empty(0)
        keep = self.solved & np.isfinite(self.optimum) & (self.optimum > 0)
        keep &= np.isfinite(self.simplified)
        return self.simplified[keep] / self.optimum[keep]


def load_generic(
    db: str | Path, name: str | None = None
) -> tuple[str, dict[tuple[str, str], QueryCell], dict[str, str]] | None:
    """The runs of bench `name` outside the paper's four scenarios (a bench over queries,
    a C-space or a user's scenario) grouped by scenario and planner, and each scenario's
    display name; None when it has no such runs (the paper's report). A scenario with one
    start and goal gets its short-route reference length as every run's optimum, where
    it gives one."""
    path = Path(db)
    con = D.open_for_reading(path)
    try:
        name, mine = _bench(con, path, name)
        mine = [e for e in mine if e["scenario"] not in SHIPPED]
        cells: dict[tuple[str, str], QueryCell] = {}
        for e in mine:
            reference = None if e["setup"].get("queries") else _reference(e["scenario"])
            by: dict[str, list] = {}
            for row in D.query_rows(con, e["id"]):
                by.setdefault(row[0], []).append(row)
            for planner, rs in by.items():
                col = list(zip(*rs, strict=True))

                def num(i, missing=math.nan, col=col):
                    return np.array([missing if v is None else v for v in col[i]], dtype=float)

                optimum = num(7)
                if reference is not None:
                    optimum[np.isnan(optimum)] = reference
                cells[(e["scenario"], planner)] = QueryCell(
                    scenario=e["scenario"],
                    planner=planner,
                    solved=np.array(col[1], dtype=bool),
                    lengths=num(2),
                    times=num(3),
                    clearance=num(4),
                    query=num(5, -1).astype(int),
                    bucket=num(6, -1).astype(int),
                    optimum=optimum,
                    simplified=num(8),
                    route=num(9, 0).astype(int),
                )
    finally:
        con.close()
    if not cells:
        return None
    have = {k[0] for k in cells}  # an experiment without runs has nothing to show
    maps = {e["scenario"]: _display_name(e["scenario"]) for e in mine if e["scenario"] in have}
    return name, cells, maps


def _reference(key: str) -> float | None:
    """A scenario's short-route reference length, None when it gives none (or its file
    moved since the bench)."""
    try:
        return load_scenario(key).short_route_length
    except InputError:
        return None


def _display_name(key: str) -> str:
    try:
        return load_scenario(key).name
    except InputError:  # the map or .scen moved since the bench: the key still names it
        return key if len(key) < 60 else key[:57] + "..."


def _units(key: str) -> str:
    try:
        return load_scenario(key).map.units
    except InputError:
        return "?"


def _space_note(key: str) -> str:
    """What a scenario's lengths are measured in."""
    from .cspace import ArmSpace, FootprintSpace

    try:
        space = load_scenario(key).map
    except InputError:
        return "lengths in the scenario's units (its file has moved since the bench)"
    if isinstance(space, GridMap):
        return f"a grid map, lengths in {space.units}"
    if isinstance(space, ArmSpace):
        return (
            f"a {space.dim}-joint arm, lengths in joint space (Euclidean over the joint "
            "angles, radians, a wrapping joint the shortest way round)"
        )
    if isinstance(space, FootprintSpace):
        m = space.map
        unit = m.units if m.cell_size == 1.0 else f"world units (cells of {m.cell_size:g})"
        return (
            f"a footprint in SE(2), lengths Euclidean over (x, y, heading): x and y in {unit}, "
            "the heading in radians the shortest way round"
        )
    return f"a {getattr(space, 'dim', '?')}-D space, lengths in its own distance"


def _g(x: float) -> str:
    """A length to four significant figures (whole numbers from 1,000)."""
    return f"{x:#.4g}" if abs(x) < 1e3 else f"{x:.0f}"


def _q(x: np.ndarray, q: float) -> float:
    return float(np.quantile(x, q)) if len(x) else math.nan


def generic_tables(
    cells: dict[tuple[str, str], QueryCell], maps: dict[str, str]
) -> dict[str, list[list[str]]]:
    """The generic report's tables as rows of strings (header first): for benches over
    queries ``summary`` per map and planner and ``buckets`` the median length over the
    optimum per map, bucket and planner; for scenarios with one start and goal
    ``scenarios`` per scenario and planner (`scenario_table`). A table with no rows for
    this bench is its header alone."""
    out = _query_tables({k: c for k, c in cells.items() if c.is_query}, maps)
    out["scenarios"] = scenario_table({k: c for k, c in cells.items() if not c.is_query}, maps)
    return out


def scenario_table(
    cells: dict[tuple[str, str], QueryCell], maps: dict[str, str]
) -> list[list[str]]:
    """Per scenario and planner: runs; success (95% Wilson interval, solved / runs); the
    short-route fraction of solved runs (95% Wilson interval, short / classified solved
    runs) where the scenario classifies routes; path length median [25%, 75%] over
    solved runs; the same over the short-route reference length (a column only when
    some scenario gives one); median time of all runs."""
    refs = any(np.isfinite(c.optimum).any() for c in cells.values())
    head = [
        "scenario",
        "planner",
        "runs",
        "success [95% Wilson] (solved/runs)",
        "short route [95% Wilson] (short/solved)",
        "length median [25%, 75%], n",
    ]
    if refs:
        head.append("length / short-route reference: median [25%, 75%]")
    head.append("time median (ms)")
    rows = [head]
    for sc, label in maps.items():
        for p in _planner_order(cells):
            c = cells.get((sc, p))
            if c is None:
                continue
            n, k = len(c.solved), int(c.solved.sum())
            lo, hi = wilson(k, n)
            s, m = c.short_route
            if m:
                slo, shi = wilson(s, m)
                short = f"{s / m:.3f} [{slo:.3f}, {shi:.3f}] ({s}/{m})"
            else:
                short = "no paths" if k == 0 else "no route classification"
            length = c.lengths[c.solved]
            row = [
                label,
                p,
                str(n),
                f"{k / n:.3f} [{lo:.3f}, {hi:.3f}] ({k}/{n})" if n else "-",
                short,
                f"{_g(_q(length, 0.5))} [{_g(_q(length, 0.25))}, {_g(_q(length, 0.75))}], "
                f"n={len(length)}"
                if len(length)
                else "no paths",
            ]
            if refs:
                r = c.ratio
                row.append(
                    f"{_q(r, 0.5):.3f} [{_q(r, 0.25):.3f}, {_q(r, 0.75):.3f}]"
                    if len(r)
                    else ("no reference" if k else "no paths")
                )
            row.append(f"{1e3 * _q(c.times, 0.5):.2f}")
            rows.append(row)
    return rows


def _query_tables(
    cells: dict[tuple[str, str], QueryCell], maps: dict[str, str]
) -> dict[str, list[list[str]]]:
    """``summary`` and ``buckets`` of `generic_tables` (query benches)."""
    summary = [
        [
            "map",
            "planner",
            "runs",
            "success [95% Wilson]",
            "length / optimum: median [25%, 75%] (5%-95%), n",
            "time median (ms)",
            "clearance median (min)",
        ]
    ]
    planners = _planner_order(cells)
    simplified = any(np.isfinite(c.simplified).any() for c in cells.values())
    if simplified:  # bench --simplify: the simplified lengths beside the raw ones
        summary[0].insert(5, "simplified / optimum: median [25%, 75%], n")
    for sc, label in maps.items():
        for p in planners:
            c = cells.get((sc, p))
            if c is None:
                continue
            n, k = len(c.solved), int(c.solved.sum())
            lo, hi = wilson(k, n)
            r = c.ratio
            if len(r):
                ratio = (
                    f"{_q(r, 0.5):.3f} [{_q(r, 0.25):.3f}, {_q(r, 0.75):.3f}] "
                    f"({_q(r, 0.05):.3f}-{_q(r, 0.95):.3f}), n={len(r)}"
                )
            else:
                ratio = "optimum unknown" if k else "no paths"
            cl = c.clearance[c.solved & np.isfinite(c.clearance)]
            clear = f"{_q(cl, 0.5):.3g} ({cl.min():.3g})" if len(cl) else "-"
            row = [
                label,
                p,
                str(n),
                f"{k / n:.3f} [{lo:.3f}, {hi:.3f}]" if n else "-",
                ratio,
                f"{1e3 * _q(c.times, 0.5):.2f}",
                clear,
            ]
            if simplified:
                sr = c.simplified_ratio
                row.insert(
                    5,
                    f"{_q(sr, 0.5):.3f} [{_q(sr, 0.25):.3f}, {_q(sr, 0.75):.3f}], n={len(sr)}"
                    if len(sr)
                    else "-",
                )
            summary.append(row)
    buckets = [["map", "bucket", "queries", *planners]]
    for sc, label in maps.items():
        group = [cells[(sc, p)] for p in planners if (sc, p) in cells]
        known = sorted({int(b) for c in group for b in c.bucket if b >= 0})
        for b in known:
            nq = len({int(q) for c in group for q in c.query[c.bucket == b]})
            row = [label, str(b), str(nq)]
            for p in planners:
                c = cells.get((sc, p))
                if c is None:
                    row.append("-")
                    continue
                sel = c.bucket == b
                keep = sel & c.solved & np.isfinite(c.optimum) & (c.optimum > 0)
                r = c.lengths[keep] / c.optimum[keep]
                row.append(
                    f"{_q(r, 0.5):.3f} ({int(c.solved[sel].sum())}/{int(sel.sum())} solved)"
                    if len(r)
                    else f"- ({int(c.solved[sel].sum())}/{int(sel.sum())} solved)"
                )
            buckets.append(row)
    return {"summary": summary, "buckets": buckets}


def _planner_order(cells) -> list[str]:
    names = {k[1] for k in cells}
    return [p for p in DEFAULT_PLANNERS if p in names] + sorted(names - set(DEFAULT_PLANNERS))


def figure_length_by_bucket(cells, scenario: str, label: str, path: Path) -> None:
    """Median path length over the optimum by bucket, one line per planner, the bars
    spanning the 25% and 75% quantiles."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.6), dpi=100)
    planners = [p for p in _planner_order(cells) if (scenario, p) in cells]
    width = 0.6 / max(len(planners), 1)
    drawn = False
    for i, p in enumerate(planners):
        c = cells[(scenario, p)]
        keep = c.solved & np.isfinite(c.optimum) & (c.optimum > 0) & (c.bucket >= 0)
        xs, med, lo, hi = [], [], [], []
        for b in sorted(set(c.bucket[keep].tolist())):
            r = c.lengths[keep & (c.bucket == b)] / c.optimum[keep & (c.bucket == b)]
            xs.append(b + (i - (len(planners) - 1) / 2) * width)
            med.append(_q(r, 0.5))
            lo.append(_q(r, 0.5) - _q(r, 0.25))
            hi.append(_q(r, 0.75) - _q(r, 0.5))
        if xs:
            ax.errorbar(xs, med, yerr=[lo, hi], fmt="o-", ms=4, capsize=2, label=p)
            drawn = True
    ax.axhline(1.0, color="k", lw=0.6, ls=":")
    ax.set_xlabel("bucket (.scen: floor(optimal / 4 cells); else floor(10 x optimum / diagonal))")
    ax.set_ylabel("path length / optimum")
    ax.set_title(f"{label}: length over the optimum by bucket (median, 25%-75%)", fontsize=9)
    if drawn:
        ax.legend(fontsize=7)
    else:
        ax.text(0.5, 0.5, "no solved run with a known optimum", ha="center", transform=ax.transAxes)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def figure_success_route(cells, maps: dict[str, str], path: Path) -> None:
    """Success and the short-route fraction of solved runs per scenario and planner,
    bars with their 95% Wilson intervals (scenarios with one start and goal)."""
    plt = pyplot()
    planners = _planner_order(cells)
    scen = list(maps)
    fig, axes = plt.subplots(
        1, 2, figsize=(max(6.0, 1.6 * len(scen) + 3.0), 3.8), dpi=100, squeeze=False
    )
    width = 0.8 / max(len(planners), 1)
    for ax, what in zip(axes[0], ("success", "short route / solved"), strict=True):
        for i, p in enumerate(planners):
            xs, ys, lo, hi = [], [], [], []
            for j, sc in enumerate(scen):
                c = cells.get((sc, p))
                if c is None:
                    continue
                k, n = (int(c.solved.sum()), len(c.solved)) if what == "success" else c.short_route
                if n == 0:
                    continue
                a, b = wilson(k, n)
                xs.append(j + (i - (len(planners) - 1) / 2) * width)
                ys.append(k / n)
                lo.append(k / n - a)
                hi.append(b - k / n)
            if xs:
                ax.bar(xs, ys, width, yerr=[lo, hi], capsize=2, label=p)
        ax.set_xticks(range(len(scen)))
        ax.set_xticklabels([maps[sc] for sc in scen], fontsize=8, rotation=15)
        ax.set_ylim(0, 1.05)
        ax.set_title(f"{what} (95% Wilson interval)", fontsize=9)
    if axes[0, 0].get_legend_handles_labels()[0]:
        axes[0, 0].legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def figure_scenario_lengths(cells, scenario: str, label: str, path: Path) -> np.ndarray:
    """Each planner's path lengths on one scenario with one start and goal: 30 bins
    common to every planner, stacked by route, a dotted line at the short-route
    reference length where the scenario gives one; returns the bin edges."""
    planners = [p for p in _planner_order(cells) if (scenario, p) in cells]
    series = {}
    for p in planners:
        c = cells[(scenario, p)]
        series[p] = (c.lengths[c.solved], [ROUTES[int(r)] for r in c.route[c.solved]])
    pooled = np.concatenate([v[0] for v in series.values()] or [np.zeros(0)])
    edges = np.histogram_bin_edges(pooled, bins=30) if len(pooled) else np.linspace(0, 1, 31)
    refs = [c.optimum[0] for p in planners if len((c := cells[(scenario, p)]).optimum)]
    ref = refs[0] if refs and math.isfinite(refs[0]) else None
    _route_histograms(
        series,
        edges,
        f"{label}: path lengths, 30 common bins"
        + (f" (dotted: short-route reference {_g(ref)})" if ref is not None else ""),
        "path length",
        path,
        reference=ref,
    )
    return edges


def _generic_figures(cells, maps: dict[str, str]) -> list[tuple[str, str, Callable]]:
    """The generic report's figures as (file name, title, draw(path)): per map of a query
    bench its length over the optimum by bucket; for scenarios with one start and goal
    the success / short-route bar chart and each scenario's length histograms."""
    out: list[tuple[str, str, Callable]] = []
    query = {sc for (sc, _), c in cells.items() if c.is_query}
    single = {sc: label for sc, label in maps.items() if sc not in query}
    if single:
        sub = {k: c for k, c in cells.items() if k[0] in single}
        out.append(
            (
                "fig_success_route.png",
                "Success and short-route fraction of solved runs per scenario and planner",
                lambda path, sub=sub: figure_success_route(sub, single, path),
            )
        )
    # file names: a query scenario's display name (its key is inline JSON), else as in
    # the paper's report the scenario's key (a name, or a user file's stem)
    slugs = _slugs([label if sc in query else sc for sc, label in maps.items()])
    for (sc, label), slug in zip(maps.items(), slugs, strict=True):
        if sc in query:
            out.append(
                (
                    f"fig_length_by_bucket_{slug}.png",
                    f"{label}: path length over the optimum by bucket",
                    lambda path, sc=sc, label=label: figure_length_by_bucket(
                        cells, sc, label, path
                    ),
                )
            )
        else:
            out.append(
                (
                    f"fig_lengths_{slug}.png",
                    f"{label}: path-length histograms by planner, stacked by route",
                    lambda path, sc=sc, label=label: figure_scenario_lengths(
                        cells, sc, label, path
                    ),
                )
            )
    return out


GENERIC_TITLES = {
    "summary": "Per map and planner: success, path length over the optimum, time, clearance",
    "buckets": "Median path length over the optimum by bucket (solved / runs)",
    "scenarios": "Per scenario and planner: success, short-route fraction, path length, time",
}

_QUERY_INTRO = (
    "Queries: each run a (query, seed) pair, every planner on the same queries and seeds. "
    "Success over all runs (95% Wilson interval); path length over the optimum over solved "
    "runs with a known optimum: a .scen's optimal length (8-connected, so an any-angle path "
    "may come out below 1), else the shortest 16-connected route (at most 2.7% above the "
    "any-angle optimum). Time: median planning time of all runs. Clearance: least distance "
    "from the path to an obstacle, median over solved runs (least of all in brackets). "
    "Buckets: a .scen's own (floor(optimal / 4 cells)), else floor(10 x optimum / the map's "
    "diagonal)."
)
_SCENARIO_INTRO = (
    "Scenarios with one start and goal: every planner with the same trial seeds. Success "
    "over all runs (95% Wilson interval, solved / runs). Short route: the fraction of "
    "solved runs whose path took the scenario's short (narrow) route, by its route "
    "classification (the path, or in a C-space the arm's route point or the footprint's "
    "centre, passes through every channel region of the scenario), with its 95% Wilson "
    "interval (short / solved runs). Path length: median and quartiles over solved runs, "
    "over the scenario's short-route reference length too where it gives one. Time: "
    "median planning time of all runs."
)


def _generic_sections(work, db, cells, maps, figures, log) -> tuple[list[str], list[str]]:
    """Draw `figures` (`_generic_figures`) into `work`; the generic report's body as
    markdown lines and HTML parts."""
    for fname, title, draw_it in figures:
        log(f"report: drawing {title}")
        draw_it(work / fname)
    tabs = generic_tables(cells, maps)
    query = {sc for (sc, _), c in cells.items() if c.is_query}
    intro, notes = [], []
    if query:
        intro.append(_QUERY_INTRO)
    if set(maps) - query:
        intro.append(_SCENARIO_INTRO)
    for sc, label in maps.items():
        group = [c for (s, _), c in cells.items() if s == sc]
        if sc in query:
            nq = len({int(q) for c in group for q in c.query})
            notes.append(f"{label}: {nq} queries; lengths and clearance in {_units(sc)}")
        else:
            trials = sorted({len(c.solved) for c in group})
            many = f"{trials[0]}" if len(trials) == 1 else f"{trials[0]}-{trials[-1]}"
            ref = _reference(sc)
            notes.append(
                f"{label}: {many} trials per planner; {_space_note(sc)}; "
                + (f"short-route reference length {_g(ref)}" if ref else "no reference length")
            )
    keys = [k for k in ("summary", "buckets", "scenarios") if len(tabs[k]) > 1]
    md = [*(f"{t}\n" for t in intro), *[f"- {n}" for n in notes], ""]
    for key in keys:
        md += [f"## {GENERIC_TITLES[key]}", "", _md_table(tabs[key]), ""]
    md += ["## Figures", ""]
    md += [f"### {title}\n\n![{title}]({fname})\n" for fname, title, _ in figures]
    parts = [f"<p>{html.escape(t)}</p>" for t in intro]
    parts.append("<ul>" + "".join(f"<li>{html.escape(n)}</li>" for n in notes) + "</ul>")
    for key in keys:
        parts.append(f"<h2>{html.escape(GENERIC_TITLES[key])}</h2>{_html_table(tabs[key])}")
    parts.append("<h2>Figures</h2>")
    parts += [_html_figure(work, title, fname) for fname, title, _ in figures]
    return md, parts


def _write_generic(work, db, bench_name, cells, maps, figures, log) -> None:
    """Draw the generic report's figures and write its report.md and report.html."""
    runs = sum(len(c.solved) for c in cells.values())
    log(f"report: {runs} runs of bench {bench_name!r} (the generic report)")
    md, parts = _generic_sections(work, db, cells, maps, figures, log)
    head = f"Database `{db}`; {runs} runs."
    md = [f"# ncrrt benchmark report: bench `{bench_name}`", "", head, "", *md]
    (work / "report.md").write_text("\n".join(md))
    parts = [
        f"<h1>ncrrt benchmark report: bench {html.escape(bench_name)}</h1>",
        f"<p>{html.escape(head)}</p>",
        *parts,
    ]
    (work / "report.html").write_text(_html_page("ncrrt benchmark report", parts))


__all__ = [
    "PAPER",
    "generic_tables",
    "load",
    "load_generic",
    "scenario_table",
    "tables",
    "write_report",
]
