"""Robustifier algorithm: estimators, clustering, promotion, merging, votes."""

import math

import numpy as np
import pytest

from robustifier.clustering import ClusterParams, Detection, ObjectClusterer
from robustifier.estimators import (
    circular_medoid,
    geometric_median,
    majority_vote,
    robust_direction,
    trimmed_centre,
    turn_weight,
)

PARAMS = ClusterParams(min_distance=0.6, threshold=3, inlier_distance=0.15, merge_distance=0.3)


def wall_face(x, y, z=0.35, side=math.pi / 2, dist=0.6, color="", label="", stamp=0.0):
    """A detection of an object at (x, y, z) seen from direction `side`, approach facing it."""
    ax, ay = x + dist * math.cos(side), y + dist * math.sin(side)
    return Detection((x, y, z), (ax, ay, side + math.pi), color, label, stamp)


def test_geometric_median_ignores_a_far_point():
    pts = np.array([[0.0, 0.0], [0.02, 0.0], [0.0, 0.02], [0.01, 0.01], [5.0, 5.0]])
    median = geometric_median(pts)
    assert np.linalg.norm(median - [0.01, 0.01]) < 0.02
    # the mean would be dragged a metre away
    assert np.linalg.norm(pts.mean(axis=0) - [0.01, 0.01]) > 1.0


def test_geometric_median_of_collinear_and_coincident_points():
    assert geometric_median(np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])) == pytest.approx(
        [1.0, 0.0], abs=1e-6
    )
    same = np.array([[1.0, 2.0, 3.0]] * 4)
    assert geometric_median(same) == pytest.approx([1.0, 2.0, 3.0])
    with pytest.raises(ValueError):
        geometric_median(np.zeros((0, 3)))


def test_trimmed_centre_drops_outliers():
    rng = np.random.default_rng(3)
    pts = rng.normal([1.0, 2.0, 0.35], 0.01, size=(20, 3))
    with_outlier = np.vstack([pts, [[1.5, 2.0, 0.35]]])
    centre, inliers = trimmed_centre(with_outlier, 0.15)
    assert inliers.sum() == 20 and not inliers[-1]
    assert np.linalg.norm(centre - pts.mean(axis=0)) < 1e-9


def test_weighted_median_follows_the_heavy_points():
    pts = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 0.0]])
    assert geometric_median(pts)[0] == pytest.approx(1.0, abs=1e-6)  # three against two
    heavy_left = np.array([10.0, 10.0, 1.0, 1.0, 1.0])
    assert geometric_median(pts, heavy_left)[0] == pytest.approx(0.0, abs=1e-6)
    assert geometric_median(pts[:2] + [[0.0, 0.0], [2.0, 0.0]], np.array([1.0, 3.0]))[0] == pytest.approx(1.5)
    with pytest.raises(ValueError, match="positive weight"):
        geometric_median(pts, np.array([1.0, 0.0, 1.0, 1.0, 1.0]))


def test_turn_weight_halves_at_the_scale_and_ignores_turns_without_one():
    assert turn_weight(0.0, 0.3) == 1.0
    assert turn_weight(0.3, 0.3) == pytest.approx(0.5)
    assert turn_weight(1.0, 0.3) == pytest.approx(1.0 / (1.0 + (1.0 / 0.3) ** 2))
    assert turn_weight(1.0, 0.0) == 1.0


def test_standing_detections_outweigh_a_turn_of_late_depth():
    """A ring 1.5 m away, depth stamped 100 ms late: the 12 frames of a 1 rad/s turn place it 15 cm
    across the view (half of them turning each way), 4 standing frames within 1 cm. Unweighted,
    the turn's frames of one direction (8 of them) pull the estimate over; weighed by their turn
    rate the standing frames hold it."""
    rng = np.random.default_rng(5)
    truth = np.array([1.0, 2.0, 0.4])
    detections = [
        Detection(
            tuple(truth + [0.0, 0.15, 0.0] + rng.normal(0, 0.01, 3)), (1.0, 1.4, math.pi / 2), turn_rate=1.0
        )
        for _ in range(8)
    ]
    detections += [
        Detection(
            tuple(truth + [0.0, -0.15, 0.0] + rng.normal(0, 0.01, 3)), (1.0, 1.4, math.pi / 2), turn_rate=0.9
        )
        for _ in range(4)
    ]
    detections += [
        Detection(tuple(truth + rng.normal(0, 0.01, 3)), (1.0, 1.4, math.pi / 2), turn_rate=0.0)
        for _ in range(4)
    ]
    errors = {}
    for scale in (0.0, 0.3):
        clusterer = ObjectClusterer(
            ClusterParams(
                min_distance=0.5, threshold=4, inlier_distance=0.15, merge_distance=0.3, turn_rate_scale=scale
            ),
            "ring",
        )
        for detection in rng.permutation(np.array(detections, dtype=object)):
            clusterer.add(detection)
        (obj,) = clusterer.objects
        errors[scale] = float(np.linalg.norm(obj.position[:2] - truth[:2]))
    assert errors[0.0] > 0.06, errors
    assert errors[0.3] < 0.03, errors
    with pytest.raises(ValueError, match="turn rate"):
        Detection((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), turn_rate=float("nan"))
    with pytest.raises(ValueError, match="turn_rate_scale"):
        ClusterParams(
            min_distance=0.5, threshold=4, inlier_distance=0.15, merge_distance=0.3, turn_rate_scale=-1
        )


