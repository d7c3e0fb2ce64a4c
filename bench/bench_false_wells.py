#!/usr/bin/env python3
"""False wells at cubes: the cylinder detector looking at every cube and every well of a world.

No ROS here. The simulator renders the Kinect (noise on) from 12 bearings x 3 distances
(0.9, 1.4, 2.0 m) around every cube and every well, wherever the robot has room and a
free line of sight, facing the object. The cloud goes to the cylinder detector with the
map pose the robot would believe: the true pose and four poses off by the localiser's
typical error (3-4 cm, 2-3 deg), because the map's wall margin hides a cube's faces only
while the pose is right. A detection more than 0.3 m from every true well is false.
Prints per world the views, false wells and true wells detected, for the shipped detector
and (the baseline) with its shape test off; writes bench/results/false_wells.json.

    python3 bench/bench_false_wells.py                  # generated seeds 301-305 (never tuned on)
    python3 bench/bench_false_wells.py --seeds 3        # the development world of the fix
    python3 bench/bench_false_wells.py --no-baseline    # skip the run without the shape test
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

from colour_samples import optical_pose  # noqa: E402 - bench/ is on the path only now

from cylinder_detector.detector import CylinderParams, detect_cylinders  # noqa: E402
from erazem_geometry.camera import PinholeCamera  # noqa: E402
from erazem_geometry.transforms import transform_points  # noqa: E402
from erazem_world.generator import generate_world_data  # noqa: E402
from erazem_world.loader import load_world  # noqa: E402
from erazem_world.maps import world_occupancy  # noqa: E402
from pybullet_bridge.kinect import cloud_array  # noqa: E402
from pybullet_bridge.simulator import SimConfig, Simulator  # noqa: E402

SRC = ROOT / "catkin_ws" / "src"
RESULTS = ROOT / "bench" / "results" / "false_wells.json"
SEEDS = (301, 302, 303, 304, 305)
BEARINGS_DEG = range(0, 360, 30)
DISTANCES_M = (0.9, 1.4, 2.0)
POSE_ERRORS = ((0.0, 0.0, 0.0), (0.04, 0.0, 2.0), (-0.04, 0.03, -2.0), (0.0, -0.04, 3.0), (0.03, 0.03, -3.0))
MATCH_M = 0.3
CUBE_MAX_SIDE_M = 0.45  # a wall piece no longer than this and at least 0.2 m thick is a cube
ROBOT_ROOM_M = 0.2


def cloud_in_map(frame, camera: PinholeCamera, stride: int, believed_pose: np.ndarray):
    """The bridge's point cloud of a frame, in the map frame of the pose the robot believes."""
    cloud = cloud_array(frame.depth, frame.rgb, camera, stride)
    xyz = np.stack([cloud["x"], cloud["y"], cloud["z"]], axis=1)
    packed = cloud["rgb"].view(np.uint32)
    rgb = np.stack([(packed >> 16) & 255, (packed >> 8) & 255, packed & 255], axis=1).astype(np.uint8)
    return transform_points(believed_pose, xyz), rgb


def viewpoints(grid, target_xy) -> list[tuple[float, float, float]]:
    """Robot poses facing `target_xy` from every bearing and distance with room and sight."""
    poses = []
    for bearing in BEARINGS_DEG:
        direction = np.array([math.cos(math.radians(bearing)), math.sin(math.radians(bearing))])
        near_side = np.asarray(target_xy) + 0.25 * direction
        for distance in DISTANCES_M:
            x, y = np.asarray(target_xy) + distance * direction
            if grid.has_room(x, y, ROBOT_ROOM_M) and grid.segment_is_free(x, y, *near_side):
                poses.append((float(x), float(y), math.atan2(target_xy[1] - y, target_xy[0] - x)))
    return poses


