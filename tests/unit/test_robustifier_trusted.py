"""Robustifier, what goes out (robustifier.trusted): a true positive only with an approach pose
that has room on the map, the pose sent drawn in the markers, one warning per object without
room, candidates on the timer, the brain's ~forget, and the node's log lines."""

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from test_robustifier_approach import room_grid

from erazem_geometry.grid import OCCUPIED, OccupancyGrid
from erazem_ros.params import load_config
from robustifier.clustering import Detection
from robustifier.settings import RobustifierConfig
from robustifier.trusted import TrustedObjects

RINGS = Path(__file__).parents[2] / "catkin_ws/src/robustifier/config/robustifier_rings.yaml"


def rings(**changes) -> RobustifierConfig:
    """The rings' shipped configuration, with `changes`."""
    return dataclasses.replace(load_config(RobustifierConfig, yaml.safe_load(RINGS.read_text())), **changes)


def ring(x: float, y: float, approach: tuple[float, float], stamp: float) -> Detection:
    """A red ring at (x, y), its approach point at `approach` facing it."""
    ax, ay = approach
    return Detection((x, y, 0.3), (ax, ay, math.atan2(y - ay, x - ax)), "red", "", stamp)


def walls_everywhere() -> OccupancyGrid:
    return OccupancyGrid(np.full((80, 80), OCCUPIED, np.int8), 0.05, -2.0, -2.0)


def sent(out) -> list[tuple[str, tuple[float, float, float]]]:
    return [(item.object_id, item.approach) for item in out.objects]


def arrow(markers, object_id: str):
    """The approach arrow of `object_id` in a MarkerArray."""
    number = int(object_id.rsplit("-", 1)[1])
    return next(m for m in markers.markers if m.ns == "ring_approach" and m.id == number)


def test_a_true_positive_is_held_until_a_map_arrives_then_sent_with_its_approach_pose():
    objects = TrustedObjects(rings(threshold=2), "ring")
    first = objects.add(ring(0.0, 0.0, (0.0, -0.6), stamp=1.0))
    assert (first.objects, first.info, first.warnings, first.throttled) == ([], [], [], [])
    promoted = objects.add(ring(0.0, 0.0, (0.0, -0.6), stamp=2.0))
    assert promoted.info == ["robustifier[ring]: ring-1 confirmed at (0.00, 0.00) after 2 detections"]
    assert promoted.throttled == ["robustifier[ring]: no map yet, holding ring-1"]
    assert promoted.objects == [] and promoted.markers is not None
    out = objects.set_map(room_grid())
    assert sent(out) == [("ring-1", pytest.approx((0.0, -0.6, math.pi / 2)))]
    assert out.objects[0].obj.inlier_count == 2 and out.warnings == [] and out.throttled == []
    again = objects.add(ring(0.0, 0.0, (0.0, -0.6), stamp=3.0))
    assert sent(again) == [("ring-1", pytest.approx((0.0, -0.6, math.pi / 2)))] and again.info == []


def test_an_object_without_room_is_warned_about_once_and_sent_once_a_map_has_room():
    objects = TrustedObjects(rings(threshold=2), "ring")
    objects.set_map(walls_everywhere())
    objects.add(ring(0.0, 0.0, (0.0, -0.6), stamp=1.0))
    out = objects.add(ring(0.0, 0.0, (0.0, -0.6), stamp=2.0))
    assert out.warnings == ["robustifier[ring]: ring-1 has no reachable approach point yet"]
    assert out.objects == []
    quiet = [objects.add(ring(0.0, 0.0, (0.0, -0.6), stamp=3.0)), objects.resend()]
    assert [(o.objects, o.warnings) for o in quiet] == [([], [])] * 2, "warned once, not on every update"
    assert sent(objects.set_map(room_grid())) == [("ring-1", pytest.approx((0.0, -0.6, math.pi / 2)))]
    # a new map without room for it warns again
    assert objects.set_map(walls_everywhere()).warnings == [
        "robustifier[ring]: ring-1 has no reachable approach point yet"
    ]


