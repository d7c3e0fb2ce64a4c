"""Ring detector on synthetic RGB-D frames: a torus above a white cube, seen by the Kinect model."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

from erazem_geometry.camera import PinholeCamera
from ring_detector.detector import RingParams, detect_rings

CAMERA = PinholeCamera.from_fov(640, 480, math.radians(60.0))
CAMERA_HEIGHT_M = 0.35
RING_MAJOR_M, RING_TUBE_M = 0.07, 0.015


def camera_pose(x: float = 0.0, y: float = 0.0, yaw: float = 0.0) -> np.ndarray:
    """Optical frame (z forward, x right, y down) of a level camera at (x, y, 0.35 m) facing `yaw`."""
    forward = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    right = np.array([math.sin(yaw), -math.cos(yaw), 0.0])
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2] = right, [0.0, 0.0, -1.0], forward
    pose[:3, 3] = [x, y, CAMERA_HEIGHT_M]
    return pose


def torus_points(centre, hole_axis_yaw: float, n_major: int = 900, n_tube: int = 160) -> np.ndarray:
    """Surface points of a ring whose hole looks along `hole_axis_yaw` (horizontal)."""
    phi, theta = np.meshgrid(
        np.linspace(0, 2 * math.pi, n_major, endpoint=False),
        np.linspace(0, 2 * math.pi, n_tube, endpoint=False),
    )
    radial = RING_MAJOR_M + RING_TUBE_M * np.cos(theta)
    axis = np.array([math.cos(hole_axis_yaw), math.sin(hole_axis_yaw), 0.0])
    side = np.array([-math.sin(hole_axis_yaw), math.cos(hole_axis_yaw), 0.0])
    up = np.array([0.0, 0.0, 1.0])
    points = (
        (RING_TUBE_M * np.sin(theta))[..., None] * axis
        + (radial * np.cos(phi))[..., None] * side
        + (radial * np.sin(phi))[..., None] * up
    )
    return points.reshape(-1, 3) + np.asarray(centre)


def box(centre_xy, size: float, height: float) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned box standing on the floor, as (min corner, max corner)."""
    low = np.array([centre_xy[0] - size / 2, centre_xy[1] - size / 2, 0.0])
    return low, low + np.array([size, size, height])


def render(objects, pose: np.ndarray, boxes=(), noise_m: float = 0.0, seed: int = 0):
    """Render coloured point sets (z-buffer) and boxes (ray casting): rgb uint8, depth float32 (NaN = empty)."""
    depth = np.full((CAMERA.height, CAMERA.width), np.inf, dtype=np.float32)
    rgb = np.zeros((CAMERA.height, CAMERA.width, 3), dtype=np.uint8)
    rows, cols = np.mgrid[0 : CAMERA.height, 0 : CAMERA.width]
    rays = CAMERA.pixel_to_ray(cols.ravel(), rows.ravel()) @ pose[:3, :3].T
    origin = pose[:3, 3]
    for (low, high), colour in boxes:
        with np.errstate(divide="ignore", invalid="ignore"):
            t0, t1 = (low - origin) / rays, (high - origin) / rays
        t_near = np.nanmax(np.minimum(t0, t1), axis=1)
        t_far = np.nanmin(np.maximum(t0, t1), axis=1)
        hit = (t_far >= t_near) & (t_near > 0)
        z = np.where(hit, t_near, np.inf).reshape(depth.shape).astype(np.float32)  # rays have z = 1
        nearer = z < depth
        depth[nearer], rgb[nearer] = z[nearer], colour
    inverse = np.linalg.inv(pose)
    for points, colour in objects:
        local = points @ inverse[:3, :3].T + inverse[:3, 3]
        local = local[local[:, 2] > 0.1]
        u, v = CAMERA.project(local)
        px_cols, px_rows = np.round(u).astype(int), np.round(v).astype(int)
        inside = (px_cols >= 0) & (px_cols < CAMERA.width) & (px_rows >= 0) & (px_rows < CAMERA.height)
        px_cols, px_rows, z = px_cols[inside], px_rows[inside], local[inside, 2].astype(np.float32)
        order = np.argsort(-z)  # far first, so that near points overwrite
        px_cols, px_rows, z = px_cols[order], px_rows[order], z[order]
        nearer = z < depth[px_rows, px_cols]
        depth[px_rows[nearer], px_cols[nearer]] = z[nearer]
        rgb[px_rows[nearer], px_cols[nearer]] = colour
    if noise_m > 0:
        depth += np.random.default_rng(seed).normal(0.0, noise_m, depth.shape).astype(np.float32)
    depth[~np.isfinite(depth)] = np.nan
    return rgb, depth


