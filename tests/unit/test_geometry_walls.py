"""Wall geometry of erazem_geometry.walls on synthetic maps: nearest wall,
Hough wall line and normal (straight, corner, noisy, diagonal), approach point
side choice and pushing points off walls."""

import math

import numpy as np
import pytest

from erazem_geometry.grid import FREE, OCCUPIED, UNKNOWN, OccupancyGrid
from erazem_geometry.walls import (
    NoWallNearError,
    anchor_on_wall,
    approach_point_for_wall_object,
    nearest_wall_cell,
    push_off_walls,
    wall_line_near,
    wall_normal_towards,
)

RES = 0.05


def empty_grid(size_m: float = 6.0, origin: float = -3.0, fill: int = FREE) -> OccupancyGrid:
    n = int(round(size_m / RES))
    return OccupancyGrid(np.full((n, n), fill, dtype=np.int8), RES, origin, origin)


def add_wall(grid: OccupancyGrid, x0, y0, x1, y1, thickness: float = 0.1) -> None:
    """Mark cells whose centre lies within thickness/2 of the segment (like the map generator)."""
    rows, cols = np.mgrid[0 : grid.height, 0 : grid.width]
    cx, cy = grid.cell_to_world(rows, cols)
    p0, d = np.array([x0, y0]), np.array([x1 - x0, y1 - y0])
    length = np.linalg.norm(d)
    d = d / length
    rel_x, rel_y = cx - p0[0], cy - p0[1]
    along = np.clip(rel_x * d[0] + rel_y * d[1], 0.0, length)
    dist = np.hypot(rel_x - along * d[0], rel_y - along * d[1])
    grid.data[dist <= thickness / 2.0] = OCCUPIED


def angle_between(a, b) -> float:
    return math.degrees(math.acos(np.clip(np.dot(a, b) / (np.linalg.norm(a) * np.linalg.norm(b)), -1, 1)))


def test_nearest_wall_cell_finds_the_wall_not_the_far_one():
    grid = empty_grid()
    add_wall(grid, -2.0, 1.0, 2.0, 1.0)
    add_wall(grid, -2.0, 1.6, 2.0, 1.6)
    row, col = nearest_wall_cell(grid, 0.3, 0.8)
    _, wy = grid.cell_to_world(row, col)
    assert wy == pytest.approx(0.975, abs=0.03)
    with pytest.raises(NoWallNearError, match="no occupied map cell"):
        nearest_wall_cell(grid, 0.0, -1.0, max_radius=0.5)


def test_straight_wall_line_and_normal_towards_viewer():
    grid = empty_grid()
    add_wall(grid, -2.0, 1.0, 2.0, 1.0)
    cell = nearest_wall_cell(grid, 0.2, 0.92)
    line = wall_line_near(grid, cell)
    assert abs(line.direction[1]) < math.sin(math.radians(0.5))
    assert line.line_distance(0.0, 1.0) < 0.06  # on one of the two surfaces of the 0.1 m wall
    np.testing.assert_allclose(wall_normal_towards(line, (0.5, -0.5)), [0.0, -1.0], atol=0.02)
    np.testing.assert_allclose(wall_normal_towards(line, (0.5, 2.5)), [0.0, 1.0], atol=0.02)


@pytest.mark.parametrize("angle_deg", [15.0, 30.0, 45.0, 60.0, 127.0])
def test_diagonal_wall_normal_within_two_degrees(angle_deg):
    grid = empty_grid()
    a = math.radians(angle_deg)
    d = np.array([math.cos(a), math.sin(a)])
    add_wall(grid, *(-2.0 * d), *(2.0 * d))
    normal_true = np.array([-d[1], d[0]])
    face = 0.3 * d + 0.06 * normal_true  # on the wall surface, slightly out
    viewer = 0.3 * d + 1.5 * normal_true
    anchor = anchor_on_wall(grid, tuple(face), tuple(viewer))
    assert angle_between(anchor.normal, normal_true) < 2.0
    # the surface point lies on the wall's face (thickness/2 = 0.05 m from the centre line)
    assert float(np.dot([anchor.surface_x, anchor.surface_y], normal_true)) == pytest.approx(0.05, abs=0.03)


def test_corner_picks_the_wall_the_object_hangs_on():
    grid = empty_grid()
    add_wall(grid, -2.0, 1.0, 1.0, 1.0)  # wall along x at y = 1
    add_wall(grid, 1.0, 1.0, 1.0, -2.0)  # wall along y at x = 1, meeting it in a corner
    # a face on the y = 1 wall, 0.2 m from the corner, seen from inside the room
    anchor = anchor_on_wall(grid, (0.8, 0.93), (0.0, 0.0))
    np.testing.assert_allclose(anchor.normal, [0.0, -1.0], atol=0.035)
    # a face on the x = 1 wall, 0.2 m from the corner
    anchor = anchor_on_wall(grid, (0.93, 0.8), (0.0, 0.0))
    np.testing.assert_allclose(anchor.normal, [-1.0, 0.0], atol=0.035)


