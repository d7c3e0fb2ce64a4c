"""Colour features: one mean colour (RGB, 0..255) mapped into RGB, HSV or Lab.

Every space is scaled to roughly [0, 1] per axis so that distance-based
classifiers (kNN) weigh the axes alike. Hue is circular, so HSV is encoded
with (cos, sin) of the hue scaled by chroma (saturation times value, the
channels' spread over 255), then chroma and value: a grey has no hue, and red
at 359 deg lies next to red at 1 deg. Chroma, not saturation: a black nudged
by 3 RGB units, (22, 19, 21), has saturation 0.14, as much as a pale colour,
but chroma 0.01; scaled by saturation, naive Bayes read such blacks as blue,
green, red or yellow (bench_colours: docs/perception.md).
"""

from __future__ import annotations

import cv2
import numpy as np

from erazem_world.world import COLOURS

LABELS = COLOURS  # the six colour labels of the project, defined once in the shared ground
SPACES = ("rgb", "hsv", "lab")


def as_rgb_array(colours) -> np.ndarray:
    """N x 3 float RGB in 0..255 from one colour or a list of colours; rejects bad input."""
    array = np.asarray(colours, dtype=float)
    if array.ndim == 1:
        array = array[None, :]
    if array.ndim != 2 or array.shape[1] != 3:
        raise ValueError(f"colours must be N x 3 RGB values, got shape {np.shape(colours)}")
    if not np.all(np.isfinite(array)):
        raise ValueError("colours contain NaN or infinite values")
    return np.clip(array, 0.0, 255.0)


def to_space(colours, space: str) -> np.ndarray:
    """Features (N x 3 or N x 4) of RGB colours (0..255) in `space` (rgb, hsv or lab)."""
    rgb = as_rgb_array(colours)
    if space == "rgb":
        return rgb / 255.0
    pixels = (rgb / 255.0).astype(np.float32)[None, :, :]
    if space == "hsv":
        hsv = cv2.cvtColor(pixels, cv2.COLOR_RGB2HSV)[0].astype(float)
        hue = np.radians(hsv[:, 0])
        value = hsv[:, 2]
        chroma = hsv[:, 1] * value
        return np.stack([chroma * np.cos(hue), chroma * np.sin(hue), chroma, value], axis=1)
    if space == "lab":
        lab = cv2.cvtColor(pixels, cv2.COLOR_RGB2Lab)[0].astype(float)
        return np.stack([lab[:, 0] / 100.0, lab[:, 1] / 127.0, lab[:, 2] / 127.0], axis=1)
    raise ValueError(f"unknown colour space {space!r}; expected one of {SPACES}")
