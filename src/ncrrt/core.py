"""`plan`: the one wrapper around every family's loop.

It validates the input, resolves the planner's parameters, seeds the run's random state,
packs the schedule and the world into arrays, warms the compiled code up, times the
compiled call alone, and builds the `PlanResult`. Everything a run owns (random state,
counters, a Python validity callback, its error list) is created here per call, so
threads and processes can plan on one shared map or space at once.
"""

from __future__ import annotations

import dataclasses
import operator
import time
import weakref
from collections.abc import Sequence
from functools import partial
from typing import Any, NamedTuple

import numpy as np

from . import _scratch, codes, limits
from ._kernels.callee import clock_address
from ._kernels.goal_scan import scan_address
from ._kernels.kinds import entry_address
from ._kernels.run import (
    F_PROGRESS,
    F_STOP,
    L_CLOCK,
    L_CLOCK_ID,
    L_GOAL_FN,
    L_GOAL_KIND,
    L_GOAL_SCAN,
    L_MAX_CHECKS,
    L_MAX_ITER,
    L_MAX_TIME,
    L_RECORD,
    L_RESUME,
    L_SEED,
    L_STEP,
    L_T0,
    N_LOOP_F,
    N_LOOP_I,
    O_GOAL_NODE,
    O_ITERATIONS,
    O_STATUS,
    O_STOP,
)
from ._kernels.schedule import (
    N_SLOT,
    RULE_ALWAYS,
    RULE_EVERY,
    RULE_PROB,
    S_ADDR,
    S_DATA,
    S_EVERY,
    S_FP,
    S_IP,
    S_NDATA,
    S_NFP,
    S_NIP,
    S_RULE,
)
from ._kernels.tree import GOAL_BALL, GOAL_BOX, GOAL_FN, GOAL_POINT
from ._kernels.world import N_FLAGS
from .errors import InputError
from .goals import Box, Disc, Predicate, ResolvedGoal, resolve_goal
from .params import OPEN_ITERATIONS
from .planners import Planner, get_planner
from .points import check_point, path_length
from .problem import Problem, check_goal_kind
from .protocol import Space, fixed_world, on_space_changed
from .result import PlanResult
from .result import planned as _planned
from .run_inputs import RAISED as _RAISED
from .run_inputs import as_space, resolve_seed, seed_words
from .samplers.base import F_BAD_OUTCOME

_warm: set = set()
_CLOCK = clock_address()


def _no_clock() -> int:  # pragma: no cover - platform (max_time is then refused)
    return 0


# the clock the compiled loop reads (CLOCK_MONOTONIC, ns): a run's time budget counts from
# this reading in the packer (`L_T0`), so packing and the entry's set-up are inside it
_clock_ns = partial(time.clock_gettime_ns, _CLOCK[1]) if _CLOCK[0] else _no_clock
_STOPS = (None, "iterations", "collision_checks", "time", "interrupted", "crash")
_STATUS = {int(s): s for s in codes.Status}
_REGIONS: dict = {}


class RunControl:
    """Watch and stop a running `plan` from another thread.

    Pass it as ``plan(..., control=c)`` (the CLI runs the plan in a thread and calls
    ``c.stop()`` on Ctrl-C): the loop looks at the stop flag every 64 iterations and
    ends with status "interrupted"; ``c.iterations`` is the iteration it last reported.
    """

    def __init__(self) -> None:
        self.flags = np.zeros(N_FLAGS, dtype=np.int64)

    def stop(self) -> None:
        self.flags[F_STOP] = 1

    @property
    def stopped(self) -> bool:
        return bool(self.flags[F_STOP])

    @property
    def iterations(self) -> int:
        return int(self.flags[F_PROGRESS])


_DUMMIES: dict = {}


def _dummies(d: int) -> tuple:
    """Arrays a run passes but never writes (no trace, no second tree), shared."""
    got = _DUMMIES.get(d)
    if got is None:
        got = (
            np.empty((1, d)),
            np.empty(1, dtype=np.int64),
            np.zeros((0, d)),
            np.zeros((0, 2), dtype=np.int64),
            np.zeros((0, 2), dtype=np.int64),
        )
        _DUMMIES[d] = got
    return got


def _trees(cap: int, d: int, two: bool) -> tuple:
    """A run's trees of `cap` nodes, to be written: (nodes, parents, nodes2, parents2),
    the second tree the shared stand-in (`_dummies`) for a one-tree family."""
    new = _scratch.allocator(cap * d)  # no huge pages for large trees
    nodes = new((cap, d))
    parents = new(cap, np.int64)
    if not two:
        return nodes, parents, *_dummies(d)[:2]
    return nodes, parents, new((cap, d)), new(cap, np.int64)


def _flags_counts() -> tuple[np.ndarray, np.ndarray]:
    """A run's flags and counters, zeroed: views of one buffer (`_result` reads both at
    once)."""
    fc = np.zeros(_N_FC, dtype=np.int64)
    return fc[:N_FLAGS], fc[N_FLAGS:]


