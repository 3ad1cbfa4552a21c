"""The generic report: every experiment outside the paper's four scenarios, a bench over
queries (``ncrrt bench --scen``, ``--random-queries``, a scenario JSON with queries) or a
scenario with one start and goal (the C-space scenarios, a user's scenario JSON)."""

from __future__ import annotations

import html
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import db as D
from ..errors import InputError
from ..maps import GridMap
from ..plot import pyplot
from ..scenario import SHIPPED, load_scenario
from ..stats import wilson
from .paper import PAPER_BENCH_PLANNERS
from .writing import (
    Figure,
    _bench,
    _g,
    _html_figure,
    _html_page,
    _html_table,
    _md_table,
    _q,
    _route_histograms,
    _slugs,
    anyangle_reference,
    arena_link_html,
    arena_link_md,
    draw_figures,
)

ROUTES = D.ROUTES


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
    #: the any-angle reference length of the run's query (Lazy Theta*,
    #: `ncrrt.gridsearch.reference_length`); nan off grid maps, without a path, or not stored
    anyangle: np.ndarray = field(default_factory=lambda: np.empty(0))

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
    def anyangle_ratio(self) -> np.ndarray:
        """Path length over the any-angle reference length, for solved runs with one."""
        if len(self.anyangle) != len(self.solved):
            return np.empty(0)
        keep = self.solved & np.isfinite(self.anyangle) & (self.anyangle > 0)
        return self.lengths[keep] / self.anyangle[keep]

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
    it gives one, and on a grid map its any-angle reference length (computed here,
    `anyangle_reference`); a query's any-angle reference is the one the bench stored."""
    path = Path(db)
    con = D.open_for_reading(path)
    try:
        name, mine = _bench(con, path, name)
        mine = [e for e in mine if e["scenario"] not in SHIPPED]
        cells: dict[tuple[str, str], QueryCell] = {}
        for e in mine:
            single = not e["setup"].get("queries")
            reference = _reference(e["scenario"]) if single else None
            anyangle = anyangle_reference(e["scenario"]) if single else None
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
                    anyangle=num(10) if anyangle is None else np.full(len(rs), anyangle),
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


def _no_anyangle(key: str) -> str:
    """A query map's note when no run has an any-angle reference: said on a grid map
    (a bench of an older ncrrt stored none), nothing elsewhere."""
    try:
        grid = isinstance(load_scenario(key).map, GridMap)
    except InputError:
        return ""
    why = "a bench of ncrrt before schema 4, or a map too large to search"
    return f"; no any-angle reference lengths stored ({why})" if grid else ""


def _units(key: str) -> str:
    try:
        return load_scenario(key).map.units
    except InputError:
        return "?"


def _space_note(key: str) -> str:
    """What a scenario's lengths are measured in."""
    from ..cspace import ArmSpace, FootprintSpace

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
    if hasattr(space, "turning_radius"):  # a car (ncrrt.car)
        m = space.map
        unit = m.units if m.cell_size == 1.0 else f"world units (cells of {m.cell_size:g})"
        return (
            f"a {space.curve_kind.replace('_', '-')} car (turning radius "
            f"{space.turning_radius:g}), lengths the arc length of its curves in {unit}"
        )
    if isinstance(space, FootprintSpace):
        m = space.map
        unit = m.units if m.cell_size == 1.0 else f"world units (cells of {m.cell_size:g})"
        return (
            f"a footprint in SE(2), lengths Euclidean over (x, y, heading): x and y in {unit}, "
            "the heading in radians the shortest way round"
        )
    return f"a {getattr(space, 'dim', '?')}-D space, lengths in its own distance"


