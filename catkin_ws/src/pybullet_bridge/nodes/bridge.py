#!/usr/bin/env python3
"""The simulator node: runs `pybullet_bridge.simulator.Simulator` in sim time and
publishes what a TurtleBot with a Kinect and an arm would (ARCHITECTURE.md section 4).

The node owns /clock: every physics step advances sim time and is published.
Commands arriving in rospy's threads are queued and applied by the main loop,
so the simulator itself is single-threaded and deterministic for a given seed.
"""

from __future__ import annotations

import json
import queue
import time

import numpy as np
import rospy
import tf2_ros
from cv_bridge import CvBridge
from geometry_msgs.msg import TransformStamped, Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, JointState, LaserScan, PointCloud2, PointField
from std_msgs.msg import String
from trajectory_msgs.msg import JointTrajectory

from erazem_geometry.transforms import matrix_from_pose2d, quaternion_from_matrix, quaternion_from_yaw
from erazem_world.loader import load_world
from erazem_world.world import WorldError
from pybullet_bridge.arm import JOINT_NAMES, LINK_NAMES, link_transforms
from pybullet_bridge.drive import Pose
from pybullet_bridge.kinect import CLOUD_DTYPE, cloud_array, depth_to_scan, scan_angles
from pybullet_bridge.runtime import RealTimePacer, Schedule, parse_start_pose
from pybullet_bridge.simulator import SimConfig, Simulator, static_frames

WARN_PERIOD_S = 2.0  # at most one warning per this many seconds about bad input

CLOUD_FIELDS = [
    PointField(name=name, offset=CLOUD_DTYPE.fields[name][1], datatype=PointField.FLOAT32, count=1)
    for name in ("x", "y", "z", "rgb")
]


def transform_msg(parent: str, child: str, matrix: np.ndarray, stamp: rospy.Time) -> TransformStamped:
    msg = TransformStamped()
    msg.header.stamp = stamp
    msg.header.frame_id = parent
    msg.child_frame_id = child
    t = msg.transform.translation
    t.x, t.y, t.z = (float(v) for v in matrix[:3, 3])
    r = msg.transform.rotation
    r.x, r.y, r.z, r.w = quaternion_from_matrix(matrix)
    return msg


def odometry_msg(frame: str, pose: Pose, linear: float, angular: float, stamp: rospy.Time) -> Odometry:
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


def _diagonal_covariance(values: list[float]) -> list[float]:
    if len(values) != 6:
        raise ValueError(f"covariance diagonal needs 6 values, got {values}")
    return np.diag([float(v) for v in values]).ravel().tolist()


