#!/usr/bin/env python3
"""Localiser study: where the centimetres go, per world, by replaying recorded drives.

Each recording is a live drive of bench_navigation.py (`--record FILE`): the scans with the
odometry at their stamps, the ground truth there, the start pose and the world file. Every
recording is replayed through the localiser's own code (bench_navigation.replay, the
parameters of config/localiser.yaml, `--set name=value` to change some) on the world's map
made at each `--resolution` (0.05 m is the map the robot is given; 0.01 m stands in for
the true walls, so what error is left there is not the map's). Beside that, per drive:
- odometry alone: the error of dead reckoning from the true start (what the scans correct);
- the scan against the true walls at the true pose: mean |distance| of the beam endpoints to
  the nearest 1 cm-map surface, and the time shift of the truth that makes it least (a depth
  image older than its stamp shows up as a shift).
Writes bench/results/localiser_study.json (or --out) and prints a table.

`--record-traits DIR` first makes the recordings: the default world and one world per trait
(TRAITS: the generator's course-like features one at a time, all three together, and plain
thin walls), each the first seed from TRAIT_FIRST_SEED up whose walls are at most 7 cm, driven
through 12 random goals by bench_navigation.py. Those seeds are for finding causes; the
acceptance figures come from bench_navigation.py --generated on seeds nobody tuned on.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import pickle
import platform
import sys
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from bench_navigation import CONFIG, replay  # noqa: E402

from erazem_world import load_world  # noqa: E402
from erazem_world.maps import world_occupancy  # noqa: E402
from navigation.likelihood_field import LaserModelConfig, LikelihoodField, Scan  # noqa: E402
from navigation.localiser import compose, inverse  # noqa: E402

RESULTS = ROOT / "bench" / "results" / "localiser_study.json"
TRAITS = {
    "thin": (),
    "diagonal_walls": ("diagonal_walls",),
    "wall_stubs": ("wall_stubs",),
    "blocks_on_walls": ("blocks_on_walls",),
    "l_shaped": ("l_shaped",),
    "long_narrow": ("long_narrow",),
    "course": ("diagonal_walls", "wall_stubs", "blocks_on_walls"),
}
TRAIT_FIRST_SEED = 2001
THIN_WALL_M = 0.07
TRUE_WALLS_RESOLUTION_M = 0.01


def parse_setting(text: str) -> tuple[str, object]:
    """`name=value` with the value read as YAML (numbers, booleans)."""
    name, sep, value = text.partition("=")
    if not sep or not name:
        raise argparse.ArgumentTypeError(f"--set wants name=value, not {text!r}")
    return name.strip(), yaml.safe_load(value)


def odometry_error(recording: dict) -> dict:
    """Dead reckoning from the true start: odometry composed onto it, against the truth."""
    scans, truth = recording["scans"], recording["truth"]
    first_odom = tuple(scans[0][0])
    offset = compose(tuple(recording["start"]), inverse(first_odom))
    errors = []
    for (odom, *_), true in zip(scans, truth, strict=True):
        x, y, _ = compose(offset, tuple(odom))
        errors.append(math.hypot(x - true[0], y - true[1]))
    return summary(np.array(errors))


def scan_residuals(recording: dict, field: LikelihoodField, shifts_s: tuple[float, ...]) -> dict:
    """Mean |distance| of beam endpoints to the true walls with the robot at the truth, for the
    truth taken `shift` seconds before each scan's stamp; the best shift and the residual at 0."""
    scans, truth = recording["scans"], np.asarray(recording["truth"])
    laser = recording["laser_pose"]
    if "stamps" not in recording:  # recorded before stamps were kept: no shift can be tried
        shifts_s = (0.0,)
    stamps = np.asarray(recording.get("stamps", np.zeros(len(scans))))
    yaw = np.unwrap(truth[:, 2])
    result = {}
    for shift in shifts_s:
        at = stamps - shift
        pose = (
            np.column_stack(
                [
                    np.interp(at, stamps, truth[:, 0]),
                    np.interp(at, stamps, truth[:, 1]),
                    np.interp(at, stamps, yaw),
                ]
            )
            if shift
            else truth
        )
        residuals = []
        for (_, ranges, angle_min, increment, range_min, range_max), true in zip(scans, pose, strict=True):
            r, a = Scan(ranges, angle_min, increment, range_min, range_max).valid_beams(60)
            if len(r) == 0:
                continue
            ex, ey = field.endpoints(true[None, :], laser, r, a)
            d = field.distance_at(ex, ey)[0]
            residuals.extend(d[d < 0.2])  # beams on walls, not on wells and people
        result[shift] = float(np.mean(residuals)) if residuals else float("nan")
    best = min(result, key=result.get)
    return {"residual_at_stamp_m": result[0.0], "best_shift_s": best, "residual_at_best_m": result[best]}


def summary(errors: np.ndarray) -> dict:
    """Mean, 95th percentile and max of position errors (m)."""
    return {
        "mean_m": float(errors.mean()),
        "p95_m": float(np.percentile(errors, 95)),
        "max_m": float(errors.max()),
    }


