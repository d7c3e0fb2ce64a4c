#!/usr/bin/env python3
"""Search-order benchmark, on paper: how soon a tour looks at each face, ring and well.

For fresh generated worlds with their hard-case features drawn (seeds 5200-5249 unless
given; the order was developed on 5100-5109, and no test or fix used these), the exploration
plan of exploration.yaml is made twice, with the same goals: in the shortest tour's order
(`tour_for: length`) and in the order that finds soonest (`tour_for: finding`,
movement.search_order). A tour is timed as the search order's model times it: driving the
path lengths at search_drive_mps, then each goal's look-around at search_look_rps and
search_stop_s. A face or ring is looked at when the goal that owns its wall front
(exploration.front_owners: the goal that detects it nearest its normal, the one whose
look-around turns to it) is done; a well when the nearest goal that sees its place from
well_detect_min_range-well_detect_max_range is. Objects no goal looks at this way are counted
apart (the robot may still see them while driving). Per world and order: the tour's time, the
mean time until each kind is looked at, the planning time. Writes bench/results/search.json
and docs/search_order.png (one world's two tours).

    python3 bench/bench_search.py                 # seeds 5200-5249
    python3 bench/bench_search.py --seeds 5100-5109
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
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

from erazem_ros.params import load_config
from erazem_world import load_world
from erazem_world.generator import generate_world_data, write_world
from erazem_world.maps import world_occupancy
from movement.coverage import visible_cells
from movement.exploration import ExplorationConfig, front_owners, plan_exploration, search_look_s
from movement.search_order import done_times

ROOT = Path(__file__).resolve().parents[1]
EXPLORATION_CONFIG = ROOT / "catkin_ws" / "src" / "movement" / "config" / "exploration.yaml"
RESULTS = ROOT / "bench" / "results" / "search.json"
PICTURE = ROOT / "docs" / "search_order.png"
DEFAULT_SEEDS = "5200-5249"
ORDERS = ("length", "finding")


def goal_done_s(plan, config: ExplorationConfig) -> np.ndarray:
    """Seconds into the tour at which each of the plan's goals (in visiting order) is done."""
    look = np.concatenate([[0.0], search_look_s([g.turn for g in plan.goals], config)])
    return done_times(list(range(1, len(plan.goals) + 1)), plan.path_lengths, look, config.search_drive_mps)


def looked_at_s(
    grid, plan, start, world, config: ExplorationConfig, done: np.ndarray
) -> dict[str, list[float | None]]:
    """Seconds into the tour at which each face, ring and well is looked at (None: never), the
    goals being done at `done` (goal_done_s)."""
    points = [(g.x, g.y) for g in plan.goals]
    fronts = front_owners(grid, points, start, config)

    def on_wall(x: float, y: float) -> float | None:
        nearest = int(np.argmin(np.hypot(fronts.xs - x, fronts.ys - y)))
        owner = int(fronts.owner[nearest])
        return None if owner < 0 else float(done[owner])

    views: dict[int, np.ndarray] = {}

    def on_floor(x: float, y: float) -> float | None:
        best = None
        row, col = grid.world_to_cell(x, y)
        for k, (gx, gy) in enumerate(points):
            distance = math.hypot(gx - x, gy - y)
            if not config.well_detect_min_range <= distance <= config.well_detect_max_range:
                continue
            if k not in views:
                views[k] = visible_cells(grid, gx, gy, config.well_detect_max_range)
            if views[k][row, col]:
                best = float(done[k]) if best is None else min(best, float(done[k]))
        return best

    return {
        "faces": [on_wall(p.x, p.y) for p in world.people],
        "rings": [on_wall(r.x, r.y) for r in world.rings],
        "wells": [on_floor(c.x, c.y) for c in world.cylinders],
    }


def world_figures(seed: int, folder: Path, config: ExplorationConfig) -> dict:
    path = folder / f"gen_{seed}.yaml"
    data = generate_world_data(seed, path, features="draw")
    write_world(data, path)
    world = load_world(path)
    grid = world_occupancy(world)
    start = (world.robot.x, world.robot.y)
    figures: dict = {"features": data.get("features", [])}
    for label in ORDERS:
        used = replace(config, tour_for=label)
        started = time.perf_counter()
        plan = plan_exploration(grid, start, used)
        plan_s = time.perf_counter() - started
        tour = goal_done_s(plan, used)
        looked = looked_at_s(grid, plan, start, world, used, tour)
        figures[label] = {
            "goals": len(plan.goals),
            "tour_s": round(float(tour[-1]), 1) if len(tour) else 0.0,
            "plan_s": round(plan_s, 2),
            "looked_at_s": {
                kind: [None if t is None else round(t, 1) for t in times] for kind, times in looked.items()
            },
            "_plan": plan,
        }
    return figures


def mean_or_none(values: list) -> float | None:
    values = [v for v in values if v is not None]
    return float(np.mean(values)) if values else None


