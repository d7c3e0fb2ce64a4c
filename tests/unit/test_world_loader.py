"""World loader and validation: every key parsed, every error message raised (one test each)."""

import copy
import math
from pathlib import Path

import cv2
import numpy as np
import pytest
import yaml

from erazem_world import WorldError, load_world, parse_world
from erazem_world.maps import world_occupancy
from erazem_world.world import Pose2D, Wall, World

WALL = {"thickness": 0.1, "height": 0.6}
BASE = {
    "name": "box",
    "robot": {"x": 0.0, "y": 0.0, "yaw": 0.5},
    "walls": [
        {"x": 0.0, "y": 1.5, "yaw": 0.0, "length": 4.1, **WALL},
        {"x": 0.0, "y": -1.5, "yaw": 0.0, "length": 4.1, **WALL},
        {"x": -2.0, "y": 0.0, "yaw": math.pi / 2, "length": 3.1, **WALL},
        {"x": 2.0, "y": 0.0, "yaw": math.pi / 2, "length": 3.1, **WALL},
        {"x": -1.85, "y": 0.0, "yaw": 0.0, "length": 0.2, "thickness": 0.2, "height": 0.6},
    ],
    "people": [
        {
            "id": "gargamel",
            "role": "gargamel",
            "face": {"generate": {"seed": 3}},
            "pose": {"x": 0.0, "y": 1.43, "z": 0.35, "yaw": -math.pi / 2},
            "preferences": {"hair_colour": "dark", "hairstyle": "long"},
            "likes": ["woman_1"],
        },
        {
            "id": "woman_1",
            "role": "woman",
            "face": {"generate": {"seed": 4, "hair_colour": "dark", "hairstyle": "long"}},
            "pose": {"x": 0.0, "y": -1.43, "z": 0.35, "yaw": math.pi / 2},
            "hair_colour": "dark",
            "hairstyle": "long",
            "favourite_colour": "red",
            "will_marry": True,
        },
    ],
    "rings": [{"colour": "red", "x": -1.85, "y": 0.0, "z": 0.795}],
    "cylinders": [{"colour": "red", "x": 1.0, "y": 0.0, "radius": 0.12, "height": 0.45}],
}
SOURCE = Path("/virtual/box.yaml")


def parse(data: dict) -> World:
    return parse_world(data, SOURCE)


def changed(edit) -> dict:
    data = copy.deepcopy(BASE)
    edit(data)
    return data


def assert_rejected(data, key: str, problem: str) -> WorldError:
    with pytest.raises(WorldError) as info:
        parse(data)
    err = info.value
    assert err.source == str(SOURCE) and str(SOURCE) in str(err)
    assert err.key == key, f"key {err.key!r}, message {err}"
    assert problem in err.problem, f"problem {err.problem!r}"
    return err


def test_every_key_is_read():
    world = parse(BASE)
    assert world.name == "box" and world.robot == Pose2D(0.0, 0.0, 0.5)
    wall = world.walls[2]
    assert (wall.x, wall.y, wall.yaw, wall.length, wall.thickness, wall.height) == (
        -2.0,
        0.0,
        math.pi / 2,
        3.1,
        0.1,
        0.6,
    )
    g, w = world.gargamel, world.person("woman_1")
    assert g.preferences == {"hair_colour": "dark", "hairstyle": "long"} and g.likes == ("woman_1",)
    assert (g.x, g.y, g.z, g.yaw) == (0.0, 1.43, 0.35, -math.pi / 2)
    assert g.face.generate == {"seed": 3} and g.face.image is None
    assert (w.hair_colour, w.hairstyle, w.favourite_colour, w.will_marry) == ("dark", "long", "red", True)
    assert world.women == [w]
    assert world.rings[0].colour == "red" and world.rings[0].z == 0.795
    cyl = world.cylinders[0]
    assert (cyl.colour, cyl.x, cyl.y, cyl.radius, cyl.height) == ("red", 1.0, 0.0, 0.12, 0.45)


def test_defaults_for_optional_keys():
    def edit(d):
        del d["robot"]["yaw"]
        for wall in d["walls"][:4]:
            del wall["yaw"], wall["thickness"], wall["height"]
        d["walls"][2]["yaw"] = d["walls"][3]["yaw"] = math.pi / 2
        del d["people"][0]["pose"]["z"]
        del d["cylinders"][0]["radius"], d["cylinders"][0]["height"]
        del d["rings"], d["people"][0]["likes"]

    world = parse(changed(edit))
    assert world.robot.yaw == 0.0 and world.walls[0].yaw == 0.0
    assert (world.walls[0].thickness, world.walls[0].height) == (0.1, 0.6)
    assert world.gargamel.z == 0.35 and world.gargamel.likes == ()
    assert (world.cylinders[0].radius, world.cylinders[0].height) == (0.12, 0.45) and world.rings == []


