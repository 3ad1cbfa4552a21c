"""Benchmark scenarios: a map, a start, a goal, the channel regions of the short route;
or a map and many queries (start/goal pairs).

C-space scenarios (``"kind": "arm"`` or ``"footprint"``, see `CSPACE` and
scripts/make_cspace_scenarios.py; cars: ``"dubins"`` or ``"reeds_shepp"`` with a
``turning_radius``, `CAR` and scripts/make_car_scenarios.py) give a space instead of a
map: `Scenario.map` is then an `ArmSpace`, `FootprintSpace`, `DubinsSpace` or
`ReedsSheppSpace`, start and goal are configurations, and channels are workspace
rectangles the arm's tip or the footprint's centre must pass (`route_of`).

The four scenarios of the paper's experiment ship with the package (drawn by
scripts/make_scenarios.py, SPEC section 7). A user's scenario is a JSON file::

    {"map": "my_map.png", "start": [x, y], "goal": [x, y],
     "channels": [[x0, y0, x1, y1], ...], "description": "..."}

with the map path relative to the JSON file; channels are optional. A *query scenario*
replaces start and goal with one of these sources of queries (points in the map's
units; a bench runs every query with every seed):

- ``"queries": [[sx, sy, gx, gy], ...]``: the pairs themselves;
- ``"scen": "file.scen"``: a MovingAI query file, planned from cell centres. Its map is
  the one each row names, relative to the .scen's folder, unless ``"map"`` is given;
  ``"buckets": [b, ...]`` keeps the queries of those buckets and ``"max_queries": n``
  keeps n of them evenly spread through the file (file order);
- ``"random_queries": {"count": n, "seed": s}``: n pairs of free cell centres in one
  free component (4-connected, `scipy.ndimage.label`), drawn from the seed: start and
  goal at least a tenth of the map's diagonal apart.

Optional ``"params"`` (an object of planner parameters, e.g. ``{"max_iterations":
10000}``) are the scenario's own values: each must be a parameter some planner takes, of
that parameter's type and range (checked when the scenario loads); a planner gets those
it takes, under what the user sets (``--set``, ``--step``, ...). Optional
``"robot_radius"`` inflates the map and ``"unknown_free"`` reads a ROS map's
unknown space as free. A .scen row gives its bucket and optimal length; for the other
sources the optimum is `ncrrt.routes.shortest_route`'s (16-connected, at most 2.7%
above the any-angle optimum) and the bucket the optimum in tenths of the map's diagonal,
floor(10 x optimum / diagonal), so buckets mean the same on maps of any size or unit.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from . import limits
from .errors import InputError
from .formats import load_map
from .maps import GridMap
from .routes import passes_through

SHIPPED = ("scenario1", "scenario2", "scenario3", "scenario4")
#: Configuration-space scenarios (scripts/make_cspace_scenarios.py): arms and a piano.
#: Car scenarios (scripts/make_car_scenarios.py): Dubins and Reeds-Shepp footprints.
CAR = ("car-parallel-park", "car-doorway-turn", "car-aisle-uturn", "car-map-radius")
CSPACE = ("arm-slot-2", "arm-slot-4", "arm-gap-7", "piano-door", *CAR)
QUERY_SOURCES = ("queries", "scen", "random_queries")


@dataclass(frozen=True)
class Query:
    """One start/goal pair of a query scenario, in the map's units. `index` is the row of
    the .scen file (counted from 0) or the position in the list; `bucket` and
    `optimal_length` are the .scen's, or None until `Scenario.optimum` computes them."""

    index: int
    start: tuple[float, float]
    goal: tuple[float, float]
    bucket: int | None = None
    optimal_length: float | None = None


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
    queries: list[Query] = field(default_factory=list)
    query_source: str | None = None
    #: the scenario's own planner parameters (its JSON's ``params``), checked
    params: dict[str, Any] = field(default_factory=dict)
    _optima: dict = field(default_factory=dict, repr=False)

    @property
    def is_query_scenario(self) -> bool:
        """True for a map with a list of queries rather than one start and goal."""
        return bool(self.queries)

    def query(self, index: int) -> Query:
        """The query of `index` (its .scen row or list position)."""
        for q in self.queries:
            if q.index == index:
                return q
        raise InputError(f"scenario {self.name} has no query {index}")

    def optimum(self, q: Query) -> tuple[int | None, float | None]:
        """(bucket, optimal length) of query `q`: the .scen's, else computed by
        `ncrrt.routes.shortest_route`, with bucket floor(10 x optimum / the map's
        diagonal) (None, None when no route joins them)."""
        if q.optimal_length is not None:
            return q.bucket, q.optimal_length
        key = (q.start, q.goal)
        if key not in self._optima:
            from .routes import shortest_route

            length, _ = shortest_route(self.map, q.start, q.goal)
            if math.isfinite(length):
                diag = math.hypot(*(self.map.hi - self.map.lo))
                self._optima[key] = (math.floor(10.0 * length / diag), length)
            else:
                self._optima[key] = (None, None)
        return self._optima[key]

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
        None for no path or a scenario without channels (SPEC section 5). In a C-space
        scenario the channels are workspace rectangles and the path followed is the
        space's `route_points` (the arm's tip, the footprint's reference point)."""
        if len(path) == 0 or not self.channels:
            return None
        pts = self.map.route_points(path) if hasattr(self.map, "route_points") else path
        return "short" if all(passes_through(pts, c) for c in self.channels) else "long"

    def route_by_length(self, length: float) -> str | None:
        """The paper's classification, by the length threshold."""
        t = self.length_threshold
        if t is None or not math.isfinite(length):
            return None
        return "short" if length < t else "long"


