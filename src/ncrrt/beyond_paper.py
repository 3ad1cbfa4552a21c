"""Beyond the paper: every built-in planner on the shipped scenarios, at the paper's
iteration budget and at an equal collision-check budget.

`run_beyond` adds two kinds of bench to the database `ncrrt reproduce` wrote: ``narrow``
(the built-in planners the paper did not have, at K = 1500; the paper's planners come
from the ``paper`` bench, same seeds) and ``checks-SCENARIO`` (every built-in planner
with ``max_checks`` set to the most collision checks any NCRRT run used on that
scenario in the ``paper`` bench, so NCRRT is not held back and every other planner gets
the same number of checks, however many iterations they take; the iteration budget is
then 10**6). `add_section` appends the "Beyond the paper" section to a
written report: per-scenario tables, Fisher's test of every planner against NCRRT, a
figure of where each planner's special targets land (replayed seeds), a Table 7 picture
with the paper's values marked, and findings computed from the data.
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .bench import DEFAULT_PLANNERS, SUITE_ANYTIME, bench, suite_planners, trial_seeds
from .core import plan
from .errors import InputError
from .plot import draw_map, pyplot
from .report.paper import PAPER, Cell, load
from .report.writing import _f, _html_figure, _html_table, _md_table, write_arena_page
from .scenario import SHIPPED, load_scenario
from .stats import fisher_exact

#: the planner of the project's own design and what it must reach
OWN = "ncrrt-bridge"
OWN_SHORT, OWN_SUCCESS = 0.9, 0.95
OPEN_ITERATIONS = 10**6  # at the check budget the iterations do not bind
REPLAY_SEEDS = 5  # seeds replayed per planner and scenario for the targets figure
#: target kinds that are not special: the uniform draw, the goal, and every miss
PLAIN_KINDS = ("uniform", "goal")
FIGURES = ("beyond_targets.png", "beyond_table7.png")


def tree_planners() -> tuple[str, ...]:
    """The narrow suite's planners that stop at their first path: the section compares
    finding a path at equal budgets. The anytime ones (RRT*, Informed RRT*) run to their
    budget for a better cost, a question of their own (the narrow suite's time budget
    and the report's best-cost figures), and would cost `reproduce` minutes."""
    return tuple(p for p in suite_planners("narrow") if p not in SUITE_ANYTIME)


def extra_planners() -> tuple[str, ...]:
    """The built-in planners the paper's bench does not run (`tree_planners`)."""
    return tuple(p for p in tree_planners() if p not in DEFAULT_PLANNERS)


def check_budgets(db: str | Path, paper_bench: str = "paper") -> dict[str, int]:
    """Per scenario: the most collision checks an NCRRT run used in `paper_bench`."""
    _, cells = load(db, paper_bench)
    out = {}
    for (sc, p), c in cells.items():
        if p == "ncrrt" and len(c.checks):
            out[sc] = int(np.max(c.checks))
    if not out:
        raise InputError(f"bench {paper_bench!r} of {db} has no NCRRT runs to set a budget")
    return out


def run_beyond(
    db: str | Path,
    *,
    trials: int = 100,
    seed: int = 0,
    workers: int = -1,
    paper_bench: str = "paper",
    progress: bool = True,
) -> dict[str, Any]:
    """Run the benches of the section into `db` (after the paper's bench): the extra
    planners at K = 1500 and every built-in planner at each scenario's check budget."""
    added = 0
    res = bench(
        db,
        planners=extra_planners(),
        trials=trials,
        seed=seed,
        workers=workers,
        name="narrow",
        progress=progress,
    )
    added += res["added"]
    budgets = check_budgets(db, paper_bench)
    for sc, n in budgets.items():
        res = bench(
            db,
            scenarios=[sc],
            planners=tree_planners(),
            trials=trials,
            seed=seed,
            workers=workers,
            settings=[f"*.max_checks={n}", f"*.max_iterations={OPEN_ITERATIONS}"],
            name=f"checks-{sc}",
            progress=progress,
        )
        added += res["added"]
    return {"added": added, "budgets": budgets}


# ---------------------------------------------------------------- numbers
def _cells(db: Path, paper_bench: str) -> tuple[dict, dict, dict[str, int]]:
    """(cells at K = 1500, cells at the check budget, budgets), keyed (scenario, planner)."""
    _, paper = load(db, paper_bench)
    _, extra = load(db, "narrow")
    k1500 = {**paper, **extra}
    budgets = check_budgets(db, paper_bench)
    checks: dict = {}
    for sc in budgets:
        _, got = load(db, f"checks-{sc}")
        checks.update(got)
    for group in (k1500, checks):
        for (sc, p), c in group.items():
            base = group.get((sc, "ncrrt"))
            if base is not None and p != "ncrrt":
                k1, n1 = c.stats["short_k"], c.stats["short_n"]
                k0, n0 = base.stats["short_k"], base.stats["short_n"]
                c.stats["fisher_ncrrt"] = fisher_exact(k1, n1 - k1, k0, n0 - k0)
    return k1500, checks, budgets


def _order(cells) -> list[str]:
    have = {k[1] for k in cells}
    return [p for p in suite_planners("narrow") if p in have] + sorted(
        have - set(suite_planners("narrow"))
    )


def scenario_table(cells: dict, scenario: str, planners: Sequence[str]) -> list[list[str]]:
    """One scenario's table: rows of strings, header first."""
    rows = [
        [
            "planner",
            "success [95% CI]",
            "short route [95% Wilson CI] n",
            "mean length",
            "median time (ms)",
            "median checks",
            "Fisher p vs NCRRT",
        ]
    ]
    for p in planners:
        c: Cell | None = cells.get((scenario, p))
        if c is None:
            continue
        s = c.stats
        lo, hi = s["success_ci"]
        pv = s.get("fisher_ncrrt")
        rows.append(
            [
                p,
                f"{_f(s['success_rate'], 2)} [{_f(lo, 2)}, {_f(hi, 2)}]",
                f"{_f(s['short'], 2)} [{_f(s['short_ci'][0], 2)}, {_f(s['short_ci'][1], 2)}] "
                f"n={s['short_n']}",
                _f(s["length_mean"]),
                _f(float(np.median(c.times)) * 1e3, 2),
                _f(s["median_checks"]),
                "-" if pv is None else f"{pv:.3g}",
            ]
        )
    return rows


def findings(k1500: dict, checks: dict, budgets: dict, fractions: dict) -> list[str]:
    """Plain-words findings of the section, computed from the data."""
    out = []
    scen = [sc for sc in SHIPPED if (sc, "ncrrt") in k1500] + sorted(
        {k[0] for k in k1500} - set(SHIPPED)
    )
    for label, cells in (("at K = 1500", k1500), ("at the equal check budget", checks)):
        for sc in scen:
            base = cells.get((sc, "ncrrt"))
            if base is None:
                continue
            better = [
                p
                for (s2, p), c in cells.items()
                if s2 == sc
                and p != "ncrrt"
                and c.stats["short"] > base.stats["short"]
                and c.stats.get("fisher_ncrrt", 1.0) < 0.05
            ]
            worse = [
                p
                for (s2, p), c in cells.items()
                if s2 == sc
                and p != "ncrrt"
                and c.stats["short"] < base.stats["short"]
                and c.stats.get("fisher_ncrrt", 1.0) < 0.05
            ]
            best = max(
                (c for (s2, _), c in cells.items() if s2 == sc),
                key=lambda c: c.stats["short"] if c.solved else -1.0,
            )
            out.append(
                f"{sc} {label}: NCRRT took the short route on {base.stats['short']:.2f} of "
                f"its successful runs; {len(better)} planner(s) did significantly better "
                f"(Fisher p < 0.05): {', '.join(better) or 'none'}; {len(worse)} did "
                f"significantly worse: {', '.join(worse) or 'none'}. Best: {best.planner} "
                f"({best.stats['short']:.2f})."
            )
    beats = None
    for sc in scen:
        base = k1500.get((sc, "ncrrt"))
        if base is None:
            continue
        here = {
            p
            for (s2, p), c in k1500.items()
            if s2 == sc
            and c.stats["short"] > base.stats["short"]
            and c.stats.get("fisher_ncrrt", 1.0) < 0.05
        }
        beats = here if beats is None else beats & here
    if beats is not None:
        out.append(
            "Where NCRRT loses: at K = 1500, "
            + (", ".join(sorted(beats)) if beats else "no planner")
            + f" took the short route significantly more often than NCRRT on every one of "
            f"the {len(scen)} scenarios."
        )
    own = [k1500.get((sc, OWN)) for sc in scen]
    if all(c is not None for c in own) and own:
        short = [c.stats["short"] for c in own]
        succ = [c.stats["success_rate"] for c in own]
        t_own = [float(np.median(c.times)) for c in own]
        t_nc = [float(np.median(k1500[(sc, "ncrrt")].times)) for sc in scen]
        ok = min(short) >= OWN_SHORT and min(succ) >= OWN_SUCCESS
        fast = all(a <= b for a, b in zip(t_own, t_nc, strict=True))
        out.append(
            f"{OWN} at K = 1500: short-route fraction "
            + ", ".join(f"{v:.2f}" for v in short)
            + ", success "
            + ", ".join(f"{v:.2f}" for v in succ)
            + f" ({', '.join(scen)}): the target (short >= {OWN_SHORT}, success >= "
            f"{OWN_SUCCESS} on every scenario) is {'met' if ok else 'NOT met'}; its median "
            "time per plan is "
            + ", ".join(f"{a * 1e3:.2f} ms" for a in t_own)
            + " against NCRRT's "
            + ", ".join(f"{b * 1e3:.2f} ms" for b in t_nc)
            + (" (no more on every scenario)." if fast else " (MORE on some scenario).")
        )
    if fractions:
        nc = [v for (sc, p), v in fractions.items() if p == "ncrrt" and v[1]]
        if nc:
            inside = sum(v[0] for v in nc) / sum(v[1] for v in nc)
            pooled: dict[str, list[int]] = {}
            for (_, p), (k, n) in fractions.items():
                acc = pooled.setdefault(p, [0, 0])
                acc[0] += k
                acc[1] += n
            others = sorted(((p, k / n) for p, (k, n) in pooled.items() if n), key=lambda t: -t[1])
            out.append(
                f"Of NCRRT's special (narrow) targets in the replayed runs, {inside:.1%} fell "
                "inside a channel region; by planner, pooled over the scenarios: "
                + ", ".join(f"{p} {v:.1%}" for p, v in others)
                + "."
            )
    out.append(
        "Check budgets (the most collision checks an NCRRT run used at K = 1500): "
        + ", ".join(f"{sc} {n}" for sc, n in budgets.items())
        + "."
    )
    return out


# ---------------------------------------------------------------- figures
def special_targets(result: Any) -> np.ndarray:
    """The targets of a recorded run that its special samplers drew (not uniform, not
    the goal, not a miss that fell back)."""
    kinds = np.asarray(result.target_kinds, dtype=object)
    keep = np.array(
        [k not in PLAIN_KINDS and not str(k).endswith(("_miss", "_fallback")) for k in kinds],
        dtype=bool,
    )
    return np.asarray(result.targets)[keep] if len(kinds) else np.zeros((0, 2))


def _inside(points: np.ndarray, rects) -> np.ndarray:
    if len(points) == 0:
        return np.zeros(0, dtype=bool)
    m = np.zeros(len(points), dtype=bool)
    for x0, y0, x1, y1 in rects:
        m |= (
            (points[:, 0] >= x0)
            & (points[:, 0] <= x1)
            & (points[:, 1] >= y0)
            & (points[:, 1] <= y1)
        )
    return m


def replay_targets(
    scenarios: Sequence[str], planners: Sequence[str], *, seed: int = 0, seeds: int = REPLAY_SEEDS
) -> dict[tuple[str, str], np.ndarray]:
    """Special targets of the first `seeds` trials of each planner (default settings,
    K = 1500: the ``paper`` and ``narrow`` benches' settings), by (scenario, planner)."""
    out = {}
    for sc_name in scenarios:
        sc = load_scenario(sc_name)
        for p in planners:
            pts = []
            for s in trial_seeds(seed, seeds):
                r = plan(sc.map, sc.start, sc.goal, planner=p, seed=s, record_targets=True)
                pts.append(special_targets(r))
            got = np.concatenate(pts) if pts else np.zeros((0, 2))
            if len(got):
                out[(sc_name, p)] = got
    return out


def figure_targets(
    targets: dict, scenarios: Sequence[str], path: Path
) -> dict[tuple[str, str], tuple[int, int]]:
    """Scatter of each planner's special targets on each map, channel regions outlined;
    returns (inside, total) per (scenario, planner)."""
    plt = pyplot()
    planners = [p for p in suite_planners("narrow") if any(k[1] == p for k in targets)]
    fr = {}
    fig, axes = plt.subplots(
        len(scenarios),
        max(len(planners), 1),
        figsize=(2.4 * max(len(planners), 1), 2.5 * len(scenarios)),
        dpi=90,
        squeeze=False,
    )
    for i, sc_name in enumerate(scenarios):
        sc = load_scenario(sc_name)
        for j, p in enumerate(planners):
            ax = axes[i, j]
            draw_map(ax, sc.map)
            pts = targets.get((sc_name, p), np.zeros((0, 2)))
            ins = _inside(pts, sc.channels)
            fr[(sc_name, p)] = (int(ins.sum()), len(pts))
            if len(pts):
                ax.plot(
                    pts[~ins, 0], pts[~ins, 1], ".", color="tab:blue", markersize=1.5, alpha=0.4
                )
                ax.plot(pts[ins, 0], pts[ins, 1], ".", color="tab:green", markersize=2)
            for x0, y0, x1, y1 in sc.channels:
                ax.add_patch(
                    plt.Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="tab:red", lw=1.2)
                )
            share = ins.mean() if len(pts) else math.nan
            ax.set_title(f"{p}\n{sc_name}: {_f(share * 100, 1)}% of {len(pts)} in", fontsize=7)
            ax.set_xticks([])
            ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return fr


