"""Draw two demo maps in real-map formats, for benchmarks on your own maps.

- ``rooms64.map`` + ``rooms64.map.scen``: a 64 x 64 MovingAI grid of 4 x 4 rooms with doors
  and a few trees, and 20 queries, 5 in each of buckets 2, 5, 8 and 12. Each query's
  optimal length is MovingAI's: the shortest 8-connected path, diagonal steps sqrt(2)
  that may not cut a blocked corner, computed here by Dijkstra.
- ``office.yaml`` + ``office.pgm``: a 20 m x 15 m ROS map at 0.05 m (400 x 300 px): a
  corridor with offices on both sides, doors, desks, and unknown space outside the walls.

Everything is drawn from a fixed seed, so the files are the same on every run::

    python scripts/make_real_map_demos.py demos/
"""

from __future__ import annotations

import argparse
import heapq
import itertools
import math
from pathlib import Path

import numpy as np
from PIL import Image

SQRT2 = math.sqrt(2.0)


# ---------------------------------------------------------------- MovingAI
def rooms_grid(rng: np.random.Generator, size: int = 64, rooms: int = 4) -> np.ndarray:
    """True = blocked: walls between `rooms` x `rooms` rooms, one door of 2-4 cells in
    every inner wall segment, and a few 1-2 cell trees inside the rooms."""
    b = np.zeros((size, size), dtype=bool)
    pitch = size // rooms
    for k in range(1, rooms):
        b[k * pitch, :] = True
        b[:, k * pitch] = True
    for k in range(1, rooms):  # a door in every wall segment between two rooms
        for j in range(rooms):
            lo = j * pitch + 1
            w = int(rng.integers(2, 5))
            at = int(rng.integers(lo, lo + pitch - 1 - w))
            b[k * pitch, at : at + w] = False  # horizontal wall, door along x
            at = int(rng.integers(lo, lo + pitch - 1 - w))
            b[at : at + w, k * pitch] = False  # vertical wall, door along y
    for _ in range(24):  # trees, away from the walls so no door is closed
        r, c = (int(v) for v in rng.integers(0, size, 2))
        if r % pitch in (0, 1, pitch - 1) or c % pitch in (0, 1, pitch - 1):
            continue
        b[r : r + int(rng.integers(1, 3)), c : c + int(rng.integers(1, 3))] = True
    return b


def octile_distances(blocked: np.ndarray, start: tuple[int, int]) -> np.ndarray:
    """Shortest 8-connected path lengths from cell `start` (col, row) to every cell: unit
    orthogonal steps, sqrt(2) diagonal steps that need both side cells free."""
    rows, cols = blocked.shape
    dist = np.full(blocked.shape, np.inf)
    c0, r0 = start
    dist[r0, c0] = 0.0
    heap = [(0.0, r0, c0)]
    while heap:
        d, r, c = heapq.heappop(heap)
        if d > dist[r, c]:
            continue
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                if dr == dc == 0:
                    continue
                nr, nc = r + dr, c + dc
                if not (0 <= nr < rows and 0 <= nc < cols) or blocked[nr, nc]:
                    continue
                if dr and dc and (blocked[r, nc] or blocked[nr, c]):
                    continue  # no corner cutting
                nd = d + (SQRT2 if dr and dc else 1.0)
                if nd < dist[nr, nc]:
                    dist[nr, nc] = nd
                    heapq.heappush(heap, (nd, nr, nc))
    return dist


def scen_queries(
    blocked: np.ndarray, rng: np.random.Generator, buckets=(2, 5, 8, 12), per_bucket: int = 5
) -> list[tuple[int, int, int, int, int, float]]:
    """(bucket, sx, sy, gx, gy, optimal) rows: `per_bucket` queries in each bucket, where
    a query's bucket is floor(optimal / 4), as in the MovingAI benchmark sets."""
    free = np.argwhere(~blocked)  # (row, col)
    want = {b: [] for b in buckets}
    while any(len(v) < per_bucket for v in want.values()):
        r, c = free[rng.integers(len(free))]
        dist = octile_distances(blocked, (int(c), int(r)))
        for b in buckets:
            if len(want[b]) >= per_bucket:
                continue
            ok = np.argwhere((dist >= 4 * b) & (dist < 4 * (b + 1)))
            if len(ok):
                gr, gc = ok[rng.integers(len(ok))]
                want[b].append((b, int(c), int(r), int(gc), int(gr), float(dist[gr, gc])))
    return [q for b in buckets for q in want[b]]


