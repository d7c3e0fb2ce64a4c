#!/usr/bin/env python3
"""Navigation benchmark: planning time, goals reached, localisation error, update time.

Offline: global planning time (costmap built, Dijkstra through
skimage.graph.MCP_Geometric, start and goal drawn from free space) on the
default map (maps/default.yaml) and on a 20 x 20 m synthetic map of 16 rooms.
Live: sim.launch (noise on, real_time_factor 0, camera 320 x 240 at 60 deg)
and navigation.launch on the default world; the planner drives N seeded random
goals (default 50) and the localiser's tf estimate is compared with
/sim/ground_truth throughout (mean, 95th percentile, max); /sim/events counts
collisions. The scans and odometry of that drive are then replayed through the
localiser's own code with config/localiser.yaml, on its 2.5 cm map (as navigation.launch
runs it) to time each filter update and record its particle count, and on the 5 cm map
for comparison. Writes bench/results/navigation.json (`--record FILE` keeps the drive).
--generated N: the same 12-goal drive on the default world, N generated worlds from
--first-seed up and --course-like M more (thin walls, diagonal walls, wall stubs, blocks
flush against walls), one row per world; exits 1 unless every world localises within 2 cm
mean and 5 cm p95 with every goal reached and no collision.
--wells: instead, drive past every well of the default world and of 5
generated worlds with the straight line grazing it (tests/integration/
test_nav_wells.py, one simulator per world): goals reached, collisions, sim and
wall time per world. Writes bench/results/navigation_wells.json.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "tests" / "integration"))

from launcher import RosMaster, run_with_deadline  # noqa: E402

from erazem_geometry.grid import OCCUPIED, OccupancyGrid  # noqa: E402
from erazem_ros.params import load_config  # noqa: E402
from navigation.costmap import Costmap, CostmapConfig  # noqa: E402
from navigation.global_planner import GlobalPlanner, PlannerConfig  # noqa: E402
from navigation.likelihood_field import LaserModelConfig, Scan  # noqa: E402
from navigation.localiser import Localiser, UpdateConfig  # noqa: E402
from navigation.map_io import load_map_yaml  # noqa: E402
from navigation.particle_filter import FilterConfig  # noqa: E402

CONFIG = ROOT / "catkin_ws" / "src" / "navigation" / "config"
RESULTS = ROOT / "bench" / "results" / "navigation.json"


def sixteen_rooms(size_m: float = 20.0, resolution: float = 0.05) -> OccupancyGrid:
    """20 x 20 m: a 4 x 4 grid of 5 m rooms, each wall with a 1 m door in its middle."""
    cells = int(round(size_m / resolution))
    room = cells // 4
    door = int(round(1.0 / resolution))
    data = np.zeros((cells, cells), dtype=np.int8)
    for k in range(5):
        line = min(k * room, cells - 2)
        data[line : line + 2, :] = OCCUPIED
        data[:, line : line + 2] = OCCUPIED
    for k in range(1, 4):
        line = k * room
        for j in range(4):
            middle = j * room + room // 2
            data[line : line + 2, middle - door // 2 : middle + door // 2] = 0
            data[middle - door // 2 : middle + door // 2, line : line + 2] = 0
    return OccupancyGrid(data, resolution)


def planning_times(grid: OccupancyGrid, planner_params: dict, pairs: int, seed: int) -> dict:
    """Wall ms of GlobalPlanner.plan between random free cells (costmap inflated beforehand)."""
    costmap = Costmap(grid, load_config(CostmapConfig, planner_params))
    costmap.refresh()
    planner = GlobalPlanner(load_config(PlannerConfig, planner_params))
    rows, cols = np.nonzero(grid.obstacle_distance >= 0.3)
    xs, ys = grid.cell_to_world(rows, cols)
    rng = np.random.default_rng(seed)
    times, lengths = [], []
    while len(times) < pairs:
        a, b = rng.integers(len(xs), size=2)
        start = time.perf_counter()
        plan = planner.plan(costmap, (xs[a], ys[a]), (xs[b], ys[b]))
        times.append((time.perf_counter() - start) * 1000.0)
        lengths.append(float(np.hypot(*np.diff(plan.path, axis=0).T).sum()))
    return {
        "map_cells": f"{grid.width} x {grid.height}",
        "plans": pairs,
        "mean_ms": statistics.mean(times),
        "p95_ms": float(np.percentile(times, 95)),
        "max_ms": max(times),
        "mean_path_m": statistics.mean(lengths),
    }


COURSE_LIKE_FEATURES = ("diagonal_walls", "wall_stubs", "blocks_on_walls")
"""Generator features of a course-like arena: diagonal walls at any slant, short wall pieces and
blocks flush against walls (with walls of at most 7 cm, world_seeds' thin worlds)."""


def generated_world(seed: int, folder: Path, features: tuple[str, ...] | None = None) -> Path:
    """The generator's world for `seed` (with `features`), written to `folder` (erazem_world.generator)."""
    from erazem_world.generator import generate_world_data, write_world

    path = Path(folder) / f"gen_{seed}.yaml"
    write_world(generate_world_data(seed, path, features), path)
    return path


def world_with_walls(world_arg: str, thickness: float, folder: Path) -> str:
    """A copy of a world (name or YAML path) whose every wall is `thickness` m thick; its path."""
    from erazem_world.world import resolve_world_path

    data = yaml.safe_load(Path(resolve_world_path(world_arg)).read_text())
    for wall in data["walls"]:
        wall["thickness"] = thickness
    path = folder / f"{Path(world_arg).stem}_walls_{round(thickness * 100)}cm.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return str(path)


def live_drive(goals: int, seed: int, world_arg: str = "default") -> tuple[dict, dict]:
    """Drive `goals` random goals in the simulator; results and the recorded scans/odometry."""
    from test_nav_default_world import Recorder, drive_to, move_base_client, random_goals

    from erazem_world import load_world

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
            "launch/navigation.launch", initial_x=start.x, initial_y=start.y, initial_yaw=start.yaw, seed=seed
        )
        import rospy
        from actionlib_msgs.msg import GoalStatus
        from nav_msgs.msg import Odometry
        from sensor_msgs.msg import LaserScan

        from erazem_geometry.transforms import (
            matrix_from_transform_msg,
            pose2d_from_matrix,
            yaw_from_quaternion,
        )

        rospy.init_node("bench_navigation", disable_signals=True)
        recorder = Recorder(rospy)
        scans, scan_stamps, truth = [], [], []

        def on_truth(msg):
            q = msg.pose.pose.orientation
            position = msg.pose.pose.position
            truth.append(
                (msg.header.stamp.to_sec(), position.x, position.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))
            )

        rospy.Subscriber("/sim/ground_truth", Odometry, on_truth, queue_size=50)

        def on_scan(msg):
            try:
                t = recorder.tf_buffer.lookup_transform(
                    "odom", "base_footprint", msg.header.stamp, rospy.Duration(0.3)
                )
            except Exception:  # noqa: BLE001 - a scan without odometry is just not recorded
                return
            odom = pose2d_from_matrix(matrix_from_transform_msg(t.transform))
            scan_stamps.append(msg.header.stamp.to_sec())
            scans.append(
                (
                    odom,
                    np.asarray(msg.ranges, dtype=np.float32),
                    msg.angle_min,
                    msg.angle_increment,
                    msg.range_min,
                    msg.range_max,
                )
            )

        rospy.Subscriber("/scan", LaserScan, on_scan, queue_size=20)
        client = move_base_client(rospy, recorder, 60.0)
        wall_start, sim_start = time.monotonic(), rospy.Time.now().to_sec()
        results = []
        for i, goal in enumerate(random_goals(world, goals, seed=seed)):
            state, text, sim_s, (tx, ty) = drive_to(rospy, client, recorder, goal)
            ok = state == GoalStatus.SUCCEEDED
            results.append(
                {
                    "goal": goal,
                    "reached": ok,
                    "sim_s": sim_s,
                    "true_error_m": math.hypot(tx - goal[0], ty - goal[1]),
                    "text": text,
                }
            )
            print(
                f"  goal {i + 1:2d} ({goal[0]:5.2f}, {goal[1]:5.2f}) {'ok ' if ok else 'FAIL'} {sim_s:5.1f} s  {text}",
                flush=True,
            )
        sim_total, wall_total = rospy.Time.now().to_sec() - sim_start, time.monotonic() - wall_start
        recorder.running = False
        errors = np.array([e for e in recorder.errors if e[0] >= sim_start])
        reached = [r for r in results if r["reached"]]
        summary = {
            "goals": len(results),
            "reached": len(reached),
            "success_rate": len(reached) / len(results),
            "mean_time_to_goal_sim_s": statistics.mean(r["sim_s"] for r in reached) if reached else None,
            "mean_true_distance_to_goal_m": statistics.mean(r["true_error_m"] for r in reached)
            if reached
            else None,
            "collisions": len(recorder.collisions()),
            "collided_with": sorted({e.get("with", "?") for e in recorder.collisions()}),
            "first_collisions": [
                {"time": e["time"], "with": e.get("with"), "truth": truth_near(truth, e["time"])}
                for e in recorder.collisions()[:5]
            ],
            "drive_sim_s": sim_total,
            "drive_wall_s": wall_total,
            "localisation_samples": len(errors),
            "loc_error_mean_m": float(errors[:, 1].mean()),
            "loc_error_p95_m": float(np.percentile(errors[:, 1], 95)),
            "loc_error_max_m": float(errors[:, 1].max()),
            "yaw_error_mean_deg": math.degrees(float(errors[:, 2].mean())),
            "yaw_error_p95_deg": math.degrees(float(np.percentile(errors[:, 2], 95))),
            "yaw_error_max_deg": math.degrees(float(errors[:, 2].max())),
            "failures": [r for r in results if not r["reached"]],
        }
        laser = recorder.tf_buffer.lookup_transform("base_footprint", "camera_depth_frame", rospy.Time(0))
        laser_pose = pose2d_from_matrix(matrix_from_transform_msg(laser.transform))
        kept = min(len(scans), len(scan_stamps))  # scans still arrive while this runs
        recording = {
            "scans": scans[:kept],
            "start": (start.x, start.y, start.yaw),
            "laser_pose": laser_pose,
            "truth": truth_at(np.array(truth), np.array(scan_stamps[:kept])),
            "stamps": np.array(scan_stamps[:kept]),
        }
        return summary, recording
    finally:
        master.stop()


