"""Issue 19, item 4: the Python API's answers and arguments of the wrong kind are one
clear InputError naming what is wrong, never read silently and never a raw numpy,
numba or attribute error; the caller's arrays stay the caller's."""

from __future__ import annotations

import numba
import numpy as np
import pytest

import ncrrt
from ncrrt import InputError
from ncrrt.kernels import uniform

START, GOAL = (0.1, 0.1), (0.9, 0.9)


def _plan(space, **kw):
    return ncrrt.plan(space, START, GOAL, planner="rrt-basic", step=0.2, **kw)


# ---------------------------------------------------------------- validity answers
BAD_BATCH = {
    "0.5": lambda p: np.full(len(p), 0.5),
    "nan": lambda p: np.full(len(p), np.nan),
    "7": lambda p: np.full(len(p), 7),
    "a scalar": lambda p: 7,
    "a list of one": lambda p: [True],
    "one too many": lambda p: np.ones(len(p) + 1, bool),
    "text": lambda p: np.array(["free"] * len(p)),
    "ragged": lambda p: [[True], [True, False]],
    "None": lambda p: None,
}


@pytest.mark.parametrize("name", list(BAD_BATCH))
def test_a_python_validity_answer_that_is_not_bools_is_refused(name):
    sp = ncrrt.BoxSpace([0, 0], [1, 1], BAD_BATCH[name])
    with pytest.raises(InputError, match=r"^is_free_fn returned .*(one bool per row|True or Fa)"):
        _plan(sp)
    with pytest.raises(InputError, match="is_free_fn returned"):
        sp.is_free(np.full((3, 2), 0.5))


def test_a_bad_answer_late_in_the_run_stops_it_with_one_error():
    # fine at the start and the goal; 0.5 at the right edge, which the run reaches
    sp = ncrrt.BoxSpace([0, 0], [1, 1], lambda p: np.where(p[:, 0] < 0.95, 1.0, 0.5))
    with pytest.raises(InputError, match=r"is_free_fn returned 0\.5 for a point"):
        ncrrt.plan(sp, START, (0.9, 0.5), planner="rrt-basic", step=0.2, max_iterations=2000)


GOOD_BATCH = {
    "numpy bools": lambda p: np.ones(len(p), bool),
    "ints 0 and 1": lambda p: (p[:, 0] >= 0).astype(np.int64),
    "floats 0 and 1": lambda p: np.ones(len(p)),
    "a list of bools": lambda p: [True] * len(p),
    "a column": lambda p: np.ones((len(p), 1), bool),
}


@pytest.mark.parametrize("name", list(GOOD_BATCH))
def test_bools_and_zeros_and_ones_of_the_right_shape_are_taken(name):
    sp = ncrrt.BoxSpace([0, 0], [1, 1], GOOD_BATCH[name])
    assert _plan(sp).success
    assert sp.is_free(np.full((3, 2), 0.5)).tolist() == [True] * 3


@pytest.mark.parametrize("value", [0.5, float("nan"), 7, [False], "yes", None, np.ones(2)])
def test_a_motion_answer_that_is_not_a_bool_is_refused(value):
    sp = ncrrt.BoxSpace([0, 0], [1, 1], None, motion_free_fn=lambda a, b: value)
    with pytest.raises(InputError, match=r"^motion_free_fn returned .*True or False"):
        _plan(sp)
    with pytest.raises(InputError, match="motion_free_fn returned"):
        sp.motion_free(START, GOAL)
    with pytest.raises(InputError, match="motion_free_fn returned"):
        ncrrt.simplify(np.array([START, (0.5, 0.2), GOAL]), sp)


@pytest.mark.parametrize("value", [True, False, 1, 0, np.bool_(True), np.int8(0), 1.0])
def test_motion_answers_that_are_bools_or_0_1_are_taken(value):
    sp = ncrrt.BoxSpace([0, 0], [1, 1], None, motion_free_fn=lambda a, b: value)
    r = _plan(sp, max_iterations=50)
    assert r.success == bool(value)


def test_compiled_validity_answers():
    @numba.njit
    def half(q):  # 0.5 away from the start's corner
        return 1.0 if q[0] < 0.6 else 0.5

    @numba.njit
    def seven(a, b):
        return 7

    @numba.njit
    def array(q):
        return q

    @numba.njit
    def pair(q):
        return (True, True)

    sp = ncrrt.BoxSpace([0, 0], [1, 1], half)
    with pytest.raises(InputError, match="is_free_fn returned a value other than True or Fal"):
        ncrrt.plan(sp, START, (0.5, 0.5), planner="rrt-basic", step=0.2, max_iterations=3000)
    with pytest.raises(InputError, match=r"is_free_fn returned 0\.5"):
        sp.is_free((0.9, 0.9))
    with pytest.raises(InputError, match="motion_free_fn returned a value other than True"):
        _plan(ncrrt.BoxSpace([0, 0], [1, 1], None, motion_free_fn=seven))
    for fn in (array, pair):
        with pytest.raises(InputError, match=r"is_free_fn (must return a bool|returned)"):
            _plan(ncrrt.BoxSpace([0, 0], [1, 1], fn))

    @numba.njit
    def ok(q):
        return q[0] + q[1] < 3.0

    assert _plan(ncrrt.BoxSpace([0, 0], [1, 1], ok)).success


