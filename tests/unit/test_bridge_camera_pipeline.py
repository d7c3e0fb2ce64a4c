"""The Kinect's frames through render latency and dropped frames (pybullet_bridge.runtime.CameraPipeline)."""

import pytest

from pybullet_bridge.faults import FrameDropper
from pybullet_bridge.runtime import CameraPipeline


class FakeSim:
    """Renders frame n on the n-th start_render; records the calls in order."""

    def __init__(self) -> None:
        self.calls: list[str] = []
        self.render_errors: list[str] = []
        self.started = 0

    def start_render(self) -> None:
        self.started += 1
        self.calls.append(f"start {self.started}")

    def finish_render(self) -> str:
        self.calls.append(f"finish {self.started}")
        return f"frame {self.started}"


def run(pipeline: CameraPipeline, sim: FakeSim, cycles: list[tuple[float, bool]]) -> list[tuple[str, float]]:
    published: list[tuple[str, float]] = []

    def publish(frame, capture_time):
        sim.calls.append(f"publish {frame}")
        published.append((frame, capture_time))

    for now, capture in cycles:
        pipeline.step(now, capture, publish, pytest.fail)
    return published


def test_a_frame_goes_out_its_latency_after_its_capture_with_the_capture_time():
    sim = FakeSim()
    pipeline = CameraPipeline(sim, 0.1, FrameDropper(0.0, 1))
    published = run(pipeline, sim, [(0.0, True), (0.05, False), (0.1, False), (0.15, False)])
    assert published == [("frame 1", 0.0)]
    assert sim.calls == ["start 1", "finish 1", "publish frame 1"]


def test_without_latency_a_frame_goes_out_in_the_cycle_it_is_captured():
    sim = FakeSim()
    published = run(CameraPipeline(sim, 0.0, FrameDropper(0.0, 1)), sim, [(0.0, True), (0.2, True)])
    assert published == [("frame 1", 0.0), ("frame 2", 0.2)]


def test_a_latency_longer_than_the_period_sends_the_pending_frame_before_the_next_render():
    sim = FakeSim()
    pipeline = CameraPipeline(sim, 0.5, FrameDropper(0.0, 1))
    published = run(pipeline, sim, [(0.0, True), (0.2, True), (0.4, False), (0.7, False)])
    assert published == [("frame 1", 0.0), ("frame 2", 0.2)]
    assert sim.calls[:4] == ["start 1", "finish 1", "publish frame 1", "start 2"]


def test_dropped_frames_are_rendered_but_not_published():
    sim = FakeSim()
    dropper = FrameDropper(1.0, 3)
    published = run(CameraPipeline(sim, 0.0, dropper), sim, [(0.0, True), (0.1, True)])
    assert published == [] and sim.started == 2
    assert dropper.summary() == "2 of 2 Kinect frames dropped"


def test_render_errors_are_handed_on_once_each():
    sim = FakeSim()
    sim.render_errors += ["worker died", "pipe closed"]
    logged: list[str] = []
    published: list[tuple[str, float]] = []
    pipeline = CameraPipeline(sim, 0.0, FrameDropper(0.0, 1))
    pipeline.step(0.0, True, lambda frame, t: published.append((frame, t)), logged.append)
    pipeline.step(0.1, True, lambda frame, t: published.append((frame, t)), logged.append)
    assert logged == ["worker died", "pipe closed"] and sim.render_errors == []
    assert published == [("frame 1", 0.0), ("frame 2", 0.1)]
