"""The movement controller on the default world (noise on): one simulator, the brain's part played by the test.

sim.launch (camera 320 x 240, as fast as the CPU allows) + navigation.launch +
the cylinder detector and the robustifiers (so the controller knows the wells
it must keep off; the face and ring detectors are left out to save CPU) +
movement.launch. The test acts as the brain: it picks targets from the world
file (ground truth only picks targets and checks results; the robot never sees
it), sends approach + fine_approach to the toss-a-coin point of every well and
the pick-up point of every ring (movement.arm_points), then the arm tasks, and
checks the true pose, the simulator's coin_tossed / ring_picked events (drop_ring
frees the arm after each ring), that a wander visits its first goals and a cancel
stops it within 1 s, and that nothing collided. The
fine-approach figures go to $ERAZEM_MOVEMENT_RESULTS (bench_movement.py collects them).

rostest erazem_tests movement_default_world.test starts the nodes; bench_movement.py
runs the same file on other worlds (world:=PATH initial_x:=... initial_y:=... initial_yaw:=...).
"""

import functools
import json
import math
import os
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from support import REPO_ROOT, Nodes, wait_until

pytestmark = pytest.mark.integration

RESULT_WAIT_SIM_S = 300.0  # sim seconds for one task's result (an approach may retry 3 times)
WALL_CAP_S = 400.0  # and never longer than this in wall time, however slow the machine
GROUND_TRUTH_BOUND_M = 0.05  # fine-approach end pose vs the truth (the 5 cm; measured max 2.2 cm here, 4.1 on generated worlds)
# figures of this run; bench/bench_movement.py --section fine_approach collects them per world
RESULTS_JSON = Path(
    os.environ.get(
        "ERAZEM_MOVEMENT_RESULTS", Path(tempfile.gettempdir()) / "movement_fine_approach_test.json"
    )
)
FIGURES: dict = {"targets": []}


class Truth:
    """Ground truth poses (sim stamp, x, y, yaw) and simulator events, for checking only."""

    def __init__(self, rospy):
        from geometry_msgs.msg import PoseWithCovarianceStamped
        from nav_msgs.msg import Odometry
        from std_msgs.msg import String

        from erazem_msgs.msg import ObjectDetection

        self.rospy = rospy
        self.lock = threading.Lock()
        self.poses: list[tuple[float, float, float, float]] = []
        self.events: list[dict] = []
        rospy.Subscriber("/sim/ground_truth", Odometry, self.on_truth, queue_size=20)
        rospy.Subscriber(
            "/sim/events", String, lambda m: self.events.append(json.loads(m.data)), queue_size=50
        )
        self.detected_wells: dict[str, tuple[float, float]] = {}  # what the robot knows (the brain's view)
        self.estimate: tuple[float, float, float, float] | None = None  # localiser: stamp, x, y, yaw
        rospy.Subscriber("/amcl_pose", PoseWithCovarianceStamped, self.on_estimate, queue_size=5)
        rospy.Subscriber("/cylinder_detections", ObjectDetection, self.on_well, queue_size=20)

    def on_well(self, msg):
        self.detected_wells[msg.id] = (msg.object_pose.position.x, msg.object_pose.position.y)

    def on_estimate(self, msg):
        from erazem_geometry.transforms import yaw_from_quaternion

        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        self.estimate = (msg.header.stamp.to_sec(), p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))

    def localiser_error(self) -> dict:
        """The localiser's latest estimate against the truth of the same stamp (m, deg), and the
        estimate's age: says whether a miss is the controller's or a localiser that lost track."""
        if self.estimate is None:
            return {"localiser_error_m": None}
        stamp, ex, ey, eyaw = self.estimate
        with self.lock:
            latest = self.poses[-1][0]
            _, x, y, yaw = min(self.poses[-2000:], key=lambda p: abs(p[0] - stamp))
        return {
            "estimate_age_s": round(latest - stamp, 2),
            "localiser_error_m": round(math.dist((x, y), (ex, ey)), 3),
            "localiser_error_deg": round(math.degrees(abs(math.remainder(yaw - eyaw, math.tau))), 1),
        }

    def on_truth(self, msg):
        from erazem_geometry.transforms import yaw_from_quaternion

        q = msg.pose.pose.orientation
        with self.lock:
            self.poses.append(
                (
                    msg.header.stamp.to_sec(),
                    msg.pose.pose.position.x,
                    msg.pose.pose.position.y,
                    yaw_from_quaternion(q.x, q.y, q.z, q.w),
                )
            )
            del self.poses[:-40000]  # ~5.5 sim min at 120 Hz: a whole wander (2-3 min) stays

    def pose(self):
        with self.lock:
            return self.poses[-1][1:]

    def since(self, t):
        with self.lock:
            return [p for p in self.poses if p[0] >= t]

    def named(self, name, after_index=0):
        return [e for e in self.events[after_index:] if e.get("event") == name]


