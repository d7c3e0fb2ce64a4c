"""The brain's automaton, driven by a scripted fake body: every transition, both loops, memory."""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field, replace

import pytest

from brain.automaton import (
    STATE_FUNCTIONS,
    TRANSITIONS,
    Mission,
    MissionConfig,
    State,
    TaskResult,
    task_time_limit,
)
from brain.memory import GalleryPerson, Memory, TrustedObject


@dataclass(frozen=True)
class Prefs:
    hair_colour: str
    hairstyle: str


GALLERY = [
    GalleryPerson("gargamel", "gargamel"),
    GalleryPerson("woman_1", "woman", "dark", "long"),
    GalleryPerson("woman_2", "woman", "dark", "long"),
    GalleryPerson("woman_3", "woman", "dark", "long"),
    GalleryPerson("woman_4", "woman", "bright", "short"),
]


def face(label: str, x: float, y: float) -> TrustedObject:
    return TrustedObject(f"face_{label}", "face", x, y, 0.35, (x, y - 0.6, math.pi / 2), label=label, count=5)


def thing(kind: str, colour: str, x: float, y: float, trusted: int = 1) -> TrustedObject:
    """The `trusted`-th object of this kind and colour the robustifier trusts (a re-found one gets a new id)."""
    suffix = "" if trusted == 1 else f"-{trusted}"
    return TrustedObject(
        f"{kind}_{colour}{suffix}", kind, x, y, 0.2, (x - 0.6, y, 0.0), colour=colour, count=5
    )


@dataclass
class FakeBody:
    """A world in which each wander reveals the next batch of objects, and people answer from a script."""

    memory: Memory
    deadline: float = math.inf
    reveal: list[list[TrustedObject]] = field(default_factory=list)
    answers: dict[tuple[str, str], list[TaskResult]] = field(default_factory=dict)
    failing: set[str] = field(default_factory=set)  # body methods that fail
    time: float = 0.0
    calls: list[tuple] = field(default_factory=list)
    pose: tuple = (0.0, 0.0, 0.0)
    gone: set[str] = field(default_factory=set)  # ids of objects that are not where they were trusted
    seen_only_from_afar: set[str] = field(default_factory=set)  # ids the camera sees from the view point only
    seen_from: dict[str, tuple] = field(default_factory=dict)  # id -> a pose the camera saw it from before
    seen_only_from_there: set[str] = field(default_factory=set)  # ids the camera sees from `seen_from` only
    colour_when_still: dict[str, str] = field(default_factory=dict)  # id -> colour a still camera sees
    face_when_still: dict[str, TrustedObject] = field(
        default_factory=dict
    )  # glimpse id -> face trusted there
    live_glimpses: dict[str, TrustedObject] = field(
        default_factory=dict
    )  # candidates the robustifier re-sends
    cramped: set[tuple[float, float]] = field(default_factory=set)  # (x, y) estimates no arm point fits
    trusted_when_watched: list[TrustedObject] = field(default_factory=list)  # a still camera trusts these
    watched_well_from: tuple | None = None  # ... only standing here (None: anywhere)
    missed: set[tuple[float, float]] = field(default_factory=set)  # (x, y) estimates the arm misses from
    tried_given: list[tuple] = field(default_factory=list)  # stands the arm points were told to avoid
    seen_here: dict[str, tuple[float, float]] = field(default_factory=dict)  # id -> where fresh sightings
    # from its approach point place it (others: too few sightings, the trusted estimate stands)
    seen_at_view: dict[str, tuple[float, float]] = field(default_factory=dict)  # id -> where sightings
    # standing at its viewing point place it (a ring above the view from its approach point)
    sighted_at: dict[str, float] = field(default_factory=dict)  # id -> when a look from afar saw it
    refused_once: set[str] = field(default_factory=set)  # fine approach labels refused the first time
    ends_at: dict[str, tuple] = field(default_factory=dict)  # approach label -> where the planner stops
    fine_targets: list[tuple] = field(default_factory=list)  # (label, pose) of every fine approach
    behind_doors: dict[tuple[float, float], tuple] = field(default_factory=dict)  # (x, y) of an object
    # whose approach point the robot cannot reach -> the approach pose from the robot's side
    approached: list[tuple] = field(default_factory=list)  # (label, pose) of every approach

    def _task(self, name: str, *args) -> TaskResult:
        self.calls.append((name, *args))
        self.time += 10.0
        if name in self.failing:
            return TaskResult(False, f"{name} blocked")
        return TaskResult(True)

    def now(self) -> float:
        for obj in self.live_glimpses.values():
            self.memory.glimpse(obj, self.time)
        return self.time

    def robot_pose(self):
        return self.pose

    def localise(self):
        return self._task("localise")

    def approach(self, pose, label):
        self.approached.append((label, pose))
        result = self._task("approach", label)
        if result.success:
            self.pose = self.ends_at.get(label, pose)
        return result

    def fine_approach(self, pose, label):
        self.fine_targets.append((label, tuple(pose)))
        if label in self.refused_once:
            self.refused_once.remove(label)
            self.calls.append(("fine_approach", label))
            return TaskResult(False, "refused: the straight line passes 0.01 m too close to the well")
        return self._task("fine_approach", label)

    def at_view_point(self, obj) -> bool:
        """Standing where view_point sends the robot for `obj`."""
        return self.pose == (obj.x - 1.4, obj.y, 0.0)

    def confirm(self, obj, since):
        self.calls.append(("confirm", obj.id))
        from_afar = self.at_view_point(obj)
        from_there = self.pose == self.seen_from.get(obj.id)
        seen = (
            obj.id not in self.gone
            and (obj.id not in self.seen_only_from_afar or from_afar)
            and (obj.id not in self.seen_only_from_there or from_there)
        )
        if seen and (from_afar or from_there):
            self.sighted_at[obj.id] = self.time  # its sightings there count for a later measurement
        return TaskResult(seen, "not seen from its approach point")

    def measure(self, obj, since):
        where = (self.seen_at_view if self.at_view_point(obj) else self.seen_here).get(obj.id)
        if where is None and self.sighted_at.get(obj.id, -math.inf) >= since:
            where = (obj.x, obj.y)  # seen from afar since: those sightings place it where it was trusted
        if where is not None:
            self.calls.append(("measure", obj.id))
            return TaskResult(True, value=where)
        return TaskResult(False, "seen 0 times from here, fewer than 3: the trusted estimate stands")

    def forget(self, obj):
        self.calls.append(("forget", obj.id))

    def log(self, text, warn=False):
        self.calls.append(("log", text))

    def view_point(self, obj):
        self.calls.append(("view_point", obj.id))
        return TaskResult("view_point" not in self.failing, "no room", (obj.x - 1.4, obj.y, 0.0))

    def seen_from_point(self, obj, besides=None):
        self.calls.append(("seen_from_point", obj.id))
        there = self.seen_from.get(obj.id)
        return TaskResult(there is not None, "never seen", there)

    def watch(self, found, label, timeout_s=None):
        self.calls.append(("watch", label))
        self.time += 3.0 if timeout_s is None else timeout_s
        for glimpse_id, trusted in list(self.face_when_still.items()):
            if self.pose == self.live_glimpses[glimpse_id].approach:
                self.memory.update(trusted)
                del self.live_glimpses[glimpse_id], self.face_when_still[glimpse_id]
        while self.trusted_when_watched and self.watched_well_from in (None, self.pose):
            self.memory.update(self.trusted_when_watched.pop(0))
        for obj in self.memory.objects():
            colour = self.colour_when_still.get(obj.id)
            if colour and math.hypot(self.pose[0] - obj.x, self.pose[1] - obj.y) < 2.0:
                self.memory.update(dataclasses.replace(obj, colour=colour))
        return TaskResult(found(), "")

    def wander_until(self, found, label):
        self.calls.append(("wander", label))
        self.time += 60.0
        while self.reveal and not found():
            for obj in self.reveal.pop(0):
                self.memory.update(obj)
        return TaskResult(found(), "" if found() else "every goal visited")

    def approach_from_here(self, obj):
        behind = self.behind_doors.get((obj.x, obj.y))
        return (
            TaskResult(True, "as detected", obj.approach)
            if behind is None
            else TaskResult(True, "moved", behind)
        )

    def toss_coin_point(self, well, tried=()):
        self.tried_given.append(tuple(tried))
        fits = "toss_coin_point" not in self.failing and (well.x, well.y) not in self.cramped
        return TaskResult(fits, "too close to a wall", (well.x - 0.35, well.y, 0.0))

    def pick_ring_point(self, ring, tried=()):
        self.tried_given.append(tuple(tried))
        fits = "pick_ring_point" not in self.failing and (ring.x, ring.y) not in self.cramped
        return TaskResult(fits, "no room", (ring.x, ring.y - 0.35, 0.0))

    def toss_coin(self, well):
        result = self._task("toss_coin", well.colour)
        return (
            TaskResult(False, "best toss pose misses by 0.12 m")
            if (well.x, well.y) in self.missed
            else result
        )

    def pick_ring(self, ring):
        result = self._task("pick_ring", ring.colour)
        return (
            TaskResult(False, "missed the ring: the hook is empty")
            if (ring.x, ring.y) in self.missed
            else result
        )

    def drop_ring(self):
        return self._task("drop_ring")

    def offer_ring(self):
        return self._task("offer_ring")

    def ask(self, kind, person_id, first_try):
        self.calls.append(("ask", kind, person_id))
        script = self.answers.get((kind, person_id), [])
        return script.pop(0) if script else TaskResult(False, "nobody answered")

    def show_image(self, face_obj):
        self.calls.append(("show_image", face_obj.label))

    def say(self, text):
        self.calls.append(("say", text))


