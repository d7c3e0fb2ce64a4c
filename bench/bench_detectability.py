#!/usr/bin/env python3
"""Detectability: from how far and how obliquely each detector finds its object, on the real detectors.

The robot is put, in the simulator (depth noise on), at a grid of ranges (from the robot's centre
to the object) and angles off the object's normal (a face's wall, a ring's hole; a well is round,
so bearings all around it), facing the object; one frame is rendered and run through the node's
own library code with the node's own config: the face pipeline with the world's recogniser, the
ring detector with the colour classifier, the well detector (PCL RANSAC). A view counts when the
base has room there and nothing of the static map (nor another well) is between the camera and
the object. Reported per kind, range and angle: the share of views that detect the object (within
MATCH_M), of those the share named right (face: the person; ring, well: the colour), and for faces
the Haar box's edge in pixels. From those, the envelope (the ranges that detect at least
ENVELOPE_RATE of views head-on, and the widest angle at which all of them still do) and the
frames the robustifier needs to trust an object there (its `threshold` detections at that rate).

This is the measured model behind exploration.yaml's detect_min_range / detect_max_range /
detect_max_incidence_deg (docs/movement.md). Worlds: the default one and generated seeds from
FIRST_SEED (drawn for this bench: no mission, test or tuning uses them), procedural faces.
Writes bench/results/detectability.json.

    python3 bench/bench_detectability.py                 # default + 2 generated worlds, 640 x 480
    python3 bench/bench_detectability.py --generated 0 --camera 320x240
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import tempfile
import time
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "catkin_ws" / "src"
sys.path.insert(0, str(ROOT / "bench"))
RESULTS = ROOT / "bench" / "results" / "detectability.json"
RANGES_M = (0.6, 0.9, 1.2, 1.6, 2.0, 2.5, 3.0)
ANGLES_DEG = (0, 20, 35, 50, 65)
WELL_BEARINGS = 8
MATCH_M = 0.3  # a detection this close to the true object is that object's
ENVELOPE_RATE = 0.5  # a (range, angle) cell is inside the envelope when this share of its views detect
FIRST_SEED = 7001
ROBOT_RADIUS_M = 0.18
SIGHT_STEP_M = 0.02
SIGHT_END_M = 0.12  # the last stretch before the object may touch its own wall


@dataclass(frozen=True)
class Target:
    """One object to look at: what it is, where, its normal (None: round) and what names it."""

    kind: str  # face | ring | well
    name: str  # person id or colour
    x: float
    y: float
    z: float
    normal: float | None
    radius: float = 0.0


def targets_of(world, grid) -> list[Target]:
    """Every face, ring and well of `world`; a ring's normal points to the free side of its wall."""
    from pybullet_bridge.scene import ring_yaw

    out = [Target("face", p.id, p.x, p.y, p.z, p.yaw) for p in world.people]
    for ring in world.rings:
        axis = ring_yaw(world, ring.x, ring.y)
        free = [
            a
            for a in (axis, axis + math.pi)
            if grid.is_free(ring.x + 0.5 * math.cos(a), ring.y + 0.5 * math.sin(a))
        ]
        out.append(Target("ring", ring.colour, ring.x, ring.y, ring.z, free[0] if free else axis))
    out += [Target("well", c.colour, c.x, c.y, c.height / 2.0, None, c.radius) for c in world.cylinders]
    return out


def view_is_clear(grid, world, target: Target, x: float, y: float, camera_xy) -> bool:
    """The base has room at (x, y), the camera is in front of the object's wall, and the line from
    the camera to the object crosses only free cells (the object's own wall excepted) and no other well."""
    if not bool(grid.has_room(x, y, ROBOT_RADIUS_M)):
        return False
    start, end = np.asarray(camera_xy, float), np.array([target.x, target.y])
    if (
        target.normal is not None
        and np.dot(start - end, [math.cos(target.normal), math.sin(target.normal)]) <= 0
    ):
        return False  # behind the wall it hangs on
    length = float(np.linalg.norm(end - start))
    stop = length - max(SIGHT_END_M, target.radius + 0.03)
    samples = np.arange(0.0, max(stop, 0.0), SIGHT_STEP_M)
    points = start[None, :] + (end - start)[None, :] / length * samples[:, None]
    if len(points) and not bool(np.all(grid.is_free(points[:, 0], points[:, 1]))):
        return False
    for well in world.cylinders:
        centre = np.array([well.x, well.y])
        if np.linalg.norm(centre - end) < 1e-6:
            continue
        t = np.clip(np.dot(centre - start, end - start) / length**2, 0.0, 1.0)
        if np.linalg.norm(start + t * (end - start) - centre) < well.radius + 0.03:
            return False
    return True


