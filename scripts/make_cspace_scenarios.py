"""Write the C-space benchmark scenarios and their pictures into src/ncrrt/scenarios/.

Run: PYTHONPATH=src python scripts/make_cspace_scenarios.py

* arm-slot-2, arm-slot-4: a 2- and a 4-link arm on a wrapping base joint, its other
  joints limited to +-2.3 rad, moves from below to above a wall that lies on the x axis
  from just beyond its first link(s) to beyond its reach. Two routes: the short one
  turns joint 0 the short way (about 2 rad), which only works with the arm curled so
  that it slips through the slot between the wall's inner end and the upper arm (a
  narrow passage in C-space: the elbow near its limit); the long one swings joint 0
  round the back (about 4.3 rad), wide open. (A slot *in* such a wall cannot be used:
  a chain rooted on the wall's line that threads a slot in it stays threaded, so the
  passage is at the wall's end.) Route: the elbow (joint 1, `route_joint`) passes the
  channel at (L0, 0), which only the short way does.
* arm-gap-7: a 7-link arm pokes its last link through the one narrow gap of a wall in
  front of it (a goal configuration has its links through one gap,
  so this one has a single route: the classification counts it as short). Budget
  10,000 iterations (the scenario's `params`); two-tree planners solve it in a few
  hundred, one-tree goal-biased ones rarely.
* piano-door: a 2.0 m x 0.6 m rectangle on a 12 m x 8 m floor plan (0.05 m cells)
  crosses from one room to the other: through a 1.0 m door level with start and goal
  (shorter than the piano: it must turn to pass; the short, narrow route) or through a
  1.8 m door at the far end of the wall (the long route).

Route classification (as S1-S4's channel regions, SPEC section 5): a path takes the
short route when the workspace point that follows it (the arm's `route_joint`, else its
tip; the piano's centre; at densely interpolated configurations) passes through every
channel rectangle. A scenario's `params` (iteration budgets) are what `plan` and `bench`
use unless told otherwise (`suggested_params`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parent.parent / "src" / "ncrrt" / "scenarios"


def rect(x0: float, y0: float, x1: float, y1: float) -> list[list[float]]:
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def arm_slot_2() -> dict:
    return {
        "name": "arm-slot-2",
        "kind": "arm",
        "description": "2-link arm (1.0, 0.8; elbow limited to +-2.3 rad) moves from below "
        "to above a wall on the x axis (x = 1.05-2.2): short route, fold the forearm to "
        "slip through the slot between the wall's end and the upper arm (a 0.19 rad wide "
        "passage at the elbow's limit); long route, swing round the back",
        "links": [1.0, 0.8],
        "base": [0.0, 0.0],
        "joints": [None, [-2.3, 2.3]],
        "polygons": [rect(1.05, -0.05, 2.2, 0.05)],
        "start": [-1.0, 1.6],
        "goal": [1.0, 1.6],
        "route_joint": 1,
        "channels": [[0.97, -0.02, 1.03, 0.02]],
    }


def arm_slot_4() -> dict:
    return {
        "name": "arm-slot-4",
        "kind": "arm",
        "description": "4-link arm (0.5, 0.45, 0.4, 0.35; joints 1-3 limited to +-2.3 rad) "
        "moves from below to above a wall on the x axis (x = 0.95-2.0): short route, curl "
        "links 1-3 to slip through the slot between the wall's end and the first link; "
        "long route, swing round the back",
        "links": [0.5, 0.45, 0.4, 0.35],
        "base": [0.0, 0.0],
        "joints": [None, [-2.3, 2.3], [-2.3, 2.3], [-2.3, 2.3]],
        "polygons": [rect(0.95, -0.05, 2.0, 0.05)],
        "start": [-1.6, 1.2, 0.8, 0.6],
        "goal": [1.0, 1.2, 0.8, 0.6],
        "route_joint": 1,
        "channels": [[0.47, -0.02, 0.53, 0.02]],
        "params": {"max_iterations": 5000},
    }


def arm_gap_7() -> dict:
    return {
        "name": "arm-gap-7",
        "kind": "arm",
        "description": "7-link arm (0.3 each, joints limited to +-2.6 rad) reaches from a "
        "curl on its left to poke its last link through a 0.40-wide gap in a wall at "
        "x = 1.55-1.65 (the tip at (1.75, 0)) (back wall at x = 1.9); the gap is the only "
        "way, so every path takes the narrow route",
        "links": [0.3] * 7,
        "base": [0.0, 0.0],
        "joints": [[-2.6, 2.6]] * 7,
        "polygons": [
            rect(1.55, -2.5, 1.65, -0.2),
            rect(1.55, 0.2, 1.65, 2.5),
        ],
        "start": [2.0, 0.6, 0.6, 0.6, 0.6, 0.6, 0.6],
        "goal": [0.6365, 0.0, 0.0, -1.273, 0.0, 0.0, 0.6365],
        "channels": [[1.55, -0.2, 1.65, 0.2]],
        "params": {"max_iterations": 10000},
    }


def piano_map() -> np.ndarray:
    """The floor plan, rows top to bottom, True = wall (0.05 m cells, 240 x 160)."""
    cell = 0.05
    cols, rows = 240, 160
    b = np.zeros((rows, cols), dtype=bool)
    t = 4  # outer wall 0.2 m
    b[:t, :] = b[-t:, :] = True
    b[:, :t] = b[:, -t:] = True

    def ys(y0: float, y1: float) -> slice:
        return slice(round(y0 / cell), round(y1 / cell))

    wall = slice(round(5.9 / cell), round(6.1 / cell))
    b[:, wall] = True
    b[ys(3.5, 4.5), wall] = False  # the 1.0 m door, level with start and goal
    b[ys(6.0, 7.8), wall] = False  # the 1.8 m door at the far end
    return b


def piano_door() -> dict:
    return {
        "name": "piano-door",
        "kind": "footprint",
        "description": "2.0 m x 0.6 m piano, start and goal heading pi/2 (longer than "
        "either door is wide): a 1.0 m door level with start and goal (short route) or a "
        "1.8 m door at the far end (long route); 12 m x 8 m floor plan, 0.05 m cells",
        "map": "piano-door-map.png",
        "cell_size": 0.05,
        "footprint": [2.0, 0.6],
        "start": [3.0, 4.0, math.pi / 2],
        "goal": [9.0, 4.0, math.pi / 2],
        "channels": [[5.9, 3.5, 6.1, 4.5]],
    }


def main() -> None:
    import sys

    sys.path.insert(0, str(OUT.parent.parent))
    from PIL import Image

    from ncrrt.plot import save_cspace_scenario
    from ncrrt.scenario import load_scenario

    Image.fromarray(np.where(piano_map(), 0, 255).astype(np.uint8)).save(OUT / "piano-door-map.png")
    for meta in (arm_slot_2(), arm_slot_4(), arm_gap_7(), piano_door()):
        path = OUT / f"{meta['name']}.json"
        path.write_text(json.dumps(meta, indent=1) + "\n")
        sc = load_scenario(str(path))
        for what in ("start", "goal"):
            q = getattr(sc, what)
            assert sc.map.is_free(q), f"{meta['name']}: {what} {q} is not free"
        save_cspace_scenario(sc, OUT / f"{meta['name']}.png")
        print("wrote", path.name)


if __name__ == "__main__":
    main()
