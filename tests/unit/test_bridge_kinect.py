"""The Kinect model: rendered depth is metric, pictures are upright, /scan and the cloud are right."""

import math

import cv2
import numpy as np
import pytest
import yaml

from erazem_geometry.camera import PinholeCamera
from erazem_world.loader import load_world
from pybullet_bridge.drive import Pose
from pybullet_bridge.kinect import (
    CLOUD_DTYPE,
    ScanConfig,
    cloud_array,
    depth_to_scan,
    planar_depth,
    scan_angles,
)
from pybullet_bridge.simulator import SimConfig, Simulator

CONFIG = yaml.safe_load(open("catkin_ws/src/pybullet_bridge/config/bridge.yaml"))["sim"]
CAMERA = PinholeCamera.from_fov(640, 480, math.radians(60.0))


def small_config(**kinect):
    values = {**CONFIG, "kinect": {**CONFIG["kinect"], "width": 320, "height": 240, **kinect}}
    return SimConfig.from_dict(values)


def test_planar_depth_inverts_the_zbuffer():
    near, far, z = 0.05, 12.0, np.array([0.5, 2.0, 7.5])
    zbuffer = (far / (far - near)) * (1.0 - near / z)
    assert planar_depth(zbuffer, near, far) == pytest.approx(z, rel=1e-5)


def test_scan_angles_increase_to_the_left():
    depth = np.full((480, 640), 3.0, dtype=np.float32)
    depth[:, :320] = 1.0  # image left half (robot's left) is near
    ranges = depth_to_scan(depth, CAMERA, ScanConfig())
    angle_min, angle_max, inc = scan_angles(CAMERA)
    assert angle_min == pytest.approx(-angle_max)
    assert angle_max == pytest.approx(math.radians(30.0), abs=math.radians(0.2))
    angles = angle_min + inc * np.arange(640)
    left = angles > 0.02
    right = angles < -0.02
    assert np.all(ranges[left] < 1.2) and np.all(ranges[right] > 2.9)
    at_20_deg = np.argmin(np.abs(angles - math.radians(20)))
    assert ranges[at_20_deg] == pytest.approx(1.0 / math.cos(math.radians(20)), abs=0.01)


def test_scan_no_return_is_inf_beyond_range_and_nan_too_close():
    depth = np.full((480, 640), 9.5, dtype=np.float32)
    depth[:, 600:] = 0.2
    ranges = depth_to_scan(depth, CAMERA, ScanConfig())
    assert np.isposinf(ranges[100])  # columns 0..39 (right-most ranges) are near: NaN
    assert np.isnan(ranges[5])


def test_scan_down_a_corridor_longer_than_range_is_inf_not_too_close():
    """gen_1001: the Kinect gives no depth both nearer than 0.45 m and beyond 8 m; looking down a
    9 m corridor the band was NaN, the planner marked an obstacle 0.45 m ahead and the robot
    backed itself into a corner for 700 s. The floor below the band tells the two apart."""
    depth = np.full((480, 640), np.nan, dtype=np.float32)
    rows = np.arange(480, dtype=np.float32)[:, None]
    fy = CAMERA.fy
    with np.errstate(divide="ignore"):
        floor = 0.35 * fy / (rows - CAMERA.cy)  # planar depth of the floor seen by each row
    in_range = (rows > CAMERA.cy) & (floor >= 0.45) & (floor <= 8.0)
    depth[:] = np.where(in_range, floor, np.nan)
    depth[:, 600:] = np.nan  # right of the image: a wall 0.3 m away hides band and floor alike
    ranges = depth_to_scan(depth, CAMERA, ScanConfig())
    assert np.isposinf(ranges[320])
    assert np.isnan(ranges[5])


def test_scan_of_noisy_depth_is_not_biased_short():
    """The Kinect's depth noise at 3 m is 1.4 cm: the band's median keeps the range true, where
    the nearest row (depthimage_to_laserscan) read 2.2 cm short and the localiser followed it."""
    from pybullet_bridge.kinect import KinectConfig, depth_noise_sigma

    rng = np.random.default_rng(0)
    sigma = float(depth_noise_sigma(np.array(3.0), KinectConfig()))
    depth = (3.0 + sigma * rng.standard_normal((480, 640))).astype(np.float32)
    depth[::7, ::5] = np.nan  # holes: a column's median is of what it has
    ranges = depth_to_scan(depth, CAMERA, ScanConfig())
    angles = scan_angles(CAMERA)[0] + scan_angles(CAMERA)[2] * np.arange(640)
    bias = float(np.mean(ranges * np.cos(angles) - 3.0))
    assert abs(bias) < 0.002, bias
    nearest = np.nanmin(depth[230:251], axis=0).mean() - 3.0
    assert nearest < -1.5 * sigma  # what the median avoids


def test_cloud_packs_rgb_like_pcl():
    depth = np.full((480, 640), np.nan, dtype=np.float32)
    depth[240, 320] = 2.0
    rgb = np.zeros((480, 640, 3), dtype=np.uint8)
    rgb[240, 320] = (10, 20, 30)
    cloud = cloud_array(depth, rgb, CAMERA, stride=1)
    assert cloud.dtype == CLOUD_DTYPE and len(cloud) == 1
    assert cloud["z"][0] == pytest.approx(2.0)
    assert cloud["rgb"][0:1].view(np.uint32)[0] == (10 << 16) | (20 << 8) | 30


