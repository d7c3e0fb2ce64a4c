"""Pinhole camera model shared by the simulator and every detector.

One model for both sides means the simulator's rendering, its `camera_info`
and the robot's pixel-to-ray maths cannot drift apart. Optical frame
convention (REP-103): z forward, x right, y down. Depth is planar z, as in a
ROS `32FC1` depth image.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PinholeCamera:
    """Intrinsics of an undistorted pinhole camera (pixels)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @classmethod
    def from_fov(cls, width: int, height: int, horizontal_fov_rad: float) -> PinholeCamera:
        """Square pixels, principal point at the image centre (as PyBullet renders).

        Pixel centres sit at integer coordinates (the OpenCV / image_geometry
        convention), so the centre of a W-pixel-wide image is u = (W - 1) / 2.
        """
        if width <= 0 or height <= 0:
            raise ValueError(f"image size must be positive, got {width}x{height}")
        if not 0.0 < horizontal_fov_rad < math.pi:
            raise ValueError(f"horizontal FOV must be in (0, pi) rad, got {horizontal_fov_rad}")
        focal = (width / 2.0) / math.tan(horizontal_fov_rad / 2.0)
        return cls(width, height, focal, focal, (width - 1) / 2.0, (height - 1) / 2.0)

    @classmethod
    def from_camera_info(cls, info) -> PinholeCamera:
        """From a sensor_msgs/CameraInfo (duck-typed: needs width, height, K)."""
        k = list(info.K)
        if len(k) != 9 or k[0] <= 0 or k[4] <= 0:
            raise ValueError(f"camera_info has an invalid K matrix: {k}")
        return cls(int(info.width), int(info.height), float(k[0]), float(k[4]), float(k[2]), float(k[5]))

    @property
    def horizontal_fov(self) -> float:
        return 2.0 * math.atan(self.width / (2.0 * self.fx))

    @property
    def vertical_fov(self) -> float:
        return 2.0 * math.atan(self.height / (2.0 * self.fy))

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def P(self) -> np.ndarray:
        return np.hstack([self.K, np.zeros((3, 1))])

    def scaled(self, factor: float) -> PinholeCamera:
        """The same camera on an image resized by `factor` (e.g. 0.5 for half size)."""
        return PinholeCamera(
            int(round(self.width * factor)),
            int(round(self.height * factor)),
            self.fx * factor,
            self.fy * factor,
            (self.cx + 0.5) * factor - 0.5,
            (self.cy + 0.5) * factor - 0.5,
        )

    def pixel_to_ray(self, u: np.ndarray | float, v: np.ndarray | float) -> np.ndarray:
        """Ray directions through pixel positions, scaled so that z = 1 (N x 3)."""
        u = np.atleast_1d(np.asarray(u, dtype=float))
        v = np.atleast_1d(np.asarray(v, dtype=float))
        return np.stack([(u - self.cx) / self.fx, (v - self.cy) / self.fy, np.ones_like(u)], axis=-1)

    def pixel_to_point(
        self, u: np.ndarray | float, v: np.ndarray | float, depth: np.ndarray | float
    ) -> np.ndarray:
        """3-D points in the optical frame from pixels and planar depths (N x 3)."""
        depth = np.atleast_1d(np.asarray(depth, dtype=float))
        return self.pixel_to_ray(u, v) * depth[..., None]

    def project(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates (u, v) of optical-frame points (N x 3); NaN behind the camera."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        z = points[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = np.where(z > 0, self.fx * points[:, 0] / z + self.cx, np.nan)
            v = np.where(z > 0, self.fy * points[:, 1] / z + self.cy, np.nan)
        return u, v

    def depth_image_to_points(self, depth: np.ndarray, stride: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """All finite depth pixels as optical-frame points.

        Returns (points N x 3, pixel indices N x 2 as (row, col)); NaN and
        non-positive depths are dropped.
        """
        if depth.shape != (self.height, self.width):
            raise ValueError(
                f"depth image is {depth.shape[1]}x{depth.shape[0]}, camera is {self.width}x{self.height}"
            )
        rows, cols = np.mgrid[0 : self.height : stride, 0 : self.width : stride]
        z = depth[rows, cols]
        valid = np.isfinite(z) & (z > 0)
        rows, cols, z = rows[valid], cols[valid], z[valid]
        return self.pixel_to_point(cols, rows, z), np.stack([rows, cols], axis=-1)