def ring_scene(distance: float, bearing_deg: float = 0.0, colour=(200, 30, 30), view_yaw_deg: float = 0.0):
    """A ring 0.795 m up (as in the worlds) above a white 0.6 m cube, `distance` in front of a camera at the origin."""
    bearing = math.radians(bearing_deg)
    centre = np.array([distance * math.cos(bearing), distance * math.sin(bearing), 0.795])
    hole_axis = math.pi + bearing + math.radians(view_yaw_deg)
    cube_offset = 0.25 * np.array([math.cos(hole_axis + math.pi), math.sin(hole_axis + math.pi)])
    cube = (box(centre[:2] + cube_offset, 0.6, 0.6), (235, 235, 235))
    return centre, [(torus_points(centre, hole_axis), colour)], [cube]


@pytest.mark.parametrize("distance", [1.3, 1.8, 2.4])
@pytest.mark.parametrize("view_yaw_deg", [0.0, 40.0])
def test_ring_is_found_and_localised_within_centimetres(distance, view_yaw_deg):
    centre, objects, boxes = ring_scene(distance, bearing_deg=8.0, view_yaw_deg=view_yaw_deg)
    pose = camera_pose()
    rgb, depth = render(objects, pose, boxes, noise_m=0.004)
    rings = detect_rings(rgb, depth, CAMERA, pose, RingParams())
    assert len(rings) == 1, f"expected one ring at {distance} m, got {len(rings)}"
    error = np.linalg.norm(rings[0].position_map - centre)
    assert error < 0.05, f"ring at {distance} m localised {error:.3f} m off"
    assert rings[0].mean_rgb[0] > 150 and rings[0].mean_rgb[1] < 80, (
        "white cube pixels leaked into the colour"
    )


def test_white_cube_alone_and_low_objects_are_not_rings():
    pose = camera_pose()
    rgb, depth = render([], pose, [(box((1.5, 0.0), 0.6, 0.6), (235, 235, 235))])
    assert detect_rings(rgb, depth, CAMERA, pose, RingParams()) == []
    low = np.array([1.2, 0.0, 0.2])  # a torus near the floor is not one of the floating rings
    rgb, depth = render([(torus_points(low, math.pi), (30, 30, 200))], pose)
    assert detect_rings(rgb, depth, CAMERA, pose, RingParams()) == []


def test_wrong_sized_hollow_is_rejected():
    pose = camera_pose()
    centre = np.array([1.5, 0.0, 0.795])
    big = torus_points(centre, math.pi) - centre
    rgb, depth = render([(big * 2.5 + centre, (30, 200, 30))], pose)
    assert detect_rings(rgb, depth, CAMERA, pose, RingParams()) == []


def test_white_ring_keeps_its_pixels():
    centre, objects, boxes = ring_scene(1.4, colour=(240, 240, 240))
    pose = camera_pose()
    rgb, depth = render(objects, pose, boxes)
    rings = detect_rings(rgb, depth, CAMERA, pose, RingParams())
    assert len(rings) == 1
    assert np.linalg.norm(rings[0].position_map - centre) < 0.06
    assert rings[0].mean_rgb.min() > 200


def test_bad_frames_raise_clear_errors_and_empty_frames_give_nothing():
    pose = camera_pose()
    rgb = np.zeros((480, 640, 3), np.uint8)
    with pytest.raises(ValueError, match="depth image"):
        detect_rings(rgb, np.zeros((10, 10), np.float32), CAMERA, pose, RingParams())
    with pytest.raises(ValueError, match="rgb image"):
        detect_rings(rgb[:, :, 0], np.zeros((480, 640), np.float32), CAMERA, pose, RingParams())
    assert detect_rings(rgb, np.full((480, 640), np.nan, np.float32), CAMERA, pose, RingParams()) == []