def yes(value=True):
    return TaskResult(True, value=value)


def story_body(**overrides) -> FakeBody:
    """The default world's story: Gargamel rejects woman_1, woman_2 refuses, woman_3 accepts."""
    body = FakeBody(
        Memory(GALLERY),
        reveal=[
            [face("gargamel", 3.0, -1.2), face("woman_1", 1.0, -2.4), thing("cylinder", "red", 0.3, -1.8)],
            [face("woman_2", 2.4, 1.9), face("woman_4", -0.4, 0.1), thing("ring", "red", 2.3, -2.3)],
            [
                face("woman_3", -1.8, 2.4),
                thing("cylinder", "green", -2.0, 0.5),
                thing("ring", "green", 1.0, 2.3),
            ],
        ],
        answers={
            ("preferences", "gargamel"): [yes(Prefs("dark", "long"))],
            ("colour", "woman_1"): [yes("blue")],
            ("colour", "woman_2"): [yes("red")],
            ("colour", "woman_3"): [yes("green")],
            ("judge", "gargamel"): [yes(False), yes(True), yes(True)],
            ("marry", "woman_2"): [yes(False)],
            ("marry", "woman_3"): [yes(True)],
        },
    )
    for key, value in overrides.items():
        setattr(body, key, value)
    return body


def run_states(body: FakeBody, start: State, **mission_fields) -> Mission:
    mission = Mission(body, MissionConfig(time_limit_s=10_000.0), state=start, **mission_fields)
    mission.deadline = body.now() + 10_000.0
    mission.step()
    return mission


def test_table_and_functions_cover_every_working_state():
    working = [s for s in State if s not in (State.DONE, State.FAILED)]
    assert len(working) == 10
    assert set(TRANSITIONS) == set(working) == set(STATE_FUNCTIONS)
    targets = {t for table in TRANSITIONS.values() for t in table.values()}
    assert State.DONE in targets and State.FAILED in targets


def test_whole_story_exercises_both_loops_and_ends_done():
    body = story_body()
    states = []
    mission = Mission(body, MissionConfig(time_limit_s=10_000.0), on_state=lambda s, r: states.append(s))
    assert mission.run() == State.DONE, mission.reason
    assert states.count(State.FINDING_WOMAN) == 3
    assert body.memory.excluded_women == {
        "woman_1": "Gargamel does not like her",
        "woman_2": "she will not marry Gargamel",
    }
    asked = [c[1:] for c in body.calls if c[0] == "ask"]
    assert ("colour", "woman_4") not in asked, "a woman whose hair does not match is never approached"
    judge_calls = [i for i, c in enumerate(body.calls) if c == ("ask", "judge", "gargamel")]
    shown = [i for i, c in enumerate(body.calls) if c[0] == "show_image"]
    assert len(judge_calls) == 3 and all(any(s == j - 1 for s in shown) for j in judge_calls), (
        "her picture is shown right before every judgement"
    )
    assert [c[1] for c in body.calls if c[0] == "toss_coin"] == ["red", "green"]
    assert [c[1] for c in body.calls if c[0] == "pick_ring"] == ["red", "green"]
    drop = body.calls.index(("drop_ring",))
    refusal = body.calls.index(("ask", "marry", "woman_2"))
    green_toss = body.calls.index(("toss_coin", "green"))
    assert refusal < drop < green_toss, "the refused red ring is carried until a green toss needs the arm"
    assert body.memory.held_ring == "green"
    assert body.calls[0] == ("localise",)


def test_known_objects_are_used_without_wandering():
    body = story_body()
    for batch in body.reveal:
        for obj in batch:
            body.memory.update(obj)
    body.reveal = []
    mission = Mission(body, MissionConfig(time_limit_s=10_000.0))
    assert mission.run() == State.DONE
    assert not [c for c in body.calls if c[0] == "wander"]


def test_finding_gargamel_known_found_after_wander_or_missing():
    body = story_body()
    assert run_states(body, State.FINDING_GARGAMEL).state == State.APPROACHING_GARGAMEL
    assert ("wander", "Gargamel") in body.calls
    empty = story_body(reveal=[])
    mission = run_states(empty, State.FINDING_GARGAMEL)
    assert mission.state == State.FAILED
    assert "Gargamel not found after 2 exploration tours" in mission.reason


def gargamel_asked(answers=None, failing=frozenset()):
    """(body, mission) after one APPROACHING_GARGAMEL step with Gargamel trusted and these answers."""
    body = story_body(failing=set(failing))
    body.memory.update(face("gargamel", 3.0, -1.2))
    if answers is not None:
        body.answers[("preferences", "gargamel")] = answers
    return body, run_states(body, State.APPROACHING_GARGAMEL)


def test_approaching_gargamel_told_nudged_or_failed():
    body, mission = gargamel_asked()
    assert mission.state == State.FINDING_WOMAN
    assert body.memory.preferences == ("dark", "long")

    body, mission = gargamel_asked([TaskResult(False, "no answer"), yes(Prefs("bright", "short"))])
    assert mission.state == State.FINDING_WOMAN
    assert ("fine_approach", "Gargamel (closer)") in body.calls, "nudged closer before asking again"

    body, mission = gargamel_asked([])
    assert mission.state == State.FAILED and "from closer: nobody answered" in mission.reason
    assert "after a fresh approach: nobody answered" in mission.reason
    assert [c for c in body.calls if c[0] == "ask"] == [("ask", "preferences", "gargamel")] * 3

    # the nudge fails (a kidnapped robot nudges from the wrong place): a fresh approach, then he answers
    body, mission = gargamel_asked(
        [TaskResult(False, "nobody answered"), yes(Prefs("dark", "long"))], failing={"fine_approach"}
    )
    assert mission.state == State.FINDING_WOMAN
    assert ("approach", "Gargamel (again)") in body.calls

    body, mission = gargamel_asked(failing={"approach"})
    assert mission.state == State.FAILED and "could not reach Gargamel" in mission.reason

    # he answered but was not understood: no step closer, no third ask (each one more chance to
    # mishear him)
    body, mission = gargamel_asked(
        [TaskResult(False, "manual time-out", replied=True), yes(Prefs("dark", "long"))]
    )
    assert mission.state == State.FAILED and "not understood" in mission.reason
    assert [c for c in body.calls if c[0] == "ask"] == [("ask", "preferences", "gargamel")]
    assert ("fine_approach", "Gargamel (closer)") not in body.calls


