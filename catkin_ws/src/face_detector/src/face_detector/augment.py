"""Face pictures as the Kinect sees them, without a simulator.

A square picture on a wall, seen by a pinhole camera from a distance and
angle, is a homography of the picture: the four corners are projected
exactly, the picture is warped onto a wall-coloured canvas, then the room's
light (gain, gradient, contrast), the renderer's blur and the sensor's noise
are applied, and the box the Haar detector would draw is cut out. Both the
CNN's training views and the per-world SVM's gallery views come from here,
so recognition trains on what the node will crop at run time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from erazem_world.faces import FACE_PICTURE_SIZE_M


@dataclass(frozen=True)
class ViewRanges:
    """Ranges of the random viewing conditions (uniform unless a name says otherwise)."""

    focal_px: float = 554.26  # the Kinect's fx at 640 x 480
    distance_m: tuple = (0.6, 2.8)
    yaw_deg: tuple = (-50.0, 50.0)  # horizontal angle between the face normal and the camera
    pitch_deg: tuple = (-6.0, 6.0)
    roll_deg: tuple = (-3.0, 3.0)
    gain: tuple = (0.4, 1.0)  # overall brightness of the room's light
    gradient: tuple = (-0.15, 0.15)  # left-to-right brightness change across the picture
    contrast: tuple = (0.75, 1.0)
    tint: float = 0.04  # per-channel gain spread
    wall_grey: tuple = (0.55, 0.95)
    blur_sigma_px: tuple = (0.0, 0.6)
    noise_sigma: tuple = (0.0, 5.0)  # grey levels
    box_scale: tuple = (0.6, 0.75)  # Haar box edge / picture edge (frontal)
    box_shift: float = 0.05  # box centre jitter, fraction of the box edge


def picture_corners_px(distance_m: float, yaw: float, pitch: float, focal_px: float) -> np.ndarray:
    """Image positions (4 x 2, px, relative to the picture centre's image) of the picture's corners.

    Corners in picture order: top-left, top-right, bottom-right, bottom-left.
    The camera looks at the picture centre from `distance_m`; the picture is
    turned by `yaw` about its vertical axis and `pitch` about its horizontal one.
    """
    half = FACE_PICTURE_SIZE_M / 2.0
    local = np.array([[-half, -half, 0.0], [half, -half, 0.0], [half, half, 0.0], [-half, half, 0.0]])
    cy, sy, cp, sp = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch)
    rot_yaw = np.array([[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]])
    rot_pitch = np.array([[1.0, 0.0, 0.0], [0.0, cp, -sp], [0.0, sp, cp]])
    points = local @ (rot_yaw @ rot_pitch).T + np.array([0.0, 0.0, distance_m])
    return focal_px * points[:, :2] / points[:, 2:3]


def camera_view(
    picture: np.ndarray, rng: np.random.Generator, out_px: int, ranges: ViewRanges = ViewRanges()
) -> np.ndarray:
    """One random camera view of `picture` (RGB uint8, square), cropped like a Haar box, out_px square."""
    distance = rng.uniform(*ranges.distance_m)
    yaw = math.radians(rng.uniform(*ranges.yaw_deg))
    pitch = math.radians(rng.uniform(*ranges.pitch_deg))
    roll = math.radians(rng.uniform(*ranges.roll_deg))
    corners = picture_corners_px(distance, yaw, pitch, ranges.focal_px)
    c, s = math.cos(roll), math.sin(roll)
    corners = corners @ np.array([[c, s], [-s, c]])
    edge_px = ranges.focal_px * FACE_PICTURE_SIZE_M / distance
    canvas_px = int(math.ceil(edge_px * 1.15)) + 2
    centre = (canvas_px - 1) / 2.0
    src = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=np.float32) * (picture.shape[0] - 1)
    homography = cv2.getPerspectiveTransform(src, (corners + centre).astype(np.float32))
    wall = np.full((canvas_px, canvas_px, 3), 255.0 * rng.uniform(*ranges.wall_grey), np.float32)
    interpolation = cv2.INTER_AREA if edge_px < picture.shape[0] else cv2.INTER_LINEAR
    if edge_px < picture.shape[0] * 0.7:
        # shrink first so the warp does not alias (the renderer samples a mip-mapped texture)
        small = max(8, int(round(edge_px * 1.2)))
        scale = (small - 1) / (picture.shape[0] - 1)
        picture = cv2.resize(picture, (small, small), interpolation=interpolation)
        homography = homography @ np.diag([1.0 / scale, 1.0 / scale, 1.0])
    warped = cv2.warpPerspective(
        picture.astype(np.float32), homography, (canvas_px, canvas_px), flags=cv2.INTER_LINEAR
    )
    mask = cv2.warpPerspective(
        np.ones(picture.shape[:2], np.float32), homography, (canvas_px, canvas_px), flags=cv2.INTER_LINEAR
    )[..., None]
    image = wall * (1.0 - mask) + warped * mask
    image = _lighting(image, rng, ranges)
    sigma = rng.uniform(*ranges.blur_sigma_px)
    if sigma > 0.05:
        image = cv2.GaussianBlur(image, (0, 0), sigma)
    image += rng.normal(0.0, rng.uniform(*ranges.noise_sigma), image.shape).astype(np.float32)
    image = np.clip(image, 0.0, 255.0).astype(np.uint8)
    box_edge = edge_px * rng.uniform(*ranges.box_scale) * (0.75 + 0.25 * math.cos(yaw))
    shift = rng.uniform(-ranges.box_shift, ranges.box_shift, size=2) * box_edge
    x0 = int(round(centre + shift[0] - box_edge / 2.0))
    y0 = int(round(centre + shift[1] - box_edge / 2.0))
    return crop_square(image, x0, y0, int(round(box_edge)), out_px)


def _lighting(image: np.ndarray, rng: np.random.Generator, ranges: ViewRanges) -> np.ndarray:
    """Room light on the canvas: gain with a horizontal gradient, a little tint, lower contrast."""
    width = image.shape[1]
    ramp = np.linspace(-0.5, 0.5, width, dtype=np.float32)[None, :, None]
    gain = rng.uniform(*ranges.gain) * (1.0 + rng.uniform(*ranges.gradient) * ramp)
    tint = 1.0 + rng.uniform(-ranges.tint, ranges.tint, size=3).astype(np.float32)
    image = image * gain * tint
    contrast = rng.uniform(*ranges.contrast)
    mean = float(image.mean())
    return (image - mean) * contrast + mean


def crop_square(image: np.ndarray, x0: int, y0: int, edge: int, out_px: int) -> np.ndarray:
    """The square [x0, x0 + edge) x [y0, y0 + edge) of an image, edge-padded where it leaves it, resized."""
    edge = max(edge, 2)
    h, w = image.shape[:2]
    pad = max(0, -x0, -y0, x0 + edge - w, y0 + edge - h)
    if pad:
        image = cv2.copyMakeBorder(image, pad, pad, pad, pad, cv2.BORDER_REPLICATE)
        x0, y0 = x0 + pad, y0 + pad
    crop = image[y0 : y0 + edge, x0 : x0 + edge]
    interpolation = cv2.INTER_AREA if edge > out_px else cv2.INTER_LINEAR
    return cv2.resize(crop, (out_px, out_px), interpolation=interpolation)
