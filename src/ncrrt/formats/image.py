"""Images and arrays as occupancy grids (pixels, y down).

A pixel's grey level g is in [0, 1] (0 = black; colour is converted to luminance,
transparent pixels count as white; 16-bit levels are divided by 65535). Two rules turn
grey levels into obstacles (`GreyRule`):

- the threshold rule (the default): an obstacle where g < threshold (0.5), or
  g >= threshold with ``invert``;
- map_server's trinary rule (``trinary=True``, or a ``free_thresh`` / ``occupied_thresh``):
  the occupancy is p = 1 - g (p = g with ``invert``, as map_server's ``negate``); a pixel is
  occupied when p > occupied_thresh (0.65), free when p < free_thresh (0.196), and
  unknown otherwise. Occupied and unknown pixels are obstacles, unless ``unknown_free``.

With the threshold rule, a map whose pixels are for a large part (`MID_GREY_SHARE`) in
map_server's unknown band (0.196 <= p <= 0.65, e.g. map_saver's 205) and read as free
gives a `MidGreyWarning`: such a map was most likely written by map_saver, and its
unknown space would be planned through.

Images are thresholded in blocks of rows, so a load needs the decoded image plus the
boolean grid plus a few MiB, whatever the image's mode.
"""

from __future__ import annotations

import functools
import math
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..limits import image_file_bytes
from ..maps import GridMap
from ._files import brief, open_regular

if TYPE_CHECKING:
    from PIL import Image

#: Pixels thresholded at a time: bounds the temporary arrays of a load (2 MiB of floats).
BLOCK_PIXELS = 1 << 18
#: map_server's default thresholds (ROS map_server and nav2 map_io).
FREE_THRESH = 0.196
OCCUPIED_THRESH = 0.65
#: Share of all pixels that, mid-grey and read as free, gives a `MidGreyWarning`.
MID_GREY_SHARE = 0.10


class MidGreyWarning(UserWarning):
    """A large share of an image's pixels are mid-grey (map_server's unknown band) and were
    read as free by the threshold rule; ``trinary=True`` reads them as map_server does."""


