"""The schedule: which sampler gives each iteration's target.

A schedule is a table of slots, tried in order. A slot's rule says when it is used:
``RULE_EVERY`` on iterations with ``k % every == 0``, ``RULE_PROB`` with probability p (one
uniform draw, made only when p > 0), ``RULE_ALWAYS`` otherwise; the last slot is always
``RULE_ALWAYS`` and is the fallback of every other slot. Each slot names its sampler by
entry address and holds its parameters and data as offsets into three flat arrays.
"""

from __future__ import annotations

from .._config import JIT_INNER, JIT_MOVE_WORK
from .._jit import njit
from ..codes import EXHAUSTED, FALLBACK
from .callee import call_sampler
from .rng import _next_double
from .world import (
    X_DATA,
    X_FP,
    X_IP,
    X_K,
    X_N,
    X_NDATA,
    X_NEAR_GOAL,
    X_NFP,
    X_NIP,
    X_NODES,
)

RULE_EVERY = 0
RULE_PROB = 1
RULE_ALWAYS = 2
# columns of the slot table (int64[S, N_SLOT])
S_RULE = 0
S_EVERY = 1
S_ADDR = 2
S_FP = 3
S_NFP = 4
S_IP = 5
S_NIP = 6
S_DATA = 7
S_NDATA = 8
N_SLOT = 9


@njit(**JIT_INNER)
def call_slot(ctx, sched_i, sfp, sip, sdata, slot):
    """Run slot `slot`'s sampler on context `ctx` (its parameters set first)."""
    ctx[X_FP] = sfp.ctypes.data + 8 * sched_i[slot, S_FP]
    ctx[X_NFP] = sched_i[slot, S_NFP]
    ctx[X_IP] = sip.ctypes.data + 8 * sched_i[slot, S_IP]
    ctx[X_NIP] = sched_i[slot, S_NIP]
    ctx[X_DATA] = sdata.ctypes.data + 8 * sched_i[slot, S_DATA]
    ctx[X_NDATA] = sched_i[slot, S_NDATA]
    return call_sampler(sched_i[slot, S_ADDR], ctx.ctypes.data)


@njit(**JIT_MOVE_WORK)
def schedule_draw(run, tree, k):
    """`run.draw_target`'s work (in the frame's move, compiled once per run type).

    Draw iteration `k`'s target into ``run.target`` for growing `tree`; returns (slot,
    outcome): the slot that chose the target and the outcome its sampler reported (a
    fallback is reported by the slot that fell back); (slot, EXHAUSTED) when a sampler
    found no free point and the run must stop. ``run.info`` gets what the sampler kept
    for the trace.
    """
    ctx = run.ctx
    sched_i = run.sched_i
    ctx[X_K] = k
    ctx[X_NODES] = tree.nodes.ctypes.data
    ctx[X_N] = tree.meta[0]
    ctx[X_NEAR_GOAL] = tree.meta[1]
    run.info[0] = -1
    run.info[1] = -1
    last = sched_i.shape[0] - 1
    for slot in range(last + 1):
        rule = sched_i[slot, S_RULE]
        if rule == RULE_EVERY:
            e = sched_i[slot, S_EVERY]
            take = e > 0 and k % e == 0
        elif rule == RULE_PROB:
            p = run.sched_f[slot]
            take = p > 0.0 and _next_double(run.rng) < p
        else:
            take = True
        if not take:
            continue
        o = call_slot(ctx, sched_i, run.sfp, run.sip, run.sdata, slot)
        if o >= FALLBACK:
            if slot == last:
                return slot, EXHAUSTED
            f = call_slot(ctx, sched_i, run.sfp, run.sip, run.sdata, last)
            if f < 0 or f >= FALLBACK:
                return last, EXHAUSTED
            return slot, o - FALLBACK
        return slot, o
    return last, EXHAUSTED  # pragma: no cover - the last slot always takes