class _Prepared:
    """A planner's schedule packed into arrays for one set of parameters, with the
    per-space data of its samplers (weakly keyed by the space)."""

    __slots__ = (
        "_params",
        "checked",
        "data",
        "fp",
        "ip",
        "pairs",
        "sched_f",
        "sched_i",
        "scratch",
        "sfp",
        "sip",
    )

    def __init__(self, planner: Planner, p: dict) -> None:
        self._params = p
        pairs = planner.slots(p)
        n = len(pairs)
        self.pairs = pairs
        self.sched_i = np.zeros((n, N_SLOT), dtype=np.int64)
        self.sched_f = np.zeros(n)
        fps: list[float] = []
        ips: list[int] = []
        scratch = 2
        for i, (slot, s) in enumerate(pairs):
            row = self.sched_i[i]
            if slot.every is not None:
                row[S_RULE] = RULE_EVERY
                row[S_EVERY] = int(p[slot.every])
            elif slot.prob_param is not None:
                row[S_RULE] = RULE_PROB
                self.sched_f[i] = float(p[slot.prob_param])
            else:
                row[S_RULE] = RULE_ALWAYS
            row[S_ADDR] = s.address()
            f, g = s.pack(p)
            row[S_FP], row[S_NFP] = len(fps), len(f)
            row[S_IP], row[S_NIP] = len(ips), len(g)
            fps += f
            ips += g
            if s.scratch is not None:
                scratch = max(scratch, int(s.scratch(p)))
        self.sfp = np.array([*fps, 0.0])
        self.sip = np.array([*ips, 0], dtype=np.int64)
        self.scratch = scratch
        fam_f, fam_i = planner.family.pack(p)  # the family's own, after the loop's
        self.fp = np.zeros(N_LOOP_F + len(fam_f))
        self.ip = np.zeros(N_LOOP_I + len(fam_i), dtype=np.int64)
        self.fp[N_LOOP_F:] = fam_f
        self.ip[N_LOOP_I:] = fam_i
        self.fp[L_STEP] = p["step"]
        self.fp[L_MAX_TIME] = p["max_time"]
        self.ip[L_MAX_ITER] = p["max_iterations"]
        self.ip[L_MAX_CHECKS] = p["max_checks"]
        self.ip[L_CLOCK], self.ip[L_CLOCK_ID] = _CLOCK
        if p["max_time"] > 0 and not _CLOCK[0]:  # pragma: no cover - platform
            raise InputError("max_time needs clock_gettime, which this platform lacks")
        self.data: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
        self.checked: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()

    def check(self, planner: Planner, space: Space, record_targets: bool) -> None:
        """`limits.check_run` for this space, once per space and trace setting."""
        seen = self.checked.get(space)
        if seen is not None and record_targets in seen:
            return
        limits.check_run(space, planner, self._params, record_targets=record_targets)
        self.checked.setdefault(space, set()).add(record_targets)

    def data_for(self, space: Space) -> tuple[np.ndarray, np.ndarray]:
        """(slot table with data offsets, flat data) of the samplers for `space`."""
        got = self.data.get(space)
        if got is not None:
            return got
        parts = []
        sched_i = self.sched_i.copy()
        off = 0
        for i, (_, s) in enumerate(self.pairs):
            if s.prepare is None:
                continue
            got = s.prepare(space, self._params)
            try:
                arr = np.asarray(got)
            except (TypeError, ValueError):  # a ragged sequence
                arr = np.asarray(None, dtype=object)
            if arr.size and arr.dtype.kind not in "biu":  # a string, floats, objects
                from .formats._files import brief

                raise InputError(
                    f"sampler {s.name}: prepare returned {brief(got)} ({arr.dtype}); it "
                    "must return an array of integers (the data its kernel reads)"
                )
            arr = np.ascontiguousarray(arr.reshape(-1), dtype=np.int64)
            sched_i[i, S_DATA] = off
            sched_i[i, S_NDATA] = arr.size
            parts.append(arr)
            off += arr.size
        data = np.concatenate([*parts, np.zeros(1, dtype=np.int64)])
        got = (sched_i, data)
        self.data[space] = got
        return got


_PREPARED: dict = {}


def _prepared(planner: Planner, params: dict) -> tuple[dict, _Prepared]:
    """The resolved parameters and the packed schedule for the user's `params`, kept for
    repeated calls with the same planner and parameters."""
    try:
        key = (id(planner), tuple(params.items()))
        got = _PREPARED.get(key)
    except TypeError:  # an unhashable value: resolve it (and refuse it) the slow way
        key, got = None, None
    if got is not None and got[0] is planner:
        return dict(got[1]), got[2]
    p = planner.resolve(params)
    if "max_iterations" not in params and (p["max_checks"] > 0 or p["max_time"] > 0):
        p["max_iterations"] = OPEN_ITERATIONS
    prep = _Prepared(planner, p)
    if key is not None:
        if len(_PREPARED) > 256:
            _PREPARED.clear()
        _PREPARED[key] = (planner, dict(p), prep)
    return p, prep


