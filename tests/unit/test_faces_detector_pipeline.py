"""Face detector without ROS: depth of a face box, pixel to world on a known
camera, and the whole frame pipeline (Haar, localisation, wall normal,
approach point) on a synthetic Kinect frame of a face picture on a wall."""

import math

import cv2
import numpy as np
import pytest

from erazem_geometry.camera import PinholeCamera
from erazem_geometry.grid import FREE, OCCUPIED, OccupancyGrid
from erazem_geometry.transforms import matrix_from_translation_quaternion, normalize_angle
from erazem_world.faces import FACE_PICTURE_SIZE_M, generate_face
from face_detector.augment import picture_corners_px
from face_detector.detection import FaceBox, HaarFaceDetector, HaarParams, face_depth, localise
from face_detector.pipeline import FacePipeline, PipelineParams, classifier_crops

KINECT = PinholeCamera.from_fov(640, 480, math.radians(60.0))
# optical frame (z forward, x right, y down) of a camera at (0, 0, 0.35) looking along +x in map
OPTICAL_IN_MAP = matrix_from_translation_quaternion((0.0, 0.0, 0.35), (-0.5, 0.5, -0.5, 0.5))


def test_face_depth_is_the_median_of_valid_centre_pixels():
    depth = np.full((100, 100), 2.0, np.float32)
    depth[40:60, 40:60] = 1.5
    depth[45:50, 40:60] = np.nan  # holes in the centre are ignored
    depth[50, 50] = 9.0  # and one outlier does not move the median
    box = FaceBox(30, 30, 40, 40)
    assert face_depth(depth, box, 0.5, 0.3) == pytest.approx(1.5)
    depth[:, :] = np.nan
    assert face_depth(depth, box, 0.5, 0.3) is None


def test_pixel_to_world_on_a_known_camera():
    # the optical axis points along map +x, so the image centre at 2 m depth is (2, 0, 0.35)
    centre = FaceBox(300, 220, 40, 40)  # centre pixel (319.5, 239.5)
    point = OPTICAL_IN_MAP[:3, :3] @ localise(centre, 2.0, KINECT) + OPTICAL_IN_MAP[:3, 3]
    np.testing.assert_allclose(point, [2.0, 0.0, 0.35], atol=1e-9)
    # 100 px right of centre at 2 m is 2 * 100 / fx to the right (map -y); 50 px down is lower
    right = FaceBox(400, 270, 40, 40)
    point = OPTICAL_IN_MAP[:3, :3] @ localise(right, 2.0, KINECT) + OPTICAL_IN_MAP[:3, 3]
    np.testing.assert_allclose(point, [2.0, -2.0 * 100 / KINECT.fx, 0.35 - 2.0 * 50 / KINECT.fy], atol=1e-9)


def synthetic_frame(distance: float, yaw_deg: float, seed: int = 11):
    """A 640 x 480 frame of a face picture centred in view on a wall `distance` ahead (+ its depth)."""
    picture = generate_face(seed, size_px=256)
    corners = picture_corners_px(distance, math.radians(yaw_deg), 0.0, KINECT.fx) + [KINECT.cx, KINECT.cy]
    src = np.array([[0, 0], [255, 0], [255, 255], [0, 255]], np.float32)
    homography = cv2.getPerspectiveTransform(src, corners.astype(np.float32))
    frame = np.full((480, 640, 3), 200, np.uint8)
    warped = cv2.warpPerspective(picture, homography, (640, 480))
    mask = cv2.warpPerspective(np.full((256, 256), 255, np.uint8), homography, (640, 480)) > 0
    frame[mask] = warped[mask]
    # planar depth of the picture plane through (0, 0, distance), turned by yaw about the vertical axis
    cols = np.arange(640, dtype=np.float32)
    ray_x = (cols - KINECT.cx) / KINECT.fx
    tan = math.tan(math.radians(yaw_deg))
    depth_row = distance / (1.0 + ray_x * tan)
    depth = np.repeat(depth_row[None, :], 480, axis=0).astype(np.float32)
    return frame, depth


def wall_grid(distance: float) -> OccupancyGrid:
    """A map with a 0.1 m wall whose near surface is `distance` + 0.02 m ahead along +x."""
    res = 0.05
    grid = OccupancyGrid(np.full((120, 120), FREE, np.int8), res, -3.0, -3.0)
    rows, cols = np.mgrid[0:120, 0:120]
    cx, _ = grid.cell_to_world(rows, cols)
    surface = distance + 0.02
    grid.data[(cx >= surface) & (cx <= surface + 0.1)] = OCCUPIED
    return grid


@pytest.mark.parametrize("distance,yaw_deg", [(1.0, 0.0), (1.8, 0.0), (1.5, 30.0)])
def test_pipeline_localises_a_face_and_puts_the_approach_point_in_front(distance, yaw_deg):
    frame, depth = synthetic_frame(distance, yaw_deg)
    pipeline = FacePipeline(HaarFaceDetector(HaarParams()), PipelineParams())
    result = pipeline.process(frame, depth, KINECT, OPTICAL_IN_MAP, wall_grid(distance))
    assert len(result.faces) == 1, f"boxes {result.boxes}, rejected {result.rejected}"
    face = result.faces[0]
    # the picture centre is (distance, 0, 0.35); the Haar box centre sits near it
    assert face.position == pytest.approx([distance, 0.0, 0.35], abs=0.04)
    assert abs(normalize_angle(face.facing_yaw - math.pi)) < math.radians(2.0)
    ax, ay, ayaw = face.approach
    # the wall surface lies at x = distance + 0.02; 0.6 m out towards the camera, looking at the wall
    assert ax == pytest.approx(distance + 0.02 - 0.6, abs=0.04)
    assert ay == pytest.approx(face.position[1], abs=0.05)
    assert ayaw == pytest.approx(0.0, abs=math.radians(2.0))
    assert face.crop.shape[2] == 3 and face.crop.shape[0] >= face.box.h
    assert face.label == "unknown"  # no recogniser given


