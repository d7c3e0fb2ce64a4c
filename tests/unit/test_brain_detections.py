"""An ObjectDetection as the brain keeps it: fields mapped, and a NaN or foreign-frame one refused by name."""

from __future__ import annotations

import math

import pytest
import rospy
from sensor_msgs.msg import Image

from brain.detections import sighting, trusted_object
from erazem_ros.detections import detection_msg


def ring(frame: str = "map", x: float = 1.0, image: Image | None = None):
    approach = (1.0, 1.4, math.pi / 2)
    return detection_msg(
        rospy.Time(12.5),
        frame,
        "ring-3",
        "ring",
        (x, 2.0, 0.8),
        0.0,
        approach,
        colour="red",
        image=image,
        detection_count=7,
    )


def test_a_trusted_detection_keeps_its_place_approach_colour_label_and_count():
    obj = trusted_object(ring())
    assert (obj.id, obj.type, obj.colour, obj.label, obj.count) == ("ring-3", "ring", "red", "", 7)
    assert (obj.x, obj.y, obj.z) == (1.0, 2.0, 0.8)
    assert obj.approach == pytest.approx((1.0, 1.4, math.pi / 2))
    assert obj.image is None, "an empty picture is no picture"
    crop = Image(height=1, width=1, encoding="rgb8", step=3, data=bytes(3))
    assert trusted_object(ring(image=crop)).image is crop


def test_an_empty_frame_is_the_map_and_another_frame_or_a_nan_is_refused_by_name():
    assert trusted_object(ring(frame="")).x == 1.0
    with pytest.raises(ValueError, match=r"ring ring-3 in frame 'odom', not 'map'"):
        trusted_object(ring(frame="odom"))
    with pytest.raises(ValueError, match=r"ring ring-3 at \(nan, 2.0, 0.8\), approach .* is not finite"):
        trusted_object(ring(x=float("nan")))
    msg = ring()
    msg.approaching_point_pose.position.y = math.inf
    with pytest.raises(ValueError, match="is not finite"):
        trusted_object(msg)


def test_a_raw_detection_is_a_sighting_stamped_in_sim_seconds():
    assert sighting(ring()) == sighting(ring())
    seen = sighting(ring())
    assert (seen.stamp, seen.type, seen.colour, seen.x, seen.y) == (12.5, "ring", "red", 1.0, 2.0)
    with pytest.raises(ValueError):
        sighting(ring(frame="odom"))