def plan(
    space: Any,
    start: Sequence[float] | None = None,
    goal: Any = None,
    planner: str | Planner | None = None,
    seed: int | None = 0,
    *,
    record_targets: bool = False,
    control: RunControl | None = None,
    approximate: bool = False,
    simplify: bool | dict = False,
    resume: PlanResult | None = None,
    **params: Any,
) -> PlanResult:
    """Plan one path from `start` to `goal`.

    Parameters
    ----------
    space : a `GridMap`, a `BoxSpace`, an image path, or a 2-D boolean array
        (True = obstacle); or a `ncrrt.Problem`, which gives the space, start and goal
        (and its own parameters, under `params`): ``plan(problem, planner=..., seed=...)``.
    start, goal : points of the space (x, y for maps, in pixels unless the map has a
        cell size). ``start == goal`` succeeds at once: a one-point path of length 0,
        0 iterations, a one-node tree.
    planner : a registered planner name (see `ncrrt.planners()`) or a `Planner`. None
        (the default): the rule of `ncrrt.defaults` for the kind of space, with its
        time budget when none is given; the result's ``chosen_by`` says what ran and why.
    seed : the run's seed; the same seed, parameters and space give an identical result
        in any process. None draws a fresh seed, stored in the result.
    record_targets : also return every iteration's target, its kind and sampler info.
    control : a `RunControl` to watch or stop the run from another thread.
    approximate : when the budget runs out before a node reaches the goal, report the
        path to the tree node nearest it as the result (status "approximate", OMPL's
        APPROXIMATE_SOLUTION; ``success`` still False). Off by
        default: the paper's planners report failure ("budget"). Either way a failed run
        fills ``approx_goal_distance`` and ``approx_path``.
    simplify : also simplify a found path (`ncrrt.simplify`; True, or a dict of its
        options): ``simplified_path``, ``simplified_length`` and ``simplification_time``
        join the raw ``path`` and ``length``, which stay as planned.
    resume : a previous result of the same planner family, space and start: grow its tree
        further (continue solving; families in `RESUMABLE`). The random stream continues
        where that run left it, so a chain of resumed runs is reproducible from the first
        seed; ``seed`` is then ignored. Budgets count this call's iterations only.
    goal : a point, or a region: `ncrrt.goals.Box`, `Disc` or `Predicate` (see
        `ncrrt.goals` for where the path ends); ``goal_tolerance`` (a parameter) makes a
        point goal a disc.
    **params : planner parameters (``step``, ``max_iterations``, ``max_checks``,
        ``max_time``, ``goal_bias``, ``alpha``, ``radius``, ``sigma``, ``cluster_size``,
        ...); ``Planner.parameter_table`` gives each one's meaning and symbol in the
        paper. A map in world units (ROS, MovingAI) supplies its
        `GridMap.suggested_params` for what is not given.
    """
    if isinstance(space, Problem):
        if start is not None or goal is not None:
            raise InputError(
                "a Problem holds its start and goal: plan(problem, planner=..., seed=...)"
            )
        space, start, goal, params = space.plan_arguments(planner, params)
    elif start is None or goal is None:
        raise InputError("plan needs a start and a goal: plan(space, start, goal) or plan(problem)")
    if (
        type(start) is tuple
        and type(goal) is tuple
        and control is None
        and resume is None
        and record_targets is False
        and approximate is False
        and simplify is False
    ):  # the common call: a repeat of one planned before is packed from what it kept
        try:
            key = (
                (id(space), planner, start, goal, *params.items())
                if params
                else (id(space), planner, start, goal)
            )
            ready = _READY.get(key)
        except TypeError:  # an unhashable value: checked (and refused) the usual way
            key, ready = None, None
        if ready is not None and ready.ref() is space and ready.pl is get_planner(planner):
            return ready.plan(space, seed)
    else:
        key = None
    check_goal_kind(goal)
    _check_call_args(record_targets, control, approximate, simplify, resume)
    sp = as_space(space)
    if planner is None:  # the default rule (ncrrt.defaults): it plans with named planners
        from .defaults import plan_default

        extra = {"record_targets": record_targets, "control": control, "resume": resume}
        extra.update(approximate=approximate, simplify=simplify)
        return plan_default(plan, sp, start, goal, seed, **extra, **params)
    pl = get_planner(planner)
    if pl.search:  # a complete grid search (ncrrt.gridsearch)
        extra = {"control": control, "resume": resume, "simplify": simplify}
        return pl.plan(sp, start, goal, seed, **extra, **params)
    b = _bound(sp, pl, params, record_targets)
    query = b.query(sp, start, goal)
    seed = resolve_seed(seed) if resume is None else resume.seed
    if resume is not None:
        _check_resume(resume, pl, sp, query.start)
    run = pack_run(sp, b, query, seed, resume, control, record_targets)
    res, elapsed = _call(b, run)
    result = _result(sp, b, query, seed, run, res, elapsed, approximate, record_targets)
    if key is not None and query.kept:  # a fixed world's query (`_Bound.query`)
        _keep_ready(key, space, sp, b, query, run)
    if simplify and result.success:
        result = _simplified(result, simplify)
    return result