def generic_tables(
    cells: dict[tuple[str, str], QueryCell], maps: dict[str, str]
) -> dict[str, list[list[str]]]:
    """The generic report's tables as rows of strings (header first): for benches over
    queries ``summary`` per map and planner (length over the optimum and, where the bench
    stored them, over the any-angle reference, `ANYANGLE_HEAD`) and ``buckets`` the
    median length over the optimum per map, bucket and planner; for scenarios with one
    start and goal ``scenarios`` per scenario and planner (`scenario_table`). A table
    with no rows for this bench is its header alone."""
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
    some scenario gives one) and over the any-angle reference length (`ANYANGLE_HEAD`,
    a column only when some scenario is on a grid map); median time of all runs."""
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
    anyangle = _has_anyangle(cells)
    if anyangle:
        head.append(ANYANGLE_HEAD)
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
            if anyangle:
                row.append(_anyangle_column(c))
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
    anyangle = _has_anyangle(cells)
    at = 6 if simplified else 5  # beside the optimum (and the simplified lengths)
    if anyangle:  # the query's any-angle reference
        summary[0].insert(at, ANYANGLE_HEAD)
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
            if anyangle:
                row.insert(at, _anyangle_column(c))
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


#: The column of a path's length over its query's any-angle reference length.
ANYANGLE_HEAD = "length / any-angle reference (Lazy Theta*): median [25%, 75%], n"


def _has_anyangle(cells: dict[tuple[str, str], QueryCell]) -> bool:
    """True when some run of `cells` has an any-angle reference length."""
    return any(
        len(c.anyangle) == len(c.solved) and np.isfinite(c.anyangle).any() for c in cells.values()
    )


def _anyangle_column(c: QueryCell) -> str:
    """One cell of the `ANYANGLE_HEAD` column: median [25%, 75%], n over solved runs."""
    r = c.anyangle_ratio
    if len(r):
        return f"{_q(r, 0.5):.3f} [{_q(r, 0.25):.3f}, {_q(r, 0.75):.3f}], n={len(r)}"
    return "no reference" if c.solved.any() else "no paths"


def anyangle_note(group: list[QueryCell]) -> str | None:
    """What a map's note says of its queries' any-angle reference lengths: how many
    queries have one and, where the optimum is known too, the median [least, largest]
    of reference / optimum over those queries; None when none has one."""
    refs: dict[int, tuple[float, float]] = {}
    for c in group:
        if len(c.anyangle) != len(c.solved):
            continue
        for q, a, o in zip(c.query, c.anyangle, c.optimum, strict=True):
            if math.isfinite(a):
                refs.setdefault(int(q), (float(a), float(o)))
    if not refs:
        return None
    ratio = np.array([a / o for a, o in refs.values() if math.isfinite(o) and o > 0])
    text = f"any-angle reference length (Lazy Theta*) for {len(refs)} queries"
    if len(ratio):
        text += (
            f", reference / optimum median {_q(ratio, 0.5):.3f} "
            f"[{ratio.min():.3f}, {ratio.max():.3f}]"
        )
    return text


def _planner_order(cells) -> list[str]:
    names = {k[1] for k in cells}
    return [p for p in PAPER_BENCH_PLANNERS if p in names] + sorted(
        names - set(PAPER_BENCH_PLANNERS)
    )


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


def _generic_figures(cells, maps: dict[str, str]) -> list[Figure]:
    """The generic report's figures: per map of a query bench its length over the
    optimum by bucket; for scenarios with one start and goal the success / short-route
    bar chart and each scenario's length histograms."""
    out: list[Figure] = []
    query = {sc for (sc, _), c in cells.items() if c.is_query}
    single = {sc: label for sc, label in maps.items() if sc not in query}
    if single:
        sub = {k: c for k, c in cells.items() if k[0] in single}
        out.append(
            Figure(
                "Success and short-route fraction of solved runs per scenario and planner",
                "fig_success_route.png",
                lambda path, sub=sub: figure_success_route(sub, single, path),
            )
        )
    # file names: a query scenario's display name (its key is inline JSON), else as in
    # the paper's report the scenario's key (a name, or a user file's stem)
    slugs = _slugs([label if sc in query else sc for sc, label in maps.items()])
    for (sc, label), slug in zip(maps.items(), slugs, strict=True):
        if sc in query:
            out.append(
                Figure(
                    f"{label}: path length over the optimum by bucket",
                    f"fig_length_by_bucket_{slug}.png",
                    lambda path, sc=sc, label=label: figure_length_by_bucket(
                        cells, sc, label, path
                    ),
                )
            )
        else:
            out.append(
                Figure(
                    f"{label}: path-length histograms by planner, stacked by route",
                    f"fig_lengths_{slug}.png",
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
    "any-angle optimum). Beside it, on grid maps, path length over the query's any-angle "
    "reference length: the length of Lazy Theta*'s path (ncrrt.gridsearch, the lazy-theta "
    "planner; at most the octile optimum, and close to the any-angle optimum without "
    "always reaching it), computed once per query by the bench. Time: median planning "
    "time of all runs. Clearance: least distance "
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
    "over the scenario's short-route reference length too where it gives one, and on a "
    "grid map over its any-angle reference length (Lazy Theta*'s path from start to goal, "
    "computed by the report). Time: median planning time of all runs."
)


def _generic_sections(work, db, cells, maps, figures, log) -> tuple[list[str], list[str]]:
    """Draw `figures` (`_generic_figures`) into `work`; the generic report's body as
    markdown lines and HTML parts."""
    draw_figures(work, figures, log)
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
            aa = anyangle_note(group)
            notes.append(
                f"{label}: {nq} queries; lengths and clearance in {_units(sc)}"
                + (f"; {aa}" if aa else _no_anyangle(sc))
            )
        else:
            trials = sorted({len(c.solved) for c in group})
            many = f"{trials[0]}" if len(trials) == 1 else f"{trials[0]}-{trials[-1]}"
            ref = _reference(sc)
            aa = next((float(c.anyangle[0]) for c in group if len(c.anyangle)), math.nan)
            notes.append(
                f"{label}: {many} trials per planner; {_space_note(sc)}; "
                + (f"short-route reference length {_g(ref)}" if ref else "no reference length")
                + (
                    f"; any-angle reference length (Lazy Theta*) {_g(aa)}"
                    if math.isfinite(aa)
                    else ""
                )
            )
    keys = [k for k in ("summary", "buckets", "scenarios") if len(tabs[k]) > 1]
    md = [*(f"{t}\n" for t in intro), *[f"- {n}" for n in notes], ""]
    for key in keys:
        md += [f"## {GENERIC_TITLES[key]}", "", _md_table(tabs[key]), ""]
    md += ["## Figures", ""]
    md += [f"### {f.title}\n\n![{f.title}]({f.file})\n" for f in figures]
    parts = [f"<p>{html.escape(t)}</p>" for t in intro]
    parts.append("<ul>" + "".join(f"<li>{html.escape(n)}</li>" for n in notes) + "</ul>")
    for key in keys:
        parts.append(f"<h2>{html.escape(GENERIC_TITLES[key])}</h2>{_html_table(tabs[key])}")
    parts.append("<h2>Figures</h2>")
    parts += [_html_figure(work, f.title, f.file) for f in figures]
    return md, parts


def _write_generic(work, db, bench_name, cells, maps, figures, log) -> None:
    """Draw the generic report's figures and write its report.md and report.html."""
    runs = sum(len(c.solved) for c in cells.values())
    log(f"report: {runs} runs of bench {bench_name!r} (the generic report)")
    md, parts = _generic_sections(work, db, cells, maps, figures, log)
    head = f"Database `{db}`; {runs} runs."
    md = [f"# ncrrt benchmark report: bench `{bench_name}`", "", head, "", arena_link_md(), "", *md]
    (work / "report.md").write_text("\n".join(md))
    parts = [
        f"<h1>ncrrt benchmark report: bench {html.escape(bench_name)}</h1>",
        f"<p>{html.escape(head)}</p>",
        arena_link_html(),
        *parts,
    ]
    (work / "report.html").write_text(_html_page("ncrrt benchmark report", parts))


# ---------------------------------------------------------------- anytime planners
def progress_curves(db: str | Path, name: str) -> dict[tuple[str, str], list[np.ndarray]]:
    """The best-cost traces of bench `name` (the ``progress`` table: an anytime planner's
    improvements), keyed (scenario, planner): one float64[m, 2] of (seconds, best cost)
    per run, by trial; a run that found no path gives an empty one. Planners without any
    progress row are left out."""
    path = Path(db)
    con = D.open_for_reading(path)
    try:
        name, mine = _bench(con, path, name)
        scen = {e["id"]: e["scenario"] for e in mine}
        rows = D.progress_of(con, scen)
    finally:
        con.close()
    runs: dict[tuple[str, str], dict[int, list]] = {}
    with_progress: set[tuple[str, str]] = set()
    for exp, planner, run, t, cost in rows:
        key = (scen[exp], planner)
        trace = runs.setdefault(key, {}).setdefault(run, [])
        if t is not None and cost is not None:
            trace.append((float(t), float(cost)))
            with_progress.add(key)
    return {
        k: [np.array(v, dtype=float).reshape(-1, 2) for v in by_run.values()]
        for k, by_run in runs.items()
        if k in with_progress
    }


def best_cost_band(traces: list[np.ndarray], times: np.ndarray) -> np.ndarray:
    """At each of `times`: the median best cost over the runs (a run without a path yet
    counts as infinite) and a 95% confidence interval of that median, from the order
    statistics of the runs (the binomial ranks n/2 -/+ 0.98 sqrt(n), distribution-free);
    float64[len(times), 3] of (median, low, high), nan where fewer than half the runs have
    a path (the median is infinite) and inf for a bound beyond the last finite run."""
    n = len(traces)
    out = np.full((len(times), 3), np.nan)
    if n == 0:
        return out
    at = np.full((len(times), n), np.inf)
    for j, tr in enumerate(traces):
        if len(tr):
            k = np.searchsorted(tr[:, 0], times, side="right") - 1
            ok = k >= 0
            at[ok, j] = tr[k[ok], 1]
    at.sort(axis=1)
    lo = max(math.floor(n / 2 - 0.98 * math.sqrt(n)), 0)
    hi = min(math.ceil(n / 2 + 0.98 * math.sqrt(n)), n - 1)
    med = np.median(at, axis=1)
    keep = np.isfinite(med)
    out[keep, 0] = med[keep]
    out[keep, 1] = at[keep, lo]
    out[keep, 2] = at[keep, hi]
    return out


def figure_best_cost(
    curves: dict[tuple[str, str], list[np.ndarray]], scenario: str, label: str, path: Path
) -> None:
    """Best cost against time on one scenario, one line per anytime planner: the median
    over its runs, shaded by the 95% confidence interval of the median
    (`best_cost_band`; no band where its upper end is infinite, too few runs having a
    path); time on a log axis from the first solution any run found."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6, 3.6), dpi=100)
    planners = [p for p in _planner_order(curves) if (scenario, p) in curves]
    found = [tr for p in planners for tr in curves[(scenario, p)] if len(tr)]
    drawn = False
    if found:
        t0 = max(min(float(tr[0, 0]) for tr in found), 1e-6)
        t1 = max(max(float(tr[-1, 0]) for tr in found), 2.0 * t0)
        times = np.geomspace(t0, t1, 80)
        top = -np.inf
        for p in planners:
            band = best_cost_band(curves[(scenario, p)], times)
            keep = np.isfinite(band[:, 0])
            if not keep.any():
                continue
            top = max(top, float(np.nanmax(band[keep, 0])))
            (line,) = ax.plot(times[keep], band[keep, 0], lw=1.4, label=p)
            high = np.where(np.isfinite(band[:, 2]), band[:, 2], np.nan)
            ax.fill_between(
                times[keep], band[keep, 1], high[keep], color=line.get_color(), alpha=0.2, lw=0
            )
            drawn = True
        ax.set_xscale("log")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("best path cost")
    ax.set_title(f"{label}: best cost over time (median, 95% interval of the median)", fontsize=9)
    if drawn:
        ax.legend(fontsize=7)
    else:
        ax.text(0.5, 0.5, "no run found a path", ha="center", transform=ax.transAxes)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def best_cost_figures(
    db: str | Path, name: str, scenarios: list[str] | None = None
) -> list[Figure]:
    """One best-cost-over-time figure (`figure_best_cost`) per scenario of bench `name`
    whose runs recorded progress (an anytime planner: rrt-star, informed-rrt-star, ...),
    restricted to `scenarios` when given; none for a bench without progress."""
    curves = progress_curves(db, name)
    have = list(dict.fromkeys(sc for sc, _ in curves))
    if scenarios is not None:
        have = [sc for sc in scenarios if sc in have]
    labels = [_display_name(sc) for sc in have]
    out = []
    keys = [sc if sc in SHIPPED else label for sc, label in zip(have, labels, strict=True)]
    for sc, label, slug in zip(have, labels, _slugs(keys), strict=True):
        out.append(
            Figure(
                f"{label}: best path cost over time (anytime planners)",
                f"fig_best_cost_{slug}.png",
                lambda path, sc=sc, label=label: figure_best_cost(curves, sc, label, path),
            )
        )
    return out
