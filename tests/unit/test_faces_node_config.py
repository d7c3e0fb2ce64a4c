"""The face detector node's parameters (face_detector.node_config) and its embedding verdicts."""

from pathlib import Path

import numpy as np
import pytest
import yaml

from erazem_ros.detections import crop_msg
from erazem_ros.params import ParameterError, load_config
from face_detector.embedding import DEFAULT_MODEL_PATH
from face_detector.node_config import FaceDetectorConfig
from face_detector.throttle import verdicts

YAML = yaml.safe_load(open("catkin_ws/src/face_detector/config/face_detector.yaml"))


def test_the_yaml_with_a_world_fills_the_config_and_the_library_settings():
    config = load_config(FaceDetectorConfig, {**YAML, "world": "default"})
    haar, pipeline = config.haar(), config.pipeline()
    assert haar.scale_factor == YAML["haar_scale_factor"] and haar.min_size_px == YAML["haar_min_size"]
    assert haar.equalise is YAML["haar_equalise"]
    assert pipeline.approach_distance_m == YAML["approach_distance"]
    assert pipeline.max_distance_m == YAML["max_distance"]
    assert (pipeline.min_height_m, pipeline.max_height_m) == (YAML["min_height"], YAML["max_height"])
    assert config.model() == Path(DEFAULT_MODEL_PATH) and config.cache_dir() is None
    tracks = config.tracks()
    assert (tracks.radius_m, tracks.period_s, tracks.timeout_s) == (
        YAML["track_radius"],
        YAML["embed_period"],
        YAML["track_timeout"],
    )
    assert config.view_gate_config().max_period == YAML["view_gate"]["max_period"]


def test_the_world_must_be_given_and_the_sync_mode_be_known():
    with pytest.raises(ParameterError, match=r"~world \(a string\) is not set"):
        load_config(FaceDetectorConfig, YAML)
    with pytest.raises(ParameterError, match="~sync must be one of 'exact', 'approximate'"):
        load_config(FaceDetectorConfig, {**YAML, "world": "default", "sync": "loose"})


def test_verdicts_embed_every_crop_of_every_due_track_and_classify_them_per_face():
    due = [([np.zeros(2), np.ones(2)], "first", None), ([np.full(2, 2.0), np.full(2, 3.0)], "second", None)]
    seen = {}

    def classify(embeddings, per_face):
        seen["shape"], seen["per_face"] = np.asarray(embeddings).shape, per_face
        return [("anna", 0.4), ("unknown", 0.0)]

    labels, error = verdicts(due, lambda crops: np.stack(crops), classify, 2)
    assert labels == [("anna", 0.4), ("unknown", 0.0)] and error == ""
    assert seen == {"shape": (4, 2), "per_face": 2}


def test_a_failed_embedding_leaves_every_due_face_unknown_and_says_why():
    def broken(_crops):
        raise RuntimeError("worker died")

    labels, error = verdicts([([], 1, None), ([], 2, None)], broken, None, 1)
    assert [label for label, _ in labels] == ["unknown", "unknown"] and all(np.isnan(m) for _, m in labels)
    assert error == "worker died"


def test_a_crop_becomes_an_rgb8_image_with_the_frame_header():
    crop = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)[:, ::-1]  # not contiguous
    msg = crop_msg(crop)
    assert (msg.height, msg.width, msg.encoding) == (2, 3, "rgb8")
    assert bytes(msg.data) == np.ascontiguousarray(crop).tobytes()


def test_a_launcher_prepares_the_very_recogniser_the_node_then_loads_from_its_cache(tmp_path):
    from erazem_world import load_world
    from face_detector.node_config import prepare_recogniser, recognition

    world = load_world("tests/worlds/mission_room.yaml")
    config_path = tmp_path / "face_detector.yaml"
    config_path.write_text(yaml.safe_dump({**YAML, "svm_cache_dir": str(tmp_path / "cache")}))
    assert " trained in " in prepare_recogniser(world, config_path)
    assert len(list((tmp_path / "cache").glob("face_svm_*.pkl"))) == 1
    node_config = load_config(
        FaceDetectorConfig, {**YAML, "world": str(world.path), "svm_cache_dir": str(tmp_path / "cache")}
    )
    found = recognition(node_config, world)
    assert " loaded from cache " in found.log_line
    if found.remote is not None:
        found.remote.close()
