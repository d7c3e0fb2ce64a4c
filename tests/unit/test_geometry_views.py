"""The view-change gate: detector work only on frames whose view changed."""

import math

import numpy as np
import pytest

from erazem_geometry.camera import PinholeCamera
from erazem_geometry.transforms import matrix_from_pose2d
from erazem_geometry.views import ViewChangeGate, ViewGateConfig, image_shift_px, rotation_angle


def pose(x: float, yaw: float = 0.0) -> np.ndarray:
    return matrix_from_pose2d(x, 0.0, yaw)


def test_a_still_camera_passes_one_frame_per_max_period():
    gate = ViewChangeGate(ViewGateConfig(max_period=1.0))
    passed = [gate.admit(0.1 * i, pose(0.0)) for i in range(31)]  # 3 s at 10 Hz
    assert sum(passed) == 4 and passed[0] and passed[10] and passed[20] and passed[30]
    assert "4 of 31 frames processed" in gate.summary()


def test_driving_at_0_3_m_per_s_passes_about_every_other_frame():
    gate = ViewChangeGate(ViewGateConfig())
    passed = [gate.admit(0.1 * i, pose(0.03 * i)) for i in range(100)]
    assert 45 <= sum(passed) <= 55


def test_turning_on_the_spot_passes_every_frame():
    gate = ViewChangeGate(ViewGateConfig())
    assert all(gate.admit(0.1 * i, pose(0.0, 0.12 * i)) for i in range(30))  # 1.2 rad/s


def test_zero_thresholds_pass_every_frame_and_time_going_back_restarts():
    gate = ViewChangeGate(ViewGateConfig(0.0, 0.0, 0.0))
    assert all(gate.admit(0.1 * i, pose(0.0)) for i in range(10))
    gate = ViewChangeGate(ViewGateConfig())
    assert gate.admit(5.0, pose(0.0)) and not gate.admit(5.1, pose(0.0))
    assert gate.admit(0.2, pose(0.0)), "a restarted simulator's clock starts again"


def test_rotation_angle_and_bad_thresholds():
    assert rotation_angle(pose(0.0, 0.3), pose(1.0, -0.2)) == pytest.approx(0.5)
    assert rotation_angle(pose(0.0, math.pi - 0.1), pose(0.0, -math.pi + 0.1)) == pytest.approx(0.2)
    with pytest.raises(ValueError, match="non-negative"):
        ViewGateConfig(min_translation=-1.0)


# optical axes (x right, y down, z forward) in the base frame (x forward, z up)
BASE_FROM_OPTICAL = np.array(
    [[0.0, 0.0, 1.0, 0.0], [-1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
)


def optical_pose(x: float, y: float, yaw: float) -> np.ndarray:
    return matrix_from_pose2d(x, y, yaw) @ BASE_FROM_OPTICAL


def test_image_shift_is_the_turn_times_the_distance_across_the_image_and_zero_when_still():
    camera = PinholeCamera.from_fov(640, 480, math.radians(60.0))
    ring = np.array([1.5, 0.0, 0.0])  # straight ahead, 1.5 m away
    assert image_shift_px(camera, ring, optical_pose(0, 0, 0), optical_pose(0, 0, 0)) == pytest.approx(
        (0, 0, 1.5)
    )
    du, dv, depth = image_shift_px(
        camera, ring, optical_pose(0, 0, 0), optical_pose(0, 0, 0.05)
    )  # 0.5 rad/s, 0.1 s
    assert abs(du) * depth / camera.fx == pytest.approx(
        1.5 * math.tan(0.05), rel=0.02
    )  # 7.5 cm: more than the tube
    assert dv == pytest.approx(0.0, abs=1e-6)  # a turn moves it along the rows only
    du, dv, depth = image_shift_px(
        camera, ring, optical_pose(0, 0, 0), optical_pose(0, 0.01, 0)
    )  # 0.1 m/s, 0.1 s
    assert -du * depth / camera.fx == pytest.approx(0.01, rel=0.02)  # the camera went right: it goes left
    towards = image_shift_px(camera, ring, optical_pose(0, 0, 0), optical_pose(-0.03, 0, 0))
    assert towards[:2] == pytest.approx(
        (0.0, 0.0), abs=1e-9
    )  # driving straight at it: no shift at the centre


def test_image_shift_is_infinite_for_a_point_behind_the_camera():
    camera = PinholeCamera.from_fov(640, 480, math.radians(60.0))
    behind = np.array([-1.0, 0.0, 0.0])
    assert image_shift_px(camera, behind, optical_pose(0, 0, 0), optical_pose(0, 0, 0.01))[0] == math.inf
