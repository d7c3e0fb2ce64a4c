"""geometry_msgs conversions for planar poses (message types only, no rospy).

Every node that sends a pose on the floor plane (detectors, robustifiers,
localiser, planner, simulator) builds it here, so the quaternion convention
lives in one place.
"""

from __future__ import annotations

import math

from geometry_msgs.msg import Point, Pose, Quaternion

from erazem_geometry.transforms import quaternion_from_yaw, yaw_from_quaternion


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
