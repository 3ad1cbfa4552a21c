"""``ncrrt replay``: one stored run planned again, checked against its stored path."""

from __future__ import annotations

from pathlib import Path

from ._common import check_output, count


def add(sub) -> None:
    rp = sub.add_parser(
        "replay",
        help="replay one stored run exactly",
        description="Plan a stored run again from its seed and parameters "
        "and check that the path is the one stored.",
    )
    rp.add_argument("db", metavar="DB")
    rp.add_argument("run_id", type=count, metavar="RUN_ID")
    rp.add_argument("--plot", metavar="FILE", help="draw the replayed run to FILE")
    rp.add_argument("--force", action="store_true", help="overwrite an existing --plot file")


def run(args) -> int:
    import numpy as np

    from ..bench import replay

    plot = Path(args.plot) if args.plot else None
    if plot is not None:
        check_output(plot, args.force, "--plot file")
    sc, result, stored = replay(args.db, args.run_id)
    if plot is not None:
        from ..plot import save_plot

        save_plot(sc.map, result, plot)
    same = result.path.shape == stored.shape and np.array_equal(result.path, stored)
    print(f"{sc.name}: {result.summary()}")
    print("replay matches the stored path" if same else "replay DIFFERS from the stored path")
    return 0 if same else 1
