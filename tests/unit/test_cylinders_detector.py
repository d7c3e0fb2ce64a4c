"""Cylinder detector on synthetic clouds: a vertical cylinder with floor, walls and cubes, ray cast
through the Kinect model and converted to points the way /camera/depth/points holds them."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from cylinder_detector.detector import (
    CylinderParams,
    approach_point,
    cloud_arrays,
    detect_cylinders,
    off_walls,
    shape_of_fit,
)
from erazem_geometry.camera import PinholeCamera
from erazem_geometry.grid import OCCUPIED, OccupancyGrid
from erazem_geometry.transforms import transform_points

CAMERA = PinholeCamera.from_fov(640, 480, math.radians(60.0))
RED, WHITE, GREY = (200, 30, 30), (235, 235, 235), (128, 128, 128)


def camera_pose(x: float = 0.0, y: float = 0.0, yaw: float = 0.0) -> np.ndarray:
    forward = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    right = np.array([math.sin(yaw), -math.cos(yaw), 0.0])
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2] = right, [0.0, 0.0, -1.0], forward
    pose[:3, 3] = [x, y, 0.35]
    return pose


def ray_cast(pose, cylinders=(), boxes=(), floor=True, stride: int = 2):
    """Nearest hits of pixel rays: (points in map N x 3, rgb N x 3) for cylinders, boxes and the floor."""
    rows, cols = np.mgrid[0 : CAMERA.height : stride, 0 : CAMERA.width : stride]
    rays = CAMERA.pixel_to_ray(cols.ravel(), rows.ravel()) @ pose[:3, :3].T
    origin = pose[:3, 3]
    best = np.full(len(rays), np.inf)
    colour = np.zeros((len(rays), 3), np.uint8)
    if floor:
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(rays[:, 2] < 0, -origin[2] / rays[:, 2], np.inf)
        best, colour[np.isfinite(t)] = t, GREY
    for (cx, cy, radius, height), rgb in cylinders:
        ox, oy = origin[0] - cx, origin[1] - cy
        a = rays[:, 0] ** 2 + rays[:, 1] ** 2
        b = 2 * (ox * rays[:, 0] + oy * rays[:, 1])
        c = ox**2 + oy**2 - radius**2
        disc = b**2 - 4 * a * c
        with np.errstate(invalid="ignore"):
            t = (-b - np.sqrt(disc)) / (2 * a)
        z = origin[2] + t * rays[:, 2]
        hit = (disc >= 0) & (t > 0) & (z >= 0) & (z <= height) & (t < best)
        best[hit], colour[hit] = t[hit], rgb
    for (low, high), rgb in boxes:
        with np.errstate(divide="ignore", invalid="ignore"):
            t0, t1 = (np.asarray(low) - origin) / rays, (np.asarray(high) - origin) / rays
        near = np.nanmax(np.minimum(t0, t1), axis=1)
        far = np.nanmin(np.maximum(t0, t1), axis=1)
        hit = (far >= near) & (near > 0) & (near < best)
        best[hit], colour[hit] = near[hit], rgb
    keep = np.isfinite(best) & (best > 0.45) & (best < 8.0)  # rays have z = 1: t is the planar depth
    return origin + rays[keep] * best[keep, None], colour[keep]


def wall(x0, y0, x1, y1, thickness=0.1, height=0.6):
    low = (min(x0, x1) - thickness / 2, min(y0, y1) - thickness / 2, 0.0)
    high = (max(x0, x1) + thickness / 2, max(y0, y1) + thickness / 2, height)
    return (low, high), WHITE


def noisy(points, sigma, seed=0):
    return points + np.random.default_rng(seed).normal(0.0, sigma, points.shape)


@pytest.mark.parametrize("distance", [1.0, 1.8, 2.5])
def test_cylinder_beside_walls_is_found_within_centimetres(distance):
    centre = np.array([distance, 0.3])
    scene = dict(
        cylinders=[((centre[0], centre[1], 0.12, 0.45), RED)],
        boxes=[wall(distance + 0.8, -2.0, distance + 0.8, 2.0), wall(0.0, 1.2, 4.0, 1.2)],
    )
    pose = camera_pose(yaw=0.1)
    points, rgb = ray_cast(pose, **scene)
    cylinders = detect_cylinders(noisy(points, 0.004), rgb, pose[:3, 3], CylinderParams())
    assert len(cylinders) == 1, f"{len(cylinders)} cylinders at {distance} m"
    found = cylinders[0]
    assert np.linalg.norm(found.centre[:2] - centre) < 0.03
    assert abs(found.radius_m - 0.12) < 0.03
    assert found.mean_rgb[0] > 150 and found.mean_rgb[1] < 80


def test_walls_corners_and_cubes_alone_give_no_cylinder():
    pose = camera_pose(yaw=0.3)
    scene = dict(
        boxes=[
            wall(2.5, -2.0, 2.5, 2.0),
            wall(0.0, 1.5, 2.5, 1.5),
            (((1.4, -0.6, 0.0), (2.0, 0.0, 0.6)), WHITE),
        ]
    )
    points, rgb = ray_cast(pose, **scene)
    assert detect_cylinders(noisy(points, 0.004), rgb, pose[:3, 3], CylinderParams()) == []


def test_far_cylinder_is_dropped():
    pose = camera_pose()
    points, rgb = ray_cast(pose, cylinders=[((4.0, 0.0, 0.12, 0.45), RED)])
    assert detect_cylinders(points, rgb, pose[:3, 3], CylinderParams(max_distance_m=3.0)) == []


def test_bad_clouds_are_rejected_or_empty():
    params = CylinderParams()
    viewpoint = np.zeros(3)
    assert detect_cylinders(np.zeros((0, 3)), np.zeros((0, 3)), viewpoint, params) == []
    nan = np.full((1000, 3), np.nan)
    assert detect_cylinders(nan, np.zeros((1000, 3)), viewpoint, params) == []
    # more than max_points is thinned, not refused (test_bad_input.py finds a well in a huge cloud)
    huge = np.zeros((params.max_points + 1, 3))
    assert detect_cylinders(huge, huge, viewpoint, params) == []
    with pytest.raises(ValueError, match="N x 3"):
        detect_cylinders(np.zeros((10, 2)), np.zeros((10, 3)), viewpoint, params)


def test_cloud_bytes_round_trip_with_packed_rgb():
    points = np.array([[1.0, 2.0, 3.0], [np.nan, 0.0, 0.0], [4.0, 5.0, 6.0]], np.float32)
    packed = np.array([(10 << 16) | (20 << 8) | 30, 0, (200 << 16) | (100 << 8) | 50], np.uint32)
    record = np.zeros(3, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "<u4")])
    record["x"], record["y"], record["z"], record["rgb"] = points[:, 0], points[:, 1], points[:, 2], packed
    fields = [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("rgb", 12, 7)]
    xyz, rgb = cloud_arrays(record.tobytes(), fields, 16, 3)
    np.testing.assert_allclose(xyz, points[[0, 2]])
    np.testing.assert_array_equal(rgb, [[10, 20, 30], [200, 100, 50]])
    with pytest.raises(ValueError, match="'z'"):
        cloud_arrays(record.tobytes(), fields[:2], 16, 3)
    with pytest.raises(ValueError, match="bytes"):
        cloud_arrays(record.tobytes()[:20], fields, 16, 3)


def test_params_reject_unknown_keys():
    with pytest.raises(ValueError, match="radius"):
        CylinderParams.from_dict({"radius": 0.1})


def test_cloud_in_optical_frame_transforms_like_the_node_does():
    pose = camera_pose(x=1.0, y=-1.0, yaw=math.pi / 2)
    points, rgb = ray_cast(pose, cylinders=[((1.0, 0.6, 0.12, 0.45), RED)])
    optical = transform_points(np.linalg.inv(pose), points)
    found = detect_cylinders(transform_points(pose, optical), rgb, pose[:3, 3], CylinderParams())
    assert len(found) == 1 and np.linalg.norm(found[0].centre[:2] - [1.0, 0.6]) < 0.03


def test_per_cloud_time_is_reasonable():
    pose = camera_pose()
    points, rgb = ray_cast(
        pose, cylinders=[((1.8, 0.3, 0.12, 0.45), RED)], boxes=[wall(2.6, -2, 2.6, 2)], stride=1
    )
    points = noisy(points, 0.004)
    start = time.perf_counter()
    detect_cylinders(points, rgb, pose[:3, 3], CylinderParams())
    elapsed = time.perf_counter() - start
    assert elapsed < 0.6, f"one cloud took {elapsed * 1000:.0f} ms"


def test_a_well_behind_another_is_found_too():
    pose = camera_pose()
    scene = [((1.2, 0.1, 0.12, 0.45), RED), ((2.2, -0.3, 0.12, 0.45), (25, 40, 200))]
    points, rgb = ray_cast(pose, cylinders=scene)
    found = detect_cylinders(noisy(points, 0.004), rgb, pose[:3, 3], CylinderParams())
    centres = sorted(tuple(np.round(c.centre[:2], 2)) for c in found)
    assert len(found) == 2, centres
    assert np.linalg.norm(np.array(centres[0]) - [1.2, 0.1]) < 0.03
    assert np.linalg.norm(np.array(centres[1]) - [2.2, -0.3]) < 0.03


def room_grid() -> OccupancyGrid:
    """6 x 6 m room (origin (-3, -3), 0.05 m cells) with 0.1 m walls."""
    data = np.zeros((120, 120), dtype=np.int8)
    data[:2, :] = data[-2:, :] = data[:, :2] = data[:, -2:] = OCCUPIED
    return OccupancyGrid(data, 0.05, -3.0, -3.0)


def test_points_on_map_walls_are_dropped_and_approach_points_have_room():
    grid = room_grid()
    points = np.array([[-2.92, 0.0, 0.3], [-2.7, 0.0, 0.3], [0.0, 0.0, 0.3], [5.0, 5.0, 0.3]])
    np.testing.assert_array_equal(off_walls(points, grid, 0.08), [False, True, True, True])
    x, y = approach_point(grid, (0.0, 0.0), (2.0, 0.0), 0.6, 0.22, 0.5)
    assert (x, y) == pytest.approx((0.6, 0.0))
    x, y = approach_point(grid, (-2.45, 0.0), (-2.8, -0.5), 0.6, 0.22, 0.5)  # seen along the wall
    assert grid.has_room(x, y, 0.22) and math.hypot(x + 2.45, y) > 0.12 + 0.18
    assert approach_point(grid, (0.0, 0.0), (0.0, 0.0), 0.6, 0.22, 0.5) is None
    # another well right on the line to the robot: the point turns about the centre
    theta = np.linspace(0, 2 * np.pi, 100)
    other_well = np.stack([0.65 + 0.12 * np.cos(theta), 0.12 * np.sin(theta)], axis=1)
    x, y = approach_point(grid, (0.0, 0.0), (2.0, 0.0), 0.6, 0.22, 0.5, obstacle_xy=other_well)
    assert math.hypot(x - 0.65, y) >= 0.12 + 0.22 and math.hypot(x, y) == pytest.approx(0.6)


def test_a_well_seen_before_keeps_the_approach_point_off_it_though_it_is_not_in_this_cloud():
    from cylinder_detector.detector import WellsSeen

    grid = room_grid()
    seen = WellsSeen()
    for centre in [(0.0, 0.0), (0.02, 0.0), (0.65, 0.0), (0.66, 0.01), (1.5, 1.5)]:
        seen.add(centre)
    others = seen.others((0.0, 0.0))
    np.testing.assert_allclose(others, [[0.655, 0.005]])  # the odd fit at (1.5, 1.5) was seen once
    x, y = approach_point(grid, (0.0, 0.0), (2.0, 0.0), 0.6, 0.22, 0.5, other_wells=others, well_radius=0.12)
    assert math.hypot(x - 0.655, y - 0.005) >= 0.12 + 0.22 and math.hypot(x, y) == pytest.approx(0.6)
    assert approach_point(grid, (0.0, 0.0), (2.0, 0.0), 0.6, 0.22, 0.5) == pytest.approx((0.6, 0.0))


def test_defaults_are_the_shipped_config():
    from pathlib import Path

    import yaml

    config = (
        Path(__file__).resolve().parents[2] / "catkin_ws/src/cylinder_detector/config/cylinder_detector.yaml"
    )
    assert CylinderParams.from_dict(yaml.safe_load(config.read_text())["detector"]) == CylinderParams()


def fitted_circle(xy: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares circle through 2-D points (centre, radius), as a RANSAC refit would give."""
    design = np.column_stack([2 * xy[:, 0], 2 * xy[:, 1], np.ones(len(xy))])
    (cx, cy, c), *_ = np.linalg.lstsq(design, (xy**2).sum(axis=1), rcond=None)
    return np.array([cx, cy]), float(math.sqrt(c + cx**2 + cy**2))


