"""What the ring and cylinder detector nodes' parameters have in common (each node's
config/*.yaml documents them): the map they place objects in, the tf look-ups, the colour
model and how often a warning repeats. Each node's own config subclasses it."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class MapDetectorNodeConfig:
    """Frames, tf and warning settings of a node that puts objects into the map (units in the names)."""

    map_topic: str = "/map"
    map_frame: str = "map"
    tf_timeout_s: float = 0.2
    tf_cache_s: float = 30.0
    colour_model: str = ""
    warn_throttle_s: float = 5.0
