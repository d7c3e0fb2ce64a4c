#!/usr/bin/env python3
"""Face detector node: synchronised RGB-D frames in, ObjectDetection per face out.

rgb + depth + camera_info through message_filters (exact stamps, or
approximate), the optical frame's pose in `map` from tf2 at the image stamp,
the static map from /map (latched); face_detector.pipeline does the rest.
Each face goes out on ~output_topic with its crop, position and facing
direction, approach point, face_label (gallery id or `unknown`), type "face"
and detection_count 1. The world's recogniser is loaded from its cache or
trained at start-up (face_detector.recognition). With ~recogniser `hybrid`
(CNN + dlib, slow) every frame is still detected and localised in the
callback, but only the largest crop (nearest view) of each tracked face is embedded, every
~embed_period seconds, by a worker process (face_detector.throttle); a worker
thread publishes that detection with its own verdict and the others go out
with their track's majority verdict (`unknown` before the first). With `cnn` every crop is classified in the callback. All settings:
config/face_detector.yaml.
"""

# ruff: noqa: E402 - the package imports must follow the sys.path fix below

from __future__ import annotations

import os
import sys
import threading
import time
from pathlib import Path

# This script is named like its package: the folder it runs from (sys.path[0],
# catkin's devel relay folder or nodes/) would shadow the `face_detector` package.
sys.path = [p for p in sys.path if not os.path.isfile(os.path.join(p or os.curdir, "face_detector.py"))]

import message_filters
import numpy as np
import rospy
import tf2_ros
from cv_bridge import CvBridge
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from sensor_msgs.msg import CameraInfo, Image

from erazem_geometry.camera import PinholeCamera
from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.images import ImageMessageError, depth_from_msg, rgb_from_msg
from erazem_geometry.messages import pose_from_xyz_yaw
from erazem_geometry.transforms import matrix_from_transform_msg
from erazem_geometry.views import ViewChangeGate, ViewGateConfig
from erazem_msgs.msg import ObjectDetection
from erazem_world.gallery import face_gallery
from erazem_world.loader import load_world
from face_detector.detection import HaarFaceDetector, HaarParams
from face_detector.embed_server import choose_recogniser, make_embedder
from face_detector.embedding import DEFAULT_MODEL_PATH
from face_detector.pipeline import FacePipeline, PipelineParams
from face_detector.recognition import RecogniserSettings, load_or_train
from face_detector.throttle import FaceTracks, RemoteEmbedder

WARN_PERIOD_S = 5.0  # throttle period of repeated warnings
WORKER_POLL_S = 0.05  # how often the embedding thread looks for due crops


def param(name: str):
    """A private parameter that the config file (or launch file) must provide."""
    key = f"~{name}"
    if not rospy.has_param(key):
        raise KeyError(
            f"face_detector: parameter {rospy.resolve_name(key)} is not set (see config/face_detector.yaml)"
        )
    return rospy.get_param(key)


