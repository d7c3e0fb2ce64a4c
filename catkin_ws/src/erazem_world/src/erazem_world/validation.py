"""Geometric checks on a parsed world: things must stand where they can, and be reachable.

Kept apart from the parser so the rules (faces on walls, nothing inside walls,
every face, ring and well approachable by the robot from its start) are easy to
find and to test one by one. `solvability_problems` says whether the task can
be finished at all (a woman who fits, whom Gargamel accepts, who says yes, and
her colour's well and ring).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import ndimage

from erazem_world.world import World, WorldError

FACE_MAX_WALL_DISTANCE_M = 0.10
ROBOT_RADIUS_M = 0.18
ROBOT_CLEARANCE_M = ROBOT_RADIUS_M + 0.05
"""Room the robot's centre needs from any obstacle: the planner's inscribed radius (planner.yaml's
robot_radius + footprint_padding)."""
WELL_EXTRA_CLEARANCE_M = 0.05
"""More room kept from a well: the planner's live_padding for obstacles its camera sees."""
FACE_PICTURE_HALF_M = 0.125
RING_OUTER_RADIUS_M = 0.085
"""The simulator's torus: 0.07 m major radius + 0.015 m tube."""
FACE_APPROACH_RANGE_M = (0.3, 1.0)
"""A person answers when the robot is within about 1 m of the face (docs/contract.md)."""
FACE_APPROACH_HALF_ANGLE_RAD = math.radians(35.0)
"""The robot must stand in front of the face, within this angle of where it looks."""
CYLINDER_APPROACH_M = 0.6
"""Toss a coin: robot centre within this distance of the well's surface."""
RING_APPROACH_M = 0.55
"""Pick up a ring with the arm: robot centre within this distance of the ring (in the plane)."""
LOOK_PROBE_M = 0.05
SIGHT_END_MARGIN_M = 0.12
"""A face's line of sight is checked up to this far from the picture (its own wall lies there)."""


def validate_world_geometry(world: World) -> None:
    """Raise `WorldError` if something is off its wall, inside a wall, or out of the robot's reach."""
    source = str(world.path)
    _check_faces(world, source)
    _check_cylinders(world, source)
    for i, ring in enumerate(world.rings):
        for j, wall in enumerate(world.walls):
            if wall.distance_to(ring.x, ring.y) < 1e-6 and ring.z < wall.height + RING_OUTER_RADIUS_M:
                raise WorldError(source, f"rings[{i}]", f"ring is inside walls[{j}]")
    for j, wall in enumerate(world.walls):
        if wall.distance_to(world.robot.x, world.robot.y) < ROBOT_RADIUS_M:
            raise WorldError(source, "robot", f"start pose is inside or touching walls[{j}]")
    for i, cyl in enumerate(world.cylinders):
        if math.hypot(cyl.x - world.robot.x, cyl.y - world.robot.y) < cyl.radius + ROBOT_RADIUS_M:
            raise WorldError(source, "robot", f"start pose overlaps cylinders[{i}]")
    _check_reachability(world, source)


def _check_faces(world: World, source: str) -> None:
    for i, person in enumerate(world.people):
        distances = [w.distance_to(person.x, person.y) for w in world.walls]
        j = int(np.argmin(distances))
        wall = world.walls[j]
        key = f"people[{i}].pose"
        if distances[j] > FACE_MAX_WALL_DISTANCE_M:
            raise WorldError(
                source,
                key,
                f"face of {person.id!r} is {distances[j]:.2f} m from the nearest wall "
                f"(at most {FACE_MAX_WALL_DISTANCE_M:.2f} m)",
            )
        if distances[j] < 1e-6:
            raise WorldError(source, key, f"face of {person.id!r} is inside walls[{j}]")
        ahead = wall.distance_to(
            person.x + LOOK_PROBE_M * math.cos(person.yaw), person.y + LOOK_PROBE_M * math.sin(person.yaw)
        )
        if ahead <= distances[j]:
            raise WorldError(
                source,
                f"people[{i}].pose.yaw",
                f"face of {person.id!r} looks into walls[{j}], not away from it",
            )
        if person.z + FACE_PICTURE_HALF_M > wall.height or person.z - FACE_PICTURE_HALF_M < 0.0:
            raise WorldError(
                source,
                f"people[{i}].pose.z",
                f"picture of {person.id!r} ({person.z - FACE_PICTURE_HALF_M:.2f}..{person.z + FACE_PICTURE_HALF_M:.2f} m)"
                f" does not fit on walls[{j}] (0..{wall.height:.2f} m)",
            )


