"""How often BoxSpace paths cross thin obstacles, by motion-check resolution (issue 10,
item 4). Run by hand: python benchmarks/bench_box_resolution.py [--queries 20]

The worlds are this script's own: convex polytopes ``{x : A x <= c}`` (closed) with
thickness t = 0.005, 0.01 and 0.02 of the side of the unit box:

* ``walls-2d``: three vertical walls across the unit square, one gap of 0.06 each;
* ``slats-2d``: two barriers of slanted bars (rotated rectangles) from the bottom edge
  to the top one, a gap of about 0.08 in each;
* ``walls-3d``: two walls across the unit cube with a 0.12 x 0.12 window each (the
  windows at different places) and a free-standing plate between them, turned 40
  degrees about z.

Each query draws a start left of every obstacle and a goal right of them (seeded), so
every path has to get past every wall. For each resolution f (as a fraction of the
box's longest side, BoxSpace's unit), each planner and step, each query is planned with
the same seed, a numba validity function (an exact point test) and the resolution rule.
Every returned path is then re-checked exactly: each segment is clipped against each
polytope (Cyrus-Beck, plain numpy), which gives the part of the segment inside it. A
path *touches* an obstacle when some segment meets one (a clipped corner included); it
*crosses* a wall when a segment enters by one of the wall's two large faces and leaves
by the opposite one. ``max chord / res`` is the longest part of a segment inside an
obstacle over the resolution: the resolution rule promises it is below 1.

Criterion for the default, fixed before the first measurement: candidates f = 0.02,
0.01 (the old default), 0.005, 0.0025, 0.001. The default is the coarsest f at which,
over all paths of all worlds, planners and steps, (1) no path crosses a wall of
thickness >= 0.005 (all walls here), and (2) at most 1% of paths touch an obstacle.
If no candidate meets both, the finest one. The cost (time per plan, point checks per
plan) is reported beside the rates; it is not part of the choice.

Times are PlanResult.time_s (the compiled call alone); each world's validity function
and the planners' entries are compiled by a warm-up plan first.
"""

from __future__ import annotations

import argparse
import itertools
import math
import statistics
from dataclasses import dataclass

import numba
import numpy as np

import ncrrt

RESOLUTIONS = (0.02, 0.01, 0.005, 0.0025, 0.001)
THICKNESSES = (0.005, 0.01, 0.02)
PLANNERS = {
    "rrt-goal-bias": {},
    "rrt-connect": {},
    "ncrrt": {"radius": 0.03},
}
STEPS = (0.05, 0.2)
MAX_ITERATIONS = 20_000
MIN_WALL = 0.005  # criterion (1): walls at least this thick (fraction of the side)
MAX_TOUCH = 0.01  # criterion (2): at most this fraction of paths touch an obstacle


# ---------------------------------------------------------------- the worlds
@dataclass
class Polytope:
    """``{x : normals @ x <= offsets}``; faces `thin` (two indices) are the opposite
    faces `thickness` apart that a crossing goes through."""

    normals: np.ndarray
    offsets: np.ndarray
    thin: tuple[int, int]
    thickness: float


def box(lo, hi, thin_axis: int) -> Polytope:
    """The axis-aligned box [lo, hi]; faces 2j and 2j + 1 bound axis j."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    d = lo.size
    normals = np.zeros((2 * d, d))
    offsets = np.zeros(2 * d)
    for j in range(d):
        normals[2 * j, j], offsets[2 * j] = 1.0, hi[j]
        normals[2 * j + 1, j], offsets[2 * j + 1] = -1.0, -lo[j]
    return Polytope(
        normals, offsets, (2 * thin_axis, 2 * thin_axis + 1), hi[thin_axis] - lo[thin_axis]
    )


def turned(centre, half, rotation) -> Polytope:
    """A box of half-sides `half` about `centre`, its axes the columns of `rotation`;
    axis 1 is the thin one."""
    centre = np.asarray(centre, float)
    rows, offs = [], []
    for j in range(len(half)):
        u = rotation[:, j]
        rows += [u, -u]
        offs += [u @ centre + half[j], -(u @ centre) + half[j]]
    return Polytope(np.array(rows), np.array(offs), (2, 3), 2 * half[1])


def bar(p, q, t: float) -> Polytope:
    """The rectangle of thickness t along the segment p-q (2-D)."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    u = (q - p) / np.linalg.norm(q - p)
    rot = np.array([[u[0], -u[1]], [u[1], u[0]]])
    return turned((p + q) / 2, (np.linalg.norm(q - p) / 2, t / 2), rot)