def test_circular_estimates_across_the_pi_seam():
    angles = [math.pi - 0.05, -math.pi + 0.05, math.pi - 0.02, 0.3]
    assert abs(abs(circular_medoid(angles)) - math.pi) < 0.06
    direction, inliers = robust_direction(angles, math.radians(30))
    assert abs(abs(direction) - math.pi) < 0.03
    assert inliers.tolist() == [True, True, True, False]


def test_majority_vote_counts_and_deterministic_ties():
    assert majority_vote(["red", "blue", "red"]) == ("red", {"red": 2, "blue": 1})
    # tie: the label seen first wins, whatever the order of the others
    assert majority_vote(["blue", "red", "red", "blue"])[0] == "blue"
    assert majority_vote(["red", "blue", "blue", "red"])[0] == "red"
    # an unsure classifier's "unknown" loses to any real label, but is kept in the counts
    assert majority_vote(["unknown", "unknown", "woman_2"], ignored=("unknown",)) == (
        "woman_2",
        {"unknown": 2, "woman_2": 1},
    )
    assert majority_vote(["unknown"], ignored=("unknown",))[0] == "unknown"
    assert majority_vote(["", ""]) == ("", {})


def test_cluster_forms_and_threshold_respected():
    clusterer = ObjectClusterer(PARAMS, "face")
    updates = [clusterer.add(wall_face(1.0 + 0.01 * i, 2.0, stamp=i)) for i in range(2)]
    assert len(clusterer.objects) == 1
    assert not clusterer.true_positives and not any(u.promoted for u in updates)
    update = clusterer.add(wall_face(1.0, 2.01, stamp=3))
    assert update.promoted and update.obj.object_id == "face-1"
    assert update.obj.inlier_count == 3
    # more detections re-estimate the same object with the same id
    again = clusterer.add(wall_face(1.0, 2.0, stamp=4))
    assert not again.promoted and again.obj.object_id == "face-1" and again.obj.inlier_count == 4


def test_objects_seen_too_few_times_are_candidates_with_stable_ids_until_trusted():
    clusterer = ObjectClusterer(PARAMS, "face")
    clusterer.add(wall_face(1.0, 2.0, label="woman_3", stamp=0))
    clusterer.add(wall_face(-1.0, 0.0, stamp=1))
    clusterer.add(wall_face(-1.01, 0.0, stamp=2))
    assert [(cid, o.inlier_count) for cid, o in clusterer.candidates(1)] == [
        ("face-candidate-0", 1),
        ("face-candidate-1", 2),
    ]
    assert [cid for cid, _ in clusterer.candidates(2)] == ["face-candidate-1"]
    candidate = dict(clusterer.candidates(1))["face-candidate-0"]
    assert candidate.face_label == "woman_3" and candidate.position[:2] == pytest.approx([1.0, 2.0])
    clusterer.add(wall_face(-1.0, 0.01, stamp=3))  # the third detection: trusted, no longer a candidate
    assert [o.object_id for o in clusterer.true_positives] == ["face-1"]
    assert [cid for cid, _ in clusterer.candidates(1)] == ["face-candidate-0"]


def test_separate_objects_stay_separate():
    clusterer = ObjectClusterer(PARAMS, "ring")
    for i in range(4):
        clusterer.add(wall_face(0.0, 0.0, stamp=i))
        clusterer.add(wall_face(2.0, 0.0, stamp=i))
    assert [o.object_id for o in clusterer.true_positives] == ["ring-1", "ring-2"]


def test_outlier_half_a_metre_off_moves_the_object_less_than_2cm():
    rng = np.random.default_rng(7)
    clusterer = ObjectClusterer(PARAMS, "face")
    truth = np.array([1.0, 2.0, 0.35])
    for i in range(8):
        x, y, z = truth + rng.normal(0.0, 0.01, 3)
        clusterer.add(wall_face(x, y, z, stamp=i))
    before = clusterer.true_positives[0].position.copy()
    # 0.5 m off along the viewing ray (a wrong depth), still within min_distance: joins, is rejected
    update = clusterer.add(wall_face(1.0, 2.5, 0.35, stamp=9))
    assert len(clusterer.objects) == 1
    assert np.linalg.norm(update.obj.position - before) < 0.02
    assert update.obj.inlier_count == 8 and len(update.obj.members) == 9
    # a plain mean would have moved it by 0.5 / 9 = 5.6 cm
    assert np.linalg.norm(np.mean([d.position for d in update.obj.members], axis=0) - before) > 0.05


