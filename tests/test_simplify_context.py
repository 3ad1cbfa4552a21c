"""The simplifier's world: the context `simplify._context` lays out in Python is the one
`make_world` builds in compiled code, and the grid's own entry answers and counts as
the runs' motion check does."""

import ctypes
import importlib

import numpy as np
import pytest

import ncrrt
from ncrrt import codes
from ncrrt._kernels.collision import grid_motion_field
from ncrrt._kernels.world import CTX_DATA, CTX_VALUE, CTX_WORLD, N_FLAGS, OP_MOTION, World
from ncrrt.protocol import WorldPack

simplify_mod = importlib.import_module("ncrrt.simplify")  # (ncrrt.simplify: the function)

#: World fields derived from others (`wf`'s words) or the context itself
DERIVED = {"org", "inv", "res", "period", "wctx"}


@pytest.mark.parametrize("d, rows", [(2, 1), (3, 7)])
def test_the_context_is_the_one_make_world_builds(d, rows):
    lo = np.arange(d, dtype=np.float64)
    hi = lo + 2
    wf = np.array([1.0, 2.0, 0.5, 0.25, d] + [6.0] * d + [7.0, 8.0])
    blocked = np.zeros((3, 5), np.uint8)
    blocked.flags.writeable = False  # read-only as a space packs it
    counts = np.zeros(codes.N_COUNTS, np.int64)
    flags = np.zeros(N_FLAGS, np.int64)
    pack = WorldPack(4, blocked, wf, lo, hi, 11, rows)
    ctx, arrays = simplify_mod._context(pack, 13, counts, flags)
    w = simplify_mod._world(4, blocked, wf, lo, hi, 11, 13, rows + 1, counts, flags)
    assert {f for _, f, _ in CTX_WORLD} == set(World._fields) - DERIVED
    for slot, field, what in CTX_WORLD:
        theirs, mine = getattr(w, field), arrays[field]
        if what == CTX_VALUE:
            assert ctx[slot] == theirs == mine, field
        elif what != CTX_DATA:
            assert ctx[slot] == theirs.shape[what], field
        elif field in ("blocked", "wf", "lo", "hi", "counts", "flags"):  # the caller's
            assert ctx[slot] == mine.ctypes.data == theirs.ctypes.data, field
        else:  # scratch: made alike, each its own
            assert ctx[slot] == mine.ctypes.data != theirs.ctypes.data, field
            assert (mine.dtype, mine.shape) == (theirs.dtype, theirs.shape), field
            if field not in ("buf", "vecs", "pool"):  # the uninitialised ones
                assert np.array_equal(mine, theirs), field


def test_the_grid_entry_answers_and_counts_as_the_runs_check():
    """Motions of every length, some short enough for the clearance field's certificate:
    the same answers and counters as the runs' check (the field, then the walk)."""
    rng = np.random.default_rng(3)
    blocked = rng.random((30, 40)) < 0.04
    m = ncrrt.GridMap(blocked)
    counts = np.zeros(codes.N_COUNTS, np.int64)
    flags = np.zeros(N_FLAGS, np.int64)
    pack = m.pack_world(flags, [], step=0.0, span=1.0)
    assert pack.kind == codes.WORLD_GRID and len(pack.data) > 6  # with its clearance field
    addr = simplify_mod._entry_address(pack.kind)
    ctx, keep = simplify_mod._context(pack, addr, counts, flags)
    entry = ctypes.CFUNCTYPE(
        ctypes.c_int64, ctypes.c_void_p, ctypes.c_int64, ctypes.c_void_p, ctypes.c_void_p
    )(addr)
    mine = np.zeros(codes.N_COUNTS, np.int64)
    walked = np.zeros(codes.N_COUNTS, np.int64)
    org, inv = pack.data[:2], pack.data[2]
    a = rng.uniform(-1.0, 41.0, (400, 2))
    b = a + rng.normal(0.0, 1.0, (400, 1)) * rng.uniform(0.5, 20.0, (400, 2))
    answers = set()
    for p, q in zip(a, b, strict=True):
        got = entry(ctx.ctypes.data, OP_MOTION, p.ctypes.data, q.ctypes.data)
        want = grid_motion_field(pack.blocked, pack.data, org, inv, p[0], p[1], q[0], q[1], mine)
        grid_motion_field(pack.blocked, pack.data[:0], org, inv, p[0], p[1], q[0], q[1], walked)
        assert bool(got) == bool(want)
        answers.add(bool(got))
    assert answers == {True, False}
    assert np.array_equal(counts, mine) and counts[codes.C_CELLS_CHECKED] > 0
    assert mine[codes.C_CELLS_CHECKED] < walked[codes.C_CELLS_CHECKED]  # certified ones
    del keep
