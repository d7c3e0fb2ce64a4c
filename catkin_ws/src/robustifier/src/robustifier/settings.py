"""The robustifier node's parameters (config/robustifier_<type>s.yaml documents each), read by
erazem_ros.params.load_config, and the library settings they make.

Every field is required: the three config files give each one (their values differ per
object type), so a key missing or of the wrong kind stops the node at start-up with its
name, instead of a default that silently differs from the file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from erazem_ros.params import ParameterError
from robustifier.clustering import ClusterParams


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
class RobustifierConfig:
    """Everything in one robustifier's ~ namespace, named as in its YAML file."""

    type: Literal["face", "ring", "cylinder"]  # the object type; also the prefix of the stable ids
    input_topic: str
    output_topic: str
    marker_topic: str
    map_topic: str
    frame_id: str  # the frame every detection must be in (and the outputs are in)
    min_distance: float
    threshold: int
    inlier_distance: float
    merge_distance: float
    max_side_angle_deg: float
    approach_inlier_angle_deg: float
    max_members: int
    ignored_labels: tuple[str, ...]
    turn_rate_scale: float  # rad/s; 0: detections of turns weigh as much as standing ones
    odom_frame: str  # the frames whose tf gives each detection's turn rate
    base_frame: str
    approach_clearance: float
    approach_max_shift: float
    republish_period: float  # s; 0: true positives are sent only on updates
    candidate_topic: str  # "": candidates are not published
    candidate_min_detections: int
    marker_shape: Literal["sphere", "cylinder"]
    marker_size: tuple[float, ...]
    marker_default_rgba: tuple[float, ...]
    show_raw: bool
    raw_marker_size: float
    arrow_size: tuple[float, ...]
    text_height: float

    def __post_init__(self) -> None:
        for name, count in (("marker_size", 3), ("marker_default_rgba", 4), ("arrow_size", 3)):
            values = getattr(self, name)
            if len(values) != count:
                raise ParameterError(
                    f"parameter ~{name} must be a list of {count} numbers, got {list(values)}"
                )
        self.cluster_params()  # a threshold out of range stops the node here, named

    def cluster_params(self) -> ClusterParams:
        """The clusterer's thresholds (angles in radians)."""
        return ClusterParams(
            min_distance=self.min_distance,
            threshold=self.threshold,
            inlier_distance=self.inlier_distance,
            merge_distance=self.merge_distance,
            max_side_angle=math.radians(self.max_side_angle_deg),
            approach_inlier_angle=math.radians(self.approach_inlier_angle_deg),
            max_members=self.max_members,
            ignored_labels=self.ignored_labels,
            turn_rate_scale=self.turn_rate_scale,
        )

    def marker_style(self) -> MarkerStyle:
        return MarkerStyle(
            shape=self.marker_shape,
            size=self.marker_size,
            default_rgba=self.marker_default_rgba,
            raw_size=self.raw_marker_size,
            show_raw=self.show_raw,
            arrow_size=self.arrow_size,
            text_height=self.text_height,
        )
