"""Success and narrow-route fraction of every built-in planner on the C-space scenarios
(issue 11's closing table). Run by hand:

    python benchmarks/records/cspace_routes.py --db cspace.db --trials 20 --workers 2

It runs the bench (`ncrrt.bench.bench`, resumable: a second call adds only missing
trials; the same as ``ncrrt bench --scenarios arm-slot-2 arm-slot-4 arm-gap-7
piano-door --planners <all 18> --name cspace``) and prints, per scenario and planner,
solved runs / runs and short-route paths / solved runs, read from the database. Each
scenario's iteration budget is its own (`params` in its JSON), else the planner's
default; step and radius as `suggested_params`. `--only-table` prints the table of an
existing database without running anything.
"""

from __future__ import annotations

import argparse

from ncrrt import db as dbmod
from ncrrt.bench import bench
from ncrrt.planners import BUILTIN
from ncrrt.scenario import CSPACE


def table(path: str, name: str) -> str:
    con = dbmod.open_for_reading(path)
    try:
        exps = [e for e in dbmod.experiments(con) if e["bench"] == name]
        cells: dict[tuple[str, str], list[int]] = {}
        for e in exps:
            for planner, solved, _len, route, *_ in dbmod.report_rows(con, e["id"]):
                c = cells.setdefault((e["scenario"], planner), [0, 0, 0])
                c[0] += 1
                c[1] += int(bool(solved))
                c[2] += int(bool(solved) and route == dbmod.ROUTES.index("short"))
    finally:
        con.close()
    scen = [s for s in CSPACE if any(k[0] == s for k in cells)]
    rows = ["| planner | " + " | ".join(scen) + " |", "|---" * (len(scen) + 1) + "|"]
    for p in BUILTIN:
        out = []
        for s in scen:
            n, ok, short = cells.get((s, p), (0, 0, 0))
            out.append(f"{ok}/{n} ok, short {short}/{ok}" if n else "-")
        rows.append(f"| {p} | " + " | ".join(out) + " |")
    return "\n".join(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--db", default="cspace.db")
    ap.add_argument("--name", default="cspace")
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--workers", type=int, default=-1)
    ap.add_argument("--only-table", action="store_true")
    args = ap.parse_args()
    if not args.only_table:
        bench(
            args.db,
            scenarios=list(CSPACE),
            planners=list(BUILTIN),
            trials=args.trials,
            workers=args.workers,
            name=args.name,
        )
    print("success (solved/runs) and short route (short/solved) per scenario and planner")
    print(table(args.db, args.name))


if __name__ == "__main__":
    main()