def _check_call_args(
    record_targets: Any, control: Any, approximate: Any, simplify: Any, resume: Any
) -> None:
    """plan()'s keyword arguments of the wrong type, refused before any work with an
    InputError naming the argument (simplify's options too, before the planning runs)."""
    if control is None and resume is None:  # the common case, without imports
        if simplify is False and record_targets is False and approximate is False:
            return
        flags = (simplify, record_targets, approximate)
        if all(isinstance(v, (bool, np.bool_)) for v in flags):
            return
    from .formats._files import brief
    from .simplify import check_options

    for name, v in (("record_targets", record_targets), ("approximate", approximate)):
        if not isinstance(v, (bool, np.bool_)):
            raise InputError(f"{name} must be True or False, got {brief(v)}")
    if control is not None and not isinstance(control, RunControl):
        raise InputError(f"control takes an ncrrt.core.RunControl or None, got {brief(control)}")
    if resume is not None and not isinstance(resume, PlanResult):
        raise InputError(f"resume takes a PlanResult or None, got {brief(resume)}")
    check_options(simplify)


def _resolve(sp: Space, pl: Planner, params: dict) -> tuple[dict, _Prepared]:
    """The planner's parameters (the space's suggestions under the user's) and its
    packed schedule."""
    suggested = sp.suggested_params(pl.parameter_table)  # the names it takes
    if suggested:
        params = {**suggested, **params}
    return _prepared(pl, params)


class _Bound:
    """What plan() works out once for a planner, its parameters and a space, and keeps
    for the next call with the same ones (a seed sweep, a bench, a session): the
    resolved parameters, the packed schedule and its sampler data for the space (checked
    by `limits.check_run`), the compiled entry, and on a grid the checked queries. It
    does not hold the space (`_bound` keeps it by a weak reference) and is read-only
    once built, so threads share it; everything a run writes is allocated per call
    (`pack_run`), and a result copies what it would share (`_Query.kept`)."""

    __slots__ = (
        "__weakref__",
        "cap",
        "car",
        "entry",
        "family",
        "no_tree",
        "p",
        "pl",
        "prep",
        "queries",
        "two",
        "warm",
        "world_kw",
    )

    def __init__(self, sp: Space, pl: Planner, params: dict, record_targets: bool) -> None:
        p, prep = _resolve(sp, pl, params)
        prep.check(pl, sp, record_targets)  # limits.check_run: what the run may cost
        self.pl = pl
        self.family = pl.family
        self.p = p
        self.prep = prep
        self.cap = pl.family.capacity(p)
        self.two = pl.family.trees == 2
        self.world_kw = {
            "step": p["step"],
            "span": p["step"],
            "resolution": p.get("resolution"),
            "ahead": True,
        }
        self.entry = pl.family.compiled_entry()
        self.warm = False  # the entry was compiled or loaded for this space's runs
        self.car = False  # a car world's (set with `warm`, from the packed world's kind)
        self.no_tree = _no_tree(sp.dim)  # a one-tree result's second tree
        # a fixed world's checks are pure functions of what it was built with (a grid's
        # read-only cells): its queries are kept (`protocol.Space.fixed_world`)
        self.queries: dict | None = {} if fixed_world(sp) else None

    def query(self, sp: Space, start: Any, goal: Any) -> _Query:
        """The checked start and goal on `sp` (`_query`), kept on a grid for a point goal."""
        queries = self.queries
        if queries is None:
            return _query(sp, self.pl, start, goal, self.p)
        try:
            key = (_point_key(start), _point_key(goal))
            got = queries.get(key)
        except (TypeError, ValueError):  # unhashable, or no truth value: checked as it is
            key, got = None, None
        if got is not None:
            return got
        got = _query(sp, self.pl, start, goal, self.p)
        if key is not None and None not in key and got.resolved is None:
            if len(queries) >= 64:
                queries.clear()
            got = _Query(got.start, got.goal, got.region, None, True)
            queries[key] = got
        return got


def _point_key(q: Any) -> Any:
    """A hashable stand-in for a point as the user gave it (None: not kept)."""
    t = type(q)
    if t is tuple or t is list:  # -0.0 == 0.0 in a tuple: a zero coordinate is not kept
        return None if 0.0 in q else q if t is tuple else ("list", *q)
    if t is np.ndarray and q.ndim == 1 and q.dtype.kind in "fiu":
        return (q.dtype.str, q.tobytes())
    return None


_BOUND: dict = {}


