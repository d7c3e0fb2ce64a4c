"""The amcl-like localiser without ROS: gating on odometry, filter steps, map -> odom.

`process_scan` is called for each scan with the odometry pose (odom ->
base_footprint) at the scan's stamp. The filter moves and weighs only once the
robot has travelled update_min_d or turned update_min_a since the last update
(as amcl does: a standing robot would otherwise collapse its particle cloud on
repeated, correlated scans), and resamples every resample_interval updates.
A particle standing in a wall or in unknown space is implausible whatever it
sees: its log-likelihood gets off_map_log_penalty.
Between updates the estimate follows odometry through the map -> odom transform.
A confident filter does not weigh a scan taken while the base turns faster than
measure_max_turn_rate: a depth image stamped off its capture (100 ms is a fault the
simulator has) is turned against the map by rate x offset, and those updates left the
estimate 4-6 deg off once the robot stood still, where no update comes to correct it.
Such a scan only moves the particles; the first scan after the turn slows is weighed,
moved enough or not.
A kidnapped robot's scan contradicts the map at the estimate; then the
particles are spread wide around it again (lost_detector.py). That check runs
on every scan, also while the robot stands: a robot carried away while it
talks to someone must not drive off from where it was.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.transforms import matrix_from_pose2d, normalize_angle, pose2d_from_matrix
from erazem_ros.saved_state import saved_by_this_launch, tagged
from navigation.cpu_meter import CpuMeter
from navigation.likelihood_field import LaserModelConfig, LikelihoodField, Scan, free_space_sampler
from navigation.lost_detector import LostConfig, LostDetector, scan_contradiction
from navigation.particle_filter import FilterConfig, ParticleFilter

Pose2 = tuple[float, float, float]


@dataclass(frozen=True)
class UpdateConfig:
    """When to update and how to read the estimate (config/localiser.yaml documents each)."""

    update_min_d: float = 0.05
    update_min_a: float = 0.1
    resample_interval: int = 1
    cluster_radius: float = 0.75
    random_particle_clearance: float = 0.18
    off_map_log_penalty: float = -50.0
    measure_max_turn_rate: float = 0.3
    measure_gate_sd: float = 0.1


def compose(a: Pose2, b: Pose2) -> Pose2:
    """Pose b expressed in a's frame, put into the world: a * b."""
    return pose2d_from_matrix(matrix_from_pose2d(*a) @ matrix_from_pose2d(*b))


def inverse(a: Pose2) -> Pose2:
    return pose2d_from_matrix(np.linalg.inv(matrix_from_pose2d(*a)))


@dataclass(frozen=True)
class ScanStep:
    """What one scan did, for the node to publish: map -> odom (None before a pose), the
    re-spreads it caused, and the estimate (pose, covariance, particles) after an update or a
    re-spread (None otherwise: between updates only map -> odom is sent)."""

    updated: bool
    lost: list[str]
    map_to_odom: Pose2 | None
    estimate: tuple[Pose2, np.ndarray, np.ndarray] | None


