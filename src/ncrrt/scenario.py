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


def _numbers(value: object, n: int, what: str, source: str) -> tuple[float, ...]:
    """`value` as `n` finite numbers, or an InputError naming `what`."""
    ok = isinstance(value, (list, tuple)) and len(value) == n
    ok = ok and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    try:
        out = tuple(float(v) for v in value) if ok else ()  # type: ignore[union-attr]
    except OverflowError:
        ok, out = False, ()
    if not ok or not all(math.isfinite(v) for v in out):
        shown = json.dumps(value)[:60] if _jsonable(value) else repr(value)[:60]
        raise InputError(f"scenario {source}: {what} must be {n} finite numbers, got {shown}")
    return out


def _jsonable(value: object) -> bool:
    try:
        json.dumps(value)
    except (TypeError, ValueError):
        return False
    return True


def _from_meta(meta: dict, base: Path, name: str, source: str) -> Scenario:
    if not all(k in meta for k in ("map", "start", "goal")) or not isinstance(meta["map"], str):
        raise InputError(
            f"scenario {source}: needs map, start [x, y] and goal [x, y] (map: a file name)"
        )
    map_path = base / meta["map"]
    start = _numbers(meta.get("start"), 2, "start [x, y]", source)
    goal = _numbers(meta.get("goal"), 2, "goal [x, y]", source)
    chans = meta.get("channels", [])
    if not isinstance(chans, list):
        raise InputError(f"scenario {source}: channels must be a list of [x0, y0, x1, y1]")
    channels = [_numbers(c, 4, "a channel [x0, y0, x1, y1]", source) for c in chans]
    lengths = {}
    for key in ("short_route_length", "long_route_length"):
        v = meta.get(key)
        if v is not None:
            v = _numbers([v], 1, key, source)[0]
            if v <= 0:
                raise InputError(f"scenario {source}: {key} must be > 0, got {v:g}")
        lengths[key] = v
    for key in ("name", "description"):
        if key in meta and not isinstance(meta[key], str):
            raise InputError(f"scenario {source}: {key} must be a string")
    return Scenario(
        name=str(meta.get("name", name)),
        map=load_map(map_path),
        start=start,  # type: ignore[arg-type]
        goal=goal,  # type: ignore[arg-type]
        channels=channels,  # type: ignore[arg-type]
        description=str(meta.get("description", "")),
        short_route_length=lengths["short_route_length"],
        long_route_length=lengths["long_route_length"],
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
        if path.is_dir():
            raise InputError(f"scenario {key!r} is a folder, not a scenario JSON file")
        try:
            meta = json.loads(path.read_text(encoding="utf-8"))
        except UnicodeDecodeError:
            raise InputError(f"scenario file {path} is not UTF-8 text") from None
        except (OSError, ValueError, RecursionError) as e:  # ValueError: bad JSON
            raise InputError(f"cannot read scenario file {path}: {e}") from None
        if not isinstance(meta, dict):
            raise InputError(f"scenario file {path} must hold a JSON object")
        sc = _from_meta(meta, path.parent, path.stem, str(path))
    _CACHE[key] = sc
    return sc


def scenarios() -> dict[str, Scenario]:
    """The shipped scenarios by name."""
    return {n: load_scenario(n) for n in SHIPPED}