def test_finding_woman_picks_the_nearest_match_or_fails_with_who_was_excluded():
    body = story_body(reveal=[])
    body.memory.preferences = ("dark", "long")
    for obj in (face("woman_1", 1.0, -2.4), face("woman_2", 2.4, 1.9), face("woman_4", 0.1, 0.1)):
        body.memory.update(obj)
    body.pose = (2.0, 1.0, 0.0)
    mission = run_states(body, State.FINDING_WOMAN)
    assert mission.state == State.APPROACHING_WOMAN and mission.woman == "woman_2"

    body.memory.exclude("woman_2", "Gargamel does not like her")
    mission = run_states(body, State.FINDING_WOMAN)
    assert mission.woman == "woman_1"

    for pid in ("woman_1", "woman_3"):
        body.memory.exclude(pid, "she will not marry Gargamel")
    mission = run_states(body, State.FINDING_WOMAN)
    assert mission.state == State.FAILED
    assert "no woman with long dark hair is left" in mission.reason and "woman_2" in mission.reason

    nobody = story_body(reveal=[[face("woman_4", 0.1, 0.1)]])
    nobody.memory.preferences = ("dark", "long")
    mission = run_states(nobody, State.FINDING_WOMAN)
    assert mission.state == State.FAILED and "a woman who matches not found" in mission.reason


def test_approaching_woman_told_known_or_excluded():
    body = story_body()
    body.memory.update(face("woman_2", 2.4, 1.9))
    mission = run_states(body, State.APPROACHING_WOMAN, woman="woman_2")
    assert mission.state == State.APPROACHING_GARGAMEL_2
    assert body.memory.favourite_colours == {"woman_2": "red"}
    calls = len(body.calls)
    mission = run_states(body, State.APPROACHING_WOMAN, woman="woman_2")
    assert mission.state == State.APPROACHING_GARGAMEL_2 and len(body.calls) == calls, "asked only once"

    # a woman who does not answer is given another conversation before she is given up
    body = story_body(reveal=[])
    body.memory.preferences = ("dark", "long")
    body.memory.update(face("woman_1", 1.0, -2.4))
    body.answers[("colour", "woman_1")] = []
    mission = Mission(
        body, MissionConfig(time_limit_s=10_000.0), state=State.APPROACHING_WOMAN, woman="woman_1"
    )
    mission.deadline = body.now() + 10_000.0
    mission.step()
    assert mission.state == State.FINDING_WOMAN and "woman_1" not in body.memory.excluded_women
    assert mission.unanswered == {"woman_1": 1}
    mission.step()
    assert mission.state == State.APPROACHING_WOMAN and mission.woman == "woman_1", "she is asked again"
    mission.step()
    assert mission.state == State.FINDING_WOMAN and "woman_1" in body.memory.excluded_women


@pytest.mark.parametrize("liked, expected", [(True, State.FINDING_CYLINDER), (False, State.FINDING_WOMAN)])
def test_gargamel_judges_after_the_picture(liked, expected):
    body = story_body()
    body.memory.update(face("gargamel", 3.0, -1.2))
    body.memory.update(face("woman_1", 1.0, -2.4))
    body.answers[("judge", "gargamel")] = [yes(liked)]
    mission = run_states(body, State.APPROACHING_GARGAMEL_2, woman="woman_1")
    assert mission.state == expected
    assert body.calls.index(("show_image", "woman_1")) < body.calls.index(("ask", "judge", "gargamel"))
    assert ("woman_1" in body.memory.excluded_women) is (not liked)


def test_gargamel_2_fails_without_a_judgement():
    body = story_body()
    body.memory.update(face("gargamel", 3.0, -1.2))
    body.memory.update(face("woman_1", 1.0, -2.4))
    body.answers[("judge", "gargamel")] = []
    assert run_states(body, State.APPROACHING_GARGAMEL_2, woman="woman_1").state == State.FAILED


def test_finding_cylinder_found_missing_or_already_tossed():
    body = story_body()
    body.memory.favourite_colours["woman_2"] = "red"
    assert run_states(body, State.FINDING_CYLINDER, woman="woman_2").state == State.APPROACHING_CYLINDER
    body.memory.coin_tossed_for = "red"
    assert run_states(body, State.FINDING_CYLINDER, woman="woman_2").state == State.FINDING_RING
    body = story_body(reveal=[])
    body.memory.favourite_colours["woman_2"] = "red"
    mission = run_states(body, State.FINDING_CYLINDER, woman="woman_2")
    assert mission.state == State.FAILED and "the red well not found" in mission.reason


@pytest.mark.parametrize("failing", [set(), {"approach"}])  # no toss point, refused, arm fails: below
def test_approaching_cylinder_tosses_or_fails_with_a_reason(failing):
    body = story_body(failing=failing)
    body.memory.favourite_colours["woman_2"] = "red"
    body.memory.update(thing("cylinder", "red", 0.3, -1.8))
    body.seen_here = {"cylinder_red": (0.3, -1.8)}  # a well is in view at its approach point
    mission = run_states(body, State.APPROACHING_CYLINDER, woman="woman_2")
    if failing:
        assert mission.state == State.FAILED and "red well" in mission.reason
        assert body.memory.coin_tossed_for is None
    else:
        assert mission.state == State.FINDING_RING and body.memory.coin_tossed_for == "red"
        assert body.calls == [
            ("approach", "red well"),
            ("confirm", "cylinder_red"),
            ("measure", "cylinder_red"),
            ("fine_approach", "red well (toss point)"),
            ("toss_coin", "red"),
            ("fine_approach", "back from the red well"),
        ]


def test_a_well_whose_approach_point_the_robot_cannot_reach_is_approached_from_its_side():
    """gen_1077: the approach point lay in the room the well was seen from, beyond a door it shuts."""
    body = story_body()
    body.memory.favourite_colours["woman_2"] = "red"
    well = thing("cylinder", "red", 0.3, -1.8)
    body.memory.update(well)
    corridor_side = (0.3, -1.2, -math.pi / 2)
    body.behind_doors = {(0.3, -1.8): corridor_side}
    body.seen_here = {"cylinder_red": (0.3, -1.8)}
    mission = run_states(body, State.APPROACHING_CYLINDER, woman="woman_2")
    assert mission.state == State.FINDING_RING and body.memory.coin_tossed_for == "red"
    assert body.approached[0] == ("red well", corridor_side), body.approached
    assert (
        well.approach != corridor_side and body.memory.of_colour("cylinder", "red").approach == well.approach
    )


def test_a_well_found_gone_is_forgotten_and_searched_for_again_where_it_now_stands():
    body = story_body()
    body.memory.favourite_colours["woman_2"] = "red"
    body.memory.update(thing("cylinder", "red", 0.3, -1.8))
    body.gone = {"cylinder_red"}
    mission = run_states(body, State.APPROACHING_CYLINDER, woman="woman_2")
    assert mission.state == State.FINDING_CYLINDER and "not where it was trusted" in mission.reason
    assert ("forget", "cylinder_red") in body.calls and body.memory.of_colour("cylinder", "red") is None
    assert not [c for c in body.calls if c[0] in ("fine_approach", "toss_coin")], "no toss at the old place"
    moved = thing("cylinder", "red", 1.5, -1.0, trusted=2)
    body.gone, body.reveal = set(), [[moved]]
    mission.step()  # FINDING_CYLINDER: the wander finds it at its new place
    assert mission.state == State.APPROACHING_CYLINDER
    mission.step()
    assert mission.state == State.FINDING_RING and body.memory.coin_tossed_for == "red"


