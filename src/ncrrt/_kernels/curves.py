"""Dubins and Reeds-Shepp curves: the shortest path, its length and the pose at any arc length.

States are (x, y, heading) with the heading in radians, counter-clockwise from +x. A path
is a word code (an index into WORDS: letters L = left, S = straight, R = right) and five
segment lengths ``l0..l4`` in units of the turning radius ``r``; a negative length is
driven in reverse, unused slots are 0. Arc length along the path is ``r * sum(|l_i|)``.

Dubins (1957): forward only, the six words LSL, RSR, LSR, RSL, RLR, LRL (codes 0-5), in
the closed forms of Shkel and Lumelsky (2001) in the frame where the goal lies on the +x
axis at distance ``d`` (``alpha``, ``beta`` the two headings relative to that axis).

Reeds and Shepp (1990): forward and reverse. The paper's formulas (section 8) for the
eight base words (8.1 CSC same turn, 8.2 CSC opposite turns, 8.3 C|C|C and C|CC, 8.7
CCu|CuC, 8.8 C|CuCu|C, 8.9 and 8.10 C|C(pi/2)SC, 8.11 C|C(pi/2)SC(pi/2)|C), each under
the paper's symmetries timeflip (x, y, phi) -> (-x, y, -phi) (lengths change sign),
reflect (x, y, phi) -> (x, -y, -phi) (L and R swap) and both, and, for 8.3, 8.9 and
8.10, backwards: (x, y) -> (x cos phi + y sin phi, x sin phi - y cos phi), the word read
right to left (CC|C, CSC(pi/2)|C). These 44 evaluations cover the 48 words. The
cheapest candidate wins under the cost

    cost = r * (forward length + reverse_cost * reverse length) + cusp_penalty * cusps

(lengths in units of r inside the kernel; a cusp is a change of gear between two
segments of non-zero length). reverse_cost = 1, cusp_penalty = 0 is the shortest path
of the paper (and of OMPL's ReedsSheppStateSpace). With other weights the candidates
also include the forward-only Dubins path and the reverse-only one (so the cost never
exceeds either's), and the result is the cheapest candidate: these are the
shortest-path families, not a proof of the optimal path under the weighted cost.

All kernels are scalar and allocate nothing; `path_sample` fills a caller's array.
"""

from __future__ import annotations

import math

import numpy as np

from .._config import JIT_LEAF, JIT_NORC
from .._jit import njit

TWO_PI = 2.0 * math.pi
HALF_PI = 0.5 * math.pi
INV_TWO_PI = 1.0 / TWO_PI
DUBINS_SNAP = 1e-11  # Dubins arc angles (radians) this close below 2*pi are 0 (rounding)
CIRCLES_ONE = 1e-10  # Dubins: turning circles' centres this close (units of r) are one
# (so a state within 1e-10 r of another with the same heading is that state)
CIRCLES_TOUCH = 1e-12  # Dubins: circles this much beyond touching (distance, or its square
# for an inner tangent) still touch
RS_ZERO = 1e-12  # Reeds-Shepp: sign tests' tolerance, and segments this short are 0

# Word codes. Dubins uses 0-5, Reeds-Shepp all 18 letter patterns (gears are the signs).
WORDS = (
    "LSL",
    "RSR",
    "LSR",
    "RSL",
    "RLR",
    "LRL",
    "LRLR",
    "RLRL",
    "LRSL",
    "RLSR",
    "LRSR",
    "RLSL",
    "LSRL",
    "RSLR",
    "RSRL",
    "LSLR",
    "LRSLR",
    "RLSRL",
)
W_LSL, W_RSR, W_LSR, W_RSL, W_RLR, W_LRL = 0, 1, 2, 3, 4, 5
W_LRLR, W_RLRL = 6, 7
W_LRSL, W_RLSR, W_LRSR, W_RLSL = 8, 9, 10, 11
W_LSRL, W_RSLR, W_RSRL, W_LSLR = 12, 13, 14, 15
W_LRSLR, W_RLSRL = 16, 17
N_DUBINS_WORDS = 6

# STEER[word, i]: +1 left, 0 straight, -1 right (0 also for unused slots, whose length is 0)
_LETTER = {"L": 1, "S": 0, "R": -1}
STEER = np.zeros((len(WORDS), 5), dtype=np.int64)
for _w, _word in enumerate(WORDS):
    for _i, _c in enumerate(_word):
        STEER[_w, _i] = _LETTER[_c]
del _w, _word, _i, _c


