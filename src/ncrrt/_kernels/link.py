"""Moves compiled once, called by address.

numba links the code of every jitted function a function calls into that function's
own module and optimises and generates the whole again; with IR inlining it also copies
and re-types the callee at every call site. A loop that calls ten moves therefore
compiles all of them again, and so does every family. Here a *move* is instead a numba
cfunc of integer handles and scalars, compiled once (and cached on disk) for the record
types of a run, and called through its address, which `plan()` puts in the world's
`link` table: a family loop that calls it compiles only the call.

A record (a `World`, a `Tree`, the `Run`) is kept once, in the entry's frame, and seen
everywhere else through a `Ref` (a pointer to it). It crosses that seam as a *handle*,
the Ref's address as int64 (`handle`), which the move turns back into a Ref with `deref`
and the record type it was compiled for. Handles live as long as the entry's frame,
inside which every loop and move runs.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


class Ref(types.Type):
    """A record (a numba named tuple: `World`, `Tree`, `Run`) seen through a pointer to
    the one copy of it in the entry's frame. ``ref.field`` loads that field alone (a
    nested record gives another Ref), so a loop or a move that takes a record passes
    and stores one pointer, where the record by value would be hundreds of scalars in
    every call, copy and load (the bulk of the LLVM IR numba made, and of the compile
    time). Records are read-only: fields are never assigned (their arrays are written)."""

    def __init__(self, inner) -> None:
        import hashlib

        self.inner = inner
        # a short name: numba spells a type's name into every mangled symbol that takes
        # it, and a record's full text is kilobytes (the Run's about 1.5 k characters);
        # the digest of that text keeps names of different record types apart
        digest = hashlib.sha256(str(inner).encode()).hexdigest()[:16]
        super().__init__(name=f"Ref({getattr(inner, 'instance_class', inner).__name__}:{digest})")

    @property
    def key(self):
        return self.inner

    @property
    def dtype(self):  # the record it points at
        return self.inner


def _register_ref() -> None:
    from numba.core import imputils
    from numba.core.typing.templates import AttributeTemplate
    from numba.extending import infer_getattr, lower_getattr_generic, models, register_model

    # An opaque byte pointer, not a pointer to the record's LLVM struct: numba spells a
    # struct type out in full wherever it is used (each field's getelementptr, each
    # signature), and the Run's struct is about 3.5 k characters of IR text, parsed and
    # uniqued again in every function that reads a field. A field is loaded at its byte
    # offset instead (the same address, so the same machine code).
    register_model(Ref)(models.OpaqueModel)

    @infer_getattr
    class _RefAttributes(AttributeTemplate):
        key = Ref

        def generic_resolve(self, ty, attr):
            inner = ty.inner
            if attr not in inner.fields:
                return None
            field = inner.types[inner.fields.index(attr)]
            return Ref(field) if isinstance(field, types.BaseNamedTuple) else field

    @lower_getattr_generic(Ref)
    def _ref_getattr(context, builder, ty, value, attr):
        inner = ty.inner
        i = inner.fields.index(attr)
        field = inner.types[i]
        ptr = builder.gep(value, [ir.Constant(ir.IntType(64), _field_offset(context, inner, i))])
        if isinstance(field, types.BaseNamedTuple):
            return ptr
        model = context.data_model_manager[field]
        ptr = builder.bitcast(ptr, model.get_data_type().as_pointer())
        val = model.load_from_data_pointer(builder, ptr)
        return imputils.impl_ret_borrowed(context, builder, field, val)


_OFFSETS: dict = {}


def _field_offset(context, inner, i: int) -> int:
    """Byte offset of field `i` in record type `inner`'s data, as numba lays it out."""
    key = (inner, i)
    off = _OFFSETS.get(key)
    if off is None:
        struct = context.data_model_manager[inner].get_data_type()
        off = _OFFSETS[key] = struct.get_element_offset(context.target_data, i)
    return off


_register_ref()


