"""Ring detection in one synchronised RGB-D frame (docs/perception.md).

A ring is found by its hollow: in the depth image the hole is a far (or
empty) region enclosed by the nearer torus. Depth beyond `max_depth_m` is
dropped, each depth slice is binarised and the holes of the near regions are
the blob candidates (contours with their hierarchy); an ellipse fit gives the
hole's size and roundness. A candidate is kept only when a closed annulus of
nearer pixels surrounds it, the tube at its dominant depth goes round it too
(a wall's top corner across the lower half of a farther ring's hollow is
nearer but is no ring), its size in metres matches a ring, and it floats at
ring height. White pixels (walls, cubes) are masked out with the RGB image,
a depth histogram keeps the dominant distance, and the masked mean depth along
the pinhole ray through the hole's centre gives the position; the masked mean
colour is what the colour classifier labels. Given the camera's pose a moment
earlier, the colour is read where the RGB image shows the tube even when it is
out of step with depth (ring_detector.registration). No ROS here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import cv2
import numpy as np

from erazem_geometry.camera import PinholeCamera
from erazem_geometry.transforms import transform_points
from erazem_geometry.views import image_shift_px
from ring_detector.registration import best_colour_shift, shifted_pixels


@dataclass(frozen=True)
class RingParams:
    """Tuning of the ring detector; config/ring_detector.yaml documents each value."""

    max_depth_m: float = 3.0
    depth_slices_m: tuple = (1.4, 2.0, 2.6, 3.0)
    speckle_kernel_px: int = 3
    min_hole_area_px: float = 60.0
    max_hole_area_px: float = 40000.0
    min_axis_ratio: float = 0.35
    hole_radius_m: float = 0.055
    hole_radius_tolerance: float = 0.4
    annulus_outer_scale: float = 1.9
    annulus_sectors: int = 12
    min_sector_coverage: float = 0.8
    ring_depth_extent_m: float = 0.18
    min_depth_gap_m: float = 0.08
    white_min_value: int = 150
    white_max_saturation: int = 45
    min_colour_fraction: float = 0.25
    histogram_bins: int = 24
    ring_depth_window_m: float = 0.06
    min_ring_pixels: int = 25
    surface_to_centre_m: float = 0.015
    min_height_m: float = 0.6
    max_height_m: float = 1.05
    merge_distance_m: float = 0.1
    registration_slack_px: int = 2
    max_registration_px: int = 40

    @classmethod
    def from_dict(cls, values: dict) -> RingParams:
        """From a parameter dictionary (unknown keys are an error, naming the key)."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"unknown ring detector parameters: {unknown}")
        cleaned = dict(values)
        if "depth_slices_m" in cleaned:
            cleaned["depth_slices_m"] = tuple(float(v) for v in cleaned["depth_slices_m"])
        return cls(**cleaned)


@dataclass
class RingCandidate:
    """One detected ring in one frame."""

    position_map: np.ndarray  # (x, y, z) of the ring centre in the map frame
    position_camera: np.ndarray  # the same point in the camera's optical frame
    centre_px: tuple[float, float]  # (u, v) of the hole centre
    hole_axes_px: tuple[float, float]  # ellipse semi-axes (major, minor) of the hole
    depth_m: float  # masked mean planar depth of the ring surface
    mean_rgb: np.ndarray  # masked mean colour (0..255)
    pixel_count: int  # ring pixels behind the mean
    bounding_box: tuple[int, int, int, int]  # (x0, y0, x1, y1) of the annulus window
    tube_mask: np.ndarray  # the ring's depth pixels at its dominant depth, in the window
    colour_known: bool = True  # False: the camera moved too much to find the tube in RGB
    colour_shift_px: tuple[int, int] = (0, 0)  # where the RGB image showed the tube, off its depth pixels


def validate_frame(rgb: np.ndarray, depth: np.ndarray, camera: PinholeCamera) -> None:
    """Raise ValueError naming what is wrong with a frame (shape, type, contents)."""
    if depth.ndim != 2 or depth.shape != (camera.height, camera.width):
        raise ValueError(f"depth image has shape {depth.shape}, camera is {camera.width}x{camera.height}")
    if rgb.shape != (camera.height, camera.width, 3) or rgb.dtype != np.uint8:
        raise ValueError(
            f"rgb image must be {camera.height}x{camera.width}x3 uint8, got {rgb.shape} {rgb.dtype}"
        )
    if not np.issubdtype(depth.dtype, np.floating):
        raise ValueError(f"depth image must hold float metres, got {depth.dtype}")