def _check_cylinders(world: World, source: str) -> None:
    for i, cyl in enumerate(world.cylinders):
        for j, wall in enumerate(world.walls):
            if wall.distance_to(cyl.x, cyl.y) < cyl.radius:
                raise WorldError(source, f"cylinders[{i}]", f"cylinder overlaps walls[{j}]")
        for k, other in enumerate(world.cylinders[:i]):
            if math.hypot(cyl.x - other.x, cyl.y - other.y) < cyl.radius + other.radius:
                raise WorldError(source, f"cylinders[{i}]", f"cylinder overlaps cylinders[{k}]")


def robot_reachable_mask(world: World):
    """The grid of `world` and the cells the robot's centre can reach from its start.

    Room is measured as the planner's costmap measures it (navigation.costmap): from a cell's
    centre to the nearest edge of a wall or unknown cell, and to a well's edge less the
    `WELL_EXTRA_CLEARANCE_M` the planner keeps from what its camera sees. A cell is reachable
    when it has `ROBOT_CLEARANCE_M` of that room and connects to the start cell through such
    cells, so a gap the validator passes is one the planner plans through.
    Returns (grid, mask, xs, ys) with the cell-centre coordinates; the mask is all False
    when the start itself has no room.
    """
    from erazem_world.maps import world_occupancy

    grid = world_occupancy(world)
    rows, cols = np.indices(grid.data.shape)
    xs, ys = grid.cell_to_world(rows, cols)
    half_cell = 0.5 * grid.resolution
    room = ndimage.distance_transform_edt(grid.free_mask) * grid.resolution - half_cell
    for cyl in world.cylinders:
        to_well = np.hypot(xs - cyl.x, ys - cyl.y) - cyl.radius - half_cell - WELL_EXTRA_CLEARANCE_M
        room = np.minimum(room, to_well)
    roomy = room >= ROBOT_CLEARANCE_M
    start_row, start_col = grid.world_to_cell(world.robot.x, world.robot.y)
    if not roomy[start_row, start_col]:
        return grid, np.zeros_like(roomy), xs, ys
    regions, _ = ndimage.label(roomy, structure=np.ones((3, 3), dtype=bool))
    return grid, regions == regions[start_row, start_col], xs, ys


def _check_reachability(world: World, source: str) -> None:
    grid, reachable, xs, ys = robot_reachable_mask(world)
    if not reachable.any():
        raise WorldError(
            source, "robot", f"start pose has less than {ROBOT_CLEARANCE_M:.2f} m of room around it"
        )
    for i, person in enumerate(world.people):
        dx, dy = xs - person.x, ys - person.y
        distance = np.hypot(dx, dy)
        facing = (dx * math.cos(person.yaw) + dy * math.sin(person.yaw)) >= distance * math.cos(
            FACE_APPROACH_HALF_ANGLE_RAD
        )
        near = (distance >= FACE_APPROACH_RANGE_M[0]) & (distance <= FACE_APPROACH_RANGE_M[1])
        if not _any_with_sight(
            grid, reachable & near & facing, xs, ys, person.x, person.y, SIGHT_END_MARGIN_M
        ):
            raise WorldError(
                source,
                f"people[{i}]",
                f"the robot cannot reach a spot {FACE_APPROACH_RANGE_M[0]}-{FACE_APPROACH_RANGE_M[1]} m"
                f" in front of {person.id!r} that sees the face",
            )
    for i, cyl in enumerate(world.cylinders):
        near = reachable & (np.hypot(xs - cyl.x, ys - cyl.y) <= cyl.radius + CYLINDER_APPROACH_M)
        if not _any_with_sight(grid, near, xs, ys, cyl.x, cyl.y, cyl.radius):
            raise WorldError(
                source,
                f"cylinders[{i}]",
                f"the robot cannot get within {CYLINDER_APPROACH_M} m of the well in sight of it",
            )
    for i, ring in enumerate(world.rings):
        if not (reachable & (np.hypot(xs - ring.x, ys - ring.y) <= RING_APPROACH_M)).any():
            raise WorldError(
                source, f"rings[{i}]", f"the robot cannot get within {RING_APPROACH_M} m of the ring"
            )


