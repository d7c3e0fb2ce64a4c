"""Toss-a-coin and pick-up-the-ring points on the default world: safe for the body, within the arm's reach."""

import dataclasses
import math

import numpy as np
import pytest

from erazem_geometry.grid import OCCUPIED, OccupancyGrid
from erazem_world import load_world
from erazem_world.maps import world_occupancy
from movement.arm_points import (
    ArmPointConfig,
    ArmPointError,
    choose_arm_pose,
    is_safe,
    object_in_robot_frame,
    pick_ring_point,
    stand_around,
    stand_cost,
    toss_coin_point,
)
from movement.fine_approach import FineApproachConfig, line_blocked_reason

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
    assert 0.175 <= -left <= CONFIG.ring_max_reach_m + 1e-6
    name, miss = choose_arm_pose(-left, REACH, ahead, 0.05)
    assert miss <= 0.03, (name, miss)


def test_the_arm_s_best_reach_on_the_approach_line_is_kept_when_it_is_safe():
    well = (1.8, -0.8)  # in the open middle of room C
    x, y, yaw = toss_coin_point(well, (well[0] + 0.9, well[1], math.pi), GRID, [])
    assert math.dist((x, y), well) == pytest.approx(CONFIG.coin_best_reach_m, abs=0.003)
    assert y == pytest.approx(well[1], abs=1e-6) and yaw == pytest.approx(math.pi), (
        "on the line: shortest drive"
    )


def test_no_safe_point_is_a_clear_error_naming_what_blocks_it():
    well = WELLS[0]
    others = [(well[0] + 0.4 * math.cos(a), well[1] + 0.4 * math.sin(a)) for a in np.arange(6) * math.pi / 3]
    with pytest.raises(ArmPointError, match="keeps 0.03 m from walls, blocks and wells") as error:
        # wells all round, right where the robot would stand
        toss_coin_point(well, (well[0] + 0.6, well[1], math.pi), GRID, others)
    assert "by the well at" in str(error.value) and "in any direction" in str(error.value)
    with pytest.raises(ArmPointError, match="would miss"):
        choose_arm_pose(0.55, TOSS, 0.0, 0.07)


@pytest.mark.parametrize("out", [0.35, 0.29])
def test_a_ring_in_front_of_a_bare_wall_is_picked_from_the_arm_s_reach_not_from_halfway(out):
    """12 cm in front of the default world's west wall, approach point `out` m away: halfway
    would be safe for the body but nearer than the arm's nearest reach pose (0.30 m); an approach
    point nearer than that is passed, to the arm's best reach."""
    ring, approach = (-2.83, -0.6), (-2.83 + out, -0.6, math.pi)
    x, y, yaw = pick_ring_point(ring, approach, GRID, WELLS)
    ahead, left = object_in_robot_frame((x, y, yaw), ring)
    assert -left == pytest.approx(CONFIG.ring_best_reach_m, abs=0.006) and ahead == pytest.approx(
        0.0, abs=1e-6
    )
    assert choose_arm_pose(-left, REACH, ahead, 0.05)[0] == "reach_ring_right"
    assert_safe(x, y)


@pytest.mark.parametrize("ring", WORLD.rings, ids=lambda r: r.colour)
def test_after_a_miss_the_next_pick_stands_elsewhere_and_still_reaches_the_ring(ring):
    """A miss is information: each new stand turns >= 20 deg around the ring or stands >= 3 cm
    nearer or farther than every stand tried, and is as safe and as reachable as the first."""
    ring_xy, approach = (ring.x, ring.y), ring_approach_pose(ring)
    tried = []
    for _ in range(3):
        x, y, yaw = pick_ring_point(ring_xy, approach, GRID, WELLS, CONFIG, tried)
        bearing, distance = stand_around(ring_xy, (x, y))
        for old_bearing, old_distance in tried:
            turn = abs(math.degrees(math.remainder(bearing - old_bearing, math.tau)))
            assert turn >= CONFIG.retry_min_turn_deg - 1e-6 or abs(distance - old_distance) >= 0.03 - 1e-6
        assert_safe(x, y)
        ahead, left = object_in_robot_frame((x, y, yaw), ring_xy)
        assert abs(ahead) < 1e-6 and CONFIG.ring_min_reach_m - 1e-6 <= -left <= CONFIG.ring_max_reach_m + 1e-6
        tried.append((bearing, distance))


