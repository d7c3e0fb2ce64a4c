"""The generator's hard cases: every named feature can be asked for, shows in the world's geometry or
people, and the world stays valid (the loader's checks: faces on walls, nothing inside walls, every
face, ring and well approachable) and solvable; without features a seed gives the world it always gave."""

import math

import pytest

from erazem_world import load_world, parse_world
from erazem_world.generator import FEATURES, chosen_features, generate_world_data, write_world
from erazem_world.validation import brides, solvability_problems
from erazem_world.world import WORLDS_DIR

SEEDS = (2000, 2001, 2002)  # not the tests' 1-42 nor the sweep's 1021-1070


def _is_cube(wall) -> bool:
    return abs(wall.length - wall.thickness) < 1e-6 and wall.length in (0.2, 0.3)


def _slanted(wall) -> bool:
    return wall.length > 0.5 and abs(math.sin(2 * wall.yaw)) > 0.5


def _stub(wall) -> bool:
    return not _is_cube(wall) and 0.6 - 1e-6 <= wall.length <= 0.8 + 1e-6


def _corner_or_beside_block(world, ring) -> bool:
    """Two walls or blocks within 0.6 m of the ring: the one it hangs on and one beside it."""
    return sum(w.distance_to(ring.x, ring.y) < 0.6 for w in world.walls if w.length != 0.2) >= 2


TRAITS = {
    "corner_objects": lambda w: any(_corner_or_beside_block(w, r) for r in w.rings),
    "wells_near_walls": lambda w: any(
        0.3 - 0.01 <= min(wall.distance_to(c.x, c.y) for wall in w.walls) - c.radius <= 0.5 + 0.01
        for c in w.cylinders
        if c.colour == w.person(brides(w)[0]).favourite_colour
    ),
    "rings_before_blocks": lambda w: (
        sum(
            any(
                wall.length == 0.2 and 0.19 <= math.hypot(wall.x - r.x, wall.y - r.y) <= 0.25
                for wall in w.walls
            )
            for r in w.rings
        )
        >= len(w.rings) - 1
    ),
    "long_narrow": lambda w: (
        max(abs(wall.x) for wall in w.walls[:4]) >= 4.5 and max(abs(wall.y) for wall in w.walls[:4]) <= 1.9
    ),
    "diagonal_walls": lambda w: sum(_slanted(wall) for wall in w.walls) >= 3,
    "wall_stubs": lambda w: sum(_stub(wall) for wall in w.walls) >= 2,
    "blocks_on_walls": lambda w: (
        sum(
            wall.length == 0.3
            and any(o.distance_to(wall.x, wall.y) < 0.151 for o in w.walls if not _is_cube(o))
            for wall in w.walls
        )
        >= 2
    ),
    "photo_faces": lambda w: (
        w.gargamel.face.image is not None and sum(p.face.image is not None for p in w.women) >= 3
    ),
    "faces_on_stubs_and_diagonals": lambda w: (lambda nearest: _stub(nearest) or _slanted(nearest))(
        min(w.walls, key=lambda wall: wall.distance_to(w.gargamel.x, w.gargamel.y))
    ),
    "crowd": lambda w: len(w.people) == 8,
    "l_shaped": lambda w: any(wall.length >= 1.2 and wall.thickness >= 1.0 for wall in w.walls),
}


def test_every_feature_has_a_check():
    assert set(TRAITS) == set(FEATURES)


@pytest.mark.parametrize("feature", FEATURES)
def test_each_feature_is_made_and_the_world_stays_valid_and_solvable(feature, tmp_path):
    for seed in SEEDS:
        path = tmp_path / f"gen_{seed}.yaml"
        data = generate_world_data(seed, path, [feature])
        assert data["features"] == [feature]
        write_world(data, path)  # photographs are copied beside it
        world = load_world(path)  # the loader's validation: on walls, not inside them, approachable
        assert TRAITS[feature](world), f"seed {seed}: {feature} is not in the world"
        assert not solvability_problems(world) and brides(world), f"seed {seed} with {feature}"


def test_without_features_a_seed_gives_the_world_it_always_gave():
    """No feature asked: the same data as an empty list, no `features` key, the same random draws
    (tests/unit/test_world_generator.py checks the committed gen_N worlds against it)."""
    data = generate_world_data(3)
    assert "features" not in data
    assert data == generate_world_data(3, None, [])
    assert chosen_features(3, None) == frozenset()


def test_an_unknown_feature_is_named():
    with pytest.raises(ValueError, match="corridors"):
        generate_world_data(2000, None, ["corridors"])


def test_all_features_at_once_still_give_a_valid_world(tmp_path):
    path = tmp_path / "gen_2003.yaml"
    data = generate_world_data(2003, path, [f for f in FEATURES if f != "long_narrow"])
    write_world(data, path)
    world = load_world(path)
    assert not solvability_problems(world)
    assert all(TRAITS[f](world) for f in data["features"]), [
        f for f in data["features"] if not TRAITS[f](world)
    ]


def test_the_loader_refuses_a_features_key_that_is_not_a_list_of_names(tmp_path):
    data = generate_world_data(2000, tmp_path / "w.yaml", ["crowd"])
    data["features"] = "crowd"
    with pytest.raises(ValueError, match="features"):
        parse_world(data, tmp_path / "w.yaml")


@pytest.mark.parametrize("seed", (7, 17, 20, 25, 28, 29))  # seeds whose drawn worlds once hid such gaps
def test_what_the_validator_calls_reachable_the_planner_can_reach(seed):
    """The planner's costmap (wells as the live obstacles its camera makes of them) connects every
    cell the validator counts as reachable to the start: no well 0.45 m from a wall that the
    validator lets through and the planner cannot pass."""
    import numpy as np
    from scipy import ndimage

    from erazem_world.validation import robot_reachable_mask
    from navigation.costmap import Costmap, CostmapConfig

    world = parse_world(generate_world_data(seed, None, features="draw"), WORLDS_DIR / f"gen_{seed}.yaml")
    grid, reachable, xs, ys = robot_reachable_mask(world)
    costmap = Costmap(grid, CostmapConfig())
    for well in world.cylinders:
        costmap.live |= np.hypot(xs - well.x, ys - well.y) <= well.radius
    costmap.refresh()
    regions, _ = ndimage.label(costmap.traversable(), structure=np.ones((3, 3), dtype=bool))
    start = regions[grid.world_to_cell(world.robot.x, world.robot.y)]
    cut_off = reachable & (regions != start)
    assert start > 0 and not cut_off.any(), (
        f"gen_{seed}: {cut_off.sum()} reachable cells the planner cannot reach,"
        f" around ({xs[cut_off].mean():.2f}, {ys[cut_off].mean():.2f})"
    )


def test_a_woman_gargamel_accepts_without_a_well_of_her_colour_makes_the_world_unsolvable():
    """gen_1021 (before): woman_2 fits, Gargamel accepts her, she likes red, and there was no red
    well. Met first, she is the one the robot must toss a coin for: it toured twice and failed."""
    import yaml

    data = yaml.safe_load((WORLDS_DIR / "default.yaml").read_text())
    assert not solvability_problems(parse_world(data, WORLDS_DIR / "default.yaml"))
    data["cylinders"] = [c for c in data["cylinders"] if c["colour"] != "red"]  # woman_2 likes red
    problems = solvability_problems(parse_world(data, WORLDS_DIR / "default.yaml"))
    assert problems == ["woman_2: Gargamel accepts her but there is no well of her colour (red)"]
