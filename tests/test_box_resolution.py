"""BoxSpace's default resolution and what it guarantees (issue 10, item 4).

The worlds are thin walls (convex polygons ``{x : A x <= c}``, closed) exactly as thick
as the documented minimum, the default resolution; every returned path is re-checked
exactly by clipping each segment against each polygon.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest

import ncrrt
from ncrrt.spaces import DEFAULT_RESOLUTION

README = Path(__file__).resolve().parent.parent / "README.md"


def rect(x0, y0, x1, y1):
    """Axis-aligned rectangle; faces 0, 1 bound x (the thin pair of a vertical wall)."""
    a = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    return a, np.array([x1, -x0, y1, -y0])


def bar(p, q, t):
    """Rectangle of thickness t along p-q; faces 0, 1 are its long sides."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    u = (q - p) / np.linalg.norm(q - p)
    n = np.array([-u[1], u[0]])
    m = (p + q) / 2
    half = np.linalg.norm(q - p) / 2
    a = np.array([n, -n, u, -u])
    return a, np.array([n @ m + t / 2, -(n @ m) + t / 2, u @ m + half, -(u @ m) + half])


def world(t):
    """Three vertical walls of thickness t across the unit square (a gap of 0.06 in
    each) and a slanted bar between the last two."""
    polys = []
    for x, gy in ((0.3, 0.75), (0.5, 0.25), (0.7, 0.6)):
        polys.append(rect(x - t / 2, 0.0, x + t / 2, gy - 0.03))
        polys.append(rect(x - t / 2, gy + 0.03, x + t / 2, 1.0))
    polys.append(bar((0.55, 0.5), (0.65, 0.9), t))
    return polys


def free_fn(polys):
    def free(points):
        out = np.ones(len(points), dtype=bool)
        for a, c in polys:
            out &= ~np.all(points @ a.T <= c, axis=1)
        return out

    return free


def clip(a_mat, c, p, q):
    """(s0, s1, entry face, exit face) of the part of p + s (q - p), 0 <= s <= 1, inside
    {x : a_mat x <= c}, or None. A face is -1 when the segment starts (ends) inside."""
    u = q - p
    s0, s1, f0, f1 = 0.0, 1.0, -1, -1
    for f in range(len(c)):
        den, num = float(a_mat[f] @ u), float(c[f] - a_mat[f] @ p)
        if den == 0.0:
            if num < 0.0:
                return None
        elif den > 0.0:
            if num / den < s1:
                s1, f1 = num / den, f
        elif num / den > s0:
            s0, f0 = num / den, f
        if s0 > s1:
            return None
    return s0, s1, f0, f1


def recheck(path, polys):
    """(some segment crosses a wall: in by one long side, out by the other; the longest
    part of a segment inside a polygon)."""
    cross, chord = False, 0.0
    for p, q in itertools.pairwise(path):
        for a_mat, c in polys:
            hit = clip(a_mat, c, p, q)
            if hit is not None:
                cross |= {hit[2], hit[3]} == {0, 1}
                chord = max(chord, (hit[1] - hit[0]) * float(np.linalg.norm(q - p)))
    return cross, chord


def test_the_exact_recheck_sees_a_crossing_and_a_cut_corner():
    polys = world(0.001)
    through = np.array([[0.1, 0.5], [0.4, 0.5]])  # through the first wall's lower part
    corner = np.array([[0.2, 0.7195], [0.4, 0.7205]])  # cuts the top of that part
    past = np.array([[0.2, 0.75], [0.4, 0.75]])  # through the gap
    assert recheck(through, polys) == (True, pytest.approx(0.001))
    cross, chord = recheck(corner, polys)
    assert not cross and 0 < chord < 0.001
    assert recheck(past, polys) == (False, 0.0)


def test_default_resolution_is_the_documented_one():
    assert DEFAULT_RESOLUTION == 0.001
    assert ncrrt.BoxSpace([0, 0], [1, 1]).resolution == DEFAULT_RESOLUTION
    assert ncrrt.BoxSpace([0, -1, 0], [2, 3, 1]).resolution == pytest.approx(4 * DEFAULT_RESOLUTION)
    text = f"{DEFAULT_RESOLUTION:g}"
    assert f"default is {text} of the box's longest side" in README.read_text()
    assert f"``DEFAULT_RESOLUTION`` ({text}) times the longest side" in ncrrt.BoxSpace.__doc__
    assert f"`DEFAULT_RESOLUTION` ({text}) times the" in ncrrt.spaces.__doc__


PLANS = [(p, s) for p in ("rrt-goal-bias", "rrt-connect") for s in range(6)]


def _plans(space, polys, **params):
    starts = [(0.05, 0.2 + 0.1 * k) for k in range(6)]
    out = []
    for planner, seed in PLANS:
        r = ncrrt.plan(
            space,
            starts[seed],
            (0.95, 0.9 - 0.1 * seed),
            planner=planner,
            seed=seed,
            step=0.3,
            max_iterations=20_000,
            **params,
        )
        assert r.success, (planner, seed)
        out.append(recheck(r.path, polys))
    return out


def test_default_resolution_never_crosses_a_wall_of_the_documented_thickness():
    t = DEFAULT_RESOLUTION  # the minimum thickness the docs name, in a unit box
    polys = world(t)
    space = ncrrt.BoxSpace([0, 0], [1, 1], free_fn(polys))
    for cross, chord in _plans(space, polys):
        assert not cross
        assert chord < space.resolution
    # the same walls at a resolution four times their thickness are crossed
    coarse = _plans(space, polys, resolution=4 * t)
    assert any(cross for cross, _ in coarse)
    assert all(chord < 4 * t for _, chord in coarse)
    assert math.isclose(space.resolution, t)
