"""Bad input (issue 15, Faults): malformed world and map files, NaN and inf in images, depth and
clouds, empty and huge clouds, images of the wrong size or encoding, messages in an unknown frame,
torn model files, a NaN pose. Each gives a clear error or a throttled warning that names the
problem, or is ignored with the right answer still found; the node keeps running.

The algorithm libraries are called directly; where only a node converts or checks a message, the
node's own callback is run on an object built without its __init__ (no ROS master). Scenes come
from the detectors' own unit tests (their renderers and ray casters)."""

from __future__ import annotations

import importlib.util
import math
import pickle
import time
from dataclasses import dataclass
from types import SimpleNamespace

import cv2
import numpy as np
import pytest
import rospy
import rospy.rostime
import test_cylinders_detector as cylinders
import test_faces_detector_pipeline as faces
import test_nav_planning as nav_maps
import test_rings_detector as rings
import tf2_ros
import yaml
from cv_bridge import CvBridge
from geometry_msgs.msg import PoseWithCovarianceStamped, TransformStamped, Twist
from sensor_msgs.msg import CameraInfo, Image, PointCloud2, PointField

from brain.memory import Memory
from cylinder_detector.detector import CylinderParams, cloud_arrays, detect_cylinders
from erazem_geometry.camera import PinholeCamera
from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.images import ImageMessageError, depth_from_msg, rgb_from_msg
from erazem_geometry.transforms import quaternion_from_matrix
from erazem_geometry.views import ViewChangeGate, ViewGateConfig
from erazem_msgs.msg import ObjectDetection
from erazem_world import WorldError, load_world
from erazem_world.faces import generate_face
from face_detector.detection import HaarFaceDetector, HaarParams
from face_detector.embedding import DEFAULT_MODEL_PATH, FaceEmbedder, ModelFileError, load_network
from face_detector.pipeline import FacePipeline, PipelineParams
from face_detector.recognition import NearestViewSettings, load_or_train
from movement.fine_approach import DRIVE, TURN_TO_ORIENTATION, FineApproach, FineApproachConfig
from navigation.costmap import Costmap, CostmapConfig
from navigation.global_planner import GlobalPlanner, PlannerConfig
from navigation.local_controller import ControllerConfig, LocalController
from navigation.map_io import MapFileError, load_map_yaml
from ring_detector.detector import RingParams, detect_rings
from support import REPO_ROOT

BAD_DEPTHS = [np.nan, np.inf, -np.inf, 0.0, -1.0]
BRIDGE = CvBridge()


@pytest.fixture(autouse=True)
def ros_time():
    """rospy's time (tf2's timeouts) needs init_node or this switch."""
    rospy.rostime.set_rostime_initialized(True)
    yield
    rospy.rostime.set_rostime_initialized(False)


@pytest.fixture
def warnings_logged(monkeypatch):
    """What the nodes log with rospy.logwarn_throttle / rospy.logwarn (the messages)."""
    logged: list[str] = []
    monkeypatch.setattr(
        rospy, "logwarn_throttle", lambda _period, text, *a: logged.append(text % a if a else text)
    )
    monkeypatch.setattr(rospy, "logwarn", lambda text, *a: logged.append(text % a if a else text))
    return logged


def load_node(package: str, name: str):
    """A node script as a module (its main() does not run)."""
    path = REPO_ROOT / "catkin_ws/src" / package / "nodes" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"bad_input_node_{name}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def bare(cls, **attributes):
    """An instance of a node class without its __init__ (which needs a master), with `attributes`."""
    node = object.__new__(cls)
    for key, value in attributes.items():
        setattr(node, key, value)
    return node


def image_msg(encoding: str, height: int, width: int, data: bytes, step: int, frame: str = "camera") -> Image:
    msg = Image(encoding=encoding, height=height, width=width, step=step, data=data)
    msg.header.frame_id = frame
    msg.header.stamp = rospy.Time(10.0)
    return msg


def tf_buffer_with(parent: str, child: str, matrix: np.ndarray) -> tf2_ros.Buffer:
    """A tf buffer (no master) that knows one static transform."""
    buffer = tf2_ros.Buffer(debug=False)
    t = TransformStamped()
    t.header.frame_id, t.child_frame_id = parent, child
    t.transform.translation.x, t.transform.translation.y, t.transform.translation.z = matrix[:3, 3]
    q = quaternion_from_matrix(matrix)
    t.transform.rotation.x, t.transform.rotation.y, t.transform.rotation.z, t.transform.rotation.w = q
    buffer.set_transform_static(t, "test")
    return buffer


# ---- world files ---------------------------------------------------------------------------------


def test_world_files_that_are_not_worlds_are_named(tmp_path):
    (tmp_path / "text.yaml").write_text("just a sentence about a world\n")
    (tmp_path / "empty.yaml").write_text("")
    (tmp_path / "binary.yaml").write_bytes(b"\xff\xfe\x00\x81\x9c torn")
    (tmp_path / "folder.yaml").mkdir()
    expected = {
        "text.yaml": ("<file>", "must be a mapping, got str"),
        "empty.yaml": ("<file>", "must be a mapping, got NoneType"),
        "binary.yaml": ("<file>", "not UTF-8 text"),
        "folder.yaml": ("<file>", "is not a file"),
    }
    for name, (key, problem) in expected.items():
        with pytest.raises(WorldError) as info:
            load_world(tmp_path / name)
        assert info.value.source == str(tmp_path / name) and str(tmp_path / name) in str(info.value)
        assert info.value.key == key and problem in info.value.problem, str(info.value)


