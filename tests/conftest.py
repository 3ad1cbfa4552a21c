import os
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


def rect_map(rows, cols, rects):
    """A map with obstacle rectangles (c0, r0, c1, r1), half-open."""
    b = np.zeros((rows, cols), dtype=bool)
    for c0, r0, c1, r1 in rects:
        b[r0:r1, c0:c1] = True
    return b


def pytest_configure(config):
    """Compile once per session. Under pytest-xdist the controller compiles (or loads from
    the disk cache) every built-in planner's code before its workers start, spread over
    the cores with each unit in one process only (`ncrrt.warmup`), then what the suite
    uses beyond it (car spaces, validity functions, goal regions: `tests/_warm.py`), each
    group in one process, so the workers find it all on disk instead of compiling the
    same functions at the same time."""
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    import ncrrt

    from . import _warm

    workers = min(os.cpu_count() or 1, 4)
    t0 = time.perf_counter()
    ncrrt.warmup(workers=workers, spaces=("grid", "arm-slot-2", "piano-door"))
    t1 = time.perf_counter()
    n = len(_warm.GROUPS)
    with ProcessPoolExecutor(min(workers, n), mp_context=mp.get_context("spawn")) as ex:
        for i, done in enumerate(ex.map(_warm.run, range(n))):
            if done is not None:  # a warm-up that failed: the tests compile it themselves
                name = _warm.GROUPS[i].__name__
                print(f"conftest: warm-up {name} failed: {done}", file=sys.stderr)
    t2 = time.perf_counter()
    print(
        f"conftest: compiled or loaded in {t2 - t0:.0f} s wall (ncrrt.warmup {t1 - t0:.0f} s, "
        f"tests/_warm.py {t2 - t1:.0f} s)",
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
