"""The planner node's Navigator behind one lock, and the bookkeeping of one action goal.

The node's /map, /scan and /amcl_pose callbacks and its action thread all use
the same Navigator; `SharedNavigator` makes each use one locked call (the first
map creates the Navigator, later ones replace its costmap). `GoalSession` keeps
what one goal's control loop remembers between cycles: the navigator notes
already logged and when the robot pose was last known. `Ending` is how a goal
closes (result, log line, stop and cancel), decided here so the node only
carries it out on the action server.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass

from erazem_geometry.grid import OccupancyGrid
from navigation.costmap import Costmap, CostmapConfig
from navigation.global_planner import GlobalPlanner, PlannerConfig
from navigation.local_controller import ControllerConfig, LocalController
from navigation.navigator import ABORTED, SUCCEEDED, Navigator, NavigatorConfig, PlannerNodeConfig, Step
from navigation.planner_support import live_layer_note, scan_in_map
from navigation.recovery import RecoveryConfig, RecoverySequence

# The planner node's parameter sections, in the order `SharedNavigator.from_configs` takes them
# after the node's own.
CONFIGS = (PlannerNodeConfig, CostmapConfig, NavigatorConfig, PlannerConfig, ControllerConfig, RecoveryConfig)


@dataclass(frozen=True)
class Ending:
    """How the node closes a goal: the outcome ("aborted", "preempted", "succeeded"), the result
    text, the line to log after "planner: " (none when empty), and whether to stop the base and
    cancel the navigator's goal first."""

    outcome: str
    text: str
    log: str = ""
    stop: bool = True
    cancel: bool = False

    @property
    def warns(self) -> bool:
        """Whether the log line is a warning (anything but reaching the goal)."""
        return self.outcome != SUCCEEDED


CANCELLED = Ending("preempted", "goal cancelled", cancel=True)


@dataclass(frozen=True)
class Cycle:
    """One control cycle's outcome: the ending (None while the goal runs), the notes not logged
    yet, the velocity command, and the plan when it is new (to publish)."""

    ending: Ending | None
    notes: list[str]
    linear: float = 0.0
    angular: float = 0.0
    plan: object = None


def refused(reason: str, stop: bool = True) -> Ending:
    """A goal refused for `reason` (no map, no transform, a goal in a wall) is aborted at once;
    `stop` is False when nothing has driven the base for it yet."""
    return Ending("aborted", reason, f"goal refused: {reason}", stop=stop)


