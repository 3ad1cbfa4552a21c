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

from ..params import Param


@dataclass(frozen=True, eq=False)
class Family:
    """A planner family.

    name : registry name (``rrt``, or your own).
    description : one line.
    loop : the numba-compiled ``loop(run)``.
    entry : a compiled entry point (built-in families ship one, cached on disk); left
        None, one is compiled for `loop` once per process.
    params : parameters the family adds to the common ones (step, max_iterations, ...).
        The loop reads them at ``run.fp[N_LOOP_F + i]`` (float ones) and
        ``run.ip[N_LOOP_I + i]`` (int and bool ones), in the order declared here.
    trees : 1, or 2 for families that also grow ``run.tree2`` from the goal; plan() then
        gives tree2 the same capacity as tree, and the entry point returns the joined
        path (``run.out[O_GOAL_NODE]`` in tree, ``run.out[O_JOIN]`` in tree2).
    max_nodes : ``max_nodes(params) -> int``, the node capacity of each tree (default
        max_iterations + 2: one EXTEND and one goal step per iteration). A full tree
        refuses new nodes (EXTEND is then Trapped).
    """

    name: str
    description: str
    loop: Callable
    entry: Callable | None = None
    params: tuple[Param, ...] = ()
    trees: int = 1
    max_nodes: Callable[[dict], int] | None = field(default=None, repr=False)
    module: str | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        from ..spaces import _is_numba_function

        if not _is_numba_function(self.loop):
            raise TypeError(f"family {self.name}: loop must be a numba.njit function")
        if self.trees not in (1, 2):
            raise ValueError(f"family {self.name}: trees must be 1 or 2, got {self.trees}")

    def capacity(self, params: dict) -> int:
        """Node capacity of each tree for a run with `params`."""
        if self.max_nodes is not None:
            return max(2, int(self.max_nodes(params)))
        return int(params["max_iterations"]) + 2

    def pack(self, params: dict) -> tuple[list[float], list[int]]:
        """This family's own parameters as the loop reads them: (floats, ints)."""
        fs: list[float] = []
        ints: list[int] = []
        for p in self.params:
            if p.kind is float:
                fs.append(float(params[p.name]))
            elif p.kind in (int, bool):
                ints.append(int(params[p.name]))
            elif p.choices:  # a choice: its index among the choices, with the ints
                ints.append(p.choices.index(params[p.name]))
        return fs, ints

    def compiled_entry(self) -> Callable:
        """The entry point plan() calls: the shipped one, or one compiled for `loop`."""
        if self.entry is not None:
            return self.entry
        key = (id(self.loop), self.trees)
        cached = _ENTRIES.get(key)
        if cached is None or cached[0] is not self.loop:
            cached = (self.loop, _generic_entry(self.loop, self.trees))
            _ENTRIES[key] = cached
        return cached[1]

    def __reduce__(self):
        # a built-in family travels by module name; a user's by value (numba pickles
        # its loop), and its entry is compiled again in the receiving process
        if self.module is not None:
            return (_builtin_family, (self.module,))
        return (
            Family,
            (
                self.name,
                self.description,
                self.loop,
                None,
                self.params,
                self.trees,
                self.max_nodes,
                None,
            ),
        )


_ENTRIES: dict[tuple[int, int], Any] = {}


def _builtin_family(module: str) -> Family:
    import importlib

    return importlib.import_module(module).FAMILY


def _generic_entry(loop, trees: int = 1):
    from numba import njit

    from .._config import JIT_UNCACHED
    from .._kernels.run import O_GOAL_NODE, O_JOIN, joined_path, make_run, tree_path
    from .._kernels.tree import T_N

    if trees == 2:

        @njit(**JIT_UNCACHED)
        def entry2(*args):
            run = make_run(*args)
            loop(run)
            path, length = joined_path(run.tree, run.out[O_GOAL_NODE], run.tree2, run.out[O_JOIN])
            return run.out, path, length, run.tree.meta[T_N], run.tree2.meta[T_N]

        return entry2

    @njit(**JIT_UNCACHED)
    def entry(*args):
        run = make_run(*args)
        loop(run)
        path, length = tree_path(run.tree, run.out[O_GOAL_NODE])
        return run.out, path, length, run.tree.meta[T_N], run.tree2.meta[T_N]

    return entry
