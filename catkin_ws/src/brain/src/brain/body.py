"""The automaton's `Body` on the robot: what each task call decides, without ROS.

`RobotBody` implements every call of `brain.automaton.Body` on a few ports, the
methods a subclass gives (nodes/brain_node.py gives them on ROS; the unit tests
in tests/unit/test_brain_body.py give fakes): the clock, the /movement action,
the publishers, tf, the robustifiers' forget services. What is decided here is
what the node must not hide in callbacks: how long a movement task may run and
why it is cancelled (its own time-out, the mission's deadline, an object found
while wandering), sending a task again to a movement controller that roslaunch
respawned, how long to look for the raw detections that confirm an object, the
wells in the way of an arm or viewing point, and the waits of a conversation.

The node fills `grid` (the map), `sightings` (raw wells and rings) and the
`replies` and `typed` queues from its subscriptions; `memory` from the
robustifiers. Parameters: `BodyConfig` (config/brain.yaml).
"""

from __future__ import annotations

import math
import queue
import time
from abc import ABC, abstractmethod
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from brain.automaton import TaskResult, task_time_limit
from brain.detections import sighting, trusted_object
from brain.dialogue import CONFIRMED_WHEN_UNSURE, DOUBLE_CHECKED_COLOURS, Heard
from brain.memory import Memory, Pose2D, TrustedObject
from brain.sightings import (
    Sighting,
    confirmation,
    fresh_sightings,
    median_point,
    seen_from_positions,
    spread,
)
from brain.talk import TalkStats, converse
from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.transforms import TURN_RATE_WINDOW_S, turn_rate_between
from movement.arm_points import (
    ArmPointConfig,
    ArmPointError,
    Stand,
    approach_on_the_robots_side,
    pick_ring_point,
    toss_coin_point,
)
from movement.view_points import ViewConfig, seen_from_view, viewing_distance, viewing_point

OTHER_TASK_TIMEOUT_S = 300.0  # sim s for a movement task that `task_timeout_s` does not name


def _task_timeouts() -> dict[str, float]:
    return {
        "localise": 90.0,
        "approach": 400.0,
        "fine_approach": 120.0,
        "wander": 1200.0,
        "toss_coin": 60.0,
        "pick_ring": 60.0,
        "drop_ring": 60.0,
    }


BAD_INPUT_LOG_PERIOD_S = 5.0  # sim s between logs of bad messages of one kind


@dataclass(frozen=True)
class BodyConfig:
    """The body's time-outs and distances (config/brain.yaml documents each)."""

    server_timeout_s: float = 60.0  # wall s to wait for the movement controller, at start and after it died
    confirm_distance_m: float = 0.3
    confirm_timeout_s: float = 4.0
    watch_timeout_s: float = 3.0
    reply_timeout_s: float = 6.0
    manual_timeout_s: float = 60.0
    double_checked_colours: tuple[str, ...] = DOUBLE_CHECKED_COLOURS
    confirmed_when_unsure: tuple[str, ...] = CONFIRMED_WHEN_UNSURE
    show_image_settle_s: float = 0.5
    measure_sightings: int = 3
    measure_timeout_s: float = 4.0
    measure_min_sightings: int = 2
    measure_agreement_m: float = 0.05
    measure_max_turn_rate: float = 0.3
    view_min_distance_m: float = 0.9
    seen_from_extra_m: float = 0.15
    task_timeout_s: dict[str, float] = field(default_factory=_task_timeouts)

    def task_timeout(self, kind: str) -> float:
        """Sim s before the brain cancels a movement task of `kind` (the controller's own are shorter)."""
        return float(self.task_timeout_s.get(kind, OTHER_TASK_TIMEOUT_S))


@dataclass(frozen=True)
class MovementGoal:
    """One task for the movement controller: the fields of an erazem_msgs/MovementTaskGoal."""

    kind: str  # localise | approach | fine_approach | wander | toss_coin | pick_ring | drop_ring | offer_ring
    label: str  # what it is for, in the logs
    pose: Pose2D = (0.0, 0.0, 0.0)  # map frame
    z: float = 0.0  # the object's height (toss_coin, pick_ring)


