"""``ncrrt planners``: every registered planner with its schedule and parameters; a grid
search (``lazy-theta``) with what it is instead, since it draws no targets."""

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
            "kind": "search" if getattr(pl, "search", False) else "tree",
            **({"search": _search(pl)} if getattr(pl, "search", False) else {}),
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


def _search(pl) -> dict:
    """What a grid search (`ncrrt.searchplanner.SearchPlanner`) is, in place of the
    targets a tree planner draws: it samples nothing and grows no tree."""
    method = "Lazy Theta*" if pl.any_angle else "octile A*"
    return {
        "method": method,
        "complete": True,
        "paths": "any-angle" if pl.any_angle else "8-connected",
        "spaces": ["grid"],
        "sampler": None,
        "summary": (
            f"a complete {'any-angle ' if pl.any_angle else ''}grid search ({method} over the "
            "cell centres, on the exact cell traversal): no sampler, no tree; a path "
            "whenever one exists, 'infeasible' at once when start and goal are not "
            "connected; grid maps only"
        ),
    }


def run(args) -> int:
    from ..planners import planners

    table = _table()
    if args.json:
        print(json.dumps(table, indent=2))
        return 0
    for name, info in table.items():
        pl = planners()[name]
        if info["kind"] == "search":
            print(f"{name}\n  {info['description']}")
            print(f"  {info['search']['summary']}")
            for pname, default in info["parameters"].items():  # with what each bounds
                print(f"    {pname} = {default}: {pl.parameter_table[pname].doc}")
            continue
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
        _print_parameters(pl, info)
    return 0


def _print_parameters(pl, info: dict) -> None:
    for pname, default in info["parameters"].items():
        sym = pl.parameter_table[pname].symbol
        sym = f" ({sym})" if sym != "-" else ""
        print(f"    {pname}{sym} = {default}")
