"""Compiled code: numba's disk cache is dropped when a kernel source changes (numba
notices only a function's own file: `ncrrt._config.fresh_cache`), and every world kind
shares one compiled family entry."""

import os

from ncrrt._config import fresh_cache


def test_a_changed_source_drops_the_cached_code(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "__pycache__").mkdir(parents=True)
    src = pkg / "k.py"
    src.write_text("import numba\n")
    (pkg / "plain.py").write_text("x = 1\n")  # no numba: does not count
    cached = pkg / "__pycache__" / "k.f-1.py311.nbi"
    cached.write_text("stale")
    fresh_cache(str(pkg))  # no stamp yet: whatever is there may be stale
    assert not cached.exists()
    cached.write_text("fresh")
    fresh_cache(str(pkg))
    assert cached.exists()  # nothing changed: the cache stays
    (pkg / "plain.py").write_text("x = 2\n")
    fresh_cache(str(pkg))
    assert cached.exists()
    src.write_text("import numba  # edited\n")
    st = os.stat(src)
    os.utime(src, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))
    fresh_cache(str(pkg))
    assert not cached.exists()


def test_every_world_kind_shares_one_compiled_entry():
    """A grid, an arm, a footprint and a validity function pass the family's entry the
    same argument types (a read-only grid), so it compiles once, before the timer: a
    second signature would compile inside a timed run (seen: 36 s stored for a bench
    trial)."""
    import numpy as np

    import ncrrt
    from ncrrt.scenario import load_scenario

    entry = ncrrt.get_planner("rrt-connect").family.compiled_entry()
    for name in ("arm-slot-2", "piano-door", "scenario1"):
        sc = load_scenario(name)
        ncrrt.plan(sc.map, sc.start, sc.goal, planner="rrt-connect", seed=1, max_iterations=50)
    box = ncrrt.BoxSpace([0, 0], [1, 1], lambda p: np.ones(len(p), bool))
    ncrrt.plan(box, (0.1, 0.1), (0.9, 0.9), planner="rrt-connect", seed=1, step=0.1)
    assert len(entry.signatures) == 1, entry.signatures
