"""Issue 18: does the default deliver a path on every map, within its budget?

    python benchmarks/bench_defaults.py                  # the table (about 15 min, 2 cores)
    python benchmarks/bench_defaults.py --quick          # 9 maps, 10 queries: a smoke run
    python benchmarks/bench_defaults.py --choose         # the slice and step-rule data
    python benchmarks/bench_defaults.py --cspace         # the C-space and box defaults
    python benchmarks/bench_defaults.py --no-path        # only the "no path" check (seconds)
    python benchmarks/bench_defaults.py --reference-cost # the any-angle reference's cost
    python benchmarks/bench_defaults.py --maps fresh --only maze
    python benchmarks/bench_defaults.py --compact benchmarks/records/results_defaults.txt

The maps: issue 18's fresh set (benchmarks/mapgen.py: 1-, 2- and 3-cell mazes up to
511 x 511, rooms joined by 1-cell doors, random cells and blocks, an office with strips
along the walls, small pockets), every set of benchmarks/bench_maps.py (the two tuning
sets and both fresh sets of issue 9) and the paper's four scenarios (pixel maps). Each
map gets 30 connected queries (cell centres of its largest component; the pockets map's
start or end inside pockets; the demo rooms map's own 20 .scen queries and 10 more).
Query i runs with seed i.

Per map and configuration: success with its 95% Wilson interval, the median and 95th
percentile of the wall time of one ``ncrrt.plan`` call (compiled code warmed up first),
and the median path length over the octile optimum (A* over the 8-connected cell
centres, `ncrrt.octile_path`; any-angle paths are shorter than it, below 1). The
configurations: the default (``plan(m, start, goal, seed=i)``, nothing else), and
rrt-connect and rrt-blossom-connect alone with the default's step (`grid_step`) and its
budget (``max_time`` = `DEFAULT_MAX_TIME`, iterations open). "fallback" is the share of
the default's queries the complete planner answered. Every found path is checked with
the map's exact motion check. Last, the default on queries between different components
of a 512 x 512 map (the answer must be "infeasible", in under 0.1 s).

Maps are shared out to two worker processes (``--workers``); times are measured in the
workers, on a machine shared with other work, so they are a loaded machine's times.

--choose gives the data the rule was chosen by (module docs of `ncrrt.defaults`): per
map, for each query, the iterations each slice candidate needs (rrt-blossom-connect up
to 5,000, with and without the step rule ``min_step`` = one cell; rrt-connect up to
20,000) and its time, and lazy-theta's time; from these, the pooled median, 95th
percentile and mean time of the rule "candidate for S iterations, then lazy-theta" for
several S (a failed slice costs its measured time per iteration x S), S = 0 being
lazy-theta alone.

--cspace: each shipped C-space scenario (arms, the piano) and two box spaces (a slit in
2-D, a narrow passage in 3-D), 20 seeds each, rrt-connect, rrt-blossom-connect and the
paper's ncrrt at the default budget.
"""

from __future__ import annotations

import argparse
import itertools
import math
import statistics
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_maps
import mapgen

import ncrrt
from ncrrt.defaults import DEFAULT_MAX_TIME, grid_step
from ncrrt.stats import wilson

N_QUERIES = 30
CONFIGS = ("default", "rrt-connect", "rrt-blossom-connect")
QUICK = ("maze-127-1", "rooms-128-9", "pockets", "office", "scenario1", "random-32-32-20")


# ---------------------------------------------------------------- the maps
def all_maps(folder: Path, n: int, which: str = "all") -> dict:
    """name -> (GridMap, queries), in the order of the module docs."""
    out = {}
    if which in ("all", "fresh"):
        out.update({f"[18] {k}": v for k, v in mapgen.draw(folder, n).items()})
    if which in ("all", "old"):
        sets = {
            "tuning": bench_maps.tuning_maps,
            "held-out": bench_maps.held_out_maps,
            "fresh": bench_maps.fresh_maps,
            "fresh2": bench_maps.fresh2_maps,
        }
        rng = np.random.default_rng(2)
        for label, make in sets.items():
            sub = folder / label
            sub.mkdir(exist_ok=True)
            for k, m in make(sub).items():
                if isinstance(m, tuple):  # its own .scen queries, topped up to n
                    m, qs = m
                    qs = list(qs) + mapgen.queries(m, max(0, n - len(qs)), rng)
                else:
                    qs = mapgen.queries(m, n, rng)
                out[f"[{label}] {k}"] = (m, qs)
        for i in range(1, 5):
            sc = ncrrt.load_scenario(f"scenario{i}")
            out[f"[paper] scenario{i} (image, px)"] = (sc.map, mapgen.queries(sc.map, n, rng))
    return out


