"""The seams of the core: the space protocol, the one packer, parameters by name and the
typed, frozen result."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest

import ncrrt
from ncrrt.codes import Status
from ncrrt.core import _ARG_NAMES, RunArgs
from ncrrt.errors import InputError
from ncrrt.params import Param, pack_values, param_slots
from ncrrt.protocol import Space, WorldPack


# ---------------------------------------------------------------- parameters as data
def test_param_bounds_give_check_rule_and_pickle():
    p = Param("width", 1.0, float, "-", "a width", low=0, low_open=True, high=5)
    assert p.rule == "0 < width <= 5"
    assert p.coerce("2.5") == 2.5 and p.coerce(5) == 5.0
    for bad in (0, -1, 5.5):
        with pytest.raises(InputError, match=r"width must satisfy 0 < width <= 5"):
            p.coerce(bad)
    q = pickle.loads(pickle.dumps(p))
    assert q == p and q.rule == p.rule
    with pytest.raises(InputError):
        q.coerce(0)  # the constraint travels with it: it is data, not a lambda


def test_param_rules_of_one_sided_and_half_open_bounds():
    assert Param("n", 1, int, "-", "", low=1).rule == "n >= 1"
    assert Param("s", 0.5, float, "-", "", low=0.0, high=1.0, high_open=True).rule == ("0 <= s < 1")
    assert Param("k", 1, int, "-", "", high=10**6).rule == "k <= 1_000_000"
    assert Param("free", 1, int, "-", "").rule == ""


def test_a_check_beside_bounds_still_applies_and_a_lambda_is_dropped_when_pickled():
    p = Param("even", 2, int, "-", "", lambda v: v % 2 == 0, "an even number >= 0", low=0)
    with pytest.raises(InputError, match="an even number"):
        p.coerce(3)
    with pytest.raises(InputError):
        p.coerce(-2)
    q = pickle.loads(pickle.dumps(p))
    assert q.check is None and q.coerce(3) == 3 and q.rule == p.rule


def test_pack_values_and_slots_agree():
    params = (
        Param("a", 1.0, float, "-", ""),
        Param("n", 3, int, "-", ""),
        Param("b", 2.0, float, "-", ""),
        Param("mode", "x", str, "-", "", choices=("x", "y")),
        Param("flag", True, bool, "-", ""),
    )
    fs, ints = pack_values(params, {"a": 1.5, "n": 4, "b": 2.5, "mode": "y", "flag": True})
    s = param_slots(params)
    assert (fs[s.a], fs[s.b]) == (1.5, 2.5)
    assert (ints[s.n], ints[s.mode], ints[s.flag]) == (4, 1, 1)
    off = param_slots(params, 10, 20)
    assert (off.a, off.b, off.n, off.mode) == (10, 11, 20, 21)


def test_every_builtin_parameter_declares_its_constraint_as_data():
    for name in ncrrt.planners():
        for p in ncrrt.get_planner(name).parameter_table.values():
            pickle.loads(pickle.dumps(p))
            if p.check is not None:  # a condition bounds cannot say, with its rule
                assert p.rule, p.name


# ---------------------------------------------------------------- the typed result
def test_result_is_frozen_and_its_status_typed():
    r = ncrrt.plan(ncrrt.demo_map(), (60, 250), (440, 250), planner="rrt-basic", seed=1)
    assert isinstance(r.status, Status)
    assert r.status in (Status.EXACT_SOLUTION, Status.TIMEOUT)
    assert str(r.status) == r.status.label == f"{r.status}"
    assert r.status == r.status.label  # compares equal to its label
    assert r.to_dict()["status"] == r.status.label
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.path = np.zeros((0, 2))  # type: ignore[misc]
    fields = {f.name for f in dataclasses.fields(r) if f.init}
    assert "_cache" not in fields and "_clearance" not in fields
    assert r.progress is None and r.targets is None and r.extras == {}
    c = dataclasses.replace(r, length=1.0)
    assert c.length == 1.0 and r.length != 1.0


def test_labels_match_names_and_old_labels_still_read():
    assert Status.CRASH.label == "crash" and Status.ABORT.label == "abort"
    assert Status.from_label("aborted") is Status.CRASH  # earlier labels
    assert Status.from_label("interrupted") is Status.ABORT
    assert Status.ABORT == "interrupted" and Status.ABORT != "crash"
    assert {Status.CRASH: 1}[7] == 1  # hashes as its number


def test_trace_and_progress_live_in_extras():
    r = ncrrt.plan(
        ncrrt.demo_map(), (60, 250), (440, 250), planner="ncrrt", seed=2, record_targets=True
    )
    assert set(r.extras) == {"targets", "target_kinds", "target_slots", "cluster"}
    assert r.targets is r.extras["targets"] and len(r.targets) == r.iterations


# ---------------------------------------------------------------- the space protocol
def _wall(p):  # (m, 2) points -> (m,) free: a wall 4 < x < 6 below y = 8
    return ~((p[:, 0] > 4.0) & (p[:, 0] < 6.0) & (p[:, 1] < 8.0))


class DelegatingSpace:
    """A space kind written as a user would: one class with the protocol's methods (here
    over a BoxSpace's kernels), and nothing registered anywhere."""

    def __init__(self) -> None:
        self._box = ncrrt.BoxSpace([0.0, 0.0], [10.0, 10.0], _wall)
        self.dim, self.lo, self.hi = 2, self._box.lo, self._box.hi
        self.wrap = (False, False)
        self.packed = 0

    def is_free(self, points):
        return self._box.is_free(points)

    def motion_free(self, a, b):
        return self._box.motion_free(a, b)

    def suggested_params(self, takes=None):
        return {"step": 1.0}

    def contains(self, p):
        return self._box.contains(p)

    def describe_bounds(self):
        return self._box.describe_bounds()

    def pack_world(self, flags, errors, *, step, span, resolution=None, ahead=False):
        self.packed += 1
        return self._box.pack_world(
            flags, errors, step=step, span=span, resolution=resolution, ahead=ahead
        )


