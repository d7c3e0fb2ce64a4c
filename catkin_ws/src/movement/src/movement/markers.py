"""rviz markers of the exploration tour: one arrow per goal (its heading) and its tour number.

Message types only (no rospy): the node stamps and publishes the array.
"""

from __future__ import annotations

from geometry_msgs.msg import Vector3
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from erazem_geometry.messages import pose_from_xyz_yaw

ARROW_RGBA = (0.1, 0.8, 1.0, 1.0)
VISITED_RGBA = (0.5, 0.5, 0.5, 0.8)
TEXT_RGBA = (1.0, 1.0, 1.0, 1.0)
ARROW_SCALE = (0.35, 0.06, 0.06)  # m: length, shaft and head width
TEXT_HEIGHT_M = 0.18
TEXT_Z_M = 0.3


def exploration_markers(
    goals: list[tuple[float, ...]], visited: set[int], frame_id: str, stamp
) -> MarkerArray:
    """Arrows at each goal's heading (grey once visited in this pass) and "1", "2", ... above them."""
    markers = [Marker(action=Marker.DELETEALL, ns="exploration")]
    markers[0].header.frame_id, markers[0].header.stamp = frame_id, stamp
    for index, (x, y, yaw, *_) in enumerate(goals):
        arrow = Marker(ns="exploration", id=2 * index, type=Marker.ARROW, action=Marker.ADD)
        arrow.pose = pose_from_xyz_yaw(x, y, 0.05, yaw)
        arrow.scale = Vector3(*ARROW_SCALE)
        arrow.color = ColorRGBA(*(VISITED_RGBA if index in visited else ARROW_RGBA))
        text = Marker(ns="exploration", id=2 * index + 1, type=Marker.TEXT_VIEW_FACING, action=Marker.ADD)
        text.pose = pose_from_xyz_yaw(x, y, TEXT_Z_M, 0.0)
        text.scale.z = TEXT_HEIGHT_M
        text.color = ColorRGBA(*TEXT_RGBA)
        text.text = str(index + 1)
        for marker in (arrow, text):
            marker.header.frame_id, marker.header.stamp = frame_id, stamp
            markers.append(marker)
    return MarkerArray(markers=markers)
