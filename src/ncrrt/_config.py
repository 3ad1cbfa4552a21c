"""Compiler options for every kernel, kept in one place."""

from __future__ import annotations

# cache=True writes compiled machine code next to the module (or to NUMBA_CACHE_DIR), so
# a second process loads it instead of recompiling. error_model="numpy" lets float
# division by zero give inf instead of raising, as the loop expects.
JIT = {"cache": True, "nogil": True, "error_model": "numpy", "boundscheck": False}

# Kernels that allocate nothing are compiled without numba's reference counting: every
# array variable otherwise costs an atomic increment and decrement per use (measured: over
# half the loop's time before this).
JIT_NORC = {**JIT, "_nrt": False}

# Small functions on the hot path are also inlined at numba IR level.
JIT_INLINE = {**JIT_NORC, "inline": "always"}

# Code compiled for a user's own family or sampler (a closure over it): not cacheable.
JIT_UNCACHED = {**JIT, "cache": False}

# Sampler entry points (numba cfuncs): a built-in's is cached on disk, a user's is not.
CFUNC = {"cache": True, "error_model": "numpy", "boundscheck": False}
CFUNC_UNCACHED = {**CFUNC, "cache": False}

# Kernels called only from other compiled code (never from Python) skip the CPython and
# C wrappers numba would otherwise generate for each: less code to compile at a cold start.
JIT_INNER = {**JIT_NORC, "no_cpython_wrapper": True, "no_cfunc_wrapper": True}

# Leaf helpers of scalars and small arrays: compiled once each and left to LLVM to inline
# (numba IR inlining copies the callee's IR at every call site, a large share of compile).
JIT_LEAF = {**JIT_NORC}


def _cache_dirs(src_dir: str) -> list[str]:
    """Where numba may keep the disk cache of the kernels in `src_dir`: beside the
    sources (__pycache__), under NUMBA_CACHE_DIR, or in the user's cache folder, as
    numba's own cache locators choose."""
    import os

    dirs = [os.path.join(src_dir, "__pycache__")]
    try:
        from numba.core import config
        from numba.core.caching import _CacheLocator
        from numba.misc.appdirs import AppDirs

        sub = _CacheLocator.get_suitable_cache_subpath(os.path.join(src_dir, "x.py"))
        if config.CACHE_DIR:
            dirs.append(os.path.join(os.path.abspath(config.CACHE_DIR), sub))
        dirs.append(os.path.join(AppDirs(appname="numba", appauthor=False).user_cache_dir, sub))
    except Exception:  # pragma: no cover - another numba layout: the in-tree cache only
        pass
    return dirs


def fresh_cache(root: str | None = None) -> None:
    """Drop the package's cached machine code when any of its sources changed.

    Numba's disk cache notices a change to a function's own file only, not to a kernel
    it calls in another module (a struct gains a field, a callee changes): the stale
    code would run, or crash. So a stamp of every source file (path, size, mtime) is
    kept beside each cache folder, and a folder whose stamp differs loses its .nbi/.nbc
    files (upgrades and edits alike). A folder without a stamp (numba made it after the
    last check, during a first run) keeps the files written since the newest source
    changed and loses older ones. Only sources that use numba count. Folders we cannot
    write are left alone. `root`: the package folder (this one by default).
    """
    import hashlib
    import os

    root = root or os.path.dirname(os.path.abspath(__file__))
    h = hashlib.sha1()
    newest = 0  # mtime (ns) of the newest numba source
    src_dirs = []
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if d != "__pycache__")
        src_dirs.append(dirpath)
        for f in sorted(filenames):
            path = os.path.join(dirpath, f)
            if f.endswith(".py"):
                with open(path, "rb") as fh:
                    if b"numba" not in fh.read():
                        continue
                st = os.stat(path)
                newest = max(newest, st.st_mtime_ns)
                h.update(f"{path}:{st.st_size}:{st.st_mtime_ns};".encode())
    stamp = h.hexdigest()
    for src in src_dirs:
        for cache in _cache_dirs(src):
            mark = os.path.join(cache, "ncrrt-sources.stamp")
            if not os.path.isdir(cache):
                continue
            try:
                with open(mark) as fh:
                    old = fh.read()
            except OSError:
                old = None
            if old == stamp:
                continue
            try:
                for f in os.listdir(cache):
                    if f.endswith((".nbi", ".nbc")):
                        path = os.path.join(cache, f)
                        if old is None and os.stat(path).st_mtime_ns >= newest:
                            continue  # compiled from the current sources
                        os.remove(path)
                with open(mark, "w") as fh:
                    fh.write(stamp)
            except OSError:
                continue


fresh_cache()
