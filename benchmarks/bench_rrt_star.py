"""RRT* per iteration as the tree grows, and Informed RRT* against RRT* (issue 22).

Run by hand:  python benchmarks/bench_rrt_star.py [--quick (default) | --full]
                  [--part iterations|near|anytime|all] [--seeds N] [--ompl]
                  [--against OTHER/src] [--maps open scenario1 ...] [--sizes 1000 ...]
                  [--repeats N] [--no-scan] [--uniform]

1. Per iteration at 10^3, 10^4 and 10^5 nodes, on an open 500 x 500 map and on the
   paper's scenarios S1-S4: rrt-star (near sets from the k-d index, the default),
   rrt-star with ``near="scan"`` (the linear scan it replaced; up to 10^4 nodes in
   --quick, it is O(n) per iteration) and rrt-basic. So that every planner grows a tree
   that large, the goal is sealed in a blocked square (half-width 25 cells, a 3 x 3 free
   pocket around the goal): no run succeeds and each runs its whole budget; the rest of
   the map is the scenario's. Every planner runs the same iterations: K_N, those after
   which rrt-basic's tree holds N nodes (rrt-star's holds about a tenth fewer: see
   ``--uniform``), seed 0. The figure at N nodes is the marginal cost of the iterations
   from K_N/2 to K_N: the median over rounds of (t(K_N) - t(K_N/2)) / (K_N - K_N/2) (the
   first K_N/2 iterations of the longer run are the shorter run). A round runs every
   planner with K_N, then every planner with K_N/2, one after the other, so all see the
   same spells of load; `repeats` rounds at 10^4 nodes and above, 10x as many at 10^3
   (there a run is a millisecond, and its fixed costs and the load swing by as much).
   ``--against SRC`` runs each of these runs a second time right after, with the source
   tree SRC (a worker process of this script, its own compile cache), and prints its
   rows beside this tree's: a before/after measured in one run. ``--maps``, ``--sizes``,
   ``--repeats`` and ``--no-scan`` make a smaller (or steadier) run of the same figures.
   ``--uniform`` adds rrt-star with ``goal_bias=0``: with its default goal bias (0.1)
   about a tenth of rrt-star's iterations aim at the sealed goal and end trapped at its
   wall, cheap iterations rrt-basic (uniform targets only) does not have, so the
   default's ratio is the lower of the two (a solved run also has them: once a node
   lies on the goal point, a goal-aimed iteration ends at once).
   Times are the CPU time of the ``plan()`` call (its fixed costs cancel in the
   difference; wall time on a machine shared with other jobs swings by more than the
   differences measured). Printed: microseconds per
   iteration, the ratio to rrt-basic at the same size, and the growth from 10^3 to 10^5
   nodes beside log(10^5) / log(10^3) = 1.67 (logarithmic growth) and 100 (linear).
   Then the work an rrt-star iteration does at each size (motion checks, cells, the near
   set's size). ``--part near``: the queries alone, rrt-basic's nearest against
   rrt-star's radius query with and without reading the found nodes' costs.
2. Anytime: rrt-star and informed-rrt-star (and, with --ompl when ``import ompl`` works,
   OMPL's RRTstar and InformedRRTstar through a Python validity checker on the same map)
   on S1-S4 with a 2 s budget per run: the median best cost at 0.1, 0.5 and 2 s over
   `seeds` seeds (read off each run's best-cost trace, so one run gives all three), and
   how far that is above the best known cost (the any-angle grid path,
   `ncrrt.any_angle_path`, or the best any run found, whichever is shorter). A budget
   with fewer than half the runs solved shows '-'.

3. Time budgets: rrt-star with max_time 0.14 s and 1 s on S1-S4 (`seeds` seeds each):
   the median and largest PlanResult.time_s (the compiled call, allocation included)
   and wall time of the whole ``plan()`` call, against the budget.

4. Smoothing (`ncrrt.smooth_path`): paths of rrt-basic, ncrrt and ncrrt-bridge on
   S1-S4 (`paths` per scenario, seeds 0..), each smoothed; every smoothed path
   re-checked segment by segment with the map's exact motion check (invalid: any
   segment rejected), and its length, largest curvature, the fits it took (1: the
   spline through the vertices passed at once) and time, beside the raw and the
   simplified paths.

5. Smoothing on the real-map benches (``--part smoothing-maps``): the four map sets of
   benchmarks/bench_maps.py, random queries planned with the library's defaults, each
   solved path smoothed and re-checked exactly, as in 4.

--quick: repeats 5, 5 seeds; --full: repeats 9, the scan up to 10^5
nodes, 20 seeds. The machine's load shows in every figure: compare ratios measured in
one run, not figures of different runs.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

import ncrrt

SCENARIOS = ("scenario1", "scenario2", "scenario3", "scenario4")
SIZES = (1_000, 10_000, 100_000)
BUDGETS = (0.1, 0.5, 2.0)


# ---------------------------------------------------------------- 1. per iteration
def sealed(blocked: np.ndarray, goal) -> np.ndarray:
    """`blocked` with the goal sealed in: a blocked square of half-width 25 cells around
    the goal cell, but for the 3 x 3 cells around it."""
    b = blocked.copy()
    c, r = int(goal[0]), int(goal[1])
    b[max(0, r - 25) : r + 26, max(0, c - 25) : c + 26] = True
    b[max(0, r - 1) : r + 2, max(0, c - 1) : c + 2] = False
    return b


def maps() -> list[tuple[str, np.ndarray, tuple, tuple]]:
    out = []
    open_map = np.zeros((500, 500), dtype=bool)
    out.append(("open", sealed(open_map, (440, 250)), (60.0, 250.0), (440.5, 250.5)))
    for name in SCENARIOS:
        sc = ncrrt.load_scenario(name)
        blocked = np.asarray(sc.map.blocked, dtype=bool)
        out.append((name, sealed(blocked, sc.goal), tuple(sc.start), tuple(sc.goal)))
    return out


def run(blocked, start, goal, planner, k, **kw) -> ncrrt.PlanResult:
    return ncrrt.plan(blocked, start, goal, planner=planner, seed=0, max_iterations=k, **kw)


def iterations_for(blocked, start, goal, planner, n, kw) -> int:
    """Iterations after which the tree holds about `n` nodes (two proportional steps)."""
    k = n
    for _ in range(2):
        got = len(run(blocked, start, goal, planner, k, **kw).nodes)
        k = max(2, math.ceil(k * n / max(got, 1)))
    return k


class Against:
    """The same runs with another source tree (``--against SRC``), in a worker process
    of this script (``--worker``: SRC first on PYTHONPATH, its own compile cache under
    the user's, so the two builds never share compiled code), one run at a time, so its
    runs and this process's alternate."""

    def __init__(self, src: str) -> None:
        import os
        import subprocess
        import sys
        import tempfile

        from ncrrt._config import cache_root

        env = dict(os.environ, PYTHONPATH=os.path.abspath(src))
        env["NCRRT_CACHE_DIR"] = os.path.join(cache_root() or tempfile.mkdtemp(), "against")
        self.src = src
        self.proc = subprocess.Popen(
            [sys.executable, os.path.abspath(__file__), "--worker"],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
            env=env,
        )

    def run(self, map_index: int, planner: str, k: int, kw: dict) -> tuple[float, int]:
        """CPU seconds of one run in the worker, and its tree size."""
        import json

        assert self.proc.stdin is not None and self.proc.stdout is not None
        self.proc.stdin.write(json.dumps([map_index, planner, k, kw]) + "\n")
        self.proc.stdin.flush()
        t, nodes = json.loads(self.proc.stdout.readline())
        return t, nodes

    def close(self) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.close()
        self.proc.wait()


def worker() -> None:
    """``--worker``: read [map index, planner, iterations, params] lines, run each (the
    goal sealed, seed 0) and write [CPU seconds, tree size]."""
    import json
    import sys

    all_maps = maps()
    for line in sys.stdin:
        mi, planner, k, kw = json.loads(line)
        _, blocked, start, goal = all_maps[mi]
        t0 = time.thread_time()
        r = run(blocked, start, goal, planner, k, **kw)
        t = time.thread_time() - t0
        print(json.dumps([t, len(r.nodes)]), flush=True)


def timed_runs(mi, blocked, start, goal, variants, k_hi, k_lo, repeats, against):
    """CPU seconds of this thread (CPU time, not wall time: on a shared machine a run is
    descheduled at random) of `repeats` rounds; each round runs every variant (label,
    planner, params) with k_hi and then k_lo iterations, the variants one after the
    other (rrt-basic, rrt-star, ... hi, then the same lo), so that every planner's runs
    see the same spells of load; with `against`, each run of its own right after this
    process's same run. Returns {side: {label: ([t_hi - t_lo of each round], tree size
    at k_hi)}}, side "this" and, with `against`, "against"."""
    sides = ("this", "against") if against is not None else ("this",)
    out = {side: {label: ([], 0) for label, _, _ in variants} for side in sides}
    if against is not None:
        for _, planner, kw in variants:
            against.run(mi, planner, 10, kw)  # compiles the variant there
    for _ in range(repeats):
        t: dict = {}
        for slot, k in ((0, k_hi), (1, k_lo)):
            for label, planner, kw in variants:
                t0 = time.thread_time()
                r = run(blocked, start, goal, planner, k, **kw)
                t[("this", label, slot)] = (time.thread_time() - t0, len(r.nodes))
                assert not r.success  # the goal is sealed
                if against is not None:
                    t[("against", label, slot)] = against.run(mi, planner, k, kw)
        for side in sides:
            for label, _, _ in variants:
                (hi, n_hi), (lo, _) = t[side, label, 0], t[side, label, 1]
                out[side][label][0].append(hi - lo)
                out[side][label] = (out[side][label][0], n_hi)
    return out


def per_iteration(
    quick: bool,
    against_src: str | None = None,
    only_maps: list[str] | None = None,
    sizes: tuple[int, ...] = SIZES,
    scan: bool = True,
    uniform: bool = False,
    repeats: int | None = None,
) -> None:
    repeats = repeats or (5 if quick else 9)
    variants = [
        ("rrt-basic", "rrt-basic", {}),
        ("rrt-star (kd)", "rrt-star", {"near": "kd"}),
    ]
    if uniform:  # rrt-star's targets as rrt-basic's: no goal bias
        variants.append(("rrt-star (kd, goal_bias 0)", "rrt-star", {"goal_bias": 0.0}))
    scan_v = ("rrt-star (scan)", "rrt-star", {"near": "scan"})
    against = Against(against_src) if against_src else None
    sides = ("this", "against") if against else ("this",)
    print("## Per iteration (us), marginal over the growth from N/2 to N nodes\n")
    print(
        "Goal sealed in (no run succeeds); rrt-star with its defaults (rewire='radius'). "
        "Every planner runs the same iterations (those after which rrt-basic's tree holds "
        "N/2 and N nodes; n: the tree's size after them), seed 0; the figure is the median "
        "over rounds of (t(K_N) - t(K_N/2)) / (K_N - K_N/2), every planner's runs "
        "alternated in each round. Rounds at N nodes: "
        + ", ".join(f"{_rounds(repeats, n):,} at {n:,}" for n in sizes)
        + ".\n"
    )
    if against:
        print(
            f"Each run alternated with the same run of the source tree {against_src} "
            "(rows marked 'against'; its own rrt-basic for its ratios).\n"
        )
    head = " | ".join(f"{n:,} nodes" for n in sizes)
    print(f"| map | planner | {head} | growth first -> last | vs rrt-basic at each size |")
    print("|---|---|" + "---|" * len(sizes) + "---|---|")
    ks: dict[tuple, int] = {}
    for mi, (name, blocked, start, goal) in enumerate(maps()):
        if only_maps and name not in only_maps:
            continue
        cells = {side: {v[0]: [] for v in (*variants, scan_v)} for side in sides}
        us = {side: {v[0]: {} for v in (*variants, scan_v)} for side in sides}
        for n in sizes:
            for size in (n, n // 2):
                if (name, size) not in ks:
                    ks[name, size] = iterations_for(blocked, start, goal, "rrt-basic", size, {})
            k_hi, k_lo = ks[name, n], ks[name, n // 2]
            vs = list(variants)
            if scan and not (quick and n > 10_000):
                vs.append(scan_v)
            got = timed_runs(mi, blocked, start, goal, vs, k_hi, k_lo, _rounds(repeats, n), against)
            for side in sides:
                for label, _, _ in (*variants, scan_v):
                    if label not in got[side]:
                        cells[side][label].append("-")
                        continue
                    d, n_hi = got[side][label]
                    v = 1e6 * statistics.median(d) / max(k_hi - k_lo, 1)
                    us[side][label][n] = v
                    cells[side][label].append(f"{v:.2f} (n={n_hi:,})")
        for label, _, _ in (*variants, scan_v):
            for side in sides:
                u, b = us[side][label], us[side]["rrt-basic"]
                if not u:
                    continue
                growth = (
                    f"{u[sizes[-1]] / u[sizes[0]]:.2f}x"
                    if sizes[-1] in u and sizes[0] in u
                    else "-"
                )
                ratios = ", ".join(
                    f"{u[n] / b[n]:.1f}x" for n in sizes if n in u and n in b and b[n] > 0
                )
                tag = label if side == "this" else f"{label}, against"
                row = " | ".join(cells[side][label])
                print(f"| {name} | {tag} | {row} | {growth} | {ratios} |", flush=True)
    if against:
        against.close()
    print(
        f"\nlog(10^5) / log(10^3) = {math.log(1e5) / math.log(1e3):.2f}: a cost growing "
        "logarithmically with the nodes grows about this much; linearly, 100x."
    )
    if tuple(sizes) == SIZES and not only_maps:
        work(ks)


def _rounds(repeats: int, n: int) -> int:
    """Rounds at N nodes: `repeats` at 10^4 nodes and above, more below (a round at 10^3
    nodes times about 500 iterations, a millisecond, where the run's fixed costs and the
    machine's load swing by as much), up to 10x."""
    return repeats * min(10, max(1, 10_000 // n))


def near_radius(blocked: np.ndarray, n: int, step: float = 20.0) -> float:
    """rrt-star's r_n on a grid with its default gamma (families/rrt_star.py): min(1.1
    gamma* (log n / n)^(1/2), step), gamma* = (2 (1 + 1/2))^(1/2) (free area / pi)^(1/2)."""
    gamma = 1.1 * math.sqrt(3.0) * math.sqrt(float((~blocked).sum()) / math.pi)
    return min(gamma * math.sqrt(math.log(n) / n), step)


def work(ks: dict) -> None:
    """What an rrt-star iteration must do beside rrt-basic's, at the sizes timed above
    (the same iteration counts): motion checks and cells read per iteration over
    the growth from N/2 to N nodes (counters of the two runs), and the near set's mean
    size at N nodes: the tree's nodes within r_N of 2000 uniform free points (scipy's
    k-d tree on the run's nodes; the near set of a target, which choose-parent and
    rewire read one by one). rrt-basic does one motion check and one nearest query.
    Cells read (the ``cells_checked`` counter): the end cell of every motion checked,
    and the cells its walk looked at when the grid's clearance field did not certify it
    at once (`ncrrt._kernels.collision._grid_motion_field`)."""
    from scipy.spatial import cKDTree

    print("\n## Work per iteration, rrt-star (marginal over N/2 -> N nodes)\n")
    head = " | ".join(f"{n:,} nodes" for n in SIZES)
    print(f"| map | quantity | {head} |")
    print("|---|---|" + "---|" * len(SIZES))
    rng = np.random.default_rng(0)
    for name, blocked, start, goal in maps():
        rows: dict[str, list[str]] = {"motion checks": [], "cells read": [], "near set": []}
        for n in SIZES:
            k_hi, k_lo = ks[name, n], ks[name, n // 2]
            hi = run(blocked, start, goal, "rrt-star", k_hi)
            lo = run(blocked, start, goal, "rrt-star", k_lo)
            dk = max(k_hi - k_lo, 1)
            for key, label in (
                ("motion_checks", "motion checks"),
                ("cells_checked", "cells read"),
            ):
                rows[label].append(f"{(hi.counts[key] - lo.counts[key]) / dk:.2f}")
            free = np.argwhere(~blocked)[:, ::-1]  # (col, row) of the free cells
            q = free[rng.integers(len(free), size=2000)] + rng.random((2000, 2))
            r = near_radius(blocked, len(hi.nodes))
            sizes = [len(x) for x in cKDTree(hi.nodes).query_ball_point(q, r)]
            rows["near set"].append(f"{statistics.mean(sizes):.1f} (r={r:.1f})")
        for label, cells in rows.items():
            print(f"| {name} | {label} | {' | '.join(cells)} |")


def near_cost(n: int = 100_000, queries: int = 200_000) -> None:
    """The queries alone (``--part near``): rrt-basic's nearest query (`nn.nn_query_flat`)
    and rrt-star's radius query (`nn.nn_within`, r_n at n nodes), on the k-d index of an
    rrt-basic tree of about n nodes on the open map, for `queries` uniform points; then
    the radius query followed by a read of each found node's cost in a 32-byte row per
    node, as choose-parent and rewire read them (`families.rrt_star.R_COST`); and the
    radius query rrt-star makes on two flat axes, from the descent's rows
    (`nn.within_2d_rows`). Thread CPU time, the least of 3."""
    from numba import njit

    from ncrrt._kernels import nn

    @njit(cache=False)
    def nearest_all(nn_i, nn_f, leaf_i, leaf_p, meta, nodes, m, qs, stack):
        t = 0
        for k in range(qs.shape[0]):
            t += nn.nn_query_flat(nn_i, nn_f, leaf_i, leaf_p, meta, nodes, m, qs[k], stack)
        return t

    @njit(cache=False)
    def rows_all(rows, leaf_i, leaf_p, qs, r2, stack, out, out_d):
        found = 0
        for k in range(qs.shape[0]):
            q0, q1 = qs[k, 0], qs[k, 1]
            found += nn.within_2d_rows(rows, leaf_i, leaf_p, q0, q1, r2, stack, out, out_d)
        return found

    @njit(cache=False)
    def build_rows(rows, nn_i, meta):
        nn.rows_build(rows, nn_i, meta)

    @njit(cache=False)
    def within_all(nn_i, nn_f, leaf_i, leaf_p, meta, nodes, m, qs, r2, stack, out, out_d, rf):
        found = 0
        c = 0.0
        for k in range(qs.shape[0]):
            got = nn.nn_within(
                nn_i,
                nn_f,
                leaf_i,
                leaf_p,
                meta,
                nodes,
                m,
                qs[k],
                r2,
                np.zeros(0),
                stack,
                out,
                out_d,
            )
            found += got
            if rf.shape[0] > 0:
                for a in range(got):
                    c += rf[out[a], 0]
        return found, c

    _, blocked, start, goal = maps()[0]
    pts = run(blocked, start, goal, "rrt-basic", n).nodes
    m, d = pts.shape
    index = nn.nn_alloc(m + 2, d)
    for i in range(m):
        nn.nn_insert(*index, i, pts[i].copy())
    stack = np.empty((index[0].shape[0] + 1, 2))
    rows = np.empty((index[0].shape[0], 2), dtype=np.int64)
    build_rows(rows, index[0], index[4])
    qs = np.random.default_rng(1).random((queries, 2)) * 500
    out, out_d = np.empty(m, dtype=np.int64), np.empty(m)
    rf = np.random.default_rng(2).random((m, 4))
    r = near_radius(blocked, m)
    cases = {
        "nearest (rrt-basic)": lambda: nearest_all(*index, pts, m, qs, stack),
        "radius (rrt-star)": lambda: within_all(
            *index, pts, m, qs, r * r, stack, out, out_d, rf[:0]
        ),
        "radius + costs": lambda: within_all(*index, pts, m, qs, r * r, stack, out, out_d, rf),
        "radius from the descent's rows (rrt-star's)": lambda: rows_all(
            rows, index[2], index[3], qs, r * r, stack, out, out_d
        ),
    }
    print(f"\n## The queries alone ({m:,} nodes, open map, r = {r:.2f}, {queries:,} queries)\n")
    print("| query | us per query |")
    print("|---|---|")
    for label, fn in cases.items():
        fn()  # compile
        best = math.inf
        for _ in range(3):
            t0 = time.thread_time()
            fn()
            best = min(best, time.thread_time() - t0)
        print(f"| {label} | {1e6 * best / queries:.2f} |")
    found, _ = within_all(*index, pts, m, qs, r * r, stack, out, out_d, rf[:0])
    print(f"\nThe radius query finds {found / queries:.1f} nodes on average.")


# ---------------------------------------------------------------- 2. anytime
def best_at(progress: np.ndarray, t: float) -> float:
    """The best cost a run's trace (seconds, iteration, cost) had reached by time t."""
    c = math.inf
    for s, _, cost in progress:
        if s <= t:
            c = cost
    return c


def ompl_runs(sc, planner_name: str, seeds: int) -> list[list[float]]:
    """OMPL's planner on the scenario's map, as OMPL's Python users would run it: a
    Python validity checker (the point's cell free), motions checked at 1 px (OMPL's
    discrete motion validator; the exact traversal is ncrrt's), range 20 (ncrrt's step),
    path length objective, the exact goal point. One run per seed: solve() to each budget
    in turn, the tree kept between calls; the best cost at each budget. OMPL's RNG is
    seeded once per process (it cannot be re-seeded per run), so its runs are not
    repeatable one by one."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LOG_NONE)
    blocked = np.asarray(sc.map.blocked, dtype=bool)
    rows, cols = blocked.shape
    space = ob.RealVectorStateSpace(2)
    bounds = ob.RealVectorBounds(2)
    bounds.setLow(0, 0.0)
    bounds.setHigh(0, float(cols))
    bounds.setLow(1, 0.0)
    bounds.setHigh(1, float(rows))
    space.setBounds(bounds)

    def valid(state) -> bool:
        x, y = state[0], state[1]
        return 0.0 <= x < cols and 0.0 <= y < rows and not blocked[int(y), int(x)]

    out = []
    for _ in range(seeds):
        ss = og.SimpleSetup(space)
        ss.setStateValidityChecker(valid)
        start, goal = space.allocState(), space.allocState()
        start[0], start[1] = float(sc.start[0]), float(sc.start[1])
        goal[0], goal[1] = float(sc.goal[0]), float(sc.goal[1])
        ss.setStartAndGoalStates(start, goal)
        si = ss.getSpaceInformation()
        si.setStateValidityCheckingResolution(1.0 / space.getMaximumExtent())
        ss.setOptimizationObjective(ob.PathLengthOptimizationObjective(si))
        planner = getattr(og, planner_name)(si)
        planner.setRange(20.0)
        ss.setPlanner(planner)
        ss.setup()
        pdef = ss.getProblemDefinition()
        got = []
        t0 = time.perf_counter()
        for b in BUDGETS:
            left = b - (time.perf_counter() - t0)
            if left > 0:
                ss.solve(left)
            ok = pdef.hasExactSolution()
            got.append(ss.getSolutionPath().length() if ok else math.inf)
        out.append(got)
    return out


def anytime(seeds: int, with_ompl: bool) -> None:
    planners = ["rrt-star", "informed-rrt-star"]
    print(f"\n## Best cost at a time budget (median over {seeds} seeds; each run 2 s)\n")
    head = " | ".join(f"{b:g} s" for b in BUDGETS)
    print(f"| scenario | best known (any-angle) | planner | {head} | solved at 2 s |")
    print("|---|---|---|" + "---|" * len(BUDGETS) + "---|")
    for name in SCENARIOS:
        sc = ncrrt.load_scenario(name)
        rows: dict[str, list[list[float]]] = {}
        for pl in planners:
            costs = []
            for seed in range(seeds):
                r = ncrrt.plan(
                    sc.map, sc.start, sc.goal, planner=pl, seed=seed, max_time=BUDGETS[-1]
                )
                costs.append([best_at(r.progress, b) for b in BUDGETS])
            rows[pl] = costs
        if with_ompl:
            for opl in ("RRTstar", "InformedRRTstar"):
                rows[f"OMPL {opl}"] = ompl_runs(sc, opl, seeds)
        aa = float(ncrrt.any_angle_path(sc.map, sc.start, sc.goal).length)
        known = min([aa] + [c for costs in rows.values() for run_ in costs for c in run_])
        for pl, costs in rows.items():
            cells = []
            for j in range(len(BUDGETS)):
                col = [c[j] for c in costs]
                solved = [c for c in col if np.isfinite(c)]
                if len(solved) * 2 < len(col):
                    cells.append("-")
                    continue
                med = statistics.median(col)
                cells.append(f"{med:.1f} (+{100 * (med / known - 1):.1f}%)")
            n_solved = sum(np.isfinite(c[-1]) for c in costs)
            print(
                f"| {name} | {known:.1f} ({aa:.1f}) | {pl} | {' | '.join(cells)} "
                f"| {n_solved}/{len(costs)} |"
            )


# ---------------------------------------------------------------- 3. time budgets
def budgets(seeds: int, planner: str = "rrt-star") -> None:
    """rrt-star's elapsed time against its time budget."""
    print(f"\n## {planner}: elapsed against max_time ({seeds} seeds x S1-S4)\n")
    print("| max_time (s) | time_s median | time_s max | plan() wall median | wall max |")
    print("|---|---|---|---|---|")
    scs = [ncrrt.load_scenario(n) for n in SCENARIOS]
    for budget in (0.14, 1.0):
        ts, walls = [], []
        for sc in scs:
            for seed in range(seeds):
                t0 = time.perf_counter()
                r = ncrrt.plan(
                    sc.map, sc.start, sc.goal, planner=planner, seed=seed, max_time=budget
                )
                walls.append(time.perf_counter() - t0)
                ts.append(r.time_s)
        mt, mw = statistics.median(ts), statistics.median(walls)
        print(
            f"| {budget:g} | {mt:.4f} ({100 * (mt / budget - 1):+.1f}%) | {max(ts):.4f} "
            f"| {mw:.4f} ({100 * (mw / budget - 1):+.1f}%) | {max(walls):.4f} |"
        )


# ---------------------------------------------------------------- 4. smoothing
def smoothing(paths: int) -> None:
    """smooth_path on planned paths: the exact re-check, length, curvature, time."""
    import itertools

    planners = ("rrt-basic", "ncrrt", "ncrrt-bridge")
    print(f"\n## Smoothing ({paths} paths per scenario, planners {', '.join(planners)})\n")
    print(
        "| scenario | paths | invalid | smoothed (else shortcut path) | raw length | "
        "simplified | smoothed | max curvature (median, 1/px) | fits (mean) | "
        "time ms (median) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    total = bad_total = 0
    for name in SCENARIOS:
        sc = ncrrt.load_scenario(name)
        raw, simp, smo, curv, fits, ts = [], [], [], [], [], []
        bad = n_smoothed = 0
        for i in range(paths):
            r = ncrrt.plan(sc.map, sc.start, sc.goal, planner=planners[i % 3], seed=i)
            if not r.success:
                continue
            s = ncrrt.smooth_path(r, seed=i)
            ok = all(sc.map.motion_free(a, b) for a, b in itertools.pairwise(s.path))
            bad += not ok
            n_smoothed += s.smoothed
            raw.append(r.length)
            simp.append(ncrrt.core.path_length(s.simplified))
            smo.append(s.length)
            if math.isfinite(s.max_curvature):
                curv.append(s.max_curvature)
            fits.append(s.rounds)
            ts.append(s.time_s)
        total += len(raw)
        bad_total += bad
        kap = f"{statistics.median(curv):.3f}" if curv else "-"
        print(
            f"| {name} | {len(raw)} | {bad} | {n_smoothed} | {statistics.mean(raw):.1f} | "
            f"{statistics.mean(simp):.1f} | {statistics.mean(smo):.1f} | {kap} | "
            f"{statistics.mean(fits):.2f} | {1e3 * statistics.median(ts):.1f} |"
        )
    print(f"\n{bad_total} invalid of {total} smoothed paths.")


def smoothing_maps(n_queries: int) -> None:
    """smooth_path on the real-map benches (benchmarks/bench_maps.py's four map sets,
    MovingAI .map grids and ROS maps with a robot radius): `n_queries` random queries per
    map (a .scen's own where the map has one, its first `n_queries`), each planned with
    the library's defaults (K = 5000, seed = the query's index) and the solved ones
    smoothed and re-checked segment by segment with the map's exact motion check."""
    import itertools
    import tempfile
    from pathlib import Path

    import bench_maps as bm

    print(f"\n## Smoothing on the real-map benches ({n_queries} queries per map, defaults)\n")
    print(
        "| map | paths | invalid | smoothed (else shortcut path) | raw length | simplified | "
        "smoothed | max curvature (median, 1/unit) | time ms (median) |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    total = bad_total = fell_back = 0
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        maps = {}
        for make in (bm.tuning_maps, bm.held_out_maps, bm.fresh_maps, bm.fresh2_maps):
            maps.update(make(folder))
        for name, m in maps.items():
            if isinstance(m, tuple):
                m, qs = m[0], m[1][:n_queries]
            else:
                qs = bm.queries(m, n_queries, np.random.default_rng(2))
            raw, simp, smo, curv, ts = [], [], [], [], []
            bad = n_smoothed = 0
            for i, (a, b) in enumerate(qs):
                r = ncrrt.plan(m, a, b, seed=i, max_iterations=5000)
                if not r.success:
                    continue
                sm = ncrrt.smooth_path(r, seed=i)
                ok = all(m.motion_free(p, q) for p, q in itertools.pairwise(sm.path))
                bad += not ok
                n_smoothed += sm.smoothed
                raw.append(r.length)
                simp.append(ncrrt.core.path_length(sm.simplified))
                smo.append(sm.length)
                if math.isfinite(sm.max_curvature):
                    curv.append(sm.max_curvature)
                ts.append(sm.time_s)
            total += len(raw)
            bad_total += bad
            fell_back += len(raw) - n_smoothed
            if not raw:
                print(f"| {name} | 0 | - | - | - | - | - | - | - |")
                continue
            kap = f"{statistics.median(curv):.3f}" if curv else "-"
            print(
                f"| {name} | {len(raw)} | {bad} | {n_smoothed} | {statistics.mean(raw):.2f} | "
                f"{statistics.mean(simp):.2f} | {statistics.mean(smo):.2f} | {kap} | "
                f"{1e3 * statistics.median(ts):.1f} |",
                flush=True,
            )
    print(
        f"\n{bad_total} invalid of {total} smoothed paths on {len(maps)} maps; "
        f"{fell_back} fell back to the shortcut path."
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_true", help="the default: a few minutes")
    g.add_argument("--full", action="store_true", help="more repeats, seeds and sizes")
    parts = ("iterations", "near", "anytime", "budget", "smoothing", "smoothing-maps", "all")
    ap.add_argument("--part", choices=parts, default="all")
    ap.add_argument("--paths", type=int, default=None, help="paths per scenario (smoothing)")
    ap.add_argument("--seeds", type=int, default=None, help="seeds of the anytime part")
    ap.add_argument("--queries", type=int, default=None, help="queries per map (smoothing-maps)")
    ap.add_argument("--ompl", action="store_true", help="also OMPL's planners (import ompl)")
    ap.add_argument(
        "--against",
        metavar="SRC",
        default=None,
        help="iterations part: alternate every run with the same run of another source "
        "tree (its src folder), and print its rows too",
    )
    ap.add_argument("--maps", nargs="+", default=None, help="iterations part: only these maps")
    ap.add_argument(
        "--sizes", type=int, nargs="+", default=list(SIZES), help="iterations part: tree sizes"
    )
    ap.add_argument("--no-scan", action="store_true", help="iterations part: not the scan")
    ap.add_argument("--repeats", type=int, default=None, help="iterations part: runs per figure")
    ap.add_argument(
        "--uniform",
        action="store_true",
        help="iterations part: also rrt-star with goal_bias 0 (rrt-basic's targets)",
    )
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        worker()
        return
    quick = not a.full
    seeds = a.seeds or (5 if quick else 20)
    ncrrt.plan(np.zeros((8, 8), dtype=bool), (1, 1), (6, 6), planner="rrt-star", seed=0)
    ncrrt.plan(np.zeros((8, 8), dtype=bool), (1, 1), (6, 6), planner="rrt-basic", seed=0)
    if a.part in ("iterations", "all"):
        per_iteration(quick, a.against, a.maps, tuple(a.sizes), not a.no_scan, a.uniform, a.repeats)
    if a.part in ("near", "all"):
        near_cost()
    if a.part in ("budget", "all"):
        budgets(seeds)
    if a.part in ("anytime", "all"):
        anytime(seeds, a.ompl)
    if a.part in ("smoothing", "all"):
        smoothing(a.paths or (30 if quick else 2500))
    if a.part in ("smoothing-maps", "all"):
        smoothing_maps(a.queries or (10 if quick else 150))


if __name__ == "__main__":
    main()