def save_recording(path: Path, recording: dict, world_arg: str) -> None:
    """Pickle a live drive's recording with the world it ran in (read by bench/bench_localiser.py)."""
    import pickle

    from erazem_world.world import resolve_world_path

    path.parent.mkdir(parents=True, exist_ok=True)
    data = dict(recording, world=str(resolve_world_path(world_arg)))
    path.write_bytes(pickle.dumps(data, protocol=pickle.HIGHEST_PROTOCOL))
    print(f"recorded {len(recording['scans'])} scans to {path}", flush=True)


def truth_at(truth: np.ndarray, stamps: np.ndarray) -> np.ndarray:
    """Ground truth (x, y, yaw) linearly interpolated at `stamps` (truth rows: t, x, y, yaw)."""
    t = truth[:, 0]
    yaw = np.unwrap(truth[:, 3])
    return np.column_stack(
        [np.interp(stamps, t, truth[:, 1]), np.interp(stamps, t, truth[:, 2]), np.interp(stamps, t, yaw)]
    )


def truth_near(truth: list, time_s: float) -> list[float] | None:
    """The ground truth sample (x, y, yaw) nearest to a sim time, rounded to the centimetre."""
    if not truth:
        return None
    sample = min(truth, key=lambda row: abs(row[0] - time_s))
    return [round(v, 3) for v in sample[1:]]


