"""Rigid transforms, quaternions and planar poses (metres, radians, REP-103).

Quaternions are (x, y, z, w) as in ROS messages. Thin wrappers around
scipy's Rotation so that nodes never hand-roll quaternion maths.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation


def quaternion_from_yaw(yaw: float) -> tuple[float, float, float, float]:
    """Rotation about z by `yaw` as (x, y, z, w)."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """Heading (rotation about z) of a quaternion, in (-pi, pi]."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def normalize_angle(angle: float | np.ndarray) -> float | np.ndarray:
    """Wrap an angle (or array of angles) to (-pi, pi]."""
    wrapped = np.arctan2(np.sin(angle), np.cos(angle))
    return float(wrapped) if np.ndim(wrapped) == 0 else wrapped


TURN_RATE_WINDOW_S = 0.2  # s of base motion before a frame whose heading change gives its turn rate


def turn_rate_between(yaw: float, yaw_before: float, window_s: float = TURN_RATE_WINDOW_S) -> float:
    """|Turn rate| (rad/s) of a base whose heading went from `yaw_before` to `yaw` in `window_s`.

    Perception weighs a frame by it: a depth image stamped off its capture turns what it
    shows by rate x offset."""
    return abs(math.remainder(yaw - yaw_before, math.tau)) / window_s


def matrix_from_translation_quaternion(translation, quaternion) -> np.ndarray:
    """4 x 4 homogeneous matrix from (x, y, z) and (x, y, z, w)."""
    matrix = np.eye(4)
    matrix[:3, :3] = Rotation.from_quat(np.asarray(quaternion, dtype=float)).as_matrix()
    matrix[:3, 3] = np.asarray(translation, dtype=float)
    return matrix


def matrix_from_transform_msg(transform) -> np.ndarray:
    """4 x 4 matrix from a geometry_msgs/Transform (duck-typed, no ROS import)."""
    t, q = transform.translation, transform.rotation
    return matrix_from_translation_quaternion((t.x, t.y, t.z), (q.x, q.y, q.z, q.w))


def matrix_from_pose2d(x: float, y: float, yaw: float) -> np.ndarray:
    """4 x 4 matrix of a planar pose."""
    return matrix_from_translation_quaternion((x, y, 0.0), quaternion_from_yaw(yaw))


def pose2d_from_matrix(matrix: np.ndarray) -> tuple[float, float, float]:
    """(x, y, yaw) of a 4 x 4 matrix (projected onto the floor plane)."""
    return float(matrix[0, 3]), float(matrix[1, 3]), math.atan2(matrix[1, 0], matrix[0, 0])


def transform_points(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Apply a 4 x 4 transform to N x 3 points."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    return points @ matrix[:3, :3].T + matrix[:3, 3]


def quaternion_from_matrix(matrix: np.ndarray) -> tuple[float, float, float, float]:
    """(x, y, z, w) of the rotation part of a 4 x 4 (or 3 x 3) matrix."""
    x, y, z, w = Rotation.from_matrix(np.asarray(matrix)[:3, :3]).as_quat()
    return float(x), float(y), float(z), float(w)
