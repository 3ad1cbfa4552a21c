"""What a compiled call is given, from what a user passes: the space (`as_space`), the
seed (`resolve_seed`) and its random state (`rng_state`). Shared by `plan()` and `simplify()`."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from ._kernels.rng import seed_state
from .cspace import ArmSpace, FootprintSpace
from .errors import InputError
from .formats import load_map
from .maps import GridMap
from .protocol import Space
from .spaces import BoxSpace

_U64 = 2**64


def as_space(space: Any) -> Space:
    """A space (`ncrrt.protocol.Space`: a `GridMap`, `BoxSpace`, `ArmSpace`,
    `FootprintSpace`, ...) from a space, a map, an image path or a boolean array."""
    if isinstance(space, (GridMap, BoxSpace, ArmSpace, FootprintSpace)) or (
        hasattr(space, "pack_world") and isinstance(space, Space)
    ):
        return space
    if isinstance(space, (str, os.PathLike, np.ndarray)):
        return load_map(space)
    raise InputError(
        f"expected a GridMap, a BoxSpace, an image path or a 2-D array, got {type(space).__name__}"
    )


def resolve_seed(seed: Any) -> int:
    """A non-negative int seed; None draws a fresh one (stored in the result)."""
    if seed is None:
        return int(np.random.SeedSequence().entropy)
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise InputError(f"seed must be a non-negative integer or None, got {seed!r}")
    if seed < 0:
        raise InputError(f"seed must be non-negative, got {seed}")
    return int(seed)


def seed_words(seed: int) -> tuple[np.ndarray, int]:
    """A run's random state as its entry takes it, with the value of its ``ip[L_SEED]``:
    for a seed below 2**64 the seed in word 0 and 1 (the compiled entry makes the state,
    exactly as `rng_state`: no call of its own), else `rng_state`'s words and 0."""
    if seed < _U64:
        st = np.empty(4, dtype=np.uint64)
        st[0] = seed
        return st, 1
    return rng_state(seed), 0


def rng_state(seed: int) -> np.ndarray:
    """The run's four-word xoshiro256++ state for `seed`: numpy's
    ``SeedSequence(seed).generate_state(4, uint64)`` (a kernel for seeds below 2**64)."""
    st = np.empty(4, dtype=np.uint64)
    if seed < _U64:
        seed_state(np.uint64(seed), st)
        return st
    st[:] = np.random.SeedSequence(seed).generate_state(4, dtype=np.uint64)
    if not st.any():  # pragma: no cover - the all-zero state is the one invalid state
        st[0] = 1
    return st


def _unraisable_hook():
    """Route an exception that a compiled callee (a user's sampler or numba validity
    function, called through its C entry) raised while a plan runs in this thread to
    that plan: the first is kept and raised by plan() once the loop has stopped, the
    run's abort flag stops the loop, and nothing is printed. Elsewhere numba's usual
    report stands."""
    import sys
    import threading

    if getattr(sys.unraisablehook, "ncrrt_state", None) is not None:  # a reload
        return sys.unraisablehook.ncrrt_state
    state = threading.local()
    previous = sys.unraisablehook

    def hook(unraisable):
        run = getattr(state, "run", None)
        if run is None:
            previous(unraisable)
            return
        flags, errors = run
        if not errors and unraisable.exc_value is not None:
            errors.append(unraisable.exc_value)
        flags[0] = 1

    hook.ncrrt_state = state
    sys.unraisablehook = hook
    return state


#: where plan() and simplify() say which run an exception of a compiled callee stops
RAISED = _unraisable_hook()