class Detectors:
    """The three detectors' library code with their nodes' configs, on one rendered frame."""

    def __init__(self, world, grid):
        from cylinder_detector.detector import CylinderParams
        from erazem_colour.classifier import ColourClassifier
        from erazem_ros.params import load_config
        from face_detector.node_config import FaceDetectorConfig, recognition
        from ring_detector.detector import RingParams

        face_yaml = yaml.safe_load((SRC / "face_detector/config/face_detector.yaml").read_text())
        config = load_config(FaceDetectorConfig, {**face_yaml, "world": str(world.path), "recogniser": "cnn"})
        self.faces = recognition(config, world).pipeline
        ring_yaml = yaml.safe_load((SRC / "ring_detector/config/ring_detector.yaml").read_text())
        well_yaml = yaml.safe_load((SRC / "cylinder_detector/config/cylinder_detector.yaml").read_text())
        bridge = yaml.safe_load((SRC / "pybullet_bridge/config/bridge.yaml").read_text())
        self.ring_params = RingParams.from_dict(ring_yaml["detector"])
        self.well_params = CylinderParams.from_dict(well_yaml["detector"])
        self.cloud_stride = int(bridge["cloud_stride"])
        self.colours = ColourClassifier.load()
        self.grid = grid

    def found(self, target: Target, frame, camera, optical) -> tuple[bool, bool, int | None]:
        """(detected, named right, face box edge px) for `target` in this frame."""
        position = np.array([target.x, target.y, target.z])
        if target.kind == "face":
            result = self.faces.process(frame.rgb, frame.depth, camera, optical, self.grid)
            near = [f for f in result.faces if np.linalg.norm(f.position - position) <= MATCH_M]
            if not near:
                return False, False, None
            return True, any(f.label == target.name for f in near), max(f.box.w for f in near)
        if target.kind == "ring":
            from ring_detector.detector import detect_rings

            rings = detect_rings(frame.rgb, frame.depth, camera, optical, self.ring_params)
            near = [r for r in rings if np.linalg.norm(r.position_map - position) <= MATCH_M]
            named = any(self.colours.predict_one(r.mean_rgb) == target.name for r in near)
            return bool(near), named, None
        from bench_false_wells import cloud_in_map

        from cylinder_detector.detector import detect_cylinders

        points, rgb = cloud_in_map(frame, camera, self.cloud_stride, optical)
        wells = detect_cylinders(points, rgb, optical[:3, 3], self.well_params, self.grid)
        near = [w for w in wells if math.hypot(w.centre[0] - target.x, w.centre[1] - target.y) <= MATCH_M]
        named = any(self.colours.predict_one(w.mean_rgb) == target.name for w in near)
        return bool(near), named, None


def views_of(target: Target) -> list[tuple[float, float]]:
    """(range, angle off the normal in deg) of every view of `target`; a well's 'angle' is its bearing."""
    if target.normal is None:
        bearings = [360.0 * k / WELL_BEARINGS for k in range(WELL_BEARINGS)]
        return [(r, b) for r in RANGES_M for b in bearings]
    return [(r, s * a) for r in RANGES_M for a in ANGLES_DEG for s in ((1, -1) if a else (1,))]


def measure_world(world, sim_config, camera_size, counts, progress) -> None:
    """Render every clear view of every object of `world`; add to `counts[(kind, range, |angle|)]`."""
    from colour_samples import optical_pose

    from erazem_geometry.camera import PinholeCamera
    from erazem_world.maps import world_occupancy
    from pybullet_bridge.simulator import Simulator

    grid = world_occupancy(world)
    sim = Simulator(world, sim_config, noise=True, seed=7)
    kinect = sim_config.kinect
    camera = PinholeCamera.from_fov(camera_size[0], camera_size[1], math.radians(kinect.horizontal_fov_deg))
    detectors = Detectors(world, grid)
    forward = float(sim_config.frames.camera_xyz[0])
    try:
        for target in targets_of(world, grid):
            for distance, angle in views_of(target):
                a = math.radians(angle) + (target.normal if target.normal is not None else 0.0)
                x, y = target.x + distance * math.cos(a), target.y + distance * math.sin(a)
                yaw = math.atan2(target.y - y, target.x - x)
                camera_xy = (x + forward * math.cos(yaw), y + forward * math.sin(yaw))
                if not view_is_clear(grid, world, target, x, y, camera_xy):
                    continue
                optical = optical_pose(sim_config, x, y, yaw)
                frame = sim.kinect.render(optical)
                detected, named, box = detectors.found(target, frame, camera, optical)
                key = (target.kind, distance, 0.0 if target.normal is None else abs(angle))
                cell = counts[key]
                cell["views"] += 1
                cell["detected"] += detected
                cell["named"] += named
                if box is not None:
                    cell["boxes"].append(box)
                progress()
    finally:
        sim.close()