def _map_of(meta: dict, map_path: Path, source: str) -> GridMap:
    radius = meta.get("robot_radius", 0.0)
    unknown = meta.get("unknown_free", False)
    if not isinstance(radius, (int, float)) or isinstance(radius, bool) or radius < 0:
        raise InputError(f"scenario {source}: robot_radius must be a number >= 0")
    if not isinstance(unknown, bool):
        raise InputError(f"scenario {source}: unknown_free must be true or false")
    kw = {"unknown_free": True} if unknown else {}
    return load_map(map_path, robot_radius=float(radius), **kw)


def _cspace_scenario(meta: dict, base: Path, name: str, source: str) -> Scenario:
    """An arm (``"kind": "arm"``: links, base, joints, polygons, discs, optional map) or a
    footprint (``"kind": "footprint"``: map, cell_size, footprint) scenario."""
    from .cspace import ArmSpace, DiscObstacle, FootprintSpace

    try:
        kind = meta["kind"]
        start = tuple(float(v) for v in meta["start"])
        goal = tuple(float(v) for v in meta["goal"])
        if kind == "arm":
            obstacles: list = [*meta.get("polygons", [])]
            obstacles += [DiscObstacle(*map(float, d)) for d in meta.get("discs", [])]
            if "map" in meta:
                obstacles.append(
                    load_map(base / meta["map"], cell_size=float(meta.get("cell_size", 1.0)))
                )
            space: Any = ArmSpace(
                meta["links"],
                meta.get("base", (0.0, 0.0)),
                meta.get("joints", "wrap"),
                obstacles,
                route_joint=meta.get("route_joint"),
            )
        elif kind == "footprint":
            m = load_map(base / meta["map"], cell_size=float(meta.get("cell_size", 1.0)))
            space = FootprintSpace(m, meta["footprint"])
        elif kind in ("dubins", "reeds_shepp"):  # a car: footprint and turning radius
            from .car import DubinsSpace, ReedsSheppSpace

            m = load_map(base / meta["map"], cell_size=float(meta.get("cell_size", 1.0)))
            if kind == "dubins":
                space = DubinsSpace(m, meta["footprint"], meta["turning_radius"])
            else:
                space = ReedsSheppSpace(
                    m,
                    meta["footprint"],
                    meta["turning_radius"],
                    reverse_cost=meta.get("reverse_cost", 1.0),
                    cusp_penalty=meta.get("cusp_penalty", 0.0),
                )
        else:
            raise InputError(
                f"scenario {source}: kind must be arm, footprint, dubins or reeds_shepp, "
                f"got {kind!r}"
            )
    except (KeyError, TypeError, ValueError) as e:
        raise InputError(
            f"scenario {source}: a C-space scenario needs kind, start, goal and its space ({e})"
        ) from None
    if len(start) != space.dim or len(goal) != space.dim:
        raise InputError(f"scenario {source}: start and goal need {space.dim} coordinates")
    params = _params(meta, source)
    space.suggested = dict(params)
    channels = [tuple(float(v) for v in c) for c in meta.get("channels", [])]
    if any(len(c) != 4 for c in channels):
        raise InputError(f"scenario {source}: a channel is [x0, y0, x1, y1]")
    return Scenario(
        name=str(meta.get("name", name)),
        map=space,  # type: ignore[arg-type]
        start=start,  # type: ignore[arg-type]
        goal=goal,  # type: ignore[arg-type]
        channels=channels,  # type: ignore[arg-type]
        description=str(meta.get("description", "")),
        source=source,
        params=params,
    )


