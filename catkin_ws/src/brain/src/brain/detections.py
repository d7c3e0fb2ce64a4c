"""An erazem_msgs/ObjectDetection as the brain keeps it (message types only, no rospy).

The robustifiers send trusted objects and face candidates, the detectors raw
wells and rings; the brain node hands each message here. A detection that is
not finite or not in the map frame is refused with a ValueError that names it,
so one bad message is logged and dropped instead of sending the robot to NaN.
"""

from __future__ import annotations

import math

from brain.memory import TrustedObject
from brain.sightings import Sighting
from erazem_geometry.messages import pose2d_from_pose
from erazem_msgs.msg import ObjectDetection


def trusted_object(msg: ObjectDetection, frame: str = "map") -> TrustedObject:
    """A detection as memory keeps it; a ValueError for a non-finite one or one in another frame
    (an empty frame counts as `frame`)."""
    if msg.header.frame_id not in ("", frame):
        raise ValueError(f"{msg.type} {msg.id} in frame {msg.header.frame_id!r}, not {frame!r}")
    p, a = msg.object_pose.position, msg.approaching_point_pose.position
    if not all(math.isfinite(v) for v in (p.x, p.y, p.z, a.x, a.y)):
        raise ValueError(
            f"{msg.type} {msg.id} at ({p.x}, {p.y}, {p.z}), approach ({a.x}, {a.y}) is not finite"
        )
    return TrustedObject(
        id=msg.id,
        type=msg.type,
        x=p.x,
        y=p.y,
        z=p.z,
        approach=pose2d_from_pose(msg.approaching_point_pose),
        colour=msg.color,
        label=msg.face_label,
        count=msg.detection_count,
        image=msg.image if msg.image.data else None,
    )


def sighting(msg: ObjectDetection) -> Sighting:
    """A raw well or ring detection as evidence that an object stands where it was trusted;
    a ValueError for one the brain would not trust (it confirms nothing either)."""
    obj = trusted_object(msg)
    return Sighting(msg.header.stamp.to_sec(), obj.type, obj.colour, obj.x, obj.y)
