"""Dubins and Reeds-Shepp curves (issue 21, step 1): the kernels of ncrrt._kernels.curves
against plain Python references, their properties, degenerate cases and input checks.

The references here share no code with the kernels. Dubins: circle geometry (the two
turning circles at each end, their tangent lines, or a third circle touching both), every
word tried, every candidate driven to check that it ends at the goal. Reeds-Shepp: the
paper's section 8 formulas transcribed as candidate builders, the symmetries applied to
words (reverse the lengths, swap L and R, read right to left), and again every candidate
driven to its end before it may win. Driving (`drive`) rotates about the turning circle's
centre, not the kernels' closed form.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from numba import njit

from ncrrt._kernels import curves as K
from ncrrt.curves import CurvePath, dubins_path, reeds_shepp_path
from ncrrt.errors import InputError

TAU = 2.0 * math.pi
DUBINS = ("LSL", "RSR", "LSR", "RSL", "RLR", "LRL")


# ---------------------------------------------------------------------------------------
# plain Python references
# ---------------------------------------------------------------------------------------


def advance(q, letter, a, r):
    """Drive the signed length `a` (distance units) from pose q: a straight line, or a
    rotation of the position about the turning circle's centre."""
    x, y, th = q
    if letter == "S":
        return (x + a * math.cos(th), y + a * math.sin(th), th)
    k = 1.0 if letter == "L" else -1.0
    cx, cy = x - k * r * math.sin(th), y + k * r * math.cos(th)
    ang = k * a / r
    c, s = math.cos(ang), math.sin(ang)
    dx, dy = x - cx, y - cy
    return (cx + c * dx - s * dy, cy + s * dx + c * dy, th + ang)


def drive(q, word, segs, r):
    for letter, a in zip(word, segs, strict=True):
        q = advance(q, letter, a, r)
    return q


def pose_err(p, q):
    """Largest of the position error and the heading error (mod 2 pi)."""
    dth = (p[2] - q[2] + math.pi) % TAU - math.pi
    return max(abs(p[0] - q[0]), abs(p[1] - q[1]), abs(dth))


def ends_at(q0, q1, word, segs, r, tol=1e-7):
    return pose_err(drive(q0, word, segs, r), q1) <= tol * max(1.0, r)


def turn_angle(a):
    """An arc angle in [0, 2 pi); within 1e-9 of a full turn counts as none."""
    v = a % TAU
    return 0.0 if v > TAU - 1e-9 else v


def centre(q, k, r):
    """The centre of the turning circle at pose q: k = +1 left, -1 right."""
    x, y, th = q
    return x - k * r * math.sin(th), y + k * r * math.cos(th)


def dubins_candidates(q0, q1, r):
    """(word, segment lengths) of every Dubins path built from the circles at q0 and q1."""
    th0, th1 = q0[2], q1[2]
    for word in DUBINS:
        k0 = 1.0 if word[0] == "L" else -1.0
        k1 = 1.0 if word[2] == "L" else -1.0
        c0, c1 = centre(q0, k0, r), centre(q1, k1, r)
        vx, vy = c1[0] - c0[0], c1[1] - c0[1]
        dist = math.hypot(vx, vy)
        if word[1] == "S":
            if k0 == k1:  # outer tangent, parallel to the line of centres
                straight = dist
                psi = math.atan2(vy, vx) if dist > 0.0 else th0
            else:  # inner tangent, crossing it
                if dist < 2.0 * r:
                    continue
                straight = math.sqrt(max(0.0, dist * dist - 4.0 * r * r))
                psi = math.atan2(vy, vx) + k0 * math.atan2(2.0 * r, straight)
            first = turn_angle(k0 * (psi - th0)) * r
            last = turn_angle(k1 * (th1 - psi)) * r
            yield word, (first, straight, last)
        else:  # a third circle of radius r touching both
            if dist > 4.0 * r or dist == 0.0:
                continue
            h = math.sqrt(max(0.0, 4.0 * r * r - dist * dist / 4.0))
            mx, my = (c0[0] + c1[0]) / 2.0, (c0[1] + c1[1]) / 2.0
            for sgn in (1.0, -1.0):
                cm = (mx - sgn * h * vy / dist, my + sgn * h * vx / dist)
                t0 = ((c0[0] + cm[0]) / 2.0, (c0[1] + cm[1]) / 2.0)
                t1 = ((cm[0] + c1[0]) / 2.0, (cm[1] + c1[1]) / 2.0)
                h1 = math.atan2(t0[1] - c0[1], t0[0] - c0[0]) + k0 * math.pi / 2.0
                h2 = math.atan2(t1[1] - c1[1], t1[0] - c1[0]) + k1 * math.pi / 2.0
                yield (
                    word,
                    (
                        turn_angle(k0 * (h1 - th0)) * r,
                        turn_angle(-k0 * (h2 - h1)) * r,
                        turn_angle(k1 * (th1 - h2)) * r,
                    ),
                )


