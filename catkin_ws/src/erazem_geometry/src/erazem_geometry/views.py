"""Skip detector work on frames whose view barely changed.

The Kinect delivers 10 frames a second; while the robot stands still (talking,
using the arm) or creeps, consecutive frames show the same scene, and running
a detector on each only repeats the same detections. A `ViewChangeGate` lets a
frame through when the camera has moved `min_translation` or turned
`min_rotation` since the last frame it let through, or when `max_period` has
passed (so a person walking into a still view, or a detector that missed a
frame, is still seen within that time). Driving at 0.3 m/s with the defaults
(5 cm, 0.05 rad, 1 s) about every other frame passes; turning on the spot
every frame passes; standing still one frame a second.

`image_shift_px` measures how far and which way the camera's motion moves a point
across the image, for detectors that must not trust colour sampled while RGB and depth may
be out of step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from erazem_geometry.camera import PinholeCamera


@dataclass(frozen=True)
class ViewGateConfig:
    """Thresholds of the gate; all zero lets every frame through."""

    min_translation: float = 0.05  # m the camera moved since the last frame let through
    min_rotation: float = 0.05  # rad it turned since then
    max_period: float = 1.0  # s after which a frame passes anyway

    def __post_init__(self) -> None:
        if min(self.min_translation, self.min_rotation, self.max_period) < 0.0:
            raise ValueError(f"view gate thresholds must be non-negative, got {self}")


def rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle (rad) of the rotation between the 3 x 3 rotation parts of two 4 x 4 poses."""
    relative = a[:3, :3].T @ b[:3, :3]
    return math.acos(float(np.clip((np.trace(relative) - 1.0) / 2.0, -1.0, 1.0)))


class ViewChangeGate:
    """Decides per frame (stamp, camera pose) whether a detector should run on it."""

    def __init__(self, config: ViewGateConfig):
        self.config = config
        self.last_stamp: float | None = None
        self.last_pose: np.ndarray | None = None
        self.admitted = 0
        self.skipped = 0

    def admit(self, stamp: float, camera_pose: np.ndarray) -> bool:
        """True when the frame should be processed (and it becomes the reference)."""
        cfg = self.config
        passes = (
            self.last_pose is None
            or stamp < self.last_stamp  # time went back (a restarted simulator): start again
            or stamp - self.last_stamp >= cfg.max_period
            or float(np.linalg.norm(camera_pose[:3, 3] - self.last_pose[:3, 3])) >= cfg.min_translation
            or rotation_angle(self.last_pose, camera_pose) >= cfg.min_rotation
        )
        if passes:
            self.last_stamp, self.last_pose = stamp, np.array(camera_pose, dtype=float)
            self.admitted += 1
        else:
            self.skipped += 1
        return passes

    def summary(self) -> str:
        """One line for a node's shutdown log."""
        total = self.admitted + self.skipped
        share = 100.0 * self.admitted / total if total else 0.0
        return f"{self.admitted} of {total} frames processed ({share:.0f}%), the others showed the same view"


def image_shift_px(
    camera: PinholeCamera, point_map: np.ndarray, camera_pose: np.ndarray, earlier_pose: np.ndarray
) -> tuple[float, float, float]:
    """(du, dv, depth): the pixels a map point moved in the image from `earlier_pose` to
    `camera_pose` (4 x 4 poses of the optical frame in map), and its depth (m, the nearer of the
    two). Infinite when the point is behind either pose.

    Over an interval as long as the worst timing error between an RGB image and the depth image
    it is paired with, this is how far, and in which direction, the colour sampled at the
    point's depth pixels can lie off the object.
    """
    point = np.append(np.asarray(point_map, dtype=float)[:3], 1.0)
    pixels = []
    depth = math.inf
    for pose in (camera_pose, earlier_pose):
        in_camera = (np.linalg.inv(pose) @ point)[:3]
        u, v = camera.project(in_camera)
        if not (math.isfinite(u[0]) and math.isfinite(v[0])):
            return math.inf, math.inf, math.inf
        pixels.append((float(u[0]), float(v[0])))
        depth = min(depth, float(in_camera[2]))
    return pixels[0][0] - pixels[1][0], pixels[0][1] - pixels[1][1], depth