def as_inliers(xy: np.ndarray, seed: int = 0) -> np.ndarray:
    """Voxel-like inliers: the 2-D outline repeated over a 0.3 m height, with 3 mm noise."""
    column = np.concatenate([np.column_stack([xy, np.full(len(xy), z)]) for z in np.arange(0.05, 0.35, 0.02)])
    return noisy(column, 0.003, seed)


def test_the_visible_side_of_a_well_passes_the_shape_test():
    angles = np.linspace(-1.3, 1.3, 14)  # 150 deg of a 0.12 m well facing the viewer on +x
    inliers = as_inliers(0.12 * np.column_stack([np.cos(angles), np.sin(angles)]))
    shape = shape_of_fit(inliers, np.zeros(2), 0.12, (1.5, 0.0))
    assert shape.arc_deg > 120
    assert shape.rejection(CylinderParams()) is None


def test_a_sliver_of_a_cube_face_is_no_well():
    strip = np.column_stack([np.zeros(4), np.linspace(-0.03, 0.03, 4)])  # 6 cm of a face at x = 0
    inliers = as_inliers(strip)
    shape = shape_of_fit(inliers, np.array([-0.15, 0.0]), 0.15, (1.0, 0.0))
    assert shape.arc_deg < 28
    assert "sliver" in shape.rejection(CylinderParams())


def test_a_wide_flat_face_is_no_well():
    face = np.column_stack([np.zeros(8), np.linspace(-0.07, 0.07, 8)])  # 14 cm of a flat face
    inliers = as_inliers(face)
    centre, radius = np.array([-0.17, 0.0]), 0.17
    shape = shape_of_fit(inliers, centre, radius, (1.0, 0.0))
    assert shape.arc_deg >= 28
    assert "flat face" in shape.rejection(CylinderParams())


def test_two_faces_of_a_cube_at_an_edge_are_no_well():
    along = np.linspace(0.0, 0.15, 8)[1:]
    corner = np.concatenate(
        [[[0.0, 0.0]], np.column_stack([along, np.zeros(7)]), np.column_stack([np.zeros(7), along])]
    )
    inliers = as_inliers(corner)
    centre, radius = fitted_circle(inliers[:, :2])
    shape = shape_of_fit(inliers, centre, radius, (-1.0, -1.0))
    assert shape.arc_deg >= 60 and shape.line_rms_m > shape.circle_rms_m
    assert "two planes" in shape.rejection(CylinderParams())
