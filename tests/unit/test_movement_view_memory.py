"""What the camera already looked at (movement.view_memory): dwell, goals left, turns cut short."""

import math

import numpy as np
import pytest

from erazem_geometry.grid import OccupancyGrid
from movement.exploration import ExplorationConfig, detection_weights
from movement.view_memory import ViewMemory, ViewMemoryConfig, turn_for_fronts

CONFIG = ExplorationConfig()
GOALS = [(1.2, 1.0, 0.0), (4.8, 1.0, 0.0)]  # the two ends of a 6 x 2 m room


def long_room() -> OccupancyGrid:
    data = np.zeros((40, 120), dtype=np.int8)  # 6 x 2 m, origin (0, 0)
    data[:, 0] = data[:, -1] = data[0, :] = data[-1, :] = 100
    return OccupancyGrid(data, 0.05)


def turn_on_the_spot(memory: ViewMemory, grid: OccupancyGrid, x: float, y: float, start_s: float) -> float:
    """A full turn at 0.6 rad/s sampled every 0.05 s (the stop check's rate); returns the end time."""
    t = start_s
    for yaw in np.arange(0.0, 2.0 * math.pi, 0.6 * 0.05):
        memory.note(grid, (x, y, float(yaw)), t)
        t += 0.05
    return t


def test_a_turn_at_one_end_looks_at_that_goals_walls_and_leaves_the_other_goals():
    grid = long_room()
    memory = ViewMemory(CONFIG)
    memory.set_goals(grid, GOALS)
    mine_before = [len(memory.fronts_left(k)[0]) for k in range(2)]
    assert min(mine_before) > 40  # each end owns its walls
    turn_on_the_spot(memory, grid, 1.2, 1.0, 0.0)
    assert len(memory.fronts_left(0)[0]) < 0.1 * mine_before[0]
    assert len(memory.fronts_left(1)[0]) > 0.8 * mine_before[1]
    assert memory.nothing_left(0) and not memory.nothing_left(1)
    before, after = detection_weights(grid, GOALS, (1.2, 1.0), CONFIG), memory.weights_left(2)
    assert after[0] < 0.2 * before[0] and after[1] > 1.5 * before[1]  # shares of what is left


def test_a_glimpse_is_not_a_look():
    """Looking at the far goal's end wall for 1 s is not the 1.2 s it takes; 2 s is."""
    grid = long_room()
    memory = ViewMemory(CONFIG)
    memory.set_goals(grid, GOALS)

    def end_wall() -> int:  # its fronts within 2.5 m of (3.6, 1.0) left: the corners are farther
        xs, ys = memory.fronts_left(1)
        return int(np.sum((xs > 5.8) & (np.abs(ys - 1.0) < 0.7)))

    assert end_wall() > 10
    for i in range(4):  # 1 s: samples at 0, 0.25, 0.5, 0.75, each counting 0.25 s
        memory.note(grid, (3.6, 1.0, 0.0), 0.25 * i)
    assert end_wall() > 10
    for i in range(4, 8):
        memory.note(grid, (3.6, 1.0, 0.0), 0.25 * i)
    assert end_wall() == 0


def test_a_pause_in_sampling_is_not_dwell_and_a_new_map_starts_afresh():
    grid = long_room()
    memory = ViewMemory(CONFIG, ViewMemoryConfig(seen_dwell_s=1.2, seen_sample_s=0.25, seen_max_gap_s=0.5))
    memory.set_goals(grid, GOALS)
    left = len(memory.fronts_left(1)[0])
    memory.note(grid, (3.6, 1.0, 0.0), 0.0)
    memory.note(grid, (3.6, 1.0, 0.0), 30.0)  # one sample 30 s later adds 0.5 s, not 30
    assert len(memory.fronts_left(1)[0]) == left
    memory.note(long_room(), (3.6, 1.0, 0.0), 30.5)  # the same map as a new object: kept
    memory.note(grid, (3.6, 1.0, 0.0), 31.0)
    assert len(memory.fronts_left(1)[0]) < left
    other = long_room()
    other.data[10:12, 60:62] = 100
    memory.note(other, (3.6, 1.0, 0.0), 31.5)  # another map: owners unknown until set_goals
    assert not memory.nothing_left(0) and memory.weights_left(2) is None


def test_the_turn_left_covers_the_fronts_left_and_never_more_than_planned():
    fov = math.radians(60.0)
    bearing = lambda deg: (np.array([math.cos(math.radians(deg))]), np.array([math.sin(math.radians(deg))]))  # noqa: E731
    assert turn_for_fronts(0.0, 0.0, 0.0, *bearing(20.0), fov, math.pi) == 0.0  # already in view
    assert math.degrees(turn_for_fronts(0.0, 0.0, 0.0, *bearing(90.0), fov, math.pi)) == pytest.approx(60.0)
    assert turn_for_fronts(0.0, 0.0, 0.0, *bearing(200.0), fov, 1.0) == 1.0
    assert turn_for_fronts(0.0, 0.0, 0.0, np.zeros(0), np.zeros(0), fov, 1.0) == 0.0


def test_config_refuses_nonsense():
    with pytest.raises(ValueError, match="seen_sample_s"):
        ViewMemoryConfig(seen_sample_s=0.0)
    with pytest.raises(ValueError, match="seen_min_floor_share"):
        ViewMemoryConfig(seen_min_floor_share=1.5)
