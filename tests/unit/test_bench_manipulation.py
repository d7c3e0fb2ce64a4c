"""bench/bench_manipulation.py without the simulator: a results file filled over several sittings."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))

import bench_manipulation  # noqa: E402


def test_rows_run_at_two_commits_are_counted_per_commit():
    rows = [{"commit": "83bd127"}] * 40 + [{"commit": "abc1234"}] * 3
    assert bench_manipulation.commits_of(rows) == "83bd127 (40), abc1234 (3)"


def test_rows_run_at_one_commit_name_it_alone():
    assert bench_manipulation.commits_of([{"commit": "83bd127"}, {"commit": "83bd127"}]) == "83bd127"


def test_each_arm_attempt_says_whether_the_object_was_measured_again_by_sight():
    lines = [
        "[rosout][INFO] brain: ring black ring-5: seen 5 times within 0.30 m of (-1.85, 2.26)",
        "[rosout][INFO] brain: ring black ring-5: seen 0 times from here, fewer than 3: the trusted"
        " estimate stands",
        "[rosout][INFO] brain: ring black ring-5 measured again from here: (-1.857, 2.274) from 6"
        " sightings, 1.4 cm from the trusted (-1.857, 2.260)",
    ]
    assert bench_manipulation.by_sight_of(lines) == ["not seen", "measured"]  # two attempts
    at_view = [
        lines[1],
        "[rosout][INFO] brain: measuring the black ring ring-5 from its viewing point",
        lines[2],
    ]
    assert bench_manipulation.by_sight_of(at_view) == ["measured at its view"]  # one attempt
    rows = [
        {
            "task": "pick",
            "place": "corner",
            "gap_m": 0.1,
            "success": True,
            "attempts": 2,
            "by_sight": ["not seen", "measured"],
        },
        {
            "task": "pick",
            "place": "corner",
            "gap_m": 0.2,
            "success": True,
            "attempts": 1,
            "by_sight": ["measured at its view"],
        },
    ]
    corner = next(t for t in bench_manipulation.summary(rows) if t["place"] == "corner")
    assert corner["by_sight"] == [2, 3]  # attempts measured either way, of all attempts
