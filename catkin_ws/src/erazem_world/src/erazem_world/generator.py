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

Hard cases come as named features (`FEATURES`, docs/worlds.md), asked for by name or drawn
per seed (`features="draw"`, from a random stream of their own); the world's data lists them
under `features:` (the loader accepts the key, the robot never reads it). Without features a
seed gives the world it always gave, so the tests' gen_1..gen_42 stay as they are.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import yaml

from erazem_world.loader import parse_world
from erazem_world.maps import world_occupancy
from erazem_world.validation import solvability_problems
from erazem_world.world import COLOURS, HAIR_COLOURS, HAIRSTYLES, WORLDS_DIR, Pose2D, Wall, World, WorldError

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

FEATURES = (
    "corner_objects",  # the bride's ring or its neighbour in a corner (0.25-0.5 m from a side wall) or beside a block
    "wells_near_walls",  # one or two wells, the bride's among them, 0.3-0.5 m from a wall or block
    "rings_before_blocks",  # every other ring floats in front of a cube
    "long_narrow",  # an 8-10 x 3-3.5 m arena: a long corridor along rooms
    "diagonal_walls",  # one or two more diagonal walls across outer corners, at any slant
    "wall_stubs",  # two or three short wall pieces (0.6-0.8 m) standing out of the outer walls
    "blocks_on_walls",  # the obstacle cubes flush against walls, one or two more besides
    "photo_faces",  # photographs (worlds/faces_real/) for Gargamel and some women
    "faces_on_stubs_and_diagonals",  # Gargamel hangs on a wall stub or a diagonal wall
    "crowd",  # eight people: Gargamel and seven women
    "l_shaped",  # a block fills one outer corner, 1.2-1.8 x 1.0-1.5 m: the arena's outline is an L
)
FEATURE_SHARE = 0.4
"""Each feature's chance in a world with drawn features (at least two are always drawn)."""
FEATURE_STREAM = 36
"""Drawn features come from the random stream (seed, FEATURE_STREAM), not the world's own."""
STUB_LENGTH_M = (0.6, 0.8)
CORNER_SIDE_GAP_M = (0.25, 0.5)
"""A corner spot: this far from the side wall (wall or block) beside it."""
CORNER_FRONT_CLEARANCE_M = 0.25
WELL_WALL_GAP_M = (0.3, 0.5)
"""wells_near_walls: gap between the well's side and the nearest wall or block surface."""
BESIDE_BLOCK_GAP_M = (0.1, 0.25)
"""corner_objects: gap along the wall between a ring's spot and the block flush beside it."""
PHOTO_HAIR = {  # worlds/faces_real/ photographs and their hair, read by eye (as worlds/photos.yaml)
    "person_1.jpg": ("dark", "short"),
    "person_2.jpg": ("dark", "long"),
    "person_3.jpg": ("dark", "long"),
    "person_4.jpg": ("bright", "long"),
    "person_5.jpg": ("dark", "long"),
}
PHOTO_GARGAMEL = "person_6.jpg"
PHOTO_FOLDER = "faces_real"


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


def _wall_spots(
    walls: list[Wall],
    grid,
    others: list[Wall] | None = None,
    side_gap_m: float = 0.3,
    front_clearance_m: float = SPOT_FRONT_CLEARANCE_M,
) -> list[tuple[float, float, float]]:
    """Points on the surfaces of `walls` (x, y, yaw looking into free space) with room in front,
    `side_gap_m` from every other wall of `others` (default: `walls`)."""
    others = walls if others is None else others
    spots = []
    for wall in walls:
        ux, uy = math.cos(wall.yaw), math.sin(wall.yaw)
        for side in (-1.0, 1.0):
            nx, ny = -uy * side, ux * side
            for t in np.arange(-wall.length / 2 + 0.3, wall.length / 2 - 0.3 + 1e-9, 0.1):
                sx = wall.x + t * ux + nx * wall.thickness / 2
                sy = wall.y + t * uy + ny * wall.thickness / 2
                if grid.clearance(sx + 0.6 * nx, sy + 0.6 * ny) < front_clearance_m:
                    continue
                if any(
                    w.distance_to(sx + 0.05 * nx, sy + 0.05 * ny) < side_gap_m
                    for w in others
                    if w is not wall
                ):
                    continue
                spots.append((sx, sy, math.atan2(ny, nx)))
    return spots


