#!/usr/bin/env python3
"""Oracle bound: the mission done by a robot that knows where everything is (issue 38).

Per world, the same story as the real robot's (the world's people answer as they will): one
localise turn, Gargamel, then the women who match his preferences nearest first by path, each
asked her colour and shown to Gargamel; for the one he likes her well, her ring and her again,
and on a refusal the next woman. Beside it, the fastest of all the orders in which the matching
women can be visited (`fastest_s`): a robot that also knew every answer. Nearest first is what
a robot that knows only where everyone is would do, and a real robot's lucky order can beat it
(gen_1032); the fastest order is a bound on every order.

Every leg is planned by the robot's own global planner on the world's static map and timed at
the planner's cruise speeds (bench_movement's drive model: turn to the path, drive it, turn to
the goal), to the poses the robot's own rules give: a face's approach point 0.6 m before it,
the ring and cylinder detectors' own approach points (ring_detector.approach,
cylinder_detector.detector.approach_point) and from there the fine approach to the toss and
pick stands and back. What the robot does on arrival (talk, fine approach, arm, step back)
costs what it cost the real robot (`HANDLING_S`, measured from the movement node's task times
of a whole mission). So the oracle searches for nothing and never drives slower than the
planner's limits: a lower bound on the mission's time, and the ratio of a real mission to it an
upper bound on how much searching costs.

    python3 bench/bench_oracle.py                                  # the worlds of sweep.json
    python3 bench/bench_oracle.py --sweep /tmp/sweep.json --out /tmp/oracle.json

Prints per world the oracle's time, the real mission's and their ratio; writes
bench/results/oracle.json.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import statistics
import sys
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "bench")]

from bench_movement import NAV_CONFIG, DriveModel, drive_tour  # noqa: E402 - bench/ is on the path only now

RESULTS = ROOT / "bench" / "results" / "oracle.json"
SWEEP = ROOT / "bench" / "results" / "sweep.json"
HANDLING_S = {  # sim s on arrival, from the movement node's task times of the default world's mission at 90512cf
    "localise": 8.6,  # the start turn
    "talk": 1.0,  # a question and its answer (text speech); Gargamel's picture adds show_image_settle_s
    "show_picture": 0.5,
    "toss": 13.4,  # fine approach 4.7, toss 5.0, step back 3.7 (reversed)
    "pick": 15.4,  # fine approach 5.9, pick 4.8, step back 4.7
    "offer": 5.0,
    "drop": 5.0,  # a refused ring let go before the next woman's
}
FACE_APPROACH_M = 0.6  # face_detector.yaml approach_distance_m


class Goal:
    """A pose for drive_tour (x, y, yaw)."""

    def __init__(self, x: float, y: float, yaw: float) -> None:
        self.x, self.y, self.yaw = x, y, yaw


def face_pose(person) -> Goal:
    x = person.x + FACE_APPROACH_M * math.cos(person.yaw)
    y = person.y + FACE_APPROACH_M * math.sin(person.yaw)
    return Goal(x, y, math.remainder(person.yaw + math.pi, math.tau))


def detector_config(package: str) -> dict:
    return yaml.safe_load((ROOT / "catkin_ws" / "src" / package / "config" / f"{package}.yaml").read_text())


def ring_pose(grid, ring, here: tuple[float, float]) -> Goal:
    """The ring detector's own approach point for `ring` seen from `here` (ring_detector.approach)."""
    from ring_detector.approach import ring_approach

    c = detector_config("ring_detector")
    pose = ring_approach(
        grid,
        (ring.x, ring.y),
        here,
        c["approach_distance_m"],
        c["wall_search_radius_m"],
        c["max_blocked_m"],
        c["robot_radius_m"],
        c["max_ring_distance_m"],
    )
    if pose is None:
        raise ValueError(f"no approach point for the {ring.colour} ring")
    return Goal(*pose)


def well_pose(grid, well, here: tuple[float, float], wells: list[tuple[float, float]]) -> Goal:
    """The cylinder detector's own approach point for `well` seen from `here` (its approach_point)."""
    from cylinder_detector.detector import approach_point

    c = detector_config("cylinder_detector")
    others = np.array([w for w in wells if w != (well.x, well.y)]).reshape(-1, 2)
    point = approach_point(
        grid,
        (well.x, well.y),
        here,
        c["approach_distance_m"],
        c["approach_clearance_m"],
        c["max_push_m"],
        turn_step_deg=c["approach_turn_step_deg"],
        max_turn_deg=c["approach_max_turn_deg"],
        other_wells=others,
        well_radius=well.radius,
    )
    if point is None:
        raise ValueError(f"no approach point for the {well.colour} well")
    return Goal(point[0], point[1], math.atan2(well.y - point[1], well.x - point[0]))