def ref_dubins(q0, q1, r):
    """(length, word, segments) of the shortest Dubins candidate that ends at q1."""
    best = (math.inf, "", ())
    for word, segs in dubins_candidates(q0, q1, r):
        if ends_at(q0, q1, word, segs, r) and sum(segs) < best[0]:
            best = (sum(segs), word, segs)
    return best


def mpi(a):
    """a in (-pi, pi]."""
    v = math.fmod(a, TAU)
    if v <= -math.pi:
        v += TAU
    elif v > math.pi:
        v -= TAU
    return v


def rs_base(x, y, phi):
    """Reeds and Shepp (1990) section 8: (letters, lengths, family) from (0, 0, 0) to
    (x, y, phi), r = 1, for each base formula that has a solution."""
    out = []
    sp, cp = math.sin(phi), math.cos(phi)
    half = math.pi / 2.0
    # 8.1 L+ S+ L+
    u, t = math.hypot(x - sp, y - 1.0 + cp), math.atan2(y - 1.0 + cp, x - sp)
    v = mpi(phi - t)
    if t >= 0.0 and v >= 0.0:
        out.append(("LSL", (t, u, v), "CSC"))
    # 8.2 L+ S+ R+
    rho2 = (x + sp) ** 2 + (y - 1.0 - cp) ** 2
    if rho2 >= 4.0:
        u = math.sqrt(rho2 - 4.0)
        t = mpi(math.atan2(y - 1.0 - cp, x + sp) + math.atan2(2.0, u))
        v = mpi(t - phi)
        if t >= 0.0 and v >= 0.0:
            out.append(("LSR", (t, u, v), "CSC"))
    # 8.3 L+ R- L
    xi, eta = x - sp, y - 1.0 + cp
    rho = math.hypot(xi, eta)
    if rho <= 4.0:
        u = -2.0 * math.asin(rho / 4.0)
        t = mpi(math.atan2(eta, xi) + u / 2.0 + math.pi)
        v = mpi(phi - t + u)
        if t >= 0.0 and u <= 0.0:
            out.append(("LRL", (t, u, v), "CCC"))
    # 8.7 and 8.8: L R L R
    xi, eta = x + sp, y - 1.0 - cp

    def tau_omega(u, v):
        delta = mpi(u - v)
        a = math.sin(u) - math.sin(delta)
        b = math.cos(u) - math.cos(delta) - 1.0
        t1 = math.atan2(eta * a - xi * b, xi * a + eta * b)
        t2 = 2.0 * (math.cos(delta) - math.cos(v) - math.cos(u)) + 3.0
        tau = mpi(t1 + math.pi) if t2 < 0.0 else mpi(t1)
        return tau, mpi(tau - u + v - phi)

    rho = (2.0 + math.hypot(xi, eta)) / 4.0
    if rho <= 1.0:
        u = math.acos(rho)
        t, v = tau_omega(u, -u)
        if t >= 0.0 and v <= 0.0:
            out.append(("LRLR", (t, u, -u, v), "CCCC"))
    rho = (20.0 - xi * xi - eta * eta) / 16.0
    if 0.0 <= rho <= 1.0:
        u = -math.acos(rho)
        if u >= -half:
            t, v = tau_omega(u, u)
            if t >= 0.0 and v >= 0.0:
                out.append(("LRLR", (t, u, u, v), "CCCC"))
    # 8.9 L+ R-(pi/2) S- L-
    xi, eta = x - sp, y - 1.0 + cp
    rho = math.hypot(xi, eta)
    if rho >= 2.0:
        s = math.sqrt(rho * rho - 4.0)
        u = 2.0 - s
        t = mpi(math.atan2(eta, xi) + math.atan2(s, -2.0))
        v = mpi(phi - half - t)
        if t >= 0.0 and u <= 0.0 and v <= 0.0:
            out.append(("LRSL", (t, -half, u, v), "CCSC"))
    # 8.10 L+ R-(pi/2) S- R-
    xi, eta = x + sp, y - 1.0 - cp
    rho = math.hypot(xi, eta)
    if rho >= 2.0:
        t = math.atan2(xi, -eta)
        u = 2.0 - rho
        v = mpi(t + half - phi)
        if t >= 0.0 and u <= 0.0 and v <= 0.0:
            out.append(("LRSR", (t, -half, u, v), "CCSC"))
    # 8.11 L+ R-(pi/2) S- L-(pi/2) R+
    if rho >= 2.0:
        u = 4.0 - math.sqrt(rho * rho - 4.0)
        if u <= 0.0:
            t = mpi(math.atan2((4.0 - u) * xi - 2.0 * eta, -2.0 * xi + (u - 4.0) * eta))
            v = mpi(t - phi)
            if t >= 0.0 and v >= 0.0:
                out.append(("LRSLR", (t, -half, u, -half, v), "CCSCC"))
    return out


