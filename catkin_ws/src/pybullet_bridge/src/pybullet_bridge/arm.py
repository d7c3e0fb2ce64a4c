"""A four-joint arm on top of the robot: kinematics and trajectory following.

Joint 1 turns the arm about the vertical axis; joints 2-4 pitch the shoulder,
elbow and wrist (0 = link pointing straight up, positive = tilting towards the
arm's +x). A JointTrajectory is followed by linear interpolation between its
points, never faster than the joint speed limit.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

JOINT_NAMES = ("arm_joint_1", "arm_joint_2", "arm_joint_3", "arm_joint_4")
LINK_NAMES = ("arm_link_1", "arm_link_2", "arm_link_3", "arm_link_4", "arm_tip_link")


@dataclass(frozen=True)
class ArmConfig:
    """Arm geometry in base_link and joint limits (config/bridge.yaml documents each)."""

    mount_xyz: tuple = (-0.02, 0.0, 0.40)
    shoulder_height_m: float = 0.05
    link_lengths_m: tuple = (0.30, 0.25, 0.12)
    lower_limits_rad: tuple = (-3.1, -2.0, -2.6, -2.6)
    upper_limits_rad: tuple = (3.1, 2.0, 2.6, 2.6)
    max_joint_speed_rps: float = 1.5

    @property
    def capsule_lengths_m(self) -> tuple:
        """Length of each link's capsule in the scene: the shoulder post, then the links."""
        return (self.shoulder_height_m, *self.link_lengths_m)


def _translation(x: float, y: float, z: float) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = (x, y, z)
    return m


def _rotation(axis: str, angle: float) -> np.ndarray:
    """Rotation about the z or y axis (the arm's only joint axes), 4 x 4."""
    c, s = np.cos(angle), np.sin(angle)
    m = np.eye(4)
    if axis == "z":
        m[:2, :2] = ((c, -s), (s, c))
    else:
        m[0, 0], m[0, 2], m[2, 0], m[2, 2] = c, s, -s, c
    return m


def link_transforms(config: ArmConfig, q: np.ndarray) -> list[np.ndarray]:
    """Parent-to-child 4 x 4 transforms, arm_base_link -> arm_link_1 -> ... -> arm_tip_link."""
    l1, l2, l3 = config.link_lengths_m
    return [
        _rotation("z", q[0]),
        _translation(0.0, 0.0, config.shoulder_height_m) @ _rotation("y", q[1]),
        _translation(0.0, 0.0, l1) @ _rotation("y", q[2]),
        _translation(0.0, 0.0, l2) @ _rotation("y", q[3]),
        _translation(0.0, 0.0, l3),
    ]


def mount_transform(config: ArmConfig) -> np.ndarray:
    """base_link -> arm_base_link."""
    return _translation(*config.mount_xyz)


def tip_in_base(config: ArmConfig, q: np.ndarray) -> np.ndarray:
    """4 x 4 pose of arm_tip_link in base_link."""
    matrix = mount_transform(config)
    for step in link_transforms(config, q):
        matrix = matrix @ step
    return matrix


def solve_tip_position(
    config: ArmConfig, target_xyz, wrist_pitch_rad: float, initial=(0.0, 0.5, 1.0, 1.0)
) -> np.ndarray:
    """Joint angles putting the tip at `target_xyz` (base_link) with the last link at a given pitch.

    `wrist_pitch_rad` is the absolute pitch of the last link (pi/2 horizontal,
    pi pointing down). Used to derive the named poses in config/arm_poses.yaml.
    """
    target = np.asarray(target_xyz, dtype=float)

    def residual(q):
        tip = tip_in_base(config, q)[:3, 3]
        return np.concatenate([tip - target, [0.1 * (q[1] + q[2] + q[3] - wrist_pitch_rad)]])

    result = least_squares(
        residual, np.asarray(initial, dtype=float), bounds=(config.lower_limits_rad, config.upper_limits_rad)
    )
    return result.x


@dataclass
class _Segment:
    start_time: float
    end_time: float
    start: np.ndarray
    goal: np.ndarray


@dataclass
class ArmController:
    """Joint positions over sim time, following the last trajectory received."""

    config: ArmConfig
    positions: np.ndarray = field(default_factory=lambda: np.zeros(len(JOINT_NAMES)))
    velocities: np.ndarray = field(default_factory=lambda: np.zeros(len(JOINT_NAMES)))
    _segments: list = field(default_factory=list)

    def command(self, joint_names: list[str], points: list[tuple[list[float], float]], now: float) -> None:
        """Follow `points` [(positions, time_from_start)] for the named joints, starting now.

        Joints the trajectory does not name keep their position. Raises
        ValueError for unknown joints or malformed points.
        """
        unknown = [name for name in joint_names if name not in JOINT_NAMES]
        if unknown:
            raise ValueError(f"unknown arm joint(s) {unknown}; the arm has {list(JOINT_NAMES)}")
        if not points:
            raise ValueError("trajectory has no points")
        index = [JOINT_NAMES.index(name) for name in joint_names]
        lower, upper = np.asarray(self.config.lower_limits_rad), np.asarray(self.config.upper_limits_rad)
        segments = []
        start, start_time, previous_tfs = self.positions.copy(), now, 0.0
        for positions, time_from_start in points:
            if len(positions) != len(index):
                raise ValueError(f"trajectory point has {len(positions)} positions for {len(index)} joints")
            goal = start.copy()
            goal[index] = np.clip(np.asarray(positions, dtype=float), lower[index], upper[index])
            slowest = float(np.max(np.abs(goal - start))) / self.config.max_joint_speed_rps
            duration = max(float(time_from_start) - previous_tfs, slowest, 1e-6)
            segments.append(_Segment(start_time, start_time + duration, start, goal))
            start, start_time, previous_tfs = goal, start_time + duration, float(time_from_start)
        self._segments = segments

    def step(self, now: float, dt: float) -> None:
        """Update positions and velocities to sim time `now`."""
        previous = self.positions.copy()
        while self._segments and now >= self._segments[0].end_time:
            self.positions = self._segments.pop(0).goal.copy()
        if self._segments:
            seg = self._segments[0]
            if now > seg.start_time:
                alpha = (now - seg.start_time) / (seg.end_time - seg.start_time)
                self.positions = seg.start + alpha * (seg.goal - seg.start)
        self.velocities = (self.positions - previous) / dt if dt > 0 else np.zeros_like(previous)

    @property
    def moving(self) -> bool:
        return bool(self._segments)