@intrinsic
def ref_of(typingctx, value):
    """A `Ref` to a copy of record `value` kept in the calling function's frame (the
    caller keeps `value` itself alive while the Ref is used: its arrays are not counted
    again)."""
    if not isinstance(value, types.BaseNamedTuple):
        return None

    def codegen(context, builder, signature, args):
        model = context.data_model_manager[signature.args[0]]
        slot = cgutils.alloca_once(builder, model.get_data_type())
        builder.store(model.as_data(builder, args[0]), slot)
        return builder.bitcast(slot, ir.IntType(8).as_pointer())

    return Ref(value)(value), codegen


@intrinsic
def handle(typingctx, ref):
    """The int64 address a `Ref` points at, for `deref` in a move called from the frame
    that keeps the record (the entry's)."""
    if not isinstance(ref, Ref):
        return None

    def codegen(context, builder, signature, args):
        return builder.ptrtoint(args[0], ir.IntType(64))

    return types.int64(ref), codegen


@intrinsic
def deref(typingctx, addr, tyref):
    """A `Ref` to the record of type `tyref` (a numba named-tuple type) at `addr`
    (`handle`)."""
    ty = tyref.instance_type
    if not isinstance(ty, types.BaseNamedTuple):
        return None

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], ir.IntType(8).as_pointer())

    return Ref(ty)(types.int64, tyref), codegen


@intrinsic
def readonly(typingctx, a):
    """Array `a` typed as read-only (the same data: a read-only and a writeable array
    have one layout), so that every record holding a grid has one type, whichever kind
    of array the grid came in."""
    if not isinstance(a, types.Array):
        return None

    def codegen(context, builder, signature, args):
        from numba.core import imputils

        return imputils.impl_ret_borrowed(context, builder, signature.return_type, args[0])

    return a.copy(readonly=True)(a), codegen


@intrinsic
def put_array(typingctx, words, at, a):
    """Store array `a` at word `at` of the int64 array `words` (a record's memory, laid
    out by `word_offsets`), as numba lays an array out; an intrinsic, so a caller
    storing arrays of several types compiles no function per type."""
    if not (isinstance(words, types.Array) and isinstance(a, types.Array)):
        return None

    def codegen(context, builder, signature, args):
        from numba.np.arrayobj import make_array

        w = make_array(signature.args[0])(context, builder, value=args[0])
        i = context.cast(builder, args[1], signature.args[1], types.intp)
        model = context.data_model_manager[signature.args[2]]
        dst = builder.bitcast(builder.gep(w.data, [i]), model.get_data_type().as_pointer())
        builder.store(model.as_data(builder, args[2]), dst)
        return context.get_dummy_value()

    return types.void(words, at, a), codegen


_VEC = types.Array(types.float64, 1, "C")


@intrinsic
def vec(typingctx, addr, n):
    """The float64[n] vector at integer address `addr`, as a borrowed array (no owner,
    no reference count): what a move makes of a vector it was given by address."""

    def codegen(context, builder, signature, args):
        from numba.np.arrayobj import make_array, populate_array

        ary = make_array(_VEC)(context, builder)
        dptr = builder.inttoptr(args[0], context.get_value_type(types.float64).as_pointer())
        n64 = context.cast(builder, args[1], signature.args[1], types.intp)
        populate_array(
            ary,
            data=dptr,
            shape=cgutils.pack_array(builder, [n64]),
            strides=cgutils.pack_array(builder, [context.get_constant(types.intp, 8)]),
            itemsize=context.get_constant(types.intp, 8),
            meminfo=None,
        )
        return ary._getvalue()

    return _VEC(types.int64, n), codegen


