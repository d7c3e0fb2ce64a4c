#!/usr/bin/env python3
"""movement_controller: the movement controller's ROS side (package README: the interface for the brain).

/movement (actionlib ActionServer, erazem_msgs/MovementTask): each goal is one task
in movement.task_queue.TaskQueue, run one at a time by movement.tasks.TaskRunner in
a worker thread; cancelling a queued goal removes it, cancelling the running one
stops the robot. /movement/queue (latched JSON) shows the queue, /markers/exploration
the wander tour. This file only wires ROS to the library.
"""

from __future__ import annotations

import functools
import json
import math
import threading

import actionlib
import rospy
import tf2_ros
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import PoseWithCovarianceStamped, Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import Bool, String
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint
from visualization_msgs.msg import MarkerArray

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.messages import pose2d_from_pose, pose_from_xyz_yaw, position_sd_from_covariance
from erazem_geometry.transforms import matrix_from_transform_msg, pose2d_from_matrix, yaw_from_quaternion
from erazem_msgs.msg import MovementTaskAction, MovementTaskFeedback, MovementTaskResult, ObjectDetection
from erazem_ros.actions import SimpleActionClient, wait_for_goal
from movement.exploration import ExplorationConfig, exploration_goals
from movement.fine_approach import FineApproachConfig
from movement.markers import exploration_markers
from movement.node_config import NodeConfig
from movement.task_queue import PLACEMENT_END, Outcome, Task, TaskQueue
from movement.tasks import TARGETED, ArmPoses, TaskConfig, TaskRunner, goal_rejection
from movement.wander import WanderPlan
from navigation.params import config_from_params, unknown_keys

TF_ERRORS = (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException)
STATE_NAMES = {v: k for k, v in vars(GoalStatus).items() if k.isupper()}


class RosRobot:
    """movement.tasks.Robot on ROS: tf pose, /odom, /cmd_vel, /move_base, the arm and its hook, /map, wells."""

    def __init__(self, config: NodeConfig, arm_names: tuple[str, ...]):
        self.config = config
        self.arm_names = arm_names
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        self.arm_pub = rospy.Publisher("arm_controller/command", JointTrajectory, queue_size=1)
        self.move_base = SimpleActionClient("move_base", MoveBaseAction)
        self._odom_yaw = self._joints = self._grid = self._pose_sd = self._hook_loaded = None
        self._wells: dict[str, tuple[float, float]] = {}
        rospy.Subscriber("odom", Odometry, self.on_odom, queue_size=5)
        rospy.Subscriber("amcl_pose", PoseWithCovarianceStamped, self.on_estimate, queue_size=5)
        rospy.Subscriber("joint_states", JointState, self.on_joints, queue_size=5)
        rospy.Subscriber("arm/hook_loaded", Bool, self.on_hook, queue_size=5)
        rospy.Subscriber("cylinder_detections", ObjectDetection, self.on_cylinder, queue_size=20)

    def on_odom(self, msg: Odometry) -> None:
        q = msg.pose.pose.orientation
        self._odom_yaw = yaw_from_quaternion(q.x, q.y, q.z, q.w)

    def on_estimate(self, msg: PoseWithCovarianceStamped) -> None:
        sd = position_sd_from_covariance(msg.pose.covariance)
        if sd is not None:
            self._pose_sd = sd

    def on_joints(self, msg: JointState) -> None:
        self._joints = dict(zip(msg.name, msg.position))

    def on_hook(self, msg: Bool) -> None:
        self._hook_loaded = bool(msg.data)

    def on_cylinder(self, msg: ObjectDetection) -> None:
        if msg.header.frame_id not in ("", self.config.global_frame):
            rospy.logwarn_throttle(10.0, "movement: cylinder in frame %s ignored", msg.header.frame_id)
            return
        xy = (msg.object_pose.position.x, msg.object_pose.position.y)
        if not all(math.isfinite(v) for v in xy):
            rospy.logwarn_throttle(10.0, "movement: cylinder %s at non-finite %s ignored", msg.id, xy)
            return
        self._wells[msg.id] = xy

    def now(self) -> float:
        return rospy.get_time()

    def sleep(self, seconds: float) -> None:
        rospy.sleep(seconds)

    def pose(self):
        """The localiser's latest map -> odom times the latest odometry: fresh even when the
        localiser lags (one lookup through both would freeze at the localiser's last stamp)."""
        config, latest = self.config, rospy.Time(0)
        try:
            map_odom = self.tf_buffer.lookup_transform(config.global_frame, config.odom_frame, latest)
            odom_base = self.tf_buffer.lookup_transform(config.odom_frame, config.base_frame, latest)
        except TF_ERRORS:
            return None
        matrix = matrix_from_transform_msg(map_odom.transform) @ matrix_from_transform_msg(
            odom_base.transform
        )
        return pose2d_from_matrix(matrix)

    def odom_yaw(self):
        return self._odom_yaw

    def pose_sd(self):
        return self._pose_sd

    def drive(self, linear: float, angular: float) -> None:
        twist = Twist()
        twist.linear.x, twist.angular.z = linear, angular
        self.cmd_pub.publish(twist)

    def stop(self) -> None:
        self.cmd_pub.publish(Twist())

    def navigate(self, goal, timeout_s, should_stop):
        if not self.move_base.wait_for_server(rospy.Duration(self.config.move_base_wait_s)):
            return False, f"no /move_base action server within {self.config.move_base_wait_s:.0f} s"
        msg = MoveBaseGoal()
        msg.target_pose.header.frame_id, msg.target_pose.header.stamp = (
            self.config.global_frame,
            rospy.Time.now(),
        )
        msg.target_pose.pose = pose_from_xyz_yaw(goal[0], goal[1], 0.0, goal[2])
        self.move_base.send_goal(msg)
        deadline = self.now() + timeout_s
        while not wait_for_goal(self.move_base, rospy.Duration(0.05)):
            if should_stop() is not None or self.now() > deadline or rospy.is_shutdown():
                self.move_base.cancel_goal()
                self.stop()
                why = should_stop() or f"timed out after {timeout_s:.0f} s"
                return False, f"move_base goal cancelled: {why}"
        state, text = self.move_base.get_state(), self.move_base.get_goal_status_text()
        return state == GoalStatus.SUCCEEDED, f"move_base {STATE_NAMES.get(state, state)}: {text}"

    def move_arm(self, positions, timeout_s, should_stop):
        names = self.arm_names
        trajectory = JointTrajectory(joint_names=list(names))
        trajectory.header.stamp = rospy.Time.now()
        trajectory.points = [
            JointTrajectoryPoint(
                positions=list(positions), time_from_start=rospy.Duration(self.config.arm_motion_s)
            )
        ]
        self.arm_pub.publish(trajectory)
        deadline, error = self.now() + timeout_s, float("inf")
        while self.now() < deadline and should_stop() is None and not rospy.is_shutdown():
            joints = self._joints or {}
            if all(n in joints for n in names):
                error = max(abs(joints[n] - p) for n, p in zip(names, positions))
                if error <= self.config.arm_joint_tolerance_rad:
                    return True, ""
            rospy.sleep(0.05)
        return (
            False,
            f"/joint_states not at the pose within {timeout_s:.0f} s (worst joint {error:.3f} rad off)",
        )

    def grid(self):
        return self._grid

    def set_grid(self, grid: OccupancyGrid) -> None:
        self._grid = grid

    def wells(self):
        return list(self._wells.values())

    def hook_loaded(self):
        return self._hook_loaded


