"""MovingAI benchmark grids (.map) and query files (.scen), in cells with y down.

A .map file is a header, then ``map``, then `height` rows of `width` characters:
``.``, ``G``, ``S`` are free; ``@``, ``O``, ``T``, ``W`` are blocked. The header holds
``height N`` and ``width N`` (required) and ``type NAME`` (optional: re-headed files
without it are read). The ``map`` line may be left out (several public sets do): the
first line after ``height`` and ``width`` that is one word (not a header line) is then
the first row.
Re-headed files that declare their own characters with ``free CHARS`` /
``obstacle CHARS`` lines are read with those characters added to the sets above. Any
other header line, a row of the wrong length, a wrong row count or a character of neither
set is refused with the line it is on (line numbers count from 1, columns from 0, as in
the file). A line ends in LF or CR LF; blank lines at the end are ignored.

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
from ..limits import MAX_SCEN_BYTES, map_file_bytes
from ..maps import MAX_PIXELS, GridMap
from ._files import brief, read_regular
from .image import row_blocks

FREE = ".GS"
BLOCKED = "@OTW"
#: Lines of a .map header (blank ones included) read before giving up on finding the map.
MAX_HEADER_LINES = 1000


def load_movingai(path: Path, max_pixels: int = MAX_PIXELS) -> GridMap:
    """The MovingAI map at `path` as a GridMap in cells (cell_size 1, origin (0, 0)); a map
    of more than `max_pixels` cells is refused from its header."""
    missing = f"map file not found: {path}"
    data = read_regular(path, "MovingAI map file", map_file_bytes(max_pixels), missing)
    header: dict[str, str] = {}
    free, blocked = set(FREE), set(BLOCKED)
    pos, line_no = 0, 0  # line_no: lines before `pos`
    while True:
        if line_no >= MAX_HEADER_LINES or pos >= len(data):
            raise InputError(
                f"{path}: no 'map' line and no height and width before line {line_no + 1}; "
                "not a MovingAI .map file"
            )
        nl = data.find(b"\n", pos)
        end = len(data) if nl < 0 else nl
        line = data[pos:end].decode("latin-1").strip()
        if line.lower() == "map":
            pos, line_no = end + 1, line_no + 1
            break
        key, _, value = line.partition(" ")
        key, value = key.lower(), value.strip()
        if not line:
            pass
        elif key in ("type", "height", "width") and value:
            header[key] = value
        elif key in ("free", "obstacle") and value:
            (free if key == "free" else blocked).update(value.replace(" ", ""))
        elif "height" in header and "width" in header and not value:
            break  # no 'map' line: this one word (a header line has two) is the first row
        else:
            raise InputError(
                f"{path}, line {line_no + 1}: {brief(line)} is not a MovingAI header line "
                "(type, height, width, free, obstacle), and no 'map' line came before it"
            )
        pos, line_no = end + 1, line_no + 1
    if free & blocked:
        raise InputError(f"{path}: characters {brief(''.join(sorted(free & blocked)))} are both")
    h, w = (_size(path, header, k) for k in ("height", "width"))
    if h * w > max_pixels:
        raise InputError(
            f"{path}: the header says {w} x {h} = {w * h:,} cells, over the limit of "
            f"{max_pixels:,} (pass max_pixels to load a larger map deliberately)"
        )
    grid = _rows(path, data, pos, line_no, h, w)
    lut_free = np.zeros(256, bool)
    lut_known = np.zeros(256, bool)
    lut_free[[ord(c) for c in free if ord(c) < 256]] = True
    lut_known[[ord(c) for c in free | blocked if ord(c) < 256]] = True
    out = np.empty((h, w), dtype=bool)
    for r0, r1 in row_blocks(h, w):
        part = grid[r0:r1]
        bad = ~lut_known[part]
        if bad.any():
            r, c = (int(v) for v in np.argwhere(bad)[0])
            ch = chr(part[r, c])
            raise InputError(
                f"{path}, line {line_no + 1 + r0 + r}: character {ch!r} at column {c} is "
                f"neither free ({''.join(sorted(free))[:40]}) nor blocked "
                f"({''.join(sorted(blocked))[:40]})"
            )
        out[r0:r1] = ~lut_free[part]
    out.setflags(write=False)  # its own: GridMap need not copy it
    return GridMap(out, source=str(path), units="cells")


def _rows(path: Path, data: bytes, pos: int, line_no: int, h: int, w: int) -> np.ndarray:
    """The h x w characters (uint8) of the rows from byte `pos` (line `line_no` + 1): each
    row one line of w characters ending in LF or CR LF; blank lines at the end ignored."""
    last = len(data.rstrip(b" \t\r\n"))  # the last row ends at the line end after this
    end = data.find(b"\n", last)
    end = len(data) if end < 0 else end
    body = np.frombuffer(data, dtype=np.uint8)[pos : max(pos, end)]
    nl = np.flatnonzero(body == 10)
    n_rows = len(nl) + 1 if len(body) else 0
    if n_rows != h:
        raise InputError(f"{path}: the header says height {h}, the map has {n_rows} rows")
    starts = np.concatenate(([0], nl + 1))
    ends = np.concatenate((nl, [len(body)]))
    cr = np.zeros(h, dtype=bool)
    has = ends > starts
    cr[has] = body[ends[has] - 1] == 13
    lengths = ends - starts - cr
    wrong = np.flatnonzero(lengths != w)
    if len(wrong):
        k = int(wrong[0])
        raise InputError(
            f"{path}, line {line_no + 1 + k}: row of {int(lengths[k])} characters, the header "
            f"says width {w}"
        )
    if h == 1:
        return body[:w].reshape(1, w)
    stride = int(starts[1])
    if np.all(np.diff(starts) == stride):  # the same line end on every row: a view
        return np.lib.stride_tricks.as_strided(body, (h, w), (stride, 1), writeable=False)
    keep = np.ones(len(body), dtype=bool)
    keep[nl] = False
    keep[(ends - 1)[cr]] = False
    return body[keep].reshape(h, w)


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
        raise InputError(f"{path}: scen version {brief(' '.join(version))} is not 1 or 1.0")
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
            raise InputError(f"{path}, line {n}: fields must be numbers: {brief(bad)}") from None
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
        raise InputError(f"{path}: {key} must be a positive integer, got {brief(v)}")
    return n


def _read_lines(path: Path) -> list[str]:
    data = read_regular(path, "MovingAI scen file", MAX_SCEN_BYTES, f"scen file not found: {path}")
    return data.decode("latin-1").splitlines()
