"""Grouping raw detections into objects, and promoting objects to true positives.

As in the student team's robustifier (docs/perception.md): a detection within `min_distance` of an
object's current estimate belongs to that object (the nearest such object);
otherwise it starts a new candidate. A candidate becomes a true positive once
`threshold` of its detections are inliers. Unlike that team's running
average, every estimate is robust: positions are the mean of the detections
within `inlier_distance` of the geometric median (both weighted down for
detections taken while the base turned fast, `turn_rate_scale`), approach points are
combined in the object's own frame (direction medoid, median distance), and
colour and face label are majority votes with the counts kept. Objects whose
estimates come within `merge_distance` of each other (on the same side, see
`max_side_angle`) are merged into the older one, which keeps its id.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from erazem_geometry.transforms import normalize_angle
from erazem_ros.saved_state import saved_by_this_launch, tagged
from robustifier.estimators import (
    circular_mean,
    majority_vote,
    robust_direction,
    trimmed_centre,
    turn_weight,
)


@dataclass(frozen=True)
class Detection:
    """One raw detection, in the map frame."""

    position: tuple[float, float, float]
    approach: tuple[float, float, float]  # x, y, yaw of the robot's approach pose
    color: str = ""
    face_label: str = ""
    stamp: float = 0.0  # seconds
    image: Any = None  # opaque payload (the crop), passed through to the output
    turn_rate: float = 0.0  # rad/s the base turned when the frame was taken (0: standing or unknown)

    def __post_init__(self) -> None:
        if len(self.position) != 3 or not all(math.isfinite(v) for v in self.position):
            raise ValueError(f"detection position must be 3 finite numbers, got {self.position}")
        if len(self.approach) != 3 or not all(math.isfinite(v) for v in self.approach):
            raise ValueError(f"detection approach must be finite (x, y, yaw), got {self.approach}")
        if not (math.isfinite(self.turn_rate) and self.turn_rate >= 0.0):
            raise ValueError(f"detection turn rate must be a finite rad/s >= 0, got {self.turn_rate}")

    @property
    def side_angle(self) -> float:
        """Direction from the object to its approach point (which side it was seen from)."""
        return math.atan2(self.approach[1] - self.position[1], self.approach[0] - self.position[0])

    @property
    def approach_distance(self) -> float:
        return math.hypot(self.approach[0] - self.position[0], self.approach[1] - self.position[1])

    @property
    def yaw_offset(self) -> float:
        """Approach yaw relative to the bearing from the approach point to the object."""
        bearing = self.side_angle + math.pi
        return normalize_angle(self.approach[2] - bearing)


@dataclass(frozen=True)
class ClusterParams:
    """Thresholds of the grouping; one set per object type (see config/robustifier_*.yaml)."""

    min_distance: float  # m: a detection this close to an object's estimate belongs to it
    threshold: int  # inlier detections needed before an object is a true positive
    inlier_distance: float  # m: detections farther than this from the median are outliers
    merge_distance: float  # m: objects whose estimates come this close are merged
    max_side_angle: float = math.pi  # rad: approach sides must agree within this (pi: ignore side)
    approach_inlier_angle: float = math.radians(30.0)  # rad: approach directions kept around the medoid
    max_members: int = 300  # detections remembered per object (oldest dropped)
    ignored_labels: tuple[str, ...] = ("unknown",)  # labels that win a vote only when alone
    # rad/s: a detection taken in a turn this fast weighs 1/2 in the position (0: all weigh 1)
    turn_rate_scale: float = 0.0

    def __post_init__(self) -> None:
        for name in ("min_distance", "inlier_distance", "merge_distance"):
            value = getattr(self, name)
            if not (value > 0.0 and math.isfinite(value)):
                raise ValueError(f"{name} must be a positive number of metres, got {value}")
        if not (self.turn_rate_scale >= 0.0 and math.isfinite(self.turn_rate_scale)):
            raise ValueError(f"turn_rate_scale must be a rad/s >= 0, got {self.turn_rate_scale}")
        if self.threshold < 1:
            raise ValueError(f"threshold must be at least 1 detection, got {self.threshold}")
        if not 0.0 < self.max_side_angle <= math.pi:
            raise ValueError(f"max_side_angle must lie in (0, pi], got {self.max_side_angle}")
        if not 0.0 < self.approach_inlier_angle <= math.pi:
            raise ValueError(f"approach_inlier_angle must lie in (0, pi], got {self.approach_inlier_angle}")
        if self.max_members < self.threshold:
            raise ValueError(
                f"max_members ({self.max_members}) must be at least threshold ({self.threshold})"
            )


@dataclass
class TrackedObject:
    """A cluster of detections and its robust estimate."""

    seq: int  # creation order: older objects win merges
    members: list[Detection] = field(default_factory=list)
    object_id: str = ""  # stable id, given when it first becomes a true positive
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))
    inliers: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    approach: tuple[float, float, float] = (0.0, 0.0, 0.0)
    side_angle: float = 0.0
    color: str = ""
    color_votes: dict[str, int] = field(default_factory=dict)
    face_label: str = ""
    face_votes: dict[str, int] = field(default_factory=dict)

    @property
    def inlier_count(self) -> int:
        return int(self.inliers.sum())

    @property
    def is_true_positive(self) -> bool:
        return bool(self.object_id)

    @property
    def inlier_members(self) -> list[Detection]:
        return [d for d, keep in zip(self.members, self.inliers) if keep]

    @property
    def latest_image(self) -> Any:
        """The crop of the newest inlier detection that carried one."""
        for detection in reversed(self.inlier_members):
            if detection.image is not None:
                return detection.image
        return None

    def approach_candidates(self) -> list[tuple[float, float, float]]:
        """Inlier detections' own approach poses, shifted onto the estimate, nearest the consensus first."""
        shifted = []
        for d in self.inlier_members:
            dx, dy = d.approach[0] - d.position[0], d.approach[1] - d.position[1]
            shifted.append((self.position[0] + dx, self.position[1] + dy, d.approach[2]))
        ax, ay = self.approach[0], self.approach[1]
        return sorted(shifted, key=lambda p: math.hypot(p[0] - ax, p[1] - ay))

    def estimate(self, params: ClusterParams) -> None:
        """Recompute position, approach, colour and face label from the members."""
        positions = np.array([d.position for d in self.members], dtype=float)
        weights = np.array([turn_weight(d.turn_rate, params.turn_rate_scale) for d in self.members])
        self.position, self.inliers = trimmed_centre(positions, params.inlier_distance, weights)
        inliers = self.inlier_members
        sides = [d.side_angle for d in inliers]
        self.side_angle, side_inliers = robust_direction(sides, params.approach_inlier_angle)
        kept = [d for d, keep in zip(inliers, side_inliers) if keep]
        distance = float(np.median([d.approach_distance for d in kept]))
        yaw_offset = circular_mean(d.yaw_offset for d in kept)
        ax = float(self.position[0]) + distance * math.cos(self.side_angle)
        ay = float(self.position[1]) + distance * math.sin(self.side_angle)
        self.approach = (ax, ay, normalize_angle(self.side_angle + math.pi + yaw_offset))
        self.color, self.color_votes = majority_vote((d.color for d in inliers), params.ignored_labels)
        self.face_label, self.face_votes = majority_vote(
            (d.face_label for d in inliers), params.ignored_labels
        )

    def accepts(self, detection: Detection, params: ClusterParams) -> float | None:
        """Distance to the detection when it may join this object, else None."""
        dist = float(np.linalg.norm(np.asarray(detection.position) - self.position))
        if dist >= params.min_distance:
            return None
        if abs(normalize_angle(detection.side_angle - self.side_angle)) > params.max_side_angle:
            return None
        return dist

    def overlaps(self, other: TrackedObject, params: ClusterParams) -> bool:
        """Whether the two estimates are close enough (and on the same side) to be one object."""
        if float(np.linalg.norm(self.position - other.position)) >= params.merge_distance:
            return False
        return abs(normalize_angle(self.side_angle - other.side_angle)) <= params.max_side_angle


