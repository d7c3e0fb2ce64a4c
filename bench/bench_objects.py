"""Ring and cylinder detectors on the default world: speed, detection rate, errors, false detections.

No ROS here: the simulator (pybullet_bridge.Simulator, noise on) renders the
Kinect along a loop through every room of the default world (camera along
the way, and a full turn in 30 deg steps at each station: walls, corners,
cubes and wells all pass through the view), and the detectors' algorithms
run on every frame with the true camera pose (localisation is not measured
here). Per frame: ring detector CPU time (640 x 480 RGB-D), cylinder
detector CPU time (the bridge's cloud: every second pixel; process time, so
that other load on the machine does not count), each true object in view
(inside the image, 0.5-3 m, free sight line in the map, rings at most 60 deg
off their hole axis) counted as seen and, if a detection lies within 0.3 m,
detected. Detections matching no object are
false; they are also fed through the robustifier's clustering (its shipped
config) to count false objects after robustification. Prints tables and
writes bench/results/objects.json.
"""

from __future__ import annotations

import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import yaml
from colour_samples import optical_pose

from cylinder_detector.detector import CylinderParams, approach_point, crop, detect_cylinders
from erazem_colour.classifier import ColourClassifier
from erazem_geometry.camera import PinholeCamera
from erazem_geometry.transforms import transform_points
from erazem_world.loader import load_world
from erazem_world.maps import world_occupancy
from pybullet_bridge.kinect import cloud_array
from pybullet_bridge.scene import ring_yaw
from pybullet_bridge.simulator import SimConfig, Simulator
from ring_detector.approach import ring_approach
from ring_detector.detector import RingParams, detect_rings
from robustifier.clustering import ClusterParams, Detection, ObjectClusterer

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "catkin_ws" / "src"
RESULTS = ROOT / "bench" / "results" / "objects.json"
MATCH_M = 0.3
MAX_OFF_AXIS_DEG = 60.0  # a ring seen more obliquely shows (almost) no hollow: not counted as seen
STEP_M = 0.1  # route sampling; the real robot at 0.3 m/s and 10 Hz takes 0.03 m per frame
TURN_STEP_DEG = 30.0
DISTANCE_BINS = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
# A loop through the four rooms of the default world (free legs, clear of the wells).
ROUTE = [
    (0.8, -0.4),
    (1.6, -1.4),
    (2.1, -0.8),
    (1.0, 0.8),
    (-0.2, 1.0),
    (-0.9, 1.2),
    (-1.0, 0.8),
    (-1.7, 0.6),
    (-1.7, -0.4),
    (-0.9, -0.7),
    (-0.2, -1.1),
    (0.8, -0.4),
]


def load_yaml(path: Path) -> dict:
    return yaml.safe_load(path.read_text())


def route_poses() -> list[tuple[float, float, float]]:
    """Robot poses along the route (heading along each leg) and a full turn at every station."""
    poses = []
    for (x0, y0), (x1, y1) in zip(ROUTE, ROUTE[1:]):
        heading = math.atan2(y1 - y0, x1 - x0)
        for k in range(int(round(360.0 / TURN_STEP_DEG))):
            poses.append((x0, y0, heading + math.radians(k * TURN_STEP_DEG)))
        steps = max(1, int(math.hypot(x1 - x0, y1 - y0) / STEP_M))
        for t in np.linspace(0.0, 1.0, steps, endpoint=False)[1:]:
            poses.append((x0 + t * (x1 - x0), y0 + t * (y1 - y0), heading))
    return poses


def in_view(camera: PinholeCamera, pose: np.ndarray, point: np.ndarray, margin_px: float) -> bool:
    local = transform_points(np.linalg.inv(pose), point)[0]
    if local[2] <= 0.0:
        return False
    u, v = camera.project(local)
    return margin_px <= u[0] <= camera.width - margin_px and margin_px <= v[0] <= camera.height - margin_px