def figure_table7(cells: dict, scenarios: Sequence[str], path: Path) -> None:
    """Per scenario, each planner's short-route fraction with its Wilson interval, and the
    paper's Table 7 value (red x) beside the paper's planners."""
    plt = pyplot()
    planners = _order(cells)
    fig, axes = plt.subplots(
        1,
        len(scenarios),
        figsize=(3.2 * len(scenarios), 0.28 * len(planners) + 1.6),
        dpi=100,
        squeeze=False,
        sharey=True,
    )
    y = np.arange(len(planners))
    for ax, sc in zip(axes[0], scenarios, strict=True):
        for k, p in enumerate(planners):
            c = cells.get((sc, p))
            if c is None or not c.stats["short_n"]:
                continue
            v = c.stats["short"]
            lo, hi = c.stats["short_ci"]
            color = "tab:green" if p == OWN else ("tab:orange" if p == "ncrrt" else "tab:blue")
            ax.errorbar(v, k, xerr=[[v - lo], [hi - v]], fmt="o", color=color, ms=4, capsize=2)
            if p in PAPER and sc in SHIPPED:
                ax.plot(PAPER[p]["short"][SHIPPED.index(sc)], k, "x", color="tab:red", ms=7)
        ax.set_xlim(-0.02, 1.02)
        ax.set_title(sc, fontsize=9)
        ax.set_xlabel("short-route fraction", fontsize=8)
        ax.grid(axis="x", alpha=0.3)
    axes[0, 0].set_yticks(y)
    axes[0, 0].set_yticklabels(planners, fontsize=7)
    axes[0, 0].invert_yaxis()
    fig.suptitle(
        "Table 7 at K = 1500: ours (dot, 95% Wilson interval), the paper's (red x)", fontsize=9
    )
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


