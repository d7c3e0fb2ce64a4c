#!/usr/bin/env python3
"""Face detector node: synchronised RGB-D frames in, ObjectDetection per face out.

rgb + depth + camera_info through message_filters (exact stamps, or
approximate), the optical frame's pose in `map` from tf2 at the image stamp,
the static map from /map (latched); face_detector.pipeline does the rest.
Each face goes out on ~output_topic with its crop, position and facing
direction, approach point, face_label (gallery id or `unknown`), type "face"
and detection_count 1. The world's recogniser is loaded from its cache or
trained at start-up (face_detector.recognition). With ~recogniser `hybrid` (CNN + dlib,
slow) every frame is still detected and localised in the callback, but only the largest
crop (nearest view) of each tracked face is embedded, every ~embed_period seconds, by a
worker process (face_detector.throttle.EmbeddingQueue): a thread publishes it with its own
verdict, the others go out with their track's majority verdict (`unknown` before the
first). With `cnn` every crop is classified in the callback. Parameters:
face_detector.node_config (config/face_detector.yaml).
"""

from __future__ import annotations

import threading
import time

import rospy
import tf2_ros
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from sensor_msgs.msg import CameraInfo, Image

from erazem_geometry.camera import PinholeCamera
from erazem_geometry.images import ImageMessageError, depth_from_msg, rgb_from_msg
from erazem_geometry.views import ViewChangeGate
from erazem_msgs.msg import ObjectDetection
from erazem_ros.detections import crop_msg, detection_msg
from erazem_ros.node import TF_ERRORS, grid_from_msg, lookup_matrix, private_params, rgbd_synchroniser
from erazem_ros.params import load_config
from erazem_world.loader import load_world
from face_detector.node_config import FaceDetectorConfig, recognition
from face_detector.pipeline import FaceObservation

WARN_PERIOD_S = 5.0  # throttle period of repeated warnings
WORKER_POLL_S = 0.05  # how often the embedding thread looks for due crops


class FaceDetectorNode:
    """Wires topics, tf and parameters to a FacePipeline."""

    def __init__(self) -> None:
        params = private_params("face_detector", FaceDetectorConfig)
        config = self.config = load_config(FaceDetectorConfig, params)
        found = recognition(config, load_world(config.world))  # the worker process has its own embedder
        rospy.loginfo(found.log_line)
        self.pipeline, self.queue = found.pipeline, found.queue  # queue: None with the cnn recogniser
        self.tf_timeout_s, self.count = config.tf_timeout, 0
        self.grid, self.grid_lock = None, threading.Lock()
        self.view_gate = ViewChangeGate(config.view_gate_config())
        rospy.on_shutdown(lambda: rospy.loginfo("face_detector: %s", self.view_gate.summary()))
        self.tf_buffer = tf2_ros.Buffer(cache_time=rospy.Duration(30.0))
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.pub = rospy.Publisher(config.output_topic, ObjectDetection, queue_size=20)
        rospy.Subscriber(config.map_topic, OccupancyGridMsg, self.on_map, queue_size=1)
        slop = config.sync_slop if config.sync == "approximate" else None
        topics = (config.rgb_topic, config.depth_topic, config.camera_info_topic)
        self.sync = rgbd_synchroniser(*topics, config.sync_queue_size, slop, self.on_frame)
        if self.queue is not None:
            rospy.on_shutdown(found.remote.close)
            threading.Thread(target=self.embed_loop, name="face_embedding", daemon=True).start()

    def embed_loop(self) -> None:
        """Embed each track's best (largest) crop in turn and publish it labelled (never blocks detection)."""
        while not rospy.is_shutdown():
            due, released = self.queue.take_due(time.monotonic())
            self.publish(released)
            if not due:  # wall time, like the tracks: sim time may stand still between frames
                time.sleep(WORKER_POLL_S)
                continue
            labelled, error = self.queue.label(due)
            if error:
                rospy.logwarn_throttle(WARN_PERIOD_S, f"face_detector: embedding failed: {error}")
            self.publish(labelled)

    def publish(self, faces: list[tuple[Image, FaceObservation]]) -> None:
        """Each (rgb image message, face) as an ObjectDetection."""
        for rgb_msg, face in faces:
            self.pub.publish(self.detection(rgb_msg, face))

    def on_map(self, msg: OccupancyGridMsg) -> None:
        grid = grid_from_msg("face_detector", msg)
        if grid is not None:
            with self.grid_lock:
                self.grid = grid

    def on_frame(self, rgb_msg: Image, depth_msg: Image, info: CameraInfo) -> None:
        try:
            self.process(rgb_msg, depth_msg, info)
        except Exception as exc:  # one bad frame must never stop the node
            stamp = rgb_msg.header.stamp.to_sec()
            rospy.logwarn_throttle(WARN_PERIOD_S, f"face_detector: frame at {stamp:.2f} skipped: {exc}")

    def process(self, rgb_msg: Image, depth_msg: Image, info: CameraInfo) -> None:
        try:
            rgb, depth = rgb_from_msg(rgb_msg), depth_from_msg(depth_msg)
        except ImageMessageError as exc:
            rospy.logwarn_throttle(WARN_PERIOD_S, f"face_detector: cannot convert images: {exc}")
            return
        camera, (height, width) = PinholeCamera.from_camera_info(info), rgb.shape[:2]
        if (camera.width, camera.height) != (width, height):
            size = f"camera_info is {camera.width}x{camera.height}, image {width}x{height}"
            rospy.logwarn_throttle(WARN_PERIOD_S, f"face_detector: {size}")
            return
        header, frame = rgb_msg.header, self.config.target_frame
        try:
            camera_to_map = lookup_matrix(
                self.tf_buffer, frame, header.frame_id, header.stamp, self.tf_timeout_s
            )
        except TF_ERRORS as exc:
            rospy.logwarn_throttle(WARN_PERIOD_S, f"face_detector: no camera pose at the image stamp: {exc}")
            return
        if not self.view_gate.admit(header.stamp.to_sec(), camera_to_map):
            return
        with self.grid_lock:
            grid = self.grid
        if grid is None:
            rospy.logwarn_throttle(
                WARN_PERIOD_S, "face_detector: no map yet; faces need it for their approach point"
            )
        result = self.pipeline.process(rgb, depth, camera, camera_to_map, grid, classify=self.queue is None)
        if result.rejected:
            rospy.logdebug_throttle(WARN_PERIOD_S, f"face_detector: boxes dropped: {result.rejected}")
        now = time.monotonic()
        for face in result.faces:  # hybrid: the nearest view of each track waits for the worker
            self.publish(self.queue.offer(rgb_msg, face, now) if self.queue else [(rgb_msg, face)])

    def detection(self, rgb_msg: Image, face: FaceObservation) -> ObjectDetection:
        self.count += 1
        return detection_msg(
            rgb_msg.header.stamp,
            self.config.target_frame,
            f"face-{rospy.get_name().strip('/')}-{self.count}",
            "face",
            face.position,
            face.facing_yaw,
            face.approach,
            face_label=face.label,
            image=crop_msg(face.crop, rgb_msg.header),
        )


def main() -> None:
    rospy.init_node("face_detector")
    FaceDetectorNode()
    rospy.spin()


if __name__ == "__main__":
    main()