def _world_with_face_image(tmp_path, image):
    """The default world with Gargamel's face given as `image`; (its path, the key of that image)."""
    data = yaml.safe_load((REPO_ROOT / "worlds/default.yaml").read_text())
    gargamel = next(i for i, person in enumerate(data["people"]) if person["role"] == "gargamel")
    data["people"][gargamel]["face"] = {"image": image}
    path = tmp_path / "w.yaml"
    path.write_text(yaml.safe_dump(data))
    return path, f"people[{gargamel}].face.image"


def test_a_torn_face_picture_or_a_picture_that_is_no_file_name_is_named_with_its_key(tmp_path):
    good = cv2.imencode(".png", np.full((64, 48, 3), 120, np.uint8))[1].tobytes()
    (tmp_path / "torn.png").write_bytes(good[: len(good) // 2])
    path, key = _world_with_face_image(tmp_path, "torn.png")
    with pytest.raises(WorldError) as info:
        load_world(path)
    assert info.value.key == key and "cannot read image" in info.value.problem
    assert str(tmp_path / "torn.png") in info.value.problem
    path, key = _world_with_face_image(tmp_path, ["a.png"])
    with pytest.raises(WorldError) as info:
        load_world(path)
    assert info.value.key == key and "must be a file name, got ['a.png']" in info.value.problem
    (tmp_path / "whole.png").write_bytes(good)  # the same picture whole is accepted
    path, _ = _world_with_face_image(tmp_path, "whole.png")
    assert load_world(path).gargamel.face.image == (tmp_path / "whole.png").resolve()


# ---- map files and map messages ------------------------------------------------------------------

MAP_YAML = "image: {image}\nresolution: {res}\norigin: {origin}\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"


def _pgm(tmp_path, name: str = "m.pgm") -> bytes:
    image = np.full((60, 80), 254, np.uint8)
    image[10:20, 10:30] = 0
    cv2.imwrite(str(tmp_path / name), image)
    return (tmp_path / name).read_bytes()


@pytest.mark.parametrize(
    "case,problem",
    [
        ("torn pgm", "cannot read image"),
        ("header only", "cannot read image"),
        ("empty pgm", "cannot read image"),
        ("binary yaml", "not UTF-8 text"),
        ("image a list", "image must be a file name, got ['m.pgm']"),
        ("nan origin", "origin must be a finite number, got nan"),
        ("inf resolution", "resolution must be a finite number, got inf"),
        ("missing image", "image file not found"),
    ],
)
def test_bad_map_files_name_the_file_and_the_problem(tmp_path, case, problem):
    whole = _pgm(tmp_path)
    fields = {"image": "m.pgm", "res": "0.05", "origin": "[0.0, 0.0, 0.0]"}
    if case == "torn pgm":
        (tmp_path / "m.pgm").write_bytes(whole[: len(whole) // 2])
    elif case == "header only":
        (tmp_path / "m.pgm").write_bytes(whole[:14])
    elif case == "empty pgm":
        (tmp_path / "m.pgm").write_bytes(b"")
    elif case == "image a list":
        fields["image"] = "[m.pgm]"
    elif case == "nan origin":
        fields["origin"] = "[0.0, .nan, 0.0]"
    elif case == "inf resolution":
        fields["res"] = ".inf"
    elif case == "missing image":
        fields["image"] = "gone.pgm"
    path = tmp_path / "m.yaml"
    if case == "binary yaml":
        path.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe")
    else:
        path.write_text(MAP_YAML.format(**fields))
    with pytest.raises(MapFileError) as info:
        load_map_yaml(path)
    assert str(path) in str(info.value) and problem in str(info.value), str(info.value)


def test_the_whole_pgm_still_loads(tmp_path):
    _pgm(tmp_path)
    (tmp_path / "m.yaml").write_text(MAP_YAML.format(image="m.pgm", res="0.05", origin="[-1.0, 0.0, 0.0]"))
    grid = load_map_yaml(tmp_path / "m.yaml")
    assert grid.data.shape == (60, 80) and int((grid.data == 100).sum()) == 200 and grid.origin_x == -1.0


def test_a_map_message_with_a_nan_origin_or_torn_data_is_refused_by_name():
    from geometry_msgs.msg import Pose
    from nav_msgs.msg import OccupancyGrid as OccupancyGridMsg

    msg = OccupancyGridMsg()
    msg.info.width, msg.info.height, msg.info.resolution = 4, 3, 0.05
    msg.info.origin = Pose()
    msg.info.origin.orientation.w = 1.0
    msg.data = [0] * 12
    assert OccupancyGrid.from_msg(msg).data.shape == (3, 4)
    msg.info.origin.position.y = float("nan")
    with pytest.raises(ValueError, match=r"map origin \(x, y, yaw\) must be finite"):
        OccupancyGrid.from_msg(msg)
    msg.info.origin.position.y = 0.0
    msg.data = [0] * 11
    with pytest.raises(ValueError, match="map data has 11 cells, info says 4x3"):
        OccupancyGrid.from_msg(msg)


# ---- image messages (the detectors' conversion) ---------------------------------------------------


def test_rgb_and_depth_messages_convert_like_cv_bridge_and_16uc1_millimetres_become_metres():
    rng = np.random.default_rng(3)
    rgb = rng.integers(0, 256, (6, 8, 3), dtype=np.uint8)
    for encoding in ("rgb8", "bgr8"):
        msg = BRIDGE.cv2_to_imgmsg(rgb, encoding)
        np.testing.assert_array_equal(rgb_from_msg(msg), BRIDGE.imgmsg_to_cv2(msg, "rgb8"))
    np.testing.assert_array_equal(rgb_from_msg(BRIDGE.cv2_to_imgmsg(rgb, "bgr8")), rgb[:, :, ::-1])
    depth = rng.uniform(0.5, 4.0, (6, 8)).astype(np.float32)
    depth[2, 3] = np.nan
    np.testing.assert_array_equal(depth_from_msg(BRIDGE.cv2_to_imgmsg(depth, "32FC1")), depth)
    big = image_msg("32FC1", 6, 8, depth.astype(">f4").tobytes(), 32)
    big.is_bigendian = 1
    np.testing.assert_array_equal(depth_from_msg(big), depth)
    padded = image_msg("32FC1", 6, 8, np.pad(depth, ((0, 0), (0, 2))).tobytes(), 40)  # row padding
    np.testing.assert_array_equal(depth_from_msg(padded), depth)
    millimetres = np.array([[0, 1500], [800, 65535]], np.uint16)
    metres = depth_from_msg(BRIDGE.cv2_to_imgmsg(millimetres, "16UC1"))
    assert metres.dtype == np.float32 and np.isnan(metres[0, 0])
    np.testing.assert_allclose(metres[[0, 1, 1], [1, 0, 1]], [1.5, 0.8, 65.535])


@pytest.mark.parametrize(
    "convert,msg,problem",
    [
        (
            rgb_from_msg,
            image_msg("mono16", 4, 4, bytes(32), 8),
            "rgb image has encoding 'mono16', expected one of rgb8, bgr8",
        ),
        (rgb_from_msg, image_msg("32FC1", 4, 4, bytes(64), 16), "rgb image has encoding '32FC1'"),
        (
            depth_from_msg,
            image_msg("mono16", 4, 4, bytes(32), 8),
            "depth image has encoding 'mono16', expected one of 32FC1, 16UC1",
        ),
        (depth_from_msg, image_msg("bgr8", 4, 4, bytes(48), 12), "depth image has encoding 'bgr8'"),
        (rgb_from_msg, image_msg("rgb8", 4, 4, bytes(47), 12), "rgb image holds 47 bytes, 4x4 rgb8 needs 48"),
        (
            depth_from_msg,
            image_msg("32FC1", 4, 4, bytes(64), 12),
            "depth image step 12 is shorter than a 4-pixel 32FC1 row",
        ),
        (rgb_from_msg, image_msg("rgb8", 0, 640, b"", 1920), "rgb image is empty (640x0)"),
    ],
)
def test_wrong_encodings_and_torn_images_raise_naming_the_problem(convert, msg, problem):
    with pytest.raises(ImageMessageError) as info:
        convert(msg)
    assert problem in str(info.value)


# ---- ring detector -----------------------------------------------------------------------------


@pytest.mark.parametrize("bad", BAD_DEPTHS, ids=["nan", "inf", "-inf", "zero", "negative"])
def test_ring_found_within_2_cm_with_30_percent_bad_depth(bad):
    centre, objects, boxes = rings.ring_scene(1.8, bearing_deg=8.0)
    pose = rings.camera_pose()
    rgb, depth = rings.render(objects, pose, boxes, noise_m=0.004)
    depth[np.random.default_rng(1).random(depth.shape) < 0.3] = bad
    found = detect_rings(rgb, depth, rings.CAMERA, pose, RingParams())
    assert len(found) == 1, f"{len(found)} rings with 30 % {bad} depth"
    error = float(np.linalg.norm(found[0].position_map - centre))
    assert error < 0.02, f"ring {error:.3f} m off with 30 % {bad} depth"


def test_ring_detector_refuses_mismatched_sizes_integer_depth_and_a_nan_pose_by_name():
    pose = rings.camera_pose()
    rgb = np.zeros((480, 640, 3), np.uint8)
    depth = np.full((480, 640), 2.0, np.float32)
    with pytest.raises(ValueError, match=r"depth image has shape \(240, 320\), camera is 640x480"):
        detect_rings(rgb, depth[::2, ::2], rings.CAMERA, pose, RingParams())
    with pytest.raises(ValueError, match=r"rgb image must be 480x640x3 uint8, got \(240, 320, 3\)"):
        detect_rings(rgb[::2, ::2], depth, rings.CAMERA, pose, RingParams())
    with pytest.raises(ValueError, match="depth image must hold float metres, got uint16"):
        detect_rings(rgb, (depth * 1000).astype(np.uint16), rings.CAMERA, pose, RingParams())
    broken = pose.copy()
    broken[1, 3] = np.nan
    with pytest.raises(ValueError, match="camera pose in map is not finite"):
        detect_rings(rgb, depth, rings.CAMERA, broken, RingParams())
    assert detect_rings(rgb, np.full_like(depth, -np.inf), rings.CAMERA, pose, RingParams()) == []


# ---- cylinder detector ----------------------------------------------------------------------------


def _well_cloud(stride: int = 2):
    centre = np.array([1.8, 0.3])
    pose = cylinders.camera_pose(yaw=0.1)
    scene = dict(
        cylinders=[((centre[0], centre[1], 0.12, 0.45), cylinders.RED)],
        boxes=[cylinders.wall(2.6, -2.0, 2.6, 2.0), cylinders.wall(0.0, 1.2, 4.0, 1.2)],
    )
    points, rgb = cylinders.ray_cast(pose, stride=stride, **scene)
    return centre, pose, cylinders.noisy(points, 0.004), rgb


def _cloud_msg(points: np.ndarray, rgb: np.ndarray) -> tuple[bytes, list, int]:
    """/camera/depth/points' layout: x, y, z float32 and PCL's packed rgb."""
    record = np.zeros(len(points), dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "<u4")])
    record["x"], record["y"], record["z"] = points.T
    rgb = rgb.astype(np.uint32)
    record["rgb"] = (rgb[:, 0] << 16) | (rgb[:, 1] << 8) | rgb[:, 2]
    return record.tobytes(), [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("rgb", 12, 7)], 16


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf], ids=["nan", "inf", "-inf"])
def test_cylinder_found_within_2_cm_with_30_percent_bad_points_through_the_node_conversion(bad):
    centre, pose, points, rgb = _well_cloud()
    broken = np.random.default_rng(2).random(len(points)) < 0.3
    points[broken, np.random.default_rng(3).integers(0, 3, broken.sum())] = bad
    xyz, colours = cloud_arrays(*_cloud_msg(points, rgb), len(points))
    assert len(xyz) == int((~broken).sum())  # the node's conversion drops exactly the bad points
    found = detect_cylinders(xyz, colours, pose[:3, 3], CylinderParams())
    assert len(found) == 1, f"{len(found)} cylinders with 30 % {bad} points"
    error = float(np.linalg.norm(found[0].centre[:2] - centre))
    assert error < 0.02, f"well {error:.3f} m off with 30 % {bad} points"
    assert found[0].mean_rgb[0] > 150


