"""A run's large arrays, in memory of their own without transparent huge pages.

numpy asks the kernel for transparent huge pages on every array of 4 MiB and more
(``madvise(MADV_HUGEPAGE)``). A run's arrays are sized for its whole budget (a tree of
``max_iterations`` nodes, its index, the path, RRT*'s scratch) but a run under a time
budget often touches a small part of them; with huge pages each first touch zeroes (and
may first compact) 2 MiB at once. Measured on this project's 2-core VM, rrt-star under a
10 ms budget with ``max_iterations=10**6``: 2 of 8 processes stalled 3-18 ms before
their first iterations (0-3 iterations in the budget, up to 28 ms wall), and the others
ran about 30% fewer iterations than with ``max_iterations=10**4``; with these arrays the
same runs took 10.2-10.4 ms with the iterations of the small budget.

`empty` gives such arrays from a private anonymous ``mmap`` (ordinary pages, zero-filled
by the kernel as they are first touched, freed when the array is); smaller ones come
from numpy as before. Freeing costs per page written, after a run's deadline: a shared
mapping (mmap's default) cost about 3x a private one's to unmap here (20 MiB written:
17-20 ms against 6 ms), 0.3 ms of a 0.05 s rrt-star run's."""

from __future__ import annotations

import math
import mmap

import numpy as np

#: private anonymous memory, as malloc's (mmap's default, MAP_SHARED, is shared memory:
#: a forked child would write the parent's pages, and unmapping costs about 3x more)
_PRIVATE = mmap.MAP_PRIVATE | mmap.MAP_ANONYMOUS
#: numpy's threshold for huge pages (``alloc.c``): arrays of at least 4 MiB
HUGE = 1 << 22


def _items(shape: int | tuple[int, ...]) -> int:
    return shape if type(shape) is int else math.prod(shape)  # not np.prod: 1-3 us a call


def empty(shape: int | tuple[int, ...], dtype: type = np.float64) -> np.ndarray:
    """An array of `shape` and `dtype` to be written before it is read (zeroed when it
    is large: anonymous memory), on ordinary pages."""
    n = _items(shape)
    size = n * np.dtype(dtype).itemsize
    if size < HUGE:
        return np.empty(shape, dtype=dtype)
    return np.frombuffer(mmap.mmap(-1, size, flags=_PRIVATE), dtype=dtype, count=n).reshape(shape)


def zeros(shape: int | tuple[int, ...], dtype: type = np.float64) -> np.ndarray:
    """`empty`, zeroed: a large one is zero as anonymous memory is."""
    if _items(shape) * np.dtype(dtype).itemsize < HUGE:
        return np.zeros(shape, dtype=dtype)
    return empty(shape, dtype)


def lazy(a: np.ndarray) -> bool:
    """Whether `a` lies in a mapping of `empty`'s, where pages never written hold no
    memory (so a view of its first rows holds about what a copy of them would)."""
    while isinstance(a, np.ndarray):
        a = a.base
    if isinstance(a, memoryview):  # np.frombuffer's base
        a = a.obj
    return isinstance(a, mmap.mmap)


def allocator(items: int):
    """`np.empty` for arrays whose largest has `items` 8-byte elements below `HUGE`,
    else `empty`: chosen once for a run's arrays (the common small run then pays no
    size test per array)."""
    return np.empty if items * 8 < HUGE else empty
