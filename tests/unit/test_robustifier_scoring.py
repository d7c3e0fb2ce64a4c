"""The robustifier benchmark's scoring (used by the perception drive test): it must
count duplicates, false positives, misses and errors, or that test cannot fail."""

import math
import sys

from erazem_world.loader import load_world
from erazem_world.maps import world_occupancy
from support import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "bench"))

import bench_robustifier as bench  # noqa: E402


def flat(kind, x, y, obj_id="", color="", label="", approach=(0.8, -0.4), count=1):
    return dict(
        type=kind,
        id=obj_id,
        stamp=0.0,
        x=x,
        y=y,
        z=0.3,
        approach_x=approach[0],
        approach_y=approach[1],
        approach_yaw=0.0,
        color=color,
        face_label=label,
        count=count,
    )


def test_scoring_counts_duplicates_false_positives_misses_and_errors():
    world = load_world("default")
    truth = bench.true_objects("default")
    cylinders = [t for t in truth if t.kind == "cylinder"]
    red, black = cylinders[2], cylinders[4]
    assert (red.color, black.color) == ("red", "black")
    raw = [flat("cylinder", red.x + 0.02, red.y, color="red") for _ in range(5)]
    raw += [flat("cylinder", black.x, black.y + 0.01, color="black") for _ in range(5)]
    objects = [
        flat("cylinder", red.x + 0.03, red.y, "cylinder-1", "red", count=5),
        flat("cylinder", red.x - 0.2, red.y, "cylinder-2", "red", count=4),  # duplicate
        flat("cylinder", 2.5, 1.0, "cylinder-3", "green", count=4),  # nothing there
    ]
    scores = bench.score(
        raw,
        objects,
        truth,
        world_occupancy(world),
        (world.robot.x, world.robot.y),
        {"face": 4, "ring": 4, "cylinder": 4},
    )
    s = scores["cylinder"]
    assert s["present"] == 5 and s["seen"] == 2 and s["found"] == 1
    assert s["missed_seen"] == ["black"]
    assert s["duplicates"] == 1 and s["false_positives"] == ["cylinder-3"]
    entry = s["objects"]["red"]
    assert (
        math.isclose(entry["error_m"], 0.03, abs_tol=1e-6)
        and entry["label_ok"]
        and entry["approach_reachable"]
    )
    assert math.isclose(s["raw_error_median_m"], 0.015, abs_tol=1e-6)  # 5 x 2 cm, 5 x 1 cm
    assert scores["face"]["seen"] == 0 and scores["face"]["found"] == 0


def test_unreachable_approach_is_reported():
    world = load_world("default")
    truth = bench.true_objects("default")
    red = [t for t in truth if t.kind == "cylinder"][2]
    inside_wall = (3.0, 0.0)  # on the east outer wall
    objects = [flat("cylinder", red.x, red.y, "cylinder-1", "red", approach=inside_wall, count=5)]
    grid = world_occupancy(world)
    s = bench.score(
        [], objects, truth, grid, (world.robot.x, world.robot.y), {"face": 4, "ring": 4, "cylinder": 4}
    )
    assert s["cylinder"]["objects"]["red"]["approach_reachable"] is False
    assert s["cylinder"]["approaches_reachable"] == 0