def matching_women(world) -> list:
    """The women whose hair matches Gargamel's preferences, in the world file's order."""
    prefs = world.gargamel.preferences or {}
    return [
        w
        for w in world.women
        if w.hair_colour == prefs.get("hair_colour") and w.hairstyle == prefs.get("hairstyle")
    ]


def story_stops(world, grid, order) -> list[tuple[str, list[Goal], float]] | None:
    """(what, poses to drive to, handling s on arrival) of the oracle's mission visiting the
    matching women in `order`, up to the one who marries Gargamel (None if none in `order`
    does); the handling of a well or ring includes the fine approach to its stand and the step
    back."""
    gargamel = world.gargamel
    stops = [("Gargamel", [face_pose(gargamel)], HANDLING_S["talk"])]
    here = (stops[-1][1][-1].x, stops[-1][1][-1].y)
    holding = False
    for woman in order:
        stops.append((f"{woman.id} (colour)", [face_pose(woman)], HANDLING_S["talk"]))
        stops.append(
            ("Gargamel (picture)", [face_pose(gargamel)], HANDLING_S["talk"] + HANDLING_S["show_picture"])
        )
        here = (stops[-1][1][-1].x, stops[-1][1][-1].y)
        if woman.id not in gargamel.likes:
            continue
        well = next(c for c in world.cylinders if c.colour == woman.favourite_colour)
        ring = next(r for r in world.rings if r.colour == woman.favourite_colour)
        well_in = well_pose(grid, well, here, [(c.x, c.y) for c in world.cylinders])
        drop = HANDLING_S["drop"] if holding else 0.0
        stops.append((f"{well.colour} well", [well_in], HANDLING_S["toss"] + drop))
        ring_in = ring_pose(grid, ring, (well_in.x, well_in.y))
        stops.append((f"{ring.colour} ring", [ring_in], HANDLING_S["pick"]))
        stops.append((f"{woman.id} (ring)", [face_pose(woman)], HANDLING_S["offer"] + HANDLING_S["talk"]))
        holding = True
        here = (stops[-1][1][-1].x, stops[-1][1][-1].y)
        if woman.will_marry:
            return stops
    return None


def oracle_mission(world) -> dict:
    """The oracle's stops, drive and handling seconds and total for `world`."""
    from erazem_ros.params import load_config
    from erazem_world.maps import world_occupancy
    from navigation.costmap import Costmap, CostmapConfig
    from navigation.global_planner import GlobalPlanner, PlannerConfig

    params = yaml.safe_load(NAV_CONFIG.read_text())
    model = DriveModel(params["max_linear"], params["max_angular"], params["lookahead"])
    grid = world_occupancy(world)
    costmap = Costmap(grid, load_config(CostmapConfig, params))
    costmap.refresh()
    planner = GlobalPlanner(load_config(PlannerConfig, params))

    def timed(order) -> dict | None:
        """The story visiting the matching women in `order`, timed (None if no one in it marries)."""
        stops = story_stops(world, grid, order)
        if stops is None:
            return None
        drive = drive_tour(
            planner,
            costmap,
            (world.robot.x, world.robot.y, world.robot.yaw),
            [g for _, goals, _ in stops for g in goals],
            model,
        )
        if drive.failed_goals:
            raise ValueError(
                f"{world.name}: the planner found no path to {drive.failed_goals} of the oracle's stops"
            )
        drive_s = float(drive.poses[-1, 0])
        handling_s = HANDLING_S["localise"] + sum(h for _, _, h in stops)
        return {
            "stops": [what for what, _, _ in stops],
            "path_m": round(drive.path_m, 1),
            "drive_s": round(drive_s, 1),
            "handling_s": round(handling_s, 1),
            "oracle_s": round(drive_s + handling_s, 1),
        }

    def leg_time(here: tuple[float, float], goal: Goal) -> float:
        return float(drive_tour(planner, costmap, (*here, 0.0), [goal], model).poses[-1, 0])

    women = {w.id: w for w in matching_women(world)}
    prefixes = {up_to_the_bride(order, world.gargamel) for order in itertools.permutations(women.values())}
    stories = {prefix: timed([women[i] for i in prefix]) for prefix in prefixes if prefix is not None}
    if not stories:
        raise ValueError(f"{world.name}: no woman who matches marries Gargamel")
    nearest = stories[up_to_the_bride(nearest_first_order(world, leg_time), world.gargamel)]
    fastest = min(stories.values(), key=lambda story: story["oracle_s"])
    return {
        **nearest,
        "fastest_s": fastest["oracle_s"],
        "fastest_stops": fastest["stops"],
        "orders_tried": len(stories),
    }


