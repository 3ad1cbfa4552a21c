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

from numba.core import compiler, types
from numba.core.cpu_options import FastMathOptions
from numba.core.registry import CPUDispatcher

_FLAG_HASHES: dict = {}  # `_Flags`' hashes, by their set options


class _Flags(compiler.Flags):
    """numba's compile flags, compared and hashed for the same answers in less time.

    numba keys the implementations of every ``@overload`` by the flags of the compile
    that types the call (`ConfigStack`), and each array access or operator is resolved
    through every overload template of its function (14 tries for an array's getitem).
    numba's hash of flags is the same for all of them, so a lookup compares the flags
    of every other compile that typed the same call, each comparison building a dict
    of every option (24 us; a hash 14 us): a first plan compared flags about 20,000
    times and hashed them 15,000 times. Here two flags are compared on the options set
    on either of them (the others are the defaults on both sides), and the hash, numba's,
    is kept per set of options."""

    __slots__ = ()

    def __eq__(self, other):
        if self is other:
            return True
        if type(other) is not _Flags:
            return super().__eq__(other)
        a = self._values
        b = other._values
        if a == b:
            return True
        return all(getattr(self, k) == getattr(other, k) for k in a.keys() | b.keys())

    def __hash__(self):
        try:
            key = tuple(
                (k, frozenset(v.flags) if isinstance(v, FastMathOptions) else v)
                for k, v in self._values.items()
            )
            return _FLAG_HASHES[key]
        except KeyError:
            h = _FLAG_HASHES[key] = super().__hash__()
            return h
        except TypeError:  # an option's value that cannot be hashed
            return super().__hash__()


def fast_flags(comp) -> None:
    """Compile with `_Flags`: `comp` is a numba dispatcher's or cfunc's ``_compiler``."""
    plain = comp._customize_flags
    comp._customize_flags = lambda flags: _Flags(plain(flags))


class KernelDispatcher(CPUDispatcher):
    """numba's CPU dispatcher, compiling a call from compiled code for the arguments'
    non-literal types. Its disk cache is opened on the first compile or load, not when
    the module is imported: numba's cache set-up (the folder, the source's stamp) for
    every kernel cost about a fifth of a second of each ``import ncrrt``, most of it for
    kernels the process never runs."""

    _cache_pending = False

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        fast_flags(self._compiler)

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


def cfunc(sig, *, cache: bool = False, **options):
    """``numba.cfunc(sig, cache=..., **options)`` for an entry of ncrrt's own (a
    sampler's, a space kind's), compiled with `_Flags`."""
    from numba.core import sigutils
    from numba.core.ccallback import CFunc

    def wrap(func):
        res = CFunc(func, sigutils.normalize_signature(sig), locals={}, options=options)
        fast_flags(res._compiler)
        if cache:
            res.enable_caching()
        res.compile()
        return res

    return wrap
