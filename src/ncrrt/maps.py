"""Occupancy-grid maps: load an image or take a boolean array.

Coordinates (SPEC section 1): x runs right along columns, y runs down along rows, and
cell (col, row) covers [col, col+1) x [row, row+1) in cell units. With `cell_size` and
`origin` the map works in world units: cell (col, row) covers
[ox + col*s, ox + (col+1)*s) x [oy + row*s, oy + (row+1)*s).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .errors import InputError

#: Images with more pixels than this are refused (decompression bombs); pass
#: ``max_pixels`` to `load_map` to raise the limit deliberately.
MAX_PIXELS = 100_000_000


@dataclass(eq=False)
class GridMap:
    """A 2-D occupancy grid. ``blocked[row, col]`` is True where the cell is an obstacle."""

    blocked: np.ndarray
    cell_size: float = 1.0
    origin: tuple[float, float] = (0.0, 0.0)
    source: str | None = None
    _narrowness: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        b = np.asarray(self.blocked)
        if b.ndim != 2 or b.shape[0] < 1 or b.shape[1] < 1:
            raise InputError(f"a map must be a non-empty 2-D array, got shape {b.shape}")
        if b.dtype != np.bool_:
            if not np.issubdtype(b.dtype, np.number):
                raise InputError(f"a map array must be boolean (True = obstacle), got {b.dtype}")
            b = b != 0
        self.blocked = np.ascontiguousarray(b)
        self.blocked.setflags(write=False)
        if not (math.isfinite(self.cell_size) and self.cell_size > 0):
            raise InputError(f"cell_size must be a positive number, got {self.cell_size}")
        ox, oy = (float(v) for v in self.origin)
        if not (math.isfinite(ox) and math.isfinite(oy)):
            raise InputError(f"origin must be finite, got {self.origin}")
        self.origin = (ox, oy)

    # ---- geometry
    @property
    def dim(self) -> int:
        return 2

    @property
    def rows(self) -> int:
        return int(self.blocked.shape[0])

    @property
    def cols(self) -> int:
        return int(self.blocked.shape[1])

    @property
    def lo(self) -> np.ndarray:
        return np.array(self.origin, dtype=float)

    @property
    def hi(self) -> np.ndarray:
        return self.lo + self.cell_size * np.array([self.cols, self.rows], dtype=float)

    @property
    def free_fraction(self) -> float:
        return float(1.0 - self.blocked.mean())

    def describe_bounds(self) -> str:
        lo, hi = self.lo, self.hi
        return f"x in [{lo[0]:g}, {hi[0]:g}), y in [{lo[1]:g}, {hi[1]:g})"

    def cell_of(self, point) -> tuple[int, int]:
        """(col, row) of the cell holding `point` (it may lie outside the grid)."""
        c = math.floor((float(point[0]) - self.origin[0]) / self.cell_size)
        r = math.floor((float(point[1]) - self.origin[1]) / self.cell_size)
        return int(c), int(r)

    def contains(self, point) -> bool:
        c, r = self.cell_of(point)
        return 0 <= c < self.cols and 0 <= r < self.rows

    def is_free(self, points) -> np.ndarray | bool:
        """Point validity for one point (returns bool) or an (m, 2) array (returns (m,))."""
        p = np.asarray(points, dtype=float)
        if p.ndim == 1:
            if not (math.isfinite(p[0]) and math.isfinite(p[1])):
                return False
            c, r = self.cell_of(p)
            return bool(0 <= c < self.cols and 0 <= r < self.rows and not self.blocked[r, c])
        single = False
        p = np.atleast_2d(p)
        u = np.floor((p[:, 0] - self.origin[0]) / self.cell_size)
        v = np.floor((p[:, 1] - self.origin[1]) / self.cell_size)
        inside = (u >= 0) & (v >= 0) & (u < self.cols) & (v < self.rows)
        out = np.zeros(len(p), dtype=bool)
        ui = u[inside].astype(np.int64)
        vi = v[inside].astype(np.int64)
        out[inside] = ~self.blocked[vi, ui]
        return bool(out[0]) if single else out

    def motion_free(self, a, b) -> bool:
        """Exact motion validity: every cell the segment a-b passes through is free."""
        from . import _kernels as K

        a = np.asarray(a, dtype=float)
        b = np.asarray(b, dtype=float)
        counts = np.zeros(K.N_COUNTS, dtype=np.int64)
        return bool(
            K.grid_motion_free(
                self.blocked.view(np.uint8),
                self.lo,
                1.0 / self.cell_size,
                a[0],
                a[1],
                b[0],
                b[1],
                counts,
            )
        )

    # ---- the narrowness map
    def narrowness(self, radius: float) -> np.ndarray:
        """Infeasible fraction of the radius-`radius` disc around every cell centre.

        This is the paper's cluster test in the limit of an infinitely large cluster
        (outside the map counts as infeasible). Disc coverage of each neighbouring cell
        is computed by 8 x 8 supersampling; the sum over the disc is an FFT convolution.
        Computed once per radius and kept on the map.
        """
        key = float(radius)
        if key not in self._narrowness:
            self._narrowness[key] = _narrowness(self.blocked, key / self.cell_size)
        return self._narrowness[key]

    def narrow_cells(self, radius: float, sigma: float) -> np.ndarray:
        """Flat indices (row * cols + col) of the free cells whose narrowness exceeds
        `sigma`: where `narrow_test="map"` draws its targets. Kept on the map."""
        key = ("cells", float(radius), float(sigma))
        if key not in self._narrowness:
            frac = self.narrowness(radius)
            cells = np.flatnonzero((frac > sigma) & ~self.blocked).astype(np.int64)
            self._narrowness[key] = cells
        return self._narrowness[key]


def _disc_kernel(r: float, sub: int = 8) -> np.ndarray:
    """Area fraction of every cell covered by a disc of radius r (cells) at a cell centre."""
    R = int(math.ceil(r + 0.5))
    offs = (np.arange(sub) + 0.5) / sub - 0.5  # subsample offsets inside a cell
    c = np.arange(-R, R + 1, dtype=float)
    # x = cell centre offset + subsample offset
    xs = (c[:, None] + offs[None, :]).reshape(-1)
    inside = (xs[:, None] ** 2 + xs[None, :] ** 2) <= r * r
    n = 2 * R + 1
    return inside.reshape(n, sub, n, sub).mean(axis=(1, 3))


def _narrowness(blocked: np.ndarray, r: float) -> np.ndarray:
    ker = _disc_kernel(r)
    R = ker.shape[0] // 2
    H, W = blocked.shape
    padded = np.ones((H + 2 * R, W + 2 * R))
    padded[R : R + H, R : R + W] = blocked
    shape = (padded.shape[0] + ker.shape[0] - 1, padded.shape[1] + ker.shape[1] - 1)
    conv = np.fft.irfft2(np.fft.rfft2(padded, shape) * np.fft.rfft2(ker, shape), shape)
    # 'valid' part: the disc around cell (r, c) of the original map
    full = conv[2 * R : 2 * R + H, 2 * R : 2 * R + W]
    frac = full / ker.sum()
    return np.clip(frac, 0.0, 1.0)


def load_map(
    source,
    *,
    threshold: float = 0.5,
    invert: bool = False,
    cell_size: float = 1.0,
    origin: tuple[float, float] = (0.0, 0.0),
    max_pixels: int = MAX_PIXELS,
) -> GridMap:
    """Load an occupancy grid from an image file (PNG, PGM, BMP, JPEG; grey or colour)
    or take a 2-D array (True / non-zero = obstacle).

    A pixel is an obstacle when its grey level (0 = black, 1 = white; colour images are
    converted to luminance, transparent pixels count as white) is below `threshold`.
    With ``invert=True`` light pixels are obstacles instead.
    """
    if isinstance(source, GridMap):
        return source
    if not (0.0 < float(threshold) <= 1.0):
        raise InputError(f"threshold must be in (0, 1], got {threshold}")
    if isinstance(source, np.ndarray) or (
        not isinstance(source, (str, os.PathLike)) and hasattr(source, "__array__")
    ):
        return GridMap(np.asarray(source), cell_size=cell_size, origin=origin)
    if not isinstance(source, (str, os.PathLike)):
        raise InputError(f"a map must be an image path or a 2-D array, got {type(source).__name__}")
    path = Path(source)
    grey = _read_grey(path, max_pixels)
    blocked = grey >= threshold if invert else grey < threshold
    return GridMap(blocked, cell_size=cell_size, origin=origin, source=str(path))


def _read_grey(path: Path, max_pixels: int) -> np.ndarray:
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
            return _to_grey(img)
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


def _to_grey(img) -> np.ndarray:
    """Grey levels in [0, 1] (0 = black)."""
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
