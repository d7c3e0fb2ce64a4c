"""Each parameter has one value: a config YAML and the dataclass it fills agree.

The nodes read `catkin_ws/src/<pkg>/config/*.yaml` into the library's config
dataclasses; the dataclass defaults are what unit tests, benches and tools get
when they build a config without the YAML. When the two drift, a unit test
checks a value the robot no longer runs (`footprint_padding` once stood at
0.03 in `CostmapConfig` and 0.05 in planner.yaml). So, for every YAML section
that maps onto dataclasses: each key is a field of one of them (or a key the
node reads itself, listed here), and each field's default equals the YAML.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
from pathlib import Path
from typing import Any

import pytest
import yaml

from support import REPO_ROOT

SRC = REPO_ROOT / "catkin_ws" / "src"

# (YAML file under catkin_ws/src, section inside it or "" for the top level, the dataclasses
# the node fills from it, keys the node reads itself without a dataclass)
MAPPED: list[tuple[str, str, tuple[str, ...], tuple[str, ...]]] = [
    (
        "navigation/config/planner.yaml",
        "",
        (
            "navigation.costmap.CostmapConfig",
            "navigation.global_planner.PlannerConfig",
            "navigation.local_controller.ControllerConfig",
            "navigation.recovery.RecoveryConfig",
            "navigation.navigator.NavigatorConfig",
            "navigation.navigator.PlannerNodeConfig",
        ),
        (),
    ),
    (
        "navigation/config/localiser.yaml",
        "",
        (
            "navigation.particle_filter.FilterConfig",
            "navigation.likelihood_field.LaserModelConfig",
            "navigation.localiser.UpdateConfig",
            "navigation.lost_detector.LostConfig",
            "navigation.localiser.LocaliserNodeConfig",
        ),
        (),
    ),
    (
        "movement/config/movement.yaml",
        "",
        (
            "movement.node_config.NodeConfig",
            "movement.tasks.TaskConfig",
            "movement.fine_approach.FineApproachConfig",
            "movement.view_memory.ViewMemoryConfig",
        ),
        ("wander_goals",),
    ),
    ("movement/config/exploration.yaml", "", ("movement.exploration.ExplorationConfig",), ()),
    (
        "brain/config/brain.yaml",
        "",
        ("brain.automaton.MissionConfig", "brain.body.BodyConfig"),
        (
            "perception_topics",
            "perception_timeout_s",
            "start_delay_s",
            "confirm_topics",
            "glimpse_topics",
            "arm_points",
        ),
    ),
    ("brain/config/brain.yaml", "arm_points", ("movement.arm_points.ArmPointConfig",), ()),
    (
        "ring_detector/config/ring_detector.yaml",
        "",
        ("ring_detector.node_config.RingNodeConfig",),
        ("detector", "view_gate"),
    ),
    ("ring_detector/config/ring_detector.yaml", "detector", ("ring_detector.detector.RingParams",), ()),
    ("ring_detector/config/ring_detector.yaml", "view_gate", ("erazem_geometry.views.ViewGateConfig",), ()),
    (
        "cylinder_detector/config/cylinder_detector.yaml",
        "",
        ("cylinder_detector.node_config.CylinderNodeConfig",),
        ("detector", "view_gate"),
    ),
    (
        "cylinder_detector/config/cylinder_detector.yaml",
        "detector",
        ("cylinder_detector.detector.CylinderParams",),
        (),
    ),
    (
        "cylinder_detector/config/cylinder_detector.yaml",
        "view_gate",
        ("erazem_geometry.views.ViewGateConfig",),
        (),
    ),
    ("brain/config/greeter.yaml", "", ("brain.voice.GreeterConfig",), ()),
    (
        "erazem_speech/config/listener.yaml",
        "",
        ("erazem_speech.recogniser.ListenerNodeConfig", "erazem_speech.recogniser.RecogniserConfig"),
        (),
    ),
    ("face_detector/config/face_detector.yaml", "", ("face_detector.node_config.FaceDetectorConfig",), ()),
    ("face_detector/config/face_detector.yaml", "view_gate", ("erazem_geometry.views.ViewGateConfig",), ()),
    ("robustifier/config/robustifier_faces.yaml", "", ("robustifier.settings.RobustifierConfig",), ()),
    ("robustifier/config/robustifier_rings.yaml", "", ("robustifier.settings.RobustifierConfig",), ()),
    ("robustifier/config/robustifier_cylinders.yaml", "", ("robustifier.settings.RobustifierConfig",), ()),
    ("pybullet_bridge/config/bridge.yaml", "sim", ("pybullet_bridge.simulator.SimConfig",), ()),
]

# (YAML file, dotted field) whose YAML value differs from the dataclass default on purpose,
# with the reason: a dataclass that several YAML files fill can agree with one of them only.
DELIBERATE: dict[tuple[str, str], str] = {
    ("cylinder_detector/config/cylinder_detector.yaml", "erazem_geometry.views.ViewGateConfig.max_period"): (
        "ViewGateConfig serves three detectors; its default is the face and ring detectors' 1 s"
    ),
    ("pybullet_bridge/config/bridge.yaml", "pybullet_bridge.simulator.SimConfig.lighting.lamps"): (
        "the lamps belong to the simulated room; Lighting built in code (unit tests) has none"
    ),
}


def dataclass_named(dotted: str) -> type:
    module, name = dotted.rsplit(".", 1)
    return getattr(importlib.import_module(module), name)


def default_of(field: dataclasses.Field) -> Any:
    if field.default is not dataclasses.MISSING:
        return field.default
    if field.default_factory is not dataclasses.MISSING:
        return field.default_factory()
    return dataclasses.MISSING


def differences(default: Any, value: Any, path: str) -> list[tuple[str, str]]:
    """(dotted field, problem) where a dataclass default and a YAML value disagree.

    Nested dataclass defaults are compared field by field with their YAML mapping.
    """
    if dataclasses.is_dataclass(default) and isinstance(value, dict):
        names = {field.name for field in dataclasses.fields(default)}
        found = [
            (f"{path}.{key}", f"no such field in {type(default).__name__}")
            for key in value
            if key not in names
        ]
        for field in dataclasses.fields(default):
            if field.name in value:
                found += differences(getattr(default, field.name), value[field.name], f"{path}.{field.name}")
        return found
    mismatch = [(path, f"default {default!r}, YAML {value!r}")]
    if isinstance(default, tuple | list) and isinstance(value, list):
        if len(default) != len(value):
            return mismatch
        return [d for i, (a, b) in enumerate(zip(default, value)) for d in differences(a, b, f"{path}[{i}]")]
    if isinstance(default, bool) or isinstance(value, bool):
        return [] if default == value else mismatch
    if isinstance(default, int | float) and isinstance(value, int | float):
        # YAML files write angles rounded (0.035 for 2 degrees, 0.1745 for 10)
        return [] if math.isclose(default, value, rel_tol=5e-3, abs_tol=1e-9) else mismatch
    if isinstance(default, dict) and isinstance(value, dict) and not default:
        return []  # an empty mapping default: the YAML is its only source (the simulator's colours)
    return [] if default == value else mismatch


def section(path: str, name: str) -> dict:
    data = yaml.safe_load((SRC / path).read_text(encoding="utf-8")) or {}
    return data[name] if name else data


@pytest.mark.parametrize(("path", "name", "classes", "node_keys"), MAPPED, ids=lambda v: str(v))
def test_yaml_keys_are_fields_and_defaults_agree(path, name, classes, node_keys):
    values = section(path, name)
    fields = {}
    for dotted in classes:
        for field in dataclasses.fields(dataclass_named(dotted)):
            fields.setdefault(field.name, (dotted, field))
    unknown = sorted(key for key in values if key not in fields and key not in node_keys)
    assert not unknown, f"{path} [{name or 'top'}]: keys no dataclass of {classes} reads: {unknown}"
    drifted = []
    for key, value in values.items():
        if key not in fields:
            continue
        dotted, field = fields[key]
        default = default_of(field)
        if default is dataclasses.MISSING:
            continue  # required: the YAML is its only source
        for where, problem in differences(default, value, f"{dotted}.{key}"):
            if (path, where) not in DELIBERATE:
                drifted.append(f"{where}: {problem}")
    assert not drifted, f"{path} [{name or 'top'}] disagrees with the dataclass defaults:\n" + "\n".join(
        drifted
    )


def test_every_deliberate_difference_is_still_a_difference():
    for (path, where), reason in DELIBERATE.items():
        found = []
        for yaml_path, name, classes, _ in MAPPED:
            if yaml_path != path:
                continue
            values = section(path, name)
            for dotted in classes:
                for field in dataclasses.fields(dataclass_named(dotted)):
                    if field.name in values and default_of(field) is not dataclasses.MISSING:
                        found += differences(default_of(field), values[field.name], f"{dotted}.{field.name}")
        assert where in {spot for spot, _ in found}, (
            f"{path}: {where} now agrees with its default: drop it from DELIBERATE ({reason})"
        )


def test_the_costmap_default_is_the_tuned_padding():
    from navigation.costmap import CostmapConfig

    tuned = section("navigation/config/planner.yaml", "")["footprint_padding"]
    assert CostmapConfig().footprint_padding == tuned == pytest.approx(0.05)


def test_every_package_config_yaml_is_parsed():
    """A config YAML that no longer loads is caught here, before a node reads it."""
    paths = sorted(Path(SRC).glob("*/config/*.yaml"))
    assert len(paths) >= 15
    for path in paths:
        assert isinstance(yaml.safe_load(path.read_text(encoding="utf-8")), dict), path
