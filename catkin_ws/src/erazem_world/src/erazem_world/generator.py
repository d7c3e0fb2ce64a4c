"""Random valid, always-solvable worlds of the default world's kind.

An outer box (5-7 x 4-5.5 m) is split into rooms: a dividing wall with two
doors, a wall with a door across one side, a partial wall on the other side,
a diagonal wall across one corner and a free-standing wall at a slant in open
floor; the whole plan is mirrored at random. Like the course's arena, walls
are thin or thick: the outer walls' thickness is drawn per world (5-12 cm),
every inner wall's between 5 cm and that. Faces and rings go on wall spots
that face free space: a ring floats over a cube standing against the wall at
any yaw, or about 10 cm in front of such a cube, or 10 cm in front of the bare
wall. Wells and obstacle cubes (any yaw) go into open floor, the robot into
free space. Who matches Gargamel, whom he
accepts and who will marry are drawn so the first match nearest to him fails
(he rejects her or she says no) and another one finishes the task. Every
candidate is validated by the loader; a rejected candidate is redrawn, so a
seed always gives the same valid world.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from erazem_world.loader import parse_world
from erazem_world.maps import world_occupancy
from erazem_world.validation import solvability_problems
from erazem_world.world import COLOURS, HAIR_COLOURS, HAIRSTYLES, Pose2D, Wall, World, WorldError

WALL_THICKNESS_M = (0.05, 0.12)
"""Range of the outer walls' thickness (drawn per world); inner walls are drawn from 0.05 to that."""
WALL_HEIGHT_M = 0.6
DOOR_WIDTH_M = (0.9, 1.1)
DOOR_MARGIN_M = 0.35
"""Least wall left between a door and a corner."""
RING_CUBE_M = 0.2
OBSTACLE_CUBE_M = 0.3
RING_Z_M = 0.6 + 0.11 + 0.085
"""Cube top + 11 cm gap + the ring's outer radius (rings in front of a face float as high)."""
RING_FLOAT_GAP_M = 0.1
"""A floating ring's centre lies this far in front of the face (cube or wall) it hangs before."""
RING_PLACEMENTS = ("on_cube", "before_cube", "before_wall")
CORNER_CUT_M = (0.7, 1.3)
"""Each leg of the diagonal corner wall: unequal legs give any slant between about 28 and 62 deg."""
FREE_WALL_LENGTH_M = (0.8, 1.3)
FREE_WALL_ROOM_M = 0.7
"""Free floor the free-standing wall keeps beyond its ends to every other wall (robot passes round)."""
FREE_WALL_MIN_SLANT_RAD = math.radians(15.0)
"""The free-standing wall is at least this far off both axes (a diagonal, not another divider)."""
FACE_Z_M = 0.35
FACE_OFFSET_M = 0.02
"""Picture in front of the wall surface."""
CYLINDER_RADIUS_M = 0.12
CYLINDER_HEIGHT_M = 0.45
SPOT_SPACING_M = 0.7
"""Least distance between two things on walls."""
SPOT_FRONT_CLEARANCE_M = 0.35
"""Room needed 0.6 m in front of a wall spot, where the robot will stand."""
FLOOR_CLEARANCE_M = 0.75
"""Least distance of a well or an obstacle cube from walls and other things."""
MAX_ATTEMPTS = 200


def _wall(x0: float, y0: float, x1: float, y1: float, thickness: float) -> Wall:
    return Wall(
        x=(x0 + x1) / 2,
        y=(y0 + y1) / 2,
        yaw=math.atan2(y1 - y0, x1 - x0),
        length=math.hypot(x1 - x0, y1 - y0),
        thickness=thickness,
        height=WALL_HEIGHT_M,
    )


def _with_doors(rng: np.random.Generator, a: float, b: float, doors: int) -> list[tuple[float, float]]:
    """Solid intervals of [a, b] after cutting `doors` random doors (evenly shared out)."""
    edges = np.linspace(a, b, doors + 1)
    solid, start = [], a
    for lo, hi in zip(edges[:-1], edges[1:]):
        width = rng.uniform(*DOOR_WIDTH_M)
        centre = rng.uniform(lo + DOOR_MARGIN_M + width / 2, hi - DOOR_MARGIN_M - width / 2)
        solid.append((start, centre - width / 2))
        start = centre + width / 2
    solid.append((start, b))
    return solid


