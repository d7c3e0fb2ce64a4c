"""The default apartment has what the task needs, placed where the robot can use it."""

import math

import numpy as np
import pytest
from scipy import ndimage
from skimage.graph import MCP_Geometric

from erazem_world import load_world
from erazem_world.maps import world_occupancy
from erazem_world.validation import ROBOT_RADIUS_M, brides, matches_preferences, robot_reachable_mask

INFLATED_RADIUS_M = ROBOT_RADIUS_M + 0.2
"""A planner's inflated robot: doors must let it through everywhere."""


@pytest.fixture(scope="module")
def world():
    return load_world("default")


def test_apartment_size_and_walls(world):
    corners = np.vstack([w.corners() for w in world.walls])
    width, depth = np.ptp(corners, axis=0)
    assert 5.5 <= width <= 6.5 and 4.5 <= depth <= 5.5
    assert all(w.height == 0.6 for w in world.walls)
    long_walls = [w for w in world.walls if w.length > 0.5]
    assert all(w.thickness == 0.1 for w in long_walls)
    assert any(abs(math.sin(2 * w.yaw)) > 0.9 for w in long_walls), "no diagonal wall"


def test_every_room_reachable_by_an_inflated_robot(world):
    grid = world_occupancy(world)
    room = ndimage.distance_transform_edt(grid.free_mask) * grid.resolution
    regions, _ = ndimage.label(room >= INFLATED_RADIUS_M)
    start = regions[grid.world_to_cell(world.robot.x, world.robot.y)]
    for x, y in [(-2.0, -1.5), (-2.0, 1.5), (1.5, 1.5), (1.5, -1.5)]:  # rooms A, B, C-top, C-bottom
        assert regions[grid.world_to_cell(x, y)] == start, (
            f"room at ({x}, {y}) cut off for a {INFLATED_RADIUS_M} m robot"
        )


def test_faces_on_walls_at_picture_height(world):
    assert world.gargamel.role == "gargamel" and len(world.women) >= 5
    for person in world.people:
        gap = min(w.distance_to(person.x, person.y) for w in world.walls)
        assert 0.015 <= gap <= 0.035, f"{person.id} hangs {gap:.3f} m off the wall"
        assert person.z == 0.35
        ahead = (person.x + 0.5 * math.cos(person.yaw), person.y + 0.5 * math.sin(person.yaw))
        assert world_occupancy(world).clearance(*ahead) >= 0.25, f"no room in front of {person.id}"


def _path_lengths_from(world, x: float, y: float) -> tuple:
    grid, reachable, _, _ = robot_reachable_mask(world)
    costs = np.where(reachable, 1.0, np.inf)
    lengths, _ = MCP_Geometric(costs).find_costs([tuple(int(v) for v in grid.world_to_cell(x, y))])
    return grid, lengths * grid.resolution


def test_story_both_loops_run(world):
    gargamel = world.gargamel
    matching = [w for w in world.women if matches_preferences(world, w.id)]
    assert len(matching) >= 2
    start = (gargamel.x + 0.6 * math.cos(gargamel.yaw), gargamel.y + 0.6 * math.sin(gargamel.yaw))
    grid, lengths = _path_lengths_from(world, *start)

    def walk(person):
        return lengths[
            grid.world_to_cell(person.x + 0.6 * math.cos(person.yaw), person.y + 0.6 * math.sin(person.yaw))
        ]

    by_walk = sorted(matching, key=walk)
    assert all(np.isfinite(walk(w)) for w in matching)
    first = by_walk[0]
    assert first.id not in gargamel.likes or not first.will_marry, "the first match met would finish the task"
    assert any(w.id in gargamel.likes and not w.will_marry for w in matching), "no woman says no"
    assert any(w.id not in gargamel.likes for w in matching), "Gargamel never rejects anyone"
    assert brides(world), "nobody finishes the task"


def test_wells_and_rings(world):
    assert len(world.cylinders) >= 4 and all(c.radius == 0.12 and c.height == 0.45 for c in world.cylinders)
    ring_colours = [r.colour for r in world.rings]
    assert len(ring_colours) >= 4 and len(set(ring_colours)) == len(ring_colours)
    walls = [w for w in world.walls if w.length > 0.5]
    for cyl in world.cylinders:
        gap = min(w.distance_to(cyl.x, cyl.y) for w in world.walls) - cyl.radius
        assert gap >= 0.5, f"well {cyl.colour} has only {gap:.2f} m around it"
    ring_cubes = []
    for ring in world.rings:
        cubes = [w for w in world.walls if w.distance_to(ring.x, ring.y) < 1e-6]
        assert len(cubes) == 1, ring
        cube = cubes[0]
        assert (cube.length, cube.thickness, cube.height) == (0.2, 0.2, 0.6)
        assert min(w.distance_to(cube.x, cube.y) for w in walls) == pytest.approx(0.1, abs=0.01), (
            "cube off the wall"
        )
        assert ring.z == pytest.approx(0.6 + 0.11 + 0.085)
        ring_cubes.append(cube)
    obstacles = [w for w in world.walls if w.length <= 0.5 and w not in ring_cubes]
    assert len(obstacles) >= 2, "no obstacle cubes"
