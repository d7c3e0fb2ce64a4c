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
