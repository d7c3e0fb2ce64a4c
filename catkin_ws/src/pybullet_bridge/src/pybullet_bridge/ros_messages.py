"""ROS messages of what the simulator measures: tf, odometry, joint states, camera info, scan, cloud.

Message construction only (no rospy, no topics): nodes/bridge.py passes the
stamps and publishes what these return, and tests can build them directly.
"""

from __future__ import annotations

import genpy
import numpy as np
from cv_bridge import CvBridge
from geometry_msgs.msg import TransformStamped, Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, JointState, LaserScan, PointCloud2, PointField
from std_msgs.msg import Bool, String
from trajectory_msgs.msg import JointTrajectory

from erazem_geometry.camera import PinholeCamera
from erazem_geometry.messages import transform_msg
from erazem_geometry.transforms import matrix_from_pose2d, quaternion_from_yaw
from pybullet_bridge.arm import JOINT_NAMES, LINK_NAMES, ArmConfig, link_transforms
from pybullet_bridge.drive import Pose
from pybullet_bridge.kinect import CLOUD_DTYPE, ScanConfig, cloud_array, depth_to_scan, scan_angles

PUBLISHED = {  # what the bridge publishes, by key: (topic, type, queue size)
    "clock": ("/clock", Clock, 10),
    "odom": ("/odom", Odometry, 10),
    "truth": ("/sim/ground_truth", Odometry, 10),
    "joints": ("/joint_states", JointState, 10),
    "hook": ("/arm/hook_loaded", Bool, 10),
    "rgb": ("/camera/rgb/image_raw", Image, 2),
    "rgb_info": ("/camera/rgb/camera_info", CameraInfo, 2),
    "depth": ("/camera/depth/image_raw", Image, 2),
    "depth_info": ("/camera/depth/camera_info", CameraInfo, 2),
    "cloud": ("/camera/depth/points", PointCloud2, 2),
    "scan": ("/scan", LaserScan, 5),
    "events": ("/sim/events", String, 50),
}
SUBSCRIBED = (  # what the bridge takes in, queued by kind for its loop: (topic, kind, type, queue size)
    ("/cmd_vel", "cmd_vel", Twist, 5),
    ("/arm_controller/command", "arm", JointTrajectory, 5),
    ("/greeter/say", "say", String, 10),
    ("/brain/shown_image", "shown", Image, 1),
)
RGB_FRAME, DEPTH_FRAME = "camera_rgb_optical_frame", "camera_depth_optical_frame"
_BRIDGE = CvBridge()

CLOUD_FIELDS = [
    PointField(name=name, offset=CLOUD_DTYPE.fields[name][1], datatype=PointField.FLOAT32, count=1)
    for name in ("x", "y", "z", "rgb")
]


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


def image_msg(image: np.ndarray, encoding: str, frame: str, stamp):
    """A sensor_msgs/Image of `image` ("rgb8" or "32FC1") in `frame`."""
    msg = _BRIDGE.cv2_to_imgmsg(image, encoding=encoding)
    msg.header.stamp, msg.header.frame_id = stamp, frame
    return msg


def camera_msgs(
    frame,
    camera: PinholeCamera,
    kinect_rate_hz: float,
    scan: ScanConfig,
    capture_time: float,
    depth_offset_s: float,
    cloud_stride: int | None,
) -> dict:
    """What one Kinect frame captured at `capture_time` (sim s) publishes, by publisher key, in
    publishing order: the rgb and depth images with their camera info (the depth ones stamped
    `depth_offset_s` later, never before 0), the laser scan from the depth image, and the point
    cloud when `cloud_stride` is given (someone listens)."""
    rgb_stamp = genpy.Time.from_sec(capture_time)
    depth_stamp = genpy.Time.from_sec(max(capture_time + depth_offset_s, 0.0))
    msgs = {
        "rgb": image_msg(frame.rgb, "rgb8", RGB_FRAME, rgb_stamp),
        "rgb_info": camera_info_msg(camera, RGB_FRAME, rgb_stamp),
        "depth": image_msg(frame.depth, "32FC1", DEPTH_FRAME, depth_stamp),
        "depth_info": camera_info_msg(camera, DEPTH_FRAME, depth_stamp),
        "scan": scan_msg(frame.depth, camera, scan, kinect_rate_hz, depth_stamp),
    }
    if cloud_stride is not None:
        msgs["cloud"] = cloud_msg(frame.depth, frame.rgb, camera, cloud_stride, depth_stamp)
    return msgs


def state_msgs(odometry, arm, arm_config: ArmConfig, hook_loaded: bool, covariances, stamp) -> dict:
    """The robot's state at `stamp`, by publisher key (odom, joints, hook) plus "tf": the
    transforms of the base and the arm. `covariances`: the odometry's (pose, twist) covariance."""
    odom = odometry_msg("odom", odometry.pose, odometry.linear, odometry.angular, stamp)
    odom.pose.covariance, odom.twist.covariance = covariances
    return {
        "odom": odom,
        "tf": robot_state_transforms(odometry.pose, arm_config, arm.positions, stamp),
        "joints": joint_state_msg(arm.positions, arm.velocities, stamp),
        "hook": Bool(data=hook_loaded),
    }


def static_transforms(frames, stamp) -> list[TransformStamped]:
    """The fixed frames (parent, child, 4 x 4 matrix) as tf messages stamped `stamp`."""
    return [transform_msg(parent, child, matrix, stamp) for parent, child, matrix in frames]