def _bound(sp: Space, pl: Planner, params: dict, record_targets: bool) -> _Bound:
    """The `_Bound` of this space, planner and parameters: kept (by the space's and the
    planner's identity, checked, and the parameters' values), else built and kept."""
    try:
        key = (id(sp), id(pl), record_targets, *params.items())
        got = _BOUND.get(key)
    except TypeError:  # an unhashable value: resolved (and refused) the slow way
        key, got = None, None
    if got is not None:
        ref, b = got
        if ref() is sp and b.pl is pl:
            return b
    b = _Bound(sp, pl, params, record_targets)
    if key is not None:
        try:  # dropped with the space
            ref = weakref.ref(sp, lambda _, key=key: _BOUND.pop(key, None))
        except TypeError:  # a space without weak references: not kept
            return b
        if len(_BOUND) >= 256:
            _BOUND.clear()
        _BOUND[key] = (ref, b)
    return b


class _Ready:
    """A call plan() has made before on a fixed world (`protocol.Space.fixed_world`: a
    grid, an arm, a footprint, a box with compiled checks), kept whole: the same space,
    planner, start, goal (tuples) and parameters, and no control, resume, trace,
    approximation or simplification. Everything that was checked and packed then is the
    same now (the world packs the same arrays, calling no Python), so a repeat allocates
    what the run writes and calls the entry; the result is built as any other
    (`_result`)."""

    __slots__ = ("b", "head", "ip", "pl", "query", "ref", "shape", "tail")

    def __init__(self, ref, sp: Space, b: _Bound, query: _Query, run: RunArgs) -> None:
        self.ref = ref
        self.pl = b.pl
        self.b = b
        self.query = query
        self.head = run[:_I_IP]  # the world, the query, the schedule, the parameters
        self.tail = run[_I_TRACE:_N_ARGS]  # the (empty) trace, scratch rows, the region
        self.ip = b.prep.ip  # copied per call: the entry writes its addresses into it
        self.shape = run.nodes.shape  # (capacity, dimension)

    def plan(self, sp: Space, seed: Any) -> PlanResult:
        """The run for `seed` on `sp` (the kept space, ``self.ref()``): what `pack_run`
        allocates (`_trees`, `_flags_counts`, the random state, a copy of ``ip``), then
        the timed call (`_timed`; the entry was warmed by the first call) and `_result`."""
        if type(seed) is not int or seed < 0:
            seed = resolve_seed(seed)
        b = self.b
        t0 = _clock_ns()  # the time budget's start (`pack_run`)
        flags, counts = _flags_counts()
        errors: list[BaseException] = []
        ip = self.ip.copy()
        ip[L_T0] = t0
        rng, ip[L_SEED] = seed_words(seed)
        run = _new_run(
            RunArgs,
            (
                *self.head,
                ip,
                rng,
                *_trees(*self.shape, b.two),
                counts,
                flags,
                *self.tail,
                _NO_KEEP,
                errors,
            ),
        )
        res, elapsed = _timed(b, run[:_N_ARGS], flags, errors)
        return _result(sp, b, self.query, seed, run, res, elapsed, False, False)


_NO_KEEP: list = []  # a kept call's: no callbacks to keep alive (never appended to)
_READY: dict = {}


def _keep_ready(key: tuple, space: Any, sp: Space, b: _Bound, query: _Query, run) -> None:
    """Keep a call that `_Ready` can repeat (dropped with its space)."""
    if space is not sp:  # a map given as an array or a path: packed anew each time
        return
    # (a start or goal with a zero coordinate never gets here: its query is not kept,
    # `_point_key`, as -0.0 == 0.0 in a key)
    try:
        ref = weakref.ref(sp, lambda _, key=key: _READY.pop(key, None))
    except TypeError:  # a space without weak references: not kept
        return
    if len(_READY) >= 256:
        _READY.clear()
    _READY[key] = _Ready(ref, sp, b, query, run)


@on_space_changed
def _forget(space: Any) -> None:
    """Drop what plan() kept for `space` (`protocol.space_changed`): its kept calls,
    its `_Bound`s (and their checked queries), its sampler data and checks."""
    i = id(space)
    for kept in (_READY, _BOUND):
        for key in [k for k in list(kept) if k[0] == i]:
            kept.pop(key, None)
    for got in list(_PREPARED.values()):
        got[2].data.pop(space, None)
        got[2].checked.pop(space, None)


class _Query(NamedTuple):
    """A checked start and goal: the goal point, its region's kernel form (a point goal:
    zeros), the resolved region (None for a point), and whether later calls share it."""

    start: np.ndarray
    goal: np.ndarray
    region: np.ndarray
    resolved: ResolvedGoal | None
    kept: bool = False  # shared by later calls (`_Bound.query`): a result copies it


