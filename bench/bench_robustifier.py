#!/usr/bin/env python3
"""Robustifier benchmark: raw detections vs trusted objects on one drive.

Drives the robot (simulator with noise, localiser, planner, the three
detectors and the three robustifiers) through a tour of the default world,
turning on the spot at every waypoint, and records every raw detection and
the robustifiers' last word on every object. Then it scores, per type:
objects present, seen (enough raw detections near them), found, missed,
duplicates, false positives, raw position errors ("before"), the trusted
objects' errors ("after"), labels and approach points. The same recording is
replayed offline through the robustifier's algorithm and through the student
team's plain running mean (same grouping, no outlier rejection, approach
points averaged and not checked), for comparison.

    python3 bench/bench_robustifier.py            # live drive (a few minutes), then score
    python3 bench/bench_robustifier.py --replay   # score the recording in bench/results/robustifier.json
    python3 bench/bench_robustifier.py --generated 3   # the same on worlds/gen_3.yaml (written if missing),
                                                       # touring the robot's own exploration goals;
                                                       # results in bench/results/robustifier_gen_3.json

The world file is read only to score against the truth; no robot node sees it.
The integration test tests/integration/test_perception_drive.py drives the
same tour with these helpers.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml
from scipy import ndimage

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from erazem_geometry.grid import OccupancyGrid  # noqa: E402
from erazem_world.loader import load_world  # noqa: E402
from erazem_world.maps import world_occupancy  # noqa: E402
from robustifier.approach import reachable_approach  # noqa: E402
from robustifier.clustering import ClusterParams, Detection, ObjectClusterer  # noqa: E402

RESULTS = ROOT / "bench" / "results" / "robustifier.json"
OUTLIER_FRACTION = 0.15  # share of recorded detections given a wrong depth in the stress replay
OUTLIER_SHIFT_M = (0.25, 0.5)  # m: size of that depth error
OUTLIER_SEED = 8
CONFIG_DIR = ROOT / "catkin_ws" / "src" / "robustifier" / "config"
TYPES = ("face", "ring", "cylinder")
WORLD = "default"
# The tour of the default world: (x, y) waypoints in map, one room after the other; the robot
# turns a full circle at each (C-bottom, C-top, room B, room A).
TOUR = [(1.5, -1.0), (0.6, 0.8), (-1.2, 0.8), (-1.2, -1.4)]
SPIN_SPEED = 0.6  # rad/s while turning on the spot
GOAL_TIMEOUT_S = 40.0  # sim seconds allowed per waypoint
GOAL_ATTEMPTS = 3  # a goal the planner aborts is sent again (a sim second apart) this often
ARRIVAL_RADIUS = 0.15  # m: the true pose this close to a waypoint counts as there
MATCH_RADIUS = 0.5  # m: a trusted object this close to a true one (same type) is "of" it
SEEN_RADIUS = 0.3  # m: raw detections this close to a true object count as seeing it
ACCURACY = {"face": 0.10, "ring": 0.10, "cylinder": 0.05}  # m: the targets (xy)


# ---- truth ------------------------------------------------------------------
@dataclass(frozen=True)
class TrueObject:
    kind: str
    name: str  # person id for faces, colour for rings and cylinders
    x: float
    y: float
    z: float
    color: str = ""
    face_label: str = ""


def true_objects(world_name: str = WORLD) -> list[TrueObject]:
    """Where every face, ring and cylinder of the world really is."""
    world = load_world(world_name)
    objects = [TrueObject("face", p.id, p.x, p.y, p.z, face_label=p.id) for p in world.people]
    objects += [TrueObject("ring", r.colour, r.x, r.y, r.z, color=r.colour) for r in world.rings]
    objects += [
        TrueObject("cylinder", c.colour, c.x, c.y, c.height / 2.0, color=c.colour) for c in world.cylinders
    ]
    return objects


def cluster_params(kind: str) -> ClusterParams:
    """The robustifier's own thresholds for one type, from its config file."""
    cfg = yaml.safe_load((CONFIG_DIR / f"robustifier_{kind}s.yaml").read_text())
    return ClusterParams(
        min_distance=cfg["min_distance"],
        threshold=cfg["threshold"],
        inlier_distance=cfg["inlier_distance"],
        merge_distance=cfg["merge_distance"],
        max_side_angle=math.radians(cfg["max_side_angle_deg"]),
        approach_inlier_angle=math.radians(cfg["approach_inlier_angle_deg"]),
        max_members=cfg["max_members"],
        ignored_labels=tuple(cfg["ignored_labels"]),
    )


