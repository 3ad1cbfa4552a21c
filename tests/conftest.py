import os
import signal
import sys
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "default",
    deadline=None,
    max_examples=int(os.environ.get("NCRRT_EXAMPLES", "60")),
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.load_profile("default")


@pytest.fixture(scope="session")
def demo():
    import ncrrt

    return ncrrt.demo_map()


def sigint_at_default():
    """A signal test's child `preexec_fn`: SIGINT at its default, as a terminal's
    foreground command has it. A suite started in the background (`pytest &`) ignores
    SIGINT, a child would inherit that, and the CLI keeps an inherited ignore (as under
    nohup), so a Ctrl-C test would wait for nothing."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def rect_map(rows, cols, rects):
    """A map with obstacle rectangles (c0, r0, c1, r1), half-open."""
    b = np.zeros((rows, cols), dtype=bool)
    for c0, r0, c1, r1 in rects:
        b[r0:r1, c0:c1] = True
    return b


def pytest_configure(config):
    """Compile once per session. Under pytest-xdist the controller compiles (or loads from
    the disk cache) every built-in planner's code (`ncrrt.warmup`'s tasks) and what the
    suite uses beyond it (car spaces, validity functions, goal regions: `tests/_warm.py`)
    before its workers start: one schedule over the cores, each unit in one process only
    (`ncrrt.warm.run_tasks`), so the workers find it all on disk instead of compiling the
    same functions at the same time."""
    if hasattr(config, "workerinput"):
        # a worker sends its tests' `xdist_group` names only under --dist loadgroup; the
        # scheduler below groups under the default --dist load too (-n N), so ask for them
        # (the other schedulers ignore them)
        config.option.loadgroup = True
        return
    if not getattr(config.option, "numprocesses", None):
        return
    from ncrrt import warm

    from . import _warm

    workers = min(os.cpu_count() or 1, 4)
    spent = {"ncrrt.warmup": 0.0, "tests/_warm.py": 0.0}

    def done(name, seconds):
        spent["tests/_warm.py" if name.startswith("tests/") else "ncrrt.warmup"] += seconds

    t0 = time.perf_counter()
    tasks = _warm.schedule(warm.warmup_tasks(spaces=("grid", "arm-slot-2", "piano-door")))
    warm.run_tasks(tasks, workers, done)
    print(
        f"conftest: compiled or loaded in {time.perf_counter() - t0:.0f} s wall on {workers} "
        f"processes (CPU-s: ncrrt.warmup {spent['ncrrt.warmup']:.0f}, "
        f"tests/_warm.py {spent['tests/_warm.py']:.0f})",
        file=sys.stderr,
    )


# Scheduling only (no test depends on it): the modules that take longest run first, so
# the session does not end with one worker on a long test while the other is idle. By
# total duration in one run of the suite (longest first); the rest keep their order.
FIRST = (
    "test_beyond.py",  # the suite's one `ncrrt reproduce`
    "test_compile_once.py",  # fresh processes, one compiling with no disk cache at all
    "test_bench.py",  # a bench killed and resumed, dask workers
    "test_db.py",
    "test_extending.py",
    "test_planners.py",
    "test_cli_hardening.py",
    "test_hardening.py",
    "test_cspace.py",
    "test_car.py",
    "test_report.py",
    "test_cache_fresh.py",
    "test_cli_and_input.py",
)


def pytest_collection_modifyitems(config, items):
    rank = {name: i for i, name in enumerate(FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(FIRST)))  # stable


@pytest.hookimpl(optionalhook=True)  # xdist's hook: the suite also runs without it
def pytest_xdist_make_scheduler(config, log):
    """Under xdist, hand tests out one at a time in the order above (xdist's default
    sends each worker a block of consecutive tests up front, which would give one worker
    every long one), keeping the tests marked with one ``xdist_group`` (a costly shared
    fixture) on one worker."""
    if config.option.dist != "load":
        return None
    from xdist.scheduler import LoadGroupScheduling

    return LoadGroupScheduling(config, log)
