"""The framework: registries as data, run state off shared objects, the goal defects,
budgets and stopping a run from another thread."""

import pickle
import threading

import numpy as np
import pytest

import ncrrt
from ncrrt.core import RunControl

from .conftest import sigint_at_default


def test_a_node_on_the_goal_succeeds_at_once(demo):
    # a goal-biased EXTEND can put a node exactly on x_goal; that is a success
    for seed in (9, 16, 19):
        for planner in ("rrt-goal-bias", "ncrrt-goal-bias"):
            r = ncrrt.plan(demo, (60, 250), (70, 250), planner=planner, seed=seed)
            assert r.success, (planner, seed)
            np.testing.assert_array_equal(r.path[-1], (70, 250))
            assert r.iterations == 1


@pytest.mark.parametrize("planner", sorted(ncrrt.planners()))
def test_start_equal_to_goal_succeeds_with_one_point(demo, planner):
    r = ncrrt.plan(demo, (60, 250), (60, 250), planner=planner, seed=0)
    assert r.success and r.status == "success"
    trees = ncrrt.get_planner(planner).family.trees  # each tree holds its root
    assert r.iterations == 0 and r.tree_size == trees and r.length == 0.0
    np.testing.assert_array_equal(r.path, [[60.0, 250.0]])


def _python_space():
    def free(pts):
        # two boxes in the unit cube; a plain Python function of an (m, 3) array
        a = np.all(np.abs(pts - [0.5, 0.5, 0.3]) < [0.4, 0.1, 0.2], axis=1)
        return ~a

    return ncrrt.BoxSpace([0, 0, 0], [1, 1, 1], free, resolution=0.01)


def test_threads_share_one_space_with_a_python_validity_function():
    space = _python_space()
    args = ((0.5, 0.2, 0.3), (0.5, 0.8, 0.3))
    expect = {
        s: ncrrt.plan(space, *args, planner="ncrrt", seed=s, step=0.1, max_iterations=300)
        for s in range(8)
    }
    got: dict = {}
    errors: list = []

    def work(seeds):
        try:
            for s in seeds:
                got[s] = ncrrt.plan(
                    space, *args, planner="ncrrt", seed=s, step=0.1, max_iterations=300
                )
        except BaseException as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(range(i, 8, 4),)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=300)
    assert not errors
    for s, r in expect.items():
        np.testing.assert_array_equal(got[s].nodes, r.nodes)
        assert got[s].counts == r.counts


def test_a_failing_validity_function_stops_only_its_own_run():
    calls = {"n": 0}

    def bad(pts):
        calls["n"] += 1
        if calls["n"] > 5:
            raise RuntimeError("validity failed")
        return np.ones(len(pts), bool)

    space = ncrrt.BoxSpace([0, 0], [1, 1], bad)
    with pytest.raises(RuntimeError, match="validity failed"):
        ncrrt.plan(space, (0.1, 0.1), (0.9, 0.9), planner="rrt-basic", step=0.05)
    ok = ncrrt.plan(_python_space(), (0.5, 0.2, 0.3), (0.5, 0.8, 0.3), step=0.1, seed=1)
    assert ok.status in ("success", "budget")


def test_spaces_take_no_private_caches():
    import dataclasses

    for cls in (ncrrt.GridMap, ncrrt.BoxSpace):
        names = [f.name for f in dataclasses.fields(cls) if f.init]
        assert not [n for n in names if n.startswith("_")], cls


def test_check_budget_stops_before_the_iteration_past_it(demo):
    r = ncrrt.plan(demo, (60, 250), (440, 250), planner="ncrrt", seed=3, max_checks=500)
    assert r.status == "budget" and r.stop_reason == "collision_checks"
    checks = r.counts["point_checks"] + r.counts["motion_checks"]
    assert checks >= 500
    shorter = ncrrt.plan(
        demo, (60, 250), (440, 250), planner="ncrrt", seed=3, max_iterations=r.iterations - 1
    )
    assert shorter.counts["point_checks"] + shorter.counts["motion_checks"] < 500
    np.testing.assert_array_equal(shorter.nodes, r.nodes[: len(shorter.nodes)])


def test_time_budget_and_stop_from_another_thread():
    blocked = np.zeros((100, 100), bool)
    blocked[:, 50] = True  # no way through: only a budget ends the run
    r = ncrrt.plan(blocked, (10, 50), (90, 50), planner="rrt-basic", seed=1, max_time=0.2)
    assert r.status == "budget" and r.stop_reason == "time"
    assert 0.15 < r.time_s < 5.0
    c = RunControl()
    timer = threading.Timer(0.3, c.stop)
    timer.start()
    r = ncrrt.plan(
        blocked, (10, 50), (90, 50), planner="rrt-basic", seed=1, control=c, max_time=60.0
    )
    timer.cancel()
    assert r.status == "interrupted" and r.stop_reason == "interrupted"
    assert r.time_s < 10 and c.iterations > 0


