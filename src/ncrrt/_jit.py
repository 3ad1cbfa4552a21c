"""`njit` for ncrrt's own kernels: numba's, typing a call from compiled code by its
arguments' types alone.

numba types a call from one compiled function to another with the arguments' literal
types where they are constants (``Literal[int](0)``, ``Literal[bool](True)``), so a
kernel called once with ``0`` and once with a variable, or with ``True`` at one call site
and ``False`` at another, is compiled, cached and loaded once per literal. ncrrt's
kernels never need a literal argument (none uses ``numba.literally``; a constant that
reaches a callee is folded by LLVM once the callee is inlined), so their dispatcher
drops the literal part of every argument type before compiling: one specialization per
argument type. Users' kernels keep numba's own `numba.njit`.
"""

from __future__ import annotations

from numba.core import types
from numba.core.registry import CPUDispatcher


class KernelDispatcher(CPUDispatcher):
    """numba's CPU dispatcher, compiling a call from compiled code for the arguments'
    non-literal types. Its disk cache is opened on the first compile or load, not when
    the module is imported: numba's cache set-up (the folder, the source's stamp) for
    every kernel cost about a fifth of a second of each ``import ncrrt``, most of it for
    kernels the process never runs."""

    _cache_pending = False

    def enable_caching(self):
        self._cache_pending = True

    def compile(self, sig):
        if self._cache_pending:
            self._cache_pending = False
            super().enable_caching()
        return super().compile(sig)

    def get_call_template(self, args, kws):
        args = tuple(types.unliteral(a) for a in args)
        kws = {k: types.unliteral(v) for k, v in kws.items()}
        return super().get_call_template(args, kws)


class InnerDispatcher(KernelDispatcher):
    """A kernel compiled without numba's CPython wrapper (only compiled code calls it): a
    call from Python is refused with a clear error, where numba would jump into code that
    is not there and crash the interpreter."""

    def __call__(self, *args, **kws):
        raise TypeError(
            f"{self.py_func.__module__}.{self.py_func.__qualname__} is a compiled helper "
            "without a Python entry: call it from a compiled (numba.njit) function"
        )


def njit(fn=None, *, cache: bool = False, **options):
    """``numba.njit(fn, cache=..., **options)`` for a kernel of ncrrt's, with a
    `KernelDispatcher`."""

    def wrap(func):
        cls = InnerDispatcher if options.get("no_cpython_wrapper") else KernelDispatcher
        disp = cls(py_func=func, locals={}, targetoptions={**options, "nopython": True})
        if cache:
            disp.enable_caching()
        return disp

    return wrap if fn is None else wrap(fn)