def test_a_tried_stand_is_used_again_only_when_no_other_fits():
    """Asked to stand away from everything (a 360 deg, 1 m exclusion), the cheapest stand is the
    same as with nothing tried: the arm tries again rather than giving up."""
    well = (1.8, -0.8)
    approach = (well[0] + 0.9, well[1], math.pi)
    first = toss_coin_point(well, approach, GRID, [])
    everywhere = dataclasses.replace(CONFIG, retry_min_turn_deg=360.0, retry_min_step_m=1.0)
    assert toss_coin_point(well, approach, GRID, [], everywhere, [stand_around(well, first[:2])]) == first
    elsewhere = toss_coin_point(well, approach, GRID, [], CONFIG, [stand_around(well, first[:2])])
    assert math.dist(elsewhere[:2], first[:2]) > 0.02


def room_with_blocks(*blocks: tuple[float, float, float, float]) -> OccupancyGrid:
    """A 4 x 4 m room (0.1 m walls, 0.05 m cells, origin at its south-west corner) with
    blocks given as (x_min, x_max, y_min, y_max) in metres."""
    data = np.zeros((80, 80), dtype=np.int8)
    data[:2, :], data[-2:, :], data[:, :2], data[:, -2:] = OCCUPIED, OCCUPIED, OCCUPIED, OCCUPIED
    for x0, x1, y0, y1 in blocks:
        data[int(round(y0 / 0.05)) : int(round(y1 / 0.05)), int(round(x0 / 0.05)) : int(round(x1 / 0.05))] = (
            OCCUPIED
        )
    return OccupancyGrid(data, 0.05)


def on_line_stands_are_all_unsafe(obj, approach, grid, wells, reach) -> bool:
    """What the student system's rule had: the places on the object -> approach line."""
    length = math.dist(obj, approach[:2])
    unit = ((approach[0] - obj[0]) / length, (approach[1] - obj[1]) / length)
    return not any(
        is_safe(obj[0] + d * unit[0], obj[1] + d * unit[1], grid, wells, CONFIG)
        for d in np.arange(reach[0], reach[1] + 1e-9, 0.005)
    )


def test_a_ring_in_a_corner_beside_a_block_is_picked_from_another_direction_within_its_axis():
    grid = room_with_blocks((0.1, 0.6, 0.1, 0.5))  # a block filling the south-west corner
    ring = (0.22, 0.66)  # on the west wall, 12 cm out, just north of the block
    approach = (0.67, 0.75, math.pi)
    reach = (CONFIG.ring_min_reach_m, CONFIG.ring_max_reach_m)
    assert on_line_stands_are_all_unsafe(ring, approach, grid, [], reach), "the test needs a cramped line"
    x, y, yaw = pick_ring_point(ring, approach, grid, [])
    assert is_safe(x, y, grid, [], CONFIG)
    ahead, left = object_in_robot_frame((x, y, yaw), ring)
    assert abs(ahead) < 1e-6 and reach[0] - 1e-6 <= -left <= reach[1]
    axis = math.atan2(approach[1] - ring[1], approach[0] - ring[0])
    off_axis = abs(math.remainder(math.atan2(y - ring[1], x - ring[0]) - axis, math.tau))
    assert 0.0 < off_axis <= math.radians(CONFIG.ring_max_off_axis_deg) + 1e-9


def test_a_well_beside_a_block_is_tossed_into_from_where_there_is_room():
    grid = room_with_blocks((2.35, 2.65, 0.85, 1.15))  # its face 0.35 m from the well's centre
    well, approach = (2.0, 1.0), (2.45, 1.45, -3 * math.pi / 4)
    reach = (CONFIG.coin_min_reach_m, CONFIG.coin_max_reach_m)
    assert on_line_stands_are_all_unsafe(well, approach, grid, [well], reach)
    x, y, yaw = toss_coin_point(well, approach, grid, [])
    assert is_safe(x, y, grid, [well], CONFIG)
    ahead, left = object_in_robot_frame((x, y, yaw), well)
    assert abs(left) < 1e-6 and reach[0] <= ahead <= reach[1]
    assert line_blocked_reason(grid, [well], approach[:2], (x, y), FineApproachConfig()) is None


def test_a_ring_with_no_room_within_its_axis_names_what_blocks_it():
    grid = room_with_blocks((0.1, 0.6, 0.1, 0.45), (0.1, 0.6, 0.7, 1.1))  # a nook 25 cm wide
    ring, approach = (0.22, 0.575), (0.62, 0.575, math.pi)
    with pytest.raises(ArmPointError, match="within 45 deg of its axis") as error:
        pick_ring_point(ring, approach, grid, [])
    assert "by the static map (walls, blocks, cubes)" in str(error.value)