def other_wells(memory: Memory, obj: TrustedObject) -> list[tuple[float, float]]:
    """Where the trusted wells other than `obj` stand: the robot must keep clear of them."""
    return [o.xy for o in memory.objects("cylinder") if o.id != obj.id]


class RobotBody(ABC):
    """`brain.automaton.Body` on ports; each call blocks until its task ends (or times out).

    Ports (abstract: a subclass implements them): `now`, `sleep`, `stopping`, `log`, `robot_pose`,
    `pose_at`, the movement action (`send_task`, `task_ended`, `task_result`, `cancel_task`,
    `controller_up`, `wait_for_controller`), `say`, `publish_image`, `publish_prompt`,
    `call_forget`, `camera_view` and `published_topics`.
    """

    def __init__(self, memory: Memory, config: BodyConfig, arm: ArmPointConfig | None = None) -> None:
        self.memory = memory
        self.config = config
        self.arm = arm or ArmPointConfig()  # where the arm works from: brain.yaml's arm_points
        self.deadline = math.inf  # the mission's, set by Mission.run
        self.stats = TalkStats()
        self.grid: OccupancyGrid | None = None
        # raw wells and rings, to confirm them and to go back where they were seen from: a
        # mission's worth at the detectors' few per second
        self.sightings: deque[Sighting] = deque(maxlen=20000)
        self.replies: queue.Queue[Heard] = queue.Queue()  # what the listener heard
        self.typed: queue.Queue[str] = queue.Queue()  # what the operator typed
        self._view_config: ViewConfig | None = None
        self._bad_input_warned: dict[str, float] = {}  # complaint -> when it was last logged

    # ---- ports ------------------------------------------------------------------------------
    @abstractmethod
    def now(self) -> float:
        """The time now, sim s."""

    @abstractmethod
    def sleep(self, seconds: float) -> None:
        """Wait `seconds` of sim time."""

    @abstractmethod
    def stopping(self) -> bool:
        """Whether the node is shutting down."""

    @abstractmethod
    def log(self, text: str, warn: bool = False) -> None:
        """Log `text`, as a warning with `warn`."""

    @abstractmethod
    def robot_pose(self) -> Pose2D:
        """(x, y, yaw) of the base in the map."""

    @abstractmethod
    def pose_at(self, stamp: float) -> Pose2D | None:
        """(x, y, yaw) of the base in the map at sim time `stamp` (the latest known if tf has
        nothing then); None when tf knows none."""

    @abstractmethod
    def send_task(self, goal: MovementGoal) -> None:
        """Send `goal` to the movement controller, queued after the tasks it has."""

    @abstractmethod
    def task_ended(self, timeout_s: float) -> bool:
        """Wait up to `timeout_s` (sim s) for the task sent last; whether it has ended."""

    @abstractmethod
    def task_result(self) -> tuple[bool, str] | None:
        """(success, reason) of the task that ended, None when it ended without a result."""

    @abstractmethod
    def cancel_task(self) -> None:
        """Cancel the task sent last."""

    @abstractmethod
    def controller_up(self) -> bool:
        """Whether the movement controller is connected (it may die mid-task)."""

    @abstractmethod
    def wait_for_controller(self, timeout_s: float) -> bool:
        """Wait up to `timeout_s` for the movement controller; whether it came."""

    @abstractmethod
    def say(self, text: str) -> None:
        """Say `text` through the greeter."""

    @abstractmethod
    def publish_image(self, image: Any) -> None:
        """Show `image` (None: an empty image) to Gargamel."""

    @abstractmethod
    def publish_prompt(self, prompt: str) -> None:
        """Show the operator the question to answer."""

    @abstractmethod
    def call_forget(self, service: str, object_id: str) -> tuple[bool, str]:
        """Call a robustifier's forget `service`: (whether it answered, its reply or the error)."""

    @abstractmethod
    def camera_view(self) -> ViewConfig | None:
        """The camera's mount and vertical view as seen now; None when they are unknown."""

    @abstractmethod
    def published_topics(self) -> set[str]:
        """The topics that have a publisher now."""

    # ---- starting ---------------------------------------------------------------------------
    def wait_for_publishers(
        self,
        topics: list[str],
        timeout_s: float,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
        log_every_s: float = 15.0,
    ) -> list[str]:
        """Wait (wall time) until each of `topics` has a publisher; the topics still without one.

        A wander before the face recogniser has trained (minutes for a new world's gallery)
        would pass every face unrecognised, so the brain waits for every detector first; after
        `timeout_s` it starts anyway, with a warning."""
        end, logged = clock() + timeout_s, -math.inf
        missing = list(topics)
        while not self.stopping():
            published = self.published_topics()
            missing = [t for t in topics if t not in published]
            if not missing:
                return []
            if clock() > end:
                self.log(f"brain: starting although {', '.join(missing)} still have no publisher", True)
                return missing
            if clock() - logged >= log_every_s:
                logged = clock()
                self.log(f"brain: waiting for perception: {', '.join(missing)} (training?)")
            sleep(1.0)
        return missing

    # ---- what arrives ------------------------------------------------------------------------
    def on_detection(self, msg: Any) -> None:
        """A trusted object a robustifier sends (erazem_msgs/ObjectDetection)."""
        self._take(msg, lambda m: self.trust(trusted_object(m)), "detection")

    def on_glimpse(self, msg: Any) -> None:
        """A face candidate a robustifier sends but does not trust yet."""
        self._take(msg, lambda m: self.memory.glimpse(trusted_object(m), self.now()), "candidate")

    def on_raw_detection(self, msg: Any) -> None:
        """A detector's raw well or ring, kept to confirm trusted ones (a bad one confirms nothing)."""
        self._take(msg, self._keep_sighting, "")

    def _keep_sighting(self, msg: Any) -> None:
        """Keep a raw detection with where the base stood when its frame was taken."""
        seen = sighting(msg)
        pose, before = self.pose_at(seen.stamp), self.pose_at(seen.stamp - TURN_RATE_WINDOW_S)
        turn_rate = None
        if pose is not None and before is not None:
            turn_rate = turn_rate_between(pose[2], before[2])
        seen_from = None if pose is None else (pose[0], pose[1])
        self.sightings.append(replace(seen, seen_from=seen_from, turn_rate=turn_rate))

    def _take(self, msg: Any, use: Callable[[Any], object], what: str) -> None:
        """`use(msg)`; a message it refuses is logged as a bad `what` (or dropped without one),
        the same complaint at most once per BAD_INPUT_LOG_PERIOD_S."""
        try:
            use(msg)
        except (AttributeError, ValueError) as exc:
            text = f"brain: bad {what} ignored: {exc}"
            if what and self.now() - self._bad_input_warned.get(text, -math.inf) >= BAD_INPUT_LOG_PERIOD_S:
                self._bad_input_warned[text] = self.now()
                self.log(text, True)

    def trust(self, obj: TrustedObject) -> bool:
        """Store an object a robustifier trusts (it re-sends each one on every update); whether it
        is new, which is logged."""
        new = self.memory.update(obj)
        if new:
            self.log(f"brain: new trusted {obj.type} {obj.label or obj.colour} at ({obj.x:.2f}, {obj.y:.2f})")
        return new

    # ---- movement tasks ---------------------------------------------------------------------
    def run_task(self, goal: MovementGoal, found: Callable[[], bool] | None = None) -> TaskResult:
        """Send one task and wait for it; with `found`, cancel it as soon as found() is true.

        It ends by its own time-out (`task_timeout_s`) or at the mission's deadline, whichever
        comes first, and is sent again when the controller died and came back in time."""
        self.send_task(goal)
        limit, is_deadline = task_time_limit(self.now(), self.config.task_timeout(goal.kind), self.deadline)
        while not self.stopping():
            if not self.controller_up():
                if not self._controller_back(goal):
                    return TaskResult(
                        False, f"the movement controller went away during {goal.kind} '{goal.label}'"
                    )
                continue
            if self.task_ended(0.5):
                result = self.task_result()
                if result is None:
                    return TaskResult(False, f"{goal.kind} ended without a result")
                return TaskResult(*result)
            if found is not None and found():
                self.cancel_task()
                self.task_ended(5.0)
                return TaskResult(True, f"{goal.label} found while wandering")
            if self.now() > limit:
                self.cancel_task()
                if is_deadline:
                    return TaskResult(
                        False, f"the mission's time limit came during {goal.kind} '{goal.label}'"
                    )
                return TaskResult(False, f"{goal.kind} '{goal.label}' took longer than its time-out")
        return TaskResult(False, "shutting down")

    def _controller_back(self, goal: MovementGoal) -> bool:
        """The controller died mid-task (roslaunch respawns it): wait for it, then send the task again."""
        wait = self.config.server_timeout_s
        self.log(
            f"brain: the movement controller went away during {goal.kind}; waiting up to {wait:.0f} s", True
        )
        if not self.wait_for_controller(wait):
            return False
        self.log(f"brain: the movement controller is back; sending {goal.kind} '{goal.label}' again", True)
        self.send_task(goal)
        return True

    def localise(self) -> TaskResult:
        return self.run_task(MovementGoal("localise", "start"))

    def approach(self, pose: Pose2D, label: str) -> TaskResult:
        return self.run_task(MovementGoal("approach", label, pose))

    def fine_approach(self, pose: Pose2D, label: str) -> TaskResult:
        return self.run_task(MovementGoal("fine_approach", label, pose))

    def wander_until(self, found: Callable[[], bool], label: str) -> TaskResult:
        return self.run_task(MovementGoal("wander", label), found=found)

    def toss_coin(self, well: TrustedObject) -> TaskResult:
        return self.run_task(MovementGoal("toss_coin", f"{well.colour} well", (well.x, well.y, 0.0), well.z))

    def pick_ring(self, ring: TrustedObject) -> TaskResult:
        return self.run_task(MovementGoal("pick_ring", f"{ring.colour} ring", (ring.x, ring.y, 0.0), ring.z))

    def drop_ring(self) -> TaskResult:
        return self.run_task(MovementGoal("drop_ring", "refused ring"))

    def offer_ring(self) -> TaskResult:
        return self.run_task(MovementGoal("offer_ring", "ring for the woman faced"))

    # ---- looking ----------------------------------------------------------------------------
    def confirm(self, obj: TrustedObject, since: float) -> TaskResult:
        """Seen where it was trusted since `since`? Standing at it, wait up to confirm_timeout_s."""
        end = self.now() + self.config.confirm_timeout_s
        while True:
            seen, why = confirmation(list(self.sightings), obj, since, self.config.confirm_distance_m)
            if seen or self.now() >= end or self.stopping():
                self.log(f"brain: {obj.type} {obj.colour} {obj.id}: {why}")
                return TaskResult(seen, why)
            self.sleep(0.1)

    def measure(self, obj: TrustedObject, since: float) -> TaskResult:
        """Where the camera places `obj` now (value: (x, y)), from its sightings since `since`
        (the last seconds of the approach and standing at its end);
        standing still, wait up to measure_timeout_s for measure_sightings of them. At the
        time-out, measure_min_sightings that agree within measure_agreement_m do; with fewer the
        measurement fails and the trusted estimate stands."""
        cfg = self.config
        end = self.now() + cfg.measure_timeout_s
        while True:
            points = fresh_sightings(
                list(self.sightings),
                obj,
                since,
                cfg.confirm_distance_m,
                max_turn_rate=cfg.measure_max_turn_rate,
            )
            if len(points) >= cfg.measure_sightings or self.now() >= end or self.stopping():
                break
            self.sleep(0.1)
        apart = spread(points)
        agreeing = len(points) >= cfg.measure_min_sightings and apart <= cfg.measure_agreement_m
        if len(points) < cfg.measure_sightings and not agreeing:
            why = f"seen {len(points)} times from here, fewer than {cfg.measure_sightings}"
            if len(points) >= cfg.measure_min_sightings:
                why += f" and {100 * apart:.1f} cm apart"
            why += ": the trusted estimate stands"
            self.log(f"brain: {obj.type} {obj.colour} {obj.id}: {why}")
            return TaskResult(False, why)
        x, y = median_point(points)
        self.log(
            f"brain: {obj.type} {obj.colour} {obj.id} measured again from here: ({x:.3f}, {y:.3f}) from"
            f" {len(points)} sightings ({100 * apart:.1f} cm apart),"
            f" {100 * math.hypot(x - obj.x, y - obj.y):.1f} cm from the trusted ({obj.x:.3f}, {obj.y:.3f})"
        )
        return TaskResult(True, value=(x, y))

    def watch(self, found: Callable[[], bool], label: str, timeout_s: float | None = None) -> TaskResult:
        """Stand still until `found()`, at most `timeout_s` (default watch_timeout_s, sim s)."""
        end = self.now() + (self.config.watch_timeout_s if timeout_s is None else timeout_s)
        while not found() and self.now() < end and not self.stopping():
            self.sleep(0.1)
        seen = found()
        self.log(f"brain: watched {label}: {'found' if seen else 'not what is searched for'}")
        return TaskResult(seen, "" if seen else f"{label}: not what is searched for")

    def forget(self, obj: TrustedObject) -> None:
        """Tell the object's robustifier to drop it (else it would re-send it)."""
        service = f"/robustifier_{obj.type}s/forget"
        forgotten, message = self.call_forget(service, obj.id)
        if forgotten:
            self.log(f"brain: {service} forgets {obj.id}: {message}", True)
        else:
            self.memory.allow_again(obj.id)  # the robustifier still trusts it: its re-sends stand
            self.log(f"brain: could not make {service} forget {obj.id}: {message}", True)

    # ---- where to stand ---------------------------------------------------------------------
    def view_config(self) -> ViewConfig:
        """The camera's mount and view, read once; the Kinect's defaults while they are unknown."""
        if self._view_config is None:
            seen = self.camera_view()
            if seen is None:
                return ViewConfig(min_distance_m=self.config.view_min_distance_m)
            self._view_config = replace(seen, min_distance_m=self.config.view_min_distance_m)
        return self._view_config

    def view_point(self, obj: TrustedObject) -> TaskResult:
        """From where the camera sees `obj` whole (value: a pose); fails without a map or a free one."""
        if self.grid is None:
            return TaskResult(False, "no map yet")
        wells = other_wells(self.memory, obj)
        try:
            pose = viewing_point(
                (obj.x, obj.y, obj.z), obj.approach, self.grid, wells, self.view_config(), self.arm
            )
        except ArmPointError as exc:
            return TaskResult(False, str(exc))
        return TaskResult(True, value=pose)

    def _sight_distance(self, obj: TrustedObject) -> float:
        """The nearest a look at `obj` may stand: its viewing distance (the whole object inside the
        vertical view) and seen_from_extra_m for where the robot stops short, or the viewing points'
        least distance (a well's surface in the blind range), whichever is farther."""
        view = self.view_config()
        return max(viewing_distance(obj.z, view) + self.config.seen_from_extra_m, view.min_distance_m)

    def seen_from_point(self, obj: TrustedObject, besides: Pose2D | None = None) -> TaskResult:
        """A pose where the camera saw `obj` from (value: a pose facing it), the nearest to the
        robot that is free and over 0.3 m from `besides` (a view already tried); fails without
        a map or such a place."""
        if self.grid is None:
            return TaskResult(False, "no map yet")
        positions = seen_from_positions(list(self.sightings), obj, self.config.confirm_distance_m)
        try:
            pose = seen_from_view(
                obj.xy,
                positions,
                self.robot_pose()[:2],
                self.grid,
                other_wells(self.memory, obj),
                self.arm,
                None if besides is None else besides[:2],
                min_distance_m=self._sight_distance(obj),
            )
        except ArmPointError as exc:
            return TaskResult(False, f"{exc} ({len(positions)} places)")
        return TaskResult(True, value=pose)

    def _arm_point(
        self, function: Callable[..., Pose2D], obj: TrustedObject, tried: Sequence[Stand]
    ) -> TaskResult:
        if self.grid is None:
            return TaskResult(False, "no map yet")
        wells = other_wells(self.memory, obj)
        try:
            return TaskResult(True, value=function(obj.xy, obj.approach, self.grid, wells, self.arm, tried))
        except ArmPointError as exc:
            return TaskResult(False, str(exc))

    def approach_from_here(self, obj: TrustedObject) -> TaskResult:
        """`obj`'s approach pose, moved round it when the robot cannot drive to it from where it is
        (a well seen through a door it now shuts); the reason says how it was chosen."""
        if self.grid is None:
            return TaskResult(True, "no map yet", obj.approach)
        wells = other_wells(self.memory, obj) + ([obj.xy] if obj.type == "cylinder" else [])
        try:
            pose, how = approach_on_the_robots_side(
                obj.xy, obj.approach, self.robot_pose()[:2], self.grid, wells, obj.type, self.arm
            )
        except ArmPointError as exc:
            return TaskResult(False, str(exc), obj.approach)
        return TaskResult(True, how, pose)

    def toss_coin_point(self, well: TrustedObject, tried: Sequence[Stand] = ()) -> TaskResult:
        """The toss stand for `well`, another than those in `tried` (the arm failed there) if one fits."""
        return self._arm_point(toss_coin_point, well, tried)

    def pick_ring_point(self, ring: TrustedObject, tried: Sequence[Stand] = ()) -> TaskResult:
        """The pick-up stand for `ring`, another than those in `tried` if one fits."""
        return self._arm_point(pick_ring_point, ring, tried)

    # ---- talking ----------------------------------------------------------------------------
    def show_image(self, face: TrustedObject) -> None:
        """Show Gargamel the woman's face crop, and give the display time to show it."""
        if face.image is None:
            self.log(f"brain: no picture of {face.label} to show; showing an empty image", True)
        self.publish_image(face.image)
        self.sleep(self.config.show_image_settle_s)

    def _wait(self, inbox: queue.Queue, timeout_s: float) -> Any:
        """The next item of `inbox` within `timeout_s` sim s, else None."""
        end = self.now() + timeout_s
        while not self.stopping() and self.now() < end:
            try:
                return inbox.get(timeout=0.1)
            except queue.Empty:
                continue
        return None

    def _show_prompt(self, prompt: str) -> None:
        self.log(f"brain: operator, please answer on /speech/manual: {prompt}", True)
        self.publish_prompt(prompt)

    def ask(self, kind: str, person_id: str, first_try: bool) -> TaskResult:
        """One question of `kind` (brain.talk.converse); replies heard before it are dropped."""
        while not self.replies.empty():
            self.replies.get_nowait()
        result = converse(
            kind,
            self.say,
            lambda timeout: self._wait(self.replies, timeout),
            self._show_prompt,
            lambda timeout: self._wait(self.typed, timeout),
            self.config.reply_timeout_s,
            self.config.manual_timeout_s,
            first_try,
            self.stats,
            self.config.double_checked_colours,
            self.config.confirmed_when_unsure,
        )
        self.log(f"brain: asked {person_id} ({kind}): {result.reason}")
        return result
