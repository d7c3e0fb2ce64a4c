"""The simulated base: limits, time-out, collisions without penetration, wheel odometry."""

import math

import pytest

from erazem_world.loader import load_world
from pybullet_bridge.drive import (
    CollisionWorld,
    DiffDriveBase,
    DriveConfig,
    OdometryNoise,
    Pose,
    WheelOdometry,
)

WORLD = load_world("tests/worlds/bridge_room.yaml")
DT = 1.0 / 120.0


def drive(base, odom, linear, angular, seconds, start_time=0.0):
    now = start_time
    for _ in range(int(round(seconds / DT))):
        now += DT
        base.command(linear, angular, now)
        distance, rotation = base.step(DT, now)
        odom.update(distance, rotation, DT)
    return now


def make(start=None, noise=None):
    start = start or Pose(0.0, 0.0, 0.0)
    config = DriveConfig()
    return DiffDriveBase(config, CollisionWorld(WORLD), start), WheelOdometry(
        config.wheel_separation_m, noise, 3
    )


def test_velocity_and_acceleration_limits():
    base, odom = make()
    base.command(2.0, 5.0, 0.0)
    base.step(DT, DT)
    assert base.linear == pytest.approx(DriveConfig().max_linear_accel * DT)
    drive(base, odom, 2.0, 5.0, 2.0)
    assert base.linear == pytest.approx(0.5)
    assert base.angular == pytest.approx(2.0)


def test_straight_drive_distance_and_exact_odometry_without_noise():
    base, odom = make(Pose(-1.0, 0.0, 0.0))
    now = drive(base, odom, 0.3, 0.0, 3.0)
    for _ in range(120):
        now += DT
        odom.update(*base.step(DT, now), DT)
    accel = DriveConfig().max_linear_accel
    ramp = 0.3**2 / (2.0 * accel)
    expected = 0.3 * 3.0 - ramp + 0.3 * DriveConfig().cmd_timeout_s + ramp
    assert base.linear == 0.0
    assert base.pose.x + 1.0 == pytest.approx(expected, abs=0.01)
    assert odom.pose.x == pytest.approx(base.pose.x + 1.0, abs=1e-6)
    assert odom.pose.y == pytest.approx(0.0, abs=1e-9)


def test_command_times_out():
    base, odom = make()
    base.command(0.3, 0.0, 0.0)
    now = 0.0
    for _ in range(240):
        now += DT
        base.step(DT, now)
    assert base.linear == 0.0
    assert base.pose.x < 0.3 * 0.5 + 0.05


def test_wall_stops_the_base_without_penetration():
    base, odom = make(Pose(1.0, 0.0, 0.0))
    drive(base, odom, 0.5, 0.0, 4.0)
    wall_face_x = 2.0 - 0.05
    assert base.pose.x <= wall_face_x - DriveConfig().radius_m + 1e-6
    assert base.pose.x == pytest.approx(wall_face_x - DriveConfig().radius_m, abs=0.005)
    assert base.touching == "wall:0"
    assert base.linear == 0.0


def test_cylinder_blocks_the_base():
    base, odom = make(Pose(1.35, -0.5, -math.pi / 2.0))
    drive(base, odom, 0.4, 0.0, 4.0)
    gap = math.hypot(base.pose.x - 1.35, base.pose.y + 1.55) - 0.12 - DriveConfig().radius_m
    assert -1e-6 <= gap < 0.005
    assert base.touching == "cylinder:green"


def test_odometry_drifts_with_noise():
    base, odom = make(Pose(-1.5, -1.5, 0.0), OdometryNoise())
    drive(base, odom, 0.4, 0.0, 6.0)
    drive(base, odom, 0.0, 1.0, 3.0, 6.0)
    truth_travel = base.pose.x + 1.5
    assert truth_travel > 2.0
    error = math.hypot(odom.pose.x - truth_travel, odom.pose.y)
    assert 0.001 < error < 0.1
    assert abs(odom.pose.yaw - base.pose.yaw) > 1e-3
