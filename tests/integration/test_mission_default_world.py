"""The whole mission on the default world: final_task.launch, brain included, judged by /sim/events.

The default world's story: Gargamel likes long dark hair; he rejects the
nearest match (woman_1), woman_2 he likes but she will not marry him (after
her red ring was brought), woman_3 (green) says yes. So both "no" loops run.
The camera runs at 320 x 240 and the simulator as fast as the CPU allows, so
the file fits a loaded 2-core CI machine; the mission gets 10 simulated minutes.
"""

# harness-timeout: 1700

import json
import threading
import time

import pytest

from brain.dialogue import parse_yes_no
from erazem_world.loader import load_world

pytestmark = pytest.mark.integration

WORLD = load_world("default")
SIM_LIMIT_S = 600.0
WALL_LIMIT_S = 1500.0


@pytest.fixture(scope="module")
def mission(roslaunch, ros_node, tmp_path_factory):
    from std_msgs.msg import String

    rospy = ros_node
    out = tmp_path_factory.mktemp("mission")
    states, events, lock = [], [], threading.Lock()

    def on_state(msg):
        with lock:
            states.append((rospy.get_time(), msg.data))

    def on_event(msg):
        with lock:
            events.append(json.loads(msg.data))

    rospy.Subscriber("/brain/state", String, on_state, queue_size=20)
    rospy.Subscriber("/sim/events", String, on_event, queue_size=100)
    launch = roslaunch(
        "launch/final_task.launch",
        world="default",
        initial_x=WORLD.robot.x,
        initial_y=WORLD.robot.y,
        initial_yaw=WORLD.robot.yaw,
        real_time_factor=0,
        camera_width=320,
        camera_height=240,
        memory_file=str(out / "brain.json"),
        speech_dir=str(out / "speech"),
        time_limit_s=SIM_LIMIT_S,
    )
    started = time.monotonic()
    while time.monotonic() - started < WALL_LIMIT_S:
        with lock:
            if states and states[-1][1] in ("DONE", "FAILED"):
                break
        assert launch.alive(), "final_task.launch died (see the ROS logs)"
        time.sleep(1.0)
    brain = json.loads((out / "brain.json").read_text()) if (out / "brain.json").exists() else {}
    with lock:
        return {
            "states": list(states),
            "events": list(events),
            "brain": brain,
            "wall_s": time.monotonic() - started,
        }


def named(events, kind):
    return [e for e in events if e.get("event") == kind]


def test_mission_ends_done_within_ten_sim_minutes(mission):
    states = mission["states"]
    assert states, "the brain published no state"
    final_time, final = states[-1]
    assert final == "DONE", (
        f"ended in {final}: {mission['brain'].get('reason')}; states {[s for _, s in states]}"
    )
    assert final_time - states[0][0] <= SIM_LIMIT_S


def test_coin_ring_and_yes_are_for_the_accepted_woman(mission):
    bride = next(p for p in WORLD.women if p.will_marry and p.id in WORLD.gargamel.likes)
    events = mission["events"]
    assert bride.favourite_colour in [e["colour"] for e in named(events, "coin_tossed")]
    assert bride.favourite_colour in [e["colour"] for e in named(events, "ring_picked")]
    delivered = named(events, "ring_delivered")
    assert {"colour": bride.favourite_colour, "woman": bride.id} in [
        {"colour": e["colour"], "woman": e["woman"]} for e in delivered
    ]
    answers = [e["text"] for e in named(events, "answered") if e["who"] == bride.id]
    assert answers and parse_yes_no(answers[-1]) is True


def test_both_no_loops_ran(mission):
    events = mission["events"]
    gargamel = [e["text"] for e in named(events, "answered") if e["who"] == "gargamel"]
    assert False in [parse_yes_no(t) for t in gargamel], "Gargamel rejected a woman"
    refusals = [
        e for e in named(events, "answered") if e["who"] != "gargamel" and parse_yes_no(e["text"]) is False
    ]
    assert refusals, "a woman refused to marry him"
    assert [s for _, s in mission["states"]].count("FINDING_WOMAN") >= 3


def test_gargamel_judged_only_after_the_picture(mission):
    texts = [e["text"] for e in named(mission["events"], "answered") if e["who"] == "gargamel"]
    assert "I do not see anybody to judge." not in texts


def test_no_collision(mission):
    assert named(mission["events"], "collision") == []