# ---------------------------------------------------------------- the caller's arrays
def test_load_map_plan_and_gridmap_leave_the_callers_array_writable():
    a = np.zeros((20, 30), bool)
    a[5:15, 12] = True
    m = ncrrt.load_map(a)
    assert a.flags.writeable and not m.blocked.flags.writeable
    r = ncrrt.plan(a, (2.5, 2.5), (27.5, 17.5), planner="rrt-basic", step=3.0)
    assert r.success and a.flags.writeable
    g = ncrrt.GridMap(a)
    assert a.flags.writeable
    a[:] = True  # the caller's own array, theirs to change: the maps keep theirs
    assert not m.blocked.all() and not g.blocked.all()
    frozen = np.zeros((4, 4), bool)
    frozen.setflags(write=False)
    assert ncrrt.GridMap(frozen).blocked is frozen  # read-only already: kept, not copied
    grey = np.full((10, 10), 255, np.uint8)
    ncrrt.load_map(grey, threshold=0.5)
    assert grey.flags.writeable


def test_loaded_maps_are_read_only(tmp_path):
    from PIL import Image

    Image.fromarray(np.full((8, 8), 255, np.uint8)).save(tmp_path / "w.png")
    (tmp_path / "w.map").write_text("type octile\nheight 2\nwidth 3\nmap\n..@\n...\n")
    for f in ("w.png", "w.map"):
        m = ncrrt.load_map(tmp_path / f)
        assert not m.blocked.flags.writeable
        assert not m.inflate(0.5).blocked.flags.writeable


# ---------------------------------------------------------------- simplify on a BoxSpace
def test_simplify_uses_the_spaces_motion_validator():
    calls = []

    def none_free(a, b):  # every shortcut refused: the path stays as it is
        calls.append(1)
        return False

    path = np.array([START, (0.5, 0.2), (0.6, 0.7), GOAL])
    free = ncrrt.BoxSpace([0, 0], [1, 1], lambda p: np.ones(len(p), bool))
    assert len(ncrrt.simplify(path, free, seed=1)) == 2  # the resolution rule: one segment
    exact = ncrrt.BoxSpace([0, 0], [1, 1], free.is_free_fn, motion_free_fn=none_free)
    np.testing.assert_array_equal(ncrrt.simplify(path, exact, seed=1), path)
    assert calls

    @numba.njit
    def none_free_compiled(a, b):
        return False

    exact = ncrrt.BoxSpace([0, 0], [1, 1], None, motion_free_fn=none_free_compiled)
    np.testing.assert_array_equal(ncrrt.simplify(path, exact, seed=1), path)


# ---------------------------------------------------------------- plan()'s arguments
def test_arguments_of_the_wrong_type_name_the_argument():
    calls = []

    def free(p):
        calls.append(len(p))
        return np.ones(len(p), bool)

    sp = ncrrt.BoxSpace([0, 0], [1, 1], free)
    cases = [
        ({"resume": "x"}, r"resume takes a PlanResult or None, got 'x'"),
        ({"control": 5}, r"control takes an ncrrt.core.RunControl or None, got 5"),
        ({"simplify": {"bogus": 1}}, r"simplify: unknown option 'bogus'"),
        ({"simplify": {"smoth": True}}, r"did you mean 'smooth'"),
        ({"simplify": {"shortcuts": -1}}, r"simplify: shortcuts must be a non-negative"),
        ({"simplify": {"smooth": "yes"}}, r"simplify: smooth must be True or False"),
        ({"simplify": {"resolution": 0}}, r"simplify: resolution must be a positive"),
        ({"simplify": {"seed": -2}}, r"seed must be non-negative"),
        ({"simplify": "yes"}, r"simplify takes True, False or a dict"),
        ({"record_targets": "x"}, r"record_targets must be True or False"),
        ({"approximate": None}, r"approximate must be True or False"),
    ]
    for kw, message in cases:
        with pytest.raises(InputError, match=message):
            _plan(sp, **kw)
    assert calls == []  # refused before any point was checked: no planning ran
    r = _plan(sp, simplify={"seed": 3, "smooth": True, "resolution": 0.01})
    assert r.success and len(r.simplified_path) >= 2
    with pytest.raises(InputError, match="simplify: shortcuts"):
        ncrrt.simplify(r, shortcuts=1.5)
    with pytest.raises(InputError, match="simplify: vertex_reduction must be True or False"):
        ncrrt.simplify(r, vertex_reduction="no")


@numba.njit
def _anywhere(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
    out[0] = uniform(rng)
    out[1] = uniform(rng)
    return 0


@pytest.mark.parametrize(
    "value, ok",
    [("cells", False), ([0.5, 1.5], False), ([[1], [1, 2]], False), ([1, 2, 3], True), ([], True)],
)
def test_a_samplers_prepare_must_give_integers(value, ok):
    s = ncrrt.Sampler("t-prepare", _anywhere, prepare=lambda space, params: value)
    pl = ncrrt.Planner("t-prepare-rrt", "prepared targets", special=s)
    sp = ncrrt.BoxSpace([0, 0], [1, 1])
    if ok:
        assert ncrrt.plan(sp, START, GOAL, planner=pl, step=0.2).success
    else:
        with pytest.raises(InputError, match=r"sampler t-prepare: prepare returned .* integers"):
            ncrrt.plan(sp, START, GOAL, planner=pl, step=0.2)