def walls_2d(t: float) -> list[Polytope]:
    out = []
    for x, gap_y in ((0.3, 0.75), (0.5, 0.25), (0.7, 0.6)):
        out.append(box((x - t / 2, 0.0), (x + t / 2, gap_y - 0.03), 0))
        out.append(box((x - t / 2, gap_y + 0.03), (x + t / 2, 1.0), 0))
    return out


def slats_2d(t: float) -> list[Polytope]:
    # two polylines from below the bottom edge to above the top one, a gap in each
    return [
        bar((0.2, -0.05), (0.45, 0.42), t),
        bar((0.45, 0.5), (0.2, 1.05), t),
        bar((0.8, -0.05), (0.55, 0.3), t),
        bar((0.55, 0.38), (0.8, 1.05), t),
    ]


def walls_3d(t: float) -> list[Polytope]:
    out = []
    for x, (wy, wz) in ((0.35, (0.7, 0.3)), (0.65, (0.3, 0.7))):
        a, b = x - t / 2, x + t / 2
        y0, y1, z0, z1 = wy - 0.06, wy + 0.06, wz - 0.06, wz + 0.06
        out.append(box((a, 0, 0), (b, y0, 1), 0))
        out.append(box((a, y1, 0), (b, 1, 1), 0))
        out.append(box((a, y0, 0), (b, y1, z0), 0))
        out.append(box((a, y0, z1), (b, y1, 1), 0))
    c, s = math.cos(math.radians(40)), math.sin(math.radians(40))
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    out.append(turned((0.5, 0.5, 0.5), (0.15, t / 2, 0.25), rot))
    return out


WORLDS = {"walls-2d": (2, walls_2d), "slats-2d": (2, slats_2d), "walls-3d": (3, walls_3d)}


def numba_free(polys: list[Polytope]):
    """A compiled exact point test: q is free when it is in no polytope."""
    normals = np.vstack([p.normals for p in polys])
    offsets = np.concatenate([p.offsets for p in polys])
    first = np.cumsum([0] + [len(p.offsets) for p in polys]).astype(np.int64)

    @numba.njit
    def free(q):
        for k in range(first.shape[0] - 1):
            inside = True
            for f in range(first[k], first[k + 1]):
                s = 0.0
                for j in range(q.shape[0]):
                    s += normals[f, j] * q[j]
                if s > offsets[f]:
                    inside = False
                    break
            if inside:
                return False
        return True

    return free


# ---------------------------------------------------------------- the exact re-check
def clip(poly: Polytope, a: np.ndarray, b: np.ndarray):
    """(s0, s1, entry face, exit face) of the part a + s (b - a), 0 <= s <= 1, inside the
    closed polytope, or None when the segment misses it. A face is -1 when the segment
    starts (ends) inside."""
    u = b - a
    s0, s1, f0, f1 = 0.0, 1.0, -1, -1
    for f in range(len(poly.offsets)):
        den = float(poly.normals[f] @ u)
        num = float(poly.offsets[f] - poly.normals[f] @ a)
        if den == 0.0:
            if num < 0.0:
                return None
        elif den > 0.0:
            s = num / den
            if s < s1:
                s1, f1 = s, f
        else:
            s = num / den
            if s > s0:
                s0, f0 = s, f
        if s0 > s1:
            return None
    return s0, s1, f0, f1


def recheck(path: np.ndarray, polys: list[Polytope]) -> tuple[bool, bool, float]:
    """(touches an obstacle, crosses a wall, longest part of a segment inside one)."""
    touch = cross = False
    chord = 0.0
    for a, b in itertools.pairwise(path):
        for poly in polys:
            hit = clip(poly, a, b)
            if hit is None:
                continue
            s0, s1, f0, f1 = hit
            touch = True
            chord = max(chord, (s1 - s0) * float(np.linalg.norm(b - a)))
            if {f0, f1} == set(poly.thin):
                cross = True
    return touch, cross, chord


