"""Kidnap detection: the localiser notices it was carried away, driving or standing, towards a
wall or away from it, and converges again; it never fires on a well-localised drive, nor when an
unmapped well fills much of the view."""

import math

import numpy as np
import pytest
from test_nav_localisation import (
    LASER,
    asymmetric_room,
    drive,
    room_with_unmapped_well,
    scan_at,
    square_loop,
    with_round_objects,
)

from navigation.likelihood_field import LaserModelConfig
from navigation.localiser import Localiser, UpdateConfig, compose
from navigation.lost_detector import Contradiction, LostConfig, LostDetector, scan_contradiction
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


def test_an_unmapped_well_in_view_shortens_beams_but_contradicts_too_little_of_the_scan():
    grid, world, well = room_with_unmapped_well()
    truth = (well[0] + 0.6, well[1], math.pi)  # facing the well, the wall behind it
    seen = scan_contradiction(
        grid, truth, scan_at(world, truth, np.random.default_rng(3)), LASER, 60, LostConfig()
    )
    assert seen.through == 0.0
    assert 0.2 < seen.short < 0.7, "the well fills a good part of the view, not most of it"
    assert not LostDetector(LostConfig()).contradicts(seen)
    wrong = (truth[0] - 0.8, truth[1], truth[2])  # 0.8 m nearer the dividing wall than the robot is
    seen = scan_contradiction(
        grid, wrong, scan_at(world, truth, np.random.default_rng(3)), LASER, 60, LostConfig()
    )
    assert seen.through > 0.3


def test_a_robot_carried_towards_the_wall_it_faces_ends_every_beam_short():
    """Nothing reaches through a wall then: before lost_short_share, this kidnap went unnoticed."""
    grid = asymmetric_room()
    truth = (-2.0, -1.0, math.pi)  # 1.9 m from the west wall, facing it, nothing else in view
    wrong = (-1.0, -1.0, math.pi)  # the estimate, 1 m further from it
    seen = scan_contradiction(
        grid, wrong, scan_at(grid, truth, np.random.default_rng(4)), LASER, 60, LostConfig()
    )
    assert seen.through == 0.0 and seen.short > 0.9
    assert LostDetector(LostConfig()).contradicts(seen)


def test_a_robot_kidnapped_while_it_stands_is_called_lost_before_it_drives_and_found_again():
    grid = asymmetric_room()
    rng = np.random.default_rng(21)
    start = (-3.0, -2.0, 0.0)
    localiser = localiser_at(grid, start, 21)
    loop = square_loop(repeats=3)
    _, odom = drive(localiser, grid, start, loop[:40], rng, with_odom=True)
    truth = start
    for v, w, dt in loop[:40]:
        truth = compose(truth, (v * dt, 0.0, w * dt))
    updates = localiser.updates
    kidnapped = (truth[0] + 0.8, truth[1] - 0.6, truth[2])  # 1 m
    standing = drive(localiser, grid, kidnapped, [(0.0, 0.0, 0.1)] * 10, rng, odom=odom)
    assert localiser.updates == updates, "a standing robot does not update the filter"
    assert len(localiser.lost_reports) == 1 and "short of the mapped walls" in localiser.lost_reports[0]
    assert standing[-1, 0] > 0.5
    after = drive(localiser, grid, kidnapped, loop[40:], rng, odom=odom)
    assert after[-60:, 0].max() < 0.1, f"not found again: last errors {after[-5:, 0]}"


def test_a_well_localised_robot_standing_before_an_unmapped_well_is_never_called_lost():
    grid, world, well = room_with_unmapped_well()
    truth = (well[0] + 0.6, well[1], math.pi)
    localiser = localiser_at(grid, truth, 8)
    rng = np.random.default_rng(8)
    approach = [(0.1, 0.0, 0.1)] * 5 + [(0.0, 0.0, 0.1)] * 50  # 5 cm nearer, then a long stand
    errors = drive(localiser, world, truth, approach, rng)
    assert errors[:, 0].max() < 0.1
    assert localiser.lost.times_lost == 0


def test_a_filter_still_spread_wide_is_not_judged():
    grid = asymmetric_room()
    truth = (-2.0, 1.0, math.pi)
    localiser = localiser_at(grid, (-1.0, 1.0, math.pi), 9)
    localiser.set_pose((-1.0, 1.0, math.pi), np.diag([0.25, 0.25, 0.01]))  # 0.5 m sd: converging
    rng = np.random.default_rng(9)
    localiser.process_scan((0.0, 0.0, 0.0), scan_at(grid, truth, rng), LASER)
    for _ in range(10):  # standing: every scan contradicts the mean, none is judged
        localiser.process_scan((0.0, 0.0, 0.0), scan_at(grid, truth, rng), LASER)
    assert localiser.lost.times_lost == 0 and localiser.lost.last is None


