"""Laser ray casting on an occupancy grid: synthetic scans for tests and benchmarks.

Rays march at a quarter cell from the sensor and stop at the first occupied
cell; no return within range_max gives +inf, as a real scanner reports.
"""

from __future__ import annotations

import numpy as np

from erazem_geometry.grid import OccupancyGrid


def cast_ranges(
    grid: OccupancyGrid,
    sensor_pose: tuple[float, float, float],
    angles: np.ndarray,
    range_max: float,
) -> np.ndarray:
    """Range along each beam (angles relative to the sensor heading) to the first occupied cell."""
    x, y, yaw = sensor_pose
    step = 0.25 * grid.resolution
    t = np.arange(1, int(np.ceil(range_max / step)) + 1) * step
    beam = yaw + np.asarray(angles, dtype=float)
    px = x + np.cos(beam)[:, None] * t[None, :]
    py = y + np.sin(beam)[:, None] * t[None, :]
    row, col = grid.world_to_cell(px, py)
    inside = grid.in_bounds(row, col)
    occupied = np.zeros(px.shape, dtype=bool)
    occupied[inside] = grid.occupied_mask[row[inside], col[inside]]
    first = np.argmax(occupied, axis=1)
    hit = occupied[np.arange(len(beam)), first]
    return np.where(hit, t[first], np.inf)