def test_every_stand_weighs_drive_reach_and_clearance():
    comfortable = CONFIG.comfortable_clearance_m
    assert stand_cost(0.0, 0.0, comfortable, CONFIG) == 0.0
    assert stand_cost(0.5, 0.0, comfortable, CONFIG) == pytest.approx(0.5 * CONFIG.drive_cost_per_m)
    assert stand_cost(0.0, -0.05, comfortable, CONFIG) == pytest.approx(0.05 * CONFIG.reach_cost_per_m)
    assert stand_cost(0.0, 0.0, 0.0, CONFIG) == pytest.approx(comfortable * CONFIG.clearance_cost_per_m)


def corridor_and_room(door_from: float = 1.45, door_to: float = 2.54) -> OccupancyGrid:
    """room_with_blocks() split at y = 2.0 by a 0.06 m wall: a room south, a corridor north, one
    door from `door_from` to `door_to` (gen_1077's door, 1.09 m)."""
    grid = room_with_blocks()
    data = grid.data.copy()
    rows, cols = np.indices(data.shape)
    x, y = grid.cell_to_world(rows, cols)
    data[(np.abs(y - 2.0) < 0.03) & ((x < door_from) | (x > door_to))] = OCCUPIED
    return OccupancyGrid(data, grid.resolution)


def test_a_well_that_shuts_a_door_is_approached_from_the_robot_s_side():
    """gen_1077: the blue well 0.4 m north of a 1.09 m door was seen from the room south of it, so
    its approach point lay in the room; the robot, now in the corridor, could not get there (the
    well's live marks shut the door): three tries of five recoveries each, then FAILED. From the
    corridor the approach moves round the well, into the corridor; from the room it stays."""
    from movement.arm_points import approach_on_the_robots_side

    grid = corridor_and_room()
    well = (1.935, 2.406)
    approach = (2.06, 1.81, math.atan2(well[1] - 1.81, well[0] - 2.06))
    (x, y, yaw), why = approach_on_the_robots_side(well, approach, (0.5, 3.2), grid, [well], "well")
    assert y > 2.1 and "cannot be reached from the robot's side" in why, (x, y, why)
    assert is_safe(x, y, grid, [well], CONFIG)
    assert math.dist((x, y), well) >= math.dist(approach[:2], well) - 1e-6
    assert abs(math.remainder(yaw - math.atan2(well[1] - y, well[0] - x), math.tau)) < 1e-9
    assert toss_coin_point(well, (x, y, yaw), grid, [well])[1] > 2.1, "the toss stand is in the corridor too"
    assert approach_on_the_robots_side(well, approach, (2.0, 1.0), grid, [well], "well") == (
        approach,
        "as detected",
    )
    open_door = approach_on_the_robots_side(
        (2.0, 3.0), (2.0, 2.4, -math.pi / 2), (2.0, 1.0), grid, [(2.0, 3.0)], "well"
    )
    assert open_door[1] == "as detected", "a well that leaves the door open keeps its approach"


def test_a_ring_is_approached_from_the_robot_s_side_only_along_its_hole_axis():
    from movement.arm_points import approach_on_the_robots_side

    grid = corridor_and_room()
    well = (1.935, 2.406)  # shuts the door
    ring, approach = (1.0, 1.6), (1.0, 1.25, -math.pi / 2)  # hanging in the room, its axis north-south
    with pytest.raises(ArmPointError, match="far end of its hole axis"):
        approach_on_the_robots_side(ring, approach, (0.5, 3.2), grid, [well], "ring")  # behind: the wall
    free_ring, free_approach = (3.0, 1.0), (3.0, 0.6, math.pi / 2)  # in the open room
    blocker = [(3.0, 0.35)]  # a well right behind its approach point shuts off nothing, but sits on it
    (x, y, _), why = approach_on_the_robots_side(free_ring, free_approach, (1.0, 1.0), grid, [], "ring")
    assert (x, y, why) == (*free_approach[:2], "as detected")
    (x, y, _), why = approach_on_the_robots_side(free_ring, free_approach, (1.0, 1.0), grid, blocker, "ring")
    assert math.isclose(x, 3.0, abs_tol=1e-9) and y > 1.3 and "+180 deg" in why, (x, y, why)
