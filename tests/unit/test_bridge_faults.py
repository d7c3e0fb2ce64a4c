"""Fault switches of the simulator: validated, scale the calibrated noise, drop frames reproducibly."""

import numpy as np
import pytest
import yaml

from pybullet_bridge.drive import WheelOdometry
from pybullet_bridge.faults import FaultConfig, FrameDropper
from pybullet_bridge.simulator import SimConfig
from support import REPO_ROOT

CALIBRATED = SimConfig.from_dict(
    yaml.safe_load((REPO_ROOT / "catkin_ws/src/pybullet_bridge/config/bridge.yaml").read_text())["sim"]
)


def test_defaults_change_nothing():
    assert not FaultConfig().active and FaultConfig().describe() == "no faults"
    assert FaultConfig().applied_to(CALIBRATED) == CALIBRATED


def test_scales_multiply_the_depth_sigma_and_the_wheel_errors():
    config = FaultConfig(depth_noise_scale=3.0, odometry_drift_scale=3.0).applied_to(CALIBRATED)
    assert config.kinect.noise_base_m == pytest.approx(3.0 * CALIBRATED.kinect.noise_base_m)
    assert config.kinect.noise_quadratic == pytest.approx(3.0 * CALIBRATED.kinect.noise_quadratic)
    assert config.odometry_noise.left_scale_error == pytest.approx(
        3.0 * CALIBRATED.odometry_noise.left_scale_error
    )
    assert config.odometry_noise.slip_sigma_per_sqrt_m == pytest.approx(
        3.0 * CALIBRATED.odometry_noise.slip_sigma_per_sqrt_m
    )
    assert config.kinect.width == CALIBRATED.kinect.width and config.drive == CALIBRATED.drive


def test_tripled_drift_triples_the_odometry_error_of_a_drive():
    def error_after_straight_metres(config: SimConfig, metres: float = 5.0) -> float:
        odometry = WheelOdometry(config.drive.wheel_separation_m, config.odometry_noise, seed=4)
        for _ in range(int(metres / 0.01)):
            odometry.update(0.01, 0.0, 0.02)
        return float(np.hypot(odometry.pose.x - metres, odometry.pose.y))

    calibrated = error_after_straight_metres(CALIBRATED)
    tripled = error_after_straight_metres(FaultConfig(odometry_drift_scale=3.0).applied_to(CALIBRATED))
    assert calibrated > 0.001
    assert 2.0 < tripled / calibrated < 4.0, (calibrated, tripled)


@pytest.mark.parametrize("probability", [0.1, 0.3])
def test_frames_are_dropped_at_the_asked_rate_and_reproducibly(probability):
    first, again = FrameDropper(probability, seed=3), FrameDropper(probability, seed=3)
    lost = [first.drop() for _ in range(4000)]
    assert lost == [again.drop() for _ in range(4000)]
    assert abs(np.mean(lost) - probability) < 0.03
    assert first.summary() == f"{sum(lost)} of 4000 Kinect frames dropped"
    assert not any(FrameDropper(0.0, seed=3).drop() for _ in range(100))


@pytest.mark.parametrize(
    "fault, message",
    [
        ({"depth_noise_scale": -1.0}, "depth_noise_scale must be a finite number >= 0"),
        ({"odometry_drift_scale": float("nan")}, "odometry_drift_scale must be a finite number >= 0"),
        ({"frame_drop_probability": 1.5}, r"frame_drop_probability must lie in \[0, 1\]"),
    ],
)
def test_bad_fault_values_are_refused_naming_the_switch(fault, message):
    with pytest.raises(ValueError, match=message):
        FaultConfig(**fault)


def test_the_log_line_names_what_is_switched_on():
    line = FaultConfig(depth_noise_scale=2.0, frame_drop_probability=0.3, odometry_drift_scale=3.0).describe()
    assert line == "faults: depth noise x2, 30 % of Kinect frames dropped, odometry drift x3"
