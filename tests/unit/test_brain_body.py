"""brain.body: what each of the automaton's task calls decides, on fake ports and a fake sim clock.

How long a movement task may run and why it ends, a movement controller that dies mid-task,
confirming and watching objects, forgetting them, the points to stand at, the waits of a
conversation, and the wait for perception before the mission starts.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from brain.body import OTHER_TASK_TIMEOUT_S, BodyConfig, MovementGoal, RobotBody, other_wells
from brain.dialogue import MANUAL_ANNOUNCEMENT, WOMAN_COLOUR_QUESTION, Heard
from brain.memory import Memory, TrustedObject
from brain.sightings import Sighting
from erazem_world import load_world
from erazem_world.maps import world_occupancy
from movement.arm_points import ArmPointConfig, toss_coin_point
from movement.view_points import ViewConfig, viewing_point

GRID = world_occupancy(load_world("default"))
WELL = TrustedObject("cylinder-1", "cylinder", 1.8, -0.8, 0.2, (2.7, -0.8, math.pi), colour="green")
RING = TrustedObject("ring-1", "ring", 1.0, 2.0, 0.8, (1.0, 1.4, math.pi / 2), colour="red")


class FakeBody(RobotBody):
    """A RobotBody whose sim clock moves only when it waits, and whose movement controller ends
    each task after `task_takes_s` (None: never) with the next of `task_results` (the last one
    stays)."""

    def __init__(
        self,
        config: BodyConfig | None = None,
        memory: Memory | None = None,
        arm: ArmPointConfig | None = None,
    ) -> None:
        super().__init__(memory or Memory([]), config or BodyConfig(), arm)
        self.time = 100.0
        self.tick = 0.0  # sim s each look at the clock costs (a clock that runs by itself)
        self.shutting_down = False
        self.logged: list[tuple[str, bool]] = []
        self.sent: list[tuple[float, MovementGoal]] = []
        self.cancelled: list[float] = []
        self.task_takes_s: float | None = 20.0
        self.task_results: list[tuple[bool, str] | None] = [(True, "arrived")]
        self.connected: list[bool] = []  # controller_up answers, in turn; then True
        self.controller_returns = True
        self.said: list[str] = []
        self.images: list[object] = []
        self.prompts: list[str] = []
        self.forget_answer = (True, "forgotten")
        self.forget_calls: list[tuple[str, str]] = []
        self.views: list[ViewConfig | None] = []  # camera_view answers, in turn
        self.topics: list[set[str]] = []  # published_topics answers, in turn; then the last
        self.pose_then: tuple[float, float, float] | None = (0.5, 1.4, 1.0)  # pose_at's answer
        self.poses_asked: list[float] = []

    def now(self) -> float:
        self.time += self.tick
        return self.time

    def sleep(self, seconds: float) -> None:
        self.time += seconds

    def stopping(self) -> bool:
        return self.shutting_down

    def log(self, text: str, warn: bool = False) -> None:
        self.logged.append((text, warn))

    def robot_pose(self):
        return (0.0, 0.0, 0.0)

    def pose_at(self, stamp: float):
        self.poses_asked.append(stamp)
        return self.pose_then

    def send_task(self, goal: MovementGoal) -> None:
        self.sent.append((self.time, goal))

    def task_ended(self, timeout_s: float) -> bool:
        started = self.sent[-1][0]
        if self.task_takes_s is not None and self.time + timeout_s >= started + self.task_takes_s:
            self.time = max(self.time, started + self.task_takes_s)
            return True
        self.time += timeout_s
        return False

    def task_result(self):
        return self.task_results.pop(0) if len(self.task_results) > 1 else self.task_results[0]

    def cancel_task(self) -> None:
        self.cancelled.append(self.time)

    def controller_up(self) -> bool:
        return self.connected.pop(0) if self.connected else True

    def wait_for_controller(self, timeout_s: float) -> bool:
        self.time += 5.0 if self.controller_returns else timeout_s
        return self.controller_returns

    def say(self, text: str) -> None:
        self.said.append(text)

    def publish_image(self, image) -> None:
        self.images.append(image)

    def publish_prompt(self, prompt: str) -> None:
        self.prompts.append(prompt)

    def call_forget(self, service: str, object_id: str):
        self.forget_calls.append((service, object_id))
        return self.forget_answer

    def camera_view(self):
        return self.views.pop(0) if self.views else None

    def published_topics(self) -> set[str]:
        return self.topics.pop(0) if len(self.topics) > 1 else self.topics[0]


def warnings(body: FakeBody) -> list[str]:
    return [text for text, warn in body.logged if warn]


# ---- movement tasks -------------------------------------------------------------------------------


def test_a_task_is_sent_as_its_goal_and_ends_with_the_controllers_result():
    body = FakeBody()
    body.task_results = [(False, "no path to the well"), (True, "holding the ring")]
    result = body.toss_coin(WELL)
    assert (result.success, result.reason) == (False, "no path to the well")
    assert body.sent == [(100.0, MovementGoal("toss_coin", "green well", (1.8, -0.8, 0.0), 0.2))]
    assert body.time == pytest.approx(120.0) and body.cancelled == []
    assert body.pick_ring(RING).success
    assert body.sent[-1][1] == MovementGoal("pick_ring", "red ring", (1.0, 2.0, 0.0), 0.8)


def test_each_task_kind_gets_its_goal():
    body = FakeBody()
    body.localise()
    body.approach((1.0, 2.0, 0.5), "gargamel")
    body.fine_approach((1.0, 2.1, 0.5), "gargamel (closer)")
    body.drop_ring()
    body.offer_ring()
    body.wander_until(lambda: False, "a red ring")
    assert [goal for _, goal in body.sent] == [
        MovementGoal("localise", "start"),
        MovementGoal("approach", "gargamel", (1.0, 2.0, 0.5)),
        MovementGoal("fine_approach", "gargamel (closer)", (1.0, 2.1, 0.5)),
        MovementGoal("drop_ring", "refused ring"),
        MovementGoal("offer_ring", "ring for the woman faced"),
        MovementGoal("wander", "a red ring"),
    ]


def test_a_task_that_never_ends_is_cancelled_after_its_own_time_out():
    body = FakeBody()
    body.task_takes_s = None
    result = body.approach((1.0, 2.0, 0.0), "gargamel")
    assert not result.success and result.reason == "approach 'gargamel' took longer than its time-out"
    assert len(body.cancelled) == 1 and 400.0 < body.cancelled[0] - 100.0 <= 401.0


def test_the_missions_deadline_ends_a_task_before_its_own_time_out():
    body = FakeBody()
    body.task_takes_s, body.deadline = None, 160.0
    result = body.wander_until(lambda: False, "gargamel")
    assert not result.success and result.reason == "the mission's time limit came during wander 'gargamel'"
    assert 160.0 < body.cancelled[0] <= 161.0


def test_task_time_outs_come_from_the_config_and_an_unnamed_kind_gets_the_default():
    config = BodyConfig()
    assert config.task_timeout("wander") == 1200.0 and config.task_timeout("localise") == 90.0
    assert config.task_timeout("offer_ring") == OTHER_TASK_TIMEOUT_S == 300.0
    body = FakeBody(replace(config, task_timeout_s={"offer_ring": 30.0}))
    body.task_takes_s = None
    assert body.offer_ring().reason == "offer_ring 'ring for the woman faced' took longer than its time-out"
    assert 30.0 < body.cancelled[0] - 100.0 <= 31.0


def test_a_wander_is_cancelled_as_soon_as_what_it_searches_for_is_found():
    body = FakeBody()
    body.task_takes_s = None
    result = body.wander_until(lambda: body.time >= 130.0, "gargamel")
    assert result.success and result.reason == "gargamel found while wandering"
    assert len(body.cancelled) == 1 and 130.0 <= body.cancelled[0] < 131.0


def test_a_task_that_ends_without_a_result_fails_saying_so():
    body = FakeBody()
    body.task_results = [None]
    result = body.localise()
    assert not result.success and result.reason == "localise ended without a result"


def test_a_controller_that_dies_mid_task_is_waited_for_and_sent_the_task_again():
    body = FakeBody()
    body.connected = [True, False]  # gone at the second look
    assert body.approach((1.0, 2.0, 0.0), "gargamel").success
    assert [goal.label for _, goal in body.sent] == ["gargamel", "gargamel"]
    assert warnings(body) == [
        "brain: the movement controller went away during approach; waiting up to 60 s",
        "brain: the movement controller is back; sending approach 'gargamel' again",
    ]


def test_a_controller_that_does_not_come_back_fails_the_task():
    body = FakeBody()
    body.connected, body.controller_returns = [False], False
    result = body.approach((1.0, 2.0, 0.0), "gargamel")
    assert not result.success
    assert result.reason == "the movement controller went away during approach 'gargamel'"
    assert len(body.sent) == 1 and body.time == pytest.approx(160.0)


def test_a_task_at_shutdown_ends_at_once():
    body = FakeBody()
    body.shutting_down = True
    assert body.localise().reason == "shutting down" and len(body.sent) == 1


# ---- looking --------------------------------------------------------------------------------------


def test_a_well_seen_since_setting_off_is_confirmed_at_once():
    body = FakeBody()
    body.sightings.append(Sighting(90.0, "cylinder", "green", 1.8, -0.8))  # before setting off
    body.sightings.append(Sighting(99.0, "cylinder", "green", 1.85, -0.8))
    result = body.confirm(WELL, since=95.0)
    assert result.success and body.time == 100.0
    assert body.logged == [("brain: cylinder green cylinder-1: " + result.reason, False)]


def test_a_well_not_seen_is_looked_for_until_the_confirm_time_out_then_reported_gone():
    body = FakeBody()
    body.sightings.append(Sighting(90.0, "cylinder", "green", 1.8, -0.8))  # only before setting off
    result = body.confirm(WELL, since=95.0)
    assert not result.success and "not seen near (1.80, -0.80)" in result.reason
    assert body.time == pytest.approx(104.0, abs=0.11)


def test_a_sighting_that_arrives_while_standing_there_confirms_it():
    body = FakeBody()
    original_sleep = body.sleep

    def sleep_and_see(seconds: float) -> None:
        original_sleep(seconds)
        if body.time >= 102.0 and not body.sightings:
            body.sightings.append(Sighting(body.time, "cylinder", "green", 1.8, -0.78))

    body.sleep = sleep_and_see
    assert body.confirm(WELL, since=95.0).success and body.time == pytest.approx(102.0, abs=0.11)


def test_measuring_again_waits_for_enough_fresh_sightings_and_gives_their_median():
    body = FakeBody()
    original_sleep = body.sleep

    def sleep_and_see(seconds: float) -> None:  # the camera sees the well every half second
        original_sleep(seconds)
        if body.time - (body.sightings[-1].stamp if body.sightings else 100.0) >= 0.5:
            body.sightings.append(Sighting(body.time, "cylinder", "green", 1.82, -0.77))

    body.sleep = sleep_and_see
    result = body.measure(WELL, since=100.0)
    assert result.success and result.value == pytest.approx((1.82, -0.77))
    assert 101.4 < body.time < 101.95, "three sightings, then no more waiting"
    assert (
        "measured again from here: (1.820, -0.770) from 3 sightings (0.0 cm apart), 3.6 cm from"
        in body.logged[-1][0]
    )
    lonely = FakeBody()
    lonely.sightings.append(Sighting(100.5, "cylinder", "green", 1.82, -0.77))
    result = lonely.measure(WELL, since=100.0)
    assert not result.success and "fewer than 3: the trusted estimate stands" in result.reason
    assert lonely.time == pytest.approx(100.0 + lonely.config.measure_timeout_s, abs=0.11), (
        "waited the time-out"
    )


def test_at_the_time_out_two_agreeing_sightings_measure_and_two_that_disagree_do_not():
    """gen_1072, depth 100 ms late: a well trusted 5.5 cm off from frames of turns was seen twice
    standing at its approach point; the trusted estimate stood, and the coin missed (the simulator
    counts it within 8 cm of the centre)."""
    pair = FakeBody()
    pair.sightings += [
        Sighting(100.5, "cylinder", "green", 1.82, -0.77),
        Sighting(101.5, "cylinder", "green", 1.84, -0.76),
    ]
    result = pair.measure(WELL, since=100.0)
    assert result.success and result.value == pytest.approx((1.83, -0.765))
    assert pair.time == pytest.approx(100.0 + pair.config.measure_timeout_s, abs=0.11), "waited for a third"
    assert "from 2 sightings (2.2 cm apart)" in pair.logged[-1][0]
    apart = FakeBody()
    apart.sightings += [
        Sighting(100.5, "cylinder", "green", 1.82, -0.77),
        Sighting(101.5, "cylinder", "green", 1.90, -0.77),
    ]
    result = apart.measure(WELL, since=100.0)
    assert not result.success
    assert (
        result.reason == "seen 2 times from here, fewer than 3 and 8.0 cm apart: the trusted estimate stands"
    )


def test_watching_ends_when_found_or_after_the_watch_time_out():
    body = FakeBody()
    result = body.watch(lambda: body.time >= 101.0, "the ring of unknown colour")
    assert result.success and result.reason == "" and body.time == pytest.approx(101.0, abs=0.11)
    assert body.logged[-1] == ("brain: watched the ring of unknown colour: found", False)
    start = body.time
    result = body.watch(lambda: False, "a glimpsed face")
    assert not result.success and result.reason == "a glimpsed face: not what is searched for"
    assert body.time - start == pytest.approx(3.0, abs=0.11)  # watch_timeout_s
    start = body.time
    body.watch(lambda: False, "a glimpsed face", timeout_s=6.0)
    assert body.time - start == pytest.approx(6.0, abs=0.11)


def test_forgetting_tells_the_robustifier_and_a_robustifier_that_cannot_be_told_is_trusted_again():
    memory = Memory([])
    body = FakeBody(memory=memory)
    memory.update(WELL)
    memory.forget(WELL.id)
    body.forget(WELL)
    assert body.forget_calls == [("/robustifier_cylinders/forget", "cylinder-1")]
    assert warnings(body) == ["brain: /robustifier_cylinders/forget forgets cylinder-1: forgotten"]
    assert not memory.update(WELL), "a re-send of the forgotten id stays ignored"
    body.forget_answer = (False, "service /robustifier_rings/forget not available")
    memory.update(RING)
    memory.forget(RING.id)
    body.forget(RING)
    assert warnings(body)[-1] == (
        "brain: could not make /robustifier_rings/forget forget ring-1: "
        "service /robustifier_rings/forget not available"
    )
    assert memory.update(RING), "the robustifier still trusts it: its re-sends count again"


def test_a_new_trusted_object_is_stored_and_logged_once():
    body = FakeBody()
    assert body.trust(WELL)
    assert not body.trust(replace(WELL, count=9)), "a re-send updates it"
    assert body.memory.objects("cylinder")[0].count == 9
    assert body.logged == [("brain: new trusted cylinder green at (1.80, -0.80)", False)]


# ---- where to stand -------------------------------------------------------------------------------


def test_other_wells_are_the_trusted_wells_but_the_object_itself():
    memory = Memory([])
    for obj in (WELL, replace(WELL, id="cylinder-2", x=-1.0, y=0.5), RING):
        memory.update(obj)
    assert other_wells(memory, WELL) == [(-1.0, 0.5)]
    assert sorted(other_wells(memory, RING)) == [(-1.0, 0.5), (1.8, -0.8)]


def test_arm_and_view_points_need_a_map():
    body = FakeBody()
    for result in (body.toss_coin_point(WELL), body.pick_ring_point(RING), body.view_point(WELL)):
        assert not result.success and result.reason == "no map yet"


def test_the_toss_point_is_movements_for_the_trusted_wells_and_none_that_fits_is_the_reason():
    memory = Memory([])
    memory.update(WELL)
    body = FakeBody(memory=memory)
    body.grid = GRID
    result = body.toss_coin_point(WELL)
    assert result.success and result.value == toss_coin_point(WELL.xy, WELL.approach, GRID, [])
    assert math.dist(result.value[:2], WELL.xy) == pytest.approx(
        ArmPointConfig().coin_best_reach_m, abs=0.003
    )
    for i, angle in enumerate(np.arange(6) * math.pi / 3):  # wells all round, where the robot would stand
        x, y = WELL.x + 0.4 * math.cos(angle), WELL.y + 0.4 * math.sin(angle)
        memory.update(replace(WELL, id=f"cylinder-{i + 2}", x=x, y=y))
    result = body.toss_coin_point(WELL)
    assert not result.success and "by the well at" in result.reason


def test_the_arm_stands_follow_the_configured_reach_and_margin():
    body = FakeBody(arm=ArmPointConfig(coin_best_reach_m=0.42))
    body.grid = GRID
    result = body.toss_coin_point(WELL)
    assert result.success and math.dist(result.value[:2], WELL.xy) == pytest.approx(0.42, abs=0.003)
    roomy = FakeBody(arm=ArmPointConfig(margin_m=1.5))  # no stand on the map keeps 1.5 m to every wall
    roomy.grid = GRID
    for result in (roomy.toss_coin_point(WELL), roomy.pick_ring_point(RING), roomy.view_point(WELL)):
        assert not result.success, result


def test_the_view_point_uses_the_cameras_view_read_once_and_the_kinects_until_it_is_known():
    body = FakeBody()
    body.grid = GRID
    mounted = ViewConfig(camera_height_m=0.6, camera_forward_m=0.2)
    body.views = [None, mounted]
    first = body.view_point(RING)
    assert first.success and first.value == viewing_point(
        (1.0, 2.0, 0.8), RING.approach, GRID, [], ViewConfig()
    )
    second = body.view_point(RING)
    assert second.value == viewing_point((1.0, 2.0, 0.8), RING.approach, GRID, [], mounted)
    assert second.value != first.value
    assert body.view_point(RING).value == second.value and body.views == [], "read once"


def test_the_place_a_ring_was_seen_from_is_a_view_of_it_when_free_in_sight_and_not_the_one_tried():
    body = FakeBody()
    assert body.seen_from_point(RING).reason == "no map yet"
    body.grid = GRID
    never = body.seen_from_point(RING)
    assert not never.success and "(0 places)" in never.reason, "never seen"
    # the last inside the ring, the first 1.3 m from it: nearer than its viewing distance (1.43 m) and a margin
    for stamp, (x, y) in enumerate([(1.0, 0.7), (1.0, 0.3), (2.2, 0.8), (1.0, 2.05)]):
        body.sightings.append(Sighting(stamp, "ring", "red", 1.02, 1.98, (x, y)))
    body.sightings.append(Sighting(5.0, "ring", "green", 1.0, 2.0, (0.2, 0.2)))  # another colour
    body.sightings.append(Sighting(6.0, "ring", "red", 2.5, 2.0, (0.3, 0.3)))  # another ring
    view = body.seen_from_point(RING)
    assert view.success and view.value[:2] == (1.0, 0.3), "the nearest to the robot at (0, 0) far enough out"
    assert view.value[2] == pytest.approx(math.pi / 2), "facing the ring"
    again = body.seen_from_point(RING, besides=(1.1, 0.35, 0.0))
    assert again.success and again.value[:2] == (2.2, 0.8), "not the view already tried"
    assert body.seen_from_point(RING, besides=(2.2, 0.8, 0.0)).value[:2] == (1.0, 0.3)
    body.sightings.clear()
    body.sightings.append(Sighting(7.0, "ring", "red", 1.0, 2.0, (1.0, 2.05)))  # no room for the robot
    none = body.seen_from_point(RING)
    assert not none.success and "none of the places" in none.reason and "(1 places)" in none.reason


# ---- talking --------------------------------------------------------------------------------------


def test_showing_a_picture_publishes_it_and_gives_the_display_its_settle_time():
    body = FakeBody()
    face = TrustedObject("face-1", "face", 0.0, 0.0, 0.3, (0.0, -0.6, 0.0), label="woman_1", image="crop")
    body.show_image(face)
    assert body.images == ["crop"] and body.time == pytest.approx(100.5) and body.logged == []
    body.show_image(replace(face, image=None))
    assert body.images[-1] is None
    assert warnings(body) == ["brain: no picture of woman_1 to show; showing an empty image"]


def test_an_answer_heard_before_the_question_is_dropped_and_the_reply_to_it_counts():
    body = FakeBody()
    body.replies.put(Heard("blue"))  # heard while the robot drove up: not an answer to this question

    def say(text: str) -> None:
        body.said.append(text)
        body.replies.put(Heard("My favourite colour is green"))

    body.say = say
    result = body.ask("colour", "woman_1", first_try=True)
    assert result.success and result.value == "green"
    assert body.said == [WOMAN_COLOUR_QUESTION] and body.stats.asked == 1
    assert body.logged[-1] == (f"brain: asked woman_1 (colour): {result.reason}", False)


def test_nobody_answering_a_first_try_ends_after_the_reply_time_out():
    body = FakeBody(BodyConfig(reply_timeout_s=2.0))
    body.tick = 0.5  # the sim clock runs while the replies queue is polled
    result = body.ask("marry", "woman_1", first_try=True)
    assert not result.success and result.reason == "nobody answered within 2 s"
    assert 102.0 <= body.time <= 103.0 and body.prompts == []


def test_after_two_failed_tries_the_operator_is_prompted_and_a_typed_answer_counts():
    body = FakeBody(BodyConfig(reply_timeout_s=2.0, manual_timeout_s=10.0))
    body.tick = 0.5
    body.typed.put("red")
    result = body.ask("colour", "woman_1", first_try=False)
    assert result.success and result.value == "red"
    assert body.said[-1] == MANUAL_ANNOUNCEMENT and len(body.prompts) == 1
    assert warnings(body) == [f"brain: operator, please answer on /speech/manual: {body.prompts[0]}"]
    assert (body.stats.asked, body.stats.manual) == (1, 1)


# ---- starting -------------------------------------------------------------------------------------


class WallClock:
    def __init__(self) -> None:
        self.time = 0.0

    def __call__(self) -> float:
        return self.time

    def sleep(self, seconds: float) -> None:
        self.time += seconds


def test_the_brain_waits_for_every_detector_and_says_what_it_waits_for_every_15_s():
    body, wall = FakeBody(), WallClock()
    topics = ["/face_detections_raw", "/ring_detections_raw"]
    body.topics = [set()] * 20 + [{"/ring_detections_raw"}] * 15 + [set(topics) | {"/rosout"}]
    missing = body.wait_for_publishers(topics, 600.0, clock=wall, sleep=wall.sleep)
    assert missing == [] and wall.time == pytest.approx(35.0)  # a look a second
    assert [text for text, _ in body.logged] == [
        "brain: waiting for perception: /face_detections_raw, /ring_detections_raw (training?)",
        "brain: waiting for perception: /face_detections_raw, /ring_detections_raw (training?)",
        "brain: waiting for perception: /face_detections_raw (training?)",
    ]
    assert warnings(body) == []


def test_after_the_perception_time_out_the_brain_starts_without_the_missing_detector():
    body, wall = FakeBody(), WallClock()
    body.topics = [{"/ring_detections_raw"}]
    missing = body.wait_for_publishers(
        ["/face_detections_raw", "/ring_detections_raw"], 5.0, clock=wall, sleep=wall.sleep
    )
    assert missing == ["/face_detections_raw"] and 5.0 < wall.time <= 6.0
    assert warnings(body) == ["brain: starting although /face_detections_raw still have no publisher"]


def test_detections_arrive_as_trusted_objects_glimpses_and_sightings_and_bad_ones_are_logged_once():
    import rospy

    from erazem_ros.detections import detection_msg

    def ring(x: float):
        return detection_msg(
            rospy.Time(12.5), "map", "ring-3", "ring", (x, 2.0, 0.8), 0.0, (1.0, 1.4, 1.57), colour="red"
        )

    body = FakeBody()
    body.on_detection(ring(1.0))
    assert body.memory.of_colour("ring", "red").x == 1.0
    body.on_raw_detection(ring(1.1))
    assert [(s.x, s.seen_from, s.turn_rate) for s in body.sightings] == [(1.1, (0.5, 1.4), 0.0)]
    assert body.poses_asked == [12.5, 12.3], "where the base stood when the frame was taken, and turned from"
    body.pose_then = None
    body.on_raw_detection(ring(1.1))
    assert body.sightings[-1].seen_from is None, "tf knew no pose: no place to go back to"
    assert body.sightings[-1].turn_rate is None
    body.sightings.pop()
    body.on_glimpse(ring(1.2))
    assert [g.x for g in body.memory.glimpses("ring", body.now(), 6.0)] == [1.2]
    for _ in range(3):
        body.on_detection(ring(math.nan))
        body.on_raw_detection(ring(math.nan))
    assert len([w for w in warnings(body) if "bad detection ignored" in w]) == 1, "once per 5 s"
    assert not [w for w in warnings(body) if "bad  ignored" in w], "bad raw detections are dropped quietly"
    body.time += 5.0
    body.on_detection(ring(math.nan))
    assert len([w for w in warnings(body) if "bad detection ignored" in w]) == 2
