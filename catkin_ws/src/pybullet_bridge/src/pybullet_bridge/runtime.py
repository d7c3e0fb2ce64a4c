"""Sim-time bookkeeping for the bridge loop: publish schedules, real-time pacing, parameters."""

from __future__ import annotations

import math
import time
from collections.abc import Callable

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


class CameraLatency:
    """A Kinect frame is rendered while sim time runs on and published `latency_s` after its capture.

    `pending` says a frame awaits publishing (when a new capture is due with one pending, the
    latency is longer than the camera's period and that one goes out first); `capture(now)`
    starts a frame; `ready(now)` says when the pending frame is due; `take()` hands its capture
    time over and clears it.
    """

    def __init__(self, latency_s: float):
        self.latency_s = latency_s
        self.capture_time: float | None = None

    @property
    def pending(self) -> bool:
        return self.capture_time is not None

    def capture(self, now: float) -> None:
        self.capture_time = now

    def ready(self, now: float) -> bool:
        return self.capture_time is not None and now >= self.capture_time + self.latency_s - 1e-9

    def take(self) -> float:
        capture_time, self.capture_time = self.capture_time, None
        return capture_time


class CameraPipeline:
    """The Kinect's frames from capture to publishing: render latency and dropped frames.

    A frame due by the camera schedule starts rendering at once (the simulator renders it
    while sim time runs on) and goes out `latency_s` later; a capture due while a frame is
    still pending sends that one first, so no frame is lost to a latency longer than the
    camera's period. The frame dropper decides which finished frames are lost. The
    simulator's render errors are handed on to be logged.
    """

    def __init__(self, sim, latency_s: float, dropper) -> None:
        self.sim, self.dropper = sim, dropper
        self.latency = CameraLatency(latency_s)

    def step(
        self,
        now: float,
        capture_due: bool,
        publish: Callable[[object, float], None],
        log_error: Callable[[str], None],
    ) -> None:
        """One loop cycle at sim time `now`: start a frame if `capture_due`, and `publish(frame,
        capture time)` every frame that is due and not dropped."""
        if capture_due:
            if self.latency.pending:
                self._finish(publish, log_error)
            self.sim.start_render()
            self.latency.capture(now)
        if self.latency.ready(now):
            self._finish(publish, log_error)

    def _finish(self, publish: Callable[[object, float], None], log_error: Callable[[str], None]) -> None:
        frame = self.sim.finish_render()
        while self.sim.render_errors:
            log_error(self.sim.render_errors.pop(0))
        capture_time = self.latency.take()
        if not self.dropper.drop():
            publish(frame, capture_time)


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


def sim_params_with_overrides(
    sim: dict, camera: dict[str, float], mumble_probability: float | None = None
) -> dict:
    """`~sim` (config/bridge.yaml) with the launch file's overrides: `camera` holds any of the
    Kinect's `width`, `height`, `rate_hz` (~camera_width, ~camera_height, ~camera_rate; each
    cast to the type bridge.yaml gives it), `mumble_probability` goes to `hearing`. The input
    is not changed."""
    params = dict(sim)
    kinect = dict(params.get("kinect", {}))
    for key, value in camera.items():
        kinect[key] = type(kinect.get(key, 0.0))(value)
    params["kinect"] = kinect
    if mumble_probability is not None:
        params["hearing"] = {**params.get("hearing", {}), "mumble_probability": float(mumble_probability)}
    return params


class DelayedAnswers:
    """People's answers on their way: each is heard `delay_s` sim seconds after the question."""

    def __init__(self, delay_s: float):
        self.delay_s = delay_s
        self._pending: list[tuple[float, str, str]] = []

    def add(self, now: float, who: str, text: str) -> None:
        self._pending.append((now + self.delay_s, who, text))

    def due(self, now: float) -> list[tuple[str, str]]:
        """(who, text) of every answer due by `now`, in the order asked; they leave the queue."""
        due = [(who, text) for at, who, text in self._pending if at <= now]
        self._pending = [a for a in self._pending if a[0] > now]
        return due


def loop_summary(
    renders: int, reused: int, sim_s: float, wall_s: float, render_wait_s: float, slept_s: float
) -> str:
    """The bridge's closing log line: how much sim time the loop ran and where its wall time went."""
    wall_s = max(wall_s, 1e-9)
    return (
        f"{renders} renders, {reused} frames reused (nothing in view moved); "
        f"{sim_s:.1f} sim s in {wall_s:.1f} wall s, loop waited "
        f"{100 * render_wait_s / wall_s:.0f}% for renders, {100 * slept_s / wall_s:.0f}% for wall time"
    )


def closing_lines(sim, sim_start: float, wall_s: float, slept_s: float) -> list[str]:
    """What the bridge logs when its loop ends: the loop summary, then the renderer's statistics."""
    kinect = sim.kinect
    summary = loop_summary(
        kinect.renders, kinect.reused, sim.time - sim_start, wall_s, sim.render_wait_s, slept_s
    )
    stats = sim.render_stats()
    return [summary, stats] if stats else [summary]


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
