"""Where `max_time` counts from: plan()'s packing of the run (`core.pack_run`, the clock
in ``ip[L_T0]``), so that the call's own work before the loop is inside the budget,
except a compile or load of the loop in the call itself. No timing is asserted: the
packer's clock is set back, so the deadline has passed before the loop starts."""

import importlib

import numpy as np
import pytest

import ncrrt
from ncrrt import core

WALL = np.zeros((100, 100), bool)
WALL[:, 50] = True  # no way through: only the budget ends a run
START, GOAL = (10.0, 50.0), (90.0, 50.0)


@pytest.fixture
def packed_long_ago(monkeypatch):
    """plan()'s packer reads a clock 5 s behind: a 1 s budget has run out before the loop."""
    now = core._clock_ns
    monkeypatch.setattr(core, "_clock_ns", lambda: now() - 5_000_000_000)


@pytest.mark.parametrize("planner", ["rrt-basic", "rrt-connect", "rrt-star"])
@pytest.mark.parametrize("kept", [False, True])
def test_the_budget_counts_from_the_packing(planner, kept, packed_long_ago):
    grid = ncrrt.GridMap(WALL)
    start, goal = (START, GOAL) if kept else (list(START), list(GOAL))  # tuples: kept calls
    ncrrt.plan(grid, start, goal, planner=planner, seed=0, max_iterations=10)  # compiled
    for seed in (1, 2):  # the second of two equal calls is a kept one (`_Ready`)
        r = ncrrt.plan(grid, start, goal, planner=planner, seed=seed, max_time=1.0)
        assert r.stop_reason == "time" and not r.success
        assert r.iterations == 0 and len(r.nodes) == 1


@pytest.mark.parametrize("planner", ["rrt-basic", "rrt-star"])
def test_a_loop_compiled_or_loaded_in_the_call_starts_the_budget_in_the_loop(
    planner, packed_long_ago
):
    grid = ncrrt.GridMap(WALL)
    ncrrt.plan(grid, START, GOAL, planner=planner, seed=0, max_iterations=10)
    if planner == "rrt-star":
        importlib.import_module("ncrrt.families.rrt_star")._LOOP_MOVES.clear()
    else:
        ncrrt.get_planner(planner).family.compiled_entry()._by_key.clear()
    # the entry finds its loop missing, loads it (from this process's or the disk's
    # cache), and starts the budget then: the run gets its 0.2 s, not the packer's 0
    r = ncrrt.plan(grid, list(START), list(GOAL), planner=planner, seed=1, max_time=0.2)
    assert r.stop_reason == "time" and r.iterations > 0 and r.time_s >= 0.2


@pytest.mark.parametrize("planner", ["rrt-star", "informed-rrt-star"])
def test_the_best_cost_trace_counts_from_the_call_as_time_s_does(planner, packed_long_ago):
    # the budget counts from the packing (5 s ago here), the trace from the compiled
    # call's start, the origin of ``time_s``: no improvement is stamped after the run
    grid = ncrrt.GridMap(np.zeros((60, 60), bool))
    ncrrt.plan(grid, (5.0, 5.0), (55.0, 55.0), planner=planner, seed=0, max_iterations=10)
    r = ncrrt.plan(grid, (5.0, 5.0), (55.0, 55.0), planner=planner, seed=1, max_iterations=600)
    tr = r.progress
    assert r.success and len(tr) > 1
    assert tr[0, 0] >= 0.0 and tr[-1, 0] <= r.time_s
