"""Navigation in the simulator on the default world (noise on): one sim, several checks.

The robot drives at least 10 seeded random goals (>= 2 minutes of sim time)
through the planner while the localiser's tf estimate is compared with
/sim/ground_truth; then a goal beside a wall, an unreachable goal, and a
restart of the filter from a pose 1 m off. The tests run in file order on the
one simulator (module fixture), so the later ones start where the drive ended.
The camera runs at 320 x 240 (same 60 deg field of view) so the simulator keeps
up with real time on a loaded 2-core machine. rostest erazem_tests
nav_default_world.test starts sim.launch and navigation.launch.
"""

import json
import math
import threading
import time

import numpy as np
import pytest
from fault_drivers import free_place_near

from support import REPO_ROOT, Rosout, wait_until

pytestmark = pytest.mark.integration

WORLD = "default"
GOALS = 10
MIN_DRIVE_SIM_S = 120.0
GOAL_TIMEOUT_SIM_S = 60.0
ROBOT_RADIUS = 0.18
GOAL_CLEARANCE = 0.4  # from map walls: "free space with room"
CYLINDER_CLEARANCE = 0.55  # wells are not in the static map; keep random goals off them


class Recorder:
    """Ground truth, events and the localiser's tf estimate, sampled in a background thread."""

    def __init__(self, rospy):
        import tf2_ros
        from nav_msgs.msg import Odometry
        from std_msgs.msg import String

        self.rospy = rospy
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.truth = None
        self.events = []
        self.errors = []  # (sim time, position error m, yaw error rad)
        self.lock = threading.Lock()
        rospy.Subscriber("/sim/ground_truth", Odometry, self.on_truth, queue_size=5)
        rospy.Subscriber(
            "/sim/events", String, lambda msg: self.events.append(json.loads(msg.data)), queue_size=50
        )
        self.running = True
        self.thread = threading.Thread(target=self.sample, daemon=True)
        self.thread.start()

    def on_truth(self, msg):
        from erazem_geometry.transforms import yaw_from_quaternion

        q = msg.pose.pose.orientation
        with self.lock:
            self.truth = (
                msg.header.stamp,
                msg.pose.pose.position.x,
                msg.pose.pose.position.y,
                yaw_from_quaternion(q.x, q.y, q.z, q.w),
            )

    def estimate_at(self, stamp):
        from erazem_geometry.transforms import yaw_from_quaternion

        t = self.tf_buffer.lookup_transform("map", "base_footprint", stamp, self.rospy.Duration(0.3))
        q = t.transform.rotation
        return t.transform.translation.x, t.transform.translation.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)

    def sample(self):
        import tf2_ros

        while self.running and not self.rospy.is_shutdown():
            with self.lock:
                truth = self.truth
            if truth is not None:
                try:
                    x, y, yaw = self.estimate_at(truth[0])
                    error = (
                        truth[0].to_sec(),
                        math.hypot(x - truth[1], y - truth[2]),
                        abs(math.remainder(yaw - truth[3], math.tau)),
                    )
                    self.errors.append(error)
                except (
                    tf2_ros.LookupException,
                    tf2_ros.ConnectivityException,
                    tf2_ros.ExtrapolationException,
                ):
                    pass
            time.sleep(0.1)

    def collisions(self):
        return [e for e in self.events if e.get("event") == "collision"]

    def truth_xy(self):
        with self.lock:
            return self.truth[1], self.truth[2]


@pytest.fixture(scope="module")
def nav(ros_node):
    import actionlib
    from move_base_msgs.msg import MoveBaseAction

    from erazem_world import load_world

    world = load_world(WORLD)
    start = world.robot
    initial = [ros_node.get_param(f"/localiser/initial_pose_{k}") for k in "xya"]
    assert initial == pytest.approx([start.x, start.y, start.yaw], abs=1e-3), (
        "initial_* args != the world's robot"
    )
    recorder = Recorder(ros_node)
    recorder.rosout = Rosout(ros_node)
    client = actionlib.SimpleActionClient("/move_base", MoveBaseAction)
    assert client.wait_for_server(ros_node.Duration(60)), "no /move_base action server"
    assert wait_until(lambda: len(recorder.errors) > 5, 60.0), (
        "the localiser never gave map -> base_footprint"
    )
    yield world, recorder, client
    recorder.running = False


