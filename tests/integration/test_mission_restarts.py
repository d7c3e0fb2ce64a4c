"""The mission survives its nodes being killed (rostest erazem_tests mission_restarts.test).

In the small mission room (tests/worlds/mission_room.yaml) (Gargamel, one matching woman, her ring and well) the
test SIGKILLs one node at each of four moments and roslaunch respawns it:
- the brain once it is looking for the woman: the new brain resumes in the state
  the old one saved (FINDING_GARGAMEL is not entered again, Gargamel not asked again),
  and the task the old one left in the movement queue is cancelled, not run first;
- the face robustifier right after: the brain keeps the faces it trusted;
- the movement controller during the well's task: the brain waits for it and sends
  the task again, and the new controller goes on with the wander tour the old one saved;
- the localiser on the way to the ring: it starts from the estimate it saved.
The mission must still end DONE, with the coin, the ring and the yes for her.
"""

import json

import pytest
from fault_drivers import KillNode, Watch, run_until_final

from erazem_world.loader import load_world
from support import REPO_ROOT, NodeLog, Nodes, exit_codes, node_pid, wait_until

pytestmark = pytest.mark.integration

WORLD = load_world(REPO_ROOT / "tests/worlds/mission_room.yaml")
WALL_LIMIT_S = 1000.0
KILLS = [  # (state whose entry triggers it, node, what its log must then say)
    ("FINDING_WOMAN", "/brain", "brain: resuming "),
    ("APPROACHING_WOMAN", "/robustifier_faces", ""),
    ("APPROACHING_CYLINDER", "/movement", "movement: restarted; resuming the wander tour"),
    ("FINDING_RING", "/localiser", "localiser: restarted; resuming from the saved map -> odom"),
]
# The brain is killed this long after it entered FINDING_WOMAN, just after it sent its next task.
BRAIN_KILL_AFTER_S = 0.3
IN_FLIGHT_S = 0.5  # a task the brain sent just before it died reaches the queue within this (sim s)
ROBOT_NODES = ("/brain", "/movement", "/planner", "/localiser", "/face_detector", "/robustifier_faces")


@pytest.fixture(scope="module")
def mission(ros_node):
    rospy = ros_node
    watch = Watch(rospy)
    launch = Nodes(*ROBOT_NODES, "/pybullet_bridge")
    assert wait_until(launch.alive, 120.0), f"final_task.launch did not come up:\n{launch.log_tail(10)}"
    from std_msgs.msg import String

    queue = []  # (sim s, /movement/queue snapshot)
    queue_sub = rospy.Subscriber(
        "/movement/queue",
        String,
        lambda m: queue.append((rospy.get_time(), json.loads(m.data))),
        queue_size=50,
    )
    drivers = [
        KillNode(node, (state,), BRAIN_KILL_AFTER_S if node == "/brain" else 0.0) for state, node, _ in KILLS
    ]

    def kill_the_next() -> None:  # one at a time, in order, each respawned before the next
        pending = next((d for d in drivers if not d.done), None)
        if pending is None:
            return
        pending.poll(watch)
        if pending.done:
            node, pid = pending.node, pending.done["pid"]
            assert wait_until(lambda: node_pid(node) not in (None, pid), 60.0), f"{node} was not respawned"

    run_until_final(watch, kill_the_next, WALL_LIMIT_S)
    watch.stop()
    queue_sub.unregister()
    kills = [(d.done["in"], d.node, d.done["pid"], d.done["sim_s"]) for d in drivers if d.done]
    return {"states": list(watch.states), "events": list(watch.events), "kills": kills, "queue": queue}


def named(events, kind):
    return [e for e in events if e.get("event") == kind]


def test_every_kill_happened_and_each_node_came_back(mission):
    assert [k[1] for k in mission["kills"]] == [k[1] for k in KILLS], mission["states"]
    for _, node, _, _ in mission["kills"]:
        assert exit_codes(node) == [-9], f"{node}: roslaunch saw {exit_codes(node)}"
        assert node_pid(node) is not None, f"{node} is not running at the end"
    for node in ROBOT_NODES:
        if node not in {k[1] for k in KILLS}:
            assert exit_codes(node) == [], f"{node} died without being killed:\n{NodeLog(node).tail(20)}"


def test_the_mission_still_ends_done_for_the_woman(mission):
    states = mission["states"]
    assert states and states[-1] == "DONE", f"states {states}"
    bride = WORLD.women[0]
    events = mission["events"]
    assert bride.favourite_colour in [e["colour"] for e in named(events, "coin_tossed")]
    assert {"colour": bride.favourite_colour, "woman": bride.id} in [
        {"colour": e["colour"], "woman": e["woman"]} for e in named(events, "ring_delivered")
    ]


def test_the_respawned_brain_resumed_instead_of_starting_over(mission):
    states = mission["states"]
    assert states.count("FINDING_GARGAMEL") == 1, f"started over: {states}"
    gargamel = [e for e in named(mission["events"], "answered") if e["who"] == "gargamel"]
    assert len(gargamel) == 2, (
        f"Gargamel answered {len(gargamel)} times, not once for his taste, once for her"
    )
    for state, node, _, _ in mission["kills"]:
        said = next(k[2] for k in KILLS if k[1] == node)
        if said:
            assert said in NodeLog(node).text(), f"{node} killed in {state} did not say '{said}'"
    assert "the movement controller is back; sending" in NodeLog("/brain").text()


def task_ids(snapshot: dict) -> set[int]:
    """Ids of the running and the pending tasks of a /movement/queue snapshot."""
    tasks = ([snapshot["current"]] if snapshot["current"] else []) + snapshot["pending"]
    return {task["id"] for task in tasks}


def test_the_killed_brains_task_does_not_run_ahead_of_the_new_brains(mission):
    """What the killed brain queued is cancelled by the respawned one (on gen_2 an orphaned wander
    once ran 240 s before the new brain's approach to the woman)."""
    killed_at = {node: sim_s for _, node, _, sim_s in mission["kills"]}
    brain_killed, movement_killed = killed_at["/brain"], killed_at["/movement"]
    queue = [(t, task_ids(s)) for t, s in mission["queue"] if t < movement_killed]  # ids restart with it
    before = [ids for t, ids in queue if t <= brain_killed + IN_FLIGHT_S]
    orphans = set().union(*before)  # every task the killed brain sent
    assert before and before[-1], (
        f"no task was queued or running at the kill ({brain_killed:.1f} s): nothing tested"
    )
    sent_by_new = [t for t, ids in queue if t > brain_killed + IN_FLIGHT_S and ids - orphans]
    assert sent_by_new, "the respawned brain sent no task before the movement controller was killed"
    left = [(round(t - brain_killed, 1), sorted(ids & orphans)) for t, ids in queue if t >= sent_by_new[0]]
    left = [entry for entry in left if entry[1]]
    assert not left, (
        f"tasks {sorted(orphans)} of the killed brain still queued or running (s after the kill, ids)"
        f" once the new brain had sent its own: {left[:5]}"
    )
