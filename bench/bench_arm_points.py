#!/usr/bin/env python3
"""Where the arm can work: toss and pick stands for every well and ring of hard generated worlds.

No ROS, no simulator: the geometry the brain uses (movement.arm_points) on worlds of the
generator's hard features (objects in corners, wells 0.3-0.5 m from walls and blocks,
rings in front of blocks, blocks flush against walls). For every well and ring and each
of up to 8 viewpoints 1.2 m away that see it, the detector's own approach point is computed
from the object's estimate (the truth plus 2 cm of detector and localiser error, seeded),
then the stand from that estimate: with the shipped rule (every direction around a well,
within 45 deg of a ring's axis) and with the student system's rule (the one line to the
approach point). A stand counts as good when, against the truth, the robot's disc keeps
its margin from walls, blocks and wells and the arm's nearest pose variant puts the tip
within the simulator's tolerance (a coin within 8 cm of the well's axis, the hook within
6 cm of the ring's centre). Placements are grouped by how cramped the object is: a well by
its centre's distance to the nearest wall or block, a ring by the walls and blocks within
0.5 m of it (one: the wall it hangs on; two or more: a corner or a block beside it).
Prints the table and writes bench/results/arm_points.json.

    python3 bench/bench_arm_points.py              # seeds 401-440 (no fix was tried on them)
    python3 bench/bench_arm_points.py --seeds 3 4  # development worlds
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import yaml

from cylinder_detector.detector import approach_point
from erazem_world.generator import generate_world_data
from erazem_world.loader import parse_world
from erazem_world.maps import world_occupancy
from movement.arm_points import (
    ArmPointConfig,
    ArmPointError,
    choose_arm_pose,
    is_safe,
    object_in_robot_frame,
    pick_ring_point,
    toss_coin_point,
)
from ring_detector.approach import ring_approach

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "catkin_ws" / "src"
RESULTS = ROOT / "bench" / "results" / "arm_points.json"
SEEDS = tuple(range(401, 441))
FEATURES = ("corner_objects", "wells_near_walls", "rings_before_blocks", "blocks_on_walls")
ESTIMATE_SD_M = 0.02
VIEW_DISTANCE_M = 1.2
COIN_TOLERANCE_M = 0.08  # bridge.yaml coin_horizontal_tolerance_m
HOOK_TOLERANCE_M = 0.06  # bridge.yaml ring_pick_distance_m
CRAMPED_RADIUS_M = 0.5


def load_yaml(path: Path) -> dict:
    return yaml.safe_load(path.read_text())


def obstacle_directions(grid, xy, radius: float) -> int:
    """How many of 8 directions meet a wall or block within `radius` of `xy`."""
    hits = 0
    for angle in np.arange(8) * math.pi / 4:
        end = (xy[0] + radius * math.cos(angle), xy[1] + radius * math.sin(angle))
        hits += not grid.segment_is_free(xy[0], xy[1], *end)
    return hits


def kind_of_well(grid, xy) -> str:
    gap = grid.clearance(*xy)
    return (
        "well <= 0.35 m from a wall or block"
        if gap <= 0.35
        else ("well 0.35-0.5 m from a wall or block" if gap <= 0.5 else "well in the open")
    )


def kind_of_ring(grid, xy) -> str:
    return (
        "ring in a corner or beside a block"
        if obstacle_directions(grid, xy, CRAMPED_RADIUS_M) >= 4
        else "ring on a wall or cube"
    )


def viewers(grid, xy) -> list[tuple[float, float]]:
    """Up to 8 camera positions 1.2 m from `xy` with room and a free line of sight."""
    found = []
    for angle in np.arange(8) * math.pi / 4:
        x, y = xy[0] + VIEW_DISTANCE_M * math.cos(angle), xy[1] + VIEW_DISTANCE_M * math.sin(angle)
        near = (xy[0] + 0.2 * math.cos(angle), xy[1] + 0.2 * math.sin(angle))
        if grid.has_room(x, y, 0.22) and grid.segment_is_free(x, y, *near):
            found.append((x, y))
    return found


def stand_quality(stand, truth_xy, grid, wells, variants: dict, right_side: bool, tolerance: float, config):
    """(good, predicted tip miss against the truth) of a stand (x, y, yaw): the robot's disc
    touches nothing there (no margin: the estimate's error may eat it) and a pose reaches."""
    if not is_safe(stand[0], stand[1], grid, wells, dataclasses.replace(config, margin_m=0.0)):
        return False, None
    ahead, left = object_in_robot_frame(stand, truth_xy)
    reach, across = (-left, ahead) if right_side else (ahead, left)
    try:
        _, miss = choose_arm_pose(reach, variants, across, tolerance)
    except ArmPointError:
        return False, None
    return True, miss


def bench_world(seed: int, rules: dict, configs: dict, rng: np.random.Generator) -> list[dict]:
    """One row per placement (object x viewpoint) of generated world `seed`, every rule's result."""
    world = parse_world(generate_world_data(seed, None, FEATURES), ROOT / "worlds" / f"gen_{seed}.yaml")
    grid = world_occupancy(world)
    wells_true = [(c.x, c.y) for c in world.cylinders]
    ring_cfg, well_cfg, arm = configs["ring"], configs["cylinder"], configs["arm"]
    rows = []
    objects = [("cylinder", (c.x, c.y), c.colour) for c in world.cylinders]
    objects += [("ring", (r.x, r.y), r.colour) for r in world.rings]
    for kind, truth, colour in objects:
        others = [w for w in wells_true if w != truth]
        label = kind_of_well(grid, truth) if kind == "cylinder" else kind_of_ring(grid, truth)
        for viewer in viewers(grid, truth):
            estimate = tuple(np.asarray(truth) + rng.normal(0.0, ESTIMATE_SD_M, 2))
            if kind == "cylinder":
                goal = approach_point(
                    grid,
                    estimate,
                    viewer,
                    well_cfg["approach_distance_m"],
                    well_cfg["approach_clearance_m"],
                    well_cfg["max_push_m"],
                    other_wells=np.array(others).reshape(-1, 2),
                    turn_step_deg=well_cfg["approach_turn_step_deg"],
                    max_turn_deg=well_cfg["approach_max_turn_deg"],
                )
                approach = (
                    None
                    if goal is None
                    else (*goal, math.atan2(estimate[1] - goal[1], estimate[0] - goal[0]))
                )
            else:
                approach = ring_approach(
                    grid,
                    estimate,
                    viewer,
                    ring_cfg["approach_distance_m"],
                    ring_cfg["wall_search_radius_m"],
                    ring_cfg["max_blocked_m"],
                    ring_cfg["robot_radius_m"],
                    ring_cfg["max_ring_distance_m"],
                )
            if approach is None:
                continue  # the detector publishes no detection without an approach point
            row = {"world": f"gen_{seed}", "kind": label, "object": f"{kind}:{colour}"}
            for name, config in rules.items():
                start = time.process_time()
                stand_for, wells_given, variants, right_side, tolerance = (
                    (toss_coin_point, others, arm["toss_reach_m"], False, COIN_TOLERANCE_M)
                    if kind == "cylinder"
                    else (pick_ring_point, wells_true, arm["ring_reach_m"], True, HOOK_TOLERANCE_M)
                )
                try:
                    stand = stand_for(estimate, approach, grid, wells_given, config)
                    good, miss = stand_quality(
                        stand, truth, grid, wells_true, variants, right_side, tolerance, config
                    )
                    row[name] = {
                        "stand": True,
                        "good": good,
                        "miss_m": None if miss is None else round(miss, 4),
                    }
                except ArmPointError as error:
                    row[name] = {"stand": False, "good": False, "reason": str(error)}
                row[name]["ms"] = round(1000.0 * (time.process_time() - start), 2)
            rows.append(row)
    return rows


def summarise(rows: list[dict], rules) -> dict:
    """Per kind of placement and in all: placements, stands found and good, per rule."""
    groups = defaultdict(list)
    for row in rows:
        groups[row["kind"]].append(row)
        groups["all"].append(row)
    table = {}
    for kind, members in sorted(groups.items(), key=lambda item: (item[0] == "all", item[0])):
        entry = {"placements": len(members)}
        for name in rules:
            entry[name] = {
                "stand_found": sum(r[name]["stand"] for r in members),
                "good": sum(r[name]["good"] for r in members),
                "ms_median": round(float(np.median([r[name]["ms"] for r in members])), 2),
            }
        table[kind] = entry
    return table


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seeds", type=int, nargs="+", default=list(SEEDS))
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args()
    configs = {
        "ring": load_yaml(SRC / "ring_detector" / "config" / "ring_detector.yaml"),
        "cylinder": load_yaml(SRC / "cylinder_detector" / "config" / "cylinder_detector.yaml"),
        "arm": load_yaml(SRC / "movement" / "config" / "arm.yaml"),
    }
    shipped = ArmPointConfig()
    rules = {
        "every_direction": shipped,
        "one_line": dataclasses.replace(shipped, ring_max_off_axis_deg=0.0, coin_max_off_axis_deg=0.0),
    }
    rng = np.random.default_rng(0)
    rows = []
    for seed in args.seeds:
        rows += bench_world(seed, rules, configs, rng)
    table = summarise(rows, rules)
    print(f"{'placements':<40}{'n':>5}   {'every direction':>22}   {'one line (student rule)':>24}")
    for kind, entry in table.items():
        cells = [f"{entry[name]['good']:>4} good / {entry[name]['stand_found']:>4} stands" for name in rules]
        print(f"{kind:<40}{entry['placements']:>5}   {cells[0]:>22}   {cells[1]:>24}")
    failures = [r for r in rows if not r["every_direction"]["good"]]
    for row in failures[:10]:
        print(f"  not good: {row['world']} {row['object']} ({row['kind']}): {row['every_direction']}")
    result = {
        "command": " ".join(["python3", "bench/bench_arm_points.py", *sys.argv[1:]]),
        "seeds": args.seeds,
        "features": FEATURES,
        "estimate_sd_m": ESTIMATE_SD_M,
        "table": table,
        "failures": failures,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