def goal_msg(x, y, yaw):
    from move_base_msgs.msg import MoveBaseGoal

    goal = MoveBaseGoal()
    goal.target_pose.header.frame_id = "map"
    goal.target_pose.pose.position.x, goal.target_pose.pose.position.y = x, y
    goal.target_pose.pose.orientation.z, goal.target_pose.pose.orientation.w = (
        math.sin(yaw / 2),
        math.cos(yaw / 2),
    )
    return goal


def random_goals(world, count, seed):
    """Seeded goals in free space with room: away from walls and wells, reachable from the start."""
    from scipy import ndimage

    from erazem_world.maps import world_occupancy

    grid = world_occupancy(world)
    roomy = grid.obstacle_distance >= GOAL_CLEARANCE
    labels, _ = ndimage.label(grid.obstacle_distance >= ROBOT_RADIUS + 0.05)
    start_cell = grid.world_to_cell(world.robot.x, world.robot.y)
    rows, cols = np.nonzero(roomy & (labels == labels[start_cell]))
    xs, ys = grid.cell_to_world(rows, cols)
    keep = np.ones(len(xs), dtype=bool)
    for cylinder in world.cylinders:
        keep &= np.hypot(xs - cylinder.x, ys - cylinder.y) > CYLINDER_CLEARANCE
    xs, ys = xs[keep], ys[keep]
    rng = np.random.default_rng(seed)
    goals, last = [], (world.robot.x, world.robot.y)
    while len(goals) < count:
        i = rng.integers(len(xs))
        if math.hypot(xs[i] - last[0], ys[i] - last[1]) < 1.0:
            continue  # at least a metre apart, so every goal is a real drive
        goals.append((float(xs[i]), float(ys[i]), float(rng.uniform(-math.pi, math.pi))))
        last = goals[-1]
    return goals


def move_base_client(rospy, recorder, timeout_s: float = 60.0):
    """A /move_base action client, once its server answers and the localiser gives poses (the
    recorder's errors); a RuntimeError naming what is missing otherwise."""
    import actionlib
    from move_base_msgs.msg import MoveBaseAction

    client = actionlib.SimpleActionClient("/move_base", MoveBaseAction)
    if not client.wait_for_server(rospy.Duration(timeout_s)):
        raise RuntimeError(
            f"navigation did not come up: no /move_base action server within {timeout_s:.0f} s"
        )
    if not wait_until(lambda: len(recorder.errors) > 5, timeout_s):
        raise RuntimeError(f"navigation did not come up: no localiser pose within {timeout_s:.0f} s")
    return client


def drive_to(rospy, client, recorder, goal):
    """Send a goal, wait for its end (sim-time bounded); (state, text, sim seconds, truth at the end)."""
    from actionlib_msgs.msg import GoalStatus

    started = rospy.Time.now()
    client.send_goal(goal_msg(*goal))
    done = client.wait_for_result(rospy.Duration(GOAL_TIMEOUT_SIM_S))
    if not done:
        client.cancel_goal()
        client.wait_for_result(rospy.Duration(5.0))
    state = client.get_state() if done else GoalStatus.ACTIVE
    return state, client.get_goal_status_text(), (rospy.Time.now() - started).to_sec(), recorder.truth_xy()


