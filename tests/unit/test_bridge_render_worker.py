"""Kinect renders in worker processes: the same frames as in the simulator's own client, clear errors."""

import math

import numpy as np
import pytest
import yaml

from erazem_world.loader import load_world
from pybullet_bridge.drive import Pose
from pybullet_bridge.kinect import band_projection
from pybullet_bridge.render_worker import RenderPool, RenderWorkerError, row_bands
from pybullet_bridge.simulator import SimConfig, Simulator

CONFIG = yaml.safe_load(open("catkin_ws/src/pybullet_bridge/config/bridge.yaml"))["sim"]
ARM_JOINTS = ["arm_joint_1", "arm_joint_2", "arm_joint_3", "arm_joint_4"]


def small_config():
    values = {**CONFIG, "kinect": {**CONFIG["kinect"], "width": 320, "height": 240}}
    return SimConfig.from_dict(values)


def local_and_pooled(noise: bool) -> tuple[Simulator, Simulator]:
    """Two simulators of the same room and seed: one renders itself, one in two workers."""
    world, start = load_world("tests/worlds/bridge_room.yaml"), Pose(0.0, 0.5, 0.0)
    local = Simulator(world, small_config(), noise=noise, seed=1, start=start)
    return local, Simulator(world, small_config(), noise=noise, seed=1, start=start, render_processes=2)


def drive_both(sims, linear: float, angular: float, arm_goal: list | None = None) -> None:
    """The same command to each simulator, then 0.1 s of sim time."""
    for sim in sims:
        sim.command_velocity(linear, angular)
        if arm_goal is not None:
            sim.command_arm(ARM_JOINTS, [(arm_goal, 0.3)])
        for _ in range(12):
            sim.step()


def test_row_bands_cover_the_image_once():
    assert row_bands(480, 2) == [(0, 240), (240, 480)]
    bands = row_bands(481, 3)
    assert bands[0][0] == 0 and bands[-1][1] == 481
    assert all(a[1] == b[0] for a, b in zip(bands, bands[1:]))
    with pytest.raises(ValueError, match="cannot split"):
        row_bands(480, 0)


def test_band_projection_renders_the_rows_of_the_full_frame():
    world = load_world("tests/worlds/bridge_room.yaml")
    sim = Simulator(world, small_config(), noise=False, seed=1, start=Pose(0.0, 0.5, 0.3))
    try:
        pose, kinect = sim.optical_pose(), sim.kinect
        full_rgb, full_depth = kinect.render_scene(pose)
        middle = kinect.config.height // 2 - 1  # TinyRenderer's full frame has its own colours on this row
        for rows in [(0, 120), (120, 240), (50, 170)]:
            rgb, depth = kinect.render_scene(pose, rows)
            assert rgb.shape == (rows[1] - rows[0], 320, 3)
            keep = np.arange(rows[0], rows[1]) != middle
            differ = (rgb[keep] != full_rgb[rows[0] : rows[1]][keep]).any(axis=-1).sum()
            assert differ <= 10, f"rows {rows}: {differ} pixels differ (triangle edges may round apart)"
            assert np.allclose(depth, full_depth[rows[0] : rows[1]], atol=1e-4), rows
        with pytest.raises(ValueError, match="not a band"):
            band_projection(kinect.projection, 240, (100, 100))
    finally:
        sim.close()


def test_frames_from_two_workers_match_the_simulators_own_renders_while_driving_and_moving_the_arm():
    local, pooled = local_and_pooled(noise=True)
    try:
        middle = 119
        for step in range(8):
            drive_both((local, pooled), 0.2, 0.6, [0.3, 0.6, -0.4, 0.2] if step == 3 else None)
            a = local.render()
            pooled.start_render()
            b = pooled.finish_render()
            rows = np.arange(240) != middle
            differ = (a.rgb[rows] != b.rgb[rows]).any(axis=-1).sum()
            assert differ <= 20, f"frame {step}: {differ} pixels differ (triangle edges may round apart)"
            assert np.allclose(a.raw_depth, b.raw_depth, atol=1e-4), f"frame {step}"
            same_noise = np.isfinite(a.depth) & np.isfinite(b.depth)
            assert np.allclose(a.depth[same_noise], b.depth[same_noise], atol=1e-4), "same noise draws"
        assert pooled.kinect.renders == local.kinect.renders == 8
        assert "render workers: 8 renders" in pooled.render_stats()
    finally:
        local.close()
        pooled.close()


def test_a_dead_worker_is_a_clear_error_not_a_hang():
    world = load_world("tests/worlds/bridge_room.yaml")
    pool = RenderPool(world, small_config(), processes=1)
    try:
        pool._workers[0].process.kill()
        pool._workers[0].process.wait()
        with pytest.raises(
            RenderWorkerError, match=r"rows \(0, 240\).*died|rows \(0, 240\).*no render reply"
        ):
            pool.request(np.eye(4), {})
            pool.result(timeout_s=5.0)
    finally:
        pool.close()


def test_the_simulator_renders_itself_when_a_worker_dies_and_says_why():
    local, pooled = local_and_pooled(noise=False)
    try:
        pooled._worker._workers[1].process.kill()
        pooled._worker._workers[1].process.wait()
        frame = pooled.render()
        assert len(pooled.render_errors) == 1 and "died" in pooled.render_errors[0]
        assert "rows (120, 240)" in pooled.render_errors[0]
        assert np.array_equal(frame.rgb, local.render().rgb), "rendered in its own client instead"
        drive_both((local, pooled), 0.2, 0.5)
        assert np.array_equal(pooled.render().rgb, local.render().rgb)
        assert len(pooled.render_errors) == 1
    finally:
        local.close()
        pooled.close()


def test_a_bad_request_is_reported_and_the_worker_renders_the_next_one():
    world = load_world("tests/worlds/bridge_room.yaml")
    pool = RenderPool(world, small_config(), processes=1)
    try:
        pool.request(np.eye(4), {("ring", 999): np.eye(4)})
        with pytest.raises(RenderWorkerError, match="failed to render"):
            pool.result()
        pose = np.eye(4)
        pose[:3, :3] = [[0, 0, 1], [-1, 0, 0], [0, -1, 0]]  # optical frame looking along map x
        pose[:3, 3] = [0.0, 0.5, 0.34]
        pool.request(pose, {})
        rgb, depth = pool.result()
        assert rgb.shape == (240, 320, 3) and depth.shape == (240, 320)
        assert np.isfinite(depth).all() and math.isfinite(float(depth.min()))
    finally:
        pool.close()