def table(counts, threshold: int) -> dict:
    """Per kind: one row per (range, angle) and the envelope."""
    out: dict = {}
    for kind in ("face", "ring", "well"):
        rows = []
        for (k, distance, angle), c in sorted(counts.items()):
            if k != kind or not c["views"]:
                continue
            rate = c["detected"] / c["views"]
            rows.append(
                {
                    "range_m": distance,
                    "angle_deg": angle,
                    "views": c["views"],
                    "detected": round(rate, 3),
                    "named_right": round(c["named"] / c["detected"], 3) if c["detected"] else None,
                    "face_box_px": int(np.median(c["boxes"])) if c["boxes"] else None,
                    "frames_to_trust": round(threshold / rate, 1) if rate else None,
                }
            )
        out[kind] = {"rows": rows, "envelope": envelope(rows)}
    return out


def envelope(rows: list[dict]) -> dict:
    """The ranges that detect head-on, and the widest angle at which every one of them still does:
    a band of range and angle in which a planner may count a view as a detection."""
    inside = {(r["range_m"], r["angle_deg"]) for r in rows if r["detected"] >= ENVELOPE_RATE}
    ranges = sorted(d for d, a in inside if a == 0.0)
    if not ranges:
        return {"min_range_m": None, "max_range_m": None, "max_angle_deg": None}
    band = [d for d in sorted({r["range_m"] for r in rows}) if ranges[0] <= d <= ranges[-1]]
    angles = sorted({r["angle_deg"] for r in rows})
    widest = 0.0
    for angle in angles:
        if not all((d, angle) in inside for d in band):
            break
        widest = angle
    return {"min_range_m": ranges[0], "max_range_m": ranges[-1], "max_angle_deg": widest}


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--generated", type=int, default=2, help=f"generated worlds from seed {FIRST_SEED}")
    parser.add_argument("--camera", default="640x480", help="Kinect size WxH")
    parser.add_argument("--out", type=Path, default=RESULTS, help=f"results JSON (default {RESULTS})")
    args = parser.parse_args()
    from erazem_world.generator import generate_world_data, write_world
    from erazem_world.loader import load_world
    from pybullet_bridge.simulator import SimConfig

    width, height = (int(v) for v in args.camera.lower().split("x"))
    bridge = yaml.safe_load((SRC / "pybullet_bridge/config/bridge.yaml").read_text())["sim"]
    bridge.setdefault("kinect", {}).update(width=width, height=height)
    sim_config = SimConfig.from_dict(bridge)
    robustifier = yaml.safe_load((SRC / "robustifier/config/robustifier_faces.yaml").read_text())
    threshold = int(robustifier["threshold"])
    counts: dict = defaultdict(lambda: {"views": 0, "detected": 0, "named": 0, "boxes": []})
    started, done = time.monotonic(), [0]

    def progress() -> None:
        done[0] += 1
        if done[0] % 100 == 0:
            print(f"[detectability] {done[0]} views, {time.monotonic() - started:.0f} s", flush=True)

    names = ["default"]
    with tempfile.TemporaryDirectory() as folder:
        for seed in range(FIRST_SEED, FIRST_SEED + args.generated):
            path = Path(folder) / f"gen_{seed}.yaml"
            write_world(generate_world_data(seed, path, features=()), path)
            names.append(str(path))
        for name in names:
            world = load_world(name)
            print(
                f"[detectability] {world.name}: {len(world.people)} faces, {len(world.rings)} rings, "
                f"{len(world.cylinders)} wells",
                flush=True,
            )
            measure_world(world, sim_config, (width, height), counts, progress)
    results = {
        "machine": {"host": platform.node(), "cpus": 2},
        "camera": f"{width}x{height}",
        "worlds": ["default"] + [f"gen_{s}" for s in range(FIRST_SEED, FIRST_SEED + args.generated)],
        "robustifier_threshold": threshold,
        "envelope_rate": ENVELOPE_RATE,
        "views": done[0],
        "wall_s": round(time.monotonic() - started, 1),
        "kinds": table(counts, threshold),
    }
    for kind, part in results["kinds"].items():
        print(
            f"\n{kind}: range m, angle deg (well: all bearings), views, detected, named right, box px, frames to trust"
        )
        for r in part["rows"]:
            print(
                f"  {r['range_m']:4.1f} {r['angle_deg']:5.0f} {r['views']:5d} {r['detected']:6.2f} "
                f"{r['named_right'] if r['named_right'] is not None else '-':>6} "
                f"{r['face_box_px'] if r['face_box_px'] is not None else '-':>4} "
                f"{r['frames_to_trust'] if r['frames_to_trust'] is not None else '-':>5}"
            )
        print(f"  envelope (>= {ENVELOPE_RATE:.0%} of views): {part['envelope']}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=1) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
