"""What the robot can see from a spot: ray casting through the static map.

Exploration is judged by what its goals let the robot see. Two questions,
both answered by a fan of rays marched through the grid and stopped at the
first cell that is not free (a wall, or unknown space beyond the map):

* which free cells lie in line of sight within a range (`visible_cells`,
  `coverage`): the floor an exploration tour has looked over, 360 degrees
  around each goal;
* which wall-surface cells a forward camera with a horizontal field of view
  and a depth window hits first (`camera_hits`): faces and rings hang on walls,
  so the walls are what the Kinect must have seen.

The fan is dense enough (half a cell apart at full range, samples a quarter
cell apart along each ray) that every cell in range that a straight line of
free cells reaches is hit by some ray, and no ray slips through a wall corner.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from erazem_geometry.grid import OccupancyGrid

SAMPLE_STEP_CELLS = 0.25
"""Spacing of samples along a ray, in cells."""
RAY_GAP_CELLS = 0.5
"""Largest gap between neighbouring rays at full range, in cells."""


@dataclass(frozen=True)
class RayFan:
    """Rays from one point: the cells each ray crosses while free, and the cell that stopped it."""

    rows: np.ndarray  # (rays, samples) cell rows of the samples
    cols: np.ndarray
    free_before_hit: np.ndarray  # (rays, samples) True for samples before the first blocked one
    hit: np.ndarray  # (rays,) True where the ray met a non-free cell within range
    hit_row: np.ndarray  # (rays,) cell of that first blocked sample (garbage where not hit)
    hit_col: np.ndarray
    hit_range: np.ndarray  # (rays,) metres to it (inf where not hit)
    angles: np.ndarray  # (rays,) world direction of each ray


def cast_fan(grid: OccupancyGrid, x: float, y: float, angles: np.ndarray, max_range: float) -> RayFan:
    """March rays at world directions `angles` from (x, y) up to `max_range`."""
    step = SAMPLE_STEP_CELLS * grid.resolution
    t = np.arange(0, int(math.ceil(max_range / step)) + 1) * step
    angles = np.asarray(angles, dtype=float)
    px = x + np.cos(angles)[:, None] * t[None, :]
    py = y + np.sin(angles)[:, None] * t[None, :]
    rows, cols = grid.world_to_cell(px, py)
    inside = grid.in_bounds(rows, cols)
    blocked = np.ones(rows.shape, dtype=bool)
    blocked[inside] = ~grid.free_mask[rows[inside], cols[inside]]
    first = np.argmax(blocked, axis=1)
    ray_index = np.arange(len(angles))
    hit = blocked[ray_index, first]
    free_before_hit = np.where(hit[:, None], np.arange(len(t))[None, :] < first[:, None], True)
    return RayFan(
        rows=rows,
        cols=cols,
        free_before_hit=free_before_hit,
        hit=hit,
        hit_row=rows[ray_index, first],
        hit_col=cols[ray_index, first],
        hit_range=np.where(hit, t[first], np.inf),
        angles=angles,
    )


def fan_angles(grid: OccupancyGrid, max_range: float, centre: float = 0.0, width: float = 2.0 * math.pi):
    """Ray directions covering `width` radians around `centre`, dense enough for `max_range`."""
    spacing = RAY_GAP_CELLS * grid.resolution / max(max_range, grid.resolution)
    count = max(2, int(math.ceil(width / spacing)) + 1)
    if width >= 2.0 * math.pi:
        return centre + np.linspace(-math.pi, math.pi, count, endpoint=False)
    return centre + np.linspace(-width / 2.0, width / 2.0, count)


def visible_cells(grid: OccupancyGrid, x: float, y: float, max_range: float = 2.5) -> np.ndarray:
    """Boolean mask of the free cells in line of sight of (x, y) within `max_range` metres."""
    fan = cast_fan(grid, x, y, fan_angles(grid, max_range), max_range)
    mask = np.zeros(grid.data.shape, dtype=bool)
    keep = fan.free_before_hit
    mask[fan.rows[keep], fan.cols[keep]] = True
    return mask


def free_side_normals(grid: OccupancyGrid) -> tuple[np.ndarray, np.ndarray]:
    """Per cell, the world unit vector pointing away from the nearest walls into free space:
    the gradient of the smoothed free mask (zero far from any wall). Read at the free cell in
    front of a wall it is that wall's outward normal, on either side of a one-cell wall."""
    key = "coverage.free_side_normals"
    if key not in grid._cache:
        smooth = ndimage.gaussian_filter(grid.free_mask.astype(float), sigma=1.0)
        d_row, d_col = np.gradient(smooth)
        c, s = math.cos(grid.origin_yaw), math.sin(grid.origin_yaw)
        nx, ny = c * d_col - s * d_row, s * d_col + c * d_row
        norm = np.hypot(nx, ny)
        norm[norm < 1e-9] = np.inf
        grid._cache[key] = (nx / norm, ny / norm)
    return grid._cache[key]


def wall_fronts(grid: OccupancyGrid, floor: np.ndarray) -> np.ndarray:
    """Floor cells touching a wall: one per side of a wall, even of a wall one cell thick, so
    "seen from this side" is a cell of its own. Faces and rings hang in front of these."""
    beside = ndimage.binary_dilation(grid.occupied_mask, structure=ndimage.generate_binary_structure(2, 1))
    return floor & beside


