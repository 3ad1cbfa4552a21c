"""`ncrrt._config.compiling`: the cyclic collector paused while numba compiles, and
restored as it was (nested blocks, a user's own gc.disable, an exception, threads)."""

from __future__ import annotations

import gc
import threading

import pytest

from ncrrt._config import compiling


@pytest.fixture(autouse=True)
def _gc_as_it_was():
    was = gc.isenabled()
    yield
    if was:
        gc.enable()
    else:  # pragma: no cover - the suite runs with the collector on
        gc.disable()


def test_paused_inside_and_restored_after_nested_blocks():
    gc.enable()
    with compiling:
        assert not gc.isenabled()
        with compiling:
            assert not gc.isenabled()
        assert not gc.isenabled()  # the outer block still compiles
    assert gc.isenabled()


def test_a_collector_the_user_disabled_stays_disabled():
    gc.disable()
    with compiling:
        assert not gc.isenabled()
    assert not gc.isenabled()


def test_restored_when_the_compile_raises():
    gc.enable()
    with pytest.raises(ValueError), compiling:
        raise ValueError("a typing error")
    assert gc.isenabled()


def test_threads_share_one_count():
    gc.enable()
    inside = threading.Event()
    leave = threading.Event()

    def other():
        with compiling:
            inside.set()
            leave.wait(10)

    t = threading.Thread(target=other)
    t.start()
    assert inside.wait(10)
    with compiling:
        pass
    assert not gc.isenabled()  # the other thread's compile is still running
    leave.set()
    t.join(10)
    assert gc.isenabled()


def test_a_move_compiles_inside_a_block(monkeypatch):
    """The compiles a first plan reaches (a move's cfunc here) run with the collector
    paused, and it is back on after."""
    from numba import types
    from numba.core.ccallback import CFunc

    from ncrrt._config import CFUNC
    from ncrrt._kernels.link import stable_cfunc

    seen = []
    plain = CFunc.compile

    def spy(self):
        seen.append(gc.isenabled())
        return plain(self)

    monkeypatch.setattr(CFunc, "compile", spy)
    gc.enable()

    @stable_cfunc(types.int64(types.int64), "test_compile_gc|probe", {**CFUNC, "cache": False})
    def probe(x):
        return x + 2

    assert seen == [False]
    assert gc.isenabled()
    assert probe.ctypes(40) == 42
