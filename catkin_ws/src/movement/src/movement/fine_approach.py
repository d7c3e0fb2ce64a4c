"""Fine movement (docs/movement.md): a straight Twist drive to a pose the planner cannot reach.

The planner keeps the robot off walls and wells; the toss-a-coin and
pick-up-the-ring points lie closer than that. From the localiser's pose the
controller turns towards the goal, drives to it, stops within a distance
threshold and turns to the goal's orientation. Unlike the student robot it
gives up with a reason instead of turning on the spot for ever: an overall
time-out and a no-progress check; and it refuses a drive whose straight line,
swept by the robot's disc, touches a known wall (static map) or a known well
(wells are not on the static map). Short corrections near the goal are driven
backwards when that needs less turning, so the robot never swings round beside
an obstacle to move a few centimetres.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

from erazem_geometry.grid import OccupancyGrid

TURN_TO_GOAL = "turn_to_goal"
DRIVE = "drive"
TURN_TO_ORIENTATION = "turn_to_orientation"
DONE = "done"


@dataclass(frozen=True)
class FineApproachConfig:
    """Thresholds and gains (config/movement.yaml documents each)."""

    position_tolerance_m: float = 0.01
    yaw_tolerance_rad: float = math.radians(2.0)
    max_linear_mps: float = 0.15
    min_linear_mps: float = 0.03
    max_angular_rps: float = 0.8
    min_angular_rps: float = 0.12
    linear_gain: float = 1.0
    angular_gain: float = 2.0
    drive_heading_tolerance_rad: float = math.radians(20.0)  # turn on the spot above this
    reverse_distance_m: float = 0.5  # goals this close behind are reached backwards (a step back)
    timeout_s: float = 40.0
    no_progress_window_s: float = 3.0
    min_progress_m: float = 0.01
    min_progress_rad: float = math.radians(2.0)
    robot_radius_m: float = 0.18
    well_radius_m: float = 0.12
    map_margin_m: float = 0.025  # extra room from static-map walls along the line (half a map cell)


@dataclass(frozen=True)
class Command:
    """One control step: the Twist to send and, when finished, how it ended."""

    linear: float
    angular: float
    finished: bool = False
    success: bool = False
    reason: str = ""


def _angle(a: float) -> float:
    return math.remainder(a, math.tau)


def point_segment_distance(px: float, py: float, x0: float, y0: float, x1: float, y1: float) -> float:
    """Distance from point p to the segment (x0, y0)-(x1, y1)."""
    dx, dy = x1 - x0, y1 - y0
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0.0 else max(0.0, min(1.0, ((px - x0) * dx + (py - y0) * dy) / length2))
    return math.hypot(px - (x0 + t * dx), py - (y0 + t * dy))


def line_blocked_reason(
    grid: OccupancyGrid | None,
    wells: Iterable[tuple[float, float]],
    start: tuple[float, float],
    goal: tuple[float, float],
    config: FineApproachConfig,
) -> str | None:
    """Why the robot's disc cannot sweep the straight line start -> goal, or None when it can."""
    (x0, y0), (x1, y1) = start, goal
    radius = config.robot_radius_m + config.map_margin_m
    if grid is not None and not grid.segment_is_free(x0, y0, x1, y1, radius):
        return (
            f"the straight line ({x0:.2f}, {y0:.2f}) -> ({x1:.2f}, {y1:.2f}) touches a wall of the static map"
        )
    for wx, wy in wells:
        gap = point_segment_distance(wx, wy, x0, y0, x1, y1) - config.well_radius_m - config.robot_radius_m
        if gap < 0.0:
            return (
                f"the straight line ({x0:.2f}, {y0:.2f}) -> ({x1:.2f}, {y1:.2f}) passes "
                f"{-gap:.2f} m too close to the well at ({wx:.2f}, {wy:.2f})"
            )
    return None


