"""Shortest paths of car-like robots: Dubins (forward only) and Reeds-Shepp (forward and
reverse) curves for a turning radius r.

A state is ``(x, y, heading)``, the heading in radians counter-clockwise from +x. The
path is computed by the compiled kernels of `ncrrt._kernels.curves`; this module checks
the input and wraps the result::

    >>> p = reeds_shepp_path((0, 0, 0), (-2, 0, 0), 1.0)
    >>> p.word, p.segments, p.length
    ('LSL', (0.0, -2.0, 0.0), 2.0)
    >>> p.at(0.5)  # (x, y, heading, gear): half a unit in reverse
    (-0.5, 0.0, 0.0, -1)

See docs/CURVES.md for the words, the conventions and the references.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ._kernels import curves as _k
from .errors import InputError

__all__ = ["CurvePath", "dubins_path", "reeds_shepp_path"]


@dataclass(frozen=True)
class CurvePath:
    """One Dubins or Reeds-Shepp path from `start` to `goal`.

    `word`: the letters of the segments, L (left), S (straight), R (right), one per entry
    of `segments`. `segments`: their signed lengths in distance units (negative: driven
    in reverse; a Dubins path has none; a segment may be 0). `length`: the arc length,
    the sum of ``abs(segments)``. `cost`: what the metric minimised, equal to `length`
    for Dubins and for Reeds-Shepp with ``reverse_cost=1, cusp_penalty=0``, else
    ``forward length + reverse_cost * reverse length + cusp_penalty * cusps``. `code`:
    the word's code in the kernels (`ncrrt._kernels.curves.WORDS`).
    """

    kind: str  # "dubins" or "reeds_shepp"
    start: tuple[float, float, float]
    goal: tuple[float, float, float]
    turning_radius: float
    code: int
    word: str
    segments: tuple[float, ...]
    length: float
    cost: float
    reverse_cost: float = 1.0
    cusp_penalty: float = 0.0

    @property
    def gears(self) -> tuple[int, ...]:
        """+1 (forward), -1 (reverse) or 0 (empty) for each segment."""
        return tuple(int(np.sign(s)) for s in self.segments)

    @property
    def cusps(self) -> int:
        """How many times the gear changes (between segments of non-zero length)."""
        g = [x for x in self.gears if x != 0]
        return sum(1 for a, b in itertools.pairwise(g) if a != b)

    def _lengths(self) -> tuple[float, float, float, float, float]:
        r = self.turning_radius
        padded = [s / r for s in self.segments] + [0.0] * (5 - len(self.segments))
        return tuple(padded)  # type: ignore[return-value]

    def at(self, s: float) -> tuple[float, float, float, int]:
        """The pose at arc length `s` (clamped to [0, length]) from the start:
        ``(x, y, heading in (-pi, pi], gear)``; gear +1 forward, -1 reverse."""
        s = float(s)
        if not math.isfinite(s):
            raise InputError(f"the arc length must be finite, got {s}")
        x, y, th, g = _k.path_point(
            *self.start, self.turning_radius, self.code, *self._lengths(), s
        )
        return float(x), float(y), float(th), int(g)

    def points(self, spacing: float) -> np.ndarray:
        """Poses along the path, evenly spaced in arc length with no gap above `spacing`,
        both ends included: an array (n, 4) of (x, y, heading, gear)."""
        spacing = float(spacing)
        if not (math.isfinite(spacing) and spacing > 0.0):
            raise InputError(f"the spacing must be a finite number > 0, got {spacing}")
        n = _k.sample_count(self.length, spacing)
        out = np.empty((n, 4))
        _k.path_sample(
            *self.start,
            self.turning_radius,
            self.code,
            *self._lengths(),
            self.length,
            spacing,
            out,
        )
        return out


def _state(q: Sequence[float], name: str) -> tuple[float, float, float]:
    try:
        v = tuple(float(a) for a in q)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be (x, y, heading), got {q!r}") from None
    if len(v) != 3:
        raise InputError(f"{name} must be (x, y, heading), got {len(v)} numbers")
    if not all(math.isfinite(a) for a in v):
        raise InputError(f"{name} must be finite, got {v}")
    return v  # type: ignore[return-value]


def _positive(value: float, name: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {value!r}") from None
    if not (math.isfinite(v) and v > 0.0):
        raise InputError(f"{name} must be a finite number > 0, got {value!r}")
    return v


def dubins_path(q0: Sequence[float], q1: Sequence[float], r: float) -> CurvePath:
    """The shortest forward-only path from `q0` to `q1` with turning radius `r`
    (Dubins 1957): one of the words LSL, RSR, LSR, RSL, RLR, LRL."""
    a = _state(q0, "q0")
    b = _state(q1, "q1")
    r = _positive(r, "the turning radius r")
    w, l0, l1, l2, _l3, _l4, length = _k.dubins_path(*a, *b, r)
    segs = (float(r * l0), float(r * l1), float(r * l2))
    length = float(length)
    return CurvePath("dubins", a, b, r, int(w), _k.WORDS[w], segs, length, length)


def reeds_shepp_path(
    q0: Sequence[float],
    q1: Sequence[float],
    r: float,
    reverse_cost: float = 1.0,
    cusp_penalty: float = 0.0,
) -> CurvePath:
    """The cheapest forward-and-reverse path from `q0` to `q1` with turning radius `r`
    among the 48 Reeds-Shepp words (Reeds and Shepp 1990).

    The cost is ``forward length + reverse_cost * reverse length + cusp_penalty *
    cusps`` (cusp_penalty in distance units, per change of gear). The defaults (1, 0)
    give the shortest path. `reverse_cost` must be > 0 and `cusp_penalty` >= 0.
    """
    a = _state(q0, "q0")
    b = _state(q1, "q1")
    r = _positive(r, "the turning radius r")
    rc = _positive(reverse_cost, "reverse_cost")
    try:
        cp = float(cusp_penalty)
    except (TypeError, ValueError):
        raise InputError(f"cusp_penalty must be a number, got {cusp_penalty!r}") from None
    if not (math.isfinite(cp) and cp >= 0.0):
        raise InputError(f"cusp_penalty must be a finite number >= 0, got {cusp_penalty!r}")
    w, l0, l1, l2, l3, l4, length, cost = _k.rs_path(*a, *b, r, rc, cp)
    word = _k.WORDS[w]
    segs = tuple(float(r * x) for x in (l0, l1, l2, l3, l4)[: len(word)])
    return CurvePath("reeds_shepp", a, b, r, int(w), word, segs, float(length), float(cost), rc, cp)
