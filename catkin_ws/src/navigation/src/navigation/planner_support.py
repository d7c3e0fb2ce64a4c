"""The planner node's arithmetic and wording, apart from ROS: scan subsampling, and what to
log when the localiser's confidence changes the live layer."""

from __future__ import annotations

import numpy as np

from erazem_geometry.transforms import transform_points
from navigation.costmap import scan_beams


def subsampled_beams(
    ranges, angle_min: float, angle_increment: float, step: int
) -> tuple[np.ndarray, np.ndarray]:
    """Every `step`-th beam of a scan (at least every one): (ranges, angles)."""
    step = max(int(step), 1)
    ranges = np.asarray(ranges, dtype=float)
    angles = angle_min + angle_increment * np.arange(len(ranges))
    return ranges[::step], angles[::step]


def scan_in_map(sensor_to_map: np.ndarray, scan, step: int, raytrace_range: float):
    """A LaserScan's beams for Costmap.update_from_scan: (sensor origin, beam ends in the map, hit, blind)."""
    ranges, angles = subsampled_beams(scan.ranges, scan.angle_min, scan.angle_increment, step)
    ends, hit, blind = scan_beams(ranges, angles, scan.range_min, scan.range_max, raytrace_range)
    points = transform_points(sensor_to_map, np.column_stack([ends, np.zeros(len(ends))]))
    return (sensor_to_map[0, 3], sensor_to_map[1, 3]), points[:, :2], hit, blind


def live_layer_note(cleared: int | None, unsure: bool, sd: float) -> tuple[bool, str] | None:
    """(is a warning, text) when a localiser estimate cleared live obstacle cells, else None."""
    if cleared is None:
        return None
    if unsure:
        return True, (
            f"planner: the localiser is unsure (position sd {sd:.2f} m): {cleared} live obstacle cells"
            " cleared, no scan marks obstacles until it is sure again"
        )
    return False, f"planner: {cleared} live obstacle cells marked just after relocalising cleared"
