"""The map-default bench: success within K = 5000 iterations of planner x step-rule
configurations on the map sets of bench_maps.py, with 95% Wilson intervals, median
iterations, median time and time per iteration.

    python benchmarks/bench_map_defaults.py --maps tuning     # every configuration
    python benchmarks/bench_map_defaults.py --configs connect/median,blossom-connect/median
    python benchmarks/bench_map_defaults.py --configs blossom-connect/median \
        --equal-time blossom-connect/median  # and rrt-connect at that config's median time

A configuration is PLANNER/RULE. PLANNER is a key of `PLANNERS`: a registered planner
with its registered defaults, or one of the candidates that were measured and not chosen
(dd-connect, stop-connect, stop-dd-connect: registered from
records/map_default_candidates.py when named). RULE is the step (and narrow radius):
``median``, the library's `GridMap.suggested_params` (2 x the median centre clearance c
of the free cells, clipped to [2 cells, diagonal / 20]), or ``face``, the clearance to the
obstacles' faces (2 (c - 1/2 cell), clipped to [1 cell, diagonal / 20]).

Maps (bench_maps.py): ``tuning``, its first two sets (18 maps, both seen while choosing
the default); ``fresh`` and ``fresh2``, the sets drawn before a decision and run once
after it. Queries: 50 random pairs in the largest free component (seed 2), or a map's
own .scen queries; trial i has seed i. A configuration passes a map at >= 95% of its
queries. How the default on ROS and MovingAI maps was chosen with this bench (the
pre-registered rounds, their results and commands): records/map_defaults_rounds.md.
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy import ndimage

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_maps

import ncrrt
from ncrrt.stats import wilson

K = 5000
PLANNERS = {
    "connect": ("rrt-connect", {}),
    "dd-connect": ("rrt-dd-connect", {}),
    "bridge": ("ncrrt-bridge-connect", {}),
    "narrow": ("ncrrt-connect", {"narrow_test": "map"}),
    "stop-connect": ("rrt-connect-stop", {}),
    "stop-dd-connect": ("rrt-dd-connect-stop", {}),
    "blossom-connect": ("rrt-blossom-connect", {}),
}
RULES = ("median", "face")


def ensure_registered() -> None:
    """The candidate planners the library does not register (records/)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent / "records"))
    import map_default_candidates as c

    from ncrrt.families import register_family

    have = ncrrt.planners()
    for fam in (c.DD_CONNECT, c.CONNECT_STOP, c.DD_CONNECT_STOP, c.BLOSSOM_CONNECT):
        if fam.name not in have:
            register_family(fam, replace=True)
            ncrrt.register_planner(ncrrt.Planner(fam.name, fam.description, family=fam.name))


def face_step(m: ncrrt.GridMap) -> float:
    """The `face` rule of the pre-registration: 2 (c - 1/2 cell), clipped to
    [1 cell, diagonal / 20], c the median centre-to-centre clearance of the free cells."""
    free = ~m.blocked
    dist = ndimage.distance_transform_edt(np.pad(free, 1, constant_values=False))[1:-1, 1:-1]
    c = float(np.median(dist[free]))
    diag = math.hypot(*(m.hi - m.lo))
    step = min(max(2.0 * (c - 0.5) * m.cell_size, m.cell_size), diag / 20.0)
    return float(f"{step:.3g}")


def params_for(m: ncrrt.GridMap, planner: str, rule: str) -> dict:
    takes = ncrrt.get_planner(planner).parameters()
    p = m.suggested_params(takes)
    if rule == "face":
        s = face_step(m)
        p = {k: s for k in p}
    return p


def run_config(m, qs, planner: str, extra: dict, rule: str, **kw):
    p = {**params_for(m, planner, rule), **extra}
    return [
        ncrrt.plan(m, s, g, planner=planner, seed=i, **{"max_iterations": K, **p, **kw})
        for i, (s, g) in enumerate(qs)
    ]


def summarize(runs) -> dict:
    ok = sum(r.success for r in runs)
    lo, hi = wilson(ok, len(runs))
    its = [r.iterations for r in runs]
    ms = [1000 * r.time_s for r in runs]
    per_it = [1000 * r.time_s / max(1, r.iterations) for r in runs]
    return {
        "ok": ok,
        "n": len(runs),
        "lo": lo,
        "hi": hi,
        "its": statistics.median(its),
        "ms": statistics.median(ms),
        "us_it": 1000 * statistics.median(per_it),
        "step": runs[0].params.get("step"),
    }


def row(name, cfg, s) -> str:
    return (
        f"| {name} | {cfg} | {s['step']:g} | {s['ok']}/{s['n']} = {100 * s['ok'] / s['n']:.0f}% "
        f"[{100 * s['lo']:.0f}, {100 * s['hi']:.0f}] | {s['its']:.0f} | {s['ms']:.2f} | "
        f"{s['us_it']:.2f} |"
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", choices=("tuning", "fresh", "fresh2"), default="tuning")
    ap.add_argument("--configs", default="", help="PLANNER/RULE,... (default: all)")
    ap.add_argument("--only", default="", help="substring of the map names to run")
    ap.add_argument("--queries", type=int, default=50)
    ap.add_argument(
        "--equal-time",
        default="",
        metavar="PLANNER/RULE",
        help="after each map's configs, rrt-connect (current rule) with max_time = this "
        "config's median time on the map and K up to 10**6",
    )
    args = ap.parse_args(argv)
    configs = [c for c in args.configs.split(",") if c] or [
        f"{p}/{r}" for p in PLANNERS for r in RULES
    ]
    if any(PLANNERS[c.split("/")[0]][0] not in ncrrt.planners() for c in configs):
        ensure_registered()
    with tempfile.TemporaryDirectory() as d:
        folder = Path(d)
        if args.maps == "tuning":
            maps = {**bench_maps.tuning_maps(folder), **bench_maps.held_out_maps(folder)}
        elif args.maps == "fresh":
            maps = bench_maps.fresh_maps(folder)
        else:
            maps = bench_maps.fresh2_maps(folder)
        print(f"K = {K}, maps: {args.maps}, configs: {', '.join(configs)}")
        print(
            "| map | planner/step rule | step | success [95% Wilson] | median iterations "
            "| median ms | median us/iteration |"
        )
        print("|---|---|---|---|---|---|---|")
        passes = {c: 0 for c in configs}
        t0 = time.perf_counter()
        for name, m in maps.items():
            if args.only and args.only not in name:
                continue
            m, qs = (
                m
                if isinstance(m, tuple)
                else (m, bench_maps.queries(m, args.queries, np.random.default_rng(2)))
            )
            for cfg in configs:
                key, rule = cfg.split("/")
                planner, extra = PLANNERS[key]
                s = summarize(run_config(m, qs, planner, extra, rule))
                passes[cfg] += s["ok"] >= math.ceil(0.95 * s["n"])
                print(row(name, cfg, s), flush=True)
                if cfg == args.equal_time:
                    t = s["ms"] / 1000.0
                    runs = run_config(
                        m, qs, "rrt-connect", {}, "median", max_time=t, max_iterations=10**6
                    )
                    e = summarize(runs)
                    label = f"connect/median at max_time {1000 * t:.2f} ms"
                    passes.setdefault(label, 0)
                    print(row(name, label, e), flush=True)
        print(f"\nmaps passed (>= 95%): {passes}  ({time.perf_counter() - t0:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