def test_a_well_never_confirmed_is_tossed_at_anyway_after_max_moved_looks():
    body = story_body()
    body.memory.favourite_colours["woman_2"] = "red"
    mission = Mission(
        body, MissionConfig(time_limit_s=10_000.0, max_moved=2), state=State.APPROACHING_CYLINDER
    )
    mission.woman, mission.deadline = "woman_2", 10_000.0

    def trusted_again_but_never_confirmed(look: int) -> None:
        well = thing("cylinder", "red", 0.3, -1.8, trusted=look)
        body.gone = {well.id}
        body.memory.update(well)
        mission.state = State.APPROACHING_CYLINDER

    for look in (1, 2):
        trusted_again_but_never_confirmed(look)
        mission.step()
        assert mission.state == State.FINDING_CYLINDER
    trusted_again_but_never_confirmed(3)
    mission.step()
    assert mission.state == State.FINDING_RING, "a detector that never confirms must not loop for ever"


@pytest.mark.parametrize(
    "kind, start, finding, arm_task",
    [
        ("ring", State.APPROACHING_RING, State.FINDING_RING, "pick_ring"),
        ("cylinder", State.APPROACHING_CYLINDER, State.FINDING_CYLINDER, "toss_coin"),
    ],
)
def test_an_estimate_with_no_room_for_the_arm_is_measured_again_from_afar(kind, start, finding, arm_task):
    """gen_2, odometry drift x3: a corner ring trusted 11 cm off left no pick-up point, and the
    mission failed; the off estimate is forgotten, watched afresh, and the new one is used."""
    body = story_body(reveal=[])
    body.memory.favourite_colours["woman_3"] = "green"
    off, true = thing(kind, "green", 1.0, 2.45), thing(kind, "green", 1.0, 2.3, trusted=2)
    body.memory.update(off)
    body.cramped, body.trusted_when_watched = {(1.0, 2.45)}, [true]
    mission = run_states(body, start, woman="woman_3")
    assert mission.state == finding and "measuring the green" in mission.reason, mission.reason
    assert [c for c in body.calls if c[0] in ("view_point", "forget", "approach", "watch")] == [
        ("view_point", off.id),
        ("forget", off.id),
        ("approach", f"a view of the green {kind}"),
        ("watch", f"the green {kind} measured again"),
    ]
    assert body.pose == pytest.approx((off.x - 1.4, off.y, 0.0)), "watched from the viewing point"
    mission.step()
    assert mission.state == start and not [c for c in body.calls if c[0] == "wander"], "no tour: re-trusted"
    mission.step()
    assert [c[1] for c in body.calls if c[0] == arm_task] == ["green"]


def test_an_estimate_measured_again_is_watched_where_it_was_seen_from_when_its_viewing_point_sees_nothing():
    body = story_body(reveal=[])
    body.memory.favourite_colours["woman_3"] = "green"
    off, true = thing("ring", "green", 1.0, 2.45), thing("ring", "green", 1.0, 2.3, trusted=2)
    body.memory.update(off)
    body.cramped, body.trusted_when_watched = {(1.0, 2.45)}, [true]
    body.seen_from[off.id] = body.watched_well_from = (2.6, 1.2, 2.0)
    mission = run_states(body, State.APPROACHING_RING, woman="woman_3")
    assert mission.state == State.FINDING_RING and "measuring the green" in mission.reason, mission.reason
    assert [c for c in body.calls if c[0] in ("view_point", "seen_from_point", "approach", "watch")] == [
        ("view_point", off.id),
        ("approach", "a view of the green ring"),
        ("watch", "the green ring measured again"),
        ("seen_from_point", off.id),
        ("approach", "a view of the green ring"),
        ("watch", "the green ring measured again"),
    ]
    assert body.memory.of_colour("ring", "green") == true, "trusted again from where it was seen from"


@pytest.mark.parametrize(
    "kind, start, finding, arm_task, done",
    [
        ("ring", State.APPROACHING_RING, State.FINDING_RING, "pick_ring", State.APPROACHING_WOMAN_2),
        ("cylinder", State.APPROACHING_CYLINDER, State.FINDING_CYLINDER, "toss_coin", State.FINDING_RING),
    ],
)
def test_an_arm_task_that_fails_at_its_point_steps_back_and_measures_the_object_again(
    kind, start, finding, arm_task, done
):
    """The hook reads empty after the pick (the ring's estimate was off by more than the hook's
    reach): the robot steps back, looks at it afresh from its viewing point and tries again at
    the new estimate; the old estimate is never tried again."""
    body = story_body(reveal=[])
    body.memory.favourite_colours["woman_3"] = "green"
    off, true = thing(kind, "green", 1.0, 2.45), thing(kind, "green", 1.0, 2.3, trusted=2)
    body.memory.update(off)
    body.missed, body.trusted_when_watched = {(1.0, 2.45)}, [true]
    mission = run_states(body, start, woman="woman_3")
    assert mission.state == finding and "measuring the green" in mission.reason, mission.reason
    after_arm = body.calls[body.calls.index((arm_task, "green")) + 1 :]
    assert [c for c in after_arm if c[0] not in ("confirm", "log")] == [
        ("fine_approach", f"back from the green {'ring' if kind == 'ring' else 'well'}"),
        ("view_point", off.id),
        ("forget", off.id),
        ("approach", f"a view of the green {kind}"),
        ("watch", f"the green {kind} measured again"),
    ]
    assert body.memory.held_ring is None and body.memory.coin_tossed_for is None
    mission.step()
    assert mission.state == start and not [c for c in body.calls if c[0] == "wander"], "no tour: re-trusted"
    mission.step()
    assert mission.state == done, mission.reason
    assert [c[1] for c in body.calls if c[0] == arm_task] == ["green", "green"]


@pytest.mark.parametrize(
    "kind, start, finding, point, done",
    [
        ("ring", State.APPROACHING_RING, State.FINDING_RING, "pick-up point", State.APPROACHING_WOMAN_2),
        ("cylinder", State.APPROACHING_CYLINDER, State.FINDING_CYLINDER, "toss point", State.FINDING_RING),
    ],
)
def test_a_refused_fine_approach_measures_the_object_again_instead_of_failing(
    kind, start, finding, point, done
):
    """mission_faults, kidnap: measured by sight 10 cm from its trusted place, the well's toss
    point lay where the straight line from the approach point passed 0.01 m too close to it; the
    fine approach was refused and the mission FAILED. Now the robot steps back, measures the
    object again from its viewing point and goes on with the fresh estimate."""
    body = story_body(reveal=[])
    body.memory.favourite_colours["woman_3"] = "green"
    off, true = thing(kind, "green", 1.0, 2.45), thing(kind, "green", 1.0, 2.3, trusted=2)
    body.memory.update(off)
    body.trusted_when_watched = [true]
    label = f"green {'ring' if kind == 'ring' else 'well'}"
    body.refused_once = {f"{label} ({point})"}
    mission = run_states(body, start, woman="woman_3")
    assert mission.state == finding, mission.reason
    assert mission.reason.startswith(f"could not reach the {point} of the {label}: refused"), mission.reason
    after_refusal = body.calls[body.calls.index(("fine_approach", f"{label} ({point})")) + 1 :]
    assert [c for c in after_refusal if c[0] not in ("confirm", "log")] == [
        ("fine_approach", f"back from the {label}"),
        ("view_point", off.id),
        ("forget", off.id),
        ("approach", f"a view of the green {kind}"),
        ("watch", f"the green {kind} measured again"),
    ]
    assert mission.missed_stands == {}, "a refused line is no miss: the stand is not avoided"
    mission.step()
    assert mission.state == start, mission.reason
    mission.step()
    assert mission.state == done, mission.reason


@pytest.mark.parametrize("ended_off_m, backs_to_where_it_stood", [(0.11, True), (3.0, False)])
def test_after_the_arm_the_robot_backs_out_to_where_its_approach_ended(ended_off_m, backs_to_where_it_stood):
    """gen_1031: the black ring's approach point was too close to the corner's walls, the planner
    stopped 0.11 m off it, and backing out to the approach point itself pressed the base into the
    wall for 8 s. The step back goes where the approach ended; a pose far off (no tf: the map
    origin) is not that, and the approach point stands."""
    body = story_body(reveal=[])
    body.memory.favourite_colours["woman_3"] = "green"
    ring = thing("ring", "green", 1.0, 2.45)
    body.memory.update(ring)
    stood = (ring.approach[0] - ended_off_m, ring.approach[1], ring.approach[2])
    body.ends_at["green ring"] = stood
    mission = run_states(body, State.APPROACHING_RING, woman="woman_3")
    assert mission.state == State.APPROACHING_WOMAN_2, mission.reason
    (back,) = [pose for label, pose in body.fine_targets if label == "back from the green ring"]
    assert back == pytest.approx(stood if backs_to_where_it_stood else tuple(ring.approach))


