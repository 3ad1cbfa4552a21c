"""Compiled code: numba's disk cache is dropped when a kernel source changes (numba
notices only a function's own file: `ncrrt._config.fresh_cache`), and every world kind
shares one compiled family entry."""

import os

from ncrrt._config import fresh_cache


def _edit(src, text):
    """Rewrite `src` as an edit would, its mtime a second later (coarse file clocks)."""
    src.write_text(text)
    st = os.stat(src)
    os.utime(src, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))


def test_a_changed_source_drops_the_cached_code(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "__pycache__").mkdir(parents=True)
    src = pkg / "k.py"
    src.write_text("import numba\n")
    (pkg / "plain.py").write_text("x = 1\n")  # no numba: does not count
    cached = pkg / "__pycache__" / "k.f-1.py311.nbi"
    cached.write_text("stale")
    st = os.stat(src)
    os.utime(cached, ns=(st.st_atime_ns, st.st_mtime_ns - 10**9))  # older than the source
    fresh_cache(str(pkg))  # no stamp yet: a file older than the sources may be stale
    assert not cached.exists()
    cached.write_text("fresh")
    fresh_cache(str(pkg))
    assert cached.exists()  # nothing changed: the cache stays
    (pkg / "plain.py").write_text("x = 2\n")
    fresh_cache(str(pkg))
    assert cached.exists()
    _edit(src, "import numba  # edited\n")
    fresh_cache(str(pkg))
    assert not cached.exists()


def test_a_kernel_written_with_ncrrts_njit_counts_too(tmp_path):
    """Most kernel modules use ncrrt's own `njit` and never name numba: an edit to one
    must still drop what its callers compiled (seen: a k-d index layout changed in nn.py,
    and rrt-star's cached loop kept reading the old one)."""
    pkg = tmp_path / "pkg"
    (pkg / "__pycache__").mkdir(parents=True)
    (pkg / "k.py").write_text("import numba\n")
    src = pkg / "leaf.py"
    src.write_text("from ._jit import njit\n")
    cached = pkg / "__pycache__" / "k.f-1.py311.nbi"
    cached.write_text("compiled")
    fresh_cache(str(pkg))
    cached.write_text("compiled")
    fresh_cache(str(pkg))
    assert cached.exists()
    _edit(src, "from ._jit import njit  # edited\n")
    fresh_cache(str(pkg))
    assert not cached.exists()


def test_a_cache_folder_made_during_a_first_run_is_kept(tmp_path):
    # The first run's import finds no cache folder (so writes no stamp); numba then makes
    # the folder and compiles into it. The second run must load that code, not drop it.
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    src = pkg / "k.py"
    src.write_text("import numba\n")
    fresh_cache(str(pkg))  # first run: no __pycache__ yet
    (pkg / "__pycache__").mkdir()
    cached = pkg / "__pycache__" / "k.f-1.py311.nbi"
    cached.write_text("compiled by the first run")
    st = os.stat(src)
    os.utime(cached, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    fresh_cache(str(pkg))  # second run
    assert cached.exists()
    assert (pkg / "__pycache__" / "ncrrt-sources.stamp").exists()
    fresh_cache(str(pkg))
    assert cached.exists()


def test_a_second_process_loads_the_first_ones_code(tmp_path):
    """End to end, in fresh processes sharing an empty NUMBA_CACHE_DIR (its folder does
    not exist when the first one imports): the second process compiles nothing, by
    numba's own counters. A small package stands in for ncrrt (same guard)."""
    import subprocess
    import sys

    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text(
        "import os\nfrom ncrrt._config import fresh_cache\n"
        "fresh_cache(os.path.dirname(os.path.abspath(__file__)))\n"
    )
    (pkg / "k.py").write_text(
        "from numba import njit\n\n@njit(cache=True)\ndef f(x):\n    return x + 1\n"
    )
    code = (
        "import pkg.k\npkg.k.f(1)\n"
        "s = pkg.k.f.stats\nprint(sum(s.cache_misses.values()), sum(s.cache_hits.values()))\n"
    )
    env = {
        **os.environ,
        "NUMBA_CACHE_DIR": str(tmp_path / "cache"),
        "PYTHONPATH": os.pathsep.join([str(tmp_path), *sys.path]),
    }
    runs = []
    for _ in range(3):
        out = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300
        )
        assert out.returncode == 0, out.stderr
        runs.append(tuple(int(v) for v in out.stdout.split()[-2:]))
    assert runs == [(1, 0), (0, 1), (0, 1)]


def test_every_world_kind_shares_one_compiled_entry():
    """A grid, an arm, a footprint and a validity function pass the family's entry the
    same argument types (a read-only grid), so it compiles once, before the timer: a
    second signature would compile inside a timed run (seen: 36 s stored for a bench
    trial)."""
    import numpy as np

    import ncrrt
    from ncrrt._kernels.run import entry_kernel as shared
    from ncrrt.scenario import load_scenario

    entry = ncrrt.get_planner("rrt-connect").family.compiled_entry()
    for name in ("arm-slot-2", "piano-door", "scenario1"):
        sc = load_scenario(name)
        ncrrt.plan(sc.map, sc.start, sc.goal, planner="rrt-connect", seed=1, max_iterations=50)
    box = ncrrt.BoxSpace([0, 0], [1, 1], lambda p: np.ones(len(p), bool))
    ncrrt.plan(box, (0.1, 0.1), (0.9, 0.9), planner="rrt-connect", seed=1, step=0.1)
    assert len(shared.signatures) == 1, shared.signatures
    # one record type: every move was compiled for it (an arm's wrapped axes add a move)
    from ncrrt._kernels.link import MOVES
    from ncrrt._kernels.run import RUN_T

    assert {key[1] for key in MOVES._made} == {RUN_T}, entry._by_key


def test_a_grid_plan_toward_a_point_compiles_no_region_or_batch_code():
    """In a fresh process: ncrrt on a grid with a point goal never asks for the goal scan
    (box and predicate goals) or the batch cluster test (Python validity functions);
    a box goal and a Python function do."""
    import subprocess
    import sys

    code = (
        "import numpy as np, ncrrt\n"
        "from ncrrt._kernels import goal_scan\n"
        "from ncrrt.samplers import narrow_cluster as nc\n"
        "m = ncrrt.demo_map()\n"
        "ncrrt.plan(m, (60, 250), (440, 250), planner='ncrrt', seed=0)\n"
        "print(len(goal_scan._COMPILED), len(nc._AHEAD))\n"
        "box = ncrrt.goals.Box((400, 200), (480, 300))\n"
        "ncrrt.plan(m, (60, 250), box, planner='ncrrt', seed=0)\n"
        "sp = ncrrt.BoxSpace([0, 0], [1, 1], lambda p: np.ones(len(np.atleast_2d(p)), bool))\n"
        "ncrrt.plan(sp, (0.1, 0.1), (0.9, 0.9), planner='ncrrt', seed=0, step=0.1, radius=0.1)\n"
        "print(len(goal_scan._COMPILED), len(nc._AHEAD))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["0", "0", "1", "1"]