@pytest.fixture(scope="module")
def sim(ros_node):
    import actionlib

    from erazem_msgs.msg import MovementTaskAction
    from erazem_world import load_world

    world = load_world(ros_node.get_param("/pybullet_bridge/world"))  # the .test file's world:= arg
    start = world.robot
    initial = [ros_node.get_param(f"/localiser/initial_pose_{k}") for k in "xya"]
    assert initial == pytest.approx([start.x, start.y, start.yaw], abs=1e-3), (
        "initial_* args != the world's robot"
    )
    movement = Nodes("/movement")
    truth = Truth(ros_node)
    client = actionlib.SimpleActionClient("/movement", MovementTaskAction)
    assert client.wait_for_server(ros_node.Duration(90)), "no /movement action server"
    assert wait_until(lambda: len(truth.poses) > 10, 60.0)
    yield world, truth, client, movement
    RESULTS_JSON.parent.mkdir(parents=True, exist_ok=True)
    RESULTS_JSON.write_text(json.dumps(FIGURES, indent=2) + "\n")


def task_goal(kind, target=None, label="", placement="end"):
    from erazem_geometry.messages import pose_from_xyz_yaw
    from erazem_msgs.msg import MovementTaskGoal

    goal = MovementTaskGoal(kind=kind, label=label, placement=placement)
    if target is not None:
        goal.target.header.frame_id = "map"
        goal.target.pose = pose_from_xyz_yaw(target[0], target[1], 0.0, target[2] if len(target) > 2 else 0.0)
    return goal


def wait_sim(rospy, predicate, sim_s, wall_cap_s=WALL_CAP_S) -> bool:
    """Poll until predicate() or `sim_s` of sim time pass (a loaded machine runs the sim slower)."""
    end = rospy.get_time() + sim_s
    return wait_until(lambda: predicate() or rospy.get_time() > end, wall_cap_s) and predicate()


def run_task(rospy, client, goal, wait_s=RESULT_WAIT_SIM_S):
    """Send one task and wait for its result: (succeeded, result, sim seconds, wall seconds)."""
    from actionlib_msgs.msg import GoalStatus

    sim_start, wall_start = rospy.get_time(), time.monotonic()
    client.send_goal(goal)
    finished = wait_sim(rospy, lambda: client.wait_for_result(rospy.Duration(0.2)), wait_s)
    if not finished:
        client.cancel_goal()  # or it would hold up the queue for the next test
    assert finished, f"{goal.kind} gave no result within {wait_s} sim s"
    result = client.get_result()
    return (
        client.get_state() == GoalStatus.SUCCEEDED,
        result,
        rospy.get_time() - sim_start,
        time.monotonic() - wall_start,
    )


def test_localise_turns_once(sim, ros_node):
    world, truth, client, _ = sim
    t0 = ros_node.get_time()
    ok, result, sim_s, _ = run_task(ros_node, client, task_goal("localise"))
    assert ok, result.reason
    samples = truth.since(t0)
    yaws = np.unwrap([p[3] for p in samples])
    gaps = np.diff([p[0] for p in samples])
    turned = abs(yaws[-1] - yaws[0])
    # once, not twice or half: a loaded machine lags the controller's loop, and the turn stops late
    # (381 deg with two simulators running on 2 cores)
    assert turned == pytest.approx(2 * math.pi, abs=0.6), (
        f"turned {math.degrees(turned):.0f} deg by the truth ({result.reason}); {len(samples)} truth samples, "
        f"largest gap {gaps.max() if len(gaps) else 0:.2f} s"
    )
    ros_node.sleep(1.0)  # the last update of the turn
    error = truth.localiser_error()
    FIGURES["localise"] = {"sim_s": round(sim_s, 1), "reason": result.reason, **error}
    # the turn is there so the localiser converges: every later target depends on it
    assert error["localiser_error_m"] is not None and error["localiser_error_m"] < 0.1, error


