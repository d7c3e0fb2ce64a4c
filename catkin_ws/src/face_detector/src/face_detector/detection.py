"""Haar face detection and depth localisation of a face box.

OpenCV's `haarcascade_frontalface_default` (shipped in cv2.data) finds face
boxes in the grey image, optionally on a downscaled copy for speed. Its
smallest window is 24 px, so a small image (320 x 240) is enlarged to
`min_image_width` first: Gargamel 2.3 m off is 20-26 px there, found in 5 of
29 frames of a turn, in 25 of 29 enlarged to 400 px (27 at 640 x 480). A face is
placed in 3-D from the median of the valid depths in the box's centre region
(the picture is flat, so the median is its depth at the centre pixel; NaNs
from out-of-range returns are ignored) and the pinhole ray through the box
centre.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from erazem_geometry.camera import PinholeCamera

CASCADE_FILE = "haarcascade_frontalface_default.xml"


@dataclass(frozen=True)
class HaarParams:
    """detectMultiScale settings (see config/face_detector.yaml)."""

    scale_factor: float = 1.1
    min_neighbours: int = 3
    min_size_px: int = 20
    max_size_px: int = 0  # 0 = no limit
    downscale: float = 1.0  # run on the image resized by this factor (<= 1)
    min_image_width: int = 0  # enlarge narrower images to this width first (0: never)
    equalise: bool = False  # histogram-equalise the grey image first


@dataclass(frozen=True)
class FaceBox:
    """A detection in full-resolution pixels: top-left corner and square edge."""

    x: int
    y: int
    w: int
    h: int

    @property
    def centre(self) -> tuple[float, float]:
        """Pixel-centre coordinates (integers at pixel centres) of the box's middle."""
        return self.x + (self.w - 1) / 2.0, self.y + (self.h - 1) / 2.0


class HaarFaceDetector:
    """The OpenCV frontal-face cascade with the project's parameters."""

    def __init__(self, params: HaarParams, cascade_path: Path | None = None):
        if not 0.0 < params.downscale <= 1.0:
            raise ValueError(f"haar downscale must be in (0, 1], got {params.downscale}")
        if params.min_image_width < 0:
            raise ValueError(f"haar min_image_width must be >= 0, got {params.min_image_width}")
        if params.scale_factor <= 1.0:
            raise ValueError(f"haar scale_factor must be > 1, got {params.scale_factor}")
        self.params = params
        path = Path(cascade_path or Path(cv2.data.haarcascades) / CASCADE_FILE)
        self.cascade = cv2.CascadeClassifier(str(path))
        if self.cascade.empty():
            raise FileNotFoundError(f"cannot load the Haar cascade {path}")

    def detect(self, rgb: np.ndarray) -> list[FaceBox]:
        """Face boxes in an RGB (or grey) image, in its own pixel coordinates."""
        p = self.params
        grey = rgb if rgb.ndim == 2 else cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
        scale = max(p.downscale, p.min_image_width / grey.shape[1])
        if scale != 1.0:
            smaller = cv2.INTER_AREA if scale < 1.0 else cv2.INTER_LINEAR
            grey = cv2.resize(grey, None, fx=scale, fy=scale, interpolation=smaller)
        if p.equalise:
            grey = cv2.equalizeHist(grey)
        min_px = max(int(round(p.min_size_px * scale)), 12)
        max_px = int(round(p.max_size_px * scale)) if p.max_size_px > 0 else 0
        boxes = self.cascade.detectMultiScale(
            grey,
            scaleFactor=p.scale_factor,
            minNeighbors=p.min_neighbours,
            minSize=(min_px, min_px),
            maxSize=(max_px, max_px) if max_px else (0, 0),
        )
        return [
            FaceBox(
                int(round(x / scale)), int(round(y / scale)), int(round(w / scale)), int(round(h / scale))
            )
            for x, y, w, h in (boxes if len(boxes) else [])
        ]


def face_depth(
    depth: np.ndarray, box: FaceBox, centre_fraction: float, min_valid_fraction: float
) -> float | None:
    """Median of the finite, positive depths in the central `centre_fraction` of the box.

    Returns None when fewer than `min_valid_fraction` of those pixels are
    valid (the face is nearer or farther than the sensor's range).
    """
    cx, cy = box.centre
    half_w, half_h = max(box.w * centre_fraction / 2.0, 1.0), max(box.h * centre_fraction / 2.0, 1.0)
    x0, x1 = int(max(0, round(cx - half_w))), int(min(depth.shape[1], round(cx + half_w) + 1))
    y0, y1 = int(max(0, round(cy - half_h))), int(min(depth.shape[0], round(cy + half_h) + 1))
    patch = depth[y0:y1, x0:x1]
    if patch.size == 0:
        return None
    valid = patch[np.isfinite(patch) & (patch > 0.0)]
    if valid.size < max(1, min_valid_fraction * patch.size):
        return None
    return float(np.median(valid))


def localise(box: FaceBox, depth_m: float, camera: PinholeCamera) -> np.ndarray:
    """Optical-frame position (x, y, z) of the box centre at planar depth `depth_m`."""
    u, v = box.centre
    return camera.pixel_to_point(u, v, depth_m)[0]


def scale_box(box: FaceBox, sx: float, sy: float) -> FaceBox:
    """The same box on an image resized by (sx, sy) (e.g. a depth image of another size)."""
    return FaceBox(
        int(round(box.x * sx)),
        int(round(box.y * sy)),
        max(1, int(round(box.w * sx))),
        max(1, int(round(box.h * sy))),
    )
