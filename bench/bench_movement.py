#!/usr/bin/env python3
"""Movement benchmark: exploration (smart vs a 1 m lattice, on paper) and fine approach (in the simulator).

Fine-approach section (--section fine_approach [--generated N]): the integration
test's procedure (tests/integration/test_movement_default_world.py) run on the
default world (and N generated ones); per target the error against ground truth,
sim time, retries and the arm event; writes bench/results/movement_fine_approach.json.

Detection section (--section detection [--seeds A-B]): on paper, for fresh generated worlds
with their hard-case features drawn (seeds 5000-5019 unless given; no test or fix used them),
the exploration plan with and without the goals added for detection
(movement.exploration._wall_detection_goals): goals, tour length, planning time, the share of
wall fronts some goal's full turn detects (0.6-2.5 m, within detect_max_incidence_deg of the
wall's normal), and per person the best view any goal has of the face (the smallest angle off
its normal from a goal 0.6-2.5 m away in line of sight), and the turning the detection needs
(movement.exploration.look_arcs, in full turns, against one full turn per goal); writes
bench/results/movement_detection.json and docs/exploration_detection.png.

Exploration section:

For the default world and five generated worlds (fixed seeds) both goal sets
(movement.exploration: smart goals from the map's shape, and the naive
baseline of lattice goals visited nearest-first) are driven on paper: the
project's global planner (navigation costmap + Dijkstra, config/planner.yaml)
plans each leg from the world's robot start; the robot turns on the spot to
the path's direction and to each goal's heading at max_angular and drives at
max_linear, looking along the path (lookahead ahead). Poses every 0.1 s of sim
time feed a Kinect model (60 deg horizontal field of view, depth 0.45-2.5 m,
first hit along each ray); "Kinect coverage" is the share of wall-surface
cells of the map (erazem_geometry.walls.surface_mask: where faces and rings
hang) it has seen so far. Reported per world and method: sim time to 95 %
coverage, final coverage, goals, path length, total time. Writes
bench/results/movement_exploration.json and the picture docs/exploration.png.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import yaml

from erazem_geometry.grid import OccupancyGrid
from erazem_geometry.walls import surface_mask
from erazem_ros.params import load_config
from erazem_world import load_world, parse_world
from erazem_world.generator import generate_world_data
from erazem_world.maps import world_occupancy
from erazem_world.world import World
from movement.coverage import camera_hits
from movement.exploration import (
    ExplorationConfig,
    ExplorationGoal,
    ExplorationPlan,
    grid_baseline_goals,
    plan_exploration,
)
from navigation.costmap import Costmap, CostmapConfig
from navigation.global_planner import GlobalPlanner, PlannerConfig, PlanningError

ROOT = Path(__file__).resolve().parents[1]
NAV_CONFIG = ROOT / "catkin_ws" / "src" / "navigation" / "config" / "planner.yaml"
EXPLORATION_CONFIG = ROOT / "catkin_ws" / "src" / "movement" / "config" / "exploration.yaml"
EXPLORATION_RESULTS = ROOT / "bench" / "results" / "movement_exploration.json"
PICTURE = ROOT / "docs" / "exploration.png"
GENERATED_SEEDS = (1, 2, 3, 4, 5)
SAMPLE_DT_S = 0.1
COVERAGE_GOAL = 0.95
CURVE_STEP_S = 2.0
"""Coverage curves are stored every this many seconds of sim time."""


@dataclass(frozen=True)
class Kinect:
    """The camera model that judges coverage."""

    fov: float = math.radians(60.0)
    min_range: float = 0.45
    max_range: float = 2.5


@dataclass(frozen=True)
class DriveModel:
    """How the robot moves on paper: the planner's cruise speeds."""

    linear: float  # m/s along the path
    angular: float  # rad/s turning on the spot
    lookahead: float  # m ahead on the path the robot looks while driving


@dataclass
class Drive:
    """Sampled poses (t, x, y, yaw) of one tour and its totals."""

    poses: np.ndarray
    path_m: float
    failed_goals: int


def wrap(angle: float) -> float:
    return math.atan2(math.sin(angle), math.cos(angle))


