"""Pure library: world loader and validation, procedural faces, map generation,
the face gallery (no pybullet)."""

from erazem_world.loader import load_world, parse_world
from erazem_world.world import (
    COLOURS,
    Cylinder,
    FaceSpec,
    Person,
    Pose2D,
    Ring,
    Wall,
    World,
    WorldError,
    resolve_world_path,
)

__all__ = [
    "COLOURS",
    "Cylinder",
    "FaceSpec",
    "Person",
    "Pose2D",
    "Ring",
    "Wall",
    "World",
    "WorldError",
    "load_world",
    "parse_world",
    "resolve_world_path",
]
