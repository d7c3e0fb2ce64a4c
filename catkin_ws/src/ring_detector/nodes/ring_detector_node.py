#!/usr/bin/env python3
"""ROS node: rings in synchronised RGB-D frames, published on /ring_detections_raw.

Converts messages, looks up the camera pose in `map` with tf2, calls
ring_detector.detector, labels the colour with erazem_colour and places the
approach point on the ring's side of its wall (ring_detector.approach, built on
erazem_geometry.walls). Every parameter comes from
config/ring_detector.yaml.
"""

from __future__ import annotations

import itertools

import message_filters
import numpy as np
import rospy
import tf2_ros
from cv_bridge import CvBridge
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from sensor_msgs.msg import CameraInfo, Image

from erazem_colour.classifier import DEFAULT_MODEL_PATH, ColourClassifier
from erazem_geometry.camera import PinholeCamera
from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.images import depth_from_msg, rgb_from_msg
from erazem_geometry.transforms import matrix_from_transform_msg
from erazem_geometry.views import ViewChangeGate, ViewGateConfig
from erazem_msgs.msg import ObjectDetection
from erazem_ros.detections import crop_msg, detection_msg
from erazem_ros.node import private_params
from erazem_ros.params import load_config
from ring_detector.approach import facing_yaw, ring_approach
from ring_detector.detector import RingParams, detect_rings
from ring_detector.node_config import RingNodeConfig


class RingDetectorNode:
    """Wires topics, tf and the map to the ring detection algorithm."""

    def __init__(self) -> None:
        params = private_params("ring_detector", RingNodeConfig, extra=("detector", "view_gate"))
        self.config = cfg = load_config(RingNodeConfig, params)
        self.params = RingParams.from_dict(params.get("detector", {}))
        self.map_frame, self.warn_period = cfg.map_frame, cfg.warn_throttle_s
        self.tf_timeout = rospy.Duration(cfg.tf_timeout_s)
        self.colour_skew = rospy.Duration(cfg.colour_skew_s)
        self.unregistered = 0  # colours not known: the camera moved too much to find the tube in RGB
        self.registered = 0  # colours read off the depth pixels, where RGB showed the tube
        model_path = cfg.colour_model or str(DEFAULT_MODEL_PATH)
        self.classifier = ColourClassifier.load(model_path)
        self.bridge = CvBridge()
        self.grid: OccupancyGrid | None = None
        self.ids = itertools.count()
        self.view_gate = ViewChangeGate(load_config(ViewGateConfig, params.get("view_gate", {})))
        rospy.on_shutdown(self.log_summary)
        self.tf_buffer = tf2_ros.Buffer(rospy.Duration(cfg.tf_cache_s))
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.publisher = rospy.Publisher(cfg.output_topic, ObjectDetection, queue_size=10)
        rospy.Subscriber(cfg.map_topic, OccupancyGridMsg, self.on_map, queue_size=1)
        subscribers = [
            message_filters.Subscriber(cfg.rgb_topic, Image, queue_size=2, buff_size=2**24),
            message_filters.Subscriber(cfg.depth_topic, Image, queue_size=2, buff_size=2**24),
            message_filters.Subscriber(cfg.camera_info_topic, CameraInfo, queue_size=2),
        ]
        self.sync = message_filters.ApproximateTimeSynchronizer(
            subscribers, cfg.sync_queue_size, cfg.sync_slop_s
        )
        self.sync.registerCallback(self.on_frame)
        rospy.loginfo(
            "ring_detector: colour model %s (%s in %s)",
            model_path,
            self.classifier.method,
            self.classifier.space,
        )

    def log_summary(self) -> None:
        rospy.loginfo("ring_detector: %s", self.view_gate.summary())
        rospy.loginfo(
            "ring_detector: %d colours read where RGB showed the ring off its depth pixels, %d unknown "
            "(camera moving too fast)",
            self.registered,
            self.unregistered,
        )

    def earlier_camera_pose(self, frame_id: str, stamp: rospy.Time) -> np.ndarray | None:
        """The camera's pose `colour_skew_s` before the frame; None while tf has no such history."""
        if stamp.to_sec() <= self.colour_skew.to_sec():
            return None
        try:
            transform = self.tf_buffer.lookup_transform(self.map_frame, frame_id, stamp - self.colour_skew)
        except tf2_ros.TransformException:
            return None
        return matrix_from_transform_msg(transform.transform)

    def colour_of(self, ring) -> str:
        """The ring's colour label; "unknown" when the camera moved too much to find it in RGB."""
        if not ring.colour_known:
            self.unregistered += 1
            return "unknown"
        self.registered += ring.colour_shift_px != (0, 0)
        return self.classifier.predict_one(ring.mean_rgb)

    def on_map(self, msg: OccupancyGridMsg) -> None:
        try:
            self.grid = OccupancyGrid.from_msg(msg)
        except ValueError as error:
            rospy.logwarn_throttle(self.warn_period, f"ring_detector: bad map ignored: {error}")

    def on_frame(self, rgb_msg: Image, depth_msg: Image, info: CameraInfo) -> None:
        try:
            self.process(rgb_msg, depth_msg, info)
        except Exception as error:  # one bad frame must never stop the node
            rospy.logwarn_throttle(self.warn_period, f"ring_detector: frame skipped: {error}")

    def process(self, rgb_msg: Image, depth_msg: Image, info: CameraInfo) -> None:
        if self.grid is None:
            rospy.logwarn_throttle(self.warn_period, "ring_detector: waiting for the map")
            return
        rgb = rgb_from_msg(rgb_msg)  # ImageMessageError names a wrong encoding or size
        depth = depth_from_msg(depth_msg)
        camera = PinholeCamera.from_camera_info(info)
        transform = self.tf_buffer.lookup_transform(
            self.map_frame, depth_msg.header.frame_id, depth_msg.header.stamp, self.tf_timeout
        )
        camera_to_map = matrix_from_transform_msg(transform.transform)
        if not self.view_gate.admit(depth_msg.header.stamp.to_sec(), camera_to_map):
            return  # bad input was refused above, whatever the gate says
        earlier_pose = self.earlier_camera_pose(depth_msg.header.frame_id, depth_msg.header.stamp)
        rings = detect_rings(rgb, depth, camera, camera_to_map, self.params, earlier_pose)
        for ring in rings:
            x, y, z = (float(v) for v in ring.position_map)
            approach = ring_approach(
                self.grid,
                (x, y),
                (float(camera_to_map[0, 3]), float(camera_to_map[1, 3])),
                self.config.approach_distance_m,
                self.config.wall_search_radius_m,
                self.config.max_blocked_m,
                self.config.robot_radius_m,
                self.config.max_ring_distance_m,
            )
            if approach is None:
                rospy.logwarn_throttle(
                    self.warn_period,
                    f"ring_detector: no approach point for the ring at ({x:.2f}, {y:.2f}); skipped",
                )
                continue
            x0, y0, x1, y1 = ring.bounding_box
            ring_id, crop = f"ring-{next(self.ids)}", crop_msg(rgb[y0:y1, x0:x1])
            detection = detection_msg(
                depth_msg.header.stamp,
                self.map_frame,
                ring_id,
                "ring",
                (x, y, z),
                facing_yaw(approach[2]),
                approach,
                colour=self.colour_of(ring),
                image=crop,
            )
            self.publisher.publish(detection)


if __name__ == "__main__":
    rospy.init_node("ring_detector")
    RingDetectorNode()
    rospy.spin()