def summary(worlds: dict) -> dict:
    """Over all worlds, per order and kind: the mean time to be looked at and the share never looked at;
    per kind the median over worlds of the ratio finding / length of the world's mean."""
    out: dict = {}
    for label in ORDERS:
        per = {}
        for kind in ("faces", "rings", "wells"):
            times = [t for w in worlds.values() for t in w[label]["looked_at_s"][kind]]
            per[kind] = {
                "mean_s": None if mean_or_none(times) is None else round(mean_or_none(times), 1),
                "never": sum(t is None for t in times),
                "objects": len(times),
            }
        per["tour_s_median"] = float(np.median([w[label]["tour_s"] for w in worlds.values()]))
        per["plan_s_max"] = max(w[label]["plan_s"] for w in worlds.values())
        out[label] = per
    ratios = {}
    for kind in ("faces", "rings", "wells"):
        r = []
        for w in worlds.values():
            a, b = (mean_or_none(w[label]["looked_at_s"][kind]) for label in ORDERS)
            if a and b is not None:
                r.append(b / a)
        ratios[kind] = round(float(np.median(r)), 3) if r else None
    r = [w["finding"]["tour_s"] / w["length"]["tour_s"] for w in worlds.values() if w["length"]["tour_s"]]
    ratios["tour"] = round(float(np.median(r)), 3)
    out["median_ratio_finding_to_length"] = ratios
    return out


def draw(seed: int, figures: dict, path: Path, folder: Path) -> None:
    """The world's two tours side by side, goals numbered in visiting order, faces marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    world = load_world(folder / f"gen_{seed}.yaml")
    grid = world_occupancy(world)
    extent = (
        grid.origin_x,
        grid.origin_x + grid.width * grid.resolution,
        grid.origin_y,
        grid.origin_y + grid.height * grid.resolution,
    )
    figure, axes = plt.subplots(1, 2, figsize=(13, 6))
    for ax, label in zip(axes, ORDERS):
        plan = figures[label]["_plan"]
        ax.imshow(grid.free_mask, origin="lower", cmap="gray", extent=extent)
        xs = [world.robot.x] + [g.x for g in plan.goals]
        ys = [world.robot.y] + [g.y for g in plan.goals]
        ax.plot(xs, ys, "-", color="tab:blue", lw=1.0)
        ax.plot(world.robot.x, world.robot.y, "*", color="tab:green", ms=14, label="start")
        for k, goal in enumerate(plan.goals, 1):
            ax.annotate(
                str(k),
                (goal.x, goal.y),
                fontsize=8,
                ha="center",
                va="center",
                bbox={"boxstyle": "circle,pad=0.2", "fc": "w", "ec": "tab:blue"},
            )
        ax.plot(
            [p.x for p in world.people], [p.y for p in world.people], "s", color="tab:purple", label="face"
        )
        ax.plot(
            [c.x for c in world.cylinders],
            [c.y for c in world.cylinders],
            "o",
            color="tab:orange",
            label="well",
        )
        faces = mean_or_none(figures[label]["looked_at_s"]["faces"])
        ax.set_title(
            f"gen_{seed}, tour_for: {label}\ntour {figures[label]['tour_s']:.0f} s; faces looked at after"
            f" {faces:.0f} s on average",
            fontsize=10,
        )
        ax.set_aspect("equal")
    axes[0].legend(loc="lower left", fontsize=8)
    figure.suptitle(
        "goals numbered in visiting order; straight lines join them, the robot drives the planner's paths"
    )
    figure.tight_layout(rect=(0, 0, 1, 0.95))
    figure.savefig(path, dpi=90)
    plt.close(figure)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument(
        "--seeds", default=DEFAULT_SEEDS, help=f"generated seeds A-B (default {DEFAULT_SEEDS})"
    )
    parser.add_argument("--out", type=Path, default=RESULTS, help="results JSON")
    parser.add_argument("--picture", type=Path, default=PICTURE, help="picture of one world's two tours")
    args = parser.parse_args()
    first, _, last = args.seeds.partition("-")
    seeds = range(int(first), int(last or first) + 1)
    config = load_config(ExplorationConfig, yaml.safe_load(EXPLORATION_CONFIG.read_text()))
    worlds = {}
    with tempfile.TemporaryDirectory() as folder:
        for n, seed in enumerate(seeds, 1):
            figures = world_figures(seed, Path(folder), config)
            worlds[f"gen_{seed}"] = figures
            line = "; ".join(
                f"{label}: tour {figures[label]['tour_s']:.0f} s, faces at "
                f"{mean_or_none(figures[label]['looked_at_s']['faces']) or float('nan'):.0f} s"
                for label in ORDERS
            )
            print(f"[search] {n}/{len(seeds)} gen_{seed}: {line}", flush=True)
        best = max(
            worlds,
            key=lambda name: (
                (mean_or_none(worlds[name]["length"]["looked_at_s"]["faces"]) or 0.0)
                - (mean_or_none(worlds[name]["finding"]["looked_at_s"]["faces"]) or 0.0)
            ),
        )
        draw(int(best[4:]), worlds[best], args.picture, Path(folder))
    for figures in worlds.values():
        for label in ORDERS:
            figures[label].pop("_plan")
    results = {
        "machine": {"host": platform.node(), "cpus": os.cpu_count()},
        "seeds": [seeds.start, seeds.stop - 1],
        "model": {
            "drive_mps": config.search_drive_mps,
            "look_rps": config.search_look_rps,
            "stop_s": config.search_stop_s,
            "floor_weight": config.search_floor_weight,
        },
        "summary": summary(worlds),
        "picture_world": best,
        "worlds": worlds,
    }
    args.out.write_text(json.dumps(results, indent=1) + "\n")
    s = results["summary"]
    for label in ORDERS:
        kinds = ", ".join(
            f"{k} {s[label][k]['mean_s']:.0f} s ({s[label][k]['never']} of {s[label][k]['objects']} never)"
            for k in ("faces", "rings", "wells")
        )
        print(f"[search] {label}: tour median {s[label]['tour_s_median']:.0f} s; looked at after {kinds}")
    print(f"[search] median ratio finding / length: {s['median_ratio_finding_to_length']}")
    print(f"[search] wrote {args.out} and {args.picture} ({best})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
