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
from dataclasses import fields

import numpy as np
import rospy
import tf2_ros
from cv_bridge import CvBridge
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image, JointState, LaserScan, PointCloud2
from std_msgs.msg import Bool, String
from trajectory_msgs.msg import JointTrajectory

from erazem_msgs.srv import SimPlaceObject, SimTeleport
from erazem_world.loader import load_world
from erazem_world.world import WorldError
from pybullet_bridge import runtime
from pybullet_bridge.faults import FaultConfig, FrameDropper
from pybullet_bridge.ros_messages import (
    camera_info_msg,
    cloud_msg,
    diagonal_covariance,
    joint_state_msg,
    odometry_msg,
    robot_state_transforms,
    scan_msg,
    transform_msg,
)
from pybullet_bridge.simulator import SimConfig, Simulator, static_frames

WARN_PERIOD_S = 2.0  # at most one warning per this many seconds about bad input
CHANGE_TIMEOUT_S = 10.0  # wall seconds a /sim service call waits for the simulator loop
CAMERA_PARAMS = {"width": "~camera_width", "height": "~camera_height", "rate_hz": "~camera_rate"}


class BridgeNode:
    """Wires the simulator to ROS topics, tf and parameters."""

    def __init__(self):
        world_name = rospy.get_param("~world", "default")
        self.world = load_world(world_name)
        camera = {key: rospy.get_param(name) for key, name in CAMERA_PARAMS.items() if rospy.has_param(name)}
        sim_params = runtime.sim_params_with_overrides(
            rospy.get_param("~sim"), camera, rospy.get_param("~mumble_probability", None)
        )
        faults = FaultConfig(**{f.name: float(rospy.get_param(f"~{f.name}")) for f in fields(FaultConfig)})
        self.config = faults.applied_to(SimConfig.from_dict(sim_params))
        self.frame_dropper = FrameDropper(faults.frame_drop_probability, int(rospy.get_param("~seed")) + 11)
        rospy.loginfo("pybullet_bridge: %s", faults.describe())
        rospy.on_shutdown(lambda: rospy.loginfo("pybullet_bridge: %s", self.frame_dropper.summary()))
        self.noise = bool(rospy.get_param("~noise", True))
        start = runtime.parse_start_pose(rospy.get_param("~start_pose", ""))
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
        self.pacer = runtime.RealTimePacer(float(rospy.get_param("~real_time_factor", 0.0)))
        self.clock_schedule = runtime.Schedule(float(rospy.get_param("~clock_rate_hz")))
        self.state_schedule = runtime.Schedule(float(rospy.get_param("~state_rate_hz")))
        self.truth_schedule = runtime.Schedule(float(rospy.get_param("~ground_truth_rate_hz")))
        self.camera_schedule = runtime.Schedule(self.config.kinect.rate_hz)
        self.camera_latency = float(rospy.get_param("~camera_latency_s"))
        self.capture_time: float | None = None  # sim time of the frame being rendered, not yet published
        self.cloud_stride = int(rospy.get_param("~cloud_stride"))
        self.depth_offset = float(rospy.get_param("~depth_stamp_offset")) if self.noise else 0.0
        self.answers = runtime.DelayedAnswers(float(rospy.get_param("~answer_delay_s")))
        # speech: "text" puts answers on /speech/heard; "audio" only in the `answered` event, which
        # the people_voice node (this package) speaks onto /speech/audio (ARCHITECTURE.md section 6)
        self.speech = str(rospy.get_param("~speech", "text"))
        if self.speech not in ("text", "audio"):
            raise ValueError(f"~speech must be 'text' or 'audio', not {self.speech!r}")
        self.pose_covariance = diagonal_covariance(rospy.get_param("~odom_pose_covariance"))
        self.twist_covariance = diagonal_covariance(rospy.get_param("~odom_twist_covariance"))
        self.bridge = CvBridge()
        self.inbox: queue.Queue = queue.Queue()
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
        # faults on request (tests and benchmarks only; no robot node calls /sim/*)
        rospy.Service(
            "/sim/teleport_robot",
            SimTeleport,
            lambda req: self._change_world(
                "/sim/teleport_robot", "teleported", self.sim.teleport_robot, req.x, req.y, req.yaw
            ),
        )
        rospy.Service(
            "/sim/place_object",
            SimPlaceObject,
            lambda req: self._change_world(
                "/sim/place_object", "object_placed", self.sim.place_object, req.object, req.x, req.y
            ),
        )

    def _change_world(self, service: str, event: str, change, *args) -> tuple[bool, str]:
        """Run a world change in the main loop (the simulator is single-threaded); (success, message)."""
        reply: queue.Queue = queue.Queue()
        self.inbox.put(("change", (service, event, change, args, reply)))
        try:
            return reply.get(timeout=CHANGE_TIMEOUT_S)
        except queue.Empty:
            return False, f"the simulator loop did not take the change within {CHANGE_TIMEOUT_S:.0f} s"

    def _make_publishers(self) -> None:
        self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        self.odom_pub = rospy.Publisher("/odom", Odometry, queue_size=10)
        self.truth_pub = rospy.Publisher("/sim/ground_truth", Odometry, queue_size=10)
        self.joint_pub = rospy.Publisher("/joint_states", JointState, queue_size=10)
        self.hook_pub = rospy.Publisher("/arm/hook_loaded", Bool, queue_size=10)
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
                self.answers.add(self.sim.time, *answer)
        elif kind == "shown":
            self.sim.image_shown()
        elif kind == "change":
            service, event, change, args, reply = msg
            try:
                text = change(*args)
            except ValueError as exc:
                rospy.logwarn(f"pybullet_bridge: refused {service}: {exc}")
                reply.put((False, str(exc)))
                return
            rospy.loginfo(f"pybullet_bridge: {text}")
            self.publish_event({"event": event, "text": text})
            reply.put((True, text))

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
        for who, text in self.answers.due(self.sim.time):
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
        arm = self.sim.arm
        self.tf_broadcaster.sendTransform(
            robot_state_transforms(odom.pose, self.config.arm, arm.positions, stamp)
        )
        self.joint_pub.publish(joint_state_msg(arm.positions, arm.velocities, stamp))
        self.hook_pub.publish(Bool(data=self.sim.hook_loaded))

    def _publish_truth(self, stamp: rospy.Time) -> None:
        base = self.sim.base
        self.truth_pub.publish(odometry_msg("map", base.pose, base.linear, base.angular, stamp))

    # --- camera ------------------------------------------------------------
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
        if self.frame_dropper.drop():
            return
        rgb_stamp = rospy.Time.from_sec(capture_time)
        depth_stamp = rospy.Time.from_sec(max(capture_time + self.depth_offset, 0.0))
        rgb_msg = self.bridge.cv2_to_imgmsg(frame.rgb, encoding="rgb8")
        rgb_msg.header.stamp, rgb_msg.header.frame_id = rgb_stamp, "camera_rgb_optical_frame"
        depth_msg = self.bridge.cv2_to_imgmsg(frame.depth, encoding="32FC1")
        depth_msg.header.stamp, depth_msg.header.frame_id = depth_stamp, "camera_depth_optical_frame"
        self.rgb_pub.publish(rgb_msg)
        camera = self.sim.kinect.camera
        self.rgb_info_pub.publish(camera_info_msg(camera, "camera_rgb_optical_frame", rgb_stamp))
        self.depth_pub.publish(depth_msg)
        self.depth_info_pub.publish(camera_info_msg(camera, "camera_depth_optical_frame", depth_stamp))
        self.scan_pub.publish(
            scan_msg(frame.depth, camera, self.config.scan, self.config.kinect.rate_hz, depth_stamp)
        )
        if self.cloud_pub.get_num_connections() > 0:
            self.cloud_pub.publish(cloud_msg(frame.depth, frame.rgb, camera, self.cloud_stride, depth_stamp))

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
        summary = runtime.loop_summary(
            self.sim.kinect.renders,
            self.sim.kinect.reused,
            self.sim.time - sim0,
            time.monotonic() - wall0,
            self.sim.render_wait_s,
            self.pacer.slept_s,
        )
        rospy.loginfo(f"pybullet_bridge: {summary}")
        stats = self.sim.render_stats()
        if stats:
            rospy.loginfo(f"pybullet_bridge: {stats}")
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
