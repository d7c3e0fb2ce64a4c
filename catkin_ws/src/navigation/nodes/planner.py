#!/usr/bin/env python3
"""planner: move_base-like navigation with the MoveBaseAction interface.

/move_base (actionlib, move_base_msgs/MoveBaseAction; feedback = base_position,
preemption, cancel) and /move_base_simple/goal take goals in the map frame; the
robot pose comes from tf (map -> base_footprint); /scan feeds the costmap's
live layer; navigation.navigator.Navigator plans, follows, replans and
recovers; /cmd_vel drives the base and /move_base/global_plan shows the plan.
Refused goals are aborted at once with the reason as the result text.
"""

from __future__ import annotations

import math
import threading

import actionlib
import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseActionGoal, MoveBaseFeedback, MoveBaseResult
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from nav_msgs.msg import Path
from sensor_msgs.msg import LaserScan

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.messages import position_sd_from_covariance
from erazem_geometry.transforms import (
    matrix_from_pose2d,
    matrix_from_transform_msg,
    pose2d_from_matrix,
    quaternion_from_yaw,
    transform_points,
    yaw_from_quaternion,
)
from navigation.costmap import Costmap, CostmapConfig, scan_beams
from navigation.global_planner import GlobalPlanner, PlannerConfig
from navigation.local_controller import ControllerConfig, LocalController
from navigation.navigator import ABORTED, SUCCEEDED, Navigator, NavigatorConfig, PlannerNodeConfig
from navigation.params import config_from_params, unknown_keys
from navigation.recovery import RecoveryConfig, RecoverySequence

TF_ERRORS = (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException)


