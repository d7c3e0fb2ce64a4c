"""The world description (docs/contract.md, worlds) as typed objects.

A world is one YAML file; `load_world` parses and validates it and returns a
`World`. Everything that needs a world (the simulator, the map generator, the
face gallery, tests) goes through this module, so the format lives in one place.
No pybullet here: the robot's recogniser reads the gallery through it too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

COLOURS = ("black", "white", "red", "green", "blue", "yellow")
# How each colour label is drawn (RGB in 0..1) in pictures and rviz markers: one table for all.
DISPLAY_RGB: dict[str, tuple[float, float, float]] = {
    "black": (0.05, 0.05, 0.05),
    "white": (0.92, 0.92, 0.92),
    "red": (0.85, 0.1, 0.1),
    "green": (0.1, 0.65, 0.15),
    "blue": (0.1, 0.25, 0.9),
    "yellow": (0.95, 0.85, 0.1),
}
HAIR_COLOURS = ("bright", "dark")
HAIRSTYLES = ("long", "short")
ROLES = ("gargamel", "woman")
LOOKS = ("woman", "gargamel")
"""Face generator looks (`face.generate.look`); Gargamel always gets his own."""

WORLDS_DIR = Path(__file__).resolve().parents[5] / "worlds"


class WorldError(ValueError):
    """A world file is malformed; the message names the file, the key and the problem."""

    def __init__(self, source: str, key: str, problem: str):
        self.source = source
        self.key = key
        self.problem = problem
        super().__init__(f"{source}: {key}: {problem}")


@dataclass(frozen=True)
class Pose2D:
    x: float
    y: float
    yaw: float = 0.0


@dataclass(frozen=True)
class Wall:
    """A white box standing on the floor: walls and cubes alike."""

    x: float
    y: float
    yaw: float
    length: float
    thickness: float
    height: float

    def corners(self) -> np.ndarray:
        """The four footprint corners (4 x 2, metres, map frame), counter-clockwise."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        half_l, half_t = self.length / 2.0, self.thickness / 2.0
        local = np.array([[-half_l, -half_t], [half_l, -half_t], [half_l, half_t], [-half_l, half_t]])
        rot = np.array([[c, -s], [s, c]])
        return local @ rot.T + np.array([self.x, self.y])

    def distance_to(self, x: float, y: float) -> float:
        """Distance from a point to the wall's footprint (0 inside it)."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = x - self.x, y - self.y
        along = dx * c + dy * s
        across = -dx * s + dy * c
        out_l = max(abs(along) - self.length / 2.0, 0.0)
        out_t = max(abs(across) - self.thickness / 2.0, 0.0)
        return math.hypot(out_l, out_t)


@dataclass(frozen=True)
class FaceSpec:
    """Where a face picture comes from: an image file or the procedural generator."""

    image: Path | None = None
    generate: dict | None = None


@dataclass(frozen=True)
class Person:
    id: str
    role: str
    face: FaceSpec
    x: float
    y: float
    z: float
    yaw: float
    hair_colour: str | None = None
    hairstyle: str | None = None
    favourite_colour: str | None = None
    will_marry: bool | None = None
    preferences: dict | None = None
    likes: tuple = ()


@dataclass(frozen=True)
class Ring:
    colour: str
    x: float
    y: float
    z: float


@dataclass(frozen=True)
class Cylinder:
    colour: str
    x: float
    y: float
    radius: float
    height: float


@dataclass
class World:
    name: str
    path: Path
    robot: Pose2D
    walls: list[Wall] = field(default_factory=list)
    people: list[Person] = field(default_factory=list)
    rings: list[Ring] = field(default_factory=list)
    cylinders: list[Cylinder] = field(default_factory=list)

    @property
    def directory(self) -> Path:
        return self.path.parent

    def person(self, person_id: str) -> Person:
        for person in self.people:
            if person.id == person_id:
                return person
        raise KeyError(f"{self.path}: no person with id {person_id!r}")

    @property
    def gargamel(self) -> Person:
        return next(p for p in self.people if p.role == "gargamel")

    @property
    def women(self) -> list[Person]:
        return [p for p in self.people if p.role == "woman"]


def resolve_world_path(name_or_path: str | Path) -> Path:
    """`default` -> worlds/default.yaml; a path is taken as it is.

    A relative path that does not exist from the working directory is tried from
    the repository root, since roslaunch runs nodes in ROS_HOME.
    """
    candidate = Path(name_or_path)
    if candidate.suffix in (".yaml", ".yml") or candidate.exists() or "/" in str(name_or_path):
        from_repo = WORLDS_DIR.parent / candidate
        if not candidate.is_absolute() and not candidate.exists() and from_repo.exists():
            return from_repo.resolve()
        return candidate.resolve()
    return (WORLDS_DIR / f"{name_or_path}.yaml").resolve()
