"""Compiler options for every kernel, and where their compiled code is kept.

The compiled code of ncrrt's kernels goes to one folder per user and numba version:
``NCRRT_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/ncrrt`` (``~/.cache/ncrrt``). Its
sub-folders follow the package's own layout, not the path it is installed at, and numba
stamps sources by their content, so a second virtual environment, a clean clone or CI on
the same machine with the same version loads what the first compiled. ``NUMBA_CACHE_DIR``
set by the user takes precedence (numba's own rule). Where no folder can be written,
the kernels are compiled in memory for each process, and ncrrt says so once.
"""

from __future__ import annotations

import gc
import os
import threading
import warnings

# cache=True writes compiled machine code next to the module (or to NUMBA_CACHE_DIR), so
# a second process loads it instead of recompiling. error_model="numpy" lets float
# division by zero give inf instead of raising, as the loop expects.
JIT = {"cache": True, "nogil": True, "error_model": "numpy", "boundscheck": False}

# Kernels that allocate nothing are compiled without numba's reference counting: every
# array variable otherwise costs an atomic increment and decrement per use, which
# dominated the loop's time. Nor with numba's C wrapper: nothing takes a kernel's C
# address (the moves and entries that need one are cfuncs), and each wrapper was
# compiled for nothing (10-20 ms a kernel).
JIT_NORC = {**JIT, "_nrt": False, "no_cfunc_wrapper": True}

# Inlined at numba IR level: a function that must run in its caller's frame (`bind`), or
# that builds arrays from addresses (which a function without reference counting may
# not return).
JIT_IR_INLINE = {**JIT_NORC, "inline": "always"}
# Helpers of the run's records (a World, a Tree, the Run: the moves' wrappers, what a
# family's loop calls): compiled once each, without wrappers, and linked into the loops
# and moves that call them, where LLVM inlines them. numba IR inlining (as before)
# typed and lowered each helper again in every loop that called it: every further family
# compiled the frame's helpers anew (all built-ins, one process: about 65 -> 56 CPU-s).
# LLVM did not inline them on its own (a profile of demo plans found point_free, psteer,
# motion_free, _tree_add, ... as separate calls, about 15% of the loop's samples), so they
# carry `alwaysinline` (numba's forceinline): inlined at LLVM level, typed once.
JIT_RECORD = {
    **JIT_NORC,
    "no_cpython_wrapper": True,
    "no_cfunc_wrapper": True,
    "forceinline": True,
}

# The work of one move, called from that move's cfunc alone: inlined into it at numba IR
# level (one copy either way; a separate function would cost its own compile).
JIT_MOVE_WORK = JIT_IR_INLINE

# Functions that allocate (the run's records), inlined into the entry that calls them.
JIT_INLINE_NRT = {**JIT, "no_cfunc_wrapper": True}
# Allocating functions that return records built outside a run (make_world, make_tree:
# simplify's and the tests'): no CPython wrapper; only compiled code calls them.
JIT_RECORD_NRT = {**JIT, "no_cpython_wrapper": True, "no_cfunc_wrapper": True}

# Code compiled for a user's own family or sampler (a closure over it): not cacheable.
JIT_UNCACHED = {**JIT, "cache": False}

# Sampler entry points (numba cfuncs): a built-in's is cached on disk, a user's is not.
CFUNC = {"cache": True, "error_model": "numpy", "boundscheck": False}
CFUNC_UNCACHED = {**CFUNC, "cache": False}

# Moves (`ncrrt._kernels.link`): cfuncs compiled once per run type, cached on disk, run
# without reference counting like the loops that call them.
CFUNC_MOVE = {**CFUNC, "_nrt": False}

# Kernels called only from other compiled code (never from Python) skip the CPython and
# C wrappers numba would otherwise generate for each: less code to compile at a cold start.
JIT_INNER = {**JIT_NORC, "no_cpython_wrapper": True, "no_cfunc_wrapper": True}

