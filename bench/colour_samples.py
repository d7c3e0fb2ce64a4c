"""Render colour samples in the simulator and retrain the colour classifier (`make models-colours`).

Builds generated worlds with the simulator's own scene and Kinect code,
lights each one differently (ambient level, lamps, the renderer's light
direction), looks at every ring and well from random distances and angles,
and takes the mean colour of the object's pixels. The pixels are picked from
the noise-free depth against the object's known geometry: this is an offline
tool on the simulator's side, so it may know where things are (the robot's
detectors only load the model it writes). Samples of the training seeds go
into the model; those of the held-out seeds are kept for bench_colours.py.
Settings: catkin_ws/src/erazem_colour/config/colour.yaml.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import replace
from functools import partial
from pathlib import Path

import numpy as np
import yaml

from erazem_colour.classifier import DEFAULT_CONFIG_PATH, DEFAULT_MODEL_PATH
from erazem_colour.samples import (
    SAMPLES_PATH,
    SampleSet,
    cylinder_mask,
    load_config,
    load_samples,
    ring_mask,
    save_samples,
    train_classifier,
)
from erazem_geometry.camera import PinholeCamera
from erazem_geometry.transforms import matrix_from_pose2d, transform_points
from erazem_world.generator import generate_world_data
from erazem_world.loader import parse_world
from erazem_world.maps import world_occupancy
from pybullet_bridge.kinect import Kinect, Lamp
from pybullet_bridge.scene import ring_yaw
from pybullet_bridge.simulator import SimConfig, Simulator, static_frames

REPO_ROOT = Path(__file__).resolve().parents[1]
BRIDGE_CONFIG_PATH = REPO_ROOT / "catkin_ws" / "src" / "pybullet_bridge" / "config" / "bridge.yaml"


def load_sim_config() -> SimConfig:
    """The simulator's configuration, as the bridge loads it."""
    with open(BRIDGE_CONFIG_PATH, encoding="utf-8") as handle:
        return SimConfig.from_dict(yaml.safe_load(handle)["sim"])


def random_lighting(rng: np.random.Generator, base, settings: dict):
    """A Lighting like the simulator's, with a random ambient level, lamps and (unit) light direction."""
    lamps = tuple(
        Lamp(
            x=float(rng.uniform(*settings["lamp_x_m"])),
            y=float(rng.uniform(*settings["lamp_y_m"])),
            gain=float(rng.uniform(*settings["lamp_gain"])),
            radius_m=float(rng.uniform(*settings["lamp_radius_m"])),
        )
        for _ in range(int(settings["lamps"]))
    )
    azimuth = rng.uniform(0.0, 2.0 * math.pi)
    elevation = rng.uniform(*np.radians(settings["light_elevation_deg"]))
    light = (
        math.cos(elevation) * math.cos(azimuth),
        math.cos(elevation) * math.sin(azimuth),
        math.sin(elevation),
    )
    return replace(
        base, ambient_gain=float(rng.uniform(*settings["ambient_gain"])), lamps=lamps, light_direction=light
    )


def optical_pose(sim_config, x: float, y: float, yaw: float) -> np.ndarray:
    """map -> camera_depth_optical_frame of a robot standing at (x, y, yaw), from the bridge's static frames."""
    frames = {child: matrix for _, child, matrix in static_frames(sim_config)}
    chain = ("base_link", "camera_link", "camera_depth_frame", "camera_depth_optical_frame")
    pose = matrix_from_pose2d(x, y, yaw)
    for child in chain:
        pose = pose @ frames[child]
    return pose


def _views(rng, grid, target_xy, facing: float | None, settings: dict, distance_range) -> list[tuple]:
    """Robot poses (x, y, yaw, distance) with room, a free line of sight and the target in view."""
    views = []
    for _ in range(int(settings["view_attempts"])):
        if len(views) >= int(settings["views_per_object"]):
            break
        distance = rng.uniform(*distance_range)
        if facing is None:
            bearing = rng.uniform(0.0, 2.0 * math.pi)
        else:
            bearing = facing + math.radians(rng.uniform(-1.0, 1.0) * settings["max_view_angle_deg"])
        x = target_xy[0] + distance * math.cos(bearing)
        y = target_xy[1] + distance * math.sin(bearing)
        front = (target_xy[0] + 0.2 * math.cos(bearing), target_xy[1] + 0.2 * math.sin(bearing))
        if not grid.has_room(x, y, settings["robot_radius_m"]) or not grid.segment_is_free(x, y, *front):
            continue
        yaw = math.atan2(target_xy[1] - y, target_xy[0] - x) + math.radians(
            rng.uniform(-1, 1) * settings["yaw_jitter_deg"]
        )
        views.append((x, y, yaw, distance))
    return views