SWAP = str.maketrans("LR", "RL")


def rs_candidates(x, y, phi):
    """Every Reeds-Shepp word from (0, 0, 0) to (x, y, phi), r = 1: the base formulas
    at the goal and at its images under timeflip, reflect and both, and for CCC and
    CCSC also backwards; the words transformed back."""
    for timeflip, reflect in itertools.product((False, True), repeat=2):
        xs = -x if timeflip else x
        ys = -y if reflect else y
        ps = -phi if timeflip != reflect else phi
        xb = xs * math.cos(ps) + ys * math.sin(ps)
        yb = xs * math.sin(ps) - ys * math.cos(ps)
        found = list(rs_base(xs, ys, ps))
        found += [
            (w[::-1], segs[::-1], fam)
            for w, segs, fam in rs_base(xb, yb, ps)
            if fam in ("CCC", "CCSC")
        ]
        for word, segs, _fam in found:
            if timeflip:
                segs = tuple(-a for a in segs)
            if reflect:
                word = word.translate(SWAP)
            yield word, segs


def weighted_cost(segs, reverse_cost, cusp_penalty):
    fwd = sum(a for a in segs if a > 0.0)
    rev = -sum(a for a in segs if a < 0.0)
    gears = [np.sign(a) for a in segs if a != 0.0]
    cusps = sum(1 for a, b in itertools.pairwise(gears) if a != b)
    return fwd + reverse_cost * rev + cusp_penalty * cusps


def ref_reeds_shepp(q0, q1, r, reverse_cost=1.0, cusp_penalty=0.0):
    """(cost, word, segments in distance units) of the cheapest Reeds-Shepp candidate
    that ends at q1; with weights also the forward-only and reverse-only Dubins paths."""
    c, s = math.cos(q0[2]), math.sin(q0[2])
    dx, dy = q1[0] - q0[0], q1[1] - q0[1]
    x, y = (c * dx + s * dy) / r, (-s * dx + c * dy) / r
    cands = [(w, tuple(r * a for a in segs)) for w, segs in rs_candidates(x, y, q1[2] - q0[2])]
    if reverse_cost != 1.0 or cusp_penalty != 0.0:
        cands += list(dubins_candidates(q0, q1, r))
        flipped = [(a, b, th + math.pi) for a, b, th in (q0, q1)]
        cands += [
            (w.translate(SWAP), tuple(-a for a in segs))
            for w, segs in dubins_candidates(*flipped, r)
        ]
    best = (math.inf, "", ())
    for word, segs in cands:
        cost = weighted_cost(segs, reverse_cost, cusp_penalty)
        if cost < best[0] and ends_at(q0, q1, word, segs, r):
            best = (cost, word, segs)
    return best


# ---------------------------------------------------------------------------------------
# strategies and helpers
# ---------------------------------------------------------------------------------------

coord = st.floats(-20.0, 20.0, allow_nan=False)
heading = st.floats(-4.0 * math.pi, 4.0 * math.pi, allow_nan=False)
state = st.tuples(coord, coord, heading)
radius = st.floats(0.2, 5.0)


def close(a, b, rel=1e-9, abs_=1e-12):
    return abs(a - b) <= max(rel * max(abs(a), abs(b)), abs_)


def near_same(q0, q1, r):
    """States closer than 1e-6 r with headings within 1e-6, not equal: where the Dubins
    length jumps (a sideways step of any size needs a full loop)."""
    d = math.hypot(q1[0] - q0[0], q1[1] - q0[1]) / r
    return (d < 1e-6 and abs(mpi(q1[2] - q0[2])) < 1e-6) and tuple(q0) != tuple(q1)