def well_approach_poses(grid, well, wells):
    poses = []
    for angle in np.arange(8) * math.pi / 4:
        x, y = well[0] + 0.6 * math.cos(angle), well[1] + 0.6 * math.sin(angle)
        if grid.has_room(x, y, 0.3) and all(math.dist((x, y), w) > 0.5 for w in wells if w != well):
            poses.append((x, y, math.atan2(well[1] - y, well[0] - x)))
    return poses


@functools.cache
def ring_detector_config() -> dict:
    import yaml

    return yaml.safe_load((REPO_ROOT / "catkin_ws/src/ring_detector/config/ring_detector.yaml").read_text())


def ring_approach_pose(grid, ring, viewer_xy):
    """The ring detector's approach point (its library and config), as the brain gets it; else the
    roomiest of four points 0.35 m from the ring."""
    from ring_detector.approach import ring_approach

    cfg = ring_detector_config()
    approach = ring_approach(
        grid,
        (ring.x, ring.y),
        viewer_xy,
        cfg["approach_distance_m"],
        cfg["wall_search_radius_m"],
        cfg["max_blocked_m"],
        cfg["robot_radius_m"],
        cfg["max_ring_distance_m"],
    )
    if approach is not None:
        return approach
    candidates = [
        (ring.x + 0.35 * math.cos(a), ring.y + 0.35 * math.sin(a)) for a in np.arange(4) * math.pi / 2
    ]
    x, y = max(candidates, key=lambda p: grid.clearance(*p))
    return x, y, math.atan2(ring.y - y, ring.x - x)


def as_detected(xy, detected):
    """The robot's estimate of a well (as the brain would use it), else the world's position."""
    nearest = min(detected, key=lambda d: math.dist(d, xy), default=None)
    return nearest if nearest is not None and math.dist(nearest, xy) < 0.15 else xy


def targets(world, grid, start_xy, detected):
    """(kind, colour, object xy, approach pose, arm pose or the reason there is none) for every
    well and ring, on a greedy short tour.

    Wells are placed where perception put them when it has (the arm points and the
    robot's line check then agree); rings from the world (the ring detector is not run).
    """
    from movement.arm_points import ArmPointError, pick_ring_point, toss_coin_point

    wells = [as_detected((c.x, c.y), detected) for c in world.cylinders]
    todo = [("toss_coin", c.colour, w) for c, w in zip(world.cylinders, wells)]
    todo += [("pick_ring", r.colour, (r.x, r.y)) for r in world.rings]
    tour, here = [], start_xy
    while todo:
        kind, colour, xy = min(todo, key=lambda t: math.dist(t[2], here))
        todo.remove((kind, colour, xy))
        try:
            if kind == "toss_coin":
                approach = min(well_approach_poses(grid, xy, wells), key=lambda p: math.dist(p[:2], here))
                point = toss_coin_point(xy, approach, grid, wells)
            else:
                ring = next(r for r in world.rings if (r.x, r.y) == xy)
                approach = ring_approach_pose(grid, ring, here)
                point = pick_ring_point(xy, approach, grid, wells)
        except ArmPointError as error:  # the brain reports it and goes on; so does the test
            point = str(error)
        tour.append((kind, colour, xy, approach, point))
        here = approach[:2] if isinstance(point, str) else point[:2]
    return tour