def test_planner_reaches_random_goals_without_collisions(nav, ros_node):
    from actionlib_msgs.msg import GoalStatus

    world, recorder, client = nav
    rospy = ros_node
    drive_start = rospy.Time.now().to_sec()
    results = []
    for goal in random_goals(world, 16, seed=2026):
        if len(results) >= GOALS and rospy.Time.now().to_sec() - drive_start >= MIN_DRIVE_SIM_S:
            break
        state, text, sim_s, (tx, ty) = drive_to(rospy, client, recorder, goal)
        results.append((goal, state, text, sim_s, math.hypot(tx - goal[0], ty - goal[1])))
    report = "\n".join(
        f"goal ({g[0]:.2f}, {g[1]:.2f}) state {s} '{t}' {d:.1f} s, off by {e:.3f} m"
        for g, s, t, d, e in results
    )
    assert len(results) >= GOALS
    assert all(state == GoalStatus.SUCCEEDED for _, state, _, _, _ in results), report
    assert all(error < 0.2 for *_, error in results), "the true pose must end near each goal:\n" + report
    assert not recorder.collisions(), f"collisions: {recorder.collisions()[:3]}\n{report}"
    recorder.drive_window = (drive_start, rospy.Time.now().to_sec())


def test_localiser_tracks_ground_truth_through_the_drive(nav):
    world, recorder, client = nav
    start, end = getattr(recorder, "drive_window", (None, None))
    assert start is not None, "the drive test did not run"
    errors = np.array([e for e in recorder.errors if start <= e[0] <= end])
    assert end - start >= MIN_DRIVE_SIM_S and len(errors) > 100
    position, yaw = errors[:, 1], errors[:, 2]
    summary = f"mean {position.mean():.3f} m, p95 {np.percentile(position, 95):.3f} m, max {position.max():.3f} m, max yaw {math.degrees(yaw.max()):.1f} deg"
    assert position.max() < 0.10, summary
    assert yaw.max() < math.radians(5.0), summary
    assert position.mean() < 0.06, summary


def test_goal_beside_a_wall_is_reached_at_the_nearest_reachable_pose(nav, ros_node):
    from actionlib_msgs.msg import GoalStatus

    world, recorder, client = nav
    import yaml

    goal = (1.0, -2.35, -math.pi / 2)  # 0.1 m from the bottom wall's surface: the centre cannot get there
    cfg = yaml.safe_load((REPO_ROOT / "catkin_ws/src/navigation/config/planner.yaml").read_text())
    # the goal moves to where the centre keeps the inscribed radius and the snap margin from the wall
    # (a cell of rounding), and is reached within the goal tolerance
    moved = cfg["robot_radius"] + cfg["footprint_padding"] + cfg["goal_snap_margin"] + 0.05 - 0.1
    state, text, sim_s, (tx, ty) = drive_to(ros_node, client, recorder, goal)
    assert state == GoalStatus.SUCCEEDED, text
    assert "nearest reachable pose" in text
    assert math.hypot(tx - goal[0], ty - goal[1]) < moved + cfg["xy_goal_tolerance"]
    assert not recorder.collisions()


def test_unreachable_goals_are_aborted_within_5_s_with_a_reason(nav, ros_node):
    from actionlib_msgs.msg import GoalStatus

    world, recorder, client = nav
    for goal, reason in [((0.0, 2.5, 0.0), "inside an obstacle"), ((3.3, 0.0, 0.0), "unknown space")]:
        started = time.monotonic()
        client.send_goal(goal_msg(*goal))
        assert client.wait_for_result(ros_node.Duration(5.0)), "an unreachable goal must not hang"
        assert time.monotonic() - started < 5.0
        assert client.get_state() == GoalStatus.ABORTED
        assert reason in client.get_goal_status_text()


