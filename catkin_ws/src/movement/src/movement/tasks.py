"""What each kind of movement task does (docs/movement.md), against an abstract robot.

The node implements `Robot` with rospy (tf pose, /odom, /cmd_vel, /move_base,
/arm_controller/command + /joint_states, /arm/hook_loaded); the unit tests with a simulated
unicycle. Every wait is bounded by a time-out whose expiry is a failure with a
reason, and every loop polls `should_stop` so a cancel or pre-emption stops the
robot within one control period.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from erazem_geometry.grid import OccupancyGrid
from movement.arm_points import ArmPointError, choose_arm_pose, object_in_robot_frame
from movement.exploration import ExplorationConfig, detection_weights, search_look_s, tour_from
from movement.fine_approach import FineApproach, FineApproachConfig, line_blocked_reason
from movement.task_queue import PLACEMENT_END, PLACEMENT_NOW, Outcome, Task
from movement.view_memory import ViewMemory, ViewMemoryConfig, turn_for_fronts
from movement.wander import WanderPlan

Pose2D = tuple[float, float, float]
StopCheck = Callable[[], str | None]
Report = Callable[[str, int], None]

LOCALISE = "localise"
APPROACH = "approach"
FINE_APPROACH = "fine_approach"
WANDER = "wander"
TOSS_COIN = "toss_coin"
PICK_RING = "pick_ring"
DROP_RING = "drop_ring"
OFFER_RING = "offer_ring"
KINDS = (LOCALISE, APPROACH, FINE_APPROACH, WANDER, TOSS_COIN, PICK_RING, DROP_RING, OFFER_RING)
TARGETED = (APPROACH, FINE_APPROACH, TOSS_COIN, PICK_RING)  # kinds that take a target (arm: optional)


def goal_rejection(kind: str, placement: str, frame: str, global_frame: str) -> str | None:
    """Why a movement goal cannot be queued (the action server rejects it with this), or None.

    `frame` is the target's frame_id: empty for no target, which an arm task takes as
    "the normal pose" and a drive cannot do without."""
    if kind not in KINDS or placement not in (PLACEMENT_END, PLACEMENT_NOW):
        return f"bad goal: kind '{kind}' (known: {', '.join(KINDS)}), placement '{placement}'"
    if kind in TARGETED and frame and frame != global_frame:
        return f"target must be in {global_frame}, got '{frame}'"
    if kind in (APPROACH, FINE_APPROACH) and not frame:
        return f"{kind} needs a target in {global_frame}"
    return None


class Robot(Protocol):
    """What the tasks need from the robot; times are sim seconds."""

    def now(self) -> float: ...
    def sleep(self, seconds: float) -> None: ...
    def pose(self) -> Pose2D | None: ...  # localiser: map -> base_footprint
    def odom_yaw(self) -> float | None: ...  # wheel odometry's yaw
    def pose_sd(self) -> float | None: ...  # localiser: position sd (m) of its latest estimate
    def drive(self, linear: float, angular: float) -> None: ...
    def stop(self) -> None: ...
    def navigate(self, goal: Pose2D, timeout_s: float, should_stop: StopCheck) -> tuple[bool, str]: ...
    def move_arm(
        self, positions: list[float], timeout_s: float, should_stop: StopCheck
    ) -> tuple[bool, str]: ...
    def grid(self) -> OccupancyGrid | None: ...
    def wells(self) -> list[tuple[float, float]]: ...
    def hook_loaded(self) -> bool | None: ...  # the hook's contact switch; None before its first reading


@dataclass(frozen=True)
class TaskConfig:
    """Task-level settings (config/movement.yaml documents each)."""

    control_rate_hz: float = 20.0
    pose_timeout_s: float = 5.0
    localise_angular_rps: float = 0.8
    localise_timeout_s: float = 30.0
    localiser_wait_s: float = 30.0  # the turn waits this long for the localiser's first estimate
    approach_retries: int = 3
    approach_timeout_s: float = 60.0
    wander_goal_timeout_s: float = 90.0
    exploration_wait_s: float = 60.0  # a wander waits this long for a map's tour (and while one is planned)
    wander_from_here: bool = True  # each wander tours the goals left from where the robot stands
    look_around_from_pass: int = (
        1  # from this wander pass on (0 = the first), a full turn at each goal; before, the planned one
    )
    look_around_angular_rps: float = 0.6  # turning speed of that look-around
    arm_timeout_s: float = 10.0
    arm_hold_s: float = 1.0  # the toss pose is held this long before going home
    coin_tolerance_m: float = 0.07  # the tip must land this close over the well's centre
    ring_tolerance_m: float = 0.05  # ... and this close to the ring's centre
    hook_check_s: float = 1.0  # the hook reads loaded / empty this soon after a pick / drop (0: no switch)
    fine_settle_s: float = 0.5  # after a fine approach the localiser's last update may still move the pose
    fine_passes: int = 2  # passes of the fine approach when the settled pose is off the goal again
    relocalise_sd_m: float = (
        0.25  # a localiser this unsure (position sd) gets a turn before driving (0 = off)
    )
    relocalise_angular_rps: float = 0.6  # turning speed of that turn
    relocalise_max: int = 2  # such turns per goal at most
    skip_seen: bool = True  # goals and look-arounds skip what the camera already looked at (view_memory)


@dataclass(frozen=True)
class ArmPoses:
    """Named joint positions and how far each toss / reach variant puts the tip."""

    joint_names: tuple[str, ...]
    poses: dict[str, list[float]]
    toss_reach_m: dict[str, float]  # toss pose name -> tip distance ahead of the robot centre
    ring_reach_m: dict[str, float]  # reach pose name -> tip distance to the robot's right
    toss_default: str = "toss_coin"
    ring_default: str = "reach_ring_right"
    home: str = "home"
    hold_ring: str = "hold_ring"
    drop_ring: str = "drop_ring"
    offer_ring: str = "offer_ring"

    @classmethod
    def from_dict(cls, data: dict) -> ArmPoses:
        """From config/arm.yaml's contents; raises ValueError on a pose that is not a full joint vector."""
        names = tuple(data["joint_names"])
        poses = {str(k): [float(v) for v in vs] for k, vs in data["poses"].items()}
        for name, values in poses.items():
            if len(values) != len(names):
                raise ValueError(f"arm pose {name} has {len(values)} values, expected {len(names)}")
        toss = {str(k): float(v) for k, v in data["toss_reach_m"].items()}
        ring = {str(k): float(v) for k, v in data["ring_reach_m"].items()}
        needed = [
            *toss,
            *ring,
            "toss_coin",
            "reach_ring_right",
            "home",
            "hold_ring",
            "drop_ring",
            "offer_ring",
        ]
        missing = [n for n in needed if n not in poses]
        if missing:
            raise ValueError(f"arm poses missing: {', '.join(missing)}")
        return cls(names, poses, toss, ring)


