"""Map file loaders, one module per format; `ncrrt.load_map` picks one by file suffix.

- `ros`: ROS map_server / nav2 YAML + image (.yaml, .yml): metres, y up.
- `movingai`: MovingAI benchmark grids (.map) and their query files (.scen): cells, y down.
- `image`: grey or colour images (PNG, PGM, BMP, JPEG) and arrays: pixels, y down.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..maps import MAX_PIXELS, GridMap
from . import image as fimage
from ._files import brief
from .image import MidGreyWarning

__all__ = ["MidGreyWarning", "load_map"]


def load_map(
    source,
    *,
    threshold: float | None = None,
    invert: bool = False,
    cell_size: float = 1.0,
    origin: tuple[float, float] = (0.0, 0.0),
    max_pixels: int = MAX_PIXELS,
    unknown_free: bool = False,
    robot_radius: float = 0.0,
    trinary: bool = False,
    free_thresh: float | None = None,
    occupied_thresh: float | None = None,
) -> GridMap:
    """Load an occupancy grid; the loader is chosen by the file's suffix.

    - ``.yaml`` / ``.yml``: a ROS map_server / nav2 map (`ncrrt.formats.ros`): world units
      (metres), y up. Unknown space is blocked unless ``unknown_free=True``.
    - ``.map``: a MovingAI map (`ncrrt.formats.movingai`): cells, y down.
    - anything else: an image (`ncrrt.formats.image`, PNG, PGM, BMP, JPEG): a pixel is an
      obstacle when its grey level (0 = black, 1 = white) is below `threshold` (default
      0.5), or at or above it with ``invert=True``; `cell_size` and `origin` set units.
      A map that is largely mid-grey read as free gives a `MidGreyWarning`.
    - a 2-D array: a boolean array is taken as is (True = obstacle; ``invert=True``: True
      = free). Any other array is refused unless `threshold` (or the trinary rule) is
      given, and then read as grey levels: uint8 / 255, uint16 / 65535, floats as they
      are (they must lie in [0, 1]). This keeps a 255 = free image from being read
      inverted.

    Images and grey arrays may be read by map_server's trinary rule instead of the
    threshold: ``trinary=True``, or giving `free_thresh` or `occupied_thresh` (the other
    keeps map_server's default, 0.196 and 0.65). The occupancy of a pixel is
    p = 1 - grey (p = grey with ``invert``, as map_server's ``negate``); it is occupied
    when p > occupied_thresh, free when p < free_thresh, otherwise unknown; occupied and
    unknown pixels are obstacles, unknown ones free with ``unknown_free=True``. (The grey
    level is the one the threshold rule reads, luminance for colour; a ROS map's own
    image is read by map_server's rule, the mean of the channels.)

    `max_pixels` caps the cells of an image or .map file, checked from its header before
    decoding (the file's size is capped in proportion, `ncrrt.limits`). Map files must
    be regular files (not a device or a FIFO).

    ``robot_radius`` (world units) inflates the obstacles (`GridMap.inflate`). Every
    problem with the input is an `InputError` naming the file and what is wrong.
    """
    if isinstance(source, GridMap):
        return source.inflate(robot_radius) if robot_radius else source
    rule = _grey_rule(threshold, invert, trinary, free_thresh, occupied_thresh, unknown_free)
    uses_trinary = rule is not None and rule.trinary
    if isinstance(source, np.ndarray) or (
        not isinstance(source, (str, os.PathLike)) and hasattr(source, "__array__")
    ):
        if unknown_free and not uses_trinary:
            raise InputError("unknown_free is for ROS maps and the trinary rule (trinary=True)")
        arr = np.asarray(source)
        blocked = fimage.array_blocked(arr, rule, invert)
        if not np.may_share_memory(blocked, arr):  # made here: GridMap need not copy it
            blocked.setflags(write=False)
        m = GridMap(blocked, cell_size=cell_size, origin=origin)
    elif isinstance(source, (str, os.PathLike)):
        path = Path(source)
        suffix = path.suffix.lower()
        image_args = rule is not None or invert or cell_size != 1.0
        if suffix in (".yaml", ".yml", ".map") and (image_args or tuple(origin) != (0, 0)):
            raise InputError(
                f"{path}: threshold, invert, the trinary rule, cell_size and origin are for "
                f"images; a {suffix} map file carries its own"
            )
        if unknown_free and suffix not in (".yaml", ".yml") and not uses_trinary:
            raise InputError(
                f"{path}: unknown_free is for ROS maps (.yaml) and the trinary rule "
                "(trinary=True), which mark unknown"
            )
        if suffix in (".yaml", ".yml"):
            from .ros import load_ros

            m = load_ros(path, unknown_free=unknown_free, max_pixels=max_pixels)
        elif suffix == ".map":
            from .movingai import load_movingai

            m = load_movingai(path, max_pixels=max_pixels)
        else:
            m = fimage.load_image(
                path, rule or fimage.GreyRule(invert=invert), cell_size, origin, max_pixels
            )
    else:
        raise InputError(f"a map must be a map file or a 2-D array, got {type(source).__name__}")
    return m.inflate(robot_radius) if robot_radius else m


def _grey_rule(threshold, invert, trinary, free_thresh, occupied_thresh, unknown_free):
    """The GreyRule the options name, or None when they name none (no threshold and no
    trinary rule: a boolean array, or a map file that carries its own)."""
    trinary = bool(trinary) or free_thresh is not None or occupied_thresh is not None
    if trinary and threshold is not None:
        raise InputError(
            "give either threshold or the trinary rule (trinary, free_thresh, "
            "occupied_thresh), not both"
        )
    if trinary:
        return fimage.GreyRule(
            invert=bool(invert),
            trinary=True,
            free_thresh=_as_float("free_thresh", free_thresh, fimage.FREE_THRESH),
            occupied_thresh=_as_float("occupied_thresh", occupied_thresh, fimage.OCCUPIED_THRESH),
            unknown_free=bool(unknown_free),
        )
    if threshold is None:
        return None
    return fimage.GreyRule(threshold=_as_float("threshold", threshold, 0.5), invert=bool(invert))


def _as_float(name: str, value, default: float) -> float:
    if value is None:
        return default
    if isinstance(value, bool):
        raise InputError(f"{name} must be a number, got {brief(value)}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a number, got {brief(value)}") from None
