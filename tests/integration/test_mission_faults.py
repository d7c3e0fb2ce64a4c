"""The mission under every sensor and person fault at once (rostest erazem_tests mission_faults.test).

In the small mission room (tests/worlds/mission_room.yaml), with the simulator's faults
switched on by launch arguments: depth noise x3, 30 % of the Kinect frames lost, depth
stamped 100 ms off RGB, odometry drift x3, and people who mumble half their answers.
While the brain looks for the woman, the test kidnaps the robot 1 m
(/sim/teleport_robot; odometry does not notice). The localiser must say it is lost, be
back within 10 cm, and the mission must end DONE with no collision and no node dead.
"""

import math

import numpy as np
import pytest
from fault_drivers import Kidnap, LocalisationErrors, Watch, run_until_final

from erazem_world.loader import load_world
from pybullet_bridge.people import MUMBLE_TEMPLATES
from support import REPO_ROOT, NodeLog, Nodes, exit_codes, wait_until

pytestmark = pytest.mark.integration

WORLD = load_world(REPO_ROOT / "tests/worlds/mission_room.yaml")
WALL_LIMIT_S = 1000.0
KIDNAP_IN = ("FINDING_WOMAN", "APPROACHING_WOMAN")
ROBOT_NODES = ("/brain", "/movement", "/planner", "/localiser", "/ring_detector", "/face_detector")


@pytest.fixture(scope="module")
def mission(ros_node):
    rospy = ros_node
    watch = Watch(rospy)
    localisation = LocalisationErrors(rospy, watch)
    launch = Nodes(*ROBOT_NODES, "/pybullet_bridge")
    assert wait_until(launch.alive, 120.0), f"final_task.launch did not come up:\n{launch.log_tail(10)}"
    rospy.wait_for_service("/sim/teleport_robot", 30.0)
    kidnap = Kidnap(WORLD, KIDNAP_IN)
    run_until_final(watch, lambda: kidnap.poll(watch), WALL_LIMIT_S)
    watch.stop()
    localisation.stop()
    return {
        "states": list(watch.states),
        "events": list(watch.events),
        "kidnap": kidnap.done,
        "errors": np.array(localisation.errors),
    }


def named(events, kind):
    return [e for e in events if e.get("event") == kind]


def test_the_mission_ends_done(mission):
    states = mission["states"]
    assert states and states[-1] == "DONE", f"states {states}"
    assert [c["colour"] for c in named(mission["events"], "coin_tossed")] == ["green"]


def test_people_mumbled_and_were_asked_again(mission):
    answers = [e["text"] for e in named(mission["events"], "answered")]
    mumbled = [a for a in answers if a in MUMBLE_TEMPLATES]
    assert mumbled, f"nobody mumbled in {len(answers)} answers: {answers}"
    assert len(answers) - len(mumbled) >= 4, "the four answers the mission needs were not all heard"


def test_the_kidnapped_robot_was_found_again_within_10_cm(mission):
    assert mission["kidnap"], f"no kidnap: the brain never got to {KIDNAP_IN}: {mission['states']}"
    kidnapped = mission["kidnap"]["sim_s"]
    lost = [line for line in NodeLog("/localiser").text().splitlines() if "lost:" in line]
    assert lost, "the localiser never said it was lost"
    errors = mission["errors"]
    after = errors[errors[:, 0] > kidnapped]
    assert len(after) > 50, "too few localisation samples after the kidnap"
    assert after[:20, 1].max() > 0.5, "the kidnap did not put the estimate off"
    bad = np.nonzero((after[:, 1] >= 0.1) | (after[:, 2] >= math.radians(5)))[0]
    assert len(bad) < len(after), "never back within 10 cm and 5 deg"
    recovered = after[bad[0] :] if len(bad) else after
    back = recovered[np.argmax((recovered[:, 1] < 0.1) & (recovered[:, 2] < math.radians(5)))]
    assert back[0] - kidnapped < 60.0, f"back within 10 cm only {back[0] - kidnapped:.1f} s after the kidnap"
    print(
        f"test: kidnapped 1 m at {kidnapped:.1f} s in {mission['kidnap']['in']}: off {after[:20, 1].max():.2f} m, "
        f"back within 10 cm {back[0] - kidnapped:.1f} s later; {len(lost)} 'lost' line(s)"
    )
    final = errors[-20:]
    assert final[:, 1].max() < 0.1, f"the mission ended with the estimate {final[:, 1].max():.2f} m off"


def test_no_collision_and_no_node_died(mission):
    assert named(mission["events"], "collision") == []
    for node in ROBOT_NODES:
        assert exit_codes(node) == [], f"{node} died:\n{NodeLog(node).tail(20)}"