def test_t_junction_measurement_behind_the_wall_uses_the_sight_line():
    grid = empty_grid()
    add_wall(grid, -0.5, -1.5, -0.5, 1.5)  # the face's wall, x = -0.5
    add_wall(grid, -2.0, 0.0, -0.5, 0.0)  # a wall meeting it from behind, y = 0
    viewer = (1.1, 0.8)
    # depth error put the face 0.16 m behind its wall, next to the other wall's end
    anchor = anchor_on_wall(grid, (-0.66, 0.1), viewer)
    np.testing.assert_allclose(anchor.normal, [1.0, 0.0], atol=0.02)
    assert anchor.surface_x == pytest.approx(-0.45, abs=0.03)
    # the wall behind is never chosen for a viewer in front, wherever near the junction the face is
    for y in np.linspace(-0.15, 0.15, 7):
        anchor = anchor_on_wall(grid, (-0.42, y), viewer)
        np.testing.assert_allclose(anchor.normal, [1.0, 0.0], atol=0.02)


def test_cube_side_gives_its_outline_not_a_line_across_it():
    grid = empty_grid()
    rows, cols = np.mgrid[0 : grid.height, 0 : grid.width]
    cx, cy = grid.cell_to_world(rows, cols)
    grid.data[(np.abs(cx - 1.0) <= 0.3) & (np.abs(cy - 1.0) <= 0.3)] = OCCUPIED  # a 0.6 m cube
    anchor = anchor_on_wall(grid, (0.62, 1.1), (-0.5, 1.2))  # a ring beside its -x face
    np.testing.assert_allclose(anchor.normal, [-1.0, 0.0], atol=0.02)
    assert anchor.surface_x == pytest.approx(0.7, abs=0.03)


def test_rotated_map_origin():
    grid = empty_grid()
    grid.origin_yaw = math.radians(20.0)
    add_wall(grid, -2.0, 1.0, 2.0, 1.0)  # a wall along world x, i.e. diagonal in the grid
    x, y, yaw = approach_point_for_wall_object(grid, (0.0, 0.97), (0.0, -1.0), 0.6)
    assert (x, y) == pytest.approx((0.0, 0.35), abs=0.04)
    assert yaw == pytest.approx(math.pi / 2, abs=math.radians(2.0))


def test_noisy_map_still_gives_the_wall_normal():
    rng = np.random.default_rng(3)
    grid = empty_grid()
    add_wall(grid, -2.0, 1.0, 2.0, 1.0)
    add_wall(grid, -2.0, -2.0, 2.0, -1.5)  # another wall, farther away, tilted
    speckle = rng.random(grid.data.shape) < 0.02
    grid.data[speckle] = OCCUPIED
    holes = (rng.random(grid.data.shape) < 0.15) & (grid.data == OCCUPIED)
    grid.data[holes] = FREE
    for x in np.linspace(-1.5, 1.5, 7):
        anchor = anchor_on_wall(grid, (x, 0.94), (x + 0.3, -0.5))
        assert angle_between(anchor.normal, [0.0, -1.0]) < 4.0, f"at x={x:.2f}"


def test_approach_point_on_the_viewer_side_and_distance_out():
    grid = empty_grid()
    add_wall(grid, -2.0, 1.0, 2.0, 1.0)
    # the same noisy face measurement seen from either side of the wall
    x, y, yaw = approach_point_for_wall_object(grid, (0.4, 1.02), (0.0, -1.0), 0.6)
    assert (x, y) == pytest.approx((0.4, 0.95 - 0.6), abs=0.03)
    assert yaw == pytest.approx(math.pi / 2, abs=0.03)
    x, y, yaw = approach_point_for_wall_object(grid, (0.4, 1.02), (0.0, 2.5), 0.6)
    assert (x, y) == pytest.approx((0.4, 1.05 + 0.6), abs=0.03)
    assert yaw == pytest.approx(-math.pi / 2, abs=0.03)


def test_approach_point_without_viewer_uses_the_free_side():
    grid = empty_grid(fill=UNKNOWN)
    grid.data[:, :] = UNKNOWN
    rows, _ = np.mgrid[0 : grid.height, 0 : grid.width]
    _, cy = grid.cell_to_world(rows, 0)
    grid.data[cy < 1.0] = FREE  # free below the wall, unknown above it
    add_wall(grid, -2.0, 1.0, 2.0, 1.0)
    x, y, yaw = approach_point_for_wall_object(grid, (0.0, 1.0), None, 0.6)
    assert y == pytest.approx(0.35, abs=0.03)


def test_no_wall_raises_a_clear_error():
    grid = empty_grid()
    with pytest.raises(NoWallNearError):
        approach_point_for_wall_object(grid, (0.0, 0.0), (1.0, 0.0), 0.6)


def test_push_off_walls_moves_out_to_clearance():
    grid = empty_grid()
    add_wall(grid, -2.0, 1.0, 2.0, 1.0)
    x, y = push_off_walls(grid, 0.0, 0.9, clearance=0.3, max_shift=0.5)
    assert x == pytest.approx(0.0, abs=0.03)
    assert 0.6 <= y <= 0.72
    assert grid.has_room(x, y, 0.3)
    # a point already with room is returned unchanged
    assert push_off_walls(grid, 0.0, 0.0, 0.3) == (0.0, 0.0)
    # a point inside the wall comes out on the nearer side
    x, y = push_off_walls(grid, 0.0, 0.98, clearance=0.2, max_shift=0.5)
    assert y < 1.0 and grid.has_room(x, y, 0.2)


def test_push_off_walls_gives_none_in_a_narrow_corridor():
    grid = empty_grid()
    add_wall(grid, -2.0, 0.25, 2.0, 0.25)
    add_wall(grid, -2.0, -0.25, 2.0, -0.25)
    assert push_off_walls(grid, 0.0, 0.1, clearance=0.3, max_shift=0.6) is None
    assert push_off_walls(grid, 0.0, 0.1, clearance=0.15, max_shift=0.6) is not None
