"""ncrrt's njit (`ncrrt._jit`): compile flags compared as numba compares them, and
helpers without a CPython wrapper made machine code only when asked."""

from __future__ import annotations

import itertools
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numba.core import compiler
from numba.core.registry import cpu_target

import ncrrt
from ncrrt._jit import _Flags, _HelperCacheImpl, _HelperLibrary, njit

SRC = str(Path(ncrrt.__file__).resolve().parents[1])

_OPTIONS = [
    {},
    {"nopython": True, "_nrt": False},
    {"nopython": True, "_nrt": True},  # explicitly the default
    {"nopython": True, "no_cfunc_wrapper": True, "forceinline": True},
    {"nopython": True, "fastmath": True},
    {"nopython": True, "fastmath": {"nnan"}},
    {"nopython": True, "fastmath": {"nnan"}, "boundscheck": False},
]


def _numba_flags(opts):
    flags = compiler.Flags()
    cpu_target.options.parse_as_flags(flags, opts)
    return flags


def test_flags_compare_and_hash_as_numba_does():
    pairs = 0
    for a, b in itertools.product(_OPTIONS, repeat=2):
        fa, fb = _numba_flags(a), _numba_flags(b)
        ours_a, ours_b = _Flags(fa), _Flags(fb)
        expected = fa == fb
        assert (ours_a == ours_b) is expected, (a, b)
        assert (ours_a == fb) is expected and (fa == ours_b) is expected, (a, b)
        if expected:
            assert hash(ours_a) == hash(ours_b) == hash(fa) == hash(fb), (a, b)
        pairs += expected
    assert pairs > len(_OPTIONS)  # some pairs equal with different options set
    # an option set to its default on one side only: still equal
    plain = _Flags(_numba_flags({"nopython": True}))
    explicit = _Flags(_numba_flags({"nopython": True}))
    explicit.dbg_optnone = False
    assert plain._values != explicit._values and plain == explicit
    explicit.dbg_optnone = True
    assert plain != explicit


@njit(no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def _twice(x):
    return 2.0 * x


@njit(_nrt=False)
def _caller(a):
    s = 0.0
    for i in range(a.shape[0]):
        s += _twice(a[i])
    return s


def _helper_library():
    (cres,) = _twice.overloads.values()
    return cres, cres.library


def test_helper_library_emitted_only_when_asked():
    assert _caller(np.arange(4.0)) == 12.0
    cres, lib = _helper_library()
    assert isinstance(lib, _HelperLibrary)
    assert not lib._emitted and lib._compiled_object is None  # its caller linked its IR
    assert lib.get_pointer_to_function("not a function here") == 0
    assert not lib._emitted
    # a cached helper is its bitcode, loaded back without machine code
    impl = _HelperCacheImpl(_twice.py_func)
    back = impl.rebuild(cpu_target.target_context, impl.reduce(cres))
    assert isinstance(back.library, _HelperLibrary) and not back.library._emitted
    assert "fmul" in back.library.get_llvm_str()
    # an address asked of a function it defines: emitted then
    addr = back.library.get_pointer_to_function(cres.fndesc.mangled_name)
    assert addr != 0 and back.library._emitted


def test_helper_refuses_python_calls():
    with pytest.raises(TypeError, match="without a Python entry"):
        _twice(1.0)


_PLAIN = """
import numpy as np
import ncrrt
from ncrrt import _jit
assert not _jit.SEAMS
@_jit.njit(no_cpython_wrapper=True, no_cfunc_wrapper=True, _nrt=False)
def twice(x):
    return 2.0 * x
@_jit.njit(_nrt=False)
def caller(a):
    s = 0.0
    for i in range(a.shape[0]):
        s += twice(a[i])
    return s
assert caller(np.arange(4.0)) == 12.0
(cres,) = twice.overloads.values()
assert type(cres.library) is not _jit._HelperLibrary
r = ncrrt.plan(ncrrt.GridMap(np.zeros((40, 40), bool)), (3.0, 3.0), (36.0, 30.0),
               planner="rrt-basic", seed=5)
print(r.iterations, len(r.nodes), float(r.nodes.sum()))
"""


def test_numbas_own_classes_where_the_seams_do_not_apply(tmp_path):
    # NCRRT_NUMBA_SEAMS=0 stands for a numba series the seams were not written for
    # (`_jit.SEAMS`): ncrrt then compiles with numba's classes, on this session's
    # cache (helpers stored as bitcode load into numba's own libraries), same trees
    env = {**os.environ, "NCRRT_NUMBA_SEAMS": "0", "PYTHONPATH": SRC}
    out = subprocess.run(
        [sys.executable, "-c", _PLAIN], env=env, capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr[-3000:]
    r = ncrrt.plan(
        ncrrt.GridMap(np.zeros((40, 40), bool)),
        (3.0, 3.0),
        (36.0, 30.0),
        planner="rrt-basic",
        seed=5,
    )
    assert out.stdout.split() == [str(r.iterations), str(len(r.nodes)), str(float(r.nodes.sum()))]
