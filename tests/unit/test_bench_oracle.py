"""The oracle bound takes the fastest order of the matching women, not the nearest first."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))

import bench_oracle  # noqa: E402

from erazem_world import load_world  # noqa: E402


def test_the_oracle_visits_the_bride_first_and_no_one_else():
    """A robot that knew every answer would gain nothing by asking another woman first: on the
    default world the fastest story has one woman's colour asked, and it is the bride's."""
    world = load_world("default")
    matching = bench_oracle.matching_women(world)
    brides = [w for w in matching if w.id in world.gargamel.likes and w.will_marry]
    assert len(matching) >= 2 and brides, "the default world has a choice to make"
    oracle = bench_oracle.oracle_mission(world)
    asked = [stop for stop in oracle["stops"] if stop.endswith("(colour)")]
    assert len(asked) == 1 and asked[0].startswith(brides[0].id), oracle["stops"]
    assert oracle["orders_tried"] >= 2
    assert 100.0 < oracle["oracle_s"] < 400.0, oracle