def approach_settings(kind: str) -> tuple[float, float]:
    cfg = yaml.safe_load((CONFIG_DIR / f"robustifier_{kind}s.yaml").read_text())
    return float(cfg["approach_clearance"]), float(cfg["approach_max_shift"])


def reachable_mask(grid: OccupancyGrid, start_xy: tuple[float, float], clearance: float) -> np.ndarray:
    """Cells with room for the robot that are connected to the start through cells with room."""
    room = grid.free_mask & (grid.obstacle_distance + 0.5 * grid.resolution >= clearance)
    labels, _ = ndimage.label(room)
    row, col = (int(v) for v in grid.world_to_cell(*start_xy))
    if not grid.in_bounds(row, col) or labels[row, col] == 0:
        raise ValueError(f"the robot start {start_xy} has no room on the map")
    return labels == labels[row, col]


def is_reachable(grid: OccupancyGrid, mask: np.ndarray, x: float, y: float) -> bool:
    row, col = (int(v) for v in grid.world_to_cell(x, y))
    return bool(grid.in_bounds(row, col) and mask[row, col])


# ---- scoring ----------------------------------------------------------------
def _xy_distance(a, b) -> float:
    return math.hypot(a["x"] - b.x, a["y"] - b.y)


def score(
    raw: list[dict],
    objects: list[dict],
    truth: list[TrueObject],
    grid: OccupancyGrid,
    start_xy: tuple[float, float],
    threshold: dict[str, int],
) -> dict[str, dict]:
    """Per type: present, seen, found, missed, duplicates, false positives, errors, labels, approaches.

    `raw` and `objects` are dicts with type, x, y, z, color, face_label (objects
    also id, count, approach_x, approach_y). An object is seen when at least
    the type's threshold of raw detections lie within SEEN_RADIUS of it.
    """
    result = {}
    for kind in TYPES:
        truths = [t for t in truth if t.kind == kind]
        raws = [r for r in raw if r["type"] == kind]
        outs = [o for o in objects if o["type"] == kind]
        clearance, _ = approach_settings(kind)
        reach = reachable_mask(grid, start_xy, clearance)
        near_counts = [sum(_xy_distance(r, t) <= SEEN_RADIUS for r in raws) for t in truths]
        seen = [t for t, n in zip(truths, near_counts) if n >= threshold[kind]]
        raw_errors = []
        for r in raws:
            dists = [_xy_distance(r, t) for t in truths]
            if dists and min(dists) <= MATCH_RADIUS:
                raw_errors.append(min(dists))
        owner: dict[str, list[dict]] = {t.name: [] for t in truths}
        false_positives = []
        for o in outs:
            dists = [_xy_distance(o, t) for t in truths]
            if dists and min(dists) <= MATCH_RADIUS:
                owner[truths[int(np.argmin(dists))].name].append(o)
            else:
                false_positives.append(o["id"])
        per_object = {}
        for t in truths:
            mine = owner[t.name]
            entry = {"seen": t in seen, "raw_near": int(near_counts[truths.index(t)]), "found": bool(mine)}
            if mine:
                best = min(mine, key=lambda o: _xy_distance(o, t))
                entry.update(
                    ids=[o["id"] for o in mine],
                    error_m=round(_xy_distance(best, t), 4),
                    count=best["count"],
                    label=best["face_label"] if kind == "face" else best["color"],
                    label_ok=(best["face_label"] == t.face_label)
                    if kind == "face"
                    else (best["color"] == t.color),
                    approach_reachable=is_reachable(grid, reach, best["approach_x"], best["approach_y"]),
                )
            per_object[t.name] = entry
        found = [e for e in per_object.values() if e["found"]]
        after = [e["error_m"] for e in found]
        result[kind] = {
            "present": len(truths),
            "seen": len(seen),
            "found": len(found),
            "missed_seen": sorted(t.name for t in seen if not per_object[t.name]["found"]),
            "duplicates": sum(len(e["ids"]) - 1 for e in found),
            "false_positives": false_positives,
            "raw_detections": len(raws),
            "raw_error_median_m": _stat(raw_errors, np.median),
            "raw_error_p90_m": _stat(raw_errors, lambda v: np.percentile(v, 90)),
            "raw_error_max_m": _stat(raw_errors, np.max),
            "error_median_m": _stat(after, np.median),
            "error_max_m": _stat(after, np.max),
            "within_target": sum(e <= ACCURACY[kind] for e in after),
            "labels_ok": sum(bool(e["label_ok"]) for e in found),
            "approaches_reachable": sum(bool(e["approach_reachable"]) for e in found),
            "objects": per_object,
        }
    return result


