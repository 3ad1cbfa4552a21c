"""Limits checked before any work starts: a run that cannot finish, or would need more
memory than allowed, is refused with its cause named.

`check_run(space, planner, params)` is called by `ncrrt.plan` once the parameters are
resolved (and by `ncrrt bench` for every scenario and planner before the first trial).
What it refuses:

- **lengths**: ``step`` and ``radius`` at most `LENGTH_FACTOR` times the diagonal of the
  space (larger values mean nothing more, and keep every coordinate finite);
- **grids**: a cell size whose inverse, or whose map extent, is not a finite number, or
  that is too small to tell neighbouring cells apart at the map's coordinates
  (``cell_size >= |coordinate| * 2**-32``);
- **memory**: the run's arrays (tree, nearest-neighbour index, path, scratch buffers, the
  target trace) plus, with ``narrow_test="map"``, the narrowness map's disc kernel and
  FFT of (H + 4R) x (W + 4R) cells with R = radius / cell_size, above `memory_limit()`
  (2 GiB by default; environment variable ``NCRRT_MEMORY_LIMIT``, e.g. ``8G``);
- **work**: more than `work_limit()` worst-case point checks in the target draws
  (10**10 by default, about a minute and a half; ``NCRRT_WORK_LIMIT``): iterations that
  use the cluster test x ``narrow_attempts`` x ``cluster_size``, plus goal-zoom
  iterations x ``zoom_attempts``.

A bench is refused (`check_queries`, before a query is drawn or a run starts) when a
query scenario has more than `MAX_QUERIES` queries, or when queries x trials of one
scenario exceed `MAX_RUNS` (the seeds alone would take minutes to draw).

Ranges of single parameters (``max_iterations <= 10**8``, ``cluster_size <= 10**6``,
...) are declared with the parameters themselves (`ncrrt.params`).

**Files** a loader reads (`ncrrt.formats`) must be regular files (never a device, FIFO
or socket) no larger than: `MAX_YAML_BYTES` for a ROS map YAML, `MAX_SCEN_BYTES` for a
MovingAI .scen, `MAX_SCENARIO_BYTES` for a scenario JSON, and for an image or a MovingAI
.map a size proportional to the pixel limit (`image_file_bytes`, `map_file_bytes`); the
size is checked before a byte is read.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Mapping
from typing import Any

from .errors import InputError

#: ``step`` and ``radius`` may be at most this many times the diagonal of the space.
LENGTH_FACTOR = 1000.0
#: Default memory limit of one run, in bytes (``NCRRT_MEMORY_LIMIT`` overrides it).
DEFAULT_MEMORY_LIMIT = 2 * 1024**3
#: Default limit of worst-case point checks in the target draws (``NCRRT_WORK_LIMIT``).
DEFAULT_WORK_LIMIT = 10**10
#: Largest iteration budget, trial count or attempt count a parameter may take.
MAX_ITERATIONS = 10**8
MAX_ATTEMPTS = 10**6
MAX_TRIALS = 100_000
#: Largest number of queries of one query scenario, and of runs (queries x trials) of one
#: scenario in a bench.
MAX_QUERIES = 100_000
MAX_RUNS = 1_000_000
#: Largest integer any parameter may hold (the compiled loop's integers are int64).
MAX_INT = 2**62
#: Bytes per map cell of a picture (`check_plot`).
PLOT_BYTES_PER_CELL = 4

#: Largest ROS map YAML file: a map's YAML is a few lines, and PyYAML's pure-Python parser
#: (the one that survives deep nesting) takes about a second for 64 KiB of short items.
MAX_YAML_BYTES = 64 * 1024
#: Largest MovingAI .scen file: about 100,000 queries, read in about a second.
MAX_SCEN_BYTES = 8 * 1024**2
#: Largest scenario JSON file.
MAX_SCENARIO_BYTES = 16 * 1024**2


def image_file_bytes(max_pixels: int) -> int:
    """Largest image file read when images of up to `max_pixels` pixels are allowed: 16
    bytes a pixel (an uncompressed 16-bit RGBA image is 8; an ASCII PGM up to 6) + 16 MiB."""
    return 16 * int(max_pixels) + 16 * 1024**2


def map_file_bytes(max_pixels: int) -> int:
    """Largest MovingAI .map file read when maps of up to `max_pixels` cells are allowed:
    a cell is one byte, a row's line end two (rows of one cell: 3 bytes a cell) + 1 MiB."""
    return 3 * int(max_pixels) + 1024**2


