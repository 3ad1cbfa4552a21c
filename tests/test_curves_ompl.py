"""Curve lengths against OMPL's DubinsStateSpace.distance and ReedsSheppStateSpace.distance
(issue 21): 10,000 random pairs each plus the degenerate ones, to 1e-9 relative.

OMPL is an optional test dependency: ``pip install ncrrt[ompl]`` (or ``pip install
ompl``). Run with ``-s`` to see the largest relative error found.

One known difference is left out: OMPL's Dubins takes two states closer than 1e-6 r with
headings within 1e-6 rad as the same state (length = their distance), where ncrrt gives
the true shortest Dubins path to the other state (a loop of about 2 pi r when it lies
sideways); ncrrt's own threshold for "the same state" is 1e-10 (docs/CURVES.md).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ncrrt._kernels import curves as K

ob = pytest.importorskip(
    "ompl.base",
    reason="OMPL's Python bindings are not installed (pip install ompl, or the ompl extra):"
    " the comparison with OMPL's Dubins and Reeds-Shepp distances is skipped",
)

N_PAIRS = 10_000
REL = 1e-9
P = math.pi
RADII = np.array([0.2, 0.5, 1.0, 1.7, 3.3, 5.0])


def random_pairs(n, seed):
    """(q0, q1, r) rows: half the pairs within a few turning radii (where the CCC, CCCC
    and CCSC words win), half up to 20 radii apart; headings in [-pi, pi]; r from
    RADII."""
    rng = np.random.default_rng(seed)
    r = rng.choice(RADII, n)  # an OMPL space per radius: building one takes milliseconds
    scale = np.where(rng.random(n) < 0.5, 3.0, 20.0) * r
    q = np.empty((n, 7))
    q[:, 0:2] = rng.uniform(-1.0, 1.0, (n, 2)) * scale[:, None] + rng.uniform(-50, 50, (n, 2))
    q[:, 3:5] = q[:, 0:2] + rng.uniform(-1.0, 1.0, (n, 2)) * scale[:, None]
    q[:, 2] = rng.uniform(-P, P, n)
    q[:, 5] = rng.uniform(-P, P, n)
    q[:, 6] = r
    return q


def degenerate_pairs():
    """Same point (same and other headings), straight ahead, exactly behind, sideways,
    on the diagonals, at distances where words appear and vanish (2r, 4r), headings
    +-pi and a full turn apart."""
    rows = []
    headings = (0.0, P / 2, -P / 2, P, -P, P / 4, -3 * P / 4, 1.0, 2 * P)
    for r in (0.5, 1.0, 2.5):
        for th0 in (0.0, P / 3, -P, P, -2.0):
            for dist in (0.0, 0.25, 1.0, 2.0, 3.0, 4.0, 7.5, 40.0):
                for direction in (0.0, P, P / 2, -P / 2, P / 4, -3 * P / 4):
                    for dth in headings:
                        x0, y0 = 1.5, -2.0
                        d = dist * r
                        x1 = x0 + d * math.cos(th0 + direction)
                        y1 = y0 + d * math.sin(th0 + direction)
                        rows.append((x0, y0, th0, x1, y1, th0 + dth, r))
    return np.array(rows)


def _compare(kind, rows):
    """The largest relative error of ncrrt's length against OMPL's over `rows`."""
    spaces = {}
    worst = 0.0
    worst_row = None
    for row in rows:
        x0, y0, th0, x1, y1, th1, r = (float(v) for v in row)
        if r not in spaces:
            sp = ob.DubinsStateSpace(r) if kind == "dubins" else ob.ReedsSheppStateSpace(r)
            spaces[r] = (sp, sp.allocState(), sp.allocState())
        sp, a, b = spaces[r]
        a.setXY(x0, y0)
        a.setYaw(th0)
        b.setXY(x1, y1)
        b.setYaw(th1)
        ref = sp.distance(a, b)
        if kind == "dubins":
            ours = K.dubins_distance(x0, y0, th0, x1, y1, th1, r)
        else:
            ours = K.rs_distance(x0, y0, th0, x1, y1, th1, r, 1.0, 0.0)
        err = abs(ours - ref) / max(abs(ref), 1e-300) if ours != ref else 0.0
        if err > worst:
            worst, worst_row = err, (row.tolist(), ours, ref)
    print(f"\n{kind}: {len(rows)} pairs, max relative error {worst:.3g}")
    return worst, worst_row


@pytest.mark.parametrize("kind", ["dubins", "reeds_shepp"])
def test_random_pairs_match_ompl(kind):
    worst, row = _compare(kind, random_pairs(N_PAIRS, 21 if kind == "dubins" else 22))
    assert worst <= REL, row


@pytest.mark.parametrize("kind", ["dubins", "reeds_shepp"])
def test_degenerate_pairs_match_ompl(kind):
    rows = degenerate_pairs()
    assert len(rows) > 5000
    worst, row = _compare(kind, rows)
    assert worst <= REL, row
