"""Camera model, transforms and occupancy grid of erazem_geometry."""

import math

import numpy as np
import pytest

from erazem_geometry.camera import PinholeCamera
from erazem_geometry.grid import OccupancyGrid, displaced
from erazem_geometry.transforms import (
    matrix_from_pose2d,
    normalize_angle,
    pose2d_from_matrix,
    quaternion_from_yaw,
    transform_points,
    yaw_from_quaternion,
)


def kinect() -> PinholeCamera:
    return PinholeCamera.from_fov(640, 480, math.radians(60.0))


def test_kinect_intrinsics_match_the_contract():
    cam = kinect()
    assert cam.fx == pytest.approx(554.256, abs=1e-3)
    assert cam.fy == cam.fx
    assert (cam.cx, cam.cy) == (319.5, 239.5)
    assert math.degrees(cam.vertical_fov) == pytest.approx(46.83, abs=0.01)


def test_pixel_to_point_and_back():
    cam = kinect()
    u = np.array([0.0, 319.5, 639.0, 100.0])
    v = np.array([0.0, 239.5, 479.0, 400.0])
    depth = np.array([1.0, 2.0, 3.0, 7.5])
    points = cam.pixel_to_point(u, v, depth)
    np.testing.assert_allclose(points[:, 2], depth)
    np.testing.assert_allclose(points[1], [0.0, 0.0, 2.0], atol=1e-12)
    # the image's right edge at depth 3 m lies ~tan(30 deg) * 3 to the right
    assert points[2, 0] == pytest.approx(3.0 * (639.0 - 319.5) / cam.fx)
    back_u, back_v = cam.project(points)
    np.testing.assert_allclose(back_u, u)
    np.testing.assert_allclose(back_v, v)


def test_depth_image_to_points_drops_invalid_pixels():
    cam = kinect().scaled(0.25)
    depth = np.full((cam.height, cam.width), 2.0, dtype=np.float32)
    depth[0, :] = np.nan
    depth[1, :] = 0.0
    points, pixels = cam.depth_image_to_points(depth)
    assert len(points) == (cam.height - 2) * cam.width
    assert np.all(pixels[:, 0] >= 2)
    with pytest.raises(ValueError, match="depth image is"):
        cam.depth_image_to_points(np.zeros((10, 10)))


def test_scaled_camera_keeps_the_field_of_view():
    half = kinect().scaled(0.5)
    assert (half.width, half.height) == (320, 240)
    assert half.horizontal_fov == pytest.approx(math.radians(60.0))
    assert (half.cx, half.cy) == (159.5, 119.5)


def test_transforms_round_trip():
    for yaw in (-3.0, -0.5, 0.0, 1.2, 3.1):
        assert yaw_from_quaternion(*quaternion_from_yaw(yaw)) == pytest.approx(yaw)
    matrix = matrix_from_pose2d(1.0, -2.0, 0.7)
    assert pose2d_from_matrix(matrix) == pytest.approx((1.0, -2.0, 0.7))
    np.testing.assert_allclose(
        transform_points(matrix, [[1.0, 0.0, 0.5]]), [[1.0 + math.cos(0.7), -2.0 + math.sin(0.7), 0.5]]
    )
    assert normalize_angle(3 * math.pi) == pytest.approx(math.pi)


