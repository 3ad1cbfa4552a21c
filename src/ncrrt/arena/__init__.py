"""One self-contained HTML page that explores a results database.

`write_arena(db, out)` writes a single HTML file that a person opens from disk: no
server, no network. Every script and style is inlined (Vega and Vega-Lite, shipped
minified in ``vendor/`` with their licences, and the page's own ``page.js``); the
database's runs are embedded as columns of numbers (4 significant figures for real
columns), gzip-compressed and base64-encoded, and the browser inflates them with its
own ``DecompressionStream``.

The page answers what Planner Arena (OMPL's viewer) answers: problem, attribute (every
numeric column of ``runs``), planners and version; box plots (log scale, outliers
hidden or shown); the empirical CDF; raw against simplified values side by side; enum
and boolean columns as stacked bars; missing values per planner; experiment parameters
(the bench of an experiment) as facets; the progress of anytime planners (mean best
cost over time with a 95% band); attributes across versions; the setup and planner
settings. And what it lacks: success rates with Wilson intervals, time to success as a
Kaplan-Meier curve (runs that hit the budget are censored), pairwise tests against a
chosen baseline (Fisher's exact test for success and route, the Mann-Whitney rank test
for an attribute, with effect sizes), and a run's stored path on its map, with the
tree for a sample of runs replayed at export.

Queries: db.py owns every query ncrrt makes; the read-only ones here (`_tables`)
belong there once its owner moves them.
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import gzip
import io
import json
import math
import sys
import time
from collections import defaultdict
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from .. import __version__ as _ncrrt_version
from .. import db as D
from ..errors import InputError

#: the scripts inlined into every page, in load order (vendor/: upstream's minified
#: builds, BSD-3-Clause, licences beside them)
SCRIPTS = ("vendor/vega.min.js", "vendor/vega-lite.min.js", "page.js")
#: runs whose stored path the page can draw: the first trials of each (experiment,
#: planner config) while their points add up to at most this many
PATH_POINTS = 200_000
#: runs replayed at export per (experiment, planner config) for a tree picture, and at most
#: this many pictures in all
PICTURES = 1
MAX_PICTURES = 40
#: progress is resampled on this many times per (experiment, planner config)
PROGRESS_STEPS = 80
#: columns of ``runs`` that identify a run rather than measure it
ID_COLUMNS = ("id", "experimentid", "plannerid", "seed", "path")
#: a raw attribute and its value after simplification (Planner Arena's pairs)
SIMPLIFIED = {
    "solution_length": "simplified_solution_length",
    "solution_smoothness": "simplified_solution_smoothness",
    "solution_clearance": "simplified_solution_clearance",
    "solution_segments": "simplified_solution_segments",
    "correct_solution": "simplified_correct_solution",
    "correct_solution_strict": "simplified_correct_solution_strict",
}


# ---------------------------------------------------------------- reading
def _tables(con) -> dict[str, Any]:
    """Every table of the database the page shows, as plain Python values."""
    from .. import db as D

    return D.arena_tables(con)


def _kind(sql_type: str) -> str:
    if sql_type.startswith("ENUM"):
        return "enum"
    if sql_type.startswith("BOOL"):
        return "bool"
    if sql_type.startswith("INT"):
        return "int"
    return "real"


def _column(values: tuple, kind: str) -> list:
    """A column of runs as the page holds it: integers as they are, real numbers to 4
    significant figures (each the float nearest its 4-digit decimal, so JSON writes it
    short), NULL and non-finite values as None."""
    if kind != "real":
        return [None if v is None else int(v) for v in values]
    a = np.array(values, dtype=float)  # None -> nan
    out = np.full(len(a), np.nan)
    ok = np.isfinite(a) & (a != 0)
    e = np.floor(np.log10(np.abs(a[ok]))).astype(int)
    v = a[ok]
    big = e >= 3  # round to a whole multiple of 10**(e-3): an exact product
    small = ~big  # else round(v * 10**(3-e)) / 10**(3-e): an exact quotient, correctly rounded
    r = np.empty(len(v))
    r[big] = np.round(v[big] / 10.0 ** (e[big] - 3)) * 10.0 ** (e[big] - 3)
    r[small] = np.round(v[small] * 10.0 ** (3 - e[small])) / 10.0 ** (3 - e[small])
    out[ok] = r
    out[np.isfinite(a) & (a == 0)] = 0.0
    return [None if x != x else x for x in out.tolist()]


def _scenario_info(key: str) -> dict[str, Any]:
    """What the page draws a run's path on: a grid map's picture (a PNG of at most 480
    px a side, free white, obstacles black) and its frame, or for a space without a map
    the bounds of its first two coordinates."""
    from ..maps import GridMap
    from ..scenario import load_scenario

    try:
        sc = load_scenario(key)
    except InputError as e:
        return {"label": key if len(key) < 60 else key[:57] + "...", "note": str(e)}
    space = sc.map
    info: dict[str, Any] = {
        "label": sc.name,
        "channels": [[float(v) for v in c] for c in sc.channels],
    }
    grid = space if isinstance(space, GridMap) else getattr(space, "map", None)
    if isinstance(grid, GridMap):
        info.update(_map_picture(grid))
        info["space"] = "grid" if grid is space else "footprint"
    else:
        info["space"] = type(space).__name__
        info["lo"] = [float(v) for v in np.asarray(space.lo)[:2]]
        info["hi"] = [float(v) for v in np.asarray(space.hi)[:2]]
    if not sc.is_query_scenario:
        info["start"] = [float(v) for v in np.asarray(sc.start)]
        info["goal"] = [float(v) for v in np.asarray(sc.goal)]
    return info


def _map_picture(m) -> dict[str, Any]:
    from PIL import Image

    shade = np.where(m.blocked, np.uint8(0), np.uint8(255))
    k = max(1, -(-max(shade.shape) // 480))
    if k > 1:  # each block keeps its darkest cell, so no wall disappears
        r, c = -(-shade.shape[0] // k), -(-shade.shape[1] // k)
        pad = np.full((r * k, c * k), 255, np.uint8)
        pad[: shade.shape[0], : shade.shape[1]] = shade
        shade = pad.reshape(r, k, c, k).min(axis=(1, 3))
    # row 0 of `blocked` is y = lo: a y-down (pixel) map is drawn as it is, a y-up one flipped
    img = Image.fromarray(shade if not m.y_up else shade[::-1])
    buf = io.BytesIO()
    img.convert("1").save(buf, format="PNG", optimize=True)
    lo, hi = np.asarray(m.lo, float), np.asarray(m.hi, float)
    return {
        "png": base64.b64encode(buf.getvalue()).decode(),
        "lo": lo[:2].tolist(),
        "hi": hi[:2].tolist(),
        "y_up": bool(m.y_up),
        "units": m.units,
    }


def _progress(runs_cfg: dict, progress_rows: list[tuple]) -> list[dict[str, Any]]:
    """Per (experiment, planner config) with progress: times, and per attribute (best
    cost, iterations) the mean over the runs that have a value by then, its 95% band
    (mean +- 1.96 standard errors) and how many runs that is."""
    by_run: dict[int, list[tuple]] = defaultdict(list)
    for rid, t, k, c in progress_rows:
        by_run[int(rid)].append((float(t), k, c))
    groups: dict[tuple[int, int], list[int]] = defaultdict(list)
    for rid in by_run:
        if rid in runs_cfg:
            groups[runs_cfg[rid]].append(rid)
    out = []
    for (exp, cfg), rids in sorted(groups.items()):
        tmax = max(by_run[r][-1][0] for r in rids)
        grid = np.linspace(0.0, tmax, PROGRESS_STEPS) if tmax > 0 else np.zeros(1)
        grid = np.array([float(f"{t:.4g}") for t in grid])  # the times the page shows
        grid[-1] = tmax  # and the last one exact: every run's final value
        entry: dict[str, Any] = {
            "experiment": exp,
            "planner": cfg,
            "runs": len(rids),
            "time": grid.tolist(),
        }
        for i, attr in ((1, "iterations"), (2, "best_cost")):
            vals = np.full((len(rids), len(grid)), np.nan)
            for j, r in enumerate(rids):
                pts = [(t, v[i - 1]) for t, *v in by_run[r] if v[i - 1] is not None]
                if not pts:
                    continue
                ts = np.array([p[0] for p in pts])
                vs = np.array([float(p[1]) for p in pts])
                idx = np.searchsorted(ts, grid, side="right") - 1  # the last value by then
                vals[j] = np.where(idx >= 0, vs[np.clip(idx, 0, None)], np.nan)
            n = np.sum(np.isfinite(vals), axis=0)
            with np.errstate(invalid="ignore", divide="ignore"):
                total = np.nansum(vals, axis=0)
                mean = np.where(n > 0, total / np.maximum(n, 1), np.nan)
                dev = np.where(np.isfinite(vals), vals - mean, 0.0)
                sd = np.sqrt(np.sum(dev**2, axis=0) / np.maximum(n - 1, 1))
                half = np.where(n > 1, 1.959963984540054 * sd / np.sqrt(np.maximum(n, 1)), np.nan)
            entry[attr] = {
                "mean": [_r(v) for v in mean],
                "lo": [_r(m - h) for m, h in zip(mean, half, strict=True)],
                "hi": [_r(m + h) for m, h in zip(mean, half, strict=True)],
                "n": n.astype(int).tolist(),
            }
        out.append(entry)
    return out


def _r(x: float) -> float | None:
    return float(f"{x:.4g}") if math.isfinite(x) else None


def _pictures(db: Path, runs: list[dict], per: int, most: int, log) -> dict[str, str]:
    """The tree and path of the first `per` trials of each (experiment, planner config),
    replayed from their seeds and drawn small: run id -> PNG (base64). A run whose
    scenario cannot be loaded any more is skipped."""
    if per <= 0 or most <= 0:
        return {}
    from ..plot import draw, pyplot
    from ..stored import replay_run

    chosen: dict[tuple[int, int], list[dict]] = defaultdict(list)
    for r in sorted(runs, key=lambda r: (r["experimentid"], r["plannerid"], r["trial"])):
        key = (r["experimentid"], r["plannerid"])
        if len(chosen[key]) < per:
            chosen[key].append(r)
    picked = [r for group in chosen.values() for r in group][:most]
    plt = pyplot()
    out = {}
    for r in picked:
        try:
            sc, result = replay_run(db, int(r["id"]))
        except InputError as e:
            log(f"arena: run {r['id']} not drawn: {e}")
            continue
        fig, ax = plt.subplots(figsize=(3.4, 3.4), dpi=80)
        draw(sc.map, result, ax, title=f"run {r['id']} (trial {r['trial']}), replayed")
        ax.set_xticks([])
        ax.set_yticks([])
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format="png")
        plt.close(fig)
        out[str(r["id"])] = base64.b64encode(buf.getvalue()).decode()
    return out


def collect(
    db: str | Path, *, pictures: int = PICTURES, max_pictures: int = MAX_PICTURES, log=None
) -> dict[str, Any]:
    """Everything the page shows, as one JSON-able mapping."""
    log = log or (lambda msg: None)
    path = Path(db)
    con = D.open_for_reading(path)
    try:
        t = _tables(con)
    finally:
        con.close()
    ecols, erows = t["experiments"]
    experiments = [dict(zip(ecols, r, strict=True)) for r in erows]
    if not experiments:
        raise InputError(f"{path} holds no experiments")
    scen = {}
    for e in experiments:
        if e["scenario"] not in scen:
            scen[e["scenario"]] = _scenario_info(e["scenario"])
        with contextlib.suppress(json.JSONDecodeError):  # a setup that is not JSON: as text
            e["setup"] = json.loads(e["setup"]) if e["setup"] else None
    pcols, prows = t["planners"]
    planners = [dict(zip(pcols, r, strict=True)) for r in prows]
    names = defaultdict(int)
    for p in planners:
        names[p["name"]] += 1
    for p in planners:  # one label per config: the name, with the id when it has several
        p["label"] = p["name"] if names[p["name"]] == 1 else f"{p['name']} #{p['id']}"
        p["settings_json"] = json.loads(p["settings_json"])
    rcols, rrows = t["runs"]
    by_col = dict(zip(rcols, zip(*rrows, strict=True), strict=True)) if rrows else {}
    kinds = {c: _kind(t["kinds"].get(c, "")) for c in rcols}
    columns, empty = [], []
    for c in rcols:
        if c in ID_COLUMNS:
            continue
        if all(v is None for v in by_col.get(c, ())):
            empty.append(c)
            continue
        columns.append({"name": c, "kind": kinds[c]})
    keep = ["id", "experimentid", "plannerid", *(c["name"] for c in columns)]
    data = {c: _column(by_col.get(c, ()), kinds.get(c, "int")) for c in keep}
    dicts = [
        {k: by_col[k][i] for k in ("id", "experimentid", "plannerid", "trial", "path")}
        for i in range(len(rrows))
    ]
    # stored paths: the first trials of every (experiment, config) while they fit
    paths = _paths(dicts)
    runs_cfg = {int(r["id"]): (int(r["experimentid"]), int(r["plannerid"])) for r in dicts}
    enums: dict[str, dict[str, str]] = defaultdict(dict)
    for name, value, desc in t["enums"][1]:
        enums[name][str(value)] = desc
    return {
        "database": path.name,
        "made": time.strftime("%Y-%m-%d %H:%M:%S"),
        "ncrrt": _ncrrt_version,
        "experiments": experiments,
        "scenarios": scen,
        "planners": planners,
        "enums": enums,
        "columns": columns,
        "empty_columns": empty,
        "runs": data,
        "paths": paths,
        "progress": _progress(runs_cfg, t["progress"][1]),
        "pictures": _pictures(path, dicts, pictures, max_pictures, log),
    }


def _paths(runs: list[dict]) -> dict[str, list]:
    by: dict[tuple[int, int], list[dict]] = defaultdict(list)
    for r in runs:
        if r.get("path"):
            by[(r["experimentid"], r["plannerid"])].append(r)
    parsed = {}
    for group in by.values():
        group.sort(key=lambda r: r["trial"])
    depth, total, more = 0, 0, True
    while more:  # round by round: trial rank 0 of every group, then rank 1, ...
        more = False
        for group in by.values():
            if depth >= len(group):
                continue
            more = True
            r = group[depth]
            pts = json.loads(r["path"])
            if not pts:
                continue
            if total + len(pts) > PATH_POINTS:
                return parsed
            total += len(pts)
            parsed[str(r["id"])] = [[round(float(v), 3) for v in p] for p in pts]
        depth += 1
    return parsed


# ---------------------------------------------------------------- writing
def _asset(name: str) -> str:
    return resources.files(__package__).joinpath(name).read_text(encoding="utf-8")


def _script(text: str) -> str:
    # a script's text may not hold "</script"; the vendored builds do not, ours neither
    if "</script" in text.lower():
        raise ValueError("a script to inline holds '</script'")
    return f"<script>{text}</script>"


def render(payload: dict[str, Any]) -> str:
    """The page of `payload` (`collect`) as one HTML string."""
    blob = json.dumps(payload, separators=(",", ":"), allow_nan=False).encode()
    packed = base64.b64encode(gzip.compress(blob, compresslevel=6, mtime=0)).decode()
    title = f"ncrrt arena: {payload['database']}"
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f"<title>{_escape(title)}</title>"
        f"<style>{_asset('page.css')}</style></head><body>"
        f"{_asset('page.html')}"
        f'<script id="arena-data" type="application/octet-stream">{packed}</script>'
        + "".join(_script(_asset(s)) for s in SCRIPTS)
        + "</body></html>"
    )


def _escape(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def write_arena(
    db: str | Path,
    out: str | Path | None = None,
    *,
    pictures: int = PICTURES,
    force: bool = False,
    log=None,
) -> Path:
    """Write the arena page of `db` to `out` (default: beside the database, its name
    with ``.arena.html``); returns the file. An existing file is refused unless `force`."""
    db = Path(db)
    out = Path(out) if out is not None else db.with_suffix(".arena.html")
    if out.exists() and not force:
        raise InputError(f"{out} exists; pass --force to overwrite it")
    if out.is_dir():
        raise InputError(f"--out {out} is a folder; give a file name")
    payload = collect(db, pictures=pictures, log=log)
    page = render(payload)
    tmp = out.with_name(f".{out.name}.partial")
    tmp.write_text(page, encoding="utf-8")
    tmp.replace(out)
    return out


# ---------------------------------------------------------------- command line
def add_arena_command(subparsers) -> argparse.ArgumentParser:
    """Add ``arena DB [--out FILE]`` to an argparse sub-parser collection; its handler is
    `arena_command` (set as the parser's default ``handler``)."""
    p = subparsers.add_parser(
        "arena",
        help="one self-contained HTML page to explore a results database",
        description="Write one HTML file that explores a results database in the browser, "
        "opened from disk, with no server and no network: box plots, CDFs, status, "
        "progress, versions, success with Wilson intervals, Kaplan-Meier time to success, "
        "tests against a baseline planner, and each run's path on its map.",
    )
    p.add_argument("db", metavar="DB")
    p.add_argument("--out", metavar="FILE", help="the page (default DB with .arena.html)")
    p.add_argument(
        "--pictures",
        type=int,
        default=PICTURES,
        metavar="N",
        help=f"replay the first N trials of each planner and experiment to draw their trees "
        f"(default {PICTURES}; at most {MAX_PICTURES} in all; 0: none)",
    )
    p.add_argument("--force", action="store_true", help="overwrite FILE")
    p.set_defaults(handler=arena_command)
    return p


def arena_command(args) -> int:
    """The handler of ``ncrrt arena``."""
    t = time.perf_counter()
    out = write_arena(args.db, args.out, pictures=args.pictures, force=args.force)
    size = out.stat().st_size
    print(f"arena page written to {out} ({size / 1e6:.2f} MB, {time.perf_counter() - t:.1f} s)")
    return 0


def main(argv=None) -> int:
    """``python -m ncrrt.arena DB [--out FILE]``."""
    parser = argparse.ArgumentParser(prog="python -m ncrrt.arena")
    sub = parser.add_subparsers(dest="command")
    add_arena_command(sub)
    args = parser.parse_args(["arena", *(sys.argv[1:] if argv is None else argv)])
    try:
        return args.handler(args)
    except InputError as e:
        print(f"ncrrt arena: error: {e}", file=sys.stderr)
        return 2


__all__ = ["add_arena_command", "arena_command", "collect", "render", "write_arena"]
