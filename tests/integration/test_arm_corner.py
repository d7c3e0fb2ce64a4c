"""The arm in a corner beside a block (rostest erazem_tests arm_corner.test).

tests/worlds/corner_room.yaml: the green ring hangs 12 cm in front of the south wall, 0.40 m
from the east wall and 0.20 m from a block flush against the south wall. The brain starts at
FINDING_RING for woman_a (green, the coin already tossed: ~start_from) with the robot 1.5 m
away: it must localise, trust the ring, find a stand with room between the block and the
east wall, measure the ring again from its approach point and pick it up, touching nothing.
"""

import math

import pytest
from fault_drivers import Watch, run_until_final

from erazem_world.loader import load_world
from support import REPO_ROOT, NodeLog, Nodes, exit_codes, wait_until

pytestmark = pytest.mark.integration

WORLD = load_world(REPO_ROOT / "tests/worlds/corner_room.yaml")
RING = WORLD.rings[0]
BLOCK = WORLD.walls[-1]
WALL_LIMIT_S = 500.0
PICK_BY_SIM_S = 150.0  # localise turn, trust, approach, measure, fine approach, reach: ~60 sim s
ROBOT_NODES = ("/brain", "/movement", "/planner", "/localiser", "/robustifier_rings", "/ring_detector")


@pytest.fixture(scope="module")
def run(ros_node):
    rospy = ros_node
    watch = Watch(rospy)
    launch = Nodes(*ROBOT_NODES, "/pybullet_bridge")
    assert wait_until(launch.alive, 120.0), f"final_task.launch did not come up:\n{launch.log_tail(10)}"
    picked_at_pose = {}

    def note_the_pose_at_the_pick() -> None:
        if not picked_at_pose and any(e.get("event") == "ring_picked" for e in watch.events):
            picked_at_pose["pose"] = watch.true_pose()

    def going_on() -> bool:
        return not picked_at_pose and rospy.get_time() <= PICK_BY_SIM_S

    run_until_final(watch, note_the_pose_at_the_pick, WALL_LIMIT_S, going_on)
    watch.stop()
    return {"events": list(watch.events), "states": list(watch.states), "pose": picked_at_pose.get("pose")}


def test_the_ring_in_the_corner_is_picked_up_in_time(run):
    picks = [e for e in run["events"] if e.get("event") == "ring_picked"]
    assert [p["colour"] for p in picks] == ["green"], f"events {run['events']}, states {run['states']}"
    assert float(picks[0]["time"]) <= PICK_BY_SIM_S


def test_the_robot_stood_clear_of_the_block_and_the_walls_with_the_ring_on_its_right(run):
    x, y, yaw = run["pose"]
    half = BLOCK.length / 2.0
    to_block = math.hypot(max(abs(x - BLOCK.x) - half, 0.0), max(abs(y - BLOCK.y) - half, 0.0))
    assert to_block >= 0.18, f"the base at ({x:.2f}, {y:.2f}) overlaps the block ({to_block:.2f} m)"
    assert 1.95 - x >= 0.18 and y - (-1.95) >= 0.18, f"the base at ({x:.2f}, {y:.2f}) is in a wall"
    ahead = math.cos(yaw) * (RING.x - x) + math.sin(yaw) * (RING.y - y)
    right = math.sin(yaw) * (RING.x - x) - math.cos(yaw) * (RING.y - y)
    assert abs(ahead) < 0.08 and 0.25 <= right <= 0.48, f"ring {ahead:+.2f} m ahead, {right:.2f} m right"


def test_no_collision_and_no_node_died(run):
    assert [e for e in run["events"] if e.get("event") == "collision"] == []
    assert "starting at FINDING_RING" in NodeLog("/brain").text()
    for node in ROBOT_NODES:
        assert exit_codes(node) == [], f"{node} died:\n{NodeLog(node).tail(20)}"
