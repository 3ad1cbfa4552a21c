"""The space protocol: what a space kind gives the planners.

A space is one class (`GridMap`, `BoxSpace`, `ArmSpace`, `FootprintSpace`, ...) with the
methods below; `plan()` and `simplify()` call them and never ask which class it is. The
compiled side of a kind is its world kind (`ncrrt.codes.WORLD_*`) and the kernels behind
it (``_kernels/kinds.py``): a new kind is one class here plus its kernels.

`pack_world` is the one seam to the compiled world: it returns a `WorldPack`, the arrays
and numbers the world record is built from, named.
"""

from __future__ import annotations

import contextlib
from typing import Any, NamedTuple, Protocol, runtime_checkable

import numpy as np

#: The grid of a world without one (a validity function), read-only like every world's
#: grid: the compiled entries see one array type, so each compiles once.
NO_GRID = np.zeros((1, 1), dtype=np.uint8)
NO_GRID.flags.writeable = False


class WorldPack(NamedTuple):
    """What a space packs for one compiled call (a run or a simplification).

    kind : the world kind (``codes.WORLD_*``), which selects the kernels.
    blocked : the occupancy grid as read-only uint8 (a 1 x 1 stand-in without one).
    data : the kind's float data (origin, inverse cell size, periods, the kind's own).
    lo, hi : the bounds.
    check : address of the kind's validity callee (0: none).
    rows : scratch rows the kind's motion checks need for the longest motion asked for.
    keep : Python objects the compiled call needs alive (callbacks); None when none.
    """

    kind: int
    blocked: np.ndarray
    data: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    check: int
    rows: int
    keep: Any = None


@runtime_checkable
class Space(Protocol):
    """A configuration space the planners run on.

    dim : the number of coordinates; lo, hi : the bounds (arrays of `dim`).
    A space with wrapped axes (angles) also has ``wrap`` (per axis), ``period`` and
    ``canonical(points)`` (into [lo, hi)); `plan()` then keeps every node canonical.

    A space may also say ``fixed_world = True`` (`fixed_world`): its checks of a point
    (`contains`, `is_free`) are pure functions of what it was built with, and `pack_world`
    packs the same world for the same arguments, calling no Python code (what it keeps
    alive, the space owns). plan() then keeps the checked start and goal and the packed
    run for repeated calls (a seed sweep) and only allocates what a run writes. A space
    changed in place after that must say so (`space_changed`); `GridMap` and `BoxSpace`
    do, and a C-space built on a grid map is built anew when that map changes.
    """

    dim: int
    lo: np.ndarray
    hi: np.ndarray

    def contains(self, point: Any) -> bool:
        """Whether `point` is inside the bounds."""
        ...

    def describe_bounds(self) -> str:
        """The bounds as text, for messages."""
        ...

    def is_free(self, points: Any) -> np.ndarray | bool:
        """Validity of one point (bool) or of an (m, dim) array ((m,) bool)."""
        ...

    def motion_free(self, a: Any, b: Any) -> bool:
        """Whether the motion a-b is free, by the same check the planners use."""
        ...

    def suggested_params(self, takes: Any = None) -> dict:
        """Parameter values that fit this space (step, radius, ...); {} when none."""
        ...

    def pack_world(
        self,
        flags: np.ndarray,
        errors: list,
        *,
        step: float,
        span: float,
        resolution: float | None = None,
        ahead: bool = False,
    ) -> WorldPack:
        """The compiled world for one call: `flags` and `errors` are the call's (a
        Python callback reports into them); `step` is EXTEND's step (0 outside a run),
        `span` the longest motion checked, `resolution` a user's motion-check spacing
        (None: the space's own), `ahead` whether motions may be checked ahead in
        batches (a run's EXTEND)."""
        ...


def fixed_world(space: Any) -> bool:
    """Whether `space` says its checks and its packed world are fixed (`Space`)."""
    return getattr(space, "fixed_world", False) is True


#: what keeps work per space (plan()'s kept calls), told when a space changes
_ON_CHANGE: list = []


def on_space_changed(forget: Any) -> Any:
    """Register `forget(space)`, called by `space_changed`: a module that keeps work per
    space (``core``: the checked queries, packed schedules and kept calls) drops it."""
    _ON_CHANGE.append(forget)
    return forget


def forget_on_change(*kept: Any) -> None:
    """Register the dictionaries `kept` (keyed by space, usually weak-keyed) to lose
    their entry for a space when it changes (`space_changed`): what a module worked out
    from a map and keeps beside it."""

    def forget(space: Any) -> None:
        for table in kept:
            with contextlib.suppress(TypeError):  # not weakly referable: never kept
                table.pop(space, None)

    on_space_changed(forget)


def space_changed(space: Any) -> None:
    """Say that `space` was changed in place (a `GridMap` or `BoxSpace` field reassigned,
    a C-space built anew on its changed grid map): everything kept for it is dropped, so
    the next call checks and packs it anew."""
    for forget in _ON_CHANGE:
        forget(space)