def test_pipeline_drops_faces_without_depth_or_map():
    frame, depth = synthetic_frame(1.2, 0.0)
    pipeline = FacePipeline(HaarFaceDetector(HaarParams()), PipelineParams())
    result = pipeline.process(frame, np.full_like(depth, np.nan), KINECT, OPTICAL_IN_MAP, wall_grid(1.2))
    assert result.faces == [] and result.rejected == {"no depth": 1}
    result = pipeline.process(frame, depth, KINECT, OPTICAL_IN_MAP, None)
    assert result.faces == [] and result.rejected == {"no map": 1}
    empty = OccupancyGrid(np.zeros((120, 120), np.int8), 0.05, -3.0, -3.0)
    result = pipeline.process(frame, depth, KINECT, OPTICAL_IN_MAP, empty)
    assert result.faces == [] and result.rejected == {"no wall": 1}


def test_a_face_box_above_the_pictures_height_band_is_dropped():
    """gen_1039: a red ring over a 0.6 m wall was a Haar box centred 0.59 m up, trusted as an
    `unknown` face. Pictures hang below the walls' tops (centre 0.35 m); a box centred higher is
    the wall's top edge with what shows above it."""
    frame, depth = synthetic_frame(1.2, 0.0)
    pipeline = FacePipeline(HaarFaceDetector(HaarParams()), PipelineParams())
    raised = OPTICAL_IN_MAP.copy()
    raised[2, 3] += 0.25  # the same view, as if the picture's centre were 0.6 m up
    result = pipeline.process(frame, depth, KINECT, raised, wall_grid(1.2))
    assert result.faces == [] and result.rejected == {"out of the height band": 1}
    assert len(pipeline.process(frame, depth, KINECT, OPTICAL_IN_MAP, wall_grid(1.2)).faces) == 1


def test_haar_parameters_are_checked_and_downscale_keeps_full_resolution_boxes():
    with pytest.raises(ValueError, match="downscale"):
        HaarFaceDetector(HaarParams(downscale=0.0))
    with pytest.raises(ValueError, match="scale_factor"):
        HaarFaceDetector(HaarParams(scale_factor=1.0))
    frame, _ = synthetic_frame(1.0, 0.0)
    full = HaarFaceDetector(HaarParams()).detect(frame)
    half = HaarFaceDetector(HaarParams(downscale=0.5)).detect(frame)
    assert len(full) == 1 and len(half) == 1
    assert half[0].centre == pytest.approx(full[0].centre, abs=6.0)
    assert half[0].w == pytest.approx(full[0].w, rel=0.2)
    edge_px = KINECT.fx * FACE_PICTURE_SIZE_M / 1.0
    assert 0.4 * edge_px < full[0].w < 1.0 * edge_px


def test_classifier_crops_scale_the_haar_box_about_its_centre():
    rgb = np.zeros((100, 100, 3), np.uint8)
    rgb[40:60, 40:60] = 255  # a white 20 px square in a 40 px box centred on it
    shrunk, box, grown = classifier_crops(rgb, FaceBox(30, 30, 40, 40), 40, (0.5, 1.0, 1.5))
    assert shrunk.shape == box.shape == grown.shape == (40, 40, 3)
    assert np.all(shrunk == 255), "half the box edge is the white square itself"
    assert np.count_nonzero(box[..., 0]) == 400 and np.all(box[10:30, 10:30] == 255)
    white = np.count_nonzero(grown[..., 0] > 127)
    assert 150 <= white <= 210, f"1.5 x the box: the square is (20 / 60)^2 of it, {white} px white"


def test_a_small_image_is_enlarged_so_that_a_far_face_is_above_the_cascades_24_px_window():
    with pytest.raises(ValueError, match="min_image_width"):
        HaarFaceDetector(HaarParams(min_image_width=-1))
    # 2.5 m off at 320 x 240 the picture is 28 px, its face under the 24 px window
    frame, _ = synthetic_frame(2.5, 0.0)
    small = cv2.resize(frame, (320, 240), interpolation=cv2.INTER_AREA)
    assert HaarFaceDetector(HaarParams()).detect(small) == []
    boxes = HaarFaceDetector(HaarParams(min_image_width=400)).detect(small)
    assert len(boxes) == 1, boxes
    # boxes come back in the small image's own pixels, around its centre (159.5, 119.5)
    assert boxes[0].centre == pytest.approx((159.5, 119.5), abs=4.0)
    assert 16 <= boxes[0].w <= 24
    # a full-size image is not enlarged: the same boxes with and without the setting
    full = cv2.resize(synthetic_frame(1.0, 0.0)[0], (640, 480))
    assert HaarFaceDetector(HaarParams(min_image_width=400)).detect(full) == HaarFaceDetector(
        HaarParams()
    ).detect(full)