@intrinsic
def view(typingctx, ptr, shape):
    """``numba.carray(ptr, shape)`` as an intrinsic: the C-contiguous array of `shape` (an
    int or a tuple of ints) at typed pointer `ptr` (`callee.f64_ptr` and its kin),
    borrowed (no owner, as carray's). carray is an overload, typed, compiled and lowered
    as a call of its own at every call site; this is a few stores, with no function."""
    from numba.core.errors import TypingError

    if not isinstance(ptr, types.CPointer):
        return None
    if isinstance(shape, types.Integer):
        ndim = 1
    elif isinstance(shape, types.BaseTuple) and all(
        isinstance(t, types.Integer) for t in shape.types
    ):
        ndim = len(shape.types)
    else:
        raise TypingError(f"view: shape must be an int or a tuple of ints, got {shape}")
    arr_t = types.Array(ptr.dtype, ndim, "C")

    def codegen(context, builder, signature, args):
        from numba.np.arrayobj import make_array, populate_array

        intp = context.get_value_type(types.intp)
        st = signature.args[1]
        if isinstance(st, types.Integer):
            dims = [context.cast(builder, args[1], st, types.intp)]
        else:
            vals = cgutils.unpack_tuple(builder, args[1], len(st.types))
            pairs = zip(vals, st.types, strict=True)
            dims = [context.cast(builder, v, t, types.intp) for v, t in pairs]
        item = context.get_abi_sizeof(context.get_data_type(arr_t.dtype))
        strides = [ir.Constant(intp, item)]
        for n in reversed(dims[1:]):
            strides.insert(0, builder.mul(strides[0], n))
        ary = make_array(arr_t)(context, builder)
        populate_array(
            ary,
            data=builder.bitcast(args[0], ary.data.type),
            shape=cgutils.pack_array(builder, dims),
            strides=cgutils.pack_array(builder, strides),
            itemsize=ir.Constant(intp, item),
            meminfo=None,
        )
        return ary._getvalue()

    return arr_t(ptr, shape), codegen


def word_offsets(ty, at: int = 0, path: tuple = ()) -> tuple[dict, int]:
    """Where each field of record type `ty` (a numba named tuple) lies in the record's
    memory, in 8-byte words from `at`: ``{path: (word, numba type)}`` for every leaf
    field (a nested record's fields by their path, ``("world", "blocked")``), and the
    word after the last. Every member is 8 bytes wide (int64, uint64, float64) or an
    array, which numba lays out as meminfo, parent, nitems, itemsize, data, shape[ndim],
    strides[ndim]; the Python packer (`records.py`) writes records by these offsets."""
    fields: dict = {}
    for name, t in zip(ty.fields, ty.types, strict=True):
        key = (*path, name)
        if isinstance(t, types.BaseNamedTuple):
            sub, at = word_offsets(t, at, key)
            fields.update(sub)
            continue
        if isinstance(t, types.Array):
            width = 5 + 2 * t.ndim
        elif t in (types.int64, types.uint64, types.float64):
            width = 1
        else:  # pragma: no cover - a record field of another width
            raise TypeError(f"record field {'.'.join(key)}: {t} is not 8 bytes wide")
        fields[key] = (at, t)
        at += width
    return fields, at


class MoveTable:
    """The moves of one family of record types, compiled on first use.

    `factories` maps a slot of the world's `link` table to ``factory(run_type)``, which
    returns the move's cfunc for a run of that numba type. `addresses(run_type)` gives
    the addresses in slot order (compiling, or loading from the disk cache, each move
    once per process)."""

    def __init__(self) -> None:
        self._factories: dict[int, object] = {}
        self._made: dict[tuple[int, object], object] = {}

    def register(self, slot: int, factory) -> None:
        self._factories[slot] = factory

    def cfunc(self, slot: int, run_type):
        key = (slot, run_type)
        fn = self._made.get(key)
        if fn is None:
            fn = self._factories[slot](run_type)
            self._made[key] = fn
        return fn

    def address(self, slot: int, run_type) -> int:
        return int(self.cfunc(slot, run_type).address)


MOVES = MoveTable()


class StableRef:
    """A compiled function as a constant of a cached closure (a loop cfunc, a user
    sampler's entry). numba keys a cached closure by the pickled values it closes over,
    and a dispatcher pickles with a per-process id, so the closure takes this instead: it
    pickles as the function's module, name and a hash of its code and constants (a user's
    function, edited, is compiled again), and numba types it as the dispatcher itself."""

    def __init__(self, fn) -> None:
        self.fn = fn

    def __reduce__(self):
        code = self.fn.py_func.__code__
        return (_no_rebuild, (self.fn.py_func.__module__, code.co_qualname, _digest(self.fn)))


