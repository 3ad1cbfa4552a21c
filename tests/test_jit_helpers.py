"""ncrrt's njit (`ncrrt._jit`): compile flags compared as numba compares them, and
helpers without a CPython wrapper made machine code only when asked."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from numba.core import compiler
from numba.core.registry import cpu_target

from ncrrt._jit import _Flags, _HelperCacheImpl, _HelperLibrary, njit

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