def find_holes(depth: np.ndarray, params: RingParams, focal_px: float) -> list[tuple]:
    """Hole ellipses of near regions over all depth slices, as cv2.fitEllipse gives them.

    Each is ((u, v), (semi-axis along `angle`, semi-axis across it), angle in degrees).
    A hole whose size cannot be a ring's at the depth of its rim (the
    contour's own pixels, which belong to the near region) is dropped here,
    cheaply: noise speckles near the sensor's minimum range are holes too.

    A hole is a child contour of a near region: a far or empty area entirely
    enclosed by something nearer than the slice's depth.
    """
    finite = np.nan_to_num(depth, nan=np.inf)
    size = params.speckle_kernel_px
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size)) if size > 1 else None
    holes: list[tuple] = []
    searched = 0.0  # the last slice searched
    for limit in params.depth_slices_m:
        if np.count_nonzero((finite >= searched) & (finite < limit)) < params.min_ring_pixels:
            continue  # the near mask is the last searched one's, give or take a few pixels: so are its holes
        searched = limit
        near = ((finite < min(limit, params.max_depth_m)) & (finite > 0)).astype(np.uint8)
        if kernel is not None:
            near = cv2.morphologyEx(near, cv2.MORPH_CLOSE, kernel)  # fills pixel-sized specks of no return
        contours, hierarchy = cv2.findContours(near, cv2.RETR_CCOMP, cv2.CHAIN_APPROX_SIMPLE)
        if hierarchy is None:
            continue
        for contour, (_, _, _, parent) in zip(contours, hierarchy[0]):
            if parent < 0 or len(contour) < 5:
                continue
            area = cv2.contourArea(contour)
            if not params.min_hole_area_px <= area <= params.max_hole_area_px:
                continue
            (u, v), (width, height), angle = cv2.fitEllipse(contour)
            major, minor = max(width, height) / 2.0, min(width, height) / 2.0
            if major <= 0 or minor / major < params.min_axis_ratio:
                continue
            rim = finite[contour[:, 0, 1], contour[:, 0, 0]]
            rim = rim[np.isfinite(rim)]
            if rim.size == 0:
                continue
            expected = focal_px * params.hole_radius_m / float(np.median(rim))
            if (
                not (1.0 - params.hole_radius_tolerance) * expected
                <= major
                <= (1.0 + params.hole_radius_tolerance) * expected
            ):
                continue
            holes.append(((u, v), (width / 2.0, height / 2.0), angle))
    return holes


def _dedupe_holes(holes: list[tuple]) -> list[tuple]:
    """The same hole found in several slices is kept once (its largest fit)."""
    kept: list[tuple] = []
    for hole in sorted(holes, key=lambda h: -max(h[1])):
        (u, v), _, _ = hole
        if all(math.hypot(u - k[0][0], v - k[0][1]) > 0.5 * max(k[1]) for k in kept):
            kept.append(hole)
    return kept


def _white_mask(rgb: np.ndarray, params: RingParams) -> np.ndarray:
    hsv = cv2.cvtColor(rgb, cv2.COLOR_RGB2HSV)
    return (hsv[:, :, 2] >= params.white_min_value) & (hsv[:, :, 1] <= params.white_max_saturation)


def _ellipse_radius(
    du: np.ndarray, dv: np.ndarray, axes: tuple[float, float], angle_deg: float
) -> np.ndarray:
    """Normalised elliptical radius (1 on the ellipse) of offsets from its centre."""
    a = math.radians(angle_deg)  # cv2.fitEllipse: the first axis, rotated from the image x axis
    along = du * math.cos(a) + dv * math.sin(a)
    across = -du * math.sin(a) + dv * math.cos(a)
    return np.sqrt((along / axes[0]) ** 2 + (across / axes[1]) ** 2)


def _goes_round(pixels: np.ndarray, sector: np.ndarray, params: RingParams) -> bool:
    """Whether `pixels` fill min_sector_coverage of the angular sectors (`sector`: each pixel's) round the hole."""
    return np.unique(sector[pixels]).size >= params.min_sector_coverage * params.annulus_sectors