def approach_the_ring_until_it_fails(body, config: MissionConfig, moved: dict | None = None) -> Mission:
    """woman_3's green ring at (1.0, 2.45), approached three times: after each of the first two
    failures the brain must measure it again (FINDING_RING), each fresh look trusting it at the
    same place under a new id; the mission after the third approach is returned."""
    body.memory.favourite_colours["woman_3"] = "green"
    mission = Mission(body, config, state=State.APPROACHING_RING, moved=dict(moved or {}))
    mission.woman, mission.deadline = "woman_3", 10_000.0
    body.memory.update(thing("ring", "green", 1.0, 2.45))
    for look in (2, 3):
        body.trusted_when_watched = [thing("ring", "green", 1.0, 2.45, trusted=look)]
        mission.state = State.APPROACHING_RING
        mission.step()
        assert mission.state == State.FINDING_RING, mission.reason
    mission.state = State.APPROACHING_RING
    mission.step()
    return mission


@pytest.mark.parametrize(
    "kind, start, stand",
    [
        ("ring", State.APPROACHING_RING, (-math.pi / 2, 0.35)),  # the fake's pick point: 0.35 m below
        ("cylinder", State.APPROACHING_CYLINDER, (math.pi, 0.35)),  # its toss point: 0.35 m to the left
    ],
)
def test_after_a_miss_the_next_try_is_told_to_stand_elsewhere(kind, start, stand):
    """The stand the arm failed from, as bearing and distance from the object, is handed to the
    arm point of the fresh estimate of the same kind and colour (a new id)."""
    body = story_body(reveal=[])
    body.memory.favourite_colours["woman_3"] = "green"
    body.memory.update(thing(kind, "green", 1.0, 2.45))
    body.missed = {(1.0, 2.45)}
    body.trusted_when_watched = [thing(kind, "green", 1.0, 2.45, trusted=2)]
    mission = run_states(body, start, woman="woman_3")
    assert "measuring the green" in mission.reason, mission.reason
    mission.step()
    assert mission.state == start, mission.reason  # the fresh estimate is trusted: no tour
    mission.step()
    assert body.tried_given[0] == () and len(body.tried_given) == 2
    ((bearing, distance),) = body.tried_given[1]
    assert math.isclose(bearing, stand[0], abs_tol=1e-9) and math.isclose(distance, stand[1])
    assert mission.missed_stands == {f"{kind}:green": [body.tried_given[1][0]] * 2}


def test_a_ring_the_hook_always_misses_fails_the_mission_after_max_missed_looks():
    """Misses have a count of their own: a ring already found gone max_moved times (the
    mission_world_changes ring) is still measured again after a miss."""
    body = story_body(reveal=[])
    body.missed = {(1.0, 2.45)}
    config = MissionConfig(time_limit_s=10_000.0, max_moved=2, max_missed=2)
    mission = approach_the_ring_until_it_fails(body, config, moved={"ring:green": 2})
    assert mission.state == State.FAILED
    assert mission.reason == "picking up the green ring failed: missed the ring: the hook is empty"
    assert [c[1] for c in body.calls if c[0] == "pick_ring"] == ["green"] * 3


def pick_a_ring_trusted_where_the_hook_misses(config: MissionConfig, fresh_in: str) -> tuple:
    """woman_3's green ring, trusted 4 cm off where the hook would catch it, and one step of
    APPROACHING_RING with `config`; the camera places it right from where `fresh_in` says
    (FakeBody's seen_here: its approach point, seen_at_view: its viewing point). The body, the
    ring, the mission and its picks."""
    body = story_body(reveal=[])
    body.memory.favourite_colours["woman_3"] = "green"
    ring = thing("ring", "green", 1.0, 2.45)
    body.memory.update(ring)
    body.missed = {(1.0, 2.45)}
    setattr(body, fresh_in, {ring.id: (1.02, 2.41)})
    mission = Mission(body, config, state=State.APPROACHING_RING)
    mission.woman, mission.deadline = "woman_3", 10_000.0
    mission.step()
    return body, ring, mission, [c for c in body.calls if c[0] == "pick_ring"]


@pytest.mark.parametrize("by_sight", [True, False])
def test_the_last_centimetres_are_by_sight_from_the_approach_point(by_sight):
    """A ring trusted where the hook misses (the estimate mixes other poses' localiser errors) is
    picked at the first try when the sightings from its approach point place it right; without
    the fresh measurement it is missed and measured again from afar."""
    config = MissionConfig(measure_by_sight=by_sight)
    body, ring, mission, picks = pick_a_ring_trusted_where_the_hook_misses(config, "seen_here")
    if by_sight:
        assert mission.state == State.APPROACHING_WOMAN_2 and body.memory.held_ring == "green", mission.reason
        assert ("measure", ring.id) in body.calls and len(picks) == 1
    else:
        assert mission.state == State.FINDING_RING and ("measure", ring.id) not in body.calls


@pytest.mark.parametrize("from_view", [True, False])
def test_a_ring_above_the_view_from_its_approach_point_is_measured_from_its_viewing_point(from_view):
    """A ring 0.8 m up is out of the Kinect's view at its approach point: seen there 0 times, it
    is measured standing at its viewing point, and the robot comes back to its approach point
    before the fine approach; without that the trusted estimate (where the hook misses) stands."""
    config = MissionConfig(measure_from_view=("ring",) if from_view else ())
    body, ring, mission, picks = pick_a_ring_trusted_where_the_hook_misses(config, "seen_at_view")
    if from_view:
        assert mission.state == State.APPROACHING_WOMAN_2 and len(picks) == 1, mission.reason
        drives = [c[1] for c in body.calls if c[0] == "approach"]
        assert drives == ["green ring", "a view of the green ring to measure it", "green ring"]
        assert body.fine_targets[0] == ("green ring (pick-up point)", (1.02, 2.41 - 0.35, 0.0))
    else:
        assert mission.state == State.FINDING_RING and ("measure", ring.id) not in body.calls


@pytest.mark.parametrize("from_view", [True, False])
def test_a_well_seen_too_few_times_from_its_approach_point_is_measured_from_its_viewing_point(from_view):
    """gen_1072, depth 100 ms late: a well trusted 7.6 cm off from frames of turns was seen once
    from its approach point (a well nearer than 0.9 m is rarely detected), the trusted estimate
    stood and the coin missed. It is measured from its viewing point now, as rings are; without
    that (`measure_from_view` without cylinder) the toss point follows the trusted estimate."""
    body = story_body(reveal=[])
    body.memory.favourite_colours["woman_2"] = "red"
    well = thing("cylinder", "red", 0.3, -1.8)
    body.memory.update(well)
    body.seen_at_view = {well.id: (0.32, -1.8)}
    assert "cylinder" in MissionConfig().measure_from_view
    config = MissionConfig(
        time_limit_s=10_000.0, measure_from_view=("ring", "cylinder") if from_view else ("ring",)
    )
    mission = Mission(body, config, state=State.APPROACHING_CYLINDER, woman="woman_2")
    mission.deadline = body.now() + 10_000.0
    mission.step()
    assert mission.state == State.FINDING_RING and body.memory.coin_tossed_for == "red"
    drives = [c[1] for c in body.calls if c[0] == "approach"]
    if from_view:
        assert drives == ["red well", "a view of the red well to measure it", "red well"]
        assert body.fine_targets[0] == ("red well (toss point)", (0.32 - 0.35, -1.8, 0.0))
    else:
        assert drives == ["red well"]
        assert body.fine_targets[0] == ("red well (toss point)", (0.3 - 0.35, -1.8, 0.0))