def _floor_plan(rng: np.random.Generator) -> tuple[list[Wall], tuple[float, float]]:
    """The walls, and a point surely inside (the corner opposite the diagonal wall)."""
    width, height = rng.uniform(5.0, 7.0), rng.uniform(4.0, 5.5)
    outer = rng.uniform(*WALL_THICKNESS_M)
    hw, hh, ext = width / 2, height / 2, outer / 2
    split_x = rng.uniform(-hw + 2.2, hw - 2.4)
    split_y = rng.uniform(-hh + 1.8, hh - 1.8)
    partial_y = rng.uniform(-hh + 1.8, hh - 1.8)
    partial_len = rng.uniform(1.0, hw - split_x - 1.2)
    outer_segments = [
        (-hw - ext, hh, hw + ext, hh),
        (-hw - ext, -hh, hw + ext, -hh),
        (-hw, -hh - ext, -hw, hh + ext),
        (hw, -hh - ext, hw, hh + ext),
    ]
    inner_segments = [(hw, partial_y, hw - partial_len, partial_y)]
    lower = _with_doors(rng, -hh - ext, split_y, 1)
    upper = _with_doors(rng, split_y, hh + ext, 1)
    inner_segments += [(split_x, y0, split_x, y1) for y0, y1 in lower + upper]
    inner_segments += [(x0, split_y, x1, split_y) for x0, x1 in _with_doors(rng, -hw - ext, split_x, 1)]
    cut_x, cut_y = rng.uniform(*CORNER_CUT_M, size=2)
    cx, cy = rng.choice([-1.0, 1.0]), rng.choice([-1.0, 1.0])
    overshoot = 0.03
    inner_segments.append(
        (
            cx * (hw - cut_x - overshoot),
            cy * (hh + overshoot),
            cx * (hw + overshoot),
            cy * (hh - cut_y - overshoot),
        )
    )
    mx, my = rng.choice([-1.0, 1.0]), rng.choice([-1.0, 1.0])
    inside = (-cx * mx * (hw - 0.4), -cy * my * (hh - 0.4))
    walls = [_wall(mx * x0, my * y0, mx * x1, my * y1, outer) for x0, y0, x1, y1 in outer_segments]
    walls += [
        _wall(mx * x0, my * y0, mx * x1, my * y1, rng.uniform(WALL_THICKNESS_M[0], outer))
        for x0, y0, x1, y1 in inner_segments
    ]
    return walls, inside


def _free_standing_wall(rng: np.random.Generator, grid, thickness: float) -> Wall:
    """A slanted wall in open floor with room for the robot all round it (ValueError if none fits)."""
    length = rng.uniform(*FREE_WALL_LENGTH_M)
    rows, cols = np.nonzero(grid.free_mask & (grid.obstacle_distance >= length / 2 + FREE_WALL_ROOM_M))
    if len(rows) == 0:
        raise ValueError("no open floor for the free-standing wall")
    k = int(rng.integers(len(rows)))
    x, y = (float(v) for v in grid.cell_to_world(rows[k], cols[k]))
    yaw = (
        rng.uniform(FREE_WALL_MIN_SLANT_RAD, math.pi / 2 - FREE_WALL_MIN_SLANT_RAD)
        + rng.integers(2) * math.pi / 2
    )
    return Wall(x, y, float(yaw), float(length), float(thickness), WALL_HEIGHT_M)


def _wall_spots(walls: list[Wall], grid) -> list[tuple[float, float, float]]:
    """Points on wall surfaces (x, y, yaw looking into free space) with room in front."""
    spots = []
    for wall in walls:
        ux, uy = math.cos(wall.yaw), math.sin(wall.yaw)
        for side in (-1.0, 1.0):
            nx, ny = -uy * side, ux * side
            for t in np.arange(-wall.length / 2 + 0.3, wall.length / 2 - 0.3 + 1e-9, 0.1):
                sx = wall.x + t * ux + nx * wall.thickness / 2
                sy = wall.y + t * uy + ny * wall.thickness / 2
                if grid.clearance(sx + 0.6 * nx, sy + 0.6 * ny) < SPOT_FRONT_CLEARANCE_M:
                    continue
                if any(w.distance_to(sx + 0.05 * nx, sy + 0.05 * ny) < 0.3 for w in walls if w is not wall):
                    continue
                spots.append((sx, sy, math.atan2(ny, nx)))
    return spots


