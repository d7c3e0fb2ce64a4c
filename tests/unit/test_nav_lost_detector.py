"""Kidnap detection: the localiser notices it was carried away and converges again;
it never fires on a well-localised drive, nor when an unmapped well fills the view."""

import math

import numpy as np
import pytest
from test_nav_localisation import LASER, asymmetric_room, drive, room_with_unmapped_well, scan_at, square_loop

from navigation.likelihood_field import LaserModelConfig
from navigation.localiser import Localiser, UpdateConfig, compose
from navigation.lost_detector import LostConfig, LostDetector, see_through_share
from navigation.particle_filter import FilterConfig


def localiser_at(grid, start, seed):
    localiser = Localiser(FilterConfig(), LaserModelConfig(), UpdateConfig(), np.random.default_rng(seed))
    localiser.set_map(grid)
    localiser.set_pose(start, np.diag([0.01, 0.01, 0.003]))
    return localiser


@pytest.mark.parametrize(("seed", "jump"), [(11, (1.0, 0.0)), (12, (0.0, 1.0)), (13, (0.7, 0.7))])
def test_a_robot_kidnapped_one_metre_mid_drive_is_found_again_within_centimetres(seed, jump):
    grid = asymmetric_room()
    rng = np.random.default_rng(seed)
    start = (-3.0, -2.0, 0.0)
    localiser = localiser_at(grid, start, seed)
    loop = square_loop(repeats=3)
    before = drive(localiser, grid, start, loop[:40], rng)
    assert before[:, 0].max() < 0.1 and not localiser.lost_reports
    truth = start
    for v, w, dt in loop[:40]:
        truth = compose(truth, (v * dt, 0.0, w * dt))
    kidnapped = (truth[0] + jump[0], truth[1] + jump[1], truth[2])
    after = drive(localiser, grid, kidnapped, loop[40:], rng)
    assert after[0, 0] > 0.5, "the filter cannot know at once"
    assert len(localiser.lost_reports) >= 1 and "particles re-spread" in localiser.lost_reports[0]
    assert after[-60:, 0].max() < 0.1, f"not found again: last errors {after[-5:, 0]}"
    assert after[-60:, 1].max() < math.radians(5)


def test_a_well_localised_drive_is_never_called_lost():
    grid = asymmetric_room()
    localiser = localiser_at(grid, (-3.0, -2.0, 0.0), 5)
    errors = drive(localiser, grid, (-3.0, -2.0, 0.0), square_loop(), np.random.default_rng(5))
    assert errors[:, 0].max() < 0.1
    assert localiser.lost_reports == [] and localiser.lost.times_lost == 0


def test_an_unmapped_well_in_view_only_shortens_beams_and_contradicts_nothing():
    grid, world, well = room_with_unmapped_well()
    truth = (well[0] + 0.6, well[1], math.pi)  # facing the well, the wall behind it
    share = see_through_share(
        grid, truth, scan_at(world, truth, np.random.default_rng(3)), LASER, 60, LostConfig()
    )
    assert share == 0.0
    wrong = (truth[0] - 1.0, truth[1], truth[2])  # 1 m nearer the dividing wall than the robot is
    share = see_through_share(
        grid, wrong, scan_at(world, truth, np.random.default_rng(3)), LASER, 60, LostConfig()
    )
    assert share > 0.3


def test_the_detector_needs_a_streak_and_can_be_switched_off():
    detector = LostDetector(LostConfig(lost_updates=3))
    # a clean scan ends the streak; a scan too thin to judge (None) neither ends nor extends it
    assert [detector.judge(s) for s in (0.9, 0.9, 0.0, 0.9, None, 0.9)] == [False] * 6
    assert detector.judge(0.9) is True and detector.times_lost == 1
    assert detector.spread_sd == pytest.approx((0.7, 0.35))
    for _ in range(3):  # lost again before holding on: twice as wide
        detector.judge(0.9)
    assert detector.losses_in_a_row == 2 and detector.spread_sd == pytest.approx((1.4, 0.7))
    for _ in range(10):  # lost_clean_updates clean updates: found, the next spread is narrow again
        detector.judge(0.0)
    assert detector.losses_in_a_row == 0
    off = LostDetector(LostConfig(lost_updates=0))
    assert not any(off.judge(1.0) for _ in range(10))
    with pytest.raises(ValueError, match="lost_see_through_share"):
        LostConfig(lost_see_through_share=0.0)
