"""A user's compiled function is disk-cached under `link.StableRef`'s key: the key must
tell apart two closures one factory made with different values, or a second process
would load one user family's loop (or sampler) for the other's."""

from numba import njit

from ncrrt._kernels.link import StableRef


def _make(value):
    @njit(cache=False)
    def loop(run):
        run.out[0] = value

    return loop


def _key(fn):
    return StableRef(fn).__reduce__()[1]


def test_closures_of_one_factory_with_different_values_have_different_keys():
    assert _key(_make(3)) != _key(_make(4))
    assert _key(_make(3.0)) != _key(_make(3.5))


def test_the_same_code_and_values_have_one_key():
    assert _key(_make(3)) == _key(_make(3))


def test_a_compiled_function_in_the_closure_counts_by_its_own_key():
    def outer(inner):
        @njit(cache=False)
        def f(x):
            return inner(x)

        return f

    a, b = _make(1), _make(2)
    assert _key(outer(a)) != _key(outer(b))
    assert _key(outer(a)) == _key(outer(_make(1)))
