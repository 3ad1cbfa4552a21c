"""`plan`: one planning run, from a map or space to a `PlanResult`."""

from __future__ import annotations

import math
import os
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from . import _kernels as K
from .errors import InputError
from .maps import GridMap, load_map
from .planners import Planner, get_planner
from .result import PlanResult
from .spaces import BoxSpace

Space = GridMap | BoxSpace

_STATUS = {
    K.STATUS_SUCCESS: "success",
    K.STATUS_BUDGET: "iteration_budget",
    K.STATUS_SAMPLER_EXHAUSTED: "sampler_exhausted",
    K.STATUS_ABORTED: "aborted",
}
_warm = False


def as_space(space: Any) -> Space:
    """A `GridMap` or `BoxSpace` from a map, a space, an image path or a boolean array."""
    if isinstance(space, (GridMap, BoxSpace)):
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
    """The loop's four-word xoshiro256++ state for `seed` (via numpy's SeedSequence)."""
    st = np.random.SeedSequence(seed).generate_state(4, dtype=np.uint64)
    if not st.any():  # pragma: no cover - the all-zero state is the one invalid state
        st[0] = 1
    return st


def check_point(name: str, point: Sequence[float], space: Space) -> np.ndarray:
    """`point` as a float array, or an InputError naming `name` and what is wrong."""
    try:
        p = np.asarray(point, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a sequence of numbers, got {point!r}") from None
    if p.size != space.dim:
        raise InputError(f"{name} has {p.size} coordinates; the space has {space.dim}")
    shown = "(" + ", ".join(f"{v:g}" for v in p) + ")"
    if not np.all(np.isfinite(p)):
        raise InputError(f"{name} {shown} is not finite")
    if not space.contains(p):
        what = "map" if isinstance(space, GridMap) else "space"
        raise InputError(f"{name} {shown} is outside the {what} ({space.describe_bounds()})")
    if not space.is_free(p):
        if isinstance(space, GridMap):
            c, r = space.cell_of(p)
            raise InputError(f"{name} {shown} is in an obstacle (cell col {c}, row {r})")
        raise InputError(f"{name} {shown} is in an obstacle (the validity function says so)")
    return p


def plan(
    space: Any,
    start: Sequence[float],
    goal: Sequence[float],
    planner: str | Planner = "ncrrt",
    seed: int | None = 0,
    *,
    record_targets: bool = False,
    **params: Any,
) -> PlanResult:
    """Plan one path from `start` to `goal`.

    Parameters
    ----------
    space : a `GridMap`, a `BoxSpace`, an image path, or a 2-D boolean array
        (True = obstacle).
    start, goal : points of the space (x, y for maps, in pixels unless the map has a
        cell size).
    planner : a registered planner name (see `ncrrt.planners()`) or a `Planner`.
    seed : the run's seed; the same seed, parameters and space give an identical result
        in any process. None draws a fresh seed, stored in the result.
    record_targets : also return every iteration's target and its kind.
    **params : planner parameters (``step``, ``max_iterations``, ``goal_bias``, ``alpha``,
        ``radius``, ``sigma``, ``cluster_size``, ``narrow_attempts``, ...); see
        `ncrrt.PARAMETERS` for each one's meaning and symbol in the paper.
    """
    sp = as_space(space)
    pl = get_planner(planner)
    p = pl.resolve(params)
    s0 = check_point("start", start, sp)
    g0 = check_point("goal", goal, sp)
    seed = resolve_seed(seed)
    d = sp.dim

    fp = np.zeros(K.N_FPARAMS)
    ip = np.zeros(K.N_IPARAMS, dtype=np.int64)
    fp[K.F_STEP] = p["step"]
    fp[K.F_GOAL_BIAS] = p.get("goal_bias", 0.0)
    fp[K.F_RADIUS] = p.get("radius", 1.0)
    fp[K.F_SIGMA] = p.get("sigma", 0.0)
    fp[K.F_ZOOM_GOAL_PROB] = p.get("zoom_goal_prob", 0.0)
    ip[K.I_MAX_ITER] = p["max_iterations"]
    ip[K.I_ALPHA] = p.get("alpha", 0)
    ip[K.I_CLUSTER_SIZE] = p.get("cluster_size", 1)
    ip[K.I_NARROW_ATTEMPTS] = p.get("narrow_attempts", 1)
    ip[K.I_ZOOM_ATTEMPTS] = p.get("zoom_attempts", 1)
    ip[K.I_GOAL_KIND] = K.GOAL_ZOOM if pl.goal_draw == "zoom" else K.GOAL_POINT
    ip[K.I_RECORD] = 1 if record_targets else 0
    ip[K.I_EARLY_STOP] = 1 if p.get("early_stop", True) else 0

    narrow_cells = np.empty(0, dtype=np.int64)
    sampler = K.NO_SAMPLER
    if pl.special == "narrow":
        if p["narrow_test"] == "map":
            if not isinstance(sp, GridMap):
                raise InputError("narrow_test='map' needs a grid map; use 'cluster' for spaces")
            narrow_cells = sp.narrow_cells(p["radius"], p["sigma"])
            ip[K.I_SPECIAL] = K.SPECIAL_NARROW_MAP
        else:
            ip[K.I_SPECIAL] = K.SPECIAL_NARROW_CLUSTER
    elif pl.special is not None:
        ip[K.I_SPECIAL] = K.SPECIAL_CUSTOM
        sampler = pl.special.pointer()

    if isinstance(sp, GridMap):
        world = K.WORLD_GRID
        blocked = sp.blocked.view(np.uint8)
        org = sp.lo
        inv = 1.0 / sp.cell_size
        check = K.NO_CHECK
        fp[K.F_RESOLUTION] = sp.cell_size
    else:
        blocked = np.zeros((1, 1), dtype=np.uint8)
        org = np.zeros(2)
        inv = 1.0
        world, check = sp._check_pointer(ip)
        sp._errors.clear()
        res = p.get("resolution") or sp.resolution
        fp[K.F_RESOLUTION] = res

    kmax = int(ip[K.I_MAX_ITER])
    cap = kmax + 2
    nodes = np.empty((cap, d))
    parents = np.empty(cap, dtype=np.int64)
    counts = np.zeros(K.N_COUNTS, dtype=np.int64)
    nt = kmax if record_targets else 0
    trace_t = np.zeros((nt, d))
    trace_k = np.zeros(nt, dtype=np.int8)
    trace_c = np.zeros((nt, 2), dtype=np.int64)
    state = rng_state(seed)
    args = (world, blocked, org, inv, sp.lo, sp.hi, check, sampler, narrow_cells, s0, g0)

    _warm_up(args, fp, ip, nodes, parents, trace_t, trace_k, trace_c)
    t0 = time.perf_counter()
    n, iters, status, goal_node = K.grow(
        *args, fp, ip, state, nodes, parents, counts, trace_t, trace_k, trace_c
    )
    elapsed = time.perf_counter() - t0

    if status == K.STATUS_ABORTED and isinstance(sp, BoxSpace) and sp._errors:
        err = sp._errors[0]
        sp._errors.clear()
        raise err
    nodes = nodes[:n].copy()
    parents = parents[:n].copy()
    if goal_node >= 0:
        idx = []
        i = goal_node
        while i >= 0:
            idx.append(i)
            i = int(parents[i])
        path = nodes[idx[::-1]]
        length = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
    else:
        path = np.empty((0, d))
        length = math.nan
    result = PlanResult(
        success=status == K.STATUS_SUCCESS,
        status=_STATUS[status],
        path=path,
        length=length,
        iterations=int(iters),
        nodes=nodes,
        parents=parents,
        time_s=elapsed,
        counts={name: int(v) for name, v in zip(K.COUNT_NAMES, counts, strict=True)},
        seed=seed,
        planner=pl.name,
        params=p,
        start=s0,
        goal=g0,
    )
    if record_targets:
        result.targets = trace_t[:iters].copy()
        result.target_kinds = trace_k[:iters].copy()
        result.cluster = trace_c[:iters].copy()
    return result


def _warm_up(args, fp, ip, nodes, parents, trace_t, trace_k, trace_c) -> None:
    """Compile (or load from the disk cache) the loop before the timed call."""
    global _warm
    if _warm:
        return
    ip0 = ip.copy()
    ip0[K.I_MAX_ITER] = 0
    K.grow(
        *args,
        fp,
        ip0,
        rng_state(0),
        nodes,
        parents,
        np.zeros(K.N_COUNTS, np.int64),
        trace_t,
        trace_k,
        trace_c,
    )
    _warm = True
