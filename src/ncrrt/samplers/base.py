"""`Sampler`: one target draw, compiled, with its declared parameters.

Every target draw of every planner is a sampler: a numba function with one signature,

    kernel(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info) -> int

called inside the compiled loop. ``k`` is the iteration; ``world`` answers validity
questions (`ncrrt.kernels.point_free(world, p)`, `motion_free`, `random_state`,
`uniform_in_bounds`; bounds ``world.lo``/``world.hi``; counters ``world.counts``;
scratch ``world.vecs`` (4 x d), ``world.buf``, ``world.sub``); ``nodes`` is the tree so far
(n x d) and ``near_goal`` the index of its node nearest ``goal``; ``rng`` is the run's
random state (draw only through `ncrrt.kernels` so runs stay reproducible); ``fp`` and
``ip`` hold the sampler's float and integer parameters (int, bool and choice
parameters; a choice as its index): read each at its slot, ``fp[P.sigma]`` with
``P = ncrrt.param_slots(PARAMS)`` at module level; ``data`` is what ``prepare``
computed; the target goes into ``out``; ``info`` (2 ints) is kept in the trace.

It returns the index of one of its ``outcomes`` after writing a target, ``FALLBACK + i``
to record outcome i and let the schedule's last slot (uniform) draw the target, or
``EXHAUSTED`` to stop the run.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._kernels.callee import SAMPLER_SIG
from .._kernels.link import StableRef, as_outcome, stable_cfunc, stable_key
from .._kernels.world import sampler_args
from ..codes import EXHAUSTED, FALLBACK
from ..params import Param, pack_values


@dataclass(frozen=True, eq=False)
class Sampler:
    """A target draw for a schedule slot.

    name : registry name.
    kernel : the numba-compiled draw (signature in the module docs).
    description : one line, with the source of the method.
    params : its parameters (`ncrrt.Param`), packed into ``fp`` / ``ip`` in this order.
    outcomes : names of what it can return (trace labels); default ``(name,)``.
    prepare : ``prepare(space, params) -> int64 array`` computed once per plan (e.g. the
        narrowness map's cells); the kernel gets it as ``data``.
    scratch : ``scratch(params) -> int`` rows of ``world.buf`` the kernel needs.
    entry : a module-level ``entry(ctx)`` calling `kernel` (built-ins have one: it is
        compiled on first use and cached on disk); left None, one is compiled for
        `kernel` once per process.
    """

    name: str
    kernel: Callable
    description: str = ""
    params: tuple[Param, ...] = ()
    outcomes: tuple[str, ...] = ()
    prepare: Callable[[Any, dict], np.ndarray] | None = None
    scratch: Callable[[dict], int] | None = None
    entry: Any = field(default=None, repr=False)
    module: str | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        from ..spaces import _is_numba_function

        if not _is_numba_function(self.kernel):
            raise TypeError(f"sampler {self.name}: kernel must be a numba.njit function")
        if self.entry is None:
            from .._kernels.link import check_signature

            check_signature(self.kernel, KERNEL_PARAMS, f"sampler {self.name}")
        if not self.outcomes:
            object.__setattr__(self, "outcomes", (self.name,))
        names = [p.name for p in self.params]
        if len(set(names)) != len(names):
            raise ValueError(f"sampler {self.name}: a parameter is declared twice")
        for p in self.params:
            if p.kind is str and not p.choices:
                raise ValueError(f"sampler {self.name}: string parameter {p.name} needs choices")

    def address(self) -> int:
        """Address of the entry point the loop calls (compiled on first use)."""
        from .._kernels.callee import address_of

        key = self.entry if self.entry is not None else self.kernel
        got = _ENTRIES.get(id(key))
        if got is None or got[0] is not key:
            from .._config import compiling

            with compiling:  # or loaded from the disk cache
                if self.entry is not None:
                    from .._config import CFUNC
                    from .._jit import cfunc
                    from .._kernels.callee import SAMPLER_SIG

                    compiled = cfunc(SAMPLER_SIG, **CFUNC)(self.entry)
                else:
                    compiled = _compile_user_entry(self)
            got = (key, compiled, address_of(compiled))
            _ENTRIES[id(key)] = got
        return got[2]

    def pack(self, params: dict) -> tuple[list[float], list[int]]:
        """The sampler's parameter values as (fp, ip) lists (`ncrrt.pack_values`)."""
        return pack_values(self.params, params)

    def __reduce__(self):
        # a built-in sampler travels by module name; a user's by value (numba pickles its
        # kernel) and its entry is compiled again where it lands
        if self.module is not None:
            return (_builtin_sampler, (self.module,))
        return (
            Sampler,
            (
                self.name,
                self.kernel,
                self.description,
                self.params,
                self.outcomes,
                self.prepare,
                self.scratch,
            ),
        )


_ENTRIES: dict[int, Any] = {}


def _builtin_sampler(module: str) -> Sampler:
    import importlib

    return importlib.import_module(module).SAMPLER


#: the parameters of every sampler kernel, in order (the module docs say what each is)
KERNEL_PARAMS = (
    "k",
    "world",
    "nodes",
    "goal",
    "near_goal",
    "rng",
    "fp",
    "ip",
    "data",
    "out",
    "info",
)
#: world.flags[0] when a user sampler returned an outcome it does not declare
F_BAD_OUTCOME = 2


def _compile_entry(kernel, n_outcomes: int):
    """A user kernel's entry: compiled again with bounds checks (an index past the
    parameters it declares raises instead of reading garbage), cached on disk, and its
    outcome checked against the `n_outcomes` it declares (else the run stops, and
    plan() says so). An exception it raises stops the run (`ncrrt.core`)."""
    from numba import njit

    from .._config import CFUNC

    opts = {**kernel.targetoptions, "boundscheck": True}
    opts.pop("cache", None)
    opts.pop("nopython", None)  # njit sets it (and warns that it is ignored when given)
    try:
        checked = njit(cache=True, **opts)(kernel.py_func)
    except RuntimeError:  # no file to cache it by (a function typed at the prompt)
        checked = njit(**opts)(kernel.py_func)
    ref = StableRef(checked)

    # (CFUNC holds cache=False where no cache folder can be written: `_config`)
    @stable_cfunc(SAMPLER_SIG, f"sampler|{stable_key(checked)}|{n_outcomes}", CFUNC)
    def entry(ctx):
        k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info = sampler_args(ctx)
        o = as_outcome(ref(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info))
        if (0 <= o < n_outcomes) or (FALLBACK <= o < FALLBACK + n_outcomes) or o == EXHAUSTED:
            return o
        world.flags[0] = F_BAD_OUTCOME
        return EXHAUSTED

    entry.checked_kernel = checked
    return entry


def _compile_user_entry(sampler: Sampler):
    """`_compile_entry` for a user's sampler, with a kernel that does not return an int
    outcome refused in one line."""
    from numba.core.errors import TypingError

    try:
        return _compile_entry(sampler.kernel, len(sampler.outcomes or (sampler.name,)))
    except TypingError as e:
        text = str(e)
        if "NCRRT_OUTCOME_TYPE:" not in text:
            raise
        got = text.split("NCRRT_OUTCOME_TYPE:", 1)[1].split()[0]
        raise TypeError(
            f"sampler {sampler.name}: the kernel returns {got}; it must return an int "
            "outcome (the index of one of its outcomes, FALLBACK + that index, or "
            "EXHAUSTED)"
        ) from None
