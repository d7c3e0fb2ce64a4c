#!/usr/bin/env python3
"""Face benchmark, in the student team's tables: frames processed and faces
detected per frame size over a recorded drive; detection rate at 0/30/45/60
deg to the face; time per frame; single-detection localisation error; face
classification accuracy on held-out renders and a comparison of classifiers.

Frames are rendered offline by the simulator (pybullet_bridge.Simulator, depth
noise on) with the robot placed on a route through the default world's right
half, facing each face in turn, or on circles around each face at fixed
angles. "Processed" replays a recording at the Kinect's 10 Hz: a frame that
arrives while the previous one is still being processed is dropped.
Classifiers train on embeddings of augmented gallery pictures (cv2 camera
views, as the node's SVM does) and are tested on Haar crops of renders.
Writes bench/results/faces.json.

The recognition part (--part recognition) compares recognisers side by side on
held-out renders of both kinds of faces: the default world and 3 generated
worlds (procedural faces) and the photo world (photographs of real people):
per detection, per robustified face (the majority of a face's named
verdicts, as the robustifier votes), stranger rejection (each person left out
of the gallery in turn must come out `unknown`) and time per crop; then the
masked photographs and the hybrid node's frames processed at 10 Hz. Writes
bench/results/faces_recognition.json.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import sys
import time
from collections import Counter
from pathlib import Path

import cv2
import numpy as np
import yaml

ROOT = Path(__file__).resolve().parents[1]
WORLD = "default"
FRAME_SIZES = ((640, 480), (320, 240), (160, 120))
ANGLES_DEG = (0, 30, 45, 60)
ANGLE_DISTANCES_M = (1.0, 1.5, 2.0)
CAMERA_RATE_HZ = 10.0
MATCH_RADIUS_M = 0.5  # a detection this close to a true face is that face's
FRONTAL_DEG = 30.0
SEEN_RANGE_M = 2.5


def make_sim():
    from erazem_world.loader import load_world
    from pybullet_bridge.simulator import SimConfig, Simulator

    values = yaml.safe_load((ROOT / "catkin_ws/src/pybullet_bridge/config/bridge.yaml").read_text())["sim"]
    world = load_world(WORLD)
    return world, Simulator(world, SimConfig.from_dict(values), noise=True, seed=7)


def camera_base_pose(face, distance: float, angle: float, camera_forward: float):
    """Base pose whose camera is `distance` from the face at `angle` off its normal, facing it."""
    from pybullet_bridge.drive import Pose

    a = face.yaw + angle
    cx, cy = face.x + distance * math.cos(a), face.y + distance * math.sin(a)
    yaw = math.atan2(face.y - cy, face.x - cx)
    return Pose(cx - camera_forward * math.cos(yaw), cy - camera_forward * math.sin(yaw), yaw)


def record(sim, poses) -> list[dict]:
    """Render a frame at each base pose: rgb, depth, the optical pose in map."""
    frames = []
    for pose in poses:
        sim.base.pose = pose
        frame = sim.render()
        frames.append({"rgb": frame.rgb, "depth": frame.depth, "optical": sim.optical_pose(), "base": pose})
    return frames


def drive_poses(world, step_m: float = 0.08, turn_step: float = 0.08):
    """Poses of a drive like the integration test's: turn to each stop, drive on, facing faces."""
    from pybullet_bridge.drive import Pose

    stops = [(1.7, -1.0, 0.0), (1.7, -1.0, -2.03), (1.2, -0.2, math.pi), (1.0, 0.9, 0.62)]
    poses, (x, y, yaw) = [], stops[0]
    for sx, sy, syaw in stops:
        heading = math.atan2(sy - y, sx - x) if math.hypot(sx - x, sy - y) > 1e-6 else yaw
        for target in (heading, None):
            if target is None:
                n = int(math.hypot(sx - x, sy - y) / step_m)
                for i in range(1, n + 1):
                    poses.append(Pose(x + (sx - x) * i / n, y + (sy - y) * i / n, yaw))
                x, y = sx, sy
            else:
                delta = math.atan2(math.sin(target - yaw), math.cos(target - yaw))
                for i in range(1, int(abs(delta) / turn_step) + 1):
                    poses.append(Pose(x, y, yaw + math.copysign(turn_step * i, delta)))
                yaw = target
        for offset in (-0.25, -0.12, 0.0, 0.12, 0.25, 0.12, 0.0):
            poses.append(Pose(x, y, syaw + offset))
        yaw = syaw
    return poses