def test_an_object_that_never_leaves_room_for_the_arm_fails_after_max_moved_looks():
    body = story_body(reveal=[])
    body.cramped = {(1.0, 2.45)}
    mission = approach_the_ring_until_it_fails(body, MissionConfig(time_limit_s=10_000.0, max_moved=2))
    assert mission.state == State.FAILED and mission.reason.startswith(
        "no safe place to pick up the green ring"
    )
    assert [c[0] for c in body.calls].count("watch") == 2 and not [
        c for c in body.calls if c[0] == "pick_ring"
    ]


def test_finding_ring_drops_a_wrong_ring_then_finds():
    body = story_body()
    body.memory.favourite_colours["woman_3"] = "green"
    body.memory.held_ring = "red"
    mission = run_states(body, State.FINDING_RING, woman="woman_3")
    assert mission.state == State.APPROACHING_RING
    assert ("drop_ring",) in body.calls and body.memory.held_ring is None
    body = story_body(reveal=[])
    body.memory.favourite_colours["woman_3"] = "green"
    assert run_states(body, State.FINDING_RING, woman="woman_3").state == State.FAILED


@pytest.mark.parametrize("failing", [set(), {"view_point"}])
def test_a_ring_of_unknown_colour_is_watched_from_afar_before_any_tour(failing):
    body = story_body(reveal=[], failing=failing)
    body.memory.favourite_colours["woman_3"] = "green"
    body.memory.update(thing("ring", "unknown", 1.0, 2.3))  # seen only while the camera moved
    body.memory.update(thing("cylinder", "unknown", -2.0, 0.5))  # not what FINDING_RING wants
    body.colour_when_still = {"ring_unknown": "green"}
    mission = run_states(body, State.FINDING_RING, woman="woman_3")
    assert mission.state == State.APPROACHING_RING, mission.reason
    assert not [c for c in body.calls if c[0] == "wander"], "the ring was known: no tour"
    assert ("view_point", "ring_unknown") in body.calls and (
        "view_point",
        "cylinder_unknown",
    ) not in body.calls
    expected = (-0.4, 2.3, 0.0) if not failing else (0.4, 2.3, 0.0)  # the view point, else its approach point
    assert body.pose == pytest.approx(expected)


def test_an_unknown_colour_that_turns_out_wrong_is_watched_once_then_the_tour_goes_on():
    body = story_body(reveal=[[thing("ring", "green", 1.0, 2.3)]])
    body.memory.favourite_colours["woman_3"] = "green"
    body.memory.update(thing("ring", "unknown", 2.3, -2.3))
    body.colour_when_still = {"ring_unknown": "red"}
    mission = run_states(body, State.FINDING_RING, woman="woman_3")
    assert mission.state == State.APPROACHING_RING
    assert [c[0] for c in body.calls if c[0] in ("view_point", "watch", "wander")] == [
        "view_point",
        "watch",
        "wander",
    ]
    assert body.memory.of_colour("ring", "red") is not None


def glimpse(body: FakeBody, label: str, x: float, y: float, becomes=None) -> str:
    """A face candidate the robustifier keeps re-sending; watched from its approach point it
    becomes the trusted face `becomes`."""
    obj = TrustedObject(f"face-candidate-{x}-{y}", "face", x, y, 0.35, (x, y - 0.6, math.pi / 2), label=label)
    body.live_glimpses[obj.id] = obj
    if becomes is not None:
        body.face_when_still[obj.id] = becomes
    return obj.id


def women_search(**overrides) -> FakeBody:
    """FINDING_WOMAN after the first loops: woman_1 and woman_2 excluded, woman_3 not yet trusted."""
    body = story_body(**overrides)
    body.memory.preferences = ("dark", "long")
    body.memory.exclude("woman_1", "Gargamel does not like her")
    body.memory.exclude("woman_2", "she will not marry Gargamel")
    body.memory.update(face("gargamel", 3.0, -1.2))
    return body


@pytest.mark.parametrize("label", ["unknown", "woman_3"])
def test_a_glimpsed_face_that_may_be_her_is_looked_at_before_any_tour(label):
    body = women_search(reveal=[])
    glimpse(body, label, -1.8, 2.4, becomes=face("woman_3", -1.8, 2.43))
    mission = run_states(body, State.FINDING_WOMAN)
    assert mission.state == State.APPROACHING_WOMAN and mission.woman == "woman_3", mission.reason
    assert not [c for c in body.calls if c[0] == "wander"], "she was looked at: no tour"
    assert body.pose == pytest.approx((-1.8, 1.8, math.pi / 2))


@pytest.mark.parametrize("start", [State.FINDING_GARGAMEL, State.FINDING_CYLINDER, State.FINDING_RING])
def test_a_new_mission_turns_for_the_localiser_before_its_first_search_wherever_it_starts(start):
    """bench_manipulation starts missions at FINDING_CYLINDER or FINDING_RING: the robot must
    know where it is before it explores, as at the start of a whole mission; once only."""
    body = story_body()
    body.memory.favourite_colours["woman_3"] = "green"
    mission = Mission(body, MissionConfig(time_limit_s=10_000.0), state=start, woman="woman_3")
    mission.deadline = 10_000.0
    mission.step()
    mission.step()
    assert [c[0] for c in body.calls if c[0] in ("localise", "wander")][:2] == ["localise", "wander"]
    assert [c[0] for c in body.calls].count("localise") == 1


def test_glimpses_of_others_and_stale_glimpses_are_not_visited():
    body = women_search(reveal=[[face("woman_3", -1.8, 2.43)]], time=100.0)
    glimpse(body, "woman_4", 0.0, 0.0)  # her hair does not match
    glimpse(body, "woman_1", 1.0, -2.4)  # excluded
    stale = face("unknown", -2.0, 1.0)
    body.memory.glimpse(stale, heard_at=90.0)  # not re-sent for 10 s: trusted or dropped since
    mission = run_states(body, State.FINDING_WOMAN, localised=True)
    assert mission.state == State.APPROACHING_WOMAN
    assert [c[0] for c in body.calls] == ["wander"]


def test_glimpses_that_are_nobody_wanted_are_looked_at_once_each_then_the_tours_go_on():
    body = women_search(reveal=[])
    body.memory.update(face("woman_2", 2.4, 1.9))
    near = glimpse(body, "unknown", 0.5, 0.0, becomes=face("woman_4", 0.5, 0.0))
    far = glimpse(body, "unknown", 2.5, 0.0)
    mission = run_states(body, State.FINDING_WOMAN)
    assert mission.state == State.FAILED, mission.reason
    looked = [c for c in body.calls if c[0] in ("approach", "watch", "wander")]
    assert looked == [
        ("approach", "the face glimpsed at (0.50, 0.00)"),
        ("watch", "the face glimpsed at (0.50, 0.00)"),
        ("approach", "the face glimpsed at (2.50, 0.00)"),
        ("watch", "the face glimpsed at (2.50, 0.00)"),
        ("wander", "a woman who matches"),
        ("wander", "a woman who matches"),
    ], "nearest first, each once"
    assert {near, far} <= mission.inspected


def test_a_face_glimpsed_on_the_last_tour_is_looked_at_before_the_search_gives_up():
    body = story_body(reveal=[])
    tours = []

    def wander_until(found, label):
        tours.append(label)
        if len(tours) == 2:  # the last tour passes Gargamel too fast to trust him
            glimpse(body, "unknown", 3.0, -1.2, becomes=face("gargamel", 2.93, -1.2))
        return TaskResult(False, "every goal visited")

    body.wander_until = wander_until
    mission = run_states(body, State.FINDING_GARGAMEL)
    assert mission.state == State.APPROACHING_GARGAMEL, mission.reason
    assert len(tours) == 2 and ("approach", "the face glimpsed at (3.00, -1.20)") in body.calls


