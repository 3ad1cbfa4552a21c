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

`empty` gives such arrays from an anonymous ``mmap`` (ordinary pages, zero-filled by the
kernel as they are first touched, freed when the array is); smaller ones come from numpy
as before."""

from __future__ import annotations

import mmap

import numpy as np

#: numpy's threshold for huge pages (``alloc.c``): arrays of at least 4 MiB
HUGE = 1 << 22


def empty(shape: int | tuple[int, ...], dtype: type = np.float64) -> np.ndarray:
    """An array of `shape` and `dtype` to be written before it is read (zeroed when it
    is large: anonymous memory), on ordinary pages."""
    dt = np.dtype(dtype)
    n = int(np.prod(shape, dtype=np.int64))
    size = n * dt.itemsize
    if size < HUGE:
        return np.empty(shape, dtype=dt)
    buf = mmap.mmap(-1, size)
    return np.frombuffer(buf, dtype=dt, count=n).reshape(shape)


def zeros(shape: int | tuple[int, ...], dtype: type = np.float64) -> np.ndarray:
    """`empty`, zeroed: a large one is zero as anonymous memory is."""
    dt = np.dtype(dtype)
    if int(np.prod(shape, dtype=np.int64)) * dt.itemsize < HUGE:
        return np.zeros(shape, dtype=dt)
    return empty(shape, dt)
