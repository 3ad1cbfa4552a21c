"""The command line: parse, build objects from the registries, call the library.

Exit codes: 0 done (a path was found), 1 no path within the iteration budget (or a
replay that differs), 2 bad input, 3 a problem of the environment (disk full,
permissions, a locked database, out of memory), 130 interrupted (Ctrl-C, SIGTERM or
SIGHUP, from the first instant of `main`), 4 an internal error (a bug). Codes 2, 3 and 4
print one line on stderr and no traceback; ``ncrrt --debug ...`` shows the traceback too.
Without a usable stderr (closed, or None as under some launchers) those lines are
dropped and the result still goes to stdout.

This module imports only the standard library at load time; everything else is imported
by the command that needs it, after the signal handlers are in place.
"""

from __future__ import annotations

import argparse
import errno
import json
import math
import os
import re
import signal
import sys
import traceback
from collections.abc import Sequence
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import TextIO

from .errors import EnvironmentProblem, InputError

EXIT_FOUND = 0
EXIT_NO_PATH = 1
EXIT_BAD_INPUT = 2
EXIT_ENVIRONMENT = 3
EXIT_INTERNAL = 4
EXIT_INTERRUPTED = 130
PLOT_SUFFIXES = (".png", ".svg", ".pdf")
#: OSError numbers that mean the input names something wrong (exit 2); others are 3.
_INPUT_ERRNOS = {errno.ENOENT, errno.ENOTDIR, errno.EISDIR, errno.ENAMETOOLONG, errno.EINVAL}


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _count(text: str) -> int:
    """An integer given as digits or in scientific notation with an integral value
    (``1e6``); argparse turns the ValueError into one line."""
    t = text.strip().replace("_", "")
    try:
        return int(t)
    except ValueError:
        pass
    try:
        v = float(t)
    except ValueError:
        raise ValueError(text) from None
    if not (math.isfinite(v) and v.is_integer()):
        raise ValueError(text)
    return int(v)


_count.__name__ = "int"  # argparse names the type in its message: "invalid int value"


def _say(line: str) -> None:
    """Write `line` on stderr; nothing when there is none (closed, or None)."""
    stream = sys.stderr
    if stream is None:
        return
    with suppress(AttributeError, OSError, ValueError):
        stream.write(line + "\n")
        stream.flush()


def _stderr_tty() -> bool:
    """True when stderr is a terminal (False when it is closed or None)."""
    try:
        return bool(sys.stderr.isatty())
    except (AttributeError, OSError, ValueError):
        return False


#: Options whose value is a point: ``--start -9,-9`` is that option's value, not an option.
_POINT_OPTIONS = ("--start", "--goal", "--buckets")
_NEGATIVE = re.compile(r"-\s*[0-9.]")