def _stat(values, fn) -> float | None:
    return round(float(fn(np.asarray(values))), 4) if len(values) else None


# ---- offline replay ---------------------------------------------------------
def replay(raw: list[dict], grid: OccupancyGrid, robust: bool = True) -> list[dict]:
    """Feed the recorded raw detections through the clustering, as the node does.

    robust=False is the student team's method: the same grouping, but every
    detection averaged (no outlier rejection) and approach points averaged
    without a map check.
    """
    objects = []
    for kind in TYPES:
        params = cluster_params(kind)
        if not robust:
            params = ClusterParams(
                min_distance=params.min_distance,
                threshold=params.threshold,
                inlier_distance=1e9,
                merge_distance=params.merge_distance,
                max_side_angle=params.max_side_angle,
                approach_inlier_angle=math.pi,
                max_members=10**9,
                ignored_labels=params.ignored_labels,
            )
        clearance, max_shift = approach_settings(kind)
        clusterer = ObjectClusterer(params, kind)
        for r in sorted((r for r in raw if r["type"] == kind), key=lambda r: r["stamp"]):
            clusterer.add(
                Detection(
                    (r["x"], r["y"], r["z"]),
                    (r["approach_x"], r["approach_y"], r["approach_yaw"]),
                    r["color"],
                    r["face_label"],
                    r["stamp"],
                )
            )
        for obj in clusterer.true_positives:
            if robust:
                found = reachable_approach(
                    grid,
                    tuple(obj.position[:2]),
                    obj.approach,
                    obj.approach_candidates(),
                    clearance,
                    max_shift,
                )
                ax, ay = (found[0][0], found[0][1]) if found else (float("nan"), float("nan"))
            else:
                ax = float(np.mean([d.approach[0] for d in obj.members]))
                ay = float(np.mean([d.approach[1] for d in obj.members]))
            x, y, z = (float(v) for v in obj.position)
            objects.append(
                dict(
                    type=kind,
                    id=obj.object_id,
                    x=x,
                    y=y,
                    z=z,
                    color=obj.color,
                    face_label=obj.face_label,
                    count=obj.inlier_count,
                    approach_x=ax,
                    approach_y=ay,
                )
            )
    return objects


def with_depth_outliers(
    raw: list[dict], fraction: float, shift_range: tuple[float, float], seed: int
) -> list[dict]:
    """A copy of the recording where `fraction` of the detections got a wrong depth.

    The object is moved along the viewing direction (approach point -> object)
    by a random shift in `shift_range`, towards or away from the robot, and its
    approach point with it, as a detector without a map check would report it.
    """
    rng = np.random.default_rng(seed)
    out = []
    for r in raw:
        r = dict(r)
        if rng.random() < fraction:
            dx, dy = r["x"] - r["approach_x"], r["y"] - r["approach_y"]
            norm = math.hypot(dx, dy) or 1.0
            shift = float(rng.uniform(*shift_range)) * float(rng.choice([-1.0, 1.0]))
            for key_x, key_y in (("x", "y"), ("approach_x", "approach_y")):
                r[key_x] += shift * dx / norm
                r[key_y] += shift * dy / norm
        out.append(r)
    return out


