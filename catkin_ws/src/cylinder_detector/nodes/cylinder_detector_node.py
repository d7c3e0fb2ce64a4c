#!/usr/bin/env python3
"""ROS node: cylinders (wishing wells) in /camera/depth/points, published on /cylinder_detections_raw.

Converts the cloud, moves it into `map` with tf2, calls
cylinder_detector.detector, labels the colour with erazem_colour and places
the approach point on the line to the robot, pushed off walls with
erazem_geometry.walls. Every parameter comes from config/cylinder_detector.yaml.
"""

from __future__ import annotations

import itertools
import math

import rospy
import tf2_ros
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from sensor_msgs.msg import PointCloud2

from cylinder_detector.detector import (
    CylinderParams,
    WellsSeen,
    approach_point,
    cloud_arrays,
    crop,
    detect_cylinders,
)
from cylinder_detector.node_config import CylinderNodeConfig
from erazem_colour.classifier import DEFAULT_MODEL_PATH, ColourClassifier
from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.transforms import matrix_from_transform_msg, transform_points
from erazem_geometry.views import ViewChangeGate, ViewGateConfig
from erazem_msgs.msg import ObjectDetection
from erazem_ros.detections import detection_msg
from erazem_ros.node import private_params
from erazem_ros.params import load_config


class CylinderDetectorNode:
    """Wires the cloud, tf and the map to the cylinder detection algorithm."""

    def __init__(self) -> None:
        params = private_params("cylinder_detector", CylinderNodeConfig, extra=("detector", "view_gate"))
        self.config = cfg = load_config(CylinderNodeConfig, params)
        self.params = CylinderParams.from_dict(params.get("detector", {}))
        self.map_frame, self.warn_period = cfg.map_frame, cfg.warn_throttle_s
        self.tf_timeout = rospy.Duration(cfg.tf_timeout_s)
        model_path = cfg.colour_model or str(DEFAULT_MODEL_PATH)
        self.classifier = ColourClassifier.load(model_path)
        self.grid: OccupancyGrid | None = None
        self.ids = itertools.count()
        self.wells_seen = WellsSeen()
        self.view_gate = ViewChangeGate(load_config(ViewGateConfig, params.get("view_gate", {})))
        rospy.on_shutdown(lambda: rospy.loginfo("cylinder_detector: %s", self.view_gate.summary()))
        self.tf_buffer = tf2_ros.Buffer(rospy.Duration(cfg.tf_cache_s))
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.publisher = rospy.Publisher(cfg.output_topic, ObjectDetection, queue_size=10)
        rospy.Subscriber(cfg.map_topic, OccupancyGridMsg, self.on_map, queue_size=1)
        rospy.Subscriber(cfg.cloud_topic, PointCloud2, self.on_cloud, queue_size=1, buff_size=2**25)
        rospy.loginfo(
            "cylinder_detector: colour model %s (%s in %s)",
            model_path,
            self.classifier.method,
            self.classifier.space,
        )

    def on_map(self, msg: OccupancyGridMsg) -> None:
        try:
            self.grid = OccupancyGrid.from_msg(msg)
        except ValueError as error:
            rospy.logwarn_throttle(self.warn_period, f"cylinder_detector: bad map ignored: {error}")

    def on_cloud(self, msg: PointCloud2) -> None:
        try:
            self.process(msg)
        except Exception as error:  # one bad cloud must never stop the node
            rospy.logwarn_throttle(self.warn_period, f"cylinder_detector: cloud skipped: {error}")

    def process(self, msg: PointCloud2) -> None:
        if self.grid is None:
            rospy.logwarn_throttle(self.warn_period, "cylinder_detector: waiting for the map")
            return
        fields = [(f.name, f.offset, f.datatype) for f in msg.fields]
        points, rgb = cloud_arrays(msg.data, fields, msg.point_step, msg.width * msg.height)
        if len(points) == 0:
            rospy.logwarn_throttle(self.warn_period, "cylinder_detector: empty or all-NaN cloud skipped")
            return
        transform = self.tf_buffer.lookup_transform(
            self.map_frame, msg.header.frame_id, msg.header.stamp, self.tf_timeout
        )
        cloud_to_map = matrix_from_transform_msg(transform.transform)
        if not self.view_gate.admit(msg.header.stamp.to_sec(), cloud_to_map):
            return  # bad input was refused above, whatever the gate says
        viewpoint = cloud_to_map[:3, 3]
        points = transform_points(cloud_to_map, points)
        cylinders = detect_cylinders(points, rgb, viewpoint, self.params, self.grid)
        if cylinders:
            obstacles = crop(points, rgb, viewpoint, self.params)[0][:, :2]
            for found in cylinders:
                self.publish(found, viewpoint, msg.header.stamp, obstacles)

    def publish(self, found, viewpoint, stamp, obstacles) -> None:
        cx, cy, cz = (float(v) for v in found.centre)
        self.wells_seen.add((cx, cy))
        goal = approach_point(
            self.grid,
            (cx, cy),
            viewpoint[:2],
            self.config.approach_distance_m,
            self.config.approach_clearance_m,
            self.config.max_push_m,
            obstacles,
            self.config.approach_min_obstacle_points,
            self.config.approach_turn_step_deg,
            self.config.approach_max_turn_deg,
            self.wells_seen.others((cx, cy)),
            float(found.radius_m),
        )
        if goal is None:
            rospy.logwarn_throttle(
                self.warn_period,
                f"cylinder_detector: no room to approach the cylinder at ({cx:.2f}, {cy:.2f})",
            )
            return
        approach = (goal[0], goal[1], math.atan2(cy - goal[1], cx - goal[0]))
        cylinder_id, colour = f"cylinder-{next(self.ids)}", self.classifier.predict_one(found.mean_rgb)
        detection = detection_msg(
            stamp, self.map_frame, cylinder_id, "cylinder", (cx, cy, cz), 0.0, approach, colour=colour
        )
        self.publisher.publish(detection)


if __name__ == "__main__":
    rospy.init_node("cylinder_detector")
    CylinderDetectorNode()
    rospy.spin()
