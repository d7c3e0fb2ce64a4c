"""CPU time per call of one piece of work (thread CPU, not wall time), for a node's log.

Issue 17 asks the localiser to show its CPU cost per filter update next to amcl's
(9-12 ms here): wall time would count the waits of a loaded machine, process time
every other thread of the node, so the meter reads this thread's CPU clock.
"""

from __future__ import annotations

import numpy as np


class CpuMeter:
    """Collects the CPU seconds of each measured call, read by the caller from
    `time.thread_time()` around the work (keeps the last `keep`)."""

    def __init__(self, keep: int = 10000):
        if keep <= 0:
            raise ValueError(f"keep must be positive, got {keep}")
        self.keep = keep
        self.samples_s: list[float] = []
        self.count = 0

    def add(self, cpu_s: float) -> None:
        self.count += 1
        self.samples_s.append(cpu_s)
        if len(self.samples_s) > self.keep:
            del self.samples_s[: len(self.samples_s) - self.keep]

    def summary(self) -> dict[str, float]:
        """count, mean and p95 in milliseconds (zeros before the first call)."""
        if not self.samples_s:
            return {"count": 0, "mean_ms": 0.0, "p95_ms": 0.0}
        ms = np.asarray(self.samples_s) * 1000.0
        return {
            "count": self.count,
            "mean_ms": round(float(ms.mean()), 2),
            "p95_ms": round(float(np.percentile(ms, 95)), 2),
        }

    def describe(self, what: str) -> str:
        s = self.summary()
        return (
            f"{s['count']} {what}, CPU {s['mean_ms']:.1f} ms mean, {s['p95_ms']:.1f} ms p95 per {what[:-1]}"
        )