@njit(**JIT_LEAF)
def mod2pi(a):
    """`a` in [0, 2*pi)."""
    v = a - TWO_PI * math.floor(a * INV_TWO_PI)
    if v >= TWO_PI or v < 0.0:  # rounding: a tiny negative `a` gives 2*pi
        v = 0.0
    return v


@njit(**JIT_LEAF)
def wrap_pi(a):
    """`a` in (-pi, pi]."""
    v = a - TWO_PI * math.floor((a + math.pi) * INV_TWO_PI)
    if v <= -math.pi:
        v += TWO_PI
    elif v > math.pi:
        v -= TWO_PI
    return v


# ---------------------------------------------------------------------------------------
# Dubins
# ---------------------------------------------------------------------------------------


@njit(**JIT_LEAF)
def _arc(a):
    """A Dubins arc angle in [0, 2*pi), rounding just below 2*pi taken as 0."""
    v = mod2pi(a)
    if v > TWO_PI - DUBINS_SNAP:
        v = 0.0
    return v


@njit(**JIT_LEAF)
def dubins_local(d, alpha, beta):
    """The shortest Dubins path from (0, 0, alpha) to (d, 0, beta), r = 1.

    Returns (word, t, p, q): the three segment lengths (all >= 0). The six words'
    closed forms (as in Shkel and Lumelsky 2001), written with the vector between
    the centres of the two turning circles (for CSC its length or the tangent's, for
    CCC the middle circle's place), which keeps touching and coinciding circles
    accurate; the shortest valid word wins.
    """
    sa = math.sin(alpha)
    sb = math.sin(beta)
    ca = math.cos(alpha)
    cb = math.cos(beta)
    best = np.inf
    bw = -1
    bt = 0.0
    bp = 0.0
    bq = 0.0
    # LSL: the left circles' centres (-sa, ca) and (d - sb, cb)
    vx = d + sa - sb
    vy = cb - ca
    c = math.sqrt(vx * vx + vy * vy)
    p = c if c > CIRCLES_ONE else 0.0  # one circle: a single arc
    h = math.atan2(vy, vx) if c > CIRCLES_ONE else alpha
    t = _arc(h - alpha)
    q = _arc(beta - h)
    if t + p + q < best:
        best = t + p + q
        bw, bt, bp, bq = W_LSL, t, p, q
    # LRL: a third circle touching both left circles, 2 from each
    if c <= 4.0 + CIRCLES_TOUCH and c > CIRCLES_ONE:
        m = TWO_PI - 2.0 * math.asin(min(1.0, 0.25 * c))  # in [pi, 2 pi]
        t = _arc(math.atan2(vy, vx) - alpha + 0.5 * m)
        q = _arc(beta - alpha - t + m)
        if t + m + q < best:
            best = t + m + q
            bw, bt, bp, bq = W_LRL, t, m, q
    # RSR: the right circles' centres (sa, -ca) and (d + sb, -cb)
    vx = d - sa + sb
    vy = ca - cb
    c = math.sqrt(vx * vx + vy * vy)
    p = c if c > CIRCLES_ONE else 0.0
    h = math.atan2(vy, vx) if c > CIRCLES_ONE else alpha
    t = _arc(alpha - h)
    q = _arc(h - beta)
    if t + p + q < best:
        best = t + p + q
        bw, bt, bp, bq = W_RSR, t, p, q
    # RLR
    if c <= 4.0 + CIRCLES_TOUCH and c > CIRCLES_ONE:
        m = TWO_PI - 2.0 * math.asin(min(1.0, 0.25 * c))  # in [pi, 2 pi]
        t = _arc(alpha - math.atan2(vy, vx) + 0.5 * m)
        q = _arc(alpha - beta - t + m)
        if t + m + q < best:
            best = t + m + q
            bw, bt, bp, bq = W_RLR, t, m, q
    # LSR: the left circle at the start, the right one at the goal; inner tangent
    vx = d + sa + sb
    vy = -ca - cb
    c2 = vx * vx + vy * vy
    if c2 >= 4.0 - CIRCLES_TOUCH:
        p = math.sqrt(max(0.0, c2 - 4.0))
        h = math.atan2(vy, vx) + math.atan2(2.0, p)
        t = _arc(h - alpha)
        q = _arc(h - beta)
        if t + p + q < best:
            best = t + p + q
            bw, bt, bp, bq = W_LSR, t, p, q
    # RSL
    vx = d - sa - sb
    vy = ca + cb
    c2 = vx * vx + vy * vy
    if c2 >= 4.0 - CIRCLES_TOUCH:
        p = math.sqrt(max(0.0, c2 - 4.0))
        h = math.atan2(vy, vx) - math.atan2(2.0, p)
        t = _arc(alpha - h)
        q = _arc(beta - h)
        if t + p + q < best:
            best = t + p + q
            bw, bt, bp, bq = W_RSL, t, p, q
    return bw, bt, bp, bq


