"""navigation.cpu_meter: the localiser's CPU-per-update figures (mean, p95, count)."""

import time

import pytest

from navigation.cpu_meter import CpuMeter


def test_summary_of_known_samples():
    meter = CpuMeter()
    for ms in range(1, 101):  # 1 .. 100 ms
        meter.add(ms / 1000.0)
    summary = meter.summary()
    assert summary["count"] == 100
    assert summary["mean_ms"] == pytest.approx(50.5)
    assert summary["p95_ms"] == pytest.approx(95.05)
    assert "100 updates, CPU 50.5 ms mean, 95.0 ms p95 per update" == meter.describe("updates")


def test_keeps_only_the_last_samples_but_counts_all():
    meter = CpuMeter(keep=10)
    for _ in range(50):
        meter.add(1.0)
    for _ in range(10):
        meter.add(0.002)
    assert meter.summary() == {"count": 60, "mean_ms": 2.0, "p95_ms": 2.0}


def test_empty_and_bad_keep():
    assert CpuMeter().summary() == {"count": 0, "mean_ms": 0.0, "p95_ms": 0.0}
    with pytest.raises(ValueError, match="keep"):
        CpuMeter(keep=0)


def test_thread_time_counts_work_not_sleep():
    meter = CpuMeter()
    start = time.thread_time()
    time.sleep(0.05)
    meter.add(time.thread_time() - start)
    assert meter.summary()["mean_ms"] < 20.0
