"""The mission copes with a world that changes (rostest erazem_tests mission_world_changes.test).

In the small mission room (tests/worlds/mission_room.yaml) the test, through the simulator's /sim/place_object:
- moves the green well 3.3 m once the robot has trusted it and before the coin is
  tossed: the brain must see on its way that the well is not there, forget it
  (and make its robustifier forget it), find it again and toss the coin into it
  at its new place;
- moves the green ring 1.5 m, to hang in front of the east wall, once it is trusted and the
  brain looks for or drives to it: the brain must find it gone (also from its viewing point),
  forget it, find it again and pick it up at its new place;
- drops a cube 0.7 m ahead of the robot while it drives to the ring: the planner
  must go around it without touching it.
The mission must end DONE, with no collision.
"""

import pytest
from fault_drivers import DropCubeAhead, MoveTrusted, Watch, run_until_final

from erazem_world.loader import load_world
from support import REPO_ROOT, NodeLog, Nodes, exit_codes, wait_until

pytestmark = pytest.mark.integration

WORLD = load_world(REPO_ROOT / "tests/worlds/mission_room.yaml")
WALL_LIMIT_S = 1000.0
WELL_NEW_PLACE = (-1.2, -1.2)  # 3.3 m from where mission_room puts it, free of walls and people
MOVE_IN = ("APPROACHING_GARGAMEL_2", "FINDING_CYLINDER", "APPROACHING_CYLINDER")
RING_NEW_PLACE = (
    1.83,
    -0.6,
)  # 12 cm in front of the east wall, 1.5 m from its pedestal (fault_drivers.wall_place_near)
RING_MOVE_IN = ("FINDING_RING", "APPROACHING_RING")
DROP_IN = ("FINDING_RING", "APPROACHING_RING")
ROBOT_NODES = (
    "/brain",
    "/movement",
    "/planner",
    "/localiser",
    "/robustifier_cylinders",
    "/cylinder_detector",
    "/robustifier_rings",
    "/ring_detector",
)


@pytest.fixture(scope="module")
def mission(ros_node):
    rospy = ros_node
    watch = Watch(rospy)
    launch = Nodes(*ROBOT_NODES, "/pybullet_bridge")
    assert wait_until(launch.alive, 120.0), f"final_task.launch did not come up:\n{launch.log_tail(10)}"
    rospy.wait_for_service("/sim/place_object", 30.0)
    drivers = {
        "well": MoveTrusted("cylinder", "green", WELL_NEW_PLACE, MOVE_IN),
        "ring": MoveTrusted("ring", "green", RING_NEW_PLACE, RING_MOVE_IN),
        "cube": DropCubeAhead(DROP_IN),
    }
    run_until_final(watch, lambda: [driver.poll(watch) for driver in drivers.values()], WALL_LIMIT_S)
    watch.stop()
    changes = {name: (d.done["in"], next(iter(d.done.values()))) for name, d in drivers.items() if d.done}
    return {"states": list(watch.states), "events": list(watch.events), "changes": changes}


def named(events, kind):
    return [e for e in events if e.get("event") == kind]


def test_the_well_and_the_ring_were_moved_after_they_were_trusted_and_a_cube_dropped(mission):
    assert "well" in mission["changes"], f"the green well was never trusted in time: {mission['states']}"
    assert "ring" in mission["changes"], f"the green ring was never trusted in time: {mission['states']}"
    assert "cube" in mission["changes"], f"no cube could be dropped ahead of the robot: {mission['states']}"


def test_the_mission_ends_done_with_the_coin_in_the_moved_well(mission):
    states = mission["states"]
    assert states and states[-1] == "DONE", f"states {states}"
    coins = named(mission["events"], "coin_tossed")
    assert [c["colour"] for c in coins] == ["green"], coins
    picks = named(mission["events"], "ring_picked")
    assert [p["colour"] for p in picks] == ["green"], picks


def test_the_brain_noticed_the_well_was_gone_and_its_robustifier_forgot_it(mission):
    brain = NodeLog("/brain").text()
    assert "not where it was trusted" in brain
    assert "forgotten (not where it was trusted)" in NodeLog("/robustifier_cylinders").text()
    after_move = mission["states"][mission["states"].index(mission["changes"]["well"][0]) :]
    assert "FINDING_CYLINDER" in after_move


def test_the_brain_noticed_the_ring_was_gone_and_found_it_again(mission):
    assert "the green ring is not where it was trusted" in NodeLog("/brain").text()
    assert "forgotten (not where it was trusted)" in NodeLog("/robustifier_rings").text()
    after_move = mission["states"][mission["states"].index(mission["changes"]["ring"][0]) :]
    assert after_move.count("FINDING_RING") >= 1 and after_move[-2:] == ["APPROACHING_WOMAN_2", "DONE"]


def test_no_collision_and_no_node_died(mission):
    assert named(mission["events"], "collision") == []
    for node in ROBOT_NODES:
        assert exit_codes(node) == [], f"{node} died:\n{NodeLog(node).tail(20)}"
