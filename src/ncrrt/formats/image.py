"""Images and arrays as occupancy grids (pixels, y down)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..maps import GridMap

if TYPE_CHECKING:
    from PIL import Image


def load_image(
    path: Path,
    threshold: float,
    invert: bool,
    cell_size: float,
    origin: tuple[float, float],
    max_pixels: int,
) -> GridMap:
    """A map from an image file: obstacle where the grey level (0 = black, 1 = white;
    colour is converted to luminance, transparent pixels count as white) is below
    `threshold`, or at or above it with `invert`."""
    with open_image(path, max_pixels) as img:
        grey = to_grey(img)
    blocked = grey >= threshold if invert else grey < threshold
    return GridMap(blocked, cell_size=cell_size, origin=origin, source=str(path))


def array_blocked(a: np.ndarray, threshold: float | None, invert: bool) -> np.ndarray:
    """The obstacle array of a 2-D array map (the rule is in `ncrrt.load_map`)."""
    if a.dtype == np.bool_:
        if threshold is not None:
            raise InputError("a boolean map array needs no threshold (True = obstacle)")
        return ~a if invert else a
    if threshold is None:
        raise InputError(
            f"a {a.dtype} map array is ambiguous: pass a boolean array (True = obstacle), "
            "or threshold=0.5 to read it as grey levels (0 = black = obstacle, "
            "255 = white = free)"
        )
    if a.dtype == np.uint8:
        grey = a / 255.0
    elif a.dtype == np.uint16:
        grey = a / 65535.0
    elif np.issubdtype(a.dtype, np.floating):
        grey = a.astype(float)
        if a.size and not (np.isfinite(grey).all() and grey.min() >= 0 and grey.max() <= 1):
            raise InputError("a float map array read as grey levels must lie in [0, 1]")
    else:
        raise InputError(f"grey levels must be uint8, uint16 or float in [0, 1], got {a.dtype}")
    return grey >= threshold if invert else grey < threshold


@contextmanager
def open_image(path: Path, max_pixels: int) -> Iterator[Image.Image]:
    """The loaded Pillow image at `path`, or an InputError naming the file: not found, a
    folder, over `max_pixels` (checked from the header, before decoding), unreadable."""
    from PIL import Image, UnidentifiedImageError

    if not path.exists():
        raise InputError(f"map file not found: {path}")
    if path.is_dir():
        raise InputError(f"map path is a folder, not an image: {path}")
    saved = Image.MAX_IMAGE_PIXELS
    try:
        # Pillow's own bomb check is replaced by ours (the header is read, not the pixels)
        Image.MAX_IMAGE_PIXELS = None
        with Image.open(path) as img:
            w, h = img.size
            if w * h > max_pixels:
                raise InputError(
                    f"map image {path} is {w} x {h} = {w * h:,} pixels, over the limit of "
                    f"{max_pixels:,} (pass max_pixels to load a larger map deliberately)"
                )
            img.load()
            yield img
    except InputError:
        raise
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as e:
        raise InputError(f"map image {path} refused as a decompression bomb: {e}") from None
    except UnidentifiedImageError:
        raise InputError(f"not an image Pillow can read: {path}") from None
    except OSError as e:
        raise InputError(f"cannot read map image {path}: {e}") from None
    finally:
        Image.MAX_IMAGE_PIXELS = saved


def to_grey(img) -> np.ndarray:
    """Grey levels in [0, 1] (0 = black); transparent pixels count as white."""
    mode = img.mode
    if mode in ("I;16", "I;16B", "I;16L", "I;16N"):
        return np.asarray(img, dtype=np.float64) / 65535.0
    if mode in ("I", "F"):
        a = np.asarray(img, dtype=np.float64)
        top = 255.0 if a.max(initial=0) <= 255 else (65535.0 if a.max() <= 65535 else a.max())
        return np.clip(a / top, 0.0, 1.0)
    if mode == "1":
        return np.asarray(img.convert("L"), dtype=np.float64) / 255.0
    if "A" in mode or (mode == "P" and "transparency" in img.info):
        from PIL import Image

        rgba = img.convert("RGBA")
        white = Image.new("RGBA", rgba.size, (255, 255, 255, 255))
        img = Image.alpha_composite(white, rgba)
    return np.asarray(img.convert("L"), dtype=np.float64) / 255.0
