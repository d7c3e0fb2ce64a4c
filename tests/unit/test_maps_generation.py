"""Static maps from worlds: walls rasterised exactly, inside free, outside unknown, map_server files."""

import math
import os
import time

import numpy as np
import pytest
import yaml

from erazem_world import load_world
from erazem_world.maps import MAPS_DIR, ensure_map, footprint_mask, map_cache_dir, world_occupancy, write_map
from erazem_world.world import Pose2D, Wall, World
from navigation.map_io import load_map_yaml


@pytest.fixture(scope="module")
def default_world():
    return load_world("default")


def cell_centres(grid):
    rows, cols = np.indices(grid.data.shape)
    return grid.cell_to_world(rows, cols)


def test_default_map_matches_its_walls(default_world):
    grid = world_occupancy(default_world)
    xs, ys = cell_centres(grid)
    distance = np.full(grid.data.shape, np.inf)
    for wall in default_world.walls:
        distance = np.minimum(distance, np.vectorize(wall.distance_to)(xs, ys))
    inside_a_wall = distance == 0.0
    assert inside_a_wall.sum() > 500
    assert grid.occupied_mask[inside_a_wall].all(), "a cell whose centre lies in a wall is not occupied"
    far = grid.occupied_mask & (distance > grid.resolution)
    assert not far.any(), f"{far.sum()} occupied cells lie more than one cell from every wall"


def test_default_map_inside_free_outside_unknown(default_world):
    grid = world_occupancy(default_world)
    assert grid.is_free(default_world.robot.x, default_world.robot.y)
    for x, y in [(-2.5, -2.0), (-2.5, 2.0), (1.0, 1.0), (2.5, -2.0)]:  # one point in every room
        assert grid.is_free(x, y), (x, y)
    for x, y in [(-3.3, 0.0), (0.0, 2.8), (2.85, 2.35)]:  # outside, and behind the diagonal wall
        row, col = grid.world_to_cell(x, y)
        assert grid.data[row, col] == -1, (x, y)
    row, col = grid.world_to_cell(-1.0, -2.3)  # inside a ring cube
    assert grid.data[row, col] == 100
    assert set(np.unique(grid.data)) == {-1, 0, 100}
    free_area = grid.free_mask.sum() * grid.resolution**2
    assert 25.0 < free_area < 30.5, free_area  # the 5.9 x 4.9 m inside less walls, cubes and the corner


def test_rotated_footprint_is_rasterised_exactly():
    wall = Wall(x=0.52, y=0.31, yaw=math.radians(30.0), length=1.0, thickness=0.1, height=0.6)
    resolution = 0.05
    mask = footprint_mask(wall, -1.0, -1.0, (40, 40), resolution)
    fine = 20  # sample every cell on a 20 x 20 sub-grid: occupied exactly when a sample falls inside
    offsets = (np.arange(fine) + 0.5) / fine * resolution
    rows, cols = np.indices(mask.shape)
    hit = np.zeros(mask.shape, bool)
    for ox in offsets:
        for oy in offsets:
            px, py = -1.0 + cols * resolution + ox, -1.0 + rows * resolution + oy
            c, s = math.cos(wall.yaw), math.sin(wall.yaw)
            along, across = (px - wall.x) * c + (py - wall.y) * s, -(px - wall.x) * s + (py - wall.y) * c
            hit |= (np.abs(along) <= wall.length / 2) & (np.abs(across) <= wall.thickness / 2)
    assert mask.sum() > 0
    assert not (hit & ~mask).any(), "a cell overlapping the wall was left free"
    false_cells = mask & ~hit
    assert false_cells.sum() <= 0.05 * mask.sum(), "cells only touching the wall's corners by a sliver"


def _face_offsets(mask: np.ndarray, wall: Wall, origin: float, resolution: float) -> np.ndarray:
    """Signed metres by which the mask's faces stand out of the wall's real faces, sampled along it."""
    c, s = math.cos(wall.yaw), math.sin(wall.yaw)
    offsets = []
    for t in np.linspace(-0.3 * wall.length, 0.3 * wall.length, 40):
        for side in (1.0, -1.0):
            steps = np.arange(0.0, 0.2, 0.001)  # walk out of the wall's centre along its normal
            xs = wall.x + c * t - s * side * steps
            ys = wall.y + s * t + c * side * steps
            cols = np.floor((xs - origin) / resolution).astype(int)
            rows = np.floor((ys - origin) / resolution).astype(int)
            outside = ~mask[rows, cols]
            offsets.append(steps[np.argmax(outside)] - wall.thickness / 2)
    return np.array(offsets)


@pytest.mark.parametrize("seed", range(6))
def test_centre_rule_faces_are_where_the_walls_are_and_the_overlap_rule_is_fatter(seed):
    """A map's wall faces against the real ones, for walls at random positions and angles: the
    centre rule is within half a cell and unbiased; the overlap rule stands out by ~a half cell."""
    rng = np.random.default_rng(seed)
    resolution = 0.05
    centre_offsets, overlap_offsets = [], []
    for _ in range(8):
        wall = Wall(
            x=float(rng.uniform(-0.3, 0.3)),
            y=float(rng.uniform(-0.3, 0.3)),
            yaw=float(rng.uniform(0, math.pi)),
            length=1.0,
            thickness=float(rng.uniform(0.05, 0.12)),
            height=0.6,
        )
        for rule, out in (("centre", centre_offsets), ("overlap", overlap_offsets)):
            mask = footprint_mask(wall, -1.0, -1.0, (40, 40), resolution, rule)
            out.extend(_face_offsets(mask, wall, -1.0, resolution))
    centre, overlap = np.array(centre_offsets), np.array(overlap_offsets)
    # a stair-stepped face of a slanted wall lies up to (|cos| + |sin|) / 2 cells off along its normal
    assert abs(centre.mean()) < 0.15 * resolution and np.abs(centre).max() <= resolution, (
        centre.mean(),
        centre.max(),
    )
    assert overlap.mean() > 0.4 * resolution  # what the localiser used to see: every wall too thick


