"""`ncrrt._kernels.pick`: the selects give what the Python expressions they replace give,
NaN and signed zeros included."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numba import njit

from ncrrt._kernels.pick import fabs, lt_pick, pick

FLOATS = [-math.inf, -2.5, -0.0, 0.0, 1e-300, 3.0, math.inf, math.nan]
INTS = [-(2**63), -3, -1, 0, 1, 7, 2**63 - 1]


@njit
def _lt_pick_f(a, b, x, y):
    return lt_pick(a, b, x, y)


@njit
def _lt_pick_i(a, b, x, y):
    return lt_pick(a, b, x, y)


@njit
def _pick_ge(a, x, y):
    return pick(a >= 0.0, x, y)


@njit
def _fabs(x):
    return fabs(x)


def _same(u, v) -> bool:
    return (math.isnan(u) and math.isnan(v)) or (
        u == v and math.copysign(1, u) == math.copysign(1, v)
    )


@pytest.mark.parametrize("a", FLOATS)
@pytest.mark.parametrize("b", FLOATS)
def test_lt_pick_of_floats_is_the_conditional_expression(a, b):
    # min(a, b) and max(a, b) as the kernels write them: b if b < a else a, b if a < b else a
    assert _same(_lt_pick_f(b, a, b, a), b if b < a else a)
    assert _same(_lt_pick_f(a, b, b, a), b if b > a else a)


@pytest.mark.parametrize("a", INTS)
@pytest.mark.parametrize("b", INTS)
def test_lt_pick_of_ints_is_the_conditional_expression(a, b):
    assert _lt_pick_i(np.int64(a), np.int64(b), np.int64(a), np.int64(b)) == (a if a < b else b)


@pytest.mark.parametrize("a", FLOATS)
def test_pick_and_fabs(a):
    assert _pick_ge(a, 1, -1) == (1 if a >= 0.0 else -1)
    assert _same(_fabs(a), abs(a))


def test_mixed_types_are_refused_when_typed():
    from numba.core.errors import TypingError

    @njit
    def mixed(a, b):
        return lt_pick(a, b, 1.0, 2.0)

    with pytest.raises(TypingError):
        mixed(1.0, 2)