@njit(**JIT_LEAF)
def dubins_path(x0, y0, th0, x1, y1, th1, r):
    """The shortest Dubins path from (x0, y0, th0) to (x1, y1, th1) with turning radius r.

    Returns (word, l0, l1, l2, l3, l4, length): l0..l2 in units of r (>= 0), l3 = l4 = 0,
    length = r * (l0 + l1 + l2).
    """
    dx = x1 - x0
    dy = y1 - y0
    d = math.sqrt(dx * dx + dy * dy) / r
    phi = math.atan2(dy, dx)
    w, t, p, q = dubins_local(d, wrap_pi(th0 - phi), wrap_pi(th1 - phi))
    return w, t, p, q, 0.0, 0.0, r * (t + p + q)


@njit(**JIT_LEAF)
def dubins_distance(x0, y0, th0, x1, y1, th1, r):
    """The length of the shortest Dubins path (the metric of a Dubins space)."""
    return dubins_path(x0, y0, th0, x1, y1, th1, r)[6]


# ---------------------------------------------------------------------------------------
# Reeds-Shepp: the base formulas (r = 1, start (0, 0, 0), goal (x, y, phi)). They use the
# goal's turning-circle centre seen from the start's, in one of two forms the paper names
# (xi, eta): A = (x - sin phi, y - 1 + cos phi) and B = (x + sin phi, y - 1 - cos phi),
# computed once (with its length and angle; a form B's angle only where a formula reads
# it, `_polar_b`) for the formulas that share it. Each returns
# (valid, t, u, v); the paper's section numbers.
# ---------------------------------------------------------------------------------------


@njit(**JIT_LEAF)
def _polar(xi, eta):
    """(xi, eta, squared length, length, angle)."""
    rho2 = xi * xi + eta * eta
    return xi, eta, rho2, math.sqrt(rho2), math.atan2(eta, xi)


@njit(**JIT_LEAF)
def _polar_b(xi, eta):
    """`_polar` of a form B, its angle computed only when its length is at least 2: the
    formulas that read a form B's angle (8.2, 8.10) refuse a shorter one first."""
    rho2 = xi * xi + eta * eta
    rho = math.sqrt(rho2)
    return xi, eta, rho2, rho, math.atan2(eta, xi) if rho >= 2.0 else math.nan


@njit(**JIT_LEAF)
def _lp_sp_lp(phi, a):
    """8.1: L+ S+ L+ with lengths (t, u, v); `a` the form A."""
    t = a[4]
    v = wrap_pi(phi - t)
    return t >= -RS_ZERO and v >= -RS_ZERO, t, a[3], v


@njit(**JIT_LEAF)
def _lp_sp_rp(phi, b):
    """8.2: L+ S+ R+ with lengths (t, u, v); `b` the form B."""
    if b[2] < 4.0:
        return False, 0.0, 0.0, 0.0
    u = math.sqrt(b[2] - 4.0)
    t = wrap_pi(b[4] + math.atan2(2.0, u))
    v = wrap_pi(t - phi)
    return t >= -RS_ZERO and v >= -RS_ZERO, t, u, v


@njit(**JIT_LEAF)
def _lp_rm_l(phi, a):
    """8.3: L+ R- L with lengths (t, u, v), u <= 0 (v of either sign: C|C|C or C|CC)."""
    if a[3] > 4.0:
        return False, 0.0, 0.0, 0.0
    u = -2.0 * math.asin(0.25 * a[3])
    t = wrap_pi(a[4] + 0.5 * u + math.pi)
    v = wrap_pi(phi - t + u)
    return t >= -RS_ZERO and u <= RS_ZERO, t, u, v


@njit(**JIT_LEAF)
def _tau_omega(u, v, su, cu, sd, cd, cv, xi, eta, phi):
    """The first and last arcs (tau, omega) of the CCCC words, given the middle ones u
    and v (su, cu: sine and cosine of u; sd, cd: of u - v; cv: cosine of v)."""
    a = su - sd
    b = cu - cd - 1.0
    t1 = math.atan2(eta * a - xi * b, xi * a + eta * b)
    t2 = 2.0 * (cd - cv - cu) + 3.0
    tau = wrap_pi(t1 + math.pi) if t2 < 0.0 else wrap_pi(t1)
    omega = wrap_pi(tau - u + v - phi)
    return tau, omega


