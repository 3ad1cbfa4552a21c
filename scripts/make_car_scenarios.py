"""Write the car scenarios (Dubins and Reeds-Shepp) and their pictures into
src/ncrrt/scenarios/.

Run: PYTHONPATH=src python scripts/make_car_scenarios.py

Maps are PNGs (white free, black wall) read with a cell size in metres; x runs right
along columns, y down along rows, the heading counter-clockwise from +x in those
coordinates (so pi/2 points down the picture).

* car-parallel-park (Reeds-Shepp): a 4.0 m x 1.7 m car, turning radius 3.5 m, drives
  along a street and parks in an 8.0 m gap between two parked cars (4.4 m x 1.8 m) at the
  kerb; 24 m x 10 m, 0.1 m cells. Only a manoeuvre with reversing fits it in.
* car-doorway-turn (Dubins): a 1.4 m x 0.9 m cart, turning radius 1.6 m, drives down a
  2.5 m corridor and turns through a 1.6 m door in its side wall into a room; 16 m x
  12 m, 0.05 m cells. Forward only: it must swing wide to make the turn; the channel is
  the door.
* car-aisle-uturn (Dubins): a 1.6 m x 0.9 m tug, turning radius 1.5 m, drives into a 2.6
  m warehouse aisle between racks and must come back out the way it came; too narrow to
  turn in, so it drives to the 4.5 m cross aisle at the end, turns there and comes back;
  20 m x 14 m, 0.1 m cells. The channel is the cross aisle.
* car-map-radius (Reeds-Shepp): a round robot of radius 0.3 m (a disc footprint: the
  robot radius), turning radius 0.6 m, crosses the piano-door floor plan (12 m x 8 m,
  0.05 m cells) through the 1.0 m door (short route) or the 1.8 m one (long route).

Each scenario's `params` are its iteration budget and step; `plan` and `bench` use them
unless told otherwise.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parent.parent / "src" / "ncrrt" / "scenarios"


def _grid(width: float, height: float, cell: float) -> np.ndarray:
    return np.zeros((round(height / cell), round(width / cell)), dtype=bool)


def _block(b: np.ndarray, cell: float, x0: float, y0: float, x1: float, y1: float) -> None:
    b[round(y0 / cell) : round(y1 / cell), round(x0 / cell) : round(x1 / cell)] = True


def parallel_park() -> tuple[dict, np.ndarray]:
    cell = 0.1
    b = _grid(24.0, 10.0, cell)
    _block(b, cell, 0.0, 8.6, 24.0, 10.0)  # the pavement beyond the kerb
    _block(b, cell, 0.0, 0.0, 24.0, 0.4)  # the far side of the street
    _block(b, cell, 4.0, 6.6, 8.4, 8.4)  # parked car behind the gap
    _block(b, cell, 16.4, 6.6, 20.8, 8.4)  # parked car ahead of it
    meta = {
        "name": "car-parallel-park",
        "kind": "reeds_shepp",
        "description": "parallel parking: a 4.0 m x 1.7 m car (turning radius 3.5 m, "
        "forward and reverse) drives along the street and parks in the 8.0 m gap between "
        "two parked cars at the kerb; 24 m x 10 m street, 0.1 m cells",
        "map": "car-parallel-park-map.png",
        "cell_size": cell,
        "footprint": [4.0, 1.7],
        "turning_radius": 3.5,
        "start": [2.5, 4.0, 0.0],
        "goal": [12.4, 7.5, 0.0],
        "channels": [[9.4, 6.6, 15.4, 8.4]],
        "params": {"max_iterations": 100000, "step": 1.5},
    }
    return meta, b


def doorway_turn() -> tuple[dict, np.ndarray]:
    cell = 0.05
    b = _grid(16.0, 12.0, cell)
    _block(b, cell, 0.0, 0.0, 16.0, 2.0)  # above the corridor
    _block(b, cell, 14.0, 2.0, 16.0, 5.0)  # the corridor's end
    _block(b, cell, 0.0, 4.5, 16.0, 5.0)  # the wall between corridor and room
    b[round(4.5 / cell) : round(5.0 / cell), round(10.0 / cell) : round(11.6 / cell)] = False
    _block(b, cell, 0.0, 11.6, 16.0, 12.0)  # the room's far wall
    _block(b, cell, 0.0, 5.0, 0.4, 12.0)
    _block(b, cell, 15.6, 5.0, 16.0, 12.0)
    meta = {
        "name": "car-doorway-turn",
        "kind": "dubins",
        "description": "a doorway after a tight turn: a 1.4 m x 0.9 m cart (turning radius "
        "1.6 m, forward only) drives down a 2.5 m corridor and turns through a 1.6 m door "
        "in its side wall into the room beyond; 16 m x 12 m, 0.05 m cells",
        "map": "car-doorway-turn-map.png",
        "cell_size": cell,
        "footprint": [1.4, 0.9],
        "turning_radius": 1.6,
        "start": [1.5, 3.25, 0.0],
        "goal": [10.8, 8.0, math.pi / 2],
        "channels": [[10.0, 4.5, 11.6, 5.0]],
        "params": {"max_iterations": 20000, "step": 0.8},
    }
    return meta, b


def aisle_uturn() -> tuple[dict, np.ndarray]:
    cell = 0.1
    b = _grid(20.0, 14.0, cell)
    _block(b, cell, 0.0, 0.0, 20.0, 0.4)
    _block(b, cell, 0.0, 13.6, 20.0, 14.0)
    _block(b, cell, 19.6, 0.0, 20.0, 14.0)
    # racks along x, from the wall at x = 0 to the cross aisle at x = 15.1; aisles 2.6 m
    for y0 in (0.4, 4.0, 7.6, 11.2):
        _block(b, cell, 0.0, y0, 15.1, y0 + 1.0)
    meta = {
        "name": "car-aisle-uturn",
        "kind": "dubins",
        "description": "a U-turn at the end of a warehouse aisle: a 1.6 m x 0.9 m tug "
        "(turning radius 1.5 m, forward only) in a 2.6 m aisle between racks must leave "
        "it the way it came in; it turns in the 4.5 m cross aisle at the end; 20 m x 14 m, "
        "0.1 m cells",
        "map": "car-aisle-uturn-map.png",
        "cell_size": cell,
        "footprint": [1.6, 0.9],
        "turning_radius": 1.5,
        "start": [4.0, 6.3, 0.0],
        "goal": [6.0, 6.3, math.pi],
        "channels": [[15.1, 5.0, 19.6, 7.6]],
        "params": {"max_iterations": 20000, "step": 1.0},
    }
    return meta, b


def map_radius() -> tuple[dict, None]:
    meta = {
        "name": "car-map-radius",
        "kind": "reeds_shepp",
        "description": "a round robot of radius 0.3 m (turning radius 0.6 m, forward and "
        "reverse) crosses the piano-door floor plan: the 1.0 m door level with start and "
        "goal (short route) or the 1.8 m door at the far end (long route); 12 m x 8 m, "
        "0.05 m cells",
        "map": "piano-door-map.png",
        "cell_size": 0.05,
        "footprint": 0.3,
        "turning_radius": 0.6,
        "start": [3.0, 4.0, math.pi / 2],
        "goal": [9.0, 4.0, math.pi / 2],
        "channels": [[5.9, 3.5, 6.1, 4.5]],
        "params": {"max_iterations": 20000, "step": 0.5},
    }
    return meta, None


def main() -> None:
    import sys

    sys.path.insert(0, str(OUT.parent.parent))
    from PIL import Image

    from ncrrt.plot import save_cspace_scenario
    from ncrrt.scenario import load_scenario

    for meta, grid in (parallel_park(), doorway_turn(), aisle_uturn(), map_radius()):
        if grid is not None:
            Image.fromarray(np.where(grid, 0, 255).astype(np.uint8)).save(OUT / meta["map"])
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
