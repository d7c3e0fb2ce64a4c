"""Kidnap detection: the scan contradicts the map at the estimate.

A converged particle filter does not notice that the robot was carried away:
every particle is equally wrong, so their weights stay even. What does notice
is the scan at the estimate. Two kinds of beam contradict it:
- a beam that reaches well past the wall the map puts on its way
  (`lost_see_through_distance`): nothing unmapped explains it, so a share of
  `lost_see_through_share` of the scan is enough;
- a beam that ends well short of the mapped wall. Wells, cubes and people stand
  in front of walls and are not on the map, so one such beam is no evidence;
  but a well or a cube fills well under half of the Kinect's 58 deg view from
  where the robot stands, so `lost_short_share` of the scan is. Without it a
  robot carried 1 m towards the wall it faced (or along a featureless wall)
  stayed lost: every beam ended short, none reached through.
Beams the map ends nearer than `lost_near_range` are not judged: next to a
wall's end, a few centimetres of pose error swing its edge across many beams
(gen_1, backing away from a well beside a wall end: 40 % of a well-localised
scan "reached past" a wall 0.25 m away).
Nor are scans mostly blind (more than `lost_max_blind_share` of the beams without a return
because something stands nearer than the sensor's range_min): standing 0.36 m from a well to
toss a coin, the well blinds two thirds of the Kinect's view, and the few beams left may all end
on another unmapped well (gen_1033: 78 % of them "short", a well-localised filter re-spread and
settled 0.8 m, then 1.9 m, off). What is left of such a view says nothing about where the robot is.
Scans taken while the base turns faster than `lost_max_turn_rate` are not judged
either: a sensor whose stamp is off by dt turns the scan by the turn rate times dt
against the map (depth stamped 100 ms late at the wander's 0.6 rad/s: 3.4 deg, and
33-45 % of a gen_4 scan "reached past" wall ends, three false alarms in one mission,
each re-spread leaving the estimate up to 30 cm off). A kidnap is then found as soon
as the turn ends.
Only a confident filter is judged (position sd below `lost_confident_sd`): a
wide one, just (re)initialised, is still converging and its mean may well
contradict the scan. When `lost_updates` judged scans in a row contradict the
estimate, it is wrong and the filter is re-spread around it (`lost_spread_xy`,
`lost_spread_yaw`): the same wide cloud that lets a 1 m wrong start converge.
If the filter settles on a wrong place and is lost again, each further spread
is `lost_spread_growth` times wider, until `lost_clean_updates` clean scans in
a row show it found the robot. amcl's augmented MCL (random particles over the
whole map) does this blindly; it once kidnapped a well-localised filter here
(localiser.yaml).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.transforms import matrix_from_pose2d, pose2d_from_matrix
from navigation.likelihood_field import Scan
from navigation.raycast import cast_ranges

Pose2 = tuple[float, float, float]


@dataclass(frozen=True)
class LostConfig:
    """When the estimate counts as lost (config/localiser.yaml documents each)."""

    lost_see_through_distance: float = 0.3
    lost_see_through_share: float = 0.3
    lost_short_share: float = 0.7
    lost_near_range: float = 0.6
    lost_max_blind_share: float = 0.5
    lost_updates: int = 5
    lost_min_beams: int = 10
    lost_spread_xy: float = 0.7
    lost_spread_yaw: float = 0.35
    lost_spread_growth: float = 2.0
    lost_clean_updates: int = 10
    lost_confident_sd: float = 0.15
    lost_max_turn_rate: float = 0.3

    def __post_init__(self) -> None:
        if self.lost_see_through_distance <= 0.0 or not 0.0 < self.lost_see_through_share <= 1.0:
            raise ValueError(
                "lost_see_through_distance must be positive and lost_see_through_share in (0, 1]"
            )
        if not 0.0 < self.lost_short_share <= 1.0:
            raise ValueError("lost_short_share must be in (0, 1]")
        if self.lost_near_range < 0.0:
            raise ValueError("lost_near_range must be >= 0")
        if not 0.0 <= self.lost_max_blind_share <= 1.0:
            raise ValueError("lost_max_blind_share must be in [0, 1]")
        if self.lost_updates < 0 or self.lost_min_beams < 1:
            raise ValueError("lost_updates must be >= 0 (0: off) and lost_min_beams >= 1")
        if self.lost_spread_xy <= 0.0 or self.lost_spread_yaw <= 0.0 or self.lost_spread_growth < 1.0:
            raise ValueError("lost_spread_xy and lost_spread_yaw must be positive, lost_spread_growth >= 1")
        if self.lost_clean_updates < 1 or self.lost_confident_sd <= 0.0:
            raise ValueError("lost_clean_updates must be >= 1 and lost_confident_sd positive")
        if self.lost_max_turn_rate < 0.0:
            raise ValueError("lost_max_turn_rate must be >= 0 (0: judge scans at any turn rate)")


@dataclass(frozen=True)
class Contradiction:
    """Shares of a scan's beams that end past (`through`) and short of (`short`) the mapped walls."""

    through: float
    short: float