@njit(**JIT_LEAF)
def _lp_rup_lum_rm(phi, b):
    """8.7: L+ R+ L- R- with lengths (t, u, -u, v); `b` the form B."""
    rho = 0.25 * (2.0 + b[3])
    if rho > 1.0:
        return False, 0.0, 0.0, 0.0
    u = math.acos(rho)
    su = math.sqrt(max(0.0, 1.0 - rho * rho))
    t, v = _tau_omega(u, -u, su, rho, 2.0 * su * rho, 2.0 * rho * rho - 1.0, rho, b[0], b[1], phi)
    return t >= -RS_ZERO and v <= RS_ZERO, t, u, v


@njit(**JIT_LEAF)
def _lp_rum_lum_rp(phi, b):
    """8.8: L+ R- L- R+ with lengths (t, u, u, v), u in [-pi/2, 0]; `b` the form B."""
    rho = (20.0 - b[2]) / 16.0
    if rho < 0.0 or rho > 1.0:
        return False, 0.0, 0.0, 0.0
    u = -math.acos(rho)
    if u < -HALF_PI:
        return False, 0.0, 0.0, 0.0
    su = -math.sqrt(max(0.0, 1.0 - rho * rho))
    t, v = _tau_omega(u, u, su, rho, 0.0, 1.0, rho, b[0], b[1], phi)
    return t >= -RS_ZERO and v >= -RS_ZERO, t, u, v


@njit(**JIT_LEAF)
def _lp_rm_sm_lm(phi, a):
    """8.9: L+ R-(pi/2) S- L- with lengths (t, -pi/2, u, v); `a` the form A."""
    if a[2] < 4.0:
        return False, 0.0, 0.0, 0.0
    s = math.sqrt(a[2] - 4.0)
    u = 2.0 - s
    t = wrap_pi(a[4] + math.atan2(s, -2.0))
    v = wrap_pi(phi - HALF_PI - t)
    return t >= -RS_ZERO and u <= RS_ZERO and v <= RS_ZERO, t, u, v


@njit(**JIT_LEAF)
def _lp_rm_sm_rm(phi, b):
    """8.10: L+ R-(pi/2) S- R- with lengths (t, -pi/2, u, v); `b` the form B."""
    if b[3] < 2.0:
        return False, 0.0, 0.0, 0.0
    t = wrap_pi(b[4] + HALF_PI)  # the angle of (-eta, xi)
    u = 2.0 - b[3]
    v = wrap_pi(t + HALF_PI - phi)
    return t >= -RS_ZERO and u <= RS_ZERO and v <= RS_ZERO, t, u, v


@njit(**JIT_LEAF)
def _lp_rm_slm_rp(phi, b):
    """8.11: L+ R-(pi/2) S- L-(pi/2) R+ with lengths (t, -pi/2, u, -pi/2, v); `b` the
    form B."""
    if b[2] < 4.0:
        return False, 0.0, 0.0, 0.0
    u = 4.0 - math.sqrt(b[2] - 4.0)
    if u > RS_ZERO:
        return False, 0.0, 0.0, 0.0
    xi = b[0]
    eta = b[1]
    t = wrap_pi(math.atan2((4.0 - u) * xi - 2.0 * eta, -2.0 * xi + (u - 4.0) * eta))
    v = wrap_pi(t - phi)
    return t >= -RS_ZERO and v >= -RS_ZERO, t, u, v


@njit(**JIT_LEAF)
def _snap(a):
    return 0.0 if abs(a) < RS_ZERO else a


@njit(**JIT_LEAF)
def rs_cost(l0, l1, l2, l3, l4, reverse_cost, cusp_penalty):
    """The cost of segments l0..l4 (units of r): forward length + reverse_cost * reverse
    length + cusp_penalty (units of r) per change of gear between non-zero segments."""
    if reverse_cost == 1.0 and cusp_penalty == 0.0:  # the length, summed as rs_path does
        return abs(l0) + abs(l1) + abs(l2) + abs(l3) + abs(l4)
    fwd = 0.0
    rev = 0.0
    cusps = 0
    gear = 0.0
    for a in (l0, l1, l2, l3, l4):
        if a > 0.0:
            fwd += a
            if gear < 0.0:
                cusps += 1
            gear = 1.0
        elif a < 0.0:
            rev -= a
            if gear > 0.0:
                cusps += 1
            gear = -1.0
    return fwd + reverse_cost * rev + cusp_penalty * cusps