def study(path: Path, params: dict, resolutions: list[float]) -> dict:
    """Every figure of one recorded drive."""
    recording = pickle.loads(path.read_bytes())
    world = load_world(recording["world"])
    structural = [w.thickness for w in world.walls if w.length != w.thickness]
    row = {
        "recording": path.name,
        "world": world.name,
        "walls_cm": [round(min(structural) * 100, 1), round(max(structural) * 100, 1)],
        "features": sorted(getattr(world, "features", ()) or ()),
        "scans": len(recording["scans"]),
        "odometry": odometry_error(recording),
    }
    true_walls = world_occupancy(world, TRUE_WALLS_RESOLUTION_M)
    field = LikelihoodField(true_walls, LaserModelConfig())
    row["scan"] = scan_residuals(recording, field, (0.0, 0.033, 0.067, 0.1, -0.033))
    row["replays"] = {}
    for resolution in resolutions:
        grid = true_walls if resolution == TRUE_WALLS_RESOLUTION_M else world_occupancy(world, resolution)
        r = replay(recording, params, grid)
        row["replays"][f"{resolution:g}"] = {
            "mean_m": r["loc_error_mean_m"],
            "p95_m": r["loc_error_p95_m"],
            "max_m": r["loc_error_max_m"],
            "update_mean_ms": r["update_mean_ms"],
        }
    return row


def record_traits(folder: Path, goals: int = 12) -> list[Path]:
    """Drive the default world and one thin-walled world per trait (see the module docstring);
    the recordings' paths."""
    import subprocess

    from erazem_world.generator import generate_world_data, write_world

    folder.mkdir(parents=True, exist_ok=True)
    worlds, seed = {"default": "default"}, TRAIT_FIRST_SEED
    for trait, features in TRAITS.items():
        while True:
            path = folder / f"{trait}.yaml"
            data = generate_world_data(seed, path, features or None)
            seed += 1
            if data["walls"][0]["thickness"] <= THIN_WALL_M:  # the outer walls are the thickest
                break
        data["name"] = trait
        write_world(data, path)
        worlds[trait] = str(path)
    recordings = []
    for n, (name, world) in enumerate(worlds.items(), 1):
        print(f"[{n}/{len(worlds)}] recording a {goals}-goal drive on {name}", flush=True)
        recording = folder / f"rec_{name}.pkl"
        command = [sys.executable, str(ROOT / "bench" / "bench_navigation.py"), "--world", world]
        command += [
            "--goals",
            str(goals),
            "--out",
            str(folder / f"drive_{name}.json"),
            "--record",
            str(recording),
        ]
        subprocess.run(command, check=False)
        if recording.exists():
            recordings.append(recording)
        else:
            print(f"  {name}: the drive left no recording (see its output above)", flush=True)
    return recordings


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("recordings", nargs="*", type=Path, help="pickles of bench_navigation.py --record")
    parser.add_argument("--record-traits", type=Path, default=None, help="first record the trait worlds here")
    parser.add_argument("--resolution", type=float, nargs="+", default=[0.05, 0.025, TRUE_WALLS_RESOLUTION_M])
    parser.add_argument("--set", type=parse_setting, action="append", default=[], help="localiser name=value")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args()
    if args.record_traits is not None:
        args.recordings += record_traits(args.record_traits)
    if not args.recordings:
        parser.error("give recordings, or --record-traits DIR to make them")
    params = yaml.safe_load((CONFIG / "localiser.yaml").read_text())
    params.update(dict(args.set))
    rows = []
    for n, path in enumerate(args.recordings, 1):
        print(f"[{n}/{len(args.recordings)}] {path.name}", flush=True)
        rows.append(study(path, params, args.resolution))
    heads = "".join(f"{f'map {r:g} m':>17s}" for r in args.resolution)
    print(f"\n{'world':16s} {'walls cm':>9s} {'odometry':>9s} {'scan mm':>8s} {'shift ms':>8s}{heads}")
    print(
        f"{'':16s} {'':9s} {'mean cm':>9s} {'':8s} {'':8s}" + f"{'mean/p95 cm':>17s}" * len(args.resolution)
    )
    for row in rows:
        cells = "".join(
            f"{v['mean_m'] * 100:11.1f} /{v['p95_m'] * 100:4.1f}" for v in row["replays"].values()
        )
        print(
            f"{row['world'][:16]:16s} {row['walls_cm'][0]:4.1f}-{row['walls_cm'][1]:<4.1f}"
            f"{row['odometry']['mean_m'] * 100:9.1f} {row['scan']['residual_at_stamp_m'] * 1000:8.1f}"
            f" {row['scan']['best_shift_s'] * 1000:8.0f}{cells}"
        )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    machine = f"{platform.node()} ({os.cpu_count()} cores)"
    args.out.write_text(
        json.dumps({"machine": machine, "settings": dict(args.set), "worlds": rows}, indent=2) + "\n"
    )
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
