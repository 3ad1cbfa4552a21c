"""``ncrrt planners``: every registered planner with its schedule and parameters."""

from __future__ import annotations

import json


def add(sub) -> None:
    ps = sub.add_parser("planners", help="list planners with their parameters and defaults")
    ps.add_argument("--json", action="store_true", help="print JSON")


def _table() -> dict:
    from ..planners import planners

    table = {}
    for name, pl in planners().items():
        table[name] = {
            "description": pl.description,
            "family": pl.family.name,
            "schedule": [
                {
                    "sampler": s.sampler if isinstance(s.sampler, str) else s.sampler.name,
                    **({"every": s.every} if s.every else {}),
                    **({"prob": s.prob_param} if s.prob_param else {}),
                }
                for s in pl.schedule
            ],
            "parameters": pl.parameters(),
        }
    return table


def run(args) -> int:
    from ..planners import planners

    table = _table()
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