def visible_objects(world, grid, camera, pose, ring_radius: float) -> list[tuple[str, int, float]]:
    """(kind, index, distance) of the objects wholly in view with a free sight line."""
    eye = pose[:3, 3]
    seen = []
    for index, ring in enumerate(world.rings):
        centre = np.array([ring.x, ring.y, ring.z])
        distance = float(np.linalg.norm(centre[:2] - eye[:2]))
        top, bottom = centre + [0, 0, ring_radius], centre - [0, 0, ring_radius]
        view = math.atan2(eye[1] - ring.y, eye[0] - ring.x)
        off_axis = abs(math.sin(view - ring_yaw(world, ring.x, ring.y)))  # sin of the angle off the hole axis
        front = centre[:2] + 0.25 * np.array([math.cos(view), math.sin(view)])
        if (
            0.5 <= distance <= 3.0
            and off_axis <= math.sin(math.radians(MAX_OFF_AXIS_DEG))
            and all(in_view(camera, pose, p, 10) for p in (top, bottom))
            and grid.segment_is_free(eye[0], eye[1], front[0], front[1])
        ):
            seen.append(("ring", index, distance))
    for index, well in enumerate(world.cylinders):
        base = np.array([well.x, well.y])
        distance = float(np.linalg.norm(base - eye[:2]))
        front = base + (eye[:2] - base) / max(distance, 1e-6) * (well.radius + 0.05)
        points = [np.array([well.x, well.y, z]) for z in (0.1, well.height)]
        others_clear = all(
            _segment_distance(eye[:2], base, np.array([o.x, o.y])) > o.radius
            for j, o in enumerate(world.cylinders)
            if j != index
        )
        if (
            0.5 <= distance <= 3.0
            and all(in_view(camera, pose, p, 10) for p in points)
            and grid.segment_is_free(eye[0], eye[1], front[0], front[1])
            and others_clear
        ):
            seen.append(("cylinder", index, distance))
    return seen