class FaceDetectorNode:
    """Wires topics, tf and parameters to a FacePipeline."""

    def __init__(self) -> None:
        detector = HaarFaceDetector(
            HaarParams(
                scale_factor=float(param("haar_scale_factor")),
                min_neighbours=int(param("haar_min_neighbours")),
                min_size_px=int(param("haar_min_size")),
                max_size_px=int(param("haar_max_size")),
                downscale=float(param("haar_downscale")),
                min_image_width=int(param("haar_min_image_width")),
                equalise=bool(param("haar_equalise")),
            )
        )
        params = PipelineParams(
            depth_centre_fraction=float(param("depth_centre_fraction")),
            min_valid_depth_fraction=float(param("min_valid_depth_fraction")),
            max_distance_m=float(param("max_distance")),
            approach_distance_m=float(param("approach_distance")),
            wall_search_radius_m=float(param("wall_search_radius")),
            wall_patch_radius_m=float(param("wall_patch_radius")),
            image_padding=float(param("image_padding")),
        )
        model_path = Path(str(param("model_path")) or DEFAULT_MODEL_PATH)
        world = load_world(str(param("world")))
        kind = choose_recogniser(str(param("recogniser")), world.people)
        embedder = make_embedder(kind, str(model_path), int(param("torch_threads")))
        started = time.monotonic()
        recogniser, cached = load_or_train(
            face_gallery(world, size_px=RecogniserSettings().picture_px),
            embedder,
            Path(str(param("svm_cache_dir"))) if str(param("svm_cache_dir")) else None,
        )
        rospy.loginfo(
            "face_detector: %s recogniser (the gallery views of world %r, nearest view names a face; "
            "%d people) %s in %.1f s; unknown threshold %.3f",
            kind,
            world.name,
            len(recogniser.labels),
            "loaded from cache" if cached else "trained",
            time.monotonic() - started,
            recogniser.threshold,
        )
        self.recogniser = recogniser
        self.throttled = kind != "cnn"
        self.tracks = FaceTracks(
            float(param("track_radius")), float(param("embed_period")), float(param("track_timeout"))
        )
        self.tracks_lock = threading.Lock()
        if self.throttled:
            self.remote = RemoteEmbedder(kind, str(model_path), embedder.input_px, embedder.digest)
            del embedder  # the worker process has its own copy
            self.pipeline = FacePipeline(
                detector, params, None, None, self.remote.input_px, recogniser.crop_scales
            )
        else:
            self.pipeline = FacePipeline(detector, params, embedder, recogniser)
        self.target_frame = str(param("target_frame"))
        self.tf_timeout = rospy.Duration(float(param("tf_timeout")))
        self.bridge = CvBridge()
        self.grid: OccupancyGrid | None = None
        self.grid_lock = threading.Lock()
        self.count = 0
        self.view_gate = ViewChangeGate(ViewGateConfig(**rospy.get_param("~view_gate", {})))
        rospy.on_shutdown(lambda: rospy.loginfo("face_detector: %s", self.view_gate.summary()))
        self.tf_buffer = tf2_ros.Buffer(cache_time=rospy.Duration(30.0))
        self.tf_listener = tf2_ros.TransformListener(self.tf_buffer)
        self.pub = rospy.Publisher(str(param("output_topic")), ObjectDetection, queue_size=20)
        rospy.Subscriber(str(param("map_topic")), OccupancyGridMsg, self.on_map, queue_size=1)
        queue = int(param("sync_queue_size"))
        subs = [
            message_filters.Subscriber(str(param("rgb_topic")), Image, queue_size=2, buff_size=2**24),
            message_filters.Subscriber(str(param("depth_topic")), Image, queue_size=2, buff_size=2**24),
            message_filters.Subscriber(str(param("camera_info_topic")), CameraInfo, queue_size=2),
        ]
        mode = str(param("sync"))
        if mode == "exact":
            self.sync = message_filters.TimeSynchronizer(subs, queue)
        elif mode == "approximate":
            self.sync = message_filters.ApproximateTimeSynchronizer(subs, queue, float(param("sync_slop")))
        else:
            raise ValueError(f"face_detector: ~sync must be 'exact' or 'approximate', got {mode!r}")
        self.sync.registerCallback(self.on_frame)
        if self.throttled:
            rospy.on_shutdown(self.remote.close)
            threading.Thread(target=self.embed_loop, name="face_embedding", daemon=True).start()

    def embed_loop(self) -> None:
        """Embed each track's best (largest) crop in turn and publish it labelled (never blocks detection)."""
        while not rospy.is_shutdown():
            with self.tracks_lock:
                due, released = self.tracks.take_due(time.monotonic())
            self.publish_released(released)
            if not due:
                time.sleep(
                    WORKER_POLL_S
                )  # wall time, like the tracks: sim time may stand still between frames
                continue
            try:
                embeddings = self.remote.embed([crop for crops, _, _ in due for crop in crops])
                labels = self.recogniser.classify(embeddings, len(self.pipeline.crop_scales))
            except (
                Exception
            ) as exc:  # a failed embedding must not end the thread; the crops go out unlabelled
                rospy.logwarn_throttle(WARN_PERIOD_S, f"face_detector: embedding failed: {exc}")
                labels = [("unknown", float("nan"))] * len(due)
            for (_, (rgb_msg, face), track), (label, margin) in zip(due, labels):
                with self.tracks_lock:
                    self.tracks.vote(track, label)
                face.label, face.margin = label, margin  # its own verdict, not the track's
                self.pub.publish(self.detection_msg(rgb_msg, face))

    def publish_released(self, released) -> None:
        """Detections that were not embedded go out with their track's label."""
        for (rgb_msg, face), label in released:
            face.label = label
            self.pub.publish(self.detection_msg(rgb_msg, face))

    def on_map(self, msg: OccupancyGridMsg) -> None:
        try:
            grid = OccupancyGrid.from_msg(msg)
        except (ValueError, AttributeError) as exc:
            rospy.logwarn_throttle(WARN_PERIOD_S, f"face_detector: ignoring a bad map: {exc}")
            return
        with self.grid_lock:
            self.grid = grid

    def on_frame(self, rgb_msg: Image, depth_msg: Image, info: CameraInfo) -> None:
        try:
            self.process(rgb_msg, depth_msg, info)
        except Exception as exc:  # one bad frame must never stop the node
            rospy.logwarn_throttle(
                WARN_PERIOD_S, f"face_detector: frame at {rgb_msg.header.stamp.to_sec():.2f} skipped: {exc}"
            )

    def process(self, rgb_msg: Image, depth_msg: Image, info: CameraInfo) -> None:
        try:
            rgb, depth = rgb_from_msg(rgb_msg), depth_from_msg(depth_msg)
        except ImageMessageError as exc:
            rospy.logwarn_throttle(WARN_PERIOD_S, f"face_detector: cannot convert images: {exc}")
            return
        camera = PinholeCamera.from_camera_info(info)
        if (camera.width, camera.height) != (rgb.shape[1], rgb.shape[0]):
            rospy.logwarn_throttle(
                WARN_PERIOD_S,
                f"face_detector: camera_info is {camera.width}x{camera.height}, image {rgb.shape[1]}x{rgb.shape[0]}",
            )
            return
        try:
            transform = self.tf_buffer.lookup_transform(
                self.target_frame, rgb_msg.header.frame_id, rgb_msg.header.stamp, self.tf_timeout
            )
        except (
            tf2_ros.LookupException,
            tf2_ros.ConnectivityException,
            tf2_ros.ExtrapolationException,
        ) as exc:
            rospy.logwarn_throttle(WARN_PERIOD_S, f"face_detector: no camera pose at the image stamp: {exc}")
            return
        camera_to_map = matrix_from_transform_msg(transform.transform)
        if not self.view_gate.admit(rgb_msg.header.stamp.to_sec(), camera_to_map):
            return
        with self.grid_lock:
            grid = self.grid
        if grid is None:
            rospy.logwarn_throttle(
                WARN_PERIOD_S, "face_detector: no map yet; faces need it for their approach point"
            )
        result = self.pipeline.process(
            rgb,
            depth,
            camera,
            camera_to_map,
            grid,
            classify=not self.throttled,
        )
        if result.rejected:
            rospy.logdebug_throttle(WARN_PERIOD_S, f"face_detector: boxes dropped: {result.rejected}")
        for face in result.faces:
            if not self.throttled:
                self.pub.publish(self.detection_msg(rgb_msg, face))
                continue
            with self.tracks_lock:
                released = self.tracks.offer(
                    face.position[:2], face.classifier_crops, (rgb_msg, face), time.monotonic(), face.box.w
                )
            self.publish_released(released)

    def detection_msg(self, rgb_msg: Image, face) -> ObjectDetection:
        self.count += 1
        msg = ObjectDetection()
        msg.header.stamp = rgb_msg.header.stamp
        msg.header.frame_id = self.target_frame
        msg.id = f"face-{rospy.get_name().strip('/')}-{self.count}"
        msg.image = self.bridge.cv2_to_imgmsg(np.ascontiguousarray(face.crop), encoding="rgb8")
        msg.image.header = rgb_msg.header
        x, y, z = (float(v) for v in face.position)
        msg.object_pose = pose_from_xyz_yaw(x, y, z, face.facing_yaw)
        ax, ay, ayaw = face.approach
        msg.approaching_point_pose = pose_from_xyz_yaw(ax, ay, 0.0, ayaw)
        msg.face_label = face.label
        msg.type = "face"
        msg.detection_count = 1
        return msg


def main() -> None:
    rospy.init_node("face_detector")
    FaceDetectorNode()
    rospy.spin()


if __name__ == "__main__":
    main()
