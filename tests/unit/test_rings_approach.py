"""Ring approach points: on the side of the wall the ring's cube stands, whichever side the camera is on."""

from __future__ import annotations

import math

import numpy as np
import pytest

from erazem_geometry.grid import OCCUPIED, OccupancyGrid
from ring_detector.approach import blocked_length, facing_yaw, ring_approach

RES = 0.05


def room_with_divider() -> OccupancyGrid:
    """6 x 6 m room (origin (-3, -3)), a full-width divider at y = 0.25..0.35, a 0.2 m cube south of it."""
    data = np.zeros((120, 120), dtype=np.int8)
    data[:2, :] = data[-2:, :] = data[:, :2] = data[:, -2:] = OCCUPIED
    grid = OccupancyGrid(data, RES, -3.0, -3.0)
    rows, cols = np.mgrid[0:120, 0:120]
    x, y = grid.cell_to_world(rows, cols)
    data[(y > 0.25) & (y < 0.35)] = OCCUPIED
    data[(np.abs(x - 0.5) < 0.1) & (y > 0.05) & (y < 0.25)] = OCCUPIED
    return OccupancyGrid(data, RES, -3.0, -3.0)


@pytest.mark.parametrize("camera", [(0.3, -1.2), (1.2, -0.9), (0.5, 1.5), (-0.4, 1.2)])
@pytest.mark.parametrize("error", [(0.0, 0.0), (0.03, 0.04), (-0.04, -0.03)])
def test_approach_is_on_the_cube_side_from_either_room(camera, error):
    grid = room_with_divider()
    ring = (0.5 + error[0], 0.15 + error[1])
    x, y, yaw = ring_approach(grid, ring, camera, 0.45, 0.6, 0.35, 0.18, 0.75)
    assert y < 0.0, f"approach point ({x:.2f}, {y:.2f}) is behind the wall"
    assert abs(y - (0.05 - 0.45)) < 0.06 and abs(x - 0.5) < 0.1
    assert grid.has_room(x, y, 0.18)
    assert abs(math.atan2(math.sin(yaw - math.pi / 2), math.cos(yaw - math.pi / 2))) < 0.1, (
        "must face the wall"
    )
    assert abs(facing_yaw(yaw) + math.pi / 2) < 0.1


def test_a_ring_near_a_side_wall_is_approached_from_its_own_front():
    """A cube 0.5 m from a perpendicular wall, seen diagonally over that wall."""
    grid = room_with_divider()
    data = grid.data.copy()
    rows, cols = np.mgrid[0:120, 0:120]
    x, y = grid.cell_to_world(rows, cols)
    data[(np.abs(x + 1.0) < 0.05) & (y < 0.25)] = OCCUPIED  # wall x = -1 from the divider southwards
    data[(np.abs(x + 0.45) < 0.1) & (y > 0.05) & (y < 0.25)] = OCCUPIED  # the ring's cube
    grid = OccupancyGrid(data, RES, -3.0, -3.0)
    for camera in [(-2.8, -1.9), (-1.5, -1.2), (0.4, -1.4)]:
        x, y, yaw = ring_approach(grid, (-0.45, 0.16), camera, 0.45, 0.6, 0.35, 0.18, 0.75)
        assert y < -0.3 and abs(x + 0.45) < 0.15, f"from {camera}: ({x:.2f}, {y:.2f})"


def test_no_wall_near_gives_none():
    grid = room_with_divider()
    assert ring_approach(grid, (-1.5, -1.5), (-1.5, -2.5), 0.45, 0.6, 0.35, 0.18, 0.75) is None


def test_blocked_length_counts_solid_map():
    grid = room_with_divider()
    assert blocked_length(grid, (0.5, -0.4), (0.5, 0.15)) == pytest.approx(0.10, abs=0.03)
    assert blocked_length(grid, (0.5, 0.8), (0.5, 0.15)) == pytest.approx(0.20, abs=0.03)
    assert blocked_length(grid, (-1.0, -1.0), (-1.0, -2.0)) == 0.0
