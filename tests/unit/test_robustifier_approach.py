"""Robustifier: approach poses are re-checked against the static map."""

import math

import numpy as np
import pytest

from erazem_geometry.grid import OCCUPIED, OccupancyGrid
from robustifier.approach import has_room_for_robot, reachable_approach

CLEARANCE = 0.2


def room_grid() -> OccupancyGrid:
    """A 4 m x 4 m room (0.05 m cells, origin at (-2, -2)) with 0.1 m walls and a wall at y = 1."""
    data = np.zeros((80, 80), dtype=np.int8)
    data[:2, :] = data[-2:, :] = data[:, :2] = data[:, -2:] = OCCUPIED
    data[59:61, 20:60] = OCCUPIED  # y in [0.95, 1.05), x in [-1, 1)
    return OccupancyGrid(data, 0.05, -2.0, -2.0)


def test_free_approach_is_kept():
    grid = room_grid()
    pose, how = reachable_approach(grid, (0.0, 0.95), (0.0, 0.3, math.pi / 2), [], CLEARANCE, 0.5)
    assert how == "consensus" and pose == (0.0, 0.3, math.pi / 2)


def test_approach_next_to_a_wall_is_pushed_off_and_faces_the_object():
    grid = room_grid()
    assert not has_room_for_robot(grid, 0.3, 0.85, CLEARANCE)
    pose, how = reachable_approach(grid, (0.3, 0.95), (0.3, 0.85, math.pi / 2), [], CLEARANCE, 0.5)
    assert how == "pushed"
    assert has_room_for_robot(grid, pose[0], pose[1], CLEARANCE)
    assert pose[1] < 0.8 and abs(pose[0] - 0.3) < 0.05
    assert math.cos(pose[2] - math.atan2(0.95 - pose[1], 0.3 - pose[0])) == pytest.approx(1.0)


def test_approach_inside_the_wall_falls_back_to_a_candidate():
    grid = room_grid()
    # behind the wall and outside the room: cannot be pushed into room within 0.1 m
    candidates = [(5.0, 5.0, 0.0), (0.2, 0.35, math.pi / 2)]
    pose, how = reachable_approach(grid, (0.2, 0.95), (2.5, 1.0, 0.0), candidates, CLEARANCE, 0.1)
    assert how == "candidate" and pose == (0.2, 0.35, math.pi / 2)


def test_no_reachable_approach_gives_none():
    grid = room_grid()
    assert reachable_approach(grid, (0.0, 0.0), (3.0, 3.0, 0.0), [(3.0, 3.1, 0.0)], CLEARANCE, 0.1) is None
    with pytest.raises(ValueError, match="clearance"):
        reachable_approach(grid, (0.0, 0.0), (0.0, 0.0, 0.0), [], 0.0, 0.1)
