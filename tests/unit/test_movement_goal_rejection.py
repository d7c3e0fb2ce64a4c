"""Which /movement goals the action server rejects, and the reason it gives."""

import pytest

from movement.tasks import KINDS, goal_rejection


@pytest.mark.parametrize("kind", KINDS)
def test_every_kind_in_the_map_frame_is_accepted_at_either_placement(kind):
    for placement in ("end", "now"):
        assert goal_rejection(kind, placement, "map", "map") is None


@pytest.mark.parametrize("kind", ["localise", "wander", "toss_coin", "pick_ring", "drop_ring", "offer_ring"])
def test_kinds_that_need_no_target_are_accepted_without_one(kind):
    assert goal_rejection(kind, "end", "", "map") is None


def test_an_unknown_kind_or_placement_is_rejected_naming_the_known_kinds():
    reason = goal_rejection("dance", "end", "map", "map")
    assert "kind 'dance'" in reason and "fine_approach" in reason
    assert "placement 'soon'" in goal_rejection("approach", "soon", "map", "map")


@pytest.mark.parametrize("kind", ["approach", "fine_approach"])
def test_a_drive_without_a_target_is_rejected(kind):
    assert goal_rejection(kind, "end", "", "map") == f"{kind} needs a target in map"


@pytest.mark.parametrize("kind", ["approach", "fine_approach", "toss_coin", "pick_ring"])
def test_a_target_in_another_frame_is_rejected_naming_both_frames(kind):
    assert goal_rejection(kind, "now", "odom", "map") == "target must be in map, got 'odom'"