_UNITS = {"": 1, "K": 1024, "M": 1024**2, "G": 1024**3, "T": 1024**4}


def _env_amount(var: str, default: int, units: bool) -> int | None:
    """The limit in environment variable `var` (None: no limit), or `default`."""
    text = os.environ.get(var, "").strip()
    if not text:
        return default
    if text.lower() in ("none", "off", "unlimited"):
        return None
    m = re.fullmatch(r"([0-9]*\.?[0-9]+(?:[eE][0-9]+)?)\s*([KMGT]?)i?B?", text, re.IGNORECASE)
    if m is None or (m.group(2) and not units):
        raise InputError(
            f"environment variable {var}={text!r} must be a number"
            + (" of bytes, optionally with K, M, G or T" if units else "")
            + ", or 'none'"
        )
    value = float(m.group(1)) * _UNITS[m.group(2).upper()]
    if not math.isfinite(value):
        raise InputError(f"environment variable {var}={text!r} is not a finite number")
    return int(value)


def memory_limit() -> int | None:
    """The memory limit of one run, in bytes: ``NCRRT_MEMORY_LIMIT`` (a number of bytes,
    optionally with K, M, G or T, powers of 1024; ``none`` for no limit) or 2 GiB."""
    return _env_amount("NCRRT_MEMORY_LIMIT", DEFAULT_MEMORY_LIMIT, True)


def work_limit() -> int | None:
    """The limit of worst-case point checks in a run's target draws: ``NCRRT_WORK_LIMIT``
    (``none`` for no limit) or 10**10."""
    return _env_amount("NCRRT_WORK_LIMIT", DEFAULT_WORK_LIMIT, False)


def _size(n: float) -> str:
    for unit, k in (("TiB", 1024**4), ("GiB", 1024**3), ("MiB", 1024**2), ("KiB", 1024)):
        if n >= k:
            return f"{n / k:.3g} {unit}"
    return f"{n:.0f} bytes"


def _diagonal(space: Any) -> float:
    lo = [float(v) for v in space.lo]
    hi = [float(v) for v in space.hi]
    return math.hypot(*(h - low for low, h in zip(lo, hi, strict=True)))


def _check_grid(space: Any) -> None:
    """A cell size that keeps every cell coordinate finite and distinguishable."""
    cs = float(space.cell_size)
    ox, oy = (float(v) for v in space.origin)
    inv = 1.0 / cs if cs > 0 else math.inf
    ext = cs * max(space.cols, space.rows)
    if not (math.isfinite(inv) and math.isfinite(ext) and math.isfinite(ox + ext + oy + ext)):
        raise InputError(
            f"cell_size {cs:g} of a {space.cols} x {space.rows} map gives coordinates that "
            "are not finite numbers"
        )
    mag = max(abs(ox), abs(oy), abs(ox + ext), abs(oy + ext))
    if cs < mag * 2.0**-32:
        raise InputError(
            f"cell_size {cs:g} is too small for coordinates of size {mag:g}: neighbouring "
            "cells could not be told apart (cell_size must be at least 2**-32 times the "
            "largest coordinate of the map)"
        )


