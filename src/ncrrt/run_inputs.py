"""What a compiled call is given, from what a user passes: the space (`as_space`), the
seed (`resolve_seed`) and its random state (`rng_state`), a grid as arrays
(`grid_world`). Shared by `plan()` and `simplify()`."""

from __future__ import annotations

import os
import weakref
from typing import Any

import numpy as np

from ._kernels.rng import seed_state
from .cspace import ArmSpace, FootprintSpace
from .errors import InputError
from .formats import load_map
from .maps import GridMap
from .spaces import BoxSpace

Space = GridMap | BoxSpace | ArmSpace | FootprintSpace
_U64 = 2**64

#: The grid of a world without one (a validity function), read-only like every world's
#: grid: the compiled entries see one array type, so each compiles once.
NO_GRID = np.zeros((1, 1), dtype=np.uint8)
NO_GRID.flags.writeable = False


def as_space(space: Any) -> Space:
    """A `GridMap` or `BoxSpace` from a map, a space, an image path or a boolean array."""
    if isinstance(space, (GridMap, BoxSpace, ArmSpace, FootprintSpace)):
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


_GRID_WORLD: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def grid_world(sp: GridMap) -> tuple:
    """(blocked as uint8, wf, lo, hi) of a grid, kept per map (a map's grid is read-only)."""
    key = (sp.cell_size, sp.origin)
    got = _GRID_WORLD.get(sp)
    if got is None or got[0] != key:
        wf = np.array([sp.origin[0], sp.origin[1], 1.0 / sp.cell_size, sp.cell_size, 0.0])
        blocked = sp.blocked.view(np.uint8)
        blocked.flags.writeable = False  # as every world's grid (NO_GRID)
        got = (key, (blocked, wf, sp.lo, sp.hi))
        _GRID_WORLD[sp] = got
    return got[1]
