"""What every node does the same way on rospy: read its ~ parameters, look up tf, read /map,
drive the base, publish a path. Each helper logs with the node's name in front, as the
nodes always have.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Path
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.messages import pose_from_xyz_yaw
from erazem_geometry.transforms import matrix_from_transform_msg, pose2d_from_matrix
from erazem_ros.params import unknown_keys

TF_ERRORS = (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException)


def private_params(node: str, *classes: type, extra: tuple[str, ...] = ()) -> dict:
    """The node's ~ namespace as a dict, with a warning for each key no config class knows."""
    params = rospy.get_param("~", {})
    for key in unknown_keys(params, *classes, extra=extra):
        rospy.logwarn("%s: unknown parameter ~%s ignored", node, key)
    return params


def lookup_matrix(
    buffer: tf2_ros.Buffer, target: str, source: str, stamp, timeout_s: float = 0.0
) -> np.ndarray:
    """The 4 x 4 transform from `source` to `target` at `stamp` (raises one of TF_ERRORS)."""
    transform = buffer.lookup_transform(target, source, stamp, rospy.Duration(timeout_s))
    return matrix_from_transform_msg(transform.transform)


def latest_pose(buffer: tf2_ros.Buffer, global_frame: str, odom_frame: str, base_frame: str):
    """(x, y, yaw) of `base_frame` in `global_frame` as the latest global -> odom times the latest
    odom -> base: fresh even when the localiser lags (one lookup through both would freeze at the
    localiser's last stamp); None without both transforms."""
    latest = rospy.Time(0)
    try:
        global_odom = lookup_matrix(buffer, global_frame, odom_frame, latest)
        odom_base = lookup_matrix(buffer, odom_frame, base_frame, latest)
    except TF_ERRORS:
        return None
    return pose2d_from_matrix(global_odom @ odom_base)


def poll_until(check, timeout_s: float, should_stop, period_s: float = 0.05) -> bool:
    """Call `check()` every `period_s` (sim time) until it is true (True), or until `timeout_s`
    passed, `should_stop()` gave a reason or rospy shut down (False)."""
    deadline = rospy.get_time() + timeout_s
    while rospy.get_time() < deadline and should_stop() is None and not rospy.is_shutdown():
        if check():
            return True
        rospy.sleep(period_s)
    return False


def joint_trajectory(names, positions, duration_s: float, stamp) -> JointTrajectory:
    """A one-point JointTrajectory reaching `positions` after `duration_s`."""
    point = JointTrajectoryPoint(positions=list(positions), time_from_start=rospy.Duration(duration_s))
    msg = JointTrajectory(joint_names=list(names), points=[point])
    msg.header.stamp = stamp
    return msg


def grid_from_msg(node: str, msg) -> OccupancyGrid | None:
    """The map of a nav_msgs/OccupancyGrid, or None with a warning when it is unusable."""
    try:
        return OccupancyGrid.from_msg(msg)
    except (ValueError, AttributeError) as error:
        rospy.logwarn("%s: unusable /map: %s", node, error)
        return None


def pose_stamped(frame_id: str, stamp, x: float, y: float, yaw: float) -> PoseStamped:
    """A PoseStamped on the floor plane at (x, y) turned `yaw`."""
    msg = PoseStamped(pose=pose_from_xyz_yaw(x, y, 0.0, yaw))
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    return msg


class BaseCommands:
    """Sim time and the base's velocity commands, for a node's robot adapter."""

    def __init__(self, topic: str = "cmd_vel") -> None:
        self.cmd_pub = rospy.Publisher(topic, Twist, queue_size=1)

    def now(self) -> float:
        return rospy.get_time()

    def sleep(self, seconds: float) -> None:
        rospy.sleep(seconds)

    def drive(self, linear: float, angular: float) -> None:
        self.cmd_pub.publish(twist(linear, angular))

    def stop(self) -> None:
        self.cmd_pub.publish(twist())


def twist(linear: float = 0.0, angular: float = 0.0) -> Twist:
    """A planar velocity command (m/s forward, rad/s about z)."""
    msg = Twist()
    msg.linear.x, msg.angular.z = linear, angular
    return msg


def path_msg(points: Iterable[tuple[float, float]], frame_id: str, stamp) -> Path:
    """A nav_msgs/Path through the (x, y) `points`, poses unrotated."""
    msg = Path()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    for x, y in points:
        pose = PoseStamped()
        pose.header = msg.header
        pose.pose.position.x, pose.pose.position.y = float(x), float(y)
        pose.pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg
