"""Parse and validate a world YAML file into a `World` (docs/contract.md, worlds).

Every problem raises `WorldError` naming the file, the key (a path such as
`people[2].pose.x`) and what is wrong, so a user can fix the file at once.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import cv2
import yaml

from erazem_world.world import (
    COLOURS,
    HAIR_COLOURS,
    HAIRSTYLES,
    LOOKS,
    ROLES,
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

TOP_KEYS = {"name", "robot", "walls", "people", "rings", "cylinders", "features"}
"""`features`: the generator's names for the hard cases it put in (a list of strings; no robot reads it)."""
REQUIRED_TOP_KEYS = {"name", "robot", "walls", "people"}


class _Reader:
    """Typed access to a YAML mapping that reports errors with their key path."""

    def __init__(self, source: str):
        self.source = source

    def error(self, key: str, problem: str) -> WorldError:
        return WorldError(self.source, key, problem)

    def mapping(self, value: Any, key: str, allowed: set[str], required: set[str]) -> dict:
        if not isinstance(value, dict):
            # the whole file (key "") is named as such: plain text or a list parses as YAML too
            raise self.error(key or "<file>", f"must be a mapping, got {type(value).__name__}")
        unknown = sorted(set(value) - allowed)
        if unknown:
            raise self.error(
                f"{key}.{unknown[0]}" if key else unknown[0],
                f"unknown key (allowed: {', '.join(sorted(allowed))})",
            )
        missing = sorted(required - set(value))
        if missing:
            raise self.error(f"{key}.{missing[0]}" if key else missing[0], "missing required key")
        return value

    def number(
        self, mapping: dict, name: str, key: str, default: float | None = None, positive: bool = False
    ) -> float:
        if name not in mapping:
            if default is None:
                raise self.error(f"{key}.{name}", "missing required key")
            return float(default)
        value = mapping[name]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise self.error(f"{key}.{name}", f"must be a finite number, got {value!r}")
        if positive and value <= 0:
            raise self.error(f"{key}.{name}", f"must be positive, got {value!r}")
        return float(value)

    def choice(self, mapping: dict, name: str, key: str, choices: tuple, required: bool = True) -> str | None:
        if name not in mapping:
            if required:
                raise self.error(f"{key}.{name}", "missing required key")
            return None
        value = mapping[name]
        if value not in choices:
            raise self.error(
                f"{key}.{name}", f"unknown value {value!r} (expected one of: {', '.join(choices)})"
            )
        return value

    def sequence(self, value: Any, key: str) -> list:
        if value is None:
            return []
        if not isinstance(value, list):
            raise self.error(key, f"must be a list, got {type(value).__name__}")
        return value


def load_world(name_or_path: str | Path) -> World:
    """Load `worlds/NAME.yaml` or a path; raise `WorldError` on any problem."""
    path = resolve_world_path(name_or_path)
    source = str(path)
    if not path.exists():
        raise WorldError(source, "<file>", "world file not found")
    if not path.is_file():
        raise WorldError(source, "<file>", "is not a file (a folder?)")
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as exc:
        raise WorldError(source, "<file>", f"not UTF-8 text (a binary or torn file?): {exc}") from exc
    except OSError as exc:
        raise WorldError(source, "<file>", f"cannot read the file: {exc}") from exc
    except yaml.YAMLError as exc:
        raise WorldError(source, "<file>", f"not valid YAML: {exc}") from exc
    return parse_world(data, path)


def parse_world(data: Any, path: Path) -> World:
    """Build a `World` from already-parsed YAML data (paths resolve beside `path`)."""
    r = _Reader(str(path))
    top = r.mapping(data, "", TOP_KEYS, REQUIRED_TOP_KEYS)
    if not isinstance(top["name"], str) or not top["name"]:
        raise r.error("name", "must be a non-empty string")
    features = r.sequence(top.get("features"), "features")
    if not all(isinstance(name, str) and name for name in features):
        raise r.error("features", f"must be a list of feature names, got {features!r}")
    robot_map = r.mapping(top["robot"], "robot", {"x", "y", "yaw"}, {"x", "y"})
    robot = Pose2D(
        r.number(robot_map, "x", "robot"),
        r.number(robot_map, "y", "robot"),
        r.number(robot_map, "yaw", "robot", 0.0),
    )

    walls = []
    for i, item in enumerate(r.sequence(top["walls"], "walls")):
        key = f"walls[{i}]"
        m = r.mapping(item, key, {"x", "y", "yaw", "length", "thickness", "height"}, {"x", "y", "length"})
        walls.append(
            Wall(
                x=r.number(m, "x", key),
                y=r.number(m, "y", key),
                yaw=r.number(m, "yaw", key, 0.0),
                length=r.number(m, "length", key, positive=True),
                thickness=r.number(m, "thickness", key, 0.1, positive=True),
                height=r.number(m, "height", key, 0.6, positive=True),
            )
        )
    if not walls:
        raise r.error("walls", "a world needs at least one wall")

    people = [
        _parse_person(r, item, f"people[{i}]", path.parent)
        for i, item in enumerate(r.sequence(top["people"], "people"))
    ]
    ids = [p.id for p in people]
    for i, pid in enumerate(ids):
        if ids.index(pid) != i:
            raise r.error(f"people[{i}].id", f"duplicate person id {pid!r}")
    if sum(p.role == "gargamel" for p in people) != 1:
        raise r.error("people", "exactly one person must have role gargamel")
    for i, person in enumerate(people):
        for liked in person.likes:
            if liked not in ids:
                raise r.error(f"people[{i}].likes", f"unknown person id {liked!r}")

    rings = []
    for i, item in enumerate(r.sequence(top.get("rings"), "rings")):
        key = f"rings[{i}]"
        m = r.mapping(item, key, {"colour", "x", "y", "z"}, {"colour", "x", "y", "z"})
        rings.append(
            Ring(
                r.choice(m, "colour", key, COLOURS),
                r.number(m, "x", key),
                r.number(m, "y", key),
                r.number(m, "z", key, positive=True),
            )
        )

    cylinders = []
    for i, item in enumerate(r.sequence(top.get("cylinders"), "cylinders")):
        key = f"cylinders[{i}]"
        m = r.mapping(item, key, {"colour", "x", "y", "radius", "height"}, {"colour", "x", "y"})
        cylinders.append(
            Cylinder(
                r.choice(m, "colour", key, COLOURS),
                r.number(m, "x", key),
                r.number(m, "y", key),
                r.number(m, "radius", key, 0.12, positive=True),
                r.number(m, "height", key, 0.45, positive=True),
            )
        )

    world = World(
        name=top["name"], path=path, robot=robot, walls=walls, people=people, rings=rings, cylinders=cylinders
    )
    from erazem_world.validation import validate_world_geometry

    validate_world_geometry(world)
    return world


