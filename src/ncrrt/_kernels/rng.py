"""Random numbers owned by the run: xoshiro256++, SplitMix64 sub-streams, ball and normal
draws, and numpy's SeedSequence seeding written as a kernel.

No global generator exists anywhere: every draw advances an explicit state array.
"""

from __future__ import annotations

import math

import numpy as np

from .._config import JIT_INNER, JIT_LEAF, JIT_NORC, JIT_PY, JIT_RECORD
from .._jit import njit
from .pick import I0, pick

_U11 = np.uint64(11)
_DOUBLE_UNIT = 1.0 / 9007199254740992.0  # 2**-53
_SM_GAMMA = np.uint64(0x9E3779B97F4A7C15)
_SM_M1 = np.uint64(0xBF58476D1CE4E5B9)
_SM_M2 = np.uint64(0x94D049BB133111EB)


@njit(**JIT_RECORD)  # the generator's leaves: compiled code alone calls them
def _rotl(x, k):
    return (x << np.uint64(k)) | (x >> np.uint64(64 - k))


@njit(**JIT_INNER)
def _next_u64(s):
    """xoshiro256++: advance the four-word state `s` (uint64[4]) in place; 64 random bits.
    Compiled code calls this; Python `next_u64` (numba gives a kernel Python may call a
    CPython wrapper, compiled for nothing where compiled code alone calls it)."""
    s0 = s[0]
    s1 = s[1]
    s2 = s[2]
    s3 = s[3]
    result = _rotl(s0 + s3, 23) + s0
    t = s1 << np.uint64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = _rotl(s3, 45)
    s[0] = s0
    s[1] = s1
    s[2] = s2
    s[3] = s3
    return result


@njit(**JIT_INNER)
def _next_double(s):
    """Uniform double in [0, 1) from state `s` (53 random bits); compiled code calls
    this, Python `next_double`."""
    return (_next_u64(s) >> _U11) * _DOUBLE_UNIT


@njit(**JIT_PY)
def next_u64(s):
    """`_next_u64`, for Python (and compiled callers that have not moved to it)."""
    return _next_u64(s)


@njit(**JIT_PY)
def next_double(s):
    """`_next_double`, for Python (and compiled callers that have not moved to it)."""
    return _next_double(s)


@njit(**JIT_NORC)
def next_below(s, n):
    """Uniform integer in [0, n) (n >= 1) from state `s`, by rejection on 64 bits."""
    un = np.uint64(n)
    limit = np.uint64(0xFFFFFFFFFFFFFFFF) - (np.uint64(0xFFFFFFFFFFFFFFFF) % un)
    while True:
        x = _next_u64(s)
        if x < limit:
            return np.int64(x % un)


@njit(**JIT_LEAF)
def next_normal(s):
    """A standard normal draw from state `s` (Box-Muller, one of the pair; two doubles)."""
    u1 = 1.0 - _next_double(s)  # (0, 1]
    u2 = _next_double(s)
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@njit(**JIT_LEAF)
def splitmix_next(st):
    """SplitMix64 on the one-word state `st` (uint64[>=1]): the sub-stream of a cluster."""
    st[0] += _SM_GAMMA
    z = st[0]
    z = (z ^ (z >> np.uint64(30))) * _SM_M1
    z = (z ^ (z >> np.uint64(27))) * _SM_M2
    return z ^ (z >> np.uint64(31))


@njit(**JIT_LEAF)
def splitmix_double(st):
    """Uniform double in [0, 1) from the SplitMix64 state `st`."""
    return (splitmix_next(st) >> _U11) * _DOUBLE_UNIT