def replay(recording: dict, localiser_params: dict, grid: OccupancyGrid) -> dict:
    """Replay the drive through Localiser on `grid`: wall ms per filter update, its particle count,
    and the estimate's error against the ground truth at every scan after the first update."""
    from navigation.localiser import compose, inverse

    localiser = Localiser(
        load_config(FilterConfig, localiser_params),
        load_config(LaserModelConfig, localiser_params),
        load_config(UpdateConfig, localiser_params),
        np.random.default_rng(0),
    )
    localiser.set_map(grid)
    localiser.set_pose(recording["start"], np.diag([0.01, 0.01, 0.003]))
    laser_pose = recording["laser_pose"]
    times, counts, errors = [], [], []
    for (odom, ranges, angle_min, increment, range_min, range_max), true in zip(
        recording["scans"], recording["truth"], strict=True
    ):
        scan = Scan(ranges, angle_min, increment, range_min, range_max)
        particles = len(localiser.filter.particles)
        start = time.perf_counter()
        if localiser.process_scan(tuple(odom), scan, laser_pose):
            times.append((time.perf_counter() - start) * 1000.0)
            counts.append(particles)
        if localiser.odom_at_update is not None:
            x, y, _ = compose(
                compose(localiser.pose_at_update, inverse(localiser.odom_at_update)), tuple(odom)
            )
            errors.append(math.hypot(x - true[0], y - true[1]))
    return {
        "map_resolution_m": grid.resolution,
        "scans": len(recording["scans"]),
        "updates": len(times),
        "update_mean_ms": statistics.mean(times),
        "update_p95_ms": float(np.percentile(times, 95)),
        "update_max_ms": max(times),
        "particles_mean": statistics.mean(counts),
        "particles_min": min(counts),
        "particles_max": max(counts),
        "loc_error_mean_m": float(np.mean(errors)),
        "loc_error_p95_m": float(np.percentile(errors, 95)),
        "loc_error_max_m": float(np.max(errors)),
    }