def _query(sp: Space, pl: Planner, start: Any, goal: Any, p: dict) -> _Query:
    s0 = check_point("start", start, sp)
    d = sp.dim
    tol = p.get("goal_tolerance", 0.0)
    rg: ResolvedGoal | None = None
    if tol == 0.0 and not isinstance(goal, (Box, Disc, Predicate)):
        g0 = check_point("goal", goal, sp)
        region = _REGIONS.get(d)
        if region is None:
            region = _REGIONS.setdefault(d, np.zeros(1 + 2 * d))
    else:
        per = getattr(sp, "period", None)
        rg = resolve_goal(goal, d, float(tol), lambda n, q: check_point(n, q, sp), per)
        g0, region = rg.point, rg.region
        if rg.kind == GOAL_POINT:
            rg = None
        elif rg.kind == GOAL_BALL and getattr(sp, "kind", None) in codes.CAR_KINDS:
            raise InputError(
                "a car space takes a goal configuration, a Box or a Predicate goal; a "
                "goal_tolerance or Disc goal has no single meaning under its curve metric"
            )
        elif not pl.family.goal_regions:
            raise InputError(
                f"planner {pl.name}: family {pl.family.name} reaches the goal point only; "
                "goal tolerances and regions need a one-tree family (goal_regions)"
            )
    if any(getattr(sp, "wrap", ())):  # wrapped axes: into [lo, hi), as every node is kept
        s0, g0 = sp.canonical(s0), sp.canonical(g0)
    return _Query(s0, g0, region, rg)


class RunArgs(NamedTuple):
    """Everything one compiled run is given, by name, in the entries' argument order
    (``_kernels/records.ENTRY_ARGS``): the world, the query, the schedule, the parameters, the
    random state, the trees, the counters, the trace and the goal region. `keep` and
    `errors` stay in Python: a one-item list holding the callbacks the call needs alive
    (emptied once it returns), and where they report. A tuple, so that packing a run is
    one C call and its entry's arguments one slice (`args`)."""

    kind: int
    blocked: np.ndarray
    wf: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    check: int
    kaddr: int
    start: np.ndarray
    goal: np.ndarray
    sched_i: np.ndarray
    sched_f: np.ndarray
    sfp: np.ndarray
    sip: np.ndarray
    sdata: np.ndarray
    fp: np.ndarray
    ip: np.ndarray
    rng: np.ndarray
    nodes: np.ndarray
    parents: np.ndarray
    nodes2: np.ndarray
    parents2: np.ndarray
    counts: np.ndarray
    flags: np.ndarray
    trace_t: np.ndarray
    trace_k: np.ndarray
    trace_c: np.ndarray
    buf_rows: int
    region: np.ndarray
    keep: list
    errors: list

    def args(self) -> tuple:
        """The entry's arguments, in order (every field but `keep` and `errors`)."""
        return self[:_N_ARGS]

    def stand_in(self) -> RunArgs:
        """The same types on a zero-iteration budget and two-row trees: what compiles (or
        loads) the entry before the timed call, without touching this run's arrays."""
        ip = self.ip.copy()
        ip[L_MAX_ITER] = 0
        ip[L_RESUME] = 0  # the two-row stand-ins hold no previous tree
        two = {f: np.empty_like(getattr(self, f)[:2]) for f in _TREES}
        trace = {f: getattr(self, f)[:0].copy() for f in _TRACE}
        return self._replace(
            ip=ip,
            rng=self.rng.copy(),
            counts=np.zeros_like(self.counts),
            flags=np.zeros_like(self.flags),
            **two,
            **trace,
        )


_ARG_NAMES = RunArgs._fields[:-2]
_N_ARGS = len(_ARG_NAMES)
_I_IP, _I_TRACE = _ARG_NAMES.index("ip"), _ARG_NAMES.index("trace_t")
_TREES = ("nodes", "parents", "nodes2", "parents2")
_TRACE = ("trace_t", "trace_k", "trace_c")
_new_run = tuple.__new__


def pack_run(
    sp: Space,
    b: _Bound,
    query: _Query,
    seed: int,
    resume: PlanResult | None,
    control: RunControl | None,
    record_targets: bool,
) -> RunArgs:
    """The one packer: a run's arrays from the space (its `pack_world`), the planner's
    packed schedule and parameters (`_Bound`), the query, the seed (or the resumed run)
    and the budgets. `plan()` and the warm-up use it. Without a `control`, the flags
    and the counters are one zeroed buffer (`_result` reads both at once). The time
    budget counts from here (``ip[L_T0]``)."""
    t0 = _clock_ns()
    if control is None:
        flags, counts = _flags_counts()
    else:
        flags = control.flags
        flags[0] = flags[F_PROGRESS] = 0
        counts = np.zeros(codes.N_COUNTS, dtype=np.int64)
    errors: list[BaseException] = []
    w = sp.pack_world(flags, errors, **b.world_kw)
    prep = b.prep
    d = len(query.start)
    n0 = 0 if resume is None else len(resume.nodes)
    cap = b.cap + n0
    nodes, parents, nodes2, parents2 = _trees(cap, d, b.two)
    trace_t, trace_k, trace_c = _dummies(d)[2:]
    ip = prep.ip.copy()  # the entry writes this run's loop and move addresses into it
    ip[L_T0] = t0
    rg = query.resolved
    if rg is not None:
        ip[L_GOAL_KIND] = rg.kind
        ip[L_GOAL_FN] = rg.fn
        if rg.kind in (GOAL_BOX, GOAL_FN):
            ip[L_GOAL_SCAN] = scan_address()
    if n0:
        ip[L_RESUME] = n0
        nodes[:n0] = resume.nodes
        parents[:n0] = resume.parents
    if record_targets:
        kmax = int(b.p["max_iterations"])
        trace_t = _scratch.zeros((kmax, d))
        trace_k = _scratch.zeros((kmax, 2), np.int64)
        trace_c = _scratch.zeros((kmax, 2), np.int64)
        ip[L_RECORD] = 1
    sched_i, sdata = prep.data_for(sp)
    if resume is None:
        rng, ip[L_SEED] = seed_words(seed)
    else:
        rng = resume.rng_state.copy()
    return _new_run(
        RunArgs,
        (
            w.kind,
            w.blocked,
            w.data,
            w.lo,
            w.hi,
            w.check,
            entry_address(w.kind),
            query.start,
            query.goal,
            sched_i,
            prep.sched_f,
            prep.sfp,
            prep.sip,
            sdata,
            prep.fp,
            ip,
            rng,
            nodes,
            parents,
            nodes2,
            parents2,
            counts,
            flags,
            trace_t,
            trace_k,
            trace_c,
            max(w.rows, prep.scratch) + 1,
            query.region,
            [w.keep],
            errors,
        ),
    )