def _params(meta: dict, source: str) -> dict[str, Any]:
    """The scenario's ``params``, each the parameter of some registered planner and
    coerced and checked by that parameter's declaration; {} when absent."""
    from .planners import planners

    params = meta.get("params", {})
    if not isinstance(params, dict):
        raise InputError(
            f"scenario {source}: params must be an object of planner parameters, "
            f'e.g. {{"max_iterations": 5000}}'
        )
    table: dict[str, Any] = {}
    for pl in planners().values():
        for name, decl in pl.parameter_table.items():
            table.setdefault(name, decl)
    out: dict[str, Any] = {}
    for name, value in params.items():
        if name not in table:
            import difflib

            near = difflib.get_close_matches(name, sorted(table), n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise InputError(f"scenario {source}: params: no planner takes {name!r}{hint}")
        decl = table[name]
        if value is None and decl.default is None:
            out[name] = None
            continue
        if isinstance(value, (dict, list)) or (decl.kind is not str and isinstance(value, str)):
            from .params import _kind_name

            raise InputError(
                f"scenario {source}: params: parameter {name} must be "
                f"{_kind_name(decl.kind)}, got {json.dumps(value)[:40]}"
            )
        try:
            out[name] = decl.coerce(value)
        except InputError as e:
            raise InputError(f"scenario {source}: params: {e}") from None
    return out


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
    if "kind" in meta:
        return _cspace_scenario(meta, base, name, source)
    kinds = [k for k in QUERY_SOURCES if k in meta]
    if kinds:
        return _query_scenario(meta, base, name, source, kinds)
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
        map=_map_of(meta, map_path, source),
        start=start,  # type: ignore[arg-type]
        goal=goal,  # type: ignore[arg-type]
        channels=channels,  # type: ignore[arg-type]
        description=str(meta.get("description", "")),
        short_route_length=lengths["short_route_length"],
        long_route_length=lengths["long_route_length"],
        source=source,
        params=_params(meta, source),
    )


