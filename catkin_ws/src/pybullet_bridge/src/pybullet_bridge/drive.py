"""The robot base: a differential drive with limits, collisions and wheel odometry.

The base is a disc; collisions are solved exactly against the world's wall
footprints and cylinders (the same `World` the renderer draws), so the robot
stops at contact and never passes through anything. Wheel odometry integrates
encoder increments that, with noise on, carry a per-wheel scale error and
random slip: the drift a real TurtleBot shows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from erazem_geometry.transforms import normalize_angle
from erazem_world.world import Wall, World


@dataclass(frozen=True)
class DriveConfig:
    """Base geometry and limits (config/bridge.yaml documents each)."""

    radius_m: float = 0.18
    wheel_separation_m: float = 0.23
    max_linear_mps: float = 0.5
    max_angular_rps: float = 2.0
    max_linear_accel: float = 1.0
    max_angular_accel: float = 4.0
    cmd_timeout_s: float = 0.5
    contact_tolerance_m: float = 0.002


@dataclass(frozen=True)
class OdometryNoise:
    """Encoder errors: fixed wheel scale errors and random slip per metre travelled."""

    left_scale_error: float = 0.003
    right_scale_error: float = -0.002
    slip_sigma_per_sqrt_m: float = 0.002


@dataclass
class Pose:
    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0


class CollisionWorld:
    """Distance queries of a disc against wall footprints and cylinders."""

    def __init__(self, world: World):
        self.walls = list(world.walls)
        self.cylinders = list(world.cylinders)
        self.cubes: list[Wall] = []  # dropped mid-run by a fault test (world_changes.py)

    def obstacle_hit(self, x: float, y: float, radius: float) -> str | None:
        """Name of the first obstacle the disc overlaps ('wall:3', 'cylinder:red', 'cube:1'), else None."""
        for i, wall in enumerate(self.walls):
            if wall.distance_to(x, y) < radius:
                return f"wall:{i}"
        for i, cube in enumerate(self.cubes):
            if cube.distance_to(x, y) < radius:
                return f"cube:{i + 1}"
        for cylinder in self.cylinders:
            if math.hypot(x - cylinder.x, y - cylinder.y) < radius + cylinder.radius:
                return f"cylinder:{cylinder.colour}"
        return None

    def clearance(self, x: float, y: float, except_cylinder: int | None = None) -> float:
        """Distance from a point to the nearest obstacle surface (leaving one cylinder out if asked)."""
        walls = [wall.distance_to(x, y) for wall in self.walls + self.cubes]
        cylinders = [
            math.hypot(x - c.x, y - c.y) - c.radius
            for i, c in enumerate(self.cylinders)
            if i != except_cylinder
        ]
        return min(walls + cylinders) if walls or cylinders else math.inf


def _approach(current: float, target: float, max_step: float) -> float:
    return current + float(np.clip(target - current, -max_step, max_step))


class DiffDriveBase:
    """Integrates velocity commands into the true pose, stopping at obstacles."""

    def __init__(self, config: DriveConfig, collisions: CollisionWorld, start: Pose):
        self.config = config
        self.collisions = collisions
        self.pose = Pose(start.x, start.y, start.yaw)
        self.linear = 0.0
        self.angular = 0.0
        self._cmd = (0.0, 0.0)
        self._cmd_time = -math.inf
        self.touching: str | None = None

    def teleport(self, pose: Pose) -> None:
        """Put the base at `pose`, standing still; the wheels (odometry) do not notice."""
        self.pose = Pose(pose.x, pose.y, pose.yaw)
        self.linear = self.angular = 0.0
        self._cmd = (0.0, 0.0)

    def command(self, linear: float, angular: float, now: float) -> None:
        """A /cmd_vel: clipped to the limits; it holds for cmd_timeout_s."""
        cfg = self.config
        self._cmd = (
            float(np.clip(linear, -cfg.max_linear_mps, cfg.max_linear_mps)),
            float(np.clip(angular, -cfg.max_angular_rps, cfg.max_angular_rps)),
        )
        self._cmd_time = now

    def step(self, dt: float, now: float) -> tuple[float, float]:
        """Advance by dt; returns the true (distance, rotation) moved in this step."""
        cfg = self.config
        target = self._cmd if now - self._cmd_time <= cfg.cmd_timeout_s else (0.0, 0.0)
        self.linear = _approach(self.linear, target[0], cfg.max_linear_accel * dt)
        self.angular = _approach(self.angular, target[1], cfg.max_angular_accel * dt)
        rotation = self.angular * dt
        heading = self.pose.yaw + rotation / 2.0
        distance = self.linear * dt
        dx, dy = distance * math.cos(heading), distance * math.sin(heading)
        hit = self.collisions.obstacle_hit(self.pose.x + dx, self.pose.y + dy, cfg.radius_m)
        if hit is not None:
            fraction = self._free_fraction(dx, dy)
            dx, dy, distance = dx * fraction, dy * fraction, distance * fraction
            self.linear = 0.0
        self.touching = hit or self.collisions.obstacle_hit(
            self.pose.x, self.pose.y, cfg.radius_m + cfg.contact_tolerance_m
        )
        self.pose.x += dx
        self.pose.y += dy
        self.pose.yaw = float(normalize_angle(self.pose.yaw + rotation))
        return distance, rotation

    def _free_fraction(self, dx: float, dy: float) -> float:
        """Largest fraction of the step (bisection, ~0.1 mm) that keeps the disc free."""
        low, high = 0.0, 1.0
        for _ in range(12):
            mid = (low + high) / 2.0
            if self.collisions.obstacle_hit(
                self.pose.x + mid * dx, self.pose.y + mid * dy, self.config.radius_m
            ):
                high = mid
            else:
                low = mid
        return low


class WheelOdometry:
    """Dead reckoning from wheel encoder increments (frame odom = start pose)."""

    def __init__(self, wheel_separation_m: float, noise: OdometryNoise | None, seed: int):
        self.separation = wheel_separation_m
        self.noise = noise
        self.rng = np.random.default_rng(seed)
        self.pose = Pose()
        self.linear = 0.0
        self.angular = 0.0

    def update(self, distance: float, rotation: float, dt: float) -> None:
        """Feed the true motion of one step; the encoders measure it (with errors if noisy)."""
        left = distance - rotation * self.separation / 2.0
        right = distance + rotation * self.separation / 2.0
        if self.noise is not None:
            n = self.noise
            slip = n.slip_sigma_per_sqrt_m * self.rng.standard_normal(2)
            left = left * (1.0 + n.left_scale_error) + slip[0] * math.sqrt(abs(left))
            right = right * (1.0 + n.right_scale_error) + slip[1] * math.sqrt(abs(right))
        d = (left + right) / 2.0
        theta = (right - left) / self.separation
        heading = self.pose.yaw + theta / 2.0
        self.pose.x += d * math.cos(heading)
        self.pose.y += d * math.sin(heading)
        self.pose.yaw = float(normalize_angle(self.pose.yaw + theta))
        if dt > 0:
            self.linear, self.angular = d / dt, theta / dt