def bench_world(seed: int, params: CylinderParams, bridge: dict, folder: Path) -> dict:
    """Views, false wells and detected true wells around every cube and well of generated world `seed`."""
    path = folder / f"gen_{seed}.yaml"
    path.write_text(yaml.safe_dump(generate_world_data(seed, path), sort_keys=False))
    world = load_world(str(path))
    grid = world_occupancy(world)
    sim_config = SimConfig.from_dict(bridge["sim"])
    kinect = sim_config.kinect
    camera = PinholeCamera.from_fov(kinect.width, kinect.height, math.radians(kinect.horizontal_fov_deg))
    cubes = [(w.x, w.y) for w in world.walls if w.length <= CUBE_MAX_SIDE_M and w.thickness >= 0.2]
    wells = np.array([(c.x, c.y) for c in world.cylinders]).reshape(-1, 2)
    counts = {"cube_views": 0, "well_views": 0, "false_wells": 0, "wells_detected": 0}
    false_at: list[list[float]] = []
    sim = Simulator(world, sim_config, noise=True, seed=seed)
    try:
        for kind, targets in (("cube", cubes), ("well", [tuple(w) for w in wells])):
            for target in targets:
                for x, y, yaw in viewpoints(grid, target):
                    frame = sim.kinect.render(optical_pose(sim_config, x, y, yaw))
                    for dx, dy, dyaw_deg in POSE_ERRORS:
                        believed = optical_pose(sim_config, x + dx, y + dy, yaw + math.radians(dyaw_deg))
                        points, rgb = cloud_in_map(frame, camera, int(bridge["cloud_stride"]), believed)
                        found = detect_cylinders(points, rgb, believed[:3, 3], params, grid)
                        counts[f"{kind}_views"] += 1
                        off = [np.min(np.hypot(*(wells - f.centre[:2]).T)) for f in found]
                        false = [f for f, d in zip(found, off, strict=True) if d > MATCH_M]
                        counts["false_wells"] += len(false)
                        false_at += [[round(float(v), 2) for v in f.centre[:2]] for f in false]
                        if kind == "well":
                            counts["wells_detected"] += any(
                                math.dist(f.centre[:2], target) <= MATCH_M for f in found
                            )
    finally:
        sim.close()
    return {"world": f"gen_{seed}", "cubes": len(cubes), "wells": len(wells), **counts, "false_at": false_at}


def run(seeds: list[int], params: CylinderParams, bridge: dict, label: str) -> dict:
    """Every world of `seeds` with one detector configuration: rows, totals and a printed table."""
    print(
        f"{label}\n{'world':<9}{'cubes':>6}{'wells':>6}{'cube views':>11}{'false':>6}{'well views':>11}{'detected':>9}"
    )
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for seed in seeds:
            start = time.monotonic()
            row = bench_world(seed, params, bridge, Path(folder))
            row["wall_s"] = round(time.monotonic() - start, 1)
            rows.append(row)
            print(
                f"{row['world']:<9}{row['cubes']:>6}{row['wells']:>6}{row['cube_views']:>11}"
                f"{row['false_wells']:>6}{row['well_views']:>11}{row['wells_detected']:>9}"
                f"   {row['wall_s']} s  false at {row['false_at']}",
                flush=True,
            )
    keys = ("cube_views", "well_views", "false_wells", "wells_detected")
    total = {key: sum(r[key] for r in rows) for key in keys}
    total["well_detection_rate"] = round(total["wells_detected"] / max(total["well_views"], 1), 4)
    print(
        f"all: {total['false_wells']} false wells in {total['cube_views'] + total['well_views']} views; "
        f"true wells detected in {total['well_detection_rate']:.3f} of {total['well_views']} views\n"
    )
    return {"worlds": rows, "total": total}


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seeds", type=int, nargs="+", default=list(SEEDS), help="generated worlds")
    parser.add_argument(
        "--no-baseline", action="store_true", help="skip the run with the detector's shape test turned off"
    )
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args()
    bridge = yaml.safe_load((SRC / "pybullet_bridge" / "config" / "bridge.yaml").read_text())
    config = yaml.safe_load((SRC / "cylinder_detector" / "config" / "cylinder_detector.yaml").read_text())
    params = CylinderParams.from_dict(config["detector"])
    result = {
        "command": " ".join(["python3", "bench/bench_false_wells.py", *sys.argv[1:]]),
        "seeds": args.seeds,
        "pose_errors_m_deg": POSE_ERRORS,
        "shipped": run(args.seeds, params, bridge, "the shipped detector"),
    }
    if not args.no_baseline:
        without = dataclasses.replace(
            params, min_arc_deg=0.0, min_curvature_ratio=0.0, max_two_planes_ratio=0.0
        )
        result["without_shape_check"] = run(
            args.seeds, without, bridge, "without the arc/flat/two-plane test"
        )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