def _any_with_sight(
    grid, candidates: np.ndarray, xs: np.ndarray, ys: np.ndarray, tx: float, ty: float, margin: float
) -> bool:
    """True when some candidate cell sees the point (tx, ty) without an occupied cell in between.

    The last `margin` metres before the target are not checked (the face's own wall, the well itself).
    """
    cx, cy = xs[candidates], ys[candidates]
    if cx.size == 0:
        return False
    length = np.hypot(tx - cx, ty - cy)
    t = np.linspace(0.0, 1.0, int(np.ceil(FACE_APPROACH_RANGE_M[1] / (0.5 * grid.resolution))) + 1)
    t = t[None, :] * np.clip((length - margin) / np.maximum(length, 1e-9), 0, 1)[:, None]
    rows, cols = grid.world_to_cell(
        cx[:, None] + t * (tx - cx)[:, None], cy[:, None] + t * (ty - cy)[:, None]
    )
    inside = grid.in_bounds(rows, cols)
    blocked = np.zeros(rows.shape, bool)
    blocked[inside] = grid.occupied_mask[rows[inside], cols[inside]]
    return bool((~blocked.any(axis=1)).any())


def matches_preferences(world: World, person_id: str) -> bool:
    """True when the woman's hair is what Gargamel asked for."""
    person = world.person(person_id)
    prefs = world.gargamel.preferences or {}
    return (
        person.role == "woman"
        and person.hair_colour == prefs.get("hair_colour")
        and person.hairstyle == prefs.get("hairstyle")
    )


def _accepted_women(world: World) -> list:
    """The women who fit Gargamel's preferences and whom he accepts: met first, the robot takes
    one of them through the whole task."""
    return [w for w in world.women if matches_preferences(world, w.id) and w.id in world.gargamel.likes]


def _missing_for(world: World, colour: str) -> list[str]:
    """'well' and/or 'ring' where the world has none of `colour`."""
    return [
        kind
        for kind, objects in (("well", world.cylinders), ("ring", world.rings))
        if colour not in {o.colour for o in objects}
    ]


def brides(world: World) -> list[str]:
    """Ids of the women who finish the task: fit his preferences, he accepts them, they say yes,
    and a well and a ring of their favourite colour exist."""
    return [
        w.id for w in _accepted_women(world) if w.will_marry and not _missing_for(world, w.favourite_colour)
    ]


def solvability_problems(world: World) -> list[str]:
    """Why the task cannot be finished in `world` (empty when it can)."""
    problems = []
    matching = [w.id for w in world.women if matches_preferences(world, w.id)]
    if not matching:
        problems.append("no woman matches Gargamel's preferences")
    elif not brides(world):
        problems.append(
            "no matching woman is accepted by Gargamel, will marry, and has a well and a ring in her colour"
        )
    problems += [f"{woman}: {why}" for woman, why in stranded_women(world)]
    return problems


def stranded_women(world: World) -> list[tuple[str, str]]:
    """Women the robot may have to take through the whole task (`_accepted_women`) but cannot:
    no well or no ring of their favourite colour, so the robot would search two tours for it and
    fail."""
    stranded = []
    for woman in _accepted_women(world):
        missing = _missing_for(world, woman.favourite_colour)
        if missing:
            stranded.append(
                (
                    woman.id,
                    f"Gargamel accepts her but there is no {' and no '.join(missing)} of her colour"
                    f" ({woman.favourite_colour})",
                )
            )
    return stranded
