#!/usr/bin/env python3
"""The simulator node: runs `pybullet_bridge.simulator.Simulator` in sim time and
publishes what a TurtleBot with a Kinect and an arm would.

The node owns /clock: every physics step advances sim time and is published.
Commands arriving in rospy's threads are queued (pybullet_bridge.inbox) and applied
by the main loop, so the simulator itself is single-threaded and deterministic for a
given seed. Parameters: pybullet_bridge.node_config.BridgeConfig (config/bridge.yaml).
"""

from __future__ import annotations

import functools
import json
import time

import rospy
import tf2_ros
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from erazem_msgs.srv import SimPlaceObject, SimTeleport
from erazem_ros.params import load_config
from erazem_world.loader import load_world
from erazem_world.world import WorldError
from pybullet_bridge import runtime
from pybullet_bridge.faults import FrameDropper
from pybullet_bridge.inbox import WORLD_CHANGES, Inbox, apply_command
from pybullet_bridge.node_config import BridgeConfig, start_line
from pybullet_bridge.ros_messages import (
    PUBLISHED,
    SUBSCRIBED,
    camera_msgs,
    odometry_msg,
    state_msgs,
    static_transforms,
)
from pybullet_bridge.simulator import SimConfig, static_frames

WARN_PERIOD_S = 2.0  # at most one warning per this many seconds about bad input
CHANGE_TIMEOUT_S = 10.0  # wall seconds a /sim service call waits for the simulator loop


class BridgeNode:
    """Wires the simulator to ROS topics, tf and parameters."""

    def __init__(self):
        params = load_config(BridgeConfig, rospy.get_param("~", {}))
        self.params, self.world = params, load_world(params.world)
        faults = params.faults()
        self.config = faults.applied_to(SimConfig.from_dict(params.sim_params()))
        self.frame_dropper = FrameDropper(faults.frame_drop_probability, params.seed + 11)
        rospy.loginfo("pybullet_bridge: %s", faults.describe())
        rospy.on_shutdown(lambda: rospy.loginfo("pybullet_bridge: %s", self.frame_dropper.summary()))
        self.sim = params.simulator(self.world, self.config)
        rospy.loginfo("pybullet_bridge: %s", start_line(self.sim, params.noise))
        self.pacer = runtime.RealTimePacer(params.real_time_factor)
        schedules = params.schedules(self.config.kinect.rate_hz)
        self.clock_schedule, self.state_schedule, self.truth_schedule, self.camera_schedule = schedules
        self.camera = runtime.CameraPipeline(self.sim, params.camera_latency_s, self.frame_dropper)
        self.answers = runtime.DelayedAnswers(params.answer_delay_s)
        self.covariances = params.odometry_covariances()
        self.inbox = Inbox(CHANGE_TIMEOUT_S)
        self.pubs = {
            key: rospy.Publisher(topic, cls, queue_size=n) for key, (topic, cls, n) in PUBLISHED.items()
        }
        text = params.speech == "text"
        self.heard_pub = rospy.Publisher("/speech/heard", String, queue_size=10) if text else None
        self.tf_broadcaster = tf2_ros.TransformBroadcaster()
        self.static_broadcaster = tf2_ros.StaticTransformBroadcaster()
        stamp = rospy.Time.from_sec(self.sim.time)
        self.static_broadcaster.sendTransform(static_transforms(static_frames(self.config), stamp))
        for topic, kind, msg_type, size in SUBSCRIBED:
            put = functools.partial(self.inbox.put, kind)
            rospy.Subscriber(topic, msg_type, put, queue_size=size, buff_size=2**24)
        # faults on request (tests and benchmarks only; no robot node calls /sim/*)
        for (service, event, method, fields), srv in zip(WORLD_CHANGES, (SimTeleport, SimPlaceObject)):
            change = getattr(self.sim, method)
            rospy.Service(service, srv, self.inbox.service_handler(service, event, change, fields))

    # --- commands ----------------------------------------------------------
    def _handle(self, kind: str, msg) -> None:
        logged = apply_command(self.sim, self.answers, kind, msg, self.publish_event)
        if logged is not None:
            (rospy.loginfo if logged[0] else rospy.logwarn)(f"pybullet_bridge: {logged[1]}")

    def _on_bad_message(self, kind: str, error: Exception) -> None:
        rospy.logwarn_throttle(WARN_PERIOD_S, f"pybullet_bridge: ignored bad {kind} message: {error}")

    def _deliver_answers(self) -> None:
        for who, text in self.answers.due(self.sim.time):
            if self.heard_pub is not None:
                self.heard_pub.publish(String(data=text))
            self.publish_event({"event": "answered", "who": who, "text": text})

    def publish_event(self, event: dict) -> None:
        event.setdefault("time", round(self.sim.time, 4))
        self.pubs["events"].publish(String(data=json.dumps(event)))

    # --- state -------------------------------------------------------------
    def _publish_state(self, stamp: rospy.Time) -> None:
        sim = self.sim
        state = state_msgs(sim.odometry, sim.arm, self.config.arm, sim.hook_loaded, self.covariances, stamp)
        self.tf_broadcaster.sendTransform(state.pop("tf"))
        for key in ("odom", "joints", "hook"):
            self.pubs[key].publish(state[key])

    # --- camera ------------------------------------------------------------
    def _publish_camera(self, frame, capture_time: float) -> None:
        stride = self.params.cloud_stride if self.pubs["cloud"].get_num_connections() > 0 else None
        offset, rate = self.params.effective_depth_offset(), self.config.kinect.rate_hz
        camera = self.sim.kinect.camera
        for key, msg in camera_msgs(
            frame, camera, rate, self.config.scan, capture_time, offset, stride
        ).items():
            self.pubs[key].publish(msg)

    def _log_render_error(self, error: str) -> None:
        rospy.logerr(f"pybullet_bridge: {error}")

    # --- loop --------------------------------------------------------------
    def spin(self) -> None:
        self.pacer.start(self.sim.time)
        wall0, sim0 = time.monotonic(), self.sim.time
        while not rospy.is_shutdown():
            self.inbox.drain(self._handle, self._on_bad_message)
            for event in self.sim.step():
                self.publish_event(event)
            self._deliver_answers()
            now = self.sim.time
            stamp = rospy.Time.from_sec(now)
            if self.clock_schedule.due(now):
                self.pubs["clock"].publish(Clock(clock=stamp))
            if self.state_schedule.due(now):
                self._publish_state(stamp)
            if self.truth_schedule.due(now):
                base = self.sim.base
                self.pubs["truth"].publish(odometry_msg("map", base.pose, base.linear, base.angular, stamp))
            capture = self.camera_schedule.due(now)
            self.camera.step(now, capture, self._publish_camera, self._log_render_error)
            self.pacer.wait(now)
        for line in runtime.closing_lines(self.sim, sim0, time.monotonic() - wall0, self.pacer.slept_s):
            rospy.loginfo(f"pybullet_bridge: {line}")
        self.sim.close()


def main() -> None:
    rospy.init_node("pybullet_bridge")
    try:
        node = BridgeNode()
    except (WorldError, ValueError, FileNotFoundError) as exc:
        rospy.logfatal(f"pybullet_bridge cannot start: {exc} (config/bridge.yaml documents the parameters)")
        raise SystemExit(1) from exc
    node.spin()


if __name__ == "__main__":
    main()
