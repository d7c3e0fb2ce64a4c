"""A Kinect v1-like RGB-D camera rendered by PyBullet, and what ROS derives from it.

One render gives the RGB image and the planar depth (metres, from the
z-buffer); depth outside the sensor's range is NaN and, with noise on, gets
the Kinect's error that grows with the square of the distance. `depth_to_scan`
does what depthimage_to_laserscan does; `cloud_array` packs xyz + rgb the way
PCL does. Intrinsics come from `erazem_geometry.camera.PinholeCamera`, the
model the robot's detectors use.
"""

from __future__ import annotations

import dataclasses
import math
import pkgutil
import warnings
from dataclasses import dataclass

import cv2
import numpy as np
import pybullet as pb

from erazem_geometry.camera import PinholeCamera
from erazem_geometry.transforms import transform_points


@dataclass(frozen=True)
class KinectConfig:
    """Sensor model parameters (see config/bridge.yaml for what each means)."""

    width: int = 640
    height: int = 480
    horizontal_fov_deg: float = 60.0
    rate_hz: float = 10.0
    min_range_m: float = 0.45
    max_range_m: float = 8.0
    clip_near_m: float = 0.05
    clip_far_m: float = 12.0
    noise_base_m: float = 1.2e-3
    noise_quadratic: float = 1.9e-3
    noise_reference_m: float = 0.4
    renderer: str = "tiny"
    reuse_still_frames: bool = True


@dataclass(frozen=True)
class Lamp:
    """A ceiling lamp: brightens the floor-plane area around (x, y) with a Gaussian fall-off."""

    x: float
    y: float
    gain: float
    radius_m: float