def write_movingai(folder: Path, seed: int = 7) -> tuple[Path, Path]:
    rng = np.random.default_rng(seed)
    blocked = rooms_grid(rng)
    trees = np.zeros_like(blocked)
    pitch = blocked.shape[0] // 4
    idx = np.arange(blocked.shape[0])
    walls = (idx % pitch == 0) & (idx > 0)
    trees[:] = blocked
    trees[walls, :] = False
    trees[:, walls] = False
    h, w = blocked.shape
    chars = np.where(trees, "T", np.where(blocked, "@", "."))
    m = folder / "rooms64.map"
    m.write_text(
        f"type octile\nheight {h}\nwidth {w}\nmap\n" + "\n".join("".join(r) for r in chars) + "\n"
    )
    lines = ["version 1"]
    for b, sx, sy, gx, gy, opt in scen_queries(blocked, rng):
        lines.append(f"{b}\t{m.name}\t{w}\t{h}\t{sx}\t{sy}\t{gx}\t{gy}\t{opt:.8f}")
    s = folder / "rooms64.map.scen"
    s.write_text("\n".join(lines) + "\n")
    return m, s


# ---------------------------------------------------------------- ROS
def office_image(rng: np.random.Generator, res: float = 0.05) -> np.ndarray:
    """A 20 m x 15 m office as a map_server image: 254 free, 0 occupied, 205 unknown."""
    W, H = round(20 / res), round(15 / res)

    def px(m: float) -> int:
        return round(m / res)

    img = np.full((H, W), 205, np.uint8)  # unknown outside the building
    x0, y0, x1, y1 = px(0.5), px(0.5), W - px(0.5), H - px(0.5)
    img[y0:y1, x0:x1] = 254
    wall = px(0.15)
    for a in (y0, y1 - wall):
        img[a : a + wall, x0:x1] = 0
    img[y0:y1, x0 : x0 + wall] = 0
    img[y0:y1, x1 - wall : x1] = 0
    # a corridor 2 m wide across the middle; offices of 3-4 m above and below
    cy0, cy1 = H // 2 - px(1.0), H // 2 + px(1.0)
    img[cy0 : cy0 + wall, x0:x1] = 0
    img[cy1 - wall : cy1, x0:x1] = 0
    walls = [x0]  # office walls along the corridor; the last office is 2-6 m wide
    while walls[-1] + px(6.0) <= x1:
        walls.append(walls[-1] + px(float(rng.uniform(3.0, 4.0))))
    walls.append(x1)
    for x, nxt in itertools.pairwise(walls):
        if nxt < x1:
            img[y0:cy0, nxt : nxt + wall] = 0  # office walls, top row
            img[cy1:y1, nxt : nxt + wall] = 0  # and bottom row
        for band, (ya, yb) in (("top", (y0, cy0)), ("bottom", (cy1, y1))):
            door = px(0.9)
            dx = int(rng.integers(x + wall + px(0.2), nxt - door - px(0.2)))
            wy = cy0 if band == "top" else cy1 - wall
            img[wy : wy + wall, dx : dx + door] = 254  # a 0.9 m door to the corridor
            # a desk of 1.4 m x 0.7 m against the outer wall
            desk_x = int(rng.integers(x + wall + px(0.3), nxt - px(1.7)))
            dy = ya + wall + px(0.2) if band == "top" else yb - wall - px(0.9)
            img[dy : dy + px(0.7), desk_x : desk_x + px(1.4)] = 0
    return img


def write_ros(folder: Path, seed: int = 11, res: float = 0.05) -> Path:
    img = office_image(np.random.default_rng(seed), res)
    Image.fromarray(img).save(folder / "office.pgm")
    y = folder / "office.yaml"
    y.write_text(
        f"image: office.pgm\nresolution: {res}\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n"
    )
    return y


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", nargs="?", default="demos", help="output folder (default demos)")
    args = ap.parse_args(argv)
    folder = Path(args.folder)
    folder.mkdir(parents=True, exist_ok=True)
    m, s = write_movingai(folder)
    y = write_ros(folder)
    for p in (m, s, y, folder / "office.pgm"):
        print(p)


if __name__ == "__main__":
    main()