def _digest(fn) -> str:
    """A hash of compiled function `fn`'s code, constants and the values its closure
    holds (a compiled function among them by its own digest): two closures made by one
    factory with different values (a user's ``make_loop(bias)``) have different keys,
    so neither loads the other's code from the disk cache."""
    import hashlib
    import pickle

    from numba.core.dispatcher import Dispatcher

    py = fn.py_func
    code = py.__code__
    h = hashlib.sha256(code.co_code + repr(code.co_consts).encode())
    for cell in py.__closure__ or ():
        try:
            value = cell.cell_contents
        except ValueError:  # an empty cell
            continue
        if isinstance(value, StableRef):
            value = value.fn
        if isinstance(value, Dispatcher):
            h.update(_digest(value).encode())
            continue
        try:
            h.update(pickle.dumps(value))
        except Exception:  # not picklable: its text (a numba type, say)
            h.update(repr(value).encode())
    return h.hexdigest()


def _no_rebuild(module: str, qualname: str, digest: str):  # pragma: no cover
    raise RuntimeError("a StableRef is a cache key, not a value to rebuild")


def _register_stable_ref() -> None:
    from numba.extending import typeof_impl

    @typeof_impl.register(StableRef)
    def _typeof_stable_ref(val, c):
        return types.Dispatcher(val.fn)


_register_stable_ref()


@intrinsic
def as_outcome(typingctx, value):
    """A sampler kernel's result as an int64 outcome; a kernel that returns anything but
    an integer (a bool, a float) fails to compile with NCRRT_OUTCOME_TYPE in the error."""
    from numba.core.errors import TypingError

    if isinstance(value, types.Boolean) or not isinstance(value, types.Integer):
        raise TypingError(f"NCRRT_OUTCOME_TYPE:{value} (a sampler must return an int)")

    def codegen(context, builder, signature, args):
        return context.cast(builder, args[0], signature.args[0], types.int64)

    return types.int64(value), codegen


def check_signature(fn, expected: tuple[str, ...], what: str) -> None:
    """Refuse a user's kernel whose parameters are not `expected` (by count), before
    numba types it, with one line naming the signature it must have."""
    import inspect

    try:
        params = list(inspect.signature(fn.py_func).parameters.values())
    except (TypeError, ValueError):  # pragma: no cover - a builtin
        return
    if any(p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) for p in params):
        return
    if len(params) != len(expected):
        got = ", ".join(p.name for p in params)
        raise TypeError(f"{what}: the kernel takes ({got}); it must take ({', '.join(expected)})")


def stable_cfunc(sig, key: str, options: dict):
    """``numba.cfunc(sig, **options)``, with its disk-cache entry keyed by the text `key`
    (with the function's code) rather than by the pickled values it closes over. numba
    pickles a record type differently once it has been used in a compilation, so a move
    closed over its run type would miss the cache in every process whose records came
    from the disk cache. `key` names everything the closure depends on (the run type's
    text, a user function's `StableRef` digest)."""
    import hashlib

    from numba.core import sigutils
    from numba.core.ccallback import CFunc

    from .._config import compiling
    from .._jit import fast_flags

    opts = dict(options)
    cache = opts.pop("cache", False)

    def wrap(func):
        res = CFunc(func, sigutils.normalize_signature(sig), locals={}, options=opts)
        fast_flags(res._compiler)
        if cache:
            res.enable_caching()
            code = hashlib.sha256(func.__code__.co_code).hexdigest()
            named = hashlib.sha256(key.encode()).hexdigest()

            def index_key(sig, codegen):
                return (sig, codegen.magic_tuple(), (code, named))

            res._cache._index_key = index_key
        with compiling:  # or loads it from the disk cache
            res.compile()
        return res

    return wrap


def stable_key(fn) -> str:
    """A user (or built-in) function's module, name and code digest, as `StableRef`
    pickles it: part of a `stable_cfunc` key."""
    return "|".join(StableRef(fn).__reduce__()[1])
