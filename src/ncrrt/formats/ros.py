"""ROS map_server / nav2 maps: a YAML file naming an image, in metres with y up.

The YAML keys (read with PyYAML): ``image`` (relative to the YAML file), ``resolution``
(metres per pixel), ``origin`` [x, y, yaw] (the lower-left pixel's lower-left corner in
the map frame), ``negate`` (default 0), ``occupied_thresh`` (default 0.65), ``free_thresh``
(default 0.196) and ``mode`` (trinary, the default; scale; raw). A non-zero yaw is
refused: the planner's grid is axis-aligned in the map frame.

Each pixel gets the ROS occupancy classes. Its grey value x in [0, 255] is the mean of
its colour channels. In trinary and scale mode p = (255 - x) / 255, or x / 255 with
negate; the pixel is occupied when p > occupied_thresh, free when p < free_thresh, and
otherwise unknown (trinary) or of intermediate occupancy (scale); in scale mode a
transparent pixel (alpha < 255) is unknown too. In raw mode x itself is the occupancy in
percent (negate is not applied): free when x / 100 < free_thresh, occupied when
x / 100 > occupied_thresh, unknown when x > 100, intermediate otherwise.
Free cells are free; occupied cells are blocked; unknown and intermediate cells are
blocked unless ``unknown_free=True``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..maps import GridMap
from .image import open_image

MODES = ("trinary", "scale", "raw")


def load_ros(path: Path, *, unknown_free: bool = False, max_pixels: int) -> GridMap:
    """The ROS map at `path` (a .yaml file) as a y-up GridMap in metres."""
    meta = _read_yaml(path)
    levels, alpha = _read_levels(path, meta["image"], max_pixels)
    free, occupied = classify(levels, alpha, meta)
    blocked = occupied if unknown_free else ~free
    return GridMap(
        blocked[::-1],  # row 0 = the image's bottom row = lowest y
        cell_size=meta["resolution"],
        origin=meta["origin"],
        source=str(path),
        y_up=True,
        units="m",
    )


def classify(
    levels: np.ndarray, alpha: np.ndarray | None, meta: dict
) -> tuple[np.ndarray, np.ndarray]:
    """(free, occupied) boolean arrays, in image orientation, by the rules above.
    uint8 levels go through a 256-entry table made by the same rule (fast on big maps)."""
    if levels.dtype == np.uint8:
        free_lut, occ_lut = classify(np.arange(256, dtype=np.float64), None, meta)
        free, occupied = free_lut[levels], occ_lut[levels]
        if meta["mode"] == "scale" and alpha is not None:
            known = alpha >= 255
            free &= known
            occupied &= known
        return free, occupied
    occ_t, free_t = meta["occupied_thresh"], meta["free_thresh"]
    if meta["mode"] == "raw":
        known = levels <= 100
        p = levels / 100.0
    else:
        p = levels / 255.0 if meta["negate"] else (255.0 - levels) / 255.0
        known = np.ones(levels.shape, bool)
        if meta["mode"] == "scale" and alpha is not None:
            known = alpha >= 255
    return known & (p < free_t), known & (p > occ_t)


def _read_levels(path: Path, image: str, max_pixels: int):
    """Grey values in [0, 255] (the mean of the colour channels) and alpha (or None)."""
    img_path = Path(image)
    if not img_path.is_absolute():
        img_path = path.parent / img_path
    if not img_path.exists():
        raise InputError(f"{path}: its image {img_path} does not exist")
    with open_image(img_path, max_pixels) as img:
        mode = img.mode
        if mode in ("I;16", "I;16B", "I;16L", "I;16N", "I"):
            a = np.asarray(img, dtype=np.float64)
            return (a / 257.0 if a.max(initial=0) > 255 else a), None
        if mode in ("L", "1"):
            return np.asarray(img.convert("L") if mode == "1" else img, dtype=np.uint8), None
        if mode == "F":
            return np.asarray(img, dtype=np.float64), None
        if mode == "LA":
            a = np.asarray(img, dtype=np.uint8)
            return a[..., 0].copy(), a[..., 1].copy()
        has_alpha = "A" in mode or (mode == "P" and "transparency" in img.info)
        rgba = np.asarray(img.convert("RGBA"), dtype=np.float64)
        return rgba[..., :3].mean(axis=2), (rgba[..., 3] if has_alpha else None)


def _read_yaml(path: Path) -> dict:
    import yaml

    if not path.exists():
        raise InputError(f"map file not found: {path}")
    if path.is_dir():
        raise InputError(f"map path is a folder, not a ROS map YAML file: {path}")
    try:
        meta = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (yaml.YAMLError, UnicodeDecodeError) as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise InputError(f"{path}: not valid YAML ({first})") from None
    except OSError as e:
        raise InputError(f"cannot read {path}: {e}") from None
    if not isinstance(meta, dict):
        raise InputError(f"{path}: a ROS map YAML file must be a mapping of keys")
    missing = [k for k in ("image", "resolution", "origin") if k not in meta]
    if missing:
        raise InputError(f"{path}: missing key(s) {', '.join(missing)} of a ROS map")
    if not isinstance(meta["image"], str) or not meta["image"].strip():
        raise InputError(f"{path}: image must be a file name, got {meta['image']!r}")
    out = {"image": meta["image"].strip()}
    out["resolution"] = _number(path, meta, "resolution")
    if out["resolution"] <= 0:
        raise InputError(f"{path}: resolution must be positive, got {out['resolution']}")
    org = meta["origin"]
    if not isinstance(org, list | tuple) or len(org) not in (2, 3):
        raise InputError(f"{path}: origin must be [x, y, yaw], got {org!r}")
    vals = [_number(path, {"origin": v}, "origin") for v in org]
    if len(vals) == 3 and vals[2] != 0.0:
        raise InputError(
            f"{path}: origin yaw {vals[2]:g} is not 0; rotated maps are not supported "
            "(rotate the image and set yaw to 0)"
        )
    out["origin"] = (vals[0], vals[1])
    out["occupied_thresh"] = _number(path, meta, "occupied_thresh", 0.65)
    out["free_thresh"] = _number(path, meta, "free_thresh", 0.196)
    if not (0.0 <= out["free_thresh"] <= out["occupied_thresh"] <= 1.0):
        raise InputError(
            f"{path}: need 0 <= free_thresh <= occupied_thresh <= 1, got free_thresh "
            f"{out['free_thresh']:g} and occupied_thresh {out['occupied_thresh']:g}"
        )
    neg = meta.get("negate", 0)
    if neg not in (0, 1) or isinstance(neg, float):  # True/False are 1/0
        raise InputError(f"{path}: negate must be 0 or 1, got {neg!r}")
    out["negate"] = bool(neg)
    mode = meta.get("mode", "trinary")
    if not isinstance(mode, str) or mode.lower() not in MODES:
        raise InputError(f"{path}: mode must be one of {', '.join(MODES)}, got {mode!r}")
    out["mode"] = mode.lower()
    return out


def _number(path: Path, meta: dict, key: str, default: float | None = None) -> float:
    v = meta.get(key, default)
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise InputError(f"{path}: {key} must be a finite number, got {v!r}")
    return float(v)
