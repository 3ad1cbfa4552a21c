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