def _join_points(argv: Sequence[str]) -> list[str]:
    """`argv` with ``--start -9,-9`` written as ``--start=-9,-9``, so argparse takes a
    negative coordinate as the option's value (it takes "-9,-9" for an option)."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a == "--":
            out.extend(argv[i:])
            break
        if a in _POINT_OPTIONS and i + 1 < len(argv) and _NEGATIVE.match(argv[i + 1]):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def _point(text: str, name: str, dim: int = 2) -> tuple[float, ...]:
    """A point of `dim` numbers (a scenario's configuration: its own dimension, e.g.
    X,Y,HEADING for a footprint or a car)."""
    parts = text.replace(" ", "").split(",")
    try:
        vals = tuple(float(p) for p in parts)
    except ValueError:
        vals = ()
    if len(vals) != dim or not all(math.isfinite(v) for v in vals):
        what = "X,Y (two numbers)" if dim == 2 else f"{dim} numbers"
        raise InputError(f"--{name} must be {what}, got {text!r}")
    return vals


def _settings(items: Sequence[str]) -> dict[str, str]:
    out: dict[str, str] = {}
    for item in items:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name or not value.strip():
            raise InputError(f"--set takes NAME=VALUE, got {item!r}")
        if name in out:
            raise InputError(f"parameter {name} is set twice")
        out[name] = value.strip()
    return out


def _check_output(path: Path, force: bool, what: str) -> None:
    if path.suffix.lower() not in PLOT_SUFFIXES:
        raise InputError(f"{what} must end in {', '.join(PLOT_SUFFIXES)}, got {path}")
    if path.exists() and not force:
        raise InputError(f"{what} {path} exists; pass --force to overwrite it")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"cannot write {what} {path}: folder {parent} does not exist")
    if not os.access(parent, os.W_OK):
        raise EnvironmentProblem(f"cannot write {what} {path}: folder {parent} is not writable")


def _image_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--threshold",
        type=float,
        default=None,
        help="images: grey level below which a pixel is an obstacle (default 0.5)",
    )
    p.add_argument("--invert", action="store_true", help="images: light pixels are obstacles")


def _worker_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--workers",
        type=_count,
        default=-1,
        help="worker processes (-1: all cores; more than the cores are capped unless "
        "--force-workers)",
    )
    p.add_argument(
        "--force-workers",
        action="store_true",
        help="start --workers processes even when that is more than the cores",
    )


def _note_workers(args) -> None:
    from .limits import effective_workers

    if args.workers > 0 and not args.force_workers:
        n = effective_workers(args.workers)
        if n < args.workers:
            _say(
                f"ncrrt {args.command}: note: --workers {args.workers} capped at the {n} "
                "cores (pass --force-workers to start more)"
            )


def _load(args):
    from .formats import load_map

    return load_map(
        args.map,
        threshold=args.threshold,
        invert=args.invert,
        unknown_free=args.unknown_free,
        robot_radius=args.robot_radius,
    )


def _build_parser() -> argparse.ArgumentParser:
    from . import __version__

    p = _Parser(
        prog="ncrrt",
        description="Sampling-based path planning in spaces with narrow channels "
        "(NCRRT and the RRT variants it is compared with).",
    )
    p.add_argument("--version", action="version", version=f"ncrrt {__version__}")
    p.add_argument(
        "--debug",
        action="store_true",
        help="on an error, also print the Python traceback (for bug reports)",
    )
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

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
        help="planner name (see `ncrrt planners`); default: rrt-blossom-connect on ROS and "
        "MovingAI maps (with a point goal), else ncrrt, the paper's",
    )
    pl.add_argument("--seed", type=_count, default=0, help="seed of the run (default 0)")
    pl.add_argument(
        "--step",
        type=float,
        help="step size epsilon (default 20; on ROS and MovingAI maps the suggested step)",
    )
    pl.add_argument("--iterations", type=_count, help="iteration budget K (default 1500)")
    pl.add_argument(
        "--max-time", type=float, metavar="SECONDS", help="planning-time budget (default none)"
    )
    pl.add_argument(
        "--max-checks", type=_count, metavar="N", help="collision-check budget (default none)"
    )
    pl.add_argument(
        "--goal-tolerance",
        type=float,
        metavar="D",
        help="succeed on reaching within D of the goal, in the map's units (default 0: exact)",
    )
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
    _image_options(pl)
    pl.add_argument(
        "--plot", metavar="FILE", help="draw map, tree and path to FILE (.png/.svg/.pdf)"
    )
    pl.add_argument("--force", action="store_true", help="overwrite an existing --plot file")
    pl.add_argument("--json", action="store_true", help="print one JSON object instead")

    inf = sub.add_parser(
        "info",
        help="size, resolution, origin, free fraction and components of a map",
        description="Describe a map: size, resolution, origin, free fraction, the free "
        "components (4-connected: cells sharing an edge) and the suggested step.",
    )
    inf.add_argument("map", metavar="MAP", help="image, ROS .yaml or MovingAI .map")
    inf.add_argument(
        "--robot-radius", type=float, default=0.0, metavar="R", help="inflate first (map units)"
    )
    inf.add_argument("--unknown-free", action="store_true", help="ROS maps: unknown is free")
    _image_options(inf)
    inf.add_argument("--json", action="store_true", help="print JSON")

    ps = sub.add_parser("planners", help="list planners with their parameters and defaults")
    ps.add_argument("--json", action="store_true", help="print JSON")

    sc = sub.add_parser(
        "scenarios",
        help="list the shipped benchmark scenarios",
        description="List every shipped benchmark scenario with its space: the paper's four "
        "image scenarios (SPEC section 7) and the configuration-space ones (arms, a piano).",
    )
    sc.add_argument(
        "--picture",
        metavar="FILE",
        help="draw the paper's four scenarios to FILE (.png/.svg/.pdf; the paper's Figure 7)",
    )
    sc.add_argument("--force", action="store_true", help="overwrite an existing --picture file")
    sc.add_argument("--json", action="store_true", help="print JSON")

    bn = sub.add_parser(
        "bench",
        help="run the paper's experiment into a results database",
        description="Run every (scenario, planner, trial) into an SQLite database laid out "
        "as OMPL's benchmark database. Rerunning the same command resumes: only missing "
        "trials run. Results do not depend on --workers.",
    )
    bn.add_argument(
        "--scenarios",
        nargs="+",
        default=None,
        metavar="NAME",
        help="scenario names or JSON files (default: the four shipped ones)",
    )
    which = bn.add_mutually_exclusive_group()
    which.add_argument(
        "--planners",
        nargs="+",
        default=None,
        metavar="NAME",
        help="planner names (default: the paper's five planners)",
    )
    which.add_argument(
        "--suite",
        choices=("paper", "narrow"),
        help="a named planner set: 'paper' (the paper's five) or 'narrow' (every built-in "
        "planner: the narrow-passage samplers and ncrrt-bridge beside the paper's)",
    )
    bn.add_argument(
        "--scen",
        metavar="FILE",
        help="bench the queries of a MovingAI .scen file (its map: the one its rows name, "
        "relative to the .scen's folder, or --map); each (query, seed) is a trial",
    )
    bn.add_argument("--map", metavar="MAP", help="the map of --scen or --random-queries")
    bn.add_argument(
        "--queries", type=int, metavar="N", help="--scen: N queries evenly spread over the file"
    )
    bn.add_argument(
        "--buckets", metavar="B1,B2,...", help="--scen: only the queries of these buckets"
    )
    bn.add_argument(
        "--random-queries",
        type=_count,
        metavar="N",
        help="bench N random start/goal pairs of --map (one free component each), drawn "
        "from --seed",
    )
    bn.add_argument(
        "--robot-radius",
        type=float,
        default=0.0,
        metavar="R",
        help="--scen / --random-queries: inflate the map by a disc robot's radius",
    )
    bn.add_argument(
        "--trials",
        type=_count,
        default=100,
        help="trials per scenario and planner (with queries: seeds per query)",
    )
    bn.add_argument("--seed", type=_count, default=0, help="root seed (default 0)")
    _worker_options(bn)
    bn.add_argument("--db", default="results.db", help="SQLite database (default results.db)")
    bn.add_argument("--name", default="bench", help="experiment name (default bench)")
    bn.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="PLANNER.PARAM=VALUE",
        help="a planner parameter, e.g. ncrrt.alpha=2 or *.step=10 (repeatable)",
    )
    bn.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="send trials to this dask.distributed scheduler (pip install .[dask])",
    )
    bn.add_argument(
        "--simplify",
        action="store_true",
        help="also simplify every found path (OMPL's simplified_* columns)",
    )
    bn.add_argument(
        "--approximate",
        action="store_true",
        help="store a failed run's path to the node nearest the goal (never solved)",
    )

    rr = sub.add_parser(
        "report",
        help="the paper's tables and figures from a results database",
        description="Write report.md, a self-contained report.html and the PNG figures from "
        "a results database made by `ncrrt bench`.",
    )
    rr.add_argument("db", metavar="DB")
    rr.add_argument("--out", default="report", metavar="DIR", help="output folder (default report)")
    rr.add_argument("--name", help="the bench to report (default: the only one)")
    rr.add_argument("--force", action="store_true", help="overwrite a report already in DIR")

    rq = sub.add_parser(
        "reproduce",
        help="bench with the paper's parameters, then report, in one command",
        description="Run the paper's experiment (4 scenarios x 5 planners, the paper's "
        "parameters as read in SPEC section 3) and write the report, then a 'beyond the "
        "paper' section: every built-in planner at K = 1500 and at an equal collision-check "
        "budget (skip it with --paper-only). Without --out, writes "
        "to ./reproduce, or ./reproduce-2, -3, ... when that holds a report already.",
    )
    rq.add_argument("--trials", type=_count, default=100, help="trials per scenario and planner")
    rq.add_argument("--out", metavar="DIR", help="output folder for the database and report")
    rq.add_argument("--seed", type=_count, default=0, help="root seed (default 0)")
    _worker_options(rq)
    rq.add_argument("--force", action="store_true", help="overwrite a report already in DIR")
    rq.add_argument(
        "--paper-only",
        action="store_true",
        help="skip the 'beyond the paper' section (every built-in planner, equal check budgets)",
    )

    rp = sub.add_parser(
        "replay",
        help="replay one stored run exactly",
        description="Plan a stored run again from its seed and parameters "
        "and check that the path is the one stored.",
    )
    rp.add_argument("db", metavar="DB")
    rp.add_argument("run_id", type=_count, metavar="RUN_ID")
    rp.add_argument("--plot", metavar="FILE", help="draw the replayed run to FILE")
    rp.add_argument("--force", action="store_true", help="overwrite an existing --plot file")

    from .arena import add_arena_command

    add_arena_command(sub)
    wu = sub.add_parser(
        "warmup",
        help="compile the planners now, so that no first plan waits",
        description="Compile (or load from the per-user cache) every built-in planner, or "
        "those named. Compiled code is kept per user and numba version (NCRRT_CACHE_DIR "
        "sets the folder), so this is needed once per machine.",
    )
    wu.add_argument("--planners", metavar="NAMES", help="comma-separated planner names")
    wu.add_argument(
        "--workers", type=_count, default=1, metavar="N", help="processes for the families"
    )
    for command in sub.choices.values():  # --debug also after the command's name
        command.add_argument(
            "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
        )
    return p


def _cmd_plan(args) -> int:
    from .codes import Status
    from .core import plan
    from .demo import DEMO_GOAL, DEMO_START, demo_map
    from .maps import GridMap

    if args.map is None and (
        args.scen or args.unknown_free or args.threshold is not None or args.invert
    ):
        raise InputError("--scen, --unknown-free, --threshold and --invert need a MAP")
    if args.scenario is not None:
        if args.map is not None:
            raise InputError("give either MAP or --scenario, not both")
        from .scenario import load_scenario

        sc = load_scenario(args.scenario)
        space = sc.map.inflate(args.robot_radius) if args.robot_radius else sc.map
        dim = len(sc.start)
        start = _point(args.start, "start", dim) if args.start is not None else sc.start
        goal = _point(args.goal, "goal", dim) if args.goal is not None else sc.goal
    elif args.map is None:
        space = demo_map().inflate(args.robot_radius) if args.robot_radius else demo_map()
        start = _point(args.start, "start") if args.start is not None else DEMO_START
        goal = _point(args.goal, "goal") if args.goal is not None else DEMO_GOAL
    elif args.scen is not None:
        from .formats.movingai import check_query, read_scen

        if args.start is not None or args.goal is not None:
            raise InputError("give either --scen with --query or --start and --goal")
        if args.query is None:
            raise InputError("--scen needs --query N (counted from 0)")
        queries = read_scen(args.scen)
        if not 0 <= args.query < len(queries):
            raise InputError(
                f"--query {args.query}: {args.scen} has queries 0 to {len(queries) - 1}"
            )
        q = queries[args.query]
        space = _load(args)
        check_query(q, space, args.scen)
        start, goal = q.start, q.goal
    else:
        if args.query is not None:
            raise InputError("--query needs --scen FILE")
        if args.start is None or args.goal is None:
            raise InputError("--start and --goal are required with a MAP")
        start = _point(args.start, "start")
        goal = _point(args.goal, "goal")
        space = _load(args)
    params: dict[str, object] = _settings(args.set)
    for name, value in (
        ("step", args.step),
        ("max_iterations", args.iterations),
        ("max_time", args.max_time),
        ("max_checks", args.max_checks),
        ("goal_tolerance", args.goal_tolerance),
    ):
        if value is not None:
            if name in params:
                raise InputError(f"parameter {name} is set twice")
            params[name] = value
    if args.scenario is not None and sc.params:
        # the scenario's own parameters (its JSON's "params"), under what was given here
        from .defaults import default_planner
        from .planners import get_planner

        name = args.planner or default_planner(space, goal, params.get("goal_tolerance", 0.0))
        takes = get_planner(name).parameter_table
        params = {**{k: v for k, v in sc.params.items() if k in takes}, **params}
    plot = Path(args.plot) if args.plot else None
    if plot is not None:
        from .limits import check_plot

        _check_output(plot, args.force, "--plot file")
        check_plot(space)
    # Compile (or load) the planner's code first, in the main thread: numba compiles
    # faster there than in the worker thread, and Ctrl-C interrupts it at once.
    with notice_if_slow(COMPILE_NOTICE):
        plan(
            space,
            start,
            goal,
            planner=args.planner,
            seed=args.seed,
            **{**params, "max_iterations": 1},
        )
    result = _interruptible(
        lambda control: plan(
            space,
            start,
            goal,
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
        from .plot import save_plot

        save_plot(space, result, plot)
    clear = None
    if isinstance(space, GridMap) and result.success:
        clear = result.clearance
    if args.json:
        d = result.to_dict()
        d["clearance"] = clear
        print(json.dumps(d))
    else:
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
    return EXIT_FOUND if result.success else EXIT_NO_PATH


def _cmd_info(args) -> int:
    from .defaults import default_planner

    m = _load(args)
    info = {**m.info(), "default_planner": default_planner(m)}
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    u = info["units"]
    w, h = info["cols"] * info["cell_size"], info["rows"] * info["cell_size"]
    ox, oy = info["origin"]
    sug = ", ".join(f"{k} {v:g}" for k, v in info["suggested_params"].items())
    print(
        f"{info['source']}: {info['cols']} x {info['rows']} cells of {info['cell_size']:g} "
        f"{u} ({w:g} x {h:g} {u}), origin ({ox:g}, {oy:g}), y {'up' if info['y_up'] else 'down'}"
    )
    if info["robot_radius"]:
        print(f"inflated by a robot radius of {info['robot_radius']:g} {u}")
    print(
        f"free: {100 * info['free_fraction']:.1f}% of cells, in {info['components']} "
        f"component(s) (4-connected); the largest holds "
        f"{100 * info['largest_component']:.1f}% of the free cells"
    )
    print(f"suggested: {sug or 'the paper defaults (pixel map)'}")
    print(f"default planner: {info['default_planner']}")
    return 0


def _interruptible(run):
    """`run(control)` in a worker thread, so Ctrl-C (or SIGTERM) in the main thread stops
    the compiled loop at its next check (every 256 iterations) instead of being ignored
    until it ends; on a terminal, a plan that takes over a second shows its iterations."""
    import threading
    import time

    from .core import RunControl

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
            if _stderr_tty() and time.perf_counter() - t0 > 1.0 and t.is_alive():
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


def _cmd_planners(args) -> int:
    from .planners import planners

    table = {}
    for name, pl in planners().items():
        table[name] = {
            "description": pl.description,
            "family": pl.family.name,
            "schedule": [
                {
                    "sampler": s.sampler if isinstance(s.sampler, str) else s.sampler.name,
                    **({"every": s.every} if s.every else {}),
                    **({"prob": s.prob} if s.prob else {}),
                }
                for s in pl.schedule
            ],
            "parameters": pl.parameters(),
        }
    if args.json:
        print(json.dumps(table, indent=2))
        return 0
    for name, info in table.items():
        pl = planners()[name]
        rules = []
        for s in info["schedule"]:
            when = (
                f"every {s['every']}-th"
                if "every" in s
                else (f"with p = {s['prob']}" if "prob" in s else "else")
            )
            rules.append(f"{s['sampler']} ({when})")
        print(f"{name}\n  {info['description']}")
        print(f"  family {info['family']}; targets: {', '.join(rules)}")
        for pname, default in info["parameters"].items():
            sym = pl.parameter_table[pname].symbol
            sym = f" ({sym})" if sym != "-" else ""
            print(f"    {pname}{sym} = {default}")
    return 0


def _space_of(space) -> dict:
    """What kind of space a scenario plans in, for `ncrrt scenarios`."""
    from .cspace import ArmSpace, FootprintSpace
    from .maps import GridMap

    if isinstance(space, GridMap):
        return {
            "kind": "grid",
            "dim": 2,
            "cols": space.cols,
            "rows": space.rows,
            "units": space.units,
        }
    if isinstance(space, ArmSpace):
        return {"kind": "arm", "dim": int(space.dim), "links": len(space.links)}
    if hasattr(space, "turning_radius"):  # a car (ncrrt.car)
        m = space.map
        kind = space.curve_kind
        return {"kind": kind, "dim": 3, "cols": m.cols, "rows": m.rows, "units": m.units}
    if isinstance(space, FootprintSpace):
        m = space.map
        return {"kind": "footprint", "dim": 3, "cols": m.cols, "rows": m.rows, "units": m.units}
    return {"kind": type(space).__name__, "dim": int(space.dim)}


def _space_text(d: dict) -> str:
    if d["kind"] == "grid":
        return f"grid map {d['cols']} x {d['rows']} {d['units']}"
    if d["kind"] == "arm":
        return f"arm of {d['links']} links, {d['dim']}-D joint space"
    if d["kind"] in ("dubins", "reeds_shepp"):
        car = d["kind"].replace("_", "-")
        return f"{car} car (x, y, heading) on a {d['cols']} x {d['rows']}-cell map"
    if d["kind"] == "footprint":
        return f"footprint (x, y, heading) on a {d['cols']} x {d['rows']}-cell map"
    return f"{d['kind']}, {d['dim']}-D"


def _cmd_scenarios(args) -> int:
    from .scenario import SHIPPED, scenarios

    table = scenarios(cspace=True)
    if args.picture:
        path = Path(args.picture)
        _check_output(path, args.force, "--picture file")
        from .plot import save_scenarios

        save_scenarios([table[n] for n in SHIPPED], path)
    listing = {
        n: {
            "space": _space_of(s.map),
            "description": s.description,
            "start": [float(v) for v in s.start],
            "goal": [float(v) for v in s.goal],
            "channels": [list(c) for c in s.channels],
            "short_route_length": s.short_route_length,
            "long_route_length": s.long_route_length,
            "params": dict(s.params),
        }
        for n, s in table.items()
    }
    if args.json:
        print(json.dumps(listing, indent=2))
        return 0

    def pt(p) -> str:
        return "(" + ", ".join(f"{v:g}" for v in p) + ")"

    for n, d in listing.items():
        parts = [f"start {pt(d['start'])}", f"goal {pt(d['goal'])}"]
        for key in ("short", "long"):
            if d[f"{key}_route_length"] is not None:
                parts.append(f"{key} route {d[f'{key}_route_length']:.0f}")
        if d["params"]:
            parts.append("params " + ", ".join(f"{k}={v}" for k, v in d["params"].items()))
        print(f"{n} ({_space_text(d['space'])}): {', '.join(parts)}\n  {d['description']}")
    return 0


def _query_scenarios(args) -> list[str]:
    """The scenario keys that --scen / --random-queries ask for ([] when neither)."""
    from .bench import random_scenario, scen_scenario

    if args.scen is not None and args.random_queries is not None:
        raise InputError("give either --scen or --random-queries, not both")
    if args.scen is None and (args.queries is not None or args.buckets is not None):
        raise InputError("--queries and --buckets select queries of --scen FILE")
    if args.queries is not None and args.queries < 1:
        raise InputError(f"--queries must be a positive integer, got {args.queries}")
    if args.random_queries is not None:  # refused at once: no query is drawn
        from .limits import check_queries

        if args.random_queries < 1:
            raise InputError(f"--random-queries must be positive, got {args.random_queries}")
        check_queries(args.random_queries, args.trials, what="--random-queries")
    if not (math.isfinite(args.robot_radius) and args.robot_radius >= 0):
        raise InputError(f"--robot-radius must be a number >= 0, got {args.robot_radius}")
    if args.scen is not None:
        buckets = None
        if args.buckets is not None:
            try:
                buckets = [int(b) for b in args.buckets.split(",")]
            except ValueError:
                buckets = [-1]
            if any(b < 0 for b in buckets):
                raise InputError(f"--buckets takes B1,B2,... (integers >= 0), got {args.buckets!r}")
        return [
            scen_scenario(
                args.scen,
                map=args.map,
                queries=args.queries,
                buckets=buckets,
                robot_radius=args.robot_radius,
            )
        ]
    if args.random_queries is not None:
        if args.map is None:
            raise InputError("--random-queries needs --map MAP")
        return [
            random_scenario(
                args.map, args.random_queries, args.seed, robot_radius=args.robot_radius
            )
        ]
    if args.map is not None or args.robot_radius:
        raise InputError("--map and --robot-radius go with --scen or --random-queries")
    return []


def _cmd_bench(args) -> int:
    from .bench import DEFAULT_PLANNERS, bench, suite_planners
    from .scenario import SHIPPED

    _note_workers(args)
    queries = _query_scenarios(args)
    planners = args.planners or (suite_planners(args.suite) if args.suite else DEFAULT_PLANNERS)
    out = bench(
        args.db,
        scenarios=[*queries, *(args.scenarios or [])] or SHIPPED,
        planners=planners,
        trials=args.trials,
        seed=args.seed,
        workers=args.workers,
        settings=args.set,
        name=args.name,
        scheduler=args.scheduler,
        force_workers=args.force_workers,
        simplify=args.simplify,
        approximate=args.approximate,
    )
    print(
        f"{args.db}: {out['added']} runs added, {out['stored_before']} already stored, "
        f"{out['wanted']} wanted"
    )
    return 0


def _cmd_report(args) -> int:
    from .report import write_report

    out = write_report(args.db, args.out, name=args.name, force=args.force)
    print(f"report written to {out / 'report.md'} and {out / 'report.html'}")
    return 0


def _cmd_reproduce(args) -> int:
    from .bench import bench
    from .db import SettingsConflict
    from .report import write_report

    if args.out is None:
        out = Path("reproduce")
        k = 1
        while (out / "report.md").exists():
            k += 1
            out = Path(f"reproduce-{k}")
    else:
        out = Path(args.out)
        if (out / "report.md").exists() and not args.force:
            raise InputError(f"{out} already holds a report; pass --force to overwrite it")
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out} exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise EnvironmentProblem(f"cannot make folder {out}: {e.strerror or e}") from None
    db = out / "results.db"
    _note_workers(args)
    try:
        res = bench(
            db,
            trials=args.trials,
            seed=args.seed,
            workers=args.workers,
            name="paper",
            force_workers=args.force_workers,
        )
        print(f"{db}: {res['added']} runs added, {res['stored_before']} already stored")
        # an automatic folder holds no report, so what figures it has are an interrupted run's
        write_report(db, out, name="paper", force=args.force or args.out is None)
        if not args.paper_only:
            from .beyond import add_section, run_beyond

            extra = run_beyond(db, trials=args.trials, seed=args.seed, workers=args.workers)
            print(f"{db}: {extra['added']} runs added beyond the paper")
            add_section(db, out, seed=args.seed)
    except SettingsConflict as e:  # its advice (--name, --db) is for bench, not reproduce
        raise InputError(
            f"{db} holds a reproduce run made with other settings (experiment "
            f"{e.experiment!r}: another --trials or --seed, or another ncrrt); give another "
            f"--out, or remove {db} to start over (nothing was changed)"
        ) from None
    print(f"report written to {out / 'report.md'} and {out / 'report.html'}")
    return 0


def _cmd_replay(args) -> int:
    import numpy as np

    from .bench import replay

    plot = Path(args.plot) if args.plot else None
    if plot is not None:
        _check_output(plot, args.force, "--plot file")
    sc, result, stored = replay(args.db, args.run_id)
    if plot is not None:
        from .plot import save_plot

        save_plot(sc.map, result, plot)
    same = result.path.shape == stored.shape and np.array_equal(result.path, stored)
    print(f"{sc.name}: {result.summary()}")
    print("replay matches the stored path" if same else "replay DIFFERS from the stored path")
    return 0 if same else 1


COMPILE_NOTICE = (
    "ncrrt: compiling the planner (the first run of a planner takes up to a minute; "
    "the compiled code is cached on disk, so later runs start at once)"
)


@contextmanager
def notice_if_slow(message: str, after: float = 2.0, stream: TextIO | None = None):
    """Write `message` (one line) on `stream` (default stderr) once, if the block is still
    running `after` seconds after it began, and only when `stream` is a terminal: a
    first run's silent compile otherwise looks like a hang, and scripts, pipes and tests
    see nothing."""
    stream = sys.stderr if stream is None else stream
    try:
        tty = stream.isatty()
    except (AttributeError, ValueError):  # a closed or file-like stream
        tty = False
    if not tty:
        yield
        return
    import threading

    def say() -> None:
        with suppress(OSError, ValueError):  # the stream closed meanwhile
            print(message, file=stream, flush=True)

    timer = threading.Timer(after, say)
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        timer.cancel()


def _one_line(e: BaseException) -> str:
    return " ".join(str(e).split()) or type(e).__name__


#: Signals that end a command with exit 130 and one line.
_STOP_SIGNALS = ("SIGINT", "SIGTERM", "SIGHUP")


class _Stopper:
    """SIGINT, SIGTERM and SIGHUP as KeyboardInterrupt in the main thread, for the whole
    of `main`. A signal that arrives while Python runs a callback from C (numba's compiler
    calls some while it compiles or loads the cache) raises there, and C code drops the
    exception ("Exception ignored ..."): the unraisable hook then keeps it off stderr and
    delivers the signal again a moment later, until it lands in ordinary code. Once the
    command's one line is being written (`said`), signals are ignored: the exit code is
    decided, and the line stays the only one."""

    def __init__(self) -> None:
        self.old: dict = {}
        self.signum = signal.SIGINT
        self.active = False
        self.said = False
        self.pending = False
        self.old_hook = None

    def install(self) -> None:
        import threading

        if threading.current_thread() is not threading.main_thread():
            return  # only the main thread may set handlers
        for name in _STOP_SIGNALS:
            sig = getattr(signal, name, None)
            if sig is None or signal.getsignal(sig) is signal.SIG_IGN:
                continue  # an ignored signal (nohup, a background job) stays ignored
            self.old[sig] = signal.signal(sig, self.handle)
        self.old_hook, sys.unraisablehook = sys.unraisablehook, self.unraisable
        self.active = True

    def handle(self, signum, frame):
        if not self.active or self.said:
            return
        self.signum = signum
        raise KeyboardInterrupt

    def unraisable(self, u) -> None:
        if self.active and isinstance(u.exc_value, KeyboardInterrupt):
            if not self.pending:  # one delivery again for any number dropped meanwhile
                import threading

                self.pending = True
                threading.Thread(target=self.again, name="ncrrt-signal", daemon=True).start()
            return
        self.old_hook(u)

    def again(self) -> None:
        import threading
        import time

        time.sleep(0.05)
        self.pending = False
        if not self.active or self.said:
            return
        if hasattr(signal, "pthread_kill"):  # a real signal, so it ends a blocking wait too
            with suppress(OSError, ValueError):
                signal.pthread_kill(threading.main_thread().ident, self.signum)
        else:  # pragma: no cover - Windows
            import _thread

            _thread.interrupt_main(self.signum)

    def restore(self) -> None:
        if not self.active:
            return
        self.active = False
        sys.unraisablehook = self.old_hook
        for sig, handler in self.old.items():
            signal.signal(sig, handler)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line on `argv` (default: sys.argv[1:]); returns the exit code."""
    stopper = _Stopper()
    stopper.install()  # first: a signal at any later instant is one line
    command = None
    try:
        argv = _join_points(sys.argv[1:] if argv is None else list(argv))
        parser = _build_parser()
        args = parser.parse_args(argv)
        command = args.command
        if args.command is None:
            stopper.said = True
            _say(
                f"ncrrt: error: a command is required: {', '.join(_COMMANDS)} "
                "(`ncrrt --help` describes them)"
            )
            return EXIT_BAD_INPUT
        return _main(args, stopper)
    except KeyboardInterrupt:  # before the command ran, or while its error was classified
        if not stopper.said:
            stopper.said = True
            _say(f"ncrrt{' ' + command if command else ''}: interrupted")
        return EXIT_INTERRUPTED
    finally:
        stopper.restore()