def detectable_wall_fronts(
    grid: OccupancyGrid,
    x: float,
    y: float,
    fronts: np.ndarray,
    min_range: float,
    max_range: float,
    max_incidence: float,
    heading: float = 0.0,
    width: float = 2.0 * math.pi,
) -> np.ndarray:
    """The `fronts` (see `wall_fronts`) on whose wall a camera turning a full circle at (x, y)
    would detect what hangs there: the last free cell of a ray that ends on a wall
    `min_range`-`max_range` metres away, seen within `max_incidence` radians of the wall's
    normal (faces and rings are flat things on walls; the face benchmark's Haar detector
    finds 79 % of faces at 45 degrees and 10 % at 60). With a `width` under a full turn, what
    a camera facing `heading` (world radians) with that field of view detects."""
    fan = cast_fan(grid, x, y, fan_angles(grid, max_range, heading, width), max_range)
    ok = fan.hit & (fan.hit_range >= min_range) & (fan.hit_range <= max_range)
    rays = np.nonzero(ok)[0]
    rays = rays[grid.occupied_mask[fan.hit_row[rays], fan.hit_col[rays]]]  # a wall, not unknown space
    before = np.maximum(fan.free_before_hit[rays].sum(axis=1) - 1, 0)
    rows, cols = fan.rows[rays, before], fan.cols[rays, before]
    nx, ny = free_side_normals(grid)
    facing = -(np.cos(fan.angles[rays]) * nx[rows, cols] + np.sin(fan.angles[rays]) * ny[rows, cols])
    keep = (facing >= math.cos(max_incidence)) & fronts[rows, cols]
    mask = np.zeros(grid.data.shape, dtype=bool)
    mask[rows[keep], cols[keep]] = True
    return mask


def detectable_floor(
    grid: OccupancyGrid,
    x: float,
    y: float,
    floor: np.ndarray,
    min_range: float,
    max_range: float,
    heading: float = 0.0,
    width: float = 2.0 * math.pi,
) -> np.ndarray:
    """The `floor` cells in line of sight of (x, y) `min_range`-`max_range` metres away (where a
    well standing there is detected), all round or in a camera's `width` about `heading`."""
    fan = cast_fan(grid, x, y, fan_angles(grid, max_range, heading, width), max_range)
    step = SAMPLE_STEP_CELLS * grid.resolution
    along = np.arange(fan.rows.shape[1]) * step
    keep = fan.free_before_hit & (along >= min_range)[None, :]
    mask = np.zeros(grid.data.shape, dtype=bool)
    mask[fan.rows[keep], fan.cols[keep]] = True
    return mask & floor


def reachable_free_cells(grid: OccupancyGrid, start_xy: tuple[float, float]) -> np.ndarray:
    """Free cells in the start's 8-connected free region: the floor that exploration must look over."""
    labels, _ = ndimage.label(grid.free_mask, structure=np.ones((3, 3), dtype=bool))
    row, col = (int(v) for v in grid.world_to_cell(*start_xy))
    if not grid.in_bounds(row, col) or labels[row, col] == 0:
        raise ValueError(f"start ({start_xy[0]:.2f}, {start_xy[1]:.2f}) is not in free space")
    return labels == labels[row, col]


def covered_cells(grid: OccupancyGrid, points: Iterable, max_range: float = 2.5) -> np.ndarray:
    """Union of `visible_cells` over points (anything with .x and .y, or (x, y) pairs)."""
    mask = np.zeros(grid.data.shape, dtype=bool)
    for point in points:
        px, py = (point.x, point.y) if hasattr(point, "x") else point[:2]
        mask |= visible_cells(grid, float(px), float(py), max_range)
    return mask


def coverage(
    grid: OccupancyGrid,
    goals: Iterable,
    max_range: float = 2.5,
    start_xy: tuple[float, float] | None = None,
) -> float:
    """Share of the free cells reachable from the start that some goal sees within `max_range`.

    Without `start_xy` the first goal stands in for the start (the robot
    reaches every goal, so they share its free region).
    """
    goals = list(goals)
    if not goals:
        return 0.0
    if start_xy is None:
        first = goals[0]
        start_xy = (first.x, first.y) if hasattr(first, "x") else tuple(first[:2])
    region = reachable_free_cells(grid, start_xy)
    seen = covered_cells(grid, goals, max_range) & region
    return float(seen.sum()) / float(region.sum())


def camera_hits(
    grid: OccupancyGrid,
    x: float,
    y: float,
    yaw: float,
    targets: np.ndarray,
    fov: float = math.radians(60.0),
    min_range: float = 0.45,
    max_range: float = 2.5,
) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) of `targets` cells (a boolean mask, e.g. wall surfaces) a forward camera sees.

    A cell is seen when a ray inside the field of view stops on it first, at a
    range the depth sensor returns (nothing closer than `min_range` is
    measured, but it still hides what lies behind).
    """
    fan = cast_fan(grid, x, y, fan_angles(grid, max_range, yaw, fov), max_range)
    in_window = fan.hit & (fan.hit_range >= min_range) & (fan.hit_range <= max_range)
    rows, cols = fan.hit_row[in_window], fan.hit_col[in_window]
    on_target = targets[rows, cols]
    return rows[on_target], cols[on_target]