@dataclass(frozen=True)
class GreyRule:
    """How grey levels in [0, 1] (0 = black) become obstacles; see the module docs."""

    threshold: float = 0.5
    invert: bool = False
    trinary: bool = False
    free_thresh: float = FREE_THRESH
    occupied_thresh: float = OCCUPIED_THRESH
    unknown_free: bool = False

    def __post_init__(self) -> None:
        for name in ("threshold", "free_thresh", "occupied_thresh"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise InputError(f"{name} must be a finite number, got {brief(v)}")
        if not (0.0 < self.threshold <= 1.0):
            raise InputError(f"threshold must be in (0, 1], got {self.threshold}")
        if not (0.0 <= self.free_thresh <= self.occupied_thresh <= 1.0):
            raise InputError(
                "need 0 <= free_thresh <= occupied_thresh <= 1, got free_thresh "
                f"{self.free_thresh:g} and occupied_thresh {self.occupied_thresh:g}"
            )

    def apply(self, grey: np.ndarray) -> tuple[np.ndarray, int]:
        """(blocked, how many pixels are mid-grey and free) of a block of grey levels:
        floats in [0, 1], or uint8 levels (level / 255), which go through a 256-entry
        table made by the same rule."""
        if grey.dtype == np.uint8:
            blocked, mid_free = self._tables
            return _lookup(blocked, grey), int(np.count_nonzero(_lookup(mid_free, grey)))
        blocked, mid_free = self._masks(grey)
        return blocked, int(np.count_nonzero(mid_free))

    @functools.cached_property
    def _tables(self) -> tuple[tuple | np.ndarray, tuple | np.ndarray]:
        """The rule on the 256 levels: each as a range (lo, hi) of levels when it is one
        (both are, for these rules: two comparisons beat a table lookup 50 to 1)."""
        return tuple(_as_range(t) for t in self._masks(np.arange(256) / 255.0))

    def _masks(self, grey: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = grey if self.invert else 1.0 - grey
        if self.trinary:
            blocked = p > self.occupied_thresh if self.unknown_free else ~(p < self.free_thresh)
            return blocked, np.zeros(grey.shape, dtype=bool)
        blocked = grey >= self.threshold if self.invert else grey < self.threshold
        band = (p >= FREE_THRESH) & (p <= OCCUPIED_THRESH)
        return blocked, band & ~blocked


def _as_range(table: np.ndarray) -> tuple[int, int] | np.ndarray:
    """(lo, hi) when `table` is True exactly on levels lo..hi (lo > hi: on none), else
    the table itself."""
    on = np.flatnonzero(table)
    if len(on) == 0:
        return (1, 0)
    lo, hi = int(on[0]), int(on[-1])
    return (lo, hi) if len(on) == hi - lo + 1 else table


def _lookup(table: tuple[int, int] | np.ndarray, levels: np.ndarray) -> np.ndarray:
    if not isinstance(table, tuple):
        return table[levels]
    lo, hi = table
    if lo > hi:
        return np.zeros(levels.shape, dtype=bool)
    if lo == 0:
        return levels <= hi
    if hi == 255:
        return levels >= lo
    return (levels >= lo) & (levels <= hi)


def load_image(
    path: Path, rule: GreyRule, cell_size: float, origin: tuple[float, float], max_pixels: int
) -> GridMap:
    """A map from an image file by `rule` (see the module docs)."""
    with open_image(path, max_pixels) as img:
        blocked = np.empty((img.height, img.width), dtype=bool)
        mid_free = 0
        for r0, r1, grey in grey_blocks(img, path):
            blocked[r0:r1], n = rule.apply(grey)
            mid_free += n
    warn_mid_grey(path, mid_free, blocked.size)
    blocked.setflags(write=False)  # its own: GridMap need not copy it
    return GridMap(blocked, cell_size=cell_size, origin=origin, source=str(path))


def warn_mid_grey(what: object, mid_free: int, total: int) -> None:
    if total and mid_free >= MID_GREY_SHARE * total:
        warnings.warn(
            f"{what}: {mid_free / total:.0%} of the pixels are mid-grey (map_server's unknown "
            "band, e.g. map_saver's 205) and are read as free; pass trinary=True (the "
            "command line's --trinary) to read them as map_server does (unknown blocked), "
            "or a higher threshold",
            MidGreyWarning,
            stacklevel=4,
        )


def array_blocked(a: np.ndarray, rule: GreyRule | None, invert: bool) -> np.ndarray:
    """The obstacle array of a 2-D array map (the rules are in `ncrrt.load_map`)."""
    if a.ndim != 2:
        raise InputError(f"a map array must be 2-D, got shape {a.shape}")
    if a.dtype == np.bool_:
        if rule is not None:
            raise InputError(
                "a boolean map array needs no threshold or trinary rule (True = obstacle)"
            )
        return ~a if invert else a
    if rule is None:
        raise InputError(
            f"a {a.dtype} map array is ambiguous: pass a boolean array (True = obstacle), "
            "or threshold=0.5 to read it as grey levels (0 = black = obstacle, "
            "255 = white = free)"
        )
    if a.dtype == np.uint8:
        top = None  # levels: the rule's table
    elif a.dtype == np.uint16:
        top = 65535.0
    elif np.issubdtype(a.dtype, np.floating):
        top = 1.0
        if a.size and not (np.isfinite(a).all() and a.min() >= 0 and a.max() <= 1):
            raise InputError("a float map array read as grey levels must lie in [0, 1]")
    else:
        raise InputError(f"grey levels must be uint8, uint16 or float in [0, 1], got {a.dtype}")
    blocked = np.empty(a.shape, dtype=bool)
    mid_free = 0
    for r0, r1 in row_blocks(*a.shape):
        part = a[r0:r1] if top is None else a[r0:r1].astype(np.float64) / top
        blocked[r0:r1], n = rule.apply(part)
        mid_free += n
    warn_mid_grey("the map array", mid_free, a.size)
    return blocked


def row_blocks(rows: int, cols: int) -> Iterator[tuple[int, int]]:
    """(r0, r1) row ranges of at most `BLOCK_PIXELS` pixels (at least one row)."""
    step = max(1, BLOCK_PIXELS // max(cols, 1))
    for r0 in range(0, rows, step):
        yield r0, min(rows, r0 + step)


@contextmanager
def open_image(path: Path, max_pixels: int, missing: str = "") -> Iterator[Image.Image]:
    """The loaded Pillow image at `path`, or an InputError naming the file: not found
    (the message `missing`), a folder, not a regular file, over `max_pixels` (checked
    from the header, before decoding), a file Pillow cannot decode."""
    from PIL import Image, UnidentifiedImageError

    missing = missing or f"map file not found: {path}"
    f = open_regular(Path(path), "map image", image_file_bytes(max_pixels), missing)
    saved = Image.MAX_IMAGE_PIXELS
    img = None
    try:
        # Pillow's own bomb check is replaced by ours (the header is read, not the pixels)
        Image.MAX_IMAGE_PIXELS = None
        img = Image.open(f)
        w, h = img.size
        if w * h > max_pixels:
            raise InputError(
                f"map image {path} is {w} x {h} = {w * h:,} pixels, over the limit of "
                f"{max_pixels:,} (pass max_pixels to load a larger map deliberately)"
            )
        if w < 1 or h < 1:
            raise InputError(f"map image {path} is {w} x {h} pixels: it is empty")
        img.load()
    except BaseException as e:
        if img is not None:
            img.close()
        if isinstance(e, InputError | MemoryError) or not isinstance(e, Exception):
            raise
        if isinstance(e, UnidentifiedImageError):
            raise InputError(f"not an image Pillow can read: {path}") from None
        # Pillow decoding a damaged or hostile file: OSError, ValueError (a PGM's maxval,
        # a non-numeric token), SyntaxError, EOFError, struct.error, zlib.error, ...
        fmt = f" as {img.format}" if img is not None and img.format else ""
        raise InputError(f"cannot read map image {path}{fmt}: {_reason(e)}") from None
    finally:
        Image.MAX_IMAGE_PIXELS = saved
        f.close()
    try:
        yield img
    finally:
        img.close()


def _reason(e: BaseException) -> str:
    lines = str(e).strip().splitlines()
    text = lines[0] if lines else ""
    if isinstance(e, OSError | ValueError) and text:
        return text[:200]
    return f"{type(e).__name__}: {text[:200]}" if text else type(e).__name__


def grey_blocks(img, path: object) -> Iterator[tuple[int, int, np.ndarray]]:
    """(r0, r1, grey levels of rows r0:r1) of a Pillow image, by row blocks (`row_blocks`):
    uint8 levels (level / 255) for 8-bit modes, else floats in [0, 1]; the rule of the
    module docs, pixel by pixel."""
    mode = img.mode
    top = None
    if mode in ("I", "F"):  # the scale is the whole image's: 255, 65535 or the largest value
        top = _top(img.getextrema()[1])
    for r0, r1 in row_blocks(img.height, img.width):
        try:
            grey = _levels(img.crop((0, r0, img.width, r1)), top)
        except (ValueError, OSError) as e:  # a mode Pillow cannot convert
            raise InputError(
                f"map image {path}: its mode {mode} cannot be read as grey levels ({_reason(e)})"
            ) from None
        if grey.dtype != np.uint8 and not np.isfinite(grey).all():
            raise InputError(f"map image {path} has pixel values that are not finite numbers")
        yield r0, r1, grey


def _top(hi: float) -> float:
    if not math.isfinite(hi):
        return math.nan  # refused by the caller's finiteness check
    return 255.0 if hi <= 255 else (65535.0 if hi <= 65535 else float(hi))


def _levels(img, top: float | None) -> np.ndarray:
    """`to_grey`, with 8-bit modes as uint8 levels (the same values times 255)."""
    mode = img.mode
    if mode in ("I;16", "I;16B", "I;16L", "I;16N"):
        return np.asarray(img, dtype=np.float64) / 65535.0
    if mode in ("I", "F"):
        a = np.asarray(img, dtype=np.float64)
        top = _top(a.max(initial=0)) if top is None else top
        return np.clip(a / top, 0.0, 1.0)
    if "A" in mode or "a" in mode or (mode == "P" and "transparency" in img.info):
        from PIL import Image

        rgba = img.convert("RGBA")
        white = Image.new("RGBA", rgba.size, (255, 255, 255, 255))
        img = Image.alpha_composite(white, rgba)
    return np.asarray(img.convert("L"), dtype=np.uint8)


def to_grey(img, top: float | None = None) -> np.ndarray:
    """Grey levels in [0, 1] (0 = black) of a whole Pillow image, float64; transparent
    pixels count as white. Modes "I" and "F" are divided by `top` (default: the image's
    own scale: 255, 65535, or its largest value)."""
    g = _levels(img, top)
    return g / 255.0 if g.dtype == np.uint8 else g
