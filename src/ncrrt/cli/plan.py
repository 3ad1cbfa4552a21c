"""``ncrrt plan``: one path on a map, a scenario, a .scen query or the demo map."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from ..errors import InputError
from ._common import (
    COMPILE_NOTICE,
    EXIT_FOUND,
    EXIT_NO_PATH,
    check_output,
    count,
    default_help,
    image_options,
    notice_if_slow,
    param_option,
    point,
    settings,
    stderr_tty,
)

#: (flag, declared parameter, argparse options): each flag sets that planner parameter
PARAM_FLAGS = (
    ("--step", "step", {"type": float, "note": "; on ROS and MovingAI maps the suggested step"}),
    ("--iterations", "max_iterations", {"type": count}),
    ("--max-time", "max_time", {"type": float, "metavar": "SECONDS"}),
    ("--max-checks", "max_checks", {"type": count, "metavar": "N"}),
    ("--goal-tolerance", "goal_tolerance", {"type": float, "metavar": "D"}),
)


def add(sub) -> None:
    from ..params import COMMON

    declared = {p.name: p for p in COMMON}
    pl = sub.add_parser(
        "plan",
        help="plan one path on a map",
        description="Plan one path on a map and print a one-line summary. MAP is an image "
        "(dark = obstacle; pixels, y down), a ROS map .yaml (metres, y up) or a MovingAI "
        ".map (cells, y down); points are in the map's units. On ROS and MovingAI maps "
        "step and radius default to the map's suggested values (`ncrrt info`). Without "
        "MAP, plans on the built-in demo map. Exit code 0: path found, 1: none within the "
        "iteration budget, 2: bad input.",
    )
    pl.add_argument(
        "map",
        nargs="?",
        metavar="MAP",
        help="image (PNG, PGM, BMP, JPEG), ROS .yaml or MovingAI .map; omit for the demo map",
    )
    pl.add_argument(
        "--scenario",
        metavar="NAME",
        help="plan on a benchmark scenario (see `ncrrt scenarios`) or a scenario JSON file; "
        "--start and --goal default to the scenario's",
    )
    pl.add_argument(
        "--start", metavar="X,Y", help="start point, in the map's units (negative: --start -9,-9)"
    )
    pl.add_argument("--goal", metavar="X,Y", help="goal point")
    pl.add_argument(
        "--scen", metavar="FILE", help="MovingAI .scen file: plan its query --query N on MAP"
    )
    pl.add_argument("--query", type=int, metavar="N", help="query of --scen, counted from 0")
    pl.add_argument(
        "--robot-radius",
        type=float,
        default=0.0,
        metavar="R",
        help="inflate obstacles by a disc robot's radius, in the map's units",
    )
    pl.add_argument("--unknown-free", action="store_true", help="ROS maps: unknown space is free")
    pl.add_argument(
        "--planner",
        help="planner name (see `ncrrt planners`); default: the rule of ncrrt.defaults for "
        "the space (`ncrrt info MAP` names it), with a 1 s budget",
    )
    pl.add_argument("--seed", type=count, default=0, help=default_help("seed of the run"))
    for flag, name, kw in PARAM_FLAGS:
        param_option(pl, flag, declared[name], **kw)
    pl.add_argument(
        "--simplify",
        action="store_true",
        help="also simplify the path (shortcuts and vertex reduction, exactly checked)",
    )
    pl.add_argument(
        "--approximate",
        action="store_true",
        help="without a path, report the one to the tree node nearest the goal",
    )
    pl.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="any planner parameter, e.g. --set alpha=2 (repeatable)",
    )
    image_options(pl)
    pl.add_argument(
        "--plot", metavar="FILE", help="draw map, tree and path to FILE (.png/.svg/.pdf)"
    )
    pl.add_argument("--force", action="store_true", help="overwrite an existing --plot file")
    pl.add_argument("--json", action="store_true", help="print one JSON object instead")


def _problem(args):
    """The `ncrrt.Problem` the arguments name: a scenario, the demo map, a .scen query or
    a MAP with --start and --goal."""
    from ..problem import Problem

    if args.map is None and (
        args.scen or args.unknown_free or args.threshold is not None or args.invert or args.trinary
    ):
        raise InputError("--scen, --unknown-free, --threshold, --invert and --trinary need a MAP")
    if args.scenario is not None or args.map is None:
        if args.scenario is None:
            problem = Problem.demo(robot_radius=args.robot_radius)
        elif args.map is not None:
            raise InputError("give either MAP or --scenario, not both")
        else:
            problem = Problem.from_scenario(args.scenario, robot_radius=args.robot_radius)
        dim = len(problem.start)
        start = point(args.start, "start", dim) if args.start is not None else None
        goal = point(args.goal, "goal", dim) if args.goal is not None else None
        return problem.with_ends(start, goal)
    load = {
        "threshold": args.threshold,
        "invert": args.invert,
        "unknown_free": args.unknown_free,
        "robot_radius": args.robot_radius,
        "trinary": args.trinary,
    }
    if args.scen is not None:
        if args.start is not None or args.goal is not None:
            raise InputError("give either --scen with --query or --start and --goal")
        if args.query is None:
            raise InputError("--scen needs --query N (counted from 0)")
        return Problem.from_scen(args.scen, args.query, args.map, **load)
    if args.query is not None:
        raise InputError("--query needs --scen FILE")
    if args.start is None or args.goal is None:
        raise InputError("--start and --goal are required with a MAP")
    start = point(args.start, "start")
    goal = point(args.goal, "goal")
    return Problem.from_map(args.map, start, goal, **load)


def _params(args) -> dict:
    """The planner parameters: --set and the parameter flags, each at most once."""
    params: dict[str, object] = settings(args.set)
    for flag, name, _kw in PARAM_FLAGS:
        value = getattr(args, flag[2:].replace("-", "_"))
        if value is not None:
            if name in params:
                raise InputError(f"parameter {name} is set twice")
            params[name] = value
    return params


def run(args) -> int:
    from ..codes import Status
    from ..core import plan

    problem = _problem(args)
    params = _params(args)
    plot = Path(args.plot) if args.plot else None
    if plot is not None:
        from ..limits import check_plot

        check_output(plot, args.force, "--plot file")
        check_plot(problem.space)
    # Compile (or load) the planner's code first, in the main thread: numba compiles
    # faster there than in the worker thread, and Ctrl-C interrupts it at once.
    with notice_if_slow(COMPILE_NOTICE):
        plan(problem, planner=args.planner, seed=args.seed, **{**params, "max_iterations": 1})
    result = interruptible(
        lambda control: plan(
            problem,
            planner=args.planner,
            seed=args.seed,
            control=control,
            simplify=args.simplify,
            approximate=args.approximate,
            **params,
        )
    )
    if result.status == Status.ABORT:
        raise KeyboardInterrupt
    if plot is not None:
        from ..plot import save_plot

        save_plot(problem.space, result, plot)
    _print(args, problem.space, result)
    return EXIT_FOUND if result.success else EXIT_NO_PATH


def _print(args, space, result) -> None:
    """The one-line summary (or the JSON object) of `result`."""
    from ..maps import GridMap

    clear = None
    if isinstance(space, GridMap) and result.success:
        clear = result.clearance
    if args.json:
        d = result.to_dict()
        d["clearance"] = clear
        print(json.dumps(d))
        return
    extra = f"; clearance {clear:.4g} {space.units}" if clear is not None else ""
    if result.simplified_path is not None:
        extra += (
            f"; simplified length {result.simplified_length:.1f} "
            f"({len(result.simplified_path)} points, "
            f"{result.simplification_time * 1e3:.2f} ms)"
        )
    if not result.success and result.approx_node >= 0:
        extra += f"; nearest node {result.approx_goal_distance:.4g} from the goal"
    print(result.summary() + extra)


def interruptible(run):
    """`run(control)` in a worker thread, so Ctrl-C (or SIGTERM) in the main thread stops
    the compiled loop at its next check (every 64 iterations) instead of being ignored
    until it ends; on a terminal, a plan that takes over a second shows its iterations."""
    import threading
    import time

    from ..core import RunControl

    control = RunControl()
    box: dict = {}

    def work() -> None:
        try:
            box["result"] = run(control)
        except BaseException as e:  # re-raised in the main thread
            box["error"] = e

    t = threading.Thread(target=work, name="ncrrt-plan", daemon=True)
    t0 = time.perf_counter()
    shown = False
    t.start()
    try:
        while t.is_alive():
            t.join(0.1)
            if stderr_tty() and time.perf_counter() - t0 > 1.0 and t.is_alive():
                sys.stderr.write(f"\r  planning: iteration {control.iterations:,} ")
                sys.stderr.flush()
                shown = True
    except KeyboardInterrupt:
        control.stop()
        t.join(5.0)
        raise
    finally:
        if shown:
            sys.stderr.write("\n")
    if "error" in box:
        raise box["error"]
    return box["result"]
