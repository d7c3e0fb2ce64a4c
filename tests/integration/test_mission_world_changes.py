"""The mission copes with a world that changes (rostest erazem_tests mission_world_changes.test).

In the small mission room (tests/worlds/mission_room.yaml) the test, through the simulator's /sim/place_object:
- moves the green well 3.3 m once the robot has trusted it and before the coin is
  tossed: the brain must see on its way that the well is not there, forget it
  (and make its robustifier forget it), find it again and toss the coin into it
  at its new place;
- drops a cube 0.7 m ahead of the robot while it drives to the ring: the planner
  must go around it without touching it.
The mission must end DONE, with no collision.
"""

import json
import math
import threading
import time

import pytest

from erazem_world.loader import load_world
from support import REPO_ROOT, NodeLog, Nodes, exit_codes, wait_until

pytestmark = pytest.mark.integration

WORLD = load_world(REPO_ROOT / "tests/worlds/mission_room.yaml")
WALL_LIMIT_S = 1000.0
WELL_NEW_PLACE = (-1.2, -1.2)  # 3.3 m from where mission_room puts it, free of walls and people
MOVE_IN = ("APPROACHING_GARGAMEL_2", "FINDING_CYLINDER", "APPROACHING_CYLINDER")
DROP_IN = ("FINDING_RING", "APPROACHING_RING")
ROBOT_NODES = (
    "/brain",
    "/movement",
    "/planner",
    "/localiser",
    "/robustifier_cylinders",
    "/cylinder_detector",
)


@pytest.fixture(scope="module")
def mission(ros_node):
    from nav_msgs.msg import Odometry
    from std_msgs.msg import String

    from erazem_msgs.msg import ObjectDetection
    from erazem_msgs.srv import SimPlaceObject

    rospy = ros_node
    states, events, trusted, truth, lock = [], [], [], [], threading.Lock()
    rospy.Subscriber("/brain/state", String, lambda m: states.append(m.data), queue_size=20)
    rospy.Subscriber("/sim/events", String, lambda m: events.append(json.loads(m.data)), queue_size=100)
    rospy.Subscriber("/cylinder_detections", ObjectDetection, lambda m: trusted.append(m), queue_size=50)
    rospy.Subscriber("/sim/ground_truth", Odometry, lambda m: truth.append(m), queue_size=5)
    launch = Nodes(*ROBOT_NODES, "/pybullet_bridge")
    assert wait_until(launch.alive, 120.0), f"final_task.launch did not come up:\n{launch.log_tail(10)}"
    rospy.wait_for_service("/sim/place_object", 30.0)
    place = rospy.ServiceProxy("/sim/place_object", SimPlaceObject)
    started, changes = time.monotonic(), {}
    while time.monotonic() - started < WALL_LIMIT_S:
        with lock:
            state = states[-1] if states else ""
        if state in ("DONE", "FAILED"):
            break
        green_trusted = any(m.color == "green" for m in list(trusted))
        if "well" not in changes and state in MOVE_IN and green_trusted:
            reply = place("cylinder:green", *WELL_NEW_PLACE)
            assert reply.success, reply.message
            changes["well"] = (state, reply.message)
        if "cube" not in changes and state in DROP_IN and truth:
            odom = truth[-1].twist.twist.linear.x
            pose = truth[-1].pose.pose
            yaw = 2.0 * math.atan2(pose.orientation.z, pose.orientation.w)
            if odom > 0.1:
                for ahead in (0.7, 0.9):
                    x, y = pose.position.x + ahead * math.cos(yaw), pose.position.y + ahead * math.sin(yaw)
                    reply = place("cube", x, y)
                    if reply.success:
                        changes["cube"] = (state, reply.message)
                        break
        time.sleep(0.2)
    return {"states": list(states), "events": list(events), "changes": changes}


def named(events, kind):
    return [e for e in events if e.get("event") == kind]


def test_the_well_was_moved_after_it_was_trusted_and_a_cube_dropped(mission):
    assert "well" in mission["changes"], f"the green well was never trusted in time: {mission['states']}"
    assert "cube" in mission["changes"], f"no cube could be dropped ahead of the robot: {mission['states']}"


def test_the_mission_ends_done_with_the_coin_in_the_moved_well(mission):
    states = mission["states"]
    assert states and states[-1] == "DONE", f"states {states}"
    coins = named(mission["events"], "coin_tossed")
    assert [c["colour"] for c in coins] == ["green"], coins


def test_the_brain_noticed_the_well_was_gone_and_its_robustifier_forgot_it(mission):
    brain = NodeLog("/brain").text()
    assert "not where it was trusted" in brain
    assert "forgotten (not where it was trusted)" in NodeLog("/robustifier_cylinders").text()
    after_move = mission["states"][mission["states"].index(mission["changes"]["well"][0]) :]
    assert "FINDING_CYLINDER" in after_move


def test_no_collision_and_no_node_died(mission):
    assert named(mission["events"], "collision") == []
    for node in ROBOT_NODES:
        assert exit_codes(node) == [], f"{node} died:\n{NodeLog(node).tail(20)}"