def test_cancel_stops_the_robot_and_simple_goals_are_served(nav, ros_node):
    from actionlib_msgs.msg import GoalStatus
    from geometry_msgs.msg import PoseStamped
    from move_base_msgs.msg import MoveBaseActionResult

    world, recorder, client = nav
    rospy = ros_node
    far = max(random_goals(world, 8, seed=5), key=lambda g: math.dist(g[:2], recorder.truth_xy()))
    client.send_goal(goal_msg(*far))
    rospy.sleep(3.0)
    moved_from = recorder.truth_xy()
    client.cancel_goal()
    assert client.wait_for_result(rospy.Duration(3.0))
    assert client.get_state() == GoalStatus.PREEMPTED
    rospy.sleep(1.5)
    stopped_at = recorder.truth_xy()
    rospy.sleep(1.0)
    assert math.dist(stopped_at, recorder.truth_xy()) < 0.02, "the robot must stand still after a cancel"
    assert math.dist(moved_from, stopped_at) < 0.5

    results = []
    rospy.Subscriber("/move_base/result", MoveBaseActionResult, results.append)
    simple = rospy.Publisher("/move_base_simple/goal", PoseStamped, queue_size=1, latch=True)
    target = min(random_goals(world, 8, seed=6), key=lambda g: math.dist(g[:2], stopped_at))
    msg = PoseStamped()
    msg.header.frame_id = "map"
    msg.header.stamp = rospy.Time.now()
    msg.pose = goal_msg(*target).target_pose.pose
    rospy.sleep(0.5)  # let the planner connect to the latched publisher
    simple.publish(msg)
    assert wait_until(lambda: any(r.status.status == GoalStatus.SUCCEEDED for r in results), 90.0), [
        (r.status.status, r.status.text) for r in results
    ]
    assert math.dist(target[:2], recorder.truth_xy()) < 0.2
    assert not recorder.collisions()


def test_localiser_converges_from_a_pose_one_metre_off(nav, ros_node):
    from geometry_msgs.msg import PoseWithCovarianceStamped

    world, recorder, client = nav
    rospy = ros_node
    tx, ty = recorder.truth_xy()
    with recorder.lock:
        true_yaw = recorder.truth[3]
    wrong = PoseWithCovarianceStamped()
    wrong.header.frame_id = "map"
    wrong.header.stamp = rospy.Time.now()
    from erazem_world.maps import world_occupancy

    grid = world_occupancy(world)
    directions = [(math.cos(a), math.sin(a)) for a in np.arange(8) * math.pi / 4]
    # 1 m off, in free space (where an operator would click), preferably the same room
    offset = next(
        d
        for d in directions
        if grid.clearance(tx + d[0], ty + d[1]) >= 0.3 and grid.segment_is_free(tx, ty, tx + d[0], ty + d[1])
    )
    wrong.pose.pose.position.x, wrong.pose.pose.position.y = tx + offset[0], ty + offset[1]
    wrong.pose.pose.orientation.z, wrong.pose.pose.orientation.w = (
        math.sin(true_yaw / 2),
        math.cos(true_yaw / 2),
    )
    covariance = np.zeros((6, 6))
    covariance[0, 0] = covariance[1, 1] = 0.25
    covariance[5, 5] = 0.068
    wrong.pose.covariance = covariance.ravel().tolist()
    publisher = rospy.Publisher("/initialpose", PoseWithCovarianceStamped, queue_size=1, latch=True)
    restart = rospy.Time.now().to_sec()
    rospy.sleep(0.5)  # let the localiser connect to the latched publisher
    publisher.publish(wrong)
    said = f"re-initialised at ({wrong.pose.pose.position.x:.2f}, {wrong.pose.pose.position.y:.2f}"
    assert wait_until(lambda: recorder.rosout.said("/localiser", said), 20.0), (
        "the filter was not re-initialised"
    )
    restart = recorder.rosout.said("/localiser", said)[0][0]  # the sim time it said so
    # drive on (the planner follows the estimate, so this also shows it is usable at once): legs of
    # at least a metre, nearest first, so the filter gets motion to update on (a tour of nearest
    # goals once ended after 0.5 m with the filter still 1.6 m off and never updated again)
    for goal in legs_from(world, (tx, ty), 3, seed=9):
        remaining = restart + 30.0 - rospy.Time.now().to_sec()
        if remaining <= 0.0:
            break
        client.send_goal(goal_msg(*goal))
        if not client.wait_for_result(rospy.Duration(remaining)):
            client.cancel_goal()
    wait_until(lambda: rospy.Time.now().to_sec() > restart + 30.0, 60.0)
    window = np.array([e for e in recorder.errors if e[0] > restart])
    bad = np.nonzero((window[:, 1] >= 0.1) | (window[:, 2] >= math.radians(5)))[0]
    settled = window[bad[-1] + 1 :] if len(bad) else window
    assert len(settled) >= 20, f"not converged for good: last errors {window[-3:]}"
    converged_after = settled[0, 0] - restart
    assert converged_after < 30.0, f"converged only after {converged_after:.1f} s"


