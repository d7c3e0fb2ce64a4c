"""geometry_msgs conversions for planar poses (message types only, no rospy).

Every node that sends a pose on the floor plane (detectors, robustifiers,
localiser, planner, simulator) builds it here, so the quaternion convention
lives in one place.
"""

from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import Point, Pose, PoseArray, PoseWithCovarianceStamped, Quaternion, TransformStamped

from erazem_geometry.transforms import quaternion_from_matrix, quaternion_from_yaw, yaw_from_quaternion

PLANAR_COVARIANCE_INDEX = (0, 1, 5)
"""x, y and yaw rows and columns of a ROS pose's row-major 6 x 6 covariance."""


def pose_from_xyz_yaw(x: float, y: float, z: float, yaw: float) -> Pose:
    """A Pose at (x, y, z) turned `yaw` about z."""
    return Pose(Point(float(x), float(y), float(z)), Quaternion(*quaternion_from_yaw(float(yaw))))


def pose2d_from_pose(pose: Pose) -> tuple[float, float, float]:
    """(x, y, yaw) of a Pose, projected onto the floor plane."""
    q = pose.orientation
    return pose.position.x, pose.position.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)


def position_sd_from_covariance(covariance) -> float | None:
    """The larger of the x and y standard deviations (m) of a PoseWithCovariance's row-major 6 x 6
    covariance; None when it is not a usable variance (NaN, negative, too short)."""
    if len(covariance) < 8:
        return None
    xx, yy = float(covariance[0]), float(covariance[7])
    if not (math.isfinite(xx) and math.isfinite(yy)) or min(xx, yy) < 0.0:
        return None
    return math.sqrt(max(xx, yy))


def planar_covariance(flat) -> np.ndarray:
    """The 3 x 3 (x, y, yaw) block of a ROS pose's 6 x 6 covariance (36 numbers, row-major)."""
    full = np.asarray(flat, dtype=float).reshape(6, 6)
    return full[np.ix_(PLANAR_COVARIANCE_INDEX, PLANAR_COVARIANCE_INDEX)]


def ros_pose_covariance(cov: np.ndarray) -> list[float]:
    """A ROS pose's 6 x 6 covariance (row-major list) holding a 3 x 3 (x, y, yaw) one, zero elsewhere."""
    full = np.zeros((6, 6))
    full[np.ix_(PLANAR_COVARIANCE_INDEX, PLANAR_COVARIANCE_INDEX)] = cov
    return full.ravel().tolist()


def planar_pose_with_covariance(frame: str, stamp, pose, cov: np.ndarray) -> PoseWithCovarianceStamped:
    """An (x, y, yaw) estimate with its 3 x 3 covariance, as amcl publishes /amcl_pose."""
    msg = PoseWithCovarianceStamped()
    msg.header.stamp, msg.header.frame_id = stamp, frame
    msg.pose.pose = pose_from_xyz_yaw(pose[0], pose[1], 0.0, pose[2])
    msg.pose.covariance = ros_pose_covariance(cov)
    return msg


def planar_pose_array(frame: str, stamp, poses) -> PoseArray:
    """(x, y, yaw) poses (a particle cloud) as a PoseArray."""
    msg = PoseArray()
    msg.header.stamp, msg.header.frame_id = stamp, frame
    msg.poses = [pose_from_xyz_yaw(x, y, 0.0, yaw) for x, y, yaw in poses]
    return msg


def transform_msg(parent: str, child: str, matrix: np.ndarray, stamp) -> TransformStamped:
    """`parent` -> `child` as the 4 x 4 `matrix`."""
    msg = TransformStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = parent
    msg.child_frame_id = child
    t = msg.transform.translation
    t.x, t.y, t.z = (float(v) for v in matrix[:3, 3])
    r = msg.transform.rotation
    r.x, r.y, r.z, r.w = quaternion_from_matrix(matrix)
    return msg
