import os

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
    the cores with each unit in one process only (`ncrrt.warmup`), so the workers find it
    on disk instead of compiling the same functions at the same time."""
    if hasattr(config, "workerinput") or not getattr(config.option, "numprocesses", None):
        return
    import ncrrt

    ncrrt.warmup(workers=min(os.cpu_count() or 1, 4), spaces=("grid", "arm-slot-2", "piano-door"))
