"""Benchmark scenarios: a map, a start, a goal, the channel regions of the short route.

The four scenarios of the paper's experiment ship with the package (drawn by
scripts/make_scenarios.py, SPEC section 7). A user's scenario is a JSON file::

    {"map": "my_map.png", "start": [x, y], "goal": [x, y],
     "channels": [[x0, y0, x1, y1], ...], "description": "..."}

with the map path relative to the JSON file; channels are optional.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from .errors import InputError
from .maps import GridMap, load_map
from .routes import passes_through

SHIPPED = ("scenario1", "scenario2", "scenario3", "scenario4")


@dataclass(eq=False)
class Scenario:
    """One planning problem of a benchmark, with what tells its two routes apart."""

    name: str
    map: GridMap
    start: tuple[float, float]
    goal: tuple[float, float]
    channels: list[tuple[float, float, float, float]] = field(default_factory=list)
    description: str = ""
    short_route_length: float | None = None
    long_route_length: float | None = None
    source: str | None = None

    @property
    def length_threshold(self) -> float | None:
        """The paper's way: a path shorter than this is short. The paper read its
        threshold off each histogram; stored runs use the shortest length any long-route
        path can have (the long reference length less its 2.7% grid bound), so a path
        below it cannot have taken the long route. The report also reads a threshold off
        each scenario's histogram (Otsu's method)."""
        if self.long_route_length is None:
            return None
        return self.long_route_length / 1.027

    def route_of(self, path: np.ndarray) -> str | None:
        """ "short" when the path passes through every channel region, else "long";
        None for no path or a scenario without channels (SPEC section 5)."""
        if len(path) == 0 or not self.channels:
            return None
        return "short" if all(passes_through(path, c) for c in self.channels) else "long"

    def route_by_length(self, length: float) -> str | None:
        """The paper's classification, by the length threshold."""
        t = self.length_threshold
        if t is None or not math.isfinite(length):
            return None
        return "short" if length < t else "long"


def _from_meta(meta: dict, base: Path, name: str, source: str) -> Scenario:
    try:
        map_path = base / meta["map"]
        start = tuple(float(v) for v in meta["start"])
        goal = tuple(float(v) for v in meta["goal"])
    except (KeyError, TypeError, ValueError) as e:
        raise InputError(
            f"scenario {source}: needs map, start [x, y] and goal [x, y] ({e})"
        ) from None
    if len(start) != 2 or len(goal) != 2:
        raise InputError(f"scenario {source}: start and goal must be [x, y]")
    channels = []
    for c in meta.get("channels", []):
        if len(c) != 4:
            raise InputError(f"scenario {source}: a channel is [x0, y0, x1, y1], got {c}")
        channels.append(tuple(float(v) for v in c))
    return Scenario(
        name=str(meta.get("name", name)),
        map=load_map(map_path),
        start=start,  # type: ignore[arg-type]
        goal=goal,  # type: ignore[arg-type]
        channels=channels,  # type: ignore[arg-type]
        description=str(meta.get("description", "")),
        short_route_length=meta.get("short_route_length"),
        long_route_length=meta.get("long_route_length"),
        source=source,
    )


_CACHE: dict[str, Scenario] = {}


def load_scenario(name_or_path: str | Path) -> Scenario:
    """A shipped scenario by name ("scenario1".."scenario4") or a user's JSON file."""
    key = str(name_or_path)
    if key in _CACHE:
        return _CACHE[key]
    if key in SHIPPED:
        folder = resources.files("ncrrt") / "scenarios"
        with resources.as_file(folder) as base:
            meta = json.loads((base / f"{key}.json").read_text())
            sc = _from_meta(meta, base, key, key)
    else:
        path = Path(key)
        if not path.exists():
            raise InputError(
                f"unknown scenario {key!r}: not one of {', '.join(SHIPPED)} and no such file"
            )
        try:
            meta = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError) as e:
            raise InputError(f"cannot read scenario file {path}: {e}") from None
        if not isinstance(meta, dict):
            raise InputError(f"scenario file {path} must hold a JSON object")
        sc = _from_meta(meta, path.parent, path.stem, str(path))
    _CACHE[key] = sc
    return sc


def scenarios() -> dict[str, Scenario]:
    """The shipped scenarios by name."""
    return {n: load_scenario(n) for n in SHIPPED}
