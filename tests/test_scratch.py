"""A run's large arrays on ordinary pages (`ncrrt._scratch`): numpy would ask for
transparent huge pages on them, which stalled time-budgeted runs on first touches."""

import re
from pathlib import Path

import numpy as np
import pytest

from ncrrt import _scratch

SMAPS = Path("/proc/self/smaps")


def _vmflags(a: np.ndarray) -> set[str]:
    """The VmFlags of the mapping holding `a`'s middle byte (Linux; numpy madvises the
    whole 2 MiB pages of an array, so its first bytes may lie in a mapping of their own)."""
    at = a.ctypes.data + a.nbytes // 2
    flags: set[str] = set()
    inside = False
    for line in SMAPS.read_text().splitlines():
        m = re.match(r"^([0-9a-f]+)-([0-9a-f]+) ", line)
        if m:
            inside = int(m[1], 16) <= at < int(m[2], 16)
        elif inside and line.startswith("VmFlags:"):
            flags = set(line.split()[1:])
    return flags


@pytest.mark.parametrize("shape", [7, (3, 2), (_scratch.HUGE // 8,), (1 << 18, 3)])
@pytest.mark.parametrize("dtype", [np.float64, np.int64])
def test_arrays_have_their_shape_and_type_and_zeros_are_zero(shape, dtype):
    a = _scratch.empty(shape, dtype)
    z = _scratch.zeros(shape, dtype)
    want = (shape,) if isinstance(shape, int) else shape
    for x in (a, z):
        assert x.shape == want and x.dtype == dtype
        assert x.flags.c_contiguous and x.flags.writeable and x.flags.aligned
    assert not z.any()
    a[...] = 3
    assert (a == 3).all()


def _perms(a: np.ndarray) -> str:
    """The permissions of the mapping holding `a`'s middle byte ('rw-p': private)."""
    at = a.ctypes.data + a.nbytes // 2
    for line in SMAPS.read_text().splitlines():
        m = re.match(r"^([0-9a-f]+)-([0-9a-f]+) (\S+) ", line)
        if m and int(m[1], 16) <= at < int(m[2], 16):
            return m[3]
    raise AssertionError("no mapping holds the array")


@pytest.mark.skipif(not SMAPS.exists(), reason="needs Linux's /proc/self/smaps")
def test_large_arrays_are_private_memory():
    # mmap's default is a shared mapping: a forked child (a bench worker) would write
    # into the parent's pages, and unmapping costs about 3x a private one's
    big = _scratch.empty((1 << 20, 2))
    big[len(big) // 2] = 1.0
    assert _perms(big) == "rw-p"
    assert _scratch.lazy(big) and _scratch.lazy(big[10:20]) and not _scratch.lazy(np.empty(9))


def test_a_large_runs_tree_is_a_view_of_its_lazy_arrays():
    # a result's tree of a run sized for 10**6 nodes is a view, not a copy: the pages of
    # the rows never written hold no memory, and a copy would cost its pages' first touches
    import ncrrt

    p = ncrrt.Problem.from_scenario("scenario1")
    r = ncrrt.plan(p, planner="rrt-basic", seed=1, max_iterations=10**6, max_time=0.05)
    assert len(r.nodes) < 5 * 10**5
    assert _scratch.lazy(r.nodes) and _scratch.lazy(r.parents)
    small = ncrrt.plan(p, planner="rrt-basic", seed=1, max_iterations=5000)  # not lazy
    assert small.nodes.base is None or len(small.nodes) * 2 >= 5000


@pytest.mark.skipif(not SMAPS.exists(), reason="needs Linux's /proc/self/smaps")
def test_large_arrays_do_not_ask_for_huge_pages():
    big = _scratch.empty((1 << 20, 2))  # 16 MiB
    big[len(big) // 2] = 1.0
    assert "hg" not in _vmflags(big)  # no MADV_HUGEPAGE on its mapping
    plain = np.empty((1 << 20, 2))  # numpy's own madvises (where its switch is on)
    plain[len(plain) // 2] = 1.0
    if "hg" not in _vmflags(plain):
        pytest.skip("numpy does not ask for huge pages here: nothing to compare")


def test_a_time_budgeted_run_with_a_large_tree_plans():
    import ncrrt

    p = ncrrt.Problem.from_scenario("scenario2")
    for planner in ("rrt-basic", "rrt-connect", "rrt-star"):  # one tree, two, RRT*'s scratch
        r = ncrrt.plan(p, planner=planner, seed=1, max_iterations=10**6, max_time=0.2)
        assert r.nodes.shape[1] == 2 and np.isfinite(r.nodes).all() and len(r.nodes) > 1
        assert r.success or r.stop_reason == "time"
