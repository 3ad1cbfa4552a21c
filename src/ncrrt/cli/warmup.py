"""``ncrrt warmup``: compile (or load) the planners now, so no first plan waits."""

from __future__ import annotations

from ._common import count


def add(sub) -> None:
    wu = sub.add_parser(
        "warmup",
        help="compile the planners now, so that no first plan waits",
        description="Compile (or load from the per-user cache) every built-in planner, or "
        "those named. Compiled code is kept per user and numba version (NCRRT_CACHE_DIR "
        "sets the folder), so this is needed once per machine.",
    )
    wu.add_argument("--planners", metavar="NAMES", help="comma-separated planner names")
    wu.add_argument(
        "--workers",
        type=count,
        default=1,
        metavar="N",
        help="processes to compile in (work that shares no compiled code runs side by side)",
    )


def run(args) -> int:
    import os
    import time

    from ..warm import warmup

    names = [n.strip() for n in args.planners.split(",") if n.strip()] if args.planners else None
    workers = min(args.workers, os.cpu_count() or 1)
    t0 = time.perf_counter()
    cpu = warmup(names, workers=workers)
    print(
        f"warmup: {len(cpu)} planners ready in {time.perf_counter() - t0:.1f} s "
        f"({sum(cpu.values()):.1f} CPU-s in all, over {workers} process"
        f"{'es' if workers > 1 else ''})"
    )
    return 0
