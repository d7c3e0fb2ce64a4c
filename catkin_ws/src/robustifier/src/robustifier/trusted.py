"""One object type's trusted objects (no ROS): raw detections in, what to publish out.

Detections are grouped by robustifier.clustering. A true positive goes out with its
stable id on every update, on every new map and on the re-send timer, but only once its
approach pose has room for the robot on the static map (robustifier.approach); the pose
sent is remembered for the markers. One without room is held, with one warning until it
has room again; without a map every true positive is held. Objects seen but not yet
trusted go out as candidates on the timer. Each call returns an Outbox: what the node
publishes and the lines it logs (their text is the node's log text).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from visualization_msgs.msg import MarkerArray

from erazem_geometry.grid import OccupancyGrid
from robustifier.approach import reachable_approach
from robustifier.clustering import Detection, ObjectClusterer, TrackedObject
from robustifier.markers import object_markers
from robustifier.settings import RobustifierConfig

Pose2D = tuple[float, float, float]  # x, y, yaw in the map frame


@dataclass(frozen=True)
class Outgoing:
    """One object to publish: its estimate, the id it goes out under and its checked approach pose."""

    obj: TrackedObject
    object_id: str
    approach: Pose2D


@dataclass
class Outbox:
    """What one call asks of the node."""

    objects: list[Outgoing] = field(default_factory=list)  # true positives, for ~output_topic
    candidates: list[Outgoing] = field(default_factory=list)  # not yet trusted, for ~candidate_topic
    markers: MarkerArray | None = None  # the redrawn markers (unstamped), None: unchanged
    info: list[str] = field(default_factory=list)  # log lines
    warnings: list[str] = field(default_factory=list)  # warnings, each logged once
    throttled: list[str] = field(default_factory=list)  # warnings that repeat: log them throttled
    reply: tuple[bool, str] | None = None  # forget's answer to the ~forget service


class TrustedObjects:
    """The clusterer of one object type and the approach check of its true positives against the map."""

    def __init__(self, config: RobustifierConfig, id_prefix: str) -> None:
        self.config = config
        self.clusterer = ObjectClusterer(config.cluster_params(), id_prefix)
        self.style = config.marker_style()
        self.grid: OccupancyGrid | None = None
        self.unreachable: set[str] = set()  # ids warned about as having no room, until they have
        self.sent_approach: dict[str, Pose2D] = {}  # the checked pose last sent, per object id
        self.tag = f"robustifier[{config.type}]"  # in front of every log line

    def set_map(self, grid: OccupancyGrid) -> Outbox:
        """A new map: every true positive is checked against it and sent again."""
        self.grid = grid
        self.unreachable.clear()
        out = Outbox()
        for obj in self.clusterer.true_positives:
            self._send(obj, out)
        out.markers = self.markers()
        return out

    def add(self, detection: Detection) -> Outbox:
        """Group one detection; its object goes out if it is (or just became) a true positive."""
        out = Outbox()
        update = self.clusterer.add(detection)
        obj = update.obj
        if update.promoted:
            out.info.append(
                f"{self.tag}: {obj.object_id} confirmed at ({obj.position[0]:.2f}, {obj.position[1]:.2f}) "
                f"after {obj.inlier_count} detections"
            )
        for merged in update.merged_ids:
            out.info.append(f"{self.tag}: {merged} merged into {obj.object_id}")
            self._drop(merged)
        if obj.is_true_positive:
            self._send(obj, out)
        out.markers = self.markers()
        return out

    def forget(self, object_id: str) -> Outbox:
        """The brain found the object gone (or its estimate cramped): drop it, so that only fresh
        detections can make it trusted again; `reply` says whether there was such an object."""
        out = Outbox()
        forgotten = self.clusterer.forget(object_id)
        self._drop(object_id)
        out.markers = self.markers()
        if not forgotten:
            out.reply = (False, f"no trusted {self.config.type} {object_id!r}")
            return out
        out.warnings.append(f"{self.tag}: {object_id} forgotten at the brain's request")
        out.reply = (True, f"{object_id} forgotten")
        return out

    def resend(self) -> Outbox:
        """The re-send timer: every true positive again (for subscribers that joined late), and the
        candidates with room (when ~candidate_topic is set)."""
        out = Outbox()
        for obj in self.clusterer.true_positives:
            self._send(obj, out)
        if self.config.candidate_topic:
            for candidate_id, obj in self.clusterer.candidates(self.config.candidate_min_detections):
                approach = self.reachable(obj)
                if approach is not None:
                    out.candidates.append(Outgoing(obj, candidate_id, approach))
        return out

    def reachable(self, obj: TrackedObject) -> Pose2D | None:
        """The object's approach pose pushed into room on the map, or None (no map, no room)."""
        if self.grid is None:
            return None
        found = reachable_approach(
            self.grid,
            (float(obj.position[0]), float(obj.position[1])),
            obj.approach,
            obj.approach_candidates(),
            self.config.approach_clearance,
            self.config.approach_max_shift,
        )
        return None if found is None else found[0]

    def markers(self) -> MarkerArray:
        """Every object and raw detection for rviz, each arrow at the approach pose last sent."""
        return object_markers(
            self.config.type,
            self.config.frame_id,
            self.style,
            self.clusterer,
            lambda obj: self.sent_approach.get(obj.object_id, obj.approach),
        )

    def _send(self, obj: TrackedObject, out: Outbox) -> None:
        """Put a true positive in the outbox once its approach pose has room on the map."""
        if self.grid is None:
            out.throttled.append(f"{self.tag}: no map yet, holding {obj.object_id}")
            return
        approach = self.reachable(obj)
        if approach is None:
            if obj.object_id not in self.unreachable:
                out.warnings.append(f"{self.tag}: {obj.object_id} has no reachable approach point yet")
                self.unreachable.add(obj.object_id)
            return
        self.unreachable.discard(obj.object_id)
        self.sent_approach[obj.object_id] = approach
        out.objects.append(Outgoing(obj, obj.object_id, approach))

    def _drop(self, object_id: str) -> None:
        """Forget what was sent for an id that is gone (merged away or forgotten)."""
        self.sent_approach.pop(object_id, None)
        self.unreachable.discard(object_id)