def random_pairs(n, seed, scale=10.0):
    rng = np.random.default_rng(seed)
    q = np.empty((n, 2, 3))
    q[:, :, :2] = rng.uniform(-scale, scale, (n, 2, 2))
    q[:, :, 2] = rng.uniform(-math.pi, math.pi, (n, 2))
    rs = rng.uniform(0.3, 3.0, n)
    return q, rs


def flip(q):
    return (q[0], q[1], q[2] + math.pi)


# ---------------------------------------------------------------------------------------
# kernels against the references
# ---------------------------------------------------------------------------------------


def test_dubins_matches_the_geometric_reference_on_random_pairs():
    q, rs = random_pairs(1500, 1)
    for (a, b), r in zip(q, rs, strict=True):
        length, word, _ = ref_dubins(tuple(a), tuple(b), r)
        p = dubins_path(a, b, r)
        assert close(p.length, length), (a, b, r, p, word, length)


def test_reeds_shepp_matches_the_reference_on_random_pairs():
    q, rs = random_pairs(800, 2)
    for (a, b), r in zip(q, rs, strict=True):
        length, word, _ = ref_reeds_shepp(tuple(a), tuple(b), r)
        p = reeds_shepp_path(a, b, r)
        assert close(p.length, length), (a, b, r, p, word, length)
        assert p.cost == p.length


@pytest.mark.parametrize("rc,cp", [(2.0, 0.0), (1.0, 0.7), (0.5, 0.2), (5.0, 3.0)])
def test_weighted_reeds_shepp_matches_the_reference(rc, cp):
    q, rs = random_pairs(150, 3)
    for (a, b), r in zip(q, rs, strict=True):
        cost, word, _ = ref_reeds_shepp(tuple(a), tuple(b), r, rc, cp)
        p = reeds_shepp_path(a, b, r, reverse_cost=rc, cusp_penalty=cp)
        assert close(p.cost, cost), (a, b, r, p, word, cost)
        assert close(p.cost, weighted_cost(p.segments, rc, cp))


@given(state, state, radius)
def test_dubins_reference_property(a, b, r):
    assume(not near_same(a, b, r))
    length, _, _ = ref_dubins(a, b, r)
    assert close(dubins_path(a, b, r).length, length, abs_=1e-9)


@given(state, state, radius)
def test_reeds_shepp_reference_property(a, b, r):
    length, _, _ = ref_reeds_shepp(a, b, r)
    assert close(reeds_shepp_path(a, b, r).length, length, abs_=1e-9)


# ---------------------------------------------------------------------------------------
# properties of the paths
# ---------------------------------------------------------------------------------------


def both(a, b, r):
    return dubins_path(a, b, r), reeds_shepp_path(a, b, r)


@given(state, state, radius)
def test_paths_start_and_end_at_the_states(a, b, r):
    for p in both(a, b, r):
        tol = 1e-9 * max(1.0, r)
        assert pose_err(p.at(0.0)[:3], a) <= tol
        assert pose_err(p.at(p.length)[:3], b) <= tol, p
        pts = p.points(0.25)
        assert pose_err(pts[0, :3], a) <= tol
        assert pose_err(pts[-1, :3], b) <= tol
        # the segments, driven by the reference, end there too
        assert ends_at(a, b, p.word, p.segments, r, tol=1e-9)


def cusp_positions(p):
    """Arc lengths where the gear changes."""
    out = []
    s = 0.0
    gear = 0
    for x in p.segments:
        if x != 0.0:
            g = 1 if x > 0 else -1
            if gear and g != gear:
                out.append(s)
            gear = g
        s += abs(x)
    return out


