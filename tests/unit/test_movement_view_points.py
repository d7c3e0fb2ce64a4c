"""Viewing points: from where the camera sees a ring or well whole, on the default world and in a corner."""

import math

import numpy as np
import pytest

from erazem_geometry.camera import PinholeCamera
from erazem_geometry.grid import OCCUPIED, OccupancyGrid
from erazem_world import load_world
from erazem_world.maps import world_occupancy
from movement.arm_points import ArmPointConfig, ArmPointError
from movement.view_points import ViewConfig, seen_from_view, sees, viewing_distance, viewing_point
from support import REPO_ROOT

WORLD = load_world("default")
GRID = world_occupancy(WORLD)
WELLS = [(c.x, c.y) for c in WORLD.cylinders]
CONFIG = ViewConfig()
BODY = ArmPointConfig()


def ring_approach_pose(ring):
    """The approach point 0.35 m out from the ring on its freest side, facing it."""
    candidates = [
        (ring.x + 0.35 * math.cos(a), ring.y + 0.35 * math.sin(a))
        for a in (0, 0.5 * math.pi, math.pi, 1.5 * math.pi)
    ]
    x, y = max(candidates, key=lambda p: GRID.clearance(*p))
    return x, y, math.atan2(ring.y - y, ring.x - x)


def test_the_default_field_of_view_is_the_kinects():
    kinect = PinholeCamera.from_fov(640, 480, math.radians(60.0))
    assert 0.5 * kinect.vertical_fov == pytest.approx(CONFIG.half_vertical_fov_rad, abs=0.005)


def test_a_ring_needs_more_than_a_metre_and_a_well_only_its_approach_point():
    assert 1.2 < viewing_distance(0.8, CONFIG) < 1.6
    assert viewing_distance(0.35, CONFIG) == pytest.approx(CONFIG.camera_forward_m)


@pytest.mark.parametrize("well", WORLD.cylinders, ids=lambda c: c.colour)
def test_a_well_is_viewed_from_where_its_detector_sees_it_not_from_its_approach_point(well):
    """bench_detectability: no well is detected from 0.6 m (its approach point), every one from 0.9 m."""
    others = [w for w in WELLS if w != (well.x, well.y)]
    best = max(
        ((well.x + 0.6 * math.cos(a), well.y + 0.6 * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 16)),
        key=lambda p: GRID.clearance(*p),
    )
    approach = (*best, math.atan2(well.y - best[1], well.x - best[0]))
    x, y, yaw = viewing_point((well.x, well.y, well.height / 2.0), approach, GRID, others, CONFIG, BODY)
    assert CONFIG.min_distance_m - 1e-6 <= math.hypot(x - well.x, y - well.y) <= CONFIG.min_distance_m + 1.5
    assert abs(math.remainder(yaw - math.atan2(well.y - y, well.x - x), 2 * math.pi)) < 1e-6


@pytest.mark.parametrize("ring", WORLD.rings, ids=lambda r: r.colour)
def test_every_default_ring_has_a_free_viewing_point_it_fits_in_view_from(ring):
    approach = ring_approach_pose(ring)
    x, y, yaw = viewing_point((ring.x, ring.y, ring.z), approach, GRID, WELLS)
    distance = math.hypot(ring.x - x, ring.y - y)
    assert distance >= viewing_distance(ring.z, CONFIG) - 1e-6
    camera_distance = distance - CONFIG.camera_forward_m
    elevation = math.atan2(ring.z - CONFIG.camera_height_m, camera_distance)
    assert elevation <= CONFIG.half_vertical_fov_rad * CONFIG.fov_margin + 1e-6
    assert abs(math.remainder(yaw - math.atan2(ring.y - y, ring.x - x), math.tau)) < 1e-9
    assert GRID.clearance(x, y) - GRID.resolution >= BODY.robot_radius_m + BODY.margin_m
    # on the approach line, past the approach point
    ax, ay = approach[:2]
    cross = (ax - ring.x) * (y - ring.y) - (ay - ring.y) * (x - ring.x)
    assert abs(cross) < 1e-6 and distance >= math.hypot(ax - ring.x, ay - ring.y)


ROOM = load_world(REPO_ROOT / "tests/worlds/mission_room.yaml")
ROOM_GRID = world_occupancy(ROOM)


def test_a_ring_in_a_corner_is_viewed_from_a_line_turned_off_the_side_wall():
    # 12 cm in front of the south wall's face (y = -1.95), 21 cm from the west one's (x = -1.95):
    # straight out from the south wall the robot would stand 21 cm from the west wall, under 26
    ring_xyz, approach = (-1.74, -1.83, 0.795), (-1.74, -1.50, -0.5 * math.pi)
    x, y, yaw = viewing_point(ring_xyz, approach, ROOM_GRID, [])
    assert ROOM_GRID.clearance(x, y) - ROOM_GRID.resolution >= BODY.robot_radius_m + BODY.margin_m
    outward = math.degrees(math.atan2(y - ring_xyz[1], x - ring_xyz[0]))
    assert 90.0 - 45.0 - 1e-6 <= outward < 90.0 - 1.0  # turned off north, away from the west wall
    assert math.hypot(x - ring_xyz[0], y - ring_xyz[1]) >= viewing_distance(ring_xyz[2], CONFIG) - 1e-6
    assert abs(math.remainder(yaw - math.atan2(ring_xyz[1] - y, ring_xyz[0] - x), math.tau)) < 1e-9
    straight = ViewConfig(max_turn_rad=0.0)
    with pytest.raises(ArmPointError, match="from which the camera sees it"):
        viewing_point(ring_xyz, approach, ROOM_GRID, [], straight)


