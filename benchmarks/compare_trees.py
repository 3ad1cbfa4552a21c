"""Same trees as another checkout (issue 17: "it changes no tree").

Run by hand: python benchmarks/compare_trees.py --src OLD/src NEW/src [--seeds 6]

Each source folder runs in its own process (on PYTHONPATH, its own empty compile cache)
and plans every built-in tree planner on every world kind (a grid map, a box with a numba
validity function, a box with a Python one, an arm, a footprint, a car) toward every goal
kind (a point, a tolerance, a Box, a Disc; a car: its point and a Box) for seeds 0..N-1,
with a small iteration budget. Each run is reduced to a digest of its nodes and parents
(both trees), its iterations, success and counters (those both versions count); the
script prints how many runs differ, and which. A run that raises is recorded with its
error's type.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile

_RUN = r"""
import hashlib, json, sys
import numpy as np
from numba import njit
import ncrrt
from ncrrt.goals import Box, Disc

seeds = int(sys.argv[1])
grid = ncrrt.load_scenario("scenario1")
arm = ncrrt.load_scenario("arm-slot-2")
foot = ncrrt.load_scenario("piano-door")
try:
    car = ncrrt.load_scenario("car-map-radius")
except Exception:  # a checkout from before the car spaces
    car = None

@njit(cache=False)
def nb_free(q):
    return not (0.4 < q[0] < 0.6 and q[1] < 0.7)

def py_free(q):
    return not (0.4 < q[0] < 0.6 and q[1] < 0.7)

box_nb = ncrrt.BoxSpace([0, 0], [1, 1], nb_free, resolution=0.01)
box_py = ncrrt.BoxSpace([0, 0], [1, 1], py_free, resolution=0.01)
worlds = {
    "grid": (grid.map, grid.start, grid.goal, {}),
    "numba": (box_nb, (0.1, 0.1), (0.9, 0.1), {"step": 0.05}),
    "python": (box_py, (0.1, 0.1), (0.9, 0.1), {"step": 0.05}),
    "arm": (arm.map, arm.start, arm.goal, {}),
    "footprint": (foot.map, foot.start, foot.goal, {}),
}
if car is not None:
    worlds["car"] = (car.map, car.start, car.goal, {})

def goals(name, g):
    g = np.asarray(g, dtype=float)
    if name == "car":
        return {"point": (g, {}), "box": (Box(g - 0.5, g + 0.5, g), {})}
    span = 10.0 if name == "grid" else 0.05
    return {
        "point": (g, {}),
        "tolerance": (g, {"goal_tolerance": span}),
        "box": (Box(g - span, g + span, g), {}),
        "disc": (Disc(g, span), {}),
    }

out = {}
for planner in sorted(ncrrt.planners()):
    if getattr(ncrrt.get_planner(planner), "search", False):
        continue
    for wname, (space, s, g, kw) in worlds.items():
        for gname, (goal, gkw) in goals(wname, g).items():
            for seed in range(seeds):
                key = f"{planner}|{wname}|{gname}|{seed}"
                try:
                    r = ncrrt.plan(space, s, goal, planner=planner, seed=seed,
                                   max_iterations=300, **kw, **gkw)
                except Exception as e:
                    out[key] = "error " + type(e).__name__
                    continue
                h = hashlib.sha256()
                for a in (r.nodes, r.parents, r.nodes2, r.parents2):
                    h.update(np.ascontiguousarray(a).tobytes())
                out[key] = {"tree": h.hexdigest()[:16], "iterations": r.iterations,
                            "success": bool(r.success), "counts": dict(r.counts)}
json.dump(out, sys.stdout)
"""


def _differs(a, b) -> bool:
    """Two runs differ in their trees, iterations, success or a counter both count (a
    counter one version lacks is not compared); an error on either side differs unless
    both raised the same."""
    if isinstance(a, str) or isinstance(b, str):
        return a != b
    common = set(a["counts"]) & set(b["counts"])
    return any(a[f] != b[f] for f in ("tree", "iterations", "success")) or any(
        a["counts"][c] != b["counts"][c] for c in common
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", nargs=2, required=True, metavar=("OLD", "NEW"))
    ap.add_argument("--seeds", type=int, default=6)
    args = ap.parse_args()
    got = []
    for src in args.src:
        with tempfile.TemporaryDirectory() as cache:
            env = {**os.environ, "PYTHONPATH": os.path.abspath(src)}
            env.update(NUMBA_CACHE_DIR=cache, NCRRT_CACHE_DIR=cache)
            p = subprocess.run(
                [sys.executable, "-c", _RUN, str(args.seeds)],
                env=env,
                capture_output=True,
                text=True,
                check=False,
            )
            if p.returncode != 0:
                raise SystemExit(f"{src}: {p.stderr[-3000:]}")
            got.append(json.loads(p.stdout))
    old, new = got
    keys = sorted(set(old) & set(new))
    differ = [k for k in keys if _differs(old[k], new[k])]
    refused = sum(1 for k in keys if isinstance(new[k], str) and new[k] == old[k])
    only = len(set(old) ^ set(new))
    print(
        f"{len(keys)} runs in both ({args.seeds} seeds); {len(differ)} differ; {refused} "
        f"(not among those) refused by both alike; {only} runs only in one (a world kind "
        "or a planner the other lacks)"
    )
    for k in differ:
        print(f"  {k}: {old.get(k)} -> {new.get(k)}")


if __name__ == "__main__":
    main()