def test_a_new_space_kind_is_one_class():
    sp = DelegatingSpace()
    assert isinstance(sp, Space)
    r = ncrrt.plan(sp, (1.0, 1.0), (9.0, 1.0), planner="rrt-connect", seed=0)
    assert sp.packed == 1 and r.success and r.params["step"] == 1.0
    box = ncrrt.plan(sp._box, (1.0, 1.0), (9.0, 1.0), planner="rrt-connect", seed=0, step=1.0)
    assert np.array_equal(r.nodes, box.nodes)  # the same world, so the same tree


def test_every_builtin_space_packs_a_world():
    m = ncrrt.demo_map()
    flags, errors = np.zeros(4, dtype=np.int64), []
    spaces = [
        m,
        ncrrt.BoxSpace([0, 0], [1, 1]),
        ncrrt.ArmSpace([1.0, 1.0], base=(0.0, 0.0), obstacles=[ncrrt.DiscObstacle(1.5, 1.5, 0.2)]),
        ncrrt.FootprintSpace(m, [(-2, -1), (2, -1), (2, 1), (-2, 1)]),
    ]
    for sp in spaces:
        w = sp.pack_world(flags, errors, step=1.0, span=1.0)
        assert isinstance(w, WorldPack) and isinstance(sp, Space)
        assert w.lo.shape == w.hi.shape == (sp.dim,)
        assert not w.blocked.flags.writeable and w.blocked.dtype == np.uint8
        assert w.rows >= 2


def test_run_args_name_every_argument_of_the_entry():
    import inspect

    from ncrrt._kernels.run import entry_kernel

    names = list(inspect.signature(entry_kernel.py_func).parameters)
    assert list(_ARG_NAMES) == names[5:]  # after the records' words, block and path
    assert list(RunArgs._fields)[-2:] == ["keep", "errors"]


