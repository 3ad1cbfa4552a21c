"""bridge-map: bridge targets drawn from the exact bridge map of a grid (the project's
own sampler, after the bridge test of Hsu, Jiang, Reif and Sun 2003).

A free cell is a *bridge cell* when its centre is the midpoint of two infeasible cell
centres (outside the map counts as infeasible) at most ``2 * bridge_reach * step``
apart: some integer offset o with 0 < |o| <= bridge_reach * step (in cells) has both
c + o and c - o blocked. That is every place the bridge test can put a midpoint on a
cell-centre lattice with a bridge of that length. The map is computed once per grid and
parameter set (`bridge_cells`, kept with the map) and a target is a uniform point of a
uniformly drawn bridge cell, so a draw costs no collision check, where the bridge test
spends thousands of tries in open space. A map without bridge cells counts a miss and
the target is uniform. Its reach is a multiple of the step, so the same default means
the same thing on maps in any unit. A space that is not a grid (a validity function)
has no map: there the draw is the bridge test itself (sampler `bridge`, with its
`bridge_sigma` and `bridge_attempts`).
"""

from __future__ import annotations

import math
import weakref

import numpy as np

from .._config import JIT_RECORD
from .._jit import njit
from .._kernels.world import sampler_args, uniform_in_cells
from ..codes import C_SPECIAL_ACCEPTED, C_SPECIAL_MISSED, C_SPECIAL_TRIED, FALLBACK, WORLD_GRID
from ..params import Param, param_slots
from ..protocol import forget_on_change
from .base import Sampler
from .bridge import BRIDGE_ATTEMPTS, BRIDGE_SIGMA
from .bridge import kernel as bridge_test

BRIDGE_REACH = Param(
    "bridge_reach",
    1.0,
    float,
    "-",
    "Bridge map: the largest half-length of a bridge, as a multiple of the step (so gaps "
    "up to 2 * bridge_reach * step wide hold bridge cells).",
    low=0,
    low_open=True,
)
BRIDGE, MISS = 0, 1

_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
forget_on_change(_CACHE)  # a map changed in place: its bridge cells go


def offsets(reach_cells: float) -> np.ndarray:
    """Integer offsets (dx, dy) with 0 < dx^2 + dy^2 <= reach^2, one of each +-o pair."""
    r = int(math.floor(reach_cells))
    out = []
    for dy in range(0, r + 1):
        for dx in range(-r, r + 1):
            if dy == 0 and dx <= 0:
                continue
            if 0 < dx * dx + dy * dy <= reach_cells * reach_cells:
                out.append((dx, dy))
    return np.array(out, dtype=np.int64).reshape(-1, 2)


def bridge_mask(blocked: np.ndarray, reach_cells: float) -> np.ndarray:
    """Boolean map of the bridge cells of `blocked` (True = obstacle) for bridges of
    half-length at most `reach_cells` cells."""
    rows, cols = blocked.shape
    r = max(0, int(math.floor(reach_cells)))
    padded = np.ones((rows + 2 * r, cols + 2 * r), dtype=bool)
    padded[r : r + rows, r : r + cols] = blocked
    acc = np.zeros((rows, cols), dtype=bool)
    for dx, dy in offsets(reach_cells):
        plus = padded[r + dy : r + dy + rows, r + dx : r + dx + cols]
        minus = padded[r - dy : r - dy + rows, r - dx : r - dx + cols]
        acc |= plus & minus
    return acc & ~blocked


def bridge_cells(space, reach: float) -> np.ndarray:
    """Flat indices (row * cols + col) of the bridge cells of grid map `space` for a
    half-length of at most `reach` map units; kept with the map."""
    per_map = _CACHE.setdefault(space, {})
    key = float(reach)
    got = per_map.get(key)
    if got is None:
        mask = bridge_mask(space.blocked, reach / space.cell_size)
        got = np.flatnonzero(mask).astype(np.int64)
        per_map[key] = got
    return got


#: where the kernel reads each parameter (fp / ip slots, by name)
P = param_slots((BRIDGE_REACH, BRIDGE_SIGMA, BRIDGE_ATTEMPTS))


@njit(**JIT_RECORD)  # called by its entry alone, and inlined into it
def kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    if world.kind != WORLD_GRID:
        return bridge_test(
            k, world, nodes, goal, near_goal, rng, fp[P.bridge_sigma :], ip, data, out, info
        )
    world.counts[C_SPECIAL_TRIED] += 1
    if data.shape[0] == 0:
        world.counts[C_SPECIAL_MISSED] += 1
        return FALLBACK + MISS
    idx = uniform_in_cells(world, data, rng, out)
    world.counts[C_SPECIAL_ACCEPTED] += 1
    info[0] = idx
    return BRIDGE


def entry(ctx):  # compiled as a disk-cached cfunc when a planner first uses it
    k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info = sampler_args(ctx)
    return kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info)


def prepare(space, params):
    from ..maps import GridMap

    if not isinstance(space, GridMap):
        return np.zeros(0, dtype=np.int64)  # no map: the kernel runs the bridge test
    return bridge_cells(space, params["bridge_reach"] * params["step"])


SAMPLER = Sampler(
    "bridge-map",
    kernel,
    "Bridge targets from the exact bridge map of a grid: cells whose centre is the "
    "midpoint of two blocked cells (after Hsu et al. 2003), computed once per map.",
    params=(BRIDGE_REACH, BRIDGE_SIGMA, BRIDGE_ATTEMPTS),
    outcomes=("bridge", "bridge_miss"),
    prepare=prepare,
    entry=entry,
    module=__name__,
)
