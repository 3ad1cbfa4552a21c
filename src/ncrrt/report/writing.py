"""The writing helpers every report shares (the paper's, the generic one and the "beyond
the paper" section): number formats, markdown and HTML tables, embedded figures, one
figure list of (title, file, draw), the stacked route histograms, and the writer that
builds a report in a temporary folder and moves it into place."""

from __future__ import annotations

import base64
import html
import math
import os
import re
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from .. import db as D
from ..errors import EnvironmentProblem, InputError
from ..plot import pyplot
from ..scenario import SHIPPED


def anyangle_reference(key: str) -> float | None:
    """The any-angle reference length (Lazy Theta*, `ncrrt.gridsearch.reference_length`)
    from a scenario's start to its goal, on a grid map; None off grid maps, without a
    path, or when its file has moved since the bench. Deterministic: the same map, start
    and goal give the same length."""
    from ..gridsearch import reference_length
    from ..maps import GridMap
    from ..scenario import load_scenario

    try:
        sc = load_scenario(key)
    except InputError:
        return None
    if not isinstance(sc.map, GridMap):
        return None
    return reference_length(sc.map, sc.start, sc.goal)


class Figure(NamedTuple):
    """One figure of a report: its title, its file name and how to draw it there."""

    title: str
    file: str
    draw: Callable[[Path], Any]


#: the arena page (`ncrrt.arena`) written beside every report, and the line that links it
ARENA_PAGE = "arena.html"
ARENA_LINK = (
    "Explore every run of this database, filtered, compared and zoomed, in one "
    "self-contained page opened from disk: "
)


def arena_link_md() -> str:
    return f"{ARENA_LINK}[{ARENA_PAGE}]({ARENA_PAGE})."


def arena_link_html() -> str:
    return f'<p>{html.escape(ARENA_LINK)}<a href="{ARENA_PAGE}">{ARENA_PAGE}</a>.</p>'


def write_arena_page(work: Path, db: Path, log) -> None:
    """The arena page of `db` (every bench of it) into folder `work`."""
    from ..arena import write_arena

    log(f"report: writing the arena page {ARENA_PAGE}")
    write_arena(db, work / ARENA_PAGE, force=True, log=log)


def draw_figures(work: Path, figures: list[Figure], log) -> None:
    """Draw every figure of `figures` into folder `work`, in order."""
    for f in figures:
        log(f"report: drawing {f.title}")
        f.draw(work / f.file)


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


def _f(x: float, digits: int = 0) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def _g(x: float) -> str:
    """A length to four significant figures (whole numbers from 1,000)."""
    return f"{x:#.4g}" if abs(x) < 1e3 else f"{x:.0f}"


def _q(x: np.ndarray, q: float) -> float:
    return float(np.quantile(x, q)) if len(x) else math.nan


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