class BridgeNode:
    """Wires the simulator to ROS topics, tf and parameters."""

    def __init__(self):
        world_name = rospy.get_param("~world", "default")
        self.world = load_world(world_name)
        sim_params = dict(rospy.get_param("~sim"))
        kinect = dict(sim_params.get("kinect", {}))
        for key, param in (
            ("width", "~camera_width"),
            ("height", "~camera_height"),
            ("rate_hz", "~camera_rate"),
        ):
            if rospy.has_param(param):
                kinect[key] = type(kinect.get(key, 0.0))(rospy.get_param(param))
        sim_params["kinect"] = kinect
        if rospy.has_param("~mumble_probability"):
            sim_params["hearing"] = {
                **sim_params.get("hearing", {}),
                "mumble_probability": float(rospy.get_param("~mumble_probability")),
            }
        self.config = SimConfig.from_dict(sim_params)
        self.noise = bool(rospy.get_param("~noise", True))
        start = parse_start_pose(rospy.get_param("~start_pose", ""))
        self.sim = Simulator(
            self.world,
            self.config,
            noise=self.noise,
            seed=int(rospy.get_param("~seed")),
            start=start,
            gui=bool(rospy.get_param("~gui", False)),
            render_processes=int(rospy.get_param("~render_processes")),
        )
        rospy.loginfo(
            "pybullet_bridge: world %s (%s), renderer %s, noise %s, %dx%d at %.1f Hz",
            self.world.name,
            self.world.path,
            self.sim.renderer,
            self.noise,
            self.config.kinect.width,
            self.config.kinect.height,
            self.config.kinect.rate_hz,
        )
        self.pacer = RealTimePacer(float(rospy.get_param("~real_time_factor", 0.0)))
        self.clock_schedule = Schedule(float(rospy.get_param("~clock_rate_hz")))
        self.state_schedule = Schedule(float(rospy.get_param("~state_rate_hz")))
        self.truth_schedule = Schedule(float(rospy.get_param("~ground_truth_rate_hz")))
        self.camera_schedule = Schedule(self.config.kinect.rate_hz)
        self.camera_latency = float(rospy.get_param("~camera_latency_s"))
        self.capture_time: float | None = None  # sim time of the frame being rendered, not yet published
        self.cloud_stride = int(rospy.get_param("~cloud_stride"))
        self.depth_offset = float(rospy.get_param("~depth_stamp_offset")) if self.noise else 0.0
        self.answer_delay = float(rospy.get_param("~answer_delay_s"))
        # speech: "text" puts answers on /speech/heard; "audio" only in the `answered` event, which
        # the people_voice node (this package) speaks onto /speech/audio (ARCHITECTURE.md section 6)
        self.speech = str(rospy.get_param("~speech", "text"))
        if self.speech not in ("text", "audio"):
            raise ValueError(f"~speech must be 'text' or 'audio', not {self.speech!r}")
        self.pose_covariance = _diagonal_covariance(rospy.get_param("~odom_pose_covariance"))
        self.twist_covariance = _diagonal_covariance(rospy.get_param("~odom_twist_covariance"))
        self.bridge = CvBridge()
        self.inbox: queue.Queue = queue.Queue()
        self.pending_answers: list[tuple[float, str, str]] = []
        self._make_publishers()
        self._publish_static_frames()
        rospy.Subscriber("/cmd_vel", Twist, lambda m: self.inbox.put(("cmd_vel", m)), queue_size=5)
        rospy.Subscriber(
            "/arm_controller/command", JointTrajectory, lambda m: self.inbox.put(("arm", m)), queue_size=5
        )
        rospy.Subscriber("/greeter/say", String, lambda m: self.inbox.put(("say", m)), queue_size=10)
        rospy.Subscriber(
            "/brain/shown_image", Image, lambda m: self.inbox.put(("shown", m)), queue_size=1, buff_size=2**24
        )

    def _make_publishers(self) -> None:
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self.odom_pub = rospy.Publisher("/odom", Odometry, queue_size=10)
        self.truth_pub = rospy.Publisher("/sim/ground_truth", Odometry, queue_size=10)
        self.joint_pub = rospy.Publisher("/joint_states", JointState, queue_size=10)
        self.rgb_pub = rospy.Publisher("/camera/rgb/image_raw", Image, queue_size=2)
        self.rgb_info_pub = rospy.Publisher("/camera/rgb/camera_info", CameraInfo, queue_size=2)
        self.depth_pub = rospy.Publisher("/camera/depth/image_raw", Image, queue_size=2)
        self.depth_info_pub = rospy.Publisher("/camera/depth/camera_info", CameraInfo, queue_size=2)
        self.cloud_pub = rospy.Publisher("/camera/depth/points", PointCloud2, queue_size=2)
        self.scan_pub = rospy.Publisher("/scan", LaserScan, queue_size=5)
        self.events_pub = rospy.Publisher("/sim/events", String, queue_size=50)
        self.heard_pub = (
            rospy.Publisher("/speech/heard", String, queue_size=10) if self.speech == "text" else None
        )
        self.tf_broadcaster = tf2_ros.TransformBroadcaster()
        self.static_broadcaster = tf2_ros.StaticTransformBroadcaster()

    def _publish_static_frames(self) -> None:
        stamp = rospy.Time.from_sec(self.sim.time)
        self.static_broadcaster.sendTransform(
            [
                transform_msg(parent, child, matrix, stamp)
                for parent, child, matrix in static_frames(self.config)
            ]
        )

    # --- commands ----------------------------------------------------------
    def _handle(self, kind: str, msg) -> None:
        if kind == "cmd_vel":
            values = (msg.linear.x, msg.angular.z)
            if not np.all(np.isfinite(values)):
                raise ValueError(f"/cmd_vel with non-finite values {values}")
            self.sim.command_velocity(*values)
        elif kind == "arm":
            points = [(list(p.positions), p.time_from_start.to_sec()) for p in msg.points]
            self.sim.command_arm(list(msg.joint_names), points)
        elif kind == "say":
            self.publish_event({"event": "heard", "text": msg.data})
            answer = self.sim.say(msg.data)
            if answer is not None:
                self.pending_answers.append((self.sim.time + self.answer_delay, *answer))
        elif kind == "shown":
            self.sim.image_shown()

    def _drain_inbox(self) -> None:
        while True:
            try:
                kind, msg = self.inbox.get_nowait()
            except queue.Empty:
                return
            try:
                self._handle(kind, msg)
            except (ValueError, TypeError) as exc:
                rospy.logwarn_throttle(WARN_PERIOD_S, f"pybullet_bridge: ignored bad {kind} message: {exc}")

    def _deliver_answers(self) -> None:
        due = [a for a in self.pending_answers if a[0] <= self.sim.time]
        self.pending_answers = [a for a in self.pending_answers if a[0] > self.sim.time]
        for _, who, text in due:
            if self.heard_pub is not None:
                self.heard_pub.publish(String(data=text))
            self.publish_event({"event": "answered", "who": who, "text": text})

    def publish_event(self, event: dict) -> None:
        event.setdefault("time", round(self.sim.time, 4))
        self.events_pub.publish(String(data=json.dumps(event)))

    # --- state -------------------------------------------------------------
    def _publish_state(self, stamp: rospy.Time) -> None:
        odom = self.sim.odometry
        msg = odometry_msg("odom", odom.pose, odom.linear, odom.angular, stamp)
        msg.pose.covariance = self.pose_covariance
        msg.twist.covariance = self.twist_covariance
        self.odom_pub.publish(msg)
        transforms = [
            transform_msg(
                "odom", "base_footprint", matrix_from_pose2d(odom.pose.x, odom.pose.y, odom.pose.yaw), stamp
            )
        ]
        parents = ("arm_base_link",) + LINK_NAMES[:-1]
        for parent, child, matrix in zip(
            parents, LINK_NAMES, link_transforms(self.config.arm, self.sim.arm.positions)
        ):
            transforms.append(transform_msg(parent, child, matrix, stamp))
        self.tf_broadcaster.sendTransform(transforms)
        joints = JointState(name=list(JOINT_NAMES))
        joints.header.stamp = stamp
        joints.position = self.sim.arm.positions.tolist()
        joints.velocity = self.sim.arm.velocities.tolist()
        self.joint_pub.publish(joints)

    def _publish_truth(self, stamp: rospy.Time) -> None:
        base = self.sim.base
        self.truth_pub.publish(odometry_msg("map", base.pose, base.linear, base.angular, stamp))

    # --- camera ------------------------------------------------------------
    def _camera_info(self, frame: str, stamp: rospy.Time) -> CameraInfo:
        camera = self.sim.kinect.camera
        info = CameraInfo(width=camera.width, height=camera.height, distortion_model="plumb_bob")
        info.header.stamp, info.header.frame_id = stamp, frame
        info.D = [0.0] * 5
        info.K = camera.K.ravel().tolist()
        info.R = np.eye(3).ravel().tolist()
        info.P = camera.P.ravel().tolist()
        return info

    def _capture_camera(self) -> None:
        """Begin the frame of now; `_publish_camera` sends it `camera_latency` later (it renders meanwhile)."""
        if self.capture_time is not None:  # the latency is longer than the camera's period
            self._publish_camera()
        self.sim.start_render()
        self.capture_time = self.sim.time

    def _publish_camera(self) -> None:
        frame = self.sim.finish_render()
        while self.sim.render_errors:
            rospy.logerr(f"pybullet_bridge: {self.sim.render_errors.pop(0)}")
        capture_time, self.capture_time = self.capture_time, None
        rgb_stamp = rospy.Time.from_sec(capture_time)
        depth_stamp = rospy.Time.from_sec(max(capture_time + self.depth_offset, 0.0))
        rgb_msg = self.bridge.cv2_to_imgmsg(frame.rgb, encoding="rgb8")
        rgb_msg.header.stamp, rgb_msg.header.frame_id = rgb_stamp, "camera_rgb_optical_frame"
        depth_msg = self.bridge.cv2_to_imgmsg(frame.depth, encoding="32FC1")
        depth_msg.header.stamp, depth_msg.header.frame_id = depth_stamp, "camera_depth_optical_frame"
        self.rgb_pub.publish(rgb_msg)
        self.rgb_info_pub.publish(self._camera_info("camera_rgb_optical_frame", rgb_stamp))
        self.depth_pub.publish(depth_msg)
        self.depth_info_pub.publish(self._camera_info("camera_depth_optical_frame", depth_stamp))
        self._publish_scan(frame.depth, depth_stamp)
        if self.cloud_pub.get_num_connections() > 0:
            self._publish_cloud(frame, depth_stamp)

    def _publish_scan(self, depth: np.ndarray, stamp: rospy.Time) -> None:
        camera, scan_config = self.sim.kinect.camera, self.config.scan
        angle_min, angle_max, increment = scan_angles(camera)
        scan = LaserScan(angle_min=angle_min, angle_max=angle_max, angle_increment=increment)
        scan.header.stamp, scan.header.frame_id = stamp, "camera_depth_frame"
        scan.scan_time = 1.0 / self.config.kinect.rate_hz
        scan.range_min, scan.range_max = scan_config.range_min_m, scan_config.range_max_m
        scan.ranges = depth_to_scan(depth, camera, scan_config).tolist()
        self.scan_pub.publish(scan)

    def _publish_cloud(self, frame, stamp: rospy.Time) -> None:
        cloud = cloud_array(frame.depth, frame.rgb, self.sim.kinect.camera, self.cloud_stride)
        msg = PointCloud2(height=1, width=len(cloud), fields=CLOUD_FIELDS, is_bigendian=False)
        msg.header.stamp, msg.header.frame_id = stamp, "camera_depth_optical_frame"
        msg.point_step = CLOUD_DTYPE.itemsize
        msg.row_step = msg.point_step * len(cloud)
        msg.is_dense = True
        msg.data = cloud.tobytes()
        self.cloud_pub.publish(msg)

    # --- loop --------------------------------------------------------------
    def spin(self) -> None:
        self.pacer.start(self.sim.time)
        wall0, sim0 = time.monotonic(), self.sim.time
        while not rospy.is_shutdown():
            self._drain_inbox()
            for event in self.sim.step():
                self.publish_event(event)
            self._deliver_answers()
            stamp = rospy.Time.from_sec(self.sim.time)
            if self.clock_schedule.due(self.sim.time):
                self.clock_pub.publish(Clock(clock=stamp))
            if self.state_schedule.due(self.sim.time):
                self._publish_state(stamp)
            if self.truth_schedule.due(self.sim.time):
                self._publish_truth(stamp)
            if self.camera_schedule.due(self.sim.time):
                self._capture_camera()
            if (
                self.capture_time is not None
                and self.sim.time >= self.capture_time + self.camera_latency - 1e-9
            ):
                self._publish_camera()
            self.pacer.wait(self.sim.time)
        kinect, wall = self.sim.kinect, max(time.monotonic() - wall0, 1e-9)
        rospy.loginfo(
            f"pybullet_bridge: {kinect.renders} renders, {kinect.reused} frames reused (nothing in view moved); "
            f"{self.sim.time - sim0:.1f} sim s in {wall:.1f} wall s, loop waited "
            f"{100 * self.sim.render_wait_s / wall:.0f}% for renders, {100 * self.pacer.slept_s / wall:.0f}% for wall time"
        )
        if self.sim.render_stats():
            rospy.loginfo(f"pybullet_bridge: {self.sim.render_stats()}")
        self.sim.close()


def main() -> None:
    rospy.init_node("pybullet_bridge")
    try:
        node = BridgeNode()
    except KeyError as exc:
        rospy.logfatal(f"pybullet_bridge cannot start: parameter {exc} missing (load config/bridge.yaml)")
        raise SystemExit(1) from exc
    except (WorldError, ValueError, FileNotFoundError) as exc:
        rospy.logfatal(f"pybullet_bridge cannot start: {exc}")
        raise SystemExit(1) from exc
    node.spin()


if __name__ == "__main__":
    main()