def _samples(t0: float, duration: float, pose_at: Callable[[float], tuple[float, float, float]]) -> Iterator:
    """(t, x, y, yaw) at the global 0.1 s ticks inside [t0, t0 + duration)."""
    k = math.ceil(t0 / SAMPLE_DT_S - 1e-9)
    while k * SAMPLE_DT_S < t0 + duration - 1e-9:
        t = k * SAMPLE_DT_S
        yield (t, *pose_at(t - t0))
        k += 1


def _path_headings(path: np.ndarray, lookahead: float) -> tuple[np.ndarray, np.ndarray]:
    """Arc length at each path vertex and the heading toward the point `lookahead` further on."""
    steps = np.hypot(*np.diff(path, axis=0).T)
    arc = np.concatenate([[0.0], np.cumsum(steps)])
    ahead = np.searchsorted(arc, arc + lookahead).clip(max=len(path) - 1)
    vector = path[ahead] - path
    vector[-1] = path[-1] - path[-2] if len(path) > 1 else (1.0, 0.0)
    for i in range(len(path) - 2, -1, -1):
        if not vector[i].any():
            vector[i] = vector[i + 1]
    return arc, np.arctan2(vector[:, 1], vector[:, 0])


def drive_tour(
    planner: GlobalPlanner,
    costmap: Costmap,
    start: tuple[float, float, float],
    goals: list[ExplorationGoal],
    model: DriveModel,
) -> Drive:
    """Plan each leg from where the robot is and time it: turn to the path, drive, turn to the goal heading."""
    x, y, yaw = start
    clock, path_m, failed = 0.0, 0.0, 0
    poses: list[tuple[float, float, float, float]] = [(0.0, x, y, yaw)]

    def turn(to_yaw: float) -> None:
        nonlocal clock, yaw
        delta = wrap(to_yaw - yaw)
        duration = abs(delta) / model.angular
        here_x, here_y, from_yaw = x, y, yaw
        poses.extend(
            _samples(
                clock,
                duration,
                lambda tau: (here_x, here_y, from_yaw + math.copysign(model.angular * tau, delta)),
            )
        )
        clock += duration
        yaw = wrap(to_yaw)

    for goal in goals:
        try:
            plan = planner.plan(costmap, (x, y), (goal.x, goal.y))
        except PlanningError:
            failed += 1
            continue
        path = plan.path
        if len(path) > 1:
            arc, headings = _path_headings(path, model.lookahead)
            turn(float(headings[0]))
            duration = arc[-1] / model.linear

            def along(tau: float, arc=arc, path=path, headings=headings) -> tuple[float, float, float]:
                s = min(tau * model.linear, arc[-1])
                i = int(np.clip(np.searchsorted(arc, s, side="right") - 1, 0, len(arc) - 2))
                share = (s - arc[i]) / max(arc[i + 1] - arc[i], 1e-9)
                point = path[i] + share * (path[i + 1] - path[i])
                return float(point[0]), float(point[1]), float(headings[i])

            poses.extend(_samples(clock, duration, along))
            clock += duration
            path_m += float(arc[-1])
            x, y = float(path[-1, 0]), float(path[-1, 1])
            yaw = float(headings[-1])
        turn(goal.yaw)
    poses.append((clock, x, y, yaw))
    return Drive(np.array(poses), path_m, failed)


def kinect_coverage(grid: OccupancyGrid, poses: np.ndarray, kinect: Kinect) -> np.ndarray:
    """Share of wall-surface cells seen so far, at each pose."""
    walls = surface_mask(grid)
    seen = np.zeros(grid.data.shape, dtype=bool)
    total = float(walls.sum())
    curve = np.zeros(len(poses))
    for i, (_, x, y, yaw) in enumerate(poses):
        rows, cols = camera_hits(grid, x, y, yaw, walls, kinect.fov, kinect.min_range, kinect.max_range)
        seen[rows, cols] = True
        curve[i] = seen.sum() / total
    return curve