class PlannerNode:
    def __init__(self) -> None:
        params = rospy.get_param("~", {})
        classes = (
            CostmapConfig,
            PlannerConfig,
            ControllerConfig,
            RecoveryConfig,
            NavigatorConfig,
            PlannerNodeConfig,
        )
        for key in unknown_keys(params, *classes):
            rospy.logwarn("planner: unknown parameter ~%s ignored", key)
        self.config = config_from_params(PlannerNodeConfig, params)
        self.costmap_config = config_from_params(CostmapConfig, params)
        self.navigator_config = config_from_params(NavigatorConfig, params)
        self.planner = GlobalPlanner(config_from_params(PlannerConfig, params))
        self.controller = LocalController(config_from_params(ControllerConfig, params))
        self.recovery_config = config_from_params(RecoveryConfig, params)
        self.lock = threading.Lock()
        self.navigator: Navigator | None = None
        self.published_plan = None
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        self.plan_pub = rospy.Publisher("move_base/global_plan", Path, queue_size=1, latch=True)
        self.goal_pub = rospy.Publisher("move_base/goal", MoveBaseActionGoal, queue_size=1)
        self.costmap_pub = rospy.Publisher("move_base/global_costmap/costmap", OccupancyGridMsg, queue_size=1)
        self.map_info = None
        rospy.Subscriber("map", OccupancyGridMsg, self.on_map, queue_size=1)
        rospy.Timer(rospy.Duration(1.0 / self.config.costmap_publish_frequency), self.publish_costmap)
        rospy.Subscriber("scan", LaserScan, self.on_scan, queue_size=1, buff_size=2**20)
        rospy.Subscriber("move_base_simple/goal", PoseStamped, self.on_simple_goal, queue_size=1)
        rospy.Subscriber("amcl_pose", PoseWithCovarianceStamped, self.on_estimate, queue_size=5)
        self.server = actionlib.SimpleActionServer(
            "move_base", MoveBaseAction, self.execute, auto_start=False
        )
        self.server.start()
        rospy.loginfo("planner: /move_base ready (waiting for /map)")

    # ---- inputs ------------------------------------------------------------
    def on_map(self, msg: OccupancyGridMsg) -> None:
        try:
            costmap = Costmap(OccupancyGrid.from_msg(msg), self.costmap_config)
            costmap.refresh()
        except ValueError as error:
            rospy.logwarn("planner: unusable /map: %s", error)
            return
        with self.lock:
            self.map_info = msg.info
            if self.navigator is None:
                self.navigator = Navigator(
                    self.navigator_config,
                    costmap,
                    self.planner,
                    self.controller,
                    RecoverySequence(self.recovery_config, costmap),
                )
            else:
                self.navigator.set_costmap(costmap)
        rospy.loginfo("planner: costmap %d x %d", costmap.grid.width, costmap.grid.height)

    def publish_costmap(self, _event=None) -> None:
        """The inflated costmap with the live layer, for rviz (costmap_2d's 0..100 scale)."""
        if self.navigator is None or self.costmap_pub.get_num_connections() == 0:
            return
        with self.lock:
            values = self.navigator.costmap.occupancy_values()
            msg = OccupancyGridMsg(info=self.map_info)
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.config.global_frame
        msg.data = values.ravel().tolist()
        self.costmap_pub.publish(msg)

    def lookup_matrix(self, target: str, source: str, stamp) -> np.ndarray:
        transform = self.tf_buffer.lookup_transform(
            target, source, stamp, rospy.Duration(self.config.tf_timeout)
        )
        return matrix_from_transform_msg(transform.transform)

    def on_scan(self, msg: LaserScan) -> None:
        if self.navigator is None:
            return
        try:
            sensor = self.lookup_matrix(self.config.global_frame, msg.header.frame_id, msg.header.stamp)
        except TF_ERRORS as error:
            rospy.logwarn_throttle(5.0, f"planner: no transform for the scan: {error}")
            return
        step = max(self.config.scan_beam_step, 1)
        ranges = np.asarray(msg.ranges, dtype=float)[::step]
        angles = (msg.angle_min + msg.angle_increment * np.arange(len(msg.ranges)))[::step]
        ends, hit, blind = scan_beams(
            ranges, angles, msg.range_min, msg.range_max, self.costmap_config.raytrace_range
        )
        points = transform_points(sensor, np.column_stack([ends, np.zeros(len(ends))]))
        with self.lock:
            self.navigator.costmap.update_from_scan((sensor[0, 3], sensor[1, 3]), points[:, :2], hit, blind)

    def on_estimate(self, msg: PoseWithCovarianceStamped) -> None:
        """The localiser's confidence gates the live layer (Costmap.set_pose_sd)."""
        sd = position_sd_from_covariance(msg.pose.covariance)
        if sd is None or self.navigator is None:
            return
        with self.lock:
            position = msg.pose.pose.position
            cleared = self.navigator.costmap.set_pose_sd(
                sd, msg.header.stamp.to_sec(), (position.x, position.y)
            )
            unsure = not self.navigator.costmap.pose_trusted
        if cleared is not None and unsure:
            rospy.logwarn(
                f"planner: the localiser is unsure (position sd {sd:.2f} m): {cleared} live obstacle cells"
                " cleared, no scan marks obstacles until it is sure again"
            )
        elif cleared is not None:
            rospy.loginfo(f"planner: {cleared} live obstacle cells marked just after relocalising cleared")

    def on_simple_goal(self, msg: PoseStamped) -> None:
        """Like move_base: a simple goal becomes an action goal (so it preempts the current one)."""
        goal = MoveBaseActionGoal()
        goal.header.stamp = rospy.Time.now()
        goal.goal.target_pose = msg
        self.goal_pub.publish(goal)

    # ---- action --------------------------------------------------------------
    def robot_pose(self, timeout: float | None = None) -> tuple[float, float, float]:
        transform = self.tf_buffer.lookup_transform(
            self.config.global_frame,
            self.config.base_frame,
            rospy.Time(0),
            rospy.Duration(self.config.tf_timeout if timeout is None else timeout),
        )
        return pose2d_from_matrix(matrix_from_transform_msg(transform.transform))

    def goal_from(self, target: PoseStamped) -> tuple[float, float, float]:
        frame = target.header.frame_id.lstrip("/") or self.config.global_frame
        p, q = target.pose.position, target.pose.orientation
        norm = math.sqrt(q.x**2 + q.y**2 + q.z**2 + q.w**2)
        if not math.isfinite(norm) or norm < 1e-6:
            raise ValueError("goal orientation is not a valid quaternion")
        yaw = yaw_from_quaternion(q.x / norm, q.y / norm, q.z / norm, q.w / norm)
        if frame == self.config.global_frame:
            return p.x, p.y, yaw
        matrix = self.lookup_matrix(self.config.global_frame, frame, rospy.Time(0))
        return pose2d_from_matrix(matrix @ matrix_from_pose2d(p.x, p.y, yaw))

    def stop(self) -> None:
        self.cmd_pub.publish(Twist())

    def publish_plan(self) -> None:
        plan = self.navigator.plan
        if plan is None or plan is self.published_plan:
            return
        self.published_plan = plan
        msg = Path()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.config.global_frame
        for x, y in plan.path:
            pose = PoseStamped()
            pose.header = msg.header
            pose.pose.position.x, pose.pose.position.y = float(x), float(y)
            pose.pose.orientation.w = 1.0
            msg.poses.append(pose)
        self.plan_pub.publish(msg)

    def start_goal(self, goal_msg) -> str | None:
        """Accept a goal; the reason when it is refused at once."""
        if self.navigator is None:
            return "no map received yet"
        try:
            goal = self.goal_from(goal_msg.target_pose)
            pose = self.robot_pose(timeout=self.config.pose_timeout)
        except TF_ERRORS as error:
            return f"no robot pose or goal frame transform: {error}"
        except ValueError as error:
            return str(error)
        with self.lock:
            step = self.navigator.set_goal(goal, pose, rospy.Time.now().to_sec())
        rospy.loginfo("planner: goal (%.2f, %.2f, %.2f)", *goal)
        return step.message if step.status == ABORTED else None

    def execute(self, goal_msg) -> None:
        reason = self.start_goal(goal_msg)
        if reason is not None:
            rospy.logwarn("planner: goal refused: %s", reason)
            self.server.set_aborted(MoveBaseResult(), reason)
            return
        rate = rospy.Rate(self.config.controller_frequency)
        notes_logged = 0
        last_pose_time = rospy.Time.now()
        while not rospy.is_shutdown():
            if self.server.is_preempt_requested():
                if self.server.is_new_goal_available():
                    reason = self.start_goal(self.server.accept_new_goal())
                    notes_logged = 0
                    if reason is not None:
                        self.stop()
                        rospy.logwarn("planner: goal refused: %s", reason)
                        self.server.set_aborted(MoveBaseResult(), reason)
                        return
                else:
                    with self.lock:
                        self.navigator.cancel()
                    self.stop()
                    self.server.set_preempted(MoveBaseResult(), "goal cancelled")
                    return
            try:
                pose = self.robot_pose()
                last_pose_time = rospy.Time.now()
            except TF_ERRORS as error:
                self.stop()
                if (rospy.Time.now() - last_pose_time).to_sec() > self.config.pose_timeout:
                    with self.lock:
                        self.navigator.cancel()
                    self.server.set_aborted(MoveBaseResult(), f"lost the robot pose: {error}")
                    return
                rate.sleep()
                continue
            try:
                with self.lock:
                    step = self.navigator.step(pose, rospy.Time.now().to_sec())
                    notes = list(self.navigator.notes)
            except ValueError as error:
                self.stop()
                with self.lock:
                    self.navigator.cancel()
                rospy.logwarn("planner: goal aborted on an internal error: %s", error)
                self.server.set_aborted(MoveBaseResult(), f"internal error: {error}")
                return
            for note in notes[notes_logged:]:
                rospy.loginfo("planner: %s", note)
            notes_logged = len(notes)
            if step.status == SUCCEEDED:
                self.stop()
                self.server.set_succeeded(MoveBaseResult(), step.message)
                rospy.loginfo("planner: %s", step.message)
                return
            if step.status == ABORTED:
                self.stop()
                rospy.logwarn("planner: goal aborted: %s", step.message)
                self.server.set_aborted(MoveBaseResult(), step.message)
                return
            cmd = Twist()
            cmd.linear.x, cmd.angular.z = step.linear, step.angular
            self.cmd_pub.publish(cmd)
            self.publish_plan()
            feedback = MoveBaseFeedback()
            feedback.base_position.header.stamp = rospy.Time.now()
            feedback.base_position.header.frame_id = self.config.global_frame
            feedback.base_position.pose.position.x, feedback.base_position.pose.position.y = pose[0], pose[1]
            q = quaternion_from_yaw(pose[2])
            o = feedback.base_position.pose.orientation
            o.x, o.y, o.z, o.w = q
            self.server.publish_feedback(feedback)
            rate.sleep()


def main() -> None:
    rospy.init_node("planner")
    try:
        PlannerNode()
    except ValueError as error:
        rospy.logfatal("planner: bad configuration: %s", error)
        raise SystemExit(1) from error
    rospy.spin()


if __name__ == "__main__":
    main()