@given(state, state, radius, st.floats(0.01, 1.0))
def test_points_are_continuous_and_parametrised_by_arc_length(a, b, r, frac):
    for p in both(a, b, r):
        spacing = frac * r
        pts = p.points(spacing)
        n = len(pts)
        assert n == K.sample_count(p.length, spacing)
        if p.length == 0.0:
            assert n == 1
            continue
        ds = p.length / (n - 1)
        assert ds <= spacing * (1 + 1e-12)
        chord = np.hypot(np.diff(pts[:, 0]), np.diff(pts[:, 1]))
        dth = np.abs((np.diff(pts[:, 2]) + math.pi) % TAU - math.pi)
        tol = 1e-9 * max(1.0, r)
        # unit speed: no step longer than its arc, heading turns at most 1/r per unit
        assert chord.max() <= ds + tol
        assert dth.max() <= ds / r + 1e-9
        # a step without a cusp is at least the chord of an arc of radius r
        s = p.length * np.arange(n) / (n - 1)  # as path_sample computes them
        same = np.ones(n - 1, dtype=bool)
        for c in cusp_positions(p):
            same &= ~((s[:-1] <= c + 1e-12) & (s[1:] >= c - 1e-12))
        arc_chord = 2.0 * r * math.sin(min(ds / (2.0 * r), math.pi / 2.0))
        assert (chord[same] >= arc_chord - tol).all()
        # the arc lengths add up: the sum of chords tends to the length
        sum_ok = chord.sum() >= (p.length - 2.0 * ds * p.cusps) * (arc_chord / ds) - 1e-7
        assert sum_ok and chord.sum() <= p.length + 1e-7
        # every point is the pose at its arc length
        for i, pt in enumerate(pts):
            assert pose_err(pt[:3], p.at(p.length * i / (n - 1))[:3]) <= 1e-9 * max(1.0, r)
            assert pt[3] == p.at(p.length * i / (n - 1))[3]


@given(state, state, radius)
def test_summed_segment_lengths_are_the_length(a, b, r):
    for p in both(a, b, r):
        assert close(sum(abs(x) for x in p.segments), p.length)
        assert len(p.word) == len(p.segments)
        # walking segment by segment reaches the same poses as at()
        s = 0.0
        q = a
        for letter, x in zip(p.word, p.segments, strict=True):
            q = advance(q, letter, x, r)
            s += abs(x)
            assert pose_err(p.at(min(s, p.length))[:3], q) <= 1e-9 * max(1.0, r)


@given(state, state, radius)
def test_reeds_shepp_is_symmetric(a, b, r):
    assert close(reeds_shepp_path(a, b, r).length, reeds_shepp_path(b, a, r).length, abs_=1e-9)


@given(state, state, radius)
def test_dubins_reversed_headings_swap_the_ends(a, b, r):
    assume(not near_same(a, b, r))
    d1 = dubins_path(a, b, r).length
    d2 = dubins_path(flip(b), flip(a), r).length
    assert close(d1, d2, abs_=1e-9)


@given(state, state, state, radius)
def test_reeds_shepp_triangle_inequality(a, b, c, r):
    ab = reeds_shepp_path(a, b, r).length
    bc = reeds_shepp_path(b, c, r).length
    ac = reeds_shepp_path(a, c, r).length
    assert ac <= ab + bc + 1e-9 * max(1.0, ac)


@given(state, state, radius)
def test_reeds_shepp_bounds(a, b, r):
    rs = reeds_shepp_path(a, b, r).length
    tol = 1e-9 * max(1.0, rs)
    assert rs >= math.hypot(b[0] - a[0], b[1] - a[1]) - tol
    assert rs >= r * abs(mpi(b[2] - a[2])) - tol
    if not near_same(a, b, r):
        # a forward-only path, and one driven all in reverse, are Reeds-Shepp paths too
        assert rs <= dubins_path(a, b, r).length + tol
        assert rs <= dubins_path(flip(a), flip(b), r).length + tol


@given(state, state, radius, st.floats(-10, 10), st.floats(-10, 10), heading, st.floats(0.1, 10))
def test_lengths_are_invariant_to_rigid_motion_and_scale_with_r(a, b, r, tx, ty, rot, k):
    def move(q):
        c, s = math.cos(rot), math.sin(rot)
        return (k * (c * q[0] - s * q[1]) + tx, k * (s * q[0] + c * q[1]) + ty, q[2] + rot)

    assume(not near_same(a, b, r))
    for f in (dubins_path, reeds_shepp_path):
        d0 = f(a, b, r).length
        d1 = f(move(a), move(b), k * r).length
        assert close(k * d0, d1, rel=1e-8, abs_=1e-8 * max(1.0, k * r))


@given(state, state, radius, st.floats(0.1, 10.0), st.floats(0.0, 5.0))
def test_weighted_cost_properties(a, b, r, rc, cp):
    assume(not near_same(a, b, r))
    p = reeds_shepp_path(a, b, r, reverse_cost=rc, cusp_penalty=cp)
    plain = reeds_shepp_path(a, b, r)
    tol = 1e-9 * max(1.0, p.cost)
    assert close(p.cost, weighted_cost(p.segments, rc, cp), abs_=1e-9)
    assert p.cost >= min(1.0, rc) * plain.length - tol  # never below the weighted shortest
    assert p.cost <= weighted_cost(plain.segments, rc, cp) + tol  # the shortest is a candidate
    assert p.cost <= dubins_path(a, b, r).length + tol
    assert p.cost <= rc * dubins_path(flip(a), flip(b), r).length + tol
    assert ends_at(a, b, p.word, p.segments, r, tol=1e-9)


