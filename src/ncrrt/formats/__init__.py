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
) -> GridMap:
    """Load an occupancy grid; the loader is chosen by the file's suffix.

    - ``.yaml`` / ``.yml``: a ROS map_server / nav2 map (`ncrrt.formats.ros`): world units
      (metres), y up. Unknown space is blocked unless ``unknown_free=True``.
    - ``.map``: a MovingAI map (`ncrrt.formats.movingai`): cells, y down.
    - anything else: an image (`ncrrt.formats.image`, PNG, PGM, BMP, JPEG): a pixel is an
      obstacle when its grey level (0 = black, 1 = white) is below `threshold` (default
      0.5), or at or above it with ``invert=True``; `cell_size` and `origin` set units.
    - a 2-D array: a boolean array is taken as is (True = obstacle; ``invert=True``: True
      = free). Any other array is refused unless `threshold` is given, and then read as
      grey levels: uint8 / 255, uint16 / 65535, floats as they are (they must lie in
      [0, 1]). This is the rule that keeps a 255 = free image from being read inverted.

    ``robot_radius`` (world units) inflates the obstacles (`GridMap.inflate`). Every
    problem with the input is an `InputError` naming the file and what is wrong.
    """
    if isinstance(source, GridMap):
        return source.inflate(robot_radius) if robot_radius else source
    if threshold is not None and not (0.0 < float(threshold) <= 1.0):
        raise InputError(f"threshold must be in (0, 1], got {threshold}")
    if isinstance(source, np.ndarray) or (
        not isinstance(source, (str, os.PathLike)) and hasattr(source, "__array__")
    ):
        blocked = fimage.array_blocked(np.asarray(source), threshold, invert)
        m = GridMap(blocked, cell_size=cell_size, origin=origin)
    elif isinstance(source, (str, os.PathLike)):
        path = Path(source)
        suffix = path.suffix.lower()
        image_args = threshold is not None or invert or cell_size != 1.0
        if suffix in (".yaml", ".yml", ".map") and (image_args or tuple(origin) != (0, 0)):
            raise InputError(
                f"{path}: threshold, invert, cell_size and origin are for images; "
                f"a {suffix} map file carries its own"
            )
        if unknown_free and suffix not in (".yaml", ".yml"):
            raise InputError(f"{path}: unknown_free is for ROS maps (.yaml), which mark unknown")
        if suffix in (".yaml", ".yml"):
            from .ros import load_ros

            m = load_ros(path, unknown_free=unknown_free, max_pixels=max_pixels)
        elif suffix == ".map":
            from .movingai import load_movingai

            m = load_movingai(path)
        else:
            t = 0.5 if threshold is None else float(threshold)
            m = fimage.load_image(path, t, invert, cell_size, origin, max_pixels)
    else:
        raise InputError(f"a map must be a map file or a 2-D array, got {type(source).__name__}")
    return m.inflate(robot_radius) if robot_radius else m
