"""A trusted well is confirmed by raw detections near it, made since the robot set off towards it."""

import math

import pytest

from brain.memory import TrustedObject
from brain.sightings import Sighting, confirmation

WELL = TrustedObject("cylinder-1", "cylinder", 1.0, -1.5, 0.2, (0.4, -1.5, 0.0), colour="green")


def test_a_fresh_detection_near_the_trusted_place_confirms_it():
    seen, why = confirmation([Sighting(10.0, "cylinder", "green", 1.1, -1.45)], WELL, 9.0, 0.3)
    assert seen and why == "seen 1 times within 0.30 m of (1.00, -1.50)"


def test_old_far_or_other_objects_do_not_confirm_and_the_reason_says_where_it_was_seen():
    sightings = [
        Sighting(5.0, "cylinder", "green", 1.0, -1.5),  # before setting off: the old place, stale
        Sighting(10.0, "cylinder", "red", 1.0, -1.5),  # another well there
        Sighting(10.0, "ring", "green", 1.0, -1.5),  # a ring of her colour
        Sighting(11.0, "cylinder", "green", -1.0, -1.5),  # the well, moved 2 m
    ]
    seen, why = confirmation(sightings, WELL, 9.0, 0.3)
    assert not seen and why == "seen only 2.00 m from (1.00, -1.50), at (-1.00, -1.50)"
    seen, why = confirmation(sightings[:3], WELL, 9.0, 0.3)
    assert (
        not seen and why == "not seen near (1.00, -1.50) on the way to it (1 cylinders of other colours seen)"
    )


def test_a_detection_whose_colour_was_not_read_confirms_where_the_object_was_trusted():
    for colour in ("unknown", ""):
        seen, why = confirmation([Sighting(10.0, "cylinder", colour, 1.05, -1.5)], WELL, 9.0, 0.3)
        assert seen and why == "seen 1 times within 0.30 m of (1.00, -1.50)"
    seen, _ = confirmation([Sighting(10.0, "cylinder", "unknown", 1.6, -1.5)], WELL, 9.0, 0.3)
    assert not seen


def test_a_fresh_position_is_the_median_of_the_near_sightings_since_then():
    from brain.sightings import fresh_sightings, median_point, spread

    ring = TrustedObject("ring-1", "ring", 1.0, 2.0, 0.8, (1.0, 1.4, 0.0), colour="red")
    sightings = [
        Sighting(5.0, "ring", "red", 1.5, 2.0),  # before `since`
        Sighting(11.0, "ring", "red", 1.03, 2.01),
        Sighting(11.5, "ring", "unknown", 1.02, 1.98),  # colour unread: still this ring
        Sighting(12.0, "ring", "red", 1.04, 2.02),
        Sighting(12.5, "ring", "red", 1.6, 2.0),  # too far from the estimate: another ring
        Sighting(12.5, "ring", "green", 1.0, 2.0),  # another colour
        Sighting(13.0, "cylinder", "red", 1.0, 2.0),  # another kind
    ]
    points = fresh_sightings(sightings, ring, 10.0, 0.3)
    assert len(points) == 3 and median_point(points) == pytest.approx((1.03, 2.01))
    assert spread(points) == pytest.approx(math.hypot(0.02, 0.04))  # (1.02, 1.98) to (1.04, 2.02)
    assert spread(points[:1]) == 0.0
    assert fresh_sightings(sightings, ring, 20.0, 0.3) == []


def test_frames_of_a_fast_turn_do_not_outvote_the_standing_ones():
    """The ring detector sees every frame of a turn, one a second standing; frames of a turn with
    the depth late sit 10 cm along the wall."""
    from brain.sightings import fresh_sightings, median_point

    ring = TrustedObject("ring-5", "ring", 1.31, 2.10, 0.8, (1.31, 1.5, 1.57), colour="blue")
    turning = [Sighting(10.0 + 0.1 * i, "ring", "blue", 1.30, 2.11, turn_rate=0.6) for i in range(5)]
    standing = [Sighting(11.0 + i, "ring", "blue", 1.41, 2.10, turn_rate=0.0) for i in range(3)]
    unknown_rate = [Sighting(14.5, "ring", "blue", 1.42, 2.10)]  # no pose then: not judged
    points = fresh_sightings(turning + standing + unknown_rate, ring, 9.0, 0.3, max_turn_rate=0.3)
    assert len(points) == 4 and median_point(points)[0] == pytest.approx(1.41)
    points = fresh_sightings(turning + standing, ring, 9.0, 0.3)
    assert len(points) == 8 and median_point(points)[0] == pytest.approx(1.30), (
        "without the limit the turn's frames win"
    )