def evaluate(
    grid: OccupancyGrid,
    world: World,
    goals: list[ExplorationGoal],
    planner: GlobalPlanner,
    costmap: Costmap,
    model: DriveModel,
    kinect: Kinect,
) -> dict:
    """One method on one world: the drive, its Kinect coverage curve and the summary numbers."""
    drive = drive_tour(planner, costmap, (world.robot.x, world.robot.y, world.robot.yaw), goals, model)
    curve = kinect_coverage(grid, drive.poses, kinect)
    times = drive.poses[:, 0]
    reached = np.nonzero(curve >= COVERAGE_GOAL)[0]
    ticks = np.arange(0.0, times[-1] + CURVE_STEP_S, CURVE_STEP_S)
    at_ticks = curve[np.clip(np.searchsorted(times, ticks, side="right") - 1, 0, len(curve) - 1)]
    return {
        "goals": len(goals),
        "failed_goals": drive.failed_goals,
        "path_m": drive.path_m,
        "time_s": float(times[-1]),
        "time_to_95_s": float(times[reached[0]]) if len(reached) else None,
        "final_coverage": float(curve[-1]),
        "curve_step_s": CURVE_STEP_S,
        "coverage_curve": [round(float(v), 4) for v in at_ticks],
        "_poses": drive.poses,
    }


def bench_worlds(folder: Path) -> list[tuple[str, World]]:
    """The default world and the generated ones (written beside each other in a temporary folder)."""
    worlds = [("default", load_world("default"))]
    for seed in GENERATED_SEEDS:
        path = folder / f"gen_{seed}.yaml"
        worlds.append((f"gen_{seed}", parse_world(generate_world_data(seed, path), path)))
    return worlds