# ---------------------------------------------------------------- one map
def _config_params(m, config: str) -> dict:
    if config == "default":
        return {}
    return {"step": grid_step(m), "max_time": DEFAULT_MAX_TIME}


def _valid(m, path) -> bool:
    return all(m.motion_free(a, b) for a, b in itertools.pairwise(path))


def run_map(item) -> dict:
    """Every configuration on one map: per-query rows."""
    name, m, qs, configs = item
    ncrrt.plan(m, qs[0][0], qs[0][1], seed=0)  # compile or load everything first
    for c in configs[1:]:
        ncrrt.plan(m, qs[0][0], qs[0][1], planner=c, seed=0, **_config_params(m, c))
    ncrrt.octile_path(m, qs[0][0], qs[0][1])
    optimum = [ncrrt.octile_path(m, s, g).length for s, g in qs]
    rows = {}
    for c in configs:
        out = []
        for i, (s, g) in enumerate(qs):
            planner = None if c == "default" else c
            t0 = time.perf_counter()
            r = ncrrt.plan(m, s, g, planner=planner, seed=i, **_config_params(m, c))
            wall = time.perf_counter() - t0
            stages = r.chosen_by["stages"] if r.chosen_by else []
            out.append(
                {
                    "ok": r.success,
                    "valid": r.success and _valid(m, r.path),
                    "wall": wall,
                    "ratio": r.length / optimum[i] if r.success and optimum[i] > 0 else math.nan,
                    "fallback": len(stages) > 1 and stages[-1]["planner"] == "lazy-theta",
                    "planner": r.planner,
                }
            )
        rows[c] = out
    return {"name": name, "cells": f"{m.cols} x {m.rows}", "rows": rows}


def _pct(xs, q) -> float:
    return float(np.percentile(xs, q)) if xs else math.nan


def table_row(name, cells, config, rows) -> str:
    n = len(rows)
    ok = sum(r["ok"] for r in rows)
    lo, hi = wilson(ok, n)
    walls = [1000 * r["wall"] for r in rows]
    ratios = [r["ratio"] for r in rows if r["ok"]]
    bad = sum(r["ok"] and not r["valid"] for r in rows)
    fb = sum(r["fallback"] for r in rows)
    ratio = f"{statistics.median(ratios):.3f}" if ratios else "-"
    extra = f" {fb}/{n}" if config == "default" else " -"
    return (
        f"| {name} | {cells} | {config} | {ok}/{n} = {100 * ok / n:.0f}% "
        f"[{100 * lo:.0f}, {100 * hi:.0f}] | {statistics.median(walls):.1f} | "
        f"{_pct(walls, 95):.1f} | {ratio} |{extra} | {bad} |"
    )


def no_path_check(folder: Path) -> str:
    """The default on 30 queries whose start and goal lie in different components of a
    512 x 512 map (a wall down the middle of random cells)."""
    rng = np.random.default_rng(7)
    b = mapgen.random_cells(512, 0.2, rng)
    b[:, 255:257] = True
    m = ncrrt.load_map(mapgen.write_movingai(folder, b, "split-512"))
    from scipy import ndimage

    labels, _ = ndimage.label(~m.blocked)

    def largest(side):
        counts = np.bincount(side[side > 0].ravel())
        return np.argwhere(labels == int(np.argmax(counts)))

    left, right = largest(labels[:, :255]), largest(labels[:, 257:])
    qs = []
    for _ in range(30):
        r0, c0 = left[rng.integers(len(left))]
        r1, c1 = right[rng.integers(len(right))]
        qs.append((m.cell_center(c0, r0), m.cell_center(c1, r1)))
    ncrrt.plan(np.zeros((4, 4), bool), (0.5, 0.5), (3.5, 3.5))  # compiled code loaded first
    walls, status = [], set()
    for i, (s, g) in enumerate(qs):
        t0 = time.perf_counter()
        r = ncrrt.plan(m, s, g, seed=i)
        walls.append(time.perf_counter() - t0)
        status.add(r.status.label)
    return (
        f"no path (512 x 512, start and goal in different components, 30 queries): "
        f"statuses {sorted(status)}; wall time of the first (the map's components found "
        f"then) {1000 * walls[0]:.2f} ms, of the others median "
        f"{1000 * statistics.median(walls[1:]):.3f} ms, max {1000 * max(walls[1:]):.3f} ms"
    )


