"""``ncrrt reproduce``: the paper's bench, its report and the section beyond the paper."""

from __future__ import annotations

from pathlib import Path

from ..errors import EnvironmentProblem, InputError
from ._common import count, default_help, note_workers, worker_options


def add(sub) -> None:
    rq = sub.add_parser(
        "reproduce",
        help="bench with the paper's parameters, then report, in one command",
        description="Run the paper's experiment (4 scenarios x 5 planners, the paper's "
        "parameters as read in SPEC section 3) and write the report, then a 'beyond the "
        "paper' section: every built-in planner at K = 1500 and at an equal collision-check "
        "budget (skip it with --paper-only). Without --out, writes "
        "to ./reproduce, or ./reproduce-2, -3, ... when that holds a report already.",
    )
    rq.add_argument("--trials", type=count, default=100, help="trials per scenario and planner")
    rq.add_argument("--out", metavar="DIR", help="output folder for the database and report")
    rq.add_argument("--seed", type=count, default=0, help=default_help("root seed"))
    worker_options(rq)
    rq.add_argument("--force", action="store_true", help="overwrite a report already in DIR")
    rq.add_argument(
        "--paper-only",
        action="store_true",
        help="skip the 'beyond the paper' section (every built-in planner, equal check budgets)",
    )


def _folder(args) -> Path:
    """The output folder, made: --out, else ./reproduce or the first ./reproduce-K
    without a report."""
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
    return out


def run(args) -> int:
    from ..bench import bench
    from ..db import SettingsConflict
    from ..report import write_report

    out = _folder(args)
    db = out / "results.db"
    note_workers(args)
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
            from ..beyond_paper import add_section, run_beyond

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
