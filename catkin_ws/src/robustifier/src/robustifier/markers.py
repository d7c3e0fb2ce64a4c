"""What the robustifier draws for rviz: colours of the labels and the marker text.

Kept out of the node so that the look of the markers is one table, not
numbers scattered through message code.
"""

from __future__ import annotations

from erazem_world.world import DISPLAY_RGB
from robustifier.clustering import TrackedObject

# RGBA of each colour label of the project (ARCHITECTURE.md section 4), opaque.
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
