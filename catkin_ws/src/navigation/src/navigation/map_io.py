"""Read map_server maps (YAML + image) the way ROS's map_server reads them.

The rules (map_server's image_loader): each pixel's channels are averaged; with `negate: 1` the average v becomes 255 - v; then p = (255 - v) / 255
and p > occupied_thresh -> 100, p < free_thresh -> 0, else -1 in mode
`trinary` (the default). Mode `scale` maps the band in between to 1..99
(and a transparent pixel to -1); mode `raw` stores v itself. Image row 0 is the
top of the map, so rows are flipped: grid row 0 is the bottom, at the origin.
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import yaml

from erazem_geometry.grid import OccupancyGrid

MODES = ("trinary", "scale", "raw")
REQUIRED_KEYS = ("image", "resolution", "origin", "occupied_thresh", "free_thresh")


class MapFileError(ValueError):
    """A map YAML or its image is missing or malformed; the message names the file and the problem."""


def _number(spec: dict, key: str, path: Path) -> float:
    value = spec[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise MapFileError(f"{path}: {key} must be a finite number, got {value!r}")
    return float(value)


def read_map_yaml(path: str | Path) -> dict:
    """The checked contents of a map_server YAML: image path, resolution, origin, negate, thresholds, mode."""
    path = Path(path)
    if not path.is_file():
        raise MapFileError(f"{path}: map file not found")
    try:
        spec = yaml.safe_load(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise MapFileError(f"{path}: not UTF-8 text (a binary or torn file?): {exc}") from exc
    except OSError as exc:
        raise MapFileError(f"{path}: cannot read the file: {exc}") from exc
    except yaml.YAMLError as exc:
        raise MapFileError(f"{path}: not valid YAML: {exc}") from exc
    if not isinstance(spec, dict):
        raise MapFileError(f"{path}: a map YAML must be a mapping")
    for key in REQUIRED_KEYS:
        if key not in spec:
            raise MapFileError(f"{path}: missing required key {key!r}")
    resolution = _number(spec, "resolution", path)
    if resolution <= 0:
        raise MapFileError(f"{path}: resolution must be positive, got {resolution}")
    origin = spec["origin"]
    if not isinstance(origin, list) or len(origin) != 3:
        raise MapFileError(f"{path}: origin must be a list [x, y, yaw], got {origin!r}")
    origin = [_number({"origin": v}, "origin", path) for v in origin]
    occupied, free = _number(spec, "occupied_thresh", path), _number(spec, "free_thresh", path)
    if not 0.0 <= free <= occupied <= 1.0:
        raise MapFileError(f"{path}: need 0 <= free_thresh <= occupied_thresh <= 1, got {free}, {occupied}")
    negate = spec.get("negate", 0)
    if negate not in (0, 1, True, False):
        raise MapFileError(f"{path}: negate must be 0 or 1, got {negate!r}")
    mode = spec.get("mode", "trinary")
    if mode not in MODES:
        raise MapFileError(f"{path}: unknown mode {mode!r} (expected one of: {', '.join(MODES)})")
    if not isinstance(spec["image"], str) or not spec["image"]:
        raise MapFileError(f"{path}: image must be a file name, got {spec['image']!r}")
    image = Path(spec["image"])
    return {
        "image": image if image.is_absolute() else path.parent / image,
        "resolution": resolution,
        "origin": origin,
        "negate": bool(negate),
        "occupied_thresh": occupied,
        "free_thresh": free,
        "mode": mode,
    }


def occupancy_from_image(
    image: np.ndarray, negate: bool, occupied_thresh: float, free_thresh: float, mode: str = "trinary"
) -> np.ndarray:
    """map_server's pixel rule on an image (rows top-down, channels RGB[A]); int8 values, rows bottom-up.

    As map_server does: the average runs over all n channels in trinary mode or
    when there is no alpha channel, else over the first n - 1; the "alpha" that
    marks a pixel unknown in scale mode is the last channel (1 for grey images).
    """
    pixels = image[..., None] if image.ndim == 2 else image
    channels = pixels.shape[2]
    has_alpha = channels in (2, 4)
    averaged = channels if (mode == "trinary" or not has_alpha) else channels - 1
    colour = pixels[..., :averaged].astype(np.float64).mean(axis=2)
    alpha = np.ones(colour.shape) if channels == 1 else pixels[..., -1].astype(np.float64)
    if negate:
        colour = 255.0 - colour
    if mode == "raw":
        return colour.astype(np.int64)[::-1].astype(np.uint8).view(np.int8)
    p = (255.0 - colour) / 255.0
    values = np.full(colour.shape, -1, np.int16)
    if mode == "scale":
        ratio = (p - free_thresh) / max(occupied_thresh - free_thresh, 1e-12)
        scaled = (1 + 98 * ratio).astype(np.int16)
        values = np.where(alpha < 1.0, values, scaled)
    values[p < free_thresh] = 0
    values[p > occupied_thresh] = 100
    return values[::-1].astype(np.int8)


def load_map_yaml(path: str | Path, frame_id: str = "map") -> OccupancyGrid:
    """Load a map_server map into an `OccupancyGrid`; `MapFileError` names what is wrong."""
    spec = read_map_yaml(path)
    image_path = spec["image"]
    if not image_path.is_file():
        raise MapFileError(f"{path}: image file not found: {image_path}")
    image = cv2.imread(str(image_path), cv2.IMREAD_UNCHANGED)
    if image is None or image.size == 0:
        raise MapFileError(f"{path}: cannot read image {image_path} (not an image, or torn)")
    if image.dtype != np.uint8:
        raise MapFileError(f"{path}: image {image_path} must have 8-bit pixels, got {image.dtype}")
    if image.ndim == 3 and image.shape[2] >= 3:
        # OpenCV gives BGR(A); the channel average does not care, the alpha channel stays last.
        image = image[..., [2, 1, 0] + ([3] if image.shape[2] == 4 else [])]
    data = occupancy_from_image(
        image, spec["negate"], spec["occupied_thresh"], spec["free_thresh"], spec["mode"]
    )
    x, y, yaw = spec["origin"]
    return OccupancyGrid(data, spec["resolution"], x, y, yaw, frame_id)
