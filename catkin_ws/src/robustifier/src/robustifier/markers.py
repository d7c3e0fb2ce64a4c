"""What the robustifier draws for rviz: each trusted object, its approach arrow and label, and
every raw detection (inliers in the object's colour, outliers grey).

Kept out of the node so that the look of the markers is one table and one
function, not numbers scattered through the node; the node only stamps and
publishes the MarkerArray.
"""

from __future__ import annotations

from collections.abc import Callable

from geometry_msgs.msg import Point
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

from erazem_geometry.messages import pose_from_xyz_yaw
from erazem_world.world import DISPLAY_RGB
from robustifier.clustering import ObjectClusterer, TrackedObject
from robustifier.settings import MarkerStyle

MARKER_SHAPES = {"sphere": Marker.SPHERE, "cylinder": Marker.CYLINDER}

# RGBA of each colour label of the project (docs/contract.md), opaque.
LABEL_RGBA: dict[str, tuple[float, float, float, float]] = {
    label: (*rgb, 1.0) for label, rgb in DISPLAY_RGB.items()
}
OUTLIER_RGBA = (0.5, 0.5, 0.5, 0.6)  # raw detections rejected as outliers
APPROACH_RGBA = (1.0, 0.6, 0.0, 1.0)  # approach-point arrows
TEXT_RGBA = (1.0, 1.0, 1.0, 1.0)


def object_rgba(
    obj: TrackedObject, default: tuple[float, float, float, float]
) -> tuple[float, float, float, float]:
    """The object's colour label as RGBA, or `default` for objects without one (faces)."""
    return LABEL_RGBA.get(obj.color, default)


def object_text(obj: TrackedObject) -> str:
    """Marker label: id, the winning colour or face label, and the inlier count."""
    label = obj.face_label or obj.color or "?"
    return f"{obj.object_id} {label} x{obj.inlier_count}"


def marker_number(object_id: str) -> int:
    """The numeric part of a stable id ("ring-3" -> 3), used as the rviz marker id."""
    return int(object_id.rsplit("-", 1)[1])


def _rgba(values) -> ColorRGBA:
    return ColorRGBA(*[float(v) for v in values])


def _marker(frame_id: str, ns: str, number: int, kind: int) -> Marker:
    marker = Marker()
    marker.header.frame_id = frame_id
    marker.ns, marker.id, marker.type, marker.action = ns, number, kind, Marker.ADD
    marker.pose.orientation.w = 1.0
    return marker


def object_markers(
    object_type: str,
    frame_id: str,
    style: MarkerStyle,
    clusterer: ObjectClusterer,
    approach_of: Callable[[TrackedObject], tuple[float, float, float]],
) -> MarkerArray:
    """A DELETEALL, then body, approach arrow and label per true positive, then the raw detections."""
    clear = Marker()
    clear.action = Marker.DELETEALL
    markers = [clear]
    for obj in clusterer.true_positives:
        number = marker_number(obj.object_id)
        x, y, z = (float(v) for v in obj.position)
        body = _marker(frame_id, f"{object_type}s", number, MARKER_SHAPES[style.shape])
        body.pose.position = Point(x, y, z)
        body.scale.x, body.scale.y, body.scale.z = style.size
        body.color = _rgba(object_rgba(obj, style.default_rgba))
        arrow = _marker(frame_id, f"{object_type}_approach", number, Marker.ARROW)
        ax, ay, ayaw = approach_of(obj)
        arrow.pose = pose_from_xyz_yaw(ax, ay, 0.0, ayaw)
        arrow.scale.x, arrow.scale.y, arrow.scale.z = style.arrow_size
        arrow.color = _rgba(APPROACH_RGBA)
        text = _marker(frame_id, f"{object_type}_labels", number, Marker.TEXT_VIEW_FACING)
        text.pose.position = Point(x, y, z + style.size[2])
        text.scale.z = style.text_height
        text.color = _rgba(TEXT_RGBA)
        text.text = object_text(obj)
        markers += [body, arrow, text]
    if style.show_raw:
        raw = _marker(frame_id, f"{object_type}_raw", 0, Marker.SPHERE_LIST)
        raw.scale.x = raw.scale.y = raw.scale.z = style.raw_size
        for obj in clusterer.objects:
            colour = _rgba(object_rgba(obj, style.default_rgba))
            for detection, inlier in zip(obj.members, obj.inliers):
                raw.points.append(Point(*detection.position))
                raw.colors.append(colour if inlier else _rgba(OUTLIER_RGBA))
        if raw.points:
            markers.append(raw)
    return MarkerArray(markers=markers)
