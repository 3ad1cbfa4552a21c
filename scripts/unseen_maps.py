"""Maps the planners' designs never saw: random narrow-passage problems, for judging a
planner beyond the four shipped scenarios (issue 8, item 6).

Each map is 500 x 500 px with 1-3 walls across it, in random places; each wall has one
narrow gap (4-18 px wide, at a random height; the wall 6-80 px thick, so the gap is a
slit or a long channel) and leaves a detour round one end (40-90 px wide, at the top or
the bottom, chosen at random per wall). Random small blocks clutter the open space.
Start and goal sit left of the first wall and right of the last one. A path is "short"
when it passes through every gap (the scenario's channel regions), as for the shipped
scenarios; problems where the short route is not the shorter one are redrawn (checked
with `ncrrt.routes.shortest_route`).

    python scripts/unseen_maps.py --planners ncrrt ncrrt-bridge --maps 20 --trials 20
prints one table: per planner, success, short-route fraction (with a Wilson interval)
and the median time, pooled over the maps, plus the worst map's short-route fraction.
"""

from __future__ import annotations

import argparse
import statistics

import numpy as np

import ncrrt
from ncrrt.routes import shortest_route
from ncrrt.scenario import Scenario
from ncrrt.stats import wilson

SIZE = 500


def make_map(seed: int) -> Scenario:
    """One random narrow-passage problem (redrawn until the channel route is shorter)."""
    rng = np.random.default_rng([8, seed])
    while True:
        n_walls = int(rng.integers(1, 4))
        xs = np.sort(rng.choice(np.arange(130, 380, 10), size=n_walls, replace=False))
        if n_walls > 1 and np.min(np.diff(xs)) < 90:
            continue
        blocked = np.zeros((SIZE, SIZE), dtype=bool)
        channels = []
        for x in xs:
            thick = int(rng.integers(6, 81 if n_walls == 1 else 31))
            gap = int(rng.integers(4, 19))
            detour = int(rng.integers(40, 91))
            top = bool(rng.integers(0, 2))
            y0, y1 = (detour, SIZE) if top else (0, SIZE - detour)
            gy = int(rng.integers(y0 + 40, y1 - 40 - gap))
            x0 = int(x) - thick // 2
            blocked[y0:y1, x0 : x0 + thick] = True
            blocked[gy : gy + gap, x0 : x0 + thick] = False
            channels.append((float(x0), float(gy), float(x0 + thick), float(gy + gap)))
        # clutter: small blocks in the open, away from the walls, start and goal
        start = (float(rng.integers(20, xs[0] - 60)), float(rng.integers(20, SIZE - 20)))
        goal = (float(rng.integers(xs[-1] + 60, SIZE - 20)), float(rng.integers(20, SIZE - 20)))
        for _ in range(int(rng.integers(0, 25))):
            w, h = int(rng.integers(5, 30)), int(rng.integers(5, 30))
            cx, cy = int(rng.integers(0, SIZE - w)), int(rng.integers(0, SIZE - h))
            if np.any(np.abs(xs - (cx + w / 2)) < 60):
                continue
            if any(
                abs(p[0] - (cx + w / 2)) < w / 2 + 15 and abs(p[1] - (cy + h / 2)) < h / 2 + 15
                for p in (start, goal)
            ):
                continue
            blocked[cy : cy + h, cx : cx + w] = True
        gm = ncrrt.GridMap(blocked)
        if gm.motion_free(start, goal):
            continue
        short = shortest_route(gm, start, goal)[0]
        # every gap must be on the shortest route: avoiding any one costs 10% or more
        detours = [shortest_route(gm, start, goal, avoid=[c])[0] for c in channels]
        if not np.isfinite(short) or min(detours) < 1.1 * short:
            continue
        longer = shortest_route(gm, start, goal, avoid=channels)[0]
        return Scenario(
            f"unseen{seed}",
            gm,
            start,
            goal,
            channels,
            f"{n_walls} wall(s), random gaps and clutter (scripts/unseen_maps.py, seed {seed})",
            short,
            longer,
        )


def evaluate(planners, maps: int, trials: int, first: int = 0, per_map=None, **params):
    """{planner: (successes, runs, short, times, worst short fraction)} over the maps;
    `per_map(scenario, {planner: (successes, short)})` is called after each map."""
    out = {p: [0, 0, 0, [], 1.0] for p in planners}
    for m in range(first, first + maps):
        sc = make_map(m)
        mine = {}
        for p in planners:
            ok = short = 0
            for seed in range(trials):
                r = ncrrt.plan(sc.map, sc.start, sc.goal, planner=p, seed=seed, **params)
                out[p][3].append(r.time_s)
                if r.success:
                    ok += 1
                    short += sc.route_of(r.path) == "short"
            out[p][0] += ok
            out[p][1] += trials
            out[p][2] += short
            out[p][4] = min(out[p][4], short / ok if ok else 0.0)
            mine[p] = (ok, short)
        if per_map is not None:
            per_map(sc, mine)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--planners", nargs="+", default=["rrt-basic", "ncrrt", "ncrrt-bridge"])
    ap.add_argument("--maps", type=int, default=20)
    ap.add_argument("--first", type=int, default=0, help="seed of the first map")
    ap.add_argument("--trials", type=int, default=20, help="seeded runs per planner and map")
    ap.add_argument("--per-map", action="store_true", help="also print each map's row")
    args = ap.parse_args()

    def row(sc, got):
        cells = ", ".join(f"{p} {k}/{ok}" for p, (ok, k) in got.items())
        print(
            f"{sc.name}: {sc.description}; channels {sc.channels}; "
            f"short {sc.short_route_length:.0f} / long {sc.long_route_length:.0f} px; "
            f"short routes of successes: {cells}",
            flush=True,
        )

    res = evaluate(
        args.planners, args.maps, args.trials, args.first, per_map=row if args.per_map else None
    )
    print(
        f"{args.maps} maps (seeds {args.first}..{args.first + args.maps - 1}), "
        f"{args.trials} runs each"
    )
    print("| planner | success | short-route fraction (95% CI) | worst map | median time (ms) |")
    print("|---|---|---|---|---|")
    for p, (ok, n, short, times, worst) in res.items():
        lo, hi = wilson(short, ok) if ok else (0.0, 0.0)
        frac = short / ok if ok else 0.0
        print(
            f"| {p} | {ok / n:.2f} | {frac:.2f} ({lo:.2f}-{hi:.2f}) | {worst:.2f} | "
            f"{statistics.median(times) * 1e3:.2f} |"
        )


if __name__ == "__main__":
    main()