def test_a_wall_thinner_than_a_cell_has_no_gap_under_the_centre_rule():
    from scipy import ndimage

    # the last: its centre line lies on a cell edge, so no cell centre is inside it
    for yaw_deg, y in (
        (0.0, -0.021),
        (17.0, -0.021),
        (30.0, -0.021),
        (45.0, -0.021),
        (71.0, -0.021),
        (0.0, 0.0),
    ):
        wall = Wall(x=0.013, y=y, yaw=math.radians(yaw_deg), length=3.0, thickness=0.02, height=0.6)
        mask = footprint_mask(wall, -1.0, -1.0, (40, 40), 0.05, "centre")
        _, regions = ndimage.label(~mask)  # 4-connected: free space on either side stays apart
        assert regions == 2, f"{yaw_deg} deg: the wall leaks"
    with pytest.raises(ValueError, match="rule"):
        footprint_mask(wall, -1.0, -1.0, (40, 40), 0.05, "nearest")


def test_map_files_follow_map_server_conventions(default_world, tmp_path):
    path = write_map(default_world, tmp_path)
    spec = yaml.safe_load(path.read_text())
    assert spec["image"] == "default.pgm" and spec["resolution"] == 0.05 and spec["negate"] == 0
    assert (spec["occupied_thresh"], spec["free_thresh"]) == (0.65, 0.196)
    assert len(spec["origin"]) == 3 and spec["origin"][2] == 0.0
    raw = (tmp_path / "default.pgm").read_bytes()
    assert raw.startswith(b"P5\n")
    assert set(np.unique(np.frombuffer(raw.split(b"\n255\n", 1)[1], np.uint8))) == {0, 205, 254}
    grid = world_occupancy(default_world)
    loaded = load_map_yaml(path)
    assert np.array_equal(loaded.data, grid.data)
    assert (loaded.origin_x, loaded.origin_y) == pytest.approx((grid.origin_x, grid.origin_y))


def test_committed_default_map_is_up_to_date(default_world):
    committed = load_map_yaml(MAPS_DIR / "default.yaml")
    assert np.array_equal(committed.data, world_occupancy(default_world).data)


def test_ensure_map_regenerates_only_when_the_world_is_newer(tmp_path):
    source = load_world("default").path.read_text()
    world_path = tmp_path / "flat.yaml"
    world_path.write_text(source.replace("name: default", "name: flat"))
    maps = tmp_path / "maps"
    first = ensure_map(load_world(world_path), maps)
    stamp = first.stat().st_mtime_ns
    assert ensure_map(load_world(world_path), maps).stat().st_mtime_ns == stamp
    later = time.time() + 5
    os.utime(world_path, (later, later))
    assert ensure_map(load_world(world_path), maps).stat().st_mtime_ns != stamp


def test_open_world_map_has_only_its_wall_occupied():
    world = World(
        "open", MAPS_DIR / "open.yaml", Pose2D(0.0, 0.0), walls=[Wall(1.0, 0.0, 0.3, 1.0, 0.1, 0.6)]
    )
    grid = world_occupancy(world)
    cells = grid.occupied_mask.sum()
    assert 1.0 * 0.1 / 0.05**2 <= cells <= 1.1 * 0.2 / 0.05**2, cells
    assert grid.data[grid.world_to_cell(1.0, 0.0)] == 100
    assert grid.is_free(0.0, 0.0)
    assert not grid.unknown_mask.any(), "nothing is closed off in an open world"


def test_maps_of_worlds_outside_the_repository_go_to_a_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    default = load_world("default")
    assert map_cache_dir(default) == MAPS_DIR
    copies = []
    for folder in ("a", "b"):
        (tmp_path / folder).mkdir()
        path = tmp_path / folder / "default.yaml"
        path.write_text(default.path.read_text())
        copies.append(ensure_map(load_world(path)))
    assert copies[0] != copies[1] and all(str(tmp_path / "cache") in str(p) for p in copies)
    assert all(p.exists() and p.with_suffix(".pgm").exists() for p in copies)


def test_the_localisers_map_is_the_same_walls_at_2_5_cm(default_world, tmp_path):
    from erazem_world.maps import LOCALISATION_MAP_RESOLUTION_M, map_stem

    assert map_stem(default_world) == "default"
    assert map_stem(default_world, LOCALISATION_MAP_RESOLUTION_M) == "default_25mm"
    path = ensure_map(default_world, tmp_path, LOCALISATION_MAP_RESOLUTION_M)
    spec = yaml.safe_load(path.read_text())
    assert path.name == "default_25mm.yaml" and spec["image"] == "default_25mm.pgm"
    assert spec["resolution"] == 0.025
    fine, coarse = load_map_yaml(path), load_map_yaml(write_map(default_world, tmp_path))
    # the same walls: 4 x the cells, and every fine wall cell inside a coarse wall cell or beside one
    assert 3.5 < fine.occupied_mask.sum() / coarse.occupied_mask.sum() < 4.5
    rows, cols = np.nonzero(fine.occupied_mask)
    xs, ys = fine.cell_to_world(rows, cols)
    assert (coarse.obstacle_distance[coarse.world_to_cell(xs, ys)] <= 0.05).all()
    committed = load_map_yaml(MAPS_DIR / "default_25mm.yaml")
    assert np.array_equal(committed.data, fine.data), "maps/default_25mm is stale: run make maps"
    with pytest.raises(ValueError, match="resolution"):
        write_map(default_world, tmp_path, 0.0)
