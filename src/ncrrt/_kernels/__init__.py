"""Compiled kernels (private), one module per section:

- ``rng``: xoshiro256++, SplitMix64 sub-streams, ball and normal draws, SeedSequence seeding
- ``nn``: the bucket k-d tree for nearest-neighbour queries
- ``callee``: calling validity functions and sampler entries by integer address
- ``collision``: grid point checks and the exact cell traversal
- ``world``: the `World` a loop or sampler sees, point and motion validity, the space's
  metric and steering, RANDOM_STATE, the sampler context
- ``tree``: the `Tree` and the moves families are built from (EXTEND, goal step, CONNECT)
- ``schedule``: which sampler gives each iteration's target
- ``run``: the `Run` a family's loop reads, laid out once per call (``records``)

Codes shared with Python (status, counters, sampler outcomes) are in `ncrrt.codes`.
Samplers live in `ncrrt.samplers`, families (the loops) in `ncrrt.families`. Every
kernel is compiled with the options in `ncrrt._config` and cached on disk; a run's
records are laid out by Python (``records``), so the kernels of a run allocate nothing
and run without numba's reference counting; those that build records outside a run
(`make_world`, `make_tree`, the nn index: the tests' and a car space's nearest
queries from Python) use it.
tests/reference.py holds the plain Python references they are tested against.
"""

from __future__ import annotations

from ..codes import COUNT_NAMES, N_COUNTS
from .collision import grid_motion_free, grid_point_free
from .rng import ball_point, next_below, next_double, next_u64

__all__ = [
    "COUNT_NAMES",
    "N_COUNTS",
    "ball_point",
    "grid_motion_free",
    "grid_point_free",
    "next_below",
    "next_double",
    "next_u64",
]