@njit(**JIT_LEAF)
def _keep(best, w, l0, l1, l2, l3, l4, rc, cp):
    """`best` (cost, word, l0..l4) or the candidate, whichever costs less (ties: `best`)."""
    l0 = _snap(l0)
    l1 = _snap(l1)
    l2 = _snap(l2)
    l3 = _snap(l3)
    l4 = _snap(l4)
    c = rs_cost(l0, l1, l2, l3, l4, rc, cp)
    if c < best[0]:
        return (c, float(w), l0, l1, l2, l3, l4)
    return best


LB_REL = 1.0 - 1e-12  # a candidate's lower bound, shrunk for rounding (relative) ...
LB_ABS = 1e-11  # ... and less this (units of r: up to five segments snapped to 0)


@njit(**JIT_LEAF)
def _beaten(best, lbf, k, prune):
    """True when a candidate whose segments' lengths add up to at least `k` (units of r,
    up to rounding) cannot cost less than `best`: its cost is at least min(1,
    reverse_cost) = `lbf` times that sum (cusps add to it), and `_keep` keeps only a
    cheaper one."""
    return prune and lbf * (k * LB_REL - LB_ABS) >= best


@njit(**JIT_LEAF)
def _angle(xi, eta, a):
    """The angle of (xi, eta), or `a` when it is one already (not nan)."""
    return math.atan2(eta, xi) if a != a else a


