"""bench/bench_by_sight.py without runs: its log lines and the error the arm meets."""

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))

import bench_by_sight  # noqa: E402


def test_the_localisers_offset_is_taken_out_of_an_estimate():
    """The robot 2 cm east of where it believes: an estimate 2 cm east of the truth is right for
    the arm, one on the truth is 2 cm off."""
    off, truth = (0.02, 0.0), (1.0, 2.0)
    assert bench_by_sight.arm_error((1.02, 2.0), off, truth) == pytest.approx(0.0)
    assert bench_by_sight.arm_error((1.0, 2.0), off, truth) == pytest.approx(0.02)


def test_the_brains_by_sight_lines_are_read():
    measured = (
        "249.9 INFO /brain [body.py:362(RosBody.measure)] [topics: /rosout] brain: ring black ring-5"
        " measured again from here: (-1.857, 2.274) from 6 sightings, 1.4 cm from the trusted (-1.857, 2.260)"
    )
    m = bench_by_sight.MEASURED.match(measured)
    assert m and m["kind"] == "ring" and m["colour"] == "black" and float(m["y"]) == 2.274
    assert float(m["ty"]) == 2.26
    unseen = "250.1 INFO /brain [x] brain: cylinder red cylinder-2: seen 0 times from here, fewer than 3"
    assert bench_by_sight.NOT_SEEN.match(unseen)["colour"] == "red"
