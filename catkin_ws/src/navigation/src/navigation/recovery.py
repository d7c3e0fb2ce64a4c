"""Recovery behaviours (move_base-like): clear the live layer, rotate in place, back off.

Each behaviour is a small state machine: `start(pose)` then `step(pose)` ->
(linear, angular, done). A `RecoverySequence` runs them in the configured order,
at most max_attempts in all for one goal, so a stuck robot gives up instead of
trying forever. A robot closer to an obstacle than its inscribed radius (in
contact, or nearly) backs off first: turning or clearing there cannot free it.
Clearing keeps the live obstacles within clear_keep_radius of the robot: the
camera cannot see them (blind zone, beside, behind), so forgetting them would
let the planner drive straight back into a well it is standing beside.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

from erazem_geometry.transforms import normalize_angle
from navigation.costmap import Costmap

BEHAVIOURS = ("clear_live", "rotate", "back_off")


@dataclass(frozen=True)
class RecoveryConfig:
    """Recovery parameters (config/planner.yaml documents each)."""

    behaviours: tuple[str, ...] = ("clear_live", "rotate", "back_off", "clear_live", "rotate")
    rotate_speed: float = 0.8
    rotate_angle: float = 2.0 * math.pi
    back_off_speed: float = 0.1
    back_off_distance: float = 0.15
    clear_keep_radius: float = 1.0
    max_attempts: int = 5

    def __post_init__(self) -> None:
        unknown = [b for b in self.behaviours if b not in BEHAVIOURS]
        if unknown:
            raise ValueError(f"unknown recovery behaviours {unknown}; known: {BEHAVIOURS}")
        if self.rotate_speed <= 0.0 or self.back_off_speed <= 0.0 or self.max_attempts < 0:
            raise ValueError("recovery speeds must be positive and max_attempts non-negative")
        if self.clear_keep_radius < 0.0:
            raise ValueError(f"clear_keep_radius must be non-negative, got {self.clear_keep_radius}")


class Behaviour(Protocol):
    """A recovery: `start` once, then `step` each control cycle until it says done."""

    name: str

    def start(self, pose) -> None: ...

    def step(self, pose) -> tuple[float, float, bool]: ...


class ClearLive:
    """Forget live obstacles farther than keep_radius (ghosts, or moved away); instant.

    Those near the robot stay: it cannot see them to re-mark them.
    """

    name = "clear_live"

    def __init__(self, costmap: Costmap, keep_radius: float):
        self.costmap = costmap
        self.keep_radius = keep_radius
        self.cleared = 0

    def start(self, pose) -> None:
        self.cleared = self.costmap.clear_live((pose[0], pose[1]), self.keep_radius)

    def step(self, pose) -> tuple[float, float, bool]:
        return 0.0, 0.0, True


class Rotate:
    """Turn in place by rotate_angle so the camera sweeps (and clears) the surroundings."""

    name = "rotate"

    def __init__(self, config: RecoveryConfig):
        self.config = config
        self.turned = 0.0
        self.last_yaw = 0.0

    def start(self, pose) -> None:
        self.turned = 0.0
        self.last_yaw = pose[2]

    def step(self, pose) -> tuple[float, float, bool]:
        self.turned += abs(float(normalize_angle(pose[2] - self.last_yaw)))
        self.last_yaw = pose[2]
        if self.turned >= self.config.rotate_angle:
            return 0.0, 0.0, True
        return 0.0, self.config.rotate_speed, False


class BackOff:
    """Drive back_off_distance straight away from the nearest obstacle, also from contact.

    Reverses (the usual case: the robot drove into what it touches) unless the
    costmap shows the obstacle behind, then it drives forward. It never asks the
    controller's collision check, which refuses every move from a pose that is
    already in collision; it only refuses a step that would bring the disc
    closer to an obstacle than it is now (the camera cannot see behind, so the
    static map and the live obstacles seen before are all it has).
    """

    name = "back_off"

    def __init__(self, config: RecoveryConfig, costmap: Costmap):
        self.config = config
        self.costmap = costmap
        self.origin = (0.0, 0.0)
        self.direction = -1.0

    def _clearance_after(self, pose, direction: float) -> float:
        step = self.costmap.resolution
        x = pose[0] + direction * step * math.cos(pose[2])
        y = pose[1] + direction * step * math.sin(pose[2])
        return float(self.costmap.clearance_at([x], [y])[0])

    def start(self, pose) -> None:
        self.origin = (pose[0], pose[1])
        behind, ahead = self._clearance_after(pose, -1.0), self._clearance_after(pose, 1.0)
        self.direction = 1.0 if ahead > behind else -1.0

    def step(self, pose) -> tuple[float, float, bool]:
        if math.hypot(pose[0] - self.origin[0], pose[1] - self.origin[1]) >= self.config.back_off_distance:
            return 0.0, 0.0, True
        here = float(self.costmap.clearance_at([pose[0]], [pose[1]])[0])
        if self._clearance_after(pose, self.direction) < min(self.costmap.config.inscribed_radius, here):
            return 0.0, 0.0, True
        return self.direction * self.config.back_off_speed, 0.0, False


class RecoverySequence:
    """The configured behaviours in turn, max_attempts in all."""

    def __init__(self, config: RecoveryConfig, costmap: Costmap):
        self.config = config
        self.costmap = costmap
        self.attempts = 0
        self.current: Behaviour | None = None

    def reset(self) -> None:
        self.attempts = 0
        self.current = None

    def set_costmap(self, costmap: Costmap) -> None:
        self.costmap = costmap

    @property
    def exhausted(self) -> bool:
        return self.attempts >= min(self.config.max_attempts, len(self.config.behaviours))

    def begin(self, pose) -> str | None:
        """Start the next behaviour (back_off first when too close); its name, or None when all are spent."""
        if self.exhausted:
            return None
        name = self.config.behaviours[self.attempts]
        clearance = float(self.costmap.clearance_at([pose[0]], [pose[1]])[0])
        if "back_off" in self.config.behaviours and clearance < self.costmap.config.inscribed_radius:
            name = "back_off"
        self.attempts += 1
        self.current = self._make(name)
        self.current.start(pose)
        return name

    def step(self, pose) -> tuple[float, float, bool]:
        if self.current is None:
            return 0.0, 0.0, True
        linear, angular, done = self.current.step(pose)
        if done:
            self.current = None
        return linear, angular, done

    def _make(self, name: str) -> Behaviour:
        if name == "clear_live":
            return ClearLive(self.costmap, self.config.clear_keep_radius)
        if name == "rotate":
            return Rotate(self.config)
        return BackOff(self.config, self.costmap)