def generate_samples(seeds, config: dict, log=print) -> SampleSet:
    """Render every ring and well of the generated worlds `seeds` and collect mean colours."""
    settings = config["generation"]
    sim_config = load_sim_config()
    appearance = sim_config.appearance
    rgb, labels, kinds, distances, seed_of = [], [], [], [], []
    for seed in seeds:
        start = time.perf_counter()
        world = parse_world(generate_world_data(int(seed)), Path(f"gen_{seed}.yaml"))
        grid = world_occupancy(world)
        rng = np.random.default_rng(int(settings["seed"]) * 1000 + int(seed))
        sim = Simulator(world, sim_config, noise=True, seed=int(seed))
        camera = PinholeCamera.from_fov(
            sim_config.kinect.width,
            sim_config.kinect.height,
            math.radians(sim_config.kinect.horizontal_fov_deg),
        )
        targets = []
        for ring in world.rings:
            hole = ring_yaw(world, ring.x, ring.y)
            normal = (
                hole
                if grid.is_free(ring.x + 0.4 * math.cos(hole), ring.y + 0.4 * math.sin(hole))
                else hole + math.pi
            )
            axis = np.array([math.cos(hole), math.sin(hole), 0.0])
            mask = partial(
                ring_mask,
                centre=(ring.x, ring.y, ring.z),
                axis=axis,
                major=appearance.ring_major_radius_m,
                tube=appearance.ring_tube_radius_m,
                tolerance=settings["mask_tolerance_m"],
            )
            targets.append(("ring", ring.colour, (ring.x, ring.y), normal, settings["ring_distance_m"], mask))
        for cylinder in world.cylinders:
            mask = partial(cylinder_mask, cylinder=cylinder, tolerance=settings["mask_tolerance_m"])
            targets.append(
                (
                    "cylinder",
                    cylinder.colour,
                    (cylinder.x, cylinder.y),
                    None,
                    settings["cylinder_distance_m"],
                    mask,
                )
            )
        try:
            for kind, colour, xy, facing, distance_range, mask_of in targets:
                for x, y, yaw, distance in _views(rng, grid, xy, facing, settings, distance_range):
                    lighting = random_lighting(rng, sim_config.lighting, settings["lighting"])
                    kinect = Kinect(
                        sim.client,
                        sim.kinect.config,
                        lighting,
                        floor_rgba=appearance.floor_rgba,
                        noise=True,
                        seed=int(rng.integers(1 << 30)),
                    )
                    pose = optical_pose(sim_config, x, y, yaw)
                    frame = kinect.render(pose)
                    points, pixels = camera.depth_image_to_points(frame.raw_depth)
                    on_object = mask_of(transform_points(pose, points))
                    if np.count_nonzero(on_object) < settings["min_pixels"]:
                        continue
                    chosen = pixels[on_object]
                    rgb.append(frame.rgb[chosen[:, 0], chosen[:, 1]].astype(float).mean(axis=0))
                    labels.append(colour)
                    kinds.append(kind)
                    distances.append(distance)
                    seed_of.append(int(seed))
        finally:
            sim.close()
        log(
            f"world seed {seed}: {sum(1 for s in seed_of if s == seed)} samples in {time.perf_counter() - start:.1f} s"
        )
    return SampleSet(
        np.array(rgb).reshape(-1, 3),
        np.array(labels),
        np.array(kinds),
        np.array(distances),
        np.array(seed_of),
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", default=str(DEFAULT_CONFIG_PATH), help="colour.yaml to use")
    parser.add_argument("--model", default=str(DEFAULT_MODEL_PATH), help="where to write the model")
    parser.add_argument("--samples", default=str(SAMPLES_PATH), help="where to write the samples")
    parser.add_argument(
        "--reuse-samples", action="store_true", help="retrain on the saved samples, no rendering"
    )
    args = parser.parse_args(argv)
    config = load_config(args.config)
    if args.reuse_samples:
        train, heldout = load_samples(Path(args.samples))
    else:
        train = generate_samples(config["generation"]["train_world_seeds"], config)
        heldout = generate_samples(config["generation"]["heldout_world_seeds"], config)
        save_samples(train, heldout, Path(args.samples))
    classifier = train_classifier(train, config)
    classifier.save(args.model)
    accuracy = (
        float(np.mean(np.array(classifier.predict(heldout.rgb)) == heldout.labels))
        if len(heldout.rgb)
        else 0.0
    )
    counts = {label: int(np.sum(train.labels == label)) for label in sorted(set(train.labels))}
    print(
        f"trained {classifier.method} (k={classifier.k}) in {classifier.space} on {len(train.rgb)} samples {counts}"
    )
    print(f"held-out accuracy {accuracy:.3f} on {len(heldout.rgb)} samples; model written to {args.model}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
