"""The planner never touches a well: wells are not on the static map and the
Kinect returns nothing closer than 0.45 m, so only the live layer knows them.

1. The drive that once pinned the robot against the black well at (0.3, -1.8)
   of the default world ((1.00, -1.33) then (0.02, -1.93)) and a few more goals
   between and beside wells.
2. Past every well with the straight line between two goals grazing it (0.2 m
   beside its surface), on the default world and on generated worlds.

Every goal must be reached with 0 collision events. Each world runs in a child
process of its own (`python3 tests/integration/test_nav_wells.py WORLD GOALS`:
own roscore, sim.launch at 320 x 240 and real_time_factor 0, navigation.launch),
so sim time starts at 0 for each; bench/bench_navigation.py --wells runs the
same drive and writes a table.
"""

# harness-timeout: 1500

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.integration

ROOT = Path(__file__).resolve().parents[2]
ISSUE_DRIVE = [  # the failing drive of issue 11, then between and beside wells
    (1.00, -1.33, math.pi),
    (0.02, -1.93, math.pi),
    (1.00, -1.60, 0.0),
    (0.15, -1.45, math.pi),
    (-1.20, -1.00, math.pi),
]
GRAZE_MARGIN = 0.2  # m between the straight line and the well's surface
SPLITS = ((0.7, 0.7), (0.9, 0.5), (0.5, 0.9))  # m from the grazing point back to goal a, on to goal b
GOAL_CLEARANCE = 0.35  # m from map walls
WELL_CLEARANCE = 0.35  # m from a well's surface to a goal
OTHER_WELL_MARGIN = GRAZE_MARGIN  # the line passes other wells no closer than the one it grazes
WORLD_TIMEOUT_S = 600  # wall seconds for one world's child process
GENERATED_WORLD_SEEDS = (3, 8, 13, 21, 34)  # the issue's 5 generated worlds (the bench drives the same)


def grazing_goals(world) -> list[tuple[tuple[float, float, float], tuple[float, float, float]]]:
    """Per well, two goals whose straight line passes GRAZE_MARGIN beside its surface.

    Directions are tried every 15 degrees on both sides; a pair counts when both
    goals have room, the line is free of walls and keeps clear of the other
    wells, and both goals lie in the start's free region.
    """
    from scipy import ndimage

    from erazem_world.maps import world_occupancy

    grid = world_occupancy(world)
    labels, _ = ndimage.label(grid.obstacle_distance >= 0.23)
    region = labels[grid.world_to_cell(world.robot.x, world.robot.y)]
    pairs = []
    for well in world.cylinders:
        others = [c for c in world.cylinders if c is not well]
        offset = well.radius + GRAZE_MARGIN
        candidates = [(angle, split) for split in SPLITS for angle in np.arange(24) * math.pi / 12]
        for angle, (back, on) in candidates:
            u = np.array([math.cos(angle), math.sin(angle)])
            p = np.array([well.x, well.y]) + offset * np.array([-u[1], u[0]])
            a, b = p - back * u, p + on * u
            ends_ok = all(
                grid.clearance(*q) >= GOAL_CLEARANCE
                and labels[grid.world_to_cell(*q)] == region
                and all(
                    math.hypot(q[0] - c.x, q[1] - c.y) - c.radius >= WELL_CLEARANCE for c in world.cylinders
                )
                for q in (a, b)
            )
            if not ends_ok or not grid.segment_is_free(*a, *b, radius=0.2):
                continue
            if any(segment_distance((c.x, c.y), a, b) - c.radius < OTHER_WELL_MARGIN for c in others):
                continue
            pairs.append(((*map(float, a), float(angle)), (*map(float, b), float(angle))))
            break
    return pairs


def segment_distance(point, a, b) -> float:
    """Distance from a point to the segment a-b."""
    a, b, p = np.asarray(a, float), np.asarray(b, float), np.asarray(point, float)
    t = float(np.clip(np.dot(p - a, b - a) / max(np.dot(b - a, b - a), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * (b - a))))


def tour(start, pairs):
    """Goal pairs in nearest-first order from the start; a flat list of goals."""
    goals, here, left = [], start, list(pairs)
    while left:
        nearest = min(left, key=lambda pair: math.dist(here, pair[0][:2]))
        left.remove(nearest)
        goals += list(nearest)
        here = nearest[1][:2]
    return goals


def generated_world(seed: int, folder: Path) -> Path:
    import yaml

    from erazem_world.generator import generate_world_data

    path = folder / f"gen_{seed}.yaml"
    path.write_text(yaml.safe_dump(generate_world_data(seed, path), sort_keys=False))
    return path


def run_world(world: str, goals: list, timeout_s: float = WORLD_TIMEOUT_S) -> dict:
    """Drive `goals` on `world` in a child process (own roscore and simulator); its JSON report."""
    argv = [sys.executable, str(Path(__file__).resolve()), str(world), json.dumps(goals)]
    started = time.monotonic()
    done = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=timeout_s)
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    assert done.returncode == 0 and lines, f"world {world}: rc {done.returncode}\n{done.stderr[-3000:]}"
    report = json.loads(lines[-1])
    report["wall_s"] = time.monotonic() - started
    return report


