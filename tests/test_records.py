"""A run's records as the Python packer lays them out (`_kernels/records.py`): numba's own
layout of the record types, owned arrays apart from each other inside one aligned block,
and the same shapes and first values as the compiled builders (`make_world`,
`nn_alloc`) give the records they build outside a run."""

import itertools

import numpy as np
import pytest
from numba import njit
from numba.core.registry import cpu_target

import ncrrt
from ncrrt._kernels import nn, records
from ncrrt._kernels.link import word_offsets
from ncrrt._kernels.run import N_OUT, O_GOAL_NODE, O_JOIN, O_STATUS, RUN_FIELDS, RUN_T
from ncrrt._kernels.tree import TREE_T
from ncrrt._kernels.world import N_FLAGS, WORLD_T, world_from_ctx
from ncrrt.simplify import _world as make_world

SIZES = [(2, 3, 1, 9), (2, 1502, 1502, 129), (3, 40, 1, 200), (7, 1001, 1001, 17)]


@pytest.mark.parametrize("ty", [RUN_T, WORLD_T, TREE_T], ids=["Run", "World", "Tree"])
def test_the_word_layout_is_numbas_own(ty):
    ctx = cpu_target.target_context
    _, words = word_offsets(ty)
    assert 8 * words == ctx.get_abi_sizeof(ctx.get_data_type(ty))


def _owned(lay: records.Layout) -> dict:
    """(field path) -> (byte offset in the aligned block, shape, strides, itemsize)."""
    got = {}
    for path, (o, ty) in RUN_FIELDS.items():
        if o + 4 in set(lay.rel.tolist()):
            nd = ty.ndim
            w = lay.words
            got[path] = (
                int(w[o + 4]),
                tuple(w[o + 5 : o + 5 + nd]),
                tuple(w[o + 5 + nd : o + 5 + 2 * nd]),
                int(w[o + 3]),
            )
    return got


@pytest.mark.parametrize("size", SIZES)
def test_owned_arrays_lie_apart_inside_the_aligned_block(size):
    lay = records.layout(*size)
    spans = []
    rows = {("new",), ("src",)}  # rows of the (3, d) block that starts at ("target",)
    for path, (off, shape, strides, item) in _owned(lay).items():
        assert strides == tuple(item * int(np.prod(shape[k + 1 :])) for k in range(len(shape)))
        if path in rows or path == ("ctx",):  # ctx: the world's context, under two names
            continue
        assert off % 64 == 0, path  # every array on its own cache line
        n = int(np.prod(shape)) * item
        spans.append((off, 3 * n if path == ("target",) else n))
    ends = sorted(spans)
    for (a, n), (b, _) in itertools.pairwise(ends):
        assert a + n <= b, (a, n, b)  # no two arrays overlap
    assert ends[-1][0] + ends[-1][1] <= 8 * (lay.blk_words - 8)  # room left to align
    assert lay.path_rows == size[1] + size[2]


@pytest.mark.parametrize("size", SIZES)
def test_the_world_starts_as_make_world_builds_it(size):
    d, _, _, buf_rows = size
    lay = records.layout(*size)
    owned = _owned(lay)
    lo = np.zeros(d)
    wf = np.array([0.0, 0.0, 1.0, 0.5, 0.0])
    grid = np.zeros((2, 2), np.uint8)
    grid.flags.writeable = False  # read-only as a plan packs it: the World type compiled
    w = make_world(
        0,
        grid,
        wf,
        lo,
        lo + 1,
        0,
        0,
        buf_rows,
        np.zeros(18, np.int64),
        np.zeros(4, np.int64),
    )
    blk = np.zeros(lay.blk_words, dtype=np.int64)
    for row in lay.fills:
        blk[row[0] : row[0] + row[1]] = row[2]
    raw = blk.view(np.uint8)
    for field in (
        "buf",
        "okbuf",
        "vecs",
        "sub",
        "pool",
        "poolok",
        "pmeta",
        "spec",
        "specok",
        "ahead",
    ):
        a = getattr(w, field)
        off, shape, _, item = owned[("world", field)]
        assert shape == a.shape and item == a.itemsize, field
        if field not in ("buf", "vecs", "pool"):  # the uninitialised ones
            mine = raw[off : off + a.nbytes].view(a.dtype).reshape(a.shape)
            assert np.array_equal(mine, a), field
    assert owned[("world", "wctx")][0] == owned[("ctx",)][0]  # one context, two names


