"""Draw the four benchmark scenarios shipped in src/ncrrt/scenarios/ (SPEC section 7).

Run: python scripts/make_scenarios.py   (rewrites the PNG and JSON files)

Each scenario is a 500 x 500 map (white free, black obstacle) built from rectangles, a
start, a goal, and the channel regions of its short route. The reference lengths come
from `ncrrt.routes.shortest_route` (16-connected Dijkstra with exact motion checks, an
upper bound within 2.7% of the any-angle length): the short route is the shortest path
overall (checked to pass every channel), the long route the shortest path with the
channel regions treated as obstacles.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from PIL import Image

import ncrrt
from ncrrt.routes import passes_through, shortest_route

OUT = Path(__file__).resolve().parent.parent / "src" / "ncrrt" / "scenarios"
SIZE = 500
BORDER = 4

# (name, description, obstacles (x0, y0, x1, y1), openings carved back (x0, y0, x1, y1),
#  start, goal) -- openings are the channel regions
SCENARIOS = [
    (
        "scenario1",
        "One narrow channel (12 px wide, 20 px long) through a wall; the long way goes "
        "round the wall's lower end.",
        [(240, 0, 260, 440)],
        [(240, 84, 260, 96)],
        (70.0, 30.0),
        (430.0, 30.0),
    ),
    (
        "scenario2",
        "An easier channel (18 px wide, 10 px long) through a thin wall, near the line "
        "from start to goal; the long way goes round the wall's lower end.",
        [(245, 0, 255, 460)],
        [(245, 170, 255, 188)],
        (60.0, 40.0),
        (440.0, 40.0),
    ),
    (
        "scenario3",
        "A long narrow channel (12 px wide, about 360 px long, with two bends) through a "
        "solid block; the long way goes round the block.",
        [(100, 0, 400, 440)],
        [(100, 244, 256, 256), (244, 244, 256, 306), (244, 294, 400, 306)],
        (50.0, 60.0),
        (450.0, 80.0),
    ),
    (
        "scenario4",
        "Three narrow openings (12 px wide, 20 px long) in series through three walls, "
        "staggered; the long way goes round all three walls.",
        [(140, 0, 160, 440), (240, 0, 260, 440), (340, 0, 360, 440)],
        [(140, 120, 160, 132), (240, 200, 260, 212), (340, 120, 360, 132)],
        (50.0, 40.0),
        (450.0, 40.0),
    ),
]


def build(obstacles, openings) -> np.ndarray:
    blocked = np.zeros((SIZE, SIZE), dtype=bool)
    blocked[:BORDER, :] = blocked[-BORDER:, :] = True
    blocked[:, :BORDER] = blocked[:, -BORDER:] = True
    for x0, y0, x1, y1 in obstacles:
        blocked[y0:y1, x0:x1] = True
    for x0, y0, x1, y1 in openings:
        blocked[y0:y1, x0:x1] = False
    return blocked


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    for name, desc, obstacles, openings, start, goal in SCENARIOS:
        blocked = build(obstacles, openings)
        m = ncrrt.GridMap(blocked)
        short, short_path = shortest_route(m, start, goal)
        long, _ = shortest_route(m, start, goal, avoid=openings)
        assert all(passes_through(short_path, r) for r in openings), name
        assert not m.motion_free(start, goal), f"{name}: the straight segment is free"
        Image.fromarray(np.where(blocked, 0, 255).astype(np.uint8)).save(OUT / f"{name}.png")
        meta = {
            "name": name,
            "description": desc,
            "map": f"{name}.png",
            "start": list(start),
            "goal": list(goal),
            "channels": [list(map(float, r)) for r in openings],
            "short_route_length": round(short, 2),
            "long_route_length": round(long, 2),
            "made_by": "scripts/make_scenarios.py (rectangles; lengths by "
            "ncrrt.routes.shortest_route, 16-connected, within 2.7% above any-angle)",
        }
        (OUT / f"{name}.json").write_text(json.dumps(meta, indent=2) + "\n")
        print(f"{name}: short {short:.0f}, long {long:.0f}")


if __name__ == "__main__":
    main()