def _parse_person(r: _Reader, item: Any, key: str, directory: Path) -> Person:
    allowed = {
        "id",
        "role",
        "face",
        "pose",
        "preferences",
        "likes",
        "hair_colour",
        "hairstyle",
        "favourite_colour",
        "will_marry",
    }
    m = r.mapping(item, key, allowed, {"id", "role", "face", "pose"})
    if not isinstance(m["id"], str) or not m["id"]:
        raise r.error(f"{key}.id", "must be a non-empty string")
    role = r.choice(m, "role", key, ROLES)
    face = r.mapping(m["face"], f"{key}.face", {"image", "generate"}, set())
    if ("image" in face) == ("generate" in face):
        raise r.error(f"{key}.face", "needs exactly one of image or generate")
    if "image" in face:
        if not isinstance(face["image"], str) or not face["image"]:
            raise r.error(f"{key}.face.image", f"must be a file name, got {face['image']!r}")
        image_path = (directory / face["image"]).resolve()
        if not image_path.is_file():
            raise r.error(f"{key}.face.image", f"image file not found: {image_path}")
        if cv2.imread(str(image_path), cv2.IMREAD_UNCHANGED) is None:
            raise r.error(f"{key}.face.image", f"cannot read image {image_path} (not an image, or torn)")
        spec = FaceSpec(image=image_path)
    else:
        gen = r.mapping(
            face["generate"], f"{key}.face.generate", {"seed", "hair_colour", "hairstyle", "look"}, {"seed"}
        )
        if not isinstance(gen["seed"], int) or isinstance(gen["seed"], bool):
            raise r.error(f"{key}.face.generate.seed", f"must be an integer, got {gen['seed']!r}")
        r.choice(gen, "hair_colour", f"{key}.face.generate", HAIR_COLOURS, required=False)
        r.choice(gen, "hairstyle", f"{key}.face.generate", HAIRSTYLES, required=False)
        r.choice(gen, "look", f"{key}.face.generate", LOOKS, required=False)
        spec = FaceSpec(generate=dict(gen))
    pose = r.mapping(m["pose"], f"{key}.pose", {"x", "y", "z", "yaw"}, {"x", "y", "yaw"})
    kwargs: dict[str, Any] = dict(
        id=m["id"],
        role=role,
        face=spec,
        x=r.number(pose, "x", f"{key}.pose"),
        y=r.number(pose, "y", f"{key}.pose"),
        z=r.number(pose, "z", f"{key}.pose", 0.35, positive=True),
        yaw=r.number(pose, "yaw", f"{key}.pose"),
    )
    if role == "gargamel":
        for name in ("hair_colour", "hairstyle", "favourite_colour", "will_marry"):
            if name in m:
                raise r.error(f"{key}.{name}", "only a woman has this key")
        prefs = r.mapping(
            m.get("preferences"),
            f"{key}.preferences",
            {"hair_colour", "hairstyle"},
            {"hair_colour", "hairstyle"},
        )
        kwargs["preferences"] = {
            "hair_colour": r.choice(prefs, "hair_colour", f"{key}.preferences", HAIR_COLOURS),
            "hairstyle": r.choice(prefs, "hairstyle", f"{key}.preferences", HAIRSTYLES),
        }
        likes = r.sequence(m.get("likes"), f"{key}.likes")
        if not all(isinstance(x, str) for x in likes):
            raise r.error(f"{key}.likes", "must be a list of person ids")
        kwargs["likes"] = tuple(likes)
    else:
        for name in ("preferences", "likes"):
            if name in m:
                raise r.error(f"{key}.{name}", "only gargamel has this key")
        kwargs["hair_colour"] = r.choice(m, "hair_colour", key, HAIR_COLOURS)
        kwargs["hairstyle"] = r.choice(m, "hairstyle", key, HAIRSTYLES)
        kwargs["favourite_colour"] = r.choice(m, "favourite_colour", key, COLOURS)
        if not isinstance(m.get("will_marry"), bool):
            raise r.error(f"{key}.will_marry", f"must be true or false, got {m.get('will_marry')!r}")
        kwargs["will_marry"] = m["will_marry"]
        gen = spec.generate or {}
        for attr in ("hair_colour", "hairstyle"):
            if attr in gen and gen[attr] != kwargs[attr]:
                raise r.error(
                    f"{key}.face.generate.{attr}", f"{gen[attr]!r} contradicts {attr}: {kwargs[attr]!r}"
                )
    return Person(**kwargs)