# ---------------------------------------------------------------------------------------
# degenerate cases
# ---------------------------------------------------------------------------------------

P = math.pi


@pytest.mark.parametrize("q", [(0.0, 0.0, 0.0), (3.0, -2.0, 1.0), (1.0, 1.0, P), (0.0, 0.0, -P)])
@pytest.mark.parametrize("r", [0.5, 2.0])
def test_same_state_has_length_zero(q, r):
    for p in both(q, q, r):
        assert p.length == 0.0
        assert pose_err(p.at(0.7)[:3], q) == 0.0
        assert len(p.points(0.1)) == 1
    # a heading that differs by a full turn is the same state
    for p in both(q, (q[0], q[1], q[2] + TAU), r):
        assert p.length < 1e-9


@pytest.mark.parametrize("d", [1e-3, 0.5, 1.0, 2.0, 3.999, 4.0, 4.001, 10.0])
@pytest.mark.parametrize("th", [0.0, 0.7, -P, P])
def test_straight_ahead_and_exactly_behind(d, th):
    r = 1.3
    a = (1.0, 2.0, th)
    ahead = (1.0 + d * math.cos(th), 2.0 + d * math.sin(th), th)
    behind = (1.0 - d * math.cos(th), 2.0 - d * math.sin(th), th)
    for p in both(a, ahead, r):
        assert close(p.length, d) and p.gears.count(-1) == 0
        assert pose_err(p.at(d / 2)[:3], ((a[0] + ahead[0]) / 2, (a[1] + ahead[1]) / 2, th)) < 1e-12
    p = reeds_shepp_path(a, behind, r)  # straight back
    assert close(p.length, d) and p.at(d / 2)[3] == -1 and p.cusps == 0
    length, _, _ = ref_dubins(a, behind, r)
    assert close(dubins_path(a, behind, r).length, length)


@pytest.mark.parametrize("dth", [P / 2, -P / 2, P, -P, 1.0, 3.0, 1e-9, -1e-8, 1e-6, 2e-10])
def test_turning_on_the_spot(dth):
    """Same point, another heading; a tiny turn takes Dubins a whole loop."""
    r = 1.0
    a = (0.5, -0.5, 0.3)
    b = (0.5, -0.5, 0.3 + dth)
    d = dubins_path(a, b, r)
    p = reeds_shepp_path(a, b, r)
    if abs(dth) > 1e-5:  # the references' tolerances (1e-7, 1e-9 rad) are coarser
        assert close(d.length, ref_dubins(a, b, r)[0])
        assert close(p.length, ref_reeds_shepp(a, b, r)[0])
    assert p.length >= r * abs(mpi(dth)) - 1e-12
    assert ends_at(a, b, p.word, p.segments, r, 1e-9) and ends_at(a, b, d.word, d.segments, r, 1e-9)
    assert pose_err(d.at(d.length)[:3], b) <= 1e-9 and pose_err(p.at(p.length)[:3], b) <= 1e-9
    if abs(dth) < 1e-5:
        assert close(d.length, TAU, rel=1e-5) and p.length < 1e-5


def test_headings_pi_and_minus_pi_are_one():
    a = (0.0, 0.0, P)
    for b in [(2.0, 1.0, -P), (-3.0, 0.0, P), (0.0, 0.0, -P)]:
        for f in (dubins_path, reeds_shepp_path):
            assert close(f(a, b, 1.0).length, f((0.0, 0.0, -P), b, 1.0).length, abs_=1e-12)


def test_a_quarter_turn_is_one_arc():
    for f in (dubins_path, reeds_shepp_path):
        p = f((0.0, 0.0, 0.0), (2.0, 2.0, P / 2), 2.0)
        assert close(p.length, P)
        assert all(c == "L" for c, x in zip(p.word, p.segments, strict=True) if x != 0.0)
        x, y, th, g = p.at(P / 2)  # halfway round the circle of centre (0, 2)
        assert close(x, 2.0 * math.sin(P / 4)) and close(y, 2.0 - 2.0 * math.cos(P / 4))
        assert close(th, P / 4) and g == 1