def _segment_distance(a: np.ndarray, b: np.ndarray, p: np.ndarray) -> float:
    t = float(np.clip(np.dot(p - a, b - a) / max(np.dot(b - a, b - a), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(a + t * (b - a) - p))


def cluster_params(path: Path) -> ClusterParams:
    c = load_yaml(path)
    return ClusterParams(
        min_distance=float(c["min_distance"]),
        threshold=int(c["threshold"]),
        inlier_distance=float(c["inlier_distance"]),
        merge_distance=float(c["merge_distance"]),
        max_side_angle=math.radians(float(c["max_side_angle_deg"])),
        approach_inlier_angle=math.radians(float(c["approach_inlier_angle_deg"])),
        max_members=int(c["max_members"]),
        ignored_labels=tuple(c["ignored_labels"]),
    )


def summary(values) -> dict:
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        return {"n": 0}
    return {
        "n": int(values.size),
        "mean": round(float(values.mean()), 4),
        "median": round(float(np.median(values)), 4),
        "p90": round(float(np.percentile(values, 90)), 4),
        "max": round(float(values.max()), 4),
    }


def main() -> int:
    bridge = load_yaml(SRC / "pybullet_bridge" / "config" / "bridge.yaml")
    sim_config = SimConfig.from_dict(bridge["sim"])
    ring_config = load_yaml(SRC / "ring_detector" / "config" / "ring_detector.yaml")
    cylinder_config = load_yaml(SRC / "cylinder_detector" / "config" / "cylinder_detector.yaml")
    ring_params = RingParams.from_dict(ring_config["detector"])
    cylinder_params = CylinderParams.from_dict(cylinder_config["detector"])
    classifier = ColourClassifier.load()
    world = load_world("default")
    grid = world_occupancy(world)
    sim = Simulator(world, sim_config, noise=True, seed=7)
    kinect = sim_config.kinect
    camera = PinholeCamera.from_fov(kinect.width, kinect.height, math.radians(kinect.horizontal_fov_deg))
    ring_radius = sim_config.appearance.ring_major_radius_m + sim_config.appearance.ring_tube_radius_m
    clusterers = {
        kind: ObjectClusterer(
            cluster_params(SRC / "robustifier" / "config" / f"robustifier_{kind}s.yaml"), kind
        )
        for kind in ("ring", "cylinder")
    }
    times = {"render": [], "ring": [], "cylinder": [], "ring_approach": [], "cylinder_approach": []}
    seen_by_bin = {k: np.zeros(len(DISTANCE_BINS) - 1, int) for k in ("ring", "cylinder")}
    hit_by_bin = {k: np.zeros(len(DISTANCE_BINS) - 1, int) for k in ("ring", "cylinder")}
    errors = {"ring": [], "cylinder": [], "cylinder_radius": []}
    colours = {"ring": [0, 0], "cylinder": [0, 0]}
    approach_ok = {"ring": [0, 0], "cylinder": [0, 0]}
    false = {"ring": [], "cylinder": []}
    poses = route_poses()
    warm_up = sim.kinect.render(optical_pose(sim_config, *poses[0]))
    detect_rings(
        warm_up.rgb, warm_up.depth, camera, optical_pose(sim_config, *poses[0]), ring_params
    )  # imports, caches
    try:
        for frame_index, (x, y, yaw) in enumerate(poses):
            pose = optical_pose(sim_config, x, y, yaw)
            start = time.process_time()
            frame = sim.kinect.render(pose)
            cloud = cloud_array(frame.depth, frame.rgb, camera, int(bridge["cloud_stride"]))
            times["render"].append(time.process_time() - start)
            start = time.process_time()
            rings = detect_rings(frame.rgb, frame.depth, camera, pose, ring_params)
            times["ring"].append(time.process_time() - start)
            xyz = np.stack([cloud["x"], cloud["y"], cloud["z"]], axis=1)
            packed = cloud["rgb"].view(np.uint32)
            rgb = np.stack([(packed >> 16) & 255, (packed >> 8) & 255, packed & 255], axis=1).astype(np.uint8)
            points = transform_points(pose, xyz)
            start = time.process_time()
            wells = detect_cylinders(points, rgb, pose[:3, 3], cylinder_params, grid)
            times["cylinder"].append(time.process_time() - start)
            found = {"ring": [], "cylinder": []}
            for ring in rings:
                start = time.process_time()
                approach = ring_approach(
                    grid,
                    tuple(ring.position_map[:2]),
                    tuple(pose[:2, 3]),
                    ring_config["approach_distance_m"],
                    ring_config["wall_search_radius_m"],
                    ring_config["max_blocked_m"],
                    ring_config["robot_radius_m"],
                    ring_config["max_ring_distance_m"],
                )
                times["ring_approach"].append(time.process_time() - start)
                if approach is not None:
                    found["ring"].append((ring.position_map, classifier.predict_one(ring.mean_rgb), approach))
            if wells:
                obstacles = crop(points, rgb, pose[:3, 3], cylinder_params)[0][:, :2]
            for well in wells:
                start = time.process_time()
                goal = approach_point(
                    grid,
                    tuple(well.centre[:2]),
                    pose[:2, 3],
                    cylinder_config["approach_distance_m"],
                    cylinder_config["approach_clearance_m"],
                    cylinder_config["max_push_m"],
                    obstacles,
                    cylinder_config["approach_min_obstacle_points"],
                    cylinder_config["approach_turn_step_deg"],
                    cylinder_config["approach_max_turn_deg"],
                )
                times["cylinder_approach"].append(time.process_time() - start)
                if goal is not None:
                    yaw_goal = math.atan2(well.centre[1] - goal[1], well.centre[0] - goal[0])
                    found["cylinder"].append(
                        (
                            well.centre,
                            classifier.predict_one(well.mean_rgb),
                            (goal[0], goal[1], yaw_goal),
                            well,
                        )
                    )
            for kind, index, distance in visible_objects(world, grid, camera, pose, ring_radius):
                b = np.searchsorted(DISTANCE_BINS, distance) - 1
                if 0 <= b < len(DISTANCE_BINS) - 1:
                    truth = world.rings[index] if kind == "ring" else world.cylinders[index]
                    seen_by_bin[kind][b] += 1
                    hit_by_bin[kind][b] += any(
                        math.hypot(f[0][0] - truth.x, f[0][1] - truth.y) < MATCH_M for f in found[kind]
                    )
            for kind, items in found.items():
                objects = world.rings if kind == "ring" else world.cylinders
                for item in items:
                    position, colour, approach = item[0], item[1], item[2]
                    distances = [math.hypot(position[0] - o.x, position[1] - o.y) for o in objects]
                    index = int(np.argmin(distances))
                    truth = objects[index]
                    clusterers[kind].add(
                        Detection(
                            tuple(float(v) for v in position),
                            tuple(float(v) for v in approach),
                            colour,
                            stamp=frame_index * 0.1,
                        )
                    )
                    if distances[index] >= MATCH_M:
                        false[kind].append([round(float(v), 2) for v in position])
                        continue
                    if kind == "ring":
                        errors["ring"].append(float(np.linalg.norm(position - [truth.x, truth.y, truth.z])))
                    else:
                        errors["cylinder"].append(distances[index])
                        errors["cylinder_radius"].append(abs(item[3].radius_m - truth.radius))
                    colours[kind][0] += colour == truth.colour
                    colours[kind][1] += 1
                    approach_ok[kind][0] += bool(grid.has_room(approach[0], approach[1], 0.18))
                    approach_ok[kind][1] += 1
    finally:
        sim.close()

    frames = len(poses)
    minutes_at_10hz = frames / 600.0
    result = {"frames": frames, "route_m": round(sum(math.dist(a, b) for a, b in zip(ROUTE, ROUTE[1:])), 2)}
    result["time_ms"] = {
        k: {s: v * 1000 if s != "n" else v for s, v in summary(t).items()} for k, t in times.items()
    }
    for kind in ("ring", "cylinder"):
        objects = world.rings if kind == "ring" else world.cylinders
        tps = clusterers[kind].true_positives
        false_objects = [
            o.position.round(2).tolist()
            for o in tps
            if min(math.hypot(o.position[0] - t.x, o.position[1] - t.y) for t in objects) >= MATCH_M
        ]
        found_objects = {
            int(np.argmin([math.hypot(o.position[0] - t.x, o.position[1] - t.y) for t in objects]))
            for o in tps
            if o.position.tolist() not in false_objects
        }
        rates = [None if s == 0 else round(h / s, 3) for h, s in zip(hit_by_bin[kind], seen_by_bin[kind])]
        result[kind] = {
            "detection_rate_by_distance": {
                f"{lo:.1f}-{hi:.1f} m": {"rate": r, "seen": int(s)}
                for lo, hi, r, s in zip(DISTANCE_BINS, DISTANCE_BINS[1:], rates, seen_by_bin[kind])
            },
            "position_error_m": summary(errors[kind]),
            "colour_accuracy": round(colours[kind][0] / max(colours[kind][1], 1), 4),
            "approach_with_room": round(approach_ok[kind][0] / max(approach_ok[kind][1], 1), 4),
            "false_detections": len(false[kind]),
            "false_per_minute_at_10hz": round(len(false[kind]) / minutes_at_10hz, 2),
            "false_positions": false[kind][:20],
            "robustified_objects": len(tps),
            "robustified_false_objects": false_objects,
            "objects_found_after_robustification": f"{len(found_objects)}/{len(objects)}",
        }
    result["cylinder"]["radius_error_m"] = summary(errors["cylinder_radius"])

    print(
        f"{frames} frames along a {result['route_m']} m loop with a full turn at each of {len(ROUTE) - 1} stations"
    )
    print(f"{'CPU time per frame (ms)':<26}{'median':>9}{'p90':>9}{'max':>9}")
    for key in ("render", "ring", "cylinder", "ring_approach", "cylinder_approach"):
        t = result["time_ms"][key]
        if t.get("n"):
            print(f"{key:<26}{t['median']:>9.1f}{t['p90']:>9.1f}{t['max']:>9.1f}")
    for kind in ("ring", "cylinder"):
        r = result[kind]
        print(f"\n{kind}s: detection rate by distance (seen frames)")
        for span, v in r["detection_rate_by_distance"].items():
            rate = "-" if v["rate"] is None else f"{v['rate']:.2f}"
            print(f"  {span:<10} {rate:>6}  ({v['seen']})")
        e = r["position_error_m"]
        if e.get("n"):
            print(
                f"  position error (m): median {e['median']:.3f}  p90 {e['p90']:.3f}  max {e['max']:.3f}  (n={e['n']})"
            )
        print(
            f"  colours right {r['colour_accuracy']:.3f}; approach points with room {r['approach_with_room']:.3f}"
        )
        print(
            f"  false detections {r['false_detections']} ({r['false_per_minute_at_10hz']:.2f} per minute at 10 Hz); "
            f"after robustification {len(r['robustified_false_objects'])} false objects, "
            f"{r['objects_found_after_robustification']} objects found"
        )
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(json.dumps(result, indent=2))
    print(f"\nwrote {RESULTS}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
