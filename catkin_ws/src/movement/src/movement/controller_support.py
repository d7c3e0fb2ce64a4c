"""The movement controller node's decisions and wording, apart from ROS: which wells to keep,
how far the arm is from its pose, how a task's outcome closes its goal, where a tour starts."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.messages import pose2d_from_pose
from movement.exploration import ExplorationConfig, exploration_goals
from movement.task_queue import PLACEMENT_END, Outcome
from movement.tasks import TARGETED, goal_rejection
from movement.wander import WanderPlan

NODE_PARAMETER_GROUPS = ("arm", "exploration", "wander_goals", "wander_plan")  # ~ keys that are not fields


def well_position(
    frame_id: str, global_frame: str, x: float, y: float
) -> tuple[tuple[float, float] | None, str]:
    """A cylinder detection's (x, y) to keep as a well, or (None, why it is ignored)."""
    if frame_id not in ("", global_frame):
        return None, f"in frame {frame_id}"
    if not (math.isfinite(x) and math.isfinite(y)):
        return None, f"at non-finite {(x, y)}"
    return (x, y), ""


def arm_error(
    joints: Mapping[str, float] | None,
    names: Sequence[str],
    positions: Sequence[float],
    unknown: float = float("inf"),
) -> float:
    """The worst joint's distance (rad) from `positions`; `unknown` while a joint is not reported."""
    joints = joints or {}
    if not all(name in joints for name in names):
        return unknown
    return max(abs(joints[name] - target) for name, target in zip(names, positions))


def arm_missed(timeout_s: float, error_rad: float) -> str:
    """Why an arm motion failed: the joints were not at the pose in time."""
    return f"/joint_states not at the pose within {timeout_s:.0f} s (worst joint {error_rad:.3f} rad off)"


def goal_request(goal, global_frame: str) -> tuple[object, str, str | None]:
    """An erazem_msgs/MovementTaskGoal as (payload, placement, None), or (None, placement, why it
    is rejected): the target pose becomes the payload, as (x, y, yaw), of a targeted kind given
    in a frame; an empty placement is the end of the queue."""
    placement, frame = goal.placement or PLACEMENT_END, goal.target.header.frame_id
    reason = goal_rejection(goal.kind, placement, frame, global_frame)
    if reason is not None:
        return None, placement, reason
    return (pose2d_from_pose(goal.target.pose) if goal.kind in TARGETED and frame else None), placement, None


def goal_closing(outcome: Outcome) -> str:
    """How a task's outcome closes its action goal: "canceled", "succeeded" or "aborted"."""
    if outcome.cancelled:
        return "canceled"
    return "succeeded" if outcome.success else "aborted"


def resumed_tour_note(wander: WanderPlan) -> str:
    """The warning a respawned controller logs when it goes on with the saved tour."""
    return (
        f"movement: restarted; resuming the wander tour ({len(wander.done)} of {len(wander.goals)} goals"
        f" done, pass {wander.passes + 1})"
    )


class RobotState:
    """What the controller's arm and perception subscriptions last heard, behind the getters of
    movement.tasks.Robot: joint angles, the hook switch, /map and the wells."""

    def __init__(self, global_frame: str) -> None:
        self.global_frame = global_frame
        self._joints: dict[str, float] | None = None
        self._hook_loaded: bool | None = None
        self._grid: OccupancyGrid | None = None
        self._wells: dict[str, tuple[float, float]] = {}
        self.arm_error_rad = float("inf")  # the worst joint's distance from the last arm goal

    def set_joints(self, names: Sequence[str], positions: Sequence[float]) -> None:
        self._joints = dict(zip(names, positions))

    def set_hook_loaded(self, loaded: bool) -> None:
        self._hook_loaded = bool(loaded)

    def set_grid(self, grid: OccupancyGrid) -> None:
        self._grid = grid

    def add_well(self, well_id: str, frame_id: str, x: float, y: float) -> str:
        """Keep a cylinder detection as a well; why it was ignored, or "" when kept."""
        xy, why = well_position(frame_id, self.global_frame, x, y)
        if xy is not None:
            self._wells[well_id] = xy
        return why

    def arm_check(self, names: Sequence[str], positions: Sequence[float], tolerance_rad: float):
        """A fresh check, for polling, of whether the arm reached `positions` (at_arm_pose)."""
        self.arm_error_rad = float("inf")
        return lambda: self.at_arm_pose(names, positions, tolerance_rad)

    def at_arm_pose(self, names: Sequence[str], positions: Sequence[float], tolerance_rad: float) -> bool:
        """Whether every joint is within `tolerance_rad` of `positions` (arm_error_rad says how far)."""
        self.arm_error_rad = arm_error(self._joints, names, positions, self.arm_error_rad)
        return self.arm_error_rad <= tolerance_rad

    def grid(self) -> OccupancyGrid | None:
        return self._grid

    def wells(self) -> list[tuple[float, float]]:
        return list(self._wells.values())

    def hook_loaded(self) -> bool | None:
        return self._hook_loaded


