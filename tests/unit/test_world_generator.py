"""Generated worlds: deterministic, of the default world's kind, loadable, solvable, closed maps."""

import math
import subprocess
import sys

import numpy as np
import pytest
import yaml

from erazem_world import load_world, parse_world
from erazem_world.generator import generate_world_data
from erazem_world.maps import world_occupancy
from erazem_world.validation import brides, matches_preferences, robot_reachable_mask
from erazem_world.world import COLOURS, WORLDS_DIR

N_WORLDS = 100


def free_touches_unknown(grid) -> bool:
    """True when a free cell has an unknown 8-neighbour or lies on the map's edge."""
    unknown = np.pad(grid.unknown_mask, 1, constant_values=True)
    free = grid.free_mask
    rows, cols = free.shape
    touching = np.zeros_like(free)
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            touching |= unknown[1 + dr : 1 + dr + rows, 1 + dc : 1 + dc + cols]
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
            cubes = [w for w in world.walls if w.distance_to(ring.x, ring.y) < 1e-6]
            assert len(cubes) == 1 and cubes[0].length == cubes[0].thickness == 0.2, seed
            assert ring.z == pytest.approx(0.6 + 0.11 + 0.085), seed
        for person in world.people:
            gap = min(w.distance_to(person.x, person.y) for w in world.walls)
            assert 0.01 <= gap <= 0.03 and person.z == 0.35, seed


def test_generated_worlds_have_room_and_closed_maps(generated):
    for seed, _, world in generated:
        grid = world_occupancy(world)
        assert not free_touches_unknown(grid), f"seed {seed}: the reachable area is not closed"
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