def reference_cost() -> str:
    """What the bench's any-angle reference (`ncrrt.gridsearch.reference_length`, once per
    query) costs beside the optimum it already computes (`ncrrt.routes.shortest_route`):
    10 queries on a 511 x 511 1-cell maze and on 512 x 512 random cells."""
    from ncrrt.gridsearch import reference_length
    from ncrrt.routes import shortest_route

    rng = np.random.default_rng(1)
    reference_length(ncrrt.GridMap(np.zeros((4, 4), bool)), (0.5, 0.5), (3.5, 3.5))
    out = []
    for name, b in (
        ("maze-511-1", mapgen.maze(255, 1, rng)),
        ("random-512-cells-20", mapgen.random_cells(512, 0.2, rng)),
    ):
        m = ncrrt.GridMap(b)
        ref, opt = [], []
        for s, g in mapgen.queries(m, 10, rng):
            t0 = time.perf_counter()
            reference_length(m, s, g)
            ref.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            shortest_route(m, s, g)
            opt.append(time.perf_counter() - t0)
        out.append(
            f"{name}: reference_length median {1e3 * statistics.median(ref):.1f} ms (max "
            f"{1e3 * max(ref):.1f}); shortest_route median {1e3 * statistics.median(opt):.1f} ms"
        )
    return "\n".join(out)


