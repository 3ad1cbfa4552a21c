"""A run's records laid out by Python, so that no compiled code allocates or builds them.

A run's `Run` (with its `World` and two `Tree`s) is a block of 8-byte words in the
layout numba gives the record type (`run.RUN_T`; `link.word_offsets`), and the arrays
the run owns (scratch rows, the k-d index, the sampler context, the link table, the
counters' buffers) are carved from one more block, 64-byte aligned. `Layout` computes
both once per size (dimension, tree capacities, scratch rows): the words of every
owned array (its byte offset in the block until the entry adds the block's address),
and what each array starts as (`fills`: zeros, the k-d index's root, the unset
status). `entry` is then one copy of the words, two allocations and one compiled call
(`run.entry_kernel`), which writes the arrays plan() passes, runs the family's loop and
the path. Compiled code reads the records through `link.Ref` as before; what it no
longer does is allocate them (numba typed and lowered every allocation, record and
reference count of them: about a fifth of a first plan's compile, 22.4 -> 17.4 CPU-s).
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass

import numpy as np

from .. import _scratch
from .._config import compiling
from .nn import NN_AX, NN_BUCKET, NN_COUNT, NN_LEAF, nn_sizes
from .run import N_OUT, O_PATH, RUN_FIELDS, RUN_WORDS, entry_kernel
from .world import X_LEN, world_scratch

#: the entry's arguments by name, in order (`core.RunArgs`' fields)
ENTRY_ARGS = tuple(inspect.signature(entry_kernel.py_func).parameters)[5:]
_NODES, _NODES2, _BUF_ROWS = (ENTRY_ARGS.index(n) for n in ("nodes", "nodes2", "buf_rows"))
_ALIGN = 8  # words: every owned array starts on its own 64-byte line


def _owned(d: int, cap: int, cap2: int, buf_rows: int) -> list:
    """Every array the run owns: (field paths sharing it, dtype, shape, fill), fill a
    value for every element, None for none (uninitialised, as the kernels expect), or a
    list of (element, value) set in an uninitialised array."""
    f8, i8 = np.float64, np.int64
    w = "world"
    arrays = [
        ([(w, name)], dt, shape, fill) for name, dt, shape, fill in world_scratch(d, buf_rows)
    ]
    # the world's context, the run's sampler context too, after pmeta (the order the
    # records have always had)
    arrays.insert(7, ([(w, "wctx"), ("ctx",)], i8, (X_LEN,), 0))
    for t, c in (("tree", cap), ("tree2", cap2)):
        n_nn, n_leaves = nn_sizes(c)
        root = [(NN_AX, -1), (NN_LEAF, 0), (NN_COUNT, 0)]
        arrays += [
            ([(t, "meta")], i8, (4,), 0),
            ([(t, "fmeta")], f8, (2,), 0),
            ([(t, "nn_i")], i8, (n_nn, 4), root),
            ([(t, "nn_f")], f8, (n_nn, 1 + 2 * d), None),
            ([(t, "leaf_i")], i8, (n_leaves, NN_BUCKET + 1), [(0, 0)]),
            ([(t, "leaf_p")], f8, (n_leaves, NN_BUCKET, d), None),
            ([(t, "nn_meta")], i8, (4,), [(0, 1), (1, 1), (2, 0), (3, 0)]),
            ([(t, "stack")], f8, (n_nn + 1, 2), None),
            ([(t, "val")], f8, (c,), None),
            ([(t, "hself")], i8, (3,), 0),
        ]
    out = [(O, -1 if O in (0, 2, 3) else 0) for O in range(N_OUT)]  # status unset
    arrays += [
        ([("target",), ("new",), ("src",)], f8, (3, d), None),  # one row each
        ([("info",)], i8, (2,), -1),
        ([("out",)], i8, (N_OUT,), out),
        ([("ts",)], i8, (4,), 0),
    ]
    return arrays


def _word(value, dtype) -> int:
    """The int64 word whose bytes are `value` in `dtype`, repeated to fill 8 bytes."""
    one = np.full(8 // np.dtype(dtype).itemsize, value, dtype=dtype)
    return int(one.view(np.int64)[0])


@dataclass(frozen=True)
class Layout:
    """The records of runs of one size: `words` (the Run's words, owned arrays at their
    byte offsets in the block), `rel` (the indices of those offsets), `fills` (rows of
    (word, count, value) in the block), `blk_words` (the block's size, with room to
    align it), `out_at` (where ``run.out`` starts in the aligned block) and
    `path_rows` (rows enough for a path through both trees)."""

    words: np.ndarray
    rel: np.ndarray
    fills: np.ndarray
    blk_words: int
    out_at: int
    path_rows: int


def layout(d: int, cap: int, cap2: int, buf_rows: int) -> Layout:
    """The `Layout` of a run of dimension `d`, trees of `cap` and `cap2` nodes and
    `buf_rows` scratch rows."""
    words = np.zeros(RUN_WORDS, dtype=np.int64)
    rel: list[int] = []
    fills: list[tuple[int, int, int]] = []
    at = 0  # words into the aligned block
    out_at = -1
    for paths, dtype, shape, fill in _owned(d, cap, cap2, buf_rows):
        item = np.dtype(dtype).itemsize
        strides = [item * int(np.prod(shape[k + 1 :], dtype=np.int64)) for k in range(len(shape))]
        n = int(np.prod(shape, dtype=np.int64))
        span = -(-n * item // 8)  # words
        for r, path in enumerate(paths):
            o, ty = RUN_FIELDS[path]
            row = 0 if ty.ndim == len(shape) else shape[-1] * item  # fields that are rows
            shp, st = (shape, strides) if row == 0 else ((shape[-1],), [item])
            nitems = int(np.prod(shp, dtype=np.int64))
            words[o : o + 5] = (0, 0, nitems, item, 8 * at + r * row)
            words[o + 5 : o + 5 + len(shp)] = shp
            words[o + 5 + len(shp) : o + 5 + 2 * len(shp)] = st
            rel.append(o + 4)
        if paths[0] == ("out",):
            out_at = at
        if isinstance(fill, list):  # elements of an uninitialised array
            if item != 8:  # pragma: no cover - only int64 arrays have these
                raise AssertionError(paths)
            fills += [(at + e, 1, int(v)) for e, v in fill]
        elif fill is not None:
            fills.append((at, span, _word(fill, dtype)))
        at += -(-span // _ALIGN) * _ALIGN
    return Layout(
        words=words,
        rel=np.array(rel, dtype=np.int64),
        fills=np.array(fills, dtype=np.int64).reshape(-1, 3),
        blk_words=at + _ALIGN,
        out_at=out_at,
        path_rows=cap + cap2,
    )


_LAYOUTS: dict[tuple, Layout] = {}


def entry(*args):
    """The entry of every family, called with the arguments `core.RunArgs` names: the
    records laid out (`layout`, kept per size), the compiled entry run on them
    (`run.entry_kernel`): (out, path, length, tree size, tree2 size)."""
    nodes = args[_NODES]
    d = nodes.shape[1]
    key = (d, nodes.shape[0], args[_NODES2].shape[0], args[_BUF_ROWS])
    lay = _LAYOUTS.get(key)
    if lay is None:
        if len(_LAYOUTS) >= 64:
            _LAYOUTS.clear()
        lay = _LAYOUTS[key] = layout(*key)
    words = lay.words.copy()
    new = _scratch.allocator(lay.blk_words)  # no huge pages for large runs
    blk = new(lay.blk_words, np.int64)
    path = new((lay.path_rows, d))  # smaller than the block
    if entry_kernel.overloads:
        length, shift, n, n2 = entry_kernel(words, blk, lay.rel, lay.fills, path, *args)
    else:  # the first call in this process compiles the entry (or loads it)
        with compiling:
            length, shift, n, n2 = entry_kernel(words, blk, lay.rel, lay.fills, path, *args)
    out = blk[shift + lay.out_at : shift + lay.out_at + N_OUT]
    return out, path[: out[O_PATH]].copy(), length, n, n2
