"""Colour for a ring whose RGB image may be out of step with its depth image.

A ring is found and placed in the depth image, and its colour is read from the
RGB pixels under its depth mask. A Kinect's two cameras are not
hardware-synchronised, and their stamps can be off: when the camera moves, the
RGB image may show the ring shifted by several pixels, and under the depth mask
lies the white wall. The shift lies along the way the camera's motion over the
worst timing error moves the ring across the image (`image_shift_px` of
erazem_geometry.views), either way, so the mask is slid along that line (and
`slack` pixels off it) to where it covers the most non-white RGB pixels (the
tube), and the colour is read there. A still camera searches only `slack`
pixels. A white ring's mask finds no non-white pixels along its line and stays
put; searched in every direction it would slide onto whatever coloured thing
lies near (gen_1023: the red ring behind a white one, just below its rim).
"""

from __future__ import annotations

import cv2
import numpy as np


def best_colour_shift(
    mask: np.ndarray,
    non_white: np.ndarray,
    origin: tuple[int, int],
    radius: int,
    min_gain: float = 1.1,
    motion: tuple[float, float] | None = None,
    slack: float = 0.0,
) -> tuple[int, int]:
    """Shift (dx, dy), each within +-`radius` px, that puts the most `non_white` pixels under `mask`.

    `mask` is a window of the image with its top-left pixel at `origin` (x, y);
    `non_white` is the whole image. Pixels off the image count as white. The
    shift moves off (0, 0) only when that covers `min_gain` times as many pixels.
    With `motion` (du, dv px) only shifts within `slack` px of the segment from
    -motion to +motion are tried: the way the image moved, forwards or back.
    """
    if radius <= 0 or not mask.any():
        return 0, 0
    x0, y0 = origin
    height, width = mask.shape
    padded = np.zeros((height + 2 * radius, width + 2 * radius), dtype=np.float32)
    rows, cols = non_white.shape
    top, left = y0 - radius, x0 - radius
    r0, r1 = max(top, 0), min(top + padded.shape[0], rows)
    c0, c1 = max(left, 0), min(left + padded.shape[1], cols)
    if r0 < r1 and c0 < c1:
        padded[r0 - top : r1 - top, c0 - left : c1 - left] = non_white[r0:r1, c0:c1]
    scores = cv2.matchTemplate(padded, mask.astype(np.float32), cv2.TM_CCORR)
    if motion is not None:
        scores[~along_motion(radius, motion, slack)] = -np.inf
    best_dy, best_dx = np.unravel_index(int(np.argmax(scores)), scores.shape)
    if scores[best_dy, best_dx] < min_gain * scores[radius, radius] + 1e-6:
        return 0, 0
    return int(best_dx) - radius, int(best_dy) - radius


def shifted_pixels(
    image: np.ndarray, mask: np.ndarray, origin: tuple[int, int], shift: tuple[int, int]
) -> np.ndarray:
    """The pixels of `image` under `mask` (placed at `origin`) moved by `shift`; those off the image dropped."""
    rows, cols = np.nonzero(mask)
    rows = rows + origin[1] + shift[1]
    cols = cols + origin[0] + shift[0]
    inside = (rows >= 0) & (rows < image.shape[0]) & (cols >= 0) & (cols < image.shape[1])
    return image[rows[inside], cols[inside]]


def along_motion(radius: int, motion: tuple[float, float], slack: float) -> np.ndarray:
    """(2 radius + 1)^2 mask of the shifts (dx, dy) within `slack` px (and half a pixel's
    rounding) of the segment from -`motion` to +`motion`; index [radius, radius] is no shift."""
    dy, dx = np.mgrid[-radius : radius + 1, -radius : radius + 1].astype(float)
    du, dv = motion
    length_sq = du * du + dv * dv
    along = np.clip((dx * du + dy * dv) / length_sq, -1.0, 1.0) if length_sq > 0 else np.zeros_like(dx)
    return np.hypot(dx - along * du, dy - along * dv) <= slack + 0.5