def _take_spots(rng: np.random.Generator, spots: list, count: int) -> list[tuple[float, float, float]]:
    chosen: list[tuple[float, float, float]] = []
    for index in rng.permutation(len(spots)):
        spot = spots[index]
        if all(math.hypot(spot[0] - c[0], spot[1] - c[1]) >= SPOT_SPACING_M for c in chosen):
            chosen.append(spot)
            if len(chosen) == count:
                return chosen
    raise ValueError("not enough wall spots")


def _floor_points(rng: np.random.Generator, grid, avoid: list[tuple[float, float]], count: int) -> list:
    rows, cols = np.nonzero(grid.free_mask & (grid.obstacle_distance >= FLOOR_CLEARANCE_M))
    points: list[tuple[float, float]] = []
    for index in rng.permutation(len(rows)):
        x, y = grid.cell_to_world(rows[index], cols[index])
        x, y = float(x), float(y)
        if all(math.hypot(x - ax, y - ay) >= FLOOR_CLEARANCE_M for ax, ay in avoid + points):
            points.append((x, y))
            if len(points) == count:
                return points
    raise ValueError("not enough open floor")


def _round(value: float) -> float:
    return round(float(value), 4)


def _candidate(rng: np.random.Generator, seed: int, name: str) -> dict:
    walls, inside = _floor_plan(rng)
    rough = World(name=name, path=Path("."), robot=Pose2D(*inside), walls=walls)
    inner_thickness = rng.uniform(WALL_THICKNESS_M[0], walls[0].thickness)
    walls.append(_free_standing_wall(rng, world_occupancy(rough), inner_thickness))
    grid = world_occupancy(World(name=name, path=Path("."), robot=Pose2D(*inside), walls=walls))
    n_women = int(rng.integers(5, 8))
    n_rings = int(rng.integers(4, 7))
    spots = _take_spots(rng, _wall_spots(walls, grid), 1 + n_women + n_rings)
    face_spots, ring_spots = spots[: 1 + n_women], spots[1 + n_women :]
    fronts = [(x + 0.6 * math.cos(a), y + 0.6 * math.sin(a)) for x, y, a in spots]
    n_cylinders = int(rng.integers(4, 6))
    n_obstacles = int(rng.integers(1, 3))
    floor = _floor_points(rng, grid, fronts, 1 + n_cylinders + n_obstacles)
    robot_xy, cylinder_xy, obstacle_xy = floor[0], floor[1 : 1 + n_cylinders], floor[1 + n_cylinders :]

    ring_colours = [str(c) for c in rng.choice(COLOURS, n_rings, replace=False)]
    bride_colour = ring_colours[0]
    others = [c for c in COLOURS if c != bride_colour]
    cylinder_colours = [bride_colour] + [str(c) for c in rng.choice(others, n_cylinders - 1, replace=False)]
    rng.shuffle(cylinder_colours)

    all_walls = list(walls)
    ring_entries = []
    for spot, colour in zip(ring_spots, ring_colours):
        (rx, ry), cube = _ring_and_cube(rng, spot, str(rng.choice(RING_PLACEMENTS)))
        if cube is not None:
            all_walls.append(cube)
        ring_entries.append({"colour": colour, "x": _round(rx), "y": _round(ry), "z": RING_Z_M})
    for x, y in obstacle_xy:
        all_walls.append(
            Wall(x, y, float(rng.uniform(-math.pi, math.pi)), OBSTACLE_CUBE_M, OBSTACLE_CUBE_M, 0.6)
        )

    people = _people(rng, seed, face_spots, bride_colour)
    return {
        "name": name,
        "robot": {
            "x": _round(robot_xy[0]),
            "y": _round(robot_xy[1]),
            "yaw": _round(rng.uniform(-math.pi, math.pi)),
        },
        "walls": [
            {
                "x": _round(w.x),
                "y": _round(w.y),
                "yaw": _round(w.yaw),
                "length": _round(w.length),
                "thickness": _round(w.thickness),
                "height": w.height,
            }
            for w in all_walls
        ],
        "people": people,
        "rings": ring_entries,
        "cylinders": [
            {
                "colour": c,
                "x": _round(x),
                "y": _round(y),
                "radius": CYLINDER_RADIUS_M,
                "height": CYLINDER_HEIGHT_M,
            }
            for (x, y), c in zip(cylinder_xy, cylinder_colours)
        ],
    }


