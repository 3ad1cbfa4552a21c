"""Numba's disk cache is dropped when a kernel source changes (it notices only a
function's own file): `ncrrt._config.fresh_cache`."""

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