class FineApproach:
    """Step-by-step controller: call `step(pose, now)` at a steady rate until `finished`."""

    def __init__(self, goal: tuple[float, float, float], config: FineApproachConfig, now: float):
        self.goal = goal
        self.config = config
        self.started = now
        self.phase = TURN_TO_GOAL
        self._best = math.inf
        self._best_time = now

    # ---- progress bookkeeping ---------------------------------------------
    def _error(self, pose: tuple[float, float, float]) -> float:
        """The quantity the current phase drives to zero (m while driving, rad while turning)."""
        x, y, yaw = pose
        gx, gy, gyaw = self.goal
        distance = math.hypot(gx - x, gy - y)
        if self.phase == TURN_TO_ORIENTATION:
            return abs(_angle(gyaw - yaw))
        if self.phase == TURN_TO_GOAL:
            return abs(self._heading_error(pose, distance))
        return distance

    def _set_phase(self, phase: str, now: float) -> None:
        if phase != self.phase:
            self.phase = phase
            self._best, self._best_time = math.inf, now

    def _heading_error(self, pose: tuple[float, float, float], distance: float) -> float:
        """Turn needed to face along the drive (backwards for a short drive to a goal behind)."""
        x, y, yaw = pose
        bearing = math.atan2(self.goal[1] - y, self.goal[0] - x)
        error = _angle(bearing - yaw)
        if distance <= self.config.reverse_distance_m and abs(error) > math.pi / 2:
            error = _angle(error + math.pi)
        return error

    def _stalled(self, pose: tuple[float, float, float], now: float) -> bool:
        error = self._error(pose)
        step = self.config.min_progress_rad if self.phase != DRIVE else self.config.min_progress_m
        if error < self._best - step or self._best == math.inf:
            self._best, self._best_time = error, now
            return False
        return now - self._best_time > self.config.no_progress_window_s

    # ---- control -----------------------------------------------------------
    def _turn(self, error: float) -> float:
        c = self.config
        rate = max(c.min_angular_rps, min(c.max_angular_rps, c.angular_gain * abs(error)))
        return math.copysign(rate, error)

    def step(self, pose: tuple[float, float, float], now: float) -> Command:
        """The Twist for this pose; `finished` with success or a reason at the end."""
        c = self.config
        x, y, yaw = pose
        gx, gy, gyaw = self.goal
        distance = math.hypot(gx - x, gy - y)
        if now - self.started > c.timeout_s:
            return self._end(False, f"timed out after {c.timeout_s:.0f} s, {distance:.3f} m from the goal")
        if not math.isfinite(distance + yaw):  # a bad pose: stand still until a good one (or the time-out)
            return Command(0.0, 0.0)
        if self.phase in (TURN_TO_GOAL, DRIVE) and distance <= c.position_tolerance_m:
            self._set_phase(TURN_TO_ORIENTATION, now)
        if self.phase == TURN_TO_ORIENTATION and distance > 2.5 * c.position_tolerance_m:
            self._set_phase(TURN_TO_GOAL, now)  # pushed off (or drifted) while turning
        if self.phase == TURN_TO_ORIENTATION:
            error = _angle(gyaw - yaw)
            if abs(error) <= c.yaw_tolerance_rad:
                return self._end(True, f"reached: {distance:.3f} m, {math.degrees(abs(error)):.1f} deg off")
            if self._stalled(pose, now):
                return self._end(False, self._stall_reason(distance, error))
            return Command(0.0, self._turn(error))
        heading = self._heading_error(pose, distance)
        if self.phase == DRIVE and abs(heading) > 2.0 * c.drive_heading_tolerance_rad:
            self._set_phase(TURN_TO_GOAL, now)
        if self.phase == TURN_TO_GOAL and abs(heading) <= 0.5 * c.drive_heading_tolerance_rad:
            self._set_phase(DRIVE, now)
        if self._stalled(pose, now):
            return self._end(False, self._stall_reason(distance, heading))
        if self.phase == TURN_TO_GOAL:
            return Command(0.0, self._turn(heading))
        bearing = math.atan2(gy - y, gx - x)
        forward = math.cos(_angle(bearing - yaw))  # < 0 when the goal is behind
        speed = max(c.min_linear_mps, min(c.max_linear_mps, c.linear_gain * distance))
        speed *= max(0.0, math.cos(heading))
        return Command(math.copysign(speed, forward), c.angular_gain * heading)

    def _stall_reason(self, distance: float, error: float) -> str:
        return (
            f"no progress for {self.config.no_progress_window_s:.0f} s while {self.phase.replace('_', ' ')} "
            f"({distance:.3f} m, {math.degrees(abs(error)):.1f} deg from the goal)"
        )

    def _end(self, success: bool, reason: str) -> Command:
        self.phase = DONE
        return Command(0.0, 0.0, finished=True, success=success, reason=reason)