def visible_faces(world, optical: np.ndarray) -> list[str]:
    """Faces within SEEN_RANGE_M, within FRONTAL_DEG of their normal and inside the image."""
    from erazem_geometry.camera import PinholeCamera

    camera = PinholeCamera.from_fov(640, 480, math.radians(60.0))
    inverse = np.linalg.inv(optical)
    out = []
    for p in world.people:
        to_cam = optical[:2, 3] - [p.x, p.y]
        distance = float(np.linalg.norm(to_cam))
        off = math.degrees(math.acos(float(np.dot(to_cam / distance, [math.cos(p.yaw), math.sin(p.yaw)]))))
        local = inverse[:3, :3] @ np.array([p.x, p.y, p.z]) + inverse[:3, 3]
        u, v = camera.project(local[None, :])
        inside = local[2] > 0 and 40 <= u[0] <= 600 and 40 <= v[0] <= 440
        if distance <= SEEN_RANGE_M and off <= FRONTAL_DEG and inside:
            out.append(p.id)
    return out


def match(world, position: np.ndarray):
    """(person, error) of the true face nearest to a detection, or (None, error) beyond MATCH_RADIUS_M."""
    best = min(world.people, key=lambda p: np.linalg.norm(position - [p.x, p.y, p.z]))
    error = float(np.linalg.norm(position - [best.x, best.y, best.z]))
    return (best if error <= MATCH_RADIUS_M else None), error


def realtime_schedule(durations: list[float], period: float) -> list[bool]:
    """Which frames of a `period`-spaced stream a single worker takes, given each frame's processing time.

    A frame that arrives while the previous one is still being processed is dropped.
    """
    busy_until, taken = 0.0, []
    for index, duration in enumerate(durations):
        arrival = index * period
        taken.append(arrival >= busy_until)
        if taken[-1]:
            busy_until = arrival + duration
    return taken


def frame_size_table(world, frames, detector_params) -> list[dict]:
    """Per frame size: frames processed at 10 Hz, frames with a detection of a visible face, time."""
    from erazem_geometry.camera import PinholeCamera
    from face_detector.detection import HaarFaceDetector

    camera = PinholeCamera.from_fov(640, 480, math.radians(60.0))
    rows = []
    period = 1.0 / CAMERA_RATE_HZ
    for width, height in FRAME_SIZES:
        scale = width / 640.0
        detector = HaarFaceDetector(detector_params)
        times, cpu_times, hits_per_frame = [], [], []
        for frame in frames:  # every frame is timed; the schedules below decide which were in time
            rgb = (
                frame["rgb"]
                if scale == 1.0
                else cv2.resize(frame["rgb"], (width, height), interpolation=cv2.INTER_AREA)
            )
            start, start_cpu = time.perf_counter(), time.process_time()
            boxes = detector.detect(rgb)
            times.append(time.perf_counter() - start)
            cpu_times.append(time.process_time() - start_cpu)
            visible = visible_faces(world, frame["optical"])
            hits = 0
            for box in boxes:
                u, v = box.centre[0] / scale, box.centre[1] / scale
                z = frame["depth"][int(round(v)), int(round(u))]
                if not np.isfinite(z):
                    continue
                point = frame["optical"][:3, :3] @ camera.pixel_to_point(u, v, z)[0] + frame["optical"][:3, 3]
                person, _ = match(world, point)
                hits += person is not None and person.id in visible
            hits_per_frame.append(hits)
        processed = realtime_schedule(times, period)
        processed_cpu = realtime_schedule(cpu_times, period)
        detected = int(sum(h for h, done in zip(hits_per_frame, processed) if done))
        rows.append(
            {
                "frame_size": f"{width} x {height}",
                "processed": int(sum(processed)),
                "frames": len(frames),
                "face_detections": detected,
                "face_detections_every_frame": int(sum(hits_per_frame)),
                "frames_with_visible_face": sum(bool(visible_faces(world, f["optical"])) for f in frames),
                "median_ms": 1000.0 * float(np.median(times)),
                "median_cpu_ms": 1000.0 * float(np.median(cpu_times)),
                "processed_at_cpu_time": int(sum(processed_cpu)),
            }
        )
    return rows


def angle_table(world, sim, pipeline, grid) -> tuple[list[dict], list[float]]:
    """Detection rate per angle to the face, and every single-detection localisation error."""
    forward = sim.config.frames.camera_xyz[0]
    rows, errors = [], []
    for angle in ANGLES_DEG:
        hits, total = 0, 0
        for p in world.people:
            for distance in ANGLE_DISTANCES_M:
                for side in (1, -1) if angle else (1,):
                    frame = record(sim, [camera_base_pose(p, distance, side * math.radians(angle), forward)])[
                        0
                    ]
                    total += 1
                    result = pipeline.process(
                        frame["rgb"], frame["depth"], sim.kinect.camera, frame["optical"], grid
                    )
                    found = False
                    for face in result.faces:
                        person, error = match(world, face.position)
                        if person is not None and person.id == p.id:
                            found = True
                            errors.append(error)
                    hits += found
        rows.append({"angle_deg": angle, "detected": hits, "views": total, "rate": hits / total})
    return rows, errors


