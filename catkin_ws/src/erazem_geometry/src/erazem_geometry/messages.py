"""geometry_msgs conversions for planar poses (message types only, no rospy).

Every node that sends a pose on the floor plane (detectors, robustifiers,
localiser, planner, simulator) builds it here, so the quaternion convention
lives in one place.
"""

from __future__ import annotations

from geometry_msgs.msg import Point, Pose, Quaternion

from erazem_geometry.transforms import quaternion_from_yaw, yaw_from_quaternion


def pose_from_xyz_yaw(x: float, y: float, z: float, yaw: float) -> Pose:
    """A Pose at (x, y, z) turned `yaw` about z."""
    return Pose(Point(float(x), float(y), float(z)), Quaternion(*quaternion_from_yaw(float(yaw))))


def pose2d_from_pose(pose: Pose) -> tuple[float, float, float]:
    """(x, y, yaw) of a Pose, projected onto the floor plane."""
    q = pose.orientation
    return pose.position.x, pose.position.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)
