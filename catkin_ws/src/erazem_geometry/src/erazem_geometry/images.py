"""sensor_msgs/Image to numpy for the detectors, with the checks cv_bridge leaves out.

cv_bridge converts whatever it can: a `mono16` picture asked for as `rgb8`
comes out as a dim grey image and a `16UC1` depth image (millimetres) asked
for as `32FC1` keeps its numbers, 1000 times too far. The detectors need RGB
and metres, so these functions accept only the encodings that mean that and
name anything else. Duck-typed (encoding, height, width, step, is_bigendian,
data), no ROS import.
"""

from __future__ import annotations

import numpy as np

# encoding -> (numpy type, channels) of what the detectors take
RGB_ENCODINGS = {"rgb8": ("u1", 3), "bgr8": ("u1", 3)}
DEPTH_ENCODINGS = {"32FC1": ("f4", 1), "16UC1": ("u2", 1)}  # REP 118: metres, or millimetres


class ImageMessageError(ValueError):
    """An Image message the detectors cannot use; the message names the encoding or size."""


def _pixels(msg, what: str, encodings: dict[str, tuple[str, int]]) -> np.ndarray:
    """The message's pixels as a height x width (x channels) array (a view of its data)."""
    encoding = str(msg.encoding)
    if encoding not in encodings:
        raise ImageMessageError(
            f"{what} image has encoding {encoding!r}, expected one of {', '.join(encodings)}"
        )
    kind, channels = encodings[encoding]
    height, width, step = int(msg.height), int(msg.width), int(msg.step)
    if height <= 0 or width <= 0:
        raise ImageMessageError(f"{what} image is empty ({width}x{height})")
    dtype = np.dtype(kind).newbyteorder(">" if msg.is_bigendian else "<")
    row_bytes = width * channels * dtype.itemsize
    if step < row_bytes:
        raise ImageMessageError(f"{what} image step {step} is shorter than a {width}-pixel {encoding} row")
    if len(msg.data) < step * height:
        raise ImageMessageError(
            f"{what} image holds {len(msg.data)} bytes, {width}x{height} {encoding} needs {step * height}"
        )
    rows = np.frombuffer(msg.data, dtype=np.uint8, count=step * height).reshape(height, step)
    pixels = rows[:, :row_bytes].view(dtype).reshape(height, width, channels)
    return pixels[:, :, 0] if channels == 1 else pixels


def rgb_from_msg(msg) -> np.ndarray:
    """height x width x 3 uint8 RGB from an `rgb8` or `bgr8` Image; ImageMessageError otherwise."""
    pixels = _pixels(msg, "rgb", RGB_ENCODINGS)
    return np.ascontiguousarray(pixels[:, :, ::-1] if msg.encoding == "bgr8" else pixels)


def depth_from_msg(msg) -> np.ndarray:
    """height x width float32 metres from a `32FC1` (metres) or `16UC1` (millimetres, 0 = no
    return, which becomes NaN) Image; ImageMessageError otherwise."""
    pixels = _pixels(msg, "depth", DEPTH_ENCODINGS)
    if msg.encoding == "16UC1":
        metres = pixels.astype(np.float32) / 1000.0
        metres[pixels == 0] = np.nan
        return metres
    return np.ascontiguousarray(pixels, dtype=np.float32)
