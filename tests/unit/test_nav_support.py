"""Parameters from YAML, recovery behaviours and the synthetic laser."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from erazem_geometry.grid import OCCUPIED, OccupancyGrid
from erazem_ros.params import load_config, unknown_keys
from navigation.costmap import Costmap, CostmapConfig
from navigation.global_planner import PlannerConfig
from navigation.likelihood_field import LaserModelConfig
from navigation.local_controller import ControllerConfig
from navigation.localiser import LocaliserNodeConfig, UpdateConfig
from navigation.lost_detector import LostConfig
from navigation.navigator import NavigatorConfig, PlannerNodeConfig
from navigation.particle_filter import FilterConfig
from navigation.raycast import cast_ranges
from navigation.recovery import RecoveryConfig, RecoverySequence

CONFIG = Path(__file__).resolve().parents[2] / "catkin_ws" / "src" / "navigation" / "config"


def box_room() -> OccupancyGrid:
    data = np.zeros((60, 60), dtype=np.int8)
    data[:2, :] = data[-2:, :] = OCCUPIED
    data[:, :2] = data[:, -2:] = OCCUPIED
    return OccupancyGrid(data, 0.05, origin_x=-1.5, origin_y=-1.5)


@pytest.mark.parametrize(
    "name, classes",
    [
        ("localiser.yaml", (FilterConfig, LaserModelConfig, UpdateConfig, LostConfig, LocaliserNodeConfig)),
        (
            "planner.yaml",
            (
                CostmapConfig,
                PlannerConfig,
                ControllerConfig,
                RecoveryConfig,
                NavigatorConfig,
                PlannerNodeConfig,
            ),
        ),
    ],
)
def test_config_files_set_every_field_and_nothing_else(name, classes):
    params = yaml.safe_load((CONFIG / name).read_text())
    assert unknown_keys(params, *classes) == [], "every key in the YAML must be a parameter"
    for cls in classes:
        config = load_config(cls, params)
        for field in config.__dataclass_fields__:
            assert field in params, f"{name} must document {cls.__name__}.{field}"
            assert getattr(config, field) == pytest.approx(
                tuple(params[field]) if isinstance(params[field], list) else params[field]
            )


def test_mistyped_parameters_are_named():
    with pytest.raises(ValueError, match="min_particles must be an integer"):
        load_config(FilterConfig, {"min_particles": 5.5})
    with pytest.raises(ValueError, match="sigma_hit must be a number"):
        load_config(LaserModelConfig, {"sigma_hit": "wide"})
    with pytest.raises(ValueError, match="behaviours must be a list"):
        load_config(RecoveryConfig, {"behaviours": "rotate"})
    with pytest.raises(ValueError, match="unknown recovery behaviours"):
        load_config(RecoveryConfig, {"behaviours": ["dance"]})
    assert load_config(FilterConfig, {"alpha1": 1}).alpha1 == 1.0


def test_recoveries_run_in_order_and_are_bounded():
    costmap = Costmap(box_room(), CostmapConfig(obstacle_depth=0.0))  # single-cell marks, counted
    costmap.update_from_scan((0.0, 0.0), np.array([[0.5, 0.0], [0.0, 1.2]]), np.array([True, True]))
    assert costmap.live.sum() == 2
    config = RecoveryConfig(behaviours=("clear_live", "rotate", "back_off"), max_attempts=3)
    sequence = RecoverySequence(config, costmap)
    assert sequence.begin((0.0, 0.0, 0.0)) == "clear_live"
    # 1.2 m away is forgotten; 0.5 m away (within clear_keep_radius, maybe unseen) stays
    assert costmap.live.sum() == 1 and costmap.live[costmap.grid.world_to_cell(0.5, 0.0)]
    assert sequence.step((0.0, 0.0, 0.0))[2]
    assert sequence.begin((0.0, 0.0, 0.0)) == "rotate"
    yaw, turned = 0.0, 0
    while True:
        linear, angular, done = sequence.step((0.0, 0.0, yaw))
        if done:
            break
        assert linear == 0.0 and angular == pytest.approx(config.rotate_speed)
        yaw = math.remainder(yaw + angular * 0.1, math.tau)
        turned += 1
    assert turned * 0.1 * config.rotate_speed == pytest.approx(2 * math.pi, abs=0.1)
    assert sequence.begin((0.0, 0.0, 0.0)) == "back_off"
    x, steps = 0.0, 0
    while not (result := sequence.step((x, 0.0, 0.0)))[2]:
        assert result[0] < 0.0
        x += result[0] * 0.1
        steps += 1
    assert x == pytest.approx(-config.back_off_distance, abs=0.02)
    assert sequence.exhausted and sequence.begin((0.0, 0.0, 0.0)) is None


def test_back_off_refuses_to_reverse_into_a_wall():
    costmap = Costmap(box_room(), CostmapConfig())
    sequence = RecoverySequence(RecoveryConfig(behaviours=("back_off", "back_off")), costmap)
    sequence.begin((-1.2, 0.0, 0.0))  # 0.2 m in front of the left wall, facing away from it
    linear, angular, done = sequence.step((-1.2, 0.0, 0.0))
    assert not done and linear == RecoveryConfig().back_off_speed and angular == 0.0, "away: forward"
    sequence.begin((-1.2, 0.0, 0.0))
    sequence.current.direction = -1.0  # were it to reverse, it would stop at once
    assert sequence.step((-1.2, 0.0, 0.0)) == (0.0, 0.0, True)


def test_raycast_measures_walls_and_reports_no_return_as_inf():
    grid = box_room()
    angles = np.array([0.0, math.pi / 2, math.pi])
    ranges = cast_ranges(grid, (0.0, 0.0, 0.0), angles, 8.0)
    assert ranges == pytest.approx([1.4, 1.4, 1.4], abs=0.02)
    assert np.isinf(cast_ranges(grid, (0.0, 0.0, 0.0), np.array([0.0]), 1.0))[0]
