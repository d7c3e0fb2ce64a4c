"""Where to stand to pick a ring up: in front of its wall, on the side it hangs on.

Rings float above cubes standing against walls, higher than the walls, so
the camera also sees a ring over a wall from the room behind it, and the
wall nearest to a ring in a corner is not always the one it hangs on. The
approach point (erazem_geometry.walls: nearest wall by Hough, normal, a fixed
distance out, facing the wall) is computed as seen from the camera and from
eight directions around the ring; of the points with room for the robot and
near enough to the ring, the one with the least solid map between it and the
ring wins: from the ring's own side only its cube (about half a cube deep)
lies in between, from behind also the wall.
"""

from __future__ import annotations

import math

import numpy as np

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.walls import NoWallNearError, approach_point_for_wall_object


def blocked_length(grid: OccupancyGrid, start_xy, end_xy) -> float:
    """Metres of non-free map along the straight segment from start to end (quarter-cell samples)."""
    start, end = np.asarray(start_xy, dtype=float), np.asarray(end_xy, dtype=float)
    length = float(np.linalg.norm(end - start))
    steps = max(2, int(math.ceil(length / (0.25 * grid.resolution))) + 1)
    t = np.linspace(0.0, 1.0, steps)
    free = grid.is_free(start[0] + t * (end[0] - start[0]), start[1] + t * (end[1] - start[1]))
    return float(np.count_nonzero(~np.asarray(free))) * length / (steps - 1)


def ring_approach(
    grid: OccupancyGrid,
    ring_xy: tuple[float, float],
    camera_xy: tuple[float, float],
    distance: float,
    search_radius: float,
    max_blocked: float,
    robot_radius: float,
    max_ring_distance: float,
) -> tuple[float, float, float] | None:
    """(x, y, yaw facing the wall) of the approach point on the ring's side, or None when there is none.

    A candidate qualifies when it has room for the robot, lies at most
    `max_ring_distance` from the ring and at most `max_blocked` metres of
    solid map lie between it and the ring.
    """
    ring = np.asarray(ring_xy, dtype=float)
    angles = np.arange(8) * (math.pi / 4.0)
    viewers = [np.asarray(camera_xy, dtype=float)] + [
        ring + np.array([math.cos(a), math.sin(a)]) for a in angles
    ]
    candidates = []
    for viewer in viewers:
        try:
            x, y, yaw = approach_point_for_wall_object(
                grid, tuple(ring), tuple(viewer), distance, search_radius
            )
        except NoWallNearError:
            continue
        if math.hypot(x - ring[0], y - ring[1]) > max_ring_distance or not grid.has_room(x, y, robot_radius):
            continue
        blocked = blocked_length(grid, (x, y), ring)
        if blocked <= max_blocked:
            candidates.append((round(blocked / (0.25 * grid.resolution)), len(candidates), (x, y, yaw)))
    if not candidates:
        return None
    return min(candidates)[2]  # least blocked; among equals, the camera's view first


def facing_yaw(approach_yaw: float) -> float:
    """The direction the ring's side faces: opposite to the robot's heading at the approach point."""
    return math.atan2(math.sin(approach_yaw + math.pi), math.cos(approach_yaw + math.pi))
