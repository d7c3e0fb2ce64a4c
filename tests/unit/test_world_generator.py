"""Generated worlds: deterministic, of the default world's kind, loadable, solvable, closed maps."""

import math
import subprocess
import sys

import numpy as np
import pytest
import yaml
from scipy import ndimage

from erazem_world import load_world, parse_world
from erazem_world.generator import generate_world_data
from erazem_world.maps import world_occupancy
from erazem_world.validation import brides, matches_preferences, robot_reachable_mask
from erazem_world.world import COLOURS, WORLDS_DIR
from support import REPO_ROOT

N_WORLDS = 100


def free_touches_outside(grid) -> bool:
    """True when a free cell has an 8-neighbour in the unknown outside (unknown joined to the map's edge).

    Closed pockets inside (a cube's interior, a cell between a turned cube and a wall) may touch free cells.
    """
    unknown = np.pad(grid.unknown_mask, 1, constant_values=True)
    regions, _ = ndimage.label(unknown, structure=np.ones((3, 3)))
    outside = np.isin(
        regions, np.unique(np.concatenate([regions[0], regions[-1], regions[:, 0], regions[:, -1]]))
    )
    outside &= unknown
    free = grid.free_mask
    rows, cols = free.shape
    touching = np.zeros_like(free)
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            touching |= outside[1 + dr : 1 + dr + rows, 1 + dc : 1 + dc + cols]
    return bool((free & touching).any())


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    folder = tmp_path_factory.mktemp("generated")
    worlds = []
    for seed in range(N_WORLDS):
        path = folder / f"gen_{seed}.yaml"
        data = generate_world_data(seed, path)
        worlds.append((seed, data, parse_world(data, path)))
    return worlds


def test_same_seed_same_world_and_seeds_differ():
    assert generate_world_data(7) == generate_world_data(7)
    assert generate_world_data(7)["walls"] != generate_world_data(8)["walls"]


def test_generated_worlds_are_solvable_with_both_loops(generated):
    for seed, _, world in generated:
        bride_ids = brides(world)
        assert bride_ids, f"seed {seed}: no woman finishes the task"
        gargamel = world.gargamel
        matching = [w for w in world.women if matches_preferences(world, w.id)]
        assert len(matching) >= 2, f"seed {seed}: fewer than two matching women"
        nearest = min(matching, key=lambda w: math.hypot(w.x - gargamel.x, w.y - gargamel.y))
        assert nearest.id not in bride_ids, f"seed {seed}: the first match met already finishes the task"
        bride = world.person(bride_ids[0])
        assert bride.favourite_colour in {c.colour for c in world.cylinders}
        assert bride.favourite_colour in {r.colour for r in world.rings}


def test_generated_worlds_are_of_the_default_kind(generated):
    for seed, _, world in generated:
        assert len(world.women) >= 5 and len(world.cylinders) >= 4 and len(world.rings) >= 4, seed
        ring_colours = [r.colour for r in world.rings]
        assert len(set(ring_colours)) == len(ring_colours) and set(ring_colours) <= set(COLOURS), seed
        assert all(c.radius == 0.12 and c.height == 0.45 for c in world.cylinders), seed
        assert any(abs(math.sin(2 * w.yaw)) > 0.5 for w in world.walls if w.length > 0.5), (
            f"{seed}: no diagonal"
        )
        assert all(w.height == 0.6 for w in world.walls), seed
        for ring in world.rings:
            assert ring.z == pytest.approx(0.6 + 0.11 + 0.085), seed
            gap = min(w.distance_to(ring.x, ring.y) for w in world.walls)
            on_cube = [w for w in world.walls if w.distance_to(ring.x, ring.y) < 1e-6]
            if on_cube:
                assert len(on_cube) == 1 and on_cube[0].length == on_cube[0].thickness == 0.2, seed
            else:  # 10 cm in front of a wall, or of a turned cube's farthest point (a corner off the ring's line)
                assert 0.1 - 1e-3 <= gap <= 0.15, (seed, ring, gap)
        for person in world.people:
            gap = min(w.distance_to(person.x, person.y) for w in world.walls)
            assert 0.01 <= gap <= 0.03 and person.z == 0.35, seed