def test_an_approach_point_against_a_wall_goes_out_pushed_off_and_is_drawn_where_it_was_sent():
    objects = TrustedObjects(rings(threshold=2), "ring")
    objects.set_map(room_grid())  # a wall at y = 0.95 .. 1.05 for x in -1 .. 1
    objects.add(ring(0.3, 0.93, (0.3, 0.85), stamp=1.0))
    out = objects.add(ring(0.3, 0.93, (0.3, 0.85), stamp=2.0))
    (item,) = out.objects
    assert item.obj.approach[1] == pytest.approx(0.85)  # the detections' own pose: no room there
    x, y, yaw = item.approach
    assert y < 0.8 and x == pytest.approx(0.3, abs=0.05)
    assert math.cos(yaw - math.atan2(0.93 - y, 0.3 - x)) == pytest.approx(1.0)  # faces the ring
    drawn = arrow(out.markers, "ring-1").pose.position
    assert (drawn.x, drawn.y) == pytest.approx((x, y))


def test_objects_merged_into_another_are_no_longer_remembered_and_the_merge_is_logged():
    objects = TrustedObjects(rings(min_distance=0.25, threshold=2, merge_distance=0.2), "ring")
    objects.set_map(room_grid())
    for i in range(3):
        objects.add(ring(0.0, 0.0, (0.0, -0.6), stamp=i))
    for i in range(2):
        objects.add(ring(0.3, 0.0, (0.3, -0.6), stamp=10 + i))
    assert sorted(objects.sent_approach) == ["ring-1", "ring-2"]
    outs = [objects.add(ring(0.15, 0.0, (0.15, -0.6), stamp=20 + i)) for i in range(6)]
    assert [line for out in outs for line in out.info] == ["robustifier[ring]: ring-2 merged into ring-1"]
    assert sorted(objects.sent_approach) == ["ring-1"]
    assert [item.object_id for item in outs[-1].objects] == ["ring-1"]
    drawn = {m.id for m in outs[-1].markers.markers if m.ns == "ring_approach"}
    assert drawn == {1}


def test_forget_drops_a_trusted_object_and_only_fresh_detections_bring_it_back():
    objects = TrustedObjects(rings(threshold=2), "ring")
    objects.set_map(room_grid())
    for i in range(2):
        objects.add(ring(0.0, 0.0, (0.0, -0.6), stamp=i))
    unknown = objects.forget("ring-9")
    assert unknown.reply == (False, "no trusted ring 'ring-9'") and unknown.warnings == []
    out = objects.forget("ring-1")
    assert out.reply == (True, "ring-1 forgotten")
    assert out.warnings == ["robustifier[ring]: ring-1 forgotten at the brain's request"]
    assert objects.resend().objects == [] and objects.sent_approach == {}
    assert not [m for m in out.markers.markers if m.ns == "ring_approach"]
    assert objects.add(ring(0.0, 0.0, (0.0, -0.6), stamp=5.0)).objects == []  # one detection: not trusted
    assert [item.object_id for item in objects.add(ring(0.0, 0.0, (0.0, -0.6), stamp=6.0)).objects] == [
        "ring-2"
    ]


def test_the_timer_resends_true_positives_and_the_candidates_with_room_when_a_topic_takes_them():
    detections = [
        ring(0.0, 0.0, (0.0, -0.6), stamp=0.0),
        ring(0.0, 0.0, (0.0, -0.6), stamp=1.0),  # ring-1, trusted
        ring(1.2, -1.2, (1.2, -0.6), stamp=2.0),  # seen once, room to approach it
        ring(1.5, 1.5, (4.0, 4.0), stamp=3.0),  # seen once, its approach far outside the map
    ]
    for topic, candidates in (("", []), ("/ring_candidates", ["ring-candidate-1"])):
        objects = TrustedObjects(rings(threshold=2, candidate_topic=topic), "ring")
        objects.set_map(room_grid())
        for detection in detections:
            objects.add(detection)
        out = objects.resend()
        assert [item.object_id for item in out.objects] == ["ring-1"]
        assert [item.object_id for item in out.candidates] == candidates
        assert out.markers is None  # nothing changed: the markers stay as they are
    assert out.candidates[0].approach == pytest.approx((1.2, -0.6, -math.pi / 2))
