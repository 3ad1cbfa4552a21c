"""ROS map_server / nav2 maps: a YAML file naming an image, in metres with y up.

The YAML keys: ``image`` (relative to the YAML file), ``resolution``
(metres per pixel), ``origin`` [x, y, yaw] (the lower-left pixel's lower-left corner in
the map frame), ``negate`` (default 0), ``occupied_thresh`` (default 0.65), ``free_thresh``
(default 0.196) and ``mode`` (trinary, the default; scale; raw). A non-zero yaw is
refused: the planner's grid is axis-aligned in the map frame.

Numbers are read as ROS reads them (yaml-cpp, YAML 1.2): ``5e-2`` and ``-1e1`` are
numbers (PyYAML's YAML 1.1 rules would make them strings), and so is a quoted number
such as ``"0.05"``. Errors show a value by a short summary (`brief`), so a hostile file
(nested anchors, a "billion laughs") is refused at once.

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

import functools
import math
import re
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..limits import MAX_YAML_BYTES
from ..maps import GridMap
from ._files import brief, read_regular
from .image import open_image, row_blocks

MODES = ("trinary", "scale", "raw")
#: Deepest [ ] / { } nesting read in a YAML file (a ROS map's is 1).
MAX_NESTING = 100
_FLOAT = "tag:yaml.org,2002:float"
#: A number as YAML 1.2's core schema writes it (plus YAML 1.1's "1." and "1_000.5").
NUMBER = re.compile(
    r"""^(?:[-+]?[0-9][0-9_]*\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?\.[0-9][0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?[0-9][0-9_]*[eE][-+]?[0-9]+
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
    re.X,
)
_DECIMAL = re.compile(r"^\s*[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?\s*$")


@functools.cache
def _loader():
    """PyYAML's safe loader with YAML 1.2's floats (``5e-2``, ``1e10``) added to YAML 1.1's
    (which need a dot and a signed exponent); the pure-Python parser, where deep nesting
    is a RecursionError (libyaml's composer crashes the process on it)."""
    import yaml

    class Loader(yaml.SafeLoader):
        pass

    Loader.yaml_implicit_resolvers = {
        first: [(tag, NUMBER if tag == _FLOAT else rx) for tag, rx in resolvers]
        for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
    }
    return Loader


def load_ros(path: Path, *, unknown_free: bool = False, max_pixels: int) -> GridMap:
    """The ROS map at `path` (a .yaml file) as a y-up GridMap in metres."""
    meta = _read_yaml(path)
    img_path = Path(meta["image"])
    if not img_path.is_absolute():
        img_path = path.parent / img_path
    missing = f"{path}: its image {brief(str(img_path))} does not exist"
    with open_image(img_path, max_pixels, missing) as img:
        h, w = img.height, img.width
        blocked = np.empty((h, w), dtype=bool)  # stored flipped: row 0 = the image's bottom
        for r0, r1, levels, alpha in level_blocks(img, img_path):
            free, occupied = classify(levels, alpha, meta)
            blocked[h - r1 : h - r0] = (occupied if unknown_free else ~free)[::-1]
    blocked.setflags(write=False)  # its own: GridMap need not copy it
    return GridMap(
        blocked,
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


def level_blocks(img, path: object):
    """(r0, r1, grey values of rows r0:r1 in [0, 255] (the mean of the colour channels),
    their alpha or None) of a Pillow image, by row blocks."""
    mode = img.mode
    scale = 1.0
    if mode in ("I;16", "I;16B", "I;16L", "I;16N", "I"):
        hi = img.getextrema()[1]
        scale = 257.0 if hi > 255 else 1.0
    has_alpha = "A" in mode or (mode == "P" and "transparency" in img.info)
    for r0, r1 in row_blocks(img.height, img.width):
        part = img.crop((0, r0, img.width, r1))
        if mode in ("I;16", "I;16B", "I;16L", "I;16N", "I"):
            yield r0, r1, np.asarray(part, dtype=np.float64) / scale, None
        elif mode in ("L", "1"):
            yield r0, r1, np.asarray(part.convert("L") if mode == "1" else part, np.uint8), None
        elif mode == "F":
            yield r0, r1, np.asarray(part, dtype=np.float64), None
        elif mode == "LA":
            a = np.asarray(part, dtype=np.uint8)
            yield r0, r1, a[..., 0].copy(), a[..., 1].copy()
        else:
            try:
                rgba = np.asarray(part.convert("RGBA"), dtype=np.float64)
            except (ValueError, OSError) as e:
                raise InputError(
                    f"map image {path}: mode {mode} cannot be read as grey levels ({e})"
                ) from None
            yield r0, r1, rgba[..., :3].mean(axis=2), (rgba[..., 3] if has_alpha else None)


def _read_yaml(path: Path) -> dict:
    import yaml

    data = read_regular(path, "ROS map YAML file", MAX_YAML_BYTES, f"map file not found: {path}")
    if _flow_depth(data) > MAX_NESTING:  # refused at once, not by the parser's recursion
        raise InputError(f"{path}: not a ROS map YAML file (nested too deeply)")
    try:
        meta = yaml.load(data, Loader=_loader())  # a SafeLoader
    except yaml.YAMLError as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise InputError(f"{path}: not valid YAML ({first[:200]})") from None
    except RecursionError:
        raise InputError(f"{path}: not a ROS map YAML file (nested too deeply)") from None
    except (ValueError, OverflowError) as e:  # an int of too many digits, a bad date
        raise InputError(f"{path}: not valid YAML ({str(e)[:200]})") from None
    if not isinstance(meta, dict):
        raise InputError(f"{path}: a ROS map YAML file must be a mapping of keys")
    missing = [k for k in ("image", "resolution", "origin") if k not in meta]
    if missing:
        raise InputError(f"{path}: missing key(s) {', '.join(missing)} of a ROS map")
    if not isinstance(meta["image"], str) or not meta["image"].strip():
        raise InputError(f"{path}: image must be a file name, got {brief(meta['image'])}")
    out = {"image": meta["image"].strip()}
    out["resolution"] = _number(path, meta, "resolution")
    if out["resolution"] <= 0:
        raise InputError(f"{path}: resolution must be positive, got {out['resolution']:g}")
    org = meta["origin"]
    if not isinstance(org, list | tuple) or len(org) not in (2, 3):
        raise InputError(f"{path}: origin must be [x, y, yaw], got {brief(org)}")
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
    if isinstance(neg, float) or not isinstance(neg, int) or neg not in (0, 1):
        raise InputError(f"{path}: negate must be 0 or 1, got {brief(neg)}")  # True/False: 1/0
    out["negate"] = bool(neg)
    mode = meta.get("mode", "trinary")
    if not isinstance(mode, str) or mode.lower() not in MODES:
        raise InputError(f"{path}: mode must be one of {', '.join(MODES)}, got {brief(mode)}")
    out["mode"] = mode.lower()
    return out


def _flow_depth(data: bytes) -> int:
    """The deepest nesting of [ and { in `data` (brackets in strings count too: a bound,
    enough to refuse what no map file holds)."""
    b = np.frombuffer(data, dtype=np.uint8)
    step = np.isin(b, (91, 123)).astype(np.int32) - np.isin(b, (93, 125))
    return int(np.cumsum(step).max(initial=0))


def _number(path: Path, meta: dict, key: str, default: float | None = None) -> float:
    """meta[key] as a finite float: a YAML number, or a string that is a decimal number
    (yaml-cpp converts a quoted "0.05" too)."""
    v = meta.get(key, default)
    if isinstance(v, str) and _DECIMAL.match(v):
        v = float(v)
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise InputError(f"{path}: {key} must be a finite number, got {brief(v)}")
    return float(v)
