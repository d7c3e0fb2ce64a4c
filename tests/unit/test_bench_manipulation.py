"""bench/bench_manipulation.py without the simulator: a results file filled over several sittings."""

import math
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


def test_a_ring_placement_starts_in_front_of_its_hole_not_edge_on(tmp_path):
    """gen_6002's yellow ring hangs before a block; the first free start with a clear line was
    90 deg off its hole's axis (seen edge-on: never trusted in 240 s). Now the start looks at
    it within RING_VIEW_DEG of the axis."""
    from erazem_world.loader import load_world
    from pybullet_bridge.scene import ring_yaw

    ring = next(p for p in bench_manipulation.placements_of(6002) if p.key == "gen_6002:pick:yellow")
    world_path, _ = bench_manipulation.prepare(ring, tmp_path)
    world = load_world(world_path)
    axis = ring_yaw(world, ring.x, ring.y)
    bearing = math.atan2(world.robot.y - ring.y, world.robot.x - ring.x)
    assert abs(math.degrees(math.asin(math.sin(bearing - axis)))) <= bench_manipulation.RING_VIEW_DEG
    assert 1.0 <= math.hypot(world.robot.x - ring.x, world.robot.y - ring.y) <= 1.6
