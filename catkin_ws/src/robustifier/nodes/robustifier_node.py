#!/usr/bin/env python3
"""Robustifier node: raw detections of one object type in, trusted objects out.

Subscribes to ~input_topic (erazem_msgs/ObjectDetection, poses in map) and the
static map; groups detections with robustifier.clustering; every update of a
true positive is re-sent on ~output_topic with its stable id once its
approach pose has been re-checked against the map; objects seen but not yet
trusted go to ~candidate_topic on the re-send timer; markers go to
~marker_topic. All thresholds come from config/robustifier_<type>.yaml.
"""

from __future__ import annotations

import threading

import rospy
from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg
from visualization_msgs.msg import MarkerArray

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.transforms import yaw_from_quaternion
from erazem_msgs.msg import ObjectDetection
from erazem_msgs.srv import ForgetObject
from erazem_ros.detections import detection_msg
from robustifier.approach import reachable_approach
from robustifier.clustering import Detection, ObjectClusterer, TrackedObject, session_id_prefix
from robustifier.markers import object_markers
from robustifier.settings import RobustifierSettings

WARN_PERIOD_S = 5.0  # throttle period of repeated warnings


class RobustifierNode:
    """Wires topics and parameters to an ObjectClusterer."""

    def __init__(self) -> None:
        settings = RobustifierSettings.from_params(rospy.get_param("~"))
        self.object_type, self.frame_id = settings.object_type, settings.frame_id
        prefix, starts = session_id_prefix(
            self.object_type, rospy.get_param("~starts", None), rospy.get_param("/run_id", "")
        )
        rospy.set_param("~starts", starts)
        self.clusterer = ObjectClusterer(settings.cluster, id_prefix=prefix)
        self.approach_clearance = settings.approach_clearance
        self.approach_max_shift = settings.approach_max_shift
        self.style = settings.markers
        self.candidate_min_detections = settings.candidate_min_detections

        self.lock = threading.Lock()
        self.grid: OccupancyGrid | None = None
        self.unreachable: set[str] = set()
        self.sent_approach: dict[str, tuple[float, float, float]] = {}  # checked pose per object id
        self.pub = rospy.Publisher(settings.output_topic, ObjectDetection, queue_size=50)
        self.candidate_pub = (
            rospy.Publisher(settings.candidate_topic, ObjectDetection, queue_size=50)
            if settings.candidate_topic
            else None
        )
        self.marker_pub = rospy.Publisher(settings.marker_topic, MarkerArray, queue_size=5, latch=True)
        rospy.Subscriber(settings.map_topic, OccupancyGridMsg, self.on_map, queue_size=1)
        rospy.Subscriber(settings.input_topic, ObjectDetection, self.on_detection, queue_size=100)
        rospy.Service("~forget", ForgetObject, self.on_forget)
        if settings.republish_period > 0.0:
            rospy.Timer(rospy.Duration(settings.republish_period), self.on_timer)

    # ---- callbacks ---------------------------------------------------------
    def on_map(self, msg: OccupancyGridMsg) -> None:
        try:
            grid = OccupancyGrid.from_msg(msg)
        except (ValueError, AttributeError) as exc:
            rospy.logwarn_throttle(WARN_PERIOD_S, f"robustifier[{self.object_type}]: bad map ignored: {exc}")
            return
        with self.lock:
            self.grid = grid
            self.unreachable.clear()
            for obj in self.clusterer.true_positives:
                self.send(obj)
            self.publish_markers()

    def on_detection(self, msg: ObjectDetection) -> None:
        try:
            detection = self.to_detection(msg)
        except ValueError as exc:
            rospy.logwarn_throttle(
                WARN_PERIOD_S, f"robustifier[{self.object_type}]: detection {msg.id!r} dropped: {exc}"
            )
            return
        try:
            with self.lock:
                update = self.clusterer.add(detection)
                if update.promoted:
                    rospy.loginfo(
                        f"robustifier[{self.object_type}]: {update.obj.object_id} confirmed at "
                        f"({update.obj.position[0]:.2f}, {update.obj.position[1]:.2f}) after "
                        f"{update.obj.inlier_count} detections"
                    )
                for merged in update.merged_ids:
                    rospy.loginfo(
                        f"robustifier[{self.object_type}]: {merged} merged into {update.obj.object_id}"
                    )
                    self.sent_approach.pop(merged, None)
                    self.unreachable.discard(merged)
                if update.obj.is_true_positive:
                    self.send(update.obj)
                self.publish_markers()
        except Exception as exc:  # one bad message must not kill the node
            rospy.logwarn_throttle(WARN_PERIOD_S, f"robustifier[{self.object_type}]: update failed: {exc!r}")

    def on_forget(self, request) -> tuple[bool, str]:
        """~forget: the brain found the object gone (or its estimate cramped); drop it, trust only fresh detections."""
        with self.lock:
            forgotten = self.clusterer.forget(request.id)
            self.sent_approach.pop(request.id, None)
            self.unreachable.discard(request.id)
            self.publish_markers()
        if not forgotten:
            return False, f"no trusted {self.object_type} {request.id!r}"
        rospy.logwarn(f"robustifier[{self.object_type}]: {request.id} forgotten at the brain's request")
        return True, f"{request.id} forgotten"

    def on_timer(self, _event) -> None:
        """Re-send every true positive, for subscribers that joined late; send the candidates."""
        with self.lock:
            for obj in self.clusterer.true_positives:
                self.send(obj)
            if self.candidate_pub is not None:
                for candidate_id, obj in self.clusterer.candidates(self.candidate_min_detections):
                    approach = self.reachable(obj)
                    if approach is not None:
                        self.candidate_pub.publish(self.to_message(obj, candidate_id, approach))

    # ---- conversions -------------------------------------------------------
    def to_detection(self, msg: ObjectDetection) -> Detection:
        if msg.type and msg.type != self.object_type:
            raise ValueError(f"type {msg.type!r} on the {self.object_type} topic")
        frame = msg.header.frame_id.lstrip("/")
        if frame != self.frame_id:
            raise ValueError(f"frame {msg.header.frame_id!r}, expected {self.frame_id!r}")
        p, a = msg.object_pose.position, msg.approaching_point_pose
        return Detection(
            position=(p.x, p.y, p.z),
            approach=(
                a.position.x,
                a.position.y,
                yaw_from_quaternion(a.orientation.x, a.orientation.y, a.orientation.z, a.orientation.w),
            ),
            color=msg.color,
            face_label=msg.face_label,
            stamp=msg.header.stamp.to_sec(),
            image=msg.image if msg.image.data else None,
        )

    def reachable(self, obj: TrackedObject) -> tuple[float, float, float] | None:
        """The object's approach pose pushed into room on the map, or None (no map, no room)."""
        if self.grid is None:
            return None
        found = reachable_approach(
            self.grid,
            (float(obj.position[0]), float(obj.position[1])),
            obj.approach,
            obj.approach_candidates(),
            self.approach_clearance,
            self.approach_max_shift,
        )
        return None if found is None else found[0]

    def send(self, obj: TrackedObject) -> None:
        """Publish a true positive once its approach pose has room on the map."""
        if self.grid is None:
            rospy.logwarn_throttle(
                WARN_PERIOD_S, f"robustifier[{self.object_type}]: no map yet, holding {obj.object_id}"
            )
            return
        approach = self.reachable(obj)
        if approach is None:
            if obj.object_id not in self.unreachable:
                rospy.logwarn(
                    f"robustifier[{self.object_type}]: {obj.object_id} has no reachable approach point yet"
                )
                self.unreachable.add(obj.object_id)
            return
        self.unreachable.discard(obj.object_id)
        self.sent_approach[obj.object_id] = approach
        self.pub.publish(self.to_message(obj, obj.object_id, approach))

    def to_message(
        self, obj: TrackedObject, object_id: str, approach: tuple[float, float, float]
    ) -> ObjectDetection:
        """The object's estimate as an ObjectDetection (map frame)."""
        return detection_msg(
            rospy.Time.from_sec(obj.members[-1].stamp),
            self.frame_id,
            object_id,
            self.object_type,
            obj.position,
            obj.side_angle,
            approach,
            colour=obj.color,
            face_label=obj.face_label,
            image=obj.latest_image,
            detection_count=obj.inlier_count,
        )

    def publish_markers(self) -> None:
        markers = object_markers(
            self.object_type,
            self.frame_id,
            self.style,
            self.clusterer,
            lambda obj: self.sent_approach.get(obj.object_id, obj.approach),
        )
        now = rospy.Time.now()
        for marker in markers.markers:
            marker.header.stamp = now
        self.marker_pub.publish(markers)


def main() -> None:
    rospy.init_node("robustifier")
    RobustifierNode()
    rospy.spin()


if __name__ == "__main__":
    main()