def test_planners_and_samplers_pickle_with_user_parts():
    import numba

    from ncrrt.kernels import uniform

    @numba.njit
    def corner(k, world, nodes, goal, near_goal, rng, fp, ip, data, out, info):
        out[0] = fp[0] * uniform(rng)
        out[1] = fp[0] * uniform(rng)
        return 0

    s = ncrrt.Sampler(
        "test-corner",
        corner,
        params=(ncrrt.Param("corner_size", 50.0, float, "-", "box", lambda v: v > 0, "> 0"),),
    )
    pl = ncrrt.Planner("test-corner-rrt", "corner targets", special=s, defaults={"alpha": 2})
    again = pickle.loads(pickle.dumps(pl))
    assert again.parameters() == pl.parameters()
    m = ncrrt.demo_map()
    a = ncrrt.plan(m, (60, 250), (440, 250), planner=pl, seed=2, max_iterations=200)
    b = ncrrt.plan(m, (60, 250), (440, 250), planner=again, seed=2, max_iterations=200)
    np.testing.assert_array_equal(a.nodes, b.nodes)


def test_unknown_parameter_names_the_nearest_one(demo):
    with pytest.raises(ncrrt.InputError, match="did you mean 'step'"):
        ncrrt.plan(demo, (60, 250), (440, 250), stpe=10)
    with pytest.raises(ncrrt.InputError, match="did you mean 'rrt-basic'"):
        ncrrt.plan(demo, (60, 250), (440, 250), planner="rrt-basci")


def test_a_new_sampler_parameter_reaches_plan_listing_and_bench():
    pl = ncrrt.get_planner("ncrrt")
    table = pl.parameter_table
    assert table["radius"].symbol == "lambda" and table["alpha"].symbol == "alpha"
    from ncrrt.bench import parse_settings

    got = parse_settings(["ncrrt.cluster_size=7"], ["ncrrt"])
    assert got["ncrrt"]["cluster_size"] == 7


def _wait_until_planning(proc) -> None:
    """Until `proc`'s plan is in its loop: the compiled entry reserves the tree (50M
    nodes: gigabytes of address space, a jump in VmSize from about 0.5 GB) just before
    the loop starts, so once /proc shows it, half a second more is well inside the loop.
    Where there is no /proc, a fixed 8 s (started, compiled or loaded, planning)."""
    import time
    from pathlib import Path

    status = Path(f"/proc/{proc.pid}/status")
    if not status.exists():
        time.sleep(8.0)
        return
    deadline = time.perf_counter() + 120
    while proc.poll() is None and time.perf_counter() < deadline:
        try:
            text = status.read_text().splitlines()
            vm = next(int(ln.split()[1]) for ln in text if ln.startswith("VmSize:"))
        except (OSError, StopIteration):
            break
        if vm > 4 * 2**20:  # kB: 4 GiB
            break
        time.sleep(0.05)
    time.sleep(0.5)


@pytest.mark.parametrize("sig", ["SIGINT", "SIGTERM"])
def test_a_long_plan_stops_on_a_signal_within_a_second(tmp_path, sig):
    import os
    import signal
    import subprocess
    import sys
    import time

    from PIL import Image

    walled = np.full((400, 400), 255, np.uint8)
    walled[:, 200] = 0  # no way through: only a budget or a signal ends the run
    Image.fromarray(walled).save(tmp_path / "wall.png")
    cmd = [
        sys.executable,
        "-m",
        "ncrrt.cli",
        "plan",
        str(tmp_path / "wall.png"),
        "--start",
        "10.5,200.5",
        "--goal",
        "390.5,200.5",
        "--planner",
        "rrt-basic",
        "--iterations",
        "50000000",
        "--step",
        "2",
    ]
    # the tree's arrays are reserved, not touched, so the memory limit may go
    env = {**os.environ, "NCRRT_MEMORY_LIMIT": "none"}
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        preexec_fn=sigint_at_default,
    )
    try:
        _wait_until_planning(proc)  # started, compiled or loaded, and planning (50M iterations)
        assert proc.poll() is None, proc.communicate()
        t0 = time.perf_counter()
        proc.send_signal(getattr(signal, sig))
        _, err = proc.communicate(timeout=30)
        waited = time.perf_counter() - t0
    finally:  # a child that did not stop must not go on planning its 50M iterations
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, err
    assert waited < 20.0  # a hang check; the latency is measured in benchmarks/
    assert err.strip().splitlines() == ["ncrrt plan: interrupted"]