def draw_picture(grid: OccupancyGrid, plan: ExplorationPlan, smart: dict, baseline: dict, path: Path) -> None:
    """The default map with the triangulation, goals, tour and headings; coverage over time beside it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    image = np.full(grid.data.shape, 0.75)
    image[grid.free_mask] = 1.0
    image[grid.occupied_mask] = 0.0
    x0, y0 = grid.origin_x, grid.origin_y
    extent = (x0, x0 + grid.width * grid.resolution, y0, y0 + grid.height * grid.resolution)
    figure, (ax_map, ax_curve) = plt.subplots(
        1, 2, figsize=(13, 5.6), gridspec_kw={"width_ratios": [1.25, 1]}
    )
    ax_map.imshow(image, cmap="gray", origin="lower", extent=extent, vmin=0, vmax=1)
    if len(plan.triangles):
        ax_map.triplot(
            plan.corners[:, 0], plan.corners[:, 1], plan.triangles, color="tab:green", lw=0.5, alpha=0.6
        )
    ax_map.plot(plan.corners[:, 0], plan.corners[:, 1], "+", color="tab:green", ms=5, label="Harris corners")
    if len(plan.circumcentres):
        ax_map.plot(*plan.circumcentres.T, ".", color="tab:red", ms=4, label="circumcentres in free space")
    poses = smart["_poses"]
    ax_map.plot(poses[:, 1], poses[:, 2], "-", color="tab:blue", lw=1.0, alpha=0.7, label="planned tour")
    added = {(round(x, 6), round(y, 6)) for x, y in plan.added}
    for number, goal in enumerate(plan.goals, start=1):
        colour = "tab:orange" if (round(goal.x, 6), round(goal.y, 6)) in added else "tab:blue"
        ax_map.plot(goal.x, goal.y, "o", color=colour, ms=7, mec="k")
        ax_map.arrow(
            goal.x, goal.y, 0.35 * math.cos(goal.yaw), 0.35 * math.sin(goal.yaw),
            head_width=0.08, color=colour, length_includes_head=True,
        )  # fmt: skip
        ax_map.annotate(str(number), (goal.x, goal.y), xytext=(5, 5), textcoords="offset points", fontsize=8)
    ax_map.plot([], [], "o", color="tab:blue", mec="k", label="goal from the map's shape (number = order)")
    ax_map.plot([], [], "o", color="tab:orange", mec="k", label="goal added for coverage")
    ax_map.set_title("Smart exploration on the default map: goals, tour, headings")
    ax_map.set_xlabel("x (m)")
    ax_map.set_ylabel("y (m)")
    ax_map.set_aspect("equal")
    ax_map.legend(loc="lower left", fontsize=7, framealpha=0.9)
    for result, name in ((smart, "smart"), (baseline, "1 m lattice baseline")):
        ticks = np.arange(len(result["coverage_curve"])) * result["curve_step_s"]
        ax_curve.plot(ticks, np.array(result["coverage_curve"]) * 100.0, label=name)
    ax_curve.axhline(COVERAGE_GOAL * 100.0, color="grey", ls="--", lw=0.8)
    ax_curve.set_xlabel("sim time (s)")
    ax_curve.set_ylabel("wall surface seen by the Kinect (%)")
    ax_curve.set_title("Default world: Kinect coverage over time")
    ax_curve.legend()
    ax_curve.grid(alpha=0.3)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)


def exploration_section() -> dict:
    """Smart vs baseline exploration on every bench world; prints the table, writes JSON and the picture."""
    planner_params = yaml.safe_load(NAV_CONFIG.read_text())
    config = load_config(ExplorationConfig, yaml.safe_load(EXPLORATION_CONFIG.read_text()))
    model = DriveModel(
        planner_params["max_linear"], planner_params["max_angular"], planner_params["lookahead"]
    )
    kinect = Kinect(config.camera_fov, config.camera_min_range, config.view_range)
    results: dict = {
        "machine": f"{platform.node()} ({os.cpu_count()} cores), load {os.getloadavg()[0]:.1f}",
        "drive_model": {
            "linear_m_s": model.linear,
            "angular_rad_s": model.angular,
            "lookahead_m": model.lookahead,
        },
        "kinect": {"fov_deg": math.degrees(kinect.fov), "range_m": [kinect.min_range, kinect.max_range]},
        "coverage_goal": COVERAGE_GOAL,
        "worlds": {},
    }
    with tempfile.TemporaryDirectory() as folder:
        worlds = bench_worlds(Path(folder))
    for name, world in worlds:
        grid = world_occupancy(world)
        costmap = Costmap(grid, load_config(CostmapConfig, planner_params))
        costmap.refresh()
        planner = GlobalPlanner(load_config(PlannerConfig, planner_params))
        start_xy = (world.robot.x, world.robot.y)
        began = time.perf_counter()
        plan = plan_exploration(grid, start_xy, config)
        planning_ms = (time.perf_counter() - began) * 1000.0
        baseline_goals = grid_baseline_goals(
            grid, start_xy, 1.0, config.goal_clearance, config.passage_clearance
        )
        smart = evaluate(grid, world, plan.goals, planner, costmap, model, kinect)
        smart["planning_ms"] = planning_ms
        baseline = evaluate(grid, world, baseline_goals, planner, costmap, model, kinect)
        if name == "default":
            draw_picture(grid, plan, smart, baseline, PICTURE)
        results["worlds"][name] = {"smart": smart, "baseline": baseline}
    for per_world in results["worlds"].values():
        for result in per_world.values():
            result.pop("_poses")
    print_exploration_table(results)
    EXPLORATION_RESULTS.parent.mkdir(parents=True, exist_ok=True)
    EXPLORATION_RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {EXPLORATION_RESULTS.relative_to(ROOT)} and {PICTURE.relative_to(ROOT)}")
    return results


def print_exploration_table(results: dict) -> None:
    print("\nExploration: smart goals vs 1 m lattice (Kinect coverage of wall surfaces, sim time on paper)")
    header = f"{'world':8s} {'method':9s} {'goals':>5s} {'path m':>7s} {'time s':>7s} {'t95 s':>7s} {'final %':>8s}"
    print(header)
    print("-" * len(header))
    for name, per_world in results["worlds"].items():
        for method, r in per_world.items():
            t95 = f"{r['time_to_95_s']:7.1f}" if r["time_to_95_s"] is not None else f"{'never':>7s}"
            print(
                f"{name:8s} {method:9s} {r['goals']:5d} {r['path_m']:7.1f} {r['time_s']:7.1f} {t95}"
                f" {100.0 * r['final_coverage']:8.1f}"
            )
    smart_t95 = [w["smart"]["time_to_95_s"] for w in results["worlds"].values()]
    base_t95 = [w["baseline"]["time_to_95_s"] for w in results["worlds"].values()]
    wins = sum(s is not None and (b is None or s < b) for s, b in zip(smart_t95, base_t95))
    print(f"smart reaches 95 % sooner than the baseline in {wins} of {len(smart_t95)} worlds")


FINE_RESULTS = ROOT / "bench" / "results" / "movement_fine_approach.json"
FINE_TEST = (
    "movement_default_world.test"  # rostest erazem_tests: tests/integration/test_movement_default_world.py
)
FINE_TIMEOUT_S = 900


def fine_approach_run(world: str) -> dict:
    """One simulator run of the integration test's procedure on `world` (a name or a YAML path).

    The rostest file starts the nodes on that world; the test acts as the brain (approach,
    fine approach, arm at every well and ring, ground truth to score) and leaves its
    figures in a JSON file.
    """
    from launcher import run_with_deadline

    from erazem_world import load_world

    start = load_world(world).robot
    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "figures.json"
        env = {**os.environ, "ERAZEM_MOVEMENT_RESULTS": str(out), "ROS_LOG_DIR": str(Path(folder) / "log")}
        argv = ["rostest", "erazem_tests", FINE_TEST, f"world:={world}"]
        argv += [f"initial_x:={start.x}", f"initial_y:={start.y}", f"initial_yaw:={start.yaw}"]
        start_s = time.monotonic()
        done = run_with_deadline(argv, FINE_TIMEOUT_S, cwd=ROOT, env=env)
        rc = -1 if done.timed_out else done.returncode
        if rc:
            print(f"{world}: rostest exit {rc}{done.killed_note()}:\n{done.stdout[-3000:]}", flush=True)
        figures = json.loads(out.read_text()) if out.exists() else {}
    figures.update(test_rc=rc, wall_s=round(time.monotonic() - start_s, 1))
    return figures


def fine_approach_section(generated: int = 0, like_navigation: tuple[int, int, int] | None = None) -> dict:
    """Fine-approach accuracy against ground truth, time and retries, default world (+ generated).

    Generated worlds are seeds 1..`generated` (development seeds), or with `like_navigation`
    (first seed, thin, course-like) the worlds bench_navigation.py drives with `--generated
    generated --thin thin --first-seed first --course-like course_like` (issue 37: fine approach
    on the same worlds as the localiser's figures)."""
    runs: dict[str, dict] = {"default": fine_approach_run("default")}
    kinds = {"default": "default"}
    with tempfile.TemporaryDirectory() as folder:
        if like_navigation is None:
            worlds = []
            for seed in range(1, generated + 1):
                path = Path(folder) / f"generated_{seed}.yaml"
                path.write_text(yaml.safe_dump(generate_world_data(seed)))
                worlds.append((str(path), "generated (development seed)"))
        else:
            from bench_navigation import navigation_worlds

            first, thin, course_like = like_navigation
            worlds = navigation_worlds(Path(folder), generated, thin, first, course_like)
        for path, kind in worlds:
            runs[Path(path).stem] = fine_approach_run(path)
            kinds[Path(path).stem] = kind
    results = {
        "machine": {"host": platform.node(), "cpus": os.cpu_count(), "load_1min": os.getloadavg()[0]},
        "setup": "sim.launch camera 320x240, real_time_factor 0, noise on; navigation, cylinder detector, "
        "robustifiers, movement; targets: toss-a-coin point of every well, pick-up point of every ring",
        "arguments": " ".join(sys.argv[1:]),
        "kinds": kinds,
        "worlds": runs,
    }
    FINE_RESULTS.parent.mkdir(parents=True, exist_ok=True)
    FINE_RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    print_fine_table(runs)
    print(f"wrote {FINE_RESULTS.relative_to(ROOT)}")
    return results


def print_fine_table(runs: dict) -> None:
    print(
        f"{'world':<13} {'target':<18} {'err cm':>7} {'err deg':>7} {'fine s':>7} {'retries':>7} {'arm':>4}  reason"
    )
    for world, figures in runs.items():
        for t in figures.get("targets", []):
            err = f"{100 * t['error_m']:.1f}" if "error_m" in t else "-"
            deg = f"{t['error_deg']:.1f}" if "error_deg" in t else "-"
            reason = "" if t.get("fine_ok") else t.get("fine_reason") or t.get("reason", "")
            print(
                f"{world:<13} {t['kind'] + ' ' + t['colour']:<18} {err:>7} {deg:>7} "
                f"{t.get('fine_sim_s', '-'):>7} {t['retries']:>7} {'yes' if t.get('event') else 'no':>4}  {reason}"
            )
        summary = figures.get("fine_approach", {})
        print(
            f"{world:<13} summary {summary}, cancel stop {figures.get('cancel_stop_sim_s')} s, rc {figures['test_rc']}"
        )


DETECTION_RESULTS = ROOT / "bench" / "results" / "movement_detection.json"
DETECTION_SEEDS = range(5000, 5020)
"""Generated worlds no test, benchmark or fix has used."""


def best_face_view_deg(grid: OccupancyGrid, goals, face, config: ExplorationConfig) -> float | None:
    """The smallest angle off the face's normal from a goal detect_min_range-detect_max_range away
    with a clear line of sight to it (the last 0.1 m, its own wall, unchecked); None if no goal."""
    best = None
    for goal in goals:
        dx, dy = goal.x - face.x, goal.y - face.y
        distance = math.hypot(dx, dy)
        if not config.detect_min_range <= distance <= config.detect_max_range:
            continue
        steps = np.linspace(0.0, 1.0 - 0.1 / distance, max(2, int(distance / (0.5 * grid.resolution))))
        if not grid.is_free(goal.x - steps * dx, goal.y - steps * dy).all():
            continue
        off = abs(wrap(math.atan2(dy, dx) - face.yaw))
        best = off if best is None else min(best, off)
    return None if best is None else math.degrees(best)


def detection_world(seed: int, folder: Path) -> dict:
    """One world's figures with and without the goals for detection."""
    from movement.exploration import look_arcs, wall_detection_coverage

    path = folder / f"gen_{seed}.yaml"
    from erazem_world.generator import write_world

    data = generate_world_data(seed, path, features="draw")
    write_world(data, path)  # with the photographs it hangs beside it
    world = load_world(path)
    grid = world_occupancy(world)
    start = (world.robot.x, world.robot.y)
    config = load_config(ExplorationConfig, yaml.safe_load(EXPLORATION_CONFIG.read_text()))
    figures: dict = {"features": data.get("features", [])}
    for label, used in (("without", replace(config, max_wall_goals=0)), ("with", config)):
        started = time.perf_counter()
        plan = plan_exploration(grid, start, used)
        views = {p.id: best_face_view_deg(grid, plan.goals, p, config) for p in world.people}
        figures[label] = {
            "goals": len(plan.goals),
            "added_for_detection": len(plan.wall_added),
            "tour_m": round(plan.tour_length, 2),
            "plan_s": round(time.perf_counter() - started, 2),
            "wall_detected": round(wall_detection_coverage(grid, plan.goals, start, config), 3),
            "best_face_view_deg": {k: None if v is None else round(v, 1) for k, v in views.items()},
            "turn_needed_full_turns": round(
                sum(turn for _, turn in look_arcs(grid, plan.goals, start, config)) / (2.0 * math.pi), 2
            ),
        }
    return figures


DETECTION_PICTURE = ROOT / "docs" / "exploration_detection.png"


def draw_detection_picture(seed: int, path: Path) -> None:
    """One generated world's plan without and with the goals for detection: goals, the wall fronts
    some goal's full turn detects (green) or none does (red), and the faces."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from erazem_world.generator import write_world
    from movement.coverage import reachable_free_cells, wall_fronts
    from movement.exploration import detectable_from, wall_detection_coverage

    with tempfile.TemporaryDirectory() as folder:
        world_path = Path(folder) / f"gen_{seed}.yaml"
        write_world(generate_world_data(seed, world_path, features="draw"), world_path)
        world = load_world(world_path)
    grid = world_occupancy(world)
    start = (world.robot.x, world.robot.y)
    config = load_config(ExplorationConfig, yaml.safe_load(EXPLORATION_CONFIG.read_text()))
    fronts = wall_fronts(grid, reachable_free_cells(grid, start))
    x0, y0 = grid.origin_x, grid.origin_y
    extent = (x0, x0 + grid.width * grid.resolution, y0, y0 + grid.height * grid.resolution)
    figure, axes = plt.subplots(2, 1, figsize=(11, 9))
    for ax, (label, used) in zip(axes, (("without", replace(config, max_wall_goals=0)), ("with", config))):
        plan = plan_exploration(grid, start, used)
        detected = np.zeros(grid.data.shape, dtype=bool)
        for goal in plan.goals:
            detected |= detectable_from(grid, goal.x, goal.y, fronts, config)
        image = np.ones(grid.data.shape + (3,))
        image[~grid.free_mask] = 0.75
        image[grid.occupied_mask] = 0.0
        image[fronts & detected] = (0.2, 0.7, 0.2)
        image[fronts & ~detected] = (0.9, 0.1, 0.1)
        ax.imshow(image, origin="lower", extent=extent, interpolation="nearest")
        added = {(round(x, 6), round(y, 6)) for x, y in plan.wall_added}
        for goal in plan.goals:
            colour = "tab:orange" if (round(goal.x, 6), round(goal.y, 6)) in added else "tab:blue"
            ax.plot(goal.x, goal.y, "o", color=colour, ms=6, mec="k")
        for person in world.people:
            view = best_face_view_deg(grid, plan.goals, person, config)
            text = "no view" if view is None else f"{view:.0f}°"
            ax.plot(person.x, person.y, "s", color="tab:purple", ms=6)
            ax.annotate(
                f"{person.id} {text}",
                (person.x, person.y),
                xytext=(4, 4),
                textcoords="offset points",
                fontsize=7,
            )
        coverage_now = wall_detection_coverage(grid, plan.goals, start, config)
        ax.set_title(
            f"gen_{seed} {label} goals for detection: {len(plan.goals)} goals,"
            f" {100 * coverage_now:.0f} % of the wall detected (green; red: from no goal)"
        )
        ax.set_aspect("equal")
    axes[1].plot([], [], "o", color="tab:blue", mec="k", label="goal from the map's shape and floor coverage")
    axes[1].plot([], [], "o", color="tab:orange", mec="k", label="goal added for detection")
    axes[1].plot([], [], "s", color="tab:purple", label="face: best view from a goal, degrees off its normal")
    axes[1].legend(loc="lower left", fontsize=7, framealpha=0.9)
    figure.tight_layout()
    figure.savefig(path, dpi=100)
    plt.close(figure)


def detection_section(seeds: range = DETECTION_SEEDS) -> dict:
    limit = load_config(
        ExplorationConfig, yaml.safe_load(EXPLORATION_CONFIG.read_text())
    ).detect_max_incidence_deg
    worlds = {}
    with tempfile.TemporaryDirectory() as folder:
        for n, seed in enumerate(seeds, 1):
            worlds[f"gen_{seed}"] = figures = detection_world(seed, Path(folder))
            line = []
            for label in ("without", "with"):
                f = figures[label]
                views = [v for v in f["best_face_view_deg"].values()]
                worst = "none" if None in views else f"{max(views):.0f}"
                line.append(
                    f"{label}: {f['goals']} goals, {f['tour_m']:.1f} m, walls {100 * f['wall_detected']:.0f} %,"
                    f" worst face view {worst} deg"
                )
            print(f"[detection] {n}/{len(seeds)} gen_{seed}: " + "; ".join(line), flush=True)
    results = {
        "machine": {"host": platform.node(), "cpus": os.cpu_count()},
        "seeds": [seeds.start, seeds.stop - 1],
        "detect_max_incidence_deg": limit,
        "worlds": worlds,
    }
    DETECTION_RESULTS.write_text(json.dumps(results, indent=1) + "\n")
    gained = max(
        worlds,
        key=lambda name: (
            len(worlds[name]["with"]["best_face_view_deg"])
            and sum((v is None or v > limit) for v in worlds[name]["without"]["best_face_view_deg"].values())
        ),
    )
    draw_detection_picture(int(gained[4:]), DETECTION_PICTURE)
    print(f"[detection] wrote {DETECTION_RESULTS} and {DETECTION_PICTURE} ({gained})")
    return results


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--section",
        choices=("all", "exploration", "fine_approach", "detection"),
        default="all",
        help="which part of the benchmark to run",
    )
    parser.add_argument(
        "--generated", type=int, default=0, help="fine_approach: also this many generated worlds (seeds 1..N)"
    )
    parser.add_argument(
        "--first-seed",
        type=int,
        help="fine_approach: instead of seeds 1..N, the worlds bench_navigation.py drives from this seed"
        " (with --thin and --course-like as it takes them)",
    )
    parser.add_argument("--thin", type=int, default=0, help="with --first-seed: how many with walls <= 7 cm")
    parser.add_argument("--course-like", type=int, default=0, help="with --first-seed: course-like worlds")
    parser.add_argument("--seeds", help="detection: generated seeds A-B (default 5000-5019)")
    args = parser.parse_args()
    if args.section in ("all", "detection"):
        first, _, last = (args.seeds or "5000-5019").partition("-")
        detection_section(range(int(first), int(last or first) + 1))
    if args.section in ("all", "exploration"):
        exploration_section()
    if args.section in ("all", "fine_approach"):
        like = None if args.first_seed is None else (args.first_seed, args.thin, args.course_like)
        fine_approach_section(args.generated, like)
    return 0


if __name__ == "__main__":
    sys.exit(main())