@dataclass
class Update:
    """What one detection changed: the object it now belongs to and ids merged away."""

    obj: TrackedObject
    promoted: bool = False  # became a true positive with this detection
    merged_ids: list[str] = field(default_factory=list)  # true-positive ids absorbed into obj


def session_id_prefix(object_type: str, previous: dict | None, run_id: str) -> tuple[str, dict]:
    """(id prefix for this start of the node, the record to keep for the next start).

    'face' at a launch's first start, 'face-r2' after one respawn, and so on: a respawned
    robustifier counts from 1 again, and must not reuse an id the brain holds for another object.
    """
    starts = int(previous.get("starts", 0)) + 1 if saved_by_this_launch(previous, run_id) else 1
    prefix = object_type if starts == 1 else f"{object_type}-r{starts}"
    return prefix, tagged({"starts": starts}, run_id)


class ObjectClusterer:
    """All objects of one type, fed one detection at a time."""

    def __init__(self, params: ClusterParams, id_prefix: str):
        self.params = params
        self.id_prefix = id_prefix
        self.objects: list[TrackedObject] = []
        self._next_seq = 0
        self._next_id = 1

    @property
    def true_positives(self) -> list[TrackedObject]:
        return [o for o in self.objects if o.is_true_positive]

    def candidates(self, min_detections: int) -> list[tuple[str, TrackedObject]]:
        """(id, object) of each object seen at least `min_detections` times but not yet trusted.

        A face glimpsed while the robot turned past it may never collect `threshold`
        detections; the brain can go and look at such a candidate from close by. The id
        is stable while the candidate lives (it follows the object's creation order)."""
        return [
            (f"{self.id_prefix}-candidate-{o.seq}", o)
            for o in self.objects
            if not o.is_true_positive and o.inlier_count >= min_detections
        ]

    def forget(self, object_id: str) -> bool:
        """Drop the true positive `object_id` and its detections (it is not there any more)."""
        found = [o for o in self.objects if o.object_id == object_id]
        for obj in found:
            self.objects.remove(obj)
        return bool(found)

    def add(self, detection: Detection) -> Update:
        """Assign a detection, re-estimate, merge overlapping objects, promote if due."""
        matches = [(o.accepts(detection, self.params), o) for o in self.objects]
        matches = [(dist, o) for dist, o in matches if dist is not None]
        if matches:
            obj = min(matches, key=lambda m: (m[0], m[1].seq))[1]
        else:
            obj = TrackedObject(seq=self._next_seq)
            self._next_seq += 1
            self.objects.append(obj)
        obj.members.append(detection)
        del obj.members[: -self.params.max_members]
        obj.estimate(self.params)
        obj, merged_ids = self._merge_overlapping(obj)
        promoted = False
        if not obj.is_true_positive and obj.inlier_count >= self.params.threshold:
            obj.object_id = f"{self.id_prefix}-{self._next_id}"
            self._next_id += 1
            promoted = True
        return Update(obj, promoted, merged_ids)

    def _merge_overlapping(self, obj: TrackedObject) -> tuple[TrackedObject, list[str]]:
        """Merge every object overlapping `obj` (repeatedly, as the estimate moves)."""
        merged_ids: list[str] = []
        while True:
            other = next((o for o in self.objects if o is not obj and obj.overlaps(o, self.params)), None)
            if other is None:
                return obj, merged_ids
            keep, drop = sorted((obj, other), key=self._survival_key)
            if drop.object_id:
                merged_ids.append(drop.object_id)
            keep.members = sorted(keep.members + drop.members, key=lambda d: d.stamp)[
                -self.params.max_members :
            ]
            self.objects.remove(drop)
            keep.estimate(self.params)
            obj = keep

    @staticmethod
    def _survival_key(obj: TrackedObject) -> tuple[int, int, int]:
        """True positives first (the earliest promoted), then the oldest candidate."""
        if obj.object_id:
            return (0, int(obj.object_id.rsplit("-", 1)[1]), obj.seq)
        return (1, 0, obj.seq)