# ---------------------------------------------------------------- calls kept for repeats
def _same_result(a, b) -> None:
    for f in dataclasses.fields(a):
        x, y = getattr(a, f.name), getattr(b, f.name)
        if f.name == "time_s":
            continue
        if isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y), f.name
            assert x.flags.writeable == y.flags.writeable, f.name
        elif isinstance(x, float) and np.isnan(x):
            assert np.isnan(y), f.name
        else:
            assert x == y, f.name


@pytest.mark.parametrize("planner", ["rrt-basic", "rrt-connect"])
def test_a_repeated_call_gives_what_a_first_call_gives_and_shares_no_memory(planner):
    from ncrrt import core

    m = ncrrt.demo_map()
    s, g = (60.0, 250.0), (440.0, 250.0)
    kw = {"planner": planner, "seed": 4, "max_iterations": 300}
    first = ncrrt.plan(m, s, g, **kw)
    assert any(v.ref() is m for v in core._READY.values())
    again = ncrrt.plan(m, s, g, **kw)  # the kept call
    slow = ncrrt.plan(m, list(s), list(g), **kw)  # lists: checked and packed again
    for r in (again, slow):
        _same_result(first, r)
    trees = ("nodes", "parents") + (("nodes2", "parents2") if planner == "rrt-connect" else ())
    for a, b in ((first, again), (again, slow), (first, slow)):
        for f in ("path", "start", "goal", "rng_state", *trees):
            assert not np.shares_memory(getattr(a, f), getattr(b, f)), f
        assert a.params is not b.params and a.counts is not b.counts
        assert a.extras is not b.extras
    again.start[0] = 0.0  # a result is the user's: changing it changes no later call
    again.params["step"] = 1.0
    later = ncrrt.plan(m, s, g, **kw)
    _same_result(first, later)


def test_a_planned_result_sets_every_field_and_the_defaults():
    m = ncrrt.demo_map()
    for kw in ({}, {"planner": "rrt-connect"}, {"max_iterations": 1}):
        kw = {"planner": "rrt-basic", **kw}
        r = ncrrt.plan(m, (60, 250), (440, 250), seed=2, **kw)
        got = vars(r)
        assert set(got) == {f.name for f in dataclasses.fields(r)}
        for f in dataclasses.fields(r):
            if f.default is dataclasses.MISSING:  # no default: plan() sets it
                assert got[f.name] is not None, f.name
            elif f.name in ("simplified_path", "simplified_length", "simplification_time"):
                v = got[f.name]
                assert v is f.default or (np.isnan(v) and np.isnan(f.default)), f.name
        assert got["chosen_by"] is None and got["_cache"] == {}


def test_a_kept_call_goes_with_its_map_and_bad_input_is_still_refused():
    import gc

    from ncrrt import core

    m = ncrrt.GridMap(np.zeros((40, 40), dtype=bool))
    r = ncrrt.plan(m, (5.5, 5.5), (30.5, 30.5), planner="rrt-basic", seed=1, step=3.0)
    assert r.success
    held = [k for k in core._READY if k[0] == id(m)]
    assert held
    with pytest.raises(InputError, match="step"):
        ncrrt.plan(m, (5.5, 5.5), (30.5, 30.5), planner="rrt-basic", seed=1, step=-3.0)
    with pytest.raises(InputError, match="seed"):
        ncrrt.plan(m, (5.5, 5.5), (30.5, 30.5), planner="rrt-basic", seed=-1, step=3.0)
    with pytest.raises(InputError, match="outside"):
        ncrrt.plan(m, (5.5, 5.5), (300.5, 30.5), planner="rrt-basic", seed=1, step=3.0)
    del m, r
    gc.collect()
    assert not any(k in core._READY for k in held)
