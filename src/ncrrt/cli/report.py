"""``ncrrt report``: the tables and figures of a results database."""

from __future__ import annotations

from ._common import default_help


def add(sub) -> None:
    rr = sub.add_parser(
        "report",
        help="the paper's tables and figures from a results database",
        description="Write report.md, a self-contained report.html and the PNG figures from "
        "a results database made by `ncrrt bench`.",
    )
    rr.add_argument("db", metavar="DB")
    rr.add_argument("--out", default="report", metavar="DIR", help=default_help("output folder"))
    rr.add_argument("--name", help="the bench to report (default: the only one)")
    rr.add_argument("--force", action="store_true", help="overwrite a report already in DIR")


def run(args) -> int:
    from ..report import write_report

    out = write_report(args.db, args.out, name=args.name, force=args.force)
    print(f"report written to {out / 'report.md'} and {out / 'report.html'}")
    return 0
