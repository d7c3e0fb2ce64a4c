"""One RGB-D frame in, localised and recognised faces out (no ROS).

For every Haar box: depth from the box's centre, the pinhole ray to a point
in the optical frame, the camera pose to `map`; then the static map ties the
face to its wall (erazem_geometry.walls: nearest wall cell by BFS, Hough wall
line, normal towards the camera) for its facing direction and an approach
point `approach_distance` out in front of it; finally the crop is embedded
and classified. The node only converts messages and looks up tf.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from erazem_geometry.camera import PinholeCamera
from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.transforms import transform_points
from erazem_geometry.walls import NoWallNearError, anchor_on_wall
from face_detector.augment import crop_square
from face_detector.detection import FaceBox, HaarFaceDetector, face_depth, localise, scale_box
from face_detector.embedding import INPUT_PX, FaceEmbedder
from face_detector.recognition import UNKNOWN_LABEL, FaceRecogniser


@dataclass(frozen=True)
class PipelineParams:
    """Localisation and approach settings (see config/face_detector.yaml)."""

    depth_centre_fraction: float = 0.5
    min_valid_depth_fraction: float = 0.3
    max_distance_m: float = 3.5
    min_height_m: float = 0.1
    max_height_m: float = 0.5
    approach_distance_m: float = 0.6
    wall_search_radius_m: float = 0.6
    wall_patch_radius_m: float = 0.75
    image_padding: float = 0.25  # the published crop extends the box by this fraction on each side


@dataclass
class FaceObservation:
    """One localised face of one frame."""

    box: FaceBox
    depth_m: float
    position: np.ndarray  # x, y, z in map
    facing_yaw: float  # direction the face looks (wall normal towards the camera)
    approach: tuple[float, float, float]  # x, y, yaw (facing the face) in map
    crop: np.ndarray  # RGB uint8, the padded box
    label: str = UNKNOWN_LABEL
    classifier_crops: list[np.ndarray] = field(default_factory=list)  # the embedder's crops of it
    margin: float = float("nan")


@dataclass
class FrameResult:
    """Faces found in a frame and why the other boxes were dropped."""

    faces: list[FaceObservation] = field(default_factory=list)
    boxes: int = 0
    rejected: dict = field(default_factory=dict)

    def reject(self, reason: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1


def classifier_crops(
    rgb: np.ndarray, box: FaceBox, out_px: int = INPUT_PX, scales: tuple = (1.0,)
) -> list[np.ndarray]:
    """The Haar box, scaled about its centre by each of `scales`, at the embedder's input size.

    Scale 1 is what the embedder was trained on (augment.camera_view); the others cover the
    frame-to-frame jitter of Haar's box edge (recognition.NearestViewRecogniser).
    """
    cx, cy = box.x + box.w / 2.0, box.y + box.h / 2.0
    crops = []
    for scale in scales:
        edge = int(round(box.w * scale))
        crops.append(crop_square(rgb, int(round(cx - edge / 2.0)), int(round(cy - edge / 2.0)), edge, out_px))
    return crops


def validate_frame(rgb: np.ndarray, depth: np.ndarray, map_from_camera: np.ndarray) -> None:
    """Raise ValueError naming what is wrong with a frame: the image types and shapes, the camera pose.

    The depth image may be of another size than the colour image (boxes are scaled to it);
    NaN, infinite and non-positive depths are no return (face_depth skips them).
    """
    if rgb.dtype != np.uint8 or rgb.size == 0 or not (rgb.ndim == 2 or (rgb.ndim == 3 and rgb.shape[2] == 3)):
        raise ValueError(f"rgb image must be H x W x 3 (or grey) uint8, got {rgb.shape} {rgb.dtype}")
    if depth.ndim != 2 or depth.size == 0 or not np.issubdtype(depth.dtype, np.floating):
        raise ValueError(f"depth image must be H x W float metres, got {depth.shape} {depth.dtype}")
    if np.shape(map_from_camera) != (4, 4) or not np.all(np.isfinite(map_from_camera)):
        raise ValueError(
            f"camera pose in map must be a finite 4 x 4 matrix, got {np.asarray(map_from_camera).tolist()}"
        )


class FacePipeline:
    """Detector, localiser, wall anchoring and recogniser for one camera."""

    def __init__(
        self,
        detector: HaarFaceDetector,
        params: PipelineParams,
        embedder: FaceEmbedder | None = None,
        recogniser: FaceRecogniser | None = None,
        crop_px: int | None = None,
        crop_scales: tuple | None = None,
    ):
        self.detector = detector
        self.params = params
        self.embedder = embedder
        self.recogniser = recogniser
        self.crop_px = crop_px or (embedder.input_px if embedder is not None else INPUT_PX)
        self.crop_scales = crop_scales or (recogniser.crop_scales if recogniser is not None else (1.0,))

    def process(
        self,
        rgb: np.ndarray,
        depth: np.ndarray,
        camera: PinholeCamera,
        map_from_camera: np.ndarray,
        grid: OccupancyGrid | None,
        classify: bool = True,
    ) -> FrameResult:
        """Faces in one frame; `map_from_camera` is the 4 x 4 pose of the optical frame in map.

        With `classify` False every face is `unknown` and keeps its classifier crops, for a
        throttled embedder elsewhere (face_detector.throttle).
        """
        validate_frame(rgb, depth, map_from_camera)
        p = self.params
        result = FrameResult()
        boxes = self.detector.detect(rgb)
        result.boxes = len(boxes)
        if not boxes:
            return result
        sx, sy = depth.shape[1] / rgb.shape[1], depth.shape[0] / rgb.shape[0]
        viewer = map_from_camera[:2, 3]
        kept: list[tuple[FaceBox, float, np.ndarray, object]] = []
        for box in boxes:
            depth_box = box if (sx, sy) == (1.0, 1.0) else scale_box(box, sx, sy)
            z = face_depth(depth, depth_box, p.depth_centre_fraction, p.min_valid_depth_fraction)
            if z is None:
                result.reject("no depth")
                continue
            if z > p.max_distance_m:
                result.reject("too far")
                continue
            position = transform_points(map_from_camera, localise(box, z, camera)[None, :])[0]
            if not p.min_height_m <= position[2] <= p.max_height_m:
                result.reject("out of the height band")
                continue
            if grid is None:
                result.reject("no map")
                continue
            try:
                anchor = anchor_on_wall(
                    grid,
                    (position[0], position[1]),
                    (viewer[0], viewer[1]),
                    p.wall_search_radius_m,
                    p.wall_patch_radius_m,
                )
            except NoWallNearError:
                result.reject("no wall")
                continue
            kept.append((box, z, position, anchor))
        if not kept:
            return result
        crops = [classifier_crops(rgb, box, self.crop_px, self.crop_scales) for box, *_ in kept]
        labels = self._classify(crops) if classify else [(UNKNOWN_LABEL, float("nan"))] * len(crops)
        for (box, z, position, anchor), (label, margin), face_crops in zip(kept, labels, crops):
            nx, ny = anchor.normal
            approach = (
                anchor.surface_x + p.approach_distance_m * nx,
                anchor.surface_y + p.approach_distance_m * ny,
                math.atan2(-ny, -nx),
            )
            result.faces.append(
                FaceObservation(
                    box=box,
                    depth_m=z,
                    position=position,
                    facing_yaw=anchor.facing_yaw,
                    approach=approach,
                    crop=self._message_crop(rgb, box),
                    label=label,
                    margin=margin,
                    classifier_crops=face_crops,
                )
            )
        return result

    def _message_crop(self, rgb: np.ndarray, box: FaceBox) -> np.ndarray:
        pad = int(round(box.w * self.params.image_padding))
        x0, y0 = max(0, box.x - pad), max(0, box.y - pad)
        x1, y1 = min(rgb.shape[1], box.x + box.w + pad), min(rgb.shape[0], box.y + box.h + pad)
        return np.ascontiguousarray(rgb[y0:y1, x0:x1])

    def _classify(self, crops: list[list[np.ndarray]]) -> list[tuple[str, float]]:
        """(label, margin) per face from its crops."""
        if self.embedder is None or self.recogniser is None:
            return [(UNKNOWN_LABEL, float("nan"))] * len(crops)
        flat = [crop for face_crops in crops for crop in face_crops]
        return self.recogniser.classify(self.embedder.embed(flat), len(self.crop_scales))