class MovementNode:
    def __init__(self) -> None:
        params = rospy.get_param("~", {})
        classes = (NodeConfig, TaskConfig, FineApproachConfig)
        extra = ("arm", "exploration", "wander_goals", "wander_plan")
        for key in unknown_keys(params, *classes, extra=extra):
            rospy.logwarn("movement: unknown parameter ~%s ignored", key)
        self.config = config_from_params(NodeConfig, params)
        arm = ArmPoses.from_dict(params["arm"])
        self.robot = RosRobot(self.config, arm.joint_names)
        self.exploration_config = config_from_params(ExplorationConfig, params.get("exploration", {}))
        self.fixed_goals = [tuple(g) for g in params.get("wander_goals", [])]
        self.wander = WanderPlan(self.fixed_goals)
        self.run_id = str(rospy.get_param("/run_id", ""))
        # respawned by roslaunch: go on with the tour the killed node saved, not from its first goal
        self.tour_resumed = self.wander.resume(params.get("wander_plan"), self.run_id)
        if self.tour_resumed:
            rospy.logwarn(
                "movement: restarted; resuming the wander tour (%d of %d goals done, pass %d)",
                len(self.wander.done),
                len(self.wander.goals),
                self.wander.passes + 1,
            )
        self.wander.on_change = self.save_wander_plan
        fine = config_from_params(FineApproachConfig, params)
        self.runner = TaskRunner(self.robot, config_from_params(TaskConfig, params), fine, arm, self.wander)
        self.handles: dict[int, actionlib.ServerGoalHandle] = {}
        # on_goal queues a task and files its handle under this lock; work() may start the task at
        # once, and looks its handle up under the lock, so it never finds the task without it
        self.handles_lock = threading.RLock()
        self.queue_pub = rospy.Publisher("movement/queue", String, queue_size=1, latch=True)
        self.marker_pub = rospy.Publisher("markers/exploration", MarkerArray, queue_size=1, latch=True)
        self.queue = TaskQueue(self.on_done, self.publish_queue)
        rospy.Subscriber("map", OccupancyGridMsg, self.on_map, queue_size=1)
        self.server = actionlib.ActionServer(
            "movement", MovementTaskAction, self.on_goal, self.on_cancel, False
        )
        self.server.start()
        rospy.Timer(rospy.Duration(1.0 / self.config.queue_publish_rate_hz), lambda _: self.publish_queue())
        threading.Thread(target=self.work, daemon=True).start()
        rospy.loginfo("movement: /movement ready")

    def on_map(self, msg: OccupancyGridMsg) -> None:
        try:
            self.robot.set_grid(OccupancyGrid.from_msg(msg))
        except ValueError as error:
            rospy.logwarn("movement: unusable /map: %s", error)
            return
        if not self.fixed_goals and not self.tour_resumed:
            threading.Thread(target=self.plan_tour, daemon=True).start()
        else:
            self.publish_markers()
        self.tour_resumed = False  # a later map is a new one: its tour is planned afresh

    def save_wander_plan(self, plan: WanderPlan) -> None:
        """Keep the tour and its progress on the parameter server (~wander_plan), for a respawn."""
        try:
            rospy.set_param("~wander_plan", plan.record(self.run_id))
        except (rospy.ROSException, OSError) as error:
            rospy.logwarn_throttle(10.0, "movement: wander plan not saved: %s", error)

    def plan_tour(self) -> None:
        """Exploration goals from the map, toured from where the localiser puts the robot."""
        grid, deadline = self.robot.grid(), rospy.get_time() + self.config.start_pose_wait_s
        while self.robot.pose() is None and rospy.get_time() < deadline and not rospy.is_shutdown():
            rospy.sleep(0.2)
        pose = self.robot.pose()
        start = pose[:2] if pose is not None else tuple(grid.cell_to_world(grid.height // 2, grid.width // 2))
        try:
            goals = exploration_goals(grid, start, self.exploration_config)
        except ValueError as error:
            rospy.logerr("movement: no exploration goals: %s", error)
            return
        self.wander.set_goals([(g.x, g.y, g.yaw) for g in goals])
        rospy.loginfo("movement: %d exploration goals", len(goals))
        self.publish_markers()

    def publish_markers(self) -> None:
        stamp = rospy.Time.now()
        self.marker_pub.publish(exploration_markers(self.wander.goals, self.wander.done, "map", stamp))

    def publish_queue(self) -> None:
        self.queue_pub.publish(String(json.dumps(self.queue.snapshot())))

    # ---- action server ----------------------------------------------------------
    def on_goal(self, handle) -> None:
        goal = handle.get_goal()
        placement, frame = goal.placement or PLACEMENT_END, goal.target.header.frame_id
        reason = goal_rejection(goal.kind, placement, frame, self.config.global_frame)
        if reason is not None:
            rospy.logwarn("movement: rejected goal '%s': %s", goal.label, reason)
            handle.set_rejected(MovementTaskResult(False, reason, 0), reason)
            return
        payload = pose2d_from_pose(goal.target.pose) if goal.kind in TARGETED and frame else None
        with self.handles_lock:
            task = self.queue.add(goal.kind, payload, goal.label, placement)
            self.handles[task.task_id] = handle
        rospy.loginfo("movement: queued %s #%d '%s' (%s)", goal.kind, task.task_id, goal.label, placement)

    def on_cancel(self, handle) -> None:
        goal_id = handle.get_goal_id().id
        with self.handles_lock:
            ids = [task_id for task_id, known in self.handles.items() if known.get_goal_id().id == goal_id]
        for task_id in ids:
            self.queue.cancel(task_id)

    def on_done(self, task: Task, outcome: Outcome) -> None:
        with self.handles_lock:
            handle = self.handles.pop(task.task_id, None)
        rospy.loginfo(
            "movement: %s #%d ended: %s %s", task.kind, task.task_id, outcome.success, outcome.reason
        )
        if handle is None:
            return
        result = MovementTaskResult(outcome.success, outcome.reason, outcome.retries)
        if outcome.cancelled:
            handle.set_canceled(result, outcome.reason)
        elif outcome.success:
            handle.set_succeeded(result, outcome.reason)
        else:
            handle.set_aborted(result, outcome.reason)

    def report(self, task: Task, status: str, retries: int) -> None:
        """Feedback on the task's goal (its retries, its current goal), and the log."""
        rospy.loginfo("movement: %s #%d: %s", task.kind, task.task_id, status)
        with self.handles_lock:
            handle = self.handles.get(task.task_id)
        if handle is not None:
            handle.publish_feedback(MovementTaskFeedback(status, retries))

    def work(self) -> None:
        """Run the queue's tasks one by one until shutdown; one bad task never ends the loop."""
        while not rospy.is_shutdown():
            task = self.queue.start_next(wait_s=0.2)
            if task is None:
                continue
            with self.handles_lock:
                handle = self.handles.get(task.task_id)
            if handle is not None and handle.get_goal_status().status == GoalStatus.PENDING:
                handle.set_accepted(f"running {task.kind}")
            try:
                outcome = self.runner.run(task, self.queue.stop_reason, functools.partial(self.report, task))
            except Exception as error:  # noqa: BLE001 - a failed task must not stop the controller
                rospy.logerr("movement: %s #%d raised %r", task.kind, task.task_id, error)
                self.robot.stop()
                outcome = Outcome(False, f"internal error: {error!r}")
            self.queue.finish_current(outcome)
            if outcome.move_to_end and self.queue.find(task.task_id) is not None:
                self.report(task, f"moved to the end of the queue: {outcome.reason}", task.retries)
            if task.kind == "wander":
                self.publish_markers()


if __name__ == "__main__":
    rospy.init_node("movement")
    MovementNode()
    rospy.spin()