# Kernels Python may call (an entry; a scalar helper that tests and Python callers use
# too): the CPython wrapper, no C one, no reference counting; compiled code calls them
# directly (LLVM inlines the small ones where it pays).
JIT_PY = {**JIT_NORC, "no_cfunc_wrapper": True}

# Leaf helpers of scalars and small arrays: compiled once each and left to LLVM to inline
# (numba IR inlining copies the callee's IR at every call site, a large share of compile).
JIT_LEAF = {**JIT_NORC}


class GcPause:
    """Python's cyclic garbage collector paused while numba compiles (``with compiling:``
    around a compile that a first plan reaches, `compiling` this class's one instance),
    and restored as it was once the outermost such block ends (threads share one count).

    numba's front end allocates millions of objects while it types and lowers, and the
    collector scans every tracked object of the older generations each time they fill
    (numba's registries, types and the compiled units kept): about 0.85 of a first plan's
    9 CPU-s went to collections (`gc.callbacks`), which free almost nothing while a
    compile runs. The garbage of one compile is collected by the first collection after
    it (a first plan peaks about 50 MB higher).

    The blocks are also where a stop signal must not raise (`ncrrt.cli._signals`): numba
    runs Python callbacks from LLVM's C code as it compiles or loads, and C drops an
    exception raised in one, leaving a half-made library (its next use fails, or the
    process crashes as it exits). So the main thread's own depth is kept too (`busy`),
    and a function given to `at_end` while it is inside runs as its outermost block
    ends (the command line's stopper raises the held KeyboardInterrupt there)."""

    __slots__ = ()
    _lock = threading.Lock()
    _depth = 0
    _was_enabled = False
    _main_depth = 0  # the main thread's blocks (signals are handled there only)
    _at_end = None

    def __enter__(self) -> None:
        cls = type(self)
        with cls._lock:
            # the main thread's count first and last: a stop signal handled in between
            # is held (`busy`), so none raises with the counts half changed
            if threading.current_thread() is threading.main_thread():
                cls._main_depth += 1
            if cls._depth == 0:
                cls._was_enabled = gc.isenabled()
                gc.disable()
            cls._depth += 1

    def __exit__(self, *exc) -> None:
        cls = type(self)
        then = None
        with cls._lock:
            cls._depth -= 1
            if cls._depth == 0 and cls._was_enabled:
                gc.enable()
            if threading.current_thread() is threading.main_thread():
                cls._main_depth -= 1
                if cls._main_depth == 0:
                    then, cls._at_end = cls._at_end, None
        if then is not None:
            then()  # may raise (a held KeyboardInterrupt): the block's work is whole

    def busy(self) -> bool:
        """Whether the main thread is inside a block."""
        return type(self)._main_depth > 0

    def at_end(self, fn) -> None:
        """Call `fn` once the main thread's outermost block ends (None: forget it). Only
        for the main thread, while it is inside a block (`busy`)."""
        type(self)._at_end = fn


compiling = GcPause()


class CacheWarning(UserWarning):
    """No folder for ncrrt's compiled code could be written: kernels are compiled again
    in every process."""


PKG_ROOT = os.path.dirname(os.path.abspath(__file__))


def cache_root() -> str | None:
    """The folder ncrrt keeps its compiled code in (per user; `NCRRT_CACHE_DIR`), or None
    when the user set NUMBA_CACHE_DIR, which then holds it as numba decides."""
    env = os.environ.get("NCRRT_CACHE_DIR")
    if env:
        return os.path.abspath(os.path.expanduser(env))
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "ncrrt")


def _versioned_root() -> str | None:
    root = cache_root()
    if root is None:
        return None
    import numba

    return os.path.join(root, f"numba-{numba.__version__}")