def estimate_memory(
    space: Any, planner: Any, params: Mapping[str, Any], *, record_targets: bool = False
) -> dict[str, float]:
    """Bytes one run of `planner` with resolved `params` on `space` allocates, by part:
    ``tree`` (nodes, parents, the nearest-neighbour index, the path and the result's
    copies), ``scratch`` (the sample buffers), ``trace`` (with `record_targets`) and
    ``narrowness`` (the narrowness map, when a sampler computes it). Floats, so that
    absurd parameters give a large number instead of an overflow."""
    from .maps import GridMap

    d = int(space.dim)
    cap = float(params["max_iterations"]) + 2.0
    parts: dict[str, float] = {"tree": cap * (64.0 * d + 80.0)}
    rows = 2.0
    if not isinstance(space, GridMap) and hasattr(space, "resolution"):  # not arm, footprint
        res = params.get("resolution") or space.resolution
        rows = max(rows, math.ceil(min(float(params["step"]) / float(res), 1e300)) + 2.0)
    pairs = planner.slots(params)
    names = {s.name for _, s in pairs}
    if "narrow-cluster" in names:
        rows = max(rows, float(params["cluster_size"]) + 1.0)
    parts["scratch"] = (rows + 1.0) * (8.0 * d + 1.0)
    parts["trace"] = cap * (16.0 * d + 80.0) if record_targets else 0.0
    parts["narrowness"] = 0.0
    if "narrow-map" in names and isinstance(space, GridMap):
        parts["narrowness"] = narrowness_bytes(
            space.rows, space.cols, float(params["radius"]) / float(space.cell_size)
        )
    return parts


def narrowness_bytes(rows: int, cols: int, r: float) -> float:
    """Peak bytes of the narrowness map of a rows x cols grid at radius `r` cells: the
    supersampled disc kernel ((2R + 1) x 8)**2 doubles, then the FFT convolution over
    (rows + 4R) x (cols + 4R) cells (two complex spectra, their product, the real
    result, the padded grid) and the outputs, R = ceil(r + 1/2)."""
    R = math.ceil(min(r, 1e150) + 0.5)
    n = 2.0 * R + 1.0
    disc = 64.0 * n * n * 8.0 + 64.0 * n * n
    s0, s1 = rows + 4.0 * R, cols + 4.0 * R
    spectra = 3.0 * 16.0 * s0 * (s1 // 2 + 1)
    fft = 8.0 * (rows + 2.0 * R) * (cols + 2.0 * R) + spectra + 8.0 * s0 * s1 + 8.0 * n * n
    return max(disc, fft) + 24.0 * rows * cols


def estimate_work(planner: Any, params: Mapping[str, Any]) -> float:
    """Worst-case point checks of the target draws of one run: for each schedule slot the
    iterations that use it times the checks one draw may make (the cluster test:
    ``narrow_attempts * cluster_size``; the zoom box: ``zoom_attempts``; otherwise 1)."""
    k = float(params["max_iterations"])
    total = 0.0
    for slot, s in planner.slots(params):
        if slot.every is not None:
            calls = k / float(params[slot.every])
        elif slot.prob_param is not None:
            calls = k * float(params[slot.prob_param])
        else:
            calls = k
        if s.name == "narrow-cluster":
            per = float(params["narrow_attempts"]) * float(params["cluster_size"])
        elif s.name == "goal-zoom":
            per = float(params["zoom_attempts"])
        else:
            per = 1.0
        total += calls * per
    return total


def check_run(
    space: Any,
    planner: Any,
    params: Mapping[str, Any],
    *,
    record_targets: bool = False,
    memory_limit_bytes: int | None = -1,
    work_limit_checks: int | None = -1,
) -> None:
    """Refuse, with an `InputError` naming the cause, a run that cannot finish or would
    exceed a limit (see the module docs). `space` is a `GridMap` or `BoxSpace`,
    `planner` a `Planner`, `params` its resolved parameters. The limits default to
    `memory_limit()` and `work_limit()`; None means no limit."""
    from .maps import GridMap

    if isinstance(space, GridMap):
        _check_grid(space)
    diag = _diagonal(space)
    if not (math.isfinite(diag) and diag > 0):
        raise InputError(f"the space's diagonal is {diag:g}: its bounds must be finite")
    units = f" {space.units}" if isinstance(space, GridMap) else ""
    for name in ("step", "radius", "resolution"):
        v = params.get(name)
        if v is None:
            continue
        v = float(v)
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"parameter {name} must be a finite number > 0, got {v!r}")
        if v > LENGTH_FACTOR * diag:
            raise InputError(
                f"parameter {name} = {v:g} is more than {LENGTH_FACTOR:g} times the "
                f"diagonal of the space ({diag:.4g}{units}); use at most {LENGTH_FACTOR * diag:.4g}"
            )
    for name, v in params.items():
        if isinstance(v, int) and not isinstance(v, bool) and not -MAX_INT <= v <= MAX_INT:
            raise InputError(f"parameter {name} = {v} is out of range (at most 2**62)")
    limit = memory_limit() if memory_limit_bytes == -1 else memory_limit_bytes
    if limit is not None:
        parts = estimate_memory(space, planner, params, record_targets=record_targets)
        total = sum(parts.values())
        if total > limit:
            big = max(parts, key=parts.__getitem__)
            cause = {
                "tree": f"the tree of max_iterations = {params['max_iterations']}",
                "scratch": "the sample buffers (cluster_size, or step / resolution)",
                "trace": "the target trace of record_targets",
                "narrowness": (
                    f"the narrowness map of narrow_test=map at radius {params.get('radius')} "
                    f"({float(params.get('radius', 0)) / float(getattr(space, 'cell_size', 1)):.4g}"
                    " cells)"
                ),
            }[big]
            raise InputError(
                f"this run would need about {_size(total)} of memory, mostly for {cause}; "
                f"the limit is {_size(limit)} (set NCRRT_MEMORY_LIMIT to change it)"
            )
    wlimit = work_limit() if work_limit_checks == -1 else work_limit_checks
    if wlimit is not None:
        work = estimate_work(planner, params)
        if work > wlimit:
            raise InputError(
                f"this run could make up to {work:.3g} point checks in its target draws "
                "(max_iterations / alpha x narrow_attempts x cluster_size, or zoom_attempts); "
                f"the limit is {wlimit:.3g} (set NCRRT_WORK_LIMIT to change it)"
            )


