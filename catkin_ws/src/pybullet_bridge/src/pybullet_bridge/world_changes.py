"""Changes to the world while it runs: a well moved, a cube dropped (fault tests only).

The robot must cope with a world that is not the one it saw: a well that is not
where it was trusted, a cube on the path it planned. `WorldChanges` validates a
change against the collision world, applies it there (so the base stops at the
new obstacle and coin tosses count at the well's new place), and keeps the pose
of each changed body for the renderer. Only tests and benchmarks ask for
changes, through the bridge's `/sim/*` services.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from erazem_geometry.transforms import matrix_from_translation_quaternion
from erazem_world.world import Wall, World
from pybullet_bridge.drive import CollisionWorld, Pose

DROPPED_CUBE_SIZE_M = 0.3  # the size of the worlds' obstacle cubes
DROPPED_CUBE_HEIGHT_M = 0.6
MAX_DROPPED_CUBES = 3  # the scene builds this many hidden cube bodies
PLACEMENT_MARGIN_M = 0.05  # free room kept between a moved object and the robot or other obstacles


class WorldChanges:
    """Wells moved and cubes dropped since the start, applied to `collisions` and `world`."""

    def __init__(self, world: World, collisions: CollisionWorld, robot_radius_m: float):
        self.world = world
        self.collisions = collisions
        self.robot_radius = robot_radius_m
        self.moved_cylinders: dict[int, np.ndarray] = {}  # index -> 4 x 4 pose of its centre
        self.cubes: list[np.ndarray] = []

    def move_cylinder(self, colour: str, x: float, y: float, robot: Pose) -> str:
        """Put the well of `colour` at (x, y); a ValueError says why it cannot go there."""
        check_finite(x, y)
        index = next((i for i, c in enumerate(self.world.cylinders) if c.colour == colour), None)
        if index is None:
            colours = sorted(c.colour for c in self.world.cylinders)
            raise ValueError(f"no {colour!r} cylinder in world {self.world.name} (it has {colours})")
        old = self.world.cylinders[index]
        room = self.collisions.clearance(x, y, except_cylinder=index) - old.radius
        if room < PLACEMENT_MARGIN_M:
            raise ValueError(
                f"cylinder:{colour} at ({x:.2f}, {y:.2f}) would be {room:.2f} m from an obstacle"
            )
        gap = math.hypot(x - robot.x, y - robot.y) - old.radius - self.robot_radius
        if gap < PLACEMENT_MARGIN_M:
            raise ValueError(f"cylinder:{colour} at ({x:.2f}, {y:.2f}) would be {gap:.2f} m from the robot")
        moved = replace(old, x=float(x), y=float(y))
        self.world.cylinders[index] = moved
        self.collisions.cylinders[index] = moved
        self.moved_cylinders[index] = _upright(x, y, moved.height / 2.0)
        return f"cylinder:{colour} moved from ({old.x:.2f}, {old.y:.2f}) to ({x:.2f}, {y:.2f})"

    def drop_cube(self, x: float, y: float, robot: Pose) -> str:
        """Drop a cube (DROPPED_CUBE_SIZE_M) at (x, y), axis-aligned; a ValueError says why it cannot."""
        check_finite(x, y)
        if len(self.cubes) >= MAX_DROPPED_CUBES:
            raise ValueError(f"already {MAX_DROPPED_CUBES} cubes dropped (the most the scene holds)")
        cube = Wall(float(x), float(y), 0.0, DROPPED_CUBE_SIZE_M, DROPPED_CUBE_SIZE_M, DROPPED_CUBE_HEIGHT_M)
        gap = cube.distance_to(robot.x, robot.y) - self.robot_radius
        if gap < PLACEMENT_MARGIN_M:
            raise ValueError(f"a cube at ({x:.2f}, {y:.2f}) would be {gap:.2f} m from the robot")
        self.collisions.cubes.append(cube)
        self.cubes.append(_upright(x, y, DROPPED_CUBE_HEIGHT_M / 2.0))
        return f"cube {len(self.cubes)} dropped at ({x:.2f}, {y:.2f})"

    def placements(self) -> dict[tuple[str, int], np.ndarray]:
        """Poses of the changed bodies, keyed as `Scene.body` names them."""
        moved = {("cylinder", i): matrix for i, matrix in self.moved_cylinders.items()}
        return moved | {("cube", i): matrix for i, matrix in enumerate(self.cubes)}


def _upright(x: float, y: float, z: float) -> np.ndarray:
    return matrix_from_translation_quaternion((x, y, z), (0.0, 0.0, 0.0, 1.0))


def check_finite(*values: float) -> None:
    """A ValueError when a requested position or pose is not finite."""
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"position {values} is not finite")