def legs_from(world, here, count: int, seed: int) -> list[tuple[float, float, float]]:
    """Goals at least a metre apart, nearest first: motion for the filter to update on."""
    legs, left = [], random_goals(world, 12, seed=seed)
    while len(legs) < count and left:
        far = [g for g in left if math.dist(g[:2], here) >= 1.0] or left
        legs.append(min(far, key=lambda g: math.dist(g[:2], here)))
        left.remove(legs[-1])
        here = legs[-1][:2]
    return legs


def test_localiser_finds_a_kidnapped_robot_again(nav, ros_node):
    """Carried 1 m mid-drive (/sim/teleport_robot; odometry does not notice), the localiser sees
    its scan reach through mapped walls, says it is lost, re-spreads its particles and is back
    within 10 cm and 5 deg while the robot drives on; the next goal is reached where it should be."""
    from erazem_msgs.srv import SimTeleport

    world, recorder, client = nav
    rospy = ros_node
    assert wait_until(lambda: recorder.errors and recorder.errors[-1][1] < 0.1, 30.0), "not localised"
    legs = legs_from(world, recorder.truth_xy(), 5, seed=13)
    client.send_goal(goal_msg(*legs[0]))
    start = rospy.Time.now().to_sec()
    assert wait_until(lambda: rospy.Time.now().to_sec() > start + 2.0, 30.0)
    tx, ty = recorder.truth_xy()
    with recorder.lock:
        true_yaw = recorder.truth[3]
    place = free_place_near(world, tx, ty, 1.0)
    assert place is not None, f"no free place 1 m from ({tx:.2f}, {ty:.2f})"
    x, y = place
    reply = rospy.ServiceProxy("/sim/teleport_robot", SimTeleport)(x, y, true_yaw)
    assert reply.success, reply.message
    kidnapped = rospy.Time.now().to_sec()
    deadline = kidnapped + 90.0
    for goal in legs:
        client.send_goal(goal_msg(*goal))
        if not client.wait_for_result(rospy.Duration(max(deadline - rospy.Time.now().to_sec(), 0.1))):
            client.cancel_goal()
        settled = [e for e in recorder.errors if e[0] > kidnapped + 1.0]
        if len(settled) > 40 and all(e[1] < 0.1 and e[2] < math.radians(5) for e in settled[-30:]):
            break
    lost = recorder.rosout.said("/localiser", "lost:")
    assert lost and lost[0][0] >= kidnapped - 0.5, "the localiser never said it was lost"
    window = np.array([e for e in recorder.errors if e[0] > kidnapped])
    assert window[: max(len(window) // 10, 1), 1].max() > 0.5, "the kidnap did not put the estimate off"
    bad = np.nonzero((window[:, 1] >= 0.1) | (window[:, 2] >= math.radians(5)))[0]
    settled = window[bad[-1] + 1 :] if len(bad) else window
    assert len(settled) >= 20, f"not found again within 90 s: last errors {window[-3:]}; {lost}"
    rospy.loginfo(
        f"test: kidnapped 1 m: lost said {lost[0][0] - kidnapped:.1f} s after, back within 10 cm after "
        f"{settled[0, 0] - kidnapped:.1f} s, {len(lost)} spread(s), {len(recorder.collisions())} collisions"
    )
    goal = legs_from(world, recorder.truth_xy(), 1, seed=14)[0]
    client.send_goal(goal_msg(*goal))
    assert client.wait_for_result(rospy.Duration(GOAL_TIMEOUT_SIM_S))
    assert math.dist(goal[:2], recorder.truth_xy()) < 0.25, "the recovered estimate does not steer true"