def check_queries(count: int, trials: int = 1, what: str = "queries") -> None:
    """Refuse a query scenario of more than `MAX_QUERIES` queries, or a bench of more
    than `MAX_RUNS` runs (`count` queries x `trials`) on one scenario, before any work."""
    if count > MAX_QUERIES:
        raise InputError(f"{what} must be at most {MAX_QUERIES:_}, got {count:_}")
    if count * trials > MAX_RUNS:
        raise InputError(
            f"{count:_} queries x {trials:_} trials is {count * trials:_} runs of one scenario; "
            f"the limit is {MAX_RUNS:_} (fewer queries or trials)"
        )


def check_plot(space: Any) -> None:
    """Refuse a picture of a map whose drawing would exceed the memory limit."""
    from .maps import GridMap

    limit = memory_limit()
    if limit is None or not isinstance(space, GridMap):
        return
    need = PLOT_BYTES_PER_CELL * float(space.rows) * float(space.cols)
    if need > limit:
        raise InputError(
            f"drawing this {space.cols} x {space.rows} map would need about {_size(need)} "
            f"of memory; the limit is {_size(limit)} (set NCRRT_MEMORY_LIMIT to change it)"
        )


def effective_workers(requested: int, force: bool = False) -> int:
    """Worker processes to start for `requested` (-1: every core): at most the cores this
    process may run on, unless `force`."""
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    cores = max(1, cores or 1)
    if requested == -1:
        return cores
    return requested if force else min(requested, cores)
