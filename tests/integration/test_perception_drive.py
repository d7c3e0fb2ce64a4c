"""Perception end to end: simulator (with noise), localiser and planner, the three
detectors and the three robustifiers; the robot tours the default world and
turns a full circle in every room. Every face, ring and cylinder it saw must
come out as exactly one trusted object: no duplicates, no false positives,
within 10 cm of the truth (5 cm for cylinders), with the right colour or face
label and an approach point the robot can reach. rostest erazem_tests
perception_drive.test starts what bench_robustifier.launch_system starts."""

import sys
import time

import pytest

from erazem_world.loader import load_world
from erazem_world.maps import world_occupancy
from support import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "bench"))

import bench_robustifier as bench  # noqa: E402

pytestmark = pytest.mark.integration

WALL_BUDGET_S = 200.0  # for the tour itself; start-up and scoring come on top
MIN_SEEN = {"face": 3, "ring": 2, "cylinder": 2}  # the tour passes more than these; fewer means it broke


@pytest.fixture(scope="module")
def drive(ros_node):
    world = load_world(bench.WORLD)
    initial = [ros_node.get_param(f"/localiser/initial_pose_{k}") for k in "xya"]
    assert initial == pytest.approx([world.robot.x, world.robot.y, world.robot.yaw], abs=1e-3)
    bench.wait_for_system(120.0)
    recorder = bench.DriveRecorder().start()
    waypoints = bench.drive_tour(bench.TOUR, WALL_BUDGET_S)
    time.sleep(3.0)  # the last updates on their way
    recorder.stop()
    thresholds = {kind: bench.cluster_params(kind).threshold for kind in bench.TYPES}
    scores = bench.score(
        recorder.raw,
        list(recorder.objects.values()),
        bench.true_objects(bench.WORLD),
        world_occupancy(world),
        (world.robot.x, world.robot.y),
        thresholds,
    )
    bench.print_table(f"perception drive ({'; '.join(waypoints)})", scores)
    return scores


@pytest.mark.parametrize("kind", bench.TYPES)
def test_every_seen_object_is_one_accurate_true_positive(drive, kind):
    s = drive[kind]
    assert s["seen"] >= MIN_SEEN[kind], f"{kind}: the drive saw only {s['seen']} ({s['objects']})"
    assert s["missed_seen"] == [], f"{kind}: seen but never confirmed: {s['missed_seen']}"
    assert s["false_positives"] == [], f"{kind}: false positives {s['false_positives']}"
    assert s["duplicates"] == 0, f"{kind}: duplicates {s['objects']}"
    for name, entry in s["objects"].items():
        if not entry["found"]:
            continue
        assert entry["error_m"] <= bench.ACCURACY[kind], f"{kind} {name}: {entry['error_m']:.3f} m off"
        assert entry["label_ok"], f"{kind} {name}: labelled {entry['label']!r}"
        assert entry["approach_reachable"], f"{kind} {name}: approach point not reachable"