def bench_table(maps: dict, configs, workers: int) -> None:
    print(
        "| map | cells | configuration | success [95% Wilson] | median ms | p95 ms "
        "| median length / octile | fallback | invalid |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    items = [(k, m, qs, configs) for k, (m, qs) in maps.items()]
    below = {c: [] for c in configs}
    pooled = {c: [] for c in configs}
    with ProcessPoolExecutor(workers) as ex:
        for res in ex.map(run_map, items):
            for c in configs:
                rows = res["rows"][c]
                print(table_row(res["name"], res["cells"], c, rows), flush=True)
                pooled[c] += rows
                if sum(r["ok"] for r in rows) < math.ceil(0.99 * len(rows)):
                    below[c].append(res["name"])
    print()
    for c in configs:
        rows = pooled[c]
        ok = sum(r["ok"] for r in rows)
        walls = [1000 * r["wall"] for r in rows]
        print(
            f"{c}: {ok}/{len(rows)} queries solved; median {statistics.median(walls):.1f} ms, "
            f"p95 {_pct(walls, 95):.1f} ms, max {max(walls):.1f} ms; maps below 99%: "
            f"{len(below[c])} of {len(maps)}" + (f" ({', '.join(below[c])})" if below[c] else "")
        )


# ---------------------------------------------------------------- choosing the rule
#: the slice's candidates: label -> (planner, extra parameters, iterations measured up to)
VARIANTS = {
    "blossom": ("rrt-blossom-connect", {}, 5000),
    "blossom+rule": ("rrt-blossom-connect", {"min_step": "cell"}, 5000),
    "connect": ("rrt-connect", {}, 20000),
}
SLICES = (0, 250, 500, 1000, 2000, 5000, 10000, 20000)


def choose_map(item) -> dict:
    """Per query and slice candidate (`VARIANTS`): the iterations it needs for a path (or
    None within its limit), its time per iteration and its time; and lazy-theta's time."""
    name, m, qs = item
    step = grid_step(m)
    for planner, _, _ in VARIANTS.values():
        ncrrt.plan(m, qs[0][0], qs[0][1], planner=planner, seed=0, step=step, max_iterations=2)
    ncrrt.plan(m, qs[0][0], qs[0][1], planner="lazy-theta")
    out = []
    for i, (s, g) in enumerate(qs):
        row = {}
        for label, (planner, extra, k) in VARIANTS.items():
            kw = {n: (m.cell_size if v == "cell" else v) for n, v in extra.items()}
            t0 = time.perf_counter()
            r = ncrrt.plan(m, s, g, planner=planner, seed=i, step=step, max_iterations=k, **kw)
            wall = time.perf_counter() - t0
            row[label] = (r.iterations if r.success else None, wall / max(1, r.iterations), wall)
        t0 = time.perf_counter()
        ncrrt.plan(m, s, g, planner="lazy-theta")
        row["search"] = time.perf_counter() - t0
        out.append(row)
    return {"name": name, "rows": out}


def rule_time(row, label: str, s: int) -> float:
    """The time of 'candidate `label` for `s` iterations, then lazy-theta' on one query:
    the candidate's own time when it finds the path within `s`, else its time per
    iteration x `s` plus the search's."""
    its, per, wall = row[label]
    if s > 0 and its is not None and its <= s:
        return wall
    return per * s + row["search"]


def bench_choose(maps: dict, workers: int) -> None:
    items = [(k, m, qs) for k, (m, qs) in maps.items()]
    pooled = []
    labels = list(VARIANTS)
    print(
        f"queries solved within S iterations ({' / '.join(labels)}), S = "
        + ", ".join(str(s) for s in SLICES[1:])
        + "; lazy-theta's median ms\n"
    )
    print("| map | solved | lazy-theta median ms |")
    print("|---|---|---|")
    solved = {lab: dict.fromkeys(SLICES[1:], 0) for lab in labels}
    with ProcessPoolExecutor(workers) as ex:
        for res in ex.map(choose_map, items):
            rows = res["rows"]
            pooled += rows
            cells = []
            for s in SLICES[1:]:
                got = []
                for lab in labels:
                    n = sum(r[lab][0] is not None and r[lab][0] <= s for r in rows)
                    solved[lab][s] += n
                    got.append(str(n) if s <= VARIANTS[lab][2] else "-")
                cells.append("/".join(got))
            ms = 1000 * statistics.median(r["search"] for r in rows)
            print(f"| {res['name']} | {', '.join(cells)} (of {len(rows)}) | {ms:.1f} |", flush=True)
    print(f"\nall {len(pooled)} queries: solved within S")
    for lab in labels:
        print(f"  {lab}: " + ", ".join(f"S={s} {n}" for s, n in solved[lab].items()))
    print("\nthe rule 'candidate for S iterations, then lazy-theta', all queries pooled:")
    print("| candidate | S | median ms | p95 ms | max ms | mean ms |")
    print("|---|---|---|---|---|---|")
    for lab in labels:
        for s in SLICES:
            if s > VARIANTS[lab][2]:
                continue
            t = [1000 * rule_time(r, lab, s) for r in pooled]
            print(
                f"| {lab} | {s} | {statistics.median(t):.2f} | {_pct(t, 95):.1f} | "
                f"{max(t):.1f} | {statistics.mean(t):.2f} |"
            )


# ---------------------------------------------------------------- C-spaces and boxes
def _boxes():
    from numba import njit

    @njit
    def slit(q):  # a wall at x in [0.45, 0.55] with a gap of 0.02 at y in [0.49, 0.51]
        return not (0.45 <= q[0] <= 0.55 and not 0.49 <= q[1] <= 0.51)

    @njit
    def passage(q):  # a slab at z in [0.4, 0.6] with a 0.05 x 0.05 hole in the middle
        inside = 0.475 <= q[0] <= 0.525 and 0.475 <= q[1] <= 0.525
        return not (0.4 <= q[2] <= 0.6 and not inside)

    two = ncrrt.BoxSpace([0, 0], [1, 1], slit, resolution=0.002)
    three = ncrrt.BoxSpace([0, 0, 0], [1, 1, 1], passage, resolution=0.005)
    return {
        "box 2-D slit 0.02": (two, (0.1, 0.5), (0.9, 0.5), {"step": 0.05}),
        "box 3-D hole 0.05": (three, (0.5, 0.5, 0.1), (0.5, 0.5, 0.9), {"step": 0.05}),
    }


def bench_cspace(seeds: int) -> None:
    cases = {}
    for name in ("arm-slot-2", "arm-slot-4", "arm-gap-7", "piano-door"):
        sc = ncrrt.load_scenario(name)
        cases[name] = (sc.map, sc.start, sc.goal, {})
    cases.update(_boxes())
    print(f"| space | planner | success of {seeds} [95% Wilson] | median ms | p95 ms |")
    print("|---|---|---|---|---|")
    for name, (sp, s, g, kw) in cases.items():
        for planner in ("rrt-connect", "rrt-blossom-connect", "ncrrt"):
            p = {**kw, "max_time": DEFAULT_MAX_TIME}
            ncrrt.plan(sp, s, g, planner=planner, seed=0, **{**p, "max_iterations": 2})
            walls, ok = [], 0
            for seed in range(seeds):
                t0 = time.perf_counter()
                r = ncrrt.plan(sp, s, g, planner=planner, seed=seed, **p)
                walls.append(1000 * (time.perf_counter() - t0))
                ok += r.success
            lo, hi = wilson(ok, seeds)
            print(
                f"| {name} | {planner} | {ok}/{seeds} [{100 * lo:.0f}, {100 * hi:.0f}] | "
                f"{statistics.median(walls):.1f} | {_pct(walls, 95):.1f} |",
                flush=True,
            )


def compact(path: Path) -> None:
    """One row per map from a saved table (this script's output): the default's success,
    median and p95 ms and length over the octile optimum, then the success and median ms
    of rrt-connect and rrt-blossom-connect (the README's table)."""
    rows: dict = {}
    for line in path.read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 9 or not cells[0].startswith("["):
            continue
        name, _, config, success, med, p95, ratio, fb, _ = cells
        rows.setdefault(name, {})[config] = (success, med, p95, ratio, fb)
    print(
        "| map | default: success [95% Wilson] | median / p95 ms | length / octile | "
        "fallback | rrt-connect | median ms | rrt-blossom-connect | median ms |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for name, got in rows.items():
        d, c, b = got["default"], got["rrt-connect"], got["rrt-blossom-connect"]
        print(
            f"| {name} | {d[0]} | {d[1]} / {d[2]} | {d[3]} | {d[4]} | {c[0]} | {c[1]} | "
            f"{b[0]} | {b[1]} |"
        )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="9 maps, 10 queries each")
    ap.add_argument("--choose", action="store_true", help="the slice and step-rule data")
    ap.add_argument("--cspace", action="store_true", help="the C-space and box defaults")
    ap.add_argument("--maps", choices=("all", "fresh", "old"), default="all")
    ap.add_argument("--only", default="", help="a substring of the map names to run")
    ap.add_argument("--queries", type=int, default=N_QUERIES)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--compact", metavar="FILE", help="one row per map from a saved table")
    ap.add_argument("--no-path", action="store_true", help="only the no-path check")
    ap.add_argument(
        "--reference-cost", action="store_true", help="what the any-angle reference costs"
    )
    args = ap.parse_args(argv)
    if args.compact:
        compact(Path(args.compact))
        return 0
    t0 = time.perf_counter()
    if args.reference_cost:
        print(reference_cost())
        return 0
    if args.no_path:
        with tempfile.TemporaryDirectory() as d:
            print(no_path_check(Path(d)))
        print(f"\n({time.perf_counter() - t0:.0f} s)")
        return 0
    if args.cspace:
        bench_cspace(20 if not args.quick else 5)
        print(f"\n({time.perf_counter() - t0:.0f} s)")
        return 0
    n = 10 if args.quick else args.queries
    with tempfile.TemporaryDirectory() as d:
        folder = Path(d)
        maps = all_maps(folder, n, args.maps)
        if args.quick:
            maps = {k: v for k, v in maps.items() if any(q in k for q in QUICK)}
        if args.only:
            maps = {k: v for k, v in maps.items() if args.only in k}
        print(f"{len(maps)} maps, {n} queries each; default budget {DEFAULT_MAX_TIME} s\n")
        if args.choose:
            bench_choose(maps, args.workers)
        else:
            bench_table(maps, CONFIGS, args.workers)
            print("\n" + no_path_check(folder))
    print(f"\n({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
