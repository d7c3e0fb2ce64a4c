#!/usr/bin/env python3
"""Manipulation benchmark: coin tosses and ring picks at hard placements, through the real nodes.

Placements come from generated worlds (seeds from `--first-seed`, 6000 on: no test, benchmark
or sweep uses them) with the hard cases forced on (`corner_objects`, `wells_near_walls`,
`rings_before_blocks`, `diagonal_walls`): every well of a world is a toss, every ring a pick.
Each is named by where it stands (`place_of`): in a corner (obstacles on two sides within
`CORNER_M`), near a wall (a well 0.3-0.5 m from one), in the open, and by its gap to the
nearest obstacle.

Each placement is one launch of final_task.launch (every node, the real localiser; 640 x 480,
as fast as the CPU allows) in its own process and ROS master (`--one`): the world's robot start
is moved to a free place `START_DISTANCES_M` from the object with a clear view of it (within
`RING_VIEW_DEG` of a ring's hole axis where there is room, not edge-on), and the
brain starts at FINDING_CYLINDER (FINDING_RING, after a coin was tossed) for a woman of that
colour (`~start_from`, brain.progress.load_start). So the robot localises, trusts the object,
chooses its stand, measures it again from the approach point and tosses or picks, with every
retry the brain makes (misses measured again, stands elsewhere). The run ends at the simulator's
`coin_tossed` / `ring_picked` of that colour once the robot has stepped back out (the brain
leaves the approaching state), when the brain gives up, or at the time limit.

Prints, per kind of placement, the success rate (first try, within two), the time from trusting
the object to the event per attempt, misses, collisions, how many arm attempts had the object
measured again by sight from the approach point (the brain's "measured again from here"; the
rest "seen too few times": the trusted estimate stood) and the reason of every failure; writes
bench/results/manipulation.json (rows appended after each placement; a rerun skips those done).

    python3 bench/bench_manipulation.py                         # 200 placements
    python3 bench/bench_manipulation.py --placements 20 --out /tmp/m.json
    python3 bench/bench_manipulation.py --map-shifted           # the maps displaced 5 cm, 1 deg
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import tempfile
import time
from collections import defaultdict
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "bench"), str(ROOT / "tests")]

RESULTS = ROOT / "bench" / "results" / "manipulation.json"
FIRST_SEED = 6000
FEATURES = ("corner_objects", "wells_near_walls", "rings_before_blocks", "diagonal_walls")
CORNER_M = 0.55  # obstacles within this of the object on two sides (60 deg apart or more): a corner
START_DISTANCES_M = (1.2, 1.4, 1.0, 1.6)  # the robot starts this far from the object, first that fits
RING_VIEW_DEG = 50.0  # a ring's start within this of its hole's axis comes first (bench_detectability)
TIME_LIMIT_S = 240.0  # sim s the brain gets per placement
WALL_LIMIT_S = 900.0  # wall s before a placement's launch is stopped
MAP_SHIFTED = {"map_shift_x": 0.04, "map_shift_y": 0.03, "map_turn_deg": 1.0}  # bench_faults' map_shifted
EVENT_OF = {"toss": "coin_tossed", "pick": "ring_picked"}
TASK_OF = {"toss": "toss_coin", "pick": "pick_ring"}
START_STATE = {"toss": "FINDING_CYLINDER", "pick": "FINDING_RING"}
APPROACH_STATE = {"toss": "APPROACHING_CYLINDER", "pick": "APPROACHING_RING"}


@dataclass(frozen=True)
class Placement:
    seed: int
    task: str  # toss | pick
    colour: str
    x: float
    y: float
    place: str  # wells: corner (two surfaces near) | near_wall | open; rings: corner | before_cube | wall
    gap_m: float  # object's side to the nearest wall, block or other well

    @property
    def key(self) -> str:
        return f"gen_{self.seed}:{self.task}:{self.colour}"


def place_of(grid, x: float, y: float, radius: float) -> tuple[str, float]:
    """(kind of place, gap in m from the object's side to the nearest obstacle), from rays cast
    every 5 deg over the static map: where the points they hit within CORNER_M of the object
    do not lie on one line (a wall and a block beside it, two walls, a cube before a wall) it is
    a corner; else a well within 0.5 m of the wall is near it."""
    hits = []
    for k in range(72):
        angle = math.radians(5 * k)
        for step in range(1, int(CORNER_M / 0.01) + 1):
            r = step * 0.01
            px, py = x + r * math.cos(angle), y + r * math.sin(angle)
            if r > radius and not grid.is_free(px, py):
                hits.append((px, py))
                break
    gap = min((math.hypot(px - x, py - y) for px, py in hits), default=float(grid.clearance(x, y))) - radius
    if len(hits) >= 3:
        points = np.array(hits) - np.mean(hits, axis=0)
        off_line = float(np.sqrt(np.linalg.eigvalsh(points.T @ points / len(points))[0]))
        if off_line > 0.03:
            return "corner", gap
    if radius > 0.0:
        return ("near_wall" if gap <= 0.5 else "open"), gap
    return "wall", gap


def placements_of(seed: int) -> list[Placement]:
    """Every well (a toss) and ring (a pick) of the world for `seed` with the hard cases forced on."""
    from erazem_world.generator import generate_world_data
    from erazem_world.loader import parse_world
    from erazem_world.maps import world_occupancy

    world = parse_world(generate_world_data(seed, None, FEATURES), Path(f"gen_{seed}.yaml"))
    grid = world_occupancy(world)
    found = []
    for well in world.cylinders:
        place, gap = place_of(grid, well.x, well.y, well.radius)
        found.append(Placement(seed, "toss", well.colour, well.x, well.y, place, round(gap, 3)))
    cubes = [w for w in world.walls if max(w.length, w.thickness) <= 0.31]  # cubes and blocks, not walls
    for ring in world.rings:
        place, gap = place_of(grid, ring.x, ring.y, 0.0)
        if any(math.hypot(ring.x - c.x, ring.y - c.y) < 0.3 for c in cubes):
            place = "before_cube" if place == "corner" else place
        found.append(Placement(seed, "pick", ring.colour, ring.x, ring.y, place, round(gap, 3)))
    return found


def chosen_placements(first_seed: int, count: int) -> list[Placement]:
    """The first `count` placements of the worlds from `first_seed` on."""
    chosen, seed = [], first_seed
    while len(chosen) < count:
        chosen += placements_of(seed)[: count - len(chosen)]
        seed += 1
    return chosen


def interleaved(placements: list[Placement]) -> list[Placement]:
    """The placements taken in turn from each (task, kind of place), so that a bench stopped
    early has measured every kind."""
    groups: dict[tuple[str, str], list[Placement]] = defaultdict(list)
    for placement in placements:
        groups[(placement.task, placement.place)].append(placement)
    queues = [groups[key] for key in sorted(groups)]
    return [q[i] for i in range(max(map(len, queues), default=0)) for q in queues if i < len(q)]


def start_near(
    world, grid, x: float, y: float, axis_yaw: float | None = None
) -> tuple[float, float, float] | None:
    """A free start START_DISTANCES_M from (x, y), with 0.35 m of room and the wells clear,
    whose line to the object is free but for its last 0.3 m, facing it; None if there is none.

    With a ring's `axis_yaw` (its hole's axis), starts within RING_VIEW_DEG of the axis come
    first, nearest first: seen edge-on from elsewhere, the ring would have to be searched for
    (gen_6002's yellow ring, from 90 deg off its axis, was not trusted in 240 s)."""
    candidates = []
    for rank, distance in enumerate(START_DISTANCES_M):
        for k in range(24):
            angle = k * math.pi / 12
            off = 0.0 if axis_yaw is None else abs(math.degrees(math.asin(math.sin(angle - axis_yaw))))
            candidates.append((off > RING_VIEW_DEG, rank, k, distance, angle))
    for *_, distance, angle in sorted(candidates):
        px, py = x + distance * math.cos(angle), y + distance * math.sin(angle)
        if not grid.has_room(px, py, 0.35):
            continue
        if any(math.hypot(px - c.x, py - c.y) < c.radius + 0.35 for c in world.cylinders):
            continue
        near = (distance - 0.3) / distance
        if grid.segment_is_free(px, py, px + near * (x - px), py + near * (y - py)):
            return px, py, math.atan2(y - py, x - px)
    return None


def prepare(placement: Placement, out: Path) -> tuple[Path, Path]:
    """The placement's world (its robot moved near the object) and the brain's start file."""
    from erazem_world.generator import generate_world_data, write_world
    from erazem_world.loader import load_world
    from erazem_world.maps import world_occupancy
    from pybullet_bridge.scene import ring_yaw

    data = generate_world_data(placement.seed, None, FEATURES)
    world_path = out / f"gen_{placement.seed}_{placement.task}_{placement.colour}.yaml"
    write_world(data, world_path)
    world = load_world(world_path)
    axis = ring_yaw(world, placement.x, placement.y) if placement.task == "pick" else None  # its hole's axis
    start = start_near(world, world_occupancy(world), placement.x, placement.y, axis)
    if start is None:
        raise RuntimeError(f"no free start with a view of {placement.key}")
    data["robot"] = {"x": round(start[0], 3), "y": round(start[1], 3), "yaw": round(start[2], 4)}
    write_world(data, world_path, header=f"# bench_manipulation: {placement.key}, the robot beside it\n")
    world = load_world(world_path)
    woman = next(w for w in world.women if w.id in world.gargamel.likes)
    prefers = world.gargamel.preferences or {}
    memory = {
        "favourite_colours": {woman.id: placement.colour},
        "preferences": [prefers.get("hair_colour"), prefers.get("hairstyle")],
    }
    if placement.task == "pick":
        memory["coin_tossed_for"] = placement.colour
    start_file = out / "start.json"
    start_file.write_text(
        json.dumps({"state": START_STATE[placement.task], "mission": {"woman": woman.id}, "memory": memory})
    )
    return world_path, start_file


def run_one(placement: Placement, out: Path, launch_extra: dict) -> dict:
    """One placement in this process (its own roscore): the result as a dict."""
    from fault_drivers import LocalisationErrors, Watch
    from launcher import RosMaster, final_task_args

    from erazem_world.loader import load_world
    from face_detector.node_config import prepare_recogniser

    world_path, start_file = prepare(placement, out)
    world = load_world(world_path)
    prepare_recogniser(world)  # a new gallery is trained before the clock starts, as make run does
    master = RosMaster(sim_time=True, log_dir=out / "ros_logs").start()
    os.environ.update(ROS_MASTER_URI=master.uri, ROS_IP="127.0.0.1", ROS_LOG_DIR=str(master.log_dir))
    started, wanted = time.monotonic(), EVENT_OF[placement.task]
    result = {
        **asdict(placement),
        "key": placement.key,
        "start": [world.robot.x, world.robot.y, world.robot.yaw],
    }
    try:
        args = final_task_args(
            world, out, real_time_factor=0.0, time_limit_s=TIME_LIMIT_S, seed=placement.seed
        )
        launch = master.roslaunch(
            "launch/final_task.launch", start_from=str(start_file), **args, **launch_extra
        )
        import rospy

        rospy.init_node("bench_manipulation", disable_signals=True)
        watch = Watch(rospy)
        localisation = LocalisationErrors(rospy, watch)
        attempts: dict[int, float] = {}  # arm task id -> sim s it was first seen

        def event_time() -> float | None:
            """Sim s of the simulator's event for this placement (its task, its colour), if it came."""
            return next(
                (
                    float(e["time"])
                    for e in list(watch.events)
                    if e.get("event") == wanted and e.get("colour") == placement.colour
                ),
                None,
            )

        def stepping_back(event_t: float) -> bool:
            """Still at the object after the event (the step back out, where it may touch something)."""
            return watch.state == APPROACH_STATE[placement.task] and rospy.get_time() < event_t + 30.0

        while time.monotonic() - started < WALL_LIMIT_S and launch.alive() and watch.state != "FAILED":
            task = watch.movement_task
            if task and task.get("kind") == TASK_OF[placement.task]:
                attempts.setdefault(int(task["id"]), rospy.get_time())
            event_t = event_time()
            if event_t is not None and not stepping_back(event_t):
                break
            if rospy.get_time() > TIME_LIMIT_S + 30.0:
                break
            time.sleep(0.2)
        localisation.stop()
        event_t = event_time()
        approached = watch.first_entered((APPROACH_STATE[placement.task],))
        at_arm = [
            min(localisation.errors, key=lambda s: abs(s[0] - t))[1]
            for t in attempts.values()
            if localisation.errors
        ]
        result.update(
            success=event_t is not None,
            attempts=len(attempts),
            state=watch.state or "none",
            sim_s=round(rospy.get_time(), 1),
            wall_s=round(time.monotonic() - started, 1),
            approach_to_event_s=round(event_t - approached, 1)
            if event_t is not None and approached
            else None,
            wrong_events=[
                e
                for e in watch.events
                if e.get("event") in EVENT_OF.values() and e.get("colour") != placement.colour
            ],
            collisions=[
                f"{e.get('with')} at {float(e.get('time', 0.0)):.1f} s"
                for e in watch.events
                if e.get("event") == "collision"
            ],
            localiser_at_arm_m=[round(e, 3) for e in at_arm],
            localiser_mean_m=round(statistics.fmean(e[1] for e in localisation.errors), 3)
            if localisation.errors
            else None,
        )
        rospy.signal_shutdown("placement over")
    finally:
        master.stop()
    brain_lines = [
        line
        for log in sorted((out / "ros_logs").rglob("brain*.log"))
        for line in log.read_text(errors="replace").splitlines()
    ]
    result["by_sight"] = by_sight_of(brain_lines)
    if result.get("success"):
        result["reason"] = ""
        return result
    try:
        result["reason"] = json.loads((out / "brain.json").read_text()).get("reason", "")
    except (OSError, ValueError):
        result["reason"] = "no brain.json"
    if result.get("state") != "FAILED":
        result["reason"] = (
            f"no {wanted} of the {placement.colour} by {result.get('sim_s')} sim s ({result['reason']})"
        )
    result["log"] = [  # the brain's lines on what failed: the arm, the stands
        line for line in brain_lines if "failed" in line or "no safe place" in line or "no place" in line
    ][-6:]
    return result


def by_sight_of(brain_lines: list[str]) -> list[str]:
    """Per arm attempt, whether the brain measured the object again by sight from its approach
    point ("measured", the fresh place the arm point came from), at its viewing point after
    too few sightings there ("measured at its view"), or not at all ("not seen": the trusted
    estimate stood), from the brain's log lines in order (bench_by_sight.attempts)."""
    from bench_by_sight import attempts

    return [result for result, _ in attempts(brain_lines)]


def summary(rows: list[dict]) -> list[dict]:
    """Per task and kind of place (and all together): placements, success first try and within
    two, time from the approach to the event per attempt, misses and collisions."""
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for row in rows:
        groups[(row["task"], row["place"])].append(row)
        groups[(row["task"], "all")].append(row)
    table = []
    for (task, place), group in sorted(groups.items()):
        ok = [r for r in group if r.get("success")]
        per_attempt = [
            r["approach_to_event_s"] / max(1, r["attempts"]) for r in ok if r.get("approach_to_event_s")
        ]
        table.append(
            {
                "task": task,
                "place": place,
                "n": len(group),
                "first_try": sum(r.get("attempts", 0) <= 1 for r in ok) / len(group),
                "within_two": sum(r.get("attempts", 0) <= 2 for r in ok) / len(group),
                "success": len(ok) / len(group),
                "s_per_attempt": round(statistics.median(per_attempt), 1) if per_attempt else None,
                "misses": sum(max(0, r.get("attempts", 0) - (1 if r.get("success") else 0)) for r in group),
                "collisions": sum(len(r.get("collisions", [])) for r in group),
                "by_sight": [
                    sum(sum(seen != "not seen" for seen in r.get("by_sight", [])) for r in group),
                    sum(len(r.get("by_sight", [])) for r in group),
                ],
                "gap_m": [min(r["gap_m"] for r in group), max(r["gap_m"] for r in group)],
            }
        )
    return table


def print_table(table: list[dict], rows: list[dict]) -> None:
    print(
        f"{'task':5} {'place':10} {'n':>4} {'1st try':>8} {'in two':>7} {'success':>8} {'s/try':>6} {'misses':>6} {'hits':>5} {'by sight':>9}"
    )
    for t in table:
        per = f"{t['s_per_attempt']:.1f}" if t["s_per_attempt"] is not None else "-"
        sight = "{}/{}".format(*t.get("by_sight", ("-", "-")))
        print(
            f"{t['task']:5} {t['place']:10} {t['n']:4d} {t['first_try']:8.3f} {t['within_two']:7.3f} "
            f"{t['success']:8.3f} {per:>6} {t['misses']:6d} {t['collisions']:5d} {sight:>9}"
        )
    for row in rows:
        if not row.get("success"):
            print(
                f"  FAILED {row['key']} ({row['place']}, gap {row['gap_m']:.2f} m): {row.get('reason', '')}"
            )


def current_commit() -> str:
    """The short hash of the checkout this bench runs in."""
    from launcher import REPO_ROOT

    return os.popen(f"git -C {REPO_ROOT} rev-parse --short HEAD").read().strip()


def commits_of(rows: list[dict]) -> str:
    """Which commits the rows ran at, with how many each: a file filled over several sittings says so."""
    counts: dict[str, int] = {}
    for row in rows:
        counts[row.get("commit", "?")] = counts.get(row.get("commit", "?"), 0) + 1
    if len(counts) == 1:
        return next(iter(counts))
    return ", ".join(f"{commit} ({n})" for commit, n in counts.items())


def write_results(out: Path, rows: list[dict], args: argparse.Namespace, complete: bool) -> None:
    data = {
        "commit": commits_of(rows),
        "complete": complete,
        "seeds": sorted({r["seed"] for r in rows}),
        "features": list(FEATURES),
        "map_shifted": MAP_SHIFTED if args.map_shifted else None,
        "time_limit_s": TIME_LIMIT_S,
        "summary": summary(rows),
        "rows": rows,
    }
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(data, indent=1) + "\n")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--placements", type=int, default=200, help="placements to run (default 200)")
    parser.add_argument("--first-seed", type=int, default=FIRST_SEED, help="first world seed")
    parser.add_argument(
        "--map-shifted", action="store_true", help="the maps given to the robot displaced 5 cm, 1 deg"
    )
    parser.add_argument("--out", type=Path, default=None, help=f"results JSON (default {RESULTS})")
    parser.add_argument("--one", help=argparse.SUPPRESS)  # a placement's JSON: run it in this process
    parser.add_argument("--run-dir", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    extra = MAP_SHIFTED if args.map_shifted else {}
    if args.one:
        result = run_one(Placement(**json.loads(args.one)), args.run_dir, extra)
        (args.run_dir / "result.json").write_text(json.dumps(result, indent=1))
        return 0
    from launcher import run_with_deadline

    out = args.out or (RESULTS.with_name("manipulation_map_shifted.json") if args.map_shifted else RESULTS)
    earlier = json.loads(out.read_text()) if out.exists() else {"rows": [], "commit": "?"}
    rows, old_commit = earlier["rows"], earlier["commit"]
    for row in rows:
        row.setdefault("commit", old_commit)
    done = {r["key"] for r in rows}
    todo = [p for p in interleaved(chosen_placements(args.first_seed, args.placements)) if p.key not in done]
    print(f"[manipulation] {len(todo)} placements to run, {len(done)} already in {out}", flush=True)
    runs, commit = Path(tempfile.mkdtemp(prefix="erazem-manipulation-")), current_commit()
    for n, placement in enumerate(todo, 1):
        run_dir = runs / placement.key.replace(":", "_")
        run_dir.mkdir(parents=True, exist_ok=True)
        argv = [sys.executable, __file__, "--one", json.dumps(asdict(placement)), "--run-dir", str(run_dir)]
        argv += ["--map-shifted"] if args.map_shifted else []
        run = run_with_deadline(argv, WALL_LIMIT_S + 120.0, cwd=ROOT)
        try:
            row = json.loads((run_dir / "result.json").read_text())
        except (OSError, ValueError):
            why = f"the run gave no result{run.killed_note()}: {run.last_words()}"
            row = {**asdict(placement), "key": placement.key, "success": False, "attempts": 0, "reason": why}
        row["run_dir"] = str(run_dir)
        row["commit"] = commit
        rows.append(row)
        write_results(out, rows, args, complete=False)
        verdict = "OK" if row.get("success") else "FAILED"
        print(
            f"[manipulation] {n}/{len(todo)} {placement.key} ({placement.place}, gap {placement.gap_m:.2f} m): "
            f"{verdict} in {row.get('attempts', 0)} tries, {row.get('wall_s', 0):.0f} wall s {row.get('reason', '')[:90]}",
            flush=True,
        )
    write_results(out, rows, args, complete=True)
    print_table(summary(rows), rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