def test_params_reject_unknown_keys():
    with pytest.raises(ValueError, match="hole_size"):
        RingParams.from_dict({"hole_size": 3})
    assert RingParams.from_dict({"depth_slices_m": [1, 2]}).depth_slices_m == (1.0, 2.0)


def test_detection_is_fast_enough_for_ten_hertz():
    centre, objects, boxes = ring_scene(1.5)
    pose = camera_pose()
    rgb, depth = render(objects, pose, boxes, noise_m=0.004)
    detect_rings(rgb, depth, CAMERA, pose, RingParams())
    start = time.perf_counter()
    for _ in range(5):
        detect_rings(rgb, depth, CAMERA, pose, RingParams())
    per_frame = (time.perf_counter() - start) / 5
    assert per_frame < 0.08, f"ring detection took {per_frame * 1000:.1f} ms per frame"


def test_defaults_are_the_shipped_config():
    from pathlib import Path

    import yaml

    config = Path(__file__).resolve().parents[2] / "catkin_ws/src/ring_detector/config/ring_detector.yaml"
    assert RingParams.from_dict(yaml.safe_load(config.read_text())["detector"]) == RingParams()


def test_hollow_showing_a_wall_close_behind_is_found_by_a_nearer_depth_slice():
    """The hollow need not be empty: a white wall 0.5 m behind the ring, inside max_depth."""
    centre, objects, boxes = ring_scene(1.6)
    wall = ((2.1, -3.0, 0.0), (2.2, 3.0, 1.5))  # taller than the worlds' walls, so it fills the hollow
    pose = camera_pose()
    rgb, depth = render(objects, pose, [*boxes, (wall, (235, 235, 235))], noise_m=0.004)
    rings = detect_rings(rgb, depth, CAMERA, pose, RingParams())
    assert len(rings) == 1
    assert np.linalg.norm(rings[0].position_map - centre) < 0.05


@pytest.mark.parametrize(("wall_distance_m", "wall_height_m"), [(1.6, 0.62), (1.7, 0.64)])
def test_a_nearer_wall_top_across_a_farther_rings_hollow_is_no_ring(wall_distance_m, wall_height_m):
    """gen_1035: a wall 1.6 m away hides the lower part of a ring 2.5 m away. Its top edge and the
    ring's upper arc enclose the hollow, all nearer than what the hollow shows, and the wall's top
    had the most pixels: a false ring on the wall, 0.9 m before the true one."""
    centre, objects, boxes = ring_scene(2.5, colour=(30, 30, 200))
    low, high = [wall_distance_m - 0.05, -1.5, 0.0], [wall_distance_m + 0.05, 1.5, wall_height_m]
    wall = ((np.array(low), np.array(high)), (140, 140, 140))
    pose = camera_pose()
    rgb, depth = render(objects, pose, [*boxes, wall], noise_m=0.004)
    rings = detect_rings(rgb, depth, CAMERA, pose, RingParams())
    off = [round(float(np.linalg.norm(ring.position_map - centre)), 2) for ring in rings]
    assert all(d < 0.05 for d in off), f"rings {off} m from the true one: the wall's top was taken for one"
    without = detect_rings(rgb, depth, CAMERA, pose, RingParams(ring_depth_extent_m=math.inf))
    assert any(np.linalg.norm(ring.position_map - centre) > 0.5 for ring in without), (
        "the scene no longer shows the false ring the test is about"
    )


def skewed_scene(turn_rad: float):
    """A red ring before a white wall; the RGB image taken after the camera turned `turn_rad` more
    than for the depth image (RGB out of step with depth while turning)."""
    centre, objects, boxes = ring_scene(1.5)
    wall = ((np.array([2.3, -3.0, 0.0]), np.array([2.4, 3.0, 2.0])), (235, 235, 235))
    depth_pose = camera_pose()
    rgb, _ = render(objects, camera_pose(yaw=turn_rad), [*boxes, wall])
    _, depth = render(objects, depth_pose, [*boxes, wall], noise_m=0.002)
    return centre, rgb, depth, depth_pose


