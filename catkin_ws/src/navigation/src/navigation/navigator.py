"""move_base's logic without ROS: plan, follow, replan, recover, succeed or abort.

`set_goal` plans at once: a goal the static map rules out (inside a wall, off
the map, walled off) is aborted there with its reason. Then `step(pose, now)`
gives a velocity command each control cycle, replans every 1 / planner_frequency
seconds, and watches progress: no progress_distance of approach (along the
plan, `distance_to_go`) within progress_timeout (or a plan that fails, or a blocked controller) starts the
next recovery behaviour; when the recoveries are spent, the goal is aborted.
A goal with no way that keeps the live layer's extra padding is planned and
followed keeping from live obstacles only the walls' room (Costmap.without_live_padding).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from navigation.costmap import Costmap
from navigation.global_planner import GlobalPlanner, Plan, PlanningError
from navigation.local_controller import LocalController
from navigation.recovery import RecoverySequence

ACTIVE, SUCCEEDED, ABORTED = "active", "succeeded", "aborted"


@dataclass(frozen=True)
class NavigatorConfig:
    """Supervisor parameters (config/planner.yaml documents each)."""

    planner_frequency: float = 1.0
    progress_timeout: float = 10.0
    progress_distance: float = 0.1
    blocked_timeout: float = 3.0
    squeeze_past_live: bool = True

    def __post_init__(self) -> None:
        if self.planner_frequency <= 0.0 or self.progress_timeout <= 0.0 or self.blocked_timeout <= 0.0:
            raise ValueError("planner_frequency, progress_timeout and blocked_timeout must be positive")


@dataclass
class Step:
    linear: float
    angular: float
    status: str  # active | succeeded | aborted
    message: str = ""


class Navigator:
    """One goal at a time; see the module docstring."""

    def __init__(
        self,
        config: NavigatorConfig,
        costmap: Costmap,
        planner: GlobalPlanner,
        controller: LocalController,
        recoveries: RecoverySequence,
    ):
        self.config = config
        self.costmap = costmap
        self.planner = planner
        self.controller = controller
        self.recoveries = recoveries
        self.goal: tuple[float, float, float] | None = None
        self.plan: Plan | None = None
        self.notes: list[str] = []
        self._last_plan_time = -math.inf
        self._best_distance = math.inf
        self._progress_time = 0.0
        self._blocked_since: float | None = None
        self._recovering = False
        self._squeezing = False  # the plan keeps only the walls' room from live obstacles

    def set_costmap(self, costmap: Costmap) -> None:
        self.costmap = costmap
        self.recoveries.set_costmap(costmap)

    def set_goal(
        self, goal: tuple[float, float, float], pose: tuple[float, float, float], now: float
    ) -> Step:
        """Accept a goal and plan to it; an ABORTED step says why it was refused."""
        self.goal = goal
        self.plan = None
        self.notes = []
        self.recoveries.reset()
        self.controller.reset()
        self._recovering = False
        self._squeezing = False
        self._blocked_since = None
        self._best_distance = math.inf
        self._progress_time = now
        if not all(math.isfinite(v) for v in goal):
            return self._abort(f"goal {goal} is not finite")
        try:
            self._replan(pose, now)
        except PlanningError as error:
            if error.static:
                return self._abort(error.reason)
            self.notes.append(f"first plan failed ({error.reason}); recovering")
            self._start_recovery(pose)
        return Step(0.0, 0.0, ACTIVE, self.notes[-1] if self.notes else "")

    def cancel(self) -> None:
        self.goal = None
        self.plan = None
        self._recovering = False

    def _abort(self, reason: str) -> Step:
        self.goal = None
        self.plan = None
        self._recovering = False
        return Step(0.0, 0.0, ABORTED, reason)

    def _replan(self, pose, now: float) -> None:
        """Plan on the costmap; when no way keeps live_padding from what the camera saw, plan
        keeping from it only the walls' room (squeeze_past_live), until a wide way opens again."""
        self._last_plan_time = now
        start, goal = (pose[0], pose[1]), (self.goal[0], self.goal[1])
        try:
            plan, squeezing = self.planner.plan(self.costmap, start, goal), False
        except PlanningError as error:
            narrow = self.costmap.without_live_padding()
            if error.static or not self.config.squeeze_past_live or narrow is self.costmap:
                raise
            try:
                plan, squeezing = self.planner.plan(narrow, start, goal), True
            except PlanningError:
                raise error from None
            if not self._squeezing:
                self.notes.append(
                    f"squeezing past what the camera saw: with {self.costmap.config.live_padding:.2f} m"
                    f" more room kept from it, {error.reason}"
                )
        self._squeezing = squeezing
        if plan.snapped_by > 0.0 and (self.plan is None or self.plan.snapped_by == 0.0):
            self.notes.append(self._snap_note(plan))
        self.plan = plan

    def _snap_note(self, plan: Plan) -> str:
        """Why the robot drives to plan.goal_xy instead of the asked goal."""
        return (
            f"goal ({self.goal[0]:.2f}, {self.goal[1]:.2f}) is too close to an obstacle; going to the"
            f" nearest reachable pose ({plan.goal_xy[0]:.2f}, {plan.goal_xy[1]:.2f}),"
            f" {plan.snapped_by:.2f} m away"
        )

    def _start_recovery(self, pose) -> Step | None:
        name = self.recoveries.begin(pose)
        if name is None:
            return self._abort(
                "gave up after "
                f"{self.recoveries.attempts} recovery behaviours: "
                + (self.notes[-1] if self.notes else "no progress towards the goal")
            )
        self._recovering = True
        self.notes.append(f"recovery: {name}")
        return None

    def step(self, pose: tuple[float, float, float], now: float) -> Step:
        if self.goal is None:
            return Step(0.0, 0.0, ABORTED, "no goal")
        if self._recovering:
            linear, angular, done = self.recoveries.step(pose)
            if not done:
                return Step(linear, angular, ACTIVE, self.notes[-1])
            self._recovering = False
            self._progress_time = now
            self._best_distance = math.inf
            self._blocked_since = None
            self._last_plan_time = -math.inf
        if now - self._last_plan_time >= 1.0 / self.config.planner_frequency or self.plan is None:
            try:
                self._replan(pose, now)
            except PlanningError as error:
                if error.static:
                    return self._abort(error.reason)
                self.notes.append(f"planning failed: {error.reason}")
                aborted = self._start_recovery(pose)
                return aborted or Step(0.0, 0.0, ACTIVE, self.notes[-1])
        costmap = self.costmap.without_live_padding() if self._squeezing else self.costmap
        command = self.controller.compute(pose, self.plan.path, self.goal[2], costmap)
        if command.state == "arrived":
            message = self._snap_note(self.plan) if self.plan.snapped_by > 0.0 else "goal reached"
            self.goal = None
            return Step(0.0, 0.0, SUCCEEDED, message)
        distance = distance_to_go(self.plan.path, (pose[0], pose[1]))
        if (
            distance < self._best_distance - self.config.progress_distance
            or command.state == "rotating_to_goal"
        ):
            self._best_distance = min(distance, self._best_distance)
            self._progress_time = now
        if command.state == "blocked":
            if self._blocked_since is None:
                self._blocked_since = now
                self._last_plan_time = -math.inf
        else:
            self._blocked_since = None
        stuck = now - self._progress_time > self.config.progress_timeout
        blocked = self._blocked_since is not None and now - self._blocked_since > self.config.blocked_timeout
        if stuck or blocked:
            self.notes.append("blocked by an obstacle" if blocked else "no progress towards the goal")
            aborted = self._start_recovery(pose)
            return aborted or Step(0.0, 0.0, ACTIVE, self.notes[-1])
        return Step(command.linear, command.angular, ACTIVE, command.state)


def distance_to_go(path: np.ndarray, xy: tuple[float, float]) -> float:
    """Metres left along `path` (K x 2, start to goal) from the point of it nearest `xy`, plus the
    gap to that point. Progress is measured on this, not on the straight line to the goal: a way
    round a wall first leads away from a goal behind it (gen_1065: 5 m apart, 9 m by the corridor
    loop; each approach there spent 60 s on recoveries and was sent again)."""
    path = np.asarray(path, dtype=float).reshape(-1, 2)
    gaps = np.hypot(path[:, 0] - xy[0], path[:, 1] - xy[1])
    nearest = int(np.argmin(gaps))
    along = float(np.hypot(*np.diff(path[nearest:], axis=0).T).sum()) if len(path) - nearest > 1 else 0.0
    return float(gaps[nearest]) + along


@dataclass(frozen=True)
class PlannerNodeConfig:
    """Frames and rates of the planner node (config/planner.yaml documents each)."""

    global_frame: str = "map"
    base_frame: str = "base_footprint"
    controller_frequency: float = 10.0
    scan_beam_step: int = 4
    tf_timeout: float = 0.2
    pose_timeout: float = 2.0
    costmap_publish_frequency: float = 0.5