def test_the_detector_needs_a_streak_and_can_be_switched_off():
    detector = LostDetector(LostConfig(lost_updates=3))
    far, near, clean = Contradiction(0.9, 0.0), Contradiction(0.0, 0.9), Contradiction(0.1, 0.5)
    # a clean scan ends the streak; a scan too thin to judge (None) neither ends nor extends it
    assert [detector.judge(s) for s in (far, near, clean, far, None, near)] == [False] * 6
    assert detector.judge(far) is True and detector.times_lost == 1
    assert detector.spread_sd == pytest.approx((0.7, 0.35))
    for _ in range(3):  # lost again before holding on: twice as wide
        detector.judge(near)
    assert detector.losses_in_a_row == 2 and detector.spread_sd == pytest.approx((1.4, 0.7))
    for _ in range(10):  # lost_clean_updates clean scans: found, the next spread is narrow again
        detector.judge(clean)
    assert detector.losses_in_a_row == 0
    off = LostDetector(LostConfig(lost_updates=0))
    assert not any(off.judge(far) for _ in range(10))
    with pytest.raises(ValueError, match="lost_see_through_share"):
        LostConfig(lost_see_through_share=0.0)
    with pytest.raises(ValueError, match="lost_short_share"):
        LostConfig(lost_short_share=1.5)


def test_beams_the_map_ends_near_the_robot_are_not_judged():
    """Facing a wall's end 0.25 m away, 3 cm and 2 deg of pose error swing its edge across a
    third of the view: judged, those beams called a well-localised robot lost."""
    grid = asymmetric_room()
    estimate = (0.05, 0.75, -math.pi / 2)  # the dividing wall ends at y = 0.5, x 0 to 0.1
    truth = (0.08, 0.72, -math.pi / 2 + 0.03)
    scan = scan_at(grid, truth, np.random.default_rng(6))
    only_near = LostConfig(lost_near_range=0.0, lost_max_blind_share=1.0)  # the near-range rule alone
    every_beam = scan_contradiction(grid, estimate, scan, LASER, 60, only_near)
    assert every_beam.through > 0.3, "the false alarm this guards against"
    far_beams = scan_contradiction(grid, estimate, scan, LASER, 60, LostConfig(lost_max_blind_share=1.0))
    assert far_beams.through == 0.0 and not LostDetector(LostConfig()).contradicts(far_beams)
    with pytest.raises(ValueError, match="lost_near_range"):
        LostConfig(lost_near_range=-1.0)


def test_a_view_blinded_by_the_well_it_stands_at_is_not_judged():
    """gen_1033: 0.36 m from a well to toss a coin, the well blinds most of the view (nearer than
    the Kinect sees) and the beams left end on another well 2 m away: 'short' of the map, which
    re-spread a well-localised filter. A blind view is not judged; a kidnap there is found once
    the robot turns away (the kidnap tests above still pass)."""
    grid = asymmetric_room()
    robot = (1.64, 0.5, 0.157)  # a well 0.36 m ahead blinds the right of the view, a cube the left
    world = with_round_objects(grid, [(2.0, 0.5, 0.12), (3.56, 1.57, 0.4)])
    scan = scan_at(world, robot, np.random.default_rng(2))
    judged_anyway = scan_contradiction(grid, robot, scan, LASER, 60, LostConfig(lost_max_blind_share=1.0))
    assert judged_anyway is not None and judged_anyway.short > 0.7, "the false alarm this guards against"
    assert scan_contradiction(grid, robot, scan, LASER, 60, LostConfig()) is None
    with pytest.raises(ValueError, match="lost_max_blind_share"):
        LostConfig(lost_max_blind_share=1.5)


def turn_in_place(localiser, grid, pose, rate, steps, rng, odom=(0.0, 0.0, 0.0), t=0.0):
    """Turn at `rate` rad/s with a stamped scan every 0.1 s; returns the pose, odometry and time."""
    for _ in range(steps):
        pose, odom, t = (
            (pose[0], pose[1], pose[2] + rate * 0.1),
            (odom[0], odom[1], odom[2] + rate * 0.1),
            t + 0.1,
        )
        localiser.process_scan(odom, scan_at(grid, pose, rng), LASER, stamp=t)
    return pose, odom, t


def test_a_kidnap_found_while_turning_fast_is_called_lost_once_the_turn_ends():
    """Scans taken while the base turns faster than lost_max_turn_rate are not judged (a sensor's
    time offset turns them against the map); a kidnap is still found when the turn ends."""
    grid = asymmetric_room()
    rng = np.random.default_rng(43)
    start = (-3.0, -2.0, 0.0)
    localiser = localiser_at(grid, start, 43)
    localiser.process_scan((0.0, 0.0, 0.0), scan_at(grid, start, rng), LASER, stamp=0.0)
    kidnapped = (-2.2, -1.4, 0.0)  # 1 m away, the estimate still at the start
    pose, odom, t = turn_in_place(localiser, grid, kidnapped, rate=0.6, steps=10, rng=rng)
    assert localiser.lost.times_lost == 0, "not judged while the base turns at 0.6 rad/s"
    for _ in range(8):  # standing
        t += 0.1
        localiser.process_scan(odom, scan_at(grid, pose, rng), LASER, stamp=t)
    assert localiser.lost.times_lost == 1 and localiser.turn_rate == 0.0
    with pytest.raises(ValueError, match="lost_max_turn_rate"):
        LostConfig(lost_max_turn_rate=-0.1)