def test_outlier_does_not_move_the_approach_point_into_the_wall():
    clusterer = ObjectClusterer(PARAMS, "ring")
    for i in range(6):
        clusterer.add(wall_face(1.0, 2.0, stamp=i, side=-math.pi / 2))
    before = clusterer.true_positives[0].approach
    # a detection from the wrong side (approach point behind the wall)
    obj = clusterer.add(wall_face(1.0, 2.05, stamp=7, side=math.pi / 2)).obj
    assert obj.approach[0] == pytest.approx(before[0], abs=0.01)
    assert obj.approach[1] == pytest.approx(before[1], abs=0.02)
    assert obj.approach[1] == pytest.approx(1.4, abs=0.02)
    assert math.cos(obj.approach[2] - math.pi / 2) > 0.99  # still looks at the object (north)


def test_majority_colour_on_the_object():
    clusterer = ObjectClusterer(PARAMS, "cylinder")
    colours = ["red", "green", "green", "red", "yellow"]
    for i, colour in enumerate(colours):
        obj = clusterer.add(wall_face(0.5, 0.5, color=colour, stamp=i)).obj
    assert obj.color == "red"  # red and green tie at 2; red was seen first
    assert obj.color_votes == {"red": 2, "green": 2, "yellow": 1}


def test_objects_that_come_to_overlap_are_merged():
    params = ClusterParams(min_distance=0.25, threshold=2, inlier_distance=0.15, merge_distance=0.2)
    clusterer = ObjectClusterer(params, "cylinder")
    # two clusters 0.3 m apart: too far to join each other
    for i in range(3):
        clusterer.add(wall_face(0.0, 0.0, stamp=i))
    for i in range(2):
        clusterer.add(wall_face(0.3, 0.0, stamp=10 + i))
    assert [o.object_id for o in clusterer.true_positives] == ["cylinder-1", "cylinder-2"]
    # detections in between pull the second one towards the first until they overlap
    merged = []
    for i in range(6):
        update = clusterer.add(wall_face(0.15, 0.0, stamp=20 + i))
        merged += update.merged_ids
    assert len(clusterer.objects) == 1
    assert merged == ["cylinder-2"]
    survivor = clusterer.objects[0]
    assert survivor.object_id == "cylinder-1"
    assert len(survivor.members) == 11


def test_faces_on_opposite_sides_of_a_wall_are_kept_apart():
    params = ClusterParams(
        min_distance=0.5,
        threshold=2,
        inlier_distance=0.15,
        merge_distance=0.3,
        max_side_angle=math.radians(90),
    )
    clusterer = ObjectClusterer(params, "face")
    for i in range(3):
        clusterer.add(wall_face(1.0, 2.05, side=math.pi / 2, stamp=i))
        clusterer.add(wall_face(1.0, 1.95, side=-math.pi / 2, stamp=i))
    assert len(clusterer.true_positives) == 2


def test_bad_detection_is_rejected_with_a_clear_error():
    with pytest.raises(ValueError, match="position"):
        Detection((float("nan"), 0.0, 0.0), (0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="threshold"):
        ClusterParams(min_distance=0.5, threshold=0, inlier_distance=0.1, merge_distance=0.2)


def test_a_respawned_robustifier_numbers_its_objects_apart_from_its_first_start():
    from robustifier.clustering import session_id_prefix

    prefix, record = session_id_prefix("ring", None, "run-1")
    assert (prefix, record) == ("ring", {"run_id": "run-1", "starts": 1})
    prefix, record = session_id_prefix("ring", record, "run-1")
    assert (prefix, record["starts"]) == ("ring-r2", 2)
    assert session_id_prefix("ring", record, "run-2")[0] == "ring", "a new launch starts over"


@pytest.mark.parametrize("kind", ["faces", "rings", "cylinders"])
def test_the_config_files_give_complete_settings(kind):
    from pathlib import Path

    import yaml

    from erazem_ros.params import load_config
    from robustifier.settings import RobustifierConfig

    config = Path(__file__).parents[2] / "catkin_ws/src/robustifier/config" / f"robustifier_{kind}.yaml"
    params = yaml.safe_load(config.read_text())
    settings = load_config(RobustifierConfig, params)
    cluster, style = settings.cluster_params(), settings.marker_style()
    assert settings.type == kind[:-1] and cluster.threshold == 4
    assert cluster.max_side_angle == pytest.approx(math.radians(params["max_side_angle_deg"]))
    assert cluster.ignored_labels == ("unknown",) and style.size == tuple(params["marker_size"])
    assert bool(settings.candidate_topic) is (kind == "faces")
    for key, value, problem in (
        ("threshold", None, r"~threshold \(an integer\) is not set"),
        ("threshold", 0, "threshold must be at least 1 detection"),
        ("marker_shape", "cube", "~marker_shape must be one of 'sphere', 'cylinder'"),
        ("marker_size", [0.1, 0.2], "~marker_size must be a list of 3 numbers"),
        ("type", "chair", "~type must be one of 'face', 'ring', 'cylinder'"),
    ):
        broken = {k: v for k, v in params.items() if k != key or value is not None}
        if value is not None:
            broken[key] = value
        with pytest.raises(ValueError, match=problem):  # a ParameterError is a ValueError
            load_config(RobustifierConfig, broken)