def world_seeds(
    count: int, thin: int, first_seed: int = 1, features: tuple[str, ...] | None = None, thin_m: float = 0.07
) -> list[int]:
    """The first `thin` seeds from `first_seed` up whose walls (with `features`) are all at most
    `thin_m` thick, and the first `count - thin` others: a fixed, reproducible mix of thin- and
    thick-walled generated worlds."""
    from erazem_world.generator import generate_world_data

    thin_seeds, other_seeds, seed = [], [], first_seed - 1
    while len(thin_seeds) < thin or len(other_seeds) < count - thin:
        seed += 1
        outer = generate_world_data(seed, None, features)["walls"][0]["thickness"]  # the thickest wall
        chosen = thin_seeds if outer <= thin_m else other_seeds
        if len(chosen) < (thin if outer <= thin_m else count - thin):
            chosen.append(seed)
    return sorted(thin_seeds + other_seeds)


def navigation_worlds(
    folder: Path, count: int, thin: int, first_seed: int, course_like: int
) -> list[tuple[str, str]]:
    """(YAML path written to `folder`, "generated" | "course-like") of the worlds `--generated count
    --thin thin --first-seed first_seed --course-like course_like` drives (the default world
    aside): `count` generated from `first_seed` up (`thin` of them thin-walled), `course_like`
    thin-walled ones with COURSE_LIKE_FEATURES from first_seed + 1000 up. bench_movement.py's
    fine approach runs on the same worlds."""
    worlds = [(str(generated_world(s, folder)), "generated") for s in world_seeds(count, thin, first_seed)]
    worlds += [
        (str(generated_world(s, folder, COURSE_LIKE_FEATURES)), "course-like")
        for s in world_seeds(course_like, course_like, first_seed + 1000, COURSE_LIKE_FEATURES)
    ]
    return worlds