# ---------------------------------------------------------------- the section
def add_section(
    db: str | Path, out: str | Path, *, paper_bench: str = "paper", seed: int = 0
) -> list[str]:
    """Append the "Beyond the paper" section (and its figures) to the report in `out`;
    returns its findings."""
    db, out = Path(db), Path(out)
    k1500, checks, budgets = _cells(db, paper_bench)
    scenarios = [s for s in SHIPPED if any(k[0] == s for k in k1500)]
    planners = _order(k1500)
    special = [
        p for p in planners if p not in ("rrt-basic", "rrt-goal-bias")
    ]  # planners whose schedule has a special draw
    targets = replay_targets(scenarios, special, seed=seed)
    fractions = figure_targets(targets, scenarios, out / FIGURES[0])
    figure_table7(k1500, scenarios, out / FIGURES[1])
    words = findings(k1500, checks, budgets, fractions)
    frac_rows = [["planner", *scenarios]]
    for p in [q for q in planners if any((sc, q) in fractions for sc in scenarios)]:
        row = [p]
        for sc in scenarios:
            k, n = fractions.get((sc, p), (0, 0))
            row.append(f"{_f(k / n if n else math.nan, 3)} ({k} of {n})")
        frac_rows.append(row)
    blocks: list[tuple[str, list[list[str]] | None, str | None]] = []
    for sc in scenarios:
        blocks.append((f"{sc}, K = 1500", scenario_table(k1500, sc, planners), None))
    for sc in scenarios:
        blocks.append(
            (
                f"{sc}, equal budget of {budgets.get(sc, '-')} collision checks "
                "(max_checks; iterations unbounded)",
                scenario_table(checks, sc, _order(checks)),
                None,
            )
        )
    blocks.append(
        (
            f"Special targets inside channel regions (first {REPLAY_SEEDS} seeds per planner "
            "and scenario, replayed with record_targets)",
            frac_rows,
            None,
        )
    )
    blocks.append(
        ("Where the special targets land (green: inside a channel region)", None, FIGURES[0])
    )
    blocks.append(("Table 7 as a picture", None, FIGURES[1]))
    intro = (
        "Every built-in planner on the shipped scenarios: at the paper's K = 1500 (the "
        "paper's planners from bench `paper`, the others from bench `narrow`, same seeds) "
        "and at an equal collision-check budget per scenario (benches `checks-*`). Path "
        "statistics over successful runs; Fisher's exact test compares each planner's "
        "short-route fraction with NCRRT's on the same bench."
    )
    md = ["", "## Beyond the paper", "", intro, "", "### Findings", ""]
    md += [f"- {w}" for w in words] + [""]
    parts = [f"<h2>Beyond the paper</h2><p>{html.escape(intro)}</p><h3>Findings</h3><ul>"]
    parts += [f"<li>{html.escape(w)}</li>" for w in words] + ["</ul>"]
    for title, rows, fig in blocks:
        md += [f"### {title}", ""]
        parts.append(f"<h3>{html.escape(title)}</h3>")
        if rows is not None:
            md += [_md_table(rows), ""]
            parts.append(_html_table(rows))
        if fig is not None:
            md += [f"![{title}]({fig})", ""]
            parts.append(_html_figure(out, title, fig))
    with open(out / "report.md", "a") as f:
        f.write("\n".join(md) + "\n")
    page = (out / "report.html").read_text()
    cut = page.rfind("</body>")
    page = page[:cut] + "".join(parts) + page[cut:] if cut >= 0 else page + "".join(parts)
    (out / "report.html").write_text(page)
    # the arena page again, now over the benches of this section too
    write_arena_page(out, db, lambda msg: None)
    return words


__all__ = ["add_section", "check_budgets", "extra_planners", "run_beyond", "special_targets"]