def up_to_the_bride(order, gargamel) -> tuple[str, ...] | None:
    """The ids of the women of `order` up to the first one Gargamel likes who will marry him
    (orders alike so far tell the same story); None if there is no such woman in it."""
    for i, woman in enumerate(order):
        if woman.id in gargamel.likes and woman.will_marry:
            return tuple(w.id for w in order[: i + 1])
    return None


def nearest_first_order(world, leg_time) -> list:
    """The matching women as a robot that knows where everyone is (not what they will say)
    visits them: each time the nearest by path from where it stands, which after a refusal by
    Gargamel is at Gargamel and after a refused ring at the woman."""
    gargamel, remaining, order = world.gargamel, matching_women(world), []
    here = face_pose(gargamel)
    while remaining:
        woman = min(remaining, key=lambda w: leg_time((here.x, here.y), face_pose(w)))
        remaining.remove(woman)
        order.append(woman)
        if woman.id in gargamel.likes:
            if woman.will_marry:
                break
            here = face_pose(woman)
        else:
            here = face_pose(gargamel)
    return order


def world_of(spec: str):
    """A sweep row's world: `default`, a path, or gen:SEED (its hard-case features drawn, as the sweep)."""
    from erazem_world import load_world, parse_world
    from erazem_world.generator import generate_world_data
    from erazem_world.world import WORLDS_DIR

    if spec.startswith("gen:"):
        seed = int(spec[4:])
        path = WORLDS_DIR / f"gen_{seed}.yaml"  # photographs are found as worlds/ holds them
        return parse_world(generate_world_data(seed, path, "draw"), path)
    return load_world(spec)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--sweep", type=Path, nargs="+", default=[SWEEP], help="sweep results whose missions to compare"
    )
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args()
    rows = []
    for sweep_file in args.sweep:
        for mission in json.loads(sweep_file.read_text())["missions"]:
            if mission.get("fault", "none") != "none":
                continue
            oracle = oracle_mission(world_of(mission["world"]))
            real = mission["sim_s"] if mission["result"] == "DONE" else None
            rows.append(
                {
                    "world": mission["world"],
                    "commit": mission.get("commit"),
                    "result": mission["result"],
                    "real_s": real,
                    **oracle,
                    "ratio": round(real / oracle["oracle_s"], 2) if real else None,
                    "ratio_fastest": round(real / oracle["fastest_s"], 2) if real else None,
                }
            )
            ratio = f"{rows[-1]['ratio']:.2f}" if real else "-"
            print(
                f"{mission['world']:10s} oracle {oracle['oracle_s']:6.1f} s (drive {oracle['drive_s']:5.1f}, "
                f"{oracle['path_m']:5.1f} m), fastest order {oracle['fastest_s']:6.1f} s"
                f"  real {real if real else mission['result']!s:>7}  x {ratio}"
            )
    ratios = [r["ratio"] for r in rows if r["ratio"] is not None]
    fastest = [r["ratio_fastest"] for r in rows if r["ratio_fastest"] is not None]
    summary = {
        "median_ratio": round(statistics.median(ratios), 3) if ratios else None,
        "median_ratio_fastest": round(statistics.median(fastest), 3) if fastest else None,
        "missions": len(rows),
    }
    print(
        f"median real / oracle: {summary['median_ratio']} (to the fastest order:"
        f" {summary['median_ratio_fastest']}) over {len(ratios)} missions DONE"
    )
    args.out.write_text(
        json.dumps({"handling_s": HANDLING_S, "summary": summary, "rows": rows}, indent=1) + "\n"
    )
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