_N_FC = N_FLAGS + codes.N_COUNTS  # a run's flags and counters, one buffer (`_flags_counts`)


def _call(b: _Bound, run: RunArgs) -> tuple[tuple, float]:
    """The family's compiled entry on `run` (compiled or loaded first, untimed), timed
    alone; an exception of a compiled callee stops the run and is raised here, once."""
    if not b.warm:  # once per space and entry: its runs have one type
        # a grid's array type is in the signature; car worlds have moves of their own
        b.car = run.kind in codes.CAR_KINDS
        key = (b.entry, run.blocked.flags.writeable, b.car)
        if key not in _warm:
            b.entry(*run.stand_in().args())
            _warm.add(key)
            run.ip[L_T0] = _clock_ns()  # the budget starts after the compile (or load)
        b.warm = True
    try:
        return _timed(b, run[:_N_ARGS], run.flags, run.errors)
    finally:
        run.keep.clear()  # the Python callbacks live exactly as long as the compiled call


def _timed(b: _Bound, args: tuple, flags: np.ndarray, errors: list) -> tuple[tuple, float]:
    """The entry on `args`, timed alone: (what it returns, seconds). A compiled callee's
    exception reported into `errors` (`run_inputs.RAISED`) is raised here, once."""
    _RAISED.run = (flags, errors)
    try:
        t0 = time.perf_counter()
        res = b.entry(*args)
        elapsed = time.perf_counter() - t0
    finally:
        _RAISED.run = None
    if errors:
        err = errors[0]
        if hasattr(err, "add_note"):
            err.add_note(
                f"ncrrt: raised inside the compiled loop of planner {b.pl.name}; the run "
                f"stopped at iteration {int(res[0][O_ITERATIONS])} (status crash)"
            )
        raise err
    return res, elapsed


def _result(
    sp: Space,
    b: _Bound,
    query: _Query,
    seed: int,
    run: RunArgs,
    res: tuple,
    elapsed: float,
    approximate: bool,
    record_targets: bool,
) -> PlanResult:
    """The `PlanResult` of a finished run: the status, the trees and the path copied out,
    the counters by name, the family's extras and the trace."""
    pl, fam = b.pl, b.family
    start, goal = query.start, query.goal
    out, path, length, n, n2 = res[:5]
    status, iterations, stop, goal_node = _OUTS(out.tolist())
    fc = run.flags.base
    if fc is not None and fc is run.counts.base:  # one buffer (`pack_run`): one read
        fc = fc.tolist()
        flag, counts = fc[0], fc[N_FLAGS:]
    else:
        flag, counts = run.flags[0], run.counts.tolist()
    if status < 0:
        raise InputError(
            f"planner {pl.name}: family {fam.name}'s loop did not call loop_end "
            "(it reports the status, the iterations and the goal node)"
        )
    if flag == F_BAD_OUTCOME:
        names = [s.name for _, s in b.prep.pairs if s.entry is None] or [pl.name]
        raise InputError(
            f"planner {pl.name}: sampler {', '.join(names)} returned an outcome it does not "
            "declare (0..n-1 for its n outcomes, FALLBACK + i, or EXHAUSTED)"
        )
    success = status == codes.EXACT_SOLUTION
    if b.car and len(path):  # the curves' arc length, not the chords'
        length = sp.path_length(path)
    if b.two:
        if success and query.resolved is not None:
            path = query.resolved.cut(path)  # a joined path ends where it enters the region
            length = path_length(path, sp) if len(path) > 1 else 0.0
        nodes2, parents2 = _tree(run.nodes2, run.parents2, n2)
    else:  # a one-tree run: no second tree (read-only empties, shared)
        nodes2, parents2 = b.no_tree
    nodes, parents = _tree(run.nodes, run.parents, n)
    extras: dict[str, Any] = {}
    if fam.anytime:  # the family's trace of best costs: (time s, iteration, cost)
        extras["progress"] = res[5]
    if record_targets:
        extras.update(_trace(b.prep, run, iterations))
    if query.kept:  # the query is shared with later calls: the result has its own
        start, goal = start.copy(), goal.copy()
    result = _planned(
        success,
        _STATUS[status],
        path,
        float(length),
        iterations,
        nodes,
        parents,
        nodes2,
        parents2,
        elapsed,
        counts,
        seed,
        pl.name,
        dict(b.p),
        start,
        goal,
        None if success else _STOPS[stop],
        sp,
        goal_node,
        run.rng,
        query.resolved,
        extras,
    )
    if approximate and status == codes.TIMEOUT and n > 0:
        result = _approximate(result)
    return result