@dataclass(frozen=True)
class Lighting:
    """Room lighting as a smooth brightness field over the map plus the renderer's light."""

    ambient_gain: float = 0.85
    lamps: tuple = ()
    light_direction: tuple = (2.0, -3.0, 6.0)
    ambient_coefficient: float = 0.6
    diffuse_coefficient: float = 0.45
    specular_coefficient: float = 0.0
    gain_grid_stride: int = 4

    def gain_at(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Brightness multiplier at map positions (same shape as x)."""
        gain = np.full(np.shape(x), self.ambient_gain, dtype=np.float32)
        for lamp in self.lamps:
            d2 = (x - lamp.x) ** 2 + (y - lamp.y) ** 2
            gain += lamp.gain * np.exp(-d2 / (2.0 * lamp.radius_m**2))
        return gain


@dataclass
class Frame:
    """One render: rgb (H x W x 3 uint8), depth (H x W float32 metres, NaN = no return), raw depth."""

    rgb: np.ndarray
    depth: np.ndarray
    raw_depth: np.ndarray


def with_usable_renderer(client: int, config: KinectConfig) -> KinectConfig:
    """`config`, or a copy with TinyRenderer when it asks for EGL and `client` cannot load PyBullet's plugin."""
    if config.renderer != "egl":
        return config
    loader = pkgutil.get_loader("eglRenderer")
    if (
        loader is not None
        and pb.loadPlugin(loader.get_filename(), "_eglRendererPlugin", physicsClientId=client) >= 0
    ):
        return config
    return dataclasses.replace(config, renderer="tiny")


def band_projection(projection: list, height: int, rows: tuple[int, int]) -> list:
    """PyBullet projection matrix that renders only image rows [rows[0], rows[1]) of `projection`.

    An off-centre frustum: normalised device y of the band's top and bottom
    edges is stretched onto [-1, 1], so the band's pixels fall where they fall
    in the full image (TinyRenderer agrees but for a few levels of colour on
    the full frame's middle row and a pixel or two on triangle edges; depth to
    1e-4 m). The matrices are column-major 16-lists.
    """
    first, last = rows
    if not 0 <= first < last <= height:
        raise ValueError(f"image rows {rows} are not a band of a {height}-row image")
    matrix = np.asarray(projection, dtype=float).reshape(4, 4).T
    top, bottom = 1.0 - 2.0 * first / height, 1.0 - 2.0 * last / height
    band = matrix.copy()
    band[1] = (2.0 * matrix[1] - (top + bottom) * matrix[3]) / (top - bottom)
    return band.T.ravel().tolist()


def view_matrix(optical_pose: np.ndarray) -> list:
    """PyBullet view matrix of a camera whose optical frame (z fwd, x right, y down) is `optical_pose`."""
    eye = optical_pose[:3, 3]
    forward = optical_pose[:3, 2]
    up = -optical_pose[:3, 1]
    return pb.computeViewMatrix(eye.tolist(), (eye + forward).tolist(), up.tolist())


def planar_depth(zbuffer: np.ndarray, near: float, far: float) -> np.ndarray:
    """Metric planar depth from an OpenGL z-buffer in [0, 1]."""
    return (far * near / (far - (far - near) * zbuffer)).astype(np.float32)


def depth_noise_sigma(z: np.ndarray, config: KinectConfig) -> np.ndarray:
    """Kinect v1 depth error (1 sigma, metres) at planar depth z."""
    return config.noise_base_m + config.noise_quadratic * (z - config.noise_reference_m) ** 2


class Kinect:
    """Renders RGB-D frames from a PyBullet client with the shared pinhole model."""

    def __init__(
        self, client: int, config: KinectConfig, lighting: Lighting, floor_rgba: tuple, noise: bool, seed: int
    ):
        self.client = client
        self.config = config
        self.lighting = lighting
        self.noise = noise
        self.rng = np.random.default_rng(seed)
        self.camera = PinholeCamera.from_fov(
            config.width, config.height, math.radians(config.horizontal_fov_deg)
        )
        self.projection = pb.computeProjectionMatrixFOV(
            math.degrees(self.camera.vertical_fov),
            config.width / config.height,
            config.clip_near_m,
            config.clip_far_m,
        )
        rows, cols = np.mgrid[0 : config.height, 0 : config.width].astype(np.float32)
        self._ray_x = (cols - self.camera.cx) / self.camera.fx
        self._ray_y = (rows - self.camera.cy) / self.camera.fy
        to_light = np.asarray(lighting.light_direction, dtype=float)
        lambert = max(to_light[2] / np.linalg.norm(to_light), 0.0)
        shade = lighting.ambient_coefficient + lighting.diffuse_coefficient * lambert
        self._floor_rgb = np.clip(255.0 * shade * np.asarray(floor_rgba[:3]), 0, 255).astype(np.uint8)
        self._floor_key: tuple | None = None
        self._noise_buffer = self.rng.standard_normal(2 * config.width * config.height, dtype=np.float32)
        self._floor_depth = np.empty((config.height, config.width), dtype=np.float32)
        self._scene_key: bytes | None = None
        self._rgb = self._raw = None
        self.renders = self.frames = 0
        self.renderer = pb.ER_TINY_RENDERER
        if config.renderer == "egl":
            self.renderer = pb.ER_BULLET_HARDWARE_OPENGL

    def render(self, optical_pose: np.ndarray, scene_key: bytes | None = None) -> Frame:
        """Render from `optical_pose` (4 x 4, map frame), with fresh depth noise.

        `scene_key` describes everything that can move in view (the caller
        builds it: camera pose, arm, rings); when it equals the last frame's,
        the last render is reused (PyBullet's render is most of the bridge's
        CPU, and a robot standing still sees the same scene) and only the
        noise is drawn again.
        """
        if self.needs_render(scene_key):
            self.accept_render(*self.render_clean(optical_pose), scene_key)
        return self.frame()

    def needs_render(self, scene_key: bytes | None) -> bool:
        """Whether a frame of `scene_key` needs a new render (False: the last one can be reused)."""
        if not self.config.reuse_still_frames or scene_key is None or self._rgb is None:
            return True
        return scene_key != self._scene_key

    def accept_render(self, rgb: np.ndarray, raw: np.ndarray, scene_key: bytes | None) -> None:
        """Keep a clean render (from `render_clean`, here or in a render worker) for the next frames."""
        self._rgb, self._raw = rgb, raw
        # shared by every frame that reuses this render: nobody may write into it
        self._rgb.flags.writeable = self._raw.flags.writeable = False
        self._scene_key = scene_key if self.config.reuse_still_frames else None
        self.renders += 1

    def frame(self) -> Frame:
        """A frame of the last accepted render with fresh depth noise and the sensor's range applied."""
        if self._rgb is None:
            raise RuntimeError("Kinect.frame() before any render was accepted")
        cfg = self.config
        depth = self._raw.copy()
        if self.noise:
            depth += self._unit_noise() * depth_noise_sigma(depth, cfg)
        depth[(depth < cfg.min_range_m) | (depth > cfg.max_range_m)] = np.nan
        self.frames += 1
        return Frame(self._rgb, depth, self._raw)

    @property
    def reused(self) -> int:
        """Frames served from an earlier render (nothing in view moved)."""
        return self.frames - self.renders

    def render_clean(self, optical_pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """PyBullet's render with the floor and the room's lighting: (rgb, noise-free planar depth)."""
        return self.shade(*self.render_scene(optical_pose), optical_pose)

    def render_scene(
        self, optical_pose: np.ndarray, rows: tuple[int, int] | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """PyBullet's render alone: (rgb, planar depth) of the bodies, without floor or room lighting.

        `rows` = (first, end) renders only that band of image rows (render workers split a frame).
        """
        cfg = self.config
        first, end = rows or (0, cfg.height)
        height = end - first
        projection = self.projection if rows is None else band_projection(self.projection, cfg.height, rows)
        _, _, rgba, zbuffer, _ = pb.getCameraImage(
            cfg.width,
            height,
            view_matrix(optical_pose),
            projection,
            renderer=self.renderer,
            flags=pb.ER_NO_SEGMENTATION_MASK,
            lightDirection=list(self.lighting.light_direction),
            lightAmbientCoeff=self.lighting.ambient_coefficient,
            lightDiffuseCoeff=self.lighting.diffuse_coefficient,
            lightSpecularCoeff=self.lighting.specular_coefficient,
            physicsClientId=self.client,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(height, cfg.width, 4)[:, :, :3].copy()
        zbuffer = np.asarray(zbuffer, dtype=np.float32).reshape(height, cfg.width)
        return rgb, planar_depth(zbuffer, cfg.clip_near_m, cfg.clip_far_m)

    def shade(
        self, rgb: np.ndarray, raw: np.ndarray, optical_pose: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Add the floor (in place) and the room's lighting to a `render_scene` image: (rgb, planar depth)."""
        self._add_floor(rgb, raw, optical_pose)
        return self._lit(rgb, raw, optical_pose), raw

    def _unit_noise(self) -> np.ndarray:
        """A frame of standard normal noise: a random window into a buffer drawn once (saves a draw per frame)."""
        pixels = self.config.width * self.config.height
        start = int(self.rng.integers(pixels))
        return self._noise_buffer[start : start + pixels].reshape(self.config.height, self.config.width)

    def _add_floor(self, rgb: np.ndarray, depth: np.ndarray, optical_pose: np.ndarray) -> None:
        """Draw the floor plane z = 0 in place where it is nearer than what was rendered.

        Planar depth of the floor along pixel ray r (optical frame, r_z = 1):
        the ray's world z component is R[2] . r, so it meets z = 0 at
        depth = -camera_z / (R[2] . r) when that is positive. The base never
        tilts, so this image only changes with the camera's height and pitch:
        it is cached.
        """
        key = tuple(np.round(optical_pose[2], 9))
        if key != self._floor_key:
            r = optical_pose[2, :3]
            ray_z = r[0] * self._ray_x + r[1] * self._ray_y + r[2]
            with np.errstate(divide="ignore"):
                self._floor_depth = np.where(ray_z < 0.0, -optical_pose[2, 3] / ray_z, np.inf).astype(
                    np.float32
                )
            self._floor_key = key
        nearer = self._floor_depth < depth
        np.copyto(depth, self._floor_depth, where=nearer)
        np.copyto(rgb, self._floor_rgb, where=nearer[:, :, None])

    def _lit(self, rgb: np.ndarray, depth: np.ndarray, optical_pose: np.ndarray) -> np.ndarray:
        """Apply the room's brightness field where each pixel's surface lies (not to the empty background).

        The field is evaluated on every `gain_grid_stride`-th pixel and spread to
        its neighbours unblended, so no brightness bleeds across object edges.
        """
        stride = self.lighting.gain_grid_stride
        rows, cols = np.mgrid[0 : self.config.height : stride, 0 : self.config.width : stride]
        z = depth[rows, cols]
        points = self.camera.pixel_to_point(cols.ravel(), rows.ravel(), z.ravel())
        world = transform_points(optical_pose, points)
        gain = self.lighting.gain_at(world[:, 0], world[:, 1]).reshape(rows.shape)
        gain[z >= 0.999 * self.config.clip_far_m] = 1.0
        gain = cv2.resize(gain, (self.config.width, self.config.height), interpolation=cv2.INTER_NEAREST)
        return cv2.multiply(rgb, cv2.merge([gain, gain, gain]), dtype=cv2.CV_8U)


@dataclass(frozen=True)
class ScanConfig:
    """depthimage_to_laserscan-like settings."""

    band_rows: int = 10
    range_min_m: float = 0.45
    range_max_m: float = 8.0


def scan_angles(camera: PinholeCamera) -> tuple[float, float, float]:
    """(angle_min, angle_max, increment): column 0 (image left) is angle_max, counter-clockwise positive."""
    angle_max = math.atan2(camera.cx, camera.fx)
    angle_min = -math.atan2(camera.width - 1 - camera.cx, camera.fx)
    return angle_min, angle_max, (angle_max - angle_min) / (camera.width - 1)


def depth_to_scan(depth: np.ndarray, camera: PinholeCamera, config: ScanConfig) -> np.ndarray:
    """Laser ranges (angle_min first, equal angle steps) from the rows around the optical centre.

    Per column the median of the band's valid returns, its range measured in the
    camera's x-z plane. depthimage_to_laserscan takes the nearest instead; with
    the Kinect's depth noise the nearest of 11 rows reads about 1.6 sigma short
    (1 cm at 2 m, 4 cm at 4 m), and the localiser then put the robot that much
    ahead of itself (tests/unit/test_bridge_kinect.py). The band sees walls and
    wells, which are vertical, so its rows agree but for the noise. A column with
    no return gets +inf when something lay beyond range_max and NaN otherwise
    (too close). The Kinect reports both as no depth, so a column whose band has
    no return but whose rows below it see the floor in range looks past the end
    of its range (down a corridor longer than range_max): nothing near could
    hide the floor behind it and leave it visible. Without that, the planner
    took a long corridor's far end for an obstacle at range_min ahead.
    """
    centre = int(round(camera.cy))
    half = max(config.band_rows // 2, 0)
    band = depth[max(centre - half, 0) : centre + half + 1, :]
    cols = np.arange(camera.width, dtype=np.float64)
    x_over_z = (cols - camera.cx) / camera.fx
    ranges_2d = band * np.sqrt(1.0 + x_over_z**2)[None, :]
    valid = np.isfinite(ranges_2d) & (ranges_2d >= config.range_min_m) & (ranges_2d <= config.range_max_m)
    with warnings.catch_warnings():  # a column without a valid return is handled below
        warnings.simplefilter("ignore", RuntimeWarning)
        median = np.nanmedian(np.where(valid, ranges_2d, np.nan), axis=0)
    below = depth[centre + half + 1 :, :]
    floor_in_range = (np.isfinite(below) & (below >= config.range_min_m)).any(axis=0)
    far = (np.isfinite(ranges_2d) & (ranges_2d > config.range_max_m)).any(axis=0) | floor_in_range
    ranges = np.where(valid.any(axis=0), median, np.where(far, np.inf, np.nan))
    angle_min, _, increment = scan_angles(camera)
    angles = angle_min + increment * np.arange(camera.width)
    columns = np.clip(np.round(camera.cx - camera.fx * np.tan(angles)).astype(int), 0, camera.width - 1)
    return ranges[columns].astype(np.float32)


CLOUD_DTYPE = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "<f4")])


def cloud_array(depth: np.ndarray, rgb: np.ndarray, camera: PinholeCamera, stride: int) -> np.ndarray:
    """Unorganised NaN-free xyz + rgb points (optical frame), rgb packed as PCL's float of 0x00RRGGBB."""
    points, pixels = camera.depth_image_to_points(depth, stride=stride)
    colour = rgb[pixels[:, 0], pixels[:, 1]].astype(np.uint32)
    packed = (colour[:, 0] << 16) | (colour[:, 1] << 8) | colour[:, 2]
    cloud = np.empty(len(points), dtype=CLOUD_DTYPE)
    cloud["x"], cloud["y"], cloud["z"] = points[:, 0], points[:, 1], points[:, 2]
    cloud["rgb"] = packed.view(np.float32)
    return cloud