# ---- live drive ---------------------------------------------------------------
@dataclass
class DriveRecorder:
    """Collects raw detections, the robustifiers' latest output per id, and the true path."""

    raw: list[dict] = field(default_factory=list)
    objects: dict[str, dict] = field(default_factory=dict)
    path: list[tuple[float, float]] = field(default_factory=list)
    subscribers: list = field(default_factory=list)

    def start(self) -> DriveRecorder:
        import rospy
        from nav_msgs.msg import Odometry

        from erazem_msgs.msg import ObjectDetection

        for kind in TYPES:
            self.subscribers.append(
                rospy.Subscriber(
                    f"/{kind}_detections_raw", ObjectDetection, self.on_raw, kind, queue_size=500
                )
            )
            self.subscribers.append(
                rospy.Subscriber(f"/{kind}_detections", ObjectDetection, self.on_object, kind, queue_size=500)
            )
        self.subscribers.append(rospy.Subscriber("/sim/ground_truth", Odometry, self.on_truth, queue_size=10))
        return self

    def stop(self) -> None:
        for sub in self.subscribers:
            sub.unregister()
        self.subscribers.clear()

    @staticmethod
    def _flat(msg, kind: str) -> dict:
        from erazem_geometry.transforms import yaw_from_quaternion

        p, a = msg.object_pose.position, msg.approaching_point_pose
        q = a.orientation
        return dict(
            type=msg.type or kind,
            id=msg.id,
            stamp=round(msg.header.stamp.to_sec(), 3),
            x=round(p.x, 4),
            y=round(p.y, 4),
            z=round(p.z, 4),
            approach_x=round(a.position.x, 4),
            approach_y=round(a.position.y, 4),
            approach_yaw=round(yaw_from_quaternion(q.x, q.y, q.z, q.w), 4),
            color=msg.color,
            face_label=msg.face_label,
            count=int(msg.detection_count),
        )

    def on_raw(self, msg, kind: str) -> None:
        self.raw.append(self._flat(msg, kind))

    def on_object(self, msg, kind: str) -> None:
        self.objects[msg.id] = self._flat(msg, kind)

    def on_truth(self, msg) -> None:
        p = msg.pose.pose.position
        if not self.path or math.hypot(p.x - self.path[-1][0], p.y - self.path[-1][1]) > 0.05:
            self.path.append((round(p.x, 3), round(p.y, 3)))


def launch_system(launch: Callable, world: str, start) -> None:
    """Simulator (with noise), localiser + planner and perception, against one master."""
    launch("launch/sim.launch", world=world, noise=True, real_time_factor=1)
    launch("launch/navigation.launch", initial_x=start.x, initial_y=start.y, initial_yaw=start.yaw)
    launch("launch/perception.launch", world=world)


def wait_for_system(timeout_s: float) -> None:
    """Until sim time runs, move_base answers and every detector and robustifier is subscribed."""
    import actionlib
    import rospy
    import tf2_ros
    from move_base_msgs.msg import MoveBaseAction

    deadline = time.monotonic() + timeout_s
    while rospy.get_time() <= 0.0:
        if time.monotonic() > deadline:
            raise TimeoutError("no /clock from the simulator")
        time.sleep(0.2)
    client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
    if not client.wait_for_server(rospy.Duration(max(1.0, deadline - time.monotonic()))):
        raise TimeoutError("move_base action server did not come up")
    tf_buffer = tf2_ros.Buffer()
    tf2_ros.TransformListener(tf_buffer)
    while not tf_buffer.can_transform("map", "base_footprint", rospy.Time(0)):
        if time.monotonic() > deadline:
            raise TimeoutError("no tf map -> base_footprint (localiser)")
        time.sleep(0.2)
    master = rospy.get_master()
    wanted = [f"/{kind}_detections_raw" for kind in TYPES]
    while time.monotonic() < deadline:
        _, _, state = master.getSystemState()
        subscribed = {topic for topic, nodes in state[1] if any("robustifier" in n for n in nodes)}
        published = {topic for topic, _ in state[0]}
        if set(wanted) <= subscribed and set(wanted) <= published:
            return
        time.sleep(0.5)
    raise TimeoutError(f"detectors/robustifiers not all up: wanted {wanted}")


def spin_in_place(speed: float) -> None:
    """One full turn on the spot, commanded on /cmd_vel in sim time."""
    import rospy
    from geometry_msgs.msg import Twist, Vector3

    pub = rospy.Publisher("/cmd_vel", Twist, queue_size=1)
    rate = rospy.Rate(10.0)
    end = rospy.get_time() + 2.0 * math.pi / speed
    while rospy.get_time() < end and not rospy.is_shutdown():
        pub.publish(Twist(angular=Vector3(0.0, 0.0, speed)))
        rate.sleep()
    pub.publish(Twist())