def worlds_drive(
    goals: int,
    count: int,
    thin: int,
    seed: int,
    out: Path,
    first_seed: int = 1,
    course_like: int = 0,
    record_dir: Path | None = None,
) -> int:
    """Live drive on the default world, `count` generated ones from `first_seed` up (`thin` of them
    thin-walled) and `course_like` thin-walled ones with COURSE_LIKE_FEATURES (seeds from
    first_seed + 1000 up), each replayed on the localiser's 2.5 cm map and the 5 cm one; a table
    per world and bench/results/navigation_worlds.json. Each world runs in its own process (rospy
    allows one node per process); `record_dir` keeps every drive for bench/bench_localiser.py."""
    import subprocess
    import tempfile

    from erazem_world import load_world

    rows = []
    with tempfile.TemporaryDirectory() as folder:
        worlds = [
            ("default", "default"),
            *navigation_worlds(Path(folder), count, thin, first_seed, course_like),
        ]
        for n, (world_arg, kind) in enumerate(worlds, 1):
            world = load_world(world_arg)
            structural = [w.thickness for w in world.walls if w.length != w.thickness]
            print(
                f"[{n}/{len(worlds)}] {world.name}: walls {min(structural):.3f}-{max(structural):.3f} m",
                flush=True,
            )
            result = Path(folder) / f"{world.name}.json"
            command = [
                sys.executable,
                __file__,
                "--world",
                world_arg,
                "--goals",
                str(goals),
                "--seed",
                str(seed),
            ]
            if record_dir is not None:
                command += ["--record", str(Path(record_dir) / f"{world.name}.pkl")]
            subprocess.run(command + ["--out", str(result)], check=False)
            if not result.exists():
                rows.append(
                    {
                        "world": world.name,
                        "kind": kind,
                        "error": "the drive wrote no result (see its output above)",
                    }
                )
                continue
            single = json.loads(result.read_text())
            rows.append(
                {
                    "world": world.name,
                    "kind": kind,
                    "wall_thickness_min_m": min(structural),
                    "wall_thickness_max_m": max(structural),
                    "drive": single["drive"],
                    "replay": {
                        "0.025": single["localiser_updates"],
                        "0.05": single["localiser_replay_5cm_map"],
                    },
                }
            )
    print(
        f"\n{'world':9s} {'kind':11s} {'walls cm':>9s} {'reached':>8s} {'coll':>4s} {'loc mean/p95/max cm':>20s}"
        f" {'replay 2.5 cm map':>18s} {'5 cm map':>11s}"
    )
    for r in rows:
        if "error" in r:
            print(f"{r['world']:9s} {r['kind']:11s} {r['error']}")
            continue
        d, a, b = r["drive"], r["replay"]["0.025"], r["replay"]["0.05"]
        print(
            f"{r['world']:9s} {r['kind']:11s} {r['wall_thickness_min_m'] * 100:4.1f}-{r['wall_thickness_max_m'] * 100:4.1f}"
            f" {d['reached']:3d}/{d['goals']:<3d} {d['collisions']:4d}"
            f" {d['loc_error_mean_m'] * 100:6.1f} /{d['loc_error_p95_m'] * 100:5.1f} /{d['loc_error_max_m'] * 100:5.1f}"
            f" {a['loc_error_mean_m'] * 100:9.1f} /{a['loc_error_p95_m'] * 100:5.1f}"
            f" {b['loc_error_mean_m'] * 100:4.1f} /{b['loc_error_p95_m'] * 100:5.1f}"
        )
    out.parent.mkdir(parents=True, exist_ok=True)
    machine = f"{platform.node()} ({os.cpu_count()} cores), load {os.getloadavg()[0]:.1f}"
    out.write_text(
        json.dumps(
            {
                "machine": machine,
                "arguments": f"--generated {count} --thin {thin} --first-seed {first_seed} --course-like {course_like}",
                "goals_per_world": goals,
                "worlds": rows,
            },
            indent=2,
            default=float,
        )
        + "\n"
    )
    print(f"wrote {out}")
    ok = all(
        "error" not in r
        and r["drive"]["loc_error_mean_m"] <= 0.02
        and r["drive"]["loc_error_p95_m"] <= 0.05
        and r["drive"]["collisions"] == 0
        and r["drive"]["reached"] == r["drive"]["goals"]
        for r in rows
    )
    return 0 if ok else 1