def test_reversing_shows_in_gear_and_word():
    # parallel parking: a sideways step of the kind only reversing makes short
    p = reeds_shepp_path((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 1.0)
    assert p.cusps >= 1 and -1 in p.gears
    assert p.length < dubins_path((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 1.0).length
    gears = {int(g) for g in p.points(0.05)[:, 3]}
    assert gears == {1, -1}
    # a reverse factor makes reversing dearer: less of it, at a higher cost
    q = reeds_shepp_path((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 1.0, reverse_cost=3.0)
    rev = [-x for x in q.segments if x < 0]
    assert sum(rev) <= sum(-x for x in p.segments if x < 0) + 1e-12
    assert q.cost > p.cost
    # a large cusp penalty leaves a path with no change of gear
    z = reeds_shepp_path((0.0, 0.0, 0.0), (0.0, 1.0, 0.0), 1.0, cusp_penalty=100.0)
    assert z.cusps == 0


# ---------------------------------------------------------------------------------------
# steering, sampling and the kernels in compiled code
# ---------------------------------------------------------------------------------------


@given(state, state, radius, st.floats(0.0, 30.0))
def test_steer_is_the_point_at_arc_length_step(a, b, r, step):
    d = dubins_path(a, b, r)
    x, y, th, g, reached = K.dubins_steer(*a, *b, r, step)
    if d.length <= step:
        assert reached and (x, y, th) == b and g == 1
    else:
        assert not reached and pose_err((x, y, th), d.at(step)[:3]) < 1e-12
    p = reeds_shepp_path(a, b, r, reverse_cost=2.0, cusp_penalty=0.5)
    x, y, th, g, reached = K.rs_steer(*a, *b, r, 2.0, 0.5, step)
    if p.length <= step:
        assert reached and (x, y, th) == b
    else:
        assert not reached and (x, y, th, g) == pytest.approx(p.at(step), abs=1e-12)


@njit(cache=False)
def _compiled_use(q, r, out):
    """What a motion check in a compiled loop does: the path, then its poses."""
    total = 0.0
    for i in range(q.shape[0]):
        w, l0, l1, l2, l3, l4, length, _cost = K.rs_path(
            q[i, 0, 0], q[i, 0, 1], q[i, 0, 2], q[i, 1, 0], q[i, 1, 1], q[i, 1, 2], r, 1.0, 0.0
        )
        n = K.path_sample(
            q[i, 0, 0], q[i, 0, 1], q[i, 0, 2], r, w, l0, l1, l2, l3, l4, length, 0.1, out
        )
        total += out[n - 1, 0] + K.dubins_distance(
            q[i, 0, 0], q[i, 0, 1], q[i, 0, 2], q[i, 1, 0], q[i, 1, 1], q[i, 1, 2], r
        )
    return total


@njit(cache=False)
def _searches(pts, rc, cp, out):
    """`_rs_search` pruned and in full for each local goal (x, y, phi): out[i, 0, :] and
    out[i, 1, :] the two answers (cost, word, l0..l4)."""
    for i in range(pts.shape[0]):
        for j, prune in enumerate((True, False)):
            got = K._rs_search(pts[i, 0], pts[i, 1], pts[i, 2], rc, cp, prune)
            for k in range(7):
                out[i, j, k] = got[k]


def _local_goals():
    """Local goals (r = 1) far and near, and the degenerate ones: the same pose, the same
    heading, straight ahead or behind, turning on the spot, headings at +-pi, and goals
    on the forms' circles (rho = 2, 4) where formulas switch on and off."""
    rng = np.random.default_rng(11)
    far = np.c_[rng.uniform(-12, 12, (3000, 2)), rng.uniform(-math.pi, math.pi, 3000)]
    near = np.c_[rng.normal(0, 0.7, (3000, 2)), rng.uniform(-math.pi, math.pi, 3000)]
    d = rng.uniform(-5, 5, 200)
    special = [np.zeros((1, 3)), np.c_[d, 0 * d, 0 * d], np.c_[0 * d, 0 * d, d % math.pi]]
    special.append(np.c_[rng.uniform(-3, 3, (200, 2)), np.zeros(200)])
    special.append(np.c_[rng.uniform(-3, 3, (200, 2)), np.full(200, math.pi)])
    phi = rng.uniform(-math.pi, math.pi, 400)
    ang = rng.uniform(-math.pi, math.pi, 400)
    rho = rng.choice([2.0, 4.0], 400)
    # form A = (x - sin phi, y - 1 + cos phi) of length rho: x, y from it
    x = rho * np.cos(ang) + np.sin(phi)
    y = rho * np.sin(ang) + 1.0 - np.cos(phi)
    special.append(np.c_[x, y, phi])
    special.append(np.c_[rho * np.cos(ang) - np.sin(phi), rho * np.sin(ang) + 1 + np.cos(phi), phi])
    return np.ascontiguousarray(np.concatenate([far, near, *special]))


@pytest.mark.parametrize("rc,cp", [(1.0, 0.0), (2.0, 0.0), (0.5, 0.2), (1.0, 0.7), (5.0, 3.0)])
def test_pruned_search_is_the_full_search_bit_for_bit(rc, cp):
    """`rs_local` skips formulas whose lower bound cannot beat the best so far: its answer
    is the full search's exactly (word, lengths, cost)."""
    pts = _local_goals()
    out = np.empty((len(pts), 2, 7))
    _searches(pts, rc, cp, out)
    same = (out[:, 0] == out[:, 1]) | (np.isnan(out[:, 0]) & np.isnan(out[:, 1]))
    bad = np.nonzero(~same.all(axis=1))[0]
    assert len(bad) == 0, (pts[bad[:5]], out[bad[:5]])


def test_kernels_compose_in_compiled_code():
    q, _ = random_pairs(50, 4, scale=3.0)
    out = np.empty((2000, 4))
    expected = sum(
        b[0] + dubins_path(a, b, 1.0).length for a, b in ((tuple(x), tuple(y)) for x, y in q)
    )
    assert close(_compiled_use(q, 1.0, out), expected, rel=1e-9, abs_=1e-9)


def test_sample_count_and_spacing():
    assert K.sample_count(0.0, 0.5) == 1
    assert K.sample_count(1.0, 0.5) == 3
    assert K.sample_count(1.01, 0.5) == 4
    p = reeds_shepp_path((0, 0, 0), (5, 0, 0), 1.0)
    pts = p.points(1.0)
    assert pts[:, 0] == pytest.approx([0, 1, 2, 3, 4, 5]) and (pts[:, 3] == 1).all()


def test_word_codes_and_letters():
    assert K.WORDS[: K.N_DUBINS_WORDS] == DUBINS
    assert len(set(K.WORDS)) == len(K.WORDS) == 18
    for w, word in enumerate(K.WORDS):
        assert tuple(K.STEER[w, : len(word)]) == tuple({"L": 1, "S": 0, "R": -1}[c] for c in word)
    p = dubins_path((0, 0, 0), (3, 4, 1.0), 1.0)
    assert isinstance(p, CurvePath) and p.word == K.WORDS[p.code] and p.kind == "dubins"


# ---------------------------------------------------------------------------------------
# input checks
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "call",
    [
        lambda: dubins_path((0, 0, 0), (1, 1, 1), 0.0),
        lambda: dubins_path((0, 0, 0), (1, 1, 1), -1.0),
        lambda: dubins_path((0, 0, 0), (1, 1, 1), math.inf),
        lambda: dubins_path((0, 0, math.nan), (1, 1, 1), 1.0),
        lambda: dubins_path((0, 0), (1, 1, 1), 1.0),
        lambda: dubins_path("abc", (1, 1, 1), 1.0),
        lambda: reeds_shepp_path((0, 0, 0), (math.inf, 1, 1), 1.0),
        lambda: reeds_shepp_path((0, 0, 0), (1, 1, 1), float("nan")),
        lambda: reeds_shepp_path((0, 0, 0), (1, 1, 1), 1.0, reverse_cost=0.0),
        lambda: reeds_shepp_path((0, 0, 0), (1, 1, 1), 1.0, cusp_penalty=-1.0),
        lambda: reeds_shepp_path((0, 0, 0), (1, 1, 1), 1.0, cusp_penalty=math.inf),
        lambda: reeds_shepp_path((0, 0, 0), (1, 1, 1), 1.0).points(0.0),
        lambda: reeds_shepp_path((0, 0, 0), (1, 1, 1), 1.0).points(math.nan),
        lambda: dubins_path((0, 0, 0), (1, 1, 1), 1.0).at(math.nan),
    ],
)
def test_bad_input_raises_input_error(call):
    with pytest.raises(InputError):
        call()


def test_doc_example():
    import doctest

    import ncrrt.curves

    assert doctest.testmod(ncrrt.curves).failed == 0
