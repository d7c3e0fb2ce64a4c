#!/usr/bin/env python3
"""False rings and faces at wall ends: the ring and face detectors at every wall end, cube and ring.

No ROS here. The simulator renders the Kinect (noise on, true camera pose) from 12 bearings
x 3 distances (0.9, 1.4, 2.0 m) around every end of every wall, every cube and every ring,
wherever the robot has room and a free line of sight, facing the spot. Each frame goes to
the ring detector twice: as shipped, and (the baseline) without the test that the ring's
pixels around its dominant depth go round the hollow (`ring_depth_extent_m` infinite: any
nearer pixel counts, as the annulus test alone has it). That test is what
keeps a wall's top corner, cutting across the lower half of a farther ring's hollow, from
being a white ring at the wall's end (gen_1035 of the mission sweep). A detection more than
0.3 m from every true ring is false; a ring view counts as detected when one lies within
0.3 m of the ring. The face detector (Haar, depth, wall anchoring as the node runs them; no
recognition) looks at the same frames: a face more than 0.5 m from every true person is false,
counted as shipped and without its height band (a red ring over a wall was a face centred
0.59 m up, gen_1039), and so are the true ones it finds. Prints per world the views, false
rings and rings detected for both, false and true faces, and writes
bench/results/false_rings.json.

    python3 bench/bench_false_rings.py                 # generated seeds 401-405 (never tuned on)
    python3 bench/bench_false_rings.py --world PATH    # one world file (the development case)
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

from bench_false_wells import CUBE_MAX_SIDE_M, MATCH_M, viewpoints  # noqa: E402 - bench/ is on the path only now
from colour_samples import optical_pose  # noqa: E402

from erazem_geometry.camera import PinholeCamera  # noqa: E402
from erazem_world.generator import generate_world_data  # noqa: E402
from erazem_world.loader import load_world  # noqa: E402
from erazem_world.maps import world_occupancy  # noqa: E402
from face_detector.detection import HaarFaceDetector  # noqa: E402
from face_detector.node_config import DEFAULT_CONFIG_PATH as FACE_CONFIG  # noqa: E402
from face_detector.node_config import FaceDetectorConfig  # noqa: E402
from face_detector.pipeline import FacePipeline  # noqa: E402
from pybullet_bridge.simulator import SimConfig, Simulator  # noqa: E402
from ring_detector.detector import RingParams, detect_rings  # noqa: E402

SRC = ROOT / "catkin_ws" / "src"
RESULTS = ROOT / "bench" / "results" / "false_rings.json"
SEEDS = (401, 402, 403, 404, 405)
CONFIGS = ("shipped", "without_tube_coverage")
FACE_MATCH_M = 0.5  # the sweep's false-object distance (bench/sweep_mission.FALSE_OBJECT_M)


def face_pipelines() -> dict[str, FacePipeline]:
    """The node's face pipeline as shipped, and without its height band."""
    values = yaml.safe_load(FACE_CONFIG.read_text())
    config = FaceDetectorConfig(world="default", **values)
    detector = HaarFaceDetector(config.haar())
    shipped = config.pipeline()
    unbanded = dataclasses.replace(shipped, min_height_m=-math.inf, max_height_m=math.inf)
    return {
        "shipped": FacePipeline(detector, shipped),
        "without_height_band": FacePipeline(detector, unbanded),
    }


def farther_than(points: np.ndarray, xy, limit_m: float) -> bool:
    """Whether `xy` lies more than `limit_m` from every one of `points` (N x 2; none: True)."""
    return points.size == 0 or float(np.min(np.hypot(*(points - np.asarray(xy)[:2]).T))) > limit_m


def spots(world) -> list[tuple[str, tuple[float, float]]]:
    """(kind, xy) of every wall end, cube and ring: where a detector is looked at."""
    found: list[tuple[str, tuple[float, float]]] = []
    for wall in world.walls:
        if wall.length <= CUBE_MAX_SIDE_M and wall.thickness >= 0.2:
            found.append(("cube", (wall.x, wall.y)))
            continue
        half = 0.5 * wall.length
        for sign in (-1.0, 1.0):
            end = (wall.x + sign * half * math.cos(wall.yaw), wall.y + sign * half * math.sin(wall.yaw))
            found.append(("wall_end", end))
    found += [("ring", (ring.x, ring.y)) for ring in world.rings]
    return found


