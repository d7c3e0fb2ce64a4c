"""What every node does the same way on rospy: read its ~ parameters, look up tf, read /map,
drive the base, publish a path. Each helper logs with the node's name in front, as the
nodes always have.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import message_filters
import numpy as np
import rospy
import tf2_ros
from geometry_msgs.msg import PoseStamped, PoseWithCovarianceStamped, Twist
from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import CameraInfo, Image
from trajectory_msgs.msg import JointTrajectory, JointTrajectoryPoint

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.messages import pose_from_xyz_yaw, position_sd_from_covariance
from erazem_geometry.transforms import (
    TURN_RATE_WINDOW_S,
    matrix_from_pose2d,
    matrix_from_transform_msg,
    pose2d_from_matrix,
    turn_rate_between,
    yaw_from_quaternion,
)
from erazem_ros.actions import SimpleActionClient, run_goal
from erazem_ros.params import unknown_keys

TF_ERRORS = (tf2_ros.LookupException, tf2_ros.ConnectivityException, tf2_ros.ExtrapolationException)


def private_params(node: str, *classes: type, extra: tuple[str, ...] = ()) -> dict:
    """The node's ~ namespace as a dict, with a warning for each key no config class knows."""
    params = rospy.get_param("~", {})
    for key in unknown_keys(params, *classes, extra=extra):
        rospy.logwarn("%s: unknown parameter ~%s ignored", node, key)
    return params


def save_private_param(node: str, name: str, value) -> None:
    """Keep `value` as ~`name` on the parameter server (state for a respawned self); a master that
    is gone is a throttled warning, not a crash."""
    try:
        rospy.set_param(f"~{name}", value)
    except (rospy.ROSException, OSError) as error:
        rospy.logwarn_throttle(10.0, "%s: ~%s not saved: %s", node, name, error)


def lookup_matrix(
    buffer: tf2_ros.Buffer, target: str, source: str, stamp, timeout_s: float = 0.0
) -> np.ndarray:
    """The 4 x 4 transform from `source` to `target` at `stamp` (raises one of TF_ERRORS)."""
    transform = buffer.lookup_transform(target, source, stamp, rospy.Duration(timeout_s))
    return matrix_from_transform_msg(transform.transform)


def lookup_pose2d(buffer: tf2_ros.Buffer, target: str, source: str, timeout_s: float, stamp=None):
    """(x, y, yaw) of frame `source` in `target` at `stamp` (None: the latest time; raises one of
    TF_ERRORS)."""
    at = rospy.Time(0) if stamp is None else stamp
    return pose2d_from_matrix(lookup_matrix(buffer, target, source, at, timeout_s))


def base_turn_rate(buffer: tf2_ros.Buffer, odom_frame: str, base_frame: str, stamp) -> float | None:
    """|Turn rate| (rad/s) of `base_frame` in `odom_frame` over the TURN_RATE_WINDOW_S before `stamp`
    (a rospy.Time); None while tf does not cover that window."""
    if stamp.to_sec() < TURN_RATE_WINDOW_S:
        return None
    try:
        now = lookup_pose2d(buffer, odom_frame, base_frame, 0.0, stamp)
        before = lookup_pose2d(
            buffer, odom_frame, base_frame, 0.0, stamp - rospy.Duration(TURN_RATE_WINDOW_S)
        )
    except TF_ERRORS:
        return None
    return turn_rate_between(now[2], before[2])


def goal_yaw(x: float, y: float, z: float, w: float) -> float:
    """The yaw of a goal's quaternion, normalised first; ValueError for a zero or non-finite one."""
    norm = math.sqrt(x**2 + y**2 + z**2 + w**2)
    if not math.isfinite(norm) or norm < 1e-6:
        raise ValueError("goal orientation is not a valid quaternion")
    return yaw_from_quaternion(x / norm, y / norm, z / norm, w / norm)


def pose2d_in_frame(buffer: tf2_ros.Buffer, frame: str, target: PoseStamped, timeout_s: float):
    """A PoseStamped as (x, y, yaw) in `frame` (an empty frame id is `frame`); its quaternion is
    normalised first, and a zero or non-finite one is a ValueError (raises one of TF_ERRORS)."""
    source = target.header.frame_id.lstrip("/") or frame
    p, q = target.pose.position, target.pose.orientation
    yaw = goal_yaw(q.x, q.y, q.z, q.w)
    if source == frame:
        return p.x, p.y, yaw
    matrix = lookup_matrix(buffer, frame, source, rospy.Time(0), timeout_s)
    return pose2d_from_matrix(matrix @ matrix_from_pose2d(p.x, p.y, yaw))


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


def rgbd_synchroniser(
    rgb_topic: str, depth_topic: str, info_topic: str, queue_size: int, slop_s: float | None, callback
):
    """rgb + depth images + camera info through message_filters, `callback(rgb, depth, info)` for
    each set: exact stamps (TimeSynchronizer) when `slop_s` is None, else approximate."""
    subscribers = [
        message_filters.Subscriber(rgb_topic, Image, queue_size=2, buff_size=2**24),
        message_filters.Subscriber(depth_topic, Image, queue_size=2, buff_size=2**24),
        message_filters.Subscriber(info_topic, CameraInfo, queue_size=2),
    ]
    if slop_s is None:
        synchroniser = message_filters.TimeSynchronizer(subscribers, queue_size)
    else:
        synchroniser = message_filters.ApproximateTimeSynchronizer(subscribers, queue_size, slop_s)
    synchroniser.registerCallback(callback)
    return synchroniser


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


class MobileBase(BaseCommands):
    """A differential-drive base on ROS for a node that moves it: the localised pose from tf,
    the odometry's yaw, the localiser's position sd, /cmd_vel and a /move_base client."""

    def __init__(self, global_frame: str, odom_frame: str, base_frame: str, move_base_wait_s: float) -> None:
        super().__init__("cmd_vel")
        self.frames = (global_frame, odom_frame, base_frame)
        self.move_base_wait_s = move_base_wait_s
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.move_base = SimpleActionClient("move_base", MoveBaseAction)
        self._odom_yaw: float | None = None
        self._pose_sd: float | None = None
        rospy.Subscriber("odom", Odometry, self._on_odom, queue_size=5)
        rospy.Subscriber("amcl_pose", PoseWithCovarianceStamped, self._on_estimate, queue_size=5)

    def _on_odom(self, msg: Odometry) -> None:
        q = msg.pose.pose.orientation
        self._odom_yaw = yaw_from_quaternion(q.x, q.y, q.z, q.w)

    def _on_estimate(self, msg: PoseWithCovarianceStamped) -> None:
        sd = position_sd_from_covariance(msg.pose.covariance)
        if sd is not None:  # an unusable covariance keeps the last sd
            self._pose_sd = sd

    def pose(self):
        """(x, y, yaw) of the base in the global frame (latest_pose), None without tf."""
        return latest_pose(self.tf_buffer, *self.frames)

    def odom_yaw(self) -> float | None:
        return self._odom_yaw

    def pose_sd(self) -> float | None:
        return self._pose_sd

    def navigate(self, goal, timeout_s: float, should_stop) -> tuple[bool, str]:
        """Drive to `goal` (x, y, yaw in the global frame) through /move_base (run_goal)."""
        target = MoveBaseGoal(pose_stamped(self.frames[0], rospy.Time.now(), *goal))
        return run_goal(
            self.move_base, target, timeout_s, should_stop, self.move_base_wait_s, "move_base", self.stop
        )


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