def drive_tour(tour, wall_budget_s: float, log=print) -> list[str]:
    """Visit every waypoint with move_base and turn a full circle there; returns a line per waypoint.

    A waypoint counts as visited once the true pose is within ARRIVAL_RADIUS of it
    (the tour only needs the view from there, not move_base's final alignment);
    an aborted goal is sent again up to GOAL_ATTEMPTS times.
    """
    import actionlib
    import rospy
    from actionlib_msgs.msg import GoalStatus
    from move_base_msgs.msg import MoveBaseAction, MoveBaseGoal
    from nav_msgs.msg import Odometry

    from erazem_geometry.transforms import quaternion_from_yaw

    true_xy = [float("nan"), float("nan")]

    def on_truth(msg) -> None:
        true_xy[0], true_xy[1] = msg.pose.pose.position.x, msg.pose.pose.position.y

    truth_sub = rospy.Subscriber("/sim/ground_truth", Odometry, on_truth, queue_size=1)
    client = actionlib.SimpleActionClient("move_base", MoveBaseAction)
    client.wait_for_server(rospy.Duration(10.0))
    started = time.monotonic()
    report = []
    for i, (x, y) in enumerate(tour):
        if time.monotonic() - started > wall_budget_s:
            report.append(f"waypoint {i} ({x}, {y}): skipped, wall budget spent")
            break
        nxt = tour[i + 1] if i + 1 < len(tour) else (x + 1.0, y)
        goal = MoveBaseGoal()
        goal.target_pose.header.frame_id = "map"
        goal.target_pose.pose.position.x, goal.target_pose.pose.position.y = x, y
        qx, qy, qz, qw = quaternion_from_yaw(math.atan2(nxt[1] - y, nxt[0] - x))
        o = goal.target_pose.pose.orientation
        o.x, o.y, o.z, o.w = qx, qy, qz, qw
        t0 = rospy.get_time()
        attempts = 1
        goal.target_pose.header.stamp = rospy.Time.now()
        client.send_goal(goal)
        while True:
            done = client.wait_for_result(rospy.Duration(0.5))
            state = client.get_state()
            if done and state == GoalStatus.SUCCEEDED:
                outcome = "reached"
                break
            if math.hypot(true_xy[0] - x, true_xy[1] - y) <= ARRIVAL_RADIUS:
                outcome = "near"
                break
            if rospy.get_time() - t0 > GOAL_TIMEOUT_S:
                outcome = "timed out"
                break
            if done and attempts < GOAL_ATTEMPTS:
                attempts += 1
                rospy.sleep(1.0)
                goal.target_pose.header.stamp = rospy.Time.now()
                client.send_goal(goal)
            elif done:
                outcome = f"failed (state {state})"
                break
        client.cancel_all_goals()
        line = (
            f"waypoint {i} ({x}, {y}): {outcome} after {rospy.get_time() - t0:.1f} s sim, "
            f"at ({true_xy[0]:.2f}, {true_xy[1]:.2f})"
        )
        spin_in_place(SPIN_SPEED)
        report.append(line)
        log(line)
    truth_sub.unregister()
    return report


def tour_for(world_name: str) -> list[tuple[float, float]]:
    """The default world's hand-made tour; elsewhere the exploration goals the robot itself would visit
    (movement.exploration on the world's map, config/exploration.yaml)."""
    if world_name == WORLD:
        return TOUR
    from erazem_ros.params import load_config
    from movement.exploration import ExplorationConfig, plan_exploration

    params = yaml.safe_load((ROOT / "catkin_ws/src/movement/config/exploration.yaml").read_text())
    world = load_world(world_name)
    plan = plan_exploration(
        world_occupancy(world), (world.robot.x, world.robot.y), load_config(ExplorationConfig, params)
    )
    return [(round(g.x, 2), round(g.y, 2)) for g in plan.goals]


def generated_world(seed: int) -> str:
    """worlds/gen_SEED.yaml, written by worlds/generate.py when it is not there; the world's name."""
    path = ROOT / "worlds" / f"gen_{seed}.yaml"
    if not path.exists():
        import subprocess

        subprocess.run(
            [sys.executable, str(ROOT / "worlds" / "generate.py"), "--seed", str(seed)], check=True
        )
    return path.stem


def live_drive(world: str = WORLD, wall_budget_s: float = 400.0) -> dict:
    """Start a private master and the whole perception system, drive the tour, return the recording."""
    import rospy
    from launcher import RosMaster

    master = RosMaster(sim_time=True).start()
    os.environ["ROS_MASTER_URI"] = master.uri
    os.environ["ROS_IP"] = "127.0.0.1"
    wall0 = time.monotonic()
    try:
        start = load_world(world).robot
        launch_system(master.roslaunch, world, start)
        rospy.init_node("bench_robustifier", anonymous=True, disable_signals=True)
        wait_for_system(180.0)
        recorder = DriveRecorder().start()
        sim0 = rospy.get_time()
        tour = tour_for(world)
        report = drive_tour(tour, wall_budget_s)
        time.sleep(3.0)
        recorder.stop()
        return dict(
            world=world,
            tour=tour,
            waypoints=report,
            sim_s=round(rospy.get_time() - sim0, 1),
            wall_s=round(time.monotonic() - wall0, 1),
            path=recorder.path,
            raw=recorder.raw,
            objects=list(recorder.objects.values()),
        )
    finally:
        rospy.signal_shutdown("bench finished")
        master.stop()