def summary(report: dict) -> str:
    rows = [
        f"  ({g[0]:5.2f}, {g[1]:5.2f}) state {r['state']} {r['sim_s']:5.1f} s off {r['error_m']:.2f} m '{r['text']}'"
        for g, r in zip(report["goals"], report["results"], strict=True)
    ]
    return (
        f"{report['world']}: {report['collisions']} collisions, {report['wall_s']:.0f} s wall\n"
        + "\n".join(rows)
    )


def assert_clean(report: dict, allowed_aborts: int = 0) -> None:
    """Every goal reached within 0.25 m (up to `allowed_aborts` aborted with a reason), 0 collisions."""
    from actionlib_msgs.msg import GoalStatus

    text = summary(report)
    print(text)
    assert len(report["results"]) == len(report["goals"]), text
    aborted = [r for r in report["results"] if r["state"] != GoalStatus.SUCCEEDED]
    assert len(aborted) <= allowed_aborts, text
    assert all(r["state"] == GoalStatus.ABORTED and r["text"] for r in aborted), text
    reached = [r for r in report["results"] if r["state"] == GoalStatus.SUCCEEDED]
    assert all(r["error_m"] < 0.25 for r in reached), text
    assert report["collisions"] == 0, f"{report['first_collisions']}\n{text}"


def test_the_drive_that_pinned_the_robot_and_every_well_of_the_default_world():
    from erazem_world import load_world

    world = load_world("default")
    pairs = grazing_goals(world)
    assert len(pairs) == len(world.cylinders), f"a grazing line for every well: {pairs}"
    for (a, b), well in zip(pairs, world.cylinders, strict=True):
        distance = segment_distance((well.x, well.y), a[:2], b[:2]) - well.radius
        assert distance == pytest.approx(GRAZE_MARGIN, abs=1e-6)
    goals = ISSUE_DRIVE + tour(ISSUE_DRIVE[-1][:2], pairs)
    assert_clean(run_world("default", goals))


@pytest.mark.parametrize("seed", GENERATED_WORLD_SEEDS)
def test_past_every_well_of_a_generated_world(seed):
    from erazem_world import load_world

    with tempfile.TemporaryDirectory() as folder:
        path = generated_world(seed, Path(folder))
        world = load_world(path)
        pairs = grazing_goals(world)
        assert len(pairs) >= len(world.cylinders) - 1 and pairs, (
            f"gen_{seed}: grazing lines for {len(pairs)} of {len(world.cylinders)} wells"
        )
        # every goal: since the costmap marks what lies behind a hit (obstacle_depth) bench_navigation
        # --wells reached 57 of 57 on these worlds (1 of 8 of gen_8 gave up 'blocked' before it)
        assert_clean(run_world(str(path), tour((world.robot.x, world.robot.y), pairs)))


def drive_world(world_arg: str, goals: list) -> dict:
    """Child process: roscore + sim + navigation on one world, then the goals; the report."""
    sys.path.insert(0, str(ROOT / "tests"))
    sys.path.insert(0, str(ROOT / "tests" / "integration"))
    from test_nav_default_world import Recorder, drive_to, move_base_client

    from erazem_world import load_world
    from harness import RosMaster

    world = load_world(world_arg)
    master = RosMaster(sim_time=True).start()
    os.environ.update(ROS_MASTER_URI=master.uri, ROS_IP="127.0.0.1", ROS_LOG_DIR=str(master.log_dir))
    try:
        master.roslaunch(
            "launch/sim.launch",
            world=world_arg,
            noise=True,
            real_time_factor=0,
            camera_width=320,
            camera_height=240,
        )
        start = world.robot
        master.roslaunch(
            "launch/navigation.launch", initial_x=start.x, initial_y=start.y, initial_yaw=start.yaw, seed=7
        )
        import rospy

        rospy.init_node("test_nav_wells", disable_signals=True)
        recorder = Recorder(rospy)
        client = move_base_client(rospy, recorder, 60.0)
        sim_start = rospy.Time.now().to_sec()
        results = []
        for goal in goals:
            state, text, sim_s, (tx, ty) = drive_to(rospy, client, recorder, goal)
            results.append(
                {
                    "state": int(state),
                    "text": text,
                    "sim_s": sim_s,
                    "error_m": math.hypot(tx - goal[0], ty - goal[1]),
                }
            )
            print(f"goal {goal[:2]} state {state} {sim_s:.1f} s {text}", file=sys.stderr, flush=True)
        recorder.running = False
        return {
            "world": world.name,
            "goals": goals,
            "results": results,
            "sim_s": rospy.Time.now().to_sec() - sim_start,
            "collisions": len(recorder.collisions()),
            "first_collisions": recorder.collisions()[:3],
        }
    finally:
        master.stop()


if __name__ == "__main__":
    print(json.dumps(drive_world(sys.argv[1], json.loads(sys.argv[2]))), flush=True)