def wells_drive() -> int:
    """Every well of the default world and of GENERATED_WORLD_SEEDS generated worlds, grazed; a table.

    Each world is one run of the integration test (rostest erazem_tests nav_wells.test
    world:=NAME x:=.. y:=.. yaw:=.., tests/worlds/gen_N.yaml), which leaves its report in
    $ERAZEM_NAV_WELLS_RESULTS.
    """
    import tempfile

    from test_nav_wells import GENERATED_WORLD_SEEDS

    from erazem_world import load_world

    rows = []
    for world_arg in ["default"] + [f"gen_{seed}" for seed in GENERATED_WORLD_SEEDS]:
        with tempfile.TemporaryDirectory() as folder:
            out = Path(folder) / "report.json"
            env = {
                **os.environ,
                "ERAZEM_NAV_WELLS_RESULTS": str(out),
                "ROS_LOG_DIR": str(Path(folder) / "log"),
            }
            path = "default" if world_arg == "default" else ROOT / "tests" / "worlds" / f"{world_arg}.yaml"
            robot = load_world(path).robot
            argv = ["rostest", "erazem_tests", "nav_wells.test", f"world:={world_arg}"]
            argv += [f"x:={robot.x}", f"y:={robot.y}", f"yaw:={robot.yaw}"]
            done = run_with_deadline(argv, 900, cwd=ROOT, env=env)
            if not out.exists():
                print(
                    f"  {world_arg}: the rostest run left no report{done.killed_note()}:\n{done.stdout[-3000:]}",
                    flush=True,
                )
                rows.append(
                    {
                        "world": world_arg,
                        "wells": 0,
                        "wells_grazed": 0,
                        "goals": 0,
                        "reached": 0,
                        "collisions": 0,
                        "sim_s": 0.0,
                        "wall_s": 0.0,
                        "failures": ["no report"],
                    }
                )
                continue
            report = json.loads(out.read_text())
        goals = report["goals"]
        reached = sum(r["state"] == 3 for r in report["results"])  # actionlib GoalStatus.SUCCEEDED
        rows.append(
            {
                "world": report["world"],
                "wells": report["wells"],
                "wells_grazed": report["wells_grazed"],
                "goals": len(goals),
                "reached": reached,
                "collisions": report["collisions"],
                "first_collisions": report["first_collisions"],
                "sim_s": report["sim_s"],
                "wall_s": report["wall_s"],
                "failures": [
                    (g, r) for g, r in zip(goals, report["results"], strict=True) if r["state"] != 3
                ],
            }
        )
        print(f"  {rows[-1]}", flush=True)
    print(
        f"\n{'world':10s} {'wells':>5s} {'grazed':>6s} {'reached':>9s} {'collisions':>10s} {'sim s':>7s} {'wall s':>7s}"
    )
    for r in rows:
        print(
            f"{r['world']:10s} {r['wells']:5d} {r['wells_grazed']:6d} {r['reached']:4d} / {r['goals']:<3d}"
            f" {r['collisions']:10d} {r['sim_s']:7.0f} {r['wall_s']:7.0f}"
        )
    out = RESULTS.with_name("navigation_wells.json")
    out.parent.mkdir(parents=True, exist_ok=True)
    machine = f"{platform.node()} ({os.cpu_count()} cores), load {os.getloadavg()[0]:.1f}"
    out.write_text(json.dumps({"machine": machine, "worlds": rows}, indent=2, default=float) + "\n")
    print(f"wrote {out.relative_to(ROOT)}")
    return 0 if all(r["reached"] == r["goals"] and r["collisions"] == 0 for r in rows) else 1


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--goals", type=int, default=50, help="random goals in the live drive")
    parser.add_argument("--seed", type=int, default=11)
    parser.add_argument("--offline-only", action="store_true", help="planning times only (no simulator)")
    parser.add_argument("--wells", action="store_true", help="only the well-grazing drive on 6 worlds")
    parser.add_argument("--world", default="default", help="live drive: a world name or YAML path")
    parser.add_argument(
        "--wall-thickness",
        type=float,
        default=None,
        help="live drive: every wall of the world this thick (m)",
    )
    parser.add_argument(
        "--generated",
        type=int,
        default=0,
        help="instead: live drive (--goals each, default 12) on the default world and this many generated"
        " worlds, a row per world (bench/results/navigation_worlds.json)",
    )
    parser.add_argument("--thin", type=int, default=5, help="with --generated: how many with walls <= 7 cm")
    parser.add_argument("--first-seed", type=int, default=1, help="with --generated: the first seed tried")
    parser.add_argument(
        "--course-like",
        type=int,
        default=0,
        help="with --generated: this many more thin-walled worlds with " + ", ".join(COURSE_LIKE_FEATURES),
    )
    parser.add_argument(
        "--record-dir", type=Path, default=None, help="with --generated: keep each drive here (--record)"
    )
    parser.add_argument("--out", type=Path, default=None, help=f"results JSON (default {RESULTS})")
    parser.add_argument(
        "--record",
        type=Path,
        default=None,
        help="live drive: also save its scans, odometry and truth (pickle) for bench/bench_localiser.py",
    )
    args = parser.parse_args()
    if args.wells:
        return wells_drive()
    if args.generated:
        out = args.out or RESULTS.with_name("navigation_worlds.json")
        return worlds_drive(
            12 if args.goals == 50 else args.goals,
            args.generated,
            args.thin,
            args.seed,
            out,
            args.first_seed,
            args.course_like,
            args.record_dir,
        )
    args.out = args.out or RESULTS
    world_arg = args.world
    if args.wall_thickness is not None:
        import tempfile

        world_arg = world_with_walls(
            args.world, args.wall_thickness, Path(tempfile.mkdtemp(prefix="bench_nav_"))
        )
    planner_params = yaml.safe_load((CONFIG / "planner.yaml").read_text())
    localiser_params = yaml.safe_load((CONFIG / "localiser.yaml").read_text())
    results = {
        "machine": f"{platform.node()} ({os.cpu_count()} cores), load {os.getloadavg()[0]:.1f}",
        "world": args.world,
        "wall_thickness_m": args.wall_thickness,
    }
    results["planning_default_map"] = planning_times(
        load_map_yaml(ROOT / "maps" / "default.yaml"), planner_params, 200, 1
    )
    results["planning_20x20_map"] = planning_times(sixteen_rooms(), planner_params, 50, 2)
    if not args.offline_only:
        results["drive"], recording = live_drive(args.goals, args.seed, world_arg)
        from erazem_world import load_world
        from erazem_world.maps import LOCALISATION_MAP_RESOLUTION_M, MAP_RESOLUTION_M, world_occupancy

        world = load_world(world_arg)
        if args.record is not None:
            save_recording(args.record, recording, world_arg)
        results["localiser_updates"] = replay(
            recording, localiser_params, world_occupancy(world, LOCALISATION_MAP_RESOLUTION_M)
        )
        results["localiser_replay_5cm_map"] = replay(
            recording, localiser_params, world_occupancy(world, MAP_RESOLUTION_M)
        )
    print("\nNavigation benchmark")
    print(f"{'what':44s} {'value':>14s}")
    for name in ("planning_default_map", "planning_20x20_map"):
        r = results[name]
        print(
            f"{'global plan ' + r['map_cells'] + ' mean / p95 / max ms':44s} {r['mean_ms']:5.1f} / {r['p95_ms']:5.1f} / {r['max_ms']:5.1f}"
        )
    if "drive" in results:
        d, u = results["drive"], results["localiser_updates"]
        print(f"{'goals reached':44s} {d['reached']:>6d} / {d['goals']:<6d}")
        mean_time = d["mean_time_to_goal_sim_s"]
        print(
            f"{'mean time to goal (sim s)':44s} {'none reached' if mean_time is None else f'{mean_time:.1f}':>14s}"
        )
        print(f"{'collisions':44s} {d['collisions']:14d}")
        print(
            f"{'loc error mean / p95 / max (m)':44s} {d['loc_error_mean_m']:.3f} / {d['loc_error_p95_m']:.3f} / {d['loc_error_max_m']:.3f}"
        )
        print(
            f"{'yaw error mean / p95 / max (deg)':44s} {d['yaw_error_mean_deg']:.1f} / {d['yaw_error_p95_deg']:.1f} / {d['yaw_error_max_deg']:.1f}"
        )
        print(f"{'drive sim s / wall s':44s} {d['drive_sim_s']:.0f} / {d['drive_wall_s']:.0f}")
        print(f"{'filter update mean / p95 ms':44s} {u['update_mean_ms']:.1f} / {u['update_p95_ms']:.1f}")
        print(
            f"{'particles mean (min-max)':44s} {u['particles_mean']:.0f} ({u['particles_min']}-{u['particles_max']})"
        )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2, default=float) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