class Localiser:
    """Particle filter + likelihood field + odometry gating."""

    def __init__(
        self,
        filter_config: FilterConfig,
        laser_config: LaserModelConfig,
        update_config: UpdateConfig,
        rng: np.random.Generator | None = None,
        lost_config: LostConfig | None = None,
    ):
        self.rng = rng if rng is not None else np.random.default_rng()
        self.filter_config = filter_config
        self.laser_config = laser_config
        self.update_config = update_config
        self.filter = ParticleFilter(filter_config, self.rng)
        self.field: LikelihoodField | None = None
        self.odom_at_update: Pose2 | None = None
        self.pose_at_update: Pose2 | None = None
        self.cov_at_update: np.ndarray | None = None  # the estimate's covariance at the last update
        self.updates = 0
        self.pending_pose: tuple[Pose2, np.ndarray] | None = None
        self.resume_anchor: tuple[Pose2, np.ndarray] | None = None  # a respawned node's saved map -> odom
        self.lost = LostDetector(lost_config or LostConfig())
        self.lost_reports: list[str] = []  # why the filter was re-spread; the node logs and clears them
        self.turn_rate = 0.0  # rad/s of the base between the last two scans (odometry), 0 without stamps
        self._last_scan: tuple[float, float] | None = None  # (stamp s, odometry yaw) of the last scan
        self.measurement_pending = False  # the last update only moved the particles (a fast turn)

    @property
    def ready(self) -> bool:
        return self.field is not None and self.filter.initialised

    def set_map(self, grid: OccupancyGrid) -> None:
        self.field = LikelihoodField(grid, self.laser_config)
        self.filter.uniform_sampler = free_space_sampler(
            grid, self.rng, self.update_config.random_particle_clearance
        )

    def set_pose(self, pose: Pose2, covariance: np.ndarray) -> None:
        """(Re)initialise around a pose; the next scan anchors it to odometry."""
        self.filter.initialise_gaussian(*pose, covariance)
        self.pending_pose = (pose, covariance)
        self.odom_at_update = None
        self.pose_at_update = tuple(float(v) for v in pose)
        self.cov_at_update = np.asarray(covariance, dtype=float)

    def resume(self, map_to_odom: Pose2, covariance: np.ndarray) -> None:
        """Start from a saved map -> odom (a respawned node): the pose follows from the next odometry."""
        self.resume_anchor = (map_to_odom, np.asarray(covariance, dtype=float))

    def start(self, config: LocaliserNodeConfig, saved: object, run_id: str) -> str | None:
        """Start from the map -> odom this launch saved (`saved`, a respawned node goes on where
        the killed one was; what to log) or else from the configured initial pose (None)."""
        resumed = saved_map_to_odom(saved, run_id)
        if resumed is None:
            initial = (config.initial_pose_x, config.initial_pose_y, config.initial_pose_a)
            self.set_pose(initial, config.initial_covariance())
            return None
        self.resume(*resumed)
        return "localiser: restarted; resuming from the saved map -> odom ({:.2f}, {:.2f}, {:.2f})".format(
            *resumed[0]
        )

    def moved_enough(self, odom: Pose2) -> bool:
        if self.odom_at_update is None:
            return True
        cfg = self.update_config
        dist = math.hypot(odom[0] - self.odom_at_update[0], odom[1] - self.odom_at_update[1])
        turn = abs(float(normalize_angle(odom[2] - self.odom_at_update[2])))
        return dist >= cfg.update_min_d or turn >= cfg.update_min_a

    def process_scan(self, odom: Pose2, scan: Scan, laser_pose: Pose2, stamp: float | None = None) -> bool:
        """One scan with its odometry pose (and its stamp in s, for the turn rate); True when the
        filter was updated."""
        self._measure_turn_rate(odom, stamp)
        if self.resume_anchor is not None and self.field is not None:
            anchor, covariance = self.resume_anchor
            self.resume_anchor = None
            self.set_pose(compose(anchor, odom), covariance)
        if not self.ready:
            return False
        too_fast = self._too_fast_to_measure()
        if not self.moved_enough(odom) and (too_fast or not self.measurement_pending):
            if self.odom_at_update is not None:
                self._respread_if_lost(scan, laser_pose, odom)
            return False
        first = self.odom_at_update is None
        if not first:
            self.filter.predict(self.odom_at_update, odom)
            if too_fast:
                self.measurement_pending = True
                self.odom_at_update = odom
                self.pose_at_update, self.cov_at_update = self.pose_estimate()
                return True
        self.measurement_pending = False
        log_l, mean_beam, beams = self.field.log_likelihood(self.filter.particles, scan, laser_pose)
        if beams > 0:
            off_free = ~self.field.grid.is_free(self.filter.particles[:, 0], self.filter.particles[:, 1])
            log_l = np.where(off_free, log_l + self.update_config.off_map_log_penalty, log_l)
            self.filter.weigh(log_l, mean_beam)
            self.updates += 1
            if self.updates % self.update_config.resample_interval == 0:
                self.filter.resample()
        self.odom_at_update = odom
        self.pose_at_update, self.cov_at_update = self.pose_estimate()
        self.pending_pose = None
        if beams > 0 and not first:
            self._respread_if_lost(scan, laser_pose, odom)
        return True

    def step(
        self, odom: Pose2, scan: Scan, laser_pose: Pose2, stamp: float | None, meter: CpuMeter | None = None
    ) -> ScanStep:
        """`process_scan`, with what the node publishes after it; `meter` gets the thread CPU of
        each update that weighed a scan (a scan that does not move the robot enough, or only moves
        the particles in a fast turn, is not metered)."""
        cpu_start, weighed = time.thread_time(), self.updates
        updated = self.process_scan(odom, scan, laser_pose, stamp)
        if self.updates > weighed and meter is not None:
            meter.add(time.thread_time() - cpu_start)
        map_to_odom = self.map_to_odom(odom)
        lost, self.lost_reports = self.lost_reports, []
        estimate = None
        if updated or lost:  # a filter re-spread while the robot stands is published at once
            estimate = (self.pose_at_update, self.cov_at_update, self.filter.particles.copy())
        return ScanStep(updated, lost, map_to_odom, estimate)

    def _too_fast_to_measure(self) -> bool:
        """Whether this scan only moves the particles: the base turns faster than
        measure_max_turn_rate (0 = never) and the filter is sure within measure_gate_sd (a
        wide one, converging after a start or a kidnap, needs every scan)."""
        limit = self.update_config.measure_max_turn_rate
        if limit <= 0.0 or self.turn_rate <= limit or self.cov_at_update is None:
            return False
        return self._position_sd() <= self.update_config.measure_gate_sd

    def _position_sd(self) -> float:
        """The estimate's position sd (m) at the last update, the larger of x and y."""
        return math.sqrt(max(self.cov_at_update[0, 0], self.cov_at_update[1, 1]))

    def _measure_turn_rate(self, odom: Pose2, stamp: float | None) -> None:
        """The base's turn rate between this scan and the last one, from odometry."""
        if stamp is None:
            self.turn_rate, self._last_scan = 0.0, None
            return
        if self._last_scan is not None and stamp > self._last_scan[0]:
            turned = abs(float(normalize_angle(odom[2] - self._last_scan[1])))
            self.turn_rate = turned / (stamp - self._last_scan[0])
        self._last_scan = (stamp, odom[2])

    def _respread_if_lost(self, scan: Scan, laser_pose: Pose2, odom: Pose2) -> None:
        """Kidnapped (lost_detector.py): spread the particles wide around the estimate at `odom` again.

        A filter still spread wide (position sd over lost_confident_sd) is converging and not judged,
        nor a scan taken while the base turns faster than lost_max_turn_rate (a sensor's time
        offset turns it against the map).
        """
        if self._position_sd() > self.lost.config.lost_confident_sd:
            return
        max_rate = self.lost.config.lost_max_turn_rate
        if max_rate > 0.0 and self.turn_rate > max_rate:
            return
        estimate = compose(self.map_to_odom(), odom)
        seen = scan_contradiction(
            self.field.grid, estimate, scan, laser_pose, self.laser_config.max_beams, self.lost.config
        )
        if self.lost.judge(seen):
            self.lost_reports.append(self.lost.describe(estimate))
            self.filter.initialise_gaussian(*estimate, self.lost.spread_covariance())
            self.odom_at_update = odom
            self.pose_at_update, self.cov_at_update = self.pose_estimate()

    def pose_estimate(self) -> tuple[Pose2, np.ndarray]:
        mean, cov = self.filter.estimate(self.update_config.cluster_radius)
        return (float(mean[0]), float(mean[1]), float(mean[2])), cov

    def map_to_odom(self, odom_now: Pose2 | None = None) -> Pose2 | None:
        """map -> odom such that map -> base = estimate at the last update.

        Before the first update (pose just set) `odom_now` anchors the given pose.
        """
        if self.pose_at_update is None:
            return None
        anchor = self.odom_at_update if self.odom_at_update is not None else odom_now
        if anchor is None:
            return None
        return compose(self.pose_at_update, inverse(anchor))