def examine_hole(
    hole: tuple,
    rgb: np.ndarray,
    depth: np.ndarray,
    white: np.ndarray,
    camera: PinholeCamera,
    camera_to_map: np.ndarray,
    params: RingParams,
) -> RingCandidate | None:
    """Verify one hole as a ring and localise it; None when it is not a ring."""
    (u, v), axes, angle = hole
    major, minor = max(axes), min(axes)
    rows_total, cols_total = depth.shape
    outer = params.annulus_outer_scale * major
    x0, x1 = max(int(u - outer), 0), min(int(u + outer) + 2, cols_total)
    y0, y1 = max(int(v - outer), 0), min(int(v + outer) + 2, rows_total)
    if x1 - x0 < 3 or y1 - y0 < 3:
        return None
    rows, cols = np.mgrid[y0:y1, x0:x1]
    du, dv = cols - u, rows - v
    window_depth = depth[y0:y1, x0:x1]
    radius = _ellipse_radius(du, dv, axes, angle)

    hole_region = radius < 0.8
    hole_depths = window_depth[hole_region]
    hole_finite = hole_depths[np.isfinite(hole_depths)]
    hole_depth = float(np.median(hole_finite)) if hole_finite.size > 0.5 * hole_depths.size else math.inf

    finite_window = np.nan_to_num(window_depth, nan=np.inf)
    annulus = (radius >= 0.85) & (radius <= params.annulus_outer_scale)
    ring = annulus & (finite_window < min(hole_depth - params.min_depth_gap_m, params.max_depth_m))
    if np.count_nonzero(ring) < params.min_ring_pixels:
        return None
    sector = ((np.arctan2(dv, du) + math.pi) / (2 * math.pi) * params.annulus_sectors).astype(int)
    sector = np.clip(sector, 0, params.annulus_sectors - 1)
    if not _goes_round(ring, sector, params):
        return None

    coloured = ring & ~white[y0:y1, x0:x1]
    use = (
        coloured
        if np.count_nonzero(coloured) >= params.min_colour_fraction * np.count_nonzero(ring)
        else ring
    )
    depths = window_depth[use]
    counts, edges = np.histogram(depths, bins=params.histogram_bins)
    best = int(np.argmax(counts))
    dominant = 0.5 * (edges[best] + edges[best + 1])
    at_ring_depth = np.abs(window_depth - dominant) <= params.ring_depth_window_m
    in_bin = at_ring_depth & use
    if np.count_nonzero(in_bin) < params.min_ring_pixels:
        return None
    of_one_ring = ring & (np.abs(window_depth - dominant) <= params.ring_depth_extent_m)
    if not _goes_round(of_one_ring, sector, params):
        return None  # the dominant depth is something nearer cutting across the hole, not its ring
    surface_depth = float(np.mean(window_depth[in_bin]))

    hole_radius_m = major * surface_depth / camera.fx
    low = params.hole_radius_m * (1.0 - params.hole_radius_tolerance)
    high = params.hole_radius_m * (1.0 + params.hole_radius_tolerance)
    if not low <= hole_radius_m <= high:
        return None

    centre_depth = surface_depth + params.surface_to_centre_m
    position_camera = camera.pixel_to_point(u, v, centre_depth)[0]
    position_map = transform_points(camera_to_map, position_camera)[0]
    if not params.min_height_m <= position_map[2] <= params.max_height_m:
        return None
    mean_rgb = rgb[y0:y1, x0:x1][in_bin].reshape(-1, 3).mean(axis=0)
    return RingCandidate(
        position_map=position_map,
        position_camera=position_camera,
        centre_px=(float(u), float(v)),
        hole_axes_px=(float(major), float(minor)),
        depth_m=surface_depth,
        mean_rgb=mean_rgb,
        pixel_count=int(np.count_nonzero(in_bin)),
        bounding_box=(x0, y0, x1, y1),
        tube_mask=at_ring_depth & ring,
    )


