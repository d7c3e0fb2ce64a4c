"""The ring detector node's parameters (config/ring_detector.yaml documents each), read by
erazem_ros.params.load_config; its `detector` and `view_gate` groups are RingParams and
erazem_geometry.views.ViewGateConfig."""

from __future__ import annotations

from dataclasses import dataclass

from erazem_ros.detector_config import MapDetectorNodeConfig


@dataclass(frozen=True)
class RingNodeConfig(MapDetectorNodeConfig):
    """Besides MapDetectorNodeConfig's: topics, synchronisation and the approach point (units in the names)."""

    rgb_topic: str = "/camera/rgb/image_raw"
    depth_topic: str = "/camera/depth/image_raw"
    camera_info_topic: str = "/camera/depth/camera_info"
    output_topic: str = "/ring_detections_raw"
    sync_queue_size: int = 5
    sync_slop_s: float = 0.02
    approach_distance_m: float = 0.45
    wall_search_radius_m: float = 0.6
    max_blocked_m: float = 0.35
    max_ring_distance_m: float = 0.75
    robot_radius_m: float = 0.18
    colour_skew_s: float = 0.1