def _query_scenario(meta: dict, base: Path, name: str, source: str, kinds: list[str]) -> Scenario:
    """A map with queries: from a list, a MovingAI .scen or random reachable pairs."""
    if len(kinds) > 1:
        raise InputError(f"scenario {source}: give one of {', '.join(kinds)}, not several")
    if "start" in meta or "goal" in meta or "channels" in meta:
        raise InputError(f"scenario {source}: {kinds[0]} replaces start, goal and channels")
    kind = kinds[0]
    params = _params(meta, source)
    if kind != "scen" and ("buckets" in meta or "max_queries" in meta):
        raise InputError(f"scenario {source}: buckets and max_queries select .scen queries")
    if kind == "scen":
        from .formats.movingai import check_query, read_scen

        scen = base / str(meta["scen"])
        rows = _select(read_scen(scen), meta, source)
        if "map" in meta:
            map_path = base / str(meta["map"])
        else:
            names = {q.map for q in rows}
            if len(names) > 1:
                raise InputError(
                    f"{scen}: the chosen queries name several maps ({', '.join(sorted(names))}); "
                    "give the map (--map)"
                )
            map_path = scen.parent / names.pop()
        m = _map_of(meta, map_path, source)
        for q in rows:
            check_query(q, m, scen)
            for what, p in (("start", q.start), ("goal", q.goal)):
                if not m.is_free(p):
                    inflated = f" (inflated by {m.robot_radius:g})" if m.robot_radius else ""
                    raise InputError(
                        f"{scen}: query {q.index}: {what} cell {tuple(int(v) for v in p)} is "
                        f"blocked on {m.source}{inflated}"
                    )
        queries = [Query(q.index, q.start, q.goal, q.bucket, q.optimal_length) for q in rows]
        label = name if "name" in meta else scen.stem.removesuffix(".map")
    else:
        if "map" not in meta:
            raise InputError(f"scenario {source}: a query scenario needs its map")
        m = _map_of(meta, base / str(meta["map"]), source)
        label = name if "name" in meta else Path(str(meta["map"])).stem
        if kind == "queries":
            queries = _listed(meta["queries"], m, source)
        else:
            queries = _random(meta["random_queries"], m, source)
    limits.check_queries(len(queries), what=f"scenario {source}: the number of queries")
    return Scenario(
        name=str(meta.get("name", label)),
        map=m,
        start=queries[0].start,
        goal=queries[0].goal,
        description=str(meta.get("description", "")),
        source=source,
        queries=queries,
        query_source=kind,
        params=params,
    )


def _select(rows: list, meta: dict, source: str) -> list:
    """The .scen rows `meta` keeps: its buckets, then `max_queries` evenly spread."""
    buckets = meta.get("buckets")
    if buckets is not None:
        if not isinstance(buckets, list) or not all(
            isinstance(b, int) and not isinstance(b, bool) and b >= 0 for b in buckets
        ):
            raise InputError(f"scenario {source}: buckets must be a list of integers >= 0")
        have = sorted({q.bucket for q in rows})
        absent = [b for b in buckets if b not in have]
        if absent:
            raise InputError(
                f"scenario {source}: no queries in bucket(s) {', '.join(map(str, absent))}; "
                f"the .scen has buckets {have[0]} to {have[-1]}"
            )
        rows = [q for q in rows if q.bucket in set(buckets)]
    n = meta.get("max_queries")
    if n is not None:
        if not isinstance(n, int) or isinstance(n, bool) or n < 1:
            raise InputError(f"scenario {source}: max_queries must be a positive integer")
        if n < len(rows):
            pick = np.linspace(0, len(rows) - 1, n).round().astype(int)
            rows = [rows[i] for i in pick]
    return rows


def _listed(items, m: GridMap, source: str) -> list[Query]:
    if not isinstance(items, list) or not items:
        raise InputError(f"scenario {source}: queries must be a non-empty list")
    out = []
    for i, q in enumerate(items):
        try:
            vals = [float(v) for v in q]
        except (TypeError, ValueError):
            vals = []
        if len(vals) != 4 or not all(math.isfinite(v) for v in vals):
            raise InputError(f"scenario {source}: query {i} must be [sx, sy, gx, gy], got {q}")
        start, goal = (vals[0], vals[1]), (vals[2], vals[3])
        for what, p in (("start", start), ("goal", goal)):
            if not m.is_free(p):
                raise InputError(f"scenario {source}: query {i}: {what} {p} is not free")
        out.append(Query(i, start, goal))
    return out