def _take_spots(
    rng: np.random.Generator, spots: list, count: int, taken: tuple = ()
) -> list[tuple[float, float, float]]:
    """`count` random spots `SPOT_SPACING_M` apart from each other and from the `taken` ones."""
    chosen: list[tuple[float, float, float]] = []
    for index in rng.permutation(len(spots)):
        spot = spots[index]
        if all(math.hypot(spot[0] - c[0], spot[1] - c[1]) >= SPOT_SPACING_M for c in [*taken, *chosen]):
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


def _candidate(
    rng: np.random.Generator, seed: int, name: str, features: frozenset[str] = frozenset()
) -> dict:
    long_narrow = "long_narrow" in features
    walls, inside = _long_floor_plan(rng) if long_narrow else _floor_plan(rng)
    outer = walls[0].thickness
    if "l_shaped" in features:
        walls.append(_corner_notch(rng, walls, inside))
    if "diagonal_walls" in features:
        walls += _corner_diagonals(rng, walls, int(rng.integers(1, 3)))
    stubs = []
    if features & {"wall_stubs", "faces_on_stubs_and_diagonals"}:
        stubs = _wall_stubs(rng, walls, int(rng.integers(2, 4)))
        walls += stubs
    rough = World(name=name, path=Path("."), robot=Pose2D(*inside), walls=walls)
    inner_thickness = rng.uniform(WALL_THICKNESS_M[0], outer)
    if not long_narrow:  # the long arena's rooms are too narrow for a wall standing free
        walls.append(_free_standing_wall(rng, world_occupancy(rough), inner_thickness))
    grid = world_occupancy(World(name=name, path=Path("."), robot=Pose2D(*inside), walls=walls))
    n_women = 7 if "crowd" in features else int(rng.integers(5, 8))
    n_rings = int(rng.integers(4, 7))
    corner, special = [], []
    if "corner_objects" in features:
        corner = _take_spots(rng, _corner_spots(walls, grid), 1)
    if "faces_on_stubs_and_diagonals" in features:
        slanted = [w for w in walls if w.length > 0.5 and abs(math.sin(2 * w.yaw)) > 0.5]
        special = _take_spots(rng, _wall_spots(stubs + slanted, grid, others=walls), 1, taken=corner)
    spots = _take_spots(
        rng, _wall_spots(walls, grid), 1 + n_women + n_rings - len(corner) - len(special), corner + special
    )
    split = 1 + n_women - len(special)
    # Gargamel first: on the stub or diagonal, the face the robot must find and visit twice
    face_spots, ring_spots = special + spots[:split], corner + spots[split:]
    beside_block = ring_spots[1] if corner else None
    if corner and rng.integers(2):  # the bride's ring (the first) in the corner or beside the block
        ring_spots[0], ring_spots[1] = ring_spots[1], ring_spots[0]
    fronts = [(x + 0.6 * math.cos(a), y + 0.6 * math.sin(a)) for x, y, a in face_spots + ring_spots]
    n_cylinders = int(rng.integers(4, 6))
    n_obstacles = int(rng.integers(1, 3))
    block_spots = []
    if "blocks_on_walls" in features:
        block_spots = _take_spots(
            rng, _wall_spots(walls, grid), n_obstacles + int(rng.integers(1, 3)), face_spots + ring_spots
        )
        fronts += [(x + 0.5 * math.cos(a), y + 0.5 * math.sin(a)) for x, y, a in block_spots]
    n_near = int(rng.integers(1, 3)) if "wells_near_walls" in features else 0
    n_floor_obstacles = 0 if block_spots else n_obstacles
    floor = _floor_points(rng, grid, fronts, 1 + n_cylinders - n_near + n_floor_obstacles)
    robot_xy, cylinder_xy = floor[0], floor[1 : 1 + n_cylinders - n_near]
    obstacle_xy = floor[1 + n_cylinders - n_near :]

    ring_colours = [str(c) for c in rng.choice(COLOURS, n_rings, replace=False)]
    bride_colour = ring_colours[0]
    others = [c for c in COLOURS if c != bride_colour]
    cylinder_colours = [bride_colour] + [str(c) for c in rng.choice(others, n_cylinders - 1, replace=False)]
    rng.shuffle(cylinder_colours)
    if n_near:  # the bride's well is one of those near a wall (they come last): the robot must toss into it
        k = cylinder_colours.index(bride_colour)
        cylinder_colours[k], cylinder_colours[-1] = cylinder_colours[-1], cylinder_colours[k]

    all_walls = list(walls)
    ring_entries = []
    for spot, colour in zip(ring_spots, ring_colours):
        placement = str(rng.choice(RING_PLACEMENTS))
        if "rings_before_blocks" in features and spot not in corner:
            placement = "before_cube"
        (rx, ry), cube = _ring_and_cube(rng, spot, placement)
        if cube is not None:
            all_walls.append(cube)
        if spot is beside_block:
            all_walls.append(_block_beside(rng, spot, cube))
        ring_entries.append({"colour": colour, "x": _round(rx), "y": _round(ry), "z": RING_Z_M})
    for x, y in obstacle_xy:
        all_walls.append(
            Wall(x, y, float(rng.uniform(-math.pi, math.pi)), OBSTACLE_CUBE_M, OBSTACLE_CUBE_M, 0.6)
        )
    for x, y, normal in block_spots:
        reach = OBSTACLE_CUBE_M / 2
        all_walls.append(
            Wall(
                x + reach * math.cos(normal),
                y + reach * math.sin(normal),
                normal,
                OBSTACLE_CUBE_M,
                OBSTACLE_CUBE_M,
                0.6,
            )
        )
    if n_near:
        cylinder_xy = cylinder_xy + _near_wall_points(rng, grid, all_walls, fronts + floor, n_near)

    people = _people(rng, seed, face_spots, bride_colour, photos="photo_faces" in features)
    data = {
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
    if features:
        data["features"] = sorted(features)
    return data


def _long_floor_plan(rng: np.random.Generator) -> tuple[list[Wall], tuple[float, float]]:
    """long_narrow: an outer box 9-11 x 3.4-3.8 m; a corridor 1.0-1.2 m wide along one long side,
    three rooms beside it (solid walls between them), each with a door to the corridor, and a
    diagonal wall across one room's outer corner. Walls, and a point surely inside (the corridor)."""
    width, height = rng.uniform(9.0, 11.0), rng.uniform(3.4, 3.8)
    outer = rng.uniform(*WALL_THICKNESS_M)
    hw, hh, ext = width / 2, height / 2, outer / 2
    corridor = rng.uniform(1.0, 1.2)
    wall_y = -hh + corridor
    segments = [
        (-hw - ext, hh, hw + ext, hh),
        (-hw - ext, -hh, hw + ext, -hh),
        (-hw, -hh - ext, -hw, hh + ext),
        (hw, -hh - ext, hw, hh + ext),
    ]
    inner = [(x0, wall_y, x1, wall_y) for x0, x1 in _with_doors(rng, -hw - ext, hw + ext, 3)]
    edges = np.linspace(-hw - ext, hw + ext, 4)[1:-1]
    inner += [(float(x), wall_y, float(x), hh + ext) for x in edges]
    cut_x, cut_y = rng.uniform(0.6, 1.0, size=2)
    cx = rng.choice([-1.0, 1.0])
    inner.append((cx * (hw - cut_x - 0.03), hh + 0.03, cx * (hw + 0.03), hh - cut_y - 0.03))
    mx, my = rng.choice([-1.0, 1.0]), rng.choice([-1.0, 1.0])
    walls = [_wall(mx * x0, my * y0, mx * x1, my * y1, outer) for x0, y0, x1, y1 in segments]
    walls += [
        _wall(mx * x0, my * y0, mx * x1, my * y1, rng.uniform(WALL_THICKNESS_M[0], outer))
        for x0, y0, x1, y1 in inner
    ]
    return walls, (0.0, my * (-hh + corridor / 2))


def _outer_box(walls: list[Wall]) -> tuple[float, float]:
    """Half width and half height of the outer box (the first four walls of a floor plan)."""
    return max(abs(w.x) for w in walls[:4]), max(abs(w.y) for w in walls[:4])


def _corner_diagonals(rng: np.random.Generator, walls: list[Wall], count: int) -> list[Wall]:
    """diagonal_walls: walls across `count` outer corners not cut yet, legs 0.5-1.1 m (any slant
    between about 25 and 65 deg)."""
    hw, hh = _outer_box(walls)
    free = [
        (cx, cy)
        for cx in (-1.0, 1.0)
        for cy in (-1.0, 1.0)
        if all(w.distance_to(cx * (hw - 0.4), cy * (hh - 0.4)) >= 0.5 for w in walls[4:])
    ]
    if len(free) < count:
        raise ValueError("no free corner for a diagonal wall")
    diagonals = []
    for index in rng.permutation(len(free))[:count]:
        cx, cy = free[index]
        a, b = rng.uniform(0.5, 1.1, size=2)
        thickness = rng.uniform(WALL_THICKNESS_M[0], walls[0].thickness)
        diagonals.append(
            _wall(cx * (hw - a - 0.03), cy * (hh + 0.03), cx * (hw + 0.03), cy * (hh - b - 0.03), thickness)
        )
    return diagonals


def _corner_notch(rng: np.random.Generator, walls: list[Wall], inside: tuple[float, float]) -> Wall:
    """l_shaped: a block filling an outer corner that no inner wall cuts and the start point is far
    from, so the free floor's outline is an L."""
    hw, hh = _outer_box(walls)
    a, b = rng.uniform(1.2, 1.8), rng.uniform(1.0, 1.5)
    corners = [
        (cx, cy)
        for cx in (-1.0, 1.0)
        for cy in (-1.0, 1.0)
        if all(w.distance_to(cx * (hw - 0.4), cy * (hh - 0.4)) >= 0.5 for w in walls[4:])
        and math.hypot(inside[0] - cx * hw, inside[1] - cy * hh) > 2.5
    ]
    if not corners:
        raise ValueError("no corner for the L's notch")
    cx, cy = corners[int(rng.integers(len(corners)))]
    return Wall(cx * (hw - a / 2), cy * (hh - b / 2), 0.0, float(a), float(b), WALL_HEIGHT_M)


def _wall_stubs(rng: np.random.Generator, walls: list[Wall], count: int) -> list[Wall]:
    """wall_stubs: short pieces standing square out of the outer walls, with room beyond their ends."""
    stubs: list[Wall] = []
    for _ in range(20 * count):
        wall = walls[int(rng.integers(4))]
        ux, uy = math.cos(wall.yaw), math.sin(wall.yaw)
        t = rng.uniform(-wall.length / 2 + 0.8, wall.length / 2 - 0.8)
        bx, by = wall.x + t * ux, wall.y + t * uy
        nx, ny = -uy, ux
        if nx * -bx + ny * -by < 0:  # point into the arena
            nx, ny = -nx, -ny
        length = rng.uniform(*STUB_LENGTH_M)
        start = wall.thickness / 2 - 0.02
        x0, y0 = bx + start * nx, by + start * ny
        x1, y1 = x0 + length * nx, y0 + length * ny
        others = [w for w in walls + stubs if w is not wall]
        end_room = min(w.distance_to(x1 + 0.05 * nx, y1 + 0.05 * ny) for w in others)
        side_room = min(w.distance_to((x0 + x1) / 2, (y0 + y1) / 2) for w in others)
        if end_room < 0.9 or side_room < 0.7:
            continue
        stubs.append(_wall(x0, y0, x1, y1, rng.uniform(WALL_THICKNESS_M[0], walls[0].thickness)))
        if len(stubs) == count:
            return stubs
    raise ValueError("no room for the wall stubs")


def _corner_spots(walls: list[Wall], grid) -> list[tuple[float, float, float]]:
    """corner_objects: wall spots `CORNER_SIDE_GAP_M` from the wall beside them (a corner)."""
    lo, hi = CORNER_SIDE_GAP_M
    near = _wall_spots(walls, grid, side_gap_m=lo, front_clearance_m=CORNER_FRONT_CLEARANCE_M)
    return [
        (x, y, a)
        for x, y, a in near
        if min(
            w.distance_to(x + 0.05 * math.cos(a), y + 0.05 * math.sin(a))
            for w in walls
            if w.distance_to(x, y) > 1e-3
        )
        < hi
    ]


def _block_beside(rng: np.random.Generator, spot: tuple[float, float, float], cube: Wall | None) -> Wall:
    """corner_objects: an obstacle cube flush against the wall beside a ring's spot (and its cube)."""
    x, y, normal = spot
    nx, ny = math.cos(normal), math.sin(normal)
    side = float(rng.choice([-1.0, 1.0]))
    along = (
        (cube.length / 2 if cube is not None else 0.0)
        + rng.uniform(*BESIDE_BLOCK_GAP_M)
        + OBSTACLE_CUBE_M / 2
    )
    ax, ay = -ny * side, nx * side
    reach = OBSTACLE_CUBE_M / 2
    return Wall(
        x + along * ax + reach * nx,
        y + along * ay + reach * ny,
        normal,
        OBSTACLE_CUBE_M,
        OBSTACLE_CUBE_M,
        0.6,
    )


def _near_wall_points(rng: np.random.Generator, grid, walls: list[Wall], avoid: list, count: int) -> list:
    """wells_near_walls: well centres whose side is `WELL_WALL_GAP_M` from the nearest wall or block."""
    rows, cols = np.nonzero(grid.free_mask)
    xs, ys = grid.cell_to_world(rows, cols)
    gap = np.min([_distances_to(w, xs, ys) for w in walls], axis=0) - CYLINDER_RADIUS_M
    fits = (gap >= WELL_WALL_GAP_M[0]) & (gap <= WELL_WALL_GAP_M[1])
    xs, ys = xs[fits], ys[fits]
    points: list[tuple[float, float]] = []
    for index in rng.permutation(len(xs)):
        x, y = float(xs[index]), float(ys[index])
        if all(math.hypot(x - ax, y - ay) >= FLOOR_CLEARANCE_M for ax, ay in avoid + points):
            points.append((x, y))
            if len(points) == count:
                return points
    raise ValueError("no floor for a well near a wall")


def _distances_to(wall: Wall, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Wall.distance_to for many points at once."""
    c, s = math.cos(wall.yaw), math.sin(wall.yaw)
    dx, dy = xs - wall.x, ys - wall.y
    out_l = np.maximum(np.abs(dx * c + dy * s) - wall.length / 2.0, 0.0)
    out_t = np.maximum(np.abs(-dx * s + dy * c) - wall.thickness / 2.0, 0.0)
    return np.hypot(out_l, out_t)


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


def _people(
    rng: np.random.Generator, seed: int, spots: list, bride_colour: str, photos: bool = False
) -> list[dict]:
    """Gargamel on the first spot, the women on the rest, with the story's roles drawn.

    With `photos` (photo_faces) Gargamel and up to five women are photographs: he asks for dark
    long hair (three photographs have it, one for each matching woman), and the photographs of
    other hair go to women who do not match; the rest keep procedural faces."""
    prefs = {"hair_colour": str(rng.choice(HAIR_COLOURS)), "hairstyle": str(rng.choice(HAIRSTYLES))}
    if photos:
        prefs = {"hair_colour": "dark", "hairstyle": "long"}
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
    unused_photos = dict(PHOTO_HAIR) if photos else {}
    if photos:
        people[0]["face"] = {"image": f"{PHOTO_FOLDER}/{PHOTO_GARGAMEL}"}
    for k, hair, favourite, will_marry in women:
        entry = _person_entry(f"woman_{k}", "woman", seed * 100 + k, spots[k], hair)
        wanted = (prefs["hair_colour"], prefs["hairstyle"])
        photo = next((f for f, look in unused_photos.items() if (look == wanted) == (k in matching)), None)
        if photo is not None:
            colour, style = unused_photos.pop(photo)
            hair = {"hair_colour": colour, "hairstyle": style}
            entry["face"] = {"image": f"{PHOTO_FOLDER}/{photo}"}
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


def chosen_features(seed: int, features: str | Iterable[str] | None) -> frozenset[str]:
    """The features of `seed`'s world: none (None), drawn from the seed ("draw"), or the named ones."""
    if features is None:
        return frozenset()
    if features == "draw":
        rng = np.random.default_rng([seed, FEATURE_STREAM])
        drawn = [name for name in FEATURES if rng.random() < FEATURE_SHARE]
        while len(drawn) < 2:
            drawn = sorted({*drawn, str(rng.choice(FEATURES))})
        return frozenset(drawn)
    names = frozenset([features] if isinstance(features, str) else features)
    unknown = sorted(names - set(FEATURES))
    if unknown:
        raise ValueError(f"unknown world feature(s) {unknown}; known: {', '.join(FEATURES)}")
    return names


def generate_world_data(
    seed: int, path: Path | None = None, features: str | Iterable[str] | None = None
) -> dict:
    """The YAML data of a valid, solvable world for `seed` (deterministic), with the hard-case
    `features` (see `chosen_features`); photographs are referred to as worlds/ holds them
    (`write_world` copies them beside a world written elsewhere)."""
    rng = np.random.default_rng(seed)
    name = f"gen_{seed}"
    path = Path(path) if path is not None else Path(f"{name}.yaml")
    wanted = chosen_features(seed, features)
    check_path = WORLDS_DIR / path.name if "photo_faces" in wanted else path
    last_error = ""
    for _ in range(MAX_ATTEMPTS):
        try:
            data = _candidate(rng, seed, name, wanted)
            world = parse_world(data, check_path)
        except (ValueError, WorldError) as exc:
            last_error = str(exc)
            continue
        if not solvability_problems(world):
            return data
    raise RuntimeError(f"no valid world for seed {seed} after {MAX_ATTEMPTS} attempts (last: {last_error})")


def write_world(data: dict, path: Path, header: str = "") -> None:
    """Write generated world `data` to `path` as YAML, with the photographs it hangs copied into
    `faces_real/` beside it (the loader reads face images relative to the world file)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    images = {p["face"]["image"] for p in data["people"] if "image" in p["face"]}
    if images and path.parent.resolve() != WORLDS_DIR.resolve():
        for image in images:
            target = path.parent / image
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(WORLDS_DIR / image, target)
    path.write_text(header + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=110))