def _install_locator() -> bool:
    """Put ncrrt's cache locator first in numba's list, and tell whether any locator can
    write the kernels' cache (else caching is turned off here, and a warning says so)."""
    from numba.core import caching

    root = _versioned_root()

    class PackageLocator(caching._SourceFileBackedLocatorMixin, caching._CacheLocator):
        """The kernels of this package under `root`, in sub-folders by their path
        inside the package."""

        def __init__(self, py_func, py_file):
            self._py_file = py_file
            self._lineno = py_func.__code__.co_firstlineno
            rel = os.path.relpath(os.path.dirname(os.path.abspath(py_file)), PKG_ROOT)
            self._cache_path = os.path.join(root, "ncrrt", rel)

        def get_cache_path(self):
            return self._cache_path

        @classmethod
        def from_function(cls, py_func, py_file):
            if root is None or not os.path.abspath(py_file).startswith(PKG_ROOT + os.sep):
                return None
            return super().from_function(py_func, py_file)

    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl
    classes = impl._locator_classes
    if not any(getattr(c, "__name__", "") == "PackageLocator" for c in classes):
        classes.insert(0, PackageLocator)

    def probe():
        pass

    for cls in classes:
        try:
            if cls.from_function(probe, __file__) is not None:
                return True
        except Exception:  # pragma: no cover - a locator of another numba
            continue
    return False


CACHE_WRITABLE = _install_locator()
if not CACHE_WRITABLE:
    for _name, _opts in list(globals().items()):  # every option set above
        if _name.startswith(("JIT", "CFUNC")) and isinstance(_opts, dict):
            _opts["cache"] = False
    warnings.warn(
        f"ncrrt: no folder for compiled code can be written (tried {cache_root()!s}, the "
        "package folder and numba's user cache): the kernels are compiled again in every "
        "process. Set NCRRT_CACHE_DIR to a writable folder to keep them.",
        CacheWarning,
        stacklevel=2,
    )


def _cache_dirs(src_dir: str, pkg_root: str) -> list[str]:
    """Where numba may keep the disk cache of the kernels in `src_dir`: ncrrt's own
    folder (`cache_root`), beside the sources (__pycache__), under NUMBA_CACHE_DIR, or in
    numba's user cache folder, as the locators choose."""
    dirs = []
    root = _versioned_root()
    if root is not None and pkg_root == PKG_ROOT:
        dirs.append(os.path.join(root, "ncrrt", os.path.relpath(src_dir, pkg_root)))
    dirs.append(os.path.join(src_dir, "__pycache__"))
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


# What a source that holds or calls compiled code mentions: numba itself, or ncrrt's own
# `njit` (`_jit.py`) and `stable_cfunc` (many kernel modules never name numba).
_COMPILED_MARKS = (b"numba", b"njit", b"cfunc")


def fresh_cache(root: str | None = None) -> None:
    """Drop the package's cached machine code when any of its sources changed.

    Numba's disk cache notices a change to a function's own file only, not to a kernel
    it calls in another module (a struct gains a field, a callee changes): the stale
    code would run, or crash. So a stamp of every source file's content (its path inside
    the package and a hash of its bytes) is kept beside each cache folder, and a folder
    whose stamp differs loses its .nbi/.nbc files (upgrades and edits alike). The stamp
    does not depend on where the package is installed, so clones and environments with
    the same sources share the cache. A folder without a stamp (numba made it after the
    last check, during a first run) keeps the files written since the newest source
    changed and loses older ones. Only sources that use numba (or ncrrt's `njit`)
    count. Folders we cannot write are left alone. `root`: the package folder (this one by default).
    """
    import hashlib

    root = root or PKG_ROOT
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
                    data = fh.read()
                if not any(w in data for w in _COMPILED_MARKS):
                    continue
                newest = max(newest, os.stat(path).st_mtime_ns)
                rel = os.path.relpath(path, root)
                h.update(f"{rel}:{hashlib.sha1(data).hexdigest()};".encode())
    stamp = h.hexdigest()
    for src in src_dirs:
        for cache in _cache_dirs(src, root):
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
