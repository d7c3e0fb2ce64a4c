"""Toss-a-coin and pick-up-the-ring points on the default world: safe for the body, within the arm's reach."""

import math

import numpy as np
import pytest

from erazem_world import load_world
from erazem_world.maps import world_occupancy
from movement.arm_points import (
    ArmPointConfig,
    ArmPointError,
    choose_arm_pose,
    object_in_robot_frame,
    pick_ring_point,
    toss_coin_point,
)

WORLD = load_world("default")
GRID = world_occupancy(WORLD)
WELLS = [(c.x, c.y) for c in WORLD.cylinders]
CONFIG = ArmPointConfig()
TOSS = {"toss_coin_near": 0.30, "toss_coin": 0.35, "toss_coin_far": 0.40}
REACH = {"reach_ring_right_near": 0.30, "reach_ring_right": 0.35, "reach_ring_right_far": 0.40}


def well_approach_poses(well):
    """Approach points the cylinder detector could give: 0.6 m out, facing the well, with room."""
    poses = []
    for angle in np.arange(8) * math.pi / 4:
        x, y = well[0] + 0.6 * math.cos(angle), well[1] + 0.6 * math.sin(angle)
        others = all(math.dist((x, y), w) > 0.45 for w in WELLS if w != well)
        if GRID.has_room(x, y, 0.22) and others:
            poses.append((x, y, math.atan2(well[1] - y, well[0] - x)))
    return poses


def ring_approach_pose(ring):
    """The ring detector's approach point: 0.45 m off the wall surface (0.35 m from the ring), facing it."""
    candidates = [
        (ring.x + 0.35 * math.cos(a), ring.y + 0.35 * math.sin(a)) for a in np.arange(4) * math.pi / 2
    ]
    x, y = max(candidates, key=lambda p: GRID.clearance(*p))
    return x, y, math.atan2(ring.y - y, ring.x - x)


def assert_safe(x, y):
    assert GRID.clearance(x, y) - GRID.resolution >= CONFIG.robot_radius_m + CONFIG.margin_m
    assert (
        min(math.dist((x, y), w) for w in WELLS)
        >= CONFIG.robot_radius_m + CONFIG.well_radius_m + CONFIG.margin_m - 1e-6
    )


@pytest.mark.parametrize("well", WELLS)
def test_toss_points_face_each_well_within_reach_and_keep_off_everything(well):
    poses = well_approach_poses(well)
    assert len(poses) >= 3
    for approach in poses:
        x, y, yaw = toss_coin_point(well, approach, GRID, WELLS)
        assert_safe(x, y)
        ahead, left = object_in_robot_frame((x, y, yaw), well)
        assert abs(left) < 1e-6
        assert 0.33 - 1e-6 <= ahead <= CONFIG.coin_max_reach_m
        name, miss = choose_arm_pose(ahead, TOSS, left, 0.07)
        assert miss <= 0.03, (name, miss)
        # on the line from the approach point to the well
        assert abs(math.remainder(yaw - approach[2], math.tau)) < 1e-6


@pytest.mark.parametrize("ring", WORLD.rings, ids=lambda r: r.colour)
def test_pick_points_put_each_ring_off_the_right_side_within_reach(ring):
    approach = ring_approach_pose(ring)
    x, y, yaw = pick_ring_point((ring.x, ring.y), approach, GRID, WELLS)
    assert_safe(x, y)
    ahead, left = object_in_robot_frame((x, y, yaw), (ring.x, ring.y))
    assert abs(ahead) < 1e-6 and left < 0.0  # straight off the right side
    assert 0.175 <= -left <= CONFIG.ring_max_reach_m
    name, miss = choose_arm_pose(-left, REACH, ahead, 0.05)
    assert miss <= 0.03, (name, miss)


def test_the_halfway_point_is_kept_when_it_is_safe():
    well = (1.8, -0.8)  # in the open middle of room C
    x, y, _ = toss_coin_point(well, (well[0] + 0.9, well[1], math.pi), GRID, [])
    assert math.dist((x, y), well) == pytest.approx(0.45)


def test_no_safe_point_is_a_clear_error():
    well = WELLS[0]
    with pytest.raises(ArmPointError, match="keeps 0.03 m from walls and wells"):
        # another well right where the robot would stand
        toss_coin_point(well, (well[0] + 0.6, well[1], math.pi), GRID, [(well[0] + 0.4, well[1])])
    with pytest.raises(ArmPointError, match="would miss"):
        choose_arm_pose(0.55, TOSS, 0.0, 0.07)


@pytest.mark.parametrize("out", [0.35, 0.29])
def test_a_ring_in_front_of_a_bare_wall_is_picked_from_the_arm_s_reach_not_from_halfway(out):
    """12 cm in front of the default world's west wall, approach point `out` m away: halfway
    would be safe for the body but nearer than the arm's nearest reach pose (0.30 m); an approach
    point nearer than that is passed."""
    ring, approach = (-2.83, -0.6), (-2.83 + out, -0.6, math.pi)
    x, y, yaw = pick_ring_point(ring, approach, GRID, WELLS)
    ahead, left = object_in_robot_frame((x, y, yaw), ring)
    assert -left == pytest.approx(CONFIG.ring_min_reach_m, abs=0.006) and ahead == pytest.approx(
        0.0, abs=1e-6
    )
    assert choose_arm_pose(-left, REACH, ahead, 0.05)[0] == "reach_ring_right_near"
    assert_safe(x, y)