@njit(**JIT_PY)
def ball_point(st, center, radius, out):
    """A uniform point of the closed ball of `radius` around `center` into `out`, drawn
    from the SplitMix64 state `st`.

    d <= 3: rejection from the enclosing cube (accepts 79% in 2-D, 52% in 3-D).
    d >= 4: Gaussian direction (Box-Muller) and radius r * u**(1/d).
    """
    d = center.shape[0]
    if d <= 3:
        while True:
            ss = 0.0
            for j in range(d):
                v = 2.0 * splitmix_double(st) - 1.0
                out[j] = v
                ss += v * v
            if ss <= 1.0:
                break
        for j in range(d):
            out[j] = center[j] + radius * out[j]
        return
    ss = 0.0
    j = I0  # int64 from the first pass of type inference (`pick.I0`)
    while j < d:
        u1 = 1.0 - splitmix_double(st)  # (0, 1]
        u2 = splitmix_double(st)
        rr = math.sqrt(-2.0 * math.log(u1))
        out[j] = rr * math.cos(2.0 * math.pi * u2)
        if j + 1 < d:
            out[j + 1] = rr * math.sin(2.0 * math.pi * u2)
        j += 2
    for j in range(d):
        ss += out[j] * out[j]
    if ss == 0.0:
        for j in range(d):
            out[j] = center[j]
        return
    scale = radius * splitmix_double(st) ** (1.0 / d) / math.sqrt(ss)
    for j in range(d):
        out[j] = center[j] + scale * out[j]


# ---------------------------------------------------------------- seeding
# numpy's SeedSequence (the algorithm documented in numpy.random.SeedSequence: a hash
# mixing of the entropy words into a pool of four 32-bit words, then a hash of the pool
# per output word), for one non-negative integer entropy below 2**64 and no spawn key.
# Written as a kernel because SeedSequence costs about 15 us per run in Python. All
# arithmetic is on uint64 masked to 32 bits.
_M32 = np.uint64(0xFFFFFFFF)
_INIT_A = np.uint64(0x43B0D7E5)
_MULT_A = np.uint64(0x931E8875)
_INIT_B = np.uint64(0x8B51F9DD)
_MULT_B = np.uint64(0x58F38DED)
_MIX_L = np.uint64(0xCA01F9DD)
_MIX_R = np.uint64(0x4973F715)
_XSHIFT = np.uint64(16)
_U32 = np.uint64(32)
_ZERO = np.uint64(0)


@njit(**JIT_INNER)  # the run's entry calls it (`run.entry_kernel`, ``ip[L_SEED]``)
def _seed_state(seed, out):
    """Fill `out` (uint64[4]) exactly as ``SeedSequence(seed).generate_state(4, uint64)``
    does, for 0 <= seed < 2**64 (`seed` a uint64). The pool is kept in `out`; written as
    loops, one hash and one mix, so that it types few statements (a first plan compiles
    it)."""
    hc = _INIT_A
    for step in range(16):  # the 4 entropy words hashed into the pool, then 12 mixes
        if step < 4:
            dst = step
            v = pick(step == 0, seed & _M32, pick(step == 1, seed >> _U32, _ZERO))
        else:  # every source word into every other destination, in order
            src = (step - 4) // 3
            dst = (step - 4) % 3
            dst += pick(dst >= src, 1, 0)
            v = out[src]
        v = (v ^ hc) & _M32  # hashmix
        hc = (hc * _MULT_A) & _M32
        v = (v * hc) & _M32
        v ^= v >> _XSHIFT
        if step >= 4:  # mix
            v = (_MIX_L * out[dst] - _MIX_R * v) & _M32
            v ^= v >> _XSHIFT
        out[dst] = v
    p0 = out[0]
    p1 = out[1]
    p2 = out[2]
    p3 = out[3]
    hb = _INIT_B
    anyset = _ZERO  # the words or-ed: a uint64 from the first pass of type inference
    for i in range(4):
        w = _ZERO
        for half in range(2):
            j = 2 * i + half
            m = j % 4
            v = pick(m == 0, p0, pick(m == 1, p1, pick(m == 2, p2, p3)))
            v = (v ^ hb) & _M32
            hb = (hb * _MULT_B) & _M32
            v = (v * hb) & _M32
            v ^= v >> _XSHIFT
            w |= v << np.uint64(32 * half)
        out[i] = w
        anyset |= w
    if anyset == 0:  # pragma: no cover - the all-zero state is xoshiro's one invalid state
        out[0] = np.uint64(1)


@njit(**JIT_PY)  # Python's (run_inputs.rng_state: simplify(), the tests)
def seed_state(seed, out):
    """`_seed_state`, for Python."""
    _seed_state(seed, out)