def boxed_room() -> OccupancyGrid:
    data = np.zeros((40, 60), np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    data[:, 30] = 100
    data[18:24, 30] = 0  # a door in the middle wall
    return OccupancyGrid(data, 0.05, -1.5, -1.0)


def test_grid_coordinates_round_trip():
    grid = boxed_room()
    row, col = grid.world_to_cell(0.012, 0.013)
    assert (row, col) == (20, 30)
    x, y = grid.cell_to_world(row, col)
    assert (x, y) == pytest.approx((0.025, 0.025))


def test_grid_with_rotated_origin():
    grid = OccupancyGrid(np.zeros((10, 20), np.int8), 0.1, 1.0, 2.0, math.pi / 2)
    row, col = grid.world_to_cell(0.95, 2.15)  # 0.15 m along the grid's x (world +y)
    assert (row, col) == (0, 1)
    assert grid.cell_to_world(0, 1) == pytest.approx((0.95, 2.15))


def test_free_clearance_and_room():
    grid = boxed_room()
    assert grid.is_free(-0.75, 0.0)
    assert not grid.is_free(0.0, -0.98)  # bottom wall
    assert not grid.is_free(10.0, 10.0)  # outside the map
    assert grid.clearance(-0.75, 0.0) == pytest.approx(0.75, abs=0.03)
    assert grid.has_room(-0.75, 0.0, 0.18)
    assert not grid.has_room(-1.38, 0.0, 0.18)
    np.testing.assert_array_equal(grid.is_free([-0.75, 10.0], [0.0, 0.0]), [True, False])


def test_segment_through_door_and_through_wall():
    grid = boxed_room()
    assert grid.segment_is_free(-0.5, 0.05, 0.5, 0.05)  # through the door
    assert not grid.segment_is_free(-0.5, -0.5, 0.5, -0.5)  # through the wall
    assert not grid.segment_is_free(-0.5, 0.05, 0.5, 0.05, radius=0.2)  # door narrower than the robot


def test_a_displaced_map_moves_its_walls_by_the_shift_and_the_turn():
    """The middle wall (x = 0.0-0.05 m), shifted 0.1 m east, stands at 0.1-0.15 m; turned 2 deg
    about the map's centre (y = 0), it leans west above the centre and east below it."""
    grid = boxed_room()
    shifted = displaced(grid, 0.1, 0.0, 0.0)
    assert shifted.is_free(0.025, -0.5) and not shifted.is_free(0.125, -0.5)
    assert shifted.is_free(0.125, 0.05)  # the door moved with it
    assert (shifted.data[:, :2] == -1).all(), "cells whose source lies outside the grid are unknown"
    turned = displaced(grid, 0.0, 0.0, math.radians(2.0))
    centre_x = grid.cell_to_world(0, 29.5)[0]
    top, bottom = turned.cell_to_world(36, 0)[1], turned.cell_to_world(3, 0)[1]
    wall_at = {y: [x for x in np.arange(-0.3, 0.3, 0.005) if not turned.is_free(x, y)] for y in (top, bottom)}
    lean = {y: np.mean(xs) - centre_x for y, xs in wall_at.items()}
    assert lean[top] == pytest.approx(-math.tan(math.radians(2.0)) * top, abs=0.015)
    assert lean[top] < -0.01 < 0.01 < lean[bottom]
    assert displaced(grid, 0.0, 0.0, 0.0).data.tolist() == grid.data.tolist()


def test_from_msg_rejects_wrong_size():
    class Info:
        width, height, resolution = 4, 3, 0.05

        class origin:  # noqa: N801 - mimics the message layout
            class position:  # noqa: N801
                x = y = 0.0

            class orientation:  # noqa: N801
                x = y = z = 0.0
                w = 1.0

    class Msg:
        info = Info
        data = [0] * 11

        class header:  # noqa: N801
            frame_id = "map"

    with pytest.raises(ValueError, match="11 cells"):
        OccupancyGrid.from_msg(Msg)
    Msg.data = [0] * 12
    assert OccupancyGrid.from_msg(Msg).data.shape == (3, 4)


def test_pose_messages_round_trip():
    from erazem_geometry.messages import pose2d_from_pose, pose_from_xyz_yaw

    pose = pose_from_xyz_yaw(1.5, -0.25, 0.35, 2.0)
    assert (pose.position.x, pose.position.y, pose.position.z) == (1.5, -0.25, 0.35)
    assert pose.orientation.z == pytest.approx(math.sin(1.0))
    assert pose2d_from_pose(pose) == pytest.approx((1.5, -0.25, 2.0))


def test_position_sd_is_the_larger_of_x_and_y_and_none_for_an_unusable_covariance():
    from erazem_geometry.messages import position_sd_from_covariance

    covariance = [0.0] * 36
    covariance[0], covariance[7], covariance[35] = 0.04, 0.09, 1.0
    assert position_sd_from_covariance(covariance) == pytest.approx(0.3)
    covariance[7] = float("nan")
    assert position_sd_from_covariance(covariance) is None
    assert position_sd_from_covariance([-1.0] * 36) is None
    assert position_sd_from_covariance([]) is None