def random_queries(m: GridMap, count: int, seed: int) -> list[Query]:
    """`count` start/goal pairs of free cell centres, each pair in one free component
    (4-connected, as `GridMap.info` counts them), at least a tenth of the map's diagonal
    apart, drawn by ``numpy.random.default_rng(seed)``: the same seed, the same pairs."""
    from scipy import ndimage

    labels, n = ndimage.label(~m.blocked)
    free = np.flatnonzero(labels.ravel())
    if n == 0 or len(free) < 2:
        raise InputError(f"{m.source}: too few free cells for random queries")
    by_label = np.argsort(labels.ravel()[free], kind="stable")
    sizes = np.bincount(labels.ravel()[free], minlength=n + 1)
    starts = np.concatenate([[0], np.cumsum(sizes[1:])])
    sorted_free = free[by_label]
    rng = np.random.default_rng(seed)
    apart = 0.1 * math.hypot(*(m.hi - m.lo))
    out: list[Query] = []
    tries = 0
    while len(out) < count:
        tries += 1
        if tries > 1000 * count:
            raise InputError(
                f"{m.source}: cannot find {count} pairs of free points {apart:g} {m.units} "
                "apart in one component"
            )
        a = int(rng.choice(free))
        lab = int(labels.ravel()[a])
        lo = starts[lab - 1]
        b = int(sorted_free[lo + rng.integers(sizes[lab])])
        pa = m.cell_center(a % m.cols, a // m.cols)
        pb = m.cell_center(b % m.cols, b // m.cols)
        if math.dist(pa, pb) >= apart:
            out.append(Query(len(out), pa, pb))
    return out


def _random(spec, m: GridMap, source: str) -> list[Query]:
    ok = isinstance(spec, dict) and set(spec) <= {"count", "seed"}
    count, seed = (spec.get("count"), spec.get("seed", 0)) if ok else (None, None)
    for v in (count, seed):
        if not isinstance(v, int) or isinstance(v, bool) or v < 0:
            ok = False
    if not ok or count < 1:
        raise InputError(
            f'scenario {source}: random_queries must be {{"count": n >= 1, "seed": s >= 0}}'
        )
    limits.check_queries(count, what=f"scenario {source}: random_queries count")
    return random_queries(m, count, seed)


_CACHE: dict[str, Scenario] = {}


def load_scenario(name_or_path: str | Path) -> Scenario:
    """A shipped scenario by name ("scenario1".."scenario4") or a user's JSON file."""
    key = str(name_or_path)
    if key in _CACHE:
        return _CACHE[key]
    if key.startswith("{"):  # an inline scenario (a bench's --scen): paths absolute
        try:
            meta = json.loads(key)
        except json.JSONDecodeError as e:
            raise InputError(f"bad inline scenario {key!r}: {e}") from None
        sc = _from_meta(meta, Path("/"), "queries", key)
    elif key in SHIPPED or key in CSPACE:
        folder = resources.files("ncrrt") / "scenarios"
        with resources.as_file(folder) as base:
            meta = json.loads((base / f"{key}.json").read_text())
            sc = _from_meta(meta, base, key, key)
    else:
        path = Path(key)
        if not path.exists():
            raise InputError(
                f"unknown scenario {key!r}: not one of {', '.join(SHIPPED + CSPACE)} and no "
                "such file"
            )
        if path.is_dir():
            raise InputError(f"scenario {key!r} is a folder, not a scenario JSON file")
        from . import limits
        from .formats._files import read_regular

        try:  # a regular file under the size cap: never a device or a FIFO
            data = read_regular(path, "scenario file", limits.MAX_SCENARIO_BYTES)
            meta = json.loads(data.decode("utf-8"))
        except UnicodeDecodeError:
            raise InputError(f"scenario file {path} is not UTF-8 text") from None
        except (OSError, ValueError, RecursionError) as e:  # ValueError: bad JSON
            raise InputError(f"cannot read scenario file {path}: {e}") from None
        if not isinstance(meta, dict):
            raise InputError(f"scenario file {path} must hold a JSON object")
        sc = _from_meta(meta, path.parent, path.stem, str(path))
    _CACHE[key] = sc
    return sc


def scenarios(cspace: bool = False) -> dict[str, Scenario]:
    """The paper's four shipped scenarios by name; with `cspace`, every shipped scenario
    (the C-space ones, `CSPACE`, after them)."""
    return {n: load_scenario(n) for n in (SHIPPED + CSPACE if cspace else SHIPPED)}