def _ring_and_cube(
    rng: np.random.Generator, spot: tuple[float, float, float], placement: str
) -> tuple[tuple[float, float], Wall | None]:
    """Where a ring floats for a wall spot, and the cube it needs (None for a ring before the bare wall).

    The cube stands against the wall turned by up to 45 deg, touching it with an edge or a
    corner; the ring floats over its centre or `RING_FLOAT_GAP_M` in front of its farthest point.
    """
    x, y, normal = spot
    nx, ny = math.cos(normal), math.sin(normal)
    if placement == "before_wall":
        return (x + RING_FLOAT_GAP_M * nx, y + RING_FLOAT_GAP_M * ny), None
    turn = rng.uniform(-math.pi / 4, math.pi / 4)
    reach = RING_CUBE_M / 2 * (abs(math.cos(turn)) + abs(math.sin(turn)))
    cx, cy = x + reach * nx, y + reach * ny
    cube = Wall(cx, cy, normal + math.pi / 2 + turn, RING_CUBE_M, RING_CUBE_M, WALL_HEIGHT_M)
    if placement == "on_cube":
        return (cx, cy), cube
    out = 2 * reach + RING_FLOAT_GAP_M
    return (x + out * nx, y + out * ny), cube


def _people(rng: np.random.Generator, seed: int, spots: list, bride_colour: str) -> list[dict]:
    """Gargamel on the first spot, the women on the rest, with the story's roles drawn."""
    prefs = {"hair_colour": str(rng.choice(HAIR_COLOURS)), "hairstyle": str(rng.choice(HAIRSTYLES))}
    other_looks = [(c, s) for c in HAIR_COLOURS for s in HAIRSTYLES if (c, s) != tuple(prefs.values())]
    n_women = len(spots) - 1
    n_matching = int(rng.integers(2, min(3, n_women) + 1))
    poses = [_person_entry("", "", 0, spot)["pose"] for spot in spots]
    gx, gy = poses[0]["x"], poses[0]["y"]
    order = sorted(range(1, len(spots)), key=lambda k: math.hypot(poses[k]["x"] - gx, poses[k]["y"] - gy))
    nearest = order[0]
    matching = [nearest] + [int(k) for k in rng.permutation(order[1:])[: n_matching - 1]]
    bride = matching[1]
    likes = []
    women = []
    for k in range(1, len(spots)):
        if k in matching:
            hair = dict(prefs)
        else:
            colour, style = other_looks[int(rng.integers(len(other_looks)))]
            hair = {"hair_colour": colour, "hairstyle": style}
        will_marry = bool(rng.integers(2))
        liked = bool(rng.integers(2))
        favourite = str(rng.choice(COLOURS))
        if k == nearest:
            liked, will_marry = (False, True) if rng.integers(2) else (True, False)
        elif k == bride:
            liked, will_marry, favourite = True, True, bride_colour
        if k in matching and liked:
            likes.append(f"woman_{k}")
        women.append((k, hair, favourite, will_marry))
    people = [_person_entry("gargamel", "gargamel", seed * 100, spots[0])]
    people[0]["preferences"] = prefs
    people[0]["likes"] = likes
    for k, hair, favourite, will_marry in women:
        entry = _person_entry(f"woman_{k}", "woman", seed * 100 + k, spots[k], hair)
        entry.update(hair)
        entry["favourite_colour"] = favourite
        entry["will_marry"] = will_marry
        people.append(entry)
    return people


def _person_entry(pid: str, role: str, face_seed: int, spot: tuple, hair: dict | None = None) -> dict:
    x, y, yaw = spot
    return {
        "id": pid,
        "role": role,
        "face": {"generate": {"seed": int(face_seed), **(hair or {})}},
        "pose": {
            "x": _round(x + FACE_OFFSET_M * math.cos(yaw)),
            "y": _round(y + FACE_OFFSET_M * math.sin(yaw)),
            "z": FACE_Z_M,
            "yaw": _round(yaw),
        },
    }


def generate_world_data(seed: int, path: Path | None = None) -> dict:
    """The YAML data of a valid, solvable world for `seed` (deterministic)."""
    rng = np.random.default_rng(seed)
    name = f"gen_{seed}"
    path = Path(path) if path is not None else Path(f"{name}.yaml")
    last_error = ""
    for _ in range(MAX_ATTEMPTS):
        try:
            data = _candidate(rng, seed, name)
            world = parse_world(data, path)
        except (ValueError, WorldError) as exc:
            last_error = str(exc)
            continue
        if not solvability_problems(world):
            return data
    raise RuntimeError(f"no valid world for seed {seed} after {MAX_ATTEMPTS} attempts (last: {last_error})")
