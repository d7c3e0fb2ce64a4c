"""The oracle bound: nearest first, as a robot that knows where everyone is, and beside it the
fastest order of the matching women, as one that also knew every answer."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))

import bench_oracle  # noqa: E402

from erazem_world import load_world  # noqa: E402


def test_the_fastest_order_asks_only_the_bride_and_beats_nearest_first():
    """On the default world the nearest woman first is not the bride: nearest first asks three
    women; the fastest order asks only the bride, and is the faster story."""
    world = load_world("default")
    matching = bench_oracle.matching_women(world)
    brides = [w for w in matching if w.id in world.gargamel.likes and w.will_marry]
    assert len(matching) >= 2 and brides, "the default world has a choice to make"
    oracle = bench_oracle.oracle_mission(world)
    asked = [stop for stop in oracle["stops"] if stop.endswith("(colour)")]
    asked_fastest = [stop for stop in oracle["fastest_stops"] if stop.endswith("(colour)")]
    assert len(asked) == 3, oracle["stops"]
    assert len(asked_fastest) == 1 and asked_fastest[0].startswith(brides[0].id), oracle["fastest_stops"]
    assert oracle["orders_tried"] >= 2
    assert 100.0 < oracle["fastest_s"] < oracle["oracle_s"] - 60.0 < 400.0, oracle
