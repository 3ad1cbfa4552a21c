"""Maps drawn for issue 18's measurement of the defaults (benchmarks/bench_defaults.py).

Every map is made here from a seed, in code, as a boolean array (True = blocked) and
loaded as the format a user would have: MovingAI `.map` files (cells) and ROS YAML maps
(metres). The kinds the issue names:

- perfect mazes (random depth-first search) with 1-, 2- and 3-cell corridors and 1-cell
  walls, from 63 x 63 up to 511 x 511;
- square rooms with 1-cell walls joined by 1-cell doors (one door in every wall between
  two rooms), up to 512 x 512;
- random obstacles: independent blocked cells (MovingAI's random maps) and random
  rectangles;
- an office (ROS, 0.05 m cells): rooms off a corridor, desks and cabinets along the
  walls that leave 2- to 4-cell strips between them and the wall;
- small pockets: a map of open space with alcoves of 20-40 cells behind 1- or 2-cell
  openings; its queries start or end (or both) inside a pocket.

`draw(folder)` gives ``name -> (GridMap, queries or None)``; `queries(m, n, rng)` draws
connected queries (cell centres of one component) for a map without its own. Drawn once,
before the default rule was chosen, and not changed since.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
from PIL import Image
from scipy import ndimage

import ncrrt

SEED = 20261220


# ---------------------------------------------------------------- the kinds of map
def maze(rooms: int, width: int, rng: np.random.Generator) -> np.ndarray:
    """A perfect maze of rooms x rooms cells `width` wide, 1-cell walls: (rooms (width +
    1) + 1) cells a side."""
    pitch = width + 1
    size = rooms * pitch + 1
    b = np.ones((size, size), dtype=bool)
    seen = np.zeros((rooms, rooms), dtype=bool)
    seen[0, 0] = True
    stack = [(0, 0)]
    b[1 : 1 + width, 1 : 1 + width] = False
    while stack:
        i, j = stack[-1]
        nxt = [
            (i + a, j + c)
            for a, c in ((0, 1), (1, 0), (0, -1), (-1, 0))
            if 0 <= i + a < rooms and 0 <= j + c < rooms and not seen[i + a, j + c]
        ]
        if not nxt:
            stack.pop()
            continue
        ni, nj = nxt[int(rng.integers(len(nxt)))]
        seen[ni, nj] = True
        r0, c0 = 1 + min(i, ni) * pitch, 1 + min(j, nj) * pitch
        r1, c1 = 1 + max(i, ni) * pitch + width, 1 + max(j, nj) * pitch + width
        b[r0:r1, c0:c1] = False
        stack.append((ni, nj))
    return b


def rooms(size: int, room: int, rng: np.random.Generator) -> np.ndarray:
    """Rooms `room` cells square with 1-cell walls; one 1-cell door, at a random place,
    in every wall segment between two rooms (and the map's border walled)."""
    b = np.zeros((size, size), dtype=bool)
    b[0, :] = b[-1, :] = b[:, 0] = b[:, -1] = True
    walls = list(range(room + 1, size - 1, room + 1))
    for w in walls:
        b[w, :] = True
        b[:, w] = True
    edges = [0, *walls, size - 1]
    for w in walls:
        for a, z in itertools.pairwise(edges):
            if z - a < 2:
                continue
            b[w, int(rng.integers(a + 1, z))] = False  # a door in the horizontal wall
            b[int(rng.integers(a + 1, z)), w] = False  # and in the vertical one
    return b


def random_cells(size: int, density: float, rng: np.random.Generator) -> np.ndarray:
    return rng.random((size, size)) < density


def random_blocks(size: int, count: int, largest: int, rng: np.random.Generator) -> np.ndarray:
    b = np.zeros((size, size), dtype=bool)
    for _ in range(count):
        h, w = (int(v) for v in rng.integers(2, largest + 1, 2))
        r, c = (int(v) for v in rng.integers(0, size - 1, 2))
        b[r : r + h, c : c + w] = True
    return b


def office(rows: int, cols: int, rng: np.random.Generator) -> np.ndarray:
    """An office at 0.05 m cells: outer walls 4 cells thick, a 40-cell (2 m) corridor
    along the middle, rooms of 100-160 cells on both sides with 20-cell (1 m) doors onto
    it, and in every room desks and cabinets along the walls that leave a 2- to 4-cell
    strip (10-20 cm) between them and the wall; a strip also runs along the outer wall,
    3 cells wide, behind a row of cabinets."""
    b = np.zeros((rows, cols), dtype=bool)
    t = 4
    b[:t, :] = b[-t:, :] = b[:, :t] = b[:, -t:] = True
    mid = rows // 2
    c0, c1 = mid - 20, mid + 20  # the corridor's rows
    b[c0 - 2 : c0, :] = True
    b[c1 : c1 + 2, :] = True
    x = t
    while x < cols - t - 60:
        w = int(rng.integers(100, 161))
        x1 = min(x + w, cols - t)
        b[t:c0, x1 : x1 + 2] = True  # walls between rooms
        b[c1:-t, x1 : x1 + 2] = True
        for y0, y1, wall in ((t, c0 - 2, c0 - 2), (c1 + 2, rows - t, c1)):
            d = int(rng.integers(x + 10, max(x + 11, x1 - 30)))
            b[wall : wall + 2, d : d + 20] = False  # the door
            gap = int(rng.integers(2, 5))
            far = y0 if wall != y0 else y1  # the wall opposite the door
            depth = int(rng.integers(12, 24))
            if far == y0:
                b[y0 + gap : y0 + gap + depth, x + 2 + gap : x1 - gap] = True
            else:
                b[y1 - gap - depth : y1 - gap, x + 2 + gap : x1 - gap] = True
            side = int(rng.integers(2, 5))  # a cabinet along one side wall
            b[y0 + 30 : y1 - 30, x + 2 + side : x + 2 + side + 10] = True
        x = x1 + 2
    # cabinets along the outer wall of the corridor's far end, a 3-cell strip behind
    b[c0 + 8 : c1 - 8, cols - t - 3 - 12 : cols - t - 3] = True
    return b


def pockets(size: int, count: int, rng: np.random.Generator) -> tuple[np.ndarray, list]:
    """Open space with `count` pockets: walled alcoves of 20-40 free cells (4-8 cells a
    side), each behind one opening of 1 or 2 cells; and a few blocks in between.
    Returns (blocked, the pockets' free cells as (row, col) arrays)."""
    b = random_blocks(size, size // 8, 6, rng)
    b[0, :] = b[-1, :] = b[:, 0] = b[:, -1] = True
    inner = []
    taken = np.zeros_like(b)
    tries = 0
    while len(inner) < count and tries < 50 * count:
        tries += 1
        h, w = (int(v) for v in rng.integers(4, 9, 2))
        if not 20 <= h * w <= 40:
            continue
        r, c = (int(v) for v in rng.integers(2, size - w - 4, 2))
        box = (slice(r - 1, r + h + 1), slice(c - 1, c + w + 1))
        if taken[r - 3 : r + h + 3, c - 3 : c + w + 3].any():
            continue
        b[box] = True
        b[r : r + h, c : c + w] = False
        taken[box] = True
        side = int(rng.integers(4))
        n = int(rng.integers(1, 3))
        if side == 0:
            at = c + int(rng.integers(0, w - n + 1))
            b[r - 1, at : at + n] = False
            b[r - 3 : r - 1, at : at + n] = False  # the way out is kept free
        elif side == 1:
            at = c + int(rng.integers(0, w - n + 1))
            b[r + h, at : at + n] = False
            b[r + h + 1 : r + h + 3, at : at + n] = False
        elif side == 2:
            at = r + int(rng.integers(0, h - n + 1))
            b[at : at + n, c - 1] = False
            b[at : at + n, c - 3 : c - 1] = False
        else:
            at = r + int(rng.integers(0, h - n + 1))
            b[at : at + n, c + w] = False
            b[at : at + n, c + w + 1 : c + w + 3] = False
        cells = np.argwhere(~b[r : r + h, c : c + w]) + np.array([r, c])
        inner.append(cells)
    return b, inner


# ---------------------------------------------------------------- files
def write_movingai(folder: Path, blocked: np.ndarray, name: str) -> Path:
    rows = ["".join("@" if v else "." for v in r) for r in blocked]
    p = folder / f"{name}.map"
    p.write_text(f"type octile\nheight {len(rows)}\nwidth {len(rows[0])}\nmap\n" + "\n".join(rows))
    return p


def write_ros(folder: Path, blocked: np.ndarray, res: float, name: str) -> Path:
    img = np.where(blocked, 0, 254).astype(np.uint8)
    Image.fromarray(img).save(folder / f"{name}.pgm")
    y = folder / f"{name}.yaml"
    y.write_text(
        f"image: {name}.pgm\nresolution: {res}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return y


# ---------------------------------------------------------------- queries
def queries(m: ncrrt.GridMap, n: int, rng: np.random.Generator) -> list:
    """`n` queries: pairs of distinct cell centres drawn uniformly from the largest
    4-connected component of the free cells (so every query is connected)."""
    labels, _ = ndimage.label(~m.blocked)
    big = int(np.argmax(np.bincount(labels.ravel())[1:])) + 1
    cells = np.argwhere(labels == big)
    out = []
    for _ in range(n):
        (r0, c0), (r1, c1) = cells[rng.choice(len(cells), 2, replace=False)]
        out.append((m.cell_center(c0, r0), m.cell_center(c1, r1)))
    return out


def strip_queries(m: ncrrt.GridMap, n: int, rng: np.random.Generator) -> list:
    """`n` queries in the largest component: every other one starts in a cell at most 2
    cells (centre to centre) from an obstacle (in a strip or along a wall), the rest
    start anywhere; ends anywhere."""
    labels, _ = ndimage.label(~m.blocked)
    big = int(np.argmax(np.bincount(labels.ravel())[1:])) + 1
    free = labels == big
    clear = ndimage.distance_transform_edt(np.pad(~m.blocked, 1, constant_values=False))
    near = np.argwhere(free & (clear[1:-1, 1:-1] <= 2.0))
    cells = np.argwhere(free)
    out = []
    for i in range(n):
        r0, c0 = (near if i % 2 == 0 else cells)[
            int(rng.integers(len(near if i % 2 == 0 else cells)))
        ]
        r1, c1 = cells[int(rng.integers(len(cells)))]
        if (r0, c0) == (r1, c1):
            r1, c1 = cells[(int(rng.integers(len(cells))) + 1) % len(cells)]
        out.append((m.cell_center(c0, r0), m.cell_center(c1, r1)))
    return out


def pocket_queries(m: ncrrt.GridMap, inner: list, n: int, rng: np.random.Generator) -> list:
    """`n` queries on the pockets map: a third start and end in the same pocket, a third
    start in a pocket and end in another, a third start in a pocket and end anywhere in
    its component; endpoints are cell centres."""
    labels, _ = ndimage.label(~m.blocked)
    out = []
    while len(out) < n:
        kind = len(out) % 3
        a = inner[int(rng.integers(len(inner)))]
        r0, c0 = a[int(rng.integers(len(a)))]
        if kind == 0:
            r1, c1 = a[int(rng.integers(len(a)))]
        elif kind == 1:
            b = inner[int(rng.integers(len(inner)))]
            r1, c1 = b[int(rng.integers(len(b)))]
        else:
            same = np.argwhere(labels == labels[r0, c0])
            r1, c1 = same[int(rng.integers(len(same)))]
        if (r0, c0) == (r1, c1) or labels[r0, c0] != labels[r1, c1]:
            continue
        out.append((m.cell_center(c0, r0), m.cell_center(c1, r1)))
    return out


# ---------------------------------------------------------------- the set
def draw(folder: Path, n_queries: int = 30) -> dict:
    """The fresh maps of issue 18, name -> (GridMap, queries)."""
    rng = np.random.default_rng(SEED)
    grids = {
        "maze-63-1": maze(31, 1, rng),
        "maze-127-1": maze(63, 1, rng),
        "maze-255-1": maze(127, 1, rng),
        "maze-511-1": maze(255, 1, rng),
        "maze-511-2": maze(170, 2, rng),
        "maze-509-3": maze(127, 3, rng),
        "maze-130-2": maze(43, 2, rng),
        "maze-129-3": maze(32, 3, rng),
        "rooms-128-9-door-1": rooms(128, 9, rng),
        "rooms-256-15-door-1": rooms(256, 15, rng),
        "rooms-512-31-door-1": rooms(512, 31, rng),
        "random-128-cells-25": random_cells(128, 0.25, rng),
        "random-512-cells-30": random_cells(512, 0.30, rng),
        "random-512-blocks": random_blocks(512, 900, 24, rng),
    }
    out = {}
    for name, b in grids.items():
        m = ncrrt.load_map(write_movingai(folder, b, name))
        out[f"{name} (.map)"] = (m, queries(m, n_queries, rng))
    b = office(300, 800, rng)
    m = ncrrt.load_map(write_ros(folder, b, 0.05, "office-strips"))
    out["office 40 x 15 m, strips (.yaml)"] = (m, strip_queries(m, n_queries, rng))
    b, inner = pockets(256, 40, rng)
    m = ncrrt.load_map(write_movingai(folder, b, "pockets-256"))
    out["pockets-256 (.map)"] = (m, pocket_queries(m, inner, n_queries, rng))
    return out