def bench_world(
    world, params: dict[str, RingParams], faces: dict[str, FacePipeline], sim_config: SimConfig, seed: int
) -> dict:
    """Views, false rings (and where) and detected true rings, per detector configuration; false faces."""
    grid = world_occupancy(world)
    kinect = sim_config.kinect
    camera = PinholeCamera.from_fov(kinect.width, kinect.height, math.radians(kinect.horizontal_fov_deg))
    rings = np.array([(r.x, r.y) for r in world.rings]).reshape(-1, 2)
    row = {"world": world.name, "views": 0, "ring_views": 0}
    row.update({f"{c}_{k}": 0 for c in CONFIGS for k in ("false", "detected")})
    row.update({f"{c}_false_at": [] for c in CONFIGS})
    people = np.array([(p.x, p.y) for p in world.people]).reshape(-1, 2)
    row.update({f"faces_{c}_{k}": 0 for c in faces for k in ("false", "true")})
    row.update({f"faces_{c}_false_at": [] for c in faces})
    sim = Simulator(world, sim_config, noise=True, seed=seed)
    try:
        for kind, target in spots(world):
            for x, y, yaw in viewpoints(grid, target):
                pose = optical_pose(sim_config, x, y, yaw)
                frame = sim.kinect.render(pose)
                row["views"] += 1
                row["ring_views"] += kind == "ring"
                for config in CONFIGS:
                    found = detect_rings(frame.rgb, frame.depth, camera, pose, params[config])
                    for ring in found:
                        if farther_than(rings, ring.position_map, MATCH_M):
                            row[f"{config}_false"] += 1
                            row[f"{config}_false_at"].append(
                                [round(float(v), 2) for v in ring.position_map[:2]]
                            )
                    if kind == "ring":
                        row[f"{config}_detected"] += any(
                            math.dist(ring.position_map[:2], target) <= MATCH_M for ring in found
                        )
                for config, pipeline in faces.items():
                    for face in pipeline.process(
                        frame.rgb, frame.depth, camera, pose, grid, classify=False
                    ).faces:
                        if farther_than(people, face.position, FACE_MATCH_M):
                            row[f"faces_{config}_false"] += 1
                            row[f"faces_{config}_false_at"].append(
                                [round(float(v), 2) for v in face.position]
                            )
                        else:
                            row[f"faces_{config}_true"] += 1
    finally:
        sim.close()
    return row


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--seeds", type=int, nargs="+", default=list(SEEDS), help="generated worlds")
    parser.add_argument("--world", type=Path, help="one world file instead of generated seeds")
    parser.add_argument("--out", type=Path, default=RESULTS)
    args = parser.parse_args()
    bridge = yaml.safe_load((SRC / "pybullet_bridge" / "config" / "bridge.yaml").read_text())
    config = yaml.safe_load((SRC / "ring_detector" / "config" / "ring_detector.yaml").read_text())
    shipped = RingParams.from_dict(config["detector"])
    params = {
        "shipped": shipped,
        "without_tube_coverage": dataclasses.replace(shipped, ring_depth_extent_m=math.inf),
    }
    sim_config = SimConfig.from_dict(bridge["sim"])
    faces = face_pipelines()
    print(
        f"{'world':<10}{'views':>6}{'ring views':>11}   false rings / rings detected: shipped, without the tube test"
    )
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        sources = [str(args.world)] if args.world else []
        for seed in [] if args.world else args.seeds:
            path = Path(folder) / f"gen_{seed}.yaml"
            path.write_text(yaml.safe_dump(generate_world_data(seed, path), sort_keys=False))
            sources.append(str(path))
        for index, source in enumerate(sources):
            start = time.monotonic()
            row = bench_world(load_world(source), params, faces, sim_config, seed=index + 1)
            row["wall_s"] = round(time.monotonic() - start, 1)
            rows.append(row)
            print(
                f"{row['world']:<10}{row['views']:>6}{row['ring_views']:>11}   "
                f"{row['shipped_false']:>3} / {row['shipped_detected']:<4}"
                f"{row['without_tube_coverage_false']:>5} / {row['without_tube_coverage_detected']:<4}"
                f"  false / true faces {row['faces_shipped_false']} / {row['faces_shipped_true']},"
                f" {row['faces_without_height_band_false']} / {row['faces_without_height_band_true']}"
                f"  {row['wall_s']} s  false at {row['shipped_false_at']} / {row['without_tube_coverage_false_at']};"
                f" faces {row['faces_shipped_false_at']} / {row['faces_without_height_band_false_at']}",
                flush=True,
            )
    total = {key: sum(r[key] for r in rows) for key in rows[0] if isinstance(rows[0][key], int)}
    for config in CONFIGS:
        total[f"{config}_detection_rate"] = round(
            total[f"{config}_detected"] / max(total["ring_views"], 1), 4
        )
    print(
        f"all: {total['views']} views; false rings {total['shipped_false']} shipped, "
        f"{total['without_tube_coverage_false']} without the tube test; rings detected in "
        f"{total['shipped_detection_rate']:.3f} / {total['without_tube_coverage_detection_rate']:.3f} "
        f"of {total['ring_views']} ring views; false faces {total['faces_shipped_false']} shipped,"
        f" {total['faces_without_height_band_false']} without the height band; true faces"
        f" {total['faces_shipped_true']} / {total['faces_without_height_band_true']}"
    )
    result = {
        "command": " ".join(["python3", "bench/bench_false_rings.py", *sys.argv[1:]]),
        "worlds": rows,
        "total": total,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