def test_gargamel_glimpsed_is_looked_at():
    body = story_body(reveal=[])
    glimpse(body, "gargamel", 3.0, -1.2, becomes=face("gargamel", 2.93, -1.2))
    mission = run_states(body, State.FINDING_GARGAMEL)
    assert mission.state == State.APPROACHING_GARGAMEL, mission.reason


def test_a_trusted_face_still_unnamed_is_looked_at_before_a_tour_and_named_there():
    """gen_1000: Gargamel trusted as `unknown` early; the robot stands at his approach point
    and watches instead of touring past him."""
    body = story_body(reveal=[])
    unnamed = TrustedObject("face-4", "face", -1.93, 0.92, 0.35, (-1.93, 0.32, math.pi / 2), label="unknown")
    body.memory.update(unnamed)
    body.trusted_when_watched = [dataclasses.replace(unnamed, label="gargamel")]
    mission = run_states(body, State.FINDING_GARGAMEL)
    assert mission.state == State.APPROACHING_GARGAMEL, mission.reason
    assert not [c for c in body.calls if c[0] == "wander"], "named from in front of him: no tour"
    assert ("approach", "the face glimpsed at (-1.93, 0.92)") in body.calls
    assert "face-4" in mission.inspected


def test_memory_glimpses_by_type_and_age():
    memory = Memory(GALLERY)
    memory.glimpse(face("unknown", 1.0, 1.0), heard_at=10.0)
    memory.glimpse(thing("ring", "red", 0.0, 0.0), heard_at=10.0)
    assert [g.id for g in memory.glimpses("face", now=15.0, max_age_s=6.0)] == ["face_unknown"]
    assert memory.glimpses("face", now=17.0, max_age_s=6.0) == []
    assert memory.objects() == [] and "glimpse" not in str(memory.to_dict())


def test_a_forgotten_object_stays_forgotten_when_a_late_resend_of_its_id_arrives():
    """CI, mission_world_changes: a robustifier re-send of a cramped ring estimate reached the
    brain 13 ms after it forgot that estimate, and the re-measuring watch took it as found."""
    memory = Memory(GALLERY)
    cramped = thing("ring", "green", 1.0, 2.45)
    assert memory.update(cramped)
    memory.forget(cramped.id)
    assert not memory.update(cramped) and memory.of_colour("ring", "green") is None
    fresh = thing("ring", "green", 1.0, 2.3, trusted=2)
    assert memory.update(fresh) and memory.of_colour("ring", "green") == fresh
    restored = Memory(GALLERY)
    restored.restore(json.loads(json.dumps(memory.to_dict())))
    assert not restored.update(cramped), "a restarted brain does not take it back either"
    memory.allow_again(cramped.id)  # the robustifier could not be told to forget it: it stands
    assert memory.update(cramped)


def test_a_ring_found_gone_is_forgotten_and_searched_for_again_where_it_now_hangs():
    body = story_body()
    body.memory.favourite_colours["woman_3"] = "green"
    body.memory.update(thing("ring", "green", 1.0, 2.3))
    body.gone = {"ring_green"}
    mission = run_states(body, State.APPROACHING_RING, woman="woman_3")
    assert mission.state == State.FINDING_RING and "not where it was trusted" in mission.reason
    assert [c for c in body.calls if c[0] in ("approach", "confirm", "view_point")] == [
        ("approach", "green ring"),
        ("confirm", "ring_green"),
        ("view_point", "ring_green"),
        ("approach", "a view of the green ring ring_green"),
        ("confirm", "ring_green"),
    ], "a second look from the view point before it counts as gone"
    assert ("forget", "ring_green") in body.calls and body.memory.of_colour("ring", "green") is None
    assert not [c for c in body.calls if c[0] in ("fine_approach", "pick_ring")], "no pick at the old place"
    assert mission.moved == {"ring:green": 1}
    body.gone, body.reveal = set(), [[thing("ring", "green", -1.0, -1.9, trusted=2)]]
    mission.step()  # FINDING_RING: the wander finds it at its new place
    assert mission.state == State.APPROACHING_RING
    mission.step()
    assert mission.state == State.APPROACHING_WOMAN_2 and body.memory.held_ring == "green"


def test_a_ring_that_no_point_sees_is_picked_at_its_estimate_not_forgotten():
    """gen_1001: a ring in a corridor narrower than the viewing distance. Unseen on the way, with
    no point to look from, the camera never could have seen it: its absence is no evidence."""
    body = story_body(failing={"view_point"})
    body.memory.favourite_colours["woman_3"] = "green"
    body.memory.update(thing("ring", "green", 1.0, 2.3))
    body.gone = {"ring_green"}  # no sighting of it on the way
    mission = run_states(body, State.APPROACHING_RING, woman="woman_3")
    assert mission.state == State.APPROACHING_WOMAN_2, mission.reason
    assert ("forget", "ring_green") not in body.calls and ("pick_ring", "green") in body.calls
    assert any(c[0] == "log" and "no point sees it" in c[1] for c in body.calls)


def test_a_ring_its_view_point_misses_is_looked_for_where_it_was_seen_from_before_it_is_forgotten():
    """gen_1036: a ring whose hole faces a wall 0.5 m off; the viewing point on its approach
    line, 64 deg off the axis, saw nothing. Where the camera saw it from, it sees it again."""
    body = story_body()
    body.memory.favourite_colours["woman_3"] = "green"
    body.memory.update(thing("ring", "green", 1.0, 2.3))
    body.seen_from["ring_green"] = (2.5, 1.0, 2.4)
    body.seen_only_from_there = {"ring_green"}
    mission = run_states(body, State.APPROACHING_RING, woman="woman_3")
    assert mission.state == State.APPROACHING_WOMAN_2, mission.reason
    approaches = [c[1] for c in body.calls if c[0] == "approach"]
    assert approaches == [
        "green ring",
        "a view of the green ring ring_green",
        "a view of the green ring ring_green",
        "the green ring ring_green",
    ], "the viewing point first, then where it was seen from, then back to pick it"
    assert ("forget", "ring_green") not in body.calls and ("pick_ring", "green") in body.calls


def test_a_ring_unseen_from_where_it_was_seen_from_is_picked_at_its_estimate_without_a_viewing_point():
    """gen_1076, gen_1077: a ring over a block in a 1 m corridor has no viewing point; the one look,
    from a place behind its block the detector had read it from once, saw nothing, and the true
    ring was forgotten as moved (gen_1076 found it again 550 s later). One look is no evidence: the
    robot comes back and picks at the estimate (a miss would measure it again)."""
    body = story_body(failing={"view_point"})
    body.memory.favourite_colours["woman_3"] = "green"
    body.memory.update(thing("ring", "green", 1.0, 2.3))
    body.seen_from["ring_green"] = (2.5, 1.0, 2.4)
    body.gone = {"ring_green"}  # no sighting of it anywhere
    mission = run_states(body, State.APPROACHING_RING, woman="woman_3")
    assert mission.state == State.APPROACHING_WOMAN_2, mission.reason
    assert ("forget", "ring_green") not in body.calls and ("pick_ring", "green") in body.calls
    assert [c[1] for c in body.calls if c[0] == "approach"][:3] == [
        "green ring",
        "a view of the green ring ring_green",
        "the green ring ring_green",
    ], "the look, then back to its approach point before the pick"
    assert any(
        c[0] == "log" and "one look from where it was seen from is no evidence" in c[1] for c in body.calls
    )


def test_a_ring_seen_only_from_its_view_point_is_picked_without_a_search():
    body = story_body()
    body.memory.favourite_colours["woman_3"] = "green"
    body.memory.update(thing("ring", "green", 1.0, 2.3))
    body.seen_only_from_afar = {"ring_green"}  # too high for the camera at its approach point
    mission = run_states(body, State.APPROACHING_RING, woman="woman_3")
    assert mission.state == State.APPROACHING_WOMAN_2, mission.reason
    approaches = [c[1] for c in body.calls if c[0] == "approach"]
    assert approaches == ["green ring", "a view of the green ring ring_green", "the green ring ring_green"]
    assert ("forget", "ring_green") not in body.calls and ("pick_ring", "green") in body.calls