@njit(**JIT_LEAF)
def _rs_search(x, y, phi, reverse_cost, cusp_penalty, prune):
    """`rs_local`: every formula under every symmetry, the cheapest kept. With `prune`,
    a formula is skipped when a lower bound on its sum of lengths, from what is known
    before its trigonometry (`_beaten`), shows it cannot beat the best so far: the same
    answer, bit for bit (a skipped candidate would not have been kept), with fewer
    angles computed (a form's angle is computed on first use).

    The bounds: the heading turns by phi (mod 2 pi) along every candidate, so its arcs
    add up to at least |phi| (phi in (-pi, pi]); the straight segment of a CSC word is
    its form's length rho (8.1) or sqrt(rho^2 - 4) (8.2); CCC's middle arc is
    2 asin(rho / 4) >= rho / 2; the CCCC words' middle arcs are two of acos(c) >=
    sqrt(2 (1 - c)); the C|C(pi/2)SC words' straight segment is |2 - s| (s = sqrt(rho^2 -
    4), 8.9; rho, 8.10) beside arcs of at least max(pi / 2, |phi|); 8.11's is
    sqrt(rho^2 - 4) - 4 beside at least max(pi, |phi|)."""
    rc = reverse_cost
    cp = cusp_penalty
    lbf = min(1.0, rc)
    best = (np.inf, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    sphi = math.sin(phi)
    cphi = math.cos(phi)
    turn = abs(phi)
    nan = math.nan
    for sym in range(4):
        # sym bit 0: timeflip (lengths change sign); bit 1: reflect (left <-> right)
        sx = -1.0 if sym & 1 else 1.0
        sy = -1.0 if sym & 2 else 1.0
        refl = sym >= 2
        xs = sx * x
        ys = sy * y
        ps = sx * sy * phi
        cps = cphi
        sps = sx * sy * sphi
        xb = xs * cps + ys * sps  # backwards (the word then reads right to left)
        yb = xs * sps - ys * cps
        # the forms' lengths now, their angles on first use (as `_polar`, `_polar_b`)
        ax_, ay_ = xs - sps, ys - 1.0 + cps  # form A
        ra2 = ax_ * ax_ + ay_ * ay_
        ra = math.sqrt(ra2)
        ta = nan
        bx_, by_ = xs + sps, ys - 1.0 - cps  # form B
        rb2 = bx_ * bx_ + by_ * by_
        rb = math.sqrt(rb2)
        tb = nan
        kx, ky = xb - sps, yb - 1.0 + cps  # form A, backwards
        rk2 = kx * kx + ky * ky
        rk = math.sqrt(rk2)
        tk = nan
        # CSC
        if not _beaten(best[0], lbf, ra + turn, prune):
            ta = _angle(ax_, ay_, ta)
            ok, t, u, v = _lp_sp_lp(ps, (ax_, ay_, ra2, ra, ta))
            if ok:
                w = W_RSR if refl else W_LSL
                best = _keep(best, w, sx * t, sx * u, sx * v, 0.0, 0.0, rc, cp)
        if rb2 >= 4.0 and not _beaten(best[0], lbf, math.sqrt(rb2 - 4.0) + turn, prune):
            tb = _angle(bx_, by_, tb)
            ok, t, u, v = _lp_sp_rp(ps, (bx_, by_, rb2, rb, tb))
            if ok:
                w = W_RSL if refl else W_LSR
                best = _keep(best, w, sx * t, sx * u, sx * v, 0.0, 0.0, rc, cp)
        # CCC, and backwards
        if ra <= 4.0 and not _beaten(best[0], lbf, 0.5 * ra, prune):
            ta = _angle(ax_, ay_, ta)
            ok, t, u, v = _lp_rm_l(ps, (ax_, ay_, ra2, ra, ta))
            if ok:
                w = W_RLR if refl else W_LRL
                best = _keep(best, w, sx * t, sx * u, sx * v, 0.0, 0.0, rc, cp)
        if rk <= 4.0 and not _beaten(best[0], lbf, 0.5 * rk, prune):
            tk = _angle(kx, ky, tk)
            ok, t, u, v = _lp_rm_l(ps, (kx, ky, rk2, rk, tk))
            if ok:
                w = W_RLR if refl else W_LRL
                best = _keep(best, w, sx * v, sx * u, sx * t, 0.0, 0.0, rc, cp)
        # CCCC (they read the form B's coordinates, not its angle)
        fb = (bx_, by_, rb2, rb, nan)
        c7 = 0.25 * (2.0 + rb)
        if c7 <= 1.0 and not _beaten(best[0], lbf, 2.0 * math.sqrt(2.0 * (1.0 - c7)), prune):
            ok, t, u, v = _lp_rup_lum_rm(ps, fb)
            if ok:
                w = W_RLRL if refl else W_LRLR
                best = _keep(best, w, sx * t, sx * u, -sx * u, sx * v, 0.0, rc, cp)
        c8 = (20.0 - rb2) / 16.0
        if c8 >= 0.0 and c8 <= 1.0:
            if not _beaten(best[0], lbf, 2.0 * math.sqrt(2.0 * (1.0 - c8)), prune):
                ok, t, u, v = _lp_rum_lum_rp(ps, fb)
                if ok:
                    w = W_RLRL if refl else W_LRLR
                    best = _keep(best, w, sx * t, sx * u, sx * u, sx * v, 0.0, rc, cp)
        # CCSC, and backwards (CSCC)
        hp = -sx * HALF_PI
        arcs = max(HALF_PI, turn)
        if ra2 >= 4.0 and not _beaten(best[0], lbf, math.sqrt(ra2 - 4.0) - 2.0 + arcs, prune):
            ta = _angle(ax_, ay_, ta)
            ok, t, u, v = _lp_rm_sm_lm(ps, (ax_, ay_, ra2, ra, ta))
            if ok:
                w = W_RLSR if refl else W_LRSL
                best = _keep(best, w, sx * t, hp, sx * u, sx * v, 0.0, rc, cp)
        if rb >= 2.0 and not _beaten(best[0], lbf, rb - 2.0 + arcs, prune):
            tb = _angle(bx_, by_, tb)
            ok, t, u, v = _lp_rm_sm_rm(ps, (bx_, by_, rb2, rb, tb))
            if ok:
                w = W_RLSL if refl else W_LRSR
                best = _keep(best, w, sx * t, hp, sx * u, sx * v, 0.0, rc, cp)
        if rk2 >= 4.0 and not _beaten(best[0], lbf, math.sqrt(rk2 - 4.0) - 2.0 + arcs, prune):
            tk = _angle(kx, ky, tk)
            ok, t, u, v = _lp_rm_sm_lm(ps, (kx, ky, rk2, rk, tk))
            if ok:
                w = W_RSLR if refl else W_LSRL
                best = _keep(best, w, sx * v, sx * u, hp, sx * t, 0.0, rc, cp)
        mx, my = xb + sps, yb - 1.0 - cps  # form B, backwards
        rm2 = mx * mx + my * my
        rm = math.sqrt(rm2)
        if rm >= 2.0 and not _beaten(best[0], lbf, rm - 2.0 + arcs, prune):
            ok, t, u, v = _lp_rm_sm_rm(ps, (mx, my, rm2, rm, math.atan2(my, mx)))
            if ok:
                w = W_LSLR if refl else W_RSRL
                best = _keep(best, w, sx * v, sx * u, hp, sx * t, 0.0, rc, cp)
        # CCSCC
        if rb2 >= 4.0:
            k11 = math.sqrt(rb2 - 4.0) - 4.0 + max(math.pi, turn)
            if not _beaten(best[0], lbf, k11, prune):
                ok, t, u, v = _lp_rm_slm_rp(ps, fb)
                if ok:
                    w = W_RLSRL if refl else W_LRSLR
                    best = _keep(best, w, sx * t, hp, sx * u, hp, sx * v, rc, cp)
    if rc != 1.0 or cp != 0.0:
        # weighted: also the forward-only and the reverse-only Dubins paths (the 48 words
        # hold neither when one needs an arc over pi); no shorter when unweighted
        d = math.sqrt(x * x + y * y)
        th = math.atan2(y, x)
        w, t, u, v = dubins_local(d, -th, phi - th)
        best = _keep(best, w, t, u, v, 0.0, 0.0, rc, cp)
        # reversing with heading h drives as forward with heading h + pi, L and R swapped
        w, t, u, v = dubins_local(d, math.pi - th, phi + math.pi - th)
        best = _keep(best, w ^ 1, -t, -u, -v, 0.0, 0.0, rc, cp)
    return best


@njit(**JIT_LEAF)
def rs_local(x, y, phi, reverse_cost, cusp_penalty):
    """The cheapest Reeds-Shepp path from (0, 0, 0) to (x, y, phi), r = 1.

    Returns (cost, word, l0, l1, l2, l3, l4) (cost and lengths in units of r; `word` as
    a float, the caller converts). `cusp_penalty` in units of r. The 44 evaluations,
    those that cannot beat the best so far skipped (`_rs_search`).
    """
    return _rs_search(x, y, phi, reverse_cost, cusp_penalty, True)


@njit(**JIT_LEAF)
def rs_path(x0, y0, th0, x1, y1, th1, r, reverse_cost, cusp_penalty):
    """The cheapest Reeds-Shepp path from (x0, y0, th0) to (x1, y1, th1), turning radius r.

    `reverse_cost` multiplies the length driven in reverse, `cusp_penalty` (distance
    units) is added per change of gear; 1.0 and 0.0 give the shortest path. Returns
    (word, l0, l1, l2, l3, l4, length, cost): signed segment lengths in units of r
    (negative = reverse), length = r * sum(|l_i|), cost as in the module docstring.
    """
    dx = (x1 - x0) / r
    dy = (y1 - y0) / r
    c = math.cos(th0)
    s = math.sin(th0)
    x = c * dx + s * dy
    y = -s * dx + c * dy
    best = rs_local(x, y, wrap_pi(th1 - th0), reverse_cost, cusp_penalty / r)
    length = r * (abs(best[2]) + abs(best[3]) + abs(best[4]) + abs(best[5]) + abs(best[6]))
    return (int(best[1]), best[2], best[3], best[4], best[5], best[6], length, r * best[0])


@njit(**JIT_LEAF)
def rs_distance(x0, y0, th0, x1, y1, th1, r, reverse_cost, cusp_penalty):
    """The cost of the cheapest Reeds-Shepp path (the metric of a Reeds-Shepp space);
    its length when reverse_cost = 1 and cusp_penalty = 0."""
    return rs_path(x0, y0, th0, x1, y1, th1, r, reverse_cost, cusp_penalty)[7]


# ---------------------------------------------------------------------------------------
# Poses along a path (either kind: Dubins words are codes 0-5 with non-negative lengths)
# ---------------------------------------------------------------------------------------


@njit(**JIT_LEAF)
def _advance(x, y, th, k, a, r):
    """The pose after driving a signed length `a` (units of r) with steering k (+1 left,
    0 straight, -1 right) from (x, y, th)."""
    if k == 0:
        return x + r * a * math.cos(th), y + r * a * math.sin(th), th
    th1 = th + k * a
    return (
        x + r * k * (math.sin(th1) - math.sin(th)),
        y - r * k * (math.cos(th1) - math.cos(th)),
        th1,
    )


@njit(**JIT_LEAF)
def path_point(x0, y0, th0, r, word, l0, l1, l2, l3, l4, s):
    """The pose at arc length `s` (distance units, clamped to [0, length]) along the path
    (word, l0..l4) from (x0, y0, th0): (x, y, heading in (-pi, pi], gear).

    gear is +1 forward, -1 reverse: that of the segment s lies in (at a junction, the
    segment that starts there; at the end, the last non-zero segment; +1 for an empty
    path).
    """
    x = x0
    y = y0
    th = th0
    rem = s / r  # what is left to drive, units of r
    if rem < 0.0:
        rem = 0.0
    gear = 1
    segs = (l0, l1, l2, l3, l4)
    for i in range(5):
        a = segs[i]
        m = abs(a)
        if m > 0.0:
            gear = 1 if a > 0.0 else -1
            k = STEER[word, i]
            if rem < m:
                x, y, th = _advance(x, y, th, k, rem * gear, r)
                break
            x, y, th = _advance(x, y, th, k, a, r)
            rem -= m
    return x, y, wrap_pi(th), gear


@njit(**JIT_LEAF)
def sample_count(length, spacing):
    """How many poses `path_sample` gives: the two ends and no gap longer than `spacing`
    (1 for a path of length 0)."""
    if length <= 0.0:
        return 1
    return int(math.ceil(length / spacing)) + 1


@njit(**JIT_NORC)
def path_sample(x0, y0, th0, r, word, l0, l1, l2, l3, l4, length, spacing, out):
    """Poses at arc lengths length * i / (n - 1), i = 0..n-1, n = sample_count(length,
    spacing), written to out[i] = (x, y, heading, gear) (out: float64[>= n, 4]), as
    `path_point` gives them (one walk along the segments). Returns n."""
    n = sample_count(length, spacing)
    segs = (l0, l1, l2, l3, l4)
    last = -1  # the last segment of non-zero length
    for k in range(5):
        if segs[k] != 0.0:
            last = k
    if n == 1 or last < 0:
        x, y, th, g = path_point(x0, y0, th0, r, word, l0, l1, l2, l3, l4, 0.0)
        out[0, 0] = x
        out[0, 1] = y
        out[0, 2] = th
        out[0, 3] = g
        return 1
    x = x0  # the pose where segment j starts, at arc length c0 (units of r)
    y = y0
    th = th0
    c0 = 0.0
    j = 0
    while segs[j] == 0.0:
        j += 1
    for i in range(n):
        s = length * i / (n - 1) / r
        # on to the segment s lies in; a junction belongs to the segment that starts there
        while j < last and s >= c0 + abs(segs[j]):
            x, y, th = _advance(x, y, th, STEER[word, j], segs[j], r)
            c0 += abs(segs[j])
            j += 1
            while segs[j] == 0.0:
                j += 1
        a = segs[j]
        g = 1 if a > 0.0 else -1
        rem = min(max(s - c0, 0.0), abs(a))
        px, py, pth = _advance(x, y, th, STEER[word, j], rem * g, r)
        out[i, 0] = px
        out[i, 1] = py
        out[i, 2] = wrap_pi(pth)
        out[i, 3] = g
    return n


@njit(**JIT_LEAF)
def dubins_steer(x0, y0, th0, x1, y1, th1, r, step):
    """Drive at most `step` along the shortest Dubins path toward (x1, y1, th1):
    (x, y, heading, gear, reached); reached is True when the path is no longer than
    `step`, and then the pose is the target exactly as given (heading not wrapped), so
    a tree node made from it equals the target."""
    w, l0, l1, l2, l3, l4, length = dubins_path(x0, y0, th0, x1, y1, th1, r)
    if length <= step:
        return x1, y1, th1, 1, True
    x, y, th, g = path_point(x0, y0, th0, r, w, l0, l1, l2, l3, l4, step)
    return x, y, th, g, False


@njit(**JIT_LEAF)
def rs_steer(x0, y0, th0, x1, y1, th1, r, reverse_cost, cusp_penalty, step):
    """Drive at most `step` (arc length) along the cheapest Reeds-Shepp path toward
    (x1, y1, th1): (x, y, heading, gear, reached), as `dubins_steer`."""
    w, l0, l1, l2, l3, l4, length, _cost = rs_path(
        x0, y0, th0, x1, y1, th1, r, reverse_cost, cusp_penalty
    )
    if length <= step:
        x, y, th, g = path_point(x0, y0, th0, r, w, l0, l1, l2, l3, l4, length)
        return x1, y1, th1, g, True
    x, y, th, g = path_point(x0, y0, th0, r, w, l0, l1, l2, l3, l4, step)
    return x, y, th, g, False
