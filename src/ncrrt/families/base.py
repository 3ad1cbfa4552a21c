"""`Family`: how the tree or trees grow.

A family is a compiled loop ``loop(run)`` over a `ncrrt._kernels.run.Run`: it grows
``run.tree`` (and ``run.tree2`` for two-tree families) from the moves in
`ncrrt.kernels` (draw_target, extend, goal_step, connect, ...) and reports status,
iterations and the goal node in ``run.out``. `plan()` does everything around it:
validation, seeding, allocation, timing and the result.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._config import CFUNC_MOVE
from .._kernels.link import deref, stable_cfunc, stable_key
from .._kernels.records import ENTRY_ARGS
from .._kernels.run import L_GOAL_KIND, L_LOOP, L_RECORD, L_RESUME, L_T0, LOOP_SIG
from .._kernels.world import FRAME_MOVES, LK_COLD, LK_NN_WRAPPED, N_MOVES, W_NPER
from ..codes import CAR_KINDS
from ..params import Param, pack_values, param_slots


@dataclass(frozen=True, eq=False)
class Family:
    """A planner family.

    name : registry name (``rrt``, or your own).
    description : one line.
    loop : the numba-compiled ``loop(run)`` (None for a family whose own `entry`
        compiles its loops: rrt-star).
    entry : a compiled entry point (built-in families ship one, cached on disk); left
        None, one is compiled for `loop` once per process.
    params : parameters the family adds to the common ones (step, max_iterations, ...).
        The loop reads each one where `loop_slots` puts it: ``run.fp[P.name]`` for a
        float one, ``run.ip[P.name]`` for an int, bool or choice one, with
        ``P = loop_slots(PARAMS)`` at module level.
    trees : 1, or 2 for families that also grow ``run.tree2`` from the goal; plan() then
        gives tree2 the same capacity as tree, and the entry point returns the joined
        path (``run.out[O_GOAL_NODE]`` in tree, ``run.out[O_JOIN]`` in tree2).
    max_nodes : ``max_nodes(params) -> int``, the node capacity of each tree (default
        max_iterations + 2: one EXTEND and one goal step per iteration). A full tree
        refuses new nodes (EXTEND is then Trapped). Any callable, a lambda included:
        it travels to bench workers by value.
    resumable : the loop can take a previous run's tree (`plan(resume=...)`): it starts
        with `loop_begin` (or `tree_start`).
    anytime : the entry returns a trace of best costs (RRT*): `PlanResult.extras`.
    goal_regions : the loop handles every goal kind (a tolerance, a box, a predicate)
        through `reach_goal`; a family that can only reach the goal point says False.
    """

    name: str
    description: str
    loop: Callable | None
    entry: Callable | None = None
    params: tuple[Param, ...] = ()
    trees: int = 1
    max_nodes: Callable[[dict], int] | None = field(default=None, repr=False)
    module: str | None = field(default=None, repr=False)
    moves: tuple[int, ...] | None = field(default=None, repr=False)
    resumable: bool = False
    anytime: bool = False
    goal_regions: bool = True

    def __post_init__(self) -> None:
        from ..spaces import _is_numba_function

        if not _is_numba_function(self.loop) and not (self.loop is None and self.entry):
            raise TypeError(f"family {self.name}: loop must be a numba.njit function")
        if self.trees not in (1, 2):
            raise ValueError(f"family {self.name}: trees must be 1 or 2, got {self.trees}")
        if self.entry is None:
            from .._kernels.link import check_signature

            check_signature(self.loop, ("run",), f"family {self.name}")

    def capacity(self, params: dict) -> int:
        """Node capacity of each tree for a run with `params`."""
        if self.max_nodes is not None:
            return max(2, int(self.max_nodes(params)))
        return int(params["max_iterations"]) + 2

    def pack(self, params: dict) -> tuple[list[float], list[int]]:
        """This family's own parameters as the loop reads them (`ncrrt.pack_values`)."""
        return pack_values(self.params, params)

    def compiled_entry(self) -> Callable:
        """The entry point plan() calls: ``entry(*args)`` (the arguments
        `ncrrt._kernels.records.ENTRY_ARGS` names). A family with its own `entry` calls it; every
        other runs the entry every family shares with this family's loop, compiled
        once per run type as a cfunc (`loop_address`) and cached on disk."""
        cached = _ENTRIES.get(id(self))
        if cached is None or cached[0] is not self:
            cached = (self, _CompiledEntry(self))
            _ENTRIES[id(self)] = cached
        return cached[1]

    def loop_address(self, run_type) -> int:
        """The address of this family's loop compiled for runs of numba type `run_type`
        (``void loop(int64 run handle)``), compiled or loaded from the disk cache once
        per process."""
        key = (id(self.loop), run_type)
        fn = _LOOPS.get(key)
        if fn is None or fn[0] is not self.loop:
            from .._kernels.link import StableRef

            fn = (self.loop, _loop_move(StableRef(self.loop), run_type))
            _LOOPS[key] = fn
        return int(fn[1].address)

    def __reduce__(self):
        # a built-in family travels by module name; a user's by value (numba pickles
        # its loop), and its entry is compiled again in the receiving process
        if self.module is not None:
            return (_builtin_family, (self.module,))
        from numba import cloudpickle

        return (
            _user_family,
            (
                self.name,
                self.description,
                self.loop,
                self.params,
                self.trees,
                cloudpickle.dumps(self.max_nodes),
                self.moves,
                self.resumable,
                self.anytime,
                self.goal_regions,
            ),
        )


