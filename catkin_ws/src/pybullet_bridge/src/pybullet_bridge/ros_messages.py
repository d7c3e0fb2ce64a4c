"""ROS messages of what the simulator measures: tf, odometry, joint states, camera info, scan, cloud.

Message construction only (no rospy, no topics): nodes/bridge.py passes the
stamps and publishes what these return, and tests can build them directly.
"""

from __future__ import annotations

import numpy as np
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, JointState, LaserScan, PointCloud2, PointField

from erazem_geometry.camera import PinholeCamera
from erazem_geometry.transforms import matrix_from_pose2d, quaternion_from_matrix, quaternion_from_yaw
from pybullet_bridge.arm import JOINT_NAMES, LINK_NAMES, ArmConfig, link_transforms
from pybullet_bridge.drive import Pose
from pybullet_bridge.kinect import CLOUD_DTYPE, ScanConfig, cloud_array, depth_to_scan, scan_angles

CLOUD_FIELDS = [
    PointField(name=name, offset=CLOUD_DTYPE.fields[name][1], datatype=PointField.FLOAT32, count=1)
    for name in ("x", "y", "z", "rgb")
]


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


def odometry_msg(frame: str, pose: Pose, linear: float, angular: float, stamp) -> Odometry:
    """The base's pose in `frame` and its velocity (base_footprint is the child frame)."""
    msg = Odometry()
    msg.header.stamp = stamp
    msg.header.frame_id = frame
    msg.child_frame_id = "base_footprint"
    msg.pose.pose.position.x, msg.pose.pose.position.y = pose.x, pose.y
    q = msg.pose.pose.orientation
    q.x, q.y, q.z, q.w = quaternion_from_yaw(pose.yaw)
    msg.twist.twist.linear.x = linear
    msg.twist.twist.angular.z = angular
    return msg


def diagonal_covariance(values: list[float]) -> list[float]:
    """A 6 x 6 row-major covariance with `values` (x, y, z, roll, pitch, yaw) on its diagonal."""
    if len(values) != 6:
        raise ValueError(f"covariance diagonal needs 6 values, got {values}")
    return np.diag([float(v) for v in values]).ravel().tolist()


def robot_state_transforms(odom_pose: Pose, arm: ArmConfig, joint_positions: np.ndarray, stamp) -> list:
    """odom -> base_footprint and each arm link from its parent, at the joints' positions."""
    transforms = [
        transform_msg(
            "odom", "base_footprint", matrix_from_pose2d(odom_pose.x, odom_pose.y, odom_pose.yaw), stamp
        )
    ]
    parents = ("arm_base_link",) + LINK_NAMES[:-1]
    for parent, child, matrix in zip(parents, LINK_NAMES, link_transforms(arm, joint_positions)):
        transforms.append(transform_msg(parent, child, matrix, stamp))
    return transforms


def joint_state_msg(positions: np.ndarray, velocities: np.ndarray, stamp) -> JointState:
    msg = JointState(name=list(JOINT_NAMES))
    msg.header.stamp = stamp
    msg.position = positions.tolist()
    msg.velocity = velocities.tolist()
    return msg


def camera_info_msg(camera: PinholeCamera, frame: str, stamp) -> CameraInfo:
    """Intrinsics of the undistorted pinhole `camera`."""
    info = CameraInfo(width=camera.width, height=camera.height, distortion_model="plumb_bob")
    info.header.stamp, info.header.frame_id = stamp, frame
    info.D = [0.0] * 5
    info.K = camera.K.ravel().tolist()
    info.R = np.eye(3).ravel().tolist()
    info.P = camera.P.ravel().tolist()
    return info


def scan_msg(
    depth: np.ndarray, camera: PinholeCamera, config: ScanConfig, rate_hz: float, stamp
) -> LaserScan:
    """/scan from the depth image's middle rows (`kinect.depth_to_scan`), in camera_depth_frame."""
    angle_min, angle_max, increment = scan_angles(camera)
    scan = LaserScan(angle_min=angle_min, angle_max=angle_max, angle_increment=increment)
    scan.header.stamp, scan.header.frame_id = stamp, "camera_depth_frame"
    scan.scan_time = 1.0 / rate_hz
    scan.range_min, scan.range_max = config.range_min_m, config.range_max_m
    scan.ranges = depth_to_scan(depth, camera, config).tolist()
    return scan


def cloud_msg(depth: np.ndarray, rgb: np.ndarray, camera: PinholeCamera, stride: int, stamp) -> PointCloud2:
    """The NaN-free xyz + rgb cloud of every `stride`-th pixel, in camera_depth_optical_frame."""
    cloud = cloud_array(depth, rgb, camera, stride)
    msg = PointCloud2(height=1, width=len(cloud), fields=CLOUD_FIELDS, is_bigendian=False)
    msg.header.stamp, msg.header.frame_id = stamp, "camera_depth_optical_frame"
    msg.point_step = CLOUD_DTYPE.itemsize
    msg.row_step = msg.point_step * len(cloud)
    msg.is_dense = True
    msg.data = cloud.tobytes()
    return msg
