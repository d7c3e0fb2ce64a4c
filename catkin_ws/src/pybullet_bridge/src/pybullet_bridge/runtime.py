"""Sim-time bookkeeping for the bridge loop: publish schedules, real-time pacing, parameters."""

from __future__ import annotations

import math
import time

from pybullet_bridge.drive import Pose


class Schedule:
    """Says when a periodic publisher is due, in sim time (first call is due)."""

    def __init__(self, rate_hz: float):
        if rate_hz <= 0:
            raise ValueError(f"publish rate must be positive, got {rate_hz}")
        self.period = 1.0 / rate_hz
        self.next_time = -math.inf

    def due(self, now: float) -> bool:
        """True once per period; a small epsilon absorbs the float drift of fixed steps."""
        if now + 1e-9 < self.next_time:
            return False
        if math.isfinite(self.next_time):
            self.next_time = max(self.next_time + self.period, now + 0.5 * self.period)
        else:
            self.next_time = now + self.period
        return True


class RealTimePacer:
    """Sleeps so that sim time runs at `factor` x wall time (0 = as fast as possible)."""

    def __init__(self, factor: float):
        if factor < 0:
            raise ValueError(f"real_time_factor must be >= 0, got {factor}")
        self.factor = factor
        self._wall0 = time.monotonic()
        self._sim0 = 0.0
        self.slept_s = 0.0  # wall seconds spent waiting for wall time to catch up with sim time

    def start(self, sim_time: float) -> None:
        self._wall0, self._sim0 = time.monotonic(), sim_time

    def wait(self, sim_time: float) -> None:
        if self.factor <= 0:
            return
        ahead = self._wall0 + (sim_time - self._sim0) / self.factor - time.monotonic()
        if ahead > 0:
            time.sleep(ahead)
            self.slept_s += ahead


def parse_start_pose(value) -> Pose | None:
    """`~start_pose`: '' (world's start), 'x y yaw' or {x:, y:, yaw:}; tests use it to place the robot."""
    if value in ("", None):
        return None
    if isinstance(value, dict):
        return Pose(float(value["x"]), float(value["y"]), float(value.get("yaw", 0.0)))
    parts = str(value).replace(",", " ").split()
    if len(parts) not in (2, 3):
        raise ValueError(f"~start_pose must be 'x y [yaw]', got {value!r}")
    numbers = [float(p) for p in parts]
    return Pose(numbers[0], numbers[1], numbers[2] if len(numbers) == 3 else 0.0)
