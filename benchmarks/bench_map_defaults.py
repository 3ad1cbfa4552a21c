"""Issue 9, step 4: is there a principled default that succeeds on >= 95% of queries
with K = 5000 on every world-unit map? Pre-registered below, before any candidate ran.

    python benchmarks/bench_map_defaults.py --maps tuning     # rounds 1 and 2 (all configs)
    python benchmarks/bench_map_defaults.py --configs connect/median,blossom-connect/median
    python benchmarks/bench_map_defaults.py --configs blossom-connect/median \
        --equal-time blossom-connect/median                   # round 3 at equal time
    python benchmarks/bench_maps.py --no-load --maps fresh --planners rrt-connect,ncrrt,rrt-basic

PRE-REGISTRATION (written 2026-12-14 05:05 UTC, before the first run of this script)

Maps. `tuning`: the 18 maps of bench_maps.py (`tuning_maps` and `held_out_maps`). Both
sets have been looked at (the held-out one last session), so both are tuning maps here.
`fresh`: bench_maps.py's `fresh_maps` (new seeds, sizes, corridor and door widths, a
denser random grid, a larger warehouse with 6-cell aisles, two more ROS floors), written
before any candidate ran and run once, at the end, with the chosen default (and the
current default beside it for comparison). Queries: bench_maps.py's (50 random pairs
in the largest free component, seed 2; the demo rooms map's own 20 .scen queries);
trial i has seed i. K = 5000 (`max_iterations`), nothing else limited.

Candidates: a planner x a step rule, nothing fitted to these maps.
Planners (each with its registered defaults; what an iteration counts is unchanged):
  connect     rrt-connect (Kuffner and LaValle 2000), the current default;
  dd-connect  rrt-dd-connect: RRT-Connect with a dynamic domain per node in each tree
              (Yershova et al. 2005), R = 8 steps (rrt-dd's default, measured on the
              paper's scenarios, not here). A rejected target counts as one iteration,
              exactly as in rrt-dd (the iteration is spent, nothing grows);
  bridge      ncrrt-bridge-connect: RRT-Connect with the exact bridge map of the grid
              every 2nd iteration (a bridge test / narrowness slot inside the
              bidirectional planner), goal bias 0.1, else uniform;
  narrow      ncrrt-connect with narrow_test=map: RRT-Connect with NCRRT's narrowness
              map every 3rd iteration (alpha 3, sigma 0.4, radius = step), else uniform.
Step rules (the narrow radius is the step in both, as now):
  median      the current GridMap.suggested_params: 2 x the median clearance c of the
              free cells (cell centre to the nearest blocked cell's centre),
              clipped to [2 cells, diagonal / 20];
  face        the same rule with the clearance measured to the obstacle's face (c - 0.5
              cells, the free radius around the median cell centre) and the lower clip
              at the map's resolution: 2 (c - 1/2 cell), clipped to [1 cell,
              diagonal / 20]. Rationale (first principles, not a fit): a corridor w
              cells wide has centre clearances up to about (w + 1) / 2 and free
              half-width w / 2, so the current rule gives a step of about w + 1 cells,
              wider than the corridor, and every EXTEND that is not along the corridor
              is Trapped (74% on the 1-cell maze); the face rule gives a step of w.
Not run, with the reason: sampling targets only in free cells (uniform_in_cells) draws
exactly the distribution the uniform sampler already draws (uniform in the bounds,
infeasible draws redrawn within the same iteration), so it cannot change success at a
given K, only the stream.

Prediction, written down before the run: dynamic domains cannot raise success at equal
K here. EXTEND is all-or-nothing (a blocked motion adds no node), so for a given tree
and target a rejection either replaces a Trapped EXTEND (no change) or an EXTEND that
would have grown the tree; its gain is time (a rejected target costs no motion check).

Criterion. A candidate passes when its success is >= 95% (point estimate: >= 48 of 50,
>= 19 of 20 .scen queries) on every tuning map; 95% Wilson intervals are reported.
Among candidates that pass, the chosen default has the lowest median over maps of its
median ms per plan (time measured on a shared 2-core machine, so a difference under 20%
counts as a tie, and a tie goes to the one with fewer changes from the current default:
the current step rule first, then rrt-connect). If none passes everywhere, the default
changes only to a candidate that passes on more maps than the current one and is not
below it by more than 2 queries of 50 on any map; otherwise it stays as it is, and the
docs say so with the numbers. A candidate whose median ms per iteration differs from
rrt-connect's by more than 1.5x on a map is compared at equal time too: rrt-connect
with max_time = that candidate's median time on that map (K unlimited up to 10**6).

ROUND 1 RESULT (benchmarks/results_map_defaults_round1.txt): no candidate passes on
every tuning map (passed: connect/median 14 of 18, bridge/median 14, bridge/face 14,
connect/face 13, dd-connect 13 and 13, narrow/median 13, narrow/face 12). No candidate
passes on more maps than the current default, so by the rule above it stays. The
1-cell maze stays at 42-48% for all eight, the 2-cell maze at 64-86%.

ROUND 2 PRE-REGISTRATION (written 2026-12-14 05:20 UTC, after round 1, before the first
run of these two). Round 1's planners all keep EXTEND all-or-nothing: a blocked motion
adds nothing, so on the mazes three EXTENDs in four grow nothing (74% Trapped). The
textbook EXTEND does not fail at an obstacle; it stops there (LaValle 2006, Planning
Algorithms, section 5.5: the edge travels up to the obstacle boundary), and Yershova et
al.'s dynamic domains were proposed for exactly such trees, whose boundary nodes pile up
against walls. Two candidates, with the current step rule (round 1 gave the face rule
no gain, and the tie rule prefers the current one):
  stop-connect     rrt-connect-stop: RRT-Connect whose EXTEND (in CONNECT too) adds the
                   stopping configuration of a blocked motion, found by 10 halvings
                   (map_default_candidates.py);
  stop-dd-connect  the same with dynamic domains (R = 8 steps, rrt-dd's default); a
                   node whose sampled EXTEND was blocked is a boundary node.
What an iteration counts is unchanged (one target draw; a rejected one counts as in
rrt-dd). The criterion, the maps, the queries and the equal-time rule are round 1's;
the baseline is connect/median as measured in round 1 (the same seeds, rerun beside
them). If both pass, the faster by the round-1 time rule is chosen.

ROUND 2 RESULT (benchmarks/results_map_defaults_round2.txt): both fail, and are worse
than rrt-connect nearly everywhere (8 maps of 18 pass, against 14; the 1-cell maze 36%,
rooms-96 34-36%, the 60 x 40 m floor 28-34%). The stopping configurations pile nodes
against the walls; they become the nearest nodes of later targets and CONNECT's goals.

ROUND 3 PRE-REGISTRATION (written 2026-12-14 05:27 UTC, after round 2, before the first
run of this one). One candidate from the literature on mazes and bug traps: RRT-Blossom
(Kalisiak and van de Panne 2006), whose node, once chosen, is expanded in every
direction the robot can move, keeping only the new nodes that do not regress (a new
node is kept when its nearest tree node is the one it grew from); a local flood fill
inside the RRT. In the bidirectional planner:
  blossom-connect  each iteration draws one target for tree A (one iteration, as now);
                   q_near = A's node nearest it; EXTEND toward the target exactly as
                   rrt-connect does; then from q_near one motion of length `step` in
                   each of the 8 directions of the grid's 8-neighbourhood (0, 45, ...,
                   315 degrees), each added when free and not regressing; tree B then
                   CONNECTs toward every node A gained this iteration, in order, until
                   one CONNECT reaches its node. Each tree holds up to 10 (K + 2) nodes.
The current step rule; the criterion, maps, queries and equal-time rule are round 1's
(its per-iteration cost is expected to be several times rrt-connect's, so the equal-time
comparison will be made and reported beside it).

ROUND 3 RESULT (benchmarks/results_map_defaults_round3.txt, _round3_equal_time.txt):
blossom-connect passes on 16 of the 18 maps (rrt-connect 14); below 95% on maze-25-25-1
(33 of 50, rrt-connect 24) and room-96-96-15 (45, rrt-connect 42). It is nowhere more
than 1 query below rrt-connect (49 against 50 on random-64-64-25 and the demo office at
r 0.3 m). Its time per iteration is 3-5 times rrt-connect's; rrt-connect given its
median time per map (max_time, the clock read every 256 iterations) succeeds no more
often on any map (on the two failing maps 44 and 29 of 50). So by the rule of round 1
(more maps passed, nowhere more than 2 queries below) it becomes the default:
``rrt-blossom-connect`` (src/ncrrt/families/blossom_connect.py; the same algorithm with
the 8 directions in base-3 order, measured again with bench_maps.py:
results_bench_maps_tuning.txt, 16 of 18 again, room-96-96-15 at 43 of 50). It does not
meet the issue's ">= 95% on every map".

FRESH MAPS, run once after the choice (results_bench_maps_fresh.txt, bench_maps.py
--maps fresh): the default reaches 95% on 4 of 10 (rrt-connect on 3): random-48-48-30,
room-80-80-9, the warehouse and the 35 x 25 m floor. Below: room-120-120-19 72%
(rrt-connect 48%), maze-29-29-1 56% (36%), maze-41-41-1 18% (12%), maze-37-37-2 94%
(54%), maze-41-41-3 92% (68%), the 30 x 30 m floor at r 0.3 m 90% (90%).

ROUND 4 PRE-REGISTRATION (written 2026-12-14 05:47 UTC, after round 3 and the fresh
maps, before the first run of this one). One candidate: blossom-connect/face, the
shipped default with round 1's face step rule. Mechanism, stated before the run: the
blossom moves `step` along the grid's 8 directions from the node chosen; queries start
and end at cell centres, so an axis move of a whole number of cells lands on cell
centres again. The median rule gives 1.77 cells on the 1-cell maze (about w + 1 cells
for w-wide corridors): its axis moves leave the cell-centre lattice, and at a turn the
corridor is hit only where that lattice happens to fall inside it. The face rule gives
w cells (1 on the 1-cell maze): the flood fill follows the corridors cell by cell.
(Round 1 tested the face rule with rrt-connect only, whose EXTENDs do not move along
the grid's directions.)
Criterion: adopted when it passes (>= 95%) on more of the 18 tuning maps than
blossom-connect/median (16, round 3's rerun beside it with the same seeds) and is
nowhere more than 2 queries of 50 below it; it then changes `GridMap.suggested_params`
(step and radius) for world-unit maps. Time is reported; the planner is the same, so no
equal-time run. The fresh maps have been seen (round 3) and are reported as seen.
A second fresh set, `fresh2_maps` in bench_maps.py (seed 20261215: a 20% random grid,
11-cell rooms and 23-cell rooms with 1-cell doors, 1-, 2- and 3-cell mazes of other
sizes, a warehouse with 4-cell aisles, two more ROS floors), written now, is run once
after the decision, with both configurations, and reported whatever it shows.

ROUND 4 RESULT (benchmarks/results_map_defaults_round4.txt): blossom-connect/face
passes on 16 of the 18 tuning maps, as blossom-connect/median does (16), so by the
criterion it is not adopted and the step rule stays. It gains room-96-96-15 (48 of 50
against 43) and loses maze-32-32-2 (47 against 50); the 1-cell maze goes from 33 to 36
of 50 only, so the mechanism written above explains little of the maze's failures.
SECOND FRESH SET, run once after the decision (results_map_defaults_round4_fresh2.txt,
rrt-connect beside them): 95% on 5 of 9 maps with the default (blossom-connect/median),
4 with the face rule, 2 with rrt-connect. Below 95% with the default: the 1- and 2-cell
mazes (36%, 52%), 23-cell rooms with 1-cell doors (88%) and a 35 x 25 m floor at 0.1 m
whose 0.8 m doors a 0.25 m robot narrows to 0.3 m (58%).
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
    """The candidate planners this checkout does not register (yet)."""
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
    ensure_registered()
    configs = [c for c in args.configs.split(",") if c] or [
        f"{p}/{r}" for p in PLANNERS for r in RULES
    ]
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