def queries(
    d: int, polys: list[Polytope], n: int, seed: int
) -> list[tuple[np.ndarray, np.ndarray]]:
    """n (start, goal) pairs: start with x in [0.02, 0.15], goal with x in [0.85, 0.98],
    the other coordinates in [0.02, 0.98]."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        pair = []
        for x0, x1 in ((0.02, 0.15), (0.85, 0.98)):
            q = rng.uniform(0.02, 0.98, d)
            q[0] = rng.uniform(x0, x1)
            assert all(clip(p, q, q) is None for p in polys)
            pair.append(q)
        out.append((pair[0], pair[1]))
    return out


# ---------------------------------------------------------------- the measurement
def main() -> None:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--queries", type=int, default=20, help="queries per world, planner and step")
    ap.add_argument("--seed", type=int, default=2024, help="seed of the queries")
    args = ap.parse_args()

    rows = {
        f: {"paths": 0, "runs": 0, "touch": 0, "cross": 0, "chord": 0.0, "t": [], "pc": []}
        for f in RESOLUTIONS
    }
    by_t = {(f, t): [0, 0, 0] for f in RESOLUTIONS for t in THICKNESSES}  # paths, touch, cross
    for wname, (d, make) in WORLDS.items():
        for t in THICKNESSES:
            polys = make(t)
            space = ncrrt.BoxSpace(np.zeros(d), np.ones(d), numba_free(polys))
            qs = queries(d, polys, args.queries, args.seed)
            for pname, extra in PLANNERS.items():
                for step in STEPS:
                    params = {"step": step, "max_iterations": MAX_ITERATIONS, **extra}
                    ncrrt.plan(space, *qs[0], planner=pname, seed=999, **params)  # warm
                    for qi, (s, g) in enumerate(qs):
                        for f in RESOLUTIONS:
                            r = ncrrt.plan(
                                space, s, g, planner=pname, seed=qi, resolution=f, **params
                            )
                            row = rows[f]
                            row["runs"] += 1
                            row["t"].append(r.time_s)
                            row["pc"].append(int(r.counts["point_checks"]))
                            if not r.success:
                                continue
                            touch, cross, chord = recheck(r.path, polys)
                            row["paths"] += 1
                            row["touch"] += touch
                            row["cross"] += cross
                            row["chord"] = max(row["chord"], chord / f)
                            bt = by_t[(f, t)]
                            bt[0] += 1
                            bt[1] += touch
                            bt[2] += cross
            print(f"  done {wname} t={t}", flush=True)

    print(
        f"\n{len(WORLDS)} worlds x {len(THICKNESSES)} thicknesses x {len(PLANNERS)} planners x "
        f"{len(STEPS)} steps x {args.queries} queries per resolution; K = {MAX_ITERATIONS}\n"
    )
    head = (
        "| res / side | runs | paths | touch an obstacle | cross a wall | max chord / res "
        "| median ms / plan | median point checks / plan |"
    )
    print(head)
    print("|" + "---|" * 8)
    for f in RESOLUTIONS:
        row = rows[f]
        n = row["paths"]
        print(
            f"| {f:g} | {row['runs']} | {n} | {row['touch']} ({row['touch'] / n:.1%}) | "
            f"{row['cross']} ({row['cross'] / n:.1%}) | {row['chord']:.2f} | "
            f"{statistics.median(row['t']) * 1e3:.2f} | {statistics.median(row['pc']):.0f} |"
        )
    print("\nBy wall thickness (paths: touch / cross)\n")
    print("| res / side | " + " | ".join(f"t = {t:g}" for t in THICKNESSES) + " |")
    print("|---|" + "---|" * len(THICKNESSES))
    for f in RESOLUTIONS:
        cells = [f"{by_t[(f, t)][0]}: {by_t[(f, t)][1]} / {by_t[(f, t)][2]}" for t in THICKNESSES]
        print(f"| {f:g} | " + " | ".join(cells) + " |")

    ok = [
        f
        for f in RESOLUTIONS
        if rows[f]["cross"] == 0 and rows[f]["touch"] <= MAX_TOUCH * rows[f]["paths"]
    ]
    chosen = max(ok) if ok else min(RESOLUTIONS)
    why = "meets the criterion" if ok else "no candidate meets the criterion: the finest"
    print(f"\nchosen default: resolution = {chosen:g} x the longest side ({why})")
    print(f"BoxSpace's current default: {ncrrt.BoxSpace([0, 0], [1, 1]).resolution:g}")


if __name__ == "__main__":
    main()
