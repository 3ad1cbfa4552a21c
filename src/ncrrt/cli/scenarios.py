"""``ncrrt scenarios``: the shipped benchmark scenarios and their spaces."""

from __future__ import annotations

import json
from pathlib import Path

from ._common import check_output


def add(sub) -> None:
    sc = sub.add_parser(
        "scenarios",
        help="list the shipped benchmark scenarios",
        description="List every shipped benchmark scenario with its space: the paper's four "
        "image scenarios (SPEC section 7) and the configuration-space ones (arms, a piano, "
        "cars).",
    )
    sc.add_argument(
        "--picture",
        metavar="FILE",
        help="draw the paper's four scenarios to FILE (.png/.svg/.pdf; the paper's Figure 7)",
    )
    sc.add_argument("--force", action="store_true", help="overwrite an existing --picture file")
    sc.add_argument("--json", action="store_true", help="print JSON")


def _space_of(space) -> dict:
    """What kind of space a scenario plans in."""
    from ..cspace import ArmSpace, FootprintSpace
    from ..maps import GridMap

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
    if hasattr(space, "turning_radius"):  # a car (ncrrt.car): a footprint on curves
        m = space.map
        return {
            "kind": "car",
            "dim": 3,
            "curves": space.curve_kind.replace("_", "-"),
            "turning_radius": float(space.turning_radius),
            "cols": m.cols,
            "rows": m.rows,
            "cell_size": float(m.cell_size),
            "units": m.units,
        }
    if isinstance(space, FootprintSpace):
        m = space.map
        return {
            "kind": "footprint",
            "dim": 3,
            "cols": m.cols,
            "rows": m.rows,
            "cell_size": float(m.cell_size),
            "units": m.units,
        }
    return {"kind": type(space).__name__, "dim": int(space.dim)}


def _space_text(d: dict) -> str:
    if d["kind"] == "grid":
        return f"grid map {d['cols']} x {d['rows']} {d['units']}"
    if d["kind"] == "arm":
        return f"arm of {d['links']} links, {d['dim']}-D joint space"
    if d["kind"] == "footprint":
        return f"footprint (x, y, heading) on {_cells(d)}"
    if d["kind"] == "car":
        return (
            f"car (x, y, heading) on {d['curves']} curves of turning radius "
            f"{d['turning_radius']:g}, on {_cells(d)}"
        )
    return f"{d['kind']}, {d['dim']}-D"


def _cells(d: dict) -> str:
    size = f", cells of {d['cell_size']:g}" if d["cell_size"] != 1.0 else ""
    return f"a {d['cols']} x {d['rows']}-cell map{size}"


def _pt(p) -> str:
    return "(" + ", ".join(f"{v:g}" for v in p) + ")"


def run(args) -> int:
    from ..scenario import SHIPPED, scenarios

    table = scenarios(cspace=True)
    if args.picture:
        path = Path(args.picture)
        check_output(path, args.force, "--picture file")
        from ..plot import save_scenarios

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
    for n, d in listing.items():
        parts = [f"start {_pt(d['start'])}", f"goal {_pt(d['goal'])}"]
        for key in ("short", "long"):
            if d[f"{key}_route_length"] is not None:
                parts.append(f"{key} route {d[f'{key}_route_length']:.0f}")
        if d["params"]:
            parts.append("params " + ", ".join(f"{k}={v}" for k, v in d["params"].items()))
        print(f"{n} ({_space_text(d['space'])}): {', '.join(parts)}\n  {d['description']}")
    return 0