def tour_start(grid: OccupancyGrid, pose: tuple[float, float, float] | None) -> tuple[float, float]:
    """Where the exploration tour starts: the robot's position, or the map's centre without one."""
    if pose is not None:
        return pose[0], pose[1]
    return tuple(grid.cell_to_world(grid.height // 2, grid.width // 2))


def moved_to_end(queue, task, outcome: Outcome) -> str | None:
    """After `queue.finish_current(outcome)`: the status to report when the task went back to the
    end of the queue (it failed for now), else None."""
    if outcome.move_to_end and queue.find(task.task_id) is not None:
        return f"moved to the end of the queue: {outcome.reason}"
    return None


def run_task(runner, queue, task, report) -> tuple[Outcome, str]:
    """Run `task` with `runner` until the `queue` stops it; its outcome, and the error it raised
    ("" when none: a task that raises fails with it instead of ending the controller's loop)."""
    try:
        return runner.run(task, queue.stop_reason, report), ""
    except Exception as error:  # noqa: BLE001 - a failed task must not stop the controller
        return Outcome(False, f"internal error: {error!r}"), f"{task.kind} #{task.task_id} raised {error!r}"


class Tour:
    """The wander tour of the controller: `~wander_goals` when the YAML fixes them, else planned
    from each new map; after a respawn the tour the killed node saved goes on instead."""

    def __init__(self, fixed_goals, saved: object, run_id: str, config: ExplorationConfig) -> None:
        self.fixed = bool(fixed_goals)
        self.plan = WanderPlan([tuple(goal) for goal in fixed_goals])
        self.config = config
        self.resumed = self.plan.resume(saved, run_id)

    def plans_for_new_map(self) -> bool:
        """Whether a map that just arrived needs a tour planned (a later map is a new one)."""
        plan = not self.fixed and not self.resumed
        self.resumed = False
        self.plan.planning = self.plan.planning or plan
        return plan

    def plan_from(self, grid: OccupancyGrid, pose: tuple[float, float, float] | None) -> int:
        """Exploration goals of `grid` toured from `pose` (the map's centre without one); how many.
        ValueError when the map has none. Ends the planning a new map began, however it went."""
        try:
            goals = exploration_goals(grid, tour_start(grid, pose), self.config)
            self.plan.set_goals([(g.x, g.y, g.yaw, g.turn) for g in goals])
        finally:
            self.plan.planning = False
        return len(goals)


class TaskWorker:
    """One step of the controller's worker thread: take the queue's next task, accept its goal,
    run it, file its outcome; a task that raises fails with its error (`on_error` hears it)."""

    def __init__(self, queue, runner, handles, report, on_error, on_wander_done) -> None:
        self.queue, self.runner, self.handles = queue, runner, handles
        self.report, self.on_error, self.on_wander_done = report, on_error, on_wander_done

    def run_next(self, wait_s: float) -> None:
        task = self.queue.start_next(wait_s=wait_s)
        if task is None:
            return
        self.handles.accept(task.task_id, f"running {task.kind}")
        outcome, error = run_task(
            self.runner, self.queue, task, lambda status, retries: self.report(task, status, retries)
        )
        if error:
            self.on_error(error)
        self.queue.finish_current(outcome)
        status = moved_to_end(self.queue, task, outcome)
        if status is not None:
            self.report(task, status, task.retries)
        if task.kind == "wander":
            self.on_wander_done()
