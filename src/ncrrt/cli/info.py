"""``ncrrt info``: a map's size, units, free space and suggested parameters."""

from __future__ import annotations

import json

from ._common import image_options, load


def add(sub) -> None:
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
    image_options(inf)
    inf.add_argument("--json", action="store_true", help="print JSON")


def run(args) -> int:
    from ..defaults import default_planner, describe_default

    m = load(args)
    info = {**m.info(), "default_planner": default_planner(m), "default": describe_default(m)}
    if args.json:
        print(json.dumps(info, indent=2))
        return 0
    u = info["units"]
    w, h = info["cols"] * info["cell_size"], info["rows"] * info["cell_size"]
    ox, oy = info["origin"]
    sug = ", ".join(f"{k} {v:g}" for k, v in info["suggested_params"].items())
    if u == "cells":  # a map without world units (MovingAI, an image without a scale)
        size = f"{info['cols']} x {info['rows']} cells"
    else:
        size = (
            f"{info['cols']} x {info['rows']} cells of {info['cell_size']:g} {u} "
            f"({w:g} x {h:g} {u})"
        )
    print(
        f"{info['source']}: {size}, origin ({ox:g}, {oy:g}), y {'up' if info['y_up'] else 'down'}"
    )
    if info["robot_radius"]:
        print(f"inflated by a robot radius of {info['robot_radius']:g} {u}")
    print(
        f"free: {100 * info['free_fraction']:.1f}% of cells, in {info['components']} "
        f"component(s) (4-connected); the largest holds "
        f"{100 * info['largest_component']:.1f}% of the free cells"
    )
    print(f"suggested: {sug or 'the paper defaults (pixel map)'}")
    d = info["default"]
    print(
        f"default planner: {', then '.join(d['planners'])}, within {d['max_time']:g} s ({d['why']})"
    )
    return 0
