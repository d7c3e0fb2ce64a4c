#!/usr/bin/env python3
"""Robustifier node: raw detections of one object type in, trusted objects out.

Subscribes to ~input_topic (erazem_msgs/ObjectDetection, poses in map) and the
static map and hands both to robustifier.trusted.TrustedObjects, which groups
the detections (robustifier.clustering; each carries the base's turn rate, from
tf) and re-checks each approach pose against the map. The node publishes what comes back: every update of a true
positive on ~output_topic with its stable id, objects seen but not yet trusted
on ~candidate_topic on the re-send timer, markers on ~marker_topic; ~forget
drops an object. Parameters: robustifier.settings.RobustifierConfig, every one
given by config/robustifier_<type>s.yaml.
"""

from __future__ import annotations

import threading

import rospy
import tf2_ros
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from visualization_msgs.msg import MarkerArray

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.messages import pose2d_from_pose
from erazem_msgs.msg import ObjectDetection
from erazem_msgs.srv import ForgetObject
from erazem_ros.detections import detection_msg
from erazem_ros.node import base_turn_rate, private_params, save_private_param
from erazem_ros.params import load_config
from robustifier.clustering import Detection, session_id_prefix
from robustifier.settings import RobustifierConfig
from robustifier.trusted import Outbox, Outgoing, TrustedObjects

WARN_PERIOD_S = 5.0  # throttle period of repeated warnings


class RobustifierNode:
    """Wires topics and parameters to TrustedObjects."""

    def __init__(self) -> None:
        params = private_params("robustifier", RobustifierConfig, extra=("starts",))
        config = self.config = load_config(RobustifierConfig, params)
        run_id = str(rospy.get_param("/run_id", ""))
        prefix, starts = session_id_prefix(config.type, params.get("starts"), run_id)
        save_private_param("robustifier", "starts", starts)  # a respawned self numbers its ids apart
        self.objects = TrustedObjects(config, prefix)
        self.lock = threading.Lock()
        self.tf_buffer = tf2_ros.Buffer()
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.pub = rospy.Publisher(config.output_topic, ObjectDetection, queue_size=50)
        self.candidate_pub = (
            rospy.Publisher(config.candidate_topic, ObjectDetection, queue_size=50)
            if config.candidate_topic
            else None
        )
        self.marker_pub = rospy.Publisher(config.marker_topic, MarkerArray, queue_size=5, latch=True)
        rospy.Subscriber(config.map_topic, OccupancyGridMsg, self.on_map, queue_size=1)
        rospy.Subscriber(config.input_topic, ObjectDetection, self.on_detection, queue_size=100)
        rospy.Service("~forget", ForgetObject, self.on_forget)
        if config.republish_period > 0.0:
            rospy.Timer(rospy.Duration(config.republish_period), self.on_timer)

    # ---- callbacks ---------------------------------------------------------
    def on_map(self, msg: OccupancyGridMsg) -> None:
        try:
            grid = OccupancyGrid.from_msg(msg)
        except (ValueError, AttributeError) as exc:
            rospy.logwarn_throttle(WARN_PERIOD_S, f"robustifier[{self.config.type}]: bad map ignored: {exc}")
            return
        with self.lock:
            self.publish(self.objects.set_map(grid))

    def on_detection(self, msg: ObjectDetection) -> None:
        try:
            detection = self.to_detection(msg)
        except ValueError as exc:
            rospy.logwarn_throttle(
                WARN_PERIOD_S, f"robustifier[{self.config.type}]: detection {msg.id!r} dropped: {exc}"
            )
            return
        try:
            with self.lock:
                self.publish(self.objects.add(detection))
        except Exception as exc:  # one bad message must not kill the node
            rospy.logwarn_throttle(WARN_PERIOD_S, f"robustifier[{self.config.type}]: update failed: {exc!r}")

    def on_forget(self, request) -> tuple[bool, str]:
        """~forget: the brain found the object gone (or its estimate cramped); drop it, trust only fresh detections."""
        with self.lock:
            out = self.objects.forget(request.id)
            self.publish(out)
        return out.reply

    def on_timer(self, _event) -> None:
        """Re-send every true positive, for subscribers that joined late; send the candidates."""
        with self.lock:
            self.publish(self.objects.resend())

    # ---- publishing and conversions -----------------------------------------
    def publish(self, out: Outbox) -> None:
        """Log and publish what TrustedObjects asks for."""
        for text in out.info:
            rospy.loginfo(text)
        for text in out.warnings:
            rospy.logwarn(text)
        for text in out.throttled:
            rospy.logwarn_throttle(WARN_PERIOD_S, text)
        for item in out.objects:
            self.pub.publish(self.to_message(item))
        if self.candidate_pub is not None:
            for item in out.candidates:
                self.candidate_pub.publish(self.to_message(item))
        if out.markers is not None:
            now = rospy.Time.now()
            for marker in out.markers.markers:
                marker.header.stamp = now
            self.marker_pub.publish(out.markers)

    def to_detection(self, msg: ObjectDetection) -> Detection:
        if msg.type and msg.type != self.config.type:
            raise ValueError(f"type {msg.type!r} on the {self.config.type} topic")
        frame = msg.header.frame_id.lstrip("/")
        if frame != self.config.frame_id:
            raise ValueError(f"frame {msg.header.frame_id!r}, expected {self.config.frame_id!r}")
        p = msg.object_pose.position
        turn_rate = base_turn_rate(
            self.tf_buffer, self.config.odom_frame, self.config.base_frame, msg.header.stamp
        )
        return Detection(
            position=(p.x, p.y, p.z),
            approach=pose2d_from_pose(msg.approaching_point_pose),
            color=msg.color,
            face_label=msg.face_label,
            stamp=msg.header.stamp.to_sec(),
            image=msg.image if msg.image.data else None,
            turn_rate=0.0 if turn_rate is None else turn_rate,  # unknown: weighs as standing
        )

    def to_message(self, item: Outgoing) -> ObjectDetection:
        """An object's estimate as an ObjectDetection (map frame), stamped with its newest detection."""
        obj = item.obj
        return detection_msg(
            rospy.Time.from_sec(obj.members[-1].stamp),
            self.config.frame_id,
            item.object_id,
            self.config.type,
            obj.position,
            obj.side_angle,
            item.approach,
            colour=obj.color,
            face_label=obj.face_label,
            image=obj.latest_image,
            detection_count=obj.inlier_count,
        )


def main() -> None:
    rospy.init_node("robustifier")
    RobustifierNode()
    rospy.spin()


if __name__ == "__main__":
    main()
