"""The paper's tables and figures from a results database, beside the paper's numbers;
or, for any other bench, a generic report.

`write_report(db, out)` writes report.md, a self-contained report.html (figures embedded)
and the PNG figures. Every number is computed from the database; the sentences that
compare our results with the paper's claims are computed too.

Which report is chosen by what the bench holds, experiment by experiment:

- the paper's four shipped scenarios (scenario1..scenario4) get the paper's layout:
  Tables 6-8 beside the paper's numbers (Table 6 ending with each scenario's reference
  lengths: any-angle, short and long route), findings, Figures 2-9 (`load`, `tables`);
- every other experiment gets the generic report (`load_generic`, `generic_tables`):
  a bench over queries (``ncrrt bench --scen``, ``--random-queries``, a scenario JSON
  with queries): per map and planner the success rate (95% Wilson interval), path
  length over the optimum (median and quartiles, 5% and 95% quantiles) and, on grid
  maps, over the query's any-angle reference length (Lazy Theta*, stored by the bench),
  time (median) and clearance where stored, a table and a plot of length over the
  optimum by bucket;
  a scenario with one start and goal (the C-space scenarios arm-slot-2, arm-slot-4,
  arm-gap-7, piano-door, or a user's scenario JSON): per scenario and planner the
  runs, success (95% Wilson interval), the fraction of solved runs that took the short
  (narrow) route (95% Wilson interval) where the scenario classifies routes, path
  length median and quartiles (and over the scenario's short-route reference length
  where it gives one, and over its any-angle reference length on a grid map), median
  time; a bar chart of success and short-route fraction
  and each scenario's path-length histograms, stacked by route.

The package: `paper` (the paper's report), `generic` (the generic one), `writing` (the
helpers both share, and that `ncrrt.beyond_paper` borrows: tables, embedded figures, the
`Figure` list of (title, file, draw), the temporary-folder writer) and `replay` (a
stored run planned again, for the pictures). Nothing here imports the bench harness.

A bench of only paper scenarios gets the paper's report, a bench without them the
generic one, and a mixed bench the paper's report over the paper's scenarios followed by
the generic report's section over the rest.
"""

from __future__ import annotations

import sys
import tempfile  # noqa: F401  (ncrrt.report.tempfile: tests patch its mkdtemp, as before)
from pathlib import Path

from ..errors import InputError
from ..scenario import SHIPPED
from .generic import (
    GENERIC_TITLES,
    QueryCell,
    _generic_figures,
    _generic_sections,
    _write_generic,
    best_cost_figures,
    figure_length_by_bucket,
    figure_scenario_lengths,
    figure_success_route,
    generic_tables,
    load_generic,
    scenario_table,
)
from .paper import (
    PAPER,
    PAPER_BENCH_PLANNERS,
    PAPER_NAMES,
    TABLE_TITLES,
    Cell,
    _write,
    cluster_settings,
    figure_cluster,
    figure_histograms,
    figure_trees,
    findings,
    histogram_edges,
    load,
    missing,
    paper_figures,
    tables,
)
from .replay import replay_run
from .writing import (
    ARENA_PAGE,
    Figure,
    _f,
    _g,
    _html_figure,
    _html_page,
    _html_table,
    _md_table,
    _write_into,
    write_arena_page,
)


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
    gfigures: list[Figure] = []
    if generic is not None:
        bench_name, gcells, maps = generic
        gfigures = _generic_figures(gcells, maps) + best_cost_figures(db, bench_name, list(maps))
    if not cells:  # no paper scenario: the generic report alone
        assert generic is not None  # _bench: the bench holds runs
        names = ["report.md", "report.html", ARENA_PAGE, *(f.file for f in gfigures)]

        def draw(work: Path) -> None:
            _write_generic(work, db, bench_name, gcells, maps, gfigures, log)
            write_arena_page(work, db, log)

        return _write_into(out, names, force, draw, log)
    scenarios = [s for s in SHIPPED if any(k[0] == s for k in cells)]
    planners = [p for p in PAPER_BENCH_PLANNERS if any(k[1] == p for k in cells)]
    planners += sorted({k[1] for k in cells} - set(planners))
    figures = paper_figures(db, bench_name, cells, scenarios, planners)
    figures += best_cost_figures(db, bench_name, scenarios)  # anytime planners' progress
    names = ["report.md", "report.html", ARENA_PAGE, *(f.file for f in figures)]
    names += [f.file for f in gfigures]

    def draw(work: Path) -> None:
        extra = None
        if generic is not None:  # a mixed bench: the generic section for the rest
            extra = _generic_sections(work, db, gcells, maps, gfigures, log)
        _write(work, db, bench_name, cells, scenarios, planners, figures, log, extra)
        write_arena_page(work, db, log)

    return _write_into(out, names, force, draw, log)


__all__ = [
    "GENERIC_TITLES",
    "PAPER",
    "PAPER_BENCH_PLANNERS",
    "PAPER_NAMES",
    "TABLE_TITLES",
    "Cell",
    "Figure",
    "QueryCell",
    "_f",
    "_g",
    "_html_figure",
    "_html_page",
    "_html_table",
    "_md_table",
    "cluster_settings",
    "figure_cluster",
    "figure_histograms",
    "figure_length_by_bucket",
    "figure_scenario_lengths",
    "figure_success_route",
    "figure_trees",
    "findings",
    "generic_tables",
    "histogram_edges",
    "load",
    "load_generic",
    "missing",
    "paper_figures",
    "replay_run",
    "scenario_table",
    "tables",
    "write_report",
]
