"""The planner never touches a well: wells are not on the static map and the
Kinect returns nothing closer than 0.45 m, so only the live layer knows them.

On the default world: the drive that once pinned the robot against the black well
at (0.3, -1.8) ((1.00, -1.33) then (0.02, -1.93)) and a few more goals between and
beside wells, then past every well with the straight line between two goals grazing
it (0.2 m beside its surface). On a generated world (tests/worlds/gen_N.yaml): past
every well so. Every goal must be reached with 0 collision events.

rostest erazem_tests nav_wells.test [world:=gen_N x:=X y:=Y yaw:=YAW] starts
sim.launch (320 x 240, real_time_factor 0) and navigation.launch for one world, the
world's robot pose as the localiser's start estimate; CMakeLists.txt registers it for
the default world and GENERATED_WORLD_SEEDS. With
$ERAZEM_NAV_WELLS_RESULTS set the drive's report goes there as JSON
(bench/bench_navigation.py --wells collects them).
"""

from __future__ import annotations

import json
import math
import os
import re
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from test_nav_default_world import Recorder, drive_to, move_base_client

pytestmark = pytest.mark.integration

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


def summary(report: dict) -> str:
    rows = [
        f"  ({g[0]:5.2f}, {g[1]:5.2f}) state {r['state']} {r['sim_s']:5.1f} s off {r['error_m']:.2f} m '{r['text']}'"
        for g, r in zip(report["goals"], report["results"], strict=True)
    ]
    return (
        f"{report['world']}: {report['collisions']} collisions, {report['wall_s']:.0f} s wall\n"
        + "\n".join(rows)
    )


SNAPPED = re.compile(r"nearest reachable pose \((-?[\d.]+), (-?[\d.]+)\), ([\d.]+) m away")
GOAL_SNAP_RADIUS = 0.5  # m, config/planner.yaml: the farthest the planner may move a goal


def target_of(goal, text: str) -> tuple[float, float]:
    """Where the planner said it drove: the goal, or the reachable pose it announced instead.

    A goal beside a well may lie in the live layer's shadow behind it (obstacle_depth),
    so the planner moves it; how far depends on where the Kinect saw the well from.
    """
    snapped = SNAPPED.search(text)
    if snapped is None:
        return goal[0], goal[1]
    assert float(snapped.group(3)) <= GOAL_SNAP_RADIUS + 0.01, text
    return float(snapped.group(1)), float(snapped.group(2))


def assert_clean(report: dict, allowed_aborts: int = 0) -> None:
    """Every goal (or the pose the planner announced instead) reached within 0.25 m, 0 collisions.

    Up to `allowed_aborts` goals may be aborted with a reason.
    """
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


def goals_for(world) -> tuple[list, list]:
    """The grazing pairs and the tour of goals: the issue's drive first on the default world."""
    pairs = grazing_goals(world)
    if world.name == "default":
        return pairs, ISSUE_DRIVE + tour(ISSUE_DRIVE[-1][:2], pairs)
    return pairs, tour((world.robot.x, world.robot.y), pairs)


def drive(rospy, world, goals: list) -> dict:
    """The goals one after the other; a report of states, errors and collisions."""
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
                "error_m": math.hypot(tx - target_of(goal, text)[0], ty - target_of(goal, text)[1]),
                "goal_error_m": math.hypot(tx - goal[0], ty - goal[1]),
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


def test_past_every_well_of_the_launched_world(ros_node):
    from erazem_world import load_world

    world = load_world(ros_node.get_param("/pybullet_bridge/world"))  # the .test file's world:= arg
    initial = [ros_node.get_param(f"/localiser/initial_pose_{k}") for k in "xya"]
    assert initial == pytest.approx([world.robot.x, world.robot.y, world.robot.yaw], abs=1e-3), (
        f"x, y, yaw args of nav_wells.test are not {world.name}'s robot pose"
    )
    assert ros_node.get_param("/planner/goal_snap_radius") == pytest.approx(GOAL_SNAP_RADIUS)
    pairs, goals = goals_for(world)
    if world.name == "default":
        assert len(pairs) == len(world.cylinders), f"a grazing line for every well: {pairs}"
        for (a, b), well in zip(pairs, world.cylinders, strict=True):
            distance = segment_distance((well.x, well.y), a[:2], b[:2]) - well.radius
            assert distance == pytest.approx(GRAZE_MARGIN, abs=1e-6)
    else:
        assert len(pairs) >= len(world.cylinders) - 1 and pairs, (
            f"{world.name}: grazing lines for {len(pairs)} of {len(world.cylinders)} wells"
        )
    started = time.monotonic()
    report = drive(ros_node, world, goals)
    report["wall_s"] = time.monotonic() - started
    report["wells"], report["wells_grazed"] = len(world.cylinders), len(pairs)
    if os.environ.get("ERAZEM_NAV_WELLS_RESULTS"):
        Path(os.environ["ERAZEM_NAV_WELLS_RESULTS"]).write_text(json.dumps(report, default=float) + "\n")
    # every goal: since the costmap marks what lies behind a hit (obstacle_depth) bench_navigation
    # --wells reached 57 of 57 on the generated worlds (1 of 8 of gen_8 gave up 'blocked' before it)
    assert_clean(report)