def test_colour_out_of_step_with_depth_is_read_where_rgb_shows_the_ring():
    centre, rgb, depth, pose = skewed_scene(0.05)  # 0.5 rad/s for 0.1 s: the ring 26 px off in RGB
    (unregistered,) = detect_rings(rgb, depth, CAMERA, pose, RingParams())
    assert unregistered.mean_rgb.min() > 180, "without registration the wall's white is read"
    earlier = camera_pose(yaw=-0.05)  # the camera's pose the skew (0.1 s) before
    (ring,) = detect_rings(rgb, depth, CAMERA, pose, RingParams(), earlier)
    assert np.linalg.norm(ring.position_map - centre) < 0.05, "position comes from depth alone"
    assert ring.colour_known and ring.mean_rgb[0] > 150 and ring.mean_rgb[1] < 80
    assert 20 <= abs(ring.colour_shift_px[0]) <= 32 and abs(ring.colour_shift_px[1]) <= 2


def test_a_still_camera_reads_the_colour_in_place_and_a_fast_one_leaves_it_unknown():
    centre, objects, boxes = ring_scene(1.5)
    pose = camera_pose()
    rgb, depth = render(objects, pose, boxes)
    (still,) = detect_rings(rgb, depth, CAMERA, pose, RingParams(), camera_pose())
    assert still.colour_known and still.colour_shift_px == (0, 0) and still.mean_rgb[0] > 150
    _, rgb, depth, pose = skewed_scene(0.1)
    (fast,) = detect_rings(rgb, depth, CAMERA, pose, RingParams(), camera_pose(yaw=-0.1))  # 55 px > 40
    assert not fast.colour_known


def test_holes_are_searched_only_in_the_rows_that_can_show_a_ring():
    """A level camera sees ring centres 0.6-1.05 m up only above its horizon: every ring of the
    band 0.6-3 m away that is in view lies inside the rows searched, the floor below is not."""
    from ring_detector.detector import ring_rows

    top, bottom = ring_rows(CAMERA, camera_pose(), RingParams())
    assert top == 0 and bottom < 0.5 * CAMERA.height
    for distance in (0.6, 1.0, 1.6, 3.0):
        for height in (0.6, 0.8, 1.05):
            for edge in (-0.085, 0.085):  # the ring's top and bottom
                _, v = CAMERA.project(np.array([[0.0, CAMERA_HEIGHT_M - height - edge, distance]]))
                if 0 <= v[0] < CAMERA.height:  # in view
                    assert top <= v[0] < bottom, f"a ring {height} m up {distance} m away (row {v[0]:.0f})"


@pytest.mark.parametrize("white_m, red_m", [(1.8, 2.7), (1.6, 2.8), (2.0, 2.9)])
def test_a_white_ring_before_a_red_one_is_not_read_red_while_the_camera_turns(white_m, red_m):
    """A white ring with a red one behind it on the same line (both 0.795 m up, so the far one
    shows just below the near one's rim); the RGB image out of step with depth by a 0.05 rad
    turn. Sliding the white ring's mask to where RGB is most non-white finds the red ring's
    arc: that is not its tube (gen_1023: a white ring trusted as red, the red ring behind it)."""
    white = np.array([white_m, 0.0, 0.795])
    objects = [
        (torus_points(white, math.pi), (240, 240, 240)),
        (torus_points([red_m, 0.0, 0.795], math.pi), (200, 30, 30)),
    ]
    wall = ((np.array([3.3, -3.0, 0.0]), np.array([3.4, 3.0, 2.0])), (235, 235, 235))
    rgb, _ = render(objects, camera_pose(yaw=0.05), [wall])
    pose = camera_pose()
    _, depth = render(objects, pose, [wall], noise_m=0.002)
    rings = detect_rings(rgb, depth, CAMERA, pose, RingParams(), camera_pose(yaw=-0.05))
    (ring,) = [r for r in rings if np.linalg.norm(r.position_map - white) < 0.05]
    assert not ring.colour_known or ring.mean_rgb.min() > 180, (ring.mean_rgb, ring.colour_shift_px)