# ---- report -----------------------------------------------------------------
def print_table(title: str, scores: dict) -> None:
    print(f"\n{title}")
    head = (
        f"{'type':9s} {'present':>7s} {'seen':>5s} {'found':>5s} {'dup':>4s} {'FP':>4s} {'raw':>5s} "
        f"{'raw med/p90/max (m)':>21s} {'after med/max (m)':>18s} {'in tgt':>6s} {'labels':>6s} {'reach':>5s}"
    )
    print(head)
    for kind, s in scores.items():
        raw = "/".join(_fmt(s[k]) for k in ("raw_error_median_m", "raw_error_p90_m", "raw_error_max_m"))
        after = "/".join(_fmt(s[k]) for k in ("error_median_m", "error_max_m"))
        print(
            f"{kind:9s} {s['present']:7d} {s['seen']:5d} {s['found']:5d} {s['duplicates']:4d} "
            f"{len(s['false_positives']):4d} {s['raw_detections']:5d} {raw:>21s} {after:>18s} "
            f"{s['within_target']:6d} {s['labels_ok']:6d} {s['approaches_reachable']:5d}"
        )


def _fmt(value) -> str:
    return "-" if value is None else f"{value:.3f}"


def main() -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--replay", action="store_true", help="score the committed recording, no simulator")
    parser.add_argument(
        "--generated", type=int, help="drive worlds/gen_SEED.yaml instead of the default world"
    )
    args = parser.parse_args()
    world_name = generated_world(args.generated) if args.generated is not None else WORLD
    results = RESULTS if world_name == WORLD else RESULTS.with_name(f"robustifier_{world_name}.json")
    if args.replay:
        recording = json.loads(results.read_text())["recording"]
    else:
        recording = live_drive(world_name)
    world = load_world(recording["world"])
    truth = true_objects(recording["world"])
    grid = world_occupancy(world)
    start = (world.robot.x, world.robot.y)
    thresholds = {kind: cluster_params(kind).threshold for kind in TYPES}
    live = score(recording["raw"], recording["objects"], truth, grid, start, thresholds)
    robust = score(
        recording["raw"], replay(recording["raw"], grid, robust=True), truth, grid, start, thresholds
    )
    naive = score(
        recording["raw"], replay(recording["raw"], grid, robust=False), truth, grid, start, thresholds
    )
    noisy = with_depth_outliers(recording["raw"], OUTLIER_FRACTION, OUTLIER_SHIFT_M, OUTLIER_SEED)
    noisy_robust = score(noisy, replay(noisy, grid, robust=True), truth, grid, start, thresholds)
    noisy_naive = score(noisy, replay(noisy, grid, robust=False), truth, grid, start, thresholds)
    print(
        f"drive: {recording['sim_s']} s sim, {recording['wall_s']} s wall; "
        + "; ".join(recording["waypoints"])
    )
    print_table("live robustifier nodes (the drive's /*_detections)", live)
    print_table("replay: robustifier algorithm", robust)
    print_table("replay: the student team's plain running mean (no outlier rejection, no map check)", naive)
    stress = (
        f"{OUTLIER_FRACTION:.0%} of the detections {OUTLIER_SHIFT_M[0]}-{OUTLIER_SHIFT_M[1]} m off in depth"
    )
    print_table(f"stress replay ({stress}): robustifier algorithm", noisy_robust)
    print_table(f"stress replay ({stress}): plain running mean", noisy_naive)
    results.parent.mkdir(parents=True, exist_ok=True)
    results.write_text(
        json.dumps(
            {
                "live": live,
                "replay_robust": robust,
                "replay_running_mean": naive,
                "stress": stress,
                "stress_robust": noisy_robust,
                "stress_running_mean": noisy_naive,
                "recording": recording,
            },
            indent=1,
        )
    )
    print(f"\nwrote {results.relative_to(ROOT)}")
    misses = [
        f"{kind}: {s['found'] - s['within_target']} of {s['found']} off target, {len(s['false_positives'])} false,"
        f" {s['duplicates']} duplicates"
        for kind, s in live.items()
        if s["within_target"] < s["found"] or s["false_positives"] or s["duplicates"]
    ]
    print("live objects: " + ("; ".join(misses) if misses else f"all within target ({ACCURACY} m)"))
    return 1 if misses else 0


if __name__ == "__main__":
    sys.exit(main())