def test_a_huge_cloud_is_thinned_and_the_well_still_found_in_bounded_time():
    centre, pose, points, rgb = _well_cloud(stride=1)  # 307200 rays, the Kinect's full cloud
    params = CylinderParams()
    copies = -(-2_000_000 // len(points))
    huge = np.concatenate([cylinders.noisy(points, 0.002, seed=i) for i in range(copies)])[:2_000_000]
    huge_rgb = np.tile(rgb, (copies, 1))[:2_000_000]

    def best_of_two(xyz, colours) -> tuple[float, list]:
        """The faster of two runs: a CI neighbour's load spike is not this code's cost."""
        durations, found = [], []
        for _ in range(2):
            start = time.perf_counter()
            found = detect_cylinders(xyz, colours, pose[:3, 3], params)
            durations.append(time.perf_counter() - start)
        return min(durations), found

    kinect_s, _ = best_of_two(points, rgb)
    huge_s, found = best_of_two(huge, huge_rgb)
    assert len(found) == 1 and np.linalg.norm(found[0].centre[:2] - centre) < 0.02
    # thinned to max_points after the crop: the cost is the Kinect cloud's plus O(n) numpy work
    assert huge_s < 3.0 * kinect_s + 1.0, f"2 M points took {huge_s:.2f} s, the Kinect cloud {kinect_s:.2f} s"


def test_malformed_clouds_and_a_nan_viewpoint_raise_naming_the_problem():
    data, fields, step = _cloud_msg(np.zeros((4, 3)), np.zeros((4, 3), np.uint8))
    with pytest.raises(ValueError, match="field 'rgb' at offset 12 does not fit a 12-byte point"):
        cloud_arrays(data, fields, 12, 4)
    with pytest.raises(ValueError, match="expected -1 x 16"):
        cloud_arrays(data, fields, step, -1)
    xyz, colours = cloud_arrays(b"", fields, step, 0)  # an empty cloud is no points, not an error
    assert xyz.shape == (0, 3) and colours.shape == (0, 3)
    with pytest.raises(ValueError, match=r"viewpoint must be 3 finite numbers, got \[0.0, nan, 0.35\]"):
        detect_cylinders(np.ones((100, 3)), np.zeros((100, 3)), [0.0, np.nan, 0.35], CylinderParams())


# ---- face localisation ----------------------------------------------------------------------------


@pytest.fixture(scope="module")
def face_pipeline():
    return FacePipeline(HaarFaceDetector(HaarParams()), PipelineParams())


@pytest.mark.parametrize("bad", BAD_DEPTHS, ids=["nan", "inf", "-inf", "zero", "negative"])
def test_face_localised_within_4_cm_with_30_percent_bad_depth(face_pipeline, bad):
    frame, depth = faces.synthetic_frame(1.5, 0.0)
    depth[np.random.default_rng(4).random(depth.shape) < 0.3] = bad
    result = face_pipeline.process(frame, depth, faces.KINECT, faces.OPTICAL_IN_MAP, faces.wall_grid(1.5))
    assert len(result.faces) == 1, f"rejected {result.rejected}"
    assert result.faces[0].position == pytest.approx([1.5, 0.0, 0.35], abs=0.04)


def test_face_depth_of_another_size_is_scaled_and_all_bad_depth_is_no_depth(face_pipeline):
    frame, depth = faces.synthetic_frame(1.5, 0.0)
    half = cv2.resize(depth, (320, 240), interpolation=cv2.INTER_NEAREST)
    result = face_pipeline.process(frame, half, faces.KINECT, faces.OPTICAL_IN_MAP, faces.wall_grid(1.5))
    assert len(result.faces) == 1 and result.faces[0].position == pytest.approx([1.5, 0.0, 0.35], abs=0.04)
    result = face_pipeline.process(
        frame, np.full_like(depth, np.inf), faces.KINECT, faces.OPTICAL_IN_MAP, faces.wall_grid(1.5)
    )
    assert result.faces == [] and result.rejected == {"no depth": 1}


@pytest.mark.parametrize(
    "change,problem",
    [
        ("depth millimetres", "depth image must be H x W float metres, got (480, 640) uint16"),
        ("depth 3 channels", "depth image must be H x W float metres, got (480, 640, 3) float32"),
        ("rgb float", "rgb image must be H x W x 3 (or grey) uint8, got (480, 640, 3) float32"),
        ("rgb 4 channels", "rgb image must be H x W x 3 (or grey) uint8, got (480, 640, 4) uint8"),
        ("rgb empty", "rgb image must be H x W x 3 (or grey) uint8, got (0, 0, 3) uint8"),
        ("nan pose", "camera pose in map must be a finite 4 x 4 matrix"),
    ],
)
def test_face_pipeline_refuses_wrong_image_types_and_a_nan_pose_by_name(face_pipeline, change, problem):
    frame, depth = faces.synthetic_frame(1.5, 0.0)
    pose = faces.OPTICAL_IN_MAP.copy()
    if change == "depth millimetres":
        depth = (depth * 1000).astype(np.uint16)
    elif change == "depth 3 channels":
        depth = np.dstack([depth] * 3)
    elif change == "rgb float":
        frame = frame.astype(np.float32) / 255.0
    elif change == "rgb 4 channels":
        frame = np.dstack([frame, frame[:, :, :1]])
    elif change == "rgb empty":
        frame = np.zeros((0, 0, 3), np.uint8)
    elif change == "nan pose":
        pose[0, 3] = np.nan
    with pytest.raises(ValueError) as info:
        face_pipeline.process(frame, depth, faces.KINECT, pose, faces.wall_grid(1.5))
    assert problem in str(info.value)


# ---- torn model files -----------------------------------------------------------------------------


@pytest.mark.parametrize("fraction", [0.0, 0.01, 0.5, 0.999])
def test_a_torn_face_model_file_raises_naming_the_file(tmp_path, fraction):
    whole = DEFAULT_MODEL_PATH.read_bytes()
    torn = tmp_path / "face_embedding.pt"
    torn.write_bytes(whole[: int(len(whole) * fraction)])
    with pytest.raises(ModelFileError, match=f"face embedding model {torn} is corrupt"):
        load_network(torn)


@dataclass(frozen=True)
class _Entry:
    id: str
    image: np.ndarray


def test_a_torn_recogniser_cache_is_retrained_with_a_warning_naming_it(tmp_path):
    embedder = FaceEmbedder(DEFAULT_MODEL_PATH, threads=1)
    gallery = [_Entry(name, generate_face(seed, size_px=128)) for name, seed in (("ana", 31), ("eva", 32))]
    settings = NearestViewSettings(views_per_face=4)
    first, cached = load_or_train(gallery, embedder, tmp_path, settings)
    path = tmp_path / f"face_svm_{first.key}.pkl"
    assert not cached and path.is_file()
    whole = path.read_bytes()
    for torn in (whole[: len(whole) // 2], whole[:1], b"\x80\x05\x95garbage"):
        path.write_bytes(torn)
        with pytest.warns(RuntimeWarning, match=f"face recogniser cache {path} is unreadable"):
            again, cached = load_or_train(gallery, embedder, tmp_path, settings)
        assert not cached and again.key == first.key and again.labels == first.labels
        assert pickle.loads(path.read_bytes()).key == first.key  # rewritten whole


def test_a_torn_colour_model_raises_naming_the_file(tmp_path):
    from erazem_colour.classifier import ColourClassifier

    whole = (REPO_ROOT / "catkin_ws/src/erazem_colour/models/colours.npz").read_bytes()
    torn = tmp_path / "colours.npz"
    torn.write_bytes(whole[: len(whole) // 2])
    with pytest.raises(ValueError, match=str(torn)):
        ColourClassifier.load(torn)


# ---- nodes: a bad message is a warning, the callback returns ----------------------------------------


def _camera_info(camera: PinholeCamera, frame: str) -> CameraInfo:
    info = CameraInfo(width=camera.width, height=camera.height)
    info.K = [camera.fx, 0.0, camera.cx, 0.0, camera.fy, camera.cy, 0.0, 0.0, 1.0]
    info.header.frame_id = frame
    return info


def _frame_msgs(frame: str = "camera_depth_optical_frame", rgb_encoding: str = "rgb8"):
    _, objects, boxes = rings.ring_scene(1.8)
    rgb, depth = rings.render(objects, rings.camera_pose(), boxes)
    if rgb_encoding == "mono16":
        rgb_msg = BRIDGE.cv2_to_imgmsg(rgb[:, :, 0].astype(np.uint16) * 256, "mono16")
    else:
        rgb_msg = BRIDGE.cv2_to_imgmsg(rgb, rgb_encoding)
    depth_msg = BRIDGE.cv2_to_imgmsg(depth, "32FC1")
    for msg in (rgb_msg, depth_msg):
        msg.header.frame_id, msg.header.stamp = frame, rospy.Time(10.0)
    return rgb_msg, depth_msg, _camera_info(rings.CAMERA, frame)


@pytest.fixture(scope="module")
def ring_node_module():
    return load_node("ring_detector", "ring_detector_node")


def _ring_node(module):
    return bare(
        module.RingDetectorNode,
        grid=nav_maps.two_rooms(),
        warn_period=5.0,
        map_frame="map",
        tf_timeout=rospy.Duration(0.0),
        tf_buffer=tf_buffer_with("map", "camera_depth_optical_frame", rings.camera_pose()),
        view_gate=ViewChangeGate(ViewGateConfig(0.0, 0.0, 0.0)),
        params=RingParams(),
        colour_skew=rospy.Duration(0.1),
        registered=0,
        unregistered=0,
    )


@pytest.mark.parametrize(
    "case,problem",
    [
        ("mono16 rgb", "ring_detector: frame skipped: rgb image has encoding 'mono16'"),
        ("16UC1 as rgb", "ring_detector: frame skipped: rgb image has encoding '16UC1'"),
        ("unknown frame", '"elsewhere" passed to lookupTransform argument source_frame does not exist'),
        (
            "small camera_info",
            "ring_detector: frame skipped: depth image has shape (480, 640), camera is 320x240",
        ),
    ],
)
def test_ring_node_warns_about_a_bad_frame_and_carries_on(ring_node_module, warnings_logged, case, problem):
    node = _ring_node(ring_node_module)
    rgb_msg, depth_msg, info = _frame_msgs(
        "elsewhere" if case == "unknown frame" else "camera_depth_optical_frame"
    )
    if case == "mono16 rgb":
        rgb_msg = _frame_msgs(rgb_encoding="mono16")[0]
    elif case == "16UC1 as rgb":
        rgb_msg.encoding = "16UC1"
    elif case == "small camera_info":
        info = _camera_info(rings.CAMERA.scaled(0.5), info.header.frame_id)
    node.on_frame(rgb_msg, depth_msg, info)  # returns: the node keeps running
    assert len(warnings_logged) == 1 and problem in warnings_logged[0], warnings_logged


def test_face_node_warns_about_wrong_encodings_and_unknown_frames(warnings_logged):
    module = load_node("face_detector", "face_detector_node")
    node = bare(
        module.FaceDetectorNode,
        config=SimpleNamespace(target_frame="map"),
        tf_timeout_s=0.0,
        tf_buffer=tf_buffer_with("map", "camera_rgb_optical_frame", faces.OPTICAL_IN_MAP),
    )
    rgb_msg, depth_msg, info = _frame_msgs("camera_rgb_optical_frame", rgb_encoding="mono16")
    node.on_frame(rgb_msg, depth_msg, info)
    rgb_msg, depth_msg, info = _frame_msgs("camera_rgb_optical_frame")
    depth_msg.encoding = "mono16"
    node.on_frame(rgb_msg, depth_msg, info)
    rgb_msg, depth_msg, info = _frame_msgs("nowhere")
    node.on_frame(rgb_msg, depth_msg, info)
    assert "rgb image has encoding 'mono16'" in warnings_logged[0]
    assert "depth image has encoding 'mono16'" in warnings_logged[1]
    assert "no camera pose at the image stamp" in warnings_logged[2] and '"nowhere"' in warnings_logged[2]
    assert len(warnings_logged) == 3


def _point_cloud(points: np.ndarray, rgb: np.ndarray, frame: str) -> PointCloud2:
    data, fields, step = _cloud_msg(points, rgb)
    msg = PointCloud2(height=1, width=len(points), point_step=step, row_step=step * len(points), data=data)
    msg.fields = [PointField(name=n, offset=o, datatype=d, count=1) for n, o, d in fields]
    msg.header.frame_id, msg.header.stamp = frame, rospy.Time(10.0)
    return msg


def test_cylinder_node_warns_about_empty_all_nan_torn_and_unknown_frame_clouds(warnings_logged):
    module = load_node("cylinder_detector", "cylinder_detector_node")
    node = bare(
        module.CylinderDetectorNode,
        grid=nav_maps.two_rooms(),
        warn_period=5.0,
        map_frame="map",
        tf_timeout=rospy.Duration(0.0),
        tf_buffer=tf_buffer_with("map", "camera_depth_optical_frame", np.eye(4)),
        view_gate=ViewChangeGate(ViewGateConfig(0.0, 0.0, 0.0)),
        params=CylinderParams(),
    )
    colour = np.zeros((5, 3), np.uint8)
    node.on_cloud(_point_cloud(np.zeros((0, 3)), np.zeros((0, 3), np.uint8), "camera_depth_optical_frame"))
    node.on_cloud(_point_cloud(np.full((5, 3), np.nan), colour, "camera_depth_optical_frame"))
    torn = _point_cloud(np.ones((5, 3)), colour, "camera_depth_optical_frame")
    torn.data = torn.data[:50]
    node.on_cloud(torn)
    node.on_cloud(_point_cloud(np.ones((5, 3)), colour, "somewhere"))
    assert warnings_logged[:2] == ["cylinder_detector: empty or all-NaN cloud skipped"] * 2
    assert "cloud skipped: point cloud holds 50 bytes, expected 5 x 16" in warnings_logged[2]
    assert '"somewhere" passed to lookupTransform' in warnings_logged[3] and len(warnings_logged) == 4


def _detection(frame: str, x: float = 1.0) -> ObjectDetection:
    msg = ObjectDetection(id="raw-1", type="ring")
    msg.header.frame_id = frame
    msg.object_pose.position.x, msg.object_pose.position.y = x, 2.0
    msg.approaching_point_pose.position.x = 0.5
    msg.approaching_point_pose.orientation.w = 1.0
    return msg


def test_robustifier_drops_detections_in_an_unknown_frame_or_with_nan_by_name(warnings_logged):
    module = load_node("robustifier", "robustifier_node")
    added = []
    objects = type("TrustedObjects", (), {"add": lambda _self, detection: added.append(detection)})()
    config = SimpleNamespace(type="ring", frame_id="map", odom_frame="odom", base_frame="base_footprint")
    node = bare(module.RobustifierNode, config=config, objects=objects, tf_buffer=_turning_base_tf())
    node.on_detection(_detection("odom"))
    node.on_detection(_detection("map", x=float("nan")))
    assert "detection 'raw-1' dropped: frame 'odom', expected 'map'" in warnings_logged[0]
    assert "detection 'raw-1' dropped: detection position must be 3 finite numbers" in warnings_logged[1]
    assert added == [] and len(warnings_logged) == 2
    assert node.to_detection(_detection("/map")).position == (1.0, 2.0, 0.0)
    assert node.to_detection(_detection("map")).turn_rate == 0.0  # stamp 0: tf has no window before it
    turning = _detection("map")
    turning.header.stamp = rospy.Time(1.0)
    assert node.to_detection(turning).turn_rate == pytest.approx(1.0)  # 0.2 rad in the 0.2 s before


def _turning_base_tf():
    """A tf buffer in which base_footprint turns at 1 rad/s in odom from 0 to 2 s."""
    from geometry_msgs.msg import TransformStamped

    from erazem_geometry.transforms import quaternion_from_yaw

    buffer = tf2_ros.Buffer(debug=False)  # no ~tf2_frames service: no master here
    for t in np.arange(0.0, 2.01, 0.1):
        transform = TransformStamped()
        transform.header.frame_id, transform.child_frame_id = "odom", "base_footprint"
        transform.header.stamp = rospy.Time(float(t))
        q = quaternion_from_yaw(float(t))
        rotation = transform.transform.rotation
        rotation.x, rotation.y, rotation.z, rotation.w = q
        buffer.set_transform(transform, "test")
    return buffer


def test_localiser_ignores_an_initial_pose_in_an_unknown_frame_or_with_nan(warnings_logged):
    import threading

    module = load_node("navigation", "localiser")
    poses = []
    node = bare(
        module.LocaliserNode,
        config=type("Config", (), {"global_frame": "map", "initial_covariance": lambda _self: np.eye(3)})(),
        lock=threading.Lock(),
        localiser=type("Localiser", (), {"set_pose": lambda _self, pose, cov: poses.append(pose)})(),
    )
    msg = PoseWithCovarianceStamped()
    msg.header.frame_id = "odom"
    msg.pose.pose.orientation.w = 1.0
    node.on_initial_pose(msg)
    msg.header.frame_id = "map"
    msg.pose.pose.position.x = float("nan")
    node.on_initial_pose(msg)
    assert warnings_logged == [
        "localiser: /initialpose ignored: frame 'odom', expected 'map'",
        "localiser: /initialpose ignored: pose (nan, 0.0, 0.0) is not finite",
    ]
    assert poses == []


def test_bridge_refuses_a_nan_cmd_vel_with_a_throttled_warning(warnings_logged):
    from pybullet_bridge.inbox import Inbox

    module = load_node("pybullet_bridge", "bridge")
    commanded = []
    sim = type("Sim", (), {"command_velocity": lambda _self, v, w: commanded.append((v, w))})()
    node = bare(module.BridgeNode, sim=sim, inbox=Inbox(1.0), answers=None)
    for linear, angular in ((float("nan"), 0.0), (0.1, float("inf")), (0.2, -0.3)):
        twist = Twist()
        twist.linear.x, twist.angular.z = linear, angular
        node.inbox.put("cmd_vel", twist)
    node.inbox.drain(node._handle, node._on_bad_message)
    assert commanded == [(0.2, -0.3)]  # the good command after the bad ones still arrives
    assert len(warnings_logged) == 2 and all("ignored bad cmd_vel message" in w for w in warnings_logged)
    assert "non-finite values (nan, 0.0)" in warnings_logged[0]


def test_planner_refuses_a_goal_in_an_unknown_frame_or_with_a_bad_orientation_by_name():
    from move_base_msgs.msg import MoveBaseGoal

    from navigation.navigator import PlannerNodeConfig

    module = load_node("navigation", "planner")
    node = bare(
        module.PlannerNode,
        config=PlannerNodeConfig(tf_timeout=0.0, pose_timeout=0.0),
        tf_buffer=tf_buffer_with("map", "odom", np.eye(4)),
        shared=SimpleNamespace(ready=True),  # a map has arrived; the goal is refused before it is used
    )
    goal = MoveBaseGoal()
    goal.target_pose.header.frame_id = "elsewhere"
    goal.target_pose.pose.orientation.w = 1.0
    reason = node.start_goal(goal)
    assert reason.startswith("no robot pose or goal frame transform") and '"elsewhere"' in reason
    goal.target_pose.header.frame_id = "map"
    goal.target_pose.pose.orientation.w = float("nan")
    assert node.start_goal(goal) == "goal orientation is not a valid quaternion"
    goal.target_pose.pose.orientation.w = 0.0
    assert node.start_goal(goal) == "goal orientation is not a valid quaternion"


def test_brain_ignores_a_detection_with_nan_or_in_an_unknown_frame_by_name():
    module = load_node("brain", "brain_node")
    logged: list[str] = []
    node = bare(
        module.RosBody,
        memory=Memory([]),
        log=lambda text, warn=False: logged.append(text),
        now=lambda: 10.0,
        _bad_input_warned={},
    )
    node.on_detection(_detection("odom"))
    node.on_detection(_detection("map", x=float("nan")))
    node.on_detection(_detection("map", x=float("nan")))  # the same complaint within 5 s: once
    assert "brain: bad detection ignored: ring raw-1 in frame 'odom', not 'map'" in logged[0]
    assert "brain: bad detection ignored: ring raw-1 at (nan, 2.0, 0.0)" in logged[1]
    assert node.memory.objects() == [] and len(logged) == 2
    node.on_detection(_detection("map"))
    assert [o.xy for o in node.memory.objects("ring")] == [(1.0, 2.0)]


# ---- controllers: a NaN pose never gives a NaN /cmd_vel ----------------------------------------------


def test_local_controller_stops_on_a_nan_pose_and_the_navigator_aborts_with_the_reason():
    grid = nav_maps.two_rooms()
    costmap = Costmap(grid, CostmapConfig())
    costmap.refresh()
    path = GlobalPlanner(PlannerConfig()).plan(costmap, (-2.0, 0.0), (2.0, -1.0)).path
    controller = LocalController(ControllerConfig())
    for pose in [(math.nan, 0.0, 0.0), (-2.0, math.nan, 0.0), (-2.0, 0.0, math.nan), (math.inf, 0.0, 0.0)]:
        controller.reset()
        command = controller.compute(pose, path, 0.0, costmap)
        assert (command.linear, command.angular, command.state) == (0.0, 0.0, "invalid"), pose
    command = controller.compute((2.0, -1.0, 0.0), path, math.nan, costmap)
    assert (command.linear, command.angular, command.state) == (0.0, 0.0, "invalid")
    assert controller.compute((-2.0, 0.0, 0.0), path, 0.0, costmap).state == "following"
    navigator, _ = nav_maps.make_navigator(grid)
    navigator.set_goal((2.0, -1.0, 0.0), (-2.0, 0.0, 0.0), 0.0)
    steps = [navigator.step((math.nan, 0.0, 0.0), 0.1 * i) for i in range(1, 15)]
    assert all(math.isfinite(s.linear) and math.isfinite(s.angular) for s in steps)
    aborted = [s for s in steps if s.status == "aborted"]
    assert aborted and "is not finite" in aborted[0].message


@pytest.mark.parametrize("phase", [DRIVE, TURN_TO_ORIENTATION])
def test_fine_approach_never_drives_or_succeeds_on_a_nan_pose(phase):
    approach = FineApproach((1.0, 0.0, 0.0), FineApproachConfig(), 0.0)
    approach.phase = phase
    command = approach.step((math.nan, 0.0, 0.0), 0.1)
    assert math.isfinite(command.linear) and math.isfinite(command.angular)
    assert not command.success
