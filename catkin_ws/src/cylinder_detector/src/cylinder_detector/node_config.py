"""The cylinder detector node's parameters (config/cylinder_detector.yaml documents each), read by
erazem_ros.params.load_config; its `detector` and `view_gate` groups are CylinderParams and
erazem_geometry.views.ViewGateConfig."""

from __future__ import annotations

from dataclasses import dataclass

from erazem_ros.detector_config import MapDetectorNodeConfig


@dataclass(frozen=True)
class CylinderNodeConfig(MapDetectorNodeConfig):
    """Besides MapDetectorNodeConfig's: topics and the approach point's search (units in the names)."""

    cloud_topic: str = "/camera/depth/points"
    output_topic: str = "/cylinder_detections_raw"
    approach_distance_m: float = 0.6
    approach_clearance_m: float = 0.22
    max_push_m: float = 0.5
    approach_min_obstacle_points: int = 5
    approach_turn_step_deg: float = 30.0
    approach_max_turn_deg: float = 90.0
