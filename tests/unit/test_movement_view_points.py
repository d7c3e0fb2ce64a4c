"""Viewing points: from where the camera sees a ring or well whole, on the default world."""

import math

import pytest

from erazem_geometry.camera import PinholeCamera
from erazem_world import load_world
from erazem_world.maps import world_occupancy
from movement.arm_points import ArmPointConfig, ArmPointError
from movement.view_points import ViewConfig, viewing_distance, viewing_point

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


def test_no_free_point_is_a_clear_error():
    ring = WORLD.rings[0]
    approach = ring_approach_pose(ring)
    tight = ViewConfig(max_extra_m=0.0, fov_margin=0.05)  # needs a point far out, searches none
    with pytest.raises(ArmPointError, match="from which the camera sees it"):
        viewing_point((ring.x, ring.y, ring.z), approach, GRID, WELLS, tight)
