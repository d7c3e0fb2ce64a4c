"""Re-checking an object's approach pose against the static map before it is sent.

Each detector computes an approach point from one noisy detection; the
combined one can still land too close to a wall (the student robot's ring
approach point ended up inside one). The robot must be able to stand there,
so the point has to be free with room for the robot; if it is not, it is
pushed off the walls, and failing that the nearest inlier detection's own
approach point that has room is used.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.walls import push_off_walls


def has_room_for_robot(grid: OccupancyGrid, x: float, y: float, clearance: float) -> bool:
    """Free cell with a disc of `clearance` metres of free space around it."""
    return bool(grid.is_free(x, y)) and bool(grid.has_room(x, y, clearance))


def facing(x: float, y: float, target_x: float, target_y: float) -> float:
    """Yaw at (x, y) that looks at the target."""
    return math.atan2(target_y - y, target_x - x)


def reachable_approach(
    grid: OccupancyGrid,
    object_xy: tuple[float, float],
    approach: tuple[float, float, float],
    candidates: Iterable[tuple[float, float, float]],
    clearance: float,
    max_shift: float,
) -> tuple[tuple[float, float, float], str] | None:
    """An approach pose with room for the robot, and how it was obtained.

    In order: the combined pose as it is ("consensus"); pushed off the walls by
    at most `max_shift` metres, then turned to face the object ("pushed"); the
    first of `candidates` (the inlier detections' own poses, nearest first)
    that has room ("candidate"). None when none of them does.
    """
    if clearance <= 0.0 or not math.isfinite(clearance):
        raise ValueError(f"approach clearance must be a positive number of metres, got {clearance}")
    x, y, yaw = approach
    if has_room_for_robot(grid, x, y, clearance):
        return (x, y, yaw), "consensus"
    pushed = push_off_walls(grid, x, y, clearance, max_shift=max_shift)
    if pushed is not None and has_room_for_robot(grid, pushed[0], pushed[1], clearance):
        px, py = pushed
        return (px, py, facing(px, py, object_xy[0], object_xy[1])), "pushed"
    for cx, cy, cyaw in candidates:
        if has_room_for_robot(grid, cx, cy, clearance):
            return (cx, cy, cyaw), "candidate"
    return None
