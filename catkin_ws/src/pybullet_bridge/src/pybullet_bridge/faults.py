"""Sensor faults the simulator can inject, for fault tests and benchmarks.

A robot that only works on a clean run is a demo: these switches make the
Kinect and the wheels worse than the calibrated model in config/bridge.yaml.
Heavier depth noise scales the depth sigma (base and quadratic terms);
dropped frames lose a whole Kinect frame (images, camera_info, scan and cloud
are all made from it, so all are missing); odometry drift scales the wheel
scale errors and the random slip. All three are launch arguments of
launch/sim.launch (and final_task.launch); the defaults change nothing.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FaultConfig:
    """How much worse than the calibrated sensor model the simulator runs (1, 0, 1: not at all)."""

    depth_noise_scale: float = 1.0  # x the depth sigma
    frame_drop_probability: float = 0.0  # chance that a Kinect frame is lost
    odometry_drift_scale: float = 1.0  # x the wheel scale errors and slip

    def __post_init__(self) -> None:
        for name in ("depth_noise_scale", "odometry_drift_scale"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"fault {name} must be a finite number >= 0, got {value!r}")
        if not (0.0 <= self.frame_drop_probability <= 1.0):
            raise ValueError(
                f"fault frame_drop_probability must lie in [0, 1], got {self.frame_drop_probability!r}"
            )

    @property
    def active(self) -> bool:
        """True when any fault is switched on."""
        return self != FaultConfig()

    def describe(self) -> str:
        """One line for the log: what is switched on."""
        if not self.active:
            return "no faults"
        parts = []
        if self.depth_noise_scale != 1.0:
            parts.append(f"depth noise x{self.depth_noise_scale:g}")
        if self.frame_drop_probability:
            parts.append(f"{100.0 * self.frame_drop_probability:g} % of Kinect frames dropped")
        if self.odometry_drift_scale != 1.0:
            parts.append(f"odometry drift x{self.odometry_drift_scale:g}")
        return "faults: " + ", ".join(parts)

    def applied_to(self, config):
        """A SimConfig (pybullet_bridge.simulator) with the depth noise and odometry drift scaled."""
        kinect = dataclasses.replace(
            config.kinect,
            noise_base_m=config.kinect.noise_base_m * self.depth_noise_scale,
            noise_quadratic=config.kinect.noise_quadratic * self.depth_noise_scale,
        )
        odometry = dataclasses.replace(
            config.odometry_noise,
            left_scale_error=config.odometry_noise.left_scale_error * self.odometry_drift_scale,
            right_scale_error=config.odometry_noise.right_scale_error * self.odometry_drift_scale,
            slip_sigma_per_sqrt_m=config.odometry_noise.slip_sigma_per_sqrt_m * self.odometry_drift_scale,
        )
        return dataclasses.replace(config, kinect=kinect, odometry_noise=odometry)


class FrameDropper:
    """Decides, frame by frame and reproducibly from a seed, which Kinect frames are lost."""

    def __init__(self, probability: float, seed: int):
        self.probability = probability
        self.rng = np.random.default_rng(seed)
        self.offered = 0
        self.dropped = 0

    def drop(self) -> bool:
        """True when this frame is to be lost."""
        self.offered += 1
        lost = self.probability > 0.0 and bool(self.rng.random() < self.probability)
        self.dropped += lost
        return lost

    def summary(self) -> str:
        return f"{self.dropped} of {self.offered} Kinect frames dropped"
