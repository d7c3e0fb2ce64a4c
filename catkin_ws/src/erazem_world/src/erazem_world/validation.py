"""Geometric checks on a parsed world: things must stand where they can.

Kept apart from the parser so the rules (faces on walls, nothing inside walls)
are easy to find and to test one by one.
"""

from __future__ import annotations

from erazem_world.world import World, WorldError

FACE_MAX_WALL_DISTANCE_M = 0.10
ROBOT_RADIUS_M = 0.18


def validate_world_geometry(world: World) -> None:
    """Raise `WorldError` if a face is off the walls or an object stands inside a wall."""
    source = str(world.path)
    for i, person in enumerate(world.people):
        nearest = min(w.distance_to(person.x, person.y) for w in world.walls)
        if nearest > FACE_MAX_WALL_DISTANCE_M:
            raise WorldError(
                source,
                f"people[{i}].pose",
                f"face of {person.id!r} is {nearest:.2f} m from the nearest wall (at most {FACE_MAX_WALL_DISTANCE_M:.2f} m)",
            )
    for i, cyl in enumerate(world.cylinders):
        for j, wall in enumerate(world.walls):
            if wall.distance_to(cyl.x, cyl.y) < cyl.radius:
                raise WorldError(source, f"cylinders[{i}]", f"cylinder overlaps walls[{j}]")
    for i, ring in enumerate(world.rings):
        for j, wall in enumerate(world.walls):
            if wall.distance_to(ring.x, ring.y) < 1e-6 and ring.z < wall.height:
                raise WorldError(source, f"rings[{i}]", f"ring is inside walls[{j}]")
    for j, wall in enumerate(world.walls):
        if wall.distance_to(world.robot.x, world.robot.y) < ROBOT_RADIUS_M:
            raise WorldError(source, "robot", f"start pose is inside or touching walls[{j}]")