def classification(world, sim, embedder, views: int, seed: int) -> dict:
    """Accuracy of classifiers trained on augmented gallery views, tested on Haar crops of renders."""
    from sklearn.ensemble import RandomForestClassifier
    from sklearn.naive_bayes import GaussianNB
    from sklearn.neighbors import KNeighborsClassifier
    from sklearn.svm import LinearSVC
    from sklearn.tree import DecisionTreeClassifier

    from erazem_world.gallery import face_gallery
    from face_detector.augment import ViewRanges
    from face_detector.detection import HaarFaceDetector, HaarParams
    from face_detector.recognition import RecogniserSettings, load_or_train
    from face_detector.recognition import views as gallery_views

    settings = RecogniserSettings()
    gallery = face_gallery(world, size_px=settings.picture_px)
    rng = np.random.default_rng(seed)
    train_crops = gallery_views([g.image for g in gallery], settings.views_per_face, rng, ViewRanges())
    x_train = embedder.embed(train_crops)
    y_train = np.repeat([g.id for g in gallery], settings.views_per_face)
    detector = HaarFaceDetector(HaarParams())
    crop_sets, labels, hidden = render_crops_of(sim, world, detector, views, rng)
    x_test, y_test = embedder.embed([crops[0] for crops in crop_sets]), np.array(labels)
    classifiers = {
        "knn, k = 1": KNeighborsClassifier(1),
        "knn, k = 3": KNeighborsClassifier(3),
        "knn, k = 5": KNeighborsClassifier(5),
        "decision tree, gini": DecisionTreeClassifier(criterion="gini", random_state=0),
        "decision tree, entropy": DecisionTreeClassifier(criterion="entropy", random_state=0),
        "random forest, gini": RandomForestClassifier(100, criterion="gini", random_state=0),
        "random forest, entropy": RandomForestClassifier(100, criterion="entropy", random_state=0),
        "naive bayes": GaussianNB(),
        "svm, kernel=linear, c=0.05": LinearSVC(C=0.05, max_iter=20_000),
        "svm, kernel=linear, c=0.1": LinearSVC(C=0.1, max_iter=20_000),
        "svm, kernel=linear, c=0.2": LinearSVC(C=0.2, max_iter=20_000),
    }
    accuracy = {
        name: float(np.mean(clf.fit(x_train, y_train).predict(x_test) == y_test))
        for name, clf in classifiers.items()
    }
    render_sets, render_labels, _ = render_crops_of(sim, world, detector, max(4, views // 2), rng)
    on_renders = LinearSVC(C=0.05, max_iter=20_000).fit(
        embedder.embed([crops[0] for crops in render_sets]), render_labels
    )
    accuracy["svm c=0.05 trained on pybullet renders"] = float(np.mean(on_renders.predict(x_test) == y_test))
    recogniser, _ = load_or_train(gallery, embedder)  # what the node runs: the nearest gallery view
    x_node = embedder.embed([crop for crops in crop_sets for crop in crops])  # as the node: every scale
    node_labels = [label for label, _ in recogniser.classify(x_node, len(recogniser.crop_scales))]
    return {
        "people": len(gallery),
        "test_crops": len(y_test),
        "train_views": len(y_train),
        "accuracy": accuracy,
        "node_recogniser_accuracy": float(np.mean(np.array(node_labels) == y_test)),
        "node_recogniser_unknown": float(np.mean(np.array(node_labels) == "unknown")),
        "hidden_by_a_well": int(hidden.sum()),
        "node_recogniser_accuracy_unhidden": float(np.mean((np.array(node_labels) == y_test)[~hidden])),
        "node_recogniser_on_hidden": [label for label, h in zip(node_labels, hidden) if h],
        "node_recogniser_stats": recogniser.stats,
    }


def hidden_by_a_well(world, camera_xy, face) -> bool:
    """True when a cylinder stands on the straight line between the camera and the face centre."""
    a, b = np.asarray(camera_xy, dtype=float), np.array([face.x, face.y])
    for c in world.cylinders:
        t = np.clip(np.dot([c.x, c.y] - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
        if np.linalg.norm(a + t * (b - a) - [c.x, c.y]) < c.radius:
            return True
    return False


def haar_box_first_scales() -> list[float]:
    """The CNN's crop scales as the node cuts them (NearestViewSettings.crop_scales), the Haar box
    itself (scale 1) first, so that crops[0] is what a one-crop recogniser gets."""
    from face_detector.recognition import NearestViewSettings

    return sorted(NearestViewSettings().crop_scales, key=lambda scale: scale != 1.0)


def render_crops_of(
    sim, world, detector, views: int, rng: np.random.Generator
) -> tuple[list, np.ndarray, np.ndarray]:
    """Haar crops (as the node cuts them) of renders of every person from random distances and angles.

    Returns the crops of each face (the Haar box first, then the other NearestViewSettings.crop_scales),
    labels and whether a wishing well hid part of the face.
    """
    from face_detector.pipeline import classifier_crops

    scales = haar_box_first_scales()
    forward = sim.config.frames.camera_xyz[0]
    crops, labels, hidden = [], [], []
    for p in world.people:
        for _ in range(views):
            pose = camera_base_pose(p, rng.uniform(0.7, 2.4), math.radians(rng.uniform(-40, 40)), forward)
            frame = record(sim, [pose])[0]
            boxes = detector.detect(frame["rgb"])
            if not boxes:
                continue
            box = min(boxes, key=lambda b: math.hypot(b.centre[0] - 319.5, b.centre[1] - 239.5))
            crops.append(classifier_crops(frame["rgb"], box, scales=scales))
            labels.append(p.id)
            hidden.append(hidden_by_a_well(world, frame["optical"][:2, 3], p))
    return crops, np.array(labels), np.array(hidden, dtype=bool)


def pipeline_times(frames, pipeline, grid, camera) -> dict:
    """Wall time of the node's whole per-frame work (Haar, depth, walls, CNN, SVM) at 640 x 480."""
    times, cpu_times, faces = [], [], 0
    for frame in frames:
        start, start_cpu = time.perf_counter(), time.process_time()
        result = pipeline.process(frame["rgb"], frame["depth"], camera, frame["optical"], grid)
        times.append(1000.0 * (time.perf_counter() - start))
        cpu_times.append(1000.0 * (time.process_time() - start_cpu))
        faces += len(result.faces)
    return {
        "frames": len(frames),
        "median_ms": float(np.median(times)),
        "p90_ms": float(np.percentile(times, 90)),
        "median_cpu_ms": float(np.median(cpu_times)),
        "faces": faces,
    }


# --- recognition on both kinds of faces (issue: faces from photographs) ----------------------------

RECOGNITION_WORLDS = ("default", "photos", "gen:1", "gen:2", "gen:3")
MASKED = {  # masked photograph -> who it is in the photo world (by eye; README of worlds/faces_real)
    "masked_1": "unknown",
    "masked_2": "woman_5",
    "masked_3": "woman_1",
    "masked_4": "unknown",
    "masked_5": "gargamel",
}


def load_bench_world(name: str, tmp: Path):
    """A world by name, or `gen:N`: worlds/generate.py's world for seed N, written under `tmp`."""
    from erazem_world.generator import generate_world_data
    from erazem_world.loader import load_world

    if not name.startswith("gen:"):
        return load_world(name)
    seed = int(name.split(":")[1])
    path = tmp / f"gen_{seed}.yaml"
    path.write_text(yaml.safe_dump(generate_world_data(seed, path), sort_keys=False))
    return load_world(str(path))


def masked_world(tmp: Path):
    """The photo world with its first five faces replaced by the masked photographs."""
    data = yaml.safe_load((ROOT / "worlds/photos.yaml").read_text())
    data["name"] = "photos_masked"
    for person, masked in zip(data["people"], MASKED):
        person["face"] = {"image": str(ROOT / "worlds/faces_real" / f"{masked}.jpg")}
        person["id"] = masked
    data["people"] = data["people"][: len(MASKED)]
    data["people"][0]["likes"] = [p["id"] for p in data["people"][1:2]]
    path = tmp / "photos_masked.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    from erazem_world.loader import load_world

    return load_world(str(path))


OCCLUDED_BELOW = 0.9  # a face with less of its picture in view than this is `occluded`


def picture_visible_fraction(person, depth: np.ndarray, optical: np.ndarray, camera, grid: int = 7) -> float:
    """Share of a face picture's grid points that are inside the image and not behind something.

    Each point of a grid x grid lattice on the picture is projected into the camera; it is seen when
    the rendered depth there is within 5 cm of its own depth. No depth (NaN) counts as hidden: the
    pictures are 0.7-2.4 m away, well inside the Kinect's range, so no return on one means something
    nearer than its 0.45 m minimum is in front (a wall edge right by the camera).
    """
    from erazem_world.faces import FACE_PICTURE_SIZE_M

    offsets = (np.arange(grid) / (grid - 1) - 0.5) * FACE_PICTURE_SIZE_M
    along = np.array([-math.sin(person.yaw), math.cos(person.yaw), 0.0])
    points = np.array(
        [[person.x, person.y, person.z] + a * along + [0.0, 0.0, b] for a in offsets for b in offsets]
    )
    inverse = np.linalg.inv(optical)
    local = points @ inverse[:3, :3].T + inverse[:3, 3]
    u, v = camera.project(local)
    h, w = depth.shape
    seen = 0
    for ui, vi, z in zip(u, v, local[:, 2]):
        if not (np.isfinite(ui) and 0 <= ui <= w - 1 and 0 <= vi <= h - 1):
            continue
        d = depth[int(round(vi)), int(round(ui))]
        seen += bool(np.isfinite(d) and abs(d - z) < 0.05)
    return seen / len(points)


def detected_person(world, box, depth: np.ndarray, optical: np.ndarray, camera):
    """The true face a Haar box shows: the box localised in the map as the node does (the median depth
    of its centre, the pinhole ray) and matched to the nearest face within MATCH_RADIUS_M (None when
    no face is there: a false detection, or no depth)."""
    from erazem_geometry.transforms import transform_points
    from face_detector.detection import face_depth, localise
    from face_detector.pipeline import PipelineParams

    params = PipelineParams()
    z = face_depth(depth, box, params.depth_centre_fraction, params.min_valid_depth_fraction)
    if z is None:
        return None
    person, _ = match(world, transform_points(optical, localise(box, z, camera)[None, :])[0])
    return person


def render_boxes(world, views: int, seed: int) -> tuple[list, list, np.ndarray, np.ndarray]:
    """Held-out renders (simulator, noise on) aimed at every person from 0.7-2.4 m and -40..40 deg.

    Of each render the Haar box nearest the image centre is kept at 48 px (CNN: the box itself first,
    then the other NearestViewSettings.crop_scales, as the node cuts them) and 150 px (dlib, hybrid), labelled with the face it shows by position (another face can be in the way of the one
    aimed at), and flagged occluded when less than OCCLUDED_BELOW of that face's picture is in view
    (a wishing well or a wall edge in front of it). Boxes on no face are dropped.
    """
    from face_detector.augment import crop_square
    from face_detector.detection import HaarFaceDetector, HaarParams
    from face_detector.pipeline import classifier_crops
    from pybullet_bridge.simulator import SimConfig, Simulator

    scales = haar_box_first_scales()
    values = yaml.safe_load((ROOT / "catkin_ws/src/pybullet_bridge/config/bridge.yaml").read_text())["sim"]
    sim = Simulator(world, SimConfig.from_dict(values), noise=True, seed=7)
    detector, rng = HaarFaceDetector(HaarParams()), np.random.default_rng(seed)
    forward, camera = sim.config.frames.camera_xyz[0], sim.kinect.camera
    small, large, labels, occluded = [], [], [], []
    try:
        for p in world.people:
            for _ in range(views):
                pose = camera_base_pose(p, rng.uniform(0.7, 2.4), math.radians(rng.uniform(-40, 40)), forward)
                frame = record(sim, [pose])[0]
                boxes = detector.detect(frame["rgb"])
                if not boxes:
                    continue
                b = min(boxes, key=lambda b: math.hypot(b.centre[0] - 319.5, b.centre[1] - 239.5))
                shown = detected_person(world, b, frame["depth"], frame["optical"], camera)
                if shown is None:
                    continue
                small.append(classifier_crops(frame["rgb"], b, 48, scales))
                large.append(crop_square(frame["rgb"], b.x, b.y, b.w, 150))
                labels.append(shown.id)
                visible = picture_visible_fraction(shown, frame["depth"], frame["optical"], camera)
                occluded.append(visible < OCCLUDED_BELOW)
    finally:
        sim.close()
    return small, large, np.array(labels), np.array(occluded, dtype=bool)


def timed_embed(embedder, crops) -> tuple[np.ndarray, float]:
    """Embeddings and wall ms per crop."""
    start = time.perf_counter()
    x = embedder.embed(crops)
    return x, 1000.0 * (time.perf_counter() - start) / max(1, len(crops))


def candidates_on(world, views: int, cnn, hybrid) -> tuple[dict, dict]:
    """Per candidate: accuracy per detection (crops of faces in full view), wrong names (all crops,
    occluded ones too), per face (majority of named verdicts), stranger rejection (each person left
    out of the gallery in turn, their renders must be `unknown`) and ms a crop."""
    from erazem_world.gallery import face_gallery
    from face_detector.augment import ViewRanges
    from face_detector.embed_server import choose_recogniser
    from face_detector.recognition import (
        NearestViewRecogniser,
        NearestViewSettings,
        RecogniserSettings,
        fit_recogniser,
        load_or_train,
        stranger_pictures,
        train_recogniser,
    )
    from face_detector.recognition import views as gallery_views

    gallery = face_gallery(world, size_px=128)
    ids = [g.id for g in gallery]
    small, large, y, occluded = render_boxes(world, views, seed=11)  # tolerances were chosen on seed 3
    x_flat, ms_cnn = timed_embed(cnn, [crop for crops in small for crop in crops])
    scales = len(small[0]) if small else 1  # crops a face (the Haar box first)
    x_cnn = x_flat.reshape(len(small), scales, -1)
    x_hyb, ms_hyb = timed_embed(hybrid, large)
    nv = NearestViewSettings()
    cnn_views, _ = load_or_train(gallery, cnn)
    hyb_views, _ = load_or_train(gallery, hybrid)
    gv, gl = hyb_views.views, hyb_views.view_labels
    per = nv.views_per_face
    first = np.concatenate([np.arange(i * per, i * per + 2 * per // 3) for i in range(len(ids))])
    rest = np.setdiff1d(np.arange(len(gl)), first)
    strangers = hybrid.embed(
        gallery_views(stranger_pictures(24, 128), 1, np.random.default_rng(9), ViewRanges(), hybrid.input_px)
    )
    dlib = slice(hybrid.cnn_dim, None)

    def cnn_svm(kept: list[str], x):
        rec = train_recogniser([g for g in gallery if g.id in kept], cnn)
        return [label for label, _ in rec.classify(x[0][:, 0])]

    def cnn_nearest(crops: int, tolerance: float):
        def run(kept: list[str], x):
            keep = np.isin(cnn_views.view_labels, kept)
            rec = NearestViewRecogniser(
                cnn_views.views[keep], cnn_views.view_labels[keep], kept, tolerance, np.inf, "", {}, cnn.dim
            )
            return [label for label, _ in rec.classify(x[0][:, :crops].reshape(-1, cnn.dim), crops)]

        return run

    def dlib_svm(kept: list[str], x):
        tr, he = (np.intersect1d(part, np.flatnonzero(np.isin(gl, kept))) for part in (first, rest))
        rec = fit_recogniser(
            gv[tr, dlib], gl[tr], gv[he, dlib], gl[he], strangers[:, dlib], RecogniserSettings()
        )
        return [label for label, _ in rec.classify(x[1][:, dlib])]

    def hybrid_nearest(cnn_tolerance: float):
        def run(kept: list[str], x):
            keep = np.isin(gl, kept)
            rec = NearestViewRecogniser(
                gv[keep], gl[keep], kept, cnn_tolerance, nv.dlib_tolerance, "", {}, hybrid.cnn_dim
            )
            return [label for label, _ in rec.classify(x[1])]

        return run

    kind = choose_recogniser("auto", world.people)
    cands = {
        "cnn + svm (before)": (cnn_svm, ms_cnn),
        "cnn, nearest view, Haar box alone (tolerance 0.5, before)": (cnn_nearest(1, 0.5), ms_cnn),
        f"cnn, nearest view, {scales} crops" + (" (chosen)" if kind == "cnn" else ""): (
            cnn_nearest(scales, nv.cnn_tolerance),
            ms_cnn * scales,
        ),
        "dlib + svm": (dlib_svm, ms_hyb),
        "dlib, nearest view": (hybrid_nearest(np.inf), ms_hyb),
        "cnn + dlib, nearest view" + (" (chosen)" if kind == "hybrid" else ""): (
            hybrid_nearest(nv.cnn_tolerance),
            ms_hyb,
        ),
    }
    rows = {}
    clear = ~occluded
    for name, (classify, ms) in cands.items():
        labels = np.array(classify(ids, (x_cnn, x_hyb)))
        rejected = []
        for k in ids:
            mine = (y == k) & clear
            if mine.any():
                others = [i for i in ids if i != k]
                rejected += [label == "unknown" for label in classify(others, (x_cnn[mine], x_hyb[mine]))]
        per_face = {}
        for k in ids:
            named = Counter(label for label in labels[y == k] if label != "unknown")
            per_face[k] = named.most_common(1)[0][0] if named else "unknown"
        wrong = (labels != y) & (labels != "unknown")
        rows[name] = {
            "per_detection": float(np.mean((labels == y)[clear])),
            "wrong_name": float(np.mean(wrong)),
            "wrong_names_occluded": int(np.sum(wrong & occluded)),
            "robustified_right": int(sum(per_face[k] == k for k in ids)),
            "faces": len(ids),
            "stranger_rejection": float(np.mean(rejected)),
            "ms_per_face": ms,
        }
    return rows, {
        "crops": int(len(y)),
        "occluded": int(occluded.sum()),
        "people": len(ids),
        "recogniser": kind,
    }


def masked_report(tmp: Path, views: int, hybrid) -> dict:
    """Renders of the masked photographs, named by the photo world's recogniser."""
    from erazem_world.gallery import face_gallery
    from erazem_world.loader import load_world
    from face_detector.recognition import load_or_train

    rec, _ = load_or_train(face_gallery(load_world("photos"), size_px=128), hybrid)
    _, large, y, _ = render_boxes(masked_world(tmp), views, seed=4)
    labels = [label for label, _ in rec.classify(hybrid.embed(large))]
    out = {}
    for masked, truth in MASKED.items():
        got = [label for label, who in zip(labels, y) if who == masked]
        out[masked] = {
            "is": truth,
            "renders": len(got),
            "labels": dict(Counter(got)),
            "right": float(np.mean([g == truth for g in got])) if got else float("nan"),
        }
    return out


def throttled_frames(hybrid_period_s: float = 0.3) -> dict:
    """Frames of a photo-world drive processed at 10 Hz by the node's callback in hybrid mode:
    Haar, depth, walls and the track bookkeeping (the embedding runs in the worker process)."""
    global WORLD
    from erazem_world.maps import world_occupancy
    from face_detector.detection import HaarFaceDetector, HaarParams
    from face_detector.pipeline import FacePipeline, PipelineParams
    from face_detector.throttle import FaceTracks

    saved, WORLD = WORLD, "photos"
    try:
        world, sim = make_sim()
        try:
            frames = record(sim, drive_poses(world))
            camera = sim.kinect.camera
        finally:
            sim.close()
    finally:
        WORLD = saved
    grid = world_occupancy(world)
    pipeline = FacePipeline(HaarFaceDetector(HaarParams()), PipelineParams(), None, None, crop_px=150)
    tracks, times, embedded = FaceTracks(period_s=hybrid_period_s), [], 0
    for index, frame in enumerate(frames):
        start = time.perf_counter()
        result = pipeline.process(
            frame["rgb"], frame["depth"], camera, frame["optical"], grid, classify=False
        )
        now = index / CAMERA_RATE_HZ
        for face in result.faces:
            tracks.offer(face.position[:2], face.classifier_crops, face, now, face.box.w)
        times.append(time.perf_counter() - start)
        due, _ = tracks.take_due(now)
        embedded += len(due)
    processed = realtime_schedule(times, 1.0 / CAMERA_RATE_HZ)
    return {
        "frames": len(frames),
        "processed": int(sum(processed)),
        "median_ms": 1000.0 * float(np.median(times)),
        "p90_ms": 1000.0 * float(np.percentile(times, 90)),
        "crops_embedded": embedded,
        "embed_period_s": hybrid_period_s,
    }


def recognition_main(views: int, out: Path) -> int:
    """Recognition candidates side by side on held-out renders of both kinds; masked photos; frame rate."""
    import tempfile

    from face_detector.dlib_embedding import HybridEmbedder
    from face_detector.embedding import FaceEmbedder

    started = time.monotonic()
    cnn = FaceEmbedder(threads=1)
    hybrid = HybridEmbedder(cnn)
    results = {
        "machine": f"{platform.machine()}; shared, loaded 2-core CPU",
        "views_per_person": views,
        "worlds": {},
    }
    with tempfile.TemporaryDirectory() as tmp:
        for name in RECOGNITION_WORLDS:
            world = load_bench_world(name, Path(tmp))
            rows, info = candidates_on(world, views, cnn, hybrid)
            results["worlds"][world.name] = {**info, "candidates": rows}
            print(
                f"\n{world.name}: {info['crops']} held-out render crops of {info['people']} people "
                f"({info['occluded']} partly hidden); the node would use {info['recogniser']}"
            )
            print(
                f"{'candidate':58s} {'per det':>8s} {'wrong':>6s} {'hidden wrong':>12s} {'faces':>6s} "
                f"{'strangers':>10s} {'ms/face':>8s}"
            )
            for cand, r in rows.items():
                print(
                    f"{cand:58s} {r['per_detection']:8.3f} {r['wrong_name']:6.3f} {r['wrong_names_occluded']:12d} "
                    f"{r['robustified_right']:>3d}/{r['faces']:<2d} {r['stranger_rejection']:10.3f} {r['ms_per_face']:8.1f}"
                )
        results["masked"] = masked_report(Path(tmp), views, hybrid)
    print("\nMasked photographs, named by the photo world's recogniser")
    for masked, r in results["masked"].items():
        print(f"{masked}: is {r['is']:9s} labels {r['labels']}")
    results["throttled_frames_640x480"] = frames = throttled_frames()
    print(
        f"\nHybrid node callback at 640x480 on a photo-world drive: {frames['processed']} / {frames['frames']} "
        f"frames processed at 10 Hz, median {frames['median_ms']:.1f} ms (p90 {frames['p90_ms']:.1f}), "
        f"{frames['crops_embedded']} crops handed to the embedder"
    )
    results["bench_wall_s"] = time.monotonic() - started
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2) + "\n")
    print(f"\nwrote {out} ({results['bench_wall_s']:.0f} s)")
    return 0


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--views", type=int, default=20, help="held-out renders per person for classification"
    )
    parser.add_argument("--out", type=Path, default=ROOT / "bench/results/faces.json")
    parser.add_argument("--recognition-out", type=Path, default=ROOT / "bench/results/faces_recognition.json")
    parser.add_argument(
        "--part",
        choices=["all", "detection", "recognition"],
        default="all",
        help="detection: the default world's frame sizes, angles, classifiers; recognition: candidates "
        "on both kinds of faces, masked photos, the hybrid node's frame rate",
    )
    args = parser.parse_args()
    if args.part in ("all", "recognition"):
        recognition_main(args.views, args.recognition_out)
        if args.part == "recognition":
            return 0

    from erazem_world.gallery import face_gallery
    from erazem_world.maps import world_occupancy
    from face_detector.detection import HaarFaceDetector, HaarParams
    from face_detector.embedding import FaceEmbedder
    from face_detector.pipeline import FacePipeline, PipelineParams
    from face_detector.recognition import load_or_train

    config = yaml.safe_load((ROOT / "catkin_ws/src/face_detector/config/face_detector.yaml").read_text())
    params = HaarParams(
        scale_factor=config["haar_scale_factor"],
        min_neighbours=config["haar_min_neighbours"],
        min_size_px=config["haar_min_size"],
        max_size_px=config["haar_max_size"],
    )
    started = time.monotonic()
    world, sim = make_sim()
    grid = world_occupancy(world)
    embedder = FaceEmbedder(threads=1)
    recogniser, _ = load_or_train(face_gallery(world, size_px=128), embedder)
    pipeline = FacePipeline(HaarFaceDetector(params), PipelineParams(), embedder, recogniser)
    try:
        drive = record(sim, drive_poses(world))
        sizes = frame_size_table(world, drive, params)
        per_frame = pipeline_times(drive, pipeline, grid, sim.kinect.camera)
        angles, errors = angle_table(world, sim, pipeline, grid)
        classes = classification(world, sim, embedder, args.views, seed=3)
    finally:
        sim.close()
    errors = np.array(errors)
    results = {
        "world": WORLD,
        "machine": f"{platform.machine()}, {platform.processor() or 'cpu'}; shared 2-core CPU",
        "renderer": "pybullet TinyRenderer via pybullet_bridge.Simulator, depth noise on",
        "frame_sizes": sizes,
        "pipeline_640x480": per_frame,
        "angles": angles,
        "localisation_error_m": {
            "detections": int(errors.size),
            "median": float(np.median(errors)),
            "p90": float(np.percentile(errors, 90)),
            "max": float(errors.max()),
            "within_0.15": float(np.mean(errors <= 0.15)),
        },
        "classification": classes,
        "bench_wall_s": time.monotonic() - started,
    }
    print(f"\nFrames processed at {CAMERA_RATE_HZ:.0f} Hz over a recorded drive ({len(drive)} frames)")
    print(
        f"{'frame size':12s} {'processed':>12s} {'face detections':>16s} {'wall ms':>8s} {'cpu ms':>7s} "
        f"{'processed at cpu time':>22s}"
    )
    for row in sizes:
        print(
            f"{row['frame_size']:12s} {row['processed']:>5d} / {row['frames']:<5d} {row['face_detections']:>16d} "
            f"{row['median_ms']:>8.1f} {row['median_cpu_ms']:>7.1f} {row['processed_at_cpu_time']:>14d} / {row['frames']}"
        )
    print("(wall: this shared, loaded CPU; processed at cpu time: had the detector had a core to itself)")
    print(f"(frames with a face frontally within {SEEN_RANGE_M} m: {sizes[0]['frames_with_visible_face']})")
    print(
        f"\nWhole pipeline per 640x480 frame: median {per_frame['median_ms']:.1f} ms wall "
        f"(p90 {per_frame['p90_ms']:.1f}), {per_frame['median_cpu_ms']:.1f} ms CPU"
    )
    print("\nDetection rate by angle to the face (7 people x 1.0/1.5/2.0 m, both sides)")
    for row in angles:
        print(f"{row['angle_deg']:>3d} deg  {row['detected']:>3d} / {row['views']:<3d} {row['rate']:.2f}")
    loc = results["localisation_error_m"]
    print(
        f"\nSingle-detection localisation error over {loc['detections']} detections: median {loc['median']:.3f} m, "
        f"p90 {loc['p90']:.3f} m, max {loc['max']:.3f} m, within 0.15 m: {loc['within_0.15']:.3f}"
    )
    print(f"\nClassification of {classes['test_crops']} held-out render crops of {classes['people']} people")
    for name, acc in classes["accuracy"].items():
        print(f"{name:28s} {acc:.3f}")
    print(
        f"node recogniser (nearest gallery view): {classes['node_recogniser_accuracy']:.3f} correct, "
        f"{classes['node_recogniser_unknown']:.3f} unknown; {classes['hidden_by_a_well']} crops partly hidden by a "
        f"wishing well (labelled {classes['node_recogniser_on_hidden']}), "
        f"{classes['node_recogniser_accuracy_unhidden']:.3f} correct on the others"
    )
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2) + "\n")
    print(f"\nwrote {args.out} ({results['bench_wall_s']:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
