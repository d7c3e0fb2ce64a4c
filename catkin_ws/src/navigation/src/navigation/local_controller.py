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
inner corner into inscribed space. The robot drives only toward what its camera has seen: when
the path point view_lookahead ahead was in none of the recent views (within view_half_angle of the
heading and beyond view_blind_range, from the poses of the last view_memory_distance), it looks, turning
on the spot until that point is within view_resume_angle, then follows the arc; not where it stands
less than view_min_clearance from an obstacle (by a wall end in a door, the arc back to the path
from the look's heading ran into the wall end's inscribed space: 'blocked'). Wells are not on the
map and the camera sees nothing nearer than 0.45 m nor wider than 30 deg off its axis, so a well
beside a bend that the arc keeps out of view is met blind (gen_8); what a look saw stays in the live
layer. Once at the goal position (latched) it turns to the goal yaw;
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
    view_lookahead: float = 0.7
    view_half_angle: float = 0.45
    view_resume_angle: float = 0.2
    view_blind_range: float = 0.45
    view_memory_distance: float = 1.0
    view_min_clearance: float = 0.35

    def __post_init__(self) -> None:
        if self.max_linear <= 0.0 or self.max_angular <= 0.0 or self.lookahead <= 0.0:
            raise ValueError("max_linear, max_angular and lookahead must be positive")
        if not 0.0 <= self.view_resume_angle <= self.view_half_angle:
            raise ValueError(
                f"view_resume_angle ({self.view_resume_angle}) must lie in [0, view_half_angle "
                f"({self.view_half_angle})]"
            )


@dataclass
class Command:
    linear: float
    angular: float
    state: str  # following | turning | turning_to_view | rotating_to_goal | arrived | blocked | invalid


class LocalController:
    """Turns (pose, path, goal yaw, costmap) into a velocity command."""

    def __init__(self, config: ControllerConfig):
        self.config = config
        self.reached_goal_xy: tuple[float, float] | None = None  # the path end whose position was reached
        self.turning_to_view = False  # looking: turning until the path ahead is in view
        self.recent_views: list[tuple[float, float, float]] = []  # poses of the last view_memory_distance

    def reset(self) -> None:
        """A new goal: forget that the last goal's position was reached (what was seen stays)."""
        self.reached_goal_xy = None
        self.turning_to_view = False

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
        self._remember_view(pose)
        ahead = self.carrot(path, x, y, cfg.view_lookahead)
        view = self._bearing(pose, ahead)
        roomy = float(costmap.clearance_at(np.array([x]), np.array([y]))[0]) >= cfg.view_min_clearance
        self.turning_to_view = roomy and self._should_look(alpha, view, ahead, (x, y))
        if self.turning_to_view:
            return Command(0.0, self._turn(view), "turning_to_view")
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

    def _remember_view(self, pose: tuple[float, float, float]) -> None:
        """Keep `pose` and the earlier poses within view_memory_distance of it."""
        memory = self.config.view_memory_distance
        self.recent_views = [v for v in self.recent_views[-200:] if math.dist(v[:2], pose[:2]) <= memory]
        self.recent_views.append(pose)

    def _was_seen(self, point: np.ndarray) -> bool:
        """Whether `point` was in one of the recent views: beyond the blind range, within
        view_half_angle of the heading."""
        cfg = self.config
        return any(
            math.dist(view[:2], point[:2]) >= cfg.view_blind_range
            and abs(self._bearing(view, point)) <= cfg.view_half_angle
            for view in self.recent_views
        )

    def _should_look(
        self, alpha: float, view: float, ahead: np.ndarray, position: tuple[float, float]
    ) -> bool:
        """Whether the robot at `position` turns (on) toward the path point `ahead`, at bearing
        `view`, the carrot at `alpha`.

        A look starts when `ahead` was not seen and could be (it lies beyond the blind range: the
        path's end near the goal cannot) and goes on to view_resume_angle; it stops where the
        path bends back (an S-bend) and turning on would put the carrot past view_half_angle the
        other way (the carrot's turn would undo it).
        """
        cfg = self.config
        if self.turning_to_view:
            wanted = abs(view) > cfg.view_resume_angle
        else:
            wanted = not self._was_seen(ahead) and math.dist(position, ahead[:2]) >= cfg.view_blind_range
        against_carrot = alpha * view < 0.0 and abs(alpha) >= cfg.view_half_angle
        return wanted and not against_carrot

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