def test_no_free_point_is_a_clear_error():
    ring = WORLD.rings[0]
    approach = ring_approach_pose(ring)
    tight = ViewConfig(max_extra_m=0.0, fov_margin=0.05, max_turn_rad=0.0)  # a point far out, searches none
    with pytest.raises(ArmPointError, match="from which the camera sees it"):
        viewing_point((ring.x, ring.y, ring.z), approach, GRID, WELLS, tight)


def corridor_above_a_room() -> OccupancyGrid:
    """A 1.2 m corridor (y 2.0-3.2) above a room (y 0.2-1.9), split by a 0.1 m wall, 6 m long."""
    data = np.full((70, 130), OCCUPIED, dtype=np.int8)  # 5 cm cells: x 0-6.5, y 0-3.5
    data[4:38, 5:125] = 0  # the room, y 0.2-1.9
    data[40:64, 5:125] = 0  # the corridor, y 2.0-3.2; the wall between is y 1.9-2.0
    return OccupancyGrid(data, 0.05)


def test_a_viewing_point_sees_the_ring_and_is_not_behind_the_corridors_wall():
    """gen_1001: a ring 12 cm in front of the corridor's far wall; straight out, 1.41 m away, lies
    the room behind the near wall, from where the camera sees that wall and nothing else."""
    grid = corridor_above_a_room()
    ring_xyz, approach = (3.0, 3.08, 0.795), (3.0, 2.63, 0.5 * math.pi)
    x, y, yaw = viewing_point(ring_xyz, approach, grid, [])
    assert 2.0 < y < 3.2, "in the corridor, where the ring is"
    assert sees(grid, (x, y), ring_xyz[:2], CONFIG)
    assert math.hypot(x - ring_xyz[0], y - ring_xyz[1]) >= viewing_distance(ring_xyz[2], CONFIG) - 1e-6
    assert not sees(grid, (3.0, 3.08 - 1.45), ring_xyz[:2], CONFIG), "straight out: behind the wall"
    with pytest.raises(ArmPointError, match="from which the camera sees it"):
        viewing_point(ring_xyz, approach, grid, [], ViewConfig(max_turn_rad=0.0))


def test_a_place_the_ring_was_seen_from_is_a_view_when_free_even_behind_a_wall():
    """The corridor's ring: seen once from the room behind the wall (the camera looks over it:
    gen_1036's ring was read only from there), once from the corridor. Both are evidence; the
    nearest free one is the view, a well beside it rules it out, nothing left is a clear error."""
    grid = corridor_above_a_room()
    ring_xy = (3.0, 3.08)
    seen = [(4.5, 2.6), (3.0, 1.5)]
    x, y, yaw = seen_from_view(ring_xy, seen, (3.0, 1.0), grid, [])
    assert (x, y) == (3.0, 1.5) and not sees(grid, (x, y), ring_xy, CONFIG), "behind the wall, nearest"
    assert yaw == pytest.approx(math.pi / 2)
    assert seen_from_view(ring_xy, seen, (3.0, 1.0), grid, [(3.0, 1.2)])[:2] == (4.5, 2.6), "a well there"
    assert seen_from_view(ring_xy, seen, (3.0, 1.0), grid, [], besides=(3.1, 1.4))[:2] == (4.5, 2.6)
    with pytest.raises(ArmPointError, match="none of the places the camera saw the object"):
        seen_from_view(ring_xy, seen, (3.0, 1.0), grid, [(3.0, 1.2), (4.5, 2.9)])
    with pytest.raises(ArmPointError, match="over 0.30 m from the view already tried"):
        seen_from_view(ring_xy, seen[:1], (3.0, 1.0), grid, [], besides=(4.4, 2.6))


def test_a_place_the_ring_was_seen_from_too_near_for_the_vertical_view_is_not_a_view():
    """gen_1076: the look from a seen-from place 1.41 m from a ring 0.8 m up (the robot stops up to
    8 cm short of its goal) saw nothing, and the ring was forgotten as moved. With the viewing
    distance and a margin as the least, the farther place is the view; none left is a clear error."""
    grid = corridor_above_a_room()
    ring_xy = (3.0, 3.08)
    least = viewing_distance(0.8, CONFIG) + 0.15
    seen = [(4.7, 2.6), (3.0, 3.08 - 1.45)]  # 1.77 m and 1.45 m out
    assert seen_from_view(ring_xy, seen, (3.0, 1.0), grid, [])[:2] == seen[1], "without a least distance"
    assert seen_from_view(ring_xy, seen, (3.0, 1.0), grid, [], min_distance_m=least)[:2] == seen[0]
    with pytest.raises(ArmPointError, match=f"at least {least:.2f} m from it"):
        seen_from_view(ring_xy, seen[1:], (3.0, 1.0), grid, [], min_distance_m=least)
