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

import threading

import actionlib
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseActionGoal, MoveBaseFeedback, MoveBaseResult
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from nav_msgs.msg import Path
from sensor_msgs.msg import LaserScan

from erazem_geometry.messages import position_sd_from_covariance
from erazem_geometry.transforms import matrix_from_pose2d, pose2d_from_matrix
from erazem_ros.node import (
    TF_ERRORS,
    grid_from_msg,
    lookup_matrix,
    path_msg,
    pose_stamped,
    private_params,
    twist,
)
from erazem_ros.params import load_configs
from navigation.costmap import Costmap, CostmapConfig
from navigation.global_planner import GlobalPlanner, PlannerConfig
from navigation.local_controller import ControllerConfig, LocalController
from navigation.navigator import ABORTED, SUCCEEDED, Navigator, NavigatorConfig, PlannerNodeConfig
from navigation.planner_support import goal_yaw, live_layer_note, scan_in_map
from navigation.recovery import RecoveryConfig, RecoverySequence

CONFIGS = (PlannerNodeConfig, CostmapConfig, NavigatorConfig, PlannerConfig, ControllerConfig, RecoveryConfig)


class PlannerNode:
    def __init__(self) -> None:
        params = private_params("planner", *CONFIGS)
        self.config, self.costmap_config, self.navigator_config, planner, controller, self.recovery_config = (
            load_configs(params, *CONFIGS)
        )
        self.planner, self.controller = GlobalPlanner(planner), LocalController(controller)
        self.lock = threading.Lock()
        self.navigator: Navigator | None = None
        self.published_plan = self.map_info = None
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.cmd_pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        self.plan_pub = rospy.Publisher("move_base/global_plan", Path, queue_size=1, latch=True)
        self.goal_pub = rospy.Publisher("move_base/goal", MoveBaseActionGoal, queue_size=1)
        self.costmap_pub = rospy.Publisher("move_base/global_costmap/costmap", OccupancyGridMsg, queue_size=1)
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
        grid = grid_from_msg("planner", msg)
        if grid is None:
            return
        try:
            costmap = Costmap(grid, self.costmap_config)
            costmap.refresh()
        except ValueError as error:
            rospy.logwarn("planner: unusable /map: %s", error)
            return
        with self.lock:
            self.map_info = msg.info
            if self.navigator is None:
                recovery = RecoverySequence(self.recovery_config, costmap)
                self.navigator = Navigator(
                    self.navigator_config, costmap, self.planner, self.controller, recovery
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
        msg.header.stamp, msg.header.frame_id = rospy.Time.now(), self.config.global_frame
        msg.data = values.ravel().tolist()
        self.costmap_pub.publish(msg)

    def on_scan(self, msg: LaserScan) -> None:
        if self.navigator is None:
            return
        frame, timeout = self.config.global_frame, self.config.tf_timeout
        try:
            sensor = lookup_matrix(self.tf_buffer, frame, msg.header.frame_id, msg.header.stamp, timeout)
        except TF_ERRORS as error:
            rospy.logwarn_throttle(5.0, f"planner: no transform for the scan: {error}")
            return
        update = scan_in_map(sensor, msg, self.config.scan_beam_step, self.costmap_config.raytrace_range)
        with self.lock:
            self.navigator.costmap.update_from_scan(*update)

    def on_estimate(self, msg: PoseWithCovarianceStamped) -> None:
        """The localiser's confidence gates the live layer (Costmap.set_pose_sd)."""
        sd = position_sd_from_covariance(msg.pose.covariance)
        if sd is None or self.navigator is None:
            return
        position = msg.pose.pose.position
        with self.lock:
            cleared = self.navigator.costmap.set_pose_sd(
                sd, msg.header.stamp.to_sec(), (position.x, position.y)
            )
            note = live_layer_note(cleared, not self.navigator.costmap.pose_trusted, sd)
        if note is not None:
            (rospy.logwarn if note[0] else rospy.loginfo)(note[1])

    def on_simple_goal(self, msg: PoseStamped) -> None:
        """Like move_base: a simple goal becomes an action goal (so it preempts the current one)."""
        goal = MoveBaseActionGoal()
        goal.header.stamp, goal.goal.target_pose = rospy.Time.now(), msg
        self.goal_pub.publish(goal)

    # ---- action --------------------------------------------------------------
    def robot_pose(self, timeout: float | None = None) -> tuple[float, float, float]:
        timeout = self.config.tf_timeout if timeout is None else timeout
        frames = (self.config.global_frame, self.config.base_frame)
        return pose2d_from_matrix(lookup_matrix(self.tf_buffer, *frames, rospy.Time(0), timeout))

    def goal_from(self, target: PoseStamped) -> tuple[float, float, float]:
        frame = target.header.frame_id.lstrip("/") or self.config.global_frame
        p, q = target.pose.position, target.pose.orientation
        yaw = goal_yaw(q.x, q.y, q.z, q.w)
        if frame == self.config.global_frame:
            return p.x, p.y, yaw
        matrix = lookup_matrix(
            self.tf_buffer, self.config.global_frame, frame, rospy.Time(0), self.config.tf_timeout
        )
        return pose2d_from_matrix(matrix @ matrix_from_pose2d(p.x, p.y, yaw))

    def publish_plan(self) -> None:
        plan = self.navigator.plan
        if plan is not None and plan is not self.published_plan:
            self.published_plan = plan
            self.plan_pub.publish(path_msg(plan.path, self.config.global_frame, rospy.Time.now()))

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

    def end(self, outcome: str, text: str, log: str = "", stop: bool = True, cancel: bool = False) -> None:
        """Close the goal as `outcome` (aborted, preempted, succeeded) with the result `text`."""
        if cancel:
            with self.lock:
                self.navigator.cancel()
        if stop:
            self.cmd_pub.publish(twist())
        if log:
            (rospy.loginfo if outcome == "succeeded" else rospy.logwarn)(f"planner: {log}")
        getattr(self.server, f"set_{outcome}")(MoveBaseResult(), text)

    def execute(self, goal_msg) -> None:
        reason = self.start_goal(goal_msg)
        if reason is not None:
            return self.end("aborted", reason, f"goal refused: {reason}", stop=False)
        rate, notes_logged, last_pose_time = rospy.Rate(self.config.controller_frequency), 0, rospy.Time.now()
        while not rospy.is_shutdown():
            if self.server.is_preempt_requested():
                if not self.server.is_new_goal_available():
                    return self.end("preempted", "goal cancelled", cancel=True)
                reason, notes_logged = self.start_goal(self.server.accept_new_goal()), 0
                if reason is not None:
                    return self.end("aborted", reason, f"goal refused: {reason}")
            try:
                pose, last_pose_time = self.robot_pose(), rospy.Time.now()
            except TF_ERRORS as error:
                self.cmd_pub.publish(twist())
                if (rospy.Time.now() - last_pose_time).to_sec() > self.config.pose_timeout:
                    return self.end("aborted", f"lost the robot pose: {error}", cancel=True)
                rate.sleep()
                continue
            try:
                with self.lock:
                    step, notes = (
                        self.navigator.step(pose, rospy.Time.now().to_sec()),
                        list(self.navigator.notes),
                    )
            except ValueError as error:
                log = f"goal aborted on an internal error: {error}"
                return self.end("aborted", f"internal error: {error}", log, cancel=True)
            for note in notes[notes_logged:]:
                rospy.loginfo("planner: %s", note)
            notes_logged = len(notes)
            if step.status == SUCCEEDED:
                return self.end("succeeded", step.message, step.message)
            if step.status == ABORTED:
                return self.end("aborted", step.message, f"goal aborted: {step.message}")
            self.cmd_pub.publish(twist(step.linear, step.angular))
            self.publish_plan()
            here = pose_stamped(self.config.global_frame, rospy.Time.now(), *pose)
            self.server.publish_feedback(MoveBaseFeedback(base_position=here))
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
