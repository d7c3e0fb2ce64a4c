"""The cylinder detector node's parameters (config/cylinder_detector.yaml documents each), read by
erazem_ros.params.load_config; its `detector` and `view_gate` groups are CylinderParams and
erazem_geometry.views.ViewGateConfig."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class CylinderNodeConfig:
    """Topics, frames, time-outs and the approach point's search (units in the names)."""

    cloud_topic: str = "/camera/depth/points"
    map_topic: str = "/map"
    output_topic: str = "/cylinder_detections_raw"
    map_frame: str = "map"
    tf_timeout_s: float = 0.2
    tf_cache_s: float = 30.0
    approach_distance_m: float = 0.6
    approach_clearance_m: float = 0.22
    max_push_m: float = 0.5
    approach_min_obstacle_points: int = 5
    approach_turn_step_deg: float = 30.0
    approach_max_turn_deg: float = 90.0
    colour_model: str = ""
    warn_throttle_s: float = 5.0
