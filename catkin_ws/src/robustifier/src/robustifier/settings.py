"""The robustifier node's parameters, read and checked in one place (config/robustifier_<type>s.yaml).

Every key is required: the three config files document each one, and a key
missing or of the wrong kind stops the node at start-up with its name, instead
of a default that silently differs from the file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from robustifier.clustering import ClusterParams

OBJECT_TYPES = ("face", "ring", "cylinder")
MARKER_SHAPES = ("sphere", "cylinder")


@dataclass(frozen=True)
class MarkerStyle:
    """How the trusted objects look in rviz."""

    shape: str  # sphere | cylinder
    size: tuple[float, float, float]
    default_rgba: tuple[float, float, float, float]  # objects without a colour label (faces)
    raw_size: float  # diameter of a raw detection's dot
    show_raw: bool
    arrow_size: tuple[float, float, float]  # approach arrow length, shaft width, head width
    text_height: float


@dataclass(frozen=True)
class RobustifierSettings:
    """Topics, the clusterer's thresholds, the approach check and the markers of one robustifier."""

    object_type: str
    frame_id: str
    input_topic: str
    output_topic: str
    candidate_topic: str  # "" : candidates are not published
    candidate_min_detections: int
    marker_topic: str
    map_topic: str
    republish_period: float  # s; 0: true positives are sent only on updates
    cluster: ClusterParams
    approach_clearance: float
    approach_max_shift: float
    markers: MarkerStyle

    @classmethod
    def from_params(cls, params: dict[str, Any]) -> RobustifierSettings:
        """Settings from a node's private parameters; KeyError or ValueError naming the key."""

        def get(name: str) -> Any:
            if name not in params:
                raise KeyError(f"robustifier: parameter ~{name} is not set (see config/robustifier_*.yaml)")
            return params[name]

        def numbers(name: str, count: int) -> tuple[float, ...]:
            values = get(name)
            if not isinstance(values, list | tuple) or len(values) != count:
                raise ValueError(f"robustifier: ~{name} must be a list of {count} numbers, got {values!r}")
            return tuple(float(v) for v in values)

        object_type = str(get("type"))
        if object_type not in OBJECT_TYPES:
            raise ValueError(f"robustifier: ~type must be one of {OBJECT_TYPES}, got {object_type!r}")
        shape = str(get("marker_shape"))
        if shape not in MARKER_SHAPES:
            raise ValueError(f"robustifier: ~marker_shape must be one of {MARKER_SHAPES}, got {shape!r}")
        return cls(
            object_type=object_type,
            frame_id=str(get("frame_id")),
            input_topic=str(get("input_topic")),
            output_topic=str(get("output_topic")),
            candidate_topic=str(get("candidate_topic")),
            candidate_min_detections=int(get("candidate_min_detections")),
            marker_topic=str(get("marker_topic")),
            map_topic=str(get("map_topic")),
            republish_period=float(get("republish_period")),
            cluster=ClusterParams(
                min_distance=float(get("min_distance")),
                threshold=int(get("threshold")),
                inlier_distance=float(get("inlier_distance")),
                merge_distance=float(get("merge_distance")),
                max_side_angle=math.radians(float(get("max_side_angle_deg"))),
                approach_inlier_angle=math.radians(float(get("approach_inlier_angle_deg"))),
                max_members=int(get("max_members")),
                ignored_labels=tuple(str(v) for v in get("ignored_labels")),
            ),
            approach_clearance=float(get("approach_clearance")),
            approach_max_shift=float(get("approach_max_shift")),
            markers=MarkerStyle(
                shape=shape,
                size=numbers("marker_size", 3),
                default_rgba=numbers("marker_default_rgba", 4),
                raw_size=float(get("raw_marker_size")),
                show_raw=bool(get("show_raw")),
                arrow_size=numbers("arrow_size", 3),
                text_height=float(get("text_height")),
            ),
        )