_OUTS = operator.itemgetter(O_STATUS, O_ITERATIONS, O_STOP, O_GOAL_NODE)


def _tree(nodes: np.ndarray, parents: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """A result's tree: the first `n` rows of the run's own arrays (no later call writes
    them), as views when that keeps little unused (at most _SPARE bytes, or under half,
    or in `_scratch` mappings, whose unwritten pages hold no memory), else copies, so a
    result never holds much more memory than its tree. (A copy of a large tree costs
    the caller its new pages' first touches: 1.4 ms of a 0.5 s rrt-star run's.)"""
    cap = len(parents)
    if (
        2 * n >= cap
        or (cap - n) * (nodes.shape[1] + 1) <= _SPARE_WORDS
        or (_scratch.lazy(nodes) and _scratch.lazy(parents))
    ):
        return nodes[:n], parents[:n]
    return nodes[:n].copy(), parents[:n].copy()


_SPARE_WORDS = 4096  # 32 KB


def _no_tree(d: int) -> tuple[np.ndarray, np.ndarray]:
    """The empty second tree of a one-tree run's result: read-only, shared per dimension."""
    got = _NO_TREE.get(d)
    if got is None:
        got = (np.empty((0, d)), np.empty(0, dtype=np.int64))
        for a in got:
            a.setflags(write=False)
        got = _NO_TREE.setdefault(d, got)
    return got


_NO_TREE: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def _trace(prep: _Prepared, run: RunArgs, iterations: int) -> dict[str, np.ndarray]:
    """The per-iteration trace of a ``record_targets`` run, by name (`PlanResult`)."""
    names = [[*s.outcomes] for _, s in prep.pairs]
    kinds = run.trace_k[:iterations]
    return {
        "targets": run.trace_t[:iterations].copy(),
        "target_kinds": np.array([names[a][b] for a, b in kinds.tolist()], dtype=object),
        "target_slots": kinds[:, 0].copy(),
        "cluster": run.trace_c[:iterations].copy(),
    }


def _approximate(result: PlanResult) -> PlanResult:
    """A failed run reported as its approximate solution: the path to the tree node
    nearest the goal, status "approximate" (success stays False)."""
    path = result.approx_path
    length = path_length(path, result.space) if len(path) > 1 else 0.0
    return dataclasses.replace(
        result, status=codes.Status.APPROXIMATE_SOLUTION, path=path, length=length
    )


def _simplified(result: PlanResult, simplify: bool | dict) -> PlanResult:
    """`result` with its path simplified beside it (``plan(simplify=...)``)."""
    from .simplify import simplify as _simplify

    opts = simplify if isinstance(simplify, dict) else {}
    t1 = time.perf_counter()
    path = _simplify(result.path, result.space, **opts)
    return dataclasses.replace(
        result,
        simplification_time=time.perf_counter() - t1,
        simplified_path=path,
        simplified_length=path_length(path, result.space),
    )


def _check_resume(prev: Any, pl: Planner, sp: Space, s0: np.ndarray) -> None:
    if not isinstance(prev, PlanResult):
        raise InputError(f"resume takes a PlanResult, got {type(prev).__name__}")
    if not pl.family.resumable:
        from .families import families

        can = sorted(n for n, f in families().items() if f.resumable)
        raise InputError(
            f"planner {pl.name}: family {pl.family.name} cannot resume a tree "
            f"(families that can: {', '.join(can)})"
        )
    if get_planner(prev.planner).family is not pl.family:
        raise InputError(
            f"resume: the previous result was planned by {prev.planner} (family "
            f"{get_planner(prev.planner).family.name}), not family {pl.family.name}"
        )
    if prev.space is not sp:
        raise InputError("resume: plan on the same space object as the previous result")
    if not np.array_equal(prev.start, s0):
        raise InputError("resume: the start differs from the previous result's")
    if prev.rng_state is None or len(prev.nodes) == 0:
        raise InputError("resume: the previous result holds no tree")