def _main(args, stopper: _Stopper) -> int:
    debug = args.debug or os.environ.get("NCRRT_DEBUG", "") not in ("", "0")
    try:
        return _run(args)
    except BrokenPipeError:  # output piped into a program that stopped reading
        with suppress(OSError, ValueError, AttributeError):
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        return 0
    except (Exception, KeyboardInterrupt) as e:
        code, line = _classify(e, args.command)
        if debug and sys.stderr is not None:
            with suppress(OSError, ValueError, AttributeError):
                traceback.print_exception(e)
        stopper.said = True
        _say(line)
        return code


def _classify(e: BaseException, command: str) -> tuple[int, str]:
    """(exit code, the one line for stderr) of an exception that ended `command`."""
    where = f"ncrrt {command}"
    if isinstance(e, InputError):
        return EXIT_BAD_INPUT, f"{where}: error: {_one_line(e)}"
    if isinstance(e, EnvironmentProblem):
        return EXIT_ENVIRONMENT, f"{where}: error: {_one_line(e)}"
    if isinstance(e, KeyboardInterrupt):
        kept = " (the runs stored so far are kept; rerun the same command to resume)"
        return (
            EXIT_INTERRUPTED,
            f"{where}: interrupted{kept if command in ('bench', 'reproduce') else ''}",
        )
    if isinstance(e, MemoryError):
        return EXIT_ENVIRONMENT, f"{where}: error: out of memory (the limits are in the README)"
    if isinstance(e, OSError):
        code = EXIT_BAD_INPUT if e.errno in _INPUT_ERRNOS else EXIT_ENVIRONMENT
        name = f" {e.filename}" if e.filename else ""
        return code, f"{where}: error: cannot use{name}: {e.strerror or _one_line(e)}"
    from .db import as_environment_problem, as_input_error

    env = as_environment_problem(e)
    if env is not None:
        return EXIT_ENVIRONMENT, f"{where}: error: {_one_line(env)}"
    bad = as_input_error(e)
    if bad is not None:
        return EXIT_BAD_INPUT, f"{where}: error: {_one_line(bad)}"
    return EXIT_INTERNAL, (
        f"{where}: internal error: {type(e).__name__}: {_one_line(e)} "
        "(rerun with --debug for the traceback, and please report it)"
    )


def _run(args) -> int:
    commands = {
        "plan": _cmd_plan,
        "info": _cmd_info,
        "planners": _cmd_planners,
        "scenarios": _cmd_scenarios,
        "bench": _cmd_bench,
        "replay": _cmd_replay,
        "report": _cmd_report,
        "reproduce": _cmd_reproduce,
        "arena": _cmd_arena,
        "warmup": _cmd_warmup,
    }
    return commands[args.command](args)


def _cmd_arena(args) -> int:
    from .arena import arena_command

    return arena_command(args)


def _cmd_warmup(args) -> int:
    import os
    import time

    from .warm import warmup

    names = [n.strip() for n in args.planners.split(",") if n.strip()] if args.planners else None
    workers = min(args.workers, os.cpu_count() or 1)
    t0 = time.perf_counter()
    cpu = warmup(names, workers=workers)
    print(
        f"warmup: {len(cpu)} planners ready in {time.perf_counter() - t0:.1f} s "
        f"({sum(cpu.values()):.1f} CPU-s in this process)"
    )
    return 0


_COMMANDS = (
    "plan",
    "info",
    "planners",
    "scenarios",
    "bench",
    "report",
    "reproduce",
    "replay",
    "arena",
    "warmup",
)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
