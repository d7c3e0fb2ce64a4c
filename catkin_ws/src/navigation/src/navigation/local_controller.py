"""Path following: pure pursuit at TurtleBot speeds, with a forward collision check.

The carrot is the first path point lookahead metres beyond the point closest
to the robot. Far off heading, the robot turns in place; otherwise it drives
the pure-pursuit arc (w = 2 v sin(alpha) / L), slowing near the goal. Each
command is simulated forward over collision_horizon seconds on the costmap's
obstacle distances; a command that would bring the disc closer to an obstacle
than it may come is cut to half, a quarter, then to turning in place, and the
step is reported as blocked, unless an arc to a nearer carrot (half, a quarter of the
lookahead), which hugs the path instead of cutting its bends, is safe: the plan runs through
free cells, and in a passage barely wider than the robot the full-lookahead arc cuts the
inner corner into inscribed space. Once at the goal position (latched) it turns to the goal yaw;
the latch holds while the path's end stays within latch_release_distance of where it was.
A pose or goal yaw that is not finite (a broken transform) stops the robot: state `invalid`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from erazem_geometry.transforms import normalize_angle
from navigation.costmap import Costmap


@dataclass(frozen=True)
class ControllerConfig:
    """Controller parameters (config/planner.yaml documents each)."""

    max_linear: float = 0.3
    max_angular: float = 1.2
    min_angular: float = 0.3
    min_linear: float = 0.05
    lookahead: float = 0.35
    rotate_in_place_angle: float = 0.7
    angular_gain: float = 2.0
    goal_slowdown_radius: float = 0.5
    xy_goal_tolerance: float = 0.08
    yaw_goal_tolerance: float = 0.1
    latch_release_distance: float = 0.15
    collision_horizon: float = 1.0
    collision_step: float = 0.1
    hug_lookahead_fractions: tuple[float, ...] = (1.0, 0.5, 0.25)

    def __post_init__(self) -> None:
        if self.max_linear <= 0.0 or self.max_angular <= 0.0 or self.lookahead <= 0.0:
            raise ValueError("max_linear, max_angular and lookahead must be positive")


@dataclass
class Command:
    linear: float
    angular: float
    state: str  # following | turning | rotating_to_goal | arrived | blocked | invalid


class LocalController:
    """Turns (pose, path, goal yaw, costmap) into a velocity command."""

    def __init__(self, config: ControllerConfig):
        self.config = config
        self.reached_goal_xy: tuple[float, float] | None = None  # the path end whose position was reached

    def reset(self) -> None:
        """A new goal: forget that the last goal's position was reached."""
        self.reached_goal_xy = None

    def compute(
        self, pose: tuple[float, float, float], path: np.ndarray, goal_yaw: float | None, costmap: Costmap
    ) -> Command:
        cfg = self.config
        x, y, yaw = pose
        if not all(math.isfinite(v) for v in pose) or (goal_yaw is not None and not math.isfinite(goal_yaw)):
            return Command(0.0, 0.0, "invalid")  # never a NaN /cmd_vel; the navigator's timeouts decide
        goal = path[-1]
        dist_goal = math.hypot(goal[0] - x, goal[1] - y)
        if (
            self.reached_goal_xy is not None
            and math.dist(self.reached_goal_xy, goal[:2]) > cfg.latch_release_distance
        ):
            # the plan's end moved (a goal snapped off a newly seen obstacle): drive to where it is now
            self.reached_goal_xy = None
        if dist_goal <= cfg.xy_goal_tolerance or self.reached_goal_xy is not None:
            # latched, like move_base's latch_xy_goal_tolerance: turning on the spot must not
            # send the robot after a goal a few centimetres off when the estimate jitters
            if self.reached_goal_xy is None:
                self.reached_goal_xy = (float(goal[0]), float(goal[1]))
            if goal_yaw is None:
                return Command(0.0, 0.0, "arrived")
            error = float(normalize_angle(goal_yaw - yaw))
            if abs(error) <= cfg.yaw_goal_tolerance:
                return Command(0.0, 0.0, "arrived")
            return Command(0.0, self._turn(error), "rotating_to_goal")
        alpha = self._bearing(pose, self.carrot(path, x, y))
        if abs(alpha) > cfg.rotate_in_place_angle:
            return Command(0.0, self._turn(alpha), "turning")
        for fraction in cfg.hug_lookahead_fractions:
            carrot = self.carrot(path, x, y, cfg.lookahead * fraction)
            bearing = self._bearing(pose, carrot)
            if abs(bearing) > cfg.rotate_in_place_angle:
                continue  # a nearer carrot is only followed by driving: turning to it would dither
            linear = cfg.max_linear * math.cos(bearing)
            if dist_goal < cfg.goal_slowdown_radius:
                linear *= max(dist_goal / cfg.goal_slowdown_radius, 0.0)
            linear = max(linear, cfg.min_linear)
            reach = max(math.hypot(carrot[0] - x, carrot[1] - y), 1e-6)
            angular = float(
                np.clip(2.0 * linear * math.sin(bearing) / reach, -cfg.max_angular, cfg.max_angular)
            )
            for scale in (1.0, 0.5, 0.25):
                if self.trajectory_is_safe(pose, linear * scale, angular * scale, costmap):
                    return Command(linear * scale, angular * scale, "following")
        return Command(0.0, self._turn(alpha) if abs(alpha) > cfg.yaw_goal_tolerance else 0.0, "blocked")

    @staticmethod
    def _bearing(pose: tuple[float, float, float], point: np.ndarray) -> float:
        """Angle from the robot's heading to `point` (rad, left positive)."""
        return float(normalize_angle(math.atan2(point[1] - pose[1], point[0] - pose[0]) - pose[2]))

    def _turn(self, error: float) -> float:
        cfg = self.config
        w = cfg.angular_gain * error
        w = math.copysign(max(abs(w), cfg.min_angular), w)
        return float(np.clip(w, -cfg.max_angular, cfg.max_angular))

    def carrot(self, path: np.ndarray, x: float, y: float, lookahead: float | None = None) -> np.ndarray:
        """The pursuit point: `lookahead` (default the configured one) metres along the path past its
        point nearest the robot."""
        lookahead = self.config.lookahead if lookahead is None else lookahead
        d = np.hypot(path[:, 0] - x, path[:, 1] - y)
        nearest = int(np.argmin(d))
        beyond = np.nonzero(d[nearest:] >= lookahead)[0]
        return path[nearest + beyond[0]] if len(beyond) else path[-1]

    def trajectory_is_safe(self, pose, linear: float, angular: float, costmap: Costmap) -> bool:
        """Whether (linear, angular) held for the horizon keeps the disc clear.

        The disc must stay at the inscribed radius from obstacles. A robot that
        already stands closer may only move so that it ends no closer than it is
        (away or along, never creeping in by small steps).
        """
        cfg = self.config
        steps = max(int(round(cfg.collision_horizon / cfg.collision_step)), 1)
        t = np.arange(1, steps + 1) * cfg.collision_step
        x0, y0, yaw0 = pose
        if abs(angular) < 1e-6:
            xs = x0 + linear * t * math.cos(yaw0)
            ys = y0 + linear * t * math.sin(yaw0)
        else:
            r = linear / angular
            yaws = yaw0 + angular * t
            xs = x0 + r * (np.sin(yaws) - math.sin(yaw0))
            ys = y0 - r * (np.cos(yaws) - math.cos(yaw0))
        clearance = costmap.clearance_at(xs, ys)
        inscribed = costmap.config.inscribed_radius
        if np.all(clearance >= inscribed):
            return True
        now = float(costmap.clearance_at(np.array([x0]), np.array([y0]))[0])
        if now >= inscribed:
            return False
        return bool(clearance[-1] >= now and np.all(clearance >= now - 0.5 * costmap.resolution))
