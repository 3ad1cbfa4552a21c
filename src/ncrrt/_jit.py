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

Two of the seams below (`_Flags`, `_HelperLibrary`) lean on numba's internals, which
change between releases: they are used only on the numba series they were written and
tested against (`SEAMS`), else ncrrt compiles with numba's own classes, as fast as
numba makes it and with the same results. ``NCRRT_NUMBA_SEAMS=0`` switches them off.
"""

from __future__ import annotations

import os

import numba
from numba.core import caching, codegen, compiler, types
from numba.core.compiler_lock import global_compiler_lock
from numba.core.cpu_options import FastMathOptions
from numba.core.registry import CPUDispatcher

#: The numba series whose internals `_Flags` and `_HelperLibrary` were written for.
TESTED_NUMBA = (0, 68)


def _seams_apply() -> bool:
    if os.environ.get("NCRRT_NUMBA_SEAMS", "1") == "0":
        return False
    try:
        series = tuple(int(p) for p in numba.__version__.split(".")[:2])
    except ValueError:
        return False
    return series == TESTED_NUMBA and all(
        hasattr(c, a)
        for c, a in (
            (compiler.Flags, "_values"),
            (codegen.JITCodeLibrary, "_finalize_final_module"),
            (codegen.JITCodeLibrary, "_finalize_dynamic_globals"),
            (codegen.JITCodeLibrary, "_verify_declare_only_symbols"),
            (caching.FunctionCache, "_impl_class"),
        )
    )


#: Whether ncrrt's dispatchers use `_Flags` and `_HelperLibrary` (see the module docs).
SEAMS = _seams_apply()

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
    """Compile with `_Flags`: `comp` is a numba dispatcher's or cfunc's ``_compiler``
    (numba's own flags where the seams do not apply: `SEAMS`)."""
    if not SEAMS:
        return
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
        """numba's compile (or load from the disk cache), inside `_config.compiling`:
        the cyclic GC paused and a stop signal held to the block's end (a kernel Python
        calls first, as `ncrrt.bench`'s path checks do, compiles outside any plan's
        block)."""
        from ._config import compiling

        with compiling:
            if self._cache_pending:
                self._cache_pending = False
                self._open_cache()
            return super().compile(sig)

    def _open_cache(self):
        super().enable_caching()

    def get_call_template(self, args, kws):
        args = tuple(types.unliteral(a) for a in args)
        kws = {k: types.unliteral(v) for k, v in kws.items()}
        return super().get_call_template(args, kws)


class _HelperLibrary(codegen.JITCodeLibrary):
    """The code library of a helper without a CPython wrapper, made machine code only if
    something asks for an address in it.

    Compiled code calls a helper by linking the helper's optimised IR into its own
    library (numba's ``add_linking_library``), where LLVM inlines it: the helper's own
    machine code is never run. numba still emits it for every library it finalises
    (a first plan: 59 libraries, 1.4 CPU-s of machine code, 50 of them helpers' at about
    0.75). This library is optimised as numba's, and emitted on the first address asked
    of it (`get_pointer_to_function` of a function it defines, its object code). It is
    disk-cached as its optimised bitcode (numba's own ``serialize_using_bitcode``), which
    is what a caller links, and loaded back the same way (`_HelperCache`). The address of
    its environment (numba's ``set_env``, which needs the machine code) is kept until
    then: a helper compiled without Python objects never reads it."""

    _emitted = False

    def __init__(self, codegen_, name):
        super().__init__(codegen_, name)
        self._pending_envs = {}

    @property
    def codegen(self):
        return _DeferredEnv(self)

    def _finalize_final_module(self):
        self._finalize_dynamic_globals()  # what numba's does before it emits
        self._verify_declare_only_symbols()
        self._finalized = True

    def _emit(self):
        with global_compiler_lock:
            if self._emitted:
                return
            self._emitted = True
            self._dynamic_globals = []  # scanned again
            super()._finalize_final_module()
            names = {g.name for g in self._final_module.global_variables}
            for name, env in self._pending_envs.items():
                if name in names:  # else LLVM dropped it: nothing reads it
                    self._codegen.set_env(name, env)
            self._pending_envs.clear()

    def get_pointer_to_function(self, name):
        try:
            fn = self._final_module.get_function(name)
        except NameError:
            return 0  # as numba's for a function not defined here (the CPython wrapper)
        if fn.is_declaration:
            return 0
        self._emit()
        return super().get_pointer_to_function(name)

    def serialize_using_object_code(self):
        return self.serialize_using_bitcode()

    def _get_compiled_object(self):
        self._emit()
        return super()._get_compiled_object()


class _DeferredEnv:
    """A `_HelperLibrary`'s codegen as numba's lowering and cache see it: its
    ``set_env`` waits for the library's machine code."""

    __slots__ = ("_lib",)

    def __init__(self, lib):
        self._lib = lib

    def set_env(self, env_name, env):
        lib = self._lib
        if lib._emitted:
            lib._codegen.set_env(env_name, env)
        else:
            lib._pending_envs[env_name] = env

    def __getattr__(self, name):
        return getattr(self._lib._codegen, name)


class _HelperCompiler(compiler.Compiler):
    """numba's pipeline, lowering into a `_HelperLibrary` (a documented seam: the
    dispatcher's ``pipeline_class``)."""

    def compile_extra(self, func):
        lib = _HelperLibrary(self.state.targetctx.codegen(), func.__qualname__)
        lib.enable_object_caching()  # as numba's lowering does for the library it makes
        self.state.library = lib
        return super().compile_extra(func)


class _HelperCacheImpl(caching.CompileResultCacheImpl):
    def rebuild(self, target_context, payload):
        if payload[0][1] != "bitcode":  # pragma: no cover - written before this class
            return super().rebuild(target_context, payload)
        cg = target_context.codegen()
        with global_compiler_lock:  # numba unserialises through the codegen's class
            plain = cg._library_class
            cg._library_class = _HelperLibrary
            try:
                return super().rebuild(target_context, payload)
            finally:
                cg._library_class = plain


class _HelperCache(caching.FunctionCache):
    """numba's disk cache of a function, loading a helper into a `_HelperLibrary`."""

    _impl_class = _HelperCacheImpl


class InnerDispatcher(KernelDispatcher):
    """A kernel compiled without numba's CPython wrapper (only compiled code calls it),
    into a `_HelperLibrary`: a call from Python is refused with a clear error, where
    numba would jump into code that is not there and crash the interpreter."""

    def __init__(self, *args, **kwargs):
        if SEAMS:
            kwargs["pipeline_class"] = _HelperCompiler
        super().__init__(*args, **kwargs)

    def _open_cache(self):
        if SEAMS:
            self._cache = _HelperCache(self.py_func)
        else:
            super()._open_cache()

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