def test_fine_approach_and_arm_at_every_well_and_ring(sim, ros_node):
    from erazem_world.maps import world_occupancy

    world, truth, client, movement = sim
    rospy = ros_node
    grid = world_occupancy(world)
    report = []
    for kind, colour, xy, approach, point in targets(
        world, grid, truth.pose()[:2], list(truth.detected_wells.values())
    ):
        if isinstance(point, str):
            entry = {"kind": kind, "colour": colour, "retries": 0, "reason": f"no arm point: {point}"}
            FIGURES["targets"].append(entry)
            report.append(entry)
            continue
        entry = {"kind": kind, "colour": colour, "point": [round(v, 3) for v in point]}
        ok, result, sim_s, _ = run_task(rospy, client, task_goal("approach", approach, f"{kind} {colour}"))
        entry.update(approach_ok=ok, approach_sim_s=round(sim_s, 1), retries=result.retries)
        if not ok:
            entry["reason"] = result.reason
            FIGURES["targets"].append(entry)
            report.append(entry)
            continue
        if kind == "toss_coin":  # perception has seen the well by now: stand where its estimate says
            from movement.arm_points import toss_coin_point

            wells = [as_detected((c.x, c.y), list(truth.detected_wells.values())) for c in world.cylinders]
            xy = min(wells, key=lambda w: math.dist(w, xy))
            point = toss_coin_point(xy, approach, grid, wells)
            entry["point"] = [round(v, 3) for v in point]
        ok, result, sim_s, _ = run_task(rospy, client, task_goal("fine_approach", point, f"{kind} {colour}"))
        rospy.sleep(0.6)  # the base brakes
        x, y, yaw = truth.pose()
        entry.update(
            fine_ok=ok,
            fine_sim_s=round(sim_s, 1),
            fine_reason=result.reason,
            error_m=round(math.dist((x, y), point[:2]), 4),
            error_deg=round(math.degrees(abs(math.remainder(yaw - point[2], math.tau))), 2),
            **truth.localiser_error(),
        )
        if ok:
            first_event = len(truth.events)
            arm_ok, arm_result, _, _ = run_task(rospy, client, task_goal(kind, (*xy, 0.0), colour))
            wanted = "coin_tossed" if kind == "toss_coin" else "ring_picked"
            fired = [e for e in truth.named(wanted, first_event) if e.get("colour") == colour]
            entry.update(arm_ok=arm_ok, arm_reason=arm_result.reason, event=bool(fired))
            if kind == "pick_ring":
                run_task(rospy, client, task_goal("drop_ring"))
            # as the brain does: back out to the approach pose, which the planner may start from
            # (from the arm point it may start inside the padded zone and give up 'blocked')
            back_ok, back, _, _ = run_task(
                rospy, client, task_goal("fine_approach", approach, f"back {colour}")
            )
            entry.update(back_ok=back_ok, back_reason=back.reason)
        FIGURES["targets"].append(entry)
        report.append(entry)
    text = "\n".join(json.dumps(e) for e in report) + "\n" + movement.log_tail(30)
    reached = [e for e in report if e.get("fine_ok")]
    # the figures first: bench_movement.py reads them from a failed run too
    errors = np.array([e["error_m"] for e in reached] or [math.nan])
    FIGURES["fine_approach"] = {
        "reached": len(reached),
        "tried": len(report),
        "error_m_mean": round(float(errors.mean()), 4),
        "error_m_max": round(float(errors.max()), 4),
        "error_deg_max": max((e["error_deg"] for e in reached), default=None),
        "sim_s_mean": round(float(np.mean([e["fine_sim_s"] for e in reached] or [math.nan])), 1),
        "approaches_with_retries": sum(1 for e in report if e["retries"] > 0),
        "arm_events": sum(1 for e in reached if e["event"]),
    }
    for entry in report:
        if not entry.get("fine_ok"):
            assert entry.get("reason") or entry.get("fine_reason"), text  # a failure says why
    assert len(reached) >= len(report) - 2, text  # default world: at least 8 of its 10
    # The controller stops within 1 cm / 2 deg of its goal by the localiser's estimate; against
    # the truth that estimate adds its own error (about 1 cm since /scan takes the median of its
    # band: the nearest row read ranges short and put the robot up to 5 cm ahead of itself).
    assert all(e["error_m"] < GROUND_TRUTH_BOUND_M and e["error_deg"] < 5.0 for e in reached), text
    assert all(e["arm_ok"] and e["event"] for e in reached), text
    assert not truth.named("collision"), truth.named("collision")[:3]


# Exploration goals come from the static map; a well (not on it) beside one makes the planner
# move the goal to the nearest reachable pose, up to its goal_snap_radius (0.5 m) away.
GOAL_REACHED_M = 0.5
WANDER_GOALS_CHECKED = 3  # the full tour takes ~10 sim minutes here: the first goals, then a cancel


