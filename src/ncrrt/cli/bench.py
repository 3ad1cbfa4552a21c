"""``ncrrt bench``: scenarios x planners x trials into a results database."""

from __future__ import annotations

import math

from ..errors import InputError
from ._common import count, default_help, note_workers, worker_options


def add(sub) -> None:
    from ..bench import SUITES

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
        help=f"planner names (default: {SUITES['paper']} planners, --suite paper)",
    )
    which.add_argument(
        "--suite",
        choices=tuple(SUITES),
        help="a named planner set: "
        + "; ".join(f"'{name}' ({what})" for name, what in SUITES.items()),
    )
    _query_options(bn)
    bn.add_argument(
        "--trials",
        type=count,
        default=100,
        help="trials per scenario and planner (with queries: seeds per query)",
    )
    bn.add_argument("--seed", type=count, default=0, help=default_help("root seed"))
    worker_options(bn)
    bn.add_argument("--db", default="results.db", help=default_help("SQLite database"))
    bn.add_argument("--name", default="bench", help=default_help("experiment name"))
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


def _query_options(bn) -> None:
    """--scen, --map, --queries, --buckets, --random-queries, --robot-radius."""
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
        type=count,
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


def _buckets(text: str | None) -> list[int] | None:
    """--buckets B1,B2,... as integers >= 0 (None when not given)."""
    if text is None:
        return None
    try:
        buckets = [int(b) for b in text.split(",")]
    except ValueError:
        buckets = [-1]
    if any(b < 0 for b in buckets):
        raise InputError(f"--buckets takes B1,B2,... (integers >= 0), got {text!r}")
    return buckets


def _query_scenarios(args) -> list[str]:
    """The scenario keys that --scen / --random-queries ask for ([] when neither)."""
    from ..bench import random_scenario, scen_scenario

    if args.scen is not None and args.random_queries is not None:
        raise InputError("give either --scen or --random-queries, not both")
    if args.scen is None and (args.queries is not None or args.buckets is not None):
        raise InputError("--queries and --buckets select queries of --scen FILE")
    if args.queries is not None and args.queries < 1:
        raise InputError(f"--queries must be a positive integer, got {args.queries}")
    if args.random_queries is not None:  # refused at once: no query is drawn
        from ..limits import check_queries

        if args.random_queries < 1:
            raise InputError(f"--random-queries must be positive, got {args.random_queries}")
        check_queries(args.random_queries, args.trials, what="--random-queries")
    if not (math.isfinite(args.robot_radius) and args.robot_radius >= 0):
        raise InputError(f"--robot-radius must be a number >= 0, got {args.robot_radius}")
    if args.scen is not None:
        return [
            scen_scenario(
                args.scen,
                map=args.map,
                queries=args.queries,
                buckets=_buckets(args.buckets),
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


def run(args) -> int:
    from ..bench import DEFAULT_PLANNERS, bench, suite_planners, suite_settings
    from ..scenario import SHIPPED

    note_workers(args)
    queries = _query_scenarios(args)
    planners = args.planners or (suite_planners(args.suite) if args.suite else DEFAULT_PLANNERS)
    out = bench(
        args.db,
        scenarios=[*queries, *(args.scenarios or [])] or SHIPPED,
        planners=planners,
        trials=args.trials,
        seed=args.seed,
        workers=args.workers,
        settings=[*(suite_settings(args.suite) if args.suite else ()), *(args.set or ())],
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
