"""bench/bench_detectability.py without the simulator: its table and envelope, and which views are clear."""

import sys
from types import SimpleNamespace

import numpy as np

from erazem_geometry.grid import OccupancyGrid
from support import REPO_ROOT

sys.path.insert(0, str(REPO_ROOT / "bench"))
import bench_detectability as bench  # noqa: E402


def cell(views, detected, named=0, boxes=()):
    return {"views": views, "detected": detected, "named": named, "boxes": list(boxes)}


def test_the_envelope_is_the_head_on_ranges_and_the_widest_angle_all_of_them_still_detect():
    counts = {
        ("face", 1.0, 0.0): cell(10, 10, 10, [80]),
        ("face", 2.0, 0.0): cell(10, 9, 9, [40]),
        ("face", 3.0, 0.0): cell(10, 2),  # too far
        ("face", 1.0, 30.0): cell(10, 8, 8),
        ("face", 2.0, 30.0): cell(10, 6, 6),
        ("face", 1.0, 60.0): cell(10, 9, 1),  # only near: 60 deg is not in the envelope
        ("face", 2.0, 60.0): cell(10, 1),
    }
    kinds = bench.table(counts, threshold=4)
    face = kinds["face"]
    assert face["envelope"] == {"min_range_m": 1.0, "max_range_m": 2.0, "max_angle_deg": 30.0}
    near = next(r for r in face["rows"] if (r["range_m"], r["angle_deg"]) == (1.0, 60.0))
    assert near["detected"] == 0.9 and near["named_right"] == round(1 / 9, 3)
    assert near["frames_to_trust"] == round(4 / 0.9, 1)
    head_on = next(r for r in face["rows"] if (r["range_m"], r["angle_deg"]) == (1.0, 0.0))
    assert head_on["face_box_px"] == 80
    assert kinds["ring"]["envelope"]["max_range_m"] is None  # nothing measured


def test_a_view_through_a_wall_or_past_another_well_is_not_clear():
    data = np.zeros((60, 60), dtype=np.int8)
    data[:, 30] = 100  # a wall along x = 1.5 m
    grid = OccupancyGrid(data=data, resolution=0.05, origin_x=0.0, origin_y=0.0)
    well = SimpleNamespace(x=1.0, y=2.0, radius=0.15)
    world = SimpleNamespace(cylinders=[well])
    face = bench.Target("face", "anna", 1.45, 1.0, 1.2, np.pi)
    assert bench.view_is_clear(grid, world, face, 0.5, 1.0, (0.6, 1.0))
    assert not bench.view_is_clear(grid, world, face, 2.2, 1.0, (2.1, 1.0))  # from behind the wall
    behind_the_well = bench.Target("face", "anna", 1.45, 2.0, 1.2, np.pi)
    assert not bench.view_is_clear(grid, world, behind_the_well, 0.4, 2.0, (0.5, 2.0))
    assert bench.view_is_clear(
        grid, world, bench.Target("well", "red", 1.0, 2.0, 0.2, None, 0.15), 0.3, 2.0, (0.4, 2.0)
    )
