"""The one place that fills an erazem_msgs/ObjectDetection (face, ring and cylinder detectors,
robustifiers): every detector passes what it found and gets the message, so its fields
are filled the same way everywhere.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from cv_bridge import CvBridge

from erazem_geometry.messages import pose_from_xyz_yaw
from erazem_msgs.msg import ObjectDetection

_BRIDGE = CvBridge()


def crop_msg(crop: np.ndarray, header=None):
    """A detection's picture (an rgb8 crop) as a sensor_msgs/Image, with `header` when given."""
    msg = _BRIDGE.cv2_to_imgmsg(np.ascontiguousarray(crop), encoding="rgb8")
    if header is not None:
        msg.header = header
    return msg


def detection_msg(
    stamp,
    frame_id: str,
    detection_id: str,
    kind: str,
    position: Sequence[float],
    yaw: float = 0.0,
    approach: Sequence[float] | None = None,
    *,
    face_label: str = "",
    colour: str = "",
    image=None,
    detection_count: int = 1,
) -> ObjectDetection:
    """An ObjectDetection of `kind` ("face", "ring", "cylinder") stamped `stamp` (a rospy.Time),
    at `position` (x, y, z in `frame_id`) turned `yaw`, with its approach point (x, y, yaw)."""
    msg = ObjectDetection()
    msg.header.stamp, msg.header.frame_id = stamp, frame_id
    msg.id = detection_id
    msg.type = kind
    x, y, z = (float(v) for v in position)
    msg.object_pose = pose_from_xyz_yaw(x, y, z, yaw)
    if approach is not None:
        ax, ay, ayaw = (float(v) for v in approach)
        msg.approaching_point_pose = pose_from_xyz_yaw(ax, ay, 0.0, ayaw)
    msg.face_label = face_label
    msg.color = colour
    if image is not None:
        msg.image = image
    msg.detection_count = int(detection_count)
    return msg