def test_generated_worlds_have_room_and_closed_maps(generated):
    for seed, _, world in generated:
        grid = world_occupancy(world)
        assert not free_touches_outside(grid), f"seed {seed}: the reachable area is not closed"
        _, reachable, _, _ = robot_reachable_mask(world)
        area = reachable.sum() * grid.resolution**2
        assert area > 10.0, f"seed {seed}: only {area:.1f} m^2 reachable"


def test_generated_world_round_trips_through_yaml(generated, tmp_path):
    for seed, data, world in generated[:5]:
        path = tmp_path / f"gen_{seed}.yaml"
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        again = load_world(path)
        assert (again.walls, again.people, again.rings, again.cylinders) == (
            world.walls,
            world.people,
            world.rings,
            world.cylinders,
        )


def test_generate_script_writes_a_loadable_world(tmp_path):
    out = tmp_path / "gen_42.yaml"
    script = WORLDS_DIR / "generate.py"
    done = subprocess.run(
        [sys.executable, str(script), "--seed", "42", "--out", str(out)], capture_output=True
    )
    assert done.returncode == 0, done.stderr.decode()
    world = load_world(out)
    assert world.name == "gen_42" and brides(world)


def test_generated_worlds_have_thin_and_thick_walls_at_any_slant(generated):
    outer = np.array([world.walls[0].thickness for _, _, world in generated])
    assert outer.min() >= 0.05 and outer.max() <= 0.12
    assert (outer <= 0.07).sum() >= 15 and (outer >= 0.10).sum() >= 15, "thickness not drawn over 5-12 cm"
    slants, placements = [], {"on_cube": 0, "before_cube": 0, "before_wall": 0}
    for seed, _, world in generated:
        walls = [w for w in world.walls if not (w.length == w.thickness and w.length in (0.2, 0.3))]
        assert all(0.05 <= w.thickness <= world.walls[0].thickness + 1e-9 for w in walls), seed
        slants += [math.degrees(w.yaw) % 90.0 for w in walls if abs(math.sin(2 * w.yaw)) > 0.2]
        assert sum(abs(math.sin(2 * w.yaw)) > 0.5 for w in walls) >= 2, f"{seed}: fewer than two diagonals"
        for ring in world.rings:
            cube = [
                w
                for w in world.walls
                if w.length == w.thickness == 0.2 and w.distance_to(ring.x, ring.y) < 0.4
            ]
            on = any(w.distance_to(ring.x, ring.y) < 1e-6 for w in cube)
            placements["on_cube" if on else "before_cube" if cube else "before_wall"] += 1
    assert np.histogram(slants, bins=4, range=(15, 75))[0].min() > 0, "diagonals do not cover 15-75 deg"
    assert min(placements.values()) >= 50, placements
    cube_yaws = [
        math.degrees(w.yaw) % 90.0
        for _, _, world in generated
        for w in world.walls
        if w.length == w.thickness
    ]
    assert np.histogram(cube_yaws, bins=6, range=(0, 90))[0].min() > 0, "cubes do not stand at any yaw"


@pytest.mark.parametrize("path", sorted((REPO_ROOT / "tests/worlds").glob("gen_*.yaml")))
def test_committed_generated_worlds_are_what_the_generator_makes(path):
    """Tests and benchmarks drive these files (nav_wells.test); regenerate them when the generator changes."""
    seed = int(path.stem.split("_")[1])
    assert yaml.safe_load(path.read_text()) == generate_world_data(seed, path), (
        f"{path} is stale: worlds/generate.py --seed {seed} --out {path}"
    )
