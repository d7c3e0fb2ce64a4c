"""The match-maker's finite-state automaton (docs/brain.md), without ROS.

Ten working states and two final ones. Each state has one function that does
the state's work through a `Body` (the robot as the brain sees it: movement
tasks, speech, the picture display) and returns an outcome word; the
transition table `TRANSITIONS` alone says where each outcome leads. The two
"no" loops (Gargamel rejects her; she will not marry him) lead back to
FINDING_WOMAN with that woman excluded for good. Objects already trusted are
used at once: a FINDING_* state only wanders while what it needs is unknown;
a well or ring found gone from where it was trusted is forgotten, and its
FINDING_* state searches for it again.

`brain.body.RobotBody` implements `Body` (on ROS through nodes/brain_node.py);
the unit tests drive the automaton with a scripted fake body.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from enum import StrEnum
from typing import Any, Protocol

from brain.memory import Memory, Pose2D, TrustedObject
from movement.arm_points import Stand, stand_around


class State(StrEnum):
    FINDING_GARGAMEL = "FINDING_GARGAMEL"
    APPROACHING_GARGAMEL = "APPROACHING_GARGAMEL"
    FINDING_WOMAN = "FINDING_WOMAN"
    APPROACHING_WOMAN = "APPROACHING_WOMAN"
    APPROACHING_GARGAMEL_2 = "APPROACHING_GARGAMEL_2"
    FINDING_CYLINDER = "FINDING_CYLINDER"
    APPROACHING_CYLINDER = "APPROACHING_CYLINDER"
    FINDING_RING = "FINDING_RING"
    APPROACHING_RING = "APPROACHING_RING"
    APPROACHING_WOMAN_2 = "APPROACHING_WOMAN_2"
    DONE = "DONE"
    FAILED = "FAILED"


FINAL_STATES = (State.DONE, State.FAILED)

TRANSITIONS: dict[State, dict[str, State]] = {
    State.FINDING_GARGAMEL: {"found": State.APPROACHING_GARGAMEL, "missing": State.FAILED},
    State.APPROACHING_GARGAMEL: {
        "told": State.FINDING_WOMAN,
        "other_face": State.APPROACHING_GARGAMEL,
        "failed": State.FAILED,
    },
    State.FINDING_WOMAN: {"found": State.APPROACHING_WOMAN, "missing": State.FAILED},
    State.APPROACHING_WOMAN: {"told": State.APPROACHING_GARGAMEL_2, "failed": State.FINDING_WOMAN},
    State.APPROACHING_GARGAMEL_2: {
        "likes": State.FINDING_CYLINDER,
        "dislikes": State.FINDING_WOMAN,
        "failed": State.FAILED,
    },
    State.FINDING_CYLINDER: {
        "found": State.APPROACHING_CYLINDER,
        "already_tossed": State.FINDING_RING,
        "missing": State.FAILED,
    },
    State.APPROACHING_CYLINDER: {
        "tossed": State.FINDING_RING,
        "moved": State.FINDING_CYLINDER,
        "failed": State.FAILED,
    },
    State.FINDING_RING: {"found": State.APPROACHING_RING, "missing": State.FAILED},
    State.APPROACHING_RING: {
        "picked": State.APPROACHING_WOMAN_2,
        "moved": State.FINDING_RING,
        "failed": State.FAILED,
    },
    State.APPROACHING_WOMAN_2: {"yes": State.DONE, "no": State.FINDING_WOMAN, "failed": State.FAILED},
}


@dataclass
class TaskResult:
    """What a movement task or a conversation ended with."""

    success: bool
    reason: str = ""
    value: Any = None
    replied: bool = False  # a conversation that failed although the person answered (not unheard)


class Body(Protocol):
    """The robot as the automaton uses it; every call returns when the task has ended.

    `deadline` (sim s) is the mission's: `Mission.run` sets it, and no task may outlast it
    (task_time_limit), so a long wander cannot carry the mission past its time limit."""

    memory: Memory
    deadline: float

    def now(self) -> float: ...
    def robot_pose(self) -> Pose2D: ...
    def localise(self) -> TaskResult: ...
    def approach(self, pose: Pose2D, label: str) -> TaskResult: ...
    def fine_approach(self, pose: Pose2D, label: str) -> TaskResult: ...
    def confirm(self, obj: TrustedObject, since: float) -> TaskResult: ...
    def measure(self, obj: TrustedObject, since: float) -> TaskResult: ...
    def view_point(self, obj: TrustedObject) -> TaskResult: ...
    def seen_from_point(self, obj: TrustedObject, besides: Pose2D | None = None) -> TaskResult: ...
    def watch(self, found: Callable[[], bool], label: str, timeout_s: float | None = None) -> TaskResult: ...
    def forget(self, obj: TrustedObject) -> None: ...
    def wander_until(self, found: Callable[[], bool], label: str) -> TaskResult: ...
    def approach_from_here(self, obj: TrustedObject) -> TaskResult: ...
    def toss_coin_point(self, well: TrustedObject, tried: Sequence[Stand] = ()) -> TaskResult: ...
    def pick_ring_point(self, ring: TrustedObject, tried: Sequence[Stand] = ()) -> TaskResult: ...
    def toss_coin(self, well: TrustedObject) -> TaskResult: ...
    def pick_ring(self, ring: TrustedObject) -> TaskResult: ...
    def drop_ring(self) -> TaskResult: ...
    def offer_ring(self) -> TaskResult: ...
    def ask(self, kind: str, person_id: str, first_try: bool) -> TaskResult: ...
    def show_image(self, face: TrustedObject) -> None: ...
    def say(self, text: str) -> None: ...
    def log(self, text: str, warn: bool = False) -> None: ...


def moved_key(target: TrustedObject, missed: bool = False) -> str:
    """Key of `Mission.moved`: objects are counted by kind and colour, not by id; arm tasks
    that failed at an object (`missed`) have a count of their own."""
    return f"{target.type}:{target.colour}" + (":missed" if missed else "")


def task_time_limit(now: float, timeout_s: float, deadline: float) -> tuple[float, bool]:
    """(sim time a task started at `now` must end by, whether that is the mission's deadline)."""
    own = now + timeout_s
    return (deadline, True) if deadline < own else (own, False)


@dataclass(frozen=True)
class MissionConfig:
    """Brain parameters (config/brain.yaml documents each)."""

    time_limit_s: float = 900.0
    nudge_distance_m: float = 0.25  # a person who does not answer: step this much closer and ask again
    wander_passes: int = 2  # full exploration tours before a missing object is given up
    max_moved: int = 2  # times an object may be found gone before it is trusted without looking
    max_missed: int = 2  # failed arm tasks at an object (a missed pick) before the mission fails
    measure_by_sight: bool = True  # measure a well or ring again from its approach point before the arm
    measure_lookback_s: float = 4.0  # sim s before arriving whose sightings count too (a ring 0.8 m up
    # leaves the camera's view in the last half metre)
    # kinds that, seen too few times from the approach point, are measured from their viewing point
    # (a ring 0.8 m up is out of view nearer than 1.4 m; a well nearer than 0.9 m is rarely detected)
    measure_from_view: tuple[str, ...] = ("ring", "cylinder")
    max_unanswered: int = 2  # conversations a woman may leave unanswered (faces asked as Gargamel in vain)
    unknown_colours: tuple[str, ...] = ("", "unknown")  # colour labels that say nothing yet
    unknown_faces: tuple[str, ...] = ("", "unknown")  # face labels that say nothing yet
    glimpse_max_age_s: float = 6.0  # a face candidate not re-sent for this long was trusted or dropped
    glimpse_watch_s: float = 6.0  # sim s to watch a glimpsed face from its approach point
    remeasure_watch_s: float = 8.0  # sim s to watch an object with no safe arm point, forgotten, from afar
    step_back_max_off_m: float = 0.6  # the arm task's step back goes to where the approach ended, when
    # that is this near the approach point (the planner moves a goal in a corner up to 0.5 m)


@dataclass
class Mission:
    """Runs the automaton from FINDING_GARGAMEL to DONE or FAILED."""

    body: Body
    config: MissionConfig = field(default_factory=MissionConfig)
    on_state: Callable[[State, str], None] = lambda state, reason: None
    state: State = State.FINDING_GARGAMEL
    reason: str = ""
    woman: str | None = None  # the woman the mission is working for
    history: list[tuple[float, State, str]] = field(default_factory=list)
    localised: bool = False
    moved: dict[str, int] = field(default_factory=dict)  # "type:colour" -> times it was found gone
    missed_stands: dict[str, list[Stand]] = field(default_factory=dict)  # "type:colour" -> stands
    # (bearing, distance from the object) the arm failed from: the next try stands elsewhere
    unanswered: dict[str, int] = field(default_factory=dict)  # person id -> conversations unanswered
    inspected: set[str] = field(default_factory=set)  # ids of uncoloured objects and glimpses looked at
    deadline: float = math.inf  # sim time the mission is given up at: set by `run`, or by progress.resume

    @property
    def memory(self) -> Memory:
        return self.body.memory

    def run(self) -> State:
        """Step until a final state; returns it (`reason` says why)."""
        if math.isfinite(self.deadline):  # a restarted brain: the saved state, the old deadline
            self._enter(self.state, "resumed after a restart of the brain")
        else:
            self.deadline = self.body.now() + self.config.time_limit_s
            self._enter(self.state, "mission started")
        self.body.deadline = self.deadline
        while self.state not in FINAL_STATES:
            self.step()
        return self.state

    def step(self) -> None:
        """Run the current state's function and follow the transition table."""
        if self.body.now() > self.deadline:
            self._enter(
                State.FAILED, f"time limit of {self.config.time_limit_s:.0f} s reached in {self.state.value}"
            )
            return
        outcome, reason = STATE_FUNCTIONS[self.state](self)
        table = TRANSITIONS[self.state]
        if outcome not in table:
            raise KeyError(f"state {self.state.value} returned {outcome!r}, not one of {sorted(table)}")
        self._enter(table[outcome], reason)

    def _enter(self, state: State, reason: str) -> None:
        self.state, self.reason = state, reason
        self.history.append((self.body.now(), state, reason))
        self.on_state(state, reason)

    # ---- helpers -------------------------------------------------------------
    def _wander_for(
        self,
        found: Callable[[], bool],
        what: str,
        inspect: str | None = None,
        may_be: Callable[[str], bool] | None = None,
    ) -> tuple[bool, str]:
        """Explore until `found()` (True at once if already known); (found, why not). A new
        mission's robot first turns on the spot for the localiser (`localise`).

        Before each tour and after the last: with `inspect` (an object type), trusted
        objects of that type whose colour is still unknown are looked at from their
        approach points; with `may_be` (which face labels may be the one searched for),
        so are faces glimpsed but not yet trusted."""
        if not self.localised:  # a new mission's first search, whichever state it starts in
            self.localised = True
            if not self.body.localise().success:
                self.body.say("I could not turn around to find my bearings; I go on anyway.")
        last = ""
        for _ in range(self.config.wander_passes):
            if found():
                return True, ""
            if inspect is not None and self._inspect_uncoloured(inspect, found):
                return True, ""
            if may_be is not None and self._look_at_glimpses(may_be, found):
                return True, ""
            result = self.body.wander_until(found, what)
            if found():
                return True, ""
            last = result.reason
        if inspect is not None and self._inspect_uncoloured(inspect, found):
            return True, ""  # seen on the last tour, not yet looked at
        if may_be is not None and self._look_at_glimpses(may_be, found):
            return True, ""
        return False, f"{what} not found after {self.config.wander_passes} exploration tours ({last})"

    def _inspect_uncoloured(self, object_type: str, found: Callable[[], bool]) -> bool:
        """Stand at each trusted `object_type` of unknown colour until `found()` or a look's time-out.

        Detectors leave a colour unknown when they saw the object only while the camera
        moved (RGB out of step with depth would colour it with the wall behind); from a
        still camera the colour comes, and the object may be the one searched for."""
        unknown = [
            obj
            for obj in self.memory.objects(object_type)
            if obj.colour in self.config.unknown_colours and obj.id not in self.inspected
        ]
        for obj in unknown:
            self.inspected.add(obj.id)
            label = f"the {object_type} {obj.id} of unknown colour"
            point = self.body.view_point(obj)
            if self.body.approach(point.value if point.success else obj.approach, label).success:
                self.body.watch(found, label)
            if found():
                return True
        return False

    def _next_glimpse(self, may_be: Callable[[str], bool]) -> TrustedObject | None:
        """The nearest face not yet looked at that may be the one searched for: a candidate
        (glimpsed, never trusted) whose label may be it or says nothing yet, or a trusted face
        still unnamed (gen_1000: Gargamel trusted as `unknown` at 27 s, named at 90 s, while the
        robot toured past him; from his approach point, still, the name comes)."""
        unknown = self.config.unknown_faces
        glimpses = [
            g
            for g in self.memory.glimpses("face", self.body.now(), self.config.glimpse_max_age_s)
            if g.id not in self.inspected and (g.label in unknown or may_be(g.label))
        ]
        glimpses += [
            f for f in self.memory.objects("face") if f.label in unknown and f.id not in self.inspected
        ]
        x, y, _ = self.body.robot_pose()
        return min(glimpses, key=lambda g: math.hypot(g.approach[0] - x, g.approach[1] - y), default=None)

    def _look_at_glimpses(self, may_be: Callable[[str], bool], found: Callable[[], bool]) -> bool:
        """Stand in front of each face glimpsed but never trusted, or trusted but unnamed, until
        `found()`.

        A face passed while the robot turned or drove may give too few detections to be
        trusted or named; from its approach point, still, the camera sees it long enough."""
        while (glimpse := self._next_glimpse(may_be)) is not None:
            self.inspected.add(glimpse.id)
            label = f"the face glimpsed at ({glimpse.x:.2f}, {glimpse.y:.2f})"
            if self.body.approach(glimpse.approach, label).success:
                self.body.watch(found, label, self.config.glimpse_watch_s)
            if found():
                return True
        return False

    def _talk_to(
        self,
        face: TrustedObject,
        kind: str,
        label: str,
        before_asking: Callable[[], TaskResult | None] = lambda: None,
        retry_silence: bool = True,
    ) -> TaskResult:
        """Approach a person and ask. If nobody answers (silence, not a reply the robot could not
        understand), ask again from a step closer, then once more after walking to the approach
        point afresh (not with `retry_silence` False: the caller has another face to try).
        `before_asking` runs once the robot
        faces the person (show a picture, offer the ring); a failed TaskResult from it ends
        the talk with its reason.

        The fresh walk is for a robot whose estimate was wrong at the first approach (kidnapped,
        or drifted): the localiser has found it again since, and a nudge from a wrong place
        stays wrong."""
        moved = self.body.approach(face.approach, label)
        if not moved.success:
            return TaskResult(False, f"could not reach {label}: {moved.reason}")
        prepared = before_asking()
        if prepared is not None and not prepared.success:
            return TaskResult(False, prepared.reason)
        answer = self.body.ask(kind, face.label, first_try=True)
        if answer.success:
            return answer
        if answer.replied:
            # the person heard and answered, but not so that the robot understood: a step closer
            # does not help, and every further question is one more chance to mishear her
            return TaskResult(False, f"{label} was not understood ({answer.reason})", replied=True)
        if not retry_silence:
            return TaskResult(False, f"{label} did not answer ({answer.reason})")
        x, y, yaw = face.approach
        d = self.config.nudge_distance_m
        nudged = (x + d * math.cos(yaw), y + d * math.sin(yaw), yaw)
        retries = (
            ("from closer", lambda: self.body.fine_approach(nudged, f"{label} (closer)")),
            ("after a fresh approach", lambda: self.body.approach(face.approach, f"{label} (again)")),
        )
        heard = [f"at first: {answer.reason}"]
        for where, move in retries:
            moved = move()
            if not moved.success:
                heard.append(f"{where}: could not get there ({moved.reason})")
                continue
            answer = self.body.ask(kind, face.label, first_try=False)
            if answer.success:
                return answer
            heard.append(f"{where}: {answer.reason}")
        return TaskResult(False, f"{label} did not answer ({'; '.join(heard)})")

    def _arm_task_at(
        self,
        target: TrustedObject,
        arm_point: Pose2D,
        label: str,
        point_name: str,
        arm_task: Callable[[TrustedObject], TaskResult],
        point_for: Callable[[TrustedObject], TaskResult] | None = None,
    ) -> TaskResult:
        """Approach `target`, see that it is still there, measure it again from there, fine-approach
        its arm point, run the arm task, step back out.

        The last centimetres are by sight: standing at the approach point, the object's fresh
        sightings place it in the frame the fine approach is about to drive in, and `point_for`
        gives the arm point for that place. Too few sightings there (a ring above the view), an
        object of the kinds in `measure_from_view` is measured from its viewing point and the
        robot comes back; the trusted estimate's arm point, `arm_point`, stands when that sees
        too few too or no point fits the fresh place.

        The first step that fails ends it and its result is returned (the caller says why);
        a target found gone fails with value "moved" and is counted in `moved`: after
        `max_moved` such finds its kind and colour is trusted without looking. A failed arm
        task (a pick whose hook reads empty: the ring was missed) steps back too and fails
        with value "arm": the robot stood where the estimate said, so the estimate is off; the
        stand is kept in `missed_stands`, and the next try stands elsewhere around the object.
        A fine approach that fails (refused: its straight line from the approach point passes
        too close to the object measured by sight, 10 cm from its trusted place after a kidnap)
        steps back and fails with value "no_room", as an estimate with no arm point does."""
        since = self.body.now()
        key = moved_key(target)
        by_sight = {"target": target, "point": arm_point, "arrived": since}

        def approach() -> TaskResult:
            result = self.body.approach(target.approach, label)
            by_sight["arrived"] = self.body.now()
            by_sight["stood"] = self._step_back_pose(target.approach, self.body.robot_pose())
            return result

        def measure_by_sight() -> TaskResult:
            seen = self.body.measure(target, by_sight["arrived"] - self.config.measure_lookback_s)
            if not seen.success and target.type in self.config.measure_from_view:
                seen = self._measure_from_view(target, label)
                by_sight["stood"] = self._step_back_pose(target.approach, self.body.robot_pose())
            if seen.success and point_for is not None:
                seen_target = replace(target, x=seen.value[0], y=seen.value[1])
                point = point_for(seen_target)
                if point.success:
                    by_sight.update(target=seen_target, point=point.value)
            return TaskResult(True, seen.reason)  # too few sightings: the trusted estimate stands

        steps = [approach]
        if self.moved.get(key, 0) < self.config.max_moved:
            steps.append(lambda: self._still_there(target, since))
        if self.config.measure_by_sight:
            steps.append(measure_by_sight)

        def fine_approach() -> TaskResult:
            return self.body.fine_approach(by_sight["point"], f"{label} ({point_name})")

        steps += [fine_approach, lambda: arm_task(by_sight["target"])]
        for step in steps:
            result = step()
            if result.value == "moved":
                self.moved[key] = self.moved.get(key, 0) + 1
            if not result.success and step is fine_approach:
                self._step_back(by_sight["stood"], label)
                return TaskResult(False, result.reason, value="no_room")
            if not result.success and step is steps[-1]:
                stand = stand_around(by_sight["target"].xy, by_sight["point"][:2])
                self.missed_stands.setdefault(key, []).append(stand)
                self.body.log(
                    f"brain: the arm failed standing {stand[1]:.2f} m from the {label} at "
                    f"{math.degrees(stand[0]):.0f} deg; the next try stands elsewhere"
                )
                self._step_back(by_sight["stood"], label)
                return TaskResult(False, result.reason, value="arm")
            if not result.success:
                return result
        self._step_back(by_sight["stood"], label)
        return result

    def _still_there(self, target: TrustedObject, since: float) -> TaskResult:
        """Whether the camera saw `target` where it was trusted on the way to it (or standing there).

        If not, it looks once more from the viewing point (a ring 0.8 m up is above the view from
        its approach point), and if that sees nothing, from the nearest place the camera saw it
        from before (a ring whose hole faces a wall near it is read only from far off its axis:
        gen_1036); then it comes back. Only when neither sees it is the object forgotten as
        moved: with no viewing point, one look from where it was seen from is no evidence
        (gen_1076, gen_1077: a ring over a block in a 1 m corridor, read once from behind its
        block, was not read from there again, and was forgotten though it hung there), and the
        estimate stands. Where no point sees it (a ring in a corridor narrower than the viewing
        distance) the camera could not have seen it on the way either: not seeing it is no sign
        that it has gone, and the estimate stands (a pick that misses is measured again, as any
        miss)."""
        seen = self.body.confirm(target, since)
        if seen.success:
            return seen
        label = f"the {target.colour} {target.type} {target.id}"
        view = self.body.view_point(target)
        if view.success:
            seen = self._look_from(view.value, target, since, label)
            if seen.success:
                return self._back_from_view(target, label, seen)
        again = self.body.seen_from_point(target, view.value if view.success else None)
        if again.success:
            seen = self._look_from(again.value, target, since, label)
            if seen.success:
                return self._back_from_view(target, label, seen)
        if not view.success:
            if not again.success:
                self.body.log(
                    f"brain: {label}: {seen.reason}, and no point sees it ({view.reason}; {again.reason});"
                    " going on with its estimate"
                )
                return TaskResult(True, f"{seen.reason}; no point sees it, the estimate stands")
            self.body.log(
                f"brain: {label}: {seen.reason}; with no viewing point ({view.reason}) one look from where"
                " it was seen from is no evidence: going on with its estimate"
            )
            return self._back_from_view(
                target, label, TaskResult(True, f"{seen.reason}; the estimate stands")
            )
        self._forget(target)
        return TaskResult(False, seen.reason, value="moved")

    def _measure_from_view(self, target: TrustedObject, label: str) -> TaskResult:
        """Measure `target` standing at its viewing point, then come back to its approach point.

        For an object its approach point saw too few times: a ring 0.8 m up leaves the Kinect's
        view 1.4 m out, so on an approach that turned at the end the camera never saw it in its
        last seconds (8 of 13 ring picks of the sweep's last runs; every well was measured, but
        with depth stamped late a well seen in turns and once standing was not, gen_1072).
        Fails, and the trusted estimate stands, when there is no viewing point, the drive there
        fails or the camera sees it too few times there; the robot comes back either way."""
        view = self.body.view_point(target)
        if not view.success:
            return TaskResult(False, f"no viewing point to measure it from: {view.reason}")
        self.body.log(f"brain: measuring the {label} {target.id} from its viewing point")
        if not self.body.approach(view.value, f"a view of the {label} to measure it").success:
            seen = TaskResult(False, f"could not reach a view of the {label}")
        else:  # its last seconds count, as at the approach point: standing, the ring detector
            # processes one frame a second (its view gate); turning to face it, every frame
            seen = self.body.measure(target, self.body.now() - self.config.measure_lookback_s)
        return self._back_from_view(target, label, seen)

    def _look_from(self, view: Pose2D, target: TrustedObject, since: float, label: str) -> TaskResult:
        """Drive to `view` and look for `target` there (fails when the drive does)."""
        if not self.body.approach(view, f"a view of {label}").success:
            return TaskResult(False, f"could not reach a view of {label}")
        return self.body.confirm(target, since)

    def _back_from_view(self, target: TrustedObject, label: str, seen: TaskResult) -> TaskResult:
        """Back to `target`'s approach point after a view confirmed or measured it; `seen` when
        the drive back succeeds."""
        back = self.body.approach(target.approach, label)
        return seen if back.success else TaskResult(False, f"could not get back to {label}: {back.reason}")

    def _measure_again(self, target: TrustedObject, why: str, missed: bool = False) -> tuple[str, str]:
        """No safe arm point for `target`, or the arm task failed at it: forget it and look at
        it afresh from its viewing point (and, if that sees nothing, from where the camera saw
        it before).

        In a valid world every well and ring can be reached, so an estimate that leaves no
        room for the robot is off (gen_2, odometry drift x3: a corner ring trusted 11 cm
        towards the corner's other wall), and so is one the hook missed from the pick-up
        point it gave. The fresh detections give a new estimate; the
        FINDING state takes it, or tours for it. Counted in `moved` with finds of it gone
        (arm tasks that failed, `missed`, on their own): after `max_moved` (`max_missed`)
        the mission fails with `why`."""
        key = moved_key(target, missed)
        label = f"the {target.colour} {target.type}"
        if self.moved.get(key, 0) >= (self.config.max_missed if missed else self.config.max_moved):
            return "failed", why
        self.moved[key] = self.moved.get(key, 0) + 1
        view = self.body.view_point(target)
        self._forget(target)
        if not (view.success and self._watch_from(view.value, target, label)):
            again = self.body.seen_from_point(target, view.value if view.success else None)
            if again.success:
                self._watch_from(again.value, target, label)
        return "moved", f"{why}; the estimate must be off: measuring {label} again"

    def _watch_from(self, view: Pose2D, target: TrustedObject, label: str) -> bool:
        """Drive to `view` and watch until `target`'s kind and colour is trusted again; whether it was."""
        if not self.body.approach(view, f"a view of {label}").success:
            return False
        return self.body.watch(
            lambda: self.memory.of_colour(target.type, target.colour) is not None,
            f"{label} measured again",
            self.config.remeasure_watch_s,
        ).success

    def _tried_stands(self, target: TrustedObject) -> list[Stand]:
        """The stands around `target`'s kind and colour the arm already failed from."""
        return self.missed_stands.get(moved_key(target), [])

    def _forget(self, target: TrustedObject) -> None:
        """Drop `target` from memory and from its robustifier (which would otherwise re-send it)."""
        self.memory.forget(target.id)
        self.body.forget(target)

    def _step_back_pose(self, approach: Pose2D, arrived: Pose2D) -> Pose2D:
        """Where the step back after the arm goes: where the approach ended, which the planner
        found room for. An approach point in a corner is too close to the walls, and the
        planner stops at the nearest reachable pose instead; backing out to the approach point
        itself drove the base into the wall for 8 s (gen_1031's black ring). A pose farther off
        than step_back_max_off_m is not that (no pose from tf), and the approach point stands."""
        off = math.hypot(arrived[0] - approach[0], arrived[1] - approach[1])
        return arrived if off <= self.config.step_back_max_off_m else approach

    def _step_back(self, stand: Pose2D, label: str) -> None:
        """Back straight out to `stand` (where the approach ended): the arm points stand closer to
        the object than the planner lets a robot start from, so the next /move_base goal would
        begin 'blocked'."""
        result = self.body.fine_approach(stand, f"back from the {label}")
        if not result.success:
            self.body.say(f"I could not step back from the {label}; I try to go on.")

    def _colour(self) -> str:
        return self.memory.favourite_colours[self.woman]

    # ---- states ----------------------------------------------------------------
    def finding_gargamel(self) -> tuple[str, str]:
        gargamel = self.memory.gargamel_id()
        ok, why = self._wander_for(
            lambda: self.memory.gargamel() is not None, "Gargamel", may_be=lambda label: label == gargamel
        )
        return ("found", "Gargamel's face is trusted") if ok else ("missing", why)

    def approaching_gargamel(self) -> tuple[str, str]:
        gargamel = self.memory.gargamel()
        answer = self._talk_to(
            gargamel, "preferences", "Gargamel", retry_silence=not self._other_faces_of(gargamel)
        )
        if not answer.success:
            return self._gargamel_elsewhere(
                gargamel, answer, f"Gargamel's preferences unknown: {answer.reason}"
            )
        prefs = answer.value
        self.memory.preferences = (prefs.hair_colour, prefs.hairstyle)
        return "told", f"Gargamel likes {prefs.hairstyle} {prefs.hair_colour} hair"

    def _gargamel_elsewhere(self, face: TrustedObject, answer: TaskResult, why: str) -> tuple[str, str]:
        """Nobody answered at `face` (or it could not be reached): when another face is trusted
        as Gargamel, this one is forgotten and that one asked; else the mission fails with `why`.

        A face nobody answers for may be misnamed: on gen_1072 woman_4 was trusted as Gargamel
        0.3 m beside her, first, and three asks there ended the mission while the real one,
        trusted a second later, was never asked. One who answered but was not understood is
        there: no other face is tried. At most max_unanswered faces go unanswered."""
        others = self._other_faces_of(face)
        self.unanswered[face.label] = self.unanswered.get(face.label, 0) + 1
        if answer.replied or not others or self.unanswered[face.label] >= self.config.max_unanswered:
            return "failed", why
        self._forget(face)
        nearest = self.memory.gargamel()
        return (
            "other_face",
            f"{why}; asking the other face trusted as Gargamel, at ({nearest.x:.2f}, {nearest.y:.2f})",
        )

    def _other_faces_of(self, face: TrustedObject) -> list[TrustedObject]:
        """The other trusted faces with `face`'s label while fewer than max_unanswered faces of it
        went unanswered: a silent face gives way to them at once (gen_1072 depth-late: a false
        Gargamel's two retries and their operator waits cost 2 sim minutes)."""
        if self.unanswered.get(face.label, 0) + 1 >= self.config.max_unanswered:
            return []
        return [o for o in self.memory.objects("face") if o.label == face.label and o.id != face.id]

    def finding_woman(self) -> tuple[str, str]:
        if not self.memory.candidate_women():
            hair = " ".join(reversed(self.memory.preferences or ("?", "?")))
            excluded = "; ".join(f"{k}: {v}" for k, v in self.memory.excluded_women.items()) or "none"
            return "missing", f"no woman with {hair} hair is left (excluded: {excluded})"

        def known() -> bool:
            return self.memory.nearest_known_candidate(self.body.robot_pose()[:2]) is not None

        ok, why = self._wander_for(
            known, "a woman who matches", may_be=lambda label: label in self.memory.candidate_women()
        )
        if not ok:
            return "missing", why
        self.woman = self.memory.nearest_known_candidate(self.body.robot_pose()[:2]).label
        return "found", f"{self.woman} matches and is the nearest such woman"

    def approaching_woman(self) -> tuple[str, str]:
        face = self.memory.person(self.woman)
        if self.woman in self.memory.favourite_colours:
            return "told", f"{self.woman}'s favourite colour is already known"
        answer = self._talk_to(face, "colour", self.woman)
        if not answer.success:
            self.unanswered[self.woman] = self.unanswered.get(self.woman, 0) + 1
            if self.unanswered[self.woman] >= self.config.max_unanswered:
                self.memory.exclude(self.woman, answer.reason)
            return "failed", answer.reason
        self.memory.favourite_colours[self.woman] = answer.value
        return "told", f"{self.woman}'s favourite colour is {answer.value}"

    def approaching_gargamel_2(self) -> tuple[str, str]:
        gargamel = self.memory.gargamel()
        woman = self.memory.person(self.woman)
        answer = self._talk_to(
            gargamel, "judge", "Gargamel", before_asking=lambda: self.body.show_image(woman)
        )
        if not answer.success:
            return "failed", f"Gargamel did not judge {self.woman}: {answer.reason}"
        if answer.value:
            return "likes", f"Gargamel likes {self.woman}"
        self.memory.exclude(self.woman, "Gargamel does not like her")
        return "dislikes", f"Gargamel does not like {self.woman}"

    def _let_go_of_a_ring_not(self, colour: str) -> str | None:
        """Drop a held ring of another colour than `colour` (before a toss, or another pick);
        None when the arm is free or holds the right one, else why it could not let go."""
        if self.memory.held_ring is None or self.memory.held_ring == colour:
            return None
        result = self.body.drop_ring()
        if not result.success:
            return f"cannot let go of the {self.memory.held_ring} ring: {result.reason}"
        self.memory.held_ring = None
        return None

    def finding_cylinder(self) -> tuple[str, str]:
        colour = self._colour()
        if (stuck := self._let_go_of_a_ring_not(colour)) is not None:
            return "missing", stuck
        if self.memory.coin_tossed_for == colour:
            return "already_tossed", f"a coin is already in the {colour} well"
        ok, why = self._wander_for(
            lambda: self.memory.of_colour("cylinder", colour) is not None, f"the {colour} well", "cylinder"
        )
        return ("found", f"the {colour} well is trusted") if ok else ("missing", why)

    def _from_here(self, obj: TrustedObject) -> TrustedObject:
        """`obj` with an approach pose the robot can drive to from where it stands: the detector's
        lies on the side the object was seen from, which the object may shut off
        (body.approach_from_here)."""
        moved = self.body.approach_from_here(obj)
        if not moved.success:
            self.body.log(f"brain: the {obj.colour} {obj.type}'s approach point stands: {moved.reason}", True)
            return obj
        if moved.value == obj.approach:
            return obj
        self.body.log(f"brain: the {obj.colour} {obj.type}: {moved.reason}")
        return replace(obj, approach=moved.value)

    def approaching_cylinder(self) -> tuple[str, str]:
        well = self._from_here(self.memory.of_colour("cylinder", self._colour()))
        point = self.body.toss_coin_point(well, self._tried_stands(well))
        if not point.success:
            return self._measure_again(
                well, f"no safe place to toss a coin into the {well.colour} well: {point.reason}"
            )
        result = self._arm_task_at(
            well,
            point.value,
            f"{well.colour} well",
            "toss point",
            self.body.toss_coin,
            lambda seen: self.body.toss_coin_point(seen, self._tried_stands(seen)),
        )
        if result.value == "moved":
            return (
                "moved",
                f"the {well.colour} well is not where it was trusted ({result.reason}); searching again",
            )
        if result.value == "no_room":
            return self._measure_again(
                well, f"could not reach the toss point of the {well.colour} well: {result.reason}"
            )
        if result.value == "arm":
            return self._measure_again(
                well, f"coin toss into the {well.colour} well failed: {result.reason}", missed=True
            )
        if not result.success:
            return "failed", f"coin toss into the {well.colour} well failed: {result.reason}"
        self.memory.coin_tossed_for = well.colour
        return "tossed", f"coin tossed into the {well.colour} well"

    def finding_ring(self) -> tuple[str, str]:
        colour = self._colour()
        if (stuck := self._let_go_of_a_ring_not(colour)) is not None:
            return "missing", stuck
        ok, why = self._wander_for(
            lambda: self.memory.of_colour("ring", colour) is not None, f"the {colour} ring", "ring"
        )
        return ("found", f"the {colour} ring is trusted") if ok else ("missing", why)

    def approaching_ring(self) -> tuple[str, str]:
        colour = self._colour()
        if self.memory.held_ring == colour:
            return "picked", f"the {colour} ring is already in the arm"
        ring = self._from_here(self.memory.of_colour("ring", colour))
        point = self.body.pick_ring_point(ring, self._tried_stands(ring))
        if not point.success:
            return self._measure_again(ring, f"no safe place to pick up the {colour} ring: {point.reason}")
        result = self._arm_task_at(
            ring,
            point.value,
            f"{colour} ring",
            "pick-up point",
            self.body.pick_ring,
            lambda seen: self.body.pick_ring_point(seen, self._tried_stands(seen)),
        )
        if result.value == "moved":
            return (
                "moved",
                f"the {colour} ring is not where it was trusted ({result.reason}); searching again",
            )
        if result.value == "no_room":
            return self._measure_again(
                ring, f"could not reach the pick-up point of the {colour} ring: {result.reason}"
            )
        if result.value == "arm":
            return self._measure_again(
                ring, f"picking up the {colour} ring failed: {result.reason}", missed=True
            )
        if not result.success:
            return "failed", f"picking up the {colour} ring failed: {result.reason}"
        self.memory.held_ring = colour
        return "picked", f"the {colour} ring is in the arm"

    def _offer_ring(self) -> TaskResult:
        """Hold the ring out to the woman the robot now faces: handing it over is an act (the
        ring is hers only if she says yes; a refused one stays in the arm)."""
        offered = self.body.offer_ring()
        if not offered.success:
            return TaskResult(False, f"could not offer the {self.memory.held_ring} ring: {offered.reason}")
        return offered

    def approaching_woman_2(self) -> tuple[str, str]:
        face = self.memory.person(self.woman)
        answer = self._talk_to(face, "marry", self.woman, before_asking=self._offer_ring)
        if not answer.success:
            return "failed", f"{self.woman} did not say whether she will marry Gargamel: {answer.reason}"
        if answer.value:
            return "yes", f"{self.woman} will marry Gargamel"
        self.memory.exclude(self.woman, "she will not marry Gargamel")
        # Her ring stays in the arm: the next woman may like the same colour, and a dropped ring
        # lies on the floor where it cannot be picked again (gen_1: two women like black). It is
        # let go before a toss or a pick for a woman who likes another colour.
        return "no", f"{self.woman} will not marry Gargamel"


STATE_FUNCTIONS: dict[State, Callable[[Mission], tuple[str, str]]] = {
    State.FINDING_GARGAMEL: Mission.finding_gargamel,
    State.APPROACHING_GARGAMEL: Mission.approaching_gargamel,
    State.FINDING_WOMAN: Mission.finding_woman,
    State.APPROACHING_WOMAN: Mission.approaching_woman,
    State.APPROACHING_GARGAMEL_2: Mission.approaching_gargamel_2,
    State.FINDING_CYLINDER: Mission.finding_cylinder,
    State.APPROACHING_CYLINDER: Mission.approaching_cylinder,
    State.FINDING_RING: Mission.finding_ring,
    State.APPROACHING_RING: Mission.approaching_ring,
    State.APPROACHING_WOMAN_2: Mission.approaching_woman_2,
}