class SharedNavigator:
    def __init__(
        self,
        navigator_config: NavigatorConfig,
        costmap_config: CostmapConfig,
        planner: GlobalPlanner,
        controller: LocalController,
        recovery_config: RecoveryConfig,
    ) -> None:
        self.navigator_config, self.costmap_config = navigator_config, costmap_config
        self.planner, self.controller, self.recovery_config = planner, controller, recovery_config
        self.navigator: Navigator | None = None
        self._lock = threading.Lock()
        self._published_plan = None

    @classmethod
    def from_configs(
        cls,
        costmap: CostmapConfig,
        navigator: NavigatorConfig,
        planner: PlannerConfig,
        controller: ControllerConfig,
        recovery: RecoveryConfig,
    ) -> SharedNavigator:
        """The shared navigator of the planner node's parameter sections (CONFIGS after the first)."""
        return cls(navigator, costmap, GlobalPlanner(planner), LocalController(controller), recovery)

    @property
    def ready(self) -> bool:
        """Whether a map arrived (goals before it are refused)."""
        return self.navigator is not None

    def set_map(self, grid: OccupancyGrid) -> Costmap:
        """The inflated costmap of a new map, now the navigator's (ValueError for an unusable map)."""
        costmap = Costmap(grid, self.costmap_config)
        costmap.refresh()
        with self._lock:
            if self.navigator is None:
                recovery = RecoverySequence(self.recovery_config, costmap)
                self.navigator = Navigator(
                    self.navigator_config, costmap, self.planner, self.controller, recovery
                )
            else:
                self.navigator.set_costmap(costmap)
        return costmap

    def take_map(self, grid: OccupancyGrid) -> tuple[bool, str]:
        """Use a new map if it can be: (whether it is now the navigator's, what to log)."""
        try:
            costmap = self.set_map(grid)
        except ValueError as error:
            return False, f"planner: unusable /map: {error}"
        return True, f"planner: costmap {costmap.grid.width} x {costmap.grid.height}"

    def occupancy_values(self):
        """The costmap with its live layer on costmap_2d's 0..100 scale (for rviz)."""
        with self._lock:
            return self.navigator.costmap.occupancy_values()

    def add_scan(self, sensor_to_map, scan, beam_step: int) -> None:
        """Mark and clear the live layer along a LaserScan's beams (the sensor's pose in the map)."""
        update = scan_in_map(sensor_to_map, scan, beam_step, self.costmap_config.raytrace_range)
        with self._lock:
            self.navigator.costmap.update_from_scan(*update)

    def set_pose_sd(self, sd: float, stamp: float, xy: tuple[float, float]) -> tuple[bool, str] | None:
        """Gate the live layer by the localiser's confidence; what to log (live_layer_note) or None."""
        with self._lock:
            cleared = self.navigator.costmap.set_pose_sd(sd, stamp, xy)
            return live_layer_note(cleared, not self.navigator.costmap.pose_trusted, sd)

    def set_goal(self, goal, pose, now: float) -> Step:
        with self._lock:
            return self.navigator.set_goal(goal, pose, now)

    def start_goal(self, goal, pose, now: float) -> str | None:
        """Give the navigator a goal; the reason when it refuses it at once (e.g. inside a wall)."""
        step = self.set_goal(goal, pose, now)
        return step.message if step.status == ABORTED else None

    def cycle(self, session: GoalSession, pose, now: float) -> Cycle:
        """One control cycle of a goal with the robot at `pose` (so it was seen at `now`). A
        navigator error aborts the goal instead of killing the node's loop."""
        session.pose_seen(now)
        try:
            step, notes = self.step(pose, now)
        except ValueError as error:
            log = f"goal aborted on an internal error: {error}"
            return Cycle(Ending("aborted", f"internal error: {error}", log, cancel=True), [])
        notes, ending = session.new_notes(notes), goal_ending(step)
        if ending is not None:
            return Cycle(ending, notes)
        return Cycle(None, notes, step.linear, step.angular, self.new_plan())

    def step(self, pose, now: float) -> tuple[Step, list[str]]:
        """The control cycle's command and every note the navigator has made for this goal."""
        with self._lock:
            return self.navigator.step(pose, now), list(self.navigator.notes)

    def cancel(self) -> None:
        with self._lock:
            self.navigator.cancel()

    def new_plan(self):
        """The navigator's plan when it is not the one this returned last (to publish), else None."""
        plan = self.navigator.plan
        if plan is None or plan is self._published_plan:
            return None
        self._published_plan = plan
        return plan


class GoalSession:
    """One action goal's loop state: notes logged so far, and when the pose was last known."""

    def __init__(self, pose_timeout_s: float, now: float) -> None:
        self.pose_timeout_s = pose_timeout_s
        self.last_pose_time = now
        self.notes_logged = 0

    def restart(self) -> None:
        """A new goal replaced the running one: its notes start afresh."""
        self.notes_logged = 0

    def pose_seen(self, now: float) -> None:
        self.last_pose_time = now

    def pose_lost(self, now: float) -> bool:
        """Whether the robot pose has been missing for longer than the pose timeout."""
        return now - self.last_pose_time > self.pose_timeout_s

    def pose_missing(self, now: float, error: Exception) -> Ending | None:
        """The goal's ending once the robot pose (tf `error`) has been missing too long, else None."""
        if not self.pose_lost(now):
            return None
        return Ending("aborted", f"lost the robot pose: {error}", cancel=True)

    def new_notes(self, notes: list[str]) -> list[str]:
        """The notes not logged yet (and marks them logged)."""
        fresh, self.notes_logged = notes[self.notes_logged :], len(notes)
        return fresh


def goal_ending(step: Step) -> Ending | None:
    """How a control step ends the goal, as move_base would, or None while it runs."""
    if step.status == SUCCEEDED:
        return Ending("succeeded", step.message, step.message)
    if step.status == ABORTED:
        return Ending("aborted", step.message, f"goal aborted: {step.message}")
    return None
