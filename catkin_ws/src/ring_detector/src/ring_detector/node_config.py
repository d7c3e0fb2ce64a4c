"""The ring detector node's parameters (config/ring_detector.yaml documents each), read by
erazem_ros.params.load_config; its `detector` and `view_gate` groups are RingParams and
erazem_geometry.views.ViewGateConfig."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RingNodeConfig:
    """Topics, frames, synchronisation, time-outs and the approach point (units in the names)."""

    rgb_topic: str = "/camera/rgb/image_raw"
    depth_topic: str = "/camera/depth/image_raw"
    camera_info_topic: str = "/camera/depth/camera_info"
    map_topic: str = "/map"
    output_topic: str = "/ring_detections_raw"
    map_frame: str = "map"
    sync_queue_size: int = 5
    sync_slop_s: float = 0.02
    tf_timeout_s: float = 0.2
    tf_cache_s: float = 30.0
    approach_distance_m: float = 0.45
    wall_search_radius_m: float = 0.6
    max_blocked_m: float = 0.35
    max_ring_distance_m: float = 0.75
    robot_radius_m: float = 0.18
    colour_model: str = ""
    colour_skew_s: float = 0.1
    warn_throttle_s: float = 5.0