@pytest.mark.parametrize("size", SIZES)
def test_the_trees_start_as_nn_alloc_builds_their_index(size):
    d, cap, cap2, _ = size
    lay = records.layout(*size)
    owned = _owned(lay)
    blk = np.zeros(lay.blk_words, dtype=np.int64)
    for row in lay.fills:
        blk[row[0] : row[0] + row[1]] = row[2]
    for tree, c in (("tree", cap), ("tree2", cap2)):
        index = nn.nn_alloc(c, d)
        for field, a in zip(("nn_i", "nn_f", "leaf_i", "leaf_p", "nn_meta"), index, strict=True):
            _off, shape, _, _ = owned[(tree, field)]
            assert shape == a.shape, (tree, field)
        nn_i = blk[owned[(tree, "nn_i")][0] // 8 :][:4]
        assert nn_i[nn.NN_AX] == -1 and nn_i[nn.NN_LEAF] == 0 and nn_i[nn.NN_COUNT] == 0
        assert blk[owned[(tree, "leaf_i")][0] // 8] == 0
        meta = blk[owned[(tree, "nn_meta")][0] // 8 :][:4]
        assert meta.tolist() == index[4].tolist()
        assert (
            owned[(tree, "val")][1] == (c,)
            and owned[(tree, "stack")][1][0] == index[0].shape[0] + 1
        )
    out = blk[lay.out_at :][:N_OUT]
    assert out[O_STATUS] == -1 and out[O_GOAL_NODE] == -1 and out[O_JOIN] == -1


def test_a_plan_reads_nothing_of_a_previous_runs_block():
    """Two runs of one size get fresh blocks: a run laid out after a bigger one with
    the same layout grows the same tree (nothing left over is read)."""
    m = ncrrt.demo_map()
    a = ncrrt.plan(m, (60, 250), (440, 250), planner="rrt-connect", seed=4)
    ncrrt.plan(m, (60, 250), (440, 250), planner="rrt-connect", seed=5)
    b = ncrrt.plan(m, (60, 250), (440, 250), planner="rrt-connect", seed=4)
    assert np.array_equal(a.nodes, b.nodes) and np.array_equal(a.nodes2, b.nodes2)
    assert a.counts == b.counts and np.array_equal(a.path, b.path)


@njit
def _from_ctx(c):
    return world_from_ctx(c)


def _where(a) -> tuple:
    return a.__array_interface__["data"][0], a.shape, a.strides, a.dtype


@pytest.mark.parametrize("d", [2, 3])
def test_a_world_read_back_from_its_context_is_the_world(d):
    """`world_from_ctx` reads the context `CTX_WORLD` describes by hand: every field of
    the World it rebuilds is the one `make_world` built (the same memory, shape, strides
    and type for an array; the same value for a scalar), with wrapped axes and a kind's data
    after the periods."""
    lo = np.arange(d, dtype=np.float64)
    wf = np.array([1.0, 2.0, 0.5, 0.25, d] + [6.0] * d + [7.0, 8.0])
    blocked = np.zeros((3, 5), np.uint8)
    blocked.flags.writeable = False  # read-only as a plan packs it: the World type compiled
    w = make_world(
        4, blocked, wf, lo, lo + 2, 11, 13, 9, np.zeros(18, np.int64), np.zeros(N_FLAGS, np.int64)
    )
    back = _from_ctx(w.wctx)
    assert back._fields == w._fields
    for field in w._fields:
        a, b = getattr(w, field), getattr(back, field)
        if isinstance(a, np.ndarray):
            assert _where(b) == _where(a), field  # the same memory: the same values
        else:
            assert a == b, field
    assert back.period.tolist() == [6.0] * d and back.blocked.shape == (3, 5)
