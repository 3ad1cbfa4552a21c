"""MovingAI benchmark grids (.map) and query files (.scen), in cells with y down.

A .map file is a header, then ``map``, then `height` rows of `width` characters:
``.``, ``G``, ``S`` are free; ``@``, ``O``, ``T``, ``W`` are blocked. The header holds
``height N`` and ``width N`` (required) and ``type NAME`` (optional: re-headed files
without it are read). Re-headed files that declare their own characters with
``free CHARS`` / ``obstacle CHARS`` lines are read with those characters added to the
sets above. Any other header line, a row of the wrong length, a wrong row count or a
character of neither set is refused with the line it is on.

A .scen file is ``version 1`` (or 1.0), then one query a line: bucket, map, map width,
map height, start x, start y, goal x, goal y, optimal length (tab-separated; plain
whitespace is accepted when the map name has no spaces). x is the column, y the row,
(0, 0) the top-left cell; the planner starts and ends at the cell centres (x + 0.5,
y + 0.5), as the MovingAI benchmarks do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..maps import GridMap

FREE = ".GS"
BLOCKED = "@OTW"


def load_movingai(path: Path) -> GridMap:
    """The MovingAI map at `path` as a GridMap in cells (cell_size 1, origin (0, 0))."""
    lines = _read_lines(path)
    header: dict[str, str] = {}
    free, blocked = set(FREE), set(BLOCKED)
    i = 0
    while i < len(lines) and lines[i].strip().lower() != "map":
        line = lines[i].strip()
        i += 1
        if not line:
            continue
        key, _, value = line.partition(" ")
        key, value = key.lower(), value.strip()
        if key in ("type", "height", "width"):
            header[key] = value
        elif key in ("free", "obstacle") and value:
            (free if key == "free" else blocked).update(value.replace(" ", ""))
        else:
            raise InputError(
                f"{path}, line {i}: {line!r} is not a MovingAI header line (type, height, "
                "width, free, obstacle), and no 'map' line came before it"
            )
    if i == len(lines):
        raise InputError(f"{path}: no 'map' line; not a MovingAI .map file")
    if free & blocked:
        raise InputError(f"{path}: characters {''.join(sorted(free & blocked))} are both")
    h, w = (_size(path, header, k) for k in ("height", "width"))
    rows = [r.rstrip("\r\n") for r in lines[i + 1 :]]
    while rows and not rows[-1].strip():
        rows.pop()
    if len(rows) != h:
        raise InputError(f"{path}: the header says height {h}, the map has {len(rows)} rows")
    for k, r in enumerate(rows):
        if len(r) != w:
            raise InputError(
                f"{path}, line {i + 2 + k}: row of {len(r)} characters, the header says width {w}"
            )
    try:
        grid = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8).reshape(h, w)
    except UnicodeEncodeError:
        raise InputError(f"{path}: non-ASCII characters in the map") from None
    lut_free = np.zeros(256, bool)
    lut_known = np.zeros(256, bool)
    lut_free[[ord(c) for c in free]] = True
    lut_known[[ord(c) for c in free | blocked]] = True
    bad = ~lut_known[grid]
    if bad.any():
        r, c = (int(v) for v in np.argwhere(bad)[0])
        raise InputError(
            f"{path}, line {i + 2 + r}: character {chr(grid[r, c])!r} at column {c} is "
            f"neither free ({''.join(sorted(free))}) nor blocked ({''.join(sorted(blocked))})"
        )
    return GridMap(~lut_free[grid], source=str(path), units="cells")


@dataclass(frozen=True)
class ScenQuery:
    """One MovingAI query: cell indices as in the file; `start` / `goal` are the cell
    centres the planner uses."""

    index: int
    bucket: int
    map: str
    width: int
    height: int
    start_x: int
    start_y: int
    goal_x: int
    goal_y: int
    optimal_length: float

    @property
    def start(self) -> tuple[float, float]:
        return (self.start_x + 0.5, self.start_y + 0.5)

    @property
    def goal(self) -> tuple[float, float]:
        return (self.goal_x + 0.5, self.goal_y + 0.5)


def read_scen(path: str | Path) -> list[ScenQuery]:
    """Every query of the .scen file at `path`, in file order (`index` counts from 0)."""
    path = Path(path)
    lines = _read_lines(path)
    body = [(n + 1, ln) for n, ln in enumerate(lines) if ln.strip()]
    if not body or body[0][1].split()[0].lower() != "version":
        raise InputError(f"{path}: a .scen file starts with 'version 1'")
    version = body[0][1].split()[1:]
    if version not in (["1"], ["1.0"]):
        raise InputError(f"{path}: scen version {' '.join(version)!r} is not 1 or 1.0")
    out: list[ScenQuery] = []
    for n, line in body[1:]:
        f = line.rstrip("\r\n").split("\t") if "\t" in line else line.split()
        if len(f) != 9:
            raise InputError(f"{path}, line {n}: a query has 9 fields, this line {len(f)}")
        try:
            ints = [int(v) for v in (f[0], *f[2:8])]
            opt = float(f[8])
        except ValueError:
            bad = line.strip()
            raise InputError(f"{path}, line {n}: fields must be numbers: {bad!r}") from None
        if min(ints) < 0 or not math.isfinite(opt) or opt < 0:
            raise InputError(f"{path}, line {n}: negative or non-finite field")
        b, w, h, sx, sy, gx, gy = ints
        if not (sx < w and gx < w and sy < h and gy < h):
            raise InputError(f"{path}, line {n}: start or goal outside the {w} x {h} map")
        out.append(ScenQuery(len(out), b, f[1].strip(), w, h, sx, sy, gx, gy, opt))
    if not out:
        raise InputError(f"{path}: no queries")
    return out


def check_query(q: ScenQuery, m: GridMap, scen: str | Path) -> None:
    """An InputError unless the query's map size is the map's (the MovingAI rule of
    scaling a map to the query's size is not followed)."""
    if (q.width, q.height) != (m.cols, m.rows):
        raise InputError(
            f"{scen}: query {q.index} is for a {q.width} x {q.height} map; "
            f"{m.source} is {m.cols} x {m.rows}"
        )


def _size(path: Path, header: dict, key: str) -> int:
    v = header.get(key)
    if v is None:
        raise InputError(f"{path}: no '{key}' line in the MovingAI header")
    try:
        n = int(v)
    except ValueError:
        n = 0
    if n < 1:
        raise InputError(f"{path}: {key} must be a positive integer, got {v!r}")
    return n


def _read_lines(path: Path) -> list[str]:
    if not path.exists():
        raise InputError(f"map file not found: {path}")
    if path.is_dir():
        raise InputError(f"path is a folder, not a file: {path}")
    try:
        return path.read_text(encoding="latin-1").splitlines()
    except OSError as e:
        raise InputError(f"cannot read {path}: {e}") from None