def scan_contradiction(
    grid: OccupancyGrid,
    estimate: Pose2,
    scan: Scan,
    laser_pose: Pose2,
    max_beams: int,
    config: LostConfig,
) -> Contradiction | None:
    """How much of the scan the map at `estimate` contradicts; None with too few beams, or when
    more than lost_max_blind_share of them are blind (NaN or nearer than range_min)."""
    if scan.blind_share() > config.lost_max_blind_share:
        return None
    ranges, angles = scan.valid_beams(max_beams)
    sensor = pose2d_from_matrix(matrix_from_pose2d(*estimate) @ matrix_from_pose2d(*laser_pose))
    expected = cast_ranges(grid, sensor, angles, scan.range_max)
    far = expected >= config.lost_near_range
    ranges, expected = ranges[far], expected[far]
    if len(ranges) < config.lost_min_beams:
        return None
    margin = config.lost_see_through_distance
    return Contradiction(
        through=float(np.mean(ranges > expected + margin)),
        short=float(np.mean(ranges < expected - margin)),
    )


class LostDetector:
    """Counts consecutive judged scans that contradict the estimate."""

    def __init__(self, config: LostConfig):
        self.config = config
        self.streak = 0  # consecutive contradicting scans
        self.clean = 0  # consecutive clean scans
        self.losses_in_a_row = 0  # spreads since the filter last held on for lost_clean_updates
        self.last: Contradiction | None = None
        self.times_lost = 0

    def contradicts(self, seen: Contradiction) -> bool:
        cfg = self.config
        return seen.through > cfg.lost_see_through_share or seen.short > cfg.lost_short_share

    def judge(self, seen: Contradiction | None) -> bool:
        """True once `lost_updates` judged scans in a row contradicted the map (the streak then starts over).

        A scan too thin to judge (None) neither ends nor extends a streak.
        """
        self.last = seen
        cfg = self.config
        if cfg.lost_updates == 0 or seen is None:
            return False
        if not self.contradicts(seen):
            self.streak = 0
            self.clean += 1
            if self.clean >= cfg.lost_clean_updates:
                self.losses_in_a_row = 0
            return False
        self.clean = 0
        self.streak += 1
        if self.streak < cfg.lost_updates:
            return False
        self.streak = 0
        self.times_lost += 1
        self.losses_in_a_row += 1
        return True

    @property
    def spread_sd(self) -> tuple[float, float]:
        """(xy m, yaw rad) sd of the next spread: wider each time the filter stays lost (yaw at most pi)."""
        cfg = self.config
        growth = cfg.lost_spread_growth ** max(self.losses_in_a_row - 1, 0)
        return cfg.lost_spread_xy * growth, min(cfg.lost_spread_yaw * growth, math.pi)

    def spread_covariance(self) -> np.ndarray:
        xy, yaw = self.spread_sd
        return np.diag([xy**2, xy**2, yaw**2])

    def describe(self, estimate: Pose2) -> str:
        """Why the filter was re-spread, for the node's log."""
        cfg = self.config
        xy, yaw = self.spread_sd
        seen = self.last or Contradiction(0.0, 0.0)
        return (
            f"lost: {100 * seen.through:.0f} % of the scan ends more than {cfg.lost_see_through_distance:.2f} m "
            f"past and {100 * seen.short:.0f} % short of the mapped walls at ({estimate[0]:.2f}, "
            f"{estimate[1]:.2f}, {estimate[2]:.2f}) for {cfg.lost_updates} scans; particles re-spread "
            f"around it (sd {xy:.2f} m, {math.degrees(yaw):.0f} deg; lost {self.losses_in_a_row} time(s) in a row)"
        )
