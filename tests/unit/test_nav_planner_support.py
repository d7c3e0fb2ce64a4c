"""The planner node's pure helpers (navigation.planner_support)."""

import math

import numpy as np
import pytest

from erazem_ros.node import goal_yaw
from navigation.planner_support import live_layer_note, subsampled_beams


def test_goal_yaw_normalises_the_quaternion():
    half = math.pi / 4  # a quarter turn, scaled by 3
    assert goal_yaw(0.0, 0.0, 3 * math.sin(half), 3 * math.cos(half)) == pytest.approx(math.pi / 2)


@pytest.mark.parametrize("quaternion", [(0, 0, 0, 0), (0, 0, float("nan"), 1), (0, 0, float("inf"), 1)])
def test_goal_yaw_refuses_a_zero_or_non_finite_quaternion(quaternion):
    with pytest.raises(ValueError, match="not a valid quaternion"):
        goal_yaw(*quaternion)


def test_subsampled_beams_keeps_every_step_th_beam_with_its_angle():
    ranges, angles = subsampled_beams([1.0, 2.0, 3.0, 4.0, 5.0], -0.2, 0.1, 2)
    assert ranges.tolist() == [1.0, 3.0, 5.0]
    assert np.allclose(angles, [-0.2, 0.0, 0.2])


def test_subsampled_beams_treats_a_step_below_one_as_one():
    ranges, _ = subsampled_beams([1.0, 2.0], 0.0, 0.1, 0)
    assert ranges.tolist() == [1.0, 2.0]


def test_live_layer_note_warns_only_when_the_localiser_is_unsure():
    assert live_layer_note(None, True, 0.5) is None
    warn, text = live_layer_note(12, True, 0.456)
    assert warn and "position sd 0.46 m): 12 live obstacle cells cleared" in text
    warn, text = live_layer_note(3, False, 0.05)
    assert not warn and text == "planner: 3 live obstacle cells marked just after relocalising cleared"