_ENTRIES: dict[int, Any] = {}
# where the entry's arguments (`records.ENTRY_ARGS`) are that the call looks at
_KIND, _WF, _IP = (ENTRY_ARGS.index(n) for n in ("kind", "wf", "ip"))
_LOOPS: dict[tuple[int, Any], Any] = {}


def _user_family(name, description, loop, params, trees, max_nodes, moves, *caps) -> Family:
    from numba import cloudpickle

    resumable, anytime, goal_regions = caps
    return Family(
        name,
        description,
        loop,
        params=params,
        trees=trees,
        max_nodes=cloudpickle.loads(max_nodes),
        moves=moves,
        resumable=resumable,
        anytime=anytime,
        goal_regions=goal_regions,
    )


def _builtin_family(module: str) -> Family:
    import importlib

    return importlib.import_module(module).FAMILY


def _loop_move(ref, run_type):
    @stable_cfunc(LOOP_SIG, f"loop|{stable_key(ref.fn)}|{run_type}", CFUNC_MOVE)
    def loop_move(rh):
        ref(deref(rh, run_type))

    return loop_move


class _CompiledEntry:
    """The compiled call of one family: the family's loop and the moves for the one
    run type (`run.RUN_T`; the car moves in a car world, the wrapped-axes query where
    axes wrap), their addresses written into ``ip``, then the shared entry."""

    def __init__(self, family: Family) -> None:
        self.family = family
        self._by_key: dict[tuple, tuple[Any, np.ndarray]] = {}

    def __call__(self, *args):
        wrapped = args[_WF][W_NPER] > 0  # the world has circular axes
        car = args[_KIND] in CAR_KINDS  # Dubins / Reeds-Shepp: the car moves (_kernels/car.py)
        ip = args[_IP]
        # a resumed tree, the trace or a goal region: the cold move (`run._cold_move`)
        cold = bool(ip[L_RESUME] or ip[L_RECORD] or ip[L_GOAL_KIND])
        key = (wrapped, car, cold)
        got = self._by_key.get(key)
        if got is None:
            got = self._compile(wrapped, car, cold)
            self._by_key[key] = got
            ip[L_T0] = 0  # compiled (or loaded) in this call: the budget starts in the loop
        entry, addrs = got
        ip[L_LOOP : L_LOOP + 1 + N_MOVES] = addrs
        return entry(*args)

    def _compile(self, wrapped: bool, car: bool = False, cold: bool = False):
        from .._kernels.link import MOVES
        from .._kernels.records import entry
        from .._kernels.run import RUN_T

        run_type = RUN_T  # every run's records have one type (the Python packer's layout)
        fam = self.family
        moves = fam.moves if fam.moves is not None else tuple(range(2, 2 + N_MOVES))
        moves = tuple(moves) + tuple(m for m in FRAME_MOVES if m not in moves)
        moves = tuple(m for m in moves if m != LK_COLD) + ((LK_COLD,) if cold else ())
        addrs = np.zeros(1 + N_MOVES, dtype=np.int64)
        if car:
            from .._kernels.car import CAR_MOVES, CAR_SLOTS
        for slot in moves:
            if car and slot in CAR_SLOTS:
                addrs[slot - 1] = CAR_MOVES.address(slot, run_type)
            elif slot != LK_NN_WRAPPED or wrapped:
                addrs[slot - 1] = MOVES.address(slot, run_type)
        if fam.entry is not None:
            return fam.entry, addrs
        addrs[0] = fam.loop_address(run_type)
        return entry, addrs


def loop_slots(params) -> tuple:
    """Where a family's loop reads its declared parameters (`Family.params`) in
    ``run.fp`` and ``run.ip``, by name: `ncrrt.param_slots` after the loop's own."""
    from .._kernels.run import N_LOOP_F, N_LOOP_I

    return param_slots(params, N_LOOP_F, N_LOOP_I)