def test_a_full_wander_visits_every_goal_or_says_why_it_skipped_one(sim, ros_node):
    """One whole tour: the result names every goal it skipped and why, and every goal it passed
    because the camera had already looked at its walls; the others were driven to."""
    import re

    from visualization_msgs.msg import Marker, MarkerArray

    world, truth, client, _ = sim
    rospy = ros_node
    markers = rospy.wait_for_message("/markers/exploration", MarkerArray, timeout=60.0)
    goals = [
        (m.pose.position.x, m.pose.position.y)
        for m in markers.markers
        if m.type == Marker.ARROW and m.action == Marker.ADD
    ]
    t0 = rospy.get_time()
    ok, result, sim_s, wall_s = run_task(rospy, client, task_goal("wander", label="full tour"), wait_s=900.0)
    assert ok, result.reason
    visited = int(re.search(r"visited (\d+) goals", result.reason).group(1))
    skipped = [int(n) for n in re.findall(r"goal (\d+) \(", result.reason)]
    looked_at = re.search(r"already looked at \(goals ([\d, ]+)\)", result.reason)
    passed = [int(n) for n in looked_at.group(1).split(", ")] if looked_at else []  # movement.view_memory
    assert visited + len(skipped) + len(passed) == len(goals), result.reason
    assert all(": " in part for part in result.reason.split("; ")[2:]), "each skipped goal says why"
    path = truth.since(t0)
    nearest = [min(math.dist(g, p[1:3]) for p in path) for g in goals]
    driven_to = [d for k, d in enumerate(nearest) if k + 1 not in skipped + passed]
    FIGURES["full_wander"] = {
        "goals": len(goals),
        "visited": visited,
        "passed": passed,
        "skipped": result.reason.split("; ")[1:],
        "sim_s": round(sim_s, 1),
        "wall_s": round(wall_s, 1),
        "nearest_m": [round(d, 3) for d in nearest],
    }
    assert visited + len(passed) >= len(goals) - 2 and visited >= len(goals) // 2, result.reason
    assert all(d < GOAL_REACHED_M for d in driven_to), nearest
    assert not truth.named("collision"), truth.named("collision")[:3]


def test_a_wander_visits_its_first_goals_and_stops_within_1_s_of_a_cancel(sim, ros_node):
    """Wander over the goals nearest where the robot stands (truth passes within GOAL_REACHED_M
    of WANDER_GOALS_CHECKED goals other than the one it stands at), then a cancel while it
    drives stops the robot within 1 s; nothing collided."""
    from actionlib_msgs.msg import GoalStatus
    from visualization_msgs.msg import Marker, MarkerArray

    world, truth, client, _ = sim
    rospy = ros_node
    markers = rospy.wait_for_message("/markers/exploration", MarkerArray, timeout=60.0)
    goals = [
        (m.pose.position.x, m.pose.position.y)
        for m in markers.markers
        if m.type == Marker.ARROW and m.action == Marker.ADD
    ]
    assert len(goals) >= WANDER_GOALS_CHECKED + 1, goals
    feedback: list[str] = []
    t0 = rospy.get_time()
    client.send_goal(task_goal("wander", label="tour"), feedback_cb=lambda f: feedback.append(f.status))

    here = truth.since(t0 - 1.0)[-1][1:3]
    away = [g for g in goals if math.dist(g, here) >= GOAL_REACHED_M]  # a wander tours from here

    def nearest_to_goals():
        path = truth.since(t0)
        nearest = [min((math.dist(g, p[1:3]) for p in path), default=math.inf) for g in away]
        return sorted(nearest)[:WANDER_GOALS_CHECKED]

    assert wait_sim(rospy, lambda: all(d < GOAL_REACHED_M for d in nearest_to_goals()), 240.0), (
        f"first goals not all visited: nearest {nearest_to_goals()}, feedback {feedback}"
    )
    assert wait_sim(rospy, lambda: speed_since(truth, rospy.get_time() - 0.5) > 0.1, 60.0), "never drove"
    cancelled_at = rospy.get_time()
    client.cancel_goal()
    assert wait_until(lambda: client.get_state() == GoalStatus.PREEMPTED, 10.0), client.get_state()
    assert "cancelled" in client.get_result().reason, client.get_result().reason
    wait_until(lambda: rospy.get_time() > cancelled_at + 2.0, 20.0)
    samples = truth.since(cancelled_at)
    stopped = next(
        p[0]
        for i, p in enumerate(samples)
        if i > 0 and all(speed(a, b) < 0.02 for a, b in zip(samples[i:], samples[i + 1 :]))
    )
    nearest = nearest_to_goals()
    FIGURES["wander"] = {
        "goals": len(goals),
        "checked": WANDER_GOALS_CHECKED,
        "nearest_m": [round(d, 3) for d in nearest],
        "sim_s": round(cancelled_at - t0, 1),
    }
    FIGURES["cancel_stop_sim_s"] = round(stopped - cancelled_at, 2)
    assert all(d < GOAL_REACHED_M for d in nearest), nearest
    assert stopped - cancelled_at < 1.0, f"stopped {stopped - cancelled_at:.2f} s after the cancel"
    assert not truth.named("collision"), truth.named("collision")[:3]
    FIGURES["collision_events"] = 0


def speed(a, b):
    return math.dist(a[1:3], b[1:3]) / max(b[0] - a[0], 1e-3)


def speed_since(truth, t):
    samples = truth.since(t)
    return speed(samples[0], samples[-1]) if len(samples) > 1 else 0.0