def test_load_by_name_and_path_and_default_world():
    world = load_world("default")
    assert world.name == "default" and world.path.name == "default.yaml"
    assert load_world(world.path).name == "default"


def test_file_not_found(tmp_path):
    with pytest.raises(WorldError, match="world file not found"):
        load_world(tmp_path / "nothing.yaml")


def test_not_valid_yaml(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: [unclosed\n")
    with pytest.raises(WorldError, match="not valid YAML") as info:
        load_world(path)
    assert str(path) in str(info.value)


def test_image_face_relative_to_world_file(tmp_path):
    cv2.imwrite(str(tmp_path / "faces_gargamel.png"), np.full((40, 30, 3), 128, np.uint8))
    data = changed(lambda d: d["people"][0].update(face={"image": "faces_gargamel.png"}))
    world = parse_world(data, tmp_path / "w.yaml")
    assert world.gargamel.face.image == (tmp_path / "faces_gargamel.png").resolve()


def _set(path: list, value):
    def edit(d):
        target = d
        for step in path[:-1]:
            target = target[step]
        target[path[-1]] = value

    return edit


def _delete(path: list):
    def edit(d):
        target = d
        for step in path[:-1]:
            target = target[step]
        del target[path[-1]]

    return edit


PARSE_ERRORS = [
    ("top not a mapping", lambda d: d.clear() or d.update(x=1), "x", "unknown key"),
    ("unknown top key", _set(["colour"], "red"), "colour", "unknown key (allowed:"),
    ("missing top key", _delete(["walls"]), "walls", "missing required key"),
    ("robot not a mapping", _set(["robot"], [1, 2]), "robot", "must be a mapping, got list"),
    ("missing number", _delete(["robot", "x"]), "robot.x", "missing required key"),
    ("not a number", _set(["robot", "y"], "one"), "robot.y", "must be a finite number, got 'one'"),
    ("not finite", _set(["walls", 0, "x"], float("nan")), "walls[0].x", "must be a finite number"),
    ("not positive", _set(["walls", 0, "length"], 0.0), "walls[0].length", "must be positive, got 0.0"),
    ("unknown colour", _set(["rings", 0, "colour"], "purple"), "rings[0].colour", "unknown value 'purple'"),
    ("walls not a list", _set(["walls"], {"x": 1}), "walls", "must be a list, got dict"),
    ("empty name", _set(["name"], ""), "name", "must be a non-empty string"),
    ("no walls", _set(["walls"], []), "walls", "a world needs at least one wall"),
    ("person id empty", _set(["people", 1, "id"], ""), "people[1].id", "must be a non-empty string"),
    ("duplicate id", _set(["people", 1, "id"], "gargamel"), "people[1].id", "duplicate person id 'gargamel'"),
    (
        "two gargamels",
        _set(["people", 1, "role"], "gargamel"),
        "people[1].hair_colour",
        "only a woman has this key",
    ),
    ("unknown role", _set(["people", 1, "role"], "wizard"), "people[1].role", "unknown value 'wizard'"),
    (
        "no face source",
        _set(["people", 0, "face"], {}),
        "people[0].face",
        "needs exactly one of image or generate",
    ),
    (
        "both face sources",
        _set(["people", 0, "face"], {"image": "a.png", "generate": {"seed": 1}}),
        "people[0].face",
        "needs exactly one of image or generate",
    ),
    (
        "missing image",
        _set(["people", 0, "face"], {"image": "nope.png"}),
        "people[0].face.image",
        "image file not found",
    ),
    (
        "seed not int",
        _set(["people", 0, "face", "generate", "seed"], 1.5),
        "people[0].face.generate.seed",
        "integer",
    ),
    (
        "generate bad hair",
        _set(["people", 1, "face", "generate", "hair_colour"], "green"),
        "people[1].face.generate.hair_colour",
        "unknown value 'green'",
    ),
    (
        "generate bad look",
        _set(["people", 1, "face", "generate", "look"], "troll"),
        "people[1].face.generate.look",
        "unknown value 'troll'",
    ),
    (
        "woman key on gargamel",
        _set(["people", 0, "will_marry"], True),
        "people[0].will_marry",
        "only a woman has this key",
    ),
    ("likes not ids", _set(["people", 0, "likes"], [1]), "people[0].likes", "must be a list of person ids"),
    (
        "likes unknown",
        _set(["people", 0, "likes"], ["woman_9"]),
        "people[0].likes",
        "unknown person id 'woman_9'",
    ),
    (
        "preferences missing",
        _delete(["people", 0, "preferences"]),
        "people[0].preferences",
        "must be a mapping",
    ),
    (
        "gargamel key on woman",
        _set(["people", 1, "likes"], []),
        "people[1].likes",
        "only gargamel has this key",
    ),
    (
        "woman missing hair",
        _delete(["people", 1, "hairstyle"]),
        "people[1].hairstyle",
        "missing required key",
    ),
    (
        "will_marry not bool",
        _set(["people", 1, "will_marry"], "yes"),
        "people[1].will_marry",
        "must be true or false",
    ),
    (
        "generate contradicts",
        _set(["people", 1, "face", "generate", "hairstyle"], "short"),
        "people[1].face.generate.hairstyle",
        "'short' contradicts hairstyle: 'long'",
    ),
    ("no gargamel", _set(["people"], []), "people", "exactly one person must have role gargamel"),
    ("ring z", _set(["rings", 0, "z"], -0.1), "rings[0].z", "must be positive"),
]


@pytest.mark.parametrize(
    "edit,key,problem", [case[1:] for case in PARSE_ERRORS], ids=[c[0] for c in PARSE_ERRORS]
)
def test_parse_error(edit, key, problem):
    assert_rejected(changed(edit), key, problem)


GEOMETRY_ERRORS = [
    (
        "face off the walls",
        _set(["people", 1, "pose", "y"], -1.2),
        "people[1].pose",
        "m from the nearest wall (at most 0.10 m)",
    ),
    (
        "face inside wall",
        _set(["people", 1, "pose", "y"], -1.5),
        "people[1].pose",
        "face of 'woman_1' is inside walls[1]",
    ),
    (
        "face looks into wall",
        _set(["people", 1, "pose", "yaw"], -math.pi / 2),
        "people[1].pose.yaw",
        "looks into walls[1]",
    ),
    (
        "picture above wall",
        _set(["people", 1, "pose", "z"], 0.55),
        "people[1].pose.z",
        "does not fit on walls[1]",
    ),
    ("cylinder in wall", _set(["cylinders", 0, "x"], 1.9), "cylinders[0]", "cylinder overlaps walls[3]"),
    (
        "cylinders overlap",
        lambda d: d["cylinders"].append({"colour": "blue", "x": 1.1, "y": 0.1}),
        "cylinders[1]",
        "cylinder overlaps cylinders[0]",
    ),
    ("ring in cube", _set(["rings", 0, "z"], 0.5), "rings[0]", "ring is inside walls[4]"),
    ("start in wall", _set(["robot", "x"], 1.9), "robot", "start pose is inside or touching walls[3]"),
    ("start on cylinder", _set(["robot", "x"], 0.9), "robot", "start pose overlaps cylinders[0]"),
    (
        "start cornered",
        lambda d: d["robot"].update(x=-1.58, y=1.25),
        "robot",
        "start pose has less than 0.23 m of room",
    ),
    (
        "face unreachable",
        lambda d: d["walls"].append({"x": 0.0, "y": -1.0, "yaw": 0.0, "length": 1.2, **WALL}),
        "people[1]",
        "cannot reach a spot 0.3-1.0 m in front of 'woman_1' that sees the face",
    ),
    (
        "well unreachable",
        lambda d: (
            d["cylinders"][0].update(x=-1.0, y=-1.15)
            or d["walls"].extend(
                [
                    {"x": -1.175, "y": -0.8, "yaw": 0.0, "length": 1.55, **WALL},
                    {"x": -0.4, "y": -1.15, "yaw": math.pi / 2, "length": 0.8, **WALL},
                ]
            )
        ),
        "cylinders[0]",
        "cannot get within 0.6 m of the well",
    ),
    (
        "ring unreachable",
        lambda d: d["walls"].append({"x": -1.35, "y": 0.0, "yaw": math.pi / 2, "length": 3.0, **WALL}),
        "rings[0]",
        "cannot get within 0.55 m of the ring",
    ),
]


@pytest.mark.parametrize(
    "edit,key,problem", [c[1:] for c in GEOMETRY_ERRORS], ids=[c[0] for c in GEOMETRY_ERRORS]
)
def test_geometry_error(edit, key, problem):
    assert_rejected(changed(edit), key, problem)


def test_occupied_start_cell_is_rejected_by_the_map():
    world = World("w", SOURCE, Pose2D(0.0, 0.0), walls=[Wall(0.0, 0.0, 0.0, 1.0, 0.1, 0.6)])
    with pytest.raises(WorldError, match="start pose lies in an occupied map cell"):
        world_occupancy(world)


def test_yaml_round_trip(tmp_path):
    path = tmp_path / "box.yaml"
    path.write_text(yaml.safe_dump(BASE))
    assert load_world(path) == parse_world(copy.deepcopy(BASE), path)


def test_relative_world_path_found_from_the_repository_root(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert load_world("worlds/default.yaml").path == load_world("default").path