@pytest.mark.parametrize("failing", [set(), {"approach"}])  # no pick-up point, a missed pick: below
def test_approaching_ring_picks_or_fails(failing):
    body = story_body(failing=failing)
    body.memory.favourite_colours["woman_2"] = "red"
    body.memory.update(thing("ring", "red", 2.3, -2.3))
    mission = run_states(body, State.APPROACHING_RING, woman="woman_2")
    expected = State.FAILED if failing else State.APPROACHING_WOMAN_2
    assert mission.state == expected
    assert (body.memory.held_ring == "red") is (not failing)


@pytest.mark.parametrize(
    "script, expected",
    [([yes(True)], State.DONE), ([yes(False)], State.FINDING_WOMAN), ([], State.FAILED)],
)
def test_approaching_woman_2_yes_no_or_no_answer(script, expected):
    body = story_body()
    body.memory.update(face("woman_3", -1.8, 2.4))
    body.memory.held_ring = "green"
    body.answers[("marry", "woman_3")] = script
    mission = run_states(body, State.APPROACHING_WOMAN_2, woman="woman_3")
    assert mission.state == expected
    assert ("woman_3" in body.memory.excluded_women) is (expected == State.FINDING_WOMAN)
    assert body.memory.held_ring == "green" and ("drop_ring",) not in body.calls, "her no keeps the ring"
    offered = body.calls.index(("offer_ring",))
    assert offered < body.calls.index(("ask", "marry", "woman_3")), "the ring is held out before she is asked"


def test_a_ring_that_cannot_be_offered_fails_the_delivery_without_asking():
    body = story_body(failing={"offer_ring"})
    body.memory.update(face("woman_3", -1.8, 2.4))
    body.memory.held_ring = "green"
    body.answers[("marry", "woman_3")] = [yes(True)]
    mission = run_states(body, State.APPROACHING_WOMAN_2, woman="woman_3")
    assert mission.state == State.FAILED and "could not offer the green ring" in mission.reason, (
        mission.reason
    )
    assert ("ask", "marry", "woman_3") not in body.calls


def test_a_refused_ring_goes_to_the_next_woman_who_likes_its_colour_without_a_new_pick():
    """gen_1: woman_5 and woman_1 both like black. The ring woman_5 refused is not dropped
    (a dropped ring cannot be picked again); the coin is already in the black well."""
    body = story_body(reveal=[])
    body.memory.preferences = ("dark", "long")
    for obj in (face("gargamel", 3.0, -1.2), face("woman_1", 1.0, -2.4), thing("ring", "black", 2.3, -2.3)):
        body.memory.update(obj)
    body.memory.favourite_colours["woman_1"] = "black"
    body.memory.coin_tossed_for, body.memory.held_ring = "black", "black"
    body.answers[("judge", "gargamel")] = [yes(True)]
    body.answers[("marry", "woman_1")] = [yes(True)]
    mission = Mission(
        body, MissionConfig(time_limit_s=10_000.0), state=State.APPROACHING_GARGAMEL_2, woman="woman_1"
    )
    assert mission.run() == State.DONE, mission.reason
    assert not [c for c in body.calls if c[0] in ("drop_ring", "pick_ring", "toss_coin", "wander")]


def test_a_held_ring_of_another_colour_is_let_go_before_the_toss():
    body = story_body()
    body.memory.favourite_colours["woman_3"] = "green"
    body.memory.held_ring = "red"
    mission = run_states(body, State.FINDING_CYLINDER, woman="woman_3")
    assert ("drop_ring",) in body.calls and body.memory.held_ring is None
    assert mission.state == State.APPROACHING_CYLINDER, mission.reason


def test_time_limit_ends_in_failed_with_the_state_named():
    body = story_body()
    mission = Mission(body, MissionConfig(time_limit_s=50.0))
    assert mission.run() == State.FAILED
    assert "time limit of 50 s" in mission.reason
    assert body.deadline == mission.deadline == 50.0, "the body's tasks end at the mission's deadline"


def test_a_task_ends_at_its_own_time_out_or_at_the_missions_deadline_whichever_comes_first():
    assert task_time_limit(100.0, 300.0, 900.0) == (400.0, False)
    assert task_time_limit(800.0, 300.0, 900.0) == (900.0, True)
    assert task_time_limit(0.0, 300.0, math.inf) == (300.0, False)


def test_memory_round_trip_keeps_what_was_learnt():
    body = story_body()
    Mission(body, MissionConfig(time_limit_s=10_000.0)).run()
    saved = body.memory.to_dict()
    fresh = Memory(GALLERY)
    fresh.restore(saved)
    assert fresh.to_dict() == saved
    assert fresh.person("woman_3").approach == body.memory.person("woman_3").approach


def test_brain_yaml_sets_every_mission_number():
    from pathlib import Path

    import yaml

    from erazem_ros.params import load_config

    params = yaml.safe_load((Path(__file__).parents[2] / "catkin_ws/src/brain/config/brain.yaml").read_text())
    config = load_config(MissionConfig, params)
    numbers = [
        f.name for f in dataclasses.fields(MissionConfig) if not isinstance(getattr(config, f.name), tuple)
    ]
    assert {name: getattr(config, name) for name in numbers} == {name: params[name] for name in numbers}
    with pytest.raises(ValueError, match="wander_passes"):
        load_config(MissionConfig, {**params, "wander_passes": "two"})


def test_a_face_trusted_as_gargamel_that_nobody_answers_for_gives_way_to_the_other_one():
    """gen_1072: woman_4 trusted as Gargamel beside her (first, best supported), the real one a
    second later; three asks at the false one had ended the mission. The false one is asked
    once: with another face to try, silence is not asked again from closer (nor the operator)."""
    body = story_body()
    false_gargamel = replace(face("gargamel", 1.45, 0.60), id="face_gargamel-1", count=9)
    real_gargamel = replace(face("gargamel", 1.78, -0.44), id="face_gargamel-2")
    body.memory.update(false_gargamel)
    body.memory.update(real_gargamel)
    nobody = TaskResult(False, "nobody answered")
    body.answers[("preferences", "gargamel")] = [nobody, yes(Prefs("dark", "long"))]
    mission = run_states(body, State.APPROACHING_GARGAMEL)
    assert mission.state == State.APPROACHING_GARGAMEL, mission.reason
    assert len([c for c in body.calls if c[0] == "ask"]) == 1, "one ask at the silent face"
    assert "asking the other face trusted as Gargamel, at (1.78, -0.44)" in mission.reason
    assert ("forget", "face_gargamel-1") in body.calls and body.memory.gargamel() == real_gargamel
    mission.step()
    assert mission.state == State.FINDING_WOMAN and body.memory.preferences == ("dark", "long")
    assert ("approach", "Gargamel") in body.calls[-5:], "the second face was approached"


def test_gargamel_not_understood_or_silent_at_every_face_fails_the_mission():
    body = story_body()
    body.memory.update(replace(face("gargamel", 1.45, 0.60), id="face_gargamel-1", count=9))
    body.memory.update(replace(face("gargamel", 1.78, -0.44), id="face_gargamel-2"))
    body.answers[("preferences", "gargamel")] = [TaskResult(False, "manual time-out", replied=True)]
    mission = run_states(body, State.APPROACHING_GARGAMEL)
    assert mission.state == State.FAILED and "not understood" in mission.reason, "he is there: no other face"

    body = story_body()
    body.memory.update(replace(face("gargamel", 1.45, 0.60), id="face_gargamel-1", count=9))
    body.memory.update(replace(face("gargamel", 1.78, -0.44), id="face_gargamel-2"))
    body.answers[("preferences", "gargamel")] = []  # silence at both
    mission = run_states(body, State.APPROACHING_GARGAMEL)
    assert mission.state == State.APPROACHING_GARGAMEL
    mission.step()
    assert mission.state == State.FAILED and "did not answer" in mission.reason
    assert len([c for c in body.calls if c[0] == "ask"]) == 4, "one ask at the first face, three at the last"
