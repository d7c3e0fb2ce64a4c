"""The whole mission on the default world: final_task.launch, brain included, judged by /sim/events.

The default world's story: Gargamel likes long dark hair; he rejects the
nearest match (woman_1), woman_2 he likes but she will not marry him (after
her red ring was brought), woman_3 (green) says yes. Gargamel's "no" loop
always runs; woman_2's refusal only when she is found before woman_3 (the
robot goes to the nearest woman who matches that it knows of).
The camera runs at 320 x 240 and the simulator as fast as the CPU allows, so
the file fits a loaded 2-core CI machine; the mission gets 10 simulated minutes.
rostest erazem_tests mission_default_world.test starts final_task.launch so.
"""

import json
import threading
import time
from pathlib import Path

import pytest

from brain.dialogue import parse_yes_no
from erazem_world.loader import load_world
from support import NodeLog, Nodes, wait_until

pytestmark = pytest.mark.integration

WORLD = load_world("default")
SIM_LIMIT_S = 600.0
WALL_LIMIT_S = 1500.0
ROBOT_NODES = (
    "/brain",
    "/movement",
    "/planner",
    "/localiser",
    "/map_server",
    "/face_detector",
    "/ring_detector",
    "/cylinder_detector",
    "/robustifier_faces",
    "/robustifier_rings",
    "/robustifier_cylinders",
    "/greeter",
)


@pytest.fixture(scope="module")
def mission(ros_node):
    from std_msgs.msg import String

    rospy = ros_node
    memory = Path(rospy.get_param("/brain/memory_file"))
    states, events, lock = [], [], threading.Lock()

    def on_state(msg):
        with lock:
            states.append((rospy.get_time(), msg.data))

    def on_event(msg):
        with lock:
            events.append(json.loads(msg.data))

    rospy.Subscriber("/brain/state", String, on_state, queue_size=20)
    rospy.Subscriber("/sim/events", String, on_event, queue_size=100)
    assert rospy.get_param("/brain/time_limit_s") == SIM_LIMIT_S
    initial = [rospy.get_param(f"/localiser/initial_pose_{k}") for k in "xya"]
    assert initial == pytest.approx([WORLD.robot.x, WORLD.robot.y, WORLD.robot.yaw], abs=1e-3)
    launch = Nodes("/brain", "/movement", "/planner", "/localiser", "/face_detector", "/pybullet_bridge")
    assert wait_until(launch.alive, 120.0), f"final_task.launch did not come up:\n{launch.log_tail(10)}"
    started = time.monotonic()
    while time.monotonic() - started < WALL_LIMIT_S:
        with lock:
            if states and states[-1][1] in ("DONE", "FAILED"):
                break
        assert launch.alive(), f"a node of final_task.launch died:\n{launch.log_tail(10)}"
        time.sleep(1.0)
    fresh = memory.exists() and memory.stat().st_mtime > time.time() - (time.monotonic() - started) - 60
    brain = json.loads(memory.read_text()) if fresh else {}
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


def test_a_ring_is_delivered_only_where_it_is_offered_before_the_marriage_question(mission):
    """Handing over is an act: the simulator's ring_delivered fires when the arm holds the ring
    out to the woman the robot faces (offer_ring), not when a carried ring passes a woman."""
    answered = named(mission["events"], "answered")
    delivered = named(mission["events"], "ring_delivered")
    assert delivered, "the ring was never offered"
    for delivery in delivered:
        replies = [
            e["text"]
            for e in answered
            if e["who"] == delivery["woman"] and delivery["time"] <= e["time"] <= delivery["time"] + 60.0
        ]
        assert replies and parse_yes_no(replies[0]) is not None, (
            f"{delivery} was not followed by her answer to the marriage question: {replies}"
        )


def test_every_no_led_back_to_finding_a_woman(mission):
    answered = named(mission["events"], "answered")
    gargamel_no = [e for e in answered if e["who"] == "gargamel" and parse_yes_no(e["text"]) is False]
    refusals = [e for e in answered if e["who"] != "gargamel" and parse_yes_no(e["text"]) is False]
    assert gargamel_no, "Gargamel rejected a woman (woman_1, the nearest match)"
    assert [e["who"] for e in refusals] in ([], ["woman_2"]), refusals
    states = [s for _, s in mission["states"]]
    assert states.count("FINDING_WOMAN") == 1 + len(gargamel_no) + len(refusals), states


def test_gargamel_judged_only_after_the_picture(mission):
    texts = [e["text"] for e in named(mission["events"], "answered") if e["who"] == "gargamel"]
    assert "I do not see anybody to judge." not in texts


def test_no_collision(mission):
    assert named(mission["events"], "collision") == []


def test_no_robot_node_logged_an_error(mission):
    """An ERROR on /rosout reads as a fault to whoever watches it; a mission that went well logs none."""
    errors = {
        node: [line for line in NodeLog(node).text().splitlines() if line.startswith("[rosout][ERROR]")]
        for node in ROBOT_NODES
    }
    assert all(NodeLog(node).files() for node in ROBOT_NODES), "a robot node's log file is missing"
    assert not any(errors.values()), {node: lines[:3] for node, lines in errors.items() if lines}
