"""Extension points: your own target sampler, running inside the compiled loop.

A target sampler is a numba-compiled function::

    @numba.njit
    def my_sampler(k, tree, goal, nearest_goal, rng, out) -> bool: ...

called on every alpha-th iteration ``k`` with the tree's nodes so far (``tree``, shape
(n, d)), ``goal``, the tree node nearest to the goal, the run's random state ``rng``
and an output vector ``out`` (shape (d,)). It writes a target into ``out`` and returns
True, or returns False to let the loop draw a uniform free target instead. Draw random
numbers only with `uniform` and `integer_below` on ``rng``, so runs stay reproducible.
Wrap it in `TargetSampler` and register a `Planner` that uses it; see docs/EXTENDING.md.
"""

from __future__ import annotations

from collections.abc import Callable

from . import _kernels as K

#: ``uniform(rng) -> float`` in [0, 1), from the run's random state (numba-callable).
uniform = K.next_double
#: ``integer_below(rng, n) -> int`` in [0, n), from the run's random state (numba-callable).
integer_below = K.next_below


class TargetSampler:
    """A user's compiled target draw, for `Planner(special=TargetSampler(fn))`."""

    def __init__(self, fn: Callable, name: str | None = None) -> None:
        from .spaces import _is_numba_function

        if not _is_numba_function(fn):
            raise TypeError("TargetSampler needs a numba.njit function")
        self.fn = fn
        self.name = name or getattr(fn, "__name__", "sampler")
        self._compiled = None

    def __repr__(self) -> str:
        return f"TargetSampler({self.name})"

    def pointer(self):
        """The address the loop calls (compiled once per process)."""
        if self._compiled is None:
            self._compiled = _wrap_sampler(self.fn)
        return self._compiled[1]


def _wrap_sampler(fn):
    from numba import carray, cfunc

    @cfunc(K.SAMPLER_SIG)
    def sampler(k, nodes, n_nodes, d, goal, nearest, rng_state, out):
        return (
            1
            if fn(
                k,
                carray(nodes, (n_nodes, d)),
                carray(goal, (d,)),
                carray(nearest, (d,)),
                carray(rng_state, (4,)),
                carray(out, (d,)),
            )
            else 0
        )

    return sampler, K.address_of(sampler)
