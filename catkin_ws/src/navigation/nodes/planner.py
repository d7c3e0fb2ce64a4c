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

import actionlib
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseActionGoal, MoveBaseFeedback, MoveBaseResult
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from nav_msgs.msg import Path
from sensor_msgs.msg import LaserScan

from erazem_geometry.messages import position_sd_from_covariance
from erazem_ros import node as ros
from erazem_ros.params import load_configs
from navigation.shared_navigator import CANCELLED, CONFIGS, Ending, GoalSession, SharedNavigator, refused


class PlannerNode:
    def __init__(self) -> None:
        params = ros.private_params("planner", *CONFIGS)
        self.config, *configs = load_configs(params, *CONFIGS)
        self.shared = SharedNavigator.from_configs(*configs)
        self.map_info = None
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
        self.server = actionlib.SimpleActionServer("move_base", MoveBaseAction, self.execute, False)
        self.server.start()
        rospy.loginfo("planner: /move_base ready (waiting for /map)")

    def on_map(self, msg: OccupancyGridMsg) -> None:
        grid = ros.grid_from_msg("planner", msg)
        if grid is not None:
            used, text = self.shared.take_map(grid)
            self.map_info = msg.info if used else self.map_info
            (rospy.loginfo if used else rospy.logwarn)(text)

    def publish_costmap(self, _event=None) -> None:
        """The inflated costmap with the live layer, for rviz (costmap_2d's 0..100 scale)."""
        if self.shared.ready and self.costmap_pub.get_num_connections() > 0:
            msg = OccupancyGridMsg(info=self.map_info, data=self.shared.occupancy_values().ravel().tolist())
            msg.header.stamp, msg.header.frame_id = rospy.Time.now(), self.config.global_frame
            self.costmap_pub.publish(msg)

    def on_scan(self, msg: LaserScan) -> None:
        frame, timeout = self.config.global_frame, self.config.tf_timeout
        try:
            if self.shared.ready:
                sensor = ros.lookup_matrix(
                    self.tf_buffer, frame, msg.header.frame_id, msg.header.stamp, timeout
                )
                self.shared.add_scan(sensor, msg, self.config.scan_beam_step)
        except ros.TF_ERRORS as error:
            rospy.logwarn_throttle(5.0, f"planner: no transform for the scan: {error}")

    def on_estimate(self, msg: PoseWithCovarianceStamped) -> None:
        """The localiser's confidence gates the live layer (Costmap.set_pose_sd)."""
        sd, position = position_sd_from_covariance(msg.pose.covariance), msg.pose.pose.position
        if sd is not None and self.shared.ready:
            note = self.shared.set_pose_sd(sd, msg.header.stamp.to_sec(), (position.x, position.y))
            if note is not None:
                (rospy.logwarn if note[0] else rospy.loginfo)(note[1])

    def on_simple_goal(self, msg: PoseStamped) -> None:
        """Like move_base: a simple goal becomes an action goal (so it preempts the current one)."""
        goal = MoveBaseActionGoal()
        goal.header.stamp, goal.goal.target_pose = rospy.Time.now(), msg
        self.goal_pub.publish(goal)

    def robot_pose(self, timeout: float | None = None) -> tuple[float, float, float]:
        timeout = self.config.tf_timeout if timeout is None else timeout
        return ros.lookup_pose2d(self.tf_buffer, self.config.global_frame, self.config.base_frame, timeout)

    def start_goal(self, goal_msg) -> str | None:
        """Accept a goal; the reason when it is refused at once."""
        if not self.shared.ready:
            return "no map received yet"
        try:
            frame, timeout = self.config.global_frame, self.config.tf_timeout
            goal = ros.pose2d_in_frame(self.tf_buffer, frame, goal_msg.target_pose, timeout)
            pose = self.robot_pose(timeout=self.config.pose_timeout)
        except ros.TF_ERRORS as error:
            return f"no robot pose or goal frame transform: {error}"
        except ValueError as error:
            return str(error)
        reason = self.shared.start_goal(goal, pose, rospy.Time.now().to_sec())
        rospy.loginfo("planner: goal (%.2f, %.2f, %.2f)", *goal)
        return reason

    def end(self, ending: Ending) -> None:
        """Close the goal as the shared navigator decided (shared_navigator.Ending)."""
        if ending.cancel:
            self.shared.cancel()
        if ending.stop:
            self.cmd_pub.publish(ros.twist())
        if ending.log:
            (rospy.logwarn if ending.warns else rospy.loginfo)(f"planner: {ending.log}")
        getattr(self.server, f"set_{ending.outcome}")(MoveBaseResult(), ending.text)

    def execute(self, goal_msg) -> None:
        reason = self.start_goal(goal_msg)
        if reason is not None:
            return self.end(refused(reason, stop=False))
        rate = rospy.Rate(self.config.controller_frequency)
        session = GoalSession(self.config.pose_timeout, rospy.get_time())
        while not rospy.is_shutdown():
            ending = self.preempt(session) if self.server.is_preempt_requested() else None
            ending = ending or self.cycle(session)
            if ending is not None:
                return self.end(ending)
            rate.sleep()

    def preempt(self, session: GoalSession) -> Ending | None:
        """A cancel ends the goal; a new goal replaces it (or ends it, refused)."""
        if not self.server.is_new_goal_available():
            return CANCELLED
        reason = self.start_goal(self.server.accept_new_goal())
        session.restart()
        return None if reason is None else refused(reason)

    def cycle(self, session: GoalSession) -> Ending | None:
        """One control cycle: drive, publish a new plan and the feedback; the ending, if any."""
        try:
            pose = self.robot_pose()
        except ros.TF_ERRORS as error:
            self.cmd_pub.publish(ros.twist())
            return session.pose_missing(rospy.get_time(), error)
        cycle = self.shared.cycle(session, pose, rospy.get_time())
        for note in cycle.notes:
            rospy.loginfo("planner: %s", note)
        if cycle.ending is not None:
            return cycle.ending
        self.cmd_pub.publish(ros.twist(cycle.linear, cycle.angular))
        if cycle.plan is not None:
            self.plan_pub.publish(ros.path_msg(cycle.plan.path, self.config.global_frame, rospy.Time.now()))
        here = ros.pose_stamped(self.config.global_frame, rospy.Time.now(), *pose)
        self.server.publish_feedback(MoveBaseFeedback(base_position=here))
        return None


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