def register_colour(
    candidate: RingCandidate,
    rgb: np.ndarray,
    white: np.ndarray,
    camera: PinholeCamera,
    camera_to_map: np.ndarray,
    earlier_camera_to_map: np.ndarray,
    params: RingParams,
) -> None:
    """Re-read the candidate's colour where RGB shows its tube, along the way (and as far) the
    camera's motion since `earlier_camera_to_map` moved it; beyond `max_registration_px` its
    colour is unknown."""
    du, dv, depth = image_shift_px(camera, candidate.position_map, camera_to_map, earlier_camera_to_map)
    scale = depth / candidate.depth_m  # the shift at the ring's measured depth, not the nearer pose's
    motion = (du * scale, dv * scale)
    radius = math.hypot(*motion) + params.registration_slack_px
    if not radius <= params.max_registration_px:
        candidate.colour_known = False
        return
    origin = candidate.bounding_box[:2]
    shift = best_colour_shift(
        candidate.tube_mask,
        ~white,
        origin,
        math.ceil(radius),
        motion=motion,
        slack=params.registration_slack_px,
    )
    if shift == (0, 0):
        return
    pixels = shifted_pixels(rgb, candidate.tube_mask, origin, shift)
    coloured = pixels[~shifted_pixels(white, candidate.tube_mask, origin, shift)]
    use = coloured if len(coloured) >= params.min_colour_fraction * len(pixels) else pixels
    if len(use):
        candidate.mean_rgb = use.reshape(-1, 3).mean(axis=0)
        candidate.colour_shift_px = shift


RING_EXTENT_M = 0.1  # a ring's outer radius (0.085 m) and some: how far it reaches above and below its centre
NEAREST_RING_M = 0.3  # m: no ring is seen nearer than this (the Kinect returns nothing under 0.45 m)


def ring_rows(camera: PinholeCamera, camera_to_map: np.ndarray, params: RingParams) -> tuple[int, int]:
    """[top, bottom) image rows that can show a ring: one whose centre lies in the height band,
    NEAREST_RING_M to max_depth_m away. The depth slices are searched only there: each costs a
    few ms over a whole 640 x 480 frame, and a level camera sees the band only above its
    horizon (about the top 45 % of the image)."""
    rows = np.arange(camera.height, dtype=float)
    columns = np.array([0.0, camera.cx, camera.width - 1.0])
    u, v = np.meshgrid(columns, rows)
    rays = camera.pixel_to_ray(u, v) @ camera_to_map[:3, :3].T
    slope = rays[..., 2] / np.maximum(np.hypot(rays[..., 0], rays[..., 1]), 1e-9)  # rise per m out
    height = camera_to_map[2, 3]
    near, far = height + slope * NEAREST_RING_M, height + slope * params.max_depth_m
    low, high = np.minimum(near, far), np.maximum(near, far)
    sees = (high >= params.min_height_m - RING_EXTENT_M) & (low <= params.max_height_m + RING_EXTENT_M)
    shown = np.nonzero(sees.any(axis=1))[0]
    if shown.size == 0:
        return 0, 0
    return int(shown[0]), int(shown[-1]) + 1


def detect_rings(
    rgb: np.ndarray,
    depth: np.ndarray,
    camera: PinholeCamera,
    camera_to_map: np.ndarray,
    params: RingParams,
    earlier_camera_to_map: np.ndarray | None = None,
) -> list[RingCandidate]:
    """All rings in one frame; `camera_to_map` is the 4 x 4 pose of the depth optical frame in map.

    Depth that is not a positive finite number (NaN, +-inf, 0, negative) is no return.
    `earlier_camera_to_map`, the pose as long before as RGB and depth may be out of
    step, lets colours be read where RGB shows each ring (`register_colour`).
    """
    validate_frame(rgb, depth, camera)
    if not np.all(np.isfinite(camera_to_map)):
        raise ValueError(f"camera pose in map is not finite: {camera_to_map.tolist()}")
    depth = depth.astype(np.float32, copy=False)
    depth = np.where(np.isfinite(depth) & (depth > 0.0), depth, np.float32(np.nan))
    white = _white_mask(rgb, params)
    found: list[RingCandidate] = []
    top, bottom = ring_rows(camera, camera_to_map, params)
    in_band = find_holes(depth[top:bottom], params, camera.fx) if bottom > top else []
    holes = [((u, v + top), axes, angle) for (u, v), axes, angle in in_band]
    for hole in _dedupe_holes(holes):
        candidate = examine_hole(hole, rgb, depth, white, camera, camera_to_map, params)
        if candidate is None:
            continue
        duplicate = [
            c
            for c in found
            if np.linalg.norm(c.position_map - candidate.position_map) < params.merge_distance_m
        ]
        if duplicate:
            if duplicate[0].pixel_count >= candidate.pixel_count:
                continue
            found.remove(duplicate[0])
        found.append(candidate)
    if earlier_camera_to_map is not None:
        for candidate in found:
            register_colour(candidate, rgb, white, camera, camera_to_map, earlier_camera_to_map, params)
    return found