def test_rendered_wall_depth_and_range_limits():
    world = load_world("tests/worlds/bridge_room.yaml")
    sim = Simulator(world, small_config(), noise=False, seed=1, start=Pose(0.0, 0.5, 0.0))
    try:
        frame = sim.render()
        camera = sim.kinect.camera
        centre = frame.depth[int(camera.cy), int(camera.cx)]
        assert centre == pytest.approx(1.95 - 0.10, abs=0.01)
        floor = frame.depth[-1, int(camera.cx)]
        assert floor == pytest.approx(0.35 / math.tan(camera.vertical_fov / 2.0), abs=0.02)
        assert frame.rgb.shape == (240, 320, 3) and frame.rgb.dtype == np.uint8
    finally:
        sim.close()


def test_depth_nearer_than_the_minimum_is_nan():
    world = load_world("tests/worlds/bridge_room.yaml")
    sim = Simulator(world, small_config(), noise=False, seed=1, start=Pose(1.6, -1.0, 0.0))
    try:
        frame = sim.render()
        centre = (int(sim.kinect.camera.cy), int(sim.kinect.camera.cx))
        assert frame.raw_depth[centre] == pytest.approx(0.25, abs=0.01)
        assert np.isnan(frame.depth[centre])
    finally:
        sim.close()


def test_depth_noise_grows_with_distance():
    world = load_world("tests/worlds/bridge_room.yaml")
    sim = Simulator(world, small_config(), noise=True, seed=1, start=Pose(-1.0, 0.0, 0.0))
    try:
        frame = sim.render()
        rows = slice(100, 140)
        error = (frame.depth - frame.raw_depth)[rows, 140:180]
        assert 0.004 < np.nanstd(error) < 0.02  # sigma at 2.85 m: 1.2e-3 + 1.9e-3 * 2.45^2 = 0.0126
    finally:
        sim.close()


def test_picture_is_upright_and_not_mirrored(tmp_path):
    picture = np.zeros((64, 64, 3), dtype=np.uint8)
    picture[:32, :32] = (255, 0, 0)  # top left red
    picture[:32, 32:] = (0, 0, 255)  # top right blue
    picture[32:] = (0, 255, 0)  # bottom green
    cv2.imwrite(str(tmp_path / "quad.png"), cv2.cvtColor(picture, cv2.COLOR_RGB2BGR))
    world_yaml = {
        "name": "picture",
        "robot": {"x": 0.0, "y": 0.0, "yaw": 0.0},
        "walls": [{"x": 1.05, "y": 0.0, "yaw": 1.5708, "length": 3.0, "thickness": 0.1, "height": 0.6}],
        "people": [
            {
                "id": "gargamel",
                "role": "gargamel",
                "face": {"image": "quad.png"},
                "pose": {"x": 0.99, "y": 0.0, "z": 0.35, "yaw": math.pi},
                "preferences": {"hair_colour": "dark", "hairstyle": "long"},
            }
        ],
    }
    (tmp_path / "picture.yaml").write_text(yaml.safe_dump(world_yaml))
    sim = Simulator(load_world(tmp_path / "picture.yaml"), small_config(), noise=False, seed=1)
    try:
        rgb = sim.render().rgb.astype(int)
        u, v = sim.kinect.camera.cx, sim.kinect.camera.cy  # picture centre at the optical centre
        offset = 12  # pixels: 0.25 m picture at 0.89 m spans about 77 px at 320x240
        top_left, top_right = rgb[int(v - offset), int(u - offset)], rgb[int(v - offset), int(u + offset)]
        bottom = rgb[int(v + offset), int(u)]
        assert top_left[0] > 150 and top_left[2] < 80, top_left
        assert top_right[2] > 150 and top_right[0] < 80, top_right
        assert bottom[1] > 150 and bottom[0] < 80, bottom
    finally:
        sim.close()


def test_a_still_scene_reuses_the_render_with_fresh_noise_and_any_motion_renders_again():
    world = load_world("tests/worlds/bridge_room.yaml")
    sim = Simulator(world, small_config(), noise=True, seed=1, start=Pose(0.0, 0.5, 0.0))
    try:
        first = sim.render()
        for _ in range(12):
            sim.step()  # time passes, nothing moves
        second = sim.render()
        assert (sim.kinect.renders, sim.kinect.reused) == (1, 1)
        assert np.array_equal(first.rgb, second.rgb) and np.array_equal(first.raw_depth, second.raw_depth)
        valid = np.isfinite(first.depth) & np.isfinite(second.depth)
        assert valid.sum() > 1000 and not np.allclose(first.depth[valid], second.depth[valid]), "fresh noise"
        sim.command_velocity(0.0, 0.5)
        for _ in range(12):
            sim.step()
        sim.render()
        assert sim.kinect.renders == 2, "the robot turned: a new render"
        sim.command_velocity(0.0, 0.0)
        for _ in range(120):
            sim.step()
        sim.render()
        sim.render()
        before = sim.kinect.renders
        assert sim.kinect.reused == 2, "standing still again: reused"
        sim.command_arm(
            ["arm_joint_1", "arm_joint_2", "arm_joint_3", "arm_joint_4"], [([0.0, 0.5, 0.0, 0.0], 0.5)]
        )
        for _ in range(12):
            sim.step()
        sim.render()
        assert sim.kinect.renders == before + 1, "the arm moved: a new render"
    finally:
        sim.close()