def checked_initial_pose(
    frame_id: str, global_frame: str, pose: Pose2, covariance: np.ndarray, default_covariance: np.ndarray
) -> tuple[Pose2, np.ndarray]:
    """An /initialpose request as the filter takes it: in the global frame (or none given),
    finite; an all-zero covariance (rviz's "2D Pose Estimate" sends one) takes the default.
    ValueError naming what is wrong otherwise."""
    if frame_id and frame_id.lstrip("/") != global_frame:
        raise ValueError(f"frame {frame_id!r}, expected {global_frame!r}")
    if not np.all(np.isfinite(pose)):
        raise ValueError(f"pose {pose} is not finite")
    covariance = np.asarray(covariance, dtype=float)
    if np.allclose(covariance, 0.0):
        covariance = np.asarray(default_covariance, dtype=float)
    return (float(pose[0]), float(pose[1]), float(pose[2])), covariance


SAVED_POSE_MIN_SD = (0.03, 0.03, 0.03)  # m, m, rad: a respawned filter's least spread


def saved_pose_record(map_to_odom: Pose2, covariance: np.ndarray, run_id: str) -> dict:
    """The estimate as the node keeps it on the parameter server (amcl's save_pose idea).

    map -> odom, not the pose: the robot drives on while a killed localiser is respawned,
    and odometry carries map -> odom over that gap, where a saved pose would be left behind.
    """
    return tagged(
        {"map_to_odom": [float(v) for v in map_to_odom], "cov": np.diag(covariance).tolist()}, run_id
    )


def saved_map_to_odom(record: dict | None, run_id: str) -> tuple[Pose2, np.ndarray] | None:
    """(map -> odom, covariance) saved by this launch (a respawned localiser starts there), else None.

    A record from another launch (a master that outlived it) is ignored, and so is a torn one.
    """
    if not saved_by_this_launch(record, run_id):
        return None
    try:
        anchor = np.asarray(record["map_to_odom"], dtype=float)
        variances = np.asarray(record["cov"], dtype=float)
    except (KeyError, TypeError, ValueError):
        return None
    if anchor.shape != (3,) or variances.shape != (3,):
        return None
    if not np.all(np.isfinite(anchor)) or not np.all(np.isfinite(variances)):
        return None
    variances = np.maximum(variances, np.square(SAVED_POSE_MIN_SD))
    return (float(anchor[0]), float(anchor[1]), float(anchor[2])), np.diag(variances)


@dataclass(frozen=True)
class LocaliserNodeConfig:
    """Frames, timing and the initial estimate of the node (config/localiser.yaml documents each)."""

    global_frame: str = "map"
    odom_frame: str = "odom"
    base_frame: str = "base_footprint"
    transform_tolerance: float = 0.2
    tf_timeout: float = 0.2
    initial_pose_x: float = 0.0
    initial_pose_y: float = 0.0
    initial_pose_a: float = 0.0
    initial_cov_xx: float = 0.01
    initial_cov_yy: float = 0.01
    initial_cov_aa: float = 0.0076
    save_pose_period: float = 1.0
    seed: int = -1

    def initial_covariance(self) -> np.ndarray:
        return np.diag([self.initial_cov_xx, self.initial_cov_yy, self.initial_cov_aa])