class TaskRunner:
    """Runs one task to its end and says how it went (an `Outcome` for the queue)."""

    def __init__(
        self,
        robot: Robot,
        config: TaskConfig,
        fine_config: FineApproachConfig,
        arm: ArmPoses,
        wander: WanderPlan,
        exploration: ExplorationConfig | None = None,
        seen: ViewMemoryConfig | None = None,
    ):
        self.robot = robot
        self.config = config
        self.fine_config = fine_config
        self.arm = arm
        self.wander = wander
        self.exploration = exploration or ExplorationConfig()
        self.last_fine_result: dict | None = None
        self.seen = ViewMemory(self.exploration, seen)

    def run(self, task: Task, should_stop: StopCheck, report: Report) -> Outcome:
        handlers = {
            LOCALISE: self.localise,
            APPROACH: self.approach,
            FINE_APPROACH: self.fine_approach,
            WANDER: self.wander_goals,
            TOSS_COIN: self.toss_coin,
            PICK_RING: self.pick_ring,
            DROP_RING: self.drop_ring,
            OFFER_RING: self.offer_ring,
        }
        handler = handlers.get(task.kind)
        if handler is None:
            return Outcome(False, f"unknown task kind '{task.kind}' (known: {', '.join(KINDS)})")

        def stop_check_and_look() -> str | None:
            self._note_view()
            return should_stop()

        try:
            outcome = handler(task, stop_check_and_look, report)
        finally:
            self.robot.stop()
        stop = should_stop()
        if stop is not None and not outcome.success:
            return Outcome(False, stop, cancelled=stop == "cancelled", preempted=stop == "preempted")
        return outcome

    # ---- helpers -------------------------------------------------------------
    def _note_view(self) -> None:
        """Every task polls its stop check often (20 Hz): every seen_sample_s of those polls the
        camera's view goes into `seen`; the others cost a clock read."""
        now = self.robot.now()
        if not self.config.skip_seen or not self.seen.due(now):
            return
        grid = self.robot.grid()
        if grid is not None and self.wander.goals:
            self.seen.set_goals(grid, self.wander.goals)
            self.seen.note(grid, self.robot.pose(), now)

    def _planned_look(self) -> bool:
        """True in the passes that turn only through each goal's planned look-around."""
        return not 0 <= self.config.look_around_from_pass <= self.wander.passes

    def _period(self) -> float:
        return 1.0 / self.config.control_rate_hz

    def _wait_pose(self, should_stop: StopCheck) -> Pose2D | None:
        deadline = self.robot.now() + self.config.pose_timeout_s
        while should_stop() is None and self.robot.now() < deadline:
            pose = self.robot.pose()
            if pose is not None:
                return pose
            self.robot.sleep(self._period())
        return None

    def _unsure(self) -> float | None:
        """The localiser's position sd when it is over relocalise_sd_m (None: sure, or off)."""
        limit = self.config.relocalise_sd_m
        sd = self.robot.pose_sd()
        return sd if limit > 0.0 and sd is not None and sd > limit else None

    def _navigate(
        self, goal: Pose2D, timeout_s: float, should_stop: StopCheck, say: Callable[[str], None]
    ) -> tuple[bool, str]:
        """move_base to `goal`, but not on a pose the localiser is unsure of.

        A localiser just re-spread (a kidnap, lost_detector.py) puts the robot where it was,
        not where it is: a drive planned from there runs into walls. So the robot first turns
        on the spot, one full turn (`_relocalise`), and a drive during which it becomes unsure
        is stopped for that turn and sent again; at most relocalise_max turns per goal, then it
        drives on whatever the estimate."""
        c = self.config
        deadline = self.robot.now() + timeout_s
        turns = 0
        while True:
            while (sd := self._unsure()) is not None and turns < c.relocalise_max:
                turns += 1
                say(
                    f"localiser unsure (position sd {sd:.2f} m): turning on the spot ({turns}/{c.relocalise_max})"
                )
                self._relocalise(should_stop)
                if should_stop() is not None:
                    return False, f"stopped while turning to relocalise: {should_stop()}"
            may_turn = turns < c.relocalise_max

            def stop_or_unsure(may_turn: bool = may_turn) -> str | None:
                why = should_stop()
                if why is None and may_turn and self._unsure() is not None:
                    return "the localiser became unsure of the pose"
                return why

            remaining = max(deadline - self.robot.now(), 1.0)
            ok, reason = self.robot.navigate(goal, remaining, stop_or_unsure)
            if ok or should_stop() is not None or not may_turn or self._unsure() is None:
                return ok, reason

    def _relocalise(self, should_stop: StopCheck) -> None:
        """One full turn on the spot, even if the localiser is sure again halfway.

        A filter re-spread for a kidnap settles within a second on what the Kinect's 60 deg
        shows; facing one flat wall that may be a place beside the true one (default world,
        kidnap at seed 5: 0.83 m off along woman_1's wall, sure, for 100 sim s, while she
        did not hear the robot ask). The whole turn shows it every wall around."""
        c = self.config
        self._full_turn(c.relocalise_angular_rps, 2.0 * math.tau / c.relocalise_angular_rps, should_stop)
        self.robot.stop()

    # ---- kinds -----------------------------------------------------------------
    def localise(self, task: Task, should_stop: StopCheck, report: Report) -> Outcome:
        """One full turn measured on odometry (integrated yaw, not time).

        It first waits for the localiser's first estimate: the filter anchors its
        initial pose to the odometry of its first scan, so a turn begun before that
        scan leaves it sure of a heading the robot has already turned away from
        (seen in CI: 0.5 m and 126 deg off after the turn)."""
        c = self.config
        deadline = self.robot.now() + c.localiser_wait_s
        while self.robot.pose() is None:
            if should_stop() is not None:
                return Outcome(False, "stopped while waiting for the localiser")
            if self.robot.now() > deadline:
                return Outcome(
                    False,
                    f"no localiser pose (map -> base_footprint) within {c.localiser_wait_s:.0f} s: "
                    "is navigation.launch running and /map published?",
                )
            self.robot.sleep(self._period())
        return self._full_turn(c.localise_angular_rps, c.localise_timeout_s, should_stop)

    def _full_turn(self, rate_rps: float, timeout_s: float, should_stop: StopCheck) -> Outcome:
        """Turn on the spot until odometry has integrated one full turn (or a stop / time-out)."""
        return self._turn_left(math.tau, rate_rps, timeout_s, should_stop)

    def _turn_left(self, angle: float, rate_rps: float, timeout_s: float, should_stop: StopCheck) -> Outcome:
        """Turn left on the spot until odometry has integrated `angle` radians (or a stop / time-out)."""
        started = self.robot.now()
        last = self.robot.odom_yaw()
        turned = 0.0
        while turned < angle:
            if should_stop() is not None:
                return Outcome(False, f"stopped after {math.degrees(turned):.0f} deg of the turn")
            if self.robot.now() - started > timeout_s:
                return Outcome(False, f"timed out after {timeout_s:.0f} s at {math.degrees(turned):.0f} deg")
            self.robot.drive(0.0, rate_rps)
            self.robot.sleep(self._period())
            yaw = self.robot.odom_yaw()
            if yaw is not None and last is not None:
                turned += math.remainder(yaw - last, math.tau)
            last = yaw if yaw is not None else last
        self.robot.stop()
        return Outcome(True, f"turned {math.degrees(turned):.0f} deg in {self.robot.now() - started:.1f} s")

    def approach(self, task: Task, should_stop: StopCheck, report: Report) -> Outcome:
        """Through /move_base; up to `approach_retries` retries, then ask to be moved to the end."""
        retries, reason = 0, ""
        for attempt in range(self.config.approach_retries + 1):
            if attempt:
                retries += 1
                report(f"retry {attempt}/{self.config.approach_retries}: {reason}", task.retries + retries)
            ok, reason = self._navigate(
                task.payload,
                self.config.approach_timeout_s,
                should_stop,
                lambda status, r=retries: report(status, task.retries + r),
            )
            if ok:
                return Outcome(True, reason or "reached", retries=retries)
            if should_stop() is not None:
                return Outcome(False, reason, retries=retries)
        return Outcome(False, f"{retries} retries failed: {reason}", move_to_end=True, retries=retries)

    def fine_approach(self, task: Task, should_stop: StopCheck, report: Report) -> Outcome:
        """Straight Twist drive from the localiser's pose; refused when the line is not clear.

        The localiser updates after the final turn, so its estimate may move once
        the robot stands still: the pose is read again after `fine_settle_s` and,
        when it is off the goal by more than twice the tolerance, another pass runs.
        """
        started = self.robot.now()
        outcome = Outcome(False, "no pass run")
        for attempt in range(max(self.config.fine_passes, 1)):
            if attempt:
                report(f"pass {attempt + 1}: settled pose off the goal", task.retries)
            outcome = self._fine_pass(task.payload, should_stop)
            if not outcome.success:
                break
            self.robot.sleep(self.config.fine_settle_s)
            pose = self.robot.pose()
            if pose is None or not self._off_goal(pose, task.payload):
                break
        if self.last_fine_result is not None:
            self.last_fine_result["sim_s"] = self.robot.now() - started
        return outcome

    def _off_goal(self, pose: Pose2D, goal: Pose2D) -> bool:
        c = self.fine_config
        distance = math.hypot(goal[0] - pose[0], goal[1] - pose[1])
        yaw = abs(math.remainder(goal[2] - pose[2], math.tau))
        return distance > 2.0 * c.position_tolerance_m or yaw > 2.0 * c.yaw_tolerance_rad

    def _fine_pass(self, goal: Pose2D, should_stop: StopCheck) -> Outcome:
        pose = self._wait_pose(should_stop)
        if pose is None:
            return Outcome(
                False, f"no localiser pose (map -> base_footprint) within {self.config.pose_timeout_s:.0f} s"
            )
        blocked = line_blocked_reason(
            self.robot.grid(), self.robot.wells(), pose[:2], goal[:2], self.fine_config
        )
        if blocked is not None:
            return Outcome(False, f"refused: {blocked}")
        started = self.robot.now()
        controller = FineApproach(goal, self.fine_config, started)
        while should_stop() is None:
            pose = self.robot.pose()
            if pose is None:
                return Outcome(False, "lost the localiser pose during the fine approach")
            command = controller.step(pose, self.robot.now())
            if command.finished:
                self.robot.stop()
                self.last_fine_result = {
                    "goal": list(goal),
                    "pose": list(pose),
                    "success": command.success,
                    "sim_s": self.robot.now() - started,
                }
                return Outcome(command.success, command.reason)
            self.robot.drive(command.linear, command.angular)
            self.robot.sleep(self._period())
        return Outcome(False, "stopped during the fine approach")

    def _tour_from_here(self, pending: list[int]) -> list[int]:
        """The goals left (indices) in the tour from the robot's pose that finds soonest (each
        goal weighted by what it is the one to look at among all the pass's goals, the goals
        done included: what they looked at is not looked for again); as they are without a
        pose or a map, or when the robot stands where no tour can start."""
        pose, grid = self.robot.pose(), self.robot.grid()
        if pose is None or grid is None:
            return pending
        goals = self.wander.goals
        points = np.array([goals[index][:2] for index in pending])
        try:
            weights = self.seen.weights_left(len(goals)) if self._skips_seen() else None
            if weights is None:
                weights = detection_weights(
                    grid, [goal[:2] for goal in goals], (pose[0], pose[1]), self.exploration
                )
            turns = [self._look_around(goals[index]) for index in pending]
            order = tour_from(
                grid,
                (pose[0], pose[1]),
                points,
                self.exploration,
                weights[pending],
                search_look_s(turns, self.exploration),
            )
        except ValueError:
            return pending
        return [pending[i] for i in order]

    def wander_goals(self, task: Task, should_stop: StopCheck, report: Report) -> Outcome:
        """Visit the exploration goals left in this pass, toured from where the robot stands.

        At each goal the robot turns left through the goal's planned look-around (the walls
        it detects best, exploration.look_arcs); from pass `look_around_from_pass` on it turns
        a full circle instead: a search that one tour did not end has missed something (a
        face hidden from its goal by a well the map does not show), and a slow full turn shows
        every wall in range long enough to detect what hangs there."""
        if not self._wait_goals(should_stop, report):
            return Outcome(False, self._no_goals_reason(should_stop))
        skipped: list[str] = []
        visited = 0
        passed: list[int] = []
        reorder = self._tour_from_here if self.config.wander_from_here else None
        for index, goal in self.wander.remaining(reorder):
            if should_stop() is not None:
                return Outcome(False, f"stopped after {visited} goals")
            if self._skips_seen() and self.seen.nothing_left(index):
                report(f"goal {index + 1}/{len(self.wander.goals)}: skipped, already looked at", 0)
                self.wander.mark_done(index)
                passed.append(index + 1)
                continue
            report(f"goal {index + 1}/{len(self.wander.goals)}", 0)
            ok, reason = self._navigate(
                goal[:3], self.config.wander_goal_timeout_s, should_stop, lambda status: report(status, 0)
            )
            if should_stop() is not None:
                return Outcome(False, f"stopped on the way to goal {index + 1}: {reason}")
            turn = self._look_around(goal, index)
            if ok and turn > 0.0:
                report(f"goal {index + 1}/{len(self.wander.goals)}: looking around", 0)
                c = self.config
                self._turn_left(
                    turn, c.look_around_angular_rps, 2.0 * turn / c.look_around_angular_rps + 1.0, should_stop
                )
                if should_stop() is not None:
                    return Outcome(False, f"stopped looking around at goal {index + 1}")
            self.wander.mark_done(index)
            if ok:
                visited += 1
            else:
                skipped.append(f"goal {index + 1} ({goal[0]:.2f}, {goal[1]:.2f}): {reason}")
        self.wander.finish_pass()
        summary = f"visited {visited} goals"
        if passed:
            summary += f", passed {len(passed)} already looked at (goals {', '.join(map(str, passed))})"
        if skipped:
            return Outcome(True, f"{summary}; skipped {len(skipped)}: " + "; ".join(skipped))
        return Outcome(True, summary)

    def _wait_goals(self, should_stop: StopCheck, report: Report) -> bool:
        """Whether there are exploration goals, waiting for them while a tour is being planned
        and for up to exploration_wait_s (sim s) for a map: on a loaded machine the tour was
        planned a second after two wanders had failed for want of it, and the mission with them."""
        deadline = self.robot.now() + self.config.exploration_wait_s
        reported = False
        while not self.wander.goals and should_stop() is None:
            if not self.wander.planning and self.robot.now() >= deadline:
                break
            if not reported:
                report(
                    "waiting for the exploration goals (planning the tour)"
                    if self.wander.planning
                    else "waiting for a map to plan the tour on",
                    0,
                )
                reported = True
            self.robot.sleep(self._period())
        return bool(self.wander.goals)

    def _no_goals_reason(self, should_stop: StopCheck) -> str:
        stop = should_stop()
        if stop is not None:
            return f"stopped waiting for the exploration goals: {stop}"
        return f"no exploration goals within {self.config.exploration_wait_s:.0f} s (no static map yet?)"

    def _skips_seen(self) -> bool:
        return self.config.skip_seen and self._planned_look()

    def _look_around(self, goal: tuple[float, ...], index: int | None = None) -> float:
        """Radians to turn left at a wander goal: a full turn from pass `look_around_from_pass`
        on, else the goal's planned look-around (exploration.look_arcs; none for a goal given
        without one), cut to what its own wall fronts left need (`view_memory`) when the robot
        stands there as planned."""
        if not self._planned_look():
            return math.tau
        planned = float(goal[3]) if len(goal) > 3 else 0.0
        pose = self.robot.pose()
        if index is None or not self._skips_seen() or pose is None or planned <= 0.0:
            return planned
        xs, ys = self.seen.fronts_left(index)
        if len(xs) < self.seen.config.seen_min_front_cells:
            return (
                planned if self.seen.floor_left_share(index) >= self.seen.config.seen_min_floor_share else 0.0
            )
        return turn_for_fronts(pose[0], pose[1], pose[2], xs, ys, self.exploration.camera_fov, planned)

    def _arm_sequence(self, names: list[str], hold_s: float, should_stop: StopCheck) -> tuple[bool, str]:
        for i, name in enumerate(names):
            ok, reason = self.robot.move_arm(self.arm.poses[name], self.config.arm_timeout_s, should_stop)
            if not ok:
                return False, f"arm pose {name}: {reason}"
            if i == 0 and hold_s > 0.0:
                self.robot.sleep(hold_s)
        return True, " -> ".join(names)

    def _variant(
        self,
        task: Task,
        variants: dict[str, float],
        default: str,
        right_side: bool,
        tolerance: float,
        should_stop: StopCheck,
    ) -> tuple[str | None, str]:
        """The arm pose for the object's actual distance (the normal pose without a position)."""
        if task.payload is None:
            return default, "no object position given: normal pose"
        pose = self._wait_pose(should_stop)
        if pose is None:
            return None, "no localiser pose to measure the distance to the object"
        ahead, left = object_in_robot_frame(pose, task.payload[:2])
        reach, across = (-left, ahead) if right_side else (ahead, left)
        try:
            name, miss = choose_arm_pose(reach, variants, across, tolerance)
        except ArmPointError as error:
            return None, str(error)
        return name, f"object {reach:.3f} m away, predicted tip miss {miss:.3f} m"

    def toss_coin(self, task: Task, should_stop: StopCheck, report: Report) -> Outcome:
        name, why = self._variant(
            task,
            self.arm.toss_reach_m,
            self.arm.toss_default,
            False,
            self.config.coin_tolerance_m,
            should_stop,
        )
        if name is None:
            return Outcome(False, why)
        ok, reason = self._arm_sequence([name, self.arm.home], self.config.arm_hold_s, should_stop)
        return Outcome(ok, f"{reason} ({why})")

    def pick_ring(self, task: Task, should_stop: StopCheck, report: Report) -> Outcome:
        name, why = self._variant(
            task,
            self.arm.ring_reach_m,
            self.arm.ring_default,
            True,
            self.config.ring_tolerance_m,
            should_stop,
        )
        if name is None:
            return Outcome(False, why)
        ok, reason = self._arm_sequence([name, self.arm.hold_ring], self.config.arm_hold_s, should_stop)
        if not ok:
            return Outcome(False, f"{reason} ({why})")
        if self.config.hook_check_s <= 0:
            return Outcome(True, f"{reason} ({why}); no hook switch to check (hook_check_s 0)")
        loaded = self._wait_hook(True, should_stop)
        if loaded:
            return Outcome(True, f"{reason} ({why}); the hook reads loaded")
        home_ok, home = self._arm_sequence([self.arm.home], 0.0, should_stop)
        arm_back = "" if home_ok else f"; {home}"
        if loaded is None:
            return Outcome(
                False,
                "no /arm/hook_loaded reading: cannot tell whether the ring was picked"
                f" (hook_check_s 0 for an arm without a switch){arm_back}",
            )
        return Outcome(False, f"missed the ring: the hook is empty after {reason} ({why}){arm_back}")

    def drop_ring(self, task: Task, should_stop: StopCheck, report: Report) -> Outcome:
        ok, reason = self._arm_sequence(
            [self.arm.drop_ring, self.arm.home], self.config.arm_hold_s, should_stop
        )
        if not ok or self.config.hook_check_s <= 0:
            return Outcome(ok, reason)
        if self._wait_hook(False, should_stop) is False:
            return Outcome(True, f"{reason}; the hook reads empty")
        return Outcome(False, f"the ring is still on the hook after {reason}")

    def offer_ring(self, task: Task, should_stop: StopCheck, report: Report) -> Outcome:
        """Hold the ring out ahead to the person the robot faces, then take it back over the
        robot's side: handing over is an act, not a place the robot passes (the ring stays on
        the hook until she says yes; a refused ring is carried on)."""
        if self.config.hook_check_s > 0 and self._wait_hook(True, should_stop) is not True:
            return Outcome(False, "no ring to offer: the hook reads empty")
        ok, reason = self._arm_sequence(
            [self.arm.offer_ring, self.arm.hold_ring], self.config.arm_hold_s, should_stop
        )
        return Outcome(ok, reason)

    def _wait_hook(self, wanted: bool, should_stop: StopCheck) -> bool | None:
        """The hook switch's reading once it reads `wanted`, or its last reading after
        `hook_check_s` (None: it never sent one). The switch lags the arm by a state period."""
        deadline = self.robot.now() + self.config.hook_check_s
        while True:
            loaded = self.robot.hook_loaded()
            if loaded is wanted or self.robot.now() >= deadline or should_stop() is not None:
                return loaded
            self.robot.sleep(1.0 / self.config.control_rate_hz)
