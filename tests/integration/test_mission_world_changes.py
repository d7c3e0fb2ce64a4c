"""The mission copes with a world that changes (rostest erazem_tests mission_world_changes.test).

In the small mission room (tests/worlds/mission_room.yaml) the test, through the simulator's /sim/place_object:
- moves the green well 3.3 m once the robot has trusted it and before the coin is
  tossed: the brain must see on its way that the well is not there, forget it
  (and make its robustifier forget it), find it again and toss the coin into it
  at its new place;
- moves the green ring from its pedestal into the south-west corner once it is trusted and
  the brain looks for or drives to it: the brain must find it gone (also from its viewing
  point), forget it and find it again. There it hangs 12 cm in front of the south wall and
  21 cm from the west one, where no pick-up point on the line to its approach point keeps
  3 cm from the west wall (a stand off that line, within the ring's axis, does). As the brain
  sets off to pick it there the test moves the ring 12 cm in front of the east wall: the
  brain must not keep the corner estimate (it finds the ring gone, or its pick there closes
  on air), forget it and find the ring there;
- moves the ring 25 cm along the east wall while the robot drives to its pick-up point there
  (after the brain's look that it is still there): the arm reaches for the old place, the hook's
  switch reads empty, and the brain must step back, measure the ring again and pick it up
  at its new place;
- drops a cube 0.7 m ahead of the robot while it drives to the ring: the planner
  must go around it without touching it.
The mission must end DONE, with no collision.
"""

import pytest
from fault_drivers import DropCubeAhead, MoveDuringTask, MoveTrusted, Watch, run_until_final

from erazem_world.loader import load_world
from support import REPO_ROOT, NodeLog, Nodes, exit_codes, wait_until

pytestmark = pytest.mark.integration

WORLD = load_world(REPO_ROOT / "tests/worlds/mission_room.yaml")
WALL_LIMIT_S = 1000.0
WELL_NEW_PLACE = (-1.2, -1.2)  # 3.3 m from where mission_room puts it, free of walls and people
MOVE_IN = ("APPROACHING_GARGAMEL_2", "FINDING_CYLINDER", "APPROACHING_CYLINDER")
RING_MOVE_IN = ("FINDING_RING", "APPROACHING_RING")
RING_PEDESTAL = (WORLD.rings[0].x, WORLD.rings[0].y)
# 12 cm in front of the south wall's face (y = -1.95), 21 cm from the west wall's (x = -1.95): the
# approach point 0.45 m out has room for the 0.18 m robot from 15 cm on, a pick-up point 0.30-0.43 m
# out keeps 3 cm from the west wall from 26 cm on, so +-5 cm of estimate error changes neither.
RING_CRAMPED = (-1.74, -1.83)
CRAMPED_FREED_IN = ("APPROACHING_RING",)  # where the brain looks for a pick-up point
RING_LAST_PLACE = (1.83, -0.6)  # 12 cm in front of the east wall (fault_drivers.wall_place_near)
RING_NUDGED = (1.83, -0.85)  # 25 cm further along that wall: 4 times the hook's reach (6 cm)
NUDGE_DURING = "(pick-up point)"  # the brain's label of the fine approach to the pick-up point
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
    ring = MoveTrusted("ring", "green", RING_CRAMPED, RING_MOVE_IN, near=RING_PEDESTAL)
    cramped = MoveTrusted(  # once the brain has noticed the pedestal empty and approaches the corner
        "ring",
        "green",
        RING_LAST_PLACE,
        CRAMPED_FREED_IN,
        after=ring,
        near=RING_CRAMPED,
        noticed=("FINDING_RING",),
    )
    drivers = {
        "well": MoveTrusted("cylinder", "green", WELL_NEW_PLACE, MOVE_IN),
        "ring": ring,
        "cramped": cramped,
        "nudged": MoveDuringTask(
            "ring", "green", RING_NUDGED, NUDGE_DURING, after=cramped, robot_near=RING_LAST_PLACE
        ),
        "cube": DropCubeAhead(DROP_IN),
    }
    run_until_final(watch, lambda: [driver.poll(watch) for driver in drivers.values()], WALL_LIMIT_S)
    watch.stop()
    changes = {name: (d.done["in"], next(iter(d.done.values()))) for name, d in drivers.items() if d.done}
    acted = {name: d.done["sim_s"] for name, d in drivers.items() if d.done}
    return {
        "states": list(watch.states),
        "timeline": list(watch.timeline),
        "events": list(watch.events),
        "changes": changes,
        "acted": acted,
    }


def states_between(mission, start: str, end: str | None = None) -> list[str]:
    """The states the brain entered after driver `start` acted (and before `end` did)."""
    since, until = mission["acted"][start], mission["acted"][end] if end else float("inf")
    return [state for t, state in mission["timeline"] if since <= t < until]


def named(events, kind):
    return [e for e in events if e.get("event") == kind]


def test_the_well_and_the_ring_were_moved_after_they_were_trusted_and_a_cube_dropped(mission):
    assert "cramped" in mission["changes"], f"the ring was never trusted in its corner: {mission['states']}"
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
    assert "forgotten at the brain's request" in NodeLog("/robustifier_cylinders").text()
    assert "FINDING_CYLINDER" in states_between(mission, "well")


def test_the_brain_noticed_the_ring_was_gone_and_found_it_in_its_corner(mission):
    assert "the green ring is not where it was trusted" in NodeLog("/brain").text()
    between = states_between(mission, "ring", "cramped")
    assert "FINDING_RING" in between, (
        f"states after the ring left its pedestal, before it left its corner: {between}"
    )


def test_the_brain_left_the_corner_estimate_once_the_ring_was_gone_from_it(mission):
    brain = NodeLog("/brain").text()
    assert (
        "the estimate must be off: measuring the green ring again" in brain
        or brain.count("the green ring is not where it was trusted") >= 2
    ), "neither measured again (a pick on air) nor found gone from its corner"
    assert NodeLog("/robustifier_rings").text().count("forgotten at the brain's request") >= 2
    assert "FINDING_RING" in states_between(mission, "cramped", "nudged")


def test_a_pick_that_missed_the_nudged_ring_was_noticed_and_the_ring_picked_up_at_its_new_place(mission):
    assert "nudged" in mission["changes"], f"the robot never drove to a pick-up point: {mission['states']}"
    brain = NodeLog("/brain").text()
    assert "picking up the green ring failed: missed the ring: the hook is empty" in brain
    assert NodeLog("/robustifier_rings").text().count("forgotten at the brain's request") >= 3
    after_nudge = states_between(mission, "nudged")
    assert "FINDING_RING" in after_nudge and after_nudge[-2:] == ["APPROACHING_WOMAN_2", "DONE"]
    picks = named(mission["events"], "ring_picked")
    # the simulator counts a pick-up only where the ring hangs: the first reach found nothing
    assert len(picks) == 1 and picks[0]["time"] >= mission["acted"]["nudged"], picks
    delivered = named(mission["events"], "ring_delivered")
    assert [d["colour"] for d in delivered] == ["green"], delivered


def test_no_collision_and_no_node_died(mission):
    assert named(mission["events"], "collision") == []
    for node in ROBOT_NODES:
        assert exit_codes(node) == [], f"{node} died:\n{NodeLog(node).tail(20)}"
